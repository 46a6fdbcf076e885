/* fz_eval_f.c: the general-path evaluator in float: fz_eval_f and the rest
 * of fz_eval.h's _f functions over an fz_model_f, for `fclc compile --real
 * float` of a model outside the fast path.  The code is runtime/fz_eval.c's
 * (the double reference), built here with `real` float, float constants and
 * float libm (expf, ...): no double arithmetic anywhere in the object, so an
 * FPU-single core (Cortex-M4F) runs it in hardware.  Link with -lm. */
#define FZ_EVAL_FLOAT 1
#include "fz_eval.c"
