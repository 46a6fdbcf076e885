/* fz_eval.c: the exact reference evaluator over a flat model (fz_eval.h).
 *
 * Mamdani inference as fuzzylite 6 does it, rule by rule and block by block:
 * each rule's premise degree comes from its postfix code, times its weight;
 * a rule whose degree is 0 (or below fz_options.min_degree) does not fire;
 * each subconclusion appends an activation (output term, degree after the
 * subconclusion's hedges, the block's ACT) to a list; a premise that names
 * an output reads the degree its term has been fired with so far, folded
 * with the output's ACCU (fuzzylite's chained rules).  Then every output is
 * defuzzified over its RANGE, the terms clipped to it:
 *
 *   what                                        how
 *   POINTS terms (Triangle, Trapezoid,          exact: the range is cut at every
 *   Rectangle, Ramp, Discrete, point lists),    breakpoint and clip crossing; in each
 *   ACT MIN or PROD, ACCU MAX, BSUM or NSUM     interval every term is a line, the
 *   (NSUM folds pairwise to BSUM):              aggregate their upper envelope (MAX)
 *   COG, COA, LM, RM, MM                        or capped sum (BSUM); each linear
 *                                               piece is integrated in closed form,
 *                                               COA solves the quadratic on its piece
 *   smooth shapes (Gaussian, Bell, Sigmoid...), adaptive Gauss-Kronrod 7/15, split at
 *   or another ACT (BDIF, EPROD, HPROD, DPROD,  the shapes' landmarks, clip crossings
 *   NMIN) or ACCU (ASUM, ESUM, HSUM, DSUM,      and envelope kinks, a panel accepted
 *   NMAX): COG, COA                             when Kronrod and Gauss agree to 1e-13
 *                                               of the height per unit length; COA by
 *                                               Newton on the running area
 *   smooth shapes under ACCU MAX: LM, RM, MM    exact from each shape's own peak (a
 *                                               point or an interval) and its clip
 *                                               plateau's edges (bisected to the bit);
 *                                               SigmoidDifference, SigmoidProduct, a
 *                                               GaussianProduct with meanA > meanB,
 *                                               POINTS among smooth terms: numeric
 *   other ACCU with smooth shapes: LM, RM, MM   numeric: 64 samples per split
 *                                               interval, golden-section refinement,
 *                                               plateau edges bisected
 *   singletons (and COG over only singletons,   exact sums: COGS = sum(w x)/sum(w),
 *   Constant or Linear terms), COGS, WAVG,      spikes at one x accumulated with ACCU;
 *   WSUM                                        monotonic terms stand for the x where
 *                                               they reach their degree (Tsukamoto)
 *
 * MM is the middle of the first (leftmost) maximal plateau, as fuzzylite's
 * MeanOfMaximum; LM/RM the first/last x where the aggregate is maximal.
 * Consequent hedges apply to the degree (fuzzylite 6), so they keep a term
 * piecewise linear.  FZ_CENTROID_SAMPLED reproduces the sampling peers
 * instead; with midpoint samples it is fuzzylite 6's algorithm, including
 * the 1e-6 tolerance of its comparisons in Bisector and the maxima; with
 * fz_options.min_degree = 1e-6 (the threshold below which fuzzylite fires
 * no rule) its numbers come out digit for digit.  With left or edge samples
 * comparisons are exact and MM is the mean of every maximal sample (MATLAB),
 * except that a model read in the jfuzzylogic dialect steps x += dx and
 * takes jFuzzyLogic's COA, LM, RM and MM arithmetic (jfl_sampled).  In the
 * fuzzylite dialect Tsukamoto values follow fuzzylite 6.0 (fl6_inverse).
 * FUNCTION terms are evaluated as written (function_mu), as shapes by
 * quadrature and as Takagi-Sugeno values at their activation degree.
 *
 * Scaled before it is integrated.  Every x inside the defuzzifier is in
 * units of sc = 2^e, with 2^e the power of two at or above the larger of
 * |min| and |max| of the output's RANGE, so the range lies in [-1, 1]; every
 * height is multiplied by ys = 2^k >= 1, so the highest activation lies in
 * [0.5, 1].  Powers of two scale exactly, so where nothing overflowed or
 * went subnormal before, every number comes out bit for bit as it would
 * unscaled; where something did (a RANGE of +-1e160 and beyond, a rule
 * degree of 1e-310) areas and moments stay finite and precise.  An output
 * is always within its RANGE (or, without one, finite), or its DEFAULT.
 *
 * Bounded work and stack.  There is no recursion: the adaptive quadrature
 * keeps the right halves it has still to do on a fixed stack of QUAD_DEPTH
 * entries (the depth is capped), and gives up refining after QUAD_PANELS
 * panels per interval; every bisection and search has a fixed iteration
 * cap.  The largest frame is quad's (QUAD_DEPTH * 9 bytes and a few
 * doubles); tests/fz_eval_strict.sh measures the worst call chain from
 * gcc's -fcallgraph-info: 2376 bytes on x86-64 at -O2, 2128 on Cortex-M0
 * and 2152 on M4F at -Os (it was ~9.6 KB on M0, quad recursing 50 deep);
 * the float build 1688, 1288 and 1272.
 *
 * Freestanding: no heap, no stdio, no static mutable state.  Everything that
 * varies per call lives in the caller's workspace, laid out by ws_layout().
 * It compiles clean under -std=c99 -Wall -Wextra -Wpedantic -Wconversion
 * -Wsign-conversion -Wshadow -Wfloat-equal -Wcast-qual -Wvla -Wundef
 * -Wdouble-promotion with gcc and clang (tests/fz_eval_strict.sh).
 */
#include <float.h>
#include <math.h>
#include <stdint.h>

#include "fz_eval.h"

/* The precision.  This file is the double evaluator, the exact reference;
 * runtime/fz_eval_f.c defines FZ_EVAL_FLOAT and includes it to make the
 * float one (fz_eval_f over an fz_model_f, fz_eval.h), which has no double
 * anywhere: every type is `real`, every constant K(c) (a constant of the
 * precision), every libm call FN(f) (f or its float version fF), and the
 * tolerances that cannot be met in float are FZ_TOL(double's, float's). */
#ifdef FZ_EVAL_FLOAT
typedef float real;
#define FN(fn) fn##f
#define R_MAX FLT_MAX
#define R_EPSILON FLT_EPSILON
#define R_MAX_EXP FLT_MAX_EXP
#define R_MIN_EXP FLT_MIN_EXP
#define FZ_TOL(d, f) K(f)
#define fz_model fz_model_f
#define fz_var fz_var_f
#define fz_rule fz_rule_f
#define fz_options fz_options_f
#define fz_workspace_size fz_workspace_size_f
#define fz_eval fz_eval_f
#define fz_membership fz_membership_f
#define fz_tnorm_apply fz_tnorm_apply_f
#define fz_snorm_apply fz_snorm_apply_f
#define fz_hedge_apply fz_hedge_apply_f
#define fz_rule_degree fz_rule_degree_f
#else
typedef double real;
#define FN(fn) fn
#define R_MAX DBL_MAX
#define R_EPSILON DBL_EPSILON
#define R_MAX_EXP DBL_MAX_EXP
#define R_MIN_EXP DBL_MIN_EXP
#define FZ_TOL(d, f) K(d)
#endif
#define K(c) ((real)(c))

#define FZ_PI K(3.14159265358979323846)
#define FZ_NAN ((real)NAN) /* NAN is a float */

/* a == b without -Wfloat-equal's complaint: false when either is NaN */
/* Kept out of line where inlining would put their frames into every
 * caller's: the worst-case stack (tests/fz_eval_strict.sh) is a sum of
 * frames along one chain. */
#if defined(__GNUC__)
#define FZ_NOINLINE __attribute__((noinline))
#else
#define FZ_NOINLINE
#endif

static int feq(real a, real b) { return a >= b && a <= b; }
static int is_nan(real a) { return !(a >= a); }

/* ------------------------------------------------------------ operators */

real fz_tnorm_apply(fz_tnorm op, real a, real b) {
  switch (op) {
  case FZ_TNORM_MIN: return a < b ? a : b;
  case FZ_TNORM_PROD: return a * b;
  case FZ_TNORM_BDIF: return a + b - K(1.0) > K(0.0) ? a + b - K(1.0) : K(0.0);
  case FZ_TNORM_EPROD: return a * b / (K(2.0) - (a + b - a * b));
  case FZ_TNORM_HPROD: return feq(a + b, K(0.0)) ? K(0.0) : a * b / (a + b - a * b);
  case FZ_TNORM_DPROD: return feq(a, K(1.0)) ? b : feq(b, K(1.0)) ? a : K(0.0);
  case FZ_TNORM_NMIN: return a + b > K(1.0) ? (a < b ? a : b) : K(0.0);
  default: return FZ_NAN;
  }
}

real fz_snorm_apply(fz_snorm op, real a, real b) {
  switch (op) {
  case FZ_SNORM_MAX: return a > b ? a : b;
  case FZ_SNORM_ASUM: return a + b - a * b;
  case FZ_SNORM_BSUM: return a + b < K(1.0) ? a + b : K(1.0);
  case FZ_SNORM_ESUM: return (a + b) / (K(1.0) + a * b);
  case FZ_SNORM_HSUM: return feq(a * b, K(1.0)) ? K(1.0) : (a + b - K(2.0) * a * b) / (K(1.0) - a * b);
  case FZ_SNORM_DSUM: return feq(a, K(0.0)) ? b : feq(b, K(0.0)) ? a : K(1.0);
  case FZ_SNORM_NMAX: return a + b < K(1.0) ? (a > b ? a : b) : K(1.0);
  case FZ_SNORM_NSUM: return (a + b) / (a + b > K(1.0) ? a + b : K(1.0));
  case FZ_SNORM_SUM: return a + b;
  default: return FZ_NAN;
  }
}

real fz_hedge_apply(fz_hedge h, real mu) {
  switch (h) {
  case FZ_HEDGE_NOT: return K(1.0) - mu;
  case FZ_HEDGE_VERY: return mu * mu;
  case FZ_HEDGE_SOMEWHAT: return FN(sqrt)(mu);
  case FZ_HEDGE_EXTREMELY:
    return mu <= K(0.5) ? K(2.0) * mu * mu : K(1.0) - K(2.0) * (K(1.0) - mu) * (K(1.0) - mu);
  case FZ_HEDGE_SELDOM:
    return mu <= K(0.5) ? FN(sqrt)(K(0.5) * mu) : K(1.0) - FN(sqrt)(K(0.5) * (K(1.0) - mu));
  case FZ_HEDGE_ANY: return K(1.0);
  default: return FZ_NAN;
  }
}

/* ------------------------------------------------------ parameter access */

/* Where variable-valued parameters and Linear terms get input values: either
 * an array indexed by variable (inside fz_eval) or the caller's in[] in
 * m->inputs order (the public fz_membership). */
typedef struct {
  const real *v;
  int by_var;
} valsrc;

static real var_value(const fz_model *m, valsrc s, unsigned var) {
  if (s.by_var) return s.v[var];
  if (s.v)
    for (unsigned k = 0; k < m->ninputs; k++)
      if (m->inputs[k] == var) return s.v[k];
  return FZ_NAN;
}

static real prm(const fz_model *m, valsrc s, uint32_t i) {
  if (m->param_var && m->param_var[i] >= 0)
    return var_value(m, s, (unsigned)m->param_var[i]);
  return m->params[i];
}

/* Point i of a POINTS or SINGLETONS term. */
static real px(const fz_model *m, valsrc s, const fz_term *t, unsigned i) {
  return prm(m, s, t->first_param + 2 * i);
}
static real py(const fz_model *m, valsrc s, const fz_term *t, unsigned i) {
  return prm(m, s, t->first_param + 2 * i + 1);
}

