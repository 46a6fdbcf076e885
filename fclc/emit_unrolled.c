/* emit_unrolled.c: `--emit unrolled`, the model as straight-line C.
 *
 * Same plan as the table back end (emit_plan.c), printed as code: each input
 * is clamped and its cell found by a branch-free count of the breakpoints it
 * has passed (or an unrolled branch-free binary search when there are many);
 * the cell gives a fixed number of term slots (maxact, 2 for terms that
 * overlap pairwise), unused slots having mu = 0.  For a rule grid every slot
 * combination is written out, 2^n of them for n pairwise inputs: its degree
 * is the AND of the slots' mu, its rule the dense index sum term*stride, and
 * there is no loop over rules.  Rule lists become a switch on each slot's
 * term holding the rules anchored there.  The centroid is integrated segment
 * by segment with the segment ends and line values as constants.
 *
 * Models outside the fast subset take the general path (emit_table.c).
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
      fputs(o->real_float ? "float" : "double", f);
    else if (*s == 'H')
      fputs(o->real_float ? "0.5f" : "0.5", f);
    else if (*s == '6')
      fputs(o->real_float ? "6.0f" : "6.0", f);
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
  "  $R w = p1 - p0, v = h1 < h2 ? h1 : h2, s, q1, q2;\n"
  "  if (v > $H)\n"
  "    v = $H;\n"
  "  s = v == $H ? $H : v == h1 ? h1 : 1 - h2;\n"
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
  "    $R l1a = ya1 + sa * d1, l1b = sb == 1 ? yb1 : ya1 + sb * d1;\n"
  "    $R l2a = ya2 + sa * d2, l2b = sb == 1 ? yb2 : ya2 + sb * d2;\n"
  "    if (!(sb > sa))\n"
  "      continue;\n"
  "    $P_max2(p0 + sa * w, sb == 1 ? p1 : p0 + sb * w, l1a < h1 ? l1a : h1, l1b < h1 ? l1b : h1,\n"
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
  "    if (a[i] > a[cur] || (a[i] == a[cur] && b[i] > b[cur]))\n"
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
  "      $R lb = sb == 1 ? yb[i] : ya[i] + sb * (yb[i] - ya[i]);\n"
  "      a[i] = la < h[i] ? la : h[i];\n"
  "      b[i] = lb < h[i] ? lb : h[i];\n"
  "    }\n"
  "    $P_upper(p0 + sa * w, sb == 1 ? p1 : p0 + sb * w, k, a, b, A, M);\n"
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

static void arr_open(FILE *f, const char *type, const char *pre, const char *name)
{
  fprintf(f, "static const %s %s_%s = {", type, pre, name);
}

typedef struct {
  FILE *f;
  const emit_opts *o;
  const char *p, *R;
} ctx;

static const char *lit(const ctx *x, double v, char *buf, size_t n)
{
  emit_c_real(buf, n, v, x->o->real_float, 1);
  return buf;
}

/* ---------------------------------------------------------------- inputs */

static unsigned pow2_at_least(unsigned n)
{
  unsigned p = 1;
  while (p < n)
    p *= 2;
  return p;
}

/* per-cell slot tables of input i: term, y and slope of each of M slots */
static void input_tables(const ctx *x, const plan *pl, unsigned i, unsigned nterms)
{
  const plan_in *pi = &pl->in[i];
  unsigned ncell = 2 * pi->nbrk - 1, M = pi->maxact;
  char name[64], b[64];
  FILE *f = x->f;
  int linear = pi->nbrk <= 24;
  unsigned nb = linear ? pi->nbrk : pow2_at_least(pi->nbrk);
  snprintf(name, sizeof name, "in%u_b[%u]", i, nb);
  arr_open(f, x->R, x->p, name);
  for (unsigned k = 0; k < nb; k++) {
    /* past max, padding that no clamped input can reach */
    double v = k < pi->nbrk ? pi->brk[k] : pi->brk[pi->nbrk - 1] + fabs(pi->brk[pi->nbrk - 1]) + 1;
    fprintf(f, "%s%s", k % 6 ? " " : "\n  ", lit(x, v, b, sizeof b));
    if (k + 1 < nb)
      fputc(',', f);
  }
  fputs("\n};\n", f);
  const char *tt = nterms < 256 ? "uint8_t" : "uint16_t";
  for (int part = 0; part < 3; part++) {
    static const char *const what[] = { "t", "y", "s" };
    snprintf(name, sizeof name, "in%u_%s[%u][%u]", i, what[part], M, ncell);
    arr_open(f, part ? x->R : tt, x->p, name);
    for (unsigned s = 0; s < M; s++) {
      fputs(s ? ",\n  {" : "\n  {", f);
      for (unsigned c = 0; c < ncell; c++) {
        unsigned n = pi->cell[c + 1] - pi->cell[c];
        const plan_cand *cd = &pi->cand[pi->cell[c] + s];
        /* an unused slot: mu = 0, and a term that is harmless where it is used:
         * 0 in a grid (degree 0 adds nothing), the dump slot nterms in lists */
        if (part == 0)
          fprintf(f, "%u", s < n ? cd->term : pl->grid ? 0u : nterms);
        else
          fputs(lit(x, s < n ? (part == 1 ? cd->y : cd->slope) : 0.0, b, sizeof b), f);
        if (c + 1 < ncell)
          fputs(c % 8 == 7 ? ",\n   " : ", ", f);
      }
      fputc('}', f);
    }
    fputs("\n};\n", f);
  }
}

