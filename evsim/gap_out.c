/* gap_out.c: what `evsim gap` prints: the text report on stdout and the
 * JSON (--json; the schema is the README's).  A figure with nothing to
 * compare is "-" in the text and null in the JSON, and a parameter the
 * data do not pin down is "not identifiable". */
#include "gap.h"

#include <string.h>

/* The params object of an effect; sd = true writes params_sd, where the
 * fixed set points and time constants of the temperature effects (the
 * vehicle's) have no uncertainty (0). */
static void json_params(json_writer *w, const char *key, const gap_result *r, const double *v,
                        bool sd, const ev_vehicle *veh)
{
  const gap_effect_info *ei = &gap_effects[r->effect];
  json_object(w, key, JSON_INLINE);
  for (int j = 0; j < ei->nparam; j++) json_number(w, ei->pname[j], v[j]);
  if (r->effect == GAP_E_AUX_TEMP) {
    json_number(w, "set_point_c", sd ? 0 : veh->acc_set_point_c);
    json_number(w, "warmup_s", sd ? 0 : veh->acc_warmup_s);
  } else if (r->effect == GAP_E_DRIVE_WARMUP) {
    json_number(w, "warm_c", sd ? 0 : veh->drive_warm_c);
    json_number(w, "warmup_s", sd ? 0 : veh->drive_warmup_s);
  } else if (r->effect == GAP_E_TYRE_WARMUP) {
    json_number(w, "warm_c", sd ? 0 : veh->tyre_warm_c);
    json_number(w, "warmup_m", sd ? 0 : veh->tyre_warmup_m);
  } else if (r->effect == GAP_E_R_TEMP) {
    json_number(w, "ref_c", sd ? 0 : veh->r_ref_c);
  } else if (r->effect == GAP_E_REGEN_COLD) {
    json_number(w, "max_w", sd ? 0 : veh->regen_cold_max_w);
    json_number(w, "cold_c", sd ? 0 : veh->regen_cold_c);
  }
  json_end(w);
}

/* The statistics of one regime or bin, after its name. */
static void json_cell(json_writer *w, const gap_cell *cl)
{
  json_number(w, "share", cl->share);
  json_array(w, "share_ci", JSON_INLINE);
  json_number(w, NULL, cl->lo);
  json_number(w, NULL, cl->hi);
  json_end(w);
  json_number(w, "bias_a", cl->bias);
  json_count(w, "samples", cl->n);
  json_number(w, "energy_error_kwh", cl->energy_kwh);
  json_end(w);
}

static const char *const chan_key[GAP_NCH] = { "current", "voltage", "soc", "motor_torque",
                                                "power_given_logged_drive" };

/* "train", "heldout" or "blocks" */
static const char *trip_role(const gap_ctx *g, const gap_trip *tr)
{
  return tr->is_train ? "train" : strcmp(g->fold_mode, "blocks") == 0 ? "blocks" : "heldout";
}

double gap_shrink_pct(const gap_result *r)
{
  return r->ho_rmse[0] > 0 ? 100 * (r->ho_rmse[0] - r->ho_rmse[1]) / r->ho_rmse[0] : NAN_D;
}

static void json_summary(json_writer *w, const char *key, const gap_summary *s, bool energies)
{
  json_object(w, key, JSON_INLINE);
  json_number(w, "rmse_current_a", s->rmse);
  json_number(w, "energy_error_pct", s->energy_pct);
  json_number(w, "soc_end_error_pp", s->soc_end_pp);
  if (energies) {
    json_number(w, "energy_measured_kwh", s->e_meas_kwh);
    json_number(w, "energy_simulated_kwh", s->e_sim_kwh);
  }
  json_end(w);
}

/* The schema is the README's (stable): one trip, regime, bin, segment or
 * effect a line. */
