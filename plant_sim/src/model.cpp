// The vibratory-roller plant (MODEL.md). Equation tags [..] refer to MODEL.md.
#include "model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include "det_math.h"

namespace plant {

bool parse_seat(const std::string &s, Seat *out) {
  if (s == "ps") *out = Seat::PS;
  else if (s == "sas") *out = Seat::SAS;
  else if (s == "ps_qzss") *out = Seat::PS_QZSS;
  else if (s == "sas_qzss") *out = Seat::SAS_QZSS;
  else return false;
  return true;
}

const char *seat_name(Seat s) {
  switch (s) {
    case Seat::PS: return "ps";
    case Seat::SAS: return "sas";
    case Seat::PS_QZSS: return "ps_qzss";
    case Seat::SAS_QZSS: return "sas_qzss";
  }
  return "?";
}

// ------------------------------------------------------------------------------------------------ seat spring
double SeatSpring::stiffness(double Z_m) const {
  double K = k_s_Npm;
  if (qzss) {
    const double y = Z0_m - Z_m, r = std::sqrt(c_m * c_m - y * y);
    // d/dZ of 2 k_n y (1 + (b - a)/r) with dy/dZ = -1 and dr/dy = -y/r
    K -= 2.0 * k_n_Npm * (1.0 + (b_m - a_m) / r + (b_m - a_m) * y * y / (r * r * r));
  }
  return K;
}

double SeatSpring::potential(double Z_m) const {
  // [S4] V = 1/2 k_s (Z - Z_adj)^2 + 2 * 1/2 k_n (b - x)^2
  double V = 0.5 * k_s_Npm * (Z_m - Z_adj_m) * (Z_m - Z_adj_m);
  if (qzss) {
    const double y = Z0_m - Z_m, x = a_m - std::sqrt(c_m * c_m - y * y);
    V += k_n_Npm * (b_m - x) * (b_m - x);
  }
  return V;
}

// ------------------------------------------------------------------------------------------------ wheel soil
// [W3] F_gw(s) = B r int_0^th_s (p cos th + tau sin th) dth (Eq. 8), p [W1] Bekker, tau [W2] Janosi-Hanamoto.
double WheelSoilTable::integrate(const WheelParams &w, const WheelSoilParams &s, double z0, int n) {
  if (z0 <= 0.0) return 0.0;
  const double r = w.radius_m, B = w.width_m;
  const double th_s = dm::acos(std::max(-1.0, 1.0 - std::min(z0, r) / r));  // entry angle
  const double kk = s.k_c / B + s.k_phi;
  const double tanphi = dm::tan(s.friction_deg * M_PI / 180.0);
  if (n % 2) ++n;
  const double hth = th_s / n;
  double sum = 0.0;
  const double cos_s = dm::cos(th_s), sin_s = dm::sin(th_s);
  // cos, sin of th = i hth by rotation (angle addition; error ~ n ulp, far below the quadrature error)
  const double cos_h = dm::cos(hth), sin_h = dm::sin(hth);
  double cos_th = 1.0, sin_th = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double th = i * hth;
    if (i > 0) {
      const double c0 = cos_th;
      cos_th = c0 * cos_h - sin_th * sin_h;
      sin_th = sin_th * cos_h + c0 * sin_h;
    }
    const double z = std::max(0.0, r * (cos_th - cos_s));     // [W1] local sinkage
    const double p = kk * (s.n == 1.0 ? z : dm::pow(z, s.n));  // [W1] Bekker pressure (pow(z, 1) = z exactly)
    const double j = r * ((th_s - th) - (1.0 - s.slip) * (sin_s - sin_th));  // [W2] Wong
    const double tau = std::copysign((s.cohesion_Pa + p * tanphi) * (1.0 - dm::exp(-std::fabs(j) / s.shear_K_m)), j);
    const double f = p * cos_th + tau * sin_th;                  // [W3] Eq. 8 integrand
    const double wgt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += wgt * f;
  }
  return B * r * sum * hth / 3.0;  // Simpson
}

void WheelSoilTable::build(const WheelParams &w, const WheelSoilParams &s) {
  const size_t n = 1501;
  s_max_ = std::min(0.3, 0.9 * w.radius_m);
  f_.resize(n);
  for (size_t i = 0; i < n; ++i) f_[i] = integrate(w, s, s_max_ * static_cast<double>(i) / (n - 1), 64);
  inv_ds_ = static_cast<double>(n - 1) / s_max_;
  slope_end_ = (f_[n - 1] - f_[n - 2]) * inv_ds_;
  n_ = n;
  f_end_ = f_[n - 1];
}

