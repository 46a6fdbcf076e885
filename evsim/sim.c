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
 * ones take the first), and so does a missing battery temperature.  The
 * temperature extensions (the cabin, the drivetrain's and tyres' warm-up,
 * the battery's resistance over its temperature: ev_trip_warmup) run from
 * the log's first sample, time and distance alike.  The drivetrain and
 * the tyres start at the pack's first logged temperature where the log
 * has battery_c: all soak toward the ambient while the car is parked, and
 * only the pack is measured, so a trip that starts warm (right after
 * another: TripB13, 20 degC at 6 degC ambient) is not taken for a cold
 * start; else at the ambient.  With the vehicle's
 * [log] current_lag_s the measured current and voltage are compared at
 * t + lag (sim_shift), as gap's time_lag effect does.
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

/* Does eq 5 read sample j's beta (sample i0 + j of t)?  Braking needs a
 * < 0 or a downhill; SIM_BETA_BRAKING asks only where the vehicle as it is
 * brakes (force: F_te of eq 1). */
static bool beta_asked(const trip *t, size_t i0, const ev_trip *k, size_t j,
                       sim_beta_where where, const double *force) {
  return (k->a[j] < 0 || t->grade[i0 + j] < 0) && (where != SIM_BETA_BRAKING || force[j] < 0);
}

/* The signals of sample j that come from the log and the drive (fis.c;
 * the state ones are state_beta's): what the kernel simulates, the grade
 * as derived (within +-30 %), the power of the vehicle as it is. */
static void fis_inputs(const sim_model *m, const trip *t, size_t i0, const ev_trip *k, size_t j,
                       const double *force, double sig[SIG_COUNT]) {
  sig[SIG_A] = ev_accel_g(&m->veh.v, k->a[j]);
  sig[SIG_JERK] = t->jerk[i0 + j];
  sig[SIG_INCLINATION] = t->grade[i0 + j];
  sig[SIG_SPEED] = k->v[j] * EV_KMH_PER_MS;
  sig[SIG_POWER] = force ? force[j] * k->v[j] / 1000 : NAN_D;
  sig[SIG_SOC] = sig[SIG_BATTERY_POWER] = NAN_D;
}

/* The last ambient and battery temperatures seen, carried from one piece
 * of a trip to the next. */
typedef struct {
  double amb, bat, bat0;
} held;

static held held_start(const trip *t) {
  held h = {first_finite(t->ch[CH_AMBIENT], t->n), first_finite(t->ch[CH_BATTERY_C], t->n), 0};
  h.bat0 = h.bat;
  return h;
}

/* The preparation of samples i0 .. i0 + n - 1 of t into k's arrays (from
 * index 0; k->n = n): the one place a log's sample becomes the kernel's.
 * amb (n, or NULL when the log has no ambient) receives the ambient, the
 * last one seen carried in *h from one call to the next, and likewise the
 * battery temperature; k->rr, cold, warm, dw, tw and bt are filled when
 * they are not NULL.  Returns the number of samples clamped to the
 * model's input limits. */
static size_t fill(const sim_model *m, const trip *t, size_t i0, size_t n, ev_trip *k,
                   double *amb, held *h, sim_beta_where where, double *force) {
  const vehicle *veh = &m->veh;
  const ev_vehicle *v = &veh->v;
  const double *time = t->ch[CH_TIME], *aux = t->ch[CH_AUX], *ch_amb = t->ch[CH_AMBIENT];
  const double *ch_bat = t->ch[CH_BATTERY_C];
  size_t nbad = 0;
  k->n = n;
  for (size_t j = 0; j < n; j++) {
    size_t i = i0 + j;
    bool bad = false;
    double sp = limit(t->ch[CH_SPEED][i] / EV_KMH_PER_MS, 0, EV_SPEED_MAX, &bad);
    double a = limit(t->accel[i], -EV_ACCEL_MAX, EV_ACCEL_MAX, &bad);
    double grade = limit(t->grade[i], -EV_GRADE_MAX, EV_GRADE_MAX, &bad);
    double dt = limit(i + 1 < t->n ? time[i + 1] - time[i] : 0, 0, EV_DT_MAX, &bad);
    double acc = limit(aux ? aux[i] + veh->accessory_base_w : v->accessory_power_w, 0,
                       EV_AUX_MAX, &bad);
    double rho = v->air_density_kg_m3;
    if (amb) {
      if (isfinite(ch_amb[i]))
        h->amb = ch_amb[i];
      amb[j] = h->amb;
    }
    if (ch_bat && isfinite(ch_bat[i]))
      h->bat = ch_bat[i];
    if (k->rr) {
      double crr;
      vehicle_env(veh, amb[j], &rho, &crr);
      k->rr[j] = v->rolling_resistance > 0 ? crr / v->rolling_resistance : 1;
    }
    ev_trip_sample(v, k, j, sp, a, grade, dt, ev_regen_beta(m->regen, 1), acc, rho);
    /* the warm-up terms run from the log's start */
    ev_trip_warmup(v, k, j, time[i] - time[0], t->dist_m[i], amb ? amb[j] : 0, h->bat, h->bat0);
    nbad += bad;
  }
  if (m->regen == EV_REGEN_FUZZY) {
    /* F_te < 0 (so tau_g < 0, eq 3) needs a < 0 or a downhill; the model
     * as it is brakes where eq 1 says so (force: n scratch values, also
     * the power signal).  A FIS that reads the simulated state gets its
     * beta later, in order (state_beta). */
    bool state = (m->beta.need & SIG_STATE_BITS) != 0;
    if (force) {
      ev_ext x;
      ev_ext_neutral(v, &x);
      ev_trip_force(v, &x, k, force);
    }
    for (size_t j = 0; j < n; j++) {
      double beta = 1, sig[SIG_COUNT];
      if (!state && beta_asked(t, i0, k, j, where, force)) {
        fis_inputs(m, t, i0, k, j, force, sig);
        beta = m->beta.fn(m->beta.ctx, sig);
      }
      k->beta[j] = beta > 0 ? (beta < 1 ? beta : 1) : 0; /* NaN: 0 */
    }
  }
  return nbad;
}

/* A FIS that reads the simulated state: beta sample by sample as the
 * kernel reaches it (ev_trip_run's hook), on samples i0 .. of t. */
typedef struct {
  const sim_model *m;
  const trip *t;
  size_t i0;
  const ev_trip *k;
  sim_beta_where where;
  const double *force;
  double p_first;          /* the battery power before sample i0 (W)       */
} state_ctx;

static double state_beta(void *ctx, size_t j, double soc, double p_prev_w) {
  const state_ctx *c = ctx;
  double sig[SIG_COUNT];
  if (!beta_asked(c->t, c->i0, c->k, j, c->where, c->force))
    return 1;
  fis_inputs(c->m, c->t, c->i0, c->k, j, c->force, sig);
  sig[SIG_SOC] = 100 * soc;
  sig[SIG_BATTERY_POWER] = (j == 0 ? c->p_first : p_prev_w) / 1000;
  return c->m->beta.fn(c->m->beta.ctx, sig);
}

/* Does the FIS need F_te for its signals? */
static bool need_force(const sim_model *m) {
  return (m->beta.need & (SIG_DRIVE_BITS | SIG_STATE_BITS)) != 0;
}

/* The initial SOC, and where it came from. */
static double soc0_of(const trip *t, double soc0_pct, const char **from) {
  double ms = first_finite(t->ch[CH_SOC], t->n);
  if (isfinite(soc0_pct)) {
    *from = "--soc0";
    return soc0_pct;
  }
  if (isfinite(ms)) {
    *from = "the log";
    return ms;
  }
  *from = "default, no soc_pct in the log; --soc0 sets it";
  return SIM_SOC0_DEFAULT_PCT;
}

void sim_prepare(sim_trip *s, const sim_model *m, const trip *t, double soc0_pct,
                 sim_beta_where where) {
  size_t n = t->n;
  ev_trip *k = &s->k;
  held h = held_start(t);
  double *force = NULL;
  memset(s, 0, sizeof *s);
  s->t = t;
  k->dt = xmalloc_d(n), k->v = xmalloc_d(n), k->a = xmalloc_d(n), k->gc = xmalloc_d(n);
  k->gs = xmalloc_d(n), k->ad = xmalloc_d(n), k->omega = xmalloc_d(n), k->rw = xmalloc_d(n);
  k->beta = xmalloc_d(n), k->aux = xmalloc_d(n);
  k->rj = xmalloc((n ? n : 1) * sizeof *k->rj);
  if (isfinite(h.amb)) {
    s->amb = xmalloc_d(n);
    k->cold = xmalloc_d(n), k->warm = xmalloc_d(n), k->dw = xmalloc_d(n), k->tw = xmalloc_d(n);
    if (vehicle_env_varies(&m->veh))
      k->rr = xmalloc_d(n);
  }
  if (isfinite(h.bat))
    k->bt = xmalloc_d(n);
  if (m->regen == EV_REGEN_FUZZY && (where == SIM_BETA_BRAKING || need_force(m)))
    force = xmalloc_d(n);
  s->n_bad = fill(m, t, 0, n, k, s->amb, &h, where, force);
  s->soc0_pct = soc0_of(t, soc0_pct, &s->soc0_from);
  k->soc0 = s->soc0_pct / 100;
  if (m->regen == EV_REGEN_FUZZY && (m->beta.need & SIG_STATE_BITS)) {
    /* beta from the state of the vehicle as it is, sample by sample; the
     * callers vary the model around these betas (gap, synth) */
    state_ctx sc = {m, t, 0, k, where, force, 0};
    double *pm = xmalloc_d(n), *bi = xmalloc_d(n), *bv = xmalloc_d(n), *bs = xmalloc_d(n);
    ev_drive_out d = {pm, NULL, NULL, NULL, NULL};
    ev_battery_trip_out b = {bi, bv, bs, NULL, NULL, NULL, NULL, NULL, 0, 0};
    ev_ext x;
    ev_ext_neutral(&m->veh.v, &x);
    ev_trip_run(&m->veh.v, m->tb, &x, k, state_beta, &sc, &d, &b);
    free(pm), free(bi), free(bv), free(bs);
  }
  free(force);
}

void sim_trip_free(sim_trip *s) {
  ev_trip *k = &s->k;
  free(k->dt), free(k->v), free(k->a), free(k->gc), free(k->gs), free(k->ad);
  free(k->omega), free(k->rj), free(k->rw), free(k->beta), free(k->aux);
  free(k->rr), free(k->cold), free(k->warm), free(k->dw), free(k->tw), free(k->bt);
  free(s->amb);
  memset(s, 0, sizeof *s);
}

/* ---- comparison ------------------------------------------------------- */

void sim_compare_begin(sim_metrics *r) {
  memset(r, 0, sizeof *r);
  r->soc_end_error_pp = r->soc_meas_final_pct = NAN_D;
}

void sim_compare_add(sim_metrics *r, size_t n, const double *dt, const double *mi,
                     const double *mv, const double *msoc, const double *i, const double *v,
                     const double *soc) {
  for (size_t k = 0; k < n; k++) {
    double ci = mi ? mi[k] : NAN_D, cv = mv ? mv[k] : NAN_D;
    if (isfinite(ci)) {
      double d = i[k] - ci;
      r->sse_current += d * d;
      r->n_cur++;
      if (ci < 0) {
        r->sse_neg += d * d;
        r->n_cur_neg++;
      }
    }
    if (msoc && isfinite(msoc[k])) {
      double d = soc[k] - msoc[k];
      r->sse_soc += d * d;
      r->n_soc++;
      r->soc_end_error_pp = 100 * d;
      r->soc_meas_final_pct = 100 * msoc[k];
    }
    /* Table 6: measured eq 18-20 and the MSE of the cumulative curves,
     * the simulated ones summed over the same samples */
    if (mi && mv) {
      if (isfinite(ci) && isfinite(cv)) {
        double pm = ci * cv * dt[k], ps = i[k] * v[k] * dt[k];
        if (ci > 0)
          r->m_supplied_j += pm;
        else
          r->m_recovered_j -= pm;
        if (i[k] > 0)
          r->s_supplied_j += ps;
        else
          r->s_recovered_j -= ps;
        r->m_battery_j += pm;
        r->s_battery_j += ps;
      }
      double ds = (r->s_supplied_j - r->m_supplied_j) / EV_J_PER_KWH;
      double dr = (r->s_recovered_j - r->m_recovered_j) / EV_J_PER_KWH;
      double db = (r->s_battery_j - r->m_battery_j) / EV_J_PER_KWH;
      r->sse_cum[0] += ds * ds, r->sse_cum[1] += dr * dr, r->sse_cum[2] += db * db;
      r->n_energy++;
    }
  }
}

void sim_compare_end(sim_metrics *r) {
  double ne = (double)r->n_energy, mb = r->m_battery_j;
  r->mse_current_all = r->n_cur ? r->sse_current / (double)r->n_cur : NAN_D;
  r->rmse_current = sqrt(r->mse_current_all);
  r->mse_current_neg = r->n_cur_neg ? r->sse_neg / (double)r->n_cur_neg : NAN_D;
  r->mse_soc = r->n_soc ? r->sse_soc / (double)r->n_soc : NAN_D;
  r->mse_e_supplied = r->n_energy ? r->sse_cum[0] / ne : NAN_D;
  r->mse_e_recovered = r->n_energy ? r->sse_cum[1] / ne : NAN_D;
  r->mse_e_battery = r->n_energy ? r->sse_cum[2] / ne : NAN_D;
  r->energy_error_pct = r->n_energy && mb != 0 ? 100 * (mb - r->s_battery_j) / fabs(mb) : NAN_D;
  if (!r->n_energy)
    r->m_supplied_j = r->m_recovered_j = r->m_battery_j = r->s_supplied_j = r->s_recovered_j =
        r->s_battery_j = NAN_D;
}

void sim_compare(const sim_meas *ms, const double *i, const double *v, const double *soc,
                 sim_metrics *r) {
  sim_compare_begin(r);
  sim_compare_add(r, ms->n, ms->dt, ms->i, ms->v, ms->soc, i, v, soc);
  sim_compare_end(r);
}

/* ---- a run ------------------------------------------------------------ */

void sim_shift(const double *t, const double *x, size_t n, double lag, size_t i0, size_t m,
               double *y) {
  size_t j = 0;
  for (size_t k = 0; k < m; k++) {
    size_t i = i0 + k;
    double ts = t[i] + lag;
    if (ts < t[0] || ts > t[n - 1]) {
      y[k] = NAN_D;
      continue;
    }
    /* from the last cell (the samples come in order) or a fresh search */
    if (k == 0) {
      size_t lo = 0, hi = n - 1;
      while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (t[mid] < ts)
          lo = mid;
        else
          hi = mid;
      }
      j = lo;
    }
    while (j + 1 < n && t[j + 1] < ts)
      j++;
    while (j > 0 && t[j] > ts)
      j--;
    size_t j1 = j + 1 < n ? j + 1 : j;
    double f = j1 > j ? (ts - t[j]) / (t[j1] - t[j]) : 0;
    y[k] = x[j] + f * (x[j1] - x[j]);
  }
}

