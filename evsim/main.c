/* main.c: evsim's command line: a table of subcommands and their options.
 *
 *   evsim run --vehicle V.ini [--regen full|fuzzy|none] [--fis F.fcl]
 *             [--format canonical|tum-i3] [--map SPEC] TRIP.csv... [-o OUT.csv] [--json]
 *   evsim compare --vehicle V.ini [...] TRIP.csv
 *   evsim fit-battery [--format ...] TRIPS... -o BATTERY.ini [--validate TRIPS...]
 *
 * `run` takes several trips so that a batch (the 43 TUM logs) costs one
 * process; with several trips -o is not allowed, each summary is printed in
 * turn (with --json: one JSON array), and a trip with errors is reported and
 * skipped.  Exit status: 0 success, 1 any error (nothing written), 2 bad
 * usage.
 *
 * `run -o OUT.csv` writes one row per log row, the columns of
 * SAMPLE_COLUMNS (evsim.h); beta is the regeneration factor applied on a
 * braking sample (tau_g < 0: 1 under full, 0 under none, the FIS's under
 * fuzzy) and empty on the others.  --profile prints the time of each phase
 * and the simulation's steps/s on stderr.
 */
#include "evsim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char usage_text[] =
    "usage: evsim run --vehicle V.ini [--regen full|fuzzy|none] [--fis F.fcl]\n"
    "                 [--format canonical|tum-i3] [--map SPEC] [-o OUT.csv] [--json]\n"
    "                 [--soc0 PCT] [--max-gap S] [--accel-window S] [--jerk-window S]\n"
    "                 [--grade-window M] [--profile] TRIP.csv...\n"
    "       evsim compare --vehicle V.ini [--fis F.fcl] [trip options] TRIP.csv\n"
    "       evsim fit-battery [--format F] [--map SPEC] TRIPS... -o BATTERY.ini\n"
    "                 [--validate TRIPS...] [--charge-efficiency X]\n"
    "       evsim gap --vehicle V.ini [--regen R] [trip options] TRIPS... [--train TRIPS...]\n"
    "                 [--effects NAME,...] [--json OUT.json] [--report DIR]\n"
    "       evsim synth --vehicle V.ini --effect NAME=VALUE[,...] [--noise-a SIGMA]\n"
    "                 TRIP.csv -o LOG.csv\n"
    "evsim COMMAND --help tells more.\n"
    "Trip columns: time_s speed_kmh (grade_pct | elevation_m) [current_a voltage_v\n"
    "soc_pct ambient_c motor_torque_nm aux_w]; --map 'speed_kmh=Velocity [km/h],...'\n"
    "Defaults: --regen full, --max-gap 5 s, --accel-window 2 s, --jerk-window 2 s,\n"
    "--grade-window 200 m, --soc0 the log's first soc_pct (else 90 %).\n";

static int usage(const char *msg) {
  if (msg)
    fprintf(stderr, "evsim: error: %s\n", msg);
  fputs(usage_text, stderr);
  return 2;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
  const char *vehicle, *fis, *out;
  ev_regen regen;
  bool regen_set, json, profile;
  trip_options trip;
  signal_options sig;
  double soc0_pct;
  const char **trips;
  int ntrips;
} run_args;

/* Parses a number option; false (with a message) when it is not one. */
static bool num_arg(const char *opt, const char *s, double lo, double *out) {
  if (!s || !parse_double(s, out) || *out < lo) {
    fprintf(stderr, "evsim: error: %s needs a number >= %g\n", opt, lo);
    return false;
  }
  return true;
}

