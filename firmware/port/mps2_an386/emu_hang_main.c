/// @file emu_hang_main.c
/// Deliberately broken image for the ctest target.emu_harness: without arguments it never ends (the
/// runner must kill it by the timeout and report a failure); with the argument `fault` it executes an
/// undefined instruction, and the start-up's fault handler must end the emulation with status 125.
#include <stdint.h>

#include "emu_io.h"

int main(void) {
  static char cmd[128];
  char *argv[3];
  if (emu_args(cmd, sizeof cmd, argv, 3u) >= 2u && argv[1][0] == 'f') {
    __asm__ volatile("udf #0");  /* UsageFault -> HardFault (configurable faults are off) */
  }
  volatile uint32_t spins = 0u;
  for (;;) { spins = spins + 1u; }
}
