/// @file seat_ecu.h
/// @brief The seat ECU application: platform-free, reactive (libcanard style), C11, fixed point, no heap.
///
/// The platform (host SIL, the plant's in-process mode, the Cortex-M4 port) owns time and I/O and injects
/// them through ::seat_ecu_hal_t. It calls
///   - seat_ecu_init() once,
///   - seat_ecu_on_frame() for every received CAN frame (any ID; foreign IDs are ignored),
///   - seat_ecu_tick() every 1 ms (from a hardware timer, or in lockstep once per sensor sample).
///
/// Per valid sensor sample (on_frame): E2E and plausibility checks, then one step of the filtered
/// differentiator (seat_ecu_diff_*) that derives the rate ec from the deflection-only samples. The sensor's
/// SampleSeq is the differentiator's time base (one step per sample, re-synchronised across gaps), so the
/// rate is right even when ticks and samples are not aligned (realtime mode).
/// Each tick: state machine, then the fuzzy step `fuzzy_c_semi_q4(e, ec)` on the newest valid sample in
/// NORMAL (the fixed failsafe value otherwise), hal.damper_set(), SEAT_DAMPER_CMD; every
/// `status_period_ticks` also SEAT_ECU_STATUS and SEAT_ECU_COUNTERS; finally the watchdog kick.
///
/// Determinism: outputs depend only on the sequence of on_frame/tick calls (and on now_us only for the
/// overrun counter). All decisions count ticks, never wall-clock time, so a lockstep platform without a
/// clock (now_us == NULL, or now_us returning tick × 1000) runs it unchanged. The failsafe state machine is
/// documented as a table in firmware/app/STATE_MACHINE.md.
///
/// Not re-entrant: on_frame and tick of one instance must not run concurrently (on an MCU, queue frames in
/// the CAN ISR and call on_frame from the tick context, or mask the CAN interrupt around tick).
#ifndef SEAT_ECU_H
#define SEAT_ECU_H

#include <stdbool.h>
#include <stdint.h>

#include "seat_protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Firmware version reported in SEAT_ECU_STATUS.
#define SEAT_ECU_FW_VERSION_MAJOR 0u
#define SEAT_ECU_FW_VERSION_MINOR 1u
#define SEAT_ECU_FW_VERSION_PATCH 0u

// ---------------------------------------------------------------------------------------------------------
// Configuration: every threshold is a named constant with a default (justified in STATE_MACHINE.md)
// ---------------------------------------------------------------------------------------------------------

/// N: sensor timeout. FAILSAFE when no valid sample arrived for more than N ticks (age > N). 10 ms at
/// 1 kHz: holding a sample 10 ms is ≤ 14° of phase at 4 Hz, the top of the seat's 1–4 Hz band.
#define SEAT_ECU_DEFAULT_SENSOR_TIMEOUT_TICKS 10u
/// K: recovery. INIT/FAILSAFE → NORMAL once K consecutive valid samples were received. 50 samples = 50 ms
/// ≈ 6 time constants of the default 20 Hz differentiator, so the rate estimate has settled.
#define SEAT_ECU_DEFAULT_RECOVERY_SAMPLES 50u
/// Largest accepted alive-counter step (2 = one lost sensor frame is tolerated, AUTOSAR "OK, some lost").
#define SEAT_ECU_DEFAULT_MAX_COUNTER_DELTA 2u
/// Plausibility: |deflection| beyond this is not mechanically possible → sensor fault. 100 mm bounds the
/// stroke of a suspension seat (typically 80–120 mm total travel, i.e. well inside ±100 mm of mid-ride).
#define SEAT_ECU_DEFAULT_DEFL_LIMIT_UM 100000
/// Offset subtracted from the sensor deflection to obtain the fuzzy input e (µm). 0: the sensor reports
/// deflection about the static design position already (as the plant's seat_defl_m).
#define SEAT_ECU_DEFAULT_DEFL_OFFSET_UM 0
/// Failsafe damping, 1/16 N·s/m: 800 N·s/m (the output term M, the middle of the 100…1500 universe):
/// firm enough to avoid end-stop strikes, soft enough to keep some isolation.
#define SEAT_ECU_DEFAULT_FAILSAFE_C_SEMI_Q4 (800u * 16u)
/// Differentiator cut-off, 0.1 Hz units: 20 Hz (see seat_ecu_diff_init for the justification).
/// Overridable at build time (-DSEAT_ECU_DEFAULT_EC_CUTOFF_DHZ=...) for cut-off studies.
#ifndef SEAT_ECU_DEFAULT_EC_CUTOFF_DHZ
#define SEAT_ECU_DEFAULT_EC_CUTOFF_DHZ 200u
#endif
/// Tick period in µs (the differentiator's sample time T and the overrun reference).
#define SEAT_ECU_DEFAULT_TICK_PERIOD_US 1000u
/// Status frames every 100 ticks = 10 Hz.
#define SEAT_ECU_DEFAULT_STATUS_PERIOD_TICKS 100u
/// A tick starting more than period + this late after the previous one, or running longer than one
/// period, counts as an overrun (µs).
#define SEAT_ECU_DEFAULT_OVERRUN_TOLERANCE_US 500u

