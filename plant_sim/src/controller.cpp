// The "float" (paper's idealised fuzzy, fuzzy_ref) and "firmware" (seat_ecu_app in-process) controllers.
#include "controller.h"

#include <cmath>
#include <cstring>
#include <sstream>

extern "C" {
#include "fuzzy_ref.h"
#include "fuzzy_tables.h"
#include "seat_ecu.h"
}

namespace plant {

void make_sensor_frame(const SensorSample &s, seat_can_frame_t *frame) {
  // Saturated first (NaN -> the maximum), then rounded half away from zero without a libm call: the same
  // integer as saturating std::round(um) (the limits are integers, so rounding and saturation commute).
  double um = s.seat_defl_m * 1e6;
  if (!(um <= SEAT_DEFLECTION_MAX_UM)) um = SEAT_DEFLECTION_MAX_UM;  // also catches NaN
  if (um < SEAT_DEFLECTION_MIN_UM) um = SEAT_DEFLECTION_MIN_UM;
  int32_t q_um = static_cast<int32_t>(um);  // toward zero; |um| <= 2e5
  const double frac = um - q_um;            // exact (|um| < 2^52)
  if (frac >= 0.5) ++q_um;
  else if (frac <= -0.5) --q_um;
  const uint16_t seq = static_cast<uint16_t>(static_cast<uint64_t>(s.k) & 0xFFFFu);
  const uint8_t alive = static_cast<uint8_t>(static_cast<uint64_t>(s.k) % SEAT_E2E_COUNTER_MODULUS);
  seat_sensor_frame_build(frame, q_um, seq, alive);
}

namespace {

/// The paper's idealised controller: exact double-precision fuzzy of the true e and ec, sampled at 1 kHz.
class FloatController : public Controller {
 public:
  explicit FloatController(const fuzzy_ref_spec_t &spec) : spec_(spec) {}
  std::string name() const override { return "float"; }
  double step(const SensorSample &s) override { return fuzzy_ref_eval(&spec_, s.seat_defl_m, s.seat_rate_mps); }
  std::string meta_json() const override {
    std::ostringstream o;
    o << "{\"rules\": [";
    for (int r = 0; r < 25; ++r) o << (r ? "," : "") << int(spec_.rule[r / 5][r % 5]);
    o << "], \"out_centres_Nspm\": [";
    for (int i = 0; i < 5; ++i) o << (i ? "," : "") << spec_.out_centres_Nspm[i];
    o << "]}";
    return o.str();
  }

 private:
  fuzzy_ref_spec_t spec_;
};

/// The ECU application linked in-process: it receives the quantised SEAT_SENSOR frame, ticks once, and its
/// SEAT_DAMPER_CMD frame is decoded (E2E-checked) exactly as a bus plant would.
class FirmwareController : public Controller {
 public:
  FirmwareController() {
    seat_ecu_hal_t hal{};
    hal.now_us = nullptr;  // lockstep: no clock (the application counts ticks)
    hal.send_frame = &FirmwareController::send_frame;
    hal.damper_set = &FirmwareController::damper_set;
    hal.watchdog_kick = nullptr;
    hal.user = this;
    if (seat_ecu_init(&ecu_, &hal, nullptr) != 0) throw std::runtime_error("seat_ecu_init failed");
    seat_e2e_rx_init(&cmd_rx_, 1);
  }
  std::string name() const override { return "firmware"; }
  double step(const SensorSample &s) override {
    seat_can_frame_t f;
    make_sensor_frame(s, &f);
    have_cmd_ = false;
    seat_ecu_on_frame(&ecu_, &f);
    seat_ecu_tick(&ecu_);
    if (have_cmd_) {
      seat_damper_cmd_msg_t m;
      const seat_e2e_status_t st = seat_damper_cmd_frame_decode(&cmd_rx_, &cmd_, &m);
      if (seat_e2e_accepted(st)) {
        c_q4_ = m.c_semi_q4;
        if (m.answered_seq != static_cast<uint16_t>(s.k & 0xFFFF)) ++seq_mismatch_;
      } else {
        ++cmd_rejected_;
      }
    } else {
      ++cmd_missing_;  // hold the last command
    }
    return c_q4_ / 16.0;
  }
  std::string meta_json() const override {
    const seat_ecu_counters_t *c = seat_ecu_get_counters(&ecu_);
    std::ostringstream o;
    o << "{\"spec_hash16\": " << unsigned(FUZZY_SPEC_HASH16) << ", \"final_mode\": " << int(seat_ecu_mode(&ecu_))
      << ", \"ticks\": " << c->ticks << ", \"rx_sensor_ok\": " << c->rx_sensor_ok
      << ", \"crc_errors\": " << c->crc_errors << ", \"counter_errors\": " << c->counter_errors
      << ", \"sensor_timeouts\": " << c->sensor_timeouts << ", \"implausible_samples\": " << c->implausible_samples
      << ", \"cmd_missing\": " << cmd_missing_ << ", \"cmd_rejected\": " << cmd_rejected_
      << ", \"answered_seq_mismatch\": " << seq_mismatch_ << "}";
    return o.str();
  }

