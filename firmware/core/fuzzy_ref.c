/// @file fuzzy_ref.c
/// Double-precision reference of the seat fuzzy controller (host only), see fuzzy_ref.h.
///
/// Exact centroid, computed differently from the firmware's closed form: mu(y) = max_k min(w_k, tri_k(y))
/// is piecewise linear. On a segment [c_k, c_(k+1)] (normalised x in [0, 1]) it is the max of
/// min(1 - x, w_k) and min(x, w_(k+1)); all its kinks lie in {w_k, 1 - w_k, w_(k+1), 1 - w_(k+1), 1/2}.
/// Splitting there, each piece is linear and integrated exactly:
///   area = (mu_a + mu_b) (y_b - y_a) / 2,  moment = (y_b - y_a) (mu_a (2 y_a + y_b) + mu_b (y_a + 2 y_b)) / 6.
#include "fuzzy_ref.h"

#include <math.h>
#include <stddef.h>

#include "fuzzy_tables.h"

static const fuzzy_ref_spec_t default_spec = {
    FUZZY_SPEC_E_CENTRES_M, FUZZY_SPEC_EC_CENTRES_MPS, FUZZY_SPEC_OUT_CENTRES_NSPM, FUZZY_SPEC_RULE};

const fuzzy_ref_spec_t *fuzzy_ref_default_spec(void) { return &default_spec; }

static int increasing(const double c[5]) {
  for (int i = 0; i < 5; ++i) {
    if (!isfinite(c[i])) {
      return 0;
    }
  }
  for (int i = 0; i < 4; ++i) {
    if (!(c[i + 1] > c[i])) {
      return 0;
    }
  }
  return 1;
}

int fuzzy_ref_spec_check(const fuzzy_ref_spec_t *spec) {
  if (spec == NULL) {
    return -4;
  }
  if (!increasing(spec->e_centres_m)) {
    return -1;
  }
  if (!increasing(spec->ec_centres_mps)) {
    return -2;
  }
  if (!increasing(spec->out_centres_Nspm)) {
    return -3;
  }
  for (int j = 0; j < 5; ++j) {
    for (int i = 0; i < 5; ++i) {
      if (spec->rule[j][i] > 4u) {
        return -4;
      }
    }
  }
  return 0;
}

static double clampd(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

/// Triangle of term k of a Ruspini partition (not clamped; shoulders handled by the caller's clamp).
static double tri(const double c[5], unsigned k, double x) {
  if (k > 0u && x < c[k]) {
    const double mu = (x - c[k - 1u]) / (c[k] - c[k - 1u]);
    return mu > 0.0 ? mu : 0.0;
  }
  if (k < 4u && x > c[k]) {
    const double mu = (c[k + 1u] - x) / (c[k + 1u] - c[k]);
    return mu > 0.0 ? mu : 0.0;
  }
  if (x == c[k]) {
    return 1.0;
  }
  // k == 0 and x < c[0], or k == 4 and x > c[4]: outside the universe (inputs are clamped first).
  return 0.0;
}

double fuzzy_ref_membership(const double c[5], double x, unsigned term) {
  if (term > 4u) {
    return 0.0;
  }
  return tri(c, term, clampd(x, c[0], c[4]));
}

void fuzzy_ref_strengths(const fuzzy_ref_spec_t *spec, double e_m, double ec_mps, double w[5]) {
  double me[5];
  double mc[5];
  for (unsigned k = 0; k < 5u; ++k) {
    me[k] = fuzzy_ref_membership(spec->e_centres_m, e_m, k);
    mc[k] = fuzzy_ref_membership(spec->ec_centres_mps, ec_mps, k);
    w[k] = 0.0;
  }
  for (unsigned j = 0; j < 5u; ++j) {      // ec term (row)
    for (unsigned i = 0; i < 5u; ++i) {    // e term (column)
      const double s = fmin(me[i], mc[j]);  // AND = MIN
      const unsigned o = spec->rule[j][i];
      if (o < 5u && s > w[o]) {
        w[o] = s;                          // ACCU = MAX (ACT = MIN clips term o at w[o])
      }
    }
  }
}

double fuzzy_ref_aggregate(const double c[5], const double w[5], double y) {
  if (!(y >= c[0] && y <= c[4])) {
    return 0.0;
  }
  double mu = 0.0;
  for (unsigned k = 0; k < 5u; ++k) {
    const double v = fmin(w[k], tri(c, k, y));
    if (v > mu) {
      mu = v;
    }
  }
  return mu;
}

/// mu on one segment in normalised coordinates: max(min(1 - x, wa), min(x, wb)).
static double seg_mu(double wa, double wb, double x) { return fmax(fmin(1.0 - x, wa), fmin(x, wb)); }

double fuzzy_ref_centroid(const double c[5], const double w[5]) {
  double area = 0.0;
  double moment = 0.0;
  for (unsigned k = 0; k < 4u; ++k) {
    const double wa = w[k];
    const double wb = w[k + 1u];
    if (!(wa > 0.0) && !(wb > 0.0)) {
      continue;
    }
    const double y0 = c[k];
    const double d = c[k + 1u] - c[k];
    // candidate kinks, sorted by insertion (at most 7 points)
    double xs[7] = {0.0, 1.0, 0.5, wa, 1.0 - wa, wb, 1.0 - wb};
    for (int i = 1; i < 7; ++i) {
      const double v = xs[i];
      int j = i - 1;
      while (j >= 0 && xs[j] > v) {
        xs[j + 1] = xs[j];
        --j;
      }
      xs[j + 1] = v;
    }
    for (int i = 0; i < 6; ++i) {
      const double xa = clampd(xs[i], 0.0, 1.0);
      const double xb = clampd(xs[i + 1], 0.0, 1.0);
      if (!(xb > xa)) {
        continue;
      }
      const double ya = y0 + d * xa;
      const double yb = y0 + d * xb;
      const double ma = seg_mu(wa, wb, xa);
      const double mb = seg_mu(wa, wb, xb);
      area += 0.5 * (ma + mb) * (yb - ya);
      moment += (yb - ya) * (ma * (2.0 * ya + yb) + mb * (ya + 2.0 * yb)) / 6.0;
    }
  }
  if (!(area > 0.0)) {
    return NAN;
  }
  return moment / area;
}

double fuzzy_ref_eval(const fuzzy_ref_spec_t *spec, double e_m, double ec_mps) {
  double w[5];
  fuzzy_ref_strengths(spec, e_m, ec_mps, w);
  return fuzzy_ref_centroid(spec->out_centres_Nspm, w);
}

double fuzzy_ref_c_semi_Nspm(double e_m, double ec_mps) { return fuzzy_ref_eval(&default_spec, e_m, ec_mps); }
