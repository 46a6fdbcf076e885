/* emit_plan.c: decides whether a model fits the fast path and precomputes it.
 *
 * The fast path is what makes compiled FLmRB cheap: with singleton inputs and
 * piecewise-linear terms, each input's range splits at the union of its
 * terms' breakpoints into cells (each breakpoint is a cell of its own, then
 * the open interval up to the next), and on a cell every term is either zero
 * or one straight line.  Finding an input's cell (a search over the sorted
 * breakpoints) therefore yields its few nonzero terms without evaluating the
 * others, and only the rules whose premises name those terms can fire: at
 * most prod(maxact[i]) of them, 2^n when each input's terms overlap pairwise.
 * Rules are found through a dense index when each rule names every input once
 * (a grid, like FLmRB's 770), else through lists keyed by one premise term.
 *
 * Output terms are cut the same way into segments, on which every clipped
 * consequent is linear, so the centroid of the aggregate is integrated
 * exactly from breakpoints, as the reference evaluator does.
 *
 * A model outside the subset is not an error: plan.fast = 0 and plan.why says
 * why, and the back ends print the general path instead.
 */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include "emit.h"
#include "fclc.h"

/* The largest |x| of a range or point the fast path takes. */
#define FAST_MAX_X 1e100

static int not_fast(plan *p, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(p->why, sizeof p->why, fmt, ap);
  va_end(ap);
  p->fast = 0;
  return 0;
}

/* ---- piecewise-linear term values at compile time (fz_model.h POINTS) ---- */

typedef struct {
  const double *v;         /* x0 y0 x1 y1 ...                               */
  unsigned n;              /* points                                         */
  unsigned jump;           /* fz_jump: the value at a vertical step          */
} pts;

static pts term_pts(const fz_model *m, unsigned t)
{
  pts q = { m->params + m->terms[t].first_param, m->terms[t].nparams / 2u, m->terms[t].jump };
  return q;
}

#define PX(q, i) ((q).v[2 * (i)])
#define PY(q, i) ((q).v[2 * (i) + 1])

/* value exactly at x: at a vertical step the first y listed at x or the
 * largest, as the term's jump says (fz_model.h) */
static double pts_at(pts q, double x)
{
  if (x < PX(q, 0))
    return PY(q, 0);
  if (x > PX(q, q.n - 1))
    return PY(q, q.n - 1);
  double best = -1;
  for (unsigned i = 0; i < q.n; i++)
    if (PX(q, i) == x && (PY(q, i) > best || (q.jump == FZ_JUMP_FIRST && best < 0)))
      best = q.jump == FZ_JUMP_FIRST && best >= 0 ? best : PY(q, i);
  if (best >= 0)
    return best;
  for (unsigned i = 0; i + 1 < q.n; i++)
    if (PX(q, i) < x && x < PX(q, i + 1))
      return PY(q, i) + (x - PX(q, i)) * (PY(q, i + 1) - PY(q, i)) / (PX(q, i + 1) - PX(q, i));
  return 0;
}

/* the line a term follows on the open interval (a, b), a < b, no point of the
 * term strictly inside: its value at a (right limit) and at b (left limit) */
static void pts_line(pts q, double a, double b, double *ya, double *yb)
{
  if (b <= PX(q, 0)) {
    *ya = *yb = PY(q, 0);
    return;
  }
  if (a >= PX(q, q.n - 1)) {
    *ya = *yb = PY(q, q.n - 1);
    return;
  }
  /* the segment (x[i], x[i+1]) holding (a, b): x[i] <= a, b <= x[i+1] */
  unsigned i = 0;
  while (i + 1 < q.n && PX(q, i + 1) <= a)
    i++;
  double x0 = PX(q, i), y0 = PY(q, i), x1 = PX(q, i + 1), y1 = PY(q, i + 1);
  if (x1 == x0) {
    *ya = *yb = y1;
    return;
  }
  *ya = a == x0 ? y0 : y0 + (a - x0) * (y1 - y0) / (x1 - x0);
  *yb = b == x1 ? y1 : y0 + (b - x0) * (y1 - y0) / (x1 - x0);
}

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* sorted distinct breakpoints of terms first..first+n-1 inside [lo, hi],
 * with lo and hi themselves */
