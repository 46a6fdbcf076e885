/* sema.c: names resolved, everything checked, one flat model per FUNCTION_BLOCK.
 *
 * For each FUNCTION_BLOCK this pass
 *   1. declares the variables (VAR_INPUT, VAR_OUTPUT, VAR) and orders them
 *      inputs, outputs, locals, so that an input's index in the model is its
 *      position in the evaluator's in[] array;
 *   2. reads every FUZZIFY and DEFUZZIFY: terms in the canonical parameter
 *      order of fz_model.h (jFuzzyLogic spellings reordered, piecewise-linear
 *      shapes turned into points), RANGE, METHOD, DEFAULT, ACCU;
 *   3. reads every RULEBLOCK: operators (a missing AND or OR is the De
 *      Morgan partner of the other), and each rule's premise as postfix code;
 *   4. checks what a compiler can: undefined and duplicate names, x not
 *      ascending, membership outside [0, 1], wrong parameter counts, ranges,
 *      defaults, premises that test non-inputs; and warns about unused terms,
 *      duplicate and conflicting rules, ACCU given twice, input regions no
 *      rule covers, and premises jFuzzyLogic would group differently;
 *   5. copies it all into one fz_model in the arena.
 * Every error is reported (up to the cap); with any error no model is kept.
 *
 * The dialect (fclc --dialect, fclc_set_dialect) says whose reading of FCL
 * the model gets where the peers differ; every difference is decided here
 * and lands in the model's data (README, "The dialect switch"):
 *   jfuzzylogic  a RULEBLOCK without ACCU accumulates by SUM; premises group
 *                left to right; the last of AND / OR sets both; a missing
 *                DEFAULT keeps the last value; a RANGE in a VAR declaration
 *                is ignored; inputs are not clamped; sampling steps x += dx
 *   fuzzylite    premises may test outputs (chained rules); rules fire from
 *                degree 1e-6; a repeated term name means the first term;
 *                an empty RANGE of a weighted-average output is ignored;
 *                inputs are not clamped; `log` is the natural logarithm
 *   iec          IEC 61131-7 (the default), with notes where a peer differs
 * In every dialect a point list's vertical step takes its first listed value
 * (both peers do; the standard is silent), ACCU SUM is the unbounded sum and
 * METHOD COGF accumulates each value's activations with ACCU first.
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"

/* ---------------------------------------------------------------- names */

/* Operator spellings: the FCL keywords of fz_model.h, then the aliases of
 * jFuzzyLogic (whose AND/OR pairs are kept: its HAMACHER goes with EINSTEIN,
 * i.e. HPROD with ESUM, not with HSUM) and fuzzylite.
 * X(spelling, operator, De Morgan partner) */
#define AND_NAMES(X)                                                       \
  X("MIN", MIN, MAX) X("PROD", PROD, ASUM) X("BDIF", BDIF, BSUM)           \
  X("EPROD", EPROD, ESUM) X("HPROD", HPROD, HSUM) X("DPROD", DPROD, DSUM)  \
  X("NMIN", NMIN, NMAX)                                                    \
  X("BDIFF", BDIF, BSUM) /* jFuzzyLogic writes this, reads BDIF */         \
  X("DMIN", DPROD, DSUM) X("NIPMIN", NMIN, NMAX) X("HAMACHER", HPROD, ESUM)

#define OR_NAMES(X)                                                        \
  X("MAX", MAX, MIN) X("ASUM", ASUM, PROD) X("BSUM", BSUM, BDIF)           \
  X("ESUM", ESUM, EPROD) X("HSUM", HSUM, HPROD) X("DSUM", DSUM, DPROD)     \
  X("NMAX", NMAX, NMIN) X("NSUM", NSUM, MIN)                               \
  X("PROBOR", ASUM, PROD) X("DMAX", DSUM, DPROD) X("NIPMAX", NMAX, NMIN)   \
  X("EINSTEIN", ESUM, HPROD)

typedef struct {
  const char *name;
  int op, dual;
} OpName;

static const OpName and_names[] = {
#define X(s, op, d) {s, FZ_TNORM_##op, FZ_SNORM_##d},
    AND_NAMES(X)
#undef X
};
static const OpName or_names[] = {
#define X(s, op, d) {s, FZ_SNORM_##op, FZ_TNORM_##d},
    OR_NAMES(X)
#undef X
};

static const char *const shape_names[] = {
#define X(e, name, n) name,
    FZ_SHAPES(X)
#undef X
};
static const char *const tnorm_names[] = {
#define X(e, kw) kw,
    FZ_TNORMS(X)
#undef X
};
static const char *const snorm_names[] = {
#define X(e, kw) kw,
    FZ_SNORMS(X)
#undef X
};
static const char *const method_names[] = {
#define X(e, kw) kw,
    FZ_METHODS(X)
#undef X
};
static const char *const hedge_names[] = {
#define X(e, kw) kw,
    FZ_HEDGES(X)
#undef X
};

const char *fclc_shape_name(unsigned s) { return s < FZ_SHAPE_COUNT ? shape_names[s] : "?"; }
const char *fclc_tnorm_name(unsigned o) { return o < FZ_TNORM_COUNT ? tnorm_names[o] : "?"; }
const char *fclc_snorm_name(unsigned o) { return o < FZ_SNORM_COUNT ? snorm_names[o] : "?"; }
const char *fclc_method_name(unsigned m) { return m < FZ_METHOD_COUNT ? method_names[m] : "?"; }
const char *fclc_hedge_name(unsigned h) { return h < FZ_HEDGE_COUNT ? hedge_names[h] : "?"; }

static bool ieq(const char *a, const char *b) {
  for (; *a && *b; a++, b++)
    if (tolower((unsigned char)*a) != tolower((unsigned char)*b)) return false;
  return *a == *b;
}

static const OpName *find_op(const OpName *t, size_t n, const char *s) {
  for (size_t i = 0; i < n; i++)
    if (ieq(t[i].name, s)) return &t[i];
  return NULL;
}

/* An ACCU operator: an S-norm of OR_NAMES, or SUM (the unbounded sum,
 * which is no OR), else -1. */
static int accu_op(const char *s) {
  const OpName *o = find_op(or_names, sizeof or_names / sizeof *or_names, s);
  if (o) return o->op;
  /* fuzzylite's name for it */
  return ieq(s, "SUM") || ieq(s, "UnboundedSum") ? FZ_SNORM_SUM : -1;
}

static int find_hedge(const char *s) {
  for (int h = 0; h < FZ_HEDGE_COUNT; h++)
    if (ieq(hedge_names[h], s)) return h;
  return -1;
}

/* Edit distance, for "did you mean" notes (names are short). */
static size_t distance(const char *a, const char *b) {
  size_t la = strlen(a), lb = strlen(b);
  if (la > 40 || lb > 40) return 99;
  size_t row[41];
  for (size_t j = 0; j <= lb; j++) row[j] = j;
  for (size_t i = 1; i <= la; i++) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= lb; j++) {
      size_t up = row[j];
      size_t cost = tolower((unsigned char)a[i - 1]) == tolower((unsigned char)b[j - 1]) ? 0 : 1;
      size_t best = diag + cost;
      if (row[j] + 1 < best) best = row[j] + 1;
      if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
      row[j] = best;
      diag = up;
    }
  }
  return row[lb];
}

/* Tracks the closest candidate name to a misspelt one. */
typedef struct {
  const char *want, *best;
  size_t d;
} Guess;

static void guess(Guess *g, const char *cand) {
  size_t d = distance(g->want, cand);
  size_t limit = strlen(g->want) / 3 + 1;
  if (d <= limit && (!g->best || d < g->d)) {
    g->best = cand;
    g->d = d;
  }
}

/* A FUNCTION term's expression as infix text, every operation in
 * parentheses; `ln` and `log10` (fclc reads both in every dialect), or
 * `log` and `log10` for fuzzylite.  Returns false when it does not fit. */
bool fclc_function_text(const fz_model *m, const fz_term *t, char *buf, size_t size, bool fuzzylite) {
  static const char *const names[] = {
#define X(e, name, n) name,
      FZ_FOPS(X)
#undef X
  };
  static const int arity[] = {
#define X(e, name, n) n,
      FZ_FOPS(X)
#undef X
  };
  char st[FZ_FUNCTION_STACK][256];
  unsigned sp = 0;
  for (unsigned k = 0; k + 1 < t->nparams; k += 2) {
    uint32_t i = t->first_param + k;
    int op = (int)m->params[i];
    char tmp[256];
    if (op < 0 || op >= FZ_FOP_COUNT) return false;
    if (arity[op] == 0) {
      if (sp >= FZ_FUNCTION_STACK) return false;
      if (op == FZ_FOP_VAR && m->param_var && m->param_var[i + 1] >= 0)
        snprintf(st[sp], sizeof st[sp], "%s", m->vars[m->param_var[i + 1]].name);
      else if (op == FZ_FOP_X)
        snprintf(st[sp], sizeof st[sp], "x");
      else {
        snprintf(st[sp], sizeof st[sp], "%.17g", m->params[i + 1]);
        double v = m->params[i + 1], av = fabs(v);
        for (int p = 1; p < 17; p++) { /* the shortest text that reads back, 10 not 1e+01 */
          snprintf(tmp, sizeof tmp, "%.*g", p, v);
          if (strtod(tmp, NULL) == v && !(av >= 1e-4 && av < 1e15 && strchr(tmp, 'e'))) {
            snprintf(st[sp], sizeof st[sp], "%s", tmp);
            break;
          }
        }
        if (m->params[i + 1] < 0) { snprintf(tmp, sizeof tmp, "(%s)", st[sp]); memcpy(st[sp], tmp, sizeof tmp); }
      }
      sp++;
      continue;
    }
    if (sp < (unsigned)arity[op]) return false;
    const char *name = names[op];
    if (fuzzylite && op == FZ_FOP_LN) name = "log";
    int n;
    if (op == FZ_FOP_NEG) n = snprintf(tmp, sizeof tmp, "(-%s)", st[sp - 1]);
    else if (arity[op] == 1) n = snprintf(tmp, sizeof tmp, "%s(%s)", name, st[sp - 1]);
    else if (op >= FZ_FOP_ADD && op <= FZ_FOP_MOD) n = snprintf(tmp, sizeof tmp, "(%s %s %s)", st[sp - 2], name, st[sp - 1]);
    else return false; /* two-argument calls have no FCL spelling */
    if (n < 0 || (size_t)n >= sizeof tmp) return false;
    sp -= (unsigned)arity[op];
    memcpy(st[sp++], tmp, sizeof tmp);
  }
  if (sp != 1 || strlen(st[0]) >= size) return false;
  snprintf(buf, size, "%s", st[0]);
  return true;
}

/* ---------------------------------------------------------------- the dialect */

static unsigned dialect = FZ_DIALECT_IEC;
static const char *const dialect_names[] = {
#define X(e, name) name,
    FZ_DIALECTS(X)
#undef X
};

void fclc_set_dialect(unsigned d) { dialect = d < FZ_DIALECT_COUNT ? d : FZ_DIALECT_IEC; }
unsigned fclc_dialect(void) { return dialect; }
const char *fclc_dialect_name(unsigned d) { return d < FZ_DIALECT_COUNT ? dialect_names[d] : "?"; }

int fclc_opt_dialect(int argc, char **argv, int *i) {
  const char *a = argv[*i], *v;
  if (strncmp(a, "--dialect=", 10) == 0) v = a + 10;
  else if (strcmp(a, "--dialect") == 0) {
    if (*i + 1 >= argc) {
      fclc_diag_fatal("--dialect needs a value (iec, jfuzzylogic or fuzzylite)");
      return -1;
    }
    v = argv[++*i];
  } else
    return 0;
  for (unsigned d = 0; d < FZ_DIALECT_COUNT; d++)
    if (ieq(v, dialect_names[d])) {
      fclc_set_dialect(d);
      return 1;
    }
  fclc_diag_fatal("unknown dialect '%s' (iec, jfuzzylogic or fuzzylite)", v);
  return -1;
}

#define JFL (dialect == FZ_DIALECT_JFUZZYLOGIC)
#define FL (dialect == FZ_DIALECT_FUZZYLITE)

/* ---------------------------------------------------------------- the pass's own tables */

/* A parameter: a constant, or the value of input variable `var`. */
typedef struct {
  double v;
  int var; /* -1: constant */
  Loc loc;
} Param;