/* ---------------------------------------------------- membership functions */

/* POINTS: linear interpolation, constant beyond the ends, and at a vertical
 * step the first listed value or the larger one, as the term's jump says
 * (fz_model.h). */
static real points_mu(const fz_model *m, valsrc s, const fz_term *t, real x) {
  unsigned n = t->nparams / 2;
  if (n == 0) return K(0.0);
  if (x < px(m, s, t, 0)) return py(m, s, t, 0);
  if (x > px(m, s, t, n - 1)) return py(m, s, t, n - 1);
  real best = -K(1.0);
  for (unsigned i = 0; i < n; i++) {
    real xi = px(m, s, t, i);
    if (feq(xi, x)) {
      real yi = py(m, s, t, i);
      if (t->jump == FZ_JUMP_FIRST) return yi;
      if (yi > best) best = yi;
    } else if (i + 1 < n && xi < x && x < px(m, s, t, i + 1)) {
      real x1 = px(m, s, t, i + 1), y0 = py(m, s, t, i), y1 = py(m, s, t, i + 1);
      return y0 + (y1 - y0) * ((x - xi) / (x1 - xi));
    }
  }
  return best;
}

static real sshape(real x, real a, real b) {
  if (x <= a) return K(0.0);
  if (x <= K(0.5) * (a + b)) { real u = (x - a) / (b - a); return K(2.0) * u * u; }
  if (x < b) { real u = (x - b) / (b - a); return K(1.0) - K(2.0) * u * u; }
  return K(1.0);
}

static real zshape(real x, real a, real b) {
  if (x <= a) return K(1.0);
  if (x <= K(0.5) * (a + b)) { real u = (x - a) / (b - a); return K(1.0) - K(2.0) * u * u; }
  if (x < b) { real u = (x - b) / (b - a); return K(2.0) * u * u; }
  return K(0.0);
}

/* exp(-e) for e beyond EXP_ZERO is 0, and libm takes its slow path to say
 * so: tails of Gaussians and spikes, and saturated sigmoids, skip it.  The
 * values are the same to the bit. */
#define EXP_ZERO K(746.0)
static real exp_neg(real e) { return e > EXP_ZERO ? K(0.0) : FN(exp)(-e); }

static real sigmoid(real x, real inflection, real slope) {
  real t = -slope * (x - inflection);
  if (t > K(710.0)) return K(0.0); /* exp(t) is inf */
  if (t < -EXP_ZERO) return K(1.0); /* exp(t) is 0 */
  return K(1.0) / (K(1.0) + FN(exp)(t));
}

/* Part j of a Linear term (see linear_value) as a mantissa times 2^*ex:
 * the product c_j * in_j for j < np, else the constant; NaN or inf as it
 * is when a factor is not finite. */
static real linear_part(const fz_model *m, valsrc s, const fz_term *t, unsigned j, unsigned np,
                          int *ex) {
  real a = prm(m, s, t->first_param + (j < np ? j : t->nparams - 1u));
  real b = j < np ? var_value(m, s, m->inputs[j]) : K(1.0);
  int ea = 0, eb = 0;
  *ex = 0;
  if (!isfinite(a) || !isfinite(b)) return a * b;
  real ma = FN(frexp)(a, &ea), mb = FN(frexp)(b, &eb);
  *ex = ea + eb;
  return ma * mb;
}

/* A Linear term, c0*in0 + ... + c(np-1)*in(np-1) [+ k] over the inputs in
 * order (k when it has one more parameter than there are inputs), times
 * 2^-e.  The plain sum when that is finite; else the parts are summed
 * relative to the largest, so that 1e308*x - 1e308*y is not inf - inf =
 * NaN, and the result is +-inf only beyond DBL_MAX * 2^e. */
FZ_NOINLINE static real linear_value(const fz_model *m, valsrc s, const fz_term *t, int e) {
  unsigned n = t->nparams, np = n < m->ninputs ? n : m->ninputs;
  unsigned nparts = np + (n > m->ninputs ? 1u : 0u);
  real sum = K(0.0);
  for (unsigned k = 0; k < np; k++) sum += prm(m, s, t->first_param + k) * var_value(m, s, m->inputs[k]);
  if (n > m->ninputs) sum += prm(m, s, t->first_param + n - 1u);
  if (isfinite(sum)) return FN(ldexp)(sum, -e);
  int emax = -4 * R_MAX_EXP, ex;
  for (unsigned j = 0; j < nparts; j++) {
    real v = linear_part(m, s, t, j, np, &ex);
    if (!isfinite(v)) return sum; /* an infinite or NaN factor */
    if (!feq(v, K(0.0)) && ex > emax) emax = ex;
  }
  real rel = K(0.0);
  for (unsigned j = 0; j < nparts; j++) {
    real v = linear_part(m, s, t, j, np, &ex);
    rel += FN(ldexp)(v, ex - emax);
  }
  return FN(ldexp)(rel, emax - e);
}

/* A FUNCTION term's expression at x (fz_model.h): postfix over a stack the
 * front end has bounded by FZ_FUNCTION_STACK. */
FZ_NOINLINE static real function_mu(const fz_model *m, valsrc s, const fz_term *t, real x) {
  real st[FZ_FUNCTION_STACK];
  unsigned sp = 0;
  for (unsigned k = 0; k + 1 < t->nparams; k += 2) {
    uint32_t i = t->first_param + k;
    int op = (int)m->params[i];
    real a, b;
    if (op == FZ_FOP_NUM || op == FZ_FOP_VAR || op == FZ_FOP_X) {
      if (sp >= FZ_FUNCTION_STACK) return FZ_NAN;
      st[sp++] = op == FZ_FOP_X ? x : prm(m, s, i + 1);
      continue;
    }
    if (sp < 1) return FZ_NAN;
    a = st[sp - 1];
    switch (op) {
    case FZ_FOP_NEG: st[sp - 1] = -a; continue;
    case FZ_FOP_EXP: st[sp - 1] = FN(exp)(a); continue;
    case FZ_FOP_LN: st[sp - 1] = FN(log)(a); continue;
    case FZ_FOP_LOG10: st[sp - 1] = FN(log10)(a); continue;
    case FZ_FOP_SIN: st[sp - 1] = FN(sin)(a); continue;
    case FZ_FOP_COS: st[sp - 1] = FN(cos)(a); continue;
    case FZ_FOP_TAN: st[sp - 1] = FN(tan)(a); continue;
    case FZ_FOP_ABS: st[sp - 1] = FN(fabs)(a); continue;
    case FZ_FOP_SQRT: st[sp - 1] = FN(sqrt)(a); continue;
    case FZ_FOP_ASIN: st[sp - 1] = FN(asin)(a); continue;
    case FZ_FOP_ACOS: st[sp - 1] = FN(acos)(a); continue;
    case FZ_FOP_ATAN: st[sp - 1] = FN(atan)(a); continue;
    case FZ_FOP_SINH: st[sp - 1] = FN(sinh)(a); continue;
    case FZ_FOP_COSH: st[sp - 1] = FN(cosh)(a); continue;
    case FZ_FOP_TANH: st[sp - 1] = FN(tanh)(a); continue;
    case FZ_FOP_FLOOR: st[sp - 1] = FN(floor)(a); continue;
    case FZ_FOP_CEIL: st[sp - 1] = FN(ceil)(a); continue;
    case FZ_FOP_ROUND: st[sp - 1] = FN(round)(a); continue;
    default: break;
    }
    if (sp < 2) return FZ_NAN;
    b = a;
    a = st[sp - 2];
    sp--;
    switch (op) {
    case FZ_FOP_ADD: st[sp - 1] = a + b; break;
    case FZ_FOP_SUB: st[sp - 1] = a - b; break;
    case FZ_FOP_MUL: st[sp - 1] = a * b; break;
    case FZ_FOP_DIV: st[sp - 1] = a / b; break;
    case FZ_FOP_POW: st[sp - 1] = FN(pow)(a, b); break;
    case FZ_FOP_MOD: st[sp - 1] = FN(fmod)(a, b); break;
    case FZ_FOP_MIN: st[sp - 1] = a < b ? a : b; break;
    case FZ_FOP_MAX: st[sp - 1] = a > b ? a : b; break;
    case FZ_FOP_ATAN2: st[sp - 1] = FN(atan2)(a, b); break;
    default: return FZ_NAN;
    }
  }
  return sp == 1 ? st[0] : FZ_NAN;
}

static real mu_term(const fz_model *m, valsrc s, unsigned ti, real x) {
  const fz_term *t = &m->terms[ti];
  uint32_t f = t->first_param;
#define P(i) prm(m, s, f + (i))
  switch (t->shape) {
  case FZ_SHAPE_POINTS: return points_mu(m, s, t, x);
  case FZ_SHAPE_SINGLETON: return feq(x, P(0)) ? K(1.0) : K(0.0);
  case FZ_SHAPE_SINGLETONS:
    for (unsigned i = 0; i < t->nparams / 2u; i++)
      if (feq(px(m, s, t, i), x)) return py(m, s, t, i);
    return K(0.0);
  case FZ_SHAPE_GAUSSIAN: {
    real u = (x - P(0)) / P(1);
    return exp_neg(K(0.5) * u * u);
  }
  case FZ_SHAPE_GAUSSIANPRODUCT: {
    real a = K(1.0), b = K(1.0);
    if (x < P(0)) { real u = (x - P(0)) / P(1); a = exp_neg(K(0.5) * u * u); }
    if (x > P(2)) { real u = (x - P(2)) / P(3); b = exp_neg(K(0.5) * u * u); }
    return a * b;
  }
  case FZ_SHAPE_BELL:
    return K(1.0) / (K(1.0) + FN(pow)(FN(fabs)((x - P(0)) / P(1)), K(2.0) * P(2)));
  case FZ_SHAPE_SIGMOID: return sigmoid(x, P(0), P(1));
  case FZ_SHAPE_SIGMOIDDIFFERENCE:
    return FN(fabs)(sigmoid(x, P(0), P(1)) - sigmoid(x, P(3), P(2)));
  case FZ_SHAPE_SIGMOIDPRODUCT: return sigmoid(x, P(0), P(1)) * sigmoid(x, P(3), P(2));
  case FZ_SHAPE_DSIGMOID: /* jFuzzyLogic's DSIGM: the difference, floored at 0 */
    return FN(fmax)(K(0.0), sigmoid(x, P(0), P(1)) - sigmoid(x, P(3), P(2)));
  case FZ_SHAPE_SSHAPE: return sshape(x, P(0), P(1));
  case FZ_SHAPE_ZSHAPE: return zshape(x, P(0), P(1));
  case FZ_SHAPE_PISHAPE: return sshape(x, P(0), P(1)) * zshape(x, P(2), P(3));
  case FZ_SHAPE_COSINE: {
    real c = P(0), w = P(1);
    if (x < c - K(0.5) * w || x > c + K(0.5) * w) return K(0.0);
    return K(0.5) * (K(1.0) + FN(cos)(K(2.0) / w * FZ_PI * (x - c)));
  }
  case FZ_SHAPE_CONCAVE: {
    real i = P(0), e = P(1);
    if (i <= e) return x < e ? (e - i) / (K(2.0) * e - i - x) : K(1.0);
    return x > e ? (i - e) / (i - K(2.0) * e + x) : K(1.0);
  }
  case FZ_SHAPE_SPIKE: return exp_neg(FN(fabs)(K(10.0) / P(1) * (x - P(0))));
  case FZ_SHAPE_CONSTANT: return P(0);
  case FZ_SHAPE_LINEAR: return linear_value(m, s, t, 0);
  case FZ_SHAPE_FUNCTION: return function_mu(m, s, t, x);
  default: return FZ_NAN;
  }
#undef P
}

