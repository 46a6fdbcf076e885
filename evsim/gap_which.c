/* gap_which.c: which unmodelled effect causes the gap, and how far
 * adding it shrinks the held-out error.
 *
 * Every round linearizes the model at the effects selected so far
 * (gap_lin.c: one simulation per parameter) and judges every candidate
 * effect by k-fold cross-validation: for each fold, the candidate and the
 * selected effects are fitted jointly on the other folds' units and scored
 * on the fold's own; the held-out NLLs are summed over the folds and
 * averaged over the repetitions of the deal (gap_make_folds), and the
 * held-out BIC (2 NLL + k ln(sum m)) against the selected effects alone
 * must drop by more than --bic-min (6, "strong"); --force selects effects
 * whatever it says (a calibration of effects the model is known to lack).
 * Every unit is held out once in every deal, so the figure does not hang
 * on one split, and the fits on the folds are small solves on sufficient
 * statistics, so k folds cost no more simulations than one.
 *
 * The best candidate is taken; effects of other collinear groups that the
 * held-out data cannot tell from it (they pass too, within --bic-min of
 * it) are tested jointly with it and join it when the joint model passes;
 * effects whose sensitivities point the same way (|cos| >= 0.95) are one
 * collinear group and reported as such.  After each selection the
 * selected effects are refitted on all the data by Gauss-Newton with true
 * simulations (each step checked by the next linearization), the base
 * moves there, and the next round linearizes at it.
 *
 * Threshold effects (the regeneration cut-off and power cap) do nothing
 * at neutral, so their sensitivity there is nil: each is first switched on
 * at two probe values (true simulations); one that gains is fitted alone
 * on all the data, and linearized at that anchor.
 *
 * Finally the accessory statement: the energy of the selected accessory
 * effects over the measured samples, its uncertainty (the fit's curvature
 * and the spread over the folds), the direct evidence (standstill power,
 * the power balance given the logged drive), and whether the data could
 * tell it from the other effects at all.
 */
#include "gap.h"

#include <stdlib.h>
#include <string.h>

enum { GAP_MAX_ROUNDS = 6 };
static const double GAP_COLLINEAR = 0.95;   /* |cos| of two sensitivities */
static const double GAP_SCREEN = 3;         /* NLL a threshold probe must gain */

/* Search box, linearization step, and (threshold effects) the two probes
 * of each effect's parameters. */
typedef struct {
  double lo[GAP_PMAX], hi[GAP_PMAX], h[GAP_PMAX], probe[2][GAP_PMAX];
  bool threshold;
} effect_box;

/* Does any trip log the battery's temperature (battery_c)? */
static bool logs_battery_temp(const gap_ctx *g)
{
  for (size_t t = 0; t < g->ntr; t++)
    if (g->tr[t].s.k.bt) return true;
  return false;
}

static bool effect_setup(const gap_ctx *g, int e, effect_box *b)
{
  const ev_vehicle *v = &g->m->veh.v;
  double pm = g->regen_pmax;
  memset(b, 0, sizeof *b);
  switch ((gap_effect)e) {
  case GAP_E_AUX_LOAD:
    *b = (effect_box){ { -3000 }, { 12000 }, { 200 }, { { 0 } }, false };
    return true;
  case GAP_E_AUX_TEMP:
    *b = (effect_box){ { -200, -400 }, { 800, 3000 }, { 20, 50 }, { { 0 } }, false };
    return g->amb_below_set > 0;
  case GAP_E_REGEN_CUTOFF:
    *b = (effect_box){ { 0, 0 }, { 40, 25 }, { 1, 1 }, { { 6, 5 }, { 12, 5 } }, true };
    return pm > 0;
  case GAP_E_REGEN_CAP:
    *b = (effect_box){ { 0.05 * pm }, { 1.02 * pm }, { 0.02 * pm }, { { 0.5 * pm }, { 0.8 * pm } },
                       true };
    return pm > 2000;
  case GAP_E_MASS:
    *b = (effect_box){ { -0.4 * v->mass_kg }, { 1.0 * v->mass_kg }, { 50 }, { { 0 } }, false };
    return true;
  case GAP_E_ROLLING:
    *b = (effect_box){ { 0 }, { 4 }, { 0.05 }, { { 0 } }, false };
    return v->rolling_resistance > 0;
  case GAP_E_DRAG:
    *b = (effect_box){ { 0.2 }, { 3 }, { 0.05 }, { { 0 } }, false };
    return v->drag_coefficient * v->frontal_area_m2 > 0;
  case GAP_E_GRADE:
    *b = (effect_box){ { -6 }, { 6 }, { 0.2 }, { { 0 } }, false };
    return true;
  case GAP_E_TIME_LAG:
    return true;
  case GAP_E_BATTERY_R:
    *b = (effect_box){ { 0.05 }, { 6 }, { 0.1 }, { { 0 } }, false };
    return true;
  case GAP_E_CAPACITY:
    *b = (effect_box){ { 0.3 * v->capacity_ah }, { 2.0 * v->capacity_ah }, { 0.02 * v->capacity_ah },
                       { { 0 } }, false };
    return g->has_soc;
  case GAP_E_MOTOR_EFF:
    *b = (effect_box){ { 0.6 }, { 1.15 }, { 0.01 }, { { 0 } }, false };
    return true;
  case GAP_E_DRIVE_WARMUP:
    *b = (effect_box){ { -20 }, { 200 }, { 10 }, { { 0 } }, false };
    return g->amb_below_set > 0;
  case GAP_E_TYRE_WARMUP:
    *b = (effect_box){ { -0.01 }, { 0.1 }, { 0.01 }, { { 0 } }, false };
    return g->amb_below_set > 0;
  case GAP_E_REGEN_COLD: {
    /* a cap that binds only once it is strong enough: probed, like the
     * other caps; needs the logs' battery temperature */
    double cm = v->regen_cold_max_w;
    *b = (effect_box){ { 0 }, { cm }, { 0.005 * cm }, { { 0.04 * cm }, { 0.08 * cm } }, true };
    return cm > 0 && pm > 2000 && logs_battery_temp(g);
  }
  case GAP_E_R_TEMP:
    /* the logs' battery temperature (battery_c) */
    *b = (effect_box){ { -2000 }, { 15000 }, { 3000 }, { { 0 } }, false };
    return logs_battery_temp(g);
  default:
    /* an effect without a box here is not fitted (add one) */
    return false;
  }
}

static int np_of(int e) { return gap_effects[e].nparam; }

/* ------------------------------------------------------------ layout */

/* A linearization and where each effect's coefficients are in it. */
typedef struct {
  gap_lin L;
  int jc[GAP_EFFECT_COUNT][GAP_PMAX];    /* J column of each parameter, or -1 */
  int off[GAP_EFFECT_COUNT];             /* offset column (a threshold at an anchor), or -1 */
  double at[GAP_EFFECT_COUNT][GAP_PMAX]; /* the value a zero coefficient means */
} layout;

typedef struct {
  bool in[GAP_EFFECT_COUNT];
} effset;

static void layout_free(layout *Y) { gap_lin_free(&Y->L); }

/* Linearizes at g->base with columns for the effects in `with`: a
 * threshold effect not selected is switched on at anchor[e]. */
