// The 1 kHz run loop shared by the CLI and the tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include "controller.h"
#include "seat_bench.h"
#include "simulator.h"

namespace plant {

struct RunResult {
  bool ok = true;          ///< false: divergence (why says which state, value and time)
  std::string why;
  int64_t rows = 0;        ///< rows delivered to the sink
};

namespace detail {
/// The deflection rate the ECU's sensor sees, m/s.
inline double sensed_rate(const Simulator &sim) { return sim.model().seat_rel_rate(sim.state()); }
inline double sensed_rate(const SeatBench &bench) { return bench.seat_rate_mps(); }
}  // namespace detail

/// The 1 kHz loop of run() over either simulator (the same interface: seat_defl_m, set_command, sample,
/// step_1ms) with the row sink and the progress callback as they are (the CLI's lambdas, called directly:
/// no std::function per row). `progress(fraction)` at every k that is a multiple of n/200 (about 200 times)
/// and at the end.
template <class Sim, class Row, class Progress>
RunResult run_with(Sim &sim, Controller *ctrl, double duration_s, Row &&row, Progress &&progress) {
  RunResult r;
  const int64_t n = static_cast<int64_t>(std::llround(duration_s * 1000.0));
  const int64_t every = n / 200 > 0 ? n / 200 : 1;
  const bool publish = ctrl && ctrl->wants_outputs();  // asked once: no virtual call per row otherwise
  int64_t next_progress = 0;
  for (int64_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    if (ctrl) {
      SensorSample s{k, t, sim.seat_defl_m(), detail::sensed_rate(sim)};
      sim.set_command(ctrl->step(s));
    }
    const Outputs o = sim.sample();  // once per instant (deterministic: the same values both get)
    row(t, o);
    if (publish) ctrl->on_outputs(t, o);
    ++r.rows;
    if (k == next_progress) {  // k % every == 0
      progress(static_cast<double>(k) / static_cast<double>(n ? n : 1));
      next_progress += every;
    }
    if (k == n) break;
    if (!sim.step_1ms(&r.why)) {
      r.ok = false;
      break;
    }
  }
  if (ctrl) ctrl->finish();
  progress(1.0);
  return r;
}

/// Runs `sim` for duration_s with `ctrl` (nullptr: passive seat, C_semi = 0). At each control instant
/// t_k = k ms (k = 0 .. round(duration/1 ms)): the controller is stepped with the sample at t_k, the
/// command set, the outputs at t_k (with that command) delivered to `row`, then the plant advanced 1 ms.
/// `progress(fraction)` is called about 200 times. Stops at divergence (the row at the failing instant is
/// not delivered).
RunResult run(Simulator &sim, Controller *ctrl, double duration_s,
              const std::function<void(double t_s, const Outputs &)> &row,
              const std::function<void(double)> &progress = nullptr);
/// The same loop on the seat bench (--floor): the controller sees the same sensor sample and interface.
RunResult run(SeatBench &bench, Controller *ctrl, double duration_s,
              const std::function<void(double t_s, const Outputs &)> &row,
              const std::function<void(double)> &progress = nullptr);

}  // namespace plant
