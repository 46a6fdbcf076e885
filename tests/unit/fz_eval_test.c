/* fz_eval_test.c: unit tests of the exact evaluator (runtime/fz_eval.c).
 *
 * Each test builds a small flat model by hand (no front end involved) and
 * checks the evaluator against a value derived on paper in the comment above
 * it.  Single-input, single-output models with one rule per output term
 * cover most cases: the input `x` on [0, 1] has a ramp term `up` (mu = x),
 * so a rule `IF x IS up THEN y IS T` fires T with degree x.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fz_eval.h"

#include "check.h"

/* ---------------------------------------------------------- model builder */

enum { MAXV = 8, MAXT = 32, MAXP = 256, MAXR = 32, MAXC = 128 };

typedef struct {
  fz_model m;
  fz_var vars[MAXV];
  fz_term terms[MAXT];
  double params[MAXP];
  fz_block blocks[2];
  fz_rule rules[MAXR];
  fz_code code[MAXC];
  fz_concl concls[MAXR];
  uint16_t inputs[MAXV], outputs[MAXV];
} mb;

static void mb_init(mb *b) {
  memset(b, 0, sizeof *b);
  b->m.name = "t";
  b->m.vars = b->vars;
  b->m.terms = b->terms;
  b->m.params = b->params;
  b->m.blocks = b->blocks;
  b->m.rules = b->rules;
  b->m.code = b->code;
  b->m.concls = b->concls;
  b->m.inputs = b->inputs;
  b->m.outputs = b->outputs;
  b->m.nblocks = 1;
  b->blocks[0].name = "";
  b->blocks[0].and_op = FZ_TNORM_MIN;
  b->blocks[0].or_op = FZ_SNORM_MAX;
  b->blocks[0].act = FZ_TNORM_MIN;
}

static unsigned mb_var(mb *b, const char *name, int kind, double lo, double hi) {
  unsigned v = b->m.nvars++;
  fz_var *var = &b->vars[v];
  var->name = name;
  var->kind = (uint8_t)kind;
  var->has_range = 1;
  var->min = lo;
  var->max = hi;
  var->first_term = b->m.nterms;
  var->method = FZ_METHOD_COG;
  var->accu = FZ_SNORM_MAX;
  var->default_kind = FZ_DEFAULT_NAN;
  if (kind == FZ_VAR_INPUT) b->inputs[b->m.ninputs++] = (uint16_t)v;
  if (kind == FZ_VAR_OUTPUT) b->outputs[b->m.noutputs++] = (uint16_t)v;
  return v;
}

/* A term of the last variable; params as given. */
static unsigned mb_term(mb *b, const char *name, int shape, int np, const double *p) {
  unsigned t = b->m.nterms++;
  unsigned v = b->m.nvars - 1;
  fz_term *term = &b->terms[t];
  term->name = name;
  term->var = (uint16_t)v;
  term->shape = (uint8_t)shape;
  term->first_param = b->m.nparams;
  term->nparams = (uint16_t)np;
  for (int i = 0; i < np; i++) b->params[b->m.nparams++] = p[i];
  b->vars[v].nterms++;
  return t;
}

#define PTS(b, name, ...)                                                   \
  mb_term(b, name, FZ_SHAPE_POINTS, (int)(sizeof((double[]){__VA_ARGS__}) / sizeof(double)), \
          (double[]){__VA_ARGS__})
#define SHAPE(b, name, shape, ...)                                          \
  mb_term(b, name, shape, (int)(sizeof((double[]){__VA_ARGS__}) / sizeof(double)), \
          (double[]){__VA_ARGS__})

static void rule_begin(mb *b, double weight) {
  fz_rule *r = &b->rules[b->m.nrules];
  r->first_code = b->m.ncode;
  r->first_concl = b->m.nconcls;
  r->weight = weight;
  r->number = b->m.nrules + 1;
}
static void code_term(mb *b, unsigned var, unsigned term, int nh, const int *h) {
  fz_code *c = &b->code[b->m.ncode++];
  c->op = FZ_OP_TERM;
  c->var = (uint16_t)var;
  c->term = (uint16_t)term;
  c->nhedges = (uint8_t)nh;
  for (int i = 0; i < nh; i++) c->hedges[i] = (uint8_t)h[i];
}
static void code_op(mb *b, int op) { b->code[b->m.ncode++].op = (uint8_t)op; }
static void concl(mb *b, unsigned var, unsigned term, int nh, const int *h) {
  fz_concl *c = &b->concls[b->m.nconcls++];
  c->var = (uint16_t)var;
  c->term = (uint16_t)term;
  c->nhedges = (uint8_t)nh;
  for (int i = 0; i < nh; i++) c->hedges[i] = (uint8_t)h[i];
}
static void rule_end(mb *b) {
  fz_rule *r = &b->rules[b->m.nrules];
  r->ncode = b->m.ncode - r->first_code;
  r->nconcl = (uint16_t)(b->m.nconcls - r->first_concl);
  b->m.nrules++;
  b->blocks[0].nrules = b->m.nrules;
}

/* IF var IS t THEN out IS ot */
static void rule1(mb *b, unsigned var, unsigned t, unsigned out, unsigned ot) {
  rule_begin(b, 1.0);
  code_term(b, var, t, 0, NULL);
  concl(b, out, ot, 0, NULL);
  rule_end(b);
}

/* Evaluates with options; returns out[0]. */
static double eval_opt(const mb *b, const fz_options *opt, const double *in, double prev) {
  static unsigned char ws[1 << 16];
  double out[MAXV];
  for (int i = 0; i < MAXV; i++) out[i] = prev;
  size_t need = fz_workspace_size(&b->m);
  if (need > sizeof ws) { fprintf(stderr, "workspace too big\n"); exit(2); }
  if (fz_eval(&b->m, opt, in, out, ws, need) != 0) return -999.0;
  return out[0];
}

static double eval1(const mb *b, double x) { return eval_opt(b, NULL, &x, -1.0); }

/* x on [0, 1] with `up` = ramp, and `half`, `one` constant-degree helpers
 * are not needed: the degree of a rule on `up` is x itself. */
static unsigned std_input(mb *b) {
  mb_var(b, "x", FZ_VAR_INPUT, 0.0, 1.0);
  PTS(b, "up", 0, 0, 1, 1);
  return 0;
}

/* One rule firing output term T with degree x. */
static void single_model(mb *b, double lo, double hi) {
  mb_init(b);
  std_input(b);
  mb_var(b, "y", FZ_VAR_OUTPUT, lo, hi);
}

/* ------------------------------------------------------------------ tests */

/* Triangle (2,0)(4,1)(8,0) fully fired: centroid (2+4+8)/3 = 14/3; the
 * bisector: left part area 1 (< 3/2), then (8-b)^2/8 = 3/2 on the right
 * flank, so b = 8 - sqrt(12). */
static void test_triangle(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned t = PTS(&b, "T", 2, 0, 4, 1, 8, 0);
  rule1(&b, 0, 0, 1, t);
  CLOSE(eval1(&b, 1.0), 14.0 / 3.0, 1e-14);
  b.vars[1].method = FZ_METHOD_COA;
  CLOSE(eval1(&b, 1.0), 8.0 - sqrt(12.0), 1e-14);
  b.vars[1].method = FZ_METHOD_LM;
  CLOSE(eval1(&b, 1.0), 4.0, 0.0);
}

