/* fz_model.h: the flat fuzzy model.
 *
 * This is the one data structure between the FCL front end (fclc/sema.c builds it)
 * and everything that reads a fuzzy system: the exact reference evaluator
 * (runtime/fz_eval.c) and every back end (fclc/emit_*.c).  It is a set of
 * arrays with integer indices and no pointers into a syntax tree, so a back end
 * is a printer over these arrays and the table back end can print the model
 * itself as const C initialisers.
 *
 * Conventions
 *  - All indices are 0-based and global within a model: fz_term.var indexes
 *    fz_model.vars, fz_var.first_term indexes fz_model.terms, and so on.
 *  - A term's parameters live in fz_model.params[first_param .. +nparams].
 *    When fz_model.param_var is non-NULL and param_var[i] >= 0, parameter i
 *    is not the constant params[i] but the current value of input variable
 *    param_var[i] (jFuzzyLogic's "x may name a variable", e.g. `(low, 1)`;
 *    in a FUNCTION term it may name an output too).
 *  - Every piecewise-linear shape of every dialect (Triangle, TRIAN, Trapezoid,
 *    TRAPE, Rectangle, Ramp, Discrete, point lists) is normalised by the front
 *    end to FZ_SHAPE_POINTS: params = x0 y0 x1 y1 ... with x ascending (equal
 *    x allowed: a vertical step).  orig_shape remembers what the user wrote so
 *    that an FCL or fuzzylite printer can write it back the same way.
 *  - POINTS semantics: linear interpolation between points; left of the first
 *    point the value is y0, right of the last it is y(n-1) (IEC 61131-7); at a
 *    vertical step (x[i] == x[i+1]) the value at that x is given by the term's
 *    `jump`: FZ_JUMP_FIRST, the first point listed at that x (how jFuzzyLogic
 *    and fuzzylite read a point list), or FZ_JUMP_MAX, the larger value (a
 *    Triangle, Trapezoid or Rectangle with a vertical side is closed there in
 *    both peers).
 *  - FUNCTION terms hold a postfix expression as (op, arg) pairs of params:
 *    op is an fz_fop; arg is the constant of FZ_FOP_NUM, and for FZ_FOP_VAR
 *    its param_var entry names the variable (any kind: an output reads the
 *    value it has when the term is evaluated).  mu(x) is the expression's
 *    value with FZ_FOP_X = x; as a Takagi-Sugeno or jFuzzyLogic COGF term it
 *    stands for the value mu(w) at its activation degree w.
 *  - The model holds no heap pointers of its own making: the front end
 *    allocates it from its arena, the table back end prints it as const data.
 */
#ifndef FZ_MODEL_H
#define FZ_MODEL_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Membership function shapes, with the canonical parameter order the model
 * stores (the front end reorders dialect spellings into this order).
 * X(enum, canonical fuzzylite name, number of params or -1 for a list) */
#define FZ_SHAPES(X)                                                               \
  X(POINTS, "Points", -1)              /* x0 y0 x1 y1 ...                       */ \
  X(SINGLETON, "Singleton", 1)         /* x: mu = 1 at x only (output terms)    */ \
  X(SINGLETONS, "Singletons", -1)      /* x0 y0 x1 y1 ...: a set of spikes      */ \
  X(GAUSSIAN, "Gaussian", 2)           /* mean sigma                            */ \
  X(GAUSSIANPRODUCT, "GaussianProduct", 4) /* meanA sigmaA meanB sigmaB         */ \
  X(BELL, "Bell", 3)                   /* center width slope                    */ \
  X(SIGMOID, "Sigmoid", 2)             /* inflection slope                      */ \
  X(SIGMOIDDIFFERENCE, "SigmoidDifference", 4) /* left rise falling right       */ \
  X(SIGMOIDPRODUCT, "SigmoidProduct", 4)       /* left rise falling right       */ \
  X(SSHAPE, "SShape", 2)               /* start end                             */ \
  X(ZSHAPE, "ZShape", 2)               /* start end                             */ \
  X(PISHAPE, "PiShape", 4)             /* bottomLeft topLeft topRight bottomRight */ \
  X(COSINE, "Cosine", 2)               /* center width                          */ \
  X(CONCAVE, "Concave", 2)             /* inflection end                        */ \
  X(SPIKE, "Spike", 2)                 /* center width                          */ \
  X(CONSTANT, "Constant", 1)           /* value: mu(x) = value (Sugeno output)  */ \
  X(LINEAR, "Linear", -1)              /* c0*in0 + c1*in1 + ... + k (Sugeno)    */ \
  /* added by the front end: jFuzzyLogic's DSIGM is max(0, a - b) where       */ \
  /* fuzzylite's SigmoidDifference is |a - b| (they differ where b > a)       */ \
  X(DSIGMOID, "DSigmoid", 4)           /* left rise falling right, max(0,a-b)  */ \
  /* a formula: jFuzzyLogic FUNCTION terms that are not linear, fuzzylite's    */ \
  /* Function (see Conventions)                                               */ \
  X(FUNCTION, "Function", -1)          /* (op, arg) pairs, postfix              */

