/* effects.c: the effect library of `evsim gap` and `evsim synth`, and the
 * fast simulation kernel the effects act inside.
 *
 * Each candidate effect is a small parametric change INSIDE the paper's
 * model (runtime/ev.h), not a curve fitted to the residual: an extra
 * accessory load enters P_acc of eq 7, extra mass enters m_v of eq 1, a
 * regeneration cutoff scales the braking torque of eq 5, and so on.  The
 * same kernel simulates the baseline (all effects neutral), the fits, and
 * the synthetic logs, so injection and recovery use one definition.
 *
 * The kernel is ev_wheel_gear + ev_power_driver + ev_battery_solve +
 * ev_coulomb_count rewritten for speed, in two stages:
 *   drive:   per-sample kinematics (precomputed once per trip: g cos(alpha),
 *            g sin(alpha), rho v^2 / 2, omega) -> motor electrical power;
 *   battery: motor power + accessories -> current, voltage, SOC.
 * A battery-side effect (accessories, resistance, capacity) re-runs only
 * the battery stage.  At neutral effects the kernel reproduces ev_step to
 * rounding (tests/gap_unit.sh checks it); the one approximation is E_oc
 * of eq 10, read from a cubic Hermite table (error below 1e-9 V on the
 * table's range, exact outside it) because two logs per sample dominated
 * the cost.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "evsim.h"

const gap_effect_info gap_effects[GAP_EFFECT_COUNT] = {
  [GAP_E_AUX_LOAD] = { "aux_load", GAP_STAGE_AUX, 1, { "power_w", 0 },
    "extra constant accessory power" },
  [GAP_E_AUX_TEMP] = { "aux_temperature", GAP_STAGE_AUX, 2,
    { "w_per_degc", "warmup_w_per_degc" },
    "accessory power per degC of ambient below the set point, steady plus a cabin "
    "warm-up that decays from the log's start" },
  [GAP_E_REGEN_CUTOFF] = { "regen_cutoff_speed", GAP_STAGE_DRIVE, 2,
    { "speed_kmh", "ramp_kmh" },
    "no regeneration below a speed, full above it plus a linear ramp" },
  [GAP_E_REGEN_CAP] = { "regen_power_cap", GAP_STAGE_DRIVE, 1, { "power_w", 0 },
    "maximum regenerative electrical power" },
  [GAP_E_MASS] = { "mass", GAP_STAGE_DRIVE, 1, { "extra_kg", 0 },
    "extra vehicle mass (load, passengers)" },
  [GAP_E_ROLLING] = { "rolling_resistance", GAP_STAGE_DRIVE, 1, { "scale", 0 },
    "rolling resistance coefficient scale" },
  [GAP_E_DRAG] = { "drag", GAP_STAGE_DRIVE, 1, { "scale", 0 },
    "Cd*A scale" },
  [GAP_E_GRADE] = { "grade_offset", GAP_STAGE_DRIVE, 1, { "offset_pct", 0 },
    "constant road grade bias" },
  [GAP_E_TIME_LAG] = { "time_lag", GAP_STAGE_LAG, 1, { "lag_s", 0 },
    "current channel delayed against speed" },
  [GAP_E_BATTERY_R] = { "battery_resistance", GAP_STAGE_AUX, 1, { "scale", 0 },
    "internal resistance scale (R+ and R-)" },
  [GAP_E_CAPACITY] = { "capacity", GAP_STAGE_AUX, 1, { "capacity_ah", 0 },
    "battery capacity" },
  [GAP_E_MOTOR_EFF] = { "motor_efficiency", GAP_STAGE_DRIVE, 1, { "scale", 0 },
    "motor efficiency scale (capped at 1)" },
};

int gap_effect_lookup(const char *name)
{
  for (int e = 0; e < GAP_EFFECT_COUNT; e++)
    if (strcmp(name, gap_effects[e].name) == 0) return e;
  return -1;
}

/* ------------------------------------------------------------ model */

static double ocv_exact(const ev_vehicle *v, double s)
{
  return ev_ocv(v, s);
}

/* dE_oc/dSOC of eq 10 */
static double ocv_slope(const ev_vehicle *v, double s)
{
  const double *k = v->k;
  return k[1] / (s * s) - k[2] + k[3] / s - k[4] / (1 - s);
}

