/* gap_stats.c: the numerical tools of `evsim gap`, free of any EV knowledge.
 *
 * Everything here works on plain arrays so it can be unit-tested on data
 * with known answers (tests/gap_stats.sh):
 *  - a small deterministic RNG (splitmix64) so bootstrap CIs and synthetic
 *    noise are repeatable bit for bit;
 *  - 1-D minimisation (Brent's parabolic + golden section) and a bounded
 *    Nelder-Mead for the 2-parameter effects, and a central-difference
 *    Hessian for the parameter uncertainty;
 *  - the time lag between two channels by cross-correlation with
 *    parabolic sub-sample refinement of the peak;
 *  - the effective sample size of an autocorrelated residual (batch means),
 *    which keeps the information criterion honest on real logs whose
 *    residuals persist for seconds;
 *  - a moving-block bootstrap of "share of squared error" per cell;
 *  - binary segmentation of a residual into pieces of constant mean (the
 *    change points of its cumulative sum).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gap.h"

/* ------------------------------------------------------------ rng */

uint64_t gap_rng_next(gap_rng *r)
{
  uint64_t z = (r->s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double gap_rng_uniform(gap_rng *r)
{
  return (double)(gap_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

/* Box-Muller; one of the pair is thrown away, which keeps no hidden state. */
double gap_rng_normal(gap_rng *r)
{
  double u = gap_rng_uniform(r), v = gap_rng_uniform(r);
  if (u < 1e-300) u = 1e-300;
  return sqrt(-2.0 * log(u)) * cos(2 * EV_PI * v);
}

/* ------------------------------------------------------------ quantile */

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double gap_quantile(double *x, size_t n, double p)
{
  if (n == 0) return NAN_D;
  qsort(x, n, sizeof *x, cmp_double);
  double pos = p * (double)(n - 1);
  size_t i = (size_t)pos;
  if (i + 1 >= n) return x[n - 1];
  double f = pos - (double)i;
  return x[i] + f * (x[i + 1] - x[i]);
}

/* ------------------------------------------------------------ 1-D minimum */

/* Brent's method (parabolic interpolation with golden-section fallback)
 * on [lo, hi].  Stops when the bracket is below xtol or after maxev
 * evaluations.  Returns the best x seen (not the last one tried). */
double gap_brent_min(gap_fn1 f, void *ctx, double lo, double hi, double xtol,
                     int maxev, double *fmin, int *nev)
{
  const double cg = 0.3819660112501051;
  double a = lo, b = hi;
  double x = a + cg * (b - a), w = x, v = x;
  double fx = f(ctx, x), fw = fx, fv = fx;
  double d = 0, e = 0;
  int n = 1;
  while (n < maxev) {
    double m = 0.5 * (a + b);
    double tol1 = xtol * 0.5 + 1e-12 * fabs(x), tol2 = 2 * tol1;
    if (fabs(x - m) <= tol2 - 0.5 * (b - a)) break;
    int golden = 1;
    if (fabs(e) > tol1) {
      double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = fabs(q);
      double etemp = e;
      e = d;
      if (!(fabs(p) >= fabs(0.5 * q * etemp) || p <= q * (a - x) || p >= q * (b - x))) {
        d = p / q;
        double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = x < m ? tol1 : -tol1;
        golden = 0;
      }
    }
    if (golden) {
      e = x >= m ? a - x : b - x;
      d = cg * e;
    }
    double u = fabs(d) >= tol1 ? x + d : x + (d > 0 ? tol1 : -tol1);
    double fu = f(ctx, u);
    n++;
    if (fu <= fx) {
      if (u >= x) a = x; else b = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
    } else {
      if (u < x) a = u; else b = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  if (fmin) *fmin = fx;
  if (nev) *nev = n;
  return x;
}

/* ------------------------------------------------------------ Nelder-Mead */

static void clamp_box(int n, double *x, const double *lo, const double *hi)
{
  for (int i = 0; i < n; i++) {
    if (x[i] < lo[i]) x[i] = lo[i];
    if (x[i] > hi[i]) x[i] = hi[i];
  }
}

static int nm_once(gap_fnn f, void *ctx, int n, double *x, const double *step,
                   const double *lo, const double *hi, double ftol, int maxev,
                   double *fmin);

/* Bounded Nelder-Mead (points are clamped into the box), n <= GAP_NM_MAX.
 * x holds the start on entry and the best point on return.  Stops when the
 * simplex's spread of values is below ftol or after maxev evaluations.
 * Clamping can flatten the simplex against a bound, where it stalls, so
 * the search restarts from its best point with a fresh simplex (halved
 * steps) until a restart gains less than ftol. */
int gap_nelder_mead(gap_fnn f, void *ctx, int n, double *x, const double *step,
                    const double *lo, const double *hi, double ftol, int maxev,
                    double *fmin)
{
  double st[GAP_NM_MAX], best = INF_D, fb;
  int used = 0;
  if (n < 1 || n > GAP_NM_MAX) return 0;
  memcpy(st, step, (size_t)n * sizeof *st);
  for (int r = 0; r < 4 && used < maxev; r++) {
    used += nm_once(f, ctx, n, x, st, lo, hi, ftol, maxev - used, &fb);
    bool small = best - fb < ftol;
    best = fb < best ? fb : best;
    if (small && r > 0) break;
    for (int i = 0; i < n; i++) st[i] *= 0.5;
  }
  if (fmin) *fmin = best;
  return used;
}

static int nm_once(gap_fnn f, void *ctx, int n, double *x, const double *step,
                    const double *lo, const double *hi, double ftol, int maxev,
                    double *fmin)
{
  double p[GAP_NM_MAX + 1][GAP_NM_MAX], fp[GAP_NM_MAX + 1];
  double c[GAP_NM_MAX], xr[GAP_NM_MAX], xe[GAP_NM_MAX];
  int nev = 0;
  if (n < 1 || n > GAP_NM_MAX) return 0;
  for (int i = 0; i <= n; i++) {
    memcpy(p[i], x, (size_t)n * sizeof *x);
    if (i > 0) {
      p[i][i - 1] += step[i - 1];
      if (p[i][i - 1] > hi[i - 1]) p[i][i - 1] = x[i - 1] - step[i - 1];
    }
    clamp_box(n, p[i], lo, hi);
    fp[i] = f(ctx, p[i]);
    nev++;
  }
  while (nev < maxev) {
    /* order: best first */
    for (int i = 1; i <= n; i++)
      for (int j = i; j > 0 && fp[j] < fp[j - 1]; j--) {
        double t = fp[j]; fp[j] = fp[j - 1]; fp[j - 1] = t;
        for (int k = 0; k < n; k++) {
          double u = p[j][k]; p[j][k] = p[j - 1][k]; p[j - 1][k] = u;
        }
      }
    if (fabs(fp[n] - fp[0]) <= ftol) break;
    for (int k = 0; k < n; k++) {
      c[k] = 0;
      for (int i = 0; i < n; i++) c[k] += p[i][k];
      c[k] /= n;
    }
    for (int k = 0; k < n; k++) xr[k] = c[k] + (c[k] - p[n][k]);
    clamp_box(n, xr, lo, hi);
    double fr = f(ctx, xr);
    nev++;
    if (fr < fp[0]) {
      for (int k = 0; k < n; k++) xe[k] = c[k] + 2 * (c[k] - p[n][k]);
      clamp_box(n, xe, lo, hi);
      double fe = f(ctx, xe);
      nev++;
      if (fe < fr) { memcpy(p[n], xe, (size_t)n * sizeof *x); fp[n] = fe; }
      else { memcpy(p[n], xr, (size_t)n * sizeof *x); fp[n] = fr; }
    } else if (fr < fp[n - 1]) {
      memcpy(p[n], xr, (size_t)n * sizeof *x);
      fp[n] = fr;
    } else {
      int outside = fr < fp[n];
      for (int k = 0; k < n; k++)
        xe[k] = outside ? c[k] + 0.5 * (xr[k] - c[k]) : c[k] + 0.5 * (p[n][k] - c[k]);
      double fc = f(ctx, xe);
      nev++;
      if (fc < (outside ? fr : fp[n])) {
        memcpy(p[n], xe, (size_t)n * sizeof *x);
        fp[n] = fc;
      } else {
        for (int i = 1; i <= n; i++) {
          for (int k = 0; k < n; k++) p[i][k] = p[0][k] + 0.5 * (p[i][k] - p[0][k]);
          fp[i] = f(ctx, p[i]);
          nev++;
        }
      }
    }
  }
  int best = 0;
  for (int i = 1; i <= n; i++)
    if (fp[i] < fp[best]) best = i;
  memcpy(x, p[best], (size_t)n * sizeof *x);
  if (fmin) *fmin = fp[best];
  return nev;
}

/* ------------------------------------------------------------ Hessian */

/* Central-difference Hessian of f at x (value fx) with steps h; H is n x n
 * row-major.  Costs 2n + 2n(n-1) evaluations. */
void gap_hessian(gap_fnn f, void *ctx, int n, const double *x, const double *h,
                 double fx, double *H)
{
  double y[GAP_NM_MAX];
  for (int i = 0; i < n; i++) {
    memcpy(y, x, (size_t)n * sizeof *x);
    y[i] = x[i] + h[i];
    double fp = f(ctx, y);
    y[i] = x[i] - h[i];
    double fm = f(ctx, y);
    H[i * n + i] = (fp - 2 * fx + fm) / (h[i] * h[i]);
  }
  for (int i = 0; i < n; i++)
    for (int j = i + 1; j < n; j++) {
      double s = 0;
      for (int a = -1; a <= 1; a += 2)
        for (int b = -1; b <= 1; b += 2) {
          memcpy(y, x, (size_t)n * sizeof *x);
          y[i] += a * h[i];
          y[j] += b * h[j];
          s += a * b * f(ctx, y);
        }
      H[i * n + j] = H[j * n + i] = s / (4 * h[i] * h[j]);
    }
}

/* Inverse of a small symmetric positive definite matrix by Gauss-Jordan;
 * false when it is singular or not positive definite. */
bool gap_invert_spd(int n, const double *H, double *inv)
{
  if (n < 1) return false;
  size_t w = 2 * (size_t)n;
  double *a = xmalloc_d((size_t)n * w);
  bool ok = true;
  for (int i = 0; i < n; i++)
    for (size_t j = 0; j < w; j++)
      a[(size_t)i * w + j] = j < (size_t)n ? H[i * n + (int)j] : (double)(j - (size_t)n == (size_t)i);
  for (int c = 0; c < n && ok; c++) {
    double piv = a[(size_t)c * w + (size_t)c];
    if (!(piv > 0) || !isfinite(piv)) { ok = false; break; }
    for (size_t j = 0; j < w; j++) a[(size_t)c * w + j] /= piv;
    for (int i = 0; i < n; i++)
      if (i != c) {
        double m = a[(size_t)i * w + (size_t)c];
        for (size_t j = 0; j < w; j++) a[(size_t)i * w + j] -= m * a[(size_t)c * w + j];
      }
  }
  for (int i = 0; i < n && ok; i++) {
    for (int j = 0; j < n; j++) inv[i * n + j] = a[(size_t)i * w + (size_t)(n + j)];
    if (!(inv[i * n + i] > 0)) ok = false;
  }
  free(a);
  return ok;
}

/* ------------------------------------------------------------ time lag */

/* Adds sum_k (a[k] - ma) (b[k + L] - mb) for L = -maxlag..maxlag into
 * acc[L + maxlag], over samples where both are finite.  ma and mb are the
 * channel means (the caller's, so several trips share one estimate). */
void gap_xcorr_accum(const double *a, const double *b, size_t n, int maxlag,
                     double ma, double mb, double *acc)
{
  for (int L = -maxlag; L <= maxlag; L++) {
    size_t k0 = L < 0 ? (size_t)-L : 0;
    size_t k1 = L > 0 ? (n > (size_t)L ? n - (size_t)L : 0) : n;
    double s = 0;
    for (size_t k = k0; k < k1; k++) {
      double x = a[k], y = b[(size_t)((long)k + L)];
      if (x == x && y == y) s += (x - ma) * (y - mb);
    }
    acc[L + maxlag] += s;
  }
}

/* The lag (in samples, fractional) of the peak of acc[0 .. 2 maxlag],
 * refined by a parabola through the peak and its neighbours. */
double gap_xcorr_peak(const double *acc, int maxlag)
{
  int m = 2 * maxlag + 1, best = 0;
  for (int i = 1; i < m; i++)
    if (acc[i] > acc[best]) best = i;
  double off = 0;
  if (best > 0 && best < m - 1) {
    double y0 = acc[best - 1], y1 = acc[best], y2 = acc[best + 1];
    double den = y0 - 2 * y1 + y2;
    if (den < 0) off = 0.5 * (y0 - y2) / den;
  }
  return (double)(best - maxlag) + off;
}

/* ------------------------------------------------------------ n_eff */

/* Batch-means estimate of the integrated autocorrelation time: with the
 * series cut into batches of `batch` samples, Var(batch mean) ~ s2 tau /
 * batch.  Samples with mask 0 or a NaN value are skipped; a batch ends at
 * `batch` used samples or at a break (brk[k] != 0 starts a new batch, e.g.
 * a new trip or fold block).  Returns tau in samples, clamped to
 * [1, batch]; the effective size is then n / tau. */
double gap_autocorr_time(const double *x, const unsigned char *mask,
                         const unsigned char *brk, size_t n, size_t batch)
{
  double s = 0, s2 = 0;
  size_t m = 0;
  for (size_t k = 0; k < n; k++)
    if ((!mask || mask[k]) && x[k] == x[k]) {
      s += x[k];
      s2 += x[k] * x[k];
      m++;
    }
  if (m < 2 || batch < 2) return 1;
  double mean = s / (double)m, var = s2 / (double)m - mean * mean;
  if (!(var > 0)) return 1;
  double bs = 0, bw = 0;      /* sum of (batch mean - mean)^2 * len, sum of len */
  double acc = 0;
  size_t len = 0;
  for (size_t k = 0; k <= n; k++) {
    int end = k == n || (brk && brk[k]) || len == batch;
    if (end && len > 0) {
      double d = acc / (double)len - mean;
      bs += d * d * (double)len * (double)len;
      bw += (double)len;
      acc = 0;
      len = 0;
    }
    if (k == n) break;
    if ((!mask || mask[k]) && x[k] == x[k]) {
      acc += x[k];
      len++;
    }
  }
  /* sum len^2 d^2 / sum len estimates s2 tau */
  double tau = bw > 0 ? bs / bw / var : 1;
  if (!(tau >= 1)) tau = 1;
  if (tau > (double)batch) tau = (double)batch;
  return tau;
}

/* ------------------------------------------------------------ bootstrap */

/* Moving-block bootstrap of each cell's share of a total, e.g. of the
 * squared residual.  The data arrive as sub-block sums: sub[b * ncell + c]
 * is the sum of the statistic over the samples of sub-block b in cell c,
 * and trip_of[b] says which trip sub-block b belongs to.  A bootstrap block
 * is `span` consecutive sub-blocks of one trip (so start positions are
 * quantised to a sub-block, which keeps the cost independent of the
 * sample count); nblocks of them are drawn per replicate.  lo[c], hi[c]
 * receive the (1-level)/2 and (1+level)/2 quantiles of the share. */
void gap_block_bootstrap(const double *sub, const int *trip_of, size_t nsub,
                         int ncell, int span, int nrep, double level,
                         uint64_t seed, double *lo, double *hi)
{
  gap_rng rng = { seed };
  size_t nstart = 0;
  size_t *start = xmalloc((nsub + 1) * sizeof *start);
  for (size_t b = 0; b < nsub; b++) {
    size_t e = b + (size_t)span;
    if (e <= nsub && trip_of[e - 1] == trip_of[b]) start[nstart++] = b;
  }
  if (nstart == 0)
    for (size_t b = 0; b < nsub; b++) start[nstart++] = b;
  size_t draws = (nsub + (size_t)span - 1) / (size_t)span;
  double *share = xmalloc((size_t)nrep * (size_t)ncell * sizeof *share);
  double *cell = xmalloc((size_t)ncell * sizeof *cell);
  double *col = xmalloc((size_t)nrep * sizeof *col);
  for (int r = 0; r < nrep; r++) {
    for (int c = 0; c < ncell; c++) cell[c] = 0;
    for (size_t d = 0; d < draws; d++) {
      size_t b0 = start[gap_rng_next(&rng) % nstart];
      for (int j = 0; j < span && b0 + (size_t)j < nsub; j++)
        for (int c = 0; c < ncell; c++) cell[c] += sub[(b0 + (size_t)j) * (size_t)ncell + (size_t)c];
    }
    double tot = 0;
    for (int c = 0; c < ncell; c++) tot += cell[c];
    for (int c = 0; c < ncell; c++)
      share[(size_t)r * (size_t)ncell + (size_t)c] = tot > 0 ? cell[c] / tot : 0;
  }
  for (int c = 0; c < ncell; c++) {
    for (int r = 0; r < nrep; r++) col[r] = share[(size_t)r * (size_t)ncell + (size_t)c];
    lo[c] = gap_quantile(col, (size_t)nrep, 0.5 * (1 - level));
    hi[c] = gap_quantile(col, (size_t)nrep, 0.5 * (1 + level));
  }
  free(start);
  free(share);
  free(cell);
  free(col);
}

/* ------------------------------------------------------------ segments */

/* Best split of r[a..b) for a change of mean: the k that maximises the
 * drop in squared error S1^2/n1 + S2^2/n2 - S^2/n, with both pieces at
 * least minlen long.  cs is the prefix sum of r (cs[0] = 0). */
static double best_split(const double *cs, size_t a, size_t b, size_t minlen, size_t *at)
{
  double best = 0, st = cs[b] - cs[a], nt = (double)(b - a);
  *at = 0;
  for (size_t k = a + minlen; k + minlen <= b; k++) {
    double s1 = cs[k] - cs[a], n1 = (double)(k - a);
    double s2 = st - s1, n2 = nt - n1;
    double g = s1 * s1 / n1 + s2 * s2 / n2 - st * st / nt;
    if (g > best) {
      best = g;
      *at = k;
    }
  }
  return best;
}

/* Binary segmentation of r[0..n) into pieces of constant mean: a piece is
 * split at its best point while the drop in squared error exceeds penalty
 * (in units of r^2) and both parts are at least minlen samples.  Writes
 * the segment boundaries (ascending, starting with 0 and ending with n)
 * into cut[] (room for maxseg + 1) and returns the number of segments. */
size_t gap_segment(const double *r, size_t n, size_t minlen, double penalty,
                   size_t maxseg, size_t *cut)
{
  if (n == 0) return 0;
  double *cs = xmalloc((n + 1) * sizeof *cs);
  cs[0] = 0;
  for (size_t k = 0; k < n; k++) cs[k + 1] = cs[k] + (r[k] == r[k] ? r[k] : 0);
  size_t nseg = 1;
  cut[0] = 0;
  cut[1] = n;
  if (minlen < 1) minlen = 1;
  /* Repeatedly split the piece whose best split gains most: the greedy
   * order means maxseg keeps the strongest change points. */
  while (nseg < maxseg) {
    double bestg = penalty;
    size_t bi = 0, bat = 0;
    for (size_t i = 0; i < nseg; i++) {
      size_t at;
      double g = best_split(cs, cut[i], cut[i + 1], minlen, &at);
      if (at && g > bestg) {
        bestg = g;
        bi = i;
        bat = at;
      }
    }
    if (!bat) break;
    memmove(&cut[bi + 2], &cut[bi + 1], (nseg - bi) * sizeof *cut);
    cut[bi + 1] = bat;
    nseg++;
  }
  free(cs);
  return nseg;
}

/* ------------------------------------------------------------ vectors */

/* Uncentred cosine of two vectors (0 when either is zero): the angle
 * between two effects' residual sensitivities. */
double gap_cosine(const float *a, const float *b, size_t n)
{
  double ab = 0, aa = 0, bb = 0;
  for (size_t k = 0; k < n; k++) {
    ab += (double)a[k] * (double)b[k];
    aa += (double)a[k] * (double)a[k];
    bb += (double)b[k] * (double)b[k];
  }
  return aa > 0 && bb > 0 ? ab / sqrt(aa * bb) : 0;
}

void gap_sort(int *idx, int n, int (*cmp)(int a, int b, const void *ctx), const void *ctx)
{
  for (int i = 1; i < n; i++)
    for (int j = i; j > 0 && cmp(idx[j - 1], idx[j], ctx) > 0; j--) {
      int t = idx[j];
      idx[j] = idx[j - 1];
      idx[j - 1] = t;
    }
}
