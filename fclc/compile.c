/* compile.c: the `fclc compile` subcommand (usage below, and --help).
 *
 * Loads the model through the front end (fclc_load), then hands the flat
 * model to one printer (emit.h).  The C back ends write OUT.c and OUT.h (OUT
 * must end in .c); the others write OUT alone, or standard output for
 * `-o -`.  The files are one output set (fileio.h): both are checked before
 * anything is written, and land together only after the printer finished
 * and every write succeeded, so an error leaves no file behind,
 * half-written or otherwise.  On success the C back ends say on stderr what
 * they wrote, the function to call and exactly what to compile and link
 * with it (the runtime directory: FCLC_RUNTIME_DIR from the environment, or
 * the one this fclc was built beside).
 */
#define _POSIX_C_SOURCE 200809L /* getcwd */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "emit.h"
#include "fclc.h"
#include "fileio.h"

#ifndef FCLC_RUNTIME_DIR
#define FCLC_RUNTIME_DIR "runtime"
#endif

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
  "usage: fclc compile MODEL.fcl -o OUT [options]\n"
  "\n"
  "Writes MODEL (the FUNCTION_BLOCK, or the one --block names) as C or as another\n"
  "fuzzy-system format.  The C back ends write OUT (which must end in .c) and the\n"
  "header beside it (OUT with .h for .c), and then say on stderr what they wrote,\n"
  "the function to call, and exactly what to compile and link with it.  On any\n"
  "error nothing is written and the exit status is 1.\n"
  "\n"
  "options:\n"
  "  -o, --output OUT     the file to write; - is standard output (fcl, fuzzylite,\n"
  "                       fis only)\n"
  "  --emit KIND          table (default): const tables run by a small engine,\n"
  "                         runtime/fz_table_<d|f|q16>.c;\n"
  "                       unrolled: straight-line C that needs nothing else;\n"
  "                       fcl: canonical IEC 61131-7 FCL; fuzzylite: the FCL\n"
  "                         dialect fuzzylite 6 reads; fis: a MATLAB/Octave .fis\n"
  "  --real TYPE          the C number type: double (default), float, or q16\n"
  "                       (Q16.16 fixed point in int32_t: value = round(x * 65536),\n"
  "                       integer arithmetic only, for cores without an FPU; fast\n"
  "                       path and exact centroid only)\n"
  "  --prefix NAME        the stem of every C symbol and of the include guard:\n"
  "                       NAME_<d|f|q16>_eval, NAME_<d|f|q16>_inputs, ...;\n"
  "                       default the FUNCTION_BLOCK's name (NAME_unrolled for\n"
  "                       --emit unrolled), so that variants of one model link\n"
  "                       into one program.  NAME must be a C identifier without\n"
  "                       '__' (which C++ reserves)\n"
  "  --require-fast       an error, not a warning, when the model is outside the\n"
  "                       fast path (the message names the term or operator);\n"
  "                       without it such a model compiles to the general path:\n"
  "                       the model as data for runtime/fz_eval.c (double, libm;\n"
  "                       with --real float runtime/fz_eval_f.c, float, libm)\n"
  "  --centroid MODE      exact (default): the centroid from the breakpoints of the\n"
  "                       aggregate; sampled:N[:midpoint|left|edges]: at N points,\n"
  "                       to reproduce a sampling peer (fuzzylite 6 is\n"
  "                       sampled:100:midpoint, jFuzzyLogic sampled:1000:left,\n"
  "                       MATLAB sampled:101:edges)\n"
  "  --min-degree D       a rule fires only when its degree is >= D, in [0, 1]\n"
  "                       (fuzzylite fires from 1e-6)\n"
  "  --block NAME         the FUNCTION_BLOCK to compile, in a file with several\n"
  "  --dialect D          iec (default), jfuzzylogic or fuzzylite: read the file as\n"
  "                       that tool does where they differ; the code computes what\n"
  "                       fclc eval --dialect D does\n"
  "  -q, --quiet          no summary on stderr (warnings and errors still print)\n"
  "  -h, --help           this text\n"
  "\n"
  "The first line of every output names the model by its base name, so the\n"
  "output is the same bytes for the same model and options wherever the files\n"
  "are.  Environment: FCLC_RUNTIME_DIR, the runtime directory the summary names\n"
  "(default: the one this fclc was built with, " FCLC_RUNTIME_DIR ").\n";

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

