// Step convergence of the seat a_w (ISO 2631-1 Wk, computed here) and the firmware/float gap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "controller.h"
#include "make_params.h"
#include "model.h"
#include "run.h"
#include "wk.h"

using namespace plant;

namespace {
double seat_aw(std::vector<std::pair<std::string, std::string>> ov, Seat seat, const std::string &ctrl_name,
               double T, std::vector<double> *acc_out = nullptr, double *max_defl_m = nullptr) {
  Params P = make_params(ov);
  Simulator sim(P, seat);
  std::string err;
  ControllerOptions co;
  co.params = &P;
  auto ctrl = seat_is_semi_active(seat) ? make_controller(ctrl_name, co, &err) : nullptr;
  std::vector<double> acc;
  double md = 0.0;
  RunResult r = run(sim, ctrl.get(), T, [&](double, const Outputs &o) {
    acc.push_back(o.seat_acc_mps2);
    md = std::max(md, std::fabs(o.seat_defl_m));
  });
  EXPECT_TRUE(r.ok) << r.why;
  if (acc_out) *acc_out = acc;
  if (max_defl_m) *max_defl_m = md;
  return plant_test::a_w(acc, 1000.0);
}
}  // namespace

// The step convergence of the reference integrator, RK4 at sim.step_s (MODEL.md N1, N3); the default
// ETDRK4 is compared with it in test_integrator.cpp and ctest_integrator_accuracy.py (N5).
TEST(Convergence, HalvingTheStepChangesSeatAwLessThanHalfAPercent) {
  // Away from the chaotic regime (eps = 0.9 soil, 30 kN exciter) the trajectories converge and a_w
  // changes < 0.5 % - also on road D where the road alone makes the drum hop ~20 % of the time, so the
  // located contact events are exercised (their count agrees for h and h/2).
  const double me = 30e3 / std::pow(2 * M_PI * 28.0, 2);
  const std::vector<std::vector<std::pair<std::string, std::string>>> cfgs = {
      {{"sim.integrator", "rk4"}, {"drum_soil.k_ps_Npm", "380.7e6"},
       {"exciter.eccentric_moment_kgm", std::to_string(me)}, {"road.class", "C"}},
      {{"sim.integrator", "rk4"}, {"drum_soil.k_ps_Npm", "380.7e6"},
       {"exciter.eccentric_moment_kgm", std::to_string(me)}, {"road.class", "D"}}};
  for (const auto &cfg : cfgs)
    for (Seat seat : {Seat::PS, Seat::SAS_QZSS}) {
      auto half = cfg;
      half.push_back({"sim.step_s", "1e-4"});
      const double a = seat_aw(cfg, seat, "float", 10.0);
      const double b = seat_aw(half, seat, "float", 10.0);
      EXPECT_LT(std::fabs(a / b - 1.0), 0.005) << seat_name(seat) << " a_w " << a << " vs " << b;
    }
}

// At the paper's point the drum hops ~50 % of the time and its motion is chaotic (MODEL.md N3): single
// trajectories for h and h/2 separate after a few seconds, so the a_w of a record carries the chaotic
// spread of the attractor statistic, which shrinks with the record length (sd of five runs with c_s
// perturbed by 1e-9: ps 0.27 % at 600 s, 0.04 % at 6000 s; sas_qzss 0.38 % at 600 s, 0.21 % at 3000 s,
// 0.09 % at 10000 s). At 600-3000 s the h vs h/2 change (up to 0.9 %) is inside that spread and flips with
// rounding-level code changes, so the convergence bound (a_w within 0.5 % for h vs h/2) is tested on records
// where the spread is small: ps 6000 s, sas_qzss 10000 s (~65 s in the dev build). DISABLED_PaperPointSpread measures the spread.
double paper_record_s(Seat seat) {
  if (const char *env = std::getenv("PLANT_SPREAD_RECORD_S")) return std::atof(env);
  return seat == Seat::PS ? 6000.0 : 10000.0;
}
// The paper point, except that the ps seat's divergence guard (seat.defl_limit_m, 0.15 m by default) is
// raised to 0.25 m: on this road the ps seat swings to 0.150 m at t = 1840 s and the run would end there
// (exit 3). A guard, not physics: the paper's seat has no end stops and none are added (seat.end_stop_m
// would change the dynamics of every large excursion).
// (RK4, the reference integrator: these tests are about its step)
std::vector<std::pair<std::string, std::string>> paper_point(Seat seat) {
  if (seat == Seat::PS) return {{"sim.integrator", "rk4"}, {"seat.defl_limit_m", "0.25"}};
  return {{"sim.integrator", "rk4"}};
}

