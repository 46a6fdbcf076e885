/* plot.c: `fclc plot`, a model's response drawn by gnuplot.
 *
 *   fclc plot MODEL --x VAR [--y VAR] [--fix VAR=VALUE,...] [--output NAME]
 *             [--diff OTHER.fcl] [--heatmap] [--points N] -o FILE.svg|png|gp
 *   fclc plot MODEL --terms VAR [--diff OTHER.fcl] -o FILE.svg|png|gp
 *
 * With --x alone the outputs are curves over one input; with --y too, one
 * output is a surface (or, --heatmap, a map seen from above) over two; the
 * other inputs are held at --fix values or the middles of their ranges, and
 * the title says which.  --terms draws a variable's membership functions:
 * point lists exactly as their polylines, smooth shapes sampled.  --diff
 * plots OTHER - MODEL (curves: both models and their difference).
 *
 * Each axis is sampled at N evenly spaced points plus every breakpoint of
 * the axis variable's terms (in both models), so the kinks of a piecewise-
 * linear model are drawn where they are, not cut off between samples.  The
 * evaluator is the exact reference (runtime/fz_eval.c).
 *
 * gnuplot runs as a child process without a shell (posix_spawnp, argv
 * "gnuplot -d": no init files): the script, data inline as datablocks, goes
 * down a pipe to its stdin, and its stdout is the temporary output file,
 * renamed into place when gnuplot succeeded (grid.c), so no path is ever
 * quoted into a command and a failed run leaves nothing.  FCLC_GNUPLOT names
 * another program.  `-o FILE.gp` writes the script instead, to edit and run
 * with `gnuplot FILE.gp > FILE.svg`.
 */
#define _POSIX_C_SOURCE 200809L /* open_memstream, posix_spawn */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fclc.h"
#include "fz_eval.h"

extern char **environ;

enum { TERM_SVG, TERM_PNG, TERM_GP };

typedef struct {
  Arena *a;
  const fz_model *m, *b;     /* the model, and --diff's other one (or NULL)   */
  const char *path, *bpath;
  unsigned b_of_a[256];      /* b's input position of each of m's inputs      */
  int x, y;                  /* input positions in m (y < 0: curves)         */
  int out;                   /* output position in m (< 0: every output)     */
  int bout[256];             /* b's position of each of m's outputs          */
  double *fix;               /* the value of every input of m                */
  int terms;                 /* --terms: a var index in m, else -1           */
  unsigned points;
  bool heatmap;
  int kind;                  /* TERM_*                                       */
  void *ws, *bws;
  size_t wsn, bwsn;
  double *in, *bin, *out_a, *out_b;
} Plot;

static const char usage_text[] =
  "usage: fclc plot MODEL.fcl --x VAR [--y VAR] [--fix VAR=VALUE,...] [--output NAME]\n"
  "                 [--diff OTHER.fcl] [--heatmap] [--points N] [--block NAME] [--dialect D] -o FILE\n"
  "       fclc plot MODEL.fcl --terms VAR [--diff OTHER.fcl] [--points N] -o FILE\n";

static void help(void) {
  fputs(usage_text, stdout);
  fputs("\nDraws a model with gnuplot (SVG, PNG) or writes the gnuplot script (.gp).\n"
        "  --x VAR          input along the horizontal axis: curves of the outputs\n"
        "  --y VAR          second input: a surface of one output over --x and --y\n"
        "  --heatmap        with --y: a map seen from above instead of a 3-D surface\n"
        "  --fix V=X,...    values of the other inputs (default: the middle of each\n"
        "                   range, named in the title); may be given several times\n"
        "  --output NAME    the output to draw (default: every output for curves,\n"
        "                   the first for a surface)\n"
        "  --terms VAR      draw the membership functions of VAR (input or output)\n"
        "  --diff OTHER.fcl draw OTHER minus MODEL (curves: both and the difference;\n"
        "                   --terms: OTHER's terms dashed); same input names\n"
        "  --points N       evenly spaced samples per axis, besides every breakpoint\n"
        "                   of the axis variable's terms (default 201 for curves,\n"
        "                   61 for surfaces)\n"
        "  -o FILE          FILE.svg or FILE.png (gnuplot), or FILE.gp (the script)\n"
        "  --block NAME     the FUNCTION_BLOCK to draw (both files)\n"
        "  --dialect D      read the model files as that tool does: iec (default),\n"
        "                   jfuzzylogic or fuzzylite\n"
        "Runs gnuplot (or $FCLC_GNUPLOT) without a shell; FILE appears only when it\n"
        "is complete.  Exit 0 on success, 1 on any error.\n",
        stdout);
}

