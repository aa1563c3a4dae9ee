// Application behaviour besides the state machine: the control output equals the fuzzy core, frames,
// 10 Hz status, counters, overruns, configuration checks, determinism.
#include <gtest/gtest.h>

#include <random>

#include "ecu_harness.hpp"

namespace {

void run_to_normal(Harness &h, int32_t defl) {
  for (int i = 0; i < 1000 && seat_ecu_mode(&h.ecu) != SEAT_MODE_NORMAL; ++i) h.step(defl);
  ASSERT_EQ(seat_ecu_mode(&h.ecu), SEAT_MODE_NORMAL);
}

// Constant deflection: after settling the rate is exactly 0, so C_semi must be fuzzy(e, 0) with e = d − offset.
TEST(AppControl, CSemiEqualsFuzzyCoreForConstantDeflection) {
  for (int32_t offset : {0, 1500, -30000}) {
    seat_ecu_config_t c;
    seat_ecu_config_default(&c);
    c.defl_offset_um = offset;
    for (int32_t d : {0, 1, -1, 5000, -5000, 19999, 20000, 25000, -99000, 12345}) {
      Harness h(&c);
      run_to_normal(h, d);
      for (int i = 0; i < 20; ++i) h.step(d);
      const int32_t e = d - offset;
      const int16_t e16 = static_cast<int16_t>(std::max(-32768, std::min(32767, e)));
      EXPECT_EQ(seat_ecu_c_semi_q4(&h.ecu), fuzzy_c_semi_q4(e16, 0)) << d << " " << offset;
      EXPECT_EQ(h.fake.damper.back(), fuzzy_c_semi_q4(e16, 0));
      EXPECT_EQ(h.commands().back().c_semi_q4, fuzzy_c_semi_q4(e16, 0));
    }
  }
}

// Ramp of r µm per 1 ms sample = r mm/s = 100·r in 10 µm/s: the settled rate is exactly 100·r and every
// NORMAL tick's command equals the fuzzy core at (e = current deflection, ec = 100·r).
TEST(AppControl, CSemiEqualsFuzzyCoreOnRamps) {
  for (int32_t r : {1, -1, 7, -25, 100, 300, -300, 400}) {
    Harness h;
    int32_t x = (r > 0) ? -50000 : 50000;  // 250 samples of |r| ≤ 400 stay inside ±100 mm
    for (int i = 0; i < 150; ++i) {  // NORMAL after 50; a^100 < 1e-5: the differentiator has settled
      h.step(x);
      x += r;
    }
    ASSERT_EQ(seat_ecu_mode(&h.ecu), SEAT_MODE_NORMAL);
    for (int i = 0; i < 100; ++i) {
      const int32_t now = x;
      h.step(now);
      x += r;
      const int16_t ec = static_cast<int16_t>(std::max(-32768, std::min(32767, 100 * r)));
      ASSERT_EQ(h.ecu.ec_10umps, ec) << r;
      ASSERT_EQ(h.fake.damper.back(), fuzzy_c_semi_q4(static_cast<int16_t>(std::max(-32768, std::min(32767, now))), ec))
          << "r=" << r << " x=" << now;
    }
  }
}

// Random deflection sequences: in NORMAL the command is always fuzzy_c_semi_q4 of the app's (e, ec), and
// ec equals an independently run differentiator over the same samples.
TEST(AppControl, CSemiEqualsFuzzyCoreOnRandomMotion) {
  Harness h;
  seat_ecu_diff_t ref;
  ASSERT_TRUE(seat_ecu_diff_init(&ref, SEAT_ECU_DEFAULT_EC_CUTOFF_DHZ, SEAT_ECU_DEFAULT_TICK_PERIOD_US));
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 300.0);
  double x = 0;
  for (int i = 0; i < 5000; ++i) {
    x = 0.995 * x + noise(rng);
    const int32_t d = static_cast<int32_t>(std::lround(30.0 * std::sin(i * 0.0157) * 1000 + x));
    h.step(d);
    const int16_t ec = seat_ecu_diff_step(&ref, d);
    ASSERT_EQ(h.ecu.ec_10umps, ec);
    if (seat_ecu_mode(&h.ecu) == SEAT_MODE_NORMAL) {
      const int16_t e = static_cast<int16_t>(std::max(-32768, std::min(32767, d)));
      ASSERT_EQ(h.fake.damper.back(), fuzzy_c_semi_q4(e, ec)) << i;
    }
  }
  EXPECT_EQ(seat_ecu_mode(&h.ecu), SEAT_MODE_NORMAL);
}

