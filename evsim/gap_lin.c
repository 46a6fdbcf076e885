/* gap_lin.c: the model linearized in the effects' parameters.
 *
 * Fitting each effect by simulating all the trips again for every trial
 * value was gap's whole cost (15,658 battery passes for 19 winter trips):
 * the battery stage is strictly sequential and dear.  But an effect is a
 * small change inside the model, and a simulation is close to linear in
 * it: y(theta + d) ~ y(theta) + J d.  So a linearization simulates one
 * model per column (a parameter moved by a step h, or an effect switched
 * on at an anchor value: the offset of a threshold effect, whose
 * sensitivity at neutral is nil) and keeps, of each cross-validation unit,
 * only the sufficient statistics of every piece of the score: the count
 * and the Gram matrix of [residual, columns].  Any model in their span is
 * then scored without a simulation, SSE_k(a) = c' G_k c with c = (1, -a),
 * and every fit on every fold's training units, every held-out score and
 * every Hessian is a small dense problem.  gap_which.c re-linearizes at
 * each model it selects (Gauss-Newton with true simulations), so the
 * linear model is only used near where it was taken.
 *
 * The columns' simulations stream through a trip side by side in chunks
 * (slices of the kernel's arrays, each column's SOC carried from one chunk
 * to the next), so memory does not grow with the trip.
 *
 * A fit minimises the score's NLL, sum_k m_k/2 log(SSE_k / n_k + f_k^2),
 * by iteratively reweighted least squares: with the weights m_k / (SSE_k
 * + n_k f_k^2) of the current point held, the NLL's concave log is
 * majorised by a weighted sum of squares, whose minimum (a linear solve)
 * lowers the NLL; bounds are kept by fixing a coefficient at the bound it
 * crosses and solving for the others.
 */
#include "gap.h"

#include <stdlib.h>
#include <string.h>

#include "ev_eq.h"

enum { CHUNK = 2048 };

/* ------------------------------------------------------------ columns */

void gap_lin_begin(gap_lin *L, const gap_aug *base)
{
  memset(L, 0, sizeof *L);
  L->ncol = 1;
  L->col[0].kind = GAP_COL_RES;
  L->col[0].effect = L->col[0].param = -1;
  L->col[0].h = 1;
  L->col[0].aug = *base;
}

int gap_lin_add_j(gap_lin *L, int effect, int param, double h, int ref)
{
  if (L->ncol >= GAP_LIN_MAXCOL || ref < 0 || ref >= L->ncol || !(h != 0)) return -1;
  gap_col *c = &L->col[L->ncol];
  c->kind = GAP_COL_J;
  c->effect = effect;
  c->param = param;
  c->ref = ref;
  c->h = h;
  c->aug = L->col[ref].aug;
  c->aug.p[effect][param] += h;
  return L->ncol++;
}

int gap_lin_add_offset(gap_lin *L, int effect, const double *value)
{
  if (L->ncol >= GAP_LIN_MAXCOL) return -1;
  gap_col *c = &L->col[L->ncol];
  c->kind = GAP_COL_OFF;
  c->effect = effect;
  c->param = -1;
  c->ref = 0;
  c->h = 1;
  c->aug = L->col[0].aug;
  for (int j = 0; j < gap_effects[effect].nparam; j++) c->aug.p[effect][j] = value[j];
  return L->ncol++;
}

void gap_lin_free(gap_lin *L)
{
  free(L->G);
  free(L->n);
  free(L->e);
  L->G = L->n = L->e = NULL;
}

/* ------------------------------------------------------------ simulation */

/* Samples i0 .. i0 + n - 1 of k as a trip of their own, starting at soc0:
 * every per-sample array offset (ev_trip_window).  The assertion catches a
 * field added to ev_trip that the window may not know. */
static ev_trip slice(const ev_trip *k, size_t i0, size_t n, double soc0)
{
  _Static_assert(sizeof(ev_trip) == sizeof(size_t) + 18 * sizeof(double *) + sizeof(double),
                 "ev_trip has a new field: slice it in ev_trip_window too");
  ev_trip s;
  ev_trip_window(k, i0, n, &s);
  s.soc0 = soc0;
  return s;
}

