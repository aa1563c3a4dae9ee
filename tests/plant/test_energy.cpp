// With all damping and excitation off the total mechanical energy is conserved by the integrator.
#include <gtest/gtest.h>

#include <cmath>

#include "conservative.h"
#include "model.h"

using namespace plant;

TEST(Energy, ConservedWithoutDampingOver10s) {
  Params P = make_params(conservative_overrides());
  for (Seat seat : {Seat::PS, Seat::PS_QZSS}) {
    Simulator sim(P, seat);
    State &x = sim.mutable_state();
    const double v0[kNDof] = {0.05, 0.02, 0.01, -0.01, 0.01, 0.002, 0.004, -0.003, -0.01, 0.003};
    for (int i = 0; i < kNDof; ++i) x[kVel + i] += v0[i];
    Model::Inputs in{};
    const double Es = sim.model().energy(sim.equilibrium().x, in);  // static energy
    const double E0 = sim.model().energy(sim.state(), in);
    const double Eosc = E0 - Es;  // oscillation energy (the reference of the drift)
    ASSERT_GT(Eosc, 0.1);
    double worst = 0;
    std::string why;
    for (int n = 0; n < 10000; ++n) {
      ASSERT_TRUE(sim.step_1ms(&why)) << why;
      worst = std::max(worst, std::fabs(sim.model().energy(sim.state(), in) - E0));
    }
    EXPECT_LT(worst / Eosc, 1e-6) << seat_name(seat);
    EXPECT_LT(worst / std::fabs(E0), 1e-6) << seat_name(seat);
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