void gap_model_init(gap_model *m, const ev_vehicle *veh, ev_regen regen)
{
  m->v = *veh;
  m->regen = regen;
  /* The 1/s and log(1-s) terms bend hard near the ends; the table covers
   * the range real batteries use and the exact formula the rest. */
  m->ocv_lo = 0.02;
  m->ocv_hi = 0.995;
  m->ocv_h = (m->ocv_hi - m->ocv_lo) / GAP_OCV_N;
  for (int i = 0; i <= GAP_OCV_N; i++) {
    double s = m->ocv_lo + i * m->ocv_h;
    m->ocv_e[i] = ocv_exact(veh, s);
    m->ocv_d[i] = ocv_slope(veh, s) * m->ocv_h;
  }
  /* tq_cell[b] is the cell of the bucket's lower edge: never past the
   * right cell for any torque in the bucket, so a short forward search
   * from it ends where ev.c's search from 0 does. */
  if (veh->has_map) {
    const ev_eff_map *mp = &veh->map;
    double t0 = mp->torque_nm[0], t1 = mp->torque_nm[mp->n_torque - 1];
    m->tq_bucket = (t1 - t0) / GAP_TQ_RES;
    for (int b = 0; b <= GAP_TQ_RES; b++) {
      double t = t0 + b * m->tq_bucket;
      int i = 0;
      while (i < mp->n_torque - 2 && t > mp->torque_nm[i + 1]) i++;
      m->tq_cell[b] = i;
    }
  }
}

/* The grid cell of xv (already clamped to the grid), as ev.c's cell():
 * the first i with xv <= x[i + 1], at most n - 2. */
static int grid_cell(const double *x, int n, double xv, int from)
{
  int i = from;
  while (i < n - 2 && xv > x[i + 1]) i++;
  return i;
}

static inline double ocv_lookup(const gap_model *m, double soc)
{
  if (!(soc >= m->ocv_lo && soc < m->ocv_hi)) return ocv_exact(&m->v, soc);
  double x = (soc - m->ocv_lo) / m->ocv_h;
  int i = (int)x;
  if (i >= GAP_OCV_N) i = GAP_OCV_N - 1;
  double t = x - i, t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * m->ocv_e[i] + (t3 - 2 * t2 + t) * m->ocv_d[i] +
         (-2 * t3 + 3 * t2) * m->ocv_e[i + 1] + (t3 - t2) * m->ocv_d[i + 1];
}

double gap_model_ocv(const gap_model *m, double soc) { return ocv_lookup(m, soc); }

static double clampd(double x, double lo, double hi)
{
  return x < lo ? lo : x > hi ? hi : x;
}

void gap_kin_cold(gap_kin *k, const double *time)
{
  k->cold = k->warm = NULL;
  if (!k->amb) return;
  k->cold = xmalloc((k->n ? k->n : 1) * sizeof *k->cold);
  k->warm = xmalloc((k->n ? k->n : 1) * sizeof *k->warm);
  for (size_t i = 0; i < k->n; i++) {
    double d = GAP_AUX_SET_POINT_C - k->amb[i];
    k->cold[i] = d > 0 ? d : 0;
    k->warm[i] = k->cold[i] * exp(-(time[i] - time[0]) / GAP_AUX_WARMUP_S);
  }
}

void gap_kin_rpm(const gap_model *m, gap_kin *k)
{
  const ev_eff_map *mp = &m->v.map;
  k->rj = xmalloc((k->n ? k->n : 1) * sizeof *k->rj);
  k->rw = xmalloc((k->n ? k->n : 1) * sizeof *k->rw);
  for (size_t i = 0; i < k->n; i++) {
    k->rj[i] = 0;
    k->rw[i] = 0;
    if (!m->v.has_map) continue;
    double s = clampd(fabs(k->rpm[i]), mp->rpm[0], mp->rpm[mp->n_rpm - 1]);
    int j = grid_cell(mp->rpm, mp->n_rpm, s, 0);
    k->rj[i] = j;
    k->rw[i] = (s - mp->rpm[j]) / (mp->rpm[j + 1] - mp->rpm[j]);
  }
}

/* ev_motor_efficiency with the rpm cell precomputed and the torque row
 * found from a bucket table: the same cells and the same arithmetic in
 * the same order, so the same bits. */
static inline double eff_lookup(const gap_model *m, double torque, int j, double w)
{
  if (!m->v.has_map) return m->v.efficiency;
  const ev_eff_map *mp = &m->v.map;
  double t = clampd(fabs(torque), mp->torque_nm[0], mp->torque_nm[mp->n_torque - 1]);
  int b = (int)((t - mp->torque_nm[0]) / m->tq_bucket);
  if (b > GAP_TQ_RES) b = GAP_TQ_RES;
  /* one row back: the bucket index may round up at a grid point */
  int i = grid_cell(mp->torque_nm, mp->n_torque, t, m->tq_cell[b] > 0 ? m->tq_cell[b] - 1 : 0);
  double u = (t - mp->torque_nm[i]) / (mp->torque_nm[i + 1] - mp->torque_nm[i]);
  double lo = mp->eff[i][j] + w * (mp->eff[i][j + 1] - mp->eff[i][j]);
  double hi = mp->eff[i + 1][j] + w * (mp->eff[i + 1][j + 1] - mp->eff[i + 1][j]);
  return lo + u * (hi - lo);
}

