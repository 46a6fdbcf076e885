/* gap.h: `evsim gap` and `evsim synth`, in sections by file.
 *
 * gap answers three questions about real logs and a model: where the
 * simulation departs from the measurement, which unmodelled effect causes
 * it, and how far the gap shrinks once that effect is in the model.  The
 * pipeline, one file per stage:
 *
 *   gap.c        the command: options, trips, the order of the stages
 *   gap_data.c   trips as gap sees them (the model's prepared trip from
 *                sim.c, the measured channels, folds), scores, the time
 *                lag between channels, the baseline and final figures
 *   gap_where.c  regimes, bins and the worst segments of the residual
 *   gap_which.c  each effect fitted on training data and scored on
 *                held-out data, greedy selection by held-out BIC,
 *                collinear groups, joint entry, the all-data refit
 *   gap_out.c    the text report and the JSON (gap_report.c: HTML)
 *
 * effects.c holds the effects: names, parameters, and their translation
 * into the extensions of the runtime's trip kernel (runtime/ev_trip.h),
 * which is what every simulation here runs on: the same kernel as `evsim
 * run`, so gap's baseline is run's.  gap_stats.c is the numerics; synth.c
 * writes logs with injected effects for injection and recovery.
 * What this header does not list is static.  No mutable globals: all
 * state is in gap_ctx.
 */
#ifndef EVSIM_GAP_H
#define EVSIM_GAP_H

#include "evsim.h" /* first: it sets _POSIX_C_SOURCE */

#include <stdint.h>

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
/* Sorts idx[0..n-1] by cmp(a, b, ctx) (stable; n is small). */
void gap_sort(int *idx, int n, int (*cmp)(int a, int b, const void *ctx), const void *ctx);

/* ---------------------------------------- effects.c */
/* The candidate effects, each a parametric augmentation inside the model
 * (an extension of runtime/ev_trip.h's kernel, or for time_lag a shift
 * between the logged channels).  X(enum, name, stage): the stage is the
 * first part of the model the effect changes (a battery-side effect
 * reuses the cached drive stage). */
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
  X(MOTOR_EFF, "motor_efficiency", GAP_STAGE_DRIVE)  \
  X(DRIVE_WARMUP, "drivetrain_warmup", GAP_STAGE_DRIVE) \
  X(TYRE_WARMUP, "tyre_warmup", GAP_STAGE_DRIVE)     \
  X(R_TEMP, "resistance_temperature", GAP_STAGE_AUX)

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
/* "aux_load aux_temperature ..." for --help */
void gap_effect_names(FILE *fp, const char *indent);

/* Parameter values of every effect (neutral = the model as configured,
 * its vehicle file's extensions included): the optimisers' view, one
 * vector per effect.  An effect's value is absolute where the vehicle has
 * the same quantity (aux_temperature's coefficients, the cut-off, the
 * cap, the grade offset, the capacity, the warm-up coefficients, B), a
 * scale of it (rolling, drag, battery_resistance, motor_efficiency) or an
 * addition (aux_load, mass). */
typedef struct { double p[GAP_EFFECT_COUNT][GAP_PMAX]; } gap_aug;
void gap_aug_neutral(const ev_vehicle *v, gap_aug *a);
/* The kernel's extensions that the effects' values mean. */
void gap_aug_ext(const ev_vehicle *v, const gap_aug *a, ev_ext *x);
/* Parses NAME=V[:V2][,NAME=V...] into a (starting from its values);
 * prints an error naming `what` and returns false on a bad list. */
bool gap_aug_parse(const ev_vehicle *v, const char *spec, gap_aug *a, const char *what);

/* The selected effects (g->sel, their values g->base) as vehicle keys
 * (README: evsim gap --write-vehicle) into ed[max]: how many, or -1 after
 * an error message. */
struct gap_ctx;
int gap_vehicle_edits(const struct gap_ctx *g, vehicle_edit *ed, int max);
/* Writes the analysed vehicle with them to fp, commented with the command
 * line cmd, the trips, the fitted values with their uncertainties and the
 * final figures; the result is loaded back first (as out_path) so that a
 * key out of its range is an error and nothing is written.  false after
 * an error message. */
bool gap_write_vehicle(const struct gap_ctx *g, FILE *fp, const char *out_path, const char *cmd);

/* Outputs of a simulated trip. */
typedef struct {
  double *i, *v, *soc;  /* A, V, fraction (soc before the sample's count) */
  double *vr;           /* V_t at the measured SOC where there is one: the
                           voltage channel compared free of the simulated
                           SOC path (ev_battery_trip_out.vr) */
  double e_bat_j;       /* sum V I dt: at the terminals                  */
  double e_int_j;       /* sum E_oc I dt: drawn from the cells           */
  double *tq;           /* motor torque, N m (+ traction): the drive stage's,
                           kept only for trips with a measured torque    */
} gap_simout;

/* The kernel's two stages under the effects a (runtime/ev_trip.h). */
void gap_drive(const sim_model *m, const gap_aug *a, const ev_trip *k, double *pm,
               double *tq);
void gap_battery(const sim_model *m, const gap_aug *a, const ev_trip *k, const double *pm,
                 gap_simout *o);

/* ---------------------------------------- gap_data.c */
enum { GAP_CI, GAP_CV, GAP_CS, GAP_CT, GAP_NCH };   /* current, voltage, SOC, torque */
enum { GAP_NREGIME = 5 };
/* 60 s blocks: the held-out unit of one trip and the SOC's scoring unit */
enum { GAP_BLOCK_S = 60, GAP_MAXLAG_S = 3 };

