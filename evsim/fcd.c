/* fcd.c: SUMO fcd-output XML to per-vehicle trips, streamed (see fcd.h).
 *
 * expat parses the file in fixed-size chunks; each <vehicle> element of a
 * <timestep> is appended to its vehicle's samples (one record each: its
 * arrays are made when the trip ends).  The vehicles in flight
 * are a hash table by id (for the lookup per sample) and a list in order of
 * appearance (so that trips ending together are delivered in a fixed
 * order).  At </timestep> every vehicle in flight that was not in it has
 * ended and is handed to the callback; so memory follows the vehicles in
 * flight, never the file.  Ids of vehicles that left are forgotten (keeping
 * them would make memory grow with the file), so a vehicle that comes back
 * is a new trip, told apart by its start time.
 *
 * The hash table is a few lines of chaining written here: evsim has no
 * container library, and a whole one (glib) for one table is not worth it.
 */
#include "evsim.h"
#include "fcd.h"

#include <errno.h>
#include <expat.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char *const fcd_end_name[FCD_END_COUNT] = {
#define X(e, name) name,
    FCD_ENDS(X)
#undef X
};

const char *const fcd_road_name[FCD_ROAD_COUNT] = {
#define X(e, name) name,
    FCD_ROADS(X)
#undef X
};

enum { CHUNK = 1 << 18, FIRST_CAP = 16, PROGRESS_BYTES = 1 << 25 };
static const double deg = 3.14159265358979323846 / 180;

/* A sample as held until its trip ends: all of it in one place.  The
 * vehicles of a timestep lie all over memory, so a sample per channel
 * array cost a cache miss per channel (with 2,500 vehicles in flight the
 * reader's own time was twice expat's); the trip's arrays are made at
 * delivery, in one sequential pass. */
typedef struct {
  double t, v, a, g, z;
  long line;
} held_sample;

/* A vehicle in flight. */
typedef struct veh {
  char *id, *type;
  size_t n, cap;
  held_sample *s;
  size_t seen;            /* the timestep of its last sample (1-based)  */
  unsigned hash;
  struct veh *next;       /* hash chain                                 */
} veh;

/* The optional attributes a file may have.  X(enum, attribute) */
#define FCD_OPTIONAL(X) X(ACCEL, "acceleration") X(SLOPE, "slope") X(Z, "z")
enum {
#define X(e, name) OPT_##e,
  FCD_OPTIONAL(X)
#undef X
  OPT_COUNT
};
static const char *const opt_name[OPT_COUNT] = {
#define X(e, name) name,
    FCD_OPTIONAL(X)
#undef X
};

typedef struct {
  const char *path;       /* for messages                               */
  XML_Parser p;
  const fcd_options *opt;
  fcd_stats *st;
  int errors0;
  int depth;              /* open elements                              */
  bool root_seen, root_closed;
  /* the current timestep */
  bool in_step;
  size_t step;            /* timesteps begun, the current one's number  */
  long step_line;
  double step_time;
  bool step_time_ok;
  double prev_time;       /* of the last timestep with a good time      */
  long prev_line;
  /* what the file has, set by its first vehicle */
  bool schema;
  bool has[OPT_COUNT], warned[OPT_COUNT];
  long schema_line;
  fcd_road road;
  /* vehicles in flight */
  veh **live;
  size_t nlive, live_cap;
  veh **bucket;
  size_t nbucket;         /* a power of two                             */
  size_t held;            /* samples held                               */
  bool failed;            /* an error was reported: deliver nothing more */
  bool stopped;           /* the parser was stopped on purpose          */
  bool cb_stopped;        /* by the callback                            */
} reader;

/* ---- vehicles in flight ---------------------------------------------- */

static unsigned hash_id(const char *s) {
  unsigned h = 2166136261u; /* FNV-1a */
  for (; *s; s++)
    h = (h ^ (unsigned char)*s) * 16777619u;
  return h;
}

static veh *find(const reader *r, const char *id, unsigned h) {
  for (veh *v = r->bucket[h & (r->nbucket - 1)]; v; v = v->next)
    if (v->hash == h && strcmp(v->id, id) == 0)
      return v;
  return NULL;
}