real fz_membership(const fz_model *m, unsigned t, real x, const real *in) {
  valsrc s = {in, 0};
  return mu_term(m, s, t, x);
}

/* ------------------------------------------------------------ workspace */

/* One activated output term: which term, how strongly, and the ACT t-norm
 * of the rule block that fired it. */
typedef struct {
  real w;
  uint16_t var, term;
  uint8_t act;
} fz_act;

typedef struct {
  size_t val, stack, bp, aux, acts, oacts, total;
  unsigned maxcode, bpcap;
} ws_layout_t;

/* Breakpoints a term can add to one output's aggregate: every point and one
 * clip crossing per segment for POINTS; a handful of landmarks for smooth
 * shapes (see shape_marks); every spike for singletons. */
static unsigned term_marks_bound(const fz_term *t) {
  switch (t->shape) {
  case FZ_SHAPE_POINTS: return t->nparams; /* n points + n-1 crossings < 2n */
  case FZ_SHAPE_SINGLETONS: return t->nparams / 2u + 1u;
  default: return 24; /* landmarks (<= 6) and clip crossings */
  }
}

static ws_layout_t ws_layout(const fz_model *m) {
  ws_layout_t L = {0};
  unsigned maxcode = 1, bpcap = 4;
  for (uint32_t r = 0; r < m->nrules; r++)
    if (m->rules[r].ncode > maxcode) maxcode = m->rules[r].ncode;
  for (uint16_t k = 0; k < m->nvars; k++) {
    if (m->vars[k].kind == FZ_VAR_INPUT) continue;
    unsigned n = 4;
    for (uint32_t c = 0; c < m->nconcls; c++)
      if (m->concls[c].var == k) /* and room for envelope kinks (pair_crossings) */
        n += term_marks_bound(&m->terms[m->concls[c].term]) + 4u;
    if (n > bpcap) bpcap = n;
  }
  L.maxcode = maxcode;
  L.bpcap = bpcap;
  size_t off = 0;
  L.val = off;   off += sizeof(real) * (m->nvars ? m->nvars : 1u);
  L.stack = off; off += sizeof(real) * maxcode;
  L.bp = off;    off += sizeof(real) * bpcap;
  L.aux = off;   off += sizeof(real) * bpcap;
  L.acts = off;  off += sizeof(fz_act) * (m->nconcls ? m->nconcls : 1u);
  L.oacts = off; off += sizeof(fz_act) * (m->nconcls ? m->nconcls : 1u);
  L.total = off + sizeof(real); /* slack to align the caller's buffer */
  return L;
}

size_t fz_workspace_size(const fz_model *m) { return ws_layout(m).total; }

/* --------------------------------------------------------- the context */

typedef struct {
  const fz_model *m;
  valsrc vs;            /* by variable, into val[]                      */
  real *val;          /* value of each input variable                 */
  real *stack;        /* premise evaluation                           */
  real *bp, *aux;     /* breakpoints of one output; per-interval data */
  unsigned bpcap, nbp;
  fz_act *acts;         /* every activation, in firing order            */
  unsigned nacts;
  fz_act *oa;           /* the activations of the output at hand        */
  unsigned noa;
  uint8_t accu;         /* its ACCU                                     */
  /* its scales (see the top): x = xs * sc, heights times ys            */
  int se;               /* sc = 2^se, isc = 2^-se                       */
  real sc, isc, ys;
} ctx;

/* fuzzylite 6 compares with an absolute tolerance of 1e-6 (fl::macheps). */
#define FL_EPS K(1e-6)
static int fl_eq(real a, real b) { return feq(a, b) || FN(fabs)(a - b) < FL_EPS; }
static int fl_gt(real a, real b) { return !fl_eq(a, b) && a > b; }

/* Activation degree of term `term` of output/local `var` so far: the ACCU
 * fold of its activations (fuzzylite's Aggregated::activationDegree). */
static real fired_degree(const ctx *c, unsigned var, unsigned term) {
  uint8_t accu = c->m->vars[var].accu;
  real d = K(0.0);
  for (unsigned i = 0; i < c->nacts; i++)
    if (c->acts[i].var == var && c->acts[i].term == term)
      d = fz_snorm_apply((fz_snorm)accu, d, c->acts[i].w);
  return d;
}

/* Premise degree of rule r.  With c == NULL (the public entry) a premise on
 * an output has no activations to read and counts 0. */
static real premise(const fz_model *m, const ctx *c, valsrc vs, real *stack,
                      unsigned r) {
  const fz_rule *rule = &m->rules[r];
  const fz_block *b = &m->blocks[rule->block];
  unsigned sp = 0;
  for (uint32_t k = 0; k < rule->ncode; k++) {
    const fz_code *op = &m->code[rule->first_code + k];
    switch (op->op) {
    case FZ_OP_TERM: {
      real d;
      if (m->vars[op->var].kind == FZ_VAR_INPUT)
        d = mu_term(m, vs, op->term, var_value(m, vs, op->var));
      else
        d = c ? fired_degree(c, op->var, op->term) : K(0.0);
      for (unsigned h = 0; h < op->nhedges; h++) d = fz_hedge_apply((fz_hedge)op->hedges[h], d);
      stack[sp++] = d;
      break;
    }
    case FZ_OP_NOT:
      if (sp < 1) return FZ_NAN;
      stack[sp - 1] = K(1.0) - stack[sp - 1];
      break;
    case FZ_OP_AND:
    case FZ_OP_OR:
      if (sp < 2) return FZ_NAN;
      sp--;
      stack[sp - 1] = op->op == FZ_OP_AND
                          ? fz_tnorm_apply((fz_tnorm)b->and_op, stack[sp - 1], stack[sp])
                          : fz_snorm_apply((fz_snorm)b->or_op, stack[sp - 1], stack[sp]);
      break;
    default: return FZ_NAN;
    }
  }
  return sp == 1 ? stack[0] : FZ_NAN;
}

real fz_rule_degree(const fz_model *m, unsigned r, const real *in) {
  /* The public entry has no workspace: evaluate with a small stack and give
   * up (NaN) on a premise deeper than it. */
  real stack[64];
  valsrc vs = {in, 0};
  if (m->rules[r].ncode > 64) return FZ_NAN;
  return premise(m, NULL, vs, stack, r);
}

/* Membership of term t at the scaled x (x * sc is exact and finite for
 * any x in the scaled range). */
static real mu_at(const ctx *c, unsigned t, real x) { return mu_term(c->m, c->vs, t, x * c->sc); }

/* Aggregate membership of the output at hand at the scaled x. */
static real agg(const ctx *c, real x) {
  real y = K(0.0);
  for (unsigned i = 0; i < c->noa; i++) {
    const fz_act *a = &c->oa[i];
    real v = fz_tnorm_apply((fz_tnorm)a->act, mu_at(c, a->term, x), a->w);
    y = fz_snorm_apply((fz_snorm)c->accu, y, v);
  }
  return y;
}

/* ------------------------------------------------------- breakpoint sets */

static void bp_add(ctx *c, real x, real lo, real hi) {
  if (!(x > lo && x < hi)) return; /* also drops NaN */
  if (c->nbp < c->bpcap) c->bp[c->nbp++] = x;
}

/* Shell sort, then drop duplicates: a few hundred values at most. */
static void sort_unique(real *a, unsigned *n) {
  static const unsigned gaps[] = {701, 301, 132, 57, 23, 10, 4, 1};
  for (unsigned g = 0; g < sizeof gaps / sizeof gaps[0]; g++) {
    unsigned gap = gaps[g];
    for (unsigned i = gap; i < *n; i++) {
      real v = a[i];
      unsigned j = i;
      for (; j >= gap && a[j - gap] > v; j -= gap) a[j] = a[j - gap];
      a[j] = v;
    }
  }
  unsigned k = 0;
  for (unsigned i = 0; i < *n; i++)
    if (k == 0 || !feq(a[i], a[k - 1])) a[k++] = a[i];
  *n = k;
}

/* Landmarks of a smooth shape: centres, ends, and points a few widths out
 * on the tails, so that no split interval hides a narrow peak from the
 * quadrature. */
/* Where a smooth term clipped by MIN crosses its clip level: a kink the
 * quadrature should not have to find, and one it can miss altogether when
 * it lies closer to a split point than the outermost Kronrod node (a clip
 * that only just bites at the end of the range).  The term's landmarks
 * (bp[n0..]) cut [lo, hi] into pieces on which it is monotonic or nearly
 * so; each piece is scanned in 16 steps for a change of sign, which is
 * then bisected to the last bit. */
#define CROSS_SCAN 16
static void clip_crossings(ctx *c, const fz_act *a, unsigned n0, real lo, real hi) {
  real cut[20];
  unsigned nc = 0;
  cut[nc++] = lo;
  for (unsigned i = n0; i < c->nbp && nc < 19; i++) cut[nc++] = c->bp[i];
  cut[nc++] = hi;
  sort_unique(cut, &nc);
  for (unsigned k = 0; k + 1 < nc; k++) {
    real x0 = cut[k], f0 = mu_at(c, a->term, x0) - a->w;
    for (int j = 1; j <= CROSS_SCAN; j++) {
      real x1 = j == CROSS_SCAN ? cut[k + 1] : cut[k] + (cut[k + 1] - cut[k]) * (real)j / CROSS_SCAN;
      real f1 = mu_at(c, a->term, x1) - a->w;
      if ((f0 < K(0.0) && f1 > K(0.0)) || (f0 > K(0.0) && f1 < K(0.0))) {
        real l = x0, r = x1, fl = f0;
        for (int it = 0; it < 200; it++) {
          real xm = K(0.5) * (l + r);
          if (xm <= l || xm >= r) break;
          real fm = mu_at(c, a->term, xm) - a->w;
          if ((fm < K(0.0)) == (fl < K(0.0))) { l = xm; fl = fm; } else r = xm;
        }
        bp_add(c, K(0.5) * (l + r), lo, hi);
      }
      x0 = x1;
      f0 = f1;
    }
  }
}

/* The landmarks are computed in the model's units and scaled (anything
 * that overflows there lies outside every range); POINTS, whose crossings
 * take differences of x, in scaled units. */
