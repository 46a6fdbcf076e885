/* summary.c: `evsim summary`, the fleet summary of JSON lines.
 *
 * It reads what evsim run --json-lines, evsim batch (run or gap), evsim gap
 * --per-trip and the GNU parallel recipe of the README write, so a fleet
 * is summed up the same way whichever engine ran it, and a resumed or
 * merged output needs no special case.  The lines are parsed with jansson
 * (Debian's libjansson: a small, well-kept JSON library that reports the
 * line and column of a syntax error), not by matching our own layout, so
 * lines from any writer that keeps the schema are read.
 *
 *   run records   totals over the trips (fleet.c's fleet_sum: the one
 *                 function that evsim run's table of an fcd file uses too)
 *   gap records   per trip: the current error before and after and the
 *                 effects selected; per effect: in how many trips it was
 *                 selected, and the distribution (min, quartiles, max) of
 *                 each of its parameters over those trips
 *   error lines   counted, and listed with their message
 */
#include "evsim.h"
#include "gap.h"
#include "jsonl.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

static const char summary_help[] =
    "usage: evsim summary [--json] [--quiet] FILE.jsonl...\n"
    "The fleet summary of JSON lines from evsim run --json-lines, evsim batch, evsim gap\n"
    "--per-trip or GNU parallel ('-' reads stdin): for simulation records, the trips,\n"
    "vehicle-hours, km and battery energy (with by_regen: under fuzzy, full and none);\n"
    "for gap records, each trip's diagnosis on a line and, per effect, how often it was\n"
    "selected and the distribution of its parameters; failed trips with their error;\n"
    "the trips evsim lint's checks flag (the run records' \"lint\"), per check.\n"
    "The pretty JSON of evsim run --json (an object, or an array of trips) is read\n"
    "too.  A line that is not a record, or a record without a figure the summary adds\n"
    "up, is a FILE:LINE:COL error (exit 1); the other records still count.\n"
    "  --json             the summary as one JSON object\n"
    "  --quiet            no per-trip lines (gap) and no error list, totals only\n";

enum { MAX_PARAMS = 4 };
typedef struct {
  char *name;
  size_t fitted, selected;
  int np;
  char *pname[MAX_PARAMS];
  double *v[MAX_PARAMS]; /* the selected trips' values                */
  size_t nv[MAX_PARAMS], cap[MAX_PARAMS];
} effect_stat;

typedef struct {
  fleet_sum run;
  char regen[16];        /* the strategy of the run records, or "mixed" */
  size_t gap_trips, errors, lines;
  double rmse0, rmse1;   /* sums over the gap trips                     */
  size_t nrmse;
  effect_stat *eff;
  int neff;
  /* the run records that lint flags, and per check how many */
  size_t lint_trips;
  char *lint_name[32];
  size_t lint_n[32];
  int nlint;
  bool json, quiet;
} summary;

static double num(const jl_value *o, const char *key) { return jl_num(jl_get(o, key)); }

static effect_stat *effect_of(summary *s, const char *name) {
  for (int k = 0; k < s->neff; k++)
    if (strcmp(s->eff[k].name, name) == 0)
      return &s->eff[k];
  s->eff = xrealloc(s->eff, ((size_t)s->neff + 1) * sizeof *s->eff);
  memset(&s->eff[s->neff], 0, sizeof *s->eff);
  s->eff[s->neff].name = xstrdup(name);
  return &s->eff[s->neff++];
}

static void add_param(effect_stat *e, const char *p, double x) {
  int k = 0;
  while (k < e->np && strcmp(e->pname[k], p) != 0)
    k++;
  if (k == e->np) {
    if (e->np == MAX_PARAMS)
      return;
    e->pname[e->np++] = xstrdup(p);
  }
  if (e->nv[k] == e->cap[k]) {
    e->cap[k] = e->cap[k] ? 2 * e->cap[k] : 16;
    e->v[k] = xrealloc(e->v[k], e->cap[k] * sizeof *e->v[k]);
  }
  e->v[k][e->nv[k]++] = x;
}

/* A run record's figures the summary adds up: a line without one of
 * them (cut, edited, of another program) is an error, not a NaN. */
static const char *const run_needs[] = {"samples", "duration_s", "distance_km",
                                        "battery_supplied_kwh", "battery_recovered_kwh",
                                        "battery_total_kwh"};

