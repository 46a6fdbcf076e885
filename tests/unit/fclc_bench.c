/* fclc_bench.c: how long the front end takes on a model (make bench).
 *
 * Reads the file once, then parses and checks it (sema, the coverage
 * warnings included) from memory again and again through fclc_check_buffer,
 * and prints the mean time per pass: no process start, no disk.
 *
 * usage: fclc_bench MODEL.fcl [PASSES]
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "libfclc.h"

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: fclc_bench MODEL.fcl [PASSES]\n");
    return 2;
  }
  int passes = argc > 2 ? atoi(argv[2]) : 200;
  FILE *f = fopen(argv[1], "rb");
  if (!f) {
    perror(argv[1]);
    return 2;
  }
  static char buf[1 << 22];
  size_t n = fread(buf, 1, sizeof buf, f);
  fclose(f);
  if (fclc_check_buffer(argv[1], buf, n, true) != 0) {
    fprintf(stderr, "%s has errors\n", argv[1]);
    return 1;
  }
  struct timespec t0, t1;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (int i = 0; i < passes; i++) fclc_check_buffer(argv[1], buf, n, true);
  clock_gettime(CLOCK_MONOTONIC, &t1);
  double ms = ((double)(t1.tv_sec - t0.tv_sec) * 1e3 + (double)(t1.tv_nsec - t0.tv_nsec) / 1e6) / passes;
  printf("fclc front end on %s (%zu bytes): %.3f ms per parse + check, mean of %d\n", argv[1], n, ms, passes);
  return 0;
}