static void unhash(reader *r, veh *v) {
  veh **pp = &r->bucket[v->hash & (r->nbucket - 1)];
  while (*pp != v)
    pp = &(*pp)->next;
  *pp = v->next;
}

static void rehash(reader *r) {
  size_t nb = r->nbucket * 2;
  veh **b = xcalloc(nb, sizeof *b);
  for (size_t i = 0; i < r->nlive; i++) {
    veh *v = r->live[i];
    v->next = b[v->hash & (nb - 1)];
    b[v->hash & (nb - 1)] = v;
  }
  free(r->bucket);
  r->bucket = b;
  r->nbucket = nb;
}

static veh *add_vehicle(reader *r, const char *id, const char *type, unsigned h) {
  veh *v = xcalloc(1, sizeof *v);
  v->id = xstrdup(id);
  v->type = xstrdup(type ? type : "");
  v->hash = h;
  if (r->nlive == r->live_cap) {
    r->live_cap = r->live_cap ? 2 * r->live_cap : 256;
    r->live = xrealloc(r->live, r->live_cap * sizeof *r->live);
  }
  r->live[r->nlive++] = v;
  if (r->nlive > r->nbucket)
    rehash(r); /* the new vehicle is in live, so rehash links it */
  else {
    v->next = r->bucket[h & (r->nbucket - 1)];
    r->bucket[h & (r->nbucket - 1)] = v;
  }
  if (r->nlive > r->st->in_flight_max)
    r->st->in_flight_max = r->nlive;
  return v;
}

static void veh_free(veh *v) {
  free(v->id);
  free(v->type);
  free(v->s);
  free(v);
}

/* Hands v's trip to the callback (or frees it once the read has stopped). */
static void deliver(reader *r, veh *v, fcd_end end) {
  r->held -= v->n;
  if (r->stopped || !r->opt->on_trip) {
    veh_free(v);
    return;
  }
  fcd_trip *t = xmalloc(sizeof *t);
  size_t n = v->n;
  t->id = v->id;
  t->type = v->type;
  t->n = n;
  t->time_s = xmalloc_d(n);
  t->speed_kmh = xmalloc_d(n);
  t->accel_ms2 = r->has[OPT_ACCEL] ? xmalloc_d(n) : NULL;
  t->elevation_m = r->has[OPT_Z] ? xmalloc_d(n) : NULL;
  t->grade_pct = r->road == FCD_ROAD_SLOPE  ? xmalloc_d(n)
                 : r->road == FCD_ROAD_FLAT ? xcalloc(n, sizeof *t->grade_pct)
                                            : NULL;
  t->line = xmalloc(n * sizeof *t->line);
  for (size_t i = 0; i < n; i++) {
    const held_sample *h = &v->s[i];
    t->time_s[i] = h->t, t->speed_kmh[i] = h->v, t->line[i] = h->line;
    if (t->accel_ms2)
      t->accel_ms2[i] = h->a;
    if (t->elevation_m)
      t->elevation_m[i] = h->z;
    if (r->road == FCD_ROAD_SLOPE)
      t->grade_pct[i] = h->g;
  }
  t->end = end;
  free(v->s);
  free(v);
  r->st->trips++;
  if (!r->opt->on_trip(r->opt->ctx, t)) {
    r->stopped = r->cb_stopped = true;
    XML_StopParser(r->p, XML_FALSE);
  }
}

/* Ends every trip in flight. */
static void deliver_all(reader *r, fcd_end end) {
  for (size_t i = 0; i < r->nlive; i++)
    deliver(r, r->live[i], end);
  r->nlive = 0;
  memset(r->bucket, 0, r->nbucket * sizeof *r->bucket);
}

/* ---- errors ---------------------------------------------------------- */

/* After the first error nothing more is delivered: the trips in flight end
 * with the samples before it; later errors are still listed, to the cap. */
static void failed(reader *r) {
  if (!r->failed) {
    r->failed = true;
    deliver_all(r, FCD_END_ERROR);
  }
  if (diag_count() - r->errors0 > DIAG_MAX_ERRORS && !r->stopped) {
    r->stopped = true;
    XML_StopParser(r->p, XML_FALSE);
  }
}

