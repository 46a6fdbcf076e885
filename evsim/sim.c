/* sim.c: the one simulation path of evsim (see evsim.h): the model, the
 * preparation of a trip for runtime/ev_trip.h's kernel, a run with every
 * per-sample output and the books, and the comparison with what the log
 * measured.  run, compare, gap and synth all come through here.
 *
 * Each log row is one sample whose inputs are held until the next row
 * (dt_i = t_(i+1) - t_i, the last row 0): the paper's rectangle rule.  So
 * the simulated SOC printed at row i is the SOC at t_i, which is what the
 * log's soc_pct at row i is compared with, and the measured energies of
 * eq 18-20 are summed with the same weights as the simulated ones.
 *
 * The accessory power of a sample is the log's aux_w plus the vehicle's
 * accessory_base_w when the log has aux_w, else accessory_power_w.  With
 * the vehicle's weather keys and an ambient_c channel, the air density and
 * rolling resistance of each sample come from the ambient temperature
 * (vehicle_env); a missing ambient sample holds the last one seen (leading
 * ones take the first).
 */
#include "evsim.h"

#include <stdlib.h>
#include <string.h>

bool sim_model_open(sim_model *m, const trip_setup *s) {
  memset(m, 0, sizeof *m);
  m->regen = s->regen;
  if (!vehicle_load(&m->veh, s->vehicle)) {
    sim_model_close(m);
    return false;
  }
  if (m->regen == EV_REGEN_FUZZY && !beta_open(&m->beta, s->fis)) {
    sim_model_close(m);
    return false;
  }
  m->tb = xmalloc(sizeof *m->tb);
  ev_tables_init(m->tb, &m->veh.v);
  return true;
}

void sim_model_close(sim_model *m) {
  if (m->beta.fn)
    beta_close(&m->beta);
  if (m->veh.path)
    vehicle_free(&m->veh);
  free(m->tb);
  memset(m, 0, sizeof *m);
}

/* ---- preparation ------------------------------------------------------ */

static double first_finite(const double *x, size_t n) {
  for (size_t i = 0; x && i < n; i++)
    if (isfinite(x[i]))
      return x[i];
  return NAN_D;
}

/* x clamped to [lo, hi] (non-finite: 0), noting a change in *bad: the input
 * limits of ev_step (runtime/ev.h), so extreme values cannot overflow */
static double limit(double x, double lo, double hi, bool *bad) {
  if (!isfinite(x)) {
    *bad = true;
    return 0;
  }
  if (x < lo || x > hi)
    *bad = true;
  return x < lo ? lo : x > hi ? hi : x;
}