/* Trapezoid (0,0)(2,1)(4,1)(10,0) clipped at 0.5 is (0,0)(1,.5)(7,.5)(10,0):
 * [0,1] area 1/4, moment 1/4 * 2/3 = 1/6; [1,7] area 3, moment 3*4 = 12;
 * [7,10] area 3/4, centroid 8, moment 6.  COG = (1/6 + 18) / 4 = 109/24.
 * Maxima: the plateau [1, 7]: LM 1, RM 7, MM 4.
 * Bisector: half the area is 2; 1/4 + 0.5 (b - 1) = 2 gives b = 4.5. */
static void test_clipped_trapezoid(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned t = PTS(&b, "T", 0, 0, 2, 1, 4, 1, 10, 0);
  rule1(&b, 0, 0, 1, t);
  CLOSE(eval1(&b, 0.5), 109.0 / 24.0, 1e-14);
  b.vars[1].method = FZ_METHOD_COA;
  CLOSE(eval1(&b, 0.5), 4.5, 1e-14);
  b.vars[1].method = FZ_METHOD_LM;
  CLOSE(eval1(&b, 0.5), 1.0, 1e-14);
  b.vars[1].method = FZ_METHOD_RM;
  CLOSE(eval1(&b, 0.5), 7.0, 1e-14);
  b.vars[1].method = FZ_METHOD_MM;
  CLOSE(eval1(&b, 0.5), 4.0, 1e-14);
}

/* L = (0,0)(4,1)(8,0) clipped at .75, R = (4,0)(8,1)(12,0) clipped at .6,
 * range [0,12], MAX.  The envelope: x/4 on [0,3]; .75 on [3,5]; (8-x)/4 on
 * [5,6]; L and R cross inside [5, 6.4] at x = 6 (y = .5); (x-4)/4 on
 * [6,6.4]; .6 on [6.4,9.6]; (12-x)/4 on [9.6,12].
 *   areas:   1.125, 1.5, .625, .22, 1.92, .72          = 6.11
 *   moments: 2.25, 6, 41/12, 4.096/3, 15.36, 7.488     = 35.88
 * COG = 35.88 / 6.11. */
/* Two rules firing output terms A and B of y (range [0, hi]) with constant
 * degrees da and db (input terms that are flat lines). */
static void pair_model(mb *b, double da, double db, double hi, int na, const double *pa,
                       int nb, const double *pb) {
  mb_init(b);
  mb_var(b, "x", FZ_VAR_INPUT, 0.0, 1.0);
  unsigned ia = PTS(b, "da", 0, da, 1, da);
  unsigned ib = PTS(b, "db", 0, db, 1, db);
  mb_var(b, "y", FZ_VAR_OUTPUT, 0, hi);
  unsigned ta = mb_term(b, "A", FZ_SHAPE_POINTS, na, pa);
  unsigned tb = mb_term(b, "B", FZ_SHAPE_POINTS, nb, pb);
  rule1(b, 0, ia, 1, ta);
  rule1(b, 0, ib, 1, tb);
}
#define PAIR(b, da, db, hi, A, B)                                                      \
  pair_model(b, da, db, hi, (int)(sizeof(A) / sizeof(double)), A,                     \
             (int)(sizeof(B) / sizeof(double)), B)

static void test_overlap_max(void) {
  mb b;
  double l[] = {0, 0, 4, 1, 8, 0}, r[] = {4, 0, 8, 1, 12, 0};
  PAIR(&b, 0.75, 0.6, 12, l, r);
  CLOSE(eval1(&b, 0.5), 35.88 / 6.11, 1e-13);
  /* the maxima: .75 on [3,5] */
  b.vars[1].method = FZ_METHOD_RM;
  CLOSE(eval1(&b, 0.5), 5.0, 1e-14);
  b.vars[1].method = FZ_METHOD_MM;
  CLOSE(eval1(&b, 0.5), 4.0, 1e-14);
}

/* PROD scales: A = (0,0)(1,1)(2,0) with 1, B = (2,0)(3,1)(4,0) with .5:
 * areas 1 and .5, centroids 1 and 3: COG = (1 + 1.5) / 1.5 = 5/3.  Under
 * MIN, B is clipped to (2,0)(2.5,.5)(3.5,.5)(4,0), area .75: 13/7. */
static void test_prod(void) {
  mb b;
  double ta[] = {0, 0, 1, 1, 2, 0}, tb[] = {2, 0, 3, 1, 4, 0};
  PAIR(&b, 1.0, 0.5, 4, ta, tb);
  b.blocks[0].act = FZ_TNORM_PROD;
  CLOSE(eval1(&b, 0.3), 5.0 / 3.0, 1e-14);
  b.blocks[0].act = FZ_TNORM_MIN;
  CLOSE(eval1(&b, 0.3), 13.0 / 7.0, 1e-14);
}

/* BSUM: A = (0,0)(2,1)(4,0) with 1, B = (1,0)(3,1)(5,0) clipped at .5,
 * range [0,5].  The sum is x/2 on [0,1], x - .5 on [1,2] (reaching 1 at
 * 1.5), 2.5 - x/2 on [2,4] (>= 1 up to 3), (5-x)/2 on [4,5]; capped at 1:
 *   [0,1] x/2        area .25   moment 1/6
 *   [1,1.5] x - .5   area .375  moment 23/48
 *   [1.5,3] 1        area 1.5   moment 3.375
 *   [3,4] 2.5 - x/2  area .75   moment 31/12
 *   [4,5] (5-x)/2    area .25   moment 13/12
 * COG = 7.6875 / 3.125 = 2.46.  NSUM folds pairwise to the same. */
static void test_bsum(void) {
  mb b;
  double ta[] = {0, 0, 2, 1, 4, 0}, tb[] = {1, 0, 3, 1, 5, 0};
  PAIR(&b, 1.0, 0.5, 5, ta, tb);
  b.vars[1].accu = FZ_SNORM_BSUM;
  CLOSE(eval1(&b, 0.3), 2.46, 1e-14);
  b.vars[1].accu = FZ_SNORM_NSUM;
  CLOSE(eval1(&b, 0.3), 2.46, 1e-14);
}

/* ASUM is not piecewise linear (quadrature): A = x on [0,1] at 1 and
 * B = 1 - x scaled by .5 (PROD): a + b - ab = .5 + .5 x^2, area 2/3,
 * moment 1/4 + 1/8 = 3/8: COG = 9/16. */
static void test_asum(void) {
  mb b;
  double ta[] = {0, 0, 1, 1}, tb[] = {0, 1, 1, 0};
  PAIR(&b, 1.0, 0.5, 1, ta, tb);
  b.vars[1].accu = FZ_SNORM_ASUM;
  b.blocks[0].act = FZ_TNORM_PROD;
  CLOSE(eval1(&b, 0.3), 9.0 / 16.0, 1e-12);
}

/* Where the terms do not overlap, every accumulation equals MAX: COG of
 * (0,0)(1,1)(2,0) at 1 and (3,0)(4,1)(5,0) clipped at .5 (area .75,
 * centroid 4): (1 + 3) / 1.75 = 16/7 for every s-norm (exact or by
 * quadrature). */
