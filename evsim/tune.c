/* tune.c: `evsim tune`, a rule base fitted to logged braking.
 *
 *   evsim tune --vehicle V.ini --fis START.fcl [trip options] TRIPS...
 *              [--validate TRIPS...] [--terms] -o TUNED.fcl
 *
 * On the braking samples of the trips (tau_g < 0, where eq 5 reads beta)
 * whose log measures the battery current, the consequents of the rules
 * that conclude beta are chosen, one term per rule (and with --terms the
 * output terms' centres moved, in the partition's order), to lower the
 * squared error of the simulated current, with held-out trips deciding
 * how far to go.  What is fitted and how:
 *
 *  - The data.  Each trip is prepared and simulated once with START
 *    (sim_prepare, sim_run_observed): every braking sample with a measured
 *    current keeps the rules that fire there and their degrees (fis.c,
 *    the reference evaluator's; the inputs are the signals START read),
 *    and the SOC it starts in.  A sample's current under another beta is
 *    the kernel on that one sample at that SOC (ev_trip_window): exact
 *    for the sample, with the SOC path of START held (a change of beta
 *    moves the SOC, and so E_oc, by a fraction of a percent over a trip).
 *  - Beta of a sample from the consequents.  Under ACCU MAX the aggregate
 *    depends on the rules only through h_t, the largest degree of the
 *    rules concluding each output term t (ACT is monotone in the degree),
 *    so beta is that of a small model of T rules "IF h_t IS id THEN beta
 *    IS t" over the same output, evaluated by fz_eval (the mini model).
 *    It is checked against START's own beta on every sample.
 *  - The search.  Greedy: each step takes the move that lowers the
 *    training error most, net of the regularisation -- a rule's
 *    consequent to another term, or (--terms) a term's centre to another
 *    point of a grid of 1/200 of the range, between its neighbours' --
 *    keeping the gains of the others until a move touches their samples
 *    (lazy re-evaluation).  The regularisation pulls towards START:
 *    lambda x (the rule's firing on the training samples, the sum of its
 *    degrees) per term step away from its START term; for a centre, lambda
 *    x the term's firing per term spacing (range / T) moved.  Rules that
 *    fire on fewer than --min-samples training samples are not moved: a
 *    rule the data do not see keeps its text.
 *  - Early stopping.  After every step the error on the held-out trips'
 *    braking samples (the same fast evaluation); the search stops when it
 *    has not improved for --patience steps, or no move gains, and the
 *    model of the best held-out step is the result.
 *  - The output.  START's text, with the changed consequents' term names
 *    replaced (each annotated with the term it was) and, with --terms, the
 *    output terms rewritten as point lists; every other rule, term and
 *    comment as it was.  The header comment says what it was tuned on, the
 *    command, every rule changed and by how much, and the braking current
 *    error before and after on the training and the held-out trips, from
 *    full simulations (sim_run) of START and of the result.  The text is
 *    read back by fclc's front end and must be the tuned model exactly.
 */
#include "evsim.h"

#include <ctype.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "fz_eval.h"
#include "libfclc.h"

enum { TUNE_MAX_TERMS = 64, TUNE_GRID = 200, TUNE_COARSE = 4 };

static const char tune_help[] =
    "usage: evsim tune --vehicle V.ini --fis START.fcl [trip options] TRIPS...\n"
    "                  [--validate TRIPS...] [--terms] [--objective neg|braking]\n"
    "                  [--lambda L] [--min-samples N] [--patience N] [--max-steps N]\n"
    "                  [--name NAME] -o TUNED.fcl\n"
    "Fits the rule base of START to logged braking: on the braking samples of TRIPS\n"
    "(tau_g < 0) where the log measures the battery current, picks the consequent of\n"
    "each rule that concludes beta (and with --terms moves the output terms' centres,\n"
    "keeping their order) to lower the squared error of the simulated current, greedily,\n"
    "one move at a time, stopping early on held-out trips.  Writes START's text with\n"
    "the changes and a header saying what it was tuned on, what changed and by how\n"
    "much, and the held-out error before and after (README: evsim tune).\n"
    "  -o TUNED.fcl       the tuned model (FCL); nothing is written on an error\n"
    "  --validate TRIPS.. held-out trips (after the option), which choose how far to\n"
    "                     go; default every third of TRIPS (the 3rd, 6th, ...; of two\n"
    "                     trips the second)\n"
    "  --terms            also move the output terms' centres (the peaks of their\n"
    "                     point lists; the breakpoints at a centre move with it, so a\n"
    "                     strong partition stays one), on a grid of 1/200 of the range\n"
    "  --objective SET    the braking samples whose error counts: neg (default), those\n"
    "                     whose measured current is negative (the battery charged: the\n"
    "                     paper's Table 3, I < 0); braking, all of them (also those where\n"
    "                     the car drew current while the model brakes)\n"
    "  --lambda L         the pull towards START, in A^2 per unit of firing per term\n"
    "                     step (default 1): a rule moves one term only when that lowers\n"
    "                     the training error by L x the sum of its degrees\n"
    "  --min-samples N    rules that fire on fewer training samples keep their\n"
    "                     consequent (default 20)\n"
    "  --patience N       stop after N steps without a better held-out error (default 40)\n"
    "  --max-steps N      at most N moves (default 3000)\n"
    "  --name NAME        the FUNCTION_BLOCK's name in TUNED.fcl (default START's)\n"
    "trip options (--fis is START; --regen is fuzzy):\n";

/* A model's braking figures over some trips, from full simulations: the
 * braking samples' current error, Table 3's, the battery energy. */
typedef struct {
  double sse_brake, sse_bneg, sse_neg, e_meas, e_sim;
  size_t n_brake, n_bneg, n_neg, ntrips;
  double errs[1024];      /* per-trip |energy error|, for the median        */
} figures;

static double sq(double x) { return x * x; }

static void fig_sample(figures *f, const sim_braking *b) {
  double meas = b->t->ch[CH_CURRENT] ? b->t->ch[CH_CURRENT][b->i] : NAN_D;
  if (isfinite(meas)) {
    f->sse_brake += sq(b->current_a - meas);
    f->n_brake++;
    if (meas < 0) {
      f->sse_bneg += sq(b->current_a - meas);
      f->n_bneg++;
    }
  }
}

static double mse(double sse, size_t n) { return n ? sse / (double)n : NAN_D; }

/* The objective's figure: the braking samples it counts */
static double fig_obj(const figures *f, bool neg_only) {
  return neg_only ? mse(f->sse_bneg, f->n_bneg) : mse(f->sse_brake, f->n_brake);
}

static void figures_add(figures *f, const run_totals *tot) {
  if (tot->m.n_cur_neg) {
    f->sse_neg += tot->m.sse_neg;
    f->n_neg += tot->m.n_cur_neg;
  }
  if (tot->m.n_energy && isfinite(tot->m.energy_error_pct)) {
    f->e_meas += tot->m.m_battery_j;
    f->e_sim += tot->m.s_battery_j;
    if (f->ntrips < sizeof f->errs / sizeof f->errs[0])
      f->errs[f->ntrips++] = fabs(tot->m.energy_error_pct);
  }
}

/* ---- data ------------------------------------------------------------- */

typedef struct {
  trip t;
  sim_trip st;            /* START's preparation: the kernel's arrays       */
  bool hold;
  const char *path;
} ttrip;

typedef struct {
  uint32_t trip, i;       /* the trip, the log row                          */
  uint32_t first, n;      /* its fired rules in the pool                    */
  double soc, meas;       /* the SOC it starts in (START), measured current */
  double beta, cur, err;  /* now: beta, simulated current, squared error    */
  uint64_t tmask;         /* output terms with h_t > 0                      */
} tsample;

