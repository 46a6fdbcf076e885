/* rulestats.c: `evsim run --rule-stats FILE.csv`, which rules of a FIS
 * matter on a trip.
 *
 * A run shows every braking sample (tau_g < 0, where eq 5 reads beta) to
 * rule_stats_add with the signals the FIS was given (sim_run_observed).
 * The rules' degrees there are the reference evaluator's (fis_degrees:
 * fz_rule_degree with the inputs clamped as fz_eval clamps them, weights
 * and the firing threshold included), from the model itself: --fis's, or
 * for the compiled model its FCL file, checked to be the file it was
 * compiled from (beta_model).  Per rule:
 *   fired_samples  braking samples where its degree d > 0
 *   mean_degree    the mean of d over those samples, max_degree its max
 *   braking_kwh    the braking energy it governed: each braking sample's
 *                  energy at the wheels (eq 16 + 17, -tau_g omega dt /
 *                  eta_t) shared among the rules that conclude beta there
 *                  in proportion to their degrees, d_r / sum of d
 *   regen_kwh      the same share of the part regenerated (eq 17)
 *   braking_share_pct  braking_kwh over the braking energy of all braking
 *                  samples
 * So the rules' braking_kwh add up to the braking energy of the samples
 * where some rule fired (all of it for a model that covers its inputs).
 */
#include "evsim.h"

#include <stdlib.h>
#include <string.h>

bool rule_stats_begin(rule_stats *rs, beta_source *b) {
  memset(rs, 0, sizeof *rs);
  rs->m = beta_model(b, &rs->bind);
  if (!rs->m)
    return false;
  if (rs->m->ninputs > FIS_MAX_INPUTS) {
    diag_error(rs->m->source, 0, "--rule-stats: more than %d inputs", FIS_MAX_INPUTS);
    return false;
  }
  rs->nrules = rs->m->nrules;
  rs->r = xcalloc(rs->nrules, sizeof *rs->r);
  rs->deg = xcalloc(rs->nrules, sizeof *rs->deg);
  rs->fired = xcalloc(rs->nrules, sizeof *rs->fired);
  return true;
}

/* Does rule r conclude the beta output? */
static bool concludes_beta(const rule_stats *rs, unsigned r) {
  const fz_model *m = rs->m;
  const fz_rule *ru = &m->rules[r];
  for (unsigned k = 0; k < ru->nconcl; k++)
    if (m->concls[ru->first_concl + k].var == m->outputs[rs->bind->out])
      return true;
  return false;
}

void rule_stats_add(void *ctx, const sim_braking *s) {
  rule_stats *rs = ctx;
  double in[FIS_MAX_INPUTS], sum = 0;
  int n;
  for (int k = 0; k < rs->bind->nin; k++)
    in[k] = s->sig[rs->bind->sig[k]];
  n = fis_degrees(rs->m, in, rs->deg, rs->fired);
  rs->samples++;
  rs->e_brake_j += s->e_brake_j;
  rs->e_regen_j += s->e_regen_j;
  for (int j = 0; j < n; j++)
    if (concludes_beta(rs, rs->fired[j]))
      sum += rs->deg[j];
  if (n == 0)
    rs->none++;
  for (int j = 0; j < n; j++) {
    rule_stat *r = &rs->r[rs->fired[j]];
    double d = rs->deg[j], share = sum > 0 && concludes_beta(rs, rs->fired[j]) ? d / sum : 0;
    r->n++;
    r->sum += d;
    if (d > r->max)
      r->max = d;
    r->e_brake_j += share * s->e_brake_j;
    r->e_regen_j += share * s->e_regen_j;
  }
}

/* ---- the premise as text ---------------------------------------------- */

/* Appends s to the buffer (b, cap, len), truncating. */
static void put(char *b, size_t cap, size_t *len, const char *s) {
  size_t n = strlen(s);
  if (*len + n >= cap)
    n = *len + 1 < cap ? cap - *len - 1 : 0;
  memcpy(b + *len, s, n);
  *len += n;
  b[*len] = '\0';
}

/* Rule r's premise in FCL's infix form, from its postfix code: operands of
 * another operator in parentheses. */