/* ---------------------------------------------------------------- gnuplot text */

/* A single-quoted gnuplot string: '' stands for ', and nothing in it is
 * substituted; control bytes and non-ASCII become '?' so the SVG stays valid. */
static void put_str(FILE *f, const char *s) {
  fputc('\'', f);
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '\'') fputs("''", f);
    else fputc(c < 32 || c > 126 ? '?' : c, f);
  }
  fputc('\'', f);
}

static void put_num(FILE *f, double v) {
  if (v != v) fputs("NaN", f);
  else fprintf(f, "%.9g", v);
}

static const char *base(const char *path) {
  const char *s = strrchr(path, '/');
  return s ? s + 1 : path;
}

static void preamble(const Plot *p, FILE *f, const char *title) {
  fprintf(f, "# fclc plot of %s%s%s\n", base(p->path), p->b ? " and " : "", p->b ? base(p->bpath) : "");
  if (p->kind == TERM_GP) fputs("# run: gnuplot THIS.gp > THIS.svg\n", f);
  if (p->kind == TERM_PNG) fputs("set terminal pngcairo size 900,650 noenhanced font 'sans,10'\n", f);
  else fputs("set terminal svg size 900,650 dynamic noenhanced font 'sans,12' background rgb 'white'\n", f);
  fputs("set title ", f);
  put_str(f, title);
  fputs("\nset grid\n", f);
}

/* ---------------------------------------------------------------- sampling */

/* N even samples over [lo, hi] and the breakpoints of the input's terms in
 * both models, sorted. */
static double *axis(Plot *p, unsigned k, double lo, double hi, size_t *n) {
  DVec v = {0};
  unsigned np = p->points < 2 ? 2 : p->points;
  for (unsigned i = 0; i < np; i++) VEC_PUSH(p->a, &v, lo + (hi - lo) * i / (np - 1));
  v.v[np - 1] = hi;
  grid_breaks(p->a, p->m, p->m->inputs[k], lo, hi, &v);
  if (p->b) grid_breaks(p->a, p->b, p->b->inputs[p->b_of_a[k]], lo, hi, &v);
  grid_sort_unique(v.v, &v.n);
  *n = v.n;
  return v.v;
}

/* The plotted span of input k: its range, widened to the other model's. */
static bool span(const Plot *p, unsigned k, double *lo, double *hi) {
  const fz_var *v = &p->m->vars[p->m->inputs[k]];
  *lo = v->min;
  *hi = v->max;
  if (p->b) {
    const fz_var *w = &p->b->vars[p->b->inputs[p->b_of_a[k]]];
    if (w->min < *lo) *lo = w->min;
    if (w->max > *hi) *hi = w->max;
  }
  if (!isfinite(*lo) || !isfinite(*hi) || !(*hi > *lo)) {
    fclc_diag_fatal("input '%s' has no finite range to plot over", v->name);
    return false;
  }
  return true;
}

/* Both models at p->in; fills out_a (and out_b). */
static bool eval_at(Plot *p) {
  for (unsigned k = 0; k < p->m->noutputs; k++) p->out_a[k] = (double)NAN;
  if (fz_eval(p->m, NULL, p->in, p->out_a, p->ws, p->wsn) != 0) return false;
  if (!p->b) return true;
  for (unsigned k = 0; k < p->m->ninputs; k++) p->bin[p->b_of_a[k]] = p->in[k];
  for (unsigned k = 0; k < p->b->noutputs; k++) p->out_b[k] = (double)NAN;
  return fz_eval(p->b, NULL, p->bin, p->out_b, p->bws, p->bwsn) == 0;
}

static const char *in_name(const Plot *p, int k) { return p->m->vars[p->m->inputs[k]].name; }
static const char *out_name(const Plot *p, int k) { return p->m->vars[p->m->outputs[k]].name; }

