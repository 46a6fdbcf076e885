/* ev_trip.c: the trip kernel (see ev_trip.h), and ev_step, which is the
 * kernel on one sample.
 *
 * Each stage is a loop over one per-sample function (drive_one,
 * battery_one, books_one), written once and inlined into the loops and
 * into ev_step alike; the equations in them are ev_eq.h's.  The loops
 * keep per-trip constants (drive_c, battery_c) out of the sample's work;
 * optional outputs cost a predictable branch.  Freestanding: libm only.
 */
#include <math.h>

#include "ev_eq.h"
#include "ev_trip.h"

void ev_ext_neutral(const ev_vehicle *veh, ev_ext *x)
{
  ev_ext z = { 0 };
  *x = z;
  x->rolling_scale = 1;
  x->drag_scale = 1;
  x->grade_offset_pct = veh->grade_offset_pct;
  x->regen_cutoff_kmh = veh->regen_cutoff_kmh;
  x->regen_ramp_kmh = veh->regen_ramp_kmh;
  x->regen_power_cap_w = veh->regen_power_cap_w > 0 ? veh->regen_power_cap_w : HUGE_VAL;
  x->regen_cold_w_per_k = veh->regen_cold_w_per_k;
  x->motor_eff_scale = veh->efficiency_scale > 0 ? veh->efficiency_scale : 1;
  x->aux_w_per_degc = veh->acc_temp_coeff_w_per_k;
  x->aux_warmup_w_per_degc = veh->acc_warmup_w_per_k;
  x->battery_r_scale = 1;
  x->capacity_ah = veh->capacity_ah;
  x->drive_cold_n_per_k = veh->drive_cold_n_per_k;
  x->tyre_cold_per_k = veh->tyre_cold_per_k;
  x->battery_r_b_k = veh->r_temp_b_k;
}

/* ------------------------------------------------------------ tables */

/* dE_oc/dSOC of eq 10 */
static double ocv_slope(const ev_vehicle *v, double s)
{
  const double *k = v->k;
  return k[1] / (s * s) - k[2] + k[3] / s - k[4] / (1 - s);
}

void ev_tables_init(ev_tables *tb, const ev_vehicle *veh)
{
  /* The 1/s and log(1-s) terms bend hard near the ends; the table covers
   * the range real batteries use and the exact formula the rest. */
  tb->ocv_lo = 0.02;
  tb->ocv_hi = 0.995;
  tb->ocv_h = (tb->ocv_hi - tb->ocv_lo) / EV_OCV_N;
  for (int i = 0; i <= EV_OCV_N; i++) {
    double s = tb->ocv_lo + i * tb->ocv_h;
    tb->ocv_e[i] = ev_ocv(veh, s);
    tb->ocv_d[i] = ocv_slope(veh, s) * tb->ocv_h;
  }
  /* tq_cell[b] is the cell of the bucket's lower edge: never past the
   * right cell for any torque in the bucket, so a short forward search
   * from it ends where a search from 0 does. */
  tb->regen_same_rpm = veh->has_map && veh->has_map_regen && veh->map.n_rpm == veh->map_regen.n_rpm;
  for (int j = 0; tb->regen_same_rpm && j < veh->map.n_rpm; j++)
    tb->regen_same_rpm = veh->map.rpm[j] == veh->map_regen.rpm[j];
  tb->tq_bucket = 0;
  for (int b = 0; b <= EV_TQ_RES; b++) tb->tq_cell[b] = 0;
  if (veh->has_map) {
    const ev_eff_map *mp = &veh->map;
    double t0 = mp->torque_nm[0], t1 = mp->torque_nm[mp->n_torque - 1];
    tb->tq_bucket = (t1 - t0) / EV_TQ_RES;
    for (int b = 0; b <= EV_TQ_RES; b++)
      tb->tq_cell[b] = ev_grid_cell(mp->torque_nm, mp->n_torque, t0 + b * tb->tq_bucket, 0);
  }
}

