/// @file sil_bus_lcm_map.c
/// DBC frame <-> LCM mirror type (firmware/protocol/seat_bus.lcm) for the LCM transport.
/// The LCM types carry every signal's RAW value, CRC and alive counter included, so frame -> LCM ->
/// frame is bit-exact for every bit that belongs to a signal (the cantools codec packs unused bits as 0;
/// the SIL's fault injector therefore corrupts only signal bytes). Packing/unpacking is the cantools
/// generated codec (firmware/protocol/generated/seat_can.c); the LCM marshalling is lcm-gen's.
#include "sil_bus_lcm_map.h"

#include "generated/seat_can.h"
#include "seat_lcm_seat_damper_cmd.h"
#include "seat_lcm_seat_ecu_counters.h"
#include "seat_lcm_seat_ecu_status.h"
#include "seat_lcm_seat_sensor.h"
#include "seat_protocol.h"

#include <string.h>

// One pair of converters per message. C = cantools struct name stem, L = lcm-gen type, COPY_TO/COPY_FROM
// copy the fields (with the explicit narrowing casts -Wconversion asks for; ranges are the DBC's).
#define SIL_MAP_PAIR(NAME, C, L, COPY_TO, COPY_FROM, ID)                                                  \
    static int NAME##_to_lcm(const seat_can_frame_t *f, uint8_t *buf, int maxlen) {                      \
        struct seat_can_##C##_t c;                                                                        \
        if (seat_can_##C##_unpack(&c, f->data, f->len) != 0) {                                            \
            return -1;                                                                                    \
        }                                                                                                 \
        L m;                                                                                              \
        memset(&m, 0, sizeof m);                                                                          \
        COPY_TO;                                                                                          \
        return L##_encode(buf, 0, maxlen, &m);                                                            \
    }                                                                                                     \
    static int NAME##_from_lcm(const void *buf, int len, seat_can_frame_t *f) {                           \
        L m;                                                                                              \
        if (L##_decode(buf, 0, len, &m) < 0) {                                                            \
            return -1;                                                                                    \
        }                                                                                                 \
        struct seat_can_##C##_t c;                                                                        \
        memset(&c, 0, sizeof c);                                                                          \
        COPY_FROM;                                                                                        \
        L##_decode_cleanup(&m);                                                                           \
        memset(f, 0, sizeof *f);                                                                          \
        if (seat_can_##C##_pack(f->data, &c, sizeof f->data) != 8) {                                      \
            return -1;                                                                                    \
        }                                                                                                 \
        f->id = (ID);                                                                                     \
        f->len = 8u;                                                                                      \
        return 0;                                                                                         \
    }

SIL_MAP_PAIR(sensor, seat_sensor, seat_lcm_seat_sensor,
             (m.crc = c.crc, m.alive_counter = (int8_t)c.alive_counter, m.deflection_raw = c.deflection,
              m.sample_seq = c.sample_seq),
             (c.crc = (uint8_t)m.crc, c.alive_counter = (uint8_t)m.alive_counter, c.deflection = m.deflection_raw,
              c.sample_seq = (uint16_t)m.sample_seq), SEAT_CAN_ID_SENSOR)

SIL_MAP_PAIR(cmd, seat_damper_cmd, seat_lcm_seat_damper_cmd,
             (m.crc = c.crc, m.alive_counter = (int8_t)c.alive_counter, m.ecu_mode = (int8_t)c.ecu_mode,
              m.c_semi_raw = c.c_semi, m.answered_seq = c.answered_seq),
             (c.crc = (uint8_t)m.crc, c.alive_counter = (uint8_t)m.alive_counter, c.ecu_mode = (uint8_t)m.ecu_mode,
              c.c_semi = (uint16_t)m.c_semi_raw, c.answered_seq = (uint16_t)m.answered_seq), SEAT_CAN_ID_DAMPER_CMD)

SIL_MAP_PAIR(status, seat_ecu_status, seat_lcm_seat_ecu_status,
             (m.crc = c.crc, m.alive_counter = (int8_t)c.alive_counter, m.ecu_mode = (int8_t)c.ecu_mode,
              m.fault_bits = c.fault_bits, m.fw_version_major = c.fw_version_major,
              m.fw_version_minor = c.fw_version_minor, m.spec_hash = c.spec_hash,
              m.fw_version_patch = c.fw_version_patch),
             (c.crc = (uint8_t)m.crc, c.alive_counter = (uint8_t)m.alive_counter, c.ecu_mode = (uint8_t)m.ecu_mode,
              c.fault_bits = (uint8_t)m.fault_bits, c.fw_version_major = (uint8_t)m.fw_version_major,
              c.fw_version_minor = (uint8_t)m.fw_version_minor, c.spec_hash = (uint16_t)m.spec_hash,
              c.fw_version_patch = (uint8_t)m.fw_version_patch), SEAT_CAN_ID_ECU_STATUS)

SIL_MAP_PAIR(counters, seat_ecu_counters, seat_lcm_seat_ecu_counters,
             (m.crc = c.crc, m.alive_counter = (int8_t)c.alive_counter, m.crc_errors = c.crc_errors,
              m.length_errors = c.length_errors, m.counter_errors = c.counter_errors,
              m.sensor_timeouts = c.sensor_timeouts, m.implausible_samples = c.implausible_samples,
              m.tick_overruns = c.tick_overruns),
             (c.crc = (uint8_t)m.crc, c.alive_counter = (uint8_t)m.alive_counter, c.crc_errors = (uint8_t)m.crc_errors,
              c.length_errors = (uint8_t)m.length_errors, c.counter_errors = (uint8_t)m.counter_errors,
              c.sensor_timeouts = (uint8_t)m.sensor_timeouts, c.implausible_samples = (uint8_t)m.implausible_samples,
              c.tick_overruns = (uint8_t)m.tick_overruns), SEAT_CAN_ID_ECU_COUNTERS)

const sil_lcm_map_entry_t sil_lcm_map[] = {
    {SEAT_CAN_ID_SENSOR, SEAT_LCM_CHANNEL_SENSOR, SIL_ROLE_PLANT, sensor_to_lcm, sensor_from_lcm},
    {SEAT_CAN_ID_DAMPER_CMD, SEAT_LCM_CHANNEL_DAMPER_CMD, SIL_ROLE_ECU, cmd_to_lcm, cmd_from_lcm},
    {SEAT_CAN_ID_ECU_STATUS, SEAT_LCM_CHANNEL_ECU_STATUS, SIL_ROLE_ECU, status_to_lcm, status_from_lcm},
    {SEAT_CAN_ID_ECU_COUNTERS, SEAT_LCM_CHANNEL_ECU_COUNTERS, SIL_ROLE_ECU, counters_to_lcm, counters_from_lcm},
};
const unsigned sil_lcm_map_count = sizeof sil_lcm_map / sizeof sil_lcm_map[0];
