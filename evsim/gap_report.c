/* gap_report.c: `evsim gap --report DIR`, one self-contained HTML page.
 *
 * DIR/index.html holds the answers as tables (the figures before and
 * after the selected effects, over all trips and per trip; the regime
 * shares; the effects with their uncertainties) and plots drawn by
 * gnuplot (Debian's gnuplot-nox, SVG terminal) and inlined as <svg>, so
 * the page needs no other file:
 *   share.svg     each regime's share of the squared error, 95 % CI;
 *   trip-NNN.svg  for trip NNN (1-based, in the order given), over the
 *                 whole trip: measured vs simulated battery current and
 *                 SOC, the baseline and with the selected effects, over
 *                 time; the residual (measured - simulated current) over
 *                 the trip's distance, before and after, on a background
 *                 shaded by regime.
 * The gnuplot scripts carry their data inline (datablocks) and stay in DIR
 * beside the SVGs, so a plot can be redrawn or restyled by hand
 * (`gnuplot trip-001.gp`).  Data are averaged into bins, at most
 * TRIP_PTS per series of a trip.  gnuplot runs once, on all the scripts,
 * without a shell, in the directory (run_gnuplot), and the report appears
 * whole or not at all (gap_report).
 */
#include "gap.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

enum { TRIP_PTS = 1200, DIST_PTS = 600 };

static const char *const regime_color[GAP_NREGIME] = {
  "#9e9e9e", "#e6550d", "#3182bd", "#6baed6", "#31a354"
};
static const char *const regime_label[GAP_NREGIME] = {
  "standstill", "traction", "braking (regen)", "braking < 15 km/h", "coasting"
};

static char *path_in(const char *dir, const char *name)
{
  size_t n = strlen(dir) + strlen(name) + 2;
  char *p = xmalloc(n);
  snprintf(p, n, "%s/%s", dir, name);
  return p;
}

/* Prints DIR/NAME.log (gnuplot's messages) as notes. */
static void show_log(const char *dir, const char *name)
{
  char buf[256];
  snprintf(buf, sizeof buf, "%s.log", name);
  char *p = path_in(dir, buf);
  FILE *fp = fopen(p, "r");
  if (fp) {
    line_reader lr;
    line_reader_init(&lr, fp);
    for (int k = 0; k < 10 && line_reader_next(&lr) > 0; k++) {
      lr.line[strcspn(lr.line, "\n")] = 0;
      diag_note(NULL, 0, "gnuplot: %s", lr.line);
    }
    line_reader_free(&lr);
    fclose(fp);
  }
  free(p);
}

/* Runs one gnuplot on the scripts DIR/NAMES[k].gp (written by the caller;
 * each begins with a reset) with DIR as its working directory and its
 * output in DIR/gnuplot.log: fork and exec, no shell, so a directory name
 * is only ever a name.  True on success. */
static bool run_gnuplot(const char *dir, char *const *names, size_t n)
{
  const char *name = "gnuplot";
  char log[256];
  snprintf(log, sizeof log, "%s.log", name);
  char **argv = xmalloc((n + 2) * sizeof *argv);
  argv[0] = (char *)"gnuplot";
  for (size_t k = 0; k < n; k++) {
    argv[k + 1] = xmalloc(strlen(names[k]) + 4);
    sprintf(argv[k + 1], "%s.gp", names[k]);
  }
  argv[n + 1] = NULL;
  bool ok = false;
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    diag_error(NULL, 0, "--report: cannot start gnuplot: %s", strerror(errno));
    goto out;
  }
  if (pid == 0) {
    int fd;
    if (chdir(dir) != 0 || (fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0666)) < 0) _exit(126);
    dup2(fd, 1);
    dup2(fd, 2);
    close(fd);
    execvp("gnuplot", argv);
    fprintf(stderr, "cannot run gnuplot: %s\n", strerror(errno));
    _exit(127);
  }
  int st;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) {
      diag_error(NULL, 0, "--report: waiting for gnuplot: %s", strerror(errno));
      goto out;
    }
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    if (WIFEXITED(st) && WEXITSTATUS(st) == 127)
      diag_error(NULL, 0, "--report: cannot run gnuplot (is gnuplot-nox installed?)");
    else
      diag_error(NULL, 0, "--report: gnuplot failed on %s%s", argv[1], n > 1 ? " or after it" : "");
    show_log(dir, name);
    goto out;
  }
  ok = true;
