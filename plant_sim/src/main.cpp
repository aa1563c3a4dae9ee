// roller_plant: the vibratory-roller plant CLI (the model: plant_sim/MODEL.md).
//
// roller_plant --seat {ps,sas,ps_qzss,sas_qzss}
//   [--controller {float,firmware,lcm[:URL],socketcan:IFACE}] [--profile {paper,calibrated}] [--config FILE.toml]
//   [--duration S] [--seed N] [--speed MPS] [--driver-mass KG] [--road {A..H,paper}] [--drum-freq HZ]
//   [--floor {iso7096:EM1..EM9,sine:F_HZ:AMP_MPS2,FILE.csv|FILE.npy}]
//   [--set key=value]... --out FILE.csv|FILE.npy|- [--progress] [--check]
//   [--realtime] [--inject drop=P,corrupt=P,dup=P,reorder=P,silence=T0:DUR,delay=MS[,from=T0,until=T1,dir=...]]
// --check validates everything and exits without running; --realtime and --inject apply to the bus
// controllers (lcm, socketcan) only. --floor runs the seat bench (the seat alone on a prescribed floor,
// MODEL.md section B) instead of the coupled roller; --road, --speed and --drum-freq are refused with it.
// Exit: 0 ok, 2 bad input (nothing written), 3 divergence (<out stem>.partial.{csv,npy} kept), 1 other error,
// 130/143/129 stopped by SIGINT/SIGTERM/SIGHUP (nothing written, no temporary file left).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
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
#include "record_writer.h"
#include "run.h"
#include "run_meta.h"
#include "seat_bench.h"

#ifndef PLANT_VERSION
#define PLANT_VERSION "unknown"
#endif
#ifndef PLANT_CODEGEN
#define PLANT_CODEGEN "sse2"  ///< the build's code generation: sse2|avx2, +lto (plant_sim/CMakeLists.txt)
#endif