// ------------------------------------------------------------------------------------------------ model
namespace {
// The positions, lever arms and the diagonal mass matrix of the model (MODEL.md section G).
Layout make_layout(const Params &p) {
  Layout L;
  const GeometryParams &G = p.geometry;
  const double l[9] = {0.0, G.l1_m, G.l2_m, G.l3_m, G.l4_m, G.l5_m, G.l6_m, G.l7_m, G.l8_m};  // l1..l8 of Tab. 4
  const double b[6] = {0.0, G.b1_m, G.b2_m, G.b3_m, G.b4_m, G.b5_m};                        // b1..b5
  // [G1] layout along x (forward, origin at the articulation joint)
  const double x_rf = -l[6];                 // rear frame CG
  const double x_w = -(l[5] + l[6]);         // rear axle
  const double x_mr = x_rf + l[4];           // rear cab mounts (3, 4)
  const double x_mf = x_mr + l[2] + l[3];    // front cab mounts (1, 2)
  const double x_c = x_mf - l[2];            // cab CG
  const double x_ff = l[7];                  // front frame CG
  const double x_d = l[8];                   // drum axle
  const double mf = p.frames.front_mass_kg, mr = p.frames.rear_mass_kg;
  const double x_G = (mf * x_ff + mr * x_rf) / (mf + mr);  // [G2] frames' common CG
  L.wheelbase_m = x_d - x_w;
  L.x_seat_m = -l[1];   // Eq. 12: z_cs = z_c - l1 phi_c - b1 theta_c
  L.y_seat_m = -b[1];
  const double xm[4] = {x_mf, x_mf, x_mr, x_mr};
  const double ym[4] = {b[2], -b[3], b[2], -b[3]};  // Eq. 2: b2 left, b3 right
  for (int i = 0; i < 4; ++i) {
    L.xc_mount_m[i] = xm[i] - x_c;
    L.xf_mount_m[i] = xm[i] - x_G;
    L.y_mount_m[i] = ym[i];
    const bool front = i < 2;
    L.k_mount_Npm[i] = front ? p.cab_mounts.k_front_Npm : p.cab_mounts.k_rear_Npm;
    L.c_mount_Nspm[i] = front ? p.cab_mounts.c_front_Nspm : p.cab_mounts.c_rear_Nspm;
    L.ch_mount_Ns2pm2[i] = front ? p.cab_mounts.ch_front_Ns2pm2 : p.cab_mounts.ch_rear_Ns2pm2;
  }
  L.xf_drum_m = x_d - x_G;
  L.xf_wheel_m = x_w - x_G;
  L.y_iso_m[0] = b[4];
  L.y_iso_m[1] = -b[5];
  L.y_wheel_m[0] = b[4];
  L.y_wheel_m[1] = -b[5];
  // [D1] two contact points at +-W/(2 sqrt 3): same heave and roll stiffness as a uniform line contact
  L.y_soil_m[0] = p.drum.width_m / (2.0 * std::sqrt(3.0));
  L.y_soil_m[1] = -L.y_soil_m[0];
  // [G3] frames' pitch inertia about their common CG (parallel-axis theorem)
  const double I_phi_f = p.frames.front_pitch_inertia_kgm2 + p.frames.rear_pitch_inertia_kgm2 +
                         mf * (x_ff - x_G) * (x_ff - x_G) + mr * (x_rf - x_G) * (x_rf - x_G);
  L.mass_kg_kgm2 << p.seat.mass_kg, p.cab.mass_kg, p.cab.pitch_inertia_kgm2, p.cab.roll_inertia_kgm2, mf + mr, I_phi_f,
      p.frames.front_roll_inertia_kgm2, p.frames.rear_roll_inertia_kgm2, p.drum.mass_kg, p.drum.roll_inertia_kgm2;
  L.inv_mass_per_kg_kgm2 = L.mass_kg_kgm2.cwiseInverse();
  return L;
}
}  // namespace

Model::Model(const Params &p, Seat seat) : p_(p), seat_(seat), L_(make_layout(p)) {
  g_ = p.sim.gravity_mps2;
  init_seat(p, seat);
  init_constants(p);
}

