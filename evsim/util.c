/* util.c: diagnostics, allocation that cannot fail, number parsing and
 * atomically written output files, shared by every evsim stage.
 *
 * Messages follow the GNU format (`file:line:col: error: message`, the
 * column where a field, key or value is at fault) so editors and CI logs
 * can jump to the offending cell of a log or value of a vehicle file.
 * Output files are fclc/fileio.h's (shared with fclc): written to a
 * temporary and renamed into place only when everything, standard output
 * included, was written, so a failed run never leaves a half-written CSV
 * or INI behind.
 */
#include "evsim.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static int nerrors, nother, nsuppressed;
static bool quiet;
static FILE *out_fp;
static bool out_set;

void diag_set_output(FILE *fp) {
  out_fp = fp;
  out_set = true;
}

static FILE *diag_fp(void) { return out_set ? out_fp : stderr; }

/* A progress line left open on the terminal (no newline): the next
 * diagnostic clears it first, so that it starts a line of its own. */
static bool line_open;
void diag_line_open(void) { line_open = true; }

/* One diagnostic, formatted whole and written with one call: stderr is
 * unbuffered, and a message in pieces costs a system call a piece (and
 * interleaves with other processes' output). */
static void vdiag(const char *sev, const char *file, long line, long col, const char *fmt,
                  va_list ap) {
  char head[80], small[512], *msg = small;
  va_list ap2;
  int n;
  if (file && line > 0 && col > 0)
    snprintf(head, sizeof head, ":%ld:%ld: %s: ", line, col, sev);
  else if (file && line > 0)
    snprintf(head, sizeof head, ":%ld: %s: ", line, sev);
  else
    snprintf(head, sizeof head, ": %s: ", sev);
  va_copy(ap2, ap);
  n = vsnprintf(small, sizeof small, fmt, ap);
  if (n >= (int)sizeof small) {
    msg = xmalloc((size_t)n + 1);
    vsnprintf(msg, (size_t)n + 1, fmt, ap2);
  }
  va_end(ap2);
  {
    const char *who = file ? file : "evsim";
    size_t lw = strlen(who), lh = strlen(head), lm = strlen(msg);
    char *all = xmalloc(lw + lh + lm + 2);
    memcpy(all, who, lw);
    memcpy(all + lw, head, lh);
    memcpy(all + lw + lh, msg, lm);
    all[lw + lh + lm] = '\n';
    if (diag_fp() && line_open)
      fputs("\r\033[K", diag_fp());
    line_open = false;
    if (diag_fp())
      fwrite(all, 1, lw + lh + lm + 1, diag_fp());
    free(all);
  }
  if (msg != small)
    free(msg);
}

/* The first error since diag_mark and the last one, as printed (without
 * the newline), kept even past the cap: a batch puts them in a trip's
 * error line. */
static char err_first[512], err_last[512];
static bool err_first_set;

void diag_mark(void) { err_first_set = false; }
const char *diag_first_error(void) { return err_first_set ? err_first : NULL; }
const char *diag_last_error(void) { return err_last[0] ? err_last : NULL; }

static void remember(const char *file, long line, long col, const char *fmt, va_list ap) {
  int n = file && line > 0 && col > 0
              ? snprintf(err_last, sizeof err_last, "%s:%ld:%ld: error: ", file, line, col)
          : file && line > 0
              ? snprintf(err_last, sizeof err_last, "%s:%ld: error: ", file, line)
              : snprintf(err_last, sizeof err_last, "%s: error: ", file ? file : "evsim");
  if (n > 0 && (size_t)n < sizeof err_last)
    vsnprintf(err_last + n, sizeof err_last - (size_t)n, fmt, ap);
  if (!err_first_set)
    memcpy(err_first, err_last, sizeof err_first);
  err_first_set = true;
}

