/* info.c: `fclc info`: what the front end understood, from the flat model only.
 *
 * Prints every variable with its range and its terms in canonical form (the
 * dialect's spelling is gone, so the same model written for jFuzzyLogic and
 * for fuzzylite prints the same), whether each input's point-list terms
 * form a strong partition (where they overlap or leave a gap), every rule
 * block with its operators, rules with the same premise (conflicts and
 * duplicates), the rule count, and coverage (coverage.c): the regions of a
 * block's input space where no rule fires, merged into few boxes (cover.c),
 * each named by the terms nonzero there or, in a gap between terms, the
 * terms bounding it.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"
#include "fz_eval.h"

/* ---------------------------------------------------------------- printing */

static void print_term(const fz_model *m, const fz_term *t) {
  char fn[1024];
  if (t->shape == FZ_SHAPE_FUNCTION && fclc_function_text(m, t, fn, sizeof fn, false)) {
    printf("    %s: Function %s\n", t->name, fn);
    return;
  }
  printf("    %s: %s", t->name, fclc_shape_name(t->shape));
  bool pairs = t->shape == FZ_SHAPE_POINTS || t->shape == FZ_SHAPE_SINGLETONS;
  for (unsigned i = 0; i < t->nparams; i++) {
    unsigned k = t->first_param + i;
    char buf[64];
    if (m->param_var && m->param_var[k] >= 0) snprintf(buf, sizeof buf, "%s", m->vars[m->param_var[k]].name);
    else snprintf(buf, sizeof buf, "%.9g", m->params[k]);
    if (pairs) printf(i % 2 == 0 ? " (%s," : " %s)", buf);
    else printf(" %s", buf);
  }
  printf("\n");
}

static void print_var(const fz_model *m, const fz_var *v) {
  printf("  %s: ", v->name);
  if (isfinite(v->min)) printf("[%.9g, %.9g]%s", v->min, v->max, v->has_range ? "" : " (from the terms)");
  else printf("unbounded (no RANGE, no terms)");
  if (v->kind == FZ_VAR_OUTPUT) {
    printf(", METHOD %s, ACCU %s, DEFAULT ", fclc_method_name(v->method), fclc_snorm_name(v->accu));
    if (v->default_kind == FZ_DEFAULT_NAN) printf("nan");
    else if (v->default_kind == FZ_DEFAULT_NC && isnan(v->default_value)) printf("NC");
    else if (v->default_kind == FZ_DEFAULT_NC) printf("%.9g | NC", v->default_value);
    else printf("%.9g", v->default_value);
  }
  printf(", %u term%s\n", v->nterms, v->nterms == 1 ? "" : "s");
  for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++) print_term(m, &m->terms[t]);
}

/* A premise, back from postfix to infix with the parentheses it needs. */
static int print_cond(const fz_model *m, const fz_rule *r, int at, char *buf, size_t n, int *prec,
                      int depth) {
  const fz_code *op = &m->code[r->first_code + (unsigned)at];
  if (depth > 40) { /* the buffers are finite: elide what is too deep */
    int need = 1;
    while (need > 0 && at >= 0) {
      const fz_code *o = &m->code[r->first_code + (unsigned)at--];
      need += o->op == FZ_OP_TERM ? -1 : o->op == FZ_OP_NOT ? 0 : 1;
    }
    snprintf(buf, n, "...");
    *prec = 3;
    return at;
  }
  if (op->op == FZ_OP_TERM) {
    size_t k = (size_t)snprintf(buf, n, "%s IS", m->vars[op->var].name);
    for (int h = op->nhedges - 1; h >= 0 && k < n; h--)
      k += (size_t)snprintf(buf + k, n - k, " %s", fclc_hedge_name(op->hedges[h]));
    if (k < n && !(op->nhedges == 1 && op->hedges[0] == FZ_HEDGE_ANY))
      snprintf(buf + k, n - k, " %s", m->terms[op->term].name);
    *prec = 3;
    return at - 1;
  }
  char a[512], b[512];
  int pa, pb;
  if (op->op == FZ_OP_NOT) {
    int next = print_cond(m, r, at - 1, a, sizeof a, &pa, depth + 1);
    snprintf(buf, n, pa < 3 ? "NOT (%s)" : "NOT %s", a);
    *prec = 3;
    return next;
  }
  int mine = op->op == FZ_OP_AND ? 2 : 1;
  int next = print_cond(m, r, at - 1, b, sizeof b, &pb, depth + 1);
  next = print_cond(m, r, next, a, sizeof a, &pa, depth + 1);
  snprintf(buf, n, "%s%s%s %s %s%s%s", pa < mine ? "(" : "", a, pa < mine ? ")" : "", mine == 2 ? "AND" : "OR",
           pb <= mine ? "(" : "", b, pb <= mine ? ")" : "");
  *prec = mine;
  return next;
}

