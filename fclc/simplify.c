/* simplify.c: `fclc simplify MODEL -o OUT.fcl`, an equivalent smaller rule base.
 *
 * Rules that conclude the same (the same output terms, the same weight)
 * and whose premises differ in one input merge into one rule that ORs
 * that input's terms:
 *     IF x IS A1 AND y IS B THEN z IS C;   IF x IS A2 AND y IS B THEN z IS C;
 *  -> IF (x IS A1 OR x IS A2) AND y IS B THEN z IS C;
 * The merge is exact when
 *   - OR is MAX: the merged degree is T(max(A1, A2), B), and every t-norm T
 *     is monotone, so that is max(T(A1, B), T(A2, B)), in floating point too
 *     (max picks one of its arguments);
 *   - the ACCU of every output concluded is MAX: the two activations were
 *     folded by max, and ACT(d, mu) is monotone in d for every t-norm ACT,
 *     so max(ACT(d1, mu), ACT(d2, mu)) = ACT(max(d1, d2), mu); the weight
 *     multiplies both alike;
 *   - the method is not WAVG or WSUM (fuzzylite's weighted average and sum
 *     count every activation on its own, not their max).
 * Any AND and ACT will do.  Other OR operators (a block whose rules use OR)
 * or ACCU operators (BSUM, ASUM... add the two activations) make the block
 * stay as it is, with a note.  Rules whose premise is not a conjunction of
 * one term (or an OR of terms) per input, with no hedges or NOT, or whose
 * conclusions have hedges, are kept as they are.
 *
 * By the same argument a whole group of rules with one conclusion acts as
 * the max over the term combinations (cells of the term grid) it covers, so
 * any set of rules covering exactly those cells is equivalent.  Per group,
 * the cells form a set S in the grid of the inputs' terms; a rule is a box
 * in that grid (an interval of adjacent terms per input, so it reads as a
 * range; an input a rule does not test is a separate coordinate).  simplify
 * covers S with few boxes inside S: candidate boxes grown from every cell of
 * S along every order of the axes (each as far as it stays inside S), then
 * a greedy set cover (the box covering the most uncovered cells first), then
 * every box the others make redundant dropped.  It is a heuristic: few rules,
 * not always the fewest.
 *
 * The result is written by the canonical FCL printer (emit_fcl.c), each new
 * rule with a comment naming the rules it replaces.  `fclc diff` proves it
 * equal (tests/fclc_simplify.sh).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emit.h"
#include "fclc.h"

enum { MAX_DIMS = 12, MAX_CELLS = 1 << 22, MAX_TERMS = 64 };

static const char usage_text[] = "usage: fclc simplify MODEL.fcl -o OUT.fcl [--block NAME] [-q]\n";

static void help(void) {
  fputs(usage_text, stdout);
  fputs("\nWrites an equivalent model with fewer rules: rules with the same conclusion and\n"
        "weight whose premises cover adjacent terms of an input merge into one rule that\n"
        "ORs those terms.  Exact under OR MAX and ACCU MAX (any AND and ACT), methods\n"
        "other than WAVG and WSUM; other rule blocks, and rules that are not a\n"
        "conjunction of plain terms per input, are kept as they are.  Check the result\n"
        "with fclc diff MODEL.fcl OUT.fcl.\n"
        "  -o OUT.fcl    the simplified model (- for standard output)\n"
        "  --block NAME  the FUNCTION_BLOCK to simplify\n"
        "  -q            no summary on stderr\n"
        "Exit 0 on success, 1 on any error.\n",
        stdout);
}

/* A rule as a box: per input (position in the model's inputs) a set of
 * terms as a bitmask over the input's terms, 0 when the input is absent. */
typedef struct {
  uint32_t rule;      /* index in the model */
  uint64_t *set;
  int group;
} SRule;

typedef struct {
  uint16_t block;
  uint32_t first;     /* a rule of the group: its conclusions and weight */
  unsigned nrules;
} Group;

/* A box in a group's grid: lo..hi per dimension. */
typedef struct {
  uint16_t *lo, *hi;
  uint64_t vol;
  uint64_t first_cell; /* for a stable order */
} Box;

typedef struct {
  Arena *a;
  const fz_model *m;
  SRule *sr;
  unsigned nsr;
  Group *g;
  unsigned ng;
  /* the new rule base */
  VEC(fz_rule) rules;
  VEC(fz_code) code;
  VEC(fz_concl) concls;
  VEC(const char *) notes;
  VEC(uint32_t) order;    /* per new rule: the smallest original index covered */
} Simp;

