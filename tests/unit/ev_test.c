/* ev_test.c: self-checking unit tests of the EV model (runtime/ev.h).
 *
 * Each equation of Maia et al. (2015) section 3 is checked against values
 * worked out by hand from Table 2 (the arithmetic is in the comments; the
 * literals were not produced by this code).  Then whole-cycle identities
 * that must hold to rounding (energy books, coulomb count), physical
 * closed forms (coast-down, constant speed on a hill), the efficiency-map
 * interpolation, the vehicle checks, and a fuzz run that must never give a
 * non-finite number.  Run from the repository root (it reads
 * models/leaf2011_motor.csv).  Exit 0 when all pass.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "ev.h"
#include "ev_fixture.h"
#include "check.h"

/* math.h gives float NAN and INFINITY; -Wdouble-promotion wants them cast. */
#define DNAN ((double)NAN)
#define DINF ((double)INFINITY)


/* Relative closeness, for books whose size varies. */
#define RCLOSE(got, want, rel) CLOSE(got, want, (rel) * fabs(want) + 1e-300)

/* ------------------------------------------------------------ eq 1-3 */

static void test_wheel_gear(void)
{
  ev_vehicle v;
  ev_wheel_out w;
  ev_fixture_leaf(&v);
  ASSERT(ev_vehicle_check(&v) == EV_CHECK_OK);

  /* eq 2: G^2 = 7.937^2 = 62.995969; 0.0025 G^2 = 0.15748992;
   * m_I = 1521 (0.04 + 0.15748992) = 1521 * 0.19748992 = 300.38217 kg. */
  CLOSE(ev_inertial_mass(&v), 300.38217, 1e-5);

  /* Flat, 20 m/s, a = 0.
   * F_rr = 0.007 * 1761 * 9.8 = 12.327 * 9.8 = 120.8046 N
   * F_ad = 0.5 * 1.25 * 2.29 * 0.28 * 20^2 = 0.40075 * 400 = 160.3 N
   * F_te = 281.1046 N > 0, so tau_g = F r / G / eta_t
   *      = 281.1046 * 0.309 / 7.937 / 0.83 = 86.8613 / 6.58771 = 13.18536 N m
   * omega = 20 * 7.937 / 0.309 = 158.74 / 0.309 = 513.72168 rad/s
   * rpm = 513.72168 * 60 / (2 pi) = 4905.6807 */
  ev_wheel_gear(&v, 20, 0, 0, &w);
  CLOSE(w.alpha_rad, 0, 0);
  CLOSE(w.f_rr_n, 120.8046, 1e-9);
  CLOSE(w.f_ad_n, 160.3, 1e-9);
  CLOSE(w.f_hc_n, 0, 0);
  CLOSE(w.f_la_n, 0, 0);
  CLOSE(w.f_te_n, 281.1046, 1e-9);
  CLOSE(w.torque_gearbox_nm, 13.18536, 1e-5);
  CLOSE(w.omega_rad_s, 513.72168, 1e-5);
  CLOSE(w.rpm, 4905.6807, 1e-4);

  /* Braking at a = -1 m/s^2: F_la = -(1761 + 300.38217) = -2061.38217 N,
   * F_te = 281.1046 - 2061.38217 = -1780.27757 N < 0, so eta_t multiplies:
   * tau_g = -1780.27757 * 0.309 / 7.937 * 0.83 = -550.10577 / 7.937 * 0.83
   *       = -69.30903 * 0.83 = -57.52649 N m */
  ev_wheel_gear(&v, 20, -1, 0, &w);
  CLOSE(w.f_la_n, -2061.38217, 1e-5);
  CLOSE(w.f_te_n, -1780.27757, 1e-5);
  CLOSE(w.torque_gearbox_nm, -57.52649, 1e-5);

  /* 5 % grade: alpha = atan(0.05) = 0.0499584 rad (= 2.862 degrees);
   * sin = 0.05 / sqrt(1.0025) = 0.0499376, cos = 1 / sqrt(1.0025) = 0.9987523
   * F_hc = 1761 * 9.8 * 0.0499376 = 17257.8 * 0.0499376 = 861.8134 N
   * F_rr = 120.8046 * 0.9987523 = 120.6539 N */
  ev_wheel_gear(&v, 0, 0, 5, &w);
  CLOSE(w.alpha_rad, 0.0499584, 1e-7);
  CLOSE(ev_grade_angle(5), 0.0499584, 1e-7);
  CLOSE(w.f_hc_n, 861.8134, 1e-4);
  CLOSE(w.f_rr_n, 120.6539, 1e-4);
  CLOSE(w.omega_rad_s, 0, 0);
  ev_wheel_gear(&v, 0, 0, -5, &w);
  CLOSE(w.f_hc_n, -861.8134, 1e-4);

  /* a / g: 4.9 / 9.8 = 0.5 g */
  CLOSE(ev_accel_g(&v, 4.9), 0.5, 1e-15);
}

/* ------------------------------------------------------------ eq 4-7 */

/* A wheel output with the given tau_g at 20 m/s (omega 513.72168). */
static ev_wheel_out at_torque(const ev_vehicle *v, double tg)
{
  ev_wheel_out w;
  ev_wheel_gear(v, 20, 0, 0, &w);
  w.torque_gearbox_nm = tg;
  return w;
}

