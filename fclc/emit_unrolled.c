/* emit_unrolled.c: `--emit unrolled`, the model as straight-line C.
 *
 * Same plan as the table back end (emit_plan.c), printed as code: each input
 * is clamped and its cell found (through a table of equal bins narrower than
 * any gap between breakpoints and one comparison, else by a branch-free count
 * of the breakpoints passed or a branch-free binary search); the cell gives a
 * fixed number of term slots (maxact, 2 for terms that overlap pairwise),
 * unused slots having mu = 0.  For a rule grid every slot combination is
 * written out, 2^n of them for n pairwise inputs: its degree is the AND of
 * the slots' mu, its rule the dense index sum term*stride, and there is no
 * loop over rules.  Rule lists become a switch on each slot's term holding
 * the rules anchored there.  An output whose terms are triangle and
 * trapezoid edges overlapping pairwise (FLmRB's) gets a closed form over the
 * terms the rules touched, lowest to highest; any other is integrated
 * segment by segment with the segment ends and line values as constants.
 *
 * --real q16 prints the same in integers (fz_table.h's formats, with the
 * few helpers it needs at the top of the file), for outputs of the closed
 * form; the check says why another output cannot have it.  Models outside
 * the fast subset take the general path (emit_table.c).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "emit.h"

/* Print a template: $P is the prefix, $R the real type, $H "0.5" and $6 "6"
 * as literals of that type. */
static void tput(FILE *f, const emit_opts *o, const char *s)
{
  for (; *s; s++) {
    if (*s != '$') {
      fputc(*s, f);
      continue;
    }
    s++;
    if (*s == 'P')
      fputs(o->prefix, f);
    else if (*s == 'R')
      fputs(EMIT_FLOAT(o) ? "float" : "double", f);
    else if (*s == 'H')
      fputs(EMIT_FLOAT(o) ? "0.5f" : "0.5", f);
    else if (*s == '6')
      fputs(EMIT_FLOAT(o) ? "6.0f" : "6.0", f);
  }
}

static const char trap_src[] =
  "/* area and first moment of the line (x0, f0) - (x1, f1) */\n"
  "static void $P_trap($R x0, $R f0, $R x1, $R f1, $R *A, $R *M)\n"
  "{\n"
  "  $R w = x1 - x0;\n"
  "  *A += w * (f0 + f1) * $H;\n"
  "  *M += w * (f0 * (x0 + x0 + x1) + f1 * (x0 + x1 + x1)) / $6;\n"
  "}\n\n";

static const char seg1_min_src[] =
  "/* one term on [p0, p1]: the line ya..yb cut at height h */\n"
  "static void $P_seg1($R p0, $R p1, $R ya, $R yb, $R h, $R *A, $R *M)\n"
  "{\n"
  "  $R fa = ya < h ? ya : h, fb = yb < h ? yb : h;\n"
  "  if ((ya < h && yb > h) || (ya > h && yb < h)) {\n"
  "    $R xc = p0 + (h - ya) / (yb - ya) * (p1 - p0);\n"
  "    $P_trap(p0, fa, xc, h, A, M);\n"
  "    $P_trap(xc, h, p1, fb, A, M);\n"
  "  } else {\n"
  "    $P_trap(p0, fa, p1, fb, A, M);\n"
  "  }\n"
  "}\n\n";

static const char seg1_prod_src[] =
  "/* one term on [p0, p1]: the line ya..yb scaled by h */\n"
  "static void $P_seg1($R p0, $R p1, $R ya, $R yb, $R h, $R *A, $R *M)\n"
  "{\n"
  "  $P_trap(p0, h * ya, p1, h * yb, A, M);\n"
  "}\n\n";

/* the edges of triangles and trapezoids, cut at h (MIN) or scaled (PROD) */
static const char up_min_src[] =
  "static void $P_up($R p0, $R p1, $R h, $R *A, $R *M) /* 0 rising to 1 */\n"
  "{\n"
  "  $R xc = p0 + h * (p1 - p0);\n"
  "  $P_trap(p0, 0, xc, h, A, M);\n"
  "  $P_trap(xc, h, p1, h, A, M);\n"
  "}\n\n";
static const char down_min_src[] =
  "static void $P_down($R p0, $R p1, $R h, $R *A, $R *M) /* 1 falling to 0 */\n"
  "{\n"
  "  $R xc = p1 - h * (p1 - p0);\n"
  "  $P_trap(p0, h, xc, h, A, M);\n"
  "  $P_trap(xc, h, p1, 0, A, M);\n"
  "}\n\n";
static const char up_prod_src[] =
  "static void $P_up($R p0, $R p1, $R h, $R *A, $R *M) /* 0 rising to 1 */\n"
  "{\n"
  "  $P_trap(p0, 0, p1, h, A, M);\n"
  "}\n\n";
static const char down_prod_src[] =
  "static void $P_down($R p0, $R p1, $R h, $R *A, $R *M) /* 1 falling to 0 */\n"
  "{\n"
  "  $P_trap(p0, h, p1, 0, A, M);\n"
  "}\n\n";
static const char flat_src[] =
  "static void $P_flat($R p0, $R p1, $R h, $R *A, $R *M) /* 1 throughout */\n"
  "{\n"
  "  $P_trap(p0, h, p1, h, A, M);\n"
  "}\n\n";

/* Where one term falls 1 -> 0 while the next rises 0 -> 1 (the overlap of
 * a strong partition), f(s) = max(min(h1, 1 - s), min(h2, s)) over s in
 * [0, 1]: the falling side holds until s*, where both equal
 * v = min(h1, h2, 1/2), then the rising side.  Four pieces, no division. */
static const char xpair_min_src[] =
  "static void $P_xpair($R p0, $R p1, $R h1, $R h2, $R *A, $R *M)\n"
  "{\n"
  "  $R w = p1 - p0, v, s, q1, q2;\n"
  "  if (!(h1 < $H) && !(h2 < $H)) {\n"
  "    v = s = $H;\n"
  "  } else if (h1 <= h2) {\n"
  "    v = s = h1;\n"
  "  } else {\n"
  "    v = h2;\n"
  "    s = 1 - h2;\n"
  "  }\n"
  "  q1 = 1 - h1 < s ? 1 - h1 : s;\n"
  "  q2 = h2 > s ? h2 : s;\n"
  "  $P_trap(p0, h1, p0 + q1 * w, h1, A, M);\n"
  "  $P_trap(p0 + q1 * w, h1 < 1 - q1 ? h1 : 1 - q1, p0 + s * w, v, A, M);\n"
  "  $P_trap(p0 + s * w, v, p0 + q2 * w, h2, A, M);\n"
  "  $P_trap(p0 + q2 * w, h2, p1, h2, A, M);\n"
  "}\n\n";
static const char xpair_prod_src[] =
  "static void $P_xpair($R p0, $R p1, $R h1, $R h2, $R *A, $R *M)\n"
  "{\n"
  "  $R s = h1 / (h1 + h2), xc = p0 + s * (p1 - p0), v = h1 * (1 - s);\n"
  "  $P_trap(p0, h1, xc, v, A, M);\n"
  "  $P_trap(xc, v, p1, h2, A, M);\n"
  "}\n\n";

/* two overlapping terms, the usual case: the larger of two lines over
 * [x0, x1], which cross at most once */
static const char max2_src[] =
  "/* area and moment of the larger of two lines a1..b1 and a2..b2 over [x0, x1] */\n"
  "static void $P_max2($R x0, $R x1, $R a1, $R b1, $R a2, $R b2, $R *A, $R *M)\n"
  "{\n"
  "  $R da = a1 - a2, db = b1 - b2;\n"
  "  if ((da > 0 && db < 0) || (da < 0 && db > 0)) {\n"
  "    $R s = da / (da - db), xc = x0 + s * (x1 - x0), fc = a1 + s * (b1 - a1);\n"
  "    $P_trap(x0, da > 0 ? a1 : a2, xc, fc, A, M);\n"
  "    $P_trap(xc, fc, x1, db > 0 ? b1 : b2, A, M);\n"
  "  } else if (da + db >= 0) {\n"
  "    $P_trap(x0, a1, x1, b1, A, M);\n"
  "  } else {\n"
  "    $P_trap(x0, a2, x1, b2, A, M);\n"
  "  }\n"
  "}\n\n";

