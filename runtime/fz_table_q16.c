/* fz_table_q16.c: the table engine (fz_table.h) in fixed point: fzt_eval_q16
 * and fzt_eval_grid_q16, for `fclc compile --emit table --real q16`, on cores
 * without an FPU.  No floating-point type appears here, so an image that
 * uses it holds no soft-float routine; integers are at most 64 bits wide
 * (on Cortex-M0, libgcc's 64-bit multiply and divide, which are integer).
 *
 * The code is fz_table_impl.h, shared with the floating-point precisions;
 * this file gives it the integer primitives.  Formats (fz_table.h): inputs
 * Q16.16, breakpoints Q32.32 (so that a breakpoint such as -0.7, which
 * Q16.16 cannot hold, still cuts the input where it should), degrees and
 * output positions Q29 (2^29 is 1), areas and moments Q58.  Every product is
 * formed in 64 bits from operands whose ranges are known (degrees and
 * positions in [0, 2^29], a cell's line changing by at most 1 across the
 * cell), so none overflows; each rounding costs about 2^-29 of a degree or of
 * the output range, and the result is rounded to Q16.16 once, at the end.
 *
 * C leaves the right shift of a negative number to the implementation, so
 * signed quantities are shifted through asr() or divided instead.
 */
#include <stdint.h>

#define FZT_R int32_t
#define FZT_B int64_t
#define FZT_ACC int64_t
#define FZT_ONE ((int32_t)0x20000000) /* 1.0 in Q29 */
#define FZT_S(n) n##_q16
#define FZT_FIXED
#define FZT_NO_SAMPLED
#include "fz_table.h"

/* floor(v / 2^n), 0 < n < 63, without shifting a negative number */
static int64_t asr_q16(int64_t v, unsigned n)
{
  if (v >= 0) {
    return (int64_t)((uint64_t)v >> n);
  }
  return -(int64_t)((uint64_t)(-(v + 1)) >> n) - 1;
}

/* a * b of two nonnegative Q29 values (degrees, a degree and a line) */
static int32_t mul_q16(int32_t a, int32_t b)
{
  return (int32_t)(((uint64_t)(uint32_t)a * (uint32_t)b + 0x10000000u) >> 29);
}

#ifndef FZT_SMALL
/* a * b in Q29, either sign */
static int32_t muls_q16(int32_t a, int32_t b)
{
  return (int32_t)asr_q16((int64_t)a * b + 0x10000000, 29);
}
#endif

/* a + s (b - a), s in [0, 2^29] */
static int32_t lerp_q16(int32_t a, int32_t b, int32_t s)
{
  return a + (int32_t)asr_q16((int64_t)(b - a) * s + 0x10000000, 29);
}

/* n / d in Q29, clamped to [0, 1]: the callers' n and d have one sign */
static int32_t frac_q16(int32_t n, int32_t d)
{
  int64_t q = (int64_t)n * FZT_ONE / d;
  return q < 0 ? 0 : q > FZT_ONE ? FZT_ONE : (int32_t)q;
}

/* an input, Q16.16, as a breakpoint value, Q32.32 */
static int64_t xin_q16(int32_t x)
{
  return (int64_t)x * 65536;
}

#ifndef FZT_SMALL
/* v - brk[0] >= 0: the bin is a shift (q16 bins are powers of two) */
static unsigned bin_q16(const fzt_input_q16 *in, int64_t v)
{
  return (unsigned)((uint64_t)(v - in->brk[0]) >> in->bshift);
}
#endif

/* cy + dv cs: dv >= 0 is the input past its cell's breakpoint (Q32.32), cs
 * the slope (Q29 per Q32 unit); |dv cs| <= 2^61 as the line changes by at
 * most 1 over the cell */
static int32_t mu_q16(int64_t dv, int32_t cy, int64_t cs)
{
  int64_t u = cy + asr_q16(dv * cs + ((int64_t)1 << 31), 32);
  return u < 0 ? 0 : u > FZT_ONE ? FZT_ONE : (int32_t)u;
}

/* area and first moment of the line (x0, f0) - (x1, f1), x0 <= x1: all
 * four in [0, 2^29].  A is the area in Q58 and M six times the moment
 * (which saves a 64-bit division by 6 per piece: libgcc's on Cortex-M);
 * both fit, as the aggregate lies in the unit square of the normalised
 * output (A <= 1, M <= 1/2). */
static void trap_q16(int32_t x0, int32_t f0, int32_t x1, int32_t f1, int64_t *A, int64_t *M)
{
  int64_t w = (int64_t)x1 - x0;
  int64_t t = (int64_t)f0 * (2 * (int64_t)x0 + x1) + (int64_t)f1 * ((int64_t)x0 + 2 * (int64_t)x1);
  *A += (w * ((int64_t)f0 + f1)) >> 1;
  *M += w * (t >> 29) + ((w * (t & 0x1fffffff)) >> 29); /* t <= 6 2^58 */
}

#ifndef FZT_SMALL
/* a b (Q29 each) added to an area (Q58) and to six times a moment */
static void acc_q16(int64_t *s, int32_t a, int32_t b)
{
  *s += (int64_t)a * b;
}

static void accm_q16(int64_t *s, int32_t a, int32_t b)
{
  *s += 6 * ((int64_t)a * b);
}
#endif

/* y = min + (M / 6 A) span, A > 0, 0 <= M <= 6 A (the centroid lies in
 * [0, 1]) */
static void centroid_q16(const fzt_output_q16 *out, int64_t A, int64_t M, int32_t *y)
{
  uint64_t d = 6 * (uint64_t)A, n = M > 0 ? (uint64_t)M : 0u, q;
  unsigned sh = out->span_shift + 13u; /* Q29 * (span << span_shift) -> Q16.16 */
  /* scale both below 2^32 keeping 31 bits of d (n is about d or less), so
   * that n 2^29 fits */
  for (unsigned s = 16; s > 0; s >>= 1)
    if (d >> (31 + s)) {
      d >>= s;
      n >>= s;
    }
  q = ((n << 29) + d / 2) / d;
  if (q > (uint64_t)FZT_ONE) {
    q = (uint64_t)FZT_ONE;
  }
  q = (q * out->span + ((uint64_t)1 << (sh - 1))) >> sh;
  *y = (int32_t)((int64_t)out->min + (int64_t)q);
}

#include "fz_table_impl.h"
