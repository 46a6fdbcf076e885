/* ev_bench.c: how fast ev_step runs a 100 km trip sampled at 10 Hz.
 *
 * The trip is synthetic and deterministic: repeated urban blocks (stops,
 * 50 km/h), a rolling hill and motorway stretches at 120 km/h, until 100 km
 * are covered (about 57,000 samples).  Each strategy and both motor models
 * (constant eta_m, the shipped map) run it REPS times; the best wall time
 * per trip is reported with steps/s.  The trip needs about 20 kWh, nearly
 * all of the LEAF's 24 kWh pack, so the bench car has twice the capacity:
 * that keeps SOC in the fitted range and times the usual path, not the
 * clamp at an empty battery.  Exit 1 if a trip takes 50 ms or more
 * (the bound).  Run from the repository root.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <time.h>
#include "ev.h"
#include "ev_fixture.h"

#define REPS 20
#define MAX_SAMPLES 200000

static ev_input trip[MAX_SAMPLES];

/* Speed (m/s) and grade (%) at time t of the synthetic trip. */
static void profile(double t, double *v, double *grade)
{
  double c = fmod(t, 900);                 /* a 15-minute pattern */
  if (c < 300) {                           /* urban: 6 blocks of 50 s */
    double b = fmod(c, 50);
    *v = b < 10 ? 1.39 * b : b < 35 ? 13.9 : b < 45 ? 13.9 - 1.39 * (b - 35) : 0;
    *grade = 0;
  } else if (c < 450) {                    /* hill at 70 km/h */
    *v = 19.4;
    *grade = 6 * sin((c - 300) * 2 * 3.141592653589793 / 150);
  } else {                                 /* motorway, 120 km/h with ramps */
    double m = c - 450;
    *v = m < 30 ? 19.4 + (33.3 - 19.4) * m / 30 : m < 420 ? 33.3 : 33.3 - (33.3 - 19.4) * (m - 420) / 30;
    *grade = 1.5 * sin(m / 40);
  }
}

static int build_trip(double dt)
{
  double dist = 0, vprev = 0;
  int n = 0;
  for (double t = 0; dist < 100000 && n < MAX_SAMPLES; t += dt, n++) {
    double v, g;
    profile(t, &v, &g);
    trip[n] = (ev_input){ v, (v - vprev) / dt, g, dt, 0.6, 269 };
    vprev = v;
    dist += v * dt;
  }
  return n;
}

static double now(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

int main(void)
{
  static ev_vehicle veh[2];
  const char *model[2] = { "constant eta_m", "motor map" };
  ev_fixture_leaf(&veh[0]);
  ev_fixture_leaf(&veh[1]);
  veh[0].capacity_ah = veh[1].capacity_ah = 130;
  if (ev_fixture_map("models/leaf2011_motor.csv", &veh[1]) != 0 ||
      ev_vehicle_check(&veh[0]) != EV_CHECK_OK || ev_vehicle_check(&veh[1]) != EV_CHECK_OK) {
    fprintf(stderr, "ev_bench: cannot set up the vehicle (run from the repo root)\n");
    return 2;
  }
  int n = build_trip(0.1), slow = 0;
  printf("ev_bench: 100 km synthetic trip, %d samples at 10 Hz, best of %d\n", n, REPS);
  for (int m = 0; m < 2; m++)
    for (int r = 0; r < EV_REGEN_COUNT; r++) {
      double best = 1e9;
      ev_state st;
      for (int rep = 0; rep < REPS; rep++) {
        double t0 = now();
        ev_state_init(&st, 0.95);
        for (int k = 0; k < n; k++) ev_step(&veh[m], (ev_regen)r, &trip[k], &st, NULL);
        double t = now() - t0;
        if (t < best) best = t;
      }
      printf("  %-14s %-5s  %8.3f ms/trip  %6.1f ns/step  %10.3g steps/s"
             "  (%.1f km, E_battery %.2f kWh, SOC %.3f, %lu clamped)\n",
             model[m], ev_regen_name((ev_regen)r), best * 1e3, best / n * 1e9, n / best,
             st.distance_m / 1000, st.e_battery_j / 3.6e6, st.soc, st.n_power_clamped);
      slow |= best >= 0.050;
    }
  if (slow) printf("ev_bench: FAIL: a trip took 50 ms or more\n");
  return slow;
}
