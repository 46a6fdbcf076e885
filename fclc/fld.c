/* fld.c: FuzzyLite Dataset (FLD) files, read with checks and written back.
 *
 * An FLD file is a header line naming the columns, then rows of numbers, all
 * separated by spaces or tabs; lines starting with '#' and blank lines are
 * ignored (fuzzylite writes `#@Engine: ...` headers some versions).  Every
 * field must be a number (`nan` and `inf` are numbers); a row must have as
 * many fields as the header.  Errors are reported through diag.c, with the
 * line and a caret under the field, and all of them up to the cap: the
 * whole file is read and checked before anything is evaluated, so a command
 * that writes its results afterwards writes nothing on bad input.
 *
 * Lines end at "\n", "\r\n" or a lone "\r" (spreadsheets on old Macs), as
 * diag.c counts them; a UTF-8 byte order mark is read as blanks.  A number
 * may be of any length; one that underflows reads as the nearest double
 * (subnormal or zero), one beyond +-DBL_MAX is an error that says so.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"

static bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/* Splits the line at s (up to the newline) into fields: start offsets in
 * the line (1-based columns) and lengths.  Returns the number of fields,
 * counting past max without storing them. */
static int split(const char *s, const char *end, const char **f, int *flen, int max) {
  int n = 0;
  while (s < end) {
    while (s < end && is_blank(*s)) s++;
    if (s >= end) break;
    const char *b = s;
    while (s < end && !is_blank(*s)) s++;
    if (n < max) {
      f[n] = b;
      flen[n] = (int)(s - b);
    }
    n++;
  }
  return n;
}

/* A field as a number: the whole field must be consumed.  strtod takes
 * nan, inf and infinity in any case, which is what FLD files contain.  The
 * text is NUL-terminated and a field ends at a blank or a line end, where
 * strtod stops, so it reads the field in place, however long. */
typedef enum { NUM_OK, NUM_BAD, NUM_RANGE } NumRead;
static NumRead parse_number(const char *s, int len, double *v) {
  if (len <= 0) return NUM_BAD;
  char *end;
  errno = 0;
  *v = strtod(s, &end);
  if (end != s + len) return NUM_BAD;
  return errno == ERANGE && fabs(*v) >= 1.0 ? NUM_RANGE : NUM_OK; /* underflow is fine */
}

/* At most QUOTE_MAX bytes of a field in a message, then "...". */
enum { QUOTE_MAX = 40 };
#define QUOTE(f, n) ((n) > QUOTE_MAX ? QUOTE_MAX : (n)), (f), ((n) > QUOTE_MAX ? "..." : "")

/* The end of the line starting at s, and the start of the next. */
static const char *line_end(const char *s, const char *end, const char **next) {
  while (s < end && *s != '\n' && *s != '\r') s++;
  *next = s < end ? s + (s[0] == '\r' && s + 1 < end && s[1] == '\n' ? 2 : 1) : end;
  return s;
}

static Loc loc_of(int line, int col, int len) {
  Loc l = {line, col, line, col + (len > 0 ? len - 1 : 0)};
  return l;
}

bool fclc_fld_read(Arena *a, const char *path, Fld *fld) {
  memset(fld, 0, sizeof *fld);
  fld->path = strcmp(path, "-") == 0 ? "<stdin>" : path;
  size_t len;
  char *text = fclc_load_text(a, path, &len);
  if (!text) return false;
  if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) memset(text, ' ', 3);
  fld->text = text;
  fld->len = len;
  fclc_diag_set_source(fld->path, text, len);
  int errors0 = fclc_diag_errors();

  size_t vcap = 0, lcap = 0;
  const char *s = text, *end = text + len;
  int line = 0;
  enum { MAXF = 4096 };
  const char **f = fclc_arena_alloc(a, sizeof *f * MAXF);
  int *flen = fclc_arena_alloc(a, sizeof *flen * MAXF);
  while (s < end && !fclc_diag_capped()) {
    const char *next, *le = line_end(s, end, &next);
    line++;
    const char *p = s;
    while (p < le && is_blank(*p)) p++;
    if (p == le || *p == '#') {
      s = next;
      continue;
    }
    int n = split(s, le, f, flen, MAXF);
    if (fld->ncols == 0) {
      /* the header: column names */
      if (n > MAXF) {
        fclc_diag_error(loc_of(line, 1, 1), "too many columns (%d; at most %d)", n, MAXF);
        return false;
      }
      fld->header_line = line;
      fld->ncols = n;
      fld->cols = fclc_arena_alloc(a, sizeof *fld->cols * (size_t)n);
      fld->col_loc = fclc_arena_alloc(a, sizeof *fld->col_loc * (size_t)n);
      for (int i = 0; i < n; i++) {
        fld->cols[i] = fclc_arena_strndup(a, f[i], (size_t)flen[i]);
        fld->col_loc[i] = loc_of(line, (int)(f[i] - s) + 1, flen[i]);
      }
      double v;
      if (parse_number(f[0], flen[0], &v) == NUM_OK)
        fclc_diag_error(fld->col_loc[0],
                   "expected a header line naming the columns, found the number '%.*s%s'",
                   QUOTE(f[0], flen[0]));
      s = next;
      continue;
    }
    if (n != fld->ncols) {
      Loc l = n > fld->ncols && n <= MAXF
                  ? loc_of(line, (int)(f[fld->ncols] - s) + 1, flen[fld->ncols])
                  : loc_of(line, (int)(le - s) + 1, 1);
      fclc_diag_error(l, "expected %d fields as in the header, found %d", fld->ncols, n);
    } else {
      if (fld->nrows * (size_t)fld->ncols + (size_t)n > vcap) {
        size_t nc = vcap ? vcap * 2 : 1024;
        while (nc < fld->nrows * (size_t)fld->ncols + (size_t)n) nc *= 2;
        double *nv = fclc_arena_alloc(a, sizeof *nv * nc);
        if (fld->v) memcpy(nv, fld->v, sizeof *nv * fld->nrows * (size_t)fld->ncols);
        fld->v = nv;
        vcap = nc;
      }
      if (fld->nrows + 1 > lcap) {
        size_t nc = lcap ? lcap * 2 : 256;
        int *nl2 = fclc_arena_alloc(a, sizeof *nl2 * nc);
        if (fld->row_line) memcpy(nl2, fld->row_line, sizeof *nl2 * fld->nrows);
        fld->row_line = nl2;
        lcap = nc;
      }
      double *row = fld->v + fld->nrows * (size_t)fld->ncols;
      bool ok = true;
      for (int i = 0; i < n; i++) {
        NumRead r = parse_number(f[i], flen[i], &row[i]);
        if (r == NUM_OK) continue;
        fclc_diag_error(loc_of(line, (int)(f[i] - s) + 1, flen[i]),
                   r == NUM_RANGE ? "column '%s': number out of range (beyond +-1.8e308): '%.*s%s'"
                                  : "column '%s' is not a number: '%.*s%s'",
                   fld->cols[i], QUOTE(f[i], flen[i]));
        ok = false;
      }
      if (ok) fld->row_line[fld->nrows++] = line;
    }
    s = next;
  }
  if (fld->ncols == 0) fclc_diag_error(loc_of(line > 0 ? line : 1, 1, 1), "no header line");
  fclc_diag_end();
  return fclc_diag_errors() == errors0;
}

void fclc_fld_format_number(char *buf, double v) {
  if (isnan(v)) strcpy(buf, "nan"); /* not printf's "-nan" */
  else if (isinf(v)) strcpy(buf, v > 0 ? "inf" : "-inf");
  else snprintf(buf, 32, "%.9g", v);
}