typedef struct {
  /* the start model and its beta output */
  const fz_model *m;
  fis_binding bind;
  unsigned ovar, t0, nt;  /* the output's vars index, first term, count     */
  uint8_t act;
  /* the mini model (see the top) and its evaluator */
  fz_model mini;
  fz_var *mvars;
  fz_term *mterms;
  double *mparams;
  fz_rule *mrules;
  fz_code *mcode;
  fz_concl *mconcl;
  fz_block mblock;
  uint16_t *minputs, moutput;
  void *ws;
  size_t wsz;
  fz_options opt;
  /* the tuned model's state */
  int *x, *x0;            /* per rule: its term (0..nt-1), -1 if not beta's */
  double *supp;           /* per rule: the sum of its degrees, training     */
  size_t *nfire;          /* per rule: training samples where it fires      */
  double c[TUNE_MAX_TERMS], c0[TUNE_MAX_TERMS];   /* centres (--terms)     */
  double *p0;             /* the output terms' START parameters             */
  /* samples: training first, then held out */
  tsample *s;
  size_t ns, cap, ntrain;
  uint32_t *prule;
  double *pdeg;
  size_t np, pcap;
  size_t *rfirst, *rlist; /* CSR: the samples of each rule                  */
  double *deg;            /* scratch of fis_degrees                         */
  unsigned *fired;
  double sse_train, sse_hold;
  size_t nhold;
  /* the vehicle */
  sim_model sm;
  ev_ext ext;
  ttrip *trips;
  int ntrips, cur_trip;
  figures *fig;           /* where the run being read counts               */
  /* options */
  double lambda;
  size_t min_samples;
  int patience, max_steps;
  bool terms;
  bool neg_only;          /* --objective neg: measured I < 0 only          */
} tuner;

/* Is rule r's only use of the beta output one plain conclusion?  Returns
 * its term offset, -1 when the rule does not conclude beta, -2 when it
 * does so in a way tune cannot move (hedges, twice). */
static int rule_term(const tuner *T, unsigned r) {
  const fz_model *m = T->m;
  const fz_rule *ru = &m->rules[r];
  int t = -1;
  for (unsigned k = 0; k < ru->nconcl; k++) {
    const fz_concl *c = &m->concls[ru->first_concl + k];
    if (c->var != T->ovar)
      continue;
    if (t != -1 || c->nhedges)
      return -2;
    t = c->term - (int)T->t0;
  }
  return t;
}

/* The peak of output term t: the x where its point list reaches its top,
 * the inner end of a shoulder (first and last terms); NaN when it is no
 * point list or has a plateau inside. */
static double term_peak(const tuner *T, const double *p, unsigned t) {
  const fz_term *tm = &T->m->terms[T->t0 + t];
  unsigned np = tm->nparams / 2;
  double top = 0;
  int first = -1, last = -1;
  if (tm->shape != FZ_SHAPE_POINTS || np < 2)
    return NAN_D;
  p += tm->first_param;
  for (unsigned k = 0; k < np; k++)
    top = p[2 * k + 1] > top ? p[2 * k + 1] : top;
  for (unsigned k = 0; k < np; k++)
    if (p[2 * k + 1] == top) {
      if (first < 0)
        first = (int)k;
      last = (int)k;
    }
  if (t == 0)
    return p[2 * last];
  if (t + 1 == T->nt)
    return p[2 * first];
  return first == last ? p[2 * first] : NAN_D;
}

/* Checks START and builds the mini model over its beta output. */
static bool tuner_model(tuner *T, const char *path) {
  const fz_model *m = T->m;
  const fz_var *ov = &m->vars[m->outputs[T->bind.out]];
  unsigned nt, np = 0;
  int act = -1;
  bool ok = true;
  T->ovar = m->outputs[T->bind.out];
  T->t0 = ov->first_term;
  T->nt = nt = ov->nterms;
  if (ov->accu != FZ_SNORM_MAX) {
    diag_error(path, 0, "tune needs ACCU : MAX for '%s' (the aggregate is then a function of "
               "the largest degree of each term)", ov->name);
    return false;
  }
  if (nt < 2 || nt > TUNE_MAX_TERMS) {
    diag_error(path, 0, "tune needs 2 to %d terms of '%s', not %u", TUNE_MAX_TERMS, ov->name,
               nt);
    return false;
  }
  T->deg = xcalloc(m->nrules, sizeof *T->deg);
  T->fired = xcalloc(m->nrules, sizeof *T->fired);
  T->x = xcalloc(m->nrules, sizeof *T->x);
  T->x0 = xcalloc(m->nrules, sizeof *T->x0);
  T->supp = xcalloc(m->nrules, sizeof *T->supp);
  T->nfire = xcalloc(m->nrules, sizeof *T->nfire);
  for (unsigned r = 0; r < m->nrules; r++) {
    int t = rule_term(T, r);
    if (t == -2) {
      diag_error(path, m->rules[r].line, "rule %lu concludes '%s' with a hedge or twice: tune "
                 "moves plain conclusions only", (unsigned long)m->rules[r].number, ov->name);
      ok = false;
    }
    T->x[r] = T->x0[r] = t < 0 ? -1 : t;
    if (t >= 0) {
      uint8_t a = m->blocks[m->rules[r].block].act;
      if (act >= 0 && a != act) {
        diag_error(path, m->rules[r].line, "tune needs one ACT for the rules that conclude "
                   "'%s'", ov->name);
        ok = false;
      }
      act = a;
    }
  }
  if (act < 0) {
    diag_error(path, 0, "no rule concludes '%s'", ov->name);
    ok = false;
  }
  if (!ok)
    return false;
  T->act = (uint8_t)act;
  /* the mini model: inputs h_0 .. h_(nt-1) on [0, 1], term id = (0,0)(1,1),
   * so mu = h exactly; the output a copy of beta's with its terms */
  for (unsigned t = 0; t < nt; t++)
    np += m->terms[T->t0 + t].nparams;
  T->mvars = xcalloc(nt + 1, sizeof *T->mvars);
  T->mterms = xcalloc(2 * nt, sizeof *T->mterms);
  T->mparams = xcalloc(4 * nt + np, sizeof *T->mparams);
  T->p0 = xcalloc(4 * nt + np, sizeof *T->p0);
  T->mrules = xcalloc(nt, sizeof *T->mrules);
  T->mcode = xcalloc(nt, sizeof *T->mcode);
  T->mconcl = xcalloc(nt, sizeof *T->mconcl);
  T->minputs = xcalloc(nt, sizeof *T->minputs);
  np = 4 * nt;
  for (unsigned t = 0; t < nt; t++) {
    fz_var *v = &T->mvars[t];
    fz_term *in = &T->mterms[t], *out = &T->mterms[nt + t];
    const fz_term *src = &m->terms[T->t0 + t];
    v->name = "h";
    v->kind = FZ_VAR_INPUT;
    v->has_range = 1;
    v->first_term = (uint16_t)t;
    v->nterms = 1;
    v->min = 0, v->max = 1;
    in->name = "id";
    in->var = (uint16_t)t;
    in->shape = FZ_SHAPE_POINTS;
    in->first_param = 4 * t;
    in->nparams = 4;
    T->mparams[4 * t + 2] = T->mparams[4 * t + 3] = 1;
    *out = *src;
    out->var = (uint16_t)nt;
    out->first_param = np;
    memcpy(T->mparams + np, m->params + src->first_param, src->nparams * sizeof(double));
    np += src->nparams;
    T->mcode[t].op = FZ_OP_TERM;
    T->mcode[t].var = (uint16_t)t;
    T->mcode[t].term = (uint16_t)t;
    T->mconcl[t].var = (uint16_t)nt;
    T->mconcl[t].term = (uint16_t)(nt + t);
    T->mrules[t].first_code = t, T->mrules[t].ncode = 1;
    T->mrules[t].first_concl = t, T->mrules[t].nconcl = 1;
    T->mrules[t].weight = 1;
    T->mrules[t].number = t + 1;
    T->minputs[t] = (uint16_t)t;
  }
  T->mvars[nt] = *ov;
  T->mvars[nt].first_term = (uint16_t)nt;
  T->moutput = (uint16_t)nt;
  T->mblock.name = "mini";
  T->mblock.and_op = FZ_TNORM_MIN, T->mblock.or_op = FZ_SNORM_MAX, T->mblock.act = T->act;
  T->mblock.nrules = nt;
  T->mini.name = "tune";
  T->mini.source = "tune";
  T->mini.dialect = m->dialect;
  T->mini.nvars = (uint16_t)(nt + 1), T->mini.nterms = (uint16_t)(2 * nt);
  T->mini.nblocks = 1;
  T->mini.nparams = np, T->mini.ncode = nt, T->mini.nconcls = nt, T->mini.nrules = nt;
  T->mini.vars = T->mvars, T->mini.terms = T->mterms, T->mini.params = T->mparams;
  T->mini.blocks = &T->mblock, T->mini.rules = T->mrules, T->mini.code = T->mcode;
  T->mini.concls = T->mconcl;
  T->mini.ninputs = (uint16_t)nt, T->mini.noutputs = 1;
  T->mini.inputs = T->minputs, T->mini.outputs = &T->moutput;
  T->wsz = fz_workspace_size(&T->mini);
  T->ws = xmalloc(T->wsz);
  T->opt.centroid = FZ_CENTROID_EXACT;
  memcpy(T->p0, T->mparams, np * sizeof(double));
  if (T->terms) {
    for (unsigned t = 0; t < nt; t++) {
      T->c[t] = T->c0[t] = term_peak(T, m->params, t);
      if (!isfinite(T->c[t]) || (t && !(T->c[t] > T->c[t - 1]))) {
        diag_error(path, 0, "--terms needs the terms of '%s' to be point lists with one peak "
                   "each, in ascending order ('%s' is not)", ov->name,
                   m->terms[T->t0 + t].name);
        return false;
      }
    }
  }
  return true;
}

