// roller_plant: the vibratory-roller plant CLI (interface fixed by the plant issue, see MODEL.md).
//
// roller_plant --seat {ps,sas,ps_qzss,sas_qzss} [--controller {float,firmware}] [--profile {paper,calibrated}]
//   [--config FILE.toml]
//   [--duration S] [--seed N] [--speed MPS] [--driver-mass KG] [--road {A..H,paper}] [--drum-freq HZ]
//   [--set key=value]... --out FILE.csv|FILE.npy|- [--progress]
// Exit: 0 ok, 2 bad input (nothing written), 3 divergence (<out stem>.partial.{csv,npy} kept), 1 other error,
// 130 interrupted (nothing written).
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "controller.h"
#include "csv_format.h"
#include "model.h"
#include "params.h"
#include "run.h"

#ifndef PLANT_VERSION
#define PLANT_VERSION "unknown"
#endif
#ifndef PLANT_CODEGEN
#define PLANT_CODEGEN "sse2"  ///< the build's code generation: sse2|avx2, +lto (plant_sim/CMakeLists.txt)
#endif

namespace {

std::atomic<bool> g_stop{false};
std::string g_tmp_csv, g_tmp_meta;
void on_signal(int) { g_stop = true; }

/// Buffered CSV writer; numbers as printf("%.17g") (exact: every double round-trips) by the fast
/// integer formatter of csv_format.h: deterministic and ~3x cheaper than std::to_chars.
class CsvWriter {
 public:
  explicit CsvWriter(std::FILE *f) : f_(f), buf_(new char[kCap]) {}
  /// Room for one CSV row of numbers: a pointer to at least kRowRoom writable bytes; pass the end of
  /// what was written to commit_row() (one capacity check per row instead of one per field).
  static constexpr size_t kRowRoom = plant::kRecordColumns * 48;
  char *row_begin() {
    if (n_ + kRowRoom > kCap) flush();
    return buf_.get() + n_;
  }
  void commit_row(char *end) { n_ = static_cast<size_t>(end - buf_.get()); }
  void sep() {
    if (n_ + 1 > kCap) flush();
    buf_[n_++] = ',';
  }
  void str(const char *s) {
    const size_t len = std::strlen(s);
    if (n_ + len + 512 > kCap) flush();
    if (len > kCap - 512) {  // longer than the buffer (not in practice): write through
      ok_ &= std::fwrite(s, 1, len, f_) == len;
      return;
    }
    std::memcpy(buf_.get() + n_, s, len);
    n_ += len;
  }
  /// After a commit_row(): flush when the buffer is nearly full (as eol()).
  void end_row() {
    if (n_ > kCap - 512) flush();
  }
  void eol() {
    if (n_ + 1 > kCap) flush();
    buf_[n_++] = '\n';
    if (n_ > kCap - 512) flush();
  }
  bool flush() {
    const bool ok = ok_ && std::fwrite(buf_.get(), 1, n_, f_) == n_;
    n_ = 0;
    ok_ = ok;  // a failed intermediate flush makes the final one report the error
    return ok;
  }

 private:
  static constexpr size_t kCap = 1 << 20;
  std::FILE *f_;
  std::unique_ptr<char[]> buf_;  ///< one allocation per run
  size_t n_ = 0;
  bool ok_ = true;
};

/// NumPy .npy (format version 1.0) writer for a 1-D structured array of little-endian float64 fields:
/// the header (magic, version, length, the dict with 'descr', 'fortran_order', 'shape') is written with room
/// for the largest row count and patched with the actual count at close(); rows are the doubles' bytes
/// as they are in memory (the host must be little-endian). Needs a seekable regular file.
class NpyWriter {
 public:
  NpyWriter(std::FILE *f, std::vector<std::string> fields) : f_(f), fields_(std::move(fields)), buf_(kCap) {
    const std::string h = header(0);
    ok_ = std::fwrite(h.data(), 1, h.size(), f_) == h.size();
  }
  /// Room for one row: a pointer to fields().size() doubles; then commit_row().
  double *row_begin() {
    if (n_ + fields_.size() > kCap) flush();
    return buf_.data() + n_;
  }
  void commit_row() {
    n_ += fields_.size();
    ++rows_;
  }
  bool flush() {
    const bool ok = ok_ && std::fwrite(buf_.data(), sizeof(double), n_, f_) == n_;
    n_ = 0;
    ok_ = ok;
    return ok;
  }
  /// Flushes the rows and writes the final header (the row count) over the provisional one.
  bool finish() {
    if (!flush()) return false;
    const std::string h = header(rows_);
    ok_ = std::fseek(f_, 0, SEEK_SET) == 0 && std::fwrite(h.data(), 1, h.size(), f_) == h.size() &&
          std::fseek(f_, 0, SEEK_END) == 0;
    return ok_;
  }

