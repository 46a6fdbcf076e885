/* fz_table_impl.h: the table engine (fz_table.h), written once for every
 * precision.  Not a header of its own: runtime/fz_table_d.c, fz_table_f.c
 * and fz_table_q16.c each define the types and the handful of arithmetic
 * primitives below and then include it, so that each precision is an object
 * of its own and a build links only the one it calls.
 *
 * What a precision file defines first:
 *   FZT_R     degrees, line values and output positions (double, float,
 *             int32_t Q29)
 *   FZT_B     breakpoints and input slopes (FZT_R, or int64_t Q32.32)
 *   FZT_ACC   area and moment accumulators (FZT_R, or int64_t Q58)
 *   FZT_S(n)  n with the precision's suffix: n##_d, n##_f, n##_q16
 *   FZT_ONE   the degree 1
 *   FZT_NO_SAMPLED  when the precision has no sampled centroid (q16)
 *   FZT_FIXED and, as static functions named through FZT_S (the
 *   floating-point precisions get the plain ones below):
 *   mul(a, b)        a * b                 (degrees, a degree and a line)
 *   muls(a, b)       a * b                 (either sign)
 *   lerp(a, b, s)    a + s (b - a)         (s in [0, 1])
 *   frac(n, d)       n / d                 (in [0, 1] where it is called)
 *   xin(x)           an input as a breakpoint value
 *   mu(dv, cy, cs)   cy + dv cs: a membership from its cell's line
 *   bin(in, v)       the bin of input value v (fz_table.h)
 *   trap(x0, f0, x1, f1, A, M)  add the area and first moment of a line
 *   acc(A, a, b), accm(M, a, b) add a b to an area, to a moment
 *   centroid(out, A, M, y)      y = M / A mapped to the output (A > 0)
 *
 * One evaluation: clamp each input, find its cell (through its bins and one
 * comparison, or by binary search over the breakpoints) and keep the cell's
 * nonzero terms (at most maxact); fire only the rules those terms can reach
 * (odometer over the active terms through the dense grid index, or the
 * per-term rule lists); keep per output term the largest firing degree (ACCU
 * MAX: max over rules of clip(h_r, mu) is clip(max h_r, mu) for MIN and PROD
 * implication), and the lowest and highest term touched; then integrate the
 * upper envelope of the clipped output terms exactly: by the partition
 * closed form over the touched terms when the table has it, else segment by
 * segment, or at N sample points when a sampling peer is to be reproduced.
 *
 * No floating-point value is compared with == or != (-Wfloat-equal): the
 * tests that need equality use the invariants instead (0 <= mu <= 1, x past
 * the breakpoint found), and NaN is the value that is neither below nor at
 * or above a bound (for q16 that test is never true).
 *
 * -DFZT_SMALL leaves out the closed forms for triangle and trapezoid edges
 * and strong-partition overlaps (the general walk computes the same
 * numbers, a little slower): about 600 bytes less code, for small flash.
 */
#ifndef FZ_TABLE_IMPL_H
#define FZ_TABLE_IMPL_H

#if !defined(FZT_R) || !defined(FZT_B) || !defined(FZT_ACC) || !defined(FZT_S) || !defined(FZT_ONE)
#error "fz_table_impl.h is included by fz_table_d.c, fz_table_f.c and fz_table_q16.c only"
#endif

#include "fz_table.h"

#define R FZT_R
#define ONE_ FZT_ONE
#define HALF_ (FZT_ONE / 2)

#ifndef FZT_FIXED
/* the primitives of the floating-point precisions: plain arithmetic */
static R FZT_S(mul)(R a, R b)
{
  return a * b;
}

static R FZT_S(lerp)(R a, R b, R s)
{
  return a + s * (b - a);
}

static R FZT_S(frac)(R n, R d)
{
  return n / d;
}

static R FZT_S(xin)(R x)
{
  return x;
}

static R FZT_S(mu)(R dv, R cy, R cs)
{
  return cy + dv * cs;
}

