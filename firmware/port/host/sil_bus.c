/// @file sil_bus.c
/// SocketCAN and LCM transports behind sil_bus.h. See the header for the protocol.
#define _GNU_SOURCE
#include "sil_bus.h"

#include "sil_bus_lcm.h"

#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

struct sil_bus {
    int kind;  ///< 0 = SocketCAN, 1 = LCM
    int fd;    ///< CAN socket or LCM's file descriptor
    sil_lcm_t *lcm;
};

int64_t sil_now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + (int64_t)ts.tv_nsec;
}

seat_can_frame_t sil_frame_step(uint32_t id, uint32_t step) {
    seat_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.len = 4u;
    f.data[0] = (uint8_t)(step & 0xFFu);
    f.data[1] = (uint8_t)((step >> 8) & 0xFFu);
    f.data[2] = (uint8_t)((step >> 16) & 0xFFu);
    f.data[3] = (uint8_t)((step >> 24) & 0xFFu);
    return f;
}

seat_can_frame_t sil_frame_step_aux(uint32_t id, uint32_t step, uint32_t aux) {
    seat_can_frame_t f = sil_frame_step(id, step);
    f.len = 8u;
    f.data[4] = (uint8_t)(aux & 0xFFu);
    f.data[5] = (uint8_t)((aux >> 8) & 0xFFu);
    f.data[6] = (uint8_t)((aux >> 16) & 0xFFu);
    f.data[7] = (uint8_t)((aux >> 24) & 0xFFu);
    return f;
}

uint32_t sil_frame_aux_of(const seat_can_frame_t *frame) {
    if (frame->len < 8u) {
        return 0u;
    }
    return (uint32_t)frame->data[4] | ((uint32_t)frame->data[5] << 8) | ((uint32_t)frame->data[6] << 16) |
           ((uint32_t)frame->data[7] << 24);
}

bool sil_frame_is_harness(uint32_t id) {
    return id == SIL_CAN_ID_SYNC || id == SIL_CAN_ID_ACK || id == SIL_CAN_ID_BYE || id == SIL_CAN_ID_HELLO;
}

uint32_t sil_frame_step_of(const seat_can_frame_t *frame) {
    return (uint32_t)frame->data[0] | ((uint32_t)frame->data[1] << 8) | ((uint32_t)frame->data[2] << 16) |
           ((uint32_t)frame->data[3] << 24);
}

static void set_err(char *err, unsigned errlen, const char *fmt, const char *a, const char *b) {
    if (err != NULL && errlen > 0u) {
        snprintf(err, errlen, fmt, a, b);
    }
}

/// Wait until @p fd is readable or the deadline passes. 1 readable, 0 timeout, -1 error/EINTR.
static int wait_readable(int fd, int64_t timeout_us) {
    struct pollfd p = {.fd = fd, .events = POLLIN, .revents = 0};
    int ms;
    if (timeout_us < 0) {
        ms = -1;
    } else {
        int64_t m = (timeout_us + 999) / 1000;  // round up: never spin on a sub-ms remainder
        ms = m > 1000000 ? 1000000 : (int)m;
    }
    int r = poll(&p, 1, ms);
    if (r < 0) {
        return -1;
    }
    if (r == 0) {
        return 0;
    }
    if ((p.revents & (POLLERR | POLLNVAL)) != 0) {
        errno = EIO;
        return -1;
    }
    return 1;
}

static sil_bus_t *open_can(const char *iface, char *err, unsigned errlen) {
    int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        set_err(err, errlen, "socketcan:%s: cannot open an AF_CAN socket (%s; does the kernel have CAN?)", iface,
                strerror(errno));
        return NULL;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    if (strlen(iface) >= sizeof ifr.ifr_name) {
        close(fd);
        set_err(err, errlen, "socketcan:%s: interface name too long%s", iface, "");
        return NULL;
    }
    strcpy(ifr.ifr_name, iface);
    if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        set_err(err, errlen, "socketcan:%s: no such interface (%s)", iface, strerror(errno));
        close(fd);
        return NULL;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        set_err(err, errlen, "socketcan:%s: bind failed (%s)", iface, strerror(errno));
        close(fd);
        return NULL;
    }
    // Larger receive buffer: the plant may burst a few frames per step.
    int rcv = 1 << 20;
    (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcv, sizeof rcv);
    sil_bus_t *b = calloc(1, sizeof *b);
    if (b == NULL) {
        close(fd);
        set_err(err, errlen, "socketcan:%s: %s", iface, "out of memory");
        return NULL;
    }
    b->kind = 0;
    b->fd = fd;
    return b;
}