/* One column's chunk of outputs and the state it carries. */
typedef struct {
  double *pm, *tq, *pb, *i, *v, *soc, *vr;
  bool drive, same_battery;   /* same_battery: the battery run of its reference */
  double soc_next;        /* SOC after the chunk */
  double s_first, s_last; /* simulated SOC at the block's first and last measured sample */
  double es, cap_ah;
} colbuf;

static inline void rank1(double *G, const double *z, int nc)
{
  for (int a = 0; a < nc; a++) {
    double za = z[a];
    for (int b = a; b < nc; b++) *G++ += za * z[b];
  }
}

/* The vector of one piece at sample j: residual, then each column's
 * change per unit step. */
static inline void column_vec(const gap_lin *L, double meas, const double *const *y, size_t j,
                              double *z)
{
  z[0] = meas - y[0][j];
  for (int c = 1; c < L->ncol; c++)
    z[c] = (y[c][j] - y[L->col[c].ref][j]) / L->col[c].h;
}

/* A block's SOC increment (measured dm) into unit u's SOC piece: the
 * measured minus the simulated change between the block's first and last
 * measured sample, and each column's change of the simulated one. */
static void soc_block(gap_lin *L, const colbuf *cb, size_t u, double dm, double *z)
{
  z[0] = dm - (cb[0].s_last - cb[0].s_first);
  for (int c = 1; c < L->ncol; c++) {
    int r = L->col[c].ref;
    z[c] = ((cb[c].s_last - cb[c].s_first) - (cb[r].s_last - cb[r].s_first)) / L->col[c].h;
  }
  rank1(L->G + (u * GAP_NPIECE + GAP_K_SOC) * L->nt, z, L->ncol);
  L->n[u * GAP_NPIECE + GAP_K_SOC]++;
}

