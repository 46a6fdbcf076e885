/* signal.c: acceleration, jerk and grade from a logged speed and elevation.
 *
 * The FLmRB's inputs are derivatives of a noisy, quantised speed (jerk is
 * the second one) and the slope of a GPS elevation logged in whole metres,
 * so both need smoothing before they mean anything.
 *
 * Differentiator: at each sample t_i, a least-squares quadratic
 *     y(t) ~ c0 + c1 (t - t_i) + c2 (t - t_i)^2
 * over every sample with |t_j - t_i| <= W/2, on the actual time stamps (so
 * irregular steps need nothing special); dy/dt(t_i) = c1.  On a uniform
 * grid this is the Savitzky-Golay first-derivative filter; near the ends the
 * window is one-sided and the fit is still exact for quadratics.  A window
 * that holds fewer than one neighbour on a side borrows the nearest sample
 * there (so a 1 Hz log with W = 2 s gets the central difference).
 * a = d(speed)/dt with W = 2 s; jerk = da/dt of that smoothed a, W = 2 s
 * again.  For a sinusoid of angular frequency w the gain of one pass is
 * 3 (sin x - x cos x) / x^3 with x = w W / 2: -2.5 % at w = 0.5 rad/s.
 *
 * Grade from elevation, smoothed over distance (not time, so a parked car's
 * drifting GPS fix adds nothing):
 *  1. a step of more than 1 m + |limit| x (distance moved) between two
 *     samples is a GPS re-fix, not a road (TripB02 jumps 27.6 m while
 *     parked): it is removed by offsetting the rest of the trip;
 *  2. the elevations are averaged into 5 m distance bins;
 *  3. grade at each bin = slope of a least-squares line through the bins
 *     within +-100 m (200 m window), in %;
 *  4. each sample takes the grade at its distance (linear between bins),
 *     clamped to +-30 % (steeper than any road the FLmRB's +-20 % covers).
 * A logged grade_pct is used as it is, clamped the same way.
 */
#include "evsim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const signal_options signal_defaults = {
    .accel_window_s = 2.0,
    .jerk_window_s = 2.0,
    .grade_window_m = 200.0,
    .grade_limit_pct = 30.0,
};

enum { GRADE_BIN_M = 5 };

/* Solves the 3x3 symmetric system A c = b for c[1] (Cramer's rule on the
 * scaled, centred sums); returns false when singular. */
static bool slope3(const double S[5], const double T[3], double *c1) {
  double a = S[0], b = S[1], c = S[2], d = S[3], e = S[4];
  /* A = [[a b c] [b c d] [c d e]] */
  double det = a * (c * e - d * d) - b * (b * e - d * c) + c * (b * d - c * c);
  double scale = fabs(a * c * e) + fabs(b * b * e) + fabs(c * c * c) + 1e-300;
  double num;
  if (fabs(det) <= 1e-12 * scale)
    return false;
  /* column 1 replaced by T */
  num = a * (T[1] * e - d * T[2]) - T[0] * (b * e - d * c) + c * (b * T[2] - T[1] * c);
  *c1 = num / det;
  return true;
}

static bool slope2(const double S[5], const double T[3], double *c1) {
  double det = S[0] * S[2] - S[1] * S[1];
  if (fabs(det) <= 1e-12 * (S[0] * S[2] + 1e-300))
    return false;
  *c1 = (S[0] * T[1] - S[1] * T[0]) / det;
  return true;
}

