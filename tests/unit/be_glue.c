/* be_glue.c: the per-model half of the agreement harness (be_agree.c).
 *
 * Compiled once per model beside its generated t.h (table, prefix be_t) and
 * u.h (unrolled, prefix be_u), with BE_TAG the precision's symbol tag (d, f,
 * q16): adapts each back end's structs to arrays of BE_REAL so be_agree.c
 * can be compiled once for every model. */
#include <stddef.h>
#include <string.h>

#include "t.h"
#include "u.h"
#include "be_glue.h"

#define BE_CAT3_(a, b, c) a##b##c
#define BE_CAT3(a, b, c) BE_CAT3_(a, b, c)
#define BE_T(x) BE_CAT3(be_t_, BE_TAG, x)
#define BE_U(x) BE_CAT3(be_u_, BE_TAG, x)

const size_t be_sizes[4] = { sizeof(BE_T(_inputs)), sizeof(BE_T(_outputs)),
                             sizeof(BE_U(_inputs)), sizeof(BE_U(_outputs)) };

void be_t_call(const BE_REAL *x, BE_REAL *y)
{
  BE_T(_inputs) in;
  BE_T(_outputs) out;
  memcpy(&in, x, sizeof in);
  memcpy(&out, y, sizeof out);
  BE_T(_eval)(&in, &out);
  memcpy(y, &out, sizeof out);
}

void be_u_call(const BE_REAL *x, BE_REAL *y)
{
  BE_U(_inputs) in;
  BE_U(_outputs) out;
  memcpy(&in, x, sizeof in);
  memcpy(&out, y, sizeof out);
  BE_U(_eval)(&in, &out);
  memcpy(y, &out, sizeof out);
}
