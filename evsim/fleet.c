/* fleet.c: many trips at once.  SUMO's fcd-output as trips (fcd.h), one
 * JSON line per trip, and the fleet summary.
 *
 * Under --format sumo-fcd an input names trips in an fcd file:
 *   FILE        every vehicle's trip (evsim run; a vehicle that leaves the
 *               output and comes back is two), streamed: each trip is
 *               derived and simulated as the reader hands it over, then
 *               freed, so memory is the vehicles in flight, never the file
 *   FILE#ID     vehicle ID's trip (its first), FILE#ID@K its K-th: one
 *               trip, what every single-trip command takes (trip_read)
 * A trip's channels are the reader's arrays, taken over, not copied:
 * speed, time, SUMO's acceleration where the file has it (then only jerk
 * is differentiated), the grade from 'slope', else the elevation 'z' (the
 * grade derived as for a log), else flat; the reader says which in a note.
 *
 * One JSON line per trip: `evsim run --json-lines` and `evsim batch`
 * write the same line through fleet_lines, so they cannot disagree; it is
 * run --json's record (report_json_members) on one line, with the vehicle's
 * id, type, start and how its trip ended for an fcd trip, and by_regen
 * (the trip under fuzzy, full and none) with --compare-regen.  A trip that
 * fails is a line {"trip", ["vehicle_id",] "error"} with its first error,
 * and the command's exit status is 1: never a silent gap.  A malformed or
 * truncated fcd file still gives a line for every trip completed before the
 * error; the trips in flight at it get error lines (their samples stop at
 * the error), and the file one more.
 */
#include "evsim.h"
#include "fcd.h"
#include "gap.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- every trip of an input ------------------------------------------ */

typedef struct {
  const char *input;
  const trip_setup *s;
  fleet_trip_fn fn;
  void *ctx;
  bool failed, stopped;
} each_ctx;

static bool each_trip(void *ctx, fcd_trip *f) {
  each_ctx *c = ctx;
  trip t;
  const char *err = NULL;
  if (f->end == FCD_END_ERROR) {
    fcd_take_trip(&t, f, c->input, &c->s->trip, false);
    err = diag_last_error(); /* the file's error that cut it short */
  } else {
    diag_mark();
    if (fcd_take_trip(&t, f, c->input, &c->s->trip, true))
      sig_derive(&t, &c->s->sig);
    else
      err = diag_first_error();
  }
  if (err)
    c->failed = true;
  if (!c->fn(c->ctx, c->input, &t, err ? err : NULL)) {
    c->stopped = true;
    return false;
  }
  return true;
}

bool fleet_each(const char *path, const trip_setup *s, const vehicle *veh, fleet_trip_fn fn,
                void *ctx) {
  trip t;
  if (fcd_whole_file(path, &s->trip)) {
    each_ctx c = {path, s, fn, ctx, false, false};
    fcd_options fo = {each_trip, &c, true};
    int e0 = diag_count();
    bool ok = fcd_read(path, &fo, NULL);
    if (!ok && !c.stopped && diag_count() > e0) {
      /* the file itself: its error has a line too, after its trips' */
      memset(&t, 0, sizeof t);
      fn(ctx, path, &t, diag_last_error());
    }
    return ok && !c.failed;
  }
  diag_mark();
  if (trip_setup_load(&t, path, s, veh))
    return fn(ctx, path, &t, NULL), true;
  memset(&t, 0, sizeof t);
  fn(ctx, path, &t, diag_first_error() ? diag_first_error() : "evsim: error: not read");
  return false;
}

/* ---- JSON lines ------------------------------------------------------ */

void fleet_error_line(FILE *fp, const char *input, const trip *t, const char *err) {
  json_writer w;
  json_begin(&w, fp);
  w.compact = true;
  json_object(&w, NULL, JSON_INLINE);
  json_string(&w, "trip", t && t->path ? t->path : input);
  if (t && t->vid) {
    json_string(&w, "vehicle_id", t->vid);
    json_string(&w, "trip_end", t->vend);
    json_number(&w, "time_start_s", t->n ? t->ch[CH_TIME][0] : NAN_D);
  }
  json_string(&w, "error", err);
  json_end(&w);
}

#define KWH(j) ((j) / EV_J_PER_KWH)
static const ev_regen regens[3] = {EV_REGEN_FUZZY, EV_REGEN_FULL, EV_REGEN_NONE};

typedef struct {
  const sim_model *m;
  const trip_setup *s;
  unsigned flags;
  FILE *fp;
  fleet_sum *sum;
  int status;
  double t_sim, t_json, t_last; /* FLEET_PROFILE: CPU seconds       */
  size_t n_trips, n_samples;
} lines_ctx;

/* CPU time of this process (the machine is shared: wall time says little) */
static double cpu_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The trip as evsim run simulates it, and with FLEET_BY_REGEN under each
 * strategy (by[k]: supplied, recovered, total kWh, final SOC). */
