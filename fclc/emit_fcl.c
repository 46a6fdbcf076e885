/* emit_fcl.c: `--emit fcl`, the model written back as FCL.
 *
 * Two dialects share this printer.  Canonical IEC 61131-7 (--emit fcl) is
 * the normal form a file in any accepted dialect can be brought to: every
 * piecewise-linear term as a point list, ACCU in the RULEBLOCK where the
 * standard puts it, upper-case keywords, `(* *)` comments, explicit
 * parentheses wherever a premise mixes AND and OR.  It re-parses to the same
 * model (tests/be_fcl.sh checks both the arrays and the outputs).  The
 * fuzzylite 6 dialect (emit_fuzzylite.c) is what Debian's fuzzylite imports:
 * lower-case rule keywords, ACCU inside DEFUZZIFY, `//` comments, fuzzylite's
 * shape names, no rule terminators; what it cannot say is an error.
 *
 * Numbers print as the shortest text that reads back to the same double.
 * Names are the model's, which the front end read as FCL identifiers.
 */
#include <math.h>
#include <string.h>
#include "emit.h"
#include "fclc.h"

/* keyword spellings are the front end's (fclc.h) */
#define tnorm_kw(k) fclc_tnorm_name(k)
#define snorm_kw(k) fclc_snorm_name(k)
#define method_kw(k) fclc_method_name(k)
#define hedge_kw(k) fclc_hedge_name(k)

static void num(FILE *f, double v)
{
  char b[64];
  if (v != v)
    fputs("nan", f);
  else {
    emit_num(b, sizeof b, v);
    fputs(b, f);
  }
}

/* parameter i of the model: a number, or the input variable it names */
static void param(FILE *f, const fz_model *m, uint32_t i)
{
  if (m->param_var && m->param_var[i] >= 0)
    fputs(m->vars[m->param_var[i]].name, f);
  else
    num(f, m->params[i]);
}

static int param_is_var(const fz_model *m, const fz_term *t)
{
  for (unsigned i = 0; m->param_var && i < t->nparams; i++)
    if (m->param_var[t->first_param + i] >= 0)
      return 1;
  return 0;
}

/* the written shape a POINTS term came from, when its points still have
 * that shape (an output term clipped to its RANGE may not) */
static int points_pattern(const fz_model *m, const fz_term *t)
{
  const double *p = m->params + t->first_param;
  unsigned n = t->nparams / 2u;
#define Y(i) p[2 * (i) + 1]
#define XX(i) p[2 * (i)]
  switch (t->orig_shape) {
  case FZ_ORIG_TRIANGLE:
    return n == 3 && Y(0) == 0 && Y(1) == 1 && Y(2) == 0 ? FZ_ORIG_TRIANGLE : FZ_ORIG_POINTS;
  case FZ_ORIG_TRAPEZOID:
    return n == 4 && Y(0) == 0 && Y(1) == 1 && Y(2) == 1 && Y(3) == 0 ? FZ_ORIG_TRAPEZOID
                                                                    : FZ_ORIG_POINTS;
  case FZ_ORIG_RECTANGLE:
    return n == 4 && XX(0) == XX(1) && XX(2) == XX(3) && Y(0) == 0 && Y(1) == 1 && Y(2) == 1 &&
                   Y(3) == 0
             ? FZ_ORIG_RECTANGLE
             : FZ_ORIG_POINTS;
  case FZ_ORIG_RAMP:
    return (n == 2 && Y(0) + Y(1) == 1 && (Y(0) == 0 || Y(0) == 1)) || (n == 1 && Y(0) == 0)
             ? FZ_ORIG_RAMP
             : FZ_ORIG_POINTS;
  default:
    return FZ_ORIG_POINTS;
  }
#undef Y
#undef XX
}

/* two points at one x, the second higher */
static int steps_up(const fz_model *m, const fz_term *t)
{
  const double *p = m->params + t->first_param;
  for (unsigned i = 0; i + 3 < t->nparams; i += 2)
    if (!(p[i] < p[i + 2]) && !(p[i] > p[i + 2]) && p[i + 3] > p[i + 1])
      return 1;
  return 0;
}