static unsigned breakpoints(const fz_model *m, unsigned first, unsigned n, double lo,
                            double hi, double **out)
{
  unsigned cap = 2;
  for (unsigned t = first; t < first + n; t++)
    cap += m->terms[t].nparams / 2u;
  double *b = emit_alloc(sizeof *b * cap);
  unsigned nb = 0;
  b[nb++] = lo;
  b[nb++] = hi;
  for (unsigned t = first; t < first + n; t++) {
    pts q = term_pts(m, t);
    for (unsigned i = 0; i < q.n; i++)
      if (PX(q, i) > lo && PX(q, i) < hi)
        b[nb++] = PX(q, i);
  }
  qsort(b, nb, sizeof *b, cmp_double);
  unsigned k = 0;
  for (unsigned i = 0; i < nb; i++)
    if (k == 0 || b[i] != b[k - 1])
      b[k++] = b[i];
  *out = b;
  return k;
}

static int points_ok(const fz_model *m, unsigned t, plan *p, const char *what)
{
  const fz_term *tm = &m->terms[t];
  if (tm->shape != FZ_SHAPE_POINTS)
    return not_fast(p, "%s term '%s' of '%s' is %s, not piecewise linear", what, tm->name,
                    m->vars[tm->var].name, fclc_shape_name(tm->shape));
  if (tm->nparams < 2 || tm->nparams % 2)
    return not_fast(p, "%s term '%s' has no points", what, tm->name);
  if (m->param_var)
    for (unsigned i = 0; i < tm->nparams; i++)
      if (m->param_var[tm->first_param + i] >= 0)
        return not_fast(p, "%s term '%s' has a point given by a variable", what, tm->name);
  pts q = term_pts(m, t);
  for (unsigned i = 0; i < q.n; i++) {
    if (!isfinite(PX(q, i)) || !(PY(q, i) >= 0 && PY(q, i) <= 1))
      return not_fast(p, "%s term '%s' has an unusual point", what, tm->name);
    /* three points at one x make a spike the cells could not represent */
    if (i >= 2 && PX(q, i) == PX(q, i - 2))
      return not_fast(p, "%s term '%s' has three points at one x", what, tm->name);
  }
  return 1;
}

/* Input cells.  Without a RANGE the reference does not clamp, but every term
 * is constant left of its first point and right of its last, so clamping to
 * bounds just outside all the points changes no membership. */
static void plan_input(const fz_model *m, const fz_var *v, plan_in *pi)
{
  double lo = v->min, hi = v->max;
  if (!v->has_range) {
    for (unsigned t = v->first_term; t < v->first_term + v->nterms; t++) {
      pts q = term_pts(m, t);
      if (PX(q, 0) < lo)
        lo = PX(q, 0);
      if (PX(q, q.n - 1) > hi)
        hi = PX(q, q.n - 1);
    }
    lo -= 1 + fabs(lo);
    hi += 1 + fabs(hi);
  }
  pi->nbrk = breakpoints(m, v->first_term, v->nterms, lo, hi, &pi->brk);
  unsigned ncell = 2 * pi->nbrk - 1;
  pi->cell = emit_alloc(sizeof *pi->cell * (ncell + 1));
  pi->cand = emit_alloc(sizeof *pi->cand * ncell * v->nterms);
  unsigned nc = 0;
  pi->maxact = 1;
  for (unsigned c = 0; c < ncell; c++) {
    unsigned k = c / 2, start = nc;
    pi->cell[c] = nc;
    for (unsigned t = 0; t < v->nterms; t++) {
      pts q = term_pts(m, v->first_term + t);
      double y, slope = 0, ya, yb;
      if (c % 2 == 0) {
        y = pts_at(q, pi->brk[k]);
        if (!(y > 0))
          continue;
      } else {
        double a = pi->brk[k], b = pi->brk[k + 1];
        pts_line(q, a, b, &ya, &yb);
        if (!(ya > 0 || yb > 0))
          continue;
        y = ya;
        slope = (yb - ya) / (b - a);
      }
      pi->cand[nc].term = (uint16_t)t;
      pi->cand[nc].y = y;
      pi->cand[nc].slope = slope;
      nc++;
    }
    if (nc - start > pi->maxact)
      pi->maxact = nc - start;
  }
  pi->cell[ncell] = nc;
}

