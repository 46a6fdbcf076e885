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

#include <math.h>

#define KWH(j) ((j) / 3.6e6)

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
  return t->ch[CH_GRADE] ? "logged grade_pct" : "from elevation_m";
}

static void trip_header(FILE *fp, const trip *t, const vehicle *veh) {
  const double *time = t->ch[CH_TIME];
  fprintf(fp, "trip     %s: %zu samples, %.1f s, %.3f km, grade %s",
          t->path, t->n, time[t->n - 1] - time[0], t->dist_m[t->n - 1] / 1000,
          grade_source(t));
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
  fprintf(fp, "\nSOC      initial %.3f %% (%s), final %.3f %%", 100 * r->soc0, r->soc0_from,
          100 * s->soc);
  if (isfinite(r->soc_meas_final_pct))
    fprintf(fp, ", measured final %.3f %%", r->soc_meas_final_pct);
  fputc('\n', fp);
  if (s->n_power_clamped || s->n_torque_limited || s->n_bad_inputs)
    fprintf(fp, "limits   %lu samples battery-power clamped (%.4f kWh unmet), %lu traction "
            "torque-limited, %lu bad inputs\n", s->n_power_clamped, KWH(s->e_unmet_j),
            s->n_torque_limited, s->n_bad_inputs);
  if (s->n_battery_full)
    fprintf(fp, "full     battery full on %lu braking samples: regeneration limited, %.4f kWh "
            "to the friction brakes\n", s->n_battery_full, KWH(s->e_full_j));
  if (!r->n_cur && !r->n_soc && !r->n_energy)
    return;
  fprintf(fp, "\nmeasured vs simulated (paper Tables 3, 4, 6)\n");
  fprintf(fp, "  battery current MSE, all    [A^2]"), num(fp, 12, 3, r->mse_current_all);
  fprintf(fp, "   (%zu samples)\n", r->n_cur);
  fprintf(fp, "  battery current MSE, neg    [A^2]"), num(fp, 12, 3, r->mse_current_neg);
  fprintf(fp, "   (%zu samples with measured I < 0)\n", r->n_cur_neg);
  fprintf(fp, "  battery current RMSE        [A]  "), num(fp, 12, 3, r->rmse_current);
  fputc('\n', fp);
  fprintf(fp, "  SOC MSE               [fraction^2]"), numg(fp, 12, r->mse_soc);
  fprintf(fp, "   (%zu samples)\n", r->n_soc);
  if (r->n_energy) {
    fprintf(fp, "                              measured  simulated  MSE [kWh^2]\n");
#define EROW(label, m, sim, mse) \
  fprintf(fp, "  %-26s", label), num(fp, 9, 4, KWH(m)), num(fp, 10, 4, KWH(sim)), \
      numg(fp, 11, mse), fputc('\n', fp)
    EROW("energy supplied  [kWh]", r->m_supplied_j, s->e_supplied_j, r->mse_e_supplied);
    EROW("energy recovered [kWh]", r->m_recovered_j, s->e_regenerated_j, r->mse_e_recovered);
    EROW("energy total     [kWh]", r->m_battery_j, s->e_battery_j, r->mse_e_battery);
#undef EROW
  }
}

/* ---- JSON ------------------------------------------------------------- */

static void jstr(FILE *fp, const char *s) {
  fputc('"', fp);
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\')
      fprintf(fp, "\\%c", c);
    else if (c < 0x20)
      fprintf(fp, "\\u%04x", c);
    else
      fputc(c, fp);
  }
  fputc('"', fp);
}

static void jnum(FILE *fp, const char *key, double x, bool comma) {
  fprintf(fp, "  \"%s\": ", key);
  if (isfinite(x))
    fprintf(fp, "%.10g", x);
  else
    fputs("null", fp);
  fputs(comma ? ",\n" : "\n", fp);
}

