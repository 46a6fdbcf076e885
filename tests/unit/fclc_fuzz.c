/* fclc_fuzz.c: libFuzzer targets for fclc (make fuzz), one per stage, and
 * their replay for make check.
 *
 *   -DFCLC_FUZZ=1  parse: every input is parsed and checked as an FCL file,
 *                  diagnostics off, everything it allocated freed again.
 *   -DFCLC_FUZZ=2  eval: every model the input holds (up to 4) is
 *                  evaluated by fz_eval on a few inputs (the corners, the
 *                  middle, points drawn from the input's bytes, a NaN) in
 *                  the exact mode and three sampled ones; every output must
 *                  be finite and inside its RANGE (a weighted Sugeno output
 *                  only finite), or its DEFAULT.
 *   -DFCLC_FUZZ=3  emit: every back end prints each model (up to 2) into
 *                  memory: the table and unrolled C printers, and the fcl
 *                  and fuzzylite FCL printers, whose output must read back
 *                  (fclc_load_buffer) into a model that fz_eval finds equal,
 *                  bit for bit, on the inputs above; and the .fis printer.
 *                  The C is compiled outside the target, over the corpus it
 *                  grows (make fuzz-cc: cc -fsyntax-only on each file),
 *                  where a compiler per input does not slow the search.
 *   without        a program that runs every file named on its command line
 *                  through all three (tests/fclc_fuzz_regress.sh).
 * ASan and UBSan watch; a violated check aborts with a message.  A crash
 * found becomes a file in tests/fclc/fuzz-regress/, named for the bug.
 */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emit.h"
#include "fclc.h"
#include "libfclc.h"
#include "fz_eval.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FAIL(...)                    \
  do {                               \
    fprintf(stderr, "fclc_fuzz: "); \
    fprintf(stderr, __VA_ARGS__);    \
    fprintf(stderr, "\n");           \
    abort();                         \
  } while (0)

/* ---------------------------------------------------------------- parse */

static int fuzz_parse(const uint8_t *data, size_t size) {
  fclc_check_buffer("fuzz.fcl", (const char *)data, size, true);
  return 0;
}

/* ---------------------------------------------------------------- inputs */

enum { MAX_MODELS_EVAL = 4, MAX_MODELS_EMIT = 2, MAX_IO = 64, NPOINTS = 9 };

static uint64_t seed_of(const uint8_t *data, size_t size) {
  uint64_t h = 1469598103934665603u;
  for (size_t i = 0; i < size; i++) h = (h ^ data[i]) * 1099511628211u;
  return h | 1;
}

static double urand(uint64_t *s) {
  *s ^= *s << 13;
  *s ^= *s >> 7;
  *s ^= *s << 17;
  return (double)(*s >> 11) * (1.0 / 9007199254740992.0);
}

/* Input point p of NPOINTS: min, max, middle, NaN in the first input, then
 * uniform draws over the range, widened by a tenth on each side when wide
 * (outside a RANGE inputs are clamped; without one, jFuzzyLogic's models
 * take them as they are, and a dialect that must state a RANGE cannot say
 * the same there). */
static void point(const fz_model *m, unsigned p, uint64_t *s, double *in, int wide) {
  for (unsigned k = 0; k < m->ninputs; k++) {
    const fz_var *v = &m->vars[m->inputs[k]];
    double lo = isfinite(v->min) ? v->min : -1e3, hi = isfinite(v->max) ? v->max : 1e3;
    double w = hi - lo, u = urand(s), f = wide ? 0.1 : 0.0;
    in[k] = p == 0 ? lo : p == 1 ? hi : p == 2 ? lo + 0.5 * w
          : p == 3 ? (k == 0 ? (double)NAN : lo) : lo - f * w + (1 + 2 * f) * w * u;
    if (!isfinite(in[k]) && p != 3) in[k] = 0.5 * lo + 0.5 * hi;
  }
}

static const fz_options modes[4] = {{FZ_CENTROID_EXACT, 0, FZ_SAMPLE_MIDPOINT, 0.0},
                                    {FZ_CENTROID_SAMPLED, 100, FZ_SAMPLE_MIDPOINT, 1e-6},
                                    {FZ_CENTROID_SAMPLED, 37, FZ_SAMPLE_LEFT, 0.0},
                                    {FZ_CENTROID_SAMPLED, 11, FZ_SAMPLE_EDGES, 0.0}};

/* What out[] holds before a call: an NC output must keep it. */
#define PREV 0.123456789

/* Evaluates m on point p in mode o into out; returns 0, or -1 when the
 * model is too big for this target. */
