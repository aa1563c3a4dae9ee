/// @file fuzzy.c
/// Fixed-point Mamdani fuzzy controller (see fuzzy.h for the interface and the Q formats).
///
/// Centroid: the exact closed form of facts Sec. 4. Output term k has centre c_k, half-widths L_k, R_k
/// (0 at a universe bound: right-angled end sets), clip level w_k. With v = 1 - w,
///   G(w) = 1 - v^2,  P(w) = 1 - v^3,
///   area_k   = (L_k + R_k) G(w_k) / 2,        moment about c_k = (R_k^2 - L_k^2) P(w_k) / 6.
/// Aggregation is max; max(a, b) = a + b - min(a, b) and only NEIGHBOURING terms overlap (Ruspini): the
/// overlap of k and k+1 (D_k = c_(k+1) - c_k, h = min(w_k, w_(k+1), 1/2)) is a clipped tent of area
/// D_k (h - h^2) = D_k H / 4 with H = 1 - (1 - 2h)^2, centred at the segment midpoint.
/// With U_k = c_k - c_0 and everything times 24 (integers):
///   A24 = sum_k (L_k + R_k) * 12 G_k                 - sum_pairs D_k * 6 H_k
///   M24 = sum_k [U_k (L_k + R_k) * 12 G_k + (R_k^2 - L_k^2) * 4 P_k] - sum_pairs D_k (2 U_k + D_k) * 3 H_k
///   centroid = c_0 + M24 / A24.
/// Only terms with w_k > 0 and pairs with both w > 0 are visited (at most 4 terms and 3 pairs).
#include "fuzzy.h"

/// 1.0 in Q15.
#define Q15_ONE 32768u
/// 1.0 in Q30.
#define Q30_ONE (1u << 30)

