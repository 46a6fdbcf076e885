/* batch.c: `evsim batch`, a manifest of trips through run (or gap), one
 * JSON line per trip in the manifest's order, N at a time, restartable.
 *
 * A manifest line is a trip and, optionally, options for it alone, split
 * into words as sh splits a simple command ('...', "...", \ escapes; no
 * expansion): `trips/a.csv --regen fuzzy --soc0 80`.  They come after the
 * command line's and override them, as they would on `evsim run`'s command
 * line; blank lines and lines starting with '#' are skipped.  Each trip's
 * line is what `evsim run --json-lines` (fleet_lines) or `evsim gap
 * --json-lines` writes for the same options and path, so a GNU parallel
 * run of those commands over the manifest gives the same bytes.
 *
 * -j N forks N worker processes after the model is loaded (the vehicle,
 * and a --fis, which the front end keeps in static storage: each process
 * has its own copy, and a trip whose own options name another model
 * reloads it in its worker only).  The parent hands out manifest lines over
 * a pipe per worker and writes the results in manifest order as they
 * complete, each line with one write(2), holding at most 4 N results that
 * finished ahead of the next one due.
 *
 * Restarts: --resume -o OUT reads OUT, checks that its k complete lines
 * are the results of the manifest's first k trips, drops a partial last
 * line (a kill in the middle of a write), and runs the rest.  A kill loses
 * only the trips in flight and those finished ahead of an unfinished one;
 * nothing in OUT is ever half a line that a resume would count.
 *
 * A trip that fails gets an error line (fleet.c) and the batch goes on;
 * the exit status is then 1 (also when a resumed output holds one), 2 for
 * bad usage, 0 when every trip in the output succeeded.  A worker that
 * dies (a crash, a kill) gives its trip an error line and is replaced.
 */
#include "evsim.h"
#include "gap.h"
#include "jsonl.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char batch_help[] =
    "usage: evsim batch [--command run|gap] [trip options] [run or gap options]\n"
    "                   [-j N] [-o OUT.jsonl] [--resume] MANIFEST\n"
    "(MANIFEST last.)\n"
    "Runs every trip of MANIFEST (one a line: a path, then optionally options for that\n"
    "trip alone, which override the command line's; '-' reads it from stdin; blank\n"
    "lines and #-comments skipped) and writes one JSON line per trip, in the\n"
    "manifest's order: the line `evsim run --json-lines` (or `evsim gap --json-lines`)\n"
    "prints for it, byte for byte.  A trip that fails gets an error line\n"
    "{\"trip\", \"error\"} and the batch goes on; the exit status is then 1.\n"
    "  --command C        run (the default: the simulation summary) or gap (the\n"
    "                     diagnosis of each trip on its own); gap's own options\n"
    "                     (evsim gap --help) are passed on to it\n"
    "  --compare-regen    (run) also under fuzzy, full and none: by_regen in each line\n"
    "  -j N               N trips at a time, each in a worker process (default 1)\n"
    "  -o OUT.jsonl       the lines go here, each written whole as its trip ends in\n"
    "                     turn (default: stdout)\n"
    "  --resume           continue OUT: its complete lines must be the results of the\n"
    "                     manifest's first trips (checked); a partial last line (a kill\n"
    "                     during a write) is dropped; the remaining trips are run\n"
    "  --progress         trips done on stderr (the default when it is a terminal)\n"
    "A manifest entry is one trip: a log, or FILE#ID of an fcd file (--format\n"
    "sumo-fcd); a whole fcd file is evsim run --json-lines' (README: Fleets).\n"
    "trip options:\n";

typedef struct {
  bool gap;          /* --command gap                                   */
  trip_setup s;      /* run: the command line's trip options            */
  unsigned flags;    /* run: FLEET_BY_REGEN                             */
  char **pass;       /* gap: its options, passed on                     */
  int npass;
  long jobs;
  const char *out, *manifest;
  bool resume, progress;
} batch_opts;

/* ---- the manifest ---------------------------------------------------- */

/* Splits a line into words as sh does for a simple command, without
 * expansions: blanks separate words, '...' keeps everything, "..." all but
 * \\ \" \$ \` escapes, \ escapes a character outside quotes.  words[k]
 * point into one allocation, *store; cols (NULL, or room for
 * strlen(s) / 2 + 2) gets the column where each starts.  false on an
 * unclosed quote, *n then counting the word that has it. */