static int parse_run_args(int argc, char **argv, run_args *a) {
  memset(a, 0, sizeof *a);
  a->regen = EV_REGEN_FULL;
  a->trip.format = FMT_CANONICAL;
  a->trip.max_gap_s = 5.0;
  a->sig = signal_defaults;
  a->soc0_pct = NAN_D;
  a->trips = xcalloc((size_t)argc, sizeof *a->trips);
  for (int i = 1; i < argc; i++) {
    const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
#define TAKES_VALUE() \
  do { if (!v) return usage("option needs a value"); i++; } while (0)
    if (strcmp(o, "--vehicle") == 0) {
      TAKES_VALUE();
      a->vehicle = v;
    } else if (strcmp(o, "--regen") == 0) {
      TAKES_VALUE();
      if (ev_regen_parse(v, &a->regen) != 0)
        return usage("--regen takes full, fuzzy or none");
      a->regen_set = true;
    } else if (strcmp(o, "--fis") == 0) {
      TAKES_VALUE();
      a->fis = v;
    } else if (strcmp(o, "--format") == 0) {
      TAKES_VALUE();
      if (!trip_format_parse(v, &a->trip.format))
        return usage("--format takes canonical or tum-i3");
    } else if (strcmp(o, "--map") == 0) {
      TAKES_VALUE();
      a->trip.map = v;
    } else if (strcmp(o, "-o") == 0) {
      TAKES_VALUE();
      a->out = v;
    } else if (strcmp(o, "--json") == 0) {
      a->json = true;
    } else if (strcmp(o, "--profile") == 0) {
      a->profile = true;
    } else if (strcmp(o, "--soc0") == 0) {
      TAKES_VALUE();
      if (!num_arg(o, v, 0, &a->soc0_pct) || a->soc0_pct > 100)
        return usage("--soc0 takes a percentage 0..100");
    } else if (strcmp(o, "--max-gap") == 0) {
      TAKES_VALUE();
      if (!num_arg(o, v, 1e-6, &a->trip.max_gap_s))
        return 2;
    } else if (strcmp(o, "--accel-window") == 0) {
      TAKES_VALUE();
      if (!num_arg(o, v, 1e-6, &a->sig.accel_window_s))
        return 2;
    } else if (strcmp(o, "--jerk-window") == 0) {
      TAKES_VALUE();
      if (!num_arg(o, v, 1e-6, &a->sig.jerk_window_s))
        return 2;
    } else if (strcmp(o, "--grade-window") == 0) {
      TAKES_VALUE();
      if (!num_arg(o, v, 10, &a->sig.grade_window_m))
        return 2;
    } else if (o[0] == '-' && o[1]) {
      fprintf(stderr, "evsim: error: unknown option '%s'\n", o);
      return usage(NULL);
    } else {
      a->trips[a->ntrips++] = o;
    }
#undef TAKES_VALUE
  }
  if (!a->vehicle)
    return usage("--vehicle V.ini is required");
  if (a->ntrips == 0)
    return usage("no trip log given");
  if (a->fis && !a->regen_set)
    a->regen = EV_REGEN_FUZZY;
  if (a->fis && a->regen != EV_REGEN_FUZZY)
    return usage("--fis goes with --regen fuzzy");
  return 0;
}

/* Reads and prepares one trip; false after printing its errors.  *read_s
 * (may be NULL) receives the time the CSV took. */
static bool load_trip(trip *t, const char *path, const run_args *a, const vehicle *veh,
                      double *read_s) {
  double t0 = now_s();
  if (!trip_read(t, path, &a->trip)) {
    trip_free(t);
    return false;
  }
  if (read_s)
    *read_s = now_s() - t0;
  sig_derive(t, &a->sig);
  sim_check_aux(veh, t);
  return true;
}

