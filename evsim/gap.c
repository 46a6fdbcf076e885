/* gap.c: `evsim gap`, the sim-to-real gap of one model on real logs.
 *
 * Three answers, in this order (see the README for the JSON schema):
 *  1. residuals: every trip is simulated with the model as configured; the
 *     time offset between the speed and current channels is estimated by
 *     cross-correlation (+-3 s, sub-sample) and removed when it matters;
 *     residual = measured - simulated (current, voltage, SOC);
 *  2. where: the squared current error and the signed energy error split
 *     by regime and by bins of speed, acceleration, grade, SOC and ambient
 *     temperature, each share with a moving-block bootstrap CI, and the
 *     worst contiguous segments (change points of the cumulative residual);
 *  3. which and how far: every effect of effects.c is fitted on training
 *     data and scored on held-out data (other trips when several are
 *     given, else alternating 60 s blocks); effects are added greedily
 *     while the held-out BIC improves; effects whose residual sensitivities
 *     point the same way are reported as one collinear group.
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
 * a second.  BIC = 2 NLL
 * + k ln(sum m) on held-out samples; an effect joins when it lowers it by
 * more than --bic-min (6, "strong"), or when --force names it (a
 * calibration: the parameters of effects the model is known to lack, fitted
 * jointly whatever the BIC says).  Candidates after the first are
 * fitted jointly with the effects already selected (Nelder-Mead), and a
 * cheap three-point look (screen) skips the full search for effects that
 * cannot reach the threshold.
  */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "evsim.h"

enum { GAP_BLOCK_S = 60, GAP_MAXLAG_S = 3, GAP_MAX_ROUNDS = 6, GAP_BOOT = 400,
       GAP_MAX_SEGMENTS = 8, GAP_SENS_PER = 4 };
/* Selection threshold on the held-out BIC drop: 6 is "strong" evidence
 * (Kass and Raftery); --bic-min changes it. */
static double GAP_BIC_MIN = 6;
static const double GAP_COLLINEAR = 0.95;   /* |cos| of two sensitivities */
static const double soc_floor = 1e-5, cur_floor = 1e-3, volt_floor = 1e-3, tq_floor = 1e-2;

/* ------------------------------------------------------------ scores */

static double chan_floor(int c)
{
  return c == GAP_CI ? cur_floor : c == GAP_CV ? volt_floor : c == GAP_CT ? tq_floor : soc_floor;
}

/* Adds trip tr's samples of fold `fold` to s.  Current and voltage count
 * per sample.  SOC counts per 60 s block, as the measured minus simulated
 * change of SOC over the block: a logged SOC is itself a coulomb count of
 * a noisy current, so its residual is a random walk even for a perfect
 * model, and a random walk fitted sample by sample looks like a trend
 * that any effect could "explain"; its increments are independent. */
static void score_add(gap_score *s, const gap_trip *tr, const gap_simout *o, int fold)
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
      s->e_meas += vm * tr->im[i] * tr->k.dt[i];
      s->e_sim += o->v[i] * o->i[i] * tr->k.dt[i];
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
static double score_nll(const gap_ctx *g, const gap_score *s, int fold)
{
  double nll = 0;
  for (int c = 0; c < GAP_NCH; c++) {
    if (!s->n[c] || !g->use[c]) continue;
    double f = chan_floor(c);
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

static double score_m(const gap_ctx *g, const gap_score *s, int fold)
{
  double m = 0;
  for (int c = 0; c < GAP_NCH; c++)
    if (s->n[c] && g->use[c]) m += (double)s->n[c] / g->tau[fold][c];
  return m;
}

static double score_rmse(const gap_score *s, int c)
{
  return s->n[c] ? sqrt(s->sse[c] / (double)s->n[c]) : GAP_NAN;
}

/* RMSE of the SOC trajectory (not of its block increments), in pp */
static double soc_rmse_pp(const gap_score *s)
{
  return s->soc_n ? 100 * sqrt(s->soc_sse / (double)s->soc_n) : GAP_NAN;
}

/* ------------------------------------------------------------ simulation */

/* Does trip tr take part in scoring fold `fold`? */
static bool trip_in_fold(const gap_trip *tr, int fold)
{
  return tr->has_fold[fold];
}

/* Simulates trip tr under aug into o; `drive` says whether the drive stage
 * must be re-run (else the cached tr->pm of g->base is used). */
static void sim_trip(const gap_ctx *g, gap_trip *tr, const gap_aug *aug, bool drive,
                     gap_simout *o)
{
  const double *pm = tr->pm;
  if (drive) {
    gap_drive(&g->m, aug, &tr->k, tr->pmw, tr->tm ? o->tq : NULL);
    pm = tr->pmw;
  } else if (tr->tm) {
    memcpy(o->tq, tr->tq, tr->n * sizeof *o->tq);
  }
  gap_battery(&g->m, aug, &tr->k, pm, o);
}

/* Score of aug on fold over all trips. */
static void eval_fold(gap_ctx *g, const gap_aug *aug, bool drive, int fold, gap_score *s)
{
  memset(s, 0, sizeof *s);
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    if (!trip_in_fold(tr, fold)) continue;
    sim_trip(g, tr, aug, drive, &tr->work);
    score_add(s, tr, &tr->work, fold);
    g->nsim++;
  }
}

static double total_energy(gap_ctx *g, const gap_aug *aug, bool drive)
{
  double e = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    sim_trip(g, tr, aug, drive, &tr->work);
    e += tr->work.e_int_j;
  }
  return e;
}

/* Re-caches every trip's drive stage for the base model. */
static void cache_drive(gap_ctx *g)
{
  for (size_t t = 0; t < g->ntr; t++)
    gap_drive(&g->m, &g->base, &g->tr[t].k, g->tr[t].pm, g->tr[t].tm ? g->tr[t].tq : NULL);
}

/* The cached base's battery stage (and torque) into o. */
static void base_outputs(gap_ctx *g, gap_trip *tr, gap_simout *o)
{
  gap_battery(&g->m, &g->base, &tr->k, tr->pm, o);
  if (tr->tm) memcpy(o->tq, tr->tq, tr->n * sizeof *o->tq);
}

/* ------------------------------------------------------------ effects */

/* Search box, neutral start, probe (a realistic size for the sensitivity)
 * and Hessian step of each effect's parameters. */
typedef struct {
  double lo[GAP_PMAX], hi[GAP_PMAX], probe[GAP_PMAX], h[GAP_PMAX];
} effect_box;

static bool effect_setup(const gap_ctx *g, int e, effect_box *b)
{
  const ev_vehicle *v = &g->m.v;
  memset(b, 0, sizeof *b);
  switch ((gap_effect)e) {
  case GAP_E_AUX_LOAD:
    *b = (effect_box){ { -3000 }, { 12000 }, { 500 }, { 20 } };
    return true;
  case GAP_E_AUX_TEMP:
    /* the probe is the steady term alone (the collinearity check compares
     * it with aux_load); the warm-up starts at none */
    *b = (effect_box){ { -200, -400 }, { 800, 3000 }, { 50, 0 }, { 2, 8 } };
    return g->amb_below_set > 0;
  case GAP_E_REGEN_CUTOFF:
    *b = (effect_box){ { 0, 0 }, { 40, 25 }, { 12, 5 }, { 0.5, 0.5 } };
    return g->regen_pmax > 0;
  case GAP_E_REGEN_CAP:
    *b = (effect_box){ { 0.05 * g->regen_pmax }, { 1.02 * g->regen_pmax },
                       { 0.5 * g->regen_pmax }, { 0.01 * g->regen_pmax } };
    return g->regen_pmax > 2000;
  case GAP_E_MASS:
    *b = (effect_box){ { -0.4 * v->mass_kg }, { 1.0 * v->mass_kg }, { 100 }, { 10 } };
    return true;
  case GAP_E_ROLLING:
    *b = (effect_box){ { 0 }, { 4 }, { 1.2 }, { 0.02 } };
    return v->rolling_resistance > 0;
  case GAP_E_DRAG:
    *b = (effect_box){ { 0.2 }, { 3 }, { 1.2 }, { 0.02 } };
    return v->drag_coefficient * v->frontal_area_m2 > 0;
  case GAP_E_GRADE:
    *b = (effect_box){ { -6 }, { 6 }, { 0.5 }, { 0.05 } };
    return true;
  case GAP_E_TIME_LAG:
    *b = (effect_box){ { -GAP_MAXLAG_S }, { GAP_MAXLAG_S }, { 0.5 }, { 0.05 } };
    return true;
  case GAP_E_BATTERY_R:
    *b = (effect_box){ { 0.05 }, { 6 }, { 1.3 }, { 0.02 } };
    return true;
  case GAP_E_CAPACITY:
    *b = (effect_box){ { 0.3 * v->capacity_ah }, { 2.0 * v->capacity_ah },
                       { 0.9 * v->capacity_ah }, { 0.005 * v->capacity_ah } };
    return g->has_soc;
  case GAP_E_MOTOR_EFF:
    *b = (effect_box){ { 0.6 }, { 1.15 }, { 0.97 }, { 0.005 } };
    return true;
  default:
    return false;
  }
}

/* One search: effect e's parameters vary on top of `trial`. */
typedef struct {
  gap_ctx *g;
  int e, fold;
  bool drive, joint_hint;
  gap_aug trial;
} fit_ctx;

static fit_ctx fit_context(gap_ctx *g, int e, const gap_aug *trial)
{
  fit_ctx c;
  c.g = g;
  c.e = e;
  c.fold = 0;
  /* the cached drive stage belongs to g->base: re-run it when e acts
   * there or the trial differs from the base in a drive effect */
  c.drive = gap_effects[e].stage == GAP_STAGE_DRIVE;
  for (int k = 0; k < GAP_EFFECT_COUNT; k++)
    if (gap_effects[k].stage == GAP_STAGE_DRIVE &&
        memcmp(trial->p[k], g->base.p[k], sizeof trial->p[k]) != 0)
      c.drive = true;
  c.trial = *trial;
  c.joint_hint = true;
  return c;
}

static void with_params(const gap_ctx *g, int e, const double *x, gap_aug *a)
{
  *a = g->base;
  for (int j = 0; j < gap_effects[e].nparam; j++) a->p[e][j] = x[j];
}

static double fit_fn(void *vctx, const double *x)
{
  fit_ctx *c = vctx;
  gap_aug a = c->trial;
  gap_score s;
  for (int j = 0; j < gap_effects[c->e].nparam; j++) a.p[c->e][j] = x[j];
  eval_fold(c->g, &a, c->drive, c->fold, &s);
  return score_nll(c->g, &s, c->fold);
}

/* fit_fn that also hands back the score. */
static double fit_score(fit_ctx *c, double x, gap_score *s)
{
  gap_aug a = c->trial;
  a.p[c->e][0] = x;
  eval_fold(c->g, &a, c->drive, c->fold, s);
  return score_nll(c->g, s, c->fold);
}

/* The pieces of a score that the NLL logs separately: the current per
 * regime, then voltage and SOC, then the torque per regime.  Returns
 * false past the last one. */
