/* coverage.c: the regions of a rule block's input space where no rule fires
 * (`fclc info` prints them, `fclc check` warns with them).
 *
 * Coverage is exact where it can be.  Cut each input's range at every
 * breakpoint of the terms the block tests (points, and the ends of the flat
 * or zero parts of S, Z, Pi and cosine shapes).  Inside one cell each such
 * term is then either zero everywhere or nowhere, and equal to one
 * everywhere or (almost) nowhere, and so is every hedge of it and every
 * MIN/PROD/Einstein/Hamacher/drastic AND and every OR of those: whether a
 * rule fires is the same all over the cell's interior, so one evaluation of
 * fz_rule_degree at the cell's centre decides it.  Operators whose zero set
 * depends on sums (AND BDIF, NMIN; OR BSUM, NSUM, NMAX under a NOT), shapes
 * with unknown zero sets and parameters that name variables break that; so
 * does a grid too large to walk.  Then a regular grid of sample points is
 * evaluated instead, and the report says "sampled".
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"
#include "fz_eval.h"

/* Limits: exact cells, rule evaluations, and the sampled grid's points. */
enum { MAX_CELLS = 400000, MAX_WORK = 40000000, MAX_SAMPLES = 20000 };

/* Breakpoints where a term's zero or one set may change; false if unknown. */
static bool term_breaks(const fz_model *m, unsigned t, double *bp, unsigned *n) {
  const fz_term *tm = &m->terms[t];
  const double *p = &m->params[tm->first_param];
  if (m->param_var)
    for (unsigned i = 0; i < tm->nparams; i++)
      if (m->param_var[tm->first_param + i] >= 0) return false;
  switch (tm->shape) {
  case FZ_SHAPE_POINTS:
  case FZ_SHAPE_SINGLETONS:
    for (unsigned i = 0; i < tm->nparams; i += 2) bp[(*n)++] = p[i];
    return true;
  case FZ_SHAPE_SINGLETON: bp[(*n)++] = p[0]; return true;
  case FZ_SHAPE_SSHAPE:
  case FZ_SHAPE_ZSHAPE:
  case FZ_SHAPE_CONCAVE:
    bp[(*n)++] = p[0];
    bp[(*n)++] = p[1];
    return true;
  case FZ_SHAPE_PISHAPE:
    for (unsigned i = 0; i < 4; i++) bp[(*n)++] = p[i];
    return true;
  case FZ_SHAPE_COSINE:
    bp[(*n)++] = p[0] - p[1] / 2;
    bp[(*n)++] = p[0];
    bp[(*n)++] = p[0] + p[1] / 2;
    return true;
  case FZ_SHAPE_GAUSSIAN: /* positive everywhere, one at one point only */
  case FZ_SHAPE_GAUSSIANPRODUCT:
  case FZ_SHAPE_BELL:
  case FZ_SHAPE_SIGMOID:
  case FZ_SHAPE_SIGMOIDPRODUCT:
  case FZ_SHAPE_SIGMOIDDIFFERENCE:
  case FZ_SHAPE_SPIKE:
    if (tm->shape == FZ_SHAPE_GAUSSIANPRODUCT) { /* one between the means */
      bp[(*n)++] = p[0];
      bp[(*n)++] = p[2];
    }
    return true;
  default:
    return false;
  }
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* A rule whose premise is only terms joined by AND, with hedges that keep
 * zero at zero (not `not` or `any`), cannot fire where one of its terms is
 * zero, whatever the t-norm: a cheap test before fz_rule_degree. */
static bool conjunctive(const fz_model *m, const fz_rule *r) {
  for (uint32_t k = 0; k < r->ncode; k++) {
    const fz_code *op = &m->code[r->first_code + k];
    if (op->op != FZ_OP_TERM && op->op != FZ_OP_AND) return false;
    for (int h = 0; op->op == FZ_OP_TERM && h < op->nhedges; h++)
      if (op->hedges[h] == FZ_HEDGE_NOT || op->hedges[h] == FZ_HEDGE_ANY) return false;
  }
  return true;
}

/* Does any rule of the block fire at `in`?  nz[t]: term t is nonzero there
 * (for the terms of the inputs the block tests). */
static bool fires(const fz_model *m, const fz_block *b, const double *in, const uint8_t *conj,
                  const uint8_t *nz, uint32_t *hint) {
  /* start from the rule that fired last: the next cell is its neighbour */
  for (uint32_t i = 0; i < b->nrules; i++) {
    uint32_t k = (*hint + i) % b->nrules, r = b->first_rule + k;
    const fz_rule *ru = &m->rules[r];
    if (conj[k]) {
      bool zero = false;
      for (uint32_t j = 0; j < ru->ncode && !zero; j++) {
        const fz_code *op = &m->code[ru->first_code + j];
        if (op->op == FZ_OP_TERM && !nz[op->term]) zero = true;
      }
      if (zero) continue;
    }
    if (ru->weight > 0 && fz_rule_degree(m, r, in) > 0) {
      *hint = k;
      return true;
    }
  }
  return false;
}

/* Adds a dead box, merging it into the last one when they touch along the
 * last input and agree on the others. */
static void add_box(Coverage *c, const double *lo, const double *hi) {
  unsigned d = c->ninputs;
  if (c->nboxes > 0) {
    unsigned k = c->nboxes - 1;
    bool same = true;
    for (unsigned i = 0; i + 1 < d && same; i++) same = c->lo[k][i] == lo[i] && c->hi[k][i] == hi[i];
    if (same && c->hi[k][d - 1] == lo[d - 1]) {
      c->hi[k][d - 1] = hi[d - 1];
      return;
    }
  }
  if (c->nboxes >= 8) return;
  memcpy(c->lo[c->nboxes], lo, d * sizeof *lo);
  memcpy(c->hi[c->nboxes], hi, d * sizeof *hi);
  c->nboxes++;
}

int coverage_block(const fz_model *m, unsigned block, Coverage *c) {
  const fz_block *b = &m->blocks[block];
  memset(c, 0, sizeof *c);
  if (b->nrules == 0) return -1;
  for (uint32_t r = b->first_rule; r < b->first_rule + b->nrules; r++)
    if (m->rules[r].ncode > 64) { /* what fz_rule_degree evaluates */
      c->why = "a premise of more than 64 operations";
      return -1;
    }
  uint8_t used[65536 / 8] = {0};
  bool exact = b->and_op != FZ_TNORM_BDIF && b->and_op != FZ_TNORM_NMIN;
  bool has_not = false;
  for (uint32_t r = b->first_rule; r < b->first_rule + b->nrules; r++)
    for (uint32_t k = 0; k < m->rules[r].ncode; k++) {
      const fz_code *op = &m->code[m->rules[r].first_code + k];
      if (op->op == FZ_OP_NOT) has_not = true;
      if (op->op != FZ_OP_TERM) continue;
      if (!(used[op->var >> 3] & (1u << (op->var & 7)))) {
        if (c->ninputs == 16) {
          c->why = "more than 16 inputs";
          return -1;
        }
        used[op->var >> 3] |= (uint8_t)(1u << (op->var & 7));
        c->inputs[c->ninputs++] = op->var;
      }
      for (int h = 0; h < op->nhedges; h++)
        if (op->hedges[h] == FZ_HEDGE_NOT) has_not = true;
    }
  if (has_not && (b->or_op == FZ_SNORM_BSUM || b->or_op == FZ_SNORM_NSUM || b->or_op == FZ_SNORM_NMAX)) exact = false;
  if (!exact) c->why = "the block's operators";
  /* inputs in index order */
  for (unsigned i = 1; i < c->ninputs; i++)
    for (unsigned j = i; j > 0 && c->inputs[j - 1] > c->inputs[j]; j--) {
      uint16_t t = c->inputs[j];
      c->inputs[j] = c->inputs[j - 1];
      c->inputs[j - 1] = t;
    }
  unsigned d = c->ninputs;
  double *cuts[16];
  unsigned ncuts[16];
  uint64_t cells = 1;
  for (unsigned i = 0; i < d; i++) {
    const fz_var *v = &m->vars[c->inputs[i]];
    if (!isfinite(v->min) || !isfinite(v->max)) {
      c->why = "an input without a finite range";
      return -1;
    }
    unsigned cap = 2;
    for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++) cap += m->terms[t].nparams + 4u;
    double *bp = malloc(cap * sizeof *bp);
    if (!bp) return -1;
    unsigned n = 0;
    bp[n++] = v->min;
    bp[n++] = v->max;
    for (unsigned t = v->first_term; t < v->first_term + v->nterms && exact; t++) {
      unsigned before = n;
      if (!term_breaks(m, t, bp, &n)) {
        exact = false;
        c->why = "a term whose zero set is not known";
      }
      unsigned w = before; /* keep the cuts inside the range */
      for (unsigned k = before; k < n; k++)
        if (bp[k] > v->min && bp[k] < v->max) bp[w++] = bp[k];
      n = w;
    }
    qsort(bp, n, sizeof *bp, cmp_double);
    unsigned u = 0;
    for (unsigned k = 0; k < n; k++)
      if (u == 0 || bp[k] != bp[u - 1]) bp[u++] = bp[k];
    if (u < 2) bp[u++] = v->max; /* a range of one point: one cell */
    cuts[i] = bp;
    ncuts[i] = u;
    cells *= u - 1;
    if (cells > MAX_CELLS) cells = MAX_CELLS + 1;
  }
  if (exact && (cells > MAX_CELLS || cells * b->nrules > MAX_WORK)) {
    exact = false;
    c->why = "too many cells";
  }
  if (!exact) {
    /* a regular grid: k points per input, midpoints of k equal parts */
    uint64_t budget = MAX_WORK / b->nrules;
    if (budget > MAX_SAMPLES) budget = MAX_SAMPLES;
    unsigned k = 2;
    while (pow(k + 1, d) <= (double)budget && k < 1000) k++;
    for (unsigned i = 0; i < d; i++) {
      const fz_var *v = &m->vars[c->inputs[i]];
      double *bp = realloc(cuts[i], (k + 1) * sizeof *bp);
      if (!bp) return -1;
      for (unsigned j = 0; j <= k; j++) bp[j] = v->min + (v->max - v->min) * j / k;
      cuts[i] = bp;
      ncuts[i] = k + 1;
    }
  }
  c->exact = exact;
  double *in = calloc((size_t)m->ninputs + 1, sizeof *in);
  for (unsigned i = 0; i < m->ninputs; i++) {
    const fz_var *v = &m->vars[m->inputs[i]];
    in[i] = isfinite(v->min) && isfinite(v->max) ? (v->min + v->max) / 2 : 0;
  }
  uint8_t *conj = malloc(b->nrules), *nz = calloc((size_t)m->nterms + 1, 1);
  if (!conj || !nz) {
    free(conj);
    free(nz);
    free(in);
    for (unsigned i = 0; i < d; i++) free(cuts[i]);
    return -1;
  }
  for (uint32_t r = 0; r < b->nrules; r++) conj[r] = conjunctive(m, &m->rules[b->first_rule + r]);
  uint32_t hint = 0;
  unsigned idx[16] = {0};
  double lo[16], hi[16], box = 1;
  for (unsigned i = 0; i < d; i++) box *= m->vars[c->inputs[i]].max - m->vars[c->inputs[i]].min;
  for (;;) {
    double vol = 1;
    for (unsigned i = 0; i < d; i++) {
      lo[i] = cuts[i][idx[i]];
      hi[i] = cuts[i][idx[i] + 1];
      in[c->inputs[i]] = (lo[i] + hi[i]) / 2;
      vol *= hi[i] - lo[i];
    }
    for (unsigned i = 0; i < d; i++) {
      const fz_var *v = &m->vars[c->inputs[i]];
      for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++)
        nz[t] = fz_membership(m, t, in[c->inputs[i]], in) > 0;
    }
    c->cells++;
    if (!fires(m, b, in, conj, nz, &hint)) {
      c->dead++;
      c->dead_volume += exact ? (box > 0 ? vol / box : 1) : 0;
      add_box(c, lo, hi);
    }
    unsigned i = d;
    while (i > 0 && ++idx[i - 1] >= ncuts[i - 1] - 1) idx[--i] = 0;
    if (i == 0) break;
  }
  if (!exact) c->dead_volume = c->cells ? (double)c->dead / (double)c->cells : 0;
  for (unsigned i = 0; i < d; i++) free(cuts[i]);
  free(in);
  free(conj);
  free(nz);
  return 0;
}
