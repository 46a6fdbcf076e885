/* emit_fis.c: `--emit fis`, a MATLAB / Octave fuzzy inference system file.
 *
 * The .fis format has one rule block, rules that are a flat AND or a flat OR
 * of input terms (NOT as a negative index), MATLAB's own membership
 * functions and a few operators; what it cannot hold is an error here, not
 * a silently different model.  Point-list terms become trimf or trapmf when
 * they have that shape; a shoulder (IEC: constant beyond the first or last
 * point) becomes a trapmf whose flat side reaches a range width past the
 * RANGE, so the two agree everywhere a clamped input can be.  MATLAB has no
 * DEFAULT: when no rule fires it returns the middle of the output range.
 */
#include <string.h>
#include "emit.h"
#include "fclc.h"

static void num(FILE *f, double v)
{
  char b[64];
  emit_num(b, sizeof b, v);
  fputs(b, f);
}

static void vec(FILE *f, const double *v, unsigned n)
{
  fputc('[', f);
  for (unsigned i = 0; i < n; i++) {
    if (i)
      fputc(' ', f);
    num(f, v[i]);
  }
  fputc(']', f);
}

/* MF<k>='name':'type',[params]; -1 when MATLAB has no such function */
static int put_mf(FILE *f, const fz_model *m, const fz_var *v, unsigned k, const fz_term *t)
{
  const double *p = m->params + t->first_param;
  double q[8];
  const char *type = NULL;
  unsigned nq = 0;
  for (unsigned i = 0; m->param_var && i < t->nparams; i++)
    if (m->param_var[t->first_param + i] >= 0) {
      fclc_diag_fatal("a .fis term cannot take a variable as a parameter ('%s')", t->name);
      return -1;
    }
  double span = v->max - v->min > 0 ? v->max - v->min : 1;
  double L = v->min - span, R = v->max + span;
  switch (t->shape) {
  case FZ_SHAPE_POINTS: {
    unsigned n = t->nparams / 2u;
    char ys[8] = "";
    for (unsigned i = 0; i < n && i < 6; i++)
      ys[i] = p[2 * i + 1] == 0 ? '0' : p[2 * i + 1] == 1 ? '1' : '?';
    if (n == 3 && !strcmp(ys, "010")) {
      type = "trimf";
      q[0] = p[0], q[1] = p[2], q[2] = p[4], nq = 3;
    } else if (n == 4 && !strcmp(ys, "0110")) {
      type = "trapmf";
      q[0] = p[0], q[1] = p[2], q[2] = p[4], q[3] = p[6], nq = 4;
    } else if ((n == 3 && !strcmp(ys, "110")) || (n == 2 && !strcmp(ys, "10"))) {
      type = "trapmf";
      q[0] = L, q[1] = L, q[2] = p[2 * n - 4], q[3] = p[2 * n - 2], nq = 4;
    } else if ((n == 3 && !strcmp(ys, "011")) || (n == 2 && !strcmp(ys, "01"))) {
      type = "trapmf";
      q[0] = p[0], q[1] = p[2], q[2] = R, q[3] = R, nq = 4;
    }
    break;
  }
  case FZ_SHAPE_GAUSSIAN: /* mean sigma -> gaussmf [sigma mean] */
    type = "gaussmf";
    q[0] = p[1], q[1] = p[0], nq = 2;
    break;
  case FZ_SHAPE_GAUSSIANPRODUCT: /* meanA sigmaA meanB sigmaB -> [s1 c1 s2 c2] */
    type = "gauss2mf";
    q[0] = p[1], q[1] = p[0], q[2] = p[3], q[3] = p[2], nq = 4;
    break;
  case FZ_SHAPE_BELL: /* center width slope -> gbellmf [a b c] */
    type = "gbellmf";
    q[0] = p[1], q[1] = p[2], q[2] = p[0], nq = 3;
    break;
  case FZ_SHAPE_SIGMOID: /* inflection slope -> sigmf [a c] */
    type = "sigmf";
    q[0] = p[1], q[1] = p[0], nq = 2;
    break;
  case FZ_SHAPE_SIGMOIDDIFFERENCE: /* |s(left,rise) - s(right,fall)|: dsigmf */
  case FZ_SHAPE_SIGMOIDPRODUCT:
    type = t->shape == FZ_SHAPE_SIGMOIDPRODUCT ? "psigmf" : "dsigmf";
    q[0] = p[1], q[1] = p[0], q[2] = p[2], q[3] = p[3], nq = 4;
    break;
  case FZ_SHAPE_SSHAPE:
  case FZ_SHAPE_ZSHAPE:
    type = t->shape == FZ_SHAPE_SSHAPE ? "smf" : "zmf";
    q[0] = p[0], q[1] = p[1], nq = 2;
    break;
  case FZ_SHAPE_PISHAPE:
    type = "pimf";
    memcpy(q, p, 4 * sizeof *q);
    nq = 4;
    break;
  case FZ_SHAPE_CONSTANT:
  case FZ_SHAPE_SINGLETON:
    type = "constant";
    q[0] = p[0], nq = 1;
    break;
  case FZ_SHAPE_LINEAR:
    if (t->nparams <= 7) {
      type = "linear";
      memcpy(q, p, t->nparams * sizeof *q);
      nq = t->nparams;
      if (nq == m->ninputs)
        q[nq++] = 0; /* MATLAB always has the constant */
    }
    break;
  default:
    break;
  }
  if (!type) {
    fclc_diag_fatal("term '%s' (%s) has no MATLAB membership function", t->name,
               fclc_shape_name(t->shape));
    return -1;
  }
  fprintf(f, "MF%u='%s':'%s',", k, t->name, type);
  vec(f, q, nq);
  fputc('\n', f);
  return 0;
}