static bool split_words(const char *s, char ***words, int *n, char **store, long *cols) {
  const char *s0 = s;
  size_t len = strlen(s);
  char *o = xmalloc(len + 1), **w = xmalloc((len / 2 + 2) * sizeof *w);
  int k = 0;
  *store = o;
  *words = w;
  while (*s) {
    bool word = false;
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
      s++;
    if (!*s)
      break;
    if (cols)
      cols[k] = (long)(s - s0) + 1;
    w[k++] = o;
    *n = k;
    while (*s && *s != ' ' && *s != '\t' && *s != '\r' && *s != '\n') {
      word = true;
      if (*s == '\'') {
        const char *e = strchr(s + 1, '\'');
        if (!e)
          return false;
        memcpy(o, s + 1, (size_t)(e - s - 1));
        o += e - s - 1;
        s = e + 1;
      } else if (*s == '"') {
        for (s++; *s && *s != '"'; s++) {
          if (*s == '\\' && s[1] && strchr("\\\"$`", s[1]))
            s++;
          *o++ = *s;
        }
        if (*s != '"')
          return false;
        s++;
      } else if (*s == '\\' && s[1]) {
        *o++ = s[1];
        s += 2;
      } else {
        *o++ = *s++;
      }
    }
    (void)word;
    *o++ = '\0';
  }
  w[k] = NULL;
  *n = k;
  return true;
}

typedef struct {
  FILE *fp;
  const char *path;
  char *line;
  size_t cap;
  long lineno;
} manifest;

/* The next entry (a line with a word), or NULL at the end. */
static const char *next_entry(manifest *m, long *lineno) {
  ssize_t n;
  while ((n = getline(&m->line, &m->cap, m->fp)) > 0) {
    const char *p = m->line;
    m->lineno++;
    if (memchr(m->line, '\0', (size_t)n)) {
      diag_error(m->path, m->lineno, "NUL byte: not a text file");
      continue; /* still counted: its trip gets an error line below */
    }
    if (m->lineno == 1 && n >= 3 && memcmp(m->line, "\xef\xbb\xbf", 3) == 0) {
      memmove(m->line, m->line + 3, (size_t)n - 2); /* a UTF-8 byte-order mark, with the NUL */
      n -= 3;
    }
    while (*p == ' ' || *p == '\t')
      p++;
    if (*p == '#' || *p == '\n' || *p == '\r' || *p == '\0')
      continue;
    if (m->line[n - 1] == '\n')
      m->line[n - 1] = '\0';
    *lineno = m->lineno;
    return m->line;
  }
  return NULL;
}

/* ---- one trip -------------------------------------------------------- */

/* The model a trip's options name: the one open when they name the same
 * vehicle, strategy and --fis, else reopened (the front end holds one FIS
 * per process). */
typedef struct {
  sim_model m;
  bool open;
  char *vehicle, *fis;
  ev_regen regen;
} model_cache;

static bool same(const char *a, const char *b) {
  return a == b || (a && b && strcmp(a, b) == 0);
}

static void cache_close(model_cache *c) {
  if (c->open)
    sim_model_close(&c->m);
  free(c->vehicle);
  free(c->fis);
  memset(c, 0, sizeof *c);
}

static const sim_model *cache_get(model_cache *c, const trip_setup *s, unsigned flags) {
  trip_setup ms = *s;
  if (c->open && same(c->vehicle, s->vehicle) && same(c->fis, s->fis) && c->regen == s->regen)
    return &c->m;
  cache_close(c);
  if (flags & FLEET_BY_REGEN)
    ms.regen = EV_REGEN_FUZZY; /* the FLmRB open whatever --regen says */
  if (!sim_model_open(&c->m, &ms))
    return NULL;
  c->m.regen = s->regen;
  c->open = true;
  c->vehicle = xstrdup(s->vehicle);
  c->fis = s->fis ? xstrdup(s->fis) : NULL;
  c->regen = s->regen;
  return &c->m;
}