static inline double ocv_at(const ev_tables *tb, const ev_vehicle *veh, double soc)
{
  if (!tb || !(soc >= tb->ocv_lo && soc < tb->ocv_hi)) return ev_ocv(veh, soc);
  double x = (soc - tb->ocv_lo) / tb->ocv_h;
  int i = (int)x;
  if (i >= EV_OCV_N) i = EV_OCV_N - 1;
  double t = x - i, t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * tb->ocv_e[i] + (t3 - 2 * t2 + t) * tb->ocv_d[i] +
         (-2 * t3 + 3 * t2) * tb->ocv_e[i + 1] + (t3 - t2) * tb->ocv_d[i + 1];
}

double ev_tables_ocv(const ev_tables *tb, const ev_vehicle *veh, double soc)
{
  return ocv_at(tb, veh, soc);
}

/* The motor efficiency at a torque in the sample's rpm cell: the map's
 * bilinear value, its torque row found from the bucket table when there
 * is one (the same cells and arithmetic, so the same bits).  Braking with
 * a generating-side map: that map, its rpm cell found from omega unless
 * its grid is the traction map's (and so the sample's). */
static inline double eff_at(const ev_tables *tb, const ev_vehicle *veh, double torque, int j,
                            double w, double omega)
{
  if (torque < 0 && veh->has_map_regen) {
    const ev_eff_map *mr = &veh->map_regen;
    if (!(tb && tb->regen_same_rpm)) ev_map_rpm(mr, omega * EV_RPM_PER_RAD_S, &j, &w);
    return ev_map_eff(mr, torque, j, w, 0);
  }
  if (!veh->has_map) return veh->efficiency;
  const ev_eff_map *mp = &veh->map;
  int from = 0;
  if (tb && tb->tq_bucket > 0) {
    double t = ev_clamp(fabs(torque), mp->torque_nm[0], mp->torque_nm[mp->n_torque - 1]);
    int b = (int)((t - mp->torque_nm[0]) / tb->tq_bucket);
    if (b > EV_TQ_RES) b = EV_TQ_RES;
    /* one row back: the bucket index may round up at a grid point */
    from = tb->tq_cell[b] > 0 ? tb->tq_cell[b] - 1 : 0;
  }
  return ev_map_eff(mp, torque, j, w, from);
}

/* ------------------------------------------------------------ a trip */

void ev_trip_sample(const ev_vehicle *veh, ev_trip *k, size_t i, double v_ms, double a_ms2,
                    double grade_pct, double dt_s, double beta, double aux_w, double rho)
{
  double al = ev_grade_angle(grade_pct), g = veh->gravity_m_s2;
  k->dt[i] = dt_s;
  k->v[i] = v_ms;
  k->a[i] = a_ms2;
  k->gc[i] = g * cos(al);
  k->gs[i] = g * sin(al);
  k->ad[i] = 0.5 * rho * v_ms * v_ms;
  k->omega[i] = v_ms * veh->gear_ratio / veh->wheel_radius_m;
  k->beta[i] = beta;
  k->aux[i] = aux_w;
  k->rj[i] = 0;
  k->rw[i] = 0;
  if (veh->has_map) ev_map_rpm(&veh->map, k->omega[i] * EV_RPM_PER_RAD_S, &k->rj[i], &k->rw[i]);
}

/* (t_set - t)+ exp(-x / x0), 0 when x0 <= 0 */
static double decay(double t_set, double t, double x, double x0)
{
  double d = t_set - t;
  return d > 0 && x0 > 0 ? d * exp(-x / x0) : 0;
}

