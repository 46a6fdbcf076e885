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

typedef struct {
  fz_centroid_mode centroid;
  unsigned samples;      /* FZ_CENTROID_SAMPLED: N                               */
  fz_sample_rule rule;
  /* A rule fires when its degree (weight included) is > 0 and >= min_degree.
   * 0 (the default) is exact; fuzzylite 6 behaves as 1e-6, the tolerance of
   * its comparisons (fl::fuzzylite::macheps).  The model's own min_degree
   * (its dialect's) applies too: the larger of the two.                        */
  double min_degree;
} fz_options;

/* Bytes of workspace fz_eval needs for this model (0 never). */
size_t fz_workspace_size(const fz_model *m);

/* Evaluates every rule block; returns 0, or -1 if ws_size is too small. */
int fz_eval(const fz_model *m, const fz_options *opt, const double *in,
            double *out, void *ws, size_t ws_size);

/* Membership of term t at x; `in` supplies variable-valued parameters
 * (may be NULL when m->param_var is NULL). */
double fz_membership(const fz_model *m, unsigned t, double x, const double *in);

double fz_tnorm_apply(fz_tnorm op, double a, double b);
double fz_snorm_apply(fz_snorm op, double a, double b);
double fz_hedge_apply(fz_hedge h, double mu);

/* Premise degree of rule r (before its weight) given each input's value in
 * `in` (m->inputs order).  A premise on an output (fuzzylite's chained
 * rules) counts 0 here; fz_eval reads it from the activations so far. */
double fz_rule_degree(const fz_model *m, unsigned r, const double *in);

#ifdef __cplusplus
}
#endif

#endif
