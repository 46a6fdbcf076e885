/* fit.c: `evsim fit-battery`, the battery model of section 3.3 fitted to
 * logged terminal voltage, current and SOC.
 *
 * Stage 1 (eq 9): one least-squares problem Y = H theta over every usable
 * sample of every fit trip, rows
 *     h = [1, -I+, -I-, -1/SOC, -SOC, ln SOC, ln(1 - SOC)]
 *     theta = [K0, R+, R-, K1, K2, K3, K4],  Y = V_t
 * with I+ = max(I, 0), I- = min(I, 0) (I > 0 discharges) and SOC a fraction.
 * Stage 2: E_oc from the stage-1 K's (eq 10), then per 10 % SOC bin
 *     [I+, I-] [R+, R-]^T = E_oc - V_t.
 * Both are solved by LAPACK's SVD least squares (dgelsd), not by normal
 * equations: over a trip's SOC window the five E_oc basis functions are
 * close to collinear, and forming H^T H would square that condition number.
 * Columns are scaled to unit norm first; the rank and the condition number
 * of the scaled H are printed, and data that do not determine theta (a
 * current that never varies, no charging, a constant SOC, a rank-deficient
 * or ill-conditioned H, a resistance that is not positive) are an error
 * that says which (fit_data_ok, fit_stage1_ok), with nothing written.
 *
 * Bins follow runtime/ev.h: soc_points are upper edges and bin i holds
 * (edge(i-1), edge(i)].  A bin with fewer than FIT_MIN_BIN samples of a sign
 * keeps the stage-1 resistance for that sign, and says so.
 *
 * The voltage RMSE is that of the fitted model as the simulator evaluates
 * it (runtime ev_ocv and ev_resistance), on the fit data and on --validate
 * trips.  capacity_ah is estimated by coulomb counting: per trip, the
 * charge drawn (charge counted times charge_efficiency) against the change
 * of logged SOC, pooled by least squares.
 */
#include "evsim.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { NTHETA = 7, NBINS = 10, FIT_MIN_BIN = 50 };

typedef struct {
  size_t n, cap;
  double *v, *i, *soc;   /* soc as a fraction */
} samples;

typedef struct {
  double ah_eff, dsoc;   /* per trip, for the capacity */
} trip_charge;

static void push(samples *s, double v, double i, double soc) {
  if (s->n == s->cap) {
    s->cap = s->cap ? 2 * s->cap : 65536;
    s->v = xrealloc(s->v, s->cap * sizeof *s->v);
    s->i = xrealloc(s->i, s->cap * sizeof *s->i);
    s->soc = xrealloc(s->soc, s->cap * sizeof *s->soc);
  }
  s->v[s->n] = v, s->i[s->n] = i, s->soc[s->n] = soc;
  s->n++;
}

/* Reads trips into s; fills per-trip charge balances.  false on any error. */
static bool read_trips(const char **paths, int n, const trip_options *to, double eta_b,
                       samples *s, trip_charge *tc) {
  bool ok = true;
  for (int k = 0; k < n; k++) {
    trip t;
    const double *mv, *mi, *ms, *time;
    double ah = 0, s_first = NAN_D, s_last = NAN_D;
    if (!trip_read(&t, paths[k], to)) {
      ok = false;
      trip_free(&t);
      continue;
    }
    mv = t.ch[CH_VOLTAGE], mi = t.ch[CH_CURRENT], ms = t.ch[CH_SOC], time = t.ch[CH_TIME];
    if (!mv || !mi || !ms) {
      diag_error_at(t.path, 1, 1, "fit-battery needs the columns current_a, voltage_v and soc_pct");
      ok = false;
      trip_free(&t);
      continue;
    }
    for (size_t j = 0; j < t.n; j++) {
      double soc = ms[j] / 100;
      if (!isfinite(mv[j]) || !isfinite(mi[j]) || !isfinite(soc))
        continue;
      if (soc > 0 && soc < 1)
        push(s, mv[j], mi[j], soc);
      if (j + 1 < t.n) {
        double q = mi[j] * (time[j + 1] - time[j]) / EV_S_PER_H;
        ah += mi[j] > 0 ? q : eta_b * q;
      }
      if (isnan(s_first))
        s_first = soc;
      s_last = soc;
    }
    if (tc) {
      tc[k].ah_eff = ah;
      tc[k].dsoc = s_first - s_last;
    }
    trip_free(&t);
  }
  return ok;
}