static void test_snorm_disjoint(void) {
  mb b;
  double ta[] = {0, 0, 1, 1, 2, 0}, tb[] = {3, 0, 4, 1, 5, 0};
  PAIR(&b, 1.0, 0.5, 5, ta, tb);
  for (int s = 0; s < FZ_SNORM_COUNT; s++) {
    b.vars[1].accu = (uint8_t)s;
    CLOSE(eval1(&b, 0.3), 16.0 / 7.0, 1e-11);
  }
}

/* COA of the asymmetric triangle (0,0)(1,1)(4,0): area 2, the left flank
 * holds .5, so the bisector b is on the right flank with
 * (4-b)^2/6 = 1: b = 4 - sqrt(6). */
static void test_coa(void) {
  mb b;
  single_model(&b, 0, 4);
  unsigned t = PTS(&b, "T", 0, 0, 1, 1, 4, 0);
  rule1(&b, 0, 0, 1, t);
  b.vars[1].method = FZ_METHOD_COA;
  CLOSE(eval1(&b, 1.0), 4.0 - sqrt(6.0), 1e-14);
}

/* Two plateaus at the same height: A = (0,0)(1,1)(2,1)(3,0) and
 * B = (5,0)(6,1)(7,0), both clipped at .8: plateaus [.8, 2.2] and
 * [5.8, 6.2].  LM .8, RM 6.2, MM the first plateau's middle 1.5 (fuzzylite's
 * MeanOfMaximum keeps to the first plateau). */
static void test_maxima(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned ta = PTS(&b, "A", 0, 0, 1, 1, 2, 1, 3, 0);
  unsigned tb = PTS(&b, "B", 5, 0, 6, 1, 7, 0);
  rule1(&b, 0, 0, 1, ta);
  rule1(&b, 0, 0, 1, tb);
  b.vars[1].method = FZ_METHOD_LM;
  CLOSE(eval1(&b, 0.8), 0.8, 1e-14);
  b.vars[1].method = FZ_METHOD_RM;
  CLOSE(eval1(&b, 0.8), 6.2, 1e-14);
  b.vars[1].method = FZ_METHOD_MM;
  CLOSE(eval1(&b, 0.8), 1.5, 1e-14);
  /* at degree .9 ... still plateaus; at 1 the second peak is a point */
  b.vars[1].method = FZ_METHOD_RM;
  CLOSE(eval1(&b, 1.0), 6.0, 1e-14);
  b.vars[1].method = FZ_METHOD_MM;
  CLOSE(eval1(&b, 1.0), 1.5, 1e-14);
  /* a rectangle's edges are its steps */
  mb r;
  single_model(&r, 0, 10);
  unsigned tr = PTS(&r, "R", 2, 0, 2, 1, 5, 1, 5, 0);
  rule1(&r, 0, 0, 1, tr);
  r.vars[1].method = FZ_METHOD_LM;
  CLOSE(eval1(&r, 0.5), 2.0, 0.0);
  r.vars[1].method = FZ_METHOD_RM;
  CLOSE(eval1(&r, 0.5), 5.0, 0.0);
  r.vars[1].method = FZ_METHOD_COG;
  CLOSE(eval1(&r, 0.5), 3.5, 1e-14);
}

/* (-2,0)(2,1)(6,0) on the range [0,10] is integrated over [0,6] only:
 * [0,2] from .5 to 1: area 1.5, moment int x (x+2)/4 = 5/3;
 * [2,6] area 2, centroid 10/3, moment 20/3.  COG = (25/3) / 3.5 = 50/21. */
static void test_range_clip(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned t = PTS(&b, "T", -2, 0, 2, 1, 6, 0);
  rule1(&b, 0, 0, 1, t);
  CLOSE(eval1(&b, 1.0), 50.0 / 21.0, 1e-14);
  /* a left shoulder (0,1)(4,0) extends with 1 to the left of the range: on
   * [-2, 4] the aggregate is 1 on [-2,0] then 1 - x/4: area 2 + 2,
   * moment -2 + 8/3 - ... : int_{-2}^0 x = -2, int_0^4 x(1-x/4) = 8 - 16/3,
   * COG = (-2 + 8/3) / 4 = 1/6 */
  mb s;
  single_model(&s, -2, 4);
  unsigned ts = PTS(&s, "S", 0, 1, 4, 0);
  rule1(&s, 0, 0, 1, ts);
  CLOSE(eval1(&s, 1.0), 1.0 / 6.0, 1e-14);
}

/* Defaults: no rule fires (x = 0), or the fired term lies outside the
 * range (zero area): DEFAULT value, NaN, or NC (keep out[] as passed). */
static void test_defaults(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned t = PTS(&b, "T", 2, 0, 4, 1, 8, 0);
  unsigned far = PTS(&b, "F", 20, 0, 21, 1, 22, 0);
  rule1(&b, 0, 0, 1, t);
  b.vars[1].default_kind = FZ_DEFAULT_VALUE;
  b.vars[1].default_value = 7.0;
  double x = 0.0;
  CLOSE(eval_opt(&b, NULL, &x, -1.0), 7.0, 0.0);
  b.vars[1].default_kind = FZ_DEFAULT_NAN;
  ASSERT(isnan(eval_opt(&b, NULL, &x, -1.0)));
  b.vars[1].default_kind = FZ_DEFAULT_NC;
  CLOSE(eval_opt(&b, NULL, &x, 3.25), 3.25, 0.0);
  /* zero area */
  b.concls[0].term = (uint16_t)far;
  b.vars[1].default_kind = FZ_DEFAULT_VALUE;
  x = 1.0;
  CLOSE(eval_opt(&b, NULL, &x, -1.0), 7.0, 0.0);
  b.vars[1].method = FZ_METHOD_LM;
  CLOSE(eval_opt(&b, NULL, &x, -1.0), 7.0, 0.0);
  /* NaN input: DEFAULT (NC keeps) */
  b.concls[0].term = (uint16_t)t;
  x = (double)NAN;
  CLOSE(eval_opt(&b, NULL, &x, -1.0), 7.0, 0.0);
  b.vars[1].default_kind = FZ_DEFAULT_NC;
  CLOSE(eval_opt(&b, NULL, &x, 4.5), 4.5, 0.0);
}

/* Inputs are clamped to their range: x = 5 acts as x = 1, x = -3 as 0. */
static void test_clamp(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned t = PTS(&b, "T", 0, 0, 2, 1, 4, 1, 10, 0);
  rule1(&b, 0, 0, 1, t);
  b.vars[1].default_kind = FZ_DEFAULT_VALUE;
  b.vars[1].default_value = -5.0;
  CLOSE(eval1(&b, 5.0), eval1(&b, 1.0), 0.0);
  CLOSE(eval1(&b, -3.0), -5.0, 0.0);
}