static bool score_piece(const gap_ctx *g, const gap_score *s, int k, double *sse, size_t *n,
                        int *chan)
{
  if (k < GAP_NREGIME) {
    *sse = s->reg_sse[k];
    *n = s->reg_n[k];
    *chan = GAP_CI;
    return true;
  }
  k -= GAP_NREGIME;
  if (k >= 2 + GAP_NREGIME) return false;
  if (k >= 2) {
    *chan = GAP_CT;
    *sse = g->use[GAP_CT] ? s->tq_sse[k - 2] : 0;
    *n = g->use[GAP_CT] ? s->tq_n[k - 2] : 0;
    return true;
  }
  *chan = k == 0 ? GAP_CV : GAP_CS;
  *sse = g->use[*chan] ? s->sse[*chan] : 0;
  *n = g->use[*chan] ? s->n[*chan] : 0;
  return true;
}

/* An optimistic gain from three scores at x0 - h, x0, x0 + h: each piece's
 * SSE is close to a parabola in a small effect's parameter (the residual
 * is close to linear in it), so each piece's own best is read off its
 * parabola, and the largest m/2 log(SSE0 / SSEmin) is returned.  The NLL
 * itself, a sum of logs, is not close to a parabola: a fit that takes one
 * SSE down by orders of magnitude (a capacity that matches the SOC) looks
 * small to a parabola through the NLL, and small next to the current's
 * pieces to any local weighting of them. */
static double sse_gain(const gap_ctx *g, const gap_score *sm, const gap_score *s0,
                       const gap_score *sp, double h)
{
  double best = 0, sse[3];
  size_t n;
  int ch;
  for (int k = 0; score_piece(g, s0, k, &sse[1], &n, &ch); k++) {
    if (!n) continue;
    score_piece(g, sm, k, &sse[0], &n, &ch);
    score_piece(g, sp, k, &sse[2], &n, &ch);
    double a = (sse[2] - 2 * sse[1] + sse[0]) / (2 * h * h), b = (sse[2] - sse[0]) / (2 * h);
    if (!(a > 0)) continue;
    double x = -b / (2 * a), q = sse[1] + b * x + a * x * x;
    double f = chan_floor(ch), m = (double)n / g->tau[0][ch];
    if (q < 0) q = 0;
    double gain = 0.5 * m * (log(sse[1] / (double)n + f * f) - log(q / (double)n + f * f));
    if (gain > best) best = gain;
  }
  return best;
}

static double fit_fn1(void *vctx, double x)
{
  return fit_fn(vctx, &x);
}

/* A cheap look before a full fit: for a smooth effect, a parabola through
 * the training NLL at neutral and neutral +- a quarter probe predicts the
 * best decrease; for the threshold effects (cap, cutoff), two probe
 * values.  An effect that cannot gain GAP_SCREEN in training NLL cannot
 * pass the held-out BIC either (that needs about ln(m)/2 + 3), so it keeps
 * the screen's estimate and is not searched.  Returns true if screened. */
static const double GAP_SCREEN = 3;

static bool screen(gap_ctx *g, int e, const effect_box *b, fit_ctx *c, gap_result *r)
{
  gap_aug n;
  gap_aug_neutral(&g->m, &n);
  double f0 = score_nll(g, &g->base_train, 0), gain, x[GAP_PMAX];
  double nx = g->base.p[e][0];
  if (e == GAP_E_REGEN_CAP || e == GAP_E_REGEN_CUTOFF) {
    double pa[2][GAP_PMAX] = { { 0.5 * g->regen_pmax }, { 0.8 * g->regen_pmax } };
    if (e == GAP_E_REGEN_CUTOFF) {
      pa[0][0] = 6; pa[0][1] = 5; pa[1][0] = 12; pa[1][1] = 5;
    }
    double fa = fit_fn(c, pa[0]), fb = fit_fn(c, pa[1]);
    gain = f0 - (fa < fb ? fa : fb);
    memcpy(x, fa < fb ? pa[0] : pa[1], sizeof x);
    if (gain >= GAP_SCREEN) return false;
    /* no gain at either probe: report the neutral effect */
    if (gain <= 0) memcpy(x, n.p[e], sizeof x);
    for (int j = 0; j < GAP_PMAX; j++) { r->par[j] = x[j]; r->sd[j] = GAP_NAN; }
  } else {
    double h = 0.25 * (b->probe[0] - n.p[e][0]);
    double xp = nx + h, xm = nx - h;
    gap_score sp, sm;
    double fp = fit_score(c, xp, &sp), fm = fit_score(c, xm, &sm);
    double gs = sse_gain(g, &sm, &g->base_train, &sp, h);
    double cur = (fp - 2 * f0 + fm) / (h * h), slope = (fp - fm) / (2 * h);
    /* With effects already selected, what matters is the gain when they
     * are refitted too: the curvature left after projecting out their
     * directions (a Schur complement, the selected block taken as
     * diagonal).  An effect that mostly says what a selected one says
     * gains little; one that corrects a selected one can gain a lot. */
    double cross = 0;
    for (int k = 0; k < g->nsel && cur > 0; k++) {
      int s = g->sel[k];
      if (s == GAP_E_TIME_LAG || gap_effects[s].nparam != 1) continue;
      gap_result *rs = &g->res[s];
      effect_box bs;
      effect_setup(g, s, &bs);
      double hs = rs->sd[0] == rs->sd[0] && rs->sd[0] > bs.h[0] ? rs->sd[0] : bs.h[0];
      gap_aug t = g->base;
      t.p[s][0] += hs;
      fit_ctx cs = fit_context(g, e, &t);
      /* fit_fn reads all of e's parameters: the others stay at the base */
      double x0[GAP_PMAX], x1[GAP_PMAX];
      memcpy(x0, g->base.p[e], sizeof x0);
      memcpy(x1, g->base.p[e], sizeof x1);
      x0[0] = nx;
      x1[0] = xp;
      double fs0 = fit_fn(&cs, x0), fsp = fit_fn(&cs, x1);
      double hss = 2 * (fs0 - f0) / (hs * hs);
      double hse = (fsp - fs0 - fp + f0) / (hs * h);
      if (hss > 0) cross += hse * hse / hss;
    }
    if (cur > 0 && cross > 0) cur = cross < 0.95 * cur ? cur - cross : 0.05 * cur;
    if (cur > 0) {
      gain = slope * slope / (2 * cur);
      x[0] = nx - slope / cur;
    } else {
      gain = f0 - (fp < fm ? fp : fm);
      x[0] = fp < fm ? xp : xm;
    }
    /* the joint refit is worth its cost only when the Schur gain says so
     * or the solo fit gains (see fit_effect) */
    c->joint_hint = gain >= GAP_SCREEN;
    if (gain >= GAP_SCREEN || gs >= GAP_SCREEN) return false;
    if (x[0] < b->lo[0]) x[0] = b->lo[0];
    if (x[0] > b->hi[0]) x[0] = b->hi[0];
    r->par[0] = x[0];
    r->sd[0] = cur > 0 ? sqrt(1 / cur) : GAP_NAN;
    for (int j = 1; j < GAP_PMAX; j++) { r->par[j] = g->base.p[e][j]; r->sd[j] = GAP_NAN; }
  }
  r->nll_train = f0 - gain;
  r->screened = true;
  return true;
}

/* Joint refit of a candidate e with the selected effects, by Nelder-Mead
 * over all their parameters at once (up to GAP_NM_MAX; beyond that, by
 * cycles of 1-D searches).  Greedy selection alone would let the first
 * effect keep what belongs to the second (a heater's power taking the
 * winter tyres' share), and coordinate descent crawls along exactly such
 * a collinear valley. */
typedef struct {
  fit_ctx c;
  int n, eff[GAP_NM_MAX], par[GAP_NM_MAX];
} joint_ctx;

/* The search box of a joint fit: start, bounds, initial step (ksd
 * standard errors where the effect has one, else ten Hessian steps, and
 * never under ksd of those) and Hessian step of every parameter. */
typedef struct {
  double x[GAP_NM_MAX], lo[GAP_NM_MAX], hi[GAP_NM_MAX], step[GAP_NM_MAX], h[GAP_NM_MAX];
} joint_box;

/* Appends effect s's parameters, started from `from`; false when they do
 * not fit in GAP_NM_MAX. */
static bool joint_add(const gap_ctx *g, joint_ctx *j, joint_box *jb, int s, const gap_aug *from,
                      double ksd)
{
  effect_box b;
  effect_setup(g, s, &b);
  if (j->n + gap_effects[s].nparam > GAP_NM_MAX) return false;
  for (int p = 0; p < gap_effects[s].nparam; p++) {
    int n = j->n++;
    jb->x[n] = from->p[s][p];
    jb->lo[n] = b.lo[p];
    jb->hi[n] = b.hi[p];
    jb->h[n] = b.h[p];
    double sd = g->res[s].sd[p];
    jb->step[n] = sd == sd && sd > 0 ? ksd * sd : 10 * b.h[p];
    if (jb->step[n] < ksd * b.h[p]) jb->step[n] = ksd * b.h[p];
    j->eff[n] = s;
    j->par[n] = p;
  }
  return true;
}

static double joint_fn(void *vctx, const double *x)
{
  joint_ctx *j = vctx;
  gap_aug a = j->c.trial;
  gap_score s;
  for (int k = 0; k < j->n; k++) a.p[j->eff[k]][j->par[k]] = x[k];
  eval_fold(j->c.g, &a, true, 0, &s);
  return score_nll(j->c.g, &s, 0);
}

static void joint_refit(gap_ctx *g, int e, gap_aug *trial)
{
  joint_ctx j;
  joint_box jb;
  double f;
  j.c = fit_context(g, e, trial);
  j.n = 0;
  for (int k = 0; k <= g->nsel; k++) {
    int s = k < g->nsel ? g->sel[k] : e;
    if (s == GAP_E_TIME_LAG || (k < g->nsel && s == e)) continue;
    if (!joint_add(g, &j, &jb, s, trial, 4)) return;   /* too many: keep the greedy fit */
  }
  if (j.n < 2) return;
  double *x = jb.x, *lo = jb.lo, *hi = jb.hi, *step = jb.step;
  gap_nelder_mead(joint_fn, &j, j.n, x, step, lo, hi, 1e-3, 40 * j.n, &f);
  for (int k = 0; k < j.n; k++) trial->p[j.eff[k]][j.par[k]] = x[k];
}

/* Fits effect e on the training fold on top of g->base; fills r->par, sd,
 * nll_train. */
