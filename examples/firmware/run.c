/* run.c: evaluates the compiled FLmRB on a fixed set of input vectors and
 * writes each output's bit pattern in hex, one line per vector, so a
 * firmware run under QEMU and a host run can be compared for identity.
 *
 * The inputs come from an integer generator (the same sequence anywhere)
 * scaled into each input's range with a few float operations that are
 * exact or correctly rounded under IEEE 754, plus every corner of the range
 * box and a NaN.  FW_REAL (float or double) is the --real of the build and
 * FW_HEADER the generated header; the model's prefix is flmrb. */
#include <stdint.h>
#include <string.h>

#include "fw.h"
#include FW_HEADER

#define FW_N 2000

static uint32_t lcg = 20150601u;

static FW_REAL draw(FW_REAL lo, FW_REAL hi)
{
  lcg = lcg * 1664525u + 1013904223u;
  /* 24 random bits: an exact fraction in [0, 1) for float and double */
  FW_REAL u = (FW_REAL)(lcg >> 8) / (FW_REAL)16777216.0;
  return lo + (hi - lo) * u;
}

static void hex(char *p, uint64_t v, int digits)
{
  for (int i = digits - 1; i >= 0; i--) {
    p[i] = "0123456789abcdef"[v & 15];
    v >>= 4;
  }
}

static void put(const flmrb_outputs *o, unsigned k)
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
  static const FW_REAL lo[3] = { (FW_REAL)-0.7, (FW_REAL)-3.5, (FW_REAL)-20.0 };
  static const FW_REAL hi[3] = { (FW_REAL)0.05, (FW_REAL)3.5, (FW_REAL)20.0 };
  flmrb_outputs out = { 0 };
  unsigned k = 0;
  for (; k < FW_N; k++) {
    flmrb_inputs in = { draw(lo[0], hi[0]), draw(lo[1], hi[1]), draw(lo[2], hi[2]) };
    flmrb_eval(&in, &out);
    put(&out, k);
  }
  for (unsigned c = 0; c < 8; c++, k++) {
    flmrb_inputs in = { c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2] };
    flmrb_eval(&in, &out);
    put(&out, k);
  }
  flmrb_inputs nan_in = { lo[0], (FW_REAL)0.0, (FW_REAL)0.0 };
  memset(&nan_in.a, 0xff, sizeof nan_in.a); /* a quiet NaN */
  flmrb_eval(&nan_in, &out);
  put(&out, k);
  fw_write("end\n");
  return 0;
}