void lsq_unit_columns(double *A, size_t m, int n, double *scale) {
  for (int c = 0; c < n; c++) {
    double ss = 0;
    for (size_t r = 0; r < m; r++)
      ss += A[(size_t)c * m + r] * A[(size_t)c * m + r];
    scale[c] = ss > 0 ? 1 / sqrt(ss) : 1;
    for (size_t r = 0; r < m; r++)
      A[(size_t)c * m + r] *= scale[c];
  }
}

/* Least squares min |A x - b| for an m x n column-major A (overwritten),
 * columns scaled to unit norm.  Writes x (n), returns the rank and sets
 * *cond to s_max / s_min of the scaled matrix (inf when rank-deficient). */
static int lsq(double *A, size_t m, int n, const double *b, double *x, double *cond) {
  double *bb = xmalloc(m * sizeof *bb), *sv = xmalloc((size_t)n * sizeof *sv);
  double scale[NTHETA];
  lapack_int rank = 0, info;
  memcpy(bb, b, m * sizeof *bb);
  lsq_unit_columns(A, m, n, scale);
  info = LAPACKE_dgelsd(LAPACK_COL_MAJOR, (lapack_int)m, n, 1, A, (lapack_int)m, bb,
                        (lapack_int)m, sv, 1e-12, &rank);
  if (info != 0) {
    diag_error(NULL, 0, "LAPACKE_dgelsd failed (info %d)", (int)info);
    rank = 0;
  }
  for (int c = 0; c < n; c++)
    x[c] = info == 0 ? bb[c] * scale[c] : NAN_D;
  *cond = rank == n && sv[n - 1] > 0 ? sv[0] / sv[n - 1] : INF_D;
  free(bb);
  free(sv);
  return (int)rank;
}

static double model_v(const ev_vehicle *b, double soc, double i) {
  return ev_ocv(b, soc) - ev_resistance(b, soc, i < 0) * i;
}

static double rmse(const ev_vehicle *b, const samples *s) {
  double se = 0;
  for (size_t j = 0; j < s->n; j++) {
    double d = model_v(b, s->soc[j], s->i[j]) - s->v[j];
    se += d * d;
  }
  return s->n ? sqrt(se / (double)s->n) : NAN_D;
}

/* What the data must hold for theta to be determined (each column of H
 * must vary apart from the others): discharging and charging samples, a
 * current that varies, an SOC that varies.  Says which is missing, as an
 * error, and returns false when one is. */
enum { FIT_MIN_SIGN = 20 };
static bool fit_data_ok(const samples *s) {
  size_t ndis = 0, nchg = 0;
  double ilo = INF_D, ihi = -INF_D, slo = INF_D, shi = -INF_D;
  for (size_t j = 0; j < s->n; j++) {
    ndis += s->i[j] > 0, nchg += s->i[j] < 0;
    ilo = fmin(ilo, s->i[j]), ihi = fmax(ihi, s->i[j]);
    slo = fmin(slo, s->soc[j]), shi = fmax(shi, s->soc[j]);
  }
  if (ihi - ilo <= 1e-9 * fmax(1, fabs(ihi))) {
    diag_error(NULL, 0, "fit-battery: the current never varies (%g A on every sample): R+ and "
               "R- need logs where it does (driving, braking)", ihi);
    return false;
  }
  if (ndis < FIT_MIN_SIGN || nchg < FIT_MIN_SIGN) {
    diag_error(NULL, 0, "fit-battery: only %zu samples %s (I %s 0): %s needs at least %d; give "
               "logs with %s", ndis < FIT_MIN_SIGN ? ndis : nchg,
               ndis < FIT_MIN_SIGN ? "discharge" : "charge", ndis < FIT_MIN_SIGN ? ">" : "<",
               ndis < FIT_MIN_SIGN ? "R+" : "R-", FIT_MIN_SIGN,
               ndis < FIT_MIN_SIGN ? "driving" : "regenerative braking");
    return false;
  }
  if (shi - slo < 0.01) {
    diag_error(NULL, 0, "fit-battery: the SOC never varies by 1 pp (%.2f .. %.2f %%): the "
               "open-circuit voltage terms K1..K4 need a range of SOC", 100 * slo, 100 * shi);
    return false;
  }
  return true;
}

/* Stage 1 is solved but is it determined?  A rank-deficient or
 * ill-conditioned H, or a resistance that is not positive, means the data
 * cannot separate the parameters: an error, not a fit. */
