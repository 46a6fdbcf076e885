/* vehicle_ini.c: a vehicle file (INI, read with libinih) to an ev_vehicle.
 *
 * The keys are those of runtime/ev.h's ev_vehicle, one table below (an
 * X-macro), every one required except the motor's efficiency, which is
 * either a number (`efficiency`) or a torque x speed map
 * (`efficiency_map = FILE.csv`, relative to the INI's directory, format in
 * runtime/ev.h), and evsim's own optional keys: `accessory_base_w` (see
 * below) and the weather keys `air_density_from_ambient`, `air_pressure_pa`
 * and `rolling_resistance_temp_coeff` (evsim.h; vehicle_env at the end).
 * The model's extensions, the vehicle-file forms of `evsim gap`'s effects
 * ([accessory], [regen], [drivetrain], [log] and optional keys of
 * [vehicle], [motor] and [battery]; README: Vehicles), are optional fields
 * of ev_vehicle with the runtime's range checks; vehicle_write (at the
 * end) writes a vehicle file back with some keys changed.
 * Unknown sections and keys, duplicates, bad numbers and missing keys are
 * errors at their line; range checks are the runtime's own
 * (ev_vehicle_check_all), reported at the line of the key they name.
 *
 * Debian's libinih is built without line numbers in the handler, so the
 * file is read through ini_parse_stream with a reader that counts lines:
 * inih calls the handler for a line before it reads the next one.  The
 * reader serves the file from memory, one line a call whatever its end
 * (LF, CR LF, CR), and a NUL byte is an error.  inih's line buffer is
 * INI_MAX_LINE (200) bytes by default, too short for 32 soc_points: its
 * run-time options (a heap buffer, ini_max_line) are set to the longest
 * line of the file before each parse.
 */
#define _XOPEN_SOURCE 700 /* realpath */
#include "evsim.h"
#include "libfclc.h"

#include <csv.h>
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

typedef enum { K_NUM, K_LIST, K_MAP, K_OWN, K_BOOL, K_MAP_REGEN } key_type;

/* X(section, key, type, offset of the field in ev_vehicle (K_OWN, K_BOOL:
 * in evsim's vehicle), required) */
#define VEH_KEYS(X)                                                                    \
  X("vehicle", "mass_kg", K_NUM, offsetof(ev_vehicle, mass_kg), 1)                     \
  X("vehicle", "curb_mass_kg", K_NUM, offsetof(ev_vehicle, curb_mass_kg), 1)           \
  X("vehicle", "frontal_area_m2", K_NUM, offsetof(ev_vehicle, frontal_area_m2), 1)     \
  X("vehicle", "drag_coefficient", K_NUM, offsetof(ev_vehicle, drag_coefficient), 1)   \
  X("vehicle", "rolling_resistance", K_NUM, offsetof(ev_vehicle, rolling_resistance), 1) \
  X("vehicle", "wheel_radius_m", K_NUM, offsetof(ev_vehicle, wheel_radius_m), 1)       \
  X("vehicle", "gear_ratio", K_NUM, offsetof(ev_vehicle, gear_ratio), 1)               \
  X("vehicle", "transmission_efficiency", K_NUM,                                       \
    offsetof(ev_vehicle, transmission_efficiency), 1)                                  \
  X("vehicle", "accessory_power_w", K_NUM, offsetof(ev_vehicle, accessory_power_w), 1) \
  X("vehicle", "accessory_base_w", K_OWN, offsetof(vehicle, accessory_base_w), 0)      \
  X("vehicle", "rolling_resistance_temp_coeff", K_OWN,                                 \
    offsetof(vehicle, rolling_temp_coeff), 0)                                          \
  X("motor", "max_torque_nm", K_NUM, offsetof(ev_vehicle, max_torque_nm), 1)           \
  X("motor", "min_torque_nm", K_NUM, offsetof(ev_vehicle, min_torque_nm), 1)           \
  X("motor", "efficiency", K_NUM, offsetof(ev_vehicle, efficiency), 0)                 \
  X("motor", "efficiency_map", K_MAP, 0, 0)                                            \
  X("battery", "k0", K_NUM, offsetof(ev_vehicle, k[0]), 1)                             \
  X("battery", "k1", K_NUM, offsetof(ev_vehicle, k[1]), 1)                             \
  X("battery", "k2", K_NUM, offsetof(ev_vehicle, k[2]), 1)                             \
  X("battery", "k3", K_NUM, offsetof(ev_vehicle, k[3]), 1)                             \
  X("battery", "k4", K_NUM, offsetof(ev_vehicle, k[4]), 1)                             \
  X("battery", "capacity_ah", K_NUM, offsetof(ev_vehicle, capacity_ah), 1)             \
  X("battery", "charge_efficiency", K_NUM, offsetof(ev_vehicle, charge_efficiency), 1) \
  X("battery", "soc_points", K_LIST, offsetof(ev_vehicle, soc_points), 1)              \
  X("battery", "r_discharge_ohm", K_LIST, offsetof(ev_vehicle, r_discharge_ohm), 1)    \
  X("battery", "r_charge_ohm", K_LIST, offsetof(ev_vehicle, r_charge_ohm), 1)          \
  X("environment", "air_density_kg_m3", K_NUM, offsetof(ev_vehicle, air_density_kg_m3), 1) \
  X("environment", "gravity_m_s2", K_NUM, offsetof(ev_vehicle, gravity_m_s2), 1)     \
  X("environment", "air_density_from_ambient", K_BOOL,                                 \
    offsetof(vehicle, air_density_from_ambient), 0)                                    \
  X("environment", "air_pressure_pa", K_OWN, offsetof(vehicle, air_pressure_pa), 0)  \
  VEH_EXT_KEYS(X)

