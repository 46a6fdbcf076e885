/* eval.c: `fclc eval MODEL.fcl [INPUTS.fld] [--block NAME] [--centroid MODE] ...`.
 *
 * Evaluates a model with the reference evaluator (runtime/fz_eval.c) on
 * every row of an FLD file (or stdin) and writes FLD to stdout: a header
 * with the inputs then the outputs, one row per input row, `%.9g` numbers.
 * The input's header may name the columns in any order; columns that name
 * outputs are ignored, so a reference FLD file can be fed back as it is.
 * The whole input is read and checked before the first line is written:
 * on any error nothing reaches stdout and the exit status is 1.
 *
 * --dialect iec|jfuzzylogic|fuzzylite reads the model as that tool does
 * where they differ (sema.c); the model carries it.
 *
 * MODE is `exact` (the default: closed form for piecewise-linear terms,
 * adaptive quadrature for smooth ones) or `sampled:N[:midpoint|left|edges]`
 * to reproduce a sampling peer (fuzzylite 6: sampled:100, its default
 * midpoint rule; jFuzzyLogic: sampled:1000:left; MATLAB: sampled:101:edges).
 * An output whose DEFAULT is NC keeps its value from the row before.
 *
 * --min-degree D fires only rules whose degree is at least D (fuzzylite 6
 * fires none below 1e-6; `sampled:N` with the midpoint rule, fuzzylite's
 * algorithm, implies 1e-6 unless told otherwise).  --digits N prints N
 * significant digits instead of 9.  --memberships adds, after the
 * outputs, the degree of every term of every input (columns `var.term`),
 * to check a model's shapes against another tool's tables and to see which
 * terms made an output.
 */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"
#include "fz_eval.h"

static void usage(FILE *f) {
  fputs("usage: fclc eval MODEL.fcl [INPUTS.fld] [--block NAME] [--dialect iec|jfuzzylogic|fuzzylite]\n"
        "                 [--centroid exact|sampled:N[:midpoint|left|edges]]\n"
        "                 [--min-degree D] [--digits N] [--memberships]\n"
        "Evaluates the model on every row of INPUTS.fld (default stdin) and writes FLD.\n"
        "  --dialect D      read the model as that tool does where they differ (default iec)\n"
        "  --centroid M     exact (default), or N samples: midpoint (fuzzylite 6: sampled:100),\n"
        "                   left (jFuzzyLogic: sampled:1000:left; with --dialect jfuzzylogic its\n"
        "                   x += step arithmetic too), edges (MATLAB: sampled:101:edges)\n"
        "  --min-degree D   fire only rules of degree >= D (fuzzylite: 1e-6)\n"
        "  --digits N       significant digits (default 9)\n"
        "  --memberships    print every input term's degree instead of the outputs\n",
        f);
}

static void help(void) {
  usage(stdout);
  fputs("Evaluates MODEL with the reference evaluator on every row of INPUTS (FLD:\n"
        "a header naming the input columns in any order, then rows of numbers;\n"
        "standard input when INPUTS is absent or -) and writes FLD to stdout: the\n"
        "inputs, then the outputs.  Columns naming outputs are ignored, so a\n"
        "reference file can be fed back.  The whole input is checked first: on any\n"
        "error nothing is written.\n"
        "  --block NAME      the FUNCTION_BLOCK to evaluate (needed when MODEL has several)\n"
        "  --centroid exact  the exact centroid (default): closed form for\n"
        "                    piecewise-linear terms, adaptive quadrature for smooth ones\n"
        "  --centroid sampled:N[:RULE]  N samples over the output range, as a\n"
        "                    sampling peer does: RULE midpoint (default; fuzzylite 6 is\n"
        "                    sampled:100), left (jFuzzyLogic: sampled:1000:left) or edges\n"
        "                    (MATLAB: sampled:101:edges)\n"
        "  --min-degree D    fire only rules whose degree is at least D, in [0, 1]\n"
        "                    (default 0; 1e-6, fuzzylite's threshold, with the sampled\n"
        "                    midpoint rule)\n"
        "  --digits N        significant digits of the numbers printed, 1 to 17 (default 9)\n"
        "  --memberships     print the degree of every term of every input (columns\n"
        "                    var.term) instead of the outputs\n"
        "  -h, --help        print this help\n"
        "An output whose DEFAULT is NC keeps its value from the row before.\n"
        "Exit status 0, or 1 on any error.\n",
        stdout);
}

/* "--name VALUE" or "--name=VALUE" at argv[*i]: the value, or NULL when
 * argv[*i] is not that option; *missing is set when the value is absent. */
static const char *opt_value(int argc, char **argv, int *i, const char *name, bool *missing) {
  size_t n = strlen(name);
  const char *a = argv[*i];
  if (strncmp(a, name, n) != 0) return NULL;
  if (a[n] == '=') return a + n + 1;
  if (a[n] != '\0') return NULL;
  if (*i + 1 < argc) return argv[++*i];
  *missing = true;
  return NULL;
}

