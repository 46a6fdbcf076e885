/* util.c: diagnostics, allocation that cannot fail, number parsing and
 * atomically written output files, shared by every evsim stage.
 *
 * Messages follow the GNU format (`file:line: error: message`) so editors
 * and CI logs can jump to the offending row of a log or key of a vehicle
 * file.  Output files are fclc/fileio.h's (shared with fclc): written to a
 * temporary and renamed into place only when everything, standard output
 * included, was written, so a failed run never leaves a half-written CSV or
 * INI behind.
 */
#include "evsim.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static int nerrors;
static bool quiet;

static void vdiag(const char *sev, const char *file, long line, const char *fmt,
                  va_list ap) {
  if (file && line > 0)
    fprintf(stderr, "%s:%ld: %s: ", file, line, sev);
  else if (file)
    fprintf(stderr, "%s: %s: ", file, sev);
  else
    fprintf(stderr, "evsim: %s: ", sev);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
}

void diag_error(const char *file, long line, const char *fmt, ...) {
  va_list ap;
  nerrors++;
  if (nerrors > DIAG_MAX_ERRORS) {
    if (nerrors == DIAG_MAX_ERRORS + 1)
      fprintf(stderr, "evsim: error: too many errors, stopping the list\n");
    return;
  }
  va_start(ap, fmt);
  vdiag("error", file, line, fmt, ap);
  va_end(ap);
}

void diag_warning(const char *file, long line, const char *fmt, ...) {
  va_list ap;
  if (quiet)
    return;
  va_start(ap, fmt);
  vdiag("warning", file, line, fmt, ap);
  va_end(ap);
}

void diag_note(const char *file, long line, const char *fmt, ...) {
  va_list ap;
  if (quiet)
    return;
  va_start(ap, fmt);
  vdiag("note", file, line, fmt, ap);
  va_end(ap);
}

int diag_count(void) { return nerrors; }

bool diag_quiet_set(bool q) {
  bool old = quiet;
  quiet = q;
  return old;
}

static void *check(void *p) {
  if (!p) {
    fprintf(stderr, "evsim: error: out of memory\n");
    exit(1);
  }
  return p;
}

void *xmalloc(size_t n) { return check(malloc(n ? n : 1)); }
void *xcalloc(size_t n, size_t size) { return check(calloc(n ? n : 1, size ? size : 1)); }
void *xrealloc(void *p, size_t n) { return check(realloc(p, n ? n : 1)); }

char *xstrdup(const char *s) {
  size_t n = strlen(s) + 1;
  return memcpy(xmalloc(n), s, n);
}

bool parse_double(const char *s, double *out) {
  char *end;
  double v;
  while (*s == ' ' || *s == '\t')
    s++;
  if (!*s)
    return false;
  errno = 0;
  v = strtod(s, &end);
  while (*end == ' ' || *end == '\t' || *end == '\r')
    end++;
  /* strtod accepts "nan" and "inf": a log or vehicle file never means them */
  if (*end || end == s || !isfinite(v) || errno == ERANGE)
    return false;
  *out = v;
  return true;
}

char *path_dir(const char *path) {
  const char *slash = strrchr(path, '/');
  char *d;
  if (!slash)
    return xstrdup(".");
  if (slash == path)
    return xstrdup("/");
  d = xmalloc((size_t)(slash - path) + 1);
  memcpy(d, path, (size_t)(slash - path));
  d[slash - path] = '\0';
  return d;
}

FILE *out_open(outfile *o, const char *path) {
  memset(o, 0, sizeof *o);
  o->fp = fclc_output_file(&o->set, path);
  if (!o->fp)
    diag_error(NULL, 0, "%s", o->set.msg);
  return o->fp;
}

int out_close(outfile *o) {
  o->fp = NULL;
  if (fclc_output_commit(&o->set) == 0)
    return 0;
  diag_error(NULL, 0, "%s", o->set.msg);
  return -1;
}

void out_abort(outfile *o) {
  o->fp = NULL;
  fclc_output_discard(&o->set);
}