static int eval_point(const fz_model *m, const fz_options *o, const double *in, double *out,
                      void *ws, size_t wsn) {
  for (unsigned k = 0; k < m->noutputs; k++) out[k] = PREV;
  if (fz_eval(m, o, in, out, ws, wsn) != 0) FAIL("fz_eval refused its own workspace size");
  return 0;
}

/* The output contract of fz_eval.h. */
static void check_output(const fz_model *m, unsigned k, double y, const double *in, int mode) {
  const fz_var *v = &m->vars[m->outputs[k]];
  if (v->default_kind == FZ_DEFAULT_NC && y == PREV) return;
  if (v->default_kind == FZ_DEFAULT_NAN && isnan(y)) return;
  if (v->default_kind != FZ_DEFAULT_NAN && y == v->default_value) return;
  if (!isfinite(y))
    FAIL("output '%s' is %g (mode %d, first input %.17g)", v->name, y, mode, m->ninputs ? in[0] : 0.0);
  if (v->method == FZ_METHOD_WAVG || v->method == FZ_METHOD_WSUM) return;
  if (!(y >= v->min && y <= v->max))
    FAIL("output '%s' = %.17g is outside [%.17g, %.17g] (mode %d, first input %.17g)", v->name, y,
         v->min, v->max, mode, m->ninputs ? in[0] : 0.0);
}

static void *workspace(const fz_model *m, size_t *n) {
  *n = fz_workspace_size(m);
  void *ws = malloc(*n);
  if (!ws) FAIL("no memory for a workspace of %zu bytes", *n);
  return ws;
}

/* ---------------------------------------------------------------- eval */

static int fuzz_eval(const uint8_t *data, size_t size) {
  fclc_diag_reset(DIAG_NOTHING);
  Arena *a = fclc_arena_new();
  const fz_model *const *ms;
  int n = fclc_load_buffer(a, "fuzz.fcl", (const char *)data, size, &ms);
  uint64_t s = seed_of(data, size);
  for (int i = 0; i < n && i < MAX_MODELS_EVAL; i++) {
    const fz_model *m = ms[i];
    if (m->ninputs > MAX_IO || m->noutputs > MAX_IO) continue;
    size_t wsn;
    void *ws = workspace(m, &wsn);
    double in[MAX_IO + 1], out[MAX_IO + 1];
    for (unsigned p = 0; p < NPOINTS; p++) {
      point(m, p, &s, in, 1);
      for (int mo = 0; mo < 4; mo++) {
        eval_point(m, &modes[mo], in, out, ws, wsn);
        for (unsigned k = 0; k < m->noutputs; k++) check_output(m, k, out[k], in, mo);
      }
      for (unsigned k = 0; k < m->ninputs; k++) /* memberships: no crash, no UB */
        for (unsigned t = 0; t < m->vars[m->inputs[k]].nterms; t++)
          (void)fz_membership(m, m->vars[m->inputs[k]].first_term + t, in[k], in);
    }
    free(ws);
  }
  fclc_diag_set_source("<input>", "", 0);
  fclc_arena_free(a);
  return 0;
}

/* ---------------------------------------------------------------- emit */

/* A printer's output in memory. */
typedef struct {
  char *buf;
  size_t len;
  FILE *f;
} mem;

static void mem_open(mem *b) {
  b->buf = NULL;
  b->len = 0;
  b->f = open_memstream(&b->buf, &b->len);
  if (!b->f) FAIL("open_memstream");
}

static void mem_close(mem *b) {
  if (b->f && fclose(b->f) != 0) FAIL("fclose of a memory stream");
  b->f = NULL;
}

/* Same numbers, NaN included, to tol of the output's scale (as be_agree). */
static int same(const fz_var *v, double x, double y, double tol) {
  if (isnan(x) || isnan(y)) return isnan(x) && isnan(y);
  if (x == y) return 1;
  double scale = fmax(1.0, fmax(isfinite(v->min) ? fabs(v->min) : 0.0, isfinite(v->max) ? fabs(v->max) : 0.0));
  return fabs(x - y) <= tol * scale;
}

/* The printed FCL must read back to a model that evaluates the same: bit
 * for bit from the IEC printer, to 1e-12 from fuzzylite's, which writes a
 * COGS over singletons as a weighted average of Constant terms. */
