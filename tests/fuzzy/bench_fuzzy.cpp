// fuzzy_bench: the measurement program behind `tools/bench fuzzy` (figures, not pass/fail).
//   fuzzy_bench time STEPS BATCH          host ns per fuzzy_c_semi_q4 step: median over batches -> JSON
//   fuzzy_bench ours N                    N steps of fuzzy_c_semi_q4 (run under callgrind, toggle on it)
//   fuzzy_bench fl FLL RESOLUTION N       N steps of fuzzylite (same controller from the .fll), toggle fl_step
//   fuzzy_bench fltime FLL RESOLUTION N   host ns per fuzzylite step (median over batches) -> JSON
//   fuzzy_bench exhaustive                every int16 x int16 input (2^32): output range, violations -> JSON
// Inputs: seeded (mt19937_64, seed 20261214), uniform over 110 % of the universe (so clamping is hit).
#include <fl/Headers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

extern "C" {
#include "fuzzy.h"
}

namespace {
struct Inputs {
  std::vector<int16_t> e, ec;
};
Inputs make_inputs(size_t n) {
  std::mt19937_64 rng(20261214);
  std::uniform_int_distribution<int> de(-22000, 22000), dc(-33000, 33000);
  Inputs in;
  in.e.resize(n);
  in.ec.resize(n);
  for (size_t i = 0; i < n; ++i) {
    in.e[i] = static_cast<int16_t>(de(rng));
    in.ec[i] = static_cast<int16_t>(dc(rng));
  }
  return in;
}

volatile uint32_t g_sink;
volatile double g_sinkd;

struct FlEngine {
  std::unique_ptr<fl::Engine> engine;
  fl::InputVariable *e = nullptr, *ec = nullptr;
  fl::OutputVariable *out = nullptr;
};
FlEngine load_fl(const char *path, int resolution) {
  FlEngine f;
  f.engine.reset(fl::FllImporter().fromFile(path));
  f.e = f.engine->getInputVariable("e");
  f.ec = f.engine->getInputVariable("ec");
  f.out = f.engine->getOutputVariable("c_semi");
  auto *d = dynamic_cast<fl::IntegralDefuzzifier *>(f.out->getDefuzzifier());
  if (d == nullptr) {
    std::fprintf(stderr, "fuzzy_bench: %s: output defuzzifier is not integral\n", path);
    std::exit(2);
  }
  d->setResolution(resolution);
  std::string status;
  if (!f.engine->isReady(&status)) {
    std::fprintf(stderr, "fuzzy_bench: engine not ready: %s\n", status.c_str());
    std::exit(2);
  }
  return f;
}

template <class F>
void time_batches(size_t steps, size_t batch, F &&step, const char *what) {
  const size_t nb = steps / batch;
  std::vector<double> ns(nb);
  for (size_t b = 0; b < nb; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < batch; ++i) step(b * batch + i);
    const auto t1 = std::chrono::steady_clock::now();
    ns[b] = std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(batch);
  }
  std::vector<double> s = ns;
  std::sort(s.begin(), s.end());
  double mean = 0;
  for (double x : ns) mean += x;
  mean /= static_cast<double>(nb);
  std::printf("{\"what\": \"%s\", \"steps\": %zu, \"batch\": %zu, \"median_ns\": %.3f, \"mean_ns\": %.3f, "
              "\"min_ns\": %.3f, \"p90_ns\": %.3f}\n",
              what, nb * batch, batch, s[nb / 2], mean, s.front(), s[nb * 9 / 10]);
}
}  // namespace

extern "C" __attribute__((noinline)) double fl_step(FlEngine *f, double e_m, double ec_mps) {
  f->e->setValue(e_m);
  f->ec->setValue(ec_mps);
  f->engine->process();
  return f->out->getValue();
}

int main(int argc, char **argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "time" && argc == 4) {
    const size_t steps = std::strtoul(argv[2], nullptr, 10), batch = std::strtoul(argv[3], nullptr, 10);
    const Inputs in = make_inputs(1u << 20);
    const size_t mask = (1u << 20) - 1u;
    uint32_t acc = 0;
    time_batches(steps, batch, [&](size_t i) { acc += fuzzy_c_semi_q4(in.e[i & mask], in.ec[i & mask]); },
                 "fuzzy_c_semi_q4");
    g_sink = acc;
    return 0;
  }
  if (mode == "ours" && argc == 3) {
    const size_t n = std::strtoul(argv[2], nullptr, 10);
    const Inputs in = make_inputs(n);
    uint32_t acc = 0;
    for (size_t i = 0; i < n; ++i) acc += fuzzy_c_semi_q4(in.e[i], in.ec[i]);
    g_sink = acc;
    std::printf("{\"steps\": %zu}\n", n);
    return 0;
  }
  if ((mode == "fl" && argc == 5) || (mode == "fltime" && argc == 5)) {
    FlEngine f = load_fl(argv[2], std::atoi(argv[3]));
    const size_t n = std::strtoul(argv[4], nullptr, 10);
    const Inputs in = make_inputs(mode == "fl" ? n : 4096);
    if (mode == "fltime") {
      double acc = 0;
      time_batches(n, 100, [&](size_t i) { acc += fl_step(&f, in.e[i & 4095] * 1e-6, in.ec[i & 4095] * 1e-5); },
                   "fuzzylite");
      g_sinkd = acc;
      return 0;
    }
    double maxd = 0, acc = 0;
    for (size_t i = 0; i < n; ++i) {
      const double v = fl_step(&f, in.e[i] * 1e-6, in.ec[i] * 1e-5);
      acc += v;
      maxd = std::max(maxd, std::fabs(v - fuzzy_c_semi_q4(in.e[i], in.ec[i]) / 16.0));
    }
    g_sinkd = acc;
    std::printf("{\"steps\": %zu, \"resolution\": %s, \"max_abs_diff_vs_firmware_Nspm\": %.4f}\n", n, argv[3], maxd);
    return 0;
  }
  if (mode == "exhaustive" && argc == 2) {
    // Attainable centroid range from Tab. 1: [100 + 300/3, 1500 - 300/3] N*s/m.
    const uint32_t lo_ok = 200u * 16u, hi_ok = 1400u * 16u;
    uint32_t lo = 0xFFFFu, hi = 0, bad = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int32_t e = -32768; e <= 32767; ++e)
      for (int32_t ec = -32768; ec <= 32767; ++ec) {
        const uint32_t c = fuzzy_c_semi_q4(static_cast<int16_t>(e), static_cast<int16_t>(ec));
        lo = std::min(lo, c);
        hi = std::max(hi, c);
        bad += (c < lo_ok) | (c > hi_ok);
      }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("{\"inputs\": 4294967296, \"min_q4\": %u, \"max_q4\": %u, \"out_of_range\": %u, \"seconds\": %.1f}\n",
                lo, hi, bad, s);
    return bad ? 1 : 0;
  }
  std::fprintf(stderr, "usage: fuzzy_bench time STEPS BATCH | ours N | fl FLL RES N | fltime FLL RES N | exhaustive\n");
  return 2;
}
