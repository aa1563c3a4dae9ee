/// @file app_script.h
/// Scripted run of the seat ECU application, shared by the emulator test image (emu_app_main.c) and its
/// host twin (tests/target/app_script_host.c): the same script file in, the same record file out, so
/// the ctest can compare target and host bit for bit.
///
/// Script file: a sequence of 16-byte records (little-endian), see app_script_in_t:
///   op 1 FRAME: hand {id, len, data} to seat_ecu_on_frame();
///   op 2 TICK:  advance the lockstep clock by 1000 us and call seat_ecu_tick();
///   op 0 END   (or end of file).
/// Output file: a sequence of 20-byte records, see app_script_out_t, one per HAL call the application
/// makes (send_frame, damper_set, watchdog_kick) plus one MODE record after every tick.
#ifndef SEAT_APP_SCRIPT_H
#define SEAT_APP_SCRIPT_H

#include <stdint.h>

#include "seat_ecu.h"

/// Script opcodes.
enum { APP_SCRIPT_END = 0, APP_SCRIPT_FRAME = 1, APP_SCRIPT_TICK = 2 };

/// One script record, 16 bytes on file (little-endian fields).
typedef struct {
  uint8_t op;       ///< APP_SCRIPT_*
  uint8_t len;      ///< FRAME: DLC as sent (may be wrong on purpose: the app must reject it)
  uint8_t pad[2];   ///< 0
  uint32_t id;      ///< FRAME: CAN identifier
  uint8_t data[8];  ///< FRAME: payload
} app_script_in_t;

/// Output record kinds.
enum { APP_OUT_FRAME = 'F', APP_OUT_DAMPER = 'D', APP_OUT_KICK = 'W', APP_OUT_MODE = 'M' };

/// One output record, 20 bytes on file (little-endian fields).
typedef struct {
  uint32_t tick;     ///< index of the tick during (or after, for MODE) which the call happened
  uint8_t kind;      ///< APP_OUT_*
  uint8_t len;       ///< FRAME: DLC; MODE: seat_ecu_mode()
  uint16_t value;    ///< DAMPER: c_semi_q4; MODE: seat_ecu_c_semi_q4()
  uint32_t id;       ///< FRAME: CAN identifier
  uint8_t data[8];   ///< FRAME: payload
} app_script_out_t;

/// Byte sizes on file.
#define APP_SCRIPT_IN_BYTES 16u
#define APP_SCRIPT_OUT_BYTES 20u

/// Where the runner reads the script and writes the records.
typedef struct {
  /// Read up to @p len bytes; return the number read (0 at the end), negative on error.
  int32_t (*read)(void *ctx, void *buf, uint32_t len);
  /// Write @p len bytes; return 0 on success.
  int32_t (*write)(void *ctx, const void *buf, uint32_t len);
  void *ctx;  ///< passed to read/write
} app_script_io_t;

/// Run the whole script with the default configuration.
/// @return 0 on success; 1 read error or truncated record; 2 write error; 3 bad opcode;
///         4 seat_ecu_init failed.
int app_script_run(const app_script_io_t *io);

/// Decode a 16-byte script record.
void app_script_decode_in(const uint8_t raw[APP_SCRIPT_IN_BYTES], app_script_in_t *rec);
/// Encode an output record into 20 bytes.
void app_script_encode_out(const app_script_out_t *rec, uint8_t raw[APP_SCRIPT_OUT_BYTES]);

#endif