#ifndef FZT_SMALL
/* v - brk[0] lies in [0, max - min], so the bin in [0, nbin] */
static unsigned FZT_S(bin)(const FZT_S(fzt_input) *in, R v)
{
  return (unsigned)((v - in->brk[0]) * in->bscale);
}
#endif

#ifndef FZT_SMALL
static R FZT_S(muls)(R a, R b)
{
  return a * b;
}

static void FZT_S(acc)(R *s, R a, R b)
{
  *s += a * b;
}

static void FZT_S(accm)(R *s, R a, R b)
{
  *s += a * b;
}
#endif

/* area and first moment of the line (x0, f0) - (x1, f1) */
static void FZT_S(trap)(R x0, R f0, R x1, R f1, R *A, R *M)
{
  R w = x1 - x0;
  *A += w * (f0 + f1) * (R)0.5;
  *M += w * (f0 * (x0 + x0 + x1) + f1 * (x0 + x1 + x1)) / (R)6;
}

static void FZT_S(centroid)(const FZT_S(fzt_output) *out, R A, R M, R *y)
{
  (void)out;
  *y = M / A;
}
#endif

static void FZT_S(defaults)(const FZT_S(fzt_model) *m, R *y)
{
  for (unsigned o = 0; o < m->nout; o++)
    if (m->out[o].default_kind == FZT_DEFAULT_COPY)
      y[o] = m->out[o].default_value;
}

#if FZT_MAX_SEG > 2
/* Upper envelope of k lines, line i going from a[i] at x(0) to b[i] at x(1),
 * x(s) = u + s (v - u).  Start on the highest line at s = 0; a line that ends
 * higher than the current one crosses it once, and the envelope is convex,
 * so switching to the earliest crossing each time walks it in <= k steps. */
static void FZT_S(upper)(R u, R v, unsigned k, const R *a, const R *b, FZT_ACC *A,
                         FZT_ACC *M)
{
  unsigned cur = 0;
  for (unsigned i = 1; i < k; i++)
    if (a[i] > a[cur] || (!(a[i] < a[cur]) && b[i] > b[cur]))
      cur = i;
  R s0 = 0, x0 = u, f0 = a[cur];
  for (;;) {
    unsigned next = k;
    R sn = ONE_;
    for (unsigned i = 0; i < k; i++) {
      R d = (b[i] - a[i]) - (b[cur] - a[cur]);
      if (b[i] > b[cur] && d > 0) {
        R s = FZT_S(frac)(a[cur] - a[i], d);
        if (s < s0)
          s = s0;
        if (s < sn) {
          sn = s;
          next = i;
        }
      }
    }
    if (next == k) {
      FZT_S(trap)(x0, f0, v, b[cur], A, M);
      return;
    }
    R xn = FZT_S(lerp)(u, v, sn), fn = FZT_S(lerp)(a[cur], b[cur], sn);
    FZT_S(trap)(x0, f0, xn, fn, A, M);
    s0 = sn;
    x0 = xn;
    f0 = fn;
    cur = next;
  }
}
#endif

/* The larger of two lines a1..b1, a2..b2 over [x0, x1]: they cross at most
 * once.  Two overlapping terms are the common case (strong partitions), and
 * this is much cheaper than the general walk above. */
static void FZT_S(max2)(R x0, R x1, R a1, R b1, R a2, R b2, FZT_ACC *A, FZT_ACC *M)
{
  R da = a1 - a2, db = b1 - b2;
  if ((da > 0 && db < 0) || (da < 0 && db > 0)) {
    R s = FZT_S(frac)(da, da - db), xc = FZT_S(lerp)(x0, x1, s), fc = FZT_S(lerp)(a1, b1, s);
    FZT_S(trap)(x0, da > 0 ? a1 : a2, xc, fc, A, M);
    FZT_S(trap)(xc, fc, x1, db > 0 ? b1 : b2, A, M);
  } else if (da + db >= 0) {
    FZT_S(trap)(x0, a1, x1, b1, A, M);
  } else {
    FZT_S(trap)(x0, a2, x1, b2, A, M);
  }
}

