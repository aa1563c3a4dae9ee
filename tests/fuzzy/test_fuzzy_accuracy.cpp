// Fixed point vs the double exact reference, and the reference vs an independent brute-force integral.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <array>
#include <random>

#include "fuzzy.h"
#include "fuzzy_ref.h"
#include "paper_spec.hpp"

namespace {
struct ErrStats {
  double max = 0.0, sum = 0.0;
  long n = 0;
  int16_t worst_e = 0, worst_ec = 0;
  void add(int16_t e, int16_t ec) {
    const double fw = fuzzy_c_semi_q4(e, ec) / 16.0;
    const double ref = fuzzy_ref_c_semi_Nspm(e * 1e-6, ec * 1e-5);  // at the same (quantised) input
    const double d = std::fabs(fw - ref);
    if (d > max) { max = d; worst_e = e; worst_ec = ec; }
    sum += d;
    ++n;
  }
};
}  // namespace

TEST(FuzzyAccuracy, Grid401x401WithinHalfNspm) {
  ErrStats st;
  for (int i = 0; i <= 400; ++i)
    for (int j = 0; j <= 400; ++j)  // grid of the universe: e step 100 um, ec step 1.5 mm/s
      st.add(static_cast<int16_t>(-20000 + 100 * i), static_cast<int16_t>(-30000 + 150 * j));
  std::printf("[fuzzy accuracy] 401x401 grid: max |fw - ref| = %.4f N*s/m, mean = %.4f N*s/m (worst at e=%d um, "
              "ec=%d x10 um/s)\n", st.max, st.sum / st.n, st.worst_e, st.worst_ec);
  RecordProperty("grid_max_err_Nspm", std::to_string(st.max));
  RecordProperty("grid_mean_err_Nspm", std::to_string(st.sum / st.n));
  EXPECT_LE(st.max, 0.5);
}

TEST(FuzzyAccuracy, Random100kWithinHalfNspm) {
  std::mt19937_64 rng(20261214);  // seeded: deterministic
  std::uniform_int_distribution<int> de(-20000, 20000), dc(-30000, 30000);
  ErrStats st;
  for (int n = 0; n < 100000; ++n) st.add(static_cast<int16_t>(de(rng)), static_cast<int16_t>(dc(rng)));
  std::printf("[fuzzy accuracy] 100000 random points (seed 20261214): max = %.4f N*s/m, mean = %.4f N*s/m\n", st.max,
              st.sum / st.n);
  RecordProperty("random_max_err_Nspm", std::to_string(st.max));
  RecordProperty("random_mean_err_Nspm", std::to_string(st.sum / st.n));
  EXPECT_LE(st.max, 0.5);
}

TEST(FuzzyAccuracy, AnalyticCentroids) {
  // Single terms fully on: right-angled end triangles and symmetric inner triangles.
  auto only = [](int k, uint16_t w) {
    uint16_t v[5] = {0, 0, 0, 0, 0};
    v[k] = w;
    return fuzzy_defuzzify_q4(v);
  };
  EXPECT_EQ(only(0, 32768), 200u * 16u);    // S: 100 + 300/3
  EXPECT_EQ(only(4, 32768), 1400u * 16u);   // B: 1500 - 300/3
  EXPECT_EQ(only(2, 32768), 800u * 16u);    // M: symmetric
  EXPECT_EQ(only(2, 5000), 800u * 16u);     // clipped symmetric trapezoid
  // MS (100, 400, 800) fully on: centroid (a + b + c)/3 = 433.333 -> 6933.3 q4
  EXPECT_EQ(only(1, 32768), 6933u);
  // S clipped at w = 1/2: trapezoid over [100, 400]: x = 100 + 300 * (1/2 - w/2 + w^2/6 ... ) by integration:
  // area = 0.5*300*(1 - 0.25) = 112.5; moment about 100 = 300^2 * (1 - 0.125)/6 = 13125 -> 216.667
  EXPECT_EQ(only(0, 16384), 3467u);
  // two equal end sets: symmetric -> 800
  const uint16_t both[5] = {32768, 0, 0, 0, 32768};
  EXPECT_EQ(fuzzy_defuzzify_q4(both), 800u * 16u);
  const uint16_t none[5] = {0, 0, 0, 0, 0};
  EXPECT_EQ(fuzzy_defuzzify_q4(none), FUZZY_OUT_DEFAULT_Q4);
  // Corner of the universe: e = NB, ec = NB -> B fully on.
  EXPECT_EQ(fuzzy_c_semi_q4(-20000, -30000), 1400u * 16u);
  EXPECT_EQ(fuzzy_c_semi_q4(0, 0), 200u * 16u);  // Z, Z -> S
  EXPECT_NEAR(fuzzy_ref_c_semi_Nspm(0.0, 0.0), 200.0, 1e-12);
  EXPECT_NEAR(fuzzy_ref_c_semi_Nspm(0.0, 0.15), 1300.0 / 3.0, 1e-9);  // Z, PS -> MS
}

