/* fitmotor.c: `evsim fit-motor`, a motor + inverter loss model fitted to
 * logs that carry the motor torque, the speed, the battery current and
 * voltage, and the efficiency map it implies, in the CSV that
 * `efficiency_map =` reads (runtime/ev.h).
 *
 * Per sample: motor speed w = v G / r (the vehicle's gear ratio and wheel
 * radius), mechanical power T w, and the electrical power of the drive
 *     P_el = V I - (aux_w + accessory_base_w)
 * (the battery's terminal power less the logged accessories and the
 * vehicle's base load).  The loss L = P_el - T w is linear in the
 * coefficients of fitmotor.h once the iron exponent is fixed, so it is one
 * least-squares problem (LAPACK's QR, dgels, on unit-norm columns); the
 * "power" exponent is found by golden-section search over [1, 3] around
 * it.  Samples are averaged over blocks of --average seconds first (1 s):
 * the torque and the current are logged by different units, and a block
 * mean of a linear model is the model of the block means.  Only moving
 * samples (above --min-speed) with every channel measured are used;
 * logger fills are already NaN and the accessory channel is the one the
 * battery confirms, its pulses the battery does not show replaced (the
 * i3's CAN heating channel; trip.c), or they would be read as motor
 * losses.
 *
 * The constant term absorbs any error of the base load as well as the
 * inverter's own constant losses: they cannot be told apart from these
 * channels.  The map carries the losses only where T != 0 (P = T w / eta
 * is 0 at T = 0), so its T = 0 row repeats the first row above it.
 */
#include "evsim.h"
#include "fitmotor.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double FM_PI = 3.14159265358979323846;

double fm_loss_w(const fm_loss *m, double torque_nm, double w) {
  double t = fabs(torque_nm), aw = fabs(w);
  double iron = m->iron == FM_IRON_POWER ? m->ki * pow(aw, m->a) : m->ki * aw + m->ke * aw * aw;
  return m->kc * t * t + iron + m->c;
}

double fm_efficiency(const fm_loss *m, double torque_nm, double w, bool generating) {
  double pm = fabs(torque_nm * w), l = fm_loss_w(m, torque_nm, w), eta;
  if (!(pm > 0))
    return FM_ETA_MIN;
  eta = generating ? (pm - l) / pm : pm / (pm + l);
  return eta < FM_ETA_MIN ? FM_ETA_MIN : eta > 1 ? 1 : eta;
}

/* ---- data ------------------------------------------------------------ */

typedef struct {
  size_t n, cap;
  double *t, *w, *pel, *dt; /* per used sample */
  int *blk;                 /* block of each sample */
  int nblk;
} fm_data;

typedef struct {
  const char *path;
  double e_el_j, e_model_j, e_map_j, e_const_j; /* over the used samples */
  double sse_w;
  size_t n;
} fm_trip;

static void push(fm_data *d, double t, double w, double pel, double dt, int blk) {
  if (d->n == d->cap) {
    d->cap = d->cap ? 2 * d->cap : 65536;
    d->t = xrealloc(d->t, d->cap * sizeof *d->t);
    d->w = xrealloc(d->w, d->cap * sizeof *d->w);
    d->pel = xrealloc(d->pel, d->cap * sizeof *d->pel);
    d->dt = xrealloc(d->dt, d->cap * sizeof *d->dt);
    d->blk = xrealloc(d->blk, d->cap * sizeof *d->blk);
  }
  d->t[d->n] = t, d->w[d->n] = w, d->pel[d->n] = pel, d->dt[d->n] = dt, d->blk[d->n] = blk;
  d->n++;
}

typedef struct {
  trip_setup s;
  const vehicle *veh;
  double base_w, min_kmh, avg_s;
  double rg;            /* G / r: motor rad/s per m/s */
} fm_opts;

/* Reads one trip's usable samples into d (blocks numbered on from
 * d->nblk); false after printing why.  A log without the torque, current
 * or voltage is left out with a warning (*skipped set): a fleet's logs
 * need not all carry them. */
