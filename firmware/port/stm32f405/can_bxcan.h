/// @file can_bxcan.h
/// Register-level driver for the STM32F4 bxCAN1 controller: classic CAN 2.0A, 11-bit IDs.
///
/// - Bit timing for 1 Mbit/s (default) or 500 kbit/s from the 42 MHz APB1 clock, 14 time quanta,
///   sample point 12/14 = 85.7 % (CiA 301: 87.5 %, which needs 8 or 16 tq per bit; 42 MHz gives 14, nearest 85.7 %), SJW 1 tq.
/// - Acceptance filters in 16-bit identifier-list mode: exactly the IDs given to can_init() (4 per
///   filter bank, data frames only) reach receive FIFO 0; everything else is dropped in hardware.
/// - Receive: the FIFO-0 interrupt copies frames into a single-producer/single-consumer ring that the
///   1 kHz tick drains (can_poll_rx()); ring or FIFO overruns are counted.
/// - Transmit: the three hardware mailboxes in request order (TXFP = 1, so the command frame of a tick
///   never overtakes an older one); when all are busy a 4-deep software queue is refilled from the
///   mailbox-empty interrupt; a full queue returns an error (the application counts "TX failed").
/// - Bus-off: automatic recovery by the controller (ABOM = 1: back to error-active after 128 x 11
///   recessive bits); on entering bus-off the pending mailboxes and the software queue are flushed so
///   that no stale damper command goes out after recovery; entries are counted.
/// The TX, status-change and tick interrupts share one priority (no preemption among them); only the
/// FIFO-0 interrupt is higher, and it touches nothing but the RX ring's head.
#ifndef SEAT_CAN_BXCAN_H
#define SEAT_CAN_BXCAN_H

#include <stdbool.h>
#include <stdint.h>

#include "seat_protocol.h"  // seat_can_frame_t: the driver maps the mailbox registers to and from it

#ifdef __cplusplus
extern "C" {
#endif

/// Supported bit rates (the BTR values are computed for a 42 MHz APB1 clock).
typedef enum { BXCAN_1MBIT = 1000000, BXCAN_500KBIT = 500000 } bxcan_bitrate_t;

/// Driver counters (free-running, wrap at 2^32).
typedef struct {
  uint32_t rx_frames;       ///< frames accepted by the filters and queued
  uint32_t rx_overruns;     ///< frames lost: hardware FIFO overrun or software ring full
  uint32_t tx_frames;       ///< frames handed to a mailbox
  uint32_t tx_dropped;      ///< can_send() refusals (all mailboxes and the queue full) + flushed frames
  uint32_t tx_errors;       ///< mailbox transmissions that ended with a transmit error
  uint32_t bus_off_events;  ///< entries into bus-off
} bxcan_stats_t;

/// Maximum number of receive IDs (two filter banks of four).
#define BXCAN_MAX_RX_IDS 8u

/// BTR register value for @p bitrate (exposed for the tests): BRP, TS1 = 11 tq, TS2 = 2 tq, SJW = 1 tq.
uint32_t bxcan_btr(bxcan_bitrate_t bitrate);

/// Initialise CAN1 on PB8 (RX) / PB9 (TX), AF9, accept only @p rx_ids (1..BXCAN_MAX_RX_IDS IDs).
/// @return true when the controller left initialisation mode (it needs 11 recessive bits on the bus;
///         false means no bus/transceiver is seen within the timeout: the driver keeps trying in hardware).
bool can_init(bxcan_bitrate_t bitrate, const uint32_t *rx_ids, uint32_t n_ids);

/// Queue @p f for transmission. @return 0 on success, -1 if no mailbox and no queue slot is free.
int can_send(const seat_can_frame_t *f);

/// Take the oldest received frame. @return true if @p out was filled.
bool can_poll_rx(seat_can_frame_t *out);

/// Stop the controller (fault path): abort every mailbox and request initialisation mode.
void can_stop(void);

/// Counters since can_init().
const bxcan_stats_t *can_stats(void);

/// Interrupt handlers (vector table names).
void CAN1_TX_IRQHandler(void);
void CAN1_RX0_IRQHandler(void);
void CAN1_SCE_IRQHandler(void);

#ifdef __cplusplus
}
#endif

#endif