namespace {

/// The signal that asked the run to stop (SIGINT, SIGTERM, SIGHUP), 0 while none.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "set in a signal handler");
void on_signal(int sig) { g_signal = sig; }

/// SIGINT, SIGTERM and SIGHUP stop the run at the next row: the temporary files are removed and the exit
/// status is 128 + the signal's number (130, 143, 129). No SA_RESTART: a blocked read or write returns.
void catch_stop_signals() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

const char *signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP"; }

/// True when `path` ends in ".npy" (the binary output).
bool is_npy(const std::string &path) { return path.size() > 4 && path.compare(path.size() - 4, 4, ".npy") == 0; }

/// The output's name without its ".csv" / ".npy" extension (for the .partial file of a diverged run).
std::string out_stem(const std::string &out) {
  if (out.size() > 4 && (out.compare(out.size() - 4, 4, ".csv") == 0 || is_npy(out))) return out.substr(0, out.size() - 4);
  return out;
}

/// The file a diverged run keeps its rows in: <stem>.partial.csv or <stem>.partial.npy.
std::string partial_name(const std::string &out) { return out_stem(out) + (is_npy(out) ? ".partial.npy" : ".partial.csv"); }

const char *kExitCodes =
    "Exit status: 0 ok; 2 bad input (one line naming the option, file:line or key and the allowed range;\n"
    "nothing written); 3 divergence (the rows so far in <out stem>.partial.csv + .meta.json); 1 other\n"
    "error (write error, failed controller); 130/143/129 stopped by SIGINT/SIGTERM/SIGHUP (nothing written,\n"
    "no temporary file left; with --out - the CSV on stdout is incomplete).\n"
    "--out FILE writes FILE and FILE.meta.json through temporary names renamed into place (FILE first);\n"
    "--out - writes the CSV to stdout (no side file). FILE must be a regular file or not exist yet; a\n"
    "symbolic link is followed to a regular file (the temporary file and the rename happen beside the link's\n"
    "target, the link stays) and refused when it leads to anything else (a device, FIFO, folder, or a\n"
    "process's descriptor such as /dev/stdout or /proc/self/fd/N) or into /dev (but /dev/shm): nothing\n"
    "written. Temporary files are new regular files <target>.tmp.<pid>. A name FILE.csv may have\n"
    "up to NAME_MAX - 18 bytes (237 on most file systems), so that <stem>.partial.csv.meta.json fits.\n"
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

/// The folder part of `path` ("." for a bare name).
std::string dir_of(const std::string &path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

/// The name part of `path`.
std::string base_of(const std::string &path) { return path.substr(path.rfind('/') + 1); }

/// Where writing `path` lands: the end of its chain of symbolic links (`path` itself when it is no link).
/// `why` is set when the chain runs through /proc (a process's file descriptor: /dev/stdout, /dev/fd/N,
/// /proc/self/fd/N, whose target is not a file that can be replaced) or does not end.
struct Target {
  std::string path, why;
};
Target resolve_links(const std::string &path) {
  std::string p = path;
  for (int hop = 0; hop < 40; ++hop) {
    char dir[PATH_MAX];
    const std::string in = realpath(dir_of(p).c_str(), dir) ? dir : "";
    if (in == "/proc" || in.rfind("/proc/", 0) == 0) return {p, "a process's file descriptor (/proc)"};
    struct stat st;
    if (lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) {
      if ((in == "/dev" || in.rfind("/dev/", 0) == 0) && in != "/dev/shm" && in.rfind("/dev/shm/", 0) != 0)
        return {p, "in /dev, the devices' folder (no record is written there; /dev/shm is)"};
      return {p, ""};
    }
    std::string to(PATH_MAX, '\0');
    const ssize_t n = readlink(p.c_str(), to.data(), to.size());
    if (n <= 0) return {p, "an unreadable symbolic link"};
    to.resize(static_cast<size_t>(n));
    p = to[0] == '/' ? to : dir_of(p) + "/" + to;
  }
  return {p, "a chain of more than 40 symbolic links"};
}

/// The longest file name in the folder of `path` (NAME_MAX; 255 when the folder does not say).
size_t name_max(const std::string &path) {
  const long n = pathconf(dir_of(path).c_str(), _PC_NAME_MAX);
  return n > 0 ? static_cast<size_t>(n) : 255;
}

/// A temporary name beside `target`, unique to this process: <target>.tmp.<pid>, its name part cut short
/// when it would pass NAME_MAX (so every name the side files allow can be written).
std::string temp_beside(const std::string &target) {
  const std::string suffix = ".tmp." + std::to_string(getpid());
  const std::string base = base_of(target);
  const size_t room = name_max(target) - suffix.size();
  const std::string dir = target.substr(0, target.size() - base.size());
  return dir + (base.size() > room ? base.substr(0, room) : base) + suffix;
}

/// One line when writing `p` (one of the files of --out `out`) would not land on a regular file ("" if it can).
std::string check_target(const std::string &out, const std::string &p) {
  const Target t = resolve_links(p);
  const std::string via = t.path == p ? "" : " (a symbolic link to '" + t.path + "')";
  // a /proc descriptor by that name (stat would see what it points to), else the object's kind, else the folder
  std::string what = t.why.rfind("a process", 0) == 0 ? t.why : not_regular(t.path);
  if (what.empty()) what = t.why;
  if (what.empty()) return "";
  return "--out '" + plant::clip(out, PATH_MAX) + "': '" + plant::clip(p, PATH_MAX) + "'" + via + " is " + what +
         (is_npy(out) ? "; a .npy output must be a regular file (its header is completed at the end); use "
                        "- for CSV on stdout"
                      : "; only regular files are written, links followed to regular files only (use - for "
                        "stdout)");
}

/// One line when --out cannot name the regular files this run would create or replace ("" if it can).
std::string check_out_path(const std::string &out) {
  if (out.empty()) return "--out '': expected a file name (FILE.csv, FILE.npy) or - for CSV on stdout";
  if (out.back() == '/')
    return "--out '" + plant::clip(out, PATH_MAX) + "': names a directory, expected a file name (FILE.csv, FILE.npy) or -";
  const std::string partial = partial_name(out);
  const std::string files[] = {out, out + ".meta.json", partial, partial + ".meta.json"};
  const std::string &longest = files[3].size() > files[1].size() ? files[3] : files[1];
  const size_t limit = name_max(out), len = base_of(longest).size(), own = base_of(out).size();
  if (len > limit)
    return "--out '" + plant::clip(out, 80) + "': a name of " + std::to_string(own) + " bytes is too long: its side " +
           "file '…" + base_of(longest).substr(base_of(out_stem(out)).size()) + "' would have " + std::to_string(len) +
           " bytes, over the file system's limit of " + std::to_string(limit) + " (NAME_MAX); allowed names up to " +
           std::to_string(limit - (len - own)) + " bytes";
  for (const std::string &p : files)
    if (const std::string why = check_target(out, p); !why.empty()) return why;
  return "";
}

/// Creates the temporary file `path` as a new regular file (never through a link or onto a FIFO left there);
/// a regular file of that name (left by a dead process of the same pid) is replaced. nullptr (errno) on failure.
std::FILE *create_temp(const std::string &path) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return fdopen(fd, "wb");
    struct stat st;
    if (errno != EEXIST || lstat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || unlink(path.c_str()) != 0)
      return nullptr;
  }
  return nullptr;
}

