/* info.c: `fclc info`: what the front end understood, from the flat model only.
 *
 * Prints every variable with its range and its terms in canonical form (the
 * dialect's spelling is gone, so the same model written for jFuzzyLogic and
 * for fuzzylite prints the same), every rule block with its operators, the
 * rule count, and coverage (coverage.c): the regions of a block's input
 * space where no rule fires.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fclc.h"

/* ---------------------------------------------------------------- printing */

static void print_term(const fz_model *m, const fz_term *t) {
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

static void print_coverage(const fz_model *m, unsigned b) {
  Coverage c;
  if (fclc_coverage_block(m, b, &c) != 0) {
    printf("    coverage: not computed (%s)\n", c.why ? c.why : "no rules");
    return;
  }
  const char *unit = c.exact ? "cells" : "samples", *unit1 = c.exact ? "cell" : "sample";
  const char *how = c.exact ? "exact, over the cells between term breakpoints" : "sampled on a grid";
  if (c.dead == 0) {
    printf("    coverage: full (%s: %llu %s)\n", how, (unsigned long long)c.cells, c.cells == 1 ? unit1 : unit);
    if (!c.exact) printf("      sampled because of %s\n", c.why);
    return;
  }
  printf("    coverage: no rule fires in %llu of %llu %s, %.4g%% of the input space (%s)\n",
         (unsigned long long)c.dead, (unsigned long long)c.cells, c.cells == 1 ? unit1 : unit, 100 * c.dead_volume,
         how);
  if (!c.exact) printf("      sampled because of %s\n", c.why);
  for (unsigned k = 0; k < c.nboxes; k++) {
    printf("      ");
    for (unsigned i = 0; i < c.ninputs; i++)
      printf("%s%s in [%.9g, %.9g]", i ? ", " : "", m->vars[c.inputs[i]].name, c.lo[k][i], c.hi[k][i]);
    printf("\n");
  }
  if (c.dead > c.nboxes && c.nboxes == 8) printf("      ...\n");
}

static void print_model(const fz_model *m, bool rules) {
  printf("FUNCTION_BLOCK %s\n", m->name[0] ? m->name : "(unnamed)");
  static const char *const heads[] = {"inputs", "outputs", "locals"};
  for (int kind = FZ_VAR_INPUT; kind <= FZ_VAR_LOCAL; kind++) {
    bool head = false;
    for (unsigned i = 0; i < m->nvars; i++) {
      if (m->vars[i].kind != kind) continue;
      if (!head) printf("%s:\n", heads[kind]);
      head = true;
      print_var(m, &m->vars[i]);
    }
  }
  printf("rule blocks:\n");
  for (unsigned b = 0; b < m->nblocks; b++) {
    const fz_block *blk = &m->blocks[b];
    printf("  %s: AND %s, OR %s, ACT %s, %u rule%s\n", blk->name[0] ? blk->name : "(unnamed)",
           fclc_tnorm_name(blk->and_op), fclc_snorm_name(blk->or_op), fclc_tnorm_name(blk->act),
           (unsigned)blk->nrules, blk->nrules == 1 ? "" : "s");
    if (rules)
      for (uint32_t r = blk->first_rule; r < blk->first_rule + blk->nrules; r++) print_rule(m, &m->rules[r]);
    print_coverage(m, b);
  }
  printf("rules: %u\n", (unsigned)m->nrules);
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
    int r = fclc_opt_block(argc, argv, &i, &block);
    if (r < 0) return 2;
    if (r) continue;
    if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      printf("usage: fclc info [--block NAME] [--rules] MODEL.fcl\n"
             "Prints each FUNCTION_BLOCK (or only NAME): variables with their ranges and\n"
             "terms in canonical form, rule blocks with their operators (and, with --rules,\n"
             "every rule), the rule count, and each rule block's coverage: the regions of\n"
             "its inputs where no rule fires, exact over the cells between the terms'\n"
             "breakpoints where the shapes and operators allow it, else sampled on a grid.\n");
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
    fprintf(stderr, "usage: fclc info [--block NAME] [--rules] MODEL.fcl\n");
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
