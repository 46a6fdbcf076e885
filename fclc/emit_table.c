/* emit_table.c: `--emit table`, the model as const tables for runtime/fz_table.c.
 *
 * For a model in the fast subset (emit_plan.c) this prints the plan: each
 * input's breakpoints and cell candidates, the dense rule grid or the rule
 * lists, each output's segments, and a wrapper fb_eval that copies the
 * caller's struct into arrays and calls the engine with scratch on its stack.
 * Any other model takes the general path, also printed here because the
 * unrolled back end shares it: the fz_model itself as const C data and a
 * wrapper that calls the reference evaluator (runtime/fz_eval.c), so every
 * model the front end accepts compiles, with the reference's own numbers.
 *
 * The header (emit_header) is the same for every C back end.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "emit.h"
#include "fclc.h"
#include "fz_table.h"

/* ---------------------------------------------------------------- printing */

typedef struct {
  FILE *f;
  int col;
} wrap;

static void wput(wrap *w, const char *s)
{
  int n = (int)strlen(s);
  if (w->col + n + 2 > 88) {
    fputs("\n ", w->f);
    w->col = 1;
  }
  fprintf(w->f, " %s,", s);
  w->col += n + 2;
}

static void arr_begin(FILE *f, const char *type, const char *pre, const char *name)
{
  fprintf(f, "static const %s %s_%s[] = {", type, pre, name);
}

static void arr_end(FILE *f, int n)
{
  fputs(n ? "\n};\n" : " 0 };\n", f);
}

/* reals read through a stride, so struct fields print directly */
static void arr_real_s(FILE *f, const emit_opts *o, const char *name, emit_vkind k, const fz_var *out,
                       const void *base, size_t stride, unsigned n)
{
  wrap w = { f, 100 };
  arr_begin(f, emit_vtype(o, k), o->prefix, name);
  for (unsigned i = 0; i < n; i++) {
    char b[64];
    double v;
    memcpy(&v, (const unsigned char *)base + i * stride, sizeof v);
    emit_vlit(b, sizeof b, o, k, v, out);
    wput(&w, b);
  }
  arr_end(f, (int)n);
}

static void arr_real(FILE *f, const emit_opts *o, const char *name, emit_vkind k, const fz_var *out,
                     const double *v, unsigned n)
{
  arr_real_s(f, o, name, k, out, v, sizeof *v, n);
}

/* unsigned values, read through a stride so struct fields print directly */
static void arr_uint(FILE *f, const char *type, const char *pre, const char *name,
                     const void *base, size_t stride, size_t size, unsigned n)
{
  wrap w = { f, 100 };
  arr_begin(f, type, pre, name);
  for (unsigned i = 0; i < n; i++) {
    const unsigned char *p = (const unsigned char *)base + i * stride;
    unsigned long v = size == 2 ? *(const uint16_t *)p
                    : size == 4 ? (unsigned long)*(const unsigned *)p
                                : *(const unsigned long *)p;
    char b[32];
    snprintf(b, sizeof b, "%lu", v);
    wput(&w, b);
  }
  arr_end(f, (int)n);
}

#define ARR_U(f, type, pre, name, arr, n) \
  arr_uint(f, type, pre, name, arr, sizeof *(arr), sizeof *(arr), n)
#define ARR_FIELD(f, type, pre, name, arr, field, n) \
  arr_uint(f, type, pre, name, &(arr)[0].field, sizeof *(arr), sizeof (arr)[0].field, n)

static const char *real_t(const emit_opts *o)
{
  return emit_vtype(o, V_DEG);
}

/* ---------------------------------------------------------------- header */

/* the text of the first [...] of a comment: the unit, by convention */
static int doc_unit(const char *doc, char *buf, size_t size)
{
  const char *a = doc ? strchr(doc, '[') : NULL, *b = a ? strchr(a, ']') : NULL;
  if (!a || !b || b == a + 1 || (size_t)(b - a) >= size)
    return 0;
  memcpy(buf, a + 1, (size_t)(b - a - 1));
  buf[b - a - 1] = 0;
  return 1;
}

/* a field's comment: the FCL comment, its unit, the range (and for q16
 * the range in Q16.16), and for an output its DEFAULT */
static void field_comment(FILE *h, const emit_opts *o, const fz_var *v, int output)
{
  char doc[320], unit[320], txt[320], lo[64], hi[64];
  emit_doc_text(doc, sizeof doc, v->doc ? v->doc : "");
  emit_doc_text(txt, sizeof txt, v->name);
  emit_num(lo, sizeof lo, v->min);
  emit_num(hi, sizeof hi, v->max);
  fprintf(h, " /* %s", *doc ? doc : txt);
  if (doc_unit(doc, unit, sizeof unit))
    fprintf(h, "; unit: %s", unit);
  if (output || v->has_range)
    fprintf(h, "; RANGE [%s, %s]", lo, hi);
  else
    fprintf(h, "; no RANGE: not clamped (terms over [%s, %s])", lo, hi);
  if (EMIT_Q16(o) && (output || v->has_range))
    fprintf(h, " = [%lld, %lld] in Q16.16", (long long)emit_q_scale(v->min, 16),
            (long long)emit_q_scale(v->max, 16));
  if (output) {
    char dv[64];
    emit_num(dv, sizeof dv, v->default_value);
    if (v->default_kind == FZ_DEFAULT_NC)
      fputs("; DEFAULT NC: keeps its value when no rule fires", h);
    else if (v->default_kind == FZ_DEFAULT_NAN || !(v->default_value - v->default_value == 0))
      fputs("; DEFAULT nan", h);
    else if (EMIT_Q16(o))
      fprintf(h, "; DEFAULT %s (%lld)", dv, (long long)emit_q_scale(v->default_value, 16));
    else
      fprintf(h, "; DEFAULT %s", dv);
  }
  fputs(" */\n", h);
}

