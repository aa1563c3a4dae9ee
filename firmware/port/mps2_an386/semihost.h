/// @file semihost.h
/// ARM semihosting (the "Arm-compatible semihosting" ABI, BKPT 0xAB on M-profile) for the emulator port.
///
/// QEMU services these calls when started with `-semihosting-config enable=on,target=native`: host file
/// I/O for the test vectors and results, the console, the command line, and the exit status
/// (SYS_EXIT_EXTENDED) that ctest sees as qemu's own exit code. Only the calls the test and bench images
/// need are wrapped. Not for the MCU image: on real hardware without a debugger BKPT would fault.
#ifndef SEAT_SEMIHOST_H
#define SEAT_SEMIHOST_H

#include <stddef.h>
#include <stdint.h>

/// Open modes of SYS_OPEN (index into the fopen mode table of the semihosting spec).
enum {
  SH_MODE_RB = 1, ///< "rb"
  SH_MODE_WB = 5, ///< "wb" (create/truncate)
};

/// Open a host file. @p path NUL-terminated, relative to qemu's working directory.
/// @return a handle >= 0, or -1 on error.
int32_t sh_open(const char *path, uint32_t mode);

/// Close a handle from sh_open. @return 0 on success.
int32_t sh_close(int32_t fd);

/// Read up to @p len bytes. @return the number of bytes read (0 at end of file), -1 on error.
int32_t sh_read(int32_t fd, void *buf, uint32_t len);

/// Write exactly @p len bytes. @return 0 on success, -1 if not everything was written.
int32_t sh_write(int32_t fd, const void *buf, uint32_t len);

/// Write a NUL-terminated string to the emulator's console (stderr of qemu).
void sh_puts(const char *s);

/// Fetch the command line (from `-semihosting-config ...,arg=A,arg=B`, joined by spaces) into @p buf.
/// @return 0 on success, -1 if unavailable or too long for @p len.
int32_t sh_cmdline(char *buf, uint32_t len);

/// End the emulation with @p status as qemu's exit status (SYS_EXIT_EXTENDED, reason
/// ADP_Stopped_ApplicationExit). Never returns.
_Noreturn void sh_exit(int32_t status);

/// Split @p line in place at spaces into at most @p max words. @return the number of words.
uint32_t sh_split_words(char *line, char *words[], uint32_t max);

/// Format @p v as unsigned decimal into @p buf (size >= 11). @return buf.
char *sh_utoa(uint32_t v, char *buf);

#endif