 private:
  /// The complete header for `rows` rows; its length does not depend on `rows` (padded for 20 digits), a
  /// multiple of 64 bytes as numpy writes it.
  std::string header(uint64_t rows) const {
    std::string d = "{'descr': [";
    for (size_t i = 0; i < fields_.size(); ++i) d += (i ? ", ('" : "('") + fields_[i] + "', '<f8')";
    d += "], 'fortran_order': False, 'shape': (";
    const std::string n = std::to_string(rows);
    d += n + ",), }" + std::string(20 - n.size(), ' ');
    const size_t total = (10 + d.size() + 1 + 63) / 64 * 64;
    d.append(total - 10 - d.size() - 1, ' ');
    d += '\n';
    const size_t len = d.size();
    std::string h("\x93NUMPY\x01\x00", 8);
    h += static_cast<char>(len & 0xFF);
    h += static_cast<char>(len >> 8);
    return h + d;
  }
  static constexpr size_t kCap = 1 << 17;  ///< doubles (1 MiB)
  std::FILE *f_;
  std::vector<std::string> fields_;
  std::vector<double> buf_;
  size_t n_ = 0;
  uint64_t rows_ = 0;
  bool ok_ = true;
};
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the .npy writer stores the host's doubles as '<f8'");

/// True when `path` ends in ".npy" (the binary output).
bool is_npy(const std::string &path) { return path.size() > 4 && path.compare(path.size() - 4, 4, ".npy") == 0; }

/// The output's name without its ".csv" / ".npy" extension (for the .partial file of a diverged run).
std::string out_stem(const std::string &out) {
  if (out.size() > 4 && (out.compare(out.size() - 4, 4, ".csv") == 0 || is_npy(out))) return out.substr(0, out.size() - 4);
  return out;
}

/// The file a diverged run keeps its rows in: <stem>.partial.csv or <stem>.partial.npy.
std::string partial_name(const std::string &out) { return out_stem(out) + (is_npy(out) ? ".partial.npy" : ".partial.csv"); }

std::string json_escape(const std::string &s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o.push_back('\\');
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    o.push_back(c);
  }
  return o;
}

const char *kExitCodes =
    "Exit status: 0 ok; 2 bad input (one line naming the option, file:line or key and the allowed range;\n"
    "nothing written); 3 divergence (the rows so far in <out stem>.partial.csv + .meta.json); 1 other\n"
    "error (write error, failed controller); 130 interrupted (SIGINT/SIGTERM; nothing written).\n"
    "--out FILE writes FILE and FILE.meta.json through temporary names renamed into place (FILE first);\n"
    "--out - writes the CSV to stdout (no side file). FILE must be a regular file or not exist yet.\n"
    "--out FILE.npy writes a NumPy .npy file (format 1.0) instead of CSV: a 1-D structured array, one\n"
    "little-endian float64 field per CSV column (same names, same doubles bit for bit; numpy.load reads\n"
    "it); a regular file only (its header is completed at the end), never stdout; divergence keeps\n"
    "<out stem>.partial.npy. Any other name writes CSV.";