// The seat spring [S1]-[S3], its weight adjustment [S6], the static position, the end stops [S7].
void Model::init_seat(const Params &p, Seat seat) {
  spring_.qzss = seat_has_qzss(seat);
  spring_.k_s_Npm = p.seat.k_s_Npm;
  spring_.a_m = p.qzss.a_m;
  spring_.b_m = p.qzss.a_m / p.qzss.beta2;                  // beta2 = a/b
  spring_.c_m = p.qzss.beta1 * spring_.b_m;                   // beta1 = c/b
  spring_.Z0_m = std::sqrt(spring_.c_m * spring_.c_m - (spring_.a_m - spring_.b_m) * (spring_.a_m - spring_.b_m));  // Eq. 14
  spring_.k_n_Npm = 0.5 * p.qzss.alpha * p.seat.k_s_Npm;      // alpha = 2 k_n / k_s
  spring_.c2_m2 = spring_.c_m * spring_.c_m;
  spring_.two_k_n_Npm = 2.0 * spring_.k_n_Npm;
  // [S6] weight adjustment: at the design point Z = Z0 the horizontal springs are horizontal (no vertical
  // force), so k_s (Z0 - Z_adj) = m_s g puts the static position exactly there.
  spring_.Z_adj_m = p.seat.weight_adjust ? spring_.Z0_m - p.seat.mass_kg * g_ / p.seat.k_s_Npm : 0.0;
  c_seat_ = p.seat.c_s_Nspm;
  {  // static compression: F_spring(Z) = m_s g (monotone; bisection) -> reference of the end stops
    double lo = -1.0, hi = spring_.qzss ? spring_.Z0_m + 0.999 * spring_.c_m : 10.0;
    if (spring_.qzss) lo = spring_.Z0_m - 0.999 * spring_.c_m;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (spring_.force(mid) < p.seat.mass_kg * g_ ? lo : hi) = mid;
    }
    Y_static_ = -0.5 * (lo + hi);
  }
  stop_clear_ = p.seat.end_stop_m;
  stop_k_ = p.seat.end_stop_k_Npm;
  stop_prog_inv_ = p.seat.end_stop_prog_m > 0.0 ? 1.0 / p.seat.end_stop_prog_m : 0.0;
  stop_c_ = stop_prog_inv_ > 0.0 ? p.seat.end_stop_c_Nspm : 0.0;
  semi_active_ = seat_is_semi_active(seat);
}

// The per-run constants of deriv(): drum soil, wheels, exciter, gravity, the cab-mount pairs.
void Model::init_constants(const Params &p) {
  // drum soil per half [D2]
  kps_h_ = 0.5 * p.drum_soil.k_ps_Npm;
  kes_h_ = 0.5 * p.drum_soil.k_es_Npm;
  ces_h_ = 0.5 * p.drum_soil.c_es_Nspm;
  inv_ces_h_ = ces_h_ > 0.0 ? 1.0 / ces_h_ : 0.0;
  kes_over_ces_ = kes_h_ * inv_ces_h_;
  inv_cw_ = p.wheels.c_Nspm > 0.0 ? 1.0 / p.wheels.c_Nspm : 0.0;
  renew_rate_ = p.drum_soil.renewal_length_m > 0.0 ? p.sim.speed_mps / p.drum_soil.renewal_length_m : 0.0;  // [D4]
  exc_omega_ = 2.0 * M_PI * p.exciter.freq_Hz;
  exc_amp_ = p.exciter.enabled ? p.exciter.eccentric_moment_kgm * exc_omega_ * exc_omega_ : 0.0;  // [X1]
  if (p.wheel_soil.enabled) wheel_table_.build(p.wheels, p.wheel_soil);
  // per-run constants of deriv()
  for (int i = 0; i < kNDof; ++i) Q_gravity_[i] = 0.0;
  for (int i : {kZs, kZc, kZf, kZd}) Q_gravity_[i] = -L_.mass_kg_kgm2[i] * g_;  // [E2]
  iso_k_ = p.drum.iso_k_Npm;
  iso_c_ = p.drum.iso_c_Nspm;
  soil_elastic_ = p.drum_soil.model == DrumSoilModel::Elastic;
  wheel_soil_ = p.wheel_soil.enabled;
  wheel_k_ = p.wheels.k_Npm;
  wheel_c_ = p.wheels.c_Nspm;
  tau_s_ = p.actuator.tau_s;
  // deriv() groups the cab mounts in pairs with a common lever arm (G1: 1, 2 front; 3, 4 rear)
  if (L_.xc_mount_m[0] != L_.xc_mount_m[1] || L_.xc_mount_m[2] != L_.xc_mount_m[3] || L_.xf_mount_m[0] != L_.xf_mount_m[1] ||
      L_.xf_mount_m[2] != L_.xf_mount_m[3])
    throw std::logic_error("cab mount pairs must share their x position");
  for (int pr = 0; pr < 2; ++pr) {
    MountPair &M = mount_pair_[pr];
    const int i = 2 * pr;
    M.xc = L_.xc_mount_m[i];
    M.xf = L_.xf_mount_m[i];
    M.y << L_.y_mount_m[i], L_.y_mount_m[i + 1];
    M.k << L_.k_mount_Npm[i], L_.k_mount_Npm[i + 1];
    M.c << L_.c_mount_Nspm[i], L_.c_mount_Nspm[i + 1];
    M.ch << L_.ch_mount_Ns2pm2[i], L_.ch_mount_Ns2pm2[i + 1];
  }
  y_iso2_ << L_.y_iso_m[0], L_.y_iso_m[1];
}