static void layout_run(gap_ctx *g, layout *Y, const effset *with, const bool *selected,
                       double anchor[][GAP_PMAX])
{
  gap_lin_free(&Y->L);
  gap_lin_begin(&Y->L, &g->base);
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    Y->off[e] = -1;
    for (int j = 0; j < GAP_PMAX; j++) Y->jc[e][j] = -1;
    if (!with->in[e] || e == GAP_E_TIME_LAG) continue;
    effect_box b;
    effect_setup(g, e, &b);
    int ref = 0;
    for (int j = 0; j < np_of(e); j++) Y->at[e][j] = g->base.p[e][j];
    if (b.threshold && !selected[e]) {
      ref = Y->off[e] = gap_lin_add_offset(&Y->L, e, anchor[e]);
      for (int j = 0; j < np_of(e); j++) Y->at[e][j] = anchor[e][j];
    }
    for (int j = 0; j < np_of(e); j++) Y->jc[e][j] = gap_lin_add_j(&Y->L, e, j, b.h[j], ref);
  }
  gap_lin_run(g, &Y->L);
}

/* A model in a layout: its free coefficients, their bounds, the fixed
 * offsets switched on. */
typedef struct {
  int nfree, free[GAP_LIN_MAXCOL], eff[GAP_LIN_MAXCOL], par[GAP_LIN_MAXCOL];
  double lo[GAP_LIN_MAXCOL], hi[GAP_LIN_MAXCOL], a0[GAP_LIN_MAXCOL];
  int k;   /* parameter count */
} spec;

static void make_spec(const gap_ctx *g, const layout *Y, const effset *s, spec *sp)
{
  memset(sp, 0, sizeof *sp);
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    if (!s->in[e] || e == GAP_E_TIME_LAG) continue;
    effect_box b;
    effect_setup(g, e, &b);
    if (Y->off[e] >= 0) sp->a0[Y->off[e]] = 1;
    for (int j = 0; j < np_of(e); j++) {
      int c = Y->jc[e][j];
      if (c < 0) continue;
      int q = sp->nfree++;
      sp->free[q] = c;
      sp->eff[q] = e;
      sp->par[q] = j;
      sp->lo[q] = b.lo[j] - Y->at[e][j];
      sp->hi[q] = b.hi[j] - Y->at[e][j];
      sp->k++;
    }
  }
}

/* ------------------------------------------------------------ cross-validation */

typedef struct {
  int n;                         /* nrep x nfold */
  gap_stats all, *ho, *tr;
  double m_all;
} cvs;

static void cv_build(gap_ctx *g, const layout *Y, cvs *cv)
{
  int nc = Y->L.ncol;
  unsigned char *mask = xmalloc(g->nunit ? g->nunit : 1);
  cv->n = g->nrep * g->nfold;
  gap_stats_init(&cv->all, nc);
  gap_lin_sum(&Y->L, NULL, 0, &cv->all);
  cv->ho = xmalloc((size_t)cv->n * sizeof *cv->ho);
  cv->tr = xmalloc((size_t)cv->n * sizeof *cv->tr);
  for (int r = 0; r < g->nrep; r++)
    for (int f = 0; f < g->nfold; f++) {
      int q = r * g->nfold + f;
      gap_stats_init(&cv->ho[q], nc);
      gap_stats_init(&cv->tr[q], nc);
      gap_fold_mask(g, r, f, mask);
      gap_lin_sum(&Y->L, mask, 1, &cv->ho[q]);
      gap_lin_sum(&Y->L, mask, 2, &cv->tr[q]);
    }
  free(mask);
}

static void cv_free(cvs *cv)
{
  gap_stats_free(&cv->all);
  for (int q = 0; q < cv->n; q++) {
    gap_stats_free(&cv->ho[q]);
    gap_stats_free(&cv->tr[q]);
  }
  free(cv->ho);
  free(cv->tr);
}

/* The cross-validated figures of a model. */
typedef struct {
  double nll;                    /* held-out NLL, summed over folds, mean over deals */
  double m;                      /* held-out effective size (first deal) */
  double rmse, volt, soc;
  double energy;                 /* held-out energy error of the prediction, % */
  double a_all[GAP_LIN_MAXCOL];  /* the all-data fit */
  double nll_all;
} cv_out;

static double fold_fit(const gap_ctx *g, const gap_stats *S, const spec *sp, const double *start,
                       double *a)
{
  memcpy(a, start, GAP_LIN_MAXCOL * sizeof *a);
  return gap_lin_fit(g, S, sp->free, sp->nfree, sp->lo, sp->hi, a);
}

/* The held-out NLL of a deal is that of the cross-validated residuals
 * pooled over its folds, one variance per piece: every sample predicted
 * by the fit without its fold.  (Summing each fold's own NLL, with its
 * own variances, made the figure hang on how the units were grouped: on
 * single winter trips a near-threshold effect came and went with the
 * seed.) */
static void cv_eval(const gap_ctx *g, const cvs *cv, const spec *sp, cv_out *o)
{
  double a[GAP_LIN_MAXCOL];
  memset(o, 0, sizeof *o);
  o->nll_all = fold_fit(g, &cv->all, sp, sp->a0, o->a_all);
  double sc = 0, nc = 0, sv = 0, nv = 0, ss = 0, ns = 0, em = 0, es = 0;
  for (int r = 0; r < g->nrep; r++) {
    double sse[GAP_NPIECE] = { 0 }, nk[GAP_NPIECE] = { 0 };
    for (int f = 0; f < g->nfold; f++) {
      int q = r * g->nfold + f;
      const gap_stats *H = &cv->ho[q];
      fold_fit(g, &cv->tr[q], sp, o->a_all, a);
      for (int k = 0; k < GAP_NSCORED; k++) {
        if (!(H->n[k] > 0)) continue;
        sse[k] += gap_lin_sse(H, k, a);
        nk[k] += H->n[k];
      }
      if (r > 0) continue;
      for (int k = GAP_K_CUR; k < GAP_K_POW; k++) { sc += gap_lin_sse(H, k, a); nc += H->n[k]; }
      sc += gap_lin_sse(H, GAP_K_CURALL, a);
      nc += H->n[GAP_K_CURALL];
      sv += gap_lin_sse(H, GAP_K_VOLT, a);
      nv += H->n[GAP_K_VOLT];
      ss += gap_lin_sse(H, GAP_K_SOCTR, a);
      ns += H->n[GAP_K_SOCTR];
      em += H->e_meas;
      double e = H->ep[0];
      for (int c = 1; c < cv->all.ncol; c++) e += a[c] * H->ep[c];
      es += e;
    }
    for (int k = 0; k < GAP_NSCORED; k++) {
      int c = gap_piece_chan(k);
      if (!(nk[k] > 0) || !g->use[c]) continue;
      double f = gap_chan_floor(c), m = nk[k] / g->tau[c];
      o->nll += 0.5 * m * log(sse[k] / nk[k] + f * f) / g->nrep;
      if (r == 0) o->m += m;
    }
  }
  o->rmse = nc > 0 ? sqrt(sc / nc) : NAN_D;
  o->volt = nv > 0 && g->use[GAP_CV] ? sqrt(sv / nv) : NAN_D;
  o->soc = gap_soc_rmse_pp(ss, ns);
  o->energy = em != 0 ? 100 * (em - es) / fabs(em) : NAN_D;
}

