/// @file fuzzy_table_types.h
/// The types of the fuzzy controller's constant tables and the table objects' declarations, shared by every
/// spec. Each spec's GENERATED tables/<stem>/fuzzy_tables.h (tools/fuzzygen) includes this header and adds
/// only what depends on the spec: its hash, universes, initialiser macros and FUZZY_OUT_SHIFT.
#ifndef SEAT_FUZZY_TABLE_TYPES_H
#define SEAT_FUZZY_TABLE_TYPES_H

#include <stdint.h>

/// An input partition: 5 centres (integer sensor units) and, per segment [c_i, c_(i+1)], the
/// reciprocal round(2^31 / (c_(i+1) - c_i)) so that mu_uq1_15 = ((x - c_i) * recip + 2^15) >> 16.
typedef struct {
  int16_t centre[5];       ///< term centres NB..PB, sensor LSB
  uint32_t recip_uq1_31[4];  ///< 1 / segment width in UQ1.31 (unsigned, 31 fractional bits): round(2^31 / width), width >= 1 LSB
} fuzzy_input_table_t;

/// The output partition: coefficients of the closed-form centroid (fuzzy.c), in Q12.4 (q4) or q4 * q4
/// (q8) relative to centre[0]. Half-widths L_k = c_k - c_(k-1), R_k = c_(k+1) - c_k with L_0 = R_4 = 0
/// (right-angled end sets), U_k = c_k - c_0, pair width D_k = c_(k+1) - c_k.
typedef struct {
  uint16_t centre_q4[5];   ///< term centres S..B, Q12.4
  uint32_t a_g_q4[5];      ///< 12 (L_k + R_k): coefficient of G_k in the area (x24)
  uint32_t m_g_q8[5];      ///< 12 U_k (L_k + R_k): coefficient of G_k in the moment (x24)
  int32_t m_p_q8[5];       ///< 4 (R_k^2 - L_k^2): coefficient of P_k in the moment (x24)
  uint32_t a_h_q4[4];      ///< 6 D_k: coefficient of H_k (overlap of k, k+1) in the area (x24)
  uint32_t m_h_q8[4];      ///< 3 D_k (2 U_k + D_k): coefficient of H_k in the moment (x24)
} fuzzy_output_table_t;

/// Partition of e (LSB 1 um).
extern const fuzzy_input_table_t fuzzy_table_e;
/// Partition of ec (LSB 10 um/s).
extern const fuzzy_input_table_t fuzzy_table_ec;
/// Output partition of C_semi.
extern const fuzzy_output_table_t fuzzy_table_out;
/// Rule table, rule[ec][e] = output term 0=S..4=B (Tab. 2: rows ec, columns e).
extern const uint8_t fuzzy_rule[5][5];

#endif  /* SEAT_FUZZY_TABLE_TYPES_H */
