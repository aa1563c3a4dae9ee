// The vibratory-roller plant's physics: coordinates, parameters derived once (Layout), and the force elements
// with their state derivative (Model). The integrators are in integrator.h (rk4.h, etd3rk.h, etdrk4.h), the
// contact-event search in event_search.h, their composition with the inputs in simulator.h.
// Every force law is written beside its code as a one-line equation with its MODEL.md tag (e.g. [S2]).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "params.h"
#include "plant_record.h"  // struct Outputs: the output record, generated from plant_sim/plant_record.toml
#include "det_math.h"

namespace plant {

enum class Seat { PS, SAS, PS_QZSS, SAS_QZSS };
bool parse_seat(const std::string &s, Seat *out);
const char *seat_name(Seat s);
inline bool seat_is_semi_active(Seat s) { return s == Seat::SAS || s == Seat::SAS_QZSS; }
inline bool seat_has_qzss(Seat s) { return s == Seat::PS_QZSS || s == Seat::SAS_QZSS; }

/// Mechanical degrees of freedom (MODEL.md section C). Displacements from the unstressed reference
/// configuration (all springs at free length, soil surface touching), z up, pitch nose-up, roll left-up.
enum Dof : int {
  kZs = 0,   ///< seat (driver) vertical, m
  kZc,       ///< cab CG vertical, m
  kPhiC,     ///< cab pitch, rad
  kThC,      ///< cab roll, rad
  kZf,       ///< front+rear frames (heave at their common CG), m
  kPhiF,     ///< frames pitch (common: the articulation joint blocks relative pitch), rad
  kThFf,     ///< front frame roll, rad
  kThRf,     ///< rear frame roll, rad
  kZd,       ///< drum CG vertical, m
  kThD,      ///< drum roll, rad
  kNDof
};
/// State layout: positions, velocities, then the first-order states of massless elements.
enum StateIdx : int {
  kPos = 0,
  kVel = kNDof,
  kSoilU = 2 * kNDof,      ///< [2] Kelvin-Voigt deflection u of the drum soil, left/right, m
  kSoilP = kSoilU + 2,     ///< [2] plastic set p of the drum soil, left/right, m
  kWheelN = kSoilP + 2,    ///< [2] wheel contact node (tyre/soil interface) height, left/right, m
  kCact = kWheelN + 2,     ///< applied semi-active damping C_semi (actuator state), N s/m
  kNState
};
using State = Eigen::Matrix<double, kNState, 1>;
using DofVec = Eigen::Matrix<double, kNDof, 1>;

/// Drum-soil contact phases of one drum half (Adam & Kopf, MODEL.md section D).
/// In contact the loading/unloading split is a continuous complementarity inside deriv() [D3]; only the
/// contact <-> hop switches are discontinuous and located as events.
enum class SoilPhase : uint8_t { Contact = 0, Hop = 1 };

/// Static-equilibrium summary (for tests and the meta file).
struct Equilibrium {
  State x;                       ///< equilibrium state (velocities zero)
  double seat_Z_m;               ///< seat suspension compression Z (Eq. 13), m
  double cab_mount_defl_m[4];    ///< compression of the cab mounts 1..4 (front L, front R, rear L, rear R)
  double iso_defl_m[2];          ///< compression of the drum isolators (L, R)
  double drum_soil_d_m[2];       ///< drum penetration below the virgin surface (L, R)
  double drum_soil_F_N[2];       ///< drum-soil contact force (L, R)
  double tyre_defl_m[2];         ///< tyre compression (L, R)
  double wheel_sinkage_m[2];     ///< wheel sinkage in the soil (L, R)
  double wheel_F_N[2];           ///< wheel load (L, R)
};

/// Derived constants (positions, masses) computed once from Params (MODEL.md section G).
struct Layout {
  double x_seat_m, y_seat_m;             ///< seat attachment relative to the cab CG, m
  double xc_mount_m[4], y_mount_m[4];    ///< cab mounts relative to the cab CG (x) and lateral (y), m
  double xf_mount_m[4];                  ///< cab mounts relative to the frames' CG, m
  double xf_drum_m, xf_wheel_m;          ///< drum axle / rear axle relative to the frames' CG, m
  double y_iso_m[2], y_wheel_m[2];       ///< lateral positions of drum isolators and rear wheels, m
  double y_soil_m[2];                    ///< drum-soil contact points (left/right half), m
  double wheelbase_m;                    ///< drum axle to rear axle, m
  double k_mount_Npm[4], c_mount_Nspm[4], ch_mount_Ns2pm2[4];  ///< cab mounts 1..4: k, c, c_h of Eq. 2
  DofVec mass_kg_kgm2;                   ///< diagonal mass matrix: kg (heave DOF), kg m^2 (rotations)
  DofVec inv_mass_per_kg_kgm2;           ///< its inverse, 1/kg and 1/(kg m^2)
};

/// Tabulated Bekker-Wong/Janosi vertical wheel-soil force F(s), s = sinkage (Eq. 8, MODEL.md W2).
class WheelSoilTable {
 public:
  void build(const WheelParams &w, const WheelSoilParams &s);
  /// Vertical soil force (N) for sinkage s (m); 0 for s <= 0.
  double force(double s_m) const {
    if (s_m <= 0.0) return 0.0;
    const double x = s_m * inv_ds_;
    const size_t i = static_cast<size_t>(x);
    if (i + 1 >= n_) return f_end_ + slope_end_ * (s_m - s_max_);
    const double fr = x - static_cast<double>(i);
    const double *f = f_.data();
    return f[i] + fr * (f[i + 1] - f[i]);
  }
  /// Direct quadrature of Eq. 8 (the table's source), N.
  static double integrate(const WheelParams &w, const WheelSoilParams &s, double sinkage_m, int n_points);