static void test_power_driver(void)
{
  ev_vehicle v;
  ev_driver_out d;
  ev_wheel_out w;
  ev_fixture_leaf(&v);

  /* Traction under the limit: tau_req = tau_g = 50, no mechanical torque.
   * eq 7: P = 50 * 513.72168 / 0.9 + 269 = 25686.084 / 0.9 + 269
   *         = 28540.093 + 269 = 28809.093 W */
  w = at_torque(&v, 50);
  ev_power_driver(&v, EV_REGEN_FULL, 0, &w, 269, &d);
  CLOSE(d.torque_req_nm, 50, 0);
  CLOSE(d.torque_mech_nm, 0, 0);
  CLOSE(d.motor_efficiency, 0.9, 0);
  CLOSE(d.power_w, 28809.093, 1e-3);
  ASSERT(!d.torque_limited);

  /* Traction above tau_max = 280: cut to 280 and flagged, for any strategy. */
  for (int s = 0; s < EV_REGEN_COUNT; s++) {
    w = at_torque(&v, 400);
    ev_power_driver(&v, (ev_regen)s, 0.3, &w, 269, &d);
    CLOSE(d.torque_req_nm, 280, 0);
    CLOSE(d.torque_mech_nm, 0, 0);
    ASSERT(d.torque_limited);
  }

  /* Braking, full (eq 4), inside the limit: tau_req = -50, tau_mech = 0.
   * eq 7: P = -50 * 513.72168 * 0.9 + 269 = -23117.476 + 269 = -22848.476 W */
  w = at_torque(&v, -50);
  ev_power_driver(&v, EV_REGEN_FULL, 0, &w, 269, &d);
  CLOSE(d.torque_req_nm, -50, 0);
  CLOSE(d.torque_mech_nm, 0, 0);
  CLOSE(d.power_w, -22848.476, 1e-3);
  ASSERT(!d.torque_limited);

  /* Braking, full, beyond tau_min: tau_req = -127, tau_mech = -200 + 127 = -73
   * (eq 6: tau_g = tau_mech + tau_reg). */
  w = at_torque(&v, -200);
  ev_power_driver(&v, EV_REGEN_FULL, 0, &w, 269, &d);
  CLOSE(d.torque_req_nm, -127, 0);
  CLOSE(d.torque_mech_nm, -73, 1e-12);

  /* eq 5, beta = 0.5: tau_g = -100 -> tau_reg = -50, tau_mech = -50. */
  w = at_torque(&v, -100);
  ev_power_driver(&v, EV_REGEN_FUZZY, 0.5, &w, 269, &d);
  CLOSE(d.torque_req_nm, -50, 1e-12);
  CLOSE(d.torque_mech_nm, -50, 1e-12);
  /* beta = 0.5, tau_g = -400: beta tau_g = -200 is past tau_min, so the
   * motor's limit still holds after eq 5: tau_req = -127, tau_mech = -273. */
  w = at_torque(&v, -400);
  ev_power_driver(&v, EV_REGEN_FUZZY, 0.5, &w, 269, &d);
  CLOSE(d.torque_req_nm, -127, 0);
  CLOSE(d.torque_mech_nm, -273, 1e-12);
  /* beta outside [0, 1] is clamped: 1.7 acts as 1, -0.2 as 0. */
  w = at_torque(&v, -100);
  ev_power_driver(&v, EV_REGEN_FUZZY, 1.7, &w, 269, &d);
  CLOSE(d.torque_req_nm, -100, 1e-12);
  ev_power_driver(&v, EV_REGEN_FUZZY, -0.2, &w, 269, &d);
  CLOSE(d.torque_req_nm, 0, 0);
  ev_power_driver(&v, EV_REGEN_FUZZY, DNAN, &w, 269, &d);
  CLOSE(d.torque_req_nm, 0, 0);                       /* NaN beta reads as 0 */
  CLOSE(d.torque_mech_nm, -100, 0);
  /* full ignores beta. */
  ev_power_driver(&v, EV_REGEN_FULL, 0.1, &w, 269, &d);
  CLOSE(d.torque_req_nm, -100, 0);

  /* none: all braking mechanical; the battery sees only the accessories. */
  ev_power_driver(&v, EV_REGEN_NONE, 1, &w, 269, &d);
  CLOSE(d.torque_req_nm, 0, 0);
  CLOSE(d.torque_mech_nm, -100, 0);
  CLOSE(d.power_w, 269, 1e-12);

  /* The accessory power is the argument, not the vehicle constant. */
  w = at_torque(&v, 0);
  ev_power_driver(&v, EV_REGEN_FULL, 0, &w, 1234.5, &d);
  CLOSE(d.power_w, 1234.5, 0);
}

/* ------------------------------------------------------------ eq 8-12 */

