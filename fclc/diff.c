/* diff.c: `fclc diff A.fcl B.fcl`, what changed between two models.
 *
 * Structure: variables, ranges and methods; terms matched by name whose
 * shape or points moved (old -> new); rule blocks and their operators;
 * rules matched by number within a block whose premise, conclusion or
 * weight changed, and rules added or removed.  Lines start with '~'
 * (changed), '-' (only in A) or '+' (only in B).
 *
 * Behaviour, for every output both models have: the largest |B - A|, where
 * it occurs, and the share of the input space where |B - A| > --tol.  The
 * input space is cut at the union of both models' breakpoints on each input,
 * and then into elementary pieces: on every axis each cut point on its own,
 * and each open interval between two cuts.  A piece of the input space is a
 * product of such pieces (a cell, or one of its faces, edges or vertices);
 * on it every piecewise-linear membership of both models is one linear
 * function.  For each piece:
 *   - exact: when both models fire the same rules there, with the same
 *     operators, weights and hedges, the same memberships on the piece (the
 *     same linear function, or for smooth shapes the same shape and
 *     parameters) and the same consequent terms, and the output's METHOD,
 *     ACCU, RANGE and DEFAULT agree, the two outputs are the same function
 *     on the piece: delta is exactly 0 there, nothing is sampled;
 *   - sampled: otherwise the piece is evaluated by both models (the exact
 *     reference evaluator) at --subdiv S points per open interval on each
 *     axis (S^d points in a cell, fewer on its faces; the cut points are
 *     pieces of their own, so every vertex of the partition is evaluated
 *     where it may differ).  Inside a cell a Mamdani COG output is not
 *     linear (min/max kinks on diagonals, a ratio of integrals), so the max
 *     there is the max over those points, not a bound.
 * Only rules that can fire on the piece are evaluated (a conjunction with a
 * membership that is zero on the whole piece cannot, nor a disjunction of
 * such terms), which gives the same
 * numbers as the whole model, many times faster.  The share above --tol is
 * exact on the unchanged pieces and estimated from the samples on the
 * others (each sample stands for 1/S^d of its cell's volume).
 *
 * Exit status as diff(1): 0 no difference (structure, and behaviour within
 * --tol), 1 different, 2 trouble.  --behaviour and --structure restrict both
 * the report and the status to one side.
 */
#define _POSIX_C_SOURCE 200809L /* isatty, fileno */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "emit.h"
#include "fclc.h"
#include "fz_eval.h"

/* Limits: elementary pieces examined, and points evaluated (per model). */
enum { MAX_PIECES = 4000000, MAX_POINTS = 4000000 };

typedef struct {
  Arena *ar;
  const fz_model *a, *b;
  const char *pa, *pb;
  unsigned changes;       /* structural differences printed            */
  bool multi_block;
} Diff;

static const char usage_text[] =
  "usage: fclc diff A.fcl B.fcl [--tol T] [--subdiv S] [--behaviour | --structure] [--sample-all]\n"
  "                 [--block NAME] [--dialect D]\n";

static void help(void) {
  fputs(usage_text, stdout);
  fputs("\nWhat changed from model A to model B.\n"
        "Structure: terms whose shape or points moved (old -> new), rules whose premise,\n"
        "conclusion or weight changed, rules added or removed (matched by rule number),\n"
        "operators, methods, ranges and defaults.  '~' changed, '-' only in A, '+' only in B.\n"
        "Behaviour, per output: max |B - A| and where, and the share of the input space\n"
        "where |B - A| > T.  The input space is cut at the union of both models' term\n"
        "breakpoints; a cell (or face, edge, vertex) where both fire the same rules with\n"
        "the same memberships and consequents is unchanged exactly; the others are\n"
        "evaluated at S points per interval on each axis.\n"
        "  --tol T        tolerance for 'changed' (default 1e-9)\n"
        "  --subdiv S     samples per open interval and axis (default 4; 1 to 64)\n"
        "  --behaviour    only the behaviour (report and exit status)\n"
        "  --structure    only the structure\n"
        "  --sample-all   sample every piece, also those proven unchanged (a check of\n"
        "                 the proof; slower)\n"
        "  --block NAME   the FUNCTION_BLOCK to compare (in both files)\n"
        "  --dialect D    read the model files as that tool does: iec (default),\n"
        "                 jfuzzylogic or fuzzylite\n"
        "Exit status: 0 same, 1 different, 2 error.\n",
        stdout);
}

/* ---------------------------------------------------------------- text */

static void num(char *b, size_t n, double v) {
  if (v != v) snprintf(b, n, "nan");
  else emit_num(b, n, v);
}

/* A term in canonical form: its points, or its shape and parameters. */
static char *term_text(Diff *d, const fz_model *m, unsigned t) {
  const fz_term *tm = &m->terms[t];
  size_t cap = 32 + 28u * tm->nparams, k = 0;
  char *s = fclc_arena_alloc(d->ar, cap);
  bool pairs = tm->shape == FZ_SHAPE_POINTS || tm->shape == FZ_SHAPE_SINGLETONS;
  if (!pairs) k += (size_t)snprintf(s, cap, "%s", fclc_shape_name(tm->shape));
  if (tm->shape == FZ_SHAPE_SINGLETONS) k += (size_t)snprintf(s, cap, "SINGLETONS");
  for (unsigned i = 0; i < tm->nparams; i++) {
    char b[64];
    unsigned q = tm->first_param + i;
    if (m->param_var && m->param_var[q] >= 0) snprintf(b, sizeof b, "%s", m->vars[m->param_var[q]].name);
    else num(b, sizeof b, m->params[q]);
    const char *fmt = !pairs ? " %s" : i % 2 == 0 ? (k ? " (%s," : "(%s,") : " %s)";
    k += (size_t)snprintf(s + k, cap - k, fmt, b);
  }
  return s;
}

