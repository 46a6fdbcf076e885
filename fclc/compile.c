/* compile.c: the `fclc compile` subcommand.
 *
 *   fclc compile MODEL.fcl -o OUT.c [--emit table|unrolled|fcl|fuzzylite|fis]
 *                [--real double|float] [--centroid exact|sampled:N[:RULE]]
 *                [--min-degree D] [--prefix NAME] [--block NAME]
 *
 * Loads the model through the front end (fclc_load), then hands the flat
 * model to one printer (emit.h).  The C back ends write OUT.c and OUT.h (OUT.h
 * is OUT with .c replaced, or with .h appended); the others write OUT alone,
 * or standard output for `-o -`.  Every file is written to a temporary file
 * in the same directory and renamed over its final name only after the
 * printer finished and fflush/ferror/fclose all succeeded, so an error
 * leaves no file behind, half-written or otherwise.
 */
#define _POSIX_C_SOURCE 200809L /* mkstemp, fchmod, fdopen */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "emit.h"
#include "fclc.h"

static const char *const kind_names[] = {
#define X(e, name, h) name,
  EMIT_KINDS(X)
#undef X
};
static const int kind_header[] = {
#define X(e, name, h) h,
  EMIT_KINDS(X)
#undef X
};

static const char usage[] =
  "usage: fclc compile MODEL.fcl -o OUT [--emit table|unrolled|fcl|fuzzylite|fis]\n"
  "                    [--real double|float] [--centroid exact|sampled:N[:midpoint|left|edges]]\n"
  "                    [--min-degree D] [--prefix NAME] [--block NAME]\n";

/* An output file being written: the temporary beside its final name. */
typedef struct {
  const char *path;  /* final name, NULL for stdout */
  char *tmp;
  FILE *f;
} outfile;

static int out_open(outfile *o, const char *path)
{
  o->path = path;
  o->tmp = NULL;
  if (!path) {
    o->f = stdout;
    return 0;
  }
  size_t n = strlen(path);
  o->tmp = emit_alloc(n + 16);
  snprintf(o->tmp, n + 16, "%s.tmpXXXXXX", path);
  int fd = mkstemp(o->tmp);
  if (fd < 0) {
    fclc_diag_fatal("cannot create '%s': %s", o->tmp, strerror(errno));
    return -1;
  }
  /* mkstemp makes the file 0600; give it what a plain fopen would */
  mode_t um = umask(0);
  umask(um);
  if (fchmod(fd, 0666 & ~um) != 0 || !(o->f = fdopen(fd, "w"))) {
    fclc_diag_fatal("cannot write '%s': %s", o->tmp, strerror(errno));
    close(fd);
    unlink(o->tmp);
    return -1;
  }
  return 0;
}

/* Flushes and closes; returns -1 (and removes the temporary) on error. */
static int out_close(outfile *o)
{
  if (!o->f)
    return 0;
  int bad = fflush(o->f) != 0 || ferror(o->f);
  int e = errno;
  if (o->path) {
    if (fclose(o->f) != 0 && !bad) {
      bad = 1;
      e = errno;
    }
  }
  o->f = NULL;
  if (bad) {
    fclc_diag_fatal("error writing '%s': %s", o->path ? o->path : "standard output", strerror(e));
    if (o->tmp)
      unlink(o->tmp);
    return -1;
  }
  return 0;
}

static void out_discard(outfile *o)
{
  if (o->f && o->path)
    fclose(o->f);
  o->f = NULL;
  if (o->tmp)
    unlink(o->tmp);
}

static int out_commit(outfile *o)
{
  if (!o->tmp)
    return 0;
  if (rename(o->tmp, o->path) != 0) {
    fclc_diag_fatal("cannot rename '%s' to '%s': %s", o->tmp, o->path, strerror(errno));
    unlink(o->tmp);
    return -1;
  }
  return 0;
}

static int parse_centroid(const char *s, fz_options *c)
{
  memset(c, 0, sizeof *c);
  if (strcmp(s, "exact") == 0) {
    c->centroid = FZ_CENTROID_EXACT;
    return 0;
  }
  if (strncmp(s, "sampled:", 8) != 0)
    return -1;
  char *end;
  errno = 0;
  unsigned long n = strtoul(s + 8, &end, 10);
  if (end == s + 8 || errno || n < 1 || n > 100000000ul || s[8] == '-')
    return -1;
  c->centroid = FZ_CENTROID_SAMPLED;
  c->samples = (unsigned)n;
  c->rule = FZ_SAMPLE_MIDPOINT;
  if (*end == 0)
    return 0;
  if (strcmp(end, ":midpoint") == 0)
    c->rule = FZ_SAMPLE_MIDPOINT;
  else if (strcmp(end, ":left") == 0)
    c->rule = FZ_SAMPLE_LEFT;
  else if (strcmp(end, ":edges") == 0)
    c->rule = FZ_SAMPLE_EDGES;
  else
    return -1;
  return 0;
}

/* OUT.c -> OUT.h, else OUT + ".h" */
static char *header_path(const char *out)
{
  size_t n = strlen(out);
  char *h = emit_alloc(n + 3);
  memcpy(h, out, n + 1);
  if (n > 2 && strcmp(out + n - 2, ".c") == 0)
    h[n - 1] = 'h';
  else
    strcat(h, ".h");
  return h;
}

/* the value of an option given as `--opt VALUE` or `--opt=VALUE` */
static const char *opt_value(int argc, char **argv, int *i, const char *name)
{
  size_t n = strlen(name);
  if (strncmp(argv[*i], name, n) != 0)
    return NULL;
  if (argv[*i][n] == '=')
    return argv[*i] + n + 1;
  if (argv[*i][n] != 0)
    return NULL;
  if (*i + 1 >= argc) {
    fclc_diag_fatal("option '%s' needs a value", name);
    exit(1);
  }
  return argv[++*i];
}

