// The vibratory-roller plant (MODEL.md). Equation tags [..] refer to MODEL.md.
#include "model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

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
double SeatSpring::stiffness(double Z) const {
  double K = k_s;
  if (qzss) {
    const double y = Z0 - Z, r = std::sqrt(c * c - y * y);
    // d/dZ of 2 k_n y (1 + (b - a)/r) with dy/dZ = -1 and dr/dy = -y/r
    K -= 2.0 * k_n * (1.0 + (b - a) / r + (b - a) * y * y / (r * r * r));
  }
  return K;
}

double SeatSpring::potential(double Z) const {
  double V = 0.5 * k_s * (Z - Z_adj) * (Z - Z_adj);  // [S4]
  if (qzss) {
    const double y = Z0 - Z, x = a - std::sqrt(c * c - y * y);
    V += k_n * (b - x) * (b - x);  // two horizontal springs, 1/2 k_n (b - x)^2 each
  }
  return V;
}

// ------------------------------------------------------------------------------------------------ wheel soil
double WheelSoilTable::integrate(const WheelParams &w, const WheelSoilParams &s, double z0, int n) {
  if (z0 <= 0.0) return 0.0;
  const double r = w.radius_m, B = w.width_m;
  const double th_s = std::acos(std::max(-1.0, 1.0 - std::min(z0, r) / r));  // entry angle
  const double kk = s.k_c / B + s.k_phi;
  const double tanphi = std::tan(s.friction_deg * M_PI / 180.0);
  if (n % 2) ++n;
  const double hth = th_s / n;
  double sum = 0.0;
  const double cos_s = std::cos(th_s), sin_s = std::sin(th_s);
  // cos, sin of th = i hth by rotation (angle addition; error ~ n ulp, far below the quadrature error)
  const double cos_h = std::cos(hth), sin_h = std::sin(hth);
  double cos_th = 1.0, sin_th = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double th = i * hth;
    if (i > 0) {
      const double c0 = cos_th;
      cos_th = c0 * cos_h - sin_th * sin_h;
      sin_th = sin_th * cos_h + c0 * sin_h;
    }
    const double z = std::max(0.0, r * (cos_th - cos_s));     // [W1] local sinkage
    const double p = kk * (s.n == 1.0 ? z : std::pow(z, s.n));  // [W1] Bekker pressure (pow(z, 1) = z exactly)
    const double j = r * ((th_s - th) - (1.0 - s.slip) * (sin_s - sin_th));  // [W2] Wong
    const double tau = std::copysign((s.cohesion_Pa + p * tanphi) * (1.0 - std::exp(-std::fabs(j) / s.shear_K_m)), j);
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
}

// ------------------------------------------------------------------------------------------------ model
Model::Model(const Params &p, Seat seat) : p_(p), seat_(seat) {
  const auto &G = p.geometry;
  const double *l = G.l_m, *b = G.b_m;
  g_ = p.sim.gravity_mps2;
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
  L_.x_frames_cg = x_G;
  L_.wheelbase_m = x_d - x_w;
  L_.x_seat = -l[1];   // Eq. 12: z_cs = z_c - l1 phi_c - b1 theta_c
  L_.y_seat = -b[1];
  const double xm[4] = {x_mf, x_mf, x_mr, x_mr};
  const double ym[4] = {b[2], -b[3], b[2], -b[3]};  // Eq. 2: b2 left, b3 right
  for (int i = 0; i < 4; ++i) {
    L_.xc_mount[i] = xm[i] - x_c;
    L_.xf_mount[i] = xm[i] - x_G;
    L_.y_mount[i] = ym[i];
    const bool front = i < 2;
    L_.k_mount[i] = front ? p.cab_mounts.k_front_Npm : p.cab_mounts.k_rear_Npm;
    L_.c_mount[i] = front ? p.cab_mounts.c_front_Nspm : p.cab_mounts.c_rear_Nspm;
    L_.ch_mount[i] = front ? p.cab_mounts.ch_front_Ns2pm2 : p.cab_mounts.ch_rear_Ns2pm2;
  }
  L_.xf_drum = x_d - x_G;
  L_.xf_wheel = x_w - x_G;
  L_.y_iso[0] = b[4];
  L_.y_iso[1] = -b[5];
  L_.y_wheel[0] = b[4];
  L_.y_wheel[1] = -b[5];
  // [D1] two contact points at +-W/(2 sqrt 3): same heave and roll stiffness as a uniform line contact
  L_.y_soil[0] = p.drum.width_m / (2.0 * std::sqrt(3.0));
  L_.y_soil[1] = -L_.y_soil[0];
  // [G3] frames' pitch inertia about their common CG (parallel-axis theorem)
  const double I_phi_f = p.frames.front_pitch_inertia_kgm2 + p.frames.rear_pitch_inertia_kgm2 +
                         mf * (x_ff - x_G) * (x_ff - x_G) + mr * (x_rf - x_G) * (x_rf - x_G);
  L_.mass << p.seat.mass_kg, p.cab.mass_kg, p.cab.pitch_inertia_kgm2, p.cab.roll_inertia_kgm2, mf + mr, I_phi_f,
      p.frames.front_roll_inertia_kgm2, p.frames.rear_roll_inertia_kgm2, p.drum.mass_kg, p.drum.roll_inertia_kgm2;
  L_.inv_mass = L_.mass.cwiseInverse();

  // seat spring [S1]-[S3]
  spring_.qzss = seat_has_qzss(seat);
  spring_.k_s = p.seat.k_s_Npm;
  spring_.a = p.qzss.a_m;
  spring_.b = p.qzss.a_m / p.qzss.beta2;                  // beta2 = a/b
  spring_.c = p.qzss.beta1 * spring_.b;                   // beta1 = c/b
  spring_.Z0 = std::sqrt(spring_.c * spring_.c - (spring_.a - spring_.b) * (spring_.a - spring_.b));  // Eq. 14
  spring_.k_n = 0.5 * p.qzss.alpha * p.seat.k_s_Npm;      // alpha = 2 k_n / k_s
  // [S6] weight adjustment: at the design point Z = Z0 the horizontal springs are horizontal (no vertical
  // force), so k_s (Z0 - Z_adj) = m_s g puts the static position exactly there.
  spring_.Z_adj = p.seat.weight_adjust ? spring_.Z0 - p.seat.mass_kg * g_ / p.seat.k_s_Npm : 0.0;
  c_seat_ = p.seat.c_s_Nspm;
  {  // static compression: F_spring(Z) = m_s g (monotone; bisection) -> reference of the end stops
    double lo = -1.0, hi = spring_.qzss ? spring_.Z0 + 0.999 * spring_.c : 10.0;
    if (spring_.qzss) lo = spring_.Z0 - 0.999 * spring_.c;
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
  for (int i : {kZs, kZc, kZf, kZd}) Q_gravity_[i] = -L_.mass[i] * g_;  // [E2]
  iso_k_ = p.drum.iso_k_Npm;
  iso_c_ = p.drum.iso_c_Nspm;
  soil_elastic_ = p.drum_soil.model == DrumSoilModel::Elastic;
  wheel_soil_ = p.wheel_soil.enabled;
  wheel_k_ = p.wheels.k_Npm;
  wheel_c_ = p.wheels.c_Nspm;
  tau_s_ = p.actuator.tau_s;
  // deriv() groups the cab mounts in pairs with a common lever arm (G1: 1, 2 front; 3, 4 rear)
  if (L_.xc_mount[0] != L_.xc_mount[1] || L_.xc_mount[2] != L_.xc_mount[3] || L_.xf_mount[0] != L_.xf_mount[1] ||
      L_.xf_mount[2] != L_.xf_mount[3])
    throw std::logic_error("cab mount pairs must share their x position");
  for (int pr = 0; pr < 2; ++pr) {
    MountPair &M = mount_pair_[pr];
    const int i = 2 * pr;
    M.xc = L_.xc_mount[i];
    M.xf = L_.xf_mount[i];
    M.y << L_.y_mount[i], L_.y_mount[i + 1];
    M.k << L_.k_mount[i], L_.k_mount[i + 1];
    M.c << L_.c_mount[i], L_.c_mount[i + 1];
    M.ch << L_.ch_mount[i], L_.ch_mount[i + 1];
  }
  y_iso2_ << L_.y_iso[0], L_.y_iso[1];
}

// [S7] elastomer end stops about the static position: penetration p = |e| - clearance into the buffer,
// force k0 p (1 + (p/p_s)^2) + c (p/p_s) dp/dt (progressive spring, damping growing with the compressed
// volume: zero force and zero damping at first contact), never pulling (>= 0); linear k0 p when p_s = 0.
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
  return x[kZs] - (x[kZc] + L_.x_seat * x[kPhiC] + L_.y_seat * x[kThC]);  // [S5]
}
double Model::seat_rel_rate(const State &x) const {
  return x[kVel + kZs] - (x[kVel + kZc] + L_.x_seat * x[kVel + kPhiC] + L_.y_seat * x[kVel + kThC]);
}