/* A premise back in infix form, from the postfix code. */
static char *premise_text(Diff *d, const fz_model *m, const fz_rule *r) {
  char **st = fclc_arena_alloc(d->ar, sizeof *st * (r->ncode + 1));
  int *prec = fclc_arena_alloc(d->ar, sizeof *prec * (r->ncode + 1));
  unsigned sp = 0;
  for (uint32_t i = 0; i < r->ncode; i++) {
    const fz_code *c = &m->code[r->first_code + i];
    if (c->op == FZ_OP_TERM) {
      size_t cap = strlen(m->vars[c->var].name) + strlen(m->terms[c->term].name) + 16 + 12u * c->nhedges, k;
      char *s = fclc_arena_alloc(d->ar, cap);
      k = (size_t)snprintf(s, cap, "%s IS", m->vars[c->var].name);
      for (int h = c->nhedges - 1; h >= 0; h--) k += (size_t)snprintf(s + k, cap - k, " %s", fclc_hedge_name(c->hedges[h]));
      if (!(c->nhedges == 1 && c->hedges[0] == FZ_HEDGE_ANY)) snprintf(s + k, cap - k, " %s", m->terms[c->term].name);
      st[sp] = s;
      prec[sp++] = 3;
    } else if (c->op == FZ_OP_NOT && sp >= 1) {
      size_t cap = strlen(st[sp - 1]) + 8;
      char *s = fclc_arena_alloc(d->ar, cap);
      snprintf(s, cap, prec[sp - 1] < 3 ? "NOT (%s)" : "NOT %s", st[sp - 1]);
      st[sp - 1] = s;
      prec[sp - 1] = 3;
    } else if (sp >= 2) {
      int p = c->op == FZ_OP_AND ? 2 : 1;
      const char *l = st[sp - 2], *rr = st[sp - 1];
      bool pl = prec[sp - 2] < p, pr = prec[sp - 1] <= p;
      size_t cap = strlen(l) + strlen(rr) + 12;
      char *s = fclc_arena_alloc(d->ar, cap);
      snprintf(s, cap, "%s%s%s %s %s%s%s", pl ? "(" : "", l, pl ? ")" : "", p == 2 ? "AND" : "OR", pr ? "(" : "", rr,
               pr ? ")" : "");
      sp--;
      st[sp - 1] = s;
      prec[sp - 1] = p;
    }
  }
  return sp == 1 ? st[0] : (char *)"?";
}

static char *concl_text(Diff *d, const fz_model *m, const fz_rule *r) {
  size_t cap = 32, k = 0;
  for (unsigned i = 0; i < r->nconcl; i++) {
    const fz_concl *c = &m->concls[r->first_concl + i];
    cap += strlen(m->vars[c->var].name) + strlen(m->terms[c->term].name) + 8 + 12u * c->nhedges;
  }
  char *s = fclc_arena_alloc(d->ar, cap);
  for (unsigned i = 0; i < r->nconcl; i++) {
    const fz_concl *c = &m->concls[r->first_concl + i];
    k += (size_t)snprintf(s + k, cap - k, "%s%s IS", i ? ", " : "", m->vars[c->var].name);
    for (int h = c->nhedges - 1; h >= 0; h--) k += (size_t)snprintf(s + k, cap - k, " %s", fclc_hedge_name(c->hedges[h]));
    k += (size_t)snprintf(s + k, cap - k, " %s", m->terms[c->term].name);
  }
  return s;
}

static void rule_name(const Diff *d, const fz_model *m, const fz_rule *r, char *b, size_t n) {
  const char *bn = m->blocks[r->block].name;
  if (d->multi_block) snprintf(b, n, "rule %u of RULEBLOCK %s", (unsigned)r->number, bn[0] ? bn : "(unnamed)");
  else snprintf(b, n, "rule %u", (unsigned)r->number);
}

static void rule_line(Diff *d, char mark, const fz_model *m, const fz_rule *r) {
  char name[300], w[64] = "";
  rule_name(d, m, r, name, sizeof name);
  if (r->weight != 1) {
    char b[40];
    num(b, sizeof b, r->weight);
    snprintf(w, sizeof w, " WITH %s", b);
  }
  printf("%c %s: IF %s THEN %s%s\n", mark, name, premise_text(d, m, r), concl_text(d, m, r), w);
  d->changes++;
}

/* ---------------------------------------------------------------- structure */

/* Two point lists are the same function when they agree at every x either
 * has, at two points inside each interval between those (each piece is a
 * line) and beyond both ends: (0,1) (2,1) and (0,0) (0,1) (2,1) are one
 * shape (the value at a step is the larger side). */
static bool same_points(Diff *d, const fz_model *a, unsigned ta, const fz_model *b, unsigned tb) {
  DVec v = {0};
  grid_breaks(d->ar, a, a->terms[ta].var, -HUGE_VAL, HUGE_VAL, &v);
  grid_breaks(d->ar, b, b->terms[tb].var, -HUGE_VAL, HUGE_VAL, &v);
  grid_sort_unique(v.v, &v.n);
  /* with RANGEs (inputs are clamped to them, output terms clipped) only
   * what lies inside them counts */
  const fz_var *va = &a->vars[a->terms[ta].var], *vb = &b->vars[b->terms[tb].var];
  bool ranged = va->has_range && vb->has_range;
  double lo = va->min < vb->min ? va->min : vb->min, hi = va->max > vb->max ? va->max : vb->max;
  for (size_t i = 0; i < v.n; i++) {
    double x[4] = {v.v[i], 0, 0, 0};
    unsigned nx = 1;
    if (i + 1 < v.n) {
      x[nx++] = v.v[i] + (v.v[i + 1] - v.v[i]) / 3;
      x[nx++] = v.v[i] + 2 * (v.v[i + 1] - v.v[i]) / 3;
    }
    if (i == 0) x[nx++] = v.v[0] - 1;
    if (i + 1 == v.n) x[nx++] = v.v[i] + 1;
    for (unsigned k = 0; k < nx; k++)
      if ((!ranged || (x[k] >= lo && x[k] <= hi)) && fz_membership(a, ta, x[k], NULL) != fz_membership(b, tb, x[k], NULL))
        return false;
  }
  if (ranged) { /* the range ends themselves, when no breakpoint is there */
    const double ends[2] = {lo, hi};
    for (int k = 0; k < 2; k++)
      if (fz_membership(a, ta, ends[k], NULL) != fz_membership(b, tb, ends[k], NULL)) return false;
  }
  return true;
}

static bool same_term(Diff *d, const fz_model *a, unsigned ta, const fz_model *b, unsigned tb) {
  const fz_term *x = &a->terms[ta], *y = &b->terms[tb];
  if (x->shape == FZ_SHAPE_POINTS && y->shape == FZ_SHAPE_POINTS && !a->param_var && !b->param_var)
    return same_points(d, a, ta, b, tb);
  if (x->shape != y->shape || x->nparams != y->nparams) return false;
  for (unsigned i = 0; i < x->nparams; i++) {
    int va = a->param_var ? a->param_var[x->first_param + i] : -1;
    int vb = b->param_var ? b->param_var[y->first_param + i] : -1;
    if ((va >= 0) != (vb >= 0)) return false;
    if (va >= 0 ? strcmp(a->vars[va].name, b->vars[vb].name) != 0
                : memcmp(&a->params[x->first_param + i], &b->params[y->first_param + i], sizeof(double)) != 0)
      return false;
  }
  return true;
}

static int find_term(const fz_model *m, const fz_var *v, const char *name) {
  for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++)
    if (strcmp(m->terms[t].name, name) == 0) return (int)t;
  return -1;
}

static const char *kind_name(unsigned k) { return k == FZ_VAR_INPUT ? "input" : k == FZ_VAR_OUTPUT ? "output" : "VAR"; }