#ifndef FZT_SMALL
/* ACT MIN where one term falls 1 -> 0 while the other rises 0 -> 1 (the
 * overlap of a strong partition): f(s) = max(min(h1, 1 - s), min(h2, s))
 * over s in [0, 1] follows the falling side up to s*, where both equal
 * v = min(h1, h2, 1/2), then the rising side: four pieces, no division. */
static void FZT_S(xpair)(R p0, R p1, R h1, R h2, FZT_ACC *A, FZT_ACC *M)
{
  R v, s, q1, q2;
  if (!(h1 < HALF_) && !(h2 < HALF_)) {
    v = HALF_;
    s = HALF_;
  } else if (h1 <= h2) {
    v = h1;
    s = h1;
  } else {
    v = h2;
    s = ONE_ - h2;
  }
  q1 = ONE_ - h1 < s ? ONE_ - h1 : s;
  q2 = h2 > s ? h2 : s;
  R x1 = FZT_S(lerp)(p0, p1, q1), xs = FZT_S(lerp)(p0, p1, s), x2 = FZT_S(lerp)(p0, p1, q2);
  FZT_S(trap)(p0, h1, x1, h1, A, M);
  FZT_S(trap)(x1, h1 < ONE_ - q1 ? h1 : ONE_ - q1, xs, v, A, M);
  FZT_S(trap)(xs, v, x2, h2, A, M);
  FZT_S(trap)(x2, h2, p1, h2, A, M);
}
#endif

/* The upper envelope of k lines a[i] .. b[i] over [u, v]. */
static void FZT_S(envelope)(R u, R v, unsigned k, const R *a, const R *b, FZT_ACC *A, FZT_ACC *M)
{
  if (k == 1)
    FZT_S(trap)(u, a[0], v, b[0], A, M);
#if FZT_MAX_SEG > 2
  else if (k > 2)
    FZT_S(upper)(u, v, k, a, b, A, M);
#endif
  else
    FZT_S(max2)(u, v, a[0], b[0], a[1], b[1], A, M);
}

/* One output segment [p0, p1] with k active terms: term i is the line ya[i]
 * to yb[i] cut at height h[i] (ACT MIN) or scaled by it (ACT PROD). */
