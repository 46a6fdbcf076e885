/* ev_eq.h: the equations of Maia et al. (2015), section 3, each written
 * once, as inline functions of plain numbers.  The subsystem functions of
 * ev.c (ev_wheel_gear, ev_power_driver, ev_coulomb_count, ...) and the
 * trip kernel of ev_trip.c (and so ev_step) are compositions of these;
 * neither writes an equation of its own.  Internal to the runtime.
 *
 * Arguments are the sample's precomputed factors where the kernel keeps
 * them per sample (g cos alpha, g sin alpha, rho v^2 / 2), so that one
 * form serves a single sample and a vector of them.
 */
#ifndef EV_EQ_H
#define EV_EQ_H

#include "ev.h"

/* eq 1: F_te = mu_rr m g cos(alpha) + C_d A rho v^2 / 2 + m g sin(alpha)
 * + (m + m_I) a, from mu_m = mu_rr m, cda = C_d A, the mass m, mtot =
 * m + m_I, and the sample's gc = g cos(alpha), gs = g sin(alpha), ad =
 * rho v^2 / 2 and a. */
static inline double ev_eq1(double mu_m, double cda, double m, double mtot, double gc,
                            double gs, double ad, double a)
{
  return mu_m * gc + cda * ad + m * gs + mtot * a;
}

/* eq 3: tau_g = F_te r / (G eta_t) when F_te > 0 (the motor supplies the
 * transmission's loss), F_te r eta_t / G otherwise (it receives less);
 * rg = r / G. */
static inline double ev_eq3(double f_te, double rg, double eta_t)
{
  double t = f_te * rg;
  return f_te > 0 ? t / eta_t : t * eta_t;
}

/* eq 4-5: the motor torque asked for.  Traction: tau_g, cut at tau_max
 * (*limited = 1).  Braking: beta tau_g (eq 5; beta = 1 is eq 4's full
 * regeneration, 0 none, NaN read as 0), held at tau_min. */
static inline double ev_eq45(double tg, double beta, double tmax, double tmin, int *limited)
{
  double req = 0;
  *limited = 0;
  if (tg > 0) {
    req = tg;
    if (req > tmax) {
      req = tmax;
      *limited = 1;
    }
  } else if (tg < 0) {
    req = beta > 0 ? (beta < 1 ? beta : 1) * tg : 0;
    if (req < tmin) req = tmin;
  }
  return req;
}

/* eq 6: the mechanical brake's share, tau_mech = tau_g - tau_req when
 * braking (<= 0), else 0. */
static inline double ev_eq6(double tg, double req)
{
  return tg < 0 ? tg - req : 0;
}

/* eq 7 without P_acc: the motor's electrical power, tau_req omega / eta_m
 * in traction, tau_req omega eta_m in braking (negative). */
static inline double ev_eq7(double req, double omega, double eta)
{
  double pm = req * omega;
  return req > 0 ? pm / eta : pm * eta;
}

/* eq 12: soc - eff I dt / (3600 C), eff = 1 for discharge (I > 0) and
 * eta_b for charge. */
static inline double ev_eq12(double soc, double current_a, double dt_s, double capacity_ah,
                             double charge_eff)
{
  double eff = current_a < 0 ? charge_eff : 1.0;
  return soc - eff * current_a * dt_s / (3600.0 * capacity_ah);
}

/* ---- the motor map: bilinear over (|torque|, |rpm|), clamped --------- */

static inline double ev_clamp(double x, double lo, double hi)
{
  return x < lo ? lo : x > hi ? hi : x;
}

/* The grid cell of xv (already clamped to the grid): the first i >= from
 * with xv <= x[i + 1], at most n - 2. */
static inline int ev_grid_cell(const double *x, int n, double xv, int from)
{
  int i = from;
  while (i < n - 2 && xv > x[i + 1]) i++;
  return i;
}

/* The rpm cell j of |rpm| and its weight w within it. */
static inline void ev_map_rpm(const ev_eff_map *m, double rpm, int *j, double *w)
{
  double s = ev_clamp(rpm < 0 ? -rpm : rpm, m->rpm[0], m->rpm[m->n_rpm - 1]);
  *j = ev_grid_cell(m->rpm, m->n_rpm, s, 0);
  *w = (s - m->rpm[*j]) / (m->rpm[*j + 1] - m->rpm[*j]);
}

/* The efficiency at |torque| in rpm cell j, weight w; the torque row is
 * searched from row `from` (0, or a row known not to be past it). */
static inline double ev_map_eff(const ev_eff_map *m, double torque, int j, double w, int from)
{
  double t = ev_clamp(torque < 0 ? -torque : torque, m->torque_nm[0],
                      m->torque_nm[m->n_torque - 1]);
  int i = ev_grid_cell(m->torque_nm, m->n_torque, t, from);
  double u = (t - m->torque_nm[i]) / (m->torque_nm[i + 1] - m->torque_nm[i]);
  double lo = m->eff[i][j] + w * (m->eff[i][j + 1] - m->eff[i][j]);
  double hi = m->eff[i + 1][j] + w * (m->eff[i + 1][j + 1] - m->eff[i + 1][j]);
  return lo + u * (hi - lo);
}

#endif