/* The extensions (optional; ev.h's ev_vehicle, defaults in vehicle_load_text) */
#define VEH_EXT_KEYS(X)                                                                \
  X("motor", "efficiency_map_regen", K_MAP_REGEN, 0, 0)                                \
  X("motor", "efficiency_scale", K_NUM, offsetof(ev_vehicle, efficiency_scale), 0)     \
  X("accessory", "base_w", K_OWN, offsetof(vehicle, accessory_base_w), 0)              \
  X("accessory", "temp_coeff_w_per_k", K_NUM, offsetof(ev_vehicle, acc_temp_coeff_w_per_k), 0) \
  X("accessory", "warmup_w_per_k", K_NUM, offsetof(ev_vehicle, acc_warmup_w_per_k), 0) \
  X("accessory", "set_point_c", K_NUM, offsetof(ev_vehicle, acc_set_point_c), 0)       \
  X("accessory", "warmup_s", K_NUM, offsetof(ev_vehicle, acc_warmup_s), 0)             \
  X("regen", "cutoff_speed_kmh", K_NUM, offsetof(ev_vehicle, regen_cutoff_kmh), 0)     \
  X("regen", "cutoff_ramp_kmh", K_NUM, offsetof(ev_vehicle, regen_ramp_kmh), 0)        \
  X("regen", "power_cap_w", K_NUM, offsetof(ev_vehicle, regen_power_cap_w), 0)         \
  X("regen", "cold_cap_max_w", K_NUM, offsetof(ev_vehicle, regen_cold_max_w), 0)       \
  X("regen", "cold_c", K_NUM, offsetof(ev_vehicle, regen_cold_c), 0)                   \
  X("regen", "cold_w_per_k", K_NUM, offsetof(ev_vehicle, regen_cold_w_per_k), 0)       \
  X("drivetrain", "cold_force_n_per_k", K_NUM, offsetof(ev_vehicle, drive_cold_n_per_k), 0) \
  X("drivetrain", "warm_c", K_NUM, offsetof(ev_vehicle, drive_warm_c), 0)              \
  X("drivetrain", "warmup_s", K_NUM, offsetof(ev_vehicle, drive_warmup_s), 0)          \
  X("vehicle", "tyre_cold_coeff_per_k", K_NUM, offsetof(ev_vehicle, tyre_cold_per_k), 0) \
  X("vehicle", "tyre_warm_c", K_NUM, offsetof(ev_vehicle, tyre_warm_c), 0)             \
  X("vehicle", "tyre_warmup_m", K_NUM, offsetof(ev_vehicle, tyre_warmup_m), 0)         \
  X("battery", "resistance_b_k", K_NUM, offsetof(ev_vehicle, r_temp_b_k), 0)           \
  X("battery", "resistance_ref_c", K_NUM, offsetof(ev_vehicle, r_ref_c), 0)            \
  X("log", "grade_offset_pct", K_NUM, offsetof(ev_vehicle, grade_offset_pct), 0)       \
  X("log", "current_lag_s", K_OWN, offsetof(vehicle, current_lag_s), 0)

typedef struct {
  const char *section, *key;
  key_type type;
  size_t offset;
  int required;
} key_desc;

static const key_desc keys[] = {
#define X(s, k, t, o, r) {s, k, t, o, r},
    VEH_KEYS(X)
#undef X
};
enum { NKEYS = sizeof keys / sizeof keys[0] };

static const char *const sections[] = {"vehicle", "motor", "battery", "environment",
                                       "accessory", "regen", "drivetrain", "log"};
enum { NSECTIONS = 8 };

typedef struct {
  vehicle *veh;
  const char *text;           /* the whole file, NUL-terminated */
  size_t len, pos;
  long line;
  const char *cur; /* the line being parsed, as in the text */
  size_t cur_len;
  long key_line[NKEYS];       /* 0: not set */
  long key_col[NKEYS], value_col[NKEYS];
  long section_line[NSECTIONS];
  int list_len[NKEYS];
  char *map_path, *map_regen_path; /* as written */
  char last_bad_section[64];  /* report an unknown section once */
  long outside_line;          /* the first key outside any section */
  int outside;                /* how many there were */
  long syntax_line;           /* the first syntax error said (0: none) */
  bool structure_bad;         /* a broken [section], a key outside one */
  int nerr;
} loader;

/* Length of the line at p (up to its end, not including it) and the
 * length of its end: 1 (LF or CR), 2 (CR LF) or 0 at the end of the text. */
static size_t line_span(const char *p, const char *end, size_t *eol) {
  const char *q = p;
  while (q < end && *q != '\n' && *q != '\r')
    q++;
  *eol = q == end ? 0 : (*q == '\r' && q + 1 < end && q[1] == '\n') ? 2 : 1;
  return (size_t)(q - p);
}

/* fgets-style reader for ini_parse_stream over the text: one line a call
 * (num is always large enough, see vehicle_load), counting lines and
 * noting where each [section] starts (for "missing key" messages). */
