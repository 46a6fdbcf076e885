/* trip.c: trip logs (CSV with a header row) to the canonical channels.
 *
 * The CSV syntax is libcsv's; this file decides what the fields mean.  A
 * log is mapped onto the channels of TRIP_CHANNELS by a map, one entry per
 * channel, each a sum of terms `[-]COLUMN[*k]` or a constant:
 *
 *   speed_kmh=Velocity [km/h],current_a=-Battery Current [A],
 *   aux_w=Heating Power CAN [kW]*1000+AirCon Power [kW]*1000
 *
 * The canonical format maps every channel to the column of the same name;
 * `--format tum-i3` has its own map (below) and `--map` entries override
 * either one (an empty right-hand side drops a channel).  Column names in a
 * map are matched against the header longest-first, so names that contain
 * '+', '-' or '*' (the TUM logs have "Coolant Volume Flow +500 [l/h]") still
 * work; a name containing ',' cannot be mapped.
 *
 * Header cells are trimmed, a run of ']' is folded to one (some TUM trips
 * write "Velocity [km/h]]]") and a header that is not UTF-8 is read as
 * latin-1 (the TUM logs' degree signs), so maps are written in UTF-8.
 *
 * Every field a channel uses must be a finite number, except that an empty
 * field of a measured-only channel (current, voltage, SOC, ambient) means
 * "not measured here": the TUM winter logs end with up to 1625 rows of
 * blank SoC.  Time must increase strictly, with no step longer than
 * --max-gap.  Each problem is reported as `file:line: error:` with the
 * column named, up to a cap, and the log is rejected as a whole.
 *
 * The file is fed to libcsv one physical line at a time so that every
 * record knows the line it started on; a line ends at LF, CR LF or a lone
 * CR (line_reader), and a NUL byte is an error, not the end of a field.
 */
#include "evsim.h"
#include "libfclc.h"
#include "lint.h"

#include <csv.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const channel_name[CH_COUNT] = {
#define X(e, name, kind, lo, hi, unit) name,
    TRIP_CHANNELS(X)
#undef X
};

const channel_kind channel_kinds[CH_COUNT] = {
#define X(e, name, kind, lo, hi, unit) CHK_##kind,
    TRIP_CHANNELS(X)
#undef X
};

static const struct {
  double lo, hi;
  const char *unit;
} channel_range[CH_COUNT] = {
#define X(e, name, kind, lo, hi, unit) {lo, hi, unit},
    TRIP_CHANNELS(X)
#undef X
};

static const char *const format_name[FMT_COUNT] = {
#define X(e, name) name,
    TRIP_FORMATS(X)
#undef X
};

/* The TUM BMW i3 logs (../shared/data/tum-bmw-i3/SOURCE.txt): their current
 * is negative when discharging, so it is flipped; the accessory load is the
 * heating plus the A/C compressor power, both logged in kW.  "SoC [%]" is
 * the battery's own SOC, not the displayed one; the motor torque is as
 * logged (+ traction, - regeneration). */
static const char tum_i3_map[] =
    "time_s=Time [s],speed_kmh=Velocity [km/h],elevation_m=Elevation [m],"
    "current_a=-Battery Current [A],voltage_v=Battery Voltage [V],soc_pct=SoC [%],"
    "ambient_c=Ambient Temperature [\xc2\xb0" "C],motor_torque_nm=Motor Torque [Nm],"
    "battery_c=Battery Temperature [\xc2\xb0" "C],"
    "aux_w=Heating Power CAN [kW]*1000+AirCon Power [kW]*1000";

/* FASTSim's drive cycles (its resources/cycles, a CSV each; Cycle.from_file): time
 * in s, speed in m/s, grade as rise over run, the columns named cycSecs,
 * cycMps, cycGrade (cycRoadType unused), or time_s, mps, grade in its newer
 * files.  A cycle without a grade is flat, as in FASTSim.  The rows are
 * then booked as FASTSim books its steps (sig_steps). */
static const char fastsim_map[] = "time_s=cycSecs,speed_kmh=cycMps*3.6,grade_pct=cycGrade*100";
static const char fastsim_map_new[] = "time_s=time_s,speed_kmh=mps*3.6,grade_pct=grade*100";

/* The i3's other heating channels, where a log has them (the summer logs
 * mostly do not): the candidates of the accessory channel besides the CAN
 * one, which carries ~1 s pulses of 5.5 kW that the battery never
 * delivers (README: evsim lint). */
static const trip_extra tum_i3_extra[] = {
    {"heat_lin_w", "Heating Power LIN [W]"},
    {"heater_v", "Heater Voltage [V]"},
    {"heater_a", "Heater Current [A]"},
    {"aircon_w", "AirCon Power [kW]*1000"},
};
enum { TUM_I3_NEXTRA = sizeof tum_i3_extra / sizeof tum_i3_extra[0] };

bool trip_format_parse(const char *s, trip_format *out) {
  for (int f = 0; f < FMT_COUNT; f++)
    if (strcmp(s, format_name[f]) == 0) {
      *out = (trip_format)f;
      return true;
    }
  return false;
}

const char *trip_format_hint(const char *s) {
  static char hint[64];
  fclc_hint h = {s, NULL, 0};
  for (int f = 0; f < FMT_COUNT; f++)
    fclc_hint_try(&h, format_name[f]);
  if (!h.best)
    return "";
  snprintf(hint, sizeof hint, "; did you mean '%s'?", h.best);
  return hint;
}

enum { MAX_TERMS = 8 };

typedef struct {
  int col;       /* header column, or -1 for a constant */
  double coef;
} term;

typedef struct {
  term t[MAX_TERMS];
  int nt;        /* 0: channel absent */
} chan_map;

/* What the reader fills: the channels, then the extra columns. */
enum { NTARGET = CH_COUNT + TRIP_EXTRA_MAX };