static bool read_trip(const char *path, const fm_opts *o, fm_data *d, size_t *first,
                      int *skipped) {
  trip t;
  *first = d->n;
  if (!trip_setup_load(&t, path, &o->s, o->veh))
    return false;
  const double *time = t.ch[CH_TIME], *v = t.ch[CH_SPEED], *tq = t.ch[CH_TORQUE];
  const double *mi = t.ch[CH_CURRENT], *mv = t.ch[CH_VOLTAGE];
  if (!tq || !mi || !mv) {
    diag_warning(path, 1, "left out of the fit: it has no %s%s%s%s%s (fit-motor needs the "
                 "motor torque, battery current and voltage)", tq ? "" : "motor_torque_nm",
                 !tq && (!mi || !mv) ? ", " : "", mi ? "" : "current_a", !mi && !mv ? ", " : "",
                 mv ? "" : "voltage_v");
    (*skipped)++;
    trip_free(&t);
    return true;
  }
  const double *aux = t.ch[CH_AUX];
  *first = d->n;
  double blk_t0 = NAN_D;
  int blk = d->nblk - 1;
  bool prev_ok = false;
  for (size_t i = 0; i + 1 < t.n; i++) {
    double dt = time[i + 1] - time[i];
    bool ok = v[i] >= o->min_kmh && isfinite(tq[i]) && isfinite(mi[i]) && isfinite(mv[i]);
    if (!ok) {
      prev_ok = false;
      continue;
    }
    if (!prev_ok || time[i] - blk_t0 >= o->avg_s - 1e-9)
      blk++, blk_t0 = time[i];
    prev_ok = true;
    double pel = mi[i] * mv[i] - (aux ? aux[i] : 0) - o->base_w;
    push(d, tq[i], v[i] / 3.6 * o->rg, pel, dt, blk);
  }
  d->nblk = blk + 1;
  trip_free(&t);
  return true;
}

/* ---- least squares --------------------------------------------------- */

enum { FM_NP = 4 };

/* Columns of the block-mean design for exponent a (linquad: a < 0). */
static int design(const fm_data *d, double a, double *X, double *y, int *ncol) {
  int nb = d->nblk, nc = a < 0 ? 4 : 3;
  double *cnt = xcalloc((size_t)nb, sizeof *cnt);
  memset(X, 0, (size_t)nb * (size_t)nc * sizeof *X);
  memset(y, 0, (size_t)nb * sizeof *y);
  for (size_t k = 0; k < d->n; k++) {
    int b = d->blk[k];
    double w = fabs(d->w[k]);
    cnt[b]++;
    X[0 * nb + b] += d->t[k] * d->t[k];
    X[1 * nb + b] += a < 0 ? w : pow(w, a);
    if (a < 0)
      X[2 * nb + b] += w * w;
    X[(nc - 1) * nb + b] += 1;
    y[b] += d->pel[k] - d->t[k] * d->w[k];
  }
  for (int b = 0; b < nb; b++) {
    for (int c = 0; c < nc; c++)
      X[c * nb + b] /= cnt[b];
    y[b] /= cnt[b];
  }
  free(cnt);
  *ncol = nc;
  return nb;
}

/* min |X b - y|; returns the residual sum of squares, coefficients in b. */
static double lsq(const double *X0, const double *y0, int m, int nc, double *b, bool *ok) {
  double *X = xmalloc((size_t)m * (size_t)nc * sizeof *X), *y = xmalloc((size_t)m * sizeof *y);
  double scale[FM_NP];
  memcpy(X, X0, (size_t)m * (size_t)nc * sizeof *X);
  memcpy(y, y0, (size_t)m * sizeof *y);
  lsq_unit_columns(X, (size_t)m, nc, scale);
  lapack_int info = LAPACKE_dgels(LAPACK_COL_MAJOR, 'N', m, nc, 1, X, m, y, m);
  *ok = info == 0;
  for (int c = 0; c < nc; c++)
    b[c] = *ok ? y[c] * scale[c] : NAN_D;
  double sse = 0;
  for (int r = nc; r < m; r++)
    sse += y[r] * y[r];
  free(X);
  free(y);
  return sse;
}

static fm_loss coef_to_model(fm_iron iron, double a, const double *b) {
  fm_loss m = {iron, b[0], b[1], 0, 1, 0};
  if (iron == FM_IRON_LINQUAD)
    m.ke = b[2], m.c = b[3];
  else
    m.a = a, m.c = b[2];
  return m;
}

