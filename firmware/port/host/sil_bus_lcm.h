/// @file sil_bus_lcm.h
/// LCM transport behind sil_bus.h (internal). Each DBC frame travels as the LCM mirror type that carries
/// the same signal values (firmware/protocol/*.lcm, generated from the DBC) on a channel named after the
/// DBC message (e.g. `SEAT_SENSOR`); the harness SYNC/ACK/BYE frames travel as `sil_step_t`.
#ifndef SIL_BUS_LCM_H
#define SIL_BUS_LCM_H

#include "sil_bus.h"

#ifdef __cplusplus
extern "C" {
#endif

/// An open LCM transport (opaque).
typedef struct sil_lcm sil_lcm_t;

/// Open LCM on @p url; subscribes to what @p role receives. NULL on error (message in @p err).
sil_lcm_t *sil_lcm_open(const char *url, sil_role_t role, char *err, unsigned errlen);
/// Publish @p frame as its LCM type. 0 ok, -1 error (unknown ID or LCM failure).
int sil_lcm_send(sil_lcm_t *l, const seat_can_frame_t *frame);
/// Like sil_bus_recv().
int sil_lcm_recv(sil_lcm_t *l, seat_can_frame_t *frame, int64_t timeout_us);
/// Publish raw bytes on a channel. 0 ok, -1 error.
int sil_lcm_publish_raw(sil_lcm_t *l, const char *channel, const void *data, unsigned len);
/// LCM's file descriptor.
int sil_lcm_fd(const sil_lcm_t *l);
/// Close and free.
void sil_lcm_close(sil_lcm_t *l);

/// Poll helper shared with sil_bus.c: 1 readable, 0 timeout, -1 error/EINTR.
int sil_bus_wait_readable(int fd, int64_t timeout_us);

#ifdef __cplusplus
}
#endif
#endif
