/* fclc_jfl_test.c: jFuzzyLogic's own membership tables, through fclc's front end.
 *
 * jFuzzyLogic ships tables of round(100 * membership) for its shape test
 * files (tests/junit_<shape>.txt: a header "inVar poor good excellent", then
 * rows of 100 * x and the three degrees).  Loading each .fcl with fclc_load
 * and evaluating every term with fz_membership checks that the front end
 * put each jFuzzyLogic spelling (TRIAN, TRAPE, GAUSS, GBELL, SIGM, DSIGM,
 * COSINE, point lists, singletons, points that name variables) into the
 * canonical shape and parameter order: a wrong order is off by far more
 * than the one unit of rounding allowed here.
 *
 * usage: fclc_jfl_test CORPUS/jfuzzylogic/tests
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"
#include "fz_eval.h"

static int failures;
#define ASSERT(e)                                                          \
  do {                                                                     \
    if (!(e)) {                                                            \
      fprintf(stderr, "%s:%d: ASSERT failed: %s\n", __FILE__, __LINE__, #e); \
      failures++;                                                          \
    }                                                                      \
  } while (0)

static int find_var(const fz_model *m, const char *name) {
  for (unsigned i = 0; i < m->nvars; i++)
    if (strcmp(m->vars[i].name, name) == 0) return (int)i;
  return -1;
}

static int find_term(const fz_model *m, int var, const char *name) {
  const fz_var *v = &m->vars[var];
  for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++)
    if (strcmp(m->terms[t].name, name) == 0) return (int)t;
  return -1;
}

/* One table: every row, every term column; `med` >= 0 sets on_line_variable's
 * inputZeroMin/Med/Max to med-1, med, med+1. */
static void table(const char *dir, const char *fcl, const char *txt, double med) {
  char path[1024], line[1024];
  snprintf(path, sizeof path, "%s/%s", dir, fcl);
  fclc_diag_reset(DIAG_ALL);
  const fz_model *m = fclc_load(path, NULL);
  ASSERT(m != NULL);
  if (!m) return;
  snprintf(path, sizeof path, "%s/%s", dir, txt);
  FILE *f = fopen(path, "r");
  ASSERT(f != NULL);
  if (!f) return;
  int var = find_var(m, "inVar");
  ASSERT(var >= 0);
  int terms[8], nterms = 0;
  ASSERT(fgets(line, sizeof line, f) != NULL);
  for (char *tok = strtok(line, " \t\r\n"), first = 1; tok; tok = strtok(NULL, " \t\r\n"), first = 0) {
    if (first || nterms == 8) continue;
    terms[nterms] = find_term(m, var, tok);
    ASSERT(terms[nterms] >= 0);
    nterms++;
  }
  double in[16] = {0};
  ASSERT(m->ninputs <= 16);
  if (med >= 0) {
    in[find_var(m, "inputZeroMin")] = med - 1;
    in[find_var(m, "inputZeroMed")] = med;
    in[find_var(m, "inputZeroMax")] = med + 1;
  }
  int rows = 0, worst = 0;
  while (fgets(line, sizeof line, f)) {
    char *end, *s = line;
    double x = strtod(s, &end) / 100;
    if (end == s) continue;
    in[var] = x;
    s = end;
    for (int k = 0; k < nterms; k++) {
      long want = strtol(s, &end, 10);
      ASSERT(end != s);
      s = end;
      if (terms[k] < 0) continue;
      double mu = fz_membership(m, (unsigned)terms[k], x, in);
      double got = floor(100 * mu + 0.5); /* Java's Math.round */
      double diff = fabs(got - (double)want);
      if (!(diff <= 1))
        fprintf(stderr, "%s: x = %g, term %s: fclc %g, jFuzzyLogic %ld\n", fcl, x, m->terms[terms[k]].name,
                got, want);
      ASSERT(diff <= 1); /* false for NaN too */
      if (diff > worst) worst = (int)fmin(diff, 1000);
    }
    rows++;
  }
  fclose(f);
  printf("%-28s %3d rows, worst difference %d/100\n", txt, rows, worst);
  ASSERT(rows >= 100);
  fclc_release();
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: fclc_jfl_test CORPUS/jfuzzylogic/tests\n");
    return 2;
  }
  static const char *const shapes[] = {"triang", "trape", "gauss", "gbell", "sigmoid",
                                       "dsigm", "cosine", "piecewise_linear", "singletons"};
  for (size_t i = 0; i < sizeof shapes / sizeof *shapes; i++) {
    char fcl[64], txt[64];
    snprintf(fcl, sizeof fcl, "junit_%s.fcl", shapes[i]);
    snprintf(txt, sizeof txt, "junit_%s.txt", shapes[i]);
    table(argv[1], fcl, txt, -1);
  }
  for (int med = 4; med <= 6; med++) {
    char txt[64];
    snprintf(txt, sizeof txt, "on_line_variable_%d.txt", med);
    table(argv[1], "on_line_variable.fcl", txt, med);
  }
  if (failures) fprintf(stderr, "%d failures\n", failures);
  return failures ? 1 : 0;
}