static void default_text(const fz_var *v, char *b, size_t n) {
  char x[40];
  num(x, sizeof x, v->default_value);
  if (v->default_kind == FZ_DEFAULT_NAN) snprintf(b, n, "nan");
  else if (v->default_kind == FZ_DEFAULT_NC) snprintf(b, n, v->default_value == v->default_value ? "%s | NC" : "NC", x);
  else snprintf(b, n, "%s", x);
}

static void range_text(const fz_var *v, char *b, size_t n) {
  char lo[40], hi[40];
  num(lo, sizeof lo, v->min);
  num(hi, sizeof hi, v->max);
  snprintf(b, n, "%s(%s .. %s)", v->has_range ? "" : "no RANGE, from the terms ", lo, hi);
}

static void var_diff(Diff *d, const fz_var *x, const fz_var *y) {
  const fz_model *a = d->a, *b = d->b;
  char s1[200], s2[200];
  if (x->kind != y->kind) {
    printf("~ %s: %s -> %s\n", x->name, kind_name(x->kind), kind_name(y->kind));
    d->changes++;
  }
  range_text(x, s1, sizeof s1);
  range_text(y, s2, sizeof s2);
  if (strcmp(s1, s2) != 0) {
    printf("~ %s %s: RANGE %s -> %s\n", kind_name(x->kind), x->name, s1, s2);
    d->changes++;
  }
  if (x->kind != FZ_VAR_INPUT && y->kind != FZ_VAR_INPUT) {
    if (x->method != y->method) {
      printf("~ %s %s: METHOD %s -> %s\n", kind_name(x->kind), x->name, fclc_method_name(x->method),
             fclc_method_name(y->method));
      d->changes++;
    }
    if (x->accu != y->accu) {
      printf("~ %s %s: ACCU %s -> %s\n", kind_name(x->kind), x->name, fclc_snorm_name(x->accu),
             fclc_snorm_name(y->accu));
      d->changes++;
    }
    default_text(x, s1, sizeof s1);
    default_text(y, s2, sizeof s2);
    if (strcmp(s1, s2) != 0) {
      printf("~ %s %s: DEFAULT %s -> %s\n", kind_name(x->kind), x->name, s1, s2);
      d->changes++;
    }
  }
  for (unsigned t = x->first_term; t < x->first_term + x->nterms; t++) {
    int u = find_term(b, y, a->terms[t].name);
    if (u < 0) printf("- term %s.%s: %s\n", x->name, a->terms[t].name, term_text(d, a, t));
    else if (!same_term(d, a, t, b, (unsigned)u))
      printf("~ term %s.%s: %s -> %s\n", x->name, a->terms[t].name, term_text(d, a, t), term_text(d, b, (unsigned)u));
    else continue;
    d->changes++;
  }
  for (unsigned t = y->first_term; t < y->first_term + y->nterms; t++)
    if (find_term(a, x, b->terms[t].name) < 0) {
      printf("+ term %s.%s: %s\n", y->name, b->terms[t].name, term_text(d, b, t));
      d->changes++;
    }
}

static bool same_hedges(unsigned n, const uint8_t *h, unsigned m, const uint8_t *g) {
  return n == m && memcmp(h, g, n) == 0;
}

/* Premises compared by variable and term names. */
static bool same_premise(const Diff *d, const fz_rule *x, const fz_rule *y) {
  if (x->ncode != y->ncode) return false;
  for (uint32_t i = 0; i < x->ncode; i++) {
    const fz_code *p = &d->a->code[x->first_code + i], *q = &d->b->code[y->first_code + i];
    if (p->op != q->op) return false;
    if (p->op != FZ_OP_TERM) continue;
    if (!same_hedges(p->nhedges, p->hedges, q->nhedges, q->hedges) ||
        strcmp(d->a->vars[p->var].name, d->b->vars[q->var].name) != 0 ||
        strcmp(d->a->terms[p->term].name, d->b->terms[q->term].name) != 0)
      return false;
  }
  return true;
}

static bool same_concls(const Diff *d, const fz_rule *x, const fz_rule *y) {
  if (x->nconcl != y->nconcl) return false;
  for (unsigned i = 0; i < x->nconcl; i++) {
    const fz_concl *p = &d->a->concls[x->first_concl + i], *q = &d->b->concls[y->first_concl + i];
    if (!same_hedges(p->nhedges, p->hedges, q->nhedges, q->hedges) ||
        strcmp(d->a->vars[p->var].name, d->b->vars[q->var].name) != 0 ||
        strcmp(d->a->terms[p->term].name, d->b->terms[q->term].name) != 0)
      return false;
  }
  return true;
}

static const fz_model *sort_model; /* qsort has no context argument */
static int cmp_rule(const void *p, const void *q) {
  uint32_t i = *(const uint32_t *)p, j = *(const uint32_t *)q;
  uint32_t x = sort_model->rules[i].number, y = sort_model->rules[j].number;
  return x != y ? (x > y) - (x < y) : (i > j) - (i < j);
}

static uint32_t *rules_by_number(Diff *d, const fz_model *m, const fz_block *b) {
  uint32_t *v = fclc_arena_alloc(d->ar, sizeof *v * (b->nrules + 1));
  for (uint32_t i = 0; i < b->nrules; i++) v[i] = b->first_rule + i;
  sort_model = m;
  qsort(v, b->nrules, sizeof *v, cmp_rule);
  return v;
}

static void block_diff(Diff *d, const fz_block *x, const fz_block *y) {
  const fz_model *a = d->a, *b = d->b;
  const char *name = x->name[0] ? x->name : "(unnamed)";
  if (strcmp(x->name, y->name) != 0) {
    printf("~ RULEBLOCK %s: renamed %s\n", name, y->name[0] ? y->name : "(unnamed)");
    d->changes++;
  }
#define OPDIFF(field, kw, namef)                                                                   \
  if (x->field != y->field) {                                                                      \
    printf("~ RULEBLOCK %s: %s %s -> %s\n", name, kw, namef(x->field), namef(y->field));           \
    d->changes++;                                                                                  \
  }
  OPDIFF(and_op, "AND", fclc_tnorm_name)
  OPDIFF(or_op, "OR", fclc_snorm_name)
  OPDIFF(act, "ACT", fclc_tnorm_name)
#undef OPDIFF
  uint32_t *p = rules_by_number(d, a, x), *q = rules_by_number(d, b, y);
  uint32_t i = 0, j = 0;
  while (i < x->nrules || j < y->nrules) {
    const fz_rule *r = i < x->nrules ? &a->rules[p[i]] : NULL, *s = j < y->nrules ? &b->rules[q[j]] : NULL;
    if (r && (!s || r->number < s->number)) {
      rule_line(d, '-', a, r);
      i++;
    } else if (s && (!r || s->number < r->number)) {
      rule_line(d, '+', b, s);
      j++;
    } else {
      char rn[300];
      rule_name(d, a, r, rn, sizeof rn);
      if (!same_premise(d, r, s)) {
        printf("~ %s: IF %s -> IF %s\n", rn, premise_text(d, a, r), premise_text(d, b, s));
        d->changes++;
      }
      if (!same_concls(d, r, s)) {
        printf("~ %s: THEN %s -> THEN %s\n", rn, concl_text(d, a, r), concl_text(d, b, s));
        d->changes++;
      }
      if (memcmp(&r->weight, &s->weight, sizeof r->weight) != 0) {
        char w1[40], w2[40];
        num(w1, sizeof w1, r->weight);
        num(w2, sizeof w2, s->weight);
        printf("~ %s: WITH %s -> WITH %s\n", rn, w1, w2);
        d->changes++;
      }
      i++;
      j++;
    }
  }
}

