/// @file emu_bench_main.c
/// Bench image (tools/bench target): counts the instructions of single calls on the emulated Cortex-M4
/// with qemu `-icount shift=S` and SysTick (icount.c). Writes text lines to OUT:
///   calib NAME ARG COUNTS       known-length callees (stub = 1, nop10 = 10, loop n = 2n + 2 instructions)
///   fuzzy E EC COUNTS           one fuzzy_c_semi_q4(E, EC) call per vector of VECTORS
///   frame TICK COUNTS           one seat_ecu_on_frame() call of the script
///   tick TICK MODE NFRAMES COUNTS  one seat_ecu_tick() call (NFRAMES frames it sent)
///   driver NAME COUNTS          the STM32F405 bxCAN driver (can_bxcan.c, built against RAM stand-ins for
///                               its registers): RX interrupt for one frame, can_poll_rx, can_send
/// COUNTS are raw SysTick counts (40 ns each); tools/bench.d/target converts them with the shift and
/// subtracts the harness overhead measured with the stub. The application runs with a minimal HAL (store
/// the frame in a mailbox slot, store the damper value), like the MCU port's register writes.
/// Usage (semihosting args): seat_emu_bench VECTORS|- SCRIPT|- OUT
#include <stdint.h>

#include "emu_io.h"
#include "icount.h"
#include "fuzzy.h"
#include "app_script.h"
#ifdef STM32_REGS_FAKE
#include "can_bxcan.h"
#include "stm32f4_regs.h"
#endif

static int32_t g_out = -1;
static char g_line[4096];
static uint32_t g_len;

static void out_flush(void) {
  if (g_len != 0u && sh_write(g_out, g_line, g_len) != 0) { sh_exit(EMU_ERR_IO); }
  g_len = 0u;
}

static void out_str(const char *s) {
  while (*s != '\0') {
    if (g_len == sizeof g_line) { out_flush(); }
    g_line[g_len++] = *s++;
  }
}

static void out_u32(uint32_t v) {
  char b[12];
  out_str(sh_utoa(v, b));
}

static void out_i32(int32_t v) {
  if (v < 0) { out_str("-"); out_u32((uint32_t)0 - (uint32_t)v); } else { out_u32((uint32_t)v); }
}

static void calibrate(void) {
  static const struct { const char *name; uint32_t arg; } cases[] = {
      {"stub", 0u}, {"nop10", 0u}, {"loop", 1u}, {"loop", 7u}, {"loop", 100u}, {"loop", 1000u}};
  for (uint32_t rep = 0; rep < 3u; ++rep) {
    for (uint32_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
      uintptr_t fn = (uintptr_t)&icount_stub;
      if (cases[i].name[0] == 'n') { fn = (uintptr_t)&icount_nop10; }
      if (cases[i].name[0] == 'l') { fn = (uintptr_t)&icount_loop; }
      const uint32_t c = icount_call2(fn, cases[i].arg, 0u);
      out_str("calib "); out_str(cases[i].name); out_str(" "); out_u32(cases[i].arg); out_str(" ");
      out_u32(c); out_str("\n");
    }
  }
}

static int bench_fuzzy(const char *path) {
  const int32_t fd = sh_open(path, SH_MODE_RB);
  if (fd < 0) { emu_fail("seat_emu_bench", "cannot open", path); return EMU_ERR_OPEN; }
  static uint8_t buf[1024];
  for (;;) {
    const int32_t n = sh_read(fd, buf, sizeof buf);
    if (n < 0 || (n % 4) != 0) { return EMU_ERR_IO; }
    if (n == 0) { break; }
    for (uint32_t i = 0; i < (uint32_t)n; i += 4u) {
      const int16_t e = (int16_t)(uint16_t)((uint32_t)buf[i] | ((uint32_t)buf[i + 1u] << 8));
      const int16_t ec = (int16_t)(uint16_t)((uint32_t)buf[i + 2u] | ((uint32_t)buf[i + 3u] << 8));
      /* AAPCS: narrow arguments are passed sign-extended to 32 bits. */
      const uint32_t c = icount_call2((uintptr_t)&fuzzy_c_semi_q4, (uint32_t)(int32_t)e, (uint32_t)(int32_t)ec);
      out_str("fuzzy "); out_i32(e); out_str(" "); out_i32(ec); out_str(" "); out_u32(c); out_str("\n");
    }
  }
  (void)sh_close(fd);
  return EMU_OK;
}

static struct {
  uint32_t tick;
  uint32_t sent;
  seat_can_frame_t mailbox[3];
  uint16_t damper_q4;
  uint32_t kicks;
} g_hal;

static uint32_t hal_now_us(void *user) { (void)user; return g_hal.tick * 1000u; }
static bool hal_send_frame(void *user, const seat_can_frame_t *frame) {
  (void)user;
  g_hal.mailbox[g_hal.sent % 3u] = *frame;
  g_hal.sent++;
  return true;
}
static void hal_damper_set(void *user, uint16_t c_semi_q4) { (void)user; g_hal.damper_q4 = c_semi_q4; }
static void hal_watchdog_kick(void *user) { (void)user; g_hal.kicks++; }

