/// @file sil_ecu_hooks.h
/// The test seam of `seat_ecu_sil`: the few places where a test build may make the ECU process misbehave
/// the way an operating system or a stale binary would (tests/sil/check_lockstep_integrity.py).
///
/// Two implementations, one per executable, both built from the same seat_ecu_sil.c:
///  - `seat_ecu_sil` (production) links sil_ecu_hooks_none.c: no options, every hook a no-op;
///  - `seat_ecu_sil_test` (tests/sil only) links tests/sil/sil_ecu_hooks_test.c, which adds the options
///    --test-ec-cutoff-dhz, --test-lose-tx-step, --test-lose-rx-frame and --test-delay-rx-frame.
/// The hooks act in lockstep mode only.
#ifndef SIL_ECU_HOOKS_H
#define SIL_ECU_HOOKS_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "seat_ecu.h"

#ifdef __cplusplus
extern "C" {
#endif

/// What happens to a received data (non-harness) frame.
typedef enum {
    SIL_ECU_RX_DELIVER = 0,  ///< hand it to the application now (always, in production)
    SIL_ECU_RX_LOSE = 1,     ///< drop it, as if the OS lost it
    SIL_ECU_RX_DELAY = 2,    ///< hold it and deliver it after the next SYNC (it overtook its SYNC)
} sil_ecu_rx_fate_t;

/// Parses a hook option. @p opt is argv[i], @p val argv[i+1] (NULL when there is none).
/// @return 2 when both were consumed, 0 when @p opt is not a hook option, -1 when its value is missing or
///         out of range (one line naming the option and the allowed range is on stderr; exit 2).
int sil_ecu_hooks_parse(const char *opt, const char *val);

/// Prints the hook options' usage lines (nothing in production).
void sil_ecu_hooks_usage(FILE *to);

/// The application configuration to run instead of the default one, or NULL for the default.
const seat_ecu_config_t *sil_ecu_hooks_config(void);

/// True when the SEAT_DAMPER_CMD of lockstep tick @p step is to be lost after a successful write.
bool sil_ecu_hooks_lose_tx(int64_t step);

/// The fate of the @p index-th data frame received (0-based, counted over the whole run).
sil_ecu_rx_fate_t sil_ecu_hooks_rx(uint64_t index);

#ifdef __cplusplus
}
#endif

#endif
