/* fz_table_f.c: the table engine (fz_table.h) in float: fzt_eval_f and
 * fzt_eval_grid_f, for `fclc compile --emit table --real float`.  The code is
 * fz_table_impl.h, shared with the other precisions; this file is its float
 * instance, an object of its own so that a build links only the precision it
 * uses. */
#define FZT_R float
#define FZT_B float
#define FZT_ACC float
#define FZT_ONE ((float)1)
#define FZT_S(n) n##_f
#include "fz_table_impl.h"