static void FZT_S(segment)(R p0, R p1, unsigned k, const R *ya, const R *yb, const R *h,
                           int prod, FZT_ACC *A, FZT_ACC *M)
{
  R a[FZT_MAX_SEG], b[FZT_MAX_SEG], s[FZT_MAX_SEG + 2];
  unsigned ns = 0;
  if (prod) {
    for (unsigned i = 0; i < k; i++) {
      a[i] = FZT_S(mul)(h[i], ya[i]);
      b[i] = FZT_S(mul)(h[i], yb[i]);
    }
    FZT_S(envelope)(p0, p1, k, a, b, A, M);
    return;
  }
#ifndef FZT_SMALL
  /* MIN: the edges of triangles and trapezoids without a division (line
   * values lie in [0, 1], so y <= 0 is y == 0 and y >= 1 is y == 1) */
  if (k == 1 && ya[0] <= 0 && yb[0] >= ONE_) {
    R xc = FZT_S(lerp)(p0, p1, h[0]);
    FZT_S(trap)(p0, 0, xc, h[0], A, M);
    FZT_S(trap)(xc, h[0], p1, h[0], A, M);
    return;
  }
  if (k == 1 && ya[0] >= ONE_ && yb[0] <= 0) {
    R xc = FZT_S(lerp)(p1, p0, h[0]);
    FZT_S(trap)(p0, h[0], xc, h[0], A, M);
    FZT_S(trap)(xc, h[0], p1, 0, A, M);
    return;
  }
  if (k == 2 && ya[0] >= ONE_ && yb[0] <= 0 && ya[1] <= 0 && yb[1] >= ONE_) {
    FZT_S(xpair)(p0, p1, h[0], h[1], A, M);
    return;
  }
  if (k == 2 && ya[0] <= 0 && yb[0] >= ONE_ && ya[1] >= ONE_ && yb[1] <= 0) {
    FZT_S(xpair)(p0, p1, h[1], h[0], A, M);
    return;
  }
#endif
  /* otherwise each line bends where it meets its height; split there */
  s[ns] = 0;
  ns++;
  for (unsigned i = 0; i < k; i++)
    if ((ya[i] < h[i] && yb[i] > h[i]) || (ya[i] > h[i] && yb[i] < h[i])) {
      R c = FZT_S(frac)(h[i] - ya[i], yb[i] - ya[i]);
      unsigned j = ns;
      while (j > 1 && s[j - 1] > c) {
        s[j] = s[j - 1];
        j--;
      }
      s[j] = c;
      ns++;
    }
  s[ns] = ONE_;
  ns++;
  for (unsigned j = 0; j + 1 < ns; j++) {
    R sa = s[j], sb = s[j + 1];
    if (!(sb > sa))
      continue;
    for (unsigned i = 0; i < k; i++) {
      R la = FZT_S(lerp)(ya[i], yb[i], sa);
      R lb = sb < ONE_ ? FZT_S(lerp)(ya[i], yb[i], sb) : yb[i];
      a[i] = la < h[i] ? la : h[i];
      b[i] = lb < h[i] ? lb : h[i];
    }
    R u = FZT_S(lerp)(p0, p1, sa), v = sb < ONE_ ? FZT_S(lerp)(p0, p1, sb) : p1;
    FZT_S(envelope)(u, v, k, a, b, A, M);
  }
}

/* exact centroid of one output, segment by segment */
static void FZT_S(cog_exact)(const FZT_S(fzt_output) *out, const R *h, int prod, FZT_ACC *A,
                             FZT_ACC *M)
{
  R ya[FZT_MAX_SEG], yb[FZT_MAX_SEG], hk[FZT_MAX_SEG];
  for (unsigned j = 0; j < out->nseg; j++) {
    unsigned k = 0;
    for (unsigned q = out->seg[j]; q < out->seg[j + 1]; q++) {
      R hh = h[out->sterm[q]];
      if (hh > 0) {
        ya[k] = out->sya[q];
        yb[k] = out->syb[q];
        hk[k] = hh;
        k++;
      }
    }
    if (k)
      FZT_S(segment)(out->p[j], out->p[j + 1], k, ya, yb, hk, prod, A, M);
  }
}

#ifndef FZT_SMALL
/* The partition closed form (fclc/emit.h) over the touched terms lo..hi,
 * numbered by place: per term the area and moment of its clipped shape, a
 * polynomial in its height, less on the segment it shares with the next the
 * part under both.  h[hi + 1] may belong to the next output: the last term
 * shares no segment (ps is 0 there), so it adds nothing. */
static void FZT_S(cog_part)(const FZT_S(fzt_output) *out, const R *h, unsigned lo, unsigned hi,
                            int prod, FZT_ACC *A, FZT_ACC *M)
{
  for (unsigned t = lo; t <= hi; t++) {
    R ht = h[t], hn = h[t + 1];
    if (prod) {
      const R *c = &out->pc[2 * t], *s = &out->ps[3 * t];
      FZT_S(acc)(A, ht, c[0]);
      FZT_S(accm)(M, ht, c[1]);
      if (ht > 0 && hn > 0) {
        /* a triangle of height ht hn / (ht + hn), its apex at ht / (ht + hn) */
        R sum = ht + hn, v = FZT_S(frac)(FZT_S(mul)(ht, hn), sum);
        R at = s[1] + FZT_S(mul)(s[2], ONE_ + FZT_S(frac)(ht, sum));
        FZT_S(acc)(A, -s[0], v);
        FZT_S(accm)(M, -FZT_S(mul)(s[0], v), at);
      }
    } else {
      const R *c = &out->pc[5 * t], *s = &out->ps[2 * t];
      R q = hn < ht ? hn : ht;
      FZT_S(acc)(A, ht, c[0] + FZT_S(muls)(ht, c[1]));
      FZT_S(accm)(M, ht, c[2] + FZT_S(muls)(ht, c[3] + FZT_S(muls)(ht, c[4])));
      q = q < HALF_ ? q : HALF_;
      q -= FZT_S(mul)(q, q);
      FZT_S(acc)(A, -s[0], q);
      FZT_S(accm)(M, -s[1], q);
    }
  }
}
#endif

