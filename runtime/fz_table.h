/* fz_table.h: the small engine behind `fclc compile --emit table`.
 *
 * The generated file holds a model as const tables (input cells, rule index,
 * output segments; see fclc/emit_plan.c for how they are made) and calls
 * the engine of its precision, each in a file of its own so that a build
 * links only the one it uses:
 *
 *   --real double  fzt_eval_d, fzt_eval_grid_d      runtime/fz_table_d.c
 *   --real float   fzt_eval_f, fzt_eval_grid_f      runtime/fz_table_f.c
 *   --real q16     fzt_eval_q16, fzt_eval_grid_q16  runtime/fz_table_q16.c
 *
 * The float engine computes in float throughout, for FPUs without double
 * (Cortex-M4F); the q16 engine in integers only, for cores without an FPU
 * (Cortex-M0): no floating-point operation, so no soft-float library.  The
 * engines have no state and allocate nothing: the generated wrapper passes
 * the scratch arrays, sized for its model, on its own stack.
 *
 * Semantics are those of the reference evaluator (runtime/fz_eval.c) for the
 * models the table back end accepts: inputs clamped to their range, a NaN
 * input gives every output its DEFAULT (double and float), an output whose
 * aggregate has zero area takes its DEFAULT, and DEFAULT NC leaves y[] as the
 * caller passed it.
 *
 * q16 number formats (all two's complement integers):
 *   inputs and outputs   Q16.16 in int32_t: value = round(x * 65536)
 *   breakpoints          Q32.32 in int64_t: round(b * 2^32)
 *   degrees, mu, heights Q29 in int32_t: round(mu * 2^29), 0 .. 2^29
 *   input slopes         Q29 per Q32 unit in int64_t: round(slope * 2^29)
 *   output positions     Q29 of the output's normalised coordinate
 *                        u = (y - min) / (max - min), 0 .. 2^29
 *   areas and moments    Q58 in int64_t (the engine keeps six times the moment)
 */
#ifndef FZ_TABLE_H
#define FZ_TABLE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Most output terms that overlap in one segment.  A generated table states
 * what its model needs and stops the build (#error) when the engine's limit
 * is lower; -DFZT_MAX_SEG=2 (all FLmRB needs) drops the general envelope
 * walk from the engine, for small flash.  Compile the engine and the
 * generated file with the same value. */
#ifndef FZT_MAX_SEG
#define FZT_MAX_SEG 8
#endif
#define FZT_DEFAULT_COPY 0     /* out = default_value (a number or NaN)         */
#define FZT_DEFAULT_NC 1       /* out keeps its value                           */

/* The tables of one model in one precision: R is the type of degrees and
 * outputs, B of breakpoints and slopes (R itself but for q16). */
#define FZT_DECLARE_INPUT(R, B, S)                                                \
  typedef struct {                                                                \
    uint16_t nbrk;            /* breakpoints brk[0] = min .. brk[nbrk-1] = max */ \
    const B *brk;                                                                 \
    /* cell 2k: x == brk[k]; cell 2k+1: brk[k] < x < brk[k+1]; the nonzero     */ \
    /* terms of cell c are cterm[cell[c] .. cell[c+1]-1], each                  */ \
    /* mu = cy + (x - brk[k]) * cs                                               */ \
    const uint16_t *cell;     /* 2*nbrk entries                                 */ \
    const uint16_t *cterm;                                                        \
    const R *cy;                                                                  \
    const B *cs;                                                                  \
    /* bins: NULL, or the last breakpoint at or below each of nbin + 1 equal    */ \
    /* bins, every bin narrower than any gap: bin (x - brk[0]) * bscale (float  */ \
    /* and double; a hundredth of a bin lower, for rounding) or (x - brk[0])    */ \
    /* >> bshift (q16), then one comparison finds the breakpoint                */ \
    uint16_t nbin;                                                                \
    const uint16_t *bin;                                                          \
    R bscale;                                                                     \
    uint8_t bshift;                                                               \
  } fzt_input_##S;

/* Rule index and engine entry points, shared by every precision. */
#define FZT_DECLARE_MODEL(R, S)                                                   \
  typedef struct {                                                                \
    uint16_t nin, nout;                                                           \
    uint16_t maxact;          /* most nonzero terms of one input at one x       */ \
    uint8_t and_prod;         /* AND: 0 MIN, 1 PROD                             */ \
    uint8_t act_prod;         /* ACT: 0 MIN, 1 PROD                             */ \
    uint8_t sample_rule;      /* fz_sample_rule, when samples > 0               */ \
    uint32_t samples;         /* 0: exact centroid; else N samples              */ \
    R min_degree;             /* a rule fires when its degree is >= this        */ \
    const fzt_input_##S *in;                                                      \
    const fzt_output_##S *out;                                                    \
    /* dense grid: rule of a combination = sum term[i] * stride[i]; concluded    */ \
    /* term of output o: entry combo * nout + o of g4 (two 4-bit entries a byte, */ \
    /* low first), g8 or g16, whichever is set; gnone when none                  */ \
    const uint32_t *stride;   /* NULL: use the rule lists                       */ \
    const uint8_t *g4;                                                            \
    const uint8_t *g8;                                                            \
    const uint16_t *g16;                                                          \
    uint16_t gnone;                                                               \
    const R *gw;              /* grid weights, NULL when all are 1              */ \
    /* rule lists: rules afirst[t] .. afirst[t+1]-1 of arule are anchored on     */ \
    /* input term t (numbered term_off[i] + term); premise and conclusions of    */ \
    /* rule r are pin/pterm[pfirst[r] ..], cout/cterm[cfirst[r] ..]              */ \
    const uint16_t *term_off;                                                     \
    const uint32_t *afirst, *arule;                                               \
    const uint32_t *pfirst;                                                       \
    const uint16_t *pin, *pterm;                                                  \
    const uint32_t *cfirst;                                                       \
    const uint16_t *cout, *cterm;                                                 \
    const R *rw;              /* rule weights, NULL when all are 1              */ \
  } fzt_model_##S;                                                                \
                                                                                  \
  /* x[nin] in, y[nout] in/out; scratch: mu[nin*maxact],                         */ \
  /* t[nin*(maxact+2) + 2*nout], h[sum of the outputs' term counts + 1], which   */ \
  /* must come zeroed */                                                           \
  void fzt_eval_##S(const fzt_model_##S *m, const R *x, R *y, R *mu, uint16_t *t, \
                    R *h);                                                        \
  /* the same for a grid model with the exact centroid and min_degree 0 */       \
  void fzt_eval_grid_##S(const fzt_model_##S *m, const R *x, R *y, R *mu,         \
                         uint16_t *t, R *h);

