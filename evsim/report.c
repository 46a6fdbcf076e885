/* report.c: what evsim prints: the run summary (text or JSON), the
 * side-by-side comparison in the layout of the paper's Tables 3-6, and the
 * per-sample CSV.
 *
 * Units follow the paper: energies in kWh (and kWh/km), current MSE in A^2,
 * SOC MSE with SOC as a fraction (Table 4's 2.49e-5 is a 0.5 % RMS error),
 * energy MSE in kWh^2 over the cumulative curves of Figures 16-17.
 * A metric without the measured channel it needs is printed as "-" (text)
 * or null (JSON), never as 0.
 */
#include "evsim.h"
#include "lint.h"

#include <math.h>
#include <string.h>

#define KWH(j) ((j) / EV_J_PER_KWH)

static double per_km(double j, const run_totals *r) {
  double km = r->st.distance_m / 1000;
  return km > 0 ? KWH(j) / km : NAN_D;
}

/* A number or "-" in a field of width w. */
static void num(FILE *fp, int w, int prec, double x) {
  if (isfinite(x))
    fprintf(fp, " %*.*f", w, prec, x);
  else
    fprintf(fp, " %*s", w, "-");
}

static void numg(FILE *fp, int w, double x) {
  if (isfinite(x))
    fprintf(fp, " %*.4g", w, x);
  else
    fprintf(fp, " %*s", w, "-");
}

static const char *grade_source(const trip *t) {
  if (t->vid)
    return t->ch[CH_GRADE] ? "from SUMO's slope" : "from SUMO's z";
  return t->ch[CH_GRADE] ? "logged grade_pct" : "from elevation_m";
}

static void trip_header(FILE *fp, const trip *t, const vehicle *veh) {
  const double *time = t->ch[CH_TIME];
  fprintf(fp, "trip     %s", t->path);
  if (t->vid)
    fprintf(fp, " vehicle '%s' (type '%s', from %.1f s, %s)", t->vid, t->vtype, time[0], t->vend);
  fprintf(fp, ": %zu samples, %.1f s, %.3f km, grade %s", t->n, time[t->n - 1] - time[0],
          t->dist_m[t->n - 1] / 1000, grade_source(t));
  if (t->elev_steps)
    fprintf(fp, " (%zu GPS steps removed)", t->elev_steps);
  if (t->grade_clamped)
    fprintf(fp, " (%zu samples clamped)", t->grade_clamped);
  fprintf(fp, "\nvehicle  %s\naccessory %s\n", veh->path,
          t->ch[CH_AUX] ? "logged aux_w + accessory_base_w" : "constant accessory_power_w");
}

