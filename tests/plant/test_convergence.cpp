// Step convergence of the seat a_w (ISO 2631-1 Wk, computed here) and the firmware/float gap.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "controller.h"
#include "model.h"
#include "run.h"
#include "wk.h"

using namespace plant;

namespace {
double seat_aw(std::vector<std::pair<std::string, std::string>> ov, Seat seat, const std::string &ctrl_name,
               double T, std::vector<double> *acc_out = nullptr) {
  Params P = make_params(ov);
  Simulator sim(P, seat);
  std::string err;
  ControllerOptions co;
  co.params = &P;
  auto ctrl = seat_is_semi_active(seat) ? make_controller(ctrl_name, co, &err) : nullptr;
  std::vector<double> acc;
  RunResult r = run(sim, ctrl.get(), T, [&](double, const Outputs &o) { acc.push_back(o.seat_acc_mps2); });
  EXPECT_TRUE(r.ok) << r.why;
  if (acc_out) *acc_out = acc;
  return plant_test::a_w(acc, 1000.0);
}
}  // namespace

TEST(Convergence, HalvingTheStepChangesSeatAwLessThanHalfAPercent) {
  // Away from the chaotic regime (eps = 0.9 soil, 30 kN exciter) the trajectories converge and a_w
  // changes < 0.5 % - also on road D where the road alone makes the drum hop ~20 % of the time, so the
  // located contact events are exercised (their count agrees for h and h/2).
  const double me = 30e3 / std::pow(2 * M_PI * 28.0, 2);
  const std::vector<std::vector<std::pair<std::string, std::string>>> cfgs = {
      {{"drum_soil.k_ps_Npm", "380.7e6"}, {"exciter.eccentric_moment_kgm", std::to_string(me)}, {"road.class", "C"}},
      {{"drum_soil.k_ps_Npm", "380.7e6"}, {"exciter.eccentric_moment_kgm", std::to_string(me)}, {"road.class", "D"}}};
  for (const auto &cfg : cfgs)
    for (Seat seat : {Seat::PS, Seat::SAS_QZSS}) {
      auto half = cfg;
      half.push_back({"sim.step_s", "1e-4"});
      const double a = seat_aw(cfg, seat, "float", 10.0);
      const double b = seat_aw(half, seat, "float", 10.0);
      EXPECT_LT(std::fabs(a / b - 1.0), 0.005) << seat_name(seat) << " a_w " << a << " vs " << b;
    }
}

TEST(Convergence, PaperPointWithinTwoPercent) {
  // At the paper's point the drum hops 30-50 % of the time and its motion is chaotic; halving the step
  // changes the seat a_w by about 1 % (MODEL.md N3: the 0.5 % is not met there).
  for (Seat seat : {Seat::PS, Seat::SAS_QZSS}) {
    const double a = seat_aw({}, seat, "float", 10.0);
    const double b = seat_aw({{"sim.step_s", "1e-4"}}, seat, "float", 10.0);
    EXPECT_LT(std::fabs(a / b - 1.0), 0.02) << seat_name(seat) << " " << a << " vs " << b;
  }
}

TEST(Determinism, SameSeedBitIdentical) {
  std::vector<double> a, b, c;
  seat_aw({}, Seat::SAS_QZSS, "float", 2.0, &a);
  seat_aw({}, Seat::SAS_QZSS, "float", 2.0, &b);
  seat_aw({{"sim.seed", "2"}}, Seat::SAS_QZSS, "float", 2.0, &c);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
  EXPECT_NE(0, std::memcmp(a.data(), c.data(), a.size() * sizeof(double)));
}

#ifdef PLANT_HAVE_FIRMWARE
TEST(Controllers, FirmwareCloseToFloatButNotIdentical) {
  // MODEL.md section 6 documents the gap: 1 um sensor LSB, the 20 Hz filtered differentiator instead of the
  // true rate, the Q12.4 output, the 50 ms INIT phase at the failsafe 800 N s/m.
  for (Seat seat : {Seat::SAS, Seat::SAS_QZSS}) {
    std::vector<double> af, aw;
    const double f = seat_aw({}, seat, "float", 20.0, &af);
    const double w = seat_aw({}, seat, "firmware", 20.0, &aw);
    EXPECT_LT(std::fabs(w / f - 1.0), 0.05) << seat_name(seat) << " float " << f << " firmware " << w;
    EXPECT_NE(0, std::memcmp(af.data(), aw.data(), af.size() * sizeof(double)));
  }
}

TEST(Controllers, FirmwareSeesQuantisedFrames) {
  SensorSample s{70000, 70.0, 0.0123456, 0.0};
  seat_can_frame_t f;
  make_sensor_frame(s, &f);
  seat_sensor_msg_t m;
  ASSERT_TRUE(seat_e2e_accepted(seat_sensor_frame_decode(nullptr, &f, &m)));
  EXPECT_EQ(m.deflection_um, 12346);
  EXPECT_EQ(m.sample_seq, uint16_t(70000 & 0xFFFF));
  EXPECT_EQ(m.alive_counter, 70000 % 15);
}
#endif

TEST(Controllers, FloatSpecOverride) {
  // all rules -> S: the centroid of the full S shoulder (100 .. 400 N s/m, right angle at 100) = 200
  std::string rules;
  for (int i = 0; i < 25; ++i) rules += (i ? ",0" : "0");
  Params P = make_params({{"fuzzy.rules", rules}});
  ControllerOptions co;
  co.params = &P;
  std::string err;
  auto c = make_controller("float", co, &err);
  ASSERT_TRUE(c) << err;
  for (double e : {-0.02, -0.01, 0.0, 0.01})  // at term centres one rule fires fully
    for (double ec : {-0.3, 0.0, 0.15}) EXPECT_NEAR(c->step({0, 0, e, ec}), 200.0, 1e-9);
  Params P2 = make_params({{"fuzzy.out_centres", "200,200.5,201,201.5,202"}});
  co.params = &P2;
  auto c2 = make_controller("float", co, &err);
  for (double e : {-0.02, 0.0, 0.013}) EXPECT_NEAR(c2->step({0, 0, e, 0.05}), 201.0, 1.01);
}