static void shape_marks(ctx *c, const fz_act *a, real lo, real hi) {
  const fz_model *m = c->m;
  const fz_term *t = &m->terms[a->term];
  uint32_t f = t->first_param;
  unsigned n0 = c->nbp;
#define P(i) prm(m, c->vs, f + (i))
#define ADD(x) bp_add(c, (x) * c->isc, lo, hi)
  switch (t->shape) {
  case FZ_SHAPE_POINTS: {
    unsigned n = t->nparams / 2u;
    for (unsigned i = 0; i < n; i++) ADD(px(m, c->vs, t, i));
    if (a->act == FZ_TNORM_MIN) /* where the term crosses its clip level */
      for (unsigned i = 0; i + 1 < n; i++) {
        real x0 = px(m, c->vs, t, i) * c->isc, x1 = px(m, c->vs, t, i + 1) * c->isc;
        real y0 = py(m, c->vs, t, i), y1 = py(m, c->vs, t, i + 1), w = a->w;
        /* measured from the end whose value is nearer the level, so that
         * the crossing's distance from it keeps its precision relative to
         * |w - y| there: a rule firing at 1e-300 still cuts (0,1)-(20,0)
         * 2e-299 before 20, not at 0 */
        if (x0 < x1 && (y0 - w) * (y1 - w) < K(0.0))
          bp_add(c,
                 FN(fabs)(y1 - w) < FN(fabs)(y0 - w) ? x1 - (w - y1) * ((x1 - x0) / (y0 - y1))
                                             : x0 + (w - y0) * ((x1 - x0) / (y1 - y0)),
                 lo, hi);
      }
    break;
  }
  case FZ_SHAPE_GAUSSIAN:
    for (int k = -2; k <= 2; k++) ADD(P(0) + (real)k * K(3.0) * P(1));
    break;
  case FZ_SHAPE_GAUSSIANPRODUCT:
    ADD(P(0)); ADD(P(2));
    ADD(P(0) - K(3.0) * P(1)); ADD(P(0) - K(6.0) * P(1));
    ADD(P(2) + K(3.0) * P(3)); ADD(P(2) + K(6.0) * P(3));
    break;
  case FZ_SHAPE_BELL:
    for (int k = -2; k <= 2; k++) ADD(P(0) + (real)k * K(2.0) * P(1));
    break;
  case FZ_SHAPE_SIGMOID:
    for (int k = -2; k <= 2; k++) ADD(P(0) + (real)k * K(4.0) / FN(fabs)(P(1)));
    break;
  case FZ_SHAPE_SIGMOIDDIFFERENCE:
  case FZ_SHAPE_SIGMOIDPRODUCT:
  case FZ_SHAPE_DSIGMOID:
    ADD(P(0)); ADD(P(3));
    ADD(P(0) - K(4.0) / FN(fabs)(P(1))); ADD(P(0) + K(4.0) / FN(fabs)(P(1)));
    ADD(P(3) - K(4.0) / FN(fabs)(P(2))); ADD(P(3) + K(4.0) / FN(fabs)(P(2)));
    break;
  case FZ_SHAPE_SSHAPE:
  case FZ_SHAPE_ZSHAPE:
    ADD(P(0)); ADD(P(1)); ADD(K(0.5) * (P(0) + P(1)));
    break;
  case FZ_SHAPE_PISHAPE:
    for (unsigned k = 0; k < 4; k++) ADD(P(k));
    ADD(K(0.5) * (P(0) + P(1))); ADD(K(0.5) * (P(2) + P(3)));
    break;
  case FZ_SHAPE_COSINE:
    ADD(P(0)); ADD(P(0) - K(0.5) * P(1)); ADD(P(0) + K(0.5) * P(1));
    break;
  case FZ_SHAPE_CONCAVE:
    ADD(P(0)); ADD(P(1));
    break;
  case FZ_SHAPE_SPIKE:
    for (int k = -2; k <= 2; k++) ADD(P(0) + (real)k * K(0.3) * P(1));
    break;
  default: break;
  }
#undef ADD
#undef P
  if (t->shape != FZ_SHAPE_POINTS && a->act == FZ_TNORM_MIN && a->w > K(0.0) && a->w < K(1.0))
    clip_crossings(c, a, n0, lo, hi);
}

/* Value of activation a at x: its term under its ACT t-norm. */
static real act_value(const ctx *c, const fz_act *a, real x) {
  return fz_tnorm_apply((fz_tnorm)a->act, mu_at(c, a->term, x), a->w);
}

/* Under MAX the aggregate has a kink wherever it passes from one activated
 * term to another: where a term crosses another's clip level, or two shapes
 * cross.  Like a clip crossing, such a kink can sit closer to a split point
 * than any quadrature node (a steep Bell rising through a lower plateau just
 * before the next landmark), so each one on the envelope becomes a split
 * point too.  Every pair is scanned in PAIR_SCAN steps per split interval. */
#define PAIR_SCAN 8
static void pair_crossings(ctx *c, real lo, real hi) {
  unsigned nb = c->nbp, n = c->noa;
  /* each activation's value at the scan point before (v0) and at (v1):
   * computed once per point, not once per pair, the pairs compared from
   * them (aux holds 2 * noa doubles and is free here) */
  real *v0 = c->aux, *v1 = c->aux + n;
  if (2u * n > c->bpcap) return;
  for (unsigned k = 0; k + 1 < nb; k++) {
    real a = c->bp[k], b = c->bp[k + 1], x0 = a;
    for (unsigned i = 0; i < n; i++) v0[i] = act_value(c, &c->oa[i], a);
    for (int s = 1; s <= PAIR_SCAN; s++) {
      real x1 = s == PAIR_SCAN ? b : a + (b - a) * (real)s / PAIR_SCAN;
      for (unsigned i = 0; i < n; i++) v1[i] = act_value(c, &c->oa[i], x1);
      for (unsigned i = 0; i < n; i++)
        for (unsigned j = i + 1; j < n; j++) {
          const fz_act *ai = &c->oa[i], *aj = &c->oa[j];
          if (ai->term == aj->term && ai->act == aj->act) continue;
          real d0 = v0[i] - v0[j], d1 = v1[i] - v1[j];
          if (!((d0 < K(0.0) && d1 > K(0.0)) || (d0 > K(0.0) && d1 < K(0.0)))) continue;
          real l = x0, r = x1, dl = d0;
          for (int it = 0; it < 200; it++) {
            real xm = K(0.5) * (l + r);
            if (xm <= l || xm >= r) break;
            real dm = act_value(c, ai, xm) - act_value(c, aj, xm);
            if ((dm < K(0.0)) == (dl < K(0.0))) { l = xm; dl = dm; } else r = xm;
          }
          real xc = K(0.5) * (l + r);
          if (act_value(c, ai, xc) >= agg(c, xc) * (K(1.0) - FZ_TOL(1e-9, 1e-5))) bp_add(c, xc, lo, hi);
        }
      real *t = v0;
      v0 = v1;
      v1 = t;
      x0 = x1;
    }
  }
  sort_unique(c->bp, &c->nbp);
}

/* Fills c->bp with lo, hi and every landmark of the activated terms. */
static void collect_marks(ctx *c, real lo, real hi) {
  c->nbp = 0;
  c->bp[c->nbp++] = lo;
  c->bp[c->nbp++] = hi;
  for (unsigned i = 0; i < c->noa; i++) shape_marks(c, &c->oa[i], lo, hi);
  sort_unique(c->bp, &c->nbp);
}

/* --------------------------------------------- exact piecewise-linear path */

/* What a walk over the linear pieces of the aggregate computes. */
enum { SINK_AREA, SINK_COA, SINK_MAX, SINK_LM, SINK_RM, SINK_MM };

typedef struct {
  int mode;
  real ys;             /* heights are scaled by this (ctx.ys)      */
  real area, moment;   /* SINK_AREA                                */
  real target, cum;    /* SINK_COA: half the area; area so far     */
  real ymax, thr;      /* SINK_MAX; the others use thr             */
  real result, end;    /* LM/RM/COA result; MM plateau end         */
  int state;             /* 0 searching, 1 found (in a plateau), 2 done */
} sink;

/* One linear piece from (x0, y0) to (x1, y1), x0 < x1. */
static void piece(sink *s, real x0, real x1, real y0, real y1) {
  real h = x1 - x0;
  if (!(h > K(0.0))) return;
  y0 *= s->ys;
  y1 *= s->ys;
  switch (s->mode) {
  case SINK_AREA:
    s->area += K(0.5) * h * (y0 + y1);
    /* first moment of the trapezoid: h/6 (x0 (2 y0 + y1) + x1 (y0 + 2 y1)) */
    s->moment += h / K(6.0) * (x0 * (K(2.0) * y0 + y1) + x1 * (y0 + K(2.0) * y1));
    break;
  case SINK_COA: {
    if (s->state) return;
    real pa = K(0.5) * h * (y0 + y1);
    if (pa > K(0.0) && s->cum + pa >= s->target) {
      /* area from x0 to x0 + u is y0 u + k u^2 / 2 with k the slope; solve
       * for `need` in the form that is stable for either sign of k */
      /* in units of the piece's height, so that y0 * y0 cannot underflow
       * when the degree is tiny */
      real sc = y0 > y1 ? y0 : y1;
      real need = (s->target - s->cum) / sc, z0 = y0 / sc, k = (y1 - y0) / sc / h;
      real disc = z0 * z0 + K(2.0) * k * need;
      real u = K(2.0) * need / (z0 + FN(sqrt)(disc > K(0.0) ? disc : K(0.0)));
      if (!(u >= K(0.0))) u = K(0.0);
      if (u > h) u = h;
      s->result = x0 + u;
      s->state = 2;
    } else {
      s->cum += pa;
    }
    break;
  }
  case SINK_MAX:
    if (y0 > s->ymax) s->ymax = y0;
    if (y1 > s->ymax) s->ymax = y1;
    break;
  case SINK_LM:
    if (s->state) return;
    if (y0 >= s->thr) { s->result = x0; s->state = 2; }
    else if (y1 >= s->thr) { s->result = x1; s->state = 2; }
    break;
  case SINK_RM:
    if (y1 >= s->thr) s->result = x1;
    else if (y0 >= s->thr) s->result = x0;
    break;
  case SINK_MM:
    /* the first maximal plateau, as fuzzylite's MeanOfMaximum */
    if (s->state == 2) return;
    if (s->state == 0) {
      if (y0 >= s->thr) {
        s->result = s->end = x0;
        if (y1 >= s->thr) { s->end = x1; s->state = 1; }
        else s->state = 2;
      } else if (y1 >= s->thr) {
        s->result = s->end = x1;
        s->state = 1;
      }
    } else {
      if (y0 >= s->thr && y1 >= s->thr) s->end = x1;
      else s->state = 2;
    }
    break;
  }
}

/* The line a POINTS term follows over [a, b], which holds no breakpoint of
 * the term: values at the two ends (one-sided limits at a step). */
static void points_line(const ctx *c, const fz_term *t, real a, real b,
                        real *ya, real *yb) {
  const fz_model *m = c->m;
  unsigned n = t->nparams / 2u;
  real mid = K(0.5) * (a + b);
  if (n == 0) { *ya = *yb = K(0.0); return; }
  if (mid <= px(m, c->vs, t, 0) * c->isc) { *ya = *yb = py(m, c->vs, t, 0); return; }
  for (unsigned i = 0; i + 1 < n; i++) {
    real x0 = px(m, c->vs, t, i) * c->isc, x1 = px(m, c->vs, t, i + 1) * c->isc;
    if (x0 < x1 && x0 <= mid && mid <= x1) {
      /* each end from the nearer point, so a value near y0 or y1 keeps
       * its precision relative to its distance from it */
      real y0 = py(m, c->vs, t, i), y1 = py(m, c->vs, t, i + 1);
      *ya = feq(a, x0) ? y0 : a - x0 <= x1 - a ? y0 + (y1 - y0) * ((a - x0) / (x1 - x0))
                                                : y1 + (y0 - y1) * ((x1 - a) / (x1 - x0));
      *yb = feq(b, x1) ? y1 : b - x0 <= x1 - b ? y0 + (y1 - y0) * ((b - x0) / (x1 - x0))
                                                : y1 + (y0 - y1) * ((x1 - b) / (x1 - x0));
      return;
    }
  }
  *ya = *yb = py(m, c->vs, t, n - 1);
}

