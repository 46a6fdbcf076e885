/* load.c: the loader, libfclc.h's entry points: reads a file and runs the
 * front end's stages on it in order, each once, one way:
 *
 *   fclc_read_file (fileio.c) -> fclc_parse (lexer.l, parser.y: the syntax
 *   tree of ast.c) -> fclc_sema_file (sema.c: names resolved, everything
 *   checked, one flat fz_model per FUNCTION_BLOCK) -> the caller.
 *
 * Each stage calls only what comes after it (sema.c's coverage warnings
 * call the coverage analysis, which reads only the model), and none calls a
 * command, so the front end links alone (build/libfclc.a) into fclc, evsim
 * and the tests.  Everything a load allocates comes from one arena, freed
 * by fclc_release.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"

static Arena *loader_arena;

const char *fclc_version(void) { return FCLC_VERSION; }

void fclc_configure(const fclc_options *opt)
{
  fclc_show show = opt ? opt->show : FCLC_SHOW_ALL;
  fclc_diag_reset(show == FCLC_SHOW_NOTHING  ? DIAG_NOTHING
             : show == FCLC_SHOW_ERRORS ? DIAG_ERRORS_ONLY
                                        : DIAG_ALL);
  fclc_set_dialect(opt ? opt->dialect : FZ_DIALECT_IEC);
}

int fclc_errors(void) { return fclc_diag_errors(); }
int fclc_warnings(void) { return fclc_diag_warnings(); }

char *fclc_load_text(Arena *a, const char *path, size_t *len)
{
  char msg[FCLC_IO_MSG];
  char *buf = fclc_read_file(path, len, msg, sizeof msg);
  if (!buf) {
    fclc_diag_fatal("%s", msg);
    return NULL;
  }
  char *text = fclc_arena_strndup(a, buf, *len);
  free(buf);
  return text;
}

/* The FCL source in the arena; NULL after an error. */
static char *read_source(Arena *a, const char *path, size_t *len)
{
  char *text = fclc_load_text(a, path, len);
  /* a UTF-8 byte order mark reads as blanks, keeping columns */
  if (text && *len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0) memset(text, ' ', 3);
  return text;
}

static int load(Arena *a, const char *path, const char *text, size_t len, fz_model ***models)
{
  Parser p = {0};
  p.arena = a;
  fclc_diag_set_source(path, text, len);
  int n = fclc_parse(&p, text, len) > 0 ? -1 : fclc_sema_file(&p, models);
  if (n >= 0)
    for (int i = 0; i < n; i++) (*models)[i]->source = path;
  fclc_diag_end(); /* the file's diagnostics are all out before a command's output */
  return n;
}

int fclc_load_all(const char *path, const fz_model *const **models)
{
  if (!loader_arena) loader_arena = fclc_arena_new();
  size_t len;
  char *text = read_source(loader_arena, path, &len);
  if (!text) return -1;
  fz_model **ms;
  const char *p =
      strcmp(path, "-") == 0 ? "<stdin>" : fclc_arena_strndup(loader_arena, path, strlen(path));
  int n = load(loader_arena, p, text, len, &ms);
  if (n < 0) return -1;
  *models = (const fz_model *const *)ms;
  return n;
}

const fz_model *fclc_load(const char *path, const char *block)
{
  const fz_model *const *ms;
  int n = fclc_load_all(path, &ms);
  if (n < 0) return NULL;
  char names[256];
  size_t k = 0;
  names[0] = '\0';
  for (int i = 0; i < n && k < sizeof names - 40; i++)
    k += (size_t)snprintf(names + k, sizeof names - k, "%s'%s'", i ? ", " : "", ms[i]->name);
  if (block) {
    for (int i = 0; i < n; i++)
      if (strcmp(ms[i]->name, block) == 0) return ms[i];
    fclc_diag_fatal("'%s' has no FUNCTION_BLOCK '%s' (it has %s)", path, block, names);
    return NULL;
  }
  if (n != 1) {
    fclc_diag_fatal("'%s' has %d FUNCTION_BLOCKs (%s): choose one with --block NAME", path, n, names);
    return NULL;
  }
  return ms[0];
}

void fclc_release(void)
{
  fclc_diag_set_source("<input>", "", 0); /* diag keeps the text, freed here */
  fclc_arena_free(loader_arena);
  loader_arena = NULL;
}

int fclc_load_buffer(Arena *a, const char *name, const char *text, size_t len,
                     const fz_model *const **models)
{
  fz_model **ms;
  int n = load(a, name, text, len, &ms);
  if (n >= 0) *models = (const fz_model *const *)ms;
  return n;
}

int fclc_check_buffer(const char *name, const char *buf, size_t len, bool quiet)
{
  fclc_diag_reset(quiet ? DIAG_NOTHING : DIAG_ALL);
  Arena *a = fclc_arena_new();
  char *text = fclc_arena_strndup(a, buf, len);
  fz_model **ms;
  load(a, name, text, len, &ms);
  int errors = fclc_diag_errors();
  fclc_diag_set_source("<input>", "", 0);
  fclc_arena_free(a);
  return errors;
}

/* The model in float for the float general path (runtime/fz_eval_f.c): the
 * same arrays, each real rounded to float (a value beyond the floats
 * becomes +-inf, as a float build of the generated data would hold it). */
const fz_model_f *fclc_model_float(const fz_model *m)
{
  if (!loader_arena) loader_arena = fclc_arena_new();
  Arena *a = loader_arena;
  fz_model_f *f = fclc_arena_alloc(a, sizeof *f);
  fz_var_f *v = fclc_arena_alloc(a, sizeof *v * (m->nvars ? m->nvars : 1u));
  fz_rule_f *r = fclc_arena_alloc(a, sizeof *r * (m->nrules ? m->nrules : 1u));
  float *p = fclc_arena_alloc(a, sizeof *p * (m->nparams ? m->nparams : 1u));
  for (unsigned k = 0; k < m->nvars; k++) {
    const fz_var *x = &m->vars[k];
    v[k] = (fz_var_f){ .name = x->name, .kind = x->kind, .has_range = x->has_range,
                       .first_term = x->first_term, .nterms = x->nterms, .min = (float)x->min,
                       .max = (float)x->max, .method = x->method, .accu = x->accu,
                       .default_kind = x->default_kind, .default_value = (float)x->default_value,
                       .doc = x->doc };
  }
  for (unsigned k = 0; k < m->nrules; k++) {
    const fz_rule *x = &m->rules[k];
    r[k] = (fz_rule_f){ .first_code = x->first_code, .ncode = x->ncode,
                        .first_concl = x->first_concl, .nconcl = x->nconcl, .block = x->block,
                        .weight = (float)x->weight, .number = x->number, .line = x->line };
  }
  for (uint32_t k = 0; k < m->nparams; k++)
    p[k] = (float)m->params[k];
  *f = (fz_model_f){ .name = m->name, .source = m->source, .dialect = m->dialect,
                     .min_degree = (float)m->min_degree, .nvars = m->nvars, .nterms = m->nterms,
                     .nblocks = m->nblocks, .nparams = m->nparams, .ncode = m->ncode,
                     .nconcls = m->nconcls, .nrules = m->nrules, .vars = v, .terms = m->terms,
                     .params = p, .param_var = m->param_var, .blocks = m->blocks, .rules = r,
                     .code = m->code, .concls = m->concls, .ninputs = m->ninputs,
                     .noutputs = m->noutputs, .inputs = m->inputs, .outputs = m->outputs };
  return f;
}