/* Parameters and their standard errors of the effects of sp at a (the
 * all-data fit), from the curvature of the all-data NLL. */
static void params_of(const gap_ctx *g, const layout *Y, const gap_stats *S, const spec *sp,
                      const double *a, double par[][GAP_PMAX], double sd[][GAP_PMAX])
{
  double H[GAP_LIN_MAXCOL * GAP_LIN_MAXCOL], inv[GAP_LIN_MAXCOL * GAP_LIN_MAXCOL];
  int n = sp->nfree;
  gap_lin_hessian(g, S, sp->free, n, a, H);
  bool ok = gap_invert_spd(n, H, inv);
  for (int q = 0; q < n; q++) {
    int e = sp->eff[q], j = sp->par[q];
    par[e][j] = Y->at[e][j] + a[sp->free[q]];
    double v = ok ? inv[q * n + q] : NAN_D;
    sd[e][j] = v > 0 ? sqrt(v) : NAN_D;
  }
}

/* ------------------------------------------------------------ refits */

/* The model aug with the effects of sp at coefficients a. */
static void aug_at(const layout *Y, const spec *sp, const double *a, gap_aug *aug)
{
  for (int q = 0; q < sp->nfree; q++) {
    int e = sp->eff[q], j = sp->par[q];
    aug->p[e][j] = Y->at[e][j] + a[sp->free[q]];
  }
}

/* Fits the effects in s on all the data with true simulations, starting
 * from *theta (and the rest of the model as in it): Gauss-Newton on the
 * NLL, each step checked by the true NLL at the next linearization and
 * halved when it got worse, until a step would gain less than GN_TOL.
 * Each linearization has the columns of `with` (s among them; threshold
 * effects not in `at_value` switched on at their anchors), so the last
 * one, Y, is the next round's: it is taken AT *theta, the fit (the step
 * it would still take is below GN_TOL).  sd gets the standard errors.
 * g->base is left as it was. */
static const double GN_TOL = 0.05;   /* NLL; the BIC threshold is 6 */

static void gn_fit(gap_ctx *g, const effset *s, const effset *with, const bool *at_value,
                   double anchor[][GAP_PMAX], gap_aug *theta, double sd[][GAP_PMAX], layout *Y)
{
  const gap_aug keep = g->base;
  double par[GAP_EFFECT_COUNT][GAP_PMAX];
  gap_aug good = *theta, cur = *theta;
  double good_nll = INF_D;
  for (int it = 0, halvings = 0; it < 12; it++) {
    g->base = cur;
    gap_cache_drive(g);
    layout_run(g, Y, with, at_value, anchor);
    gap_stats S;
    gap_stats_init(&S, Y->L.ncol);
    gap_lin_sum(&Y->L, NULL, 0, &S);
    spec sp;
    make_spec(g, Y, s, &sp);
    double a[GAP_LIN_MAXCOL];
    memcpy(a, sp.a0, sizeof a);
    double nll0 = gap_lin_nll(g, &S, a);
    if (nll0 > good_nll + 1e-9 * (1 + fabs(good_nll)) && halvings < 4) {
      /* the step made it worse: halve it, back towards the last good point */
      gap_stats_free(&S);
      halvings++;
      for (int e = 0; e < GAP_EFFECT_COUNT; e++)
        if (s->in[e])
          for (int j = 0; j < np_of(e); j++) cur.p[e][j] = 0.5 * (good.p[e][j] + cur.p[e][j]);
      /* the fifth time, the last good point itself */
      if (halvings == 4) cur = good;
      continue;
    }
    halvings = 0;
    double nll1 = gap_lin_fit(g, &S, sp.free, sp.nfree, sp.lo, sp.hi, a);
    params_of(g, Y, &S, &sp, a, par, sd);
    gap_stats_free(&S);
    if (nll0 - nll1 < GN_TOL) break;
    good = cur;
    good_nll = nll0;
    aug_at(Y, &sp, a, &cur);
  }
  *theta = cur;
  /* the sd above are at the fit's linearization; the point is Y's */
  g->base = keep;
  gap_cache_drive(g);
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
  if (x->fitted != y->fitted) return x->fitted ? -1 : 1;
  return (x->dbic > y->dbic) - (x->dbic < y->dbic);
}

static int cmp_dbic(int a, int b, const void *ctx)
{
  const gap_ctx *g = ctx;
  const gap_result *x = &g->res[a], *y = &g->res[b];
  return (x->dbic > y->dbic) - (x->dbic < y->dbic);
}

static int find_root(int *parent, int x)
{
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

/* The direction of an effect in a layout: its offset where it has one,
 * else its first parameter's sensitivity. */
static int direction(const layout *Y, int e)
{
  return Y->off[e] >= 0 ? Y->off[e] : Y->jc[e][0];
}

/* Collinear groups: effects whose sensitivities (each channel weighted by
 * 1 / its noise) have |cos| above GAP_COLLINEAR are joined (union-find). */
static void collinearity(gap_ctx *g, const layout *Y, const gap_stats *S)
{
  int parent[GAP_EFFECT_COUNT], nc = S->ncol;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) parent[e] = e;
  for (int a = 0; a < GAP_EFFECT_COUNT; a++)
    for (int b = 0; b < GAP_EFFECT_COUNT; b++) {
      g->cosm[a][b] = a == b ? 1 : 0;
      int ca = direction(Y, a), cb = direction(Y, b);
      if (a >= b || ca < 0 || cb < 0 || !g->res[a].applicable || !g->res[b].applicable) continue;
      double ab = 0, aa = 0, bb = 0;
      for (int k = 0; k < GAP_NSCORED; k++) {
        int c = gap_piece_chan(k);
        if (!g->use[c] || !(S->n[k] > 0)) continue;
        const double *G = S->G + (size_t)k * (size_t)nc * (size_t)nc;
        double w = g->wsens[c] * g->wsens[c];
        ab += w * G[ca * nc + cb];
        aa += w * G[ca * nc + ca];
        bb += w * G[cb * nc + cb];
      }
      double cs = aa > 0 && bb > 0 ? ab / sqrt(aa * bb) : 0;
      g->cosm[a][b] = g->cosm[b][a] = cs;
      if (fabs(cs) >= GAP_COLLINEAR) parent[find_root(parent, a)] = find_root(parent, b);
    }
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) g->res[e].group = find_root(parent, e);
}

static bool same_group(const gap_ctx *g, int a, int b)
{
  return g->res[a].group == g->res[b].group;
}

/* The effects selected so far, plus e (-1: none). */
static effset selected_plus(const gap_ctx *g, int e)
{
  effset s;
  memset(&s, 0, sizeof s);
  for (int k = 0; k < g->nsel; k++) s.in[g->sel[k]] = g->sel[k] != GAP_E_TIME_LAG;
  if (e >= 0) s.in[e] = true;
  return s;
}

/* Threshold effects not selected: the better of two probes, by true
 * simulation; one that gains is fitted alone on all the data (on top of
 * the base) and is linearized at that fit. */
