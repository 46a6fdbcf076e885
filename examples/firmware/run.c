/* run.c: evaluates the compiled FLmRB on a fixed set of input vectors and
 * writes each output's bit pattern in hex, one line per vector, so a
 * firmware run under QEMU and a host run can be compared for identity.
 *
 * The inputs come from an integer generator (the same sequence anywhere)
 * scaled into each input's range with a few float operations that are
 * exact or correctly rounded under IEEE 754 (for q16, integer operations
 * only), plus every corner of the range box and, for float and double, a
 * NaN.  FW_REAL (float, double or int32_t) is the --real of the build, FW_Q16
 * set for q16, FW_STEM the generated symbols' stem (flmrb_f, ...) and
 * FW_HEADER the generated header.  With FW_N 32 and FW_MARK (the cycles
 * build, examples/firmware/cycles.awk), each evaluation of a random vector
 * is bracketed by calls of fw_mark, whose entries the QEMU trace shows. */
#include <stdint.h>
#include <string.h>

#include "fw.h"
#include FW_HEADER

#ifndef FW_N
#define FW_N 2000
#endif
#define FW_CAT_(a, b) a##b
#define FW_CAT(a, b) FW_CAT_(a, b)
#define FW_T(x) FW_CAT(FW_STEM, x)

#define FW_EVAL(in, out) FW_T(_eval)(in, out)
#ifdef FW_MARK
__attribute__((noinline)) void fw_mark(void)
{
  __asm__ volatile("" ::: "memory");
}
#define FW_EVAL_RANDOM(in, out) (fw_mark(), FW_EVAL(in, out), fw_mark())
#else
#define FW_EVAL_RANDOM(in, out) FW_EVAL(in, out)
#endif

static uint32_t lcg = 20150601u;

#ifdef FW_Q16
/* lo + (hi - lo) u, u the next 24 random bits as a fraction, in Q16.16 */
static FW_REAL draw(FW_REAL lo, FW_REAL hi)
{
  lcg = lcg * 1664525u + 1013904223u;
  return (FW_REAL)(lo + (((int64_t)hi - lo) * (int64_t)(lcg >> 8) >> 24));
}
#else
static FW_REAL draw(FW_REAL lo, FW_REAL hi)
{
  lcg = lcg * 1664525u + 1013904223u;
  /* 24 random bits: an exact fraction in [0, 1) for float and double */
  FW_REAL u = (FW_REAL)(lcg >> 8) / (FW_REAL)16777216.0;
  return lo + (hi - lo) * u;
}
#endif

static void hex(char *p, uint64_t v, int digits)
{
  for (int i = digits - 1; i >= 0; i--) {
    p[i] = "0123456789abcdef"[v & 15];
    v >>= 4;
  }
}

static void put(const FW_T(_outputs) *o, unsigned k)
{
  char line[40];
  uint64_t bits = 0;
  memcpy(&bits, &o->beta, sizeof o->beta);
  hex(line, k, 4);
  line[4] = ' ';
  hex(line + 5, bits, (int)(2 * sizeof o->beta));
  line[5 + 2 * sizeof o->beta] = '\n';
  line[6 + 2 * sizeof o->beta] = 0;
  fw_write(line);
}

int main(void)
{
  /* q16: the ranges in Q16.16 (-0.7 and 0.05 rounded, the others exact) */
  static const FW_REAL lo[3] = {
#ifdef FW_Q16
    -45875, -229376, -1310720
#else
    (FW_REAL)-0.7, (FW_REAL)-3.5, (FW_REAL)-20.0
#endif
  };
  static const FW_REAL hi[3] = {
#ifdef FW_Q16
    3277, 229376, 1310720
#else
    (FW_REAL)0.05, (FW_REAL)3.5, (FW_REAL)20.0
#endif
  };
  FW_T(_outputs) out = { 0 };
  unsigned k = 0;
  for (; k < FW_N; k++) {
    FW_T(_inputs) in = { draw(lo[0], hi[0]), draw(lo[1], hi[1]), draw(lo[2], hi[2]) };
    FW_EVAL_RANDOM(&in, &out);
    put(&out, k);
  }
  for (unsigned c = 0; c < 8; c++, k++) {
    FW_T(_inputs) in = { c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2] };
    FW_EVAL(&in, &out);
    put(&out, k);
  }
#ifndef FW_Q16
  FW_T(_inputs) nan_in = { lo[0], (FW_REAL)0.0, (FW_REAL)0.0 };
  memset(&nan_in.a, 0xff, sizeof nan_in.a); /* a quiet NaN */
  FW_EVAL(&nan_in, &out);
  put(&out, k);
#endif
  fw_write("end\n");
  return 0;
}
