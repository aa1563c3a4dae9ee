/// @file emu_app_main.c
/// Test image 2: the seat ECU application on the emulated Cortex-M4 through a scripted frame sequence
/// (app_script.h). Usage (semihosting args): seat_emu_app SCRIPT OUT. Exit status 0 on success.
#include <stdint.h>

#include "app_script.h"
#include "emu_io.h"

static int32_t io_read(void *ctx, void *buf, uint32_t len) { return sh_read(*(int32_t *)ctx, buf, len); }
static int32_t io_write(void *ctx, const void *buf, uint32_t len) {
  return sh_write(((int32_t *)ctx)[1], buf, len);
}

int main(void) {
  static char cmd[512];
  char *argv[4];
  if (emu_args(cmd, sizeof cmd, argv, 4u) < 3u) {
    sh_puts("seat_emu_app: usage: seat_emu_app SCRIPT OUT (semihosting arguments)\n");
    return EMU_ERR_USAGE;
  }
  int32_t fds[2];
  fds[0] = sh_open(argv[1], SH_MODE_RB);
  if (fds[0] < 0) { emu_fail("seat_emu_app", "cannot open", argv[1]); return EMU_ERR_OPEN; }
  fds[1] = sh_open(argv[2], SH_MODE_WB);
  if (fds[1] < 0) { emu_fail("seat_emu_app", "cannot create", argv[2]); return EMU_ERR_OPEN; }
  const app_script_io_t io = {io_read, io_write, fds};
  const int rc = app_script_run(&io);
  (void)sh_close(fds[0]);
  if (sh_close(fds[1]) != 0) { return EMU_ERR_IO; }
  if (rc != 0) {
    char b[12];
    sh_puts("seat_emu_app: scripted run failed, code ");
    sh_puts(sh_utoa((uint32_t)rc, b));
    sh_puts("\n");
    return EMU_ERR_RUN;
  }
  return EMU_OK;
}