/* Walks the linear pieces of the aggregate over [lo, hi] in order. */
static void pl_walk(ctx *c, sink *s) {
  real *ya = c->aux, *yb = c->aux + c->noa; /* aux holds 2 * noa doubles */
  for (unsigned k = 0; k + 1 < c->nbp; k++) {
    real a = c->bp[k], b = c->bp[k + 1];
    if (!(b > a)) continue;
    for (unsigned i = 0; i < c->noa; i++) {
      const fz_act *act = &c->oa[i];
      points_line(c, &c->m->terms[act->term], a, b, &ya[i], &yb[i]);
      if (act->act == FZ_TNORM_MIN) {
        /* no clip crossing lies inside (a, b): the line is above its clip
         * level on the whole interval or below it.  Decided at the middle,
         * so that a crossing rounded onto a or b (a tiny degree, where the
         * line's value there is all rounding) cannot tilt the clip */
        if (K(0.5) * (ya[i] + yb[i]) >= act->w) ya[i] = yb[i] = act->w;
        if (ya[i] > act->w) ya[i] = act->w;
        if (yb[i] > act->w) yb[i] = act->w;
      } else {
        ya[i] *= act->w;
        yb[i] *= act->w;
      }
    }
    if (c->accu == FZ_SNORM_MAX) {
      /* upper envelope of the lines, walked left to right: each switch
       * moves to a strictly steeper line, so at most noa pieces */
      real t0 = K(0.0);
      unsigned cur = 0;
      for (unsigned i = 1; i < c->noa; i++) {
        if (ya[i] > ya[cur] || (feq(ya[i], ya[cur]) && yb[i] - ya[i] > yb[cur] - ya[cur]))
          cur = i;
      }
      for (;;) {
        real scur = yb[cur] - ya[cur], tn = K(1.0);
        unsigned nxt = cur;
        for (unsigned i = 0; i < c->noa; i++) {
          real si = yb[i] - ya[i];
          if (i == cur || !(si > scur)) continue;
          real t = (ya[cur] - ya[i]) / (si - scur);
          if (t < t0) t = t0;
          if (t < tn || (feq(t, tn) && nxt != cur && si > yb[nxt] - ya[nxt])) {
            tn = t;
            nxt = i;
          }
        }
        real y0 = feq(t0, K(0.0)) ? ya[cur] : ya[cur] + scur * t0;
        real y1 = feq(tn, K(1.0)) ? yb[cur] : ya[cur] + scur * tn;
        piece(s, a + (b - a) * t0, feq(tn, K(1.0)) ? b : a + (b - a) * tn, y0, y1);
        if (nxt == cur || tn >= K(1.0)) break;
        t0 = tn;
        cur = nxt;
      }
    } else { /* BSUM, NSUM: the sum, capped at 1; SUM: the sum */
      real sa = K(0.0), sb = K(0.0);
      for (unsigned i = 0; i < c->noa; i++) { sa += ya[i]; sb += yb[i]; }
      if (c->accu == FZ_SNORM_SUM) {
        piece(s, a, b, sa, sb);
      } else if ((sa - K(1.0)) * (sb - K(1.0)) < K(0.0)) {
        real xm = a + (b - a) * ((K(1.0) - sa) / (sb - sa));
        piece(s, a, xm, sa < K(1.0) ? sa : K(1.0), K(1.0));
        piece(s, xm, b, K(1.0), sb < K(1.0) ? sb : K(1.0));
      } else {
        piece(s, a, b, sa < K(1.0) ? sa : K(1.0), sb < K(1.0) ? sb : K(1.0));
      }
    }
  }
}

/* Relative tolerance at which two maxima are one (rounding only). */
#define MAX_REL FZ_TOL(1e-12, 1e-6)

static int pl_defuzzify(ctx *c, fz_method method, real *res) {
  sink s = {0};
  s.mode = SINK_AREA;
  s.ys = c->ys;
  if (method == FZ_METHOD_COG || method == FZ_METHOD_COA) {
    pl_walk(c, &s);
    if (!(s.area > K(0.0))) return 0;
    if (method == FZ_METHOD_COG) {
      *res = s.moment / s.area;
      return 1;
    }
    real total = s.area;
    s = (sink){0};
    s.ys = c->ys;
    s.mode = SINK_COA;
    s.target = K(0.5) * total;
    s.result = FZ_NAN;
    pl_walk(c, &s);
    if (s.state != 2) return 0;
    *res = s.result;
    return 1;
  }
  s.mode = SINK_MAX;
  pl_walk(c, &s);
  if (!(s.ymax > K(0.0))) return 0;
  real thr = s.ymax * (K(1.0) - MAX_REL);
  s = (sink){0};
  s.ys = c->ys;
  s.thr = thr;
  s.mode = method == FZ_METHOD_LM ? SINK_LM : method == FZ_METHOD_RM ? SINK_RM : SINK_MM;
  s.result = FZ_NAN;
  pl_walk(c, &s);
  if (is_nan(s.result)) return 0;
  *res = s.mode == SINK_MM ? K(0.5) * (s.result + s.end) : s.result;
  return 1;
}

/* ------------------------------------------------------------ quadrature */

/* Gauss-Kronrod 7/15 abscissae (Kronrod nodes; the odd ones are Gauss's)
 * and weights. */
static const real gk_x[8] = {
    K(0.991455371120812639206854697526329), K(0.949107912342758524526189684047851),
    K(0.864864423359769072789712788640926), K(0.741531185599394439863864773280788),
    K(0.586087235467691130294144845693013), K(0.405845151377397166906606412076961),
    K(0.207784955007898467600689403773245), K(0.0)};
static const real gk_wk[8] = {
    K(0.022935322010529224963732008058970), K(0.063092092629978553290700663189204),
    K(0.104790010322250183839876322541518), K(0.140653259715525918745189590510238),
    K(0.169004726639267902826583426598550), K(0.190350578064785409913256402421014),
    K(0.204432940075298892414161999234649), K(0.209482141084727828012999174891714)};
static const real gk_wg[4] = {
    K(0.129484966168869693270611432679082), K(0.279705391489276667901467771423780),
    K(0.381830050505118944950369775488975), K(0.417959183673469387755102040816327)};

/* The panels of one interval are halved at most QUAD_DEPTH times (a panel
 * 2^-50 of the interval is near the resolution of a double), and after
 * QUAD_PANELS panels the rest are taken as they are: the bound on the work
 * when the tolerance cannot be met (a NaN, a shape too rough).  Smooth
 * models need a few dozen panels per interval: the shared corpus at most
 * 21 and depth 4, 600 random smooth models at most 79 and depth 37. */
#define QUAD_DEPTH 50
#define QUAD_PANELS 8192

/* One Gauss-Kronrod panel over [a, b]: the Kronrod and Gauss estimates of
 * the area and of the first moment about xc, heights scaled by ys. */
static void gk_panel(const ctx *c, real a, real b, real xc, real q[4]) {
  real hw = K(0.5) * (b - a), mid = K(0.5) * (a + b);
  real ka = K(0.0), km = K(0.0), ga = K(0.0), gm = K(0.0);
  for (unsigned i = 0; i < 8; i++) {
    unsigned npts = i == 7 ? 1u : 2u;
    for (unsigned sgn = 0; sgn < npts; sgn++) {
      real x = sgn ? mid - hw * gk_x[i] : mid + hw * gk_x[i];
      real f = agg(c, x) * c->ys, g = (x - xc) * f;
      ka += gk_wk[i] * f;
      km += gk_wk[i] * g;
      if (i & 1u) {
        ga += gk_wg[i / 2] * f;
        gm += gk_wg[i / 2] * g;
      }
    }
  }
  q[0] = ka * hw;
  q[1] = km * hw;
  q[2] = ga * hw;
  q[3] = gm * hw;
}

/* Area and first moment about xc of the aggregate over [a, b], adaptive:
 * a panel is accepted when Kronrod and Gauss agree to dens * width (and
 * dens * width * mscale for the moment).  No recursion: the panel at hand
 * is split, its left half done first and its right half kept on a stack
 * (its right end and depth: the left end is where the last panel
 * accepted ended), so the halves are summed in the order a depth-first
 * recursion would, in at most QUAD_DEPTH * 9 bytes. */
static void quad(const ctx *c, real a, real b, real xc, real dens, real mscale,
                 real *area, real *mom) {
  real right[QUAD_DEPTH];
  unsigned char rdepth[QUAD_DEPTH];
  unsigned sp = 0, depth = 0, panels = 0;
  for (;;) {
    real q[4], mid = K(0.5) * (a + b), tol = dens * (b - a);
    gk_panel(c, a, b, xc, q);
    panels++;
    if (depth >= QUAD_DEPTH || panels >= QUAD_PANELS ||
        (FN(fabs)(q[0] - q[2]) <= tol && FN(fabs)(q[1] - q[3]) <= tol * mscale) || mid <= a || mid >= b) {
      *area += q[0];
      *mom += q[1];
      if (sp == 0) return;
      sp--;
      a = b;
      b = right[sp];
      depth = rdepth[sp];
      continue;
    }
    depth++; /* < QUAD_DEPTH here, and one entry per level is pending */
    right[sp] = b;
    rdepth[sp] = (unsigned char)depth;
    sp++;
    b = mid;
  }
}

/* An upper bound of the aggregate's height, to scale the tolerance. */
static real height_bound(const ctx *c) {
  real h = K(0.0);
  for (unsigned i = 0; i < c->noa; i++) h += c->oa[i].w > K(0.0) ? c->oa[i].w : K(0.0);
  return h < K(1.0) || c->accu == FZ_SNORM_SUM ? h : K(1.0);
}

#define QUAD_REL FZ_TOL(1e-13, 2e-6)

static real quad_area(const ctx *c, real a, real b, real lo, real hi) {
  real A = K(0.0), M = K(0.0);
  real dens = QUAD_REL * height_bound(c) * c->ys;
  quad(c, a, b, K(0.5) * (lo + hi), dens, hi - lo, &A, &M);
  return A;
}

/* Maxima of a smooth aggregate, numerically: a grid of samples per split
 * interval, golden-section refinement of the best one, then bisection for
 * the edges of the set where the aggregate is within MAX_REL of its peak. */
#define GRID 64

static real golden_max(const ctx *c, real a, real b, real *ybest) {
  const real r = K(0.6180339887498949);
  real x1 = b - r * (b - a), x2 = a + r * (b - a);
  real f1 = agg(c, x1), f2 = agg(c, x2);
  for (int it = 0; it < 90 && b - a > K(0.0); it++) {
    if (f1 >= f2) { b = x2; x2 = x1; f2 = f1; x1 = b - r * (b - a); f1 = agg(c, x1); }
    else { a = x1; x1 = x2; f1 = f2; x2 = a + r * (b - a); f2 = agg(c, x2); }
  }
  *ybest = f1 > f2 ? f1 : f2;
  return f1 > f2 ? x1 : x2;
}

/* Edge of {agg >= thr} between xo (outside) and xi (inside). */
static real edge(const ctx *c, real xo, real xi, real thr) {
  for (int it = 0; it < 100; it++) {
    real xm = K(0.5) * (xo + xi);
    if (feq(xm, xo) || feq(xm, xi)) break;
    if (agg(c, xm) >= thr) xi = xm; else xo = xm;
  }
  return xi;
}

