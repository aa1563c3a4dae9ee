/// @file seat_protocol.h
/// @brief The seat ECU wire contract for BOTH ends of the bus: frame type, E2E protection (AUTOSAR
///        Profile-1 style) and build/decode helpers for every message of `seat_ecu.dbc`.
///
/// One source of truth: `firmware/protocol/seat_ecu.dbc`. The bit packing is done by the cantools-generated
/// codec `generated/seat_can.{h,c}` (never edited by hand; `tools/protogen` regenerates it). This module adds
/// only what a DBC cannot express: saturation to the declared ranges, the E2E CRC + alive counter, and the
/// receiver-side counter check.
///
/// Message layout (classic CAN 2.0A, 11-bit IDs, DLC 8, Intel byte order, bit numbers LSB-first):
///
/// | ID    | name              | period | sender → receiver        | signals (start bit \| length, raw scaling) |
/// |-------|-------------------|--------|--------------------------|---------------------------------------------|
/// | 0x100 | SEAT_SENSOR       | 1 ms   | HEIGHT_SENSOR → SEAT_ECU | Crc 0\|8; AliveCounter 8\|4; Deflection 16\|24 signed, LSB 1 µm, ±200 000 µm; SampleSeq 40\|16 |
/// | 0x101 | SEAT_DAMPER_CMD   | 1 ms   | SEAT_ECU → DAMPER_DRIVER | Crc 0\|8; AliveCounter 8\|4; EcuMode 12\|4; CSemi 16\|16, LSB 1/16 N·s/m, 0…48 000 (0…3000 N·s/m); AnsweredSeq 32\|16 |
/// | 0x300 | SEAT_ECU_STATUS   | 100 ms | SEAT_ECU → DIAG          | Crc; AliveCounter; EcuMode 12\|4; FaultBits 16\|8; FwVersionMajor 24\|8; FwVersionMinor 32\|8; SpecHash 40\|16; FwVersionPatch 56\|8 |
/// | 0x301 | SEAT_ECU_COUNTERS | 100 ms | SEAT_ECU → DIAG          | Crc; AliveCounter; CrcErrors 16\|8; LengthErrors 24\|8; CounterErrors 32\|8; SensorTimeouts 40\|8; ImplausibleSamples 48\|8; TickOverruns 56\|8 (each mod 256) |
///
/// E2E (REFERENCE.md §5, AUTOSAR E2E Profile 1 style, data-ID mode "both bytes"):
///   Crc = CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xor-out 0xFF, no reflection) over
///         [data_id & 0xFF, data_id >> 8, byte1, byte2, …, byte7]; the 16-bit data ID is not sent.
///   AliveCounter (low nibble of byte 1) counts 0…14 and wraps 14 → 0; 15 is never sent (invalid).
///
/// All functions are pure C11, no heap, no floating point, no global state; safe for the Cortex-M4.
#ifndef SEAT_PROTOCOL_H
#define SEAT_PROTOCOL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

// ---------------------------------------------------------------------------------------------------------
// Identifiers and constants
// ---------------------------------------------------------------------------------------------------------

/// CAN identifiers (11-bit, standard frames); must equal the DBC (a test checks it).
#define SEAT_CAN_ID_SENSOR 0x100u
#define SEAT_CAN_ID_DAMPER_CMD 0x101u
#define SEAT_CAN_ID_ECU_STATUS 0x300u
#define SEAT_CAN_ID_ECU_COUNTERS 0x301u

/// Every message of the contract is 8 bytes (classic CAN, DLC 8).
#define SEAT_CAN_DLC 8u

/// E2E data IDs (16 bit, folded into the CRC, never sent); also in the DBC attribute `E2EDataId`.
#define SEAT_E2E_DATA_ID_SENSOR 0x5E01u
#define SEAT_E2E_DATA_ID_DAMPER_CMD 0x5E02u
#define SEAT_E2E_DATA_ID_ECU_STATUS 0x5E03u
#define SEAT_E2E_DATA_ID_ECU_COUNTERS 0x5E04u

/// Alive counter: 0…SEAT_E2E_COUNTER_MAX, then wraps to 0 (Profile 1 uses 0…14; 15 is invalid).
#define SEAT_E2E_COUNTER_MAX 14u
/// Modulus of the alive counter (15 values 0…14).
#define SEAT_E2E_COUNTER_MODULUS 15u