void gap_aug_neutral(const gap_model *m, gap_aug *a)
{
  memset(a, 0, sizeof *a);
  a->p[GAP_E_REGEN_CAP][0] = INF_D;
  a->p[GAP_E_ROLLING][0] = 1;
  a->p[GAP_E_DRAG][0] = 1;
  a->p[GAP_E_BATTERY_R][0] = 1;
  a->p[GAP_E_CAPACITY][0] = m->v.capacity_ah;
  a->p[GAP_E_MOTOR_EFF][0] = 1;
}

bool gap_aug_is_neutral(const gap_model *m, const gap_aug *a, int e)
{
  gap_aug n;
  gap_aug_neutral(m, &n);
  for (int j = 0; j < gap_effects[e].nparam; j++)
    if (a->p[e][j] != n.p[e][j]) return false;
  return true;
}

/* ------------------------------------------------------------ kernel */

/* Regeneration share left by regen_cutoff_speed at speed v (m/s). */
static double cutoff_factor(double v_ms, double cut_kmh, double ramp_kmh)
{
  double v = v_ms * 3.6;
  if (v <= cut_kmh) return 0;
  if (v >= cut_kmh + ramp_kmh) return 1;
  return (v - cut_kmh) / ramp_kmh;
}

void gap_drive(const gap_model *m, const gap_aug *a, const gap_kin *k, double *pm,
               double *tq)
{
  const ev_vehicle *veh = &m->v;
  double mass = veh->mass_kg + a->p[GAP_E_MASS][0];
  double mi = ev_inertial_mass(veh);          /* rotating parts: curb mass only */
  double crr = veh->rolling_resistance * a->p[GAP_E_ROLLING][0] * mass;
  double cda = veh->frontal_area_m2 * veh->drag_coefficient * a->p[GAP_E_DRAG][0];
  double mtot = mass + mi;
  double rg = veh->wheel_radius_m / veh->gear_ratio, eta_t = veh->transmission_efficiency;
  double tmax = veh->max_torque_nm, tmin = veh->min_torque_nm;
  double cut = a->p[GAP_E_REGEN_CUTOFF][0], ramp = a->p[GAP_E_REGEN_CUTOFF][1];
  int has_cut = cut > 0 || ramp > 0;
  double cap = a->p[GAP_E_REGEN_CAP][0];
  double es = a->p[GAP_E_MOTOR_EFF][0];
  /* grade_offset: the bias's angle added to every sample's inclination,
   * applied as a rotation of the precomputed g cos / g sin. */
  double dg = atan(a->p[GAP_E_GRADE][0] / 100.0), cd = cos(dg), sd = sin(dg);
  int has_grade = dg != 0;
  for (size_t i = 0; i < k->n; i++) {
    double gc = k->gc[i], gs = k->gs[i];
    if (has_grade) {
      double c2 = gc * cd - gs * sd;
      gs = gs * cd + gc * sd;
      gc = c2;
    }
    /* eq 1 and 3; k->ad holds the sample's rho v^2 / 2 */
    double fr = k->rr ? crr * k->rr[i] : crr;
    double f = fr * gc + cda * k->ad[i] + mass * gs + mtot * k->a[i];
    double t = f * rg;
    double tg = f > 0 ? t / eta_t : t * eta_t;
    /* eq 4-5 */
    double req = 0;
    if (tg > 0) {
      req = tg > tmax ? tmax : tg;
    } else if (tg < 0) {
      double b = k->beta[i];
      if (has_cut) b *= cutoff_factor(k->v[i], cut, ramp);
      req = b * tg;
      if (req < tmin) req = tmin;
    }
    /* eq 7 without P_acc */
    double eta = eff_lookup(m, req, k->rj[i], k->rw[i]);
    if (es != 1) {
      eta *= es;
      if (eta > 1) eta = 1;
    }
    double p = req * k->omega[i];
    p = req > 0 ? p / eta : p * eta;
    if (p < -cap) {
      p = -cap;
      req = -cap / (eta * k->omega[i]);   /* the torque that recovers the cap */
    }
    pm[i] = p;
    if (tq) tq[i] = req;
  }
}