static char *reader(char *str, int num, void *stream) {
  loader *L = stream;
  size_t eol, n;
  if (L->pos >= L->len)
    return NULL;
  n = line_span(L->text + L->pos, L->text + L->len, &eol);
  if (n + 2 > (size_t)num)
    n = (size_t)num - 2; /* cannot happen: ini_max_line is the longest line */
  memcpy(str, L->text + L->pos, n);
  L->cur = L->text + L->pos;
  L->cur_len = n;
  str[n] = '\n';
  str[n + 1] = '\0';
  L->pos += n + eol;
  if (eol == 0)
    L->pos = L->len;
  L->line++;
  {
    const char *p = str + strspn(str, " \t");
    /* what inih refuses, said on every line (inih returns the first):
     * '[' without ']', or a line of its own (not indented: an indented
     * one may continue the value above) with neither '=' nor ':' */
    bool bad = *p == '[' ? !strchr(p, ']')
                         : p == str && *p != ';' && *p != '#' && *p != '\n' &&
                               !strpbrk(p, "=:");
    if (bad) {
      diag_error_at(L->veh->path, L->line, (long)(p - str) + 1,
                    "syntax error: expected '[section]' or 'key = value'");
      L->nerr++;
      if (!L->syntax_line)
        L->syntax_line = L->line;
      if (*p == '[')
        L->structure_bad = true; /* the keys after it are in the wrong section */
    }
    if (*p == '[') {
      const char *e = strchr(p, ']');
      for (int s = 0; e && s < NSECTIONS; s++)
        if ((size_t)(e - p - 1) == strlen(sections[s]) &&
            memcmp(p + 1, sections[s], strlen(sections[s])) == 0 && !L->section_line[s])
          L->section_line[s] = L->line;
    }
  }
  return str;
}

static double *field(vehicle *veh, const key_desc *k) {
  return (double *)(void *)((char *)&veh->v + k->offset);
}

/* Columns (1-based, bytes) in the line being parsed: of the key, the
 * first non-blank, and of the value, past the '=' (or ':') and blanks. */
static long key_col(const loader *L) {
  size_t i = 0;
  while (i < L->cur_len && (L->cur[i] == ' ' || L->cur[i] == '\t'))
    i++;
  return (long)i + 1;
}

static long value_col(const loader *L) {
  size_t i = 0;
  while (i < L->cur_len && L->cur[i] != '=' && L->cur[i] != ':')
    i++;
  if (i < L->cur_len)
    i++;
  while (i < L->cur_len && (L->cur[i] == ' ' || L->cur[i] == '\t'))
    i++;
  return (long)i + 1;
}

/* The key of the section nearest to name when it is near enough to be
 * the one meant (fclc_hint_try), else NULL. */
static const char *near_key(const char *section, const char *name) {
  fclc_hint h = {name, NULL, 0};
  for (int i = 0; i < NKEYS; i++)
    if (strcmp(keys[i].section, section) == 0)
      fclc_hint_try(&h, keys[i].key);
  return h.best;
}