static int cmd_run(int argc, char **argv) {
  run_args a;
  vehicle veh = {0};
  beta_source beta = {0};
  int rc = parse_run_args(argc, argv, &a), status = 0;
  outfile of = {0}; /* -o: lands after the report on stdout was written */
  if (!rc && a.out && a.ntrips > 1)
    rc = usage("-o takes one trip");
  if (!rc && !vehicle_load(&veh, a.vehicle))
    rc = 1;
  else if (!rc && a.regen == EV_REGEN_FUZZY && !beta_open(&beta, a.fis))
    rc = 1;
  if (rc) {
    if (veh.path)
      vehicle_free(&veh);
    free(a.trips);
    return rc;
  }
  /* several trips with --json: one JSON array of the summaries */
  if (a.json && a.ntrips > 1)
    fputs("[\n", stdout);
  for (int k = 0, printed = 0; k < a.ntrips; k++) {
    trip t;
    run_totals tot;
    sim_options so = {a.regen, &beta, a.soc0_pct};
    sample *s = NULL;
    double t0 = now_s(), t1, t2, t3, tr = 0;
    if (!load_trip(&t, a.trips[k], &a, &veh, &tr)) {
      status = 1;
      continue;
    }
    t1 = now_s();
    if (a.out)
      s = xmalloc(t.n * sizeof *s);
    t2 = now_s();
    sim_run(&veh, &t, &so, s, &tot);
    t3 = now_s();
    if (a.profile)
      fprintf(stderr, "evsim: profile: %s: read %.1f ms, derive %.1f ms, simulate %zu steps "
              "in %.2f ms = %.3g steps/s\n", t.path, 1e3 * tr, 1e3 * (t1 - t0 - tr), t.n,
              1e3 * (t3 - t2), (double)t.n / (t3 - t2));
    if (a.out) {
      if (!out_open(&of, a.out))
        status = 1;
      else
        report_samples(of.fp, s, t.n);
      free(s);
    }
    if (status == 0 || a.ntrips > 1) {
      if (printed++)
        fputs(a.json ? "," : "\n", stdout);
      if (a.json)
        report_json(stdout, &t, &veh, &tot, beta.name);
      else
        report_text(stdout, &t, &veh, &tot, beta.name);
    }
    trip_free(&t);
  }
  if (a.json && a.ntrips > 1)
    fputs("]\n", stdout);
  if (a.regen == EV_REGEN_FUZZY)
    beta_close(&beta);
  vehicle_free(&veh);
  free(a.trips);
  if (fflush(stdout) != 0 || ferror(stdout)) {
    diag_error(NULL, 0, "error writing standard output");
    status = 1;
  }
  if (of.fp) {
    if (status == 0)
      status = out_close(&of) != 0;
    else
      out_abort(&of);
  }
  return status;
}

static int cmd_compare(int argc, char **argv) {
  run_args a;
  vehicle veh = {0};
  beta_source beta = {0};
  trip t;
  run_totals full, fz;
  int rc = parse_run_args(argc, argv, &a);
  if (!rc && (a.ntrips != 1 || a.out || a.regen_set || a.json))
    rc = usage("compare takes one trip and no -o, --regen or --json");
  if (!rc && !vehicle_load(&veh, a.vehicle))
    rc = 1;
  else if (!rc && !beta_open(&beta, a.fis))
    rc = 1;
  else if (!rc && !load_trip(&t, a.trips[0], &a, &veh, NULL))
    rc = 1;
  if (rc) {
    beta_close(&beta);
    if (veh.path)
      vehicle_free(&veh);
    free(a.trips);
    return rc;
  }
  {
    sim_options so_full = {EV_REGEN_FULL, NULL, a.soc0_pct};
    sim_options so_fz = {EV_REGEN_FUZZY, &beta, a.soc0_pct};
    sim_run(&veh, &t, &so_full, NULL, &full);
    sim_run(&veh, &t, &so_fz, NULL, &fz);
  }
  printf("beta     %s\n", beta.name);
  report_compare(stdout, &t, &veh, &full, &fz);
  trip_free(&t);
  beta_close(&beta);
  vehicle_free(&veh);
  free(a.trips);
  if (fflush(stdout) != 0 || ferror(stdout)) {
    diag_error(NULL, 0, "error writing standard output");
    return 1;
  }
  return 0;
}

static const struct {
  const char *name;
  int (*fn)(int, char **);
} commands[] = {
    {"run", cmd_run},
    {"compare", cmd_compare},
    {"fit-battery", cmd_fit_battery},
    {"gap", cmd_gap},
    {"synth", cmd_synth},
};

int main(int argc, char **argv) {
  if (argc < 2)
    return usage(NULL);
  if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
    fputs(usage_text, stdout);
    return 0;
  }
  for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
    if (strcmp(argv[1], commands[i].name) == 0)
      return commands[i].fn(argc - 1, argv + 1);
  fprintf(stderr, "evsim: error: unknown command '%s'\n", argv[1]);
  return usage(NULL);
}
