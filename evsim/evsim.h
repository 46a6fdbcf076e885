/* evsim.h: the one internal header of evsim, in sections by file.
 *
 * evsim reads a vehicle (INI) and trip logs (CSV), derives acceleration,
 * jerk and grade from each, simulates the paper's powertrain and battery
 * model over it with the runtime's trip kernel (runtime/ev_trip.h) and
 * reports the energies of Maia et al. (2015) eq 15-20 and the error
 * metrics of its Tables 3-6.  It also fits the battery model to logged
 * voltage, current and SOC (section 3.3) and diagnoses where a simulation
 * departs from a log (gap.h).
 *
 * Pipeline, one file per stage: trip.c (CSV -> channels) -> signal.c (a,
 * jerk, grade) -> sim.c (the trip prepared for the kernel, a run, the
 * comparison with the log) -> report.c (text, JSON, per-sample CSV).
 * setup.c parses the trip options every command shares; vehicle_ini.c
 * loads the car; beta.c is the FLmRB's beta; fit.c the battery fit; main.c
 * the command table; json.c the JSON writer; util.c diagnostics, memory,
 * numbers, files.  Any reader that fills a `trip` (a streaming one too)
 * joins the pipeline at signal.c.  What this header does not list is
 * static.
 */
#ifndef EVSIM_H
#define EVSIM_H

#define _POSIX_C_SOURCE 200809L /* getc_unlocked, fmemopen, mkdtemp, fork, getpid */

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <sys/types.h>

#include "ev.h"
#include "ev_trip.h"
#include "fileio.h"
#include "fz_model.h"

/* double-typed NAN and INFINITY (the macros are float) */
#define NAN_D ((double)NAN)
#define INF_D ((double)INFINITY)

#if defined(__GNUC__)
#define EVSIM_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define EVSIM_PRINTF(f, a)
#endif

/* ------------------------------------------------------------ util.c */
/* Diagnostics in GNU format on stderr: `file:line:col: error: message`
 * (the _at forms, col the 1-based byte column of the field, key or value
 * at fault; the others and col 0 omit it, line 0 omits the line too), each
 * written with one call.  Errors are counted;
 * after DIAG_MAX_ERRORS further errors are dropped and one "too many
 * errors" line is printed.  Past DIAG_MAX_OTHER warnings and notes the
 * rest are counted, and diag_finish (at exit) says how many. */
enum { DIAG_MAX_ERRORS = 20, DIAG_MAX_OTHER = 200 };
void diag_finish(void);
void diag_error(const char *file, long line, const char *fmt, ...) EVSIM_PRINTF(3, 4);
void diag_warning(const char *file, long line, const char *fmt, ...) EVSIM_PRINTF(3, 4);
void diag_note(const char *file, long line, const char *fmt, ...) EVSIM_PRINTF(3, 4);
void diag_error_at(const char *file, long line, long col, const char *fmt, ...) EVSIM_PRINTF(4, 5);
void diag_warning_at(const char *file, long line, long col, const char *fmt, ...)
    EVSIM_PRINTF(4, 5);
void diag_note_at(const char *file, long line, long col, const char *fmt, ...) EVSIM_PRINTF(4, 5);
int diag_count(void);             /* errors so far */
/* The first error since diag_mark() (NULL: none) and the last error, as
 * printed: what a trip's JSON error line says (fleet.c). */
void diag_mark(void);
const char *diag_first_error(void);
const char *diag_last_error(void);
/* Where diagnostics go (stderr by default; NULL: nowhere, for the fuzz
 * targets, which feed millions of bad inputs). */
void diag_set_output(FILE *fp);
/* A progress line is open on the terminal: the next diagnostic clears it. */
void diag_line_open(void);
bool diag_quiet_set(bool quiet);  /* drop warnings and notes; returns old */

void *xmalloc(size_t n);
void *xcalloc(size_t n, size_t size);
void *xrealloc(void *p, size_t n);
double *xmalloc_d(size_t n);   /* n doubles (at least one) */
char *xstrdup(const char *s);
/* Parses a whole string as a finite double; false on anything else. */
bool parse_double(const char *s, double *out);
/* Why parse_double refused s, for a message: "is not a number", "is not a
 * number (NaN)", "is beyond the range of a double (+-1.8e308)", ... */
const char *not_number_why(const char *s);
/* The whole of a (small) file, NUL-terminated, its length in *len; NULL
 * after an error message.  Files above READ_FILE_MAX bytes are refused. */