static int on_key(void *user, const char *section, const char *name, const char *value) {
  loader *L = user;
  const char *path = L->veh->path;
  long kc = key_col(L), vc = value_col(L);
  int i, s;
  for (s = 0; s < NSECTIONS; s++)
    if (strcmp(section, sections[s]) == 0)
      break;
  if (s == NSECTIONS) {
    if (!*section) {
      if (L->outside++ == 0) {
        diag_error_at(path, L->line, kc, "key '%s' outside any section", name);
        L->outside_line = L->line;
        L->nerr++;
      }
      L->structure_bad = true;
    } else if (strcmp(section, L->last_bad_section) != 0) {
      diag_error_at(path, L->line, kc,
                    "unknown section '[%s]' (expected [vehicle], [motor], "
                    "[battery], [environment], [accessory], [regen], [drivetrain] or [log])",
                    section);
      snprintf(L->last_bad_section, sizeof L->last_bad_section, "%s", section);
      L->nerr++;
    }
    return 1;
  }
  for (i = 0; i < NKEYS; i++)
    if (strcmp(section, keys[i].section) == 0 && strcmp(name, keys[i].key) == 0)
      break;
  if (i == NKEYS) {
    /* past the error cap nothing is shown: no suggestion to look for */
    const char *near = diag_count() < DIAG_MAX_ERRORS ? near_key(section, name) : NULL;
    if (near)
      diag_error_at(path, L->line, kc, "unknown key '%s' in [%s]; did you mean '%s'?", name,
                    section, near);
    else
      diag_error_at(path, L->line, kc, "unknown key '%s' in [%s]", name, section);
    L->nerr++;
    return 1;
  }
  if (L->key_line[i]) {
    diag_error_at(path, L->line, kc, "duplicate key '%s' in [%s]", name, section);
    diag_note_at(path, L->key_line[i], L->key_col[i], "'%s' was first set here", name);
    L->nerr++;
    return 1;
  }
  L->key_line[i] = L->line;
  L->key_col[i] = kc;
  L->value_col[i] = vc;
  switch (keys[i].type) {
  case K_NUM:
  case K_OWN: {
    double v;
    if (!parse_double(value, &v)) {
      diag_error_at(path, L->line, vc, "'%s' %s: '%s'", name, not_number_why(value), value);
      L->nerr++;
      return 1;
    }
    if (keys[i].type == K_OWN)
      *(double *)(void *)((char *)L->veh + keys[i].offset) = v;
    else
      *field(L->veh, &keys[i]) = v;
    break;
  }
  case K_BOOL: {
    bool b = strcmp(value, "true") == 0;
    if (!b && strcmp(value, "false") != 0) {
      diag_error_at(path, L->line, vc, "'%s' must be 'true' or 'false', not '%s'", name, value);
      L->nerr++;
      return 1;
    }
    *(bool *)(void *)((char *)L->veh + keys[i].offset) = b;
    break;
  }
  case K_LIST: {
    double *dst = field(L->veh, &keys[i]);
    char *copy = xstrdup(value), *tok, *save = NULL;
    int n = 0;
    for (tok = strtok_r(copy, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
      double v;
      if (!parse_double(tok, &v)) {
        diag_error_at(path, L->line, vc + (tok - copy), "'%s': item %d %s: '%s'", name, n + 1,
                      not_number_why(tok), tok);
        L->nerr++;
        break;
      }
      if (n == EV_SOC_MAX) {
        diag_error_at(path, L->line, vc + (tok - copy), "'%s' has more than %d items", name,
                      EV_SOC_MAX);
        L->nerr++;
        break;
      }
      dst[n++] = v;
    }
    free(copy);
    if (n == 0 && L->nerr == 0) {
      diag_error_at(path, L->line, vc, "'%s' is an empty list", name);
      L->nerr++;
    }
    L->list_len[i] = n;
    break;
  }
  case K_MAP:
  case K_MAP_REGEN:
    if (!*value) {
      diag_error_at(path, L->line, vc, "'%s' needs a file name", name);
      L->nerr++;
    }
    *(keys[i].type == K_MAP ? &L->map_path : &L->map_regen_path) = xstrdup(value);
    break;
  }
  return 1;
}

/* ---- efficiency map (format: runtime/ev.h) ---------------------------- */

typedef struct {
  const char *path;
  ev_eff_map *m;
  long line;
  int field, row;       /* row 0 is the rpm header */
  double cells[EV_MAP_MAX + 1];
  int ncells, ncols;
  const char *buf; /* the line being parsed, its length without the end */
  size_t len;
  bool failed;
} map_reader;

static void map_field(void *data, size_t len, void *ctx) {
  map_reader *R = ctx;
  int f = R->field++;
  (void)len;
  if (R->failed)
    return;
  if (f > EV_MAP_MAX) {
    diag_error_at(R->path, R->line, csv_field_col(R->buf, R->len, ',', f),
                  "more than %d rpm columns", EV_MAP_MAX);
    R->failed = true;
    return;
  }
  if (R->row == 0 && f == 0)
    return; /* the label cell, e.g. torque_nm\rpm */
  if (!data || !parse_double(data, &R->cells[f])) {
    diag_error_at(R->path, R->line, csv_field_col(R->buf, R->len, ',', f),
                  "cell %d %s: '%s'", f + 1, data ? not_number_why(data) : "is empty",
                  data ? (const char *)data : "");
    R->failed = true;
  }
  R->ncells = R->field;
}

static void map_row(int c, void *ctx) {
  map_reader *R = ctx;
  ev_eff_map *m = R->m;
  (void)c;
  if (R->failed) {
    R->field = 0;
    return;
  }
  if (R->row == 0) {
    R->ncols = R->field;
    m->n_rpm = R->field - 1;
    for (int j = 1; j < R->field && j <= EV_MAP_MAX; j++)
      m->rpm[j - 1] = R->cells[j];
  } else if (R->field != R->ncols) {
    long col =
        R->field > R->ncols ? csv_field_col(R->buf, R->len, ',', R->ncols) : (long)R->len + 1;
    diag_error_at(R->path, R->line, col, "row has %d cells, the rpm header has %d", R->field,
                  R->ncols);
    R->failed = true;
  } else if (m->n_torque == EV_MAP_MAX) {
    diag_error_at(R->path, R->line, 1, "more than %d torque rows", EV_MAP_MAX);
    R->failed = true;
  } else {
    m->torque_nm[m->n_torque] = R->cells[0];
    for (int j = 1; j < R->field; j++)
      m->eff[m->n_torque][j - 1] = R->cells[j];
    m->n_torque++;
  }
  R->row++;
  R->field = 0;
}

static bool load_map(vehicle *veh, ev_eff_map *map, const char *ini_path, const char *rel,
                     long line, long col) {
  char *dir = path_dir(ini_path), *full;
  size_t n = strlen(dir) + strlen(rel) + 2;
  map_reader R;
  struct csv_parser p;
  FILE *fp;
  line_reader lr;
  char *buf;
  ssize_t len;

  full = xmalloc(n);
  if (rel[0] == '/')
    snprintf(full, n, "%s", rel);
  else
    snprintf(full, n, "%s/%s", dir, rel);
  free(dir);
  memset(&R, 0, sizeof R);
  R.path = full;
  R.m = map;
  fp = fopen(full, "r");
  if (fp)
    fclc_input_note(fp);
  if (!fp) {
    /* a copied vehicle file most often fails here: say where the path led */
    if (rel[0] == '/') {
      diag_error_at(ini_path, line, col, "cannot open efficiency map '%s': %s", full,
                    strerror(errno));
    } else {
      diag_error_at(ini_path, line, col,
                    "cannot open efficiency map '%s' (the path '%s' is "
                    "relative to the vehicle file's directory): %s",
                    full, rel, strerror(errno));
      diag_note_at(ini_path, line, col,
                   "copy the map beside the vehicle file, or name it by a path "
                   "relative to that directory, or by an absolute one");
    }
    free(full);
    return false;
  }
  csv_init(&p, CSV_APPEND_NULL | CSV_EMPTY_IS_NULL);
  line_reader_init(&lr, fp);
  while (!R.failed && (len = line_reader_next(&lr)) > 0) {
    const char *nul;
    buf = lr.line;
    R.line++;
    R.buf = buf;
    R.len = (size_t)len;
    while (R.len && (buf[R.len - 1] == '\n' || buf[R.len - 1] == '\r'))
      R.len--;
    if ((nul = memchr(buf, '\0', (size_t)len)) != NULL) {
      diag_error_at(full, R.line, (long)(nul - buf) + 1, "NUL byte: not a text file");
      R.failed = true;
      break;
    }
    if (buf[0] == '#' || strspn(buf, " \t\r\n") == (size_t)len)
      continue;
    csv_parse(&p, buf, (size_t)len, map_field, map_row, &R);
  }
  if (!R.failed)
    csv_fini(&p, map_field, map_row, &R);
  csv_free(&p);
  line_reader_free(&lr);
  fclose(fp);
  if (!R.failed && R.row < 3) {
    diag_error_at(full, R.line, 1, "needs an rpm header row and at least 2 torque rows");
    R.failed = true;
  }
  if (R.failed)
    diag_note_at(ini_path, line, col, "efficiency map named here");
  free(full);
  if (map == &veh->v.map)
    veh->v.has_map = 1;
  else
    veh->v.has_map_regen = 1;
  return !R.failed;
}

/* The motor's torque limits against the map's torque rows: beyond its
 * last row the map holds that row's efficiency (ev_map_eff clamps), which
 * is a guess the file should own, so it is said (a warning: a measured map
 * often stops short of the peak torque, and the behaviour is defined). */
static void map_covers_torque(const vehicle *veh, long max_line, long max_col, long min_line,
                              long min_col, const char *map) {
  const ev_eff_map *mp = &veh->v.map;
  double top = mp->torque_nm[mp->n_torque - 1];
  if (veh->v.max_torque_nm > top)
    diag_warning_at(
        veh->path, max_line, max_col,
        "'max_torque_nm' is %g N m, beyond the largest torque of "
        "the efficiency map '%s' (%g N m): above it the motor's efficiency is the map's "
        "at %g N m",
        veh->v.max_torque_nm, map, top, top);
  if (-veh->v.min_torque_nm > top)
    diag_warning_at(veh->path, min_line, min_col,
                    "'min_torque_nm' is %g N m, beyond the largest torque of "
                    "the efficiency map '%s' (%g N m): regenerating harder than that, the motor's "
                    "efficiency is the map's at %g N m",
                    veh->v.min_torque_nm, map, top, top);
}

/* ---- the whole file --------------------------------------------------- */

static int key_index(const char *section, const char *key) {
  for (int i = 0; i < NKEYS; i++)
    if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].key, key) == 0)
      return i;
  return -1;
}