typedef struct {
  const char *name;
  Loc loc;
  int var;          /* owning variable (final index) */
  uint8_t shape, orig, jump;
  VEC(Param) params;
  bool used;
  bool ok;          /* built without error */
} STerm;

typedef struct {
  const char *name;
  Loc loc;
  int kind;         /* fz_var_kind */
  const Block *io;  /* its FUZZIFY or DEFUZZIFY */
  bool has_range;
  double lo, hi;
  Loc range_loc;
  VEC(int) terms;   /* indices into Sema.terms */
  /* outputs */
  const Item *method, *deflt, *accu;
  int method_v, accu_v, default_kind;
  double default_v;
  int accu_block;   /* rule block that set the ACCU, or -1 */
  const char *doc;  /* the comment after its declaration, or NULL */
} SVar;

typedef struct {
  const char *name;
  Loc loc;
  int and_op, or_op, act;
  const Item *accu;
  int accu_v;
  uint32_t first_rule, nrules;
} SBlock;

typedef struct {
  Loc loc;
  uint32_t first_code, ncode, first_concl, nconcl;
  double weight;
  uint32_t number;
  bool numbered;
  int block;
} SRule;

typedef struct {
  Arena *a;
  const FBlock *fb;
  VEC(SVar) vars;       /* declaration order while declaring, final after */
  VEC(STerm) terms;
  VEC(SBlock) blocks;
  VEC(SRule) rules;
  VEC(fz_code) code;
  VEC(fz_concl) concls;
  VEC(Loc) concl_locs;
  int ninputs;
  bool any_param_var;
  bool chained_noted;   /* the fuzzylite chaining note was given */
  bool hedge_carry_noted;
  int errors0;          /* fclc_diag_errors() when this block began */
  int32_t *term_ix;     /* terms by (variable, name): see find_term */
  size_t term_ix_cap;
} Sema;

static int find_var(Sema *s, const char *name) {
  for (size_t i = 0; i < s->vars.n; i++)
    if (strcmp(s->vars.v[i].name, name) == 0) return (int)i;
  return -1;
}

static void note_guess_var(Sema *s, const char *name) {
  Guess g = {name, NULL, 0};
  for (size_t i = 0; i < s->vars.n; i++) guess(&g, s->vars.v[i].name);
  if (g.best) {
    int v = find_var(s, g.best);
    fclc_diag_note(s->vars.v[v].loc, "did you mean '%s'?", g.best);
  }
}

/* Terms are found by (variable, name) in an open-addressing table of term
 * indices, so that a variable with 10^4 terms and rules naming them all
 * stays linear (a scan per lookup was quadratic). */
static size_t term_slot(const Sema *s, int var, const char *name) {
  uint64_t h = 1469598103934665603u ^ (uint64_t)(unsigned)var;
  for (const char *c = name; *c; c++) h = (h ^ (unsigned char)*c) * 1099511628211u;
  h ^= h >> 29;
  return (size_t)h & (s->term_ix_cap - 1);
}

static void term_ix_put(Sema *s, int ti) {
  const STerm *t = &s->terms.v[ti];
  size_t k = term_slot(s, t->var, t->name);
  while (s->term_ix[k] >= 0) k = (k + 1) & (s->term_ix_cap - 1);
  s->term_ix[k] = ti;
}

/* Adds the term just pushed (the last one) to the table. */
static void index_term(Sema *s) {
  if (2 * s->terms.n > s->term_ix_cap) { /* grow, and put the others in again */
    s->term_ix_cap = s->term_ix_cap ? 2 * s->term_ix_cap : 64;
    s->term_ix = fclc_arena_alloc(s->a, s->term_ix_cap * sizeof *s->term_ix);
    for (size_t i = 0; i < s->term_ix_cap; i++) s->term_ix[i] = -1;
    for (size_t i = 0; i + 1 < s->terms.n; i++) term_ix_put(s, (int)i);
  }
  term_ix_put(s, (int)s->terms.n - 1);
}

static int find_term(Sema *s, const SVar *v, const char *name) {
  if (!s->term_ix) return -1;
  int var = (int)(v - s->vars.v);
  for (size_t k = term_slot(s, var, name); s->term_ix[k] >= 0; k = (k + 1) & (s->term_ix_cap - 1)) {
    const STerm *t = &s->terms.v[s->term_ix[k]];
    if (t->var == var && strcmp(t->name, name) == 0) return s->term_ix[k];
  }
  return -1;
}

static const char *kind_name(int kind) {
  return kind == FZ_VAR_INPUT ? "input" : kind == FZ_VAR_OUTPUT ? "output" : "local variable";
}

/* ---------------------------------------------------------------- 1. variables */

static void declare_vars(Sema *s) {
  /* Declaration order first, then a stable sort by kind. */
  VEC(SVar) decl = {0};
  for (ListNode *bn = s->fb->blocks.head; bn; bn = bn->next) {
    const Block *b = bn->item;
    if (b->kind != BK_VAR_INPUT && b->kind != BK_VAR_OUTPUT && b->kind != BK_VAR) continue;
    int kind = b->kind == BK_VAR_INPUT ? FZ_VAR_INPUT : b->kind == BK_VAR_OUTPUT ? FZ_VAR_OUTPUT : FZ_VAR_LOCAL;
    SVar *last = NULL;
    for (ListNode *in = b->items.head; in; in = in->next) {
      const Item *it = in->item;
      if (it->kind == IT_RANGE) {
        /* jFuzzyLogic: `x : REAL; RANGE := (0 .. 10);` belongs to x */
        if (!last) {
          fclc_diag_error(it->loc, "RANGE before any variable declaration");
          continue;
        }
        if (last->has_range) {
          fclc_diag_error(it->loc, "second RANGE for variable '%s'", last->name);
          fclc_diag_note(last->range_loc, "the first RANGE is here");
          continue;
        }
        if (JFL) {
          fclc_diag_remark(it->loc, "RANGE in the declaration of '%s' is ignored: jFuzzyLogic reads only a RANGE "
                      "in FUZZIFY or DEFUZZIFY (--dialect jfuzzylogic)", last->name);
          continue;
        }
        last->has_range = true;
        last->lo = it->lo.v;
        last->hi = it->hi.v;
        last->range_loc = it->range_loc;
        continue;
      }
      bool dup = false;
      for (size_t i = 0; i < decl.n; i++)
        if (strcmp(decl.v[i].name, it->var.s) == 0) {
          fclc_diag_error(it->var.loc, "duplicate variable '%s'", it->var.s);
          fclc_diag_note(decl.v[i].loc, "'%s' was declared here", it->var.s);
          dup = true;
          break;
        }
      if (!ieq(it->value.s, "REAL"))
        fclc_diag_error(it->value.loc, "unsupported type '%s' for variable '%s' (only REAL)", it->value.s,
                   it->var.s);
      if (dup) {
        last = NULL;
        continue;
      }
      SVar v = {0};
      v.name = it->var.s;
      v.loc = it->var.loc;
      v.kind = kind;
      v.has_range = it->has_range && !JFL;
      if (it->has_range && JFL)
        fclc_diag_remark(it->range_loc, "RANGE in the declaration of '%s' is ignored: jFuzzyLogic reads only a RANGE "
                    "in FUZZIFY or DEFUZZIFY (--dialect jfuzzylogic)", it->var.s);
      v.lo = it->lo.v;
      v.hi = it->hi.v;
      v.range_loc = it->range_loc;
      v.doc = it->doc;
      v.accu_block = -1;
      VEC_PUSH(s->a, &decl, v);
      last = &decl.v[decl.n - 1];
    }
  }
  for (int kind = FZ_VAR_INPUT; kind <= FZ_VAR_LOCAL; kind++)
    for (size_t i = 0; i < decl.n; i++)
      if (decl.v[i].kind == kind) VEC_PUSH(s->a, &s->vars, decl.v[i]);
  for (size_t i = 0; i < s->vars.n; i++)
    if (s->vars.v[i].kind == FZ_VAR_INPUT) s->ninputs++;
}

/* ---------------------------------------------------------------- 2. terms */

/* The value of a parameter atom: a finite number, or an input variable. */
static bool param_of(Sema *s, const Atom *at, Param *out) {
  out->loc = at->loc;
  out->var = -1;
  out->v = at->v;
  if (!at->id) return true;
  if (ieq(at->id, "nan") || ieq(at->id, "inf")) {
    fclc_diag_error(at->loc, "parameter must be a finite number, not '%s'", at->id);
    return false;
  }
  int v = find_var(s, at->id);
  if (v < 0) {
    fclc_diag_error(at->loc, "undefined variable '%s' in a term parameter", at->id);
    note_guess_var(s, at->id);
    return false;
  }
  if (s->vars.v[v].kind != FZ_VAR_INPUT) {
    fclc_diag_error(at->loc, "a term parameter may name an input, not %s '%s'",
               kind_name(s->vars.v[v].kind), at->id);
    return false;
  }
  out->var = v;
  out->v = 0;
  s->any_param_var = true;
  return true;
}

/* How a dialect's spelling becomes a canonical shape (fz_model.h order). */
typedef enum { SP_PLAIN, SP_TRIANGLE, SP_TRAPEZOID, SP_RECTANGLE, SP_RAMP, SP_DISCRETE,
               SP_SINGLETONS, SP_LINEAR } ShapeHow;

typedef struct {
  const char *name;
  bool exact_case; /* fuzzylite's "Cosine" vs jFuzzyLogic's COSINE */
  ShapeHow how;
  int shape, orig;
  int nparams;     /* -1: any number; -2: x y pairs */
  int map[4];      /* canonical param i = written[map[i]] * scale[i] */
  double scale[4];
} ShapeSpelling;

#define ID4 {0, 1, 2, 3}
#define ONE4 {1, 1, 1, 1}
static const ShapeSpelling spellings[] = {
    /* fuzzylite 6 (its order is the canonical one) */
    {"Triangle", 0, SP_TRIANGLE, FZ_SHAPE_POINTS, FZ_ORIG_TRIANGLE, 3, ID4, ONE4},
    {"Trapezoid", 0, SP_TRAPEZOID, FZ_SHAPE_POINTS, FZ_ORIG_TRAPEZOID, 4, ID4, ONE4},
    {"Rectangle", 0, SP_RECTANGLE, FZ_SHAPE_POINTS, FZ_ORIG_RECTANGLE, 2, ID4, ONE4},
    {"Ramp", 0, SP_RAMP, FZ_SHAPE_POINTS, FZ_ORIG_RAMP, 2, ID4, ONE4},
    {"Discrete", 0, SP_DISCRETE, FZ_SHAPE_POINTS, FZ_ORIG_DISCRETE, -2, ID4, ONE4},
    {"Gaussian", 0, SP_PLAIN, FZ_SHAPE_GAUSSIAN, FZ_ORIG_NONE, 2, ID4, ONE4},
    {"GaussianProduct", 0, SP_PLAIN, FZ_SHAPE_GAUSSIANPRODUCT, FZ_ORIG_NONE, 4, ID4, ONE4},
    {"Bell", 0, SP_PLAIN, FZ_SHAPE_BELL, FZ_ORIG_NONE, 3, ID4, ONE4},
    {"Sigmoid", 0, SP_PLAIN, FZ_SHAPE_SIGMOID, FZ_ORIG_NONE, 2, ID4, ONE4},
    {"SigmoidDifference", 0, SP_PLAIN, FZ_SHAPE_SIGMOIDDIFFERENCE, FZ_ORIG_NONE, 4, ID4, ONE4},
    {"SigmoidProduct", 0, SP_PLAIN, FZ_SHAPE_SIGMOIDPRODUCT, FZ_ORIG_NONE, 4, ID4, ONE4},
    {"SShape", 0, SP_PLAIN, FZ_SHAPE_SSHAPE, FZ_ORIG_NONE, 2, ID4, ONE4},
    {"ZShape", 0, SP_PLAIN, FZ_SHAPE_ZSHAPE, FZ_ORIG_NONE, 2, ID4, ONE4},
    {"PiShape", 0, SP_PLAIN, FZ_SHAPE_PISHAPE, FZ_ORIG_NONE, 4, ID4, ONE4},
    {"Cosine", 1, SP_PLAIN, FZ_SHAPE_COSINE, FZ_ORIG_NONE, 2, ID4, ONE4},
    {"Concave", 0, SP_PLAIN, FZ_SHAPE_CONCAVE, FZ_ORIG_NONE, 2, ID4, ONE4},
    {"Spike", 0, SP_PLAIN, FZ_SHAPE_SPIKE, FZ_ORIG_NONE, 2, ID4, ONE4},
    {"Constant", 0, SP_PLAIN, FZ_SHAPE_CONSTANT, FZ_ORIG_NONE, 1, ID4, ONE4},
    {"Linear", 0, SP_LINEAR, FZ_SHAPE_LINEAR, FZ_ORIG_NONE, -1, ID4, ONE4},
    /* jFuzzyLogic (checked against its MembershipFunction*.java) */
    {"TRIAN", 0, SP_TRIANGLE, FZ_SHAPE_POINTS, FZ_ORIG_TRIANGLE, 3, ID4, ONE4},
    {"TRAPE", 0, SP_TRAPEZOID, FZ_SHAPE_POINTS, FZ_ORIG_TRAPEZOID, 4, ID4, ONE4},
    /* GAUSS mean stdev */
    {"GAUSS", 0, SP_PLAIN, FZ_SHAPE_GAUSSIAN, FZ_ORIG_NONE, 2, ID4, ONE4},
    /* GAUSS2 meanLeft stdevLeft meanRight stdevRight */
    {"GAUSS2", 0, SP_PLAIN, FZ_SHAPE_GAUSSIANPRODUCT, FZ_ORIG_NONE, 4, ID4, ONE4},
    /* GBELL a(width) b(slope) mean -> Bell center width slope */
    {"GBELL", 0, SP_PLAIN, FZ_SHAPE_BELL, FZ_ORIG_NONE, 3, {2, 0, 1, 0}, ONE4},
    /* SIGM gain center -> Sigmoid inflection slope */
    {"SIGM", 0, SP_PLAIN, FZ_SHAPE_SIGMOID, FZ_ORIG_NONE, 2, {1, 0, 0, 0}, ONE4},
    /* DSIGM gain1 center1 gain2 center2 = max(0, s1 - s2) -> left rise falling right */
    {"DSIGM", 0, SP_PLAIN, FZ_SHAPE_DSIGMOID, FZ_ORIG_NONE, 4, {1, 0, 2, 3}, ONE4},
    /* COSINE netMax offset: support offset +- netMax -> Cosine center width */
    {"COSINE", 0, SP_PLAIN, FZ_SHAPE_COSINE, FZ_ORIG_NONE, 2, {1, 0, 0, 0}, {1, 2, 1, 1}},
    {"SINGLETONS", 0, SP_SINGLETONS, FZ_SHAPE_SINGLETONS, FZ_ORIG_NONE, -2, ID4, ONE4},
};