/* beta from the largest degree of each output term, as sim.c holds it */
static double mini_beta(tuner *T, const double *h) {
  double y = 0;
  fz_eval(&T->mini, &T->opt, h, &y, T->ws, T->wsz);
  return y > 0 ? (y < 1 ? y : 1) : 0;
}

/* The h vector of sample s (rule r_over concluding term u_over instead),
 * its beta, and the terms it touches. */
static double sample_beta(tuner *T, const tsample *s, int r_over, int u_over, uint64_t *mask) {
  double h[TUNE_MAX_TERMS] = {0};
  uint64_t mk = 0;
  for (uint32_t k = s->first; k < s->first + s->n; k++) {
    uint32_t r = T->prule[k];
    int t = (int)r == r_over ? u_over : T->x[r];
    if (T->pdeg[k] > h[t])
      h[t] = T->pdeg[k];
    mk |= (uint64_t)1 << t;
  }
  if (mask)
    *mask = mk;
  return mini_beta(T, h);
}

/* The simulated current of sample s under beta: the kernel on that one
 * sample, at the SOC START's run reached there. */
static double sample_current(tuner *T, const tsample *s, double beta) {
  ttrip *tr = &T->trips[s->trip];
  ev_trip w;
  double pm, bi, bv, bs, keep;
  ev_drive_out d = {&pm, NULL, NULL, NULL, NULL};
  ev_battery_trip_out b = {&bi, &bv, &bs, NULL, NULL, NULL, &keep, NULL, 0, 0};
  ev_trip_window(&tr->st.k, s->i, 1, &w);
  w.soc0 = s->soc;
  double save = w.beta[0];
  w.beta[0] = beta;
  ev_trip_drive(&T->sm.veh.v, T->sm.tb, &T->ext, &w, &d);
  ev_trip_battery(&T->sm.veh.v, T->sm.tb, &T->ext, &w, &pm, &b);
  w.beta[0] = save;
  return bi;
}

/* ---- reading the trips ------------------------------------------------ */

static void on_braking(void *ctx, const sim_braking *b) {
  tuner *T = ctx;
  fig_sample(T->fig, b);
  const fz_model *m = T->m;
  double in[FIS_MAX_INPUTS], meas = b->t->ch[CH_CURRENT] ? b->t->ch[CH_CURRENT][b->i] : NAN_D;
  double *deg;
  unsigned *fired;
  int n;
  tsample *s;
  if (!isfinite(meas) || (T->neg_only && !(meas < 0)))
    return;
  if (T->ns == T->cap) {
    T->cap = T->cap ? 2 * T->cap : 4096;
    T->s = xrealloc(T->s, T->cap * sizeof *T->s);
  }
  if (T->np + m->nrules > T->pcap) {
    while (T->np + m->nrules > T->pcap)
      T->pcap = T->pcap ? 2 * T->pcap : 65536;
    T->prule = xrealloc(T->prule, T->pcap * sizeof *T->prule);
    T->pdeg = xrealloc(T->pdeg, T->pcap * sizeof *T->pdeg);
  }
  deg = T->deg, fired = T->fired;
  for (int k = 0; k < T->bind.nin; k++)
    in[k] = b->sig[T->bind.sig[k]];
  n = fis_degrees(m, in, deg, fired);
  s = &T->s[T->ns++];
  memset(s, 0, sizeof *s);
  s->trip = (uint32_t)T->cur_trip;
  s->i = (uint32_t)b->i;
  s->soc = b->soc;
  s->meas = meas;
  s->first = (uint32_t)T->np;
  for (int j = 0; j < n; j++)
    if (T->x[fired[j]] >= 0) {
      T->prule[T->np] = fired[j];
      T->pdeg[T->np++] = deg[j];
    }
  s->n = (uint32_t)(T->np - s->first);
  s->beta = b->beta;   /* START's, checked against the mini model later */
  s->cur = b->current_a;
}

/* Reads and simulates every trip with START; training samples first. */
static bool tuner_data(tuner *T, const trip_setup *ts, const char **train, int ntrain,
                       const char **hold, int nhold, figures *start_fig) {
  bool ok = true;
  T->ntrips = ntrain + nhold;
  T->trips = xcalloc((size_t)T->ntrips, sizeof *T->trips);
  for (int pass = 0; pass < 2; pass++)
    for (int k = 0; k < (pass ? nhold : ntrain); k++) {
      int ti = pass ? ntrain + k : k;
      ttrip *tr = &T->trips[ti];
      run_totals tot;
      tr->path = pass ? hold[k] : train[k];
      tr->hold = pass;
      if (!trip_setup_load(&tr->t, tr->path, ts, &T->sm.veh)) {
        ok = false;
        continue;
      }
      if (!tr->t.ch[CH_CURRENT])
        diag_warning(tr->path, 0, "no measured current_a: the trip tells tune nothing");
      /* the kernel's arrays (their betas are the fast evaluation's, set
       * per sample: prepared without the FIS), then START's run, whose
       * figures are the "before" of the header */
      T->sm.regen = EV_REGEN_FULL;
      sim_prepare(&tr->st, &T->sm, &tr->t, ts->soc0_pct, SIM_BETA_BRAKING);
      T->sm.regen = EV_REGEN_FUZZY;
      T->cur_trip = ti;
      T->fig = &start_fig[pass];
      sim_run_observed(&T->sm, &tr->t, ts->soc0_pct, NULL, &tot, on_braking, T);
      figures_add(T->fig, &tot);
      if (!pass)
        T->ntrain = T->ns;
    }
  T->nhold = T->ns - T->ntrain;
  return ok;
}

/* The samples of each rule (CSR), the rules' firing, and the check of the
 * fast evaluation against START's run on every sample. */
static bool tuner_index(tuner *T) {
  const fz_model *m = T->m;
  size_t *cnt = xcalloc(m->nrules + 1, sizeof *cnt);
  double worst_b = 0, worst_i = 0;
  for (size_t i = 0; i < T->ns; i++)
    for (uint32_t k = T->s[i].first; k < T->s[i].first + T->s[i].n; k++) {
      cnt[T->prule[k]]++;
      if (i < T->ntrain) {
        T->supp[T->prule[k]] += T->pdeg[k];
        T->nfire[T->prule[k]]++;
      }
    }
  T->rfirst = xcalloc(m->nrules + 1, sizeof *T->rfirst);
  for (unsigned r = 0; r < m->nrules; r++)
    T->rfirst[r + 1] = T->rfirst[r] + cnt[r];
  T->rlist = xmalloc((T->rfirst[m->nrules] ? T->rfirst[m->nrules] : 1) * sizeof *T->rlist);
  memset(cnt, 0, (m->nrules + 1) * sizeof *cnt);
  for (size_t i = 0; i < T->ns; i++)
    for (uint32_t k = T->s[i].first; k < T->s[i].first + T->s[i].n; k++) {
      uint32_t r = T->prule[k];
      T->rlist[T->rfirst[r] + cnt[r]++] = i;
    }
  free(cnt);
  T->sse_train = T->sse_hold = 0;
  for (size_t i = 0; i < T->ns; i++) {
    tsample *s = &T->s[i];
    double b = sample_beta(T, s, -1, 0, &s->tmask), c = sample_current(T, s, s->beta);
    worst_b = fmax(worst_b, fabs(b - s->beta));
    worst_i = fmax(worst_i, fabs(c - s->cur));
    s->beta = b;
    s->cur = sample_current(T, s, b);
    s->err = sq(s->cur - s->meas);
    *(i < T->ntrain ? &T->sse_train : &T->sse_hold) += s->err;
  }
  /* the fast path is the simulation, or tune would fit something else */
  if (worst_b > 1e-9 || worst_i > 1e-6) {
    diag_error(NULL, 0, "tune: internal: the fast evaluation is not the simulation (beta off by "
               "%g, current by %g A)", worst_b, worst_i);
    return false;
  }
  return true;
}