static void plan_output(const fz_model *m, const fz_var *v, plan_out *po)
{
  double *b;
  unsigned nb = breakpoints(m, v->first_term, v->nterms, v->min, v->max, &b);
  po->p = b;
  po->nseg = nb - 1;
  po->seg = emit_alloc(sizeof *po->seg * nb);
  po->sc = emit_alloc(sizeof *po->sc * (nb - 1) * v->nterms + 1);
  unsigned nc = 0;
  po->maxseg = 1;
  for (unsigned j = 0; j + 1 < nb; j++) {
    po->seg[j] = nc;
    for (unsigned t = 0; t < v->nterms; t++) {
      double ya, yb;
      pts_line(term_pts(m, v->first_term + t), b[j], b[j + 1], &ya, &yb);
      if (!(ya > 0 || yb > 0))
        continue;
      po->sc[nc].term = (uint16_t)t;
      po->sc[nc].ya = ya;
      po->sc[nc].yb = yb;
      nc++;
    }
    if (nc - po->seg[j] > po->maxseg)
      po->maxseg = nc - po->seg[j];
  }
  po->seg[nb - 1] = nc;
}

/* premise `a AND b AND ...` in postfix: terms and ANDs only, well formed */
static int plan_premise(const fz_model *m, const fz_rule *r, const int *in_index,
                        plan_rule *pr, plan *p)
{
  int depth = 0;
  pr->pin = emit_alloc(sizeof *pr->pin * (r->ncode + 1));
  pr->pterm = emit_alloc(sizeof *pr->pterm * (r->ncode + 1));
  for (unsigned i = 0; i < r->ncode; i++) {
    const fz_code *c = &m->code[r->first_code + i];
    if (c->op == FZ_OP_TERM) {
      if (c->nhedges)
        return not_fast(p, "rule %u uses the hedge '%s'", (unsigned)r->number,
                        fclc_hedge_name(c->hedges[0]));
      int ii = in_index[c->var];
      if (ii < 0)
        return not_fast(p, "rule %u tests a variable that is not an input", (unsigned)r->number);
      pr->pin[pr->nprem] = (uint16_t)ii;
      pr->pterm[pr->nprem] = (uint16_t)(c->term - m->vars[c->var].first_term);
      pr->nprem++;
      depth++;
    } else if (c->op == FZ_OP_AND && depth >= 2) {
      depth--;
    } else {
      return not_fast(p, "rule %u uses %s", (unsigned)r->number,
                      c->op == FZ_OP_OR ? "OR" : c->op == FZ_OP_NOT ? "NOT" : "a bad premise");
    }
  }
  if (depth != 1)
    return not_fast(p, "rule %u has a malformed premise", (unsigned)r->number);
  return 1;
}

