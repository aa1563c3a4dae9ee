/// @file fuzzy_vectors_host.c
/// Host twin of test image 1 (firmware/port/mps2_an386/emu_fuzzy_main.c): the SAME file formats, the
/// fuzzy core compiled for the host. Usage: seat_target_fuzzy_host IN OUT.
#include <stdint.h>
#include <stdio.h>

#include "fuzzy.h"

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: %s VECTORS.bin OUT.bin\n", argv[0]);
    return 2;
  }
  FILE *in = fopen(argv[1], "rb");
  if (in == NULL) { perror(argv[1]); return 3; }
  FILE *out = fopen(argv[2], "wb");
  if (out == NULL) { perror(argv[2]); fclose(in); return 3; }
  uint8_t p[4];
  size_t n;
  while ((n = fread(p, 1, 4, in)) == 4) {
    const int16_t e = (int16_t)(uint16_t)((uint32_t)p[0] | ((uint32_t)p[1] << 8));
    const int16_t ec = (int16_t)(uint16_t)((uint32_t)p[2] | ((uint32_t)p[3] << 8));
    const uint16_t c = fuzzy_c_semi_q4(e, ec);
    const uint8_t o[2] = {(uint8_t)c, (uint8_t)(c >> 8)};
    if (fwrite(o, 1, 2, out) != 2) { perror(argv[2]); return 4; }
  }
  fclose(in);
  if (n != 0) { fprintf(stderr, "%s: truncated pair at the end\n", argv[1]); return 4; }
  return fclose(out) == 0 ? 0 : 4;
}
