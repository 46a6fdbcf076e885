/* synth.c: `evsim synth`, a synthetic log with injected effects.
 *
 * Simulates a trip with the runtime's kernel (the one `evsim run` and
 * `evsim gap` use), the injected effects as its extensions (effects.c),
 * and writes a log in the
 * canonical format with "measured" channels, so that every effect can be
 * tested by injection and recovery:
 *   current_a  simulated current, delayed by time_lag (linear
 *              interpolation), plus Gaussian noise --noise-a;
 *   voltage_v  simulated terminal voltage, delayed alike, plus --noise-v;
 *   soc_pct    what a battery management system would log: the coulomb
 *              count of the noisy current with the injected capacity;
 *   motor_torque_nm  (--torque) the simulated motor torque, exact.
 * Speed and grade are written at full precision (%.17g), so `evsim gap`
 * derives exactly the kinematics the simulation used.  The noise comes
 * from a seeded generator (--seed): the same command writes the same file.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gap.h"

static void usage(FILE *fp)
{
  fputs("usage: evsim synth --vehicle V.ini --effect NAME=VALUE[:V2][,...] [--noise-a SIGMA]\n"
        "                   [--noise-v SIGMA] [--seed N] [trip options] TRIP.csv -o LOG.csv\n"
        "Simulates the trip with the effects injected and writes a log in the canonical\n"
        "format with measured channels (current_a, voltage_v, soc_pct) for evsim gap to\n"
        "find: injection and recovery.  Speed, grade, ambient_c, battery_c and aux_w are\n"
        "copied.\n"
        "  --effect LIST      NAME=VALUE[:V2],... or none; two values for aux_temperature\n"
        "                     (w_per_degc[:warmup_w_per_degc]) and regen_cutoff_speed\n"
        "                     (speed_kmh[:ramp_kmh], ramp 5 km/h when absent)\n"
        "  --noise-a SIGMA    Gaussian noise on the current, A (default 0)\n"
        "  --noise-v SIGMA    Gaussian noise on the voltage, V (default 0)\n"
        "  --seed N           the noise generator's seed (default 1): same command, same file\n"
        "  --torque           write the simulated motor torque too (motor_torque_nm, exact):\n"
        "                     evsim gap then has the logged drive, as on the i3 logs\n"
        "  -o LOG.csv         the log to write\n"
        "effects:\n", fp);
  gap_effect_names(fp, "  ");
  fputs("trip options:\n", fp);
  trip_setup_help(fp, TS_ALL);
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
  const char *out_path = NULL, *in_path = NULL, *spec = NULL;
  trip_setup ts;
  double noise_a = 0, noise_v = 0, seed = 1;
  bool torque = false;
  trip_setup_init(&ts);
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    bool more = i + 1 < argc;
    double *num = NULL;
    int r = trip_setup_arg(&ts, TS_ALL, argc, argv, &i);
    if (r < 0) return 2;
    if (r > 0) continue;
    if (is_help(a)) { usage(stdout); return 0; }
    else if (strcmp(a, "-o") == 0 && more) out_path = argv[++i];
    else if (strcmp(a, "--effect") == 0 && more) spec = argv[++i];
    else if (strcmp(a, "--noise-a") == 0 && more) num = &noise_a;
    else if (strcmp(a, "--noise-v") == 0 && more) num = &noise_v;
    else if (strcmp(a, "--seed") == 0 && more) num = &seed;
    else if (strcmp(a, "--torque") == 0) torque = true;
    else if (a[0] == '-' && a[1]) return unknown_option("synth", usage, a);
    else if (!in_path) in_path = a;
    else return usage_error("synth", "synth takes one trip, not '%s' too", a);
    if (num) {
      const char *opt = a;
      if (!parse_double(argv[++i], num) || *num < 0 || *num > 1e9)
        return usage_error("synth", "%s needs a non-negative number, not '%s'", opt, argv[i]);
    }
  }
  if (!ts.vehicle || !in_path || !out_path || !spec)
    return usage_error("synth", "synth needs --vehicle, --effect, a trip and -o");
  if (!trip_setup_done(&ts, true)) return 2;
  int rc = 1;
  sim_model m;
  trip t;
  sim_trip st;
  gap_aug aug;
  double *buf = NULL;
  bool have_trip = false;
  if (!sim_model_open(&m, &ts)) return 1;
  gap_aug_neutral(&m.veh.v, &aug);
  if (strcmp(spec, "none") != 0 && !gap_aug_parse(&m.veh.v, spec, &aug, "--effect")) goto out;
  if (!trip_setup_load(&t, in_path, &ts, NULL)) goto out;
  have_trip = true;
  if (t.n < 2) {
    diag_error(in_path, 0, "synth needs at least two samples");
    goto out;
  }
  {
    gap_aug n0;
    gap_aug_neutral(&m.veh.v, &n0);
    for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
      bool amb = e == GAP_E_AUX_TEMP || e == GAP_E_DRIVE_WARMUP || e == GAP_E_TYRE_WARMUP;
      bool bat = e == GAP_E_R_TEMP || e == GAP_E_REGEN_COLD;
      if (!(amb || bat) || memcmp(aug.p[e], n0.p[e], sizeof aug.p[e]) == 0) continue;
      if ((amb && !t.ch[CH_AMBIENT]) || (bat && !t.ch[CH_BATTERY_C])) {
        diag_error(in_path, 0, "%s needs %s channel in the trip", gap_effects[e].name,
                   amb ? "an 'ambient_c'" : "a 'battery_c'");
        goto out;
      }
    }
  }
  sim_prepare(&st, &m, &t, ts.soc0_pct, SIM_BETA_POSSIBLE);   /* no reference SOC: the physical voltage */
  size_t n = t.n;
  buf = xmalloc(8 * n * sizeof *buf);
  double *pm = buf, *ci = buf + n, *cv = buf + 2 * n, *tq = buf + 7 * n;
  gap_simout o = { buf + 3 * n, buf + 4 * n, buf + 5 * n, buf + 6 * n, 0, 0, NULL };
  gap_drive(&m, &aug, &st.k, pm, tq);
  gap_battery(&m, &aug, &st.k, pm, &o);
  const double *time = t.ch[CH_TIME];
  double lag = aug.p[GAP_E_TIME_LAG][0];
  gap_delay(time, o.i, n, lag, ci);
  gap_delay(time, o.v, n, lag, cv);
  gap_rng rng = { (uint64_t)seed * 0x9e3779b97f4a7c15ull + 1 };
  for (size_t i = 0; i < n; i++) {
    if (noise_a > 0) ci[i] += noise_a * gap_rng_normal(&rng);
    if (noise_v > 0) cv[i] += noise_v * gap_rng_normal(&rng);
  }
  outfile of;
  FILE *fp = out_open(&of, out_path);
  if (!fp) { sim_trip_free(&st); goto out; }
  const double *amb = t.ch[CH_AMBIENT], *aux = t.ch[CH_AUX], *bat = t.ch[CH_BATTERY_C];
  fprintf(fp, "time_s,speed_kmh,grade_pct%s%s%s,current_a,voltage_v,soc_pct%s\n",
          amb ? ",ambient_c" : "", bat ? ",battery_c" : "", aux ? ",aux_w" : "",
          torque ? ",motor_torque_nm" : "");
  /* the BMS's SOC: eq 12 of the logged (noisy) current, with the injected
   * capacity */
  ev_vehicle bms = m.veh.v;
  bms.capacity_ah = aug.p[GAP_E_CAPACITY][0];
  double soc = st.k.soc0;
  for (size_t i = 0; i < n; i++) {
    fprintf(fp, "%.17g,%.17g,%.17g", time[i], t.ch[CH_SPEED][i], t.grade[i]);
    for (int c = 0; c < 2; c++) {
      const double *x = c == 0 ? amb : bat;
      if (!x) continue;
      if (x[i] == x[i]) fprintf(fp, ",%.17g", x[i]);
      else fputs(",", fp);
    }
    if (aux) fprintf(fp, ",%.17g", aux[i]);
    fprintf(fp, ",%.6f,%.6f,%.6f", ci[i], cv[i], 100 * soc);
    if (torque) fprintf(fp, ",%.17g", tq[i]);
    fputc('\n', fp);
    soc = ev_coulomb_count(&bms, soc, ci[i], st.k.dt[i]);
  }
  sim_trip_free(&st);
  if (out_close(&of) != 0) goto out;
  rc = 0;
out:
  free(buf);
  if (have_trip) trip_free(&t);
  sim_model_close(&m);
  return rc;
}
