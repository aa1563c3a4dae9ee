/// @file sil_bus_lcm_map.h
/// The DBC-frame <-> LCM-message table of the LCM transport (internal; sil_bus_lcm_map.c).
#ifndef SIL_BUS_LCM_MAP_H
#define SIL_BUS_LCM_MAP_H

#include "sil_bus.h"

#ifdef __cplusplus
extern "C" {
#endif

/// One DBC message on LCM.
typedef struct {
    uint32_t id;           ///< CAN ID of the DBC message
    const char *channel;   ///< LCM channel (the DBC message name)
    sil_role_t sender;     ///< which SIL end sends it (the other end subscribes)
    /// Encode @p f (an 8-byte DBC frame, E2E already applied) as the LCM type; bytes written or -1.
    int (*to_lcm)(const seat_can_frame_t *f, uint8_t *buf, int maxlen);
    /// Decode an LCM message back into the DBC frame (bit-exact); 0 ok, -1 malformed.
    int (*from_lcm)(const void *buf, int len, seat_can_frame_t *f);
} sil_lcm_map_entry_t;

extern const sil_lcm_map_entry_t sil_lcm_map[];  ///< the table
extern const unsigned sil_lcm_map_count;         ///< its length

#ifdef __cplusplus
}
#endif
#endif
