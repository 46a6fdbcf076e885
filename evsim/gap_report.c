/* gap_report.c: `evsim gap --report DIR`, one self-contained HTML page.
 *
 * DIR/index.html holds the answers as tables and four plots drawn by
 * gnuplot (Debian's gnuplot-nox, SVG terminal) and inlined as <svg>, so
 * the page needs no other file:
 *   residual.svg  measured - simulated current over distance, the
 *                 background shaded by regime;
 *   share.svg     each regime's share of the squared error, 95 % CI;
 *   current.svg   measured vs simulated current (baseline and with the
 *                 selected effects) around the worst segment;
 *   soc.svg       measured vs simulated SOC over all trips, same models.
 * The gnuplot scripts carry their data inline (datablocks) and stay in DIR
 * beside the SVGs, so a plot can be redrawn or restyled by hand.  Data are
 * averaged into at most a few thousand points per plot.  gnuplot runs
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

enum { MAXPTS = 3000 };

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

/* Runs gnuplot on DIR/NAME.gp (written by the caller) with DIR as its
 * working directory and its output in DIR/NAME.log: fork and exec, no
 * shell, so a directory name is only ever a name.  True on success. */
static bool run_gnuplot(const char *dir, const char *name)
{
  char script[256], log[256];
  snprintf(script, sizeof script, "%s.gp", name);
  snprintf(log, sizeof log, "%s.log", name);
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    diag_error(NULL, 0, "--report: cannot start gnuplot: %s", strerror(errno));
    return false;
  }
  if (pid == 0) {
    int fd;
    if (chdir(dir) != 0 || (fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0666)) < 0) _exit(126);
    dup2(fd, 1);
    dup2(fd, 2);
    close(fd);
    execlp("gnuplot", "gnuplot", script, (char *)NULL);
    fprintf(stderr, "cannot run gnuplot: %s\n", strerror(errno));
    _exit(127);
  }
  int st;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) {
      diag_error(NULL, 0, "--report: waiting for gnuplot: %s", strerror(errno));
      return false;
    }
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    if (WIFEXITED(st) && WEXITSTATUS(st) == 127)
      diag_error(NULL, 0, "--report: cannot run gnuplot (is gnuplot-nox installed?)");
    else
      diag_error(NULL, 0, "--report: gnuplot failed on %s", script);
    show_log(dir, name);
    return false;
  }
  return true;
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

static FILE *open_script(const char *dir, const char *name, outfile *o)
{
  char buf[256];
  snprintf(buf, sizeof buf, "%s.gp", name);
  char *p = path_in(dir, buf);
  FILE *fp = out_open(o, p);
  free(p);
  if (fp)
    fprintf(fp, "# %s.gp: written by evsim gap --report; data inline\n"
            "set terminal svg size 900,360 dynamic font 'sans,11' background '#ffffff'\n"
            "set output '%s.svg'\nset grid lc '#dddddd'\nset key outside top center horizontal\n",
            name, name);
  return fp;
}

/* Residual over cumulative distance, averaged per distance bin; each bin
 * carries its most common regime. */