void report_json(FILE *fp, const trip *t, const vehicle *veh, const run_totals *r,
                 const char *beta_name) {
  const ev_state *s = &r->st;
  fputs("{\n  \"trip\": ", fp);
  jstr(fp, t->path);
  fputs(",\n  \"vehicle\": ", fp);
  jstr(fp, veh->path);
  fputs(",\n  \"regen\": ", fp);
  jstr(fp, ev_regen_name(r->regen));
  fputs(",\n  \"beta_source\": ", fp);
  if (r->regen == EV_REGEN_FUZZY)
    jstr(fp, beta_name);
  else
    fputs("null", fp);
  fputs(",\n", fp);
  jnum(fp, "samples", (double)t->n, true);
  jnum(fp, "duration_s", s->time_s, true);
  jnum(fp, "distance_km", s->distance_m / 1000, true);
  jnum(fp, "traction_kwh", KWH(s->e_traction_j), true);
  jnum(fp, "mechanical_brake_kwh", KWH(s->e_mech_brake_j), true);
  jnum(fp, "regenerative_braking_kwh", KWH(s->e_regen_j), true);
  jnum(fp, "battery_supplied_kwh", KWH(s->e_supplied_j), true);
  jnum(fp, "battery_recovered_kwh", KWH(s->e_regenerated_j), true);
  jnum(fp, "battery_total_kwh", KWH(s->e_battery_j), true);
  jnum(fp, "accessory_kwh", KWH(s->e_accessory_j), true);
  jnum(fp, "battery_loss_kwh", KWH(s->e_resistive_j), true);
  jnum(fp, "traction_kwh_per_km", per_km(s->e_traction_j, r), true);
  jnum(fp, "battery_total_kwh_per_km", per_km(s->e_battery_j, r), true);
  jnum(fp, "soc_initial_pct", 100 * r->soc0, true);
  jnum(fp, "soc_final_pct", 100 * s->soc, true);
  jnum(fp, "soc_measured_final_pct", r->soc_meas_final_pct, true);
  jnum(fp, "braking_samples", (double)r->n_braking, true);
  jnum(fp, "beta_mean", r->beta_mean, true);
  jnum(fp, "power_clamped_samples", (double)s->n_power_clamped, true);
  jnum(fp, "torque_limited_samples", (double)s->n_torque_limited, true);
  jnum(fp, "battery_full_samples", (double)s->n_battery_full, true);
  jnum(fp, "battery_full_kwh", KWH(s->e_full_j), true);
  jnum(fp, "current_mse_all_a2", r->mse_current_all, true);
  jnum(fp, "current_mse_neg_a2", r->mse_current_neg, true);
  jnum(fp, "current_rmse_a", r->rmse_current, true);
  jnum(fp, "soc_mse", r->mse_soc, true);
  jnum(fp, "measured_supplied_kwh", KWH(r->m_supplied_j), true);
  jnum(fp, "measured_recovered_kwh", KWH(r->m_recovered_j), true);
  jnum(fp, "measured_total_kwh", KWH(r->m_battery_j), true);
  jnum(fp, "supplied_mse_kwh2", r->mse_e_supplied, true);
  jnum(fp, "recovered_mse_kwh2", r->mse_e_recovered, true);
  jnum(fp, "total_mse_kwh2", r->mse_e_battery, false);
  fputs("}\n", fp);
}

/* ---- compare: Tables 3-6 ---------------------------------------------- */

/* The two columns of Tables 3-5: with FLmRB (fuzzy), without (full). */
static void row2(FILE *fp, const char *label, int prec, double x, double y) {
  fprintf(fp, "  %-30s", label);
  if (prec < 0)
    numg(fp, 14, x), numg(fp, 16, y);
  else
    num(fp, 14, prec, x), num(fp, 16, prec, y);
  fputc('\n', fp);
}

static void head2(FILE *fp, const char *title) {
  fprintf(fp, "\n%s\n  %-30s %14s %16s\n", title, "", "with FLmRB", "without FLmRB");
}