bool vehicle_load(vehicle *veh, const char *path) {
  size_t len;
  char *text = read_file(path, &len);
  bool ok;
  if (!text) {
    memset(veh, 0, sizeof *veh);
    return false; /* read_file said why */
  }
  ok = vehicle_load_text(veh, path, text, len);
  free(text);
  return ok;
}

/* The column of line `line` of the text where its first non-blank is;
 * *bracket: whether that is a '[' (a broken section header). */
static long first_blank_col(const char *text, size_t len, long line, bool *bracket) {
  size_t p = 0, eol, n = 0;
  for (long l = 1; p < len; l++) {
    n = line_span(text + p, text + len, &eol);
    if (l == line)
      break;
    p += n + (eol ? eol : 1);
  }
  *bracket = false;
  for (size_t i = 0; i < n && p + i < len; i++)
    if (text[p + i] != ' ' && text[p + i] != '\t') {
      *bracket = text[p + i] == '[';
      return (long)i + 1;
    }
  return 1;
}

/* Where a key's value is: its line and column (0, 0 when it is not set). */
#define AT(sec, key) L.key_line[key_index(sec, key)], L.value_col[key_index(sec, key)]

bool vehicle_load_text(vehicle *veh, const char *path, const char *text, size_t len) {
  loader L;
  int rc, errors0 = diag_count();
  memset(veh, 0, sizeof *veh);
  memset(&L, 0, sizeof L);
  veh->path = xstrdup(path);
  veh->air_pressure_pa = 101325;
  veh->v.efficiency_scale = 1;
  veh->v.acc_set_point_c = EV_CABIN_SET_POINT_C;
  veh->v.acc_warmup_s = EV_CABIN_WARMUP_S;
  veh->v.drive_warm_c = EV_DRIVE_WARM_C;
  veh->v.drive_warmup_s = EV_DRIVE_WARMUP_S;
  veh->v.tyre_warm_c = EV_TYRE_WARM_C;
  veh->v.tyre_warmup_m = EV_TYRE_WARMUP_M;
  veh->v.r_ref_c = EV_R_REF_C;
  veh->v.regen_cold_c = EV_REGEN_COLD_C;
  L.veh = veh;
  L.text = text;
  L.len = len;
  {
    /* a NUL byte is not text; the longest line sizes inih's buffer */
    size_t longest = 0, eol;
    long line = 1;
    for (size_t p = 0; p < L.len; line++) {
      size_t n = line_span(text + p, text + L.len, &eol);
      const char *nul = memchr(text + p, '\0', n);
      if (nul) {
        diag_error_at(path, line, (long)(nul - text - p) + 1, "NUL byte: not a text file");
        return false;
      }
      longest = n > longest ? n : longest;
      p += n + (eol ? eol : 1);
    }
    ini_use_stack = false;
    ini_allow_realloc = false;
    ini_max_line = ini_initial_alloc = (int)longest + 3;
  }
  rc = ini_parse_stream(reader, &L, on_key, &L);
  if (rc > 0 && rc != L.syntax_line) {
    /* a refusal of inih's the reader did not foresee (an inline comment
     * before the '=', say) */
    bool header;
    long col = first_blank_col(text, len, rc, &header);
    diag_error_at(path, rc, col, "syntax error: expected '[section]' or 'key = value'");
    L.nerr++;
    if (header)
      L.structure_bad = true;
  } else if (rc < 0) {
    diag_error(path, 0, "cannot read vehicle file");
    L.nerr++;
  }
  if (L.outside > 1)
    diag_note(path, L.outside_line, "and %d more key%s outside any section", L.outside - 1,
              L.outside > 2 ? "s" : "");
  if (L.structure_bad) {
    /* the keys after a broken line are lost to their section: what is
     * missing is not known until it reads */
    diag_note(path, 0, "required keys not checked until the file's structure is right");
  } else {
    /* required keys, by section (also after other errors: each is its own) */
    for (int i = 0; i < NKEYS; i++) {
      int s;
      if (!keys[i].required || L.key_line[i])
        continue;
      for (s = 0; s < NSECTIONS; s++)
        if (strcmp(keys[i].section, sections[s]) == 0)
          break;
      if (s == NSECTIONS)
        continue; /* cannot happen: every key's section is one of sections[] */
      if (L.last_bad_section[0] && !L.section_line[s])
        continue; /* already reported as a misspelt section */
      if (L.section_line[s])
        diag_error_at(path, L.section_line[s], 1, "missing key '%s' in [%s]", keys[i].key,
                      keys[i].section);
      else
        diag_error_at(path, L.line, 1, "missing key '%s': no [%s] section", keys[i].key,
                      keys[i].section);
      L.nerr++;
    }
    if (L.nerr == 0) {
      int e = key_index("motor", "efficiency"), m = key_index("motor", "efficiency_map");
      if (L.key_line[e] && L.key_line[m]) {
        diag_error_at(path, L.key_line[m], L.key_col[m],
                      "both 'efficiency' and 'efficiency_map' in [motor]");
        diag_note_at(path, L.key_line[e], L.key_col[e], "'efficiency' is set here");
        L.nerr++;
      } else if (!L.key_line[e] && !L.key_line[m]) {
        diag_error_at(path, L.section_line[1] ? L.section_line[1] : L.line, 1,
                      "missing key 'efficiency' (a number) or 'efficiency_map' (a CSV) in [motor]");
        L.nerr++;
      }
    }
  }
  if (L.nerr == 0) {
    int s = key_index("battery", "soc_points");
    int n = L.list_len[s];
    veh->v.n_soc = n;
    for (int i = s + 1; i <= s + 2; i++)
      if (L.list_len[i] != n) {
        diag_error_at(path, L.key_line[i], L.value_col[i],
                      "'%s' has %d items but 'soc_points' has %d", keys[i].key, L.list_len[i], n);
        L.nerr++;
      }
  }
  if (L.nerr == 0 && L.key_line[key_index("vehicle", "accessory_base_w")] &&
      L.key_line[key_index("accessory", "base_w")]) {
    diag_error_at(path, AT("accessory", "base_w"),
                  "both 'base_w' in [accessory] and 'accessory_base_w' in [vehicle]: one name "
                  "for the base load");
    diag_note_at(path, L.key_line[key_index("vehicle", "accessory_base_w")],
                 L.key_col[key_index("vehicle", "accessory_base_w")],
                 "'accessory_base_w' is set here");
    L.nerr++;
  }
  if (L.nerr == 0 && L.map_path)
    if (!load_map(veh, &veh->v.map, path, L.map_path, AT("motor", "efficiency_map")))
      L.nerr++;
  if (L.nerr == 0 && L.map_regen_path)
    if (!load_map(veh, &veh->v.map_regen, path, L.map_regen_path,
                  AT("motor", "efficiency_map_regen")))
      L.nerr++;
  if (L.nerr == 0 && veh->v.has_map)
    map_covers_torque(veh, AT("motor", "max_torque_nm"), AT("motor", "min_torque_nm"), L.map_path);
  if (L.nerr == 0) {
    ev_check fails[EV_CHECK_COUNT];
    int nf = ev_vehicle_check_all(&veh->v, fails, EV_CHECK_COUNT);
    for (int i = 0; i < nf && i < EV_CHECK_COUNT; i++) {
      const ev_check_desc *d = ev_check_info(fails[i]);
      int k = key_index(d->section, d->key);
      long line = k >= 0 ? L.key_line[k] : 0, col = k >= 0 ? L.value_col[k] : 0;
      if (d->is_range && k >= 0 && keys[k].type == K_NUM) {
        diag_error_at(path, line, col, "'%s' %s, not %g", d->key, d->message,
                      *field(veh, &keys[k]));
      } else if (d->is_range && k >= 0 && keys[k].type == K_LIST) {
        const double *x = field(veh, &keys[k]);
        int j = 0;
        while (j + 1 < veh->v.n_soc && x[j] >= d->lo && x[j] <= d->hi)
          j++;
        diag_error_at(path, line, col, "'%s' %s, not %g (item %d)", d->key, d->message, x[j],
                      j + 1);
      } else {
        diag_error_at(path, line, col, "'%s' %s", d->key, d->message);
      }
      L.nerr++;
    }
    if (!(veh->accessory_base_w >= 0 && veh->accessory_base_w <= 100000)) {
      diag_error_at(path, AT("vehicle", "accessory_base_w"),
                    "'accessory_base_w' must be between 0 and 100000 W, not %g",
                    veh->accessory_base_w);
      L.nerr++;
    }
    if (!(veh->current_lag_s >= -30 && veh->current_lag_s <= 30)) {
      diag_error_at(path, AT("log", "current_lag_s"),
                    "'current_lag_s' must be between -30 and 30 s, not %g", veh->current_lag_s);
      L.nerr++;
    }
    if (!(veh->air_pressure_pa >= 1e4 && veh->air_pressure_pa <= 2e5)) {
      diag_error_at(path, AT("environment", "air_pressure_pa"),
                    "'air_pressure_pa' must be between 10000 and 200000 Pa");
      L.nerr++;
    }
    /* the bound keeps 1 + k (T - 25) positive down to ENV_T_MIN */
    if (!(veh->rolling_temp_coeff >= 0 && veh->rolling_temp_coeff <= 0.015)) {
      diag_error_at(path, AT("vehicle", "rolling_resistance_temp_coeff"),
                    "'rolling_resistance_temp_coeff' must be between 0 and 0.015 per K");
      L.nerr++;
    }
  }
  free(L.map_path);
  free(L.map_regen_path);
  return L.nerr == 0 && diag_count() == errors0;
}

