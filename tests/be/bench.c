/* bench.c: speed and error of the compiled FLmRB (`make bench`, tests/be/bench.sh).
 *
 * Linked with FLmRB compiled by the table back end (prefix bt) and the
 * unrolled back end (prefix bu), and with the front end so the exact
 * reference (fz_eval) can evaluate the same model.
 *
 *   bench MODEL.fcl INPUTS.fld [--fuzzylite OUT.fld] [--only table|unrolled|ref N]
 *
 * Reads the input rows (a header naming the inputs in the model's order),
 * evaluates all of them with each back end several times and keeps the
 * fastest pass (ns per evaluation and evaluations per second), computes the
 * exact outputs with fz_eval once (timed as well), and prints the largest
 * |output - exact| of each, and of fuzzylite's outputs if given (an FLD file
 * with the inputs then the output, as `fuzzylite -of fld` writes it).
 * With --only it just evaluates the first N rows with one evaluator, for
 * counting instructions under callgrind.  Output: `key value` lines.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bt.h"
#include "bu.h"
#include "libfclc.h"
#include "fz_eval.h"

static double now(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* rows of numbers after a header line; returns the count */
static size_t read_fld(const char *path, unsigned ncol, double **out)
{
  FILE *f = fopen(path, "r");
  if (!f) {
    perror(path);
    exit(2);
  }
  char line[4096];
  size_t n = 0, cap = 1024;
  double *v = malloc(cap * ncol * sizeof *v);
  if (!fgets(line, sizeof line, f)) /* header */
    exit(2);
  while (fgets(line, sizeof line, f)) {
    if (n == cap)
      v = realloc(v, (cap *= 2) * ncol * sizeof *v);
    char *p = line;
    for (unsigned k = 0; k < ncol; k++) {
      char *e;
      v[n * ncol + k] = strtod(p, &e);
      if (e == p) {
        fprintf(stderr, "%s:%zu: error: expected %u numbers\n", path, n + 2, ncol);
        exit(2);
      }
      p = e;
    }
    n++;
  }
  fclose(f);
  *out = v;
  return n;
}

static volatile double sink;

int main(int argc, char **argv)
{
  if (argc < 3) {
    fprintf(stderr, "usage: bench MODEL.fcl INPUTS.fld [--fuzzylite OUT.fld] [--only K N]\n");
    return 2;
  }
  const char *flout = NULL, *only = NULL;
  size_t only_n = 0;
  for (int i = 3; i < argc; i++) {
    if (!strcmp(argv[i], "--fuzzylite") && i + 1 < argc)
      flout = argv[++i];
    else if (!strcmp(argv[i], "--only") && i + 2 < argc) {
      only = argv[++i];
      only_n = strtoul(argv[++i], NULL, 10);
    }
  }
  const fz_model *m = fclc_load(argv[1], NULL);
  if (!m || m->ninputs != 3 || m->noutputs != 1) {
    fprintf(stderr, "bench: expected the FLmRB model (3 inputs, 1 output)\n");
    return 2;
  }
  double *x;
  size_t n = read_fld(argv[2], 3, &x);
  size_t wsz = fz_workspace_size(m);
  void *ws = malloc(wsz);
  fz_options exact = { 0 };

  if (only) {
    double acc = 0;
    int k = !strcmp(only, "table") ? 0 : !strcmp(only, "unrolled") ? 1 : 2;
    if (only_n > n)
      only_n = n;
    for (size_t i = 0; i < only_n; i++) {
      const double *r = x + 3 * i;
      if (k == 0) {
        bt_d_inputs in = { r[0], r[1], r[2] };
        bt_d_outputs out = { 0 };
        bt_d_eval(&in, &out);
        acc += out.beta;
      } else if (k == 1) {
        bu_d_inputs in = { r[0], r[1], r[2] };
        bu_d_outputs out = { 0 };
        bu_d_eval(&in, &out);
        acc += out.beta;
      } else {
        double y = 0;
        fz_eval(m, &exact, r, &y, ws, wsz);
        acc += y;
      }
    }
    sink = acc;
    return 0;
  }

  double *ref = malloc(n * sizeof *ref), *yt = malloc(n * sizeof *yt), *yu = malloc(n * sizeof *yu);
  double t0 = now();
  for (size_t i = 0; i < n; i++) {
    ref[i] = 0;
    fz_eval(m, &exact, x + 3 * i, &ref[i], ws, wsz);
  }
  double tref = now() - t0;

  double best_t = 1e30, best_u = 1e30;
  for (int rep = 0; rep < 7; rep++) {
    t0 = now();
    for (size_t i = 0; i < n; i++) {
      bt_d_inputs in = { x[3 * i], x[3 * i + 1], x[3 * i + 2] };
      bt_d_outputs out = { 0 };
      bt_d_eval(&in, &out);
      yt[i] = out.beta;
    }
    double t = now() - t0;
    if (t < best_t)
      best_t = t;
    t0 = now();
    for (size_t i = 0; i < n; i++) {
      bu_d_inputs in = { x[3 * i], x[3 * i + 1], x[3 * i + 2] };
      bu_d_outputs out = { 0 };
      bu_d_eval(&in, &out);
      yu[i] = out.beta;
    }
    t = now() - t0;
    if (t < best_u)
      best_u = t;
  }
  double et = 0, eu = 0, ef = -1;
  for (size_t i = 0; i < n; i++) {
    et = fmax(et, fabs(yt[i] - ref[i]));
    eu = fmax(eu, fabs(yu[i] - ref[i]));
  }
  if (flout) {
    double *fl;
    size_t nf = read_fld(flout, 4, &fl);
    if (nf != n) {
      fprintf(stderr, "bench: %s has %zu rows, not %zu\n", flout, nf, n);
      return 2;
    }
    ef = 0;
    for (size_t i = 0; i < n; i++)
      ef = fmax(ef, fabs(fl[4 * i + 3] - ref[i]));
  }
  printf("evaluations %zu\n", n);
  printf("table_ns %.2f\n", 1e9 * best_t / (double)n);
  printf("unrolled_ns %.2f\n", 1e9 * best_u / (double)n);
  printf("ref_ns %.1f\n", 1e9 * tref / (double)n);
  printf("table_err %.3g\nunrolled_err %.3g\nref_err 0\n", et, eu);
  if (ef >= 0)
    printf("fuzzylite_err %.3g\n", ef);
  fclc_release();
  return 0;
}
