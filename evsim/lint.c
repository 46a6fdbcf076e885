/* lint.c: `evsim lint`, data-quality checks of trip logs, and the checks
 * themselves as functions the reader and the other commands can call.
 *
 * Each check asks whether a channel can be a measurement of what it
 * claims, from physics the log must obey, and reports where it cannot:
 *   aux-over-battery   at standstill the battery feeds the accessories
 *                      and nothing else, so the accessory channel cannot
 *                      exceed the battery power there; nor can it take
 *                      most of a moving car's energy;
 *   elevation-jump     a car that stands still does not climb: elevation
 *                      that moves more than a GPS error while the car
 *                      travels a few metres is a jump or a drift of the
 *                      GPS (TripB02: 27.5 m in 0.1 s);
 *   logger-fill        a measured current is noisy; 30 s and more of an
 *                      exact straight line is a dropout the logger filled;
 *   soc-vs-current     the logged SOC must follow the coulomb count of the
 *                      logged current with one capacity;
 *   speed-vs-distance  where the log has a distance, the speed must
 *                      integrate to it;
 *   aux-pulses         an accessory channel that adds power the battery
 *                      never delivered (the i3's `Heating Power CAN [kW]`
 *                      pulses to 5.52 kW for about 1 s while the battery,
 *                      `Heating Power LIN [W]` and the heater's V x I show
 *                      nothing);
 *   charging           a car that stands still cannot regenerate, and its
 *                      pack feeds the accessories: a pack that takes charge
 *                      there is on a charger, which no simulation of the
 *                      drive holds (the TUM dataset's trips with a fast
 *                      charge on the way, TripB04 and TripB09 in its
 *                      Overview.xlsx);
 *   missing-column     a column the log's format names for a channel the
 *                      simulation reads is not in the log (an i3 log
 *                      without `AirCon Power [kW]` simulates a summer trip
 *                      with no A/C).
 * The thresholds were set on the 43 TUM i3 trips (README, `evsim lint`):
 * where a real log lies and where a fault lies, with room between.
 *
 * Extra columns (the other heating channels, a logged distance) are the
 * reader's named extra columns (trip_options.extra); the fills and the
 * accessory channel's choice are the reader's, made with lint_fills and
 * lint_aux_choose, so that every command sees the log as lint judges it.
 */
#include "lint.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

const char *const lint_check_name[LINT_CHECK_COUNT] = {
#define X(e, name) name,
    LINT_CHECKS(X)
#undef X
};

const lint_options lint_defaults = {
    .base_w = 0,
    .capacity_ah = NAN_D,
    .charge_eff = 0.97,
    .aux_margin_w = 800,
    .elev_jump_m = 8,
    .soc_tol_pp = 0.5,
    .dist_m = NULL,
};

void lint_options_of(lint_options *o, const vehicle *veh) {
  *o = lint_defaults;
  if (veh) {
    o->base_w = veh->accessory_base_w;
    o->capacity_ah = veh->v.capacity_ah;
    o->charge_eff = veh->v.charge_efficiency;
  }
}

static void add(lint_report *r, lint_check c, size_t i0, size_t i1, const char *fmt, ...)
    EVSIM_PRINTF(5, 6);
static void add(lint_report *r, lint_check c, size_t i0, size_t i1, const char *fmt, ...) {
  va_list ap;
  if (r->n == r->cap) {
    r->cap = r->cap ? 2 * r->cap : 16;
    r->f = xrealloc(r->f, r->cap * sizeof *r->f);
  }
  lint_finding *f = &r->f[r->n++];
  f->check = c;
  f->i0 = i0;
  f->i1 = i1;
  va_start(ap, fmt);
  vsnprintf(f->msg, sizeof f->msg, fmt, ap);
  va_end(ap);
  f->resolved = false;
  r->per_check[c]++;
  r->nflag++;
}

/* The last finding added is one the reader has dealt with. */
static void resolve_last(lint_report *r) {
  lint_finding *f = &r->f[r->n - 1];
  f->resolved = true;
  r->per_check[f->check]--;
  r->resolved[f->check]++;
  r->nflag--;
}

void lint_report_free(lint_report *r) {
  free(r->f);
  memset(r, 0, sizeof *r);
}