#ifndef FZT_NO_SAMPLED
/* sampled centroid: the sample points of fz_eval.h's fz_sample_rule */
static void FZT_S(cog_sampled)(const FZT_S(fzt_output) *out, const R *h, int prod,
                               unsigned samples, unsigned rule, R *A, R *M)
{
  R lo = out->min, span = out->max - out->min;
  R dx = rule == 2 ? span / (R)(samples > 1 ? samples - 1 : 1) : span / (R)samples;
  R off = rule == 0 ? (R)0.5 : 0;
  unsigned j = 0;
  for (unsigned i = 0; i < samples; i++) {
    R xs = lo + ((R)i + off) * dx;
    while (j + 1 < out->nseg && xs > out->p[j + 1])
      j++;
    R f = 0, s = (xs - out->p[j]) / (out->p[j + 1] - out->p[j]);
    for (unsigned q = out->seg[j]; q < out->seg[j + 1]; q++) {
      R hh = h[out->sterm[q]];
      if (hh > 0) {
        R l = out->sya[q] + s * (out->syb[q] - out->sya[q]);
        R g = prod ? hh * l : l < hh ? l : hh;
        if (g > f)
          f = g;
      }
    }
    *A += f;
    *M += f * xs;
  }
}
#endif

/* fuzzify: the nonzero terms of each input's cell into mu[] and t[] (ma
 * slots per input), their counts into na[]; returns -1 on a NaN input
 * (after setting the defaults), else whether some input has no term */
static int FZT_S(fuzzify)(const FZT_S(fzt_model) *m, const R *x, R *y, R *mu, uint16_t *t)
{
  unsigned ma = m->maxact, nin = m->nin;
  uint16_t *na = &t[nin * ma], *idx = &na[nin];
  int empty = 0;
  for (unsigned i = 0; i < nin; i++) {
    const FZT_S(fzt_input) *in = &m->in[i];
    FZT_B v = FZT_S(xin)(x[i]);
    unsigned lo = 0, hi = in->nbrk - 1u;
    if (!(v >= in->brk[0])) {
      if (!(v < in->brk[0])) { /* NaN */
        FZT_S(defaults)(m, y);
        return -1;
      }
      v = in->brk[0];
    }
    if (v >= in->brk[hi]) {
      v = in->brk[hi];
      lo = hi;
    }
#ifndef FZT_SMALL
    if (in->bin != NULL) {
      lo = in->bin[FZT_S(bin)(in, v)];
      if (lo < hi && v >= in->brk[lo + 1])
        lo++;
      hi = lo;
    }
#endif
    while (hi - lo > 1) {
      unsigned mid = (lo + hi) / 2;
      if (in->brk[mid] <= v)
        lo = mid;
      else
        hi = mid;
    }
    unsigned c = 2 * lo + (v > in->brk[lo]), n = 0; /* v >= brk[lo] */
    FZT_B dv = v - in->brk[lo];
    /* the cell's terms are nonzero inside it; at its ends a value may round
     * to 0 or just below, which fires nothing (0 or less is no height) */
    for (unsigned j = in->cell[c]; j < in->cell[c + 1]; j++, n++) {
      mu[i * ma + n] = FZT_S(mu)(dv, in->cy[j], in->cs[j]);
      t[i * ma + n] = in->cterm[j];
    }
    na[i] = (uint16_t)n;
    idx[i] = 0;
    empty |= n == 0;
  }
  return empty;
}