static bool fit(const fm_data *d, fm_iron iron, fm_loss *out, double *rmse) {
  double *X = xmalloc((size_t)d->nblk * FM_NP * sizeof *X), *y = xmalloc((size_t)d->nblk * sizeof *y);
  double b[FM_NP], sse = 0;
  int nc;
  bool ok = true;
  int m = d->nblk;
  if (iron == FM_IRON_LINQUAD) {
    design(d, -1, X, y, &nc);
    sse = lsq(X, y, m, nc, b, &ok);
    *out = coef_to_model(iron, 1, b);
  } else {
    /* golden section on the exponent */
    const double g = 0.5 * (sqrt(5.0) - 1);
    double lo = 1, hi = 3, x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1, f2;
    design(d, x1, X, y, &nc);
    f1 = lsq(X, y, m, nc, b, &ok);
    design(d, x2, X, y, &nc);
    f2 = lsq(X, y, m, nc, b, &ok);
    for (int it = 0; it < 40 && ok; it++) {
      if (f1 < f2) {
        hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo);
        design(d, x1, X, y, &nc);
        f1 = lsq(X, y, m, nc, b, &ok);
      } else {
        lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo);
        design(d, x2, X, y, &nc);
        f2 = lsq(X, y, m, nc, b, &ok);
      }
    }
    double a = 0.5 * (lo + hi);
    design(d, a, X, y, &nc);
    sse = lsq(X, y, m, nc, b, &ok);
    *out = coef_to_model(iron, a, b);
  }
  *rmse = sqrt(sse / (double)(m > nc ? m - nc : 1));
  free(X);
  free(y);
  if (!ok)
    diag_error(NULL, 0, "fit-motor: the least-squares problem is singular (LAPACK dgels)");
  return ok;
}

/* ---- the map --------------------------------------------------------- */

/* Torque rows and rpm columns: dense where the efficiency bends (low torque
 * and speed), up to the motor's torque limit and the log's top speed. */
static int grid(double top, const double *frac, int nf, double *out) {
  for (int k = 0; k < nf; k++)
    out[k] = round(top * frac[k]);
  return nf;
}
static const double grid_frac[] = {0,    0.02, 0.04, 0.06, 0.08, 0.1,  0.12, 0.15, 0.2,
                                   0.25, 0.3,  0.35, 0.4,  0.45, 0.5,  0.6,  0.7,  0.8,
                                   0.9,  1.0};
enum { GRID_N = sizeof grid_frac / sizeof grid_frac[0] };

static void fill_map(const fm_loss *m, double tmax, double rpm_max, bool generating,
                     ev_eff_map *mp) {
  mp->n_torque = grid(tmax, grid_frac, GRID_N, mp->torque_nm);
  mp->n_rpm = grid(rpm_max, grid_frac, GRID_N, mp->rpm);
  for (int i = 0; i < mp->n_torque; i++)
    for (int j = 0; j < mp->n_rpm; j++) {
      /* T = 0 and rpm = 0 carry no power: repeat the neighbouring row/column */
      double t = mp->torque_nm[i > 0 ? i : 1], r = mp->rpm[j > 0 ? j : 1];
      mp->eff[i][j] = fm_efficiency(m, t, r * 2 * FM_PI / 60, generating);
    }
}

static void print_map(FILE *fp, const ev_eff_map *mp) {
  fprintf(fp, "torque_nm\\rpm");
  for (int j = 0; j < mp->n_rpm; j++)
    fprintf(fp, ",%.0f", mp->rpm[j]);
  fputc('\n', fp);
  for (int i = 0; i < mp->n_torque; i++) {
    fprintf(fp, "%.0f", mp->torque_nm[i]);
    for (int j = 0; j < mp->n_rpm; j++)
      fprintf(fp, ",%.4f", mp->eff[i][j]);
    fputc('\n', fp);
  }
}

static void describe(FILE *fp, const char *pre, const fm_loss *m) {
  if (m->iron == FM_IRON_LINQUAD)
    fprintf(fp, "%sL = %.6g T^2 + %.6g w + %.6g w^2 + %.6g  (W; T in N m, w in rad/s)\n", pre,
            m->kc, m->ki, m->ke, m->c);
  else
    fprintf(fp, "%sL = %.6g T^2 + %.6g w^%.4f + %.6g  (W; T in N m, w in rad/s)\n", pre, m->kc,
            m->ki, m->a, m->c);
}