// [S7] elastomer end stops: F = max(0, k0 p (1 + (p/p_s)^2) + c (p/p_s) p'), p = |e| - clearance > 0 the
// penetration into the buffer about the static position (progressive spring, damping growing with the
// compressed volume: zero force and zero damping at first contact); linear k0 p when p_s = 0.
double Model::end_stop_force(double e, double e_rate) const {
  const double pen = std::fabs(e) - stop_clear_;
  if (pen <= 0.0) return 0.0;
  const double sgn = e > 0.0 ? 1.0 : -1.0;
  const double r = pen * stop_prog_inv_;
  double F = stop_k_ * pen * (1.0 + r * r) + stop_c_ * r * (sgn * e_rate);
  if (F < 0.0) F = 0.0;
  return sgn * F;  // along e: the seat force is -F_stop
}

double Model::seat_rel(const State &x) const {
  return x[kZs] - (x[kZc] + L_.x_seat_m * x[kPhiC] + L_.y_seat_m * x[kThC]);  // [S5]
}
double Model::seat_rel_rate(const State &x) const {
  return x[kVel + kZs] - (x[kVel + kZc] + L_.x_seat_m * x[kVel + kPhiC] + L_.y_seat_m * x[kVel + kThC]);
}

// The element groups of deriv(), inlined into it (one pass per evaluation, as one function).
#define PLANT_DERIV_INLINE inline __attribute__((always_inline))

// seat suspension [S2] (Eq. 12 / Eq. 16): F_s = F_spring(Z) - (c_s + C) Y', Z = -Y; minus the end stop [S7]
PLANT_DERIV_INLINE void Model::seat_forces(const double *q, const double *v, const State &x, double Q[kNDof], Detail *det) const {
  const double Y = q[kZs] - (q[kZc] + L_.x_seat_m * q[kPhiC] + L_.y_seat_m * q[kThC]);
  const double Yd = v[kZs] - (v[kZc] + L_.x_seat_m * v[kPhiC] + L_.y_seat_m * v[kThC]);
  const double c_tot = c_seat_ + (semi_active_ ? x[kCact] : 0.0);
  double F = spring_.force(-Y) - c_tot * Yd;  // up on the seat
  double F_stop = 0.0;
  if (stop_clear_ > 0.0) F_stop = end_stop_force(Y - Y_static_, Yd);  // [S7]
  F -= F_stop;
  Q[kZs] += F;
  Q[kZc] -= F;
  Q[kPhiC] -= F * L_.x_seat_m;
  Q[kThC] -= F * L_.y_seat_m;
  if (det) {
    det->F_seat_N = F;
    det->F_stop_N = F_stop;
  }
}

