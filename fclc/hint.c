/* hint.c: "did you mean" for a misspelt command, option, key or effect,
 * shared by fclc and evsim (libfclc.h): an edit distance, the search for
 * the nearest of a set of names (fclc_hint_try holds the one threshold),
 * and the option of a usage text nearest to a word.
 */
#include "libfclc.h"

#include <ctype.h>
#include <stdio.h>
#include <string.h>

int fclc_edit_distance(const char *a, const char *b)
{
  enum { MAXK = 48 };
  int d[MAXK + 1][MAXK + 1], la = (int)strlen(a), lb = (int)strlen(b);
  if (la > MAXK || lb > MAXK) return 1000;
  for (int i = 0; i <= la; i++) d[i][0] = i;
  for (int j = 0; j <= lb; j++) d[0][j] = j;
  for (int i = 1; i <= la; i++)
    for (int j = 1; j <= lb; j++) {
      int best = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
      if (d[i - 1][j] + 1 < best) best = d[i - 1][j] + 1;
      if (d[i][j - 1] + 1 < best) best = d[i][j - 1] + 1;
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
          d[i - 2][j - 2] + 1 < best)
        best = d[i - 2][j - 2] + 1; /* two letters swapped: one edit */
      d[i][j] = best;
    }
  return d[la][lb];
}

void fclc_hint_try(fclc_hint *h, const char *candidate)
{
  size_t lw = strlen(h->word), lc = strlen(candidate);
  int d;
  if (!h->best_d) h->best_d = 1000;
  if ((lw > lc ? lw - lc : lc - lw) * 3 > lc && !(lw >= 3 && lw < lc))
    return; /* the lengths alone put it too far (a prefix aside) */
  d = fclc_edit_distance(h->word, candidate);
  if (lw >= 3 && lw < lc && strncmp(candidate, h->word, lw) == 0 &&
      (candidate[lw] == '_' || candidate[lw] == '-' || lw >= 4))
    d = 1; /* a prefix: 'mass' of 'mass_kg', '--veh' of '--vehicle' */
  if (d < h->best_d && d * 3 <= (int)lc) {
    h->best_d = d;
    h->best = candidate;
  }
}

int fclc_nearest_option(const char *text, const char *word, char *best, size_t size)
{
  size_t len = text ? strlen(text) : 0;
  fclc_hint h = {word, NULL, 0};
  char w[2][64]; /* the candidate, and the best so far (h.best points into one) */
  int k = 0;
  if (size) best[0] = '\0';
  /* the options are the words that start with '-' after a blank or '['
   * ("--vehicle V.ini", "[-o OUT.csv]") */
  for (size_t i = 0; i < len; i++) {
    size_t n = 0;
    if (text[i] != '-' || (i > 0 && !strchr(" \n[(|,", text[i - 1]))) continue;
    while (i + n < len && n + 1 < sizeof w[k] &&
           (isalnum((unsigned char)text[i + n]) || text[i + n] == '-'))
      w[k][n] = text[i + n], n++;
    w[k][n] = '\0';
    i += n;
    if (n < 2) continue;
    if (strcmp(w[k], word) == 0) return 0;
    fclc_hint_try(&h, w[k]);
    if (h.best == w[k]) k = 1 - k; /* keep it: the next candidate goes in the other */
  }
  if (!h.best) return -1;
  if (size) snprintf(best, size, "%s", h.best);
  return 1;
}

const char *fclc_did_you_mean(const char *text, const char *word)
{
  static char hint[96];
  char best[64];
  if (fclc_nearest_option(text, word, best, sizeof best) <= 0) return "";
  snprintf(hint, sizeof hint, "; did you mean '%s'?", best);
  return hint;
}
