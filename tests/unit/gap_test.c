/* gap_test.c: unit tests of `evsim gap`'s numerics (gap_stats.c) on data
 * with known answers, and of the trip kernel (runtime/ev_trip.c) under the
 * effects (effects.c): at neutral
 * effects it must reproduce runtime/ev.c's ev_step sample by sample (also
 * its motor torque, and with the weather of vehicle_env per sample), and
 * exactly without the tables (ev_step is the kernel on one sample); and
 * each effect must move the model the way its definition says.
 * Run from the repository root (reads models/leaf2011.ini, writes
 * build/gap_test_*.ini). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gap.h"

#include "check.h"

static double parab(void *ctx, double x) { (void)ctx; return (x - 1.7) * (x - 1.7) + 3; }
static double vee(void *ctx, double x) { (void)ctx; return fabs(x - 2); }
static double bowl(void *ctx, const double *x)
{
  (void)ctx;
  return (x[0] - 1) * (x[0] - 1) + 10 * (x[1] + 2) * (x[1] + 2);
}
static double quad2(void *ctx, const double *x)
{
  (void)ctx;
  return 2 * x[0] * x[0] + 3 * x[0] * x[1] + 5 * x[1] * x[1];
}

static void test_stats(void)
{
  gap_rng r = { 42 }, r2 = { 42 };
  ASSERT(gap_rng_next(&r) == gap_rng_next(&r2));
  double s = 0, s2 = 0;
  for (int i = 0; i < 100000; i++) {
    double z = gap_rng_normal(&r);
    s += z;
    s2 += z * z;
  }
  CLOSE(s / 1e5, 0, 0.02);
  CLOSE(s2 / 1e5, 1, 0.02);

  double q[5] = { 5, 1, 4, 2, 3 };
  CLOSE(gap_quantile(q, 5, 0.5), 3, 0);
  CLOSE(gap_quantile(q, 5, 0.25), 2, 0);

  double f;
  int nev;
  CLOSE(gap_brent_min(parab, NULL, -10, 10, 1e-6, 60, &f, &nev), 1.7, 1e-4);
  CLOSE(f, 3, 1e-8);
  ASSERT(nev < 30);
  CLOSE(gap_brent_min(vee, NULL, -10, 10, 1e-6, 100, &f, &nev), 2, 1e-3);

  double x[2] = { 0, 0 }, step[2] = { 1, 1 }, lo[2] = { -5, -5 }, hi[2] = { 5, 5 };
  gap_nelder_mead(bowl, NULL, 2, x, step, lo, hi, 1e-12, 400, &f);
  CLOSE(x[0], 1, 1e-3);
  CLOSE(x[1], -2, 1e-3);
  double lo2[2] = { 2, -5 };       /* minimum outside the box: on its edge */
  x[0] = 3; x[1] = 0;
  gap_nelder_mead(bowl, NULL, 2, x, step, lo2, hi, 1e-12, 400, &f);
  CLOSE(x[0], 2, 1e-3);
  CLOSE(x[1], -2, 1e-3);

  double at[2] = { 0.3, -0.2 }, h[2] = { 0.01, 0.01 }, H[4], inv[4];
  gap_hessian(quad2, NULL, 2, at, h, quad2(NULL, at), H);
  CLOSE(H[0], 4, 1e-6);
  CLOSE(H[1], 3, 1e-6);
  CLOSE(H[3], 10, 1e-6);
  ASSERT(gap_invert_spd(2, H, inv));
  CLOSE(inv[0], 10.0 / 31, 1e-6);
  CLOSE(inv[1], -3.0 / 31, 1e-6);
  double bad[4] = { 1, 2, 2, 1 };   /* indefinite */
  ASSERT(!gap_invert_spd(2, bad, inv));

  /* time lag: b is a delayed by 2.3 samples */
  enum { N = 4000 };
  static double a[N], b[N], w[N], ar[N];
  for (int i = 0; i < N; i++)
    a[i] = sin(0.05 * i) + 0.5 * sin(0.173 * i + 1) + 0.3 * sin(0.41 * i);
  for (int i = 0; i < N; i++) {
    double t = i - 2.3;
    int j = (int)floor(t);
    double fr = t - j;
    b[i] = j < 0 ? a[0] : a[j] + fr * (a[j + 1] - a[j]);
  }
  double acc[2 * 10 + 1] = { 0 };
  gap_xcorr_accum(a, b, N, 10, 0, 0, acc);
  CLOSE(gap_xcorr_peak(acc, 10), 2.3, 0.1);

  /* autocorrelation time: white noise ~1; AR(1) with rho 0.9 ~ 19 */
  gap_rng rr = { 7 };
  double prev = 0;
  for (int i = 0; i < N; i++) {
    w[i] = gap_rng_normal(&rr);
    ar[i] = prev = 0.9 * prev + gap_rng_normal(&rr);
  }
  ASSERT(gap_autocorr_time(w, NULL, NULL, N, 100) < 1.5);
  double tau = gap_autocorr_time(ar, NULL, NULL, N, 200);
  ASSERT(tau > 12 && tau < 28);

  /* bootstrap: 2 cells, cell 0 holds a quarter of the total in every
   * sub-block but with noise; the CI must hold 0.25 and be narrow */
  enum { NS = 400 };
  static double sub[NS * 2];
  int trip_of[NS];
  for (int k = 0; k < NS; k++) {
    double u = 1 + 0.3 * gap_rng_normal(&rr);
    sub[2 * k] = 0.25 * u;
    sub[2 * k + 1] = 0.75 * (1 + 0.3 * gap_rng_normal(&rr));
    trip_of[k] = k < NS / 2 ? 0 : 1;
  }
  double clo[2], chi[2];
  gap_block_bootstrap(sub, trip_of, NS, 2, 4, 400, 0.95, 1, clo, chi);
  ASSERT(clo[0] < 0.25 && chi[0] > 0.25);
  ASSERT(chi[0] - clo[0] < 0.05);
  CLOSE(clo[0] + chi[1], 1, 1e-9);

  /* change point: mean 0 then 3 from sample 300 on, noise 1 */
  for (int i = 0; i < 1000; i++) w[i] = (i >= 300 ? 3 : 0) + gap_rng_normal(&rr);
  size_t cut[11];
  size_t ns = gap_segment(w, 1000, 20, 3 * log(1000.0), 10, cut);
  ASSERT(ns >= 2);
  int found = 0;
  for (size_t k = 1; k < ns; k++) found |= cut[k] >= 295 && cut[k] <= 305;
  ASSERT(found);
  for (int i = 0; i < 1000; i++) w[i] = gap_rng_normal(&rr);
  ASSERT(gap_segment(w, 1000, 20, 3 * 3 * log(1000.0), 10, cut) <= 2);

  float u1[3] = { 1, 0, 0 }, u2[3] = { 0, 2, 0 }, u3[3] = { -2, 0, 0 };
  CLOSE(gap_cosine(u1, u2, 3), 0, 1e-12);
  CLOSE(gap_cosine(u1, u1, 3), 1, 1e-12);
  CLOSE(gap_cosine(u1, u3, 3), -1, 1e-12);
}

