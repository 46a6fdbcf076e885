/* beta.c: sources of the regeneration factor beta for --regen fuzzy.
 * (placeholder until the fclc loader exists) */
#include "evsim.h"

bool beta_open(beta_source *b, const char *fis_path) {
  (void)b;
  diag_error(fis_path, 0, "fuzzy regeneration is not available in this build yet");
  return false;
}

void beta_close(beta_source *b) { (void)b; }
