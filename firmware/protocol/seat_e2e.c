/// @file seat_e2e.c
/// @brief CRC-8 SAE J1850 and the E2E protection / check of the wire contract (see seat_e2e.h).
#include "seat_e2e.h"

// ---------------------------------------------------------------------------------------------------------
// CRC-8 SAE J1850: poly x^8 + x^4 + x^3 + x^2 + 1 (0x1D), init 0xFF, xor-out 0xFF, MSB first.
// Table-driven: one lookup per byte (≈ 4 Thumb-2 instructions per byte; 9 bytes per frame), 256 bytes of
// flash. kCrc8Table[i] is the register after shifting byte i through the polynomial, MSB first:
// eight times  c = (c & 0x80) ? (c << 1) ^ 0x1D : (c << 1).  (tests/protocol re-derives it bitwise.)
// ---------------------------------------------------------------------------------------------------------


/// Feeds one byte into a running (non-inverted) CRC register.
static uint8_t crc8_update(uint8_t crc, uint8_t byte) {
  static const uint8_t kCrc8Table[256] = {
      0x00u, 0x1Du, 0x3Au, 0x27u, 0x74u, 0x69u, 0x4Eu, 0x53u, 0xE8u, 0xF5u, 0xD2u, 0xCFu,
      0x9Cu, 0x81u, 0xA6u, 0xBBu, 0xCDu, 0xD0u, 0xF7u, 0xEAu, 0xB9u, 0xA4u, 0x83u, 0x9Eu,
      0x25u, 0x38u, 0x1Fu, 0x02u, 0x51u, 0x4Cu, 0x6Bu, 0x76u, 0x87u, 0x9Au, 0xBDu, 0xA0u,
      0xF3u, 0xEEu, 0xC9u, 0xD4u, 0x6Fu, 0x72u, 0x55u, 0x48u, 0x1Bu, 0x06u, 0x21u, 0x3Cu,
      0x4Au, 0x57u, 0x70u, 0x6Du, 0x3Eu, 0x23u, 0x04u, 0x19u, 0xA2u, 0xBFu, 0x98u, 0x85u,
      0xD6u, 0xCBu, 0xECu, 0xF1u, 0x13u, 0x0Eu, 0x29u, 0x34u, 0x67u, 0x7Au, 0x5Du, 0x40u,
      0xFBu, 0xE6u, 0xC1u, 0xDCu, 0x8Fu, 0x92u, 0xB5u, 0xA8u, 0xDEu, 0xC3u, 0xE4u, 0xF9u,
      0xAAu, 0xB7u, 0x90u, 0x8Du, 0x36u, 0x2Bu, 0x0Cu, 0x11u, 0x42u, 0x5Fu, 0x78u, 0x65u,
      0x94u, 0x89u, 0xAEu, 0xB3u, 0xE0u, 0xFDu, 0xDAu, 0xC7u, 0x7Cu, 0x61u, 0x46u, 0x5Bu,
      0x08u, 0x15u, 0x32u, 0x2Fu, 0x59u, 0x44u, 0x63u, 0x7Eu, 0x2Du, 0x30u, 0x17u, 0x0Au,
      0xB1u, 0xACu, 0x8Bu, 0x96u, 0xC5u, 0xD8u, 0xFFu, 0xE2u, 0x26u, 0x3Bu, 0x1Cu, 0x01u,
      0x52u, 0x4Fu, 0x68u, 0x75u, 0xCEu, 0xD3u, 0xF4u, 0xE9u, 0xBAu, 0xA7u, 0x80u, 0x9Du,
      0xEBu, 0xF6u, 0xD1u, 0xCCu, 0x9Fu, 0x82u, 0xA5u, 0xB8u, 0x03u, 0x1Eu, 0x39u, 0x24u,
      0x77u, 0x6Au, 0x4Du, 0x50u, 0xA1u, 0xBCu, 0x9Bu, 0x86u, 0xD5u, 0xC8u, 0xEFu, 0xF2u,
      0x49u, 0x54u, 0x73u, 0x6Eu, 0x3Du, 0x20u, 0x07u, 0x1Au, 0x6Cu, 0x71u, 0x56u, 0x4Bu,
      0x18u, 0x05u, 0x22u, 0x3Fu, 0x84u, 0x99u, 0xBEu, 0xA3u, 0xF0u, 0xEDu, 0xCAu, 0xD7u,
      0x35u, 0x28u, 0x0Fu, 0x12u, 0x41u, 0x5Cu, 0x7Bu, 0x66u, 0xDDu, 0xC0u, 0xE7u, 0xFAu,
      0xA9u, 0xB4u, 0x93u, 0x8Eu, 0xF8u, 0xE5u, 0xC2u, 0xDFu, 0x8Cu, 0x91u, 0xB6u, 0xABu,
      0x10u, 0x0Du, 0x2Au, 0x37u, 0x64u, 0x79u, 0x5Eu, 0x43u, 0xB2u, 0xAFu, 0x88u, 0x95u,
      0xC6u, 0xDBu, 0xFCu, 0xE1u, 0x5Au, 0x47u, 0x60u, 0x7Du, 0x2Eu, 0x33u, 0x14u, 0x09u,
      0x7Fu, 0x62u, 0x45u, 0x58u, 0x0Bu, 0x16u, 0x31u, 0x2Cu, 0x97u, 0x8Au, 0xADu, 0xB0u,
      0xE3u, 0xFEu, 0xD9u, 0xC4u
  };
  return kCrc8Table[(uint8_t)(crc ^ byte)];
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
  return (status == SEAT_E2E_OK) || (status == SEAT_E2E_OK_SOME_LOST);
}

