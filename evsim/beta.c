/* beta.c: where --regen fuzzy gets its regeneration factor beta.
 *
 * A beta source is a function pointer with a context (evsim.h beta_fn), so
 * the simulator does not care which of the two implementations answers:
 *
 *  - compiled, the default: build/fis/evsim_fis.c, written at build time by
 *    `fclc compile --prefix evsim_fis` from models/flmrb.fcl, or from the
 *    model `make FLMRB=path/to/model.fcl` names, whatever its
 *    FUNCTION_BLOCK is called, and linked in, so the binary needs no file
 *    at run time.  build/fis/evsim_fis_map.h (fisgen.c) says which signal
 *    each of its inputs reads, bound by the same fis_bind as --fis;
 *  - run time, `--fis FILE.fcl`: any FCL file, read by fclc's front end
 *    (libfclc.h, linked from build/libfclc.a) and evaluated by the exact
 *    reference evaluator runtime/fz_eval.c.
 * tests/evsim_fuzzy_paths.sh checks that the two give the same numbers for
 * models/flmrb.fcl.
 *
 * Inputs are evsim's signals by name (fis.c, FIS_SIGNALS); the output is
 * the one named beta, or the only one.  The FIS's own contract applies to
 * what it is given: an input beyond its RANGE is clamped to it, a NaN
 * input gives the DEFAULT; sim.c then holds beta in [0, 1] (NaN: 0).
 */
#include "evsim.h"

#include <stdlib.h>
#include <string.h>

#include "evsim_fis.h"
#include "evsim_fis_map.h"
#include "fz_eval.h"
#include "libfclc.h"

const char beta_compiled_source[] = EVSIM_FIS_SOURCE;
const char beta_compiled_block[] = EVSIM_FIS_BLOCK;

typedef struct {
  const fz_model *m;       /* NULL: the compiled model, not yet loaded     */
  fis_binding bind;
  fz_options opt;
  double *in, *out;
  void *ws;
  size_t ws_size;
  char *name;
  bool borrowed;           /* m is the caller's (beta_open_model)          */
} fis_ctx;

/* fclc's loader keeps every model of the process in one arena that
 * fclc_release frees at once: models are released when the last user is
 * done (compare holds two). */
static int fis_users;

const fz_model *fis_load(const char *path, const char *block) {
  const fz_model *m = fclc_load(path, block);
  if (m)
    fis_users++;
  else if (fis_users == 0)
    fclc_release();
  return m;
}

void fis_unload(void) {
  if (fis_users > 0 && --fis_users == 0)
    fclc_release();
}

static double fis_beta(void *ctx, const double *sig) {
  fis_ctx *c = ctx;
  for (int k = 0; k < c->bind.nin; k++)
    c->in[k] = sig[c->bind.sig[k]];
  for (unsigned o = 0; o < c->m->noutputs; o++)
    c->out[o] = 0; /* DEFAULT NC: no previous value, so 0 (friction only) */
  fz_eval(c->m, &c->opt, c->in, c->out, c->ws, c->ws_size);
  return c->out[c->bind.out];
}

static double compiled_beta(void *ctx, const double *sig) {
  evsim_fis_d_inputs in;
  evsim_fis_d_outputs out;
  (void)ctx;
  memset(&out, 0, sizeof out);
#define X(field, s) in.field = sig[s];
  EVSIM_FIS_INPUTS(X)
#undef X
  evsim_fis_d_eval(&in, &out);
  return out.EVSIM_FIS_OUTPUT;
}

static void fis_release(void *ctx) {
  fis_ctx *c = ctx;
  if (c->m && !c->borrowed)
    fis_unload();
  fis_binding_free(&c->bind);
  free(c->in);
  free(c->out);
  free(c->ws);
  free(c->name);
  free(c);
}

/* The evaluator's arrays for c->m. */
static void fis_ready(fis_ctx *c) {
  const fz_model *m = c->m;
  c->opt.centroid = FZ_CENTROID_EXACT;
  c->in = xcalloc(m->ninputs, sizeof *c->in);
  c->out = xcalloc(m->noutputs, sizeof *c->out);
  c->ws_size = fz_workspace_size(m);
  c->ws = xmalloc(c->ws_size);
}

static bool open_fis(beta_source *b, const char *path) {
  fis_ctx *c;
  const fz_model *m = fis_load(path, NULL);
  if (!m)
    return false; /* fclc printed why */
  c = xcalloc(1, sizeof *c);
  c->m = m;
  if (!fis_bind(m, path, &c->bind)) {
    fis_release(c);
    return false;
  }
  fis_ready(c);
  c->name = xmalloc(strlen(path) + 40);
  sprintf(c->name, "%s (run-time evaluator)", path);
  b->fn = fis_beta;
  b->ctx = c;
  b->name = c->name;
  b->need = c->bind.need;
  b->release = fis_release;
  return true;
}

bool beta_open_model(beta_source *b, const fz_model *m, const char *name) {
  fis_ctx *c = xcalloc(1, sizeof *c);
  memset(b, 0, sizeof *b);
  if (!fis_bind(m, name, &c->bind)) {
    fis_release(c);
    return false;
  }
  c->m = m;
  fis_ready(c);
  c->name = xstrdup(name);
  b->fn = fis_beta;
  b->ctx = c;
  b->name = c->name;
  b->need = c->bind.need;
  b->release = fis_release;
  /* not loaded by fis_load: fis_release must not unload it */
  c->borrowed = true;
  return true;
}

bool beta_open(beta_source *b, const char *fis_path) {
  fis_ctx *c;
  memset(b, 0, sizeof *b);
  if (fis_path)
    return open_fis(b, fis_path);
  c = xcalloc(1, sizeof *c);
  c->name = xmalloc(strlen(EVSIM_FIS_SHOWN) + 40);
  sprintf(c->name, "%s (compiled by fclc)", EVSIM_FIS_SHOWN);
  b->fn = compiled_beta;
  b->ctx = c;
  b->name = c->name;
  b->need = EVSIM_FIS_NEED;
  b->release = fis_release;
  return true;
}

void beta_close(beta_source *b) {
  if (b->release)
    b->release(b->ctx);
  memset(b, 0, sizeof *b);
}

const fz_model *beta_model(beta_source *b, const fis_binding **bind) {
  fis_ctx *c = b->ctx;
  size_t len;
  char *text;
  bool same;
  if (c->m) {
    *bind = &c->bind;
    return c->m;
  }
  /* the compiled model: its source again, checked to be what was compiled */
  text = read_file(EVSIM_FIS_SOURCE, &len);
  if (!text) {
    diag_note(NULL, 0, "the rule degrees of the compiled model need its FCL file; pass "
              "--fis FILE.fcl to read the model from another place");
    return NULL;
  }
  same = fis_hash(text, len) == EVSIM_FIS_HASH;
  free(text);
  if (!same) {
    diag_error(EVSIM_FIS_SOURCE, 0, "this is not the file evsim was compiled from (it changed "
               "since): rebuild evsim (make), or pass --fis %s", EVSIM_FIS_SOURCE);
    return NULL;
  }
  c->m = fis_load(EVSIM_FIS_SOURCE, EVSIM_FIS_BLOCK);
  if (!c->m)
    return NULL;
  if (!fis_bind(c->m, EVSIM_FIS_SOURCE, &c->bind)) {
    fis_unload();
    c->m = NULL;
    return NULL;
  }
  *bind = &c->bind;
  return c->m;
}