/* A 2000-sample profile at 0.5 s: accelerations, cruising, braking to
 * standstill, hills; ambient from 0 to 10 degC. */
enum { NK = 2000 };
static double kt[NK], kv[NK], ka[NK], kg[NK], kamb[NK];

static void make_profile(void)
{
  for (int i = 0; i < NK; i++) {
    double t = 0.5 * i;
    kt[i] = t;
    double v = 15 + 12 * sin(t / 40) + 4 * sin(t / 7);
    if (fmod(t, 250) < 20) v *= fmod(t, 250) / 20;   /* stops */
    kv[i] = v > 0 ? v : 0;
    kg[i] = 4 * sin(t / 90);
    kamb[i] = i * 10.0 / NK;
  }
  for (int i = 0; i < NK; i++) {
    int a = i > 0 ? i - 1 : 0, b = i + 1 < NK ? i + 1 : NK - 1;
    ka[i] = (kv[b] - kv[a]) / (kt[b] - kt[a]);
  }
}

/* The profile as the kernel's trip (ev_trip_sample, the one preparation
 * of a sample), beta per sample, the vehicle's constant accessories. */
static double k_dt[NK], k_v[NK], k_a[NK], k_gc[NK], k_gs[NK], k_ad[NK], k_om[NK], k_rw[NK];
static double k_aux[NK], k_cold[NK], k_warm[NK];
static int k_rj[NK];
static void fill_trip(const ev_vehicle *v, ev_trip *k, double *beta)
{
  ev_trip z = { NK, k_dt, k_v, k_a, k_gc, k_gs, k_ad, k_om, k_rj, k_rw, beta, k_aux,
                NULL, k_cold, k_warm, NULL, 0.9, NULL, NULL, NULL };
  *k = z;
  for (int i = 0; i < NK; i++)
    ev_trip_sample(v, k, (size_t)i, kv[i], ka[i], kg[i], i + 1 < NK ? kt[i + 1] - kt[i] : 0,
                   beta[i], v->accessory_power_w, v->air_density_kg_m3);
  for (int i = 0; i < NK; i++) ev_trip_warmup(v, k, (size_t)i, kt[i] - kt[0], 0, kamb[i], 0, NAN_D);
}