static long cur_line(const reader *r) { return (long)XML_GetCurrentLineNumber(r->p); }
/* The column of the element being handled (its '<'), for messages only:
 * asked for on the error paths, not for every sample. */
static long cur_col(const reader *r) { return (long)XML_GetCurrentColumnNumber(r->p) + 1; }

/* ---- attributes ------------------------------------------------------ */

/* SUMO's time: seconds, or [[d:]hh:]mm:ss[.s] with --human-readable-time. */
static bool parse_time(const char *s, double *out) {
  double part[4], sec = 0, sign = 1;
  int k = 0;
  char buf[64];
  if (!strchr(s, ':'))
    return parse_double(s, out);
  if (*s == '-')
    sign = -1, s++;
  while (k < 4) {
    const char *e = strchr(s, ':');
    size_t n = e ? (size_t)(e - s) : strlen(s);
    if (n == 0 || n >= sizeof buf)
      return false;
    memcpy(buf, s, n);
    buf[n] = '\0';
    if (!parse_double(buf, &part[k]) || part[k] < 0 || (e && part[k] != floor(part[k])))
      return false;
    k++;
    if (!e)
      break;
    s = e + 1;
  }
  if (k < 2 || strchr(s, ':'))
    return false;
  for (int i = 0; i < k; i++)
    sec = sec * (i == 1 && k == 4 ? 24 : 60) + part[i];
  *out = sign * sec;
  return true;
}

static const char *attr(const XML_Char **atts, const char *name) {
  for (; *atts; atts += 2)
    if (strcmp(atts[0], name) == 0)
      return atts[1];
  return NULL;
}

/* ---- elements -------------------------------------------------------- */

/* timestep -> '<timestep' 'time=' TIME '>' vehicle* '</timestep>' */
static void step_begin(reader *r, const XML_Char **atts) {
  const char *s = attr(atts, "time");
  long line = cur_line(r);
  r->in_step = true;
  r->step++;
  r->step_line = line;
  r->step_time_ok = false;
  r->st->timesteps++;
  if (!s) {
    diag_error_at(r->path, line, cur_col(r), "<timestep> without a 'time' attribute");
    failed(r);
  } else if (!parse_time(s, &r->step_time)) {
    diag_error_at(r->path, line, cur_col(r), "timestep 'time' is not a time: '%s'", s);
    failed(r);
  } else if (r->prev_line && !(r->step_time > r->prev_time)) {
    diag_error_at(r->path, line, cur_col(r),
                  "time does not increase: timestep %s after %g (line %ld)", s, r->prev_time,
                  r->prev_line);
    failed(r);
  } else {
    r->step_time_ok = true;
    r->prev_time = r->step_time;
    r->prev_line = line;
    if (isnan(r->st->time_first))
      r->st->time_first = r->step_time;
    r->st->time_last = r->step_time;
  }
}

/* The vehicles in flight that were not in this timestep have ended. */
static void step_end(reader *r) {
  size_t k = 0;
  r->in_step = false;
  if (r->failed)
    return;
  for (size_t i = 0; i < r->nlive; i++) {
    veh *v = r->live[i];
    if (v->seen == r->step) {
      r->live[k++] = v;
    } else {
      unhash(r, v);
      deliver(r, v, FCD_END_LEFT);
    }
  }
  r->nlive = k;
}

static void decide_schema(reader *r, const bool *has, long line) {
  r->schema = true;
  r->schema_line = line;
  memcpy(r->has, has, sizeof r->has);
  r->road = has[OPT_SLOPE] ? FCD_ROAD_SLOPE : has[OPT_Z] ? FCD_ROAD_ELEVATION : FCD_ROAD_FLAT;
  r->st->has_accel = has[OPT_ACCEL];
  r->st->has_slope = has[OPT_SLOPE];
  r->st->has_z = has[OPT_Z];
  r->st->road = r->road;
  diag_note_at(r->path, line, cur_col(r), "%s; %s",
               r->road == FCD_ROAD_SLOPE ? "road grade from the 'slope' attribute (degrees)"
               : r->road == FCD_ROAD_ELEVATION
                   ? "no 'slope' attribute: road grade to be derived from the elevation 'z'"
                   : "no 'slope' or 'z' attribute: the road is taken as flat",
               has[OPT_ACCEL] ? "acceleration from the 'acceleration' attribute"
                              : "no 'acceleration' attribute (SUMO's --fcd-output.acceleration): "
                                "acceleration to be derived from speed");
}