enum { READ_FILE_MAX = 64 << 20 };
char *read_file(const char *path, size_t *len);
/* Lines of a stream, read in blocks: each ends at LF, CR LF or a lone CR
 * (old Macintosh CSV) and is stored with one '\n' (none on a last line
 * without an end), NUL-terminated, in r->line.  line_reader_next returns
 * the number of bytes stored (a NUL byte in the line counts as one), 0 at
 * the end, -1 on a read error. */
typedef struct {
  FILE *fp;
  char *buf, *line;
  size_t cap, len, pos, cr, line_cap;
  bool eof, skip_lf, cr_known;
} line_reader;
void line_reader_init(line_reader *r, FILE *fp);
/* The 1-based byte column where field f (0-based) of a CSV line starts,
 * past its leading blanks (delimiters inside quotes do not count), or 0
 * when the line has fewer fields: the column of a message about it. */
long csv_field_col(const char *line, size_t len, char delim, int f);
ssize_t line_reader_next(line_reader *r);
void line_reader_free(line_reader *r);
/* An input file opened for reading ("rb"), or NULL with the error said
 * (cannot open; a directory: "is a directory, not a WHAT"); noted as an
 * input, so that no output of the command replaces it. */
FILE *open_input(const char *path, const char *what);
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
/* Canonical channels of a trip log.  X(enum, column name, kind, plausible
 * range lo, hi, unit)
 *  REQ:  must be present, every field a finite number
 *  ROAD: one of grade_pct / elevation_m must be present (grade wins)
 *  MEAS: measured only, compared with the simulation; an empty field means
 *        "not measured at this sample" and is left out of the metrics
 *  OPT:  optional input; every field a finite number when present
 * A value outside its range is an error at its line: what no road car's
 * log can mean (a current of 10 kA, accessories that feed the battery),
 * so the model is never fed it.  time_s has no range: it must increase.
 * battery_c (the pack's temperature) is an input of the battery-resistance
 * temperature model; like ambient_c it may have gaps, held by sim.c. */
#define TRIP_CHANNELS(X)                                      \
  X(TIME, "time_s", REQ, -INF_D, INF_D, "s")                  \
  X(SPEED, "speed_kmh", REQ, 0, 500, "km/h")                  \
  X(GRADE, "grade_pct", ROAD, -100, 100, "%")                 \
  X(ELEV, "elevation_m", ROAD, -500, 9000, "m")               \
  X(CURRENT, "current_a", MEAS, -5000, 5000, "A")             \
  X(VOLTAGE, "voltage_v", MEAS, 1, 2000, "V")                 \
  X(SOC, "soc_pct", MEAS, 0, 100, "%")                        \
  X(AMBIENT, "ambient_c", MEAS, -60, 70, "degC")              \
  X(TORQUE, "motor_torque_nm", MEAS, -20000, 20000, "N m")    \
  X(AUX, "aux_w", OPT, 0, 200000, "W")                        \
  X(BATTERY_C, "battery_c", MEAS, -60, 100, "degC")