static void put_points(FILE *f, const fz_model *m, const fz_term *t)
{
  for (unsigned i = 0; i + 1 < t->nparams; i += 2) {
    fputs(i ? " (" : "(", f);
    param(f, m, t->first_param + i);
    fputs(", ", f);
    param(f, m, t->first_param + i + 1);
    fputc(')', f);
  }
}

static void put_params(FILE *f, const fz_model *m, const fz_term *t, const unsigned *order,
                       unsigned n)
{
  for (unsigned i = 0; i < n; i++) {
    fputc(' ', f);
    param(f, m, t->first_param + (order ? order[i] : i));
  }
}

/* TERM name := ...; returns -1 (after a diagnostic) when the dialect has no
 * spelling for the term */
static int put_term(FILE *f, const fz_model *m, const fz_term *t, int fuzzylite, int sugeno)
{
  fprintf(f, "  TERM %s := ", t->name);
  switch (t->shape) {
  case FZ_SHAPE_POINTS: {
    int pat = fuzzylite ? points_pattern(m, t) : FZ_ORIG_POINTS;
    /* the model only keeps FZ_JUMP_FIRST where it changes a value (a step
     * up): an IEC point list is read with the larger value there, and
     * fuzzylite reads a Discrete term with its first value but a Triangle,
     * Trapezoid or Rectangle with the larger */
    if (t->jump == FZ_JUMP_FIRST && (!fuzzylite || pat != FZ_ORIG_POINTS)) {
      if (fuzzylite)
        pat = FZ_ORIG_POINTS;
      else if (m->dialect != FZ_DIALECT_IEC)
        ; /* a point list, read back under the same dialect */
      else {
        fclc_diag_fatal("term '%s' steps up and is read there at its first point (a peer's dialect); IEC FCL "
                   "reads a step at its larger value", t->name);
        return -1;
      }
    }
    /* and a point list read under jFuzzyLogic's or fuzzylite's dialect
     * takes a step up at its first point: where the model reads one at
     * the larger value (a TRIAN or TRAPE of that dialect), only that
     * spelling, which fclc reads in every dialect, keeps it */
    if (!fuzzylite && m->dialect != FZ_DIALECT_IEC && t->jump == FZ_JUMP_MAX && steps_up(m, t)) {
      int orig = points_pattern(m, t);
      static const unsigned o3[] = { 0, 2, 4 }, o4[] = { 0, 2, 4, 6 };
      if (orig != FZ_ORIG_TRIANGLE && orig != FZ_ORIG_TRAPEZOID) {
        fclc_diag_fatal("term '%s' steps up and is read there at its larger value, which a point list "
                        "does not say under --dialect %s", t->name, fclc_dialect_name(m->dialect));
        return -1;
      }
      fputs(orig == FZ_ORIG_TRIANGLE ? "TRIAN" : "TRAPE", f);
      put_params(f, m, t, orig == FZ_ORIG_TRIANGLE ? o3 : o4, orig == FZ_ORIG_TRIANGLE ? 3 : 4);
      break;
    }
    const double *p = m->params + t->first_param;
    if (pat == FZ_ORIG_TRIANGLE) {
      static const unsigned o[] = { 0, 2, 4 };
      fputs("Triangle", f);
      put_params(f, m, t, o, 3);
    } else if (pat == FZ_ORIG_TRAPEZOID || pat == FZ_ORIG_RECTANGLE) {
      static const unsigned o4[] = { 0, 2, 4, 6 }, o2[] = { 0, 4 };
      fputs(pat == FZ_ORIG_TRAPEZOID ? "Trapezoid" : "Rectangle", f);
      put_params(f, m, t, pat == FZ_ORIG_TRAPEZOID ? o4 : o2, pat == FZ_ORIG_TRAPEZOID ? 4 : 2);
    } else if (pat == FZ_ORIG_RAMP) {
      /* rising (s,0)(e,1) is Ramp s e; falling (e,1)(s,0) is Ramp s e with s > e */
      static const unsigned up[] = { 0, 2 }, down[] = { 2, 0 }, one[] = { 0, 0 };
      fputs("Ramp", f);
      put_params(f, m, t, t->nparams == 2 ? one : p[1] == 0 ? up : down, 2);
    } else {
      put_points(f, m, t);
    }
    break;
  }
  case FZ_SHAPE_SINGLETON:
    if (fuzzylite) {
      if (!sugeno) {
        fclc_diag_fatal("fuzzylite has no singleton term for %s term '%s'",
                   m->vars[t->var].kind == FZ_VAR_INPUT ? "input" : "Mamdani output", t->name);
        return -1;
      }
      fputs("Constant ", f);
    }
    param(f, m, t->first_param);
    break;
  case FZ_SHAPE_SINGLETONS:
    if (fuzzylite) {
      fclc_diag_fatal("fuzzylite has no SINGLETONS term ('%s')", t->name);
      return -1;
    }
    fputs("SINGLETONS ", f);
    put_points(f, m, t);
    break;
  case FZ_SHAPE_DSIGMOID: {
    /* jFuzzyLogic's DSIGM gain1 center1 gain2 center2 (max(0, a - b)) */
    static const unsigned o[] = { 1, 0, 2, 3 };
    if (fuzzylite) {
      fclc_diag_fatal("fuzzylite has no DSIGM term ('%s'; its SigmoidDifference is |a - b|)", t->name);
      return -1;
    }
    fputs("DSIGM", f);
    put_params(f, m, t, o, 4);
    break;
  }
  case FZ_SHAPE_FUNCTION: {
    char fn[1024];
    if (!fclc_function_text(m, t, fn, sizeof fn, fuzzylite != 0)) {
      fclc_diag_fatal("FUNCTION term '%s' cannot be written back", t->name);
      return -1;
    }
    fprintf(f, "%s %s", fuzzylite ? "Function" : "FUNCTION", fn);
    break;
  }
  default:
    if (t->shape >= FZ_SHAPE_COUNT) {
      fclc_diag_fatal("term '%s' has an unknown shape", t->name);
      return -1;
    }
    fputs(fclc_shape_name(t->shape), f);
    put_params(f, m, t, NULL, t->nparams);
    break;
  }
  fputs(";\n", f);
  return 0;
}