/* ---- the search ------------------------------------------------------- */

typedef struct {
  int to;                 /* rule: the term; centre: the grid point         */
  double gain;
  bool fresh;
} cand;

typedef struct {
  bool term;              /* a centre move, else a rule's                   */
  int idx, from, to;      /* rule or term; terms (rule), or grid points     */
  double gain, mse_train, mse_hold;
} step;

/* The grid point nearest x, and back (centres live on the grid; START's
 * keep their own value until moved). */
static double grid_x(const tuner *T, int k) {
  const fz_var *v = &T->m->vars[T->ovar];
  char buf[32];
  double x = v->min + (v->max - v->min) * k / TUNE_GRID, y;
  /* the value the text will say, so that the model is its text */
  snprintf(buf, sizeof buf, "%.6g", x);
  y = strtod(buf, NULL);
  return y;
}

/* The output terms with centre s at x: every breakpoint at its centre
 * moves with it; false when that breaks an order (then nothing changes). */
static bool centre_set(tuner *T, unsigned s, double x, double *p) {
  const fz_var *v = &T->m->vars[T->ovar];
  double old = T->c[s];
  if (!(x >= v->min && x <= v->max) || (s > 0 && !(x > T->c[s - 1])) ||
      (s + 1 < T->nt && !(x < T->c[s + 1])))
    return false;
  for (unsigned t = 0; t < T->nt; t++) {
    const fz_term *tm = &T->mterms[T->nt + t];
    double *q = p + tm->first_param, prev = -INF_D;
    for (unsigned k = 0; k < tm->nparams / 2; k++) {
      double xk = q[2 * k] == old ? x : q[2 * k];
      if (xk < prev)
        return false;
      prev = xk;
    }
  }
  for (unsigned t = 0; t < T->nt; t++) {
    const fz_term *tm = &T->mterms[T->nt + t];
    double *q = p + tm->first_param;
    for (unsigned k = 0; k < tm->nparams / 2; k++)
      if (q[2 * k] == old)
        q[2 * k] = x;
  }
  return true;
}

/* The regularisation of rule r at term u, and of centre s at x. */
static double pen_rule(const tuner *T, unsigned r, int u) {
  return T->lambda * T->supp[r] * abs(u - T->x0[r]);
}

static double term_support(const tuner *T, unsigned t) {
  double w = 0;
  for (size_t i = 0; i < T->ntrain; i++)
    if (T->s[i].tmask >> t & 1)
      for (uint32_t k = T->s[i].first; k < T->s[i].first + T->s[i].n; k++)
        if (T->x[T->prule[k]] == (int)t)
          w += T->pdeg[k];
  return w;
}

static double pen_centre(const tuner *T, unsigned s, double x, double supp) {
  const fz_var *v = &T->m->vars[T->ovar];
  return T->lambda * supp * fabs(x - T->c0[s]) / ((v->max - v->min) / T->nt);
}

/* The best other term for rule r, by net gain on the training samples. */
static void eval_rule(tuner *T, unsigned r, cand *c) {
  double base = pen_rule(T, r, T->x[r]);
  c->gain = -INF_D;
  c->to = T->x[r];
  c->fresh = true;
  if (T->x[r] < 0 || T->nfire[r] < T->min_samples)
    return;
  for (int u = 0; u < (int)T->nt; u++) {
    double d = 0;
    if (u == T->x[r])
      continue;
    for (size_t k = T->rfirst[r]; k < T->rfirst[r + 1] && T->rlist[k] < T->ntrain; k++) {
      tsample *s = &T->s[T->rlist[k]];
      double b = sample_beta(T, s, (int)r, u, NULL);
      d += sq(sample_current(T, s, b) - s->meas) - s->err;
    }
    d = -d - (pen_rule(T, r, u) - base);
    if (d > c->gain)
      c->gain = d, c->to = u;
  }
}

/* Recomputes the samples in list (or all when list is NULL) after a move,
 * keeping the error sums. */
static void refresh(tuner *T, const size_t *list, size_t n) {
  for (size_t k = 0; k < (list ? n : T->ns); k++) {
    size_t i = list ? list[k] : k;
    tsample *s = &T->s[i];
    double e0 = s->err;
    s->beta = sample_beta(T, s, -1, 0, &s->tmask);
    s->cur = sample_current(T, s, s->beta);
    s->err = sq(s->cur - s->meas);
    *(i < T->ntrain ? &T->sse_train : &T->sse_hold) += s->err - e0;
  }
}

/* The best grid point for centre s.  Only samples that touch a term with
 * a breakpoint at the centre can change. */
static void eval_centre(tuner *T, unsigned s, cand *c) {
  double supp = term_support(T, s), base = pen_centre(T, s, T->c[s], supp);
  double *keep = xmalloc(T->mini.nparams * sizeof *keep);
  uint64_t touch = 0;
  c->gain = -INF_D;
  c->to = -1;
  c->fresh = true;
  for (unsigned t = 0; t < T->nt; t++) {
    const fz_term *tm = &T->mterms[T->nt + t];
    for (unsigned k = 0; k < tm->nparams / 2; k++)
      if (T->mparams[tm->first_param + 2 * k] == T->c[s])
        touch |= (uint64_t)1 << t;
  }
  memcpy(keep, T->mparams, T->mini.nparams * sizeof *keep);
  /* every TUNE_COARSE-th grid point, then the points around the best */
  for (int pass = 0; pass < 2; pass++) {
    int lo = 0, hi = TUNE_GRID, by = TUNE_COARSE, best = c->to;
    if (pass) {
      if (best < 0)
        break;
      lo = best - TUNE_COARSE + 1, hi = best + TUNE_COARSE - 1, by = 1;
    }
    for (int g = lo < 0 ? 0 : lo; g <= hi && g <= TUNE_GRID; g += by) {
      double x = grid_x(T, g), d = 0;
      if (x == T->c[s] || (pass && g == best) || !centre_set(T, s, x, T->mparams))
        continue;
      for (size_t i = 0; i < T->ntrain; i++) {
        tsample *p = &T->s[i];
        if (p->tmask & touch)
          d += sq(sample_current(T, p, sample_beta(T, p, -1, 0, NULL)) - p->meas) - p->err;
      }
      memcpy(T->mparams, keep, T->mini.nparams * sizeof *keep);
      d = -d - (pen_centre(T, s, x, supp) - base);
      if (d > c->gain)
        c->gain = d, c->to = g;
    }
  }
  free(keep);
}

/* The moves of one search, and the state at its best held-out step. */
typedef struct {
  step *v;
  int n, cap, best;       /* best: steps taken at the best held-out error  */
  double best_hold, start_train, start_hold;
  const char *why;        /* why it stopped                                 */
} tpath;

static void push_step(tpath *P, step s) {
  if (P->n == P->cap) {
    P->cap = P->cap ? 2 * P->cap : 256;
    P->v = xrealloc(P->v, (size_t)P->cap * sizeof *P->v);
  }
  P->v[P->n++] = s;
}

static void apply_rule(tuner *T, unsigned r, int u) {
  T->x[r] = u;
  refresh(T, T->rlist + T->rfirst[r], T->rfirst[r + 1] - T->rfirst[r]);
}

static void apply_centre(tuner *T, unsigned s, double x) {
  if (centre_set(T, s, x, T->mparams))
    T->c[s] = x;
  refresh(T, NULL, 0);
}

