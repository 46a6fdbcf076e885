/* gap_report.c: the HTML report of `evsim gap` (placeholder). */
#include "evsim.h"

int gap_report(const gap_ctx *g, const char *dir)
{
  (void)g;
  diag_error(NULL, 0, "--report %s: not implemented yet", dir);
  return 1;
}