/* ---------------------------------------------------------------- rules */

/* A premise as a tree, rebuilt from the postfix code. */
typedef struct node {
  const fz_code *c;
  struct node *l, *r;
} node;

static node *tree(const fz_model *m, const fz_rule *r)
{
  node **st = emit_alloc(sizeof *st * (r->ncode + 1));
  unsigned sp = 0;
  for (unsigned i = 0; i < r->ncode; i++) {
    node *n = emit_alloc(sizeof *n);
    n->c = &m->code[r->first_code + i];
    if (n->c->op == FZ_OP_NOT && sp >= 1)
      n->l = st[--sp];
    else if ((n->c->op == FZ_OP_AND || n->c->op == FZ_OP_OR) && sp >= 2) {
      n->r = st[--sp];
      n->l = st[--sp];
    } else if (n->c->op != FZ_OP_TERM)
      return NULL;
    st[sp++] = n;
  }
  return sp == 1 ? st[0] : NULL;
}

typedef struct {
  FILE *f;
  const fz_model *m;
  int fuzzylite;
  unsigned rule;
  const char *const *notes;
} rctx;

static void put_is(rctx *x, unsigned var, unsigned term, unsigned nh, const uint8_t *h)
{
  const fz_model *m = x->m;
  fprintf(x->f, "%s %s ", m->vars[var].name, x->fuzzylite ? "is" : "IS");
  /* hedges are stored innermost first; written outermost first */
  for (unsigned k = nh; k-- > 0;)
    fprintf(x->f, "%s ", h[k] == FZ_HEDGE_NOT && !x->fuzzylite ? "NOT" : hedge_kw(h[k]));
  fputs(m->terms[term].name, x->f);
}

