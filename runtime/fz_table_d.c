/* fz_table_d.c: the table engine (fz_table.h) in double: fzt_eval_d and
 * fzt_eval_grid_d, for `fclc compile --emit table --real double`.  The code is
 * fz_table_impl.h, shared with the other precisions; this file is its double
 * instance, an object of its own so that a build links only the precision it
 * uses. */
#define FZT_R double
#define FZT_B double
#define FZT_ACC double
#define FZT_ONE ((double)1)
#define FZT_S(n) n##_d
#include "fz_table_impl.h"