typedef enum {
#define X(e, name, kind, lo, hi, unit) CH_##e,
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
  X(TUM_I3, "tum-i3") \
  X(SUMO_FCD, "sumo-fcd")   /* SUMO's fcd-output XML, a trip per vehicle (fleet.c) */ \
  X(FASTSIM, "fastsim")     /* FASTSim's drive cycles, booked as FASTSim does */

typedef enum {
#define X(e, name) FMT_##e,
  TRIP_FORMATS(X)
#undef X
  FMT_COUNT
} trip_format;

/* A named extra column: a --map expression over the log's columns, read
 * beside the channels for the checks and choices the reader and lint make
 * (another heating channel, a logged distance), never simulated, compared
 * or range-checked; empty fields are NaN.  A format's own extras are
 * optional (left out where the log lacks a column); a command's are
 * required. */
typedef struct {
  const char *name;        /* e.g. "heat_lin_w"                           */
  const char *expr;        /* e.g. "Heating Power LIN [W]"                */
} trip_extra;
enum { TRIP_EXTRA_MAX = 16, TRIP_AUX_MAX = 8 };

/* Zero-initialised means the defaults (but max_gap_s, which must be set). */
typedef struct {
  trip_format format;
  const char *map;      /* --map SPEC, applied over the format's own map */
  double max_gap_s;     /* a longer time step is an error                */
  const trip_extra *extra; /* required extra columns                     */
  int nextra;
  /* The accessory channel (see trip.c): further candidates (--aux-alt, a
   * --map expression each), no format defaults (--no-aux-alt), and no
   * repair of the pulses the battery does not show (--no-aux-repair). */
  const char *aux_alt[TRIP_AUX_MAX - 1];
  int naux_alt;
  bool no_aux_alt, no_aux_repair;
} trip_options;

/* A stretch of samples, first and last inclusive. */
typedef struct { size_t i0, i1; } trip_span;

struct lint_aux_choice;    /* lint.h */

typedef struct {
  char *path;
  size_t n;
  double *ch[CH_COUNT]; /* NULL when the log has no such column          */
  size_t nmissing[CH_COUNT]; /* empty MEAS fields (stored as NaN)         */
  /* per channel, the columns the format's map names that the log lacks
   * ("'AirCon Power [kW]'"; NULL: none): the channel is then the sum of
   * the others, or absent (evsim lint: missing-column) */
  char *fmt_missing[CH_COUNT];
  long *line;           /* source line of each sample                    */
  /* a vehicle's trip from SUMO's fcd-output (fleet.c); NULL for a log:
   * its id and vType, and how its trip ended (fcd.h: left, end, error) */
  char *vid, *vtype;
  const char *vend;
  int nextra;           /* named extra columns (trip_options.extra and the
                           format's own that the log has)                 */
  char *extra_name[TRIP_EXTRA_MAX];
  double *extra[TRIP_EXTRA_MAX];
  trip_span *fill;      /* logger fills the reader found (lint_fills)    */
  size_t nfill;
  /* stops on a charger the reader found (lint_charges), measured as read */
  struct lint_charge *charge;
  size_t ncharge;
  /* the checks of evsim lint that flag the log (bit 1 << lint_check),
   * set by trip_setup_load: run's JSON record names them */
  unsigned lint_flags;
  /* how the accessory channel was chosen among its candidates (NULL: the
   * log has no aux_w) */
  struct lint_aux_choice *aux_choice;
  /* derived by signal.c (accel is kept when the reader gave it: SUMO's
   * own acceleration, so only jerk is differentiated) */
  double *dist_m, *accel, *jerk, *grade;
  size_t grade_clamped, elev_steps;
} trip;

bool trip_format_parse(const char *s, trip_format *out);
const char *trip_format_hint(const char *s); /* "; did you mean 'x'?" or "" */
/* Reads a log; prints every error and returns false on any. */
bool trip_read(trip *t, const char *path, const trip_options *opt);
/* The same from an open stream; path names it in messages. */
bool trip_read_fp(trip *t, const char *path, FILE *fp, const trip_options *opt);
/* Standard input can be read once: a reader of it (what, e.g. "the
 * manifest") takes it first; false, with the error said, when something
 * has it already (a trip named -, a manifest or an fcd file on it). */
bool trip_stdin_take(const char *what);
void trip_free(trip *t);
/* The extra column called name, or NULL when the trip has none. */
const double *trip_extra_of(const trip *t, const char *name);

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
/* The step bookkeeping of SUMO's battery device and FASTSim: row i holds
 * the step to row i + 1 with the mean of the two speeds, the difference
 * quotient of the speeds as its acceleration (unless the trip has its own,
 * which is then the end's) and the end's grade when the grade is given.
 * Then m a v dt is exactly the change of kinetic energy.  Sets t->accel,
 * which sig_derive then keeps. */
void sig_steps(trip *t);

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
  /* [log] current_lag_s: the logged current and voltage lag the speed by
   * this much (s); compared at t + lag, as gap's time_lag effect.  [log]
   * describes how the car's logs are made (their elevation source's grade
   * offset is ev_vehicle's grade_offset_pct), not the car. */
  double current_lag_s;
} vehicle;

/* Air density (kg/m^3) and rolling resistance coefficient at ambient
 * temperature amb_c (degC; NaN = not measured: the INI's constants). */
void vehicle_env(const vehicle *veh, double amb_c, double *rho, double *crr);
/* Does vehicle_env depend on the ambient temperature at all? */
bool vehicle_env_varies(const vehicle *veh);

bool vehicle_load(vehicle *veh, const char *path);
/* A key to write: its section, name, value as text and a comment (may be
 * NULL). */
typedef struct {
  const char *section, *key;
  char value[512];
  char comment[256];
} vehicle_edit;
/* Writes veh's file (as it is on disk) to fp with the edits: a key the
 * file has gets its new value and comment in place, the others are added
 * at the end of their section (a new section at the end of the file);
 * header, lines split at '\n', comes first as comments; map paths are
 * rewritten to name the same files from out_path's directory.  false
 * after an error message (the file cannot be read). */
bool vehicle_write(FILE *fp, const vehicle *veh, const char *out_path, const char *header,
                   const vehicle_edit *ed, int n);
/* The same from the file's text (len bytes, NUL-terminated, freed by the
 * caller); path names it in messages and locates the efficiency map. */
bool vehicle_load_text(vehicle *veh, const char *path, const char *text, size_t len);
void vehicle_free(vehicle *veh);