/* infix with parentheses around any operand whose operator differs from
 * its parent's, and around a right operand of the same operator, so the
 * parser rebuilds exactly this tree */
static int put_cond(rctx *x, const node *n, int paren)
{
  const fz_code *c = n->c;
  if (c->op == FZ_OP_TERM) {
    put_is(x, c->var, c->term, c->nhedges, c->hedges);
    return 0;
  }
  if (c->op == FZ_OP_NOT) {
    if (x->fuzzylite) {
      fclc_diag_fatal("rule %u: fuzzylite cannot negate a compound premise", x->rule);
      return -1;
    }
    fputs("NOT ", x->f);
    return put_cond(x, n->l, n->l->c->op != FZ_OP_TERM);
  }
  const char *kw = c->op == FZ_OP_AND ? (x->fuzzylite ? "and" : "AND") : (x->fuzzylite ? "or" : "OR");
  if (paren)
    fputc('(', x->f);
  if (put_cond(x, n->l, n->l->c->op != FZ_OP_TERM && n->l->c->op != c->op) != 0)
    return -1;
  fprintf(x->f, " %s ", kw);
  if (put_cond(x, n->r, n->r->c->op != FZ_OP_TERM) != 0)
    return -1;
  if (paren)
    fputc(')', x->f);
  return 0;
}

static int put_rule(rctx *x, const fz_rule *r, unsigned index)
{
  const fz_model *m = x->m;
  node *t = tree(m, r);
  x->rule = r->number ? r->number : index + 1;
  if (x->notes && x->notes[index])
    fprintf(x->f, x->fuzzylite ? "  // %s\n" : "  (* %s *)\n", x->notes[index]);
  if (!t) {
    fclc_diag_fatal("rule %u has a malformed premise", x->rule);
    return -1;
  }
  fprintf(x->f, "  RULE %u : %s ", x->rule, x->fuzzylite ? "if" : "IF");
  if (put_cond(x, t, 0) != 0)
    return -1;
  fputs(x->fuzzylite ? " then " : " THEN ", x->f);
  for (unsigned k = 0; k < r->nconcl; k++) {
    const fz_concl *c = &m->concls[r->first_concl + k];
    if (k)
      fputs(x->fuzzylite ? " and " : ", ", x->f);
    put_is(x, c->var, c->term, c->nhedges, c->hedges);
  }
  if (r->weight != 1) {
    fputs(x->fuzzylite ? " with " : " WITH ", x->f);
    num(x->f, r->weight);
  }
  fputs(x->fuzzylite ? "\n" : ";\n", x->f);
  return 0;
}

/* ---------------------------------------------------------------- blocks */

static int concludes(const fz_model *m, const fz_block *b, unsigned var)
{
  for (uint32_t r = b->first_rule; r < b->first_rule + b->nrules; r++)
    for (unsigned k = 0; k < m->rules[r].nconcl; k++)
      if (m->concls[m->rules[r].first_concl + k].var == var)
        return 1;
  return 0;
}

/* the ACCU every output concluded by block b shares, or -1 */
static int block_accu(const fz_model *m, const fz_block *b)
{
  int a = -1;
  for (unsigned v = 0; v < m->nvars; v++) {
    if (m->vars[v].kind == FZ_VAR_INPUT || !concludes(m, b, v))
      continue;
    if (a >= 0 && a != m->vars[v].accu)
      return -1;
    a = m->vars[v].accu;
  }
  return a;
}

/* fuzzylite needs a range to integrate over, so a variable without RANGE
 * is given the one estimated from its terms, where that is a range fclc
 * reads back as the same model: finite, not one point, holding the
 * DEFAULT.  Otherwise it has none, as in the model (fuzzylite's own
 * default is -inf .. inf, which it writes and fclc does not read). */
