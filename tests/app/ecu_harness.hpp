// Fake HAL + helpers for driving the application in tests (one sensor sample per tick, like lockstep).
#pragma once

#include <cstdint>
#include <vector>

extern "C" {
#include "fuzzy.h"
#include "seat_ecu.h"
}

struct FakeHal {
  std::vector<seat_can_frame_t> tx;
  std::vector<uint16_t> damper;
  int kicks = 0;
  bool tx_ok = true;
  // Clock: each now_us() call returns `now` and then adds `advance_per_call` (models tick execution time).
  uint32_t now = 0;
  uint32_t advance_per_call = 0;

  static uint32_t now_us(void *u) {
    auto *h = static_cast<FakeHal *>(u);
    const uint32_t t = h->now;
    h->now += h->advance_per_call;
    return t;
  }
  static bool send(void *u, const seat_can_frame_t *f) {
    auto *h = static_cast<FakeHal *>(u);
    h->tx.push_back(*f);
    return h->tx_ok;
  }
  static void damper_set(void *u, uint16_t c) { static_cast<FakeHal *>(u)->damper.push_back(c); }
  static void kick(void *u) { static_cast<FakeHal *>(u)->kicks++; }

  seat_ecu_hal_t hal(bool with_clock = false) {
    return seat_ecu_hal_t{with_clock ? &FakeHal::now_us : nullptr, &FakeHal::send, &FakeHal::damper_set,
                          &FakeHal::kick, this};
  }
};

struct Harness {
  FakeHal fake;
  seat_ecu_t ecu{};
  seat_ecu_config_t cfg{};
  uint16_t seq = 0;
  uint8_t counter = 0;

  explicit Harness(const seat_ecu_config_t *c = nullptr, bool clock = false) {
    if (c) cfg = *c; else seat_ecu_config_default(&cfg);
    const seat_ecu_hal_t h = fake.hal(clock);
    init_rc = seat_ecu_init(&ecu, &h, &cfg);
  }
  int init_rc = 0;

  /// Next well-formed sensor frame (seq and counter advance).
  seat_can_frame_t next_frame(int32_t defl_um) {
    seat_can_frame_t f;
    seat_sensor_frame_build(&f, defl_um, seq, counter);
    seq = static_cast<uint16_t>(seq + 1);
    counter = seat_e2e_counter_next(counter);
    return f;
  }
  void sample(int32_t defl_um) {
    const seat_can_frame_t f = next_frame(defl_um);
    seat_ecu_on_frame(&ecu, &f);
  }
  void frame(const seat_can_frame_t &f) { seat_ecu_on_frame(&ecu, &f); }
  void tick() { seat_ecu_tick(&ecu); }
  /// One lockstep step: sample + tick; returns the mode after the tick.
  seat_ecu_mode_t step(int32_t defl_um) {
    sample(defl_um);
    tick();
    return seat_ecu_mode(&ecu);
  }
  seat_ecu_mode_t idle() {
    tick();
    return seat_ecu_mode(&ecu);
  }

  /// Decoded command frames / status frames sent so far.
  std::vector<seat_damper_cmd_msg_t> commands() const {
    std::vector<seat_damper_cmd_msg_t> out;
    for (const auto &f : fake.tx) {
      seat_damper_cmd_msg_t m{};
      if (f.id == SEAT_CAN_ID_DAMPER_CMD && seat_damper_cmd_frame_decode(nullptr, &f, &m) == SEAT_E2E_OK)
        out.push_back(m);
    }
    return out;
  }
  std::vector<seat_ecu_status_msg_t> statuses() const {
    std::vector<seat_ecu_status_msg_t> out;
    for (const auto &f : fake.tx) {
      seat_ecu_status_msg_t m{};
      if (f.id == SEAT_CAN_ID_ECU_STATUS && seat_ecu_status_frame_decode(nullptr, &f, &m) == SEAT_E2E_OK)
        out.push_back(m);
    }
    return out;
  }
  std::vector<seat_ecu_counters_msg_t> counter_frames() const {
    std::vector<seat_ecu_counters_msg_t> out;
    for (const auto &f : fake.tx) {
      seat_ecu_counters_msg_t m{};
      if (f.id == SEAT_CAN_ID_ECU_COUNTERS && seat_ecu_counters_frame_decode(nullptr, &f, &m) == SEAT_E2E_OK)
        out.push_back(m);
    }
    return out;
  }
  const seat_ecu_counters_t &counters() const { return *seat_ecu_get_counters(&ecu); }
};