/* ", inclination = 0" for every input not on an axis */
static void held_text(const Plot *p, char *buf, size_t n) {
  size_t k = 0;
  buf[0] = '\0';
  for (unsigned i = 0; i < p->m->ninputs && k + 40 < n; i++)
    if ((int)i != p->x && (int)i != p->y)
      k += (size_t)snprintf(buf + k, n - k, "%s%s = %.6g", k ? ", " : "", in_name(p, (int)i), p->fix[i]);
}

/* ---------------------------------------------------------------- the plots */

static bool curves(Plot *p, FILE *f) {
  double lo, hi;
  size_t n;
  if (!span(p, (unsigned)p->x, &lo, &hi)) return false;
  double *xs = axis(p, (unsigned)p->x, lo, hi, &n);
  char held[512], title[1024];
  held_text(p, held, sizeof held);
  snprintf(title, sizeof title, "%s%s%s over %s%s%s", base(p->path), p->b ? " vs " : "", p->b ? base(p->bpath) : "",
           in_name(p, p->x), held[0] ? ", " : "", held);
  preamble(p, f, title);
  fputs("set xlabel ", f);
  put_str(f, in_name(p, p->x));
  fprintf(f, "\nset xrange [%.17g:%.17g]\nset key outside right top\n", lo, hi);
  if (p->out >= 0 || p->m->noutputs == 1) {
    fputs("set ylabel ", f);
    put_str(f, out_name(p, p->out >= 0 ? p->out : 0));
    fputc('\n', f);
  }
  if (p->b) fputs("set y2label 'difference (second - first)'\nset y2tics\nset ytics nomirror\n", f);
  unsigned o0 = p->out < 0 ? 0 : (unsigned)p->out, o1 = p->out < 0 ? p->m->noutputs : (unsigned)p->out + 1;
  fputs("$data << EOD\n", f);
  for (size_t i = 0; i < n; i++) {
    memcpy(p->in, p->fix, sizeof *p->in * p->m->ninputs);
    p->in[p->x] = xs[i];
    if (!eval_at(p)) return false;
    put_num(f, xs[i]);
    for (unsigned o = o0; o < o1; o++) {
      fputc(' ', f);
      put_num(f, p->out_a[o]);
      if (!p->b) continue;
      double vb = p->out_b[p->bout[o]];
      fputc(' ', f);
      put_num(f, vb);
      fputc(' ', f);
      put_num(f, vb - p->out_a[o]);
    }
    fputc('\n', f);
  }
  fputs("EOD\nplot ", f);
  unsigned col = 2;
  for (unsigned o = o0; o < o1; o++) {
    char t[300];
    fprintf(f, "%s$data using 1:%u with lines lw 2 title ", o > o0 ? ", \\\n     " : "", col++);
    snprintf(t, sizeof t, "%s%s", out_name(p, (int)o), p->b ? " (first)" : "");
    put_str(f, t);
    if (!p->b) continue;
    fprintf(f, ", \\\n     $data using 1:%u with lines lw 2 dt 2 title ", col++);
    snprintf(t, sizeof t, "%s (second)", out_name(p, (int)o));
    put_str(f, t);
    fprintf(f, ", \\\n     $data using 1:%u axes x1y2 with lines lw 1 title ", col++);
    snprintf(t, sizeof t, "%s difference", out_name(p, (int)o));
    put_str(f, t);
  }
  fputc('\n', f);
  return true;
}