// ---- the double reference vs brute force --------------------------------------------------------------
namespace {
// Midpoint rule with n samples over the output universe, using the test's own aggregate (paper_spec.hpp).
double brute_centroid(const double c[5], const double w[5], long n) {
  const double lo = c[0], hi = c[4], h = (hi - lo) / static_cast<double>(n);
  long double a = 0, m = 0;
  for (long i = 0; i < n; ++i) {
    const double y = lo + (static_cast<double>(i) + 0.5) * h;
    const double mu = paper::aggregate(c, w, y);
    a += mu;
    m += mu * y;
  }
  return static_cast<double>(m / a);
}
}  // namespace

TEST(FuzzyReference, MatchesBruteForceIntegral) {
  const long kN = 2000000;  // >= 1e6 points
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int n = 0; n < 12; ++n) {
    double w[5];
    if (n < 6) {  // strengths of real inputs
      const double e = -0.022 + 0.044 * u(rng), ec = -0.32 + 0.64 * u(rng);
      fuzzy_ref_strengths(fuzzy_ref_default_spec(), e, ec, w);
    } else {      // arbitrary clip levels, including overlaps above and below 1/2
      for (double &x : w) x = u(rng) < 0.3 ? 0.0 : u(rng);
      w[n % 5] = std::max(w[n % 5], 0.2);
    }
    const double ref = fuzzy_ref_centroid(paper::kOutCentresNspm, w);
    const double bf = brute_centroid(paper::kOutCentresNspm, w, kN);
    const double rel = std::fabs(ref - bf) / std::fabs(bf);
    worst = std::max(worst, rel);
    EXPECT_LE(rel, 1e-6) << "case " << n << ": ref " << ref << " brute " << bf;
    for (int i = 0; i <= 1400; i += 7) {
      const double y = 100.0 + i;
      ASSERT_EQ(fuzzy_ref_aggregate(paper::kOutCentresNspm, w, y), paper::aggregate(paper::kOutCentresNspm, w, y));
    }
  }
  std::printf("[fuzzy reference] vs %ld-point midpoint integral: worst relative difference %.3g\n", kN, worst);
}

TEST(FuzzyReference, RuntimeSpec) {
  fuzzy_ref_spec_t s = *fuzzy_ref_default_spec();
  EXPECT_EQ(fuzzy_ref_spec_check(&s), 0);
  for (auto &row : s.rule)
    for (auto &r : row) r = paper::M;  // every rule -> M: the centroid is M's centre everywhere
  for (double e : {-0.03, -0.013, 0.0, 0.004, 0.02})
    for (double ec : {-0.3, -0.07, 0.0, 0.2, 0.5}) EXPECT_NEAR(fuzzy_ref_eval(&s, e, ec), 800.0, 1e-9);
  s = *fuzzy_ref_default_spec();
  s.out_centres_Nspm[0] = 0.0;  // S fully on at (Z, Z): centroid of right triangle (0, 400)
  EXPECT_NEAR(fuzzy_ref_eval(&s, 0.0, 0.0), 400.0 / 3.0, 1e-9);
  s.out_centres_Nspm[2] = 300.0;  // not increasing
  EXPECT_EQ(fuzzy_ref_spec_check(&s), -3);
  s = *fuzzy_ref_default_spec();
  s.rule[2][2] = 5;
  EXPECT_EQ(fuzzy_ref_spec_check(&s), -4);
  s = *fuzzy_ref_default_spec();
  s.e_centres_m[1] = NAN;
  EXPECT_EQ(fuzzy_ref_spec_check(&s), -1);
  EXPECT_EQ(fuzzy_ref_spec_check(nullptr), -4);
  // Inputs clamped: beyond the universe equals the bound.
  EXPECT_EQ(fuzzy_ref_c_semi_Nspm(0.5, -3.0), fuzzy_ref_c_semi_Nspm(0.02, -0.3));
  EXPECT_EQ(fuzzy_ref_c_semi_Nspm(INFINITY, -INFINITY), fuzzy_ref_c_semi_Nspm(0.02, -0.3));
  EXPECT_TRUE(std::isnan(fuzzy_ref_c_semi_Nspm(NAN, 0.0)));
  EXPECT_TRUE(std::isnan(fuzzy_ref_centroid(paper::kOutCentresNspm, std::array<double, 5>{}.data())));
}