static int plan_rules(const fz_model *m, plan *p)
{
  int *in_index = emit_alloc(sizeof *in_index * m->nvars);
  int *out_index = emit_alloc(sizeof *out_index * m->nvars);
  for (unsigned v = 0; v < m->nvars; v++)
    in_index[v] = out_index[v] = -1;
  for (unsigned i = 0; i < m->ninputs; i++)
    in_index[m->inputs[i]] = (int)i;
  for (unsigned o = 0; o < m->noutputs; o++)
    out_index[m->outputs[o]] = (int)o;

  p->nrules = m->nrules;
  p->rules = emit_alloc(sizeof *p->rules * (m->nrules + 1));
  for (unsigned r = 0; r < m->nrules; r++) {
    const fz_rule *fr = &m->rules[r];
    plan_rule *pr = &p->rules[r];
    if (!plan_premise(m, fr, in_index, pr, p))
      return 0;
    if (!(fr->weight >= 0 && fr->weight <= 1))
      return not_fast(p, "rule %u has a weight outside [0, 1]", (unsigned)fr->number);
    pr->weight = fr->weight;
    if (fr->weight != 1)
      p->weighted = 1;
    pr->cout = emit_alloc(sizeof *pr->cout * (fr->nconcl + 1u));
    pr->cterm = emit_alloc(sizeof *pr->cterm * (fr->nconcl + 1u));
    for (unsigned k = 0; k < fr->nconcl; k++) {
      const fz_concl *c = &m->concls[fr->first_concl + k];
      if (c->nhedges)
        return not_fast(p, "rule %u has a hedge in its conclusion", (unsigned)fr->number);
      if (out_index[c->var] < 0)
        return not_fast(p, "rule %u concludes a variable that is not an output",
                        (unsigned)fr->number);
      pr->cout[k] = (uint16_t)out_index[c->var];
      pr->cterm[k] = (uint16_t)(c->term - m->vars[c->var].first_term);
    }
    pr->nconcl = fr->nconcl;
  }
  return 1;
}

/* Dense index: every rule names every input exactly once, no combination
 * twice, at most one conclusion per output, and the grid is not mostly
 * empty.  Missing combinations conclude nothing (gconcl = gnone). */
static void plan_grid(const fz_model *m, plan *p)
{
  unsigned long n = 1;
  p->stride = emit_alloc(sizeof *p->stride * (p->nin + 1));
  for (unsigned i = p->nin; i-- > 0;) {
    p->stride[i] = n;
    n *= m->vars[m->inputs[i]].nterms;
    if (n > (1ul << 22) || n > 4ul * m->nrules + 64)
      return;
  }
  p->ncombo = n;
  p->gnone = 0;
  for (unsigned o = 0; o < p->nout; o++)
    if (m->vars[m->outputs[o]].nterms > p->gnone)
      p->gnone = m->vars[m->outputs[o]].nterms;
  uint16_t *g = emit_alloc(sizeof *g * n * p->nout);
  double *w = emit_alloc(sizeof *w * n);
  unsigned char *seen = emit_alloc(n);
  for (unsigned long c = 0; c < n * p->nout; c++)
    g[c] = p->gnone;
  for (unsigned r = 0; r < p->nrules; r++) {
    const plan_rule *pr = &p->rules[r];
    if (pr->nprem != p->nin)
      return;
    unsigned long combo = 0;
    unsigned long mask = 0;
    for (unsigned k = 0; k < pr->nprem; k++) {
      if (mask & (1ul << pr->pin[k]) || p->nin > 8 * sizeof mask - 1)
        return;
      mask |= 1ul << pr->pin[k];
      combo += pr->pterm[k] * p->stride[pr->pin[k]];
    }
    if (seen[combo])
      return;
    seen[combo] = 1;
    w[combo] = pr->weight;
    for (unsigned k = 0; k < pr->nconcl; k++) {
      uint16_t *slot = &g[combo * p->nout + pr->cout[k]];
      if (*slot != p->gnone)
        return;
      *slot = pr->cterm[k];
    }
  }
  p->gconcl = g;
  p->gweight = w;
  p->grid = 1;
}

static void plan_lists(const fz_model *m, plan *p)
{
  p->term_off = emit_alloc(sizeof *p->term_off * (p->nin + 1));
  unsigned tot = 0;
  for (unsigned i = 0; i < p->nin; i++) {
    p->term_off[i] = tot;
    tot += m->vars[m->inputs[i]].nterms;
  }
  p->term_off[p->nin] = tot;
  p->nterm_in = tot;
  p->afirst = emit_alloc(sizeof *p->afirst * (tot + 1));
  p->arule = emit_alloc(sizeof *p->arule * (p->nrules + 1));
  unsigned *count = emit_alloc(sizeof *count * (tot + 1));
  for (unsigned r = 0; r < p->nrules; r++)
    count[p->term_off[p->rules[r].pin[0]] + p->rules[r].pterm[0]]++;
  unsigned acc = 0;
  for (unsigned t = 0; t < tot; t++) {
    p->afirst[t] = acc;
    acc += count[t];
    count[t] = p->afirst[t];
  }
  p->afirst[tot] = acc;
  for (unsigned r = 0; r < p->nrules; r++)
    p->arule[count[p->term_off[p->rules[r].pin[0]] + p->rules[r].pterm[0]]++] = r;
}