static void fit_effect(gap_ctx *g, int e, gap_result *r)
{
  effect_box b;
  fit_ctx c = fit_context(g, e, &g->base);
  int np = gap_effects[e].nparam;
  long nsim0 = g->nsim;
  effect_setup(g, e, &b);
  double x[GAP_PMAX] = { 0 }, f = 0;
  r->joint = g->base;
  if (!g->forced[e] && screen(g, e, &b, &c, r)) {
    for (int j = 0; j < np; j++) r->joint.p[e][j] = r->par[j];
    r->nsim_fit = g->nsim - nsim0;
    return;
  }
  if (np == 1) {
    int nev;
    x[0] = gap_brent_min(fit_fn1, &c, b.lo[0], b.hi[0], (b.hi[0] - b.lo[0]) * 2e-4, 40,
                         &f, &nev);
  } else if (e == GAP_E_REGEN_CUTOFF) {
    /* A coarse scan of the cutoff speed with the default ramp finds the
     * basin; Nelder-Mead then refines speed and ramp together. */
    double best = GAP_INF;
    for (double s = 0; s <= b.hi[0]; s += 4) {
      double y[2] = { s, 5 };
      double fy = fit_fn(&c, y);
      if (fy < best) { best = fy; x[0] = y[0]; x[1] = y[1]; }
    }
    double step[2] = { 2, 2 };
    gap_nelder_mead(fit_fn, &c, 2, x, step, b.lo, b.hi, 1e-4, 60, &f);
  } else {
    /* a smooth two-parameter effect: Nelder-Mead from neutral with steps
     * of a fifth of the probe (the warm-up's, of the steady term's) */
    gap_aug n;
    gap_aug_neutral(&g->m, &n);
    double step[GAP_PMAX];
    for (int j = 0; j < np; j++) {
      x[j] = g->base.p[e][j];
      double pr = b.probe[j] - n.p[e][j];
      step[j] = pr != 0 ? 0.2 * pr : 0.2 * (b.probe[0] - n.p[e][0]) * (b.hi[j] / b.hi[0]);
      if (fabs(step[j]) < 4 * b.h[j]) step[j] = 4 * b.h[j];
    }
    gap_nelder_mead(fit_fn, &c, np, x, step, b.lo, b.hi, 1e-4, 80, &f);
  }
  for (int j = 0; j < np; j++) r->par[j] = x[j];
  r->nll_train = f;
  /* Uncertainty from the curvature of the training NLL (the observed
   * information), steps kept inside the box. */
  double h[GAP_PMAX], H[GAP_PMAX * GAP_PMAX], inv[GAP_PMAX * GAP_PMAX];
  for (int j = 0; j < np; j++) {
    h[j] = b.h[j];
    if (x[j] - h[j] < b.lo[j]) x[j] = b.lo[j] + h[j];
    if (x[j] + h[j] > b.hi[j]) x[j] = b.hi[j] - h[j];
  }
  double fx = fit_fn(&c, x);
  gap_hessian(fit_fn, &c, np, x, h, fx, H);
  bool ok = gap_invert_spd(np, H, inv);
  for (int j = 0; j < np; j++) r->sd[j] = ok ? sqrt(inv[j * np + j]) : GAP_NAN;
  for (int j = 0; j < np; j++) r->joint.p[e][j] = r->par[j];
  double f0 = score_nll(g, &g->base_train, 0);
  if (g->nsel > 0 && (c.joint_hint || g->forced[e] || f0 - r->nll_train >= GAP_SCREEN))
    joint_refit(g, e, &r->joint);
  for (int j = 0; j < np; j++) r->par[j] = r->joint.p[e][j];
  r->nsim_fit = g->nsim - nsim0;
}

static double energy_pct(const gap_score *s)
{
  return s->e_meas != 0 ? 100 * (s->e_meas - s->e_sim) / fabs(s->e_meas) : GAP_NAN;
}

/* Held-out numbers of aug against the base: fills the before/after
 * fields and dbic; k is the effect's parameter count. */
static void heldout(gap_ctx *g, const gap_aug *aug, bool drive, int k, gap_result *r)
{
  gap_score *s0 = &g->base_test, s1;
  eval_fold(g, aug, drive, 1, &s1);
  double n0 = score_nll(g, s0, 1), n1 = score_nll(g, &s1, 1);
  r->dbic = 2 * (n1 - n0) + k * log(score_m(g, &s1, 1));
  r->ho_rmse[0] = score_rmse(s0, GAP_CI);
  r->ho_rmse[1] = score_rmse(&s1, GAP_CI);
  r->ho_volt[0] = score_rmse(s0, GAP_CV);
  r->ho_volt[1] = score_rmse(&s1, GAP_CV);
  r->ho_soc[0] = soc_rmse_pp(s0);
  r->ho_soc[1] = soc_rmse_pp(&s1);
  r->ho_energy[0] = energy_pct(s0);
  r->ho_energy[1] = energy_pct(&s1);
}

/* Re-scores the base model on both folds (after it changed). */
static void score_base(gap_ctx *g)
{
  eval_fold(g, &g->base, false, 0, &g->base_train);
  eval_fold(g, &g->base, false, 1, &g->base_test);
}

/* Residual sensitivity of effect e at its probe size, weighted per channel
 * as the NLL weighs it, over the training samples: GAP_SENS_PER values a
 * sample (current, voltage, SOC, torque). */
static void sensitivity(gap_ctx *g, int e, float *out)
{
  effect_box b;
  gap_aug a;
  effect_setup(g, e, &b);
  with_params(g, e, b.probe, &a);
  bool drive = gap_effects[e].stage == GAP_STAGE_DRIVE;
  size_t j = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    if (!trip_in_fold(tr, 0)) continue;
    sim_trip(g, tr, &a, drive, &tr->work);
    /* SOC enters as its change over each block, as in score_add: the
     * block's SOC increment difference sits at its last sample */
    size_t first = SIZE_MAX, lastj = 0;
    for (size_t i = 0; i <= tr->n; i++) {
      if (tr->sm && first != SIZE_MAX && (i == tr->n || tr->blk[i] != tr->blk[i - 1])) {
        size_t last = i - 1;
        double d = (tr->work.soc[last] - tr->work.soc[first]) -
                   (tr->cur.soc[last] - tr->cur.soc[first]);
        out[lastj] = (float)(d * g->wsens[GAP_CS]);
        first = SIZE_MAX;
      }
      if (i == tr->n) break;
      if (tr->fold[i] != 0) continue;
      if (first == SIZE_MAX) first = i;
      out[j++] = (float)((tr->work.i[i] - tr->cur.i[i]) * g->wsens[GAP_CI]);
      out[j++] = tr->vm ? (float)((tr->work.vr[i] - tr->cur.vr[i]) * g->wsens[GAP_CV]) : 0;
      lastj = j;
      out[j++] = 0;
      out[j++] = tr->tm && tr->regime[i] != 0
                     ? (float)((tr->work.tq[i] - tr->cur.tq[i]) * g->wsens[GAP_CT]) : 0;
    }
  }
}

/* ------------------------------------------------------------ time lag */

/* Re-samples the measured channels at t + lag (linear, NaN outside). */
static void shift_measured(gap_trip *tr, double lag)
{
  const double *t = tr->time;
  size_t n = tr->n, j = 0;
  if (lag == 0) {
    memcpy(tr->im, tr->im_raw, n * sizeof *tr->im);
    if (tr->vm) memcpy(tr->vm, tr->vm_raw, n * sizeof *tr->vm);
    return;
  }
  for (size_t i = 0; i < n; i++) {
    double ts = t[i] + lag;
    if (ts < t[0] || ts > t[n - 1]) {
      tr->im[i] = GAP_NAN;
      if (tr->vm) tr->vm[i] = GAP_NAN;
      continue;
    }
    while (j + 1 < n && t[j + 1] < ts) j++;
    while (j > 0 && t[j] > ts) j--;
    size_t j1 = j + 1 < n ? j + 1 : j;
    double f = j1 > j ? (ts - t[j]) / (t[j1] - t[j]) : 0;
    tr->im[i] = tr->im_raw[j] + f * (tr->im_raw[j1] - tr->im_raw[j]);
    if (tr->vm) tr->vm[i] = tr->vm_raw[j] + f * (tr->vm_raw[j1] - tr->vm_raw[j]);
  }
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
    if (!trip_in_fold(tr, fold)) continue;
    gap_delay(tr->time, tr->base.i, tr->n, lag, tr->work.i);
    gap_delay(tr->time, tr->base.v, tr->n, lag, tr->work.v);
    gap_delay(tr->time, tr->base.vr, tr->n, lag, tr->work.vr);
    memcpy(tr->work.soc, tr->base.soc, tr->n * sizeof *tr->work.soc);
    /* the lag is the electrical channels' against speed: torque as is */
    if (tr->tm) memcpy(tr->work.tq, tr->base.tq, tr->n * sizeof *tr->work.tq);
    score_add(s, tr, &tr->work, fold);
  }
}

