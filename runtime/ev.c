/* ev.c: the EV model of Maia et al. (2015), section 3 (see ev.h).
 *
 * Straight transcriptions of eq 1-12 and 15-20, one function per subsystem,
 * plus ev_step, which is the only place that sanitizes inputs: the
 * subsystem functions are plain formulas for finite arguments, so a test
 * can check each against hand-computed values without the guards in the
 * way.  Freestanding: libm only (atan, sin, cos, sqrt, log).
 */
#include <math.h>
#include "ev.h"
#include "ev_eq.h"

/* ------------------------------------------------------------ strategies */

static const char *const regen_names[] = {
#define EV_X(e, s) s,
  EV_REGEN_LIST(EV_X)
#undef EV_X
};

const char *ev_regen_name(ev_regen r)
{
  return (unsigned)r < EV_REGEN_COUNT ? regen_names[r] : "?";
}

/* No <string.h>: strcmp is not in the freestanding headers. */
static int same_string(const char *a, const char *b)
{
  while (*a && *a == *b) a++, b++;
  return *a == *b;
}

int ev_regen_parse(const char *name, ev_regen *out)
{
  for (int i = 0; i < EV_REGEN_COUNT; i++)
    if (name && same_string(name, regen_names[i])) {
      *out = (ev_regen)i;
      return 0;
    }
  return -1;
}

/* ------------------------------------------------------------ vehicle check */

