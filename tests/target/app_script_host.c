/// @file app_script_host.c
/// Host twin of test image 2 (firmware/port/mps2_an386/emu_app_main.c): the same scripted runner
/// (app_script.c) and the application compiled for the host. Usage: seat_target_app_host SCRIPT OUT.
#include <stdint.h>
#include <stdio.h>

#include "app_script.h"

static int32_t io_read(void *ctx, void *buf, uint32_t len) {
  return (int32_t)fread(buf, 1, len, ((FILE **)ctx)[0]);
}
static int32_t io_write(void *ctx, const void *buf, uint32_t len) {
  return fwrite(buf, 1, len, ((FILE **)ctx)[1]) == len ? 0 : -1;
}

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: %s SCRIPT.bin OUT.bin\n", argv[0]);
    return 2;
  }
  FILE *f[2];
  f[0] = fopen(argv[1], "rb");
  if (f[0] == NULL) { perror(argv[1]); return 3; }
  f[1] = fopen(argv[2], "wb");
  if (f[1] == NULL) { perror(argv[2]); fclose(f[0]); return 3; }
  const app_script_io_t io = {io_read, io_write, f};
  const int rc = app_script_run(&io);
  fclose(f[0]);
  if (fclose(f[1]) != 0) { return 4; }
  if (rc != 0) { fprintf(stderr, "%s: scripted run failed, code %d\n", argv[0], rc); return 5; }
  return 0;
}