static const ShapeSpelling *find_spelling(const char *s) {
  /* An exact-case match first, so "Cosine" is fuzzylite's and COSINE (or
   * cosine) is jFuzzyLogic's. */
  for (size_t i = 0; i < sizeof spellings / sizeof *spellings; i++)
    if (strcmp(spellings[i].name, s) == 0) return &spellings[i];
  for (size_t i = 0; i < sizeof spellings / sizeof *spellings; i++)
    if (!spellings[i].exact_case && ieq(spellings[i].name, s)) return &spellings[i];
  return NULL;
}

static void push_point(Sema *s, STerm *t, Param x, double y) {
  VEC_PUSH(s->a, &t->params, x);
  Param py = {y, -1, x.loc};
  VEC_PUSH(s->a, &t->params, py);
}

/* Constant parameters written in order a <= b <= ...; say which is not. */
static bool check_order(const Param *p, int n, const char *shape) {
  for (int i = 1; i < n; i++)
    if (p[i - 1].var < 0 && p[i].var < 0 && p[i].v < p[i - 1].v) {
      fclc_diag_error(p[i].loc, "%s parameters must not decrease: %g after %g", shape, p[i].v, p[i - 1].v);
      return false;
    }
  return true;
}

/* POINTS and SINGLETONS: x ascending, y within [0, 1]. */
static bool check_points(const STerm *t) {
  bool ok = true;
  size_t n = t->params.n / 2;
  if (n == 0) return false;
  for (size_t i = 0; i < n; i++) {
    const Param *x = &t->params.v[2 * i], *y = &t->params.v[2 * i + 1];
    if (i > 0 && x->var < 0 && t->params.v[2 * i - 2].var < 0 && x->v < t->params.v[2 * i - 2].v) {
      fclc_diag_error(x->loc, "x points not ascending: %g after %g in term '%s'", x->v,
                 t->params.v[2 * i - 2].v, t->name);
      ok = false;
    }
    if (y->var < 0 && !(y->v >= 0 && y->v <= 1)) {
      fclc_diag_error(y->loc, "membership %g outside [0, 1] in term '%s'", y->v, t->name);
      ok = false;
    }
  }
  return ok;
}

/* Linear folding of a FUNCTION expression: coef[0..ninputs-1] and the
 * constant coef[ninputs].  Returns false (with *why) when it is not linear. */
static bool fold(Sema *s, const FExpr *e, double *coef, const char **why, Loc *where, int depth) {
  int n = s->ninputs;
  double l[64], r[64];
  if (n + 1 > 64 || depth > 100) { /* the arrays live on the stack */
    *why = n + 1 > 64 ? "too many inputs" : "nested too deeply";
    *where = e->loc;
    return false;
  }
  for (int i = 0; i <= n; i++) coef[i] = 0;
  switch (e->op) {
  case 'n':
    coef[n] = e->v;
    return true;
  case 'i': {
    int v = find_var(s, e->id);
    if (v < 0 || s->vars.v[v].kind != FZ_VAR_INPUT) {
      *why = v < 0 ? "undefined variable" : "only inputs may appear";
      *where = e->loc;
      return false;
    }
    coef[v] = 1;
    return true;
  }
  case 'u':
    if (!fold(s, e->l, coef, why, where, depth + 1)) return false;
    for (int i = 0; i <= n; i++) coef[i] = -coef[i];
    return true;
  default:
    break;
  }
  if (!fold(s, e->l, l, why, where, depth + 1)) return false;
  if (e->op != 'c' && !fold(s, e->r, r, why, where, depth + 1)) return false;
  bool lconst = true, rconst = true;
  for (int i = 0; i < n; i++) {
    if (l[i] != 0) lconst = false;
    if (e->op != 'c' && r[i] != 0) rconst = false;
  }
  switch (e->op) {
  case '+':
  case '-':
    for (int i = 0; i <= n; i++) coef[i] = e->op == '+' ? l[i] + r[i] : l[i] - r[i];
    return true;
  case '*':
    if (!lconst && !rconst) break;
    for (int i = 0; i <= n; i++) coef[i] = lconst ? l[n] * r[i] : l[i] * r[n];
    return true;
  case '/':
    if (!rconst || r[n] == 0) break;
    for (int i = 0; i <= n; i++) coef[i] = l[i] / r[n];
    return true;
  case '^':
  case '%':
    if (!lconst || !rconst) break;
    coef[n] = e->op == '^' ? pow(l[n], r[n]) : fmod(l[n], r[n]);
    return isfinite(coef[n]);
  case 'c': {
    static const struct { const char *name; double (*f)(double); } fns[] = {
        {"exp", exp}, {"ln", log}, {"log", log10}, {"sin", sin}, {"cos", cos}, {"tan", tan}, {"abs", fabs}, {"fabs", fabs}};
    if (!lconst) break;
    if (FL && ieq(e->id, "log")) { /* fuzzylite's log is the natural one */
      coef[n] = log(l[n]);
      return isfinite(coef[n]);
    }
    for (size_t i = 0; i < sizeof fns / sizeof *fns; i++)
      if (ieq(fns[i].name, e->id)) {
        coef[n] = fns[i].f(l[n]);
        return isfinite(coef[n]);
      }
    *why = "unknown function";
    *where = e->loc;
    return false;
  }
  }
  *why = "not linear in the inputs";
  *where = e->loc;
  return false;
}

/* A FUNCTION expression that is not linear, as postfix (op, arg) pairs
 * (fz_model.h): names are variables (inputs or outputs) or fuzzylite's x;
 * calls are the usual functions, `log` being log10 as in jFuzzyLogic except
 * in the fuzzylite dialect, where it is the natural logarithm.  *depth is the
 * stack the expression needs so far.  False after an error. */
static bool push_fop(Sema *s, STerm *t, int op, Param arg) {
  Param o = {op, -1, arg.loc};
  VEC_PUSH(s->a, &t->params, o);
  VEC_PUSH(s->a, &t->params, arg);
  return true;
}

static bool compile_fexpr(Sema *s, STerm *t, const FExpr *e, int *depth, int *most, int level) {
  Param none = {0, -1, e->loc};
  if (level > 100) {
    fclc_diag_error(e->loc, "FUNCTION term '%s' is nested too deeply", t->name);
    return false;
  }
  switch (e->op) {
  case 'n': {
    Param k = {e->v, -1, e->loc};
    push_fop(s, t, FZ_FOP_NUM, k);
    break;
  }
  case 'i': {
    int v = find_var(s, e->id);
    /* fuzzylite sets x (the argument) after the variables: it wins there */
    if ((v < 0 || FL) && strcmp(e->id, "x") == 0) {
      push_fop(s, t, FZ_FOP_X, none);
      break;
    }
    if (v < 0 || s->vars.v[v].kind == FZ_VAR_LOCAL) {
      fclc_diag_error(e->loc, "%s '%s' in FUNCTION term '%s' (a FUNCTION may name inputs, outputs and x)",
                 v < 0 ? "undefined variable" : "local variable", e->id, t->name);
      if (v < 0) note_guess_var(s, e->id);
      return false;
    }
    Param pv = {0, v, e->loc};
    push_fop(s, t, FZ_FOP_VAR, pv);
    s->any_param_var = true;
    break;
  }
  case 'u':
  case 'c': {
    if (!compile_fexpr(s, t, e->l, depth, most, level + 1)) return false;
    int op = FZ_FOP_NEG;
    if (e->op == 'c') {
      static const struct { const char *name; int op; } fns[] = {
          {"exp", FZ_FOP_EXP},     {"ln", FZ_FOP_LN},     {"log10", FZ_FOP_LOG10}, {"sin", FZ_FOP_SIN},
          {"cos", FZ_FOP_COS},     {"tan", FZ_FOP_TAN},   {"abs", FZ_FOP_ABS},     {"fabs", FZ_FOP_ABS},
          {"sqrt", FZ_FOP_SQRT},   {"asin", FZ_FOP_ASIN}, {"acos", FZ_FOP_ACOS},   {"atan", FZ_FOP_ATAN},
          {"sinh", FZ_FOP_SINH},   {"cosh", FZ_FOP_COSH}, {"tanh", FZ_FOP_TANH},   {"floor", FZ_FOP_FLOOR},
          {"ceil", FZ_FOP_CEIL},   {"round", FZ_FOP_ROUND}};
      op = -1;
      if (ieq(e->id, "log")) op = FL ? FZ_FOP_LN : FZ_FOP_LOG10;
      for (size_t i = 0; i < sizeof fns / sizeof *fns && op < 0; i++)
        if (ieq(fns[i].name, e->id)) op = fns[i].op;
      if (op < 0) {
        fclc_diag_error(e->loc, "unknown function '%s' in FUNCTION term '%s'", e->id, t->name);
        return false;
      }
    }
    push_fop(s, t, op, none);
    return true;
  }
  default: {
    static const char ops[] = "+-*/^%";
    static const int fops[] = {FZ_FOP_ADD, FZ_FOP_SUB, FZ_FOP_MUL, FZ_FOP_DIV, FZ_FOP_POW, FZ_FOP_MOD};
    const char *k = strchr(ops, e->op);
    if (!k || !e->op) {
      fclc_diag_error(e->loc, "bad FUNCTION term '%s'", t->name);
      return false;
    }
    if (!compile_fexpr(s, t, e->l, depth, most, level + 1) || !compile_fexpr(s, t, e->r, depth, most, level + 1))
      return false;
    push_fop(s, t, fops[k - ops], none);
    --*depth;
    return true;
  }
  }
  if (++*depth > *most) *most = *depth;
  return true;
}

