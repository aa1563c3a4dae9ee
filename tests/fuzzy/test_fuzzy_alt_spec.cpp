// The generated-table path for a spec other than the paper's (tests/fuzzy/alt_spec.fcl: non-uniform,
// asymmetric partitions, output centres 120/337.5/901/1150.0625/1600 N*s/m, another rule table), as an
// optimised FCL would produce: fuzzy.c compiled against tables fuzzygen generated at build time
// (fuzzy_core_alt) vs the double reference evaluated with the same spec at run time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "fuzzy.h"  // the copy beside the alt tables
#include "fuzzy_ref.h"

namespace {
// Typed in from alt_spec.fcl (independent of fuzzygen).
constexpr double kE[5] = {-0.025, -0.012, 0.001, 0.0075, 0.018};
constexpr double kEc[5] = {-0.32, -0.1, -0.02, 0.12, 0.28};
constexpr double kOut[5] = {120.0, 337.5, 901.0, 1150.0625, 1600.0};

fuzzy_ref_spec_t alt_spec() {
  fuzzy_ref_spec_t s{};
  for (int k = 0; k < 5; ++k) {
    s.e_centres_m[k] = kE[k];
    s.ec_centres_mps[k] = kEc[k];
    s.out_centres_Nspm[k] = kOut[k];
  }
  const uint8_t rule[5][5] = FUZZY_RULE_INIT;  // the table the alt firmware runs (checked below)
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) s.rule[j][i] = rule[j][i];
  return s;
}
}  // namespace

TEST(FuzzyAltSpec, GeneratedSpecMatchesTheFcl) {
  const double e[5] = FUZZY_SPEC_E_CENTRES_M, ec[5] = FUZZY_SPEC_EC_CENTRES_MPS, o[5] = FUZZY_SPEC_OUT_CENTRES_NSPM;
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(e[k], kE[k]);
    EXPECT_EQ(ec[k], kEc[k]);
    EXPECT_EQ(o[k], kOut[k]);
    EXPECT_EQ(fuzzy_table_out.centre_q4[k], static_cast<uint16_t>(kOut[k] * 16));
  }
  // alt_spec.fcl rule n has consequent (paper's + n) mod 5; spot checks typed from the file:
  EXPECT_EQ(fuzzy_rule[0][0], 0u);  // RULE 1: e NB, ec NB -> S
  EXPECT_EQ(fuzzy_rule[2][2], 3u);  // RULE 13: e Z, ec Z -> MB
  EXPECT_EQ(fuzzy_rule[4][4], 4u);  // RULE 25: e PB, ec PB -> B
  EXPECT_EQ(FUZZY_E_MIN_UM, -25000);
  EXPECT_EQ(FUZZY_EC_MAX_10UMPS, 28000);
}

TEST(FuzzyAltSpec, FixedPointMatchesTheReference) {
  const fuzzy_ref_spec_t s = alt_spec();
  ASSERT_EQ(fuzzy_ref_spec_check(&s), 0);
  double max = 0, sum = 0;
  long n = 0;
  auto check = [&](int32_t e, int32_t ec) {
    const double fw = fuzzy_c_semi_q4(static_cast<int16_t>(e), static_cast<int16_t>(ec)) / 16.0;
    const double ref = fuzzy_ref_eval(&s, e * 1e-6, ec * 1e-5);
    max = std::max(max, std::fabs(fw - ref));
    sum += std::fabs(fw - ref);
    ++n;
  };
  for (int i = 0; i <= 400; ++i)
    for (int j = 0; j <= 400; ++j)
      check(-25000 + (43000 * i) / 400, -32000 + (60000 * j) / 400);
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<int> de(-27000, 20000), dc(-32768, 30000);
  for (int k = 0; k < 100000; ++k) check(de(rng), dc(rng));
  std::printf("[fuzzy alt spec] %ld points: max |fw - ref| = %.4f N*s/m, mean = %.4f N*s/m\n", n, max, sum / n);
  EXPECT_LE(max, 0.5);
}

TEST(FuzzyAltSpec, MembershipsPartitionAndOutputRange) {
  const uint32_t lo_ok = static_cast<uint32_t>(std::lround((120.0 + 217.5 / 3) * 16));       // 3080
  const uint32_t hi_ok = static_cast<uint32_t>(std::lround((1600.0 - 449.9375 / 3) * 16));   // 23200
  for (int32_t x = -32768; x <= 32767; ++x) {
    uint32_t se = 0, sc = 0;
    for (unsigned t = 0; t < 5; ++t) {
      se += fuzzy_membership_e_uq1_15(static_cast<int16_t>(x), t);
      sc += fuzzy_membership_ec_uq1_15(static_cast<int16_t>(x), t);
    }
    ASSERT_EQ(se, 32768u) << x;
    ASSERT_EQ(sc, 32768u) << x;
  }
  for (int32_t e = -32768; e <= 32767; e += 7)
    for (int32_t ec = -32768; ec <= 32767; ec += 211) {
      const uint32_t c = fuzzy_c_semi_q4(static_cast<int16_t>(e), static_cast<int16_t>(ec));
      ASSERT_GE(c, lo_ok) << e << " " << ec;
      ASSERT_LE(c, hi_ok) << e << " " << ec;
    }
}