/* ---------------------------------------------------------------- premises */

/* The premise of rule r as one term set per input, or false when it is not
 * a conjunction of (ORs of) plain input terms, each input at most once. */
static bool as_box(Simp *s, uint32_t r, uint64_t *set) {
  const fz_model *m = s->m;
  const fz_rule *ru = &m->rules[r];
  unsigned n = m->ninputs;
  /* the stack holds sets; single[k]: an OR-able set of one input */
  uint64_t *st = arena_alloc(s->a, sizeof *st * n * (ru->ncode + 1));
  int *single = arena_alloc(s->a, sizeof *single * (ru->ncode + 1));
  unsigned sp = 0;
  for (uint32_t i = 0; i < ru->ncode; i++) {
    const fz_code *c = &m->code[ru->first_code + i];
    if (c->op == FZ_OP_TERM) {
      const fz_var *v = &m->vars[c->var];
      if (v->kind != FZ_VAR_INPUT || c->nhedges || v->nterms > MAX_TERMS) return false;
      memset(&st[sp * n], 0, sizeof *st * n);
      st[sp * n + c->var] = 1ull << (c->term - v->first_term); /* inputs come first: var is the position */
      single[sp++] = c->var;
    } else if (c->op == FZ_OP_OR && sp >= 2) {
      if (single[sp - 1] < 0 || single[sp - 1] != single[sp - 2]) return false;
      sp--;
      st[(sp - 1) * n + (unsigned)single[sp]] |= st[sp * n + (unsigned)single[sp]];
    } else if (c->op == FZ_OP_AND && sp >= 2) {
      sp--;
      for (unsigned k = 0; k < n; k++) {
        if (st[(sp - 1) * n + k] && st[sp * n + k]) return false; /* an input twice */
        st[(sp - 1) * n + k] |= st[sp * n + k];
      }
      single[sp - 1] = -1;
    } else {
      return false; /* NOT */
    }
  }
  if (sp != 1) return false;
  memcpy(set, st, sizeof *set * n);
  for (unsigned k = 0; k < ru->nconcl; k++)
    if (m->concls[ru->first_concl + k].nhedges) return false;
  return true;
}

static bool same_conclusion(const fz_model *m, uint32_t r, uint32_t q) {
  const fz_rule *x = &m->rules[r], *y = &m->rules[q];
  if (x->block != y->block || x->nconcl != y->nconcl || memcmp(&x->weight, &y->weight, sizeof x->weight) != 0)
    return false;
  for (unsigned k = 0; k < x->nconcl; k++) {
    const fz_concl *a = &m->concls[x->first_concl + k], *b = &m->concls[y->first_concl + k];
    if (a->var != b->var || a->term != b->term) return false;
  }
  return true;
}

/* Why block b cannot be simplified exactly, or NULL. */
static const char *block_refusal(const fz_model *m, unsigned b, char *buf, size_t n, bool *uses_or) {
  const fz_block *blk = &m->blocks[b];
  *uses_or = false;
  for (uint32_t r = blk->first_rule; r < blk->first_rule + blk->nrules; r++) {
    const fz_rule *ru = &m->rules[r];
    for (uint32_t i = 0; i < ru->ncode; i++) *uses_or |= m->code[ru->first_code + i].op == FZ_OP_OR;
    for (unsigned k = 0; k < ru->nconcl; k++) {
      const fz_var *v = &m->vars[m->concls[ru->first_concl + k].var];
      if (v->accu != FZ_SNORM_MAX) {
        snprintf(buf, n, "output '%s' has ACCU %s (merging needs ACCU MAX)", v->name, fclc_snorm_name(v->accu));
        return buf;
      }
      if (v->method == FZ_METHOD_WAVG || v->method == FZ_METHOD_WSUM) {
        snprintf(buf, n, "output '%s' has METHOD %s, which counts every activation", v->name,
                 fclc_method_name(v->method));
        return buf;
      }
    }
  }
  if (*uses_or && blk->or_op != FZ_SNORM_MAX) {
    snprintf(buf, n, "its rules use OR %s (merging needs OR MAX)", fclc_snorm_name(blk->or_op));
    return buf;
  }
  return NULL;
}

/* ---------------------------------------------------------------- the cover */