/* An error line for a manifest entry that did not get as far as a trip. */
static int entry_error(FILE *fp, const char *path) {
  fleet_error_line(fp, path, NULL, diag_first_error() ? diag_first_error() : "evsim: error");
  return 1;
}

/* Manifest entry `text` (line lineno) through the command into fp;
 * 0, or 1 when its line is an error line. */
static int run_entry(const batch_opts *o, model_cache *mc, const char *text, long lineno,
                     FILE *fp) {
  char **w, *store;
  long *col = xmalloc((strlen(text) / 2 + 2) * sizeof *col);
  int n = 0, rc = 1;
  diag_mark();
  if (!split_words(text, &w, &n, &store, col) || n == 0) {
    diag_error_at(o->manifest, lineno, n ? col[n - 1] : 1, "unclosed quote");
    rc = entry_error(fp, text);
  } else if (o->gap) {
    /* evsim gap PASSED... ENTRY-OPTIONS... --json-lines PATH, as parallel runs it */
    int argc = 0;
    char **argv = xmalloc(((size_t)o->npass + (size_t)n + 3) * sizeof *argv);
    char gap[] = "gap", jl[] = "--json-lines";
    argv[argc++] = gap;
    for (int i = 0; i < o->npass; i++)
      argv[argc++] = o->pass[i];
    for (int i = 1; i < n; i++)
      argv[argc++] = w[i];
    argv[argc++] = jl;
    argv[argc++] = w[0];
    argv[argc] = NULL;
    rc = gap_command(argc, argv, fp, false);
    if (rc == 2) { /* a usage error of the entry's options: no line yet */
      diag_error_at(o->manifest, lineno, n > 1 ? col[1] : 1, "bad options for this trip (above)");
      rc = entry_error(fp, w[0]);
    }
    free(argv);
  } else {
    trip_setup ts = o->s;
    const sim_model *m;
    int r = 1;
    for (int i = 1; i < n && r > 0; i++) {
      r = trip_setup_arg(&ts, TS_ALL, n, w, &i);
      if (r == 0)
        diag_error_at(o->manifest, lineno, col[i],
                      "'%s' is not a trip option (a manifest line is a path and trip options)",
                      w[i]);
    }
    if (r <= 0 || !trip_setup_done(&ts, true)) {
      rc = entry_error(fp, w[0]);
    } else if (fcd_whole_file(w[0], &ts.trip)) {
      diag_error_at(o->manifest, lineno, col[0],
                    "'%s' is a whole fcd file: a batch entry is one trip (FILE#ID); evsim run "
                    "--json-lines takes every vehicle of a file",
                    w[0]);
      rc = entry_error(fp, w[0]);
    } else if (!(m = cache_get(mc, &ts, o->flags))) {
      rc = entry_error(fp, w[0]);
    } else {
      rc = fleet_lines(m, &ts, w[0], o->flags, fp, NULL);
    }
  }
  free(w);
  free(store);
  free(col);
  return rc;
}

/* The entry's output as one buffer. */
static int run_entry_buf(const batch_opts *o, model_cache *mc, const char *text, long lineno,
                         char **buf, size_t *len) {
  FILE *fp = open_memstream(buf, len);
  int rc;
  if (!fp) {
    fprintf(stderr, "evsim: error: out of memory\n");
    exit(1);
  }
  rc = run_entry(o, mc, text, lineno, fp);
  if (fclose(fp) != 0) {
    fprintf(stderr, "evsim: error: out of memory\n");
    exit(1);
  }
  return rc;
}

/* ---- pipes ----------------------------------------------------------- */

/* All n bytes, through EINTR and short transfers; false at an error or EOF. */
static bool xfer(int fd, void *p, size_t n, bool out) {
  char *c = p;
  while (n) {
    ssize_t k = out ? write(fd, c, n) : read(fd, c, n);
    if (k < 0 && errno == EINTR)
      continue;
    if (k <= 0)
      return false;
    c += k, n -= (size_t)k;
  }
  return true;
}
static bool write_all(int fd, const void *p, size_t n) { return xfer(fd, (void *)(uintptr_t)p, n, true); }
static bool read_all(int fd, void *p, size_t n) { return xfer(fd, p, n, false); }

/* a message: index, line (or status), length, then the bytes */
typedef struct {
  int64_t index, arg;
  uint64_t len;
} msg_head;

