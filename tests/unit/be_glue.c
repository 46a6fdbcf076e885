/* be_glue.c: the per-model half of the agreement harness (be_agree.c).
 *
 * Compiled once per model beside its generated t.h (table, prefix be_t) and
 * u.h (unrolled, prefix be_u): adapts each back end's structs to arrays of
 * BE_REAL so be_agree.c can be compiled once for every model. */
#include <stddef.h>
#include <string.h>

#include "t.h"
#include "u.h"
#include "be_glue.h"

const size_t be_sizes[4] = { sizeof(be_t_inputs), sizeof(be_t_outputs), sizeof(be_u_inputs),
                             sizeof(be_u_outputs) };

void be_t_call(const BE_REAL *x, BE_REAL *y)
{
  be_t_inputs in;
  be_t_outputs out;
  memcpy(&in, x, sizeof in);
  memcpy(&out, y, sizeof out);
  be_t_eval(&in, &out);
  memcpy(y, &out, sizeof out);
}

void be_u_call(const BE_REAL *x, BE_REAL *y)
{
  be_u_inputs in;
  be_u_outputs out;
  memcpy(&in, x, sizeof in);
  memcpy(&out, y, sizeof out);
  be_u_eval(&in, &out);
  memcpy(y, &out, sizeof out);
}
