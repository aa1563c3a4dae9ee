/// @file app_script.c
/// Scripted application run (see app_script.h). Pure C11; all I/O goes through app_script_io_t.
#include "app_script.h"

#include <stddef.h>

#define OUT_BUF_RECORDS 64u

typedef struct {
  const app_script_io_t *io;
  uint32_t tick;
  uint32_t n_buf;
  uint8_t buf[OUT_BUF_RECORDS * APP_SCRIPT_OUT_BYTES];
  int error;
} runner_t;

static void put32(uint8_t *p, uint32_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
  p[2] = (uint8_t)(v >> 16);
  p[3] = (uint8_t)(v >> 24);
}

static uint32_t get32(const uint8_t *p) {
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

void app_script_decode_in(const uint8_t raw[APP_SCRIPT_IN_BYTES], app_script_in_t *rec) {
  rec->op = raw[0];
  rec->len = raw[1];
  rec->pad[0] = raw[2];
  rec->pad[1] = raw[3];
  rec->id = get32(raw + 4);
  for (uint32_t i = 0; i < 8u; ++i) { rec->data[i] = raw[8u + i]; }
}

void app_script_encode_out(const app_script_out_t *rec, uint8_t raw[APP_SCRIPT_OUT_BYTES]) {
  put32(raw, rec->tick);
  raw[4] = rec->kind;
  raw[5] = rec->len;
  raw[6] = (uint8_t)rec->value;
  raw[7] = (uint8_t)(rec->value >> 8);
  put32(raw + 8, rec->id);
  for (uint32_t i = 0; i < 8u; ++i) { raw[12u + i] = rec->data[i]; }
}

static void flush(runner_t *r) {
  if (r->n_buf != 0u && r->io->write(r->io->ctx, r->buf, r->n_buf * APP_SCRIPT_OUT_BYTES) != 0) {
    r->error = 2;
  }
  r->n_buf = 0u;
}

static void emit(runner_t *r, const app_script_out_t *rec) {
  app_script_encode_out(rec, r->buf + r->n_buf * APP_SCRIPT_OUT_BYTES);
  if (++r->n_buf == OUT_BUF_RECORDS) { flush(r); }
}

static uint32_t hal_now_us(void *user) { return ((runner_t *)user)->tick * 1000u; }

static bool hal_send_frame(void *user, const seat_can_frame_t *frame) {
  runner_t *r = (runner_t *)user;
  app_script_out_t o = {r->tick, APP_OUT_FRAME, frame->len, 0u, frame->id, {0}};
  for (uint32_t i = 0; i < 8u; ++i) { o.data[i] = frame->data[i]; }
  emit(r, &o);
  return true;
}

static void hal_damper_set(void *user, uint16_t c_semi_q4) {
  runner_t *r = (runner_t *)user;
  const app_script_out_t o = {r->tick, APP_OUT_DAMPER, 0u, c_semi_q4, 0u, {0}};
  emit(r, &o);
}

static void hal_watchdog_kick(void *user) {
  runner_t *r = (runner_t *)user;
  const app_script_out_t o = {r->tick, APP_OUT_KICK, 0u, 0u, 0u, {0}};
  emit(r, &o);
}

int app_script_run(const app_script_io_t *io) {
  static runner_t r;  /* static: no large frame on the emulator's stack */
  static seat_ecu_t ecu;
  r.io = io;
  r.tick = 0u;
  r.n_buf = 0u;
  r.error = 0;
  const seat_ecu_hal_t hal = {hal_now_us, hal_send_frame, hal_damper_set, hal_watchdog_kick, &r};
  if (seat_ecu_init(&ecu, &hal, NULL) != 0) { return 4; }

  uint8_t raw[APP_SCRIPT_IN_BYTES];
  for (;;) {
    const int32_t n = io->read(io->ctx, raw, APP_SCRIPT_IN_BYTES);
    if (n == 0) { break; }
    if (n != (int32_t)APP_SCRIPT_IN_BYTES) { return 1; }
    app_script_in_t rec;
    app_script_decode_in(raw, &rec);
    if (rec.op == APP_SCRIPT_END) { break; }
    if (rec.op == APP_SCRIPT_FRAME) {
      seat_can_frame_t f;
      f.id = rec.id;
      f.len = rec.len;
      for (uint32_t i = 0; i < 8u; ++i) { f.data[i] = rec.data[i]; }
      seat_ecu_on_frame(&ecu, &f);
    } else if (rec.op == APP_SCRIPT_TICK) {
      r.tick++;
      seat_ecu_tick(&ecu);
      const app_script_out_t o = {r.tick, APP_OUT_MODE, (uint8_t)seat_ecu_mode(&ecu),
                                  seat_ecu_c_semi_q4(&ecu), 0u, {0}};
      emit(&r, &o);
    } else {
      return 3;
    }
    if (r.error != 0) { return r.error; }
  }
  flush(&r);
  return r.error;
}