typedef struct {
  unsigned d;
  unsigned dim[MAX_DIMS];   /* input positions */
  unsigned n[MAX_DIMS];     /* grid size: terms, + 1 for "absent" when used */
  bool absent[MAX_DIMS];    /* the last coordinate means the input is absent */
  uint64_t stride[MAX_DIMS], cells;
  uint8_t *in;              /* S */
  int32_t *pre;             /* inclusive prefix sums of S */
} Grid;

static uint64_t cell_index(const Grid *g, const unsigned *c) {
  uint64_t i = 0;
  for (unsigned k = 0; k < g->d; k++) i += c[k] * g->stride[k];
  return i;
}

/* Cells of S in the box lo..hi (inclusive), by inclusion-exclusion. */
static int64_t count(const Grid *g, const unsigned *lo, const unsigned *hi) {
  int64_t sum = 0;
  for (unsigned mask = 0; mask < 1u << g->d; mask++) {
    uint64_t i = 0;
    int sign = 1;
    bool zero = false;
    for (unsigned k = 0; k < g->d && !zero; k++) {
      if (mask & (1u << k)) {
        if (lo[k] == 0) zero = true;
        i += (lo[k] - 1) * g->stride[k];
        sign = -sign;
      } else {
        i += hi[k] * g->stride[k];
      }
    }
    if (!zero) sum += sign * g->pre[i];
  }
  return sum;
}

static uint64_t volume(const Grid *g, const unsigned *lo, const unsigned *hi) {
  uint64_t v = 1;
  for (unsigned k = 0; k < g->d; k++) v *= hi[k] - lo[k] + 1;
  return v;
}

static void prefix_sums(Grid *g) {
  for (uint64_t i = 0; i < g->cells; i++) g->pre[i] = g->in[i];
  for (unsigned k = 0; k < g->d; k++)
    for (uint64_t i = 0; i < g->cells; i++)
      if ((i / g->stride[k]) % g->n[k]) g->pre[i] += g->pre[i - g->stride[k]];
}

/* Grows the box lo..hi along the axes in `order`, each side as far as the
 * box stays inside S; the absent coordinate never joins the terms. */
static void grow(const Grid *g, unsigned *lo, unsigned *hi, const unsigned *order) {
  for (unsigned j = 0; j < g->d; j++) {
    unsigned k = order[j];
    unsigned top = g->absent[k] ? g->n[k] - 2 : g->n[k] - 1;
    if (lo[k] > top) continue; /* absent */
    while (lo[k] > 0) {
      lo[k]--;
      if (count(g, lo, hi) != (int64_t)volume(g, lo, hi)) {
        lo[k]++;
        break;
      }
    }
    while (hi[k] < top) {
      hi[k]++;
      if (count(g, lo, hi) != (int64_t)volume(g, lo, hi)) {
        hi[k]--;
        break;
      }
    }
  }
}

static void next_perm(unsigned *p, unsigned n) { /* lexicographic; wraps around */
  if (n < 2) return;
  unsigned i = n - 1;
  while (i > 0 && p[i - 1] >= p[i]) i--;
  if (i == 0) {
    for (unsigned a = 0, b = n - 1; a < b; a++, b--) {
      unsigned t = p[a];
      p[a] = p[b];
      p[b] = t;
    }
    return;
  }
  unsigned j = n - 1;
  while (p[j] <= p[i - 1]) j--;
  unsigned t = p[i - 1];
  p[i - 1] = p[j];
  p[j] = t;
  for (unsigned a = i, b = n - 1; a < b; a++, b--) {
    t = p[a];
    p[a] = p[b];
    p[b] = t;
  }
}

/* Calls back every cell of box lo..hi. */
#define FOR_CELLS(g, lo, hi, c, body)                                                                    \
  do {                                                                                                   \
    for (unsigned k_ = 0; k_ < (g)->d; k_++) (c)[k_] = (lo)[k_];                                         \
    for (;;) {                                                                                           \
      body;                                                                                              \
      unsigned k_ = (g)->d;                                                                              \
      while (k_ > 0 && ++(c)[k_ - 1] > (hi)[k_ - 1]) {                                                   \
        (c)[k_ - 1] = (lo)[k_ - 1];                                                                      \
        k_--;                                                                                            \
      }                                                                                                  \
      if (k_ == 0) break;                                                                                \
    }                                                                                                    \
  } while (0)

static int cmp_box(const void *p, const void *q) {
  const Box *a = p, *b = q;
  if (a->first_cell != b->first_cell) return a->first_cell < b->first_cell ? -1 : 1;
  return (a->vol < b->vol) - (a->vol > b->vol);
}

