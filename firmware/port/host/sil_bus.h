/// @file sil_bus.h
/// Host-side bus transports for the software-in-the-loop (SIL) runs: one small API over
/// SocketCAN (raw AF_CAN, `struct can_frame`) and LCM (UDP multicast or any LCM provider URL).
///
/// Both ends of the SIL use it: the ECU process (`seat_ecu_sil`, firmware/port/host/seat_ecu_sil.c)
/// and the plant's bus controller (plant_sim/src/controller_bus.cpp). Payloads are the DBC frames of
/// firmware/protocol/seat_ecu.dbc with their E2E protection, exactly as on the real bus; over LCM each
/// frame travels as the LCM type that carries the same fields (firmware/protocol/*.lcm).
///
/// Lockstep clock (SIL harness only, not part of the ECU's wire contract): in `--lockstep` the plant
/// sends, after the sensor frame of step k, a SYNC frame carrying k; the ECU host port runs exactly one
/// application tick per SYNC with now = k·1000 µs. The tick's SEAT_DAMPER_CMD (the application sends
/// exactly one per tick) closes step k for the plant; only a tick that sent no command is closed by an
/// explicit ACK carrying k. Status frames sent after the command are handled by the plant in step k+1
/// (always in the same order, so still deterministic). The plant therefore knows, without any timeout, which commands belong to step k — even when
/// the fault injector dropped the sensor frame (then the ECU still ticks, as a real ECU with its own
/// timer would, and its sensor timeout / failsafe logic runs on schedule).
/// On CAN, SYNC/ACK are the harness IDs #SIL_CAN_ID_SYNC / #SIL_CAN_ID_ACK (not used by the DBC);
/// on LCM they are `sil_step_t` messages on channels `SIL_<NAME>_<SENDER>` (SIL_SYNC_PLANT, SIL_ACK_ECU,
/// SIL_BYE_PLANT/_ECU, SIL_HELLO_PLANT/_ECU). Start-up: the plant repeats HELLO until the ECU answers
/// HELLO, so no sample is sent before the ECU listens.
///
/// Lockstep integrity (nothing in lockstep may depend on timing; an OS that loses or reorders a frame
/// must never make a run silently differ):
///  - SYNC k carries in bytes 4..7 the plant's running count of data (non-harness) frames it has put on
///    the bus so far. The ECU ticks k only when it has received that many (a frame still in flight is
///    waited for; one lost by the OS fails the run loudly: seat_ecu_sil exit 5, never a silent tick
///    without its sample).
///  - The plant never turns a missing answer into a miss in lockstep: with no CMD/ACK for step k it
///    re-sends SYNC k (a retransmission request, counted), and the ECU answers a repeated SYNC k by
///    re-sending the closing frame of tick k (CMD or ACK) without ticking again. A stale duplicate of an
///    already-closed step's CMD is recognised (same bytes) and discarded before the fault injector.
///    Only when the ECU stays silent for the whole ack timeout does the run fail (ECU gone).
///  - HELLO carries in bytes 4..7 the sender's firmware fingerprint (sil_fw_id.h), so the plant knows
///    whether the ECU binary runs the same firmware as its own in-process reference.
///
/// Threading: none; every call is blocking with an explicit timeout (poll(2)), no busy wait.
#ifndef SIL_BUS_H
#define SIL_BUS_H

#include <stdbool.h>
#include <stdint.h>

#include "seat_protocol.h"  // seat_can_frame_t: the one CAN frame type, carried by both transports

#ifdef __cplusplus
extern "C" {
#endif

/// Harness CAN identifiers (lowest priority end of the 11-bit range; the DBC does not use them).
#define SIL_CAN_ID_SYNC 0x7F0u  ///< plant → ECU: u32 step (LE) in bytes 0..3, u32 data-frame count in 4..7
#define SIL_CAN_ID_ACK 0x7F1u   ///< ECU → plant: u32 step (little endian) in bytes 0..3
#define SIL_CAN_ID_BYE 0x7F2u   ///< either way: the sender is shutting down cleanly
#define SIL_CAN_ID_HELLO 0x7F3u ///< either way: start-up handshake (the plant repeats it until answered);
                                ///< u32 attempt in bytes 0..3, u32 sender's sil_fw_id() in bytes 4..7

/// Which end of the bus a process is (decides what it subscribes to on LCM).
typedef enum { SIL_ROLE_ECU = 0, SIL_ROLE_PLANT = 1 } sil_role_t;

/// An open transport (opaque).
typedef struct sil_bus sil_bus_t;

/// Open a transport from a spec: `socketcan:IFACE`, `lcm` (default URL) or `lcm:URL`.
/// @param spec  transport spec string (see above).
/// @param role  which end this process is.
/// @param err   buffer for a one-line error message (may be NULL), @p errlen bytes.
/// @return the transport, or NULL on error (message in @p err).
sil_bus_t *sil_bus_open(const char *spec, sil_role_t role, char *err, unsigned errlen);

/// Send one frame. @return 0 on success, -1 on error (errno set).
int sil_bus_send(sil_bus_t *bus, const seat_can_frame_t *frame);

/// Receive one frame, waiting at most @p timeout_us microseconds (0 = do not wait, <0 = forever).
/// @return 1 when a frame was stored in @p frame, 0 on timeout, -1 on error or when interrupted by a
///         signal (errno = EINTR) so the caller can check its shutdown flag.
int sil_bus_recv(sil_bus_t *bus, seat_can_frame_t *frame, int64_t timeout_us);

/// LCM only: publish an already-encoded LCM message on @p channel (e.g. the plant state for logging).
/// @return 0 ok, -1 error, 1 when the bus is not LCM (nothing sent).
int sil_bus_publish_raw(sil_bus_t *bus, const char *channel, const void *data, unsigned len);

/// The file descriptor to poll for readability (for callers that multiplex with a timer).
int sil_bus_fd(const sil_bus_t *bus);

/// Close and free. NULL is accepted.
void sil_bus_close(sil_bus_t *bus);

/// True for the harness IDs (SYNC, ACK, BYE, HELLO).
bool sil_frame_is_harness(uint32_t id);

/// Build a SYNC/ACK/BYE/HELLO harness frame for @p step.
seat_can_frame_t sil_frame_step(uint32_t id, uint32_t step);

/// Read the step counter of a SYNC/ACK frame (bytes 0..3, little endian).
uint32_t sil_frame_step_of(const seat_can_frame_t *frame);

/// Build a harness frame with a second word @p aux in bytes 4..7 (SYNC: frame count, HELLO: fw id); len 8.
seat_can_frame_t sil_frame_step_aux(uint32_t id, uint32_t step, uint32_t aux);

/// Read the second word of a harness frame (bytes 4..7, little endian; 0 for a 4-byte frame).
uint32_t sil_frame_aux_of(const seat_can_frame_t *frame);

/// Monotonic clock in nanoseconds (CLOCK_MONOTONIC).
int64_t sil_now_ns(void);

/// Default LCM URL when the spec is plain `lcm` (UDP multicast, LCM's default group and port, TTL 0).
#define SIL_LCM_DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"

#ifdef __cplusplus
}
#endif
#endif
