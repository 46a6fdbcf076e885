/* emit.h: the back ends of `fclc compile` (fclc/compile.c, fclc/emit_*.c).
 *
 * Every back end is a printer over the flat model (runtime/fz_model.h): it
 * never sees the syntax tree.  compile.c parses the command line, loads the
 * model, opens the output files (as temporary files beside their final
 * names) and calls one emitter; the files are renamed into place only when
 * the emitter and every write succeeded, so a failed run leaves nothing.
 *
 * emit_plan.c decides whether a model is in the fast subset (singleton inputs
 * with piecewise-linear terms, conjunctive rules, COG over piecewise-linear
 * output terms with ACCU MAX): if so it precomputes the cell tables and rule
 * index that the table and unrolled back ends print; otherwise both back ends
 * print the model itself and call the reference evaluator (the general path).
 */
#ifndef FCLC_EMIT_H
#define FCLC_EMIT_H

#include <stdint.h>
#include <stdio.h>
#include "fz_model.h"
#include "fz_eval.h"

/* X(enum, --emit name, writes a header) */
#define EMIT_KINDS(X)              \
  X(TABLE, "table", 1)             \
  X(UNROLLED, "unrolled", 1)       \
  X(FCL, "fcl", 0)                 \
  X(FUZZYLITE, "fuzzylite", 0)     \
  X(FIS, "fis", 0)

typedef enum {
#define X(e, name, h) EMIT_##e,
  EMIT_KINDS(X)
#undef X
  EMIT_KIND_COUNT
} emit_kind;

typedef struct {
  emit_kind kind;
  int real_float;          /* --real float                                   */
  fz_options centroid;     /* --centroid exact | sampled:N[:rule]            */
  const char *prefix;      /* C prefix, already sanitised                    */
  const char *source;      /* model path as given, for the banner (sanitised */
                           /* before it is printed)                          */
  const char *header_name; /* basename of OUT.h, for the #include            */
} emit_opts;

/* ---------------------------------------------------------------- emit_util.c */
void *emit_alloc(size_t n);                 /* zeroed; exits on failure   */
void emit_release(void);                    /* frees all emit_alloc gave  */
char *emit_strdup(const char *s);

/* C identifier made from an FCL name: every byte outside [A-Za-z0-9_] becomes
 * '_', a leading digit (or an empty name) gets "v_" in front, and a C keyword
 * or reserved spelling (leading "__" or "_" + capital) gets a trailing '_'.
 * emit_c_names then makes a list of names distinct by appending _2, _3, ...
 * to the later of two equal names, in list order. */
char *emit_c_ident(const char *name);
void emit_c_names(char **names, unsigned n);

/* Shortest "%.*g" text (15, 16 or 17 digits) that reads back as v. */
void emit_num(char *buf, size_t size, double v);
/* A C floating literal of v: double, or float (with an f suffix) when
 * real_float; negative values are parenthesised when paren. */
void emit_c_real(char *buf, size_t size, double v, int real_float, int paren);
/* Print a C literal through fprintf. */
void emit_put_real(FILE *f, double v, int real_float);
/* Text safe inside a C comment: only [A-Za-z0-9_./+-] and space survive. */
void emit_comment_text(char *buf, size_t size, const char *s);
/* Some output's DEFAULT is NaN (or not finite): the C file needs <math.h>. */
int emit_default_nan(const fz_model *m);
/* The first line of every generated file. */
void emit_banner(FILE *f, const emit_opts *o, const char *open, const char *close);

/* The C names of a model's inputs and outputs (fields of the structs). */
typedef struct {
  char **in, **out;
} emit_names;
void emit_make_names(const fz_model *m, emit_names *n);

/* ---------------------------------------------------------------- emit_plan.c */
/* One candidate term of an input cell: mu(x) = y + (x - brk[k]) * slope. */
typedef struct {
  uint16_t term;           /* index among the input's terms                 */
  double y, slope;
} plan_cand;

