/// @file sil_ecu_hooks_test.c
/// `seat_ecu_sil_test`'s hooks (firmware/port/host/sil_ecu_hooks.h): the faults the lockstep integrity test
/// (check_lockstep_integrity.py) needs the ECU process to emulate.
///   --test-ec-cutoff-dhz N   run the differentiator cut-off N dHz (1..5000) instead of the default: "another
///                            firmware build", which tools/sil must name as such
///   --test-lose-tx-step N    the SEAT_DAMPER_CMD of lockstep tick N is lost after a successful write
///   --test-lose-rx-frame N   the N-th data frame received (0-based) is lost
///   --test-delay-rx-frame N  the N-th data frame received is delivered only after the SYNC that follows it
#include "sil_ecu_hooks.h"

#include <stdlib.h>
#include <string.h>

static seat_ecu_config_t g_cfg;
static int g_use_cfg = 0;
static long long g_lose_tx_step = -1, g_lose_rx = -1, g_delay_rx = -1;

/// Parses @p val as an integer in [lo, hi]; prints one line naming @p opt and the range otherwise.
static int parse_int(const char *opt, const char *val, long long lo, long long hi, long long *out) {
    char *end = NULL;
    long long n = val != NULL ? strtoll(val, &end, 10) : 0;
    if (val == NULL || end == val || *end != '\0' || n < lo || n > hi) {
        fprintf(stderr, "seat_ecu_sil: %s '%s' not an integer in [%lld, %lld]\n", opt, val != NULL ? val : "", lo,
                hi);
        return -1;
    }
    *out = n;
    return 2;
}

int sil_ecu_hooks_parse(const char *opt, const char *val) {
    long long n = 0;
    if (strcmp(opt, "--test-ec-cutoff-dhz") == 0) {
        if (parse_int(opt, val, 1, 5000, &n) < 0) {
            return -1;
        }
        seat_ecu_config_default(&g_cfg);
        g_cfg.ec_cutoff_dHz = (uint16_t)n;
        g_use_cfg = 1;
        return 2;
    }
    long long *target = NULL;
    if (strcmp(opt, "--test-lose-tx-step") == 0) {
        target = &g_lose_tx_step;
    } else if (strcmp(opt, "--test-lose-rx-frame") == 0) {
        target = &g_lose_rx;
    } else if (strcmp(opt, "--test-delay-rx-frame") == 0) {
        target = &g_delay_rx;
    } else {
        return 0;
    }
    return parse_int(opt, val, 0, 0x7FFFFFFFFFFFFFFFLL, target);
}

void sil_ecu_hooks_usage(FILE *to) {
    fputs("test hooks (seat_ecu_sil_test only): [--test-ec-cutoff-dhz N] [--test-lose-tx-step N]\n"
          "                    [--test-lose-rx-frame N] [--test-delay-rx-frame N]\n",
          to);
}

const seat_ecu_config_t *sil_ecu_hooks_config(void) { return g_use_cfg ? &g_cfg : NULL; }

bool sil_ecu_hooks_lose_tx(int64_t step) {
    if (step != g_lose_tx_step) {
        return false;
    }
    g_lose_tx_step = -1;  // once
    return true;
}

sil_ecu_rx_fate_t sil_ecu_hooks_rx(uint64_t index) {
    if ((long long)index == g_lose_rx) {
        return SIL_ECU_RX_LOSE;
    }
    if ((long long)index == g_delay_rx) {
        return SIL_ECU_RX_DELAY;
    }
    return SIL_ECU_RX_DELIVER;
}
