/* evsim.h: the one internal header of evsim, in sections by file.
 *
 * evsim reads a vehicle (INI) and a trip log (CSV), derives acceleration,
 * jerk and grade from the log, steps the paper's powertrain and battery
 * model (runtime/ev.h) over it and reports the energies of Maia et al.
 * (2015) eq 15-20 and the error metrics of its Tables 3-6.  It also fits the
 * battery model to logged voltage, current and SOC (section 3.3).
 *
 * Pipeline: trip.c (CSV -> channels) -> signal.c (a, jerk, grade) ->
 * sim.c (runtime/ev step functions, beta source) -> report.c (text, JSON,
 * per-sample CSV).  vehicle_ini.c loads the car; fit.c is the battery fit;
 * main.c is the subcommand table; util.c holds diagnostics and output files.
 * What this header does not list is static.
 */
#ifndef EVSIM_H
#define EVSIM_H

#define _POSIX_C_SOURCE 200809L /* getline, getpid */

#include <stdbool.h>
#include <stddef.h>
#include <math.h>
#include <stdio.h>

#include "ev.h"
#include "fileio.h"

/* double-typed NAN and INFINITY (the macros are float) */
#define NAN_D ((double)NAN)
#define INF_D ((double)INFINITY)

#if defined(__GNUC__)
#define EVSIM_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define EVSIM_PRINTF(f, a)
#endif

/* ------------------------------------------------------------ util.c */
/* Diagnostics in GNU format on stderr: `file:line: error: message`
 * (line 0 omits it).  Errors are counted; after DIAG_MAX_ERRORS further
 * errors are dropped and one "too many errors" line is printed. */
enum { DIAG_MAX_ERRORS = 20 };
void diag_error(const char *file, long line, const char *fmt, ...) EVSIM_PRINTF(3, 4);
void diag_warning(const char *file, long line, const char *fmt, ...) EVSIM_PRINTF(3, 4);
void diag_note(const char *file, long line, const char *fmt, ...) EVSIM_PRINTF(3, 4);
int diag_count(void);             /* errors so far */
bool diag_quiet_set(bool quiet);  /* drop warnings and notes; returns old */

void *xmalloc(size_t n);
void *xcalloc(size_t n, size_t size);
void *xrealloc(void *p, size_t n);
char *xstrdup(const char *s);
/* Parses a whole string as a finite double; false on anything else. */
bool parse_double(const char *s, double *out);
/* Directory part of a path ("." when it has none), freshly allocated. */
char *path_dir(const char *path);

/* One output file, an output set of one (fclc/fileio.h): written beside
 * PATH and renamed over it by out_close, only after standard output was
 * flushed without error; "-" (or NULL) is stdout; special files are
 * written in place.  Errors are reported here (diag_error).  A command with
 * several outputs uses an fclc_outputs set, so that they land together. */
typedef struct {
  FILE *fp;
  fclc_outputs set;
} outfile;
FILE *out_open(outfile *o, const char *path);
int out_close(outfile *o);    /* stdout, then fflush/ferror/fclose/rename; 0 on success */
void out_abort(outfile *o);   /* close and remove the temporary */

/* ------------------------------------------------------------ trip.c */
/* Canonical channels of a trip log.  X(enum, column name, kind)
 *  REQ:  must be present, every field a finite number
 *  ROAD: one of grade_pct / elevation_m must be present (grade wins)
 *  MEAS: measured only, compared with the simulation; an empty field means
 *        "not measured at this sample" and is left out of the metrics
 *  OPT:  optional input; every field a finite number when present */
#define TRIP_CHANNELS(X)                    \
  X(TIME, "time_s", REQ)                    \
  X(SPEED, "speed_kmh", REQ)                \
  X(GRADE, "grade_pct", ROAD)               \
  X(ELEV, "elevation_m", ROAD)              \
  X(CURRENT, "current_a", MEAS)             \
  X(VOLTAGE, "voltage_v", MEAS)             \
  X(SOC, "soc_pct", MEAS)                   \
  X(AMBIENT, "ambient_c", MEAS)             \
  X(TORQUE, "motor_torque_nm", MEAS)        \
  X(AUX, "aux_w", OPT)