void sim_prepare(sim_trip *s, const sim_model *m, const trip *t, double soc0_pct,
                 sim_beta_where where) {
  const vehicle *veh = &m->veh;
  const ev_vehicle *v = &veh->v;
  const double *time = t->ch[CH_TIME], *aux = t->ch[CH_AUX], *ms = t->ch[CH_SOC];
  size_t n = t->n;
  ev_trip *k = &s->k;
  memset(s, 0, sizeof *s);
  s->t = t;
  k->n = n;
  k->dt = xmalloc_d(n), k->v = xmalloc_d(n), k->a = xmalloc_d(n), k->gc = xmalloc_d(n);
  k->gs = xmalloc_d(n), k->ad = xmalloc_d(n), k->omega = xmalloc_d(n), k->rw = xmalloc_d(n);
  k->beta = xmalloc_d(n), k->aux = xmalloc_d(n);
  k->rj = xmalloc((n ? n : 1) * sizeof *k->rj);
  if (isfinite(first_finite(t->ch[CH_AMBIENT], n))) {
    double amb = first_finite(t->ch[CH_AMBIENT], n);
    s->amb = xmalloc_d(n);
    for (size_t i = 0; i < n; i++) {
      if (isfinite(t->ch[CH_AMBIENT][i]))
        amb = t->ch[CH_AMBIENT][i];
      s->amb[i] = amb;
    }
    k->cold = xmalloc_d(n), k->warm = xmalloc_d(n);
    ev_trip_cabin(k, s->amb, time);
    /* the weather of each sample: rho in k->ad, the rolling resistance as
     * a factor on the INI's */
    if (vehicle_env_varies(veh))
      k->rr = xmalloc_d(n);
  }
  for (size_t i = 0; i < n; i++) {
    bool bad = false;
    double sp = limit(t->ch[CH_SPEED][i] / EV_KMH_PER_MS, 0, EV_SPEED_MAX, &bad);
    double a = limit(t->accel[i], -EV_ACCEL_MAX, EV_ACCEL_MAX, &bad);
    double grade = limit(t->grade[i], -EV_GRADE_MAX, EV_GRADE_MAX, &bad);
    double dt = limit(i + 1 < n ? time[i + 1] - time[i] : 0, 0, EV_DT_MAX, &bad);
    double acc = limit(aux ? aux[i] + veh->accessory_base_w : v->accessory_power_w, 0,
                       EV_AUX_MAX, &bad);
    double rho = v->air_density_kg_m3;
    if (k->rr) {
      double crr;
      vehicle_env(veh, s->amb[i], &rho, &crr);
      k->rr[i] = v->rolling_resistance > 0 ? crr / v->rolling_resistance : 1;
    }
    ev_trip_sample(v, k, i, sp, a, grade, dt, ev_regen_beta(m->regen, 1), acc, rho);
    s->n_bad += bad;
  }
  if (m->regen == EV_REGEN_FUZZY) {
    /* F_te < 0 (so tau_g < 0, eq 3) needs a < 0 or a downhill; the model
     * as it is brakes where eq 1 says so */
    double *f = NULL;
    ev_ext x;
    if (where == SIM_BETA_BRAKING) {
      f = xmalloc_d(n);
      ev_ext_neutral(v, &x);
      ev_trip_force(v, &x, k, f);
    }
    for (size_t i = 0; i < n; i++) {
      double a = k->a[i], grade = t->grade[i], beta = 1;   /* grade: within +-30 % */
      if ((a < 0 || grade < 0) && (!f || f[i] < 0))
        beta = m->beta.fn(m->beta.ctx, ev_accel_g(v, a), t->jerk[i], grade);
      k->beta[i] = beta > 0 ? (beta < 1 ? beta : 1) : 0; /* NaN: 0 */
    }
    free(f);
  }
  if (isfinite(soc0_pct)) {
    s->soc0_from = "--soc0";
  } else if (isfinite(first_finite(ms, n))) {
    soc0_pct = first_finite(ms, n);
    s->soc0_from = "the log";
  } else {
    soc0_pct = SIM_SOC0_DEFAULT_PCT;
    s->soc0_from = "default, no soc_pct in the log; --soc0 sets it";
  }
  s->soc0_pct = soc0_pct;
  k->soc0 = soc0_pct / 100;
}

void sim_trip_free(sim_trip *s) {
  ev_trip *k = &s->k;
  free(k->dt), free(k->v), free(k->a), free(k->gc), free(k->gs), free(k->ad);
  free(k->omega), free(k->rj), free(k->rw), free(k->beta), free(k->aux);
  free(k->rr), free(k->cold), free(k->warm);
  free(s->amb);
  memset(s, 0, sizeof *s);
}

/* ---- comparison ------------------------------------------------------- */