void emit_header(const fz_model *m, const emit_opts *o, const emit_names *n, FILE *h)
{
  const char *p = o->prefix, *R = real_t(o);
  const int fast = o->result ? o->result->fast : 1, q16 = EMIT_Q16(o);
  char guard[300], txt[300];
  size_t j;
  strcpy(guard, "FCLC_");
  j = strlen(guard);
  for (const char *s = p; *s && j + 8 < sizeof guard; s++)
    guard[j++] = (char)(*s >= 'a' && *s <= 'z' ? *s - 'a' + 'A' : *s);
  strcpy(guard + j, "_H");
  emit_banner(h, o, "/*", " */");
  fprintf(h, "#ifndef %s\n#define %s\n\n", guard, guard);
  if (q16)
    fputs("#include <stdint.h>\n\n", h);
  fputs("#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n", h);

  emit_doc_text(txt, sizeof txt, m->name && *m->name ? m->name : "(unnamed)");
  fprintf(h, "/* FUNCTION_BLOCK %s: %u input%s, %u output%s; --emit %s, %s path.\n", txt,
          (unsigned)m->ninputs, m->ninputs == 1 ? "" : "s", (unsigned)m->noutputs,
          m->noutputs == 1 ? "" : "s", o->kind == EMIT_TABLE ? "table" : "unrolled",
          fast ? "fast" : "general");
  if (q16)
    fputs(" * Precision: Q16.16 fixed point.  Every field is an int32_t holding\n"
          " *   round(value * 65536) (1.5 is 98304); no floating point is used.\n", h);
  else if (!fast && EMIT_FLOAT(o))
    fputs(" * Precision: float throughout (the general path in float,\n"
          " *   runtime/fz_eval_f.c).\n", h);
  else
    fprintf(h, " * Precision: %s throughout.\n", R);
  if (!fast)
    fprintf(h, " * Build: compile its .c file and runtime/%s with runtime/ on the\n"
               " *   include path, and link with -lm (fclc compile prints the command).\n",
            EMIT_FLOAT(o) ? "fz_eval_f.c" : "fz_eval.c");
  else if (o->kind == EMIT_TABLE)
    fprintf(h, " * Build: compile its .c file and runtime/%s with runtime/ on the\n"
               " *   include path (fclc compile prints the command).\n",
            emit_real_files[o->real]);
  else
    fputs(" * Build: compile its .c file; it needs nothing else (no runtime, no libm).\n", h);
  fputs(" * Contract: each input is clamped to its RANGE", h);
  fputs(q16 ? ".  " : "; a NaN input makes every\n *   output take its DEFAULT.  ", h);
  fputs("An output that no rule reaches takes its\n"
        " *   DEFAULT; DEFAULT NC keeps the value out holds, for out is read as well as\n"
        " *   written: zero it (or set it) before the first call.  No heap, no static\n"
        " *   state: calls on distinct structs are independent.\n", h);
  fprintf(h, " * Usage:\n *   %s_inputs in = { 0 };\n *   %s_outputs out = { 0 };\n *  ", p, p);
  char vals[200] = "";
  for (unsigned i = 0; i < m->ninputs && i < 3; i++) {
    const fz_var *v = &m->vars[m->inputs[i]];
    double mid = 0.5 * (v->min + v->max);
    char b[64];
    if (!(mid - mid == 0))
      mid = 0;
    snprintf(b, sizeof b, "%.4g", mid);
    if (q16)
      fprintf(h, " in.%s = %lld;", n->in[i], (long long)emit_q_scale(strtod(b, NULL), 16));
    else
      fprintf(h, " in.%s = %s%s;", n->in[i], b, EMIT_FLOAT(o) && strpbrk(b, ".e") ? "f" : "");
    snprintf(vals + strlen(vals), sizeof vals - strlen(vals), "%s%s", i ? ", " : "", b);
  }
  fprintf(h, "%s", m->ninputs > 3 ? " ..." : m->ninputs ? "" : " (no inputs)");
  if (q16 && m->ninputs)
    fprintf(h, "  // %s", vals);
  fprintf(h, "\n *   %s_eval(&in, &out);\n", p);
  if (m->noutputs)
    fprintf(h, " *   use(out.%s%s);\n", n->out[0], m->noutputs > 1 ? ", ..." : "");
  else
    fputs(" *   (no outputs)\n", h);
  fputs(" */\n\n", h);

  fputs("typedef struct {\n", h);
  for (unsigned i = 0; i < m->ninputs; i++) {
    fprintf(h, "  %s %s;", R, n->in[i]);
    field_comment(h, o, &m->vars[m->inputs[i]], 0);
  }
  if (m->ninputs == 0)
    fputs("  char unused_;\n", h);
  fprintf(h, "} %s_inputs;\n\ntypedef struct {\n", p);
  for (unsigned i = 0; i < m->noutputs; i++) {
    fprintf(h, "  %s %s;", R, n->out[i]);
    field_comment(h, o, &m->vars[m->outputs[i]], 1);
  }
  if (m->noutputs == 0)
    fputs("  char unused_;\n", h);
  fprintf(h, "} %s_outputs;\n\n", p);
  fprintf(h, "void %s_eval(const %s_inputs *in, %s_outputs *out);\n\n", p, p, p);
  fputs("#ifdef __cplusplus\n}\n#endif\n\n#endif\n", h);
}