static void verror(const char *file, long line, long col, const char *fmt, va_list ap) {
  va_list ap2;
  va_copy(ap2, ap);
  remember(file, line, col, fmt, ap2);
  va_end(ap2);
  nerrors++;
  if (nerrors > DIAG_MAX_ERRORS) {
    if (nerrors == DIAG_MAX_ERRORS + 1 && diag_fp())
      fprintf(diag_fp(), "evsim: error: too many errors, stopping the list\n");
    return;
  }
  vdiag("error", file, line, col, fmt, ap);
}

/* Warnings and notes share a cap: past it they are counted, and
 * diag_finish says how many were not shown. */
static void other(const char *sev, const char *file, long line, long col, const char *fmt,
                  va_list ap) {
  if (quiet)
    return;
  if (++nother > DIAG_MAX_OTHER) {
    nsuppressed++;
    return;
  }
  vdiag(sev, file, line, col, fmt, ap);
}

void diag_error(const char *file, long line, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  verror(file, line, 0, fmt, ap);
  va_end(ap);
}

void diag_error_at(const char *file, long line, long col, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  verror(file, line, col, fmt, ap);
  va_end(ap);
}

void diag_warning(const char *file, long line, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  other("warning", file, line, 0, fmt, ap);
  va_end(ap);
}

void diag_warning_at(const char *file, long line, long col, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  other("warning", file, line, col, fmt, ap);
  va_end(ap);
}

void diag_note(const char *file, long line, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  other("note", file, line, 0, fmt, ap);
  va_end(ap);
}

void diag_note_at(const char *file, long line, long col, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  other("note", file, line, col, fmt, ap);
  va_end(ap);
}

void diag_finish(void) {
  if (nsuppressed && diag_fp())
    fprintf(diag_fp(), "evsim: note: %d more warnings and notes not shown (the first %d are)\n",
            nsuppressed, DIAG_MAX_OTHER);
  nsuppressed = 0;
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
double *xmalloc_d(size_t n) { return xmalloc((n ? n : 1) * sizeof(double)); }

char *xstrdup(const char *s) {
  size_t n = strlen(s) + 1;
  return memcpy(xmalloc(n), s, n);
}

/* A plain decimal such as loggers and SUMO write ("-12.3456"), up to 15
 * digits: the digits as an integer, exact in a double, divided by an
 * exact power of ten, is the correctly rounded value (Clinger's fast
 * path), the same double strtod gives, at a fraction of its cost (strtod
 * was a sixth of a batch run's time).  Anything else: false. */
static bool fast_decimal(const char *s, double *out) {
  static const double p10[] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
                               1e12, 1e13, 1e14, 1e15};
  unsigned long long m = 0;
  int digits = 0, frac = -1;
  bool neg = *s == '-';
  if (neg)
    s++;
  for (;; s++) {
    if (*s >= '0' && *s <= '9') {
      m = m * 10 + (unsigned)(*s - '0');
      digits++;
      if (frac >= 0)
        frac++;
    } else if (*s == '.' && frac < 0) {
      frac = 0;
    } else {
      break;
    }
  }
  if (*s || digits == 0 || digits > 15)
    return false;
  *out = (double)m / p10[frac > 0 ? frac : 0];
  if (neg)
    *out = -*out;
  return true;
}

const char *not_number_why(const char *s) {
  char *end;
  double v;
  errno = 0;
  v = strtod(s, &end);
  if (end == s)
    return "is not a number";
  while (*end == ' ' || *end == '\t' || *end == '\r')
    end++;
  if (*end)
    return "is not a number";
  if (isnan(v))
    return "is not a number (NaN)";
  if (isinf(v) || errno == ERANGE)
    return fabs(v) > 1 || isinf(v) ? "is beyond the range of a double (+-1.8e308)"
                                   : "is too small for a double (below 2.2e-308)";
  return "is not a number";
}