static void structure(Diff *d) {
  const fz_model *a = d->a, *b = d->b;
  if (strcmp(a->name, b->name) != 0) {
    printf("~ FUNCTION_BLOCK %s: renamed %s\n", a->name, b->name);
    d->changes++;
  }
  if (memcmp(&a->min_degree, &b->min_degree, sizeof a->min_degree) != 0) {
    printf("~ FUNCTION_BLOCK %s: firing threshold %.9g -> %.9g\n", a->name, a->min_degree,
           b->min_degree);
    d->changes++;
  }
  for (unsigned v = 0; v < a->nvars; v++) {
    int w = grid_find_var(b, a->vars[v].name, -1);
    if (w < 0) {
      printf("- %s %s\n", kind_name(a->vars[v].kind), a->vars[v].name);
      d->changes++;
    } else {
      var_diff(d, &a->vars[v], &b->vars[w]);
    }
  }
  for (unsigned v = 0; v < b->nvars; v++)
    if (grid_find_var(a, b->vars[v].name, -1) < 0) {
      printf("+ %s %s\n", kind_name(b->vars[v].kind), b->vars[v].name);
      d->changes++;
    }
  /* rule blocks: by name, then the unmatched ones in order */
  bool *used = fclc_arena_alloc(d->ar, b->nblocks + 1u);
  int *pair = fclc_arena_alloc(d->ar, sizeof *pair * (a->nblocks + 1u));
  for (unsigned i = 0; i < a->nblocks; i++) {
    pair[i] = -1;
    for (unsigned j = 0; j < b->nblocks && pair[i] < 0; j++)
      if (!used[j] && strcmp(a->blocks[i].name, b->blocks[j].name) == 0) {
        pair[i] = (int)j;
        used[j] = true;
      }
  }
  for (unsigned i = 0, j = 0; i < a->nblocks; i++) {
    if (pair[i] >= 0) continue;
    while (j < b->nblocks && used[j]) j++;
    if (j < b->nblocks) {
      pair[i] = (int)j;
      used[j] = true;
    }
  }
  for (unsigned i = 0; i < a->nblocks; i++) {
    if (pair[i] >= 0) {
      block_diff(d, &a->blocks[i], &b->blocks[pair[i]]);
      continue;
    }
    printf("- RULEBLOCK %s\n", a->blocks[i].name[0] ? a->blocks[i].name : "(unnamed)");
    d->changes++;
    for (uint32_t r = a->blocks[i].first_rule; r < a->blocks[i].first_rule + a->blocks[i].nrules; r++)
      rule_line(d, '-', a, &a->rules[r]);
  }
  for (unsigned j = 0; j < b->nblocks; j++) {
    if (used[j]) continue;
    printf("+ RULEBLOCK %s\n", b->blocks[j].name[0] ? b->blocks[j].name : "(unnamed)");
    d->changes++;
    for (uint32_t r = b->blocks[j].first_rule; r < b->blocks[j].first_rule + b->blocks[j].nrules; r++)
      rule_line(d, '+', b, &b->rules[r]);
  }
}

/* ---------------------------------------------------------------- behaviour */

/* A membership restricted to one elementary piece of its input: either
 * linear there (the values at two interior points, or at the point) or
 * the whole function (a smooth shape inside the range: compared by shape
 * and parameters). */
typedef struct {
  double v1, v2;
  bool whole;
  bool active; /* not zero on the whole piece */
} Key;

typedef struct {
  const fz_model *m;
  const unsigned *pos;  /* this model's input position of each of A's inputs */
  const unsigned *apos; /* A's input position of each of this model's inputs */
  Key **key;            /* key[k][piece * nterms_k + term within input]  (k: A's order) */
  uint32_t *fire;       /* scratch: rules that may fire on the piece     */
  uint32_t nfire;
  fz_rule *rules;       /* the sub-model of those rules                  */
  fz_block *blocks;
  fz_model sub;
  void *ws;
  size_t wsn;
  double *in, *out;
  bool conj_only_ok;    /* activity is known (no parameter names an input) */
  bool *stack;          /* may_fire's                                    */
} Side;

typedef struct {
  unsigned nc;          /* cuts */
  double *c;
  double lo, hi;
} Axis;

typedef struct {
  int bo;               /* B's output position, -1 when B has none of that name */
  bool comparable;      /* METHOD, ACCU, RANGE, DEFAULT agree: may be certified */
  double maxd, at_a, at_b;
  double *where;        /* A-order inputs of the max */
  bool found;
  double up, down;      /* the largest B - A above 0 and below 0 */
  double *where_up, *where_down;
  double vol_changed, vol_exact, vol_sampled;
  uint64_t changed_points;
} OutStat;

static bool linear_shape(unsigned s) {
  return s == FZ_SHAPE_POINTS || s == FZ_SHAPE_SINGLETON || s == FZ_SHAPE_SINGLETONS;
}

/* Keys of every term of every input on every elementary piece. */
static void make_keys(Diff *d, Side *s, const Axis *ax) {
  const fz_model *m = s->m, *a = d->a;
  s->key = fclc_arena_alloc(d->ar, sizeof *s->key * (a->ninputs + 1u));
  for (unsigned k = 0; k < a->ninputs; k++) {
    const fz_var *v = &m->vars[m->inputs[s->pos[k]]];
    unsigned ne = 2 * ax[k].nc - 1;
    Key *kk = fclc_arena_alloc(d->ar, sizeof *kk * ne * (v->nterms + 1u));
    for (unsigned e = 0; e < ne; e++) {
      double x1, x2, lo = ax[k].c[e / 2], hi = e % 2 ? ax[k].c[e / 2 + 1] : lo;
      if (e % 2) {
        x1 = lo + (hi - lo) / 3;
        x2 = lo + 2 * (hi - lo) / 3;
      } else {
        x1 = x2 = lo;
      }
      /* clamped as fz_eval clamps; a piece outside the range is constant */
      bool outside = v->has_range && (e % 2 ? hi <= v->min || lo >= v->max : lo < v->min || lo > v->max);
      if (v->has_range) {
        x1 = x1 < v->min ? v->min : x1 > v->max ? v->max : x1;
        x2 = x2 < v->min ? v->min : x2 > v->max ? v->max : x2;
      }
      for (unsigned t = 0; t < v->nterms; t++) {
        Key *y = &kk[e * v->nterms + t];
        unsigned gt = v->first_term + t;
        y->v1 = fz_membership(m, gt, x1, NULL);
        y->v2 = fz_membership(m, gt, x2, NULL);
        y->whole = !linear_shape(m->terms[gt].shape) && !outside && e % 2;
        y->active = y->whole || y->v1 != 0 || y->v2 != 0;
      }
    }
    s->key[k] = kk;
  }
}

