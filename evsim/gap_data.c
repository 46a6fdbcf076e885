/* gap_data.c: the trips as `evsim gap` sees them, and how a model is
 * scored on them.
 *
 * A trip is the log (trip.c), the model's prepared trip (sim.c: the same
 * preparation as `evsim run`), the measured channels, the logged drive and
 * its cross-validation units: the trip itself when several are given, else
 * its 60 s blocks.  The units are dealt to k folds (gap_make_folds); each
 * fold is fitted on the others and scored on its own.
 *
 * The score of a model on a set of samples is a Gaussian negative log
 * likelihood with one unknown variance per piece, sum_k m_k/2 log(SSE_k /
 * n_k) (gap_lin.c computes it): the current in each of the five regimes
 * (its error is seconds of dynamic misfit in traction and next to nothing
 * at standstill), the SOC as its change over each 60 s block (a logged SOC
 * is a coulomb count, a random walk even for a perfect model), with
 * --fit-voltage the voltage at the measured SOC, and where the log has a
 * motor torque (and not --no-torque) the torque in each moving regime.
 * m_k = n_k / tau: tau is the residual's autocorrelation time (batch
 * means over 60 s), measured on the baseline and again after each
 * selection, so a log whose residual persists for seconds is not counted
 * as 10 independent samples a second.
 *
 * Where the log has the motor torque, voltage and current, the physics
 * separates the two sides of the car, and the score uses it: the torque
 * sees only the drive side (road load, mass, grade, regeneration limits),
 * and the battery side is simulated from the LOGGED drive (the motor's
 * electrical power from the logged torque and speed through the vehicle's
 * motor efficiency), so its residual is free of every road-load error and
 * is scored as power: measured V I against the power the model asks of the
 * battery, the power balance of the car.  An accessory load is then what
 * the battery gives beyond the logged drive, at standstill and on the move
 * alike; the battery model (resistance, open-circuit voltage) does not
 * enter the power, so a voltage the model has wrong in the cold does not
 * turn into accessory power.  The power is one piece over all regimes: an
 * energy-consistent fit (the power at standstill, where its variance is
 * smallest, would otherwise outweigh the rest).
 *
 * The time offset between the speed and current channels is estimated by
 * cross-correlation (+-3 s, sub-sample) on each fold's training units,
 * scored as the time_lag effect on its held-out ones, and removed from the
 * measured channels when it matters.
 */
#include "gap.h"

#include <stdlib.h>
#include <string.h>

static const double soc_floor = 1e-5, cur_floor = 1e-3, volt_floor = 1e-3, tq_floor = 1e-2,
                    pow_floor = 0.5;

double gap_chan_floor(int c)
{
  return c == GAP_CI ? cur_floor : c == GAP_CV ? volt_floor : c == GAP_CT ? tq_floor
       : c == GAP_CP ? pow_floor : soc_floor;
}

int gap_piece_chan(int k)
{
  if (k < GAP_K_POW || k == GAP_K_CURALL) return GAP_CI;
  if (k == GAP_K_POW) return GAP_CP;
  if (k == GAP_K_VOLT) return GAP_CV;
  if (k == GAP_K_SOC || k == GAP_K_SOCTR) return GAP_CS;
  return GAP_CT;
}

/* RMSE of the SOC trajectory (not of its block increments), in pp */
double gap_soc_rmse_pp(double sse, double n)
{
  return n > 0 ? 100 * sqrt(sse / n) : NAN_D;
}

/* ------------------------------------------------------------ simulation */

void gap_logged_drive(const gap_trip *tr, double es, double *out, size_t i0, size_t n)
{
  for (size_t j = 0; j < n; j++) {
    double w = tr->tmw[i0 + j];
    if (w != w) {
      out[j] = tr->pm[i0 + j];
      continue;
    }
    double eta = tr->eta_log[i0 + j] * es;
    if (eta > 1) eta = 1;
    out[j] = w > 0 ? w / eta : w * eta;   /* eq 7 on the logged torque */
  }
}

bool gap_drive_differs(const gap_ctx *g, const gap_aug *aug)
{
  for (int k = 0; k < GAP_EFFECT_COUNT; k++)
    if (gap_effects[k].stage == GAP_STAGE_DRIVE &&
        memcmp(aug->p[k], g->base.p[k], sizeof aug->p[k]) != 0)
      return true;
  return false;
}