static const char seg2_min_src[] =
  "/* two terms on [p0, p1], each line cut at its height: split where a line\n"
  " * meets its height, then the larger of the two on each piece */\n"
  "static void $P_seg2($R p0, $R p1, $R ya1, $R yb1, $R h1, $R ya2, $R yb2, $R h2,\n"
  "                    $R *A, $R *M)\n"
  "{\n"
  "  $R s[4], w = p1 - p0, d1 = yb1 - ya1, d2 = yb2 - ya2;\n"
  "  unsigned n = 1, j;\n"
  "  s[0] = 0;\n"
  "  if ((ya1 < h1 && yb1 > h1) || (ya1 > h1 && yb1 < h1))\n"
  "    s[n++] = (h1 - ya1) / d1;\n"
  "  if ((ya2 < h2 && yb2 > h2) || (ya2 > h2 && yb2 < h2)) {\n"
  "    $R c = (h2 - ya2) / d2;\n"
  "    if (n == 2 && c < s[1]) {\n"
  "      s[2] = s[1];\n"
  "      s[1] = c;\n"
  "    } else {\n"
  "      s[n] = c;\n"
  "    }\n"
  "    n++;\n"
  "  }\n"
  "  s[n++] = 1;\n"
  "  for (j = 0; j + 1 < n; j++) {\n"
  "    $R sa = s[j], sb = s[j + 1];\n"
  "    $R l1a = ya1 + sa * d1, l1b = sb < 1 ? ya1 + sb * d1 : yb1;\n"
  "    $R l2a = ya2 + sa * d2, l2b = sb < 1 ? ya2 + sb * d2 : yb2;\n"
  "    if (!(sb > sa))\n"
  "      continue;\n"
  "    $P_max2(p0 + sa * w, sb < 1 ? p0 + sb * w : p1, l1a < h1 ? l1a : h1, l1b < h1 ? l1b : h1,\n"
  "            l2a < h2 ? l2a : h2, l2b < h2 ? l2b : h2, A, M);\n"
  "  }\n"
  "}\n\n";

static const char seg2_prod_src[] =
  "/* two terms on [p0, p1], each line scaled by its height */\n"
  "static void $P_seg2($R p0, $R p1, $R ya1, $R yb1, $R h1, $R ya2, $R yb2, $R h2,\n"
  "                    $R *A, $R *M)\n"
  "{\n"
  "  $P_max2(p0, p1, h1 * ya1, h1 * yb1, h2 * ya2, h2 * yb2, A, M);\n"
  "}\n\n";

/* the engine's envelope walk (runtime/fz_table.c), for segments where
 * more than two terms overlap */
static const char upper_src[] =
  "/* upper envelope of k lines a[i] at u .. b[i] at v: start on the highest,\n"
  " * switch at the earliest crossing of a line that ends higher */\n"
  "static void $P_upper($R u, $R v, unsigned k, const $R *a, const $R *b, $R *A, $R *M)\n"
  "{\n"
  "  unsigned cur = 0, i;\n"
  "  $R s0 = 0, x0 = u, f0;\n"
  "  for (i = 1; i < k; i++)\n"
  "    if (a[i] > a[cur] || (!(a[i] < a[cur]) && b[i] > b[cur]))\n"
  "      cur = i;\n"
  "  f0 = a[cur];\n"
  "  for (;;) {\n"
  "    unsigned next = k;\n"
  "    $R sn = 1, xn, fn;\n"
  "    for (i = 0; i < k; i++) {\n"
  "      $R d = (b[i] - a[i]) - (b[cur] - a[cur]);\n"
  "      if (b[i] > b[cur] && d > 0) {\n"
  "        $R s = (a[cur] - a[i]) / d;\n"
  "        if (s < s0)\n"
  "          s = s0;\n"
  "        if (s < sn) {\n"
  "          sn = s;\n"
  "          next = i;\n"
  "        }\n"
  "      }\n"
  "    }\n"
  "    if (next == k) {\n"
  "      $P_trap(x0, f0, v, b[cur], A, M);\n"
  "      return;\n"
  "    }\n"
  "    xn = u + sn * (v - u);\n"
  "    fn = a[cur] + sn * (b[cur] - a[cur]);\n"
  "    $P_trap(x0, f0, xn, fn, A, M);\n"
  "    s0 = sn;\n"
  "    x0 = xn;\n"
  "    f0 = fn;\n"
  "    cur = next;\n"
  "  }\n"
  "}\n\n";

static const char segk_min_src[] =
  "/* k terms on [p0, p1], each line cut at its height: split where a line\n"
  " * meets its height, then take the envelope of each piece */\n"
  "static void $P_segk($R p0, $R p1, unsigned k, const $R *ya, const $R *yb, const $R *h,\n"
  "                    $R *A, $R *M)\n"
  "{\n"
  "  $R a[$K], b[$K], s[$K + 2], w = p1 - p0;\n"
  "  unsigned ns = 0, i, j;\n"
  "  s[ns++] = 0;\n"
  "  for (i = 0; i < k; i++)\n"
  "    if ((ya[i] < h[i] && yb[i] > h[i]) || (ya[i] > h[i] && yb[i] < h[i])) {\n"
  "      $R c = (h[i] - ya[i]) / (yb[i] - ya[i]);\n"
  "      j = ns;\n"
  "      while (j > 1 && s[j - 1] > c) {\n"
  "        s[j] = s[j - 1];\n"
  "        j--;\n"
  "      }\n"
  "      s[j] = c;\n"
  "      ns++;\n"
  "    }\n"
  "  s[ns++] = 1;\n"
  "  for (j = 0; j + 1 < ns; j++) {\n"
  "    $R sa = s[j], sb = s[j + 1];\n"
  "    if (!(sb > sa))\n"
  "      continue;\n"
  "    for (i = 0; i < k; i++) {\n"
  "      $R la = ya[i] + sa * (yb[i] - ya[i]);\n"
  "      $R lb = sb < 1 ? ya[i] + sb * (yb[i] - ya[i]) : yb[i];\n"
  "      a[i] = la < h[i] ? la : h[i];\n"
  "      b[i] = lb < h[i] ? lb : h[i];\n"
  "    }\n"
  "    $P_upper(p0 + sa * w, sb < 1 ? p0 + sb * w : p1, k, a, b, A, M);\n"
  "  }\n"
  "}\n\n";

static const char segk_prod_src[] =
  "/* k terms on [p0, p1], each line scaled by its height */\n"
  "static void $P_segk($R p0, $R p1, unsigned k, const $R *ya, const $R *yb, const $R *h,\n"
  "                    $R *A, $R *M)\n"
  "{\n"
  "  $R a[$K], b[$K];\n"
  "  unsigned i;\n"
  "  for (i = 0; i < k; i++) {\n"
  "    a[i] = h[i] * ya[i];\n"
  "    b[i] = h[i] * yb[i];\n"
  "  }\n"
  "  $P_upper(p0, p1, k, a, b, A, M);\n"
  "}\n\n";

/* templates with $K: the largest segment width, printed first */
static void tput_k(FILE *f, const emit_opts *o, const char *s, unsigned k)
{
  char kb[16];
  snprintf(kb, sizeof kb, "%u", k);
  size_t n = strlen(s);
  char *t = emit_alloc(n * 2 + 1);
  size_t j = 0;
  for (size_t i = 0; i < n; i++) {
    if (s[i] == '$' && s[i + 1] == 'K') {
      memcpy(t + j, kb, strlen(kb));
      j += strlen(kb);
      i++;
    } else {
      t[j++] = s[i];
    }
  }
  t[j] = 0;
  tput(f, o, t);
}

/* q16 helpers (fz_table.h's formats; the same arithmetic as
 * runtime/fz_table_q16.c, which the unrolled code does not need) */