static bool number(reader *r, const char *id, const char *name, const char *s, long line,
                   double *out) {
  if (parse_double(s, out))
    return true;
  diag_error_at(r->path, line, cur_col(r), "vehicle '%s': '%s' %s: '%s'", id, name,
                not_number_why(s), s);
  return false;
}

static void grow(veh *v) {
  v->cap = v->cap ? 2 * v->cap : FIRST_CAP;
  v->s = xrealloc(v->s, v->cap * sizeof *v->s);
}

/* vehicle -> '<vehicle' 'id=' ID 'speed=' M/S ['type=' T] ['acceleration=' M/S2]
 *            ['slope=' DEG] ['z=' M] other attributes... '/>' */
static void vehicle_elem(reader *r, const XML_Char **atts) {
  const char *id = NULL, *type = NULL, *speed = NULL, *val[OPT_COUNT] = {NULL};
  double x[OPT_COUNT] = {0}, v = 0;
  bool has[OPT_COUNT], ok = true;
  long line = cur_line(r);
  r->st->samples++;
  /* by the first letter: a sample has a dozen attributes, and this loop
   * and the numbers below are most of the reader's own time */
  for (const XML_Char **a = atts; *a; a += 2) {
    const char *n = a[0];
    switch (n[0]) {
    case 'i': if (strcmp(n, "id") == 0) id = a[1]; break;
    case 't': if (strcmp(n, "type") == 0) type = a[1]; break;
    case 's':
      if (strcmp(n, "speed") == 0)
        speed = a[1];
      else if (strcmp(n, "slope") == 0)
        val[OPT_SLOPE] = a[1];
      break;
    case 'a': if (strcmp(n, "acceleration") == 0) val[OPT_ACCEL] = a[1]; break;
    case 'z': if (n[1] == '\0') val[OPT_Z] = a[1]; break;
    default: break;
    }
  }
  if (!id) {
    diag_error_at(r->path, line, cur_col(r), "<vehicle> without an 'id' attribute");
    failed(r);
    return;
  }
  for (int o = 0; o < OPT_COUNT; o++)
    has[o] = val[o] != NULL;
  if (!r->schema)
    decide_schema(r, has, line);
  if (!speed) {
    diag_error_at(r->path, line, cur_col(r), "vehicle '%s' without a 'speed' attribute", id);
    ok = false;
  } else if (!number(r, id, "speed", speed, line, &v)) {
    ok = false;
  } else if (v < 0 || v * 3.6 > 500) {
    diag_error_at(r->path, line, cur_col(r),
                  "vehicle '%s': speed out of range [0, 500] km/h: %s m/s", id, speed);
    ok = false;
  }
  for (int o = 0; o < OPT_COUNT; o++) {
    if (r->has[o] && !val[o]) {
      diag_error_at(r->path, line, cur_col(r),
                    "vehicle '%s' has no '%s' attribute (the file's first vehicle, "
                    "line %ld, has one)",
                    id, opt_name[o], r->schema_line);
      ok = false;
    } else if (!r->has[o] && val[o]) {
      if (!r->warned[o])
        diag_warning_at(r->path, line, cur_col(r),
                        "vehicle '%s' has a '%s' attribute, the file's first vehicle "
                        "(line %ld) none: ignored in the whole file",
                        id, opt_name[o], r->schema_line);
      r->warned[o] = true;
    } else if (val[o] && !number(r, id, opt_name[o], val[o], line, &x[o])) {
      ok = false;
    }
  }
  if (ok && r->has[OPT_SLOPE] && !(fabs(x[OPT_SLOPE]) < 90)) {
    diag_error_at(r->path, line, cur_col(r),
                  "vehicle '%s': slope out of range (-90, 90) degrees: %s", id, val[OPT_SLOPE]);
    ok = false;
  }
  if (!ok) {
    failed(r);
    return;
  }
  if (r->failed || !r->step_time_ok)
    return; /* checked, not kept */

  unsigned h = hash_id(id);
  veh *w = find(r, id, h);
  if (!w) {
    w = add_vehicle(r, id, type, h);
  } else if (w->seen == r->step) {
    diag_error_at(r->path, line, cur_col(r),
                  "vehicle '%s' appears twice in the timestep of line %ld (first at "
                  "line %ld)",
                  id, r->step_line, w->s[w->n - 1].line);
    failed(r);
    return;
  }
  if (w->n == w->cap)
    grow(w);
  held_sample *hs = &w->s[w->n++];
  hs->t = r->step_time;
  hs->v = v * 3.6;
  hs->line = line;
  hs->a = x[OPT_ACCEL];
  hs->g = r->has[OPT_SLOPE] ? 100 * tan(x[OPT_SLOPE] * deg) : 0;
  hs->z = x[OPT_Z];
  w->seen = r->step;
  if (++r->held > r->st->held_max)
    r->st->held_max = r->held;
}