static int compile_main(int argc, char **argv)
{
  const char *model = NULL, *out = NULL, *block = NULL, *prefix = NULL, *v;
  double min_degree = 0;
  emit_opts o;
  memset(&o, 0, sizeof o);
  o.kind = EMIT_TABLE;
  for (int i = 1; i < argc; i++) {
    int r = fclc_opt_block(argc, argv, &i, &block);
    if (r < 0)
      return 1;
    if (r > 0)
      continue;
    if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
      fputs(usage, stdout);
      return 0;
    } else if ((v = opt_value(argc, argv, &i, "-o")) || (v = opt_value(argc, argv, &i, "--output"))) {
      out = v;
    } else if ((v = opt_value(argc, argv, &i, "--emit"))) {
      unsigned k = 0;
      while (k < EMIT_KIND_COUNT && strcmp(kind_names[k], v) != 0)
        k++;
      if (k == EMIT_KIND_COUNT) {
        fclc_diag_fatal("unknown back end '%s' (table, unrolled, fcl, fuzzylite, fis)", v);
        return 1;
      }
      o.kind = (emit_kind)k;
    } else if ((v = opt_value(argc, argv, &i, "--real"))) {
      if (strcmp(v, "double") && strcmp(v, "float")) {
        fclc_diag_fatal("--real takes 'double' or 'float', not '%s'", v);
        return 1;
      }
      o.real_float = strcmp(v, "float") == 0;
    } else if ((v = opt_value(argc, argv, &i, "--centroid"))) {
      if (parse_centroid(v, &o.centroid) != 0) {
        fclc_diag_fatal("--centroid takes 'exact' or 'sampled:N[:midpoint|left|edges]', not '%s'", v);
        return 1;
      }
    } else if ((v = opt_value(argc, argv, &i, "--min-degree"))) {
      char *end;
      double d = strtod(v, &end);
      if (end == v || *end || !(d >= 0 && d <= 1)) {
        fclc_diag_fatal("--min-degree takes a number in [0, 1], not '%s'", v);
        return 1;
      }
      min_degree = d;
    } else if ((v = opt_value(argc, argv, &i, "--prefix"))) {
      prefix = v;
    } else if (argv[i][0] == '-' && argv[i][1] != 0) {
      fclc_diag_fatal("unknown option '%s'", argv[i]);
      fputs(usage, stderr);
      return 1;
    } else if (!model) {
      model = argv[i];
    } else {
      fclc_diag_fatal("more than one model file ('%s' and '%s')", model, argv[i]);
      return 1;
    }
  }
  if (!model || !out) {
    fclc_diag_fatal(!model ? "no model file" : "no output file (-o OUT)");
    fputs(usage, stderr);
    return 1;
  }
  o.centroid.min_degree = min_degree;
  int two = kind_header[o.kind];
  if (two && strcmp(out, "-") == 0) {
    fclc_diag_fatal("the C back ends write OUT.c and OUT.h; -o - is for fcl, fuzzylite and fis");
    return 1;
  }
  if (prefix && !*prefix) {
    fclc_diag_fatal("--prefix is empty");
    return 1;
  }

  const fz_model *m = fclc_load(model, block);
  if (!m)
    return 1;
  if (m->nvars == 0) { /* the back ends would print empty arrays */
    fclc_diag_fatal("FUNCTION_BLOCK '%s' in '%s' is empty: there is nothing to compile", m->name, model);
    return 1;
  }

  o.source = model;
  o.prefix = emit_c_ident(prefix ? prefix : m->name && *m->name ? m->name : "fb");
  char *hpath = two ? header_path(out) : NULL;
  if (hpath) {
    const char *slash = strrchr(hpath, '/');
    o.header_name = slash ? slash + 1 : hpath;
    /* the header name goes into an #include "...": keep it printable */
    for (const char *s = o.header_name; *s; s++)
      if (*s == '"' || *s == '\\' || (unsigned char)*s < 32 || (unsigned char)*s > 126) {
        fclc_diag_fatal("header name '%s' cannot be #included", o.header_name);
        return 1;
      }
  }

  outfile fc = { 0 }, fh = { 0 };
  if (out_open(&fc, strcmp(out, "-") == 0 ? NULL : out) != 0)
    return 1;
  if (hpath && out_open(&fh, hpath) != 0) {
    out_discard(&fc);
    return 1;
  }
  static int (*const emitters[])(const fz_model *, const emit_opts *, FILE *, FILE *) = {
    emit_table, emit_unrolled, emit_fcl, emit_fuzzylite, emit_fis,
  };
  int rc = emitters[o.kind](m, &o, fc.f, hpath ? fh.f : NULL);
  if (rc != 0) {
    out_discard(&fc);
    out_discard(&fh);
    return 1;
  }
  if (out_close(&fc) != 0) {
    out_discard(&fh);
    return 1;
  }
  if (hpath && out_close(&fh) != 0) {
    if (fc.tmp)
      unlink(fc.tmp);
    return 1;
  }
  /* the header first: a reader that sees the new OUT.c finds its header */
  if (hpath && out_commit(&fh) != 0) {
    if (fc.tmp)
      unlink(fc.tmp);
    return 1;
  }
  if (out_commit(&fc) != 0)
    return 1;
  return 0;
}

int fclc_cmd_compile(int argc, char **argv)
{
  int rc = compile_main(argc, argv);
  emit_release();
  fclc_release();
  return rc;
}