static void anchors(gap_ctx *g, const bool *selected, double anchor[][GAP_PMAX], double *gain)
{
  layout P;
  memset(&P, 0, sizeof P);
  gap_lin_begin(&P.L, &g->base);
  int col[GAP_EFFECT_COUNT][2];
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    effect_box b;
    col[e][0] = col[e][1] = -1;
    if (!g->res[e].applicable || selected[e] || !effect_setup(g, e, &b) || !b.threshold) continue;
    for (int p = 0; p < 2; p++) col[e][p] = gap_lin_add_offset(&P.L, e, b.probe[p]);
  }
  if (P.L.ncol == 1) return;
  gap_lin_run(g, &P.L);
  gap_stats S;
  gap_stats_init(&S, P.L.ncol);
  gap_lin_sum(&P.L, NULL, 0, &S);
  double a[GAP_LIN_MAXCOL] = { 0 };
  double f0 = gap_lin_nll(g, &S, a);
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    if (col[e][0] < 0) continue;
    effect_box b;
    effect_setup(g, e, &b);
    double f[2];
    for (int p = 0; p < 2; p++) {
      memset(a, 0, sizeof a);
      a[col[e][p]] = 1;
      f[p] = gap_lin_nll(g, &S, a);
    }
    int bp = f[1] < f[0];
    memcpy(anchor[e], b.probe[bp], sizeof anchor[e]);
    gap_result *r = &g->res[e];
    r->screened = f0 - f[bp] < GAP_SCREEN && !g->forced[e];
    if (!r->screened) {
      effset s;
      memset(&s, 0, sizeof s);
      s.in[e] = true;
      gap_aug th = g->base;
      memcpy(th.p[e], anchor[e], sizeof th.p[e]);
      double sd[GAP_EFFECT_COUNT][GAP_PMAX];
      layout Y;
      memset(&Y, 0, sizeof Y);
      long n0 = g->nsim;
      bool all[GAP_EFFECT_COUNT];
      for (int k = 0; k < GAP_EFFECT_COUNT; k++) all[k] = true;
      gn_fit(g, &s, &s, all, anchor, &th, sd, &Y);
      layout_free(&Y);
      r->nsim_fit += g->nsim - n0;
      memcpy(anchor[e], th.p[e], sizeof anchor[e]);
    }
    gain[e] = f0 - f[bp];
  }
  gap_stats_free(&S);
  layout_free(&P);
}

/* Does the held-out energy error of the prediction get worse (by more
 * than a point) from before to after? */
static bool worse_energy(double before, double after)
{
  return isfinite(before) && isfinite(after) && fabs(after) > fabs(before) + 1;
}

/* Records the cross-validated figures of the model o (the selected
 * effects and e) against those of the selected effects alone, o0. */
static void record(gap_ctx *g, int e, int round, const layout *Y, const cvs *cv, const spec *sp,
                   const cv_out *o, const cv_out *o0, int k)
{
  gap_result *r = &g->res[e];
  double par[GAP_EFFECT_COUNT][GAP_PMAX], sd[GAP_EFFECT_COUNT][GAP_PMAX];
  params_of(g, Y, &cv->all, sp, o->a_all, par, sd);
  for (int j = 0; j < GAP_PMAX; j++) {
    r->par[j] = j < np_of(e) ? par[e][j] : g->base.p[e][j];
    r->sd[j] = j < np_of(e) ? sd[e][j] : NAN_D;
  }
  r->dbic = 2 * (o->nll - o0->nll) + k * log(o->m > 1 ? o->m : 1);
  r->ho_rmse[0] = o0->rmse;
  r->ho_rmse[1] = o->rmse;
  r->ho_volt[0] = o0->volt;
  r->ho_volt[1] = o->volt;
  r->ho_soc[0] = o0->soc;
  r->ho_soc[1] = o->soc;
  r->ho_energy[0] = o0->energy;
  r->ho_energy[1] = o->energy;
  r->round = round;
  r->fitted = true;
}

/* Selects e: into g->sel, and the model's start for the refit. */
static void take(gap_ctx *g, int e)
{
  g->res[e].selected = true;
  g->sel[g->nsel++] = e;
}

/* Refits every selected effect on all the data from start (true
 * simulations), moves the base there, and re-measures what depends on it;
 * Y keeps the refit's last linearization. */
static void refit_selected(gap_ctx *g, gap_aug *start, const effset *with, const bool *selected,
                           double anchor[][GAP_PMAX], layout *Y)
{
  effset s = selected_plus(g, -1);
  double sd[GAP_EFFECT_COUNT][GAP_PMAX];
  long n0 = g->nsim;
  gap_progress(g, "refitting the selected effects on all the data");
  gn_fit(g, &s, with, selected, anchor, start, sd, Y);
  g->base = *start;
  gap_cache_drive(g);
  for (int k = 0; k < g->nsel; k++) {
    int e = g->sel[k];
    if (e == GAP_E_TIME_LAG) continue;
    for (int j = 0; j < np_of(e); j++) {
      g->res[e].par[j] = g->base.p[e][j];
      g->res[e].sd[j] = sd[e][j];
    }
    g->res[e].nsim_fit += (g->nsim - n0) / g->nsel;
  }
  /* the residual's persistence was partly the effect just added */
  for (size_t t = 0; t < g->ntr; t++) gap_base_outputs(g, &g->tr[t], &g->tr[t].cur);
  gap_measure_tau(g);
}

/* Alternatives the held-out data cannot tell from the effect just taken:
 * effects of other collinear groups that passed this round too, within
 * --bic-min of it.  On the winter i3 logs with the heating withheld, drag
 * and rolling_resistance are such a pair; taking one would pretend to
 * tell them apart.  They are fitted jointly with it and join as a group
 * when the joint model passes on held-out data too; every member then
 * shows the group's held-out figures.  Returns the joint model's spec
 * and figures in sp, o when they join. */
static bool ties(gap_ctx *g, int best, int round, const layout *Y, const cvs *cv,
                 const cv_out *o0, spec *sp, cv_out *o)
{
  int cand[GAP_EFFECT_COUNT], nc = 0, tie[GAP_EFFECT_COUNT], nt = 0;
  const gap_result *rb = &g->res[best];
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    const gap_result *x = &g->res[e];
    if (e == best || e == GAP_E_TIME_LAG || x->selected || !x->fitted || x->round != round)
      continue;
    if (x->dbic < -g->bic_min && !x->held_back && x->dbic - rb->dbic < g->bic_min) cand[nc++] = e;
  }
  gap_sort(cand, nc, cmp_dbic, g);
  for (int k = 0; k < nc; k++) {
    bool dup = same_group(g, cand[k], best);
    for (int s = 0; s < g->nsel; s++) dup |= same_group(g, cand[k], g->sel[s]);
    for (int j = 0; j < nt; j++) dup |= same_group(g, cand[k], tie[j]);
    if (!dup) tie[nt++] = cand[k];
  }
  if (nt == 0) return false;
  effset J = selected_plus(g, best);
  int k = np_of(best);
  for (int j = 0; j < nt; j++) {
    J.in[tie[j]] = true;
    k += np_of(tie[j]);
  }
  make_spec(g, Y, &J, sp);
  cv_eval(g, cv, sp, o);
  double dbic = 2 * (o->nll - o0->nll) + k * log(o->m > 1 ? o->m : 1);
  if (!(dbic < -g->bic_min) || worse_energy(o0->energy, o->energy)) return false;
  double par[GAP_EFFECT_COUNT][GAP_PMAX], sd[GAP_EFFECT_COUNT][GAP_PMAX];
  params_of(g, Y, &cv->all, sp, o->a_all, par, sd);
  for (int j = -1; j < nt; j++) {
    int e = j < 0 ? best : tie[j];
    gap_result *x = &g->res[e];
    x->dbic = dbic;
    x->ho_rmse[1] = o->rmse;
    x->ho_volt[1] = o->volt;
    x->ho_soc[1] = o->soc;
    x->ho_energy[1] = o->energy;
    for (int p = 0; p < np_of(e); p++) { x->par[p] = par[e][p]; x->sd[p] = sd[e][p]; }
    if (j >= 0) {
      take(g, e);
      x->joint_with = best;
    }
  }
  g->res[best].joint_with = tie[0];
  return true;
}