static bool surface(Plot *p, FILE *f) {
  double xlo, xhi, ylo, yhi;
  size_t nx, ny;
  if (!span(p, (unsigned)p->x, &xlo, &xhi) || !span(p, (unsigned)p->y, &ylo, &yhi)) return false;
  double *xs = axis(p, (unsigned)p->x, xlo, xhi, &nx), *ys = axis(p, (unsigned)p->y, ylo, yhi, &ny);
  char held[512], title[1024], z[300];
  held_text(p, held, sizeof held);
  snprintf(z, sizeof z, "%s%s", out_name(p, p->out), p->b ? " (second - first)" : "");
  snprintf(title, sizeof title, "%s%s%s: %s over %s and %s%s%s", base(p->path), p->b ? " vs " : "",
           p->b ? base(p->bpath) : "", z, in_name(p, p->x), in_name(p, p->y), held[0] ? ", " : "", held);
  preamble(p, f, title);
  fputs("set xlabel ", f);
  put_str(f, in_name(p, p->x));
  fputs("\nset ylabel ", f);
  put_str(f, in_name(p, p->y));
  fputs("\nset cblabel ", f);
  put_str(f, z);
  fprintf(f, "\nset xrange [%.17g:%.17g]\nset yrange [%.17g:%.17g]\nset key at screen 0.02, 0.97 left top\n", xlo, xhi, ylo, yhi);
  if (p->heatmap) fputs("set view map\nset pm3d map\n", f);
  else {
    fputs("set zlabel ", f);
    put_str(f, z);
    fputs(" rotate parallel\nset pm3d depthorder\nset view 60, 30\n", f);
  }
  fputs("$data << EOD\n", f);
  for (size_t i = 0; i < nx; i++) {
    for (size_t j = 0; j < ny; j++) {
      memcpy(p->in, p->fix, sizeof *p->in * p->m->ninputs);
      p->in[p->x] = xs[i];
      p->in[p->y] = ys[j];
      if (!eval_at(p)) return false;
      double v = p->b ? p->out_b[p->bout[p->out]] - p->out_a[p->out] : p->out_a[p->out];
      put_num(f, xs[i]);
      fputc(' ', f);
      put_num(f, ys[j]);
      fputc(' ', f);
      put_num(f, v);
      fputc('\n', f);
    }
    fputc('\n', f);
  }
  fputs("EOD\nsplot $data using 1:2:3 with pm3d title ", f);
  put_str(f, z);
  fputc('\n', f);
  return true;
}

/* One term as a polyline: exact for point lists and spikes, else sampled. */
static bool term_data(Plot *p, const fz_model *m, unsigned t, double lo, double hi, FILE *f) {
  const fz_term *tm = &m->terms[t];
  const double *q = &m->params[tm->first_param];
  bool varp = false;
  for (unsigned i = 0; m->param_var && i < tm->nparams; i++) varp |= m->param_var[tm->first_param + i] >= 0;
  if (tm->shape == FZ_SHAPE_LINEAR) {
    fclc_diag_fatal("--terms: '%s' is a Linear (Sugeno) term, a function of the inputs, not a membership function",
               tm->name);
    return false;
  }
  if (tm->shape == FZ_SHAPE_POINTS && !varp) {
    unsigned np = tm->nparams / 2u;
    if (lo < q[0]) fprintf(f, "%.17g %.17g\n", lo, q[1]);
    for (unsigned i = 0; i < np; i++) fprintf(f, "%.17g %.17g\n", q[2 * i], q[2 * i + 1]);
    if (hi > q[2 * (np - 1)]) fprintf(f, "%.17g %.17g\n", hi, q[2 * np - 1]);
  } else if ((tm->shape == FZ_SHAPE_SINGLETON || tm->shape == FZ_SHAPE_CONSTANT || tm->shape == FZ_SHAPE_SINGLETONS) &&
             !varp) {
    unsigned ns = tm->shape == FZ_SHAPE_SINGLETONS ? tm->nparams / 2u : 1u;
    for (unsigned i = 0; i < ns; i++) {
      double x = tm->shape == FZ_SHAPE_SINGLETONS ? q[2 * i] : q[0];
      double y = tm->shape == FZ_SHAPE_SINGLETONS ? q[2 * i + 1] : 1.0;
      fprintf(f, "%s%.17g 0\n%.17g %.17g\n", i ? "\n" : "", x, x, y);
    }
  } else {
    DVec v = {0};
    unsigned np = p->points < 2 ? 2 : p->points;
    for (unsigned i = 0; i < np; i++) VEC_PUSH(p->a, &v, lo + (hi - lo) * i / (np - 1));
    grid_breaks(p->a, m, tm->var, lo, hi, &v);
    grid_sort_unique(v.v, &v.n);
    /* parameters that name inputs take the held values */
    double *in = m == p->m ? p->fix : p->bin;
    if (m != p->m)
      for (unsigned k = 0; k < p->m->ninputs; k++) in[p->b_of_a[k]] = p->fix[k];
    for (size_t i = 0; i < v.n; i++) {
      fprintf(f, "%.17g ", v.v[i]);
      put_num(f, fz_membership(m, t, v.v[i], in));
      fputc('\n', f);
    }
  }
  return true;
}