bool write_file(const std::string &path, const std::string &text) {
  std::FILE *f = create_temp(path);
  if (!f) return false;
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  return std::fclose(f) == 0 && ok;
}


/// The command line: the values and the options whose presence matters.
struct Cli {
  std::string seat_s, controller_s = "float", profile_s = "paper", config_path, road_s, out_path, inject_s, floor_s;
  double duration = 0, speed = 0, driver_mass = 0, drum_freq = 0;
  int64_t seed = 0;
  std::vector<std::string> sets;
  bool progress = false, check_only = false, realtime = false;
  CLI::Option *o_config = nullptr, *o_dur = nullptr, *o_seed = nullptr, *o_speed = nullptr, *o_mass = nullptr,
              *o_road = nullptr, *o_freq = nullptr, *o_inject = nullptr, *o_floor = nullptr;
};

/// Declares every option of roller_plant on `app`, bound to `c`.
void add_options(CLI::App &app, Cli &c) {
  app.add_option("--seat", c.seat_s, "seat configuration: ps, sas, ps_qzss, sas_qzss")->required();
  app.add_option("--controller", c.controller_s, "damping command source for sas*: float (default), firmware, lcm[:URL], socketcan:IFACE");
  app.add_option("--profile", c.profile_s,
                 "parameter profile: paper (default: plant_sim/config/paper_roller.toml, the paper's values) or "
                 "calibrated (plant_sim/config/calibrated_roller.toml overlaid on it: road reading, enveloping, "
                 "seat end stops, damper lag calibrated to the paper's measured PS+QZSS seat; MODEL.md section K)");
  c.o_config = app.add_option("--config", c.config_path,
                              "TOML file overlaid on the built-in paper_roller.toml (after --profile); read as a stream, "
                              "so a pipe, FIFO, /dev/stdin or <(...) works (at most 64 MiB)");
  c.o_dur = app.add_option("--duration", c.duration, "simulated time, s (sim.duration_s)");
  c.o_seed = app.add_option("--seed", c.seed, "road seed (sim.seed)");
  c.o_speed = app.add_option("--speed", c.speed, "travel speed, m/s (sim.speed_mps)");
  c.o_mass = app.add_option("--driver-mass", c.driver_mass, "driver mass m_s, kg (seat.mass_kg)");
  c.o_road = app.add_option("--road", c.road_s, "road class A..H or paper (road.class)");
  c.o_freq = app.add_option("--drum-freq", c.drum_freq, "exciter frequency, Hz (exciter.freq_Hz)");
  c.o_floor = app.add_option("--floor", c.floor_s,
                             "seat bench: the seat alone on a prescribed vertical floor acceleration (MODEL.md section "
                             "B): iso7096:EM1..EM9 (ISO 7096 input spectral class, seeded by --seed, over --duration "
                             "<= 3600 s), sine:F_HZ:AMP_MPS2 (0 < F < 500 Hz, peak AMP >= 0), or a CSV/.npy file with "
                             "t_s and floor_acc_mps2 (or a plant record's cab_floor_acc_mps2) on a 1 ms grid, read as "
                             "a stream (--duration defaults to its length). Not with --road, --speed, --drum-freq");
  app.add_option("--set", c.sets, "override any parameter: section.key=value (repeatable)");
  app.add_option("--out", c.out_path, "output file (1 kHz rows), side file <out>.meta.json: FILE.npy = NumPy .npy (structured array, float64 "
                 "fields named as the CSV columns), any other name CSV; - = CSV on stdout")->required();
  app.footer(kExitCodes);
  app.add_flag("--progress", c.progress, "progress bar on stderr (default when stderr is a TTY)");
  app.add_flag("--check", c.check_only, "validate every option, the configuration and --out, then exit 0 without "
                                        "running, connecting to a bus or writing anything (exit 2 as for a run)");
  // bus controllers only (SIL, controller_bus.cpp)
  app.add_flag("--realtime", c.realtime, "bus controllers: pace the plant to the wall clock (1 ms per step)");
  c.o_inject = app.add_option("--inject", c.inject_s, "bus controllers: fault injection drop=P,corrupt=P,dup=P,reorder=P,"
                                                      "silence=T0:DUR,delay=MS[,from=T0,until=T1,dir=up|down|both]");
}

