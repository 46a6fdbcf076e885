/* gap.c: `evsim gap`, the sim-to-real gap of one model on real logs: the
 * command line, the trips, progress, and the order of the stages (see
 * gap.h):
 *  1. every trip is simulated with the model as configured (sim.c's
 *     preparation and the runtime's kernel, as `evsim run` does); the
 *     cross-validation units and folds are dealt; the time offset between
 *     the speed and current channels is estimated and removed when it
 *     matters (gap_data.c);
 *  2. where: the residual split by regime and bins, the worst segments
 *     (gap_where.c);
 *  3. which and how far: every effect fitted, cross-validated and
 *     selected by held-out BIC, then the accessory statement
 *     (gap_lin.c, gap_which.c);
 * then the text report, the JSON and the HTML report (gap_out.c,
 * gap_report.c).
 */
#include "gap.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static void usage(FILE *fp)
{
  fputs("usage: evsim gap --vehicle V.ini [trip options] TRIPS... [--train TRIPS...]\n"
        "                 [--effects NAME,...] [--force NAME,...] [--json OUT.json]\n"
        "                 [--report DIR] [--write-vehicle OUT.ini] [--folds K] [--fold-seed N]\n"
        "                 [--json-lines] [--per-trip]\n"
        "                 [--fit-voltage] [--no-torque] [--bic-min X] [--progress] [--quiet]\n"
        "Where the simulation departs from logs that measured the battery current, which\n"
        "unmodelled effect causes it, and how far the held-out error shrinks once it is in\n"
        "the model (README: evsim gap).  Effects are chosen by k-fold cross-validation: the\n"
        "units (whole trips, or for one trip its 60 s blocks) are dealt to K folds, each\n"
        "fold is fitted on the others and scored on its own, and the deal is repeated.\n"
        "  --train TRIPS...   trips (after the option) used for fitting only: one fixed\n"
        "                     split, the trips before them held out\n"
        "  --folds K          folds (2 to 20; default 5, or every trip when there are\n"
        "                     fewer; one trip with fewer than ten blocks: 2)\n"
        "  --fold-seed N      another deal of the units to the folds (default 1)\n"
        "  --effects LIST     fit only these effects (comma-separated; default all)\n"
        "  --force LIST       fit these effects jointly and select them whatever the BIC\n"
        "                     says: a calibration of effects the model is known to lack\n"
        "  --bic-min X        the held-out BIC drop an effect needs to be selected\n"
        "                     (default 6, \"strong\")\n"
        "  --fit-voltage      score the terminal voltage too (at the measured SOC)\n"
        "  --no-torque        ignore a logged motor torque (by default it separates the\n"
        "                     drive side from the battery side: the torque is scored, and\n"
        "                     the battery power is simulated from the logged drive)\n"
        "  --json OUT.json    every figure as JSON (the schema is the README's)\n"
        "  --json-lines       the same JSON on one line on stdout, no text report; a\n"
        "                     failure is a line {\"trip\", \"error\"} (for GNU parallel)\n"
        "  --per-trip         each trip analysed on its own, one JSON line each (a fleet:\n"
        "                     evsim batch --command gap, evsim summary; README: Fleets)\n"
        "  --report DIR       a self-contained HTML page with SVG plots (needs gnuplot):\n"
        "                     the tables, and each trip's current, SOC and residual over\n"
        "                     the whole trip, before and after the selected effects\n"
        "  --progress         progress on stderr (the default when stderr is a terminal):\n"
        "                     the trip being read, the effect being fitted, the time left\n"
        "  --write-vehicle OUT.ini  the vehicle with the selected effects turned into its\n"
        "                     keys (README: Vehicles), commented with this command, the\n"
        "                     trips and the fitted values: `evsim run --vehicle OUT.ini` on\n"
        "                     the same trips gives gap's final figures\n"
        "  --quiet            no text report on stdout (errors, warnings and notes stay)\n"
        "effects (NAME=V[:V2] in synth, NAME in --effects and --force):\n", fp);
  gap_effect_names(fp, "  ");
  fputs("trip options:\n", fp);
  trip_setup_help(fp, TS_ALL);
}

/* NAME,NAME,...: sets set[e] for each; false (and an error) on an
 * unknown name or one named twice.  A NULL list sets nothing. */
static bool effect_list(const char *list, const char *opt, bool *set)
{
  if (!list) return true;
  char *buf = xstrdup(list), *next;
  bool ok = true;
  for (char *tok = buf; tok; tok = next) {
    next = strchr(tok, ',');
    if (next) *next++ = 0;
    int e = gap_effect_lookup(tok);
    if (e < 0) {
      diag_error(NULL, 0, "%s: unknown effect '%s'%s", opt, tok, gap_effect_hint(tok));
      ok = false;
    } else if (set[e]) {
      diag_error(NULL, 0, "%s: effect '%s' is named twice", opt, tok);
      ok = false;
    } else {
      set[e] = true;
    }
  }
  free(buf);
  return ok;
}