void gap_battery(const gap_model *m, const gap_aug *a, const gap_kin *k,
                 const double *pm, gap_simout *o)
{
  const ev_vehicle *veh = &m->v;
  double extra = a->p[GAP_E_AUX_LOAD][0];
  double slope = a->p[GAP_E_AUX_TEMP][0], warm = a->p[GAP_E_AUX_TEMP][1];
  double rs = a->p[GAP_E_BATTERY_R][0];
  double q = 3600.0 * a->p[GAP_E_CAPACITY][0];
  double eta_b = veh->charge_efficiency;
  double soc = k->soc0, e_bat = 0, e_int = 0;
  for (size_t i = 0; i < k->n; i++) {
    double p = pm[i] + k->aux[i] + extra;
    if (k->cold) p += slope * k->cold[i] + warm * k->warm[i];
    /* eq 8-11 as ev_battery_solve, with the resistance scaled */
    double e = ocv_lookup(m, soc);
    double r = ev_resistance(veh, soc, p < 0) * rs;
    ev_battery_out bo;
    ev_battery_current(e, r, p, &bo);
    /* a full battery takes no more charge (ev_battery_full) */
    if (bo.current_a < 0) ev_battery_full(&bo, ev_charge_limit(soc, k->dt[i], q / 3600, eta_b));
    double cur = bo.current_a;
    double vt = e - r * cur;
    o->i[i] = cur;
    o->v[i] = vt;
    double sr = k->soc_ref ? k->soc_ref[i] : soc;
    if (sr == sr && sr != soc)
      o->vr[i] = ocv_lookup(m, sr) - ev_resistance(veh, sr, p < 0) * rs * cur;
    else
      o->vr[i] = vt;
    o->soc[i] = soc;
    double dt = k->dt[i];
    e_bat += vt * cur * dt;
    e_int += e * cur * dt;
    /* eq 12 */
    soc -= (cur < 0 ? eta_b : 1.0) * cur * dt / q;
  }
  o->e_bat_j = e_bat;
  o->e_int_j = e_int;
}

/* ------------------------------------------------------------ parsing */

/* NAME=V[:V2]: the second value only for two-parameter effects; a missing
 * ramp of regen_cutoff_speed defaults to 5 km/h (the i3 logs regenerate
 * partly between 5 and 10 km/h), a missing warm-up of aux_temperature to
 * none. */
bool gap_aug_parse(const gap_model *m, const char *spec, gap_aug *a, const char *what)
{
  char *buf = xstrdup(spec), *next;
  bool ok = true, seen[GAP_EFFECT_COUNT] = { false };
  for (char *tok = buf; tok; tok = next) {
    next = strchr(tok, ',');
    if (next) *next++ = 0;
    char *eq = strchr(tok, '=');
    if (!eq) {
      diag_error(NULL, 0, "%s: '%s' is not NAME=VALUE", what, tok);
      ok = false;
      continue;
    }
    *eq = 0;
    int e = gap_effect_lookup(tok);
    if (e < 0) {
      diag_error(NULL, 0, "%s: unknown effect '%s'", what, tok);
      ok = false;
      continue;
    }
    if (seen[e]) {
      diag_error(NULL, 0, "%s: effect '%s' is given twice", what, tok);
      ok = false;
      continue;
    }
    seen[e] = true;
    char *v2 = strchr(eq + 1, ':');
    if (v2) *v2++ = 0;
    double x, y = e == GAP_E_REGEN_CUTOFF ? 5 : 0;
    if (!parse_double(eq + 1, &x) || (v2 && !parse_double(v2, &y))) {
      diag_error(NULL, 0, "%s: effect '%s' needs a finite number, not '%s%s%s'", what,
                 tok, eq + 1, v2 ? ":" : "", v2 ? v2 : "");
      ok = false;
      continue;
    }
    if (v2 && gap_effects[e].nparam < 2) {
      diag_error(NULL, 0, "%s: effect '%s' takes one value", what, tok);
      ok = false;
      continue;
    }
    /* ranges that keep the model meaningful */
    const char *bad = NULL;
    switch ((gap_effect)e) {
    case GAP_E_REGEN_CUTOFF: if (x < 0 || y < 0) bad = "speeds must be >= 0"; break;
    case GAP_E_REGEN_CAP: if (!(x > 0)) bad = "the cap must be positive"; break;
    case GAP_E_ROLLING: case GAP_E_DRAG: if (x < 0) bad = "a scale must be >= 0"; break;
    case GAP_E_BATTERY_R: case GAP_E_MOTOR_EFF: if (!(x > 0)) bad = "a scale must be positive"; break;
    case GAP_E_CAPACITY: if (!(x > 0)) bad = "the capacity must be positive"; break;
    case GAP_E_GRADE: if (fabs(x) > 30) bad = "the offset must be within +-30 %"; break;
    case GAP_E_TIME_LAG: if (fabs(x) > 30) bad = "the lag must be within +-30 s"; break;
    case GAP_E_MASS: if (x + m->v.mass_kg <= 0) bad = "the total mass must stay positive"; break;
    default: break;
    }
    if (bad) {
      diag_error(NULL, 0, "%s: effect '%s': %s", what, tok, bad);
      ok = false;
      continue;
    }
    a->p[e][0] = x;
    if (gap_effects[e].nparam > 1) a->p[e][1] = y;
  }
  free(buf);
  return ok;
}
