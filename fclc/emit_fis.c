/* emit_fis.c: --emit fis (to be written). */
#include "emit.h"
#include "fclc.h"

int emit_fis(const fz_model *m, const emit_opts *o, FILE *c, FILE *h)
{
  (void)m; (void)o; (void)c; (void)h;
  diag_fatal("--emit fis is not written yet");
  return -1;
}