/* What the grid walk reads of the model, read once: stores through t and h
 * could otherwise alias the model's fields and make the compiler reload
 * them at every combination. */
typedef struct {
  unsigned nout, gnone;
  const uint8_t *g4, *g8;
  const uint16_t *g16;
  const R *gw;
  const FZT_S(fzt_output) *out;
  R *h;
  uint16_t *lh;
} FZT_S(grid_walk);

/* one combination: rule `combo` fires with degree d; h[] keeps, per output
 * term, the largest degree that concludes it, and lh[] the lowest and
 * highest term concluded */
static void FZT_S(leaf)(const FZT_S(grid_walk) *w, R degree, uint32_t combo)
{
  const R d = w->gw != NULL ? FZT_S(mul)(degree, w->gw[combo]) : degree;
  for (unsigned o = 0, off = 0; o < w->nout; off += w->out[o].nterms, o++) {
    uint32_t g = combo * w->nout + o;
    unsigned term = w->g8 != NULL   ? w->g8[g]
                  : w->g4 != NULL   ? (unsigned)(w->g4[g >> 1] >> (4 * (g & 1))) & 15u
                                    : w->g16[g];
    if (term != w->gnone) {
      if (d > w->h[off + term])
        w->h[off + term] = d;
#ifndef FZT_SMALL /* the touched range is for the closed form only */
      if (term < w->lh[2 * o])
        w->lh[2 * o] = (uint16_t)term;
      if (term > w->lh[2 * o + 1])
        w->lh[2 * o + 1] = (uint16_t)term;
#endif
    }
  }
}

#define AND_(d, u) (prod ? FZT_S(mul)(d, u) : (u) < (d) ? (u) : (d))

#ifndef FZT_SMALL
/* One output, two or three inputs (most models): nested loops that carry
 * the degree and rule index so far, the grid read written out for the
 * table's kind (G_ reads entry r), the touched range kept in registers. */
#define ONE_LEAF_(G_, d, r)                                                     \
  do {                                                                          \
    unsigned term_ = (G_(r));                                                   \
    if (term_ != gnone) {                                                       \
      if ((d) > h[term_])                                                       \
        h[term_] = (d);                                                         \
      lo = term_ < lo ? term_ : lo;                                             \
      hi = term_ > hi ? term_ : hi;                                             \
    }                                                                           \
  } while (0)
#define WALK_(G_)                                                               \
  do {                                                                          \
    for (unsigned a = 0; a < na[0]; a++) {                                      \
      R d0 = mu[a];                                                             \
      uint32_t r0 = (uint32_t)t[a] * st[0];                                     \
      for (unsigned b = 0; b < na[1]; b++) {                                    \
        R d1 = AND_(d0, mu[ma + b]);                                            \
        uint32_t r1 = r0 + (uint32_t)t[ma + b] * st[1];                         \
        if (nin == 2) {                                                         \
          ONE_LEAF_(G_, d1, r1);                                                \
          continue;                                                             \
        }                                                                       \
        for (unsigned c = 0; c < na[2]; c++) {                                  \
          R d2 = AND_(d1, mu[2 * ma + c]);                                      \
          ONE_LEAF_(G_, d2, r1 + (uint32_t)t[2 * ma + c] * st[2]);              \
        }                                                                       \
      }                                                                         \
    }                                                                           \
  } while (0)
#define G8_(r) g8[r]
#define G4_(r) ((unsigned)(g4[(r) >> 1] >> (4 * ((r) & 1))) & 15u)
#define G16_(r) g16[r]

