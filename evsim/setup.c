/* setup.c: the trip options every evsim command shares, one parser and
 * one set of defaults (evsim.h trip_setup), their --help lines, and the
 * loading of one trip with them (read, derive, check).
 *
 * Before this file each command parsed these options itself, with its own
 * defaults: --max-gap was 5 s in run and fit-battery and 30 s in gap and
 * synth, and gap started a log without soc_pct at 100 % SOC where run
 * started it at 90 %, so the two disagreed on the same log.
 */
#include "evsim.h"
#include "libfclc.h"
#include "lint.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

void trip_setup_init(trip_setup *s) {
  memset(s, 0, sizeof *s);
  s->regen = EV_REGEN_FULL;
  s->trip.format = FMT_CANONICAL;
  s->trip.map = NULL;
  s->trip.max_gap_s = TRIP_MAX_GAP_DEFAULT_S;
  s->sig = signal_defaults;
  s->soc0_pct = NAN_D;
}

bool is_help(const char *arg) { return strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0; }

int usage_error(const char *cmd, const char *fmt, ...) {
  char msg[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  diag_error(NULL, 0, "%s%s%s (evsim %s --help tells more)", cmd ? cmd : "",
             cmd ? ": " : "", msg, cmd ? cmd : "");
  return 2;
}

/* o against the options the command's help text names (fclc_nearest_option). */
static int suggest(const char *cmd, const char *text, const char *o) {
  char best[64];
  int r = fclc_nearest_option(text, o, best, sizeof best);
  if (r == 0)
    return usage_error(cmd, "%s needs a value", o);
  if (r > 0)
    return usage_error(cmd, "unknown option '%s'; did you mean '%s'?", o, best);
  return usage_error(cmd, "unknown option '%s'", o);
}

int unknown_option(const char *cmd, void (*usage)(FILE *), const char *o) {
  char *text = NULL;
  size_t len = 0;
  int rc;
  FILE *fp = open_memstream(&text, &len);
  if (fp) {
    usage(fp);
    fclose(fp);
  }
  rc = suggest(cmd, text, o);
  free(text);
  return rc;
}

int unknown_option_text(const char *cmd, const char *help, unsigned mask, const char *o) {
  char *text = NULL;
  size_t len = 0;
  int rc;
  FILE *fp = open_memstream(&text, &len);
  if (fp) {
    fputs(help, fp);
    if (mask)
      trip_setup_help(fp, mask);
    fclose(fp);
  }
  rc = suggest(cmd, text, o);
  free(text);
  return rc;
}

/* A number option's value: finite and within [lo, hi]. */
static int number(const char *opt, const char *v, double lo, double hi, double *out) {
  if (!parse_double(v, out) || *out < lo || *out > hi) {
    diag_error(NULL, 0, "%s needs a number from %g to %g, not '%s'", opt, lo, hi, v);
    return -1;
  }
  return 1;
}

int trip_setup_arg(trip_setup *s, unsigned mask, int argc, char **argv, int *i) {
  const char *o = argv[*i], *v;
  int g = 0;
  if (strcmp(o, "--vehicle") == 0)
    g = TS_VEHICLE;
  else if (strcmp(o, "--regen") == 0 || strcmp(o, "--fis") == 0)
    g = TS_REGEN;
  else if (strcmp(o, "--format") == 0 || strcmp(o, "--map") == 0 || strcmp(o, "--max-gap") == 0 ||
           strcmp(o, "--aux-alt") == 0)
    g = TS_READ;
  else if (strcmp(o, "--no-aux-alt") == 0 || strcmp(o, "--no-aux-repair") == 0 ||
           strcmp(o, "--strict") == 0) {
    /* the flags of TS_READ, without a value */
    if (!(mask & TS_READ))
      return 0;
    if (strcmp(o, "--strict") == 0)
      s->strict = true;
    else if (strcmp(o, "--no-aux-alt") == 0)
      s->trip.no_aux_alt = true;
    else
      s->trip.no_aux_repair = true;
    return 1;
  }
  else if (strcmp(o, "--accel-window") == 0 || strcmp(o, "--jerk-window") == 0 ||
           strcmp(o, "--grade-window") == 0)
    g = TS_SIGNAL;
  else if (strcmp(o, "--soc0") == 0)
    g = TS_SOC0;
  if (!(g & (int)mask))
    return 0;
  if (*i + 1 >= argc) {
    diag_error(NULL, 0, "%s needs a value", o);
    return -1;
  }
  v = argv[++*i];
  if (strcmp(o, "--vehicle") == 0 || strcmp(o, "--fis") == 0) {
    /* given twice: the second is compare's B (TS_TWO), else an error */
    bool veh = o[2] == 'v';
    const char **first = veh ? &s->vehicle : &s->fis, **second = veh ? &s->vehicle_b : &s->fis_b;
    if (!*first) {
      *first = v;
    } else if ((mask & TS_TWO) && !*second) {
      *second = v;
    } else {
      diag_error(NULL, 0, "%s given %s", o, mask & TS_TWO ? "more than twice" : "twice");
      return -1;
    }
  } else if (strcmp(o, "--regen") == 0) {
    if (ev_regen_parse(v, &s->regen) != 0) {
      diag_error(NULL, 0, "unknown --regen '%s' (full, fuzzy or none)", v);
      return -1;
    }
    s->regen_set = true;
  } else if (strcmp(o, "--format") == 0) {
    if (!trip_format_parse(v, &s->trip.format)) {
      diag_error(NULL, 0, "unknown --format '%s' (canonical, tum-i3, sumo-fcd or fastsim)%s", v,
                 trip_format_hint(v));
      return -1;
    }
  } else if (strcmp(o, "--map") == 0) {
    s->trip.map = v;
  } else if (strcmp(o, "--aux-alt") == 0) {
    if (s->trip.naux_alt == TRIP_AUX_MAX - 1) {
      diag_error(NULL, 0, "at most %d --aux-alt", TRIP_AUX_MAX - 1);
      return -1;
    }
    s->trip.aux_alt[s->trip.naux_alt++] = v;
  } else if (strcmp(o, "--max-gap") == 0) {
    return number(o, v, 1e-3, EV_DT_MAX, &s->trip.max_gap_s);
  } else if (strcmp(o, "--accel-window") == 0) {
    return number(o, v, 1e-3, 600, &s->sig.accel_window_s);
  } else if (strcmp(o, "--jerk-window") == 0) {
    return number(o, v, 1e-3, 600, &s->sig.jerk_window_s);
  } else if (strcmp(o, "--grade-window") == 0) {
    return number(o, v, 10, 10000, &s->sig.grade_window_m);
  } else if (strcmp(o, "--soc0") == 0) {
    return number(o, v, 0, 100, &s->soc0_pct);
  }
  return 1;
}

bool trip_setup_done(trip_setup *s, bool need_vehicle) {
  if (need_vehicle && !s->vehicle) {
    diag_error(NULL, 0, "--vehicle V.ini is required");
    return false;
  }
  if ((s->fis || s->fis_b) && !s->regen_set)
    s->regen = EV_REGEN_FUZZY;
  if (s->trip.format == FMT_SUMO_FCD && s->trip.map) {
    diag_error(NULL, 0, "--map goes with CSV logs, not --format sumo-fcd");
    return false;
  }
  if ((s->fis || s->fis_b) && s->regen != EV_REGEN_FUZZY) {
    diag_error(NULL, 0, "--fis goes with --regen fuzzy");
    return false;
  }
  return true;
}

void trip_setup_help(FILE *fp, unsigned mask) {
  if (mask & TS_VEHICLE)
    fputs("  --vehicle V.ini    the vehicle file (README: Vehicles)\n", fp);
  if (mask & TS_REGEN)
    fputs("  --regen STRATEGY   regenerative braking: full (eq 4, all braking electric up to\n"
          "                     the motor's limit; the default), fuzzy (eq 5, beta from the\n"
          "                     FLmRB compiled into evsim, or --fis), none (friction only)\n"
          "  --fis F.fcl        beta from this FCL file, evaluated at run time (implies\n"
          "                     --regen fuzzy): its inputs read evsim's signals by name,\n"
          "                     its output is beta (README: the --fis contract).  The\n"
          "                     signals, by name [unit] and aliases:\n",
          fp);
  if (mask & TS_MODEL)
    fis_signals_help(fp, "      ");
  if (mask & TS_READ)
    fputs("  --format F         the log's layout: canonical (the default: the channel names\n"
          "                     as columns), tum-i3 (the TUM BMW i3 logs), sumo-fcd\n"
          "                     (SUMO's --fcd-output XML: each vehicle's trip; FILE#ID is\n"
          "                     vehicle ID's, FILE#ID@K its K-th trip) or fastsim (FASTSim's\n"
          "                     drive-cycle CSVs, each step booked as FASTSim does); a\n"
          "                     trip log named - is standard input (once)\n"
          "  --map SPEC         CHANNEL=EXPR,... over the log's columns: a leading - flips a\n"
          "                     sign, *k scales, + sums, an empty EXPR drops the channel\n"
          "  --max-gap S        a longer step between two samples is an error (default 5 s)\n"
          "  --aux-alt EXPR     another accessory channel (W; a --map expression) to choose\n"
          "                     from: the one the battery confirms is used (README: evsim\n"
          "                     lint); repeatable.  With --format tum-i3 the log's other\n"
          "                     heating channels (Heating Power LIN, the heater's V x I,\n"
          "                     each plus the A/C) are candidates where present\n"
          "  --no-aux-alt       no format candidates: aux_w as mapped (and --aux-alt)\n"
          "  --no-aux-repair    keep the accessory pulses the battery does not show (by\n"
          "                     default they are replaced by the line around them)\n"
          "  --strict           data-quality findings (evsim lint's checks) are errors\n",
          fp);
  if (mask & TS_SIGNAL)
    fputs("  --accel-window S   the differentiator's window for acceleration (default 2 s)\n"
          "  --jerk-window S    and for jerk, from the smoothed acceleration (default 2 s)\n"
          "  --grade-window M   grade from elevation over this distance (default 200 m)\n",
          fp);
  if (mask & TS_SOC0)
    fputs("  --soc0 PCT         the SOC at the first sample (default: the log's first\n"
          "                     soc_pct, else 90 %)\n",
          fp);
}

bool trip_setup_load(trip *t, const char *path, const trip_setup *s, const vehicle *veh) {
  if (!trip_read(t, path, &s->trip)) {
    trip_free(t);
    return false;
  }
  lint_options lo;
  lint_report r = {0};
  lint_options_of(&lo, veh);
  lint_trip(t, &lo, &r);
  for (size_t k = 0; k < r.n; k++)
    if (!r.f[k].resolved)
      t->lint_flags |= 1u << r.f[k].check;
  /* the reader has noted its fills, its charger stops and the accessory
   * pulses it replaced already; --strict makes them errors too */
  unsigned noted = 1u << LINT_FILL | 1u << LINT_AUX_PULSE | 1u << LINT_CHARGE;
  size_t nf = lint_print(t, &r, s->strict, s->strict ? 0 : noted);
  lint_report_free(&r);
  if (s->strict && nf > 0) {
    trip_free(t);
    return false;
  }
  sig_derive(t, &s->sig);
  return true;
}