/* the wrapper's copies between the caller's structs and the engine's arrays */
static void copy_in(FILE *c, const fz_model *m, const emit_names *n, const char *cast)
{
  for (unsigned i = 0; i < m->ninputs; i++)
    fprintf(c, "  x[%u] = %sin->%s;\n", i, cast, n->in[i]);
  for (unsigned i = 0; i < m->noutputs; i++)
    fprintf(c, "  y[%u] = %sout->%s;\n", i, cast, n->out[i]);
}

static void copy_out(FILE *c, const fz_model *m, const emit_names *n, const char *cast)
{
  for (unsigned i = 0; i < m->noutputs; i++)
    fprintf(c, "  out->%s = %sy[%u];\n", n->out[i], cast, i);
}

/* ---------------------------------------------------------------- general path */

static int model_nonfinite(const fz_model *m)
{
  for (unsigned i = 0; i < m->nparams; i++)
    if (m->params[i] != m->params[i] || m->params[i] - m->params[i] != 0)
      return 1;
  for (unsigned v = 0; v < m->nvars; v++) {
    const fz_var *x = &m->vars[v];
    double d[3] = { x->min, x->max, x->default_value };
    for (int k = 0; k < 3; k++)
      if (d[k] != d[k] || d[k] - d[k] != 0)
        return 1;
  }
  for (unsigned r = 0; r < m->nrules; r++)
    if (m->rules[r].weight - m->rules[r].weight != 0)
      return 1;
  return 0;
}

/* v as a literal of the general path's precision: in float, rounded to
 * float first (beyond the floats it is INFINITY, from <math.h>) */
static void lit(char *b, size_t size, double v, int fl)
{
  emit_c_real(b, size, fl ? (double)(float)v : v, fl, 0);
}

/* The first finite number of m that is beyond the floats (|x| > FLT_MAX),
 * in words, or NULL: --real float cannot hold such a model. */
static const char *beyond_float(const fz_model *m, char *why, size_t size)
{
#define BIG(x) ((x) - (x) == 0 && ((x) > (double)FLT_MAX || (x) < -(double)FLT_MAX))
  for (unsigned v = 0; v < m->nvars; v++) {
    const fz_var *x = &m->vars[v];
    if (BIG(x->min) || BIG(x->max) || BIG(x->default_value)) {
      snprintf(why, size, "the range or DEFAULT of '%s' (%g .. %g) is beyond the floats", x->name,
               x->min, x->max);
      return why;
    }
  }
  for (unsigned t = 0; t < m->nterms; t++)
    for (unsigned i = 0; i < m->terms[t].nparams; i++)
      if (BIG(m->params[m->terms[t].first_param + i])) {
        snprintf(why, size, "term '%s' of '%s' has %g, beyond the floats", m->terms[t].name,
                 m->vars[m->terms[t].var].name, m->params[m->terms[t].first_param + i]);
        return why;
      }
  for (unsigned r = 0; r < m->nrules; r++)
    if (BIG(m->rules[r].weight)) {
      snprintf(why, size, "rule %u has weight %g, beyond the floats", (unsigned)m->rules[r].number,
               m->rules[r].weight);
      return why;
    }
#undef BIG
  return NULL;
}

static void put_d(FILE *f, const char *field, double v, int fl)
{
  char b[64];
  lit(b, sizeof b, v, fl);
  fprintf(f, " .%s = %s,", field, b);
}