static int stated_range(const fz_var *v, int fuzzylite)
{
  if (v->has_range)
    return 1;
  if (!fuzzylite || !isfinite(v->min) || !isfinite(v->max) || !(v->min < v->max))
    return 0;
  if (v->kind == FZ_VAR_OUTPUT && v->default_kind != FZ_DEFAULT_NAN && !isnan(v->default_value) &&
      (v->default_value < v->min || v->default_value > v->max))
    return 0;
  return 1;
}

static void put_range(FILE *f, const fz_var *v)
{
  fputs("  RANGE := (", f);
  num(f, v->min);
  fputs(" .. ", f);
  num(f, v->max);
  fputs(");\n", f);
}

/* Whether some rule concludes term t. */
static int concluded(const fz_model *m, unsigned t)
{
  for (unsigned c = 0; c < m->nconcls; c++)
    if (m->concls[c].term == t)
      return 1;
  return 0;
}

/* The values a COGS term can take over the inputs' ranges: a constant's
 * value, or a Linear term's by interval arithmetic; 0 when not known
 * (Function terms, inputs without a finite range). */
static int value_bounds(const fz_model *m, const fz_term *t, double *lo, double *hi)
{
  const double *p = m->params + t->first_param;
  if (t->shape == FZ_SHAPE_SINGLETON || t->shape == FZ_SHAPE_CONSTANT) {
    *lo = *hi = p[0];
    return 1;
  }
  if (t->shape != FZ_SHAPE_LINEAR || param_is_var(m, t))
    return 0;
  *lo = *hi = t->nparams > m->ninputs ? p[t->nparams - 1] : 0.0;
  for (unsigned k = 0; k < t->nparams && k < m->ninputs; k++) {
    const fz_var *x = &m->vars[m->inputs[k]];
    if (!isfinite(x->min) || !isfinite(x->max))
      return 0;
    double a = p[k] * x->min, b = p[k] * x->max;
    *lo += a < b ? a : b;
    *hi += a < b ? b : a;
  }
  return isfinite(*lo) && isfinite(*hi);
}