static bool write_map(const char *path, const ev_eff_map *mp, const fm_loss *m, int argc,
                      char **argv, const char *side, int nfit, size_t nsamp, double rmse) {
  outfile of;
  FILE *fp = out_open(&of, path);
  if (!fp)
    return false;
  fprintf(fp, "# Motor + inverter efficiency map (%s side), fitted by `evsim fit-motor`:\n#  ", side);
  for (int k = 0; k < argc; k++) /* short lines: a trip per word */
    fprintf(fp, " %s%s", argv[k], k + 1 < argc && (k + 1) % 6 == 0 ? "\n#  " : "");
  fprintf(fp, "\n# on %d trips, %zu samples; block RMSE of the loss %.1f W.\n", nfit, nsamp, rmse);
  describe(fp, "# ", m);
  fprintf(fp, "# eta = T w / (T w + L) traction, (|T| w - L) / (|T| w) generating, clamped to\n"
              "# [%g, 1]; the T = 0 row and rpm = 0 column repeat their neighbours (no power\n"
              "# flows there).  Rows: torque (N m, motor side); columns: rpm (runtime/ev.h).\n",
          FM_ETA_MIN);
  print_map(fp, mp);
  return out_close(&of) == 0;
}

/* ---- evaluation ------------------------------------------------------ */

/* Electrical energy of the used samples: measured, the loss model, the
 * map as runtime/ev.c applies it (one map both ways), and the vehicle
 * file's own motor efficiency (v0). */
static void evaluate(const fm_data *d, size_t k0, size_t k1, const fm_loss *m,
                     const ev_vehicle *vm, const ev_vehicle *v0, fm_trip *r) {
  r->e_el_j = r->e_model_j = r->e_map_j = r->e_const_j = r->sse_w = 0;
  r->n = k1 - k0;
  for (size_t k = k0; k < k1; k++) {
    double pm = d->t[k] * d->w[k], pl = pm + fm_loss_w(m, d->t[k], d->w[k]);
    double eta = ev_motor_efficiency(vm, d->t[k], d->w[k] * 60 / (2 * FM_PI));
    double pmap = pm > 0 ? pm / eta : pm * eta;
    double e0 = ev_motor_efficiency(v0, d->t[k], d->w[k] * 60 / (2 * FM_PI));
    double pc = pm > 0 ? pm / e0 : pm * e0;
    r->e_el_j += d->pel[k] * d->dt[k];
    r->e_model_j += pl * d->dt[k];
    r->e_map_j += pmap * d->dt[k];
    r->e_const_j += pc * d->dt[k];
    r->sse_w += (d->pel[k] - pl) * (d->pel[k] - pl);
  }
}

static void report(const char *what, fm_trip *tr, int n) {
  fm_trip all = {"all", 0, 0, 0, 0, 0, 0};
  printf("%s: electrical energy of the drive (moving samples), measured vs predicted\n", what);
  printf("  %-28s %8s %9s %8s %8s %8s %9s\n", "trip", "samples", "E meas", "model", "map", "vehicle",
         "RMSE W");
  for (int k = 0; k <= n; k++) {
    fm_trip *r = k < n ? &tr[k] : &all;
    if (k < n) {
      all.e_el_j += r->e_el_j, all.e_model_j += r->e_model_j, all.e_map_j += r->e_map_j;
      all.e_const_j += r->e_const_j, all.sse_w += r->sse_w, all.n += r->n;
    }
    if (k == n && n < 2)
      break;
    const char *name = strrchr(r->path, '/') ? strrchr(r->path, '/') + 1 : r->path;
    double e = r->e_el_j;
    if (k < n && r->n == 0) {
      printf("  %-28s %8d  (no usable samples)\n", name, 0);
      continue;
    }
#define PCT(x) (e != 0 ? 100 * ((x) - e) / fabs(e) : 0.0)
    printf("  %-28s %8zu %8.3fk %+7.2f%% %+7.2f%% %+7.2f%% %9.1f\n", name, r->n, e / 3.6e6,
           PCT(r->e_model_j), PCT(r->e_map_j), PCT(r->e_const_j),
           r->n ? sqrt(r->sse_w / (double)r->n) : 0.0);
#undef PCT
  }
}

/* ---- the command ----------------------------------------------------- */