/// What kind of file system object `path` is, if it exists and is not a regular file ("" otherwise).
std::string not_regular(const std::string &path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return "";
  if (S_ISDIR(st.st_mode)) return "a directory";
  if (S_ISFIFO(st.st_mode)) return "a FIFO";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "a device";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "not a regular file";
}

/// One line when --out cannot name the regular files this run would create or replace ("" if it can).
std::string check_out_path(const std::string &out) {
  if (out.empty()) return "--out '': expected a file name (FILE.csv, FILE.npy) or - for CSV on stdout";
  if (out.back() == '/')
    return "--out '" + out + "': names a directory, expected a file name (FILE.csv, FILE.npy) or -";
  const std::string partial = partial_name(out);
  for (const std::string &p : {out, out + ".meta.json", partial, partial + ".meta.json"}) {
    const std::string what = not_regular(p);
    if (!what.empty())
      return "--out '" + out + "': '" + p + "' is " + what +
             (is_npy(out) ? "; a .npy output must be a regular file (its header is completed at the end); use "
                            "- for CSV on stdout"
                          : "; only regular files are written (use - for stdout)");
  }
  return "";
}

bool write_file(const std::string &path, const std::string &text) {
  std::FILE *f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char **argv) {
  CLI::App app{"roller_plant: 3D vibratory-roller plant with four seat configurations (plant_sim/MODEL.md)"};
  std::string seat_s, controller_s = "float", config_path, road_s, out_path;
  double duration = 0, speed = 0, driver_mass = 0, drum_freq = 0;
  int64_t seed = 0;
  std::vector<std::string> sets;
  bool progress_flag = false;
  app.add_option("--seat", seat_s, "seat configuration: ps, sas, ps_qzss, sas_qzss")->required();
  app.add_option("--controller", controller_s, "damping command source for sas*: float (default), firmware, lcm[:URL], socketcan:IFACE");
  std::string profile_s = "paper";
  app.add_option("--profile", profile_s,
                 "parameter profile: paper (default: plant_sim/config/paper_roller.toml, the paper's values) or "
                 "calibrated (plant_sim/config/calibrated_roller.toml overlaid on it: road reading, enveloping, "
                 "seat end stops, damper lag calibrated to the paper's measured PS+QZSS seat; MODEL.md section K)");
  auto *o_config = app.add_option("--config", config_path,
                                  "TOML file overlaid on the built-in paper_roller.toml (after --profile)");
  auto *o_dur = app.add_option("--duration", duration, "simulated time, s (sim.duration_s)");
  auto *o_seed = app.add_option("--seed", seed, "road seed (sim.seed)");
  auto *o_speed = app.add_option("--speed", speed, "travel speed, m/s (sim.speed_mps)");
  auto *o_mass = app.add_option("--driver-mass", driver_mass, "driver mass m_s, kg (seat.mass_kg)");
  auto *o_road = app.add_option("--road", road_s, "road class A..H or paper (road.class)");
  auto *o_freq = app.add_option("--drum-freq", drum_freq, "exciter frequency, Hz (exciter.freq_Hz)");
  app.add_option("--set", sets, "override any parameter: section.key=value (repeatable)");
  app.add_option("--out", out_path, "output file (1 kHz rows), side file <out>.meta.json: FILE.npy = NumPy .npy (structured array, float64 "
                 "fields named as the CSV columns), any other name CSV; - = CSV on stdout")->required();
  app.footer(kExitCodes);
  app.add_flag("--progress", progress_flag, "progress bar on stderr (default when stderr is a TTY)");
  bool check_only = false;
  app.add_flag("--check", check_only, "validate every option, the configuration and --out, then exit 0 without "
                                      "running, connecting to a bus or writing anything (exit 2 as for a run)");
  bool realtime_flag = false;  // bus controllers only (SIL, controller_bus.cpp)
  std::string inject_s;
  app.add_flag("--realtime", realtime_flag, "bus controllers: pace the plant to the wall clock (1 ms per step)");
  auto *o_inject = app.add_option("--inject", inject_s, "bus controllers: fault injection drop=P,corrupt=P,dup=P,reorder=P,"
                                       "silence=T0:DUR,delay=MS[,from=T0,until=T1,dir=up|down|both]");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp &e) {
    return app.exit(e);
  } catch (const CLI::ParseError &e) {
    std::cerr << "roller_plant: " << e.what() << " (see --help)\n";
    return 2;
  }

  // ---- validate everything before touching the file system
  if (*o_inject && inject_s.empty()) {
    std::cerr << "roller_plant: --inject '': empty spec (expected KEY=VALUE[,KEY=VALUE...], see --help)\n";
    return 2;
  }
  plant::Seat seat;
  if (!plant::parse_seat(seat_s, &seat)) {
    std::cerr << "roller_plant: --seat '" << seat_s << "': allowed ps, sas, ps_qzss, sas_qzss\n";
    return 2;
  }
  if (!plant::controller_name_known(controller_s)) {
    std::string err;
    plant::make_controller(controller_s, {}, &err);
    std::cerr << "roller_plant: --controller: " << err << "\n";
    return 2;
  }
  plant::Params P;
  std::string config_json;
  try {
    plant::ParamLoader loader;
    loader.load_profile(profile_s);
    if (*o_config) loader.load_file(config_path);
    auto num_opt = [&](CLI::Option *o, const char *key, const char *opt) {
      if (*o) loader.set(key, o->as<std::string>(), std::string("option ") + opt);
    };
    num_opt(o_dur, "sim.duration_s", "--duration");
    num_opt(o_seed, "sim.seed", "--seed");
    num_opt(o_speed, "sim.speed_mps", "--speed");
    num_opt(o_mass, "seat.mass_kg", "--driver-mass");
    num_opt(o_road, "road.class", "--road");
    num_opt(o_freq, "exciter.freq_Hz", "--drum-freq");
    for (const auto &kv : sets) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw plant::InputError("--set '" + kv + "': expected section.key=value");
      loader.set(kv.substr(0, eq), kv.substr(eq + 1), "--set " + kv.substr(0, eq));
    }
    P = loader.build();
    config_json = loader.to_json();
    // The CSV has one row per 1 ms control period: a duration between two rows would silently round.
    const double rows_d = P.sim.duration_s * 1000.0;
    if (std::fabs(rows_d - std::round(rows_d)) > 1e-9 * rows_d) {
      std::ostringstream o;
      o.precision(12);
      o << loader.origin_of("sim.duration_s") << ": key 'sim.duration_s' = " << P.sim.duration_s
        << " is not a multiple of the 1 ms output period, allowed [0.001, 36000] s in steps of 0.001 s";
      throw plant::InputError(o.str());
    }
  } catch (const plant::InputError &e) {
    std::cerr << "roller_plant: " << e.what() << "\n";
    return 2;
  }
  const bool to_stdout = out_path == "-";
  if (!to_stdout) {
    const std::string why = check_out_path(out_path);
    if (!why.empty()) {
      std::cerr << "roller_plant: " << why << "\n";
      return 2;
    }
  }
  std::unique_ptr<plant::Controller> ctrl;
  if (plant::seat_is_semi_active(seat)) {
    std::string err;
    plant::ControllerOptions co;
    co.params = &P;
    co.realtime = realtime_flag;
    co.inject = inject_s;
    if ((realtime_flag || !inject_s.empty()) && (controller_s == "float" || controller_s == "firmware")) {
      std::cerr << "roller_plant: --realtime/--inject need a bus controller (lcm[:URL], socketcan:IFACE)\n";
      return 2;
    }
    // --check: a bus controller would connect (and wait for the ECU); its name was validated above
    const bool bus = controller_s != "float" && controller_s != "firmware";
    if (!(check_only && bus)) ctrl = plant::make_controller(controller_s, co, &err);
    if (!ctrl && !(check_only && bus)) {
      std::cerr << "roller_plant: --controller " << controller_s << ": " << err << "\n";
      return 2;
    }
  }
  std::unique_ptr<plant::Simulator> sim;
  try {
    sim = std::make_unique<plant::Simulator>(P, seat);
  } catch (const std::exception &e) {
    std::cerr << "roller_plant: " << e.what() << " (check the parameters)\n";
    return 2;
  }
  if (check_only) return 0;

  // ---- output: temp file beside the target, renamed at the end (stdout: written as it goes)
  const std::string pid = std::to_string(getpid());
  g_tmp_csv = to_stdout ? std::string() : out_path + ".tmp." + pid;
  std::FILE *f = to_stdout ? stdout : std::fopen(g_tmp_csv.c_str(), "wb");
  if (!f) {
    std::cerr << "roller_plant: cannot create output '" << out_path << "' (" << std::strerror(errno) << ")\n";
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const bool npy = !to_stdout && is_npy(out_path);
  CsvWriter w(f);
  std::unique_ptr<NpyWriter> nw;
  if (npy) {
    nw = std::make_unique<NpyWriter>(
        f, std::vector<std::string>(plant::kRecordColumnNames, plant::kRecordColumnNames + plant::kRecordColumns));
  } else {
    w.str(plant::kRecordCsvHeader);
    w.eol();
  }
  const bool show = progress_flag || isatty(2);
  int last_pct = -1;
  const auto t_wall0 = std::chrono::steady_clock::now();
  auto prog = [&](double fr) {
    if (!show) return;
    const int pct = static_cast<int>(fr * 100.0);
    if (pct == last_pct) return;
    last_pct = pct;
    const int bar = pct / 4;
    std::fprintf(stderr, "\r[%.*s%*s] %3d%% %s", bar, "=========================", 25 - bar, "", pct,
                 seat_s.c_str());
    if (fr >= 1.0) std::fputc('\n', stderr);
    std::fflush(stderr);
  };
  plant::RunResult res;
  bool interrupted = false;
  try {
    res = plant::run(
        *sim, ctrl.get(), P.sim.duration_s,
        [&](double t, const plant::Outputs &o) {
          if (g_stop) throw std::runtime_error("interrupted");
          if (npy) {  // the row's doubles as they are
            plant::record_row(t, o, nw->row_begin());
            nw->commit_row();
            return;
          }
          double row[plant::kRecordColumns];
          plant::record_row(t, o, row);
          // each number at most 24 characters (48 bytes of scratch room), then ',' or the line end
          char *p = w.row_begin();
          for (size_t i = 0; i < plant::kRecordColumns; ++i) {
            p = plant::format_g17(p, row[i]);
            *p++ = i + 1 < plant::kRecordColumns ? ',' : '\n';
          }
          w.commit_row(p);
          w.end_row();
        },
        prog);
  } catch (const std::exception &e) {
    interrupted = g_stop;
    if (to_stdout) {
      w.flush();
      std::fflush(stdout);
    } else {
      std::fclose(f);
      std::remove(g_tmp_csv.c_str());
    }
    if (interrupted) {
      std::cerr << (to_stdout ? "\nroller_plant: interrupted; the CSV on stdout is incomplete\n"
                              : "\nroller_plant: interrupted; no output written\n");
      return 130;
    }
    std::cerr << "roller_plant: " << e.what() << "\n";
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall0).count();
  const bool wrote = npy ? nw->finish() : w.flush();
  if ((to_stdout ? std::fflush(f) : std::fclose(f)) != 0 || !wrote) {
    if (!to_stdout) std::remove(g_tmp_csv.c_str());
    std::cerr << "roller_plant: write error on '" << (to_stdout ? std::string("stdout") : out_path) << "'\n";
    return 1;
  }
  if (to_stdout) {
    if (!res.ok) {
      std::cerr << "roller_plant: divergence: " << res.why << "; the CSV on stdout stops there\n";
      return 3;
    }
    return 0;
  }

  // ---- meta side file
  const plant::Equilibrium &eq = sim->equilibrium();
  const auto &st = sim->stats();
  std::ostringstream m;
  m.precision(17);
  m << "{\n  \"tool\": \"roller_plant\",\n  \"version\": \"" << PLANT_VERSION << "\",\n  \"seat\": \"" << seat_s
    << "\",\n  \"profile\": \"" << profile_s
    << "\",\n  \"controller\": \"" << (ctrl ? ctrl->name() : std::string("none")) << "\",\n  \"seed\": " << P.sim.seed
    << ",\n  \"status\": \"" << (res.ok ? "ok" : "diverged") << "\",\n  \"divergence\": \"" << json_escape(res.why)
    << "\",\n  \"rows\": " << res.rows << ",\n  \"sample_rate_hz\": 1000,\n  \"step_s\": " << sim->step_s()
    << ",\n  \"integrator\": \"" << plant::integrator_name(sim->integrator()) << "\""
    << ",\n  \"codegen\": \"" << PLANT_CODEGEN << "\""
    << ",\n  \"wall_s\": " << wall << ",\n  \"config\": " << config_json << ",\n  \"controller_meta\": "
    << (ctrl ? ctrl->meta_json() : std::string("{}")) << ",\n  \"equilibrium\": {\"seat_Z_m\": " << eq.seat_Z_m
    << ", \"cab_mount_defl_m\": [" << eq.cab_mount_defl_m[0] << "," << eq.cab_mount_defl_m[1] << ","
    << eq.cab_mount_defl_m[2] << "," << eq.cab_mount_defl_m[3] << "], \"iso_defl_m\": [" << eq.iso_defl_m[0] << ","
    << eq.iso_defl_m[1] << "], \"drum_soil_F_N\": [" << eq.drum_soil_F_N[0] << "," << eq.drum_soil_F_N[1]
    << "], \"wheel_F_N\": [" << eq.wheel_F_N[0] << "," << eq.wheel_F_N[1] << "], \"wheel_sinkage_m\": ["
    << eq.wheel_sinkage_m[0] << "," << eq.wheel_sinkage_m[1] << "]},\n  \"integration\": {\"steps\": " << st.steps
    << ", \"events\": " << st.events << ", \"branch_events\": " << st.branch_events
    << ", \"event_evals\": " << st.event_evals << ", \"hop_fraction\": "
    << (st.phase_steps ? double(st.hop_steps) / double(st.phase_steps) : 0.0)
    << ", \"min_soil_force_N\": " << st.min_soil_force_N << "},\n  \"end_stops\": {\"enabled\": "
    << (sim->model().end_stops_on() ? "true" : "false") << ", \"impacts\": " << st.stop_impacts
    << ", \"peak_force_N\": " << st.stop_peak_force_N << "}\n}\n";

  std::string final_csv = out_path;
  if (!res.ok) {
    final_csv = partial_name(out_path);
  }
  // Both files complete under temporary names; the CSV goes into place first, so a meta file never
  // describes a CSV that is not there (checked above: both targets are regular files or absent).
  g_tmp_meta = final_csv + ".meta.json.tmp." + pid;
  if (!write_file(g_tmp_meta, m.str()) || std::rename(g_tmp_csv.c_str(), final_csv.c_str()) != 0) {
    std::remove(g_tmp_meta.c_str());
    std::remove(g_tmp_csv.c_str());
    std::cerr << "roller_plant: cannot write '" << final_csv << "' (" << std::strerror(errno) << "); nothing changed\n";
    return 1;
  }
  if (std::rename(g_tmp_meta.c_str(), (final_csv + ".meta.json").c_str()) != 0) {
    std::remove(g_tmp_meta.c_str());
    std::cerr << "roller_plant: wrote '" << final_csv << "' but not its side file '" << final_csv << ".meta.json' ("
              << std::strerror(errno) << ")\n";
    return 1;
  }
  if (!res.ok) {
    std::cerr << "roller_plant: divergence: " << res.why << "; output so far kept in " << final_csv << "\n";
    return 3;
  }
  return 0;
}