static void print_rule(const fz_model *m, const fz_rule *r) {
  char cond[2048];
  int prec;
  print_cond(m, r, (int)r->ncode - 1, cond, sizeof cond, &prec, 0);
  printf("    RULE %u : IF %s THEN", (unsigned)r->number, cond);
  for (unsigned k = 0; k < r->nconcl; k++) {
    const fz_concl *c = &m->concls[r->first_concl + k];
    printf("%s %s IS", k ? "," : "", m->vars[c->var].name);
    for (int h = c->nhedges - 1; h >= 0; h--) printf(" %s", fclc_hedge_name(c->hedges[h]));
    printf(" %s", m->terms[c->term].name);
  }
  if (r->weight != 1) printf(" WITH %.9g", r->weight);
  printf(";\n");
}

/* The dead cells fclc_coverage_walk reports, kept to merge them into boxes. */
typedef struct {
  Arena *a;
  unsigned d;
  DVec cells; /* lo[0..d-1] hi[0..d-1] per cell */
} Holes;

static void on_dead(void *ctx, const double *lo, const double *hi) {
  Holes *h = ctx;
  for (unsigned k = 0; k < h->d; k++) VEC_PUSH(h->a, &h->cells, lo[k]);
  for (unsigned k = 0; k < h->d; k++) VEC_PUSH(h->a, &h->cells, hi[k]);
}

static int cmp_num(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Terms of v with a breakpoint at x: "A3, A4" into buf (empty when none). */
static void terms_at(const fz_model *m, const fz_var *v, double x, char *buf, size_t n) {
  size_t k = 0;
  buf[0] = '\0';
  for (unsigned t = v->first_term; t < v->first_term + v->nterms && k + 40 < n; t++) {
    const fz_term *tm = &m->terms[t];
    bool at = false;
    for (unsigned i = 0; tm->shape == FZ_SHAPE_POINTS && i + 1 < tm->nparams && !at; i += 2)
      at = m->params[tm->first_param + i] == x;
    if (at) k += (size_t)snprintf(buf + k, n - k, "%s%s", k ? ", " : "", tm->name);
  }
}

/* One input of a hole: its interval, and the terms that are nonzero there
 * (the combination no rule covers), or, where none is, the terms whose
 * edges bound the gap. */
static void print_hole_axis(const fz_model *m, unsigned var, const double *cut, unsigned lo, unsigned hi) {
  const fz_var *v = &m->vars[var];
  double x0 = cut[lo], x1 = cut[hi + 1];
  printf("%s in [%.9g, %.9g]", v->name, x0, x1);
  if (m->param_var) return; /* memberships depend on other inputs */
  char names[400];
  size_t k = 0;
  unsigned nz = 0;
  names[0] = '\0';
  for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++) {
    bool on = false;
    for (unsigned j = lo; j <= hi && !on; j++) on = fz_membership(m, t, (cut[j] + cut[j + 1]) / 2, NULL) > 0;
    if (!on) continue;
    nz++;
    if (k + 40 < sizeof names) k += (size_t)snprintf(names + k, sizeof names - k, "%s%s", k ? ", " : "", m->terms[t].name);
  }
  if (nz == v->nterms && nz > 1) printf(" (any term)");
  else if (nz) printf(" (%s)", names);
  else {
    char l[200], r[200];
    terms_at(m, v, x0, l, sizeof l);
    terms_at(m, v, x1, r, sizeof r);
    printf(" (no term of %s is nonzero there", v->name);
    if (l[0] && r[0]) printf(": the gap between %s, to %.9g, and %s, from %.9g", l, x0, r, x1);
    else if (l[0]) printf(": %s ends at %.9g", l, x0);
    else if (r[0]) printf(": %s starts at %.9g", r, x1);
    printf(")");
  }
}