/* ------------------------------------------------------------ afterwards */

/* Each trip's figures with the selected effects fitted without it (its
 * fold's training units; --train: the training trips), by the last
 * refit's linearization: its fold's coefficients, then a true simulation
 * of the model as a user runs it. */
static void heldout_trips(gap_ctx *g, const layout *Y, const cvs *cv, const spec *sp,
                          const double *a_all)
{
  double a[GAP_LIN_MAXCOL];
  for (int f = 0; f < g->nfold; f++) {
    gap_aug th = g->base;
    fold_fit(g, &cv->tr[f], sp, a_all, a);
    aug_at(Y, sp, a, &th);
    for (size_t t = 0; t < g->ntr; t++) {
      gap_trip *tr = &g->tr[t];
      if (tr->fold != f) continue;
      gap_predict(g, tr, &th, &tr->work);
      gap_trip_summary(tr, &tr->work, &tr->ho);
      tr->has_ho = true;
    }
  }
}

/* The accessory power the model asks over the samples with a measured
 * current, J: the battery stage with no motor power gives the accessory
 * power alone (the trip's, plus whatever the effects add). */
static double acc_energy(gap_ctx *g, const gap_aug *a)
{
  double e = 0;
  const ev_vehicle *v = &g->m->veh.v;
  ev_ext x;
  gap_aug_ext(v, a, &x);
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    for (size_t i = 0; i < tr->n; i++) tr->pmw[i] = 0;
    ev_battery_trip_out b = { tr->work.i, tr->work.v, tr->work.soc, NULL, tr->work.vr,
                              NULL, NULL, NULL, 0, 0 };
    ev_trip_battery(v, g->m->tb, &x, &tr->s.k, tr->pmw, &b);
    for (size_t i = 0; i < tr->n; i++)
      if (tr->im[i] == tr->im[i]) e += tr->work.vr[i] * tr->s.k.dt[i];
    g->nsim++;
    g->nsim_samples += (double)tr->n;
  }
  return e;
}

/* The direct evidence: the power at standstill beyond the model's
 * accessory input, and (trips with the logged drive) the power balance
 * sum (V I - P_m(logged torque) - P_acc) dt. */
static void evidence(gap_ctx *g, gap_accessory *ac)
{
  double es = 0, eb = 0;
  ac->cond = true;
  ac->still_s = ac->measured_s = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    const ev_trip *k = &tr->s.k;
    ac->cond &= tr->cond;
    if (tr->cond) gap_logged_drive(tr, 1, tr->pmw, 0, tr->n);
    for (size_t i = 0; i < tr->n; i++) {
      if (!(tr->im[i] == tr->im[i])) continue;
      ac->measured_s += k->dt[i];
      double vm = tr->vm && tr->vm[i] == tr->vm[i] ? tr->vm[i] : NAN_D;
      if (vm != vm) continue;
      double p = vm * tr->im[i] - k->aux[i];
      if (k->v[i] == 0) {
        ac->still_s += k->dt[i];
        es += p * k->dt[i];
      }
      if (tr->cond && tr->tmw[i] == tr->tmw[i]) eb += (p - tr->pmw[i]) * k->dt[i];
    }
  }
  ac->still_w = ac->still_s > 0 ? es / ac->still_s : NAN_D;
  ac->balance_kwh = ac->cond ? eb / EV_J_PER_KWH : NAN_D;
}

/* Does effect e change the accessory power?  (Battery-side effects only:
 * an accessory is not a property of the drive.) */
static bool is_accessory(gap_ctx *g, int e, double e_base)
{
  if (gap_effects[e].stage != GAP_STAGE_AUX || !g->res[e].applicable) return false;
  gap_aug a = g->base;
  for (int j = 0; j < np_of(e); j++) a.p[e][j] += 1;
  return fabs(acc_energy(g, &a) - e_base) > 1e-6;
}

/* The accessory statement (see gap.h): what the data say about the
 * accessory load, with its uncertainty, and whether they can tell it
 * from the other effects at all.  The accessory effects are the selected
 * ones, or (none selected) the best candidate fitted on top of the
 * selection.  When its estimate is correlated with another selected
 * effect (|rho| >= 0.5: on one winter trip, the motor efficiency trades
 * against a heater whose power the accessory effect's shape does not
 * follow exactly), the data cannot tell the two apart; the answer is then
 * the one with that effect at the vehicle's value -- what the vehicle
 * file, calibrated on other data, says -- and the verdict says so. */
