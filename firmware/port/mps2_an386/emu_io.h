/// @file emu_io.h
/// Command-line and file helpers of the emulator images: `qemu ... -semihosting-config
/// enable=on,target=native,arg=IMAGE,arg=IN,arg=OUT` gives the image its input and output file names.
#ifndef SEAT_EMU_IO_H
#define SEAT_EMU_IO_H

#include <stdint.h>

#include "semihost.h"

/// Exit statuses of the emulator images (qemu's own exit status).
enum {
  EMU_OK = 0,
  EMU_ERR_USAGE = 2,   ///< missing arguments
  EMU_ERR_OPEN = 3,    ///< a file could not be opened
  EMU_ERR_IO = 4,      ///< read/write failed or truncated input
  EMU_ERR_RUN = 5,     ///< the scripted run reported an error
  EMU_ERR_CALIB = 6,   ///< bench: the instruction-count calibration failed
};

/// Fetch the semihosting command line and split it; @return the word count (0 on failure).
static inline uint32_t emu_args(char *buf, uint32_t len, char *argv[], uint32_t max) {
  if (sh_cmdline(buf, len) != 0) { return 0u; }
  return sh_split_words(buf, argv, max);
}

/// Print "image: message NAME\n" on the console.
static inline void emu_fail(const char *image, const char *msg, const char *name) {
  sh_puts(image);
  sh_puts(": ");
  sh_puts(msg);
  sh_puts(" ");
  sh_puts(name);
  sh_puts("\n");
}

#endif
