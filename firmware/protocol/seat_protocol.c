/// @file seat_protocol.c
/// @brief E2E protection and build/decode helpers around the cantools-generated codec (see seat_protocol.h).
#include "seat_protocol.h"

#include <string.h>

#include "generated/seat_can.h"

// ---------------------------------------------------------------------------------------------------------
// CRC-8 SAE J1850: poly x^8 + x^4 + x^3 + x^2 + 1 (0x1D), init 0xFF, xor-out 0xFF, MSB first.
// Table-free bitwise form: 8 shifts per byte (≈ 70 instructions per byte on a Cortex-M4; 9 bytes per frame),
// no 256-byte table in flash.
// ---------------------------------------------------------------------------------------------------------

/// Feeds one byte into a running (non-inverted) CRC register.
static uint8_t crc8_update(uint8_t crc, uint8_t byte) {
  crc = (uint8_t)(crc ^ byte);
  for (unsigned bit = 0u; bit < 8u; ++bit) {
    // Shift out the MSB; when it was 1 the polynomial is subtracted (XOR) from the register.
    crc = ((crc & 0x80u) != 0u) ? (uint8_t)((uint8_t)(crc << 1) ^ 0x1Du) : (uint8_t)(crc << 1);
  }
  return crc;
}

uint8_t seat_crc8_j1850(const uint8_t *data, size_t len) {
  uint8_t crc = 0xFFu;  // init
  for (size_t i = 0u; i < len; ++i) {
    crc = crc8_update(crc, data[i]);
  }
  return (uint8_t)(crc ^ 0xFFu);  // xor-out
}

uint8_t seat_e2e_crc(uint16_t data_id, const uint8_t data[8]) {
  uint8_t crc = 0xFFu;
  crc = crc8_update(crc, (uint8_t)(data_id & 0xFFu));  // data ID low byte first (P1 "both" mode)
  crc = crc8_update(crc, (uint8_t)(data_id >> 8));     // then the high byte
  for (unsigned i = 1u; i < 8u; ++i) {                 // payload without the CRC byte 0
    crc = crc8_update(crc, data[i]);
  }
  return (uint8_t)(crc ^ 0xFFu);
}

uint8_t seat_e2e_counter_next(uint8_t counter) {
  return (counter >= SEAT_E2E_COUNTER_MAX) ? 0u : (uint8_t)(counter + 1u);
}

void seat_e2e_protect(uint8_t data[8], uint16_t data_id, uint8_t counter) {
  const uint8_t c = (counter > SEAT_E2E_COUNTER_MAX) ? (uint8_t)SEAT_E2E_COUNTER_MAX : counter;
  data[1] = (uint8_t)((data[1] & 0xF0u) | c);
  data[0] = seat_e2e_crc(data_id, data);
}

bool seat_e2e_accepted(seat_e2e_status_t status) {
  return status == SEAT_E2E_OK || status == SEAT_E2E_OK_SOME_LOST;
}

void seat_e2e_rx_init(seat_e2e_rx_t *rx, uint8_t max_delta) {
  rx->last_counter = 0u;
  rx->synced = false;
  rx->max_delta = (max_delta < 1u) ? 1u : (max_delta > SEAT_E2E_COUNTER_MAX ? (uint8_t)SEAT_E2E_COUNTER_MAX
                                                                            : max_delta);
}

seat_e2e_status_t seat_e2e_check(seat_e2e_rx_t *rx, const seat_can_frame_t *frame, uint16_t data_id) {
  if (frame->len != SEAT_CAN_DLC) {
    return SEAT_E2E_ERR_LENGTH;
  }
  if (seat_e2e_crc(data_id, frame->data) != frame->data[0]) {
    return SEAT_E2E_ERR_CRC;
  }
  const uint8_t counter = (uint8_t)(frame->data[1] & 0x0Fu);
  if (counter > SEAT_E2E_COUNTER_MAX) {
    return SEAT_E2E_ERR_COUNTER;
  }
  if (rx == NULL) {
    return SEAT_E2E_OK;
  }
  if (!rx->synced) {  // first good frame: accept and synchronise
    rx->synced = true;
    rx->last_counter = counter;
    return SEAT_E2E_OK;
  }
  // delta = (counter − last) mod 15, in 0…14.
  const uint8_t delta = (uint8_t)((counter + SEAT_E2E_COUNTER_MODULUS - rx->last_counter) %
                                  SEAT_E2E_COUNTER_MODULUS);
  if (delta == 0u) {
    return SEAT_E2E_ERR_REPEATED;  // state unchanged
  }
  rx->last_counter = counter;  // accepted or re-synchronised
  if (delta == 1u) {
    return SEAT_E2E_OK;
  }
  return (delta <= rx->max_delta) ? SEAT_E2E_OK_SOME_LOST : SEAT_E2E_ERR_WRONG_SEQ;
}