void sig_derivative(const double *t, const double *y, size_t n, double window_s,
                    double *dydt) {
  double h = window_s / 2;
  size_t lo = 0, hi = 0;
  /* brk[k]: how many of the steps t[j+1] - t[j], 1 <= j < k, differ from
   * the step before them by more than float noise; samples a .. b lie on
   * a uniform grid when brk[b] == brk[a + 1] */
  size_t *brk = xmalloc((n ? n : 1) * sizeof *brk);
  if (n)
    brk[0] = 0;
  for (size_t k = 0; k + 1 < n; k++) {
    double d = t[k + 1] - t[k], d0 = k ? t[k] - t[k - 1] : d;
    brk[k + 1] = brk[k] + (fabs(d - d0) > 1e-9 * fabs(d0));
  }
  for (size_t i = 0; i < n; i++) {
    double S[5] = {0}, T[3] = {0}, c1 = 0;
    size_t a, b;
    while (t[lo] < t[i] - h * (1 + 1e-9))
      lo++;
    if (hi < i)
      hi = i;
    while (hi + 1 < n && t[hi + 1] <= t[i] + h * (1 + 1e-9))
      hi++;
    a = lo, b = hi;
    if (a == i && i > 0)
      a = i - 1; /* at least one neighbour a side */
    if (b == i && i + 1 < n)
      b = i + 1;
    if (i > a && b - i == i - a && brk[b] == brk[a + 1]) {
      /* a symmetric window on a uniform grid: the quadratic term is even,
       * so the slope is the line's, sum k (y_i+k - y_i-k) / (2 dt sum k^2):
       * the Savitzky-Golay weights, one multiply-add a pair */
      size_t m = i - a;
      double num = 0, dt = (t[b] - t[a]) / (double)(2 * m);
      for (size_t k = 1; k <= m; k++)
        num += (double)k * (y[i + k] - y[i - k]);
      dydt[i] = num / (dt * (double)(m * (m + 1) * (2 * m + 1)) / 3);
      continue;
    }
    /* scale the offsets by the window so the sums stay near 1 */
    {
      /* time is increasing: the widest offset is at one end of the window */
      double sc = fmax(t[i] - t[a], t[b] - t[i]);
      if (sc == 0) {
        dydt[i] = 0;
        continue;
      }
      for (size_t j = a; j <= b; j++) {
        double x = (t[j] - t[i]) / sc, x2 = x * x;
        S[0] += 1, S[1] += x, S[2] += x2, S[3] += x2 * x, S[4] += x2 * x2;
        T[0] += y[j], T[1] += y[j] * x, T[2] += y[j] * x2;
      }
      if (!(b - a >= 2 && slope3(S, T, &c1)) && !slope2(S, T, &c1))
        c1 = 0;
      dydt[i] = c1 / sc;
    }
  }
  free(brk);
}

/* Least-squares slope of (x, y) over the bins within +-half of x[k]. */
static void bin_slopes(const double *x, const double *y, const bool *has, size_t nb,
                       double half, double *slope) {
  for (size_t k = 0; k < nb; k++) {
    double s0 = 0, s1 = 0, s2 = 0, t0 = 0, t1 = 0, det;
    size_t w = (size_t)(half / GRADE_BIN_M);
    size_t a = k > w ? k - w : 0, b = k + w < nb ? k + w : nb - 1;
    for (size_t j = a; j <= b; j++) {
      double u;
      if (!has[j])
        continue;
      u = x[j] - x[k];
      s0 += 1, s1 += u, s2 += u * u, t0 += y[j], t1 += y[j] * u;
    }
    det = s0 * s2 - s1 * s1;
    slope[k] = s0 >= 2 && det > 1e-9 ? (s0 * t1 - s1 * t0) / det : NAN_D;
  }
}

static void grade_from_elevation(trip *t, const signal_options *opt) {
  size_t n = t->n, nb;
  double *e = xmalloc(n * sizeof *e), offset = 0, lim = opt->grade_limit_pct / 100;
  double *bx, *by, *bs;
  bool *has;
  size_t *cnt;
  const double *elev = t->ch[CH_ELEV];

  /* 1. GPS re-fixes */
  e[0] = elev[0];
  for (size_t i = 1; i < n; i++) {
    double de = elev[i] - elev[i - 1], dd = t->dist_m[i] - t->dist_m[i - 1];
    if (fabs(de) > 1.0 + lim * dd) {
      offset += de;
      if (t->elev_steps++ < 3)
        diag_note(t->path, t->line[i],
                  "elevation jumps %.1f m over %.1f m travelled; taken as a GPS re-fix and "
                  "removed", de, dd);
    }
    e[i] = elev[i] - offset;
  }
  /* 2. distance bins */
  nb = (size_t)(t->dist_m[n - 1] / GRADE_BIN_M) + 1;
  bx = xcalloc(nb, sizeof *bx);
  by = xcalloc(nb, sizeof *by);
  bs = xcalloc(nb, sizeof *bs);
  has = xcalloc(nb, sizeof *has);
  cnt = xcalloc(nb, sizeof *cnt);
  for (size_t i = 0; i < n; i++) {
    size_t k = (size_t)(t->dist_m[i] / GRADE_BIN_M);
    if (k >= nb)
      k = nb - 1;
    bx[k] += t->dist_m[i];
    by[k] += e[i];
    cnt[k]++;
  }
  for (size_t k = 0; k < nb; k++) {
    has[k] = cnt[k] > 0;
    if (has[k])
      bx[k] /= (double)cnt[k], by[k] /= (double)cnt[k];
    else
      bx[k] = (k + 0.5) * GRADE_BIN_M;
  }
  /* 3. local slopes; bins without an estimate take their neighbour's */
  bin_slopes(bx, by, has, nb, opt->grade_window_m / 2, bs);
  for (size_t k = 1; k < nb; k++)
    if (isnan(bs[k]) && !isnan(bs[k - 1]))
      bs[k] = bs[k - 1];
  for (size_t k = nb - 1; k-- > 0;)
    if (isnan(bs[k]) && !isnan(bs[k + 1]))
      bs[k] = bs[k + 1];
  /* 4. back to the samples */
  for (size_t i = 0; i < n; i++) {
    double g, d = t->dist_m[i];
    size_t k = 0;
    /* bins are in distance order: find k with bx[k] <= d < bx[k+1] */
    k = (size_t)(d / GRADE_BIN_M);
    if (k >= nb)
      k = nb - 1;
    if (k > 0 && bx[k] > d)
      k--;
    if (k + 1 < nb && bx[k + 1] > bx[k] && d > bx[k]) {
      double w = (d - bx[k]) / (bx[k + 1] - bx[k]);
      if (w > 1)
        w = 1;
      g = (1 - w) * bs[k] + w * bs[k + 1];
    } else {
      g = bs[k];
    }
    t->grade[i] = isnan(g) ? 0 : 100 * g;
  }
  free(e);
  free(bx);
  free(by);
  free(bs);
  free(has);
  free(cnt);
}