/* Field state of the current row. */
typedef enum { F_UNSET, F_OK, F_EMPTY, F_BAD } fstate;

typedef struct {
  const char *path;
  const trip_options *opt;
  trip *t;
  size_t cap;
  /* header */
  bool in_header;
  char **hdr;
  int nhdr, hdr_cap;
  bool hdr_latin1;
  /* map */
  chan_map map[NTARGET];
  const char *aux_expr; /* aux_w's expression as mapped (for messages)   */
  size_t aux_expr_len;
  int nx;               /* extras asked for: targets CH_COUNT .. + nx     */
  /* per channel, the columns the format's map names that the log lacks
   * (its terms left out; all of them: the channel absent), and whether
   * --map set the channel itself */
  char fmt_missing[CH_COUNT][160];
  bool user_mapped[CH_COUNT];
  const char *xname[TRIP_EXTRA_MAX];
  bool xoptional[TRIP_EXTRA_MAX];
  int xslot[TRIP_EXTRA_MAX]; /* index in t->extra, -1: left out           */
  bool *used;    /* per header column: some channel reads it */
  /* current row */
  long line, row_line;
  int field;
  /* the line being parsed (for the columns of messages), its length
   * without the line end, the bytes of a byte-order mark taken off its
   * start, and the delimiter */
  const char *buf;
  size_t buf_len;
  int bom;
  char delim;
  double *val;
  fstate *st;
  char **bad;    /* text of unparsable fields, for the message */
  double prev_time;
  bool failed;
  bool header_bad; /* the header did not resolve: rows are not read */
  int errors0;     /* diag_count() at the start: the cap is per log */
} reader;

/* ---- header ---------------------------------------------------------- */

static bool utf8_valid(const unsigned char *s, size_t n) {
  for (size_t i = 0; i < n;) {
    unsigned c = s[i];
    size_t k = c < 0x80 ? 0 : (c & 0xe0) == 0xc0 ? 1 : (c & 0xf0) == 0xe0 ? 2
               : (c & 0xf8) == 0xf0 ? 3 : 9;
    if (k == 9 || i + k >= n)
      return false;
    for (size_t j = 1; j <= k; j++)
      if ((s[i + j] & 0xc0) != 0x80)
        return false;
    i += k + 1;
  }
  return true;
}