void plan_build(const fz_model *m, const fz_options *centroid, plan *p)
{
  memset(p, 0, sizeof *p);
  p->fast = 1;
  p->nin = m->ninputs;
  p->nout = m->noutputs;
  p->oterm_off = emit_alloc(sizeof *p->oterm_off * (p->nout + 1));
  for (unsigned o = 0; o < p->nout; o++) {
    p->oterm_off[o] = p->nterm_out;
    p->nterm_out += m->vars[m->outputs[o]].nterms;
  }
  p->oterm_off[p->nout] = p->nterm_out;

  if (m->nblocks != 1) {
    not_fast(p, "%u rule blocks (the fast path takes one)", (unsigned)m->nblocks);
    return;
  }
  if ((unsigned)m->ninputs + m->noutputs != m->nvars) {
    not_fast(p, "intermediate (VAR) variables");
    return;
  }
  if (m->ninputs == 0 || m->noutputs == 0 || m->nrules == 0) {
    not_fast(p, "no inputs, outputs or rules");
    return;
  }
  if (m->dialect == FZ_DIALECT_JFUZZYLOGIC && centroid->centroid == FZ_CENTROID_SAMPLED &&
      centroid->rule == FZ_SAMPLE_LEFT) {
    not_fast(p, "jFuzzyLogic's sampling arithmetic (x += step)");
    return;
  }
  const fz_block *b = &m->blocks[0];
  if (b->and_op != FZ_TNORM_MIN && b->and_op != FZ_TNORM_PROD) {
    not_fast(p, "AND is %s (the fast path takes MIN or PROD)", fclc_tnorm_name(b->and_op));
    return;
  }
  if (b->act != FZ_TNORM_MIN && b->act != FZ_TNORM_PROD) {
    not_fast(p, "ACT is %s (the fast path takes MIN or PROD)", fclc_tnorm_name(b->act));
    return;
  }
  p->and_op = b->and_op == FZ_TNORM_PROD;
  p->act = b->act == FZ_TNORM_PROD;
  /* the tables hold differences and the centroid sums up to cubes of x:
   * beyond FAST_MAX_X they can overflow, where fz_eval.c scales first */
  for (unsigned v = 0; v < m->nvars; v++) {
    const fz_var *x = &m->vars[v];
    if (fabs(x->min) > FAST_MAX_X || fabs(x->max) > FAST_MAX_X) {
      not_fast(p, "the range of '%s' reaches %g (the fast path takes magnitudes up to %g)", x->name,
               fabs(x->min) > fabs(x->max) ? x->min : x->max, FAST_MAX_X);
      return;
    }
  }
  for (unsigned t = 0; t < m->nterms; t++)
    for (unsigned i = 0; m->terms[t].shape == FZ_SHAPE_POINTS && i < m->terms[t].nparams; i += 2)
      if (fabs(m->params[m->terms[t].first_param + i]) > FAST_MAX_X) {
        not_fast(p, "term '%s' has a point at %g (the fast path takes magnitudes up to %g)",
                 m->terms[t].name, m->params[m->terms[t].first_param + i], FAST_MAX_X);
        return;
      }

  for (unsigned i = 0; i < m->ninputs; i++) {
    const fz_var *v = &m->vars[m->inputs[i]];
    if (!(v->min < v->max) || !isfinite(v->min) || !isfinite(v->max) || v->nterms == 0) {
      not_fast(p, "input '%s' has an empty range or no terms", v->name);
      return;
    }
    for (unsigned t = 0; t < v->nterms; t++)
      if (!points_ok(m, v->first_term + t, p, "input"))
        return;
  }
  for (unsigned o = 0; o < m->noutputs; o++) {
    const fz_var *v = &m->vars[m->outputs[o]];
    if (v->method != FZ_METHOD_COG) {
      not_fast(p, "output '%s' is defuzzified by %s (the fast path takes COG)", v->name,
               fclc_method_name(v->method));
      return;
    }
    if (v->accu != FZ_SNORM_MAX) {
      not_fast(p, "output '%s' accumulates by %s (the fast path takes MAX)", v->name,
               fclc_snorm_name(v->accu));
      return;
    }
    if (!(v->min < v->max) || !isfinite(v->min) || !isfinite(v->max) || v->nterms == 0) {
      not_fast(p, "output '%s' has an empty range or no terms", v->name);
      return;
    }
    for (unsigned t = 0; t < v->nterms; t++) {
      if (!points_ok(m, v->first_term + t, p, "output"))
        return;
      /* a sample landing on a vertical step would need the step's value */
      pts q = term_pts(m, v->first_term + t);
      for (unsigned i = 0; centroid->centroid == FZ_CENTROID_SAMPLED && i + 1 < q.n; i++)
        if (PX(q, i) == PX(q, i + 1) && PY(q, i) != PY(q, i + 1)) {
          not_fast(p, "output term '%s' has a vertical step and the centroid is sampled",
                   m->terms[v->first_term + t].name);
          return;
        }
    }
  }
  if (!plan_rules(m, p))
    return;

  p->in = emit_alloc(sizeof *p->in * p->nin);
  for (unsigned i = 0; i < p->nin; i++)
    plan_input(m, &m->vars[m->inputs[i]], &p->in[i]);
  p->out = emit_alloc(sizeof *p->out * p->nout);
  for (unsigned o = 0; o < p->nout; o++)
    plan_output(m, &m->vars[m->outputs[o]], &p->out[o]);
  plan_grid(m, p);
  plan_lists(m, p);
}