static bool run_record(summary *s, const jl_value *j, const char *where, long lineno) {
  const jl_value *by = jl_get(j, "by_regen");
  const char *regen = jl_str(jl_get(j, "regen"));
  fleet_by b;
  static const char *const rk[3] = {"fuzzy", "full", "none"};
  bool have_by = jl_is_object(by);
  for (size_t i = 0; i < sizeof run_needs / sizeof run_needs[0]; i++) {
    double x = num(j, run_needs[i]);
    bool any_sign = strcmp(run_needs[i], "battery_total_kwh") == 0; /* a downhill trip's < 0 */
    if (!isfinite(x) || (x < 0 && !any_sign)) {
      diag_error(where, lineno, "a run record without a number%s for '%s'",
                 any_sign ? "" : " >= 0", run_needs[i]);
      return false;
    }
  }
  if (num(j, "samples") > 1e15) {
    diag_error(where, lineno, "a run record with %g samples", num(j, "samples"));
    return false;
  }
  for (int k = 0; have_by && k < 3; k++) {
    const jl_value *o = jl_get(by, rk[k]);
    b.r[k][0] = num(o, "battery_supplied_kwh"), b.r[k][1] = num(o, "battery_recovered_kwh");
    b.r[k][2] = num(o, "battery_total_kwh"), b.r[k][3] = num(o, "soc_final_pct");
  }
  if (regen && !s->regen[0])
    snprintf(s->regen, sizeof s->regen, "%s", regen);
  else if (regen && strcmp(regen, s->regen) != 0)
    snprintf(s->regen, sizeof s->regen, "mixed");
  const jl_value *lint = jl_get(j, "lint");
  s->lint_trips += jl_len(lint) > 0;
  for (size_t i = 0; i < jl_len(lint); i++) {
    const char *c = jl_str(jl_at(lint, i));
    int k = 0;
    if (!c)
      continue;
    while (k < s->nlint && strcmp(s->lint_name[k], c) != 0)
      k++;
    if (k == s->nlint) {
      if (s->nlint == 32)
        continue;
      s->lint_name[s->nlint++] = xstrdup(c);
    }
    s->lint_n[k]++;
  }
  fleet_sum_add(&s->run, (size_t)num(j, "samples"), num(j, "duration_s"), num(j, "distance_km"),
                num(j, "battery_supplied_kwh"), num(j, "battery_recovered_kwh"),
                num(j, "battery_total_kwh"), have_by ? &b : NULL);
  return true;
}

static void param_of(void *ctx, const char *key, const jl_value *v) {
  if (isfinite(jl_num(v)))
    add_param(ctx, key, jl_num(v));
}

static void gap_record(summary *s, const jl_value *j, const jl_value *effects) {
  const char *path = jl_str(jl_get(jl_at(jl_get(j, "trips"), 0), "trip"));
  double r0 = num(jl_get(j, "baseline"), "rmse_current_a");
  double r1 = num(jl_get(j, "final"), "rmse_current_a");
  s->gap_trips++;
  if (isfinite(r0) && isfinite(r1))
    s->rmse0 += r0, s->rmse1 += r1, s->nrmse++;
  if (!s->quiet && !s->json && isfinite(r0) && isfinite(r1))
    printf("%-40s current rmse %7.3f -> %7.3f A  selected:", path ? path : "?", r0, r1);
  else if (!s->quiet && !s->json)
    printf("%-40s current rmse       - ->       - A  selected:", path ? path : "?");
  for (size_t i = 0; i < jl_len(effects); i++) {
    const jl_value *e = jl_at(effects, i);
    const char *name = jl_str(jl_get(e, "name"));
    effect_stat *st;
    if (!name)
      continue;
    st = effect_of(s, name);
    st->fitted += jl_is_true(jl_get(e, "applicable"));
    if (jl_is_true(jl_get(e, "selected"))) {
      st->selected++;
      jl_each(jl_get(e, "params"), param_of, st);
      if (!s->quiet && !s->json)
        printf(" %s", name);
    }
  }
  if (!s->quiet && !s->json)
    putchar('\n');
}

/* One record: a trip's simulation, its diagnosis or its error line. */
static bool take_record(summary *s, const jl_value *j, const char *where, long lineno) {
  const jl_value *effects = jl_get(j, "effects");
  if (!jl_is_object(j)) {
    diag_error_at(where, lineno, 1, "not a JSON object: another value");
    return false;
  }
  s->lines++;
  if (jl_get(j, "error")) {
    const char *vid = jl_str(jl_get(j, "vehicle_id"));
    s->errors++;
    if (!s->quiet && !s->json)
      printf("failed   %s%s%s: %s\n", jl_str(jl_get(j, "trip")) ? jl_str(jl_get(j, "trip")) : "?",
             vid ? "#" : "", vid ? vid : "", jl_str(jl_get(j, "error")));
  } else if (jl_is_array(effects)) {
    gap_record(s, j, effects);
  } else if (jl_get(j, "battery_total_kwh")) {
    return run_record(s, j, where, lineno);
  } else {
    diag_error(where, lineno, "neither a trip's simulation (evsim run) nor its diagnosis "
               "(evsim gap) nor an error line");
    return false;
  }
  return true;
}

