// The plant's controller interface: where the semi-active damping command comes from.
//
// Contract (the bus controllers behind it: plant_sim/src/controller_bus.cpp):
//  * The plant calls `step()` exactly once per 1 ms control instant k (t_k = k * 1 ms, k = 0, 1, ...), in
//    order, with the TRUE seat deflection and rate at t_k (`SensorSample`). A controller that models a
//    real sensor must quantise it itself; `make_sensor_frame()` builds the exact SEAT_SENSOR frame the
//    in-process firmware mode uses, so every transport sends bit-identical frames.
//  * `step()` returns the damping command C_semi in N s/m; the plant applies it (through the actuator
//    model, actuator.tau_s) over [t_k, t_k+1). It must not block forever: a bus controller waits a bounded
//    time and applies its documented policy (e.g. hold the last command) on a miss.
//  * `finish()` is called once after the last step (flush, shut down); `meta_json()` returns a JSON object
//    (text) recorded in the run's meta file (spec hash, counters, misses ...).
//  * Deterministic controllers give bit-identical outputs for the same inputs.
//
// Controllers are created by name with `make_controller()`: "float", "firmware",
// "lcm[:URL]", "socketcan:IFACE" (through `plant_make_bus_controller()`, see below).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "params.h"

extern "C" {
#include "seat_protocol.h"
}

namespace plant {

struct Outputs;  // model.h

/// What the seat-height sensor would measure at a control instant (true, unquantised values).
struct SensorSample {
  int64_t k;              ///< control index (t = k * 1 ms)
  double t_s;             ///< time, s
  double seat_defl_m;     ///< seat deflection about the static design position, m (positive = extension)
  double seat_rate_mps;   ///< its time derivative, m/s (only the idealised controller may use it)
};

/// Quantises the deflection to the SEAT_SENSOR LSB (1 um, round half away from zero, saturated to
/// +-200 000 um) and builds the E2E-protected frame: SampleSeq = k mod 65536, AliveCounter = k mod 15.
void make_sensor_frame(const SensorSample &s, seat_can_frame_t *frame);

class Controller {
 public:
  virtual ~Controller() = default;
  /// Short name for the meta file ("float", "firmware", ...).
  virtual std::string name() const = 0;
  /// One control instant; returns C_semi in N s/m. Throws std::runtime_error on a fatal transport error.
  virtual double step(const SensorSample &s) = 0;
  /// Called once after the last step.
  virtual void finish() {}
  /// JSON object text for the meta file.
  virtual std::string meta_json() const { return "{}"; }
  /// Called after each step with that instant's outputs (the CSV row) when wants_outputs(); bus controllers
  /// publish them (LCM channel SEAT_PLANT_STATE) for logging. Default: nothing.
  virtual void on_outputs(double /*t_s*/, const Outputs & /*o*/) {}
  /// Whether on_outputs() does anything (asked once per run, before the first step). Default: false.
  virtual bool wants_outputs() const { return false; }
};

/// Options shared by the controllers.
struct ControllerOptions {
  const Params *params = nullptr;  ///< the run's parameters (fuzzy overrides for "float")
  bool realtime = false;           ///< bus controllers: pace the plant to the wall clock (--realtime)
  std::string inject;              ///< bus controllers: fault-injection spec (--inject), "" = none
};

/// Creates a controller from its CLI name. Returns nullptr and sets *err for an unknown name or bad spec.
std::unique_ptr<Controller> make_controller(const std::string &name, const ControllerOptions &opt,
                                            std::string *err);

/// True when the controller name is known to this build (used to validate the CLI before any output).
bool controller_name_known(const std::string &name);

}  // namespace plant

// The bus controllers (plant_sim/src/controller_bus.cpp). Returns nullptr when `name` is not one of theirs
// (then *err is left empty) or on error (then *err says why).
std::unique_ptr<plant::Controller> plant_make_bus_controller(const std::string &name,
                                                             const plant::ControllerOptions &opt,
                                                             std::string *err);
/// True for names the bus controllers accept (e.g. "lcm", "lcm:udpm://...", "socketcan:vcan0").
bool plant_bus_controller_name_known(const std::string &name);