void gap_sim_trip(gap_ctx *g, gap_trip *tr, const gap_aug *aug, bool drive, gap_simout *o)
{
  const double *pm = tr->pm;
  if (drive) {
    gap_drive(g->m, aug, &tr->s.k, tr->pmw, tr->tm ? o->tq : NULL);
    pm = tr->pmw;
  } else if (tr->tm) {
    memcpy(o->tq, tr->tq, tr->n * sizeof *o->tq);
  }
  if (tr->cond) {
    gap_logged_drive(tr, aug->p[GAP_E_MOTOR_EFF][0], tr->pmw, 0, tr->n);
    pm = tr->pmw;
  }
  gap_battery(g->m, aug, &tr->s.k, pm, o);
  g->nsim++;
  g->nsim_samples += (double)tr->n;
}

void gap_predict(gap_ctx *g, gap_trip *tr, const gap_aug *aug, gap_simout *o)
{
  gap_drive(g->m, aug, &tr->s.k, tr->pmw, tr->tm ? o->tq : NULL);
  gap_battery(g->m, aug, &tr->s.k, tr->pmw, o);
  g->nsim++;
  g->nsim_samples += (double)tr->n;
}

/* The predicted battery energy at the terminals over all trips, J. */
double gap_total_energy(gap_ctx *g, const gap_aug *aug)
{
  double e = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    gap_predict(g, tr, aug, &tr->work);
    e += tr->work.e_bat_j;
  }
  return e;
}

/* Re-caches every trip's drive stage for the base model. */
void gap_cache_drive(gap_ctx *g)
{
  for (size_t t = 0; t < g->ntr; t++)
    gap_drive(g->m, &g->base, &g->tr[t].s.k, g->tr[t].pm, g->tr[t].tm ? g->tr[t].tq : NULL);
}

/* The scored simulation of the cached base into o. */
void gap_base_outputs(gap_ctx *g, gap_trip *tr, gap_simout *o)
{
  gap_sim_trip(g, tr, &g->base, false, o);
}

/* ------------------------------------------------------------ channels */

const double *gap_meas_of(const gap_trip *tr, int c, double *buf)
{
  if (c == GAP_CP) {
    if (!tr->cond) return NULL;
    for (size_t i = 0; i < tr->n; i++) buf[i] = tr->vm[i] * tr->im[i];
    return buf;
  }
  return c == GAP_CI ? tr->im : c == GAP_CV ? tr->vm : c == GAP_CT ? tr->tm : tr->sm;
}

const double *gap_sim_of(const gap_simout *o, int c, size_t n, double *buf)
{
  if (c == GAP_CP) {
    for (size_t i = 0; i < n; i++) buf[i] = o->v[i] * o->i[i];
    return buf;
  }
  return c == GAP_CI ? o->i : c == GAP_CV ? o->vr : c == GAP_CT ? o->tq : o->soc;
}

/* Is sample i of trip tr scored in channel c?  The current only where the
 * battery side is not scored as power; the torque not at standstill. */
bool gap_scored(const gap_ctx *g, const gap_trip *tr, int c, size_t i)
{
  if (!g->use[c]) return false;
  if (c == GAP_CI) return !tr->cond;
  if (c == GAP_CP) return tr->cond;
  return c != GAP_CT || tr->regime[i] != 0;
}

/* Autocorrelation time of each channel's residual under the scored base
 * (tr->cur), pooled over the trips: n / sum (n_t / tau_t). */
