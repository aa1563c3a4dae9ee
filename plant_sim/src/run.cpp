#include "run.h"

namespace plant {

namespace {
/// run()'s std::function progress (may be empty) as run_with() calls it.
auto progress_of(const std::function<void(double)> &progress) {
  return [&progress](double fr) {
    if (progress) progress(fr);
  };
}
}  // namespace

RunResult run(Simulator &sim, Controller *ctrl, double duration_s,
              const std::function<void(double, const Outputs &)> &row, const std::function<void(double)> &progress) {
  return run_with(sim, ctrl, duration_s, row, progress_of(progress));
}

RunResult run(SeatBench &bench, Controller *ctrl, double duration_s,
              const std::function<void(double, const Outputs &)> &row, const std::function<void(double)> &progress) {
  return run_with(bench, ctrl, duration_s, row, progress_of(progress));
}

}  // namespace plant