static const char q16_src[] =
  "/* floor(v / 2^n) without shifting a negative number */\n"
  "static int64_t $P_asr(int64_t v, unsigned n)\n"
  "{\n"
  "  if (v >= 0) {\n"
  "    return (int64_t)((uint64_t)v >> n);\n"
  "  }\n"
  "  return -(int64_t)((uint64_t)(-(v + 1)) >> n) - 1;\n"
  "}\n\n"
  "/* a membership from its cell's line: cy + dv cs, clamped to [0, 2^29] */\n"
  "static int32_t $P_mu(int64_t dv, int32_t cy, int64_t cs)\n"
  "{\n"
  "  int64_t u = cy + $P_asr(dv * cs + ((int64_t)1 << 31), 32);\n"
  "  return u < 0 ? 0 : u > 0x20000000 ? 0x20000000 : (int32_t)u;\n"
  "}\n\n"
  "/* a * b in Q29, either sign */\n"
  "static int32_t $P_mul(int32_t a, int32_t b)\n"
  "{\n"
  "  return (int32_t)$P_asr((int64_t)a * b + 0x10000000, 29);\n"
  "}\n\n"
  "/* min + (M / A) span: A > 0, M in Q58, the result in Q16.16 */\n"
  "static int32_t $P_centroid(int64_t A, int64_t M, int32_t min, uint32_t span, unsigned sh)\n"
  "{\n"
  "  uint64_t d = (uint64_t)A, n = M > 0 ? (uint64_t)M : 0u, q;\n"
  "  unsigned s;\n"
  "  for (s = 16; s > 0; s >>= 1)\n"
  "    if (d >> (31 + s)) {\n"
  "      d >>= s;\n"
  "      n >>= s;\n"
  "    }\n"
  "  q = ((n << 29) + d / 2) / d;\n"
  "  if (q > 0x20000000u) {\n"
  "    q = 0x20000000u;\n"
  "  }\n"
  "  q = (q * span + ((uint64_t)1 << (sh - 1))) >> sh;\n"
  "  return (int32_t)((int64_t)min + (int64_t)q);\n"
  "}\n\n";

static void arr_open(FILE *f, const char *type, const char *pre, const char *name)
{
  fprintf(f, "static const %s %s_%s = {", type, pre, name);
}

typedef struct {
  FILE *f;
  const emit_opts *o;
  const char *p, *R;   /* prefix, degree type                              */
  const char *B;       /* breakpoint type (int64_t for q16)                */
  int q16;
  unsigned **pos;      /* per output: the h index of each term, or NULL    */
  plan_part **part;    /* per output: the loop form's tables, or NULL      */
  int lohi;            /* the touched range of the tracked outputs comes   */
                       /* from a table by the slot-0 combination           */
} ctx;

/* a literal of kind k, parenthesised when negative, from a ring of buffers
 * so that a few can stand in one printf */
static const char *L(const ctx *x, emit_vkind k, double v, const fz_var *out)
{
  static char ring[8][80];
  static unsigned next;
  char *b = ring[next++ % 8], t[72];
  emit_vlit(t, sizeof t, x->o, k, v, out);
  if (t[0] == '-')
    snprintf(b, 80, "(%s)", t);
  else
    snprintf(b, 80, "%s", t);
  return b;
}

static const char *lit(const ctx *x, double v, char *buf, size_t n)
{
  snprintf(buf, n, "%s", L(x, V_DEG, v, NULL));
  return buf;
}

/* the h index of term t of output o */
static unsigned hix(const ctx *x, unsigned o, unsigned t)
{
  return x->pos && x->pos[o] ? x->pos[o][t] : t;
}

/* ---------------------------------------------------------------- inputs */

static unsigned pow2_at_least(unsigned n)
{
  unsigned p = 1;
  while (p < n)
    p *= 2;
  return p;
}

/* How an input's cell is found, and what its cells are.  BINS: through
 * plan_input_bins (emit.h) and one comparison.  COUNT: the number of
 * breakpoints passed, branch-free, for few breakpoints.  BSEARCH: a
 * branch-free binary search.
 *
 * The plan's cells alternate between a breakpoint and the open interval
 * after it (emit_plan.c).  When every term of the input is continuous, the
 * value at a breakpoint is the right end of the line on the interval after
 * it, so the tables hold only the intervals (table cell k is the one from
 * breakpoint k, d = 0 at the breakpoint itself) and the maximum as a cell of
 * its own: one comparison less per input. */
typedef struct {
  enum { SEARCH_BINS, SEARCH_COUNT, SEARCH_BSEARCH } how;
  unsigned nbin;      /* BINS: bins; the table has nbin + 1 entries         */
  double scale;       /* BINS, floating point: nbin / (max - min)           */
  unsigned shift;     /* BINS, q16: bin width 2^shift in Q32.32             */
  unsigned nb;        /* entries of the breakpoint table (padded)           */
  plan_bins bins;
  int intervals;      /* cells are the intervals (and the maximum)          */
  unsigned ncell;     /* cells of the slot tables                           */
  int consecutive;    /* in every cell slot s holds the term of slot 0 + s  */
} search;

/* the plan cell of table cell c */
static unsigned plan_cell(const search *sr, const plan_in *pi, unsigned c)
{
  if (!sr->intervals)
    return c;
  return c + 1 < pi->nbrk ? 2 * c + 1 : 2 * (pi->nbrk - 1);
}

/* the value of term t in plan cell c at its left end (0 when inactive) */
static double cell_y(const plan_in *pi, unsigned c, unsigned t)
{
  for (unsigned j = pi->cell[c]; j < pi->cell[c + 1]; j++)
    if (pi->cand[j].term == t)
      return pi->cand[j].y;
  return 0;
}

static search input_search(const ctx *x, const plan_in *pi, unsigned nterms)
{
  search s = { SEARCH_COUNT, 0, 0, 0, pi->nbrk, { 0, 0, 0, NULL }, 1, pi->nbrk, 1 };
  /* continuous: at each breakpoint but the last, the point's values are the
   * next interval's at its left end */
  for (unsigned k = 0; s.intervals && k + 1 < pi->nbrk; k++)
    for (unsigned t = 0; t < nterms; t++)
      if (cell_y(pi, 2 * k, t) != cell_y(pi, 2 * k + 1, t))
        s.intervals = 0;
  if (!s.intervals)
    s.ncell = 2 * pi->nbrk - 1;
  for (unsigned c = 0; c < s.ncell; c++) {
    unsigned pc = plan_cell(&s, pi, c);
    for (unsigned j = pi->cell[pc]; j < pi->cell[pc + 1]; j++)
      if (pi->cand[j].term != pi->cand[pi->cell[pc]].term + (j - pi->cell[pc]))
        s.consecutive = 0;
  }
  plan_input_bins(pi, x->q16, &s.bins);
  if (s.bins.nbin) {
    s.how = SEARCH_BINS;
    s.nbin = s.bins.nbin;
    s.scale = s.bins.scale;
    s.shift = s.bins.shift;
    s.nb = pi->nbrk + 1;
    return s;
  }
  if (pi->nbrk > 24) {
    s.how = SEARCH_BSEARCH;
    s.nb = pow2_at_least(pi->nbrk);
  }
  return s;
}

/* per-cell slot tables of input i: term, y and slope of each of M slots */
static void input_tables(const ctx *x, const plan *pl, unsigned i, unsigned nterms,
                         const search *sr)
{
  const plan_in *pi = &pl->in[i];
  unsigned ncell = sr->ncell, M = pi->maxact;
  char name[64];
  FILE *f = x->f;
  snprintf(name, sizeof name, "in%u_b[%u]", i, sr->nb);
  arr_open(f, x->B, x->p, name);
  for (unsigned k = 0; k < sr->nb; k++) {
    /* past max, padding that no clamped input can reach */
    double v = k < pi->nbrk ? pi->brk[k] : pi->brk[pi->nbrk - 1] + fabs(pi->brk[pi->nbrk - 1]) + 1;
    fprintf(f, "%s%s", k % 6 ? " " : "\n  ", L(x, V_BRK, v, NULL));
    if (k + 1 < sr->nb)
      fputc(',', f);
  }
  fputs("\n};\n", f);
  if (sr->how == SEARCH_BINS) {
    snprintf(name, sizeof name, "in%u_bin[%u]", i, sr->nbin + 1);
    arr_open(f, pi->nbrk <= 256 ? "uint8_t" : "uint16_t", x->p, name);
    for (unsigned j = 0; j <= sr->nbin; j++)
      fprintf(f, "%s%u%s", j % 16 ? " " : "\n  ", sr->bins.first[j], j < sr->nbin ? "," : "");
    fputs("\n};\n", f);
  }
  const char *tt = nterms < 256 ? "uint8_t" : "uint16_t";
  for (int part = 0; part < 3; part++) {
    static const char *const what[] = { "t", "y", "s" };
    snprintf(name, sizeof name, "in%u_%s[%u][%u]", i, what[part], M, ncell);
    arr_open(f, part == 0 ? tt : part == 1 ? x->R : emit_vtype(x->o, V_SLOPE), x->p, name);
    for (unsigned s = 0; s < M; s++) {
      fputs(s ? ",\n  {" : "\n  {", f);
      for (unsigned c = 0; c < ncell; c++) {
        unsigned pc = plan_cell(sr, pi, c);
        unsigned n = pi->cell[pc + 1] - pi->cell[pc];
        const plan_cand *cd = &pi->cand[pi->cell[pc] + s];
        /* an unused slot: mu = 0, and a term that is harmless where it is used:
         * 0 in a grid (degree 0 adds nothing), the dump slot nterms in lists */
        if (part == 0)
          fprintf(f, "%u", s < n ? cd->term : pl->grid ? 0u : nterms);
        else
          fputs(L(x, part == 1 ? V_DEG : V_SLOPE, s < n ? (part == 1 ? cd->y : cd->slope) : 0.0,
                  NULL), f);
        if (c + 1 < ncell)
          fputs(c % 8 == 7 ? ",\n   " : ", ", f);
      }
      fputc('}', f);
    }
    fputs("\n};\n", f);
  }
}