static void FZT_S(walk1)(const FZT_S(fzt_model) *m, const R *mu, const uint16_t *t, R *h,
                         uint16_t *lh)
{
  const unsigned ma = m->maxact, nin = m->nin, gnone = m->gnone;
  const int prod = m->and_prod;
  const uint32_t *st = m->stride;
  const uint8_t *g4 = m->g4, *g8 = m->g8;
  const uint16_t *g16 = m->g16, *na = &t[nin * ma];
  unsigned lo = lh[0], hi = lh[1];
  if (g8 != NULL)
    WALK_(G8_);
  else if (g4 != NULL)
    WALK_(G4_);
  else
    WALK_(G16_);
  lh[0] = (uint16_t)lo;
  lh[1] = (uint16_t)hi;
}

#undef ONE_LEAF_
#undef WALK_
#undef G8_
#undef G4_
#undef G16_
#endif

/* dense grid: every combination of active terms is one rule (or none),
 * through an odometer over the inputs' active terms */
static void FZT_S(fire_grid)(const FZT_S(fzt_model) *m, const R *mu, uint16_t *t, R *h)
{
  const unsigned ma = m->maxact, nin = m->nin;
  const int prod = m->and_prod;
  const uint32_t *st = m->stride;
  uint16_t *na = &t[nin * ma], *idx = &na[nin];
  FZT_S(grid_walk) w;
#ifndef FZT_SMALL
  if (m->nout == 1 && m->gw == NULL && (nin == 2 || nin == 3)) {
    FZT_S(walk1)(m, mu, t, h, &idx[nin]);
    return;
  }
#endif
  w.nout = m->nout;
  w.gnone = m->gnone;
  w.g4 = m->g4;
  w.g8 = m->g8;
  w.g16 = m->g16;
  w.gw = m->gw;
  w.out = m->out;
  w.h = h;
  w.lh = &idx[nin];
  for (;;) {
    R d = mu[idx[0]];
    uint32_t combo = (uint32_t)t[idx[0]] * st[0];
    for (unsigned i = 1, base = ma; i < nin; i++, base += ma) {
      R u = mu[base + idx[i]];
      d = AND_(d, u);
      combo += (uint32_t)t[base + idx[i]] * st[i];
    }
    FZT_S(leaf)(&w, d, combo);
    unsigned i = nin;
    while (i > 0 && ++idx[i - 1] == na[i - 1]) {
      idx[i - 1] = 0;
      i--;
    }
    if (i == 0)
      return;
  }
}

#undef AND_

/* rule lists: each rule is listed under its first premise term */
static void FZT_S(fire_lists)(const FZT_S(fzt_model) *m, const R *mu, const uint16_t *t, R *h)
{
  unsigned ma = m->maxact, nin = m->nin;
  const uint16_t *na = &t[nin * ma];
  for (unsigned i = 0; i < nin; i++)
    for (unsigned n = 0; n < na[i]; n++) {
      unsigned g = m->term_off[i] + t[i * ma + n];
      for (uint32_t j = m->afirst[g]; j < m->afirst[g + 1]; j++) {
        uint32_t r = m->arule[j];
        R d = ONE_;
        int dead = 0;
        for (uint32_t q = m->pfirst[r]; q < m->pfirst[r + 1] && !dead; q++) {
          unsigned pi = m->pin[q];
          R u = 0;
          for (unsigned z = 0; z < na[pi]; z++)
            if (t[pi * ma + z] == m->pterm[q])
              u = mu[pi * ma + z];
          dead = !(u > 0);
          d = q == m->pfirst[r] ? u : m->and_prod ? FZT_S(mul)(d, u) : u < d ? u : d;
        }
        if (dead)
          continue;
        if (m->rw)
          d = FZT_S(mul)(d, m->rw[r]);
        for (uint32_t q = m->cfirst[r]; q < m->cfirst[r + 1]; q++)
          if (d > h[m->cterm[q]])
            h[m->cterm[q]] = d;
      }
    }
}

/* each output's touched range to empty (h[] comes zeroed); returns h's
 * length */
static unsigned FZT_S(clear)(const FZT_S(fzt_model) *m, uint16_t *t)
{
  uint16_t *lh = &t[m->nin * (m->maxact + 2u)];
  unsigned nh = 0;
  for (unsigned o = 0; o < m->nout; o++) {
    lh[2 * o] = m->out[o].nterms;
    lh[2 * o + 1] = 0;
    nh += m->out[o].nterms;
  }
  return nh;
}