 private:
  seat_ecu_t ecu_;
  seat_e2e_rx_t cmd_rx_;
  seat_can_frame_t cmd_{};
  bool have_cmd_ = false;
  uint16_t c_q4_ = 0;
  uint64_t cmd_missing_ = 0, cmd_rejected_ = 0, seq_mismatch_ = 0;

  static bool send_frame(void *user, const seat_can_frame_t *f) {
    auto *self = static_cast<FirmwareController *>(user);
    if (f->id == SEAT_CAN_ID_DAMPER_CMD) {
      self->cmd_ = *f;
      self->have_cmd_ = true;
    }
    return true;
  }
  static void damper_set(void *, uint16_t) {}  // the command is taken from the frame, as on the bus
};

}  // namespace

bool controller_name_known(const std::string &name) {
  if (name == "float") return true;
  if (name == "firmware") return true;
  if (plant_bus_controller_name_known(name)) return true;
  return false;
}

std::unique_ptr<Controller> make_controller(const std::string &name, const ControllerOptions &opt,
                                            std::string *err) {
  if (name == "float") {
    fuzzy_ref_spec_t spec = *fuzzy_ref_default_spec();
    if (opt.params) {
      const FuzzyOverrides &f = opt.params->fuzzy;
      if (!f.rules.empty())
        for (int r = 0; r < 25; ++r) spec.rule[r / 5][r % 5] = static_cast<uint8_t>(f.rules[static_cast<size_t>(r)]);
      for (size_t i = 0; i < f.out_centres_Nspm.size(); ++i) spec.out_centres_Nspm[i] = f.out_centres_Nspm[i];
      for (size_t i = 0; i < f.e_centres_m.size(); ++i) spec.e_centres_m[i] = f.e_centres_m[i];
      for (size_t i = 0; i < f.ec_centres_mps.size(); ++i) spec.ec_centres_mps[i] = f.ec_centres_mps[i];
    }
    if (fuzzy_ref_spec_check(&spec) != 0) {
      *err = "fuzzy spec invalid (fuzzy_ref_spec_check = " + std::to_string(fuzzy_ref_spec_check(&spec)) + ")";
      return nullptr;
    }
    return std::make_unique<FloatController>(spec);
  }
  if (name == "firmware") return std::make_unique<FirmwareController>();
  {
    std::string e;
    auto c = plant_make_bus_controller(name, opt, &e);
    if (c) return c;
    if (!e.empty()) {
      *err = e;
      return nullptr;
    }
  }
  *err = "unknown controller '" + clip(name) + "' (allowed: float, firmware, lcm[:URL], socketcan:IFACE)";
  return nullptr;
}

}  // namespace plant