typedef enum {
#define X(e, name, kind) CH_##e,
  TRIP_CHANNELS(X)
#undef X
  CH_COUNT
} trip_channel;

typedef enum { CHK_REQ, CHK_ROAD, CHK_MEAS, CHK_OPT } channel_kind;
extern const char *const channel_name[CH_COUNT];
extern const channel_kind channel_kinds[CH_COUNT];

/* Input layouts.  X(enum, --format name) */
#define TRIP_FORMATS(X) \
  X(CANONICAL, "canonical") \
  X(TUM_I3, "tum-i3")

typedef enum {
#define X(e, name) FMT_##e,
  TRIP_FORMATS(X)
#undef X
  FMT_COUNT
} trip_format;

typedef struct {
  trip_format format;
  const char *map;      /* --map SPEC, applied over the format's own map */
  double max_gap_s;     /* a longer time step is an error                */
} trip_options;

typedef struct {
  char *path;
  size_t n;
  double *ch[CH_COUNT]; /* NULL when the log has no such column          */
  size_t nmissing[CH_COUNT]; /* empty MEAS fields (stored as NaN)         */
  long *line;           /* source line of each sample                    */
  /* derived by signal.c */
  double *dist_m, *accel, *jerk, *grade;
  size_t grade_clamped, elev_steps;
} trip;

bool trip_format_parse(const char *s, trip_format *out);
/* Reads a log; prints every error and returns false on any. */
bool trip_read(trip *t, const char *path, const trip_options *opt);
void trip_free(trip *t);

/* ------------------------------------------------------------ signal.c */
/* Smoothing differentiator (see signal.c): local quadratic least squares
 * over a window of `window_s` seconds centred on each sample, on the actual
 * (possibly irregular) time stamps.  Writes dy/dt at every sample. */
void sig_derivative(const double *t, const double *y, size_t n, double window_s,
                    double *dydt);

typedef struct {
  double accel_window_s;  /* window of the differentiator for a          */
  double jerk_window_s;   /* and for jerk (from the smoothed a)          */
  double grade_window_m;  /* elevation smoothing length over distance    */
  double grade_limit_pct; /* |grade| clamp                               */
} signal_options;
extern const signal_options signal_defaults;

/* Fills t->dist_m, accel, jerk and grade. */
void sig_derive(trip *t, const signal_options *opt);

/* ------------------------------------------------------------ vehicle_ini.c */
typedef struct {
  char *path;
  ev_vehicle v;            /* runtime parameters, filled from the INI         */
  /* [vehicle] accessory_base_w (optional, evsim's own key): the always-on
   * load a log's aux_w channel does not see (12 V systems, electronics); it
   * is added to aux_w when the log has one.  0 when absent. */
  double accessory_base_w;
  /* Weather, evsim's own optional keys (off when absent), applied per
   * sample where the log has ambient_c (see vehicle_env in vehicle_ini.c):
   * [environment] air_density_from_ambient = true: rho = air_pressure_pa /
   * (R_air T_ambient) instead of the constant air_density_kg_m3;
   * air_pressure_pa: 101325 when absent;
   * [vehicle] rolling_resistance_temp_coeff (1/K): rolling_resistance is
   * the value at 25 degC and mu_rr(T) = mu_rr / (1 + k (T - 25)), the
   * tyre-test temperature correction of UN ECE R117 Annex 6 / ISO 28580
   * (k = 0.008 for passenger-car C1 tyres); 0 when absent. */
  bool air_density_from_ambient;
  double air_pressure_pa;
  double rolling_temp_coeff;
} vehicle;

/* Air density (kg/m^3) and rolling resistance coefficient at ambient
 * temperature amb_c (degC; NaN = not measured: the INI's constants). */
void vehicle_env(const vehicle *veh, double amb_c, double *rho, double *crr);
/* Does vehicle_env depend on the ambient temperature at all? */
bool vehicle_env_varies(const vehicle *veh);

bool vehicle_load(vehicle *veh, const char *path);
void vehicle_free(vehicle *veh);

/* ------------------------------------------------------------ sim.c */
/* Regeneration factor from a fuzzy system: acceleration in g, jerk in
 * m/s^3, grade in %.  ctx is the source's own state. */
typedef double (*beta_fn)(void *ctx, double a_g, double jerk_ms3, double grade_pct);