void ev_trip_warmup(const ev_vehicle *veh, ev_trip *k, size_t i, double t_s, double s_m,
                    double amb_c, double bat_c, double drive0_c)
{
  double d0 = drive0_c == drive0_c ? drive0_c : amb_c;
  if (k->cold) {
    double d = veh->acc_set_point_c - amb_c;
    k->cold[i] = d > 0 ? d : 0;
  }
  /* the cabin warms from where the car is at the start too: from the
   * ambient after a night out, barely after a trip just ended */
  if (k->warm) k->warm[i] = decay(veh->acc_set_point_c, d0 > amb_c ? d0 : amb_c, t_s, veh->acc_warmup_s);
  if (k->dw) k->dw[i] = decay(veh->drive_warm_c, d0, t_s, veh->drive_warmup_s);
  if (k->tw) k->tw[i] = decay(veh->tyre_warm_c, d0, s_m, veh->tyre_warmup_m);
  if (k->bt) k->bt[i] = 1 / (bat_c + 273.15) - 1 / (veh->r_ref_c + 273.15);
}

/* ------------------------------------------------------------ drive */

typedef struct {
  const ev_vehicle *veh;
  const ev_tables *tb;
  double mass, mtot, mu_m, cda, rg, eta_t, tmax, tmin, cut, ramp, cap, es, cd, sd, kd, kt;
  double cold_max, cold_c, cold_k, inv_ref;   /* the cold pack's cap (cold_k 0: none) */
  int has_cut, has_grade;
} drive_c;

static void drive_init(drive_c *c, const ev_vehicle *veh, const ev_tables *tb, const ev_ext *x)
{
  c->veh = veh;
  c->tb = tb;
  c->mass = veh->mass_kg + x->extra_mass_kg;
  c->mtot = c->mass + ev_inertial_mass(veh);   /* rotating parts: curb mass only */
  c->mu_m = veh->rolling_resistance * x->rolling_scale * c->mass;
  c->cda = veh->frontal_area_m2 * veh->drag_coefficient * x->drag_scale;
  c->rg = veh->wheel_radius_m / veh->gear_ratio;
  c->eta_t = veh->transmission_efficiency;
  c->tmax = veh->max_torque_nm;
  c->tmin = veh->min_torque_nm;
  c->cut = x->regen_cutoff_kmh;
  c->ramp = x->regen_ramp_kmh;
  c->has_cut = c->cut > 0 || c->ramp > 0;
  c->cap = x->regen_power_cap_w;
  c->cold_max = veh->regen_cold_max_w;
  c->cold_c = veh->regen_cold_c;
  c->cold_k = veh->regen_cold_max_w > 0 ? x->regen_cold_w_per_k : 0;
  c->inv_ref = 1 / (veh->r_ref_c + 273.15);
  c->es = x->motor_eff_scale;
  c->kd = x->drive_cold_n_per_k;
  c->kt = x->tyre_cold_per_k;
  /* the grade offset's angle is added to every sample's inclination, as
   * a rotation of the precomputed g cos / g sin */
  c->has_grade = x->grade_offset_pct != 0;
  c->cd = 1;
  c->sd = 0;
  if (c->has_grade) {
    double dg = atan(x->grade_offset_pct / 100.0);
    c->cd = cos(dg);
    c->sd = sin(dg);
  }
}

/* The regeneration share a cut-off leaves at speed v (m/s). */
static inline double cutoff_factor(double v_ms, double cut_kmh, double ramp_kmh)
{
  double v = v_ms * EV_KMH_PER_MS;
  if (v <= cut_kmh) return 0;
  if (v >= cut_kmh + ramp_kmh) return 1;
  return (v - cut_kmh) / ramp_kmh;
}

typedef struct {
  double f, tg, req, eta, pm;
  int limited;
} drive_s;

/* eq 1 for sample i */
static inline double force_one(const drive_c *c, const ev_trip *k, size_t i)
{
  double gc = k->gc[i], gs = k->gs[i];
  if (c->has_grade) {
    double c2 = gc * c->cd - gs * c->sd;
    gs = gs * c->cd + gc * c->sd;
    gc = c2;
  }
  double mu_m = k->rr ? c->mu_m * k->rr[i] : c->mu_m;
  if (k->tw && c->kt != 0) mu_m *= 1 + c->kt * k->tw[i];   /* cold tyres */
  double f = ev_eq1(mu_m, c->cda, c->mass, c->mtot, gc, gs, k->ad[i], k->a[i]);
  /* a cold drivetrain's drag: a force at the wheel against the motion */
  if (k->dw && c->kd != 0 && k->v[i] > 0) f += c->kd * k->dw[i];
  return f;
}

