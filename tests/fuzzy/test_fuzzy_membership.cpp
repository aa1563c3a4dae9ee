// Memberships (fixed point): centres, feet, between, outside the universe; the partition sums to 1.
#include <gtest/gtest.h>

#include <cmath>

#include "fuzzy.h"
#include "paper_spec.hpp"

namespace {
constexpr uint32_t kOne = 32768u;  // 1.0 in UQ1.15

// Expected UQ1.15 membership from the paper's centres, computed in double and rounded.
uint32_t expected_uq1_15(const int32_t c[5], int k, int32_t x) {
  double cd[5];
  for (int i = 0; i < 5; ++i) cd[i] = c[i];
  return static_cast<uint32_t>(std::lround(paper::tri(cd, k, x) * kOne));
}
}  // namespace

TEST(FuzzyMembership, OneAtCentresZeroAtNeighbours) {
  for (int k = 0; k < 5; ++k) {
    const auto e = static_cast<int16_t>(paper::kECentresUm[k]);
    const auto ec = static_cast<int16_t>(paper::kEcCentres10umps[k]);
    for (unsigned t = 0; t < 5; ++t) {
      EXPECT_EQ(fuzzy_membership_e_uq1_15(e, t), t == static_cast<unsigned>(k) ? kOne : 0u)
          << "e k=" << k << " t=" << t;
      EXPECT_EQ(fuzzy_membership_ec_uq1_15(ec, t), t == static_cast<unsigned>(k) ? kOne : 0u) << "ec k=" << k;
    }
  }
}

TEST(FuzzyMembership, FeetSitOnNeighbourCentres) {
  // Term k's feet are at the centres k-1 and k+1: membership exactly 0 there and just inside > 0.
  for (int k = 1; k < 4; ++k) {
    EXPECT_EQ(fuzzy_membership_e_uq1_15(static_cast<int16_t>(paper::kECentresUm[k - 1]), static_cast<unsigned>(k)), 0u);
    EXPECT_EQ(fuzzy_membership_e_uq1_15(static_cast<int16_t>(paper::kECentresUm[k + 1]), static_cast<unsigned>(k)), 0u);
    EXPECT_GT(fuzzy_membership_e_uq1_15(static_cast<int16_t>(paper::kECentresUm[k - 1] + 1), static_cast<unsigned>(k)), 0u);
    EXPECT_GT(fuzzy_membership_e_uq1_15(static_cast<int16_t>(paper::kECentresUm[k + 1] - 1), static_cast<unsigned>(k)), 0u);
  }
}

TEST(FuzzyMembership, BetweenCentres) {
  // Halfway: 0.5 each; a quarter: 0.75 / 0.25 (exact in UQ1.15 for these widths).
  EXPECT_EQ(fuzzy_membership_e_uq1_15(-5000, 1), kOne / 2);
  EXPECT_EQ(fuzzy_membership_e_uq1_15(-5000, 2), kOne / 2);
  EXPECT_EQ(fuzzy_membership_e_uq1_15(2500, 2), 3u * kOne / 4);
  EXPECT_EQ(fuzzy_membership_e_uq1_15(2500, 3), kOne / 4);
  EXPECT_EQ(fuzzy_membership_ec_uq1_15(-22500, 0), kOne / 2);
  EXPECT_EQ(fuzzy_membership_ec_uq1_15(7500, 3), kOne / 2);
  // e = 3.3 mm: Z = 0.67, PS = 0.33
  EXPECT_NEAR(fuzzy_membership_e_uq1_15(3300, 2), 0.67 * kOne, 0.5);
  EXPECT_NEAR(fuzzy_membership_e_uq1_15(3300, 3), 0.33 * kOne, 0.5);
}

TEST(FuzzyMembership, OutsideTheUniverseIsClamped) {
  // NB / PB act as shoulders: full membership beyond the bounds, all others 0.
  for (int16_t e : {int16_t{-32768}, int16_t{-20001}, int16_t{-25000}}) {
    EXPECT_EQ(fuzzy_membership_e_uq1_15(e, 0), kOne);
    for (unsigned t = 1; t < 5; ++t) EXPECT_EQ(fuzzy_membership_e_uq1_15(e, t), 0u);
  }
  for (int16_t e : {int16_t{32767}, int16_t{20001}}) {
    EXPECT_EQ(fuzzy_membership_e_uq1_15(e, 4), kOne);
    for (unsigned t = 0; t < 4; ++t) EXPECT_EQ(fuzzy_membership_e_uq1_15(e, t), 0u);
  }
  for (int16_t ec : {int16_t{-32768}, int16_t{-30001}}) EXPECT_EQ(fuzzy_membership_ec_uq1_15(ec, 0), kOne);
  for (int16_t ec : {int16_t{32767}, int16_t{30001}}) EXPECT_EQ(fuzzy_membership_ec_uq1_15(ec, 4), kOne);
  EXPECT_EQ(fuzzy_membership_e_uq1_15(0, 7), 0u);  // no such term
}

TEST(FuzzyMembership, EveryCodeMatchesTheTriangleAndSumsToOne) {
  // Exhaustive over all int16 codes: |mu - round(tri * 2^15)| <= 1 LSB and sum over terms == 1.0.
  for (int32_t x = -32768; x <= 32767; ++x) {
    const auto xi = static_cast<int16_t>(x);
    uint32_t se = 0, sc = 0;
    for (int k = 0; k < 5; ++k) {
      const uint32_t me = fuzzy_membership_e_uq1_15(xi, static_cast<unsigned>(k));
      const uint32_t mc = fuzzy_membership_ec_uq1_15(xi, static_cast<unsigned>(k));
      se += me;
      sc += mc;
      ASSERT_LE(std::abs(static_cast<int32_t>(me) - static_cast<int32_t>(expected_uq1_15(paper::kECentresUm, k, x))), 1)
          << "e=" << x << " term " << k;
      ASSERT_LE(std::abs(static_cast<int32_t>(mc) - static_cast<int32_t>(expected_uq1_15(paper::kEcCentres10umps, k, x))), 1)
          << "ec=" << x << " term " << k;
    }
    ASSERT_EQ(se, kOne) << "e=" << x;
    ASSERT_EQ(sc, kOne) << "ec=" << x;
    const fuzzy_fuzz_t f = fuzzy_fuzzify_e(xi);
    ASSERT_LE(f.term_lo, 3u);
    ASSERT_EQ(static_cast<uint32_t>(f.mu_lo_uq1_15) + f.mu_hi_uq1_15, kOne);
  }
}
