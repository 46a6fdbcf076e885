/* ev_trip.h: the trip kernel, eq 1-12 of Maia et al. (2015) over a whole
 * trip, fast.  The one implementation of the model's sample-by-sample
 * equations: ev_step (ev.h) is this kernel on one sample, and evsim's
 * run, compare, gap and synth all call it.
 *
 * Freestanding C (libm only), no heap, no hidden state: the caller owns
 * every array.  A trip is prepared once (ev_trip: per-sample kinematics
 * with the trigonometry done), then simulated in two stages, so that a
 * caller fitting battery-side parameters (gap) re-runs only the second:
 *
 *   drive    ev_trip_drive    eq 1-7   kinematics, beta -> motor power P_m
 *   battery  ev_trip_battery  eq 8-12  P_m + accessories -> I, V_t, SOC
 *   books    ev_trip_books    eq 15-20 the energies of a simulated trip
 *
 * The model's extensions (ev_ext) are physical parameters that `evsim
 * gap` fits and a vehicle file sets (the extension fields of ev_vehicle):
 * extra mass, road-load scales, a grade offset, a regeneration cut-off
 * and power cap, a motor-efficiency scale, accessory loads (constant, per
 * degree of cold, and a cabin warm-up), a battery-resistance scale and
 * its temperature dependence, the capacity, and the warm-up losses of
 * the drivetrain (over time) and the tyres (over distance).
 * ev_ext_neutral gives the vehicle as its file describes it; with a
 * vehicle whose extension fields are 0, the paper's model.
 *
 * beta: the regeneration factor of eq 5 per sample, in [0, 1]; the
 * strategy is in it (full: 1, none: 0, fuzzy: the FIS's value), so the
 * kernel does not care where it came from.  A FIS whose inputs depend on
 * the simulated state (SOC, battery power) needs beta sample by sample:
 * ev_trip_run asks a hook for each sample's beta as the sample starts and
 * runs both stages on it (or loop ev_step).
 *
 * Tables (ev_tables, optional): E_oc of eq 10 as a cubic Hermite table
 * (error below 1e-9 V on its range, the formula outside it) and a bucket
 * index into the motor map's torque rows; both replace per-sample logs
 * and searches that dominate the cost.  NULL: the exact formulas, as
 * ev_step uses them.
 */
#ifndef EV_TRIP_H
#define EV_TRIP_H

#include <stddef.h>

#include "ev.h"

/* ------------------------------------------------------------ extensions */

/* Each with its value in ev_ext_neutral: the vehicle's field, or neutral. */
typedef struct {
  double extra_mass_kg;         /* added to m_v of eq 1 (not to m_I)         0 */
  double rolling_scale;         /* x mu_rr                                    1 */
  double drag_scale;            /* x C_d A                                    1 */
  double grade_offset_pct;      /* added to every sample's grade  grade_offset_pct */
  double regen_cutoff_kmh;      /* no regeneration at or below this speed,
                                                               regen_cutoff_kmh */
  double regen_ramp_kmh;        /* ... full above it plus this ramp  regen_ramp_kmh */
  double regen_power_cap_w;     /* largest regenerative electrical power
                                                 regen_power_cap_w (0: inf) */
  double regen_cold_w_per_k;    /* the cold pack's cap falls by this per K
                                                             regen_cold_w_per_k */
  double motor_eff_scale;       /* x eta_m, capped at 1  efficiency_scale (0: 1) */
  double aux_extra_w;           /* constant accessory load                    0 */
  double aux_w_per_degc;        /* per K of ambient below the set point
                                                         acc_temp_coeff_w_per_k */
  double aux_warmup_w_per_degc; /* the same, decaying from the trip's start
                                                             acc_warmup_w_per_k */
  double battery_r_scale;       /* x R+ and R-                                1 */
  double capacity_ah;           /* C of eq 12                       capacity_ah */
  double drive_cold_n_per_k;    /* wheel force per K below the drivetrain's
                                   warm temperature, decaying from the start
                                                             drive_cold_n_per_k */
  double tyre_cold_per_k;       /* mu_rr excess per K below the tyres' warm
                                   temperature, decaying over distance
                                                                tyre_cold_per_k */
  double battery_r_b_k;         /* Arrhenius B of R over battery_c  r_temp_b_k */
} ev_ext;

/* Defaults of the set points and time constants behind the temperature
 * extensions, for a vehicle file that does not give them. */