static void simulate(const sim_model *m, const trip_setup *s, const trip *t, unsigned flags,
                     run_totals *tot, fleet_by *by) {
  sim_run(m, t, s->soc0_pct, NULL, tot);
  for (int k = 0; (flags & FLEET_BY_REGEN) && k < 3; k++) {
    sim_model mk = *m;
    run_totals r;
    const run_totals *p = &r;
    mk.regen = regens[k];
    if (mk.regen == m->regen)
      p = tot;
    else
      sim_run(&mk, t, s->soc0_pct, NULL, &r);
    by->r[k][0] = KWH(p->st.e_supplied_j), by->r[k][1] = KWH(p->st.e_regenerated_j);
    by->r[k][2] = KWH(p->st.e_battery_j), by->r[k][3] = 100 * p->st.soc;
  }
}

void fleet_run_line(FILE *fp, const sim_model *m, const trip *t, const run_totals *tot,
                    const fleet_by *by) {
  json_writer w;
  json_begin(&w, fp);
  w.compact = true;
  json_object(&w, NULL, JSON_INLINE);
  report_json_members(&w, t, &m->veh, tot, m->beta.name);
  if (by) {
    json_object(&w, "by_regen", JSON_INLINE);
    for (int k = 0; k < 3; k++) {
      json_object(&w, ev_regen_name(regens[k]), JSON_INLINE);
      json_number(&w, "battery_supplied_kwh", by->r[k][0]);
      json_number(&w, "battery_recovered_kwh", by->r[k][1]);
      json_number(&w, "battery_total_kwh", by->r[k][2]);
      json_number(&w, "soc_final_pct", by->r[k][3]);
      json_end(&w);
    }
    json_end(&w);
  }
  json_end(&w);
}

static bool line_of(void *ctx, const char *input, trip *t, const char *err) {
  lines_ctx *c = ctx;
  if (err) {
    fleet_error_line(c->fp, input, t, err);
    c->status = 1;
    if (c->sum)
      c->sum->failed++;
  } else {
    run_totals tot;
    fleet_by by;
    double t0 = (c->flags & FLEET_PROFILE) ? cpu_s() : 0, t1, t2;
    simulate(c->m, c->s, t, c->flags, &tot, &by);
    t1 = (c->flags & FLEET_PROFILE) ? cpu_s() : 0;
    fleet_run_line(c->fp, c->m, t, &tot, (c->flags & FLEET_BY_REGEN) ? &by : NULL);
    t2 = (c->flags & FLEET_PROFILE) ? cpu_s() : 0;
    c->t_sim += t1 - t0, c->t_json += t2 - t1;
    c->n_trips++, c->n_samples += t->n;
    if (c->sum)
      fleet_sum_add(c->sum, t->n, tot.st.time_s, tot.st.distance_m / 1000,
                    KWH(tot.st.e_supplied_j), KWH(tot.st.e_regenerated_j),
                    KWH(tot.st.e_battery_j), (c->flags & FLEET_BY_REGEN) ? &by : NULL);
  }
  trip_free(t);
  return true;
}

int fleet_lines(const sim_model *m, const trip_setup *s, const char *path, unsigned flags,
                FILE *fp, fleet_sum *sum) {
  lines_ctx c = {m, s, flags, fp, sum, 0, 0, 0, 0, 0, 0};
  double t0 = (flags & FLEET_PROFILE) ? cpu_s() : 0;
  if (!fleet_each(path, s, &m->veh, line_of, &c))
    c.status = 1;
  if (flags & FLEET_PROFILE) {
    double all = cpu_s() - t0, rd = all - c.t_sim - c.t_json;
    fprintf(stderr, "evsim: profile: %s: %zu trips, %zu samples in %.3f s CPU: read and derive "
            "%.3f s (%.3g samples/s), simulate %.3f s (%.3g samples/s), JSON %.3f s (%.3g "
            "trips/s)\n", path, c.n_trips, c.n_samples, all, rd, (double)c.n_samples / rd,
            c.t_sim, (double)c.n_samples / c.t_sim, c.t_json, (double)c.n_trips / c.t_json);
  }
  return c.status;
}

/* ---- a table of an fcd file's vehicles (evsim run's text) ------------- */

typedef struct {
  lines_ctx l;
  size_t rows;
} table_ctx;

