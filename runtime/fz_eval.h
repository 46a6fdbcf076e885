/* fz_eval.h: the exact reference evaluator over a flat model (fz_model.h).
 *
 * Plain C, no heap, no stdio: the caller passes a workspace of
 * fz_workspace_size(m) bytes.  Every back end is tested against this.
 *
 * Inputs and outputs are arrays in the order of m->inputs and m->outputs.
 * Inputs are clamped to their variable's range (when it was given: with
 * has_range == 0 it is only an estimate and is not enforced); a NaN input makes every
 * output take its DEFAULT.  out[] is read as well as written: an output
 * whose DEFAULT is NC keeps the value it had when no rule fires.
 *
 * Every output is finite: a centroid, bisector or maximum lies within the
 * output's RANGE whatever its magnitude (the work is scaled, see
 * fz_eval.c); a weighted average or sum of Sugeno terms may lie outside
 * it, as in fuzzylite, but one beyond the doubles is the RANGE's end (or
 * +-DBL_MAX without a RANGE); an output that is no number takes its
 * DEFAULT.  Work, stack and time per call are bounded: no recursion.
 */
#ifndef FZ_EVAL_H
#define FZ_EVAL_H

#include <stddef.h>
#include "fz_model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  FZ_CENTROID_EXACT,     /* breakpoints of the aggregate; quadrature for smooth shapes */
  FZ_CENTROID_SAMPLED    /* fixed samples, to reproduce a sampling peer            */
} fz_centroid_mode;

typedef enum {
  FZ_SAMPLE_MIDPOINT,    /* x_i = min + (i + 0.5) dx, i < N   (fuzzylite)          */
  FZ_SAMPLE_LEFT,        /* x_i = min + i dx, i < N (jFuzzyLogic; a jfuzzylogic  */
                         /* model steps x += dx and uses its arithmetic)         */
  FZ_SAMPLE_EDGES        /* x_i = min + i (max-min)/(N-1), i < N (MATLAB linspace) */
} fz_sample_rule;

/* The options and the functions, in double (fz_options, fz_eval, ...:
 * runtime/fz_eval.c, the exact reference) and in float (fz_options_f,
 * fz_eval_f, ... over an fz_model_f: runtime/fz_eval_f.c, the same code
 * computing in float with float libm, for FPU-single cores).  Link the
 * object of the precision you call. */
#define FZ_EVAL_API(R, S)                                                          \
  typedef struct {                                                                 \
    fz_centroid_mode centroid;                                                     \
    unsigned samples; /* FZ_CENTROID_SAMPLED: N */                                 \
    fz_sample_rule rule;                                                           \
    /* A rule fires when its degree (weight included) is > 0 and >= min_degree.   \
     * 0 (the default) is exact; fuzzylite 6 behaves as 1e-6, the tolerance of     \
     * its comparisons (fl::fuzzylite::macheps).  The model's own min_degree      \
     * (its dialect's) applies too: the larger of the two. */                      \
    R min_degree;                                                                  \
  } fz_options##S;                                                                 \
  /* Bytes of workspace fz_eval needs for this model (0 never). */                 \
  size_t fz_workspace_size##S(const fz_model##S *m);                               \
  /* Evaluates every rule block; returns 0, or -1 if ws_size is too small. */      \
  int fz_eval##S(const fz_model##S *m, const fz_options##S *opt, const R *in,      \
                 R *out, void *ws, size_t ws_size);                                \
  /* Membership of term t at x; `in` supplies variable-valued parameters           \
   * (may be NULL when m->param_var is NULL). */                                   \
  R fz_membership##S(const fz_model##S *m, unsigned t, R x, const R *in);          \
  R fz_tnorm_apply##S(fz_tnorm op, R a, R b);                                      \
  R fz_snorm_apply##S(fz_snorm op, R a, R b);                                      \
  R fz_hedge_apply##S(fz_hedge h, R mu);                                           \
  /* Premise degree of rule r (before its weight) given each input's value in      \
   * `in` (m->inputs order).  A premise on an output (fuzzylite's chained          \
   * rules) counts 0 here; fz_eval reads it from the activations so far. */        \
  R fz_rule_degree##S(const fz_model##S *m, unsigned r, const R *in);

FZ_EVAL_API(double, )
FZ_EVAL_API(float, _f)
#undef FZ_EVAL_API

#ifdef __cplusplus
}
#endif

#endif
