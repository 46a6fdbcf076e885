/* fclc.h: the one internal header of the fclc compiler, in sections by file.
 *
 * The front end is a pipeline, one file per stage, and a library
 * (build/libfclc.a, public header libfclc.h):
 *   load.c (reads the file, runs the stages in order) -> lexer.l ->
 *   parser.y -> ast.c (syntax tree) -> sema.c (names resolved, everything
 *   checked) -> a flat fz_model (runtime/fz_model.h) per FUNCTION_BLOCK.
 * The commands read only the model: `fclc check` (main.c), info.c, eval.c,
 * compile.c and its back ends (emit.h); coverage.c the coverage analysis.  Everything the front end allocates
 * comes from one arena (arena.c) that is freed once, by fclc_release().
 * fileio.c (fileio.h) holds the whole-file reader and the output files.
 *
 * A command parses its options (fclc_opt_block handles --block), calls
 * fclc_diag_reset() (or fclc_configure) and fclc_load(), prints from the model,
 * and calls fclc_release() at the end.  main.c dispatches to it through a
 * table.  What libfclc.h and this header do not list is static.
 */
#ifndef FCLC_H
#define FCLC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "fz_model.h"
#include "libfclc.h"
#include "fileio.h"

#if defined(__GNUC__)
#define FCLC_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define FCLC_PRINTF(f, a)
#endif

/* ---------------------------------------------------------------- arena.c */
typedef struct Arena Arena;
Arena *fclc_arena_new(void);
void *fclc_arena_alloc(Arena *a, size_t n); /* zeroed, aligned for any type; exits when out of memory */
char *fclc_arena_strndup(Arena *a, const char *s, size_t n);
void fclc_arena_free(Arena *a);
/* Grows *v (elements of size sz, capacity *cap) to hold at least one more. */
void fclc_arena_grow(Arena *a, void **v, size_t *cap, size_t sz);

/* A growable array in an arena: VEC(T) v = {0}; VEC_PUSH(a, &v, x); */
#define VEC(T) struct { T *v; size_t n, cap; }
#define VEC_PUSH(a, vec, x)                                                   \
  do {                                                                        \
    if ((vec)->n == (vec)->cap)                                               \
      fclc_arena_grow((a), (void **)&(vec)->v, &(vec)->cap, sizeof *(vec)->v);     \
    (vec)->v[(vec)->n++] = (x);                                               \
  } while (0)

/* ---------------------------------------------------------------- load.c */
/* libfclc.h: fclc_configure, fclc_load, fclc_load_all, fclc_release,
 * fclc_errors, fclc_warnings, fclc_check_buffer, fclc_version; and: */
/* The whole of path ("-" = stdin) as a NUL-terminated arena string (*len
 * not counting the NUL); NULL after reporting the error. */
char *fclc_load_text(Arena *a, const char *path, size_t *len);
/* Parses and checks text (len bytes, kept by diag until the next
 * fclc_diag_set_source) as file `name` into models allocated from a; returns
 * their number or -1, as fclc_load_all.  The fuzz targets' entry, for
 * models that must outlive the loader's arena. */
int fclc_load_buffer(Arena *a, const char *name, const char *text, size_t len,
                     const fz_model *const **models);

/* ---------------------------------------------------------------- diag.c */
/* A source span, 1-based, last_column inclusive (bison's YYLTYPE fields). */
typedef struct {
  int first_line, first_column, last_line, last_column;
} Loc;

#define DIAG_MAX_ERRORS 20

/* The file the following diagnostics are about (text is kept, not copied). */
void fclc_diag_set_source(const char *file, const char *text, size_t len);
void fclc_diag_error(Loc loc, const char *fmt, ...) FCLC_PRINTF(2, 3);
void fclc_diag_warning(Loc loc, const char *fmt, ...) FCLC_PRINTF(2, 3);
/* A note that belongs to the error or warning just before it. */
void fclc_diag_note(Loc loc, const char *fmt, ...) FCLC_PRINTF(2, 3);
/* A note on its own (a default taken, a block ignored). */
void fclc_diag_remark(Loc loc, const char *fmt, ...) FCLC_PRINTF(2, 3);
/* `fclc: error: ...` for errors with no place in a file. */
void fclc_diag_fatal(const char *fmt, ...) FCLC_PRINTF(1, 2);
int fclc_diag_errors(void);
int fclc_diag_warnings(void);
bool fclc_diag_capped(void);     /* the error cap was reached: stop early */
/* Counts to zero, and what to print from now on. */
enum { DIAG_ALL, DIAG_ERRORS_ONLY, DIAG_NOTHING };
void fclc_diag_reset(int show);
/* The end of a file's diagnostics: says how many warnings of each kind
 * were not shown (past the cap per kind), then flushes.  fclc_diag_set_source
 * and fclc_diag_reset call it; so does exit. */
