/* main.c: evsim's command line: the table of commands, `run` and
 * `compare`, and the help of each.
 *
 * Every command parses the trip options with trip_setup_arg (setup.c), so
 * they mean the same and default alike everywhere; `COMMAND --help` prints
 * the command's usage with every option explained, on stdout, exit 0.
 * Exit status: 0 success, 1 an error in the input (nothing written), 2 bad
 * usage.
 *
 * `run` takes several trips so that a batch (the 43 TUM logs) costs one
 * process; with several trips -o is not allowed, each summary is printed
 * in turn (with --json: one JSON array), and a trip with errors is
 * reported and skipped.
 */
#include "evsim.h"
#include "fitmotor.h"
#include "libfclc.h"
#include "lint.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

static const char run_help[] =
    "usage: evsim run --vehicle V.ini [trip options] [-o OUT.csv] [--json | --json-lines]\n"
    "                 [--compare-regen] [--profile] [--rule-stats RULES.csv] TRIP.csv...\n"
    "Simulates each trip log with the vehicle (Maia et al. 2015, eq 1-20) and prints a\n"
    "summary: distance, the energies of eq 15-20, the final SOC and, where the log\n"
    "measured them, the paper's Table 3, 4 and 6 metrics against the measurement.\n"
    "  -o OUT.csv         one row per log row (one trip only): time_s distance_m\n"
    "                     speed_kmh accel_ms2 jerk_ms3 grade_pct beta torque_gearbox_nm\n"
    "                     torque_motor_nm torque_mech_nm motor_efficiency power_w\n"
    "                     current_a voltage_v soc_pct accessory_w; beta is the factor\n"
    "                     applied on a braking row (1 under full, 0 under none) and empty\n"
    "                     elsewhere; accessory_w the accessory power charged (W)\n"
    "  --json             the summary as JSON (several trips: one JSON array)\n"
    "  --json-lines       each trip's summary as one JSON line (the --json record), a\n"
    "                     failed trip as {\"trip\", \"error\"} (exit 1): one line per\n"
    "                     trip, for GNU parallel and evsim batch; an fcd file's\n"
    "                     vehicles one line each (README: Fleets)\n"
    "  --compare-regen    also simulate each trip under fuzzy, full and none: the JSON\n"
    "                     line gains by_regen, an fcd file's table two columns and its\n"
    "                     fleet summary a row each\n"
    "  --profile          the time of each phase and the kernel's samples/s on stderr\n"
    "  --rule-stats F.csv per rule of the FIS (--regen fuzzy), over the braking samples\n"
    "                     of all the trips: the samples where it fired, its mean and\n"
    "                     max degree there, and the braking energy it governed (each\n"
    "                     braking sample's energy at the wheels, eq 16 + 17, shared\n"
    "                     among the rules that fired in proportion to their degrees)\n"
    "                     and the part of it regenerated (eq 17); README: rule-stats\n"
    "trip options:\n";

static const char compare_help[] =
    "usage: evsim compare --vehicle V.ini [trip options] TRIP.csv...\n"
    "       evsim compare --vehicle V.ini --fis A.fcl --fis B.fcl [trip options] TRIP.csv...\n"
    "       evsim compare --vehicle A.ini --vehicle B.ini [--regen R] [--fis F.fcl]\n"
    "                     [trip options] TRIP.csv...\n"
    "Simulates each trip twice and prints the two runs side by side in the layout of\n"
    "the paper's Tables 3-6.  By default: with the FLmRB (--regen fuzzy: the compiled\n"
    "model, or --fis F.fcl) and with full regeneration (the paper's 100 % baseline);\n"
    "--regen is not taken then.  With --fis twice: two models, A and B, on the same\n"
    "vehicle (or A on the first --vehicle and B on the second); with --vehicle twice:\n"
    "two vehicles under the same --regen (default full; --fis implies fuzzy).  A and\n"
    "B get a third column, B - A.\n"
    "trip options (--vehicle and --fis may each be given twice):\n";

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
  trip_setup s;
  const char *out, *rule_stats;
  bool json, json_lines, compare_regen, profile;
  const char **trips;
  int ntrips;
} run_args;