/* Builds the term's canonical parameters; false (after an error) if bad. */
static bool build_term(Sema *s, STerm *t, const TermDef *d, int var) {
  const SVar *v = &s->vars.v[var];
  VEC(Param) w = {0};
  bool ok = true;
  for (ListNode *n = d->params.head; n; n = n->next) {
    Param p;
    if (!param_of(s, n->item, &p)) ok = false;
    VEC_PUSH(s->a, &w, p);
  }
  if (!ok) return false;
  int nw = (int)w.n;

  if (d->kind == TV_POINTS) { /* (x, y) (x, y) ...: IEC 61131-7 points */
    t->shape = FZ_SHAPE_POINTS;
    t->orig = FZ_ORIG_POINTS;
    t->jump = dialect == FZ_DIALECT_IEC ? FZ_JUMP_MAX : FZ_JUMP_FIRST;
    for (int i = 0; i < nw; i++) VEC_PUSH(s->a, &t->params, w.v[i]);
    return check_points(t);
  }
  if (d->kind == TV_NUMBER) { /* TERM t := 5; a singleton */
    t->shape = FZ_SHAPE_SINGLETON;
    VEC_PUSH(s->a, &t->params, w.v[0]);
    return true;
  }
  if (d->kind == TV_FUNCTION) {
    double coef[64];
    const char *why = NULL;
    Loc where = d->loc;
    if (!fold(s, d->fn, coef, &why, &where, 0)) {
      /* not linear in the inputs: kept as a formula, evaluated as written */
      int depth = 0, most = 0;
      t->shape = FZ_SHAPE_FUNCTION;
      t->params.n = 0;
      if (!compile_fexpr(s, t, d->fn, &depth, &most, 0)) return false;
      if (most > FZ_FUNCTION_STACK) {
        fclc_diag_error(d->loc, "FUNCTION term '%s' needs %d values at once (at most %d)", t->name, most,
                   FZ_FUNCTION_STACK);
        return false;
      }
      return true;
    }
    t->shape = FZ_SHAPE_LINEAR;
    for (int i = 0; i <= s->ninputs; i++) {
      Param p = {coef[i], -1, d->loc};
      VEC_PUSH(s->a, &t->params, p);
    }
    return true;
  }

  const ShapeSpelling *sp = find_spelling(d->shape.s);
  if (!sp) {
    /* jFuzzyLogic: `TERM t := inputName;` is a singleton at that input */
    int pv = find_var(s, d->shape.s);
    if (d->kind == TV_SHAPE && nw == 0 && pv >= 0) {
      Atom at = {d->shape.loc, d->shape.s, 0};
      Param p;
      if (!param_of(s, &at, &p)) return false;
      t->shape = FZ_SHAPE_SINGLETON;
      VEC_PUSH(s->a, &t->params, p);
      return true;
    }
    fclc_diag_error(d->shape.loc, "unknown shape '%s' for term '%s'", d->shape.s, t->name);
    Guess g = {d->shape.s, NULL, 0};
    for (size_t i = 0; i < sizeof spellings / sizeof *spellings; i++) guess(&g, spellings[i].name);
    if (g.best) fclc_diag_note(d->shape.loc, "did you mean '%s'?", g.best);
    return false;
  }
  t->shape = (uint8_t)sp->shape;
  t->orig = (uint8_t)sp->orig;
  bool wants_points = sp->how == SP_SINGLETONS;
  if (wants_points != (d->kind == TV_SHAPE_POINTS) && sp->how != SP_DISCRETE) {
    fclc_diag_error(d->shape.loc, wants_points ? "'%s' takes (x, y) points" : "'%s' takes numbers, not (x, y) points",
               d->shape.s);
    return false;
  }
  if (sp->nparams >= 0 && nw != sp->nparams) {
    fclc_diag_error(d->loc, "'%s' takes %d parameters, not %d%s", d->shape.s, sp->nparams, nw,
               nw == sp->nparams + 1 ? " (a height parameter is not supported)" : "");
    return false;
  }
  if (sp->nparams == -2 && (nw == 0 || nw % 2)) {
    fclc_diag_error(d->loc, "'%s' takes x y pairs, not %d numbers", d->shape.s, nw);
    return false;
  }
  const Param *p = w.v;
  switch (sp->how) {
  case SP_TRIANGLE: /* (a,0) (b,1) (c,0); a == b gives a vertical step */
    if (!check_order(p, 3, d->shape.s)) return false;
    push_point(s, t, p[0], 0);
    push_point(s, t, p[1], 1);
    push_point(s, t, p[2], 0);
    return true;
  case SP_TRAPEZOID:
    if (!check_order(p, 4, d->shape.s)) return false;
    push_point(s, t, p[0], 0);
    push_point(s, t, p[1], 1);
    push_point(s, t, p[2], 1);
    push_point(s, t, p[3], 0);
    return true;
  case SP_RECTANGLE: /* 1 on [start, end], 0 elsewhere */
    if (!check_order(p, 2, d->shape.s)) return false;
    push_point(s, t, p[0], 0);
    push_point(s, t, p[0], 1);
    push_point(s, t, p[1], 1);
    push_point(s, t, p[1], 0);
    return true;
  case SP_RAMP: /* rising when start < end, falling when start > end */
    if (p[0].var >= 0 || p[1].var >= 0) {
      fclc_diag_error(d->loc, "'Ramp' parameters must be numbers (its direction depends on them)");
      return false;
    }
    if (p[0].v < p[1].v) {
      push_point(s, t, p[0], 0);
      push_point(s, t, p[1], 1);
    } else if (p[0].v > p[1].v) {
      push_point(s, t, p[1], 1);
      push_point(s, t, p[0], 0);
    } else {
      push_point(s, t, p[0], 0); /* fuzzylite: start == end is 0 everywhere */
    }
    return true;
  case SP_DISCRETE:
  case SP_SINGLETONS:
    for (int i = 0; i < nw; i++) VEC_PUSH(s->a, &t->params, p[i]);
    /* fuzzylite's Discrete: the first point at an x */
    if (sp->how == SP_DISCRETE) t->jump = dialect == FZ_DIALECT_IEC ? FZ_JUMP_MAX : FZ_JUMP_FIRST;
    return check_points(t);
  case SP_LINEAR:
    if (nw != s->ninputs && nw != s->ninputs + 1) {
      fclc_diag_error(d->loc, "'Linear' takes one coefficient per input (%d) and an optional constant, not %d numbers",
                 s->ninputs, nw);
      return false;
    }
    for (int i = 0; i < nw; i++) {
      if (p[i].var >= 0) {
        fclc_diag_error(p[i].loc, "'Linear' coefficients must be numbers");
        return false;
      }
      VEC_PUSH(s->a, &t->params, p[i]);
    }
    return true;
  case SP_PLAIN:
    for (int i = 0; i < sp->nparams; i++) {
      Param q = p[sp->map[i]];
      if (sp->scale[i] != 1) {
        if (q.var >= 0) {
          fclc_diag_error(q.loc, "this parameter of '%s' must be a number", d->shape.s);
          return false;
        }
        q.v *= sp->scale[i];
      }
      VEC_PUSH(s->a, &t->params, q);
    }
    if (t->shape == FZ_SHAPE_GAUSSIANPRODUCT && p[0].var < 0 && p[2].var < 0 && p[0].v > p[2].v &&
        ieq(d->shape.s, "GAUSS2")) {
      fclc_diag_error(p[2].loc, "GAUSS2 means must not decrease: %g after %g", p[2].v, p[0].v);
      return false;
    }
    (void)v;
    return true;
  }
  return false;
}

/* Where a term is not negligible, as jFuzzyLogic estimates a universe. */
static bool term_extent(const STerm *t, double *lo, double *hi) {
  const Param *p = t->params.v;
  size_t n = t->params.n;
  double a = HUGE_VAL, b = -HUGE_VAL;
  if (t->shape == FZ_SHAPE_POINTS || t->shape == FZ_SHAPE_SINGLETONS) {
    /* the x that are numbers (some may name inputs) */
    for (size_t i = 0; i < n; i += 2)
      if (p[i].var < 0) {
        a = fmin(a, p[i].v);
        b = fmax(b, p[i].v);
      }
    *lo = a;
    *hi = b;
    return a <= b;
  }
  for (size_t i = 0; i < n; i++)
    if (p[i].var >= 0) return false;
  switch (t->shape) {
  case FZ_SHAPE_SINGLETON: a = b = p[0].v; break;
  case FZ_SHAPE_GAUSSIAN: a = p[0].v - 4 * fabs(p[1].v); b = p[0].v + 4 * fabs(p[1].v); break;
  case FZ_SHAPE_GAUSSIANPRODUCT: a = p[0].v - 4 * fabs(p[1].v); b = p[2].v + 4 * fabs(p[3].v); break;
  case FZ_SHAPE_BELL: {
    double d = p[2].v != 0 ? pow(999, 1 / (2 * fabs(p[2].v))) * fabs(p[1].v) : fabs(p[1].v);
    a = p[0].v - d;
    b = p[0].v + d;
    break;
  }
  case FZ_SHAPE_SIGMOID:
    if (p[1].v == 0) return false;
    a = p[0].v - 9 / fabs(p[1].v);
    b = p[0].v + 9 / fabs(p[1].v);
    break;
  case FZ_SHAPE_SIGMOIDDIFFERENCE:
  case FZ_SHAPE_SIGMOIDPRODUCT:
  case FZ_SHAPE_DSIGMOID:
    if (p[1].v == 0 || p[2].v == 0) return false;
    a = fmin(p[0].v - 9 / fabs(p[1].v), p[3].v - 9 / fabs(p[2].v));
    b = fmax(p[0].v + 9 / fabs(p[1].v), p[3].v + 9 / fabs(p[2].v));
    break;
  case FZ_SHAPE_SSHAPE:
  case FZ_SHAPE_ZSHAPE:
  case FZ_SHAPE_CONCAVE:
    a = fmin(p[0].v, p[1].v);
    b = fmax(p[0].v, p[1].v);
    break;
  case FZ_SHAPE_PISHAPE: a = p[0].v; b = p[3].v; break;
  case FZ_SHAPE_COSINE:
  case FZ_SHAPE_SPIKE:
    a = p[0].v - fabs(p[1].v) / 2;
    b = p[0].v + fabs(p[1].v) / 2;
    break;
  default: return false;
  }
  *lo = a;
  *hi = b;
  return isfinite(a) && isfinite(b);
}

/* An output's POINTS term cut to [lo, hi]: the points inside, plus the
 * value where the polyline crosses each end. */
static void clip_points(Sema *s, STerm *t, double lo, double hi) {
  const Param *p = t->params.v;
  size_t n = t->params.n / 2;
  VEC(Param) out = {0};
#define X_(i) p[2 * (i)].v
#define Y_(i) p[2 * (i) + 1].v
  double ends[2] = {lo, hi};
  for (int e = 0; e < 2; e++) {
    double x = ends[e], y;
    if (e == 0 && X_(0) >= lo) goto inner;
    if (e == 1 && X_(n - 1) <= hi) break;
    if (x <= X_(0)) y = Y_(0);
    else if (x >= X_(n - 1)) y = Y_(n - 1);
    else {
      size_t i = 0;
      while (i + 1 < n && !(X_(i) <= x && x <= X_(i + 1))) i++;
      y = X_(i + 1) == X_(i) ? fmax(Y_(i), Y_(i + 1))
                             : Y_(i) + (Y_(i + 1) - Y_(i)) * (x - X_(i)) / (X_(i + 1) - X_(i));
    }
    {
      Param px = {x, -1, p[0].loc}, py = {y, -1, p[0].loc};
      VEC_PUSH(s->a, &out, px);
      VEC_PUSH(s->a, &out, py);
    }
  inner:
    if (e == 0)
      for (size_t i = 0; i < n; i++)
        if (X_(i) >= lo && X_(i) <= hi) {
          VEC_PUSH(s->a, &out, p[2 * i]);
          VEC_PUSH(s->a, &out, p[2 * i + 1]);
        }
  }
#undef X_
#undef Y_
  /* drop a point repeated where an end falls on a breakpoint */
  size_t w = 0;
  for (size_t i = 0; i < out.n; i += 2) {
    if (w >= 2 && out.v[w - 2].v == out.v[i].v && out.v[w - 1].v == out.v[i + 1].v) continue;
    out.v[w++] = out.v[i];
    out.v[w++] = out.v[i + 1];
  }
  t->params.v = out.v;
  t->params.n = w;
  t->params.cap = out.cap;
}