static int cmp_dbl(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Standstill: below this speed the car covers under 14 cm per second. */
static const double STILL_KMH = 0.5;

/* The next stop at or after sample *i: samples *i .. *j - 1 below
 * STILL_KMH; false when there is none. */
static bool next_stop(const double *v, size_t n, size_t *i, size_t *j) {
  while (*i < n && !(v[*i] < STILL_KMH))
    (*i)++;
  if (*i >= n)
    return false;
  for (*j = *i; *j < n && v[*j] < STILL_KMH; (*j)++)
    ;
  return true;
}

/* ---- logger fills ---------------------------------------------------- */

/* A straight line within the TUM logs' 0.01 A rounding (as trip.c); the
 * noise reference needs FILL_REF_MIN samples outside the candidates, and
 * a log is noisy when their median second difference is twice the
 * rounding (the 41 fill-free i3 trips: 0.04..0.9 A). */
static const double FILL_TOL = 0.0105;
enum { FILL_REF_MIN = 100 };

static bool d2_ok(const double *c, size_t i) {
  return isfinite(c[i - 1]) && isfinite(c[i]) && isfinite(c[i + 1]);
}
static double d2_abs(const double *c, size_t i) {
  return fabs(c[i + 1] - 2 * c[i] + c[i - 1]);
}

lint_span *lint_fills(const double *time, const double *c, size_t n, size_t *nspan) {
  lint_span *sp = NULL;
  size_t ns = 0, cap = 0, nref = 0;
  *nspan = 0;
  if (!c || !time || n < 3)
    return NULL;
  /* 1: candidate stretches, samples i - 1 .. i + 1 on one line for every
   * interior i of the run */
  unsigned char *in = xcalloc(n, 1);
  size_t start = 0;
  bool run = false;
  for (size_t i = 1; i <= n; i++) {
    bool lin = i + 1 < n && d2_ok(c, i) && d2_abs(c, i) <= FILL_TOL * (1 + 1e-9 * fabs(c[i]));
    if (lin && !run) {
      start = i - 1;
      run = true;
    } else if (!lin && run) {
      size_t end = i < n ? i : n - 1;
      if (time[end] - time[start] >= LINT_FILL_MIN_S) {
        if (ns == cap) {
          cap = cap ? 2 * cap : 4;
          sp = xrealloc(sp, cap * sizeof *sp);
        }
        sp[ns].i0 = start;
        sp[ns].i1 = end;
        ns++;
        memset(in + start, 1, end - start + 1);
      }
      run = false;
    }
  }
  if (ns == 0) {
    free(in);
    return NULL;
  }
  /* 2: the noise of the rest of the log, however little of it is left */
  double *d = xmalloc(n * sizeof *d);
  for (size_t i = 1; i + 1 < n; i++)
    if (!in[i - 1] && !in[i] && !in[i + 1] && d2_ok(c, i))
      d[nref++] = d2_abs(c, i);
  bool noisy = false;
  if (nref >= FILL_REF_MIN) {
    qsort(d, nref, sizeof *d, cmp_dbl);
    noisy = d[nref / 2] >= 2 * FILL_TOL;
  }
  free(d);
  free(in);
  if (!noisy) {
    free(sp);
    return NULL;
  }
  *nspan = ns;
  return sp;
}

bool lint_fill(const trip *t, const lint_options *o, lint_report *r) {
  const double *time = t->ch[CH_TIME];
  const lint_span *sp = t->fill;
  (void)o;
  if (!t->ch[CH_CURRENT])
    return false;
  for (size_t k = 0; k < t->nfill; k++)
    add(r, LINT_FILL, sp[k].i0, sp[k].i1,
        "the current is an exact straight line from %.1f s to %.1f s (%.0f s) in a log "
        "whose current is noisy elsewhere: a logger fill, not a measurement",
        time[sp[k].i0], time[sp[k].i1], time[sp[k].i1] - time[sp[k].i0]);
  return true;
}

/* ---- accessory power against the battery ------------------------------ */

/* The median logged current over samples i .. j - 1 (NaN: none finite). */
static double still_median_current(const double *c, size_t i, size_t j) {
  double *x = xmalloc((j - i) * sizeof *x), med = NAN_D;
  size_t m = 0;
  for (size_t k = i; k < j; k++)
    if (isfinite(c[k]))
      x[m++] = c[k];
  if (m) {
    qsort(x, m, sizeof *x, cmp_dbl);
    med = x[m / 2];
  }
  free(x);
  return med;
}

/* A stop shorter than this says little (the current settles in ~1 s);
 * over a longer one the median excess is robust to the odd sample. */
static const double AUX_STILL_MIN_S = 10;
/* TripA06: 93 % of 5.0 kWh at 30 degC; the winter trips' heating is at
 * most 35 % of the battery energy (SOURCE.txt). */
static const double AUX_SHARE_MAX = 0.6;

bool lint_aux_battery(const trip *t, const lint_options *o, lint_report *r) {
  const double *aux = t->ch[CH_AUX], *mi = t->ch[CH_CURRENT], *mv = t->ch[CH_VOLTAGE];
  const double *time = t->ch[CH_TIME], *v = t->ch[CH_SPEED];
  size_t n = t->n;
  if (!aux || !mi || !mv)
    return false;
  double *ex = xmalloc(n * sizeof *ex);
  double e_aux = 0, e_bat = 0, dist = 0;
  for (size_t i = 0; i + 1 < n; i++) {
    double dt = time[i + 1] - time[i];
    dist += 0.5 * (v[i] + v[i + 1]) / 3.6 * dt;
    if (!isfinite(mi[i]) || !isfinite(mv[i]))
      continue;
    e_aux += (aux[i] + o->base_w) * dt;
    e_bat += mi[i] * mv[i] * dt;
  }
  if (e_bat > 0 && e_aux > AUX_SHARE_MAX * e_bat && dist > 1000)
    add(r, LINT_AUX_BATTERY, 0, n - 1,
        "the accessory power (aux_w + %.0f W base) is %.0f %% of the battery energy (%.2f of "
        "%.2f kWh) over %.1f km: a moving car cannot spare that",
        o->base_w, 100 * e_aux / e_bat, e_aux / 3.6e6, e_bat / 3.6e6, dist / 1000);
  for (size_t i = 0, j; next_stop(v, n, &i, &j); i = j) {
    size_t m = 0;
    for (size_t k = i; k < j; k++)
      if (isfinite(mi[k]) && isfinite(mv[k]))
        ex[m++] = aux[k] + o->base_w - mi[k] * mv[k];
    /* (a stop on a charger has no measured current here: the reader left it
     * out, t->charge) */
    if (time[j - 1] - time[i] >= AUX_STILL_MIN_S && m > 0) {
      qsort(ex, m, sizeof *ex, cmp_dbl);
      double med = ex[m / 2];
      if (med > o->aux_margin_w)
        add(r, LINT_AUX_BATTERY, i, j - 1,
            "standing still from %.1f s to %.1f s, the accessory power (aux_w + %.0f W base) "
            "exceeds the battery power by %.0f W (median): power the battery never delivered",
            time[i], time[j - 1], o->base_w, med);
    }
  }
  free(ex);
  return true;
}

/* ---- charging at standstill ------------------------------------------ */

/* The pack of a car that stands feeds its accessories (the i3's ~570 W is
 * +1.6 A at 360 V; the shared trips' stops draw at least 0.6 A); a median
 * of 2 A or more INTO the pack over a stop of AUX_STILL_MIN_S or more is
 * a charger, with room for a current sensor's offset. */
lint_charge *lint_charges(const double *time, const double *v, const double *c,
                          const double *mv, size_t n, size_t *nspan) {
  lint_charge *sp = NULL;
  size_t ns = 0, cap = 0;
  *nspan = 0;
  if (!c || !time || !v)
    return NULL;
  for (size_t i = 0, j; next_stop(v, n, &i, &j); i = j) {
    double med;
    if (!(time[j - 1] - time[i] >= AUX_STILL_MIN_S &&
          (med = still_median_current(c, i, j)) < -LINT_CHARGE_A))
      continue;
    if (ns == cap) {
      cap = cap ? 2 * cap : 4;
      sp = xrealloc(sp, cap * sizeof *sp);
    }
    lint_charge *g = &sp[ns++];
    g->i0 = i, g->i1 = j - 1, g->median_a = -med, g->ah = 0, g->kwh = 0, g->soc_pp = NAN_D;
    for (size_t k = i; k + 1 < j; k++) {
      double dt = time[k + 1] - time[k];
      if (!isfinite(c[k]))
        continue;
      g->ah -= c[k] * dt / 3600;
      if (mv && isfinite(mv[k]))
        g->kwh -= c[k] * mv[k] * dt / 3.6e6;
    }
  }
  *nspan = ns;
  return sp;
}

bool lint_charging(const trip *t, const lint_options *o, lint_report *r) {
  const double *time = t->ch[CH_TIME];
  (void)o;
  if (!t->ch[CH_CURRENT])
    return false;
  for (size_t k = 0; k < t->ncharge; k++) {
    const lint_charge *g = &t->charge[k];
    char e[48] = "", s[80] = "";
    if (t->ch[CH_VOLTAGE])
      snprintf(e, sizeof e, ", %.2f kWh", g->kwh);
    if (isfinite(g->soc_pp))
      snprintf(s, sizeof s, ", and lowers the logged SOC after it by the %.1f pp it gained",
               g->soc_pp);
    add(r, LINT_CHARGE, g->i0, g->i1,
        "standing still from %.1f s to %.1f s (%.0f s), the battery takes %.1f A (median; "
        "%.2f Ah%s): a charger, which the simulation of a drive does not hold; the reader "
        "leaves its measurements out%s",
        time[g->i0], time[g->i1], time[g->i1] - time[g->i0], g->median_a, g->ah, e, s);
  }
  return true;
}

/* ---- the format's columns ------------------------------------------- */

bool lint_missing(const trip *t, const lint_options *o, lint_report *r) {
  static const int sim_reads[] = {CH_AUX, CH_AMBIENT, CH_BATTERY_C, CH_SOC};
  (void)o;
  for (size_t k = 0; k < sizeof sim_reads / sizeof sim_reads[0]; k++) {
    int c = sim_reads[k];
    if (t->fmt_missing[c])
      add(r, LINT_MISSING, 0, 0, "the log has no %s, which its format reads into %s: %s",
          t->fmt_missing[c], channel_name[c],
          t->ch[c] ? "the channel is the sum of the others, short of what the car did"
                   : "the channel is absent, and the simulation goes without it");
  }
  return true;
}

/* ---- elevation ------------------------------------------------------- */

/* Steeper than the grade clamp of signal.c is not a road. */
static const double ELEV_MAX_GRADE = 0.30;

bool lint_elevation(const trip *t, const lint_options *o, lint_report *r) {
  const double *h = t->ch[CH_ELEV], *v = t->ch[CH_SPEED], *time = t->ch[CH_TIME];
  size_t n = t->n;
  if (!h)
    return false;
  for (size_t i = 0, j; next_stop(v, n, &i, &j); i = j) {
    /* the stop and the samples either side: a jump on arrival counts */
    size_t a = i > 0 ? i - 1 : 0, b = j < n ? j : n - 1;
    double lo = h[a], hi = h[a], ds = 0;
    size_t ilo = a, ihi = a;
    for (size_t k = a; k <= b; k++) {
      if (h[k] < lo)
        lo = h[k], ilo = k;
      if (h[k] > hi)
        hi = h[k], ihi = k;
      if (k < b)
        ds += 0.5 * (v[k] + v[k + 1]) / 3.6 * (time[k + 1] - time[k]);
    }
    double lim = fmax(o->elev_jump_m, ELEV_MAX_GRADE * ds);
    if (hi - lo > lim) {
      size_t k0 = ilo < ihi ? ilo : ihi, k1 = ilo < ihi ? ihi : ilo;
      add(r, LINT_ELEV_JUMP, k0, k1,
          "the elevation moves %.1f m (%.1f -> %.1f m) in %.1f s while the car stands "
          "(%.1f m travelled): a GPS jump or drift, and any grade derived from it is wrong",
          hi - lo, h[k0], h[k1], time[k1] - time[k0], ds);
    }
  }
  return true;
}

/* ---- SOC against the coulomb count ----------------------------------- */

/* The fit needs the charge to move by this much (1 % of a 60 Ah pack). */
static const double SOC_MIN_AH = 0.6;
/* and the capacity is compared with the vehicle's over this SOC change */
static const double SOC_CAP_MIN_PP = 5, SOC_CAP_TOL = 0.10;

bool lint_soc(const trip *t, const lint_options *o, lint_report *r) {
  const double *c = t->ch[CH_CURRENT], *s = t->ch[CH_SOC], *time = t->ch[CH_TIME];
  size_t n = t->n;
  if (!c || !s)
    return false;
  /* q: charge drawn up to each sample (Ah, charge counted with eta_b) */
  double *q = xmalloc(n * sizeof *q), acc = 0;
  double sq = 0, ss = 0, sqq = 0, sqs = 0, qlo = INF_D, qhi = -INF_D, s_first = NAN_D,
         s_last = NAN_D;
  size_t m = 0;
  for (size_t i = 0; i < n; i++) {
    q[i] = acc;
    if (i + 1 < n && isfinite(c[i])) {
      double d = c[i] * (time[i + 1] - time[i]) / 3600;
      acc += c[i] > 0 ? d : o->charge_eff * d;
    }
    if (!isfinite(s[i]))
      continue;
    m++;
    sq += q[i], ss += s[i], sqq += q[i] * q[i], sqs += q[i] * s[i];
    qlo = fmin(qlo, q[i]), qhi = fmax(qhi, q[i]);
    if (isnan(s_first))
      s_first = s[i];
    s_last = s[i];
  }
  if (m < 10 || qhi - qlo < SOC_MIN_AH) {
    free(q);
    return false;
  }
  /* s = a + b q by least squares; b = -100 / capacity */
  double mq = sq / (double)m, ms = ss / (double)m;
  double b = (sqs - (double)m * mq * ms) / (sqq - (double)m * mq * mq), a = ms - b * mq;
  double cap = -100 / b, worst = 0;
  size_t iw = 0;
  for (size_t i = 0; i < n; i++)
    if (isfinite(s[i]) && fabs(s[i] - (a + b * q[i])) > worst)
      worst = fabs(s[i] - (a + b * q[i])), iw = i;
  if (!(cap > 0))
    add(r, LINT_SOC, 0, n - 1,
        "the logged SOC moves %+.1f pp while the current draws %.2f Ah: they move the wrong "
        "way for any capacity", s_last - s_first, acc);
  else if (worst > o->soc_tol_pp)
    add(r, LINT_SOC, iw, iw,
        "the logged SOC departs by %.2f pp at %.1f s from the coulomb count of the current "
        "(best capacity %.1f Ah): the current does not integrate to the SOC",
        worst, time[iw], cap);
  else if (isfinite(o->capacity_ah) && fabs(s_first - s_last) >= SOC_CAP_MIN_PP &&
           fabs(cap / o->capacity_ah - 1) > SOC_CAP_TOL)
    add(r, LINT_SOC, 0, n - 1,
        "the current integrates to the SOC change with a capacity of %.1f Ah, the vehicle's "
        "is %.1f Ah (%+.0f %%)", cap, o->capacity_ah, 100 * (cap / o->capacity_ah - 1));
  free(q);
  return true;
}

/* ---- speed against distance ------------------------------------------ */

static const double DIST_TOL = 0.02, DIST_TOL_M = 20;

bool lint_distance(const trip *t, const lint_options *o, lint_report *r) {
  const double *d = o->dist_m, *v = t->ch[CH_SPEED], *time = t->ch[CH_TIME];
  size_t n = t->n, i0 = n, first = n;
  if (!d)
    return false;
  double s = 0, d0 = NAN_D, last_s = 0, last_d = 0;
  for (size_t i = 0; i < n; i++) {
    if (i > 0)
      s += 0.5 * (v[i - 1] + v[i]) / 3.6 * (time[i] - time[i - 1]);
    if (!isfinite(d[i]))
      continue;
    if (isnan(d0))
      d0 = d[i], i0 = i, s = 0;
    double dd = d[i] - d0;
    if (first == n && fabs(s - dd) > fmax(2.5 * DIST_TOL_M, 1.5 * DIST_TOL * fabs(dd)))
      first = i;
    last_s = s, last_d = dd;
  }
  if (i0 == n)
    return false;
  if (fabs(last_s - last_d) > fmax(DIST_TOL_M, DIST_TOL * fabs(last_d)))
    add(r, LINT_DISTANCE, first < n ? first : i0, n - 1,
        "the speed integrates to %.3f km, the logged distance is %.3f km (%+.1f %%)%s", last_s / 1000,
        last_d / 1000, last_d != 0 ? 100 * (last_s / last_d - 1) : 0.0,
        first < n ? "; they part first at the sample named" : "");
  return true;
}

bool lint_aux_pulses(const trip *t, const lint_options *o, lint_report *r) {
  const lint_aux_choice *ch = t->aux_choice;
  (void)o;
  if (!ch)
    return false;
  if (ch->nunconf[0]) {
    bool other = ch->chosen != 0 && ch->nunconf[ch->chosen] == 0;
    add(r, LINT_AUX_PULSE, ch->first_unconf[0], ch->first_unconf[0],
        "'%s' has %zu pulses (%zu samples, %.3f kWh) that the battery power does not show, "
        "the first at %.1f s: power the battery never delivered%s%s%s", ch->name[0],
        ch->nunconf[0], ch->unconf_samples[0], ch->unconf_j[0] / 3.6e6,
        t->ch[CH_TIME][ch->first_unconf[0]], other ? "; '" : ch->repaired ? "; replaced" : "",
        other ? ch->name[ch->chosen] : "", other ? "' is used" : "");
    if (other || ch->repaired)
      resolve_last(r);
  }
  return true;
}

size_t lint_print(const trip *t, const lint_report *r, bool strict, unsigned skip) {
  size_t shown[LINT_CHECK_COUNT] = {0};
  for (size_t k = 0; k < r->n; k++) {
    const lint_finding *f = &r->f[k];
    if ((skip >> f->check & 1) || shown[f->check]++ >= LINT_PRINT_MAX)
      continue;
    long line = t->line[f->i0];
    if (f->resolved)
      diag_note(t->path, line, "%s [%s]", f->msg, lint_check_name[f->check]);
    else if (strict)
      diag_error(t->path, line, "%s [%s]", f->msg, lint_check_name[f->check]);
    else
      diag_warning(t->path, line, "%s [%s]", f->msg, lint_check_name[f->check]);
  }
  for (int c = 0; c < LINT_CHECK_COUNT; c++)
    if (shown[c] > LINT_PRINT_MAX)
      diag_note(t->path, 0, "%zu more [%s] findings not shown", shown[c] - LINT_PRINT_MAX,
                lint_check_name[c]);
  return r->nflag;
}

size_t lint_trip(const trip *t, const lint_options *o, lint_report *r) {
  size_t n0 = r->n;
  lint_aux_pulses(t, o, r);
  lint_fill(t, o, r);
  lint_aux_battery(t, o, r);
  lint_charging(t, o, r);
  lint_missing(t, o, r);
  lint_elevation(t, o, r);
  lint_soc(t, o, r);
  lint_distance(t, o, r);
  return r->n - n0;
}

/* ---- the accessory channel ------------------------------------------- */

/* Solves the m x m system A x = b (m <= 3) by Gaussian elimination with
 * partial pivoting; false when it is singular. */
static bool solve3(int m, double A[3][3], double b[3], double x[3]) {
  for (int k = 0; k < m; k++) {
    int p = k;
    for (int i = k + 1; i < m; i++)
      if (fabs(A[i][k]) > fabs(A[p][k]))
        p = i;
    if (!(fabs(A[p][k]) > 1e-12 * (1 + fabs(A[0][0]))))
      return false;
    for (int j = 0; j < m; j++) {
      double tmp = A[k][j];
      A[k][j] = A[p][j], A[p][j] = tmp;
    }
    double tb = b[k];
    b[k] = b[p], b[p] = tb;
    for (int i = k + 1; i < m; i++) {
      double f = A[i][k] / A[k][k];
      for (int j = k; j < m; j++)
        A[i][j] -= f * A[k][j];
      b[i] -= f * b[k];
    }
  }
  for (int k = m - 1; k >= 0; k--) {
    double s = b[k];
    for (int j = k + 1; j < m; j++)
      s -= A[k][j] * x[j];
    x[k] = s / A[k][k];
  }
  return true;
}

/* The battery's answer to a pulse over samples i..j-1 (see lint.h): the
 * indicator's coefficient, NaN when the window cannot tell. */
static double battery_answer(const double *time, const double *p, const double *drive, size_t n,
                             size_t i, size_t j) {
  size_t a = i, b = j;
  while (a > 0 && time[i] - time[a - 1] <= LINT_PULSE_CTX_S)
    a--;
  while (b < n && time[b] - time[j - 1] <= LINT_PULSE_CTX_S)
    b++;
  for (int use_drive = drive != NULL; use_drive >= 0; use_drive--) {
    /* drive centred on its window mean, for conditioning */
    double mean = 0;
    size_t cnt = 0, nin = 0, nout = 0;
    for (size_t k = a; k < b; k++)
      if (isfinite(p[k]) && (!use_drive || isfinite(drive[k])))
        mean += use_drive ? drive[k] : 0, cnt++;
    mean = cnt ? mean / (double)cnt : 0;
    double A[3][3] = {{0}}, y[3] = {0}, x[3];
    int m = use_drive ? 3 : 2;
    for (size_t k = a; k < b; k++) {
      if (!isfinite(p[k]) || (use_drive && !isfinite(drive[k])))
        continue;
      double row[3] = {1, k >= i && k < j ? 1 : 0, use_drive ? drive[k] - mean : 0};
      nin += k >= i && k < j, nout += !(k >= i && k < j);
      for (int u = 0; u < m; u++) {
        for (int w = 0; w < m; w++)
          A[u][w] += row[u] * row[w];
        y[u] += row[u] * p[k];
      }
    }
    if (nin == 0 || nout < 3)
      return NAN_D;
    if (solve3(m, A, y, x))
      return x[1];
  }
  return NAN_D;
}

typedef struct {
  size_t i, j;           /* samples i .. j - 1; w[i - 1] and w[j] the levels around */
  double mean_excess;    /* W */
  double excess_j;
  bool confirmed;
} pulse;

static size_t find_pulses(const double *time, const double *w, size_t n, pulse **out) {
  size_t np = 0, cap = 0;
  *out = NULL;
  for (size_t i = 1; i < n;) {
    if (!(isfinite(w[i]) && isfinite(w[i - 1]) && w[i] - w[i - 1] > LINT_PULSE_W)) {
      i++;
      continue;
    }
    double pre = w[i - 1];
    size_t j = i + 1;
    while (j < n && time[j] - time[i] <= LINT_PULSE_MAX_S && !(w[j] < pre + LINT_PULSE_W / 2))
      j++;
    if (!(j < n && time[j] - time[i] <= LINT_PULSE_MAX_S)) {
      i++;
      continue;
    }
    /* excess over the line joining the levels before and after */
    double e = 0, t0 = time[i - 1], span = time[j] - t0;
    for (size_t k = i; k < j; k++) {
      double f = (time[k] - t0) / span, base = pre + f * (w[j] - pre);
      e += (w[k] - base) * (time[k + 1] - time[k]);
    }
    if (np == cap) {
      cap = cap ? 2 * cap : 16;
      *out = xrealloc(*out, cap * sizeof **out);
    }
    (*out)[np].i = i;
    (*out)[np].j = j;
    (*out)[np].excess_j = e;
    (*out)[np].mean_excess = e / (time[j] - time[i]);
    (*out)[np].confirmed = true;
    np++;
    i = j;
  }
  return np;
}

int lint_aux_choose(const lint_aux_cand *c, int nc, const double *time, const double *p_bat,
                    const double *drive, size_t n, double *out, lint_aux_choice *ch) {
  pulse *ps[LINT_AUX_MAX] = {0};
  size_t np[LINT_AUX_MAX] = {0};
  memset(ch, 0, sizeof *ch);
  ch->chosen = -1;
  if (nc < 1 || nc > LINT_AUX_MAX)
    return -1;
  ch->nc = nc;
  for (int k = 0; k < nc; k++)
    snprintf(ch->name[k], sizeof ch->name[k], "%s", c[k].name);
  for (int k = 0; k < nc; k++) {
    np[k] = find_pulses(time, c[k].w, n, &ps[k]);
    ch->npulse[k] = np[k];
    for (size_t u = 0; u < np[k]; u++) {
      pulse *p = &ps[k][u];
      double ans = p_bat ? battery_answer(time, p_bat, drive, n, p->i, p->j) : NAN_D;
      /* a window that cannot tell does not convict the channel */
      p->confirmed = !(ans < 0.5 * p->mean_excess);
      if (!p->confirmed) {
        if (ch->nunconf[k] == 0)
          ch->first_unconf[k] = p->i;
        ch->nunconf[k]++;
        ch->unconf_samples[k] += p->j - p->i;
        ch->unconf_j[k] += p->excess_j;
      }
    }
  }
  int best = 0;
  for (int k = 1; k < nc; k++)
    if (ch->unconf_j[k] < ch->unconf_j[best])
      best = k;
  ch->chosen = best;
  if (out) {
    memcpy(out, c[best].w, n * sizeof *out);
    for (size_t u = 0; u < np[best]; u++) {
      const pulse *p = &ps[best][u];
      if (p->confirmed)
        continue;
      double pre = out[p->i - 1], post = out[p->j], t0 = time[p->i - 1], span = time[p->j] - t0;
      for (size_t k = p->i; k < p->j; k++)
        out[k] = pre + (time[k] - t0) / span * (post - pre);
      ch->repaired = true;
    }
  }
  /* one line: which, and why */
  {
    char *s = ch->why;
    size_t cap = sizeof ch->why, len = 0;
#define PUT(...) do { int w_ = snprintf(s + len, cap - len, __VA_ARGS__); \
                      if (w_ > 0) len = len + (size_t)w_ < cap ? len + (size_t)w_ : cap - 1; } while (0)
    if (ch->nunconf[best] == 0 && best == 0)
      PUT("'%s': no pulse the battery does not show", c[0].name);
    else if (ch->nunconf[best] == 0)
      PUT("'%s' (the battery confirms it)", c[best].name);
    else
      PUT("'%s'%s", c[best].name, out ? ", its pulses that the battery does not show replaced by "
          "the line joining the levels around them" : "");
    for (int k = 0; k < nc; k++)
      if (ch->nunconf[k])
        PUT("; '%s' has %zu pulses (%zu samples, %.3f kWh) the battery does not show", c[k].name,
            ch->nunconf[k], ch->unconf_samples[k], ch->unconf_j[k] / 3.6e6);
      else if (k != best)
        PUT("; '%s' none", c[k].name);
#undef PUT
  }
  for (int k = 0; k < nc; k++)
    free(ps[k]);
  return best;
}