/* ---- weather --------------------------------------------------------- */

/* The ambient temperature is clamped to a range cars are driven in, so a
 * broken sensor value cannot send rho or mu_rr anywhere absurd. */
static const double ENV_T_MIN = -40, ENV_T_MAX = 60;
static const double R_AIR = 287.05;   /* J/(kg K), dry air */
static const double RR_REF_C = 25;    /* reference of the R117 correction */

bool vehicle_env_varies(const vehicle *veh) {
  return veh->air_density_from_ambient || veh->rolling_temp_coeff != 0;
}

/* Dry air as an ideal gas at the given pressure (humidity changes rho by
 * under 1 % at the temperatures where it is large).  The tyre correction
 * is R117's linear one, F_r25 = F_r (1 + K_t (T - 25)), solved for F_r:
 * the regulation measures between 20 and 30 degC, so below that it is an
 * extrapolation (measured tyres rise about as fast or faster in the cold). */
void vehicle_env(const vehicle *veh, double amb_c, double *rho, double *crr) {
  *rho = veh->v.air_density_kg_m3;
  *crr = veh->v.rolling_resistance;
  if (!isfinite(amb_c))
    return;
  if (amb_c < ENV_T_MIN)
    amb_c = ENV_T_MIN;
  if (amb_c > ENV_T_MAX)
    amb_c = ENV_T_MAX;
  if (veh->air_density_from_ambient)
    *rho = veh->air_pressure_pa / (R_AIR * (amb_c + 273.15));
  *crr /= 1 + veh->rolling_temp_coeff * (amb_c - RR_REF_C);
}

