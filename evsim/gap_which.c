/* gap_which.c: which unmodelled effect causes the gap, and how far
 * adding it shrinks the held-out error.
 *
 * Every effect of effects.c is fitted on the training data and scored on
 * the held-out data (gap_data.c), then selected greedily while the
 * held-out BIC (2 NLL + k ln(sum m)) drops by more than --bic-min (6,
 * "strong"), or when --force names it (a calibration: the parameters of
 * effects the model is known to lack, fitted jointly whatever the BIC
 * says).  Candidates after the first are fitted jointly with the effects
 * already selected (Nelder-Mead), and a cheap three-point look (screen)
 * skips the full search for effects that cannot reach the threshold.
 * Effects whose residual sensitivities point the same way (|cos| >= 0.95)
 * are one collinear group; effects the held-out data cannot tell from the
 * one just taken join it jointly when the joint model passes too; after
 * the selection the selected parameters are refitted on all the data.
 */
#include "gap.h"

#include <stdlib.h>
#include <string.h>

enum { GAP_MAX_ROUNDS = 6, GAP_SENS_PER = 4 };
static const double GAP_COLLINEAR = 0.95;   /* |cos| of two sensitivities */


/* Search box, neutral start, probe (a realistic size for the sensitivity)
 * and Hessian step of each effect's parameters. */
typedef struct {
  double lo[GAP_PMAX], hi[GAP_PMAX], probe[GAP_PMAX], h[GAP_PMAX];
} effect_box;

static bool effect_setup(const gap_ctx *g, int e, effect_box *b)
{
  const ev_vehicle *v = &g->m->veh.v;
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
  case GAP_E_DRIVE_WARMUP:
    *b = (effect_box){ { -20 }, { 200 }, { 10 }, { 0.5 } };
    return g->amb_below_set > 0;
  case GAP_E_TYRE_WARMUP:
    *b = (effect_box){ { -0.01 }, { 0.1 }, { 0.01 }, { 0.0005 } };
    return g->amb_below_set > 0;
  case GAP_E_R_TEMP: {
    /* the logs' battery temperature (battery_c) */
    *b = (effect_box){ { -2000 }, { 15000 }, { 3000 }, { 50 } };
    bool any = false;
    for (size_t t = 0; t < g->ntr; t++) any |= g->tr[t].s.k.bt != NULL;
    return any;
  }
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

/* The training NLL with effect e's parameters at x[0 .. nparam - 1] on
 * top of the trial.  x has nparam values: callers that vary one
 * parameter of a two-parameter effect use fit_score / fit_fn1, which
 * keep the other at the trial's value (issue 15 #5: screen passed one
 * double where aux_temperature reads two). */
static double fit_fn(void *vctx, const double *x)
{
  fit_ctx *c = vctx;
  gap_aug a = c->trial;
  gap_score s;
  for (int j = 0; j < gap_effects[c->e].nparam; j++) a.p[c->e][j] = x[j];
  gap_eval_fold(c->g, &a, c->drive, c->fold, &s);
  return gap_score_nll(c->g, &s, c->fold);
}

/* fit_fn that also hands back the score. */
static double fit_score(fit_ctx *c, double x, gap_score *s)
{
  gap_aug a = c->trial;
  a.p[c->e][0] = x;
  gap_eval_fold(c->g, &a, c->drive, c->fold, s);
  return gap_score_nll(c->g, s, c->fold);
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
    double f = gap_chan_floor(ch), m = (double)n / g->tau[0][ch];
    if (q < 0) q = 0;
    double gain = 0.5 * m * (log(sse[1] / (double)n + f * f) - log(q / (double)n + f * f));
    if (gain > best) best = gain;
  }
  return best;
}

/* The NLL with the first parameter at x, any second one as in the trial. */
static double fit_fn1(void *vctx, double x)
{
  gap_score s;
  return fit_score(vctx, x, &s);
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
  gap_aug_neutral(&g->m->veh.v, &n);
  double f0 = gap_score_nll(g, &g->base_train, 0), gain, x[GAP_PMAX];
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
    for (int j = 0; j < GAP_PMAX; j++) { r->par[j] = x[j]; r->sd[j] = NAN_D; }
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
      double fs0 = fit_fn1(&cs, nx), fsp = fit_fn1(&cs, xp);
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
    r->sd[0] = cur > 0 ? sqrt(1 / cur) : NAN_D;
    for (int j = 1; j < GAP_PMAX; j++) { r->par[j] = g->base.p[e][j]; r->sd[j] = NAN_D; }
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
  gap_eval_fold(j->c.g, &a, true, 0, &s);
  return gap_score_nll(j->c.g, &s, 0);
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
    double best = INF_D;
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
    gap_aug_neutral(&g->m->veh.v, &n);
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
  for (int j = 0; j < np; j++) r->sd[j] = ok ? sqrt(inv[j * np + j]) : NAN_D;
  for (int j = 0; j < np; j++) r->joint.p[e][j] = r->par[j];
  double f0 = gap_score_nll(g, &g->base_train, 0);
  if (g->nsel > 0 && (c.joint_hint || g->forced[e] || f0 - r->nll_train >= GAP_SCREEN))
    joint_refit(g, e, &r->joint);
  for (int j = 0; j < np; j++) r->par[j] = r->joint.p[e][j];
  r->nsim_fit = g->nsim - nsim0;
}