/* clamp to the range; NaN stays NaN, for the test that follows */
static void input_clamp(const ctx *x, const plan *pl, unsigned i)
{
  const plan_in *pi = &pl->in[i];
  const char *lo = L(x, V_BRK, pi->brk[0], NULL), *hi = L(x, V_BRK, pi->brk[pi->nbrk - 1], NULL);
  fprintf(x->f, "  v%u = v%u < %s ? %s : v%u > %s ? %s : v%u;\n", i, i, lo, lo, i, hi, hi, i);
}

static void input_code(const ctx *x, const plan *pl, unsigned i, const search *sr)
{
  const plan_in *pi = &pl->in[i];
  FILE *f = x->f;
  const char *lo = L(x, V_BRK, pi->brk[0], NULL);
  fprintf(f, "  /* input %u: find the cell, read its slots */\n", i);
  if (sr->how == SEARCH_BINS) {
    /* v - min lies in [0, max - min]: the bin in [0, nbin] */
    if (x->q16)
      fprintf(f, "  k = %s_in%u_bin[(uint64_t)(v%u - %s) >> %u];\n", x->p, i, i, lo, sr->shift);
    else
      fprintf(f, "  k = %s_in%u_bin[(int)((v%u - %s) * %s)];\n", x->p, i, i, lo,
              L(x, V_DEG, sr->scale, NULL));
    fprintf(f, "  k += v%u >= %s_in%u_b[k + 1];\n", i, x->p, i);
  } else if (sr->how == SEARCH_COUNT) {
    fprintf(f, "  k = 0");
    for (unsigned k = 1; k < pi->nbrk; k++)
      fprintf(f, "%s+ (v%u >= %s)", k % 4 == 0 ? "\n      " : " ", i, L(x, V_BRK, pi->brk[k], NULL));
    fputs(";\n", f);
  } else {
    fprintf(f, "  k = 0;\n");
    for (unsigned step = sr->nb / 2; step >= 1; step /= 2)
      fprintf(f, "  k += %s_in%u_b[k + %u] <= v%u ? %u : 0;\n", x->p, i, step, i, step);
  }
  /* v >= b[k]: v > b[k] is v != b[k], without comparing floats for equality */
  const char *c = sr->intervals ? "k" : "c";
  if (!sr->intervals)
    fprintf(f, "  c = 2 * k + (v%u > %s_in%u_b[k]);\n", i, x->p, i);
  fprintf(f, "  d%u = v%u - %s_in%u_b[k];\n", i, i, x->p, i);
  for (unsigned s = 0; s < pi->maxact; s++) {
    fprintf(f, "  t%u_%u = %s_in%u_t[%u][%s];\n", i, s, x->p, i, s, c);
    if (x->q16)
      fprintf(f, "  mu%u_%u = %s_mu(d%u, %s_in%u_y[%u][%s], %s_in%u_s[%u][%s]);\n", i, s, x->p, i,
              x->p, i, s, c, x->p, i, s, c);
    else
      fprintf(f, "  mu%u_%u = %s_in%u_y[%u][%s] + d%u * %s_in%u_s[%u][%s];\n", i, s, x->p, i, s, c,
              i, x->p, i, s, c);
  }
}

/* ---------------------------------------------------------------- rules */

/* d = a AND b (or a * b, a weight) as an expression */
static void and_expr(const ctx *x, char *buf, size_t n, int prod, const char *a, const char *b)
{
  if (!prod)
    snprintf(buf, n, "%s < %s ? %s : %s", a, b, a, b);
  else if (x->q16)
    snprintf(buf, n, "%s_mul(%s, %s)", x->p, a, b);
  else
    snprintf(buf, n, "%s * %s", a, b);
}

/* the outputs whose touched terms are tracked (lo, hi) in the rule grid */
static int tracked(const ctx *x, unsigned o)
{
  return x->pos && x->pos[o];
}

/* every slot combination of inputs i.. under the path so far */
static void grid_combos(const ctx *x, const plan *pl, unsigned i, const char *path)
{
  FILE *f = x->f;
  for (unsigned s = 0; s < pl->in[i].maxact; s++) {
    char np[256], a[300], b[300], e[1400];
    snprintf(np, sizeof np, "%s_%u", path, s);
    int ind = 2 + 2 * (int)i;
    snprintf(a, sizeof a, "mu%u_%u", i, s);
    snprintf(b, sizeof b, "d%s", path);
    if (i == 0)
      fprintf(f, "%*s{\n%*s%s d%s = mu0_%u;\n%*sunsigned r%s = t0_%u * %luu;\n", ind, "",
              ind + 2, "", x->R, np, s, ind + 2, "", np, s, pl->stride[0]);
    else {
      and_expr(x, e, sizeof e, pl->and_op, a, b);
      fprintf(f, "%*s{\n%*s%s d%s = %s;\n", ind, "", ind + 2, "", x->R, np, e);
      fprintf(f, "%*sunsigned r%s = r%s + t%u_%u * %luu;\n", ind + 2, "", np, path, i, s,
              pl->stride[i]);
    }
    if (i + 1 < pl->nin) {
      grid_combos(x, pl, i + 1, np);
    } else {
      if (pl->weighted) {
        char w[400];
        snprintf(a, sizeof a, "d%s", np);
        snprintf(w, sizeof w, "%s_gw[r%s]", x->p, np);
        and_expr(x, e, sizeof e, 1, a, w);
        fprintf(f, "%*sd%s = %s;\n", ind + 2, "", np, e);
      }
      for (unsigned o = 0; o < pl->nout; o++) {
        /* written as a max so the compiler can use a max instruction, not a
         * branch that random inputs would mispredict */
        fprintf(f, "%*s{\n%*sunsigned g = %s_g%u[r%s];\n%*sh%u[g] = d%s > h%u[g] ? d%s : h%u[g];\n",
                ind + 2, "", ind + 4, "", x->p, o, np, ind + 4, "", o, np, o, np, o);
        if (tracked(x, o) && !x->lohi)
          fprintf(f, "%*slo%u = g < lo%u ? g : lo%u;\n%*shi%u = g > hi%u ? g : hi%u;\n", ind + 4, "",
                  o, o, o, ind + 4, "", o, o, o);
        fprintf(f, "%*s}\n", ind + 2, "");
      }
    }
    fprintf(f, "%*s}\n", ind, "");
  }
}