void report_text(FILE *fp, const trip *t, const vehicle *veh, const run_totals *r,
                 const char *beta_name) {
  const ev_state *s = &r->st;
  trip_header(fp, t, veh);
  fprintf(fp, "regen    %s", ev_regen_name(r->regen));
  if (r->regen == EV_REGEN_FUZZY)
    fprintf(fp, " (beta from %s; mean %.4f over %zu braking samples)", beta_name,
            r->beta_mean, r->n_braking);
  fprintf(fp, "\n\nenergy                                   kWh     kWh/km\n");
#define ROW(label, j) \
  fprintf(fp, "  %-34s", label), num(fp, 9, 4, KWH(j)), num(fp, 10, 5, per_km(j, r)), fputc('\n', fp)
  ROW("traction (eq 15)", s->e_traction_j);
  ROW("mechanical brake (eq 16)", s->e_mech_brake_j);
  ROW("regenerative braking (eq 17)", s->e_regen_j);
  ROW("battery supplied (eq 18)", s->e_supplied_j);
  ROW("battery recovered (eq 19)", s->e_regenerated_j);
  ROW("battery total (eq 20)", s->e_battery_j);
  ROW("accessories", s->e_accessory_j);
  ROW("battery internal loss (R I^2)", s->e_resistive_j);
#undef ROW
  fprintf(fp, "\nSOC      initial %.3f %% (%s), final %.3f %%", r->soc0_pct, r->soc0_from,
          100 * s->soc);
  if (isfinite(r->m.soc_meas_final_pct))
    fprintf(fp, ", measured final %.3f %%", r->m.soc_meas_final_pct);
  fputc('\n', fp);
  if (s->n_power_clamped || s->n_torque_limited || s->n_bad_inputs)
    fprintf(fp, "limits   %lu samples battery-power clamped (%.4f kWh unmet), %lu traction "
            "torque-limited, %lu bad inputs\n", s->n_power_clamped, KWH(s->e_unmet_j),
            s->n_torque_limited, s->n_bad_inputs);
  if (s->n_battery_full)
    fprintf(fp, "full     battery full on %lu braking samples: regeneration limited, %.4f kWh "
            "to the friction brakes\n", s->n_battery_full, KWH(s->e_full_j));
  if (!r->m.n_cur && !r->m.n_soc && !r->m.n_energy)
    return;
  fprintf(fp, "\nmeasured vs simulated (paper Tables 3, 4, 6)\n");
  fprintf(fp, "  battery current MSE, all    [A^2]"), num(fp, 12, 3, r->m.mse_current_all);
  fprintf(fp, "   (%zu samples)\n", r->m.n_cur);
  fprintf(fp, "  battery current MSE, neg    [A^2]"), num(fp, 12, 3, r->m.mse_current_neg);
  fprintf(fp, "   (%zu samples with measured I < 0)\n", r->m.n_cur_neg);
  fprintf(fp, "  battery current RMSE        [A]  "), num(fp, 12, 3, r->m.rmse_current);
  fputc('\n', fp);
  fprintf(fp, "  SOC MSE               [fraction^2]"), numg(fp, 12, r->m.mse_soc);
  fprintf(fp, "   (%zu samples)\n", r->m.n_soc);
  if (r->m.n_energy) {
    fprintf(fp, "                              measured  simulated  MSE [kWh^2]\n");
    /* simulated over the samples that measured both current and voltage */
#define EROW(label, meas, sim, mse) \
  fprintf(fp, "  %-26s", label), num(fp, 9, 4, KWH(meas)), num(fp, 10, 4, KWH(sim)), \
      numg(fp, 11, mse), fputc('\n', fp)
    EROW("energy supplied  [kWh]", r->m.m_supplied_j, r->m.s_supplied_j, r->m.mse_e_supplied);
    EROW("energy recovered [kWh]", r->m.m_recovered_j, r->m.s_recovered_j, r->m.mse_e_recovered);
    EROW("energy total     [kWh]", r->m.m_battery_j, r->m.s_battery_j, r->m.mse_e_battery);
#undef EROW
  }
}

/* ---- JSON ------------------------------------------------------------- */

void report_json(json_writer *w, const trip *t, const vehicle *veh, const run_totals *r,
                 const char *beta_name, bool block) {
  json_object(w, NULL, block);
  report_json_members(w, t, veh, r, beta_name);
  json_end(w);
}

void report_json_members(json_writer *w, const trip *t, const vehicle *veh, const run_totals *r,
                         const char *beta_name) {
  const ev_state *s = &r->st;
  json_string(w, "trip", t->path);
  if (t->vid) { /* a vehicle of SUMO's fcd-output (fleet.c) */
    json_string(w, "vehicle_id", t->vid);
    json_string(w, "vehicle_type", t->vtype);
    json_string(w, "trip_end", t->vend);
    json_number(w, "time_start_s", t->ch[CH_TIME][0]);
  }
  json_string(w, "vehicle", veh->path);
  json_string(w, "regen", ev_regen_name(r->regen));
  json_string(w, "beta_source", r->regen == EV_REGEN_FUZZY ? beta_name : NULL);
  json_count(w, "samples", t->n);
  json_number(w, "duration_s", s->time_s);
  json_number(w, "distance_km", s->distance_m / 1000);
  json_number(w, "traction_kwh", KWH(s->e_traction_j));
  json_number(w, "mechanical_brake_kwh", KWH(s->e_mech_brake_j));
  json_number(w, "regenerative_braking_kwh", KWH(s->e_regen_j));
  json_number(w, "battery_supplied_kwh", KWH(s->e_supplied_j));
  json_number(w, "battery_recovered_kwh", KWH(s->e_regenerated_j));
  json_number(w, "battery_total_kwh", KWH(s->e_battery_j));
  json_number(w, "accessory_kwh", KWH(s->e_accessory_j));
  json_number(w, "battery_loss_kwh", KWH(s->e_resistive_j));
  json_number(w, "traction_kwh_per_km", per_km(s->e_traction_j, r));
  json_number(w, "battery_total_kwh_per_km", per_km(s->e_battery_j, r));
  json_number(w, "soc_initial_pct", r->soc0_pct);
  json_number(w, "soc_final_pct", 100 * s->soc);
  json_number(w, "soc_measured_final_pct", r->m.soc_meas_final_pct);
  json_number(w, "soc_end_error_pp", r->m.soc_end_error_pp);
  json_count(w, "braking_samples", r->n_braking);
  json_number(w, "beta_mean", r->beta_mean);
  json_count(w, "power_clamped_samples", s->n_power_clamped);
  json_count(w, "torque_limited_samples", s->n_torque_limited);
  json_count(w, "battery_full_samples", s->n_battery_full);
  json_number(w, "battery_full_kwh", KWH(s->e_full_j));
  json_count(w, "bad_input_samples", s->n_bad_inputs);
  json_number(w, "current_mse_all_a2", r->m.mse_current_all);
  json_number(w, "current_mse_neg_a2", r->m.mse_current_neg);
  json_number(w, "current_rmse_a", r->m.rmse_current);
  json_number(w, "soc_mse", r->m.mse_soc);
  json_number(w, "measured_supplied_kwh", KWH(r->m.m_supplied_j));
  json_number(w, "measured_recovered_kwh", KWH(r->m.m_recovered_j));
  json_number(w, "measured_total_kwh", KWH(r->m.m_battery_j));
  json_number(w, "simulated_supplied_kwh", KWH(r->m.s_supplied_j));
  json_number(w, "simulated_recovered_kwh", KWH(r->m.s_recovered_j));
  json_number(w, "simulated_total_kwh", KWH(r->m.s_battery_j));
  json_number(w, "energy_error_pct", r->m.energy_error_pct);
  json_number(w, "supplied_mse_kwh2", r->m.mse_e_supplied);
  json_number(w, "recovered_mse_kwh2", r->m.mse_e_recovered);
  json_number(w, "total_mse_kwh2", r->m.mse_e_battery);
  /* the data-quality checks that flag the log (evsim lint) */
  json_array(w, "lint", false);
  for (int c = 0; c < LINT_CHECK_COUNT; c++)
    if (t->lint_flags >> c & 1)
      json_string(w, NULL, lint_check_name[c]);
  json_end(w);
}