/// Application configuration (units in the names). Fill with seat_ecu_config_default() and override.
typedef struct seat_ecu_config {
  uint16_t sensor_timeout_ticks;  ///< N, 1…60000
  uint16_t recovery_samples;      ///< K, 1…60000
  uint8_t max_counter_delta;      ///< 1…14
  int32_t defl_limit_um;          ///< 1…200000 µm
  int32_t defl_offset_um;         ///< −200000…200000 µm
  uint16_t failsafe_c_semi_q4;    ///< 1/16 N·s/m, 0…48000
  uint16_t ec_cutoff_dHz;         ///< differentiator cut-off, 0.1 Hz, 1…(fs/2 in 0.1 Hz)
  uint16_t tick_period_us;        ///< 100…60000 µs
  uint16_t status_period_ticks;   ///< 1…60000
  uint16_t overrun_tolerance_us;  ///< µs
} seat_ecu_config_t;

/// Writes the SEAT_ECU_DEFAULT_* values into `cfg`.
void seat_ecu_config_default(seat_ecu_config_t *cfg);

/// Checks every field's range. Returns 0 when valid, otherwise the 1-based index of the first bad field
/// in declaration order (1 = sensor_timeout_ticks … 10 = overrun_tolerance_us).
int seat_ecu_config_check(const seat_ecu_config_t *cfg);

// ---------------------------------------------------------------------------------------------------------
// Platform interface (HAL)
// ---------------------------------------------------------------------------------------------------------

/// Functions the platform injects. Only send_frame and damper_set are required; the others may be NULL.
typedef struct seat_ecu_hal {
  /// Monotonic time in µs (wraps mod 2^32). Used only for overrun detection; NULL disables it.
  /// In lockstep return the simulated tick time (e.g. sample_seq × 1000) or pass NULL.
  uint32_t (*now_us)(void *user);
  /// Queue one frame for transmission. Return false when it could not be queued (counted, fault bit).
  bool (*send_frame)(void *user, const seat_can_frame_t *frame);
  /// Apply the damping command, C_semi in 1/16 N·s/m (Q12.4). Called once per tick.
  void (*damper_set)(void *user, uint16_t c_semi_q4);
  /// Kick the independent watchdog; called once at the end of every tick. May be NULL.
  void (*watchdog_kick)(void *user);
  /// Passed unchanged to every callback.
  void *user;
} seat_ecu_hal_t;

// ---------------------------------------------------------------------------------------------------------
// Filtered differentiator (exposed for tests and the plant's documentation)
// ---------------------------------------------------------------------------------------------------------