/* Trimmed, ']'-folded, UTF-8 copy of one header cell. */
static char *header_cell(const unsigned char *s, size_t n, bool latin1) {
  char *o = xmalloc(2 * n + 1);
  size_t k = 0;
  while (n && (*s == ' ' || *s == '\t'))
    s++, n--;
  while (n && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
    n--;
  for (size_t i = 0; i < n; i++) {
    unsigned c = s[i];
    if (c == ']' && k && o[k - 1] == ']')
      continue;
    if (latin1 && c >= 0x80) {
      o[k++] = (char)(0xc0 | (c >> 6));
      o[k++] = (char)(0x80 | (c & 0x3f));
    } else {
      o[k++] = (char)c;
    }
  }
  o[k] = '\0';
  return o;
}

/* The column where field f of the row being read starts, or 0 when the
 * row began on an earlier line (a quoted line break): what a message
 * points at. */
static long field_col(const reader *r, int f) {
  long c;
  if (!r->buf || r->row_line != r->line)
    return 0;
  c = csv_field_col(r->buf, r->buf_len, r->delim, f);
  return c ? c + r->bom : 0;
}

static int find_column(const reader *r, const char *name, size_t len) {
  int found = -1;
  for (int i = 0; i < r->nhdr; i++)
    if (strlen(r->hdr[i]) == len && memcmp(r->hdr[i], name, len) == 0) {
      if (found >= 0) {
        diag_error_at(r->path, 1, field_col(r, i),
                      "column '%s' appears twice in the header (columns %d and %d)", r->hdr[i],
                      found + 1, i + 1);
        return -2;
      }
      found = i;
    }
  return found;
}

static const char *target_name(const reader *r, int c) {
  return c < CH_COUNT ? channel_name[c] : r->xname[c - CH_COUNT];
}

/* expr -> term { ('+' | '-') term }      term -> ['-'] (COLUMN | NUMBER) ['*' NUMBER]
 * into target c (a channel, or CH_COUNT + k for extra k).  `what` names
 * the map for messages.  With `optional`, a column the header lacks
 * leaves the target absent, quietly.  With `missing` (cap bytes), a column
 * the header lacks is a term left out, its name appended there. */
static bool parse_expr(reader *r, const char *what, int c, const char *s, size_t len,
                       bool optional, char *missing, size_t cap) {
  chan_map *m = &r->map[c];
  size_t p = 0;
  m->nt = 0;
  while (p < len && s[p] == ' ')
    p++;
  if (p == len)
    return true; /* "chan=": drop the channel */
  for (;;) {
    double sign = 1, k = 1;
    int col = -1;
    size_t best = 0;
    bool skip = false;
    while (p < len && s[p] == ' ')
      p++;
    if (p < len && (s[p] == '-' || s[p] == '+')) {
      sign = s[p] == '-' ? -1 : 1;
      p++;
    }
    /* longest header name at p that is followed by an operator or the end */
    for (int i = 0; i < r->nhdr; i++) {
      size_t hl = strlen(r->hdr[i]), q;
      if (hl == 0 || hl <= best || p + hl > len || memcmp(s + p, r->hdr[i], hl) != 0)
        continue;
      q = p + hl;
      while (q < len && s[q] == ' ')
        q++;
      if (q == len || s[q] == '+' || s[q] == '-' || s[q] == '*')
        best = hl, col = i;
    }
    if (col >= 0) {
      int again = find_column(r, r->hdr[col], best);
      if (again < 0)
        return false;
      p += best;
    } else {
      /* a constant term */
      char buf[64];
      size_t q = p;
      while (q < len && s[q] != '+' && s[q] != '*' && !(s[q] == '-' && q > p &&
             s[q - 1] != 'e' && s[q - 1] != 'E'))
        q++;
      if (missing && q > p && q - p < sizeof buf) {
        memcpy(buf, s + p, q - p);
        buf[q - p] = '\0';
        skip = !parse_double(buf, &k);
      } else if (missing && q > p) {
        skip = true;
      }
      if (skip) {
        size_t used = strlen(missing);
        if (used + 1 < cap)
          snprintf(missing + used, cap - used, "%s'%.*s'", used ? ", " : "", (int)(q - p),
                   s + p);
        k = 1;
      } else if (q - p == 0 || q - p >= sizeof buf) {
        if (optional) {
          m->nt = 0;
          return false;
        }
        diag_error_at(r->path, 1, 1, "%s: no column '%.*s' for '%s' in the header", what,
                      (int)(len - p), s + p, target_name(r, c));
        return false;
      }
      memcpy(buf, s + p, skip ? 0 : q - p);
      buf[skip ? 0 : q - p] = '\0';
      if (!skip && !parse_double(buf, &k)) {
        if (optional) {
          m->nt = 0;
          return false;
        }
        diag_error_at(r->path, 1, 1, "%s: no column '%s' for '%s' in the header", what, buf,
                      target_name(r, c));
        return false;
      }
      p = q;
    }
    while (p < len && s[p] == ' ')
      p++;
    if (p < len && s[p] == '*') {
      char buf[64];
      size_t q = ++p;
      double f;
      while (q < len && s[q] != '+' && !(s[q] == '-' && q > p && s[q - 1] != 'e' &&
             s[q - 1] != 'E'))
        q++;
      if (q - p == 0 || q - p >= sizeof buf) {
        diag_error_at(r->path, 1, 1, "%s: '%s': expected a number after '*'", what,
                      target_name(r, c));
        return false;
      }
      memcpy(buf, s + p, q - p);
      buf[q - p] = '\0';
      if (!parse_double(buf, &f)) {
        diag_error_at(r->path, 1, 1, "%s: '%s': scale '%s' is not a number", what,
                      target_name(r, c), buf);
        return false;
      }
      k *= f;
      p = q;
    }
    if (!skip) { /* (the term of a column the log lacks is left out) */
      if (m->nt == MAX_TERMS) {
        diag_error_at(r->path, 1, 1, "%s: '%s' has more than %d terms", what, target_name(r, c),
                      MAX_TERMS);
        return false;
      }
      m->t[m->nt].col = col;
      m->t[m->nt].coef = sign * k;
      m->nt++;
    }
    while (p < len && s[p] == ' ')
      p++;
    if (p == len)
      return true;
    if (s[p] != '+' && s[p] != '-') {
      diag_error_at(r->path, 1, 1, "%s: '%s': unexpected '%.*s'", what, target_name(r, c),
                    (int)(len - p), s + p);
      return false;
    }
    /* the sign of the next term is read as its unary sign */
  }
}

/* A format's map (`format`) leaves out the columns a log lacks, except
 * those of the channels every trip needs; the user's --map does not. */
static bool apply_map(reader *r, const char *what, const char *spec, bool format) {
  const char *s = spec;
  bool ok = true, seen[CH_COUNT] = {false};
  while (*s) {
    const char *end = strchr(s, ','), *eq;
    size_t n;
    int c;
    if (!end)
      end = s + strlen(s);
    eq = memchr(s, '=', (size_t)(end - s));
    if (!eq) {
      diag_error_at(r->path, 1, 1, "%s: '%.*s' is not CHANNEL=COLUMN", what, (int)(end - s), s);
      ok = false;
    } else {
      while (*s == ' ')
        s++;
      n = (size_t)(eq - s);
      while (n && s[n - 1] == ' ')
        n--;
      for (c = 0; c < CH_COUNT; c++)
        if (strlen(channel_name[c]) == n && memcmp(channel_name[c], s, n) == 0)
          break;
      if (c == CH_COUNT) {
        diag_error_at(r->path, 1, 1,
                      "%s: unknown channel '%.*s' (channels: time_s speed_kmh "
                      "grade_pct elevation_m current_a voltage_v soc_pct ambient_c motor_torque_nm "
                      "aux_w battery_c)",
                      what, (int)n, s);
        ok = false;
      } else if (seen[c]) {
        diag_error_at(r->path, 1, 1, "%s: channel '%s' is mapped twice", what, channel_name[c]);
        ok = false;
      } else if (!parse_expr(r, what, c, eq + 1, (size_t)(end - eq - 1), false,
                             format && channel_kinds[c] != CHK_REQ ? r->fmt_missing[c] : NULL,
                             sizeof r->fmt_missing[c])) {
        ok = false;
      } else if (c == CH_AUX) {
        r->aux_expr = eq + 1;
        r->aux_expr_len = (size_t)(end - eq - 1);
      }
      if (c < CH_COUNT) {
        seen[c] = true;
        if (!format)
          r->user_mapped[c] = true;
      }
    }
    s = *end ? end + 1 : end;
  }
  return ok;
}

static const char *const aux_alt_name[TRIP_AUX_MAX - 1] = {
    "aux_alt_1", "aux_alt_2", "aux_alt_3", "aux_alt_4", "aux_alt_5", "aux_alt_6", "aux_alt_7"};

/* Extra column `name` = expr into the next target; false when a required
 * one does not resolve (after the message). */
static bool add_extra(reader *r, const char *what, const char *name, const char *expr,
                      bool optional) {
  int k = r->nx;
  if (k == TRIP_EXTRA_MAX) {
    diag_error_at(r->path, 1, 1, "%s: more than %d extra columns", what, TRIP_EXTRA_MAX);
    return false;
  }
  r->nx++;
  r->xname[k] = name;
  r->xoptional[k] = optional;
  r->xslot[k] = -1;
  if (!parse_expr(r, what, CH_COUNT + k, expr, strlen(expr), optional, NULL, 0)) {
    r->map[CH_COUNT + k].nt = 0;
    return optional;
  }
  if (r->map[CH_COUNT + k].nt == 0 && !optional) {
    diag_error_at(r->path, 1, 1, "%s: '%s' is empty", what, name);
    return false;
  }
  return true;
}

static bool resolve_header(reader *r) {
  bool ok = true;
  for (int c = 0; c < CH_COUNT; c++) {
    int col = find_column(r, channel_name[c], strlen(channel_name[c]));
    if (col == -2)
      ok = false;
    r->map[c].nt = 0;
    if (col >= 0 && r->opt->format == FMT_CANONICAL) {
      r->map[c].t[0].col = col;
      r->map[c].t[0].coef = 1;
      r->map[c].nt = 1;
    }
  }
  if (r->opt->format == FMT_TUM_I3)
    ok = apply_map(r, "--format tum-i3", tum_i3_map, true) && ok;
  if (r->opt->format == FMT_FASTSIM) {
    bool old = find_column(r, "cycSecs", 7) >= 0 || find_column(r, "time_s", 6) < 0;
    const char *grade = old ? "cycGrade" : "grade";
    ok = apply_map(r, "--format fastsim", old ? fastsim_map : fastsim_map_new, true) && ok;
    if (r->map[CH_GRADE].nt == 0 && find_column(r, grade, strlen(grade)) == -1) {
      r->fmt_missing[CH_GRADE][0] = '\0'; /* said here instead */
      ok = parse_expr(r, "--format fastsim", CH_GRADE, "0", 1, false, NULL, 0) && ok;
      diag_note(r->path, 1, "--format fastsim: the cycle has no '%s' column: flat, as in FASTSim",
                grade);
    }
  }
  if (r->opt->map)
    ok = apply_map(r, "--map", r->opt->map, false) && ok;
  /* the format's columns this log lacks, where --map did not say instead */
  for (int c = 0; c < CH_COUNT; c++) {
    if (!r->fmt_missing[c][0] || r->user_mapped[c])
      continue;
    r->t->fmt_missing[c] = xstrdup(r->fmt_missing[c]);
    if (c == CH_AUX && r->map[c].nt)
      continue; /* choose_aux says what stands in for it */
    diag_note(r->path, 1, "--format %s: the log has no %s: %s %s", format_name[r->opt->format],
              r->fmt_missing[c], channel_name[c],
              r->map[c].nt ? "is the sum of the format's other columns for it" : "is absent");
  }
  if (r->map[CH_AUX].nt && !r->aux_expr) {
    r->aux_expr = "aux_w";
    r->aux_expr_len = 5;
  }
  /* the extra columns: the format's own (optional), the command's, the
   * accessory channel's further candidates */
  if (r->opt->format == FMT_TUM_I3)
    for (int k = 0; k < TUM_I3_NEXTRA; k++)
      ok = add_extra(r, "--format tum-i3", tum_i3_extra[k].name, tum_i3_extra[k].expr, true) && ok;
  for (int k = 0; k < r->opt->nextra; k++)
    ok = add_extra(r, "extra column", r->opt->extra[k].name, r->opt->extra[k].expr, false) && ok;
  for (int k = 0; k < r->opt->naux_alt && k < TRIP_AUX_MAX - 1; k++)
    ok = add_extra(r, "--aux-alt", aux_alt_name[k], r->opt->aux_alt[k], false) && ok;
  if (!ok)
    return false;
  for (int c = 0; c < CH_COUNT; c++)
    if (channel_kinds[c] == CHK_REQ && r->map[c].nt == 0) {
      diag_error_at(r->path, 1, 1, "missing column '%s'", channel_name[c]);
      ok = false;
    }
  if (r->map[CH_GRADE].nt == 0 && r->map[CH_ELEV].nt == 0) {
    diag_error_at(r->path, 1, 1, "missing column 'grade_pct' or 'elevation_m'");
    ok = false;
  }
  if (r->map[CH_GRADE].nt && r->map[CH_ELEV].nt)
    r->map[CH_ELEV].nt = 0; /* a logged grade is better than one derived from GPS */
  r->used = xcalloc((size_t)r->nhdr, sizeof *r->used);
  for (int c = 0; c < CH_COUNT + r->nx; c++)
    for (int i = 0; i < r->map[c].nt; i++)
      if (r->map[c].t[i].col >= 0)
        r->used[r->map[c].t[i].col] = true;
  r->val = xcalloc((size_t)r->nhdr, sizeof *r->val);
  r->st = xcalloc((size_t)r->nhdr, sizeof *r->st);
  r->bad = xcalloc((size_t)r->nhdr, sizeof *r->bad);
  for (int c = 0; c < CH_COUNT; c++)
    if (r->map[c].nt)
      r->t->ch[c] = xmalloc(r->cap * sizeof(double));
  for (int k = 0; k < r->nx; k++)
    if (r->map[CH_COUNT + k].nt) {
      trip *t = r->t;
      r->xslot[k] = t->nextra;
      t->extra_name[t->nextra] = xstrdup(r->xname[k]);
      t->extra[t->nextra++] = xmalloc(r->cap * sizeof(double));
    }
  return ok;
}

/* ---- rows ------------------------------------------------------------ */

static void on_field(void *data, size_t len, void *ctx) {
  reader *r = ctx;
  const unsigned char *s = data;
  int f = r->field++;
  if (f == 0)
    r->row_line = r->line;
  if (r->in_header) {
    if (r->nhdr == r->hdr_cap) {
      r->hdr_cap = r->hdr_cap ? 2 * r->hdr_cap : 32;
      r->hdr = xrealloc(r->hdr, (size_t)r->hdr_cap * sizeof *r->hdr);
    }
    r->hdr[r->nhdr++] = header_cell(s ? s : (const unsigned char *)"", s ? len : 0,
                                    r->hdr_latin1);
    return;
  }
  if (r->header_bad || f >= r->nhdr || !r->used[f])
    return;
  if (!s || len == 0 || strspn((const char *)s, " \t\r") == len) {
    r->st[f] = F_EMPTY;
  } else if (parse_double((const char *)s, &r->val[f])) {
    r->st[f] = F_OK;
  } else {
    r->st[f] = F_BAD;
    free(r->bad[f]);
    r->bad[f] = xstrdup((const char *)s);
  }
}

static void grow(reader *r) {
  trip *t = r->t;
  r->cap *= 2;
  for (int c = 0; c < CH_COUNT; c++)
    if (t->ch[c])
      t->ch[c] = xrealloc(t->ch[c], r->cap * sizeof(double));
  for (int k = 0; k < t->nextra; k++)
    t->extra[k] = xrealloc(t->extra[k], r->cap * sizeof(double));
  t->line = xrealloc(t->line, r->cap * sizeof *t->line);
}

/* Column name of target c for messages: the log's own name when mapped. */
static const char *col_label(const reader *r, int c, int col) {
  return col >= 0 ? r->hdr[col] : target_name(r, c);
}

static void row_error(reader *r, long col, const char *fmt, const char *a, const char *b) {
  diag_error_at(r->path, r->row_line, col, fmt, a, b);
  r->failed = true;
}

static void on_row(int term_char, void *ctx) {
  reader *r = ctx;
  trip *t = r->t;
  double v[NTARGET];
  bool row_ok = true;
  (void)term_char;
  if (r->field == 0)
    r->row_line = r->line;
  if (r->in_header) {
    /* resolved here, not after csv_parse returns: one chunk of input may
     * hold the header and rows too */
    r->in_header = false;
    r->field = 0;
    if (!resolve_header(r))
      r->header_bad = true;
    return;
  }
  if (r->header_bad || diag_count() - r->errors0 > DIAG_MAX_ERRORS) {
    r->field = 0;
    return;
  }
  if (r->field != r->nhdr) {
    char a[32], b[32];
    snprintf(a, sizeof a, "%d", r->field);
    snprintf(b, sizeof b, "%d", r->nhdr);
    row_error(r, r->field > r->nhdr ? field_col(r, r->nhdr) : (long)r->buf_len + 1 + r->bom,
              "row has %s fields, the header has %s", a, b);
    row_ok = false;
  }
  for (int c = 0; c < CH_COUNT + r->nx && row_ok; c++) {
    const chan_map *m = &r->map[c];
    bool may_be_empty = c >= CH_COUNT || channel_kinds[c] == CHK_MEAS;
    double sum = 0;
    bool empty = false;
    if (!m->nt)
      continue;
    for (int i = 0; i < m->nt; i++) {
      int col = m->t[i].col;
      if (col < 0) {
        sum += m->t[i].coef;
      } else if (col >= r->field || r->st[col] == F_EMPTY || r->st[col] == F_UNSET) {
        empty = true;
        if (!may_be_empty) {
          row_error(r, field_col(r, col), "column '%s' is empty%s", col_label(r, c, col), "");
          row_ok = false;
        }
      } else if (r->st[col] == F_BAD) {
        char why[160];
        snprintf(why, sizeof why, "column '%%s' %s: '%%s'", not_number_why(r->bad[col]));
        row_error(r, field_col(r, col), why, col_label(r, c, col),
                  r->bad[col]);
        row_ok = false;
      } else {
        sum += m->t[i].coef * r->val[col];
      }
    }
    v[c] = empty ? NAN_D : sum;
  }
  for (int i = 0; i < r->nhdr; i++)
    r->st[i] = F_UNSET;
  r->field = 0;
  if (!row_ok)
    return;

  /* range checks: what no log can mean */
  {
    char a[64], b[64];
    double time = v[CH_TIME];
    if (t->n > 0 && !(time > r->prev_time)) {
      snprintf(a, sizeof a, "%g", time);
      snprintf(b, sizeof b, "%g", r->prev_time);
      row_error(r, field_col(r, r->map[CH_TIME].t[0].col), "time_s does not increase (%s after %s)",
                a, b);
      row_ok = false;
    } else if (t->n > 0 && time - r->prev_time > r->opt->max_gap_s) {
      snprintf(a, sizeof a, "%g", time - r->prev_time);
      snprintf(b, sizeof b, "%g", r->opt->max_gap_s);
      row_error(r, field_col(r, r->map[CH_TIME].t[0].col),
                "gap of %s s in time_s (more than --max-gap %s s)", a, b);
      row_ok = false;
    }
    r->prev_time = time;
    for (int c = 0; c < CH_COUNT; c++) {
      double x = v[c], lo = channel_range[c].lo, hi = channel_range[c].hi;
      if (!r->map[c].nt || isnan(x) || (x >= lo && x <= hi))
        continue;
      const chan_map *m = &r->map[c];
      snprintf(a, sizeof a, "%g", x);
      if (m->nt == 1 && m->t[0].coef == 1)
        diag_error_at(r->path, r->row_line, field_col(r, m->t[0].col),
                      "column '%s' out of range [%g, %g] %s: %s", col_label(r, c, m->t[0].col), lo,
                      hi, channel_range[c].unit, a);
      else if (m->nt == 1) /* scaled by a map: say from what */
        diag_error_at(r->path, r->row_line, field_col(r, m->t[0].col),
                      "%s out of range [%g, %g] %s: %s (column '%s' x %g)", channel_name[c], lo, hi,
                      channel_range[c].unit, a, col_label(r, c, m->t[0].col), m->t[0].coef);
      else
        diag_error_at(r->path, r->row_line, field_col(r, m->t[0].col),
                      "%s out of range [%g, %g] %s: %s (the sum of %d terms, from column '%s')",
                      channel_name[c], lo, hi, channel_range[c].unit, a, m->nt,
                      col_label(r, c, m->t[0].col));
      r->failed = true;
      row_ok = false;
    }
  }
  if (!row_ok)
    return;
  if (t->n == r->cap)
    grow(r);
  for (int c = 0; c < CH_COUNT; c++)
    if (t->ch[c]) {
      t->ch[c][t->n] = v[c];
      if (isnan(v[c]))
        t->nmissing[c]++;
    }
  for (int k = 0; k < r->nx; k++)
    if (r->xslot[k] >= 0)
      t->extra[r->xslot[k]][t->n] = v[CH_COUNT + k];
  t->line[t->n] = r->row_line;
  t->n++;
}

/* Logger fills (lint_fills: 30 s or more over which the battery current is
 * an exact straight line, in a log whose current is noisy elsewhere, how
 * much of the log the fills take): not a measurement but a dropout the
 * logger filled, by interpolation or by holding the last value.  On the
 * 43 TUM i3 trips the longest real stretch is 9.6 s, while TripB02 has
 * 160 s of linear ramps in every channel (its heating power climbs to
 * 40 kW) and TripB28 ends with 162 s of held values.  In a fill the
 * measured channels are marked not measured (NaN) and the accessory power
 * is held at its last value before it; a note names the stretch. */
/* Samples a .. b of every measured channel marked not measured. */
static void mark_unmeasured(trip *t, size_t a, size_t b) {
  for (int c = 0; c < CH_COUNT; c++) {
    if (!t->ch[c] || channel_kinds[c] != CHK_MEAS)
      continue;
    for (size_t i = a; i <= b; i++) {
      if (!isnan(t->ch[c][i]))
        t->nmissing[c]++;
      t->ch[c][i] = NAN_D;
    }
  }
}

static void mark_fill(trip *t, size_t a, size_t b) {
  const double *time = t->ch[CH_TIME];
  mark_unmeasured(t, a, b);
  if (t->ch[CH_AUX] && a > 0)
    for (size_t i = a; i <= b; i++)
      t->ch[CH_AUX][i] = t->ch[CH_AUX][a - 1];
  diag_note(t->path, t->line[a],
            "the current is an exact straight line from %.1f s to %.1f s (%.0f s): a logger "
            "fill, not a measurement; its measured channels are not used%s",
            time[a], time[b], time[b] - time[a],
            t->ch[CH_AUX] && a > 0 ? " and the accessory power is held" : "");
}

/* Stops on a charger (lint_charges): the pack takes charge from outside,
 * which a simulation of the drive cannot hold, so the log is read as if
 * the stop had been a plain one: its measured channels are marked not
 * measured, as in a fill, and the logged SOC after it is lowered by what
 * it gained over the stop (the current over the stop is left out, so the
 * coulomb count and the SOC still agree); the accessory power (the heating
 * runs on the charger too) is kept. */
static void find_charges(trip *t) {
  double *s = t->ch[CH_SOC];
  t->charge = lint_charges(t->ch[CH_TIME], t->ch[CH_SPEED], t->ch[CH_CURRENT],
                           t->ch[CH_VOLTAGE], t->n, &t->ncharge);
  for (size_t k = 0; k < t->ncharge; k++) {
    lint_charge *g = &t->charge[k];
    if (s) {
      size_t a = g->i0, b = g->i1 + 1;
      while (a > 0 && !isfinite(s[a - 1]))
        a--;
      while (b < t->n && !isfinite(s[b]))
        b++;
      if (a > 0 && b < t->n) {
        g->soc_pp = s[b] - s[a - 1];
        for (size_t i = b; i < t->n; i++)
          s[i] -= g->soc_pp;
      }
    }
    mark_unmeasured(t, g->i0, g->i1);
    char sn[80] = "";
    if (isfinite(g->soc_pp))
      snprintf(sn, sizeof sn, ", and the logged SOC after it is lowered by the %.1f pp it gained",
               g->soc_pp);
    diag_note(t->path, t->line[g->i0],
              "standing still from %.1f s to %.1f s the battery takes %.1f A (median, %.2f Ah): "
              "on a charger; its measured channels are not used%s",
              t->ch[CH_TIME][g->i0], t->ch[CH_TIME][g->i1], g->median_a, g->ah, sn);
  }
}

static void find_fills(trip *t) {
  t->fill = lint_fills(t->ch[CH_TIME], t->ch[CH_CURRENT], t->n, &t->nfill);
  for (size_t k = 0; k < t->nfill; k++)
    mark_fill(t, t->fill[k].i0, t->fill[k].i1);
}

/* The accessory channel the battery confirms.  Candidates: aux_w as
 * mapped; with --format tum-i3 and its own aux_w, the log's other heating
 * channels plus the A/C where it has them (Heating Power LIN, the heater's
 * V x I); then --aux-alt.  lint_aux_choose keeps the one with the least
 * energy in pulses the battery power does not show (ties: the first), and
 * replaces the pulses the chosen one still has by the line joining the
 * levels around them (not with --no-aux-repair).  A candidate with a value
 * that is not a plausible accessory power (empty, negative, above the
 * channel's range) is not one.  Run after the reading, before the fills
 * are marked: it reads the measured battery power. */
static void choose_aux(trip *t, const reader *r) {
  const trip_options *o = r->opt;
  size_t n = t->n;
  lint_aux_cand c[LINT_AUX_MAX];
  char name0[128];
  double *own[LINT_AUX_MAX] = {NULL};
  int nc = 0;
  bool whole = false; /* the format's short sum replaced by a whole channel */
  bool wh[LINT_AUX_MAX] = {false};
  if (!t->ch[CH_AUX]) {
    if (t->fmt_missing[CH_AUX]) /* (resolve_header left this note here) */
      diag_note(t->path, 1, "--format %s: the log has no %s: aux_w is absent",
                format_name[o->format], t->fmt_missing[CH_AUX]);
    return;
  }
  if (r->fmt_missing[CH_AUX][0] && !r->user_mapped[CH_AUX]) {
    /* the format's sum without the columns this log lacks */
    size_t len = 0;
    name0[0] = '\0';
    for (int k = 0; k < r->map[CH_AUX].nt && len + 1 < sizeof name0; k++) {
      const term *tm = &r->map[CH_AUX].t[k];
      double a = fabs(tm->coef);
      int w = tm->col >= 0 ? snprintf(name0 + len, sizeof name0 - len, "%s%s",
                                      tm->coef < 0 ? "-" : k ? "+" : "", r->hdr[tm->col])
                           : snprintf(name0 + len, sizeof name0 - len, "%s%g",
                                      tm->coef < 0 ? "-" : k ? "+" : "", a);
      if (w > 0 && len + (size_t)w < sizeof name0 && a != 1 && tm->col >= 0)
        w += snprintf(name0 + len + (size_t)w, sizeof name0 - len - (size_t)w, "*%g", a);
      len = w > 0 && len + (size_t)w < sizeof name0 ? len + (size_t)w : sizeof name0 - 1;
    }
  } else {
    snprintf(name0, sizeof name0, "%.*s", (int)r->aux_expr_len, r->aux_expr);
  }
  c[nc].name = name0, c[nc++].w = t->ch[CH_AUX];
  bool tum_own = o->format == FMT_TUM_I3 && r->aux_expr >= tum_i3_map &&
                 r->aux_expr < tum_i3_map + sizeof tum_i3_map;
  if (tum_own && !o->no_aux_alt) {
    const double *lin = trip_extra_of(t, "heat_lin_w"), *hv = trip_extra_of(t, "heater_v");
    const double *ha = trip_extra_of(t, "heater_a"), *ac = trip_extra_of(t, "aircon_w");
    for (int k = 0; k < 2; k++) {
      if (k == 0 ? !lin : !(hv && ha))
        continue;
      double *w = own[nc] = xmalloc(n * sizeof *w);
      for (size_t i = 0; i < n; i++)
        w[i] = (k == 0 ? lin[i] : hv[i] * ha[i]) + (ac ? ac[i] : 0);
      c[nc].name = k == 0 ? (ac ? "Heating Power LIN [W]+AirCon Power [kW]*1000"
                                : "Heating Power LIN [W]")
                          : (ac ? "Heater Voltage [V]*Heater Current [A]+AirCon Power [kW]*1000"
                                : "Heater Voltage [V]*Heater Current [A]");
      c[nc++].w = w;
    }
    for (int k = 1; k < nc; k++)
      wh[k] = ac != NULL; /* another heating channel with the A/C */
  }
  for (int k = 0; k < o->naux_alt && nc < LINT_AUX_MAX; k++) {
    const double *w = trip_extra_of(t, aux_alt_name[k]);
    if (w)
      c[nc].name = o->aux_alt[k], c[nc++].w = w;
  }
  /* only plausible candidates (the first, aux_w, passed the range check) */
  int m = 1;
  for (int k = 1; k < nc; k++) {
    bool ok = true;
    for (size_t i = 0; i < n && ok; i++)
      ok = c[k].w[i] >= 0 && c[k].w[i] <= 200000;
    if (ok)
      wh[m] = wh[k], c[m++] = c[k];
  }
  nc = m;
  /* the format's sum short of a column (the log has no CAN heating) while
   * another heating channel with the A/C is whole: the whole ones only */
  for (int k = 1; k < nc && t->fmt_missing[CH_AUX] && !whole; k++)
    whole = wh[k];
  if (whole) {
    m = 0;
    for (int k = 1; k < nc; k++)
      if (wh[k])
        c[m++] = c[k];
    nc = m;
  }
  double *p = NULL, *drive = NULL;
  const double *mi = t->ch[CH_CURRENT], *mv = t->ch[CH_VOLTAGE], *tq = t->ch[CH_TORQUE];
  if (mi && mv) {
    p = xmalloc(n * sizeof *p);
    for (size_t i = 0; i < n; i++)
      p[i] = mi[i] * mv[i];
  }
  if (tq) {
    drive = xmalloc(n * sizeof *drive);
    for (size_t i = 0; i < n; i++)
      drive[i] = tq[i] * t->ch[CH_SPEED][i];
  }
  double *aux = xmalloc(n * sizeof *aux);
  t->aux_choice = xmalloc(sizeof *t->aux_choice);
  lint_aux_choose(c, nc, t->ch[CH_TIME], p, drive, n, o->no_aux_repair ? NULL : aux,
                  t->aux_choice);
  if (o->no_aux_repair)
    memcpy(aux, c[t->aux_choice->chosen].w, n * sizeof *aux);
  free(t->ch[CH_AUX]);
  t->ch[CH_AUX] = aux;
  if (t->fmt_missing[CH_AUX])
    diag_note(t->path, 1, "--format %s: the log has no %s: aux_w is %s", format_name[o->format],
              t->fmt_missing[CH_AUX],
              whole ? "another heating channel with the A/C, whole (below)"
                    : "the sum of the format's other columns for it");
  if (whole) {
    free(t->fmt_missing[CH_AUX]);
    t->fmt_missing[CH_AUX] = NULL;
  }
  if (t->aux_choice->chosen != 0 || t->aux_choice->repaired || whole)
    diag_note(t->path, 0, "accessory: %s", t->aux_choice->why);
  for (int k = 0; k < LINT_AUX_MAX; k++)
    free(own[k]);
  free(p);
  free(drive);
}

const double *trip_extra_of(const trip *t, const char *name) {
  for (int k = 0; k < t->nextra; k++)
    if (strcmp(t->extra_name[k], name) == 0)
      return t->extra[k];
  return NULL;
}

/* What read standard input, if anything did: it can be read once. */
static const char *stdin_user;

bool trip_stdin_take(const char *what) {
  if (stdin_user) {
    diag_error("<stdin>", 0, "standard input ('-') is read already, as %s", stdin_user);
    return false;
  }
  stdin_user = what;
  return true;
}

bool trip_read(trip *t, const char *path, const trip_options *opt) {
  FILE *fp;
  bool ok;
  if (opt->format == FMT_SUMO_FCD)
    return fcd_read_trip(t, path, opt); /* one vehicle of an fcd file */
  if (strcmp(path, "-") == 0) {
    if (!trip_stdin_take("an earlier trip")) { /* a pipe reads once */
      memset(t, 0, sizeof *t);
      return false;
    }
    return trip_read_fp(t, "<stdin>", stdin, opt);
  }
  fp = open_input(path, "trip log");
  if (!fp) {
    memset(t, 0, sizeof *t);
    return false;
  }
  ok = trip_read_fp(t, path, fp, opt);
  fclose(fp);
  return ok;
}

bool trip_read_fp(trip *t, const char *path, FILE *fp, const trip_options *opt) {
  reader r;
  struct csv_parser p;
  line_reader lr;
  char *buf;
  ssize_t len;
  int errors0 = diag_count();
  bool ok = true;

  memset(t, 0, sizeof *t);
  memset(&r, 0, sizeof r);
  t->path = xstrdup(path);
  r.path = t->path;
  r.opt = opt;
  r.t = t;
  r.cap = 1024;
  r.in_header = true;
  r.errors0 = errors0;
  t->line = xmalloc(r.cap * sizeof *t->line);

  if (csv_init(&p, CSV_APPEND_NULL | CSV_EMPTY_IS_NULL) != 0) {
    diag_error(path, 0, "cannot initialise the CSV parser");
    return false;
  }
  line_reader_init(&lr, fp);
  while ((len = line_reader_next(&lr)) > 0) {
    const char *nul;
    buf = lr.line;
    r.line++;
    if ((nul = memchr(buf, '\0', (size_t)len)) != NULL) {
      diag_error_at(path, r.line, (long)(nul - buf) + 1, "NUL byte: not a text file");
      ok = false;
      break;
    }
    r.bom = 0;
    if (r.line == 1 && len >= 3 && memcmp(buf, "\xef\xbb\xbf", 3) == 0) {
      memmove(buf, buf + 3, (size_t)len - 2); /* a UTF-8 byte-order mark, with the NUL */
      len -= 3;
      r.bom = 3;
    }
    r.buf = buf;
    r.buf_len = (size_t)len;
    while (r.buf_len && (buf[r.buf_len - 1] == '\n' || buf[r.buf_len - 1] == '\r'))
      r.buf_len--;
    if (r.in_header && r.nhdr == 0 && r.field == 0) {
      /* choose the delimiter and encoding from the header line */
      char delim = opt->format == FMT_TUM_I3 ? ';' : ',';
      if (opt->format == FMT_CANONICAL && !memchr(buf, ',', (size_t)len))
        delim = memchr(buf, ';', (size_t)len) ? ';' : memchr(buf, '\t', (size_t)len) ? '\t' : ',';
      csv_set_delim(&p, (unsigned char)delim);
      r.delim = delim;
      r.hdr_latin1 = !utf8_valid((unsigned char *)buf, (size_t)len);
      if (strspn(buf, " \t\r\n") == (size_t)len) {
        diag_error_at(path, r.line, 1, "empty header row");
        ok = false;
        break;
      }
    }
    size_t done = csv_parse(&p, buf, (size_t)len, on_field, on_row, &r);
    if (done != (size_t)len) {
      diag_error_at(path, r.line, (long)done + 1 + r.bom, "malformed CSV: %s",
                    csv_strerror(csv_error(&p)));
      ok = false;
      break;
    }
    if (r.header_bad) {
      ok = false;
      break;
    }
    if (diag_count() - errors0 > DIAG_MAX_ERRORS)
      break;
  }
  if (ferror(fp)) {
    diag_error(path, 0, "read error: %s", strerror(errno));
    ok = false;
  }
  if (ok) {
    csv_fini(&p, on_field, on_row, &r);
    if (r.header_bad)
      ok = false;
  }
  csv_free(&p);
  line_reader_free(&lr);
  if (ok && r.nhdr == 0) {
    diag_error_at(path, 1, 1, "empty file (no header row)");
    ok = false;
  } else if (ok && !r.failed && t->n < 2) {
    diag_error_at(path, r.line + 1, 1, "needs at least 2 data rows, found %zu", t->n);
    ok = false;
  }
  ok = ok && !r.failed && diag_count() == errors0;
  if (ok) {
    choose_aux(t, &r); /* (names its candidates by the header) */
    find_charges(t);
    find_fills(t);
    if (opt->format == FMT_FASTSIM)
      sig_steps(t);
  }
  for (int i = 0; i < r.nhdr; i++) {
    free(r.hdr[i]);
    if (r.bad)
      free(r.bad[i]);
  }
  free(r.hdr);
  free(r.used);
  free(r.val);
  free(r.st);
  free(r.bad);
  return ok;
}

void trip_free(trip *t) {
  for (int c = 0; c < CH_COUNT; c++)
    free(t->ch[c]);
  for (int k = 0; k < t->nextra; k++) {
    free(t->extra[k]);
    free(t->extra_name[k]);
  }
  for (int c = 0; c < CH_COUNT; c++)
    free(t->fmt_missing[c]);
  free(t->fill);
  free(t->charge);
  free(t->aux_choice);
  free(t->line);
  free(t->dist_m);
  free(t->accel);
  free(t->jerk);
  free(t->grade);
  free(t->path);
  free(t->vid);
  free(t->vtype);
  memset(t, 0, sizeof *t);
}