/* A max-heap of candidate boxes by (gain, volume, -index). */
typedef struct {
  size_t *v;
  int64_t *gain;
  const Box *box;
  size_t n;
} Heap;

static bool heap_above(const Heap *h, size_t i, size_t j) {
  if (h->gain[i] != h->gain[j]) return h->gain[i] > h->gain[j];
  if (h->box[i].vol != h->box[j].vol) return h->box[i].vol > h->box[j].vol;
  return i < j;
}

static void heap_push(Heap *h, size_t x) {
  size_t i = h->n++;
  while (i > 0 && heap_above(h, x, h->v[(i - 1) / 2])) {
    h->v[i] = h->v[(i - 1) / 2];
    i = (i - 1) / 2;
  }
  h->v[i] = x;
}

static size_t heap_pop(Heap *h) {
  size_t top = h->v[0], x = h->v[--h->n], i = 0;
  for (;;) {
    size_t c = 2 * i + 1;
    if (c >= h->n) break;
    if (c + 1 < h->n && heap_above(h, h->v[c + 1], h->v[c])) c++;
    if (!heap_above(h, h->v[c], x)) break;
    h->v[i] = h->v[c];
    i = c;
  }
  if (h->n) h->v[i] = x;
  return top;
}

/* Covers S with boxes inside it; returns how many, in *out. */
static unsigned cover(Simp *s, Grid *g, Box **out) {
  unsigned d = g->d, c[MAX_DIMS], lo[MAX_DIMS], hi[MAX_DIMS], order[MAX_DIMS];
  /* every order of the axes for few inputs, else the cyclic shifts; at
   * most about 2^21 growths in all */
  uint64_t n_in = 0;
  for (uint64_t i = 0; i < g->cells; i++) n_in += g->in[i];
  unsigned norders = 1;
  for (unsigned k = 2; k <= d && norders <= 720; k++) norders *= k;
  bool perms = norders <= 720;
  if (!perms) norders = d;
  if (n_in * norders > (1u << 21)) {
    perms = false;
    norders = (unsigned)((1u << 21) / n_in);
    if (norders < 1) norders = 1;
    if (norders > d) norders = d;
  }
  VEC(Box) cand = {0};
  size_t hcap = 1024; /* a hash set of the candidates, at most half full */
  while (hcap < 2 * n_in * norders + 2) hcap <<= 1;
  int32_t *hash = arena_alloc(s->a, sizeof *hash * hcap);
  for (size_t i = 0; i < hcap; i++) hash[i] = -1;
  for (uint64_t i = 0; i < g->cells; i++) {
    if (!g->in[i]) continue;
    for (unsigned k = 0; k < d; k++) c[k] = (unsigned)((i / g->stride[k]) % g->n[k]);
    for (unsigned k = 0; k < d; k++) order[k] = k;
    for (unsigned o = 0; o < norders; o++) {
      if (!perms)
        for (unsigned k = 0; k < d; k++) order[k] = (k + o) % d;
      memcpy(lo, c, sizeof lo);
      memcpy(hi, c, sizeof hi);
      grow(g, lo, hi, order);
      if (perms) next_perm(order, d);
      uint64_t h = 1469598103934665603u;
      for (unsigned k = 0; k < d; k++) h = (h ^ (lo[k] | (uint64_t)hi[k] << 16)) * 1099511628211u;
      size_t slot = (size_t)(h ^ (h >> 29)) & (hcap - 1);
      bool seen = false;
      while (hash[slot] >= 0 && !seen) {
        const Box *b = &cand.v[hash[slot]];
        seen = true;
        for (unsigned k = 0; k < d && seen; k++) seen = b->lo[k] == lo[k] && b->hi[k] == hi[k];
        if (!seen) slot = (slot + 1) & (hcap - 1);
      }
      if (seen) continue;
      hash[slot] = (int32_t)cand.n;
      Box b;
      b.lo = arena_alloc(s->a, sizeof *b.lo * d);
      b.hi = arena_alloc(s->a, sizeof *b.hi * d);
      for (unsigned k = 0; k < d; k++) {
        b.lo[k] = (uint16_t)lo[k];
        b.hi[k] = (uint16_t)hi[k];
      }
      b.vol = volume(g, lo, hi);
      b.first_cell = cell_index(g, lo);
      VEC_PUSH(s->a, &cand, b);
    }
  }
  qsort(cand.v, cand.n, sizeof *cand.v, cmp_box);
  /* greedy, lazily: a box's count of uncovered cells only falls, so the
   * top of a heap whose recount is unchanged is the best */
  uint8_t *covered = arena_alloc(s->a, g->cells);
  Heap h = {arena_alloc(s->a, sizeof(size_t) * (cand.n + 1)), arena_alloc(s->a, sizeof(int64_t) * (cand.n + 1)),
            cand.v, 0};
  for (size_t i = 0; i < cand.n; i++) {
    h.gain[i] = (int64_t)cand.v[i].vol;
    heap_push(&h, i);
  }
  VEC(Box) pick = {0};
  uint64_t left = n_in;
  while (left > 0 && h.n > 0) {
    size_t best = heap_pop(&h);
    for (unsigned k = 0; k < d; k++) {
      lo[k] = cand.v[best].lo[k];
      hi[k] = cand.v[best].hi[k];
    }
    int64_t now = 0;
    FOR_CELLS(g, lo, hi, c, now += !covered[cell_index(g, c)]);
    if (now != h.gain[best]) {
      h.gain[best] = now;
      if (now > 0) heap_push(&h, best);
      continue;
    }
    FOR_CELLS(g, lo, hi, c, covered[cell_index(g, c)]++);
    left -= (uint64_t)now;
    VEC_PUSH(s->a, &pick, cand.v[best]);
  }
  /* drop boxes the others cover, the last picked (smallest) first */
  for (size_t j = pick.n; j-- > 0;) {
    for (unsigned k = 0; k < d; k++) {
      lo[k] = pick.v[j].lo[k];
      hi[k] = pick.v[j].hi[k];
    }
    bool redundant = true;
    FOR_CELLS(g, lo, hi, c, redundant = redundant && covered[cell_index(g, c)] > 1);
    if (!redundant) continue;
    FOR_CELLS(g, lo, hi, c, covered[cell_index(g, c)]--);
    pick.v[j].vol = 0; /* marks it dropped */
  }
  size_t k = 0;
  for (size_t j = 0; j < pick.n; j++)
    if (pick.v[j].vol) pick.v[k++] = pick.v[j];
  *out = pick.v;
  return (unsigned)k;
}