static void accessory(gap_ctx *g, const layout *Y, const cvs *cv, const spec *sel_sp)
{
  gap_accessory *ac = &g->acc;
  gap_aug n;
  gap_aug_neutral(&g->m->veh.v, &n);
  memset(ac, 0, sizeof *ac);
  ac->effect = ac->confounder = -1;
  ac->sd_kwh = ac->fold_sd_kwh = NAN_D;
  evidence(g, ac);
  double e_base = acc_energy(g, &g->base);
  bool acc[GAP_EFFECT_COUNT] = { false };
  int best = -1;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    acc[e] = is_accessory(g, e, e_base);
    if (!acc[e]) continue;
    if (g->res[e].selected) {
      ac->in_model = true;
      if (ac->effect < 0) ac->effect = e;
    } else if (g->res[e].fitted &&
               (best < 0 || g->res[e].undone > g->res[best].undone ||
                (g->res[e].undone == g->res[best].undone && g->res[e].dbic < g->res[best].dbic))) {
      /* the best candidate; one whose round was undone first (it was the
       * selection's answer) */
      best = e;
    }
  }
  spec sp = *sel_sp;
  if (!ac->in_model) {
    if (best < 0) {
      snprintf(ac->verdict, sizeof ac->verdict, "%s", "no accessory effect applies");
      snprintf(ac->why, sizeof ac->why, "none of the accessory effects could be fitted");
      return;
    }
    effset s = selected_plus(g, best);
    make_spec(g, Y, &s, &sp);
    ac->effect = best;
  }
  double a_all[GAP_LIN_MAXCOL];
  fold_fit(g, &cv->all, &sp, sp.a0, a_all);
  gap_aug fit = g->base;
  aug_at(Y, &sp, a_all, &fit);
  double e_fit = acc_energy(g, &fit);
  ac->fitted_kwh = (e_fit - acc_energy(g, &n)) / EV_J_PER_KWH;
  /* the accessory energy is linear in the accessory coefficients */
  int nf = sp.nfree;
  double grad[GAP_LIN_MAXCOL] = { 0 };
  bool is_acc[GAP_LIN_MAXCOL] = { false };
  for (int q = 0; q < nf; q++) {
    if (!acc[sp.eff[q]]) continue;
    gap_aug a = fit;
    a.p[sp.eff[q]][sp.par[q]] += 1;
    grad[q] = (acc_energy(g, &a) - e_fit) / EV_J_PER_KWH;
    is_acc[q] = true;
  }
  /* its standard error, and its correlation with each other effect */
  double *H = xmalloc_d((size_t)nf * (size_t)nf), *C = xmalloc_d((size_t)nf * (size_t)nf);
  gap_lin_hessian(g, &cv->all, sp.free, nf, a_all, H);
  bool conf[GAP_EFFECT_COUNT] = { false };
  if (gap_invert_spd(nf, H, C)) {
    double var = 0, cg[GAP_LIN_MAXCOL];
    for (int p = 0; p < nf; p++) {
      cg[p] = 0;
      for (int q = 0; q < nf; q++) cg[p] += C[p * nf + q] * grad[q];
      var += grad[p] * cg[p];
    }
    ac->sd_kwh = var > 0 ? sqrt(var) : NAN_D;
    for (int p = 0; p < nf; p++) {
      if (is_acc[p] || !(var > 0) || !(C[p * nf + p] > 0)) continue;
      double rho = cg[p] / sqrt(var * C[p * nf + p]);
      int e = sp.eff[p];
      if (fabs(rho) >= 0.5) conf[e] = true;
      if (fabs(rho) > fabs(ac->rho)) {
        ac->rho = rho;
        ac->confounder = e;
      }
    }
  }
  free(H);
  free(C);
  /* the spread over the folds (the first deal): jackknife */
  if (g->nfold > 1 && g->ntrain == 0) {
    double ef[GAP_FOLDS_MAX], mean = 0, a[GAP_LIN_MAXCOL];
    for (int f = 0; f < g->nfold; f++) {
      fold_fit(g, &cv->tr[f], &sp, a_all, a);
      ef[f] = ac->fitted_kwh;
      for (int q = 0; q < nf; q++) ef[f] += grad[q] * (a[sp.free[q]] - a_all[sp.free[q]]);
      mean += ef[f] / g->nfold;
    }
    double ss = 0;
    for (int f = 0; f < g->nfold; f++) ss += (ef[f] - mean) * (ef[f] - mean);
    ac->fold_sd_kwh = sqrt((g->nfold - 1) * ss / g->nfold);
  }
  /* the effects it cannot be told from held at the vehicle's values (a
   * threshold effect, whose neutral is no value, stays as fitted) */
  ac->kwh = ac->fitted_kwh;
  bool any_conf = false;
  if (ac->confounder >= 0 && fabs(ac->rho) >= 0.5) {
    double a[GAP_LIN_MAXCOL], lo[GAP_LIN_MAXCOL], hi[GAP_LIN_MAXCOL];
    int fr[GAP_LIN_MAXCOL], m = 0;
    memcpy(a, a_all, sizeof a);
    for (int q = 0; q < nf; q++) {
      int c = sp.free[q], e = sp.eff[q], j = sp.par[q];
      if (conf[e] && isfinite(n.p[e][j])) {
        a[c] = n.p[e][j] - Y->at[e][j];
        any_conf = true;
      } else {
        fr[m] = c;
        lo[m] = sp.lo[q];
        hi[m] = sp.hi[q];
        m++;
      }
    }
    if (any_conf) {
      gap_lin_fit(g, &cv->all, fr, m, lo, hi, a);
      for (int q = 0; q < nf; q++)
        if (is_acc[q]) ac->kwh += grad[q] * (a[sp.free[q]] - a_all[sp.free[q]]);
    }
  }
  double sd = ac->sd_kwh;
  if (ac->fold_sd_kwh > sd || !(sd == sd)) sd = ac->fold_sd_kwh;
  double rel = fabs(ac->kwh) > 0 && sd == sd ? sd / fabs(ac->kwh) : NAN_D;
  const gap_result *r = &g->res[ac->effect];
  if (!ac->in_model && !r->held_back && !r->undone) {
    /* not selected: none beyond the vehicle's, or too few data to say.
     * An estimate that does not differ from zero is no evidence of
     * absence: "none" needs the estimate's two-sigma bound and, given the
     * logged drive, the direct power balance both below 5 % of the
     * battery energy; else the load may be there, unresolved (on a
     * 6-minute winter trip: 0.096 +- 0.069 kWh against 0.446 kWh of
     * battery energy, the heater seen at 4.7 kW at standstill).  An
     * estimate held at its bound has no standard error: the balance
     * alone decides, where there is one. */
    double small = 0.05 * fabs(g->sum0.e_meas_kwh);
    bool bounded = sd == sd && sd > 0 ? fabs(ac->kwh) + 2 * sd <= small : ac->cond;
    bool none = bounded && (!ac->cond || fabs(ac->balance_kwh) <= small);
    snprintf(ac->verdict, sizeof ac->verdict, "%s",
             none ? "no accessory load beyond the vehicle's (under 5 % of the battery energy)"
                  : "too little data to establish the accessory load");
    char bal[64] = "";
    if (ac->cond) snprintf(bal, sizeof bal, "the power balance %.3f kWh, ", ac->balance_kwh);
    snprintf(ac->why, sizeof ac->why, "the best accessory effect, %s, would add %.3f +- %.3f kWh "
             "(%sthe battery energy %.3f kWh), but its held-out BIC change is %+.1f (selection "
             "needs below %.0f)", gap_effects[ac->effect].name, ac->kwh, sd, bal,
             g->sum0.e_meas_kwh, r->dbic, -g->bic_min);
  } else if (!ac->in_model && r->undone) {
    snprintf(ac->verdict, sizeof ac->verdict, "%s",
             "an accessory load is seen, but not added to the model");
    snprintf(ac->why, sizeof ac->why, "%s (%.3f +- %.3f kWh) passes the held-out BIC, but its "
             "round (%d) was undone: with it the battery energy error grew from %+.1f to %+.1f "
             "%%: the drive side is off by about as much", gap_effects[ac->effect].name, ac->kwh,
             sd, r->undone, g->sum0.energy_pct, r->undone_pct);
  } else if (!ac->in_model) {
    snprintf(ac->verdict, sizeof ac->verdict, "%s",
             "an accessory load is seen, but not added to the model");
    snprintf(ac->why, sizeof ac->why, "%s (%.3f +- %.3f kWh) passes the held-out BIC, but with it "
             "the held-out energy error of the prediction grows from %+.1f to %+.1f %%: the drive "
             "side is off by about as much", gap_effects[ac->effect].name, ac->kwh, sd,
             r->ho_energy[0], r->ho_energy[1]);
  } else if (any_conf) {
    bool road = gap_effects[ac->confounder].stage == GAP_STAGE_DRIVE &&
                ac->confounder != GAP_E_MOTOR_EFF;
    snprintf(ac->verdict, sizeof ac->verdict, "cannot tell the accessory load from %s%s on "
             "these data", road ? "the road load, " : "", gap_effects[ac->confounder].name);
    snprintf(ac->why, sizeof ac->why, "it moves with %s (correlation %+.2f): %.3f kWh with %s at "
             "the vehicle's value, %.3f kWh with it fitted", gap_effects[ac->confounder].name,
             ac->rho, ac->kwh, gap_effects[ac->confounder].name, ac->fitted_kwh);
  } else if (!(rel <= 0.15)) {
    snprintf(ac->verdict, sizeof ac->verdict, "%s", "uncertain");
    snprintf(ac->why, sizeof ac->why, "its standard error is %.0f %% of it", 100 * rel);
  } else {
    snprintf(ac->verdict, sizeof ac->verdict, "%s",
             ac->cond ? "separated from the road load by the logged motor torque"
                      : "separated from the other effects");
    snprintf(ac->why, sizeof ac->why, "standard error %.0f %% of it; its largest correlation "
             "with another selected effect %+.2f", 100 * rel, ac->rho);
  }
}