static void input_code(const ctx *x, const fz_model *m, const plan *pl, unsigned i)
{
  const plan_in *pi = &pl->in[i];
  const fz_var *v = &m->vars[m->inputs[i]];
  FILE *f = x->f;
  char b1[64], b2[64];
  fprintf(f, "  /* input %u: clamp, find the cell, read its slots */\n", i);
  (void)v;
  fprintf(f, "  v%u = v%u < %s ? %s : v%u > %s ? %s : v%u;\n", i, i, lit(x, pi->brk[0], b1, 64), b1,
          i, lit(x, pi->brk[pi->nbrk - 1], b2, 64), b2, i);
  if (pi->nbrk <= 24) {
    fprintf(f, "  k = 0");
    for (unsigned k = 1; k < pi->nbrk; k++)
      fprintf(f, "%s+ (v%u >= %s)", k % 4 == 0 ? "\n      " : " ", i, lit(x, pi->brk[k], b1, 64));
    fputs(";\n", f);
  } else {
    fprintf(f, "  k = 0;\n");
    for (unsigned step = pow2_at_least(pi->nbrk) / 2; step >= 1; step /= 2)
      fprintf(f, "  k += %s_in%u_b[k + %u] <= v%u ? %u : 0;\n", x->p, i, step, i, step);
  }
  fprintf(f, "  c = 2 * k + (v%u != %s_in%u_b[k]);\n  d = v%u - %s_in%u_b[k];\n", i, x->p, i, i,
          x->p, i);
  for (unsigned s = 0; s < pi->maxact; s++)
    fprintf(f, "  t%u_%u = %s_in%u_t[%u][c];\n  mu%u_%u = %s_in%u_y[%u][c] + d * %s_in%u_s[%u][c];\n",
            i, s, x->p, i, s, i, s, x->p, i, s, x->p, i, s);
}

/* ---------------------------------------------------------------- rules */

/* every slot combination of inputs i.. under the path so far */
static void grid_combos(const ctx *x, const plan *pl, unsigned i, char *path, size_t plen)
{
  FILE *f = x->f;
  const int prod = pl->and_op;
  for (unsigned s = 0; s < pl->in[i].maxact; s++) {
    char np[256];
    snprintf(np, sizeof np, "%s_%u", path, s);
    int ind = 2 + 2 * (int)i;
    if (i == 0)
      fprintf(f, "%*s{\n%*s%s d%s = mu0_%u;\n%*sunsigned r%s = t0_%u * %luu;\n", ind, "",
              ind + 2, "", x->R, np, s, ind + 2, "", np, s, pl->stride[0]);
    else if (prod)
      fprintf(f, "%*s{\n%*s%s d%s = d%s * mu%u_%u;\n", ind, "", ind + 2, "", x->R, np, path, i, s);
    else
      fprintf(f, "%*s{\n%*s%s d%s = mu%u_%u < d%s ? mu%u_%u : d%s;\n", ind, "", ind + 2, "", x->R,
              np, i, s, path, i, s, path);
    if (i > 0)
      fprintf(f, "%*sunsigned r%s = r%s + t%u_%u * %luu;\n", ind + 2, "", np, path, i, s,
              pl->stride[i]);
    if (i + 1 < pl->nin) {
      grid_combos(x, pl, i + 1, np, plen);
    } else {
      if (pl->weighted)
        fprintf(f, "%*sd%s *= %s_gw[r%s];\n", ind + 2, "", np, x->p, np);
      for (unsigned o = 0; o < pl->nout; o++)
        /* written as a max so the compiler can use a max instruction, not a
         * branch that random inputs would mispredict */
        fprintf(f, "%*s{\n%*sunsigned c = %s_g%u[r%s];\n%*sh%u[c] = d%s > h%u[c] ? d%s : h%u[c];\n%*s}\n",
                ind + 2, "", ind + 4, "", x->p, o, np, ind + 4, "", o, np, o, np, o, ind + 2, "");
    }
    fprintf(f, "%*s}\n", ind, "");
  }
}