enum { MAX_HOLES_SHOWN = 12 };

/* The holes as few boxes: the dead cells on the grid of the cut values
 * they use, covered by fclc_cover_cells. */
static void print_holes(const fz_model *m, const Coverage *c, Holes *h) {
  unsigned d = c->ninputs;
  size_t ncell = h->cells.n / (2 * (size_t)d);
  double *cut[16];
  unsigned n[16];
  uint64_t size = 1;
  for (unsigned k = 0; k < d; k++) {
    cut[k] = fclc_arena_alloc(h->a, sizeof(double) * 2 * ncell);
    size_t nv = 0;
    for (size_t i = 0; i < ncell; i++) {
      cut[k][nv++] = h->cells.v[i * 2 * d + k];
      cut[k][nv++] = h->cells.v[i * 2 * d + d + k];
    }
    qsort(cut[k], nv, sizeof(double), cmp_num);
    size_t u = 0;
    for (size_t i = 0; i < nv; i++)
      if (u == 0 || cut[k][i] != cut[k][u - 1]) cut[k][u++] = cut[k][i];
    if (u == 1) cut[k][u++] = cut[k][0]; /* a range of one point: one cell */
    n[k] = (unsigned)u - 1;
    size *= n[k];
    if (size > (1u << 24)) return; /* the example boxes are printed instead */
  }
  uint8_t *in = fclc_arena_alloc(h->a, size);
  for (size_t i = 0; i < ncell; i++) {
    uint64_t at = 0;
    for (unsigned k = 0; k < d; k++) {
      double x = h->cells.v[i * 2 * d + k];
      unsigned lo = 0, hi = n[k];
      while (lo < hi) {
        unsigned mid = (lo + hi) / 2;
        if (cut[k][mid] < x) lo = mid + 1;
        else hi = mid;
      }
      at = at * n[k] + lo;
    }
    in[at] = 1;
  }
  uint16_t *blo, *bhi;
  unsigned nb = fclc_cover_cells(h->a, d, n, NULL, in, &blo, &bhi);
  /* in the order of their lower corners (selection sort: few boxes) */
  for (unsigned j = 0; j + 1 < nb; j++) {
    unsigned best = j;
    for (unsigned q = j + 1; q < nb; q++) {
      int c0 = 0;
      for (unsigned k = 0; k < d && !c0; k++) c0 = (blo[q * d + k] > blo[best * d + k]) - (blo[q * d + k] < blo[best * d + k]);
      if (c0 < 0) best = q;
    }
    for (unsigned k = 0; k < d && best != j; k++) {
      uint16_t t = blo[j * d + k];
      blo[j * d + k] = blo[best * d + k];
      blo[best * d + k] = t;
      t = bhi[j * d + k];
      bhi[j * d + k] = bhi[best * d + k];
      bhi[best * d + k] = t;
    }
  }
  printf("      in %u box%s:\n", nb, nb == 1 ? "" : "es");
  for (unsigned j = 0; j < nb && j < MAX_HOLES_SHOWN; j++) {
    printf("      ");
    for (unsigned k = 0; k < d; k++) {
      if (k) printf(", ");
      print_hole_axis(m, c->inputs[k], cut[k], blo[j * d + k], bhi[j * d + k]);
    }
    printf("\n");
  }
  if (nb > MAX_HOLES_SHOWN) printf("      ... and %u more\n", nb - MAX_HOLES_SHOWN);
}

