/* gap_where.c: where the simulation departs from the log.
 *
 * The squared current residual (measured - simulated) and the signed
 * energy error are split by regime (standstill, traction, braking with
 * regeneration, braking below 15 km/h, coasting, from the baseline's
 * tractive force and speed) and by bins of speed, acceleration, grade,
 * SOC and ambient temperature, each share with a 95 % moving-block
 * bootstrap interval; the worst contiguous segments are the change points
 * of the residual, ranked by the squared error their mean explains.
 */
#include "gap.h"

#include <stdlib.h>
#include <string.h>

enum { GAP_BOOT = 400 };

const char *const gap_regime_names[GAP_NREGIME] = {
  "standstill", "traction", "braking_regen", "braking_low_speed", "coasting"
};

/* Regime of each sample under the baseline model (its F_te and speed). */
void gap_classify(gap_ctx *g)
{
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    for (size_t i = 0; i < tr->n; i++) {
      double v = tr->s.k.v[i];
      ev_wheel_out w;
      ev_wheel_gear(&g->m->veh.v, v, tr->s.k.a[i], tr->t.grade[i], &w);
      double pw = w.f_te_n * v;
      int r;
      if (v * EV_KMH_PER_MS < 1) r = 0;
      else if (pw > 1000) r = 1;
      else if (pw < -1000) r = v * EV_KMH_PER_MS >= 15 ? 2 : 3;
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
  case 0: return tr->s.k.v[i] * EV_KMH_PER_MS;
  case 1: return tr->s.k.a[i];
  case 2: return tr->t.grade[i];
  case 3: return 100 * (tr->sm && tr->sm[i] == tr->sm[i] ? tr->sm[i] : tr->base.soc[i]);
  default: return tr->s.amb ? tr->s.amb[i] : NAN_D;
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
void gap_where(gap_ctx *g)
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
    snprintf(g->cells[c].name, sizeof g->cells[c].name, "%s", gap_regime_names[c]);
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
    double t0 = -INF_D;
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
      double dt = tr->s.k.dt[i];
      double vm = tr->vm && tr->vm[i] == tr->vm[i] ? tr->vm[i] : tr->base.v[i];
      double de = (vm * tr->im[i] - tr->base.v[i] * tr->base.i[i]) * dt / EV_J_PER_KWH;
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
    cl->bias = cl->n ? cl->sum / (double)cl->n : NAN_D;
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
    g->cells[c].lo = nsub ? lo[c] : NAN_D;
    g->cells[c].hi = nsub ? hi[c] : NAN_D;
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
void gap_worst_segments(gap_ctx *g)
{
  size_t cap = 0, nseg = 0;
  gap_seg *all = NULL;
  for (size_t t = 0; t < g->ntr; t++) {
    gap_trip *tr = &g->tr[t];
    size_t n = tr->n;
    if (n < 4) continue;
    double *r = xmalloc_d(n);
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
    double *d = xmalloc_d(n - 1);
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
      for (size_t i = a; i < b; i++) { sum += r[i]; dur += tr->s.k.dt[i]; }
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
  if (g->nseg) memcpy(g->seg, all, g->nseg * sizeof *all); /* all is NULL without one */
  free(all);
}