/* A SUMO vehicle moves in steps: between t_i and t_(i+1) its speed goes
 * from v_i to v_(i+1) at the acceleration SUMO writes at t_(i+1) (with
 * Euler integration, SUMO's default, exactly (v_(i+1) - v_i) / dt), on the
 * slope it writes there.  evsim holds sample i over [t_i, t_(i+1)] (the
 * rectangle rule of its books), so sample i gets that step's acceleration
 * and slope and the mean of the two speeds: then m a v dt is the change of
 * kinetic energy, 0.5 m (v_(i+1)^2 - v_i^2), as SUMO's battery device books
 * it.  Pairing v_i with the acceleration written at t_i instead (the step
 * before) adds m a^2 dt / 2 in every step, accelerating or braking: 20 % of
 * the demo fleet's net energy (examples/sumo/README.md).  Without the
 * acceleration attribute it is that difference quotient: SUMO's speeds are
 * exact, there is no noise for a smoothing differentiator to remove.
 * FASTSim books its drive cycles the same way (--format fastsim): its step
 * i - 1 -> i has the mean of the two speeds for drag, rolling resistance
 * and grade, the kinetic energy's change for the acceleration, and the
 * grade written at i. */
void sig_steps(trip *t) {
  double *time = t->ch[CH_TIME], *v = t->ch[CH_SPEED], *a = t->accel, *g = t->ch[CH_GRADE];
  size_t n = t->n;
  bool slope = g && !t->ch[CH_ELEV];
  if (!a) {
    a = t->accel = xmalloc_d(n);
    a[n - 1] = 0;
    for (size_t i = 0; i + 1 < n; i++)
      a[i] = (v[i + 1] - v[i]) / EV_KMH_PER_MS / (time[i + 1] - time[i]);
    if (n > 1)
      a[n - 1] = a[n - 2];
  } else {
    for (size_t i = 0; i + 1 < n; i++)
      a[i] = a[i + 1];
  }
  for (size_t i = 0; i + 1 < n; i++) {
    v[i] = 0.5 * (v[i] + v[i + 1]);
    if (slope)
      g[i] = g[i + 1];
  }
}

void sig_derive(trip *t, const signal_options *opt) {
  size_t n = t->n;
  const double *time = t->ch[CH_TIME];
  double *v = xmalloc(n * sizeof *v);
  bool given = t->accel != NULL; /* SUMO's acceleration (fleet.c) */
  t->dist_m = xmalloc(n * sizeof *t->dist_m);
  if (!given)
    t->accel = xmalloc(n * sizeof *t->accel);
  t->jerk = xmalloc(n * sizeof *t->jerk);
  t->grade = xmalloc(n * sizeof *t->grade);
  for (size_t i = 0; i < n; i++)
    v[i] = t->ch[CH_SPEED][i] / EV_KMH_PER_MS;
  /* the same rectangle rule as the runtime's books: speed held until the
   * next sample */
  t->dist_m[0] = 0;
  for (size_t i = 1; i < n; i++)
    t->dist_m[i] = t->dist_m[i - 1] + v[i - 1] * (time[i] - time[i - 1]);
  if (!given)
    sig_derivative(time, v, n, opt->accel_window_s, t->accel);
  sig_derivative(time, t->accel, n, opt->jerk_window_s, t->jerk);
  if (t->ch[CH_GRADE])
    memcpy(t->grade, t->ch[CH_GRADE], n * sizeof *t->grade);
  else
    grade_from_elevation(t, opt);
  t->grade_clamped = 0;
  for (size_t i = 0; i < n; i++)
    if (fabs(t->grade[i]) > opt->grade_limit_pct) {
      t->grade[i] = copysign(opt->grade_limit_pct, t->grade[i]);
      t->grade_clamped++;
    }
  free(v);
}