/// The parameters: the profile, --config, the named options, the --set overrides (later wins), range-checked.
/// Throws plant::InputError (one line naming the option, file:line or key and the allowed range).
plant::Params load_params(const Cli &c, std::string *config_json, double floor_file_s = -1.0) {
  plant::ParamLoader loader;
  loader.load_profile(c.profile_s);
  if (*c.o_config) loader.load_file(c.config_path);
  auto num_opt = [&](CLI::Option *o, const char *key, const char *opt) {
    if (*o) loader.set(key, o->as<std::string>(), std::string("option ") + opt);
  };
  num_opt(c.o_dur, "sim.duration_s", "--duration");
  num_opt(c.o_seed, "sim.seed", "--seed");
  num_opt(c.o_speed, "sim.speed_mps", "--speed");
  num_opt(c.o_mass, "seat.mass_kg", "--driver-mass");
  num_opt(c.o_road, "road.class", "--road");
  num_opt(c.o_freq, "exciter.freq_Hz", "--drum-freq");
  for (const auto &kv : c.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw plant::InputError("--set '" + plant::clip(kv) + "': expected section.key=value");
    loader.set(kv.substr(0, eq), kv.substr(eq + 1), "--set " + plant::clip(kv.substr(0, eq)));
  }
  // a floor file: the run lasts the file's length unless a duration is given (option, --set, --config)
  if (floor_file_s >= 0.0 && loader.origin_of("sim.duration_s").find("built-in") != std::string::npos)
    loader.set("sim.duration_s", plant::number_text(floor_file_s), "--floor (the file's length)");
  plant::Params P = loader.build();
  *config_json = loader.to_json();
  if (floor_file_s >= 0.0 && P.sim.duration_s > floor_file_s + 1e-9)
    throw plant::InputError(loader.origin_of("sim.duration_s") + ": sim.duration_s = " +
                            plant::number_text(P.sim.duration_s) + " s is longer than the --floor file ('" +
                            plant::clip(c.floor_s) + "', " + plant::number_text(floor_file_s) + " s), allowed <= " +
                            plant::number_text(floor_file_s) + " s");
  // The CSV has one row per 1 ms control period: a duration between two rows would silently round.
  const double rows_d = P.sim.duration_s * 1000.0;
  if (std::fabs(rows_d - std::round(rows_d)) > 1e-9 * rows_d) {
    std::ostringstream o;
    o << loader.origin_of("sim.duration_s") << ": key 'sim.duration_s' = " << plant::number_text(P.sim.duration_s)
      << " is not a multiple of the 1 ms output period, allowed [0.001, 36000] s in steps of 0.001 s";
    throw plant::InputError(o.str());
  }
  return P;
}

/// Everything a run needs, validated.
struct Setup {
  plant::Seat seat;
  plant::Params P;
  std::string config_json;
  std::unique_ptr<plant::Controller> ctrl;  ///< none: passive seat (or --check with a bus controller)
  std::unique_ptr<plant::Simulator> sim;   ///< the coupled roller, or
  std::unique_ptr<plant::SeatBench> bench;  ///< the seat bench (--floor)
};