int cmd_gap(int argc, char **argv) { return gap_command(argc, argv, stdout, false); }

int gap_command(int argc, char **argv, FILE *lines, bool check_only)
{
  gap_options o;
  memset(&o, 0, sizeof o);
  trip_setup_init(&o.s);
  o.bic_min = 6;
  o.fold_seed = 1;
  o.reps = GAP_REPS_DEFAULT;
  o.progress = isatty(2);
  bool in_train = false;
  const char **paths = xcalloc((size_t)argc + 1, sizeof *paths);
  bool *train = xcalloc((size_t)argc + 1, sizeof *train);
  size_t np = 0;
  int rc = 2;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    bool more = i + 1 < argc;
    int r = trip_setup_arg(&o.s, TS_ALL, argc, argv, &i);
    if (r < 0) goto out;
    if (r > 0) continue;
    if (is_help(a)) {
      usage(stdout);
      rc = 0;
      goto out;
    } else if (strcmp(a, "--json") == 0 && more) o.json = argv[++i];
    else if (strcmp(a, "--report") == 0 && more) o.report = argv[++i];
    else if (strcmp(a, "--write-vehicle") == 0 && more) o.write_vehicle = argv[++i];
    else if (strcmp(a, "--effects") == 0 && more) o.effects = argv[++i];
    else if (strcmp(a, "--force") == 0 && more) o.force = argv[++i];
    else if (strcmp(a, "--quiet") == 0) o.quiet = true;
    else if (strcmp(a, "--json-lines") == 0) o.lines = lines, o.quiet = true;
    else if (strcmp(a, "--per-trip") == 0) o.per_trip = true, o.lines = lines, o.quiet = true;
    else if (strcmp(a, "--fit-voltage") == 0) o.fit_voltage = true;
    else if (strcmp(a, "--no-torque") == 0) o.no_torque = true;
    else if (strcmp(a, "--progress") == 0) o.progress = true;
    else if (strcmp(a, "--folds") == 0 && more) {
      double k;
      if (!parse_double(argv[++i], &k) || k != floor(k) || k < 2 || k > GAP_FOLDS_MAX) {
        rc = usage_error("gap", "--folds needs a whole number from 2 to %d", GAP_FOLDS_MAX);
        goto out;
      }
      o.folds = (int)k;
    } else if (strcmp(a, "--fold-seed") == 0 && more) {
      double k;
      if (!parse_double(argv[++i], &k) || k != floor(k) || k < 0 || k > 4294967295.0) {
        rc = usage_error("gap", "--fold-seed needs a whole number from 0 to 4294967295");
        goto out;
      }
      o.fold_seed = (uint64_t)k;
    }
    else if (strcmp(a, "--bic-min") == 0 && more) {
      if (!parse_double(argv[++i], &o.bic_min) || o.bic_min < 0 || o.bic_min > 1e6) {
        rc = usage_error("gap", "--bic-min needs a number from 0 to 1e6");
        goto out;
      }
    }
    else if (strcmp(a, "--train") == 0) in_train = true;
    else if (a[0] == '-' && a[1]) {
      rc = unknown_option("gap", usage, a);
      goto out;
    } else {
      train[np] = in_train;
      paths[np++] = a;
    }
  }
  if (!trip_setup_done(&o.s, true)) goto out;
  if (o.per_trip && (in_train || o.report || o.json)) {
    rc = usage_error("gap", "--per-trip goes without --train, --report and --json");
    goto out;
  }
  if (check_only) { rc = 0; goto out; }   /* evsim batch --command gap */
  if (np == 0) {
    rc = usage_error("gap", "gap needs --vehicle and at least one trip");
    goto out;
  }
  {
    /* the command line, for --write-vehicle's header */
    size_t len = 16;
    for (int i = 1; i < argc; i++) len += strlen(argv[i]) + 3;
    char *cmd = xmalloc(len);
    strcpy(cmd, "evsim gap");
    for (int i = 1; i < argc; i++) {
      bool q = strpbrk(argv[i], " \t'\"$;&|*?()<>") != NULL;
      strcat(cmd, q ? " '" : " ");
      strcat(cmd, argv[i]);
      if (q) strcat(cmd, "'");
    }
    o.cmd = cmd;
    diag_mark();
    rc = o.per_trip ? fleet_gap_per_trip(&o, paths, np) : gap_run(&o, paths, train, np);
    if (rc == 1 && o.lines && !o.per_trip)   /* one line in, one line out */
      fleet_error_line(o.lines, np == 1 ? paths[0] : NULL, NULL, diag_first_error());
    free(cmd);
  }
out:
  free(paths);
  free(train);
  return rc;
}

/* ------------------------------------------------------------ progress */