static void run_trip(gap_ctx *g, gap_lin *L, gap_trip *tr, colbuf *cb, double *scratch)
{
  const int nc = L->ncol;
  const size_t nt = L->nt, ne = 1 + 2 * (size_t)nc;
  const double eta_b = g->m->veh.v.charge_efficiency;
  double z[GAP_LIN_MAXCOL];
  const double *yi[GAP_LIN_MAXCOL], *yp[GAP_LIN_MAXCOL], *yv[GAP_LIN_MAXCOL],
      *yt[GAP_LIN_MAXCOL], *ys[GAP_LIN_MAXCOL];
  double *pw = scratch;   /* nc x CHUNK simulated powers V I */
  double *pp = scratch + (size_t)nc * CHUNK;   /* and predicted ones */
  const double *yq[GAP_LIN_MAXCOL];
  for (int c = 0; c < nc; c++) {
    cb[c].soc_next = tr->s.k.soc0;
    cb[c].drive = gap_drive_differs(g, &L->col[c].aug);
    int e = L->col[c].effect;
    cb[c].same_battery = c > 0 && e >= 0 && gap_effects[e].stage == GAP_STAGE_DRIVE &&
                         e != GAP_E_MOTOR_EFF;
    cb[c].es = L->col[c].aug.p[GAP_E_MOTOR_EFF][0];
    ev_ext x;
    gap_aug_ext(&g->m->veh.v, &L->col[c].aug, &x);
    cb[c].cap_ah = x.capacity_ah;
  }
  /* the SOC's block: first and last measured sample (measured values) */
  double m_first = NAN_D, m_last = NAN_D;
  bool have = false;
  size_t blk_unit = 0;
  for (size_t i0 = 0; i0 < tr->n; i0 += CHUNK) {
    size_t len = tr->n - i0 < CHUNK ? tr->n - i0 : CHUNK;
    for (int c = 0; c < nc; c++) {
      colbuf *b = &cb[c];
      ev_trip k = slice(&tr->s.k, i0, len, b->soc_next);
      const double *pm = tr->pm + i0;
      const double *tq = tr->tq ? tr->tq + i0 : NULL;
      if (b->drive) {
        gap_drive(g->m, &L->col[c].aug, &k, b->pm, tr->tq ? b->tq : NULL);
        pm = b->pm;
        tq = b->tq;
      }
      yt[c] = tq;
      double *p = pw + (size_t)c * CHUNK, *q = pp + (size_t)c * CHUNK;
      if (tr->cond && b->same_battery) {
        /* given the logged drive, a road-load change moves only the torque
         * and the prediction: the battery run is its reference's */
        const colbuf *r = &cb[L->col[c].ref];
        b->soc_next = r->soc_next;
        yi[c] = yi[L->col[c].ref];
        yv[c] = yv[L->col[c].ref];
        ys[c] = ys[L->col[c].ref];
        yp[c] = yp[L->col[c].ref];
        memcpy(b->pb, r->pb, len * sizeof *b->pb);
      } else {
        if (tr->cond) {
          gap_logged_drive(tr, b->es, b->pb, i0, len);
          pm = b->pb;
        }
        gap_simout o = { b->i, b->v, b->soc, b->vr, 0, 0, NULL };
        gap_battery(g->m, &L->col[c].aug, &k, pm, &o);
        b->soc_next = ev_eq12(b->soc[len - 1], b->i[len - 1], k.dt[len - 1], b->cap_ah, eta_b);
        yi[c] = b->i;
        yv[c] = b->vr;
        ys[c] = b->soc;
        for (size_t j = 0; j < len; j++) p[j] = b->v[j] * b->i[j];
        yp[c] = p;
      }
      /* the prediction's terminal power: the battery delivers what is asked
       * (the modelled drive and the accessories), where the scored run
       * was given the logged drive instead */
      if (tr->cond) {
        const double *pmod = b->drive ? b->pm : tr->pm + i0;
        const double *pc = yp[c];
        for (size_t j = 0; j < len; j++) q[j] = pc[j] - b->pb[j] + pmod[j];
        yq[c] = q;
      } else {
        yq[c] = p;
      }
    }
    for (size_t j = 0; j < len; j++) {
      size_t i = i0 + j;
      if (i > 0 && tr->blk[i] != tr->blk[i - 1]) {
        if (have && m_last == m_last) soc_block(L, cb, blk_unit, m_last - m_first, z);
        have = false;
        m_last = NAN_D;
      }
      size_t u = gap_unit_of(tr, i);
      double *Gu = L->G + u * GAP_NPIECE * nt, *nu = L->n + u * GAP_NPIECE;
      double *eu = L->e + u * ne, dt = tr->s.k.dt[i];
      int rg = tr->regime[i];
      if (tr->im[i] == tr->im[i]) {
        double vm = tr->vm && tr->vm[i] == tr->vm[i] ? tr->vm[i] : NAN_D;
        int k = tr->cond ? GAP_K_CURALL : GAP_K_CUR + rg;
        column_vec(L, tr->im[i], yi, j, z);
        rank1(Gu + (size_t)k * nt, z, nc);
        nu[k]++;
        if (tr->cond && vm == vm) {
          column_vec(L, vm * tr->im[i], yp, j, z);
          rank1(Gu + (size_t)GAP_K_POW * nt, z, nc);
          nu[GAP_K_POW]++;
        }
        eu[0] += (vm == vm ? vm : yv[0][j]) * tr->im[i] * dt;
        eu[1] += yp[0][j] * dt;
        eu[1 + nc] += yq[0][j] * dt;
        for (int c = 1; c < nc; c++) {
          int r = L->col[c].ref;
          eu[1 + c] += (yp[c][j] - yp[r][j]) / L->col[c].h * dt;
          eu[1 + nc + c] += (yq[c][j] - yq[r][j]) / L->col[c].h * dt;
        }
      }
      if (g->use[GAP_CV] && tr->vm && tr->vm[i] == tr->vm[i]) {
        column_vec(L, tr->vm[i], yv, j, z);
        rank1(Gu + (size_t)GAP_K_VOLT * nt, z, nc);
        nu[GAP_K_VOLT]++;
      }
      if (g->use[GAP_CT] && tr->tm && rg != 0 && tr->tm[i] == tr->tm[i]) {
        int k = GAP_K_TQ + rg - 1;
        column_vec(L, tr->tm[i], yt, j, z);
        rank1(Gu + (size_t)k * nt, z, nc);
        nu[k]++;
      }
      if (tr->sm && tr->sm[i] == tr->sm[i]) {
        column_vec(L, tr->sm[i], ys, j, z);
        rank1(Gu + (size_t)GAP_K_SOCTR * nt, z, nc);
        nu[GAP_K_SOCTR]++;
        if (!have) {
          have = true;
          m_first = tr->sm[i];
          for (int c = 0; c < nc; c++) cb[c].s_first = ys[c][j];
          blk_unit = u;
        } else {
          m_last = tr->sm[i];
          for (int c = 0; c < nc; c++) cb[c].s_last = ys[c][j];
        }
      }
    }
  }
  if (have && m_last == m_last) soc_block(L, cb, blk_unit, m_last - m_first, z);
}