static void XMLCALL on_start(void *ud, const XML_Char *name, const XML_Char **atts) {
  reader *r = ud;
  int d = r->depth++;
  if (r->stopped)
    return;
  if (d == 0) {
    r->root_seen = true;
    if (strcmp(name, "fcd-export") != 0) {
      diag_error_at(r->path, cur_line(r), cur_col(r),
                    "root element is <%s>, not SUMO's fcd-output "
                    "<fcd-export>",
                    name);
      failed(r);
      r->stopped = true;
      XML_StopParser(r->p, XML_FALSE);
    }
  } else if (d == 1 && strcmp(name, "timestep") == 0) {
    step_begin(r, atts);
  } else if (strcmp(name, "vehicle") == 0) {
    if (d == 2 && r->in_step) {
      vehicle_elem(r, atts);
    } else {
      diag_error_at(r->path, cur_line(r), cur_col(r), "<vehicle> outside a <timestep>");
      failed(r);
    }
  }
  /* anything else (<person>, <container>, elements of later SUMO versions)
   * is not a vehicle and is skipped */
}

static void XMLCALL on_end(void *ud, const XML_Char *name) {
  reader *r = ud;
  int d = --r->depth;
  (void)name;
  if (r->stopped)
    return;
  if (d == 1 && r->in_step)
    step_end(r);
  else if (d == 0)
    r->root_closed = true;
}

/* ---- evsim trips (evsim.h): FILE, FILE#ID, FILE#ID@K ---------------------------------------- */

typedef struct {
  char *file, *id; /* id NULL: the whole file                              */
  long k;          /* the K-th trip of id, from 1                          */
} selection;

/* A path that exists is a file, whatever it holds; otherwise the part
 * after its last '#' is a vehicle id, and a trailing @K (digits) a count. */
static void sel_parse(const char *path, selection *s) {
  struct stat sb;
  const char *h = strrchr(path, '#');
  memset(s, 0, sizeof *s);
  s->k = 1;
  if (!h || h == path || strcmp(path, "-") == 0 || stat(path, &sb) == 0) {
    s->file = xstrdup(path);
    return;
  }
  s->file = xmalloc((size_t)(h - path) + 1);
  memcpy(s->file, path, (size_t)(h - path));
  s->file[h - path] = '\0';
  s->id = xstrdup(h + 1);
  char *at = strrchr(s->id, '@');
  if (at && at[1] && strspn(at + 1, "0123456789") == strlen(at + 1)) {
    s->k = strtol(at + 1, NULL, 10);
    *at = '\0';
    if (s->k < 1)
      s->k = 1;
  }
}

static void sel_free(selection *s) {
  free(s->file);
  free(s->id);
}

bool fcd_whole_file(const char *path, const trip_options *opt) {
  selection s;
  bool whole;
  if (opt->format != FMT_SUMO_FCD)
    return false;
  sel_parse(path, &s);
  whole = s.id == NULL;
  sel_free(&s);
  return whole;
}

char *fcd_file_of(const char *path) {
  selection s;
  char *f;
  sel_parse(path, &s);
  f = s.file;
  free(s.id);
  return f;
}

/* ---- an fcd trip as a trip ------------------------------------------- */

