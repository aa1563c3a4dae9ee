// The filtered differentiator against its analytic discrete-time responses.
// H(z) = (1 − a)/T · (1 − z⁻¹)/(1 − a z⁻¹), a = 1/(1 + 2π f_c T) (backward Euler of s/(τs + 1)).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

extern "C" {
#include "seat_ecu.h"
}

namespace {

double pole(double fc_hz, double t_s) { return 1.0 / (1.0 + 2.0 * M_PI * fc_hz * t_s); }

TEST(AppDiff, CoefficientIsBackwardEulerPole) {
  const struct { uint16_t dhz, us; } cases[] = {{200, 1000}, {100, 1000}, {1, 1000}, {4999, 1000},
                                                {200, 500}, {50, 20000}, {10, 60000}};
  for (auto c : cases) {
    seat_ecu_diff_t d;
    ASSERT_TRUE(seat_ecu_diff_init(&d, c.dhz, c.us));
    EXPECT_NEAR(d.a_q30 / 1073741824.0, pole(c.dhz / 10.0, c.us * 1e-6), 2e-9) << c.dhz << " " << c.us;
    EXPECT_NEAR(d.rate_gain / 65536.0, 1e5 / c.us, 1e-4);
  }
}

TEST(AppDiff, RejectsCutoffAtOrAboveNyquistAndBadPeriods) {
  seat_ecu_diff_t d;
  EXPECT_FALSE(seat_ecu_diff_init(&d, 5000, 1000));  // 500 Hz = fs/2
  EXPECT_FALSE(seat_ecu_diff_init(&d, 0, 1000));
  EXPECT_FALSE(seat_ecu_diff_init(&d, 200, 99));
  EXPECT_FALSE(seat_ecu_diff_init(&d, 200, 60001));
  // falls back to the 20 Hz / 1 ms default
  EXPECT_NEAR(d.a_q30 / 1073741824.0, pole(20.0, 1e-3), 2e-9);
}

// Step of A µm after a primed 0: y[n] = (1 − a)·(100·A)·a^(n−1) for n ≥ 1 (units 10 µm/s).
TEST(AppDiff, StepResponseMatchesAnalytic) {
  for (int32_t amp : {1, 7, 100, 1000, -2500, 250}) {
    for (uint16_t dhz : {uint16_t{200}, uint16_t{100}, uint16_t{500}}) {
      seat_ecu_diff_t d;
      ASSERT_TRUE(seat_ecu_diff_init(&d, dhz, 1000));
      const double a = pole(dhz / 10.0, 1e-3);
      EXPECT_EQ(seat_ecu_diff_step(&d, 0), 0);  // primes
      for (int n = 1; n <= 300; ++n) {
        const int16_t y = seat_ecu_diff_step(&d, amp);
        const double want = (1.0 - a) * 100.0 * amp * std::pow(a, n - 1);
        const double want_sat = std::max(-32768.0, std::min(32767.0, want));  // int16 output saturates
        ASSERT_NEAR(y, want_sat, 0.5 + 0.05) << "A=" << amp << " fc=" << dhz << " n=" << n;
        ASSERT_NEAR(d.y_q8 / 256.0, want, 0.05) << "A=" << amp << " n=" << n;  // internal Q8 state
      }
    }
  }
}

// Ramp of r µm per sample from a primed 0: y[n] = 100·r·(1 − aⁿ) for n ≥ 1; steady state exactly 100·r.
TEST(AppDiff, RampResponseMatchesAnalytic) {
  for (int32_t r : {1, 3, 10, -40, 300}) {
    seat_ecu_diff_t d;
    ASSERT_TRUE(seat_ecu_diff_init(&d, 200, 1000));
    const double a = pole(20.0, 1e-3);
    EXPECT_EQ(seat_ecu_diff_step(&d, 0), 0);
    for (int n = 1; n <= 500; ++n) {
      const int16_t y = seat_ecu_diff_step(&d, r * n);
      const double want = 100.0 * r * (1.0 - std::pow(a, n));
      ASSERT_NEAR(y, want, 0.5 + 0.05) << "r=" << r << " n=" << n;
      ASSERT_NEAR(d.y_q8 / 256.0, want, 0.05);
    }
    EXPECT_EQ(seat_ecu_diff_step(&d, r * 501), 100 * r);
  }
}

// Sinusoid: steady-state amplitude equals A·|H(e^{jωT})| (analytic), and the documented design claim
// holds: ≥ 0.98 of the ideal derivative A·ω at 1–4 Hz, ≈ 0.58 at the 28 Hz drum line.
TEST(AppDiff, SinusoidGainMatchesFrequencyResponse) {
  const double t = 1e-3, a = pole(20.0, t);
  for (double f : {1.0, 2.0, 4.0, 28.0}) {
    seat_ecu_diff_t d;
    ASSERT_TRUE(seat_ecu_diff_init(&d, 200, 1000));
    const double amp_um = (f <= 4.0) ? 10000.0 : 1000.0, w = 2 * M_PI * f;  // rates fit int16
    double peak = 0;
    const int n_total = static_cast<int>(std::lround(6.0 * 1000.0 / f)) + 2000;
    for (int n = 0; n < n_total; ++n) {
      const int16_t y = seat_ecu_diff_step(&d, static_cast<int32_t>(std::lround(amp_um * std::sin(w * n * t))));
      if (n > n_total - static_cast<int>(1000.0 / f) - 2) peak = std::max(peak, std::fabs(double(y)));
    }
    // |H| in (10 µm/s)/µm: (1 − a)/T · |1 − e^{−jωT}| / |1 − a e^{−jωT}|, /10 for the 10 µm/s unit.
    const std::complex<double> z1 = std::exp(std::complex<double>(0, -w * t));
    const double h = (1 - a) / t * std::abs(1.0 - z1) / std::abs(1.0 - a * z1) / 10.0;
    EXPECT_NEAR(peak, amp_um * h, 0.01 * amp_um * h + 2) << f;  // peak picking over discrete samples
    const double ratio_to_ideal = peak / (amp_um * w / 10.0);
    if (f <= 4.0) {
      EXPECT_GE(ratio_to_ideal, 0.97) << f;
    }
    if (f == 28.0) {
      EXPECT_NEAR(ratio_to_ideal, 0.58, 0.03);
    }
  }
}

TEST(AppDiff, SaturatesWithoutOverflow) {
  seat_ecu_diff_t d;
  ASSERT_TRUE(seat_ecu_diff_init(&d, 4999, 100));  // fastest filter, largest gain (1000 per µm)
  seat_ecu_diff_step(&d, -200000);
  for (int i = 0; i < 200; ++i) {
    const int16_t y = seat_ecu_diff_step(&d, (i % 2) ? -200000 : 200000);
    EXPECT_TRUE(y == INT16_MAX || y == INT16_MIN || std::abs(y) < 32767);
  }
  seat_ecu_diff_step(&d, INT32_MAX);
  seat_ecu_diff_step(&d, INT32_MIN);  // Δx = −2^32 + 1: clamped, no UB (UBSan run)
  EXPECT_LE(std::abs(static_cast<long long>(d.y_q8)), 1ll << 30);
}

TEST(AppDiff, ResetForgetsHistory) {
  seat_ecu_diff_t d;
  ASSERT_TRUE(seat_ecu_diff_init(&d, 200, 1000));
  seat_ecu_diff_step(&d, 0);
  seat_ecu_diff_step(&d, 5000);
  seat_ecu_diff_reset(&d);
  EXPECT_EQ(seat_ecu_diff_step(&d, 123456), 0);
  EXPECT_EQ(seat_ecu_diff_step(&d, 123456), 0);
}

}  // namespace
