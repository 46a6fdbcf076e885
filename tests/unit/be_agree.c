/* be_agree.c: the back ends agree with the reference evaluator.
 *
 Compiled once per BE_REAL (the generated code's type) and linked per model
 * by tests/be_lib.inc with be_glue.c and the model's table code (prefix be_t)
 * and unrolled code (prefix be_u), and with the front end, so it can load the
 * same model and evaluate it with fz_eval.
 *
 *   be_agree MODEL.fcl [--block B] [--random N] [--reps R] [--tol T]
 *            [--centroid sampled:N[:left|edges]] [--dialect D] [--float-data]
 *
 * Input vectors: N uniform random ones over each input's range widened by a
 * tenth on each side (so clamping is exercised), then for each input every
 * term parameter and both range ends with the other inputs random (R times,
 * 3 unless given), N/10 with
 * every input at one of its breakpoints at once, all corners of the range box
 * (up to 2^12), and NaN and +-inf in each input.  Each output starts from a
 * sentinel so DEFAULT NC is checked too.  The reference sees the inputs as the
 * generated code does ((double)(BE_REAL)x), so a float build measures its
 * arithmetic, not the rounding of its inputs.  With BE_Q16 (BE_REAL int32_t)
 * the generated code takes and gives Q16.16: x becomes round(x * 65536)
 * (saturated), the reference sees that value / 65536, and NaN inputs are
 * left out (Q16.16 has none).
 *
 * With BE_EVAL_F (BE_REAL float) there is no generated code: the "table"
 * and "unrolled" slots both call runtime/fz_eval_f.c on the model in float
 * (fclc_model_float), so one binary checks the float general evaluator on
 * any number of models (tests/be_float_general.sh).
 *
 * Agreement: both NaN, or |a - b| <= tol * max(1, |min|, |max|) of the
 * output's range (with --float-data, max(that, |reference|): a weighted
 * Sugeno output may lie beyond its range, and float's error is relative).  Prints the largest differences; exits 1 on any failure.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "be_glue.h"
#include "check.h"
#include "libfclc.h"
#include "fz_eval.h"

static unsigned long long rng = 0x9e3779b97f4a7c15ull;

static double urand(void) /* splitmix64 -> [0, 1) */
{
  unsigned long long z = (rng += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

typedef struct {
  const fz_model *m;
  fz_options opt;
  void *ws;
  size_t wsz;
  double tol;
  int rel;                /* --float-data: the scale is at least |ref| too */
  unsigned long n, fails;
  double worst[2];        /* table, unrolled: largest scaled difference */
  double worst_abs[2];
} state;

#ifdef BE_EVAL_F
static const fz_model_f *ef_m;
static fz_options_f ef_opt;
static void *ef_ws;
static size_t ef_wsz;
const size_t be_sizes[4] = { 0, 0, 0, 0 };
void be_t_call(const float *x, float *y)
{
  REQUIRE(fz_eval_f(ef_m, &ef_opt, x, y, ef_ws, ef_wsz) == 0);
}
void be_u_call(const float *x, float *y)
{
  be_t_call(x, y);
}
#endif

static double lo_of(const fz_var *v)
{
  return isfinite(v->min) ? v->min : -1000.0;
}

static double hi_of(const fz_var *v)
{
  return isfinite(v->max) ? v->max : 1000.0;
}

static double random_in(const fz_var *v)
{
  double lo = lo_of(v), hi = hi_of(v), w = hi - lo;
  return lo - 0.1 * w + 1.2 * w * urand();
}

#ifdef BE_Q16
static BE_REAL to_be(double x)
{
  double q = floor(x * 65536.0 + 0.5);
  return q >= 2147483647.0 ? 2147483647 : q <= -2147483648.0 ? (BE_REAL)-2147483647 - 1 : (BE_REAL)q;
}
#define from_be(v) ((double)(v) / 65536.0)
#else
#define to_be(x) ((BE_REAL)(x))
#define from_be(v) ((double)(v))
#endif

static void check(state *s, const double *x)
{
  const fz_model *m = s->m;
  unsigned ni = m->ninputs, no = m->noutputs;
  BE_REAL xi[64], yt[64], yu[64];
  double xd[64], yr[64];
  REQUIRE(ni <= 64 && no <= 64);
  for (unsigned k = 0; k < ni; k++) {
#ifdef BE_Q16
    if (isnan(x[k]))
      return;
#endif
    xi[k] = to_be(x[k]);
    xd[k] = from_be(xi[k]);
  }
  for (unsigned k = 0; k < no; k++) {
    yr[k] = 4242.0 + k; /* the caller's previous value, for DEFAULT NC */
    yt[k] = yu[k] = to_be(yr[k]);
  }
  REQUIRE(fz_eval(m, &s->opt, xd, yr, s->ws, s->wsz) == 0);
  be_t_call(xi, yt);
  be_u_call(xi, yu);
  s->n++;
  for (unsigned k = 0; k < no; k++) {
    const fz_var *v = &m->vars[m->outputs[k]];
    double scale = fmax(1.0, fmax(fabs(lo_of(v)), fabs(hi_of(v))));
    if (s->rel && isfinite(yr[k])) /* a Sugeno output beyond its range */
      scale = fmax(scale, fabs(yr[k]));
    double got[2] = { from_be(yt[k]), from_be(yu[k]) };
    for (int b = 0; b < 2; b++) {
      double d;
      if ((isnan(yr[k]) && isnan(got[b])) || yr[k] == got[b])
        continue;
      d = fabs(yr[k] - got[b]);
      if (isnan(d))
        d = (double)INFINITY;
      if (d / scale > s->worst[b])
        s->worst[b] = d / scale;
      if (d > s->worst_abs[b])
        s->worst_abs[b] = d;
      if (d > s->tol * scale) {
        if (s->fails < 10) {
          printf("%s differs: output %u ref %.17g got %.17g at", b ? "unrolled" : "table", k,
                 yr[k], got[b]);
          for (unsigned i = 0; i < ni; i++)
            printf(" %.17g", xd[i]);
          printf("\n");
        }
        s->fails++;
      }
    }
  }
}

/* every breakpoint-like value of input k: term parameters, range ends */
static unsigned marks(const fz_model *m, unsigned k, double *out, unsigned cap)
{
  const fz_var *v = &m->vars[m->inputs[k]];
  unsigned n = 0;
  out[n++] = v->min;
  out[n++] = v->max;
  for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++) {
    const fz_term *tm = &m->terms[t];
    int points = tm->shape == FZ_SHAPE_POINTS || tm->shape == FZ_SHAPE_SINGLETONS;
    for (unsigned p = 0; p < tm->nparams && n < cap; p += points ? 2u : 1u)
      out[n++] = m->params[tm->first_param + p];
  }
  unsigned j = 0;
  for (unsigned i = 0; i < n; i++)
    if (isfinite(out[i]))
      out[j++] = out[i];
  return j;
}

/* --float-data: m with every number rounded to float, as the float general
 * path's data holds it (fclc_model_float), so the reference sees the model
 * the float code evaluates and the difference is the float arithmetic's
 * (a term edge at -0.001 is -0.0010000000475 in both). */
static const fz_model *float_data(const fz_model *m)
{
  const fz_model_f *f = fclc_model_float(m);
  fz_model *d = malloc(sizeof *d);
  fz_var *v = malloc(sizeof *v * (m->nvars + 1u));
  fz_rule *r = malloc(sizeof *r * (m->nrules + 1u));
  double *p = malloc(sizeof *p * (m->nparams + 1u));
  REQUIRE(d && v && r && p);
  *d = *m;
  memcpy(v, m->vars, sizeof *v * m->nvars);
  memcpy(r, m->rules, sizeof *r * m->nrules);
  for (unsigned k = 0; k < m->nvars; k++) {
    v[k].min = f->vars[k].min;
    v[k].max = f->vars[k].max;
    v[k].default_value = f->vars[k].default_value;
  }
  for (unsigned k = 0; k < m->nrules; k++)
    r[k].weight = f->rules[k].weight;
  for (unsigned k = 0; k < m->nparams; k++)
    p[k] = f->params[k];
  d->vars = v, d->rules = r, d->params = p, d->min_degree = f->min_degree;
  return d;
}

int main(int argc, char **argv)
{
  const char *path = NULL, *block = NULL;
  int float_model = 0;
  unsigned long nrand = 100000, reps = 3;
  state s;
  memset(&s, 0, sizeof s);
  s.tol = 1e-12;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--block") == 0 && i + 1 < argc)
      block = argv[++i];
    else if (strcmp(argv[i], "--random") == 0 && i + 1 < argc)
      nrand = strtoul(argv[++i], NULL, 10);
    else if (strcmp(argv[i], "--reps") == 0 && i + 1 < argc)
      reps = strtoul(argv[++i], NULL, 10);
    else if (strcmp(argv[i], "--tol") == 0 && i + 1 < argc)
      s.tol = strtod(argv[++i], NULL);
    else if (strcmp(argv[i], "--centroid") == 0 && i + 1 < argc) {
      const char *c = argv[++i];
      REQUIRE(strncmp(c, "sampled:", 8) == 0);
      s.opt.centroid = FZ_CENTROID_SAMPLED;
      char *end;
      s.opt.samples = (unsigned)strtoul(c + 8, &end, 10);
      s.opt.rule = strcmp(end, ":left") == 0 ? FZ_SAMPLE_LEFT
                   : strcmp(end, ":edges") == 0 ? FZ_SAMPLE_EDGES : FZ_SAMPLE_MIDPOINT;
    } else if (strcmp(argv[i], "--float-data") == 0)
      float_model = 1;
    else if (strcmp(argv[i], "--dialect") == 0 && i + 1 < argc)
      ASSERT(fclc_opt_dialect(argc, argv, &i) == 1);
    else
      path = argv[i];
  }
  REQUIRE(path != NULL);
  const fz_model *m = fclc_load(path, block);
  REQUIRE(m != NULL);
  if (float_model)
    m = float_data(m);
  s.rel = float_model;
  s.m = m;
  s.wsz = fz_workspace_size(m);
  s.ws = malloc(s.wsz);
  REQUIRE(s.ws != NULL);
  unsigned ni = m->ninputs;
#ifdef BE_EVAL_F
  ef_m = fclc_model_float(m);
  ef_opt = (fz_options_f){ .centroid = s.opt.centroid, .samples = s.opt.samples,
                           .rule = s.opt.rule, .min_degree = (float)s.opt.min_degree };
  ef_wsz = fz_workspace_size_f(ef_m);
  ef_ws = malloc(ef_wsz);
  REQUIRE(ef_ws != NULL);
#else
  /* the structs hold BE_REAL fields only, in declaration order */
  if (ni)
    REQUIRE(be_sizes[0] == ni * sizeof(BE_REAL) && be_sizes[2] == be_sizes[0]);
  if (m->noutputs)
    REQUIRE(be_sizes[1] == m->noutputs * sizeof(BE_REAL) && be_sizes[3] == be_sizes[1]);
#endif

  double x[64];
  REQUIRE(ni <= 64);
  for (unsigned long r = 0; r < nrand; r++) {
    for (unsigned k = 0; k < ni; k++)
      x[k] = random_in(&m->vars[m->inputs[k]]);
    check(&s, x);
  }
  static double mk[64][512];
  unsigned nmk[64];
  for (unsigned k = 0; k < ni; k++) {
    nmk[k] = marks(m, k, mk[k], 512);
    for (unsigned j = 0; j < nmk[k]; j++)
      for (unsigned long rep = 0; rep < reps; rep++) {
        for (unsigned q = 0; q < ni; q++)
          x[q] = random_in(&m->vars[m->inputs[q]]);
        x[k] = mk[k][j];
        check(&s, x);
      }
  }
  for (unsigned long r = 0; r < nrand / 10 + 10; r++) {
    for (unsigned k = 0; k < ni; k++)
      x[k] = nmk[k] ? mk[k][(unsigned)(urand() * nmk[k])] : 0.0;
    check(&s, x);
  }
  if (ni <= 12)
    for (unsigned long c = 0; c < (1ul << ni); c++) {
      for (unsigned k = 0; k < ni; k++) {
        const fz_var *v = &m->vars[m->inputs[k]];
        x[k] = (c >> k) & 1 ? hi_of(v) : lo_of(v);
      }
      check(&s, x);
    }
  const double special[] = { (double)NAN, (double)INFINITY, -(double)INFINITY };
  for (unsigned k = 0; k < ni; k++)
    for (unsigned j = 0; j < 3; j++) {
      for (unsigned q = 0; q < ni; q++)
        x[q] = random_in(&m->vars[m->inputs[q]]);
      x[k] = special[j];
      check(&s, x);
    }
  printf("%s: %lu vectors, max |table - ref| %.3g (scaled %.3g), max |unrolled - ref| %.3g "
         "(scaled %.3g), tol %.3g, %lu failures\n",
         path, s.n, s.worst_abs[0], s.worst[0], s.worst_abs[1], s.worst[1], s.tol, s.fails);
  if (float_model) { /* float_data's copy */
    free((void *)m->vars), free((void *)m->rules), free((void *)m->params);
    free((void *)m);
  }
#ifdef BE_EVAL_F
  free(ef_ws);
#endif
  fclc_release();
  free(s.ws);
  return s.fails ? 1 : 0;
}