/* ---- compare: Tables 3-6 ---------------------------------------------- */

/* Tables 3-5: a row of the two columns, and their difference (second -
 * first) when the comparison has one. */
static void row2(FILE *fp, bool delta, const char *label, int prec, double x, double y) {
  fprintf(fp, "  %-30s", label);
  if (prec < 0)
    numg(fp, 14, x), numg(fp, 16, y);
  else
    num(fp, 14, prec, x), num(fp, 16, prec, y);
  if (delta && prec < 0)
    numg(fp, 14, y - x);
  else if (delta)
    fprintf(fp, " %+14.*f", prec, y - x);
  fputc('\n', fp);
}

static void head2(FILE *fp, const compare_col c[2], bool delta, const char *title) {
  fprintf(fp, "\n%s\n  %-30s %14s %16s", title, "", c[0].label, c[1].label);
  if (delta)
    fprintf(fp, " %14s", "B - A");
  fputc('\n', fp);
}

void report_compare(FILE *fp, const trip *t, const compare_col c[2], bool delta) {
  const run_totals *fz = c[0].r, *full = c[1].r;
  const ev_state *a = &fz->st, *b = &full->st;
  double brk_a = a->e_mech_brake_j + a->e_regen_j, brk_b = b->e_mech_brake_j + b->e_regen_j;
  trip_header(fp, t, c[0].veh);
  if (strcmp(c[1].veh->path, c[0].veh->path) != 0)
    fprintf(fp, "vehicle  %s (B)\n", c[1].veh->path);
  if (!c[0].what)
    fprintf(fp, "columns  with FLmRB = --regen fuzzy; without FLmRB = --regen full (100 %% "
            "regeneration up to the motor's limit, the paper's baseline)\n");
  else
    fprintf(fp, "columns  A = %s\n         B = %s\n", c[0].what, c[1].what);

  head2(fp, c, delta, "Table 3: battery current MSE [A^2], all samples and measured I < 0 only");
  if (fz->m.n_cur) {
    row2(fp, delta, "(all)", 2, fz->m.mse_current_all, full->m.mse_current_all);
    row2(fp, delta, "(neg)", 2, fz->m.mse_current_neg, full->m.mse_current_neg);
  } else {
    fprintf(fp, "  (no measured current_a in the log)\n");
  }

  head2(fp, c, delta, "Table 4: battery SOC MSE (SOC as a fraction)");
  if (fz->m.n_soc)
    row2(fp, delta, "SOC MSE", -1, fz->m.mse_soc, full->m.mse_soc);
  else
    fprintf(fp, "  (no measured soc_pct in the log)\n");
  row2(fp, delta, "final SOC [%]", 2, 100 * a->soc, 100 * b->soc);
  if (isfinite(fz->m.soc_meas_final_pct))
    fprintf(fp, "  %-30s %14.2f\n", "final SOC measured [%]", fz->m.soc_meas_final_pct);

  head2(fp, c, delta, "Table 5: traction energy, and energy used in braking");
  row2(fp, delta, "Traction energy [kWh]  total", 2, KWH(a->e_traction_j), KWH(b->e_traction_j));
  row2(fp, delta, "                       per km", 6, per_km(a->e_traction_j, fz),
       per_km(b->e_traction_j, full));
  row2(fp, delta, "Braking energy [kWh]   total", 2, KWH(brk_a), KWH(brk_b));
  row2(fp, delta, "                       per km", 6, per_km(brk_a, fz), per_km(brk_b, full));
  row2(fp, delta, "Braking / traction energy [%]", 2, 100 * brk_a / a->e_traction_j,
       100 * brk_b / b->e_traction_j);
  row2(fp, delta, "Recovered by regen. [kWh]", 2, KWH(a->e_regen_j), KWH(b->e_regen_j));
  row2(fp, delta, "Mechanical brake [kWh]", 2, KWH(a->e_mech_brake_j), KWH(b->e_mech_brake_j));

  fprintf(fp, "\nTable 6: energy supplied by, and recovered to, the battery\n");
  fprintf(fp, "  %-30s %18s %20s", "", c[0].label, c[1].label);
  fprintf(fp, delta ? " %10s\n" : "\n", "B - A");
  fprintf(fp, "  %-30s %7s %10s %9s %10s", "", "[kWh]", "MSE", "[kWh]", "MSE");
  fprintf(fp, delta ? " %10s\n" : "\n", "[kWh]");
  /* simulated: over the samples that measured current and voltage where
   * the log has them (as the measured figure), else the whole trip; the
   * measured row is the same for both (one log) */
#define ROW6(label, meas, x, mx, y, my)                                                  \
  do {                                                                                   \
    fprintf(fp, "  %s\n", label);                                                        \
    if (fz->m.n_energy)                                                                  \
      fprintf(fp, "  %-30s", "  measured"), num(fp, 7, 2, KWH(meas)), fprintf(fp, " %10s", ""), \
          num(fp, 9, 2, KWH(meas)), fputc('\n', fp);                                     \
    fprintf(fp, "  %-30s", "  simulated"), num(fp, 7, 2, KWH(x)), numg(fp, 10, mx),     \
        num(fp, 9, 2, KWH(y)), numg(fp, 10, my);                                         \
    if (delta)                                                                           \
      fprintf(fp, " %+10.3f", KWH(y) - KWH(x));                                          \
    fputc('\n', fp);                                                                     \
  } while (0)
#define SIM6(r, field, books) ((r)->m.n_energy ? (r)->m.field : (books))
  ROW6("Energy supplied (eq 18)", fz->m.m_supplied_j, SIM6(fz, s_supplied_j, a->e_supplied_j),
       fz->m.mse_e_supplied, SIM6(full, s_supplied_j, b->e_supplied_j), full->m.mse_e_supplied);
  ROW6("Energy recovered (eq 19)", fz->m.m_recovered_j,
       SIM6(fz, s_recovered_j, a->e_regenerated_j), fz->m.mse_e_recovered,
       SIM6(full, s_recovered_j, b->e_regenerated_j), full->m.mse_e_recovered);
  ROW6("Total energy (eq 20)", fz->m.m_battery_j, SIM6(fz, s_battery_j, a->e_battery_j),
       fz->m.mse_e_battery, SIM6(full, s_battery_j, b->e_battery_j), full->m.mse_e_battery);
#undef SIM6
#undef ROW6
  if (fz->m.n_energy) {
    fprintf(fp, "  (MSE: of the cumulative energy curves over the trip, [kWh^2])\n");
    if (delta)
      fprintf(fp, "  battery energy error [%%]      %7.2f %20.2f %+10.2f   (100 (measured - "
              "simulated) / measured, eq 20)\n", fz->m.energy_error_pct,
              full->m.energy_error_pct, full->m.energy_error_pct - fz->m.energy_error_pct);
  } else {
    fprintf(fp, "  (no measured current_a and voltage_v in the log)\n");
  }
}

/* ---- per-sample CSV --------------------------------------------------- */

void report_samples(FILE *fp, const sample *s, size_t n) {
  const char *sep = "";
#define X(name, fmt) fprintf(fp, "%s%s", sep, #name), sep = ",";
  SAMPLE_COLUMNS(X)
#undef X
  fputc('\n', fp);
  for (size_t i = 0; i < n; i++) {
    sep = "";
#define X(name, fmt)                         \
  fputs(sep, fp), sep = ",";                 \
  if (isfinite(s[i].name))                   \
    fprintf(fp, fmt, s[i].name);
    SAMPLE_COLUMNS(X)
#undef X
    fputc('\n', fp);
  }
}