/* The largest JSON value spread over several lines (run --json's pretty
 * output of many trips is one array): beyond it, an error. */
enum { VALUE_MAX = 1 << 28 };

/* A line that is only '{' or '[': the start of a pretty-printed value.
 * (A JSON line cut short starts '{"' and stays one line's error.) */
static bool opens_value(const char *line) {
  const char *p = line + strspn(line, " \t");
  return (*p == '{' || *p == '[') && strspn(p + 1, " \t\r\n") == strlen(p + 1);
}

/* JSON lines, one record a line; a value spread over several lines (run
 * --json, pretty-printed) is read whole, and an array's objects are
 * records each. */
static bool read_lines(summary *s, const char *path) {
  bool in = strcmp(path, "-") == 0, ok = true;
  FILE *fp = in ? stdin : fopen(path, "r");
  const char *where = in ? "<stdin>" : path;
  char *line = NULL, *acc = NULL; /* acc: the lines of a value so far */
  size_t cap = 0, alen = 0, acap = 0;
  ssize_t n;
  long lineno = 0, start = 0;
  jl_error err;
  if (!fp) {
    diag_error(path, 0, "cannot open: %s", strerror(errno));
    return false;
  }
  while ((n = getline(&line, &cap, fp)) > 0) {
    jl_value *j;
    lineno++;
    if (!alen && strspn(line, " \t\r\n") == (size_t)n)
      continue;
    if (alen) {
      if (alen + (size_t)n + 1 > acap) {
        acap = 2 * (alen + (size_t)n + 1);
        acc = xrealloc(acc, acap);
      }
      memcpy(acc + alen, line, (size_t)n);
      alen += (size_t)n;
      j = jl_parse(acc, alen, &err);
    } else {
      start = lineno;
      j = jl_parse(line, (size_t)n, &err);
      if (!j && err.incomplete && opens_value(line)) {
        acap = 2 * (size_t)n + 1;
        acc = xrealloc(acc, acap);
        memcpy(acc, line, (size_t)n);
        alen = (size_t)n;
        continue;
      }
    }
    if (!j && err.incomplete && alen && alen < VALUE_MAX)
      continue; /* the value goes on */
    if (!j) {
      /* jansson counts the end of the last line's newline as a line of its own */
      long at = start + err.line - 1 > lineno ? lineno : start + err.line - 1;
      diag_error_at(where, at, at == start + err.line - 1 ? err.col : 0,
                    "not a JSON object: %s%s", err.text,
                    alen >= VALUE_MAX ? " (a value over 256 MB)" : "");
      ok = false;
    } else if (jl_is_array(j)) {
      for (size_t i = 0; i < jl_len(j); i++)
        ok = take_record(s, jl_at(j, i), where, start) && ok;
    } else {
      ok = take_record(s, j, where, start) && ok;
    }
    jl_free(j);
    alen = 0;
  }
  if (alen) {
    diag_error_at(where, start, 1, "the JSON value begun here does not end (%s)", err.text);
    ok = false;
  }
  free(line);
  free(acc);
  if (!in)
    fclose(fp);
  return ok;
}

static void effects_text(summary *s) {
  if (s->nrmse)
    printf("gap      %zu trips; mean current rmse %.3f A before, %.3f A after\n", s->gap_trips,
           s->rmse0 / (double)s->nrmse, s->rmse1 / (double)s->nrmse);
  else
    printf("gap      %zu trips; no current rmse in their records\n", s->gap_trips);
  printf("  %-22s %9s %8s   %-24s %10s %10s %10s %10s %10s\n", "effect", "selected", "of fit",
         "parameter (selected)", "min", "p25", "median", "p75", "max");
  for (int k = 0; k < s->neff; k++) {
    effect_stat *e = &s->eff[k];
    printf("  %-22s %4zu %3.0f%% %8zu", e->name, e->selected,
           s->gap_trips ? 100.0 * (double)e->selected / (double)s->gap_trips : 0.0, e->fitted);
    if (!e->np)
      putchar('\n');
    for (int p = 0; p < e->np; p++) {
      if (p)
        printf("  %-22s %9s %8s", "", "", "");
      printf("   %-24s", e->pname[p]);
      static const double q[5] = {0, 0.25, 0.5, 0.75, 1};
      for (int i = 0; i < 5; i++)
        printf(" %10.4g", gap_quantile(e->v[p], e->nv[p], q[i]));
      putchar('\n');
    }
  }
}