void fclc_diag_end(void);
/* Writes out what is buffered (stderr is written in blocks). */
void fclc_diag_flush(void);

/* ---------------------------------------------------------------- ast.c */
/* A singly linked list of pointers, with its length and tail. */
typedef struct ListNode {
  void *item;
  struct ListNode *next;
} ListNode;
typedef struct {
  ListNode *head, *tail;
  int n;
} List;

/* A number or an identifier (a parameter that names a variable, nan, NC). */
typedef struct {
  Loc loc;
  const char *id; /* NULL for a number */
  double v;
} Atom;

typedef struct {
  const char *s; /* NULL when absent */
  Loc loc;
} Name;

/* FUNCTION term expressions (jFuzzyLogic and fuzzylite Sugeno terms). */
typedef struct FExpr {
  char op;   /* 'n' number, 'i' identifier, 'c' call id(l), 'u' unary minus,
                or one of + - * / ^ % */
  Loc loc;
  double v;
  const char *id;
  struct FExpr *l, *r;
} FExpr;

typedef enum { TV_SHAPE, TV_SHAPE_POINTS, TV_POINTS, TV_NUMBER, TV_FUNCTION } TermKind;

typedef struct {
  Name name;
  TermKind kind;
  Loc loc;       /* the value after := */
  Name shape;    /* TV_SHAPE, TV_SHAPE_POINTS */
  List params;   /* Atom *: parameters, or x0 y0 x1 y1 ... for points */
  FExpr *fn;     /* TV_FUNCTION */
} TermDef;

/* Rule premises and conclusions. */
typedef enum { C_IS, C_NOT, C_AND, C_OR } CondKind;
typedef struct Cond {
  CondKind kind;
  Loc loc;        /* the whole condition */
  Loc op_loc;     /* the AND / OR / NOT keyword */
  bool paren;     /* written in parentheses */
  struct Cond *l, *r;
  Name var;       /* C_IS */
  List words;     /* C_IS: Name *, hedges then the term ("not" included) */
} Cond;

typedef struct {
  Loc loc;        /* RULE keyword */
  Atom name;      /* the number or name after RULE */
  Cond *premise;
  List concls;    /* Cond * of kind C_IS */
  bool has_weight;
  Atom weight;
} Rule;

typedef enum {
  IT_VAR,     /* name : type [RANGE] ; */
  IT_RANGE,   /* RANGE := (lo .. hi) */
  IT_TERM,
  IT_METHOD, IT_DEFAULT, IT_ACCU, IT_AND, IT_OR, IT_ACT,
  IT_RULE
} ItemKind;

typedef struct {
  ItemKind kind;
  Loc loc;         /* the keyword (or the variable name for IT_VAR) */
  Name value;      /* IT_VAR: type; METHOD/ACCU/AND/OR/ACT: the word */
  Name var;        /* IT_VAR: the name */
  bool has_range;  /* IT_VAR with RANGE, IT_RANGE */
  Atom lo, hi;
  Loc range_loc;
  const char *doc; /* IT_VAR: the comment after the declaration, or NULL */
  Atom def;        /* IT_DEFAULT: number or identifier (nan, NC) */
  Name def_nc;     /* IT_DEFAULT: the word after '|', if any */
  TermDef *term;
  Rule *rule;
} Item;

typedef enum { BK_VAR_INPUT, BK_VAR_OUTPUT, BK_VAR, BK_FUZZIFY, BK_DEFUZZIFY,
               BK_RULEBLOCK, BK_OPTION } BlockKind;

typedef struct {
  BlockKind kind;
  Loc loc;    /* the opening keyword */
  Name name;  /* FUZZIFY/DEFUZZIFY variable, RULEBLOCK name (may be absent) */
  List items; /* Item * */
} Block;

typedef struct {
  Loc loc;
  Name name;
  List blocks; /* Block * */
} FBlock;

/* Parser state, shared by the scanner (its yyextra) and the grammar. */
typedef struct {
  Arena *arena;
  List fblocks;      /* FBlock * */
  int syntax_errors; /* lexical and syntax errors */
  int line, col;     /* scanner position */
  bool after_cr;     /* the last byte scanned was a '\r' */
  Loc comment;       /* start of the open comment or OPTION block */
  /* Blocks the scanner has seen opened and not yet closed, so that a
   * missing END_xxx is reported as such and supplied (lexer.l). */
  int open_tok;      /* VAR_INPUT, FUZZIFY, ...: 0 when none */
  Loc open_loc;
  bool fb_open;
  Loc fb_loc;
  bool held;         /* a token put back after a supplied END_xxx */
  int held_tok;
  Loc held_loc;
  bool eof_error;    /* the file ended inside a comment or OPTION block */
  char last_text[48];/* text of the last identifier or number, for messages */
  List comments;     /* Loc * of every comment, in order (fclc_ast_docs) */
} Parser;