/* The first vertical step up in a point list: where a later point at one x
 * is higher than the first listed there (constant x only).  Returns its
 * index (the first point at that x) and the two values, or -1. */
static long step_up(const STerm *t, double *first, double *top) {
  const Param *p = t->params.v;
  size_t n = t->params.n / 2;
  if (t->shape != FZ_SHAPE_POINTS) return -1;
  for (size_t i = 0; i + 1 < n; i++) {
    if (p[2 * i].var >= 0 || (i > 0 && p[2 * i - 2].var < 0 && p[2 * i - 2].v == p[2 * i].v)) continue;
    *first = *top = p[2 * i + 1].v;
    for (size_t k = i + 1; k < n && p[2 * k].var < 0 && p[2 * k].v == p[2 * i].v; k++)
      if (p[2 * k + 1].v > *top) *top = p[2 * k + 1].v;
    if (*top > *first) return (long)i;
  }
  return -1;
}

/* IEC 61131-7 defines triangles and ramps by point lists and says nothing
 * of two points at one x; fclc reads such a step at its larger value, as
 * both peers read a Triangle, Trapezoid or Rectangle with a vertical side.
 * Both read their point lists (jFuzzyLogic's piece-wise linear, fuzzylite's
 * Discrete) at the first point listed there: where that is lower, the choice
 * changes the membership at that x, so say so (iec only, once per term). */
static void warn_point_steps(const STerm *t) {
  double first, top;
  long i;
  if (dialect != FZ_DIALECT_IEC || (t->orig != FZ_ORIG_POINTS && t->orig != FZ_ORIG_DISCRETE)) return;
  if ((i = step_up(t, &first, &top)) < 0) return;
  fclc_diag_warning(t->params.v[2 * i].loc,
               "term '%s' steps from %g up to %g at x = %g: fclc reads %g there, the larger value, as a Triangle "
               "or Trapezoid with a vertical side is read; jFuzzyLogic and fuzzylite read a point list's first "
               "point, %g (--dialect jfuzzylogic or fuzzylite)",
               t->name, first, top, t->params.v[2 * i].v, top, first);
}

static const Item *setting_once(const Item **slot, const Item *it, const char *what) {
  if (*slot) {
    fclc_diag_error(it->loc, "%s given twice", what);
    fclc_diag_note((*slot)->loc, "the first %s is here", what);
    return NULL;
  }
  return *slot = it;
}

static void read_io_block(Sema *s, const Block *b) {
  bool out = b->kind == BK_DEFUZZIFY;
  const char *kw = out ? "DEFUZZIFY" : "FUZZIFY";
  int vi = find_var(s, b->name.s);
  if (vi < 0) {
    fclc_diag_error(b->name.loc, "%s of undefined variable '%s'", kw, b->name.s);
    note_guess_var(s, b->name.s);
    return;
  }
  SVar *v = &s->vars.v[vi];
  if (v->kind != (out ? FZ_VAR_OUTPUT : FZ_VAR_INPUT)) {
    fclc_diag_error(b->name.loc, "%s of %s '%s' (%s)", kw, kind_name(v->kind), v->name,
               out ? "DEFUZZIFY is for outputs" : "FUZZIFY is for inputs");
    fclc_diag_note(v->loc, "'%s' was declared here", v->name);
    return;
  }
  if (v->io) {
    fclc_diag_error(b->name.loc, "second %s for variable '%s'", kw, v->name);
    fclc_diag_note(v->io->name.loc, "the first is here");
    return;
  }
  v->io = b;
  const Item *range = NULL;
  for (ListNode *n = b->items.head; n; n = n->next) {
    const Item *it = n->item;
    switch (it->kind) {
    case IT_TERM: {
      const TermDef *d = it->term;
      int dup = find_term(s, v, d->name.s);
      if (dup >= 0 && !FL) {
        fclc_diag_error(d->name.loc, "duplicate term '%s' for variable '%s'", d->name.s, v->name);
        fclc_diag_note(s->terms.v[dup].loc, "'%s' was defined here", d->name.s);
        break;
      }
      if (dup >= 0) {
        fclc_diag_warning(d->name.loc, "duplicate term '%s' for variable '%s': rules name the first one, as fuzzylite "
                     "does (--dialect fuzzylite)", d->name.s, v->name);
        fclc_diag_note(s->terms.v[dup].loc, "'%s' was defined here", d->name.s);
      }
      STerm t = {0};
      t.name = d->name.s;
      t.loc = d->name.loc;
      t.var = vi;
      t.used = dup >= 0; /* unreachable: no "unused" warning as well */
      t.ok = build_term(s, &t, d, vi);
      if (t.ok) warn_point_steps(&t);
      if (t.ok && t.params.n > 65535) {
        fclc_diag_error(d->loc, "term '%s' has too many points for the model (at most 32767)", t.name);
        t.ok = false;
      }
      VEC_PUSH(s->a, &s->terms, t);
      VEC_PUSH(s->a, &v->terms, (int)s->terms.n - 1);
      index_term(s);
      break;
    }
    case IT_RANGE:
      if (!setting_once(&range, it, "RANGE")) break;
      if (v->has_range) {
        fclc_diag_error(it->loc, "second RANGE for variable '%s'", v->name);
        fclc_diag_note(v->range_loc, "the first RANGE is here");
        break;
      }
      v->has_range = true;
      v->lo = it->lo.v;
      v->hi = it->hi.v;
      v->range_loc = it->range_loc;
      break;
    case IT_METHOD:
    case IT_DEFAULT:
    case IT_ACCU: {
      const char *what = it->kind == IT_METHOD ? "METHOD" : it->kind == IT_DEFAULT ? "DEFAULT" : "ACCU";
      if (!out) {
        fclc_diag_error(it->loc, "%s belongs in a DEFUZZIFY block, not in FUZZIFY", what);
        break;
      }
      setting_once(it->kind == IT_METHOD ? &v->method : it->kind == IT_DEFAULT ? &v->deflt : &v->accu, it,
                   what);
      break;
    }
    default:
      break;
    }
  }
}

/* RANGE checks, the estimated range, output clipping. */
static void finish_ranges(Sema *s) {
  for (size_t i = 0; i < s->vars.n; i++) {
    SVar *v = &s->vars.v[i];
    if (v->has_range) {
      bool sugeno = v->kind == FZ_VAR_OUTPUT && v->terms.n > 0;
      for (size_t k = 0; k < v->terms.n; k++) {
        int sh = s->terms.v[v->terms.v[k]].shape;
        if (sh != FZ_SHAPE_LINEAR && sh != FZ_SHAPE_CONSTANT && sh != FZ_SHAPE_FUNCTION) sugeno = false;
      }
      if (FL && sugeno && v->lo == v->hi) {
        /* fuzzylite's weighted average never looks at the range */
        fclc_diag_warning(v->range_loc, "RANGE of '%s' is empty (%g .. %g); it is ignored, as fuzzylite ignores the "
                     "range of a weighted average (--dialect fuzzylite)", v->name, v->lo, v->hi);
        v->has_range = false;
        continue;
      }
      if (!(v->lo < v->hi)) {
        fclc_diag_error(v->range_loc, "RANGE of '%s' is empty: min %g is not below max %g", v->name, v->lo, v->hi);
        continue;
      }
    } else {
      double lo = HUGE_VAL, hi = -HUGE_VAL, a, b;
      for (size_t k = 0; k < v->terms.n; k++) {
        const STerm *t = &s->terms.v[v->terms.v[k]];
        if (t->ok && term_extent(t, &a, &b)) {
          lo = fmin(lo, a);
          hi = fmax(hi, b);
        }
      }
      if (lo > hi) {
        lo = -HUGE_VAL;
        hi = HUGE_VAL;
      }
      bool moving = false; /* an x that names an input moves the extent */
      for (size_t k = 0; k < v->terms.n && !moving; k++) {
        const STerm *t = &s->terms.v[v->terms.v[k]];
        if (t->shape == FZ_SHAPE_FUNCTION) continue; /* a value, not a shape on the range */
        for (size_t q = 0; q < t->params.n; q++)
          if (t->params.v[q].var >= 0) moving = true;
      }
      if (moving && v->kind == FZ_VAR_OUTPUT && v->io)
        fclc_diag_warning(v->io->name.loc,
                     "output '%s' has no RANGE and terms whose parameters name inputs: its range [%g, %g] "
                     "is estimated from the constant ones only; give a RANGE",
                     v->name, lo, hi);
      v->lo = lo;
      v->hi = hi;
      continue;
    }
    if (v->kind != FZ_VAR_OUTPUT) continue;
    for (size_t k = 0; k < v->terms.n; k++) {
      STerm *t = &s->terms.v[v->terms.v[k]];
      if (!t->ok) continue;
      double a, b;
      if (!term_extent(t, &a, &b) || (a >= v->lo && b <= v->hi)) continue;
      if (t->shape == FZ_SHAPE_POINTS) {
        fclc_diag_warning(t->loc, "term '%s' of output '%s' reaches outside its RANGE [%g, %g]; it is clipped",
                     t->name, v->name, v->lo, v->hi);
        clip_points(s, t, v->lo, v->hi);
      } else if (t->shape == FZ_SHAPE_SINGLETON || t->shape == FZ_SHAPE_SINGLETONS) {
        fclc_diag_warning(t->loc, "term '%s' of output '%s' lies outside its RANGE [%g, %g]", t->name, v->name,
                     v->lo, v->hi);
      }
    }
  }
}

/* METHOD, DEFAULT and the method's fit to the terms. */
static void finish_outputs(Sema *s) {
  for (size_t i = 0; i < s->vars.n; i++) {
    SVar *v = &s->vars.v[i];
    if (v->kind != FZ_VAR_OUTPUT) continue;
    bool singletons = v->terms.n > 0, points = true, sugeno = v->terms.n > 0;
    for (size_t k = 0; k < v->terms.n; k++) {
      int sh = s->terms.v[v->terms.v[k]].shape;
      if (sh != FZ_SHAPE_SINGLETON && sh != FZ_SHAPE_SINGLETONS) singletons = false;
      if (sh == FZ_SHAPE_LINEAR || sh == FZ_SHAPE_CONSTANT) points = false;
      if (sh != FZ_SHAPE_LINEAR && sh != FZ_SHAPE_CONSTANT && sh != FZ_SHAPE_FUNCTION) sugeno = false;
    }
    v->method_v = FZ_METHOD_COG;
    if (v->method) {
      const char *m = v->method->value.s;
      Loc ml = v->method->value.loc;
      if (ieq(m, "COGF")) {
        /* jFuzzyLogic's COGF (for FUNCTION terms): each value's activations
         * are accumulated with ACCU, then averaged weighted (finish_accu
         * makes it a plain weighted average where no ACCU is given) */
        v->method_v = FZ_METHOD_COGS;
      } else if (ieq(m, "COGS")) {
        /* jFuzzyLogic's COGS is a weighted average over discrete values;
         * fuzzylite writes COGS for its WeightedAverage, also over Linear
         * and Tsukamoto terms. */
        v->method_v = singletons || JFL ? FZ_METHOD_COGS : FZ_METHOD_WAVG;
      } else if (ieq(m, "COGSS")) {
        v->method_v = FZ_METHOD_WSUM;
      } else {
        int k;
        for (k = 0; k < FZ_METHOD_COUNT; k++)
          if (ieq(method_names[k], m)) break;
        if (k == FZ_METHOD_COUNT) {
          fclc_diag_error(ml, "unknown defuzzification METHOD '%s' (COG, COGS, COGF, COGSS, COA, LM, RM, MM)", m);
        } else {
          v->method_v = k;
          if (!points && k != FZ_METHOD_WAVG && k != FZ_METHOD_WSUM)
            fclc_diag_error(ml, "METHOD %s cannot defuzzify the Linear or Constant terms of '%s' (use COGS)", m,
                       v->name);
        }
      }
    } else if (!points || sugeno) {
      v->method_v = FZ_METHOD_WAVG;
    } else if (v->io) {
      fclc_diag_remark(v->io->name.loc, "no METHOD for output '%s': COG is used", v->name);
    }

    v->default_kind = FZ_DEFAULT_VALUE;
    v->default_v = 0;
    if (!v->deflt) {
      if (JFL) {
        /* jFuzzyLogic only sets an output it defuzzifies, or to its DEFAULT */
        v->default_kind = FZ_DEFAULT_NC;
        v->default_v = (double)NAN;
        if (v->io)
          fclc_diag_remark(v->io->name.loc, "no DEFAULT for output '%s': it keeps its last value when no rule fires "
                      "(NaN before any), as jFuzzyLogic does", v->name);
      } else if (FL) {
        v->default_kind = FZ_DEFAULT_NAN; /* fuzzylite's OutputVariable starts at nan */
        v->default_v = (double)NAN;
        if (v->io)
          fclc_diag_remark(v->io->name.loc, "no DEFAULT for output '%s': nan when no rule fires, as fuzzylite does",
                      v->name);
      } else if (v->io) {
        fclc_diag_remark(v->io->name.loc, "no DEFAULT for output '%s': 0 is used when no rule fires", v->name);
      }
      continue;
    }
    const Atom *d = &v->deflt->def;
    const char *nc = v->deflt->def_nc.s;
    if (d->id && ieq(d->id, "nan")) {
      v->default_kind = FZ_DEFAULT_NAN;
      v->default_v = (double)NAN;
    } else if (d->id && ieq(d->id, "NC")) {
      v->default_kind = FZ_DEFAULT_NC;
      v->default_v = (double)NAN;
    } else if (d->id) {
      fclc_diag_error(d->loc, "DEFAULT must be a number, nan or NC, not '%s'", d->id);
      continue;
    } else {
      v->default_v = d->v;
      if (v->has_range && (d->v < v->lo || d->v > v->hi))
        fclc_diag_error(d->loc, "DEFAULT %g of output '%s' is outside its RANGE [%g, %g]", d->v, v->name, v->lo,
                   v->hi);
    }
    if (nc) {
      /* fuzzylite: `DEFAULT := nan | NC;` keeps the previous value, and the
       * value before '|' is taken while there is none */
      if (!ieq(nc, "NC")) fclc_diag_error(v->deflt->def_nc.loc, "expected NC after '|', not '%s'", nc);
      else v->default_kind = FZ_DEFAULT_NC;
    }
  }
}