static int num_maxima(ctx *c, fz_method method, real *res) {
  real ymax = -K(1.0), xbest = FZ_NAN, dxbest = K(0.0);
  unsigned kbest = 0;
  for (unsigned k = 0; k + 1 < c->nbp; k++) {
    real a = c->bp[k], b = c->bp[k + 1], dx = (b - a) / GRID;
    for (int i = 0; i <= GRID; i++) {
      real x = i == GRID ? b : a + dx * (real)i, y = agg(c, x);
      if (y > ymax) { ymax = y; xbest = x; dxbest = dx; kbest = k; }
    }
  }
  if (!(ymax > K(0.0))) return 0;
  /* refine the peak inside the split interval that holds it */
  real lo = c->bp[kbest], hi = c->bp[kbest + 1], yg;
  real ga = xbest - dxbest > lo ? xbest - dxbest : lo;
  real gb = xbest + dxbest < hi ? xbest + dxbest : hi;
  real xg = golden_max(c, ga, gb, &yg);
  if (yg > ymax) ymax = yg; else xg = xbest;
  /* a plateau is where the aggregate equals its peak exactly: clipped
   * levels compare equal bit for bit, smooth peaks are single points */
  real thr = ymax;
  real lm = FZ_NAN, rm = FZ_NAN, mmend = FZ_NAN;
  real prev = FZ_NAN;
  int inplateau = 0, firstdone = 0;
  for (unsigned k = 0; k + 1 < c->nbp; k++) {
    real a = c->bp[k], b = c->bp[k + 1], dx = (b - a) / GRID;
    for (int i = 0; i <= GRID; i++) {
      real x = i == GRID ? b : a + dx * (real)i;
      int in = agg(c, x) >= thr;
      if (in) {
        if (is_nan(lm)) lm = !is_nan(prev) ? edge(c, prev, x, thr) : x;
        if (!firstdone) inplateau = 1;
        rm = x;
      } else {
        if (!is_nan(rm) && feq(rm, prev)) rm = edge(c, x, prev, thr);
        if (inplateau && !firstdone) { mmend = edge(c, x, prev, thr); firstdone = 1; }
      }
      prev = x;
    }
  }
  if (inplateau && !firstdone) mmend = rm;
  if (is_nan(lm)) lm = rm = mmend = xg; /* a peak narrower than the grid */
  if (xg < lm) lm = xg;
  if (xg > rm) rm = xg;
  if (is_nan(mmend)) mmend = lm;
  *res = method == FZ_METHOD_LM ? lm : method == FZ_METHOD_RM ? rm : K(0.5) * (lm + mmend);
  return 1;
}

/* Maxima under MAX, from each activated term's own maxima: the aggregate
 * reaches its peak exactly where one of the terms that reach it does.  For
 * each term we know (per shape) the set where its membership peaks, a point
 * or an interval; a MIN clip below that peak widens it to the interval
 * where the membership is at least the clip level, found by bisection (the
 * shapes here are quasi-concave: each level set is one interval).  Smooth
 * peaks so stay points, even where a flat-topped Bell rounds to 1.0 over a
 * wide stretch.  Returns 0 when a term is of a shape this does not know. */
typedef struct { real v, l, r; } peak;

/* The end of {mu >= w} going from `in` (inside) towards `out`: out itself
 * when the set reaches it, else bisected to the last bit. */
#define BISECT_MAX 1200 /* more halvings than lie between any two doubles in [-2, 2] */
static real level_edge(const ctx *c, const fz_act *a, real in, real out) {
  if (mu_at(c, a->term, out) >= a->w) return out;
  for (int it = 0; it < BISECT_MAX; it++) {
    real xm = K(0.5) * (in + out);
    if (!(xm > in || xm < in) || !(xm > out || xm < out)) return in;
    if (mu_at(c, a->term, xm) >= a->w) in = xm; else out = xm;
  }
  return in;
}

/* Where a term's activation peaks on [lo, hi]: p->l..p->r and the value.  Returns 0 when not
 * known in closed form (left to the numeric search). */
static int term_peak(const ctx *c, const fz_act *a, real lo, real hi, peak *p) {
  const fz_model *m = c->m;
  const fz_term *t = &m->terms[a->term];
  uint32_t f = t->first_param;
  real x = FZ_NAN, l = FZ_NAN, r = FZ_NAN;
#define P(i) prm(m, c->vs, f + (i))
#define CL(v) ((v) * c->isc < lo ? lo : (v) * c->isc > hi ? hi : (v) * c->isc) /* scaled */
  switch (t->shape) {
  case FZ_SHAPE_GAUSSIAN: case FZ_SHAPE_BELL: case FZ_SHAPE_COSINE: case FZ_SHAPE_SPIKE:
    x = CL(P(0));
    break;
  case FZ_SHAPE_GAUSSIANPRODUCT:
    if (P(0) > P(2)) return 0;
    l = CL(P(0)); r = CL(P(2));
    break;
  case FZ_SHAPE_SIGMOID:
    if (feq(P(1), K(0.0))) { l = lo; r = hi; } else x = P(1) > K(0.0) ? hi : lo;
    break;
  case FZ_SHAPE_SSHAPE: l = CL(P(1)); r = hi; break;
  case FZ_SHAPE_ZSHAPE: l = lo; r = CL(P(0)); break;
  case FZ_SHAPE_PISHAPE: l = CL(P(1)); r = CL(P(2)); break;
  case FZ_SHAPE_CONCAVE:
    if (P(0) <= P(1)) { l = CL(P(1)); r = hi; } else { l = lo; r = CL(P(1)); }
    break;
  case FZ_SHAPE_CONSTANT: case FZ_SHAPE_LINEAR: l = lo; r = hi; break;
  default: return 0;
  }
#undef CL
#undef P
  if (!is_nan(x)) l = r = x;
  real mu = mu_at(c, a->term, K(0.5) * (l + r));
  p->v = fz_tnorm_apply((fz_tnorm)a->act, mu, a->w);
  p->l = l;
  p->r = r;
  if (a->act == FZ_TNORM_MIN && mu > a->w) {
    /* the clip plateau: where mu >= w, out from the peak on both sides */
    p->l = level_edge(c, a, l, lo);
    p->r = level_edge(c, a, r, hi);
  }
  return 1;
}

static int envelope_maxima(ctx *c, fz_method method, real lo, real hi, real *res) {
  peak *pk = (peak *)(void *)c->aux; /* 3 doubles per activation fit in aux */
  if (3u * c->noa > c->bpcap) return 0;
  real ymax = K(0.0);
  for (unsigned i = 0; i < c->noa; i++) {
    if (!term_peak(c, &c->oa[i], lo, hi, &pk[i])) return 0;
    if (pk[i].v > ymax) ymax = pk[i].v;
  }
  if (!(ymax > K(0.0))) return 0;
  /* the peaks that reach the maximum, merged left to right: LM is the first
   * left end, RM the last right end, MM the middle of the first piece */
  real lm = hi, rm = lo, first_l = hi, first_r = hi;
  for (unsigned i = 0; i < c->noa; i++) {
    if (pk[i].v < ymax * (K(1.0) - MAX_REL)) continue;
    if (pk[i].l < lm) lm = pk[i].l;
    if (pk[i].r > rm) rm = pk[i].r;
  }
  first_l = lm;
  first_r = lm;
  for (int grown = 1; grown;) { /* grow the first piece while peaks touch it */
    grown = 0;
    for (unsigned i = 0; i < c->noa; i++)
      if (pk[i].v >= ymax * (K(1.0) - MAX_REL) && pk[i].l <= first_r && pk[i].r > first_r) {
        first_r = pk[i].r;
        grown = 1;
      }
  }
  *res = method == FZ_METHOD_LM ? lm : method == FZ_METHOD_RM ? rm : K(0.5) * (first_l + first_r);
  return 1;
}

static int quad_defuzzify(ctx *c, fz_method method, real lo, real hi, real *res) {
  if (method != FZ_METHOD_COG && method != FZ_METHOD_COA) {
    if (c->accu == FZ_SNORM_MAX && envelope_maxima(c, method, lo, hi, res)) return 1;
    return num_maxima(c, method, res);
  }
  real dens = QUAD_REL * height_bound(c) * c->ys, xc = K(0.5) * (lo + hi);
  real A = K(0.0), M = K(0.0);
  for (unsigned k = 0; k + 1 < c->nbp; k++) {
    real a0 = A;
    quad(c, c->bp[k], c->bp[k + 1], xc, dens, hi - lo, &A, &M);
    c->aux[k] = A - a0;
  }
  if (!(A > K(0.0))) return 0;
  if (method == FZ_METHOD_COG) {
    *res = xc + M / A;
    return 1;
  }
  /* bisector: the interval where the running area passes half, then Newton
   * on F(x) = area(a..x) - need, kept inside a shrinking bracket */
  real half = K(0.5) * A, cum = K(0.0);
  for (unsigned k = 0; k + 1 < c->nbp; k++) {
    if (cum + c->aux[k] < half && k + 2 < c->nbp) { cum += c->aux[k]; continue; }
    real a = c->bp[k], b = c->bp[k + 1], need = half - cum;
    real l = a, r = b, x = a + (b - a) * (c->aux[k] > K(0.0) ? need / c->aux[k] : K(0.5));
    for (int it = 0; it < 100 && r - l > K(4.0) * R_EPSILON * (FN(fabs)(l) + FN(fabs)(r)); it++) {
      real F = quad_area(c, a, x, lo, hi) - need;
      if (feq(F, K(0.0))) break;
      if (F > K(0.0)) r = x; else l = x;
      real f = agg(c, x) * c->ys, xn = f > K(0.0) ? x - F / f : K(0.5) * (l + r);
      if (!(xn > l && xn < r)) xn = K(0.5) * (l + r);
      if (feq(xn, x)) break;
      x = xn;
    }
    *res = x;
    return 1;
  }
  return 0;
}

/* --------------------------------------------------------- sampled mode */

/* jFuzzyLogic's continuous defuzzifiers (DefuzzifierContinuous and its
 * subclasses) over n samples: the aggregate is sampled at x = min, then
 * x += step, so the points drift off the grid as the sums of step round;
 * COG weighs those drifted x, while COA, LM, RM and MM answer min + step * i.
 * COA balances two sums grown from both ends (neither end sample counted);
 * it walks the samples backwards too, replaying the drift from one of
 * JFL_MARKS checkpoints. */
#define JFL_MARKS 64
static int jfl_sampled(ctx *c, unsigned n, fz_method method, real lo, real hi, real *res) {
  real step = (hi - lo) / (real)n, x = lo;
  if (method == FZ_METHOD_COG) {
    real sum = K(0.0), wsum = K(0.0);
    for (unsigned i = 0; i < n; i++, x += step) {
      real y = agg(c, x);
      sum += y;
      wsum += x * y;
    }
    if (sum <= K(0.0)) return 0;
    *res = wsum / sum;
    return 1;
  }
  if (method == FZ_METHOD_COA) {
    real mark[JFL_MARKS + 1];
    unsigned span = n / JFL_MARKS + 1;
    for (unsigned i = 0; i < n; i++, x += step)
      if (i % span == 0) mark[i / span] = x;
    real slo = K(0.0), shi = K(0.0), xl = lo;
    unsigned low = 0, high = n - 1;
    while (low < high) {
      if (slo <= shi) {
        low++;
        xl += step;
        slo += agg(c, xl);
      } else {
        high--;
        real xh = mark[high / span];
        for (unsigned i = high / span * span; i < high; i++) xh += step;
        shi += agg(c, xh);
      }
    }
    if (slo <= K(0.0)) return 0;
    *res = lo + step * (real)low;
    return 1;
  }
  /* maxima: LM the first sample above all before it, RM the last at least
   * as high, MM the mean of every sample equal to the maximum */
  real ymax = K(0.0), xm = K(0.0), sum = K(0.0);
  unsigned cnt = 0;
  for (unsigned i = 0; i < n; i++, x += step) {
    real y = agg(c, x);
    if (method == FZ_METHOD_LM ? y > ymax : y >= ymax) {
      ymax = y;
      xm = lo + step * (real)i;
    }
  }
  if (ymax <= K(0.0)) return 0;
  if (method == FZ_METHOD_MM) {
    x = lo;
    for (unsigned i = 0; i < n; i++, x += step)
      if (feq(agg(c, x), ymax)) {
        sum += lo + step * (real)i;
        cnt++;
      }
    xm = sum / (real)cnt;
  }
  *res = xm;
  return 1;
}