static const ev_check_desc check_descs[] = {
#define EV_R(e, sec, key, lo, hi, unit) \
  { sec, key, "must be between " #lo " and " #hi unit, 1, lo, hi },
#define EV_S(e, sec, key, msg) { sec, key, msg, 0, 0, 0 },
  EV_CHECK_LIST(EV_R, EV_S)
#undef EV_R
#undef EV_S
};

static const ev_check_desc check_unknown = { "", "", "is not a known check", 0, 0, 0 };

const ev_check_desc *ev_check_info(ev_check c)
{
  return (unsigned)c < EV_CHECK_COUNT ? &check_descs[c] : &check_unknown;
}

static int finite(double x) { return isfinite(x); }

/* Is x within check c's range (an R entry of EV_CHECK_LIST)? */
static int in_range(ev_check c, double x)
{
  return x >= check_descs[c].lo && x <= check_descs[c].hi;
}

static int all_in_range(ev_check c, const double *x, int n)
{
  for (int i = 0; i < n; i++)
    if (!in_range(c, x[i])) return 0;
  return 1;
}

/* Strictly ascending, finite, within [lo, hi]. */
static int ascending(const double *x, int n, double lo, double hi)
{
  for (int i = 0; i < n; i++) {
    if (!finite(x[i]) || x[i] < lo || x[i] > hi) return 0;
    if (i > 0 && !(x[i] > x[i - 1])) return 0;
  }
  return 1;
}

/* The four checks of a map, from the first (MAP_SIZE or MAP_REGEN_SIZE). */
static void check_map(const ev_eff_map *m, unsigned char *bad4)
{
  if (m->n_torque < 2 || m->n_torque > EV_MAP_MAX || m->n_rpm < 2 || m->n_rpm > EV_MAP_MAX) {
    bad4[0] = 1;
    return;
  }
  bad4[1] = !ascending(m->torque_nm, m->n_torque, 0, 100000);
  bad4[2] = !ascending(m->rpm, m->n_rpm, 0, 100000);
  for (int i = 0; i < m->n_torque; i++)
    for (int j = 0; j < m->n_rpm; j++)
      if (!(m->eff[i][j] >= 0.01 && m->eff[i][j] <= 1)) bad4[3] = 1;
}

/* One flag per check; index EV_CHECK_OK unused.  A NaN is outside every
 * range. */
static void check_flags(const ev_vehicle *v, unsigned char bad[EV_CHECK_COUNT])
{
  for (int i = 0; i < EV_CHECK_COUNT; i++) bad[i] = 0;
  bad[EV_CHECK_MASS] = !in_range(EV_CHECK_MASS, v->mass_kg);
  bad[EV_CHECK_CURB_MASS] = !(v->curb_mass_kg >= 50 && finite(v->curb_mass_kg)) ||
                            (in_range(EV_CHECK_MASS, v->mass_kg) && v->curb_mass_kg > v->mass_kg);
  bad[EV_CHECK_FRONTAL_AREA] = !in_range(EV_CHECK_FRONTAL_AREA, v->frontal_area_m2);
  bad[EV_CHECK_DRAG] = !in_range(EV_CHECK_DRAG, v->drag_coefficient);
  bad[EV_CHECK_ROLLING] = !in_range(EV_CHECK_ROLLING, v->rolling_resistance);
  bad[EV_CHECK_WHEEL_RADIUS] = !in_range(EV_CHECK_WHEEL_RADIUS, v->wheel_radius_m);
  bad[EV_CHECK_GEAR_RATIO] = !in_range(EV_CHECK_GEAR_RATIO, v->gear_ratio);
  bad[EV_CHECK_TRANS_EFF] = !in_range(EV_CHECK_TRANS_EFF, v->transmission_efficiency);
  bad[EV_CHECK_ACCESSORY] = !in_range(EV_CHECK_ACCESSORY, v->accessory_power_w);
  bad[EV_CHECK_MAX_TORQUE] = !in_range(EV_CHECK_MAX_TORQUE, v->max_torque_nm);
  bad[EV_CHECK_MIN_TORQUE] = !in_range(EV_CHECK_MIN_TORQUE, v->min_torque_nm);
  if (!v->has_map)
    bad[EV_CHECK_EFFICIENCY] = !in_range(EV_CHECK_EFFICIENCY, v->efficiency);
  else
    check_map(&v->map, &bad[EV_CHECK_MAP_SIZE]);
  for (int i = 0; i < 5; i++)
    bad[EV_CHECK_K0 + i] = !in_range((ev_check)(EV_CHECK_K0 + i), v->k[i]);
  if (!(bad[EV_CHECK_K0] | bad[EV_CHECK_K1] | bad[EV_CHECK_K2] | bad[EV_CHECK_K3] |
        bad[EV_CHECK_K4])) {
    double e = ev_ocv(v, 0.5);
    bad[EV_CHECK_OCV] = !(e >= 1 && e <= 2000);
  }
  bad[EV_CHECK_CAPACITY] = !in_range(EV_CHECK_CAPACITY, v->capacity_ah);
  bad[EV_CHECK_CHARGE_EFF] = !in_range(EV_CHECK_CHARGE_EFF, v->charge_efficiency);
  if (v->n_soc < 1 || v->n_soc > EV_SOC_MAX) {
    bad[EV_CHECK_SOC_COUNT] = 1;
  } else {
    /* ascending() allows 0; the edges must be above it. */
    bad[EV_CHECK_SOC_POINTS] = !ascending(v->soc_points, v->n_soc, 0, 1) ||
                               !(v->soc_points[0] > 0);
    bad[EV_CHECK_R_DISCHARGE] = !all_in_range(EV_CHECK_R_DISCHARGE, v->r_discharge_ohm, v->n_soc);
    bad[EV_CHECK_R_CHARGE] = !all_in_range(EV_CHECK_R_CHARGE, v->r_charge_ohm, v->n_soc);
  }
  bad[EV_CHECK_AIR_DENSITY] = !in_range(EV_CHECK_AIR_DENSITY, v->air_density_kg_m3);
  bad[EV_CHECK_GRAVITY] = !in_range(EV_CHECK_GRAVITY, v->gravity_m_s2);
  /* the extensions: 0 (unset) is in every range but the scale's */
  if (v->has_map_regen) check_map(&v->map_regen, &bad[EV_CHECK_MAP_REGEN_SIZE]);
  bad[EV_CHECK_EFF_SCALE] = !(v->efficiency_scale == 0 ||
                              (v->efficiency_scale >= 0.5 && v->efficiency_scale <= 1.5));
  /* in EV_CHECK_LIST order, ACC_TEMP .. GRADE_OFFSET */
  const double ext[] = { v->acc_temp_coeff_w_per_k, v->acc_warmup_w_per_k, v->acc_set_point_c,
                         v->acc_warmup_s, v->regen_cutoff_kmh, v->regen_ramp_kmh,
                         v->regen_power_cap_w, v->regen_cold_max_w, v->regen_cold_c,
                         v->regen_cold_w_per_k, v->drive_cold_n_per_k, v->drive_warm_c,
                         v->drive_warmup_s, v->tyre_cold_per_k, v->tyre_warm_c, v->tyre_warmup_m,
                         v->r_temp_b_k, v->r_ref_c, v->grade_offset_pct };
  for (int c = EV_CHECK_ACC_TEMP; c <= EV_CHECK_GRADE_OFFSET; c++)
    bad[c] = !in_range((ev_check)c, ext[c - EV_CHECK_ACC_TEMP]);
}

int ev_vehicle_check_all(const ev_vehicle *veh, ev_check *out, int max)
{
  unsigned char bad[EV_CHECK_COUNT];
  int n = 0;
  check_flags(veh, bad);
  for (int i = 1; i < EV_CHECK_COUNT; i++)
    if (bad[i]) {
      if (n < max) out[n] = (ev_check)i;
      n++;
    }
  return n;
}

ev_check ev_vehicle_check(const ev_vehicle *veh)
{
  ev_check first = EV_CHECK_OK;
  ev_vehicle_check_all(veh, &first, 1);
  return first;
}

/* ------------------------------------------------------------ Wheel & Gear */

double ev_inertial_mass(const ev_vehicle *veh)
{
  double g = veh->gear_ratio;
  return veh->curb_mass_kg * (0.04 + 0.0025 * g * g);
}

double ev_grade_angle(double grade_pct) { return atan(grade_pct / 100.0); }

double ev_accel_g(const ev_vehicle *veh, double accel_ms2)
{
  return accel_ms2 / veh->gravity_m_s2;
}

void ev_wheel_gear(const ev_vehicle *veh, double v_ms, double a_ms2,
                   double grade_pct, ev_wheel_out *out)
{
  double m = veh->mass_kg, g = veh->gravity_m_s2;
  double alpha = ev_grade_angle(grade_pct), gc = g * cos(alpha), gs = g * sin(alpha);
  double ad = 0.5 * veh->air_density_kg_m3 * v_ms * v_ms;
  double cda = veh->frontal_area_m2 * veh->drag_coefficient, mtot = m + ev_inertial_mass(veh);
  out->alpha_rad = alpha;
  out->f_rr_n = veh->rolling_resistance * m * gc;
  out->f_ad_n = cda * ad;
  out->f_hc_n = m * gs;
  out->f_la_n = mtot * a_ms2;
  out->f_te_n = ev_eq1(veh->rolling_resistance * m, cda, m, mtot, gc, gs, ad, a_ms2);
  out->torque_gearbox_nm = ev_eq3(out->f_te_n, veh->wheel_radius_m / veh->gear_ratio,
                                  veh->transmission_efficiency);
  out->omega_rad_s = v_ms * veh->gear_ratio / veh->wheel_radius_m;
  out->rpm = out->omega_rad_s * EV_RPM_PER_RAD_S;
}

/* ------------------------------------------------------------ Power Driver */

double ev_motor_efficiency(const ev_vehicle *veh, double torque_nm, double rpm)
{
  int j;
  double w, eta = veh->efficiency, es = veh->efficiency_scale;
  const ev_eff_map *m = torque_nm < 0 && veh->has_map_regen ? &veh->map_regen
                        : veh->has_map ? &veh->map : 0;
  if (m) {
    ev_map_rpm(m, rpm, &j, &w);
    eta = ev_map_eff(m, torque_nm, j, w, 0);
  }
  if (es > 0 && es != 1) {
    eta *= es;
    if (eta > 1) eta = 1;
  }
  return eta;
}

double ev_regen_beta(ev_regen regen, double beta)
{
  return regen == EV_REGEN_FULL ? 1 : regen == EV_REGEN_FUZZY ? beta : 0;
}

void ev_power_driver(const ev_vehicle *veh, ev_regen regen, double beta,
                     const ev_wheel_out *wheel, double aux_w,
                     ev_driver_out *out)
{
  /* Tq Limit+: torque beyond tau_max is not delivered (in the paper the
   * vehicle then falls behind the cycle; here the trip is a log, so the
   * cut is only flagged).  Tq Limit-: the strategy picks the electric
   * share, then the motor's braking limit holds (eq 4 after 5). */
  double tg = wheel->torque_gearbox_nm;
  double req = ev_eq45(tg, ev_regen_beta(regen, beta), veh->max_torque_nm,
                       veh->min_torque_nm, &out->torque_limited);
  out->torque_req_nm = req;
  out->torque_mech_nm = ev_eq6(tg, req);
  out->motor_efficiency = ev_motor_efficiency(veh, req, wheel->rpm);
  out->power_w = ev_eq7(req, wheel->omega_rad_s, out->motor_efficiency) + aux_w;
}

/* ------------------------------------------------------------ Energy Storage */

double ev_ocv(const ev_vehicle *veh, double soc)
{
  double s = ev_clamp(soc, EV_SOC_EPS, 1 - EV_SOC_EPS);
  const double *k = veh->k;
  return k[0] - k[1] / s - k[2] * s + k[3] * log(s) + k[4] * log(1 - s);
}

double ev_resistance(const ev_vehicle *veh, double soc, int charging)
{
  int i = 0, n = veh->n_soc;
  while (i < n - 1 && !(soc <= veh->soc_points[i])) i++;
  return charging ? veh->r_charge_ohm[i] : veh->r_discharge_ohm[i];
}

void ev_battery_current(double ocv_v, double r_ohm, double power_w,
                        ev_battery_out *out)
{
  double e = ocv_v, r = r_ohm;
  double disc = e * e - 4 * r * power_w;
  double i;
  out->clamped = 0;
  if (power_w > 0 && e <= 0) {
    i = 0;
    out->clamped = 1;
  } else if (disc < 0) {
    i = e / (2 * r);                  /* maximum power point: V_t = E/2 */
    out->clamped = 1;
  } else {
    double den = e + sqrt(disc);
    /* den > 0 here: for P > 0, e > 0; for P < 0, sqrt(disc) > |e|. */
    i = den > 0 ? 2 * power_w / den : 0;
  }
  out->current_a = i;
  out->ocv_v = e;
  out->r_ohm = r;
  out->voltage_v = e - r * i;          /* eq 8 */
  out->power_w = out->voltage_v * i;
}

void ev_battery_solve(const ev_vehicle *veh, double soc, double power_w,
                      ev_battery_out *out)
{
  /* R+ for discharge and R- for charge: eq 8 and the least squares of
   * section 3.3, not the swapped labels of eq 11 (see ev.h). */
  ev_battery_current(ev_ocv(veh, soc), ev_resistance(veh, soc, power_w < 0),
                     power_w, out);
}

double ev_coulomb_count(const ev_vehicle *veh, double soc, double current_a,
                        double dt_s)
{
  return ev_eq12(soc, current_a, dt_s, veh->capacity_ah, veh->charge_efficiency);
}

double ev_charge_limit(double soc, double dt_s, double capacity_ah, double charge_eff)
{
  if (!(dt_s > 0)) return -HUGE_VAL;
  if (!(soc < 1)) return 0;
  return -(1 - soc) * 3600.0 * capacity_ah / (charge_eff * dt_s);
}

int ev_battery_full(ev_battery_out *out, double i_min)
{
  if (!(out->current_a < i_min)) return 0;
  out->current_a = i_min;
  out->voltage_v = out->ocv_v - out->r_ohm * i_min;
  out->power_w = out->voltage_v * i_min;
  return 1;
}

/* ------------------------------------------------------------ one sample */

void ev_state_init(ev_state *st, double soc0)
{
  ev_state z = {0};
  *st = z;
  st->soc = isfinite(soc0) ? soc0 : 0;
}