out:
  for (size_t k = 1; k <= n; k++) free(argv[k]);
  free(argv);
  return ok;
}

/* A string for a gnuplot script: single-quoted, where only '' means '. */
static void gp_quote(FILE *fp, const char *s)
{
  fputc('\'', fp);
  for (; *s; s++) {
    if (*s == '\'') fputc('\'', fp);
    if (*s != '\n' && *s != '\r') fputc(*s, fp);
  }
  fputc('\'', fp);
}

static FILE *open_script(const char *dir, const char *name, int height, outfile *o)
{
  char buf[256];
  snprintf(buf, sizeof buf, "%s.gp", name);
  char *p = path_in(dir, buf);
  FILE *fp = out_open(o, p);
  free(p);
  if (fp)
    fprintf(fp, "# %s.gp: written by evsim gap --report; data inline\nreset\n"
            "set terminal svg size 900,%d dynamic font 'sans,11' background '#ffffff'\n"
            "set output '%s.svg'\nset grid lc '#dddddd'\nset key outside top center horizontal\n",
            name, height, name);
  return fp;
}

static bool plot_share(const gap_ctx *g, const char *dir)
{
  outfile o;
  FILE *fp = open_script(dir, "share", 360, &o);
  if (!fp) return false;
  fputs("$D << EOD\n", fp);
  for (int c = 0; c < GAP_NREGIME; c++) {
    const gap_cell *cl = &g->cells[c];
    fprintf(fp, "%d \"%s\" %.5f %.5f %.5f\n", c, regime_label[c], 100 * cl->share,
            100 * (cl->lo == cl->lo ? cl->lo : cl->share), 100 * (cl->hi == cl->hi ? cl->hi : cl->share));
  }
  fputs("EOD\n", fp);
  for (int r = 0; r < GAP_NREGIME; r++)
    fprintf(fp, "set linetype %d lc rgb '%s'\n", r + 1, regime_color[r]);
  fputs("set ylabel 'share of squared current error (%)'\nset yrange [0:*]\n"
        "set xrange [-0.6:4.6]\nset boxwidth 0.6\nset style fill solid 0.7 noborder\nunset key\n"
        "plot $D using 1:3:($1 + 1):xtic(2) with boxes lc variable, "
        "$D using 1:3:4:5 with yerrorbars lc rgb '#000000' pt 0\n", fp);
  return out_close(&o) == 0;
}


/* Bin means of a trip's series over time: current and SOC, measured and
 * simulated before and after the selected effects.  A bin with no
 * measured sample (a logger fill) has NaN there, which breaks the line. */
static void trip_time_data(FILE *fp, const gap_trip *tr)
{
  double t0 = tr->time[0], T = tr->time[tr->n - 1] - t0;
  double w = T > 0 ? T / TRIP_PTS : 1;
  double sum[6] = { 0 };
  size_t cnt[6] = { 0 };
  size_t b = 0;
  fputs("$T << EOD\n", fp);
  for (size_t i = 0; i <= tr->n; i++) {
    size_t bi = i < tr->n ? (size_t)((tr->time[i] - t0) / w) : (size_t)-1;
    if (i < tr->n && bi >= TRIP_PTS) bi = TRIP_PTS - 1;   /* the last sample */
    if (bi != b && (cnt[1] || i == tr->n)) {
      fprintf(fp, "%.4f", ((double)b + 0.5) * w / 60);
      for (int k = 0; k < 6; k++)
        if (cnt[k]) fprintf(fp, " %.4f", sum[k] / (double)cnt[k]);
        else fputs(" NaN", fp);
      fputc('\n', fp);
      memset(sum, 0, sizeof sum);
      memset(cnt, 0, sizeof cnt);
    }
    if (i == tr->n) break;
    b = bi;
    double x[6] = { tr->im[i], tr->base.i[i], tr->fin.i[i],
                    tr->sm ? 100 * tr->sm[i] : NAN_D, 100 * tr->base.soc[i], 100 * tr->fin.soc[i] };
    for (int k = 0; k < 6; k++)
      if (x[k] == x[k]) {
        sum[k] += x[k];
        cnt[k]++;
      }
  }
  fputs("EOD\n", fp);
}