static int put_var(FILE *f, const fz_model *m, unsigned vi, const char *kind, unsigned k)
{
  const fz_var *v = &m->vars[vi];
  double r[2] = { v->min, v->max };
  fprintf(f, "\n[%s%u]\nName='%s'\nRange=", kind, k, v->name);
  vec(f, r, 2);
  fprintf(f, "\nNumMFs=%u\n", v->nterms);
  for (unsigned t = 0; t < v->nterms; t++)
    if (put_mf(f, m, v, t + 1, &m->terms[v->first_term + t]) != 0)
      return -1;
  return 0;
}

/* the 1-based term index of a (var, term) test, negative under NOT */
static int term_index(const fz_model *m, unsigned var, unsigned term, unsigned nh,
                      const uint8_t *h, unsigned rule)
{
  int idx = (int)(term - m->vars[var].first_term) + 1;
  if (nh > 1 || (nh == 1 && h[0] != FZ_HEDGE_NOT)) {
    fclc_diag_fatal("rule %u: .fis rules have no hedges but NOT", rule);
    return 0;
  }
  return nh ? -idx : idx;
}

static int put_rule(FILE *f, const fz_model *m, const fz_rule *r, unsigned number)
{
  int *in = emit_alloc(sizeof *in * (m->ninputs + 1u)), *out = emit_alloc(sizeof *out * (m->noutputs + 1u));
  int conn = 0, depth = 0;
  for (unsigned k = 0; k < r->ncode; k++) {
    const fz_code *c = &m->code[r->first_code + k];
    if (c->op == FZ_OP_TERM) {
      if (in[c->var] != 0) {
        fclc_diag_fatal("rule %u tests '%s' twice, which a .fis rule cannot", number, m->vars[c->var].name);
        return -1;
      }
      if (!(in[c->var] = term_index(m, c->var, c->term, c->nhedges, c->hedges, number)))
        return -1;
      depth++;
    } else if ((c->op == FZ_OP_AND || c->op == FZ_OP_OR) && (!conn || conn == c->op)) {
      conn = c->op;
      depth--;
    } else {
      fclc_diag_fatal("rule %u is not a flat AND or OR of terms, as .fis rules must be", number);
      return -1;
    }
  }
  if (depth != 1) {
    fclc_diag_fatal("rule %u has a malformed premise", number);
    return -1;
  }
  for (unsigned k = 0; k < r->nconcl; k++) {
    const fz_concl *c = &m->concls[r->first_concl + k];
    unsigned o = 0;
    while (o < m->noutputs && m->outputs[o] != c->var)
      o++;
    if (o == m->noutputs || out[o]) {
      fclc_diag_fatal("rule %u concludes an output twice or a non-output", number);
      return -1;
    }
    if (!(out[o] = term_index(m, c->var, c->term, c->nhedges, c->hedges, number)))
      return -1;
  }
  for (unsigned i = 0; i < m->ninputs; i++)
    fprintf(f, "%d ", in[m->inputs[i]]);
  fputc(',', f);
  for (unsigned o = 0; o < m->noutputs; o++)
    fprintf(f, " %d", out[o]);
  fputs(" (", f);
  num(f, r->weight);
  fprintf(f, ") : %d\n", conn == FZ_OP_OR ? 2 : 1);
  return 0;
}

