/// @file sil_fault.h
/// Deterministic bus-fault injection for the SIL, applied in the plant's transport
/// between plant and ECU. One injector per direction: UP = plant → ECU (sensor frames), DOWN = ECU → plant
/// (damper commands, status). Harness SYNC/ACK frames never pass through it (they are the simulated time,
/// not bus traffic).
///
/// Spec (comma-separated, any subset, probabilities 0..1, times in simulated seconds, delay in ms):
///   `drop=P,corrupt=P,dup=P,reorder=P,silence=T0:DUR,delay=MS,from=T0,until=T1,dir=up|down|both,seed=N`
/// - drop: the frame is lost.  corrupt: one payload bit of a signal byte (bytes 2..4) flips, so the
///   receiver's E2E CRC must reject it.  dup: the frame is sent twice (the repeated alive counter must be
///   rejected).  reorder: the frame is held back and sent right after the next one (swap).
/// - delay: every frame is delivered MS simulated ms later (a constant transport latency).
/// - silence: the sensor stream (UP only) is cut for DUR s starting at T0.
/// - from/until: the window in which drop/corrupt/dup/reorder/delay act (default: whole run).
/// - dir: which directions the probabilistic faults and delay apply to (default both).
/// Strict: each key at most once, no empty items, plain decimal numbers (no hex, inf/nan, whitespace),
/// until > from, silence DUR > 0; anything else is an error naming the key and its range.
/// Randomness: splitmix64 seeded from the run seed, the direction and `seed` — same inputs, same faults.
#ifndef SIL_FAULT_H
#define SIL_FAULT_H

#include "sil_bus.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/// Direction bits.
#define SIL_DIR_UP 1u    ///< plant → ECU
#define SIL_DIR_DOWN 2u  ///< ECU → plant

/// Parsed fault spec (see file comment). Times in simulated ms (1 step = 1 ms).
typedef struct {
    double drop_p;           ///< probability a frame is lost, 0..1
    double corrupt_p;        ///< probability a frame gets one bit flipped, 0..1
    double dup_p;            ///< probability a frame is duplicated, 0..1
    double reorder_p;        ///< probability a frame is swapped with the next one, 0..1
    int64_t silence_t0_ms;   ///< start of the sensor silence (ms), -1 = none
    int64_t silence_dur_ms;  ///< its length (ms)
    int64_t delay_ms;        ///< constant delivery delay (ms), 0..1000
    int64_t from_ms;         ///< window start for the probabilistic faults/delay (ms)
    int64_t until_ms;        ///< window end (ms, exclusive), INT64_MAX = end of run
    unsigned dirs;           ///< SIL_DIR_* bits the probabilistic faults/delay apply to
    uint64_t seed;           ///< extra seed (`seed=N`)
    int any;                 ///< non-zero when any fault is configured
} sil_fault_spec_t;

/// Parse @p text (NULL or "" = no faults). 0 ok; -1 with a one-line message naming the key and range.
int sil_fault_parse(const char *text, sil_fault_spec_t *out, char *err, unsigned errlen);

/// Counts of what an injector did (for the run summary).
typedef struct {
    uint64_t passed, dropped, corrupted, duplicated, reordered, delayed, silenced;
} sil_fault_counts_t;

#define SIL_FAULT_QCAP 2048u  ///< delayed/held frames per direction

/// One direction's injector state.
typedef struct {
    sil_fault_spec_t spec;
    unsigned dir;
    uint64_t rng;
    seat_can_frame_t held;  ///< frame held back by `reorder`
    int has_held;
    struct {
        int64_t due_ms;
        seat_can_frame_t f;
    } q[SIL_FAULT_QCAP];  ///< delayed frames, FIFO (constant delay keeps it ordered)
    unsigned q_head, q_n;
    sil_fault_counts_t counts;
} sil_fault_t;

/// Initialise the injector of direction @p dir (SIL_DIR_UP or SIL_DIR_DOWN) with @p run_seed.
void sil_fault_init(sil_fault_t *inj, const sil_fault_spec_t *spec, unsigned dir, uint64_t run_seed);

/// Pass @p in (may be NULL: only release due frames) sent at simulated time @p now_ms through the
/// injector; writes the frames to deliver now, in order, to @p out (at most @p max). @return their count.
unsigned sil_fault_apply(sil_fault_t *inj, int64_t now_ms, const seat_can_frame_t *in, seat_can_frame_t *out,
                         unsigned max);

#ifdef __cplusplus
}
#endif
#endif