// cab hydraulic mounts [M1] (Eq. 2): F_i = -(k_i delta_i + c_i delta_i' + c_h,i delta_i' |delta_i'|) on the cab,
// extension delta_i = (z_c + xc_i phi_c + y_i theta_c) - (z_f + xf_i phi_f + y_i theta_rf)
// = [dz + xc phi_c - xf phi_f]_pair + y_i (theta_c - theta_rf). Each pair (left, right) as one Array2d.
PLANT_DERIV_INLINE void Model::mount_forces(const double *q, const double *v, double Q[kNDof]) const {
  const double dz = q[kZc] - q[kZf], dzd = v[kZc] - v[kZf];
  const double dth = q[kThC] - q[kThRf], dthd = v[kThC] - v[kThRf];
  double Fz = 0.0, Fphi_c = 0.0, Fphi_f = 0.0, Fy = 0.0;
  for (const MountPair &M : mount_pair_) {  // front (mounts 1, 2), rear (3, 4)
    const double b = dz + M.xc * q[kPhiC] - M.xf * q[kPhiF];
    const double bd = dzd + M.xc * v[kPhiC] - M.xf * v[kPhiF];
    const Eigen::Array2d d = b + M.y * dth;     // extensions (left, right), m
    const Eigen::Array2d dd = bd + M.y * dthd;  // their rates, m/s
    const Eigen::Array2d F = -(M.k * d + M.c * dd + M.ch * dd * dd.abs());  // on the cab, N
    const double Fp = F.sum();
    Fy += (F * M.y).sum();
    Fz += Fp;
    Fphi_c += Fp * M.xc;
    Fphi_f += Fp * M.xf;
  }
  Q[kZc] += Fz;
  Q[kPhiC] += Fphi_c;
  Q[kThC] += Fy;
  Q[kZf] -= Fz;
  Q[kPhiF] -= Fphi_f;
  Q[kThRf] -= Fy;
}

// drum isolators [I1] (Eq. 4 first line): F_j = -(k_d delta_j + c_d delta_j') on the drum,
// delta_j = (z_d + y_j theta_d) - (z_f + xf_d phi_f + y_j theta_ff)
PLANT_DERIV_INLINE void Model::isolator_forces(const double *q, const double *v, double Q[kNDof]) const {
  const double b = q[kZd] - q[kZf] - L_.xf_drum_m * q[kPhiF];
  const double bd = v[kZd] - v[kZf] - L_.xf_drum_m * v[kPhiF];
  const double r = q[kThD] - q[kThFf], rd = v[kThD] - v[kThFf];
  const Eigen::Array2d d = b + y_iso2_ * r;  // (left, right), m
  const Eigen::Array2d dd = bd + y_iso2_ * rd;
  const Eigen::Array2d F = -(iso_k_ * d + iso_c_ * dd);  // on the drum, N
  const double Fz = F.sum(), Fy = (F * y_iso2_).sum();
  Q[kZd] += Fz;
  Q[kThD] += Fy;
  Q[kZf] -= Fz;
  Q[kPhiF] -= Fz * L_.xf_drum_m;
  Q[kThFf] -= Fy;
}

// drum-soil contact [D2]-[D4], per half: d = q_env - (z_d + y_c theta_d) = p + u;
// contact F = min(F_el, F_y), F_el = k_es u + c_es (d' + r p), F_y = k_ps p [D3]; hop F = 0 [D3c]
PLANT_DERIV_INLINE void Model::soil_forces(const State &x, const Inputs &in, const SoilPhase ph[2], const bool *load,
                                          State &dx, double Q[kNDof], Detail *det) const {
  const double *q = x.data();
  const double *v = x.data() + kVel;
  double Fz = 0.0, Fy = 0.0;
  for (int j = 0; j < 2; ++j) {
    const double y = q[kZd] + L_.y_soil_m[j] * q[kThD];
    const double yd = v[kZd] + L_.y_soil_m[j] * v[kThD];
    const double d = in.q_drum_m[j] - y;  // penetration below the virgin surface
    const double dd = in.qd_drum_mps[j] - yd;
    const double u = x[kSoilU + j], pl = x[kSoilP + j];
    double F = 0.0, du = 0.0, dp = 0.0;
    if (soil_elastic_) {
      if (d > 0.0) F = std::max(0.0, kes_h_ * d + ces_h_ * dd);  // [D6] F = max(0, k_es d + c_es d')
    } else if (ph[j] == SoilPhase::Contact) {
      // [D3] loading / unloading as one complementarity: the plastic front advances only at the yield
      // force k_ps p (loading, p' = d' - u'), otherwise it is frozen apart from the renewal (unloading,
      // p' = -r p). Force and rates are continuous across the switch (MODEL.md D3).
      const double F_el = kes_h_ * u + ces_h_ * (dd + renew_rate_ * pl);  // unloading-branch force
      const double F_y = kps_h_ * pl;                                      // yield force (hardening)
      if (load ? !load[j] : F_el <= F_y) {  // unloading / elastic reloading [D3b]
        F = F_el;
        dp = -renew_rate_ * pl;
      } else {  // loading [D3a]: F = k_ps p = k_es u + c_es u'
        F = F_y;
        dp = dd - (F_y - kes_h_ * u) * inv_ces_h_;
      }
      du = dd - dp;
    } else {  // hop [D3c]: no contact; the surface recovers elastically, the set relaxes (renewal)
      du = -kes_over_ces_ * u;
      dp = -renew_rate_ * pl;
    }
    dx[kSoilU + j] = du;
    dx[kSoilP + j] = dp;
    Fz += F;
    Fy += F * L_.y_soil_m[j];
    if (det) det->F_soil_N[j] = F;
  }
  Q[kZd] += Fz;
  Q[kThD] += Fy;
}

