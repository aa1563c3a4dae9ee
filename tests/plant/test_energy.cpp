// With all damping and excitation off the total mechanical energy is conserved by the integrator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>

#include "conservative.h"
#include "make_params.h"
#include "simulator.h"

using namespace plant;

namespace {
// Largest energy error relative to the oscillation energy over 10 s without damping/excitation.
double worst_energy_drift(const char *integrator, Seat seat) {
  auto ov = conservative_overrides();
  ov.push_back({"sim.integrator", integrator});
  Params P = make_params(ov);
  const double v0[kNDof] = {0.05, 0.02, 0.01, -0.01, 0.01, 0.002, 0.004, -0.003, -0.01, 0.003};
  State offset = State::Zero();
  for (int i = 0; i < kNDof; ++i) offset[kVel + i] = v0[i];
  Simulator sim(P, seat, offset);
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

namespace {
// The measured drift, printed for RESULTS.md 3.4 (`ctest --preset dev -R Energy -V | grep "energy drift"`).
void print_drift(const char *integrator, Seat seat, double drift) {
  std::printf("energy drift over 10 s, %s, %s: %.3g of the oscillation energy\n", integrator, seat_name(seat), drift);
}
}  // namespace

TEST(Energy, ConservedWithoutDampingOver10s) {  // the reference RK4, h = 2e-4 s
  for (Seat seat : {Seat::PS, Seat::PS_QZSS}) {
    const double d = worst_energy_drift("rk4", seat);
    print_drift("rk4", seat, d);
    EXPECT_LT(d, 1e-6) << seat_name(seat);
  }
}

namespace {
// 1 - |R(i y)|^2: the energy an explicit RK of order p (p stages, p <= 4) takes from an undamped mode per step,
// R(z) = sum_k<=p z^k/k! its stability polynomial, y = w h.
double rk_energy_loss_per_step(int order, double y) {
  std::complex<double> term(1.0, 0.0), R(0.0, 0.0);
  for (int k = 0; k <= order; ++k) {
    R += term;
    term *= std::complex<double>(0.0, y) / static_cast<double>(k + 1);
  }
  return 1.0 - std::norm(R);
}

// Without the massless soil elements an ETD integrator is its L = 0 scheme at h = 1 ms: over 10 s it loses at
// most 10^4 (1 - |R(i w h)|^2) of the oscillation energy, w the fastest linearised mode (17.57 Hz, test Modes);
// `at_least`: the loss a dissipative step must show (else the test could not see one).
void expect_within_rk_dissipation(const char *integrator, int order, double at_least) {
  const double bound = 1e4 * rk_energy_loss_per_step(order, 2.0 * M_PI * 17.57 * 1e-3);
  for (Seat seat : {Seat::PS, Seat::PS_QZSS}) {
    const double d = worst_energy_drift(integrator, seat);
    print_drift(integrator, seat, d);
    EXPECT_LT(d, bound) << integrator << " " << seat_name(seat);
    EXPECT_GT(d, at_least) << integrator << " " << seat_name(seat) << ": the test would not see a dissipative step";
  }
}
}  // namespace

// ETD3RK (the default) is Kutta's RK3 there: 1 - |R|^2 = (wh)^4/12 - (wh)^6/36, 0.12 of the oscillation energy
// over 10 s (a numerical damping ratio (wh)^3/24 = 5.6e-5 of that mode).
TEST(Energy, Etd3OnTheControlGridWithinRk3sAnalyticDissipation) { expect_within_rk_dissipation("etdrk3", 3, 1e-5); }

// ETDRK4 is classic RK4 there: 1 - |R|^2 = (wh)^6/72 - (wh)^8/576, 2.5e-4 over 10 s.
TEST(Energy, EtdOnTheControlGridWithinRk4sAnalyticDissipation) { expect_within_rk_dissipation("etdrk4", 4, 1e-7); }

TEST(Energy, DampingDissipates) {  // the same start with the paper's damping loses energy
  Params P = make_params({{"drum_soil.model", "elastic"}, {"wheel_soil.enabled", "false"},
                          {"exciter.enabled", "false"}, {"road.enabled", "false"}});
  State offset = State::Zero();
  offset[kVel + kZs] = 0.05;
  Simulator sim(P, Seat::PS, offset);
  Model::Inputs in{};
  const double Es = sim.model().energy(sim.equilibrium().x, in), E0 = sim.model().energy(sim.state(), in);
  std::string why;
  for (int n = 0; n < 5000; ++n) ASSERT_TRUE(sim.step_1ms(&why));
  EXPECT_LT(sim.model().energy(sim.state(), in) - Es, 0.5 * (E0 - Es));
}