static void test_battery(void)
{
  ev_vehicle v;
  ev_battery_out b;
  ev_fixture_leaf(&v);

  /* eq 10 at SOC 0.5, ln 0.5 = -0.6931472:
   * 367.7789 - 3.2085/0.5 - 14.3522*0.5 + 1.138 ln 0.5 + 6.0957 ln 0.5
   * = 367.7789 - 6.417 - 7.1761 - 0.7888015 - 4.2252173 = 349.1717812 V */
  CLOSE(ev_ocv(&v, 0.5), 349.1717812, 1e-6);
  /* The logs are clamped: SOC 0, 1, -3 and 7 give finite values equal to
   * the ones at the clamp points. */
  ASSERT(isfinite(ev_ocv(&v, 0)) && isfinite(ev_ocv(&v, 1)));
  CLOSE(ev_ocv(&v, -3), ev_ocv(&v, EV_SOC_EPS), 0);
  CLOSE(ev_ocv(&v, 7), ev_ocv(&v, 1 - EV_SOC_EPS), 0);

  /* R lookup, soc_points as bin upper edges (Table 2b). */
  CLOSE(ev_resistance(&v, 0.0, 0), 0.0830, 0);
  CLOSE(ev_resistance(&v, -0.5, 1), 0.0620, 0);
  CLOSE(ev_resistance(&v, 0.2, 0), 0.0830, 0);        /* edge: still bin 1 */
  CLOSE(ev_resistance(&v, 0.2000001, 0), 0.0892, 0);  /* just past: bin 2 */
  CLOSE(ev_resistance(&v, 0.2000001, 1), 0.0587, 0);
  CLOSE(ev_resistance(&v, 0.5, 0), 0.1051, 0);
  CLOSE(ev_resistance(&v, 0.5, 1), 0.0593, 0);
  CLOSE(ev_resistance(&v, 0.5000001, 0), 0.0894, 0);
  CLOSE(ev_resistance(&v, 0.5000001, 1), 0.0928, 0);
  CLOSE(ev_resistance(&v, 1.0, 0), 0.0997, 0);
  CLOSE(ev_resistance(&v, 1.0, 1), 0.0250, 0);
  CLOSE(ev_resistance(&v, 1.3, 1), 0.0250, 0);         /* above the last edge */

  /* Quadratic, discharge with R+ = 0.1051 at SOC 0.5, P = 20 kW:
   * E^2 - 4 R P = 121920.9 - 8408 = 113512.93; sqrt = 336.9168
   * I = (349.1718 - 336.9168) / 0.2102 = 58.30151 A, V_t = E - R I = 343.04429 */
  ev_battery_solve(&v, 0.5, 20000, &b);
  CLOSE(b.r_ohm, 0.1051, 0);
  CLOSE(b.current_a, 58.30151, 1e-5);
  CLOSE(b.voltage_v, 343.04429, 1e-5);
  RCLOSE(b.voltage_v * b.current_a, 20000.0, 1e-12);
  ASSERT(!b.clamped);
  /* Charge with R- = 0.0593, P = -20 kW: E^2 + 4744 = 126664.93, sqrt = 355.8999
   * I = (349.1718 - 355.8999) / 0.1186 = -56.73180 A, V_t = 352.53598 */
  ev_battery_solve(&v, 0.5, -20000, &b);
  CLOSE(b.r_ohm, 0.0593, 0);
  CLOSE(b.current_a, -56.73180, 1e-5);
  CLOSE(b.voltage_v, 352.53598, 1e-5);
  RCLOSE(b.voltage_v * b.current_a, -20000.0, 1e-12);
  /* P = 0: I = 0 exactly, V_t = E_oc. */
  ev_battery_solve(&v, 0.5, 0, &b);
  CLOSE(b.current_a, 0, 0);
  CLOSE(b.voltage_v, 349.1717812, 1e-6);
  /* Tiny power: the stable form keeps I = P / E to first order. */
  ev_battery_solve(&v, 0.5, 1e-3, &b);
  RCLOSE(b.current_a, 1e-3 / 349.1717812, 1e-9);

  /* Negative discriminant: max power E^2 / (4 R) = 121920.9 / 0.4204 =
   * 290011.7 W; asking 400 kW clamps to I = E / (2R) = 349.1718 / 0.2102 =
   * 1661.1407 A at V_t = E/2 = 174.58589 V, and flags it. */
  ev_battery_solve(&v, 0.5, 400000, &b);
  ASSERT(b.clamped);
  CLOSE(b.current_a, 1661.1407, 1e-4);
  CLOSE(b.voltage_v, 174.58589, 1e-5);
  ASSERT(b.power_w < 400000 && b.power_w > 290011);
  /* Just under the maximum: not clamped, still finite. */
  ev_battery_solve(&v, 0.5, 290011, &b);
  ASSERT(!b.clamped && isfinite(b.current_a) && b.current_a < 1661.1407);
  /* A dead battery (E_oc <= 0 at the SOC clamp) delivers nothing. */
  ASSERT(ev_ocv(&v, -1) < 0);
  ev_battery_solve(&v, -1, 1000, &b);
  ASSERT(b.clamped);
  CLOSE(b.current_a, 0, 0);

  /* The core solve with a given E and R: E = 300 V, R = 0.1 ohm, P = 50 kW:
   * 90000 - 20000 = 70000, sqrt = 264.5751; I = (300 - 264.5751) / 0.2 =
   * 177.1243 A.  A caller's scaled R goes straight through. */
  ev_battery_current(300, 0.1, 50000, &b);
  CLOSE(b.current_a, 177.1243, 1e-4);
  CLOSE(b.r_ohm, 0.1, 0);
  ASSERT(!b.clamped);
  ev_battery_current(300, 0.1, 300000, &b);            /* above 225 kW */
  ASSERT(b.clamped);
  CLOSE(b.current_a, 1500, 1e-9);

  /* eq 12: 65 A for 1 h from full empties C = 65 Ah: 1 - 65*3600/(3600*65) = 0;
   * charging at -65 A for 1 h from empty stores eta_b: 0 + 0.97 * 1 = 0.97;
   * half an hour at 13 A: 13 * 0.5 / 65 = 0.1 drop. */
  CLOSE(ev_coulomb_count(&v, 1, 65, 3600), 0, 1e-15);
  CLOSE(ev_coulomb_count(&v, 0, -65, 3600), 0.97, 1e-15);
  CLOSE(ev_coulomb_count(&v, 0.8, 13, 1800), 0.7, 1e-15);
  /* The same 1 h at 65 A through ev_coulomb_count in 36000 steps of 0.1 s. */
  double s = 1;
  for (int i = 0; i < 36000; i++) s = ev_coulomb_count(&v, s, 65, 0.1);
  CLOSE(s, 0, 1e-9);
}

