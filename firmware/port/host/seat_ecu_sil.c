/// @file seat_ecu_sil.c
/// `seat_ecu_sil`: the unchanged seat ECU application (firmware/app) as a host process on a real bus.
///
///   seat_ecu_sil --bus lcm[:URL] | socketcan:IFACE  [--lockstep | --realtime]  [--timeout-ms N]
///                [--duration S] [--trace FILE.csv] [--stats FILE.json] [--quiet]
///
/// --lockstep (default): one application tick per SIL_SYNC frame of the plant, simulated time
///   now = step × 1000 µs (sil_bus.h explains why the tick is driven by the SYNC frame that follows each
///   sensor sample rather than by the sample itself: a dropped sample must not stop the ECU's clock).
///   Deterministic: the outputs depend only on the frames received.
/// --realtime: the ECU's own 1 kHz timer, clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME); each tick first
///   hands every frame received since the last tick to the application (as an MCU's CAN ISR queue would),
///   then ticks. On exit prints the tick-jitter percentiles (wake-up lateness) and the overrun count.
/// Exit: on SIGINT/SIGTERM, on the plant's BYE, after --duration (realtime), or when no frame arrived for
/// --timeout-ms (the plant went away; default 5000 ms). Blocking waits only, never a busy loop.
/// Exit status: 0 clean (BYE, signal or duration), 2 bad arguments, 3 plant-gone timeout, 4 bus error.
///
/// --trace: one CSV row per tick: step,mode,c_semi_q4,answered_seq,rx_sensor_ok,crc_errors,length_errors,
///   counter_errors,lost_frames,implausible_samples,sensor_timeouts,tick_overruns (the ECU's own view, for
///   the fault-injection tests). --stats: a JSON object with the final counters and the timing figures.
#define _GNU_SOURCE
#include "seat_ecu.h"
#include "sil_bus.h"

#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) {
    (void)sig;
    g_stop = 1;
}

/// Wake-up lateness histogram, 1 µs bins, the last bin collects everything ≥ JIT_BINS-1 µs.
#define JIT_BINS 100001u
static uint32_t g_jit_hist[JIT_BINS];

typedef struct {
    sil_bus_t *bus;
    int64_t step;        ///< lockstep: current step (simulated ms)
    int realtime;        ///< 1 in --realtime
    int64_t t0_ns;       ///< realtime epoch
    uint64_t tx_errors;  ///< bus send failures
    uint64_t tx_frames;  ///< frames sent
    unsigned cmd_in_tick; ///< SEAT_DAMPER_CMD frames sent during the current tick
} host_t;

static uint32_t hal_now_us(void *user) {
    const host_t *h = (const host_t *)user;
    if (h->realtime) {
        return (uint32_t)(((uint64_t)(sil_now_ns() - h->t0_ns) / 1000u) & 0xFFFFFFFFu);
    }
    return (uint32_t)(((uint64_t)h->step * 1000u) & 0xFFFFFFFFu);
}

static bool hal_send(void *user, const seat_can_frame_t *frame) {
    host_t *h = (host_t *)user;
    sil_frame_t f;
    f.id = frame->id;
    f.len = frame->len;
    memcpy(f.data, frame->data, sizeof f.data);
    if (sil_bus_send(h->bus, &f) != 0) {
        h->tx_errors++;
        return false;
    }
    h->tx_frames++;
    if (frame->id == SEAT_CAN_ID_DAMPER_CMD) {
        h->cmd_in_tick++;
    }
    return true;
}

static void hal_damper(void *user, uint16_t c_semi_q4) {
    (void)user;
    (void)c_semi_q4;  // on the SIL bus the damper driver is the plant: the command goes out as a frame
}

static void usage(FILE *to) {
    fputs("usage: seat_ecu_sil --bus lcm[:URL]|socketcan:IFACE [--lockstep|--realtime] [--timeout-ms N]\n"
          "                    [--duration S] [--trace FILE.csv] [--stats FILE.json] [--quiet]\n",
          to);
}

static void trace_row(FILE *tr, int64_t step, const seat_ecu_t *ecu) {
    if (tr == NULL) {
        return;
    }
    const seat_ecu_counters_t *c = seat_ecu_get_counters(ecu);
    fprintf(tr, "%" PRId64 ",%d,%u,%u,%" PRIu32 ",%" PRIu32 ",%" PRIu32 ",%" PRIu32 ",%" PRIu32 ",%" PRIu32
                ",%" PRIu32 ",%" PRIu32 "\n",
            step, (int)seat_ecu_mode(ecu), (unsigned)seat_ecu_c_semi_q4(ecu), (unsigned)ecu->sample_seq,
            c->rx_sensor_ok, c->crc_errors, c->length_errors, c->counter_errors, c->lost_frames,
            c->implausible_samples, c->sensor_timeouts, c->tick_overruns);
}