/* ---- the command ----------------------------------------------------- */


static const char lint_usage[] =
    "usage: evsim lint [trip options] [--distance EXPR] [--elev-jump M] [--soc-tol PP]\n"
    "                  [--aux-margin W] TRIPS...\n"
    "Checks each trip log for channels that cannot be measurements of what they claim\n"
    "and prints `file:line: warning: ... [check]` for each finding (first "
    "5 per check),\n"
    "then one line per trip on stdout: `TRIP: clean`, `TRIP: flagged: CHECK (N), ...` or\n"
    "`TRIP: unreadable: ERROR` (its first error, also on stderr as file:line: error:),\n"
    "and, where the log has accessory channels to choose from, `TRIP: accessory: ...`.\n"
    "run, gap and the other commands make the same checks on every trip they read.\n"
    "Checks: aux-over-battery  accessory power above the battery power at standstill, or\n"
    "                          over 60 % of the battery energy of a moving trip\n"
    "        elevation-jump    elevation moving more than --elev-jump while the car stands\n"
    "        logger-fill       30 s or more of an exactly straight current in a noisy log\n"
    "        soc-vs-current    SOC off the coulomb count of the current by more than\n"
    "                          --soc-tol, or (with --vehicle) a capacity 10 % off its own\n"
    "        speed-vs-distance speed not integrating to the --distance column (2 %, 20 m)\n"
    "        aux-pulses        accessory pulses (a step up of over 1 kW back down within\n"
    "                          3 s) that the battery power does not show\n"
    "        charging          the battery taking 2 A or more (median) over a stop of\n"
    "                          10 s or more: a charger, which no drive simulation holds\n"
    "        missing-column    a column the --format names for a channel the simulation\n"
    "                          reads (accessory, ambient or battery temperature, SOC)\n"
    "                          is not in the log (the channel short or absent)\n"
    "Options:\n"
    "  --distance EXPR   the log's distance in metres, a --map expression over its\n"
    "                    columns (e.g. 'Odometer [km]*1000'); without it the distance\n"
    "                    check does not run\n"
    "  --elev-jump M     elevation change a stop may show (default 8 m, or 30 % of the\n"
    "                    distance covered around it when larger)\n"
    "  --soc-tol PP      SOC departure from the coulomb count allowed (default 0.5 pp)\n"
    "  --aux-margin W    standstill excess of aux over the battery allowed (default 800)\n"
    "  (--vehicle V.ini: accessory_base_w, added to aux_w, capacity_ah and\n"
    "   charge_efficiency from the vehicle; default 0 W, capacity fitted to each log, 0.97)\n"
    "Exit status: 0 no error (and, with --strict, nothing flagged); 1 a log could\n"
    "not be read, or --strict and a finding; 2 bad usage.\n"
    "trip options:\n";