static void check_reread(const fz_model *m, const mem *b, const char *what, uint64_t seed) {
  double tol = strcmp(what, "fcl") == 0 ? 0.0 : 1e-12;
  fclc_diag_reset(DIAG_ERRORS_ONLY); /* why it does not read back, when it does not */
  Arena *a = fclc_arena_new();
  const fz_model *const *ms;
  int n = fclc_load_buffer(a, what, b->buf, b->len, &ms);
  if (n != 1) {
    fwrite(b->buf, 1, b->len, stderr);
    FAIL("--emit %s of model '%s' does not read back (%d models)", what, m->name, n);
  }
  const fz_model *r = ms[0];
  if (r->ninputs != m->ninputs || r->noutputs != m->noutputs)
    FAIL("--emit %s of '%s': %u/%u inputs/outputs read back as %u/%u", what, m->name, m->ninputs,
         m->noutputs, r->ninputs, r->noutputs);
  size_t wm, wr;
  void *wsm = workspace(m, &wm), *wsr = workspace(r, &wr);
  double in[MAX_IO + 1], om[MAX_IO + 1], orr[MAX_IO + 1];
  uint64_t s = seed;
  for (unsigned p = 0; p < NPOINTS; p++) {
    point(m, p, &s, in, 0);
    for (int mo = 0; mo < 2; mo++) {
      eval_point(m, &modes[mo], in, om, wsm, wm);
      eval_point(r, &modes[mo], in, orr, wsr, wr);
      for (unsigned k = 0; k < m->noutputs; k++)
        if (!same(&m->vars[m->outputs[k]], om[k], orr[k], tol))
          FAIL("--emit %s of '%s': output '%s' is %.17g, read back %.17g (mode %d, first input %.17g)",
               what, m->name, m->vars[m->outputs[k]].name, om[k], orr[k], mo, m->ninputs ? in[0] : 0.0);
    }
  }
  free(wsm);
  free(wsr);
  fclc_diag_set_source("<input>", "", 0);
  fclc_arena_free(a);
}

static int fuzz_emit(const uint8_t *data, size_t size) {
  fclc_diag_reset(DIAG_NOTHING);
  Arena *a = fclc_arena_new();
  const fz_model *const *ms;
  int n = fclc_load_buffer(a, "fuzz.fcl", (const char *)data, size, &ms);
  uint64_t seed = seed_of(data, size);
  for (int i = 0; i < n && i < MAX_MODELS_EMIT; i++) {
    const fz_model *m = ms[i];
    if (m->ninputs > MAX_IO || m->noutputs > MAX_IO || m->nvars == 0) continue;
    static int (*const emitters[])(const fz_model *, const emit_opts *, FILE *, FILE *) = {
        emit_table, emit_unrolled, emit_fcl, emit_fuzzylite, emit_fis};
    for (int k = 0; k < EMIT_KIND_COUNT; k++) {
      emit_opts o;
      memset(&o, 0, sizeof o);
      o.kind = (emit_kind)k;
      o.real = (emit_real)((seed >> 7) % EMIT_REAL_COUNT);
      o.centroid = modes[0];
      o.prefix = "fz_x";
      o.source = "fuzz.fcl";
      o.header_name = "fuzz.h";
      mem c, h = {0};
      mem_open(&c);
      if (k == EMIT_TABLE || k == EMIT_UNROLLED) mem_open(&h);
      int rc = emitters[k](m, &o, c.f, h.f);
      mem_close(&c);
      mem_close(&h);
      fclc_diag_reset(DIAG_NOTHING); /* an emitter may refuse a model, with a message */
      if (rc == 0 && (k == EMIT_FCL || k == EMIT_FUZZYLITE))
        check_reread(m, &c, k == EMIT_FCL ? "fcl" : "fuzzylite", seed);
      free(c.buf);
      free(h.buf);
      emit_release();
    }
    fclc_diag_reset(DIAG_NOTHING);
  }
  fclc_diag_set_source("<input>", "", 0);
  fclc_arena_free(a);
  return 0;
}

/* ---------------------------------------------------------------- entries */

#if defined(FCLC_FUZZ) && FCLC_FUZZ == 1
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return fuzz_parse(data, size); }
#elif defined(FCLC_FUZZ) && FCLC_FUZZ == 2
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return fuzz_eval(data, size); }
#elif defined(FCLC_FUZZ) && FCLC_FUZZ == 3
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return fuzz_emit(data, size); }
#else
/* The replay: each file through every target. */
int main(int argc, char **argv) {
  for (int i = 1; i < argc; i++) {
    FILE *f = fopen(argv[i], "rb");
    if (!f) {
      fprintf(stderr, "fclc_fuzz: cannot open '%s'\n", argv[i]);
      return 2;
    }
    size_t cap = 1 << 16, n = 0;
    uint8_t *buf = malloc(cap);
    for (size_t got; buf && (got = fread(buf + n, 1, cap - n, f)) > 0;) {
      n += got;
      if (n == cap) buf = realloc(buf, cap *= 2);
    }
    fclose(f);
    if (!buf) return 2;
    fuzz_parse(buf, n);
    fuzz_eval(buf, n);
    fuzz_emit(buf, n);
    free(buf);
  }
  return 0;
}
#endif