static void grid_tables(const ctx *x, const fz_model *m, const plan *pl)
{
  FILE *f = x->f;
  char name[64];
  for (unsigned o = 0; o < pl->nout; o++) {
    unsigned nt = m->vars[m->outputs[o]].nterms;
    snprintf(name, sizeof name, "g%u[%lu]", o, pl->ncombo);
    fprintf(f, "/* rule grid: the term of output %u that each combination concludes\n"
               " * (%u: none)%s */\n", o, nt,
            tracked(x, o) ? ", terms numbered by their place on the output" : "");
    arr_open(f, nt < 255 ? "uint8_t" : "uint16_t", x->p, name);
    for (unsigned long r = 0; r < pl->ncombo; r++) {
      unsigned t = pl->gconcl[r * pl->nout + o];
      fprintf(f, "%s%u%s", r % 16 ? " " : "\n  ", t == pl->gnone ? nt : hix(x, o, t),
              r + 1 < pl->ncombo ? "," : "");
    }
    fputs("\n};\n", f);
    if (!tracked(x, o) || !x->lohi)
      continue;
    /* With consecutive slots the combinations of a cell are the corners
     * t .. t + maxact - 1 of each input from its slot-0 term t: the lowest
     * and highest term they conclude, by slot-0 combination. */
    snprintf(name, sizeof name, "lh%u[%lu]", o, pl->ncombo);
    fprintf(f, "/* the lowest and highest term (low and high byte) that the combinations\n"
               " * of a cell conclude, by its slot-0 combination */\n");
    arr_open(f, "uint16_t", x->p, name);
    for (unsigned long r = 0; r < pl->ncombo; r++) {
      unsigned lo = nt, hi = 0, ncorner = 1;
      for (unsigned i = 0; i < pl->nin; i++)
        ncorner *= pl->in[i].maxact;
      for (unsigned q = 0; q < ncorner; q++) {
        unsigned long rr = 0, qq = q;
        int ok = 1;
        for (unsigned i = 0; i < pl->nin; i++) {
          unsigned ma = pl->in[i].maxact, nti = m->vars[m->inputs[i]].nterms;
          unsigned t = (unsigned)(r / pl->stride[i] % nti) + (unsigned)(qq % ma);
          qq /= ma;
          ok &= t < nti;
          rr += t * pl->stride[i];
        }
        unsigned g = ok ? pl->gconcl[rr * pl->nout + o] : pl->gnone;
        if (!ok || g == pl->gnone)
          continue;
        g = hix(x, o, g);
        lo = g < lo ? g : lo;
        hi = g > hi ? g : hi;
      }
      fprintf(f, "%s%u%s", r % 12 ? " " : "\n  ", lo | hi << 8, r + 1 < pl->ncombo ? "," : "");
    }
    fputs("\n};\n", f);
  }
  if (pl->weighted) {
    snprintf(name, sizeof name, "gw[%lu]", pl->ncombo);
    arr_open(f, x->R, x->p, name);
    for (unsigned long r = 0; r < pl->ncombo; r++)
      fprintf(f, "%s%s%s", r % 6 ? " " : "\n  ", L(x, V_DEG, pl->gweight[r], NULL),
              r + 1 < pl->ncombo ? "," : "");
    fputs("\n};\n", f);
  }
}

/* rule lists: a switch on each slot of each input, holding the rules whose
 * first premise term is that term; other premise terms are read from the
 * full per-input mu arrays m<i>[] (zero where inactive) */
static void list_code(const ctx *x, const fz_model *m, const plan *pl)
{
  FILE *f = x->f;
  for (unsigned i = 0; i < pl->nin; i++) {
    unsigned nt = m->vars[m->inputs[i]].nterms;
    int any = 0;
    for (unsigned t = 0; t < nt; t++)
      any |= pl->afirst[pl->term_off[i] + t + 1] > pl->afirst[pl->term_off[i] + t];
    if (!any)
      continue;
    for (unsigned s = 0; s < pl->in[i].maxact; s++) {
      fprintf(f, "  switch (t%u_%u) {\n", i, s);
      for (unsigned t = 0; t < nt; t++) {
        unsigned g = pl->term_off[i] + t;
        if (pl->afirst[g + 1] == pl->afirst[g])
          continue;
        fprintf(f, "  case %u:\n", t);
        for (unsigned j = pl->afirst[g]; j < pl->afirst[g + 1]; j++) {
          const plan_rule *pr = &pl->rules[pl->arule[j]];
          fprintf(f, "    d = mu%u_%u;\n", i, s);
          for (unsigned q = 1; q < pr->nprem; q++) {
            if (pl->and_op && x->q16)
              fprintf(f, "    d = %s_mul(d, m%u[%u]);\n", x->p, pr->pin[q], pr->pterm[q]);
            else if (pl->and_op)
              fprintf(f, "    d *= m%u[%u];\n", pr->pin[q], pr->pterm[q]);
            else
              fprintf(f, "    if (m%u[%u] < d)\n      d = m%u[%u];\n", pr->pin[q], pr->pterm[q],
                      pr->pin[q], pr->pterm[q]);
          }
          if (pr->weight < 1 && x->q16)
            fprintf(f, "    d = %s_mul(d, %s);\n", x->p, L(x, V_DEG, pr->weight, NULL));
          else if (pr->weight < 1)
            fprintf(f, "    d *= %s;\n", L(x, V_DEG, pr->weight, NULL));
          for (unsigned k = 0; k < pr->nconcl; k++) {
            unsigned h = hix(x, pr->cout[k], pr->cterm[k]);
            fprintf(f, "    if (d > h%u[%u])\n      h%u[%u] = d;\n", pr->cout[k], h, pr->cout[k], h);
          }
        }
        fputs("    break;\n", f);
      }
      fputs("  default:\n    break;\n  }\n", f);
    }
  }
}

/* ---------------------------------------------------------------- outputs */

enum {
  H_TRAP = 1, H_UP = 2, H_DOWN = 4, H_FLAT = 8, H_SEG1 = 16, H_XPAIR = 32, H_SEG2 = 64,
  H_SEGK = 128
};

static const int pat_helper[] = { H_UP, H_DOWN, H_FLAT, H_SEG1 };


/* the helpers output_exact will call */
static int exact_helpers(const plan *pl)
{
  int used = 0;
  for (unsigned k = 0; k < pl->nout; k++) {
    const plan_out *po = &pl->out[k];
    if (plan_is_partition(po))
      continue;
    for (unsigned j = 0; j < po->nseg; j++) {
      const plan_seg *sc = &po->sc[po->seg[j]];
      unsigned n = po->seg[j + 1] - po->seg[j];
      if (n == 1)
        used |= pat_helper[plan_pat(&sc[0])];
      if (n == 2) {
        int a = plan_pat(&sc[0]), b = plan_pat(&sc[1]);
        if ((a == PLAN_DOWN && b == PLAN_UP) || (a == PLAN_UP && b == PLAN_DOWN))
          used |= H_XPAIR;
        else
          used |= H_SEG2 | pat_helper[a] | pat_helper[b];
      }
      if (n > 2)
        used |= H_SEGK;
    }
  }
  return used ? used | H_TRAP : 0;
}

/* the call integrating one active term on [p0, p1] */
static void one_call(const ctx *x, unsigned o, const plan_seg *s, const char *p0,
                     const char *p1, const char *indent)
{
  char a[64], b[64];
  static const char *const name[] = { "up", "down", "flat" };
  int k = plan_pat(s);
  if (k == PLAN_GEN)
    fprintf(x->f, "%s%s_seg1(%s, %s, %s, %s, h%u[%u], &A, &M);\n", indent, x->p, p0, p1,
            lit(x, s->ya, a, 64), lit(x, s->yb, b, 64), o, s->term);
  else
    fprintf(x->f, "%s%s_%s(%s, %s, h%u[%u], &A, &M);\n", indent, x->p, name[k], p0, p1, o,
            s->term);
}

/* the partition closed form over the touched terms lo..hi of output o:
 * tables by place (the loop form) */
static void partition_tables(const ctx *x, const fz_model *m, const plan *pl, unsigned o)
{
  const plan_part *pp = x->part[o];
  unsigned nt = m->vars[m->outputs[o]].nterms;
  FILE *f = x->f;
  char name[64];
  unsigned ncoef = pl->act ? 2u : 5u, nsh = pl->act ? 3u : 2u;
  fprintf(f, "/* output %u: per term (numbered by place), the area h (c0%s) and the moment\n"
             " * h (c%s) of its clipped shape; per term t, the segment it shares with t + 1: %s */\n",
          o, pl->act ? "" : " + c1 h", pl->act ? "1" : "2 + h (c3 + c4 h)",
          pl->act ? "half its width, its start, a third of its width" : "its width and width * middle");
  snprintf(name, sizeof name, "o%u_c[%u][%u]", o, nt + 1, ncoef);
  arr_open(f, x->R, x->p, name);
  for (unsigned t = 0; t <= nt; t++) {
    fputs(t ? ",\n  {" : "\n  {", f);
    for (unsigned k = 0; k < ncoef; k++) {
      unsigned kk = pl->act ? (k ? 2u : 0u) : k;
      fprintf(f, "%s%s", k ? ", " : "", L(x, V_DEG, pp->coef[t][kk], NULL));
    }
    fputc('}', f);
  }
  fputs("\n};\n", f);
  snprintf(name, sizeof name, "o%u_s[%u][%u]", o, nt + 1, nsh);
  arr_open(f, x->R, x->p, name);
  for (unsigned t = 0; t <= nt; t++) {
    fputs(t ? ",\n  {" : "\n  {", f);
    for (unsigned k = 0; k < nsh; k++)
      fprintf(f, "%s%s", k ? ", " : "", L(x, V_DEG, pp->shared[t][k], NULL));
    fputc('}', f);
  }
  fputs("\n};\n", f);
}