typedef struct {
  beta_fn fn;
  void *ctx;
  const char *name;        /* for the summary: "compiled FLmRB", a path  */
  void (*release)(void *ctx);
} beta_source;

/* Opens the fuzzy beta source: the FCL file when fis_path is non-NULL,
 * else the built-in FLmRB (compiled in, or models/flmrb.fcl at run time). */
bool beta_open(beta_source *b, const char *fis_path);
void beta_close(beta_source *b);

/* One simulated sample: the columns of `evsim run -o`. */
#define SAMPLE_COLUMNS(X)                    \
  X(time_s, "%.3f")                          \
  X(distance_m, "%.3f")                      \
  X(speed_kmh, "%.4f")                       \
  X(accel_ms2, "%.5f")                       \
  X(jerk_ms3, "%.5f")                        \
  X(grade_pct, "%.4f")                       \
  X(beta, "%.5f")                            \
  X(torque_gearbox_nm, "%.4f")               \
  X(torque_motor_nm, "%.4f")                 \
  X(torque_mech_nm, "%.4f")                  \
  X(motor_efficiency, "%.5f")                \
  X(power_w, "%.3f")                         \
  X(current_a, "%.4f")                       \
  X(voltage_v, "%.4f")                       \
  X(soc_pct, "%.5f")

typedef struct {
#define X(name, fmt) double name;
  SAMPLE_COLUMNS(X)
#undef X
} sample;

/* Totals of a run: the runtime's books (eq 15-20) and, where the log has
 * measured channels, the metrics of the paper's Tables 3, 4 and 6. */
typedef struct {
  ev_regen regen;
  ev_state st;              /* eq 15-20 and the runtime's counters        */
  double soc0;              /* initial SOC, fraction                      */
  const char *soc0_from;    /* "the log", "--soc0", "default..."          */
  size_t n_braking;         /* samples with tau_g < 0                     */
  double beta_mean;         /* mean beta applied over them                */
  /* measured vs simulated */
  size_t n_cur, n_cur_neg, n_soc, n_energy;
  double mse_current_all, mse_current_neg; /* Table 3, A^2                */
  double rmse_current;                     /* A                           */
  double mse_soc;                          /* Table 4, SOC as a fraction  */
  double m_supplied_j, m_recovered_j, m_battery_j; /* eq 18-20 measured    */
  double mse_e_supplied, mse_e_recovered, mse_e_battery; /* Table 6: MSE of the
                               cumulative energy curves, kWh^2             */
  double soc_meas_final_pct;
} run_totals;

typedef struct {
  ev_regen regen;
  const beta_source *beta; /* EV_REGEN_FUZZY only */
  double soc0_pct;         /* NaN: the log's first soc_pct, else 90 */
} sim_options;

/* Runs the trip; `out` (may be NULL) receives one sample per log row. */
void sim_run(const vehicle *veh, const trip *t, const sim_options *opt,
             sample *out, run_totals *tot);
/* Warns when the log's accessory channel cannot be right (see sim.c). */
void sim_check_aux(const vehicle *veh, const trip *t);

/* ------------------------------------------------------------ report.c */
void report_text(FILE *fp, const trip *t, const vehicle *veh, const run_totals *r,
                 const char *beta_name);
void report_json(FILE *fp, const trip *t, const vehicle *veh, const run_totals *r,
                 const char *beta_name);
void report_compare(FILE *fp, const trip *t, const vehicle *veh,
                    const run_totals *full, const run_totals *fuzzy);
void report_samples(FILE *fp, const sample *s, size_t n);

/* ------------------------------------------------------------ fit.c */
int cmd_fit_battery(int argc, char **argv);

/* ================================================ gap (owned by evsim gap)
 * Declarations of gap.c, gap_stats.c, effects.c, synth.c, gap_report.c:
 * `evsim gap` (where the simulation departs from a log, which unmodelled
 * effect explains it, how far adding it shrinks the held-out error) and
 * `evsim synth` (a log with injected effects, for injection-recovery). */
#include <stdint.h>

/* NAN and INFINITY are float constants; these keep -Wdouble-promotion
 * quiet under every compiler. */
#define GAP_NAN ((double)NAN)
#define GAP_INF ((double)INFINITY)