/* ---------------------------------------------------------------- output */

/* "rules 1-3, 8" from sorted rule numbers */
static const char *note_text(Simp *s, const uint32_t *num, unsigned n) {
  size_t cap = 32 + 24u * n, k = 0;
  char *b = arena_alloc(s->a, cap);
  k += (size_t)snprintf(b, cap, "from rule%s ", n == 1 ? "" : "s");
  size_t line = 0;
  for (unsigned i = 0; i < n;) {
    unsigned j = i;
    while (j + 1 < n && num[j + 1] == num[j] + 1) j++;
    if (i) k += (size_t)snprintf(b + k, cap - k, ",");
    if (k - line > 80) { /* wrap inside the comment */
      k += (size_t)snprintf(b + k, cap - k, "\n    ");
      line = k;
    } else if (i) {
      k += (size_t)snprintf(b + k, cap - k, " ");
    }
    if (j == i) k += (size_t)snprintf(b + k, cap - k, "%u", (unsigned)num[i]);
    else k += (size_t)snprintf(b + k, cap - k, "%u%s%u", (unsigned)num[i], j == i + 1 ? ", " : "-", (unsigned)num[j]);
    i = j + 1;
  }
  return b;
}

static int cmp_u32(const void *p, const void *q) {
  uint32_t a = *(const uint32_t *)p, b = *(const uint32_t *)q;
  return (a > b) - (a < b);
}

static void copy_rule(Simp *s, uint32_t r) {
  const fz_model *m = s->m;
  fz_rule nr = m->rules[r];
  nr.first_code = (uint32_t)s->code.n;
  for (uint32_t i = 0; i < nr.ncode; i++) VEC_PUSH(s->a, &s->code, m->code[m->rules[r].first_code + i]);
  nr.first_concl = (uint32_t)s->concls.n;
  for (unsigned i = 0; i < nr.nconcl; i++) VEC_PUSH(s->a, &s->concls, m->concls[m->rules[r].first_concl + i]);
  VEC_PUSH(s->a, &s->rules, nr);
  VEC_PUSH(s->a, &s->notes, (const char *)NULL);
  VEC_PUSH(s->a, &s->order, r);
}

