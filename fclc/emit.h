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

/* X(enum, --real name, symbol tag, runtime file of the table engine) */
#define EMIT_REALS(X)                                 \
  X(DOUBLE, "double", "d", "fz_table_d.c")            \
  X(FLOAT, "float", "f", "fz_table_f.c")              \
  X(Q16, "q16", "q16", "fz_table_q16.c")

typedef enum {
#define X(e, name, tag, file) EMIT_REAL_##e,
  EMIT_REALS(X)
#undef X
  EMIT_REAL_COUNT
} emit_real;

/* What a C back end wrote, for compile.c's summary on stderr. */
typedef struct {
  int fast;                /* the fast path (else the general path)          */
  char why[300];           /* why not, naming the term or operator           */
} emit_result;

typedef struct {
  emit_kind kind;
  emit_real real;          /* --real                                         */
  fz_options centroid;     /* --centroid exact | sampled:N[:rule]            */
  const char *prefix;      /* the C stem of every symbol: PREFIX_TAG, e.g.   */
                           /* flmrb_d (already a checked C identifier)       */
  const char *source;      /* the model file's base name, for the banner     */
                           /* (sanitised before it is printed)               */
  const char *header_name; /* basename of OUT.h, for the #include            */
  /* FCL dialects only (fclc simplify): a comment printed instead of the
   * usual first line, and per rule (indexed like fz_model.rules) a note
   * printed as a comment above it, or NULL; both free of comment ends. */
  const char *banner;
  const char *const *rule_notes;
  int require_fast;        /* --require-fast: the general path is an error   */
  emit_result *result;     /* filled by the C back ends                      */
} emit_opts;

#define EMIT_FLOAT(o) ((o)->real == EMIT_REAL_FLOAT)
#define EMIT_Q16(o) ((o)->real == EMIT_REAL_Q16)
extern const char *const emit_real_names[];  /* "double", "float", "q16"       */
extern const char *const emit_real_tags[];   /* "d", "f", "q16"                */
extern const char *const emit_real_files[];  /* "fz_table_d.c", ...            */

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
/* An FCL comment as text inside a C comment: printable ASCII and UTF-8
 * survive, except that nothing can close or open a comment, splice a line
 * or form a trigraph; runs of white space become one space. */
void emit_doc_text(char *buf, size_t size, const char *s);
/* A valid C identifier that is not a keyword or a reserved spelling. */
int emit_is_c_ident(const char *s);

/* q16 conversions (fz_table.h's formats), rounding to nearest */
int64_t emit_q_scale(double v, int bits);  /* round(v * 2^bits)          */
#define EMIT_Q_ONE 29                        /* degrees and positions: Q29 */
/* What a real number in generated code is, for --real q16: a breakpoint or
 * an input slope (Q32.32 and Q29 per Q32 unit, int64_t), a degree, line
 * value or weight (Q29, int32_t), or a position on an output (Q29 of its
 * normalised coordinate).  For double and float it is just the number. */
typedef enum { V_BRK, V_SLOPE, V_DEG, V_POS } emit_vkind;
const char *emit_vtype(const emit_opts *o, emit_vkind k);
/* the literal of v as kind k; out is the output of a V_POS */
void emit_vlit(char *b, size_t size, const emit_opts *o, emit_vkind k, double v,
               const fz_var *out);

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
  char why[300];           /* else: the first reason it does not              */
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

/* The partition closed form.  An output whose terms are edges of a
 * partition has, on every segment, one term rising 0 -> 1, falling 1 -> 0 or
 * flat at 1, or one falling while the next rises (triangles and trapezoids
 * that overlap pairwise, like FLmRB's).  Then the area under the aggregate
 * max_t g_t is the sum of the clipped terms' areas less, on each shared
 * segment, the area under the smaller of the two (max(a, b) = a + b -
 * min(a, b)).  A clipped term's area and moment are polynomials in its
 * height whose coefficients are fixed by its shape (summed over its
 * segments), and the shared part has a closed form too, so the centroid
 * needs no test of which terms fired: a term that did not has height 0 and
 * adds 0. */
enum { PLAN_UP, PLAN_DOWN, PLAN_FLAT, PLAN_GEN };
int plan_pat(const plan_seg *s);                 /* the line's shape       */
int plan_is_partition(const plan_out *po);
/* segment j holds two terms: the one falling (dn) and the one rising (up) */
int plan_shared_pair(const plan_out *po, unsigned j, unsigned *dn, unsigned *up);
/* per term (c[nterms + 1], the last 0): A(h) = h (c0 + c1 h), M(h) = h (c2 +
 * h (c3 + c4 h)) (ACT PROD: c1 = c3 = c4 = 0); positions as given, or in
 * the output's normalised coordinate u = (y - min) / (max - min) */
void plan_part_coef(const fz_model *m, const plan *pl, unsigned o, int normalised, double (*c)[5]);
/* The terms numbered by their place along the output, when every shared
 * segment then pairs a term t falling with t + 1 rising: the centroid can
 * run over the touched terms lo..hi only.  NULL otherwise. */
typedef struct {
  unsigned *pos;           /* the number of each term by place (pos[nterms] = nterms) */
  double (*coef)[5];       /* by place, as plan_part_coef; entry nterms 0     */
  double (*shared)[3];     /* by place t, the segment of t and t + 1: MIN:
                            * width, width * middle; PROD: width / 2, start,
                            * width / 3; 0 when none                          */
} plan_part;
plan_part *plan_part_build(const fz_model *m, const plan *pl, unsigned o, int normalised);

/* Bins for finding an input's cell: the range cut into nbin equal bins,
 * each narrower than every gap between breakpoints; first[j] is the last
 * breakpoint at or below bin j's start (less a hundredth of a bin, for the
 * rounding of the bin's computation in floating point), and one comparison
 * then finds the breakpoint.  For q16 the bin width is a power of two in
 * Q32.32, so the bin is a shift and exact.  nbin 0: no bins (few
 * breakpoints, or more than 256 bins needed). */
typedef struct {
  unsigned nbin;
  double scale;            /* floating point: nbin / (max - min)            */
  unsigned shift;          /* q16: bin width 2^shift in Q32.32              */
  unsigned *first;         /* nbin + 1 entries                              */
} plan_bins;
void plan_input_bins(const plan_in *pi, int q16, plan_bins *b);
/* What --real q16 needs of a model on the fast path besides: the exact
 * centroid, inputs and outputs that Q16.16 holds, number DEFAULTs.  Returns
 * 1, or 0 with the reason in p->why (p->fast left as it was). */
int plan_q16(const fz_model *m, const fz_options *centroid, plan *p);
/* The span shift of a q16 output (fz_table.h): span * 2^s in [2^31, 2^32). */
int plan_q16_span(double span, uint32_t *fixed);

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
 * path with a warning, then the header; fills o->result. */
typedef void (*emit_fast_fn)(const fz_model *m, const emit_opts *o, const emit_names *n,
                             const plan *pl, FILE *c);
/* What a back end needs beyond the plan (the unrolled q16 code: outputs it
 * has a closed form for): 1, or 0 with the reason in pl->why. */
typedef int (*emit_check_fn)(const fz_model *m, const emit_opts *o, plan *pl);
int emit_c_file(const fz_model *m, const emit_opts *o, FILE *c, FILE *h, unsigned maxseg,
                emit_fast_fn fast, emit_check_fn check);

/* ---------------------------------------------------------------- compile.c */
int fclc_cmd_compile(int argc, char **argv);

#endif
