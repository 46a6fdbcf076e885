/* diag.c: diagnostics in GNU format.
 *
 *   models/flmrb.fcl:42:17: error: undefined term 'A11' for variable 'a'
 *   	RULE 9 : IF a IS A11 AND jerk IS J1 THEN beta IS R3;
 *   	                 ^~~
 *
 * Errors are counted and capped (DIAG_MAX_ERRORS); once the cap is reached
 * the front end stops early and fclc_diag_capped() says so.  A note belongs to
 * the diagnostic before it and is dropped with it.
 */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fclc.h"

static struct {
  const char *file;
  const char *text;
  size_t len;
  int errors, warnings;
  bool quiet;      /* print nothing */
  bool no_warnings; /* print errors (and their notes) only */
  bool capped;
  bool last_shown; /* was the last error or warning printed? */
} D = {"<input>", "", 0, 0, 0, false, false, false, true};

void fclc_diag_set_source(const char *file, const char *text, size_t len) {
  D.file = file;
  D.text = text;
  D.len = len;
}

void fclc_diag_reset(int show) {
  D.errors = D.warnings = 0;
  D.quiet = show == DIAG_NOTHING;
  D.no_warnings = show == DIAG_ERRORS_ONLY;
  D.capped = false;
  D.last_shown = true;
}

int fclc_diag_errors(void) { return D.errors; }
int fclc_diag_warnings(void) { return D.warnings; }
bool fclc_diag_capped(void) { return D.capped; }

/* The source line `line` (1-based), without its newline. */
static const char *source_line(int line, size_t *n) {
  const char *s = D.text, *end = D.text + D.len;
  for (int l = 1; l < line && s < end; l++) {
    const char *nl = memchr(s, '\n', (size_t)(end - s));
    if (!nl) return NULL;
    s = nl + 1;
  }
  if (s >= end && line > 1) return NULL;
  const char *nl = memchr(s, '\n', (size_t)(end - s));
  *n = (size_t)((nl ? nl : end) - s);
  if (*n && s[*n - 1] == '\r') (*n)--;
  return s;
}

/* The line, then a caret under the span: tabs before the span are copied so
 * that the caret lines up in a terminal; other bytes become spaces. */
static void show_source(Loc loc) {
  size_t n;
  const char *s = source_line(loc.first_line, &n);
  if (!s || loc.first_column < 1) return;
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)s[i];
    fputc(c == '\t' || c >= ' ' ? c : '?', stderr);
  }
  fputc('\n', stderr);
  size_t first = (size_t)loc.first_column - 1;
  size_t last = loc.last_line == loc.first_line && loc.last_column >= loc.first_column
                    ? (size_t)loc.last_column - 1
                    : first;
  if (first > n) first = n;
  if (last >= n) last = n ? n - 1 : 0;
  if (last < first) last = first;
  for (size_t i = 0; i < first; i++) fputc(s[i] == '\t' ? '\t' : ' ', stderr);
  fputc('^', stderr);
  for (size_t i = first + 1; i <= last; i++) fputc('~', stderr);
  fputc('\n', stderr);
}

static void vreport(const char *kind, Loc loc, const char *fmt, va_list ap) {
  if (loc.first_line > 0)
    fprintf(stderr, "%s:%d:%d: %s: ", D.file, loc.first_line, loc.first_column, kind);
  else
    fprintf(stderr, "%s: %s: ", D.file, kind);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  if (loc.first_line > 0) show_source(loc);
}

void fclc_diag_error(Loc loc, const char *fmt, ...) {
  D.errors++;
  D.last_shown = !D.quiet && !D.capped;
  if (D.last_shown) {
    va_list ap;
    va_start(ap, fmt);
    vreport("error", loc, fmt, ap);
    va_end(ap);
  }
  if (D.errors >= DIAG_MAX_ERRORS && !D.capped) {
    D.capped = true;
    if (!D.quiet) fprintf(stderr, "%s: note: too many errors (%d); stopping\n", D.file, D.errors);
  }
}

void fclc_diag_warning(Loc loc, const char *fmt, ...) {
  D.warnings++;
  D.last_shown = !D.quiet && !D.no_warnings && !D.capped;
  if (D.last_shown) {
    va_list ap;
    va_start(ap, fmt);
    vreport("warning", loc, fmt, ap);
    va_end(ap);
  }
}

void fclc_diag_note(Loc loc, const char *fmt, ...) {
  if (!D.last_shown) return;
  va_list ap;
  va_start(ap, fmt);
  vreport("note", loc, fmt, ap);
  va_end(ap);
}

void fclc_diag_remark(Loc loc, const char *fmt, ...) {
  D.last_shown = !D.quiet && !D.no_warnings && !D.capped;
  if (!D.last_shown) return;
  va_list ap;
  va_start(ap, fmt);
  vreport("note", loc, fmt, ap);
  va_end(ap);
}

void fclc_diag_fatal(const char *fmt, ...) {
  D.errors++;
  if (D.quiet) return;
  va_list ap;
  va_start(ap, fmt);
  fputs("fclc: error: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}
