/* gap_data.c: the trips as `evsim gap` sees them, and how a model is
 * scored on them.
 *
 * A trip is the log (trip.c), the model's prepared trip (sim.c: the same
 * preparation as `evsim run`), the measured channels and the folds: other
 * trips when several are given (or --train), else alternating 60 s blocks
 * of the one.
 *
 * The score of a model on a set of samples is a Gaussian negative log
 * likelihood with one unknown variance per piece, sum_k m_k/2 log(SSE_k /
 * n_k): the current in each of the five regimes (its error is seconds of
 * dynamic misfit in traction and next to nothing at standstill), the SOC
 * as its change over each 60 s block (a logged SOC is a coulomb count, a
 * random walk even for a perfect model), with --fit-voltage the voltage
 * at the measured SOC, and where the log has a motor torque (and not
 * --no-torque) the torque in each moving regime.  The torque sees only
 * the drive side: accessories, battery and motor efficiency do not move
 * it, so it tells a road-load effect from an accessory one where the
 * current alone cannot (a heater warming a cold cabin early in a trip
 * looks, in the current, much like a speed-dependent loss).  m_k = n_k /
 * tau: tau is the residual's autocorrelation time (batch means over 60 s),
 * measured on the baseline and again after each selection, so a log whose
 * residual persists for seconds is not counted as 10 independent samples
 * a second.
 *
 * The time offset between the speed and current channels is estimated by
 * cross-correlation (+-3 s, sub-sample), scored as the time_lag effect
 * and removed from the measured channels when it matters.
 */
#include "gap.h"

#include <stdlib.h>
#include <string.h>

static const double soc_floor = 1e-5, cur_floor = 1e-3, volt_floor = 1e-3, tq_floor = 1e-2;

/* ------------------------------------------------------------ scores */

double gap_chan_floor(int c)
{
  return c == GAP_CI ? cur_floor : c == GAP_CV ? volt_floor : c == GAP_CT ? tq_floor : soc_floor;
}

/* Adds trip tr's samples of fold `fold` to s.  Current and voltage count
 * per sample.  SOC counts per 60 s block, as the measured minus simulated
 * change of SOC over the block: a logged SOC is itself a coulomb count of
 * a noisy current, so its residual is a random walk even for a perfect
 * model, and a random walk fitted sample by sample looks like a trend
 * that any effect could "explain"; its increments are independent. */
void gap_score_add(gap_score *s, const gap_trip *tr, const gap_simout *o, int fold)
{
  size_t first = SIZE_MAX, last = SIZE_MAX;
  for (size_t i = 0; i <= tr->n; i++) {
    if (tr->sm && (i == tr->n || (i > 0 && tr->blk[i] != tr->blk[i - 1]))) {
      if (first != SIZE_MAX && last != first) {
        double d = (tr->sm[last] - tr->sm[first]) - (o->soc[last] - o->soc[first]);
        s->sse[GAP_CS] += d * d;
        s->n[GAP_CS]++;
      }
      first = last = SIZE_MAX;
    }
    if (i == tr->n) break;
    if (tr->fold[i] != fold) continue;
    double d = tr->im[i] - o->i[i];
    if (d == d) {
      s->sse[GAP_CI] += d * d;
      s->n[GAP_CI]++;
      s->reg_sse[tr->regime[i]] += d * d;
      s->reg_n[tr->regime[i]]++;
      double vm = tr->vm && tr->vm[i] == tr->vm[i] ? tr->vm[i] : o->v[i];
      s->e_meas += vm * tr->im[i] * tr->s.k.dt[i];
      s->e_sim += o->v[i] * o->i[i] * tr->s.k.dt[i];
    }
    if (tr->vm) {
      d = tr->vm[i] - o->vr[i];
      if (d == d) { s->sse[GAP_CV] += d * d; s->n[GAP_CV]++; }
    }
    if (tr->tm && tr->regime[i] != 0) {
      d = tr->tm[i] - o->tq[i];
      if (d == d) {
        s->sse[GAP_CT] += d * d;
        s->n[GAP_CT]++;
        s->tq_sse[tr->regime[i]] += d * d;
        s->tq_n[tr->regime[i]]++;
      }
    }
    if (tr->sm && tr->sm[i] == tr->sm[i]) {
      d = tr->sm[i] - o->soc[i];
      s->soc_sse += d * d;
      s->soc_n++;
      if (first == SIZE_MAX) first = i;
      last = i;
    }
  }
}