static void print_coverage(const fz_model *m, unsigned b) {
  Coverage c;
  Holes h = {fclc_arena_new(), 0, {0}};
  memset(&c, 0, sizeof c);
  /* the inputs are known only after the walk: count them first */
  uint8_t seen[65536 / 8] = {0};
  for (uint32_t r = m->blocks[b].first_rule; r < m->blocks[b].first_rule + m->blocks[b].nrules; r++)
    for (uint32_t k = 0; k < m->rules[r].ncode; k++) {
      const fz_code *op = &m->code[m->rules[r].first_code + k];
      if (op->op == FZ_OP_TERM && !(seen[op->var >> 3] & (1u << (op->var & 7)))) {
        seen[op->var >> 3] |= (uint8_t)(1u << (op->var & 7));
        h.d++;
      }
    }
  if (fclc_coverage_walk(m, b, &c, h.d ? on_dead : NULL, &h) != 0) {
    printf("    coverage: not computed (%s)\n", c.why ? c.why : "no rules");
    fclc_arena_free(h.a);
    return;
  }
  const char *unit = c.exact ? "cells" : "samples", *unit1 = c.exact ? "cell" : "sample";
  const char *how = c.exact ? "exact, over the cells between term breakpoints" : "sampled on a grid";
  if (c.dead == 0) {
    printf("    coverage: full (%s: %llu %s)\n", how, (unsigned long long)c.cells, c.cells == 1 ? unit1 : unit);
    if (!c.exact) printf("      sampled because of %s\n", c.why);
    fclc_arena_free(h.a);
    return;
  }
  printf("    coverage: no rule fires in %llu of %llu %s, %.4g%% of the input space (%s)\n",
         (unsigned long long)c.dead, (unsigned long long)c.cells, c.cells == 1 ? unit1 : unit, 100 * c.dead_volume,
         how);
  if (!c.exact) printf("      sampled because of %s\n", c.why);
  size_t before = h.cells.n;
  if (h.d == c.ninputs && h.cells.n == c.dead * 2 * h.d) print_holes(m, &c, &h);
  if (h.cells.n != before || h.d != c.ninputs || h.cells.n != c.dead * 2 * h.d) { /* not merged: the examples */
    for (unsigned k = 0; k < c.nboxes; k++) {
      printf("      ");
      for (unsigned i = 0; i < c.ninputs; i++)
        printf("%s%s in [%.9g, %.9g]", i ? ", " : "", m->vars[c.inputs[i]].name, c.lo[k][i], c.hi[k][i]);
      printf("\n");
    }
    if (c.dead > c.nboxes && c.nboxes == 8) printf("      ...\n");
  }
  fclc_arena_free(h.a);
}

/* ---------------------------------------------------------------- partitions */

/* Whether an input's terms form a strong (Ruspini) partition of its range:
 * memberships summing to 1 everywhere.  Only for point lists, where the
 * sum is linear between the breakpoints: two points inside each interval
 * decide it (the breakpoints themselves, steps, are not looked at). */