/* OUT.c -> OUT.h */
static char *header_path(const char *out)
{
  char *h = emit_strdup(out);
  h[strlen(h) - 1] = 'h';
  return h;
}

/* ---------------------------------------------------------------- the summary */

static const char *runtime_dir(void)
{
  const char *e = getenv("FCLC_RUNTIME_DIR");
  return e && *e ? e : FCLC_RUNTIME_DIR;
}

/* a path as typed from the working directory: relative when below it */
static const char *from_cwd(const char *path)
{
  static char cwd[4096];
  if (path[0] != '/' || !getcwd(cwd, sizeof cwd))
    return path;
  size_t n = strlen(cwd);
  if (strncmp(path, cwd, n) == 0 && path[n] == '/')
    return path + n + 1;
  return strcmp(path, cwd) == 0 ? "." : path;
}

/* a word for a POSIX shell: as it is, or in single quotes */
static const char *sh_word(const char *w)
{
  size_t n = strlen(w), j = 0;
  int plain = n > 0;
  for (const char *c = w; *c; c++)
    if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_./+-=:,@%", *c))
      plain = 0;
  if (plain)
    return w;
  char *q = emit_alloc(4 * n + 3);
  q[j++] = '\'';
  for (const char *c = w; *c; c++) {
    if (*c == '\'') {
      memcpy(q + j, "'\\''", 4);
      j += 4;
    } else {
      q[j++] = *c;
    }
  }
  q[j++] = '\'';
  return q;
}

static const char *dir_of(const char *path)
{
  const char *slash = strrchr(path, '/');
  if (!slash)
    return ".";
  if (slash == path)
    return "/";
  char *d = emit_strdup(path);
  d[slash - path] = 0;
  return d;
}

static const char *path_join(const char *dir, const char *file)
{
  size_t n = strlen(dir) + strlen(file) + 2;
  char *p = emit_alloc(n);
  snprintf(p, n, "%s/%s", dir, file);
  return p;
}

/* What a C back end wrote, the API, and the words to add to a compile line
 * to build and link it: the header's directory and the runtime on the
 * include path, OUT.c, and the runtime file it runs on. */