/* The residual before and after, over the trip's distance: bin means,
 * each bin with its most common regime.  Returns the largest |mean|. */
static double trip_dist_data(FILE *fp, const gap_trip *tr, double *wkm)
{
  double km = tr->dist[tr->n - 1] / 1000, w = km > 0 ? km / DIST_PTS : 1, ymax = 1;
  double s0 = 0, s1 = 0, b0 = 0, last = 0;
  size_t n = 0, cnt[GAP_NREGIME] = { 0 };
  *wkm = w;
  fputs("$R << EOD\n", fp);
  for (size_t i = 0; i <= tr->n; i++) {
    double d = i < tr->n ? tr->dist[i] / 1000 : INF_D;
    if (d - b0 >= w && n > 0) {
      int best = 0;
      for (int r = 1; r < GAP_NREGIME; r++)
        if (cnt[r] > cnt[best]) best = r;
      double m0 = s0 / (double)n, m1 = s1 / (double)n;
      if (fabs(m0) > ymax) ymax = fabs(m0);
      if (fabs(m1) > ymax) ymax = fabs(m1);
      /* a blank line breaks the lines across bins with no measured sample */
      if (b0 - last > 1.5 * w) fputc('\n', fp);
      last = b0;
      fprintf(fp, "%.4f %.4f %.4f %d\n", b0 + w / 2, m0, m1, best + 1);
      s0 = s1 = 0;
      n = 0;
      memset(cnt, 0, sizeof cnt);
      b0 = floor(d / w) * w;
    }
    if (i == tr->n) break;
    double r0 = tr->im[i] - tr->base.i[i], r1 = tr->im[i] - tr->fin.i[i];
    if (r0 != r0 || r1 != r1) continue;
    s0 += r0;
    s1 += r1;
    n++;
    cnt[tr->regime[i]]++;
  }
  fputs("EOD\n", fp);
  return ymax;
}

static const char *const series3 =
  "with lines lc rgb '#000000' lw 1.2 title 'measured', "
  "$T using 1:%d with lines lc rgb '#e6550d' title 'simulated, baseline', "
  "$T using 1:%d with lines lc rgb '#3182bd' title 'simulated, with selected effects'\n";

/* trip-NNN.gp: the three panels of trip t. */
static bool trip_script(const gap_ctx *g, size_t t, const char *dir, const char *name)
{
  const gap_trip *tr = &g->tr[t];
  outfile o;
  FILE *fp = open_script(dir, name, 860, &o);
  if (!fp) return false;
  trip_time_data(fp, tr);
  double w, ymax = trip_dist_data(fp, tr, &w);
  for (int r = 0; r < GAP_NREGIME; r++)
    fprintf(fp, "set linetype %d lc rgb '%s'\n", r + 1, regime_color[r]);
  /* the trip's name is data: quoted for gnuplot, and no enhanced-text markup */
  char *lab = xmalloc(strlen(tr->path) + 64);
  sprintf(lab, "trip %zu: %s", t + 1, tr->path);
  fputs("set multiplot layout 3,1 title ", fp);
  gp_quote(fp, lab);
  free(lab);
  fputs(" noenhanced\n", fp);
  fputs("set autoscale xfix\nset xlabel 'time (min)'\nset ylabel 'battery current (A, + discharge)'\n"
        "plot $T using 1:2 ", fp);
  fprintf(fp, series3, 3, 4);
  fputs("set ylabel 'SOC (%)'\nplot $T using 1:5 ", fp);
  fprintf(fp, series3, 6, 7);
  fprintf(fp, "set xlabel 'distance (km)'\nset ylabel 'measured - simulated current (A)'\n"
          "set xrange [0:%.4f]\nset yrange [%.3f:%.3f]\n"
          "set style fill transparent solid 0.25 noborder\nplot ",
          tr->dist[tr->n - 1] / 1000 > 0 ? tr->dist[tr->n - 1] / 1000 : 1, -1.1 * ymax, 1.1 * ymax);
  for (int r = 0; r < GAP_NREGIME; r++)
    fprintf(fp, "$R using ($4 == %d ? $1 : 1/0):(0):($1 - %.5f):($1 + %.5f):(%.3f):(%.3f) "
            "with boxxyerror lt %d title '%s', ", r + 1, w / 2, w / 2, -1.1 * ymax, 1.1 * ymax,
            r + 1, regime_label[r]);
  fputs("$R using 1:2 with lines lc rgb '#000000' lw 1 title 'residual, baseline', "
        "$R using 1:3 with lines lc rgb '#3182bd' lw 1 title 'residual, with selected effects'\n"
        "unset multiplot\n", fp);
  return out_close(&o) == 0;
}

