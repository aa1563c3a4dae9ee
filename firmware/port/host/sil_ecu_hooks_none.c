/// @file sil_ecu_hooks_none.c
/// The production `seat_ecu_sil`'s hooks (sil_ecu_hooks.h): no options, nothing changed.
#include "sil_ecu_hooks.h"

int sil_ecu_hooks_parse(const char *opt, const char *val) {
    (void)opt;
    (void)val;
    return 0;
}

void sil_ecu_hooks_usage(FILE *to) { (void)to; }

const seat_ecu_config_t *sil_ecu_hooks_config(void) { return NULL; }

bool sil_ecu_hooks_lose_tx(int64_t step) {
    (void)step;
    return false;
}

sil_ecu_rx_fate_t sil_ecu_hooks_rx(uint64_t index) {
    (void)index;
    return SIL_ECU_RX_DELIVER;
}