/* NLL of a score given the effective-size factors w_c = m_c / n_c. */
double gap_score_nll(const gap_ctx *g, const gap_score *s, int fold)
{
  double nll = 0;
  for (int c = 0; c < GAP_NCH; c++) {
    if (!s->n[c] || !g->use[c]) continue;
    double f = gap_chan_floor(c);
    if (c == GAP_CI || c == GAP_CT) {
      /* The current's error differs by regime: seconds of dynamic misfit
       * in traction and braking, next to nothing at standstill.  One
       * variance per regime lets the quiet regimes speak with their own
       * (much larger) weight; with one pooled variance a heater and a
       * rolling-resistance change, which differ mainly at standstill,
       * fit a real log equally well.  The torque likewise (it is not
       * scored at standstill, where the car stands on its brakes). */
      const double *sse = c == GAP_CI ? s->reg_sse : s->tq_sse;
      const size_t *nr = c == GAP_CI ? s->reg_n : s->tq_n;
      for (int r = 0; r < GAP_NREGIME; r++) {
        if (!nr[r]) continue;
        double m = (double)nr[r] / g->tau[fold][c];
        nll += 0.5 * m * log(sse[r] / (double)nr[r] + f * f);
      }
      continue;
    }
    double m = (double)s->n[c] / g->tau[fold][c];
    nll += 0.5 * m * log(s->sse[c] / (double)s->n[c] + f * f);
  }
  return nll;
}

double gap_score_m(const gap_ctx *g, const gap_score *s, int fold)
{
  double m = 0;
  for (int c = 0; c < GAP_NCH; c++)
    if (s->n[c] && g->use[c]) m += (double)s->n[c] / g->tau[fold][c];
  return m;
}

double gap_score_rmse(const gap_score *s, int c)
{
  return s->n[c] ? sqrt(s->sse[c] / (double)s->n[c]) : NAN_D;
}

/* RMSE of the SOC trajectory (not of its block increments), in pp */
double gap_soc_rmse_pp(const gap_score *s)
{
  return s->soc_n ? 100 * sqrt(s->soc_sse / (double)s->soc_n) : NAN_D;
}

/* ------------------------------------------------------------ simulation */

void gap_sim_trip(const gap_ctx *g, gap_trip *tr, const gap_aug *aug, bool drive,
                     gap_simout *o)
{
  const double *pm = tr->pm;
  if (drive) {
    gap_drive(g->m, aug, &tr->s.k, tr->pmw, tr->tm ? o->tq : NULL);
    pm = tr->pmw;
  } else if (tr->tm) {
    memcpy(o->tq, tr->tq, tr->n * sizeof *o->tq);
  }
  gap_battery(g->m, aug, &tr->s.k, pm, o);
}

/* Score of aug on fold over all trips. */
void gap_eval_fold(gap_ctx *g, const gap_aug *aug, bool drive, int fold, gap_score *s)
{
  memset(s, 0, sizeof *s);
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    if (!gap_trip_in_fold(tr, fold)) continue;
    gap_sim_trip(g, tr, aug, drive, &tr->work);
    gap_score_add(s, tr, &tr->work, fold);
    g->nsim++;
  }
}

double gap_total_energy(gap_ctx *g, const gap_aug *aug, bool drive)
{
  double e = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    gap_sim_trip(g, tr, aug, drive, &tr->work);
    e += tr->work.e_int_j;
  }
  return e;
}

/* Re-caches every trip's drive stage for the base model. */
void gap_cache_drive(gap_ctx *g)
{
  for (size_t t = 0; t < g->ntr; t++)
    gap_drive(g->m, &g->base, &g->tr[t].s.k, g->tr[t].pm, g->tr[t].tm ? g->tr[t].tq : NULL);
}

/* The cached base's battery stage (and torque) into o. */
void gap_base_outputs(gap_ctx *g, gap_trip *tr, gap_simout *o)
{
  gap_battery(g->m, &g->base, &tr->s.k, tr->pm, o);
  if (tr->tm) memcpy(o->tq, tr->tq, tr->n * sizeof *o->tq);
}

double gap_energy_pct(const gap_score *s)
{
  return s->e_meas != 0 ? 100 * (s->e_meas - s->e_sim) / fabs(s->e_meas) : NAN_D;
}

/* Re-scores the base model on both folds (after it changed). */
void gap_score_base(gap_ctx *g)
{
  gap_eval_fold(g, &g->base, false, 0, &g->base_train);
  gap_eval_fold(g, &g->base, false, 1, &g->base_test);
}