static void test_norms(void) {
  CLOSE(fz_tnorm_apply(FZ_TNORM_MIN, 0.3, 0.6), 0.3, 0.0);
  CLOSE(fz_tnorm_apply(FZ_TNORM_PROD, 0.3, 0.6), 0.18, 1e-15);
  CLOSE(fz_tnorm_apply(FZ_TNORM_BDIF, 0.3, 0.6), 0.0, 0.0);
  CLOSE(fz_tnorm_apply(FZ_TNORM_BDIF, 0.7, 0.6), 0.3, 1e-15);
  CLOSE(fz_tnorm_apply(FZ_TNORM_EPROD, 0.3, 0.6), 0.18 / 1.28, 1e-15);
  CLOSE(fz_tnorm_apply(FZ_TNORM_HPROD, 0.3, 0.6), 0.25, 1e-15);
  CLOSE(fz_tnorm_apply(FZ_TNORM_HPROD, 0.0, 0.0), 0.0, 0.0);
  CLOSE(fz_tnorm_apply(FZ_TNORM_DPROD, 1.0, 0.6), 0.6, 0.0);
  CLOSE(fz_tnorm_apply(FZ_TNORM_DPROD, 0.3, 1.0), 0.3, 0.0);
  CLOSE(fz_tnorm_apply(FZ_TNORM_DPROD, 0.3, 0.6), 0.0, 0.0);
  CLOSE(fz_tnorm_apply(FZ_TNORM_NMIN, 0.7, 0.6), 0.6, 0.0);
  CLOSE(fz_tnorm_apply(FZ_TNORM_NMIN, 0.3, 0.6), 0.0, 0.0);
  CLOSE(fz_snorm_apply(FZ_SNORM_MAX, 0.3, 0.6), 0.6, 0.0);
  CLOSE(fz_snorm_apply(FZ_SNORM_ASUM, 0.3, 0.6), 0.72, 1e-15);
  CLOSE(fz_snorm_apply(FZ_SNORM_BSUM, 0.3, 0.6), 0.9, 1e-15);
  CLOSE(fz_snorm_apply(FZ_SNORM_BSUM, 0.7, 0.6), 1.0, 0.0);
  CLOSE(fz_snorm_apply(FZ_SNORM_ESUM, 0.3, 0.6), 0.9 / 1.18, 1e-15);
  CLOSE(fz_snorm_apply(FZ_SNORM_HSUM, 0.3, 0.6), 0.54 / 0.82, 1e-15);
  CLOSE(fz_snorm_apply(FZ_SNORM_HSUM, 1.0, 1.0), 1.0, 0.0);
  CLOSE(fz_snorm_apply(FZ_SNORM_DSUM, 0.0, 0.6), 0.6, 0.0);
  CLOSE(fz_snorm_apply(FZ_SNORM_DSUM, 0.3, 0.6), 1.0, 0.0);
  CLOSE(fz_snorm_apply(FZ_SNORM_NMAX, 0.3, 0.6), 0.6, 0.0);
  CLOSE(fz_snorm_apply(FZ_SNORM_NMAX, 0.7, 0.6), 1.0, 0.0);
  CLOSE(fz_snorm_apply(FZ_SNORM_NSUM, 0.3, 0.6), 0.9, 1e-15);
  CLOSE(fz_snorm_apply(FZ_SNORM_NSUM, 0.7, 0.6), 1.0, 0.0);
  CLOSE(fz_hedge_apply(FZ_HEDGE_NOT, 0.25), 0.75, 0.0);
  CLOSE(fz_hedge_apply(FZ_HEDGE_VERY, 0.25), 0.0625, 0.0);
  CLOSE(fz_hedge_apply(FZ_HEDGE_SOMEWHAT, 0.81), 0.9, 1e-15);
  CLOSE(fz_hedge_apply(FZ_HEDGE_EXTREMELY, 0.25), 0.125, 0.0);
  CLOSE(fz_hedge_apply(FZ_HEDGE_EXTREMELY, 0.75), 0.875, 0.0);
  CLOSE(fz_hedge_apply(FZ_HEDGE_SELDOM, 0.32), 0.4, 1e-15);
  CLOSE(fz_hedge_apply(FZ_HEDGE_SELDOM, 0.68), 0.6, 1e-15);
  CLOSE(fz_hedge_apply(FZ_HEDGE_ANY, 0.3), 1.0, 0.0);
}

/* Premise code: AND/OR per block, NOT, hedges, weights.  Two inputs with
 * ramps: a = .3, b = .6.  (a AND NOT b) OR very b with MIN/MAX:
 * max(min(.3, .4), .36) = .36; times weight .5 = .18. */
static void test_premise(void) {
  mb b;
  mb_init(&b);
  mb_var(&b, "a", FZ_VAR_INPUT, 0, 1);
  unsigned ta = PTS(&b, "up", 0, 0, 1, 1);
  mb_var(&b, "b", FZ_VAR_INPUT, 0, 1);
  unsigned tb = PTS(&b, "up", 0, 0, 1, 1);
  mb_var(&b, "y", FZ_VAR_OUTPUT, 0, 1);
  unsigned ty = PTS(&b, "T", 0, 0, 1, 1);
  int very = FZ_HEDGE_VERY;
  rule_begin(&b, 0.5);
  code_term(&b, 0, ta, 0, NULL);
  code_term(&b, 1, tb, 0, NULL);
  code_op(&b, FZ_OP_NOT);
  code_op(&b, FZ_OP_AND);
  code_term(&b, 1, tb, 1, &very);
  code_op(&b, FZ_OP_OR);
  concl(&b, 2, ty, 0, NULL);
  rule_end(&b);
  double in[2] = {0.3, 0.6};
  CLOSE(fz_rule_degree(&b.m, 0, in), 0.36, 1e-15);
  b.blocks[0].and_op = FZ_TNORM_PROD;
  b.blocks[0].or_op = FZ_SNORM_ASUM;
  /* .3 * .4 = .12; .12 + .36 - .0432 = .4368 */
  CLOSE(fz_rule_degree(&b.m, 0, in), 0.4368, 1e-15);
  /* the output T = ramp clipped at .18: area .5 - .18^2/2 = .4838;
   * moment = int_0^.18 x^2 + .18 (1 - .18^2)/2 = .18^3/3 + .09 (1 - .0324) */
  b.blocks[0].and_op = FZ_TNORM_MIN;
  b.blocks[0].or_op = FZ_SNORM_MAX;
  double area = 0.18 * 1.0 - 0.18 * 0.18 / 2.0;
  double mom = 0.18 * 0.18 * 0.18 / 3.0 + 0.09 * (1.0 - 0.0324);
  CLOSE(eval_opt(&b, NULL, in, -1), mom / area, 1e-14);
}

/* fuzzylite 6 applies a consequent's hedges to the activation degree:
 * `y IS very T` fired at .6 clips T at .36. */
static void test_hedged_consequent(void) {
  mb b, c;
  single_model(&b, 0, 10);
  unsigned t = PTS(&b, "T", 0, 0, 2, 1, 4, 1, 10, 0);
  int very = FZ_HEDGE_VERY;
  rule_begin(&b, 1.0);
  code_term(&b, 0, 0, 0, NULL);
  concl(&b, 1, t, 1, &very);
  rule_end(&b);
  single_model(&c, 0, 10);
  unsigned t2 = PTS(&c, "T", 0, 0, 2, 1, 4, 1, 10, 0);
  rule1(&c, 0, 0, 1, t2);
  CLOSE(eval1(&b, 0.6), eval1(&c, 0.36), 1e-15);
}

/* Chained rules: a premise on an output reads the degree its term has been
 * fired with so far (fuzzylite).  Rule 1 fires P.hi with x = .7; rule 2
 * `IF p IS hi THEN q IS T` fires q's T with .7 too. */