/* eq 1-7 for sample i */
static inline void drive_one(const drive_c *c, const ev_trip *k, size_t i, drive_s *s)
{
  s->f = force_one(c, k, i);
  s->tg = ev_eq3(s->f, c->rg, c->eta_t);
  double b = k->beta[i];
  if (c->has_cut && s->tg < 0) b *= cutoff_factor(k->v[i], c->cut, c->ramp);
  s->req = ev_eq45(s->tg, b, c->tmax, c->tmin, &s->limited);
  double eta = eff_at(c->tb, c->veh, s->req, k->rj[i], k->rw[i], k->omega[i]);
  if (c->es != 1) {
    eta *= c->es;
    if (eta > 1) eta = 1;
  }
  s->eta = eta;
  s->pm = ev_eq7(s->req, k->omega[i], eta);
  if (!(s->pm < 0)) return;
  double cap = c->cap;
  if (c->cold_k != 0 && k->bt) {
    /* the pack's temperature from bt = 1 / T - 1 / T_ref (ev_trip_warmup) */
    double t = 1 / (k->bt[i] + c->inv_ref) - 273.15;
    if (t < c->cold_c) {
      double cc = c->cold_max - c->cold_k * (c->cold_c - t);
      if (cc < cap) cap = cc > 0 ? cc : 0;
    }
  }
  if (s->pm < -cap) {
    s->pm = -cap;
    s->req = cap > 0 ? -cap / (eta * k->omega[i]) : 0;   /* the torque that recovers the cap */
  }
}

void ev_trip_force(const ev_vehicle *veh, const ev_ext *x, const ev_trip *k, double *f)
{
  drive_c c;
  drive_init(&c, veh, NULL, x);
  for (size_t i = 0; i < k->n; i++) f[i] = force_one(&c, k, i);
}

static inline void drive_store(const ev_drive_out *o, size_t i, const drive_s *s)
{
  o->pm[i] = s->pm;
  if (o->tq) o->tq[i] = s->req;
  if (o->tg) o->tg[i] = s->tg;
  if (o->eta) o->eta[i] = s->eta;
  if (o->flags) o->flags[i] = s->limited ? EV_FLAG_TORQUE_LIMITED : 0;
}

void ev_trip_drive(const ev_vehicle *veh, const ev_tables *tb, const ev_ext *x,
                   const ev_trip *k, const ev_drive_out *o)
{
  drive_c c;
  drive_s s;
  drive_init(&c, veh, tb, x);
  for (size_t i = 0; i < k->n; i++) {
    drive_one(&c, k, i, &s);
    drive_store(o, i, &s);
  }
}

/* ------------------------------------------------------------ battery */

typedef struct {
  const ev_vehicle *veh;
  const ev_tables *tb;
  double extra, slope, warm, rs, cap_ah, eta_b, rb;
} battery_c;

static void battery_init(battery_c *c, const ev_vehicle *veh, const ev_tables *tb,
                         const ev_ext *x)
{
  c->veh = veh;
  c->tb = tb;
  c->extra = x->aux_extra_w;
  c->slope = x->aux_w_per_degc;
  c->warm = x->aux_warmup_w_per_degc;
  c->rs = x->battery_r_scale;
  c->rb = x->battery_r_b_k;
  c->cap_ah = x->capacity_ah;
  c->eta_b = veh->charge_efficiency;
}

/* The accessory power of sample i: the trip's, plus the extensions'. */
static inline double acc_power(const battery_c *c, const ev_trip *k, size_t i)
{
  double a = k->aux[i] + c->extra;
  if (k->cold) a += c->slope * k->cold[i] + c->warm * k->warm[i];
  return a;
}

typedef struct {
  double p, acc, e, r, rf, i, vt, keep, soc_next;
  int clamped, full;
} battery_s;

/* The resistance factor of sample i: the scale, and the pack temperature
 * (Arrhenius) where the trip has it. */