/* ------------------------------------------------------------ whole cycles */

typedef struct {
  double v, a;           /* speed and acceleration at the sample */
} sample;

/* A synthetic cycle at dt: 0 -> 20 m/s at 1 m/s^2, 60 s cruise, 20 m/s -> 0
 * at -1 m/s^2, 10 s standstill; then a harsh stop from 20 m/s at -4 m/s^2
 * that passes the motor's braking limit. */
static sample cycle(int k, double dt)
{
  double t = k * dt;
  sample s;
  if (t < 20)       { s.v = t;                 s.a = 1; }
  else if (t < 80)  { s.v = 20;                s.a = 0; }
  else if (t < 100) { s.v = 20 - (t - 80);     s.a = -1; }
  else if (t < 110) { s.v = 0;                 s.a = 0; }
  else if (t < 130) { s.v = (t - 110);         s.a = 1; }
  else if (t < 135) { s.v = 20 - 4 * (t - 130); s.a = -4; }
  else              { s.v = 0;                 s.a = 0; }
  return s;
}

static void test_energy_balance(ev_regen regen, int with_map, const ev_vehicle *mapped)
{
  ev_vehicle v;
  if (with_map) v = *mapped; else ev_fixture_leaf(&v);
  const double dt = 0.01;
  const int n = 14000;                  /* 140 s */
  ev_state st;
  ev_out o;
  ev_state_init(&st, 0.9);
  double wheel = 0, road = 0, kin = 0, vti = 0, sum_i = 0;
  double motor_in = 0;                    /* sum P_req - aux */
  for (int k = 0; k < n; k++) {
    sample s = cycle(k, dt);
    ev_input in = { s.v, s.a, 0, dt, 0.5, 269 };
    unsigned f = ev_step(&v, regen, &in, &st, &o);
    ASSERT(!(f & (EV_FLAG_BAD_INPUT | EV_FLAG_POWER_CLAMPED)));
    wheel += o.force_n * s.v * dt;
    road += (120.8046 + 0.40075 * s.v * s.v) * s.v * dt;   /* F_rr + F_ad */
    kin += 2061.38217 * s.a * s.v * dt;
    vti += o.voltage_v * o.current_a * dt;
    sum_i += (o.current_a > 0 ? 1 : 0.97) * o.current_a * dt;
    motor_in += (o.power_w - 269) * dt;
  }
  /* Identities (rounding only). */
  ASSERT(st.n_steps == (unsigned long)n);
  CLOSE(st.time_s, n * dt, 1e-9);
  RCLOSE(st.e_battery_j, st.e_supplied_j - st.e_regenerated_j, 1e-12);
  RCLOSE(st.e_battery_j, vti, 1e-12);
  RCLOSE(st.e_request_j, st.e_battery_j + st.e_unmet_j, 1e-9);  /* Vt I = P_req */
  CLOSE(st.e_unmet_j, 0, 0);
  CLOSE(st.e_accessory_j, 269 * n * dt, 1e-6);
  CLOSE(st.soc, 0.9 - sum_i / (3600 * 65), 1e-12);
  /* eq 3 and 15-17: the wheel-side books add up to sum F_te v dt, except the
   * traction cut at tau_max, which only the harsh stop could hit (it does
   * not: traction here is at most 1 m/s^2). */
  ASSERT(st.n_torque_limited == 0);
  RCLOSE(st.e_traction_j - st.e_regen_j - st.e_mech_brake_j, wheel, 1e-9);
  /* Over a cycle that ends where it began (at rest, flat), the wheel work is
   * what rolling and drag dissipate plus the kinetic term, which cancels up
   * to the rectangle rule: a ramp of |a| over dv = 20 m/s sampled on the
   * left sums a v dt = +-200 - |a| dt dv / 2, i.e. an error of 0.1 for
   * each 1 m/s^2 ramp (3 of them) and 0.4 for the 4 m/s^2 stop: -0.7 m^2/s^2,
   * times m_e = 2061.38217 kg = -1442.9675 J. */
  RCLOSE(wheel, road + kin, 1e-9);
  CLOSE(kin, -1442.9675, 1e-3);
  /* Strategy-specific splits. */
  if (regen == EV_REGEN_NONE) {
    CLOSE(st.e_regen_j, 0, 0);
    CLOSE(st.e_regenerated_j, 0, 0);
    ASSERT(st.e_mech_brake_j > 0);
  } else if (regen == EV_REGEN_FULL) {
    /* Only the -4 m/s^2 stop passes tau_min: mechanical energy appears, but
     * is smaller than the regenerated one. */
    ASSERT(st.e_mech_brake_j > 0 && st.e_mech_brake_j < st.e_regen_j);
    ASSERT(st.e_regenerated_j > 0);
  } else {
    ASSERT(st.e_regen_j > 0 && st.e_regen_j < st.e_mech_brake_j);
  }
  /* Physically sensible: the battery supplies more than the wheels take;
   * it gets back less than the wheels gave; the motor's electric energy is
   * within eta_m's range of its shaft energy, which by eq 15/17 is
   * E_traction / eta_t (out) and E_regen * eta_t (in). */
  ASSERT(st.e_supplied_j > st.e_traction_j);
  ASSERT(st.e_regenerated_j < st.e_regen_j || regen == EV_REGEN_NONE);
  double shaft_out = st.e_traction_j / 0.83, shaft_in = st.e_regen_j * 0.83;
  double lo = shaft_out / 0.95 - shaft_in * 0.95, hi = shaft_out / 0.85 - shaft_in * 0.85;
  ASSERT(motor_in >= lo - 1e-6 && motor_in <= hi + 1e-6);
  if (!with_map) RCLOSE(motor_in, shaft_out / 0.9 - shaft_in * 0.9, 1e-9);
  ASSERT(st.e_resistive_j > 0 && st.e_resistive_j < 0.05 * st.e_supplied_j);
  /* Distance: 2 * 200 m ramps + 1200 m cruise + 200 m ramp + 50 m stop
   * = 1850 m (rectangle rule: within a few dt * 20 m/s). */
  CLOSE(st.distance_m, 1850, 1.0);
}

