/* libfclc.h: fclc's front end as a library, build/libfclc.a.
 *
 * Reads a fuzzy system written in FCL (IEC 61131-7, and the jFuzzyLogic and
 * fuzzylite spellings fclc accepts), checks everything a compiler can, and
 * returns one flat model (runtime/fz_model.h) per FUNCTION_BLOCK, ready for
 * runtime/fz_eval.h (also in the archive) or for a printer.  Diagnostics go
 * to stderr in GNU format (file:line:col: error: ...), errors capped at 20.
 * The archive also holds fileio.h: the whole-file reader and the output
 * files of fclc and evsim.
 *
 * Every global symbol of the archive starts with fclc_ or fz_.  The library
 * keeps one file's models at a time, in static storage: not reentrant.
 *
 *   fclc_options o = {0};             // zero is the default for every field
 *   o.show = FCLC_SHOW_ERRORS;
 *   fclc_configure(&o);               // counts start again at zero
 *   const fz_model *m = fclc_load("models/flmrb.fcl", NULL);
 *   if (!m) ...                       // the reasons are on stderr
 *   ... fz_eval(m, ...) ...
 *   fclc_release();                   // frees m and all it points to
 *
 * Model facts the loader guarantees (beyond runtime/fz_model.h):
 *   - vars are ordered inputs (declaration order), then outputs, then VAR
 *     locals, so an input's index in vars equals its position in in[] and
 *     m->inputs[k] == k; param_var[i] holds such a vars index.
 *   - has_range == 0: no RANGE was written; min/max are estimated from the
 *     terms as jFuzzyLogic does (points: first..last x; TRIAN/TRAPE: ends;
 *     gauss: mean +- 4 sigma; gbell: mean +- width * 999^(1/2slope); sigm:
 *     center +- 9/|gain|; cosine: its support; singletons: their x), and
 *     are -HUGE_VAL/+HUGE_VAL when no term gives an extent (an input that is
 *     only used as a term parameter).  jFuzzyLogic never clamps such inputs.
 *     Under --dialect jfuzzylogic or fuzzylite every input has has_range 0
 *     (neither peer clamps one; min/max keep the RANGE written).
 *   - output POINTS terms are clipped to an explicit RANGE (with a warning).
 *   - every rule premise tests inputs only (under --dialect fuzzylite also
 *     outputs: fuzzylite's chained rules); every conclusion names an output.
 *   - METHOD COGS is FZ_METHOD_COGS when all the output's terms are
 *     singletons (or under --dialect jfuzzylogic), else FZ_METHOD_WAVG
 *     (fuzzylite writes COGS for its WeightedAverage, also over Linear and
 *     Tsukamoto terms); jFuzzyLogic's COGF is FZ_METHOD_COGS (each value's
 *     activations accumulated with ACCU); either is FZ_METHOD_WAVG where no
 *     ACCU is given, except under --dialect jfuzzylogic (ACCU SUM there).
 *     COGSS is FZ_METHOD_WSUM.  Linear FUNCTION terms become FZ_SHAPE_LINEAR
 *     with one coefficient per input (in order) and the constant last; the
 *     others FZ_SHAPE_FUNCTION formulas (fz_model.h).
 *   - POINTS terms have jump FZ_JUMP_FIRST only where a step up makes it
 *     differ from FZ_JUMP_MAX (one model, one spelling).
 *   - DEFAULT: FZ_DEFAULT_VALUE (0 when absent), FZ_DEFAULT_NAN, or
 *     FZ_DEFAULT_NC with default_value the value before `| NC` (NaN for a
 *     bare NC or `nan | NC`).
 */
#ifndef LIBFCLC_H
#define LIBFCLC_H

#include <stdbool.h>
#include <stddef.h>

#include "fileio.h"
#include "fz_model.h"

#define FCLC_VERSION "0.1"

/* Which diagnostics are printed (all are counted). */
typedef enum { FCLC_SHOW_ALL, FCLC_SHOW_ERRORS, FCLC_SHOW_NOTHING } fclc_show;

/* How the following loads read and report.  Zero-initialise it: a field
 * added later (the FCL dialect to read, say) is 0 for today's behaviour. */
typedef struct {
  fclc_show show;
  unsigned dialect;    /* fz_dialect (fz_model.h): FZ_DIALECT_IEC is 0 */
} fclc_options;

/* Sets the options for the loads that follow (NULL: the defaults) and
 * starts the error and warning counts again at zero. */
void fclc_configure(const fclc_options *opt);

/* Reads path ("-" = stdin), parses, checks, prints every diagnostic and
 * returns the model of FUNCTION_BLOCK `block`, or of the only FUNCTION_BLOCK
 * when block is NULL.  Returns NULL when there was any error, when block
 * names no FUNCTION_BLOCK, or when block is NULL and the file has several
 * (the message lists them). */
const fz_model *fclc_load(const char *path, const char *block);
/* The same for every FUNCTION_BLOCK: returns how many (>= 1) and sets
 * *models, or returns -1 on error. */
int fclc_load_all(const char *path, const fz_model *const **models);
/* Frees everything the loads allocated (all models they returned). */
void fclc_release(void);

/* m in float (fz_model_f, for runtime/fz_eval_f.c): each real rounded to
 * float; freed with the models by fclc_release. */
const fz_model_f *fclc_model_float(const fz_model *m);

/* "Did you mean" (hint.c).  The edit distance of two short words
 * (insertions, deletions, changes and swaps of neighbours; over 48
 * letters: 1000).  A search for the candidate nearest to word: start with
 * fclc_hint h = {word}, offer each candidate to fclc_hint_try, and h.best
 * is the nearest that is near enough to suggest (a third of its letters
 * wrong at most, or word a prefix of it), or NULL.  And the option of a
 * usage text (its words that start with '-' after a blank or '[') nearest
 * to word: 0 when word is one of them, 1 with the nearest in best, -1 when
 * none is near. */
int fclc_edit_distance(const char *a, const char *b);
typedef struct {
  const char *word;
  const char *best; /* the nearest so far, a candidate offered */
  int best_d;       /* its distance (0 before any: none) */
} fclc_hint;
void fclc_hint_try(fclc_hint *h, const char *candidate);
int fclc_nearest_option(const char *text, const char *word, char *best, size_t size);
/* "; did you mean '--x'?" for a message about word, or "" (a static buffer). */
const char *fclc_did_you_mean(const char *text, const char *word);

/* The program a message without a file starts with ("NAME: error: cannot
 * open 'x.fcl'"): "fclc" unless a program that links the library says
 * its own name. */
void fclc_set_program(const char *name);

/* Errors and warnings since fclc_configure. */
int fclc_errors(void);
int fclc_warnings(void);

/* Parses and checks a buffer (not NUL-terminated) as file `name`, printing
 * no diagnostic when quiet; returns the number of errors.  Frees all it
 * allocated (the fuzz and bench entry). */
int fclc_check_buffer(const char *name, const char *buf, size_t len, bool quiet);

/* FCLC_VERSION of the library linked. */
const char *fclc_version(void);

#endif
