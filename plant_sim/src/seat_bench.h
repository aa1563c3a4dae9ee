// The seat bench (roller_plant --floor SOURCE, MODEL.md section B): the seat alone on a prescribed vertical
// floor acceleration, in relative coordinates.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "floor_source.h"
#include "model.h"
#include "params.h"

namespace plant {

/// The seat suspension of `seat` (spring [S1]-[S3] with the weight adjustment [S6], damping c_s + C, end stops
/// [S7] about the static position, damper lag [A1]) on the floor a_f(t), in the deflection Y = z_seat - z_floor:
///   [B1] m_s (Y'' + a_f) = F_spring(-Y) - (c_s + C) Y' - F_stop(Y - Y_static, Y') - m_s g
/// State (Y, Y', C). Integrator [B3]: classic RK4 at 1 ms (sim.integrator = rk4: at sim.step_s) with a_f at
/// the stage times; C advanced exactly (C' = (C_cmd - C) / tau with C_cmd held over the interval).
/// The same control-instant interface as Simulator (run.h).
class SeatBench {
 public:
  /// Starts at rest at the static position Y_static (F_spring(-Y_static) = m_s g, Model's).
  SeatBench(const Params &p, Seat seat, std::shared_ptr<const FloorSource> floor);
  SeatBench(const SeatBench &) = delete;
  SeatBench &operator=(const SeatBench &) = delete;

  const Model &model() const { return model_; }
  const FloorSource &floor() const { return *floor_; }
  /// The seat deflection from its static position, Y - Y_static, m.
  double seat_defl_m() const { return Y_m_ - Y_static_m_; }
  /// The deflection rate Y', m/s.
  double seat_rate_mps() const { return Yd_mps_; }
  /// The static deflection Y_static (seat minus floor), m.
  double static_rel_m() const { return Y_static_m_; }
  /// The current control instant t_k = k ms, s.
  double time() const { return static_cast<double>(k_) * 1e-3; }

  /// Sets the commanded C_semi for the next interval (N s/m); with tau = 0 it applies at once.
  void set_command(double c_Nspm);
  /// The outputs at the current control instant (call once per instant); counts the end-stop impacts.
  Outputs sample();
  /// Advances exactly 1 ms. Returns false (and sets *why) when the state is not finite or |Y - Y_static|
  /// passes seat.defl_limit_m.
  bool step_1ms(std::string *why);

  struct Stats {
    int64_t steps = 0;               ///< RK4 steps
    int64_t stop_impacts = 0;        ///< 1 kHz samples entering an end-stop buffer [S7]
    double stop_peak_force_N = 0.0;  ///< largest end-stop force at the 1 kHz samples, N
    bool in_stop = false;            ///< the last sample was inside a buffer
  };
  const Stats &stats() const { return stats_; }
  double step_s() const { return h_s_; }

 private:
  Model model_;
  std::shared_ptr<const FloorSource> floor_;
  int n_sub_;             ///< RK4 steps per 1 ms
  double h_s_;            ///< RK4 step, s
  double inv_m_, g_, c_s_;
  bool semi_, stops_;
  double tau_s_;
  bool lag_;              ///< the damper lag [A1] acts: tau > 0 on a semi-active seat
  double half_h_, h_sixth_;  ///< h/2, h/6 of the RK4 step, s (the same doubles as computed per stage)
  double end_stop_m_, defl_limit_m_;  ///< seat.end_stop_m, seat.defl_limit_m, m
  double e_half_ = 0, e_full_ = 0;  ///< exp(-h/(2 tau)), exp(-h/tau) (tau > 0)
  double Y_static_m_;
  double Y_m_, Yd_mps_, C_Nspm_ = 0, C_cmd_Nspm_ = 0;
  int64_t k_ = 0;
  Stats stats_;
  double k1_acc_ = 0;      ///< Y'' at the current instant, from sample()
  double a_now_ = 0;       ///< a_f at the current instant t_k (the last stage's value), m/s^2
  bool a_now_valid_ = false;
  /// A sine floor at 1 ms steps: the phasor (sin, cos)(w t_k) turned by w h/2 and w h (angle addition) at each
  /// step instead of two sin calls, set from sin/cos of w t_k every kAnchorSteps steps (rounding stays < 1e-12).
  struct SinePhasor {
    bool on = false;
    double amp_mps2 = 0, omega = 0, s = 0, c = 0, s_half = 0, c_half = 0, s_full = 0, c_full = 0;
  } rot_;
  static constexpr int kAnchorSteps = 1000;
  int anchor_left_ = kAnchorSteps;  ///< steps to the next anchor (k_ a multiple of kAnchorSteps)
  /// Sets the phasor (and a_now_) from sin/cos of w t at the instant k.
  void anchor_phasor(int64_t k);
  void rk4_step(double a0, double am, double a1, bool first);
  bool k1_valid_ = false;

  /// The suspension force on the seat (up, without gravity), N; *F_stop the end-stop force along Y.
  double force(double Y, double Yd, double C, double *F_stop) const {
    double F = model_.seat_spring().force(-Y) - (c_s_ + C) * Yd;  // [S2]
    double Fs = 0.0;
    if (stops_) Fs = model_.end_stop_force(Y - Y_static_m_, Yd);  // [S7]
    if (F_stop) *F_stop = Fs;
    return F - Fs;
  }
  /// Y'' for floor acceleration a_f [B1], m/s^2.
  double accel(double Y, double Yd, double C, double a_f) const { return (force(Y, Yd, C, nullptr) * inv_m_ - g_) - a_f; }
  void bound_message(std::string *why) const;
};

}  // namespace plant