typedef enum {
#define X(e, name, n) FZ_SHAPE_##e,
  FZ_SHAPES(X)
#undef X
  FZ_SHAPE_COUNT
} fz_shape;

/* What the user wrote, for printers that want to write it back. */
#define FZ_ORIG_SHAPES(X) \
  X(NONE) X(POINTS) X(TRIANGLE) X(TRAPEZOID) X(RECTANGLE) X(RAMP) X(DISCRETE)

typedef enum {
#define X(e) FZ_ORIG_##e,
  FZ_ORIG_SHAPES(X)
#undef X
  FZ_ORIG_COUNT
} fz_orig_shape;

/* T-norms (AND, ACT) and S-norms (OR, ACCU).  X(enum, FCL keyword) */
#define FZ_TNORMS(X)                                                      \
  X(MIN, "MIN")      /* min(a,b)                                       */ \
  X(PROD, "PROD")    /* a*b                                            */ \
  X(BDIF, "BDIF")    /* max(0, a+b-1)  (bounded difference)            */ \
  X(EPROD, "EPROD")  /* a*b / (2 - (a+b-a*b))  (Einstein product)      */ \
  X(HPROD, "HPROD")  /* a*b / (a+b-a*b), 0 when a=b=0 (Hamacher)       */ \
  X(DPROD, "DPROD")  /* drastic product: b if a=1, a if b=1, else 0    */ \
  X(NMIN, "NMIN")    /* nilpotent min: min(a,b) if a+b>1 else 0        */

#define FZ_SNORMS(X)                                                      \
  X(MAX, "MAX")      /* max(a,b)                                       */ \
  X(ASUM, "ASUM")    /* a+b-a*b  (algebraic / probabilistic sum)       */ \
  X(BSUM, "BSUM")    /* min(1, a+b)  (bounded sum)                     */ \
  X(ESUM, "ESUM")    /* (a+b) / (1+a*b)  (Einstein sum)                */ \
  X(HSUM, "HSUM")    /* (a+b-2ab) / (1-ab), 1 when a=b=1 (Hamacher)    */ \
  X(DSUM, "DSUM")    /* drastic sum: b if a=0, a if b=0, else 1        */ \
  X(NMAX, "NMAX")    /* nilpotent max: max(a,b) if a+b<1 else 1        */ \
  X(NSUM, "NSUM")    /* normalised sum: (a+b) / max(1, a+b)            */ \
  X(SUM, "SUM")      /* a+b, unbounded (jFuzzyLogic's default ACCU)    */

typedef enum {
#define X(e, kw) FZ_TNORM_##e,
  FZ_TNORMS(X)
#undef X
  FZ_TNORM_COUNT
} fz_tnorm;

typedef enum {
#define X(e, kw) FZ_SNORM_##e,
  FZ_SNORMS(X)
#undef X
  FZ_SNORM_COUNT
} fz_snorm;

/* Defuzzification methods.  X(enum, FCL keyword) */
#define FZ_METHODS(X)                                                          \
  X(COG, "COG")     /* centre of gravity (centroid)                         */ \
  X(COGS, "COGS")   /* centre of gravity for singletons: sum(w x)/sum(w)    */ \
  X(COA, "COA")     /* centre of area (bisector)                            */ \
  X(LM, "LM")       /* leftmost maximum                                     */ \
  X(RM, "RM")       /* rightmost maximum                                    */ \
  X(MM, "MM")       /* mean of maximum: (LM + RM) / 2                       */ \
  X(WAVG, "WAVG")   /* weighted average of Sugeno terms (fuzzylite)         */ \
  X(WSUM, "WSUM")   /* weighted sum of Sugeno terms (fuzzylite)             */

typedef enum {
#define X(e, kw) FZ_METHOD_##e,
  FZ_METHODS(X)
#undef X
  FZ_METHOD_COUNT
} fz_method;

/* Hedges (fuzzylite): applied to a membership degree, innermost first.
 * X(enum, keyword) */
#define FZ_HEDGES(X)                                                           \
  X(NOT, "not")           /* 1 - mu                                         */ \
  X(VERY, "very")         /* mu^2                                           */ \
  X(SOMEWHAT, "somewhat") /* sqrt(mu)                                       */ \
  X(EXTREMELY, "extremely") /* mu<=0.5 ? 2 mu^2 : 1 - 2 (1-mu)^2            */ \
  X(SELDOM, "seldom")     /* mu<=0.5 ? sqrt(mu/2) : 1 - sqrt((1-mu)/2)      */ \
  X(ANY, "any")           /* 1                                              */

typedef enum {
#define X(e, kw) FZ_HEDGE_##e,
  FZ_HEDGES(X)
#undef X
  FZ_HEDGE_COUNT
} fz_hedge;

/* Operators of FUNCTION terms, in postfix order.  X(enum, name, arity);
 * arity 0 pushes (NUM: the arg, VAR: a variable's value, X: the argument). */