/* A premise is zero on a piece when its code says so with zero for every
 * term that is zero there: T(0, x) = 0 for every t-norm, S(0, 0) = 0 for
 * every s-norm, and every hedge but `not` and `any` keeps 0 at 0; a NOT,
 * or a term of a non-input, may be anything.  stack: ncode bools. */
static bool may_fire(const Side *s, const unsigned *e, const fz_rule *r, bool *stack);
static const Key *key_of(const Side *s, const unsigned *e, unsigned var, unsigned term) {
  unsigned ka = s->apos[var]; /* inputs come first in vars */
  const fz_var *v = &s->m->vars[var];
  return &s->key[ka][e[ka] * v->nterms + (term - v->first_term)];
}

static bool may_fire(const Side *s, const unsigned *e, const fz_rule *r, bool *stack) {
  const fz_model *m = s->m;
  unsigned sp = 0;
  for (uint32_t k = 0; k < r->ncode; k++) {
    const fz_code *op = &m->code[r->first_code + k];
    if (op->op == FZ_OP_TERM) {
      bool nz = m->vars[op->var].kind != FZ_VAR_INPUT || key_of(s, e, op->var, op->term)->active;
      for (unsigned h = 0; h < op->nhedges; h++) nz |= op->hedges[h] == FZ_HEDGE_NOT || op->hedges[h] == FZ_HEDGE_ANY;
      stack[sp++] = nz;
    } else if (op->op == FZ_OP_NOT && sp >= 1) {
      stack[sp - 1] = true;
    } else if (sp >= 2) {
      sp--;
      stack[sp - 1] = op->op == FZ_OP_AND ? stack[sp - 1] && stack[sp] : stack[sp - 1] || stack[sp];
    } else {
      return true; /* malformed: evaluate it */
    }
  }
  return sp != 1 || stack[0];
}

/* The rules that may fire on piece e, and the sub-model of them. */
static void select_rules(Side *s, const unsigned *e) {
  const fz_model *m = s->m;
  s->nfire = 0;
  for (uint32_t r = 0; r < m->nrules; r++) {
    const fz_rule *ru = &m->rules[r];
    if (!(ru->weight > 0)) continue;
    if (!s->conj_only_ok || may_fire(s, e, ru, s->stack)) s->fire[s->nfire++] = r;
  }
  if (!s->conj_only_ok) return; /* the whole model is evaluated */
  unsigned k = 0;
  for (unsigned b = 0; b < m->nblocks; b++) {
    s->blocks[b] = m->blocks[b];
    s->blocks[b].first_rule = k;
    for (uint32_t i = 0; i < s->nfire; i++)
      if (m->rules[s->fire[i]].block == b) s->rules[k++] = m->rules[s->fire[i]];
    s->blocks[b].nrules = k - s->blocks[b].first_rule;
  }
}

static bool same_whole_term(const fz_model *a, unsigned ta, const fz_model *b, unsigned tb) {
  const fz_term *x = &a->terms[ta], *y = &b->terms[tb];
  return x->shape == y->shape && x->nparams == y->nparams &&
         memcmp(&a->params[x->first_param], &b->params[y->first_param], sizeof(double) * x->nparams) == 0;
}

static bool same_key(const Key *x, const Key *y, const fz_model *a, unsigned ta, const fz_model *b, unsigned tb) {
  if (x->whole != y->whole) return false;
  if (x->whole) return same_whole_term(a, ta, b, tb);
  return x->v1 == y->v1 && x->v2 == y->v2;
}

/* One activation of output o on piece e: rule r's conclusion c. */
typedef struct {
  uint32_t r, c;
  uint64_t h;
} Act;

static uint64_t mix(uint64_t h, uint64_t v) {
  h ^= v + 0x9e3779b97f4a7c15u + (h << 6) + (h >> 2);
  return h;
}

static uint64_t bits(double x) {
  uint64_t u;
  x = x == 0 ? 0 : x; /* -0 as 0 */
  memcpy(&u, &x, sizeof u);
  return u;
}

/* A hash of what the activation depends on, in terms both models share
 * (A's input order, key values, parameters): only an order for sorting. */
static uint64_t act_hash(const Side *s, const unsigned *e, const Act *x) {
  const fz_model *m = s->m;
  const fz_rule *r = &m->rules[x->r];
  const fz_block *b = &m->blocks[r->block];
  uint64_t h = mix(mix(mix(mix(0, b->and_op), b->or_op), b->act), bits(r->weight));
  for (uint32_t i = 0; i < r->ncode; i++) {
    const fz_code *op = &m->code[r->first_code + i];
    h = mix(h, op->op);
    if (op->op != FZ_OP_TERM || m->vars[op->var].kind != FZ_VAR_INPUT) continue;
    const Key *k = key_of(s, e, op->var, op->term);
    h = mix(mix(mix(h, s->apos[op->var]), bits(k->v1)), bits(k->v2));
    for (unsigned j = 0; j < op->nhedges; j++) h = mix(h, op->hedges[j]);
  }
  const fz_concl *c = &m->concls[x->c];
  const fz_term *t = &m->terms[c->term];
  for (unsigned j = 0; j < t->nparams; j++) h = mix(h, bits(m->params[t->first_param + j]));
  for (unsigned j = 0; j < c->nhedges; j++) h = mix(h, c->hedges[j]);
  return h;
}

static bool same_act(const Side *sa, const Side *sb, const unsigned *e, const Act *x, const Act *y) {
  const fz_model *a = sa->m, *b = sb->m;
  const fz_rule *r = &a->rules[x->r], *q = &b->rules[y->r];
  const fz_block *ba = &a->blocks[r->block], *bb = &b->blocks[q->block];
  if (ba->and_op != bb->and_op || ba->or_op != bb->or_op || ba->act != bb->act) return false;
  if (memcmp(&r->weight, &q->weight, sizeof r->weight) != 0 || r->ncode != q->ncode) return false;
  for (uint32_t i = 0; i < r->ncode; i++) {
    const fz_code *o = &a->code[r->first_code + i], *p = &b->code[q->first_code + i];
    if (o->op != p->op) return false;
    if (o->op != FZ_OP_TERM) continue;
    if (a->vars[o->var].kind != FZ_VAR_INPUT || b->vars[p->var].kind != FZ_VAR_INPUT) return false;
    if (sa->apos[o->var] != sb->apos[p->var] || !same_hedges(o->nhedges, o->hedges, p->nhedges, p->hedges)) return false;
    if (!same_key(key_of(sa, e, o->var, o->term), key_of(sb, e, p->var, p->term), a, o->term, b, p->term)) return false;
  }
  const fz_concl *c = &a->concls[x->c], *k = &b->concls[y->c];
  return same_hedges(c->nhedges, c->hedges, k->nhedges, k->hedges) && same_whole_term(a, c->term, b, k->term);
}