static bool send_msg(int fd, int64_t index, int64_t arg, const char *p, size_t n) {
  msg_head h = {index, arg, n};
  return write_all(fd, &h, sizeof h) && write_all(fd, p, n);
}

static bool recv_msg(int fd, msg_head *h, char **p) {
  if (!read_all(fd, h, sizeof *h) || h->len > ((uint64_t)1 << 40))
    return false;
  *p = xmalloc(h->len + 1);
  if (!read_all(fd, *p, h->len)) {
    free(*p);
    return false;
  }
  (*p)[h->len] = '\0';
  return true;
}

/* ---- workers --------------------------------------------------------- */

typedef struct {
  pid_t pid;
  int task, result;  /* the parent's ends                               */
  int64_t busy;      /* the entry it holds, or -1                       */
  char *text;        /* that entry, for an error line if it dies        */
  long lineno;
} worker;

static void worker_loop(const batch_opts *o, model_cache *mc, int task, int result) {
  msg_head h;
  char *text;
  while (recv_msg(task, &h, &text)) {
    char *buf;
    size_t len;
    int rc = run_entry_buf(o, mc, text, (long)h.arg, &buf, &len);
    fflush(stderr);
    if (!send_msg(result, h.index, rc, buf, len))
      _exit(1);
    free(buf);
    free(text);
  }
  _exit(0);
}

static bool spawn(worker *ws, long k, long nw, const batch_opts *o, model_cache *mc, int out_fd) {
  int tp[2], rp[2];
  worker *w = &ws[k];
  if (pipe(tp) != 0 || pipe(rp) != 0) {
    diag_error(NULL, 0, "cannot make a pipe: %s", strerror(errno));
    return false;
  }
  fflush(NULL);
  w->pid = fork();
  if (w->pid < 0) {
    diag_error(NULL, 0, "cannot fork a worker: %s", strerror(errno));
    return false;
  }
  if (w->pid == 0) {
    /* the parent's ends of every pipe are closed here, so that a worker
     * sees the end of its tasks when the parent goes, however it goes */
    for (long j = 0; j < nw; j++)
      if (j != k && ws[j].pid > 0)
        close(ws[j].task), close(ws[j].result);
    close(tp[1]), close(rp[0]);
    if (out_fd > 2)
      close(out_fd);
    signal(SIGPIPE, SIG_DFL);
    worker_loop(o, mc, tp[0], rp[1]);
  }
  close(tp[0]), close(rp[1]);
  w->task = tp[1], w->result = rp[0];
  w->busy = -1;
  return true;
}

/* ---- the output ------------------------------------------------------ */

/* The record's trip: "trip", or a gap record's trips[0].trip. */
static const char *record_trip(const jl_value *j) {
  const char *t = jl_str(jl_get(j, "trip"));
  return t ? t : jl_str(jl_get(jl_at(jl_get(j, "trips"), 0), "trip"));
}

typedef struct {
  char **trip;       /* the trip of each complete line                   */
  long n, errors;
} done_lines;

/* --resume: reads OUT's complete lines, truncates a partial last one. */
static bool read_done(int fd, const char *path, done_lines *d) {
  FILE *fp = fdopen(dup(fd), "r");
  char *line = NULL;
  size_t cap = 0;
  ssize_t n;
  off_t keep = 0;
  long lineno = 0;
  bool ok = true;
  if (!fp) {
    diag_error(path, 0, "cannot read: %s", strerror(errno));
    return false;
  }
  while (ok && (n = getline(&line, &cap, fp)) > 0) {
    jl_error err;
    jl_value *j;
    lineno++;
    if (line[n - 1] != '\n') {
      diag_note(path, lineno, "a partial last line (%zd bytes: the batch was stopped while "
                "writing it) is dropped; its trip is run again", n);
      break;
    }
    j = jl_parse(line, (size_t)n, &err);
    if (!jl_is_object(j) || !record_trip(j)) {
      diag_error_at(path, lineno, j ? 1 : err.col, "not a trip's JSON line (%s): --resume "
                    "continues an output of evsim batch", j ? "no \"trip\"" : err.text);
      ok = false;
    } else {
      d->trip = xrealloc(d->trip, ((size_t)d->n + 1) * sizeof *d->trip);
      d->trip[d->n++] = xstrdup(record_trip(j));
      d->errors += jl_get(j, "error") != NULL;
      keep += n;
    }
    jl_free(j);
  }
  free(line);
  fclose(fp);
  if (ok && ftruncate(fd, keep) != 0) {
    diag_error(path, 0, "cannot truncate: %s", strerror(errno));
    ok = false;
  }
  if (ok && lseek(fd, 0, SEEK_END) < 0)
    ok = false;
  return ok;
}