#define FZ_FOPS(X)                                                             \
  X(NUM, "", 0) X(VAR, "", 0) X(X, "x", 0)                                     \
  X(NEG, "-", 1) X(ADD, "+", 2) X(SUB, "-", 2) X(MUL, "*", 2) X(DIV, "/", 2)   \
  X(POW, "^", 2) X(MOD, "%", 2)                                                \
  X(EXP, "exp", 1) X(LN, "ln", 1) X(LOG10, "log10", 1) X(SIN, "sin", 1)        \
  X(COS, "cos", 1) X(TAN, "tan", 1) X(ABS, "abs", 1) X(SQRT, "sqrt", 1)        \
  X(ASIN, "asin", 1) X(ACOS, "acos", 1) X(ATAN, "atan", 1) X(SINH, "sinh", 1)  \
  X(COSH, "cosh", 1) X(TANH, "tanh", 1) X(FLOOR, "floor", 1)                   \
  X(CEIL, "ceil", 1) X(ROUND, "round", 1) X(MIN, "min", 2) X(MAX, "max", 2)    \
  X(ATAN2, "atan2", 2)

typedef enum {
#define X(e, name, n) FZ_FOP_##e,
  FZ_FOPS(X)
#undef X
  FZ_FOP_COUNT
} fz_fop;

/* The most values a FUNCTION term's expression keeps at once (the front end
 * rejects deeper ones, so the evaluator needs no workspace for them). */
#define FZ_FUNCTION_STACK 32

/* The value of a point list at a vertical step (see Conventions). */
typedef enum { FZ_JUMP_MAX, FZ_JUMP_FIRST } fz_jump;

/* Whose reading of FCL the front end applied (fclc --dialect).  The model
 * itself carries that reading (operators, grouping, jumps, defaults, the
 * firing threshold); the evaluator looks at the dialect only to reproduce a
 * peer's sampling arithmetic: with FZ_CENTROID_SAMPLED and the left rule a
 * jFuzzyLogic model steps x += dx as jFuzzyLogic does. */
#define FZ_DIALECTS(X) X(IEC, "iec") X(JFUZZYLOGIC, "jfuzzylogic") X(FUZZYLITE, "fuzzylite")

typedef enum {
#define X(e, name) FZ_DIALECT_##e,
  FZ_DIALECTS(X)
#undef X
  FZ_DIALECT_COUNT
} fz_dialect;

typedef enum { FZ_VAR_INPUT, FZ_VAR_OUTPUT, FZ_VAR_LOCAL } fz_var_kind;

/* What an output takes when no rule fires (or the aggregate has zero area). */
typedef enum {
  FZ_DEFAULT_VALUE, /* default_value (0 when DEFAULT is not given)       */
  FZ_DEFAULT_NAN,   /* DEFAULT := nan                                    */
  FZ_DEFAULT_NC     /* DEFAULT := NC: keep the previous output value     */
} fz_default_kind;

typedef struct {
  const char *name;
  uint16_t var;           /* owning variable                               */
  uint8_t shape;          /* fz_shape                                      */
  uint8_t orig_shape;     /* fz_orig_shape (for POINTS)                    */
  uint8_t jump;           /* fz_jump (for POINTS)                          */
  uint32_t first_param;   /* index into fz_model.params                    */
  uint16_t nparams;
} fz_term;

/* Rule premises are postfix code: a TERM pushes mu(var is term) after
 * applying the hedges listed in it; NOT, AND, OR pop and push. */
typedef enum { FZ_OP_TERM, FZ_OP_NOT, FZ_OP_AND, FZ_OP_OR } fz_opcode;

#define FZ_MAX_HEDGES 4
typedef struct {
  uint8_t op;                     /* fz_opcode                             */
  uint8_t nhedges;                /* TERM only                             */
  uint8_t hedges[FZ_MAX_HEDGES];  /* fz_hedge, innermost (nearest term) first */
  uint16_t var;                   /* TERM only                             */
  uint16_t term;                  /* TERM only: global term index          */
} fz_code;

/* One subconclusion: `var IS term` (hedges apply to the output term). */
typedef struct {
  uint16_t var;
  uint16_t term;
  uint8_t nhedges;
  uint8_t hedges[FZ_MAX_HEDGES];
} fz_concl;

typedef struct {
  const char *name;               /* may be "" (fuzzylite writes none)     */
  uint8_t and_op;                 /* fz_tnorm                              */
  uint8_t or_op;                  /* fz_snorm                              */
  uint8_t act;                    /* fz_tnorm: MIN or PROD                 */
  uint32_t first_rule, nrules;
} fz_block;

/* fz_var, fz_rule, fz_model: in double, and in float for the float
 * general path (fz_var_f, fz_rule_f, fz_model_f: the same fields, float
 * where these have double). */
#define FZ_MR double
#define FZ_MS(n) n
#include "fz_model_real.h"
#define FZ_MR float
#define FZ_MS(n) n##_f
#include "fz_model_real.h"

#ifdef __cplusplus
}
#endif

#endif