static void test_chained(void) {
  mb b;
  mb_init(&b);
  mb_var(&b, "x", FZ_VAR_INPUT, 0, 1);
  PTS(&b, "up", 0, 0, 1, 1);
  mb_var(&b, "q", FZ_VAR_OUTPUT, 0, 10);
  unsigned tq = PTS(&b, "T", 0, 0, 2, 1, 4, 1, 10, 0);
  mb_var(&b, "p", FZ_VAR_OUTPUT, 0, 1);
  unsigned tp = PTS(&b, "hi", 0, 0, 1, 1);
  rule1(&b, 0, 0, 2, tp);
  rule1(&b, 2, tp, 1, tq);
  mb c;
  single_model(&c, 0, 10);
  unsigned t2 = PTS(&c, "T", 0, 0, 2, 1, 4, 1, 10, 0);
  rule1(&c, 0, 0, 1, t2);
  CLOSE(eval1(&b, 0.7), eval1(&c, 0.7), 1e-15);
}

/* Gaussian output (mean 3, sigma 1) fully fired on [0, 10]: the centroid is
 * the mean of the normal truncated to [0, 10]:
 *   3 + (phi(-3) - phi(7)) / (Phi(7) - Phi(-3)).
 * Clipped at .5 (MIN): the plateau is |x - 3| <= s = sqrt(2 ln 2), and the
 * shape is symmetric about 3 inside [0, 6]; on [6, 10] it adds the tail:
 * by symmetry the centroid is 3 + tail moment about 3 / area, with
 * tail = int_6^10 (x-3) g = phi(3) - phi(7) in units sqrt(2 pi). */
static double Phi(double z) { return 0.5 * (1.0 + erf(z / sqrt(2.0))); }
static double phi(double z) { return exp(-0.5 * z * z); } /* unnormalised */

static void test_gaussian(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned t = SHAPE(&b, "G", FZ_SHAPE_GAUSSIAN, 3.0, 1.0);
  rule1(&b, 0, 0, 1, t);
  double sq = sqrt(2.0 * 3.14159265358979323846);
  double want = 3.0 + (phi(-3.0) - phi(7.0)) / (sq * (Phi(7.0) - Phi(-3.0)));
  CLOSE(eval1(&b, 1.0), want, 1e-10 * want);
  /* clipped at .5: area = 2 s * .5 + 2 * sq * (Phi(-s) - Phi(-3)) over
   * [0, 3 - s] and [3 + s, 6] (same by symmetry) + sq (Phi(7) - Phi(3))
   * over [6, 10]; moment about 3 only from [6, 10]: phi(3) - phi(7) */
  double s = sqrt(2.0 * log(2.0));
  double area = s + 2.0 * sq * (Phi(-s) - Phi(-3.0)) + sq * (Phi(7.0) - Phi(3.0));
  double mom = phi(3.0) - phi(7.0);
  CLOSE(eval1(&b, 0.5), 3.0 + mom / area, 1e-10 * 3.0);
  /* COA of the full Gaussian: Phi(b) - Phi(-3) = (Phi(7) - Phi(-3)) / 2 */
  b.vars[1].method = FZ_METHOD_COA;
  double target = Phi(-3.0) + 0.5 * (Phi(7.0) - Phi(-3.0));
  double got = eval1(&b, 1.0);
  CLOSE(Phi(got - 3.0), target, 1e-12);
  /* maxima of the clipped one: the plateau [3 - s, 3 + s] */
  b.vars[1].method = FZ_METHOD_LM;
  CLOSE(eval1(&b, 0.5), 3.0 - s, 1e-9);
  b.vars[1].method = FZ_METHOD_RM;
  CLOSE(eval1(&b, 0.5), 3.0 + s, 1e-9);
  b.vars[1].method = FZ_METHOD_MM;
  CLOSE(eval1(&b, 0.5), 3.0, 1e-9);
  b.vars[1].method = FZ_METHOD_MM; /* unclipped: the peak */
  CLOSE(eval1(&b, 1.0), 3.0, 1e-6);
}

/* Maxima of smooth shapes are the shapes' own: a flat-topped Bell (centre
 * 5, width 1, slope 8: 1 - mu < 1e-16 for |x - 5| < .1, so it rounds to 1
 * over a stretch) peaks at 5 alone; clipped at .5 its plateau is where
 * |x - 5| <= 1, the width.  A rising Sigmoid peaks at the range's end. */
static void test_smooth_maxima(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned t = SHAPE(&b, "B", FZ_SHAPE_BELL, 5.0, 1.0, 8.0);
  rule1(&b, 0, 0, 1, t);
  for (int meth = FZ_METHOD_LM; meth <= FZ_METHOD_MM; meth++) {
    b.vars[1].method = (uint8_t)meth;
    CLOSE(eval1(&b, 1.0), 5.0, 0.0);
  }
  b.vars[1].method = FZ_METHOD_LM;
  CLOSE(eval1(&b, 0.5), 4.0, 1e-12);
  b.vars[1].method = FZ_METHOD_RM;
  CLOSE(eval1(&b, 0.5), 6.0, 1e-12);
  mb g;
  single_model(&g, 0, 10);
  unsigned sg = SHAPE(&g, "S", FZ_SHAPE_SIGMOID, 3.0, 2.0);
  rule1(&g, 0, 0, 1, sg);
  g.vars[1].method = FZ_METHOD_LM;
  CLOSE(eval1(&g, 1.0), 10.0, 0.0);
  /* clipped at .5 from the inflection on: LM 3, RM 10, MM 6.5 */
  CLOSE(eval1(&g, 0.5), 3.0, 1e-12);
  g.vars[1].method = FZ_METHOD_MM;
  CLOSE(eval1(&g, 0.5), 6.5, 1e-12);
}

/* Sampled mode, by hand: T = (0,0)(1.2,1)(4,0) on [0,4], N = 4.
 * midpoint x = .5 1.5 2.5 3.5; left x = 0 1 2 3; edges x = 0 4/3 8/3 4. */
static double tri(double x) { return x <= 1.2 ? x / 1.2 : (4.0 - x) / 2.8; }