/* Coast-down: on a flat road with no torque, (m + m_I) dv/dt = -(F_rr + c v^2),
 * c = rho A C_d / 2 = 0.40075.  With k = sqrt(c / F_rr), w = sqrt(c F_rr) / m_e:
 * v(t) = tan(atan(k v0) - w t) / k.  Along it F_te must vanish. */
static void test_coast_down(void)
{
  ev_vehicle v;
  ev_wheel_out w;
  ev_fixture_leaf(&v);
  /* a at 20 m/s: -(120.8046 + 160.3) / 2061.38217 = -0.136367 m/s^2 */
  ev_wheel_gear(&v, 20, -0.136367, 0, &w);
  CLOSE(w.f_te_n, 0, 2061.4 * 1e-6);
  const double c = 0.40075, frr = 120.8046, me = 2061.38217;
  const double k = sqrt(c / frr), om = sqrt(c * frr) / me, v0 = 30;
  double tstop = atan(k * v0) / om;          /* ~ 280 s from 30 m/s */
  ASSERT(tstop > 200 && tstop < 400);
  for (double t = 0; t < tstop; t += tstop / 50) {
    double x = atan(k * v0) - om * t;
    double vt = tan(x) / k;
    double at = -(om / k) / (cos(x) * cos(x));   /* dv/dt */
    ev_wheel_gear(&v, vt, at, 0, &w);
    CLOSE(w.f_te_n, 0, 1e-3);                    /* rounding of m_e etc. */
    ev_driver_out d;
    ev_power_driver(&v, EV_REGEN_FULL, 0, &w, 269, &d);
    CLOSE(d.power_w, 269, 1e-2);
  }
}

/* Constant speed on +-5 %: a = 0, F_te = F_rr cos + F_ad + m g sin.
 * 15 m/s: F_ad = 0.40075 * 225 = 90.16875; F_rr = 120.6539; F_hc = 861.8134
 * Uphill F = 1072.6360 N, tau_g = 1072.636 * 0.309 / 7.937 / 0.83 = 50.31256,
 * omega = 15 * 7.937 / 0.309 = 385.29126, P = F v / (eta_t eta_m) + P_acc =
 * 16089.54 / 0.747 + 269 = 21538.88 + 269 = 21807.88 W.
 * Downhill F = 120.6539 + 90.16875 - 861.8134 = -650.99078 N,
 * tau_g = -650.99078 * 0.309 / 7.937 * 0.83 = -21.03561, P = F v eta_t eta_m
 * + P_acc = -9764.862 * 0.747 + 269 = -7294.352 + 269 = -7025.352 W. */
static void test_hill(void)
{
  ev_vehicle v;
  ev_state st;
  ev_out o;
  ev_fixture_leaf(&v);
  ev_state_init(&st, 0.8);
  ev_input up = { 15, 0, 5, 0.1, 0, 269 };
  ev_step(&v, EV_REGEN_FULL, &up, &st, &o);
  CLOSE(o.force_n, 1072.6360, 1e-4);
  CLOSE(o.torque_gearbox_nm, 50.31256, 1e-5);
  CLOSE(o.omega_rad_s, 385.29126, 1e-5);
  CLOSE(o.power_w, 21807.88, 1e-2);
  CLOSE(o.soc, 0.8, 0);
  ASSERT(st.soc < 0.8);
  ev_input down = { 15, 0, -5, 0.1, 0, 269 };
  ev_step(&v, EV_REGEN_FULL, &down, &st, &o);
  CLOSE(o.force_n, -650.99078, 1e-4);
  CLOSE(o.torque_gearbox_nm, -21.03561, 1e-5);
  CLOSE(o.power_w, -7025.352, 1e-2);
  ASSERT(o.current_a < 0);
}

/* ------------------------------------------------------------ efficiency map */