/* 0 parsed, 1 after --help (printed), 2 a usage error */
static int parse_run_args(const char *cmd, const char *help, unsigned mask, int argc,
                          char **argv, run_args *a) {
  memset(a, 0, sizeof *a);
  trip_setup_init(&a->s);
  a->trips = xcalloc((size_t)argc, sizeof *a->trips);
  for (int i = 1; i < argc; i++) {
    const char *o = argv[i];
    int r = trip_setup_arg(&a->s, mask, argc, argv, &i);
    if (r < 0)
      return 2;
    if (r > 0)
      continue;
    if (is_help(o)) {
      fputs(help, stdout);
      trip_setup_help(stdout, TS_ALL);
      return 1;
    } else if (strcmp(o, "-o") == 0 && i + 1 < argc) {
      a->out = argv[++i];
    } else if (strcmp(o, "--rule-stats") == 0 && i + 1 < argc) {
      a->rule_stats = argv[++i];
    } else if (strcmp(o, "--json") == 0) {
      a->json = true;
    } else if (strcmp(o, "--json-lines") == 0) {
      a->json_lines = true;
    } else if (strcmp(o, "--compare-regen") == 0) {
      a->compare_regen = true;
    } else if (strcmp(o, "--profile") == 0) {
      a->profile = true;
    } else if (o[0] == '-' && o[1]) {
      return unknown_option_text(cmd, help, TS_ALL, o);
    } else {
      a->trips[a->ntrips++] = o;
    }
  }
  if (!trip_setup_done(&a->s, true))
    return 2;
  if (a->ntrips == 0)
    return usage_error(cmd, "no trip log given");
  return 0;
}

static int cmd_run(int argc, char **argv) {
  run_args a;
  sim_model m;
  json_writer w;
  rule_stats rs;
  int rc = parse_run_args("run", run_help, TS_ALL, argc, argv, &a), status = 0;
  /* -o and --rule-stats land together, after the report on stdout */
  fclc_outputs set = {0};
  FILE *of = NULL, *rf = NULL;
  bool fleet = false;
  for (int k = 0; rc == 0 && k < a.ntrips; k++)
    fleet |= fcd_whole_file(a.trips[k], &a.s.trip);
  if (rc == 0 && a.out && (a.ntrips > 1 || fleet))
    rc = usage_error("run", "-o takes one trip");
  if (rc == 0 && a.rule_stats && a.s.regen != EV_REGEN_FUZZY)
    rc = usage_error("run", "--rule-stats needs a FIS: --regen fuzzy or --fis F.fcl");
  if (rc == 0 && a.rule_stats && (a.json_lines || fleet))
    rc = usage_error("run", "--rule-stats goes without --json-lines and fcd files");
  if (rc == 0 && a.json_lines && (a.json || a.out))
    rc = usage_error("run", "--json-lines goes without --json and -o");
  if (rc == 0 && fleet && a.json)
    rc = usage_error("run", "an fcd file's vehicles are JSON lines: --json-lines");
  if (rc == 0 && a.compare_regen && !a.json_lines && !fleet)
    rc = usage_error("run", "--compare-regen goes with --json-lines or an fcd file");
  if (rc) {
    free(a.trips);
    return rc == 1 ? 0 : rc;
  }
  {
    /* --compare-regen needs the FLmRB open whatever --regen says */
    trip_setup ms = a.s;
    if (a.compare_regen)
      ms.regen = EV_REGEN_FUZZY;
    if (!sim_model_open(&m, &ms)) {
      free(a.trips);
      return 1;
    }
    m.regen = a.s.regen;
  }
  if (a.json_lines || fleet) {
    /* one line (or table row) per trip, an fcd file's streamed (fleet.c) */
    unsigned flags = (a.compare_regen ? FLEET_BY_REGEN : 0) | (a.profile ? FLEET_PROFILE : 0);
    for (int k = 0; k < a.ntrips; k++) {
      fleet_sum sum = {0};
      if (a.json_lines) {
        status |= fleet_lines(&m, &a.s, a.trips[k], flags, stdout, NULL);
        continue;
      }
      if (k)
        fputc('\n', stdout);
      if (fcd_whole_file(a.trips[k], &a.s.trip)) {
        status |= fleet_table(&m, &a.s, a.trips[k], flags, stdout, &sum);
        fprintf(stdout, "\n");
        fleet_sum_text(stdout, &sum, ev_regen_name(m.regen));
      } else {
        trip t;
        run_totals tot;
        if (!trip_setup_load(&t, a.trips[k], &a.s, &m.veh)) {
          status = 1;
          continue;
        }
        sim_run(&m, &t, a.s.soc0_pct, NULL, &tot);
        report_text(stdout, &t, &m.veh, &tot, m.beta.name);
        trip_free(&t);
      }
    }
    a.ntrips = 0;
  }
  if (a.rule_stats && !rule_stats_begin(&rs, &m.beta)) {
    sim_model_close(&m);
    free(a.trips);
    return 1;
  }
  json_begin(&w, stdout);
  /* several trips with --json: one JSON array of the summaries */
  if (a.json && a.ntrips > 1)
    json_array(&w, NULL, JSON_BLOCK);
  for (int k = 0, printed = 0; k < a.ntrips; k++) {
    trip t;
    run_totals tot;
    sample *s = NULL;
    double t0 = now_s(), t1, t2, t3;
    if (!trip_setup_load(&t, a.trips[k], &a.s, &m.veh)) {
      status = 1;
      continue;
    }
    t1 = now_s();
    if (a.out)
      s = xmalloc((t.n ? t.n : 1) * sizeof *s);
    t2 = now_s();
    sim_run_observed(&m, &t, a.s.soc0_pct, s, &tot, a.rule_stats ? rule_stats_add : NULL, &rs);
    t3 = now_s();
    if (a.profile)
      fprintf(stderr, "evsim: profile: %s: read and derive %.1f ms, simulate %zu samples "
              "(preparation and kernel) in %.2f ms = %.3g samples/s\n", t.path,
              1e3 * (t1 - t0), t.n, 1e3 * (t3 - t2), (double)t.n / (t3 - t2));
    if (a.out) {
      if (!(of = fclc_output_file(&set, a.out))) {
        diag_error(NULL, 0, "%s", set.msg);
        status = 1;
      } else {
        report_samples(of, s, t.n);
      }
      free(s);
    }
    if (status == 0 || a.ntrips > 1) {
      if (a.json) {
        report_json(&w, &t, &m.veh, &tot, m.beta.name, JSON_BLOCK);
      } else {
        if (printed)
          fputc('\n', stdout);
        report_text(stdout, &t, &m.veh, &tot, m.beta.name);
      }
      printed++;
    }
    trip_free(&t);
  }
  if (a.json && a.ntrips > 1)
    json_end(&w);
  if (a.rule_stats && status == 0) {
    if (!(rf = fclc_output_file(&set, a.rule_stats))) {
      diag_error(NULL, 0, "%s", set.msg);
      status = 1;
    } else {
      rule_stats_write(&rs, rf, a.rule_stats);
    }
  }
  if (a.rule_stats)
    rule_stats_free(&rs);
  sim_model_close(&m);
  free(a.trips);
  if (fflush(stdout) != 0 || ferror(stdout)) {
    diag_error(NULL, 0, "error writing standard output");
    status = 1;
  }
  if (status == 0 && (of || rf)) {
    if (fclc_output_commit(&set) != 0) {
      diag_error(NULL, 0, "%s", set.msg);
      status = 1;
    }
  } else {
    fclc_output_discard(&set);
  }
  return status;
}

