/* diag.c: diagnostics in GNU format.
 *
 *   models/flmrb.fcl:42:17: error: undefined term 'A11' for variable 'a'
 *   	RULE 9 : IF a IS A11 AND jerk IS J1 THEN beta IS R3;
 *   	                 ^~~
 *
 * Errors are counted and capped (DIAG_MAX_ERRORS); once the cap is reached
 * the front end stops early and fclc_diag_capped() says so.  Warnings and notes
 * on their own (remarks) are capped per kind, a kind being the message's
 * format: after DIAG_MAX_PER_KIND of one kind the rest are counted, and
 * fclc_diag_end() says how many were not shown.  A note belongs to the
 * diagnostic before it and is dropped with it.
 *
 * Cost: the source's line starts are indexed once, on the first diagnostic
 * that shows a line, so a diagnostic costs its own length, not the file's;
 * a line longer than SHOW_COLS is shown as a window around the spot, and a
 * message is cut at MSG_MAX bytes.  Output goes to a buffer written to
 * stderr when it fills, at fclc_diag_end() (the end of each file: before a
 * command writes its own output), on a fatal error and at exit.
 *
 * Lines end at "\n", "\r\n" or a lone "\r" (old Mac files), as the scanner
 * counts them (lexer.l) and fld.c splits them.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"

enum {
  DIAG_MAX_PER_KIND = 10, /* warnings (or remarks) of one kind shown per file */
  MAX_KINDS = 64,         /* kinds tracked; beyond, a kind is not capped       */
  SHOW_COLS = 160,        /* bytes of a long source line shown                 */
  MSG_MAX = 1024,         /* bytes of one message                              */
  OUT_CAP = 1 << 16
};

typedef struct {
  const char *fmt;  /* the kind */
  bool remark;
  int shown, hidden;
  Loc last;         /* the last one shown */
} Kind;

static struct {
  const char *file;
  const char *text;
  size_t len;
  size_t *line_at;  /* offset of each line's start, once indexed */
  size_t nlines;
  int errors, warnings;
  bool quiet;       /* print nothing */
  bool no_warnings; /* print errors (and their notes) only */
  bool capped;
  bool last_shown;  /* was the last error or warning printed? */
  Kind kinds[MAX_KINDS];
  int nkinds;
  char out[OUT_CAP];
  size_t nout;
  bool at_exit;
} D = {.file = "<input>", .text = "", .last_shown = true};

/* ---------------------------------------------------------------- output */

void fclc_diag_flush(void) {
  if (D.nout) fwrite(D.out, 1, D.nout, stderr);
  D.nout = 0;
  fflush(stderr);
}

static void at_exit(void) { fclc_diag_end(); }

static void put(const char *s, size_t n) {
  if (!D.at_exit) {
    D.at_exit = true;
    atexit(at_exit);
  }
  if (D.nout + n > OUT_CAP) fclc_diag_flush();
  if (n > OUT_CAP) {
    fwrite(s, 1, n, stderr);
    return;
  }
  memcpy(D.out + D.nout, s, n);
  D.nout += n;
}

static void putc_(char c) { put(&c, 1); }

static void vputf(const char *fmt, va_list ap) {
  char buf[MSG_MAX + 4];
  int n = vsnprintf(buf, MSG_MAX + 1, fmt, ap);
  if (n < 0) return;
  if (n > MSG_MAX) { /* cut, and say so */
    memcpy(buf + MSG_MAX, "...", 3);
    n = MSG_MAX + 3;
  }
  put(buf, (size_t)n);
}

static void putf(const char *fmt, ...) FCLC_PRINTF(1, 2);
static void putf(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vputf(fmt, ap);
  va_end(ap);
}

/* ---------------------------------------------------------------- the source */

/* Where the line starting at s ends, and where the next one starts. */
static const char *line_end(const char *s, const char *end, const char **next) {
  while (s < end && *s != '\n' && *s != '\r') s++;
  *next = s < end ? s + (s[0] == '\r' && s + 1 < end && s[1] == '\n' ? 2 : 1) : end;
  return s;
}

/* Every line end starts a line, the last one included. */
static void index_lines(void) {
  const char *s = D.text, *end = D.text + D.len, *next;
  size_t n = 1;
  for (const char *p = s; p < end; p = next)
    if (line_end(p, end, &next) < next) n++;
  D.line_at = malloc(n * sizeof *D.line_at);
  if (!D.line_at) return; /* then no line is shown */
  D.nlines = 0;
  D.line_at[D.nlines++] = 0;
  for (const char *p = s; p < end; p = next)
    if (line_end(p, end, &next) < next) D.line_at[D.nlines++] = (size_t)(next - s);
}

void fclc_diag_set_source(const char *file, const char *text, size_t len) {
  fclc_diag_end();
  free(D.line_at);
  D.line_at = NULL;
  D.nlines = 0;
  D.file = file;
  D.text = text;
  D.len = len;
}

void fclc_diag_reset(int show) {
  fclc_diag_end();
  D.errors = D.warnings = 0;
  D.quiet = show == DIAG_NOTHING;
  D.no_warnings = show == DIAG_ERRORS_ONLY;
  D.capped = false;
  D.last_shown = true;
}