// A lost sample must not produce a rate spike: the differentiator re-synchronises across the gap.
TEST(AppControl, LostSampleDoesNotSpikeTheRate) {
  Harness h;
  int32_t x = 0;
  for (int i = 0; i < 300; ++i) { h.step(x); x += 10; }
  ASSERT_EQ(h.ecu.ec_10umps, 1000);
  (void)h.next_frame(x);  // lost on the bus
  x += 10;
  h.step(x);
  EXPECT_EQ(h.ecu.ec_10umps, 1000);  // held, not 2000
  x += 10;
  h.step(x);
  EXPECT_EQ(h.ecu.ec_10umps, 1000);
  EXPECT_EQ(h.counters().lost_frames, 1u);
}

TEST(AppFrames, CommandEveryTickAnswersTheNewestSampleWithValidE2e) {
  Harness h;
  seat_e2e_rx_t rx;
  seat_e2e_rx_init(&rx, 1);
  for (int i = 0; i < 40; ++i) {
    h.step(i);
    const seat_can_frame_t &f = h.fake.tx.back();
    ASSERT_EQ(f.id, SEAT_CAN_ID_DAMPER_CMD);
    seat_damper_cmd_msg_t m{};
    ASSERT_EQ(seat_damper_cmd_frame_decode(&rx, &f, &m), SEAT_E2E_OK) << i;  // counter +1, wraps 14 -> 0
    EXPECT_EQ(m.answered_seq, i);
    EXPECT_EQ(m.alive_counter, i % 15);
  }
  EXPECT_EQ(h.fake.damper.size(), 40u);
  EXPECT_EQ(h.fake.kicks, 40);
}

TEST(AppFrames, StatusAndCountersAt10HzWithVersionHashAndWrappingCounters) {
  Harness h;
  for (int t = 1; t <= 1000; ++t) {
    if (t % 2 == 0) {
      seat_can_frame_t bad = h.next_frame(0);  // every other tick a bad-CRC frame …
      bad.data[2] ^= 0x80;
      h.frame(bad);
    }
    h.step(0);  // … and a good one
    const size_t want = static_cast<size_t>(t / 100);
    ASSERT_EQ(h.statuses().size(), want) << t;
    ASSERT_EQ(h.counter_frames().size(), want) << t;
  }
  const auto st = h.statuses();
  const auto ct = h.counter_frames();
  seat_e2e_rx_t rx;
  seat_e2e_rx_init(&rx, 1);
  for (size_t i = 0; i < st.size(); ++i) {
    EXPECT_EQ(st[i].spec_hash, FUZZY_SPEC_HASH16);
    EXPECT_EQ(st[i].fw_major, SEAT_ECU_FW_VERSION_MAJOR);
    EXPECT_EQ(st[i].fw_minor, SEAT_ECU_FW_VERSION_MINOR);
    EXPECT_EQ(st[i].fw_patch, SEAT_ECU_FW_VERSION_PATCH);
    EXPECT_EQ(st[i].alive_counter, i % 15);
    EXPECT_TRUE(st[i].fault_bits & SEAT_FAULT_E2E_CRC);
    // 50 bad frames per 100 ticks; the low 8 bits of the running count.
    EXPECT_EQ(ct[i].crc_errors, static_cast<uint8_t>(50 * (i + 1)));
  }
  // The bad frames also break the valid streak (K = 50 consecutive): never NORMAL.
  EXPECT_EQ(st.back().mode, SEAT_MODE_INIT);
  EXPECT_EQ(h.counters().crc_errors, 500u);
  // The frames themselves sit at ticks 100, 200, … right after that tick's command.
  int ticks = 0;
  for (const auto &f : h.fake.tx) {
    if (f.id == SEAT_CAN_ID_DAMPER_CMD) ++ticks;
    if (f.id == SEAT_CAN_ID_ECU_STATUS) {
      EXPECT_EQ(ticks % 100, 0);
    }
  }
}