static void print_partition(const fz_model *m, const fz_var *v) {
  if (v->nterms == 0 || m->param_var || !isfinite(v->min) || !isfinite(v->max) || !(v->max > v->min)) return;
  for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++)
    if (m->terms[t].shape != FZ_SHAPE_POINTS) return;
  Arena *a = fclc_arena_new();
  DVec x = {0};
  VEC_PUSH(a, &x, v->min);
  VEC_PUSH(a, &x, v->max);
  for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++)
    for (unsigned i = 0; i + 1 < m->terms[t].nparams; i += 2) {
      double p = m->params[m->terms[t].first_param + i];
      if (p > v->min && p < v->max) VEC_PUSH(a, &x, p);
    }
  qsort(x.v, x.n, sizeof *x.v, cmp_num);
  unsigned shown = 0, bad = 0;
  /* runs of intervals with one verdict and one set of nonzero terms */
  double run_lo = 0, run_hi = 0, run_ext = 0;
  int run_kind = 0; /* 0 none, 1 overlap (sum > 1), 2 short (0 < sum < 1), 3 gap (sum 0) */
  char run_terms[400] = "", cur_terms[400];
  for (size_t i = 0; i + 1 <= x.n; i++) {
    int kind = 0;
    double ext = 1;
    if (i + 1 < x.n && x.v[i + 1] > x.v[i]) {
      double p[2] = {x.v[i] + (x.v[i + 1] - x.v[i]) / 3, x.v[i] + 2 * (x.v[i + 1] - x.v[i]) / 3};
      size_t k = 0;
      cur_terms[0] = '\0';
      for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++)
        if ((fz_membership(m, t, p[0], NULL) > 0 || fz_membership(m, t, p[1], NULL) > 0) && k + 40 < sizeof cur_terms)
          k += (size_t)snprintf(cur_terms + k, sizeof cur_terms - k, "%s%s", k ? " + " : "", m->terms[t].name);
      double sum[2] = {0, 0};
      for (int q = 0; q < 2; q++)
        for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++) sum[q] += fz_membership(m, t, p[q], NULL);
      /* the sum is linear here: its values at the interval's ends */
      double e0 = 2 * sum[0] - sum[1], e1 = 2 * sum[1] - sum[0];
      double hi = sum[0] > sum[1] ? sum[0] : sum[1], lo = sum[0] < sum[1] ? sum[0] : sum[1];
      if (hi == 0) kind = 3;
      else if (hi > 1 + 1e-9) kind = 1, ext = e0 > e1 ? e0 : e1;
      else if (lo < 1 - 1e-9) kind = 2, ext = e0 < e1 ? e0 : e1;
      if (ext < 1e-12) ext = 0; /* rounding */
    } else if (i + 1 < x.n) {
      continue; /* a repeated breakpoint */
    }
    bool same = kind == run_kind && kind != 0 && strcmp(cur_terms, run_terms) == 0;
    if (same) {
      run_hi = x.v[i + 1];
      if ((kind == 1 && ext > run_ext) || (kind == 2 && ext < run_ext)) run_ext = ext;
      continue;
    }
    if (run_kind) { /* the run before this interval ends */
      if (bad++ == 0) printf("    not a strong partition (the memberships do not sum to 1):\n");
      if (shown++ < 6) {
        printf("      on (%.9g, %.9g): ", run_lo, run_hi);
        if (run_kind == 3) printf("no term (a gap)\n");
        else if (run_kind == 1) printf("%s overlap, up to %.6g\n", run_terms, run_ext);
        else printf("%s%s, down to %.6g\n", run_terms, strchr(run_terms, '+') ? "" : " only", run_ext);
      }
    }
    run_kind = kind;
    if (kind) {
      run_lo = x.v[i];
      run_hi = x.v[i + 1];
      run_ext = ext;
      snprintf(run_terms, sizeof run_terms, "%s", cur_terms);
    }
  }
  if (bad > 6) printf("      ... and %u more\n", bad - 6);
  if (!bad) printf("    a strong partition (the memberships sum to 1 everywhere in the range)\n");
  fclc_arena_free(a);
}

/* ---------------------------------------------------------------- rule pairs */

/* A premise as a sortable key: the terms (with their hedges) of a pure
 * conjunction in a canonical order, else the code as it is. */
static size_t premise_key(const fz_model *m, const fz_rule *r, uint64_t *key) {
  bool conj = true;
  for (uint32_t i = 0; i < r->ncode; i++) conj &= m->code[r->first_code + i].op == FZ_OP_TERM || m->code[r->first_code + i].op == FZ_OP_AND;
  size_t n = 0;
  for (uint32_t i = 0; i < r->ncode; i++) {
    const fz_code *c = &m->code[r->first_code + i];
    if (conj && c->op == FZ_OP_AND) continue;
    uint64_t k = (uint64_t)c->op << 60 | (uint64_t)c->var << 44 | (uint64_t)c->term << 28 | (uint64_t)c->nhedges << 24;
    for (unsigned h = 0; h < c->nhedges && h < 4; h++) k |= (uint64_t)c->hedges[h] << (4 * h);
    key[n++] = k;
  }
  if (conj) /* insertion sort: premises are short */
    for (size_t i = 1; i < n; i++)
      for (size_t j = i; j > 0 && key[j - 1] > key[j]; j--) {
        uint64_t t = key[j];
        key[j] = key[j - 1];
        key[j - 1] = t;
      }
  key[n++] = conj; /* a conjunction and a code that happen to agree differ */
  return n;
}

typedef struct {
  uint64_t *key;
  size_t n;
  uint32_t rule;
} PKey;

static int cmp_pkey(const void *a, const void *b) {
  const PKey *x = a, *y = b;
  size_t n = x->n < y->n ? x->n : y->n;
  for (size_t i = 0; i < n; i++)
    if (x->key[i] != y->key[i]) return x->key[i] < y->key[i] ? -1 : 1;
  if (x->n != y->n) return x->n < y->n ? -1 : 1;
  return (x->rule > y->rule) - (x->rule < y->rule);
}