/* ------------------------------------------------------------ time lag */

/* Re-samples the measured channels at t + lag (linear, NaN outside). */
static void shift_measured(gap_trip *tr, double lag)
{
  size_t n = tr->n;
  if (lag == 0) {
    memcpy(tr->im, tr->im_raw, n * sizeof *tr->im);
    if (tr->vm) memcpy(tr->vm, tr->vm_raw, n * sizeof *tr->vm);
    return;
  }
  sim_shift(tr->time, tr->im_raw, n, lag, 0, n, tr->im);
  if (tr->vm) sim_shift(tr->time, tr->vm_raw, n, lag, 0, n, tr->vm);
}

static void shift_all(gap_ctx *g, double lag)
{
  for (size_t t = 0; t < g->ntr; t++) shift_measured(&g->tr[t], lag);
}

/* Score of the baseline with its simulated current and voltage delayed by
 * lag (the time_lag effect inside the simulator).  Delaying the smooth
 * simulated channels, not the noisy measured ones, matters: interpolating
 * noise between samples averages it, which would look like a gain. */
static void lag_score(gap_ctx *g, double lag, int fold, gap_score *s)
{
  memset(s, 0, sizeof *s);
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    if (!gap_trip_in_fold(tr, fold)) continue;
    gap_delay(tr->time, tr->base.i, tr->n, lag, tr->work.i);
    gap_delay(tr->time, tr->base.v, tr->n, lag, tr->work.v);
    gap_delay(tr->time, tr->base.vr, tr->n, lag, tr->work.vr);
    memcpy(tr->work.soc, tr->base.soc, tr->n * sizeof *tr->work.soc);
    /* the lag is the electrical channels' against speed: torque as is */
    if (tr->tm) memcpy(tr->work.tq, tr->base.tq, tr->n * sizeof *tr->work.tq);
    gap_score_add(s, tr, &tr->work, fold);
  }
}

/* The training NLL of the baseline delayed by x[0] */
static double lag_fn(void *vctx, const double *x)
{
  gap_ctx *g = vctx;
  gap_score s;
  lag_score(g, x[0], 0, &s);
  return gap_score_nll(g, &s, 0);
}

/* Cross-correlation of measured and simulated current, all trips pooled
 * on a 0.05 s lag grid; the peak refined by a parabola. */
static double estimate_lag(gap_ctx *g)
{
  enum { STEPS = 2 * GAP_MAXLAG_S * 20 };
  double grid[STEPS + 1] = { 0 };
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    int ml = (int)ceil(GAP_MAXLAG_S / tr->dt_med);
    if (ml < 1 || (size_t)(2 * ml) >= tr->n) continue;
    double *acc = xcalloc((size_t)(2 * ml + 1), sizeof *acc);
    double ma = 0, mb = 0;
    size_t m = 0;
    for (size_t i = 0; i < tr->n; i++)
      if (tr->im_raw[i] == tr->im_raw[i]) { ma += tr->base.i[i]; mb += tr->im_raw[i]; m++; }
    if (m) { ma /= (double)m; mb /= (double)m; }
    gap_xcorr_accum(tr->base.i, tr->im_raw, tr->n, ml, ma, mb, acc);
    for (int s = 0; s <= STEPS; s++) {
      double lag = -GAP_MAXLAG_S + s * 0.05, x = lag / tr->dt_med + ml;
      int i = (int)floor(x);
      if (i < 0 || i >= 2 * ml) continue;
      double f = x - i;
      grid[s] += acc[i] + f * (acc[i + 1] - acc[i]);
    }
    free(acc);
  }
  double lag = gap_xcorr_peak(grid, STEPS / 2) * 0.05;
  return lag;
}