void sim_compare(const sim_meas *ms, const double *i, const double *v, const double *soc,
                 sim_metrics *r) {
  double se_in = 0, se_soc = 0, se_s = 0, se_r = 0, se_b = 0;
  double ms_j = 0, mr_j = 0, mb_j = 0, ss_j = 0, sr_j = 0, sb_j = 0;
  memset(r, 0, sizeof *r);
  r->soc_end_error_pp = r->soc_meas_final_pct = NAN_D;
  for (size_t k = 0; k < ms->n; k++) {
    double mi = ms->i ? ms->i[k] : NAN_D, mv = ms->v ? ms->v[k] : NAN_D;
    if (isfinite(mi)) {
      double d = i[k] - mi;
      r->sse_current += d * d;
      r->n_cur++;
      if (mi < 0) {
        se_in += d * d;
        r->n_cur_neg++;
      }
    }
    if (ms->soc && isfinite(ms->soc[k])) {
      double d = soc[k] - ms->soc[k];
      se_soc += d * d;
      r->n_soc++;
      r->soc_end_error_pp = 100 * d;
      r->soc_meas_final_pct = 100 * ms->soc[k];
    }
    /* Table 6: measured eq 18-20 and the MSE of the cumulative curves,
     * the simulated ones summed over the same samples */
    if (ms->i && ms->v) {
      if (isfinite(mi) && isfinite(mv)) {
        double pm = mi * mv * ms->dt[k], ps = i[k] * v[k] * ms->dt[k];
        if (mi > 0)
          ms_j += pm;
        else
          mr_j -= pm;
        if (i[k] > 0)
          ss_j += ps;
        else
          sr_j -= ps;
        mb_j += pm;
        sb_j += ps;
      }
      double ds = (ss_j - ms_j) / EV_J_PER_KWH, dr = (sr_j - mr_j) / EV_J_PER_KWH;
      double db = (sb_j - mb_j) / EV_J_PER_KWH;
      se_s += ds * ds, se_r += dr * dr, se_b += db * db;
      r->n_energy++;
    }
  }
  r->mse_current_all = r->n_cur ? r->sse_current / (double)r->n_cur : NAN_D;
  r->rmse_current = sqrt(r->mse_current_all);
  r->mse_current_neg = r->n_cur_neg ? se_in / (double)r->n_cur_neg : NAN_D;
  r->mse_soc = r->n_soc ? se_soc / (double)r->n_soc : NAN_D;
  r->m_supplied_j = r->n_energy ? ms_j : NAN_D;
  r->m_recovered_j = r->n_energy ? mr_j : NAN_D;
  r->m_battery_j = r->n_energy ? mb_j : NAN_D;
  r->s_supplied_j = r->n_energy ? ss_j : NAN_D;
  r->s_recovered_j = r->n_energy ? sr_j : NAN_D;
  r->s_battery_j = r->n_energy ? sb_j : NAN_D;
  r->mse_e_supplied = r->n_energy ? se_s / (double)r->n_energy : NAN_D;
  r->mse_e_recovered = r->n_energy ? se_r / (double)r->n_energy : NAN_D;
  r->mse_e_battery = r->n_energy ? se_b / (double)r->n_energy : NAN_D;
  r->energy_error_pct = r->n_energy && mb_j != 0 ? 100 * (mb_j - sb_j) / fabs(mb_j) : NAN_D;
}

/* ---- a run ------------------------------------------------------------ */