void gap_lin_run(gap_ctx *g, gap_lin *L)
{
  const int nc = L->ncol;
  free(L->G);
  free(L->n);
  free(L->e);
  L->nunit = g->nunit;
  L->nt = (size_t)nc * (size_t)(nc + 1) / 2;
  L->G = xcalloc(L->nunit * GAP_NPIECE * L->nt, sizeof *L->G);
  L->n = xcalloc(L->nunit * GAP_NPIECE, sizeof *L->n);
  L->e = xcalloc(L->nunit * (1 + 2 * (size_t)nc), sizeof *L->e);
  colbuf cb[GAP_LIN_MAXCOL];
  double *buf = xmalloc_d(((size_t)nc * 7 + 2 * (size_t)nc) * CHUNK);
  for (int c = 0; c < nc; c++) {
    double *p = buf + (size_t)c * 7 * CHUNK;
    cb[c] = (colbuf){ p, p + CHUNK, p + 2 * CHUNK, p + 3 * CHUNK, p + 4 * CHUNK, p + 5 * CHUNK,
                      p + 6 * CHUNK, false, false, 0, 0, 0, 1, 0 };
  }
  for (size_t t = 0; t < g->ntr; t++) {
    run_trip(g, L, &g->tr[t], cb, buf + (size_t)nc * 7 * CHUNK);
    g->nsim += nc;
    g->nsim_samples += (double)nc * (double)g->tr[t].n;
  }
  free(buf);
}

/* ------------------------------------------------------------ statistics */

void gap_stats_init(gap_stats *S, int ncol)
{
  memset(S, 0, sizeof *S);
  S->ncol = ncol;
  S->G = xcalloc((size_t)GAP_NPIECE * (size_t)ncol * (size_t)ncol, sizeof *S->G);
  S->e = xcalloc((size_t)ncol, sizeof *S->e);
  S->ep = xcalloc((size_t)ncol, sizeof *S->ep);
}

void gap_stats_free(gap_stats *S)
{
  free(S->G);
  free(S->e);
  free(S->ep);
  S->G = S->e = S->ep = NULL;
}

void gap_lin_sum(const gap_lin *L, const unsigned char *mask, unsigned char want, gap_stats *S)
{
  const int nc = L->ncol;
  const size_t nt = L->nt, ne = 1 + 2 * (size_t)nc;
  double *T = xcalloc((size_t)GAP_NPIECE * nt, sizeof *T);
  memset(S->n, 0, sizeof S->n);
  memset(S->e, 0, (size_t)nc * sizeof *S->e);
  memset(S->ep, 0, (size_t)nc * sizeof *S->ep);
  S->e_meas = 0;
  for (size_t u = 0; u < L->nunit; u++) {
    if (mask && mask[u] != want) continue;
    const double *Gu = L->G + u * GAP_NPIECE * nt;
    for (size_t q = 0; q < GAP_NPIECE * nt; q++) T[q] += Gu[q];
    for (int k = 0; k < GAP_NPIECE; k++) S->n[k] += L->n[u * GAP_NPIECE + (size_t)k];
    S->e_meas += L->e[u * ne];
    for (int c = 0; c < nc; c++) {
      S->e[c] += L->e[u * ne + 1 + (size_t)c];
      S->ep[c] += L->e[u * ne + 1 + (size_t)nc + (size_t)c];
    }
  }
  for (int k = 0; k < GAP_NPIECE; k++) {
    const double *t = T + (size_t)k * nt;
    double *G = S->G + (size_t)k * (size_t)nc * (size_t)nc;
    for (int a = 0; a < nc; a++)
      for (int b = a; b < nc; b++) G[a * nc + b] = G[b * nc + a] = *t++;
  }
  free(T);
}