static bool plot_residual(const gap_ctx *g, const char *dir)
{
  double total = 0;
  for (size_t t = 0; t < g->ntr; t++) total += g->tr[t].dist[g->tr[t].n - 1] / 1000;
  double w = total > 0 ? total / MAXPTS : 1;
  outfile o;
  FILE *fp = open_script(dir, "residual", &o);
  if (!fp) return false;
  fputs("$D << EOD\n", fp);
  double off = 0, ymax = 1;
  for (size_t t = 0; t < g->ntr; t++) {
    const gap_trip *tr = &g->tr[t];
    double sum = 0;
    size_t n = 0, cnt[GAP_NREGIME] = { 0 };
    double b0 = 0;
    for (size_t i = 0; i <= tr->n; i++) {
      double km = i < tr->n ? tr->dist[i] / 1000 : INF_D;
      if (km - b0 >= w && n > 0) {
        int best = 0;
        for (int r = 1; r < GAP_NREGIME; r++)
          if (cnt[r] > cnt[best]) best = r;
        double mean = sum / (double)n;
        if (fabs(mean) > ymax) ymax = fabs(mean);
        fprintf(fp, "%.4f %.4f %d\n", off + b0 + w / 2, mean, best + 1);
        sum = 0;
        n = 0;
        memset(cnt, 0, sizeof cnt);
        b0 = km;
      }
      if (i == tr->n) break;
      double r = tr->im[i] - tr->base.i[i];
      if (r != r) continue;
      sum += r;
      n++;
      cnt[tr->regime[i]]++;
    }
    off += tr->dist[tr->n - 1] / 1000;
  }
  fputs("EOD\n", fp);
  for (int r = 0; r < GAP_NREGIME; r++)
    fprintf(fp, "set linetype %d lc rgb '%s'\n", r + 1, regime_color[r]);
  fprintf(fp, "set xlabel 'distance, all trips (km)'\nset ylabel 'measured - simulated current (A)'\n"
          "set xrange [0:%.4f]\nset yrange [%.3f:%.3f]\nset style fill transparent solid 0.25 noborder\n",
          off, -1.1 * ymax, 1.1 * ymax);
  fprintf(fp, "plot ");
  for (int r = 0; r < GAP_NREGIME; r++)
    fprintf(fp, "$D using ($3 == %d ? $1 : 1/0):(0):($1 - %.5f):($1 + %.5f):(%.3f):(%.3f) "
            "with boxxyerror lt %d title '%s', ", r + 1, w / 2, w / 2, -1.1 * ymax, 1.1 * ymax,
            r + 1, regime_label[r]);
  fputs("$D using 1:2 with lines lc rgb '#000000' lw 1 title 'residual (bin mean)'\n", fp);
  if (out_close(&o) != 0) return false;
  return run_gnuplot(dir, "residual");
}

static bool plot_share(const gap_ctx *g, const char *dir)
{
  outfile o;
  FILE *fp = open_script(dir, "share", &o);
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
  if (out_close(&o) != 0) return false;
  return run_gnuplot(dir, "share");
}

/* Current around the worst segment (at most 10 minutes of it). */
static bool plot_current(const gap_ctx *g, const char *dir)
{
  const gap_trip *tr = &g->tr[g->nseg ? g->seg[0].trip : 0];
  double t0 = g->nseg ? g->seg[0].t0 : tr->time[0];
  double t1 = g->nseg ? g->seg[0].t1 : tr->time[tr->n - 1];
  if (t1 - t0 > 600) {
    double mid = 0.5 * (t0 + t1);
    t0 = mid - 300;
    t1 = mid + 300;
  }
  t0 -= 30;
  t1 += 30;
  size_t n = 0;
  for (size_t i = 0; i < tr->n; i++) n += tr->time[i] >= t0 && tr->time[i] <= t1;
  size_t step = n / MAXPTS + 1;
  outfile o;
  FILE *fp = open_script(dir, "current", &o);
  if (!fp) return false;
  fputs("$D << EOD\n", fp);
  size_t k = 0;
  for (size_t i = 0; i < tr->n; i++) {
    if (tr->time[i] < t0 || tr->time[i] > t1) continue;
    if (k++ % step) continue;
    if (tr->im[i] != tr->im[i]) continue;
    fprintf(fp, "%.2f %.3f %.3f %.3f\n", tr->time[i], tr->im[i], tr->base.i[i], tr->fin.i[i]);
  }
  fputs("EOD\n", fp);
  /* the trip's name is data: quoted for gnuplot, and no enhanced-text markup */
  char *lab = xmalloc(strlen(tr->path) + 32);
  sprintf(lab, "time in %s (s)", tr->path);
  fputs("set xlabel ", fp);
  gp_quote(fp, lab);
  free(lab);
  fputs(" noenhanced\nset ylabel 'battery current (A, + discharge)'\n"
        "plot $D using 1:2 with lines lc rgb '#000000' lw 1.2 title 'measured', "
        "$D using 1:3 with lines lc rgb '#e6550d' title 'simulated, baseline', "
        "$D using 1:4 with lines lc rgb '#3182bd' title 'simulated, with selected effects'\n", fp);
  if (out_close(&o) != 0) return false;
  return run_gnuplot(dir, "current");
}