void report_compare(FILE *fp, const trip *t, const vehicle *veh, const run_totals *full,
                    const run_totals *fz) {
  const ev_state *a = &fz->st, *b = &full->st;
  double brk_a = a->e_mech_brake_j + a->e_regen_j, brk_b = b->e_mech_brake_j + b->e_regen_j;
  trip_header(fp, t, veh);
  fprintf(fp, "columns  with FLmRB = --regen fuzzy; without FLmRB = --regen full (100 %% "
          "regeneration up to the motor's limit, the paper's baseline)\n");

  head2(fp, "Table 3: battery current MSE [A^2], all samples and measured I < 0 only");
  if (fz->n_cur) {
    row2(fp, "(all)", 2, fz->mse_current_all, full->mse_current_all);
    row2(fp, "(neg)", 2, fz->mse_current_neg, full->mse_current_neg);
  } else {
    fprintf(fp, "  (no measured current_a in the log)\n");
  }

  head2(fp, "Table 4: battery SOC MSE (SOC as a fraction)");
  if (fz->n_soc)
    row2(fp, "SOC MSE", -1, fz->mse_soc, full->mse_soc);
  else
    fprintf(fp, "  (no measured soc_pct in the log)\n");
  row2(fp, "final SOC [%]", 2, 100 * a->soc, 100 * b->soc);
  if (isfinite(fz->soc_meas_final_pct))
    fprintf(fp, "  %-30s %14.2f\n", "final SOC measured [%]", fz->soc_meas_final_pct);

  head2(fp, "Table 5: traction energy, and energy used in braking");
  row2(fp, "Traction energy [kWh]  total", 2, KWH(a->e_traction_j), KWH(b->e_traction_j));
  row2(fp, "                       per km", 6, per_km(a->e_traction_j, fz),
       per_km(b->e_traction_j, full));
  row2(fp, "Braking energy [kWh]   total", 2, KWH(brk_a), KWH(brk_b));
  row2(fp, "                       per km", 6, per_km(brk_a, fz), per_km(brk_b, full));
  row2(fp, "Braking / traction energy [%]", 2, 100 * brk_a / a->e_traction_j,
       100 * brk_b / b->e_traction_j);
  row2(fp, "Recovered by regen. [kWh]", 2, KWH(a->e_regen_j), KWH(b->e_regen_j));
  row2(fp, "Mechanical brake [kWh]", 2, KWH(a->e_mech_brake_j), KWH(b->e_mech_brake_j));

  fprintf(fp, "\nTable 6: energy supplied by, and recovered to, the battery\n");
  fprintf(fp, "  %-30s %18s %20s\n", "", "with FLmRB", "without FLmRB");
  fprintf(fp, "  %-30s %7s %10s %9s %10s\n", "", "[kWh]", "MSE", "[kWh]", "MSE");
#define ROW6(label, m, x, mx, y, my)                                                     \
  do {                                                                                   \
    fprintf(fp, "  %s\n", label);                                                        \
    if (fz->n_energy)                                                                    \
      fprintf(fp, "  %-30s", "  measured"), num(fp, 7, 2, KWH(m)), fprintf(fp, " %10s", ""), \
          num(fp, 9, 2, KWH(m)), fputc('\n', fp);                                        \
    fprintf(fp, "  %-30s", "  simulated"), num(fp, 7, 2, KWH(x)), numg(fp, 10, mx),     \
        num(fp, 9, 2, KWH(y)), numg(fp, 10, my), fputc('\n', fp);                       \
  } while (0)
  ROW6("Energy supplied (eq 18)", fz->m_supplied_j, a->e_supplied_j, fz->mse_e_supplied,
       b->e_supplied_j, full->mse_e_supplied);
  ROW6("Energy recovered (eq 19)", fz->m_recovered_j, a->e_regenerated_j,
       fz->mse_e_recovered, b->e_regenerated_j, full->mse_e_recovered);
  ROW6("Total energy (eq 20)", fz->m_battery_j, a->e_battery_j, fz->mse_e_battery,
       b->e_battery_j, full->mse_e_battery);
#undef ROW6
  if (fz->n_energy)
    fprintf(fp, "  (MSE: of the cumulative energy curves over the trip, [kWh^2])\n");
  else
    fprintf(fp, "  (no measured current_a and voltage_v in the log)\n");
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
