// Every row of firmware/app/STATE_MACHINE.md at its exact tick (1-based tick numbers, one sample per tick).
#include <gtest/gtest.h>

#include <string>

#include "ecu_harness.hpp"

namespace {

constexpr uint16_t kFailsafe = SEAT_ECU_DEFAULT_FAILSAFE_C_SEMI_Q4;

struct Params { uint16_t n, k; };

class StateMachine : public ::testing::TestWithParam<Params> {
 protected:
  seat_ecu_config_t cfg() const {
    seat_ecu_config_t c;
    seat_ecu_config_default(&c);
    c.sensor_timeout_ticks = GetParam().n;
    c.recovery_samples = GetParam().k;
    return c;
  }
  /// Runs the start-up until NORMAL (K ticks), checking INIT before.
  static void start(Harness &h, uint16_t k) {
    for (uint16_t t = 1; t < k; ++t) ASSERT_EQ(h.step(1000), SEAT_MODE_INIT) << "tick " << t;
    ASSERT_EQ(h.step(1000), SEAT_MODE_NORMAL) << "tick " << k;
  }
};

TEST_P(StateMachine, StartupInitToNormalAtTickK) {
  const auto c = cfg();
  Harness h(&c);
  ASSERT_EQ(h.init_rc, 0);
  EXPECT_EQ(seat_ecu_mode(&h.ecu), SEAT_MODE_INIT);
  start(h, c.recovery_samples);
  const auto cmds = h.commands();
  ASSERT_EQ(cmds.size(), c.recovery_samples);
  for (size_t i = 0; i + 1 < cmds.size(); ++i) {
    EXPECT_EQ(cmds[i].mode, SEAT_MODE_INIT);
    EXPECT_EQ(cmds[i].c_semi_q4, kFailsafe);  // INIT commands the failsafe damping
  }
  EXPECT_EQ(cmds.back().mode, SEAT_MODE_NORMAL);  // the transition tick already commands fuzzy output
  EXPECT_EQ(cmds.back().c_semi_q4, fuzzy_c_semi_q4(1000, 0));
}

TEST_P(StateMachine, TimeoutAfterExactlyNTicksAndRecoveryAfterExactlyK) {
  const auto c = cfg();
  Harness h(&c);
  start(h, c.recovery_samples);  // last sample at tick t0 = K
  for (uint16_t i = 1; i <= c.sensor_timeout_ticks; ++i) {
    ASSERT_EQ(h.idle(), SEAT_MODE_NORMAL) << "t0+" << i;  // holding the last sample
  }
  EXPECT_EQ(h.counters().sensor_timeouts, 0u);
  ASSERT_EQ(h.idle(), SEAT_MODE_FAILSAFE) << "t0+N+1";
  EXPECT_EQ(h.counters().sensor_timeouts, 1u);
  EXPECT_EQ(h.commands().back().c_semi_q4, kFailsafe);
  EXPECT_EQ(h.commands().back().mode, SEAT_MODE_FAILSAFE);
  for (int i = 0; i < 37; ++i) ASSERT_EQ(h.idle(), SEAT_MODE_FAILSAFE);
  EXPECT_EQ(h.counters().sensor_timeouts, 1u);  // one event, counted once
  // Samples resume at tick t1: FAILSAFE for t1 … t1+K−2, NORMAL at t1+K−1.
  for (uint16_t i = 0; i + 1 < c.recovery_samples; ++i) ASSERT_EQ(h.step(-500), SEAT_MODE_FAILSAFE) << i;
  ASSERT_EQ(h.step(-500), SEAT_MODE_NORMAL);
  EXPECT_EQ(h.commands().back().c_semi_q4, fuzzy_c_semi_q4(-500, 0));  // rate restarted, no spike
}

TEST_P(StateMachine, TimeoutFromInitWhenNoSensorEverArrives) {
  const auto c = cfg();
  Harness h(&c);
  for (uint16_t i = 1; i <= c.sensor_timeout_ticks; ++i) ASSERT_EQ(h.idle(), SEAT_MODE_INIT);
  ASSERT_EQ(h.idle(), SEAT_MODE_FAILSAFE);
  EXPECT_EQ(h.counters().sensor_timeouts, 1u);
}

TEST_P(StateMachine, ImplausibleSampleFailsafeAtThatTickAndLatchesUntilRecovery) {
  auto c = cfg();
  c.status_period_ticks = 1;  // a status frame every tick shows the latch
  Harness h(&c);
  start(h, c.recovery_samples);
  ASSERT_EQ(h.step(c.defl_limit_um), SEAT_MODE_NORMAL);  // exactly at the limit: plausible
  ASSERT_EQ(h.step(-c.defl_limit_um), SEAT_MODE_NORMAL);
  ASSERT_EQ(h.step(c.defl_limit_um + 1), SEAT_MODE_FAILSAFE);
  EXPECT_EQ(h.counters().implausible_samples, 1u);
  EXPECT_TRUE(h.statuses().back().fault_bits & SEAT_FAULT_SENSOR_IMPLAUSIBLE);
  EXPECT_EQ(h.commands().back().c_semi_q4, kFailsafe);
  // The implausible sample is not used: the answered sequence number stays at the last valid one.
  EXPECT_EQ(h.commands().back().answered_seq, static_cast<uint16_t>(h.seq - 2));
  for (uint16_t i = 1; i < c.recovery_samples; ++i) {
    ASSERT_EQ(h.step(2000), SEAT_MODE_FAILSAFE) << i;
    EXPECT_TRUE(h.statuses().back().fault_bits & SEAT_FAULT_SENSOR_IMPLAUSIBLE);
  }
  ASSERT_EQ(h.step(2000), SEAT_MODE_NORMAL);  // tick t+K
  EXPECT_FALSE(h.statuses().back().fault_bits & SEAT_FAULT_SENSOR_IMPLAUSIBLE);
}

TEST_P(StateMachine, RejectedFrameDuringRecoveryRestartsTheCountOfK) {
  const auto c = cfg();
  Harness h(&c);
  for (uint16_t i = 1; i + 1 < c.recovery_samples; ++i) ASSERT_EQ(h.step(0), SEAT_MODE_INIT);
  // K−2 valid samples so far (if K ≥ 2). A frame with a bad CRC now:
  seat_can_frame_t bad = h.next_frame(0);
  bad.data[4] ^= 0x01;
  h.frame(bad);
  ASSERT_EQ(h.idle(), SEAT_MODE_INIT);
  EXPECT_EQ(h.counters().crc_errors, 1u);
  for (uint16_t i = 1; i < c.recovery_samples; ++i) ASSERT_EQ(h.step(0), SEAT_MODE_INIT) << i;
  ASSERT_EQ(h.step(0), SEAT_MODE_NORMAL);
}

TEST_P(StateMachine, PersistentBadCrcLeadsToTimeoutAtNPlusOne) {
  const auto c = cfg();
  Harness h(&c);
  start(h, c.recovery_samples);
  for (uint16_t i = 1; i <= c.sensor_timeout_ticks; ++i) {
    seat_can_frame_t bad = h.next_frame(0);
    bad.data[0] ^= 0xFF;
    h.frame(bad);
    ASSERT_EQ(h.idle(), SEAT_MODE_NORMAL) << i;
  }
  seat_can_frame_t bad = h.next_frame(0);
  bad.data[0] ^= 0xFF;
  h.frame(bad);
  ASSERT_EQ(h.idle(), SEAT_MODE_FAILSAFE);
  EXPECT_EQ(h.counters().crc_errors, c.sensor_timeout_ticks + 1u);
}

TEST_P(StateMachine, ImplausibleInInitAndDuringRecoveryRestartsK) {
  const auto c = cfg();
  Harness h(&c);
  ASSERT_EQ(h.step(0), c.recovery_samples == 1 ? SEAT_MODE_NORMAL : SEAT_MODE_INIT);
  ASSERT_EQ(h.step(-c.defl_limit_um - 1), SEAT_MODE_FAILSAFE);  // INIT (or NORMAL) x E3 -> FAILSAFE
  // Recovery interrupted by another implausible sample: FAILSAFE x E3 stays FAILSAFE, the count restarts.
  for (uint16_t i = 1; i < c.recovery_samples; ++i) ASSERT_EQ(h.step(0), SEAT_MODE_FAILSAFE) << i;
  ASSERT_EQ(h.step(c.defl_limit_um + 1), SEAT_MODE_FAILSAFE);
  for (uint16_t i = 1; i < c.recovery_samples; ++i) ASSERT_EQ(h.step(0), SEAT_MODE_FAILSAFE) << i;
  ASSERT_EQ(h.step(0), SEAT_MODE_NORMAL);
  EXPECT_EQ(h.counters().implausible_samples, 2u);
  EXPECT_EQ(h.counters().sensor_timeouts, 0u);
}

INSTANTIATE_TEST_SUITE_P(Configs, StateMachine,
                         ::testing::Values(Params{SEAT_ECU_DEFAULT_SENSOR_TIMEOUT_TICKS,
                                                  SEAT_ECU_DEFAULT_RECOVERY_SAMPLES},
                                           Params{3, 5}, Params{1, 2}, Params{25, 1}),
                         [](const ::testing::TestParamInfo<Params> &info) {
                           return "N" + std::to_string(info.param.n) + "_K" + std::to_string(info.param.k);
                         });

// ------------------------------------------------------------------- alive counter at the application ----

TEST(AppE2e, CounterWrapAcceptedRepeatAndJumpRejected) {
  Harness h;
  h.counter = 12;  // start near the wrap
  for (int i = 0; i < 5; ++i) h.step(100);  // counters 12,13,14,0,1: all accepted
  EXPECT_EQ(h.counters().rx_sensor_ok, 5u);
  EXPECT_EQ(h.counters().counter_errors, 0u);
  // Repeat: same frame twice.
  const seat_can_frame_t f = h.next_frame(100);
  h.frame(f);
  h.frame(f);
  h.tick();
  EXPECT_EQ(h.counters().rx_sensor_ok, 6u);
  EXPECT_EQ(h.counters().repeated_counters, 1u);
  // One lost (delta 2): accepted (default max_counter_delta 2).
  (void)h.next_frame(100);
  h.step(100);
  EXPECT_EQ(h.counters().rx_sensor_ok, 7u);
  EXPECT_EQ(h.counters().lost_frames, 1u);
  // Jump by 3: rejected; the next consecutive frame is accepted again (re-sync).
  (void)h.next_frame(100);
  (void)h.next_frame(100);
  h.step(100);
  EXPECT_EQ(h.counters().rx_sensor_ok, 7u);
  EXPECT_EQ(h.counters().jumped_counters, 1u);
  h.step(100);
  EXPECT_EQ(h.counters().rx_sensor_ok, 8u);
  // Invalid counter 15 (CRC recomputed so only the counter is wrong).
  seat_can_frame_t g = h.next_frame(100);
  g.data[1] = static_cast<uint8_t>(g.data[1] | 0x0F);
  g.data[0] = seat_e2e_crc(SEAT_E2E_DATA_ID_SENSOR, g.data);
  h.frame(g);
  EXPECT_EQ(h.counters().counter_errors, 3u);
  // Bad length.
  seat_can_frame_t s = h.next_frame(100);
  s.len = 7;
  h.frame(s);
  EXPECT_EQ(h.counters().length_errors, 1u);
  EXPECT_EQ(h.counters().rx_sensor_ok, 8u);
}

TEST(AppE2e, MaxCounterDeltaOneRejectsAnyLoss) {
  seat_ecu_config_t c;
  seat_ecu_config_default(&c);
  c.max_counter_delta = 1;
  Harness h(&c);
  h.step(0);
  (void)h.next_frame(0);
  h.step(0);
  EXPECT_EQ(h.counters().jumped_counters, 1u);
  EXPECT_EQ(h.counters().rx_sensor_ok, 1u);
}

}  // namespace