bool fcd_take_trip(trip *t, fcd_trip *f, const char *file, const trip_options *o, bool check) {
  memset(t, 0, sizeof *t);
  t->path = xstrdup(file);
  t->vid = f->id, t->vtype = f->type, t->vend = fcd_end_name[f->end];
  t->n = f->n;
  t->ch[CH_TIME] = f->time_s, t->ch[CH_SPEED] = f->speed_kmh;
  t->ch[CH_GRADE] = f->grade_pct, t->ch[CH_ELEV] = f->elevation_m;
  t->accel = f->accel_ms2;
  t->line = f->line;
  memset(f, 0, sizeof *f);
  fcd_trip_free(f);
  sig_steps(t); /* SUMO books its steps so (see there) */
  for (size_t i = 1; check && i < t->n; i++) {
    double dt = t->ch[CH_TIME][i] - t->ch[CH_TIME][i - 1];
    if (dt > o->max_gap_s) {
      diag_error(t->path, t->line[i], "vehicle '%s': a time step of %g s, longer than --max-gap "
                 "%g s", t->vid, dt, o->max_gap_s);
      return false;
    }
  }
  return true;
}

/* ---- one trip of a file (trip_read) ---------------------------------- */

typedef struct {
  const selection *sel;
  long seen;
  fcd_trip *got;
  bool more;
} one_ctx;

static bool one_trip(void *ctx, fcd_trip *f) {
  one_ctx *c = ctx;
  if (c->sel->id) {
    if (strcmp(f->id, c->sel->id) != 0 || ++c->seen < c->sel->k) {
      fcd_trip_free(f);
      return true;
    }
    c->got = f;
    return false; /* found: the rest of the file is not read */
  }
  if (c->got) {
    c->more = true;
    fcd_trip_free(f);
    return false;
  }
  c->got = f;
  return true;
}

bool fcd_read_trip(trip *t, const char *path, const trip_options *opt) {
  selection sel;
  one_ctx c = {&sel, 0, NULL, false};
  fcd_options fo = {one_trip, &c, true};
  int e0 = diag_count();
  bool ok;
  sel_parse(path, &sel);
  fcd_read(sel.file, &fo, NULL);
  memset(t, 0, sizeof *t);
  ok = diag_count() == e0;
  if (ok && c.more)
    diag_error(sel.file, 0, "holds more than one trip: name one as %s#ID (vehicle ID's trip; "
               "#ID@K its K-th), or give the whole file to evsim run, which takes every one",
               sel.file);
  else if (ok && !c.got && sel.id && c.seen)
    diag_error(sel.file, 0, "vehicle '%s' has %ld trip%s, not %ld", sel.id, c.seen,
               c.seen == 1 ? "" : "s", sel.k);
  else if (ok && !c.got && sel.id)
    diag_error(sel.file, 0, "no vehicle '%s' in the file", sel.id);
  else if (ok && !c.got)
    diag_error(sel.file, 0, "no vehicle in the file");
  ok = diag_count() == e0 && c.got;
  if (ok)
    ok = fcd_take_trip(t, c.got, sel.file, opt, true);
  else if (c.got)
    fcd_trip_free(c.got);
  if (!ok)
    trip_free(t);
  sel_free(&sel);
  return ok;
}

/* ---- the read loop --------------------------------------------------- */

static void xml_error(reader *r, bool at_eof) {
  enum XML_Error code = XML_GetErrorCode(r->p);
  long line = (long)XML_GetCurrentLineNumber(r->p), col = cur_col(r);
  long long byte = (long long)XML_GetCurrentByteIndex(r->p);
  if (at_eof && r->st->bytes == 0) {
    diag_error(r->path, 0, "empty file (no <fcd-export> element)");
  } else if (at_eof && r->root_seen && !r->root_closed &&
             (code == XML_ERROR_NO_ELEMENTS || code == XML_ERROR_UNCLOSED_TOKEN ||
              code == XML_ERROR_PARTIAL_CHAR || code == XML_ERROR_UNCLOSED_CDATA_SECTION)) {
    if (r->in_step)
      diag_error_at(r->path, line, col,
                    "truncated file: it ends inside the <timestep> of line "
                    "%ld (byte %lld: %s)",
                    r->step_line, byte, XML_ErrorString(code));
    else
      diag_error_at(r->path, line, col,
                    "truncated file: it ends before </fcd-export> (byte "
                    "%lld: %s)",
                    byte, XML_ErrorString(code));
  } else {
    diag_error_at(r->path, line, col, "malformed XML: %s (byte %lld)", XML_ErrorString(code), byte);
  }
  failed(r);
}