void gap_write_json(const gap_ctx *g, FILE *fp, bool one_line)
{
  json_writer w;
  json_begin(&w, fp);
  w.compact = one_line;
  json_object(&w, NULL, JSON_BLOCK);
  json_summary(&w, "baseline", &g->sum0, true);
  json_summary(&w, "final", &g->sum1, false);
  json_string(&w, "heldout", g->fold_mode);
  json_count(&w, "folds", (size_t)g->nfold);
  json_count(&w, "fold_deals", (size_t)g->nrep);
  json_count(&w, "fold_seed", (size_t)g->fold_seed);
  json_array(&w, "scored", JSON_INLINE);
  for (int c = 0; c < GAP_NCH; c++)
    if (g->use[c]) json_string(&w, NULL, chan_key[c]);
  json_end(&w);
  json_number(&w, "time_lag_s", g->res[GAP_E_TIME_LAG].par[0]);
  json_array(&w, "notes", JSON_INLINE);
  for (int k = 0; k < g->nundone; k++) json_string(&w, NULL, g->undone[k]);
  json_end(&w);
  const gap_accessory *ac = &g->acc;
  json_object(&w, "accessory", JSON_INLINE);
  json_number(&w, "energy_kwh", ac->kwh);
  json_number(&w, "sd_kwh", ac->sd_kwh);
  json_number(&w, "fold_sd_kwh", ac->fold_sd_kwh);
  json_number(&w, "fitted_kwh", ac->fitted_kwh);
  json_bool(&w, "in_model", ac->in_model);
  json_string(&w, "effect", ac->effect >= 0 ? gap_effects[ac->effect].name : NULL);
  json_string(&w, "confounder", ac->confounder >= 0 ? gap_effects[ac->confounder].name : NULL);
  json_number(&w, "correlation", ac->confounder >= 0 ? ac->rho : NAN_D);
  json_number(&w, "balance_kwh", ac->balance_kwh);
  json_number(&w, "standstill_s", ac->still_s);
  json_number(&w, "standstill_w", ac->still_w);
  json_number(&w, "measured_s", ac->measured_s);
  json_bool(&w, "logged_drive", ac->cond);
  json_string(&w, "verdict", ac->verdict);
  json_string(&w, "why", ac->why);
  json_end(&w);
  json_array(&w, "trips", JSON_BLOCK);
  for (size_t t = 0; t < g->ntr; t++) {
    const gap_trip *tr = &g->tr[t];
    json_object(&w, NULL, JSON_INLINE);
    json_string(&w, "trip", tr->path);
    json_string(&w, "role", trip_role(g, tr));
    if (tr->fold >= 0) json_count(&w, "fold", (size_t)tr->fold + 1);
    json_bool(&w, "logged_drive", tr->cond);
    json_number(&w, "duration_s", tr->time[tr->n - 1] - tr->time[0]);
    json_number(&w, "distance_km", tr->dist[tr->n - 1] / 1000);
    json_summary(&w, "baseline", &tr->sum[0], false);
    json_summary(&w, "final", &tr->sum[1], false);
    if (tr->has_ho) json_summary(&w, "heldout", &tr->ho, false);
    json_end(&w);
  }
  json_end(&w);
  json_array(&w, "regimes", JSON_BLOCK);
  for (int c = 0; c < GAP_NREGIME; c++) {
    json_object(&w, NULL, JSON_INLINE);
    json_string(&w, "name", g->cells[c].name);
    json_cell(&w, &g->cells[c]);
  }
  json_end(&w);
  json_array(&w, "bins", JSON_BLOCK);
  for (int c = GAP_NREGIME; c < g->ncell; c++) {
    json_object(&w, NULL, JSON_INLINE);
    json_string(&w, "variable", g->cells[c].group);
    json_string(&w, "bin", g->cells[c].name);
    json_cell(&w, &g->cells[c]);
  }
  json_end(&w);
  json_array(&w, "segments", JSON_BLOCK);
  for (size_t j = 0; j < g->nseg; j++) {
    const gap_seg *s = &g->seg[j];
    json_object(&w, NULL, JSON_INLINE);
    json_string(&w, "trip", g->tr[s->trip].path);
    json_number(&w, "t_start_s", s->t0);
    json_number(&w, "t_end_s", s->t1);
    json_number(&w, "distance_km", s->km);
    json_number(&w, "mean_residual_a", s->mean);
    json_end(&w);
  }
  json_end(&w);
  json_array(&w, "effects", JSON_BLOCK);
  for (int k = 0; k < GAP_EFFECT_COUNT; k++) {
    const gap_result *r = &g->res[g->rank[k]];
    json_object(&w, NULL, JSON_INLINE);
    json_string(&w, "name", gap_effects[r->effect].name);
    json_params(&w, "params", r, r->par, false, &g->m->veh.v);
    json_params(&w, "params_sd", r, r->sd, true, &g->m->veh.v);
    json_number(&w, "energy_kwh", r->energy_kwh);
    json_number(&w, "heldout_rmse_before", r->ho_rmse[0]);
    json_number(&w, "heldout_rmse_after", r->ho_rmse[1]);
    json_number(&w, "shrink_pct", gap_shrink_pct(r));
    json_bool(&w, "selected", r->selected);
    json_bool(&w, "applicable", r->fitted);
    json_bool(&w, "screened", r->screened);
    json_bool(&w, "forced", g->forced[r->effect]);
    json_bool(&w, "held_back", r->held_back);
    json_bool(&w, "undone", r->undone > 0);
    json_number(&w, "heldout_energy_error_pct_before", r->ho_energy[0]);
    json_number(&w, "heldout_energy_error_pct_after", r->ho_energy[1]);
    json_number(&w, "heldout_soc_rmse_pp_before", r->ho_soc[0]);
    json_number(&w, "heldout_soc_rmse_pp_after", r->ho_soc[1]);
    json_number(&w, "heldout_voltage_rmse_v_before", r->ho_volt[0]);
    json_number(&w, "heldout_voltage_rmse_v_after", r->ho_volt[1]);
    json_number(&w, "delta_bic", r->dbic);
    json_count(&w, "round", (size_t)r->round);
    json_count(&w, "fit_passes", (size_t)r->nsim_fit);
    json_array(&w, "group", JSON_INLINE);
    for (int e = 0; e < GAP_EFFECT_COUNT; e++)
      if (g->res[e].group == r->group && g->res[e].applicable)
        json_string(&w, NULL, gap_effects[e].name);
    json_end(&w);
    json_string(&w, "joint_with",
                r->joint_with >= 0 && r->selected ? gap_effects[r->joint_with].name : NULL);
    json_end(&w);
  }
  json_end(&w);
  json_object(&w, "collinearity", JSON_BLOCK);
  for (int a = 0; a < GAP_EFFECT_COUNT; a++)
    for (int b = a + 1; b < GAP_EFFECT_COUNT; b++)
      if (g->cosm[a][b] != 0 && fabs(g->cosm[a][b]) >= 0.5) {
        char key[64];
        snprintf(key, sizeof key, "%s|%s", gap_effects[a].name, gap_effects[b].name);
        json_number(&w, key, g->cosm[a][b]);
      }
  json_end(&w);
  json_end(&w);
}