int fclc_diag_errors(void) { return D.errors; }
int fclc_diag_warnings(void) { return D.warnings; }
bool fclc_diag_capped(void) { return D.capped; }

/* The source line `line` (1-based), without its line end. */
static const char *source_line(int line, size_t *n) {
  if (!D.line_at) index_lines();
  if (line < 1 || (size_t)line > D.nlines) return NULL;
  const char *s = D.text + D.line_at[line - 1], *next;
  if (s >= D.text + D.len && line > 1) return NULL;
  *n = (size_t)(line_end(s, D.text + D.len, &next) - s);
  return s;
}

static bool utf8_tail(char c) { return ((unsigned char)c & 0xC0) == 0x80; }

/* The line, then a caret under the span: tabs before the span are copied so
 * that the caret lines up in a terminal; other bytes become spaces.  Of a
 * long line only SHOW_COLS bytes around the span are shown, with "...". */
static void show_source(Loc loc) {
  size_t n;
  const char *s = source_line(loc.first_line, &n);
  if (!s || loc.first_column < 1) return;
  size_t first = (size_t)loc.first_column - 1;
  size_t last = loc.last_line == loc.first_line && loc.last_column >= loc.first_column
                    ? (size_t)loc.last_column - 1
                    : first;
  if (first > n) first = n;
  if (last >= n) last = n ? n - 1 : 0;
  if (last < first) last = first;
  size_t from = 0, to = n;
  if (n > SHOW_COLS) {
    from = first > SHOW_COLS / 4 ? first - SHOW_COLS / 4 : 0;
    to = from + SHOW_COLS < n ? from + SHOW_COLS : n;
    while (from > 0 && from < n && utf8_tail(s[from])) from--;
    while (to < n && to > from && utf8_tail(s[to])) to--;
  }
  char buf[SHOW_COLS + 16];
  size_t k = 0;
  if (from > 0) put("...", 3);
  for (size_t i = from; i < to; i++) {
    unsigned char c = (unsigned char)s[i];
    buf[k++] = (char)(c == '\t' || c >= ' ' ? c : '?');
  }
  put(buf, k);
  if (to < n) put("...", 3);
  putc_('\n');
  k = 0;
  if (from > 0) put("   ", 3);
  for (size_t i = from; i < first && i < to; i++) buf[k++] = s[i] == '\t' ? '\t' : ' ';
  buf[k++] = '^';
  for (size_t i = first + 1; i <= last && i < to; i++) buf[k++] = '~';
  put(buf, k);
  putc_('\n');
}

/* ---------------------------------------------------------------- reports */

static void vreport(const char *kind, Loc loc, const char *fmt, va_list ap) {
  if (loc.first_line > 0) putf("%s:%d:%d: %s: ", D.file, loc.first_line, loc.first_column, kind);
  else putf("%s: %s: ", D.file, kind);
  vputf(fmt, ap);
  putc_('\n');
  if (loc.first_line > 0) show_source(loc);
}

/* Whether one more warning (or remark) of this kind is shown. */
static bool kind_shows(const char *fmt, bool remark, Loc loc) {
  int i = 0;
  while (i < D.nkinds && D.kinds[i].fmt != fmt) i++;
  if (i == D.nkinds) {
    if (D.nkinds == MAX_KINDS) return true;
    D.kinds[D.nkinds++] = (Kind){fmt, remark, 0, 0, loc};
  }
  Kind *k = &D.kinds[i];
  if (k->shown >= DIAG_MAX_PER_KIND) {
    k->hidden++;
    return false;
  }
  k->shown++;
  k->last = loc;
  return true;
}

void fclc_diag_end(void) {
  for (int i = 0; i < D.nkinds; i++) {
    const Kind *k = &D.kinds[i];
    if (!k->hidden) continue;
    const char *what = k->remark ? "note" : "warning";
    if (k->last.first_line > 0)
      putf("%s:%d:%d: note: %d more %s%s like this one not shown\n", D.file, k->last.first_line,
           k->last.first_column, k->hidden, what, k->hidden == 1 ? "" : "s");
    else
      putf("%s: note: %d more %s%s like the last not shown\n", D.file, k->hidden, what,
           k->hidden == 1 ? "" : "s");
  }
  D.nkinds = 0;
  fclc_diag_flush();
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
    if (!D.quiet) putf("%s: note: too many errors (%d); stopping\n", D.file, D.errors);
  }
}

void fclc_diag_warning(Loc loc, const char *fmt, ...) {
  D.warnings++;
  D.last_shown = !D.quiet && !D.no_warnings && !D.capped && kind_shows(fmt, false, loc);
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
  D.last_shown = !D.quiet && !D.no_warnings && !D.capped && kind_shows(fmt, true, loc);
  if (!D.last_shown) return;
  va_list ap;
  va_start(ap, fmt);
  vreport("note", loc, fmt, ap);
  va_end(ap);
}

static const char *program = "fclc";
void fclc_set_program(const char *name) { program = name ? name : "fclc"; }

void fclc_diag_fatal(const char *fmt, ...) {
  D.errors++;
  if (D.quiet) return;
  va_list ap;
  va_start(ap, fmt);
  put(program, strlen(program));
  put(": error: ", 9);
  vputf(fmt, ap);
  putc_('\n');
  va_end(ap);
  fclc_diag_flush();
}