/// `text` with each word (a run without spaces) longer than 60 bytes cut (plant::clip): for the parser's
/// messages, which quote the offending argument whole.
std::string clip_words(const std::string &text) {
  std::string r, word;
  std::istringstream in(text);
  while (in >> word) r += (r.empty() ? "" : " ") + plant::clip(word);
  return r;
}

/// One line on stderr, exit status 2 (bad input); control characters in it escaped (plant::clip).
int bad_input(const std::string &line) {
  std::cerr << "roller_plant: " << plant::clip(line, std::string::npos) << "\n";
  return 2;
}

/// The controller of a semi-active seat (--check: a bus controller would connect and wait for the ECU;
/// its name is validated). Returns 0 or the exit status.
int make_run_controller(const Cli &c, Setup *s) {
  if (!plant::seat_is_semi_active(s->seat)) return 0;
  const bool bus = c.controller_s != "float" && c.controller_s != "firmware";
  if ((c.realtime || !c.inject_s.empty()) && !bus)
    return bad_input("--realtime/--inject need a bus controller (lcm[:URL], socketcan:IFACE)");
  if (c.check_only && bus) return 0;
  plant::ControllerOptions co;
  co.params = &s->P;
  co.realtime = c.realtime;
  co.inject = c.inject_s;
  std::string err;
  s->ctrl = plant::make_controller(c.controller_s, co, &err);
  if (!s->ctrl) return bad_input("--controller " + plant::clip(c.controller_s) + ": " + plant::clip(err, 200));
  return 0;
}

/// Validates every option, the configuration and --out before touching the file system, then builds the
/// controller and the simulator. Returns 0 or the exit status (2, the message printed).
int validate(const Cli &c, Setup *s) {
  if (*c.o_inject && c.inject_s.empty())
    return bad_input("--inject '': empty spec (expected KEY=VALUE[,KEY=VALUE...], see --help)");
  if (!plant::parse_seat(c.seat_s, &s->seat))
    return bad_input("--seat '" + plant::clip(c.seat_s) + "': allowed ps, sas, ps_qzss, sas_qzss");
  if (!plant::controller_name_known(c.controller_s)) {
    std::string err;
    plant::make_controller(c.controller_s, {}, &err);
    return bad_input("--controller: " + plant::clip(err, 200));
  }
  std::shared_ptr<plant::FloorSource> floor;
  try {
    if (*c.o_floor) {
      if (*c.o_road || *c.o_speed || *c.o_freq)
        return bad_input(std::string(*c.o_road ? "--road" : *c.o_speed ? "--speed" : "--drum-freq") +
                         " with --floor: the seat bench has no road, travel or drum (its floor is prescribed); allowed "
                         "without --road, --speed, --drum-freq");
      const plant::FloorSpec spec = plant::parse_floor_spec(c.floor_s);
      if (spec.kind == plant::FloorSpec::Kind::File) floor = std::make_shared<plant::FloorSource>(spec, 0.0, 0);
      s->P = load_params(c, &s->config_json, floor ? floor->max_duration_s() : -1.0);
      if (!floor) floor = std::make_shared<plant::FloorSource>(spec, s->P.sim.duration_s, s->P.sim.seed);
    } else {
      s->P = load_params(c, &s->config_json);
    }
  } catch (const plant::InputError &e) {
    return bad_input(e.what());
  }
  if (c.out_path != "-") {
    const std::string why = check_out_path(c.out_path);
    if (!why.empty()) return bad_input(why);
  }
  if (const int rc = make_run_controller(c, s)) return rc;
  try {
    if (floor)
      s->bench = std::make_unique<plant::SeatBench>(s->P, s->seat, floor);
    else
      s->sim = std::make_unique<plant::Simulator>(s->P, s->seat);
  } catch (const std::exception &e) {
    return bad_input(std::string(e.what()) + " (check the parameters)");
  }
  return 0;
}

/// The record being written: CSV (to a file or stdout) or .npy, through a temporary file beside the target.
struct Output {
  bool to_stdout = false, npy = false;
  std::string tmp_path;  ///< the temporary name (files only)
  std::FILE *f = nullptr;
  std::unique_ptr<plant::CsvWriter> csv;
  std::unique_ptr<plant::NpyWriter> npy_w;