typedef struct {
  trip_setup s;
  lint_options lo;
  const char *distance;
} lint_args;

/* Lints one log; returns 0 clean, 1 flagged, -1 unreadable. */
static int lint_one(const char *path, const lint_args *a) {
  trip t;
  trip_options o = a->s.trip;
  trip_extra dist = {"distance_m", a->distance};
  if (a->distance)
    o.extra = &dist, o.nextra = 1;
  bool quiet = diag_quiet_set(true); /* lint reports the fills itself */
  diag_mark();
  bool ok = trip_read(&t, path, &o);
  diag_quiet_set(quiet);
  if (!ok) {
    /* the error is on stderr; the trip's line says so too, with its first
     * error, so that a list of clean trips can say why one is missing */
    const char *e = diag_first_error(), *m = e ? strstr(e, ": error: ") : NULL;
    printf("%s: unreadable: %s\n", path, m ? m + 9 : "(see the error above)");
    trip_free(&t);
    return -1;
  }
  /* (the reader's notes were quiet) the format's columns the log lacks
   * that the simulation does not read: a note; those it reads are
   * lint_missing's findings */
  for (int c = 0; c < CH_COUNT; c++)
    if (t.fmt_missing[c] && c != CH_AUX && c != CH_AMBIENT && c != CH_BATTERY_C && c != CH_SOC)
      diag_note(path, 1, "the log has no %s: %s is absent (only compared with, not simulated)",
                t.fmt_missing[c], channel_name[c]);
  lint_report r = {0};
  lint_options lo = a->lo;
  lo.dist_m = trip_extra_of(&t, "distance_m");
  lint_trip(&t, &lo, &r);
  const lint_aux_choice *ch = t.aux_choice;
  if (ch && (ch->nc > 1 || ch->nunconf[0]))
    printf("%s: accessory: %s\n", path, ch->why);
  lint_print(&t, &r, a->s.strict, 0);
  printf("%s: %s", path, r.nflag ? "flagged:" : "clean");
  for (int c = 0, first = 1; c < LINT_CHECK_COUNT; c++)
    if (r.per_check[c]) {
      printf("%s %s (%zu)", first ? "" : ",", lint_check_name[c], r.per_check[c]);
      first = 0;
    }
  for (int c = 0, first = 1; c < LINT_CHECK_COUNT; c++)
    if (r.resolved[c]) {
      printf("%s %s (%zu)", first ? "; resolved by the reader:" : ",", lint_check_name[c],
             r.resolved[c]);
      first = 0;
    }
  putchar('\n');
  int rc = r.nflag ? 1 : 0;
  lint_report_free(&r);
  trip_free(&t);
  return rc;
}