static double lag_fn(void *vctx, const double *x)
{
  fit_ctx *c = vctx;
  gap_score s;
  lag_score(c->g, x[0], c->fold, &s);
  return score_nll(c->g, &s, c->fold);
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

static double *alloc_d(size_t n) { return xmalloc((n ? n : 1) * sizeof(double)); }

static void simout_alloc(gap_simout *o, size_t n, bool torque)
{
  o->i = alloc_d(n);
  o->v = alloc_d(n);
  o->soc = alloc_d(n);
  o->vr = alloc_d(n);
  o->tq = torque ? alloc_d(n) : NULL;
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

/* Per-sample kinematics and the model's inputs, as sim_run computes them
 * (sim.c): dt to the next sample, accessories from aux_w + base or the
 * constant, SOC0 from the log's first SOC. */
bool gap_prepare_trip(const gap_model *m, const vehicle *veh, const beta_source *beta,
                      gap_trip *tr)
{
  const trip *t = &tr->t;
  size_t n = t->n;
  const ev_vehicle *v = &m->v;
  gap_kin *k = &tr->k;
  tr->n = n;
  k->n = n;
  k->dt = alloc_d(n); k->v = alloc_d(n); k->a = alloc_d(n); k->gc = alloc_d(n);
  k->gs = alloc_d(n); k->ad = alloc_d(n); k->omega = alloc_d(n); k->rpm = alloc_d(n);
  k->beta = alloc_d(n); k->aux = alloc_d(n);
  k->amb = t->ch[CH_AMBIENT] ? alloc_d(n) : NULL;
  if (k->amb) {
    /* a missing ambient sample holds the last one seen, leading ones take
     * the first (as sim.c does) */
    double first = GAP_NAN;
    for (size_t i = 0; i < n && first != first; i++) first = t->ch[CH_AMBIENT][i];
    for (size_t i = 0; i < n; i++) {
      double a = t->ch[CH_AMBIENT][i];
      k->amb[i] = a == a ? a : i > 0 ? k->amb[i - 1] : first;
    }
    if (first != first) { free(k->amb); k->amb = NULL; }
  }
  gap_kin_cold(k, t->ch[CH_TIME]);
  /* the weather of each sample (vehicle_env): rho in k->ad, the rolling
   * resistance as a factor on the INI's */
  k->rr = k->amb && vehicle_env_varies(veh) ? alloc_d(n) : NULL;
  tr->time = t->ch[CH_TIME];
  tr->dist = t->dist_m;
  tr->regime = xmalloc(n ? n : 1);
  const double *time = t->ch[CH_TIME], *aux = t->ch[CH_AUX];
  double g = v->gravity_m_s2;
  for (size_t i = 0; i < n; i++) {
    double sp = t->ch[CH_SPEED][i] / 3.6;
    if (!(sp >= 0)) sp = 0;
    double al = ev_grade_angle(t->grade[i]);
    k->dt[i] = i + 1 < n ? time[i + 1] - time[i] : 0;
    k->v[i] = sp;
    k->a[i] = t->accel[i];
    k->gc[i] = g * cos(al);
    k->gs[i] = g * sin(al);
    double rho = v->air_density_kg_m3;
    if (k->rr) {
      double crr;
      vehicle_env(veh, k->amb[i], &rho, &crr);
      k->rr[i] = v->rolling_resistance > 0 ? crr / v->rolling_resistance : 1;
    }
    k->ad[i] = 0.5 * rho * sp * sp;
    k->omega[i] = sp * v->gear_ratio / v->wheel_radius_m;
    k->rpm[i] = k->omega[i] * 60.0 / (2.0 * 3.14159265358979323846);
    k->aux[i] = aux ? aux[i] + veh->accessory_base_w : v->accessory_power_w;
    double b = m->regen == EV_REGEN_FULL ? 1 : 0;
    /* The fuzzy beta reads a, jerk and grade only, so it is evaluated once
     * per sample where braking is possible (a < 0 or downhill). */
    if (m->regen == EV_REGEN_FUZZY) {
      b = 1;
      if (k->a[i] < 0 || t->grade[i] < 0)
        b = beta->fn(beta->ctx, ev_accel_g(v, k->a[i]), t->jerk[i], t->grade[i]);
      if (!(b >= 0)) b = 0;
      if (b > 1) b = 1;
    }
    k->beta[i] = b;
  }
  double soc0 = GAP_NAN;
  const double *ms = t->ch[CH_SOC];
  for (size_t i = 0; ms && i < n && soc0 != soc0; i++) soc0 = ms[i];
  k->soc0 = soc0 == soc0 ? soc0 / 100 : 1.0;
  gap_kin_rpm(m, k);
  tr->im_raw = dup_or_null(t->ch[CH_CURRENT], n);
  tr->im = dup_or_null(t->ch[CH_CURRENT], n);
  tr->vm_raw = dup_or_null(t->ch[CH_VOLTAGE], n);
  tr->vm = dup_or_null(t->ch[CH_VOLTAGE], n);
  /* a torque channel with no value in it counts as absent */
  tr->tm = t->ch[CH_TORQUE] && t->nmissing[CH_TORQUE] < n ? dup_or_null(t->ch[CH_TORQUE], n)
                                                         : NULL;
  tr->sm = NULL;
  if (ms) {
    tr->sm = alloc_d(n);
    for (size_t i = 0; i < n; i++) tr->sm[i] = ms[i] / 100;
  }
  k->soc_ref = tr->sm;
  tr->pm = alloc_d(n);
  tr->pmw = alloc_d(n);
  tr->tq = tr->tm ? alloc_d(n) : NULL;
  tr->fold = xcalloc(n ? n : 1, 1);
  tr->brk = xcalloc(n ? n : 1, 1);
  tr->blk = xcalloc(n ? n : 1, sizeof *tr->blk);
  simout_alloc(&tr->base, n, tr->tm != NULL);
  simout_alloc(&tr->cur, n, tr->tm != NULL);
  simout_alloc(&tr->fin, n, tr->tm != NULL);
  simout_alloc(&tr->work, n, tr->tm != NULL);
  tr->dt_med = median_dt(time, n);
  return true;
}

void gap_free_trip(gap_trip *tr)
{
  gap_kin *k = &tr->k;
  free(k->dt); free(k->v); free(k->a); free(k->gc); free(k->gs); free(k->ad);
  free(k->omega); free(k->rpm); free(k->beta); free(k->aux); free(k->amb); free(k->rr);
  free(k->cold); free(k->warm);
  free(k->rj); free(k->rw);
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

static void make_folds(gap_ctx *g)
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
static const double *meas_of(const gap_trip *tr, int c)
{
  return c == GAP_CI ? tr->im : c == GAP_CV ? tr->vm : c == GAP_CT ? tr->tm : tr->sm;
}

static const double *sim_of(const gap_simout *o, int c)
{
  return c == GAP_CI ? o->i : c == GAP_CV ? o->vr : c == GAP_CT ? o->tq : o->soc;
}

/* Is sample i of trip tr scored in channel c?  (Torque: not at standstill.) */
static bool scored(const gap_trip *tr, int c, size_t i)
{
  return c != GAP_CT || tr->regime[i] != 0;
}

/* Autocorrelation time of each channel's baseline residual on each fold. */
static void measure_tau(gap_ctx *g)
{
  for (int f = 0; f < 2; f++)
    for (int c = 0; c < GAP_NCH; c++) {
      double num = 0, den = 0;
      g->tau[f][c] = 1;      /* SOC: block increments, independent */
      if (c == GAP_CS) continue;
      for (size_t t = 0; t < g->ntr; t++) {
        gap_trip *tr = &g->tr[t];
        if (!trip_in_fold(tr, f)) continue;
        const double *meas = meas_of(tr, c), *sim = sim_of(&tr->cur, c);
        if (!meas) continue;
        double *r = alloc_d(tr->n);
        unsigned char *mask = xmalloc(tr->n ? tr->n : 1);
        size_t m = 0;
        for (size_t i = 0; i < tr->n; i++) {
          r[i] = meas[i] - sim[i];
          mask[i] = tr->fold[i] == f && scored(tr, c, i);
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
static void noise_weights(gap_ctx *g)
{
  for (int c = 0; c < GAP_NCH; c++) {
    size_t cap = 0, m = 0;
    double *d = NULL, prev = GAP_NAN;
    for (size_t t = 0; t < g->ntr; t++) {
      gap_trip *tr = &g->tr[t];
      const double *meas = meas_of(tr, c), *sim = sim_of(&tr->base, c);
      if (!meas) continue;
      if (cap < tr->n + 1) { cap = tr->n + 1 + m; }
      d = xrealloc(d, (m + tr->n + 1) * sizeof *d);
      prev = GAP_NAN;
      double inc0 = GAP_NAN;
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
        double r = scored(tr, c, i) ? meas[i] - sim[i] : GAP_NAN;
        if (r == r && prev == prev) d[m++] = r - prev;
        prev = r;
      }
    }
    double sig = 0;
    if (m > 1) {
      for (size_t k = 0; k < m; k++) d[k] = fabs(d[k]);
      sig = gap_quantile(d, m, 0.5) / 0.6745 / sqrt(2.0);
    }
    double f = chan_floor(c);
    g->wsens[c] = m > 1 && g->use[c] ? 1 / sqrt(sig * sig + f * f) : 0;
    free(d);
  }
}

/* ------------------------------------------------------------ where */

static const char *const regime_names[GAP_NREGIME] = {
  "standstill", "traction", "braking_regen", "braking_low_speed", "coasting"
};

/* Regime of each sample under the baseline model (its F_te and speed). */
static void classify(gap_ctx *g)
{
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    for (size_t i = 0; i < tr->n; i++) {
      double v = tr->k.v[i];
      ev_wheel_out w;
      ev_wheel_gear(&g->m.v, v, tr->k.a[i], tr->t.grade[i], &w);
      double pw = w.f_te_n * v;
      int r;
      if (v * 3.6 < 1) r = 0;
      else if (pw > 1000) r = 1;
      else if (pw < -1000) r = v * 3.6 >= 15 ? 2 : 3;
      else r = 4;
      tr->regime[i] = (unsigned char)r;
    }
  }
}

/* Bins: X(variable, unit, edges...) with open ends. */
typedef struct {
  const char *var;
  int n;
  double edge[12];
} bin_def;

static const bin_def bin_defs[] = {
  { "speed_kmh", 7, { 1, 15, 30, 50, 70, 90, 110 } },
  { "accel_ms2", 6, { -1.5, -0.5, -0.1, 0.1, 0.5, 1.5 } },
  { "grade_pct", 6, { -6, -3, -1, 1, 3, 6 } },
  { "soc_pct", 9, { 10, 20, 30, 40, 50, 60, 70, 80, 90 } },
  { "ambient_c", 7, { -5, 0, 5, 10, 15, 20, 25 } },
};
enum { NBINVAR = sizeof bin_defs / sizeof bin_defs[0] };

static double bin_value(const gap_trip *tr, int var, size_t i)
{
  switch (var) {
  case 0: return tr->k.v[i] * 3.6;
  case 1: return tr->k.a[i];
  case 2: return tr->t.grade[i];
  case 3: return 100 * (tr->sm && tr->sm[i] == tr->sm[i] ? tr->sm[i] : tr->base.soc[i]);
  default: return tr->k.amb ? tr->k.amb[i] : GAP_NAN;
  }
}

static int bin_of(int var, double x)
{
  const bin_def *b = &bin_defs[var];
  if (x != x) return -1;
  int c = 0;
  while (c < b->n && x >= b->edge[c]) c++;
  return c;
}

static void cell_label(int var, int c, char *buf, size_t len)
{
  const bin_def *b = &bin_defs[var];
  if (c == 0) snprintf(buf, len, "< %g", b->edge[0]);
  else if (c == b->n) snprintf(buf, len, ">= %g", b->edge[b->n - 1]);
  else snprintf(buf, len, "%g .. %g", b->edge[c - 1], b->edge[c]);
}

/* Fills g->cells: regimes first, then the bins of every variable, each
 * with its share of the squared current residual (block bootstrap CI),
 * mean residual, sample count and signed energy error. */
static void where(gap_ctx *g)
{
  int ncell = GAP_NREGIME;
  int base_of[NBINVAR];
  for (int v = 0; v < NBINVAR; v++) {
    base_of[v] = ncell;
    ncell += bin_defs[v].n + 1;
  }
  /* groups: 0 regimes, 1.. bin variables */
  g->cells = xcalloc((size_t)ncell, sizeof *g->cells);
  g->ncell = ncell;
  for (int c = 0; c < GAP_NREGIME; c++) {
    g->cells[c].group = "regime";
    snprintf(g->cells[c].name, sizeof g->cells[c].name, "%s", regime_names[c]);
  }
  for (int v = 0; v < NBINVAR; v++)
    for (int c = 0; c <= bin_defs[v].n; c++) {
      gap_cell *cl = &g->cells[base_of[v] + c];
      cl->group = bin_defs[v].var;
      cell_label(v, c, cl->name, sizeof cl->name);
    }
  /* sub-blocks of 15 s; a bootstrap block is 4 of them (60 s) */
  size_t nsub = 0, cap = 64;
  double *sub = xmalloc(cap * (size_t)ncell * sizeof *sub);
  int *trip_of = xmalloc(cap * sizeof *trip_of);
  double tot = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    double t0 = -GAP_INF;
    for (size_t i = 0; i < tr->n; i++) {
      if (tr->time[i] - t0 >= 15) {
        if (nsub == cap) {
          cap *= 2;
          sub = xrealloc(sub, cap * (size_t)ncell * sizeof *sub);
          trip_of = xrealloc(trip_of, cap * sizeof *trip_of);
        }
        memset(&sub[nsub * (size_t)ncell], 0, (size_t)ncell * sizeof *sub);
        trip_of[nsub] = (int)t;
        nsub++;
        t0 = tr->time[i];
      }
      double r = tr->im[i] - tr->base.i[i];
      if (r != r) continue;
      double dt = tr->k.dt[i];
      double vm = tr->vm && tr->vm[i] == tr->vm[i] ? tr->vm[i] : tr->base.v[i];
      double de = (vm * tr->im[i] - tr->base.v[i] * tr->base.i[i]) * dt / 3.6e6;
      double *row = &sub[(nsub - 1) * (size_t)ncell];
      int cells[1 + NBINVAR], nc = 0;
      cells[nc++] = tr->regime[i];
      for (int v = 0; v < NBINVAR; v++) {
        int b = bin_of(v, bin_value(tr, v, i));
        if (b >= 0) cells[nc++] = base_of[v] + b;
      }
      for (int j = 0; j < nc; j++) {
        gap_cell *cl = &g->cells[cells[j]];
        cl->sse += r * r;
        cl->sum += r;
        cl->n++;
        cl->energy_kwh += de;
        row[cells[j]] += r * r;
      }
      tot += r * r;
    }
  }
  for (int c = 0; c < ncell; c++) {
    gap_cell *cl = &g->cells[c];
    cl->share = tot > 0 ? cl->sse / tot : 0;
    cl->bias = cl->n ? cl->sum / (double)cl->n : GAP_NAN;
  }
  /* The bootstrap resamples time blocks; each variable's cells are one
   * partition, so shares are computed per group: run it per group. */
  double *lo = xmalloc((size_t)ncell * sizeof *lo), *hi = xmalloc((size_t)ncell * sizeof *hi);
  int g0 = 0;
  for (int grp = 0; grp <= NBINVAR; grp++) {
    int w = grp == 0 ? GAP_NREGIME : bin_defs[grp - 1].n + 1;
    double *part = xmalloc((nsub ? nsub : 1) * (size_t)w * sizeof *part);
    for (size_t b = 0; b < nsub; b++)
      for (int c = 0; c < w; c++) part[b * (size_t)w + (size_t)c] = sub[b * (size_t)ncell + (size_t)(g0 + c)];
    if (nsub) gap_block_bootstrap(part, trip_of, nsub, w, 4, GAP_BOOT, 0.95, 0x5eed + (uint64_t)grp,
                                  lo + g0, hi + g0);
    free(part);
    g0 += w;
  }
  for (int c = 0; c < ncell; c++) {
    g->cells[c].lo = nsub ? lo[c] : GAP_NAN;
    g->cells[c].hi = nsub ? hi[c] : GAP_NAN;
  }
  free(lo);
  free(hi);
  free(sub);
  free(trip_of);
}

static int cmp_seg(const void *a, const void *b)
{
  const gap_seg *x = a, *y = b;
  return (x->score < y->score) - (x->score > y->score);
}

/* Worst contiguous segments: binary segmentation of each trip's residual
 * into pieces of constant mean, penalised like BIC with the residual's
 * long-run variance; ranked by the squared error the piece's mean
 * explains (mean^2 x duration). */
static void worst_segments(gap_ctx *g)
{
  size_t cap = 0, nseg = 0;
  gap_seg *all = NULL;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    size_t n = tr->n;
    if (n < 4) continue;
    double *r = alloc_d(n);
    for (size_t i = 0; i < n; i++) {
      r[i] = tr->im[i] - tr->base.i[i];
      if (r[i] != r[i]) r[i] = 0;
    }
    /* The noise scale comes from the residual's first differences (MAD),
     * which the level shifts being looked for barely touch, times its
     * persistence over 5 s batches: the long-run variance of the noise,
     * not of the misfit. */
    size_t b5 = (size_t)(5 / tr->dt_med);
    double tau = gap_autocorr_time(r, NULL, NULL, n, b5 < 2 ? 2 : b5);
    double *d = alloc_d(n - 1);
    for (size_t i = 0; i + 1 < n; i++) d[i] = fabs(r[i + 1] - r[i]);
    double sd = gap_quantile(d, n - 1, 0.5) / 0.6745 / sqrt(2.0);
    free(d);
    double pen = 3 * sd * sd * tau * log((double)n);
    size_t minlen = (size_t)(30 / tr->dt_med);
    if (minlen < 2) minlen = 2;
    size_t cut[41];
    size_t ns = gap_segment(r, n, minlen, pen, 40, cut);
    for (size_t j = 0; j < ns; j++) {
      size_t a = cut[j], b = cut[j + 1];
      double sum = 0, dur = 0;
      for (size_t i = a; i < b; i++) { sum += r[i]; dur += tr->k.dt[i]; }
      double mean = sum / (double)(b - a);
      if (nseg == cap) {
        cap = cap ? 2 * cap : 64;
        all = xrealloc(all, cap * sizeof *all);
      }
      gap_seg *sg = &all[nseg++];
      sg->trip = (int)t;
      sg->i0 = a;
      sg->i1 = b;
      sg->t0 = tr->time[a];
      sg->t1 = tr->time[b - 1];
      sg->km = (tr->dist[b - 1] - tr->dist[a]) / 1000;
      sg->mean = mean;
      sg->score = mean * mean * dur;
    }
    free(r);
  }
  if (nseg) qsort(all, nseg, sizeof *all, cmp_seg);
  g->nseg = nseg < GAP_MAX_SEGMENTS ? nseg : GAP_MAX_SEGMENTS;
  memcpy(g->seg, all, g->nseg * sizeof *all);
  free(all);
}

/* ------------------------------------------------------------ which */

static int cmp_rank(const void *a, const void *b, const gap_ctx *g)
{
  const gap_result *x = &g->res[*(const int *)a], *y = &g->res[*(const int *)b];
  if (x->selected != y->selected) return x->selected ? -1 : 1;
  if (x->selected) return x->sel_pos - y->sel_pos;
  if (x->applicable != y->applicable) return x->applicable ? -1 : 1;
  return (x->dbic > y->dbic) - (x->dbic < y->dbic);
}

static const gap_ctx *sort_ctx;
static int cmp_rank_q(const void *a, const void *b) { return cmp_rank(a, b, sort_ctx); }

static int find_root(int *parent, int x)
{
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

/* Collinear groups: effects whose probe sensitivities have |cos| above
 * GAP_COLLINEAR are joined (union-find). */
static void collinearity(gap_ctx *g)
{
  size_t ntrain = 0;
  for (size_t t = 0; t < g->ntr; t++)
    for (size_t i = 0; i < g->tr[t].n; i++) ntrain += g->tr[t].fold[i] == 0;
  size_t len = GAP_SENS_PER * ntrain;
  float *sv[GAP_EFFECT_COUNT] = { 0 };
  int parent[GAP_EFFECT_COUNT];
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    parent[e] = e;
    if (!g->res[e].applicable || e == GAP_E_TIME_LAG) continue;
    sv[e] = xmalloc((len ? len : 1) * sizeof(float));
    sensitivity(g, e, sv[e]);
  }
  for (int a = 0; a < GAP_EFFECT_COUNT; a++)
    for (int b = 0; b < GAP_EFFECT_COUNT; b++) {
      g->cosm[a][b] = a == b ? 1 : 0;
      if (a < b && sv[a] && sv[b]) {
        double c = gap_cosine(sv[a], sv[b], len);
        g->cosm[a][b] = g->cosm[b][a] = c;
        if (fabs(c) >= GAP_COLLINEAR) parent[find_root(parent, a)] = find_root(parent, b);
      }
    }
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    g->res[e].group = find_root(parent, e);
    free(sv[e]);
  }
}

static bool same_group(const gap_ctx *g, int a, int b)
{
  return g->res[a].group == g->res[b].group;
}

static void fit_and_score(gap_ctx *g, int e, int round)
{
  gap_result *r = &g->res[e];
  fit_effect(g, e, r);
  fit_ctx c = fit_context(g, e, &r->joint);
  heldout(g, &r->joint, c.drive, gap_effects[e].nparam, r);
  r->round = round;
  r->fitted = true;
}

static void time_lag_effect(gap_ctx *g)
{
  gap_result *r = &g->res[GAP_E_TIME_LAG];
  double lag = estimate_lag(g);
  r->applicable = true;
  r->fitted = true;
  r->round = 0;
  r->par[0] = lag;
  /* uncertainty: curvature of the training NLL in the lag */
  fit_ctx c = fit_context(g, GAP_E_TIME_LAG, &g->base);
  double h = 0.1, H, x = lag, fx = lag_fn(&c, &x);
  gap_hessian(lag_fn, &c, 1, &x, &h, fx, &H);
  r->sd[0] = H > 0 ? sqrt(1 / H) : GAP_NAN;
  r->nll_train = fx;
  /* held-out: the baseline with and without the delay */
  gap_score s0, s1;
  lag_score(g, 0, 1, &s0);
  lag_score(g, lag, 1, &s1);
  r->dbic = 2 * (score_nll(g, &s1, 1) - score_nll(g, &s0, 1)) + log(score_m(g, &s1, 1));
  r->ho_rmse[0] = score_rmse(&s0, GAP_CI);
  r->ho_rmse[1] = score_rmse(&s1, GAP_CI);
  r->ho_volt[0] = score_rmse(&s0, GAP_CV);
  r->ho_volt[1] = score_rmse(&s1, GAP_CV);
  r->ho_soc[0] = r->ho_soc[1] = soc_rmse_pp(&s0);
  r->ho_energy[0] = r->ho_energy[1] = GAP_NAN;
  r->energy_kwh = 0;
  r->selected = r->dbic < -GAP_BIC_MIN;
  g->lag_applied = r->selected ? lag : 0;
  shift_all(g, g->lag_applied);
  if (r->selected) g->sel[g->nsel++] = GAP_E_TIME_LAG;
}

/* Alternatives the held-out data cannot tell from the effect just taken:
 * effects of other collinear groups that passed this round too, within
 * GAP_BIC_MIN of it.  On the winter i3 logs with the heating withheld,
 * drag (-83) and rolling_resistance (-78) are such a pair, and swapping
 * the training and held-out halves reverses their order; taking one
 * would pretend to tell them apart, and the accessory load would absorb
 * the road load the other one carries.  They are refitted jointly with
 * it (one Nelder-Mead over all the selected parameters) and join as a
 * group when the joint model passes the threshold on held-out data too;
 * every member then shows the group's held-out figures. */
static int cmp_dbic(const void *a, const void *b)
{
  const gap_result *x = &sort_ctx->res[*(const int *)a], *y = &sort_ctx->res[*(const int *)b];
  return (x->dbic > y->dbic) - (x->dbic < y->dbic);
}

static void ties(gap_ctx *g, int best, int round)
{
  int cand[GAP_EFFECT_COUNT], nc = 0, tie[GAP_EFFECT_COUNT], nt = 0, npar = 0;
  const gap_result *rb = &g->res[best];
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    const gap_result *x = &g->res[e];
    if (e == best || e == GAP_E_TIME_LAG || x->selected || !x->fitted || x->round != round)
      continue;
    if (x->dbic < -GAP_BIC_MIN && x->dbic - rb->dbic < GAP_BIC_MIN) cand[nc++] = e;
  }
  sort_ctx = g;
  qsort(cand, (size_t)nc, sizeof cand[0], cmp_dbic);
  for (int k = 0; k < nc; k++) {
    bool dup = false;
    for (int s = 0; s < g->nsel; s++) dup |= same_group(g, cand[k], g->sel[s]);
    for (int j = 0; j < nt; j++) dup |= same_group(g, cand[k], tie[j]);
    if (!dup) tie[nt++] = cand[k];
  }
  if (nt == 0) return;
  int nsel0 = g->nsel;
  gap_aug trial = g->base;
  npar = gap_effects[best].nparam;
  for (int j = 0; j < nt; j++) {
    memcpy(trial.p[tie[j]], g->res[tie[j]].par, sizeof trial.p[0]);
    npar += gap_effects[tie[j]].nparam;
    if (j + 1 < nt) g->sel[g->nsel++] = tie[j];
  }
  joint_refit(g, tie[nt - 1], &trial);
  g->nsel = nsel0;
  /* held-out: the joint model against g->base_test, the score of the
   * model before this round */
  gap_result jr = *rb;
  heldout(g, &trial, true, npar, &jr);
  if (!(jr.dbic < -GAP_BIC_MIN)) return;
  for (int j = 0; j < nt; j++) {
    gap_result *x = &g->res[tie[j]];
    x->selected = true;
    x->joint_with = best;
    g->sel[g->nsel++] = tie[j];
  }
  for (int j = -1; j < nt; j++) {
    gap_result *x = &g->res[j < 0 ? best : tie[j]];
    x->dbic = jr.dbic;
    x->ho_rmse[1] = jr.ho_rmse[1];
    x->ho_volt[1] = jr.ho_volt[1];
    x->ho_soc[1] = jr.ho_soc[1];
    x->ho_energy[1] = jr.ho_energy[1];
    x->joint = trial;
  }
  g->res[best].joint_with = tie[0];
  g->base = trial;
}

/* After the selection: the selected effects' parameters refitted jointly
 * on all the data (training and held-out, each fold with its own
 * variances), so that the reported parameters and energies do not hang
 * on which half trained them (on the winter i3 logs the two halves give
 * 75 and 87 W/degC); the held-out figures stay those of the training
 * fit, which is what they measure.  The uncertainties are from the
 * curvature of the all-data NLL, the parameters' joint inverse. */
static double all_fn(void *vctx, const double *x)
{
  joint_ctx *j = vctx;
  gap_aug a = j->c.trial;
  gap_score s0, s1;
  for (int k = 0; k < j->n; k++) a.p[j->eff[k]][j->par[k]] = x[k];
  eval_fold(j->c.g, &a, true, 0, &s0);
  eval_fold(j->c.g, &a, true, 1, &s1);
  return score_nll(j->c.g, &s0, 0) + score_nll(j->c.g, &s1, 1);
}

static void refit_all(gap_ctx *g)
{
  joint_ctx j;
  joint_box jb;
  double f;
  /* the context only carries g and the trial: all_fn re-runs the drive stage */
  j.c = fit_context(g, GAP_E_TIME_LAG, &g->base);
  j.n = 0;
  for (int k = 0; k < g->nsel; k++) {
    int s = g->sel[k];
    if (s == GAP_E_TIME_LAG) continue;
    if (!joint_add(g, &j, &jb, s, &g->base, 2)) return;   /* too many: keep the training fit */
  }
  if (j.n == 0) return;
  double *x = jb.x, *lo = jb.lo, *hi = jb.hi, *step = jb.step, *h = jb.h;
  gap_nelder_mead(all_fn, &j, j.n, x, step, lo, hi, 1e-3, 40 * j.n, &f);
  double H[GAP_NM_MAX * GAP_NM_MAX], inv[GAP_NM_MAX * GAP_NM_MAX];
  for (int k = 0; k < j.n; k++) {
    if (x[k] - h[k] < lo[k]) x[k] = lo[k] + h[k];
    if (x[k] + h[k] > hi[k]) x[k] = hi[k] - h[k];
  }
  f = all_fn(&j, x);
  gap_hessian(all_fn, &j, j.n, x, h, f, H);
  bool ok = gap_invert_spd(j.n, H, inv);
  for (int k = 0; k < j.n; k++) {
    gap_result *r = &g->res[j.eff[k]];
    g->base.p[j.eff[k]][j.par[k]] = x[k];
    r->par[j.par[k]] = x[k];
    r->sd[j.par[k]] = ok ? sqrt(inv[k * j.n + k]) : GAP_NAN;
  }
}

/* Greedy forward selection by held-out BIC. */
static void which(gap_ctx *g)
{
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    effect_box b;
    gap_result *r = &g->res[e];
    r->applicable = effect_setup(g, e, &b) && g->enabled[e];
    r->effect = e;
    r->group = e;
    r->joint_with = -1;
    if (!r->applicable && e != GAP_E_TIME_LAG) {
      /* listed with nulls, so the JSON always names all twelve */
      for (int j = 0; j < GAP_PMAX; j++) r->par[j] = r->sd[j] = GAP_NAN;
      for (int j = 0; j < 2; j++)
        r->ho_rmse[j] = r->ho_volt[j] = r->ho_soc[j] = r->ho_energy[j] = GAP_NAN;
      r->dbic = r->energy_kwh = GAP_NAN;
    }
  }
  for (int round = 1; round <= GAP_MAX_ROUNDS; round++) {
    int best = -1;
    for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
      gap_result *r = &g->res[e];
      if (!r->applicable || r->selected || e == GAP_E_TIME_LAG) continue;
      bool blocked = false;
      for (int s = 0; s < g->nsel; s++) blocked |= same_group(g, e, g->sel[s]);
      if (blocked && !g->forced[e]) continue;
      /* after round 1, only effects that helped on held-out data at all */
      if (round > 1 && !(g->res[e].dbic0 < 0) && !g->forced[e]) continue;
      fit_and_score(g, e, round);
      if (round == 1) r->dbic0 = r->dbic;
      /* a forced effect passes; the best of those passing is taken */
      if ((r->dbic < -GAP_BIC_MIN || g->forced[e]) && (best < 0 || r->dbic < g->res[best].dbic))
        best = e;
    }
    if (round == 1) collinearity(g);
    if (best < 0) break;
    /* a group is reported by its best member; take it */
    gap_result *r = &g->res[best];
    r->selected = true;
    g->sel[g->nsel++] = best;
    g->base = r->joint;
    if (!g->forced[best]) ties(g, best, round);
    for (int k = 0; k < g->nsel; k++) {
      int sk = g->sel[k];
      if (sk != GAP_E_TIME_LAG) memcpy(g->res[sk].par, g->base.p[sk], sizeof g->res[sk].par);
    }
    cache_drive(g);
    /* the residual's persistence was partly the effect just added */
    for (size_t t = 0; t < g->ntr; t++)
      base_outputs(g, &g->tr[t], &g->tr[t].cur);
    measure_tau(g);
    score_base(g);
  }
  refit_all(g);
  /* energy each effect adds: a selected one against the final model
   * without it, any other against the final model with it */
  double e_fin = total_energy(g, &g->base, true);
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    gap_result *r = &g->res[e];
    if (!r->fitted || e == GAP_E_TIME_LAG) continue;
    gap_aug a = g->base, n;
    gap_aug_neutral(&g->m, &n);
    if (r->selected) memcpy(a.p[e], n.p[e], sizeof a.p[e]);
    else memcpy(a.p[e], r->par, sizeof a.p[e]);
    double e1 = total_energy(g, &a, true);
    r->energy_kwh = (r->selected ? e_fin - e1 : e1 - e_fin) / 3.6e6;
  }
  for (int k = 0; k < g->nsel; k++) g->res[g->sel[k]].sel_pos = k;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) g->rank[e] = e;
  sort_ctx = g;
  qsort(g->rank, GAP_EFFECT_COUNT, sizeof g->rank[0], cmp_rank_q);
}