/* ---------------------------------------- gap_stats.c */
typedef struct { uint64_t s; } gap_rng;
uint64_t gap_rng_next(gap_rng *r);
double gap_rng_uniform(gap_rng *r);
double gap_rng_normal(gap_rng *r);
double gap_quantile(double *x, size_t n, double p);   /* sorts x */

enum { GAP_NM_MAX = 6 };
typedef double (*gap_fn1)(void *ctx, double x);
typedef double (*gap_fnn)(void *ctx, const double *x);
double gap_brent_min(gap_fn1 f, void *ctx, double lo, double hi, double xtol,
                     int maxev, double *fmin, int *nev);
int gap_nelder_mead(gap_fnn f, void *ctx, int n, double *x, const double *step,
                    const double *lo, const double *hi, double ftol, int maxev,
                    double *fmin);
void gap_hessian(gap_fnn f, void *ctx, int n, const double *x, const double *h,
                 double fx, double *H);
bool gap_invert_spd(int n, const double *H, double *inv);
void gap_xcorr_accum(const double *a, const double *b, size_t n, int maxlag,
                     double ma, double mb, double *acc);
double gap_xcorr_peak(const double *acc, int maxlag);
double gap_autocorr_time(const double *x, const unsigned char *mask,
                         const unsigned char *brk, size_t n, size_t batch);
void gap_block_bootstrap(const double *sub, const int *trip_of, size_t nsub,
                         int ncell, int span, int nrep, double level,
                         uint64_t seed, double *lo, double *hi);
size_t gap_segment(const double *r, size_t n, size_t minlen, double penalty,
                   size_t maxseg, size_t *cut);
double gap_cosine(const float *a, const float *b, size_t n);

/* ---------------------------------------- effects.c */
/* The candidate effects, each a parametric augmentation inside the model.
 * X(enum, name, stage): the stage is the first part of the model the
 * effect changes (a battery-side effect reuses the cached drive stage). */
#define GAP_EFFECTS(X)                               \
  X(AUX_LOAD, "aux_load", GAP_STAGE_AUX)             \
  X(AUX_TEMP, "aux_temperature", GAP_STAGE_AUX)      \
  X(REGEN_CUTOFF, "regen_cutoff_speed", GAP_STAGE_DRIVE) \
  X(REGEN_CAP, "regen_power_cap", GAP_STAGE_DRIVE)   \
  X(MASS, "mass", GAP_STAGE_DRIVE)                   \
  X(ROLLING, "rolling_resistance", GAP_STAGE_DRIVE)  \
  X(DRAG, "drag", GAP_STAGE_DRIVE)                   \
  X(GRADE, "grade_offset", GAP_STAGE_DRIVE)          \
  X(TIME_LAG, "time_lag", GAP_STAGE_LAG)             \
  X(BATTERY_R, "battery_resistance", GAP_STAGE_AUX)  \
  X(CAPACITY, "capacity", GAP_STAGE_AUX)             \
  X(MOTOR_EFF, "motor_efficiency", GAP_STAGE_DRIVE)

typedef enum { GAP_STAGE_DRIVE, GAP_STAGE_AUX, GAP_STAGE_LAG } gap_stage;
typedef enum {
#define X(e, name, stage) GAP_E_##e,
  GAP_EFFECTS(X)
#undef X
  GAP_EFFECT_COUNT
} gap_effect;

enum { GAP_PMAX = 2 };
typedef struct {
  const char *name;
  gap_stage stage;
  int nparam;
  const char *pname[GAP_PMAX];  /* JSON keys of params */
  const char *what;             /* one line for the text report */
} gap_effect_info;
extern const gap_effect_info gap_effects[GAP_EFFECT_COUNT];
int gap_effect_lookup(const char *name);   /* -1 when unknown */

/* Parameter values of every effect (neutral = the model as configured). */
typedef struct { double p[GAP_EFFECT_COUNT][GAP_PMAX]; } gap_aug;
/* aux_temperature's set point and the time constant of its warm-up term
 * (a cabin that starts at ambient, warmed by a heater whose extra power
 * decays as exp(-t / tau) from the log's start) */
enum { GAP_AUX_SET_POINT_C = 18, GAP_AUX_WARMUP_S = 300 };