TEST(LongConvergence, PaperPointHalvingTheStepChangesAwLessThanHalfAPercent) {
#if defined(__SANITIZE_ADDRESS__)
  // Far too slow under ASan's instrumented plant: the dev preset runs it; the sanitizer build keeps the
  // short-record bound below.
  GTEST_SKIP() << "48000 s of simulation: too slow under ASan (run in the dev preset)";
#endif
  for (Seat seat : {Seat::PS, Seat::SAS_QZSS}) {
    const double T = paper_record_s(seat);
    auto half = paper_point(seat);
    half.push_back({"sim.step_s", "1e-4"});
    double da = 0, db = 0;
    const double a = seat_aw(paper_point(seat), seat, "float", T, nullptr, &da);
    const double b = seat_aw(half, seat, "float", T, nullptr, &db);
    std::printf("%s, %.0f s: a_w %.5f (h = 2e-4), %.5f (h = 1e-4), %+.3f %%; max |seat defl| %.3f / %.3f m\n",
                seat_name(seat), T, a, b, 100.0 * (a / b - 1.0), da, db);
    EXPECT_LT(std::fabs(a / b - 1.0), 0.005) << seat_name(seat) << " " << T << " s a_w " << a << " (h = 2e-4) vs "
                                            << b << " (h = 1e-4)";
  }
}

TEST(Convergence, PaperPointShortRecordsWithinTwoPercent) {
  // 10 s records: the chaotic spread is 1-2 %; bounded at 2 % (also under ASan)
  for (Seat seat : {Seat::PS, Seat::SAS_QZSS}) {
    const double a = seat_aw({{"sim.integrator", "rk4"}}, seat, "float", 10.0);
    const double b = seat_aw({{"sim.integrator", "rk4"}, {"sim.step_s", "1e-4"}}, seat, "float", 10.0);
    EXPECT_LT(std::fabs(a / b - 1.0), 0.02) << seat_name(seat) << " " << a << " vs " << b;
  }
}

