// Dense int16 x int16 sweep of the whole input space: output always within the centroid's attainable
// range [c_S + (c_MS - c_S)/3, c_B - (c_B - c_MB)/3] = [200, 1400] N*s/m, clamping consistent, and (in the
// asan preset) UBSan/ASan clean. The exhaustive 2^32 run is `tools/bench fuzzy --exhaustive`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "fuzzy.h"
#include "paper_spec.hpp"

namespace {
constexpr uint32_t kMinQ4 = 200u * 16u;   // from Tab. 1: 100 + (400 - 100)/3
constexpr uint32_t kMaxQ4 = 1400u * 16u;  // 1500 - (1500 - 1200)/3
#ifndef FUZZY_SWEEP_STRIDE
#define FUZZY_SWEEP_STRIDE 61
#endif
}  // namespace

TEST(FuzzySweep, DenseInt16SpaceStaysInAttainableRange) {
  // Every e code against every FUZZY_SWEEP_STRIDE-th ec code, and every ec code against every
  // FUZZY_SWEEP_STRIDE-th e code (stride coprime to the segment widths), plus the int16 extremes.
  uint32_t lo = 0xFFFFu, hi = 0u;
  long n = 0;
  auto check = [&](int32_t e, int32_t ec) {
    const uint16_t c = fuzzy_c_semi_q4(static_cast<int16_t>(e), static_cast<int16_t>(ec));
    lo = std::min<uint32_t>(lo, c);
    hi = std::max<uint32_t>(hi, c);
    ++n;
    if (c < kMinQ4 || c > kMaxQ4) {
      ADD_FAILURE() << "out of range " << c << " at e=" << e << " ec=" << ec;
      return false;
    }
    return true;
  };
  for (int32_t e = -32768; e <= 32767; ++e) {
    for (int32_t ec = -32768; ec <= 32767; ec += FUZZY_SWEEP_STRIDE)
      if (!check(e, ec)) return;
    if (!check(e, 32767)) return;
  }
  for (int32_t ec = -32768; ec <= 32767; ++ec)
    for (int32_t e = -32768 + 30; e <= 32767; e += FUZZY_SWEEP_STRIDE)
      if (!check(e, ec)) return;
  std::printf("[fuzzy sweep] %ld evaluations, output range %.4f .. %.4f N*s/m\n", n, lo / 16.0, hi / 16.0);
  EXPECT_EQ(lo, kMinQ4);  // attained at (Z, Z)
  EXPECT_EQ(hi, kMaxQ4);  // attained at (NB, NB)
}

TEST(FuzzySweep, OutsideTheUniverseEqualsTheClampedInput) {
  for (int32_t e = -32768; e <= 32767; e += 13) {
    const int32_t ecl = std::clamp(e, -20000, 20000);
    for (int32_t ec : {-32768, -30001, -30000, -29999, -15000, 0, 29999, 30000, 30001, 32767}) {
      const int32_t eccl = std::clamp(ec, -30000, 30000);
      ASSERT_EQ(fuzzy_c_semi_q4(static_cast<int16_t>(e), static_cast<int16_t>(ec)),
                fuzzy_c_semi_q4(static_cast<int16_t>(ecl), static_cast<int16_t>(eccl)))
          << e << " " << ec;
    }
  }
}

TEST(FuzzySweep, DefuzzifyAllClipLevelCombinationsOnACoarseLattice) {
  // Any clip levels (not only those the rules produce): 9^5 combinations incl. 0, 1/2 and 1.
  const uint16_t lv[9] = {0, 1, 4096, 16383, 16384, 16385, 30000, 32767, 32768};
  for (int a = 0; a < 9; ++a)
    for (int b = 0; b < 9; ++b)
      for (int d = 0; d < 9; ++d)
        for (int f = 0; f < 9; ++f)
          for (int g = 0; g < 9; ++g) {
            const uint16_t w[5] = {lv[a], lv[b], lv[d], lv[f], lv[g]};
            const uint16_t q = fuzzy_defuzzify_q4(w);
            if (a + b + d + f + g == 0) {
              ASSERT_EQ(q, FUZZY_OUT_DEFAULT_Q4);
              continue;
            }
            ASSERT_GE(q, kMinQ4 - 1);
            ASSERT_LE(q, kMaxQ4 + 1);
          }
}
