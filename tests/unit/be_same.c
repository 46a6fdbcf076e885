/* be_same.c: two FCL files hold the same model (the --emit fcl round trip).
 *
 *   be_same A.fcl B.fcl [--block NAME]
 *
 * Loads both with the front end and compares the flat models field by field
 * (names, kinds, ranges, operators, every parameter bit for bit, premise
 * code, conclusions, weights; not the written shape or source lines, which
 * a normal form changes on purpose), then evaluates both with fz_eval on
 * 300 random inputs and 100 made of parameter values and requires equal outputs.
 * Prints the first difference and exits 1.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libfclc.h"
#include "fz_eval.h"

static int bad;

#define SAME(what, a, b)                                                       \
  do {                                                                         \
    if ((a) != (b)) {                                                          \
      printf("differ: %s (%s vs %s)\n", what, #a, #b);                         \
      bad = 1;                                                                 \
      return;                                                                  \
    }                                                                          \
  } while (0)

static int same_double(double a, double b)
{
  return a == b || (a != a && b != b);
}

static void compare(const fz_model *a, const fz_model *b)
{
  char w[160];
  SAME("function block name", strcmp(a->name, b->name), 0);
  SAME("counts", a->nvars, b->nvars);
  SAME("counts", a->nterms, b->nterms);
  SAME("counts", a->nblocks, b->nblocks);
  SAME("counts", a->nparams, b->nparams);
  SAME("counts", a->ncode, b->ncode);
  SAME("counts", a->nconcls, b->nconcls);
  SAME("counts", a->nrules, b->nrules);
  SAME("counts", a->ninputs, b->ninputs);
  SAME("counts", a->noutputs, b->noutputs);
  for (unsigned i = 0; i < a->nvars; i++) {
    const fz_var *x = &a->vars[i], *y = &b->vars[i];
    snprintf(w, sizeof w, "variable %u '%s'", i, x->name);
    SAME(w, strcmp(x->name, y->name), 0);
    SAME(w, x->kind, y->kind);
    SAME(w, x->has_range, y->has_range);
    SAME(w, x->first_term, y->first_term);
    SAME(w, x->nterms, y->nterms);
    SAME(w, same_double(x->min, y->min), 1);
    SAME(w, same_double(x->max, y->max), 1);
    if (x->kind != FZ_VAR_INPUT) {
      SAME(w, x->method, y->method);
      SAME(w, x->accu, y->accu);
      SAME(w, x->default_kind, y->default_kind);
      if (x->default_kind == FZ_DEFAULT_VALUE)
        SAME(w, same_double(x->default_value, y->default_value), 1);
    }
  }
  for (unsigned i = 0; i < a->nterms; i++) {
    const fz_term *x = &a->terms[i], *y = &b->terms[i];
    snprintf(w, sizeof w, "term %u '%s'", i, x->name);
    SAME(w, strcmp(x->name, y->name), 0);
    SAME(w, x->var, y->var);
    SAME(w, x->shape, y->shape);
    SAME(w, x->jump, y->jump);
    SAME(w, x->first_param, y->first_param);
    SAME(w, x->nparams, y->nparams);
  }
  for (unsigned i = 0; i < a->nparams; i++) {
    snprintf(w, sizeof w, "parameter %u", i);
    SAME(w, same_double(a->params[i], b->params[i]), 1);
    SAME(w, a->param_var ? a->param_var[i] : -1, b->param_var ? b->param_var[i] : -1);
  }
  for (unsigned i = 0; i < a->nblocks; i++) {
    const fz_block *x = &a->blocks[i], *y = &b->blocks[i];
    snprintf(w, sizeof w, "rule block %u", i);
    SAME(w, strcmp(x->name, y->name), 0);
    SAME(w, x->and_op, y->and_op);
    SAME(w, x->or_op, y->or_op);
    SAME(w, x->act, y->act);
    SAME(w, x->first_rule, y->first_rule);
    SAME(w, x->nrules, y->nrules);
  }
  for (unsigned i = 0; i < a->nrules; i++) {
    const fz_rule *x = &a->rules[i], *y = &b->rules[i];
    snprintf(w, sizeof w, "rule %u", (unsigned)x->number);
    SAME(w, x->first_code, y->first_code);
    SAME(w, x->ncode, y->ncode);
    SAME(w, x->first_concl, y->first_concl);
    SAME(w, x->nconcl, y->nconcl);
    SAME(w, x->block, y->block);
    SAME(w, same_double(x->weight, y->weight), 1);
    SAME(w, x->number, y->number);
  }
  for (unsigned i = 0; i < a->ncode; i++) {
    const fz_code *x = &a->code[i], *y = &b->code[i];
    snprintf(w, sizeof w, "premise code %u", i);
    SAME(w, x->op, y->op);
    if (x->op == FZ_OP_TERM) {
      SAME(w, x->var, y->var);
      SAME(w, x->term, y->term);
      SAME(w, x->nhedges, y->nhedges);
      for (unsigned h = 0; h < x->nhedges; h++)
        SAME(w, x->hedges[h], y->hedges[h]);
    }
  }
  for (unsigned i = 0; i < a->nconcls; i++) {
    const fz_concl *x = &a->concls[i], *y = &b->concls[i];
    snprintf(w, sizeof w, "conclusion %u", i);
    SAME(w, x->var, y->var);
    SAME(w, x->term, y->term);
    SAME(w, x->nhedges, y->nhedges);
    for (unsigned h = 0; h < x->nhedges; h++)
      SAME(w, x->hedges[h], y->hedges[h]);
  }
}

static unsigned long long rng = 12345;
static double urand(void)
{
  rng = rng * 6364136223846793005ull + 1442695040888963407ull;
  return (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}

static void outputs(const fz_model *a, const fz_model *b)
{
  size_t na = fz_workspace_size(a), nb = fz_workspace_size(b);
  void *wa = malloc(na), *wb = malloc(nb);
  double x[64], ya[64], yb[64];
  fz_options opt = { 0 };
  if (!wa || !wb || a->ninputs > 64 || a->noutputs > 64)
    exit(2);
  for (int k = 0; k < 400; k++) {
    for (unsigned i = 0; i < a->ninputs; i++) {
      const fz_var *v = &a->vars[a->inputs[i]];
      double lo = isfinite(v->min) ? v->min : -100, hi = isfinite(v->max) ? v->max : 100;
      x[i] = lo + (hi - lo) * urand();
      if (k >= 300 && a->nparams)
        x[i] = a->params[(unsigned)(urand() * a->nparams)];
    }
    for (unsigned o = 0; o < a->noutputs; o++)
      ya[o] = yb[o] = 77;
    fz_eval(a, &opt, x, ya, wa, na);
    fz_eval(b, &opt, x, yb, wb, nb);
    for (unsigned o = 0; o < a->noutputs; o++)
      if (!same_double(ya[o], yb[o])) {
        printf("differ: output %u %.17g vs %.17g\n", o, ya[o], yb[o]);
        bad = 1;
        return;
      }
  }
  free(wa);
  free(wb);
}

int main(int argc, char **argv)
{
  const char *block = NULL;
  if (argc == 5 && strcmp(argv[3], "--block") == 0)
    block = argv[4];
  else if (argc != 3) {
    fprintf(stderr, "usage: be_same A.fcl B.fcl [--block NAME]\n");
    return 2;
  }
  const fz_model *a = fclc_load(argv[1], block);
  const fz_model *b = fclc_load(argv[2], block);
  if (!a || !b) {
    printf("differ: %s does not load\n", a ? argv[2] : argv[1]);
    return 1;
  }
  compare(a, b);
  if (!bad)
    outputs(a, b);
  fclc_release();
  return bad;
}