// ---------------------------------------------------------------------------------------------------------
// Saturation helpers
// ---------------------------------------------------------------------------------------------------------

/// Clamps v to [lo, hi].
static int32_t clamp_i32(int32_t v, int32_t lo, int32_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

/// Checks the identifier, then E2E.
static seat_e2e_status_t check_frame(seat_e2e_rx_t *rx, const seat_can_frame_t *frame, uint32_t id,
                                     uint16_t data_id) {
  if (frame->id != id) {
    return SEAT_E2E_ERR_ID;
  }
  return seat_e2e_check(rx, frame, data_id);
}

/// Common frame header: id, DLC 8, zeroed payload.
static void frame_start(seat_can_frame_t *out, uint32_t id) {
  out->id = id;
  out->len = SEAT_CAN_DLC;
  memset(out->data, 0, sizeof out->data);
}

// ---------------------------------------------------------------------------------------------------------
// SEAT_SENSOR
// ---------------------------------------------------------------------------------------------------------

void seat_sensor_frame_build(seat_can_frame_t *out, int32_t deflection_um, uint16_t sample_seq,
                             uint8_t alive_counter) {
  struct seat_can_seat_sensor_t m;
  (void)seat_can_seat_sensor_init(&m);
  m.deflection = clamp_i32(deflection_um, SEAT_DEFLECTION_MIN_UM, SEAT_DEFLECTION_MAX_UM);
  m.sample_seq = sample_seq;
  frame_start(out, SEAT_CAN_ID_SENSOR);
  (void)seat_can_seat_sensor_pack(out->data, &m, sizeof out->data);
  seat_e2e_protect(out->data, SEAT_E2E_DATA_ID_SENSOR, alive_counter);
}

seat_e2e_status_t seat_sensor_frame_decode(seat_e2e_rx_t *rx, const seat_can_frame_t *frame,
                                           seat_sensor_msg_t *out) {
  const seat_e2e_status_t st = check_frame(rx, frame, SEAT_CAN_ID_SENSOR, SEAT_E2E_DATA_ID_SENSOR);
  if (seat_e2e_accepted(st)) {
    struct seat_can_seat_sensor_t m;
    (void)seat_can_seat_sensor_unpack(&m, frame->data, SEAT_CAN_DLC);
    out->deflection_um = m.deflection;
    out->sample_seq = m.sample_seq;
    out->alive_counter = m.alive_counter;
  }
  return st;
}

// ---------------------------------------------------------------------------------------------------------
// SEAT_DAMPER_CMD
// ---------------------------------------------------------------------------------------------------------

void seat_damper_cmd_frame_build(seat_can_frame_t *out, const seat_damper_cmd_msg_t *msg) {
  struct seat_can_seat_damper_cmd_t m;
  (void)seat_can_seat_damper_cmd_init(&m);
  m.c_semi = (msg->c_semi_q4 > SEAT_C_SEMI_MAX_Q4) ? (uint16_t)SEAT_C_SEMI_MAX_Q4 : msg->c_semi_q4;
  m.ecu_mode = (msg->mode > 15u) ? 15u : msg->mode;
  m.answered_seq = msg->answered_seq;
  frame_start(out, SEAT_CAN_ID_DAMPER_CMD);
  (void)seat_can_seat_damper_cmd_pack(out->data, &m, sizeof out->data);
  seat_e2e_protect(out->data, SEAT_E2E_DATA_ID_DAMPER_CMD, msg->alive_counter);
}

seat_e2e_status_t seat_damper_cmd_frame_decode(seat_e2e_rx_t *rx, const seat_can_frame_t *frame,
                                               seat_damper_cmd_msg_t *out) {
  const seat_e2e_status_t st = check_frame(rx, frame, SEAT_CAN_ID_DAMPER_CMD, SEAT_E2E_DATA_ID_DAMPER_CMD);
  if (seat_e2e_accepted(st)) {
    struct seat_can_seat_damper_cmd_t m;
    (void)seat_can_seat_damper_cmd_unpack(&m, frame->data, SEAT_CAN_DLC);
    out->c_semi_q4 = m.c_semi;
    out->mode = m.ecu_mode;
    out->answered_seq = m.answered_seq;
    out->alive_counter = m.alive_counter;
  }
  return st;
}

// ---------------------------------------------------------------------------------------------------------
// SEAT_ECU_STATUS / SEAT_ECU_COUNTERS
// ---------------------------------------------------------------------------------------------------------

void seat_ecu_status_frame_build(seat_can_frame_t *out, const seat_ecu_status_msg_t *msg) {
  struct seat_can_seat_ecu_status_t m;
  (void)seat_can_seat_ecu_status_init(&m);
  m.ecu_mode = (msg->mode > 15u) ? 15u : msg->mode;
  m.fault_bits = (msg->fault_bits > 127u) ? 127u : msg->fault_bits;
  m.fw_version_major = msg->fw_major;
  m.fw_version_minor = msg->fw_minor;
  m.fw_version_patch = msg->fw_patch;
  m.spec_hash = msg->spec_hash;
  frame_start(out, SEAT_CAN_ID_ECU_STATUS);
  (void)seat_can_seat_ecu_status_pack(out->data, &m, sizeof out->data);
  seat_e2e_protect(out->data, SEAT_E2E_DATA_ID_ECU_STATUS, msg->alive_counter);
}

seat_e2e_status_t seat_ecu_status_frame_decode(seat_e2e_rx_t *rx, const seat_can_frame_t *frame,
                                               seat_ecu_status_msg_t *out) {
  const seat_e2e_status_t st = check_frame(rx, frame, SEAT_CAN_ID_ECU_STATUS, SEAT_E2E_DATA_ID_ECU_STATUS);
  if (seat_e2e_accepted(st)) {
    struct seat_can_seat_ecu_status_t m;
    (void)seat_can_seat_ecu_status_unpack(&m, frame->data, SEAT_CAN_DLC);
    out->mode = m.ecu_mode;
    out->fault_bits = m.fault_bits;
    out->fw_major = m.fw_version_major;
    out->fw_minor = m.fw_version_minor;
    out->fw_patch = m.fw_version_patch;
    out->spec_hash = m.spec_hash;
    out->alive_counter = m.alive_counter;
  }
  return st;
}

void seat_ecu_counters_frame_build(seat_can_frame_t *out, const seat_ecu_counters_msg_t *msg) {
  struct seat_can_seat_ecu_counters_t m;
  (void)seat_can_seat_ecu_counters_init(&m);
  m.crc_errors = msg->crc_errors;
  m.length_errors = msg->length_errors;
  m.counter_errors = msg->counter_errors;
  m.sensor_timeouts = msg->sensor_timeouts;
  m.implausible_samples = msg->implausible_samples;
  m.tick_overruns = msg->tick_overruns;
  frame_start(out, SEAT_CAN_ID_ECU_COUNTERS);
  (void)seat_can_seat_ecu_counters_pack(out->data, &m, sizeof out->data);
  seat_e2e_protect(out->data, SEAT_E2E_DATA_ID_ECU_COUNTERS, msg->alive_counter);
}

seat_e2e_status_t seat_ecu_counters_frame_decode(seat_e2e_rx_t *rx, const seat_can_frame_t *frame,
                                                 seat_ecu_counters_msg_t *out) {
  const seat_e2e_status_t st =
      check_frame(rx, frame, SEAT_CAN_ID_ECU_COUNTERS, SEAT_E2E_DATA_ID_ECU_COUNTERS);
  if (seat_e2e_accepted(st)) {
    struct seat_can_seat_ecu_counters_t m;
    (void)seat_can_seat_ecu_counters_unpack(&m, frame->data, SEAT_CAN_DLC);
    out->crc_errors = m.crc_errors;
    out->length_errors = m.length_errors;
    out->counter_errors = m.counter_errors;
    out->sensor_timeouts = m.sensor_timeouts;
    out->implausible_samples = m.implausible_samples;
    out->tick_overruns = m.tick_overruns;
    out->alive_counter = m.alive_counter;
  }
  return st;
}