/* ---------------------------------------------------------------- 3. rules */

/* `x IS [hedges] term`: the variable, its term and the hedges, innermost
 * first.  Returns false after an error. */
static bool resolve_is(Sema *s, const Cond *c, bool premise, uint16_t *var, uint16_t *term, uint8_t *nh,
                       uint8_t *hedges) {
  int vi = find_var(s, c->var.s);
  if (vi < 0) {
    fclc_diag_error(c->var.loc, "undefined variable '%s'", c->var.s);
    note_guess_var(s, c->var.s);
    return false;
  }
  SVar *v = &s->vars.v[vi];
  if (premise && v->kind == FZ_VAR_OUTPUT && FL) {
    /* fuzzylite: the degree to which the rules before fired that term */
    if (!s->chained_noted)
      fclc_diag_remark(c->var.loc, "rule premise tests output '%s': it reads the degree its term was fired with by "
                  "the rules before, as fuzzylite chains rules (--dialect fuzzylite)", v->name);
    s->chained_noted = true;
  } else if (premise && v->kind != FZ_VAR_INPUT) {
    fclc_diag_error(c->var.loc, "rule premise tests %s '%s'; only inputs may be tested%s", kind_name(v->kind), v->name,
               v->kind == FZ_VAR_OUTPUT ? " (--dialect fuzzylite chains rules through outputs, as fuzzylite does)"
                                        : "");
    return false;
  }
  if (!premise && v->kind != FZ_VAR_OUTPUT) {
    fclc_diag_error(c->var.loc, "rule concludes %s '%s'; only outputs may be concluded", kind_name(v->kind), v->name);
    return false;
  }
  const Name *last = c->words.tail->item;
  int ti = find_term(s, v, last->s);
  int nhedges = c->words.n - 1;
  int any = -1;
  if (ti < 0 && c->words.n == 1 && find_hedge(last->s) == FZ_HEDGE_ANY && v->terms.n > 0) {
    /* fuzzylite: `x is any` holds whatever x is; the hedge needs no term */
    ti = v->terms.v[0];
    nhedges = 1;
    any = FZ_HEDGE_ANY;
  }
  if (ti < 0) {
    if (find_hedge(last->s) >= 0 && c->words.n > 0)
      fclc_diag_error(last->loc, "hedge '%s' needs a term of variable '%s' after it", last->s, v->name);
    else
      fclc_diag_error(last->loc, "undefined term '%s' for variable '%s'", last->s, v->name);
    Guess g = {last->s, NULL, 0};
    for (size_t k = 0; k < v->terms.n; k++) guess(&g, s->terms.v[v->terms.v[k]].name);
    if (g.best) fclc_diag_note(s->terms.v[find_term(s, v, g.best)].loc, "did you mean '%s'?", g.best);
    return false;
  }
  if (nhedges > FZ_MAX_HEDGES) {
    fclc_diag_error(c->var.loc, "too many hedges (at most %d)", FZ_MAX_HEDGES);
    return false;
  }
  bool ok = true;
  if (any >= 0) {
    hedges[0] = (uint8_t)any;
  } else {
    int k = 0;
    for (ListNode *n = c->words.head; n != c->words.tail; n = n->next, k++) {
      const Name *w = n->item;
      int h = find_hedge(w->s);
      if (h < 0) {
        fclc_diag_error(w->loc, "unknown hedge '%s' (not, very, somewhat, extremely, seldom, any)", w->s);
        ok = false;
      }
      hedges[nhedges - 1 - k] = (uint8_t)(h < 0 ? 0 : h); /* innermost first */
    }
  }
  *var = (uint16_t)vi;
  *term = (uint16_t)ti;
  *nh = (uint8_t)nhedges;
  s->terms.v[ti].used = true;
  return ok;
}

static bool compile_cond(Sema *s, const Cond *c);
static bool compile_sub(Sema *s, const Cond *c, bool top);

/* The operands and operators of a chain of AND / OR written without
 * parentheses, in source order (an in-order walk of the tree). */
static void chain(const Cond *c, const Cond **operand, const Cond **oper, int *n, int *nop) {
  if ((c->kind == C_AND || c->kind == C_OR) && !c->paren && *n < 256) {
    chain(c->l, operand, oper, n, nop);
    oper[(*nop)++] = c;
    chain(c->r, operand, oper, n, nop);
  } else {
    operand[(*n)++] = c;
  }
}

/* jFuzzyLogic groups a premise left to right, AND and OR alike:
 * `a OR b AND c` is (a OR b) AND c. */
static bool compile_flat(Sema *s, const Cond *c) {
  const Cond *operand[300], *oper[300];
  int n = 0, nop = 0;
  chain(c->l, operand, oper, &n, &nop);
  oper[nop++] = c;
  chain(c->r, operand, oper, &n, &nop);
  bool ok = compile_cond(s, operand[0]);
  for (int i = 1; i < n; i++) {
    ok = compile_cond(s, operand[i]) && ok;
    fz_code op = {0};
    op.op = oper[i - 1]->kind == C_AND ? FZ_OP_AND : FZ_OP_OR;
    VEC_PUSH(s->a, &s->code, op);
  }
  return ok;
}

/* Does this chain hold an OR followed (left to right) by an AND, where the
 * IEC precedence and jFuzzyLogic's left-to-right reading differ? */
static const Cond *or_then_and(const Cond *c) {
  const Cond *operand[300], *oper[300];
  int n = 0, nop = 0;
  chain(c, operand, oper, &n, &nop);
  for (int i = 0; i < nop; i++)
    if (oper[i]->kind == C_OR)
      for (int j = i + 1; j < nop; j++)
        if (oper[j]->kind == C_AND) return oper[i];
  return NULL;
}

/* Premise to postfix code. */
static bool compile_cond(Sema *s, const Cond *c) { return compile_sub(s, c, true); }

/* top: c begins a chain of AND / OR (the premise, or in parentheses) */
static bool compile_sub(Sema *s, const Cond *c, bool top) {
  fz_code op = {0};
  if ((c->kind == C_AND || c->kind == C_OR) && JFL) return compile_flat(s, c);
  switch (c->kind) {
  case C_IS:
    op.op = FZ_OP_TERM;
    if (!resolve_is(s, c, true, &op.var, &op.term, &op.nhedges, op.hedges)) return false;
    VEC_PUSH(s->a, &s->code, op);
    return true;
  case C_NOT:
    if (!compile_cond(s, c->l)) return false;
    op.op = FZ_OP_NOT;
    VEC_PUSH(s->a, &s->code, op);
    return true;
  case C_AND:
  case C_OR: {
    /* jFuzzyLogic reads `a OR b AND c` left to right as (a OR b) AND c;
     * said once, at the top of the chain */
    const Cond *o = top ? or_then_and(c) : NULL;
    if (o)
      fclc_diag_remark(o->op_loc,
                  "'OR' before an unparenthesised 'AND' reads a OR (b AND c); jFuzzyLogic reads (a OR b) AND c "
                  "(--dialect jfuzzylogic)");
    bool ok = compile_sub(s, c->l, c->l->paren);
    ok = compile_sub(s, c->r, c->r->paren) && ok;
    if (!ok) return false;
    op.op = c->kind == C_AND ? FZ_OP_AND : FZ_OP_OR;
    VEC_PUSH(s->a, &s->code, op);
    return true;
  }
  }
  return false;
}

static bool same_code(const fz_code *a, const fz_code *b, uint32_t n) {
  for (uint32_t i = 0; i < n; i++) {
    if (a[i].op != b[i].op) return false;
    if (a[i].op != FZ_OP_TERM) continue;
    if (a[i].var != b[i].var || a[i].term != b[i].term || a[i].nhedges != b[i].nhedges ||
        memcmp(a[i].hedges, b[i].hedges, a[i].nhedges))
      return false;
  }
  return true;
}

static uint64_t hash_code(const fz_code *c, uint32_t n) {
  uint64_t h = 1469598103934665603u;
  for (uint32_t i = 0; i < n; i++) {
    uint64_t v = c[i].op | (uint64_t)c[i].var << 8 | (uint64_t)c[i].term << 24 | (uint64_t)c[i].nhedges << 40;
    for (int k = 0; k < c[i].nhedges; k++) v ^= (uint64_t)c[i].hedges[k] << (44 + 4 * k);
    h = (h ^ v) * 1099511628211u;
  }
  /* the multiply only carries upwards: fold the high bits into the low
   * ones the table uses (a 64-bit finaliser) */
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdu;
  h ^= h >> 33;
  return h;
}

static const char *rule_label(char *buf, size_t n, const SRule *r) {
  if (r->numbered) snprintf(buf, n, "rule %u", (unsigned)r->number);
  else snprintf(buf, n, "rule at line %d", r->loc.first_line);
  return buf;
}

/* Same premise and a conclusion about the same output, within one block. */
static void check_rule_pairs(Sema *s, const SBlock *b, int bi) {
  uint32_t n = b->nrules;
  if (n < 2) return;
  size_t cap = 1;
  while (cap < 2 * (size_t)n) cap <<= 1;
  int32_t *slot = fclc_arena_alloc(s->a, cap * sizeof *slot);
  int32_t *next = fclc_arena_alloc(s->a, n * sizeof *next);
  for (size_t i = 0; i < cap; i++) slot[i] = -1;
  for (uint32_t i = 0; i < n; i++) {
    const SRule *r = &s->rules.v[b->first_rule + i];
    uint64_t h = hash_code(&s->code.v[r->first_code], r->ncode);
    size_t k = (size_t)h & (cap - 1);
    bool reported = false;
    /* chains hold rules with the same hash slot; compare to each */
    for (int32_t j = slot[k]; j >= 0 && !reported; j = next[j]) {
      const SRule *q = &s->rules.v[b->first_rule + (uint32_t)j];
      if (q->ncode != r->ncode || !same_code(&s->code.v[q->first_code], &s->code.v[r->first_code], r->ncode))
        continue;
      for (uint32_t a = 0; a < r->nconcl && !reported; a++)
        for (uint32_t c = 0; c < q->nconcl && !reported; c++) {
          const fz_concl *x = &s->concls.v[r->first_concl + a], *y = &s->concls.v[q->first_concl + c];
          if (x->var != y->var) continue;
          char lr[40], lq[40];
          bool same = x->term == y->term && x->nhedges == y->nhedges && !memcmp(x->hedges, y->hedges, x->nhedges);
          if (same)
            fclc_diag_warning(r->loc, "duplicate rule: %s repeats %s ('%s' is '%s')", rule_label(lr, sizeof lr, r),
                         rule_label(lq, sizeof lq, q), s->vars.v[x->var].name, s->terms.v[x->term].name);
          else
            fclc_diag_warning(r->loc, "conflicting rules: %s concludes '%s' is '%s', but %s with the same premise concludes '%s'",
                         rule_label(lr, sizeof lr, r), s->vars.v[x->var].name, s->terms.v[x->term].name,
                         rule_label(lq, sizeof lq, q), s->terms.v[y->term].name);
          fclc_diag_note(q->loc, "the earlier rule is here");
          reported = true;
        }
    }
    next[i] = slot[k];
    slot[k] = (int32_t)i;
  }
  (void)bi;
}