void gap_time_lag(gap_ctx *g)
{
  gap_result *r = &g->res[GAP_E_TIME_LAG];
  double lag = estimate_lag(g);
  r->applicable = true;
  r->fitted = true;
  r->round = 0;
  r->par[0] = lag;
  /* uncertainty: curvature of the training NLL in the lag */
  double h = 0.1, H, x = lag, fx = lag_fn(g, &x);
  gap_hessian(lag_fn, g, 1, &x, &h, fx, &H);
  r->sd[0] = H > 0 ? sqrt(1 / H) : NAN_D;
  r->nll_train = fx;
  /* held-out: the baseline with and without the delay */
  gap_score s0, s1;
  lag_score(g, 0, 1, &s0);
  lag_score(g, lag, 1, &s1);
  r->dbic = 2 * (gap_score_nll(g, &s1, 1) - gap_score_nll(g, &s0, 1)) + log(gap_score_m(g, &s1, 1));
  r->ho_rmse[0] = gap_score_rmse(&s0, GAP_CI);
  r->ho_rmse[1] = gap_score_rmse(&s1, GAP_CI);
  r->ho_volt[0] = gap_score_rmse(&s0, GAP_CV);
  r->ho_volt[1] = gap_score_rmse(&s1, GAP_CV);
  r->ho_soc[0] = r->ho_soc[1] = gap_soc_rmse_pp(&s0);
  r->ho_energy[0] = r->ho_energy[1] = NAN_D;
  r->energy_kwh = 0;
  r->selected = r->dbic < -g->bic_min;
  g->lag_applied = r->selected ? lag : 0;
  shift_all(g, g->lag_applied);
  if (r->selected) g->sel[g->nsel++] = GAP_E_TIME_LAG;
}

/* ------------------------------------------------------------ loading */

static double median_dt(const double *t, size_t n)
{
  if (n < 2) return 1;
  double *d = xmalloc((n - 1) * sizeof *d);
  for (size_t i = 0; i + 1 < n; i++) d[i] = t[i + 1] - t[i];
  double m = gap_quantile(d, n - 1, 0.5);
  free(d);
  return m > 0 ? m : 1;
}

static double *dup_or_null(const double *x, size_t n)
{
  if (!x) return NULL;
  double *y = xmalloc(n * sizeof *y);
  memcpy(y, x, n * sizeof *y);
  return y;
}

static void simout_alloc(gap_simout *o, size_t n, bool torque)
{
  o->i = xmalloc_d(n);
  o->v = xmalloc_d(n);
  o->soc = xmalloc_d(n);
  o->vr = xmalloc_d(n);
  o->tq = torque ? xmalloc_d(n) : NULL;
  o->e_bat_j = o->e_int_j = 0;
}

static void simout_free(gap_simout *o)
{
  free(o->i);
  free(o->v);
  free(o->soc);
  free(o->vr);
  free(o->tq);
}

/* The kernel's inputs are sim.c's, prepared as `evsim run` prepares them;
 * gap adds the measured channels, fraction SOC (the voltage's reference
 * SOC too), the folds' arrays and its simulation buffers. */
void gap_prepare_trip(const sim_model *m, gap_trip *tr, double soc0_pct)
{
  const trip *t = &tr->t;
  size_t n = t->n;
  sim_prepare(&tr->s, m, t, soc0_pct, SIM_BETA_POSSIBLE);
  tr->n = n;
  tr->time = t->ch[CH_TIME];
  tr->dist = t->dist_m;
  tr->regime = xmalloc(n ? n : 1);
  tr->im_raw = dup_or_null(t->ch[CH_CURRENT], n);
  tr->im = dup_or_null(t->ch[CH_CURRENT], n);
  tr->vm_raw = dup_or_null(t->ch[CH_VOLTAGE], n);
  tr->vm = dup_or_null(t->ch[CH_VOLTAGE], n);
  if (m->veh.current_lag_s != 0) {
    /* the vehicle's [log] current_lag_s, as `evsim run` compares: gap's
     * time_lag is then a lag on top of it */
    if (tr->im) sim_shift(tr->time, t->ch[CH_CURRENT], n, m->veh.current_lag_s, 0, n, tr->im);
    if (tr->vm) sim_shift(tr->time, t->ch[CH_VOLTAGE], n, m->veh.current_lag_s, 0, n, tr->vm);
    if (tr->im) memcpy(tr->im_raw, tr->im, n * sizeof *tr->im);
    if (tr->vm) memcpy(tr->vm_raw, tr->vm, n * sizeof *tr->vm);
  }
  /* a torque channel with no value in it counts as absent */
  tr->tm = t->ch[CH_TORQUE] && t->nmissing[CH_TORQUE] < n ? dup_or_null(t->ch[CH_TORQUE], n)
                                                         : NULL;
  tr->sm = NULL;
  if (t->ch[CH_SOC]) {
    tr->sm = xmalloc_d(n);
    for (size_t i = 0; i < n; i++) tr->sm[i] = t->ch[CH_SOC][i] / 100;
  }
  tr->s.k.soc_ref = tr->sm;
  tr->pm = xmalloc_d(n);
  tr->pmw = xmalloc_d(n);
  tr->tq = tr->tm ? xmalloc_d(n) : NULL;
  tr->fold = xcalloc(n ? n : 1, 1);
  tr->brk = xcalloc(n ? n : 1, 1);
  tr->blk = xcalloc(n ? n : 1, sizeof *tr->blk);
  simout_alloc(&tr->base, n, tr->tm != NULL);
  simout_alloc(&tr->cur, n, tr->tm != NULL);
  simout_alloc(&tr->fin, n, tr->tm != NULL);
  simout_alloc(&tr->work, n, tr->tm != NULL);
  tr->dt_med = median_dt(tr->time, n);
}