static void run(const sim_model *m, const gap_aug *a, const ev_trip *k, double *pm, gap_simout *o)
{
  gap_drive(m, a, k, pm, NULL);
  gap_battery(m, a, k, pm, o);
}

static void test_kernel(void)
{
  sim_model mod;
  memset(&mod, 0, sizeof mod);
  ASSERT(vehicle_load(&mod.veh, "models/leaf2011.ini"));
  if (failures) return;
  const ev_vehicle *veh = &mod.veh.v;
  mod.tb = xmalloc(sizeof *mod.tb);
  ev_tables_init(mod.tb, veh);
  make_profile();
  static double beta[NK], pm[NK], oi[NK], ov[NK], os[NK], ovr[NK];
  static double pm2[NK], oi2[NK], ov2[NK], os2[NK], ovr2[NK];
  gap_simout o = { oi, ov, os, ovr, 0, 0, NULL }, o2 = { oi2, ov2, os2, ovr2, 0, 0, NULL };
  for (int rg = 0; rg < EV_REGEN_COUNT; rg++) {
    mod.regen = (ev_regen)rg;
    for (int i = 0; i < NK; i++)
      beta[i] = ev_regen_beta((ev_regen)rg, 0.5 + 0.4 * sin(i * 0.01));
    ev_trip k;
    fill_trip(veh, &k, beta);
    gap_aug a;
    gap_aug_neutral(veh, &a);
    run(&mod, &a, &k, pm, &o);
    /* the reference: ev_step, sample by sample; and the kernel without
     * tables, which is ev_step's arithmetic exactly */
    ev_ext x;
    ev_ext_neutral(veh, &x);
    static double ei[NK], ev[NK], es[NK], etq[NK], etg[NK], ep[NK], er[NK], ek[NK];
    static unsigned char dfl[NK], bfl[NK];
    ev_drive_out d = { pm2, etq, etg, NULL, dfl };
    ev_battery_trip_out b = { ei, ev, es, NULL, ep, er, ek, bfl, 0, 0 };
    ev_trip_drive(veh, NULL, &x, &k, &d);
    ev_trip_battery(veh, NULL, &x, &k, pm2, &b);
    ev_state st, sb;
    ev_state_init(&st, k.soc0);
    ev_state_init(&sb, k.soc0);
    ev_trip_books(veh, &x, &k, &d, &b, &sb);
    double di = 0, dv = 0, ds = 0, xi = 0, xq = 0;
    for (int i = 0; i < NK; i++) {
      ev_input in = { kv[i], ka[i], kg[i], k.dt[i], beta[i], veh->accessory_power_w };
      ev_out out;
      ev_step(veh, (ev_regen)rg, &in, &st, &out);
      di = fmax(di, fabs(out.current_a - oi[i]));
      dv = fmax(dv, fabs(out.voltage_v - ov[i]));
      ds = fmax(ds, fabs(out.soc - os[i]));
      xi = fmax(xi, fabs(out.current_a - ei[i]));
      xq = fmax(xq, fabs(out.torque_motor_nm - etq[i]));
    }
    CLOSE(di, 0, 1e-6);      /* the tables: E_oc within 1e-9 V */
    CLOSE(dv, 0, 1e-6);
    CLOSE(ds, 0, 1e-9);
    CLOSE(o.e_bat_j, st.e_battery_j, 1e-6 * fabs(st.e_battery_j));
    CLOSE(xi, 0, 0);         /* no tables: ev_step is the kernel on one sample */
    CLOSE(xq, 0, 0);
    CLOSE(sb.e_battery_j, st.e_battery_j, 0);
    CLOSE(sb.e_regen_j, st.e_regen_j, 0);
    CLOSE(sb.e_mech_brake_j, st.e_mech_brake_j, 0);
    CLOSE(sb.e_accessory_j, st.e_accessory_j, 0);
    CLOSE(sb.soc, st.soc, 0);
    ASSERT(sb.n_steps == st.n_steps && sb.n_torque_limited == st.n_torque_limited);
  }
  mod.regen = EV_REGEN_FULL;
  for (int i = 0; i < NK; i++) beta[i] = 1;
  ev_trip k;
  fill_trip(veh, &k, beta);
  gap_aug n, a;
  gap_aug_neutral(veh, &n);
  run(&mod, &n, &k, pm, &o);
  double e0 = o.e_int_j, dur = kt[NK - 1] - kt[0];
  /* at the terminals, V I is the requested power exactly */
  double et = o.e_bat_j;
  /* aux_load: +1000 W for the trip, plus a little battery loss */
  a = n;
  a.p[GAP_E_AUX_LOAD][0] = 1000;
  run(&mod, &a, &k, pm2, &o2);
  CLOSE(o2.e_bat_j - et, 1000 * dur, 1e-6 * dur);
  ASSERT(o2.e_int_j - e0 > 1000 * dur && o2.e_int_j - e0 < 1050 * dur);
  /* aux_temperature: 50 W/degC below 18 degC, ambient 0..10 */
  a = n;
  a.p[GAP_E_AUX_TEMP][0] = 50;
  run(&mod, &a, &k, pm2, &o2);
  ASSERT(o2.e_int_j - e0 > 50 * 13 * dur * 0.95 && o2.e_int_j - e0 < 50 * 13 * dur * 1.1);
  /* its warm-up: 100 W/degC decaying from the start with 300 s */
  a = n;
  a.p[GAP_E_AUX_TEMP][1] = 100;
  run(&mod, &a, &k, pm2, &o2);
  double ew = 0;
  for (int i = 0; i < NK; i++)
    ew += 100 * fmax(0, 18 - kamb[i]) * exp(-(kt[i] - kt[0]) / 300) * k.dt[i];
  ASSERT(ew > 0 && fabs(o2.e_bat_j - et - ew) < 1e-6 * ew);
  /* mass, rolling, drag, grade up, motor efficiency down: more energy */
  int more[] = { GAP_E_MASS, GAP_E_ROLLING, GAP_E_DRAG, GAP_E_GRADE, GAP_E_MOTOR_EFF };
  double val[] = { 200, 1.3, 1.2, 0.5, 0.9 };
  for (int j = 0; j < 5; j++) {
    a = n;
    a.p[more[j]][0] = val[j];
    run(&mod, &a, &k, pm2, &o2);
    ASSERT(o2.e_int_j > e0 * 1.01);
  }
  /* regen_power_cap: no sample regenerates more than the cap */
  a = n;
  a.p[GAP_E_REGEN_CAP][0] = 8000;
  run(&mod, &a, &k, pm2, &o2);
  double mn = 0, mn0 = 0;
  for (int i = 0; i < NK; i++) { mn = fmin(mn, pm2[i]); mn0 = fmin(mn0, pm[i]); }
  ASSERT(mn0 < -8000);
  CLOSE(mn, -8000, 1e-9);
  /* regen_cutoff_speed: nothing regenerated at or below the cutoff */
  a = n;
  a.p[GAP_E_REGEN_CUTOFF][0] = 30;
  a.p[GAP_E_REGEN_CUTOFF][1] = 5;
  run(&mod, &a, &k, pm2, &o2);
  int bad = 0;
  for (int i = 0; i < NK; i++) bad += kv[i] * 3.6 <= 30 && pm2[i] < 0;
  ASSERT(bad == 0);
  ASSERT(o2.e_int_j > e0);
  /* battery_resistance: more loss; capacity: the SOC moves faster */
  a = n;
  a.p[GAP_E_BATTERY_R][0] = 2;
  run(&mod, &a, &k, pm2, &o2);
  ASSERT(o2.e_int_j > e0 * 1.001);
  CLOSE(o2.e_bat_j, et, 1e-6 * fabs(et));
  a = n;
  a.p[GAP_E_CAPACITY][0] = veh->capacity_ah / 2;
  run(&mod, &a, &k, pm2, &o2);
  CLOSE((k.soc0 - os2[NK - 1]) / (k.soc0 - os[NK - 1]), 2, 0.05);
  /* a full battery: braking at 20 kW from 99.9 %, the SOC reaches 100 %
   * and stays there, and the battery takes only what the accessories use
   * (issue 15 #6) */
  {
    static double ei[NK], ev[NK], es[NK], ep[NK], er[NK], ek[NK];
    static unsigned char bfl[NK];
    ev_ext x;
    ev_ext_neutral(veh, &x);
    ev_battery_trip_out b = { ei, ev, es, NULL, ep, er, ek, bfl, 0, 0 };
    for (int i = 0; i < NK; i++) pm2[i] = -20000;
    k.soc0 = 0.999;
    ev_trip_battery(veh, mod.tb, &x, &k, pm2, &b);
    double smax = 0;
    int nfull = 0, badkeep = 0;
    for (int i = 0; i < NK; i++) {
      smax = fmax(smax, es[i]);
      if (bfl[i] & EV_FLAG_BATTERY_FULL) {
        nfull++;
        /* what is kept feeds the accessories: P = 0 at the terminals */
        badkeep += !(ek[i] >= 0 && ek[i] < 1) ||
                   fabs(ek[i] * 20000 - veh->accessory_power_w) > 1e-6 * 20000 + fabs(ep[i]);
      }
    }
    ASSERT(smax <= 1 + 1e-12);
    ASSERT(nfull > NK / 2);
    ASSERT(badkeep == 0);
    k.soc0 = 0.9;
  }
  /* the effect list parser */
  a = n;
  ASSERT(gap_aug_parse(veh, "aux_load=500,regen_cutoff_speed=8:3", &a, "test"));
  CLOSE(a.p[GAP_E_AUX_LOAD][0], 500, 0);
  CLOSE(a.p[GAP_E_REGEN_CUTOFF][1], 3, 0);
  bool q = diag_quiet_set(true);
  ASSERT(!gap_aug_parse(veh, "warp_drive=1", &a, "test"));
  ASSERT(!gap_aug_parse(veh, "drag=fast", &a, "test"));
  ASSERT(!gap_aug_parse(veh, "capacity=-3", &a, "test"));
  ASSERT(!gap_aug_parse(veh, "aux_load=1:2", &a, "test"));
  ASSERT(!gap_aug_parse(veh, "mass=10,mass=20", &a, "test"));
  diag_quiet_set(q);
  /* the OCV table against the formula */
  double emax = 0;
  for (double sc = 0.03; sc < 0.99; sc += 0.000123)
    emax = fmax(emax, fabs(ev_tables_ocv(mod.tb, veh, sc) - ev_ocv(veh, sc)));
  ASSERT(emax < 1e-7);
  free(mod.tb);
  vehicle_free(&mod.veh);
}