 private:
  std::vector<double> f_;
  size_t n_ = 0;      ///< f_.size() (hot path: no vector bookkeeping per call)
  double f_end_ = 0;  ///< f_.back(), N
  double inv_ds_ = 0, s_max_ = 0, slope_end_ = 0;
};

/// QZSS / passive seat spring (Eq. 12-15, MODEL.md S1-S3).
struct SeatSpring {
  bool qzss = false;    ///< the two horizontal (negative-stiffness) springs are fitted
  double k_s_Npm = 0;   ///< vertical spring k_s, N/m
  double k_n_Npm = 0;   ///< each horizontal spring k_n, N/m
  double a_m = 0;       ///< horizontal spring length at the design point a (Eq. 14), m
  double b_m = 0;       ///< horizontal spring free length b, m
  double c_m = 0;       ///< link length c (Eq. 14), m
  double Z0_m = 0;      ///< compression at the design point, Z0 = sqrt(c^2 - (a - b)^2) (Eq. 14), m
  double Z_adj_m = 0;   ///< weight adjustment: shift of the vertical spring's free length [S6], m
  double c2_m2 = 0;        ///< c^2 (= c_m * c_m, the product force() would form per call), m^2
  double two_k_n_Npm = 0;  ///< 2 k_n (exact: a power of two times k_n), N/m
  /// Spring force pushing the seat up for compression Z (m), N (inline: hot path).
  double force(double Z_m) const {
    // [S1] F_v = k_s (Z - Z_adj)
    double F = k_s_Npm * (Z_m - Z_adj_m);
    if (qzss) {
      const double y = Z0_m - Z_m;                      // height above the horizontal-spring line (Eq. 16)
      const double r = std::sqrt(c2_m2 - y * y);        // a - x (Eq. 14)
      const double x = a_m - r;                         // horizontal spring length (Eq. 14)
      // [S3] F_n = 2 k_n (b - x) y / (a - x)  (Eq. 13, the vertical component of the two horizontal springs)
      F += two_k_n_Npm * (b_m - x) * y / r;
    }
    return F;
  }
  /// Tangent stiffness dF/dZ, N/m (analytic derivative of Eq. 15).
  double stiffness(double Z_m) const;
  /// Potential energy, J (for the energy test). [S4]
  double potential(double Z_m) const;
};

class Model {
 public:
  Model(const Params &p, Seat seat);

  const Params &params() const { return p_; }
  const Layout &layout() const { return L_; }
  const SeatSpring &seat_spring() const { return spring_; }
  Seat seat() const { return seat_; }

  /// Inputs of one derivative evaluation that do not live in the state.
  struct Inputs {
    double q_drum_m[2], qd_drum_mps[2];    ///< road under the drum halves (left, right): height, rate
    double q_wheel_m[2], qd_wheel_mps[2];  ///< road under the rear wheels: height, rate
    double c_cmd_Nspm;                     ///< commanded C_semi, N s/m
    double f_exc_N;                        ///< exciter force, N
  };
  /// Element forces of one evaluation (diagnostics, outputs).
  struct Detail {
    double F_seat_N;      ///< seat suspension force on the seat (up), N [S2]
    double F_soil_N[2];   ///< drum-soil contact force of each half, N [D2]
    double F_wheel_N[2];  ///< wheel load, N [W4]
    double F_stop_N;      ///< end-stop buffer force along the deflection e (0 outside the buffers), N [S7]
  };