/// First-order low-pass filtered differentiator H(s) = s / (τ s + 1), τ = 1 / (2π f_c), discretised with
/// backward Euler (s → (1 − z⁻¹)/T):
///   y[n] = a·y[n−1] + (1 − a)·(x[n] − x[n−1]) / T,   a = τ / (τ + T) = 1 / (1 + 2π f_c T).
/// x in µm, y in 10 µm/s (the fuzzy ec unit): (x[n] − x[n−1]) / T with T = 1 ms is 100·Δx in 10 µm/s.
/// State y is kept in Q8 of 10 µm/s (int32); a in Q30. Step response to a jump of A µm:
///   y[n] = (1 − a)·(100·A·1000/T_us)·aⁿ; ramp of r µm/sample: y[n] = 100·r·(1000/T_us)·(1 − aⁿ⁺¹).
typedef struct seat_ecu_diff {
  int32_t a_q30;        ///< pole a in Q30 (0 < a < 1)
  int32_t rate_gain;    ///< 10 µm/s per µm/sample = 100 000 / T_us (100 at 1 kHz), clamps Δx·gain
  int32_t x_prev_um;    ///< previous input sample, µm
  int32_t y_q8;         ///< filter output, Q8 of 10 µm/s, |y| ≤ 2^22·256
  bool primed;          ///< false until the first sample (then Δx = 0)
} seat_ecu_diff_t;

/// Initialises the differentiator for cut-off `cutoff_dHz` (0.1 Hz units) and period `period_us`.
/// Default 20 Hz: in the seat's 1–4 Hz band the gain is ≥ 0.98 and the phase lag ≤ 11.3° (≈ 8 ms delay);
/// the 28 Hz drum line is attenuated to 0.58 — at the seat it is a rate of only a few mm/s, ≈ 2 % of the
/// ±0.30 m/s ec universe, so a lower cut-off would buy little and cost phase; the 1 µm sensor quantisation
/// then contributes ≈ 0.1 mm/s RMS of rate noise. Returns false (and leaves a 20 Hz / 1 ms filter) when the
/// arguments are out of range.
bool seat_ecu_diff_init(seat_ecu_diff_t *d, uint16_t cutoff_dHz, uint16_t period_us);

/// Forgets the history: the next sample primes the filter (output 0 for it).
void seat_ecu_diff_reset(seat_ecu_diff_t *d);

/// Feeds one sample x (µm) and returns the rate in 10 µm/s, rounded, saturated to int16.
/// Overflow: Δx·gain is clamped to ±2^22 (±41.9 m/s), products are int64, so nothing overflows.
int16_t seat_ecu_diff_step(seat_ecu_diff_t *d, int32_t x_um);

// ---------------------------------------------------------------------------------------------------------
// The application instance
// ---------------------------------------------------------------------------------------------------------

/// Free-running event counters (uint32, wrap mod 2^32; the counters frame carries the low 8 bits).
typedef struct seat_ecu_counters {
  uint32_t rx_sensor_ok;        ///< accepted, plausible sensor samples
  uint32_t crc_errors;          ///< sensor frames with bad CRC
  uint32_t length_errors;       ///< sensor frames with DLC ≠ 8
  uint32_t counter_errors;      ///< repeated + jumping + invalid alive counters
  uint32_t repeated_counters;   ///< of counter_errors: repeated
  uint32_t jumped_counters;     ///< of counter_errors: jumped (> max_counter_delta)
  uint32_t lost_frames;         ///< SampleSeq gaps between consecutive valid samples (lost or rejected)
  uint32_t implausible_samples; ///< samples beyond ±defl_limit_um
  uint32_t sensor_timeouts;     ///< entries into FAILSAFE by timeout
  uint32_t tick_overruns;       ///< late or over-long ticks
  uint32_t tx_failures;         ///< send_frame returned false
  uint32_t ignored_frames;      ///< frames with a foreign CAN ID
  uint32_t ticks;               ///< ticks executed
} seat_ecu_counters_t;

