/// @file icount.h
/// Instruction counting on the emulated Cortex-M4 (qemu `-icount shift=S`, SysTick as the clock):
/// see icount.c for the method and tools/bench.d/target for the calibration against known loops.
#ifndef SEAT_ICOUNT_H
#define SEAT_ICOUNT_H

#include <stdint.h>

/// Start SysTick free-running on the processor clock (no interrupt).
void icount_init(void);
/// Call the function at address @p fn once with r0 = @p a, r1 = @p b (any AAPCS function of up to two
/// word-sized arguments; its return value is discarded). Pass `(uintptr_t)&function`.
/// @return the SysTick counts elapsed (modulo 2^24, 40 ns each on MPS2).
uint32_t icount_call2(uintptr_t fn, uint32_t a, uint32_t b);
/// Known-length callees for the calibration: 1 instruction, 10 instructions, 2n+2 instructions.
uint32_t icount_stub(uint32_t a, uint32_t b);
uint32_t icount_nop10(uint32_t a, uint32_t b);
uint32_t icount_loop(uint32_t n, uint32_t b);

#endif