/* models/leaf2011.ini with extra lines after [vehicle] and [environment],
 * written to path (under build/: the map is named from there). */
static void write_ini(const char *path, const char *veh_extra, const char *env_extra)
{
  FILE *in = fopen("models/leaf2011.ini", "r"), *out = fopen(path, "w");
  char line[512];
  ASSERT(in && out);
  if (!in || !out) { if (in) fclose(in); if (out) fclose(out); return; }
  while (fgets(line, sizeof line, in)) {
    if (strncmp(line, "efficiency_map", 14) == 0) {
      const char *eq = strchr(line, '=');
      fprintf(out, "efficiency_map = ../models/%s", eq + 1 + strspn(eq + 1, " "));
      continue;
    }
    fputs(line, out);
    if (strncmp(line, "[vehicle]", 9) == 0) fputs(veh_extra, out);
    if (strncmp(line, "[environment]", 13) == 0) fputs(env_extra, out);
  }
  fclose(in);
  ASSERT(fclose(out) == 0);
}

/* The weather keys: loading, bad values, vehicle_env against hand values,
 * and the kernel with per-sample weather and torque against ev_step. */
static void test_weather(void)
{
  const char *p = "build/gap_test_weather.ini";
  vehicle veh;
  write_ini(p, "rolling_resistance_temp_coeff = 0.008\n",
            "air_density_from_ambient = true\nair_pressure_pa = 101325\n");
  ASSERT(vehicle_load(&veh, p));
  if (failures) return;
  ASSERT(vehicle_env_varies(&veh));
  double rho, crr, crr25 = veh.v.rolling_resistance;
  vehicle_env(&veh, 0, &rho, &crr);
  CLOSE(rho, 101325 / (287.05 * 273.15), 1e-12);        /* 1.29228 kg/m^3 */
  CLOSE(crr, crr25 / (1 - 0.008 * 25), 1e-15);          /* +25 % at 0 degC */
  vehicle_env(&veh, 25, &rho, &crr);
  CLOSE(crr, crr25, 1e-15);
  vehicle_env(&veh, NAN_D, &rho, &crr);               /* not measured */
  CLOSE(rho, veh.v.air_density_kg_m3, 0);
  CLOSE(crr, crr25, 0);
  double rho40;
  vehicle_env(&veh, -40, &rho40, &crr);
  vehicle_env(&veh, -300, &rho, &crr);                  /* clamped */
  CLOSE(rho, rho40, 0);

  /* the kernel with the weather of a 0..10 degC ramp, and its torque */
  sim_model mod;
  memset(&mod, 0, sizeof mod);
  mod.veh = veh;
  mod.regen = EV_REGEN_FULL;
  mod.tb = xmalloc(sizeof *mod.tb);
  ev_tables_init(mod.tb, &veh.v);
  make_profile();
  static double beta[NK], pm[NK], tq[NK], rr[NK], oi[NK], ov[NK], os[NK], ovr[NK];
  gap_simout o = { oi, ov, os, ovr, 0, 0, NULL };
  for (int i = 0; i < NK; i++) beta[i] = 1;
  ev_trip k;
  fill_trip(&veh.v, &k, beta);
  k.rr = rr;
  for (int i = 0; i < NK; i++) {
    vehicle_env(&veh, kamb[i], &rho, &crr);
    k.ad[i] = 0.5 * rho * kv[i] * kv[i];
    rr[i] = crr / crr25;
  }
  gap_aug a;
  gap_aug_neutral(&veh.v, &a);
  gap_drive(&mod, &a, &k, pm, tq);
  gap_battery(&mod, &a, &k, pm, &o);
  ev_state st;
  ev_state_init(&st, k.soc0);
  ev_vehicle vw = veh.v;
  double di = 0, dq = 0;
  for (int i = 0; i < NK; i++) {
    vehicle_env(&veh, kamb[i], &vw.air_density_kg_m3, &vw.rolling_resistance);
    ev_input in = { kv[i], ka[i], kg[i], k.dt[i], 1, veh.v.accessory_power_w };
    ev_out out;
    ev_step(&vw, EV_REGEN_FULL, &in, &st, &out);
    di = fmax(di, fabs(out.current_a - oi[i]));
    dq = fmax(dq, fabs(out.torque_motor_nm - tq[i]));
  }
  CLOSE(di, 0, 1e-6);
  CLOSE(dq, 0, 1e-9);
  /* colder air and tyres take more energy than the INI's constants */
  double e_weather = o.e_int_j;
  k.rr = NULL;
  for (int i = 0; i < NK; i++) k.ad[i] = 0.5 * veh.v.air_density_kg_m3 * kv[i] * kv[i];
  gap_drive(&mod, &a, &k, pm, NULL);
  gap_battery(&mod, &a, &k, pm, &o);
  ASSERT(e_weather > o.e_int_j * 1.01);
  /* a regeneration cap caps the torque with the power (at the efficiency
   * of the uncapped torque) */
  static double tq0[NK];
  gap_drive(&mod, &a, &k, pm, tq0);
  a.p[GAP_E_REGEN_CAP][0] = 8000;
  gap_drive(&mod, &a, &k, pm, tq);
  int bad = 0, capped = 0;
  for (int i = 0; i < NK; i++)
    if (pm[i] <= -8000 + 1e-9) {
      capped++;
      double eta = ev_motor_efficiency(&veh.v, tq0[i], k.omega[i] * EV_RPM_PER_RAD_S);
      bad += fabs(tq[i] * k.omega[i] * eta + 8000) > 1e-6 * 8000 || tq[i] < tq0[i] || tq[i] >= 0;
    } else {
      bad += tq[i] != tq0[i];
    }
  ASSERT(capped > 0);
  ASSERT(bad == 0);
  free(mod.tb);
  vehicle_free(&veh);

  /* bad weather keys are errors at their line */
  bool q = diag_quiet_set(true);
  write_ini(p, "", "air_density_from_ambient = yes\n");
  ASSERT(!vehicle_load(&veh, p));
  vehicle_free(&veh);
  write_ini(p, "", "air_pressure_pa = 5000\n");
  ASSERT(!vehicle_load(&veh, p));
  vehicle_free(&veh);
  write_ini(p, "rolling_resistance_temp_coeff = 0.02\n", "");
  ASSERT(!vehicle_load(&veh, p));
  vehicle_free(&veh);
  write_ini(p, "", "");   /* without the keys: constants, as before */
  ASSERT(vehicle_load(&veh, p));
  ASSERT(!vehicle_env_varies(&veh));
  vehicle_free(&veh);
  diag_quiet_set(q);
  remove(p);
}

