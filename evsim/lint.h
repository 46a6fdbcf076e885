/* lint.h: data-quality checks of a trip log (`evsim lint`), run on a trip
 * as trip_read left it (evsim.h), and the choice among candidate accessory
 * channels.  See lint.c for what each check measures and why its
 * thresholds are where they are.
 *
 * The checks are functions over arrays or a const trip, so that the
 * reader (trip.c) and every command (trip_setup_load, setup.c) call the
 * same ones: the reader marks the logger fills and chooses the accessory
 * channel with them, and run, gap and the others lint each trip they
 * load, findings as warnings (errors with --strict).  Nothing here prints
 * but lint_print and cmd_lint.
 */
#ifndef EVSIM_LINT_H
#define EVSIM_LINT_H

#include "evsim.h"

/* X(enum, name printed in brackets after each finding) */
#define LINT_CHECKS(X)                  \
  X(AUX_BATTERY, "aux-over-battery")    \
  X(ELEV_JUMP, "elevation-jump")        \
  X(FILL, "logger-fill")                \
  X(SOC, "soc-vs-current")              \
  X(DISTANCE, "speed-vs-distance")      \
  X(AUX_PULSE, "aux-pulses")           \
  X(CHARGE, "charging")                \
  X(MISSING, "missing-column")

typedef enum {
#define X(e, name) LINT_##e,
  LINT_CHECKS(X)
#undef X
  LINT_CHECK_COUNT
} lint_check;
extern const char *const lint_check_name[LINT_CHECK_COUNT];

typedef struct {
  lint_check check;
  size_t i0, i1;       /* samples the finding spans (inclusive)          */
  bool resolved;       /* the reader has dealt with it (accessory pulses it
                          replaced, or a channel it chose instead): a note,
                          not a flag                                      */
  char msg[320];
} lint_finding;

typedef struct {
  lint_finding *f;
  size_t n, cap;
  size_t nflag;        /* findings not resolved: what flags a trip       */
  size_t per_check[LINT_CHECK_COUNT], resolved[LINT_CHECK_COUNT];
} lint_report;

void lint_report_free(lint_report *r);

typedef struct {
  double base_w;        /* always-on load the aux_w channel misses (the
                           vehicle's accessory_base_w), W                  */
  double capacity_ah;   /* NaN: fitted to the log                         */
  double charge_eff;    /* eta_b of eq 12                                 */
  double aux_margin_w;  /* standstill: aux may exceed P_bat by this much  */
  double elev_jump_m;   /* elevation change a stop may not exceed         */
  double soc_tol_pp;    /* SOC track vs coulomb count                     */
  const double *dist_m; /* logged distance per sample, or NULL            */
} lint_options;
extern const lint_options lint_defaults;
/* lint_defaults with the vehicle's base load, capacity and eta_b (veh
 * may be NULL). */
void lint_options_of(lint_options *o, const vehicle *veh);

/* ---- logger fills ---------------------------------------------------- */
/* Stretches of LINT_FILL_MIN_S or more over which the current is an exact
 * straight line, in a log whose current is noisy elsewhere.  Returns an
 * xmalloc'd array of *nspan spans (first and last sample, inclusive);
 * NULL when there are none.  Independent of how much of the log the
 * fills take: the noise is measured outside the candidate stretches. */
enum { LINT_FILL_MIN_S = 30 };
typedef trip_span lint_span;
lint_span *lint_fills(const double *time, const double *current, size_t n, size_t *nspan);

/* ---- stops on a charger ---------------------------------------------- */
/* The stops (speed below 0.5 km/h) of 10 s or more over which the median
 * current (+ discharge) is -LINT_CHARGE_A or lower, with what they took
 * (voltage may be NULL: kwh 0).  xmalloc'd, *nspan of them; NULL: none. */
typedef struct lint_charge {
  size_t i0, i1;        /* first and last sample                          */
  double median_a;      /* into the pack, A (> 0)                         */
  double ah, kwh;       /* charge and energy taken                        */
  double soc_pp;        /* the logged SOC's gain over the stop (NaN: no
                           SOC either side), set by the reader            */
} lint_charge;
lint_charge *lint_charges(const double *time, const double *speed, const double *current,
                          const double *voltage, size_t n, size_t *nspan);

/* ---- the checks ------------------------------------------------------ */
/* Each appends its findings to r; a check whose channels the log lacks
 * appends nothing and returns false (not applicable). */