void gap_stats_sub(gap_stats *S, const gap_stats *a, const gap_stats *b)
{
  const size_t nc = (size_t)a->ncol;
  for (size_t q = 0; q < GAP_NPIECE * nc * nc; q++) S->G[q] = a->G[q] - b->G[q];
  for (int k = 0; k < GAP_NPIECE; k++) S->n[k] = a->n[k] - b->n[k];
  for (size_t c = 0; c < nc; c++) {
    S->e[c] = a->e[c] - b->e[c];
    S->ep[c] = a->ep[c] - b->ep[c];
  }
  S->e_meas = a->e_meas - b->e_meas;
}

/* (G c) of piece k, c = (1, -a) */
static void gram_times(const gap_stats *S, int k, const double *a, double *gc)
{
  const int nc = S->ncol;
  const double *G = S->G + (size_t)k * (size_t)nc * (size_t)nc;
  for (int r = 0; r < nc; r++) {
    double s = G[r * nc];
    for (int c = 1; c < nc; c++) s -= G[r * nc + c] * a[c];
    gc[r] = s;
  }
}

double gap_lin_sse(const gap_stats *S, int k, const double *a)
{
  double gc[GAP_LIN_MAXCOL];
  gram_times(S, k, a, gc);
  double s = gc[0];
  for (int c = 1; c < S->ncol; c++) s -= a[c] * gc[c];
  return s > 0 ? s : 0;
}

static bool piece_used(const gap_ctx *g, const gap_stats *S, int k)
{
  return k < GAP_NSCORED && S->n[k] > 0 && g->use[gap_piece_chan(k)];
}

double gap_lin_nll(const gap_ctx *g, const gap_stats *S, const double *a)
{
  double nll = 0;
  for (int k = 0; k < GAP_NSCORED; k++) {
    if (!piece_used(g, S, k)) continue;
    int c = gap_piece_chan(k);
    double f = gap_chan_floor(c), m = S->n[k] / g->tau[c];
    nll += 0.5 * m * log(gap_lin_sse(S, k, a) / S->n[k] + f * f);
  }
  return nll;
}

double gap_lin_m(const gap_ctx *g, const gap_stats *S)
{
  double m = 0;
  for (int k = 0; k < GAP_NSCORED; k++)
    if (piece_used(g, S, k)) m += S->n[k] / g->tau[gap_piece_chan(k)];
  return m;
}

/* Solves the symmetric positive definite n x n system A x = b in place by
 * Cholesky; false when A is not positive definite. */
static bool chol_solve(int n, double *A, double *b)
{
  for (int j = 0; j < n; j++) {
    double d = A[j * n + j];
    for (int k = 0; k < j; k++) d -= A[j * n + k] * A[j * n + k];
    if (!(d > 0)) return false;
    d = sqrt(d);
    A[j * n + j] = d;
    for (int i = j + 1; i < n; i++) {
      double s = A[i * n + j];
      for (int k = 0; k < j; k++) s -= A[i * n + k] * A[j * n + k];
      A[i * n + j] = s / d;
    }
  }
  for (int i = 0; i < n; i++) {
    double s = b[i];
    for (int k = 0; k < i; k++) s -= A[i * n + k] * b[k];
    b[i] = s / A[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int k = i + 1; k < n; k++) s -= A[k * n + i] * b[k];
    b[i] = s / A[i * n + i];
  }
  return true;
}

/* One reweighted least-squares step: the minimum of the majorising sum of
 * squares over the free coefficients, bounds held by fixing the ones that
 * cross them. */