/// Clamp x to [lo, hi].
static inline int32_t clamp_i32(int32_t x, int32_t lo, int32_t hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

/// Fuzzify x (sensor LSB) against a Ruspini partition table.
/// Segment: i = number of interior centres strictly below x (branch-free compares), x in [c_i, c_(i+1)].
/// mu_hi = ((x - c_i) * recip_i + 2^15) >> 16 in Q15, recip_i = round(2^31 / W_i): x - c_i <= W_i, so the
/// product is <= 2^31 + W_i/2 < 2^32 (uint32, no overflow); saturated at 32768 for safety.
static inline fuzzy_fuzz_t fuzzify(int32_t x, const fuzzy_input_table_t *t) {
  const int32_t xc = clamp_i32(x, t->centre[0], t->centre[4]);
  const uint32_t i = (uint32_t)(xc > t->centre[1]) + (uint32_t)(xc > t->centre[2]) +
                     (uint32_t)(xc > t->centre[3]);
  const uint32_t d = (uint32_t)(xc - t->centre[i]);                      // 0 .. W_i
  uint32_t mu = (d * t->recip_q31[i] + (1u << 15)) >> 16;                // Q15
  if (mu > Q15_ONE) {
    mu = Q15_ONE;
  }
  fuzzy_fuzz_t f;
  f.term_lo = (uint8_t)i;
  f.mu_hi_q15 = (uint16_t)mu;
  f.mu_lo_q15 = (uint16_t)(Q15_ONE - mu);
  return f;
}

fuzzy_fuzz_t fuzzy_fuzzify_e(int16_t e_um) { return fuzzify(e_um, &fuzzy_table_e); }

fuzzy_fuzz_t fuzzy_fuzzify_ec(int16_t ec_10umps) { return fuzzify(ec_10umps, &fuzzy_table_ec); }

/// Membership of one term from a fuzzified input (0 for the inactive terms).
static uint16_t term_membership(fuzzy_fuzz_t f, unsigned term) {
  if (term == f.term_lo) {
    return f.mu_lo_q15;
  }
  if (term == (unsigned)f.term_lo + 1u) {
    return f.mu_hi_q15;
  }
  return 0u;
}

uint16_t fuzzy_membership_e_q15(int16_t e_um, unsigned term) {
  return term_membership(fuzzy_fuzzify_e(e_um), term);
}

uint16_t fuzzy_membership_ec_q15(int16_t ec_10umps, unsigned term) {
  return term_membership(fuzzy_fuzzify_ec(ec_10umps), term);
}

static inline uint16_t min_u16(uint16_t a, uint16_t b) { return a < b ? a : b; }

void fuzzy_fired_rules(int16_t e_um, int16_t ec_10umps, fuzzy_fired_rule_t fired[4]) {
  const fuzzy_fuzz_t fe = fuzzy_fuzzify_e(e_um);
  const fuzzy_fuzz_t fc = fuzzy_fuzzify_ec(ec_10umps);
  for (unsigned n = 0; n < 4u; ++n) {
    const unsigned de = n & 1u;   // 0: e_lo, 1: e_hi
    const unsigned dc = n >> 1;   // 0: ec_lo, 1: ec_hi
    const unsigned ie = fe.term_lo + de;
    const unsigned ic = fc.term_lo + dc;
    fired[n].e_term = (uint8_t)ie;
    fired[n].ec_term = (uint8_t)ic;
    fired[n].out_term = fuzzy_rule[ic][ie];
    fired[n].strength_q15 = min_u16(de ? fe.mu_hi_q15 : fe.mu_lo_q15, dc ? fc.mu_hi_q15 : fc.mu_lo_q15);
  }
}

/// Inference on fuzzified inputs: the 2x2 candidate rules, AND = min, ACCU = max per output term.
static inline void infer(fuzzy_fuzz_t fe, fuzzy_fuzz_t fc, uint16_t w[FUZZY_TERMS]) {
  const uint8_t *r0 = fuzzy_rule[fc.term_lo];      // row ec_lo
  const uint8_t *r1 = fuzzy_rule[fc.term_lo + 1u]; // row ec_hi
  const unsigned ie = fe.term_lo;
  uint16_t s;
  unsigned k;
  w[0] = w[1] = w[2] = w[3] = w[4] = 0u;
  s = min_u16(fe.mu_lo_q15, fc.mu_lo_q15); k = r0[ie];      if (s > w[k]) { w[k] = s; }
  s = min_u16(fe.mu_hi_q15, fc.mu_lo_q15); k = r0[ie + 1u]; if (s > w[k]) { w[k] = s; }
  s = min_u16(fe.mu_lo_q15, fc.mu_hi_q15); k = r1[ie];      if (s > w[k]) { w[k] = s; }
  s = min_u16(fe.mu_hi_q15, fc.mu_hi_q15); k = r1[ie + 1u]; if (s > w[k]) { w[k] = s; }
}

void fuzzy_infer_q15(int16_t e_um, int16_t ec_10umps, uint16_t w_q15[FUZZY_TERMS]) {
  infer(fuzzy_fuzzify_e(e_um), fuzzy_fuzzify_ec(ec_10umps), w_q15);
}

uint16_t fuzzy_defuzzify_q4(const uint16_t w_q15[FUZZY_TERMS]) {
  const fuzzy_output_table_t *t = &fuzzy_table_out;
  int64_t a = 0;   // A24, units q4 * Q26       (|.| < 2^48 for any spec fuzzygen accepts)
  int64_t m = 0;   // M24, units q8 * Q26       (|partial sums| < 2^63, bound checked by fuzzygen)
  uint32_t w_prev = 0u;
  for (unsigned k = 0; k < FUZZY_TERMS; ++k) {
    const uint32_t w = w_q15[k] > Q15_ONE ? Q15_ONE : w_q15[k];   // saturate to 1.0
    if (w == 0u) {
      w_prev = 0u;
      continue;
    }
    // Term k: G, P in Q26, computed in Q30 from v = 1 - w (Q15); v^2, v^3 <= 2^30 fit uint32.
    const uint32_t v = Q15_ONE - w;
    const uint32_t v2 = v * v;
    const uint32_t v3 = (v2 >> 15) * v;
    const uint32_t g12 = ((Q30_ONE - v2) >> 4) * 12u;     // 12 G, Q26, <= 12 * 2^26 < 2^30
    const int32_t p4 = (int32_t)(((Q30_ONE - v3) >> 4) * 4u);  // 4 P, Q26, <= 2^28
    a += (int64_t)((uint64_t)t->lr_q4[k] * g12);
    m += (int64_t)((uint64_t)t->ulr_q8[k] * g12) + (int64_t)t->rl2_q8[k] * p4;
    if (w_prev != 0u) {
      // Overlap of terms k-1 and k: h = min(w_(k-1), w_k, 1/2), H = 1 - (1 - 2h)^2 in Q26.
      uint32_t h = w_prev < w ? w_prev : w;
      if (h > (Q15_ONE >> 1)) {
        h = Q15_ONE >> 1;
      }
      const uint32_t tt = Q15_ONE - 2u * h;                 // 1 - 2h, Q15 in [0, 1]
      const uint32_t h3 = ((Q30_ONE - tt * tt) >> 4) * 3u;  // 3 H, Q26, <= 3 * 2^26
      a -= (int64_t)((uint64_t)t->d_q4[k - 1u] * (2u * h3));
      m -= (int64_t)((uint64_t)t->hm_q8[k - 1u] * h3);
    }
    w_prev = w;
  }
  if (a <= 0 || m <= 0) {
    return FUZZY_OUT_DEFAULT_Q4;   // no rule fired (impossible for a Ruspini partition)
  }
  // Normalise: shift M and A right together until M < 2^31, keeping the ratio M/A (in q4).
  // After a shift M >= 2^30 and A = M / (M/A) >= 2^30 / 22400: relative rounding error < 2e-5.
  const uint64_t mu = (uint64_t)m;
  const uint64_t au = (uint64_t)a;
  const uint32_t top = (uint32_t)(mu >> 31);   // m < 2^62 so top < 2^31
  uint32_t s = 0u;
  if (top != 0u) {
#if defined(__GNUC__)
    s = 32u - (uint32_t)__builtin_clz(top);   // (m >> s) < 2^31
#else
    for (uint32_t x = top; x != 0u; x >>= 1) { ++s; }
#endif
  }
  const uint32_t m32 = (uint32_t)(mu >> s);   // < 2^31
  const uint32_t a32 = (uint32_t)(au >> s);   // <= m32 (the centroid offset is >= D_0/3 > 1 q4)
  if (a32 == 0u) {
    return FUZZY_OUT_DEFAULT_Q4;
  }
  const uint32_t off = (m32 + (a32 >> 1)) / a32;   // THE division: centroid - c_0 in q4, rounded
  uint32_t c = (uint32_t)t->centre_q4[0] + off;
  if (c > FUZZY_OUT_MAX_Q4) {
    c = FUZZY_OUT_MAX_Q4;
  }
  return (uint16_t)c;
}

uint16_t fuzzy_c_semi_q4(int16_t e_um, int16_t ec_10umps) {
  uint16_t w[FUZZY_TERMS];
  infer(fuzzy_fuzzify_e(e_um), fuzzy_fuzzify_ec(ec_10umps), w);
  return fuzzy_defuzzify_q4(w);
}