static void output_loop(const ctx *x, const plan *pl, unsigned o)
{
  FILE *f = x->f;
  const char *p = x->p, *R = x->R;
  fprintf(f, "  /* a partition of triangle and trapezoid edges: closed form over the\n"
             "   * touched terms (the others have height 0 and add 0) */\n"
             "  A = 0;\n  M = 0;\n  for (t = lo%u; t <= hi%u; t++) {\n", o, o);
  if (x->q16 && !pl->act)
    fprintf(f,
            "    int32_t h = h%u[t], q = h%u[t + 1] < h ? h%u[t + 1] : h;\n"
            "    const int32_t *cf = %s_o%u_c[t];\n"
            "    A += (int64_t)h * (cf[0] + %s_mul(h, cf[1]));\n"
            "    M += (int64_t)h * (cf[2] + %s_mul(h, cf[3] + %s_mul(h, cf[4])));\n"
            "    q = q < 0x10000000 ? q : 0x10000000;\n"
            "    q -= %s_mul(q, q);\n"
            "    A -= (int64_t)%s_o%u_s[t][0] * q;\n"
            "    M -= (int64_t)%s_o%u_s[t][1] * q;\n",
            o, o, o, p, o, p, p, p, p, p, o, p, o);
  else if (x->q16)
    fprintf(f,
            "    int32_t h = h%u[t], h2 = h%u[t + 1], s = h + h2;\n"
            "    A += (int64_t)h * %s_o%u_c[t][0];\n"
            "    M += (int64_t)h * %s_o%u_c[t][1];\n"
            "    if (h > 0 && h2 > 0) {\n"
            "      /* a triangle of height h h2 / (h + h2), its apex at h / (h + h2) */\n"
            "      int32_t v = (int32_t)((int64_t)h * h2 / s), da = %s_mul(%s_o%u_s[t][0], v);\n"
            "      int32_t at = %s_o%u_s[t][1] + %s_mul(%s_o%u_s[t][2], 0x20000000 + (int32_t)(((int64_t)h << 29) / s));\n"
            "      A -= (int64_t)%s_o%u_s[t][0] * v;\n"
            "      M -= (int64_t)da * at;\n"
            "    }\n",
            o, o, p, o, p, o, p, p, o, p, o, p, p, o, p, o);
  else if (!pl->act)
    fprintf(f,
            "    %s h = h%u[t], q = h%u[t + 1] < h ? h%u[t + 1] : h;\n"
            "    const %s *cf = %s_o%u_c[t];\n"
            "    A += h * (cf[0] + h * cf[1]);\n"
            "    M += h * (cf[2] + h * (cf[3] + h * cf[4]));\n"
            "    q = q < %s ? q : %s;\n"
            "    q -= q * q;\n"
            "    A -= %s_o%u_s[t][0] * q;\n"
            "    M -= %s_o%u_s[t][1] * q;\n",
            R, o, o, o, R, p, o, EMIT_FLOAT(x->o) ? "0.5f" : "0.5", EMIT_FLOAT(x->o) ? "0.5f" : "0.5",
            p, o, p, o);
  else
    fprintf(f,
            "    %s h = h%u[t], h2 = h%u[t + 1], s = h + h2;\n"
            "    A += h * %s_o%u_c[t][0];\n"
            "    M += h * %s_o%u_c[t][1];\n"
            "    if (h > 0 && h2 > 0) {\n"
            "      /* a triangle of height h h2 / (h + h2), its apex at h / (h + h2) */\n"
            "      %s da = %s_o%u_s[t][0] * (h * h2 / s);\n"
            "      A -= da;\n"
            "      M -= da * (%s_o%u_s[t][1] + %s_o%u_s[t][2] * (1 + h / s));\n"
            "    }\n",
            R, o, o, p, o, p, o, R, p, o, p, o, p, o);
  fputs("  }\n", f);
}

/* the same closed form written out for every term, for a partition output
 * whose shared segments do not pair neighbours (floating point only) */
static void output_partition(const ctx *x, const fz_model *m, const plan *pl, unsigned o)
{
  const plan_out *po = &pl->out[o];
  unsigned nt = m->vars[m->outputs[o]].nterms;
  FILE *f = x->f;
  char b[6][64];
  double (*c)[5] = emit_alloc(sizeof *c * (nt + 2));
  plan_part_coef(m, pl, o, 0, c);
  fprintf(f, "  /* a partition of triangle and trapezoid edges: closed form, no tests */\n"
             "  A = 0;\n  M = 0;\n");
  for (unsigned t = 0; t < nt; t++) {
    double *k = c[t];
    if (!(k[0] > 0 || k[0] < 0 || k[2] > 0 || k[2] < 0))
      continue;
    if (pl->act)
      fprintf(f, "  A += h%u[%u] * %s;\n  M += h%u[%u] * %s;\n", o, t, lit(x, k[0], b[0], 64), o, t,
              lit(x, k[2], b[2], 64));
    else
      fprintf(f,
              "  A += h%u[%u] * (%s + h%u[%u] * %s);\n"
              "  M += h%u[%u] * (%s + h%u[%u] * (%s + h%u[%u] * %s));\n",
              o, t, lit(x, k[0], b[0], 64), o, t, lit(x, k[1], b[1], 64), o, t,
              lit(x, k[2], b[2], 64), o, t, lit(x, k[3], b[3], 64), o, t, lit(x, k[4], b[4], 64));
  }
  for (unsigned j = 0, dn, up; j < po->nseg; j++) {
    if (!plan_shared_pair(po, j, &dn, &up))
      continue;
    double p0 = po->p[j], p1 = po->p[j + 1], w = p1 - p0;
    if (pl->act) {
      /* min(h1 (1 - s), h2 s): a triangle of height v = h1 h2 / (h1 + h2)
       * over the segment, its apex at s = h1 / (h1 + h2) */
      fprintf(f,
              "  {\n    %s s = h%u[%u] + h%u[%u], v, dA;\n"
              "    s = s > 0 ? s : 1;\n"
              "    v = h%u[%u] * h%u[%u] / s;\n"
              "    dA = %s * v;\n"
              "    A -= dA;\n"
              "    M -= dA * (%s + %s * (1 + h%u[%u] / s));\n  }\n",
              x->R, o, dn, o, up, o, dn, o, up, lit(x, 0.5 * w, b[0], 64), lit(x, p0, b[1], 64),
              lit(x, w / 3, b[2], 64), o, dn);
    } else {
      /* min(h1, h2, 1 - s, s): a tent of peak 1/2 cut at hm = min(h1, h2),
       * area hm - hm^2 (1/4 uncut), centred on the segment */
      fprintf(f,
              "  {\n    %s hm = h%u[%u] < h%u[%u] ? h%u[%u] : h%u[%u], dA;\n"
              "    dA = %s * (hm < %s ? hm - hm * hm : %s);\n"
              "    A -= dA;\n    M -= dA * %s;\n  }\n",
              x->R, o, dn, o, up, o, dn, o, up, lit(x, w, b[0], 64),
              EMIT_FLOAT(x->o) ? "0.5f" : "0.5", EMIT_FLOAT(x->o) ? "0.25f" : "0.25",
              lit(x, 0.5 * (p0 + p1), b[1], 64));
    }
  }
}