static int cmp_act(const void *p, const void *q) {
  const Act *x = p, *y = q;
  if (x->h != y->h) return x->h < y->h ? -1 : 1;
  return (x->r > y->r) - (x->r < y->r);
}

/* The activations of output var on piece e, in firing order; under ACCU
 * MAX sorted and with repeats dropped (max is exact in any order). */
static unsigned acts_of(const Side *s, const unsigned *e, unsigned var, Act *out) {
  unsigned n = 0;
  for (uint32_t i = 0; i < s->nfire; i++) {
    const fz_rule *r = &s->m->rules[s->fire[i]];
    for (unsigned c = 0; c < r->nconcl; c++)
      if (s->m->concls[r->first_concl + c].var == var) {
        out[n].r = s->fire[i];
        out[n].c = r->first_concl + c;
        out[n].h = act_hash(s, e, &out[n]);
        n++;
      }
  }
  if (s->m->vars[var].accu != FZ_SNORM_MAX || n < 2) return n;
  qsort(out, n, sizeof *out, cmp_act);
  unsigned k = 1;
  for (unsigned i = 1; i < n; i++) {
    bool dup = false;
    for (unsigned j = k; j-- > 0 && out[j].h == out[i].h && !dup;) dup = same_act(s, s, e, &out[j], &out[i]);
    if (!dup) out[k++] = out[i];
  }
  return k;
}

static bool same_output_setup(const fz_var *x, const fz_var *y) {
  return x->method == y->method && x->accu == y->accu && memcmp(&x->min, &y->min, sizeof x->min) == 0 &&
         memcmp(&x->max, &y->max, sizeof x->max) == 0 && x->default_kind == y->default_kind &&
         (memcmp(&x->default_value, &y->default_value, sizeof x->default_value) == 0 ||
          (x->default_value != x->default_value && y->default_value != y->default_value));
}

static void fmt_point(const fz_model *a, const double *x, char *b, size_t n) {
  size_t k = 0;
  b[0] = '\0';
  for (unsigned i = 0; i < a->ninputs && k + 40 < n; i++)
    k += (size_t)snprintf(b + k, n - k, "%s%s = %.9g", i ? ", " : "", a->vars[a->inputs[i]].name, x[i]);
}

static bool setup_side(Diff *d, Side *s, const fz_model *m, const unsigned *pos) {
  s->m = m;
  s->pos = pos;
  unsigned *apos = fclc_arena_alloc(d->ar, sizeof *apos * (m->nvars + 1u));
  for (unsigned k = 0; k < d->a->ninputs; k++) apos[m->inputs[pos[k]]] = k;
  s->apos = apos;
  s->fire = fclc_arena_alloc(d->ar, sizeof *s->fire * (m->nrules + 1u));
  s->rules = fclc_arena_alloc(d->ar, sizeof *s->rules * (m->nrules + 1u));
  s->blocks = fclc_arena_alloc(d->ar, sizeof *s->blocks * (m->nblocks + 1u));
  uint32_t maxcode = 1;
  for (uint32_t r = 0; r < m->nrules; r++)
    if (m->rules[r].ncode > maxcode) maxcode = m->rules[r].ncode;
  s->stack = fclc_arena_alloc(d->ar, maxcode);
  s->conj_only_ok = !m->param_var;
  s->sub = *m;
  s->sub.rules = s->rules;
  s->sub.blocks = s->blocks;
  s->wsn = fz_workspace_size(m);
  s->ws = fclc_arena_alloc(d->ar, s->wsn);
  s->in = fclc_arena_alloc(d->ar, sizeof *s->in * (m->ninputs + 1u));
  s->out = fclc_arena_alloc(d->ar, sizeof *s->out * (m->noutputs + 1u));
  return true;
}

static bool eval_side(Side *s, const double *in_a) {
  for (unsigned k = 0; k < s->m->ninputs; k++) s->in[k] = 0;
  for (unsigned k = 0; k < s->m->ninputs; k++) s->in[s->pos[k]] = in_a[k];
  for (unsigned k = 0; k < s->m->noutputs; k++) s->out[k] = (double)NAN;
  if (s->conj_only_ok) {
    s->sub.nrules = 0;
    for (unsigned b = 0; b < s->m->nblocks; b++) s->sub.nrules += s->blocks[b].nrules;
    return fz_eval(&s->sub, NULL, s->in, s->out, s->ws, s->wsn) == 0;
  }
  return fz_eval(s->m, NULL, s->in, s->out, s->ws, s->wsn) == 0;
}

/* Returns -1 when the behaviour cannot be compared, else whether some
 * output differs by more than tol. */