/* One side of a comparison: its model, its column and what it is. */
typedef struct {
  trip_setup s;
  sim_model m;
  run_totals r;
  char what[600];
} side;

static void side_what(side *c) {
  const sim_model *m = &c->m;
  snprintf(c->what, sizeof c->what, "%s, --regen %s%s%s", m->veh.path, ev_regen_name(m->regen),
           m->regen == EV_REGEN_FUZZY ? ", beta from " : "",
           m->regen == EV_REGEN_FUZZY ? m->beta.name : "");
}

static int cmd_compare(int argc, char **argv) {
  run_args a;
  side c[2];
  bool ab;
  int rc = parse_run_args("compare", compare_help, TS_ALL | TS_TWO, argc, argv, &a), status = 0;
  if (rc == 0 && (a.out || a.json || a.rule_stats))
    rc = usage_error("compare", "compare takes no -o, --json or --rule-stats");
  /* A and B: two FIS or two vehicles; else the default, fuzzy vs full */
  ab = a.s.fis_b || a.s.vehicle_b;
  if (rc == 0 && !ab && a.s.regen_set)
    rc = usage_error("compare", "--regen is compare's own unless --fis or --vehicle is given "
                     "twice (A and B)");
  if (rc == 0 && a.s.fis_b && a.s.regen != EV_REGEN_FUZZY)
    rc = usage_error("compare", "two --fis compare two FIS under --regen fuzzy");
  if (rc) {
    free(a.trips);
    return rc == 1 ? 0 : rc;
  }
  memset(c, 0, sizeof c);
  c[0].s = c[1].s = a.s;
  c[0].s.vehicle_b = c[0].s.fis_b = c[1].s.vehicle_b = c[1].s.fis_b = NULL;
  if (ab) {
    if (a.s.vehicle_b)
      c[1].s.vehicle = a.s.vehicle_b;
    if (a.s.fis_b)
      c[1].s.fis = a.s.fis_b;
  } else {
    c[0].s.regen = EV_REGEN_FUZZY;
    c[1].s.regen = EV_REGEN_FULL;
    c[1].s.fis = NULL;
  }
  if (!sim_model_open(&c[0].m, &c[0].s) || !sim_model_open(&c[1].m, &c[1].s)) {
    sim_model_close(&c[0].m);
    free(a.trips);
    return 1;
  }
  side_what(&c[0]), side_what(&c[1]);
  for (int k = 0; k < a.ntrips; k++) {
    trip t;
    compare_col col[2] = {{ab ? "A" : "with FLmRB", ab ? c[0].what : NULL, &c[0].m.veh, &c[0].r},
                          {ab ? "B" : "without FLmRB", ab ? c[1].what : NULL, &c[1].m.veh,
                           &c[1].r}};
    if (!trip_setup_load(&t, a.trips[k], &a.s, &c[0].m.veh)) {
      status = 1;
      continue;
    }
    sim_run(&c[0].m, &t, a.s.soc0_pct, NULL, &c[0].r);
    sim_run(&c[1].m, &t, a.s.soc0_pct, NULL, &c[1].r);
    if (k)
      fputc('\n', stdout);
    if (!ab)
      printf("beta     %s\n", c[0].m.beta.name);
    report_compare(stdout, &t, col, ab);
    trip_free(&t);
  }
  sim_model_close(&c[0].m);
  sim_model_close(&c[1].m);
  free(a.trips);
  if (fflush(stdout) != 0 || ferror(stdout)) {
    diag_error(NULL, 0, "error writing standard output");
    return 1;
  }
  return status;
}