/* exact | sampled:N[:midpoint|left|edges] */
static bool parse_centroid(const char *s, fz_options *o) {
  o->centroid = FZ_CENTROID_EXACT;
  o->samples = 0;
  o->rule = FZ_SAMPLE_MIDPOINT;
  if (strcmp(s, "exact") == 0) return true;
  if (strncmp(s, "sampled:", 8) != 0) return false;
  char *end;
  long n = strtol(s + 8, &end, 10);
  if (end == s + 8 || n < 1 || n > 100000000L) return false;
  o->centroid = FZ_CENTROID_SAMPLED;
  o->samples = (unsigned)n;
  if (*end == '\0') return true;
  if (*end != ':') return false;
  end++;
  if (strcmp(end, "midpoint") == 0) o->rule = FZ_SAMPLE_MIDPOINT;
  else if (strcmp(end, "left") == 0) o->rule = FZ_SAMPLE_LEFT;
  else if (strcmp(end, "edges") == 0) o->rule = FZ_SAMPLE_EDGES;
  else return false;
  return true;
}

/* Which input each FLD column feeds (-1: an output column, ignored);
 * reports unknown and duplicate columns and inputs with no column. */
static bool map_columns(const fz_model *m, const Fld *fld, int *col_input, int *input_col) {
  bool ok = true;
  for (unsigned k = 0; k < m->ninputs; k++) input_col[k] = -1;
  for (int j = 0; j < fld->ncols; j++) {
    col_input[j] = -1;
    const char *name = fld->cols[j];
    bool found = false;
    for (unsigned k = 0; k < m->ninputs && !found; k++)
      if (strcmp(m->vars[m->inputs[k]].name, name) == 0) {
        found = true;
        if (input_col[k] >= 0) {
          fclc_diag_error(fld->col_loc[j], "duplicate column for input '%s'", name);
          fclc_diag_note(fld->col_loc[input_col[k]], "first given here");
          ok = false;
        } else {
          input_col[k] = j;
          col_input[j] = (int)k;
        }
      }
    for (unsigned k = 0; k < m->noutputs && !found; k++)
      if (strcmp(m->vars[m->outputs[k]].name, name) == 0) found = true;
    if (!found) {
      fclc_diag_error(fld->col_loc[j], "unknown column '%s': not a variable of '%s'", name,
                 m->name);
      ok = false;
    }
  }
  for (unsigned k = 0; k < m->ninputs; k++)
    if (input_col[k] < 0) {
      Loc l = {fld->header_line, 1, fld->header_line, 1};
      fclc_diag_error(l, "missing column for input '%s'", m->vars[m->inputs[k]].name);
      ok = false;
    }
  return ok;
}

/* Values with `digits` significant digits (9: FLD's %.9g).  With more than
 * 9, an input is printed with the fewest digits that read back as the same
 * double, so 0.1 stays 0.1 and not 0.10000000000000001. */
static void put_row(FILE *out, const double *v, unsigned n, int digits, bool shortest,
                    bool *first) {
  char buf[40];
  for (unsigned k = 0; k < n; k++) {
    if (digits == 9 || v[k] != v[k] || v[k] - v[k] != 0.0) fclc_fld_format_number(buf, v[k]);
    else {
      /* the fewest digits that read back, without an exponent where %g
       * can do without one (10, not 1e+01) */
      int p = shortest ? 1 : digits;
      double av = fabs(v[k]);
      bool plain = av >= 1e-4 && av < 1e15;
      do snprintf(buf, sizeof buf, "%.*g", p, v[k]);
      while (p++ < digits && (strtod(buf, NULL) != v[k] || (plain && strchr(buf, 'e'))));
    }
    if (!*first) fputc(' ', out);
    fputs(buf, out);
    *first = false;
  }
}

static void put_name(FILE *out, const char *a, const char *b, bool *first) {
  fprintf(out, "%s%s%s%s", *first ? "" : " ", a, b ? "." : "", b ? b : "");
  *first = false;
}