static uint32_t jit_percentile(uint64_t n, double p) {
    if (n == 0u) {
        return 0u;
    }
    uint64_t rank = (uint64_t)(p * (double)(n - 1u));
    uint64_t acc = 0;
    for (uint32_t i = 0; i < JIT_BINS; ++i) {
        acc += g_jit_hist[i];
        if (acc > rank) {
            return i;
        }
    }
    return JIT_BINS - 1u;
}

int main(int argc, char **argv) {
    const char *bus_spec = NULL, *trace_path = NULL, *stats_path = NULL;
    int realtime = 0, quiet = 0;
    long timeout_ms = 5000;
    double duration_s = 0.0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--bus") == 0 && v != NULL) {
            bus_spec = v;
            ++i;
        } else if (strcmp(a, "--lockstep") == 0) {
            realtime = 0;
        } else if (strcmp(a, "--realtime") == 0) {
            realtime = 1;
        } else if (strcmp(a, "--timeout-ms") == 0 && v != NULL) {
            char *end = NULL;
            timeout_ms = strtol(v, &end, 10);
            if (end == v || *end != '\0' || timeout_ms < 10 || timeout_ms > 3600000) {
                fprintf(stderr, "seat_ecu_sil: --timeout-ms '%s' not an integer in [10, 3600000]\n", v);
                return 2;
            }
            ++i;
        } else if (strcmp(a, "--duration") == 0 && v != NULL) {
            char *end = NULL;
            duration_s = strtod(v, &end);
            if (end == v || *end != '\0' || !(duration_s >= 0.0 && duration_s <= 1e6)) {
                fprintf(stderr, "seat_ecu_sil: --duration '%s' not a number of seconds in [0, 1e6]\n", v);
                return 2;
            }
            ++i;
        } else if (strcmp(a, "--trace") == 0 && v != NULL) {
            trace_path = v;
            ++i;
        } else if (strcmp(a, "--stats") == 0 && v != NULL) {
            stats_path = v;
            ++i;
        } else if (strcmp(a, "--quiet") == 0) {
            quiet = 1;
        } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage(stdout);
            return 0;
        } else {
            fprintf(stderr, "seat_ecu_sil: unknown or incomplete argument '%s'\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (bus_spec == NULL) {
        fprintf(stderr, "seat_ecu_sil: --bus is required\n");
        usage(stderr);
        return 2;
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;  // no SA_RESTART: poll/clock_nanosleep return EINTR
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);

    char err[512] = "";
    host_t h;
    memset(&h, 0, sizeof h);
    h.realtime = realtime;
    h.bus = sil_bus_open(bus_spec, SIL_ROLE_ECU, err, sizeof err);
    if (h.bus == NULL) {
        fprintf(stderr, "seat_ecu_sil: %s\n", err);
        return 4;
    }
    FILE *tr = NULL;
    char trace_tmp[4096];
    if (trace_path != NULL) {
        snprintf(trace_tmp, sizeof trace_tmp, "%s.tmp", trace_path);
        tr = fopen(trace_tmp, "w");
        if (tr == NULL) {
            fprintf(stderr, "seat_ecu_sil: cannot write --trace %s: %s\n", trace_tmp, strerror(errno));
            sil_bus_close(h.bus);
            return 2;
        }
        static char trbuf[1 << 16];
        setvbuf(tr, trbuf, _IOFBF, sizeof trbuf);
        fputs("step,mode,c_semi_q4,answered_seq,rx_sensor_ok,crc_errors,length_errors,counter_errors,"
              "lost_frames,implausible_samples,sensor_timeouts,tick_overruns\n",
              tr);
    }

    static seat_ecu_t ecu;
    seat_ecu_hal_t hal = {.now_us = hal_now_us, .send_frame = hal_send, .damper_set = hal_damper,
                          .watchdog_kick = NULL, .user = &h};
    h.t0_ns = sil_now_ns();
    if (seat_ecu_init(&ecu, &hal, NULL) != 0) {
        fprintf(stderr, "seat_ecu_sil: seat_ecu_init failed\n");
        sil_bus_close(h.bus);
        return 4;
    }

    int rc = 0;
    const char *why = "signal";
    uint64_t rx_frames = 0, syncs = 0, rt_ticks = 0, rt_overruns = 0, rt_skipped = 0;
    int64_t last_rx_ns = sil_now_ns();
    const int64_t slice_us = 200000;  // bounded waits so a signal is seen within 0.2 s
    if (!realtime) {
        while (!g_stop) {
            sil_frame_t f;
            int r = sil_bus_recv(h.bus, &f, slice_us);
            if (r < 0) {
                if (errno == EINTR) {
                    continue;
                }
                fprintf(stderr, "seat_ecu_sil: bus receive failed: %s\n", strerror(errno));
                rc = 4;
                why = "bus error";
                break;
            }
            int64_t now = sil_now_ns();
            if (r == 0) {
                if (now - last_rx_ns > (int64_t)timeout_ms * 1000000) {
                    rc = 3;
                    why = "plant-gone timeout";
                    break;
                }
                continue;
            }
            last_rx_ns = now;
            rx_frames++;
            if (f.id == SIL_CAN_ID_SYNC) {
                h.step = (int64_t)sil_frame_step_of(&f);
                h.cmd_in_tick = 0;
                seat_ecu_tick(&ecu);
                trace_row(tr, h.step, &ecu);
                syncs++;
                // The tick's SEAT_DAMPER_CMD is the implicit ACK (one frame fewer per step); an explicit
                // ACK only when the tick sent none (sil_bus.h).
                if (h.cmd_in_tick == 0u) {
                    sil_frame_t ack = sil_frame_step(SIL_CAN_ID_ACK, (uint32_t)h.step);
                    if (sil_bus_send(h.bus, &ack) != 0) {
                        h.tx_errors++;
                    }
                }
            } else if (f.id == SIL_CAN_ID_BYE) {
                why = "plant said bye";
                break;
            } else if (f.id == SIL_CAN_ID_HELLO) {
                sil_frame_t hello = sil_frame_step(SIL_CAN_ID_HELLO, sil_frame_step_of(&f));
                (void)sil_bus_send(h.bus, &hello);
            } else if (!sil_frame_is_harness(f.id)) {
                seat_can_frame_t cf;
                cf.id = f.id;
                cf.len = f.len;
                memcpy(cf.data, f.data, sizeof cf.data);
                seat_ecu_on_frame(&ecu, &cf);
            }
        }
    } else {
        const int64_t period_ns = 1000000;
        int64_t start = sil_now_ns();
        int64_t next = start + period_ns;
        int64_t end_ns = duration_s > 0.0 ? start + (int64_t)(duration_s * 1e9) : INT64_MAX;
        while (!g_stop) {
            struct timespec ts = {.tv_sec = (time_t)(next / 1000000000), .tv_nsec = (long)(next % 1000000000)};
            int s = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
            if (s == EINTR) {
                continue;
            }
            int64_t woke = sil_now_ns();
            int64_t late_us = (woke - next) / 1000;
            if (late_us < 0) {
                late_us = 0;
            }
            g_jit_hist[late_us >= (int64_t)JIT_BINS ? JIT_BINS - 1u : (uint32_t)late_us]++;
            // Frames that arrived since the last tick (non-blocking drain).
            sil_frame_t f;
            int r;
            int bye = 0;
            while ((r = sil_bus_recv(h.bus, &f, 0)) == 1) {
                rx_frames++;
                last_rx_ns = woke;
                if (f.id == SIL_CAN_ID_BYE) {
                    bye = 1;
                } else if (f.id == SIL_CAN_ID_HELLO) {
                    sil_frame_t hello = sil_frame_step(SIL_CAN_ID_HELLO, sil_frame_step_of(&f));
                    (void)sil_bus_send(h.bus, &hello);
                } else if (!sil_frame_is_harness(f.id)) {
                    seat_can_frame_t cf;
                    cf.id = f.id;
                    cf.len = f.len;
                    memcpy(cf.data, f.data, sizeof cf.data);
                    seat_ecu_on_frame(&ecu, &cf);
                }
            }
            if (r < 0 && errno != EINTR) {
                fprintf(stderr, "seat_ecu_sil: bus receive failed: %s\n", strerror(errno));
                rc = 4;
                why = "bus error";
                break;
            }
            h.step = (next - start) / period_ns;
            seat_ecu_tick(&ecu);
            trace_row(tr, h.step, &ecu);
            rt_ticks++;
            int64_t done = sil_now_ns();
            if (late_us > (int64_t)SEAT_ECU_DEFAULT_OVERRUN_TOLERANCE_US || done - next > period_ns) {
                rt_overruns++;
            }
            next += period_ns;
            if (done > next + period_ns) {  // more than a whole period behind: skip, do not burst
                int64_t behind = (done - next) / period_ns;
                rt_skipped += (uint64_t)behind;
                next += behind * period_ns;
            }
            if (bye) {
                why = "plant said bye";
                break;
            }
            if (done >= end_ns) {
                why = "duration reached";
                break;
            }
            if (done - last_rx_ns > (int64_t)timeout_ms * 1000000) {
                rc = 3;
                why = "plant-gone timeout";
                break;
            }
        }
    }
    sil_frame_t bye = sil_frame_step(SIL_CAN_ID_BYE, 0u);
    (void)sil_bus_send(h.bus, &bye);

    const seat_ecu_counters_t *c = seat_ecu_get_counters(&ecu);
    uint64_t n_jit = rt_ticks;
    uint32_t p50 = jit_percentile(n_jit, 0.50), p90 = jit_percentile(n_jit, 0.90),
             p99 = jit_percentile(n_jit, 0.99), p999 = jit_percentile(n_jit, 0.999),
             pmax = jit_percentile(n_jit, 1.0);
    if (!quiet) {
        fprintf(stderr,
                "seat_ecu_sil: exit (%s): mode=%d ticks=%" PRIu32 " rx=%" PRIu64 " tx=%" PRIu64
                " tx_err=%" PRIu64 " sensor_ok=%" PRIu32 " crc=%" PRIu32 " len=%" PRIu32 " cnt=%" PRIu32
                " lost=%" PRIu32 " timeouts=%" PRIu32 " overruns_app=%" PRIu32 "\n",
                why, (int)seat_ecu_mode(&ecu), c->ticks, rx_frames, h.tx_frames, h.tx_errors, c->rx_sensor_ok,
                c->crc_errors, c->length_errors, c->counter_errors, c->lost_frames, c->sensor_timeouts,
                c->tick_overruns);
        if (realtime) {
            fprintf(stderr,
                    "seat_ecu_sil: realtime ticks=%" PRIu64 " jitter_us p50=%u p90=%u p99=%u p99.9=%u max=%u"
                    " overruns=%" PRIu64 " skipped=%" PRIu64 "\n",
                    rt_ticks, p50, p90, p99, p999, pmax, rt_overruns, rt_skipped);
        }
    }
    if (tr != NULL) {
        if (fclose(tr) != 0 || rename(trace_tmp, trace_path) != 0) {
            fprintf(stderr, "seat_ecu_sil: cannot write --trace %s: %s\n", trace_path, strerror(errno));
            rc = rc == 0 ? 4 : rc;
        }
    }
    if (stats_path != NULL) {
        char tmp[4096];
        snprintf(tmp, sizeof tmp, "%s.tmp", stats_path);
        FILE *js = fopen(tmp, "w");
        if (js != NULL) {
            fprintf(js,
                    "{\"exit\": \"%s\", \"mode\": \"%s\", \"final_mode\": %d, \"ticks\": %" PRIu32
                    ", \"syncs\": %" PRIu64 ", \"rx_frames\": %" PRIu64 ", \"tx_frames\": %" PRIu64
                    ", \"tx_errors\": %" PRIu64 ",\n \"counters\": {\"rx_sensor_ok\": %" PRIu32
                    ", \"crc_errors\": %" PRIu32 ", \"length_errors\": %" PRIu32 ", \"counter_errors\": %" PRIu32
                    ", \"repeated_counters\": %" PRIu32 ", \"jumped_counters\": %" PRIu32
                    ", \"lost_frames\": %" PRIu32 ", \"implausible_samples\": %" PRIu32
                    ", \"sensor_timeouts\": %" PRIu32 ", \"tick_overruns\": %" PRIu32 ", \"tx_failures\": %" PRIu32
                    ", \"ignored_frames\": %" PRIu32 "},\n \"realtime\": {\"ticks\": %" PRIu64
                    ", \"jitter_us\": {\"p50\": %u, \"p90\": %u, \"p99\": %u, \"p99.9\": %u, \"max\": %u}"
                    ", \"overruns\": %" PRIu64 ", \"skipped\": %" PRIu64 "}}\n",
                    why, realtime ? "realtime" : "lockstep", (int)seat_ecu_mode(&ecu), c->ticks, syncs, rx_frames,
                    h.tx_frames, h.tx_errors, c->rx_sensor_ok, c->crc_errors, c->length_errors, c->counter_errors,
                    c->repeated_counters, c->jumped_counters, c->lost_frames, c->implausible_samples,
                    c->sensor_timeouts, c->tick_overruns, c->tx_failures, c->ignored_frames, rt_ticks, p50, p90,
                    p99, p999, pmax, rt_overruns, rt_skipped);
            if (fclose(js) != 0 || rename(tmp, stats_path) != 0) {
                rc = rc == 0 ? 4 : rc;
            }
        }
    }
    sil_bus_close(h.bus);
    return rc;
}
