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

/* Where a term can be nonzero: outside [*xa, *xb] its membership is 0 for
 * certain, so the sweep below need not evaluate it there.  Smooth shapes
 * (and any shape not listed) may be nonzero anywhere. */
static void term_hull(const fz_model *m, unsigned t, double *xa, double *xb) {
  const fz_term *tm = &m->terms[t];
  const double *p = &m->params[tm->first_param];
  *xa = -HUGE_VAL;
  *xb = HUGE_VAL;
  switch (tm->shape) {
  case FZ_SHAPE_POINTS: { /* constant beyond the ends, linear between points */
    unsigned n = tm->nparams / 2u, first = n, last = n;
    for (unsigned k = 0; k < n; k++)
      if (p[2 * k + 1] > 0) {
        if (first == n) first = k;
        last = k;
      }
    if (first == n) { /* zero everywhere */
      *xa = HUGE_VAL;
      *xb = -HUGE_VAL;
      return;
    }
    if (first > 0) *xa = p[2 * (first - 1)];
    if (last + 1 < n) *xb = p[2 * (last + 1)];
    return;
  }
  case FZ_SHAPE_SINGLETON: *xa = *xb = p[0]; return;
  case FZ_SHAPE_SINGLETONS:
    *xa = HUGE_VAL;
    *xb = -HUGE_VAL;
    for (unsigned k = 0; k + 1 < tm->nparams; k += 2)
      if (p[k + 1] > 0) {
        *xa = fmin(*xa, p[k]);
        *xb = fmax(*xb, p[k]);
      }
    return;
  case FZ_SHAPE_SSHAPE: *xa = p[0]; return;
  case FZ_SHAPE_ZSHAPE: *xb = fmax(p[0], p[1]); return;
  case FZ_SHAPE_PISHAPE:
    *xa = p[0];
    *xb = fmax(p[2], p[3]);
    return;
  case FZ_SHAPE_COSINE:
    *xa = fmin(p[0] - p[1] / 2, p[0] + p[1] / 2);
    *xb = fmax(p[0] - p[1] / 2, p[0] + p[1] / 2);
    return;
  default: return;
  }
}

/* A term switching on or off at a cell of one input's axis. */
typedef struct {
  uint32_t cell, term;
  bool on;
} Event;

static int cmp_event(const void *a, const void *b) {
  const Event *x = a, *y = b;
  if (x->cell != y->cell) return x->cell < y->cell ? -1 : 1;
  return (int)x->on - (int)y->on; /* offs first */
}

/* The sweep's state.  A conjunctive rule (see conjunctive) can fire only
 * in a cell where every term it tests is nonzero: cnt[k] counts those of
 * rule k's need[k] distinct terms, and the rules with cnt == need are the
 * candidates, kept in cand[] (pos[k] is k's place there, or -1).  Rules
 * that are not conjunctive are candidates everywhere (always[], need 0);
 * rules of weight 0 never are (need UINT32_MAX). */
typedef struct {
  const fz_model *m;
  uint32_t first_rule;
  uint8_t *nz;                 /* per term: nonzero in the current cell  */
  uint32_t *tr_at, *tr;        /* per term: the conjunctive rules testing it */
  uint32_t *cnt, *need;
  int32_t *pos;
  uint32_t *cand, ncand;
  uint32_t *always, nalways;
} Sweep;

static void term_set(Sweep *s, uint32_t t, bool on) {
  if (s->nz[t] == on) return;
  s->nz[t] = on;
  for (uint32_t i = s->tr_at[t]; i < s->tr_at[t + 1]; i++) {
    uint32_t k = s->tr[i];
    if (on && ++s->cnt[k] == s->need[k]) {
      s->pos[k] = (int32_t)s->ncand;
      s->cand[s->ncand++] = k;
    } else if (!on && s->cnt[k]-- == s->need[k]) {
      uint32_t last = s->cand[--s->ncand];
      s->cand[s->pos[k]] = last;
      s->pos[last] = s->pos[k];
      s->pos[k] = -1;
    }
  }
}

/* The events of one axis at `cell`, from *at on (they are sorted). */
static void apply_events(Sweep *s, const Event *ev, size_t nev, size_t *at, uint32_t cell) {
  for (; *at < nev && ev[*at].cell == cell; ++*at) term_set(s, ev[*at].term, ev[*at].on);
}

static bool rule_fires(const Sweep *s, uint32_t k, const double *in) {
  return fz_rule_degree(s->m, s->first_rule + k, in) > 0;
}