void emit_general(const fz_model *m, const emit_opts *o, const emit_names *n,
                  const char *why, FILE *c)
{
  const char *p = o->prefix;
  /* --real float: the model in float for runtime/fz_eval_f.c (fz_model_f,
   * fz_eval_f), which computes in float */
  const int fl = EMIT_FLOAT(o);
  const char *S = fl ? "_f" : "", *R = fl ? "float" : "double";
  char cm[256];
  emit_comment_text(cm, sizeof cm, why);
  if (fl)
    fprintf(c, "/* General path (%s): the model as fz_model_f data, evaluated in float\n"
               " * by the general evaluator.  Link with runtime/fz_eval_f.c. */\n", cm);
  else
    fprintf(c, "/* General path (%s): the model as fz_model data, evaluated by the\n"
               " * reference evaluator.  Link with runtime/fz_eval.c. */\n", cm);
  fprintf(c, "#include \"%s\"\n#include \"fz_eval.h\"\n", o->header_name);
  if (fl || model_nonfinite(m))
    fputs("#include <math.h>\n", c);
  fputc('\n', c);

  fprintf(c, "static const fz_var%s %s_vars[] = {\n", S, p);
  for (unsigned v = 0; v < m->nvars; v++) {
    const fz_var *x = &m->vars[v];
    char *id = emit_c_ident(x->name);
    fprintf(c, "  { .name = \"%s\", .kind = %u, .has_range = %u, .first_term = %u, .nterms = %u,\n   ",
            id, x->kind, x->has_range, x->first_term, x->nterms);
    put_d(c, "min", x->min, fl);
    put_d(c, "max", x->max, fl);
    fprintf(c, " .method = %u, .accu = %u, .default_kind = %u,", x->method, x->accu,
            x->default_kind);
    put_d(c, "default_value", x->default_value, fl);
    fputs(" },\n", c);
  }
  fputs("};\n\n", c);

  fprintf(c, "static const fz_term %s_terms[] = {\n", p);
  for (unsigned t = 0; t < m->nterms; t++) {
    const fz_term *x = &m->terms[t];
    char *id = emit_c_ident(x->name);
    fprintf(c, "  { .name = \"%s\", .var = %u, .shape = %u, .orig_shape = %u, .jump = %u, .first_param = %u, "
               ".nparams = %u },\n",
            id, x->var, x->shape, x->orig_shape, x->jump, (unsigned)x->first_param, x->nparams);
  }
  if (!m->nterms)
    fputs("  { .name = \"\" },\n", c);
  fputs("};\n\n", c);

  {
    wrap w = { c, 100 };
    arr_begin(c, R, p, "params");
    for (unsigned i = 0; i < m->nparams; i++) {
      char b[64];
      lit(b, sizeof b, m->params[i], fl);
      wput(&w, b);
    }
    arr_end(c, (int)m->nparams);
  }
  if (m->param_var) {
    wrap w = { c, 80 };
    arr_begin(c, "int16_t", p, "param_var");
    for (unsigned i = 0; i < m->nparams; i++) {
      char b[16];
      snprintf(b, sizeof b, "%d", m->param_var[i]);
      wput(&w, b);
    }
    arr_end(c, (int)m->nparams);
  }

  fprintf(c, "\nstatic const fz_block %s_blocks[] = {\n", p);
  for (unsigned b = 0; b < m->nblocks; b++) {
    const fz_block *x = &m->blocks[b];
    fprintf(c, "  { .name = \"\", .and_op = %u, .or_op = %u, .act = %u, .first_rule = %u, "
               ".nrules = %u },\n",
            x->and_op, x->or_op, x->act, (unsigned)x->first_rule, (unsigned)x->nrules);
  }
  if (!m->nblocks)
    fputs("  { .name = \"\" },\n", c);
  fputs("};\n\n", c);

  fprintf(c, "static const fz_rule%s %s_rules[] = {\n", S, p);
  for (unsigned r = 0; r < m->nrules; r++) {
    const fz_rule *x = &m->rules[r];
    fprintf(c, "  { .first_code = %u, .ncode = %u, .first_concl = %u, .nconcl = %u, .block = %u,",
            (unsigned)x->first_code, (unsigned)x->ncode, (unsigned)x->first_concl, x->nconcl,
            x->block);
    put_d(c, "weight", x->weight, fl);
    fprintf(c, " .number = %u, .line = %u },\n", (unsigned)x->number, (unsigned)x->line);
  }
  if (!m->nrules)
    fputs("  { .ncode = 0 },\n", c);
  fputs("};\n\n", c);

  fprintf(c, "static const fz_code %s_code[] = {\n", p);
  for (unsigned k = 0; k < m->ncode; k++) {
    const fz_code *x = &m->code[k];
    fprintf(c, "  { .op = %u, .nhedges = %u, .hedges = { %u, %u, %u, %u }, .var = %u, .term = %u },\n",
            x->op, x->nhedges, x->hedges[0], x->hedges[1], x->hedges[2], x->hedges[3], x->var,
            x->term);
  }
  if (!m->ncode)
    fputs("  { .op = 0 },\n", c);
  fputs("};\n\n", c);

  fprintf(c, "static const fz_concl %s_concls[] = {\n", p);
  for (unsigned k = 0; k < m->nconcls; k++) {
    const fz_concl *x = &m->concls[k];
    fprintf(c, "  { .var = %u, .term = %u, .nhedges = %u, .hedges = { %u, %u, %u, %u } },\n", x->var,
            x->term, x->nhedges, x->hedges[0], x->hedges[1], x->hedges[2], x->hedges[3]);
  }
  if (!m->nconcls)
    fputs("  { .var = 0 },\n", c);
  fputs("};\n\n", c);

  ARR_U(c, "uint16_t", p, "input_vars", m->inputs, m->ninputs);
  ARR_U(c, "uint16_t", p, "output_vars", m->outputs, m->noutputs);

  char *fbname = emit_c_ident(m->name ? m->name : "");
  char mdeg[64];
  lit(mdeg, sizeof mdeg, m->min_degree, fl);
  fprintf(c, "\nstatic const fz_model%s %s_model = {\n"
             "  .name = \"%s\", .source = \"\", .dialect = %u, .min_degree = %s,\n"
             "  .nvars = %u, .nterms = %u, .nblocks = %u,\n"
             "  .nparams = %u, .ncode = %u, .nconcls = %u, .nrules = %u,\n"
             "  .vars = %s_vars, .terms = %s_terms, .params = %s_params,\n"
             "  .param_var = %s%s, .blocks = %s_blocks, .rules = %s_rules,\n"
             "  .code = %s_code, .concls = %s_concls,\n"
             "  .ninputs = %u, .noutputs = %u, .inputs = %s_input_vars,\n  .outputs = %s_output_vars,\n"
             "};\n\n",
          S, p, fbname, m->dialect, mdeg, m->nvars, m->nterms, m->nblocks, (unsigned)m->nparams, (unsigned)m->ncode,
          (unsigned)m->nconcls, (unsigned)m->nrules, p, p, p, m->param_var ? p : "0",
          m->param_var ? "_param_var" : "", p, p, p, p, m->ninputs, m->noutputs, p, p);

  static const char *const rules[] = { "FZ_SAMPLE_MIDPOINT", "FZ_SAMPLE_LEFT", "FZ_SAMPLE_EDGES" };
  char md[64];
  lit(md, sizeof md, o->centroid.min_degree, fl);
  fprintf(c, "static const fz_options%s %s_options = {\n  .centroid = %s, .samples = %uu, .rule = %s,\n"
             "  .min_degree = %s,\n};\n\n", S, p,
          o->centroid.centroid == FZ_CENTROID_SAMPLED ? "FZ_CENTROID_SAMPLED" : "FZ_CENTROID_EXACT",
          o->centroid.samples, rules[o->centroid.rule % 3], md);

  size_t ws = fl ? fz_workspace_size_f(fclc_model_float(m)) : fz_workspace_size(m);
  size_t rs = fl ? sizeof(float) : sizeof(double);
  fprintf(c, "void %s_eval(const %s_inputs *in, %s_outputs *out)\n{\n", p, p, p);
  fprintf(c, "  %s x[%u]%s, y[%u];\n", R, m->ninputs ? m->ninputs : 1u,
          m->ninputs ? "" : " = { 0 }", m->noutputs ? m->noutputs : 1u);
  fprintf(c, "  %s ws[%lu]; /* fz_workspace_size%s: %lu bytes */\n", R,
          (unsigned long)((ws + rs - 1) / rs), S, (unsigned long)ws);
  copy_in(c, m, n, "");
  fprintf(c, "  (void)fz_eval%s(&%s_model, &%s_options, x, y, ws, sizeof ws);\n", S, p, p);
  copy_out(c, m, n, "");
  if (!m->noutputs)
    fputs("  (void)out;\n", c);
  if (!m->ninputs)
    fputs("  (void)in;\n", c);
  fputs("}\n", c);
}

