/* sim.c: one run of a trip through the runtime's EV model (runtime/ev.h).
 *
 * Each log row is one ev_step whose inputs are held until the next row
 * (dt_i = t_(i+1) - t_i, the last row 0): the paper's rectangle rule.  So
 * the simulated SOC printed at row i is the SOC at t_i, which is what the
 * log's soc_pct at row i is compared with, and the measured energies of
 * eq 18-20 are summed with the same weights as the simulated ones.
 *
 * Under --regen fuzzy, beta is asked of the beta source only on braking
 * samples (tau_g < 0), the only ones it acts on: eq 5 reads it nowhere
 * else, and a 770-rule interpreter is the costliest part of a step.
 *
 * The accessory power of a step is the log's aux_w plus the vehicle's
 * accessory_base_w when the log has aux_w, else accessory_power_w.
 *
 * With the vehicle's weather keys (evsim.h) and an ambient_c channel, the
 * air density and rolling resistance of each step come from the ambient
 * temperature (vehicle_env); a missing ambient sample holds the last one
 * seen (leading ones take the first), as evsim gap does.
 */
#include "evsim.h"

#include <math.h>
#include <string.h>

static double first_finite(const double *x, size_t n) {
  for (size_t i = 0; x && i < n; i++)
    if (isfinite(x[i]))
      return x[i];
  return NAN_D;
}

void sim_run(const vehicle *veh, const trip *t, const sim_options *opt, sample *out,
             run_totals *tot) {
  const double *time = t->ch[CH_TIME], *spd = t->ch[CH_SPEED];
  const double *mi = t->ch[CH_CURRENT], *mv = t->ch[CH_VOLTAGE], *ms = t->ch[CH_SOC];
  const double *aux = t->ch[CH_AUX];
  const double *amb = vehicle_env_varies(veh) ? t->ch[CH_AMBIENT] : NULL;
  ev_vehicle vw = veh->v;   /* this step's weather, when amb */
  const ev_vehicle *v = amb ? &vw : &veh->v;
  double amb_c = first_finite(amb, t->n);
  double soc0 = opt->soc0_pct, beta_sum = 0;
  double cum_ms = 0, cum_mr = 0, cum_mb = 0; /* measured cumulative energies, J */
  double se_s = 0, se_r = 0, se_b = 0, se_ia = 0, se_in = 0, se_soc = 0;
  ev_state *st = &tot->st;

  memset(tot, 0, sizeof *tot);
  tot->regen = opt->regen;
  if (isfinite(soc0)) {
    tot->soc0_from = "--soc0";
  } else if (isfinite(first_finite(ms, t->n))) {
    soc0 = first_finite(ms, t->n);
    tot->soc0_from = "the log";
  } else {
    /* not 100 %: eq 10's ln(1 - SOC) makes E_oc fall steeply near full */
    soc0 = 90;
    tot->soc0_from = "default, no soc_pct in the log; --soc0 sets it";
  }
  tot->soc0 = soc0 / 100;
  ev_state_init(st, tot->soc0);
  tot->soc_meas_final_pct = NAN_D;

  for (size_t i = 0; i < t->n; i++) {
    ev_input in;
    ev_out o;
    double beta = NAN_D;
    bool braking;
    in.speed_ms = spd[i] / 3.6;
    in.accel_ms2 = t->accel[i];
    in.grade_pct = t->grade[i];
    in.dt_s = i + 1 < t->n ? time[i + 1] - time[i] : 0;
    in.aux_w = aux ? aux[i] + veh->accessory_base_w : v->accessory_power_w;
    in.beta = 1;
    if (amb) {
      if (isfinite(amb[i]))
        amb_c = amb[i];
      vehicle_env(veh, amb_c, &vw.air_density_kg_m3, &vw.rolling_resistance);
    }
    if (opt->regen == EV_REGEN_FUZZY) {
      ev_wheel_out w;
      ev_wheel_gear(v, in.speed_ms, in.accel_ms2, in.grade_pct, &w);
      if (w.torque_gearbox_nm < 0)
        in.beta = opt->beta->fn(opt->beta->ctx, ev_accel_g(v, in.accel_ms2), t->jerk[i],
                                in.grade_pct);
    }
    ev_step(v, opt->regen, &in, st, &o);
    braking = o.torque_gearbox_nm < 0;
    if (braking) {
      beta = opt->regen == EV_REGEN_FUZZY ? in.beta : opt->regen == EV_REGEN_FULL ? 1 : 0;
      beta_sum += beta;
      tot->n_braking++;
    }
    if (out) {
      sample *s = &out[i];
      s->time_s = time[i];
      s->distance_m = t->dist_m[i];
      s->speed_kmh = spd[i];
      s->accel_ms2 = t->accel[i];
      s->jerk_ms3 = t->jerk[i];
      s->grade_pct = t->grade[i];
      s->beta = beta;
      s->torque_gearbox_nm = o.torque_gearbox_nm;
      s->torque_motor_nm = o.torque_motor_nm;
      s->torque_mech_nm = o.torque_mech_nm;
      s->motor_efficiency = o.motor_efficiency;
      s->power_w = o.power_w;
      s->current_a = o.current_a;
      s->voltage_v = o.voltage_v;
      s->soc_pct = 100 * o.soc;
    }
    /* Tables 3 and 4 */
    if (mi && isfinite(mi[i])) {
      double d = o.current_a - mi[i];
      se_ia += d * d;
      tot->n_cur++;
      if (mi[i] < 0) {
        se_in += d * d;
        tot->n_cur_neg++;
      }
    }
    if (ms && isfinite(ms[i])) {
      double d = o.soc - ms[i] / 100;
      se_soc += d * d;
      tot->n_soc++;
      tot->soc_meas_final_pct = ms[i];
    }
    /* Table 6: measured eq 18-20 and the MSE of the cumulative curves */
    if (mi && mv) {
      if (isfinite(mi[i]) && isfinite(mv[i])) {
        double p = mi[i] * mv[i] * in.dt_s;
        if (mi[i] > 0)
          cum_ms += p;
        else
          cum_mr -= p;
        cum_mb += p;
      }
      {
        double ds = (st->e_supplied_j - cum_ms) / 3.6e6;
        double dr = (st->e_regenerated_j - cum_mr) / 3.6e6;
        double db = (st->e_battery_j - cum_mb) / 3.6e6;
        se_s += ds * ds, se_r += dr * dr, se_b += db * db;
        tot->n_energy++;
      }
    }
  }
  tot->beta_mean = tot->n_braking ? beta_sum / (double)tot->n_braking : NAN_D;
  tot->mse_current_all = tot->n_cur ? se_ia / (double)tot->n_cur : NAN_D;
  tot->rmse_current = sqrt(tot->mse_current_all);
  tot->mse_current_neg = tot->n_cur_neg ? se_in / (double)tot->n_cur_neg : NAN_D;
  tot->mse_soc = tot->n_soc ? se_soc / (double)tot->n_soc : NAN_D;
  tot->m_supplied_j = tot->n_energy ? cum_ms : NAN_D;
  tot->m_recovered_j = tot->n_energy ? cum_mr : NAN_D;
  tot->m_battery_j = tot->n_energy ? cum_mb : NAN_D;
  tot->mse_e_supplied = tot->n_energy ? se_s / (double)tot->n_energy : NAN_D;
  tot->mse_e_recovered = tot->n_energy ? se_r / (double)tot->n_energy : NAN_D;
  tot->mse_e_battery = tot->n_energy ? se_b / (double)tot->n_energy : NAN_D;
}