static int q16_no(plan *p, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(p->why, sizeof p->why, fmt, ap);
  va_end(ap);
  return 0;
}

int plan_q16_span(double span, uint32_t *fixed)
{
  int s = 31 - ilogb(span);
  double f = ldexp(span, s);
  if (f >= 4294967295.5) { /* rounds up to 2^32 */
    s--;
    f = ldexp(span, s);
  }
  *fixed = (uint32_t)llround(f);
  return s;
}

/* Q16.16 holds [-32768, 32768) */
static int q16_fits(double lo, double hi)
{
  return lo >= -32768.0 && hi < 32767.99998;
}

int plan_q16(const fz_model *m, const fz_options *centroid, plan *p)
{
  if (centroid->centroid == FZ_CENTROID_SAMPLED)
    return q16_no(p, "--centroid sampled (--real q16 computes the exact centroid only)");
  for (unsigned i = 0; i < p->nin; i++) {
    const plan_in *pi = &p->in[i];
    const char *name = m->vars[m->inputs[i]].name;
    if (!q16_fits(pi->brk[0], pi->brk[pi->nbrk - 1]))
      return q16_no(p, "input '%s' spans [%g, %g] (with no RANGE, a margin beyond its terms), "
                       "more than Q16.16 holds", name, pi->brk[0], pi->brk[pi->nbrk - 1]);
    for (unsigned c = 0; c < pi->cell[2 * pi->nbrk - 1]; c++)
      if (fabs(pi->cand[c].slope) >= 0x1p33)
        return q16_no(p, "input '%s' has a term that changes by 1 over less than 1.2e-10", name);
  }
  for (unsigned o = 0; o < p->nout; o++) {
    const fz_var *v = &m->vars[m->outputs[o]];
    if (!q16_fits(v->min, v->max) || !(v->max - v->min < 65536))
      return q16_no(p, "output '%s' spans [%g, %g], more than Q16.16 holds", v->name, v->min,
                    v->max);
    if (!(v->max - v->min >= 1.0 / 65536))
      return q16_no(p, "output '%s' spans less than one Q16.16 step", v->name);
    if (v->default_kind == FZ_DEFAULT_NAN ||
        (v->default_kind == FZ_DEFAULT_VALUE && !q16_fits(v->default_value, v->default_value)))
      return q16_no(p, "output '%s' has DEFAULT %g, which Q16.16 cannot hold", v->name,
                    v->default_value);
  }
  return 1;
}