static double now_s(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A line on stderr: what is being done and, once the work done says, the
 * time left.  While the trips are read, that is the reading's, from the
 * bytes read so far; then the effects' fits', their work counted in
 * sample-passes of the simulation (g->nsim_samples, against the expected
 * g->work_total) at the rate measured since they started (the short
 * stages between, the time lag and where, get no estimate).  On a
 * terminal the line is rewritten in place. */
void gap_progress(gap_ctx *g, const char *fmt, ...)
{
  if (!g->progress) return;
  char msg[160], left[48] = "";
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  double t = now_s(), el = t - g->t_start, done = g->nsim_samples - g->done0;
  if (g->t_work == 0 && g->bytes_done > 0 && g->bytes_total > g->bytes_done) {
    double rest = el * (g->bytes_total - g->bytes_done) / g->bytes_done;
    snprintf(left, sizeof left, ", about %.0f s left to read", ceil(rest));
  } else if (g->t_work > 0 && g->work_total > 0 && done > 0) {
    double rest = (t - g->t_work) * (g->work_total - done) / done;
    if (rest < 0) rest = 0;
    snprintf(left, sizeof left, ", about %.0f s left", ceil(rest));
  }
  bool tty = isatty(2);
  fprintf(stderr, tty ? "\r\033[Kgap: %s (%.1f s%s)" : "gap: %s (%.1f s%s)\n", msg, el, left);
  fflush(stderr);
  if (tty) diag_line_open();
}

void gap_progress_mark(gap_ctx *g)
{
  g->t_work = now_s();
  g->done0 = g->nsim_samples;
}

/* The end of the progress line on a terminal. */
static void progress_end(gap_ctx *g)
{
  if (g->progress && isatty(2)) fputs("\r\033[K", stderr);
}

/* The stages, in order, once the trips are loaded. */
static int gap_analyse(gap_ctx *g, const gap_options *o)
{
  gap_aug_neutral(&g->m->veh.v, &g->base);
  g->bic_min = o->bic_min;
  g->has_soc = false;
  size_t nsamp = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    g->use[GAP_CI] |= !tr->cond;
    g->use[GAP_CP] |= tr->cond;
    g->use[GAP_CV] |= tr->vm != NULL && g->fit_voltage;
    g->use[GAP_CS] |= tr->sm != NULL;
    g->use[GAP_CT] |= tr->tm != NULL;
    g->has_soc |= tr->sm != NULL;
    nsamp += tr->n;
    if (tr->s.amb)
      for (size_t i = 0; i < tr->n; i++) g->amb_below_set += tr->s.amb[i] < g->m->veh.v.acc_set_point_c;
  }
  /* about 55 passes of every sample in the effects' fits: the rounds'
   * linearizations and refits, the energies (41 to 98, median 54, on the
   * shared i3 logs from one trip to nineteen and on make bench-gap); the
   * estimate of the time left follows it */
  g->work_total = 55.0 * (double)nsamp;
  gap_cache_drive(g);
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    gap_predict(g, tr, &g->base, &tr->base);
    for (size_t i = 0; i < tr->n; i++)
      if (-tr->pm[i] > g->regen_pmax) g->regen_pmax = -tr->pm[i];
  }
  gap_make_folds(g);
  if (o->folds > g->nfold && g->ntrain == 0)
    diag_note(NULL, 0, "--folds %d: there are only %zu %s, so %d folds", o->folds, g->nunit,
              g->ntr == 1 ? "blocks of 60 s" : "trips", g->nfold);
  /* every fold needs current to train on and to hold out */
  unsigned char *mask = xmalloc(g->nunit ? g->nunit : 1);
  size_t *nu = xcalloc(g->nunit ? g->nunit : 1, sizeof *nu);
  for (size_t t = 0; t < g->ntr; t++)
    for (size_t i = 0; i < g->tr[t].n; i++)
      nu[gap_unit_of(&g->tr[t], i)] += g->tr[t].im[i] == g->tr[t].im[i];
  bool few = false;
  for (int f = 0; f < g->nfold; f++) {
    size_t nf[2] = { 0, 0 };
    gap_fold_mask(g, 0, f, mask);
    for (size_t u = 0; u < g->nunit; u++) nf[mask[u] == 1] += nu[u];
    if (nf[0] < 10 || nf[1] < 10) {
      diag_error(g->ntr == 1 ? g->tr[0].path : NULL, 0,
                 "too little data to hold any out (%zu training, %zu held-out samples with "
                 "current in fold %d): give at least two minutes of log, or several trips",
                 nf[0], nf[1], f + 1);
      few = true;
      break;
    }
  }
  free(mask);
  free(nu);
  if (few) return 1;
  gap_classify(g);
  /* 1. alignment (uses the raw channels; leaves the chosen shift applied) */
  gap_progress(g, "the time lag between speed and current");
  gap_time_lag(g);
  for (size_t t = 0; t < g->ntr; t++) gap_base_outputs(g, &g->tr[t], &g->tr[t].cur);
  gap_measure_tau(g);
  gap_noise_weights(g);
  /* 2. where */
  gap_progress(g, "where the residual is");
  gap_summary_of(g, &g->base, false, &g->sum0);
  gap_where(g);
  gap_worst_segments(g);
  /* 3. which and 4. how far */
  gap_which(g);
  gap_summary_of(g, &g->base, true, &g->sum1);
  progress_end(g);
  if (!o->quiet) gap_write_text(g, stdout);
  /* --report DIR, --json FILE and --write-vehicle FILE are one output set
   * (fclc/fileio.h): the report is drawn in a temporary directory, and all
   * land together once standard output, too, was written */
  fclc_outputs outs = { 0 };
  const char *dir = o->report ? fclc_output_dir(&outs, o->report) : NULL;
  FILE *fp = NULL, *fv = NULL;
  if ((o->report && !dir) || (o->json && !(fp = fclc_output_file(&outs, o->json))) ||
      (o->write_vehicle && !(fv = fclc_output_file(&outs, o->write_vehicle)))) {
    diag_error(NULL, 0, "%s", outs.msg);
    return 1;
  }
  if ((dir && gap_report(g, dir) != 0) ||
      (fv && !gap_write_vehicle(g, fv, o->write_vehicle, o->cmd))) {
    fclc_output_discard(&outs);
    return 1;
  }
  if (fp) gap_write_json(g, fp, false);
  if (o->lines) gap_write_json(g, o->lines, true);
  if (fclc_output_commit(&outs) != 0) {
    diag_error(NULL, 0, "%s", outs.msg);
    return 1;
  }
  return 0;
}

