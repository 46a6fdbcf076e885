/* fis.c: what a fuzzy system (FIS) sees of evsim and evsim of it: the
 * signals a FIS may read, by input name (FIS_SIGNALS in evsim.h, the
 * README's --fis contract), the binding of a model's inputs and output to
 * them, and the rules' firing degrees of one sample, which --rule-stats
 * and tune read.  (Loading a model is beta.c's: fis_load.)
 *
 * One binding serves the compiled model (build/fis/evsim_fis_map.h is
 * written by fisgen.c with fis_bind, at build time) and --fis (at run
 * time), so the two read the same signals from the same names.
 */
#include "evsim.h"

#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fz_eval.h"

const fis_signal_desc fis_signals[SIG_COUNT] = {
#define X(e, name, unit, aliases, kind, what) {name, unit, aliases, kind, what},
    FIS_SIGNALS(X)
#undef X
};

/* Is name one of the space-separated words of list (case-insensitively)? */
static bool in_list(const char *name, const char *list) {
  size_t n = strlen(name);
  for (const char *p = list; *p;) {
    size_t w = strcspn(p, " ");
    if (w == n && strncasecmp(p, name, n) == 0)
      return true;
    p += w;
    p += strspn(p, " ");
  }
  return false;
}

int fis_signal_find(const char *name) {
  for (int s = 0; s < SIG_COUNT; s++)
    if (strcasecmp(name, fis_signals[s].name) == 0 || in_list(name, fis_signals[s].aliases))
      return s;
  return -1;
}

void fis_signals_help(FILE *fp, const char *indent) {
  for (int s = 0; s < SIG_COUNT; s++) {
    const fis_signal_desc *d = &fis_signals[s];
    fprintf(fp, "%s%s [%s]", indent, d->name, d->unit);
    for (const char *p = d->aliases; *p;) {
      size_t w = strcspn(p, " ");
      fprintf(fp, ", %.*s", (int)w, p);
      p += w;
      p += strspn(p, " ");
    }
    fprintf(fp, ": %s\n", d->what);
  }
}

bool fis_bind(const fz_model *m, const char *path, fis_binding *b) {
  bool ok = true;
  memset(b, 0, sizeof *b);
  b->nin = m->ninputs;
  b->sig = xcalloc(m->ninputs ? m->ninputs : 1, sizeof *b->sig);
  for (unsigned i = 0; i < m->ninputs; i++) {
    const char *name = m->vars[m->inputs[i]].name;
    int s = fis_signal_find(name);
    b->sig[i] = s;
    if (s < 0) {
      diag_error(path, 0, "input '%s' of FUNCTION_BLOCK '%s' is not a signal evsim provides "
                 "(evsim run --help lists them: a, jerk, inclination, speed, power, soc, "
                 "battery_power)", name, m->name);
      ok = false;
    } else {
      b->need |= 1u << s;
    }
  }
  if (m->ninputs == 0) {
    diag_error(path, 0, "FUNCTION_BLOCK '%s' has no input", m->name);
    ok = false;
  }
  b->out = m->noutputs == 1 ? 0 : -1;
  for (unsigned o = 0; o < m->noutputs; o++)
    if (strcmp(m->vars[m->outputs[o]].name, "beta") == 0)
      b->out = (int)o;
  if (b->out < 0) {
    diag_error(path, 0, "FUNCTION_BLOCK '%s' has %u outputs and none is named 'beta'", m->name,
               (unsigned)m->noutputs);
    ok = false;
  } else if (strcmp(m->vars[m->outputs[b->out]].name, "beta") != 0) {
    diag_note(path, 0, "the output '%s' is taken as beta (the only one)",
              m->vars[m->outputs[b->out]].name);
  }
  if (!ok)
    fis_binding_free(b);
  return ok;
}

void fis_binding_free(fis_binding *b) {
  free(b->sig);
  memset(b, 0, sizeof *b);
}

uint64_t fis_hash(const char *text, size_t len) {
  uint64_t h = 1469598103934665603ull;   /* FNV-1a, 64 bits */
  for (size_t i = 0; i < len; i++) {
    h ^= (unsigned char)text[i];
    h *= 1099511628211ull;
  }
  return h;
}

/* ---- firing degrees --------------------------------------------------- */

int fis_degrees(const fz_model *m, const double *in, double *deg, unsigned *fired) {
  double x[FIS_MAX_INPUTS];
  int n = 0;
  if (m->ninputs > FIS_MAX_INPUTS)
    return -1;
  /* the inputs as fz_eval reads them: clamped to an explicit RANGE; a NaN
   * fires nothing */
  for (unsigned k = 0; k < m->ninputs; k++) {
    const fz_var *v = &m->vars[m->inputs[k]];
    x[k] = in[k];
    if (x[k] != x[k])
      return 0;
    if (v->has_range && x[k] < v->min)
      x[k] = v->min;
    else if (v->has_range && x[k] > v->max)
      x[k] = v->max;
  }
  for (unsigned r = 0; r < m->nrules; r++) {
    double d = m->rules[r].weight * fz_rule_degree(m, r, x);
    if (d > 0 && d >= m->min_degree) {
      deg[n] = d;
      fired[n++] = r;
    }
  }
  return n;
}