/* Is done line k the result of manifest entry `text`? */
static bool same_trip(const done_lines *d, long k, const char *text) {
  char **w, *store, *file = NULL;
  int n = 0;
  bool ok = split_words(text, &w, &n, &store, NULL) && n > 0;
  if (ok) {
    file = fcd_file_of(w[0]); /* FILE#ID's line names FILE */
    ok = strcmp(d->trip[k], w[0]) == 0 || strcmp(d->trip[k], file) == 0;
  }
  free(file);
  free(w);
  free(store);
  return ok;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the command ----------------------------------------------------- */

/* 0 parsed, 1 after --help, 2 a usage error */
static int parse(int argc, char **argv, batch_opts *o) {
  memset(o, 0, sizeof *o);
  trip_setup_init(&o->s);
  o->jobs = 1;
  o->progress = isatty(2);
  o->pass = xcalloc((size_t)argc + 1, sizeof *o->pass);
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--command") == 0 && i + 1 < argc) {
      const char *c = argv[++i];
      if (strcmp(c, "gap") != 0 && strcmp(c, "run") != 0)
        return usage_error("batch", "--command takes run or gap, not '%s'", c);
      o->gap = strcmp(c, "gap") == 0;
    }
  }
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    bool more = i + 1 < argc;
    if (is_help(a)) {
      fputs(batch_help, stdout);
      trip_setup_help(stdout, TS_ALL);
      return 1;
    } else if (strcmp(a, "--command") == 0) {
      i++;
    } else if (strcmp(a, "-j") == 0 && more) {
      double j;
      if (!parse_double(argv[++i], &j) || j < 1 || j > 256 || j != floor(j))
        return usage_error("batch", "-j takes a whole number from 1 to 256, not '%s'", argv[i]);
      o->jobs = (long)j;
    } else if (strcmp(a, "-o") == 0 && more) {
      o->out = argv[++i];
    } else if (strcmp(a, "--resume") == 0) {
      o->resume = true;
    } else if (strcmp(a, "--progress") == 0) {
      o->progress = true;
    } else if (!o->gap && strcmp(a, "--compare-regen") == 0) {
      o->flags |= FLEET_BY_REGEN;
    } else if (i == argc - 1 && (a[0] != '-' || strcmp(a, "-") == 0)) {
      o->manifest = a; /* last, so that gap's options may take any values */
    } else if (o->gap) {
      o->pass[o->npass++] = argv[i]; /* gap's own parser judges them */
    } else {
      int r = trip_setup_arg(&o->s, TS_ALL, argc, argv, &i);
      if (r < 0)
        return 2;
      if (r == 0)
        return unknown_option_text("batch", batch_help, TS_ALL, a);
    }
  }
  if (!o->manifest)
    return usage_error("batch", "no manifest given (the last argument, - for stdin)");
  if (o->resume && (!o->out || strcmp(o->out, "-") == 0))
    return usage_error("batch", "--resume continues an output file: give -o OUT");
  for (int i = 0; i < o->npass; i++)
    if (strcmp(o->pass[i], "--json") == 0 || strcmp(o->pass[i], "--report") == 0 ||
        strcmp(o->pass[i], "--train") == 0 || strcmp(o->pass[i], "--per-trip") == 0)
      return usage_error("batch", "%s is not for a batch: each trip's analysis is its JSON line",
                         o->pass[i]);
  if (o->gap) {
    /* the options once, so that a mistake is one message, not one a trip */
    char **av = xmalloc(((size_t)o->npass + 3) * sizeof *av);
    char gap[] = "gap";
    int rc;
    av[0] = gap;
    memcpy(av + 1, o->pass, (size_t)o->npass * sizeof *av);
    av[o->npass + 1] = NULL;
    rc = gap_command(o->npass + 1, av, NULL, true);
    free(av);
    return rc;
  }
  return trip_setup_done(&o->s, true) ? 0 : 2;
}