/* A parameter the data do not pin down (a cap never reached, a Hessian
 * that is not positive definite) is said to be so, never "+- nan" or
 * "inf" (issue 15 #13). */
static void print_params(FILE *fp, const gap_result *r)
{
  const gap_effect_info *ei = &gap_effects[r->effect];
  for (int j = 0; j < ei->nparam; j++) {
    fprintf(fp, "%s%s", j ? " " : "", ei->pname[j]);
    if (!isfinite(r->par[j])) fputs(" not identifiable", fp);
    else if (!isfinite(r->sd[j])) fprintf(fp, "=%.4g (not identifiable)", r->par[j]);
    else fprintf(fp, "=%.4g +- %.2g", r->par[j], r->sd[j]);
  }
}

/* x in printf format f, or "-" when it is not a number (nothing measured
 * to compare with), into b. */
typedef struct { char s[48]; } numbuf;
static const char *fx(numbuf *b, const char *f, double x)
{
  if (isfinite(x)) snprintf(b->s, sizeof b->s, f, x);
  else snprintf(b->s, sizeof b->s, "-");
  return b->s;
}

/* "rmse R A, energy error E % (...), soc end error S pp" of a summary */
static void print_summary(FILE *fp, const gap_summary *s)
{
  numbuf b[5];
  fprintf(fp, "current rmse %s A, energy error %s %% (measured %s kWh, simulated %s kWh), ",
          fx(&b[0], "%.3f", s->rmse), fx(&b[1], "%+.2f", s->energy_pct),
          fx(&b[2], "%.3f", s->e_meas_kwh), fx(&b[3], "%.3f", s->e_sim_kwh));
  if (isfinite(s->soc_end_pp)) fprintf(fp, "soc end error %+.2f pp\n", s->soc_end_pp);
  else fputs("no measured soc\n", fp);
}