static int num_opt(const char *o, const char *v, double *out) {
  if (!v || !parse_double(v, out) || !(*out >= 0))
    return usage_error("lint", "%s needs a number >= 0", o);
  return 0;
}

int cmd_lint(int argc, char **argv) {
  lint_args a;
  memset(&a, 0, sizeof a);
  trip_setup_init(&a.s);
  a.lo = lint_defaults;
  const char **paths = xcalloc((size_t)argc, sizeof *paths);
  int np = 0, status = 0;
  for (int i = 1; i < argc && status == 0; i++) {
    const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    int r = trip_setup_arg(&a.s, TS_VEHICLE | TS_READ, argc, argv, &i);
    if (r < 0) {
      status = 2;
    } else if (r > 0) {
      continue;
    } else if (is_help(o)) {
      fputs(lint_usage, stdout);
      trip_setup_help(stdout, TS_VEHICLE | TS_READ);
      free(paths);
      return 0;
    } else if (strcmp(o, "--distance") == 0 && v) {
      a.distance = v, i++;
    } else if (strcmp(o, "--elev-jump") == 0) {
      status = num_opt(o, v, &a.lo.elev_jump_m), i++;
    } else if (strcmp(o, "--soc-tol") == 0) {
      status = num_opt(o, v, &a.lo.soc_tol_pp), i++;
    } else if (strcmp(o, "--aux-margin") == 0) {
      status = num_opt(o, v, &a.lo.aux_margin_w), i++;
    } else if (o[0] == '-' && o[1]) {
      status = unknown_option_text("lint", lint_usage, TS_VEHICLE | TS_READ, o);
    } else {
      paths[np++] = o;
    }
  }
  if (status == 0 && np == 0)
    status = usage_error("lint", "no trip log given");
  if (status == 0 && !trip_setup_done(&a.s, false))
    status = 2;
  if (status == 0 && a.s.vehicle) {
    vehicle veh;
    if (!vehicle_load(&veh, a.s.vehicle)) {
      status = 1;
    } else {
      lint_options lo;
      lint_options_of(&lo, &veh);
      a.lo.base_w = lo.base_w;
      a.lo.capacity_ah = lo.capacity_ah;
      a.lo.charge_eff = lo.charge_eff;
    }
    vehicle_free(&veh);
  }
  for (int k = 0, bad = 0; status == 0 && k < np; k++) {
    int rc = lint_one(paths[k], &a);
    bad |= rc < 0 || (rc > 0 && a.s.strict);
    if (k + 1 == np)
      status = bad;
  }
  free(paths);
  if (fflush(stdout) != 0 || ferror(stdout)) {
    diag_error(NULL, 0, "error writing standard output");
    status = 1;
  }
  return status;
}
