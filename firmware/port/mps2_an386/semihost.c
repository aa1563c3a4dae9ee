/// @file semihost.c
/// ARM semihosting calls (see semihost.h). Operation number in r0, pointer to the argument block in r1,
/// result in r0; `bkpt 0xab` traps into the debugger/emulator.
#include "semihost.h"

enum {
  SYS_OPEN = 0x01, SYS_CLOSE = 0x02, SYS_WRITE0 = 0x04, SYS_WRITE = 0x05, SYS_READ = 0x06,
  SYS_GET_CMDLINE = 0x15, SYS_EXIT_EXTENDED = 0x20,
};
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u

static int32_t sh_call(uint32_t op, const void *arg) {
  register uint32_t r0 __asm__("r0") = op;
  register const void *r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return (int32_t)r0;
}

static uint32_t str_len(const char *s) {
  uint32_t n = 0;
  while (s[n] != '\0') { ++n; }
  return n;
}

int32_t sh_open(const char *path, uint32_t mode) {
  const uint32_t a[3] = {(uint32_t)(uintptr_t)path, mode, str_len(path)};
  return sh_call(SYS_OPEN, a);
}

int32_t sh_close(int32_t fd) {
  const uint32_t a[1] = {(uint32_t)fd};
  return sh_call(SYS_CLOSE, a);
}

int32_t sh_read(int32_t fd, void *buf, uint32_t len) {
  const uint32_t a[3] = {(uint32_t)fd, (uint32_t)(uintptr_t)buf, len};
  const int32_t not_read = sh_call(SYS_READ, a); /* returns the number of bytes NOT read */
  if (not_read < 0 || (uint32_t)not_read > len) { return -1; }
  return (int32_t)(len - (uint32_t)not_read);
}

int32_t sh_write(int32_t fd, const void *buf, uint32_t len) {
  const uint32_t a[3] = {(uint32_t)fd, (uint32_t)(uintptr_t)buf, len};
  return sh_call(SYS_WRITE, a) == 0 ? 0 : -1; /* returns the number of bytes NOT written */
}

void sh_puts(const char *s) { (void)sh_call(SYS_WRITE0, s); }

int32_t sh_cmdline(char *buf, uint32_t len) {
  uint32_t a[2] = {(uint32_t)(uintptr_t)buf, len};
  return sh_call(SYS_GET_CMDLINE, a) == 0 ? 0 : -1;
}

_Noreturn void sh_exit(int32_t status) {
  const uint32_t a[2] = {ADP_STOPPED_APPLICATION_EXIT, (uint32_t)status};
  for (;;) { (void)sh_call(SYS_EXIT_EXTENDED, a); }
}

uint32_t sh_split_words(char *line, char *words[], uint32_t max) {
  uint32_t n = 0;
  char *p = line;
  while (*p != '\0' && n < max) {
    while (*p == ' ') { *p++ = '\0'; }
    if (*p == '\0') { break; }
    words[n++] = p;
    while (*p != '\0' && *p != ' ') { ++p; }
  }
  return n;
}

char *sh_utoa(uint32_t v, char *buf) {
  char tmp[10];
  uint32_t n = 0;
  do { tmp[n++] = (char)('0' + (v % 10u)); v /= 10u; } while (v != 0u);
  for (uint32_t i = 0; i < n; ++i) { buf[i] = tmp[n - 1u - i]; }
  buf[n] = '\0';
  return buf;
}