static bool plot_soc(const gap_ctx *g, const char *dir)
{
  size_t total = 0;
  for (size_t t = 0; t < g->ntr; t++) total += g->tr[t].n;
  size_t step = total / MAXPTS + 1, k = 0;
  outfile o;
  FILE *fp = open_script(dir, "soc", &o);
  if (!fp) return false;
  fputs("$D << EOD\n", fp);
  double off = 0;
  for (size_t t = 0; t < g->ntr; t++) {
    const gap_trip *tr = &g->tr[t];
    for (size_t i = 0; i < tr->n; i++) {
      if (k++ % step) continue;
      double m = tr->sm && tr->sm[i] == tr->sm[i] ? 100 * tr->sm[i] : NAN_D;
      if (m == m) fprintf(fp, "%.2f %.4f %.4f %.4f\n", (off + tr->time[i] - tr->time[0]) / 60, m,
                          100 * tr->base.soc[i], 100 * tr->fin.soc[i]);
      else fprintf(fp, "%.2f NaN %.4f %.4f\n", (off + tr->time[i] - tr->time[0]) / 60,
                   100 * tr->base.soc[i], 100 * tr->fin.soc[i]);
    }
    fputs("\n", fp);   /* a blank line breaks the lines between trips */
    off += tr->time[tr->n - 1] - tr->time[0];
  }
  fputs("EOD\n", fp);
  fputs("set xlabel 'time, all trips back to back (min)'\nset ylabel 'SOC (%)'\n"
        "plot $D using 1:2 with lines lc rgb '#000000' lw 1.2 title 'measured', "
        "$D using 1:3 with lines lc rgb '#e6550d' title 'simulated, baseline', "
        "$D using 1:4 with lines lc rgb '#3182bd' title 'simulated, with selected effects'\n", fp);
  if (out_close(&o) != 0) return false;
  return run_gnuplot(dir, "soc");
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
  if (g->ntr > 1) {
    fputs("<table><tr><th>trip</th><th>role</th><th>current RMSE (A)</th><th>with effects</th>"
          "<th>energy error (%)</th><th>with effects</th></tr>\n", fp);
    for (size_t t = 0; t < g->ntr; t++) {
      const gap_trip *tr = &g->tr[t];
      fputs("<tr><td>", fp);
      html_escape(fp, tr->path);
      fprintf(fp, "</td><td>%s</td><td>", tr->is_train ? "train" : "held out");
      fmt(fp, "%.3f", tr->sum[0].rmse);
      fputs("</td><td>", fp);
      fmt(fp, "%.3f", tr->sum[1].rmse);
      fputs("</td><td>", fp);
      fmt(fp, "%+.2f", tr->sum[0].energy_pct);
      fputs("</td><td>", fp);
      fmt(fp, "%+.2f", tr->sum[1].energy_pct);
      fputs("</td></tr>\n", fp);
    }
    fputs("</table>\n", fp);
  }
  fputs("<h2>Residual over distance</h2>\n", fp);
  *ok &= inline_svg(fp, dir, "residual");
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
  fputs("</table>\n<h2>Current around the worst segment</h2>\n", fp);
  *ok &= inline_svg(fp, dir, "current");
  fputs("<h2>SOC</h2>\n", fp);
  *ok &= inline_svg(fp, dir, "soc");
  fputs("<p>Made by <code>evsim gap --report</code>; plots by gnuplot, scripts beside this "
        "page.</p>\n</body></html>\n", fp);
}

/* Draws the report into dir, a fresh directory of the command's output
 * set (fclc/fileio.h): it lands as the --report DIR, together with --json,
 * only when every part of it is there, so a failure leaves DIR as it was. */
int gap_report(const gap_ctx *g, const char *dir)
{
  if (g->ntr == 0) return 1;
  bool ok = plot_residual(g, dir) && plot_share(g, dir) && plot_current(g, dir) &&
            plot_soc(g, dir);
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