static int behaviour(Diff *d, double tol, unsigned subdiv, bool sample_all) {
  const fz_model *a = d->a, *b = d->b;
  unsigned n = a->ninputs;
  unsigned *b_of_a = fclc_arena_alloc(d->ar, sizeof *b_of_a * (n + 1u)), *ident = fclc_arena_alloc(d->ar, sizeof *ident * (n + 1u));
  const char *why;
  printf("@@ behaviour\n");
  if (!grid_same_inputs(a, b, b_of_a, &why)) {
    printf("  not compared: the models do not have the same inputs (%s)\n", why);
    return 1;
  }
  for (unsigned k = 0; k < n; k++) ident[k] = k;
  Axis *ax = fclc_arena_alloc(d->ar, sizeof *ax * (n + 1u));
  double pieces = 1, points = 1;
  for (unsigned k = 0; k < n; k++) {
    const fz_var *x = &a->vars[a->inputs[k]], *y = &b->vars[b->inputs[b_of_a[k]]];
    double lo = x->min < y->min ? x->min : y->min, hi = x->max > y->max ? x->max : y->max;
    if (!isfinite(lo) || !isfinite(hi)) {
      fclc_diag_fatal("cannot compare the behaviour: input '%s' has no finite range (no RANGE and no terms)", x->name);
      return -1;
    }
    DVec v = {0};
    VEC_PUSH(d->ar, &v, lo);
    VEC_PUSH(d->ar, &v, hi);
    const double ends[4] = {x->min, x->max, y->min, y->max};
    for (int i = 0; i < 4; i++)
      if (ends[i] > lo && ends[i] < hi) VEC_PUSH(d->ar, &v, ends[i]);
    grid_breaks(d->ar, a, a->inputs[k], lo, hi, &v);
    grid_breaks(d->ar, b, b->inputs[b_of_a[k]], lo, hi, &v);
    grid_sort_unique(v.v, &v.n);
    ax[k].nc = (unsigned)v.n;
    ax[k].c = v.v;
    ax[k].lo = lo;
    ax[k].hi = hi;
    pieces *= 2.0 * (double)v.n - 1;
    points *= (double)v.n + (double)(v.n - 1) * subdiv;
  }
  while (points > MAX_POINTS && subdiv > 1) {
    subdiv /= 2;
    points = 1;
    for (unsigned k = 0; k < n; k++) points *= ax[k].nc + (double)(ax[k].nc - 1) * subdiv;
  }
  /* too fine a partition: a regular grid instead, every point sampled */
  unsigned grid = 0;
  if (pieces > MAX_PIECES || points > MAX_POINTS) {
    subdiv = 1;
    grid = 2;
    while (pow(2.0 * (grid + 1) - 1, n) <= MAX_POINTS) grid++;
    for (unsigned k = 0; k < n; k++) {
      ax[k].nc = ax[k].hi > ax[k].lo ? grid : 1;
      ax[k].c = fclc_arena_alloc(d->ar, sizeof(double) * grid);
      for (unsigned i = 0; i < ax[k].nc; i++) ax[k].c[i] = ax[k].lo + (ax[k].hi - ax[k].lo) * i / (grid - 1);
      if (ax[k].nc > 1) ax[k].c[grid - 1] = ax[k].hi;
    }
  }
  Side sa = {0}, sb = {0};
  setup_side(d, &sa, a, ident);
  setup_side(d, &sb, b, b_of_a);
  if (grid) sa.conj_only_ok = sb.conj_only_ok = false; /* a grid cell is not a piece: keys mean nothing */
  make_keys(d, &sa, ax);
  make_keys(d, &sb, ax);

  OutStat *os = fclc_arena_alloc(d->ar, sizeof *os * (a->noutputs + 1u));
  unsigned ncmp = 0;
  for (unsigned o = 0; o < a->noutputs; o++) {
    const fz_var *x = &a->vars[a->outputs[o]];
    os[o].bo = -1;
    for (unsigned j = 0; j < b->noutputs; j++)
      if (strcmp(b->vars[b->outputs[j]].name, x->name) == 0) os[o].bo = (int)j;
    if (os[o].bo < 0) continue;
    ncmp++;
    os[o].comparable =
      !sample_all && same_output_setup(x, &b->vars[b->outputs[os[o].bo]]) && sa.conj_only_ok && sb.conj_only_ok &&
      memcmp(&a->min_degree, &b->min_degree, sizeof a->min_degree) == 0;
    os[o].where = fclc_arena_alloc(d->ar, sizeof(double) * (n + 1u));
    os[o].where_up = fclc_arena_alloc(d->ar, sizeof(double) * (n + 1u));
    os[o].where_down = fclc_arena_alloc(d->ar, sizeof(double) * (n + 1u));
  }
  size_t acap = (size_t)(a->nconcls > b->nconcls ? a->nconcls : b->nconcls) + 1;
  Act *la = fclc_arena_alloc(d->ar, sizeof *la * acap), *lb = fclc_arena_alloc(d->ar, sizeof *lb * acap);
  unsigned *e = fclc_arena_alloc(d->ar, sizeof *e * (n + 1u)), *ix = fclc_arena_alloc(d->ar, sizeof *ix * (n + 1u));
  double *x = fclc_arena_alloc(d->ar, sizeof *x * (n + 1u));
  bool *cert = fclc_arena_alloc(d->ar, a->noutputs + 1u);
  uint64_t npieces = 0, ncells = 0, ncells_exact = 0, nevals = 0, total = (uint64_t)pieces;
  bool tty = isatty(fileno(stderr));
  for (unsigned k = 0; k < n; k++) e[k] = 0;
  for (;;) {
    /* this piece: its volume share, and whether every output is certified */
    double vol = 1;
    bool open = true;
    for (unsigned k = 0; k < n; k++) {
      if (ax[k].nc == 1) continue; /* a range of one point counts whole */
      if (e[k] % 2 == 0) {
        open = false;
        vol = 0;
      } else {
        vol *= (ax[k].c[e[k] / 2 + 1] - ax[k].c[e[k] / 2]) / (ax[k].hi - ax[k].lo);
      }
    }
    select_rules(&sa, e);
    select_rules(&sb, e);
    bool all = true;
    for (unsigned o = 0; o < a->noutputs; o++) {
      if (os[o].bo < 0) continue;
      cert[o] = false;
      if (os[o].comparable) {
        unsigned na = acts_of(&sa, e, a->outputs[o], la);
        unsigned nb = acts_of(&sb, e, b->outputs[os[o].bo], lb);
        cert[o] = na == nb;
        for (unsigned i = 0; i < na && cert[o]; i++) cert[o] = same_act(&sa, &sb, e, &la[i], &lb[i]);
      }
      if (cert[o]) os[o].vol_exact += vol;
      else os[o].vol_sampled += vol;
      all = all && cert[o];
    }
    npieces++;
    if (open) ncells++;
    if (open && all) ncells_exact++;
    if (!all) {
      /* sample: subdiv points per open axis, the point itself on the others */
      for (unsigned k = 0; k < n; k++) ix[k] = 0;
      unsigned per = 1;
      for (unsigned k = 0; k < n; k++)
        if (e[k] % 2) per *= subdiv;
      double w = open || vol > 0 ? vol / per : 0;
      for (;;) {
        for (unsigned k = 0; k < n; k++) {
          double lo = ax[k].c[e[k] / 2];
          x[k] = e[k] % 2 ? lo + (ax[k].c[e[k] / 2 + 1] - lo) * (ix[k] + 1) / (subdiv + 1) : lo;
        }
        if (!eval_side(&sa, x) || !eval_side(&sb, x)) {
          fclc_diag_fatal("internal error: evaluator workspace too small");
          return -1;
        }
        nevals++;
        for (unsigned o = 0; o < a->noutputs; o++) {
          if (os[o].bo < 0 || cert[o]) continue;
          double va = sa.out[o], vb = sb.out[os[o].bo];
          double dd = va != va && vb != vb ? 0 : va != va || vb != vb ? (double)INFINITY : fabs(vb - va);
          if (dd > tol) {
            os[o].vol_changed += w;
            os[o].changed_points++;
          }
          double sd = vb - va; /* signed, where both are numbers */
          if (sd == sd && sd > os[o].up) {
            os[o].up = sd;
            memcpy(os[o].where_up, x, sizeof *x * n);
          }
          if (sd == sd && sd < os[o].down) {
            os[o].down = sd;
            memcpy(os[o].where_down, x, sizeof *x * n);
          }
          if (!os[o].found || dd > os[o].maxd) {
            os[o].found = true;
            os[o].maxd = dd;
            os[o].at_a = va;
            os[o].at_b = vb;
            memcpy(os[o].where, x, sizeof *x * n);
          }
        }
        bool more = false;
        for (unsigned k = n; k-- > 0 && !more;) {
          if (e[k] % 2 == 0) continue;
          if (++ix[k] < subdiv) more = true;
          else ix[k] = 0;
        }
        if (!more) break;
      }
    }
    if (tty && npieces % 4096 == 0)
      fprintf(stderr, "\rfclc diff: %3.0f%% of %llu pieces", 100.0 * (double)npieces / (double)total,
              (unsigned long long)total);
    unsigned k = n;
    while (k > 0 && ++e[k - 1] >= 2 * ax[k - 1].nc - 1) e[--k] = 0;
    if (k == 0) break;
  }
  if (tty) fprintf(stderr, "\r%40s\r", "");

  if (grid) {
    printf("  sampled on a regular grid of %u points per input (the partition has %.3g pieces, too many to walk)\n",
           2 * grid - 1, pieces);
  } else if (n == 0) {
    printf("  no inputs: the outputs are constants\n");
  } else {
    printf("  partition: ");
    for (unsigned k = 0; k < n; k++) printf("%s%s %u cuts", k ? ", " : "", a->vars[a->inputs[k]].name, ax[k].nc);
    printf(" (the union of both models' breakpoints and ranges)\n");
  }
  printf("  %llu cells, %llu unchanged exactly (the same rules fire with the same memberships)\n",
         (unsigned long long)ncells, (unsigned long long)ncells_exact);
  printf("  %llu points evaluated: %u per interval and axis on every cell, face, edge and vertex that may differ\n",
         (unsigned long long)nevals, subdiv);
  if (ncmp == 0) printf("  no output in common\n");
  bool differ = false;
  for (unsigned o = 0; o < a->noutputs; o++) {
    const char *name = a->vars[a->outputs[o]].name;
    if (os[o].bo < 0) {
      printf("  %s: only in the first model\n", name);
      differ = true;
      continue;
    }
    if (!os[o].found || os[o].maxd == 0) {
      printf("  %s: max |delta| 0%s\n", name, os[o].found ? "" : " (unchanged exactly everywhere)");
    } else {
      char where[1024];
      fmt_point(a, os[o].where, where, sizeof where);
      printf("  %s: max |delta| %.3g at %s (%.9g -> %.9g)\n", name, os[o].maxd, where, os[o].at_a, os[o].at_b);
      /* a change can raise an output in one place and lower it in another */
      if (os[o].up > tol && os[o].down < -tol) {
        fmt_point(a, os[o].where_up, where, sizeof where);
        printf("  %s: rises by up to %.3g (at %s)", name, os[o].up, where);
        fmt_point(a, os[o].where_down, where, sizeof where);
        printf(", falls by up to %.3g (at %s)\n", -os[o].down, where);
      } else {
        printf("  %s: %s only\n", name, os[o].up > tol ? "rises" : os[o].down < -tol ? "falls" : "changes within the tolerance");
      }
    }
    printf("  %s: |delta| > %g on %.4g%% of the input space (sampled); unchanged exactly on %.4g%%\n", name, tol,
           100 * os[o].vol_changed, 100 * os[o].vol_exact);
    if (os[o].found && os[o].maxd > tol) differ = true;
  }
  for (unsigned j = 0; j < b->noutputs; j++)
    if (grid_find_var(a, b->vars[b->outputs[j]].name, FZ_VAR_OUTPUT) < 0) {
      printf("  %s: only in the second model\n", b->vars[b->outputs[j]].name);
      differ = true;
    }
  return differ;
}

