// The seat bench. See seat_bench.h and MODEL.md section B.
#include "seat_bench.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "det_math.h"

namespace plant {

SeatBench::SeatBench(const Params &p, Seat seat, std::shared_ptr<const FloorSource> floor)
    : model_(p, seat),
      floor_(std::move(floor)),
      n_sub_(p.sim.integrator == Integrator::Rk4 ? static_cast<int>(std::lround(1e-3 / p.sim.step_s)) : 1),
      h_s_(1e-3 / n_sub_),
      inv_m_(1.0 / p.seat.mass_kg),
      g_(p.sim.gravity_mps2),
      c_s_(p.seat.c_s_Nspm),
      semi_(seat_is_semi_active(seat)),
      stops_(model_.end_stops_on()),
      tau_s_(p.actuator.tau_s),
      lag_(tau_s_ > 0.0 && semi_),
      half_h_(0.5 * h_s_),
      h_sixth_(h_s_ / 6.0),
      end_stop_m_(p.seat.end_stop_m),
      defl_limit_m_(p.seat.defl_limit_m),
      Y_static_m_(model_.seat_static_rel_m()) {
  if (tau_s_ > 0.0) {
    e_half_ = dm::exp(-0.5 * h_s_ / tau_s_);
    e_full_ = dm::exp(-h_s_ / tau_s_);
  }
  Y_m_ = Y_static_m_;
  Yd_mps_ = 0.0;
  const FloorSpec &fs = floor_->spec();
  if (fs.kind == FloorSpec::Kind::Sine && n_sub_ == 1) {
    rot_.on = true;
    rot_.amp_mps2 = fs.amp_mps2;
    rot_.omega = 2.0 * M_PI * fs.freq_Hz;
    rot_.s_half = dm::sin(0.5 * rot_.omega * h_s_);
    rot_.c_half = dm::cos(0.5 * rot_.omega * h_s_);
    rot_.s_full = dm::sin(rot_.omega * h_s_);
    rot_.c_full = dm::cos(rot_.omega * h_s_);
    anchor_phasor(k_);
  }
}

void SeatBench::anchor_phasor(int64_t k) {
  const double wt = rot_.omega * (static_cast<double>(k) * 1e-3);  // FloorSource::at's argument at frac 0
  rot_.s = dm::sin(wt);
  rot_.c = dm::cos(wt);
  a_now_ = rot_.amp_mps2 * rot_.s;
  a_now_valid_ = true;
}

void SeatBench::set_command(double c) {
  if (!semi_) return;
  C_cmd_Nspm_ = c;
  k1_valid_ = false;
  if (tau_s_ <= 0.0) C_Nspm_ = c;
}

Outputs SeatBench::sample() {
  if (!a_now_valid_) a_now_ = floor_->at(k_, 0.0);
  a_now_valid_ = true;
  const double a_f = a_now_;
  double F_stop = 0.0;
  const double F = force(Y_m_, Yd_mps_, C_Nspm_, &F_stop);
  Outputs o;
  o.seat_acc_mps2 = F * inv_m_ - g_;  // absolute: Y'' + a_f
  k1_acc_ = o.seat_acc_mps2 - a_f;
  k1_valid_ = true;
  o.cab_floor_acc_mps2 = a_f;
  o.seat_defl_m = seat_defl_m();
  o.seat_rate_mps = Yd_mps_;
  o.c_semi_Nspm = semi_ ? C_Nspm_ : 0.0;
  o.drum_contact_force_N = 0.0;  // no drum, no road on the bench
  o.road_left_m = 0.0;
  o.road_right_m = 0.0;
  if (stops_) {  // [S7] impacts: samples entering a buffer (1 kHz), peak buffer force (as Simulator::sample)
    const bool in = std::fabs(o.seat_defl_m) > end_stop_m_;
    if (in && !stats_.in_stop) ++stats_.stop_impacts;
    stats_.in_stop = in;
    stats_.stop_peak_force_N = std::max(stats_.stop_peak_force_N, std::fabs(F_stop));
  }
  return o;
}

// One classic RK4 step of h_s_ on (Y, Y') with a_f = a0, am, a1 at its start, middle and end and the exact
// C(t) of [A1]; `first`: the step starting at the control instant (k1 from sample() when it is still valid).
inline void SeatBench::rk4_step(double a0, double am, double a1, bool first) {
  const double C0 = C_Nspm_;
  double Cm = C0, C1 = C0;
  if (lag_) {
    Cm = C_cmd_Nspm_ + (C0 - C_cmd_Nspm_) * e_half_;
    C1 = C_cmd_Nspm_ + (C0 - C_cmd_Nspm_) * e_full_;
  }
  const double h = h_s_, hh = half_h_, Y = Y_m_, V = Yd_mps_;
  const double k1v = (first && k1_valid_) ? k1_acc_ : accel(Y, V, C0, a0);
  const double k1y = V;
  const double k2y = V + hh * k1v, k2v = accel(Y + hh * k1y, k2y, Cm, am);
  const double k3y = V + hh * k2v, k3v = accel(Y + hh * k2y, k3y, Cm, am);
  const double k4y = V + h * k3v, k4v = accel(Y + h * k3y, k4y, C1, a1);
  Y_m_ = Y + h_sixth_ * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
  Yd_mps_ = V + h_sixth_ * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  C_Nspm_ = C1;
  ++stats_.steps;
  a_now_ = a1;  // the value at the next step's start
}

// [B3] classic RK4 on (Y, Y') with a_f at the stage times (t, t + h/2, t + h) and the exact C(t) of [A1]
bool SeatBench::step_1ms(std::string *why) {
  // a_f at the stage times; at t_k it is the sample's (each value evaluated once: a sine costs a sin)
  if (n_sub_ == 1) {  // one step per ms (the ETD settings): stage fractions 0, 1/2, 1 of the interval
    const double a0 = a_now_valid_ ? a_now_ : floor_->at(k_, 0.0);
    double am, a1, s1 = 0.0, c1 = 0.0;
    if (rot_.on) {  // sin(w t + d) = sin(w t) cos d + cos(w t) sin d
      am = rot_.amp_mps2 * (rot_.s * rot_.c_half + rot_.c * rot_.s_half);
      s1 = rot_.s * rot_.c_full + rot_.c * rot_.s_full;
      c1 = rot_.c * rot_.c_full - rot_.s * rot_.s_full;
      a1 = rot_.amp_mps2 * s1;
    } else {
      am = floor_->at(k_, 0.5);
      a1 = floor_->at(k_, 1.0);
    }
    rk4_step(a0, am, a1, true);
    if (rot_.on) {
      if (--anchor_left_ == 0) {  // the next instant k_ + 1 is a multiple of kAnchorSteps
        anchor_left_ = kAnchorSteps;
        anchor_phasor(k_ + 1);
      } else {
        rot_.s = s1;
        rot_.c = c1;
      }
    }
    a_now_valid_ = true;  // the next instant's a_f is a(t_k + 1 ms) = a1 (exact: the fraction is 1)
  } else {
    const double inv_n = 1.0 / n_sub_;
    for (int i = 0; i < n_sub_; ++i) {
      const double fr0 = i * inv_n, frm = (i + 0.5) * inv_n, fr1 = (i + 1) * inv_n;
      const double a0 = i == 0 && a_now_valid_ ? a_now_ : floor_->at(k_, fr0);
      const double am = floor_->at(k_, frm);
      const double a1 = floor_->at(k_, fr1);
      rk4_step(a0, am, a1, i == 0);
    }
    a_now_valid_ = false;
  }
  k1_valid_ = false;
  ++k_;
  // |Y - Y_static| <= limit (finite: seat.defl_limit_m is 0.001..1 m) is false for a NaN or infinite Y, so the
  // one comparison also says that Y is finite
  if (std::fabs(seat_defl_m()) <= defl_limit_m_ && std::isfinite(Yd_mps_)) return true;
  bound_message(why);
  return false;
}

void SeatBench::bound_message(std::string *why) const {
  std::ostringstream o;
  o.precision(6);
  if (!std::isfinite(Y_m_) || !std::isfinite(Yd_mps_))
    o << "state " << (std::isfinite(Y_m_) ? "seat_rate" : "seat_defl") << " is "
      << (std::isfinite(Y_m_) ? Yd_mps_ : Y_m_) << " at t = " << time() << " s";
  else
    o << "seat deflection = " << seat_defl_m() << " m (bound +-" << model_.params().seat.defl_limit_m
      << " m, seat.defl_limit_m) at t = " << time() << " s";
  *why = o.str();
}

}  // namespace plant