static void effects_json(json_writer *w, summary *s) {
  static const double q[5] = {0, 0.25, 0.5, 0.75, 1};
  static const char *const qn[5] = {"min", "p25", "median", "p75", "max"};
  json_object(w, "gap", JSON_BLOCK);
  json_count(w, "trips", s->gap_trips);
  json_number(w, "rmse_current_a_before_mean", s->nrmse ? s->rmse0 / (double)s->nrmse : NAN_D);
  json_number(w, "rmse_current_a_after_mean", s->nrmse ? s->rmse1 / (double)s->nrmse : NAN_D);
  json_array(w, "effects", JSON_BLOCK);
  for (int k = 0; k < s->neff; k++) {
    effect_stat *e = &s->eff[k];
    json_object(w, NULL, JSON_INLINE);
    json_string(w, "name", e->name);
    json_count(w, "selected", e->selected);
    json_count(w, "fitted", e->fitted);
    json_object(w, "params", JSON_INLINE);
    for (int p = 0; p < e->np; p++) {
      json_object(w, e->pname[p], JSON_INLINE);
      json_count(w, "n", e->nv[p]);
      for (int i = 0; i < 5; i++)
        json_number(w, qn[i], gap_quantile(e->v[p], e->nv[p], q[i]));
      json_end(w);
    }
    json_end(w);
    json_end(w);
  }
  json_end(w);
  json_end(w);
}

int cmd_summary(int argc, char **argv) {
  summary s;
  int nfiles = 0;
  bool ok = true;
  memset(&s, 0, sizeof s);
  for (int i = 1; i < argc; i++) {
    if (is_help(argv[i])) {
      fputs(summary_help, stdout);
      return 0;
    } else if (strcmp(argv[i], "--json") == 0) {
      s.json = true;
    } else if (strcmp(argv[i], "--quiet") == 0) {
      s.quiet = true;
    } else if (argv[i][0] == '-' && argv[i][1]) {
      return unknown_option_text("summary", summary_help, 0, argv[i]);
    } else {
      nfiles++;
    }
  }
  if (!nfiles)
    return usage_error("summary", "no JSON lines given ('-' reads stdin)");
  for (int i = 1; i < argc; i++)
    if (argv[i][0] != '-' || !argv[i][1])
      ok &= read_lines(&s, argv[i]);
  if (s.json) {
    json_writer w;
    json_begin(&w, stdout);
    json_object(&w, NULL, JSON_BLOCK);
    json_count(&w, "lines", s.lines);
    json_count(&w, "failed", s.errors);
    if (s.run.trips) {
      json_string(&w, "regen", s.regen);
      fleet_sum_json(&w, "run", &s.run);
      json_object(&w, "lint", JSON_BLOCK);
      json_count(&w, "flagged_trips", s.lint_trips);
      for (int k = 0; k < s.nlint; k++)
        json_count(&w, s.lint_name[k], s.lint_n[k]);
      json_end(&w);
    }
    if (s.gap_trips)
      effects_json(&w, &s);
    json_end(&w);
  } else {
    s.run.failed = s.gap_trips ? 0 : s.errors;
    if (s.run.trips || (!s.gap_trips && s.errors)) {
      fleet_sum_text(stdout, &s.run, s.regen[0] ? s.regen : "-");
      if (s.run.trips) {
        printf("lint     %zu of %zu trips flagged", s.lint_trips, s.run.trips);
        for (int k = 0; k < s.nlint; k++)
          printf("%s %s %zu", k ? "," : ":", s.lint_name[k], s.lint_n[k]);
        putchar('\n');
      }
    }
    if (s.gap_trips) {
      if (s.errors)
        printf("failed   %zu trips\n", s.errors);
      effects_text(&s);
    }
  }
  for (int k = 0; k < s.neff; k++) {
    free(s.eff[k].name);
    for (int p = 0; p < s.eff[k].np; p++)
      free(s.eff[k].pname[p]), free(s.eff[k].v[p]);
  }
  free(s.eff);
  for (int k = 0; k < s.nlint; k++)
    free(s.lint_name[k]);
  if (fflush(stdout) != 0 || ferror(stdout)) {
    diag_error(NULL, 0, "error writing standard output");
    return 1;
  }
  return ok ? 0 : 1;
}