static const char fm_usage[] =
    "usage: evsim fit-motor --vehicle V.ini [trip options] TRIPS... -o MAP.csv\n"
    "                       [--validate TRIPS...] [--iron linquad|power] [--base-w W]\n"
    "                       [--min-speed KMH] [--average S] [--regen-map FILE]\n"
    "Fits the motor + inverter losses L = k_c T^2 + k_i w + k_e w^2 + c (--iron linquad,\n"
    "the default) or k_c T^2 + k_i w^a + c (--iron power) to logs with motor_torque_nm,\n"
    "speed, current_a and voltage_v, where P_el = V I - aux_w - base is the drive's\n"
    "electrical power and w = v G / r the motor speed, and writes the efficiency map\n"
    "(runtime/ev.h's CSV, the traction side: T w / (T w + L)).\n"
    "  --vehicle V.ini   gear_ratio, wheel_radius_m, max_torque_nm (the map's torque range),\n"
    "                    accessory_base_w (the base load) and the motor efficiency\n"
    "                    the fit is compared with\n"
    "  -o MAP.csv        the map (written atomically; nothing on error)\n"
    "  --validate TRIPS  trips not fitted on: energy and RMSE of the prediction\n"
    "  --base-w W        base load subtracted with aux_w (default: accessory_base_w)\n"
    "  --min-speed KMH   samples below it are left out (default 5)\n"
    "  --average S       block length the samples are averaged over (default 1 s)\n"
    "  --regen-map FILE  also write the generating side, (|T| w - L) / (|T| w): the map\n"
    "                    of `efficiency_map_regen =` (braking uses it, traction the other)\n"
    "  --iron linquad|power   the iron-loss form: k_i w + k_e w^2 (default) or k_i w^a\n"
    "Prints the coefficients, the fit's residuals and, per trip, the energy error of the\n"
    "loss model, of the written map as evsim applies it, and of the vehicle file's own\n"
    "motor efficiency.  Exit status: 0 written, 1 error, 2 bad usage.\n"
    "trip options:\n";