  /// Opens the output and writes the CSV header; false (errno set) when it cannot be created.
  bool open(const std::string &out_path) {
    to_stdout = out_path == "-";
    npy = !to_stdout && is_npy(out_path);
    tmp_path = to_stdout ? std::string() : temp_beside(resolve_links(out_path).path);
    f = to_stdout ? stdout : create_temp(tmp_path);
    if (!f) return false;
    csv = std::make_unique<plant::CsvWriter>(f);
    if (npy) {
      npy_w = std::make_unique<plant::NpyWriter>(
          f, std::vector<std::string>(plant::kRecordColumnNames, plant::kRecordColumnNames + plant::kRecordColumns));
    } else {
      csv->str(plant::kRecordCsvHeader);
      csv->eol();
    }
    return true;
  }
  /// One record row: the .npy row's doubles as they are, or the CSV's numbers, each at most 24 characters
  /// (48 bytes of scratch room), then ',' or the line end.
  void row(double t, const plant::Outputs &o) {
    if (npy) {
      npy_w->put_record_row(t, o);
      return;
    }
    csv_row(t, o);
  }
  /// The CSV row (out of line: its formatter's frame is not set up for the .npy rows).
  [[gnu::noinline]] void csv_row(double t, const plant::Outputs &o) {
    double r[plant::kRecordColumns];
    plant::record_row(t, o, r);
    char *p = csv->row_begin();
    for (size_t i = 0; i < plant::kRecordColumns; ++i) {
      p = plant::format_g17(p, r[i]);
      *p++ = i + 1 < plant::kRecordColumns ? ',' : '\n';
    }
    csv->commit_row(p);
    csv->end_row();
  }
  /// Flushes and closes (stdout: flushes); false on a write error (the temporary file removed).
  bool close() {
    const bool wrote = npy ? npy_w->finish() : csv->flush();
    if ((to_stdout ? std::fflush(f) : std::fclose(f)) != 0 || !wrote) {
      if (!to_stdout) std::remove(tmp_path.c_str());
      return false;
    }
    return true;
  }
  /// After an exception in the run: what was written to stdout flushed, a temporary file removed.
  void abandon() {
    if (to_stdout) {
      csv->flush();
      std::fflush(stdout);
    } else {
      std::fclose(f);
      std::remove(tmp_path.c_str());
    }
  }
};

/// The progress bar on stderr (when asked for or stderr is a TTY), redrawn at each whole percent.
struct Progress {
  bool show;
  std::string label;
  int last_pct = -1;
  void operator()(double fr) {
    if (!show) return;
    const int pct = static_cast<int>(fr * 100.0);
    if (pct == last_pct) return;
    last_pct = pct;
    const int bar = pct / 4;
    std::fprintf(stderr, "\r[%.*s%*s] %3d%% %s", bar, "=========================", 25 - bar, "", pct, label.c_str());
    if (fr >= 1.0) std::fputc('\n', stderr);
    std::fflush(stderr);
  }
};

/// The one line of a run stopped by signal `sig` (after the progress bar's line if one was drawn); returns the
/// exit status, 128 + sig.
int stopped(int sig, const Output &out, bool bar_drawn) {
  std::cerr << (bar_drawn ? "\n" : "") << "roller_plant: stopped by " << signal_name(sig)
            << (out.to_stdout ? "; the CSV on stdout is incomplete\n" : "; no output written\n");
  return 128 + sig;
}

/// Runs the simulation into `out`. Returns -1 when the run ended (ok or diverged, *res), else the exit status
/// (128 + the signal's number when stopped by a signal, 1 a failed controller), the message printed and the
/// output abandoned.
int run_into(const Cli &c, Setup &s, Output &out, plant::RunResult *res) {
  Progress prog{c.progress || isatty(2), c.seat_s};
  try {
    const auto row = [&](double t, const plant::Outputs &o) {
      if (g_signal) throw std::runtime_error("interrupted");
      out.row(t, o);
    };
    const auto bar = [&](double fr) { prog(fr); };
    *res = s.bench ? plant::run_with(*s.bench, s.ctrl.get(), s.P.sim.duration_s, row, bar)
                   : plant::run_with(*s.sim, s.ctrl.get(), s.P.sim.duration_s, row, bar);
  } catch (const std::exception &e) {
    const int sig = g_signal;
    out.abandon();
    if (sig) return stopped(sig, out, prog.last_pct >= 0);
    std::cerr << "roller_plant: " << e.what() << "\n";
    return 1;
  }
  return -1;
}