static void progress(const reader *r, unsigned long long total, bool done) {
  if (done) {
    fprintf(stderr, "\r%*s\r", 72, "");
    return;
  }
  fprintf(stderr, "\r%s: %3.0f%% (%llu of %llu MB, %zu trips)", r->path,
          100.0 * (double)r->st->bytes / (double)total, r->st->bytes >> 20, total >> 20,
          r->st->trips);
}

bool fcd_read(const char *path, const fcd_options *opt, fcd_stats *st) {
  fcd_stats local;
  reader r;
  FILE *fp;
  bool stdin_in = strcmp(path, "-") == 0, at_eof = false, ok = true, show = false;
  unsigned long long total = 0, next_show = PROGRESS_BYTES;
  struct stat sb;

  if (!st)
    st = &local;
  memset(st, 0, sizeof *st);
  st->time_first = st->time_last = NAN_D;
  st->road = FCD_ROAD_FLAT; /* until a vehicle says otherwise */
  memset(&r, 0, sizeof r);
  r.path = stdin_in ? "<stdin>" : path;
  r.opt = opt;
  r.st = st;
  r.errors0 = diag_count();
  r.nbucket = 256;
  r.bucket = xcalloc(r.nbucket, sizeof *r.bucket);

  fp = stdin_in ? (trip_stdin_take("an earlier fcd file") ? stdin : NULL)
                 : open_input(path, "SUMO fcd file");
  if (!fp) {
    free(r.bucket);
    return false;
  }
  if (stdin_in)
    fclc_input_note(fp); /* open_input noted a named file */
  if (opt->progress && isatty(2) && fstat(fileno(fp), &sb) == 0 && S_ISREG(sb.st_mode)) {
    total = (unsigned long long)sb.st_size;
    show = total > PROGRESS_BYTES;
  }
  r.p = XML_ParserCreate(NULL);
  if (!r.p) {
    fprintf(stderr, "evsim: error: out of memory\n");
    exit(1);
  }
  XML_SetUserData(r.p, &r);
  XML_SetElementHandler(r.p, on_start, on_end);

  while (!at_eof) {
    void *buf = XML_GetBuffer(r.p, CHUNK);
    size_t n;
    if (!buf) {
      fprintf(stderr, "evsim: error: out of memory\n");
      exit(1);
    }
    n = fread(buf, 1, CHUNK, fp);
    if (ferror(fp)) {
      diag_error(r.path, 0, "read error: %s", strerror(errno));
      failed(&r);
      ok = false;
      break;
    }
    at_eof = n < CHUNK && feof(fp);
    st->bytes += n;
    if (XML_ParseBuffer(r.p, (int)n, at_eof) != XML_STATUS_OK) {
      if (!r.stopped)
        xml_error(&r, at_eof);
      ok = false;
      break;
    }
    if (show && st->bytes >= next_show) {
      progress(&r, total, false);
      next_show += PROGRESS_BYTES;
    }
  }
  st->lines = (long)XML_GetCurrentLineNumber(r.p);
  if (ok && !r.failed)
    deliver_all(&r, FCD_END_END);
  if (show)
    progress(&r, total, true);
  /* a stopped read may leave vehicles in flight: free them undelivered */
  r.stopped = true;
  deliver_all(&r, FCD_END_ERROR);
  XML_ParserFree(r.p);
  free(r.live);
  free(r.bucket);
  if (!stdin_in)
    fclose(fp);
  return ok && !r.failed && !r.cb_stopped;
}

void fcd_trip_free(fcd_trip *t) {
  if (!t)
    return;
  free(t->id);
  free(t->type);
  free(t->time_s);
  free(t->speed_kmh);
  free(t->accel_ms2);
  free(t->grade_pct);
  free(t->elevation_m);
  free(t->line);
  free(t);
}