/* Rules of block b with the same premise (in any order of its ANDed
 * terms): conflicts (another conclusion for an output) and duplicates. */
static void print_rule_pairs(const fz_model *m, unsigned b, unsigned *conflicts, unsigned *dups) {
  const fz_block *blk = &m->blocks[b];
  if (blk->nrules < 2) return;
  Arena *a = fclc_arena_new();
  PKey *pk = fclc_arena_alloc(a, sizeof *pk * blk->nrules);
  for (uint32_t i = 0; i < blk->nrules; i++) {
    const fz_rule *r = &m->rules[blk->first_rule + i];
    pk[i].key = fclc_arena_alloc(a, sizeof *pk[i].key * (r->ncode + 1));
    pk[i].n = premise_key(m, r, pk[i].key);
    pk[i].rule = blk->first_rule + i;
  }
  qsort(pk, blk->nrules, sizeof *pk, cmp_pkey);
  unsigned shown = 0;
  for (uint32_t i = 0; i < blk->nrules;) {
    uint32_t j = i + 1;
    while (j < blk->nrules && pk[j].n == pk[i].n && memcmp(pk[j].key, pk[i].key, pk[i].n * sizeof *pk[i].key) == 0) j++;
    for (uint32_t q = i + 1; q < j; q++) { /* each later one against the first */
      const fz_rule *first = &m->rules[pk[i].rule], *r = &m->rules[pk[q].rule];
      for (unsigned x = 0; x < r->nconcl; x++)
        for (unsigned y = 0; y < first->nconcl; y++) {
          const fz_concl *c = &m->concls[r->first_concl + x], *e = &m->concls[first->first_concl + y];
          if (c->var != e->var) continue;
          bool same = c->term == e->term && c->nhedges == e->nhedges && !memcmp(c->hedges, e->hedges, c->nhedges);
          if (same) ++*dups;
          else ++*conflicts;
          if (shown++ >= 12) continue;
          /* rule numbers, not source lines: info prints the model, the same in every dialect */
          if (same)
            printf("    duplicate: rule %u repeats rule %u: %s IS %s\n", (unsigned)r->number, (unsigned)first->number,
                   m->vars[c->var].name, m->terms[c->term].name);
          else
            printf("    conflict: rule %u has the premise of rule %u but concludes %s IS %s, not %s\n",
                   (unsigned)r->number, (unsigned)first->number, m->vars[c->var].name, m->terms[c->term].name,
                   m->terms[e->term].name);
        }
    }
    i = j;
  }
  if (shown > 12) printf("    ... %u more conflicts and duplicates\n", shown - 12);
  fclc_arena_free(a);
}

static void print_model(const fz_model *m, bool rules) {
  printf("FUNCTION_BLOCK %s\n", m->name[0] ? m->name : "(unnamed)");
  if (m->dialect != FZ_DIALECT_IEC)
    printf("dialect: %s%s\n", fclc_dialect_name(m->dialect),
           m->min_degree > 0 ? m->dialect == FZ_DIALECT_FUZZYLITE ? " (rules fire from degree 1e-06)" : "" : "");
  static const char *const heads[] = {"inputs", "outputs", "locals"};
  for (int kind = FZ_VAR_INPUT; kind <= FZ_VAR_LOCAL; kind++) {
    bool head = false;
    for (unsigned i = 0; i < m->nvars; i++) {
      if (m->vars[i].kind != kind) continue;
      if (!head) printf("%s:\n", heads[kind]);
      head = true;
      print_var(m, &m->vars[i]);
      if (kind == FZ_VAR_INPUT) print_partition(m, &m->vars[i]);
    }
  }
  printf("rule blocks:\n");
  unsigned conflicts = 0, dups = 0;
  for (unsigned b = 0; b < m->nblocks; b++) {
    const fz_block *blk = &m->blocks[b];
    printf("  %s: AND %s, OR %s, ACT %s, %u rule%s\n", blk->name[0] ? blk->name : "(unnamed)",
           fclc_tnorm_name(blk->and_op), fclc_snorm_name(blk->or_op), fclc_tnorm_name(blk->act),
           (unsigned)blk->nrules, blk->nrules == 1 ? "" : "s");
    if (rules)
      for (uint32_t r = blk->first_rule; r < blk->first_rule + blk->nrules; r++) print_rule(m, &m->rules[r]);
    print_rule_pairs(m, b, &conflicts, &dups);
    print_coverage(m, b);
  }
  printf("rules: %u", (unsigned)m->nrules);
  if (conflicts || dups)
    printf(" (%u conflict%s, %u duplicate%s)", conflicts, conflicts == 1 ? "" : "s", dups, dups == 1 ? "" : "s");
  printf("\n");
}