bool lint_aux_battery(const trip *t, const lint_options *o, lint_report *r);
bool lint_elevation(const trip *t, const lint_options *o, lint_report *r);
/* the fills the reader found (t->fill) */
bool lint_fill(const trip *t, const lint_options *o, lint_report *r);
bool lint_soc(const trip *t, const lint_options *o, lint_report *r);
bool lint_distance(const trip *t, const lint_options *o, lint_report *r);
/* stops on which the pack takes LINT_CHARGE_A or more (median, into the
 * pack) for 10 s or more: a charger (the reader's, t->charge) */
#define LINT_CHARGE_A 2.0
bool lint_charging(const trip *t, const lint_options *o, lint_report *r);
/* the format's columns the log lacks (t->fmt_missing) for a channel the
 * simulation reads (the accessory load, the ambient and battery
 * temperatures, the SOC): what is simulated is not what the car did; the
 * columns only compared with (torque, current, voltage) are the reader's
 * note alone */
bool lint_missing(const trip *t, const lint_options *o, lint_report *r);
/* the accessory pulses the battery does not show in the channel the log
 * names aux_w (the reader's choice, t->aux_choice) */
bool lint_aux_pulses(const trip *t, const lint_options *o, lint_report *r);
/* All of the above; returns the number of findings added. */
size_t lint_trip(const trip *t, const lint_options *o, lint_report *r);
/* Prints a trip's findings, the first LINT_PRINT_MAX of each check, as
 * `file:line: warning: ... [check]` (error: with strict; a resolved one
 * as a note), and a note of how many more; skip: checks not to print (bit
 * 1 << check).  Returns the number of findings that flag the trip. */
enum { LINT_PRINT_MAX = 5 };
size_t lint_print(const trip *t, const lint_report *r, bool strict, unsigned skip);

/* ---- the accessory channel ------------------------------------------- */
/* Pulses: an upward step of more than LINT_PULSE_W between two samples
 * that falls back within LINT_PULSE_MAX_S to within half of it of the
 * level before.  The battery's answer to a pulse is the coefficient c of
 * its indicator in the local least squares
 *     p_bat ~ a + b drive + c [sample in the pulse]
 * over the pulse and LINT_PULSE_CTX_S on either side (without `drive`
 * when it is NULL or constant there); a pulse is confirmed when c is at
 * least half the pulse's mean excess over the line joining the levels
 * around it. */
#define LINT_PULSE_W 1000.0
#define LINT_PULSE_MAX_S 3.0
#define LINT_PULSE_CTX_S 2.0

typedef struct {
  const char *name;     /* for messages: "Heating Power LIN [W]+..."       */
  const double *w;      /* accessory power, W, per sample (NaN: missing)   */
} lint_aux_cand;

enum { LINT_AUX_MAX = TRIP_AUX_MAX };
typedef struct lint_aux_choice {
  int nc;               /* candidates                                     */
  char name[LINT_AUX_MAX][128]; /* their names                            */
  int chosen;           /* index of the candidate to use                  */
  bool repaired;        /* its unconfirmed pulses were replaced (out)     */
  size_t npulse[LINT_AUX_MAX], nunconf[LINT_AUX_MAX], unconf_samples[LINT_AUX_MAX];
  double unconf_j[LINT_AUX_MAX];   /* energy in the unconfirmed pulses   */
  size_t first_unconf[LINT_AUX_MAX]; /* sample of the first one          */
  char why[400];
} lint_aux_choice;

/* Chooses among nc (1..LINT_AUX_MAX) candidate accessory channels the one
 * the battery confirms: the least energy in pulses the battery power
 * (p_bat, W, + discharge) does not show; ties go to the earlier candidate
 * (list the reader's default first).  `drive` (may be NULL) is any signal
 * proportional to the drive power over a few seconds, e.g. motor torque x
 * speed: it lets the battery's answer be read while the car moves.  When
 * the chosen channel still has unconfirmed pulses and `out` is not NULL,
 * `out` (n samples) receives it with those pulses replaced by the line
 * joining the levels around them, and ch->repaired is set; otherwise out
 * receives a copy of the chosen channel.  ch->why says which channel and
 * why, in one line.  Returns ch->chosen, or -1 when nc is out of range. */
int lint_aux_choose(const lint_aux_cand *c, int nc, const double *time, const double *p_bat,
                    const double *drive, size_t n, double *out, lint_aux_choice *ch);

/* ---- the command ----------------------------------------------------- */
int cmd_lint(int argc, char **argv);

#endif