#define EV_CABIN_SET_POINT_C 18.0
#define EV_CABIN_WARMUP_S    300.0
#define EV_DRIVE_WARM_C      20.0
#define EV_DRIVE_WARMUP_S    600.0
#define EV_TYRE_WARM_C       20.0
#define EV_TYRE_WARMUP_M     10000.0
#define EV_R_REF_C           25.0
#define EV_REGEN_COLD_C      15.0

/* Every extension as the vehicle has it: the vehicle as it is. */
void ev_ext_neutral(const ev_vehicle *veh, ev_ext *x);

/* ------------------------------------------------------------ tables */

enum { EV_OCV_N = 4096, EV_TQ_RES = 1024 };
typedef struct {
  double ocv_lo, ocv_hi, ocv_h;
  double ocv_e[EV_OCV_N + 1], ocv_d[EV_OCV_N + 1];   /* E_oc and h dE/dsoc */
  double tq_bucket;                                  /* torque per bucket   */
  int tq_cell[EV_TQ_RES + 1];                        /* map row of a bucket */
  int regen_same_rpm;   /* the generating map's rpm grid is the traction map's */
} ev_tables;

void ev_tables_init(ev_tables *tb, const ev_vehicle *veh);
/* E_oc at soc: the table on [ocv_lo, ocv_hi), eq 10 elsewhere (tb NULL:
 * eq 10 everywhere). */
double ev_tables_ocv(const ev_tables *tb, const ev_vehicle *veh, double soc);

/* ------------------------------------------------------------ a trip */

/* A trip prepared for the kernel: n samples, each held for dt[i] (the
 * rectangle rule of the paper's books).  Arrays of n, caller-owned;
 * those marked "or NULL" are optional.  ev_trip_sample fills sample i. */
typedef struct {
  size_t n;
  double *dt;      /* s                                                    */
  double *v;       /* speed, m/s (>= 0)                                     */
  double *a;       /* acceleration, m/s^2                                   */
  double *gc, *gs; /* g cos(alpha), g sin(alpha) of the road angle          */
  double *ad;      /* rho v^2 / 2, the sample's air density                 */
  double *omega;   /* motor speed, rad/s                                    */
  int *rj;         /* motor map: rpm cell of the sample (0 without a map)   */
  double *rw;      /*   and the weight within it                            */
  double *beta;    /* regeneration factor in [0, 1]                         */
  double *aux;     /* accessory power, W (>= 0)                             */
  double *rr;      /* rolling resistance factor (weather), or NULL (1)      */
  double *cold;    /* K of ambient below the cabin set point, or NULL       */
  double *warm;    /* (set point - max(T_0, ambient))+ exp(-t / acc_warmup_s), or NULL */
  const double *soc_ref; /* a reference SOC per sample (NaN: none), or NULL */
  double soc0;     /* SOC at the first sample, fraction                     */
  /* the warm-up factors of ev_trip_warmup, each or NULL (no such term):   */
  double *dw;      /* (drive_warm_c - T_0)+ exp(-t / drive_warmup_s), K,
                      T_0 the drivetrain's temperature at the start        */
  double *tw;      /* (tyre_warm_c - T_0)+ exp(-s / tyre_warmup_m), K       */
  double *bt;      /* 1 / T_bat - 1 / T_ref, 1/K (kelvin)                   */
} ev_trip;

/* Fills sample i of k from its physical values: speed v (m/s), a, grade
 * (%), dt, beta, aux (W) and air density rho; rj, rw from the map.  The
 * one place the trigonometry and map search of a sample are done (ev_step
 * uses it too).  Inputs must be finite (ev_step sanitizes its own). */
void ev_trip_sample(const ev_vehicle *veh, ev_trip *k, size_t i, double v_ms, double a_ms2,
                    double grade_pct, double dt_s, double beta, double aux_w, double rho);

/* Sample i's temperature factors (those of cold, warm, dw, tw, bt that
 * are not NULL) from the time t_s (s) and distance s_m (m) since the
 * trip's start, the ambient and the battery temperatures (degC, finite
 * where their arrays are used) and the car's temperature at the start, T_0
 * (degC; NaN: the ambient; the drivetrain and tyres warm from T_0, the cabin
 * from the warmer of T_0 and the ambient), with the vehicle's set points and time
 * constants: the cabin, drivetrain, tyre and battery models of the
 * extensions.  A time or distance constant of 0 makes that factor 0. */
