/* beta.c: where --regen fuzzy gets its regeneration factor beta.
 *
 * A beta source is a function pointer with a context (evsim.h beta_fn), so
 * the simulator does not care which of the two implementations answers:
 *
 *  - compiled, the default: build/gen/flmrb.c, written at build time by
 *    `fclc compile models/flmrb.fcl` (table back end) and linked in, so the
 *    binary needs no file at run time;
 *  - run time, `--fis FILE.fcl`: any FCL file, read by fclc's front end
 *    (libfclc.h, linked from build/libfclc.a) and evaluated by the exact
 *    reference evaluator runtime/fz_eval.c.
 * tests/evsim_fuzzy_paths.sh checks that the two give the same numbers for
 * models/flmrb.fcl.
 *
 * The FIS's three inputs are found by name (a / accel / acceleration,
 * jerk, inclination / grade / slope) and otherwise taken in declaration
 * order, with a note; the output is the one named beta, or the only one.
 */
#include "evsim.h"

#include <stdlib.h>
#include <string.h>

#include "flmrb.h"
#include "fz_eval.h"
#include "libfclc.h"

typedef struct {
  const fz_model *m;
  fz_options opt;
  int in_slot[3];      /* model input index of a, jerk, inclination */
  int out_index;
  double *in, *out;
  void *ws;
  size_t ws_size;
  char *name;
} fis_ctx;

static double fis_beta(void *ctx, double a_g, double jerk, double grade) {
  fis_ctx *c = ctx;
  double v[3] = {a_g, jerk, grade};
  for (int k = 0; k < 3; k++)
    c->in[c->in_slot[k]] = v[k];
  c->out[c->out_index] = 0;
  fz_eval(c->m, &c->opt, c->in, c->out, c->ws, c->ws_size);
  return c->out[c->out_index];
}

static void fis_release(void *ctx) {
  fis_ctx *c = ctx;
  free(c->in);
  free(c->out);
  free(c->ws);
  free(c->name);
  free(c);
  fclc_release();
}

static bool name_is(const char *s, const char *const *names) {
  for (; *names; names++)
    if (strcmp(s, *names) == 0)
      return true;
  return false;
}

static bool open_fis(beta_source *b, const char *path) {
  static const char *const a_names[] = {"a", "accel", "acceleration", NULL};
  static const char *const j_names[] = {"jerk", NULL};
  static const char *const i_names[] = {"inclination", "grade", "slope", NULL};
  static const char *const *const names[3] = {a_names, j_names, i_names};
  const fz_model *m = fclc_load(path, NULL);
  fis_ctx *c;
  bool by_name = true;
  if (!m)
    return false; /* fclc printed why */
  if (m->ninputs != 3) {
    diag_error(path, 0, "--regen fuzzy needs a FIS with 3 inputs (acceleration [g], jerk "
               "[m/s^3], inclination [%%]); '%s' has %u", m->name, (unsigned)m->ninputs);
    fclc_release();
    return false;
  }
  c = xcalloc(1, sizeof *c);
  c->m = m;
  c->opt.centroid = FZ_CENTROID_EXACT;
  for (int k = 0; k < 3; k++) {
    c->in_slot[k] = -1;
    for (int i = 0; i < 3; i++)
      if (name_is(m->vars[m->inputs[i]].name, names[k]))
        c->in_slot[k] = i;
    by_name &= c->in_slot[k] >= 0;
  }
  if (!by_name) {
    for (int k = 0; k < 3; k++)
      c->in_slot[k] = k;
    diag_note(path, 0, "inputs not named a, jerk, inclination: taking '%s', '%s', '%s' in "
              "that order", m->vars[m->inputs[0]].name, m->vars[m->inputs[1]].name,
              m->vars[m->inputs[2]].name);
  }
  c->out_index = m->noutputs == 1 ? 0 : -1;
  for (int o = 0; o < m->noutputs; o++)
    if (strcmp(m->vars[m->outputs[o]].name, "beta") == 0)
      c->out_index = o;
  if (c->out_index < 0) {
    diag_error(path, 0, "'%s' has %u outputs and none is named 'beta'", m->name,
               (unsigned)m->noutputs);
    free(c);
    fclc_release();
    return false;
  }
  c->in = xcalloc(m->ninputs, sizeof *c->in);
  c->out = xcalloc(m->noutputs, sizeof *c->out);
  c->ws_size = fz_workspace_size(m);
  c->ws = xmalloc(c->ws_size);
  c->name = xmalloc(strlen(path) + 40);
  sprintf(c->name, "%s (run-time evaluator)", path);
  b->fn = fis_beta;
  b->ctx = c;
  b->name = c->name;
  b->release = fis_release;
  return true;
}

static double compiled_beta(void *ctx, double a_g, double jerk, double grade) {
  flmrb_d_inputs in = {a_g, jerk, grade};
  flmrb_d_outputs out = {0};
  (void)ctx;
  flmrb_d_eval(&in, &out);
  return out.beta;
}

bool beta_open(beta_source *b, const char *fis_path) {
  memset(b, 0, sizeof *b);
  if (fis_path)
    return open_fis(b, fis_path);
  b->fn = compiled_beta;
  b->name = "models/flmrb.fcl (compiled by fclc)";
  return true;
}

void beta_close(beta_source *b) {
  if (b->release)
    b->release(b->ctx);
  memset(b, 0, sizeof *b);
}
