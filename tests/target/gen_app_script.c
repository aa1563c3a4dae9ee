/// @file gen_app_script.c
/// Writes the scripted frame sequence of test image 2 (format: firmware/port/mps2_an386/app_script.h).
/// Frames are built with seat_protocol's sender-side helpers, exactly as the height sensor / plant sends
/// them; the faults are injected by editing the finished frames. Deterministic (integer arithmetic only).
///
/// Phases (tick numbers are 1-based, one sensor frame before each tick unless said otherwise):
///   A    1..300  normal samples: two-tone deflection (2 Hz, 8 mm + 7 Hz, 1.5 mm) -> INIT -> NORMAL
///   B  301..340  silence (no frames)                                   -> FAILSAFE (sensor timeout)
///   C  341..500  normal samples again                                   -> NORMAL (recovery after K)
///   D  501..620  every 7th frame a bad CRC, one DLC 7, one repeated and one jumping alive counter
///   E  621..640  implausible deflection (150 mm, beyond the stroke)     -> FAILSAFE (sensor fault)
///   F  641..900  normal samples, one tick with two frames, one without -> NORMAL
/// Usage: seat_target_gen_script OUT.bin
#include <stdint.h>
#include <stdio.h>

#include "app_script.h"
#include "seat_protocol.h"

static FILE *g_out;
static uint16_t g_seq;
static uint8_t g_counter;

static void put_record(uint8_t op, const seat_can_frame_t *f) {
  uint8_t raw[APP_SCRIPT_IN_BYTES] = {0};
  raw[0] = op;
  if (f != NULL) {
    raw[1] = f->len;
    for (int i = 0; i < 4; ++i) { raw[4 + i] = (uint8_t)(f->id >> (8 * i)); }
    for (int i = 0; i < 8; ++i) { raw[8 + i] = f->data[i]; }
  }
  if (fwrite(raw, 1, sizeof raw, g_out) != sizeof raw) {
    perror("seat_target_gen_script");
    _Exit(4);
  }
}

/* Integer sine: sin(2*pi*k/n) * 2^14 by a 256-entry quarter table is overkill; use a parabola
   approximation (|err| < 0.06) - it only has to look like a vibration, both sides run the same frames. */
static int32_t isin_q14(uint32_t k, uint32_t n) {
  const int64_t x = (int64_t)((k % n) * 65536u / n); /* 0..65535 = one period */
  const int64_t h = x < 32768 ? x : x - 32768;        /* half period */
  const int64_t y = 4 * h * (32768 - h) / 65536;      /* 0..16384 */
  return (int32_t)(x < 32768 ? y : -y);
}

static int32_t deflection_um(uint32_t tick) {
  return (8000 * isin_q14(tick, 500u) + 1500 * isin_q14(tick, 143u)) / 16384;
}

static seat_can_frame_t next_frame(int32_t defl_um) {
  seat_can_frame_t f;
  seat_sensor_frame_build(&f, defl_um, g_seq, g_counter);
  g_seq++;
  g_counter = seat_e2e_counter_next(g_counter);
  return f;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s OUT.bin\n", argv[0]);
    return 2;
  }
  g_out = fopen(argv[1], "wb");
  if (g_out == NULL) { perror(argv[1]); return 3; }
  for (uint32_t t = 1; t <= 900u; ++t) {
    const int silent = (t >= 301u && t <= 340u) || t == 700u;
    if (!silent) {
      seat_can_frame_t f = next_frame(t >= 621u && t <= 640u ? 150000 : deflection_um(t));
      if (t >= 501u && t <= 620u && t % 7u == 0u) { f.data[0] ^= 0x5Au; }  /* bad CRC */
      if (t == 555u) { f.len = 7u; }                                      /* bad DLC */
      put_record(APP_SCRIPT_FRAME, &f);
      if (t == 580u) { put_record(APP_SCRIPT_FRAME, &f); }               /* repeated counter */
      if (t == 600u) {                                                    /* jumping counter */
        for (int k = 0; k < 5; ++k) { (void)next_frame(0); }
        f = next_frame(deflection_um(t));
        put_record(APP_SCRIPT_FRAME, &f);
      }
      if (t == 800u) {                                                    /* two samples in one tick */
        f = next_frame(deflection_um(t));
        put_record(APP_SCRIPT_FRAME, &f);
      }
    }
    put_record(APP_SCRIPT_TICK, NULL);
  }
  put_record(APP_SCRIPT_END, NULL);
  return fclose(g_out) == 0 ? 0 : 4;
}