static const double FIT_MAX_COND = 1e10;
static bool fit_stage1_ok(int rank, double cond, const double *theta) {
  if (rank < NTHETA || !(cond <= FIT_MAX_COND)) {
    diag_error(NULL, 0, "fit-battery: the data do not determine theta (rank %d of %d, "
               "condition %.3g of the column-scaled H): the SOC range or the current's "
               "variation is too small", rank, NTHETA, cond);
    return false;
  }
  for (int k = 1; k <= 2; k++)
    if (!(theta[k] > 0)) {
      diag_error(NULL, 0, "fit-battery: the fitted %s is %.6g ohm, not positive: the data do "
                 "not separate the resistance from the open-circuit voltage", k == 1 ? "R+" : "R-",
                 theta[k]);
      return false;
    }
  return true;
}

static const char fit_help[] =
    "usage: evsim fit-battery [trip options] TRIPS... -o BATTERY.ini [--validate TRIPS...]\n"
    "                         [--charge-efficiency X] [--capacity AH]\n"
    "Fits the battery model of section 3.3 (theta = [K0, R+, R-, K1..K4] by least squares,\n"
    "then R+ and R- per 10 % SOC bin) to the logged voltage, current and SOC of the\n"
    "trips, prints the fit and its voltage RMSE, and writes the [battery] section.\n"
    "  -o BATTERY.ini          where the [battery] section goes\n"
    "  --validate TRIPS...     trips (after the option) scored with the fit, not fitted\n"
    "  --charge-efficiency X   eta_b of eq 12, in (0, 1] (default 0.97; not fitted)\n"
    "  --capacity AH           the capacity to write, instead of the coulomb-counting\n"
    "                          estimate from the logged SOC\n"
    "trip options:\n";

