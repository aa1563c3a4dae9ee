// With all damping and excitation off the total mechanical energy is conserved by the integrator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "conservative.h"
#include "simulator.h"

using namespace plant;

namespace {
// Largest energy error relative to the oscillation energy over 10 s without damping/excitation.
double worst_energy_drift(const char *integrator, Seat seat) {
  auto ov = conservative_overrides();
  ov.push_back({"sim.integrator", integrator});
  Params P = make_params(ov);
  Simulator sim(P, seat);
  State &x = sim.mutable_state();
  const double v0[kNDof] = {0.05, 0.02, 0.01, -0.01, 0.01, 0.002, 0.004, -0.003, -0.01, 0.003};
  for (int i = 0; i < kNDof; ++i) x[kVel + i] += v0[i];
  Model::Inputs in{};
  const double Es = sim.model().energy(sim.equilibrium().x, in);  // static energy
  const double E0 = sim.model().energy(sim.state(), in);
  const double Eosc = E0 - Es;  // oscillation energy (the reference of the drift)
  EXPECT_GT(Eosc, 0.1);
  double worst = 0;
  std::string why;
  for (int n = 0; n < 10000; ++n) {
    EXPECT_TRUE(sim.step_1ms(&why)) << why;
    worst = std::max(worst, std::fabs(sim.model().energy(sim.state(), in) - E0));
  }
  return worst / Eosc;
}
}  // namespace

TEST(Energy, ConservedWithoutDampingOver10s) {  // the reference RK4, h = 2e-4 s
  for (Seat seat : {Seat::PS, Seat::PS_QZSS}) EXPECT_LT(worst_energy_drift("rk4", seat), 1e-6) << seat_name(seat);
}

TEST(Energy, Etd3OnTheControlGridWithinRk3sAnalyticDissipation) {
  // Without the massless soil elements ETD3RK (the default) is Kutta's RK3 at h = 1 ms. For an undamped mode
  // of frequency w it keeps |R(i w h)|^2 = 1 - (wh)^4/12 + (wh)^6/36 of the mode's energy per step (R(z) = 1 + z
  // + z^2/2 + z^3/6): over 10 s at most 10^4 ((wh)^4/12 - (wh)^6/36) for the fastest linearised mode (17.57 Hz,
  // test Modes), 0.12 of the oscillation energy - a numerical damping ratio (wh)^3/24 = 5.6e-5 of that mode.
  const double y = 2.0 * M_PI * 17.57 * 1e-3;
  const double bound = 1e4 * (std::pow(y, 4) / 12.0 - std::pow(y, 6) / 36.0);
  for (Seat seat : {Seat::PS, Seat::PS_QZSS}) {
    const double d = worst_energy_drift("etdrk3", seat);
    EXPECT_LT(d, bound) << seat_name(seat);
    EXPECT_GT(d, 1e-5) << seat_name(seat) << ": the test would not see a dissipative step";
  }
}

TEST(Energy, EtdOnTheControlGridWithinRk4sAnalyticDissipation) {
  // Without the massless soil elements ETDRK4 is classic RK4 at h = 1 ms. For an undamped mode of
  // frequency w it keeps |R(i w h)|^2 = 1 - (wh)^6/72 + (wh)^8/576 of the mode's energy per step (RK4's
  // stability polynomial): over 10 s at most 10^4 (wh)^6/72 for the fastest linearised mode (17.57 Hz, test
  // Modes), 2.5e-4 of the oscillation energy.
  const double y = 2.0 * M_PI * 17.57 * 1e-3;
  const double bound = 1e4 * (std::pow(y, 6) / 72.0 - std::pow(y, 8) / 576.0);
  for (Seat seat : {Seat::PS, Seat::PS_QZSS}) {
    const double d = worst_energy_drift("etdrk4", seat);
    EXPECT_LT(d, bound) << seat_name(seat);
    EXPECT_GT(d, 1e-7) << seat_name(seat) << ": the test would not see a dissipative step";
  }
}

TEST(Energy, DampingDissipates) {  // the same start with the paper's damping loses energy
  Params P = make_params({{"drum_soil.model", "elastic"}, {"wheel_soil.enabled", "false"},
                          {"exciter.enabled", "false"}, {"road.enabled", "false"}});
  Simulator sim(P, Seat::PS);
  sim.mutable_state()[kVel + kZs] += 0.05;
  Model::Inputs in{};
  const double Es = sim.model().energy(sim.equilibrium().x, in), E0 = sim.model().energy(sim.state(), in);
  std::string why;
  for (int n = 0; n < 5000; ++n) ASSERT_TRUE(sim.step_1ms(&why));
  EXPECT_LT(sim.model().energy(sim.state(), in) - Es, 0.5 * (E0 - Es));
}