int fclc_opt_model(int argc, char **argv, int *i, const char **block) {
  int r = fclc_opt_block(argc, argv, i, block);
  return r ? r : fclc_opt_dialect(argc, argv, i);
}

/* Shared by the commands (fclc.h): --block NAME or --block=NAME. */
int fclc_opt_block(int argc, char **argv, int *i, const char **block) {
  const char *a = argv[*i];
  if (strncmp(a, "--block=", 8) == 0) {
    *block = a + 8;
    return 1;
  }
  if (strcmp(a, "--block") != 0) return 0;
  if (*i + 1 >= argc) {
    fprintf(stderr, "fclc: error: --block needs a FUNCTION_BLOCK name\n");
    return -1;
  }
  *block = argv[++*i];
  return 1;
}

int fclc_cmd_info(int argc, char **argv) {
  const char *block = NULL, *path = NULL;
  bool rules = false;
  for (int i = 1; i < argc; i++) {
    int r = fclc_opt_model(argc, argv, &i, &block);
    if (r < 0) return 2;
    if (r) continue;
    if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      printf("usage: fclc info [--block NAME] [--dialect iec|jfuzzylogic|fuzzylite] [--rules] MODEL.fcl\n"
             "Prints each FUNCTION_BLOCK (or only NAME): variables with their ranges and\n"
             "terms in canonical form, whether each input's terms are a strong partition\n"
             "(where they overlap or leave a gap), rule blocks with their operators (and,\n"
             "with --rules, every rule), rules with the same premise (conflicts, duplicates),\n"
             "the rule count, and each rule block's coverage: the regions of its inputs\n"
             "where no rule fires, exact over the cells between the terms' breakpoints\n"
             "where the shapes and operators allow it, else sampled on a grid, merged into\n"
             "boxes named by the terms nonzero there (or, in a gap, the terms bounding it).\n"
             "  --block NAME    only the FUNCTION_BLOCK NAME (default: every one)\n"
             "  --dialect D     iec (default), jfuzzylogic or fuzzylite: read the file as\n"
             "                  that tool does where they differ\n"
             "  --rules         also print every rule\n"
             "  -h, --help      print this help\n"
             "MODEL - reads standard input.  Errors go to stderr (warnings are left to\n"
             "fclc check).  Exit status 0, 1 when the model has an error, 2 for a bad\n"
             "command line.\n");
      return 0;
    }
    if (strcmp(argv[i], "--rules") == 0) {
      rules = true;
      continue;
    }
    if ((argv[i][0] == '-' && argv[i][1]) || path) {
      fprintf(stderr, "fclc: error: unexpected argument '%s' for info\n", argv[i]);
      return 2;
    }
    path = argv[i];
  }
  if (!path) {
    fprintf(stderr, "usage: fclc info [--block NAME] [--dialect D] [--rules] MODEL.fcl\n");
    return 2;
  }
  fclc_diag_reset(DIAG_ERRORS_ONLY);
  const fz_model *const *ms;
  int n;
  const fz_model *one;
  if (block) {
    one = fclc_load(path, block);
    ms = &one;
    n = one ? 1 : -1;
  } else {
    n = fclc_load_all(path, &ms);
  }
  if (n < 0) {
    fclc_release();
    return 1;
  }
  for (int i = 0; i < n; i++) {
    if (i) printf("\n");
    print_model(ms[i], rules);
  }
  fclc_release();
  if (fflush(stdout) != 0 || ferror(stdout)) {
    fprintf(stderr, "fclc: error: cannot write the output\n");
    return 1;
  }
  return 0;
}
