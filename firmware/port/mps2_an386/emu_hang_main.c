/// @file emu_hang_main.c
/// A deliberately hung image: the ctest target.emu_harness proves that the runner kills it by the
/// timeout and reports a failure (a hung test image must never pass).
#include <stdint.h>

int main(void) {
  volatile uint32_t spins = 0u;
  for (;;) { spins = spins + 1u; }
}
