/* synth.c: `evsim synth`, a synthetic log with injected effects.
 *
 * Simulates a trip with the effect kernel of effects.c (the same one `evsim
 * gap` fits with), applies the injected effects, and writes a log in the
 * canonical format with "measured" channels, so that every effect can be
 * tested by injection and recovery:
 *   current_a  simulated current, delayed by time_lag (linear
 *              interpolation), plus Gaussian noise --noise-a;
 *   voltage_v  simulated terminal voltage, delayed alike, plus --noise-v;
 *   soc_pct    what a battery management system would log: the coulomb
 *              count of the noisy current with the injected capacity.
 * Speed and grade are written at full precision (%.17g), so `evsim gap`
 * derives exactly the kinematics the simulation used.  The noise comes
 * from a seeded generator (--seed): the same command writes the same file.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "evsim.h"

static void usage(FILE *fp)
{
  fputs("usage: evsim synth --vehicle V.ini --effect NAME=VALUE[:V2][,...]\n"
        "                   [--noise-a SIGMA] [--noise-v SIGMA] [--seed N]\n"
        "                   [--regen full|fuzzy|none] [--fis F.fcl] [--soc0 PCT]\n"
        "                   [--format canonical|tum-i3] [--map SPEC] TRIP.csv -o LOG.csv\n"
        "effects: aux_load aux_temperature (w_per_degc[:warmup_w_per_degc])\n"
        "         regen_cutoff_speed (speed[:ramp])\n"
        "         regen_power_cap mass rolling_resistance drag grade_offset time_lag\n"
        "         battery_resistance capacity motor_efficiency; --effect none injects none\n",
        fp);
}

void gap_delay(const double *t, const double *x, size_t n, double lag, double *y)
{
  size_t j = 0;
  for (size_t i = 0; i < n; i++) {
    double ts = t[i] - lag;
    if (ts <= t[0]) { y[i] = x[0]; continue; }
    if (ts >= t[n - 1]) { y[i] = x[n - 1]; continue; }
    while (j + 1 < n && t[j + 1] < ts) j++;
    while (j > 0 && t[j] > ts) j--;
    double f = (ts - t[j]) / (t[j + 1] - t[j]);
    y[i] = x[j] + f * (x[j + 1] - x[j]);
  }
}

int cmd_synth(int argc, char **argv)
{
  const char *veh_path = NULL, *out_path = NULL, *in_path = NULL, *fis = NULL;
  const char *spec = NULL;
  trip_options topt = { FMT_CANONICAL, NULL, 30 };
  ev_regen regen = EV_REGEN_FULL;
  double noise_a = 0, noise_v = 0, seed = 1, soc0 = GAP_NAN;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    bool more = i + 1 < argc;
    double *num = NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) { usage(stdout); return 0; }
    else if (strcmp(a, "--vehicle") == 0 && more) veh_path = argv[++i];
    else if (strcmp(a, "-o") == 0 && more) out_path = argv[++i];
    else if (strcmp(a, "--effect") == 0 && more) spec = argv[++i];
    else if (strcmp(a, "--fis") == 0 && more) fis = argv[++i];
    else if (strcmp(a, "--map") == 0 && more) topt.map = argv[++i];
    else if (strcmp(a, "--noise-a") == 0 && more) num = &noise_a;
    else if (strcmp(a, "--noise-v") == 0 && more) num = &noise_v;
    else if (strcmp(a, "--seed") == 0 && more) num = &seed;
    else if (strcmp(a, "--soc0") == 0 && more) num = &soc0;
    else if (strcmp(a, "--format") == 0 && more) {
      if (!trip_format_parse(argv[++i], &topt.format)) {
        diag_error(NULL, 0, "unknown --format '%s'", argv[i]);
        return 1;
      }
    } else if (strcmp(a, "--regen") == 0 && more) {
      if (ev_regen_parse(argv[++i], &regen) != 0) {
        diag_error(NULL, 0, "unknown --regen '%s' (full, fuzzy or none)", argv[i]);
        return 1;
      }
    } else if (a[0] == '-' && a[1]) {
      diag_error(NULL, 0, "synth: unknown option or missing value: '%s'", a);
      usage(stderr);
      return 1;
    } else if (!in_path) in_path = a;
    else {
      diag_error(NULL, 0, "synth takes one trip, not '%s' too", a);
      return 1;
    }
    if (num) {
      const char *opt = a;
      if (!parse_double(argv[++i], num) || *num < 0 ||
          (num == &soc0 && !(*num > 0 && *num <= 100))) {
        diag_error(NULL, 0, "%s needs a non-negative number%s, not '%s'", opt,
                   num == &soc0 ? " in (0, 100]" : "", argv[i]);
        return 1;
      }
    }
  }
  if (!veh_path || !in_path || !out_path || !spec) {
    diag_error(NULL, 0, "synth needs --vehicle, --effect, a trip and -o");
    usage(stderr);
    return 1;
  }
  int rc = 1;
  vehicle veh;
  beta_source beta = { 0 };
  gap_model *m = xcalloc(1, sizeof *m);
  gap_trip tr;
  gap_aug aug;
  memset(&veh, 0, sizeof veh);
  memset(&tr, 0, sizeof tr);
  if (!vehicle_load(&veh, veh_path)) goto out0;
  gap_model_init(m, &veh.v, regen);
  gap_aug_neutral(m, &aug);
  if (strcmp(spec, "none") != 0 && !gap_aug_parse(m, spec, &aug, "--effect")) goto out1;
  if (regen == EV_REGEN_FUZZY && !beta_open(&beta, fis)) goto out1;
  if (!trip_read(&tr.t, in_path, &topt)) goto out2;
  if (tr.t.n < 2) {
    diag_error(in_path, 0, "synth needs at least two samples");
    goto out3;
  }
  if ((aug.p[GAP_E_AUX_TEMP][0] != 0 || aug.p[GAP_E_AUX_TEMP][1] != 0) && !tr.t.ch[CH_AMBIENT]) {
    diag_error(in_path, 0, "aux_temperature needs an 'ambient_c' channel in the trip");
    goto out3;
  }
  sig_derive(&tr.t, &signal_defaults);
  gap_prepare_trip(m, &veh, &beta, &tr);
  tr.k.soc_ref = NULL;   /* the physical voltage: no reference SOC */
  if (soc0 == soc0) tr.k.soc0 = soc0 / 100;
  else if (!tr.t.ch[CH_SOC]) tr.k.soc0 = 0.9;
  size_t n = tr.n;
  gap_drive(m, &aug, &tr.k, tr.pm, NULL);
  gap_battery(m, &aug, &tr.k, tr.pm, &tr.work);
  double lag = aug.p[GAP_E_TIME_LAG][0];
  double *ci = xmalloc(n * sizeof *ci), *cv = xmalloc(n * sizeof *cv);
  gap_delay(tr.time, tr.work.i, n, lag, ci);
  gap_delay(tr.time, tr.work.v, n, lag, cv);
  gap_rng rng = { (uint64_t)seed * 0x9e3779b97f4a7c15ull + 1 };
  for (size_t i = 0; i < n; i++) {
    if (noise_a > 0) ci[i] += noise_a * gap_rng_normal(&rng);
    if (noise_v > 0) cv[i] += noise_v * gap_rng_normal(&rng);
  }
  outfile o;
  FILE *fp = out_open(&o, out_path);
  if (!fp) goto out4;
  const double *amb = tr.t.ch[CH_AMBIENT], *aux = tr.t.ch[CH_AUX];
  fprintf(fp, "time_s,speed_kmh,grade_pct%s%s,current_a,voltage_v,soc_pct\n",
          amb ? ",ambient_c" : "", aux ? ",aux_w" : "");
  double soc = tr.k.soc0, q = 3600 * aug.p[GAP_E_CAPACITY][0];
  for (size_t i = 0; i < n; i++) {
    fprintf(fp, "%.17g,%.17g,%.17g", tr.time[i], tr.t.ch[CH_SPEED][i], tr.t.grade[i]);
    if (amb) {
      if (amb[i] == amb[i]) fprintf(fp, ",%.17g", amb[i]);
      else fputs(",", fp);
    }
    if (aux) fprintf(fp, ",%.17g", aux[i]);
    fprintf(fp, ",%.6f,%.6f,%.6f\n", ci[i], cv[i], 100 * soc);
    soc -= (ci[i] < 0 ? veh.v.charge_efficiency : 1.0) * ci[i] * tr.k.dt[i] / q;
  }
  if (out_close(&o) != 0) goto out4;
  rc = 0;
out4:
  free(ci);
  free(cv);
out3:
  if (tr.k.dt) gap_free_trip(&tr);
  else trip_free(&tr.t);
out2:
  if (regen == EV_REGEN_FUZZY) beta_close(&beta);
out1:
  vehicle_free(&veh);
out0:
  free(m);
  return rc;
}
