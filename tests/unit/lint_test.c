/* lint_test.c: unit tests of evsim/lint.c's fill finder and accessory
 * channel choice on arrays with known answers. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "lint.h"

static int checks, failures;
#define ASSERT(e) do { checks++; if (!(e)) { failures++; \
  fprintf(stderr, "%s:%d: assertion failed: %s\n", __FILE__, __LINE__, #e); } } while (0)

enum { N = 6000 };
static double t[N], c[N], w0[N], w1[N], p[N], drive[N], out[N];

static double noise(unsigned *s) {
  *s = *s * 1103515245u + 12345u;
  return (double)(*s >> 8) / 16777216.0 - 0.5;
}

int main(void) {
  unsigned s = 7;
  /* fills: a noisy current with a straight line over 90 % of the log */
  for (int i = 0; i < N; i++) {
    t[i] = 0.1 * i;
    c[i] = i < 600 ? 30 + 2 * noise(&s) : 10 + 0.001 * i;
  }
  size_t ns;
  lint_span *sp = lint_fills(t, c, N, &ns);
  ASSERT(ns == 1);
  ASSERT(sp && sp[0].i0 == 600 && sp[0].i1 == N - 1);
  free(sp);
  /* the same line with no noisy part left to compare: undecided, none */
  sp = lint_fills(t + 600, c + 600, N - 600, &ns);
  ASSERT(ns == 0 && sp == NULL);
  /* a noise-free constant current: not a fill */
  for (int i = 0; i < N; i++) c[i] = 5;
  sp = lint_fills(t, c, N, &ns);
  ASSERT(ns == 0);

  /* accessory: w0 has 1 s pulses of 5 kW the battery does not show, w1 is
   * the true load; p = drive + load + noise, the drive varying */
  for (int i = 0; i < N; i++) {
    drive[i] = 8000 + 6000 * sin(t[i] / 5);
    w1[i] = 1000 + (i > 3000 ? 2000 : 0);
    w0[i] = w1[i] + ((i % 500) >= 200 && (i % 500) < 210 ? 5000 : 0);
    p[i] = drive[i] + w1[i] + 200 * noise(&s);
  }
  lint_aux_cand cand[2] = {{"w0", w0}, {"w1", w1}};
  lint_aux_choice ch;
  ASSERT(lint_aux_choose(cand, 2, t, p, drive, N, out, &ch) == 1);
  ASSERT(ch.npulse[0] == 12 && ch.nunconf[0] == 12 && ch.nunconf[1] == 0);
  ASSERT(fabs(ch.unconf_j[0] - 12 * 5000.0) < 1e-6);
  ASSERT(!ch.repaired && out[205] == w1[205]);
  /* w0 alone: kept, its pulses replaced by the level around them */
  ASSERT(lint_aux_choose(cand, 1, t, p, drive, N, out, &ch) == 0);
  ASSERT(ch.repaired && out[205] == 1000 && out[3205] == 3000 && out[199] == 1000);
  /* when the battery does show the pulses, nothing is replaced */
  for (int i = 0; i < N; i++) p[i] += w0[i] - w1[i];
  lint_aux_choose(cand, 1, t, p, drive, N, out, &ch);
  ASSERT(ch.nunconf[0] == 0 && !ch.repaired && out[205] == 6000);
  /* without the drive regressor a moving car's pulses cannot be read:
   * none is convicted wrongly here either (p shows them) */
  lint_aux_choose(cand, 1, t, p, NULL, N, out, &ch);
  ASSERT(ch.nunconf[0] == 0);
  ASSERT(lint_aux_choose(cand, 0, t, p, drive, N, out, &ch) == -1);

  printf("lint_test: %d checks, %d failures\n", checks, failures);
  return failures != 0;
}