static void output_exact(const ctx *x, const plan *pl, unsigned o)
{
  const plan_out *po = &pl->out[o];
  FILE *f = x->f;
  char p0[64], p1[64], a1[64], b1[64], a2[64], b2[64];
  fprintf(f, "  A = 0;\n  M = 0;\n");
  for (unsigned j = 0; j < po->nseg; j++) {
    unsigned first = po->seg[j], n = po->seg[j + 1] - first;
    const plan_seg *sc = &po->sc[first];
    lit(x, po->p[j], p0, 64);
    lit(x, po->p[j + 1], p1, 64);
    if (n == 0)
      continue;
    if (n == 1) {
      fprintf(f, "  if (h%u[%u] > 0)\n", o, sc[0].term);
      one_call(x, o, &sc[0], p0, p1, "    ");
    } else if (n == 2) {
      unsigned t1 = sc[0].term, t2 = sc[1].term;
      int a = plan_pat(&sc[0]), b = plan_pat(&sc[1]);
      if ((a == PLAN_DOWN && b == PLAN_UP) || (a == PLAN_UP && b == PLAN_DOWN)) {
        /* xpair is right when either height is 0 too: one test, not three
         * (heights are >= 0, so the sum is 0 only when both are) */
        unsigned dn = a == PLAN_DOWN ? t1 : t2, up = a == PLAN_DOWN ? t2 : t1;
        fprintf(f, "  if (h%u[%u] + h%u[%u] > 0)\n    %s_xpair(%s, %s, h%u[%u], h%u[%u], &A, &M);\n",
                o, t1, o, t2, x->p, p0, p1, o, dn, o, up);
        continue;
      }
      fprintf(f, "  if (h%u[%u] > 0 && h%u[%u] > 0)\n", o, t1, o, t2);
      fprintf(f, "    %s_seg2(%s, %s, %s, %s, h%u[%u], %s, %s, h%u[%u], &A, &M);\n", x->p, p0, p1,
              lit(x, sc[0].ya, a1, 64), lit(x, sc[0].yb, b1, 64), o, t1, lit(x, sc[1].ya, a2, 64),
              lit(x, sc[1].yb, b2, 64), o, t2);
      fprintf(f, "  else if (h%u[%u] > 0)\n", o, t1);
      one_call(x, o, &sc[0], p0, p1, "    ");
      fprintf(f, "  else if (h%u[%u] > 0)\n", o, t2);
      one_call(x, o, &sc[1], p0, p1, "    ");
    } else {
      fprintf(f, "  k2 = 0;\n");
      for (unsigned q = 0; q < n; q++)
        fprintf(f, "  if (h%u[%u] > 0) {\n    ya[k2] = %s;\n    yb[k2] = %s;\n    hk[k2++] = h%u[%u];\n  }\n",
                o, sc[q].term, lit(x, sc[q].ya, a1, 64), lit(x, sc[q].yb, b1, 64), o, sc[q].term);
      fprintf(f, "  if (k2)\n    %s_segk(%s, %s, k2, ya, yb, hk, &A, &M);\n", x->p, p0, p1);
    }
  }
}

/* sampled centroid: a loop over the samples (not over rules), the segment
 * of each sample found by walking forward */
static void output_sampled(const ctx *x, const fz_model *m, const plan *pl, unsigned o)
{
  const plan_out *po = &pl->out[o];
  const fz_var *v = &m->vars[m->outputs[o]];
  const fz_options *c = &x->o->centroid;
  FILE *f = x->f;
  char b1[64], b2[64];
  unsigned N = c->samples;
  double span = v->max - v->min;
  double dx = c->rule == FZ_SAMPLE_EDGES ? span / (N > 1 ? N - 1 : 1) : span / N;
  fprintf(f, "  A = 0;\n  M = 0;\n  j = 0;\n  for (i = 0; i < %uu; i++) {\n", N);
  fprintf(f, "    %s xs = %s + ((%s)i + %s) * %s, g, s;\n", x->R, lit(x, v->min, b1, 64), x->R,
          c->rule == FZ_SAMPLE_MIDPOINT ? (EMIT_FLOAT(x->o) ? "0.5f" : "0.5")
                                        : (EMIT_FLOAT(x->o) ? "0.0f" : "0.0"),
          lit(x, dx, b2, 64));
  fprintf(f, "    f = 0;\n    while (j + 1 < %uu && xs > %s_o%u_p[j + 1])\n      j++;\n", po->nseg,
          x->p, o);
  fprintf(f, "    s = (xs - %s_o%u_p[j]) / (%s_o%u_p[j + 1] - %s_o%u_p[j]);\n", x->p, o, x->p, o,
          x->p, o);
  fputs("    switch (j) {\n", f);
  for (unsigned j = 0; j < po->nseg; j++) {
    unsigned first = po->seg[j], n = po->seg[j + 1] - first;
    if (!n)
      continue;
    fprintf(f, "    case %u:\n", j);
    for (unsigned q = 0; q < n; q++) {
      const plan_seg *sc = &po->sc[first + q];
      lit(x, sc->ya, b1, 64);
      lit(x, sc->yb - sc->ya, b2, 64);
      if (pl->act)
        fprintf(f, "      g = h%u[%u] * (%s + s * %s);\n", o, sc->term, b1, b2);
      else
        fprintf(f, "      g = %s + s * %s;\n      if (g > h%u[%u])\n        g = h%u[%u];\n", b1, b2,
                o, sc->term, o, sc->term);
      fputs("      if (g > f)\n        f = g;\n", f);
    }
    fputs("      break;\n", f);
  }
  fputs("    default:\n      break;\n    }\n    A += f;\n    M += f * xs;\n  }\n", f);
}

static void output_assign(const ctx *x, const fz_model *m, const emit_names *n, unsigned o)
{
  const fz_var *v = &m->vars[m->outputs[o]];
  char b[64], r[160];
  if (x->q16) {
    uint32_t span;
    int sh = plan_q16_span(v->max - v->min, &span);
    snprintf(r, sizeof r, "%s_centroid(A, M, %lld, %luu, %d)", x->p,
             (long long)emit_q_scale(v->min, 16), (unsigned long)span, sh + 13);
    snprintf(b, sizeof b, "%lld",
             (long long)emit_q_scale(v->default_kind == FZ_DEFAULT_VALUE ? v->default_value : 0, 16));
  } else {
    snprintf(r, sizeof r, "M / A");
    lit(x, v->default_kind == FZ_DEFAULT_NAN ? (double)NAN : v->default_value, b, sizeof b);
  }
  if (v->default_kind == FZ_DEFAULT_NC)
    fprintf(x->f, "  if (A > 0)\n    out->%s = %s;\n", n->out[o], r);
  else
    fprintf(x->f, "  out->%s = A > 0 ? %s : %s;\n", n->out[o], r, b);
}

/* q16 needs the loop form of the closed form for every output */
static int unrolled_check(const fz_model *m, const emit_opts *o, plan *pl)
{
  for (unsigned k = 0; k < pl->nout; k++)
    if (!plan_part_build(m, pl, k, 1)) {
      snprintf(pl->why, sizeof pl->why,
               "output '%s' is not a chain of triangle and trapezoid edges that overlap "
               "pairwise, the one shape the unrolled q16 code has a closed form for "
               "(--emit table --real q16 takes it)",
               m->vars[m->outputs[k]].name);
      return 0;
    }
  (void)o;
  return 1;
}