int fclc_cmd_eval(int argc, char **argv) {
  const char *model_path = NULL, *data_path = NULL, *block = NULL;
  fz_options opt = {FZ_CENTROID_EXACT, 0, FZ_SAMPLE_MIDPOINT, 0.0};
  bool min_given = false, memberships = false;
  int digits = 9;
  for (int i = 1; i < argc; i++) {
    int r = fclc_opt_model(argc, argv, &i, &block);
    if (r < 0) return 1;
    if (r > 0) continue;
    const char *a = argv[i], *v;
    bool missing = false;
    char *end;
    if ((v = opt_value(argc, argv, &i, "--centroid", &missing)) || missing) {
      if (!v || !parse_centroid(v, &opt)) {
        fclc_diag_fatal("--centroid takes exact or sampled:N[:midpoint|left|edges], not '%s'",
                   v ? v : "");
        return 1;
      }
    } else if ((v = opt_value(argc, argv, &i, "--min-degree", &missing)) || missing) {
      opt.min_degree = v ? strtod(v, &end) : -1.0;
      if (!v || *end || !(opt.min_degree >= 0.0 && opt.min_degree <= 1.0)) {
        fclc_diag_fatal("--min-degree takes a number in [0, 1], not '%s'", v ? v : "");
        return 1;
      }
      min_given = true;
    } else if ((v = opt_value(argc, argv, &i, "--digits", &missing)) || missing) {
      long d = v ? strtol(v, &end, 10) : 0;
      if (!v || *end || d < 1 || d > 17) {
        fclc_diag_fatal("--digits takes a number from 1 to 17, not '%s'", v ? v : "");
        return 1;
      }
      digits = (int)d;
    } else if (strcmp(a, "--memberships") == 0) {
      memberships = true;
    } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      help();
      return 0;
    } else if (a[0] == '-' && a[1] != '\0') {
      char *text = NULL;
      size_t n = 0;
      FILE *m = open_memstream(&text, &n);
      if (m) {
        usage(m); /* the options it names, for the hint */
        fclose(m);
      }
      fclc_diag_fatal("unknown option '%s' for eval%s", a, text ? fclc_did_you_mean(text, a) : "");
      free(text);
      usage(stderr);
      return 1;
    } else if (!model_path) {
      model_path = a;
    } else if (!data_path) {
      data_path = a;
    } else {
      fclc_diag_fatal("eval takes one model and at most one input file ('%s' is one too many)", a);
      return 1;
    }
  }
  if (!model_path) {
    usage(stderr);
    return 1;
  }
  if (!data_path) data_path = "-";
  /* fuzzylite's algorithm comes with fuzzylite's firing threshold */
  if (!min_given && opt.centroid == FZ_CENTROID_SAMPLED && opt.rule == FZ_SAMPLE_MIDPOINT)
    opt.min_degree = 1e-6;

  const fz_model *m = fclc_load(model_path, block);
  if (!m) return 1;
  Arena *arena = fclc_arena_new();
  Fld fld;
  int status = 1;
  int *col_input = NULL, *input_col = NULL;
  if (!fclc_fld_read(arena, data_path, &fld)) goto done;
  col_input = fclc_arena_alloc(arena, sizeof *col_input * (size_t)(fld.ncols ? fld.ncols : 1));
  input_col = fclc_arena_alloc(arena, sizeof *input_col * (size_t)(m->ninputs ? m->ninputs : 1));
  if (!map_columns(m, &fld, col_input, input_col)) goto done;

  size_t wsn = fz_workspace_size(m);
  void *ws = fclc_arena_alloc(arena, wsn);
  double *in = fclc_arena_alloc(arena, sizeof *in * (size_t)(m->ninputs + 1));
  double *out = fclc_arena_alloc(arena, sizeof *out * (size_t)(m->noutputs + 1));
  for (unsigned k = 0; k < m->noutputs; k++) out[k] = (double)NAN; /* NC before any row */

  /* one membership column per term of every input */
  unsigned nmu = 0;
  for (unsigned k = 0; k < m->ninputs; k++) nmu += m->vars[m->inputs[k]].nterms;
  double *mu = fclc_arena_alloc(arena, sizeof *mu * (size_t)(nmu + 1));

  FILE *o = stdout;
  bool first = true;
  for (unsigned k = 0; k < m->ninputs; k++) put_name(o, m->vars[m->inputs[k]].name, NULL, &first);
  for (unsigned k = 0; k < m->noutputs; k++) put_name(o, m->vars[m->outputs[k]].name, NULL, &first);
  if (memberships) {
    for (unsigned k = 0; k < m->ninputs; k++) {
      const fz_var *var = &m->vars[m->inputs[k]];
      for (unsigned t = 0; t < var->nterms; t++)
        put_name(o, var->name, m->terms[var->first_term + t].name, &first);
    }
  }
  fputc('\n', o);
  for (size_t r = 0; r < fld.nrows; r++) {
    const double *row = fld.v + r * (size_t)fld.ncols;
    for (unsigned k = 0; k < m->ninputs; k++) in[k] = row[input_col[k]];
    first = true;
    put_row(o, in, m->ninputs, digits, true, &first);
    if (fz_eval(m, &opt, in, out, ws, wsn) != 0) {
      fclc_diag_fatal("internal error: evaluator workspace too small");
      goto done;
    }
    put_row(o, out, m->noutputs, digits, false, &first);
    if (memberships) {
      unsigned j = 0;
      for (unsigned k = 0; k < m->ninputs; k++) {
        const fz_var *var = &m->vars[m->inputs[k]];
        for (unsigned t = 0; t < var->nterms; t++)
          mu[j++] = fz_membership(m, var->first_term + t, in[k], in);
      }
      put_row(o, mu, nmu, digits, false, &first);
    }
    fputc('\n', o);
  }
  if (fflush(o) != 0 || ferror(o)) {
    fclc_diag_fatal("error writing the results to stdout");
    goto done;
  }
  status = 0;
done:
  fclc_arena_free(arena);
  fclc_release();
  return status;
}