void vehicle_free(vehicle *veh) {
  free(veh->path);
  memset(veh, 0, sizeof *veh);
}

/* ---- writing a vehicle file back -------------------------------------- */

/* path (relative to from_dir, or absolute) as a path that names the same
 * file from to_dir: relative when both resolve (realpath), else as it
 * was.  Freshly allocated. */
static char *path_from(const char *from_dir, const char *path, const char *to_dir) {
  size_t n = strlen(from_dir) + strlen(path) + 2;
  char *full = xmalloc(n), *rf, *rt, *out;
  if (path[0] == '/')
    snprintf(full, n, "%s", path);
  else
    snprintf(full, n, "%s/%s", from_dir, path);
  rf = realpath(full, NULL);
  rt = realpath(to_dir, NULL);
  if (!rf || !rt) {
    out = xstrdup(full);
  } else {
    /* c: the end of the longest common leading directory ('/' in rf),
     * then one ".." for each directory of rt after it */
    size_t c = 0, up = 0;
    for (size_t k = 0;; k++) {
      if ((rt[k] == '/' || rt[k] == '\0') && rf[k] == '/')
        c = k;
      if (rt[k] == '\0' || rf[k] != rt[k])
        break;
    }
    for (size_t j = c; rt[j]; j++)
      up += rt[j] == '/' && rt[j + 1] != '\0';
    c++;
    out = xmalloc(3 * up + strlen(rf + c) + 1);
    out[0] = '\0';
    for (size_t u = 0; u < up; u++)
      strcat(out, "../");
    strcat(out, rf + c);
  }
  free(full);
  free(rf);
  free(rt);
  return out;
}

/* Is line (len n) the header of section sec, and which section does it
 * open?  Writes the name into name[cap]; false when it is no header. */
static bool section_header(const char *p, size_t n, char *name, size_t cap) {
  while (n && (*p == ' ' || *p == '\t'))
    p++, n--;
  if (!n || *p != '[')
    return false;
  const char *e = memchr(p, ']', n);
  if (!e)
    return false;
  snprintf(name, cap, "%.*s", (int)(e - p - 1), p + 1);
  return true;
}