static void search(tuner *T, tpath *P) {
  const fz_model *m = T->m;
  cand *cr = xcalloc(m->nrules, sizeof *cr), ct[TUNE_MAX_TERMS];
  unsigned char *mark = xcalloc(m->nrules, 1);
  double ntr = T->ntrain ? (double)T->ntrain : 1, nho = T->nhold ? (double)T->nhold : 1;
  bool tty = isatty(2);
  memset(P, 0, sizeof *P);
  P->start_train = T->sse_train / ntr;
  P->best_hold = P->start_hold = T->sse_hold / nho;
  P->why = "no move lowers the training error by more than its pull towards START";
  for (unsigned r = 0; r < m->nrules; r++)
    eval_rule(T, r, &cr[r]);
  for (unsigned s = 0; s < T->nt; s++) {
    ct[s].fresh = false;
    ct[s].gain = T->terms ? INF_D : -INF_D;   /* evaluated when first at the top */
  }
  for (;;) {
    /* the top candidate; a stale one is evaluated again and the top sought
     * again (lazy greedy); when nothing gains, every stale one is */
    int best = -1;
    bool term = false, stale_left = false;
    double g = 0;
    for (unsigned r = 0; r < m->nrules; r++)
      if (cr[r].gain > g)
        g = cr[r].gain, best = (int)r, term = false;
    for (unsigned s = 0; T->terms && s < T->nt; s++)
      if (ct[s].gain > g)
        g = ct[s].gain, best = (int)s, term = true;
    if (best >= 0 && !(term ? ct[best].fresh : cr[best].fresh)) {
      if (term)
        eval_centre(T, (unsigned)best, &ct[best]);
      else
        eval_rule(T, (unsigned)best, &cr[best]);
      continue;
    }
    if (best < 0) {
      for (unsigned r = 0; r < m->nrules; r++)
        if (!cr[r].fresh)
          eval_rule(T, r, &cr[r]), stale_left = true;
      for (unsigned s = 0; T->terms && s < T->nt; s++)
        if (!ct[s].fresh)
          eval_centre(T, s, &ct[s]), stale_left = true;
      if (stale_left)
        continue;
      break;
    }
    if (P->n >= T->max_steps) {
      P->why = "--max-steps reached";
      break;
    }
    step st = {term, best, 0, 0, g, 0, 0};
    if (term) {
      st.from = (int)(T->c[best] * 1e6), st.to = ct[best].to;
      apply_centre(T, (unsigned)best, grid_x(T, ct[best].to));
      for (unsigned r = 0; r < m->nrules; r++)
        cr[r].fresh = false;
      for (unsigned s = 0; s < T->nt; s++)
        ct[s].fresh = false;
    } else {
      unsigned r = (unsigned)best;
      st.from = T->x[r], st.to = cr[r].to;
      apply_rule(T, r, cr[r].to);
      /* the rules that share a sample with r, and every centre, are stale */
      for (size_t k = T->rfirst[r]; k < T->rfirst[r + 1]; k++) {
        const tsample *s = &T->s[T->rlist[k]];
        for (uint32_t q = s->first; q < s->first + s->n; q++)
          mark[T->prule[q]] = 1;
      }
      for (unsigned q = 0; q < m->nrules; q++)
        if (mark[q])
          cr[q].fresh = false, mark[q] = 0;
      eval_rule(T, r, &cr[r]);
      for (unsigned s = 0; s < T->nt; s++)
        ct[s].fresh = false;
    }
    st.mse_train = T->sse_train / ntr;
    st.mse_hold = T->sse_hold / nho;
    push_step(P, st);
    if (st.mse_hold < P->best_hold) {
      P->best_hold = st.mse_hold;
      P->best = P->n;
    }
    if (tty)
      fprintf(stderr, "\revsim tune: step %d: training %.3f, held out %.3f A^2 (best %.3f at "
              "step %d)   ", P->n, st.mse_train, st.mse_hold, P->best_hold, P->best);
    if (P->n - P->best >= T->patience) {
      P->why = "no better held-out error in --patience steps";
      break;
    }
  }
  if (tty)
    fputc('\n', stderr);
  free(cr);
  free(mark);
}

/* Back to START, then the first P->best moves: the result. */
static void replay(tuner *T, const tpath *P) {
  const fz_model *m = T->m;
  for (unsigned r = 0; r < m->nrules; r++)
    T->x[r] = T->x0[r];
  memcpy(T->mparams, T->p0, T->mini.nparams * sizeof *T->mparams);
  memcpy(T->c, T->c0, sizeof T->c);
  for (int k = 0; k < P->best; k++) {
    const step *s = &P->v[k];
    if (s->term) {
      if (centre_set(T, (unsigned)s->idx, grid_x(T, s->to), T->mparams))
        T->c[s->idx] = grid_x(T, s->to);
    } else {
      T->x[s->idx] = s->to;
    }
  }
  refresh(T, NULL, 0);
}

/* ---- the tuned model and its simulation ------------------------------- */

/* START with the tuned consequents and output terms, in memory. */
typedef struct {
  fz_model m;
  fz_concl *concls;
  double *params;
} tuned_model;

static void tuned_make(const tuner *T, tuned_model *u) {
  const fz_model *m = T->m;
  u->m = *m;
  u->concls = xmalloc((m->nconcls ? m->nconcls : 1) * sizeof *u->concls);
  u->params = xmalloc((m->nparams ? m->nparams : 1) * sizeof *u->params);
  memcpy(u->concls, m->concls, m->nconcls * sizeof *u->concls);
  memcpy(u->params, m->params, m->nparams * sizeof *u->params);
  for (unsigned r = 0; r < m->nrules; r++) {
    const fz_rule *ru = &m->rules[r];
    for (unsigned k = 0; k < ru->nconcl && T->x[r] >= 0; k++)
      if (u->concls[ru->first_concl + k].var == T->ovar)
        u->concls[ru->first_concl + k].term = (uint16_t)(T->t0 + (unsigned)T->x[r]);
  }
  for (unsigned t = 0; t < T->nt; t++) {
    const fz_term *src = &m->terms[T->t0 + t];
    memcpy(u->params + src->first_param, T->mparams + T->mterms[T->nt + t].first_param,
           src->nparams * sizeof(double));
  }
  u->m.concls = u->concls;
  u->m.params = u->params;
}