/* ------------------------------------------------------------ summary */

/* Totals of one trip's measured and simulated channels into acc[5]:
 * squared error, count, measured and simulated energy, SOC end error. */
static void trip_totals(const gap_trip *tr, const gap_simout *o, double *acc)
{
  for (size_t i = 0; i < tr->n; i++) {
    double d = tr->im[i] - o->i[i];
    if (d != d) continue;
    acc[0] += d * d;
    acc[1] += 1;
    double vm = tr->vm && tr->vm[i] == tr->vm[i] ? tr->vm[i] : o->v[i];
    acc[2] += vm * tr->im[i] * tr->k.dt[i];
    acc[3] += o->v[i] * o->i[i] * tr->k.dt[i];
  }
  acc[4] = GAP_NAN;
  if (tr->sm) {
    size_t last = tr->n;
    while (last > 0 && tr->sm[last - 1] != tr->sm[last - 1]) last--;
    /* at the last sample with a measured SOC */
    if (last > 0) acc[4] = 100 * (o->soc[last - 1] - tr->sm[last - 1]);
  }
}

static void summary_of(const double *acc, double soc_pp, gap_summary *s)
{
  s->rmse = acc[1] > 0 ? sqrt(acc[0] / acc[1]) : GAP_NAN;
  s->energy_pct = acc[2] != 0 ? 100 * (acc[2] - acc[3]) / fabs(acc[2]) : GAP_NAN;
  s->soc_end_pp = soc_pp;
  s->e_meas_kwh = acc[2] / 3.6e6;
  s->e_sim_kwh = acc[3] / 3.6e6;
}