int emit_fcl_dialect(const fz_model *m, const emit_opts *o, FILE *f, int fuzzylite)
{
  if (fuzzylite) {
    for (unsigned v = 0; v < m->nvars; v++)
      if (m->vars[v].kind == FZ_VAR_LOCAL) {
        fclc_diag_fatal("fuzzylite has no intermediate (VAR) variables ('%s')", m->vars[v].name);
        return -1;
      }
    for (unsigned t = 0; t < m->nterms; t++)
      if (param_is_var(m, &m->terms[t])) {
        fclc_diag_fatal("fuzzylite terms cannot take a variable as a parameter ('%s')", m->terms[t].name);
        return -1;
      }
    /* fuzzylite's COGS is a weighted average of every activation; the
     * model's COGS first accumulates the activations of a term with ACCU,
     * which differs as soon as a term is concluded twice */
    unsigned *uses = emit_alloc(sizeof *uses * (m->nterms + 1u));
    for (unsigned c = 0; c < m->nconcls; c++)
      if (m->vars[m->concls[c].var].method == FZ_METHOD_COGS && m->vars[m->concls[c].var].accu != FZ_SNORM_SUM &&
          ++uses[m->concls[c].term] > 1) {
        fclc_diag_fatal("output '%s': fuzzylite's COGS does not accumulate the activations of term '%s' "
                   "(concluded by several rules)",
                   m->vars[m->concls[c].var].name, m->terms[m->concls[c].term].name);
        return -1;
      }
    /* the model drops a value outside the output's RANGE (as it clips any
     * term to it); fuzzylite's weighted average keeps every value */
    for (unsigned t = 0; t < m->nterms; t++) {
      const fz_term *a = &m->terms[t];
      const fz_var *y = &m->vars[a->var];
      if (!uses[t] && !(y->method == FZ_METHOD_COGS && y->accu == FZ_SNORM_SUM && concluded(m, t)))
        continue;
      double lo, hi;
      if (!isfinite(y->min) && !isfinite(y->max))
        continue;
      if (!value_bounds(m, a, &lo, &hi) || lo < y->min || hi > y->max) {
        fclc_diag_fatal("output '%s': term '%s' %s outside the RANGE [%g, %g], where the model drops it and "
                        "fuzzylite's COGS does not", y->name, a->name,
                        value_bounds(m, a, &lo, &hi) ? "takes values" : "may take values", y->min, y->max);
        return -1;
      }
    }
    /* nor those of two terms whose values meet: equal constants, or values
     * that move with the inputs (Linear, Function, Tsukamoto), which the
     * model accumulates with ACCU wherever they are equal; under ACCU SUM
     * that is fuzzylite's sum of every activation */
    for (unsigned t = 0; t < m->nterms; t++)
      for (unsigned u = t + 1; uses[t] && u < m->nterms; u++) {
        if (!uses[u] || m->terms[u].var != m->terms[t].var)
          continue;
        const fz_term *a = &m->terms[t], *b = &m->terms[u];
        int ca = a->shape == FZ_SHAPE_SINGLETON || a->shape == FZ_SHAPE_CONSTANT;
        int cb = b->shape == FZ_SHAPE_SINGLETON || b->shape == FZ_SHAPE_CONSTANT;
        double va = m->params[a->first_param], vb = m->params[b->first_param];
        if (ca && cb && (va < vb || va > vb))
          continue;
        fclc_diag_fatal("output '%s': terms '%s' and '%s' %s, where the model accumulates their activations "
                        "with ACCU %s and fuzzylite's COGS counts each (ACCU SUM would agree)",
                        m->vars[a->var].name, a->name, b->name, ca && cb ? "have one value" : "may take one value",
                        fclc_snorm_name(m->vars[a->var].accu));
        return -1;
      }
  }
  if (o->banner)
    fputs(o->banner, f);
  else
    emit_banner(f, o, fuzzylite ? "//" : "(*", fuzzylite ? "" : " *)");
  fprintf(f, "\nFUNCTION_BLOCK %s\n", m->name ? m->name : "");
  static const char *const kinds[] = { "VAR_INPUT", "VAR_OUTPUT", "VAR" };
  for (int kind = FZ_VAR_INPUT; kind <= FZ_VAR_LOCAL; kind++) {
    int any = 0;
    for (unsigned v = 0; v < m->nvars; v++)
      if (m->vars[v].kind == kind) {
        if (!any)
          fprintf(f, "\n%s\n", kinds[kind]);
        any = 1;
        fprintf(f, "  %s : REAL;", m->vars[v].name);
        /* the comment that followed the declaration (canonical FCL only:
         * fuzzylite reads no comments there); no "*)" can end it early */
        if (!fuzzylite && m->vars[v].doc) {
          int space = 0;
          fputs(" (*", f);
          for (const char *d = m->vars[v].doc; *d; d++) {
            if ((unsigned char)*d <= ' ') {
              space = 1;
              continue;
            }
            if (space || (*d == ')' && d > m->vars[v].doc && d[-1] == '*') || d == m->vars[v].doc)
              fputc(' ', f);
            space = 0;
            fputc(*d, f);
          }
          fputs(" *)", f);
        }
        fputc('\n', f);
      }
    if (any)
      fputs("END_VAR\n", f);
  }

  int *bacc = emit_alloc(sizeof *bacc * (m->nblocks + 1u));
  for (unsigned b = 0; b < m->nblocks; b++)
    bacc[b] = fuzzylite ? -1 : block_accu(m, &m->blocks[b]);

  for (unsigned v = 0; v < m->nvars; v++) {
    const fz_var *x = &m->vars[v];
    if (x->kind != FZ_VAR_INPUT)
      continue;
    fprintf(f, "\nFUZZIFY %s\n", x->name);
    if (stated_range(x, fuzzylite))
      put_range(f, x);
    for (unsigned t = x->first_term; t < x->first_term + x->nterms; t++)
      if (put_term(f, m, &m->terms[t], fuzzylite, 0) != 0)
        return -1;
    fputs("END_FUZZIFY\n", f);
  }
  for (unsigned v = 0; v < m->nvars; v++) {
    const fz_var *x = &m->vars[v];
    if (x->kind == FZ_VAR_INPUT)
      continue;
    int sugeno = x->method == FZ_METHOD_COGS || x->method == FZ_METHOD_WAVG ||
                 x->method == FZ_METHOD_WSUM;
    fprintf(f, "\nDEFUZZIFY %s\n", x->name);
    if (stated_range(x, fuzzylite))
      put_range(f, x);
    for (unsigned t = x->first_term; t < x->first_term + x->nterms; t++)
      if (put_term(f, m, &m->terms[t], fuzzylite, sugeno) != 0)
        return -1;
    const char *meth = x->method < FZ_METHOD_COUNT ? method_kw(x->method) : "COG";
    /* COGS over values that are not fixed singletons reads back as COGF */
    for (unsigned t = x->first_term; !fuzzylite && x->method == FZ_METHOD_COGS &&
                                     t < x->first_term + x->nterms; t++)
      if (m->terms[t].shape != FZ_SHAPE_SINGLETON && m->terms[t].shape != FZ_SHAPE_SINGLETONS)
        meth = "COGF";
    if (fuzzylite && x->method == FZ_METHOD_WAVG)
      meth = "COGS";
    else if (fuzzylite && x->method == FZ_METHOD_WSUM)
      meth = "COGSS";
    fprintf(f, "  METHOD : %s;\n", meth);
    /* ACCU here unless a rule block that concludes this output states it */
    int covered = 0;
    for (unsigned b = 0; b < m->nblocks; b++)
      covered |= bacc[b] >= 0 && concludes(m, &m->blocks[b], v);
    /* fuzzylite's weighted average and sum take every activation as it is */
    if (!covered && !(fuzzylite && (x->method == FZ_METHOD_WAVG || x->method == FZ_METHOD_WSUM)))
      fprintf(f, "  ACCU : %s;\n", fuzzylite && x->accu == FZ_SNORM_SUM ? "UnboundedSum" : snorm_kw(x->accu));
    fputs("  DEFAULT := ", f);
    if (x->default_kind == FZ_DEFAULT_NAN)
      fputs("nan", f);
    else if (x->default_kind == FZ_DEFAULT_NC)
      fputs(fuzzylite ? "nan | NC" : "NC", f);
    else
      num(f, x->default_value);
    fputs(";\n", f);
    fputs("END_DEFUZZIFY\n", f);
  }

  rctx rc = { f, m, fuzzylite, 0, o->rule_notes };
  for (unsigned b = 0; b < m->nblocks; b++) {
    const fz_block *blk = &m->blocks[b];
    fprintf(f, "\nRULEBLOCK %s\n", blk->name ? blk->name : "");
    fprintf(f, "  AND : %s;\n  OR : %s;\n  ACT : %s;\n", tnorm_kw(blk->and_op),
            snorm_kw(blk->or_op), tnorm_kw(blk->act));
    if (bacc[b] >= 0)
      fprintf(f, "  ACCU : %s;\n", snorm_kw(bacc[b]));
    for (uint32_t r = blk->first_rule; r < blk->first_rule + blk->nrules; r++)
      if (put_rule(&rc, &m->rules[r], r) != 0)
        return -1;
    fputs("END_RULEBLOCK\n", f);
  }
  fputs("\nEND_FUNCTION_BLOCK\n", f);
  return 0;
}

int emit_fcl(const fz_model *m, const emit_opts *o, FILE *c, FILE *h)
{
  (void)h;
  return emit_fcl_dialect(m, o, c, 0);
}