/* ------------------------------------------------------------ json.c */
/* One JSON writer (see json.c): block containers put each member on its
 * own line, inline ones on one; numbers round-trip (shortest of %.15g ..
 * %.17g), non-finite ones are null. */
enum { JSON_MAX_DEPTH = 16 };
#define JSON_BLOCK true
#define JSON_INLINE false
typedef struct {
  bool block, first;
  char close;
} json_level;
typedef struct {
  FILE *fp;
  int depth;
  json_level level[JSON_MAX_DEPTH];
  bool compact;   /* every container inline: a document on one line (JSON
                     Lines); json_begin clears it */
} json_writer;
void json_begin(json_writer *w, FILE *fp);
/* key: the member's name in an object, NULL in an array or at the top */
void json_object(json_writer *w, const char *key, bool block);
void json_array(json_writer *w, const char *key, bool block);
void json_end(json_writer *w);      /* closes the innermost; a newline at the top */
void json_number(json_writer *w, const char *key, double x);
void json_count(json_writer *w, const char *key, size_t n);
void json_bool(json_writer *w, const char *key, bool b);
void json_string(json_writer *w, const char *key, const char *s);   /* NULL: null */
void json_num_fmt(char *buf, size_t len, double x);

/* ------------------------------------------------------------ fis.c */
/* The signals evsim gives a FIS, each read by the input of that name or
 * alias (case-insensitive): the --fis contract (README).  Kinds: SIGK_TRIP
 * from the log (derived by signal.c); SIGK_DRIVE from the vehicle model's
 * demand before beta (eq 1); SIGK_STATE from the simulated state, so a FIS
 * that reads one is evaluated sample by sample in order (ev_trip_run).
 * X(enum, name, unit, aliases (space-separated), kind, what it is) */
typedef enum { SIGK_TRIP, SIGK_DRIVE, SIGK_STATE } fis_signal_kind;
#define FIS_SIGNALS(X)                                                                    \
  X(A, "a", "g", "accel acceleration", SIGK_TRIP, "acceleration, negative when braking")  \
  X(JERK, "jerk", "m/s^3", "", SIGK_TRIP, "da/dt")                                        \
  X(INCLINATION, "inclination", "%", "grade slope", SIGK_TRIP, "road grade, + uphill")    \
  X(SPEED, "speed", "km/h", "v velocity", SIGK_TRIP, "vehicle speed")                     \
  X(POWER, "power", "kW", "wheel_power", SIGK_DRIVE,                                      \
    "power at the wheels, F_te v (eq 1), - braking")                                      \
  X(SOC, "soc", "%", "state_of_charge", SIGK_STATE, "simulated SOC as the sample starts") \
  X(BATTERY_POWER, "battery_power", "kW", "p_battery", SIGK_STATE,                        \
    "V_t I of the sample before, + discharge")
typedef enum {
#define X(e, name, unit, aliases, kind, what) SIG_##e,
  FIS_SIGNALS(X)
#undef X
  SIG_COUNT
} fis_signal;
#define SIG_BIT(s) (1u << (s))
#define SIG_STATE_BITS (SIG_BIT(SIG_SOC) | SIG_BIT(SIG_BATTERY_POWER))
#define SIG_DRIVE_BITS SIG_BIT(SIG_POWER)
typedef struct {
  const char *name, *unit, *aliases;
  fis_signal_kind kind;
  const char *what;
} fis_signal_desc;
extern const fis_signal_desc fis_signals[SIG_COUNT];
/* The signal an input name reads, or -1. */
int fis_signal_find(const char *name);
/* One line per signal, for --help. */
void fis_signals_help(FILE *fp, const char *indent);

/* A model's inputs and output bound to evsim's signals: input k reads
 * signal sig[k]; out is the output index of beta. */
enum { FIS_MAX_INPUTS = 64 };
typedef struct {
  int nin, *sig, out;
  unsigned need;           /* SIG_BIT of every signal read                */
} fis_binding;
/* false after an error for every input that is no signal and for a model
 * without a beta output (path names the file in the messages). */
bool fis_bind(const fz_model *m, const char *path, fis_binding *b);
void fis_binding_free(fis_binding *b);
/* beta.c: fclc_load for evsim (block NULL: the only FUNCTION_BLOCK): models stay
 * loaded until every fis_load has had its fis_unload.  NULL after the
 * front end's messages. */
const fz_model *fis_load(const char *path, const char *block);
void fis_unload(void);
/* FNV-1a of a file's bytes: the compiled model names its source by it. */
uint64_t fis_hash(const char *text, size_t len);
/* The rules that fire at inputs `in` (m->inputs order), as fz_eval fires
 * them (inputs clamped to an explicit RANGE, weight included, the model's
 * min_degree; a NaN input fires none): their indices in fired[] and their
 * degrees in deg[] (m->nrules each); returns how many, -1 when the model
 * has more than FIS_MAX_INPUTS inputs. */