void ev_trip_warmup(const ev_vehicle *veh, ev_trip *k, size_t i, double t_s, double s_m,
                    double amb_c, double bat_c, double drive0_c);

/* ------------------------------------------------------------ stages */

/* Outputs of the drive stage, per sample.  pm is required; the others
 * may be NULL. */
typedef struct {
  double *pm;      /* motor electrical power, W (+ traction), eq 7 without P_acc */
  double *tq;      /* motor torque tau_req, N m (+ traction)                */
  double *tg;      /* gearbox torque tau_g, eq 3                            */
  double *eta;     /* motor efficiency used                                 */
  unsigned char *flags; /* EV_FLAG_TORQUE_LIMITED                          */
} ev_drive_out;

void ev_trip_drive(const ev_vehicle *veh, const ev_tables *tb, const ev_ext *x,
                   const ev_trip *k, const ev_drive_out *o);

/* F_te of eq 1 per sample (N; negative: the sample brakes, tau_g < 0):
 * the drive stage's first step, for a caller that wants beta only where
 * eq 5 reads it. */
void ev_trip_force(const ev_vehicle *veh, const ev_ext *x, const ev_trip *k, double *f);

/* Outputs of the battery stage.  i, v, soc are required; the arrays after
 * them may be NULL. */
typedef struct {
  double *i;       /* battery current, A (+ discharge)                      */
  double *v;       /* terminal voltage, V                                   */
  double *soc;     /* SOC the sample's current was solved at (before its
                      own coulomb count), fraction                          */
  double *vr;      /* V_t of the current at k->soc_ref where that is finite,
                      else v: a voltage free of the simulated SOC's path    */
  double *p;       /* power asked of the battery, W (P_req of eq 7)         */
  double *r;       /* resistance used, ohm                                  */
  double *keep;    /* share of the motor's regeneration the battery took
                      (1; less where a full battery refused it)             */
  unsigned char *flags; /* EV_FLAG_POWER_CLAMPED, EV_FLAG_BATTERY_FULL      */
  /* totals, always */
  double e_bat_j;  /* sum V_t I dt, at the terminals (eq 20)               */
  double e_int_j;  /* sum E_oc I dt: drawn from the cells, internal loss
                      included (what the SOC pays)                          */
} ev_battery_trip_out;

/* P = pm + accessories (k->aux, the aux extensions), then eq 8-11 per
 * sample with R scaled, the full-battery limit (ev_battery_full) and the
 * coulomb count of eq 12 with the extension's capacity. */
void ev_trip_battery(const ev_vehicle *veh, const ev_tables *tb, const ev_ext *x,
                     const ev_trip *k, const double *pm, ev_battery_trip_out *o);

/* ------------------------------------------------------------ in order */

/* Samples i0 .. i0 + n - 1 of k as a trip of their own: the same arrays,
 * offset (NULL ones stay NULL), soc0 as in k. */
void ev_trip_window(const ev_trip *k, size_t i0, size_t n, ev_trip *w);

/* beta for sample i of a trip from the state it starts in: soc (fraction)
 * is the SOC its current will be solved at, p_prev_w the battery's
 * terminal power V_t I of sample i - 1 (W, + discharge; 0 for the first). */
typedef double (*ev_beta_hook)(void *ctx, size_t i, double soc, double p_prev_w);

/* The drive and battery stages in one pass, sample by sample: before
 * sample i's drive stage k->beta[i] = hook(ctx, i, soc, p_prev_w), held in
 * [0, 1] (NaN: 0).  Given the same betas, d and b come out as from
 * ev_trip_drive then ev_trip_battery, to the bit (the same per-sample
 * functions, in the same order). */
void ev_trip_run(const ev_vehicle *veh, const ev_tables *tb, const ev_ext *x, const ev_trip *k,
                 ev_beta_hook hook, void *ctx, const ev_drive_out *d, ev_battery_trip_out *b);

/* The books of eq 15-20 (and the counters) of a simulated trip into st,
 * which must have been ev_state_init'ed: from the drive stage's tq, tg
 * and flags and the battery stage's i, v, soc, p, r, keep and flags (all
 * needed).  st->soc ends as the SOC after the last sample. */
void ev_trip_books(const ev_vehicle *veh, const ev_ext *x, const ev_trip *k,
                   const ev_drive_out *d, const ev_battery_trip_out *b, ev_state *st);

#endif