/// Declared range of SEAT_SENSOR.Deflection in µm (DBC: ±0.2 m, LSB 1e-6 m). Builders saturate to it.
#define SEAT_DEFLECTION_MIN_UM (-200000)
#define SEAT_DEFLECTION_MAX_UM 200000
/// Declared range of SEAT_DAMPER_CMD.CSemi in 1/16 N·s/m (DBC: 0…3000 N·s/m). Builders saturate to it.
#define SEAT_C_SEMI_MAX_Q4 48000u

/// LCM channel names of the LCM transport (types in `seat_bus.lcm` / `seat_plant.lcm`).
#define SEAT_LCM_CHANNEL_SENSOR "SEAT_SENSOR"
#define SEAT_LCM_CHANNEL_DAMPER_CMD "SEAT_DAMPER_CMD"
#define SEAT_LCM_CHANNEL_ECU_STATUS "SEAT_ECU_STATUS"
#define SEAT_LCM_CHANNEL_ECU_COUNTERS "SEAT_ECU_COUNTERS"
#define SEAT_LCM_CHANNEL_PLANT_STATE "SEAT_PLANT_STATE"

/// ECU mode as carried in EcuMode (4 bits). See firmware/app/STATE_MACHINE.md.
typedef enum seat_ecu_mode {
  SEAT_MODE_INIT = 0,     ///< after reset, until K consecutive valid samples; failsafe damping
  SEAT_MODE_NORMAL = 1,   ///< fuzzy control from the filtered deflection and its rate
  SEAT_MODE_FAILSAFE = 2, ///< sensor timeout or sensor fault; fixed failsafe damping
} seat_ecu_mode_t;

/// Bits of SEAT_ECU_STATUS.FaultBits.
#define SEAT_FAULT_SENSOR_TIMEOUT 0x01u     ///< no valid sample for more than N ticks (active)
#define SEAT_FAULT_SENSOR_IMPLAUSIBLE 0x02u ///< deflection beyond the stroke (latched until recovery)
#define SEAT_FAULT_E2E_CRC 0x04u            ///< a CRC error during the last status period
#define SEAT_FAULT_E2E_LENGTH 0x08u         ///< a length (DLC) error during the last status period
#define SEAT_FAULT_E2E_COUNTER 0x10u        ///< a repeated/jumping/invalid alive counter in the last period
#define SEAT_FAULT_TICK_OVERRUN 0x20u       ///< a late or over-long tick in the last status period
#define SEAT_FAULT_TX_FAILED 0x40u          ///< send_frame reported failure in the last status period

// ---------------------------------------------------------------------------------------------------------
// Frame type
// ---------------------------------------------------------------------------------------------------------

/// The one classic CAN 2.0A data frame type of the project: the application, the SIL transports (LCM and
/// SocketCAN, firmware/port/host/sil_bus.h) and the STM32F405 bxCAN driver (firmware/port/stm32f405/can_bxcan.h)
/// all exchange this struct; only the drivers map it to their hardware or OS form (bxCAN mailbox registers,
/// Linux `struct can_frame`, the LCM message types). No extended IDs, remote frames or CAN FD.
typedef struct seat_can_frame {
  uint32_t id;     ///< 11-bit standard identifier, 0…0x7FF (no flag bits)
  uint8_t len;     ///< data length code = payload bytes, 0…8 (values > 8 are rejected by every decoder)
  uint8_t data[8]; ///< payload, data[0] first on the wire; bytes ≥ len are ignored (drivers write them as 0)
} seat_can_frame_t;

// ---------------------------------------------------------------------------------------------------------
// CRC and E2E
// ---------------------------------------------------------------------------------------------------------

/// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xor-out 0xFF, MSB first) of `len` bytes.
/// Check value: seat_crc8_j1850("123456789", 9) == 0x4B. `data` may be NULL when `len` is 0.
uint8_t seat_crc8_j1850(const uint8_t *data, size_t len);

/// E2E CRC of an 8-byte payload: CRC-8 SAE J1850 over [data_id low byte, data_id high byte, data[1..7]]
/// (byte 0, which carries the CRC, is excluded).
uint8_t seat_e2e_crc(uint16_t data_id, const uint8_t data[8]);