/* Simulates every trip under aug into its base or fin outputs and sums
 * the baseline (or final) figures, per trip and over all trips. */
static void summary(gap_ctx *g, const gap_aug *aug, bool final, gap_summary *s)
{
  double tot[5] = { 0 }, dsoc = 0;
  size_t ns = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    gap_simout *o = final ? &tr->fin : &tr->base;
    gap_drive(&g->m, aug, &tr->k, tr->pmw, tr->tm ? o->tq : NULL);
    gap_battery(&g->m, aug, &tr->k, tr->pmw, o);
    double acc[5] = { 0 };
    trip_totals(tr, o, acc);
    summary_of(acc, acc[4], &tr->sum[final]);
    for (int k = 0; k < 4; k++) tot[k] += acc[k];
    if (acc[4] == acc[4]) { dsoc += acc[4]; ns++; }
  }
  summary_of(tot, ns ? dsoc / (double)ns : GAP_NAN, s);
}

/* ------------------------------------------------------------ output */

static void json_num(FILE *fp, double x)
{
  if (isfinite(x)) fprintf(fp, "%.6g", x);
  else fputs("null", fp);
}

static void json_str(FILE *fp, const char *s)
{
  fputc('"', fp);
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\') fprintf(fp, "\\%c", c);
    else if (c < 0x20) fprintf(fp, "\\u%04x", c);
    else fputc(c, fp);
  }
  fputc('"', fp);
}

/* The params object; sd = true writes params_sd, where the fixed set
 * point and warm-up time constant of aux_temperature have no uncertainty
 * (0). */
static void json_params(FILE *fp, const gap_result *r, const double *v, bool sd)
{
  const gap_effect_info *ei = &gap_effects[r->effect];
  fputc('{', fp);
  for (int j = 0; j < ei->nparam; j++) {
    if (j) fputs(", ", fp);
    json_str(fp, ei->pname[j]);
    fputs(": ", fp);
    json_num(fp, v[j]);
  }
  if (r->effect == GAP_E_AUX_TEMP)
    fprintf(fp, ", \"set_point_c\": %d, \"warmup_s\": %d", sd ? 0 : GAP_AUX_SET_POINT_C,
            sd ? 0 : GAP_AUX_WARMUP_S);
  fputc('}', fp);
}

/* The statistics of one regime or bin, after its name. */
static void json_cell(FILE *fp, const gap_cell *cl)
{
  fputs(", \"share\": ", fp); json_num(fp, cl->share);
  fputs(", \"share_ci\": [", fp); json_num(fp, cl->lo); fputs(", ", fp); json_num(fp, cl->hi);
  fputs("], \"bias_a\": ", fp); json_num(fp, cl->bias);
  fprintf(fp, ", \"samples\": %zu, \"energy_error_kwh\": ", cl->n);
  json_num(fp, cl->energy_kwh);
  fputc('}', fp);
}