static void test_map(void)
{
  ev_vehicle v;
  ev_fixture_leaf(&v);
  v.has_map = 1;
  v.efficiency = -1;               /* unused with a map: must not be checked */
  /* A bilinear function is reproduced exactly by bilinear interpolation:
   * eff = 0.8 + 2e-4 t + 5e-6 s + 1e-9 t s on an uneven grid (<= 0.911). */
  static const double tq[4] = { 0, 50, 120, 280 };
  static const double sp[5] = { 0, 1000, 2500, 6000, 10390 };
  v.map.n_torque = 4; v.map.n_rpm = 5;
  for (int i = 0; i < 4; i++) v.map.torque_nm[i] = tq[i];
  for (int j = 0; j < 5; j++) v.map.rpm[j] = sp[j];
#define F(t, s) (0.8 + 2e-4 * (t) + 5e-6 * (s) + 1e-9 * (t) * (s))
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 5; j++) v.map.eff[i][j] = F(tq[i], sp[j]);
  ASSERT(ev_vehicle_check(&v) == EV_CHECK_OK);
  CLOSE(ev_motor_efficiency(&v, 50, 2500), F(50, 2500), 1e-15);      /* grid point */
  CLOSE(ev_motor_efficiency(&v, 85, 1750), F(85, 1750), 1e-12);      /* interior */
  CLOSE(ev_motor_efficiency(&v, 200, 8000), F(200, 8000), 1e-12);
  CLOSE(ev_motor_efficiency(&v, -85, -1750), F(85, 1750), 1e-12);    /* |t|, |rpm| */
  CLOSE(ev_motor_efficiency(&v, 400, 20000), F(280, 10390), 1e-12);  /* clamped */
  CLOSE(ev_motor_efficiency(&v, 400, 3000), F(280, 3000), 1e-12);
#undef F
  /* Midpoint of one cell = mean of its corners, with a non-bilinear cell. */
  v.map.eff[1][1] = 0.90; v.map.eff[1][2] = 0.94;
  v.map.eff[2][1] = 0.86; v.map.eff[2][2] = 0.88;
  CLOSE(ev_motor_efficiency(&v, 85, 1750), (0.90 + 0.94 + 0.86 + 0.88) / 4, 1e-12);
  /* Along an edge of the cell: linear between its two corners. */
  CLOSE(ev_motor_efficiency(&v, 50, 1000 + 0.25 * 1500), 0.90 + 0.25 * 0.04, 1e-12);
  /* The driver uses the map at (tau_req, rpm): 50 N m at 20 m/s (4905.68
   * rpm) is a grid torque; between rpm 2500 and 6000 linear in rpm. */
  ev_wheel_out w = at_torque(&v, 50);
  ev_driver_out d;
  ev_power_driver(&v, EV_REGEN_FULL, 0, &w, 0, &d);
  double u = (w.rpm - 2500) / 3500;
  CLOSE(d.motor_efficiency, v.map.eff[1][2] + u * (v.map.eff[1][3] - v.map.eff[1][2]), 1e-12);
  CLOSE(d.power_w, 50 * w.omega_rad_s / d.motor_efficiency, 1e-9);
}

/* The shipped map meets its own description: passes the check, spans
 * 0-280 N m and 0-10390 rpm, stays in [0.85, 0.95], low at low torque and
 * low speed, best in the middle. */
static void test_shipped_map(ev_vehicle *v)
{
  ev_fixture_leaf(v);
  ASSERT(ev_fixture_map("models/leaf2011_motor.csv", v) == 0);
  ASSERT(ev_vehicle_check(v) == EV_CHECK_OK);
  ASSERT(v->map.torque_nm[0] == 0 && v->map.torque_nm[v->map.n_torque - 1] == 280);
  ASSERT(v->map.rpm[0] == 0 && v->map.rpm[v->map.n_rpm - 1] == 10390);
  double lo = 1, hi = 0;
  for (int i = 0; i < v->map.n_torque; i++)
    for (int j = 0; j < v->map.n_rpm; j++) {
      lo = fmin(lo, v->map.eff[i][j]);
      hi = fmax(hi, v->map.eff[i][j]);
    }
  ASSERT(lo >= 0.85 && hi <= 0.95 && hi >= 0.94);
  ASSERT(ev_motor_efficiency(v, 5, 100) < 0.86);
  ASSERT(ev_motor_efficiency(v, 150, 6000) > 0.94);
  ASSERT(ev_motor_efficiency(v, 150, 6000) > ev_motor_efficiency(v, 150, 500));
  ASSERT(ev_motor_efficiency(v, 150, 6000) > ev_motor_efficiency(v, 15, 6000));
}

/* ------------------------------------------------------------ checks, names */