void gap_measure_tau(gap_ctx *g)
{
  for (int c = 0; c < GAP_NCH; c++) {
    double num = 0, den = 0;
    g->tau[c] = 1;      /* SOC: block increments, independent */
    if (c == GAP_CS) continue;
    for (size_t t = 0; t < g->ntr; t++) {
      gap_trip *tr = &g->tr[t];
      double *r = xmalloc_d(tr->n), *b1 = xmalloc_d(tr->n), *b2 = xmalloc_d(tr->n);
      const double *meas = gap_meas_of(tr, c, b1), *sim = gap_sim_of(&tr->cur, c, tr->n, b2);
      if (meas && sim) {
        unsigned char *mask = xmalloc(tr->n ? tr->n : 1);
        size_t m = 0;
        for (size_t i = 0; i < tr->n; i++) {
          r[i] = meas[i] - sim[i];
          mask[i] = gap_scored(g, tr, c, i);
          m += mask[i] && r[i] == r[i];
        }
        if (m > 1) {
          double tau = gap_autocorr_time(r, mask, tr->brk, tr->n, tr->batch);
          num += (double)m;
          den += (double)m / tau;
        }
        free(mask);
      }
      free(r);
      free(b1);
      free(b2);
    }
    if (den > 0) g->tau[c] = num / den;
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
    size_t m = 0;
    double *d = NULL;
    for (size_t t = 0; t < g->ntr; t++) {
      gap_trip *tr = &g->tr[t];
      double *b1 = xmalloc_d(tr->n), *b2 = xmalloc_d(tr->n);
      const double *meas = gap_meas_of(tr, c, b1), *sim = gap_sim_of(&tr->cur, c, tr->n, b2);
      if (!meas) {
        free(b1);
        free(b2);
        continue;
      }
      d = xrealloc(d, (m + tr->n + 1) * sizeof *d);
      double prev = NAN_D, inc0 = NAN_D;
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
        double r = gap_scored(g, tr, c, i) ? meas[i] - sim[i] : NAN_D;
        if (r == r && prev == prev) d[m++] = r - prev;
        prev = r;
      }
      free(b1);
      free(b2);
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

/* The lag is judged on the model's own current (and voltage), as a user
 * runs it: per unit, the SSE of the current in each regime and of the
 * voltage, with the baseline's simulated channels delayed by lag. */
enum { LAG_NP = GAP_NREGIME + 1 };
typedef struct { double sse[LAG_NP], n[LAG_NP]; } lag_unit;

static void lag_units(gap_ctx *g, double lag, lag_unit *u)
{
  memset(u, 0, g->nunit * sizeof *u);
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    gap_delay(tr->time, tr->base.i, tr->n, lag, tr->work.i);
    gap_delay(tr->time, tr->base.vr, tr->n, lag, tr->work.vr);
    for (size_t i = 0; i < tr->n; i++) {
      lag_unit *x = &u[gap_unit_of(tr, i)];
      double d = tr->im_raw[i] - tr->work.i[i];
      if (d == d) {
        x->sse[tr->regime[i]] += d * d;
        x->n[tr->regime[i]]++;
      }
      if (g->use[GAP_CV] && tr->vm_raw) {
        d = tr->vm_raw[i] - tr->work.vr[i];
        if (d == d) { x->sse[GAP_NREGIME] += d * d; x->n[GAP_NREGIME]++; }
      }
    }
  }
}

static double lag_nll(const gap_ctx *g, const lag_unit *u, const unsigned char *mask,
                      unsigned char want, const double *tau, double *m_out, double *sse_cur,
                      double *n_cur)
{
  lag_unit s;
  memset(&s, 0, sizeof s);
  for (size_t k = 0; k < g->nunit; k++) {
    if (mask && mask[k] != want) continue;
    for (int p = 0; p < LAG_NP; p++) { s.sse[p] += u[k].sse[p]; s.n[p] += u[k].n[p]; }
  }
  double nll = 0, m = 0;
  for (int p = 0; p < LAG_NP; p++) {
    if (!(s.n[p] > 0)) continue;
    int c = p < GAP_NREGIME ? GAP_CI : GAP_CV;
    double f = gap_chan_floor(c), mm = s.n[p] / tau[c];
    nll += 0.5 * mm * log(s.sse[p] / s.n[p] + f * f);
    m += mm;
  }
  if (m_out) *m_out = m;
  if (sse_cur) {
    *sse_cur = *n_cur = 0;
    for (int p = 0; p < GAP_NREGIME; p++) { *sse_cur += s.sse[p]; *n_cur += s.n[p]; }
  }
  return nll;
}

/* Cross-correlation of measured and simulated current on a 0.05 s lag
 * grid, per unit: the sum of the products (grid[unit][step]) and the
 * number of pairs in it (count[unit][step]).  The peak is taken of their
 * ratio: the sum alone leans towards lag 0, where a unit has the most
 * pairs, and a trip cut into 60 s blocks has 30 times as many ends as one
 * trip (1.02 s found for 1.5 s injected). */
enum { LAG_STEPS = 2 * GAP_MAXLAG_S * 20 };

static void lag_grids(gap_ctx *g, double *grid, double *count)
{
  memset(grid, 0, g->nunit * (LAG_STEPS + 1) * sizeof *grid);
  memset(count, 0, g->nunit * (LAG_STEPS + 1) * sizeof *count);
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    int ml = (int)ceil(GAP_MAXLAG_S / tr->dt_med);
    if (ml < 1 || (size_t)(2 * ml) >= tr->n) continue;
    double *acc = xmalloc((size_t)(2 * ml + 1) * sizeof *acc);
    double ma = 0, mb = 0;
    size_t m = 0;
    for (size_t i = 0; i < tr->n; i++)
      if (tr->im_raw[i] == tr->im_raw[i]) { ma += tr->base.i[i]; mb += tr->im_raw[i]; m++; }
    if (m) { ma /= (double)m; mb /= (double)m; }
    for (size_t a = 0; a < tr->n;) {
      size_t u = gap_unit_of(tr, a), b = a;
      while (b < tr->n && gap_unit_of(tr, b) == u) b++;
      memset(acc, 0, (size_t)(2 * ml + 1) * sizeof *acc);
      gap_xcorr_accum(tr->base.i + a, tr->im_raw + a, b - a, ml, ma, mb, acc);
      for (int s = 0; s <= LAG_STEPS; s++) {
        double lag = -GAP_MAXLAG_S + s * 0.05, x = lag / tr->dt_med + ml;
        int i = (int)floor(x);
        if (i < 0 || i >= 2 * ml) continue;
        double f = x - i, n0 = (double)(b - a) - fabs((double)(i - ml)),
               n1 = (double)(b - a) - fabs((double)(i + 1 - ml));
        grid[u * (LAG_STEPS + 1) + (size_t)s] += acc[i] + f * (acc[i + 1] - acc[i]);
        count[u * (LAG_STEPS + 1) + (size_t)s] += (n0 > 0 ? n0 : 0) + f * ((n1 > 0 ? n1 : 0) - (n0 > 0 ? n0 : 0));
      }
      a = b;
    }
    free(acc);
  }
}