int cmd_fit_motor(int argc, char **argv) {
  fm_opts o = {.base_w = NAN_D, .min_kmh = 5, .avg_s = 1};
  const char *veh_path = NULL, *out = NULL, *regen_out = NULL;
  const char **fitp = xcalloc((size_t)argc, sizeof *fitp), **valp = xcalloc((size_t)argc, sizeof *valp);
  int nfit = 0, nval = 0, status = 2;
  bool in_val = false;
  fm_iron iron = FM_IRON_LINQUAD;
  vehicle veh = {0};
  fm_data fd = {0}, vd = {0};
  fm_trip *tr = NULL;
  size_t *first = NULL;
  trip_setup_init(&o.s);
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    double *num = NULL, lo = 0;
    int r = trip_setup_arg(&o.s, TS_VEHICLE | TS_READ, argc, argv, &i);
    if (r < 0)
      goto done;
    if (r > 0)
      continue;
    if (is_help(a)) {
      fputs(fm_usage, stdout);
      trip_setup_help(stdout, TS_VEHICLE | TS_READ);
      status = 0;
      goto done;
    } else if (strcmp(a, "--validate") == 0) {
      in_val = true;
      continue;
    } else if (a[0] == '-' && a[1] && !v) {
      /* a last option: "needs a value" when it is one, else the hint */
      unknown_option_text("fit-motor", fm_usage, TS_VEHICLE | TS_READ, a);
      goto done;
    } else if (strcmp(a, "-o") == 0) {
      out = v, in_val = false;
    } else if (strcmp(a, "--regen-map") == 0) {
      regen_out = v;
    } else if (strcmp(a, "--iron") == 0) {
      if (strcmp(v, "linquad") == 0)
        iron = FM_IRON_LINQUAD;
      else if (strcmp(v, "power") == 0)
        iron = FM_IRON_POWER;
      else {
        usage_error("fit-motor", "--iron takes linquad or power");
        goto done;
      }
    } else if (strcmp(a, "--base-w") == 0) {
      num = &o.base_w;
    } else if (strcmp(a, "--min-speed") == 0) {
      num = &o.min_kmh;
    } else if (strcmp(a, "--average") == 0) {
      num = &o.avg_s, lo = 0.01;
    } else if (a[0] == '-' && a[1]) {
      unknown_option_text("fit-motor", fm_usage, TS_VEHICLE | TS_READ, a);
      goto done;
    } else {
      if (in_val)
        valp[nval++] = a;
      else
        fitp[nfit++] = a;
      continue;
    }
    if (num && (!parse_double(v, num) || *num < lo)) {
      usage_error("fit-motor", "%s needs a number >= %g", a, lo);
      goto done;
    }
    i++;
  }
  if (!trip_setup_done(&o.s, true))
    goto done;
  veh_path = o.s.vehicle;
  if (!out || nfit == 0) {
    usage_error("fit-motor", "fit-motor needs --vehicle, trips and -o MAP.csv");
    goto done;
  }
  status = 1;
  if (!vehicle_load(&veh, veh_path))
    goto done;
  o.veh = &veh;
  o.rg = veh.v.gear_ratio / veh.v.wheel_radius_m;
  if (isnan(o.base_w))
    o.base_w = veh.accessory_base_w;

  tr = xcalloc((size_t)(nfit + nval), sizeof *tr);
  first = xcalloc((size_t)(nfit + nval + 1), sizeof *first);
  bool ok = true;
  int skipped = 0, skipped_val = 0;
  for (int k = 0; k < nfit; k++)
    ok = read_trip(fitp[k], &o, &fd, &first[k], &skipped) && ok;
  for (int k = 0; k < nval; k++)
    ok = read_trip(valp[k], &o, &vd, &first[nfit + k], &skipped_val) && ok;
  if (!ok)
    goto done;
  if (skipped == nfit) {
    diag_error(NULL, 0, "fit-motor: none of the %d fit trips has the columns motor_torque_nm, "
               "current_a and voltage_v", nfit);
    goto done;
  }
  if (fd.nblk < 20) {
    diag_error(NULL, 0, "fit-motor: only %d usable blocks of samples (moving, with torque, "
               "current and voltage); need 20", fd.nblk);
    goto done;
  }

  fm_loss m;
  double rmse;
  if (!fit(&fd, iron, &m, &rmse))
    goto done;
  double wmax = 0;
  for (size_t k = 0; k < fd.n; k++)
    wmax = fmax(wmax, fabs(fd.w[k]));
  double rpm_max = ceil(wmax * 60 / (2 * FM_PI) / 500) * 500;
  printf("fit data   %d trips, %zu samples in %d blocks of %g s; base load %.0f W + aux_w "
         "subtracted; speed >= %g km/h\n", nfit - skipped, fd.n, fd.nblk, o.avg_s, o.base_w,
         o.min_kmh);
  if (skipped + skipped_val)
    printf("left out   %d trips without the torque, current or voltage (the warnings above)\n",
           skipped + skipped_val);
  describe(stdout, "losses     ", &m);
  printf("residual   block RMSE %.1f W\n", rmse);
  if (m.kc < 0 || m.ki < 0 || m.ke < 0 || m.c < 0)
    diag_warning(NULL, 0, "fit-motor: a loss coefficient came out negative: the data do not "
                 "separate the loss terms well (see the map's efficiencies)");

  ev_vehicle vm = veh.v;
  vm.has_map = 1;
  fill_map(&m, veh.v.max_torque_nm, rpm_max, false, &vm.map);
  {
    ev_check fails[EV_CHECK_COUNT];
    if (ev_vehicle_check_all(&vm, fails, EV_CHECK_COUNT) > 0) {
      diag_error(NULL, 0, "fit-motor: the map is not valid: '%s' %s", ev_check_info(fails[0])->key,
                 ev_check_info(fails[0])->message);
      goto done;
    }
  }
  for (int k = 0; k < nfit; k++) {
    tr[k].path = fitp[k];
    evaluate(&fd, first[k], k + 1 < nfit ? first[k + 1] : fd.n, &m, &vm, &veh.v, &tr[k]);
  }
  report("fit trips", tr, nfit);
  if (nval) {
    for (int k = 0; k < nval; k++) {
      tr[nfit + k].path = valp[k];
      evaluate(&vd, first[nfit + k], k + 1 < nval ? first[nfit + k + 1] : vd.n, &m, &vm, &veh.v,
               &tr[nfit + k]);
    }
    report("validation trips", tr + nfit, nval);
  }
  printf("(model: the loss model; map: the written map as evsim applies it, one map both ways;\n"
         " vehicle: the motor efficiency of %s)\n", veh_path);
  if (!write_map(out, &vm.map, &m, argc, argv, "traction", nfit, fd.n, rmse))
    goto done;
  if (regen_out) {
    ev_eff_map gm;
    fill_map(&m, veh.v.max_torque_nm, rpm_max, true, &gm);
    if (!write_map(regen_out, &gm, &m, argc, argv, "generating", nfit, fd.n, rmse))
      goto done;
  }
  status = 0;
done:
  free(fd.t), free(fd.w), free(fd.pel), free(fd.dt), free(fd.blk);
  free(vd.t), free(vd.w), free(vd.pel), free(vd.dt), free(vd.blk);
  free(tr);
  free(first);
  free(fitp);
  free(valp);
  if (veh.path)
    vehicle_free(&veh);
  return status;
}