/* ---------------------------------------------------------------- fast path */

static void emit_fast(const fz_model *m, const emit_opts *o, const emit_names *n,
                      const plan *pl, FILE *c)
{
  const char *p = o->prefix, *R = real_t(o), *S = emit_real_tags[o->real];
  char nm[64], cm[256];
  fprintf(c, "/* Fast path: input cells, %s, exact segment\n"
             " * integration of the output; evaluated by runtime/%s. */\n",
          pl->grid ? "dense rule grid" : "per-term rule lists", emit_real_files[o->real]);
  fprintf(c, "#include \"%s\"\n#include \"fz_table.h\"\n", o->header_name);
  unsigned maxseg = 1;
  for (unsigned k = 0; k < pl->nout; k++)
    if (pl->out[k].maxseg > maxseg)
      maxseg = pl->out[k].maxseg;
  fprintf(c, "#if FZT_MAX_SEG < %u\n#error \"this model overlaps %u output terms: build %s and "
             "this file with FZT_MAX_SEG >= %u\"\n#endif\n",
          maxseg, maxseg, emit_real_files[o->real], maxseg);
  if (emit_default_nan(m) && !EMIT_Q16(o))
    fputs("#include <math.h>\n", c);
  unsigned maxact = 1;
  plan_bins *bins = emit_alloc(sizeof *bins * (pl->nin + 1));
  /* the partition closed form where an output has it (exact centroid only);
   * then its terms are numbered by place throughout */
  plan_part **part = emit_alloc(sizeof *part * (pl->nout + 1));
  unsigned **pos = emit_alloc(sizeof *pos * (pl->nout + 1));
  for (unsigned k = 0; k < pl->nout; k++) {
    unsigned nt = m->vars[m->outputs[k]].nterms;
    if (o->centroid.centroid != FZ_CENTROID_SAMPLED)
      part[k] = plan_part_build(m, pl, k, EMIT_Q16(o));
    pos[k] = emit_alloc(sizeof *pos[k] * (nt + 1));
    for (unsigned t = 0; t <= nt; t++)
      pos[k][t] = part[k] ? part[k]->pos[t] : t;
  }
  for (unsigned i = 0; i < pl->nin; i++) {
    const plan_in *pi = &pl->in[i];
    unsigned ncell = 2 * pi->nbrk - 1, ncand = pi->cell[ncell];
    emit_comment_text(cm, sizeof cm, m->vars[m->inputs[i]].name);
    fprintf(c, "\n/* input %u: %s */\n", i, cm);
    snprintf(nm, sizeof nm, "in%u_brk", i);
    arr_real(c, o, nm, V_BRK, NULL, pi->brk, pi->nbrk);
    snprintf(nm, sizeof nm, "in%u_cell", i);
    ARR_U(c, "uint16_t", p, nm, pi->cell, ncell + 1);
    snprintf(nm, sizeof nm, "in%u_cterm", i);
    ARR_FIELD(c, "uint16_t", p, nm, pi->cand, term, ncand);
    snprintf(nm, sizeof nm, "in%u_cy", i);
    arr_real_s(c, o, nm, V_DEG, NULL, &pi->cand[0].y, sizeof *pi->cand, ncand);
    snprintf(nm, sizeof nm, "in%u_cs", i);
    arr_real_s(c, o, nm, V_SLOPE, NULL, &pi->cand[0].slope, sizeof *pi->cand, ncand);
    plan_input_bins(pi, EMIT_Q16(o), &bins[i]);
    if (bins[i].nbin) {
      /* speed only: FZT_SMALL leaves bins and the closed form out */
      fputs("#ifndef FZT_SMALL\n", c);
      snprintf(nm, sizeof nm, "in%u_bin", i);
      ARR_U(c, "uint16_t", p, nm, bins[i].first, bins[i].nbin + 1);
      fputs("#endif\n", c);
    }
    if (pi->maxact > maxact)
      maxact = pi->maxact;
  }
  fprintf(c, "\n#ifndef FZT_SMALL\n#define %s_BIN(t) t\n#else\n#define %s_BIN(t) 0\n#endif\n", p, p);
  fprintf(c, "static const fzt_input_%s %s_in[] = {\n", S, p);
  for (unsigned i = 0; i < pl->nin; i++) {
    char bin[80], scale[64];
    if (bins[i].nbin)
      snprintf(bin, sizeof bin, "%s_BIN(%s_in%u_bin)", p, p, i);
    else
      snprintf(bin, sizeof bin, "0");
    emit_vlit(scale, sizeof scale, o, V_DEG, EMIT_Q16(o) ? 0.0 : bins[i].scale, NULL);
    if (EMIT_Q16(o))
      snprintf(scale, sizeof scale, "0");
    fprintf(c, "  { %u, %s_in%u_brk, %s_in%u_cell, %s_in%u_cterm, %s_in%u_cy, %s_in%u_cs,\n"
               "    %u, %s, %s, %u },\n",
            pl->in[i].nbrk, p, i, p, i, p, i, p, i, p, i, bins[i].nbin, bin, scale, bins[i].shift);
  }
  fputs("};\n", c);

  for (unsigned k = 0; k < pl->nout; k++) {
    const plan_out *po = &pl->out[k];
    const fz_var *ov = &m->vars[m->outputs[k]];
    unsigned nsc = po->seg[po->nseg];
    emit_comment_text(cm, sizeof cm, m->vars[m->outputs[k]].name);
    fprintf(c, "\n/* output %u: %s */\n", k, cm);
    snprintf(nm, sizeof nm, "out%u_p", k);
    arr_real(c, o, nm, V_POS, ov, po->p, po->nseg + 1);
    snprintf(nm, sizeof nm, "out%u_seg", k);
    ARR_U(c, "uint16_t", p, nm, po->seg, po->nseg + 1);
    snprintf(nm, sizeof nm, "out%u_sterm", k);
    uint16_t *st = emit_alloc(sizeof *st * (nsc + 1));
    for (unsigned q = 0; q < nsc; q++)
      st[q] = (uint16_t)pos[k][po->sc[q].term];
    ARR_U(c, "uint16_t", p, nm, st, nsc);
    if (part[k]) {
      unsigned nt = ov->nterms, nc = pl->act ? 2u : 5u, ns = pl->act ? 3u : 2u;
      double *pc = emit_alloc(sizeof *pc * (nt * nc + 1)), *ps = emit_alloc(sizeof *ps * (nt * ns + 1));
      for (unsigned t = 0; t < nt; t++) {
        for (unsigned q = 0; q < nc; q++)
          pc[t * nc + q] = part[k]->coef[t][pl->act ? (q ? 2u : 0u) : q];
        for (unsigned q = 0; q < ns; q++)
          ps[t * ns + q] = part[k]->shared[t][q];
      }
      fprintf(c, "/* the closed form: per term (by place) %s; per term, the segment it shares\n"
                 " * with the next: %s */\n",
              pl->act ? "area h c0 and moment h c1" : "area h (c0 + c1 h) and moment h (c2 + h (c3 + c4 h))",
              pl->act ? "half its width, its start, a third of its width" : "its width and width * middle");
      fputs("#ifndef FZT_SMALL\n", c);
      snprintf(nm, sizeof nm, "out%u_pc", k);
      arr_real(c, o, nm, V_DEG, NULL, pc, nt * nc);
      snprintf(nm, sizeof nm, "out%u_ps", k);
      arr_real(c, o, nm, V_DEG, NULL, ps, nt * ns);
      fputs("#endif\n", c);
    }
    snprintf(nm, sizeof nm, "out%u_sya", k);
    arr_real_s(c, o, nm, V_DEG, NULL, &po->sc[0].ya, sizeof *po->sc, nsc);
    snprintf(nm, sizeof nm, "out%u_syb", k);
    arr_real_s(c, o, nm, V_DEG, NULL, &po->sc[0].yb, sizeof *po->sc, nsc);
  }
  fprintf(c, "\nstatic const fzt_output_%s %s_out[] = {\n", S, p);
  for (unsigned k = 0; k < pl->nout; k++) {
    const fz_var *v = &m->vars[m->outputs[k]];
    char lo[64], hi[64], dv[64];
    if (EMIT_Q16(o)) {
      uint32_t span;
      int sh = plan_q16_span(v->max - v->min, &span);
      double d = v->default_kind == FZ_DEFAULT_VALUE ? v->default_value : 0;
      snprintf(lo, sizeof lo, "%lld", (long long)emit_q_scale(v->min, 16));
      snprintf(hi, sizeof hi, "%luu, %d", (unsigned long)span, sh);
      snprintf(dv, sizeof dv, "%lld", (long long)emit_q_scale(d, 16));
    } else {
      emit_c_real(lo, sizeof lo, v->min, EMIT_FLOAT(o), 0);
      emit_c_real(hi, sizeof hi, v->max, EMIT_FLOAT(o), 0);
      emit_c_real(dv, sizeof dv,
                  v->default_kind == FZ_DEFAULT_NAN ? (double)NAN : v->default_value,
                  EMIT_FLOAT(o), 0);
    }
    char pc[160];
    if (part[k])
      snprintf(pc, sizeof pc, "%s_BIN(%s_out%u_pc), %s_BIN(%s_out%u_ps)", p, p, k, p, p, k);
    else
      snprintf(pc, sizeof pc, "0, 0");
    fprintf(c, "  { %s, %s, %u, %u, %s_out%u_p, %s_out%u_seg, %s_out%u_sterm, %s_out%u_sya,\n"
               "    %s_out%u_syb, %s, %s, %s },\n",
            lo, hi, v->nterms, pl->out[k].nseg, p, k, p, k, p, k, p, k, p, k,
            v->default_kind == FZ_DEFAULT_NC ? "FZT_DEFAULT_NC" : "FZT_DEFAULT_COPY", dv, pc);
  }
  fputs("};\n\n", c);

  /* rules */
  const char *g4 = "0", *g8 = "0", *g16 = "0", *gw = "0", *rw = "0";
  int lists = !pl->grid;
  if (pl->grid) {
    unsigned long ng = pl->ncombo * pl->nout;
    /* 4 bits an entry when every term index and the none marker fit */
    int nib = pl->gnone <= 15, small = pl->gnone <= 255;
    wrap w = { c, 100 };
    fprintf(c, "/* rule grid: the rule of a combination of terms and what it concludes%s */\n",
            nib ? ",\n * two entries a byte, low nibble first" : "");
    arr_begin(c, small ? "uint8_t" : "uint16_t", p, "grid");
    for (unsigned long q = 0; q < ng; q += nib ? 2 : 1) {
      char b[16];
      /* the concluded term, by place where the closed form has them so */
#define GTERM(q) (pl->gconcl[q] == pl->gnone ? pl->gnone : pos[(q) % pl->nout][pl->gconcl[q]])
      unsigned v = GTERM(q);
      if (nib)
        v |= (q + 1 < ng ? GTERM(q + 1) : 0u) << 4;
#undef GTERM
      snprintf(b, sizeof b, "%u", v);
      wput(&w, b);
    }
    arr_end(c, 1);
    if (nib)
      g4 = "grid";
    else if (small)
      g8 = "grid";
    else
      g16 = "grid";
    ARR_U(c, "uint32_t", p, "stride", pl->stride, pl->nin);
    if (pl->weighted) {
      arr_real(c, o, "gw", V_DEG, NULL, pl->gweight, (unsigned)pl->ncombo);
      gw = "gw";
    }
  } else {
    unsigned np = 0, nc = 0;
    for (unsigned r = 0; r < pl->nrules; r++) {
      np += pl->rules[r].nprem;
      nc += pl->rules[r].nconcl;
    }
    uint16_t *toff = emit_alloc(sizeof *toff * (pl->nin + 1));
    for (unsigned i = 0; i <= pl->nin; i++)
      toff[i] = (uint16_t)pl->term_off[i];
    unsigned *pf = emit_alloc(sizeof *pf * (pl->nrules + 1)),
             *cf = emit_alloc(sizeof *cf * (pl->nrules + 1));
    uint16_t *pin = emit_alloc(sizeof *pin * (np + 1)), *pt = emit_alloc(sizeof *pt * (np + 1)),
             *ct = emit_alloc(sizeof *ct * (nc + 1));
    double *wt = emit_alloc(sizeof *wt * (pl->nrules + 1));
    np = nc = 0;
    for (unsigned r = 0; r < pl->nrules; r++) {
      const plan_rule *pr = &pl->rules[r];
      pf[r] = np;
      cf[r] = nc;
      for (unsigned k = 0; k < pr->nprem; k++) {
        pin[np] = pr->pin[k];
        pt[np++] = pr->pterm[k];
      }
      for (unsigned k = 0; k < pr->nconcl; k++)
        ct[nc++] = (uint16_t)(pl->oterm_off[pr->cout[k]] + pos[pr->cout[k]][pr->cterm[k]]);
      wt[r] = pr->weight;
    }
    pf[pl->nrules] = np;
    cf[pl->nrules] = nc;
    fprintf(c, "/* rule lists: rules by first premise term; premises; conclusions */\n");
    ARR_U(c, "uint16_t", p, "term_off", toff, pl->nin + 1);
    ARR_U(c, "uint32_t", p, "afirst", pl->afirst, pl->nterm_in + 1);
    ARR_U(c, "uint32_t", p, "arule", pl->arule, pl->nrules);
    ARR_U(c, "uint32_t", p, "pfirst", pf, pl->nrules + 1);
    ARR_U(c, "uint16_t", p, "pin", pin, np);
    ARR_U(c, "uint16_t", p, "pterm", pt, np);
    ARR_U(c, "uint32_t", p, "cfirst", cf, pl->nrules + 1);
    ARR_U(c, "uint16_t", p, "cterm", ct, nc);
    if (pl->weighted) {
      arr_real(c, o, "rw", V_DEG, NULL, wt, pl->nrules);
      rw = "rw";
    }
  }

  char md[64];
  emit_vlit(md, sizeof md, o, V_DEG, o->centroid.min_degree, NULL);
#define REF(x) (strcmp(x, "0") ? p : ""), (strcmp(x, "0") ? "_" : ""), x
  fprintf(c, "\nstatic const fzt_model_%s %s_tab = {\n"
             "  .nin = %u, .nout = %u, .maxact = %u, .and_prod = %u, .act_prod = %u,\n"
             "  .sample_rule = %u, .samples = %uu, .min_degree = %s, .in = %s_in, .out = %s_out,\n",
          S, p, pl->nin, pl->nout, maxact, pl->and_op, pl->act, o->centroid.rule,
          o->centroid.centroid == FZ_CENTROID_SAMPLED ? o->centroid.samples : 0u, md, p, p);
  if (lists)
    fprintf(c, "  .term_off = %s_term_off, .afirst = %s_afirst, .arule = %s_arule,\n"
               "  .pfirst = %s_pfirst, .pin = %s_pin, .pterm = %s_pterm,\n"
               "  .cfirst = %s_cfirst, .cterm = %s_cterm, .rw = %s%s%s,\n};\n\n",
            p, p, p, p, p, p, p, p, REF(rw));
  else
    fprintf(c, "  .stride = %s_stride, .g4 = %s%s%s, .g8 = %s%s%s, .g16 = %s%s%s, .gnone = %u,\n"
               "  .gw = %s%s%s,\n};\n\n",
            p, REF(g4), REF(g8), REF(g16), pl->gnone, REF(gw));
#undef REF

  fprintf(c, "void %s_eval(const %s_inputs *in, %s_outputs *out)\n{\n", p, p, p);
  /* h must come zeroed */
  fprintf(c, "  %s x[%u], y[%u], mu[%u], h[%u] = { 0 };\n  uint16_t t[%u];\n", R, pl->nin,
          pl->nout, pl->nin * maxact, pl->nterm_out + 1, pl->nin * (maxact + 2) + 2 * pl->nout);
  copy_in(c, m, n, "");
  /* the grid entry leaves the rule lists and the sampling out of the link */
  int gridx = pl->grid && o->centroid.centroid != FZ_CENTROID_SAMPLED &&
              !(o->centroid.min_degree > 0);
  fprintf(c, "  fzt_eval%s_%s(&%s_tab, x, y, mu, t, h);\n", gridx ? "_grid" : "", S, p);
  copy_out(c, m, n, "");
  fputs("}\n", c);
  (void)n;
}