static void test_checks(void)
{
  ev_vehicle v;
  ev_check all[EV_CHECK_COUNT];
#define BREAK(stmt, code) do { ev_fixture_leaf(&v); stmt; ASSERT(ev_vehicle_check(&v) == (code)); } while (0)
  BREAK((void)0, EV_CHECK_OK);
  BREAK(v.mass_kg = 0, EV_CHECK_MASS);
  BREAK(v.mass_kg = DNAN, EV_CHECK_MASS);
  BREAK(v.curb_mass_kg = 2000, EV_CHECK_CURB_MASS);
  BREAK(v.drag_coefficient = -0.1, EV_CHECK_DRAG);
  BREAK(v.transmission_efficiency = 1.01, EV_CHECK_TRANS_EFF);
  BREAK(v.transmission_efficiency = 0, EV_CHECK_TRANS_EFF);
  BREAK(v.accessory_power_w = DINF, EV_CHECK_ACCESSORY);
  BREAK(v.max_torque_nm = -5, EV_CHECK_MAX_TORQUE);
  BREAK(v.min_torque_nm = 0, EV_CHECK_MIN_TORQUE);
  BREAK(v.efficiency = 0, EV_CHECK_EFFICIENCY);
  BREAK(v.k[3] = DNAN, EV_CHECK_K3);
  BREAK(v.capacity_ah = 0, EV_CHECK_CAPACITY);
  BREAK(v.charge_efficiency = 2, EV_CHECK_CHARGE_EFF);
  BREAK(v.n_soc = 0, EV_CHECK_SOC_COUNT);
  BREAK(v.n_soc = EV_SOC_MAX + 1, EV_CHECK_SOC_COUNT);
  BREAK(v.soc_points[4] = 0.35, EV_CHECK_SOC_POINTS);
  BREAK(v.soc_points[9] = 1.2, EV_CHECK_SOC_POINTS);
  BREAK(v.soc_points[0] = 0, EV_CHECK_SOC_POINTS);
  BREAK(v.r_discharge_ohm[3] = 0, EV_CHECK_R_DISCHARGE);
  BREAK(v.r_charge_ohm[9] = -0.01, EV_CHECK_R_CHARGE);
  BREAK(v.gravity_m_s2 = 0, EV_CHECK_GRAVITY);
  BREAK((v.has_map = 1, v.map.n_torque = 1, v.map.n_rpm = 5), EV_CHECK_MAP_SIZE);
  BREAK((v.has_map = 1, v.map.n_torque = 2, v.map.n_rpm = 2, v.map.eff[0][0] = 0.9,
         v.map.eff[0][1] = 0.9, v.map.eff[1][0] = 0.9, v.map.eff[1][1] = 0.9,
         v.map.rpm[1] = 100), EV_CHECK_MAP_TORQUE);    /* torques 0, 0 */
  BREAK((v.has_map = 1, v.map.n_torque = 2, v.map.n_rpm = 2, v.map.eff[0][0] = 0.9,
         v.map.eff[0][1] = 0.9, v.map.eff[1][0] = 95, v.map.eff[1][1] = 0.9,
         v.map.rpm[1] = 100, v.map.torque_nm[1] = 10), EV_CHECK_MAP_VALUE);
  /* physical ranges (issue 15 #12): finite is not enough */
  BREAK(v.gear_ratio = 1e300, EV_CHECK_GEAR_RATIO);
  BREAK(v.capacity_ah = 1e-300, EV_CHECK_CAPACITY);
  BREAK(v.efficiency = 1e-300, EV_CHECK_EFFICIENCY);
  BREAK(v.mass_kg = 1e7, EV_CHECK_MASS);
  BREAK(v.r_charge_ohm[2] = 1e-300, EV_CHECK_R_CHARGE);
  BREAK(v.k[0] = 1e5, EV_CHECK_OCV);         /* E_oc(0.5) ~ 1e5 V */
  BREAK(v.k[0] = 2e6, EV_CHECK_K0);
  BREAK(v.gravity_m_s2 = 1e30, EV_CHECK_GRAVITY);
#undef BREAK
  ASSERT(ev_check_info(EV_CHECK_GEAR_RATIO)->is_range);
  ASSERT(ev_check_info(EV_CHECK_GEAR_RATIO)->lo == 0.5 && ev_check_info(EV_CHECK_GEAR_RATIO)->hi == 50);
  ASSERT(strcmp(ev_check_info(EV_CHECK_CAPACITY)->message, "must be between 0.1 and 10000 Ah") == 0);
  ASSERT(!ev_check_info(EV_CHECK_SOC_POINTS)->is_range);
  /* All errors at once, in list order, and the count beyond max. */
  ev_fixture_leaf(&v);
  v.mass_kg = -1; v.k[0] = DNAN; v.gravity_m_s2 = -9.8;
  int n = ev_vehicle_check_all(&v, all, EV_CHECK_COUNT);
  ASSERT(n == 3);
  ASSERT(all[0] == EV_CHECK_MASS && all[1] == EV_CHECK_K0 && all[2] == EV_CHECK_GRAVITY);
  ASSERT(ev_vehicle_check_all(&v, all, 1) == 3 && all[0] == EV_CHECK_MASS);
  /* Descriptions name the INI key and section. */
  ASSERT(strcmp(ev_check_info(EV_CHECK_MASS)->key, "mass_kg") == 0);
  ASSERT(strcmp(ev_check_info(EV_CHECK_MASS)->section, "vehicle") == 0);
  ASSERT(strcmp(ev_check_info(EV_CHECK_R_CHARGE)->key, "r_charge_ohm") == 0);
  ASSERT(strcmp(ev_check_info(EV_CHECK_GRAVITY)->section, "environment") == 0);
  ASSERT(ev_check_info((ev_check)999)->message[0] != 0);
  for (int c = 1; c < EV_CHECK_COUNT; c++)
    ASSERT(ev_check_info((ev_check)c)->key[0] && ev_check_info((ev_check)c)->message[0]);

  ev_regen r;
  ASSERT(ev_regen_parse("fuzzy", &r) == 0 && r == EV_REGEN_FUZZY);
  ASSERT(ev_regen_parse("full", &r) == 0 && r == EV_REGEN_FULL);
  ASSERT(ev_regen_parse("none", &r) == 0 && r == EV_REGEN_NONE);
  ASSERT(ev_regen_parse("ful", &r) == -1 && ev_regen_parse("fully", &r) == -1);
  ASSERT(ev_regen_parse(NULL, &r) == -1);
  ASSERT(strcmp(ev_regen_name(EV_REGEN_NONE), "none") == 0);
  ASSERT(strcmp(ev_regen_name((ev_regen)7), "?") == 0);
}