/* ------------------------------------------------------------ the guard */

/* What a selection round changes, as it was before the round took its
 * effects: the selected set, the base model, the candidates' figures (the
 * round's, at that base) and the effects linearized. */
typedef struct {
  int round, nsel, sel[GAP_EFFECT_COUNT];
  gap_aug base;
  gap_result res[GAP_EFFECT_COUNT];
  bool selected[GAP_EFFECT_COUNT];
  effset W;
} round_snap;

static void snap_take(const gap_ctx *g, int round, const bool *selected, const effset *W,
                      round_snap *z)
{
  z->round = round;
  z->nsel = g->nsel;
  memcpy(z->sel, g->sel, sizeof z->sel);
  z->base = g->base;
  memcpy(z->res, g->res, sizeof z->res);
  memcpy(z->selected, selected, sizeof z->selected);
  z->W = *W;
}

/* The battery energy error of the model aug over the samples with a
 * measured current, as gap reports it (`final`). */
static double final_energy_pct(gap_ctx *g, const gap_aug *aug)
{
  gap_summary s;
  gap_summary_of(g, aug, true, &s);
  return s.energy_pct;
}

/* Is the energy error after larger in magnitude than before?  By more
 * than the simulation's rounding, GAP_ENERGY_EPS points: an effect that
 * does not move the energy (capacity, the battery's resistance on a clean
 * log) changes it by under 1e-6 points, either way. */
static const double GAP_ENERGY_EPS = 1e-4;
static bool energy_grew(double before, double after)
{
  return isfinite(before) && isfinite(after) && fabs(after) > fabs(before) + GAP_ENERGY_EPS;
}

/* The prediction is what the model is for: the selection must not leave
 * its battery energy error larger in magnitude than the baseline's.  The
 * per-effect check (worse_energy) allows a point of held-out noise, so
 * several effects, or one just within it, can still add up to a worse
 * answer (a single winter trip, its heating withheld: capacity, then
 * aux_load from the power balance given the logged drive, while the
 * modelled drive side was too heavy: +4.3 -> -5.0 %).  Undoes the
 * selection rounds from the last one -- the selected set, the base and
 * the figures as they were before the round took its effects -- until
 * the error is no longer larger; returns whether any was undone.  Forced
 * effects stay (the user asked for them). */
static bool undo_rounds(gap_ctx *g, round_snap *snap, int nsnap, bool *selected, effset *W)
{
  double e0 = g->sum0.energy_pct, e1 = final_energy_pct(g, &g->base);
  bool any = false;
  while (nsnap > 0 && energy_grew(e0, e1)) {
    const round_snap *z = &snap[--nsnap];
    char names[128] = "";
    size_t len = 0;
    for (int k = z->nsel; k < g->nsel && len < sizeof names; k++)
      len += (size_t)snprintf(names + len, sizeof names - len, "%s%s", k > z->nsel ? ", " : "",
                              gap_effects[g->sel[k]].name);
    int undone[GAP_EFFECT_COUNT], nu = 0;
    for (int k = z->nsel; k < g->nsel; k++) undone[nu++] = g->sel[k];
    long nsim_fit[GAP_EFFECT_COUNT];
    for (int e = 0; e < GAP_EFFECT_COUNT; e++) nsim_fit[e] = g->res[e].nsim_fit;
    memcpy(g->res, z->res, sizeof g->res);
    for (int e = 0; e < GAP_EFFECT_COUNT; e++) g->res[e].nsim_fit = nsim_fit[e];
    for (int k = 0; k < nu; k++) {
      g->res[undone[k]].undone = z->round;
      g->res[undone[k]].undone_pct = e1;
    }
    g->nsel = z->nsel;
    memcpy(g->sel, z->sel, sizeof g->sel);
    g->base = z->base;
    memcpy(selected, z->selected, GAP_EFFECT_COUNT * sizeof *selected);
    *W = z->W;
    double e = final_energy_pct(g, &g->base);
    if (g->nundone < GAP_EFFECT_COUNT)
      snprintf(g->undone[g->nundone++], sizeof g->undone[0],
               "round %d (%s) undone: with it the battery energy error grew from %+.2f %% "
               "(baseline) to %+.2f %%; without it %+.2f %%", z->round, names, e0, e1, e);
    e1 = e;
    any = true;
  }
  if (any) {
    /* what depends on the base, as the refit leaves it */
    gap_cache_drive(g);
    for (size_t t = 0; t < g->ntr; t++) gap_base_outputs(g, &g->tr[t], &g->tr[t].cur);
    gap_measure_tau(g);
  }
  return any;
}

/* ------------------------------------------------------------ the stage */