static const struct {
  const char *name, *what;
  int (*fn)(int, char **);
} commands[] = {
    {"run", "simulate trips: energies of eq 15-20, metrics against the log", cmd_run},
    {"compare", "two runs in the layout of Tables 3-6: full vs fuzzy, two FIS, two cars",
     cmd_compare},
    {"batch", "a manifest of trips, one JSON line each, in parallel, restartable", cmd_batch},
    {"summary", "the fleet summary of JSON lines (run, batch, gap --per-trip)", cmd_summary},
    {"fit-battery", "fit the battery model to logged V, I and SOC (section 3.3)",
     cmd_fit_battery},
    {"tune", "fit a FIS's rule base to logged braking (held-out trips stop it)", cmd_tune},
    {"gap", "where the simulation departs from logs, which effect, how far", cmd_gap},
    {"synth", "a log with injected effects, for injection and recovery", cmd_synth},
    {"lint", "flag implausible channels in trip logs (data-quality checks)", cmd_lint},
    {"fit-motor", "fit a motor + inverter loss map to logged torque, speed, V and I",
     cmd_fit_motor},
};
enum { NCOMMANDS = sizeof commands / sizeof commands[0] };

static void usage(FILE *fp) {
  fputs("usage: evsim COMMAND [options] ...\n"
        "The EV model of Maia et al. (2015) over trip logs.  Commands:\n", fp);
  for (int i = 0; i < NCOMMANDS; i++)
    fprintf(fp, "  %-12s %s\n", commands[i].name, commands[i].what);
  fputs("evsim COMMAND --help tells more; evsim --version prints the version.\n", fp);
}

/* A fleet of logs allocates and frees megabytes per trip, trip after trip
 * (run or gap over many logs, a worker of batch).  Above glibc's mmap
 * threshold each is a fresh mapping whose pages fault in zeroed, and a
 * freed heap top is handed back to be faulted in again; kept on the heap,
 * the pages are reused (measured on 200 trips at 10 Hz: 47,000 page faults
 * become 600, a third less CPU; README: Fleets at scale).  The cost: freed
 * memory is kept until exit, bounded by the peak. */
static void keep_heap(void) {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 32 << 20); /* glibc's maximum on 64-bit */
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

int main(int argc, char **argv) {
  keep_heap();
  fclc_set_program("evsim"); /* the front end's messages without a file */
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  if (is_help(argv[1])) {
    usage(stdout);
    return 0;
  }
  if (strcmp(argv[1], "--version") == 0) {
    printf("evsim %s\n", EVSIM_VERSION);
    return 0;
  }
  for (int i = 0; i < NCOMMANDS; i++)
    if (strcmp(argv[1], commands[i].name) == 0) {
      int rc = commands[i].fn(argc - 1, argv + 1);
      diag_finish();
      return rc;
    }
  {
    fclc_hint h = {argv[1], NULL, 0};
    for (int i = 0; i < NCOMMANDS; i++)
      fclc_hint_try(&h, commands[i].name);
    if (h.best) {
      diag_error(NULL, 0, "unknown command '%s'; did you mean '%s'? (evsim --help lists them)",
                 argv[1], h.best);
      return 2;
    }
  }
  diag_error(NULL, 0, "unknown command '%s'", argv[1]);
  usage(stderr);
  return 2;
}