static int bench_app(const char *path) {
  static seat_ecu_t ecu;
  const seat_ecu_hal_t hal = {hal_now_us, hal_send_frame, hal_damper_set, hal_watchdog_kick, 0};
  if (seat_ecu_init(&ecu, &hal, 0) != 0) { return EMU_ERR_RUN; }
  const int32_t fd = sh_open(path, SH_MODE_RB);
  if (fd < 0) { emu_fail("seat_emu_bench", "cannot open", path); return EMU_ERR_OPEN; }
  uint8_t raw[APP_SCRIPT_IN_BYTES];
  for (;;) {
    const int32_t n = sh_read(fd, raw, APP_SCRIPT_IN_BYTES);
    if (n == 0) { break; }
    if (n != (int32_t)APP_SCRIPT_IN_BYTES) { return EMU_ERR_IO; }
    app_script_in_t rec;
    app_script_decode_in(raw, &rec);
    if (rec.op == APP_SCRIPT_END) { break; }
    if (rec.op == APP_SCRIPT_FRAME) {
      static seat_can_frame_t f;
      f.id = rec.id;
      f.len = rec.len;
      for (uint32_t i = 0; i < 8u; ++i) { f.data[i] = rec.data[i]; }
      const uint32_t c = icount_call2((uintptr_t)&seat_ecu_on_frame, (uint32_t)(uintptr_t)&ecu,
                                      (uint32_t)(uintptr_t)&f);
      out_str("frame "); out_u32(g_hal.tick); out_str(" "); out_u32(c); out_str("\n");
    } else if (rec.op == APP_SCRIPT_TICK) {
      g_hal.tick++;
      const uint32_t sent0 = g_hal.sent;
      const uint32_t c = icount_call2((uintptr_t)&seat_ecu_tick, (uint32_t)(uintptr_t)&ecu, 0u);
      out_str("tick "); out_u32(g_hal.tick); out_str(" "); out_u32((uint32_t)seat_ecu_mode(&ecu));
      out_str(" "); out_u32(g_hal.sent - sent0); out_str(" "); out_u32(c); out_str("\n");
    } else {
      return EMU_ERR_IO;
    }
  }
  (void)sh_close(fd);
  return EMU_OK;
}

#ifdef STM32_REGS_FAKE
/* RAM stand-ins for the STM32 registers the driver touches (stm32f4_regs.h, STM32_REGS_FAKE). */
rcc_regs_t stm32_fake_rcc;
gpio_regs_t stm32_fake_gpiob;
can_regs_t stm32_fake_can1;
nvic_regs_t stm32_fake_nvic;

static void bench_driver(void) {
  static const uint32_t ids[] = {0x100u};
  (void)can_init(BXCAN_1MBIT, ids, 1u);
  static seat_can_frame_t f;
  for (uint32_t rep = 0; rep < 3u; ++rep) {
    CAN1->RX[0].RIR = 0x100u << 21;
    CAN1->RX[0].RDTR = 8u;
    CAN1->RX[0].RDLR = 0x04030201u;
    CAN1->RX[0].RDHR = 0x08070605u;
    CAN1->RF0R = 1u; /* one frame pending; the driver's release write clears it in RAM */
    uint32_t c = icount_call2((uintptr_t)&CAN1_RX0_IRQHandler, 0u, 0u);
    out_str("driver rx_isr "); out_u32(c); out_str("\n");
    c = icount_call2((uintptr_t)&can_poll_rx, (uint32_t)(uintptr_t)&f, 0u);
    out_str("driver poll_rx "); out_u32(c); out_str("\n");
    CAN1->TSR = CAN_TSR_TME_ALL; /* all mailboxes empty */
    c = icount_call2((uintptr_t)&can_send, (uint32_t)(uintptr_t)&f, 0u);
    out_str("driver send "); out_u32(c); out_str("\n");
  }
}
#endif

int main(void) {
  static char cmd[512];
  char *argv[5];
  if (emu_args(cmd, sizeof cmd, argv, 5u) < 4u) {
    sh_puts("seat_emu_bench: usage: seat_emu_bench VECTORS|- SCRIPT|- OUT (semihosting arguments)\n");
    return EMU_ERR_USAGE;
  }
  g_out = sh_open(argv[3], SH_MODE_WB);
  if (g_out < 0) { emu_fail("seat_emu_bench", "cannot create", argv[3]); return EMU_ERR_OPEN; }
  icount_init();
  calibrate();
#ifdef STM32_REGS_FAKE
  bench_driver();
#endif
  int rc = EMU_OK;
  if (rc == EMU_OK && argv[1][0] != '-') { rc = bench_fuzzy(argv[1]); }
  if (rc == EMU_OK && argv[2][0] != '-') { rc = bench_app(argv[2]); }
  out_flush();
  (void)sh_close(g_out);
  return rc;
}