/* A generating-side map (efficiency_map_regen): braking samples take
 * their efficiency from it, traction ones from the traction map, in the
 * kernel with and without tables and in ev_step alike; its rpm cell is
 * found from the speed when its grid differs from the traction map's. */
static void test_regen_map(void)
{
  static vehicle veh;
  ASSERT(vehicle_load(&veh, "models/leaf2011.ini"));
  if (failures) return;
  ev_vehicle *v = &veh.v;
  for (int grid = 0; grid < 2; grid++) {
    v->has_map_regen = 1;
    v->map_regen = v->map;
    for (int i = 0; i < v->map.n_torque; i++)
      for (int j = 0; j < v->map.n_rpm; j++) v->map_regen.eff[i][j] = 0.8 * v->map.eff[i][j];
    if (grid)   /* another rpm grid: every column 7 % further out */
      for (int j = 1; j < v->map.n_rpm; j++) v->map_regen.rpm[j] = 1.07 * v->map.rpm[j];
    ASSERT(ev_vehicle_check(v) == EV_CHECK_OK);
    ev_tables *tb = xmalloc(sizeof *tb);
    ev_tables_init(tb, v);
    ASSERT(tb->regen_same_rpm == !grid);
    make_profile();
    static double beta[NK], pm[NK], pm0[NK], eta[NK], eta0[NK], tq[NK];
    for (int i = 0; i < NK; i++) beta[i] = 1;
    ev_trip k;
    fill_trip(v, &k, beta);
    ev_ext x;
    ev_ext_neutral(v, &x);
    ev_drive_out d = { pm, tq, NULL, eta, NULL }, d0 = { pm0, NULL, NULL, eta0, NULL };
    ev_trip_drive(v, tb, &x, &k, &d);
    ev_trip_drive(v, NULL, &x, &k, &d0);
    int nb = 0, bad = 0, bad0 = 0;
    double worst = 0;
    ev_state st;
    ev_state_init(&st, 0.9);
    for (int i = 0; i < NK; i++) {
      double rpm = k.omega[i] * EV_RPM_PER_RAD_S;
      double want = ev_motor_efficiency(v, tq[i], rpm);
      bad += fabs(eta[i] - want) > 1e-12;
      bad0 += eta0[i] != eta[i];
      if (tq[i] < 0) {
        nb++;
        v->has_map_regen = 0;
        worst = fmax(worst, fabs(eta[i] / ev_motor_efficiency(v, tq[i], rpm) - 0.8));
        v->has_map_regen = 1;
      }
      ev_input in = { kv[i], ka[i], kg[i], k.dt[i], 1, v->accessory_power_w };
      ev_out out;
      ev_step(v, EV_REGEN_FULL, &in, &st, &out);
      bad0 += out.motor_efficiency != eta0[i];
    }
    ASSERT(nb > NK / 10);
    ASSERT(bad == 0);
    ASSERT(bad0 == 0);
    if (!grid) CLOSE(worst, 0, 1e-12);   /* the same grid: exactly 0.8 x the traction map */
    else ASSERT(worst > 1e-6 && worst < 0.1);
    free(tb);
  }
  vehicle_free(&veh);
}

int main(void)
{
  test_stats();
  test_kernel();
  test_weather();
  test_regen_map();
  return check_summary("gap_test");
}