void gap_free_trip(gap_trip *tr)
{
  sim_trip_free(&tr->s);
  free(tr->regime);
  free(tr->im_raw); free(tr->im); free(tr->vm_raw); free(tr->vm); free(tr->sm);
  free(tr->pm); free(tr->pmw); free(tr->tq); free(tr->tm); free(tr->fold); free(tr->brk);
  free(tr->blk);
  simout_free(&tr->base);
  simout_free(&tr->cur);
  simout_free(&tr->fin);
  simout_free(&tr->work);
  trip_free(&tr->t);
}

/* ------------------------------------------------------------ folds */

void gap_make_folds(gap_ctx *g)
{
  bool trips = g->ntrain > 0 || g->ntr > 1;
  g->fold_mode = trips ? "trips" : "blocks";
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    int tf = g->ntrain > 0 ? (tr->is_train ? 0 : 1) : (int)(t % 2);
    size_t bl = (size_t)(GAP_BLOCK_S / tr->dt_med + 0.5);
    if (bl < 2) bl = 2;
    tr->has_fold[0] = tr->has_fold[1] = false;
    int prev = -1;
    for (size_t i = 0; i < tr->n; i++) {
      tr->blk[i] = (unsigned)((tr->time[i] - tr->time[0]) / GAP_BLOCK_S);
      int f = trips ? tf : (int)(tr->blk[i] % 2);
      tr->fold[i] = (unsigned char)f;
      tr->has_fold[f] = true;
      /* batch boundaries for the autocorrelation time: trip start, block */
      tr->brk[i] = i == 0 || f != prev;
      prev = f;
    }
    tr->batch = bl;
  }
}

/* A trip's measured channel c and a simulation's counterpart. */
const double *gap_meas_of(const gap_trip *tr, int c)
{
  return c == GAP_CI ? tr->im : c == GAP_CV ? tr->vm : c == GAP_CT ? tr->tm : tr->sm;
}

const double *gap_sim_of(const gap_simout *o, int c)
{
  return c == GAP_CI ? o->i : c == GAP_CV ? o->vr : c == GAP_CT ? o->tq : o->soc;
}

/* Is sample i of trip tr scored in channel c?  (Torque: not at standstill.) */
bool gap_scored(const gap_trip *tr, int c, size_t i)
{
  return c != GAP_CT || tr->regime[i] != 0;
}

/* Autocorrelation time of each channel's baseline residual on each fold. */
void gap_measure_tau(gap_ctx *g)
{
  for (int f = 0; f < 2; f++)
    for (int c = 0; c < GAP_NCH; c++) {
      double num = 0, den = 0;
      g->tau[f][c] = 1;      /* SOC: block increments, independent */
      if (c == GAP_CS) continue;
      for (size_t t = 0; t < g->ntr; t++) {
        gap_trip *tr = &g->tr[t];
        if (!gap_trip_in_fold(tr, f)) continue;
        const double *meas = gap_meas_of(tr, c), *sim = gap_sim_of(&tr->cur, c);
        if (!meas) continue;
        double *r = xmalloc_d(tr->n);
        unsigned char *mask = xmalloc(tr->n ? tr->n : 1);
        size_t m = 0;
        for (size_t i = 0; i < tr->n; i++) {
          r[i] = meas[i] - sim[i];
          mask[i] = tr->fold[i] == f && gap_scored(tr, c, i);
          m += mask[i] && r[i] == r[i];
        }
        double tau = gap_autocorr_time(r, mask, tr->brk, tr->n, tr->batch);
        num += (double)m;
        den += (double)m / tau;
        free(r);
        free(mask);
      }
      if (den > 0) g->tau[f][c] = num / den;
    }
}