static void premise_text(const fz_model *m, unsigned r, char *out, size_t cap) {
  enum { DEPTH = 16, LEN = 512 };
  char stk[DEPTH][LEN];
  int op[DEPTH], sp = 0;   /* op: the operator that made the entry, or -1 */
  const fz_rule *ru = &m->rules[r];
  static const char *const hedge[] = {
#define X(e, kw) kw,
      FZ_HEDGES(X)
#undef X
  };
  out[0] = '\0';
  for (uint32_t c = ru->first_code; c < ru->first_code + ru->ncode; c++) {
    const fz_code *k = &m->code[c];
    char buf[LEN];
    size_t len = 0;
    buf[0] = '\0';
    if (k->op == FZ_OP_TERM) {
      if (sp == DEPTH)
        return;
      put(buf, LEN, &len, m->vars[k->var].name);
      put(buf, LEN, &len, " IS ");
      for (int h = k->nhedges - 1; h >= 0; h--)
        put(buf, LEN, &len, hedge[k->hedges[h]]), put(buf, LEN, &len, " ");
      put(buf, LEN, &len, m->terms[k->term].name);
      op[sp] = -1;
    } else if (k->op == FZ_OP_NOT) {
      if (sp < 1)
        return;
      put(buf, LEN, &len, "NOT (");
      put(buf, LEN, &len, stk[--sp]);
      put(buf, LEN, &len, ")");
      op[sp] = FZ_OP_NOT;
    } else {
      const char *word = k->op == FZ_OP_AND ? " AND " : " OR ";
      if (sp < 2)
        return;
      sp -= 2;
      for (int side = 0; side < 2; side++) {
        bool paren = op[sp + side] >= 0 && op[sp + side] != k->op && op[sp + side] != FZ_OP_NOT;
        if (side)
          put(buf, LEN, &len, word);
        put(buf, LEN, &len, paren ? "(" : "");
        put(buf, LEN, &len, stk[sp + side]);
        put(buf, LEN, &len, paren ? ")" : "");
      }
      op[sp] = k->op;
    }
    memcpy(stk[sp++], buf, len + 1);
  }
  if (sp == 1)
    snprintf(out, cap, "%s", stk[0]);
}

void rule_stats_write(const rule_stats *rs, FILE *fp, const char *path) {
  const fz_model *m = rs->m;
  unsigned used = 0;
  fputs("rule,premise,conclusion,fired_samples,fired_pct,mean_degree,max_degree,braking_kwh,"
        "regen_kwh,braking_share_pct\n", fp);
  for (unsigned r = 0; r < rs->nrules; r++) {
    const rule_stat *s = &rs->r[r];
    const fz_rule *ru = &m->rules[r];
    char prem[1024], concl[256];
    size_t len = 0;
    concl[0] = '\0';
    for (unsigned k = 0; k < ru->nconcl; k++) {
      const fz_concl *c = &m->concls[ru->first_concl + k];
      if (k)
        put(concl, sizeof concl, &len, " AND ");
      put(concl, sizeof concl, &len, m->vars[c->var].name);
      put(concl, sizeof concl, &len, " IS ");
      put(concl, sizeof concl, &len, m->terms[c->term].name);
    }
    premise_text(m, r, prem, sizeof prem);
    used += s->n > 0;
    /* names are identifiers: the quoted fields hold no quote */
    fprintf(fp, "%lu,\"%s\",\"%s\",%zu,%.3f,", (unsigned long)ru->number, prem, concl, s->n,
            rs->samples ? 100.0 * (double)s->n / (double)rs->samples : 0.0);
    if (s->n)
      fprintf(fp, "%.6f,%.6f,", s->sum / (double)s->n, s->max);
    else
      fputs(",,", fp);
    fprintf(fp, "%.6f,%.6f,%.3f\n", s->e_brake_j / EV_J_PER_KWH, s->e_regen_j / EV_J_PER_KWH,
            rs->e_brake_j > 0 ? 100 * s->e_brake_j / rs->e_brake_j : 0.0);
  }
  diag_note(path, 0, "%u of %u rules fired on %zu braking samples (%.3f kWh of braking, %.3f "
            "regenerated)%s", used, rs->nrules, rs->samples, rs->e_brake_j / EV_J_PER_KWH,
            rs->e_regen_j / EV_J_PER_KWH, rs->none ? "; on some no rule fired" : "");
}

void rule_stats_free(rule_stats *rs) {
  free(rs->r);
  free(rs->deg);
  free(rs->fired);
  memset(rs, 0, sizeof *rs);
}