/* Held-out numbers of aug against the base: fills the before/after
 * fields and dbic; k is the effect's parameter count. */
static void heldout(gap_ctx *g, const gap_aug *aug, bool drive, int k, gap_result *r)
{
  gap_score *s0 = &g->base_test, s1;
  gap_eval_fold(g, aug, drive, 1, &s1);
  double n0 = gap_score_nll(g, s0, 1), n1 = gap_score_nll(g, &s1, 1);
  r->dbic = 2 * (n1 - n0) + k * log(gap_score_m(g, &s1, 1));
  r->ho_rmse[0] = gap_score_rmse(s0, GAP_CI);
  r->ho_rmse[1] = gap_score_rmse(&s1, GAP_CI);
  r->ho_volt[0] = gap_score_rmse(s0, GAP_CV);
  r->ho_volt[1] = gap_score_rmse(&s1, GAP_CV);
  r->ho_soc[0] = gap_soc_rmse_pp(s0);
  r->ho_soc[1] = gap_soc_rmse_pp(&s1);
  r->ho_energy[0] = gap_energy_pct(s0);
  r->ho_energy[1] = gap_energy_pct(&s1);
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
    if (!gap_trip_in_fold(tr, 0)) continue;
    gap_sim_trip(g, tr, &a, drive, &tr->work);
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

/* ------------------------------------------------------------ which */

/* Selected effects first, in selection order, then the applicable ones
 * by held-out BIC. */
static int cmp_rank(int a, int b, const void *ctx)
{
  const gap_ctx *g = ctx;
  const gap_result *x = &g->res[a], *y = &g->res[b];
  if (x->selected != y->selected) return x->selected ? -1 : 1;
  if (x->selected) return x->sel_pos - y->sel_pos;
  if (x->applicable != y->applicable) return x->applicable ? -1 : 1;
  return (x->dbic > y->dbic) - (x->dbic < y->dbic);
}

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

/* Alternatives the held-out data cannot tell from the effect just taken:
 * effects of other collinear groups that passed this round too, within
 * g->bic_min of it.  On the winter i3 logs with the heating withheld,
 * drag (-83) and rolling_resistance (-78) are such a pair, and swapping
 * the training and held-out halves reverses their order; taking one
 * would pretend to tell them apart, and the accessory load would absorb
 * the road load the other one carries.  They are refitted jointly with
 * it (one Nelder-Mead over all the selected parameters) and join as a
 * group when the joint model passes the threshold on held-out data too;
 * every member then shows the group's held-out figures. */
static int cmp_dbic(int a, int b, const void *ctx)
{
  const gap_ctx *g = ctx;
  const gap_result *x = &g->res[a], *y = &g->res[b];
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
    if (x->dbic < -g->bic_min && x->dbic - rb->dbic < g->bic_min) cand[nc++] = e;
  }
  gap_sort(cand, nc, cmp_dbic, g);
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
  if (!(jr.dbic < -g->bic_min)) return;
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
  gap_eval_fold(j->c.g, &a, true, 0, &s0);
  gap_eval_fold(j->c.g, &a, true, 1, &s1);
  return gap_score_nll(j->c.g, &s0, 0) + gap_score_nll(j->c.g, &s1, 1);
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
    r->sd[j.par[k]] = ok ? sqrt(inv[k * j.n + k]) : NAN_D;
  }
}

/* Greedy forward selection by held-out BIC. */
void gap_which(gap_ctx *g)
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
      for (int j = 0; j < GAP_PMAX; j++) r->par[j] = r->sd[j] = NAN_D;
      for (int j = 0; j < 2; j++)
        r->ho_rmse[j] = r->ho_volt[j] = r->ho_soc[j] = r->ho_energy[j] = NAN_D;
      r->dbic = r->energy_kwh = NAN_D;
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
      if ((r->dbic < -g->bic_min || g->forced[e]) && (best < 0 || r->dbic < g->res[best].dbic))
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
    gap_cache_drive(g);
    /* the residual's persistence was partly the effect just added */
    for (size_t t = 0; t < g->ntr; t++)
      gap_base_outputs(g, &g->tr[t], &g->tr[t].cur);
    gap_measure_tau(g);
    gap_score_base(g);
  }
  refit_all(g);
  /* energy each effect adds: a selected one against the final model
   * without it, any other against the final model with it */
  double e_fin = gap_total_energy(g, &g->base, true);
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    gap_result *r = &g->res[e];
    if (!r->fitted || e == GAP_E_TIME_LAG) continue;
    gap_aug a = g->base, n;
    gap_aug_neutral(&g->m->veh.v, &n);
    if (r->selected) memcpy(a.p[e], n.p[e], sizeof a.p[e]);
    else memcpy(a.p[e], r->par, sizeof a.p[e]);
    double e1 = gap_total_energy(g, &a, true);
    r->energy_kwh = (r->selected ? e_fin - e1 : e1 - e_fin) / EV_J_PER_KWH;
  }
  for (int k = 0; k < g->nsel; k++) g->res[g->sel[k]].sel_pos = k;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) g->rank[e] = e;
  gap_sort(g->rank, GAP_EFFECT_COUNT, cmp_rank, g);
}