static void print_cell(FILE *fp, const gap_cell *cl)
{
  numbuf b[4];
  fprintf(fp, " %7.1f%% [%7s, %7s] %9s %9zu %10s\n", 100 * cl->share,
          fx(&b[0], "%.1f%%", 100 * cl->lo), fx(&b[1], "%.1f%%", 100 * cl->hi),
          fx(&b[2], "%.2f", cl->bias), cl->n, fx(&b[3], "%.3f", cl->energy_kwh));
}

/* "5 folds of trips, 3 deals (--fold-seed 1)" and the like */
static const char *heldout_words(const gap_ctx *g, char *buf, size_t len)
{
  if (g->ntrain > 0) snprintf(buf, len, "the trips before --train");
  else
    snprintf(buf, len, "%d folds of %s, %d deal%s (--fold-seed %llu)", g->nfold,
             strcmp(g->fold_mode, "blocks") == 0 ? "60 s blocks" : "trips", g->nrep,
             g->nrep > 1 ? "s" : "", (unsigned long long)g->fold_seed);
  return buf;
}

void gap_write_text(const gap_ctx *g, FILE *fp)
{
  numbuf b[8];
  fprintf(fp, "gap: %zu trip(s); %s regeneration; held out: %s; scored:", g->ntr,
          ev_regen_name(g->m->regen), heldout_words(g, b[0].s, sizeof b[0].s));
  static const char *const words[GAP_NCH] = { "current", "voltage", "soc", "motor torque",
                                              "battery power given the logged drive" };
  for (int c = 0, k = 0; c < GAP_NCH; c++)
    if (g->use[c]) fprintf(fp, "%s %s", k++ ? "," : "", words[c]);
  fputc('\n', fp);
  fputs("baseline: ", fp);
  print_summary(fp, &g->sum0);
  fprintf(fp, "time lag: %s s (%s)\n", fx(&b[0], "%.2f", g->res[GAP_E_TIME_LAG].par[0]),
          g->res[GAP_E_TIME_LAG].selected ? "removed" : "not material");
  fprintf(fp, "\nwhere (residual = measured - simulated current):\n");
  fprintf(fp, "  %-20s %8s %17s %9s %9s %10s\n", "regime", "share", "95% CI", "bias A",
          "samples", "dE kWh");
  for (int c = 0; c < GAP_NREGIME; c++) {
    fprintf(fp, "  %-20s", g->cells[c].name);
    print_cell(fp, &g->cells[c]);
  }
  /* the largest bins of each variable */
  for (int c = GAP_NREGIME; c < g->ncell; c++) {
    const gap_cell *cl = &g->cells[c];
    if (cl->n == 0 || cl->share < 0.15) continue;
    fprintf(fp, "  %-9s %-10s", cl->group, cl->name);
    print_cell(fp, cl);
  }
  fprintf(fp, "\nworst segments:\n");
  for (size_t j = 0; j < g->nseg; j++) {
    const gap_seg *s = &g->seg[j];
    fprintf(fp, "  %s  %.1f-%.1f s  %.2f km  mean residual %+.2f A\n", g->tr[s->trip].path,
            s->t0, s->t1, s->km, s->mean);
  }
  fprintf(fp, "\nwhich (cross-validated, %s):\n", heldout_words(g, b[0].s, sizeof b[0].s));
  fprintf(fp, "  %-20s %-3s %9s %9s %7s %9s %9s  %s\n", "effect", "sel", "rmse", "after",
          "shrink", "dBIC", "kWh", "params");
  for (int k = 0; k < GAP_EFFECT_COUNT; k++) {
    const gap_result *r = &g->res[g->rank[k]];
    if (!r->fitted) {
      fprintf(fp, "  %-20s n/a  (%s)\n", gap_effects[r->effect].name,
              !g->enabled[r->effect] ? "not in --effects"
              : r->effect == GAP_E_AUX_TEMP ? "needs ambient_c below the set point"
              : r->effect == GAP_E_CAPACITY ? "needs soc_pct"
              : r->effect == GAP_E_R_TEMP || r->effect == GAP_E_REGEN_COLD ? "needs battery_c"
              : "the logs do not exercise it");
      continue;
    }
    fprintf(fp, "  %-20s %-3s %9s %9s %7s %9s %9s  ", gap_effects[r->effect].name,
            r->selected ? "yes" : "no", fx(&b[0], "%.3f", r->ho_rmse[0]),
            fx(&b[1], "%.3f", r->ho_rmse[1]), fx(&b[2], "%.1f%%", gap_shrink_pct(r)),
            fx(&b[3], "%.1f", r->dbic), fx(&b[4], "%.3f", r->energy_kwh));
    print_params(fp, r);
    for (int e = 0; e < GAP_EFFECT_COUNT; e++)
      if (e != r->effect && g->res[e].group == r->group && g->res[e].applicable)
        fprintf(fp, " [collinear with %s]", gap_effects[e].name);
    if (r->joint_with >= 0 && r->selected)
      fprintf(fp, " [jointly with %s]", gap_effects[r->joint_with].name);
    if (r->held_back) fputs(" [held back: the held-out energy error grows with it]", fp);
    if (r->undone) fprintf(fp, " [undone with round %d: the energy error grew]", r->undone);
    if (g->forced[r->effect]) fputs(" [forced]", fp);
    fputc('\n', fp);
  }
  for (int k = 0; k < g->nundone; k++) fprintf(fp, "note: %s\n", g->undone[k]);
  const gap_accessory *ac = &g->acc;
  fprintf(fp, "\naccessory: %s: %s\n", ac->verdict, ac->why);
  if (ac->effect >= 0)
    fprintf(fp, "  %s kWh +- %s (curvature), +- %s (over the folds) over the %.1f min with a "
            "measured current, %s\n", fx(&b[0], "%.3f", ac->kwh), fx(&b[1], "%.3f", ac->sd_kwh),
            fx(&b[2], "%.3f", ac->fold_sd_kwh), ac->measured_s / 60,
            ac->in_model ? "in the model" : "not in the model");
  fprintf(fp, "  evidence: %.0f s at standstill, %s W beyond the model's accessory power there",
          ac->still_s, fx(&b[0], "%.0f", ac->still_w));
  if (ac->cond)
    fprintf(fp, "; power balance given the logged drive %s kWh", fx(&b[1], "%.3f", ac->balance_kwh));
  fputc('\n', fp);
  if (g->ntr > 1) {
    fprintf(fp, "\nper trip (baseline -> with the selected effects; held out: fitted without "
            "the trip):\n");
    for (size_t t = 0; t < g->ntr; t++) {
      const gap_trip *tr = &g->tr[t];
      fprintf(fp, "  %-40s %-7s rmse %7s -> %7s A, energy %7s -> %7s %%, held out %7s %%\n",
              tr->path, trip_role(g, tr), fx(&b[0], "%.3f", tr->sum[0].rmse),
              fx(&b[1], "%.3f", tr->sum[1].rmse), fx(&b[2], "%+.2f", tr->sum[0].energy_pct),
              fx(&b[3], "%+.2f", tr->sum[1].energy_pct),
              tr->has_ho ? fx(&b[4], "%+.2f", tr->ho.energy_pct) : "-");
    }
  }
  fprintf(fp, "\nhow far: current rmse %s -> %s A, energy error %s -> %s %%, ",
          fx(&b[0], "%.3f", g->sum0.rmse), fx(&b[1], "%.3f", g->sum1.rmse),
          fx(&b[2], "%+.2f", g->sum0.energy_pct), fx(&b[3], "%+.2f", g->sum1.energy_pct));
  if (isfinite(g->sum0.soc_end_pp))
    fprintf(fp, "soc end error %+.2f -> %+.2f pp (all trips)\n", g->sum0.soc_end_pp,
            g->sum1.soc_end_pp);
  else
    fputs("no measured soc (all trips)\n", fp);
  fprintf(fp, "(%ld battery passes)\n", g->nsim);
}