typedef struct {
  unsigned nbrk;           /* breakpoints brk[0] = min < ... < brk[n-1] = max */
  double *brk;
  /* cell 2k is the point brk[k], cell 2k+1 the open interval (brk[k], brk[k+1]);
   * cells 0 .. 2*nbrk-2, candidates of cell c: cand[cell[c] .. cell[c+1]-1] */
  unsigned *cell;
  plan_cand *cand;
  unsigned maxact;         /* most terms nonzero at one x                    */
} plan_in;

/* One term of an output segment: linear from ya at p[j] to yb at p[j+1]. */
typedef struct {
  uint16_t term;
  double ya, yb;
} plan_seg;

typedef struct {
  unsigned nseg;           /* segments [p[j], p[j+1]], p[0] = min, p[nseg] = max */
  double *p;
  unsigned *seg;           /* nseg+1 offsets into sc                        */
  plan_seg *sc;
  unsigned maxseg;         /* most terms in one segment                      */
} plan_out;

/* A rule premise as the fast path evaluates it: a conjunction of terms. */
typedef struct {
  unsigned nprem;
  uint16_t *pin, *pterm;   /* input index (0..ninputs-1), term within input  */
  unsigned nconcl;
  uint16_t *cout, *cterm;  /* output index, term within output               */
  double weight;
} plan_rule;

typedef struct {
  int fast;                /* 1: the fast path applies                        */
  char why[160];           /* else: the first reason it does not              */
  unsigned nin, nout;
  plan_in *in;
  plan_out *out;
  unsigned and_op, act;    /* 0 MIN, 1 PROD                                  */
  unsigned nrules;
  plan_rule *rules;
  int weighted;            /* some weight != 1                                */
  /* dense grid index: every rule names each input once, combinations unique */
  int grid;
  unsigned long ncombo;    /* product of the inputs' term counts             */
  unsigned long *stride;   /* combination = sum term[i] * stride[i]          */
  uint16_t *gconcl;        /* [combo * nout + o]: output term or NONE        */
  double *gweight;         /* [combo]                                         */
  uint16_t gnone;          /* the NONE marker: largest output term count     */
  /* per-term rule lists: rule r is listed under its anchor, its first term */
  unsigned *afirst;        /* [input term offset + term], size total+1       */
  unsigned *arule;
  unsigned *term_off;      /* input i's terms are term_off[i] .. +nterms     */
  unsigned nterm_in;       /* total input terms                              */
  unsigned nterm_out;      /* total output terms                             */
  unsigned *oterm_off;
} plan;

void plan_build(const fz_model *m, const fz_options *centroid, plan *p);

/* ---------------------------------------------------------------- emitters */
/* c is OUT.c (or the single output), h is OUT.h or NULL.  Return 0 or -1
 * after printing a diagnostic. */
int emit_table(const fz_model *m, const emit_opts *o, FILE *c, FILE *h);
int emit_unrolled(const fz_model *m, const emit_opts *o, FILE *c, FILE *h);
int emit_fcl(const fz_model *m, const emit_opts *o, FILE *c, FILE *h);
int emit_fuzzylite(const fz_model *m, const emit_opts *o, FILE *c, FILE *h);
int emit_fis(const fz_model *m, const emit_opts *o, FILE *c, FILE *h);

/* The FCL printer (emit_fcl.c): canonical IEC, or the fuzzylite 6 dialect. */
int emit_fcl_dialect(const fz_model *m, const emit_opts *o, FILE *f, int fuzzylite);

/* Shared by the C back ends (emit_table.c): the header, and the general path
 * (the model printed as fz_model data, evaluated by runtime/fz_eval.c). */
void emit_header(const fz_model *m, const emit_opts *o, const emit_names *n, FILE *h);
void emit_general(const fz_model *m, const emit_opts *o, const emit_names *n,
                  const char *why, FILE *c);
/* The frame of a C back end: plan, banner, the fast path when the plan allows
 * it (and no output segment holds more than maxseg terms) or the general
 * path, then the header. */
typedef void (*emit_fast_fn)(const fz_model *m, const emit_opts *o, const emit_names *n,
                             const plan *pl, FILE *c);
int emit_c_file(const fz_model *m, const emit_opts *o, FILE *c, FILE *h, unsigned maxseg,
                emit_fast_fn fast);

/* ---------------------------------------------------------------- compile.c */
int fclc_cmd_compile(int argc, char **argv);

#endif