void sim_run(const sim_model *m, const sim_trip *s, sample *out, run_totals *tot) {
  const trip *t = s->t;
  const ev_trip *k = &s->k;
  const ev_vehicle *v = &m->veh.v;
  size_t n = k->n;
  double *buf = xmalloc_d(11 * n), beta_sum = 0;
  unsigned char *fl = xmalloc(2 * (n ? n : 1));
  ev_drive_out d = {buf, buf + n, buf + 2 * n, buf + 3 * n, fl};
  ev_battery_trip_out b = {buf + 4 * n, buf + 5 * n, buf + 6 * n, NULL, buf + 7 * n,
                           buf + 8 * n, buf + 9 * n, fl + n, 0, 0};
  double *soc_frac = buf + 10 * n;
  ev_ext x;
  ev_ext_neutral(v, &x);
  ev_trip_drive(v, m->tb, &x, k, &d);
  ev_trip_battery(v, m->tb, &x, k, d.pm, &b);

  memset(tot, 0, sizeof *tot);
  tot->regen = m->regen;
  tot->soc0 = k->soc0;
  tot->soc0_from = s->soc0_from;
  ev_state_init(&tot->st, k->soc0);
  ev_trip_books(v, &x, k, &d, &b, &tot->st);
  tot->st.n_bad_inputs = s->n_bad;
  for (size_t i = 0; i < n; i++) {
    bool braking = d.tg[i] < 0;
    double req = braking ? d.tq[i] * b.keep[i] : d.tq[i];
    if (braking) {
      beta_sum += k->beta[i];
      tot->n_braking++;
    }
    if (out) {
      sample *o = &out[i];
      o->time_s = t->ch[CH_TIME][i];
      o->distance_m = t->dist_m[i];
      o->speed_kmh = t->ch[CH_SPEED][i];
      o->accel_ms2 = t->accel[i];
      o->jerk_ms3 = t->jerk[i];
      o->grade_pct = t->grade[i];
      o->beta = braking ? k->beta[i] : NAN_D;
      o->torque_gearbox_nm = d.tg[i];
      o->torque_motor_nm = req;
      o->torque_mech_nm = braking ? d.tg[i] - req : 0;
      o->motor_efficiency = d.eta[i];
      o->power_w = b.p[i];
      o->current_a = b.i[i];
      o->voltage_v = b.v[i];
      o->soc_pct = 100 * b.soc[i];
    }
    soc_frac[i] = t->ch[CH_SOC] ? t->ch[CH_SOC][i] / 100 : NAN_D;
  }
  tot->beta_mean = tot->n_braking ? beta_sum / (double)tot->n_braking : NAN_D;
  {
    sim_meas ms = {n, k->dt, t->ch[CH_CURRENT], t->ch[CH_VOLTAGE],
                   t->ch[CH_SOC] ? soc_frac : NULL};
    sim_compare(&ms, b.i, b.v, b.soc, &tot->m);
  }
  free(buf);
  free(fl);
}

/* A log's accessory channel is suspect when it claims more of the battery
 * than a moving car can spare (TripA06: heating 4.7 of 5.0 kWh at 30 degC),
 * or more than the battery gives at standstill. */
void sim_check_aux(const vehicle *veh, const trip *t) {
  const double *aux = t->ch[CH_AUX], *mi = t->ch[CH_CURRENT], *mv = t->ch[CH_VOLTAGE];
  const double *time = t->ch[CH_TIME];
  double e_aux = 0, e_bat = 0;
  size_t nstill = 0, nover = 0;
  if (!aux || !mi || !mv)
    return;
  for (size_t i = 0; i + 1 < t->n; i++) {
    double dt = time[i + 1] - time[i], a = aux[i] + veh->accessory_base_w, p;
    if (!isfinite(mi[i]) || !isfinite(mv[i]))
      continue;
    p = mi[i] * mv[i];
    e_aux += a * dt;
    e_bat += p * dt;
    if (t->ch[CH_SPEED][i] == 0) {
      nstill++;
      nover += a > p + 500;
    }
  }
  if (e_bat > 0 && e_aux > 0.6 * e_bat && t->dist_m[t->n - 1] > 1000)
    diag_warning(t->path, 0, "accessory power (aux_w + accessory_base_w) is %.0f %% of the "
                 "measured battery energy (%.2f of %.2f kWh) over %.1f km: the accessory "
                 "channel looks implausible", 100 * e_aux / e_bat, e_aux / EV_J_PER_KWH,
                 e_bat / EV_J_PER_KWH, t->dist_m[t->n - 1] / 1000);
  else if (nstill >= 100 && nover > nstill / 2)
    diag_warning(t->path, 0, "at standstill the accessory power exceeds the measured battery "
                 "power by more than 500 W on %zu of %zu samples: the accessory channel "
                 "looks implausible", nover, nstill);
}