bool parse_double(const char *s, double *out) {
  char *end;
  double v;
  while (*s == ' ' || *s == '\t')
    s++;
  if (!*s)
    return false;
  if (fast_decimal(s, out))
    return true;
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

char *read_file(const char *path, size_t *len) {
  char msg[FCLC_IO_MSG];
  struct stat st;
  /* the size first: a huge file is refused before it is read */
  if (stat(path, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > READ_FILE_MAX) {
    diag_error(path, 0, "larger than %d MB: not a file evsim reads whole", READ_FILE_MAX >> 20);
    return NULL;
  }
  char *s = fclc_read_file(path, len, msg, sizeof msg); /* fileio.c: the one whole-file reader */
  if (!s) diag_error(path, 0, "%s", msg);
  return s;
}

long csv_field_col(const char *line, size_t len, char delim, int f) {
  size_t i = 0;
  bool quoted = false;
  if (f < 0)
    return 0;
  for (int k = 0; k < f; i++) {
    if (i >= len)
      return 0;
    if (line[i] == '"')
      quoted = !quoted; /* "" inside quotes toggles twice */
    else if (line[i] == delim && !quoted)
      k++;
  }
  while (i < len && (line[i] == ' ' || line[i] == '\t'))
    i++;
  return (long)i + 1;
}

void line_reader_init(line_reader *r, FILE *fp) {
  memset(r, 0, sizeof *r);
  r->fp = fp;
  r->cap = 1 << 16;
  r->buf = xmalloc(r->cap);
  r->line_cap = 256;
  r->line = xmalloc(r->line_cap);
}

void line_reader_free(line_reader *r) {
  free(r->buf);
  free(r->line);
  memset(r, 0, sizeof *r);
}

static void line_append(line_reader *r, size_t *n, const char *s, size_t len) {
  if (*n + len + 2 > r->line_cap) {
    while (*n + len + 2 > r->line_cap)
      r->line_cap *= 2;
    r->line = xrealloc(r->line, r->line_cap);
  }
  memcpy(r->line + *n, s, len);
  *n += len;
}

/* The block is searched with memchr for the next LF and the next CR; the
 * CR's position is kept until the reader passes it, so a file without CRs
 * is scanned for them once a block, not once a line. */
ssize_t line_reader_next(line_reader *r) {
  size_t n = 0;
  for (;;) {
    if (r->pos == r->len) {
      if (r->eof)
        break;
      r->len = fread(r->buf, 1, r->cap, r->fp);
      r->pos = 0;
      r->cr = 0;
      r->cr_known = false;
      if (r->len == 0) {
        r->eof = true;
        if (ferror(r->fp))
          return -1;
        break;
      }
    }
    if (r->skip_lf) {
      /* the LF of a CR LF */
      r->skip_lf = false;
      if (r->buf[r->pos] == '\n' && ++r->pos == r->len)
        continue;
    }
    const char *start = r->buf + r->pos, *lf = memchr(start, '\n', r->len - r->pos);
    if (!r->cr_known || r->cr < r->pos) {
      const char *c = memchr(start, '\r', r->len - r->pos);
      r->cr = c ? (size_t)(c - r->buf) : r->len;
      r->cr_known = true;
    }
    size_t stop = lf ? (size_t)(lf - r->buf) : r->len;
    bool cr = r->cr < stop;
    if (cr)
      stop = r->cr;
    line_append(r, &n, start, stop - r->pos);
    if (stop < r->len) {
      r->pos = stop + 1;
      r->skip_lf = cr;
      line_append(r, &n, "\n", 1);
      break;
    }
    r->pos = r->len;
  }
  r->line[n] = '\0';
  return (ssize_t)n;
}

FILE *open_input(const char *path, const char *what) {
  struct stat st;
  FILE *fp = fopen(path, "rb");
  if (!fp) {
    diag_error(path, 0, "cannot open: %s", strerror(errno));
    return NULL;
  }
  if (fstat(fileno(fp), &st) == 0 && S_ISDIR(st.st_mode)) {
    diag_error(path, 0, "is a directory, not a %s", what);
    fclose(fp);
    return NULL;
  }
  fclc_input_note(fp); /* an output naming it is refused (fileio.h) */
  return fp;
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