static inline double r_factor(const battery_c *c, const ev_trip *k, size_t i)
{
  return k->bt && c->rb != 0 ? c->rs * exp(c->rb * k->bt[i]) : c->rs;
}

/* eq 8-12 for sample i at soc */
static inline void battery_one(const battery_c *c, const ev_trip *k, size_t i, double pm,
                               double soc, battery_s *s)
{
  double p = pm + (s->acc = acc_power(c, k, i));
  ev_battery_out bo;
  s->e = ocv_at(c->tb, c->veh, soc);
  s->rf = r_factor(c, k, i);
  s->r = ev_resistance(c->veh, soc, p < 0) * s->rf;
  ev_battery_current(s->e, s->r, p, &bo);   /* eq 8-11 */
  s->clamped = bo.clamped;
  s->full = 0;
  s->keep = 1;
  /* A full battery refuses the charge: the motor brakes only as much as
   * the battery (and the accessories) take, the friction brakes the rest,
   * the motor's share in proportion to its electrical power. */
  if (bo.current_a < 0 &&
      (s->full = ev_battery_full(&bo, ev_charge_limit(soc, k->dt[i], c->cap_ah, c->eta_b)))) {
    double pm2 = bo.power_w - s->acc;
    s->keep = pm < 0 ? pm2 / pm : 0;
    p = bo.power_w;
  }
  s->p = p;
  s->i = bo.current_a;
  s->vt = bo.voltage_v;
  s->soc_next = ev_eq12(soc, s->i, k->dt[i], c->cap_ah, c->eta_b);   /* eq 12 */
}

/* sample i's outputs, and its terms of the totals */
static inline void battery_store(const battery_c *c, const ev_trip *k, ev_battery_trip_out *o,
                                 size_t i, double soc, const battery_s *s, double *e_bat,
                                 double *e_int)
{
  o->i[i] = s->i;
  o->v[i] = s->vt;
  o->soc[i] = soc;
  if (o->vr) {
    /* the voltage of the simulated current at the reference SOC */
    double sr = k->soc_ref ? k->soc_ref[i] : soc;
    o->vr[i] = sr == sr && sr != soc
                   ? ocv_at(c->tb, c->veh, sr) - ev_resistance(c->veh, sr, s->p < 0) * s->rf * s->i
                   : s->vt;
  }
  if (o->p) o->p[i] = s->p;
  if (o->r) o->r[i] = s->r;
  if (o->keep) o->keep[i] = s->keep;
  if (o->flags)
    o->flags[i] = (unsigned char)((s->clamped ? EV_FLAG_POWER_CLAMPED : 0) |
                                  (s->full ? EV_FLAG_BATTERY_FULL : 0));
  double dt = k->dt[i];
  *e_bat += s->vt * s->i * dt;
  *e_int += s->e * s->i * dt;
}

void ev_trip_battery(const ev_vehicle *veh, const ev_tables *tb, const ev_ext *x,
                     const ev_trip *k, const double *pm, ev_battery_trip_out *o)
{
  battery_c c;
  battery_s s;
  double soc = k->soc0, e_bat = 0, e_int = 0;
  battery_init(&c, veh, tb, x);
  for (size_t i = 0; i < k->n; i++) {
    battery_one(&c, k, i, pm[i], soc, &s);
    battery_store(&c, k, o, i, soc, &s, &e_bat, &e_int);
    soc = s.soc_next;
  }
  o->e_bat_j = e_bat;
  o->e_int_j = e_int;
}

/* ------------------------------------------------------------ in order */