/* Does any rule fire at `in`?  The one that fired last is tried first: the
 * next cell is its neighbour. */
static bool sweep_fires(const Sweep *s, const double *in, uint32_t *hint) {
  if ((s->pos[*hint] >= 0 || s->need[*hint] == 0) && rule_fires(s, *hint, in)) return true;
  for (uint32_t i = 0; i < s->nalways; i++)
    if (rule_fires(s, s->always[i], in)) return *hint = s->always[i], true;
  for (uint32_t i = 0; i < s->ncand; i++)
    if (rule_fires(s, s->cand[i], in)) return *hint = s->cand[i], true;
  return false;
}

int fclc_coverage_block(const fz_model *m, unsigned block, Coverage *c) {
  return fclc_coverage_walk(m, block, c, NULL, NULL);
}

int fclc_coverage_walk(const fz_model *m, unsigned block, Coverage *c,
                       void (*dead)(void *ctx, const double *lo, const double *hi), void *ctx) {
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
      if (m->vars[op->var].kind != FZ_VAR_INPUT) { /* fuzzylite's chained rules */
        c->why = "rules that test an output";
        return -1;
      }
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
  for (unsigned i = 0; i < d; i++) {
    const fz_var *v = &m->vars[c->inputs[i]];
    if (!isfinite(v->min) || !isfinite(v->max)) {
      c->why = "an input without a finite range";
      return -1;
    }
  }

  int rc = -1;
  double *cuts[16] = {0}, *cen[16] = {0};
  Event *ev[16] = {0};
  size_t nev[16] = {0}, at[16] = {0};
  unsigned ncuts[16];
  double *in = NULL;
  Sweep s = {0};
  uint32_t *dyn = NULL, ndyn = 0;
  uint64_t cells = 1;
  for (unsigned i = 0; i < d; i++) {
    const fz_var *v = &m->vars[c->inputs[i]];
    unsigned cap = 2;
    for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++) cap += m->terms[t].nparams + 4u;
    double *bp = malloc(cap * sizeof *bp);
    if (!bp) goto done;
    cuts[i] = bp;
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
      if (!bp) goto done;
      for (unsigned j = 0; j <= k; j++) bp[j] = v->min + (v->max - v->min) * j / k;
      cuts[i] = bp;
      ncuts[i] = k + 1;
    }
  }
  c->exact = exact;
  in = calloc((size_t)m->ninputs + 1, sizeof *in);
  if (!in) goto done;
  for (unsigned i = 0; i < m->ninputs; i++) {
    const fz_var *v = &m->vars[m->inputs[i]];
    in[i] = isfinite(v->min) && isfinite(v->max) ? (v->min + v->max) / 2 : 0;
  }

  /* the rules: which terms each conjunctive one needs, and the reverse */
  size_t nt = (size_t)m->nterms + 1, nr = b->nrules;
  s.m = m;
  s.first_rule = b->first_rule;
  s.nz = calloc(nt, 1);
  s.tr_at = calloc(nt + 1, sizeof *s.tr_at);
  s.cnt = calloc(nr, sizeof *s.cnt);
  s.need = calloc(nr, sizeof *s.need);
  s.pos = malloc(nr * sizeof *s.pos);
  s.cand = malloc(nr * sizeof *s.cand);
  s.always = malloc(nr * sizeof *s.always);
  dyn = malloc(nt * sizeof *dyn);
  if (!s.nz || !s.tr_at || !s.cnt || !s.need || !s.pos || !s.cand || !s.always || !dyn) goto done;
  for (int pass = 0; pass < 2; pass++) { /* count, then fill */
    for (uint32_t k = 0; k < nr; k++) {
      const fz_rule *ru = &m->rules[b->first_rule + k];
      s.pos[k] = -1;
      if (!(ru->weight > 0)) { /* never fires, never a candidate */
        s.need[k] = UINT32_MAX;
        continue;
      }
      if (!conjunctive(m, ru)) {
        if (pass == 0) s.always[s.nalways++] = k;
        continue;
      }
      uint16_t seen[64];
      unsigned ns = 0;
      for (uint32_t j = 0; j < ru->ncode; j++) {
        const fz_code *op = &m->code[ru->first_code + j];
        if (op->op != FZ_OP_TERM) continue;
        unsigned q = 0;
        while (q < ns && seen[q] != op->term) q++;
        if (q < ns) continue;
        seen[ns++] = op->term;
        if (pass == 0) s.tr_at[op->term + 1]++;
        else s.tr[s.tr_at[op->term]++] = k;
      }
      s.need[k] = ns;
      if (pass == 0 && ns == 0) s.always[s.nalways++] = k;
    }
    if (pass == 0) {
      for (size_t t = 0; t < nt; t++) s.tr_at[t + 1] += s.tr_at[t];
      s.tr = malloc((s.tr_at[nt] + 1) * sizeof *s.tr);
      if (!s.tr) goto done;
    } else { /* the fill moved each start to the next one's: move back */
      for (size_t t = nt; t > 0; t--) s.tr_at[t] = s.tr_at[t - 1];
      s.tr_at[0] = 0;
    }
  }

  /* each input's axis: where each of its terms that a conjunctive rule
   * tests switches on and off, from one evaluation per cell within the
   * term's hull; terms with a parameter that names a variable change with
   * the other inputs and are evaluated in every cell instead */
  for (unsigned i = 0; i < d; i++) {
    const fz_var *v = &m->vars[c->inputs[i]];
    unsigned n = ncuts[i] - 1;
    size_t cap = 0;
    cen[i] = malloc(n * sizeof *cen[i]);
    if (!cen[i]) goto done;
    for (unsigned j = 0; j < n; j++) cen[i][j] = (cuts[i][j] + cuts[i][j + 1]) / 2;
    for (uint32_t t = v->first_term; t < (uint32_t)v->first_term + v->nterms; t++) {
      if (s.tr_at[t + 1] == s.tr_at[t]) continue; /* no conjunctive rule tests it */
      bool dynamic = false;
      for (unsigned q = 0; m->param_var && q < m->terms[t].nparams; q++)
        if (m->param_var[m->terms[t].first_param + q] >= 0) dynamic = true;
      if (dynamic) {
        dyn[ndyn++] = t;
        continue;
      }
      double xa, xb;
      term_hull(m, t, &xa, &xb);
      unsigned lo = 0, hi = n; /* first centre >= xa */
      while (lo < hi) {
        unsigned mid = lo + (hi - lo) / 2;
        if (cen[i][mid] < xa) lo = mid + 1; else hi = mid;
      }
      bool on = false;
      for (unsigned j = lo; j <= n; j++) {
        bool z = j < n && cen[i][j] <= xb && fz_membership(m, t, cen[i][j], in) > 0;
        if (z != on) {
          if (nev[i] + 1 > cap) {
            cap = cap ? 2 * cap : 64;
            Event *e = realloc(ev[i], cap * sizeof *e);
            if (!e) goto done;
            ev[i] = e;
          }
          ev[i][nev[i]++] = (Event){j, t, z};
          on = z;
        }
        if (!on && !(j < n && cen[i][j] <= xb)) break;
      }
    }
    if (nev[i]) qsort(ev[i], nev[i], sizeof *ev[i], cmp_event);
    apply_events(&s, ev[i], nev[i], &at[i], 0);
  }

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
    for (uint32_t q = 0; q < ndyn; q++) {
      uint32_t t = dyn[q];
      term_set(&s, t, fz_membership(m, t, in[m->terms[t].var], in) > 0);
    }
    c->cells++;
    if (!sweep_fires(&s, in, &hint)) {
      c->dead++;
      c->dead_volume += exact ? (box > 0 ? vol / box : 1) : 0;
      add_box(c, lo, hi);
      if (dead) dead(ctx, lo, hi);
    }
    /* the next cell: the last input moves fastest */
    unsigned i = d;
    while (i > 0) {
      i--;
      unsigned n = ncuts[i] - 1;
      if (++idx[i] < n) {
        apply_events(&s, ev[i], nev[i], &at[i], idx[i]);
        break;
      }
      apply_events(&s, ev[i], nev[i], &at[i], n); /* off at the far end */
      idx[i] = 0;
      at[i] = 0;
      apply_events(&s, ev[i], nev[i], &at[i], 0);
      if (i == 0) goto swept;
    }
  }
swept:
  if (!exact) c->dead_volume = c->cells ? (double)c->dead / (double)c->cells : 0;
  rc = 0;
done:
  for (unsigned i = 0; i < d; i++) {
    free(cuts[i]);
    free(cen[i]);
    free(ev[i]);
  }
  free(in);
  free(dyn);
  free(s.nz);
  free(s.tr_at);
  free(s.tr);
  free(s.cnt);
  free(s.need);
  free(s.pos);
  free(s.cand);
  free(s.always);
  return rc;
}