static int cmp_d(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static double median(const double *v, size_t n) {
  double *w, m;
  if (!n)
    return NAN_D;
  w = xmalloc(n * sizeof *w);
  memcpy(w, v, n * sizeof *w);
  qsort(w, n, sizeof *w, cmp_d);
  m = n % 2 ? w[n / 2] : (w[n / 2 - 1] + w[n / 2]) / 2;
  free(w);
  return m;
}

static void on_fig(void *ctx, const sim_braking *b) { fig_sample(ctx, b); }

static void simulate(tuner *T, const trip_setup *ts, const beta_source *b, bool hold,
                     figures *f) {
  beta_source keep = T->sm.beta;
  memset(f, 0, sizeof *f);
  T->sm.beta = *b;
  for (int k = 0; k < T->ntrips; k++) {
    run_totals tot;
    if (T->trips[k].hold != hold || !T->trips[k].t.path)
      continue;
    sim_run_observed(&T->sm, &T->trips[k].t, ts->soc0_pct, NULL, &tot, on_fig, f);
    figures_add(f, &tot);
  }
  T->sm.beta = keep;
}

/* ---- the text --------------------------------------------------------- */

/* FCL tokens of a text, comments skipped: (* *), slash-star, //, #. */
typedef struct {
  const char *s;
  size_t n, pos;
  size_t start, len;      /* the token found                                */
} scan;

static bool next_tok(scan *z) {
  const char *s = z->s;
  for (;;) {
    while (z->pos < z->n && isspace((unsigned char)s[z->pos]))
      z->pos++;
    if (z->pos + 1 < z->n && ((s[z->pos] == '(' && s[z->pos + 1] == '*') ||
                              (s[z->pos] == '/' && s[z->pos + 1] == '*'))) {
      char close = s[z->pos] == '(' ? ')' : '/';
      z->pos += 2;
      while (z->pos + 1 < z->n && !(s[z->pos] == '*' && s[z->pos + 1] == close))
        z->pos++;
      z->pos = z->pos + 2 < z->n ? z->pos + 2 : z->n;
    } else if (z->pos < z->n && (s[z->pos] == '#' || (s[z->pos] == '/' && z->pos + 1 < z->n &&
                                                      s[z->pos + 1] == '/'))) {
      while (z->pos < z->n && s[z->pos] != '\n')
        z->pos++;
    } else {
      break;
    }
  }
  if (z->pos >= z->n)
    return false;
  z->start = z->pos;
  if (isalnum((unsigned char)s[z->pos]) || s[z->pos] == '_' || s[z->pos] == '.' ||
      s[z->pos] == '-' || s[z->pos] == '+') {
    z->pos++;
    while (z->pos < z->n && (isalnum((unsigned char)s[z->pos]) || s[z->pos] == '_' ||
                             s[z->pos] == '.'))
      z->pos++;
  } else if (s[z->pos] == ':' && z->pos + 1 < z->n && s[z->pos + 1] == '=') {
    z->pos += 2;
  } else {
    z->pos++;
  }
  z->len = z->pos - z->start;
  return true;
}

static bool tok_is(const scan *z, const char *w) {
  return z->len == strlen(w) && strncasecmp(z->s + z->start, w, z->len) == 0;
}

/* An edit of the text: replace [from, to) by text. */
typedef struct {
  size_t from, to;
  char *text;
} edit;

typedef struct {
  edit *v;
  size_t n, cap;
} edits;

static void add_edit(edits *E, size_t from, size_t to, const char *text) {
  if (E->n == E->cap) {
    E->cap = E->cap ? 2 * E->cap : 64;
    E->v = xrealloc(E->v, E->cap * sizeof *E->v);
  }
  E->v[E->n].from = from, E->v[E->n].to = to, E->v[E->n].text = xstrdup(text);
  E->n++;
}

static int cmp_edit(const void *a, const void *b) {
  const edit *x = a, *y = b;
  return x->from < y->from ? -1 : x->from > y->from;
}

/* A point list as FCL.  (A centre moved onto the range's end repeats the
 * shoulder's last point: kept, so the text is the model point for point.) */
static void points_text(const double *p, unsigned np, char *out, size_t cap) {
  size_t len = 0;
  out[0] = '\0';
  for (unsigned k = 0; k < np && len < cap; k++) {
    char x[32], y[32];
    json_num_fmt(x, sizeof x, p[2 * k]);
    json_num_fmt(y, sizeof y, p[2 * k + 1]);
    len += (size_t)snprintf(out + len, cap - len, " (%s, %s)", x, y);
  }
}

/* The tuned text: START's with the header, the block's name, the changed
 * consequents and the output terms replaced.  NULL after a message. */
static char *tuned_text(const tuner *T, const tuned_model *u, const char *text, size_t len,
                        const char *header, const char *name, const char *path) {
  const fz_model *m = T->m;
  const char *ovname = m->vars[T->ovar].name;
  scan z = {text, len, 0, 0, 0};
  edits E = {0};
  size_t rule = 0, fb = (size_t)-1, out_len = 0;
  bool in_defuzz = false;
  char *out;
  while (next_tok(&z)) {
    if (fb == (size_t)-1 && tok_is(&z, "FUNCTION_BLOCK")) {
      fb = z.start;
      add_edit(&E, 0, z.start, header);
      if (name && next_tok(&z))
        add_edit(&E, z.start, z.start + z.len, name);
    } else if (tok_is(&z, "DEFUZZIFY")) {
      in_defuzz = next_tok(&z) && z.len == strlen(ovname) &&
                  strncmp(text + z.start, ovname, z.len) == 0;
    } else if (tok_is(&z, "END_DEFUZZIFY")) {
      in_defuzz = false;
    } else if (in_defuzz && T->terms && tok_is(&z, "TERM")) {
      unsigned t;
      if (!next_tok(&z))
        break;
      for (t = 0; t < T->nt; t++)
        if (z.len == strlen(m->terms[T->t0 + t].name) &&
            strncmp(text + z.start, m->terms[T->t0 + t].name, z.len) == 0)
          break;
      if (t < T->nt && next_tok(&z) && tok_is(&z, ":=")) {
        size_t from = z.pos;
        const fz_term *tm = &m->terms[T->t0 + t];
        char buf[2048];
        while (next_tok(&z) && !tok_is(&z, ";"))
          ;
        if (memcmp(u->params + tm->first_param, m->params + tm->first_param,
                   tm->nparams * sizeof(double)) != 0) {
          points_text(u->params + tm->first_param, tm->nparams / 2, buf, sizeof buf);
          add_edit(&E, from, z.start, buf);
        }
      }
    } else if (tok_is(&z, "RULE") && rule < m->nrules) {
      unsigned r = (unsigned)rule++;
      bool then = false, done = false;
      if (T->x[r] == T->x0[r])
        continue;
      while (!done && next_tok(&z)) {
        if (tok_is(&z, ";") || tok_is(&z, "END_RULEBLOCK") || tok_is(&z, "RULE"))
          break;
        if (tok_is(&z, "THEN"))
          then = true;
        else if (then && z.len == strlen(ovname) && strncmp(text + z.start, ovname, z.len) == 0 &&
                 next_tok(&z) && tok_is(&z, "IS") && next_tok(&z)) {
          char note[256];
          const char *was = m->terms[T->t0 + (unsigned)T->x0[r]].name;
          add_edit(&E, z.start, z.start + z.len, m->terms[T->t0 + (unsigned)T->x[r]].name);
          /* the term it was, after the rule's end */
          while (next_tok(&z) && !tok_is(&z, ";") && !tok_is(&z, "RULE") &&
                 !tok_is(&z, "END_RULEBLOCK"))
            ;
          snprintf(note, sizeof note, " (* tuned: was %s *)", was);
          add_edit(&E, tok_is(&z, ";") ? z.pos : z.start, tok_is(&z, ";") ? z.pos : z.start,
                   note);
          done = true;
        }
      }
      if (!done) {
        diag_error(path, m->rules[r].line, "tune: cannot find rule %lu's conclusion on '%s' in "
                   "the text", (unsigned long)m->rules[r].number, ovname);
        return NULL;
      }
    }
  }
  if (fb == (size_t)-1 || rule != m->nrules) {
    diag_error(path, 0, "tune: cannot find the FUNCTION_BLOCK and its %u rules in the text",
               m->nrules);
    return NULL;
  }
  qsort(E.v, E.n, sizeof *E.v, cmp_edit);
  size_t cap = len + 1;
  for (size_t k = 0; k < E.n; k++)
    cap += strlen(E.v[k].text);
  out = xmalloc(cap);
  for (size_t k = 0, at = 0; k <= E.n; k++) {
    size_t upto = k < E.n ? E.v[k].from : len;
    memcpy(out + out_len, text + at, upto - at);
    out_len += upto - at;
    if (k < E.n) {
      size_t n = strlen(E.v[k].text);
      memcpy(out + out_len, E.v[k].text, n);
      out_len += n;
      at = E.v[k].to;
      free(E.v[k].text);
    }
  }
  out[out_len] = '\0';
  free(E.v);
  return out;
}

/* Is the model read back from the text the tuned one?  The same rules,
 * consequents, premises and output terms. */
static bool same_model(const tuned_model *u, const fz_model *b) {
  const fz_model *a = &u->m;
  if (a->nrules != b->nrules || a->nparams != b->nparams || a->nterms != b->nterms ||
      a->nvars != b->nvars || a->ncode != b->ncode || a->nconcls != b->nconcls)
    return false;
  for (unsigned i = 0; i < a->nparams; i++)
    if (a->params[i] != b->params[i])
      return false;
  for (unsigned i = 0; i < a->nconcls; i++)
    if (a->concls[i].term != b->concls[i].term || a->concls[i].var != b->concls[i].var)
      return false;
  for (unsigned i = 0; i < a->ncode; i++)
    if (a->code[i].op != b->code[i].op || a->code[i].term != b->code[i].term)
      return false;
  for (unsigned i = 0; i < a->nrules; i++)
    if (a->rules[i].number != b->rules[i].number || a->rules[i].weight != b->rules[i].weight)
      return false;
  return true;
}

/* ---- the header ------------------------------------------------------- */

typedef struct {
  char *s;
  size_t n, cap;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) EVSIM_PRINTF(2, 3);
static void sb_printf(sbuf *b, const char *fmt, ...) {
  va_list ap;
  int n;
  va_start(ap, fmt);
  n = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  if (b->n + (size_t)n + 1 > b->cap) {
    b->cap = 2 * (b->n + (size_t)n + 1);
    b->s = xrealloc(b->s, b->cap);
  }
  va_start(ap, fmt);
  vsnprintf(b->s + b->n, b->cap - b->n, fmt, ap);
  va_end(ap);
  b->n += (size_t)n;
}

/* Text safe inside an FCL comment: no "*)" */
static void sb_safe(sbuf *b, const char *s) {
  for (; *s; s++)
    sb_printf(b, "%c", s[0] == '*' && s[1] == ')' ? '+' : s[0]);
}

/* A paragraph of the header: text (made safe) filled to 77 columns, its
 * first line after lead (three columns: "(* " or "   "), the others after
 * three spaces. */
static void sb_para(sbuf *b, const char *lead, const char *text) {
  const char *p = text;
  int col = 3;
  sb_printf(b, "%s", lead);
  while (*p) {
    size_t w = strcspn(p, " ");
    char word[512];
    snprintf(word, sizeof word, "%.*s", (int)(w < sizeof word ? w : sizeof word - 1), p);
    if (col > 3 && col + 1 + (int)w > 77)
      sb_printf(b, "\n   "), col = 3;
    else if (col > 3)
      sb_printf(b, " "), col++;
    sb_safe(b, word);
    col += (int)w;
    p += w;
    p += strspn(p, " ");
  }
  sb_printf(b, "\n");
}

static const char *base_name(const char *p) {
  const char *s = strrchr(p, '/');
  return s ? s + 1 : p;
}

static void trips_line(sbuf *b, const tuner *T, bool hold) {
  int col = 5, n = 0;
  sb_printf(b, "    ");
  for (int k = 0; k < T->ntrips; k++) {
    const char *nm = base_name(T->trips[k].path);
    if (T->trips[k].hold != hold)
      continue;
    if (col + (int)strlen(nm) > 76)
      sb_printf(b, "\n    "), col = 5;
    sb_printf(b, "%s", n++ ? " " : ""), sb_safe(b, nm);
    col += (int)strlen(nm) + 1;
  }
  sb_printf(b, "\n");
}

static char *header(const tuner *T, const tpath *P, int argc, char **argv, const char *out,
                    const char *start, figures (*f)[2]) {
  const fz_model *m = T->m;
  sbuf b = {0};
  int nchanged = 0, col;
  size_t ntr = 0, nho = 0;
  for (int k = 0; k < T->ntrips; k++)
    *(T->trips[k].hold ? &nho : &ntr) += 1;
  {
    char *t = xmalloc(strlen(out) + strlen(start) + strlen(m->name) + 200);
    sprintf(t, "%s: the rule base of %s (FUNCTION_BLOCK %s) tuned to logged braking by evsim "
            "tune (README: evsim tune).", base_name(out), start, m->name);
    sb_para(&b, "(* ", t);
    free(t);
  }
  sb_printf(&b, "   Made with:\n");
  sb_printf(&b, "     evsim tune");
  col = 15;
  for (int i = 1; i < argc; i++) {
    /* an option and its value on one line */
    int w = (int)strlen(argv[i]);
    if (argv[i][0] == '-' && i + 1 < argc && argv[i + 1][0] != '-')
      w += 1 + (int)strlen(argv[i + 1]);
    if (col + w > 74 && col > 7)
      sb_printf(&b, " \\\n       "), col = 7;
    sb_printf(&b, " "), sb_safe(&b, argv[i]);
    col += (int)strlen(argv[i]) + 1;
    if (w > (int)strlen(argv[i])) {
      sb_printf(&b, " "), sb_safe(&b, argv[++i]);
      col += (int)strlen(argv[i]) + 1;
    }
  }
  sb_printf(&b, "\n   (the vehicle file as it was then: the fit is to that vehicle model).\n\n");
  sb_printf(&b, "   Tuned on %zu trip%s, %zu braking samples counted:\n", ntr, ntr == 1 ? "" : "s",
            T->ntrain);
  trips_line(&b, T, false);
  sb_printf(&b, "   held out, to choose how far to go: %zu trip%s, %zu samples:\n", nho,
            nho == 1 ? "" : "s", T->nhold);
  trips_line(&b, T, true);
  {
    char t[1024];
    snprintf(t, sizeof t, "Objective: the squared error of the simulated current on the braking "
             "samples (tau_g < 0) %s; lambda %g; rules that fire on fewer than %zu training "
             "samples kept.  %d moves; the first %d kept (the best held-out error); then %s.",
             T->neg_only ? "whose measured current is negative (Table 3's I < 0)" :
                           "with a measured current (--objective braking)",
             T->lambda, T->min_samples, P->n, P->best, P->why);
    sb_para(&b, "   ", t);
    sb_printf(&b, "\n");
  }
  sb_printf(&b, "   From full simulations (sim_run), START -> this model:\n");
  for (int h = 0; h < 2; h++) {
    const figures *a = &f[0][h], *z = &f[1][h];
    const char *what = h ? "held out" : "training";
    sb_printf(&b, "     %-9s current MSE, braking samples    %8.2f -> %8.2f A^2\n", what,
              mse(a->sse_brake, a->n_brake), mse(z->sse_brake, z->n_brake));
    sb_printf(&b, "     %-9s   of them with measured I < 0   %8.2f -> %8.2f A^2\n", what,
              mse(a->sse_bneg, a->n_bneg), mse(z->sse_bneg, z->n_bneg));
    sb_printf(&b, "     %-9s Table 3 MSE, all with I < 0     %8.2f -> %8.2f A^2\n", what,
              mse(a->sse_neg, a->n_neg), mse(z->sse_neg, z->n_neg));
    sb_printf(&b, "     %-9s battery energy error, pooled    %+7.2f%% -> %+7.2f%%\n", what,
              a->e_meas != 0 ? 100 * (a->e_meas - a->e_sim) / fabs(a->e_meas) : NAN_D,
              z->e_meas != 0 ? 100 * (z->e_meas - z->e_sim) / fabs(z->e_meas) : NAN_D);
    sb_printf(&b, "     %-9s |energy error|, median of trips %7.2f%% -> %7.2f%%\n", what,
              median(a->errs, a->ntrips), median(z->errs, z->ntrips));
  }
  for (unsigned r = 0; r < m->nrules; r++)
    nchanged += T->x[r] != T->x0[r];
  sb_printf(&b, "\n   Rules changed: %d of %u (term before -> after, steps)", nchanged,
            m->nrules);
  col = 80;
  for (unsigned r = 0; r < m->nrules; r++) {
    char item[160];
    if (T->x[r] == T->x0[r])
      continue;
    snprintf(item, sizeof item, "%lu %s->%s %+d", (unsigned long)m->rules[r].number,
             m->terms[T->t0 + (unsigned)T->x0[r]].name, m->terms[T->t0 + (unsigned)T->x[r]].name,
             T->x[r] - T->x0[r]);
    if (col + (int)strlen(item) + 3 > 76)
      sb_printf(&b, "\n    "), col = 4;
    sb_printf(&b, "  "), sb_safe(&b, item);
    col += (int)strlen(item) + 2;
  }
  sb_printf(&b, "%s\n", nchanged ? "" : " (none)");
  if (T->terms) {
    int moved = 0;
    sb_printf(&b, "   Output term centres moved:");
    for (unsigned t = 0; t < T->nt; t++)
      if (T->c[t] != T->c0[t]) {
        sb_printf(&b, " ");
        sb_safe(&b, m->terms[T->t0 + t].name);
        sb_printf(&b, " %g -> %g;", T->c0[t], T->c[t]);
        moved++;
      }
    sb_printf(&b, "%s\n", moved ? "" : " none");
  }
  sb_printf(&b, "   Every other rule and term is START's, text and comments; a changed rule\n"
            "   says the term it was.  START's own header is not kept (see START).\n*)\n\n");
  return b.s;
}

/* ---- the command ------------------------------------------------------ */

static void tuner_free(tuner *T) {
  for (int k = 0; k < T->ntrips; k++) {
    if (T->trips[k].st.k.dt)
      sim_trip_free(&T->trips[k].st);
    if (T->trips[k].t.path)
      trip_free(&T->trips[k].t);
  }
  free(T->trips);
  free(T->x), free(T->x0), free(T->supp), free(T->nfire), free(T->p0), free(T->deg);
  free(T->fired);
  free(T->mvars), free(T->mterms), free(T->mparams), free(T->mrules), free(T->mcode);
  free(T->mconcl), free(T->minputs), free(T->ws);
  free(T->s), free(T->prule), free(T->pdeg), free(T->rfirst), free(T->rlist);
  fis_binding_free(&T->bind);
  sim_model_close(&T->sm);
}

static int int_opt(const char *opt, const char *v, int lo, int hi, int *out) {
  double d;
  if (!v || !parse_double(v, &d) || d != (int)d || d < lo || d > hi)
    return usage_error("tune", "%s takes a whole number from %d to %d", opt, lo, hi);
  *out = (int)d;
  return 0;
}

int cmd_tune(int argc, char **argv) {
  trip_setup ts;
  tuner T;
  tpath P = {0};
  const char **train = xcalloc((size_t)argc, sizeof *train);
  const char **hold = xcalloc((size_t)argc, sizeof *hold);
  const char *out = NULL, *name = NULL;
  int ntrain = 0, nhold = 0, status = 1, min_s = 20;
  bool in_val = false;
  char *text = NULL, *tuned = NULL, *head = NULL;
  size_t len;
  tuned_model u = {0};
  figures f[2][2];
  beta_source bt = {0};
  memset(&T, 0, sizeof T);
  memset(f, 0, sizeof f);
  T.lambda = 1, T.patience = 40, T.max_steps = 3000, T.neg_only = true;
  trip_setup_init(&ts);
  for (int i = 1; i < argc; i++) {
    const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    int r = trip_setup_arg(&ts, TS_ALL, argc, argv, &i);
    if (r != 0) {
      if (r < 0) {
        status = 2;
        goto done;
      }
      continue;
    }
    if (is_help(o)) {
      fputs(tune_help, stdout);
      trip_setup_help(stdout, TS_ALL);
      status = 0;
      goto done;
    } else if (strcmp(o, "-o") == 0 && v) {
      out = v, i++, in_val = false;
    } else if (strcmp(o, "--validate") == 0) {
      in_val = true;
    } else if (strcmp(o, "--terms") == 0) {
      T.terms = true;
    } else if (strcmp(o, "--objective") == 0 && v) {
      if (strcmp(v, "neg") == 0)
        T.neg_only = true;
      else if (strcmp(v, "braking") == 0)
        T.neg_only = false;
      else {
        status = usage_error("tune", "--objective takes neg or braking, not '%s'", v);
        goto done;
      }
      i++;
    } else if (strcmp(o, "--lambda") == 0 && v) {
      if (!parse_double(v, &T.lambda) || !(T.lambda >= 0 && T.lambda <= 1e6)) {
        status = usage_error("tune", "--lambda takes a number from 0 to 1e6");
        goto done;
      }
      i++;
    } else if (strcmp(o, "--min-samples") == 0 && v) {
      if ((status = int_opt(o, v, 1, 1000000, &min_s)) != 0)
        goto done;
      i++;
    } else if (strcmp(o, "--patience") == 0 && v) {
      if ((status = int_opt(o, v, 1, 1000000, &T.patience)) != 0)
        goto done;
      i++;
    } else if (strcmp(o, "--max-steps") == 0 && v) {
      if ((status = int_opt(o, v, 0, 10000000, &T.max_steps)) != 0)
        goto done;
      i++;
    } else if (strcmp(o, "--name") == 0 && v) {
      name = v, i++;
      for (const char *p = name; *p; p++)
        if (!(isalnum((unsigned char)*p) || *p == '_') || (p == name && isdigit((unsigned char)*p))) {
          status = usage_error("tune", "--name takes an FCL identifier, not '%s'", name);
          goto done;
        }
    } else if (o[0] == '-' && o[1]) {
      status = unknown_option_text("tune", tune_help, TS_ALL, o);
      goto done;
    } else if (in_val) {
      hold[nhold++] = o;
    } else {
      train[ntrain++] = o;
    }
  }
  status = 2;
  T.min_samples = (size_t)min_s;
  if (!out || !ts.fis || ntrain == 0) {
    usage_error("tune", "needs --fis START.fcl, trips and -o TUNED.fcl");
    goto done;
  }
  if (ts.regen_set && ts.regen != EV_REGEN_FUZZY) {
    usage_error("tune", "tune tunes a FIS: --regen is fuzzy");
    goto done;
  }
  if (!trip_setup_done(&ts, true))
    goto done;
  if (nhold == 0) {
    /* every third trip held out (of two, the second) */
    int keep = 0;
    for (int k = 0; k < ntrain; k++)
      if (k % 3 == 2 || (ntrain == 2 && k == 1))
        hold[nhold++] = train[k];
      else
        train[keep++] = train[k];
    ntrain = keep;
    if (nhold == 0) {
      usage_error("tune", "tune needs held-out trips: --validate TRIPS..., or two trips or more");
      goto done;
    }
    diag_note(NULL, 0, "held out (no --validate): every third trip, %d of %d", nhold,
              ntrain + nhold);
  }
  status = 1;
  if (!(text = read_file(ts.fis, &len)))
    goto done;
  if (!sim_model_open(&T.sm, &ts))
    goto done;
  {
    /* START as the run-time source loaded it (its warnings printed once) */
    const fis_binding *b;
    if (!(T.m = beta_model(&T.sm.beta, &b)) || !fis_bind(T.m, ts.fis, &T.bind) ||
        !tuner_model(&T, ts.fis))
      goto done;
  }
  ev_ext_neutral(&T.sm.veh.v, &T.ext);
  if (!tuner_data(&T, &ts, train, ntrain, hold, nhold, f[0]) || !tuner_index(&T))
    goto done;
  if (T.ntrain == 0 || T.nhold == 0) {
    diag_error(NULL, 0, "tune: %zu training and %zu held-out braking samples with a measured "
               "current: both are needed", T.ntrain, T.nhold);
    goto done;
  }
  search(&T, &P);
  replay(&T, &P);
  /* START and the result, simulated in full */
  tuned_make(&T, &u);
  if (!beta_open_model(&bt, &u.m, out))
    goto done;
  for (int h = 0; h < 2; h++)
    simulate(&T, &ts, &bt, h, &f[1][h]);
  head = header(&T, &P, argc, argv, out, ts.fis, f);
  if (!(tuned = tuned_text(&T, &u, text, len, head, name, ts.fis)))
    goto done;
  {
    /* read back: the text must load without an error and be the model */
    char tmp[] = "/tmp/evsim-tune-XXXXXX";
    int fd = mkstemp(tmp);
    FILE *fp = fd >= 0 ? fdopen(fd, "w") : NULL;
    const fz_model *back;
    bool same;
    if (!fp || fputs(tuned, fp) < 0 || fclose(fp) != 0) {
      diag_error(NULL, 0, "tune: cannot write a temporary file to check the result");
      if (fd >= 0)
        unlink(tmp);
      goto done;
    }
    fclc_options quiet = {FCLC_SHOW_NOTHING, 0};
    fclc_configure(&quiet);    /* START's warnings were shown; the copy's would repeat them */
    back = fis_load(tmp, NULL);
    same = back && fclc_errors() == 0 && same_model(&u, back);
    if (back)
      fis_unload();
    fclc_configure(NULL);
    unlink(tmp);
    if (!same) {
      diag_error(NULL, 0, "tune: internal: the text written does not read back as the tuned "
                 "model");
      goto done;
    }
  }
  {
    outfile of;
    if (!out_open(&of, out))
      goto done;
    fputs(tuned, of.fp);
    if (out_close(&of) != 0)
      goto done;
  }
  printf("tuned %s -> %s: %d of %d moves kept (%s)\n", ts.fis, out, P.best, P.n, P.why);
  for (int h = 0; h < 2; h++)
    printf("  %-8s current MSE on the objective's samples %.2f -> %.2f A^2 (fast evaluation "
           "%.2f -> %.2f); Table 3 %.2f -> %.2f A^2\n", h ? "held out" : "training",
           fig_obj(&f[0][h], T.neg_only), fig_obj(&f[1][h], T.neg_only),
           h ? P.start_hold : P.start_train, mse(h ? T.sse_hold : T.sse_train,
                                                 h ? T.nhold : T.ntrain),
           mse(f[0][h].sse_neg, f[0][h].n_neg), mse(f[1][h].sse_neg, f[1][h].n_neg));
  status = 0;
done:
  if (bt.fn)
    beta_close(&bt);
  free(u.concls), free(u.params);
  free(P.v);
  tuner_free(&T);
  free(text), free(tuned), free(head);
  free(train), free(hold);
  if (fflush(stdout) != 0 || ferror(stdout)) {
    diag_error(NULL, 0, "error writing standard output");
    status = status ? status : 1;
  }
  return status;
}