static void summary(const fz_model *m, const emit_opts *o, const char *out, const char *hpath)
{
  const char *rt = from_cwd(runtime_dir()), *p = o->prefix;
  int fast = o->result->fast;
  fprintf(stderr, "fclc: wrote %s and %s: FUNCTION_BLOCK %s, --emit %s, %s, %s path\n", out,
          hpath, m->name && *m->name ? m->name : "(unnamed)", kind_names[o->kind],
          EMIT_Q16(o) ? "q16 (Q16.16 in int32_t)" : emit_real_names[o->real],
          fast ? "fast" : "general");
  fprintf(stderr, "fclc: call: void %s_eval(const %s_inputs *in, %s_outputs *out); from %s\n", p,
          p, p, o->header_name);
  /* the include path, the C files, the libraries */
  char inc[8192], files[8192];
  const char *libs = fast ? "" : " -lm";
  if (fast && o->kind == EMIT_UNROLLED) {
    snprintf(inc, sizeof inc, "-I %s", sh_word(dir_of(out)));
    snprintf(files, sizeof files, "%s", sh_word(out));
  } else {
    snprintf(inc, sizeof inc, "-I %s -I %s", sh_word(dir_of(out)), sh_word(rt));
    snprintf(files, sizeof files, "%s %s", sh_word(out),
             sh_word(path_join(rt, fast ? emit_real_files[o->real]
                                       : EMIT_FLOAT(o) ? "fz_eval_f.c" : "fz_eval.c")));
  }
  fprintf(stderr, "fclc: compile and link with: %s %s%s\n", inc, files, libs);
  /* a C++ compiler would compile the .c files as C++ */
  fprintf(stderr, "fclc: from C++: compile the .c files with a C compiler (cc -c %s %s) and link "
                  "the objects%s into the program; %s has extern \"C\"\n", inc, files, libs,
          o->header_name);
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

/* the error for a --prefix that cannot be the stem of C symbols, or NULL */
static const char *bad_prefix(const char *v)
{
  if (!*v)
    return "is empty";
  if ((*v >= '0' && *v <= '9') || strspn(v, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                            "0123456789_") != strlen(v))
    return "is not a C identifier (letters, digits and '_', not starting with a digit)";
  if (strstr(v, "__") || v[0] == '_')
    return "starts with '_' or holds '__' (names C and C++ reserve)";
  if (!emit_is_c_ident(v))
    return "is a C keyword or a name the generated code uses";
  return NULL;
}

static int compile_main(int argc, char **argv)
{
  const char *model = NULL, *out = NULL, *block = NULL, *prefix = NULL, *v;
  double min_degree = 0;
  int quiet = 0;
  emit_opts o;
  emit_result res;
  memset(&o, 0, sizeof o);
  memset(&res, 0, sizeof res);
  o.kind = EMIT_TABLE;
  o.result = &res;
  for (int i = 1; i < argc; i++) {
    int r = fclc_opt_model(argc, argv, &i, &block);
    if (r < 0)
      return 1;
    if (r > 0)
      continue;
    if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
      fputs(usage, stdout);
      return fflush(stdout) == 0 && !ferror(stdout) ? 0 : 1;
    } else if (strcmp(argv[i], "-q") == 0 || strcmp(argv[i], "--quiet") == 0) {
      quiet = 1;
    } else if (strcmp(argv[i], "--require-fast") == 0) {
      o.require_fast = 1;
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
      unsigned k = 0;
      while (k < EMIT_REAL_COUNT && strcmp(emit_real_names[k], v) != 0)
        k++;
      if (k == EMIT_REAL_COUNT) {
        fclc_diag_fatal("--real takes 'double', 'float' or 'q16', not '%s'", v);
        return 1;
      }
      o.real = (emit_real)k;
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
      const char *why = bad_prefix(v);
      if (why) {
        fclc_diag_fatal("--prefix '%s' %s", v, why);
        return 1;
      }
      prefix = v;
    } else if (argv[i][0] == '-' && argv[i][1] != 0) {
      fclc_diag_fatal("unknown option '%s'%s", argv[i], fclc_did_you_mean(usage, argv[i]));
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
  size_t olen = strlen(out);
  if (two && (olen < 3 || strcmp(out + olen - 2, ".c") != 0 || out[olen - 3] == '/')) {
    fclc_diag_fatal("the C back ends write OUT.c and OUT.h: '%s' does not end in .c", out);
    return 1;
  }
  if (o.real != EMIT_REAL_DOUBLE && !two) {
    fclc_diag_fatal("--real is for the C back ends (table, unrolled)");
    return 1;
  }

  const fz_model *m = fclc_load(model, block);
  if (!m)
    return 1;
  /* the dialect's firing threshold (fuzzylite's) holds in every back end */
  if (m->min_degree > o.centroid.min_degree)
    o.centroid.min_degree = m->min_degree;
  if (m->nvars == 0) { /* the back ends would print empty arrays */
    fclc_diag_fatal("FUNCTION_BLOCK '%s' in '%s' is empty: there is nothing to compile", m->name, model);
    return 1;
  }

  const char *base = strrchr(model, '/');
  o.source = base ? base + 1 : model;
  /* the stem: PREFIX_TAG, without a doubled '_' */
  const char *stem = prefix ? prefix : emit_c_ident(m->name && *m->name ? m->name : "fb");
  if (!prefix && o.kind == EMIT_UNROLLED) {
    size_t n = strlen(stem) + 10;
    char *u = emit_alloc(n);
    snprintf(u, n, "%s%sunrolled", stem, stem[strlen(stem) - 1] == '_' ? "" : "_");
    stem = u;
  }
  {
    size_t n = strlen(stem) + 8;
    char *t = emit_alloc(n);
    snprintf(t, n, "%s%s%s", stem, stem[strlen(stem) - 1] == '_' ? "" : "_",
             emit_real_tags[o.real]);
    o.prefix = t;
  }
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

  /* the header first: a reader that sees the new OUT.c finds its header */
  fclc_outputs outs = { 0 };
  FILE *fh = NULL, *fc;
  if ((hpath && !(fh = fclc_output_file(&outs, hpath))) || !(fc = fclc_output_file(&outs, out))) {
    fclc_diag_fatal("%s", outs.msg);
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
    fclc_diag_fatal("%s", outs.msg);
    return 1;
  }
  if (hpath && !quiet)
    summary(m, &o, out, hpath);
  return 0;
}

int fclc_cmd_compile(int argc, char **argv)
{
  int rc = compile_main(argc, argv);
  emit_release();
  fclc_release();
  return rc;
}