// The element forces are accumulated per group of attachment points that share a lever arm (the two
// cab mounts of a pair, the two isolators, the two drum-soil halves, the two wheels): the relative
// heave/pitch of a group is formed once and each member adds its roll lever only, and the generalised
// forces of a group are applied once (sum F, sum F y). Same equations as listed per element in MODEL.md.
void Model::deriv(const State &x, const Inputs &in, const SoilPhase ph[2], State *dxp, Detail *det,
                  const bool *load) const {
  State &dx = *dxp;
  const double *q = x.data();
  const double *v = x.data() + kVel;
  double Q[kNDof];
  for (int i = 0; i < kNDof; ++i) Q[i] = Q_gravity_[i];  // gravity [E2]

  // seat suspension [S2] (Eq. 12 / Eq. 16)
  {
    const double Y = q[kZs] - (q[kZc] + L_.x_seat * q[kPhiC] + L_.y_seat * q[kThC]);
    const double Yd = v[kZs] - (v[kZc] + L_.x_seat * v[kPhiC] + L_.y_seat * v[kThC]);
    const double c_tot = c_seat_ + (semi_active_ ? x[kCact] : 0.0);
    double F = spring_.force(-Y) - c_tot * Yd;  // up on the seat
    double F_stop = 0.0;
    if (stop_clear_ > 0.0) F_stop = end_stop_force(Y - Y_static_, Yd);  // [S7]
    F -= F_stop;
    Q[kZs] += F;
    Q[kZc] -= F;
    Q[kPhiC] -= F * L_.x_seat;
    Q[kThC] -= F * L_.y_seat;
    if (det) {
      det->F_seat = F;
      det->F_stop = F_stop;
    }
  }
  // cab hydraulic mounts [M1] (Eq. 2): extension delta_i = (z_c + xc_i phi_c + y_i theta_c) -
  // (z_f + xf_i phi_f + y_i theta_rf) = [dz + xc phi_c - xf phi_f]_pair + y_i (theta_c - theta_rf);
  // force on the cab -(k delta + c delta' + c_h delta'|delta'|). Each pair (left, right) as one Array2d.
  {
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
  // drum isolators [I1] (Eq. 4 first line): delta_j = (z_d + y_j theta_d) - (z_f + xf_d phi_f + y_j theta_ff)
  {
    const double b = q[kZd] - q[kZf] - L_.xf_drum * q[kPhiF];
    const double bd = v[kZd] - v[kZf] - L_.xf_drum * v[kPhiF];
    const double r = q[kThD] - q[kThFf], rd = v[kThD] - v[kThFf];
    const Eigen::Array2d d = b + y_iso2_ * r;  // (left, right), m
    const Eigen::Array2d dd = bd + y_iso2_ * rd;
    const Eigen::Array2d F = -(iso_k_ * d + iso_c_ * dd);  // on the drum, N
    const double Fz = F.sum(), Fy = (F * y_iso2_).sum();
    Q[kZd] += Fz;
    Q[kThD] += Fy;
    Q[kZf] -= Fz;
    Q[kPhiF] -= Fz * L_.xf_drum;
    Q[kThFf] -= Fy;
  }
  // exciter [X1]
  Q[kZd] += in.f_exc;
  // drum-soil contact [D2]-[D4]
  {
    double Fz = 0.0, Fy = 0.0;
    for (int j = 0; j < 2; ++j) {
      const double y = q[kZd] + L_.y_soil[j] * q[kThD];
      const double yd = v[kZd] + L_.y_soil[j] * v[kThD];
      const double d = in.q_drum[j] - y;  // penetration below the virgin surface
      const double dd = in.qd_drum[j] - yd;
      const double u = x[kSoilU + j], pl = x[kSoilP + j];
      double F = 0.0, du = 0.0, dp = 0.0;
      if (soil_elastic_) {
        if (d > 0.0) F = std::max(0.0, kes_h_ * d + ces_h_ * dd);  // [D6]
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
      Fy += F * L_.y_soil[j];
      if (det) det->F_soil[j] = F;
    }
    Q[kZd] += Fz;
    Q[kThD] += Fy;
  }
  // rear wheels: tyre (k_w, c_w) and Bekker-Wong soil in series through a massless node [W4] (Eq. 9)
  {
    const double b = q[kZf] + L_.xf_wheel * q[kPhiF];
    const double bd = v[kZf] + L_.xf_wheel * v[kPhiF];
    double Fz = 0.0, Fy = 0.0;
    for (int j = 0; j < 2; ++j) {
      const double yp = b + L_.y_wheel[j] * q[kThRf];  // wheel hub
      const double ypd = bd + L_.y_wheel[j] * v[kThRf];
      double F;
      if (wheel_soil_) {
        const double yn = x[kWheelN + j];
        const double s = in.q_wheel[j] - yn;  // sinkage
        F = wheel_table_.force(s);
        const double dt = yn - yp;  // tyre compression
        dx[kWheelN + j] = ypd + (F - wheel_k_ * dt) * inv_cw_;
      } else {  // [W5] tyre on rigid ground, unilateral
        const double dt = in.q_wheel[j] - yp, dtd = in.qd_wheel[j] - ypd;
        F = dt > 0.0 ? std::max(0.0, wheel_k_ * dt + wheel_c_ * dtd) : 0.0;
        dx[kWheelN + j] = 0.0;
      }
      Fz += F;
      Fy += F * L_.y_wheel[j];
      if (det) det->F_wheel[j] = F;
    }
    Q[kZf] += Fz;
    Q[kPhiF] += Fz * L_.xf_wheel;
    Q[kThRf] += Fy;
  }
  // actuator [A1]
  dx[kCact] = tau_s_ > 0.0 ? (in.c_cmd - x[kCact]) / tau_s_ : 0.0;
  for (int i = 0; i < kNDof; ++i) {
    dx[kPos + i] = v[i];
    dx[kVel + i] = Q[i] * L_.inv_mass[i];  // [E1] diagonal mass matrix
  }
}

double Model::contact_event(const State &x, const Inputs &in, int j, SoilPhase ph) const {
  if (p_.drum_soil.model != DrumSoilModel::AdamKopf) return -1e300;
  const double y = x[kZd] + L_.y_soil[j] * x[kThD];
  const double yd = x[kVel + kZd] + L_.y_soil[j] * x[kVel + kThD];
  const double d = in.q_drum[j] - y, dd = in.qd_drum[j] - yd;
  const double u = x[kSoilU + j], pl = x[kSoilP + j];
  if (ph == SoilPhase::Hop) return d - pl - u;  // touchdown on the recovering surface [D5]
  const double F = std::min(kes_h_ * u + ces_h_ * (dd + renew_rate_ * pl), kps_h_ * pl);
  return -F;  // lift-off when the contact force would become tensile [D5]
}

double Model::load_margin(const State &x, const Inputs &in, int j) const {
  const double yd = x[kVel + kZd] + L_.y_soil[j] * x[kVel + kThD];
  const double dd = in.qd_drum[j] - yd;
  const double u = x[kSoilU + j], pl = x[kSoilP + j];
  return kes_h_ * u + ces_h_ * (dd + renew_rate_ * pl) - kps_h_ * pl;  // F_el - F_y, as in deriv() [D3]
}

double Model::energy(const State &x, const Inputs &in) const {
  double E = 0.0;
  for (int i = 0; i < kNDof; ++i) E += 0.5 * L_.mass[i] * x[kVel + i] * x[kVel + i];
  E += g_ * (L_.mass[kZs] * x[kZs] + L_.mass[kZc] * x[kZc] + L_.mass[kZf] * x[kZf] + L_.mass[kZd] * x[kZd]);
  E += spring_.potential(-seat_rel(x));
  for (int i = 0; i < 4; ++i) {
    const double d = (x[kZc] + L_.xc_mount[i] * x[kPhiC] + L_.y_mount[i] * x[kThC]) -
                     (x[kZf] + L_.xf_mount[i] * x[kPhiF] + L_.y_mount[i] * x[kThRf]);
    E += 0.5 * L_.k_mount[i] * d * d;
  }
  for (int j = 0; j < 2; ++j) {
    const double d = (x[kZd] + L_.y_iso[j] * x[kThD]) - (x[kZf] + L_.xf_drum * x[kPhiF] + L_.y_iso[j] * x[kThFf]);
    E += 0.5 * p_.drum.iso_k_Npm * d * d;
    const double pen = in.q_drum[j] - (x[kZd] + L_.y_soil[j] * x[kThD]);
    if (pen > 0) E += 0.5 * kes_h_ * pen * pen;
    const double dt = in.q_wheel[j] - (x[kZf] + L_.xf_wheel * x[kPhiF] + L_.y_wheel[j] * x[kThRf]);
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
  in.f_exc = 0.0;
  const SoilPhase load[2] = {SoilPhase::Contact, SoilPhase::Contact};
  auto to_state = [&](const Vec &v) {
    State x = State::Zero();
    x.head<kNDof>() = v.head<kNDof>();
    for (int j = 0; j < 2; ++j) {
      // static loading branch: u' = 0 gives k_ps (d - u) = k_es u, so u = k_ps d / (k_ps + k_es), p = d - u
      const double d = in.q_drum[j] - (x[kZd] + L_.y_soil[j] * x[kThD]);
      x[kSoilU + j] = ak ? kps_h_ * d / (kps_h_ + kes_h_) : 0.0;
      x[kSoilP + j] = ak ? d - x[kSoilU + j] : 0.0;
      x[kWheelN + j] = ws ? v[kNDof + 2 + j] : in.q_wheel[j];
    }
    x[kCact] = in.c_cmd;
    return x;
  };
  auto residual = [&](const Vec &v) {
    State x = to_state(v), dx;
    deriv(x, in, load, &dx);
    Vec r;
    for (int i = 0; i < kNDof; ++i) r[i] = dx[kVel + i] * L_.mass[i];
    for (int j = 0; j < 2; ++j) {
      r[kNDof + j] = v[kNDof + j];  // unused unknown (u is eliminated above)
      r[kNDof + 2 + j] = ws ? dx[kWheelN + j] * p_.wheels.c_Nspm : v[kNDof + 2 + j];
    }
    return r;
  };
  // initial guess: everything 5 cm down, the seat at its design compression, soils in contact
  Vec v = Vec::Zero();
  v[kZc] = v[kZf] = v[kZd] = -0.05;
  v[kZs] = v[kZc] - spring_.Z0;
  for (int j = 0; j < 2; ++j) {
    v[kNDof + j] = 0.0;
    v[kNDof + 2 + j] = ws ? in.q_wheel[j] - 0.03 : 0.0;
  }
  Vec r = residual(v);
  double W = 0.0;  // total weight: the force scale of the residual tolerance
  for (int i : {kZs, kZc, kZf, kZd}) W += L_.mass[i] * g_;
  const double tol = 1e-9 * W;
  int it = 0;
  for (; it < 200 && r.lpNorm<Eigen::Infinity>() > tol; ++it) {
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
  e.iterations = it;
  e.residual = r.lpNorm<Eigen::Infinity>();
  const State &x = e.x;
  e.seat_Z_m = -seat_rel(x);
  for (int i = 0; i < 4; ++i)
    e.cab_mount_defl_m[i] = -((x[kZc] + L_.xc_mount[i] * x[kPhiC] + L_.y_mount[i] * x[kThC]) -
                              (x[kZf] + L_.xf_mount[i] * x[kPhiF] + L_.y_mount[i] * x[kThRf]));
  Detail det;
  State dx;
  deriv(x, in, load, &dx, &det);
  for (int j = 0; j < 2; ++j) {
    e.iso_defl_m[j] = ((x[kZd] + L_.y_iso[j] * x[kThD]) - (x[kZf] + L_.xf_drum * x[kPhiF] + L_.y_iso[j] * x[kThFf]));
    e.drum_soil_d_m[j] = in.q_drum[j] - (x[kZd] + L_.y_soil[j] * x[kThD]);
    e.drum_soil_F_N[j] = det.F_soil[j];
    const double yp = x[kZf] + L_.xf_wheel * x[kPhiF] + L_.y_wheel[j] * x[kThRf];
    e.tyre_defl_m[j] = ws ? x[kWheelN + j] - yp : in.q_wheel[j] - yp;
    e.wheel_sinkage_m[j] = ws ? in.q_wheel[j] - x[kWheelN + j] : 0.0;
    e.wheel_F_N[j] = det.F_wheel[j];
  }
  return e;
}

// ------------------------------------------------------------------------------------------------ simulator
namespace {
double road_gq(const Params &p) {
  return p.road.road_class == "paper" ? p.road.paper_Gq_m3 : iso8608_gd_m3(p.road.road_class[0]);
}
}  // namespace

Simulator::Simulator(const Params &p, Seat seat)
    : model_(p, seat),
      road_(road_gq(p), p.road.n0_cpm, p.road.n00_cpm, p.sim.speed_mps, p.road.lr_correlation,
            static_cast<uint64_t>(p.sim.seed), 1e-3,
            (model_.layout().wheelbase_m + p.road.wheel_envelope_m + p.road.drum_envelope_m) / p.sim.speed_mps + 0.01,
            p.road.enabled) {
  // per-run constants of inputs_at() (the same divisions it made per call)
  wheel_delay_s_ = model_.layout().wheelbase_m / model_.params().sim.speed_mps;
  drum_window_s_ = model_.params().road.drum_envelope_m / model_.params().sim.speed_mps;
  wheel_window_s_ = model_.params().road.wheel_envelope_m / model_.params().sim.speed_mps;
  inv_drum_window_ = drum_window_s_ > 0.0 ? 1.0 / drum_window_s_ : 0.0;
  inv_wheel_window_ = wheel_window_s_ > 0.0 ? 1.0 / wheel_window_s_ : 0.0;
  integrator_ = p.sim.integrator;
  // [N1] RK4 at sim.step_s; [N5] ETDRK4 on the 1 ms control grid
  n_sub_ = integrator_ == Integrator::Rk4 ? static_cast<int>(std::lround(1e-3 / p.sim.step_s)) : 1;
  h_ = 1e-3 / n_sub_;
  etd_soil_ = p.drum_soil.model == DrumSoilModel::AdamKopf;
  if (etd_soil_) {  // the same per-half constants as Model (D1), so that N of a hop is exactly 0
    soil_kps_h_ = 0.5 * p.drum_soil.k_ps_Npm;
    soil_kes_h_ = 0.5 * p.drum_soil.k_es_Npm;
    const double ces_h = 0.5 * p.drum_soil.c_es_Nspm;
    soil_lam_ = (soil_kps_h_ + soil_kes_h_) / ces_h;
    soil_kappa_ = soil_kes_h_ * (1.0 / ces_h);
    soil_eps_ces_ = soil_kps_h_ / (soil_kps_h_ + soil_kes_h_) * ces_h;  // eps c_es, = k_ps/lam
    etd_contact_ = etd_coef(-soil_lam_, h_);
    etd_hop_ = etd_coef(-soil_kappa_, h_);
  }
  // exciter at the regular instants t_k + j h/2 by the angle-addition theorem [X1]:
  // sin(w (t_k + tau_j)) = sin(w t_k) cos(w tau_j) + cos(w t_k) sin(w tau_j)
  exc_cos_tau_.resize(static_cast<size_t>(2 * n_sub_ + 1));
  exc_sin_tau_.resize(exc_cos_tau_.size());
  for (int j = 0; j <= 2 * n_sub_; ++j) {
    const double tau = j * (0.5 * h_);
    exc_cos_tau_[static_cast<size_t>(j)] = std::cos(model_.exciter_omega() * tau);
    exc_sin_tau_[static_cast<size_t>(j)] = std::sin(model_.exciter_omega() * tau);
  }
  // road look-up of the regular stage times: t_k + j h/2 - {0, window} (drum) and - delay - {0, window}
  // (wheels) relative to grid index k [R4]-[R6] (only with both contact windows, else the general path)
  if (drum_window_s_ > 0.0 && wheel_window_s_ > 0.0 && road_.dt_s() == 1e-3) {
    stage_offsets_.resize(exc_cos_tau_.size());
    for (size_t j = 0; j < stage_offsets_.size(); ++j) {
      const double tau = static_cast<double>(j) * (0.5 * h_);
      StageOffsets &o = stage_offsets_[j];
      o.drum = road_.grid_offset(tau);
      o.drum_start = road_.grid_offset(tau - drum_window_s_);
      o.wheel = road_.grid_offset(tau - wheel_delay_s_);
      o.wheel_start = road_.grid_offset(tau - wheel_delay_s_ - wheel_window_s_);
    }
  }
  exc_sin_k_ = std::sin(model_.exciter_omega() * 0.0);
  exc_cos_k_ = std::cos(model_.exciter_omega() * 0.0);
  exc_sin_next_ = exc_sin_k_;
  Model::Inputs in;
  inputs_at(0.0, -1, &in);
  in.c_cmd = 0.0;
  eq_ = model_.equilibrium(in);
  x_ = eq_.x;
  ph_[0] = ph_[1] = SoilPhase::Contact;
}

void Simulator::set_command(double c) {
  c_cmd_ = c;
  cache_in_.c_cmd = c;  // the cached road/exciter inputs stay valid, only the command changes
  k1_valid_ = false;
  if (model_.params().actuator.tau_s <= 0.0) x_[kCact] = c;
}

State &Simulator::mutable_state() {
  k1_valid_ = false;
  return x_;
}

// Inputs at time t. j >= 0: t is the regular instant t_k + j h/2 of the current millisecond, and the
// exciter comes from the per-millisecond sin/cos (j = 0 and j = 2 n_sub are sin(w t_k), sin(w t_k+1)
// themselves, evaluated like Model::exciter(t)); j < 0: any time (event search), Model::exciter(t).
void Simulator::inputs_at(double t, int j, Model::Inputs *in) const {
  if (j >= 0 && !stage_offsets_.empty()) {  // regular stage time: per-run grid offsets (same formula)
    const StageOffsets &o = stage_offsets_[static_cast<size_t>(j)];
    road_.enveloped2_at(k_, o.drum, o.drum_start, inv_drum_window_, in->q_drum, in->qd_drum);
    road_.enveloped2_at(k_, o.wheel, o.wheel_start, inv_wheel_window_, in->q_wheel, in->qd_wheel);
  } else {
    const double tw = t - wheel_delay_s_;  // [R5] wheels follow
    // [R6] contact-patch enveloping
    road_.enveloped2(t, drum_window_s_, inv_drum_window_, in->q_drum, in->qd_drum);
    road_.enveloped2(tw, wheel_window_s_, inv_wheel_window_, in->q_wheel, in->qd_wheel);
  }
  in->c_cmd = c_cmd_;
  if (j < 0) {
    in->f_exc = model_.exciter(t);
  } else {
    const size_t u = static_cast<size_t>(j);
    const double s = j == 0 ? exc_sin_k_
                            : (j == 2 * n_sub_ ? exc_sin_next_ : exc_sin_k_ * exc_cos_tau_[u] + exc_cos_k_ * exc_sin_tau_[u]);
    in->f_exc = model_.exciter_amp() * s;  // [X1]
  }
}

// inputs_at() through the one-entry cache: the inputs are a function of t (and the command, which
// set_command() updates in the cache), so a hit returns what inputs_at(t) computed for that time.
void Simulator::inputs_cached(double t, int j, Model::Inputs *in) {
  if (t == cache_t_) {
    *in = cache_in_;
  } else {
    inputs_at(t, j, in);
  }
}

// One classic RK4 step [N1] of width h from (x0, t0), k1 = f(x0, t0) given (the caller reuses it for the
// partial steps of the event search). jm, je: regular indices of t0 + h/2 and t0 + h (see inputs_at).
void Simulator::rk4(const State &x0, const State &k1, double t0, double h, int jm, int je, State *x1) {
  Model::Inputs in;
  State k, acc, xt;
  const double hh = 0.5 * h, h6 = h / 6.0;
  // element loops (vectorised by the compiler) so that each stage's combinations share one pass
  inputs_at(t0 + hh, jm, &in);
  for (int i = 0; i < kNState; ++i) xt[i] = x0[i] + hh * k1[i];
  model_.deriv(xt, in, ph_, &k);  // k2
  for (int i = 0; i < kNState; ++i) {
    acc[i] = k1[i] + 2.0 * k[i];
    xt[i] = x0[i] + hh * k[i];
  }
  model_.deriv(xt, in, ph_, &k);  // k3
  for (int i = 0; i < kNState; ++i) {
    acc[i] += 2.0 * k[i];
    xt[i] = x0[i] + h * k[i];
  }
  inputs_at(t0 + h, je, &in);
  cache_t_ = t0 + h;  // the next step starts here (inputs do not depend on the state)
  cache_in_ = in;
  model_.deriv(xt, in, ph_, &k);  // k4
  State &x = *x1;
  for (int i = 0; i < kNState; ++i) x[i] = x0[i] + h6 * (acc[i] + k[i]);  // x0 + h/6 (k1 + 2k2 + 2k3 + k4)
}

// ETDRK4 coefficients [N5] for a component with linear part L over a step h: phi_k(z) = sum_m z^m/(m+k)!
// (Taylor series for |z| < 1, where the closed forms cancel; recurrence phi_k+1 = (phi_k - 1/k!)/z above).
Simulator::EtdCoef Simulator::etd_coef(double L, double h) {
  // phi1..3(z) given e^z
  auto phis = [](double z, double ez, double *p1, double *p2, double *p3) {
    if (std::fabs(z) < 1.0) {
      double t1 = 1.0, t2 = 0.5, t3 = 1.0 / 6.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;  // z^m/(m+k)!, m = 0
      for (int m = 0; m < 20; ++m) {  // remainder < 1/21! relative
        s1 += t1;
        s2 += t2;
        s3 += t3;
        t1 *= z / (m + 2);
        t2 *= z / (m + 3);
        t3 *= z / (m + 4);
      }
      *p1 = s1;
      *p2 = s2;
      *p3 = s3;
    } else {
      *p1 = (ez - 1.0) / z;
      *p2 = (*p1 - 1.0) / z;
      *p3 = (*p2 - 0.5) / z;
    }
  };
  const double z = L * h;
  EtdCoef c;
  c.e2 = std::exp(0.5 * z);
  c.e = c.e2 * c.e2;
  double a1, a2, a3, b1, b2, b3;
  phis(0.5 * z, c.e2, &a1, &a2, &a3);
  phis(z, c.e, &b1, &b2, &b3);
  c.q = 0.5 * h * a1;
  c.f1 = h * (b1 - 3.0 * b2 + 4.0 * b3);  // Cox & Matthews (2002), ETDRK4 weights in phi-function form
  c.f2 = h * (b2 - 2.0 * b3);
  c.f3 = h * (4.0 * b3 - b2);
  return c;
}

// The coefficients of the loading (contact) or hop linear part for the step h: those of the regular step,
// else of the last partial step of that phase when h repeats (the event search ends with a step of a width
// it evaluated), else computed by etd_coef() - the same function of (L, h) in every case.
const Simulator::EtdCoef &Simulator::etd_coef_cached(bool contact, double h) {
  if (h == h_) return contact ? etd_contact_ : etd_hop_;
  EtdCache &e = etd_partial_[contact ? 0 : 1];
  if (h != e.h_s) {
    e.h_s = h;
    e.c = etd_coef(contact ? -soil_lam_ : -soil_kappa_, h);
  }
  return e.c;
}

// Second time derivative of the enveloped drum road input, (qdot(t) - qdot(t - window)) / window per track
// (piecewise constant: the raw profile is linear between grid points [R4]-[R6]); left_limit: the value just
// before t (the end of a step), else just after.
void Simulator::drum_road_accel(double t, bool left_limit, double qdd[2]) const {
  if (!(drum_window_s_ > 0.0)) {  // raw profile: qdot piecewise constant, qddot = 0 inside the segments
    qdd[0] = qdd[1] = 0.0;
    return;
  }
  const double te = left_limit ? t - 1e-9 : t;
  double qd1[2], qd0[2];
  road_.slope2(te, qd1);
  road_.slope2(te - drum_window_s_, qd0);
  for (int j = 0; j < 2; ++j) qdd[j] = (qd1[j] - qd0[j]) * inv_drum_window_;
}

// One ETDRK4 step [N5] of width h from (x0, t0), k1 = f(x0, t0) given. The drum-soil states of a half on
// its loading branch are advanced in coordinates (v, s) in which the stiff part is linear, diagonal and
// small: the excess force w = k_ps p - k_es u (= c_es u') obeys w' = -lam w + k_ps d', lam = (k_ps + k_es)/c_es,
// so its deviation from the quasi-steady value, v = w - eps c_es d' (eps = k_ps/(k_ps + k_es)), obeys
// v' = -lam v - eps c_es d'' exactly; s = p + u (s' = d'). v is advanced by its exponential (N = f_v + lam v),
// s and every other state by classic RK4 (the L = 0 limit of the scheme, with the same arithmetic as rk4()).
// In a hop the surface recovery u' = -kappa u is advanced by its exponential (N = 0), p by RK4; while
// unloading nothing is stiff (plain RK4). The branch is fixed inside a step: its switches are events.
void Simulator::etd4(const State &x0, const State &k1, double t0, double h, int jm, int je, State *x1) {
  const int ns = etd_soil_ ? 2 : 0;
  int mode[2] = {0, 0};  // 0: unloading (plain RK4), 1: loading (v, s), 2: hop (u exponential)
  EtdCoef c[2] = {};
  for (int j = 0; j < ns; ++j) {
    mode[j] = ph_[j] == SoilPhase::Hop ? 2 : (load_[j] ? 1 : 0);
    if (mode[j]) c[j] = etd_coef_cached(mode[j] == 1, h);
  }
  const double kps = soil_kps_h_, kes = soil_kes_h_, inv_k = 1.0 / (soil_kps_h_ + soil_kes_h_);
  const double eps_c = soil_eps_ces_, lam = soil_lam_, kap = soil_kappa_;
  const double *ys = model_.layout().y_soil;
  struct VS {
    double v, s;
  };
  // state -> (v, s) at inputs `in`; derivative -> N = (f_v + lam v, f_s) with the road's d'' = qdd
  auto fwd = [&](const State &x, const Model::Inputs &in, int j) -> VS {
    const double u = x[kSoilU + j], pl = x[kSoilP + j];
    if (mode[j] != 1) return {u, pl};
    const double dd = in.qd_drum[j] - (x[kVel + kZd] + ys[j] * x[kVel + kThD]);
    return {kps * pl - kes * u - eps_c * dd, pl + u};
  };
  auto nfun = [&](const State &f, const VS &y, const double qdd[2], int j) -> VS {
    const double du = f[kSoilU + j], dp = f[kSoilP + j];
    if (mode[j] == 0) return {du, dp};
    if (mode[j] == 2) return {du + kap * y.v, dp};
    const double ddd = qdd[j] - (f[kVel + kZd] + ys[j] * f[kVel + kThD]);
    return {kps * dp - kes * du - eps_c * ddd + lam * y.v, dp + du};
  };
  auto put = [&](const VS &y, const Model::Inputs &in, int j, State *x) {  // needs the velocities of *x
    if (mode[j] == 1) {
      const double dd = in.qd_drum[j] - ((*x)[kVel + kZd] + ys[j] * (*x)[kVel + kThD]);
      const double pl = (y.v + eps_c * dd + kes * y.s) * inv_k;
      (*x)[kSoilP + j] = pl;
      (*x)[kSoilU + j] = y.s - pl;
    } else {
      (*x)[kSoilU + j] = y.v;
      (*x)[kSoilP + j] = y.s;
    }
  };
  Model::Inputs in0, in;
  State k, acc, xt;
  VS y0[2], ya[2], yt[2], n0[2], na[2], nb[2];
  double qdd0[2] = {0, 0}, qddm[2] = {0, 0}, qdd1[2] = {0, 0};
  const bool any_load = ns && (mode[0] == 1 || mode[1] == 1);
  const double hh = 0.5 * h, h6 = h / 6.0;
  if (any_load) {
    inputs_cached(t0, jm >= 0 ? jm - 1 : -1, &in0);
    drum_road_accel(t0, false, qdd0);
    drum_road_accel(t0 + hh, true, qddm);
    drum_road_accel(t0 + h, true, qdd1);
  }
  for (int j = 0; j < ns; ++j) {
    y0[j] = fwd(x0, in0, j);
    n0[j] = nfun(k1, y0[j], qdd0, j);
  }
  // stage a: y0 + h/2 N0; stiff: e^(Lh/2) y0 + h/2 phi1(Lh/2) N0
  inputs_at(t0 + hh, jm, &in);
  for (int i = 0; i < kNState; ++i) xt[i] = x0[i] + hh * k1[i];
  for (int j = 0; j < ns; ++j) {
    ya[j].v = mode[j] ? c[j].e2 * y0[j].v + c[j].q * n0[j].v : y0[j].v + hh * n0[j].v;
    ya[j].s = y0[j].s + hh * n0[j].s;
    put(ya[j], in, j, &xt);
  }
  model_.deriv(xt, in, ph_, &k, nullptr, load_);
  for (int j = 0; j < ns; ++j) na[j] = nfun(k, ya[j], qddm, j);
  // stage b: y0 + h/2 N(a); stiff: e^(Lh/2) y0 + h/2 phi1(Lh/2) N(a)
  for (int i = 0; i < kNState; ++i) {
    acc[i] = k1[i] + 2.0 * k[i];
    xt[i] = x0[i] + hh * k[i];
  }
  for (int j = 0; j < ns; ++j) {
    yt[j].v = mode[j] ? c[j].e2 * y0[j].v + c[j].q * na[j].v : y0[j].v + hh * na[j].v;
    yt[j].s = y0[j].s + hh * na[j].s;
    put(yt[j], in, j, &xt);
  }
  model_.deriv(xt, in, ph_, &k, nullptr, load_);
  for (int j = 0; j < ns; ++j) nb[j] = nfun(k, yt[j], qddm, j);
  // stage c: y0 + h N(b); stiff: e^(Lh/2) a + h/2 phi1(Lh/2) (2 N(b) - N0)
  inputs_at(t0 + h, je, &in);
  cache_t_ = t0 + h;  // the next step starts here (inputs do not depend on the state)
  cache_in_ = in;
  for (int i = 0; i < kNState; ++i) {
    acc[i] += 2.0 * k[i];
    xt[i] = x0[i] + h * k[i];
  }
  for (int j = 0; j < ns; ++j) {
    yt[j].v = mode[j] ? c[j].e2 * ya[j].v + c[j].q * (2.0 * nb[j].v - n0[j].v) : y0[j].v + h * nb[j].v;
    yt[j].s = y0[j].s + h * nb[j].s;
    put(yt[j], in, j, &xt);
  }
  model_.deriv(xt, in, ph_, &k, nullptr, load_);
  State &x = *x1;
  for (int i = 0; i < kNState; ++i) x[i] = x0[i] + h6 * (acc[i] + k[i]);  // x0 + h/6 (k1 + 2k2 + 2k3 + k4)
  for (int j = 0; j < ns; ++j) {
    const VS nc = nfun(k, yt[j], qdd1, j);
    VS y1;
    y1.v = mode[j] ? c[j].e * y0[j].v + c[j].f1 * n0[j].v + 2.0 * c[j].f2 * (na[j].v + nb[j].v) + c[j].f3 * nc.v
                   : y0[j].v + h6 * (n0[j].v + 2.0 * na[j].v + 2.0 * nb[j].v + nc.v);
    y1.s = y0[j].s + h6 * (n0[j].s + 2.0 * na[j].s + 2.0 * nb[j].s + nc.s);
    put(y1, in, j, &x);
  }
}

// Regular sub-step i (0 .. n_sub - 1) of the current millisecond, with the drum-soil contact events
// (lift-off, touchdown) located inside it [N2]; with ETDRK4 also the loading <-> unloading switches of a
// half in contact [N5] (continuous, but they change the stiff linear part).
void Simulator::advance(int i) {
  const Model &m = model_;
  const double t0 = static_cast<double>(k_) * 1e-3 + i * h_;
  double t = t0, rem = h_;
  bool regular = true;  // (t, rem) is still the whole regular sub-step
  State x1, k1;
  Model::Inputs in;
  if (i == 0 && k1_valid_) {
    k1 = k1_out_;  // f(x_, t_k), computed by sample() at this control instant with identical inputs
  } else {
    inputs_cached(t, 2 * i, &in);
    m.deriv(x_, in, ph_, &k1);
  }
  k1_valid_ = false;
  // events 0, 1: contact of the drum halves; 2, 3 (ETDRK4): their loading branch
  const int n_ev = integrator_ == Integrator::Etdrk4 && etd_soil_ ? 4 : 2;
  auto set_branches = [&](const State &xs, double ts) {
    if (n_ev < 4) return;
    Model::Inputs i2;
    inputs_cached(ts, -1, &i2);
    for (int j = 0; j < 2; ++j) load_[j] = ph_[j] == SoilPhase::Contact && m.load_margin(xs, i2, j) > 0.0;
  };
  set_branches(x_, t);
  const State *xp = &x_;  // start of the (remaining) step
  State x;                // the state after an event, when there was one
  auto gfun = [&](const State &xs, double ts, int e) {
    Model::Inputs i2;
    inputs_cached(ts, -1, &i2);  // the end of the step just integrated: a cache hit
    if (e < 2) return m.contact_event(xs, i2, e, ph_[e]);
    const int j = e - 2;  // loading -> unloading when the margin falls to 0, and back when it rises above
    if (ph_[j] != SoilPhase::Contact) return -1.0;
    const double g = m.load_margin(xs, i2, j);
    return load_[j] ? -g : g;
  };
  for (int guard = 0; guard < 16 && rem > 1e-9; ++guard) {
    step(*xp, k1, t, rem, regular ? 2 * i + 1 : -1, regular ? 2 * i + 2 : -1, &x1);
    ++stats_.steps;
    int hit = -1;
    double hit_theta = 2.0;
    for (int j = 0; j < n_ev; ++j) {
      const double gb = gfun(x1, t + rem, j);
      if (!(gb > 0.0)) continue;
      // Illinois regula falsi on theta in [0, 1]: g(theta) = g(step(x, t, theta*rem)); g(0) <= 0 by the
      // phase invariant (clipped against round-off). The branch switch is continuous: 1e-6 s suffices (N5).
      const double tol = j < 2 ? 1e-10 : 1e-6;
      double a = 0.0, fa = std::min(gfun(*xp, t, j), 0.0), bb = 1.0, fb = gb;
      if (fa == 0.0) fa = -1e-300;
      int side = 0;
      for (int itn = 0; itn < 50 && (bb - a) * rem > tol; ++itn) {
        double c = (a * fb - bb * fa) / (fb - fa);
        if (!(c > a && c < bb)) c = 0.5 * (a + bb);
        State xc;
        step(*xp, k1, t, c * rem, -1, -1, &xc);
        ++stats_.event_evals;
        const double fc = gfun(xc, t + c * rem, j);
        if (fc > 0.0) {
          bb = c;
          fb = fc;
          if (side == 1) fa *= 0.5;
          side = 1;
        } else {
          a = c;
          fa = fc;
          if (side == -1) fb *= 0.5;
          side = -1;
        }
      }
      if (bb < hit_theta) {
        hit_theta = bb;
        hit = j;
      }
    }
    if (hit < 0) {
      x_ = x1;
      return;
    }
    // advance to the event (just past the crossing) and switch that half's phase [D5] or branch [N5]
    const double hs = hit_theta * rem;
    State xe;
    step(*xp, k1, t, hs, -1, -1, &xe);
    t += hs;
    rem -= hs;
    regular = false;
    x = xe;
    xp = &x;
    inputs_at(t, -1, &in);
    if (hit >= 2) {
      ++stats_.branch_events;
      load_[hit - 2] = !load_[hit - 2];  // the derivative is the same function of the state: k1 is f(x)
    } else {
      ++stats_.events;
      SoilPhase &p = ph_[hit];
      if (p == SoilPhase::Hop) {
        p = SoilPhase::Contact;
        // touchdown: the Kelvin-Voigt element takes up the drum motion from here, u = d - p exactly
        x[kSoilU + hit] = in.q_drum[hit] - (x[kZd] + m.layout().y_soil[hit] * x[kThD]) - x[kSoilP + hit];
      } else {
        p = SoilPhase::Hop;
      }
      if (n_ev == 4) load_[hit] = p == SoilPhase::Contact && m.load_margin(x, in, hit) > 0.0;
    }
    m.deriv(x, in, ph_, &k1, nullptr, n_ev == 4 ? load_ : nullptr);  // k1 of the rest of the step (new phase)
  }
  if (rem > 0.0 && xp == &x) {  // a tiny remainder (or too many events in one step): finish without event search
    step(x, k1, t, rem, -1, -1, &x1);
    x = x1;
  }
  x_ = *xp;
}

bool Simulator::step_1ms(std::string *why) {
  const double t0 = static_cast<double>(k_) * 1e-3;
  road_.advance_to(t0 + 1e-3);
  const double t1 = static_cast<double>(k_ + 1) * 1e-3;  // = time() after this step
  exc_sin_next_ = std::sin(model_.exciter_omega() * t1);
  const double exc_cos_next = std::cos(model_.exciter_omega() * t1);
  for (int i = 0; i < n_sub_; ++i) {
    advance(i);
    for (int j = 0; j < 2; ++j) {
      ++stats_.phase_steps;
      if (ph_[j] == SoilPhase::Hop) ++stats_.hop_steps;
    }
  }
  ++k_;
  exc_sin_k_ = exc_sin_next_;
  exc_cos_k_ = exc_cos_next;
  k1_valid_ = false;
  return check_bounds(why);
}

bool Simulator::check_bounds(std::string *why) const {
  static const char *names[kNState] = {
      "z_s", "z_c", "phi_c", "theta_c", "z_f", "phi_f", "theta_ff", "theta_rf", "z_d", "theta_d",
      "dz_s", "dz_c", "dphi_c", "dtheta_c", "dz_f", "dphi_f", "dtheta_ff", "dtheta_rf", "dz_d", "dtheta_d",
      "soil_u_left", "soil_u_right", "soil_p_left", "soil_p_right", "wheel_node_left", "wheel_node_right",
      "c_semi"};
  // cheap checks first; the message stream is only built on a failure
  const Params &p = model_.params();
  double nan_probe = 0.0;  // x * 0 is +-0 for finite x and NaN for inf/NaN: one vectorised pass
  for (int i = 0; i < kNState; ++i) nan_probe += x_[i] * 0.0;
  bool bad = !(nan_probe == 0.0);
  for (int i : {kZs, kZc, kZf, kZd}) bad |= std::fabs(x_[i] - eq_.x[i]) > p.limits.body_disp_m;
  for (int i : {kPhiC, kThC, kPhiF, kThFf, kThRf, kThD}) bad |= std::fabs(x_[i]) > p.limits.angle_rad;
  bad |= std::fabs(model_.seat_rel(x_) - model_.seat_rel(eq_.x)) > p.seat.defl_limit_m;
  if (!bad) return true;
  std::ostringstream o;
  o.precision(6);
  const double t = time();
  for (int i = 0; i < kNState; ++i)
    if (!std::isfinite(x_[i])) {
      o << "state " << names[i] << " is " << x_[i] << " at t = " << t << " s";
      *why = o.str();
      return false;
    }
  const int disp[] = {kZs, kZc, kZf, kZd};
  for (int i : disp)
    if (std::fabs(x_[i] - eq_.x[i]) > p.limits.body_disp_m) {
      o << "state " << names[i] << " moved " << x_[i] - eq_.x[i] << " m from equilibrium (bound +-"
        << p.limits.body_disp_m << " m, limits.body_disp_m) at t = " << t << " s";
      *why = o.str();
      return false;
    }
  const int ang[] = {kPhiC, kThC, kPhiF, kThFf, kThRf, kThD};
  for (int i : ang)
    if (std::fabs(x_[i]) > p.limits.angle_rad) {
      o << "state " << names[i] << " = " << x_[i] << " rad (bound +-" << p.limits.angle_rad
        << " rad, limits.angle_rad) at t = " << t << " s";
      *why = o.str();
      return false;
    }
  const double defl = model_.seat_rel(x_) - model_.seat_rel(eq_.x);
  if (std::fabs(defl) > p.seat.defl_limit_m) {
    o << "seat deflection = " << defl << " m (bound +-" << p.seat.defl_limit_m
      << " m, seat.defl_limit_m) at t = " << t << " s";
    *why = o.str();
    return false;
  }
  return true;
}

Outputs Simulator::sample() {
  Model::Inputs in;
  inputs_cached(time(), 0, &in);
  State &dx = k1_out_;  // kept: the first RK4 stage of the next step is this same derivative
  Model::Detail det;
  model_.deriv(x_, in, ph_, &dx, &det);
  k1_valid_ = true;
  const Layout &L = model_.layout();
  Outputs o;
  o.seat_acc_mps2 = dx[kVel + kZs];
  o.cab_floor_acc_mps2 = dx[kVel + kZc] + L.x_seat * dx[kVel + kPhiC] + L.y_seat * dx[kVel + kThC];
  o.seat_defl_m = model_.seat_rel(x_) - model_.seat_rel(eq_.x);
  o.seat_rate_mps = model_.seat_rel_rate(x_);
  o.c_semi_Nspm = seat_is_semi_active(model_.seat()) ? x_[kCact] : 0.0;
  o.drum_contact_force_N = det.F_soil[0] + det.F_soil[1];
  if (model_.end_stops_on()) {  // [S7] impacts: samples entering a buffer (1 kHz), peak buffer force
    const bool in = std::fabs(o.seat_defl_m) > model_.params().seat.end_stop_m;
    if (in && !stats_.in_stop) ++stats_.stop_impacts;
    stats_.in_stop = in;
    stats_.stop_peak_force_N = std::max(stats_.stop_peak_force_N, std::fabs(det.F_stop));
  }
  stats_.min_soil_force_N = std::min({stats_.min_soil_force_N, det.F_soil[0], det.F_soil[1]});
  double qd;
  road_.at(0, time(), &o.road_left_m, &qd);  // raw profile under the drum
  road_.at(1, time(), &o.road_right_m, &qd);
  return o;
}

}  // namespace plant