void ev_trip_window(const ev_trip *k, size_t i0, size_t n, ev_trip *w)
{
#define EV_AT(p) ((p) ? (p) + i0 : (p))
  *w = *k;
  w->n = n;
  w->dt = EV_AT(k->dt), w->v = EV_AT(k->v), w->a = EV_AT(k->a), w->gc = EV_AT(k->gc);
  w->gs = EV_AT(k->gs), w->ad = EV_AT(k->ad), w->omega = EV_AT(k->omega), w->rj = EV_AT(k->rj);
  w->rw = EV_AT(k->rw), w->beta = EV_AT(k->beta), w->aux = EV_AT(k->aux), w->rr = EV_AT(k->rr);
  w->cold = EV_AT(k->cold), w->warm = EV_AT(k->warm), w->soc_ref = EV_AT(k->soc_ref);
  w->dw = EV_AT(k->dw), w->tw = EV_AT(k->tw), w->bt = EV_AT(k->bt);
#undef EV_AT
}

void ev_trip_run(const ev_vehicle *veh, const ev_tables *tb, const ev_ext *x, const ev_trip *k,
                 ev_beta_hook hook, void *ctx, const ev_drive_out *d, ev_battery_trip_out *b)
{
  drive_c dc;
  battery_c bc;
  drive_s ds;
  battery_s bs;
  double soc = k->soc0, p_prev = 0, e_bat = 0, e_int = 0;
  drive_init(&dc, veh, tb, x);
  battery_init(&bc, veh, tb, x);
  for (size_t i = 0; i < k->n; i++) {
    double beta = hook(ctx, i, soc, p_prev);
    k->beta[i] = beta > 0 ? (beta < 1 ? beta : 1) : 0;   /* NaN: 0 */
    drive_one(&dc, k, i, &ds);
    drive_store(d, i, &ds);
    battery_one(&bc, k, i, ds.pm, soc, &bs);
    battery_store(&bc, k, b, i, soc, &bs, &e_bat, &e_int);
    p_prev = bs.vt * bs.i;
    soc = bs.soc_next;
  }
  b->e_bat_j = e_bat;
  b->e_int_j = e_int;
}

/* ------------------------------------------------------------ books */

typedef struct {
  double tg, req, omega, v, dt, vt, i, p, acc, r, keep;
  unsigned flags;
} books_s;

/* eq 15-20 and the counters for one simulated sample */
static inline void books_one(const ev_vehicle *veh, const books_s *s, ev_state *st)
{
  /* eq 15-17 with G/r v = omega: wheel-side energies of the motor torques */
  double eta_t = veh->transmission_efficiency, om = s->omega, dt = s->dt;
  double req = s->tg < 0 ? s->req * s->keep : s->req, tmech = ev_eq6(s->tg, req);
  if (req > 0) st->e_traction_j += eta_t * om * req * dt;
  else st->e_regen_j += om * -req / eta_t * dt;
  st->e_mech_brake_j += om * -tmech / eta_t * dt;
  if (s->flags & EV_FLAG_BATTERY_FULL) st->e_full_j += om * (req - s->req) / eta_t * dt;
  /* eq 18-20 */
  double pb = s->vt * s->i;
  if (s->i > 0) st->e_supplied_j += pb * dt;
  else st->e_regenerated_j += -pb * dt;
  st->e_battery_j += pb * dt;
  st->e_request_j += s->p * dt;
  if (s->flags & EV_FLAG_POWER_CLAMPED) st->e_unmet_j += (s->p - pb) * dt;
  st->e_accessory_j += s->acc * dt;
  st->e_resistive_j += s->r * s->i * s->i * dt;
  st->time_s += dt;
  st->distance_m += s->v * dt;
  st->n_steps++;
  st->n_torque_limited += (s->flags & EV_FLAG_TORQUE_LIMITED) != 0;
  st->n_power_clamped += (s->flags & EV_FLAG_POWER_CLAMPED) != 0;
  st->n_battery_full += (s->flags & EV_FLAG_BATTERY_FULL) != 0;
}

void ev_trip_books(const ev_vehicle *veh, const ev_ext *x, const ev_trip *k,
                   const ev_drive_out *d, const ev_battery_trip_out *b, ev_state *st)
{
  battery_c c;
  battery_init(&c, veh, NULL, x);
  for (size_t i = 0; i < k->n; i++) {
    books_s s = { d->tg[i], d->tq[i], k->omega[i], k->v[i], k->dt[i], b->v[i], b->i[i],
                  b->p[i], acc_power(&c, k, i), b->r[i], b->keep[i],
                  (unsigned)d->flags[i] | b->flags[i] };
    books_one(veh, &s, st);
  }
  if (k->n > 0)
    st->soc = ev_eq12(b->soc[k->n - 1], b->i[k->n - 1], k->dt[k->n - 1], c.cap_ah, c.eta_b);
}