static void test_sampled(void) {
  mb b;
  single_model(&b, 0, 4);
  unsigned t = PTS(&b, "T", 0, 0, 1.2, 1, 4, 0);
  rule1(&b, 0, 0, 1, t);
  fz_options o = {FZ_CENTROID_SAMPLED, 4, FZ_SAMPLE_MIDPOINT, 0.0};
  double x = 1.0;
  double sw = tri(.5) + tri(1.5) + tri(2.5) + tri(3.5);
  double sxw = .5 * tri(.5) + 1.5 * tri(1.5) + 2.5 * tri(2.5) + 3.5 * tri(3.5);
  CLOSE(eval_opt(&b, &o, &x, -1), sxw / sw, 1e-15);
  o.rule = FZ_SAMPLE_LEFT;
  sw = tri(0) + tri(1) + tri(2) + tri(3);
  sxw = 1 * tri(1) + 2 * tri(2) + 3 * tri(3);
  CLOSE(eval_opt(&b, &o, &x, -1), sxw / sw, 1e-15);
  o.rule = FZ_SAMPLE_EDGES;
  sw = tri(0) + tri(4.0 / 3) + tri(8.0 / 3) + tri(4);
  sxw = 4.0 / 3 * tri(4.0 / 3) + 8.0 / 3 * tri(8.0 / 3);
  CLOSE(eval_opt(&b, &o, &x, -1), sxw / sw, 1e-15);
  /* fuzzylite's bisector on 4 midpoints: left .5 (a=tri(.5)=.4167), then
   * right 3.5 (.1786), right 2.5 (.5357, total .7143 > .4167), left 1.5:
   * la = .4167 + .8929, ra = .7143; result (la*2.5 + ra*1.5) / (la + ra) */
  o.rule = FZ_SAMPLE_MIDPOINT;
  b.vars[1].method = FZ_METHOD_COA;
  double la = tri(.5) + tri(1.5), ra = tri(3.5) + tri(2.5);
  CLOSE(eval_opt(&b, &o, &x, -1), (la * 2.5 + ra * 1.5) / (la + ra), 1e-15);
  /* the fuzzylite rule threshold: a degree of 1e-7 does not fire */
  b.vars[1].method = FZ_METHOD_COG;
  b.vars[1].default_kind = FZ_DEFAULT_VALUE;
  b.vars[1].default_value = 9;
  x = 1e-7;
  o.min_degree = 1e-6;
  CLOSE(eval_opt(&b, &o, &x, -1), 9.0, 0.0);
  x = 1e-6;
  ASSERT(eval_opt(&b, &o, &x, -1) != 9.0);
  x = 1e-7;
  ASSERT(eval_opt(&b, NULL, &x, -1) != 9.0);
}

/* Singletons: COGS = sum(w x) / sum(w); spikes at the same x accumulate.
 * Sugeno: WAVG of Constant 2 at .25 and Linear 3x + 1 at .75 (x = .75:
 * 3.25): (.5 + 2.4375) / 1 = 2.9375; WSUM the same here (weights sum 1). */
static void test_singletons_sugeno(void) {
  mb b;
  mb_init(&b);
  mb_var(&b, "x", FZ_VAR_INPUT, 0, 1);
  unsigned up = PTS(&b, "up", 0, 0, 1, 1);
  unsigned dn = PTS(&b, "dn", 0, 1, 1, 0);
  mb_var(&b, "y", FZ_VAR_OUTPUT, 0, 10);
  unsigned s1 = SHAPE(&b, "s1", FZ_SHAPE_SINGLETON, 2.0);
  unsigned s2 = SHAPE(&b, "s2", FZ_SHAPE_SINGLETON, 8.0);
  rule1(&b, 0, up, 1, s1);
  rule1(&b, 0, dn, 1, s2);
  b.vars[1].method = FZ_METHOD_COGS;
  /* x = .75: (.75 * 2 + .25 * 8) / 1 = 3.5 */
  CLOSE(eval1(&b, 0.75), 3.5, 1e-15);
  b.vars[1].method = FZ_METHOD_COG; /* all singletons: as COGS */
  CLOSE(eval1(&b, 0.75), 3.5, 1e-15);

  mb s;
  mb_init(&s);
  mb_var(&s, "x", FZ_VAR_INPUT, 0, 1);
  unsigned sup = PTS(&s, "up", 0, 0, 1, 1);
  unsigned sdn = PTS(&s, "dn", 0, 1, 1, 0);
  mb_var(&s, "y", FZ_VAR_OUTPUT, 0, 10);
  unsigned c2 = SHAPE(&s, "c", FZ_SHAPE_CONSTANT, 2.0);
  unsigned lin = SHAPE(&s, "l", FZ_SHAPE_LINEAR, 3.0, 1.0);
  rule1(&s, 0, sdn, 1, c2);
  rule1(&s, 0, sup, 1, lin);
  s.vars[1].method = FZ_METHOD_WAVG;
  CLOSE(eval1(&s, 0.75), 0.25 * 2 + 0.75 * 3.25, 1e-15);
  s.vars[1].method = FZ_METHOD_WSUM;
  CLOSE(eval1(&s, 0.75), 0.25 * 2 + 0.75 * 3.25, 1e-15);
}

/* Membership of the smooth shapes at a few points, from their formulas. */
static void test_shapes(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned g = SHAPE(&b, "g", FZ_SHAPE_GAUSSIAN, 5.0, 2.0);
  unsigned bell = SHAPE(&b, "b", FZ_SHAPE_BELL, 5.0, 2.0, 3.0);
  unsigned ss = SHAPE(&b, "s", FZ_SHAPE_SSHAPE, 2.0, 6.0);
  unsigned zs = SHAPE(&b, "z", FZ_SHAPE_ZSHAPE, 2.0, 6.0);
  unsigned pi = SHAPE(&b, "p", FZ_SHAPE_PISHAPE, 1.0, 3.0, 6.0, 8.0);
  unsigned co = SHAPE(&b, "c", FZ_SHAPE_COSINE, 5.0, 4.0);
  unsigned cc = SHAPE(&b, "cc", FZ_SHAPE_CONCAVE, 2.0, 6.0);
  unsigned cd = SHAPE(&b, "cd", FZ_SHAPE_CONCAVE, 6.0, 2.0);
  unsigned sp = SHAPE(&b, "sp", FZ_SHAPE_SPIKE, 5.0, 2.0);
  unsigned sd = SHAPE(&b, "sd", FZ_SHAPE_SIGMOIDDIFFERENCE, 3.0, 2.0, 4.0, 7.0);
  unsigned spr = SHAPE(&b, "spr", FZ_SHAPE_SIGMOIDPRODUCT, 3.0, 2.0, -4.0, 7.0);
  unsigned gp = SHAPE(&b, "gp", FZ_SHAPE_GAUSSIANPRODUCT, 4.0, 1.0, 6.0, 2.0);
  unsigned pts = PTS(&b, "pts", 1, 0, 2, 1, 2, 0.5, 3, 0.5);
  const fz_model *m = &b.m;
  CLOSE(fz_membership(m, g, 7.0, NULL), exp(-0.5), 1e-15);
  CLOSE(fz_membership(m, bell, 7.0, NULL), 0.5, 1e-15);
  CLOSE(fz_membership(m, bell, 6.0, NULL), 1.0 / (1.0 + pow(0.5, 6.0)), 1e-15);
  CLOSE(fz_membership(m, ss, 3.0, NULL), 2.0 * 0.25 * 0.25, 1e-15);
  CLOSE(fz_membership(m, ss, 5.0, NULL), 1.0 - 2.0 * 0.25 * 0.25, 1e-15);
  CLOSE(fz_membership(m, zs, 3.0, NULL), 1.0 - 2.0 * 0.25 * 0.25, 1e-15);
  CLOSE(fz_membership(m, zs, 7.0, NULL), 0.0, 0.0);
  CLOSE(fz_membership(m, pi, 2.0, NULL), 0.5, 1e-15);
  CLOSE(fz_membership(m, pi, 4.0, NULL), 1.0, 0.0);
  CLOSE(fz_membership(m, pi, 7.5, NULL), 2.0 * 0.25 * 0.25, 1e-15);
  CLOSE(fz_membership(m, co, 6.0, NULL), 0.5, 1e-15);
  CLOSE(fz_membership(m, co, 7.5, NULL), 0.0, 0.0);
  CLOSE(fz_membership(m, cc, 4.0, NULL), 2.0 / 3.0, 1e-16); /* (6-2)/(12-2-4) */
  CLOSE(fz_membership(m, cc, 7.0, NULL), 1.0, 0.0);
  CLOSE(fz_membership(m, cd, 4.0, NULL), 2.0 / 3.0, 1e-16); /* (6-2)/(6-4+4) */
  CLOSE(fz_membership(m, sp, 6.0, NULL), exp(-5.0), 1e-15);
  CLOSE(fz_membership(m, sd, 5.0, NULL),
       fabs(1.0 / (1.0 + exp(-4.0)) - 1.0 / (1.0 + exp(8.0))), 1e-15);
  CLOSE(fz_membership(m, spr, 5.0, NULL),
       1.0 / (1.0 + exp(-4.0)) / (1.0 + exp(-8.0)), 1e-15);
  CLOSE(fz_membership(m, gp, 5.0, NULL), 1.0, 0.0);
  CLOSE(fz_membership(m, gp, 3.0, NULL), exp(-0.5), 1e-15);
  CLOSE(fz_membership(m, gp, 8.0, NULL), exp(-0.5), 1e-15);
  CLOSE(fz_membership(m, pts, 0.0, NULL), 0.0, 0.0);   /* left of the first */
  CLOSE(fz_membership(m, pts, 1.5, NULL), 0.5, 0.0);
  CLOSE(fz_membership(m, pts, 2.0, NULL), 1.0, 0.0);   /* step: the larger */
  CLOSE(fz_membership(m, pts, 9.0, NULL), 0.5, 0.0);   /* right of the last */
}

