/* emit_fcl.c: --emit fcl (to be written). */
#include "emit.h"
#include "fclc.h"

int emit_fcl(const fz_model *m, const emit_opts *o, FILE *c, FILE *h)
{
  (void)m; (void)o; (void)c; (void)h;
  diag_fatal("--emit fcl is not written yet");
  return -1;
}