/* ---------------------------------------------------------------- command */

static int diff_main(int argc, char **argv, Diff *d) {
  const char *paths[2] = {NULL, NULL}, *block = NULL, *v;
  double tol = 1e-9;
  long subdiv = 4;
  bool only_b = false, only_s = false, sample_all = false;
  for (int i = 1; i < argc; i++) {
    int r = fclc_opt_model(argc, argv, &i, &block);
    if (r < 0) return 2;
    if (r) continue;
    bool missing = false;
    char *end;
    const char *a = argv[i];
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      help();
      return 0;
    } else if ((v = grid_opt(argc, argv, &i, "--tol", &missing))) {
      tol = strtod(v, &end);
      if (end == v || *end || !(tol >= 0) || !isfinite(tol)) {
        fclc_diag_fatal("--tol takes a number >= 0, not '%s'", v);
        return 2;
      }
    } else if ((v = grid_opt(argc, argv, &i, "--subdiv", &missing))) {
      subdiv = strtol(v, &end, 10);
      if (end == v || *end || subdiv < 1 || subdiv > 64) {
        fclc_diag_fatal("--subdiv takes a number from 1 to 64, not '%s'", v);
        return 2;
      }
    } else if (strcmp(a, "--behaviour") == 0 || strcmp(a, "--behavior") == 0) {
      only_b = true;
    } else if (strcmp(a, "--structure") == 0) {
      only_s = true;
    } else if (strcmp(a, "--sample-all") == 0) {
      sample_all = true;
    } else if (missing) {
      return 2;
    } else if (a[0] == '-' && a[1]) {
      fclc_diag_fatal("unknown option '%s' for diff%s", a, fclc_did_you_mean(usage_text, a));
      fputs(usage_text, stderr);
      return 2;
    } else if (!paths[0]) {
      paths[0] = a;
    } else if (!paths[1]) {
      paths[1] = a;
    } else {
      fclc_diag_fatal("diff compares two models ('%s' is one too many)", a);
      return 2;
    }
  }
  if (!paths[1]) {
    fputs(usage_text, stderr);
    return 2;
  }
  if (only_b && only_s) {
    fclc_diag_fatal("--behaviour and --structure exclude each other");
    return 2;
  }
  fclc_diag_reset(DIAG_ERRORS_ONLY);
  d->pa = paths[0];
  d->pb = paths[1];
  if (!(d->a = fclc_load(paths[0], block)) || !(d->b = fclc_load(paths[1], block))) return 2;
  d->multi_block = d->a->nblocks > 1 || d->b->nblocks > 1;
  printf("--- %s\n+++ %s\n", paths[0], paths[1]);
  int status = 0;
  if (!only_b) {
    printf("@@ structure\n");
    structure(d);
    if (!d->changes) printf("  no change\n");
    if (d->changes) status = 1;
  }
  if (!only_s) {
    int r = behaviour(d, tol, (unsigned)subdiv, sample_all);
    if (r < 0) return 2;
    if (r > 0) status = 1;
  }
  if (fflush(stdout) != 0 || ferror(stdout)) {
    fclc_diag_fatal("error writing the report");
    return 2;
  }
  return status;
}

int cmd_diff(int argc, char **argv) {
  Diff d;
  memset(&d, 0, sizeof d);
  d.ar = fclc_arena_new();
  int rc = diff_main(argc, argv, &d);
  fclc_arena_free(d.ar);
  fclc_release();
  return rc;
}