static int sampled_defuzzify(ctx *c, const fz_options *opt, fz_method method, real lo,
                             real hi, real *res) {
  unsigned n = opt->samples ? opt->samples : 100;
  if (c->m->dialect == FZ_DIALECT_JFUZZYLOGIC && opt->rule == FZ_SAMPLE_LEFT)
    return jfl_sampled(c, n, method, lo, hi, res);
  int mid = opt->rule == FZ_SAMPLE_MIDPOINT;
  real dx = opt->rule == FZ_SAMPLE_EDGES ? (n > 1 ? (hi - lo) / (real)(n - 1) : K(0.0))
                                           : (hi - lo) / (real)n;
#define XS(i) (mid ? lo + ((real)(i) + K(0.5)) * dx : lo + (real)(i) * dx)
  if (method == FZ_METHOD_COG) { /* heights scaled: only the ratio counts */
    real area = K(0.0), mom = K(0.0);
    for (unsigned i = 0; i < n; i++) {
      real x = XS(i), y = agg(c, x) * c->ys;
      area += y;
      mom += y * x;
    }
    if (!(area > K(0.0))) return 0;
    *res = mom / area;
    return 1;
  }
  if (method == FZ_METHOD_COA) {
    if (mid) {
      /* fuzzylite 6 Bisector: grow areas from both ends, the smaller first,
       * then weigh the two last points inversely by the areas */
      real la = K(0.0), ra = K(0.0), xl = lo, xr = hi;
      unsigned l = 0, r = 0;
      for (unsigned k = 0; k < n; k++) {
        if (la < ra || fl_eq(la, ra)) { xl = lo + ((real)l + K(0.5)) * dx; la += agg(c, xl); l++; }
        else { xr = hi - ((real)r + K(0.5)) * dx; ra += agg(c, xr); r++; }
      }
      if (!(la + ra > K(0.0))) return 0;
      *res = (la * xr + ra * xl) / (la + ra);
      return 1;
    }
    real total = K(0.0), cum = K(0.0);
    for (unsigned i = 0; i < n; i++) total += agg(c, XS(i));
    if (!(total > K(0.0))) return 0;
    for (unsigned i = 0; i < n; i++) {
      cum += agg(c, XS(i));
      if (cum >= K(0.5) * total) { *res = XS(i); return 1; }
    }
    *res = XS(n - 1);
    return 1;
  }
  /* maxima: fuzzylite compares with its tolerance, the others exactly;
   * MM is the first plateau's middle for fuzzylite, the mean of every
   * maximal sample otherwise (MATLAB's mom) */
  real ymax = -K(1.0), xs = FZ_NAN, xl = FZ_NAN, sum = K(0.0);
  unsigned cnt = 0;
  int same = 0;
  for (unsigned i = 0; i < n; i++) {
    real x = XS(i), y = agg(c, x);
    if (mid) {
      if (method == FZ_METHOD_RM) {
        if (y > ymax || fl_eq(y, ymax)) { ymax = y; xl = x; }
      } else if (fl_gt(y, ymax)) {
        ymax = y; xs = xl = x; same = 1;
      } else if (fl_eq(y, ymax) && same) {
        xl = x;
      } else if (y < ymax && !fl_eq(y, ymax)) {
        same = 0;
      }
    } else {
      if (y > ymax) { ymax = y; xs = xl = x; sum = x; cnt = 1; }
      else if (feq(y, ymax)) { xl = x; sum += x; cnt++; }
    }
  }
#undef XS
  if (!(ymax > K(0.0))) return 0;
  if (method == FZ_METHOD_LM) *res = xs;
  else if (method == FZ_METHOD_RM) *res = xl;
  else *res = mid ? K(0.5) * (xs + xl) : sum / (real)cnt;
  return 1;
}

/* ----------------------------------------------- singletons and Sugeno */

static int is_point_valued(uint8_t shape) {
  return shape == FZ_SHAPE_SINGLETON || shape == FZ_SHAPE_SINGLETONS ||
         shape == FZ_SHAPE_CONSTANT || shape == FZ_SHAPE_LINEAR;
}

/* fuzzylite 6.0's Tsukamoto values (Sigmoid, SShape, ZShape, Concave
 * ::tsukamoto), as Debian's fuzzylite computes them: degrees within 1e-6 of
 * 0 or 1 take an end of the range, the S and Z shapes pick the nearer of
 * two candidates (the second off its side), Concave divides by its
 * membership at w.  Fixed in fuzzylite 7; reproduced under its dialect. */
static real fl6_inverse(const ctx *c, const fz_act *a, real lo, real hi) {
  const fz_model *m = c->m;
  const fz_term *t = &m->terms[a->term];
  uint32_t f = t->first_param;
  real w = a->w;
#define P(i) prm(m, c->vs, f + (i))
  switch (t->shape) {
  case FZ_SHAPE_SIGMOID:
    if (fl_eq(w, K(1.0))) return P(1) >= K(0.0) || fl_eq(P(1), K(0.0)) ? hi : lo;
    if (fl_eq(w, K(0.0))) return P(1) >= K(0.0) || fl_eq(P(1), K(0.0)) ? lo : hi;
    return P(0) + FN(log)(K(1.0) / w - K(1.0)) / -P(1);
  case FZ_SHAPE_SSHAPE:
  case FZ_SHAPE_ZSHAPE: {
    real d = P(1) - P(0), s = t->shape == FZ_SHAPE_SSHAPE ? w : -(w - K(1.0));
    real za = P(0) + FN(sqrt)(K(0.5) * s * d * d);
    real zb = P(1) + FN(sqrt)((t->shape == FZ_SHAPE_SSHAPE ? -K(0.5) * (w - K(1.0)) : K(0.5) * w) * d * d);
    return FN(fabs)(w - mu_term(m, c->vs, a->term, za)) < FN(fabs)(w - mu_term(m, c->vs, a->term, zb)) ? za : zb;
  }
  case FZ_SHAPE_CONCAVE: {
    /* its membership at w with fuzzylite's comparisons (Concave::membership) */
    real i = P(0), e = P(1), mu = K(1.0);
    if (i <= e || fl_eq(i, e)) {
      if (w < e && !fl_eq(w, e)) mu = (e - i) / (K(2.0) * e - i - w);
    } else if (fl_gt(w, e)) {
      mu = (i - e) / (i - K(2.0) * e + w);
    }
    return (i - e) / mu + K(2.0) * e - i;
  }
  default: return FZ_NAN;
  }
#undef P
}

/* Inverse of a monotonic term at degree w (Tsukamoto), NaN if not one;
 * in scaled units, as lo and hi are. */
static real inverse_raw(const ctx *c, const fz_act *a, real lo, real hi);
static real inverse(const ctx *c, const fz_act *a, real lo, real hi) {
  real w = a->w;
  const fz_term *t = &c->m->terms[a->term];
  int end = c->m->dialect == FZ_DIALECT_FUZZYLITE ? fl_eq(w, K(1.0)) || fl_eq(w, K(0.0)) : w >= K(1.0) || w <= K(0.0);
  if (t->shape == FZ_SHAPE_SIGMOID && end) return inverse_raw(c, a, lo, hi); /* an end of the range */
  return inverse_raw(c, a, lo, hi) * c->isc;
}
static real inverse_raw(const ctx *c, const fz_act *a, real lo, real hi) {
  const fz_model *m = c->m;
  const fz_term *t = &m->terms[a->term];
  uint32_t f = t->first_param;
  real w = a->w;
  if (m->dialect == FZ_DIALECT_FUZZYLITE && t->shape != FZ_SHAPE_POINTS) return fl6_inverse(c, a, lo, hi);
#define P(i) prm(m, c->vs, f + (i))
  switch (t->shape) {
  case FZ_SHAPE_POINTS: { /* first x where the points reach w */
    unsigned n = t->nparams / 2u;
    for (unsigned i = 0; i + 1 < n; i++) {
      real y0 = py(m, c->vs, t, i), y1 = py(m, c->vs, t, i + 1);
      real x0 = px(m, c->vs, t, i), x1 = px(m, c->vs, t, i + 1);
      if ((y0 - w) * (y1 - w) <= K(0.0) && !feq(y0, y1)) return x0 + (w - y0) * (x1 - x0) / (y1 - y0);
    }
    return FZ_NAN;
  }
  case FZ_SHAPE_SIGMOID:
    if (w >= K(1.0)) return P(1) >= K(0.0) ? hi : lo;
    if (w <= K(0.0)) return P(1) >= K(0.0) ? lo : hi;
    return P(0) - FN(log)(K(1.0) / w - K(1.0)) / P(1);
  case FZ_SHAPE_SSHAPE:
  case FZ_SHAPE_ZSHAPE: {
    real s = P(0), e = P(1), v = t->shape == FZ_SHAPE_SSHAPE ? w : K(1.0) - w;
    return v <= K(0.5) ? s + (e - s) * FN(sqrt)(K(0.5) * v) : e - (e - s) * FN(sqrt)(K(0.5) * (K(1.0) - v));
  }
  case FZ_SHAPE_CONCAVE: {
    real i = P(0), e = P(1);
    if (!(w > K(0.0))) return FZ_NAN;
    return i <= e ? K(2.0) * e - i - (e - i) / w : K(2.0) * e - i + (i - e) / w;
  }
  default: return FZ_NAN;
  }
#undef P
}

/* Value a term stands for in a weighted average, scaled. */
static real term_value(const ctx *c, const fz_act *a, real lo, real hi) {
  const fz_term *t = &c->m->terms[a->term];
  switch (t->shape) {
  case FZ_SHAPE_SINGLETON: return prm(c->m, c->vs, t->first_param) * c->isc;
  case FZ_SHAPE_CONSTANT: return prm(c->m, c->vs, t->first_param) * c->isc;
  case FZ_SHAPE_LINEAR: return linear_value(c->m, c->vs, t, c->se);
  case FZ_SHAPE_FUNCTION: return mu_term(c->m, c->vs, a->term, a->w) * c->isc;
  default: return inverse(c, a, lo, hi);
  }
}

/* The values are scaled by the largest finite one (point_extent), so the
 * sums cannot overflow; a value beyond the doubles (+-inf) makes the result
 * +-inf, which fz_eval bounds to the RANGE, or NaN (DEFAULT) when there are
 * both. */
static int weighted(const ctx *c, fz_method method, real lo, real hi, real *res) {
  real sum = K(0.0), wsum = K(0.0);
  for (unsigned i = 0; i < c->noa; i++) {
    const fz_act *a = &c->oa[i];
    real z = term_value(c, a, lo, hi), w = a->w * c->ys;
    sum += w * z;
    wsum += w;
  }
  if (method == FZ_METHOD_WSUM) sum /= c->ys; /* a sum, not a ratio: unscale */
  if (method == FZ_METHOD_WSUM) { *res = sum; return c->noa > 0; }
  if (!(wsum > K(0.0))) return 0;
  *res = sum / wsum;
  return 1;
}

/* COGS (and COA / maxima over spikes): each spike at x gets act(w, y),
 * spikes at the same x are accumulated with ACCU, spikes outside the range
 * are dropped as any term is clipped to it.  A term that is not a spike
 * stands for the x where it reaches its degree (Tsukamoto: monotonic terms;
 * fuzzylite writes its WeightedAverage as COGS). */