int cmd_batch(int argc, char **argv) {
  batch_opts o;
  model_cache mc = {0};
  manifest mf = {0};
  done_lines d = {0};
  worker *ws = NULL;
  int rc = parse(argc, argv, &o), out_fd = 1, status = 0;
  long nw = 0;
  int64_t next_read = 0, next_write = 0, window;
  struct ring {
    bool ready;
    int rc;
    char *buf;
    size_t len;
  } *ring = NULL;
  bool eof = false, failed = false;
  double shown = 0;
  const char *text;
  long lineno;

  if (rc) {
    free(o.pass);
    return rc == 1 ? 0 : rc;
  }
  mf.path = strcmp(o.manifest, "-") == 0 ? "<stdin>" : o.manifest;
  mf.fp = strcmp(o.manifest, "-") == 0 ? stdin : fopen(o.manifest, "r");
  if (mf.fp == stdin)
    trip_stdin_take("the manifest"); /* the first to: it cannot fail */
  if (!mf.fp) {
    diag_error(o.manifest, 0, "cannot open: %s", strerror(errno));
    free(o.pass);
    return 1;
  }
  fclc_input_note(mf.fp);
  /* the model once, before any fork (the workers inherit it) */
  if (!o.gap && !cache_get(&mc, &o.s, o.flags)) {
    status = 1;
    goto out;
  }
  if (o.out && strcmp(o.out, "-") != 0 && fclc_is_input(o.out)) {
    diag_error(NULL, 0, "cannot write '%s': it is an input of this command (the manifest, the "
               "vehicle or the FIS), and writing it would replace it (name another output)",
               o.out);
    status = 1;
    goto out;
  }
  if (o.out && strcmp(o.out, "-") != 0) {
    out_fd = open(o.out, O_RDWR | O_CREAT | (o.resume ? 0 : O_TRUNC), 0666);
    if (out_fd < 0) {
      diag_error(o.out, 0, "cannot open: %s", strerror(errno));
      status = 1;
      goto out;
    }
    if (o.resume && !read_done(out_fd, o.out, &d)) {
      status = 1;
      goto out;
    }
  }
  /* the entries already done must be this manifest's first ones */
  while (next_read < d.n && (text = next_entry(&mf, &lineno))) {
    if (!same_trip(&d, next_read, text)) {
      diag_error(o.out, (long)next_read + 1, "is the result of '%s', but manifest entry %ld "
                 "(%s:%ld) is '%s': not this manifest's output", d.trip[next_read],
                 (long)next_read + 1, mf.path, lineno, text);
      status = 1;
      goto out;
    }
    next_read++;
  }
  if (next_read < d.n) {
    diag_error(o.out, 0, "has %ld lines, the manifest %ld trips: not this manifest's output",
               d.n, (long)next_read);
    status = 1;
    goto out;
  }
  if (d.n)
    diag_note(o.out, 0, "%ld trips done already (%ld failed); resuming at manifest entry %ld",
              d.n, d.errors, d.n + 1);
  status = d.errors > 0;
  next_write = next_read;

  if (o.jobs == 1) {
    while ((text = next_entry(&mf, &lineno))) {
      char *buf;
      size_t len;
      status |= run_entry_buf(&o, &mc, text, lineno, &buf, &len);
      if (!write_all(out_fd, buf, len)) {
        diag_error(o.out, 0, "cannot write: %s", strerror(errno));
        free(buf);
        status = 1;
        goto out;
      }
      free(buf);
      next_write++;
      if (o.progress && now_s() - shown > 0.5)
        fprintf(stderr, "\revsim batch: %ld trips done", (long)next_write), shown = now_s();
    }
    goto done;
  }

  nw = o.jobs;
  window = 4 * nw;
  ws = xcalloc((size_t)nw, sizeof *ws);
  ring = xcalloc((size_t)window, sizeof *ring);
  for (long k = 0; k < nw; k++)
    if (!spawn(ws, k, nw, &o, &mc, out_fd)) {
      failed = true;
      break;
    }
  while (!failed) {
    struct pollfd *pf = xcalloc((size_t)nw, sizeof *pf);
    int np = 0, busy = 0;
    /* hand out entries to idle workers, up to the window */
    for (long k = 0; k < nw && !eof; k++) {
      if (ws[k].busy >= 0 || next_read - next_write >= window)
        continue;
      if (!(text = next_entry(&mf, &lineno))) {
        eof = true;
        break;
      }
      ws[k].busy = next_read++;
      free(ws[k].text);
      ws[k].text = xstrdup(text);
      ws[k].lineno = lineno;
      send_msg(ws[k].task, ws[k].busy, lineno, text, strlen(text)); /* a dead worker's
                                          result pipe says so below */
    }
    for (long k = 0; k < nw; k++)
      if (ws[k].busy >= 0) {
        pf[np].fd = ws[k].result;
        pf[np].events = POLLIN;
        np++, busy++;
      }
    if (!busy) {
      free(pf);
      break;
    }
    if (poll(pf, (nfds_t)np, -1) < 0 && errno != EINTR) {
      diag_error(NULL, 0, "poll: %s", strerror(errno));
      free(pf);
      failed = true;
      break;
    }
    for (int p = 0; p < np; p++) {
      long k = 0;
      msg_head h;
      char *buf;
      struct ring *r;
      if (!(pf[p].revents & (POLLIN | POLLHUP | POLLERR)))
        continue;
      while (ws[k].result != pf[p].fd)
        k++;
      if (recv_msg(ws[k].result, &h, &buf) && h.index == ws[k].busy) {
        r = &ring[h.index % window];
        r->rc = (int)h.arg;
        r->buf = buf;
        r->len = h.len;
      } else {
        /* the worker died: its trip gets an error line, a new one its place */
        int wst = 0;
        FILE *fp;
        char *words, **w;
        int n;
        close(ws[k].task), close(ws[k].result);
        waitpid(ws[k].pid, &wst, 0);
        diag_mark();
        diag_error(mf.path, ws[k].lineno, "the worker running this trip died (%s %d)",
                   WIFSIGNALED(wst) ? "signal" : "exit status",
                   WIFSIGNALED(wst) ? WTERMSIG(wst) : WEXITSTATUS(wst));
        r = &ring[ws[k].busy % window];
        fp = open_memstream(&r->buf, &r->len);
        split_words(ws[k].text, &w, &n, &words, NULL);
        fleet_error_line(fp, n ? w[0] : ws[k].text, NULL, diag_first_error());
        fclose(fp);
        free(w);
        free(words);
        r->rc = 1;
        ws[k].pid = 0;
        if (!spawn(ws, k, nw, &o, &mc, out_fd)) {
          failed = true;
          ws[k].busy = -1;
        }
      }
      r->ready = true;
      ws[k].busy = -1;
    }
    free(pf);
    /* the lines due, in manifest order */
    while (ring[next_write % window].ready) {
      struct ring *r = &ring[next_write % window];
      status |= r->rc;
      if (!write_all(out_fd, r->buf, r->len)) {
        diag_error(o.out, 0, "cannot write: %s", strerror(errno));
        failed = true;
        break;
      }
      free(r->buf);
      memset(r, 0, sizeof *r);
      next_write++;
    }
    if (o.progress && now_s() - shown > 0.5)
      fprintf(stderr, "\revsim batch: %ld trips done", (long)next_write), shown = now_s();
  }
  for (long k = 0; k < nw; k++)
    if (ws[k].pid > 0) {
      close(ws[k].task), close(ws[k].result);
      waitpid(ws[k].pid, NULL, 0);
      free(ws[k].text);
    }
  if (failed)
    status = 1;
done:
  if (o.progress)
    fprintf(stderr, "\revsim batch: %ld trips done\n", (long)next_write);
out:
  if (out_fd > 2 && close(out_fd) != 0) {
    diag_error(o.out, 0, "cannot write: %s", strerror(errno));
    status = 1;
  }
  if (mf.fp && mf.fp != stdin)
    fclose(mf.fp);
  free(mf.line);
  for (long k = 0; k < d.n; k++)
    free(d.trip[k]);
  free(d.trip);
  free(ws);
  free(ring);
  cache_close(&mc);
  free(o.pass);
  return status;
}