typedef struct {
  double rmse, energy_pct, soc_end_pp, e_meas_kwh, e_sim_kwh;
} gap_summary;

/* One trip as gap sees it: the log, the model's prepared trip, the
 * measured channels (aligned copies and raw), folds, and simulation
 * buffers. */
typedef struct {
  const char *path;
  trip t;
  sim_trip s;                      /* the kernel's inputs (sim.c)          */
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

enum { GAP_MAX_SEGMENTS = 8 };
typedef struct gap_ctx {
  const sim_model *m;
  gap_trip *tr;
  size_t ntr, ntrain;
  const char *fold_mode;           /* "trips" or "blocks" */
  bool use[GAP_NCH], has_soc, enabled[GAP_EFFECT_COUNT];
  bool forced[GAP_EFFECT_COUNT];   /* --force: selected whatever the BIC says */
  bool fit_voltage;                /* --fit-voltage: score the voltage too */
  double bic_min;                  /* held-out BIC drop needed to select   */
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
  gap_seg seg[GAP_MAX_SEGMENTS];
  size_t nseg;
  gap_summary sum0, sum1;          /* baseline, final, over all trips */
  long nsim;
} gap_ctx;

/* Does trip tr take part in scoring fold `fold`? */
static inline bool gap_trip_in_fold(const gap_trip *tr, int fold) { return tr->has_fold[fold]; }

/* Loads trip tr (tr->t already read and derived) for gap: the kernel's
 * prepared trip and the measured channels. */
void gap_prepare_trip(const sim_model *m, gap_trip *tr, double soc0_pct);
void gap_free_trip(gap_trip *tr);
void gap_make_folds(gap_ctx *g);

/* Scores: a Gaussian NLL with one variance per piece (see gap_data.c). */
double gap_chan_floor(int c);
void gap_score_add(gap_score *s, const gap_trip *tr, const gap_simout *o, int fold);
double gap_score_nll(const gap_ctx *g, const gap_score *s, int fold);
double gap_score_m(const gap_ctx *g, const gap_score *s, int fold);
double gap_score_rmse(const gap_score *s, int c);
double gap_soc_rmse_pp(const gap_score *s);
double gap_energy_pct(const gap_score *s);

/* Simulation: trip tr under aug into o; `drive` says whether the drive
 * stage must be re-run (else the cached tr->pm of g->base is used). */
void gap_sim_trip(const gap_ctx *g, gap_trip *tr, const gap_aug *aug, bool drive,
                  gap_simout *o);
void gap_eval_fold(gap_ctx *g, const gap_aug *aug, bool drive, int fold, gap_score *s);
double gap_total_energy(gap_ctx *g, const gap_aug *aug, bool drive);
void gap_cache_drive(gap_ctx *g);     /* every trip's drive stage for g->base */
void gap_base_outputs(gap_ctx *g, gap_trip *tr, gap_simout *o);
void gap_score_base(gap_ctx *g);      /* g->base_train, base_test */

/* A trip's measured channel c and a simulation's counterpart; is sample i
 * scored in channel c (torque: not at standstill)? */
const double *gap_meas_of(const gap_trip *tr, int c);
const double *gap_sim_of(const gap_simout *o, int c);
bool gap_scored(const gap_trip *tr, int c, size_t i);
void gap_measure_tau(gap_ctx *g);
void gap_noise_weights(gap_ctx *g);
/* The time lag between speed and current: estimated, scored as the
 * time_lag effect, and removed from the measured channels when selected. */
void gap_time_lag(gap_ctx *g);
/* Simulates every trip under aug into its base (or fin) outputs and sums
 * the baseline (or final) figures, per trip and over all. */
void gap_summary_of(gap_ctx *g, const gap_aug *aug, bool final, gap_summary *s);

/* ---------------------------------------- gap_where.c */
extern const char *const gap_regime_names[GAP_NREGIME];
void gap_classify(gap_ctx *g);        /* regime of each sample */
void gap_where(gap_ctx *g);           /* g->cells */
void gap_worst_segments(gap_ctx *g);  /* g->seg */

/* ---------------------------------------- gap_which.c */
/* Fits, scores and selects the effects: g->res, g->sel, g->rank, g->base. */
void gap_which(gap_ctx *g);

/* ---------------------------------------- gap_out.c */
void gap_write_text(const gap_ctx *g, FILE *fp);
void gap_write_json(const gap_ctx *g, FILE *fp);
double gap_shrink_pct(const gap_result *r);

/* ---------------------------------------- gap_report.c */
/* Writes DIR/index.html (self-contained: plots inline as SVG) with gnuplot. */
int gap_report(const gap_ctx *g, const char *dir);

/* ---------------------------------------- gap.c */
typedef struct {
  trip_setup s;                    /* the trip options                    */
  const char *effects, *force, *json, *report;
  const char *write_vehicle;       /* --write-vehicle OUT.ini              */
  const char *cmd;                 /* the command line, for its header     */
  bool quiet, fit_voltage, no_torque;
  double bic_min;                  /* held-out BIC drop needed to select   */
} gap_options;
int gap_run(const gap_options *o, const char **paths, const bool *train, size_t np);

/* ---------------------------------------- synth.c */
/* y(t) = x(t - lag) by linear interpolation on the time stamps t, held at
 * the ends. */
void gap_delay(const double *t, const double *x, size_t n, double lag, double *y);

#endif