static int singletons(ctx *c, fz_method method, real lo, real hi, real *res) {
  const fz_model *m = c->m;
  unsigned n = 0;
  for (unsigned i = 0; i < c->noa; i++) {
    const fz_act *a = &c->oa[i];
    const fz_term *t = &m->terms[a->term];
    unsigned ns = t->shape == FZ_SHAPE_SINGLETONS ? t->nparams / 2u : 1u;
    for (unsigned k = 0; k < ns; k++) {
      real x, y = K(1.0);
      if (t->shape == FZ_SHAPE_SINGLETONS) { x = px(m, c->vs, t, k) * c->isc; y = py(m, c->vs, t, k); }
      else x = term_value(c, a, lo, hi); /* Singleton, Constant, Linear; Tsukamoto */
      if (!(x >= lo && x <= hi)) continue;
      real v = fz_tnorm_apply((fz_tnorm)a->act, y, a->w);
      unsigned j = 0;
      while (j < n && !feq(c->bp[j], x)) j++;
      if (j < n) c->aux[j] = fz_snorm_apply((fz_snorm)c->accu, c->aux[j], v);
      else if (n < c->bpcap) { c->bp[n] = x; c->aux[n] = fz_snorm_apply((fz_snorm)c->accu, K(0.0), v); n++; }
    }
  }
  /* insertion sort by x, carrying the weights */
  for (unsigned i = 1; i < n; i++) {
    real x = c->bp[i], v = c->aux[i];
    unsigned j = i;
    for (; j > 0 && c->bp[j - 1] > x; j--) { c->bp[j] = c->bp[j - 1]; c->aux[j] = c->aux[j - 1]; }
    c->bp[j] = x;
    c->aux[j] = v;
  }
  real sw = K(0.0), sxw = K(0.0), ymax = K(0.0);
  for (unsigned j = 0; j < n; j++) {
    sw += c->aux[j] * c->ys;
    sxw += c->bp[j] * (c->aux[j] * c->ys);
    if (c->aux[j] > ymax) ymax = c->aux[j];
  }
  if (!(sw > K(0.0))) return 0;
  if (method == FZ_METHOD_COA) {
    real cum = K(0.0);
    for (unsigned j = 0; j < n; j++) {
      cum += c->aux[j] * c->ys;
      if (cum >= K(0.5) * sw) { *res = c->bp[j]; return 1; }
    }
    return 0;
  }
  if (method == FZ_METHOD_LM || method == FZ_METHOD_RM || method == FZ_METHOD_MM) {
    real l = FZ_NAN, r = FZ_NAN;
    for (unsigned j = 0; j < n; j++)
      if (c->aux[j] >= ymax * (K(1.0) - MAX_REL)) { if (is_nan(l)) l = c->bp[j]; r = c->bp[j]; }
    *res = method == FZ_METHOD_LM ? l : method == FZ_METHOD_RM ? r : K(0.5) * (l + r);
    return 1;
  }
  *res = sxw / sw; /* COG, COGS */
  return 1;
}

/* ---------------------------------------------------------- defuzzify */

static int is_exact_pl(const ctx *c) {
  if (c->accu != FZ_SNORM_MAX && c->accu != FZ_SNORM_BSUM && c->accu != FZ_SNORM_NSUM &&
      c->accu != FZ_SNORM_SUM)
    return 0;
  for (unsigned i = 0; i < c->noa; i++) {
    const fz_act *a = &c->oa[i];
    if (c->m->terms[a->term].shape != FZ_SHAPE_POINTS) return 0;
    if (a->act != FZ_TNORM_MIN && a->act != FZ_TNORM_PROD) return 0;
  }
  return 1;
}

/* The scales of the output at hand (see the top): x = xs * 2^se with the
 * range's larger end in [0.5, 1) (or 2^-1021 and 2^1023 at the extremes),
 * heights times ys = 2^k >= 1 with the highest activation in [0.5, 1). */
static void set_scales(ctx *c, real lo, real hi) {
  int e = 0, k = 0;
  real big = FN(fmax)(FN(fabs)(lo), FN(fabs)(hi)), w = K(0.0);
  if (big > K(0.0)) (void)FN(frexp)(big, &e);
  if (e > R_MAX_EXP - 1) e = R_MAX_EXP - 1;
  if (e < R_MIN_EXP) e = R_MIN_EXP;
  c->se = e;
  c->sc = FN(ldexp)(K(1.0), e);
  c->isc = FN(ldexp)(K(1.0), -e);
  for (unsigned i = 0; i < c->noa; i++)
    if (c->oa[i].w > w) w = c->oa[i].w;
  if (w > K(0.0) && w < K(0.5)) {
    (void)FN(frexp)(w, &k);
    k = -k < 1020 ? -k : 1020;
  }
  c->ys = FN(ldexp)(K(1.0), k);
}

/* The largest finite |x| the activations stand for, at scale 1: an output
 * of point values (singletons, Sugeno terms) is scaled by them, not by its
 * range, which may be unbounded (no RANGE, Linear terms). */
static real point_extent(const ctx *c, real lo, real hi) {
  real big = K(0.0);
  for (unsigned i = 0; i < c->noa; i++) {
    const fz_act *a = &c->oa[i];
    const fz_term *t = &c->m->terms[a->term];
    unsigned ns = t->shape == FZ_SHAPE_SINGLETONS ? t->nparams / 2u : 1u;
    for (unsigned k = 0; k < ns; k++) {
      real x = FN(fabs)(t->shape == FZ_SHAPE_SINGLETONS ? px(c->m, c->vs, t, k) : term_value(c, a, lo, hi));
      if (x <= R_MAX && x > big) big = x;
    }
  }
  return big;
}

/* Defuzzifies the output at hand over the scaled range [lo, hi] into the
 * scaled *res; returns 0 when it takes its DEFAULT. */
static int defuzzify_scaled(ctx *c, const fz_options *opt, fz_method method, int allpoint,
                            real lo, real hi, real *res) {
  if (method == FZ_METHOD_WAVG || method == FZ_METHOD_WSUM) return weighted(c, method, lo, hi, res);
  if (method == FZ_METHOD_COGS || allpoint) return singletons(c, method, lo, hi, res);
  if (!(hi > lo)) return 0;
  if (opt && opt->centroid == FZ_CENTROID_SAMPLED)
    return sampled_defuzzify(c, opt, method, lo, hi, res);
  collect_marks(c, lo, hi);
  if (is_exact_pl(c) && 2u * c->noa <= c->bpcap) return pl_defuzzify(c, method, res);
  if (c->accu == FZ_SNORM_MAX) pair_crossings(c, lo, hi);
  return quad_defuzzify(c, method, lo, hi, res);
}

/* Defuzzifies output variable v; returns 0 when it takes its DEFAULT (no
 * activation, no area, or no number). */
static int defuzzify(ctx *c, const fz_options *opt, unsigned v, real *res) {
  const fz_model *m = c->m;
  const fz_var *var = &m->vars[v];
  c->noa = 0;
  c->accu = var->accu;
  int allpoint = 1;
  for (unsigned i = 0; i < c->nacts; i++)
    if (c->acts[i].var == v) {
      c->oa[c->noa++] = c->acts[i];
      if (!is_point_valued(m->terms[c->acts[i].term].shape)) allpoint = 0;
    }
  if (c->noa == 0) return 0;
  /* a range without RANGE may be unbounded: work within the doubles */
  real lo = var->min > -R_MAX ? var->min : -R_MAX, hi = var->max < R_MAX ? var->max : R_MAX;
  fz_method method = (fz_method)var->method;
  if (method == FZ_METHOD_WAVG || method == FZ_METHOD_WSUM || method == FZ_METHOD_COGS || allpoint) {
    set_scales(c, K(0.0), K(0.0));
    set_scales(c, K(0.0), point_extent(c, lo, hi));
  } else {
    set_scales(c, lo, hi);
  }
  real r, slo = lo * c->isc, shi = hi * c->isc;
  if (!defuzzify_scaled(c, opt, method, allpoint, slo, shi, &r) || is_nan(r)) return 0;
  /* what integrates or picks over the range lies in it but for rounding;
   * a weighted average or sum of Sugeno terms may lie outside, as in
   * fuzzylite (whose own cubic_approximator example does) */
  if (method != FZ_METHOD_WAVG && method != FZ_METHOD_WSUM) r = r < slo ? slo : r > shi ? shi : r;
  *res = r * c->sc;
  return 1;
}

/* An output is finite: beyond the doubles (a weighted sum of huge Sugeno
 * values) it is the end of its RANGE on that side, or +-DBL_MAX. */
static real bound(const fz_var *var, real r) {
  if (r > R_MAX) return var->has_range ? var->max : R_MAX;
  if (r < -R_MAX) return var->has_range ? var->min : -R_MAX;
  return r;
}

static void set_default(const fz_var *var, real *out) {
  if (var->default_kind == FZ_DEFAULT_NC) return;
  *out = var->default_kind == FZ_DEFAULT_NAN ? FZ_NAN : var->default_value;
}

int fz_eval(const fz_model *m, const fz_options *opt, const real *in, real *out,
            void *ws, size_t ws_size) {
  ws_layout_t L = ws_layout(m);
  if (!ws || ws_size < L.total) return -1;
  uintptr_t base = ((uintptr_t)ws + (sizeof(real) - 1)) & ~(uintptr_t)(sizeof(real) - 1);
  char *p = (char *)base;
  ctx c = {0};
  c.m = m;
  c.val = (real *)(void *)(p + L.val);
  c.stack = (real *)(void *)(p + L.stack);
  c.bp = (real *)(void *)(p + L.bp);
  c.aux = (real *)(void *)(p + L.aux);
  c.bpcap = L.bpcap;
  c.acts = (fz_act *)(void *)(p + L.acts);
  c.oa = (fz_act *)(void *)(p + L.oacts);
  c.vs.v = c.val;
  c.vs.by_var = 1;
  real min_degree = opt ? opt->min_degree : K(0.0);
  if (m->min_degree > min_degree) min_degree = m->min_degree;

  int nan_in = 0;
  for (uint16_t k = 0; k < m->nvars; k++) c.val[k] = K(0.0);
  /* a FUNCTION term may read an output: the value it has so far (the
   * caller's out[] until it is defuzzified, as fuzzylite does) */
  for (uint16_t k = 0; k < m->noutputs; k++) c.val[m->outputs[k]] = out[k];
  for (uint16_t k = 0; k < m->ninputs; k++) {
    const fz_var *var = &m->vars[m->inputs[k]];
    real x = in[k];
    /* clamp to an explicit RANGE; a range estimated from the terms (no
     * RANGE written) is not a limit, and jFuzzyLogic does not clamp */
    if (is_nan(x)) nan_in = 1;
    else if (var->has_range && x < var->min) x = var->min;
    else if (var->has_range && x > var->max) x = var->max;
    c.val[m->inputs[k]] = x;
  }
  if (nan_in) {
    for (uint16_t k = 0; k < m->noutputs; k++) set_default(&m->vars[m->outputs[k]], &out[k]);
    return 0;
  }

  /* fire the rules in order, block by block (fuzzylite's General activation) */
  for (uint16_t b = 0; b < m->nblocks; b++) {
    const fz_block *blk = &m->blocks[b];
    for (uint32_t r = blk->first_rule; r < blk->first_rule + blk->nrules; r++) {
      const fz_rule *rule = &m->rules[r];
      real d = rule->weight * premise(m, &c, c.vs, c.stack, r);
      if (!(d > K(0.0) && d >= min_degree)) continue; /* also NaN */
      for (uint16_t k = 0; k < rule->nconcl; k++) {
        const fz_concl *cc = &m->concls[rule->first_concl + k];
        real w = d;
        /* fuzzylite 6 applies a consequent's hedges to the degree */
        for (unsigned h = 0; h < cc->nhedges; h++) w = fz_hedge_apply((fz_hedge)cc->hedges[h], w);
        fz_act *a = &c.acts[c.nacts++];
        a->var = cc->var;
        a->term = cc->term;
        a->act = blk->act;
        a->w = w;
      }
    }
  }

  for (uint16_t k = 0; k < m->noutputs; k++) {
    unsigned v = m->outputs[k];
    real r;
    if (defuzzify(&c, opt, v, &r)) out[k] = bound(&m->vars[v], r);
    else set_default(&m->vars[v], &out[k]);
    c.val[v] = out[k];
  }
  return 0;
}