/* Noise level of each channel's baseline residual from its first
 * differences (MAD / 0.6745 / sqrt 2), which a slowly varying misfit
 * hardly touches; for SOC, of consecutive block increments.  The
 * sensitivities of the collinearity check are weighted by 1 / noise, so
 * a channel counts by what it can resolve, not by how badly the
 * baseline misses it. */
void gap_noise_weights(gap_ctx *g)
{
  for (int c = 0; c < GAP_NCH; c++) {
    size_t cap = 0, m = 0;
    double *d = NULL, prev = NAN_D;
    for (size_t t = 0; t < g->ntr; t++) {
      gap_trip *tr = &g->tr[t];
      const double *meas = gap_meas_of(tr, c), *sim = gap_sim_of(&tr->base, c);
      if (!meas) continue;
      if (cap < tr->n + 1) { cap = tr->n + 1 + m; }
      d = xrealloc(d, (m + tr->n + 1) * sizeof *d);
      prev = NAN_D;
      double inc0 = NAN_D;
      size_t first = SIZE_MAX;
      for (size_t i = 0; i <= tr->n; i++) {
        if (c == GAP_CS) {
          bool end = i == tr->n || (i > 0 && tr->blk[i] != tr->blk[i - 1]);
          if (end && first != SIZE_MAX) {
            size_t last = i - 1;
            double inc = (meas[last] - meas[first]) - (sim[last] - sim[first]);
            if (inc == inc && inc0 == inc0) d[m++] = inc - inc0;
            inc0 = inc;
            first = SIZE_MAX;
          }
          if (i < tr->n && meas[i] == meas[i] && first == SIZE_MAX) first = i;
          continue;
        }
        if (i == tr->n) break;
        double r = gap_scored(tr, c, i) ? meas[i] - sim[i] : NAN_D;
        if (r == r && prev == prev) d[m++] = r - prev;
        prev = r;
      }
    }
    double sig = 0;
    if (m > 1) {
      for (size_t k = 0; k < m; k++) d[k] = fabs(d[k]);
      sig = gap_quantile(d, m, 0.5) / 0.6745 / sqrt(2.0);
    }
    double f = gap_chan_floor(c);
    g->wsens[c] = m > 1 && g->use[c] ? 1 / sqrt(sig * sig + f * f) : 0;
    free(d);
  }
}

/* ------------------------------------------------------------ summary */

/* The figures of one trip, or of all (pooled: the current's squared error,
 * the energies, the mean SOC end error), as sim_compare defines them for
 * `evsim run`: the same numbers on the same log. */
static void summary_from(double sse, size_t n, double e_meas_j, double e_sim_j, double soc_pp,
                         gap_summary *s)
{
  s->rmse = n ? sqrt(sse / (double)n) : NAN_D;
  s->energy_pct = e_meas_j != 0 && isfinite(e_meas_j) ? 100 * (e_meas_j - e_sim_j) / fabs(e_meas_j)
                                                       : NAN_D;
  s->soc_end_pp = soc_pp;
  s->e_meas_kwh = e_meas_j / EV_J_PER_KWH;
  s->e_sim_kwh = e_sim_j / EV_J_PER_KWH;
}

void gap_summary_of(gap_ctx *g, const gap_aug *aug, bool final, gap_summary *s)
{
  double sse = 0, em = 0, es = 0, dsoc = 0;
  size_t n = 0, ns = 0, ne = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    gap_simout *o = final ? &tr->fin : &tr->base;
    gap_drive(g->m, aug, &tr->s.k, tr->pmw, tr->tm ? o->tq : NULL);
    gap_battery(g->m, aug, &tr->s.k, tr->pmw, o);
    sim_meas ms = { tr->n, tr->s.k.dt, tr->im, tr->vm, tr->sm };
    sim_metrics r;
    sim_compare(&ms, o->i, o->v, o->soc, &r);
    summary_from(r.sse_current, r.n_cur, r.m_battery_j, r.s_battery_j, r.soc_end_error_pp,
                 &tr->sum[final]);
    sse += r.sse_current;
    n += r.n_cur;
    if (r.n_energy) { em += r.m_battery_j; es += r.s_battery_j; ne++; }
    if (isfinite(r.soc_end_error_pp)) { dsoc += r.soc_end_error_pp; ns++; }
  }
  summary_from(sse, n, ne ? em : NAN_D, ne ? es : NAN_D, ns ? dsoc / (double)ns : NAN_D, s);
}