  /// State derivative. [E1]
  /// `load` (the ETD integrators, MODEL.md N5): the branch of each drum half in contact is given (true: loading) instead of
  /// being chosen by the complementarity [D3] - the integrator locates the switches as events.
  void deriv(const State &x, const Inputs &in, const SoilPhase ph[2], State *dx, Detail *det = nullptr,
             const bool *load = nullptr) const;
  /// Event function of a drum half in its phase (switch when > 0): hop -> penetration of the recovering
  /// surface; contact -> minus the contact force. See MODEL.md D5.
  double contact_event(const State &x, const Inputs &in, int half, SoilPhase ph) const;
  /// Loading margin of a drum half in contact, F_el - F_y (N): > 0 on the loading branch [D3a], else
  /// unloading [D3b] (the complementarity of deriv()).
  double load_margin(const State &x, const Inputs &in, int half) const;

  /// Total mechanical energy (conservative configuration only: elastic drum soil, rigid wheel ground), J.
  double energy(const State &x, const Inputs &in) const;

  /// Solves the static equilibrium under gravity (loading soil branch, Newton with a finite-difference
  /// Jacobian). Throws std::runtime_error when it does not converge.
  Equilibrium equilibrium(const Inputs &in) const;

  /// End-stop buffer force along e at deflection e (m, from the static position) and rate (m/s), N [S7].
  double end_stop_force(double e, double e_rate) const;
  bool end_stops_on() const { return stop_clear_ > 0.0; }
  /// The static seat deflection Y_static (seat minus floor, F_spring(-Y_static) = m_s g), the end stops' reference, m.
  double seat_static_rel_m() const { return Y_static_; }
  /// Seat deflection (seat minus cab floor, positive = extension) and its rate. [S5]
  double seat_rel(const State &x) const;
  double seat_rel_rate(const State &x) const;

  /// Exciter force at time t. [X1]
  double exciter(double t) const { return exc_amp_ * dm::sin(exc_omega_ * t); }
  double exciter_amp() const { return exc_amp_; }      ///< m_e e w^2, N
  double exciter_omega() const { return exc_omega_; }  ///< w = 2 pi f, rad/s

 private:
  Params p_;
  Seat seat_;
  Layout L_;
  SeatSpring spring_;
  WheelSoilTable wheel_table_;
  double g_;
  double c_seat_;                              ///< passive seat damping c_s
  double Y_static_ = 0, stop_clear_ = 0, stop_k_ = 0;  ///< end stops [S7]: clearance (m), k0 (N/m)
  double stop_prog_inv_ = 0, stop_c_ = 0;              ///< 1/p_s (1/m), buffer damping at p_s (N s/m)
  double kps_h_, kes_h_, ces_h_, renew_rate_;  ///< drum soil per half
  double inv_ces_h_, kes_over_ces_, inv_cw_;
  double exc_amp_, exc_omega_;
  bool semi_active_;
  // per-run constants of deriv() (copies of Params fields, one cache line away from the rest)
  double Q_gravity_[kNDof];  ///< gravity forces -m g on the heave DOF, 0 on the rotations [E2], N
  /// A left/right pair of cab mounts with a common x (G1): lever arms (m) and Eq. 2 coefficients.
  struct MountPair {
    double xc, xf;             ///< x from the cab CG and from the frames' CG, m
    Eigen::Array2d y, k, c, ch;  ///< lateral y (m), k (N/m), c (N s/m), c_h (N s^2/m^2) of (left, right)
  };
  MountPair mount_pair_[2];  ///< front (mounts 1, 2), rear (3, 4) [M1]
  Eigen::Array2d y_iso2_;    ///< lateral positions of the drum isolators (left, right), m [I1]
  double iso_k_, iso_c_;     ///< drum isolator k_d (N/m) and c_d (N s/m), per side [I1]
  double wheel_k_, wheel_c_; ///< tyre k_w (N/m), c_w (N s/m) [W4]
  double tau_s_;             ///< actuator lag tau, s (0 = ideal) [A1]
  bool soil_elastic_;        ///< drum_soil.model == elastic [D6]
  bool wheel_soil_;          ///< wheel_soil.enabled [W4]/[W5]

  void init_seat(const Params &p, Seat seat);
  void init_constants(const Params &p);
  // deriv()'s element groups, each adding its generalised forces to Q (N, N m) and its first-order rates to dx
  void deriv_inline(const State &x, const Inputs &in, const SoilPhase ph[2], State *dx, Detail *det,
                    const bool *load) const;
  void seat_forces(const double *q, const double *v, const State &x, double Q[kNDof], Detail *det) const;
  void mount_forces(const double *q, const double *v, double Q[kNDof]) const;
  void isolator_forces(const double *q, const double *v, double Q[kNDof]) const;
  void soil_forces(const State &x, const Inputs &in, const SoilPhase ph[2], const bool *load, State &dx,
                   double Q[kNDof], Detail *det) const;
  void wheel_forces(const State &x, const Inputs &in, State &dx, double Q[kNDof], Detail *det) const;
};

}  // namespace plant