/* Rule numbers seen in a block: open addressing on the number, holding
 * the index of the first rule with it, so that a large block stays linear. */
typedef struct {
  uint32_t *key;
  int32_t *rule;
  size_t cap, n;
} NumberSet;

static int number_seen(Sema *s, NumberSet *ns, uint32_t number, int rule) {
  if (2 * (ns->n + 1) > ns->cap) {
    NumberSet bigger = {0};
    bigger.cap = ns->cap ? 2 * ns->cap : 64;
    bigger.key = fclc_arena_alloc(s->a, bigger.cap * sizeof *bigger.key);
    bigger.rule = fclc_arena_alloc(s->a, bigger.cap * sizeof *bigger.rule);
    for (size_t i = 0; i < bigger.cap; i++) bigger.rule[i] = -1;
    for (size_t i = 0; i < ns->cap; i++)
      if (ns->rule[i] >= 0) number_seen(s, &bigger, ns->key[i], ns->rule[i]);
    *ns = bigger;
  }
  size_t k = (number * 2654435761u) & (ns->cap - 1);
  while (ns->rule[k] >= 0) {
    if (ns->key[k] == number) return ns->rule[k];
    k = (k + 1) & (ns->cap - 1);
  }
  ns->key[k] = number;
  ns->rule[k] = rule;
  ns->n++;
  return -1;
}

static void read_rule_block(Sema *s, const Block *b) {
  NumberSet numbers = {0};
  SBlock blk = {0};
  blk.name = b->name.s ? b->name.s : "";
  blk.loc = b->name.loc;
  blk.first_rule = (uint32_t)s->rules.n;
  const Item *and_it = NULL, *or_it = NULL, *act_it = NULL;
  const OpName *and_op = NULL, *or_op = NULL;
  int bi = (int)s->blocks.n;
  uint32_t ordinal = 0;
  for (ListNode *n = b->items.head; n; n = n->next) {
    const Item *it = n->item;
    switch (it->kind) {
    case IT_AND:
      if (!setting_once(&and_it, it, "AND")) break;
      if (!(and_op = find_op(and_names, sizeof and_names / sizeof *and_names, it->value.s)))
        fclc_diag_error(it->value.loc, "unknown AND operator '%s' (MIN, PROD, BDIF, EPROD, HPROD, DPROD, NMIN)",
                   it->value.s);
      break;
    case IT_OR:
      if (!setting_once(&or_it, it, "OR")) break;
      if (!(or_op = find_op(or_names, sizeof or_names / sizeof *or_names, it->value.s)))
        fclc_diag_error(it->value.loc, "unknown OR operator '%s' (MAX, ASUM, BSUM, ESUM, HSUM, DSUM, NMAX, NSUM)",
                   it->value.s);
      break;
    case IT_ACT: {
      if (!setting_once(&act_it, it, "ACT")) break;
      const OpName *o = find_op(and_names, sizeof and_names / sizeof *and_names, it->value.s);
      if (!o) fclc_diag_error(it->value.loc, "unknown ACT operator '%s' (MIN, PROD or another t-norm)", it->value.s);
      else blk.act = o->op;
      break;
    }
    case IT_ACCU: {
      if (!setting_once(&blk.accu, it, "ACCU")) break;
      int o = accu_op(it->value.s);
      if (o < 0) {
        fclc_diag_error(it->value.loc, "unknown ACCU operator '%s' (MAX, BSUM, NSUM, SUM, ASUM, ...)", it->value.s);
        blk.accu = NULL;
      } else {
        blk.accu_v = o;
      }
      break;
    }
    case IT_RULE: {
      const Rule *ru = it->rule;
      SRule r = {0};
      r.loc = ru->loc;
      r.block = bi;
      r.weight = 1;
      ordinal++;
      if (!ru->name.id) {
        if (ru->name.v != floor(ru->name.v) || !(ru->name.v >= 0 && ru->name.v <= 4294967295.0))
          fclc_diag_error(ru->name.loc, "rule number must be a whole number from 0 to 4294967295, not %g",
                     ru->name.v);
        else
          r.number = (uint32_t)ru->name.v; /* cast only what fits: anything else is undefined */
        r.numbered = true;
      } else {
        r.number = ordinal;
      }
      if (ru->has_weight) {
        if (ru->weight.id || !(ru->weight.v >= 0 && ru->weight.v <= 1))
          fclc_diag_error(ru->weight.loc, "rule weight must be a number in [0, 1]");
        else
          r.weight = ru->weight.v;
      }
      r.first_code = (uint32_t)s->code.n;
      bool ok = compile_cond(s, ru->premise);
      r.ncode = (uint32_t)s->code.n - r.first_code;
      r.first_concl = (uint32_t)s->concls.n;
      for (ListNode *cn = ru->concls.head; cn; cn = cn->next) {
        const Cond *c = cn->item;
        fz_concl k = {0};
        if (!resolve_is(s, c, false, &k.var, &k.term, &k.nhedges, k.hedges)) {
          ok = false;
          continue;
        }
        if (FL && s->concls.n > r.first_concl) {
          /* fuzzylite 6 hedges the rule's degree in place, so a
           * subconclusion's hedges carry on to the ones after it: the
           * previous subconclusion's hedges come first (innermost) */
          const fz_concl *prev = &s->concls.v[s->concls.n - 1];
          if (prev->nhedges && prev->nhedges + k.nhedges > FZ_MAX_HEDGES) {
            fclc_diag_error(c->var.loc, "too many hedges with those fuzzylite carries on from the subconclusion before "
                       "(at most %d)", FZ_MAX_HEDGES);
            ok = false;
            continue;
          }
          if (prev->nhedges) {
            if (!s->hedge_carry_noted)
              fclc_diag_remark(c->var.loc, "'%s' is hedged with the hedges of the subconclusion before it too, as "
                          "fuzzylite 6 does (--dialect fuzzylite)", c->var.s);
            s->hedge_carry_noted = true;
            memmove(k.hedges + prev->nhedges, k.hedges, k.nhedges);
            memcpy(k.hedges, prev->hedges, prev->nhedges);
            k.nhedges = (uint8_t)(k.nhedges + prev->nhedges);
          }
        }
        for (size_t j = r.first_concl; j < s->concls.n; j++)
          if (s->concls.v[j].var == k.var) {
            fclc_diag_warning(c->var.loc, "rule concludes '%s' twice", c->var.s);
            fclc_diag_note(s->concl_locs.v[j], "the first conclusion is here");
          }
        VEC_PUSH(s->a, &s->concls, k);
        VEC_PUSH(s->a, &s->concl_locs, c->var.loc);
      }
      r.nconcl = (uint32_t)s->concls.n - r.first_concl;
      if (r.nconcl > 65535) {
        fclc_diag_error(ru->loc, "rule has too many conclusions for the model (at most 65535)");
        ok = false;
      }
      if (!ok) break;
      if (r.numbered) {
        int j = number_seen(s, &numbers, r.number, (int)s->rules.n);
        if (j >= 0) {
          fclc_diag_warning(ru->name.loc, "rule number %u used twice", (unsigned)r.number);
          fclc_diag_note(s->rules.v[j].loc, "the first rule %u is here", (unsigned)r.number);
        }
      }
      VEC_PUSH(s->a, &s->rules, r);
      break;
    }
    default:
      break;
    }
  }
  /* The missing one of AND/OR is the other's De Morgan partner. */
  blk.and_op = FZ_TNORM_MIN;
  blk.or_op = FZ_SNORM_MAX;
  if (and_op) blk.and_op = and_op->op;
  if (or_op) blk.or_op = or_op->op;
  if (and_op && !or_it) blk.or_op = and_op->dual;
  if (or_op && !and_it) blk.and_op = or_op->dual;
  if (and_op && or_op && and_op->dual != or_op->op && or_op->dual != and_op->op) {
    /* jFuzzyLogic sets both from whichever comes last */
    const OpName *last = and_it->loc.first_line > or_it->loc.first_line ||
                                 (and_it->loc.first_line == or_it->loc.first_line &&
                                  and_it->loc.first_column > or_it->loc.first_column)
                             ? and_op
                             : or_op;
    if (JFL) {
      fclc_diag_remark(last == and_op ? and_it->loc : or_it->loc,
                  "AND %s and OR %s are not De Morgan partners: %s %s sets both, to %s and %s, as jFuzzyLogic does "
                  "(--dialect jfuzzylogic)",
                  tnorm_names[blk.and_op], snorm_names[blk.or_op], last == and_op ? "AND" : "OR", last->name,
                  last == and_op ? tnorm_names[and_op->op] : tnorm_names[or_op->dual],
                  last == and_op ? snorm_names[and_op->dual] : snorm_names[or_op->op]);
      if (last == and_op) blk.or_op = and_op->dual;
      else blk.and_op = or_op->dual;
    } else {
      fclc_diag_remark(last == and_op ? and_it->loc : or_it->loc,
                  "AND %s and OR %s are not De Morgan partners; jFuzzyLogic pairs %s with %s (--dialect jfuzzylogic)",
                  tnorm_names[blk.and_op], snorm_names[blk.or_op], last->name,
                  last == and_op ? snorm_names[and_op->dual] : tnorm_names[or_op->dual]);
    }
  }
  if (!act_it) blk.act = FZ_TNORM_MIN;
  blk.nrules = (uint32_t)s->rules.n - blk.first_rule;
  VEC_PUSH(s->a, &s->blocks, blk);
  if (fclc_diag_errors() == s->errors0) check_rule_pairs(s, &s->blocks.v[bi], bi);
}

/* Each output's ACCU: from its DEFUZZIFY, else from the rule blocks that
 * conclude it (which must agree), else MAX. */
static void finish_accu(Sema *s) {
  for (size_t i = 0; i < s->vars.n; i++) {
    SVar *v = &s->vars.v[i];
    if (v->kind != FZ_VAR_OUTPUT) continue;
    bool own = false;
    if (v->accu) {
      int o = accu_op(v->accu->value.s);
      if (o < 0) {
        fclc_diag_error(v->accu->value.loc, "unknown ACCU operator '%s' (MAX, BSUM, NSUM, SUM, ASUM, ...)",
                   v->accu->value.s);
        continue;
      }
      own = true;
      v->accu_v = o;
    }
    const SBlock *from = NULL;
    for (size_t b = 0; b < s->blocks.n; b++) {
      const SBlock *blk = &s->blocks.v[b];
      if (!blk->accu) continue;
      bool concludes = false;
      for (uint32_t r = blk->first_rule; r < blk->first_rule + blk->nrules && !concludes; r++)
        for (uint32_t c = 0; c < s->rules.v[r].nconcl; c++)
          if (s->concls.v[s->rules.v[r].first_concl + c].var == i) concludes = true;
      if (!concludes) continue;
      if (own) {
        fclc_diag_warning(blk->accu->loc, "ACCU for output '%s' is given in both DEFUZZIFY and RULEBLOCK; the DEFUZZIFY one (%s) is used",
                     v->name, snorm_names[v->accu_v]);
        fclc_diag_note(v->accu->loc, "the DEFUZZIFY ACCU is here");
      } else if (from && from->accu_v != blk->accu_v) {
        fclc_diag_error(blk->accu->loc, "conflicting ACCU for output '%s': %s here, %s in an earlier RULEBLOCK", v->name,
                   snorm_names[blk->accu_v], snorm_names[from->accu_v]);
        fclc_diag_note(from->accu->loc, "the earlier ACCU is here");
      } else if (!from) {
        from = blk;
        v->accu_v = blk->accu_v;
      }
    }
    if (!own && !from && JFL) {
      /* jFuzzyLogic's RULEBLOCK accumulates by SUM unless told otherwise */
      v->accu_v = FZ_SNORM_SUM;
      if (v->io && v->method_v != FZ_METHOD_WAVG && v->method_v != FZ_METHOD_WSUM)
        fclc_diag_remark(v->io->name.loc, "no ACCU for output '%s': SUM (unbounded) is used, jFuzzyLogic's default",
                    v->name);
      continue;
    }
    if (!own && !from && v->method_v == FZ_METHOD_COGS) {
      /* COGS accumulates the singletons with ACCU; with none given it is
       * the plain weighted average of every activation, which is what
       * fuzzylite's COGS (WeightedAverage) and jFuzzyLogic's default SUM do */
      v->method_v = FZ_METHOD_WAVG;
    }
    if (!own && !from) {
      v->accu_v = FZ_SNORM_MAX;
      bool mamdani = v->method_v != FZ_METHOD_COGS && v->method_v != FZ_METHOD_WAVG && v->method_v != FZ_METHOD_WSUM;
      if (mamdani && v->io)
        fclc_diag_remark(v->io->name.loc, "no ACCU for output '%s': MAX is used (--dialect jfuzzylogic uses SUM, "
                    "jFuzzyLogic's default)", v->name);
    }
  }
}