/* Whether the fast path applies, and if not whether the general path may
 * stand in: never for --real q16 (fz_eval is floating point) or with
 * --require-fast, and otherwise only with a warning naming what forces it.
 * No fallback is silent. */
int emit_c_file(const fz_model *m, const emit_opts *o, FILE *c, FILE *h, unsigned maxseg,
                emit_fast_fn fast, emit_check_fn check)
{
  emit_names n;
  plan pl;
  const Loc none = { 0, 0, 0, 0 };
  char big[300];
  if (EMIT_FLOAT(o) && beyond_float(m, big, sizeof big)) {
    fclc_diag_error(none, "--real float cannot be honoured: %s", big);
    return -1;
  }
  emit_make_names(m, &n);
  plan_build(m, &o->centroid, &pl);
  for (unsigned k = 0; pl.fast && k < pl.nout; k++)
    if (pl.out[k].maxseg > maxseg) {
      pl.fast = 0;
      snprintf(pl.why, sizeof pl.why, "%u terms of output '%s' overlap (the table engine takes %u)",
               pl.out[k].maxseg, m->vars[m->outputs[k]].name, maxseg);
    }
  if (pl.fast && EMIT_Q16(o) && (!plan_q16(m, &o->centroid, &pl) || (check && !check(m, o, &pl)))) {
    fclc_diag_error(none, "--real q16 cannot be honoured: %s", pl.why);
    return -1;
  }
  if (!pl.fast) {
    if (EMIT_Q16(o)) {
      fclc_diag_error(none, "--real q16 needs the fast path, which does not apply: %s", pl.why);
      return -1;
    }
    if (o->require_fast) {
      fclc_diag_error(none, "--require-fast: the fast path does not apply: %s", pl.why);
      return -1;
    }
    fclc_diag_warning(none, "the fast path does not apply: %s; writing the general path instead (the "
                       "model as data for runtime/%s, which needs libm)", pl.why,
                       EMIT_FLOAT(o) ? "fz_eval_f.c, in float" : "fz_eval.c");
  }
  if (o->result) {
    o->result->fast = pl.fast;
    snprintf(o->result->why, sizeof o->result->why, "%s", pl.fast ? "" : pl.why);
  }
  emit_banner(c, o, "/*", " */");
  if (pl.fast)
    fast(m, o, &n, &pl, c);
  else
    emit_general(m, o, &n, pl.why, c);
  if (h)
    emit_header(m, o, &n, h);
  return 0;
}

int emit_table(const fz_model *m, const emit_opts *o, FILE *c, FILE *h)
{
  return emit_c_file(m, o, c, h, FZT_MAX_SEG, emit_fast, NULL);
}