/* twelve colours a reader can tell apart (Paul Tol's muted and bright sets) */
static const char *const colours[] = {"#332288", "#88ccee", "#44aa99", "#117733", "#999933", "#ddcc77",
                                      "#cc6677", "#882255", "#aa4499", "#ee6677", "#4477aa", "#000000"};

static bool terms(Plot *p, FILE *f) {
  const fz_var *v = &p->m->vars[p->terms];
  const fz_var *w = NULL;
  if (p->b) {
    int bv = grid_find_var(p->b, v->name, -1);
    if (bv < 0) {
      fclc_diag_fatal("'%s' has no variable '%s'", p->bpath, v->name);
      return false;
    }
    w = &p->b->vars[bv];
  }
  double lo = v->min, hi = v->max;
  if (w && w->min < lo) lo = w->min;
  if (w && w->max > hi) hi = w->max;
  if (!isfinite(lo) || !isfinite(hi) || !(hi > lo)) {
    fclc_diag_fatal("variable '%s' has no finite range to plot over", v->name);
    return false;
  }
  char title[600];
  snprintf(title, sizeof title, "%s%s%s: the terms of %s", base(p->path), p->b ? " (solid) vs " : "",
           p->b ? base(p->bpath) : "", v->name);
  preamble(p, f, title);
  fputs("set xlabel ", f);
  put_str(f, v->name);
  fprintf(f, "\nset ylabel 'membership'\nset xrange [%.17g:%.17g]\nset yrange [0:1.05]\nset key outside right top\n",
          lo, hi);
  for (int side = 0; side < (w ? 2 : 1); side++) {
    const fz_model *m = side ? p->b : p->m;
    const fz_var *x = side ? w : v;
    for (unsigned t = 0; t < x->nterms; t++) {
      fprintf(f, "$%c%u << EOD\n", side ? 'b' : 'a', t);
      if (!term_data(p, m, x->first_term + t, lo, hi, f)) return false;
      fputs("EOD\n", f);
    }
  }
  fputs("plot ", f);
  for (int side = 0; side < (w ? 2 : 1); side++) {
    const fz_model *m = side ? p->b : p->m;
    const fz_var *x = side ? w : v;
    for (unsigned t = 0; t < x->nterms; t++) {
      char name[300];
      snprintf(name, sizeof name, "%s%s", m->terms[x->first_term + t].name, side ? " (second)" : "");
      fprintf(f, "%s$%c%u using 1:2 with lines lw 2 lc rgb '%s'%s title ", side || t ? ", \\\n     " : "",
              side ? 'b' : 'a', t, colours[t % (sizeof colours / sizeof *colours)], side ? " dt 2" : "");
      put_str(f, name);
    }
  }
  fputc('\n', f);
  return true;
}

/* ---------------------------------------------------------------- gnuplot */

