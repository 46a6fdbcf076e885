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
#include "gap.h" /* first: it sets _POSIX_C_SOURCE (open_memstream) */
#include "libfclc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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
  [GAP_E_REGEN_COLD] = { "regen_cold_cap", GAP_STAGE_DRIVE, 1, { "w_per_k", 0 },
    "the regenerative power a cold pack accepts: the vehicle's [regen] cold_cap_max_w, "
    "less this per K of logged battery temperature below its cold_c" },
};

int gap_effect_lookup(const char *name)
{
  for (int e = 0; e < GAP_EFFECT_COUNT; e++)
    if (strcmp(name, gap_effects[e].name) == 0) return e;
  return -1;
}

const char *gap_effect_hint(const char *name)
{
  static char hint[96];
  fclc_hint h = {name, NULL, 0};
  for (int e = 0; e < GAP_EFFECT_COUNT; e++) fclc_hint_try(&h, gap_effects[e].name);
  if (!h.best) return "";
  snprintf(hint, sizeof hint, "; did you mean '%s'?", h.best);
  return hint;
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
  a->p[GAP_E_REGEN_COLD][0] = x.regen_cold_w_per_k;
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
  x->regen_cold_w_per_k = a->p[GAP_E_REGEN_COLD][0];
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
      diag_error(NULL, 0, "%s: unknown effect '%s'%s", what, tok, gap_effect_hint(tok));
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
    case GAP_E_REGEN_COLD:
      if (!(v->regen_cold_max_w > 0)) bad = "the vehicle has no [regen] cold_cap_max_w to lower";
      else if (!(x >= 0 && x <= 1e6)) bad = "must be within 0..1e6 W/K";
      break;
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

/* ------------------------------------------------------------ the vehicle */

typedef struct {
  vehicle_edit *ed;
  int n, max;
  bool ok;
} edits;

static void num(char *buf, size_t len, double x) { json_num_fmt(buf, len, x); }

/* Adds section.key = x, commented "gap: what (was: old)" (old: NAN_D for
 * a key the file may not have). */
static void put(edits *E, const char *sec, const char *key, double x, const char *what,
                double old)
{
  if (E->n == E->max) {
    E->ok = false;
    return;
  }
  vehicle_edit *e = &E->ed[E->n++];
  char o[40];
  e->section = sec;
  e->key = key;
  num(e->value, sizeof e->value, x);
  num(o, sizeof o, old);
  snprintf(e->comment, sizeof e->comment, "gap: %s%s%s%s", what, isfinite(old) ? " (was " : "",
           isfinite(old) ? o : "", isfinite(old) ? ")" : "");
}

/* "name param = x +- sd" of effect e's parameter j */
static void fitted(const gap_ctx *g, int e, int j, char *buf, size_t len)
{
  double x = e == GAP_E_TIME_LAG ? g->lag_applied : g->base.p[e][j], sd = g->res[e].sd[j];
  char s[40] = "not identifiable";
  if (isfinite(sd)) snprintf(s, sizeof s, "%.2g", sd);
  snprintf(buf, len, "%s %s = %.6g +- %s", gap_effects[e].name, gap_effects[e].pname[j], x, s);
}

int gap_vehicle_edits(const gap_ctx *g, vehicle_edit *ed, int max)
{
  const vehicle *veh = &g->m->veh;
  const ev_vehicle *v = &veh->v;
  edits E = { ed, 0, max, true };
  char w[2][160];
  bool logged = false, constant = false;
  for (size_t t = 0; t < g->ntr; t++) {
    logged |= g->tr[t].t.ch[CH_AUX] != NULL;
    constant |= g->tr[t].t.ch[CH_AUX] == NULL;
  }
  for (int k = 0; k < g->nsel; k++) {
    int e = g->sel[k];
    const double *p = g->base.p[e];
    for (int j = 0; j < gap_effects[e].nparam; j++) fitted(g, e, j, w[j], sizeof w[j]);
    switch ((gap_effect)e) {
    case GAP_E_AUX_LOAD:
      /* the base load: added to aux_w where the log has it, else the constant */
      if (logged)
        put(&E, "vehicle", "accessory_base_w", veh->accessory_base_w + p[0], w[0],
            veh->accessory_base_w);
      if (constant)
        put(&E, "vehicle", "accessory_power_w", v->accessory_power_w + p[0], w[0],
            v->accessory_power_w);
      break;
    case GAP_E_AUX_TEMP:
      put(&E, "accessory", "temp_coeff_w_per_k", p[0], w[0], v->acc_temp_coeff_w_per_k);
      put(&E, "accessory", "warmup_w_per_k", p[1], w[1], v->acc_warmup_w_per_k);
      put(&E, "accessory", "set_point_c", v->acc_set_point_c, "the set point it was fitted with", NAN_D);
      put(&E, "accessory", "warmup_s", v->acc_warmup_s, "the time constant it was fitted with", NAN_D);
      break;
    case GAP_E_REGEN_CUTOFF:
      put(&E, "regen", "cutoff_speed_kmh", p[0], w[0], v->regen_cutoff_kmh);
      put(&E, "regen", "cutoff_ramp_kmh", p[1], w[1], v->regen_ramp_kmh);
      break;
    case GAP_E_REGEN_CAP:
      put(&E, "regen", "power_cap_w", p[0], w[0], v->regen_power_cap_w > 0 ? v->regen_power_cap_w : NAN_D);
      break;
    case GAP_E_MASS:
      put(&E, "vehicle", "mass_kg", v->mass_kg + p[0], w[0], v->mass_kg);
      break;
    case GAP_E_ROLLING:
      put(&E, "vehicle", "rolling_resistance", v->rolling_resistance * p[0], w[0],
          v->rolling_resistance);
      break;
    case GAP_E_DRAG:
      put(&E, "vehicle", "drag_coefficient", v->drag_coefficient * p[0], w[0], v->drag_coefficient);
      break;
    case GAP_E_GRADE:
      put(&E, "log", "grade_offset_pct", p[0], w[0], v->grade_offset_pct);
      break;
    case GAP_E_TIME_LAG:
      put(&E, "log", "current_lag_s", veh->current_lag_s + g->lag_applied, w[0], veh->current_lag_s);
      break;
    case GAP_E_BATTERY_R:
      for (int side = 0; side < 2; side++) {
        const double *r = side ? v->r_charge_ohm : v->r_discharge_ohm;
        char list[512] = "", x[40];
        for (int i = 0; i < v->n_soc; i++) {
          num(x, sizeof x, r[i] * p[0]);
          size_t l = strlen(list);
          snprintf(list + l, sizeof list - l, "%s%s", i ? " " : "", x);
        }
        put(&E, "battery", side ? "r_charge_ohm" : "r_discharge_ohm", 0, w[0], NAN_D);
        if (E.ok) snprintf(E.ed[E.n - 1].value, sizeof E.ed[0].value, "%s", list);
      }
      break;
    case GAP_E_CAPACITY:
      put(&E, "battery", "capacity_ah", p[0], w[0], v->capacity_ah);
      break;
    case GAP_E_MOTOR_EFF: {
      double es = v->efficiency_scale > 0 ? v->efficiency_scale : 1;
      if (!v->has_map && es == 1 && v->efficiency * p[0] <= 1)
        put(&E, "motor", "efficiency", v->efficiency * p[0], w[0], v->efficiency);
      else
        put(&E, "motor", "efficiency_scale", es * p[0], w[0], es);
      break;
    }
    case GAP_E_DRIVE_WARMUP:
      put(&E, "drivetrain", "cold_force_n_per_k", p[0], w[0], v->drive_cold_n_per_k);
      put(&E, "drivetrain", "warm_c", v->drive_warm_c, "the warm temperature it was fitted with", NAN_D);
      put(&E, "drivetrain", "warmup_s", v->drive_warmup_s, "the time constant it was fitted with", NAN_D);
      break;
    case GAP_E_TYRE_WARMUP:
      put(&E, "vehicle", "tyre_cold_coeff_per_k", p[0], w[0], v->tyre_cold_per_k);
      put(&E, "vehicle", "tyre_warm_c", v->tyre_warm_c, "the warm temperature it was fitted with", NAN_D);
      put(&E, "vehicle", "tyre_warmup_m", v->tyre_warmup_m, "the distance constant it was fitted with", NAN_D);
      break;
    case GAP_E_R_TEMP:
      put(&E, "battery", "resistance_b_k", p[0], w[0], v->r_temp_b_k);
      put(&E, "battery", "resistance_ref_c", v->r_ref_c, "the reference it was fitted with", NAN_D);
      break;
    case GAP_E_REGEN_COLD:
      put(&E, "regen", "cold_w_per_k", p[0], w[0], v->regen_cold_w_per_k);
      put(&E, "regen", "cold_cap_max_w", v->regen_cold_max_w, "the cap it was fitted with", NAN_D);
      put(&E, "regen", "cold_c", v->regen_cold_c, "the temperature it was fitted with", NAN_D);
      break;
    default:
      break;
    }
  }
  if (!E.ok) {
    diag_error(NULL, 0, "--write-vehicle: more than %d keys to write", max);
    return -1;
  }
  return E.n;
}

bool gap_write_vehicle(const gap_ctx *g, FILE *fp, const char *out_path, const char *cmd)
{
  enum { MAX_EDITS = 64 };
  vehicle_edit ed[MAX_EDITS];
  int n = gap_vehicle_edits(g, ed, MAX_EDITS);
  if (n < 0) return false;
  /* the header: how it was made, from what, and what it should reproduce */
  char *hdr = NULL, *text = NULL;
  size_t hlen = 0, tlen = 0;
  FILE *h = open_memstream(&hdr, &hlen);
  if (!h) {
    diag_error(out_path, 0, "cannot build the vehicle file in memory");
    return false;
  }
  fprintf(h, "Written by `evsim gap --write-vehicle` from %s, with the effects gap\n"
             "selected turned into vehicle keys (README: evsim gap).  The command:\n  %s\n"
             "Trips (%zu; held out: %s):\n", g->m->veh.path, cmd, g->ntr, g->fold_mode);
  for (size_t t = 0; t < g->ntr; t++)
    fprintf(h, "  %s%s\n", g->tr[t].path, g->tr[t].is_train ? " (--train)" : "");
  fprintf(h, "Selected effects, refitted jointly on all the trips (+- one standard error):\n");
  if (g->nsel == 0) fprintf(h, "  none: the vehicle is as it was\n");
  for (int k = 0; k < g->nsel; k++) {
    int e = g->sel[k];
    for (int j = 0; j < gap_effects[e].nparam; j++) {
      char w[160];
      fitted(g, e, j, w, sizeof w);
      fprintf(h, "  %s%s\n", w, g->forced[e] ? " (--force)" : "");
    }
  }
  const gap_summary *s = &g->sum1;
  fprintf(h, "gap's final figures on these trips, which `evsim run --vehicle` with this file\n"
             "gives too (the same trip options): current rmse %.6g A, energy error %+.6g %%\n"
             "(measured %.6g kWh, simulated %.6g kWh)\n", s->rmse, s->energy_pct, s->e_meas_kwh,
          s->e_sim_kwh);
  fprintf(h, "Below: %s as it was, each changed or added key commented 'gap:'.\n",
          g->m->veh.path);
  bool ok = fclose(h) == 0;
  FILE *b = ok ? open_memstream(&text, &tlen) : NULL;
  ok = b && vehicle_write(b, &g->m->veh, out_path, hdr, ed, n);
  if (b && fclose(b) != 0) ok = false;
  if (ok) {
    /* what is written must load, every key within its range */
    vehicle chk;
    ok = vehicle_load_text(&chk, out_path, text, tlen);
    vehicle_free(&chk);
    if (!ok) diag_note(out_path, 0, "not written: the vehicle with the fitted effects is not valid");
  }
  if (ok && fwrite(text, 1, tlen, fp) != tlen) {
    diag_error(out_path, 0, "write error");
    ok = false;
  }
  free(hdr);
  free(text);
  return ok;
}