static void grid_tables(const ctx *x, const fz_model *m, const plan *pl)
{
  FILE *f = x->f;
  char name[64], b[64];
  for (unsigned o = 0; o < pl->nout; o++) {
    unsigned nt = m->vars[m->outputs[o]].nterms;
    snprintf(name, sizeof name, "g%u[%lu]", o, pl->ncombo);
    fprintf(f, "/* rule grid: the term of output %u that each combination concludes\n"
               " * (%u: none) */\n", o, nt);
    arr_open(f, nt < 255 ? "uint8_t" : "uint16_t", x->p, name);
    for (unsigned long r = 0; r < pl->ncombo; r++) {
      unsigned t = pl->gconcl[r * pl->nout + o];
      fprintf(f, "%s%u%s", r % 16 ? " " : "\n  ", t == pl->gnone ? nt : t,
              r + 1 < pl->ncombo ? "," : "");
    }
    fputs("\n};\n", f);
  }
  if (pl->weighted) {
    snprintf(name, sizeof name, "gw[%lu]", pl->ncombo);
    arr_open(f, x->R, x->p, name);
    for (unsigned long r = 0; r < pl->ncombo; r++)
      fprintf(f, "%s%s%s", r % 6 ? " " : "\n  ", lit(x, pl->gweight[r], b, sizeof b),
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
  char b[64];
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
            if (pl->and_op)
              fprintf(f, "    d *= m%u[%u];\n", pr->pin[q], pr->pterm[q]);
            else
              fprintf(f, "    if (m%u[%u] < d)\n      d = m%u[%u];\n", pr->pin[q], pr->pterm[q],
                      pr->pin[q], pr->pterm[q]);
          }
          if (pr->weight != 1)
            fprintf(f, "    d *= %s;\n", lit(x, pr->weight, b, sizeof b));
          for (unsigned k = 0; k < pr->nconcl; k++)
            fprintf(f, "    if (d > h%u[%u])\n      h%u[%u] = d;\n", pr->cout[k], pr->cterm[k],
                    pr->cout[k], pr->cterm[k]);
        }
        fputs("    break;\n", f);
      }
      fputs("  default:\n    break;\n  }\n", f);
    }
  }
}

/* ---------------------------------------------------------------- outputs */

/* The line a term follows on a segment, by shape: the edges of triangles
 * and trapezoids (and the overlaps of a strong partition, one edge falling
 * while the next rises) have closed forms without a division. */
enum { PAT_UP, PAT_DOWN, PAT_FLAT, PAT_GEN };
enum {
  H_TRAP = 1, H_UP = 2, H_DOWN = 4, H_FLAT = 8, H_SEG1 = 16, H_XPAIR = 32, H_SEG2 = 64,
  H_SEGK = 128
};

static int pat(const plan_seg *s)
{
  if (s->ya == 0 && s->yb == 1)
    return PAT_UP;
  if (s->ya == 1 && s->yb == 0)
    return PAT_DOWN;
  if (s->ya == 1 && s->yb == 1)
    return PAT_FLAT;
  return PAT_GEN;
}

static const int pat_helper[] = { H_UP, H_DOWN, H_FLAT, H_SEG1 };

static int partition_output(const plan_out *po);