static void trip_name(char *buf, size_t n, size_t t)
{
  snprintf(buf, n, "trip-%03zu", t + 1);
}

/* All the scripts, then one gnuplot over them. */
static bool plot_all(const gap_ctx *g, const char *dir)
{
  size_t n = g->ntr + 1;
  char **names = xcalloc(n, sizeof *names);
  bool ok = true;
  names[0] = xmalloc(8);
  strcpy(names[0], "share");
  ok = plot_share(g, dir);
  for (size_t t = 0; ok && t < g->ntr; t++) {
    names[t + 1] = xmalloc(32);
    trip_name(names[t + 1], 32, t);
    ok = trip_script(g, t, dir, names[t + 1]);
  }
  if (ok) ok = run_gnuplot(dir, names, n);
  for (size_t k = 0; k < n; k++) free(names[k]);
  free(names);
  return ok;
}

static void html_escape(FILE *fp, const char *s)
{
  for (; *s; s++) {
    if (*s == '<') fputs("&lt;", fp);
    else if (*s == '>') fputs("&gt;", fp);
    else if (*s == '&') fputs("&amp;", fp);
    else fputc(*s, fp);
  }
}

/* Copies DIR/NAME.svg into fp without its XML prolog and doctype. */
static bool inline_svg(FILE *fp, const char *dir, const char *name)
{
  char buf[256];
  snprintf(buf, sizeof buf, "%s.svg", name);
  char *p = path_in(dir, buf), msg[FCLC_IO_MSG];
  size_t n;
  char *s = fclc_read_file(p, &n, msg, sizeof msg);
  if (!s) {
    diag_error(NULL, 0, "%s", msg);
    free(p);
    return false;
  }
  const char *start = strstr(s, "<svg");
  if (!start) {
    diag_error(p, 0, "not an SVG file");
    free(s);
    free(p);
    return false;
  }
  fputs(start, fp);
  free(s);
  free(p);
  return true;
}

static void fmt(FILE *fp, const char *f, double x)
{
  if (isfinite(x)) fprintf(fp, f, x);
  else fputs("&ndash;", fp);
}