// The numbers of MODEL.md N3 (not part of the suite; PLANT_SPREAD_RECORD_S=T sets another length,
// PLANT_SPREAD_SEAT=ps|sas_qzss one seat, PLANT_SPREAD_RUNS=N the number of perturbed runs):
//   build/<preset>/bin/plant_tests --gtest_also_run_disabled_tests --gtest_filter='*PaperPointSpread*'
TEST(LongConvergence, DISABLED_PaperPointSpread) {
  const char *only = std::getenv("PLANT_SPREAD_SEAT");  // e.g. sas_qzss: that seat only
  for (Seat seat : {Seat::PS, Seat::SAS_QZSS}) {
    if (only && std::string(only) != seat_name(seat)) continue;
    const double T = paper_record_s(seat);
    std::vector<double> aw;
    std::printf("%s, %.0f s records, seat a_w (m/s^2):\n", seat_name(seat), T);
    const char *hs = std::getenv("PLANT_SPREAD_NO_STEPS");  // set: skip the h, h/2, h/4 runs
    for (const char *h : {"2e-4", "1e-4", "5e-5"}) {
      if (hs) break;
      auto ov = paper_point(seat);
      ov.push_back({"sim.step_s", h});
      const double v = seat_aw(ov, seat, "float", T);
      std::printf("  h = %-5s                    %.5f\n", h, v);
      std::fflush(stdout);
    }
    const char *nenv = std::getenv("PLANT_SPREAD_RUNS");  // number of perturbed runs (default 5)
    const int runs = nenv ? std::atoi(nenv) : 5;
    for (int i = 0; i < runs; ++i) {  // the same road, c_s perturbed by i * 1e-9 relative
      const double c = 120.0 * (1.0 + 1e-9 * i);
      char cs[32];
      std::snprintf(cs, sizeof cs, "%.17g", c);
      auto ov = paper_point(seat);
      ov.push_back({"seat.c_s_Nspm", cs});
      const double v = seat_aw(ov, seat, "float", T);
      aw.push_back(v);
      std::printf("  h = 2e-4, c_s (1 + %d e-9)     %.5f\n", i, v);
      std::fflush(stdout);
    }
    double m = 0, sd = 0;
    for (double v : aw) m += v / double(aw.size());
    for (double v : aw) sd += (v - m) * (v - m) / double(aw.size() - 1);
    sd = std::sqrt(sd);
    std::printf("  perturbation spread: mean %.5f, sd %.5f (%.3f %%), range %.3f %%\n", m, sd, 100 * sd / m,
                100 * (*std::max_element(aw.begin(), aw.end()) - *std::min_element(aw.begin(), aw.end())) / m);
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

TEST(Determinism, OutputsDoNotChangeTheTrajectory) {
  // sample() hands its derivative at the control instant to the next RK4 step as k1 (MODEL.md N1):
  // a run that never asks for outputs must follow the bit-identical trajectory (and hop the same).
  Params P = make_params({});
  Simulator a(P, Seat::SAS_QZSS), b(P, Seat::SAS_QZSS);
  std::string why;
  for (int k = 0; k < 3000; ++k) {
    const double c = 300.0 + 200.0 * std::sin(0.01 * k);  // some varying command
    a.set_command(c);
    b.set_command(c);
    (void)a.sample();
    ASSERT_TRUE(a.step_1ms(&why)) << why;
    ASSERT_TRUE(b.step_1ms(&why)) << why;
  }
  EXPECT_EQ(0, std::memcmp(a.state().data(), b.state().data(), sizeof(double) * kNState));
  EXPECT_EQ(a.stats().events, b.stats().events);
  EXPECT_GT(a.stats().events, 100);  // the drum hopped: the event path was exercised
}

TEST(Controllers, FirmwareCloseToFloatButNotIdentical) {
  // MODEL.md section 6 documents the gap: 1 um sensor LSB, the 20 Hz filtered differentiator instead of the
  // true rate, the Q12.4 output, the 50 ms INIT phase at the failsafe 800 N s/m. 120 s records: the paper's
  // point is chaotic (N3), and over 20 s the firmware/float a_w ratio spreads with the road seed and with
  // rounding-level changes of the arithmetic (seeds 1-7, glibc or SLEEF math: -11 % .. +6 %); over 120 s within
  // 3 % (seeds 1-5).
  for (Seat seat : {Seat::SAS, Seat::SAS_QZSS}) {
    std::vector<double> af, aw;
    const double f = seat_aw({}, seat, "float", 120.0, &af);
    const double w = seat_aw({}, seat, "firmware", 120.0, &aw);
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

// The sensor frame's quantiser against the contract's own words (controller.h): the deflection in um rounded
// half away from zero by libm's std::round, then saturated to +-200 000 um (NaN to the maximum); over exact
// half-micrometres, their neighbours one ulp away, both signs, the saturation edges and non-finite values.
TEST(Controllers, SensorQuantiserRoundsHalfAwayThenSaturates) {
  std::vector<double> xs = {0.0, -0.0, 0.2, -0.2, 0.1999995, -0.1999995, 0.2000004, -0.2000004, 0.2000006,
                            -0.2000006, 1.0, -1.0, 1e300, -1e300, std::nan(""), HUGE_VAL, -HUGE_VAL};
  for (int i = -4000; i <= 4000; ++i) {
    const double x = (i + 0.5) * 1e-6;  // near a half micrometre (x * 1e6 lands on, or an ulp beside, k + 0.5)
    xs.insert(xs.end(), {x, std::nextafter(x, 1.0), std::nextafter(x, -1.0), i * 1e-6 + 0.4999999e-6});
  }
  for (int i = -200; i <= 200; ++i) xs.push_back(i * 1.0001e-3);  // across the whole range
  for (const double x : xs) {
    double want = std::round(x * 1e6);
    if (!(want <= SEAT_DEFLECTION_MAX_UM)) want = SEAT_DEFLECTION_MAX_UM;
    if (want < SEAT_DEFLECTION_MIN_UM) want = SEAT_DEFLECTION_MIN_UM;
    SensorSample s{1, 1e-3, x, 0.0};
    seat_can_frame_t f;
    make_sensor_frame(s, &f);
    seat_sensor_msg_t m;
    ASSERT_TRUE(seat_e2e_accepted(seat_sensor_frame_decode(nullptr, &f, &m)));
    EXPECT_EQ(m.deflection_um, static_cast<int32_t>(want)) << "x = " << x;
  }
}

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
