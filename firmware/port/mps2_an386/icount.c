/// @file icount.c
/// Instruction-counting harness for the emulator bench image (see icount.h).
///
/// With qemu's `-icount shift=S` every guest instruction advances virtual time by exactly 2^S ns, and the
/// Cortex-M SysTick (processor clock, 25 MHz on MPS2 = 40 ns per count) counts virtual time. The harness
/// reads SysTick CVR, calls the function under test once, reads CVR again; the instructions in between
/// are a fixed overhead plus the callee's. tools/bench.d/target subtracts the overhead measured with
/// icount_stub (one instruction, `bx lr`) and checks the method on the known-length callees below
/// before it trusts any figure. Naked functions: the instruction sequences are exactly as written.
#include "icount.h"

__attribute__((naked)) uint32_t icount_call2(uintptr_t fn, uint32_t a, uint32_t b) {
  (void)fn; (void)a; (void)b;
  __asm__ volatile(
      "push {r4, r5, r6, lr}\n"
      "mov r4, r0\n"
      "ldr r5, =0xE000E018\n" /* SYST_CVR */
      "mov r0, r1\n"
      "mov r1, r2\n"
      "ldr r6, [r5]\n"        /* t0 */
      "blx r4\n"
      "ldr r1, [r5]\n"        /* t1 */
      "subs r0, r6, r1\n"     /* SysTick counts down */
      "bic r0, r0, #0xFF000000\n"
      "pop {r4, r5, r6, pc}\n"
      ".ltorg\n");
}

/* 1 instruction. */
__attribute__((naked)) uint32_t icount_stub(uint32_t a, uint32_t b) {
  (void)a; (void)b;
  __asm__ volatile("bx lr\n");
}

/* 10 instructions: 9 nops + bx lr. */
__attribute__((naked)) uint32_t icount_nop10(uint32_t a, uint32_t b) {
  (void)a; (void)b;
  __asm__ volatile(".rept 9\n nop\n .endr\n bx lr\n");
}

/* 2n + 2 instructions for n >= 1: mov, n x {subs, bne}, bx lr. */
__attribute__((naked)) uint32_t icount_loop(uint32_t n, uint32_t b) {
  (void)n; (void)b;
  __asm__ volatile(
      "mov r2, r0\n"
      "1: subs r2, r2, #1\n"
      "bne 1b\n"
      "bx lr\n");
}

void icount_init(void) {
  volatile uint32_t *const syst = (volatile uint32_t *)0xE000E010u; /* CSR, RVR, CVR */
  syst[0] = 0u;
  syst[1] = 0x00FFFFFFu; /* reload: full 24 bits */
  syst[2] = 0u;          /* any write clears CVR */
  syst[0] = 5u;          /* ENABLE | CLKSOURCE = processor clock, no interrupt */
}