void seat_e2e_rx_init(seat_e2e_rx_t *rx, uint8_t max_delta) {
  rx->last_counter = 0u;
  rx->synced = false;
  uint8_t d = max_delta;
  if (d < 1u) {
    d = 1u;
  } else if (d > (uint8_t)SEAT_E2E_COUNTER_MAX) {
    d = (uint8_t)SEAT_E2E_COUNTER_MAX;
  } else {
    /* in range: kept */
  }
  rx->max_delta = d;
}

/// The sequence verdict of a frame whose length, CRC and counter range were good (see seat_e2e_check).
static seat_e2e_status_t e2e_sequence(seat_e2e_rx_t *rx, uint8_t counter) {
  seat_e2e_status_t status;
  if (rx == NULL) {
    status = SEAT_E2E_OK;
  } else if (!rx->synced) {  // first good frame: accept and synchronise
    rx->synced = true;
    rx->last_counter = counter;
    status = SEAT_E2E_OK;
  } else {
    // delta = (counter − last) mod 15, in 0…14. counter is 0…14 (the caller rejected 15) and last_counter
    // only ever holds an accepted counter, so counter + 15 − last is 1…29 (no uint8_t overflow) and one
    // conditional subtraction of 15 reduces it: no division per frame. A last_counter above 14 (no frame
    // can leave one; corrupted RAM) takes the division, with the result it always had.
    uint8_t delta;
    if (rx->last_counter <= (uint8_t)SEAT_E2E_COUNTER_MAX) {
      delta = (uint8_t)((uint8_t)(counter + SEAT_E2E_COUNTER_MODULUS) - rx->last_counter);
      if (delta >= SEAT_E2E_COUNTER_MODULUS) {
        delta = (uint8_t)(delta - SEAT_E2E_COUNTER_MODULUS);
      }
    } else {
      delta = (uint8_t)((counter + SEAT_E2E_COUNTER_MODULUS - rx->last_counter) % SEAT_E2E_COUNTER_MODULUS);
    }
    if (delta == 0u) {
      status = SEAT_E2E_ERR_REPEATED;  // state unchanged
    } else {
      rx->last_counter = counter;  // accepted or re-synchronised
      if (delta == 1u) {
        status = SEAT_E2E_OK;
      } else {
        status = (delta <= rx->max_delta) ? SEAT_E2E_OK_SOME_LOST : SEAT_E2E_ERR_WRONG_SEQ;
      }
    }
  }
  return status;
}

seat_e2e_status_t seat_e2e_check(seat_e2e_rx_t *rx, const seat_can_frame_t *frame, uint16_t data_id) {
  seat_e2e_status_t status;
  if (frame->len != SEAT_CAN_DLC) {
    status = SEAT_E2E_ERR_LENGTH;
  } else if (seat_e2e_crc(data_id, frame->data) != frame->data[0]) {
    status = SEAT_E2E_ERR_CRC;
  } else {
    const uint8_t counter = (uint8_t)(frame->data[1] & 0x0Fu);
    if (counter > SEAT_E2E_COUNTER_MAX) {
      status = SEAT_E2E_ERR_COUNTER;
    } else {
      status = e2e_sequence(rx, counter);
    }
  }
  return status;
}