static bool row_of(void *ctx, const char *input, trip *t, const char *err) {
  table_ctx *c = ctx;
  FILE *fp = c->l.fp;
  if (c->rows++ == 0)
    fprintf(fp, "%-16s %-10s %9s %8s %9s %10s %10s %10s %8s%s %s\n", "vehicle", "type", "start_s",
            "samples", "km", "supplied", "recovered", "total kWh", "Wh/km",
            (c->l.flags & FLEET_BY_REGEN) ? "   rec. fuzzy    full" : "", "end");
  if (err) {
    fprintf(fp, "%-16s %s\n", t->vid ? t->vid : input, err);
    c->l.status = 1;
    c->l.sum->failed++;
  } else {
    run_totals tot;
    fleet_by by;
    double km;
    simulate(c->l.m, c->l.s, t, c->l.flags, &tot, &by);
    km = tot.st.distance_m / 1000;
    fprintf(fp, "%-16s %-10s %9.1f %8zu %9.3f %10.4f %10.4f %10.4f %8.1f", t->vid ? t->vid : "-",
            t->vtype ? t->vtype : "-", t->ch[CH_TIME][0], t->n, km, KWH(tot.st.e_supplied_j),
            KWH(tot.st.e_regenerated_j), KWH(tot.st.e_battery_j),
            km > 0 ? 1000 * KWH(tot.st.e_battery_j) / km : NAN_D);
    if (c->l.flags & FLEET_BY_REGEN)
      fprintf(fp, " %10.4f %7.4f", by.r[0][1], by.r[1][1]);
    fprintf(fp, " %s\n", t->vend ? t->vend : "-");
    fleet_sum_add(c->l.sum, t->n, tot.st.time_s, km, KWH(tot.st.e_supplied_j),
                  KWH(tot.st.e_regenerated_j), KWH(tot.st.e_battery_j),
                  (c->l.flags & FLEET_BY_REGEN) ? &by : NULL);
  }
  trip_free(t);
  return true;
}

int fleet_table(const sim_model *m, const trip_setup *s, const char *path, unsigned flags,
                FILE *fp, fleet_sum *sum) {
  table_ctx c = {{m, s, flags, fp, sum, 0, 0, 0, 0, 0, 0}, 0};
  if (!fleet_each(path, s, &m->veh, row_of, &c))
    c.l.status = 1;
  return c.l.status;
}

/* ---- the fleet summary ----------------------------------------------- */

void fleet_sum_add(fleet_sum *f, size_t samples, double duration_s, double km, double supplied,
                   double recovered, double total, const fleet_by *by) {
  f->trips++;
  f->samples += samples;
  f->hours += duration_s / 3600;
  f->km += km;
  f->kwh[0] += supplied, f->kwh[1] += recovered, f->kwh[2] += total;
  if (by) {
    f->n_by++;
    for (int k = 0; k < 3; k++)
      for (int j = 0; j < 3; j++)
        f->by[k][j] += by->r[k][j];
  }
}

void fleet_sum_text(FILE *fp, const fleet_sum *f, const char *regen) {
  fprintf(fp, "fleet    %zu trips (%zu failed), %zu samples, %.2f vehicle-hours, %.3f km\n",
          f->trips + f->failed, f->failed, f->samples, f->hours, f->km);
  fprintf(fp, "energy   %s: battery supplied %.4f kWh, recovered %.4f kWh, total %.4f kWh",
          regen, f->kwh[0], f->kwh[1], f->kwh[2]);
  if (f->km > 0)
    fprintf(fp, " (%.1f Wh/km)", 1000 * f->kwh[2] / f->km);
  fputc('\n', fp);
  if (!f->n_by)
    return;
  fprintf(fp, "by regen (%zu trips)   supplied  recovered      total kWh   Wh/km\n", f->n_by);
  for (int k = 0; k < 3; k++)
    fprintf(fp, "  %-20s %10.4f %10.4f %14.4f %7.1f\n",
            k == 0 ? "fuzzy (FLmRB)" : k == 1 ? "full (eq 4)" : "none (friction)", f->by[k][0],
            f->by[k][1], f->by[k][2], f->km > 0 ? 1000 * f->by[k][2] / f->km : NAN_D);
  if (f->by[1][1] > 0)
    fprintf(fp, "  the FLmRB recovers %.1f %% of what full regeneration does\n",
            100 * f->by[0][1] / f->by[1][1]);
}

void fleet_sum_json(json_writer *w, const char *key, const fleet_sum *f) {
  static const char *const name[3] = {"battery_supplied_kwh", "battery_recovered_kwh",
                                      "battery_total_kwh"};
  json_object(w, key, JSON_BLOCK);
  json_count(w, "trips", f->trips + f->failed);
  json_count(w, "failed", f->failed);
  json_count(w, "samples", f->samples);
  json_number(w, "vehicle_hours", f->hours);
  json_number(w, "distance_km", f->km);
  for (int j = 0; j < 3; j++)
    json_number(w, name[j], f->kwh[j]);
  if (f->n_by) {
    json_count(w, "by_regen_trips", f->n_by);
    json_object(w, "by_regen", JSON_BLOCK);
    for (int k = 0; k < 3; k++) {
      json_object(w, ev_regen_name(regens[k]), JSON_INLINE);
      for (int j = 0; j < 3; j++)
        json_number(w, name[j], f->by[k][j]);
      json_end(w);
    }
    json_end(w);
  }
  json_end(w);
}

/* ---- gap over a fleet ------------------------------------------------ */

int fleet_gap_per_trip(const gap_options *o, const char **paths, size_t np) {
  static const bool heldout = false;
  int status = 0;
  for (size_t k = 0; k < np; k++) {
    diag_mark();
    if (gap_run(o, &paths[k], &heldout, 1) != 0) {
      fleet_error_line(o->lines, paths[k], NULL,
                       diag_first_error() ? diag_first_error() : "evsim: error: gap failed");
      status = 1;
    }
    fflush(o->lines);
  }
  return status;
}