int fis_degrees(const fz_model *m, const double *in, double *deg, unsigned *fired);

/* ------------------------------------------------------------ beta.c */
/* Regeneration factor from a fuzzy system, given the sample's signals
 * (sig[SIG_COUNT], those in `need` filled).  ctx is the source's own state. */
typedef double (*beta_fn)(void *ctx, const double *sig);

typedef struct {
  beta_fn fn;
  void *ctx;
  const char *name;        /* for the summary: the model's file, and how  */
  unsigned need;           /* SIG_BIT of every signal the FIS reads       */
  void (*release)(void *ctx);
} beta_source;

/* Opens the fuzzy beta source: the FCL file when fis_path is non-NULL,
 * else the model compiled into evsim (make FLMRB=..., default
 * models/flmrb.fcl). */
bool beta_open(beta_source *b, const char *fis_path);
void beta_close(beta_source *b);
/* A source over a model in memory (not owned: it must outlive b), bound
 * like --fis's; name is shown in summaries.  false after a message. */
bool beta_open_model(beta_source *b, const fz_model *m, const char *name);
/* The source as a model, for the rule degrees (--rule-stats): --fis's own,
 * or for the compiled one its FCL file, read again and checked to be the
 * file it was compiled from (else an error: rebuild, or pass --fis).  The
 * model stays loaded until beta_close.  NULL after a message. */
const fz_model *beta_model(beta_source *b, const fis_binding **bind);
/* The file the compiled model was made from, and its FUNCTION_BLOCK. */
extern const char beta_compiled_source[], beta_compiled_block[];

/* ------------------------------------------------------------ setup.c */
/* The trip options every command shares, parsed by one function with one
 * set of defaults (trip_setup_init):
 *   --vehicle V.ini                                             (TS_VEHICLE)
 *   --regen full|fuzzy|none  --fis F.fcl                        (TS_REGEN)
 *   --format canonical|tum-i3  --map SPEC  --max-gap S  --aux-alt EXPR
 *   --no-aux-alt  --no-aux-repair  --strict                     (TS_READ)
 *   --accel-window S  --jerk-window S  --grade-window M         (TS_SIGNAL)
 *   --soc0 PCT                                                  (TS_SOC0)
 * A command takes the groups in its mask; trip_setup_help prints them for
 * its --help. */
enum { TS_VEHICLE = 1, TS_READ = 2, TS_SIGNAL = 4, TS_SOC0 = 8, TS_REGEN = 16,
       TS_MODEL = TS_VEHICLE | TS_REGEN, TS_ALL = 31 };
/* ... and --vehicle and --fis may each be given twice (compare's A and B) */
enum { TS_TWO = 32 };
/* SOC at the start of a log without soc_pct (not 100 %: eq 10's ln(1 - SOC)
 * makes E_oc fall steeply near full, and a full battery takes no charge) */
#define SIM_SOC0_DEFAULT_PCT 90.0
#define TRIP_MAX_GAP_DEFAULT_S 5.0
typedef struct {
  const char *vehicle, *fis;
  const char *vehicle_b, *fis_b;   /* the second of each, under TS_TWO    */
  ev_regen regen;
  bool regen_set;
  trip_options trip;       /* --format, --map, --max-gap, the accessory's  */
  bool strict;             /* --strict: lint findings are errors          */
  signal_options sig;      /* the windows of signal.c                     */
  double soc0_pct;         /* --soc0; NaN: the log's first soc_pct, else
                              SIM_SOC0_DEFAULT_PCT                         */
} trip_setup;
void trip_setup_init(trip_setup *s);
/* If argv[*i] is one of the options in mask: consumes it and its value
 * (advancing *i) and returns 1; returns 0 for any other argument and -1
 * after printing why a value is bad. */
int trip_setup_arg(trip_setup *s, unsigned mask, int argc, char **argv, int *i);
/* After the arguments: --fis implies --regen fuzzy and goes only with it;
 * --vehicle is required when need_vehicle.  false after a message. */
bool trip_setup_done(trip_setup *s, bool need_vehicle);
void trip_setup_help(FILE *fp, unsigned mask);
/* Reads a log, lints it (lint.h: the findings as warnings, or as errors
 * with --strict, which fail the load; the base load and capacity from the
 * vehicle when there is one) and derives a, jerk and grade with the
 * setup's options.  false after printing the errors (t is freed then). */