/* Runs gnuplot with the script on its stdin and its stdout on fd. */
static bool run_gnuplot(const char *script, size_t len, int fd) {
  const char *prog = getenv("FCLC_GNUPLOT");
  if (!prog || !*prog) prog = "gnuplot";
  FILE *err = tmpfile();
  int pfd[2];
  if (!err || pipe(pfd) != 0) {
    fclc_diag_fatal("cannot run %s: %s", prog, strerror(errno));
    if (err) fclose(err);
    return false;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, pfd[0], 0);
  posix_spawn_file_actions_adddup2(&fa, fd, 1);
  posix_spawn_file_actions_adddup2(&fa, fileno(err), 2);
  posix_spawn_file_actions_addclose(&fa, pfd[1]);
  char *argv[] = {(char *)prog, (char *)"-d", NULL};
  pid_t pid;
  int rc = posix_spawnp(&pid, prog, &fa, NULL, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  close(pfd[0]);
  if (rc != 0) {
    fclc_diag_fatal("cannot run %s: %s%s", prog, strerror(rc), rc == ENOENT ? " (install gnuplot-nox)" : "");
    close(pfd[1]);
    fclose(err);
    return false;
  }
  /* a gnuplot that dies early must not take fclc with it */
  struct sigaction ign = {0}, old;
  ign.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ign, &old);
  bool wrote = true;
  for (size_t off = 0; off < len;) {
    ssize_t k = write(pfd[1], script + off, len - off);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      wrote = false;
      break;
    }
    off += (size_t)k;
  }
  close(pfd[1]);
  sigaction(SIGPIPE, &old, NULL);
  int st;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) {
      st = -1;
      break;
    }
  bool ok = wrote && st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == 0;
  if (!ok) {
    if (st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == 127)
      fclc_diag_fatal("cannot run %s (install gnuplot-nox)", prog);
    else if (st != -1 && WIFSIGNALED(st))
      fclc_diag_fatal("%s was killed by signal %d", prog, WTERMSIG(st));
    else
      fclc_diag_fatal("%s failed (exit status %d)%s", prog, st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : -1,
                 wrote ? "" : " before it read the whole script");
    char line[512];
    rewind(err);
    for (int n = 0; n < 20 && fgets(line, sizeof line, err); n++) fprintf(stderr, "  %s: %s", prog, line);
  }
  fclose(err);
  return ok;
}

/* ---------------------------------------------------------------- options */

static int input_pos(const fz_model *m, const char *name, const char *opt) {
  int v = grid_find_var(m, name, FZ_VAR_INPUT);
  if (v < 0) {
    fclc_diag_fatal("%s: '%s' is not an input of '%s'", opt, name, m->name);
    return -1;
  }
  return v; /* inputs come first among vars */
}

/* --fix a=1,b=2 (a list, or several options) */
static bool parse_fix(Plot *p, const char *s, bool *given) {
  while (*s) {
    const char *eq = strchr(s, '='), *end = strchr(s, ',');
    if (!end) end = s + strlen(s);
    if (!eq || eq > end) {
      fclc_diag_fatal("--fix takes VAR=VALUE[,VAR=VALUE...], not '%.*s'", (int)(end - s), s);
      return false;
    }
    char name[256];
    snprintf(name, sizeof name, "%.*s", (int)(eq - s), s);
    int k = input_pos(p->m, name, "--fix");
    if (k < 0) return false;
    char num[64], *e;
    snprintf(num, sizeof num, "%.*s", (int)(end - eq - 1), eq + 1);
    double v = strtod(num, &e);
    if (!num[0] || *e || !isfinite(v)) {
      fclc_diag_fatal("--fix %s: '%s' is not a finite number", name, num);
      return false;
    }
    const fz_var *x = &p->m->vars[p->m->inputs[k]];
    if (x->has_range && (v < x->min || v > x->max)) {
      fclc_diag_fatal("--fix %s=%s is outside the range of '%s' [%g, %g]", name, num, name, x->min, x->max);
      return false;
    }
    if (given[k]) {
      fclc_diag_fatal("--fix gives '%s' twice", name);
      return false;
    }
    given[k] = true;
    p->fix[k] = v;
    s = *end ? end + 1 : end;
  }
  return true;
}