int emit_fis(const fz_model *m, const emit_opts *o, FILE *f, FILE *h)
{
  (void)h;
  if (m->nblocks != 1) {
    fclc_diag_fatal("a .fis file holds one rule block, not %u", (unsigned)m->nblocks);
    return -1;
  }
  if ((unsigned)m->ninputs + m->noutputs != m->nvars) {
    fclc_diag_fatal("a .fis file has no intermediate (VAR) variables");
    return -1;
  }
  const fz_block *b = &m->blocks[0];
  static const char *const tn[FZ_TNORM_COUNT] = { [FZ_TNORM_MIN] = "min", [FZ_TNORM_PROD] = "prod" };
  static const char *const sn[FZ_SNORM_COUNT] = { [FZ_SNORM_MAX] = "max", [FZ_SNORM_ASUM] = "probor" };
  static const char *const meth[FZ_METHOD_COUNT] = {
    [FZ_METHOD_COG] = "centroid", [FZ_METHOD_COA] = "bisector", [FZ_METHOD_MM] = "mom",
    [FZ_METHOD_LM] = "som", [FZ_METHOD_RM] = "lom", [FZ_METHOD_COGS] = "wtaver",
    [FZ_METHOD_WAVG] = "wtaver", [FZ_METHOD_WSUM] = "wtsum",
  };
  if (!tn[b->and_op] || !sn[b->or_op] || !tn[b->act]) {
    fclc_diag_fatal(".fis files know AND min/prod, OR max/probor and ACT min/prod only");
    return -1;
  }
  int sugeno = 0;
  unsigned accu = FZ_SNORM_MAX, method = FZ_METHOD_COG;
  for (unsigned k = 0; k < m->noutputs; k++) {
    const fz_var *v = &m->vars[m->outputs[k]];
    if (k && (v->accu != accu || v->method != method)) {
      fclc_diag_fatal("a .fis file has one ACCU and one METHOD for all outputs");
      return -1;
    }
    accu = v->accu;
    method = v->method;
    sugeno = method == FZ_METHOD_COGS || method == FZ_METHOD_WAVG || method == FZ_METHOD_WSUM;
  }
  if (!sn[accu] || !meth[method]) {
    fclc_diag_fatal(".fis files know ACCU max/probor only, and COG, COA, MM, LM, RM, COGS");
    return -1;
  }
  fprintf(f, "%% Generated by fclc compile --emit fis; do not edit.\n");
  fprintf(f, "[System]\nName='%s'\nType='%s'\nVersion=2.0\nNumInputs=%u\nNumOutputs=%u\n"
             "NumRules=%u\nAndMethod='%s'\nOrMethod='%s'\nImpMethod='%s'\nAggMethod='%s'\n"
             "DefuzzMethod='%s'\n",
          m->name ? m->name : "fis", sugeno ? "sugeno" : "mamdani", m->ninputs, m->noutputs,
          (unsigned)m->nrules, tn[b->and_op], sn[b->or_op], tn[b->act], sn[accu], meth[method]);
  for (unsigned k = 0; k < m->ninputs; k++)
    if (put_var(f, m, m->inputs[k], "Input", k + 1) != 0)
      return -1;
  for (unsigned k = 0; k < m->noutputs; k++)
    if (put_var(f, m, m->outputs[k], "Output", k + 1) != 0)
      return -1;
  fputs("\n[Rules]\n", f);
  for (uint32_t r = 0; r < m->nrules; r++)
    if (put_rule(f, m, &m->rules[r], m->rules[r].number ? m->rules[r].number : r + 1) != 0)
      return -1;
  (void)o;
  return 0;
}