static double lag_peak(const gap_ctx *g, const double *grid, const double *count,
                       const unsigned char *mask, unsigned char want)
{
  double sum[LAG_STEPS + 1] = { 0 }, cnt[LAG_STEPS + 1] = { 0 };
  for (size_t u = 0; u < g->nunit; u++) {
    if (mask && mask[u] != want) continue;
    for (int s = 0; s <= LAG_STEPS; s++) {
      sum[s] += grid[u * (LAG_STEPS + 1) + (size_t)s];
      cnt[s] += count[u * (LAG_STEPS + 1) + (size_t)s];
    }
  }
  for (int s = 0; s <= LAG_STEPS; s++) sum[s] = cnt[s] > 0 ? sum[s] / cnt[s] : 0;
  return gap_xcorr_peak(sum, LAG_STEPS / 2) * 0.05;
}

/* Autocorrelation time of the modelled current's residual (the lag's
 * own score; the scored channels' tau is gap_measure_tau's). */
static void lag_tau(gap_ctx *g, double *tau)
{
  for (int c = 0; c < GAP_NCH; c++) tau[c] = 1;
  for (int c = GAP_CI; c <= GAP_CV; c++) {
    double num = 0, den = 0;
    for (size_t t = 0; t < g->ntr; t++) {
      gap_trip *tr = &g->tr[t];
      const double *meas = c == GAP_CI ? tr->im_raw : tr->vm_raw;
      const double *sim = c == GAP_CI ? tr->base.i : tr->base.vr;
      if (!meas) continue;
      double *r = xmalloc_d(tr->n);
      size_t m = 0;
      for (size_t i = 0; i < tr->n; i++) { r[i] = meas[i] - sim[i]; m += r[i] == r[i]; }
      if (m > 1) {
        double tv = gap_autocorr_time(r, NULL, tr->brk, tr->n, tr->batch);
        num += (double)m;
        den += (double)m / tv;
      }
      free(r);
    }
    if (den > 0) tau[c] = num / den;
  }
}

/* The lag minimising the NLL of the units in mask (want), on the grid of
 * per-unit scores us[k] at lag lag0 + (k - LAG_NG) LAG_DG, refined by a
 * parabola through the best grid point and its neighbours. */
enum { LAG_NG = 20 };
static const double LAG_DG = 0.05;