/* A log's accessory channel is suspect when it claims more of the battery
 * than a moving car can spare (TripA06: heating 4.7 of 5.0 kWh at 30 degC),
 * or more than the battery gives at standstill. */
void sim_check_aux(const vehicle *veh, const trip *t) {
  const double *aux = t->ch[CH_AUX], *mi = t->ch[CH_CURRENT], *mv = t->ch[CH_VOLTAGE];
  const double *time = t->ch[CH_TIME];
  double e_aux = 0, e_bat = 0;
  size_t nstill = 0, nover = 0;
  if (!aux || !mi || !mv)
    return;
  for (size_t i = 0; i + 1 < t->n; i++) {
    double dt = time[i + 1] - time[i], a = aux[i] + veh->accessory_base_w, p;
    if (!isfinite(mi[i]) || !isfinite(mv[i]))
      continue;
    p = mi[i] * mv[i];
    e_aux += a * dt;
    e_bat += p * dt;
    if (t->ch[CH_SPEED][i] == 0) {
      nstill++;
      nover += a > p + 500;
    }
  }
  if (e_bat > 0 && e_aux > 0.6 * e_bat && t->dist_m[t->n - 1] > 1000)
    diag_warning(t->path, 0, "accessory power (aux_w + accessory_base_w) is %.0f %% of the "
                 "measured battery energy (%.2f of %.2f kWh) over %.1f km: the accessory "
                 "channel looks implausible", 100 * e_aux / e_bat, e_aux / 3.6e6,
                 e_bat / 3.6e6, t->dist_m[t->n - 1] / 1000);
  else if (nstill >= 100 && nover > nstill / 2)
    diag_warning(t->path, 0, "at standstill the accessory power exceeds the measured battery "
                 "power by more than 500 W on %zu of %zu samples: the accessory channel "
                 "looks implausible", nover, nstill);
}