/* The rule of box b of group gi (grid g). */
static void box_rule(Simp *s, const Grid *g, unsigned gi, const Box *b) {
  const fz_model *m = s->m;
  const fz_rule *proto = &m->rules[s->g[gi].first];
  fz_rule nr = *proto;
  nr.first_code = (uint32_t)s->code.n;
  bool first = true;
  for (unsigned k = 0; k < g->d; k++) {
    const fz_var *v = &m->vars[m->inputs[g->dim[k]]];
    if (g->absent[k] && b->lo[k] == g->n[k] - 1) continue;
    for (unsigned t = b->lo[k]; t <= b->hi[k]; t++) {
      fz_code c = {0};
      c.op = FZ_OP_TERM;
      c.var = (uint16_t)m->inputs[g->dim[k]];
      c.term = (uint16_t)(v->first_term + t);
      VEC_PUSH(s->a, &s->code, c);
      if (t > b->lo[k]) {
        fz_code o = {0};
        o.op = FZ_OP_OR;
        VEC_PUSH(s->a, &s->code, o);
      }
    }
    if (!first) {
      fz_code o = {0};
      o.op = FZ_OP_AND;
      VEC_PUSH(s->a, &s->code, o);
    }
    first = false;
  }
  nr.ncode = (uint32_t)s->code.n - nr.first_code;
  nr.first_concl = (uint32_t)s->concls.n;
  for (unsigned i = 0; i < nr.nconcl; i++) VEC_PUSH(s->a, &s->concls, m->concls[proto->first_concl + i]);
  nr.line = 0;
  /* the original rules it stands for: those whose box meets this one */
  VEC(uint32_t) nums = {0};
  uint32_t least = UINT32_MAX;
  for (unsigned i = 0; i < s->nsr; i++) {
    if (s->sr[i].group != (int)gi) continue;
    bool meets = true;
    for (unsigned k = 0; k < g->d && meets; k++) {
      uint64_t set = s->sr[i].set[g->dim[k]];
      uint64_t want = 0;
      if (g->absent[k] && b->lo[k] == g->n[k] - 1) meets = set == 0;
      else {
        for (unsigned t = b->lo[k]; t <= b->hi[k]; t++) want |= 1ull << t;
        meets = (set & want) != 0;
      }
    }
    if (!meets) continue;
    VEC_PUSH(s->a, &nums, m->rules[s->sr[i].rule].number);
    if (s->sr[i].rule < least) least = s->sr[i].rule;
  }
  qsort(nums.v, nums.n, sizeof *nums.v, cmp_u32);
  VEC_PUSH(s->a, &s->rules, nr);
  VEC_PUSH(s->a, &s->notes, note_text(s, nums.v, (unsigned)nums.n));
  VEC_PUSH(s->a, &s->order, least);
}

/* Builds the grid of group gi and appends its rules; false when it is too
 * large (then its rules are copied as they are). */
static bool simplify_group(Simp *s, unsigned gi) {
  const fz_model *m = s->m;
  Grid g;
  memset(&g, 0, sizeof g);
  uint64_t used = 0, missing = 0; /* inputs tested by some rule / absent from some rule */
  for (unsigned i = 0; i < s->nsr; i++) {
    if (s->sr[i].group != (int)gi) continue;
    for (unsigned k = 0; k < m->ninputs && k < 64; k++) {
      if (s->sr[i].set[k]) used |= 1ull << k;
      else missing |= 1ull << k;
    }
  }
  if (m->ninputs > 64) return false;
  for (unsigned k = 0; k < m->ninputs; k++) {
    if (!(used & (1ull << k))) continue;
    if (g.d == MAX_DIMS) {
      fprintf(stderr, "fclc: note: rules concluding like rule %u kept as they are (more than %d inputs)\n",
              (unsigned)m->rules[s->g[gi].first].number, MAX_DIMS);
      return false;
    }
    g.dim[g.d] = k;
    g.absent[g.d] = (missing >> k) & 1;
    g.n[g.d] = m->vars[m->inputs[k]].nterms + (g.absent[g.d] ? 1u : 0u);
    g.d++;
  }
  g.cells = 1;
  for (unsigned k = g.d; k-- > 0;) {
    g.stride[k] = g.cells;
    g.cells *= g.n[k];
    if (g.cells > MAX_CELLS) {
      fprintf(stderr, "fclc: note: rules concluding like rule %u kept as they are (too many term combinations)\n",
              (unsigned)m->rules[s->g[gi].first].number);
      return false;
    }
  }
  g.in = arena_alloc(s->a, g.cells);
  g.pre = arena_alloc(s->a, sizeof *g.pre * g.cells);
  unsigned lo[MAX_DIMS], hi[MAX_DIMS], c[MAX_DIMS];
  for (unsigned i = 0; i < s->nsr; i++) {
    if (s->sr[i].group != (int)gi) continue;
    /* every combination of the rule's terms */
    for (unsigned k = 0; k < g.d; k++) {
      uint64_t set = s->sr[i].set[g.dim[k]];
      if (!set) lo[k] = hi[k] = g.n[k] - 1;
      else {
        lo[k] = (unsigned)__builtin_ctzll(set);
        hi[k] = 63u - (unsigned)__builtin_clzll(set);
      }
    }
    FOR_CELLS(&g, lo, hi, c, {
      bool inset = true;
      for (unsigned k = 0; k < g.d && inset; k++) {
        uint64_t set = s->sr[i].set[g.dim[k]];
        inset = !set || (set >> c[k]) & 1;
      }
      if (inset) g.in[cell_index(&g, c)] = 1;
    });
  }
  prefix_sums(&g);
  Box *boxes;
  unsigned nb = cover(s, &g, &boxes);
  if (nb >= s->g[gi].nrules) return false; /* no gain (a rule ORing terms far apart needs several boxes) */
  for (unsigned j = 0; j < nb; j++) box_rule(s, &g, gi, &boxes[j]);
  return true;
}