static void FZT_S(result)(const FZT_S(fzt_output) *out, FZT_ACC A, FZT_ACC M, R *y)
{
  if (A > 0)
    FZT_S(centroid)(out, A, M, y);
  else if (out->default_kind == FZT_DEFAULT_COPY)
    *y = out->default_value;
  else {
    /* DEFAULT NC: y keeps its value */
  }
}

/* the exact centroid of every output: the closed form where the table has
 * it, else segment by segment */
static void FZT_S(cog_all)(const FZT_S(fzt_model) *m, const R *h, const uint16_t *t, R *y)
{
  const uint16_t *lh = &t[m->nin * (m->maxact + 2u)];
  unsigned off = 0;
  (void)lh;
  for (unsigned o = 0; o < m->nout; o++) {
    const FZT_S(fzt_output) *out = &m->out[o];
    FZT_ACC A = 0, M = 0;
#ifndef FZT_SMALL
    if (out->pc != NULL) {
      if (lh[2 * o] <= lh[2 * o + 1])
        FZT_S(cog_part)(out, &h[off], lh[2 * o], lh[2 * o + 1], m->act_prod, &A, &M);
    } else
#endif
      FZT_S(cog_exact)(out, &h[off], m->act_prod, &A, &M);
    FZT_S(result)(out, A, M, &y[o]);
    off += out->nterms;
  }
}

void FZT_S(fzt_eval)(const FZT_S(fzt_model) *m, const R *x, R *y, R *mu, uint16_t *t,
                     R *h)
{
  int empty = FZT_S(fuzzify)(m, x, y, mu, t);
  if (empty < 0)
    return;
  unsigned nh = FZT_S(clear)(m, t);
  if (m->stride == NULL) {
    /* the lists do not track the touched terms: all of them */
    uint16_t *lh = &t[m->nin * (m->maxact + 2u)];
    FZT_S(fire_lists)(m, mu, t, h);
    for (unsigned o = 0; o < m->nout; o++) {
      lh[2 * o] = 0;
      lh[2 * o + 1] = (uint16_t)(m->out[o].nterms - 1u);
    }
  } else if (!empty) {
    FZT_S(fire_grid)(m, mu, t, h);
  } else {
    /* some input has no term: no rule of the grid fires */
  }
  /* a rule below min_degree does not fire: as heights are maxima over the
   * rules, dropping the heights below it is the same */
  for (unsigned k = 0; m->min_degree > 0 && k < nh; k++)
    if (h[k] < m->min_degree)
      h[k] = 0;
#ifndef FZT_NO_SAMPLED
  if (m->samples) {
    unsigned off = 0;
    for (unsigned o = 0; o < m->nout; o++) {
      FZT_ACC A = 0, M = 0;
      FZT_S(cog_sampled)(&m->out[o], &h[off], m->act_prod, m->samples, m->sample_rule, &A, &M);
      FZT_S(result)(&m->out[o], A, M, &y[o]);
      off += m->out[o].nterms;
    }
    return;
  }
#endif
  FZT_S(cog_all)(m, h, t, y);
}

/* The same for a rule grid, the exact centroid and no min_degree, which is
 * what a firmware build of FLmRB needs: calling this one lets the linker
 * drop the rule lists and the sampling. */
void FZT_S(fzt_eval_grid)(const FZT_S(fzt_model) *m, const R *x, R *y, R *mu, uint16_t *t,
                          R *h)
{
  int empty = FZT_S(fuzzify)(m, x, y, mu, t);
  if (empty < 0)
    return;
  (void)FZT_S(clear)(m, t);
  if (!empty)
    FZT_S(fire_grid)(m, mu, t, h);
  FZT_S(cog_all)(m, h, t, y);
}

#undef R
#undef ONE_
#undef HALF_

#endif
