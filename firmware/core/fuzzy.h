/// @file fuzzy.h
/// Fixed-point Mamdani fuzzy controller for the seat's semi-active damping C_semi.
///
/// The spec (terms, rules) comes from `firmware/config/seat_fuzzy.fcl`; `tools/fuzzygen` turns it into
/// the constant tables of `fuzzy_tables.{h,c}`. Method (IEC 61131-7 names): AND = MIN, ACT = MIN,
/// ACCU = MAX, METHOD = COG over the output universe, computed EXACTLY by the closed form over clipped
/// triangles (no sampling of the universe).
///
/// Pure C11: no heap, no floating point, no I/O, no global mutable state; every function is reentrant.
/// Per step: no run-time division in the memberships (precomputed reciprocals), exactly one 32/32-bit
/// unsigned division in the centroid.
///
/// Q formats used here:
///  - memberships and rule strengths: `_uq1_15` = UQ1.15: UNSIGNED, 16 bits, 15 fractional bits, value =
///    raw / 32768, 1.0 = 32768, representable range [0, 65535/32768]; memberships and strengths use
///    0..32768 (held in uint16_t). Not CMSIS `q15_t`, which is signed Q1.15 and cannot hold 1.0;
///  - C_semi: `_q4` = Q12.4, unsigned, LSB 1/16 N*s/m (100..1500 N*s/m -> 1600..24000).
///
/// Term order everywhere: inputs NB, NS, Z, PS, PB = 0..4; output S, MS, M, MB, B = 0..4.
#ifndef SEAT_FUZZY_H
#define SEAT_FUZZY_H

#include <stdint.h>

#include "fuzzy_tables.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Number of linguistic terms per variable (inputs and output).
#define FUZZY_TERMS 5u

/// A fuzzified input. With a Ruspini partition at most two neighbouring terms are non-zero:
/// `term_lo` and `term_lo + 1`, and their memberships add up to exactly 1.0 (32768).
typedef struct {
  uint8_t term_lo;     ///< index of the lower of the two active terms, 0..3
  uint16_t mu_lo_uq1_15;  ///< membership of term `term_lo`, UQ1.15 (1.0 = 32768), 0..32768
  uint16_t mu_hi_uq1_15;  ///< membership of term `term_lo + 1`, UQ1.15; mu_lo_uq1_15 + mu_hi_uq1_15 == 32768
} fuzzy_fuzz_t;

/// Fuzzify the deflection error.
/// @param e_um  deflection error, LSB 1 um; clamped to the universe [FUZZY_E_MIN_UM, FUZZY_E_MAX_UM]
///              (+-20000 um = +-0.02 m for the default spec).
/// @return the two active terms and their memberships. Memberships are (x - c_i) * (2^31 / width_i)
///         rounded to UQ1.15 with a precomputed reciprocal (no division); error <= 0.5 LSB + 2^-16.
///         Exact 0 / 32768 at the centres. No overflow: (x - c_i) <= width_i, product < 2^32.
fuzzy_fuzz_t fuzzy_fuzzify_e(int16_t e_um);

/// Fuzzify the deflection error rate.
/// @param ec_10umps  error rate, LSB 10 um/s; clamped to [FUZZY_EC_MIN_10UMPS, FUZZY_EC_MAX_10UMPS]
///                   (+-30000 = +-0.30 m/s for the default spec).
/// @return as fuzzy_fuzzify_e().
fuzzy_fuzz_t fuzzy_fuzzify_ec(int16_t ec_10umps);

/// Membership of one term of e (convenience for tests and tools; the step uses fuzzy_fuzzify_e()).
/// @param e_um  as fuzzy_fuzzify_e(); @param term 0..4 (NB..PB), other values give 0.
/// @return membership, UQ1.15 (1.0 = 32768).
uint16_t fuzzy_membership_e_uq1_15(int16_t e_um, unsigned term);

/// Membership of one term of ec; see fuzzy_membership_e_uq1_15().
uint16_t fuzzy_membership_ec_uq1_15(int16_t ec_10umps, unsigned term);

/// One fired rule (of the at most 4 with non-zero antecedent support).
typedef struct {
  uint8_t e_term;          ///< antecedent term of e, 0..4
  uint8_t ec_term;         ///< antecedent term of ec, 0..4
  uint8_t out_term;        ///< consequent term (rule table entry rule[ec_term][e_term]), 0..4
  uint16_t strength_uq1_15;   ///< firing strength min(mu_e, mu_ec), UQ1.15 (1.0 = 32768); may be 0
} fuzzy_fired_rule_t;

/// The 2x2 candidate rules of a step (the only ones that can have non-zero strength).
/// @param fired  out: 4 entries, order (e_lo,ec_lo), (e_hi,ec_lo), (e_lo,ec_hi), (e_hi,ec_hi).
void fuzzy_fired_rules(int16_t e_um, int16_t ec_10umps, fuzzy_fired_rule_t fired[4]);

/// Inference: min for AND, max aggregation per output term.
/// @param w_uq1_15  out: clip level of each output term S..B, UQ1.15 (1.0 = 32768), 0..32768.
void fuzzy_infer_uq1_15(int16_t e_um, int16_t ec_10umps, uint16_t w_uq1_15[FUZZY_TERMS]);

/// Exact centroid of the union (max) of the output triangles clipped at w_uq1_15 (REFERENCE.md §4 closed form).
/// @param w_uq1_15  clip level per output term, UQ1.15; values above 32768 are saturated to 32768.
/// @return centroid in Q12.4 (1/16 N*s/m), rounded to nearest (within +-1 LSB), saturated to the
///         attainable range [FUZZY_OUT_ATTAIN_MIN_Q4, FUZZY_OUT_ATTAIN_MAX_Q4]; if all w are 0
///         (impossible for a Ruspini partition) FUZZY_OUT_DEFAULT_Q4.
/// Scaling: term/overlap areas and moments in Q30 (x24), accumulated modulo 2^64 (bound checked by
/// fuzzygen), both rounded to 32 bits by >> FUZZY_OUT_SHIFT, then one 32/32-bit division.
uint16_t fuzzy_defuzzify_q4(const uint16_t w_uq1_15[FUZZY_TERMS]);

/// The controller step: C_semi for the deflection error and its rate. Pure function, no state.
/// @param e_um       deflection error, LSB 1 um, clamped to +-20000 (+-0.02 m).
/// @param ec_10umps  deflection error rate, LSB 10 um/s, clamped to +-30000 (+-0.30 m/s).
/// @return C_semi in Q12.4 = 1/16 N*s/m, within 1600..24000 (100..1500 N*s/m); in fact within the
///         centroid's attainable range [c_S + (c_MS - c_S)/3, c_B - (c_B - c_MB)/3] (200..1400 N*s/m).
uint16_t fuzzy_c_semi_q4(int16_t e_um, int16_t ec_10umps);

#ifdef __cplusplus
}
#endif

#endif  // SEAT_FUZZY_H
