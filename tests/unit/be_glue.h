/* be_glue.h: between be_agree.c (compiled once) and be_glue.c (per model). */
#ifndef BE_GLUE_H
#define BE_GLUE_H
#include <stddef.h>
#include <stdint.h>
#ifndef BE_REAL
#define BE_REAL double
#endif
/* sizeof the table inputs, table outputs, unrolled inputs, unrolled outputs */
extern const size_t be_sizes[4];
void be_t_call(const BE_REAL *x, BE_REAL *y);
void be_u_call(const BE_REAL *x, BE_REAL *y);
#endif
