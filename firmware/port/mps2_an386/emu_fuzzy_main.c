/// @file emu_fuzzy_main.c
/// Test image 1: the fuzzy core on the emulated Cortex-M4 over a host-generated vector file.
/// Input: pairs (int16 e_um, int16 ec_10umps), little-endian. Output: one uint16 C_semi (Q12.4) per pair,
/// little-endian. Usage (semihosting args): seat_emu_fuzzy IN OUT. Exit status 0 on success.
#include <stdint.h>

#include "emu_io.h"
#include "fuzzy.h"

#define CHUNK 256u

int main(void) {
  static char cmd[512];
  char *argv[4];
  if (emu_args(cmd, sizeof cmd, argv, 4u) < 3u) {
    sh_puts("seat_emu_fuzzy: usage: seat_emu_fuzzy IN OUT (semihosting arguments)\n");
    return EMU_ERR_USAGE;
  }
  const int32_t in = sh_open(argv[1], SH_MODE_RB);
  if (in < 0) { emu_fail("seat_emu_fuzzy", "cannot open", argv[1]); return EMU_ERR_OPEN; }
  const int32_t out = sh_open(argv[2], SH_MODE_WB);
  if (out < 0) { emu_fail("seat_emu_fuzzy", "cannot create", argv[2]); return EMU_ERR_OPEN; }

  static uint8_t ibuf[CHUNK * 4u];
  static uint8_t obuf[CHUNK * 2u];
  for (;;) {
    const int32_t n = sh_read(in, ibuf, sizeof ibuf);
    if (n < 0 || (n % 4) != 0) { emu_fail("seat_emu_fuzzy", "read error/truncated pair in", argv[1]); return EMU_ERR_IO; }
    if (n == 0) { break; }
    const uint32_t pairs = (uint32_t)n / 4u;
    for (uint32_t i = 0; i < pairs; ++i) {
      const uint8_t *p = ibuf + 4u * i;
      const int16_t e = (int16_t)(uint16_t)((uint32_t)p[0] | ((uint32_t)p[1] << 8));
      const int16_t ec = (int16_t)(uint16_t)((uint32_t)p[2] | ((uint32_t)p[3] << 8));
      const uint16_t c = fuzzy_c_semi_q4(e, ec);
      obuf[2u * i] = (uint8_t)c;
      obuf[2u * i + 1u] = (uint8_t)(c >> 8);
    }
    if (sh_write(out, obuf, 2u * pairs) != 0) { emu_fail("seat_emu_fuzzy", "write error", argv[2]); return EMU_ERR_IO; }
  }
  (void)sh_close(in);
  return sh_close(out) == 0 ? EMU_OK : EMU_ERR_IO;
}