TEST(AppFrames, PeriodFaultBitsClearAfterReport) {
  Harness h;
  run_to_normal(h, 0);
  for (int i = 0; i < 100; ++i) h.step(0);  // at least one clean full period
  ASSERT_FALSE(h.statuses().empty());
  EXPECT_EQ(h.statuses().back().fault_bits, 0);
  EXPECT_EQ(h.statuses().back().mode, SEAT_MODE_NORMAL);
  seat_can_frame_t s = h.next_frame(0);
  s.len = 3;
  h.frame(s);
  for (int i = 0; i < 100; ++i) h.step(0);
  EXPECT_EQ(h.statuses().back().fault_bits, SEAT_FAULT_E2E_LENGTH);
  for (int i = 0; i < 100; ++i) h.step(0);
  EXPECT_EQ(h.statuses().back().fault_bits, 0);
  EXPECT_EQ(h.counter_frames().back().length_errors, 1);
}

TEST(AppFrames, TimeoutBitActiveInStatus) {
  Harness h;
  run_to_normal(h, 0);
  for (int i = 0; i < 200; ++i) h.idle();
  EXPECT_TRUE(h.statuses().back().fault_bits & SEAT_FAULT_SENSOR_TIMEOUT);
  EXPECT_EQ(h.statuses().back().mode, SEAT_MODE_FAILSAFE);
  EXPECT_EQ(h.counter_frames().back().sensor_timeouts, 1);
}

TEST(AppFrames, ForeignFramesAreIgnored) {
  Harness h;
  run_to_normal(h, 0);
  const uint16_t c0 = seat_ecu_c_semi_q4(&h.ecu);
  seat_can_frame_t f;
  seat_damper_cmd_msg_t m = {100, 1, 0, 0};
  seat_damper_cmd_frame_build(&f, &m);
  h.frame(f);
  f.id = 0x7FF;
  h.frame(f);
  h.tick();
  EXPECT_EQ(h.counters().ignored_frames, 2u);
  EXPECT_EQ(seat_ecu_c_semi_q4(&h.ecu), c0);
  EXPECT_EQ(seat_ecu_mode(&h.ecu), SEAT_MODE_NORMAL);
}

TEST(AppFrames, TxFailureIsCountedAndFlagged) {
  Harness h;
  h.fake.tx_ok = false;
  for (int i = 0; i < 99; ++i) h.step(0);
  EXPECT_EQ(h.counters().tx_failures, 99u);
  h.fake.tx_ok = true;
  h.step(0);
  EXPECT_TRUE(h.statuses().back().fault_bits & SEAT_FAULT_TX_FAILED);
}

TEST(AppOverrun, LateAndLongTicksAreCounted) {
  Harness h(nullptr, /*clock=*/true);
  h.fake.advance_per_call = 0;
  for (int i = 0; i < 10; ++i) { h.fake.now += 1000; h.step(0); }
  EXPECT_EQ(h.counters().tick_overruns, 0u);
  h.fake.now += 1500;  // exactly period + tolerance: not late
  h.step(0);
  EXPECT_EQ(h.counters().tick_overruns, 0u);
  h.fake.now += 1501;  // late
  h.step(0);
  EXPECT_EQ(h.counters().tick_overruns, 1u);
  h.fake.now += 1000;
  h.fake.advance_per_call = 1001;  // body takes 1001 µs: too long
  h.step(0);
  EXPECT_EQ(h.counters().tick_overruns, 2u);
  h.fake.advance_per_call = 0;
  h.fake.now += 1000;
  h.step(0);  // start-to-start was 1001 + 1000 > 1500: the previous tick's length made this one late
  EXPECT_EQ(h.counters().tick_overruns, 3u);
}

TEST(AppOverrun, NoClockMeansNoOverrunAccounting) {
  Harness h;  // now_us == NULL (lockstep without wall clock)
  for (int i = 0; i < 500; ++i) h.step(0);
  EXPECT_EQ(h.counters().tick_overruns, 0u);
  EXPECT_EQ(h.counters().ticks, 500u);
}

