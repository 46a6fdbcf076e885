/* effects.c: the effect library of `evsim gap` and `evsim synth`.
 *
 * Each candidate effect is a small parametric change INSIDE the paper's
 * model, not a curve fitted to the residual: an extra accessory load enters
 * P_acc of eq 7, extra mass enters m_v of eq 1, a regeneration cutoff
 * scales the braking torque of eq 5, and so on.  They are the extensions
 * of the runtime's trip kernel (runtime/ev_trip.h, ev_ext), which
 * simulates the baseline (all effects neutral), the fits and the synthetic
 * logs alike, so injection and recovery use one definition, and gap's
 * baseline is `evsim run`'s model.  This file names them, holds their
 * values in the optimisers' form (gap_aug: a vector per effect), and
 * translates that into the kernel's extensions.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gap.h"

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
  [GAP_E_DRIVE_WARMUP] = { "drivetrain_warmup", GAP_STAGE_DRIVE, 1, { "n_per_k", 0 },
    "drivetrain drag at the wheel per K of ambient below its warm temperature, decaying "
    "from the log's start (time constant: the vehicle's [drivetrain] warmup_s)" },
  [GAP_E_TYRE_WARMUP] = { "tyre_warmup", GAP_STAGE_DRIVE, 1, { "per_k", 0 },
    "rolling resistance excess per K of ambient below the tyres' warm temperature, "
    "decaying over the distance driven (the vehicle's tyre_warmup_m)" },
  [GAP_E_R_TEMP] = { "resistance_temperature", GAP_STAGE_AUX, 1, { "b_k", 0 },
    "battery resistance over the logged battery temperature, R exp(B (1/T - 1/T_ref))" },
};

int gap_effect_lookup(const char *name)
{
  for (int e = 0; e < GAP_EFFECT_COUNT; e++)
    if (strcmp(name, gap_effects[e].name) == 0) return e;
  return -1;
}

void gap_effect_names(FILE *fp, const char *indent)
{
  int col = 0;
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) {
    size_t n = strlen(gap_effects[e].name);
    if (col == 0) col = fprintf(fp, "%s", indent);
    else if (col + (int)n + 1 > 78) { fprintf(fp, "\n"); col = fprintf(fp, "%s", indent); }
    else col += fprintf(fp, " ");
    col += fprintf(fp, "%s", gap_effects[e].name);
  }
  fputc('\n', fp);
}

/* ------------------------------------------------------------ values */

void gap_aug_neutral(const ev_vehicle *v, gap_aug *a)
{
  ev_ext x;
  ev_ext_neutral(v, &x);
  memset(a, 0, sizeof *a);
  a->p[GAP_E_AUX_TEMP][0] = x.aux_w_per_degc;
  a->p[GAP_E_AUX_TEMP][1] = x.aux_warmup_w_per_degc;
  a->p[GAP_E_REGEN_CUTOFF][0] = x.regen_cutoff_kmh;
  a->p[GAP_E_REGEN_CUTOFF][1] = x.regen_ramp_kmh;
  a->p[GAP_E_REGEN_CAP][0] = x.regen_power_cap_w;
  a->p[GAP_E_ROLLING][0] = 1;
  a->p[GAP_E_DRAG][0] = 1;
  a->p[GAP_E_GRADE][0] = x.grade_offset_pct;
  a->p[GAP_E_BATTERY_R][0] = 1;
  a->p[GAP_E_CAPACITY][0] = x.capacity_ah;
  a->p[GAP_E_MOTOR_EFF][0] = 1;
  a->p[GAP_E_DRIVE_WARMUP][0] = x.drive_cold_n_per_k;
  a->p[GAP_E_TYRE_WARMUP][0] = x.tyre_cold_per_k;
  a->p[GAP_E_R_TEMP][0] = x.battery_r_b_k;
}

/* The effects' values as the kernel's extensions, over the vehicle's own
 * (time_lag is not one: it shifts the logged channels, gap_data.c). */
void gap_aug_ext(const ev_vehicle *v, const gap_aug *a, ev_ext *x)
{
  ev_ext_neutral(v, x);
  x->aux_extra_w += a->p[GAP_E_AUX_LOAD][0];
  x->aux_w_per_degc = a->p[GAP_E_AUX_TEMP][0];
  x->aux_warmup_w_per_degc = a->p[GAP_E_AUX_TEMP][1];
  x->regen_cutoff_kmh = a->p[GAP_E_REGEN_CUTOFF][0];
  x->regen_ramp_kmh = a->p[GAP_E_REGEN_CUTOFF][1];
  x->regen_power_cap_w = a->p[GAP_E_REGEN_CAP][0];
  x->extra_mass_kg += a->p[GAP_E_MASS][0];
  x->rolling_scale *= a->p[GAP_E_ROLLING][0];
  x->drag_scale *= a->p[GAP_E_DRAG][0];
  x->grade_offset_pct = a->p[GAP_E_GRADE][0];
  x->battery_r_scale *= a->p[GAP_E_BATTERY_R][0];
  x->capacity_ah = a->p[GAP_E_CAPACITY][0];
  x->motor_eff_scale *= a->p[GAP_E_MOTOR_EFF][0];
  x->drive_cold_n_per_k = a->p[GAP_E_DRIVE_WARMUP][0];
  x->tyre_cold_per_k = a->p[GAP_E_TYRE_WARMUP][0];
  x->battery_r_b_k = a->p[GAP_E_R_TEMP][0];
}

/* ------------------------------------------------------------ the kernel */

void gap_drive(const sim_model *m, const gap_aug *a, const ev_trip *k, double *pm, double *tq)
{
  ev_ext x;
  ev_drive_out o = { pm, tq, NULL, NULL, NULL };
  gap_aug_ext(&m->veh.v, a, &x);
  ev_trip_drive(&m->veh.v, m->tb, &x, k, &o);
}

void gap_battery(const sim_model *m, const gap_aug *a, const ev_trip *k, const double *pm,
                 gap_simout *o)
{
  ev_ext x;
  ev_battery_trip_out b = { o->i, o->v, o->soc, o->vr, NULL, NULL, NULL, NULL, 0, 0 };
  gap_aug_ext(&m->veh.v, a, &x);
  ev_trip_battery(&m->veh.v, m->tb, &x, k, pm, &b);
  o->e_bat_j = b.e_bat_j;
  o->e_int_j = b.e_int_j;
}

/* ------------------------------------------------------------ parsing */

/* NAME=V[:V2]: the second value only for two-parameter effects; a missing
 * ramp of regen_cutoff_speed defaults to 5 km/h (the i3 logs regenerate
 * partly between 5 and 10 km/h), a missing warm-up of aux_temperature to
 * none. */
bool gap_aug_parse(const ev_vehicle *v, const char *spec, gap_aug *a, const char *what)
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
    case GAP_E_MASS: if (x + v->mass_kg <= 0) bad = "the total mass must stay positive"; break;
    case GAP_E_DRIVE_WARMUP: if (x < -50 || x > 500) bad = "must be within -50..500 N/K"; break;
    case GAP_E_TYRE_WARMUP: if (x < -0.01 || x > 0.1) bad = "must be within -0.01..0.1 /K"; break;
    case GAP_E_R_TEMP: if (x < -2000 || x > 20000) bad = "must be within -2000..20000 K"; break;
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