// rear wheels [W4] (Eq. 9): tyre (k_w, c_w) and Bekker-Wong soil in series through a massless node,
// F = F_gw(s) [W3] (s = q - y_n, tabulated), y_n' = y_p' + (F - k_w (y_n - y_p)) / c_w
PLANT_DERIV_INLINE void Model::wheel_forces(const State &x, const Inputs &in, State &dx, double Q[kNDof],
                                           Detail *det) const {
  const double *q = x.data();
  const double *v = x.data() + kVel;
  const double b = q[kZf] + L_.xf_wheel_m * q[kPhiF];
  const double bd = v[kZf] + L_.xf_wheel_m * v[kPhiF];
  double Fz = 0.0, Fy = 0.0;
  for (int j = 0; j < 2; ++j) {
    const double yp = b + L_.y_wheel_m[j] * q[kThRf];  // wheel hub
    const double ypd = bd + L_.y_wheel_m[j] * v[kThRf];
    double F;
    if (wheel_soil_) {
      const double yn = x[kWheelN + j];
      const double s = in.q_wheel_m[j] - yn;  // sinkage
      F = wheel_table_.force(s);
      const double dt = yn - yp;  // tyre compression
      dx[kWheelN + j] = ypd + (F - wheel_k_ * dt) * inv_cw_;
    } else {  // [W5] tyre on rigid ground, unilateral: F = max(0, k_w dt + c_w dt') for dt > 0
      const double dt = in.q_wheel_m[j] - yp, dtd = in.qd_wheel_mps[j] - ypd;
      F = dt > 0.0 ? std::max(0.0, wheel_k_ * dt + wheel_c_ * dtd) : 0.0;
      dx[kWheelN + j] = 0.0;
    }
    Fz += F;
    Fy += F * L_.y_wheel_m[j];
    if (det) det->F_wheel_N[j] = F;
  }
  Q[kZf] += Fz;
  Q[kPhiF] += Fz * L_.xf_wheel_m;
  Q[kThRf] += Fy;
}

// The element forces are accumulated per group of attachment points that share a lever arm (the two
// cab mounts of a pair, the two isolators, the two drum-soil halves, the two wheels): the relative
// heave/pitch of a group is formed once and each member adds its roll lever only, and the generalised
// forces of a group are applied once (sum F, sum F y). Same equations as listed per element in MODEL.md.
PLANT_DERIV_INLINE void Model::deriv_inline(const State &x, const Inputs &in, const SoilPhase ph[2], State *dxp,
                                           Detail *det, const bool *load) const {
  State &dx = *dxp;
  const double *q = x.data();
  const double *v = x.data() + kVel;
  double Q[kNDof];
  for (int i = 0; i < kNDof; ++i) Q[i] = Q_gravity_[i];  // gravity [E2]

  seat_forces(q, v, x, Q, det);
  mount_forces(q, v, Q);
  isolator_forces(q, v, Q);
  // exciter [X1]: F_e = m_e e w^2 sin(w t) on the drum heave (evaluated by the caller: in.f_exc_N)
  Q[kZd] += in.f_exc_N;
  soil_forces(x, in, ph, load, dx, Q, det);
  wheel_forces(x, in, dx, Q, det);
  // actuator [A1]: C' = (C_cmd - C) / tau (tau = 0: C = C_cmd, set by the caller)
  dx[kCact] = tau_s_ > 0.0 ? (in.c_cmd_Nspm - x[kCact]) / tau_s_ : 0.0;
  for (int i = 0; i < kNDof; ++i) {
    dx[kPos + i] = v[i];
    dx[kVel + i] = Q[i] * L_.inv_mass_per_kg_kgm2[i];  // [E1] q'' = M^-1 Q, M diagonal
  }
}