/// Application state. Allocate statically; treat the fields as read-only outside the application (use the
/// accessors below).
typedef struct seat_ecu {
  seat_ecu_hal_t hal;           ///< injected platform functions
  seat_ecu_config_t cfg;        ///< active configuration
  seat_ecu_mode_t mode;         ///< current state
  seat_e2e_rx_t sensor_rx;      ///< E2E receive state of SEAT_SENSOR
  seat_ecu_diff_t diff;         ///< rate estimator
  int32_t sample_um;            ///< newest valid deflection sample, µm
  uint16_t sample_seq;          ///< its SampleSeq (answered in SEAT_DAMPER_CMD)
  bool sample_new;              ///< a valid sample arrived since the last tick
  bool implausible_pending;     ///< an implausible sample arrived since the last tick
  bool diff_reset_pending;      ///< re-prime the differentiator with the next sample
  uint16_t sample_age_ticks;    ///< ticks since the newest valid sample (saturating)
  uint16_t valid_streak;        ///< consecutive valid samples (saturating at 65535)
  uint8_t fault_bits;           ///< SEAT_FAULT_* bits for the next status frame
  uint8_t latched_faults;       ///< SENSOR_IMPLAUSIBLE latch (cleared on recovery)
  int16_t e_um;                 ///< last fuzzy input e, µm (saturated to int16)
  int16_t ec_10umps;            ///< last fuzzy input ec, 10 µm/s
  uint16_t c_semi_q4;           ///< last command, 1/16 N·s/m
  uint8_t tx_counter_cmd;       ///< alive counter of the next SEAT_DAMPER_CMD
  uint8_t tx_counter_status;    ///< alive counter of the next SEAT_ECU_STATUS
  uint8_t tx_counter_counters;  ///< alive counter of the next SEAT_ECU_COUNTERS
  uint16_t status_phase;        ///< ticks since the last status frames
  bool have_tick_time;          ///< prev_tick_start_us is valid
  uint32_t prev_tick_start_us;  ///< now_us at the previous tick's start
  seat_ecu_counters_t counters; ///< event counters
} seat_ecu_t;

/// Initialises `ecu` with `hal` (copied; send_frame and damper_set must be non-NULL) and `cfg` (copied;
/// NULL → defaults). Returns 0 on success, −1 for a bad HAL, or −(10 + field index) for a bad config field
/// (see seat_ecu_config_check); on error `ecu` is still initialised with the defaults and a usable state
/// only if the HAL is valid. Starts in INIT, commanding the failsafe damping.
int seat_ecu_init(seat_ecu_t *ecu, const seat_ecu_hal_t *hal, const seat_ecu_config_t *cfg);

/// Handles one received frame. SEAT_SENSOR frames are E2E-checked (length, CRC, alive counter) and
/// plausibility-checked; rejects are counted and discarded; a valid sample steps the differentiator.
/// Other IDs are counted as ignored. Never calls the HAL. Cost: one CRC over 9 bytes + one filter step.
void seat_ecu_on_frame(seat_ecu_t *ecu, const seat_can_frame_t *frame);

/// The 1 ms step: state machine, differentiator, fuzzy step, damper_set, SEAT_DAMPER_CMD, 10 Hz status,
/// watchdog kick. In lockstep call it once after each sensor sample's on_frame.
void seat_ecu_tick(seat_ecu_t *ecu);

/// Current mode.
seat_ecu_mode_t seat_ecu_mode(const seat_ecu_t *ecu);
/// Last damping command (1/16 N·s/m).
uint16_t seat_ecu_c_semi_q4(const seat_ecu_t *ecu);
/// Event counters.
const seat_ecu_counters_t *seat_ecu_get_counters(const seat_ecu_t *ecu);

#ifdef __cplusplus
}
#endif

#endif // SEAT_ECU_H
