/* cover.c: a set of cells of a grid covered by few boxes inside it.
 *
 * What `fclc simplify` does to the term combinations that rules with one
 * conclusion cover (each box becomes one rule that ORs adjacent terms), and
 * what `fclc info` does to the cells where no rule fires (each box is one
 * hole).  Candidate boxes grow from every cell of the set along every order
 * of the axes (each side as far as the box stays inside the set, which a
 * prefix-sum table answers in 2^d lookups); a greedy set cover takes the
 * box that covers the most uncovered cells first (lazily: a box's count
 * only falls, so the top of a heap whose recount is unchanged is the best);
 * then every box the others make redundant is dropped.  A heuristic: few
 * boxes, not always the fewest.
 */
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"

enum { MAX_DIMS = 16 };


typedef struct {
  unsigned d;
  unsigned n[MAX_DIMS];     /* cells along each axis                        */
  bool sep[MAX_DIMS];       /* the last cell of the axis joins no other      */
  uint64_t stride[MAX_DIMS], cells;
  const uint8_t *in;        /* S                                             */
  int32_t *pre;             /* inclusive prefix sums of S                    */
} Grid;

/* A box: lo..hi per axis. */
typedef struct {
  uint16_t *lo, *hi;
  uint64_t vol;
  uint64_t first_cell; /* for a stable order */
} Box;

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
 * box stays inside S; a separate last cell never joins the others. */
static void grow(const Grid *g, unsigned *lo, unsigned *hi, const unsigned *order) {
  for (unsigned j = 0; j < g->d; j++) {
    unsigned k = order[j];
    unsigned top = g->sep[k] ? g->n[k] - 2 : g->n[k] - 1;
    if (lo[k] > top) continue; /* the separate cell */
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
static unsigned cover(Arena *a, Grid *g, Box **out) {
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
  int32_t *hash = fclc_arena_alloc(a, sizeof *hash * hcap);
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
      b.lo = fclc_arena_alloc(a, sizeof *b.lo * d);
      b.hi = fclc_arena_alloc(a, sizeof *b.hi * d);
      for (unsigned k = 0; k < d; k++) {
        b.lo[k] = (uint16_t)lo[k];
        b.hi[k] = (uint16_t)hi[k];
      }
      b.vol = volume(g, lo, hi);
      b.first_cell = cell_index(g, lo);
      VEC_PUSH(a, &cand, b);
    }
  }
  if (cand.n) qsort(cand.v, cand.n, sizeof *cand.v, cmp_box);
  /* greedy, lazily: a box's count of uncovered cells only falls, so the
   * top of a heap whose recount is unchanged is the best */
  uint8_t *covered = fclc_arena_alloc(a, g->cells);
  Heap h = {fclc_arena_alloc(a, sizeof(size_t) * (cand.n + 1)), fclc_arena_alloc(a, sizeof(int64_t) * (cand.n + 1)),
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
    VEC_PUSH(a, &pick, cand.v[best]);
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

unsigned fclc_cover_cells(Arena *a, unsigned d, const unsigned *n, const bool *sep, const uint8_t *in, uint16_t **lo,
                     uint16_t **hi) {
  Grid g;
  memset(&g, 0, sizeof g);
  if (d == 0 || d > MAX_DIMS) return 0;
  g.d = d;
  g.cells = 1;
  for (unsigned k = d; k-- > 0;) {
    g.n[k] = n[k];
    g.sep[k] = sep && sep[k];
    g.stride[k] = g.cells;
    g.cells *= n[k];
  }
  g.in = in;
  g.pre = fclc_arena_alloc(a, sizeof *g.pre * g.cells);
  prefix_sums(&g);
  Box *boxes;
  unsigned nb = cover(a, &g, &boxes);
  *lo = fclc_arena_alloc(a, sizeof **lo * d * (nb + 1u));
  *hi = fclc_arena_alloc(a, sizeof **hi * d * (nb + 1u));
  for (unsigned j = 0; j < nb; j++)
    for (unsigned k = 0; k < d; k++) {
      (*lo)[j * d + k] = boxes[j].lo[k];
      (*hi)[j * d + k] = boxes[j].hi[k];
    }
  return nb;
}
