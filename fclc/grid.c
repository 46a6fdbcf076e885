/* grid.c: what the model tools (`fclc plot`, `diff`, `simplify`) share.
 *
 * - The input partition: the breakpoints of a variable's terms, where a
 *   piecewise-linear membership changes slope (plot samples there so that no
 *   kink is cut off; diff cuts the input space there into cells on which
 *   every such membership is linear).
 * - Matching two models' variables by name (plot --diff, diff).
 * - Output files written atomically: a temporary beside the final name,
 *   renamed over it only once everything was written and flushed, so a
 *   failed run leaves no file, whole or half.
 * - `--name VALUE` / `--name=VALUE` option values.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"

/* ---------------------------------------------------------------- breakpoints */

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Where term t may change slope or shape: every x of a point list, and the
 * landmarks of smooth shapes (centres, ends of flat parts). */
static void term_landmarks(const fz_model *m, unsigned t, DVec *v, Arena *a) {
  const fz_term *tm = &m->terms[t];
  const double *p = &m->params[tm->first_param];
  if (m->param_var)
    for (unsigned i = 0; i < tm->nparams; i++)
      if (m->param_var[tm->first_param + i] >= 0) return; /* moves with an input */
  double w;
  switch (tm->shape) {
  case FZ_SHAPE_POINTS:
  case FZ_SHAPE_SINGLETONS:
    for (unsigned i = 0; i + 1 < tm->nparams; i += 2) VEC_PUSH(a, v, p[i]);
    break;
  case FZ_SHAPE_SINGLETON:
  case FZ_SHAPE_GAUSSIAN:
  case FZ_SHAPE_BELL:
  case FZ_SHAPE_SIGMOID:
    VEC_PUSH(a, v, p[0]);
    break;
  case FZ_SHAPE_GAUSSIANPRODUCT:
    VEC_PUSH(a, v, p[0]);
    VEC_PUSH(a, v, p[2]);
    break;
  case FZ_SHAPE_SSHAPE:
  case FZ_SHAPE_ZSHAPE:
  case FZ_SHAPE_CONCAVE:
  case FZ_SHAPE_SPIKE:
    VEC_PUSH(a, v, p[0]);
    if (tm->shape != FZ_SHAPE_SPIKE) VEC_PUSH(a, v, p[1]);
    break;
  case FZ_SHAPE_PISHAPE:
  case FZ_SHAPE_SIGMOIDDIFFERENCE:
  case FZ_SHAPE_SIGMOIDPRODUCT:
  case FZ_SHAPE_DSIGMOID:
    for (unsigned i = 0; i < 4; i++)
      if (tm->shape == FZ_SHAPE_PISHAPE || i == 0 || i == 2) VEC_PUSH(a, v, p[i]);
    break;
  case FZ_SHAPE_COSINE:
    w = p[1] / 2;
    VEC_PUSH(a, v, p[0] - w);
    VEC_PUSH(a, v, p[0]);
    VEC_PUSH(a, v, p[0] + w);
    break;
  default:
    break;
  }
}

void grid_breaks(Arena *a, const fz_model *m, unsigned var, double lo, double hi, DVec *v) {
  const fz_var *x = &m->vars[var];
  size_t from = v->n;
  for (unsigned t = x->first_term; t < x->first_term + x->nterms; t++) term_landmarks(m, t, v, a);
  size_t k = from;
  for (size_t i = from; i < v->n; i++)
    if (v->v[i] > lo && v->v[i] < hi) v->v[k++] = v->v[i];
  v->n = k;
}

void grid_sort_unique(double *v, size_t *n) {
  if (*n == 0) return;
  qsort(v, *n, sizeof *v, cmp_double);
  size_t k = 1;
  for (size_t i = 1; i < *n; i++)
    if (v[i] != v[k - 1]) v[k++] = v[i];
  *n = k;
}

/* ---------------------------------------------------------------- matching */

int grid_find_var(const fz_model *m, const char *name, int kind) {
  for (unsigned i = 0; i < m->nvars; i++)
    if ((kind < 0 || m->vars[i].kind == kind) && strcmp(m->vars[i].name, name) == 0) return (int)i;
  return -1;
}

bool grid_same_inputs(const fz_model *a, const fz_model *b, unsigned *b_of_a, const char **why) {
  static char buf[160];
  if (a->ninputs != b->ninputs) {
    snprintf(buf, sizeof buf, "they have %u and %u inputs", (unsigned)a->ninputs, (unsigned)b->ninputs);
    *why = buf;
    return false;
  }
  for (unsigned k = 0; k < a->ninputs; k++) {
    const char *name = a->vars[a->inputs[k]].name;
    int v = grid_find_var(b, name, FZ_VAR_INPUT);
    if (v < 0) {
      snprintf(buf, sizeof buf, "the second has no input '%.100s'", name);
      *why = buf;
      return false;
    }
    b_of_a[k] = (unsigned)v; /* inputs come first in vars: the index is the position */
  }
  return true;
}

/* ---------------------------------------------------------------- output files */

bool outfile_open(OutFile *o, const char *path) {
  memset(o, 0, sizeof *o);
  o->f = fclc_output_file(&o->set, path);
  if (!o->f) fclc_diag_fatal("%s", o->set.msg);
  return o->f != NULL;
}

bool outfile_close(OutFile *o, bool keep) {
  o->f = NULL;
  if (!keep) {
    fclc_output_discard(&o->set);
    return false;
  }
  if (fclc_output_commit(&o->set) != 0) {
    fclc_diag_fatal("%s", o->set.msg);
    return false;
  }
  return true;
}

/* ---------------------------------------------------------------- options */

const char *grid_opt(int argc, char **argv, int *i, const char *name, bool *missing) {
  size_t n = strlen(name);
  const char *s = argv[*i];
  if (strncmp(s, name, n) != 0) return NULL;
  if (s[n] == '=') return s + n + 1;
  if (s[n] != '\0') return NULL;
  if (*i + 1 < argc) return argv[++*i];
  fclc_diag_fatal("option '%s' needs a value", name);
  *missing = true;
  return NULL;
}