static double lag_min(const gap_ctx *g, lag_unit *const *us, double lag0, const unsigned char *mask,
                      unsigned char want, const double *tau)
{
  double f[2 * LAG_NG + 1];
  int best = 0;
  for (int k = 0; k <= 2 * LAG_NG; k++) {
    f[k] = lag_nll(g, us[k], mask, want, tau, NULL, NULL, NULL);
    if (f[k] < f[best]) best = k;
  }
  double off = 0;
  if (best > 0 && best < 2 * LAG_NG) {
    double den = f[best - 1] - 2 * f[best] + f[best + 1];
    if (den > 0) off = 0.5 * (f[best - 1] - f[best + 1]) / den;
  }
  return lag0 + (best - LAG_NG + off) * LAG_DG;
}

/* The time lag: the cross-correlation's peak over all the data places a
 * grid of +-1 s; on it each fold's training units give the lag of least
 * NLL, which is scored on its held-out units against none; the lag
 * reported (and removed when selected) is the all-data one. */
void gap_time_lag(gap_ctx *g)
{
  gap_result *r = &g->res[GAP_E_TIME_LAG];
  double *grid = xmalloc_d(g->nunit * (LAG_STEPS + 1)), *count = xmalloc_d(g->nunit * (LAG_STEPS + 1));
  lag_unit *u0 = xmalloc(g->nunit * sizeof *u0), *u1 = xmalloc(g->nunit * sizeof *u1);
  lag_unit *us[2 * LAG_NG + 1];
  unsigned char *mask = xmalloc(g->nunit);
  double tau[GAP_NCH], m = 0;
  lag_tau(g, tau);
  lag_grids(g, grid, count);
  double lag0 = lag_peak(g, grid, count, NULL, 0);
  for (int k = 0; k <= 2 * LAG_NG; k++) {
    us[k] = xmalloc(g->nunit * sizeof *us[k]);
    lag_units(g, lag0 + (k - LAG_NG) * LAG_DG, us[k]);
  }
  double lag = lag_min(g, us, lag0, NULL, 0, tau);
  r->applicable = r->fitted = true;
  r->round = 0;
  r->par[0] = lag;
  /* uncertainty: curvature of the all-data NLL in the lag */
  double h = 0.1, f[3];
  for (int k = 0; k < 3; k++) {
    lag_units(g, lag + (k - 1) * h, u1);
    f[k] = lag_nll(g, u1, NULL, 0, tau, NULL, NULL, NULL);
  }
  double H = (f[0] - 2 * f[1] + f[2]) / (h * h);
  r->sd[0] = H > 0 ? sqrt(1 / H) : NAN_D;
  /* cross-validated: each fold's lag from its training units, scored on
   * its held-out ones against none */
  lag_units(g, 0, u0);
  double d = 0, sse[2] = { 0, 0 }, nn = 0;
  for (int rep = 0; rep < g->nrep; rep++)
    for (int fo = 0; fo < g->nfold; fo++) {
      if (!gap_fold_mask(g, rep, fo, mask)) continue;
      double lf = lag_min(g, us, lag0, mask, 2, tau), s0, s1, n0, n1, mm;
      lag_units(g, lf, u1);
      double a = lag_nll(g, u0, mask, 1, tau, NULL, &s0, &n0);
      double b = lag_nll(g, u1, mask, 1, tau, &mm, &s1, &n1);
      d += (b - a) / g->nrep;
      if (rep == 0) { sse[0] += s0; sse[1] += s1; nn += n0; m += mm; }
    }
  r->dbic = 2 * d + log(m > 1 ? m : 1);
  r->ho_rmse[0] = nn > 0 ? sqrt(sse[0] / nn) : NAN_D;
  r->ho_rmse[1] = nn > 0 ? sqrt(sse[1] / nn) : NAN_D;
  r->ho_volt[0] = r->ho_volt[1] = NAN_D;
  r->ho_soc[0] = r->ho_soc[1] = NAN_D;
  r->ho_energy[0] = r->ho_energy[1] = NAN_D;
  r->energy_kwh = 0;
  r->selected = r->dbic < -g->bic_min;
  g->lag_applied = r->selected ? lag : 0;
  for (size_t t = 0; t < g->ntr; t++) shift_measured(&g->tr[t], g->lag_applied);
  if (r->selected) g->sel[g->nsel++] = GAP_E_TIME_LAG;
  for (int k = 0; k <= 2 * LAG_NG; k++) free(us[k]);
  free(grid);
  free(count);
  free(u0);
  free(u1);
  free(mask);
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
 * SOC too), the logged drive, and its simulation buffers. */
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
  /* a channel with no value in it counts as absent */
  tr->tm = t->ch[CH_TORQUE] && t->nmissing[CH_TORQUE] < n ? dup_or_null(t->ch[CH_TORQUE], n)
                                                         : NULL;
  if (tr->vm && t->nmissing[CH_VOLTAGE] == n) {
    free(tr->vm);
    free(tr->vm_raw);
    tr->vm = tr->vm_raw = NULL;
  }
  tr->sm = NULL;
  if (t->ch[CH_SOC] && t->nmissing[CH_SOC] < n) {
    tr->sm = xmalloc_d(n);
    for (size_t i = 0; i < n; i++) tr->sm[i] = t->ch[CH_SOC][i] / 100;
  }
  tr->s.k.soc_ref = tr->sm;
  /* the logged drive, where torque, voltage and current are all logged */
  tr->cond = tr->tm && tr->vm;
  tr->tmw = tr->eta_log = NULL;
  if (tr->cond) {
    const ev_vehicle *v = &m->veh.v;
    tr->tmw = xmalloc_d(n);
    tr->eta_log = xmalloc_d(n);
    for (size_t i = 0; i < n; i++) {
      double w = tr->s.k.omega[i], tq = tr->tm[i];
      tr->tmw[i] = tq * w;
      tr->eta_log[i] = tq == tq ? ev_motor_efficiency(v, tq, w * EV_RPM_PER_RAD_S) : 1;
    }
  }
  tr->pm = xmalloc_d(n);
  tr->pmw = xmalloc_d(n);
  tr->tq = tr->tm ? xmalloc_d(n) : NULL;
  tr->brk = xcalloc(n ? n : 1, 1);
  tr->blk = xcalloc(n ? n : 1, sizeof *tr->blk);
  for (size_t i = 0; i < n; i++) tr->blk[i] = (unsigned)((tr->time[i] - tr->time[0]) / GAP_BLOCK_S);
  simout_alloc(&tr->base, n, tr->tm != NULL);
  simout_alloc(&tr->cur, n, tr->tm != NULL);
  simout_alloc(&tr->fin, n, tr->tm != NULL);
  simout_alloc(&tr->work, n, tr->tm != NULL);
  tr->dt_med = median_dt(tr->time, n);
  size_t bl = (size_t)(GAP_BLOCK_S / tr->dt_med + 0.5);
  tr->batch = bl < 2 ? 2 : bl;
  tr->fold = -1;
}