/* The model the effects act on: the vehicle, the strategy, an OCV table. */
enum { GAP_OCV_N = 4096, GAP_TQ_RES = 1024 };
typedef struct {
  ev_vehicle v;
  ev_regen regen;
  double ocv_lo, ocv_hi, ocv_h;
  double ocv_e[GAP_OCV_N + 1], ocv_d[GAP_OCV_N + 1];
  /* motor map: torque row of each 1/GAP_TQ_RES of the grid's range */
  double tq_bucket;
  int tq_cell[GAP_TQ_RES + 1];
} gap_model;
void gap_model_init(gap_model *m, const ev_vehicle *veh, ev_regen regen);
void gap_aug_neutral(const gap_model *m, gap_aug *a);
bool gap_aug_is_neutral(const gap_model *m, const gap_aug *a, int e);
double gap_model_ocv(const gap_model *m, double soc);

/* Per-sample kinematics of one trip, computed once. */
typedef struct {
  size_t n;
  double *dt, *v, *a, *gc, *gs, *ad, *omega, *rpm, *beta, *aux, *amb;
  double *cold;         /* degC of ambient below the set point (>= 0)     */
  double *warm;         /* cold * exp(-(t - t0) / GAP_AUX_WARMUP_S)       */
  double *rr;           /* rolling resistance factor (weather), NULL = 1  */
  const double *soc_ref; /* measured SOC (fraction, NaN = missing) or NULL */
  int *rj;              /* motor map column cell of the sample's rpm      */
  double *rw;           /* and the weight within it                       */
  double soc0;          /* fraction */
} gap_kin;

/* Fills k->rj, k->rw from k->rpm (allocates them). */
void gap_kin_rpm(const gap_model *m, gap_kin *k);
/* k->cold and k->warm from k->amb (both NULL without it) */
void gap_kin_cold(gap_kin *k, const double *time);

/* Outputs of a simulated trip. */
typedef struct {
  double *i, *v, *soc;  /* A, V, fraction (soc before the sample's count) */
  /* the terminal voltage of the simulated current at the reference SOC
   * (k->soc_ref where finite, else the simulated SOC): compared with the
   * measured voltage, it keeps the voltage channel free of the simulated
   * SOC path, whose crossings of the resistance table's bin edges would
   * otherwise make it jump */
  double *vr;
  double e_bat_j;       /* sum V I dt: at the terminals                  */
  double e_int_j;       /* sum E_oc I dt: drawn from the cells, the
                           internal loss included (what the SOC pays)    */
  double *tq;           /* motor torque, N m (+ traction): the drive stage's,
                           kept only for trips with a measured torque    */
} gap_simout;

/* Drive stage: motor-side electrical power (W, + traction) per sample,
 * and the motor torque (N m) when tq is not NULL. */
void gap_drive(const gap_model *m, const gap_aug *a, const gap_kin *k, double *pm,
               double *tq);
/* Battery stage: P = pm + accessories, then eq 8-12 per sample. */
void gap_battery(const gap_model *m, const gap_aug *a, const gap_kin *k,
                 const double *pm, gap_simout *o);
/* Parses NAME=V[:V2][,NAME=V...] into a (starting from its values);
 * prints an error naming `what` and returns false on a bad list. */
bool gap_aug_parse(const gap_model *m, const char *spec, gap_aug *a, const char *what);

/* ---------------------------------------- gap.c */
enum { GAP_CI, GAP_CV, GAP_CS, GAP_CT, GAP_NCH };   /* current, voltage, SOC, torque */
enum { GAP_NREGIME = 5 };

typedef struct {
  double rmse, energy_pct, soc_end_pp, e_meas_kwh, e_sim_kwh;
} gap_summary;

/* One trip as gap sees it: the log, its kinematics, the measured channels
 * (aligned copies and raw), folds, and simulation buffers. */
typedef struct {
  const char *path;
  trip t;
  gap_kin k;
  size_t n, batch;                 /* batch: samples per 60 s              */
  double dt_med;
  const double *time, *dist;       /* into t                               */
  double *im, *vm, *sm;            /* measured I (A), V (V), SOC (fraction) */
  double *im_raw, *vm_raw;         /* before the time-lag shift            */
  double *tm;                      /* measured motor torque (N m) or NULL  */
  unsigned char *fold, *brk, *regime;
  unsigned *blk;                   /* 60 s block of each sample            */
  bool is_train, has_fold[2];
  double *pm, *pmw;                /* drive stage: cached base, scratch    */
  double *tq;                      /* and its torque (when tm)             */
  gap_simout base, cur, fin, work; /* baseline, current base, final, scratch */
  gap_summary sum[2];              /* baseline, final figures of this trip */
} gap_trip;