sil_bus_t *sil_bus_open(const char *spec, sil_role_t role, char *err, unsigned errlen) {
    if (spec == NULL) {
        set_err(err, errlen, "bus spec missing%s%s", "", "");
        return NULL;
    }
    if (strncmp(spec, "socketcan:", 10) == 0 && spec[10] != '\0') {
        return open_can(spec + 10, err, errlen);
    }
    if (strcmp(spec, "lcm") == 0 || strncmp(spec, "lcm:", 4) == 0) {
        const char *url = spec[3] == ':' ? spec + 4 : SIL_LCM_DEFAULT_URL;
        sil_lcm_t *l = sil_lcm_open(url, role, err, errlen);
        if (l == NULL) {
            return NULL;
        }
        sil_bus_t *b = calloc(1, sizeof *b);
        if (b == NULL) {
            sil_lcm_close(l);
            return NULL;
        }
        b->kind = 1;
        b->lcm = l;
        b->fd = sil_lcm_fd(l);
        return b;
    }
    set_err(err, errlen, "bus spec '%s' not one of: socketcan:IFACE, lcm, lcm:URL%s", spec, "");
    return NULL;
}

int sil_bus_send(sil_bus_t *bus, const seat_can_frame_t *frame) {
    if (bus->kind == 1) {
        return sil_lcm_send(bus->lcm, frame);
    }
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = frame->id & CAN_SFF_MASK;
    cf.can_dlc = frame->len > 8u ? 8u : frame->len;
    memcpy(cf.data, frame->data, cf.can_dlc);
    for (int tries = 0; tries < 1000; ++tries) {
        ssize_t n = write(bus->fd, &cf, sizeof cf);
        if (n == (ssize_t)sizeof cf) {
            return 0;
        }
        if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) {
            struct pollfd p = {.fd = bus->fd, .events = POLLOUT, .revents = 0};
            (void)poll(&p, 1, 1);
            continue;
        }
        if (n < 0 && errno == EINTR) {
            continue;
        }
        return -1;
    }
    errno = ENOBUFS;
    return -1;
}

int sil_bus_recv(sil_bus_t *bus, seat_can_frame_t *frame, int64_t timeout_us) {
    if (bus->kind == 1) {
        return sil_lcm_recv(bus->lcm, frame, timeout_us);
    }
    int64_t deadline = timeout_us < 0 ? -1 : sil_now_ns() + timeout_us * 1000;
    for (;;) {
        struct can_frame cf;
        ssize_t n = read(bus->fd, &cf, sizeof cf);
        if (n == (ssize_t)sizeof cf) {
            if ((cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) {
                continue;  // not a classic data frame of ours
            }
            frame->id = cf.can_id & CAN_SFF_MASK;
            frame->len = cf.can_dlc > 8u ? 8u : cf.can_dlc;
            memset(frame->data, 0, sizeof frame->data);
            memcpy(frame->data, cf.data, frame->len);
            return 1;
        }
        if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
            return -1;
        }
        int64_t left_us = -1;
        if (deadline >= 0) {
            left_us = (deadline - sil_now_ns()) / 1000;
            if (left_us <= 0) {
                return 0;
            }
        }
        int r = wait_readable(bus->fd, left_us);
        if (r <= 0) {
            return r;
        }
    }
}

int sil_bus_publish_raw(sil_bus_t *bus, const char *channel, const void *data, unsigned len) {
    if (bus->kind != 1) {
        return 1;
    }
    return sil_lcm_publish_raw(bus->lcm, channel, data, len);
}

int sil_bus_fd(const sil_bus_t *bus) { return bus->fd; }

void sil_bus_close(sil_bus_t *bus) {
    if (bus == NULL) {
        return;
    }
    if (bus->kind == 1) {
        sil_lcm_close(bus->lcm);
    } else {
        close(bus->fd);
    }
    free(bus);
}

// Shared by the LCM transport.
int sil_bus_wait_readable(int fd, int64_t timeout_us) { return wait_readable(fd, timeout_us); }