int gap_run(const gap_options *o, const char **paths, const bool *train, size_t np)
{
  sim_model m;
  gap_ctx *g = xcalloc(1, sizeof *g);
  int rc = 1;
  if (!sim_model_open(&m, &o->s)) goto out0;
  g->m = &m;
  g->fit_voltage = o->fit_voltage;
  g->progress = o->progress;
  g->t_start = now_s();
  g->nfold = o->folds;
  g->nrep = o->reps < 1 ? 1 : o->reps > GAP_REPS_MAX ? GAP_REPS_MAX : o->reps;
  g->fold_seed = o->fold_seed;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) g->enabled[e] = o->effects == NULL;
  if (!effect_list(o->effects, "--effects", g->enabled) ||
      !effect_list(o->force, "--force", g->forced))
    goto out1;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) g->enabled[e] |= g->forced[e];
  g->tr = xcalloc(np, sizeof *g->tr);
  bool ok = true;
  double *bytes = xcalloc(np ? np : 1, sizeof *bytes);
  for (size_t t = 0; t < np; t++) {
    struct stat st;
    bytes[t] = stat(paths[t], &st) == 0 ? (double)st.st_size : 0;
    g->bytes_total += bytes[t];
  }
  for (size_t t = 0; t < np; t++) {
    gap_trip *tr = &g->tr[t];
    gap_progress(g, "reading %s (%zu of %zu)", paths[t], t + 1, np);
    g->bytes_done += bytes[t];
    if (!trip_setup_load(&tr->t, paths[t], &o->s, &m.veh)) { ok = false; continue; }
    if (!tr->t.ch[CH_CURRENT] || tr->t.nmissing[CH_CURRENT] == tr->t.n) {
      diag_error(paths[t], 0, "gap needs a measured 'current_a' channel");
      ok = false;
      trip_free(&tr->t);
      continue;
    }
    if (tr->t.n < 10) {
      diag_error(paths[t], 0, "too short for gap: %zu samples", tr->t.n);
      ok = false;
      trip_free(&tr->t);
      continue;
    }
    if (o->no_torque) {   /* --no-torque: as if the log had none */
      free(tr->t.ch[CH_TORQUE]);
      tr->t.ch[CH_TORQUE] = NULL;
    }
    tr->path = paths[t];
    tr->is_train = train[t];
    gap_prepare_trip(&m, tr, o->s.soc0_pct);
    g->ntr = t + 1;
    g->ntrain += train[t];
  }
  free(bytes);
  if (!ok) goto out2;
  if (g->ntrain == np) {
    diag_error(NULL, 0, "gap: every trip is a --train trip; name some to analyse");
    goto out2;
  }
  rc = gap_analyse(g, o);
out2:
  for (size_t t = 0; t < g->ntr; t++)
    if (g->tr[t].n) gap_free_trip(&g->tr[t]);
  free(g->tr);
  free(g->cells);
  free(g->ufold);
  progress_end(g);
out1:
  sim_model_close(&m);
out0:
  free(g);
  return rc;
}
