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
 * covers S with few boxes inside S (cover.c: boxes grown from every cell,
 * a greedy set cover, redundant boxes dropped; few rules, not always the
 * fewest).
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

enum { MAX_DIMS = 16, MAX_CELLS = 1 << 22, MAX_TERMS = 64 };

/* A group's grid: the inputs its rules test, their terms (and a last
 * coordinate for "absent" when some rule does not test the input). */
typedef struct {
  unsigned d;
  unsigned dim[MAX_DIMS];   /* input positions */
  unsigned n[MAX_DIMS];
  bool absent[MAX_DIMS];
  uint64_t stride[MAX_DIMS], cells;
  uint8_t *in;
} Grid;

static const char usage_text[] = "usage: fclc simplify MODEL.fcl -o OUT.fcl [--block NAME] [--dialect D] [-q]\n";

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
        "  --dialect D   read the model as that tool does: iec (default),\n"
        "                jfuzzylogic or fuzzylite\n"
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
  uint64_t *st = fclc_arena_alloc(s->a, sizeof *st * n * (ru->ncode + 1));
  int *single = fclc_arena_alloc(s->a, sizeof *single * (ru->ncode + 1));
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

/* ---------------------------------------------------------------- output */

/* "rules 1-3, 8" from sorted rule numbers */
static const char *note_text(Simp *s, const uint32_t *num, unsigned n) {
  size_t cap = 32 + 24u * n, k = 0;
  char *b = fclc_arena_alloc(s->a, cap);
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
static void box_rule(Simp *s, const Grid *g, unsigned gi, const uint16_t *blo, const uint16_t *bhi) {
  const fz_model *m = s->m;
  const fz_rule *proto = &m->rules[s->g[gi].first];
  fz_rule nr = *proto;
  nr.first_code = (uint32_t)s->code.n;
  bool first = true;
  for (unsigned k = 0; k < g->d; k++) {
    const fz_var *v = &m->vars[m->inputs[g->dim[k]]];
    if (g->absent[k] && blo[k] == g->n[k] - 1) continue;
    for (unsigned t = blo[k]; t <= bhi[k]; t++) {
      fz_code c = {0};
      c.op = FZ_OP_TERM;
      c.var = (uint16_t)m->inputs[g->dim[k]];
      c.term = (uint16_t)(v->first_term + t);
      VEC_PUSH(s->a, &s->code, c);
      if (t > blo[k]) {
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
      if (g->absent[k] && blo[k] == g->n[k] - 1) meets = set == 0;
      else {
        for (unsigned t = blo[k]; t <= bhi[k]; t++) want |= 1ull << t;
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
  g.in = fclc_arena_alloc(s->a, g.cells);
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
      c[k] = lo[k];
    }
    for (;;) {
      bool inset = true;
      uint64_t at = 0;
      for (unsigned k = 0; k < g.d; k++) {
        uint64_t set = s->sr[i].set[g.dim[k]];
        inset = inset && (!set || (set >> c[k]) & 1);
        at += c[k] * g.stride[k];
      }
      if (inset) g.in[at] = 1;
      unsigned k = g.d;
      while (k > 0 && ++c[k - 1] > hi[k - 1]) {
        c[k - 1] = lo[k - 1];
        k--;
      }
      if (k == 0) break;
    }
  }
  uint16_t *blo, *bhi;
  unsigned nb = fclc_cover_cells(s->a, g.d, g.n, g.absent, g.in, &blo, &bhi);
  if (nb >= s->g[gi].nrules) return false; /* no gain (a rule ORing terms far apart needs several boxes) */
  for (unsigned j = 0; j < nb; j++) box_rule(s, &g, gi, blo + j * g.d, bhi + j * g.d);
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
    int r = fclc_opt_model(argc, argv, &i, &block);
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
      fclc_diag_fatal("unknown option '%s' for simplify%s", a, fclc_did_you_mean(usage_text, a));
      fputs(usage_text, stderr);
      return 1;
    } else if (!path) {
      path = a;
    } else {
      fclc_diag_fatal("simplify takes one model ('%s' is one too many)", a);
      return 1;
    }
  }
  if (!path || !out) {
    fclc_diag_fatal(!path ? "no model file" : "no output file (-o OUT.fcl)");
    fputs(usage_text, stderr);
    return 1;
  }
  fclc_diag_reset(DIAG_ERRORS_ONLY);
  const fz_model *m = s->m = fclc_load(path, block);
  if (!m) return 1;

  /* which rules can merge, and their groups */
  s->sr = fclc_arena_alloc(s->a, sizeof *s->sr * (m->nrules + 1u));
  s->g = fclc_arena_alloc(s->a, sizeof *s->g * (m->nrules + 1u));
  fz_block *blocks = fclc_arena_alloc(s->a, sizeof *blocks * (m->nblocks + 1u));
  uint8_t *merge = fclc_arena_alloc(s->a, m->nrules + 1u);
  int *group_of = fclc_arena_alloc(s->a, sizeof *group_of * (m->nrules + 1u));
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
      uint64_t *set = fclc_arena_alloc(s->a, sizeof *set * (m->ninputs + 1u));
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
  uint32_t *perm = fclc_arena_alloc(s->a, sizeof *perm * (nr + 1));
  for (size_t i = 0; i < nr; i++) perm[i] = (uint32_t)i;
  sort_simp = s;
  qsort(perm, nr, sizeof *perm, cmp_new_rule);
  fz_rule *rules = fclc_arena_alloc(s->a, sizeof *rules * (nr + 1));
  const char **notes = fclc_arena_alloc(s->a, sizeof *notes * (nr + 1));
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
           "   (check: fclc diff%s%s %s THIS.fcl).  The original's comments are not kept.%s *)\n",
           src, (unsigned)m->nrules, (unsigned)nr, m->dialect ? " --dialect " : "",
           m->dialect ? fclc_dialect_name(m->dialect) : "", src,
           m->dialect ? "\n   It means what the original did when read with the same --dialect." : "");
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
  s.a = fclc_arena_new();
  int rc = simplify_main(argc, argv, &s);
  fclc_arena_free(s.a);
  emit_release();
  fclc_release();
  return rc;
}