/* ---------------------------------------------------------------- the partition closed form */

int plan_pat(const plan_seg *s)
{
  if (s->ya == 0 && s->yb == 1)
    return PLAN_UP;
  if (s->ya == 1 && s->yb == 0)
    return PLAN_DOWN;
  if (s->ya == 1 && s->yb == 1)
    return PLAN_FLAT;
  return PLAN_GEN;
}

int plan_is_partition(const plan_out *po)
{
  for (unsigned j = 0; j < po->nseg; j++) {
    unsigned n = po->seg[j + 1] - po->seg[j];
    const plan_seg *sc = &po->sc[po->seg[j]];
    if (n > 2)
      return 0;
    for (unsigned q = 0; q < n; q++)
      if (plan_pat(&sc[q]) == PLAN_GEN)
        return 0;
    if (n == 2 && !((plan_pat(&sc[0]) == PLAN_DOWN && plan_pat(&sc[1]) == PLAN_UP) ||
                    (plan_pat(&sc[0]) == PLAN_UP && plan_pat(&sc[1]) == PLAN_DOWN)))
      return 0;
  }
  return 1;
}

int plan_shared_pair(const plan_out *po, unsigned j, unsigned *dn, unsigned *up)
{
  const plan_seg *sc = &po->sc[po->seg[j]];
  if (po->seg[j + 1] - po->seg[j] != 2)
    return 0;
  *dn = plan_pat(&sc[0]) == PLAN_DOWN ? sc[0].term : sc[1].term;
  *up = plan_pat(&sc[0]) == PLAN_DOWN ? sc[1].term : sc[0].term;
  return 1;
}

/* a position on output v: itself, or (normalised) in [0, 1] */
static double place(const fz_var *v, double p, int normalised)
{
  return normalised ? (p - v->min) / (v->max - v->min) : p;
}

void plan_part_coef(const fz_model *m, const plan *pl, unsigned o, int normalised, double (*c)[5])
{
  const plan_out *po = &pl->out[o];
  const fz_var *v = &m->vars[m->outputs[o]];
  memset(c, 0, sizeof *c * (v->nterms + 1u));
  for (unsigned j = 0; j < po->nseg; j++) {
    double p0 = place(v, po->p[j], normalised), p1 = place(v, po->p[j + 1], normalised);
    double w = p1 - p0;
    for (unsigned q = po->seg[j]; q < po->seg[j + 1]; q++) {
      double *k = c[po->sc[q].term];
      switch (plan_pat(&po->sc[q])) {
      case PLAN_FLAT: /* h over the segment */
        k[0] += w;
        k[2] += w * 0.5 * (p0 + p1);
        break;
      case PLAN_UP:
        if (pl->act) { /* h s */
          k[0] += 0.5 * w;
          k[2] += w * (0.5 * p0 + w / 3);
        } else { /* min(h, s) */
          k[0] += w;
          k[1] -= 0.5 * w;
          k[2] += w * p0 + 0.5 * w * w;
          k[3] -= 0.5 * w * p0;
          k[4] -= w * w / 6;
        }
        break;
      case PLAN_DOWN:
        if (pl->act) { /* h (1 - s) */
          k[0] += 0.5 * w;
          k[2] += w * (0.5 * p0 + w / 6);
        } else { /* min(h, 1 - s) */
          k[0] += w;
          k[1] -= 0.5 * w;
          k[2] += w * p1 - 0.5 * w * w;
          k[3] -= 0.5 * w * p1;
          k[4] += w * w / 6;
        }
        break;
      default:
        break;
      }
    }
  }
}