/* The key of a `key = value` line into key[cap]; false for any other. */
static bool key_line(const char *p, size_t n, char *key, size_t cap) {
  while (n && (*p == ' ' || *p == '\t'))
    p++, n--;
  if (!n || *p == ';' || *p == '#' || *p == '[')
    return false;
  const char *eq = memchr(p, '=', n);
  if (!eq)
    return false;
  size_t k = (size_t)(eq - p);
  while (k && (p[k - 1] == ' ' || p[k - 1] == '\t'))
    k--;
  snprintf(key, cap, "%.*s", (int)k, p);
  return k > 0;
}

/* Does edit e set section.key?  [accessory] base_w is [vehicle]
 * accessory_base_w by another name. */
static bool edit_is(const vehicle_edit *e, const char *sec, const char *key) {
  if (strcmp(e->section, sec) == 0 && strcmp(e->key, key) == 0)
    return true;
  bool base_e = strcmp(e->key, "accessory_base_w") == 0 || strcmp(e->key, "base_w") == 0;
  return base_e && ((strcmp(sec, "vehicle") == 0 && strcmp(key, "accessory_base_w") == 0) ||
                    (strcmp(sec, "accessory") == 0 && strcmp(key, "base_w") == 0));
}

static void put_edit(FILE *fp, const vehicle_edit *e) {
  fprintf(fp, "%s = %s", e->key, e->value);
  if (e->comment[0])
    fprintf(fp, "   ; %s", e->comment);
  fputc('\n', fp);
}

/* The keys of section sec not yet written. */
static void put_rest(FILE *fp, const char *sec, const vehicle_edit *ed, int n, bool *done) {
  for (int k = 0; k < n; k++)
    if (!done[k] && strcmp(ed[k].section, sec) == 0) {
      put_edit(fp, &ed[k]);
      done[k] = true;
    }
}

bool vehicle_write(FILE *fp, const vehicle *veh, const char *out_path, const char *header,
                   const vehicle_edit *ed, int n) {
  size_t len;
  char *text = read_file(veh->path, &len);
  if (!text)
    return false;
  bool *done = xcalloc((size_t)(n > 0 ? n : 1), sizeof *done);
  char sec[64] = "", key[128], *in_dir = path_dir(veh->path), *out_dir = path_dir(out_path);
  for (const char *h = header; h && *h;) {
    const char *e = strchr(h, '\n');
    size_t l = e ? (size_t)(e - h) : strlen(h);
    fprintf(fp, ";%s%.*s\n", l ? " " : "", (int)l, h);
    h += l + (e != NULL);
  }
  /* blank and comment lines after a section's last key wait (held) until
   * the next key or section: the section's new keys go before them */
  size_t held0 = 0, held1 = 0;
  for (size_t p = 0; p < len;) {
    size_t eol, l = line_span(text + p, text + len, &eol), next = p + l + (eol ? eol : 1);
    const char *line = text + p;
    char name[64];
    bool hdr = section_header(line, l, name, sizeof name);
    bool is_key = !hdr && key_line(line, l, key, sizeof key);
    if (!hdr && !is_key && sec[0]) {
      if (held1 == held0)
        held0 = p;
      held1 = next;
      p = next;
      continue;
    }
    if (hdr)
      put_rest(fp, sec, ed, n, done);   /* the keys new to the section before */
    if (held1 > held0)
      fwrite(text + held0, 1, held1 - held0, fp);
    held0 = held1 = 0;
    if (hdr) {
      snprintf(sec, sizeof sec, "%s", name);
      fprintf(fp, "%.*s\n", (int)l, line);
    } else if (is_key) {
      int k = 0;
      while (k < n && !edit_is(&ed[k], sec, key))
        k++;
      if (k < n) {
        vehicle_edit e = ed[k];
        e.key = key;   /* under the file's own name */
        put_edit(fp, &e);
        done[k] = true;
      } else if (strcmp(key, "efficiency_map") == 0 || strcmp(key, "efficiency_map_regen") == 0) {
        /* the map named from where the new file is */
        const char *v = (const char *)memchr(line, '=', l) + 1, *end = line + l;
        while (v < end && (*v == ' ' || *v == '\t'))
          v++;
        const char *c = v;
        while (c < end && *c != ';' && *c != '#')
          c++;
        const char *ve = c;
        while (ve > v && (ve[-1] == ' ' || ve[-1] == '\t'))
          ve--;
        char *rel = xmalloc((size_t)(ve - v) + 1), *np;
        memcpy(rel, v, (size_t)(ve - v));
        rel[ve - v] = '\0';
        np = path_from(in_dir, rel, out_dir);
        fprintf(fp, "%s = %s%s%.*s\n", key, np, c < end ? "   " : "", (int)(end - c), c);
        free(rel);
        free(np);
      } else {
        fprintf(fp, "%.*s\n", (int)l, line);
      }
    } else {
      fprintf(fp, "%.*s\n", (int)l, line);
    }
    p = next;
  }
  put_rest(fp, sec, ed, n, done);
  if (held1 > held0)
    fwrite(text + held0, 1, held1 - held0, fp);
  /* sections the file does not have, in the order of the edits */
  for (int k = 0; k < n; k++)
    if (!done[k]) {
      fprintf(fp, "\n[%s]\n", ed[k].section);
      put_rest(fp, ed[k].section, ed, n, done);
    }
  free(in_dir);
  free(out_dir);
  free(done);
  free(text);
  return true;
}