int cmd_fit_battery(int argc, char **argv) {
  trip_setup ts;
  const char **fit = xcalloc((size_t)argc, sizeof *fit), **val = xcalloc((size_t)argc, sizeof *val);
  const char *out = NULL;
  int nfit = 0, nval = 0, status = 1;
  bool in_val = false;
  double eta_b = 0.97, cap_opt = NAN_D;
  samples fs = {0}, vs = {0};
  trip_charge *tc = NULL;
  ev_vehicle b;
  double theta[NTHETA], cond, r_dis[NBINS], r_chg[NBINS], rmse1, rmse2, rmse_v = NAN_D, cap;
  int rank;
  size_t nbin_dis[NBINS] = {0}, nbin_chg[NBINS] = {0};

  trip_setup_init(&ts);
  for (int i = 1; i < argc; i++) {
    const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    int r = trip_setup_arg(&ts, TS_READ, argc, argv, &i);
    if (r != 0) {
      if (r < 0) {
        status = 2;
        goto done;
      }
      continue;
    }
    if (is_help(o)) {
      fputs(fit_help, stdout);
      trip_setup_help(stdout, TS_READ);
      status = 0;
      goto done;
    } else if (strcmp(o, "-o") == 0 && v) {
      out = v, i++, in_val = false;
    } else if (strcmp(o, "--validate") == 0) {
      in_val = true;
    } else if (strcmp(o, "--charge-efficiency") == 0 && v) {
      if (!parse_double(v, &eta_b) || !(eta_b >= 0.5 && eta_b <= 1)) {
        status = usage_error("fit-battery", "--charge-efficiency takes a number from 0.5 to 1");
        goto done;
      }
      i++;
    } else if (strcmp(o, "--capacity") == 0 && v) {
      if (!parse_double(v, &cap_opt) || !(cap_opt >= 0.1 && cap_opt <= 10000)) {
        status = usage_error("fit-battery", "--capacity takes a number from 0.1 to 10000 (Ah)");
        goto done;
      }
      i++;
    } else if (o[0] == '-' && o[1]) {
      status = unknown_option_text("fit-battery", fit_help, TS_READ, o);
      goto done;
    } else if (in_val) {
      val[nval++] = o;
    } else {
      fit[nfit++] = o;
    }
  }
  if (!out || nfit == 0) {
    status = usage_error("fit-battery", "fit-battery needs trips and -o BATTERY.ini");
    goto done;
  }
  tc = xcalloc((size_t)nfit, sizeof *tc);
  if (!read_trips(fit, nfit, &ts.trip, eta_b, &fs, tc) ||
      (nval && !read_trips(val, nval, &ts.trip, eta_b, &vs, NULL)))
    goto done;
  if (fs.n < 10 * NTHETA) {
    diag_error(NULL, 0, "fit-battery: only %zu usable samples (need V, I and 0 < SOC < 100 %%)",
               fs.n);
    goto done;
  }

  if (!fit_data_ok(&fs))
    goto done;

  /* stage 1 */
  {
    size_t m = fs.n;
    double *H = xmalloc(m * NTHETA * sizeof *H);
    for (size_t r = 0; r < m; r++) {
      double i = fs.i[r], s = fs.soc[r];
      H[0 * m + r] = 1;
      H[1 * m + r] = -(i > 0 ? i : 0);
      H[2 * m + r] = -(i < 0 ? i : 0);
      H[3 * m + r] = -1 / s;
      H[4 * m + r] = -s;
      H[5 * m + r] = log(s);
      H[6 * m + r] = log(1 - s);
    }
    rank = lsq(H, m, NTHETA, fs.v, theta, &cond);
    free(H);
  }
  {
    double lo = 1, hi = 0;
    for (size_t r = 0; r < fs.n; r++)
      lo = fs.soc[r] < lo ? fs.soc[r] : lo, hi = fs.soc[r] > hi ? fs.soc[r] : hi;
    printf("fit data   %d trips, %zu samples, SOC %.1f..%.1f %% (E_oc is extrapolated "
           "outside this range)\n", nfit, fs.n, 100 * lo, 100 * hi);
  }
  printf("stage 1    theta = [K0 R+ R- K1 K2 K3 K4], rank %d of %d, condition %.3g "
         "(column-scaled H)\n", rank, NTHETA, cond);
  if (!fit_stage1_ok(rank, cond, theta))
    goto done;
  printf("           K0 %.6f  R+ %.6f  R- %.6f\n           K1 %.6f  K2 %.6f  K3 %.6f  K4 %.6f\n",
         theta[0], theta[1], theta[2], theta[3], theta[4], theta[5], theta[6]);

  memset(&b, 0, sizeof b);
  for (int k = 0; k < 5; k++)
    b.k[k] = theta[k == 0 ? 0 : k + 2];
  b.n_soc = NBINS;
  for (int k = 0; k < NBINS; k++) {
    b.soc_points[k] = (k + 1) / 10.0;
    b.r_discharge_ohm[k] = theta[1];
    b.r_charge_ohm[k] = theta[2];
  }
  rmse1 = rmse(&b, &fs);

  /* stage 2, per bin */
  for (int k = 0; k < NBINS; k++) {
    double lo = k ? b.soc_points[k - 1] : -1, hi = k + 1 < NBINS ? b.soc_points[k] : 2;
    size_t m = 0, r;
    double *H, *Y, x[2], c2;
    size_t mbin;
    for (r = 0; r < fs.n; r++)
      if (fs.soc[r] > lo && fs.soc[r] <= hi)
        m++, nbin_dis[k] += fs.i[r] > 0, nbin_chg[k] += fs.i[r] < 0;
    mbin = m;
    r_dis[k] = theta[1], r_chg[k] = theta[2];
    if (nbin_dis[k] < FIT_MIN_BIN && nbin_chg[k] < FIT_MIN_BIN)
      continue;
    H = xmalloc(2 * m * sizeof *H); /* column-major: [I+ | I-] */
    Y = xmalloc(m * sizeof *Y);
    m = 0;
    for (r = 0; r < fs.n; r++)
      if (fs.soc[r] > lo && fs.soc[r] <= hi) {
        double i = fs.i[r];
        H[m] = i > 0 ? i : 0;
        Y[m] = ev_ocv(&b, fs.soc[r]) - fs.v[r];
        m++;
      }
    for (r = 0, m = 0; r < fs.n; r++)
      if (fs.soc[r] > lo && fs.soc[r] <= hi)
        H[mbin + m++] = fs.i[r] < 0 ? fs.i[r] : 0;
    lsq(H, mbin, 2, Y, x, &c2);
    if (nbin_dis[k] >= FIT_MIN_BIN && x[0] > 0)
      r_dis[k] = x[0];
    else if (nbin_dis[k] >= FIT_MIN_BIN)
      diag_warning(NULL, 0, "fit-battery: R+ in SOC bin (%.1f, %.1f] came out %.5f ohm; the "
                   "stage-1 value is kept", lo < 0 ? 0 : lo, b.soc_points[k], x[0]);
    if (nbin_chg[k] >= FIT_MIN_BIN && x[1] > 0)
      r_chg[k] = x[1];
    else if (nbin_chg[k] >= FIT_MIN_BIN)
      diag_warning(NULL, 0, "fit-battery: R- in SOC bin (%.1f, %.1f] came out %.5f ohm; the "
                   "stage-1 value is kept", lo < 0 ? 0 : lo, b.soc_points[k], x[1]);
    free(H);
    free(Y);
  }
  printf("stage 2    R+ and R- per 10 %% SOC bin (E_oc from the stage-1 K's)\n");
  printf("           %-12s %10s %10s %9s %9s\n", "SOC bin", "R+ [ohm]", "R- [ohm]", "n(I>0)",
         "n(I<0)");
  for (int k = 0; k < NBINS; k++) {
    bool kd = nbin_dis[k] < FIT_MIN_BIN, kc = nbin_chg[k] < FIT_MIN_BIN;
    printf("           (%.1f, %.1f]   %10.5f%s %10.5f%s %9zu %9zu\n", k / 10.0, (k + 1) / 10.0,
           r_dis[k], kd ? "*" : " ", r_chg[k], kc ? "*" : " ", nbin_dis[k], nbin_chg[k]);
    b.r_discharge_ohm[k] = r_dis[k];
    b.r_charge_ohm[k] = r_chg[k];
  }
  printf("           * too few samples in the bin (< %d): the stage-1 value is kept\n",
         FIT_MIN_BIN);
  rmse2 = rmse(&b, &fs);
  if (nval)
    rmse_v = rmse(&b, &vs);

  /* capacity by coulomb counting, pooled over the trips */
  {
    double sxy = 0, sxx = 0;
    for (int k = 0; k < nfit; k++)
      sxy += tc[k].ah_eff * tc[k].dsoc, sxx += tc[k].dsoc * tc[k].dsoc;
    cap = sxx > 0 ? sxy / sxx : NAN_D;
  }
  if (isfinite(cap) && cap > 0)
    printf("capacity   %.3f Ah by coulomb counting over the fit trips%s\n", cap,
           isfinite(cap_opt) ? " (not used: --capacity given)" : "");
  if (isfinite(cap_opt))
    cap = cap_opt;
  if (!(cap > 0) || !isfinite(cap)) {
    diag_error(NULL, 0, "fit-battery: cannot estimate the capacity: the logged SOC does not "
               "move with the charge drawn; give --capacity AH");
    goto done;
  }
  printf("voltage RMSE  stage 1 (one R+, R-) %.4f V, stage 2 (per bin) %.4f V on the fit data\n",
         rmse1, rmse2);
  if (nval)
    printf("voltage RMSE  %.4f V on %d validation trips (%zu samples)\n", rmse_v, nval, vs.n);

  {
    outfile of;
    FILE *fp = out_open(&of, out);
    if (!fp)
      goto done;
    fprintf(fp, "; [battery] fitted by `evsim fit-battery` (Maia et al. 2015, section 3.3:\n"
                "; two-stage least squares, LAPACK dgelsd) on %d trips, %zu samples:\n;", nfit, fs.n);
    for (int k = 0; k < nfit; k++) /* a short line per 6 trips: inih reads < 200 chars */
      fprintf(fp, "%s %s", k && k % 6 == 0 ? "\n;" : "",
              strrchr(fit[k], '/') ? strrchr(fit[k], '/') + 1 : fit[k]);
    fprintf(fp, "\n; voltage RMSE %.4f V on the fit data", rmse2);
    if (nval)
      fprintf(fp, ", %.4f V on %d validation trips", rmse_v, nval);
    fprintf(fp, ".\n[battery]\n");
    for (int k = 0; k < 5; k++)
      fprintf(fp, "k%d = %.10g\n", k, b.k[k]);
    fprintf(fp, "capacity_ah = %.4g%s\n", cap,
            isfinite(cap_opt) ? "                ; --capacity" : "                ; coulomb counting vs logged SOC");
    fprintf(fp, "charge_efficiency = %.4g        ; not fitted (--charge-efficiency)\n", eta_b);
    fprintf(fp, "soc_points      =");
    for (int k = 0; k < NBINS; k++)
      fprintf(fp, " %.1f", b.soc_points[k]);
    fprintf(fp, "\nr_discharge_ohm =");
    for (int k = 0; k < NBINS; k++)
      fprintf(fp, " %.5f", b.r_discharge_ohm[k]);
    fprintf(fp, "\nr_charge_ohm    =");
    for (int k = 0; k < NBINS; k++)
      fprintf(fp, " %.5f", b.r_charge_ohm[k]);
    fputc('\n', fp);
    if (out_close(&of) != 0)
      goto done;
  }
  status = 0;
done:
  free(fs.v), free(fs.i), free(fs.soc);
  free(vs.v), free(vs.i), free(vs.soc);
  free(tc);
  free(fit);
  free(val);
  return status;
}