void gap_which(gap_ctx *g)
{
  double anchor[GAP_EFFECT_COUNT][GAP_PMAX] = { { 0 } }, gain[GAP_EFFECT_COUNT] = { 0 };
  bool selected[GAP_EFFECT_COUNT] = { false };
  gap_aug neutral;
  gap_aug_neutral(&g->m->veh.v, &neutral);
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    effect_box b;
    gap_result *r = &g->res[e];
    r->applicable = effect_setup(g, e, &b) && g->enabled[e];
    r->effect = e;
    r->group = e;
    r->joint_with = -1;
    if (b.threshold) memcpy(anchor[e], b.probe[1], sizeof anchor[e]);
    if (!r->applicable && e != GAP_E_TIME_LAG) {
      /* listed with nulls, so the JSON always names every effect */
      for (int j = 0; j < GAP_PMAX; j++) r->par[j] = r->sd[j] = NAN_D;
      for (int j = 0; j < 2; j++)
        r->ho_rmse[j] = r->ho_volt[j] = r->ho_soc[j] = r->ho_energy[j] = NAN_D;
      r->dbic = r->energy_kwh = NAN_D;
    }
  }
  layout Y;
  memset(&Y, 0, sizeof Y);
  cvs cv;
  spec sp0, sp;
  cv_out o0, o;
  /* forced effects: selected first, jointly, whatever the BIC says */
  effset F;
  memset(&F, 0, sizeof F);
  bool any_forced = false;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++)
    if (g->forced[e] && g->res[e].applicable && e != GAP_E_TIME_LAG) F.in[e] = any_forced = true;
  /* the threshold effects' anchors, once: the probes and the fit on top
   * of the vehicle as it is */
  gap_progress_mark(g);
  gap_progress(g, "probing the threshold effects");
  anchors(g, selected, anchor, gain);
  effset W;
  memset(&W, 0, sizeof W);
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) W.in[e] = g->res[e].applicable && e != GAP_E_TIME_LAG;
  bool have = false;   /* Y is the layout at g->base, every column in it */
  round_snap snap[GAP_MAX_ROUNDS];
  int nsnap = 0;
  if (any_forced) {
    gap_progress(g, "fitting the forced effects");
    layout_run(g, &Y, &F, selected, anchor);
    cv_build(g, &Y, &cv);
    effset none;
    memset(&none, 0, sizeof none);
    make_spec(g, &Y, &none, &sp0);
    make_spec(g, &Y, &F, &sp);
    cv_eval(g, &cv, &sp0, &o0);
    cv_eval(g, &cv, &sp, &o);
    gap_aug start = g->base;
    aug_at(&Y, &sp, o.a_all, &start);
    for (int e = 0; e < GAP_EFFECT_COUNT; e++)
      if (F.in[e]) {
        record(g, e, 1, &Y, &cv, &sp, &o, &o0, sp.k);
        take(g, e);
        selected[e] = true;
      }
    cv_free(&cv);
    refit_selected(g, &start, &W, selected, anchor, &Y);
    have = true;
  }
  for (int round = 1; round <= GAP_MAX_ROUNDS; round++) {
    long n0 = g->nsim;
    if (!have) {
      gap_progress(g, "round %d: linearizing at the selected effects", round);
      layout_run(g, &Y, &W, selected, anchor);
      have = true;
    }
    cv_build(g, &Y, &cv);
    if (round == 1) collinearity(g, &Y, &cv.all);
    effset S0 = selected_plus(g, -1);
    make_spec(g, &Y, &S0, &sp0);
    cv_eval(g, &cv, &sp0, &o0);
    int best = -1, ncand = 0;
    bool cand[GAP_EFFECT_COUNT];
    for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
      gap_result *r = &g->res[e];
      cand[e] = W.in[e] && !r->selected;
      for (int s = 0; s < g->nsel && cand[e]; s++) cand[e] = !same_group(g, e, g->sel[s]);
      ncand += cand[e];
    }
    for (int e = 0, k = 0; e < GAP_EFFECT_COUNT; e++) {
      gap_result *r = &g->res[e];
      if (!cand[e]) continue;
      gap_progress(g, "round %d: cross-validating %s (%d of %d)", round, gap_effects[e].name,
                   ++k, ncand);
      effset Se = selected_plus(g, e);
      make_spec(g, &Y, &Se, &sp);
      cv_eval(g, &cv, &sp, &o);
      record(g, e, round, &Y, &cv, &sp, &o, &o0, np_of(e));
      r->nsim_fit += (g->nsim - n0) / (ncand ? ncand : 1);
      effect_box b;
      effect_setup(g, e, &b);
      if (b.threshold && r->screened && !(gain[e] > 0))
        for (int j = 0; j < GAP_PMAX; j++) { r->par[j] = neutral.p[e][j]; r->sd[j] = NAN_D; }
      /* the prediction is what the model is for: an effect that makes its
       * held-out energy worse is held back, whatever the fit says */
      r->held_back = r->dbic < -g->bic_min && worse_energy(r->ho_energy[0], r->ho_energy[1]);
      if (r->dbic < -g->bic_min && !r->held_back && (best < 0 || r->dbic < g->res[best].dbic))
        best = e;
    }
    if (best < 0) {
      cv_free(&cv);
      break;
    }
    /* members of a collinear group whose BICs are within 2 ("not worth
     * more than a bare mention") cannot be told apart: the group is taken
     * by its simplest member (fewest parameters, then the order of the
     * effect list), not by whichever the deal put first (on single winter
     * trips aux_load and aux_temperature come within 1 of each other) */
    int simplest = best;
    for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
      const gap_result *r = &g->res[e];
      if (e == best || !cand[e] || !same_group(g, e, best) || r->held_back ||
          !(r->dbic < -g->bic_min) || !(r->dbic < g->res[best].dbic + 2))
        continue;
      if (np_of(e) < np_of(simplest) || (np_of(e) == np_of(simplest) && e < simplest)) simplest = e;
    }
    best = simplest;
    snap_take(g, round, selected, &W, &snap[nsnap++]);
    /* after the first round, only the effects that helped on held-out
     * data at all are candidates (and linearized) */
    if (round == 1)
      for (int e = 0; e < GAP_EFFECT_COUNT; e++)
        if (W.in[e] && !g->res[e].selected && !(g->res[e].dbic < 0) && !g->forced[e])
          W.in[e] = false;
    /* the best, and what the held-out data cannot tell from it */
    effset Sb = selected_plus(g, best);
    make_spec(g, &Y, &Sb, &sp);
    cv_eval(g, &cv, &sp, &o);
    take(g, best);
    spec spj;
    cv_out oj;
    if (ties(g, best, round, &Y, &cv, &o0, &spj, &oj)) {
      sp = spj;
      o = oj;
    }
    gap_aug start = g->base;
    aug_at(&Y, &sp, o.a_all, &start);
    for (int k = 0; k < g->nsel; k++) selected[g->sel[k]] = true;
    cv_free(&cv);
    refit_selected(g, &start, &W, selected, anchor, &Y);
  }
  if (undo_rounds(g, snap, nsnap, selected, &W)) {
    gap_progress(g, "linearizing at the selection left");
    layout_run(g, &Y, &W, selected, anchor);
  }
  /* the figures that need the final model: each trip held out, the
   * energy of each effect, the accessory statement */
  /* Y is linearized at the final base (the last round's, or the last
   * refit's) */
  effset S = selected_plus(g, -1);
  cv_build(g, &Y, &cv);
  make_spec(g, &Y, &S, &sp);
  double a_all[GAP_LIN_MAXCOL];
  fold_fit(g, &cv.all, &sp, sp.a0, a_all);
  gap_progress(g, "the held-out figures of each trip");
  if (g->ntrain > 0 || strcmp(g->fold_mode, "trips") == 0) heldout_trips(g, &Y, &cv, &sp, a_all);
  gap_progress(g, "the energy of each effect");
  double e_fin = gap_total_energy(g, &g->base);
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    gap_result *r = &g->res[e];
    if (!r->fitted || e == GAP_E_TIME_LAG) continue;
    gap_aug a = g->base;
    bool finite = true;
    for (int j = 0; j < np_of(e); j++) finite &= isfinite(r->par[j]);
    if (r->selected) memcpy(a.p[e], neutral.p[e], sizeof a.p[e]);
    else if (finite) memcpy(a.p[e], r->par, sizeof a.p[e]);
    else {
      r->energy_kwh = 0;
      continue;
    }
    double e1 = gap_total_energy(g, &a);
    r->energy_kwh = (r->selected ? e_fin - e1 : e1 - e_fin) / EV_J_PER_KWH;
  }
  accessory(g, &Y, &cv, &sp);
  cv_free(&cv);
  layout_free(&Y);
  for (int k = 0; k < g->nsel; k++) g->res[g->sel[k]].sel_pos = k;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) g->rank[e] = e;
  gap_sort(g->rank, GAP_EFFECT_COUNT, cmp_rank, g);
}
