// The vibratory-roller plant: coordinates, force elements and the fixed-step RK4 integrator with
// drum-soil phase switching. Every equation carries the tag of its MODEL.md equation (e.g. [S2]).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "params.h"
#include "road.h"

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

/// Quantities reported at the control instants.
struct Outputs {
  double seat_acc_mps2, cab_floor_acc_mps2, seat_defl_m, seat_rate_mps, c_semi_Nspm, drum_contact_force_N,
      road_left_m, road_right_m;
};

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
  int iterations;
  double residual;
};

/// Derived constants (positions, masses) computed once from Params (MODEL.md section G).
struct Layout {
  double x_seat, y_seat;          ///< seat attachment relative to the cab CG, m
  double xc_mount[4], y_mount[4];  ///< cab mounts relative to the cab CG (x) and lateral (y), m
  double xf_mount[4];             ///< cab mounts relative to the frames' CG, m
  double xf_drum, xf_wheel;       ///< drum axle / rear axle relative to the frames' CG, m
  double y_iso[2], y_wheel[2];    ///< lateral positions of drum isolators and rear wheels, m
  double y_soil[2];               ///< drum-soil contact points (left/right half), m
  double x_frames_cg;             ///< frames' CG from the articulation joint, m
  double wheelbase_m;             ///< drum axle to rear axle, m
  double k_mount[4], c_mount[4], ch_mount[4];
  DofVec mass;                    ///< diagonal mass matrix [kg, kg m^2]
  DofVec inv_mass;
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
    if (i + 1 >= f_.size()) return f_.back() + slope_end_ * (s_m - s_max_);
    const double fr = x - static_cast<double>(i);
    return f_[i] + fr * (f_[i + 1] - f_[i]);
  }
  /// Direct quadrature of Eq. 8 (the table's source), N.
  static double integrate(const WheelParams &w, const WheelSoilParams &s, double sinkage_m, int n_points);
  double s_max() const { return s_max_; }

 private:
  std::vector<double> f_;
  double inv_ds_ = 0, s_max_ = 0, slope_end_ = 0;
};

/// QZSS / passive seat spring (Eq. 12-15, MODEL.md S1-S3).
struct SeatSpring {
  bool qzss = false;
  double k_s = 0, k_n = 0, a = 0, b = 0, c = 0, Z0 = 0, Z_adj = 0;
  /// Spring force pushing the seat up for compression Z (m), N. [S1]/[S3] (inline: hot path)
  double force(double Z) const {
    double F = k_s * (Z - Z_adj);  // [S1] vertical spring (free length shifted by the weight adjustment)
    if (qzss) {
      const double y = Z0 - Z;                    // height above the horizontal-spring line (Eq. 16: Z0 - Z)
      const double r = std::sqrt(c * c - y * y);  // a - x, Eq. 14
      const double x = a - r;                     // horizontal spring length, Eq. 14
      F += 2.0 * k_n * (b - x) * y / r;           // [S3] Eq. 13 negative-stiffness term
    }
    return F;
  }
  /// Tangent stiffness dF/dZ, N/m (analytic derivative of Eq. 15).
  double stiffness(double Z) const;
  /// Potential energy, J (for the energy test). [S4]
  double potential(double Z) const;
};

class Model {
 public:
  Model(const Params &p, Seat seat);

  const Params &params() const { return p_; }
  const Layout &layout() const { return L_; }
  const SeatSpring &seat_spring() const { return spring_; }
  Seat seat() const { return seat_; }
  const WheelSoilTable &wheel_table() const { return wheel_table_; }

  /// Inputs of one derivative evaluation that do not live in the state.
  struct Inputs {
    double q_drum[2], qd_drum[2];    ///< road under the drum halves, m and m/s
    double q_wheel[2], qd_wheel[2];  ///< road under the rear wheels
    double c_cmd;                    ///< commanded C_semi, N s/m
    double f_exc;                    ///< exciter force, N
  };
  /// Element forces of one evaluation (diagnostics, outputs).
  struct Detail {
    double F_seat, F_soil[2], F_wheel[2];
    double F_stop;  ///< end-stop buffer force along the deflection e (0 outside the buffers), N [S7]
  };

  /// State derivative. [E1]
  /// `load` (ETDRK4, MODEL.md N5): the branch of each drum half in contact is given (true: loading) instead of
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
  /// Seat deflection (seat minus cab floor, positive = extension) and its rate. [S5]
  double seat_rel(const State &x) const;
  double seat_rel_rate(const State &x) const;

  /// Exciter force at time t. [X1]
  double exciter(double t) const { return exc_amp_ * std::sin(exc_omega_ * t); }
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
};

/// Integrates the model between the 1 ms control instants, generating the road as it goes. Two fixed-step
/// integrators (sim.integrator, MODEL.md N1/N5): the reference classic RK4 at sim.step_s, and ETDRK4
/// (Cox-Matthews exponential RK4) at the 1 ms control period, which advances the stiff linear part of the
/// massless drum-soil elements exactly and is classic RK4 in every other state. Contact events are located
/// by Illinois regula falsi on partial steps of the chosen integrator.
class Simulator {
 public:
  Simulator(const Params &p, Seat seat);

  const Model &model() const { return model_; }
  const Equilibrium &equilibrium() const { return eq_; }
  const State &state() const { return x_; }
  State &mutable_state();  ///< (tests) direct access; drops the cached first RK4 stage
  double time() const { return static_cast<double>(k_) * 1e-3; }
  int64_t control_index() const { return k_; }
  const SoilPhase *phases() const { return ph_; }
  Road &road() { return road_; }