void fclc_list_push(Parser *p, List *l, void *item);
Atom *fclc_ast_number(Parser *p, Loc loc, double v, bool negate);
Atom *fclc_ast_ident(Parser *p, Loc loc, const char *id);
Name *fclc_ast_name(Parser *p, Loc loc, const char *s);
FBlock *fclc_ast_fblock(Parser *p, Loc loc, const char *name, Loc name_loc, List blocks);
Block *fclc_ast_block(Parser *p, BlockKind kind, Loc loc, const char *name, Loc name_loc, List items);
void fclc_ast_var_items(Parser *p, List *out, List names, const char *type, Loc type_loc,
                   Item *range);
Item *fclc_ast_range(Parser *p, Loc loc, Atom *lo, Atom *hi);
Item *fclc_ast_setting(Parser *p, ItemKind kind, Loc loc, const char *word, Loc word_loc);
Item *fclc_ast_default(Parser *p, Loc loc, Atom *value, const char *nc, Loc nc_loc);
Item *fclc_ast_term(Parser *p, Loc loc, const char *name, Loc name_loc, TermDef *value);
TermDef *fclc_ast_tv(Parser *p, TermKind kind, Loc loc, const char *shape, Loc shape_loc,
                List params, FExpr *fn);
FExpr *fclc_ast_fexpr(Parser *p, char op, Loc loc, FExpr *l, FExpr *r, double v, const char *id);
Item *fclc_ast_rule(Parser *p, Loc loc, Atom *name, Cond *premise, List concls, Atom *weight);
Cond *fclc_ast_is(Parser *p, Loc loc, const char *var, Loc var_loc, List words);
Cond *fclc_ast_cond(Parser *p, CondKind kind, Loc loc, Loc op_loc, Cond *l, Cond *r);
Cond *fclc_ast_paren(Cond *c, Loc loc);
/* A comment from start (its opening) to end (its closing, or start). */
void fclc_ast_comment(Parser *p, Loc start, Loc end);
/* Gives each variable declaration the comment that follows it on its line. */
void fclc_ast_docs(Parser *p, const char *text, size_t len);

/* ---------------------------------------------------------------- parser.y, lexer.l */
/* Parses text into p->fblocks; returns the number of syntax errors. */
int fclc_parse(Parser *p, const char *text, size_t len);

/* ---------------------------------------------------------------- sema.c */
/* Checks every FUNCTION_BLOCK of a parsed file and builds its model; returns
 * the number of models, or -1 when there was any error. */
int fclc_sema_file(Parser *p, fz_model ***models);
/* The dialect the next loads read FCL in (fz_dialect; FZ_DIALECT_IEC until
 * set): which peer's reading applies where they differ (sema.c's header). */
void fclc_set_dialect(unsigned d);
unsigned fclc_dialect(void);
const char *fclc_dialect_name(unsigned d);
/* "--dialect NAME" / "--dialect=NAME" at argv[*i]: sets the dialect; returns
 * 1 when it consumed the option, 0 when not, -1 after an error. */
int fclc_opt_dialect(int argc, char **argv, int *i);
/* A FUNCTION term's expression as FCL text (fuzzylite's spelling of the
 * logarithms when fuzzylite); false when it does not fit in size. */
bool fclc_function_text(const fz_model *m, const fz_term *t, char *buf, size_t size, bool fuzzylite);
/* Names of the enumerations, for printers. */
const char *fclc_shape_name(unsigned shape);
const char *fclc_tnorm_name(unsigned op);
const char *fclc_snorm_name(unsigned op);
const char *fclc_method_name(unsigned m);
const char *fclc_hedge_name(unsigned h);

/* ---------------------------------------------------------------- coverage.c */
/* Coverage of one rule block: the regions of its inputs' space where no
 * rule of the block fires. */
typedef struct {
  bool exact;          /* cells between term breakpoints, else a sampled grid */
  uint64_t cells;      /* cells (or samples) examined */
  uint64_t dead;       /* of which no rule fires */
  double dead_volume;  /* fraction of the input box (exact) or of samples */
  unsigned ninputs;    /* inputs the block's rules test */
  uint16_t inputs[16]; /* their var indices (at most 16) */
  double lo[8][16], hi[8][16]; /* up to 8 example dead boxes */
  unsigned nboxes;
  const char *why;     /* why sampled (NULL when exact) */
} Coverage;
/* Returns 0, or -1 when the block has no rules or too many inputs. */
int fclc_coverage_block(const fz_model *m, unsigned block, Coverage *c);
/* The same, calling dead(ctx, lo, hi) for every cell (or sample) where no
 * rule fires, lo and hi indexed like c->inputs. */