bool trip_setup_load(trip *t, const char *path, const trip_setup *s, const vehicle *veh);
/* "--help" or "-h" */
bool is_help(const char *arg);
/* The command line's usage error: the message, then "try evsim CMD --help";
 * returns 2. */
int usage_error(const char *cmd, const char *fmt, ...) EVSIM_PRINTF(2, 3);
/* The usage error of option o the command does not take: "o needs a
 * value" when its help (printed by usage) names o, "did you mean" the
 * nearest option it names when one is near; returns 2. */
int unknown_option(const char *cmd, void (*usage)(FILE *), const char *o);
/* The same where the help is a text and the trip options of mask (0: none). */
int unknown_option_text(const char *cmd, const char *help, unsigned mask, const char *o);

/* ------------------------------------------------------------ sim.c */
/* The one simulation path.  A model (vehicle, beta source, kernel tables)
 * is opened once; each trip is prepared once for the kernel of
 * runtime/ev_trip.h (sim_prepare: speed, dt, accessory power, ambient and
 * the weather it sets, beta, the initial SOC), then simulated by
 * ev_trip_drive and ev_trip_battery, by run and compare (sim_run), gap and
 * synth alike. */
typedef struct {
  vehicle veh;
  ev_regen regen;
  beta_source beta;        /* under EV_REGEN_FUZZY                        */
  ev_tables *tb;           /* the kernel's tables (xmalloc'd)              */
} sim_model;
/* false after printing why (m is then closed) */
bool sim_model_open(sim_model *m, const trip_setup *s);
void sim_model_close(sim_model *m);

/* A trip prepared for the kernel: k's arrays are owned here. */
typedef struct {
  ev_trip k;
  const trip *t;
  double *amb;             /* ambient per sample, gaps held; NULL without */
  double soc0_pct;
  const char *soc0_from;   /* "--soc0", "the log", "default ..."          */
  size_t n_bad;            /* samples clamped to the model's input limits */
} sim_trip;
/* soc0_pct: NaN for the log's first soc_pct (else SIM_SOC0_DEFAULT_PCT).
 * Beta is asked of the FIS only where eq 5 reads it (a 770-rule
 * interpreter is the costliest part of a sample), elsewhere it is 1:
 * where the vehicle as it is brakes (run, compare), or where any change of
 * the road load could make it brake, a < 0 or downhill (gap, synth). */
typedef enum { SIM_BETA_BRAKING, SIM_BETA_POSSIBLE } sim_beta_where;
void sim_prepare(sim_trip *s, const sim_model *m, const trip *t, double soc0_pct,
                 sim_beta_where where);
void sim_trip_free(sim_trip *s);

/* Measured against simulated: the paper's Tables 3, 4 and 6 and gap's
 * figures, one definition.  Current over the samples where it is
 * measured; energies (eq 18-20) over the samples where current and
 * voltage both are, measured and simulated alike; SOC where it is. */
typedef struct {
  size_t n;
  const double *dt, *i, *v, *soc;   /* measured (SOC a fraction); NULL: none */
} sim_meas;
typedef struct {
  size_t n_cur, n_cur_neg, n_soc, n_energy;
  double sse_current;                      /* A^2, summed                 */
  double mse_current_all, mse_current_neg; /* Table 3, A^2                */
  double rmse_current;                     /* A                           */
  double mse_soc;                          /* Table 4, SOC as a fraction  */
  double soc_end_error_pp;  /* SOC_sim - SOC_meas at the last measured one */
  double soc_meas_final_pct;
  double m_supplied_j, m_recovered_j, m_battery_j; /* eq 18-20 measured    */
  double s_supplied_j, s_recovered_j, s_battery_j; /* and simulated, same samples */
  double mse_e_supplied, mse_e_recovered, mse_e_battery; /* Table 6: MSE of the
                               cumulative energy curves, kWh^2             */
  double energy_error_pct;  /* 100 (E_meas - E_sim) / |E_meas|, eq 20      */
  double sse_neg, sse_soc, sse_cum[3];     /* running sums                */
} sim_metrics;
void sim_compare(const sim_meas *ms, const double *i, const double *v, const double *soc,
                 sim_metrics *r);
/* The same over a trip in pieces: begin, add each piece of n samples
 * (measured mi, mv, msoc may be NULL), end. */
void sim_compare_begin(sim_metrics *r);
void sim_compare_add(sim_metrics *r, size_t n, const double *dt, const double *mi,
                     const double *mv, const double *msoc, const double *i, const double *v,
                     const double *soc);
void sim_compare_end(sim_metrics *r);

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
  X(soc_pct, "%.5f")                         \
  X(accessory_w, "%.3f")

typedef struct {
#define X(name, fmt) double name;
  SAMPLE_COLUMNS(X)
#undef X
} sample;