static double shrink(const gap_result *r)
{
  return r->ho_rmse[0] > 0 ? 100 * (r->ho_rmse[0] - r->ho_rmse[1]) / r->ho_rmse[0] : GAP_NAN;
}

static void write_json(const gap_ctx *g, FILE *fp)
{
  fputs("{\n  \"baseline\": {", fp);
  fputs("\"rmse_current_a\": ", fp); json_num(fp, g->sum0.rmse);
  fputs(", \"energy_error_pct\": ", fp); json_num(fp, g->sum0.energy_pct);
  fputs(", \"soc_end_error_pp\": ", fp); json_num(fp, g->sum0.soc_end_pp);
  fputs(", \"energy_measured_kwh\": ", fp); json_num(fp, g->sum0.e_meas_kwh);
  fputs(", \"energy_simulated_kwh\": ", fp); json_num(fp, g->sum0.e_sim_kwh);
  fputs("},\n  \"final\": {", fp);
  fputs("\"rmse_current_a\": ", fp); json_num(fp, g->sum1.rmse);
  fputs(", \"energy_error_pct\": ", fp); json_num(fp, g->sum1.energy_pct);
  fputs(", \"soc_end_error_pp\": ", fp); json_num(fp, g->sum1.soc_end_pp);
  fputs("},\n  \"heldout\": ", fp);
  json_str(fp, g->fold_mode);
  fputs(",\n  \"time_lag_s\": ", fp); json_num(fp, g->res[GAP_E_TIME_LAG].par[0]);
  fputs(",\n  \"trips\": [", fp);
  for (size_t t = 0; t < g->ntr; t++) {
    const gap_trip *tr = &g->tr[t];
    fprintf(fp, "%s\n    {\"trip\": ", t ? "," : "");
    json_str(fp, tr->path);
    fprintf(fp, ", \"role\": \"%s\", \"duration_s\": ",
            g->ntr > 1 || g->ntrain ? (tr->has_fold[0] ? "train" : "heldout") : "blocks");
    json_num(fp, tr->time[tr->n - 1] - tr->time[0]);
    fputs(", \"distance_km\": ", fp); json_num(fp, tr->dist[tr->n - 1] / 1000);
    for (int f = 0; f < 2; f++) {
      fprintf(fp, ", \"%s\": {\"rmse_current_a\": ", f ? "final" : "baseline");
      json_num(fp, tr->sum[f].rmse);
      fputs(", \"energy_error_pct\": ", fp); json_num(fp, tr->sum[f].energy_pct);
      fputs(", \"soc_end_error_pp\": ", fp); json_num(fp, tr->sum[f].soc_end_pp);
      fputc('}', fp);
    }
    fputc('}', fp);
  }
  fputs("\n  ],\n  \"regimes\": [", fp);
  for (int c = 0; c < GAP_NREGIME; c++) {
    fprintf(fp, "%s\n    {\"name\": ", c ? "," : "");
    json_str(fp, g->cells[c].name);
    json_cell(fp, &g->cells[c]);
  }
  fputs("\n  ],\n  \"bins\": [", fp);
  for (int c = GAP_NREGIME; c < g->ncell; c++) {
    fprintf(fp, "%s\n    {\"variable\": ", c > GAP_NREGIME ? "," : "");
    json_str(fp, g->cells[c].group);
    fputs(", \"bin\": ", fp);
    json_str(fp, g->cells[c].name);
    json_cell(fp, &g->cells[c]);
  }
  fputs("\n  ],\n  \"segments\": [", fp);
  for (size_t j = 0; j < g->nseg; j++) {
    const gap_seg *s = &g->seg[j];
    fprintf(fp, "%s\n    {\"trip\": ", j ? "," : "");
    json_str(fp, g->tr[s->trip].path);
    fputs(", \"t_start_s\": ", fp); json_num(fp, s->t0);
    fputs(", \"t_end_s\": ", fp); json_num(fp, s->t1);
    fputs(", \"distance_km\": ", fp); json_num(fp, s->km);
    fputs(", \"mean_residual_a\": ", fp); json_num(fp, s->mean);
    fputc('}', fp);
  }
  fputs("\n  ],\n  \"effects\": [", fp);
  int first = 1;
  for (int k = 0; k < GAP_EFFECT_COUNT; k++) {
    const gap_result *r = &g->res[g->rank[k]];
    fprintf(fp, "%s\n    {\"name\": ", first ? "" : ",");
    first = 0;
    json_str(fp, gap_effects[r->effect].name);
    fputs(", \"params\": ", fp); json_params(fp, r, r->par, false);
    fputs(", \"params_sd\": ", fp); json_params(fp, r, r->sd, true);
    fputs(", \"energy_kwh\": ", fp); json_num(fp, r->energy_kwh);
    fputs(", \"heldout_rmse_before\": ", fp); json_num(fp, r->ho_rmse[0]);
    fputs(", \"heldout_rmse_after\": ", fp); json_num(fp, r->ho_rmse[1]);
    fputs(", \"shrink_pct\": ", fp); json_num(fp, shrink(r));
    fprintf(fp, ", \"selected\": %s, \"applicable\": %s, \"screened\": %s, \"forced\": %s",
            r->selected ? "true" : "false", r->fitted ? "true" : "false",
            r->screened ? "true" : "false", g->forced[r->effect] ? "true" : "false");
    fputs(", \"heldout_energy_error_pct_before\": ", fp); json_num(fp, r->ho_energy[0]);
    fputs(", \"heldout_energy_error_pct_after\": ", fp); json_num(fp, r->ho_energy[1]);
    fputs(", \"heldout_soc_rmse_pp_before\": ", fp); json_num(fp, r->ho_soc[0]);
    fputs(", \"heldout_soc_rmse_pp_after\": ", fp); json_num(fp, r->ho_soc[1]);
    fputs(", \"heldout_voltage_rmse_v_before\": ", fp); json_num(fp, r->ho_volt[0]);
    fputs(", \"heldout_voltage_rmse_v_after\": ", fp); json_num(fp, r->ho_volt[1]);
    fputs(", \"delta_bic\": ", fp); json_num(fp, r->dbic);
    fprintf(fp, ", \"round\": %d, \"fit_passes\": %ld, \"group\": [", r->round, r->nsim_fit);
    int gfirst = 1;
    for (int e = 0; e < GAP_EFFECT_COUNT; e++)
      if (g->res[e].group == r->group && g->res[e].applicable) {
        fprintf(fp, "%s", gfirst ? "" : ", ");
        gfirst = 0;
        json_str(fp, gap_effects[e].name);
      }
    fputs("], \"joint_with\": ", fp);
    if (r->joint_with >= 0 && r->selected) json_str(fp, gap_effects[r->joint_with].name);
    else fputs("null", fp);
    fputs("}", fp);
  }
  fputs("\n  ],\n  \"collinearity\": {", fp);
  first = 1;
  for (int a = 0; a < GAP_EFFECT_COUNT; a++)
    for (int b = a + 1; b < GAP_EFFECT_COUNT; b++)
      if (g->cosm[a][b] != 0 && fabs(g->cosm[a][b]) >= 0.5) {
        fprintf(fp, "%s\n    \"%s|%s\": ", first ? "" : ",", gap_effects[a].name,
                gap_effects[b].name);
        json_num(fp, g->cosm[a][b]);
        first = 0;
      }
  fputs("\n  }\n}\n", fp);
}

static void print_params(FILE *fp, const gap_result *r)
{
  const gap_effect_info *ei = &gap_effects[r->effect];
  for (int j = 0; j < ei->nparam; j++)
    fprintf(fp, "%s%s=%.4g +- %.2g", j ? " " : "", ei->pname[j], r->par[j], r->sd[j]);
}

static void write_text(const gap_ctx *g, FILE *fp)
{
  fprintf(fp, "gap: %zu trip(s), %s held out; %s regeneration; scored: current%s%s%s\n",
          g->ntr, g->fold_mode, ev_regen_name(g->m.regen), g->use[GAP_CS] ? ", soc" : "",
          g->use[GAP_CV] ? ", voltage" : "", g->use[GAP_CT] ? ", motor torque" : "");
  fprintf(fp, "baseline: current rmse %.3f A, energy error %+.2f %% (measured %.3f kWh, "
          "simulated %.3f kWh), soc end error %+.2f pp\n", g->sum0.rmse, g->sum0.energy_pct,
          g->sum0.e_meas_kwh, g->sum0.e_sim_kwh, g->sum0.soc_end_pp);
  fprintf(fp, "time lag: %.2f s (%s)\n", g->res[GAP_E_TIME_LAG].par[0],
          g->res[GAP_E_TIME_LAG].selected ? "removed" : "not material");
  fprintf(fp, "\nwhere (residual = measured - simulated current):\n");
  fprintf(fp, "  %-20s %8s %17s %9s %9s %10s\n", "regime", "share", "95% CI", "bias A",
          "samples", "dE kWh");
  for (int c = 0; c < GAP_NREGIME; c++) {
    const gap_cell *cl = &g->cells[c];
    fprintf(fp, "  %-20s %7.1f%% [%6.1f%%, %6.1f%%] %9.2f %9zu %10.3f\n", cl->name,
            100 * cl->share, 100 * cl->lo, 100 * cl->hi, cl->bias, cl->n, cl->energy_kwh);
  }
  /* the largest bins of each variable */
  for (int c = GAP_NREGIME; c < g->ncell; c++) {
    const gap_cell *cl = &g->cells[c];
    if (cl->n == 0 || cl->share < 0.15) continue;
    fprintf(fp, "  %-9s %-10s %7.1f%% [%6.1f%%, %6.1f%%] %9.2f %9zu %10.3f\n", cl->group,
            cl->name, 100 * cl->share, 100 * cl->lo, 100 * cl->hi, cl->bias, cl->n,
            cl->energy_kwh);
  }
  fprintf(fp, "\nworst segments:\n");
  for (size_t j = 0; j < g->nseg; j++) {
    const gap_seg *s = &g->seg[j];
    fprintf(fp, "  %s  %.1f-%.1f s  %.2f km  mean residual %+.2f A\n", g->tr[s->trip].path,
            s->t0, s->t1, s->km, s->mean);
  }
  fprintf(fp, "\nwhich (held-out, %s):\n", g->fold_mode);
  fprintf(fp, "  %-20s %-3s %9s %9s %7s %9s %9s  %s\n", "effect", "sel", "rmse", "after",
          "shrink", "dBIC", "kWh", "params");
  for (int k = 0; k < GAP_EFFECT_COUNT; k++) {
    const gap_result *r = &g->res[g->rank[k]];
    if (!r->fitted) {
      fprintf(fp, "  %-20s n/a  (%s)\n", gap_effects[r->effect].name,
              !g->enabled[r->effect] ? "not in --effects"
              : r->effect == GAP_E_AUX_TEMP ? "needs ambient_c below the set point"
              : r->effect == GAP_E_CAPACITY ? "needs soc_pct"
              : "the logs do not exercise it");
      continue;
    }
    fprintf(fp, "  %-20s %-3s %9.3f %9.3f %6.1f%% %9.1f %9.3f  ", gap_effects[r->effect].name,
            r->selected ? "yes" : "no", r->ho_rmse[0], r->ho_rmse[1], shrink(r), r->dbic,
            r->energy_kwh);
    print_params(fp, r);
    for (int e = 0; e < GAP_EFFECT_COUNT; e++)
      if (e != r->effect && g->res[e].group == r->group && g->res[e].applicable)
        fprintf(fp, " [collinear with %s]", gap_effects[e].name);
    if (r->joint_with >= 0 && r->selected)
      fprintf(fp, " [jointly with %s]", gap_effects[r->joint_with].name);
    if (g->forced[r->effect]) fputs(" [forced]", fp);
    fputc('\n', fp);
  }
  if (g->ntr > 1) {
    fprintf(fp, "\nper trip (baseline -> with the selected effects):\n");
    for (size_t t = 0; t < g->ntr; t++) {
      const gap_trip *tr = &g->tr[t];
      fprintf(fp, "  %-40s %-7s rmse %7.3f -> %7.3f A, energy %+7.2f -> %+7.2f %%\n", tr->path,
              tr->has_fold[0] ? "train" : "heldout", tr->sum[0].rmse, tr->sum[1].rmse,
              tr->sum[0].energy_pct, tr->sum[1].energy_pct);
    }
  }
  fprintf(fp, "\nhow far: current rmse %.3f -> %.3f A, energy error %+.2f -> %+.2f %%, "
          "soc end error %+.2f -> %+.2f pp (all trips)\n", g->sum0.rmse, g->sum1.rmse,
          g->sum0.energy_pct, g->sum1.energy_pct, g->sum0.soc_end_pp, g->sum1.soc_end_pp);
  fprintf(fp, "(%ld battery passes)\n", g->nsim);
}

