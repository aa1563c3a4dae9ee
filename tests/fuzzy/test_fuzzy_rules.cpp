// Rule table and inference: at most 4 rules fire; the generated table equals Tab. 2 and the FCL.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <vector>
#include <sstream>
#include <string>

#include "fuzzy.h"
#include "fuzzy_ref.h"
#include "paper_spec.hpp"

namespace {
int term_index(const std::string &t, const char *const names[5]) {
  for (int i = 0; i < 5; ++i)
    if (t == names[i]) return i;
  return -1;
}
}  // namespace

TEST(FuzzyRules, GeneratedTableEqualsTab2) {
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) EXPECT_EQ(fuzzy_rule[j][i], paper::kRule[j][i]) << "ec=" << j << " e=" << i;
  const fuzzy_ref_spec_t *s = fuzzy_ref_default_spec();
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) EXPECT_EQ(s->rule[j][i], paper::kRule[j][i]);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(s->e_centres_m[k], paper::kECentresM[k]);
    EXPECT_EQ(s->ec_centres_mps[k], paper::kEcCentresMps[k]);
    EXPECT_EQ(s->out_centres_Nspm[k], paper::kOutCentresNspm[k]);
    EXPECT_EQ(fuzzy_table_out.centre_q4[k], static_cast<uint16_t>(paper::kOutCentresNspm[k] * 16));
  }
}

TEST(FuzzyRules, GeneratedTableEqualsTheFcl) {
  // Read the 25 rules straight from the FCL text (plain tokenising, independent of tools/fuzzygen).
  std::ifstream in(FUZZY_FCL_PATH);
  ASSERT_TRUE(in) << FUZZY_FCL_PATH;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  static const char *const kIn[5] = {"NB", "NS", "Z", "PS", "PB"};
  static const char *const kOut[5] = {"S", "MS", "M", "MB", "B"};
  // Tokenise "RULE n : IF e IS a AND ec IS b THEN c_semi IS c ;" (no std::regex: GCC 12 + ASan warns in it).
  std::string flat;
  for (char ch : text) flat += (ch == ';' || ch == ':') ? std::string(" ") + ch + " " : std::string(1, ch);
  std::istringstream tok(flat);
  std::vector<std::string> w;
  for (std::string t; tok >> t;) w.push_back(t);
  int seen[5][5] = {};
  int n = 0;
  for (size_t k = 0; k + 15 < w.size(); ++k) {
    if (w[k] != "RULE" || w[k + 2] != ":" || w[k + 3] != "IF") continue;
    ASSERT_EQ(w[k + 4], "e");
    ASSERT_EQ(w[k + 8], "ec");
    ASSERT_EQ(w[k + 11], "THEN");
    ASSERT_EQ(w[k + 12], "c_semi");
    ASSERT_EQ(w[k + 15], ";");
    const int i = term_index(w[k + 6], kIn), j = term_index(w[k + 10], kIn), o = term_index(w[k + 14], kOut);
    ASSERT_GE(i, 0);
    ASSERT_GE(j, 0);
    ASSERT_GE(o, 0);
    ++seen[j][i];
    ++n;
    EXPECT_EQ(fuzzy_rule[j][i], o) << "FCL rule e=" << kIn[i] << " ec=" << kIn[j];
  }
  EXPECT_EQ(n, 25);
  for (auto &row : seen)
    for (int c : row) EXPECT_EQ(c, 1);
  // The three rules the paper writes out (REFERENCE.md §1 orientation check).
  EXPECT_EQ(fuzzy_rule[0][0], paper::B);   // e NB, ec NB -> B
  EXPECT_EQ(fuzzy_rule[1][0], paper::MB);  // e NB, ec NS -> MB
  EXPECT_EQ(fuzzy_rule[4][4], paper::B);   // e PB, ec PB -> B
}

TEST(FuzzyRules, AtMostFourRulesFire) {
  // Evaluate all 25 antecedents min(mu_e, mu_ec) from the memberships; count the non-zero ones.
  std::mt19937_64 rng(20261214);
  std::uniform_int_distribution<int> de(-22000, 22000), dc(-32000, 32000);
  int max_fired = 0;
  for (int n = 0; n < 20000; ++n) {
    const auto e = static_cast<int16_t>(n < 100 ? paper::kECentresUm[n % 5] + (n / 5 % 3 - 1) : de(rng));
    const auto ec = static_cast<int16_t>(n < 100 ? paper::kEcCentres10umps[n / 15 % 5] : dc(rng));
    int fired = 0;
    uint32_t w_expect[5] = {};
    for (unsigned j = 0; j < 5; ++j)
      for (unsigned i = 0; i < 5; ++i) {
        const uint32_t s = std::min(fuzzy_membership_e_uq1_15(e, i), fuzzy_membership_ec_uq1_15(ec, j));
        if (s > 0) ++fired;
        w_expect[paper::kRule[j][i]] = std::max(w_expect[paper::kRule[j][i]], s);
      }
    ASSERT_LE(fired, 4) << e << " " << ec;
    max_fired = std::max(max_fired, fired);
    // The 2x2 candidates cover every rule that fires, and the inference is max of min.
    fuzzy_fired_rule_t fr[4];
    fuzzy_fired_rules(e, ec, fr);
    int nz = 0;
    for (const auto &r : fr) {
      EXPECT_EQ(r.out_term, paper::kRule[r.ec_term][r.e_term]);
      EXPECT_EQ(r.strength_uq1_15,
                std::min(fuzzy_membership_e_uq1_15(e, r.e_term), fuzzy_membership_ec_uq1_15(ec, r.ec_term)));
      nz += r.strength_uq1_15 > 0;
    }
    ASSERT_EQ(nz, fired);
    uint16_t w[5];
    fuzzy_infer_uq1_15(e, ec, w);
    for (int k = 0; k < 5; ++k) ASSERT_EQ(w[k], w_expect[k]) << e << " " << ec << " k=" << k;
  }
  EXPECT_EQ(max_fired, 4);  // the bound is reached (inside a cell)
}

TEST(FuzzyRules, StrengthsMatchTheReference) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> de(-21000, 21000), dc(-31000, 31000);
  for (int n = 0; n < 20000; ++n) {
    const auto e = static_cast<int16_t>(de(rng));
    const auto ec = static_cast<int16_t>(dc(rng));
    uint16_t w[5];
    double wr[5];
    fuzzy_infer_uq1_15(e, ec, w);
    fuzzy_ref_strengths(fuzzy_ref_default_spec(), e * 1e-6, ec * 1e-5, wr);
    for (int k = 0; k < 5; ++k) ASSERT_NEAR(w[k], wr[k] * 32768.0, 1.0) << e << " " << ec;
  }
}