/* Totals of a run: the runtime's books (eq 15-20) and, where the log has
 * measured channels, the comparison. */
typedef struct {
  ev_regen regen;
  ev_state st;              /* eq 15-20 and the runtime's counters        */
  double soc0;              /* initial SOC, fraction                      */
  double soc0_pct;          /* the same as given (--soc0, the log), in %  */
  const char *soc0_from;
  size_t n_braking;         /* samples with tau_g < 0                     */
  double beta_mean;         /* mean beta applied over them                */
  sim_metrics m;            /* measured vs simulated                      */
} run_totals;

/* y[k] = x(t[i0 + k] + lag), k < m, by linear interpolation on the time
 * stamps t (n of them), NaN outside them: a logged channel lag seconds
 * later, as gap's time_lag effect and [log] current_lag_s compare it. */
void sim_shift(const double *t, const double *x, size_t n, double lag, size_t i0, size_t m,
               double *y);
/* Simulates a trip as it is (run, compare), in pieces through the same
 * preparation as sim_prepare: `out` (may be NULL) receives one sample per
 * log row; soc0_pct as for sim_prepare. */
void sim_run(const sim_model *m, const trip *t, double soc0_pct, sample *out, run_totals *tot);
/* The same, showing obs each braking sample (tau_g < 0, where eq 5 reads
 * beta) in order: its FIS signals (the state ones too), the beta applied,
 * its braking energy at the wheels (eq 16 + 17) and the part regenerated
 * (eq 17), in J, and the simulated current. */
typedef struct {
  const trip *t;
  size_t i;                 /* the log row                                 */
  double sig[SIG_COUNT];
  double soc;               /* the SOC its current is solved at (fraction) */
  double beta, e_brake_j, e_regen_j, current_a;
} sim_braking;
typedef void (*sim_observe_fn)(void *ctx, const sim_braking *s);
void sim_run_observed(const sim_model *m, const trip *t, double soc0_pct, sample *out,
                      run_totals *tot, sim_observe_fn obs, void *obs_ctx);

/* ------------------------------------------------------------ report.c */
void report_text(FILE *fp, const trip *t, const vehicle *veh, const run_totals *r,
                 const char *beta_name);
/* The summary as one JSON object (block: one key a line; inline: the
 * whole object on one line) */
void report_json(json_writer *w, const trip *t, const vehicle *veh, const run_totals *r,
                 const char *beta_name, bool block);
/* evsim compare: Tables 3-6 with two columns, each a run of the trip, and
 * with delta a third, the second minus the first.  what NULL: the
 * default comparison (column 0 fuzzy, 1 full, the paper's heads). */
typedef struct {
  const char *label;       /* the column's head: "with FLmRB", "A"        */
  const char *what;        /* what the column is (vehicle, regen, beta)    */
  const vehicle *veh;
  const run_totals *r;
} compare_col;
void report_compare(FILE *fp, const trip *t, const compare_col c[2], bool delta);
void report_samples(FILE *fp, const sample *s, size_t n);

/* ------------------------------------------------------------ rulestats.c */
/* run --rule-stats: per rule, over the braking samples of a run or several
 * (rulestats.c says what each figure is). */
typedef struct {
  size_t n;                 /* samples where it fired                      */
  double sum, max;          /* of its degree there                         */
  double e_brake_j, e_regen_j;  /* its share of their braking, regen energy */
} rule_stat;
typedef struct {
  const fz_model *m;
  const fis_binding *bind;
  unsigned nrules;
  rule_stat *r;
  size_t samples, none;     /* braking samples; those where no rule fired  */
  double e_brake_j, e_regen_j;
  double *deg;
  unsigned *fired;
} rule_stats;
/* false after a message (the model's file cannot be read) */
bool rule_stats_begin(rule_stats *rs, beta_source *b);
void rule_stats_add(void *ctx, const sim_braking *s);   /* a sim_observe_fn */
/* The CSV, one row per rule in the model's order; a note on stderr says
 * how many fired (path names the file). */
void rule_stats_write(const rule_stats *rs, FILE *fp, const char *path);
void rule_stats_free(rule_stats *rs);

/* Its members, into an object the caller opened (fleet.c adds by_regen) */
void report_json_members(json_writer *w, const trip *t, const vehicle *veh, const run_totals *r,
                         const char *beta_name);

/* ------------------------------------------------------------ fcd.c */
/* SUMO's fcd-output XML as trips (fcd.h is the reader).  Under --format
 * sumo-fcd an input is FILE (every vehicle's trip), FILE#ID (vehicle ID's
 * first trip) or FILE#ID@K (its K-th); a path that exists is a FILE. */