void gap_free_trip(gap_trip *tr)
{
  sim_trip_free(&tr->s);
  free(tr->regime);
  free(tr->im_raw); free(tr->im); free(tr->vm_raw); free(tr->vm); free(tr->sm);
  free(tr->tmw); free(tr->eta_log);
  free(tr->pm); free(tr->pmw); free(tr->tq); free(tr->tm); free(tr->brk); free(tr->blk);
  simout_free(&tr->base);
  simout_free(&tr->cur);
  simout_free(&tr->fin);
  simout_free(&tr->work);
  trip_free(&tr->t);
}

/* ------------------------------------------------------------ folds */

/* Units: each trip, or (one trip, no --train) each of its 60 s blocks.
 * Folds: with --train one fixed split (the --train trips train, the
 * others are held out); else k folds, the units dealt at random
 * (--fold-seed) -- trips as they come, blocks in runs of k, one of each
 * run to every fold, so each fold holds blocks from the whole trip.  The
 * deal is repeated nrep times with different draws and the held-out
 * scores averaged, so that no single deal decides a selection. */
void gap_make_folds(gap_ctx *g)
{
  bool blocks = g->ntr == 1 && g->ntrain == 0;
  g->fold_mode = blocks ? "blocks" : "trips";
  g->nunit = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    tr->unit0 = g->nunit;
    tr->nunit = blocks ? (size_t)tr->blk[tr->n - 1] + 1 : 1;
    g->nunit += tr->nunit;
    for (size_t i = 0; i < tr->n; i++)
      tr->brk[i] = i == 0 || (blocks && tr->blk[i] != tr->blk[i - 1]);
  }
  int k = g->nfold;
  if (g->ntrain > 0) {
    g->nfold = g->nrep = 1;
  } else if (blocks) {
    if (k == 0) k = g->nunit >= 2 * GAP_FOLDS_DEFAULT ? GAP_FOLDS_DEFAULT : 2;
    if ((size_t)k > g->nunit) k = (int)g->nunit;
    g->nfold = k < 2 ? 2 : k;
  } else {
    if (k == 0) k = GAP_FOLDS_DEFAULT;
    if ((size_t)k > g->ntr) k = (int)g->ntr;
    g->nfold = k;
    if ((size_t)k == g->ntr) g->nrep = 1;   /* leave one out: every deal is the same */
  }
  free(g->ufold);
  g->ufold = xmalloc((size_t)g->nrep * (g->nunit ? g->nunit : 1));
  for (int r = 0; r < g->nrep; r++) {
    unsigned char *uf = g->ufold + (size_t)r * g->nunit;
    gap_rng rng = { g->fold_seed * 0x9e3779b97f4a7c15ull + (uint64_t)r * 0xd1b54a32d192ed03ull + 1 };
    if (g->ntrain > 0) {
      for (size_t t = 0; t < g->ntr; t++) uf[g->tr[t].unit0] = g->tr[t].is_train ? 255 : 0;
      continue;
    }
    /* a random permutation of the units, then fold = position mod k
     * (blocks: a permutation within each run of k consecutive blocks) */
    size_t n = g->nunit, *perm = xmalloc(n * sizeof *perm);
    for (size_t u = 0; u < n; u++) perm[u] = u;
    size_t run = blocks ? (size_t)g->nfold : n;
    for (size_t s = 0; s < n; s += run) {
      size_t e = s + run < n ? s + run : n;
      for (size_t u = e - 1; u > s; u--) {
        size_t j = s + (size_t)(gap_rng_next(&rng) % (u - s + 1));
        size_t x = perm[u]; perm[u] = perm[j]; perm[j] = x;
      }
    }
    for (size_t p = 0; p < n; p++) uf[perm[p]] = (unsigned char)(blocks ? p % run : p % (size_t)g->nfold);
    free(perm);
  }
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    unsigned char f = g->ufold[tr->unit0];
    tr->fold = blocks || f == 255 ? -1 : f;
  }
}

