/* gap.h: `evsim gap` and `evsim synth`, in sections by file.
 *
 * gap answers three questions about real logs and a model: where the
 * simulation departs from the measurement, which unmodelled effect causes
 * it, and how far the gap shrinks once that effect is in the model.  The
 * pipeline, one file per stage:
 *
 *   gap.c        the command: options, trips, progress, the order of the
 *                stages
 *   gap_data.c   trips as gap sees them (the model's prepared trip from
 *                sim.c, the measured channels, the logged drive, the
 *                cross-validation units and folds), scores, the time lag
 *                between channels, the baseline and final figures
 *   gap_where.c  regimes, bins and the worst segments of the residual
 *   gap_lin.c    the model linearized in the effects' parameters: one
 *                simulation per parameter gives every unit's sufficient
 *                statistics, on which every fit and every fold is solved
 *   gap_which.c  k-fold cross-validated greedy selection by held-out BIC,
 *                collinear groups, joint entry, the all-data refit, the
 *                accessory statement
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
  X(R_TEMP, "resistance_temperature", GAP_STAGE_AUX) \
  X(REGEN_COLD, "regen_cold_cap", GAP_STAGE_DRIVE)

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
/* "; did you mean 'aux_load'?" for an unknown name near one, else "" */
const char *gap_effect_hint(const char *name);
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
/* Scored channels: current, voltage, SOC, motor torque, and the battery
 * power given the logged drive (where the log has motor torque, voltage
 * and current: see gap_data.c). */
enum { GAP_CI, GAP_CV, GAP_CS, GAP_CT, GAP_CP, GAP_NCH };
enum { GAP_NREGIME = 5 };
/* 60 s blocks: the SOC's scoring unit, and the cross-validation unit of
 * one trip */
enum { GAP_BLOCK_S = 60, GAP_MAXLAG_S = 3 };
enum { GAP_FOLDS_DEFAULT = 5, GAP_FOLDS_MAX = 20, GAP_REPS_DEFAULT = 3, GAP_REPS_MAX = 8 };

typedef struct {
  double rmse, energy_pct, soc_end_pp, e_meas_kwh, e_sim_kwh;
} gap_summary;

/* One trip as gap sees it: the log, the model's prepared trip, the
 * measured channels (aligned copies and raw), the logged drive, its
 * cross-validation units, and simulation buffers. */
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
  /* The logged drive (cond): T_m omega (W; NaN where the torque is not
   * measured) and the vehicle's motor efficiency at it.  The battery side
   * of a trip with cond is simulated from it, not from the modelled drive. */
  double *tmw, *eta_log;
  bool cond;
  unsigned char *brk, *regime;
  unsigned *blk;                   /* 60 s block of each sample            */
  size_t unit0, nunit;             /* its units: the trip, or its blocks   */
  bool is_train;
  int fold;                        /* the fold holding it out (first
                                      repetition); -1: --train, or blocks  */
  double *pm, *pmw;                /* drive stage: cached base, scratch    */
  double *tq;                      /* and its torque (when tm)             */
  /* predicted baseline, scored base (given the logged drive where cond),
   * predicted final, scratch */
  gap_simout base, cur, fin, work;
  gap_summary sum[2];              /* baseline, final figures of this trip */
  gap_summary ho;                  /* final, its effects fitted without it */
  bool has_ho;
} gap_trip;