static const Simp *sort_simp; /* qsort has no context argument */
static int cmp_new_rule(const void *p, const void *q) {
  uint32_t i = *(const uint32_t *)p, j = *(const uint32_t *)q;
  const Simp *s = sort_simp;
  if (s->rules.v[i].block != s->rules.v[j].block) return s->rules.v[i].block < s->rules.v[j].block ? -1 : 1;
  if (s->order.v[i] != s->order.v[j]) return s->order.v[i] < s->order.v[j] ? -1 : 1;
  return (i > j) - (i < j);
}

static int simplify_main(int argc, char **argv, Simp *s) {
  const char *path = NULL, *out = NULL, *block = NULL, *v;
  bool quiet = false;
  for (int i = 1; i < argc; i++) {
    int r = fclc_opt_block(argc, argv, &i, &block);
    if (r < 0) return 1;
    if (r) continue;
    bool missing = false;
    const char *a = argv[i];
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      help();
      return 0;
    } else if ((v = grid_opt(argc, argv, &i, "-o", &missing))) {
      out = v;
    } else if (strcmp(a, "-q") == 0) {
      quiet = true;
    } else if (missing) {
      return 1;
    } else if (a[0] == '-' && a[1]) {
      diag_fatal("unknown option '%s' for simplify", a);
      fputs(usage_text, stderr);
      return 1;
    } else if (!path) {
      path = a;
    } else {
      diag_fatal("simplify takes one model ('%s' is one too many)", a);
      return 1;
    }
  }
  if (!path || !out) {
    diag_fatal(!path ? "no model file" : "no output file (-o OUT.fcl)");
    fputs(usage_text, stderr);
    return 1;
  }
  diag_reset(DIAG_ERRORS_ONLY);
  const fz_model *m = s->m = fclc_load(path, block);
  if (!m) return 1;

  /* which rules can merge, and their groups */
  s->sr = arena_alloc(s->a, sizeof *s->sr * (m->nrules + 1u));
  s->g = arena_alloc(s->a, sizeof *s->g * (m->nrules + 1u));
  fz_block *blocks = arena_alloc(s->a, sizeof *blocks * (m->nblocks + 1u));
  uint8_t *merge = arena_alloc(s->a, m->nrules + 1u);
  int *group_of = arena_alloc(s->a, sizeof *group_of * (m->nrules + 1u));
  for (unsigned b = 0; b < m->nblocks; b++) {
    blocks[b] = m->blocks[b];
    char why[200];
    bool uses_or;
    const char *no = block_refusal(m, b, why, sizeof why, &uses_or);
    const char *bn = m->blocks[b].name[0] ? m->blocks[b].name : "(unnamed)";
    if (no) {
      fprintf(stderr, "fclc: note: RULEBLOCK %s kept as it is: %s\n", bn, no);
      continue;
    }
    if (!uses_or) blocks[b].or_op = FZ_SNORM_MAX; /* no rule used OR: the merged ones may */
    unsigned kept = 0;
    for (uint32_t r = m->blocks[b].first_rule; r < m->blocks[b].first_rule + m->blocks[b].nrules; r++) {
      uint64_t *set = arena_alloc(s->a, sizeof *set * (m->ninputs + 1u));
      if (m->ninputs > 64 || !as_box(s, r, set)) {
        kept++;
        continue;
      }
      int gi = -1;
      for (unsigned j = 0; j < s->ng && gi < 0; j++)
        if (same_conclusion(m, s->g[j].first, r)) gi = (int)j;
      if (gi < 0) {
        gi = (int)s->ng++;
        s->g[gi].block = (uint16_t)b;
        s->g[gi].first = r;
      }
      s->g[gi].nrules++;
      s->sr[s->nsr].rule = r;
      s->sr[s->nsr].set = set;
      s->sr[s->nsr].group = gi;
      s->nsr++;
      merge[r] = 1;
      group_of[r] = gi;
    }
    if (kept)
      fprintf(stderr, "fclc: note: RULEBLOCK %s: %u rule%s kept as %s (not a conjunction of plain terms, one per input)\n",
              bn, kept, kept == 1 ? "" : "s", kept == 1 ? "it is" : "they are");
  }
  for (unsigned gi = 0; gi < s->ng; gi++)
    if (!simplify_group(s, gi)) /* kept as they are */
      for (uint32_t r = 0; r < m->nrules; r++)
        if (merge[r] && group_of[r] == (int)gi) merge[r] = 0;
  for (uint32_t r = 0; r < m->nrules; r++)
    if (!merge[r]) copy_rule(s, r);

  /* in the order of the rules they replace, numbered from 1 */
  size_t nr = s->rules.n;
  uint32_t *perm = arena_alloc(s->a, sizeof *perm * (nr + 1));
  for (size_t i = 0; i < nr; i++) perm[i] = (uint32_t)i;
  sort_simp = s;
  qsort(perm, nr, sizeof *perm, cmp_new_rule);
  fz_rule *rules = arena_alloc(s->a, sizeof *rules * (nr + 1));
  const char **notes = arena_alloc(s->a, sizeof *notes * (nr + 1));
  for (size_t i = 0; i < nr; i++) {
    rules[i] = s->rules.v[perm[i]];
    rules[i].number = (uint32_t)i + 1;
    notes[i] = s->notes.v[perm[i]];
  }
  for (unsigned b = 0; b < m->nblocks; b++) {
    blocks[b].first_rule = 0;
    blocks[b].nrules = 0;
  }
  for (size_t i = nr; i-- > 0;) {
    blocks[rules[i].block].first_rule = (uint32_t)i;
    blocks[rules[i].block].nrules++;
  }
  fz_model sm = *m;
  sm.rules = rules;
  sm.nrules = (uint32_t)nr;
  sm.blocks = blocks;
  sm.code = s->code.v;
  sm.ncode = (uint32_t)s->code.n;
  sm.concls = s->concls.v;
  sm.nconcls = (uint32_t)s->concls.n;

  char src[512], banner[1600];
  emit_comment_text(src, sizeof src, path);
  snprintf(banner, sizeof banner,
           "(* Simplified by fclc simplify from %s: %u rules -> %u, the same outputs.\n"
           "   Rules with the same conclusion and weight whose premises differ in adjacent\n"
           "   terms of one input are merged with OR; under OR MAX and ACCU MAX the merged\n"
           "   rule fires as the max of those it replaces, so every output is unchanged\n"
           "   (check: fclc diff %s THIS.fcl).  The original's comments are not kept. *)\n",
           src, (unsigned)m->nrules, (unsigned)nr, src);
  emit_opts o;
  memset(&o, 0, sizeof o);
  o.kind = EMIT_FCL;
  o.source = path;
  o.banner = banner;
  o.rule_notes = notes;
  OutFile of;
  if (!outfile_open(&of, out)) return 1;
  bool ok = emit_fcl_dialect(&sm, &o, of.f, 0) == 0;
  if (!outfile_close(&of, ok) || !ok) return 1;
  if (!quiet) fprintf(stderr, "fclc: %s: %u rules -> %u\n", path, (unsigned)m->nrules, (unsigned)nr);
  return 0;
}

int cmd_simplify(int argc, char **argv) {
  Simp s;
  memset(&s, 0, sizeof s);
  s.a = arena_new();
  int rc = simplify_main(argc, argv, &s);
  arena_free(s.a);
  emit_release();
  fclc_release();
  return rc;
}