plan_part *plan_part_build(const fz_model *m, const plan *pl, unsigned o, int normalised)
{
  const plan_out *po = &pl->out[o];
  const fz_var *v = &m->vars[m->outputs[o]];
  unsigned nt = v->nterms, next = 0;
  if (!plan_is_partition(po))
    return NULL;
  plan_part *pp = emit_alloc(sizeof *pp);
  unsigned char *seen = emit_alloc(nt + 1u), *shared = emit_alloc(nt + 2u);
  pp->pos = emit_alloc(sizeof *pp->pos * (nt + 1));
  for (unsigned j = 0; j < po->nseg; j++)
    for (unsigned q = po->seg[j]; q < po->seg[j + 1]; q++)
      if (!seen[po->sc[q].term]) {
        seen[po->sc[q].term] = 1;
        pp->pos[po->sc[q].term] = next++;
      }
  for (unsigned t = 0; t < nt; t++)
    if (!seen[t])
      pp->pos[t] = next++;
  pp->pos[nt] = nt;
  pp->shared = emit_alloc(sizeof *pp->shared * (nt + 2));
  for (unsigned j = 0, dn, up; j < po->nseg; j++) {
    if (!plan_shared_pair(po, j, &dn, &up))
      continue;
    unsigned t = pp->pos[dn];
    if (pp->pos[up] != t + 1 || shared[t])
      return NULL;
    shared[t] = 1;
    double p0 = place(v, po->p[j], normalised), p1 = place(v, po->p[j + 1], normalised);
    if (pl->act) { /* half the width, the start, a third of the width */
      pp->shared[t][0] = 0.5 * (p1 - p0);
      pp->shared[t][1] = p0;
      pp->shared[t][2] = (p1 - p0) / 3;
    } else { /* the width and the width times the middle */
      pp->shared[t][0] = p1 - p0;
      pp->shared[t][1] = (p1 - p0) * 0.5 * (p0 + p1);
    }
  }
  double (*c)[5] = emit_alloc(sizeof *c * (nt + 2));
  plan_part_coef(m, pl, o, normalised, c);
  pp->coef = emit_alloc(sizeof *pp->coef * (nt + 2));
  for (unsigned t = 0; t < nt; t++)
    memcpy(pp->coef[pp->pos[t]], c[t], sizeof *c);
  return pp;
}

/* ---------------------------------------------------------------- bins */

static unsigned pow2_at_least(unsigned n)
{
  unsigned p = 1;
  while (p < n)
    p *= 2;
  return p;
}

void plan_input_bins(const plan_in *pi, int q16, plan_bins *b)
{
  double gap = pi->brk[pi->nbrk - 1] - pi->brk[0], span = gap;
  memset(b, 0, sizeof *b);
  for (unsigned k = 0; k + 1 < pi->nbrk; k++)
    if (pi->brk[k + 1] - pi->brk[k] < gap)
      gap = pi->brk[k + 1] - pi->brk[k];
  if (pi->nbrk < 5)
    return;
  if (q16) {
    /* the widest power-of-two bin at most half the smallest gap (Q32.32) */
    int e = ilogb(gap) + 32;
    while (e > 0 && ldexp(1.0, e - 31) > gap)
      e--;
    if (e <= 0 || !(span / ldexp(1.0, e - 32) < 256))
      return;
    b->shift = (unsigned)e;
    b->nbin = (unsigned)((emit_q_scale(pi->brk[pi->nbrk - 1], 32) - emit_q_scale(pi->brk[0], 32)) >> e);
  } else {
    /* bins a twentieth narrower than the smallest gap */
    unsigned n = pow2_at_least((unsigned)fmin(1024.0, ceil(span / gap * 1.05)));
    if (n > 256)
      return;
    b->nbin = n;
    b->scale = n / span;
  }
  b->first = emit_alloc(sizeof *b->first * (b->nbin + 1));
  long long b0 = emit_q_scale(pi->brk[0], 32);
  for (unsigned j = 0; j <= b->nbin; j++) {
    unsigned k = 0;
    for (unsigned q = 1; q < pi->nbrk; q++) {
      int below = q16 ? emit_q_scale(pi->brk[q], 32) <= b0 + ((long long)j << b->shift)
                      : pi->brk[q] <= pi->brk[0] + (j - 0.01) / b->scale;
      if (below)
        k = q;
    }
    b->first[j] = k;
  }
}