typedef struct {
  double sse[GAP_NCH];
  size_t n[GAP_NCH];
  double e_meas, e_sim;            /* battery energy over the scored samples, J */
  double reg_sse[GAP_NREGIME];     /* current SSE split by regime          */
  size_t reg_n[GAP_NREGIME];
  double tq_sse[GAP_NREGIME];      /* motor torque SSE by regime (none at  */
  size_t tq_n[GAP_NREGIME];        /* standstill)                          */
  double soc_sse;                  /* SOC trajectory (per sample), fraction^2 */
  size_t soc_n;
} gap_score;

typedef struct {
  int effect;
  bool applicable, fitted, selected, screened;
  int round, group;
  double par[GAP_PMAX], sd[GAP_PMAX];
  double nll_train, dbic, dbic0;   /* dbic: held-out BIC change at its round */
  int joint_with;                  /* selected jointly with this effect, or -1 */
  int sel_pos;                     /* position in the selection order        */
  double ho_rmse[2], ho_volt[2], ho_soc[2], ho_energy[2];  /* before, after */
  double energy_kwh;
  long nsim_fit;
  gap_aug joint;                   /* the model with it, selected ones refitted */
} gap_result;

typedef struct {
  const char *group;               /* "regime" or a bin variable */
  char name[32];
  double sse, sum, share, lo, hi, bias, energy_kwh;
  size_t n;
} gap_cell;

typedef struct {
  int trip;
  size_t i0, i1;
  double t0, t1, km, mean, score;
} gap_seg;


typedef struct {
  gap_model m;
  gap_trip *tr;
  size_t ntr, ntrain;
  const char *fold_mode;           /* "trips" or "blocks" */
  bool use[GAP_NCH], has_soc, enabled[GAP_EFFECT_COUNT];
  bool forced[GAP_EFFECT_COUNT];   /* --force: selected whatever the BIC says */
  bool fit_voltage;                /* --fit-voltage: score the voltage too */
  double tau[2][GAP_NCH];          /* autocorrelation time per fold, channel */
  double wsens[GAP_NCH];
  double regen_pmax, lag_applied;
  size_t amb_below_set;
  gap_aug base;                    /* the model with the selected effects */
  gap_score base_train, base_test; /* its scores, kept current */
  gap_result res[GAP_EFFECT_COUNT];
  int rank[GAP_EFFECT_COUNT], sel[GAP_EFFECT_COUNT], nsel;
  double cosm[GAP_EFFECT_COUNT][GAP_EFFECT_COUNT];
  gap_cell *cells;
  int ncell;
  gap_seg seg[8];
  size_t nseg;
  gap_summary sum0, sum1;          /* baseline, final, over all trips */
  long nsim;
} gap_ctx;

int cmd_gap(int argc, char **argv);
typedef struct {
  const char *vehicle, *fis, *effects, *force, *json, *report;
  ev_regen regen;
  trip_options trips;
  bool quiet, fit_voltage, no_torque;
  double bic_min;                  /* held-out BIC drop needed to select */
} gap_options;
int gap_run(const gap_options *o, const char **paths, const bool *train, size_t np);
int gap_analyse(gap_ctx *g, const gap_options *o);
bool gap_prepare_trip(const gap_model *m, const vehicle *veh, const beta_source *beta,
                      gap_trip *tr);
void gap_free_trip(gap_trip *tr);

/* ---------------------------------------- gap_report.c */
/* Writes DIR/index.html (self-contained: plots inline as SVG) with gnuplot. */
int gap_report(const gap_ctx *g, const char *dir);

/* ---------------------------------------- synth.c */
int cmd_synth(int argc, char **argv);
/* y(t) = x(t - lag) by linear interpolation on the time stamps t, held at
 * the ends. */
void gap_delay(const double *t, const double *x, size_t n, double lag, double *y);
/* ================================================ end of gap */

#endif
