/* compile.c: the `fclc compile` subcommand.
 *
 *   fclc compile MODEL.fcl -o OUT.c [--emit table|unrolled|fcl|fuzzylite|fis]
 *                [--real double|float] [--centroid exact|sampled:N[:RULE]]
 *                [--min-degree D] [--prefix NAME] [--block NAME]
 *
 * Loads the model through the front end (fclc_load), then hands the flat
 * model to one printer (emit.h).  The C back ends write OUT.c and OUT.h (OUT.h
 * is OUT with .c replaced, or with .h appended); the others write OUT alone,
 * or standard output for `-o -`.  The files are one output set (fileio.h):
 * both are checked before anything is written, and land together only after
 * the printer finished and every write succeeded, so an error leaves no file
 * behind, half-written or otherwise.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emit.h"
#include "fclc.h"
#include "fileio.h"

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
    diag_fatal("option '%s' needs a value", name);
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
        diag_fatal("unknown back end '%s' (table, unrolled, fcl, fuzzylite, fis)", v);
        return 1;
      }
      o.kind = (emit_kind)k;
    } else if ((v = opt_value(argc, argv, &i, "--real"))) {
      if (strcmp(v, "double") && strcmp(v, "float")) {
        diag_fatal("--real takes 'double' or 'float', not '%s'", v);
        return 1;
      }
      o.real_float = strcmp(v, "float") == 0;
    } else if ((v = opt_value(argc, argv, &i, "--centroid"))) {
      if (parse_centroid(v, &o.centroid) != 0) {
        diag_fatal("--centroid takes 'exact' or 'sampled:N[:midpoint|left|edges]', not '%s'", v);
        return 1;
      }
    } else if ((v = opt_value(argc, argv, &i, "--min-degree"))) {
      char *end;
      double d = strtod(v, &end);
      if (end == v || *end || !(d >= 0 && d <= 1)) {
        diag_fatal("--min-degree takes a number in [0, 1], not '%s'", v);
        return 1;
      }
      min_degree = d;
    } else if ((v = opt_value(argc, argv, &i, "--prefix"))) {
      prefix = v;
    } else if (argv[i][0] == '-' && argv[i][1] != 0) {
      diag_fatal("unknown option '%s'", argv[i]);
      fputs(usage, stderr);
      return 1;
    } else if (!model) {
      model = argv[i];
    } else {
      diag_fatal("more than one model file ('%s' and '%s')", model, argv[i]);
      return 1;
    }
  }
  if (!model || !out) {
    diag_fatal(!model ? "no model file" : "no output file (-o OUT)");
    fputs(usage, stderr);
    return 1;
  }
  o.centroid.min_degree = min_degree;
  int two = kind_header[o.kind];
  if (two && strcmp(out, "-") == 0) {
    diag_fatal("the C back ends write OUT.c and OUT.h; -o - is for fcl, fuzzylite and fis");
    return 1;
  }
  if (prefix && !*prefix) {
    diag_fatal("--prefix is empty");
    return 1;
  }

  const fz_model *m = fclc_load(model, block);
  if (!m)
    return 1;

  o.source = model;
  o.prefix = emit_c_ident(prefix ? prefix : m->name && *m->name ? m->name : "fb");
  char *hpath = two ? header_path(out) : NULL;
  if (hpath) {
    const char *slash = strrchr(hpath, '/');
    o.header_name = slash ? slash + 1 : hpath;
    /* the header name goes into an #include "...": keep it printable */
    for (const char *s = o.header_name; *s; s++)
      if (*s == '"' || *s == '\\' || (unsigned char)*s < 32 || (unsigned char)*s > 126) {
        diag_fatal("header name '%s' cannot be #included", o.header_name);
        return 1;
      }
  }

  /* the header first: a reader that sees the new OUT.c finds its header */
  fclc_outputs outs = { 0 };
  FILE *fh = NULL, *fc;
  if ((hpath && !(fh = fclc_output_file(&outs, hpath))) || !(fc = fclc_output_file(&outs, out))) {
    diag_fatal("%s", outs.msg);
    return 1;
  }
  static int (*const emitters[])(const fz_model *, const emit_opts *, FILE *, FILE *) = {
    emit_table, emit_unrolled, emit_fcl, emit_fuzzylite, emit_fis,
  };
  if (emitters[o.kind](m, &o, fc, fh) != 0) {
    fclc_output_discard(&outs);
    return 1;
  }
  if (fclc_output_commit(&outs) != 0) {
    diag_fatal("%s", outs.msg);
    return 1;
  }
  return 0;
}

int cmd_compile(int argc, char **argv)
{
  int rc = compile_main(argc, argv);
  emit_release();
  fclc_release();
  return rc;
}