typedef struct {
  int effect;
  bool applicable, fitted, selected, screened;
  bool held_back;                  /* passed the BIC, but the held-out energy
                                      error of the prediction grew with it */
  int undone;                      /* the round that took it, undone (the final
                                      energy error grew): 0 when none */
  double undone_pct;               /* the final energy error with that round, % */
  int round, group;
  double par[GAP_PMAX], sd[GAP_PMAX];
  double dbic;                     /* cross-validated BIC change at its round */
  int joint_with;                  /* selected jointly with this effect, or -1 */
  int sel_pos;                     /* position in the selection order        */
  double ho_rmse[2], ho_volt[2], ho_soc[2], ho_energy[2];  /* before, after */
  double energy_kwh;
  long nsim_fit;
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

/* ---------------------------------------- gap_lin.c */
/* Pieces of a score, each with its own variance: the current by regime
 * (trips without the logged drive), the battery power given the logged
 * drive, the voltage, the SOC's 60 s increments, the torque by moving
 * regime; then two that are reported, not scored: the current over all
 * samples and the SOC trajectory. */
enum { GAP_K_CUR = 0, GAP_K_POW = GAP_NREGIME, GAP_K_VOLT, GAP_K_SOC, GAP_K_TQ,
       GAP_K_CURALL = GAP_K_TQ + GAP_NREGIME - 1, GAP_K_SOCTR, GAP_NPIECE };
enum { GAP_NSCORED = GAP_K_CURALL };
/* columns: the residual, then a parameter's sensitivity (J) or the
 * change an effect switched on at an anchor makes (offset) */
enum { GAP_COL_RES, GAP_COL_J, GAP_COL_OFF };
enum { GAP_LIN_MAXCOL = 2 + 3 * GAP_EFFECT_COUNT };

typedef struct {
  int kind, effect, param;
  int ref;          /* the column whose model this one's differs from by h */
  double h;
  gap_aug aug;      /* the model this column simulates */
} gap_col;

/* Sufficient statistics of a set of units: per piece the count and the
 * Gram matrix of [residual, columns...] (ncol x ncol, row-major), and the
 * battery energies over the samples with a measured current: measured;
 * of the scored simulation (e) and of the prediction, the model as a user
 * runs it (ep): [0] at the base, [j] column j's change of it. */
typedef struct {
  int ncol;
  double n[GAP_NPIECE];
  double *G;        /* GAP_NPIECE x ncol x ncol */
  double e_meas, *e, *ep;
} gap_stats;

typedef struct {
  int ncol;
  gap_col col[GAP_LIN_MAXCOL];
  size_t nunit, nt;  /* nt: packed triangle of ncol */
  double *G;         /* [unit][piece][nt] */
  double *n;         /* [unit][piece] */
  double *e;         /* [unit][1 + 2 ncol]: measured, then gap_stats.e, ep */
} gap_lin;

struct gap_ctx;
/* Columns of a linearization at base: gap_lin_begin, then gap_lin_add_*
 * (they return the column's index, or -1 when there is no room), then
 * gap_lin_run simulates every column's model on every trip (one pass per
 * column) and fills the per-unit statistics. */
void gap_lin_begin(gap_lin *L, const gap_aug *base);
int gap_lin_add_j(gap_lin *L, int effect, int param, double h, int ref);
int gap_lin_add_offset(gap_lin *L, int effect, const double *value);
void gap_lin_run(struct gap_ctx *g, gap_lin *L);
void gap_lin_free(gap_lin *L);
/* The statistics of the units with mask[u] (all when mask is NULL). */
void gap_stats_init(gap_stats *S, int ncol);
void gap_stats_free(gap_stats *S);
void gap_lin_sum(const gap_lin *L, const unsigned char *mask, unsigned char want, gap_stats *S);
void gap_stats_sub(gap_stats *S, const gap_stats *a, const gap_stats *b);   /* S = a - b */
/* Model coefficients a[ncol] (a[0] unused): the residual after them is
 * col 0 - sum_j a[j] col j. */
double gap_lin_sse(const gap_stats *S, int k, const double *a);
double gap_lin_nll(const struct gap_ctx *g, const gap_stats *S, const double *a);
double gap_lin_m(const struct gap_ctx *g, const gap_stats *S);
/* Minimises the NLL over the nfree coefficients free[] (the others as in
 * a), each within [lo, hi]; returns the NLL. */
double gap_lin_fit(const struct gap_ctx *g, const gap_stats *S, const int *free, int nfree,
                   const double *lo, const double *hi, double *a);
/* The NLL's Hessian in the free coefficients (nfree x nfree). */
void gap_lin_hessian(const struct gap_ctx *g, const gap_stats *S, const int *free, int nfree,
                     const double *a, double *H);

/* ---------------------------------------- gap_data.c, the context */
enum { GAP_MAX_SEGMENTS = 8 };

/* What a single log (or several) says about the accessory load: the
 * selected accessory effects' energy over the measured samples with its
 * uncertainty, the direct evidence (power at standstill, the power
 * balance given the logged drive) and a verdict. */
typedef struct {
  double kwh, sd_kwh, fold_sd_kwh;   /* the answer and its standard errors */
  double fitted_kwh;                 /* with every other selected effect as fitted */
  double balance_kwh;                /* sum (V I - P_m(logged torque) - P_acc(model)) dt */
  double still_s, still_w;           /* standstill: time, mean power beyond the model's */
  double measured_s;                 /* duration of the samples with a measured current */
  bool cond;                         /* every trip gave its logged drive */
  bool in_model;                     /* the accessory effects are selected */
  int effect;                        /* the accessory effect (first), or -1 */
  int confounder;                    /* the effect it cannot be told from, or -1 */
  double rho;                        /* and their correlation */
  char verdict[96], why[256];        /* one line each; see gap_which.c */
} gap_accessory;

typedef struct gap_ctx {
  const sim_model *m;
  gap_trip *tr;
  size_t ntr, ntrain;
  const char *fold_mode;           /* "trips" or "blocks" */
  bool use[GAP_NCH], has_soc, enabled[GAP_EFFECT_COUNT];
  bool forced[GAP_EFFECT_COUNT];   /* --force: selected whatever the BIC says */
  bool fit_voltage;                /* --fit-voltage: score the voltage too */
  double bic_min;                  /* held-out BIC drop needed to select   */
  /* cross-validation: units (a trip, or one trip's 60 s blocks), each
   * held out by one of nfold folds in each of nrep repetitions */
  int nfold, nrep;
  uint64_t fold_seed;
  size_t nunit;
  unsigned char *ufold;            /* [rep * nunit + unit]; 255: never held out */
  double tau[GAP_NCH];             /* autocorrelation time per channel */
  double wsens[GAP_NCH];
  double regen_pmax, lag_applied;
  size_t amb_below_set;
  gap_aug base;                    /* the model with the selected effects */
  gap_result res[GAP_EFFECT_COUNT];
  int rank[GAP_EFFECT_COUNT], sel[GAP_EFFECT_COUNT], nsel;
  double cosm[GAP_EFFECT_COUNT][GAP_EFFECT_COUNT];
  gap_cell *cells;
  int ncell;
  gap_seg seg[GAP_MAX_SEGMENTS];
  size_t nseg;
  gap_summary sum0, sum1;          /* baseline, final, over all trips */
  gap_accessory acc;
  /* selection rounds undone because the final energy error grew (gap_which.c) */
  char undone[GAP_EFFECT_COUNT][192];
  int nundone;
  long nsim;                       /* battery passes over one trip */
  double nsim_samples;             /* and over how many samples in all */
  /* progress on stderr (gap.c) */
  bool progress;
  double t_start, work_total;
  double t_work, done0;            /* when the effects' fits started, and the work done then */
  double bytes_total, bytes_done;  /* of the trip files, while reading */
} gap_ctx;

/* Loads trip tr (tr->t already read and derived) for gap: the kernel's
 * prepared trip, the measured channels and the logged drive. */
void gap_prepare_trip(const sim_model *m, gap_trip *tr, double soc0_pct);
void gap_free_trip(gap_trip *tr);
/* Units and folds (--folds, --fold-seed; --train: one fixed split). */
void gap_make_folds(gap_ctx *g);
/* The unit of sample i of trip tr. */
static inline size_t gap_unit_of(const gap_trip *tr, size_t i)
{
  return tr->unit0 + (tr->nunit > 1 ? tr->blk[i] : 0);
}
/* mask[u] = 1 where unit u is held out by fold f of repetition r, 2 where
 * it trains it, 0 where it takes no part; returns the held-out count. */
size_t gap_fold_mask(const gap_ctx *g, int r, int f, unsigned char *mask);

double gap_chan_floor(int c);
int gap_piece_chan(int k);
double gap_soc_rmse_pp(double sse, double n);

/* Simulation: trip tr under aug into o; `drive` says whether the drive
 * stage must be re-run (else the cached tr->pm of g->base is used).
 * gap_sim_trip scores (the battery side from the logged drive where
 * tr->cond); gap_predict is the model as a user runs it. */
void gap_sim_trip(gap_ctx *g, gap_trip *tr, const gap_aug *aug, bool drive, gap_simout *o);
void gap_predict(gap_ctx *g, gap_trip *tr, const gap_aug *aug, gap_simout *o);
/* The battery stage's input power of samples i0 .. i0 + n - 1 of a trip
 * with the logged drive, under motor-efficiency scale es: where the torque
 * is not logged (a fill), the base's modelled drive (tr->pm), whatever
 * the model, so that nothing but the motor efficiency and the battery
 * side moves the battery simulation of such a trip. */
void gap_logged_drive(const gap_trip *tr, double es, double *out, size_t i0, size_t n);
/* Does aug differ from g->base in a drive-stage effect? */
bool gap_drive_differs(const gap_ctx *g, const gap_aug *aug);
double gap_total_energy(gap_ctx *g, const gap_aug *aug);   /* predicted, J */
void gap_cache_drive(gap_ctx *g);     /* every trip's drive stage for g->base */
void gap_base_outputs(gap_ctx *g, gap_trip *tr, gap_simout *o);

/* A trip's measured channel c and a simulation's counterpart (power:
 * V I, into buf); is sample i scored in channel c (torque: not at
 * standstill)? */
const double *gap_meas_of(const gap_trip *tr, int c, double *buf);
const double *gap_sim_of(const gap_simout *o, int c, size_t n, double *buf);
bool gap_scored(const gap_ctx *g, const gap_trip *tr, int c, size_t i);
void gap_measure_tau(gap_ctx *g);
void gap_noise_weights(gap_ctx *g);
/* The time lag between speed and current: estimated on each fold's
 * training units, scored as the time_lag effect on the held-out ones, and
 * removed from the measured channels when selected. */
void gap_time_lag(gap_ctx *g);
/* Simulates every trip under aug into its base (or fin) outputs and sums
 * the baseline (or final) figures, per trip and over all. */
void gap_summary_of(gap_ctx *g, const gap_aug *aug, bool final, gap_summary *s);
/* The figures of o on trip tr (sim_compare's, as `evsim run` has them). */
void gap_trip_summary(const gap_trip *tr, const gap_simout *o, gap_summary *s);

/* ---------------------------------------- gap_where.c */
extern const char *const gap_regime_names[GAP_NREGIME];
void gap_classify(gap_ctx *g);        /* regime of each sample */
void gap_where(gap_ctx *g);           /* g->cells */
void gap_worst_segments(gap_ctx *g);  /* g->seg */

/* ---------------------------------------- gap_which.c */
/* Fits, scores and selects the effects: g->res, g->sel, g->rank, g->base,
 * g->acc, each trip's held-out figures. */
void gap_which(gap_ctx *g);

/* ---------------------------------------- gap_out.c */
void gap_write_text(const gap_ctx *g, FILE *fp);
void gap_write_json(const gap_ctx *g, FILE *fp, bool one_line);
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
  bool progress;                   /* --progress (else: when stderr is a tty) */
  double bic_min;                  /* held-out BIC drop needed to select   */
  int folds;                       /* --folds K (0: the default)           */
  int reps;                        /* repetitions of the fold assignment   */
  uint64_t fold_seed;              /* --fold-seed                          */
  FILE *lines;                     /* --json-lines, --per-trip: JSON lines here */
  bool per_trip;                   /* --per-trip: each trip its own analysis */
} gap_options;
int gap_run(const gap_options *o, const char **paths, const bool *train, size_t np);
/* cmd_gap writing its JSON lines to `lines`; check_only: parse the options,
 * run nothing (0: they are good) (evsim batch --command gap). */
int gap_command(int argc, char **argv, FILE *lines, bool check_only);
/* fleet.c: --per-trip, each trip's analysis a JSON line on o->lines (a
 * failed one an error line); 0, or 1 when any failed. */
int fleet_gap_per_trip(const gap_options *o, const char **paths, size_t np);
/* Progress on stderr (when g->progress): what is being done, and the
 * time left once the work done so far says. */
void gap_progress(gap_ctx *g, const char *fmt, ...) EVSIM_PRINTF(2, 3);
/* The start of the effects' fits, the work that the time left is measured on. */
void gap_progress_mark(gap_ctx *g);

/* ---------------------------------------- synth.c */
/* y(t) = x(t - lag) by linear interpolation on the time stamps t, held at
 * the ends. */
void gap_delay(const double *t, const double *x, size_t n, double lag, double *y);

#endif