static void irls_step(const gap_ctx *g, const gap_stats *S, const int *free, int nfree,
                      const double *lo, const double *hi, double *a)
{
  const int nc = S->ncol;
  double w[GAP_NPIECE] = { 0 };
  for (int k = 0; k < GAP_NSCORED; k++) {
    if (!piece_used(g, S, k)) continue;
    int c = gap_piece_chan(k);
    double f = gap_chan_floor(c), m = S->n[k] / g->tau[c];
    w[k] = m / (gap_lin_sse(S, k, a) + S->n[k] * f * f);
  }
  bool fixed[GAP_LIN_MAXCOL] = { false };
  double A[GAP_LIN_MAXCOL * GAP_LIN_MAXCOL], b[GAP_LIN_MAXCOL], x[GAP_LIN_MAXCOL];
  int idx[GAP_LIN_MAXCOL];
  for (int pass = 0; pass <= nfree; pass++) {
    int m = 0;
    for (int q = 0; q < nfree; q++) {
      if (fixed[q]) continue;
      double d = 0;
      for (int k = 0; k < GAP_NSCORED; k++)
        if (w[k] > 0) d += w[k] * S->G[((size_t)k * (size_t)nc + (size_t)free[q]) * (size_t)nc + (size_t)free[q]];
      if (d > 0) idx[m++] = q;   /* a column that moves nothing stays where it is */
    }
    if (m == 0) return;
    for (int r = 0; r < m; r++) {
      int fr = free[idx[r]];
      double br = 0;
      for (int c = 0; c < m; c++) A[r * m + c] = 0;
      for (int k = 0; k < GAP_NSCORED; k++) {
        if (!(w[k] > 0)) continue;
        const double *G = S->G + (size_t)k * (size_t)nc * (size_t)nc;
        /* the rhs: G[fr][0] less the columns not solved for */
        double s = G[fr * nc];
        for (int c = 1; c < nc; c++) {
          bool solved = false;
          for (int q = 0; q < m; q++) solved |= free[idx[q]] == c;
          if (!solved) s -= G[fr * nc + c] * a[c];
        }
        br += w[k] * s;
        for (int c = 0; c < m; c++) A[r * m + c] += w[k] * G[fr * nc + free[idx[c]]];
      }
      b[r] = br;
    }
    /* a tiny ridge relative to the diagonal keeps a nearly collinear pair
     * solvable; it moves the answer by a part in 10^10 */
    for (int r = 0; r < m; r++) A[r * m + r] *= 1 + 1e-10;
    memcpy(x, b, (size_t)m * sizeof *x);
    if (!chol_solve(m, A, x)) return;
    bool crossed = false;
    for (int r = 0; r < m; r++) {
      int q = idx[r];
      if (x[r] < lo[q] || x[r] > hi[q]) {
        a[free[q]] = x[r] < lo[q] ? lo[q] : hi[q];
        fixed[q] = true;
        crossed = true;
      }
    }
    if (!crossed) {
      for (int r = 0; r < m; r++) a[free[idx[r]]] = x[r];
      return;
    }
  }
}

double gap_lin_fit(const gap_ctx *g, const gap_stats *S, const int *free, int nfree,
                   const double *lo, const double *hi, double *a)
{
  double f = gap_lin_nll(g, S, a), best[GAP_LIN_MAXCOL];
  memcpy(best, a, (size_t)S->ncol * sizeof *a);
  for (int it = 0; it < 100 && nfree > 0; it++) {
    irls_step(g, S, free, nfree, lo, hi, a);
    double f1 = gap_lin_nll(g, S, a);
    if (!(f1 <= f)) {   /* a bound made the step worse: keep the last point */
      memcpy(a, best, (size_t)S->ncol * sizeof *a);
      break;
    }
    memcpy(best, a, (size_t)S->ncol * sizeof *a);
    bool done = f - f1 < 1e-10 * (1 + fabs(f));
    f = f1;
    if (done) break;
  }
  return f;
}

void gap_lin_hessian(const gap_ctx *g, const gap_stats *S, const int *free, int nfree,
                     const double *a, double *H)
{
  const int nc = S->ncol;
  double gc[GAP_LIN_MAXCOL];
  for (int q = 0; q < nfree * nfree; q++) H[q] = 0;
  for (int k = 0; k < GAP_NSCORED; k++) {
    if (!piece_used(g, S, k)) continue;
    int c = gap_piece_chan(k);
    double f = gap_chan_floor(c), m = S->n[k] / g->tau[c];
    double D = gap_lin_sse(S, k, a) + S->n[k] * f * f;
    const double *G = S->G + (size_t)k * (size_t)nc * (size_t)nc;
    gram_times(S, k, a, gc);
    for (int r = 0; r < nfree; r++)
      for (int s = 0; s < nfree; s++)
        H[r * nfree + s] += m / D * (G[free[r] * nc + free[s]] - 2 * gc[free[r]] * gc[free[s]] / D);
  }
}