/// Moves the record into place (a diverged run's to <stem>.partial.*), then its meta file: both complete
/// under temporary names, the record first, so a meta file never describes a record that is not there
/// (checked before the run: both targets are regular files or absent). Returns the exit status.
int commit_files(const std::string &out_path, const Output &out, const plant::RunResult &res,
                 const std::string &meta) {
  const std::string final_path = res.ok ? out_path : partial_name(out_path);
  // links to regular files followed (checked before the run): each file renamed onto its link's target
  const std::string final_target = resolve_links(final_path).path;
  const std::string meta_target = resolve_links(final_path + ".meta.json").path;
  const std::string tmp_meta = temp_beside(meta_target);
  if (!write_file(tmp_meta, meta) || std::rename(out.tmp_path.c_str(), final_target.c_str()) != 0) {
    std::remove(tmp_meta.c_str());
    std::remove(out.tmp_path.c_str());
    std::cerr << "roller_plant: cannot write '" << final_path << "' (" << std::strerror(errno) << "); nothing changed\n";
    return 1;
  }
  if (std::rename(tmp_meta.c_str(), meta_target.c_str()) != 0) {
    std::remove(tmp_meta.c_str());
    std::cerr << "roller_plant: wrote '" << final_path << "' but not its side file '" << final_path << ".meta.json' ("
              << std::strerror(errno) << ")\n";
    return 1;
  }
  if (!res.ok) {
    std::cerr << "roller_plant: divergence: " << res.why << "; output so far kept in " << final_path << "\n";
    return 3;
  }
  return 0;
}

/// Runs the validated set-up and writes the record and its meta file. Returns the exit status.
int run_and_write(const Cli &c, Setup &s) {
  Output out;
  catch_stop_signals();  // before the temporary file exists
  if (!out.open(c.out_path)) {
    std::cerr << "roller_plant: cannot create output '" << c.out_path << "' (" << std::strerror(errno) << ")\n";
    return 2;
  }
  const auto t_wall0 = std::chrono::steady_clock::now();
  plant::RunResult res;
  if (const int rc = run_into(c, s, out, &res); rc >= 0) return rc;
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall0).count();
  if (!out.close()) {
    if (g_signal) return stopped(g_signal, out, false);
    std::cerr << "roller_plant: write error on '" << (out.to_stdout ? std::string("stdout") : c.out_path) << "'\n";
    return 1;
  }
  if (g_signal && !out.to_stdout) {  // after the last row, before anything is renamed into place
    std::remove(out.tmp_path.c_str());
    return stopped(g_signal, out, false);
  }
  if (out.to_stdout) {
    if (res.ok) return 0;
    std::cerr << "roller_plant: divergence: " << res.why << "; the CSV on stdout stops there\n";
    return 3;
  }
  const plant::RunIdentity id{PLANT_VERSION, PLANT_CODEGEN, c.seat_s, c.profile_s,
                              s.ctrl ? s.ctrl->name() : std::string("none")};
  const std::string ctrl_meta = s.ctrl ? s.ctrl->meta_json() : std::string("{}");
  const std::string meta = s.bench ? plant::bench_meta_json(id, s.P.sim.seed, res, wall_s, s.config_json, ctrl_meta, *s.bench)
                                   : plant::run_meta_json(id, s.P.sim.seed, res, wall_s, s.config_json, ctrl_meta, *s.sim);
  return commit_files(c.out_path, out, res, meta);
}

}  // namespace

int main(int argc, char **argv) {
  CLI::App app{"roller_plant: 3D vibratory-roller plant with four seat configurations (plant_sim/MODEL.md)"};
  Cli c;
  add_options(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp &e) {
    return app.exit(e);
  } catch (const CLI::ParseError &e) {
    std::cerr << "roller_plant: " << clip_words(e.what()) << " (see --help)\n";
    return 2;
  }
  Setup s;
  if (const int rc = validate(c, &s)) return rc;
  if (c.check_only) return 0;
  return run_and_write(c, s);
}