  /// Sets the commanded C_semi for the next interval (N s/m); with tau = 0 it applies at once.
  void set_command(double c_Nspm);
  /// Samples the plant at the current control instant with the current command; call once per instant.
  /// Returns the outputs, counts the end-stop impacts (stats()) and keeps the state derivative it computes
  /// as the first stage of the next step (the same inputs: no re-evaluation).
  Outputs sample();
  /// Advances exactly 1 ms. Returns false (and sets *why) when a state leaves its physical bound.
  bool step_1ms(std::string *why);

  /// ETDRK4 coefficients of a component with linear part L (1/s) for the step h (s), MODEL.md N5; the
  /// classic RK4 weights when L = 0.
  struct EtdCoef {
    double e2, q, e, f1, f2, f3;  ///< e^(Lh/2), h/2 phi1(Lh/2), e^(Lh), h f1, h f2, h f3 (Cox-Matthews)
  };
  static EtdCoef etd_coef(double L, double h);

  /// Integration statistics.
  struct Stats {
    int64_t steps = 0, events = 0, event_evals = 0, hop_steps = 0, phase_steps = 0;
    int64_t branch_events = 0;  ///< ETDRK4: located loading <-> unloading switches
    double min_soil_force_N = 1e300;
    int64_t stop_impacts = 0;        ///< 1 kHz samples entering an end-stop buffer [S7]
    double stop_peak_force_N = 0.0;  ///< largest end-stop force at the 1 kHz samples, N
    bool in_stop = false;            ///< the last sample was inside a buffer
  };
  const Stats &stats() const { return stats_; }
  /// The fixed step of the integrator, s.
  double step_s() const { return h_; }
  Integrator integrator() const { return integrator_; }

 private:
  Model model_;
  Road road_;
  Equilibrium eq_;
  State x_;
  SoilPhase ph_[2];
  int64_t k_ = 0;
  int n_sub_;
  double h_;
  double c_cmd_ = 0.0;
  Stats stats_;
  double cache_t_ = -1e300;  ///< time of cache_in_ (inputs at the end of the last step)
  Model::Inputs cache_in_{};
  State k1_out_;             ///< f(x_, t_k) computed by sample(): the next step's first stage
  bool k1_valid_ = false;    ///< k1_out_ belongs to the current x_, time, phases and command
  std::vector<double> exc_cos_tau_, exc_sin_tau_;  ///< cos, sin(w j h/2), j = 0 .. 2 n_sub [X1]
  double exc_sin_k_ = 0, exc_cos_k_ = 1;           ///< sin, cos(w t_k) at the current control instant
  double exc_sin_next_ = 0;                        ///< sin(w t_k+1) (set at the start of step_1ms)
  /// Road grid offsets of the regular stage times t_k + j h/2, j = 0 .. 2 n_sub (window ends and starts).
  struct StageOffsets {
    Road::GridOffset drum, drum_start, wheel, wheel_start;
  };
  std::vector<StageOffsets> stage_offsets_;
  double wheel_delay_s_ = 0.0;   ///< wheelbase / speed, s [R5]
  double drum_window_s_ = 0.0;   ///< drum contact-patch window, s [R6]
  double wheel_window_s_ = 0.0;  ///< wheel contact-patch window, s [R6]
  double inv_drum_window_ = 0.0, inv_wheel_window_ = 0.0;  ///< their inverses, 1/s
  Integrator integrator_ = Integrator::Etdrk4;
  bool etd_soil_ = false;         ///< the drum soil has massless elements (adam_kopf): ETDRK4 treats them
  double soil_kps_h_ = 0.0, soil_kes_h_ = 0.0;  ///< k_ps, k_es per drum half, N/m
  double soil_lam_ = 0.0;         ///< (k_ps + k_es)/c_es: decay rate of the excess force w in contact, 1/s
  double soil_kappa_ = 0.0;       ///< k_es/c_es: recovery rate of the surface u in a hop, 1/s
  double soil_eps_ces_ = 0.0;     ///< eps c_es = k_ps c_es/(k_ps + k_es) per half, N s/m

  void inputs_at(double t, int j, Model::Inputs *in) const;
  void inputs_cached(double t, int j, Model::Inputs *in);
  void rk4(const State &x0, const State &k1, double t0, double h, int jm, int je, State *x1);
  EtdCoef etd_contact_{}, etd_hop_{};  ///< of the regular 1 ms step (loading, hop)
  struct EtdCache {
    double h_s = -1.0;  ///< step of c, s (< 0: none yet)
    EtdCoef c{};
  };
  EtdCache etd_partial_[2];  ///< last partial step's coefficients (loading, hop)
  const EtdCoef &etd_coef_cached(bool contact, double h);
  bool load_[2] = {true, true};  ///< ETDRK4: the drum half in contact is on its loading branch [D3a]
  void drum_road_accel(double t, bool left_limit, double qdd[2]) const;
  void etd4(const State &x0, const State &k1, double t0, double h, int jm, int je, State *x1);
  void step(const State &x0, const State &k1, double t0, double h, int jm, int je, State *x1) {
    if (integrator_ == Integrator::Rk4) rk4(x0, k1, t0, h, jm, je, x1);
    else etd4(x0, k1, t0, h, jm, je, x1);
  }
  void advance(int i);
  bool check_bounds(std::string *why) const;
};

}  // namespace plant
