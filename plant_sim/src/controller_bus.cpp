// Bus controllers: `--controller lcm[:URL]` and `--controller socketcan:IFACE`.
//
// The ECU runs as its own process (`seat_ecu_sil`, firmware/port/host); this controller is the plant's end of
// the bus. All transport logic lives in plant_sim/sil_link/sil_link.{h,c} (shared with the transport probe):
//  * each 1 ms step sends the SEAT_SENSOR frame built by make_sensor_frame() — bit-identical to the frame
//    the in-process `--controller firmware` mode feeds the application — and, in lockstep, a SYNC; the
//    command of that tick closes the step. So a fault-free lockstep run applies exactly the command sequence
//    of the in-process run: the seat acceleration traces are bit-identical (tests/sil).
//  * miss policy: no accepted SEAT_DAMPER_CMD in a step (dropped/corrupted/repeated by the fault injector)
//    → hold the last applied command and count a miss (in lockstep a missing answer is retransmitted, never
//    a miss: sil_link.h); before the first command the ECU's
//    failsafe damping (800 N s/m) is held. The ECU's own timeout/failsafe covers a silent sensor.
//  * --realtime: the plant is paced to the wall clock (clock_nanosleep TIMER_ABSTIME per 1 ms step) and the
//    ECU runs its own 1 kHz timer; the newest command received before the step is applied.
//  * --inject SPEC: deterministic fault injection in both directions (firmware/port/host/sil_fault.h).
//  * LCM only: the plant state (the record's columns, plant_sim/plant_record.toml) is published every step on
//    SEAT_PLANT_STATE (firmware/protocol/seat_plant.lcm, generated from it) for lcm-logger.
// Statistics (misses, late answers, rejected commands, round-trip percentiles, what the injectors did) go
// into the meta file's controller_meta.
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "controller.h"
#include "model.h"

extern "C" {
#include "seat_lcm_channels.h"
#include "seat_lcm_plant_state.h"
#include "sil_link.h"
#include "sil_fw_id.h"
}

namespace {

bool is_bus_name(const std::string &name) {
  return name == "lcm" || name.rfind("lcm:", 0) == 0 || (name.rfind("socketcan:", 0) == 0 && name.size() > 10);
}

class BusController : public plant::Controller {
 public:
  BusController(const std::string &spec, const plant::ControllerOptions &opt) : spec_(spec) {
    sil_link_opts_t o{};
    o.bus_spec = spec_.c_str();
    inject_ = opt.inject;
    o.inject = inject_.empty() ? nullptr : inject_.c_str();
    o.seed = opt.params ? static_cast<uint64_t>(opt.params->sim.seed) : 0u;
    o.realtime = opt.realtime ? 1 : 0;
    o.hello_timeout_ms = 20000;
    o.ack_timeout_ms = 30000;  // lockstep: ECU gone after 30 s of silence (SYNC re-sent every 250 ms meanwhile)
    o.fw_id = sil_fw_id(nullptr);  // the firmware of this binary's --controller firmware (the bit-identity reference)
    char err[512] = "";
    link_ = sil_link_open(&o, err, sizeof err);
    if (!link_) throw std::invalid_argument(err);
    is_lcm_ = spec_.rfind("lcm", 0) == 0;
  }
  ~BusController() override {
    if (link_) sil_link_close(link_, nullptr);
  }
  std::string name() const override { return is_lcm_ ? "lcm" : "socketcan"; }

  double step(const plant::SensorSample &s) override {
    char err[512] = "";
    if (!hello_) {
      if (sil_link_hello(link_, err, sizeof err) != 0) throw std::runtime_error(err);
      hello_ = true;
    }
    seat_can_frame_t f;
    plant::make_sensor_frame(s, &f);
    sil_link_result_t r{};
    if (sil_link_step(link_, s.k, &f, &r, err, sizeof err) != 0)
      throw std::runtime_error(std::string(err) + " at step " + std::to_string(s.k));
    k_ = s.k;
    return r.c_semi_q4 / 16.0;
  }

  bool wants_outputs() const override { return is_lcm_; }
  void on_outputs(double t_s, const plant::Outputs &o) override {
    if (!is_lcm_ || !link_) return;
    // the record's columns by name (generated: plant_record.h), and nothing else but the sequence number
    static_assert(sizeof(seat_lcm_plant_state) == sizeof(int64_t) + plant::kRecordColumns * sizeof(double),
                  "seat_lcm_plant_state = seq + the record's columns (both from plant_sim/plant_record.toml)");
    seat_lcm_plant_state m{};
    m.seq = k_;
    plant::record_to_members(t_s, o, &m);
    unsigned char buf[256];
    const int n = seat_lcm_plant_state_encode(buf, 0, static_cast<int>(sizeof buf), &m);
    if (n <= 0 ||
        sil_bus_publish_raw(sil_link_bus(link_), SEAT_LCM_CHANNEL_PLANT_STATE, buf, static_cast<unsigned>(n)) != 0)
      ++publish_errors_;
  }

  void finish() override {
    if (!link_) return;
    char *js = sil_link_stats_json(link_);
    if (js) {
      meta_ = js;
      std::free(js);
      const auto close = meta_.rfind('}');
      if (close != std::string::npos)
        meta_ = meta_.substr(0, close) + ", \"state_publish_errors\": " + std::to_string(publish_errors_) + "}";
    }
    sil_link_close(link_, nullptr);
    link_ = nullptr;
  }
  std::string meta_json() const override { return meta_.empty() ? "{}" : meta_; }

 private:
  std::string spec_, inject_, meta_;
  sil_link_t *link_ = nullptr;
  bool is_lcm_ = false, hello_ = false;
  int64_t k_ = 0;
  uint64_t publish_errors_ = 0;
};

}  // namespace

bool plant_bus_controller_name_known(const std::string &name) { return is_bus_name(name); }

std::unique_ptr<plant::Controller> plant_make_bus_controller(const std::string &name,
                                                             const plant::ControllerOptions &opt, std::string *err) {
  if (!is_bus_name(name)) return nullptr;
  try {
    return std::make_unique<BusController>(name, opt);
  } catch (const std::exception &e) {
    *err = e.what();
    return nullptr;
  }
}