/// Next alive counter value: (counter + 1) mod 15 for counter 0…14; an invalid input (≥ 15) restarts at 0.
uint8_t seat_e2e_counter_next(uint8_t counter);

/// Writes `counter` (0…14; saturated to 14 if larger) into the low nibble of data[1] (keeping the high
/// nibble) and then the E2E CRC into data[0]. Call after the payload is packed.
void seat_e2e_protect(uint8_t data[8], uint16_t data_id, uint8_t counter);

/// Receiver-side E2E state of one message stream (AUTOSAR P1 "check" state, simplified).
typedef struct seat_e2e_rx {
  uint8_t last_counter; ///< alive counter of the last accepted frame (valid when `synced`)
  bool synced;          ///< false until the first frame with a good CRC and a valid counter
  uint8_t max_delta;    ///< largest accepted counter increment (1 = no frame may be lost), 1…14
} seat_e2e_rx_t;

/// Result of an E2E check, most severe first.
typedef enum seat_e2e_status {
  SEAT_E2E_OK = 0,             ///< accepted; counter advanced by exactly 1 (or first frame)
  SEAT_E2E_OK_SOME_LOST = 1,   ///< accepted; counter advanced by 2…max_delta (frames were lost)
  SEAT_E2E_ERR_ID = 2,         ///< wrong CAN identifier for this decoder
  SEAT_E2E_ERR_LENGTH = 3,     ///< DLC is not 8
  SEAT_E2E_ERR_CRC = 4,        ///< CRC mismatch
  SEAT_E2E_ERR_COUNTER = 5,    ///< alive counter is 15 (never sent)
  SEAT_E2E_ERR_REPEATED = 6,   ///< same alive counter as the last accepted frame
  SEAT_E2E_ERR_WRONG_SEQ = 7,  ///< counter jumped by more than max_delta (state re-synchronises to it)
} seat_e2e_status_t;

/// True for SEAT_E2E_OK and SEAT_E2E_OK_SOME_LOST.
bool seat_e2e_accepted(seat_e2e_status_t status);

/// Initialises a receiver: not synced, `max_delta` clamped to 1…14.
void seat_e2e_rx_init(seat_e2e_rx_t *rx, uint8_t max_delta);

/// Checks length, CRC and alive counter of `frame` against `data_id` and updates `rx`:
/// accepted → last_counter = received; WRONG_SEQ → last_counter = received (re-sync: the next
/// consecutive frame is accepted again); REPEATED / CRC / LENGTH / COUNTER errors leave `rx` unchanged.
/// Does not look at frame->id (decoders do). `rx` may be NULL: then only length and CRC are checked and the
/// counter must merely be 0…14.
seat_e2e_status_t seat_e2e_check(seat_e2e_rx_t *rx, const seat_can_frame_t *frame, uint16_t data_id);

// ---------------------------------------------------------------------------------------------------------
// SEAT_SENSOR (0x100): height sensor / plant → ECU
// ---------------------------------------------------------------------------------------------------------

/// Field values of a SEAT_SENSOR frame.
typedef struct seat_sensor_msg {
  int32_t deflection_um;   ///< deflection, LSB 1 µm, −200 000…200 000
  uint16_t sample_seq;     ///< sample sequence number (wraps 65535 → 0)
  uint8_t alive_counter;   ///< E2E alive counter 0…14
} seat_sensor_msg_t;

/// Builds an E2E-protected SEAT_SENSOR frame (id 0x100, len 8). `deflection_um` is saturated to
/// ±200 000 µm, `alive_counter` to 0…14. Senders usually use alive_counter = sample_seq % 15 or
/// seat_e2e_counter_next() of the previous one. Used by the plant (in-process firmware mode, SIL).
void seat_sensor_frame_build(seat_can_frame_t *out, int32_t deflection_um, uint16_t sample_seq,
                             uint8_t alive_counter);

/// Decodes a SEAT_SENSOR frame and E2E-checks it (`rx` as in seat_e2e_check, may be NULL). Fields are
/// written only when the frame is accepted. Returns SEAT_E2E_ERR_ID if frame->id is not 0x100.
seat_e2e_status_t seat_sensor_frame_decode(seat_e2e_rx_t *rx, const seat_can_frame_t *frame,
                                           seat_sensor_msg_t *out);