/* trip_read under --format sumo-fcd: the one trip PATH names (FILE#ID, or
 * a file of one trip).  false after a message. */
bool fcd_read_trip(trip *t, const char *path, const trip_options *opt);
/* Is path a whole fcd file (every vehicle's trip) under opt? */
bool fcd_whole_file(const char *path, const trip_options *opt);
/* The file part of FILE#ID[@K] (freshly allocated). */
char *fcd_file_of(const char *path);
/* The reader's trip f as t, its arrays taken over (f is freed); check:
 * the --max-gap test (false after an error; not for a trip the file's
 * error cut short, which is reported as such). */
struct fcd_trip_s;
bool fcd_take_trip(trip *t, struct fcd_trip_s *f, const char *file, const trip_options *o,
                   bool check);

/* ------------------------------------------------------------ fleet.c */
/* Many trips at once (see fleet.c): SUMO's fcd-output as trips, one JSON
 * line per trip, the fleet summary.  Under --format sumo-fcd, FILE is
 * every vehicle's trip, FILE#ID vehicle ID's, FILE#ID@K its K-th. */
/* Each trip of an input, read and derived with the setup's options (as
 * trip_setup_load): a log or FILE#ID is one; a whole fcd file is every
 * vehicle's, streamed as the reader hands them over.  fn owns t (it must
 * trip_free it); err is NULL, or the trip's first error as printed (t then
 * holds what is known: path, vehicle, samples read).  fn returning false
 * stops.  true when every trip was read without an error. */
typedef bool (*fleet_trip_fn)(void *ctx, const char *input, trip *t, const char *err);
bool fleet_each(const char *path, const trip_setup *s, const vehicle *veh, fleet_trip_fn fn,
                void *ctx);

/* Totals over trips (vehicle-hours, km, kWh) under the trips' own --regen,
 * and under fuzzy, full and none for those simulated with FLEET_BY_REGEN:
 * kwh and by[k] hold battery supplied, recovered, total. */
/* A trip under fuzzy, full and none (FLEET_BY_REGEN): battery supplied,
 * recovered, total kWh and the final SOC % of each. */
typedef struct {
  double r[3][4];
} fleet_by;
typedef struct {
  size_t trips, failed, samples, n_by;
  double hours, km, kwh[3], by[3][3];
} fleet_sum;
void fleet_sum_add(fleet_sum *f, size_t samples, double duration_s, double km, double supplied,
                   double recovered, double total, const fleet_by *by);
void fleet_sum_text(FILE *fp, const fleet_sum *f, const char *regen);
void fleet_sum_json(json_writer *w, const char *key, const fleet_sum *f);

enum { FLEET_BY_REGEN = 1,     /* also simulate under fuzzy, full and none */
       FLEET_PROFILE = 2 };    /* CPU time of each stage on stderr           */
/* Every trip of an input, each one JSON line on fp (run --json-lines and
 * batch alike; sum may be NULL); 0, or 1 when any trip failed (it has an
 * error line). */
int fleet_lines(const sim_model *m, const trip_setup *s, const char *path, unsigned flags,
                FILE *fp, fleet_sum *sum);
/* The same as a table, one row per trip (run's text for an fcd file). */
int fleet_table(const sim_model *m, const trip_setup *s, const char *path, unsigned flags,
                FILE *fp, fleet_sum *sum);
/* A trip's JSON line: run's record on one line (+ by_regen when by). */
void fleet_run_line(FILE *fp, const sim_model *m, const trip *t, const run_totals *tot,
                    const fleet_by *by);
/* A failed trip's line: {"trip", ["vehicle_id", ...,] "error"} */
void fleet_error_line(FILE *fp, const char *input, const trip *t, const char *err);

/* ------------------------------------------------------------ batch.c */
int cmd_batch(int argc, char **argv);
/* ------------------------------------------------------------ summary.c */
int cmd_summary(int argc, char **argv);

/* ------------------------------------------------------------ fit.c */
int cmd_fit_battery(int argc, char **argv);
/* Scales the columns of the m x n column-major A to unit norm before a
 * least-squares solve, the factors in scale[n] (1 for a zero column): the
 * solve is then well-conditioned whatever the columns' units, and the
 * solution of the original problem is x_c = y_c scale[c] (fit-battery,
 * fit-motor). */
void lsq_unit_columns(double *A, size_t m, int n, double *scale);

/* ------------------------------------------------------------ tune.c */
int cmd_tune(int argc, char **argv);

/* ------------------------------------------------------------ gap.h */
int cmd_gap(int argc, char **argv);
int cmd_synth(int argc, char **argv);

#define EVSIM_VERSION "0.2"

#endif