/* ------------------------------------------------------------ never NaN */

static unsigned long long rng = 88172645463325252ull;

static double rnd(void)    /* xorshift64, uniform in [0, 1) */
{
  rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
  return (rng >> 11) * (1.0 / 9007199254740992.0);
}

/* Mostly plausible values, sometimes extreme or not numbers at all. */
static double wild(double scale)
{
  static const double odd[] = { DNAN, DINF, -DINF, 1e308, -1e308, 0.0,
                                -0.0, 5e-324, -1e-300, 1e20 };
  double u = rnd();
  if (u < 0.25) return odd[(int)(rnd() * 10)];
  return (rnd() * 2 - 1) * scale * (u < 0.5 ? 1000 : 1);
}

static int finite_out(const ev_out *o)
{
  return isfinite(o->torque_gearbox_nm) && isfinite(o->torque_motor_nm) &&
         isfinite(o->torque_mech_nm) && isfinite(o->motor_efficiency) &&
         isfinite(o->power_w) && isfinite(o->current_a) && isfinite(o->voltage_v) &&
         isfinite(o->soc) && isfinite(o->force_n) && isfinite(o->omega_rad_s) &&
         isfinite(o->rpm) && isfinite(o->ocv_v) && isfinite(o->r_ohm);
}

static int finite_state(const ev_state *s)
{
  return isfinite(s->soc) && isfinite(s->time_s) && isfinite(s->distance_m) &&
         isfinite(s->e_traction_j) && isfinite(s->e_mech_brake_j) &&
         isfinite(s->e_regen_j) && isfinite(s->e_supplied_j) &&
         isfinite(s->e_regenerated_j) && isfinite(s->e_battery_j) &&
         isfinite(s->e_request_j) && isfinite(s->e_unmet_j) &&
         isfinite(s->e_accessory_j) && isfinite(s->e_resistive_j);
}

static void test_fuzz(const ev_vehicle *mapped)
{
  ev_vehicle plain;
  ev_fixture_leaf(&plain);
  int bad_out = 0, bad_state = 0;
  unsigned long flagged = 0;
  for (int run = 0; run < 40; run++) {
    const ev_vehicle *v = run & 1 ? mapped : &plain;
    ev_state st;
    ev_state_init(&st, run == 3 ? DNAN : wild(1));
    for (int k = 0; k < 2000; k++) {
      ev_input in = { wild(40), wild(5), wild(20), wild(1), wild(1), wild(2000) };
      ev_out o;
      unsigned f = ev_step(v, (ev_regen)(k % EV_REGEN_COUNT), &in, &st, &o);
      bad_out += !finite_out(&o);
      flagged += (f & EV_FLAG_BAD_INPUT) != 0;
      ASSERT(o.flags == f);
    }
    bad_state += !finite_state(&st);
    ASSERT(st.n_bad_inputs <= st.n_steps);
  }
  ASSERT(bad_out == 0);
  ASSERT(bad_state == 0);
  ASSERT(flagged > 0);
  /* The rule itself: NaN is read as 0 and counted; out of range is clamped. */
  ev_state a, b;
  ev_out oa, ob;
  ev_state_init(&a, 0.5);
  ev_state_init(&b, 0.5);
  ev_input nan_in = { DNAN, 1, 0, 0.1, 0.5, 269 }, zero_in = { 0, 1, 0, 0.1, 0.5, 269 };
  ASSERT(ev_step(&plain, EV_REGEN_FUZZY, &nan_in, &a, &oa) & EV_FLAG_BAD_INPUT);
  ASSERT(!(ev_step(&plain, EV_REGEN_FUZZY, &zero_in, &b, &ob) & EV_FLAG_BAD_INPUT));
  CLOSE(oa.current_a, ob.current_a, 0);
  ASSERT(a.n_bad_inputs == 1 && b.n_bad_inputs == 0);
  ev_input fast = { 1e9, 0, 0, 0.1, 0, 269 }, cap = { EV_SPEED_MAX, 0, 0, 0.1, 0, 269 };
  ev_step(&plain, EV_REGEN_FULL, &fast, &a, &oa);
  ev_step(&plain, EV_REGEN_FULL, &cap, &b, &ob);
  CLOSE(oa.force_n, ob.force_n, 0);
  ASSERT(a.n_bad_inputs == 2 && b.n_bad_inputs == 0);
  /* A NaN beta matters only to the fuzzy strategy. */
  ev_input nb = { 10, -1, 0, 0.1, DNAN, 269 };
  ASSERT(!(ev_step(&plain, EV_REGEN_FULL, &nb, &a, NULL) & EV_FLAG_BAD_INPUT));
  ASSERT(ev_step(&plain, EV_REGEN_FUZZY, &nb, &a, &oa) & EV_FLAG_BAD_INPUT);
  CLOSE(oa.torque_motor_nm, 0, 0);
}

int main(void)
{
  static ev_vehicle mapped;        /* 9 KB: keep it off the stack */
  test_wheel_gear();
  test_power_driver();
  test_battery();
  test_coast_down();
  test_hill();
  test_map();
  test_shipped_map(&mapped);
  test_checks();
  for (int r = 0; r < EV_REGEN_COUNT; r++) {
    test_energy_balance((ev_regen)r, 0, &mapped);
    test_energy_balance((ev_regen)r, 1, &mapped);
  }
  test_fuzz(&mapped);
  return check_summary("ev_test");
}