size_t gap_fold_mask(const gap_ctx *g, int r, int f, unsigned char *mask)
{
  const unsigned char *uf = g->ufold + (size_t)r * g->nunit;
  size_t n = 0;
  for (size_t u = 0; u < g->nunit; u++) {
    mask[u] = uf[u] == f ? 1 : 2;
    n += mask[u] == 1;
  }
  return n;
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

static void compare(const gap_trip *tr, const gap_simout *o, sim_metrics *r)
{
  sim_meas ms = { tr->n, tr->s.k.dt, tr->im, tr->vm, tr->sm };
  sim_compare(&ms, o->i, o->v, o->soc, r);
}

void gap_trip_summary(const gap_trip *tr, const gap_simout *o, gap_summary *s)
{
  sim_metrics r;
  compare(tr, o, &r);
  summary_from(r.sse_current, r.n_cur, r.m_battery_j, r.s_battery_j, r.soc_end_error_pp, s);
}

void gap_summary_of(gap_ctx *g, const gap_aug *aug, bool final, gap_summary *s)
{
  double sse = 0, em = 0, es = 0, dsoc = 0;
  size_t n = 0, ns = 0, ne = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    gap_simout *o = final ? &tr->fin : &tr->base;
    gap_predict(g, tr, aug, o);
    sim_metrics r;
    compare(tr, o, &r);
    summary_from(r.sse_current, r.n_cur, r.m_battery_j, r.s_battery_j, r.soc_end_error_pp,
                 &tr->sum[final]);
    sse += r.sse_current;
    n += r.n_cur;
    if (r.n_energy) { em += r.m_battery_j; es += r.s_battery_j; ne++; }
    if (isfinite(r.soc_end_error_pp)) { dsoc += r.soc_end_error_pp; ns++; }
  }
  summary_from(sse, n, ne ? em : NAN_D, ne ? es : NAN_D, ns ? dsoc / (double)ns : NAN_D, s);
}