int fclc_coverage_walk(const fz_model *m, unsigned block, Coverage *c,
                  void (*dead)(void *ctx, const double *lo, const double *hi), void *ctx);

/* ---------------------------------------------------------------- cover.c */
/* Few boxes that cover the set of cells in[] of a d-dimensional grid (n[k]
 * cells along axis k, the last axis fastest), each box inside the set; when
 * sep[k] (sep may be NULL) the last cell of axis k joins no other.  Returns
 * how many; box j spans cells lo[j*d+k] .. hi[j*d+k] on axis k.  d <= 16. */
unsigned fclc_cover_cells(Arena *a, unsigned d, const unsigned *n, const bool *sep, const uint8_t *in, uint16_t **lo,
                     uint16_t **hi);

/* ---------------------------------------------------------------- fld.c */
/* An FLD data file (header of column names, rows of numbers), read whole
 * and checked; diagnostics go through diag.c with the file as source. */
typedef struct {
  const char *path;      /* as named in messages ("<stdin>" for "-")     */
  const char *text;      /* the file, NUL-terminated                      */
  size_t len;
  int ncols, header_line;
  const char **cols;     /* column names                                  */
  Loc *col_loc;          /* where each name is in the header              */
  size_t nrows;
  double *v;             /* nrows * ncols values, row-major               */
  int *row_line;         /* source line of each row                       */
} Fld;
/* Reads path ("-" = stdin); returns false after reporting any error. */
bool fclc_fld_read(Arena *a, const char *path, Fld *fld);
/* A value as FLD writes it into buf[32]: %.9g, and nan / inf / -inf. */
void fclc_fld_format_number(char *buf, double v);

/* ---------------------------------------------------------------- grid.c (the model tools' shared parts) */
/* Breakpoints of variable var's terms strictly inside (lo, hi), appended to
 * *v (point lists' x, smooth shapes' landmarks); grid_sort_unique sorts and
 * drops repeats. */
typedef VEC(double) DVec;
void grid_breaks(Arena *a, const fz_model *m, unsigned var, double lo, double hi, DVec *v);
void grid_sort_unique(double *v, size_t *n);
/* The variable named name (of kind fz_var_kind, or any kind when kind < 0), or -1. */
int grid_find_var(const fz_model *m, const char *name, int kind);
/* b has the inputs of a, by name: b_of_a[k] is the position in b's in[] of
 * a's input k; else false with *why saying how they differ. */
bool grid_same_inputs(const fz_model *a, const fz_model *b, unsigned *b_of_a, const char **why);
/* One output file of a command, in fileio.c's output set (so it lands
 * whole or not at all, special files in place): outfile_open adds path
 * ("-" is stdout), outfile_close(keep) commits it, or (keep false, or any
 * error) discards it; both report errors. */
typedef struct {
  fclc_outputs set;
  FILE *f;
} OutFile;
bool outfile_open(OutFile *o, const char *path);
bool outfile_close(OutFile *o, bool keep);
/* "--name VALUE" or "--name=VALUE" at argv[*i]: the value, or NULL when
 * argv[*i] is another option; *missing is set (and reported) when the value is absent. */
const char *grid_opt(int argc, char **argv, int *i, const char *name, bool *missing);

/* ---------------------------------------------------------------- the commands */
/* `fclc NAME ARGS...` runs NAME's function from main.c's COMMANDS table with
 * argv[0] the command's name; each answers --help and returns the exit
 * status. */
int fclc_cmd_check(int argc, char **argv); /* main.c */
int fclc_cmd_info(int argc, char **argv);  /* info.c */
int fclc_cmd_eval(int argc, char **argv);  /* eval.c */
int fclc_cmd_compile(int argc, char **argv); /* compile.c */
int cmd_plot(int argc, char **argv);     /* plot.c */
int cmd_diff(int argc, char **argv);     /* diff.c */
int cmd_simplify(int argc, char **argv); /* simplify.c */
/* Shared option parsing (info.c): "--block NAME" / "--block=NAME" at argv[*i];
 * returns 1 when it consumed an option, 0 when not, -1 on error. */
int fclc_opt_block(int argc, char **argv, int *i, const char **block);
/* The options every command reading a model takes: --block and --dialect
 * (fclc_opt_dialect); returns as fclc_opt_block. */
int fclc_opt_model(int argc, char **argv, int *i, const char **block);

#endif