/* A run streams the trip through the kernel in chunks of SIM_CHUNK samples:
 * the buffers stay in cache and a long trip costs no trip-sized arrays
 * (on this project's virtual machines the first touch of a fresh page is
 * dear: trip-sized arrays made a 112 km trip's simulation 4x slower). */
enum { SIM_CHUNK = 1024 };
enum { B_DT, B_V, B_A, B_GC, B_GS, B_AD, B_OM, B_RW, B_BETA, B_AUX, B_RR, B_COLD, B_WARM, B_AMB,
       B_DW, B_TW, B_BT, B_PM, B_TQ, B_TG, B_ETA, B_I, B_VT, B_SOC, B_P, B_R, B_KEEP, B_MSOC, B_F,
       B_MI, B_MV, B_COUNT };
typedef struct {
  double d[B_COUNT][SIM_CHUNK];
  int rj[SIM_CHUNK];
  unsigned char dfl[SIM_CHUNK], bfl[SIM_CHUNK];
} chunk_buf;

void sim_run(const sim_model *m, const trip *t, double soc0_pct, sample *out, run_totals *tot) {
  sim_run_observed(m, t, soc0_pct, out, tot, NULL, NULL);
}

void sim_run_observed(const sim_model *m, const trip *t, double soc0_pct, sample *out,
                      run_totals *tot, sim_observe_fn obs, void *obs_ctx) {
  const ev_vehicle *v = &m->veh.v;
  bool state = m->regen == EV_REGEN_FUZZY && (m->beta.need & SIG_STATE_BITS);
  double p_prev = 0;   /* the battery power of the sample before, across chunks */
  const double *ms = t->ch[CH_SOC];
  chunk_buf *c = xmalloc(sizeof *c);
  held h = held_start(t);
  double beta_sum = 0;
  bool has_amb = isfinite(h.amb);
  ev_trip k = {0, c->d[B_DT], c->d[B_V], c->d[B_A], c->d[B_GC], c->d[B_GS], c->d[B_AD],
               c->d[B_OM], c->rj, c->d[B_RW], c->d[B_BETA], c->d[B_AUX],
               has_amb && vehicle_env_varies(&m->veh) ? c->d[B_RR] : NULL,
               has_amb ? c->d[B_COLD] : NULL, has_amb ? c->d[B_WARM] : NULL, NULL, 0,
               has_amb ? c->d[B_DW] : NULL, has_amb ? c->d[B_TW] : NULL,
               isfinite(h.bat) ? c->d[B_BT] : NULL};
  ev_drive_out d = {c->d[B_PM], c->d[B_TQ], c->d[B_TG], c->d[B_ETA], c->dfl};
  ev_battery_trip_out b = {c->d[B_I], c->d[B_VT], c->d[B_SOC], NULL, c->d[B_P],
                           c->d[B_R], c->d[B_KEEP], c->bfl, 0, 0};
  const double *mi = t->ch[CH_CURRENT], *mv = t->ch[CH_VOLTAGE];
  double lag = m->veh.current_lag_s;
  ev_ext x;
  ev_ext_neutral(v, &x);
  memset(tot, 0, sizeof *tot);
  tot->regen = m->regen;
  tot->soc0_pct = soc0_of(t, soc0_pct, &tot->soc0_from);
  tot->soc0 = tot->soc0_pct / 100; /* reports say soc0_pct: 55, not 55.00000000000001 */
  ev_state_init(&tot->st, tot->soc0);
  sim_compare_begin(&tot->m);
  for (size_t i0 = 0; i0 < t->n; i0 += SIM_CHUNK) {
    size_t n = t->n - i0 < SIM_CHUNK ? t->n - i0 : SIM_CHUNK;
    tot->st.n_bad_inputs +=
        fill(m, t, i0, n, &k, has_amb ? c->d[B_AMB] : NULL, &h, SIM_BETA_BRAKING, c->d[B_F]);
    k.soc0 = tot->st.soc;   /* the books carry the SOC from chunk to chunk */
    if (state) {
      /* the hook's p_prev_w starts at 0 in each chunk: the first sample's
       * is the last one of the chunk before */
      state_ctx sc = {m, t, i0, &k, SIM_BETA_BRAKING, c->d[B_F], p_prev};
      ev_trip_run(v, m->tb, &x, &k, state_beta, &sc, &d, &b);
    } else {
      ev_trip_drive(v, m->tb, &x, &k, &d);
      ev_trip_battery(v, m->tb, &x, &k, d.pm, &b);
    }
    ev_trip_books(v, &x, &k, &d, &b, &tot->st);
    for (size_t j = 0; j < n; j++) {
      size_t i = i0 + j;
      bool braking = d.tg[j] < 0;
      double req = braking ? d.tq[j] * b.keep[j] : d.tq[j];
      if (braking) {
        beta_sum += k.beta[j];
        tot->n_braking++;
        if (obs) {
          /* the sample's signals, its braking energy (eq 16 + 17 at the
           * wheels) and the part regenerated (eq 17), as the books have them */
          sim_braking sb;
          double w = k.omega[j] * k.dt[j] / v->transmission_efficiency;
          sb.t = t;
          sb.i = i;
          fis_inputs(m, t, i0, &k, j, c->d[B_F], sb.sig);
          sb.soc = b.soc[j];
          sb.sig[SIG_SOC] = 100 * b.soc[j];
          sb.sig[SIG_BATTERY_POWER] = p_prev / 1000;
          sb.beta = k.beta[j];
          sb.e_brake_j = -d.tg[j] * w;
          sb.e_regen_j = -req * w;
          sb.current_a = b.i[j];
          obs(obs_ctx, &sb);
        }
      }
      p_prev = b.v[j] * b.i[j];
      if (out) {
        sample *o = &out[i];
        o->time_s = t->ch[CH_TIME][i];
        o->distance_m = t->dist_m[i];
        o->speed_kmh = t->ch[CH_SPEED][i];
        o->accel_ms2 = t->accel[i];
        o->jerk_ms3 = t->jerk[i];
        o->grade_pct = t->grade[i];
        o->beta = braking ? k.beta[j] : NAN_D;
        o->torque_gearbox_nm = d.tg[j];
        o->torque_motor_nm = req;
        o->torque_mech_nm = braking ? d.tg[j] - req : 0;
        o->motor_efficiency = d.eta[j];
        o->power_w = b.p[j];
        o->current_a = b.i[j];
        o->voltage_v = b.v[j];
        o->soc_pct = 100 * b.soc[j];
        o->accessory_w = b.p[j] - d.pm[j]; /* P_acc: the log's, the base, the extensions */
      }
      c->d[B_MSOC][j] = ms ? ms[i] / 100 : NAN_D;
    }
    const double *pmi = mi ? mi + i0 : NULL, *pmv = mv ? mv + i0 : NULL;
    if (lag != 0) {
      /* the measured channels at t + lag ([log] current_lag_s) */
      if (mi) {
        sim_shift(t->ch[CH_TIME], mi, t->n, lag, i0, n, c->d[B_MI]);
        pmi = c->d[B_MI];
      }
      if (mv) {
        sim_shift(t->ch[CH_TIME], mv, t->n, lag, i0, n, c->d[B_MV]);
        pmv = c->d[B_MV];
      }
    }
    sim_compare_add(&tot->m, n, k.dt, pmi, pmv, ms ? c->d[B_MSOC] : NULL, b.i, b.v, b.soc);
  }
  sim_compare_end(&tot->m);
  tot->beta_mean = tot->n_braking ? beta_sum / (double)tot->n_braking : NAN_D;
  free(c);
}