/* Random piecewise-linear models: the exact COG and COA against 400000
 * midpoint samples of the same aggregate.  The sums converge to the
 * integrals (the error is about a sample width where the aggregate jumps),
 * so this only catches gross mistakes of the envelope walk, but on shapes
 * nobody drew by hand: steps, shoulders, terms outside the range, ties. */
static unsigned long rng_state = 12345;
static double rnd(void) { /* uniform [0, 1) */
  rng_state = rng_state * 6364136223846793005UL + 1442695040888963407UL;
  return (double)(rng_state >> 11) / 9007199254740992.0;
}

static void test_random_pl(void) {
  int worse = 0;
  for (int trial = 0; trial < 60; trial++) {
    mb b;
    mb_init(&b);
    mb_var(&b, "x", FZ_VAR_INPUT, 0, 1);
    int nt = 1 + (int)(rnd() * 4);
    unsigned deg[4];
    for (int i = 0; i < nt; i++) {
      double d = rnd() < 0.2 ? 1.0 : 0.05 + 0.95 * rnd();
      deg[i] = PTS(&b, "d", 0, d, 1, d);
    }
    mb_var(&b, "y", FZ_VAR_OUTPUT, 0, 10);
    for (int i = 0; i < nt; i++) {
      double p[10];
      int np = 2 + (int)(rnd() * 4);
      double x = -2 + 6 * rnd();
      for (int k = 0; k < np; k++) {
        p[2 * k] = x;
        p[2 * k + 1] = rnd() < 0.3 ? (rnd() < 0.5 ? 0.0 : 1.0) : rnd();
        x += rnd() < 0.15 ? 0.0 : 4 * rnd(); /* some vertical steps */
      }
      unsigned t = mb_term(&b, "T", FZ_SHAPE_POINTS, 2 * np, p);
      rule1(&b, 0, deg[i], 1, t);
    }
    b.blocks[0].act = rnd() < 0.5 ? FZ_TNORM_MIN : FZ_TNORM_PROD;
    b.vars[1].accu = rnd() < 0.5 ? FZ_SNORM_MAX : FZ_SNORM_BSUM;
    fz_options o = {FZ_CENTROID_SAMPLED, 400000, FZ_SAMPLE_MIDPOINT, 0.0};
    for (int meth = 0; meth < 2; meth++) {
      b.vars[1].method = meth ? FZ_METHOD_COA : FZ_METHOD_COG;
      double x = 0.5, e = eval_opt(&b, NULL, &x, -1), sm = eval_opt(&b, &o, &x, -1);
      if (isnan(e) != isnan(sm) || fabs(e - sm) > 1e-4) { /* seen: 1.5e-5 */
        worse++;
        fprintf(stderr, "random model %d (%s): exact %.9g, sampled %.9g\n", trial,
                meth ? "COA" : "COG", e, sm);
      }
    }
  }
  ASSERT(worse == 0);
}

/* Workspace: too small is refused. */
static void test_workspace(void) {
  mb b;
  single_model(&b, 0, 10);
  unsigned t = PTS(&b, "T", 2, 0, 4, 1, 8, 0);
  rule1(&b, 0, 0, 1, t);
  unsigned char ws[4096];
  double in = 1.0, out = 0.0;
  size_t need = fz_workspace_size(&b.m);
  ASSERT(need > 0 && need <= sizeof ws);
  ASSERT(fz_eval(&b.m, NULL, &in, &out, ws, need - 1) == -1);
  ASSERT(fz_eval(&b.m, NULL, &in, &out, ws + 1, need) == 0); /* misaligned is fine */
  CLOSE(out, 14.0 / 3.0, 1e-14);
}

/* ------------------------------------------------ scale, bounds (issue 15) */

static const fz_options sampled_rules[3] = {{FZ_CENTROID_SAMPLED, 100, FZ_SAMPLE_MIDPOINT, 0},
                                            {FZ_CENTROID_SAMPLED, 1000, FZ_SAMPLE_LEFT, 0},
                                            {FZ_CENTROID_SAMPLED, 101, FZ_SAMPLE_EDGES, 0}};

/* Issue 15 item 2, the hang: RANGE +-1e160 with Gaussians at +-5e159, sigma
 * 1e159.  The moments overflowed, inf - inf failed every tolerance, quad
 * split every panel to depth 50.  Scaled, it is the model on +-1 (means
 * +-0.5, sigma 0.1) times 1e160, to the quadrature's tolerance (the two
 * scale by 2^-532 and 2^-1, so their roundings differ). */
static void gauss_pair(mb *b, double s, int act) {
  single_model(b, -s, s);
  b->blocks[0].act = (uint8_t)act;
  unsigned ga = SHAPE(b, "a", FZ_SHAPE_GAUSSIAN, -0.5 * s, 0.1 * s);
  unsigned gb = SHAPE(b, "b", FZ_SHAPE_GAUSSIAN, 0.5 * s, 0.1 * s);
  PTS(b, "down", 0, 1, 1, 0);
  b->vars[0].nterms = 2; /* `down` is the input's second term */
  b->terms[3].var = 0;
  rule1(b, 0, 3, 1, ga);
  rule1(b, 0, 0, 1, gb);
}

static void test_huge_range_smooth(void) {
  mb big, unit;
  for (int act = FZ_TNORM_MIN; act <= FZ_TNORM_PROD; act++)
    for (int method = FZ_METHOD_COG; method <= FZ_METHOD_COA; method += FZ_METHOD_COA - FZ_METHOD_COG) {
      gauss_pair(&big, 1e160, act);
      gauss_pair(&unit, 1.0, act);
      big.vars[1].method = unit.vars[1].method = (uint8_t)method;
      for (double x = 0.0; x <= 1.0; x += 0.125) {
        double y = eval1(&big, x), u = eval1(&unit, x);
        ASSERT(isfinite(y) && y >= -1e160 && y <= 1e160);
        CLOSE(y / 1e160, u, 1e-10);
      }
      CLOSE(eval1(&big, 0.25), -eval1(&big, 0.75), 1e-10 * 1e160);
    }
}