TEST(AppConfig, DefaultsAreValidAndEachBadFieldIsNamed) {
  seat_ecu_config_t c;
  seat_ecu_config_default(&c);
  EXPECT_EQ(seat_ecu_config_check(&c), 0);
  EXPECT_EQ(c.sensor_timeout_ticks, 10);
  EXPECT_EQ(c.recovery_samples, 50);
  EXPECT_EQ(c.ec_cutoff_dHz, 200);
  EXPECT_EQ(c.failsafe_c_semi_q4, 12800);
  struct Bad { int field; void (*mutate)(seat_ecu_config_t *); };
  const Bad bad[] = {
      {1, [](seat_ecu_config_t *x) { x->sensor_timeout_ticks = 0; }},
      {1, [](seat_ecu_config_t *x) { x->sensor_timeout_ticks = 60001; }},
      {2, [](seat_ecu_config_t *x) { x->recovery_samples = 0; }},
      {3, [](seat_ecu_config_t *x) { x->max_counter_delta = 0; }},
      {3, [](seat_ecu_config_t *x) { x->max_counter_delta = 15; }},
      {4, [](seat_ecu_config_t *x) { x->defl_limit_um = 0; }},
      {4, [](seat_ecu_config_t *x) { x->defl_limit_um = 200001; }},
      {5, [](seat_ecu_config_t *x) { x->defl_offset_um = -200001; }},
      {6, [](seat_ecu_config_t *x) { x->failsafe_c_semi_q4 = 48001; }},
      {7, [](seat_ecu_config_t *x) { x->ec_cutoff_dHz = 0; }},
      {7, [](seat_ecu_config_t *x) { x->ec_cutoff_dHz = 5000; }},
      {8, [](seat_ecu_config_t *x) { x->tick_period_us = 99; }},
      {9, [](seat_ecu_config_t *x) { x->status_period_ticks = 0; }},
  };
  for (const Bad &b : bad) {
    seat_ecu_config_t x = c;
    b.mutate(&x);
    EXPECT_EQ(seat_ecu_config_check(&x), b.field);
    Harness h(&x);
    EXPECT_EQ(h.init_rc, -(10 + b.field));
    EXPECT_EQ(h.ecu.cfg.sensor_timeout_ticks, SEAT_ECU_DEFAULT_SENSOR_TIMEOUT_TICKS);  // defaults used
  }
  seat_ecu_t e;
  EXPECT_EQ(seat_ecu_init(&e, nullptr, nullptr), -1);
  seat_ecu_hal_t hal{};
  EXPECT_EQ(seat_ecu_init(&e, &hal, nullptr), -1);
}

TEST(AppConfig, FailsafeValueIsConfigurable) {
  seat_ecu_config_t c;
  seat_ecu_config_default(&c);
  c.failsafe_c_semi_q4 = 1600;
  Harness h(&c);
  h.tick();
  EXPECT_EQ(h.fake.damper.back(), 1600);
}

// Same frames and ticks → bit-identical outputs (two instances, random script with faults).
TEST(AppDeterminism, SameInputsGiveIdenticalOutputs) {
  Harness a, b;
  std::mt19937 rng(99);
  for (int i = 0; i < 20000; ++i) {
    const uint32_t r = rng();
    const int32_t d = static_cast<int32_t>(r % 60001) - 30000;
    seat_can_frame_t f = a.next_frame(d);
    (void)b.next_frame(d);
    if (r % 97 == 0) f.data[3] ^= 0x04;
    if (r % 89 != 0) { a.frame(f); b.frame(f); }
    if (r % 53 != 0) { a.tick(); b.tick(); }
  }
  ASSERT_EQ(a.fake.tx.size(), b.fake.tx.size());
  for (size_t i = 0; i < a.fake.tx.size(); ++i) {
    ASSERT_EQ(0, memcmp(&a.fake.tx[i], &b.fake.tx[i], sizeof(seat_can_frame_t))) << i;
  }
  EXPECT_EQ(a.fake.damper, b.fake.damper);
  EXPECT_GT(a.counters().crc_errors, 0u);
}

}  // namespace