#define FZT_DECLARE(R, S)                                                         \
  FZT_DECLARE_INPUT(R, R, S)                                                      \
  typedef struct {                                                                \
    R min, max;                                                                   \
    uint16_t nterms, nseg;                                                        \
    const R *p;               /* nseg+1 segment ends                            */ \
    const uint16_t *seg;      /* nseg+1 offsets: terms of segment j             */ \
    const uint16_t *sterm;    /* term, and its line from sya at p[j] ...        */ \
    const R *sya, *syb;       /* ... to syb at p[j+1]                           */ \
    uint8_t default_kind;     /* FZT_DEFAULT_*                                  */ \
    R default_value;                                                              \
    /* the partition closed form (fclc/emit.h), terms numbered by place: per    */ \
    /* term pc[5 t ..] (ACT PROD: pc[2 t ..]) and per term ps[2 t ..] (PROD:    */ \
    /* ps[3 t ..]) for the segment it shares with t + 1; NULL: the segments      */ \
    const R *pc, *ps;                                                             \
  } fzt_output_##S;                                                               \
  FZT_DECLARE_MODEL(R, S)

FZT_DECLARE(double, d)
FZT_DECLARE(float, f)

/* q16: an output's segments live in its normalised coordinate u (Q29);
 * y = min + u * span / 2^span_shift, in Q16.16. */
FZT_DECLARE_INPUT(int32_t, int64_t, q16)
typedef struct {
  int32_t min;              /* Q16.16                                         */
  uint32_t span;            /* (max - min) * 2^span_shift, < 2^32             */
  uint8_t span_shift;       /* >= 16                                          */
  uint16_t nterms, nseg;
  const int32_t *p;         /* nseg+1 segment ends, Q29 of u                  */
  const uint16_t *seg;
  const uint16_t *sterm;
  const int32_t *sya, *syb; /* Q29                                            */
  uint8_t default_kind;     /* FZT_DEFAULT_*                                  */
  int32_t default_value;    /* Q16.16                                         */
  const int32_t *pc, *ps;   /* the closed form, in u (Q29), or NULL           */
} fzt_output_q16;
FZT_DECLARE_MODEL(int32_t, q16)

#ifdef __cplusplus
}
#endif

#endif