static int plot_main(int argc, char **argv, Plot *p) {
  const char *path = NULL, *bpath = NULL, *block = NULL, *out = NULL, *xs = NULL, *ys = NULL, *tv = NULL,
             *outname = NULL, *v;
  const char *fixes[64];
  unsigned nfix = 0;
  long points = 0;
  for (int i = 1; i < argc; i++) {
    int r = fclc_opt_model(argc, argv, &i, &block);
    if (r < 0) return 1;
    if (r) continue;
    bool missing = false;
    const char *a = argv[i];
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      help();
      return 0;
    } else if ((v = grid_opt(argc, argv, &i, "-o", &missing))) {
      out = v;
    } else if ((v = grid_opt(argc, argv, &i, "--x", &missing))) {
      xs = v;
    } else if ((v = grid_opt(argc, argv, &i, "--y", &missing))) {
      ys = v;
    } else if ((v = grid_opt(argc, argv, &i, "--terms", &missing))) {
      tv = v;
    } else if ((v = grid_opt(argc, argv, &i, "--output", &missing))) {
      outname = v;
    } else if ((v = grid_opt(argc, argv, &i, "--diff", &missing))) {
      bpath = v;
    } else if ((v = grid_opt(argc, argv, &i, "--fix", &missing))) {
      if (nfix == sizeof fixes / sizeof *fixes) {
        fclc_diag_fatal("too many --fix options");
        return 1;
      }
      fixes[nfix++] = v;
    } else if ((v = grid_opt(argc, argv, &i, "--points", &missing))) {
      char *e;
      points = strtol(v, &e, 10);
      if (*e || points < 2 || points > 5000) {
        fclc_diag_fatal("--points takes a number from 2 to 5000, not '%s'", v);
        return 1;
      }
    } else if (strcmp(a, "--heatmap") == 0) {
      p->heatmap = true;
    } else if (missing) {
      return 1;
    } else if (a[0] == '-' && a[1]) {
      fclc_diag_fatal("unknown option '%s' for plot%s", a, fclc_did_you_mean(usage_text, a));
      fputs(usage_text, stderr);
      return 1;
    } else if (!path) {
      path = a;
    } else {
      fclc_diag_fatal("plot takes one model ('%s' is one too many; --diff OTHER compares two)", a);
      return 1;
    }
    if (missing) return 1;
  }
  if (!path || !out || (!xs && !tv)) {
    fclc_diag_fatal(!path ? "no model file" : !out ? "no output file (-o FILE.svg)" : "nothing to draw (--x VAR or --terms VAR)");
    fputs(usage_text, stderr);
    return 1;
  }
  if (tv && (xs || ys || p->heatmap || outname || nfix)) {
    fclc_diag_fatal("--terms draws membership functions; it does not take --x, --y, --heatmap, --output or --fix");
    return 1;
  }
  if (p->heatmap && !ys) {
    fclc_diag_fatal("--heatmap needs --y (a map of one output over two inputs)");
    return 1;
  }
  size_t ol = strlen(out);
  if (ol > 4 && strcmp(out + ol - 4, ".svg") == 0) p->kind = TERM_SVG;
  else if (ol > 4 && strcmp(out + ol - 4, ".png") == 0) p->kind = TERM_PNG;
  else if (ol > 3 && strcmp(out + ol - 3, ".gp") == 0) p->kind = TERM_GP;
  else {
    fclc_diag_fatal("-o '%s': the file name must end in .svg, .png or .gp", out);
    return 1;
  }
  p->points = points ? (unsigned)points : ys ? 61u : 201u;

  fclc_diag_reset(DIAG_ERRORS_ONLY);
  p->path = path;
  p->m = fclc_load(path, block);
  if (!p->m) return 1;
  const fz_model *m = p->m;
  if (m->ninputs > 256 || m->noutputs > 256) {
    fclc_diag_fatal("'%s' has more inputs or outputs than plot handles (256)", path);
    return 1;
  }
  if (bpath) {
    p->bpath = bpath;
    p->b = fclc_load(bpath, block);
    if (!p->b) return 1;
    const char *why;
    if (!grid_same_inputs(m, p->b, p->b_of_a, &why)) {
      fclc_diag_fatal("--diff: '%s' and '%s' do not have the same inputs (%s)", path, bpath, why);
      return 1;
    }
  }
  p->x = p->y = p->out = p->terms = -1;
  if (tv && (p->terms = grid_find_var(m, tv, -1)) < 0) {
    fclc_diag_fatal("--terms: '%s' is not a variable of '%s'", tv, m->name);
    return 1;
  }
  if (xs && (p->x = input_pos(m, xs, "--x")) < 0) return 1;
  if (ys && (p->y = input_pos(m, ys, "--y")) < 0) return 1;
  if (ys && p->x == p->y) {
    fclc_diag_fatal("--x and --y name the same input '%s'", xs);
    return 1;
  }
  if (outname) {
    int o = grid_find_var(m, outname, FZ_VAR_OUTPUT);
    if (o < 0) {
      fclc_diag_fatal("--output: '%s' is not an output of '%s'", outname, m->name);
      return 1;
    }
    for (unsigned k = 0; k < m->noutputs; k++)
      if (m->outputs[k] == o) p->out = (int)k;
  }
  if (xs && m->noutputs == 0) {
    fclc_diag_fatal("'%s' has no output to plot", path);
    return 1;
  }
  if (ys && p->out < 0) {
    p->out = 0;
    if (m->noutputs > 1)
      fprintf(stderr, "fclc: note: drawing output '%s' (of %u; --output NAME for another)\n", out_name(p, 0),
              (unsigned)m->noutputs);
  }
  for (unsigned k = 0; p->b && k < m->noutputs; k++) {
    p->bout[k] = -1;
    for (unsigned j = 0; j < p->b->noutputs; j++)
      if (strcmp(p->b->vars[p->b->outputs[j]].name, out_name(p, (int)k)) == 0) p->bout[k] = (int)j;
    if (xs && p->bout[k] < 0 && (p->out < 0 || p->out == (int)k)) {
      fclc_diag_fatal("--diff: '%s' has no output '%s'", bpath, out_name(p, (int)k));
      return 1;
    }
  }

  /* the held inputs: --fix, else the middle of the range (said on stderr
   * and in the title) */
  p->fix = fclc_arena_alloc(p->a, sizeof *p->fix * (m->ninputs + 1u));
  bool *given = fclc_arena_alloc(p->a, m->ninputs + 1u);
  for (unsigned i = 0; i < nfix; i++)
    if (!parse_fix(p, fixes[i], given)) return 1;
  for (unsigned k = 0; k < m->ninputs; k++) {
    if ((int)k == p->x || (int)k == p->y) {
      if (given[k]) {
        fclc_diag_fatal("--fix gives '%s', which is on an axis", in_name(p, (int)k));
        return 1;
      }
      continue;
    }
    if (given[k]) continue;
    const fz_var *x = &m->vars[m->inputs[k]];
    p->fix[k] = isfinite(x->min) && isfinite(x->max) ? (x->min + x->max) / 2 : 0;
    if (!tv)
      fprintf(stderr, "fclc: note: '%s' is held at %.6g (the middle of its range; --fix %s=VALUE to choose)\n",
              x->name, p->fix[k], x->name);
  }
  p->wsn = fz_workspace_size(m);
  p->ws = fclc_arena_alloc(p->a, p->wsn);
  p->in = fclc_arena_alloc(p->a, sizeof *p->in * (m->ninputs + 1u));
  p->out_a = fclc_arena_alloc(p->a, sizeof *p->out_a * (m->noutputs + 1u));
  if (p->b) {
    p->bwsn = fz_workspace_size(p->b);
    p->bws = fclc_arena_alloc(p->a, p->bwsn);
    p->bin = fclc_arena_alloc(p->a, sizeof *p->bin * (p->b->ninputs + 1u));
    p->out_b = fclc_arena_alloc(p->a, sizeof *p->out_b * (p->b->noutputs + 1u));
  }

  char *script = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&script, &len);
  if (!f) {
    fclc_diag_fatal("out of memory");
    return 1;
  }
  bool ok = tv ? terms(p, f) : ys ? surface(p, f) : curves(p, f);
  if (fclose(f) != 0) ok = false;
  if (!ok) {
    free(script);
    return 1;
  }
  OutFile of;
  if (!outfile_open(&of, out)) {
    free(script);
    return 1;
  }
  if (p->kind == TERM_GP) {
    fwrite(script, 1, len, of.f);
  } else {
    fflush(of.f);
    ok = run_gnuplot(script, len, fileno(of.f));
    struct stat sb;
    if (ok && (fstat(fileno(of.f), &sb) != 0 || sb.st_size == 0)) {
      fclc_diag_fatal("gnuplot wrote nothing");
      ok = false;
    }
  }
  free(script);
  return outfile_close(&of, ok) && ok ? 0 : 1;
}

int cmd_plot(int argc, char **argv) {
  Plot p;
  memset(&p, 0, sizeof p);
  p.a = fclc_arena_new();
  int rc = plot_main(argc, argv, &p);
  fclc_arena_free(p.a);
  fclc_release();
  return rc;
}