static void emit_fast(const fz_model *m, const emit_opts *o, const emit_names *n,
                      const plan *pl, FILE *f)
{
  ctx x = { f, o, o->prefix, emit_vtype(o, V_DEG), emit_vtype(o, V_BRK), EMIT_Q16(o), NULL, NULL, 0 };
  const char *p = o->prefix;
  char cm[256], b[64];
  int sampled = o->centroid.centroid == FZ_CENTROID_SAMPLED, loops = 0;
  unsigned maxseg = 1;
  for (unsigned k = 0; k < pl->nout; k++)
    if (pl->out[k].maxseg > maxseg)
      maxseg = pl->out[k].maxseg;
  /* the loop form where an output allows it (q16: unrolled_check made sure) */
  x.pos = emit_alloc(sizeof *x.pos * (pl->nout + 1));
  x.part = emit_alloc(sizeof *x.part * (pl->nout + 1));
  for (unsigned k = 0; !sampled && k < pl->nout; k++)
    if ((x.part[k] = plan_part_build(m, pl, k, x.q16)) != NULL) {
      x.pos[k] = x.part[k]->pos;
      loops = 1;
    }
  search *sr = emit_alloc(sizeof *sr * (pl->nin + 1));
  int cells = 0; /* some input needs c, the point-or-interval cell */
  x.lohi = pl->grid && loops;
  for (unsigned i = 0; i < pl->nin; i++) {
    sr[i] = input_search(&x, &pl->in[i], m->vars[m->inputs[i]].nterms);
    cells |= !sr[i].intervals;
    x.lohi &= sr[i].consecutive && m->vars[m->inputs[i]].nterms < 256;
  }
  for (unsigned k = 0; k < pl->nout; k++)
    x.lohi &= m->vars[m->outputs[k]].nterms < 255;

  fprintf(f, "/* Fast path, unrolled: input cells, %s, %s centroid. */\n",
          pl->grid ? "every active combination of the rule grid" : "rules by first premise term",
          sampled ? "sampled" : "exact");
  fprintf(f, "#include \"%s\"\n#include <stdint.h>\n", o->header_name);
  if (emit_default_nan(m) && !x.q16)
    fputs("#include <math.h>\n", f);
  fputc('\n', f);

  for (unsigned i = 0; i < pl->nin; i++) {
    emit_comment_text(cm, sizeof cm, m->vars[m->inputs[i]].name);
    fprintf(f, "/* input %u (%s): breakpoints%s; per slot and cell: term, mu at the\n"
               " * cell's left breakpoint, slope */\n", i, cm,
            sr[i].how == SEARCH_BINS ? ", the last breakpoint at or below each bin" : "");
    input_tables(&x, pl, i, m->vars[m->inputs[i]].nterms, &sr[i]);
    fputc('\n', f);
  }
  if (pl->grid)
    grid_tables(&x, m, pl);
  for (unsigned k = 0; k < pl->nout; k++)
    if (x.pos[k])
      partition_tables(&x, m, pl, k);
  if (sampled)
    for (unsigned k = 0; k < pl->nout; k++) {
      char name[64];
      snprintf(name, sizeof name, "o%u_p[%u]", k, pl->out[k].nseg + 1);
      arr_open(f, x.R, p, name);
      for (unsigned j = 0; j <= pl->out[k].nseg; j++)
        fprintf(f, "%s%s%s", j % 6 ? " " : "\n  ", lit(&x, pl->out[k].p[j], b, sizeof b),
                j < pl->out[k].nseg ? "," : "");
      fputs("\n};\n", f);
    }
  fputc('\n', f);
  if (x.q16)
    tput(f, o, q16_src);
  if (!sampled && !x.q16) {
    /* only the helpers some segment calls: one term (or two, of which one
     * is active) seg1; two or more segk */
    int used = exact_helpers(pl);
    if (used & H_TRAP)
      tput(f, o, trap_src);
    if (used & H_UP)
      tput(f, o, pl->act ? up_prod_src : up_min_src);
    if (used & H_DOWN)
      tput(f, o, pl->act ? down_prod_src : down_min_src);
    if (used & H_FLAT)
      tput(f, o, flat_src);
    if (used & H_SEG1)
      tput(f, o, pl->act ? seg1_prod_src : seg1_min_src);
    if (used & H_XPAIR)
      tput(f, o, pl->act ? xpair_prod_src : xpair_min_src);
    if (used & H_SEG2) {
      tput(f, o, max2_src);
      tput(f, o, pl->act ? seg2_prod_src : seg2_min_src);
    }
    if (used & H_SEGK) {
      tput(f, o, upper_src);
      tput_k(f, o, pl->act ? segk_prod_src : segk_min_src, maxseg);
    }
  }

  fprintf(f, "void %s_eval(const %s_inputs *in, %s_outputs *out)\n{\n", p, p, p);
  for (unsigned i = 0; i < pl->nin; i++) {
    if (x.q16)
      fprintf(f, "  int64_t v%u = (int64_t)in->%s * 65536, d%u;\n", i, n->in[i], i);
    else
      fprintf(f, "  %s v%u = in->%s, d%u;\n", x.R, i, n->in[i], i);
  }
  if (!pl->grid)
    fprintf(f, "  %s d;\n", x.R);
  fprintf(f, "  %s A, M;\n  int k%s;\n", x.q16 ? "int64_t" : x.R, cells ? ", c" : "");
  for (unsigned i = 0; i < pl->nin; i++) {
    fprintf(f, "  unsigned");
    for (unsigned s = 0; s < pl->in[i].maxact; s++)
      fprintf(f, "%s t%u_%u", s ? "," : "", i, s);
    fprintf(f, ";\n  %s", x.R);
    for (unsigned s = 0; s < pl->in[i].maxact; s++)
      fprintf(f, "%s mu%u_%u", s ? "," : "", i, s);
    fputs(";\n", f);
  }
  for (unsigned k = 0; k < pl->nout; k++) {
    unsigned nt = m->vars[m->outputs[k]].nterms;
    fprintf(f, "  %s h%u[%u] = { 0 };\n", x.R, k, nt + 2);
    if (x.pos[k])
      fprintf(f, "  unsigned lo%u = %u, hi%u = %u;\n", k, pl->grid ? nt : 0u, k,
              pl->grid ? 0u : nt - 1);
  }
  if (loops)
    fputs("  unsigned t;\n", f);
  if (sampled)
    fputs("  unsigned i, j;\n", f);
  if (!sampled && maxseg > 2)
    fprintf(f, "  %s ya[%u], yb[%u], hk[%u];\n  unsigned k2;\n", x.R, maxseg, maxseg, maxseg);

  fputs("\n  /* clamp every input to its range */\n", f);
  for (unsigned i = 0; i < pl->nin; i++)
    input_clamp(&x, pl, i);
  if (!x.q16) {
    /* NaN, which the clamp leaves as it is, is not at or above the minimum */
    fputs("  if (", f);
    for (unsigned i = 0; i < pl->nin; i++)
      fprintf(f, "%s!(v%u >= %s)", i ? " || " : "", i, L(&x, V_BRK, pl->in[i].brk[0], NULL));
    fputs(") {\n", f);
    for (unsigned k = 0; k < pl->nout; k++) {
      const fz_var *v = &m->vars[m->outputs[k]];
      if (v->default_kind != FZ_DEFAULT_NC)
        fprintf(f, "    out->%s = %s;\n", n->out[k],
                lit(&x, v->default_kind == FZ_DEFAULT_NAN ? (double)NAN : v->default_value, b,
                    sizeof b));
    }
    fputs("    return;\n  }\n", f);
  }

  for (unsigned i = 0; i < pl->nin; i++)
    input_code(&x, pl, i, &sr[i]);

  fputs("\n  /* rules */\n", f);
  if (pl->grid) {
    grid_combos(&x, pl, 0, "");
    if (x.lohi) {
      fputs("  k = (int)(", f);
      for (unsigned i = 0; i < pl->nin; i++)
        fprintf(f, "%st%u_0 * %luu", i ? " + " : "", i, pl->stride[i]);
      fputs(");\n", f);
      for (unsigned k = 0; k < pl->nout; k++)
        if (tracked(&x, k))
          fprintf(f, "  lo%u = %s_lh%u[k] & 255u;\n  hi%u = (unsigned)%s_lh%u[k] >> 8;\n", k, p, k,
                  k, p, k);
    }
  } else {
    /* full mu arrays, for the inputs a premise reads past its first term */
    unsigned char *read = emit_alloc(pl->nin + 1u);
    for (unsigned r = 0; r < pl->nrules; r++)
      for (unsigned q = 1; q < pl->rules[r].nprem; q++)
        read[pl->rules[r].pin[q]] = 1;
    for (unsigned i = 0; i < pl->nin; i++)
      if (read[i])
        fprintf(f, "  %s m%u[%u] = { 0 };\n", x.R, i, m->vars[m->inputs[i]].nterms + 1);
    for (unsigned i = 0; i < pl->nin; i++)
      for (unsigned s = 0; read[i] && s < pl->in[i].maxact; s++)
        fprintf(f, "  m%u[t%u_%u] = mu%u_%u;\n", i, i, s, i, s);
    /* an input no rule tests is still clamped and found, for nothing */
    for (unsigned i = 0; i < pl->nin; i++) {
      unsigned a = pl->afirst[pl->term_off[i + 1]] - pl->afirst[pl->term_off[i]];
      for (unsigned s = 0; !read[i] && !a && s < pl->in[i].maxact; s++)
        fprintf(f, "  (void)t%u_%u;\n  (void)mu%u_%u;\n", i, s, i, s);
    }
    list_code(&x, m, pl);
  }

  for (unsigned k = 0; k < pl->nout; k++) {
    emit_comment_text(cm, sizeof cm, m->vars[m->outputs[k]].name);
    fprintf(f, "\n  /* output %u (%s) */\n", k, cm);
    if (o->centroid.min_degree > 0) {
      /* a rule below min_degree does not fire; heights are maxima over rules */
      unsigned nt = m->vars[m->outputs[k]].nterms;
      for (unsigned t = 0; t < nt; t++)
        fprintf(f, "  if (h%u[%u] < %s)\n    h%u[%u] = 0;\n", k, t,
                L(&x, V_DEG, o->centroid.min_degree, NULL), k, t);
    }
    if (sampled) {
      fprintf(f, "  {\n  %s f;\n", x.R);
      output_sampled(&x, m, pl, k);
      fputs("  }\n", f);
    } else if (x.pos[k]) {
      output_loop(&x, pl, k);
    } else if (plan_is_partition(&pl->out[k])) {
      output_partition(&x, m, pl, k);
    } else {
      output_exact(&x, pl, k);
    }
    output_assign(&x, m, n, k);
  }
  fputs("}\n", f);
}

int emit_unrolled(const fz_model *m, const emit_opts *o, FILE *c, FILE *h)
{
  return emit_c_file(m, o, c, h, ~0u, emit_fast, unrolled_check);
}
