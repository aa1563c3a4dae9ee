/// @file seat_frame_tool.c
/// @brief Test helper: builds frames with the firmware's seat_protocol helpers and prints them in
///        candump format (`ID#HEX`), one line per input line, so Python (cantools, crccheck, python-can)
///        can check the C encodings independently. Input lines (whitespace-separated integers):
///          sensor DEFL_UM SEQ COUNTER
///          cmd C_SEMI_Q4 MODE SEQ COUNTER
///          status MODE FAULT_BITS MAJOR MINOR PATCH SPEC_HASH COUNTER
///          counters CRC_ERR LEN_ERR CNT_ERR TIMEOUTS IMPLAUSIBLE OVERRUNS COUNTER
///        A malformed line: `line K: ...` on stderr, exit 2.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "seat_protocol.h"

static void print_frame(const seat_can_frame_t *f) {
  printf("%03X#", (unsigned)f->id);
  for (unsigned i = 0; i < f->len; ++i) printf("%02X", f->data[i]);
  printf("\n");
}

int main(void) {
  char line[512];
  long v[8];
  int lineno = 0;
  while (fgets(line, sizeof line, stdin) != NULL) {
    ++lineno;
    char kind[16];
    int n = sscanf(line, "%15s %ld %ld %ld %ld %ld %ld %ld", kind, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                   &v[6]);
    if (n <= 0) continue;
    seat_can_frame_t f;
    if (strcmp(kind, "sensor") == 0 && n == 4) {
      seat_sensor_frame_build(&f, (int32_t)v[0], (uint16_t)v[1], (uint8_t)v[2]);
    } else if (strcmp(kind, "cmd") == 0 && n == 5) {
      const seat_damper_cmd_msg_t m = {(uint16_t)v[0], (uint8_t)v[1], (uint16_t)v[2], (uint8_t)v[3]};
      seat_damper_cmd_frame_build(&f, &m);
    } else if (strcmp(kind, "status") == 0 && n == 8) {
      const seat_ecu_status_msg_t m = {(uint8_t)v[0], (uint8_t)v[1], (uint8_t)v[2], (uint8_t)v[3],
                                       (uint8_t)v[4], (uint16_t)v[5], (uint8_t)v[6]};
      seat_ecu_status_frame_build(&f, &m);
    } else if (strcmp(kind, "counters") == 0 && n == 8) {
      const seat_ecu_counters_msg_t m = {(uint8_t)v[0], (uint8_t)v[1], (uint8_t)v[2], (uint8_t)v[3],
                                         (uint8_t)v[4], (uint8_t)v[5], (uint8_t)v[6]};
      seat_ecu_counters_frame_build(&f, &m);
    } else {
      fprintf(stderr, "line %d: expected 'sensor|cmd|status|counters' with the right number of integers\n",
              lineno);
      return 2;
    }
    print_frame(&f);
  }
  return 0;
}