// ---------------------------------------------------------------------------------------------------------
// SEAT_DAMPER_CMD (0x101): ECU → damper driver / plant
// ---------------------------------------------------------------------------------------------------------

/// Field values of a SEAT_DAMPER_CMD frame.
typedef struct seat_damper_cmd_msg {
  uint16_t c_semi_q4;     ///< C_semi in 1/16 N·s/m (Q12.4), 0…48 000
  uint8_t mode;           ///< seat_ecu_mode_t value (0…15 on the wire; 0…2 defined)
  uint16_t answered_seq;  ///< SampleSeq of the sample the command was computed from
  uint8_t alive_counter;  ///< E2E alive counter 0…14
} seat_damper_cmd_msg_t;

/// Builds an E2E-protected SEAT_DAMPER_CMD frame; c_semi saturated to 48 000, mode to 0…15, counter 0…14.
void seat_damper_cmd_frame_build(seat_can_frame_t *out, const seat_damper_cmd_msg_t *msg);

/// Decodes + E2E-checks a SEAT_DAMPER_CMD frame (`rx` may be NULL); fields written only when accepted.
seat_e2e_status_t seat_damper_cmd_frame_decode(seat_e2e_rx_t *rx, const seat_can_frame_t *frame,
                                               seat_damper_cmd_msg_t *out);

// ---------------------------------------------------------------------------------------------------------
// SEAT_ECU_STATUS (0x300) and SEAT_ECU_COUNTERS (0x301): ECU → diagnostics, 10 Hz
// ---------------------------------------------------------------------------------------------------------

/// Field values of a SEAT_ECU_STATUS frame.
typedef struct seat_ecu_status_msg {
  uint8_t mode;             ///< seat_ecu_mode_t value
  uint8_t fault_bits;       ///< SEAT_FAULT_* bits
  uint8_t fw_major;         ///< firmware version major
  uint8_t fw_minor;         ///< firmware version minor
  uint8_t fw_patch;         ///< firmware version patch
  uint16_t spec_hash;       ///< FUZZY_SPEC_HASH16 of the compiled-in controller spec
  uint8_t alive_counter;    ///< E2E alive counter 0…14
} seat_ecu_status_msg_t;

/// Field values of a SEAT_ECU_COUNTERS frame (each the low 8 bits of a free-running count).
typedef struct seat_ecu_counters_msg {
  uint8_t crc_errors;          ///< sensor frames with a bad CRC
  uint8_t length_errors;       ///< sensor frames with DLC ≠ 8
  uint8_t counter_errors;      ///< sensor frames with a repeated / jumping / invalid alive counter
  uint8_t sensor_timeouts;     ///< entries into FAILSAFE by sensor timeout
  uint8_t implausible_samples; ///< samples beyond the mechanical stroke
  uint8_t tick_overruns;       ///< late or over-long ticks
  uint8_t alive_counter;       ///< E2E alive counter 0…14
} seat_ecu_counters_msg_t;

/// Builds an E2E-protected SEAT_ECU_STATUS frame (mode saturated to 0…15, fault_bits to 0…127).
void seat_ecu_status_frame_build(seat_can_frame_t *out, const seat_ecu_status_msg_t *msg);
/// Decodes + E2E-checks a SEAT_ECU_STATUS frame (`rx` may be NULL); fields written only when accepted.
seat_e2e_status_t seat_ecu_status_frame_decode(seat_e2e_rx_t *rx, const seat_can_frame_t *frame,
                                               seat_ecu_status_msg_t *out);
/// Builds an E2E-protected SEAT_ECU_COUNTERS frame.
void seat_ecu_counters_frame_build(seat_can_frame_t *out, const seat_ecu_counters_msg_t *msg);
/// Decodes + E2E-checks a SEAT_ECU_COUNTERS frame (`rx` may be NULL); fields written only when accepted.
seat_e2e_status_t seat_ecu_counters_frame_decode(seat_e2e_rx_t *rx, const seat_can_frame_t *frame,
                                                 seat_ecu_counters_msg_t *out);

#ifdef __cplusplus
}
#endif

#endif // SEAT_PROTOCOL_H