/* Item 9: an exact COG of triangles on +-1e155 and on +-1e308 gave +-inf
 * or NaN (the trapezoid moments overflow), the sampled modes on +-1e308
 * the DEFAULT (the sample step is inf).  Now each is the model on +-1 times
 * the range, in every mode. */
static void tri_pair(mb *b, double s) {
  single_model(b, -s, s);
  unsigned ta = PTS(b, "a", -s, 0, -0.5 * s, 1, 0, 0);
  unsigned tb = PTS(b, "b", 0, 0, 0.5 * s, 1, s, 0);
  PTS(b, "down", 0, 1, 1, 0);
  b->vars[0].nterms = 2;
  b->terms[3].var = 0;
  rule1(b, 0, 3, 1, ta);
  rule1(b, 0, 0, 1, tb);
  b->vars[1].default_kind = FZ_DEFAULT_VALUE;
  b->vars[1].default_value = 0.0;
}

static void test_huge_range_pl(void) {
  static const double scales[] = {1e155, 1e300, 1e308};
  mb big, unit;
  tri_pair(&unit, 1.0);
  for (unsigned k = 0; k < sizeof scales / sizeof *scales; k++) {
    double s = scales[k];
    tri_pair(&big, s);
    for (int mode = -1; mode < 3; mode++) {
      const fz_options *o = mode < 0 ? NULL : &sampled_rules[mode];
      for (double x = 0.0; x <= 1.0; x += 0.25) {
        double y = eval_opt(&big, o, &x, -1.0), u = eval_opt(&unit, o, &x, -1.0);
        ASSERT(isfinite(y) && y >= -s && y <= s);
        CLOSE(y / s, u, 1e-12);
      }
    }
  }
}

/* Scaling is by a power of two, so it changes no bit where nothing
 * overflowed before: the Bell model on [-5, 5] and on [-5, 5] * 2^40 give
 * results that differ by exactly 2^40, COG and COA. */
static void test_scale_is_exact(void) {
  for (int method = FZ_METHOD_COG; method <= FZ_METHOD_COA; method++) {
    if (method == FZ_METHOD_COGS) continue;
    double y[2];
    for (int k = 0; k < 2; k++) {
      double s = k ? ldexp(1.0, 40) : 1.0;
      mb b;
      single_model(&b, -5 * s, 5 * s);
      unsigned t1 = SHAPE(&b, "n", FZ_SHAPE_BELL, -1.67 * s, 1.67 * s, 8);
      unsigned t2 = SHAPE(&b, "p", FZ_SHAPE_BELL, 3 * s, 1.67 * s, 8);
      PTS(&b, "down", 0, 1, 1, 0);
      b.vars[0].nterms = 2;
      b.terms[3].var = 0;
      rule1(&b, 0, 3, 1, t1);
      rule1(&b, 0, 0, 1, t2);
      b.vars[1].method = (uint8_t)method;
      y[k] = eval1(&b, 0.3);
    }
    ASSERT(y[1] == ldexp(y[0], 40));
  }
}

/* Item 9: Linear 1e308 1e308 (1e308 x + 1e308) overflowed to inf at x = 1:
 * now the RANGE's end; below that the value itself, also beyond RANGE (a
 * weighted average of Sugeno terms is not bounded by it, as in fuzzylite).
 * And 1e308 x0 - 1e308 x1 at x0 = x1 = 10 is 0, not inf - inf. */
static void test_linear_overflow(void) {
  mb b;
  single_model(&b, -1e308, 1e308);
  b.vars[1].method = FZ_METHOD_WAVG;
  b.vars[1].default_kind = FZ_DEFAULT_VALUE;
  b.vars[1].default_value = -7.0;
  unsigned t = SHAPE(&b, "lin", FZ_SHAPE_LINEAR, 1e308, 1e308);
  rule1(&b, 0, 0, 1, t);
  CLOSE(eval1(&b, 0.5), 1.5e308, 1e294);
  ASSERT(eval1(&b, 1.0) == 1e308);
  b.vars[1].method = FZ_METHOD_WSUM;
  ASSERT(eval1(&b, 1.0) == 1e308);
  b.vars[1].min = -1;
  b.vars[1].max = 1;
  b.vars[1].method = FZ_METHOD_COGS; /* as point values: outside the range, not counted */
  ASSERT(eval1(&b, 1.0) == -7.0);

  mb d;
  mb_init(&d);
  mb_var(&d, "x0", FZ_VAR_INPUT, 0, 10);
  PTS(&d, "up", 0, 0, 10, 1);
  mb_var(&d, "x1", FZ_VAR_INPUT, 0, 10);
  PTS(&d, "any", 0, 1, 10, 1);
  mb_var(&d, "y", FZ_VAR_OUTPUT, -1, 1);
  d.vars[2].method = FZ_METHOD_WAVG;
  d.vars[2].default_kind = FZ_DEFAULT_VALUE;
  d.vars[2].default_value = -7.0;
  unsigned dt = SHAPE(&d, "diff", FZ_SHAPE_LINEAR, 1e308, -1e308);
  rule1(&d, 0, 0, 2, dt);
  double in[2] = {10, 10};
  ASSERT(eval_opt(&d, NULL, in, -1.0) == 0.0);
}

/* Work is bounded: a Bell whose slope is NaN makes every panel NaN, which
 * no tolerance accepts; the quadrature stops at its panel budget and the
 * output takes its DEFAULT, quickly, in every method and ACCU. */
static void test_nan_shape_is_bounded(void) {
  mb b;
  single_model(&b, 0, 10);
  b.vars[1].default_kind = FZ_DEFAULT_VALUE;
  b.vars[1].default_value = 3.0;
  unsigned t = SHAPE(&b, "bad", FZ_SHAPE_BELL, 5, 2, (double)NAN);
  rule1(&b, 0, 0, 1, t);
  clock_t t0 = clock();
  for (int method = FZ_METHOD_COG; method <= FZ_METHOD_MM; method++)
    for (int accu = FZ_SNORM_MAX; accu <= FZ_SNORM_ASUM; accu++) {
      if (method == FZ_METHOD_COGS) continue;
      b.vars[1].method = (uint8_t)method;
      b.vars[1].accu = (uint8_t)accu;
      double y = eval1(&b, 0.7);
      ASSERT(y == 3.0 || (y >= 0.0 && y <= 10.0));
    }
  double secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
  ASSERT(secs < 5.0);
}

int main(void) {
  test_triangle();
  test_clipped_trapezoid();
  test_overlap_max();
  test_prod();
  test_bsum();
  test_asum();
  test_snorm_disjoint();
  test_coa();
  test_maxima();
  test_range_clip();
  test_defaults();
  test_clamp();
  test_norms();
  test_premise();
  test_hedged_consequent();
  test_chained();
  test_gaussian();
  test_smooth_maxima();
  test_sampled();
  test_singletons_sugeno();
  test_shapes();
  test_random_pl();
  test_workspace();
  test_huge_range_smooth();
  test_huge_range_pl();
  test_scale_is_exact();
  test_linear_overflow();
  test_nan_shape_is_bounded();
  return check_summary("fz_eval_test");
}