// Two instances of the same evaluation: with the element forces for det, and (the integrators' stages)
// without, where the compiler drops the stores.
void Model::deriv(const State &x, const Inputs &in, const SoilPhase ph[2], State *dxp, Detail *det,
                  const bool *load) const {
  if (det)
    deriv_inline(x, in, ph, dxp, det, load);
  else
    deriv_inline(x, in, ph, dxp, nullptr, load);
}

double Model::contact_event(const State &x, const Inputs &in, int j, SoilPhase ph) const {
  if (p_.drum_soil.model != DrumSoilModel::AdamKopf) return -1e300;
  const double y = x[kZd] + L_.y_soil_m[j] * x[kThD];
  const double yd = x[kVel + kZd] + L_.y_soil_m[j] * x[kVel + kThD];
  const double d = in.q_drum_m[j] - y, dd = in.qd_drum_mps[j] - yd;
  const double u = x[kSoilU + j], pl = x[kSoilP + j];
  if (ph == SoilPhase::Hop) return d - pl - u;  // touchdown on the recovering surface [D5]
  const double F = std::min(kes_h_ * u + ces_h_ * (dd + renew_rate_ * pl), kps_h_ * pl);
  return -F;  // lift-off when the contact force would become tensile [D5]
}

double Model::load_margin(const State &x, const Inputs &in, int j) const {
  const double yd = x[kVel + kZd] + L_.y_soil_m[j] * x[kVel + kThD];
  const double dd = in.qd_drum_mps[j] - yd;
  const double u = x[kSoilU + j], pl = x[kSoilP + j];
  return kes_h_ * u + ces_h_ * (dd + renew_rate_ * pl) - kps_h_ * pl;  // F_el - F_y, as in deriv() [D3]
}

double Model::energy(const State &x, const Inputs &in) const {
  double E = 0.0;
  for (int i = 0; i < kNDof; ++i) E += 0.5 * L_.mass_kg_kgm2[i] * x[kVel + i] * x[kVel + i];
  E += g_ * (L_.mass_kg_kgm2[kZs] * x[kZs] + L_.mass_kg_kgm2[kZc] * x[kZc] + L_.mass_kg_kgm2[kZf] * x[kZf] + L_.mass_kg_kgm2[kZd] * x[kZd]);
  E += spring_.potential(-seat_rel(x));
  for (int i = 0; i < 4; ++i) {
    const double d = (x[kZc] + L_.xc_mount_m[i] * x[kPhiC] + L_.y_mount_m[i] * x[kThC]) -
                     (x[kZf] + L_.xf_mount_m[i] * x[kPhiF] + L_.y_mount_m[i] * x[kThRf]);
    E += 0.5 * L_.k_mount_Npm[i] * d * d;
  }
  for (int j = 0; j < 2; ++j) {
    const double d = (x[kZd] + L_.y_iso_m[j] * x[kThD]) - (x[kZf] + L_.xf_drum_m * x[kPhiF] + L_.y_iso_m[j] * x[kThFf]);
    E += 0.5 * p_.drum.iso_k_Npm * d * d;
    const double pen = in.q_drum_m[j] - (x[kZd] + L_.y_soil_m[j] * x[kThD]);
    if (pen > 0) E += 0.5 * kes_h_ * pen * pen;
    const double dt = in.q_wheel_m[j] - (x[kZf] + L_.xf_wheel_m * x[kPhiF] + L_.y_wheel_m[j] * x[kThRf]);
    if (dt > 0) E += 0.5 * p_.wheels.k_Npm * dt * dt;
  }
  return E;
}