/* ------------------------------------------------------------ command */

static void usage(FILE *fp)
{
  fputs("usage: evsim gap --vehicle V.ini [--regen full|fuzzy|none] [--fis F.fcl]\n"
        "                 [--format canonical|tum-i3] [--map SPEC] [--max-gap S]\n"
        "                 [--effects NAME,...] [--force NAME,...] TRIPS... [--train TRIPS...]\n"
        "                 [--json OUT.json] [--report DIR] [--fit-voltage] [--no-torque]\n"
        "                 [--bic-min X] [--quiet]\n", fp);
}

int cmd_gap(int argc, char **argv)
{
  gap_options o = { 0 };
  o.trips = (trip_options){ FMT_CANONICAL, NULL, 30 };
  o.regen = EV_REGEN_FULL;
  o.bic_min = 6;
  bool in_train = false;
  const char **paths = xcalloc((size_t)argc + 1, sizeof *paths);
  bool *train = xcalloc((size_t)argc + 1, sizeof *train);
  size_t np = 0;
  int rc = 1;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    bool more = i + 1 < argc;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage(stdout);
      rc = 0;
      goto out;
    } else if (strcmp(a, "--vehicle") == 0 && more) o.vehicle = argv[++i];
    else if (strcmp(a, "--json") == 0 && more) o.json = argv[++i];
    else if (strcmp(a, "--report") == 0 && more) o.report = argv[++i];
    else if (strcmp(a, "--fis") == 0 && more) o.fis = argv[++i];
    else if (strcmp(a, "--map") == 0 && more) o.trips.map = argv[++i];
    else if (strcmp(a, "--effects") == 0 && more) o.effects = argv[++i];
    else if (strcmp(a, "--force") == 0 && more) o.force = argv[++i];
    else if (strcmp(a, "--quiet") == 0) o.quiet = true;
    else if (strcmp(a, "--fit-voltage") == 0) o.fit_voltage = true;
    else if (strcmp(a, "--no-torque") == 0) o.no_torque = true;
    else if (strcmp(a, "--bic-min") == 0 && more) {
      if (!parse_double(argv[++i], &o.bic_min) || o.bic_min < 0) {
        diag_error(NULL, 0, "--bic-min needs a non-negative number");
        goto out;
      }
    }
    else if (strcmp(a, "--train") == 0) in_train = true;
    else if (strcmp(a, "--max-gap") == 0 && more) {
      if (!parse_double(argv[++i], &o.trips.max_gap_s) || !(o.trips.max_gap_s > 0)) {
        diag_error(NULL, 0, "--max-gap needs a positive number of seconds");
        goto out;
      }
    } else if (strcmp(a, "--format") == 0 && more) {
      if (!trip_format_parse(argv[++i], &o.trips.format)) {
        diag_error(NULL, 0, "unknown --format '%s'", argv[i]);
        goto out;
      }
    } else if (strcmp(a, "--regen") == 0 && more) {
      if (ev_regen_parse(argv[++i], &o.regen) != 0) {
        diag_error(NULL, 0, "unknown --regen '%s' (full, fuzzy or none)", argv[i]);
        goto out;
      }
    } else if (a[0] == '-' && a[1]) {
      diag_error(NULL, 0, "gap: unknown option or missing value: '%s'", a);
      usage(stderr);
      goto out;
    } else {
      train[np] = in_train;
      paths[np++] = a;
    }
  }
  if (!o.vehicle || np == 0) {
    diag_error(NULL, 0, "gap needs --vehicle and at least one trip");
    usage(stderr);
    goto out;
  }
  rc = gap_run(&o, paths, train, np);
out:
  free(paths);
  free(train);
  return rc;
}

/* NAME,NAME,...: sets set[e] for each; false (and an error) on an
 * unknown name.  A NULL list sets nothing. */
static bool effect_list(const char *list, const char *opt, bool *set)
{
  if (!list) return true;
  char *buf = xstrdup(list), *next;
  bool ok = true;
  for (char *tok = buf; tok; tok = next) {
    next = strchr(tok, ',');
    if (next) *next++ = 0;
    int e = gap_effect_lookup(tok);
    if (e < 0) {
      diag_error(NULL, 0, "%s: unknown effect '%s'", opt, tok);
      ok = false;
    } else set[e] = true;
  }
  free(buf);
  return ok;
}

int gap_run(const gap_options *o, const char **paths, const bool *train, size_t np)
{
  vehicle veh;
  beta_source beta = { 0 };
  gap_ctx *g = xcalloc(1, sizeof *g);
  int rc = 1;
  memset(&veh, 0, sizeof veh);
  if (!vehicle_load(&veh, o->vehicle)) goto out0;
  if (o->regen == EV_REGEN_FUZZY && !beta_open(&beta, o->fis)) goto out1;
  gap_model_init(&g->m, &veh.v, o->regen);
  g->fit_voltage = o->fit_voltage;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) g->enabled[e] = o->effects == NULL;
  if (!effect_list(o->effects, "--effects", g->enabled) ||
      !effect_list(o->force, "--force", g->forced))
    goto out2;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) g->enabled[e] |= g->forced[e];
  g->tr = xcalloc(np, sizeof *g->tr);
  bool ok = true;
  for (size_t t = 0; t < np; t++) {
    gap_trip *tr = &g->tr[t];
    if (!trip_read(&tr->t, paths[t], &o->trips)) { ok = false; trip_free(&tr->t); continue; }
    if (!tr->t.ch[CH_CURRENT] || tr->t.nmissing[CH_CURRENT] == tr->t.n) {
      diag_error(paths[t], 0, "gap needs a measured 'current_a' channel");
      ok = false;
      trip_free(&tr->t);
      continue;
    }
    if (tr->t.n < 10) {
      diag_error(paths[t], 0, "too short for gap: %zu samples", tr->t.n);
      ok = false;
      trip_free(&tr->t);
      continue;
    }
    sig_derive(&tr->t, &signal_defaults);
    if (o->no_torque) {   /* --no-torque: as if the log had none */
      free(tr->t.ch[CH_TORQUE]);
      tr->t.ch[CH_TORQUE] = NULL;
    }
    tr->path = paths[t];
    tr->is_train = train[t];
    gap_prepare_trip(&g->m, &veh, &beta, tr);
    g->ntr = t + 1;
    g->ntrain += train[t];
  }
  if (!ok) goto out3;
  if (g->ntrain == np) {
    diag_error(NULL, 0, "gap: every trip is a --train trip; name some to analyse");
    goto out3;
  }
  rc = gap_analyse(g, o);
out3:
  for (size_t t = 0; t < g->ntr; t++) gap_free_trip(&g->tr[t]);
  free(g->tr);
  free(g->cells);
out2:
  if (o->regen == EV_REGEN_FUZZY) beta_close(&beta);
out1:
  vehicle_free(&veh);
out0:
  free(g);
  return rc;
}

int gap_analyse(gap_ctx *g, const gap_options *o)
{
  gap_aug_neutral(&g->m, &g->base);
  GAP_BIC_MIN = o->bic_min;
  g->use[GAP_CI] = true;
  g->has_soc = false;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    g->use[GAP_CV] |= tr->vm != NULL && g->fit_voltage;
    g->use[GAP_CS] |= tr->sm != NULL;
    g->use[GAP_CT] |= tr->tm != NULL;
    g->has_soc |= tr->sm != NULL;
    if (tr->k.amb)
      for (size_t i = 0; i < tr->n; i++) g->amb_below_set += tr->k.amb[i] < GAP_AUX_SET_POINT_C;
  }
  cache_drive(g);
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    base_outputs(g, tr, &tr->base);
    base_outputs(g, tr, &tr->cur);
    for (size_t i = 0; i < tr->n; i++)
      if (-tr->pm[i] > g->regen_pmax) g->regen_pmax = -tr->pm[i];
  }
  make_folds(g);
  size_t nf[2] = { 0, 0 };
  for (size_t t = 0; t < g->ntr; t++)
    for (size_t i = 0; i < g->tr[t].n; i++)
      if (g->tr[t].im[i] == g->tr[t].im[i]) nf[g->tr[t].fold[i]]++;
  if (nf[0] < 10 || nf[1] < 10) {
    diag_error(g->ntr == 1 ? g->tr[0].path : NULL, 0,
               "too little data to hold any out (%zu training, %zu held-out samples with "
               "current): give at least two minutes of log, or several trips", nf[0], nf[1]);
    return 1;
  }
  classify(g);
  /* 1. alignment (uses the raw channels; leaves the chosen shift applied) */
  measure_tau(g);
  time_lag_effect(g);
  measure_tau(g);
  score_base(g);
  noise_weights(g);
  /* 2. where */
  summary(g, &g->base, false, &g->sum0);
  where(g);
  worst_segments(g);
  /* 3. which and 4. how far */
  which(g);
  summary(g, &g->base, true, &g->sum1);
  if (!o->quiet) write_text(g, stdout);
  /* --report DIR and --json FILE are one output set (fclc/fileio.h): the
   * report is drawn in a temporary directory, and both land together once
   * standard output, too, was written */
  fclc_outputs outs = { 0 };
  const char *dir = o->report ? fclc_output_dir(&outs, o->report) : NULL;
  FILE *fp = NULL;
  if ((o->report && !dir) || (o->json && !(fp = fclc_output_file(&outs, o->json)))) {
    diag_error(NULL, 0, "%s", outs.msg);
    return 1;
  }
  if (dir && gap_report(g, dir) != 0) {
    fclc_output_discard(&outs);
    return 1;
  }
  if (fp) write_json(g, fp);
  if (fclc_output_commit(&outs) != 0) {
    diag_error(NULL, 0, "%s", outs.msg);
    return 1;
  }
  return 0;
}
