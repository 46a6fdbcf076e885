/* evsim_signal_test.c: the smoothing differentiator and the grade from
 * elevation of evsim/signal.c against analytic profiles.
 *
 *  - exactness: a quadratic speed profile is recovered to rounding, at every
 *    sample including the one-sided ends, on jittered (irregular) time steps;
 *  - v = A sin(w t), 10 Hz, default windows (2 s): the gain of a local
 *    quadratic fit over +-h is 3 (sin x - x cos x) / x^3, x = w h; for
 *    w = 0.5 rad/s that is 0.9752 for a and 0.9511 for the jerk (two passes).
 *    Asserted: |a - a_true| <= 0.03 A w and |jerk - jerk_true| <= 0.06 A w^2
 *    away from the ends (the window's bias plus margin), and the same at
 *    1 Hz with a tolerance of 0.08 / 0.16 (a 3-point window);
 *  - grade: a constant 5 % slope logged in whole metres comes out 5 % within
 *    0.3 %; a 27.6 m GPS jump while parked is removed (grade stays within
 *    0.6 % of 5 %: the observed whole-metre step leaves <= 1 m behind).
 */
#include "evsim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

/* deterministic jitter in [-1, 1) */
static double jitter(unsigned *s) {
  *s = *s * 1103515245u + 12345u;
  return ((*s >> 8) & 0xffff) / 32768.0 - 1;
}

/* The differentiator on y = 3 + 1.5 t - 0.2 t^2 at the times t: the worst
 * error against the exact slope (a quadratic fit is exact for it). */
static double quadratic_worst(const double *t, int n) {
  double y[400], d[400], worst = 0;
  for (int i = 0; i < n; i++)
    y[i] = 3 + 1.5 * t[i] - 0.2 * t[i] * t[i];
  sig_derivative(t, y, (size_t)n, 2.0, d);
  for (int i = 0; i < n; i++) {
    double e = fabs(d[i] - (1.5 - 0.4 * t[i]));
    worst = e > worst ? e : worst;
  }
  return worst;
}

static void test_quadratic_exact(void) {
  enum { N = 400 };
  double t[N], worst;
  unsigned s = 1;
  t[0] = 0;
  for (int i = 1; i < N; i++)
    t[i] = t[i - 1] + 0.1 * (1 + 0.4 * jitter(&s)); /* 0.06 .. 0.14 s steps */
  worst = quadratic_worst(t, N);
  printf("quadratic, irregular steps: worst |dy/dt error| %.3g\n", worst);
  ASSERT(worst < 1e-9);
  /* a uniform 10 Hz grid from a decimal clock (the symmetric windows take
   * the Savitzky-Golay weights, the ends and a jittered stretch the general
   * solve): exact for the quadratic through both paths */
  for (int i = 0; i < N; i++)
    t[i] = (1000 + i) / 10.0 + (i >= 200 && i < 210 ? 0.003 * jitter(&s) : 0);
  worst = quadratic_worst(t, N);
  printf("quadratic, uniform grid with a jittered stretch: worst |dy/dt error| %.3g\n", worst);
  ASSERT(worst < 1e-9);
}

static void sine_case(double dt, double tol_a, double tol_j) {
  enum { MAXN = 2000 };
  static double t[MAXN], v[MAXN], a[MAXN], j[MAXN];
  double A = 10, w = 0.5, ea = 0, ej = 0;
  size_t n = (size_t)(100 / dt);
  if (n > MAXN)
    n = MAXN;
  for (size_t i = 0; i < n; i++) {
    t[i] = i * dt;
    v[i] = A * sin(w * t[i]);
  }
  sig_derivative(t, v, n, signal_defaults.accel_window_s, a);
  sig_derivative(t, a, n, signal_defaults.jerk_window_s, j);
  for (size_t i = 0; i < n; i++) {
    if (t[i] < 3 || t[i] > t[n - 1] - 3)
      continue; /* one-sided windows at the ends */
    ea = fmax(ea, fabs(a[i] - A * w * cos(w * t[i])));
    ej = fmax(ej, fabs(j[i] + A * w * w * sin(w * t[i])));
  }
  printf("v = %g sin(%g t) at dt %g s: max |a error| %.4f (%.2f %% of A w), "
         "max |jerk error| %.4f (%.2f %% of A w^2)\n", A, w, dt, ea, 100 * ea / (A * w), ej,
         100 * ej / (A * w * w));
  ASSERT(ea <= tol_a * A * w);
  ASSERT(ej <= tol_j * A * w * w);
  /* and not trivially: the error is not zero, it is the window's bias */
  ASSERT(ea > 0.001 * A * w);
}

static trip make_trip(size_t n) {
  trip t;
  memset(&t, 0, sizeof t);
  t.path = xstrdup("synthetic");
  t.n = n;
  t.ch[CH_TIME] = xcalloc(n, sizeof(double));
  t.ch[CH_SPEED] = xcalloc(n, sizeof(double));
  t.ch[CH_ELEV] = xcalloc(n, sizeof(double));
  t.line = xcalloc(n, sizeof(long));
  return t;
}

static void test_grade(bool with_jump) {
  size_t n = 3000;
  trip t = make_trip(n);
  double worst = 0, d = 0, jump = 0;
  for (size_t i = 0; i < n; i++) {
    bool parked = i >= 1000 && i < 1300;
    t.ch[CH_TIME][i] = 0.1 * (double)i;
    t.ch[CH_SPEED][i] = parked ? 0 : 54; /* 15 m/s */
    if (with_jump && i == 1150)
      jump = 27.6;
    t.ch[CH_ELEV][i] = floor(500 + 0.05 * d + jump); /* whole metres */
    t.line[i] = (long)i + 2;
    if (i + 1 < n)
      d += t.ch[CH_SPEED][i] / 3.6 * 0.1;
  }
  diag_quiet_set(true);
  sig_derive(&t, &signal_defaults);
  diag_quiet_set(false);
  for (size_t i = 0; i < n; i++)
    if (t.dist_m[i] > 150 && t.dist_m[i] < t.dist_m[n - 1] - 150)
      worst = fmax(worst, fabs(t.grade[i] - 5));
  printf("grade 5 %% from whole-metre elevation%s: worst error %.3f %% (GPS steps removed %zu)\n",
         with_jump ? " with a 27.6 m jump while parked" : "", worst, t.elev_steps);
  /* removing an observed whole-metre step leaves up to 1 m of quantisation
   * step behind: 1 m over the 200 m window is 0.5 % */
  ASSERT(worst < (with_jump ? 0.6 : 0.3));
  ASSERT(t.elev_steps == (with_jump ? 1u : 0u));
  trip_free(&t);
}

int main(void) {
  test_quadratic_exact();
  sine_case(0.1, 0.03, 0.06);
  sine_case(1.0, 0.08, 0.16);
  test_grade(false);
  test_grade(true);
  return check_summary("evsim_signal_test");
}