/* ------------------------------------------------------------ one sample */

/* Replaces a non-finite x by 0 and clamps it to [lo, hi]; sets *bad if it
 * changed anything. */
static double sanitize(double x, double lo, double hi, int *bad)
{
  if (!isfinite(x)) {
    *bad = 1;
    x = 0;
  }
  if (x < lo || x > hi) {
    *bad = 1;
    x = ev_clamp(x, lo, hi);
  }
  return x;
}

unsigned ev_step(const ev_vehicle *veh, ev_regen regen, const ev_input *in,
                 ev_state *st, ev_out *out)
{
  int bad = 0;
  double v = sanitize(in->speed_ms, 0, EV_SPEED_MAX, &bad);
  double a = sanitize(in->accel_ms2, -EV_ACCEL_MAX, EV_ACCEL_MAX, &bad);
  double grade = sanitize(in->grade_pct, -EV_GRADE_MAX, EV_GRADE_MAX, &bad);
  double dt = sanitize(in->dt_s, 0, EV_DT_MAX, &bad);
  double aux = sanitize(in->aux_w, 0, EV_AUX_MAX, &bad);
  double beta = regen == EV_REGEN_FUZZY ? sanitize(in->beta, 0, 1, &bad)
                                        : ev_regen_beta(regen, 0);

  /* the kernel on a trip of one sample */
  double k_dt, k_v, k_a, k_gc, k_gs, k_ad, k_om, k_rw, k_beta, k_aux;
  int k_rj;
  ev_trip k = { 1, &k_dt, &k_v, &k_a, &k_gc, &k_gs, &k_ad, &k_om, &k_rj, &k_rw, &k_beta,
                &k_aux, 0, 0, 0, 0, st->soc, 0, 0, 0 };
  ev_trip_sample(veh, &k, 0, v, a, grade, dt, beta, aux, veh->air_density_kg_m3);
  ev_ext x;
  ev_ext_neutral(veh, &x);
  drive_c dc;
  battery_c bc;
  drive_s ds;
  battery_s bs;
  drive_init(&dc, veh, NULL, &x);
  battery_init(&bc, veh, NULL, &x);
  drive_one(&dc, &k, 0, &ds);
  battery_one(&bc, &k, 0, ds.pm, st->soc, &bs);

  unsigned flags = (bad ? EV_FLAG_BAD_INPUT : 0) |
                   (ds.limited ? EV_FLAG_TORQUE_LIMITED : 0) |
                   (bs.clamped ? EV_FLAG_POWER_CLAMPED : 0) |
                   (bs.full ? EV_FLAG_BATTERY_FULL : 0);
  double req = ds.tg < 0 ? ds.req * bs.keep : ds.req;
  if (out) {
    out->torque_gearbox_nm = ds.tg;
    out->torque_motor_nm = req;
    out->torque_mech_nm = ev_eq6(ds.tg, req);
    out->motor_efficiency = ds.eta;
    out->power_w = bs.p;
    out->current_a = bs.i;
    out->voltage_v = bs.vt;
    out->soc = st->soc;
    out->force_n = ds.f;
    out->omega_rad_s = k_om;
    out->rpm = k_om * EV_RPM_PER_RAD_S;
    out->ocv_v = bs.e;
    out->r_ohm = bs.r;
    out->flags = flags;
  }
  books_s s = { ds.tg, ds.req, k_om, v, dt, bs.vt, bs.i, bs.p, bs.acc, bs.r, bs.keep, flags };
  books_one(veh, &s, st);
  st->n_bad_inputs += bad != 0;
  st->soc = bs.soc_next;
  return flags;
}