static void warn_unused(Sema *s) {
  if (s->rules.n == 0) return;
  for (size_t i = 0; i < s->terms.n; i++)
    if (!s->terms.v[i].used && s->terms.v[i].ok)
      fclc_diag_warning(s->terms.v[i].loc, "term '%s' of %s '%s' is not used by any rule", s->terms.v[i].name,
                   kind_name(s->vars.v[s->terms.v[i].var].kind), s->vars.v[s->terms.v[i].var].name);
  for (size_t i = 0; i < s->vars.n; i++)
    if (s->vars.v[i].kind == FZ_VAR_OUTPUT && !s->vars.v[i].io)
      fclc_diag_warning(s->vars.v[i].loc, "output '%s' has no DEFUZZIFY block", s->vars.v[i].name);
}

/* ---------------------------------------------------------------- 5. the model */

static fz_model *build_model(Sema *s, const char *source) {
  Arena *a = s->a;
  fz_model *m = fclc_arena_alloc(a, sizeof *m);
  if (s->vars.n > 65535 || s->terms.n > 65535 || s->blocks.n > 65535) {
    fclc_diag_error(s->fb->loc, "function block too large for the model (65535 variables, terms, rule blocks)");
    return NULL;
  }
  m->name = s->fb->name.s ? s->fb->name.s : "";
  m->source = source;
  m->dialect = (uint8_t)dialect;
  m->min_degree = FL ? 1e-6 : 0.0; /* fuzzylite fires no rule below its tolerance */
  m->nvars = (uint16_t)s->vars.n;
  m->nterms = (uint16_t)s->terms.n;
  m->nblocks = (uint16_t)s->blocks.n;
  fz_var *vars = fclc_arena_alloc(a, (s->vars.n + 1) * sizeof *vars);
  fz_term *terms = fclc_arena_alloc(a, (s->terms.n + 1) * sizeof *terms);
  uint16_t *ins = fclc_arena_alloc(a, (s->vars.n + 1) * sizeof *ins);
  uint16_t *outs = fclc_arena_alloc(a, (s->vars.n + 1) * sizeof *outs);
  size_t np = 0;
  for (size_t i = 0; i < s->terms.n; i++) np += s->terms.v[i].params.n;
  double *params = fclc_arena_alloc(a, (np + 1) * sizeof *params);
  int16_t *pvar = s->any_param_var ? fclc_arena_alloc(a, (np + 1) * sizeof *pvar) : NULL;
  uint32_t nt = 0, pi = 0;
  for (size_t i = 0; i < s->vars.n; i++) {
    const SVar *sv = &s->vars.v[i];
    fz_var *v = &vars[i];
    v->name = sv->name;
    v->kind = (uint8_t)sv->kind;
    /* neither peer clamps an input to its RANGE */
    v->has_range = sv->has_range && !(sv->kind == FZ_VAR_INPUT && dialect != FZ_DIALECT_IEC);
    v->min = sv->lo;
    v->max = sv->hi;
    v->first_term = (uint16_t)nt;
    v->nterms = (uint16_t)sv->terms.n;
    v->method = (uint8_t)sv->method_v;
    v->accu = (uint8_t)sv->accu_v;
    v->default_kind = (uint8_t)sv->default_kind;
    v->default_value = sv->default_v;
    v->doc = sv->doc;
    if (sv->kind == FZ_VAR_INPUT) ins[m->ninputs++] = (uint16_t)i;
    if (sv->kind == FZ_VAR_OUTPUT) outs[m->noutputs++] = (uint16_t)i;
    /* terms in the variable's order; their indices in code are remapped */
    for (size_t k = 0; k < sv->terms.n; k++) {
      STerm *st = &s->terms.v[sv->terms.v[k]];
      fz_term *t = &terms[nt];
      t->name = st->name;
      t->var = (uint16_t)i;
      t->shape = st->shape;
      t->orig_shape = st->orig;
      /* FZ_JUMP_FIRST only where it changes a value: one model, one spelling */
      double y0, y1;
      t->jump = st->jump == FZ_JUMP_FIRST && step_up(st, &y0, &y1) >= 0 ? FZ_JUMP_FIRST : FZ_JUMP_MAX;
      t->first_param = pi;
      t->nparams = (uint16_t)st->params.n;
      for (size_t q = 0; q < st->params.n; q++, pi++) {
        params[pi] = st->params.v[q].v;
        if (pvar) pvar[pi] = (int16_t)st->params.v[q].var;
      }
      st->var = (int)nt; /* reuse: the term's final index */
      nt++;
    }
  }
  m->nparams = pi;
  fz_code *code = fclc_arena_alloc(a, (s->code.n + 1) * sizeof *code);
  for (size_t i = 0; i < s->code.n; i++) {
    code[i] = s->code.v[i];
    if (code[i].op == FZ_OP_TERM) code[i].term = (uint16_t)s->terms.v[code[i].term].var;
  }
  fz_concl *concls = fclc_arena_alloc(a, (s->concls.n + 1) * sizeof *concls);
  for (size_t i = 0; i < s->concls.n; i++) {
    concls[i] = s->concls.v[i];
    concls[i].term = (uint16_t)s->terms.v[concls[i].term].var;
  }
  fz_block *blocks = fclc_arena_alloc(a, (s->blocks.n + 1) * sizeof *blocks);
  for (size_t i = 0; i < s->blocks.n; i++) {
    const SBlock *sb = &s->blocks.v[i];
    blocks[i].name = sb->name;
    blocks[i].and_op = (uint8_t)sb->and_op;
    blocks[i].or_op = (uint8_t)sb->or_op;
    blocks[i].act = (uint8_t)sb->act;
    blocks[i].first_rule = sb->first_rule;
    blocks[i].nrules = sb->nrules;
  }
  fz_rule *rules = fclc_arena_alloc(a, (s->rules.n + 1) * sizeof *rules);
  for (size_t i = 0; i < s->rules.n; i++) {
    const SRule *sr = &s->rules.v[i];
    rules[i].first_code = sr->first_code;
    rules[i].ncode = sr->ncode;
    rules[i].first_concl = sr->first_concl;
    rules[i].nconcl = (uint16_t)sr->nconcl;
    rules[i].block = (uint16_t)sr->block;
    rules[i].weight = sr->weight;
    rules[i].number = sr->number;
    rules[i].line = (uint32_t)sr->loc.first_line;
  }
  m->vars = vars;
  m->terms = terms;
  m->params = params;
  m->param_var = pvar;
  m->blocks = blocks;
  m->rules = rules;
  m->code = code;
  m->concls = concls;
  m->ncode = (uint32_t)s->code.n;
  m->nconcls = (uint32_t)s->concls.n;
  m->nrules = (uint32_t)s->rules.n;
  m->inputs = ins;
  m->outputs = outs;
  return m;
}

/* Coverage, as warnings: one per rule block with a region no rule fires. */
static void warn_coverage(Sema *s, const fz_model *m) {
  for (unsigned b = 0; b < m->nblocks; b++) {
    Coverage c;
    if (fclc_coverage_block(m, b, &c) != 0 || c.dead == 0) continue;
    char where[512];
    size_t n = 0;
    where[0] = '\0';
    for (unsigned k = 0; k < c.ninputs && n < sizeof where - 80; k++)
      n += (size_t)snprintf(where + n, sizeof where - n, "%s%s in [%g, %g]", k ? ", " : "",
                            m->vars[c.inputs[k]].name, c.lo[0][k], c.hi[0][k]);
    fclc_diag_warning(s->blocks.v[b].loc, "no rule of %s%s%s fires for %s (%s: %llu of %llu %s)",
                 m->blocks[b].name[0] ? "rule block '" : "the rule block", m->blocks[b].name,
                 m->blocks[b].name[0] ? "'" : "", where, c.exact ? "exact" : "sampled",
                 (unsigned long long)c.dead, (unsigned long long)c.cells,
                 c.exact ? (c.cells == 1 ? "cell" : "cells") : (c.cells == 1 ? "sample" : "samples"));
  }
}

static fz_model *sema_fblock(Arena *a, const FBlock *fb, const char *source) {
  Sema s = {0};
  s.a = a;
  s.fb = fb;
  s.errors0 = fclc_diag_errors();
  declare_vars(&s);
  for (ListNode *n = fb->blocks.head; n; n = n->next) {
    const Block *b = n->item;
    if (b->kind == BK_FUZZIFY || b->kind == BK_DEFUZZIFY) read_io_block(&s, b);
    if (b->kind == BK_OPTION) fclc_diag_remark(b->loc, "OPTION block ignored");
  }
  finish_ranges(&s);
  finish_outputs(&s);
  for (ListNode *n = fb->blocks.head; n; n = n->next) {
    const Block *b = n->item;
    if (b->kind != BK_RULEBLOCK) continue;
    /* two with one name: fuzzylite keeps both, jFuzzyLogic (a map by
     * name) only the last, so the file means different things */
    for (ListNode *e = fb->blocks.head; e != n && b->name.s; e = e->next) {
      const Block *f = e->item;
      if (f->kind == BK_RULEBLOCK && f->name.s && strcmp(f->name.s, b->name.s) == 0) {
        fclc_diag_error(b->name.loc, "duplicate RULEBLOCK '%s'", b->name.s);
        fclc_diag_note(f->name.loc, "the first '%s' is here", f->name.s);
        break;
      }
    }
    read_rule_block(&s, b);
  }
  finish_accu(&s);
  if (fclc_diag_errors() != s.errors0) return NULL;
  warn_unused(&s);
  fz_model *m = build_model(&s, source);
  if (m && m->noutputs == 0) /* valid FCL, but there is nothing to evaluate */
    fclc_diag_warning(fb->name.s ? fb->name.loc : fb->loc, m->nvars ? "FUNCTION_BLOCK '%s' has no outputs: it computes nothing"
                                                               : "FUNCTION_BLOCK '%s' is empty: no variables, no rules",
                 m->name);
  if (m) warn_coverage(&s, m);
  return m;
}

int fclc_sema_file(Parser *p, fz_model ***models) {
  int n = 0, errors0 = fclc_diag_errors();
  fz_model **ms = fclc_arena_alloc(p->arena, ((size_t)p->fblocks.n + 1) * sizeof *ms);
  if (p->fblocks.n == 0) {
    Loc none = {0, 0, 0, 0};
    fclc_diag_error(none, "no FUNCTION_BLOCK in the file");
    return -1;
  }
  for (ListNode *fn = p->fblocks.head; fn; fn = fn->next) {
    const FBlock *fb = fn->item;
    for (ListNode *gn = p->fblocks.head; gn != fn; gn = gn->next) {
      const FBlock *g = gn->item;
      if (fb->name.s && g->name.s && strcmp(fb->name.s, g->name.s) == 0) {
        fclc_diag_error(fb->name.loc, "duplicate FUNCTION_BLOCK '%s'", fb->name.s);
        fclc_diag_note(g->name.loc, "the first '%s' is here", g->name.s);
        break;
      }
    }
    fz_model *m = sema_fblock(p->arena, fb, NULL);
    if (m) ms[n++] = m;
    if (fclc_diag_capped()) break;
  }
  *models = ms;
  return fclc_diag_errors() == errors0 ? n : -1;
}