/* the helpers output_exact will call */
static int exact_helpers(const plan *pl)
{
  int used = 0;
  for (unsigned k = 0; k < pl->nout; k++) {
    const plan_out *po = &pl->out[k];
    if (partition_output(po))
      continue;
    for (unsigned j = 0; j < po->nseg; j++) {
      const plan_seg *sc = &po->sc[po->seg[j]];
      unsigned n = po->seg[j + 1] - po->seg[j];
      if (n == 1)
        used |= pat_helper[pat(&sc[0])];
      if (n == 2) {
        int a = pat(&sc[0]), b = pat(&sc[1]);
        if ((a == PAT_DOWN && b == PAT_UP) || (a == PAT_UP && b == PAT_DOWN))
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
  int k = pat(s);
  if (k == PAT_GEN)
    fprintf(x->f, "%s%s_seg1(%s, %s, %s, %s, h%u[%u], &A, &M);\n", indent, x->p, p0, p1,
            lit(x, s->ya, a, 64), lit(x, s->yb, b, 64), o, s->term);
  else
    fprintf(x->f, "%s%s_%s(%s, %s, h%u[%u], &A, &M);\n", indent, x->p, name[k], p0, p1, o,
            s->term);
}

/* An output whose terms are edges of a partition: every segment holds one
 * term rising 0 -> 1, falling 1 -> 0 or flat at 1, or one falling while
 * the next rises (triangles and trapezoids that overlap pairwise, like
 * FLmRB's).  Then the area under the aggregate max_t g_t is the sum of the
 * clipped terms' areas less, on each shared segment, the area under the
 * smaller of the two (max(a, b) = a + b - min(a, b)).  A clipped term's area
 * and moment are polynomials in its height whose coefficients are fixed by
 * its shape (summed here over its segments), and the shared part has a
 * closed form too, so the centroid needs no test of which terms fired: a
 * term that did not has height 0 and adds 0. */
static int partition_output(const plan_out *po)
{
  for (unsigned j = 0; j < po->nseg; j++) {
    unsigned n = po->seg[j + 1] - po->seg[j];
    const plan_seg *sc = &po->sc[po->seg[j]];
    if (n > 2)
      return 0;
    for (unsigned q = 0; q < n; q++)
      if (pat(&sc[q]) == PAT_GEN)
        return 0;
    if (n == 2 && !((pat(&sc[0]) == PAT_DOWN && pat(&sc[1]) == PAT_UP) ||
                    (pat(&sc[0]) == PAT_UP && pat(&sc[1]) == PAT_DOWN)))
      return 0;
  }
  return 1;
}

static void output_partition(const ctx *x, const fz_model *m, const plan *pl, unsigned o)
{
  const plan_out *po = &pl->out[o];
  unsigned nt = m->vars[m->outputs[o]].nterms;
  FILE *f = x->f;
  char b[6][64];
  /* per term: A(h) = h (a1 + a2 h), M(h) = h (m1 + h (m2 + m3 h)) */
  double (*c)[5] = emit_alloc(sizeof *c * (nt + 1));
  for (unsigned j = 0; j < po->nseg; j++) {
    double p0 = po->p[j], p1 = po->p[j + 1], w = p1 - p0;
    for (unsigned q = po->seg[j]; q < po->seg[j + 1]; q++) {
      double *k = c[po->sc[q].term];
      switch (pat(&po->sc[q])) {
      case PAT_FLAT: /* h over the segment */
        k[0] += w;
        k[2] += w * 0.5 * (p0 + p1);
        break;
      case PAT_UP:
        if (pl->act) { /* h s */
          k[0] += 0.5 * w;
          k[2] += w * (0.5 * p0 + w / 3);
        } else { /* min(h, s) */
          k[0] += w;
          k[1] -= 0.5 * w;
          k[2] += w * p0 + 0.5 * w * w;
          k[3] -= 0.5 * w * p0;
          k[4] -= w * w / 6;
        }
        break;
      case PAT_DOWN:
        if (pl->act) { /* h (1 - s) */
          k[0] += 0.5 * w;
          k[2] += w * (0.5 * p0 + w / 6);
        } else { /* min(h, 1 - s) */
          k[0] += w;
          k[1] -= 0.5 * w;
          k[2] += w * p1 - 0.5 * w * w;
          k[3] -= 0.5 * w * p1;
          k[4] += w * w / 6;
        }
        break;
      }
    }
  }
  fprintf(f, "  /* a partition of triangle and trapezoid edges: closed form, no tests */\n"
             "  A = 0;\n  M = 0;\n");
  for (unsigned t = 0; t < nt; t++) {
    double *k = c[t];
    if (k[0] == 0 && k[2] == 0)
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
  for (unsigned j = 0; j < po->nseg; j++) {
    if (po->seg[j + 1] - po->seg[j] != 2)
      continue;
    const plan_seg *sc = &po->sc[po->seg[j]];
    unsigned dn = pat(&sc[0]) == PAT_DOWN ? sc[0].term : sc[1].term;
    unsigned up = pat(&sc[0]) == PAT_DOWN ? sc[1].term : sc[0].term;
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
              x->o->real_float ? "0.5f" : "0.5", x->o->real_float ? "0.25f" : "0.25",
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
      int a = pat(&sc[0]), b = pat(&sc[1]);
      if ((a == PAT_DOWN && b == PAT_UP) || (a == PAT_UP && b == PAT_DOWN)) {
        /* xpair is right when either height is 0 too: one test, not three
         * (heights are >= 0, so the sum is 0 only when both are) */
        unsigned dn = a == PAT_DOWN ? t1 : t2, up = a == PAT_DOWN ? t2 : t1;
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
          c->rule == FZ_SAMPLE_MIDPOINT ? (x->o->real_float ? "0.5f" : "0.5")
                                        : (x->o->real_float ? "0.0f" : "0.0"),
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
  char b[64];
  if (v->default_kind == FZ_DEFAULT_NC)
    fprintf(x->f, "  if (A > 0)\n    out->%s = M / A;\n", n->out[o]);
  else
    fprintf(x->f, "  out->%s = A > 0 ? M / A : %s;\n", n->out[o],
            lit(x, v->default_kind == FZ_DEFAULT_NAN ? (double)NAN : v->default_value, b, sizeof b));
}

static void emit_fast(const fz_model *m, const emit_opts *o, const emit_names *n,
                      const plan *pl, FILE *f)
{
  ctx x = { f, o, o->prefix, o->real_float ? "float" : "double" };
  const char *p = o->prefix;
  char cm[256], b[64];
  int sampled = o->centroid.centroid == FZ_CENTROID_SAMPLED;
  unsigned maxseg = 1;
  for (unsigned k = 0; k < pl->nout; k++)
    if (pl->out[k].maxseg > maxseg)
      maxseg = pl->out[k].maxseg;

  fprintf(f, "/* Fast path, unrolled: input cells, %s, %s centroid. */\n",
          pl->grid ? "every active combination of the rule grid" : "rules by first premise term",
          sampled ? "sampled" : "exact");
  fprintf(f, "#include \"%s\"\n#include <stdint.h>\n", o->header_name);
  if (emit_default_nan(m))
    fputs("#include <math.h>\n", f);
  fputc('\n', f);

  for (unsigned i = 0; i < pl->nin; i++) {
    emit_comment_text(cm, sizeof cm, m->vars[m->inputs[i]].name);
    fprintf(f, "/* input %u (%s): breakpoints; per slot and cell: term, mu at the cell's\n"
               " * left breakpoint, slope */\n", i, cm);
    input_tables(&x, pl, i, m->vars[m->inputs[i]].nterms);
    fputc('\n', f);
  }
  if (pl->grid)
    grid_tables(&x, m, pl);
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
  if (!sampled) {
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
  fprintf(f, "  %s", x.R);
  for (unsigned i = 0; i < pl->nin; i++)
    fprintf(f, "%s v%u = in->%s", i ? "," : "", i, n->in[i]);
  fprintf(f, ", d, A, M;\n  int k, c;\n");
  for (unsigned i = 0; i < pl->nin; i++) {
    fprintf(f, "  unsigned");
    for (unsigned s = 0; s < pl->in[i].maxact; s++)
      fprintf(f, "%s t%u_%u", s ? "," : "", i, s);
    fprintf(f, ";\n  %s", x.R);
    for (unsigned s = 0; s < pl->in[i].maxact; s++)
      fprintf(f, "%s mu%u_%u", s ? "," : "", i, s);
    fputs(";\n", f);
  }
  for (unsigned k = 0; k < pl->nout; k++)
    fprintf(f, "  %s h%u[%u] = { 0 };\n", x.R, k, m->vars[m->outputs[k]].nterms + 1);
  if (sampled)
    fputs("  unsigned i, j;\n", f);
  if (!sampled && maxseg > 2)
    fprintf(f, "  %s ya[%u], yb[%u], hk[%u];\n  unsigned k2;\n", x.R, maxseg, maxseg, maxseg);

  /* NaN: the defaults */
  fputs("\n  if (", f);
  for (unsigned i = 0; i < pl->nin; i++)
    fprintf(f, "%sv%u != v%u", i ? " || " : "", i, i);
  fputs(") {\n", f);
  for (unsigned k = 0; k < pl->nout; k++) {
    const fz_var *v = &m->vars[m->outputs[k]];
    if (v->default_kind != FZ_DEFAULT_NC)
      fprintf(f, "    out->%s = %s;\n", n->out[k],
              lit(&x, v->default_kind == FZ_DEFAULT_NAN ? (double)NAN : v->default_value, b, sizeof b));
  }
  fputs("    return;\n  }\n", f);

  for (unsigned i = 0; i < pl->nin; i++)
    input_code(&x, m, pl, i);

  fputs("\n  /* rules */\n", f);
  if (pl->grid) {
    char path[8] = "";
    grid_combos(&x, pl, 0, path, 0);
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
                lit(&x, o->centroid.min_degree, b, sizeof b), k, t);
    }
    if (sampled) {
      fprintf(f, "  {\n  %s f;\n", x.R);
      output_sampled(&x, m, pl, k);
      fputs("  }\n", f);
    } else if (partition_output(&pl->out[k])) {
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
  return emit_c_file(m, o, c, h, ~0u, emit_fast);
}