Equilibrium Model::equilibrium(const Inputs &in0) const {
  constexpr int N = kNDof + 4;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  const bool ak = p_.drum_soil.model == DrumSoilModel::AdamKopf;
  const bool ws = p_.wheel_soil.enabled;
  Inputs in = in0;
  in.f_exc_N = 0.0;
  const SoilPhase load[2] = {SoilPhase::Contact, SoilPhase::Contact};
  auto to_state = [&](const Vec &v) {
    State x = State::Zero();
    x.head<kNDof>() = v.head<kNDof>();
    for (int j = 0; j < 2; ++j) {
      // static loading branch: u' = 0 gives k_ps (d - u) = k_es u, so u = k_ps d / (k_ps + k_es), p = d - u
      const double d = in.q_drum_m[j] - (x[kZd] + L_.y_soil_m[j] * x[kThD]);
      x[kSoilU + j] = ak ? kps_h_ * d / (kps_h_ + kes_h_) : 0.0;
      x[kSoilP + j] = ak ? d - x[kSoilU + j] : 0.0;
      x[kWheelN + j] = ws ? v[kNDof + 2 + j] : in.q_wheel_m[j];
    }
    x[kCact] = in.c_cmd_Nspm;
    return x;
  };
  auto residual = [&](const Vec &v) {
    State x = to_state(v), dx;
    deriv(x, in, load, &dx);
    Vec r;
    for (int i = 0; i < kNDof; ++i) r[i] = dx[kVel + i] * L_.mass_kg_kgm2[i];
    for (int j = 0; j < 2; ++j) {
      r[kNDof + j] = v[kNDof + j];  // unused unknown (u is eliminated above)
      r[kNDof + 2 + j] = ws ? dx[kWheelN + j] * p_.wheels.c_Nspm : v[kNDof + 2 + j];
    }
    return r;
  };
  // initial guess: everything 5 cm down, the seat at its design compression, soils in contact
  Vec v = Vec::Zero();
  v[kZc] = v[kZf] = v[kZd] = -0.05;
  v[kZs] = v[kZc] - spring_.Z0_m;
  for (int j = 0; j < 2; ++j) {
    v[kNDof + j] = 0.0;
    v[kNDof + 2 + j] = ws ? in.q_wheel_m[j] - 0.03 : 0.0;
  }
  Vec r = residual(v);
  double W = 0.0;  // total weight: the force scale of the residual tolerance
  for (int i : {kZs, kZc, kZf, kZd}) W += L_.mass_kg_kgm2[i] * g_;
  const double tol = 1e-9 * W;
  for (int it = 0; it < 200 && r.lpNorm<Eigen::Infinity>() > tol; ++it) {
    Mat J;
    for (int c = 0; c < N; ++c) {
      Vec vp = v, vm = v;
      const double h = 1e-7;
      vp[c] += h;
      vm[c] -= h;
      J.col(c) = (residual(vp) - residual(vm)) / (2 * h);
    }
    Vec dv = J.fullPivLu().solve(-r);
    double lam = 1.0, n0 = r.norm();
    Vec vn;
    Vec rn;
    for (int ls = 0; ls < 40; ++ls) {
      vn = v + lam * dv;
      rn = residual(vn);
      if (std::isfinite(rn.norm()) && rn.norm() < n0) break;
      lam *= 0.5;
    }
    if (!(rn.norm() < n0)) break;
    v = vn;
    r = rn;
  }
  if (!(r.lpNorm<Eigen::Infinity>() <= 100 * tol))
    throw std::runtime_error("static equilibrium did not converge (residual " +
                             std::to_string(r.lpNorm<Eigen::Infinity>()) + " N)");
  Equilibrium e{};
  e.x = to_state(v);
  const State &x = e.x;
  e.seat_Z_m = -seat_rel(x);
  for (int i = 0; i < 4; ++i)
    e.cab_mount_defl_m[i] = -((x[kZc] + L_.xc_mount_m[i] * x[kPhiC] + L_.y_mount_m[i] * x[kThC]) -
                              (x[kZf] + L_.xf_mount_m[i] * x[kPhiF] + L_.y_mount_m[i] * x[kThRf]));
  Detail det;
  State dx;
  deriv(x, in, load, &dx, &det);
  for (int j = 0; j < 2; ++j) {
    e.iso_defl_m[j] = ((x[kZd] + L_.y_iso_m[j] * x[kThD]) - (x[kZf] + L_.xf_drum_m * x[kPhiF] + L_.y_iso_m[j] * x[kThFf]));
    e.drum_soil_d_m[j] = in.q_drum_m[j] - (x[kZd] + L_.y_soil_m[j] * x[kThD]);
    e.drum_soil_F_N[j] = det.F_soil_N[j];
    const double yp = x[kZf] + L_.xf_wheel_m * x[kPhiF] + L_.y_wheel_m[j] * x[kThRf];
    e.tyre_defl_m[j] = ws ? x[kWheelN + j] - yp : in.q_wheel_m[j] - yp;
    e.wheel_sinkage_m[j] = ws ? in.q_wheel_m[j] - x[kWheelN + j] : 0.0;
    e.wheel_F_N[j] = det.F_wheel_N[j];
  }
  return e;
}

}  // namespace plant