static void write_html(const gap_ctx *g, const char *dir, FILE *fp, bool *ok)
{
  fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
        "<title>evsim gap report</title>\n<style>\n"
        "body{font-family:sans-serif;max-width:960px;margin:2em auto;color:#222}\n"
        "table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{padding:.2em .6em;"
        "border-bottom:1px solid #ddd;text-align:right}th{background:#f4f4f4}"
        "td:first-child,th:first-child{text-align:left}\n.sel{font-weight:bold;color:#08519c}\n"
        "svg{max-width:100%;height:auto}\n</style></head><body>\n", fp);
  fputs("<h1>Where the simulation departs from the log</h1>\n<p>", fp);
  fprintf(fp, "%zu trip(s), held out: %s; regeneration: %s. Residual = measured &minus; "
          "simulated; positive means the car used more than the model says.</p>\n",
          g->ntr, g->fold_mode, ev_regen_name(g->m->regen));
  fputs("<table><tr><th></th><th>current RMSE (A)</th><th>energy error (%)</th>"
        "<th>SOC end error (pp)</th></tr>\n", fp);
  const gap_summary *s[2] = { &g->sum0, &g->sum1 };
  const char *lab[2] = { "baseline", "with selected effects" };
  for (int k = 0; k < 2; k++) {
    fprintf(fp, "<tr><td>%s</td><td>", lab[k]);
    fmt(fp, "%.3f", s[k]->rmse);
    fputs("</td><td>", fp);
    fmt(fp, "%+.2f", s[k]->energy_pct);
    fputs("</td><td>", fp);
    fmt(fp, "%+.2f", s[k]->soc_end_pp);
    fputs("</td></tr>\n", fp);
  }
  fputs("</table>\n", fp);
  fputs("<table><tr><th>trip</th><th>role</th><th>duration (min)</th><th>distance (km)</th>"
        "<th>current RMSE (A)</th><th>with effects</th><th>energy error (%)</th>"
        "<th>with effects</th><th>SOC end error (pp)</th><th>with effects</th></tr>\n", fp);
  for (size_t t = 0; t < g->ntr; t++) {
    const gap_trip *tr = &g->tr[t];
    char name[32];
    trip_name(name, sizeof name, t);
    fprintf(fp, "<tr><td><a href=\"#%s\">%zu</a> ", name, t + 1);
    html_escape(fp, tr->path);
    fprintf(fp, "</td><td>%s</td><td>%.1f</td><td>%.2f</td><td>",
            tr->is_train ? "train" : strcmp(g->fold_mode, "blocks") == 0 ? "blocks" : "held out",
            (tr->time[tr->n - 1] - tr->time[0]) / 60, tr->dist[tr->n - 1] / 1000);
    const double v[6] = { tr->sum[0].rmse, tr->sum[1].rmse, tr->sum[0].energy_pct,
                          tr->sum[1].energy_pct, tr->sum[0].soc_end_pp, tr->sum[1].soc_end_pp };
    for (int k = 0; k < 6; k++) {
      if (k) fputs("</td><td>", fp);
      fmt(fp, k < 2 ? "%.3f" : "%+.2f", v[k]);
    }
    fputs("</td></tr>\n", fp);
  }
  fputs("</table>\n", fp);
  const gap_accessory *ac = &g->acc;
  fputs("<p><b>Accessory load</b>: ", fp);
  html_escape(fp, ac->verdict);
  fputs(" (", fp);
  html_escape(fp, ac->why);
  fputs("); ", fp);
  fmt(fp, "%.3f", ac->kwh);
  fputs(" &plusmn; ", fp);
  fmt(fp, "%.3f", ac->sd_kwh > ac->fold_sd_kwh ? ac->sd_kwh : ac->fold_sd_kwh);
  fputs(" kWh over the measured samples; the power balance given the logged drive: ", fp);
  fmt(fp, "%.3f", ac->balance_kwh);
  fputs(" kWh.</p>\n", fp);
  for (int k = 0; k < g->nundone; k++) {
    fputs("<p><b>Note</b>: ", fp);
    html_escape(fp, g->undone[k]);
    fputs(".</p>\n", fp);
  }
  fputs("<h2>Error share by regime</h2>\n", fp);
  *ok &= inline_svg(fp, dir, "share");
  fputs("<table><tr><th>regime</th><th>share</th><th>95% CI</th><th>bias (A)</th>"
        "<th>samples</th><th>energy error (kWh)</th></tr>\n", fp);
  for (int c = 0; c < GAP_NREGIME; c++) {
    const gap_cell *cl = &g->cells[c];
    fprintf(fp, "<tr><td>%s</td><td>%.1f %%</td><td>%.1f&ndash;%.1f %%</td><td>", cl->name,
            100 * cl->share, 100 * cl->lo, 100 * cl->hi);
    fmt(fp, "%+.2f", cl->bias);
    fprintf(fp, "</td><td>%zu</td><td>%+.3f</td></tr>\n", cl->n, cl->energy_kwh);
  }
  fputs("</table>\n<h2>Error share by bin</h2>\n<table><tr><th>variable</th><th>bin</th>"
        "<th>share</th><th>95% CI</th><th>bias (A)</th><th>samples</th>"
        "<th>energy error (kWh)</th></tr>\n", fp);
  for (int c = GAP_NREGIME; c < g->ncell; c++) {
    const gap_cell *cl = &g->cells[c];
    if (cl->n == 0) continue;
    fprintf(fp, "<tr><td>%s</td><td>", cl->group);
    html_escape(fp, cl->name);
    fprintf(fp, "</td><td>%.1f %%</td><td>%.1f&ndash;%.1f %%</td><td>", 100 * cl->share,
            100 * cl->lo, 100 * cl->hi);
    fmt(fp, "%+.2f", cl->bias);
    fprintf(fp, "</td><td>%zu</td><td>%+.3f</td></tr>\n", cl->n, cl->energy_kwh);
  }
  fputs("</table>\n<h2>Worst segments</h2>\n<table><tr><th>trip</th><th>from (s)</th>"
        "<th>to (s)</th><th>distance (km)</th><th>mean residual (A)</th></tr>\n", fp);
  for (size_t j = 0; j < g->nseg; j++) {
    const gap_seg *sg = &g->seg[j];
    fputs("<tr><td>", fp);
    html_escape(fp, g->tr[sg->trip].path);
    fprintf(fp, "</td><td>%.1f</td><td>%.1f</td><td>%.2f</td><td>%+.2f</td></tr>\n", sg->t0,
            sg->t1, sg->km, sg->mean);
  }
  fputs("</table>\n<h2>Which effect, and how far it gets</h2>\n<table><tr><th>effect</th>"
        "<th>parameters &plusmn; sd</th><th>held-out RMSE before</th><th>after</th>"
        "<th>shrink</th><th>&Delta;BIC</th><th>energy (kWh)</th></tr>\n", fp);
  for (int k = 0; k < GAP_EFFECT_COUNT; k++) {
    const gap_result *r = &g->res[g->rank[k]];
    if (!r->fitted) continue;
    const gap_effect_info *ei = &gap_effects[r->effect];
    fprintf(fp, "<tr%s><td>%s%s</td><td>", r->selected ? " class=\"sel\"" : "", ei->name,
            r->selected ? " (selected)" : "");
    for (int j = 0; j < ei->nparam; j++) {
      fprintf(fp, "%s%s", j ? ", " : "", ei->pname[j]);
      if (!isfinite(r->par[j])) fputs(" not identifiable", fp);
      else if (!isfinite(r->sd[j])) fprintf(fp, " = %.4g (not identifiable)", r->par[j]);
      else fprintf(fp, " = %.4g &plusmn; %.2g", r->par[j], r->sd[j]);
    }
    fputs("</td><td>", fp);
    fmt(fp, "%.3f", r->ho_rmse[0]);
    fputs("</td><td>", fp);
    fmt(fp, "%.3f", r->ho_rmse[1]);
    fputs("</td><td>", fp);
    fmt(fp, "%.1f %%", r->ho_rmse[0] > 0 ? 100 * (r->ho_rmse[0] - r->ho_rmse[1]) / r->ho_rmse[0] : NAN_D);
    fputs("</td><td>", fp);
    fmt(fp, "%.1f", r->dbic);
    fputs("</td><td>", fp);
    fmt(fp, "%+.3f", r->energy_kwh);
    fputs("</td></tr>\n", fp);
  }
  fputs("</table>\n<h2>Each trip: current, SOC and the residual over distance</h2>\n"
        "<p>Bin means over the whole trip; the residual's background is shaded by the "
        "regime most of each bin is in.</p>\n", fp);
  for (size_t t = 0; t < g->ntr; t++) {
    char name[32];
    trip_name(name, sizeof name, t);
    fprintf(fp, "<h3 id=\"%s\">%zu ", name, t + 1);
    html_escape(fp, g->tr[t].path);
    fputs("</h3>\n", fp);
    *ok &= inline_svg(fp, dir, name);
  }
  fputs("<p>Made by <code>evsim gap --report</code>; plots by gnuplot, scripts beside this "
        "page.</p>\n</body></html>\n", fp);
}

/* Draws the report into dir, a fresh directory of the command's output
 * set (fclc/fileio.h): it lands as the --report DIR, together with --json,
 * only when every part of it is there, so a failure leaves DIR as it was. */
int gap_report(const gap_ctx *g, const char *dir)
{
  if (g->ntr == 0) return 1;
  bool ok = plot_all(g, dir);
  if (ok) {
    char *p = path_in(dir, "index.html");
    FILE *fp = fopen(p, "w");
    if (!fp) {
      diag_error(p, 0, "cannot write: %s", strerror(errno));
      ok = false;
    } else {
      write_html(g, dir, fp, &ok);
      if (fflush(fp) != 0 || ferror(fp)) {
        diag_error(p, 0, "cannot write: %s", strerror(errno));
        ok = false;
      }
      fclose(fp);
    }
    free(p);
  }
  return ok ? 0 : 1;
}
