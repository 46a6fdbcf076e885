/* fcd_test.c: the SUMO fcd-output reader (evsim/fcd.c).
 *
 *   fcd_test                      self-checks (below), exit 1 on a failure
 *   fcd_test --dump FILE          every trip and its samples, then a summary
 *                                 (tests/fcd_files.sh compares with goldens)
 *   fcd_test --gen N T LIFE [MAX] writes a synthetic fcd file to stdout: N
 *                                 vehicles in flight at 1 Hz for T seconds,
 *                                 each for LIFE seconds, lines as SUMO's
 *                                 (MAX: no more than MAX vehicles depart)
 *   fcd_test --expat FILE         expat alone on FILE, empty handlers: the
 *                                 bound of any expat-based reader (bench)
 *   fcd_test --bench FILE         reads FILE, prints MB/s, trips/s, max RSS
 *   fcd_test --sumo-energy PARAMS FILE
 *                                 per trip, the energy SUMO's battery device
 *                                 would book for it (its "Energy" model, as
 *                                 examples/sumo/README.md states it), from
 *                                 the trip's speed, acceleration and grade:
 *                                 tests/sumo_scenario.sh compares it with
 *                                 SUMO's battery-output.  PARAMS: the
 *                                 vType's params, KEY=VALUE,... with SUMO
 *                                 1.15's keys (vehicleMass, ...)
 *
 * Self-checks:
 *  - a generated file is read back exactly: every trip, its length, times,
 *    speeds, delivery order, the most samples held at once;
 *  - held samples do not grow with the file: 1x and 4x as long with the
 *    same vehicles in flight hold the same, and the peak RSS grows by less
 *    than 8 MB while the file grows by tens of MB;
 *  - the same file cut at 150 byte offsets: each read fails with an error,
 *    and every trip delivered as complete ("left") is identical to that
 *    trip in the full read (nothing lost, nothing half-made);
 *  - a callback that stops after 2 trips gets exactly 2, and fcd_read says
 *    so; a callback that keeps the arrays (steals them) owns them.
 */
#include "evsim.h"
#include "fcd.h"

#include <expat.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#define FCD_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FCD_TEST_ASAN 1
#endif
#endif
#ifndef FCD_TEST_ASAN
#define FCD_TEST_ASAN 0
#endif

static int failures;
#define ASSERT(e)                                                              \
  do {                                                                         \
    if (!(e)) {                                                                \
      fprintf(stderr, "%s:%d: assertion failed: %s\n", __FILE__, __LINE__, #e); \
      failures++;                                                              \
    }                                                                          \
  } while (0)

/* ---- the generator --------------------------------------------------- */

/* Vehicle k departs at floor(k LIFE / N) and is in flight for LIFE samples;
 * its speed is a deterministic wave, so a reader's values can be checked. */
static double gen_speed(long k, long i) { return 8 + 6 * sin(0.05 * (double)i + (double)k); }
static double gen_accel(long k, long i) { return 0.3 * cos(0.05 * (double)i + (double)k); }

static void gen(FILE *fp, long nveh, long secs, long life, long maxveh) {
  fprintf(fp, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\n<fcd-export "
              "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
              "xsi:noNamespaceSchemaLocation=\"http://sumo.dlr.de/xsd/fcd_file.xsd\">\n");
  for (long t = 0; t < secs; t++) {
    long first = (t - life) * nveh / life, last = (t + 1) * nveh / life;
    fprintf(fp, "    <timestep time=\"%ld.00\">\n", t);
    for (long k = first < 0 ? 0 : first; k <= last; k++) {
      long dep = k * life / nveh, i = t - dep;
      if (dep > t || i >= life || (maxveh > 0 && k >= maxveh))
        continue;
      double v = gen_speed(k, i);
      fprintf(fp, "        <vehicle id=\"veh%ld\" x=\"%.2f\" y=\"%.2f\" angle=\"%.2f\" "
                  "type=\"ev\" speed=\"%.2f\" pos=\"%.2f\" lane=\"e%ld_0\" slope=\"%.2f\" "
                  "acceleration=\"%.2f\"/>\n",
              k, 1000.0 + (double)(i * 7 % 900), 250.0 + (double)(k % 700), 90.0, v,
              (double)(i * 11 % 300), k % 97, 1.5 * sin(0.01 * (double)i),
              gen_accel(k, i));
    }
    fprintf(fp, "    </timestep>\n");
  }
  fprintf(fp, "</fcd-export>\n");
}

static char *gen_file(long nveh, long secs, long life) {
  char *path = xstrdup("/tmp/fcd_test.XXXXXX");
  int fd = mkstemp(path);
  FILE *fp = fd >= 0 ? fdopen(fd, "w") : NULL;
  if (!fp) {
    perror("fcd_test: mkstemp");
    exit(2);
  }
  gen(fp, nveh, secs, life, 0);
  if (fclose(fp) != 0) {
    perror("fcd_test: write");
    exit(2);
  }
  return path;
}

/* ---- collecting trips ------------------------------------------------ */

typedef struct {
  fcd_trip **t;
  size_t n, cap, stop_after;
} bag;

static bool keep(void *ctx, fcd_trip *t) {
  bag *b = ctx;
  if (b->n == b->cap) {
    b->cap = b->cap ? 2 * b->cap : 64;
    b->t = xrealloc(b->t, b->cap * sizeof *b->t);
  }
  b->t[b->n++] = t;
  return !b->stop_after || b->n < b->stop_after;
}

static void bag_free(bag *b) {
  for (size_t i = 0; i < b->n; i++)
    fcd_trip_free(b->t[i]);
  free(b->t);
  memset(b, 0, sizeof *b);
}

static bool read_into(const char *path, bag *b, fcd_stats *st) {
  fcd_options o = {keep, b, false};
  return fcd_read(path, &o, st);
}

static bool same_trip(const fcd_trip *a, const fcd_trip *b) {
  if (strcmp(a->id, b->id) || strcmp(a->type, b->type) || a->n != b->n || a->end != b->end)
    return false;
  for (size_t i = 0; i < a->n; i++)
    if (a->time_s[i] != b->time_s[i] || a->speed_kmh[i] != b->speed_kmh[i] ||
        a->accel_ms2[i] != b->accel_ms2[i] || a->grade_pct[i] != b->grade_pct[i] ||
        a->line[i] != b->line[i])
      return false;
  return true;
}

static long max_rss_kb(void) {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}

/* ---- self-checks ----------------------------------------------------- */

static void test_generated(void) {
  enum { N = 40, T = 300, LIFE = 60 };
  char *path = gen_file(N, T, LIFE);
  bag b = {0};
  fcd_stats st;
  bool ok = read_into(path, &b, &st);
  size_t full = 0, bad_values = 0;
  double prev_t0 = -1;
  ASSERT(ok);
  ASSERT(st.timesteps == T);
  ASSERT(st.has_accel && st.has_slope && !st.has_z && st.road == FCD_ROAD_SLOPE);
  ASSERT(st.in_flight_max <= N + 1);
  ASSERT(st.held_max <= (size_t)(N + 1) * LIFE);
  for (size_t i = 0; i < b.n; i++) {
    const fcd_trip *t = b.t[i];
    long k = atol(t->id + 3);
    if (t->end == FCD_END_LEFT) {
      full++;
      ASSERT(t->n == LIFE);
      /* trips ending together come in the order they began */
      ASSERT(t->time_s[0] >= prev_t0);
      prev_t0 = t->time_s[0];
    } else {
      ASSERT(t->end == FCD_END_END);
      ASSERT(t->time_s[t->n - 1] == T - 1);
    }
    ASSERT(t->time_s[0] == (double)(k * LIFE / N));
    ASSERT(t->elevation_m == NULL && t->grade_pct && t->accel_ms2);
    /* bit for bit what strtod makes of the text (the reader's fast path
     * for plain decimals must not differ by an ulp) */
    for (size_t j = 0; j < t->n; j++) {
      char v[32], a[32];
      snprintf(v, sizeof v, "%.2f", gen_speed(k, (long)j));
      snprintf(a, sizeof a, "%.2f", gen_accel(k, (long)j));
      bad_values += t->speed_kmh[j] != strtod(v, NULL) * 3.6 ||
                    t->accel_ms2[j] != strtod(a, NULL) ||
                    t->time_s[j] != t->time_s[0] + (double)j;
    }
  }
  printf("generated: %zu trips (%zu complete), %zu samples, in flight <= %zu, held <= %zu\n",
         b.n, full, st.samples, st.in_flight_max, st.held_max);
  ASSERT(bad_values == 0);
  {
    size_t ntrips = 0, nsamples = 0;
    for (long k = 0; k * LIFE / N < T; k++)
      ntrips++;
    for (size_t i = 0; i < b.n; i++)
      nsamples += b.t[i]->n;
    ASSERT(b.n == ntrips);
    ASSERT(nsamples == st.samples);
  }

  /* cut the file at 150 offsets: an error each time, and the trips that
   * were delivered as complete are exactly those of the full read */
  {
    FILE *fp = fopen(path, "rb");
    char *data;
    long size;
    size_t bad = 0, nleft = 0;
    fseek(fp, 0, SEEK_END);
    size = ftell(fp);
    rewind(fp);
    data = xmalloc((size_t)size);
    ASSERT(fread(data, 1, (size_t)size, fp) == (size_t)size);
    fclose(fp);
    int saved = dup(2);
    FILE *null = freopen("/dev/null", "w", stderr);
    (void)null;
    for (int c = 0; c < 150; c++) {
      long cut = (long)((double)size * (c + 0.5) / 150.0) + c % 7;
      FILE *w = fopen(path, "wb");
      bag p = {0};
      int e0 = diag_count();
      fwrite(data, 1, (size_t)cut, w);
      fclose(w);
      bad += read_into(path, &p, NULL);  /* must fail */
      bad += diag_count() == e0;         /* with a message */
      for (size_t i = 0; i < p.n; i++) {
        const fcd_trip *t = p.t[i];
        if (t->end == FCD_END_ERROR)
          continue;
        nleft++;
        size_t j = 0;
        while (j < b.n && !(strcmp(b.t[j]->id, t->id) == 0 && b.t[j]->time_s[0] == t->time_s[0]))
          j++;
        bad += j == b.n || !same_trip(t, b.t[j]);
      }
      bag_free(&p);
    }
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    printf("cut at 150 offsets: %zu complete trips delivered, all as in the full read\n", nleft);
    ASSERT(bad == 0);
    ASSERT(nleft > 0);
    free(data);
  }
  bag_free(&b);
  remove(path);
  free(path);
}

static void test_flat_memory(void) {
  enum { N = 200, LIFE = 120 };
  char *a = gen_file(N, 600, LIFE), *c = gen_file(N, 2400, LIFE);
  fcd_stats sa, sc;
  fcd_options o = {NULL, NULL, false}; /* no callback: trips are read and dropped */
  long rss0, rss1, rss2;
  rss0 = max_rss_kb();
  ASSERT(fcd_read(a, &o, &sa));
  rss1 = max_rss_kb();
  ASSERT(fcd_read(c, &o, &sc));
  rss2 = max_rss_kb();
  printf("flat memory: %llu and %llu bytes read, held <= %zu and %zu samples, "
         "peak RSS %ld -> %ld -> %ld kB\n", sa.bytes, sc.bytes, sa.held_max, sc.held_max, rss0,
         rss1, rss2);
  ASSERT(sc.bytes > 3 * sa.bytes);
  ASSERT(sa.held_max == sc.held_max);
#if !FCD_TEST_ASAN /* ASan's quarantine keeps freed memory resident */
  ASSERT(rss2 - rss1 < 8 * 1024);
#endif
  remove(a);
  remove(c);
  free(a);
  free(c);
}

static void test_stop_and_steal(void) {
  char *path = gen_file(10, 100, 20);
  bag b = {0};
  b.stop_after = 2;
  ASSERT(!read_into(path, &b, NULL));
  ASSERT(b.n == 2);
  /* steal the arrays of the first trip, then free the rest of it */
  double *time = b.t[0]->time_s;
  size_t n = b.t[0]->n;
  b.t[0]->time_s = NULL;
  bag_free(&b);
  ASSERT(n == 20 && time[n - 1] == 19);
  free(time);
  remove(path);
  free(path);
}

/* ---- dump and bench -------------------------------------------------- */

static void put(const double *a, size_t i, const char *fmt) {
  if (a)
    printf(fmt, a[i]);
  else
    printf(" -");
}

static bool dump_trip(void *ctx, fcd_trip *t) {
  (void)ctx;
  printf("trip '%s' type '%s' end %s samples %zu time %g..%g lines %ld..%ld\n", t->id, t->type,
         fcd_end_name[t->end], t->n, t->time_s[0], t->time_s[t->n - 1], t->line[0],
         t->line[t->n - 1]);
  for (size_t i = 0; i < t->n; i++) {
    printf("  %.3f %.4f", t->time_s[i], t->speed_kmh[i]);
    put(t->accel_ms2, i, " %.4f");
    put(t->grade_pct, i, " %.4f");
    put(t->elevation_m, i, " %.3f");
    printf(" %ld\n", t->line[i]);
  }
  fcd_trip_free(t);
  return true;
}

static int dump(const char *path) {
  fcd_stats st;
  fcd_options o = {dump_trip, NULL, false};
  bool ok = fcd_read(path, &o, &st);
  printf("%s: %zu timesteps, %zu samples, %zu trips, in flight <= %zu, held <= %zu, road %s, "
         "acceleration %s\n", ok ? "ok" : "failed", st.timesteps, st.samples, st.trips,
         st.in_flight_max, st.held_max, fcd_road_name[st.road], st.has_accel ? "yes" : "no");
  return ok ? 0 : 1;
}

typedef struct {
  size_t trips, samples;
  double checksum;
} tally;

static bool count_trip(void *ctx, fcd_trip *t) {
  tally *c = ctx;
  c->trips++;
  c->samples += t->n;
  for (size_t i = 0; i < t->n; i++)
    c->checksum += t->speed_kmh[i];
  fcd_trip_free(t);
  return true;
}

static int bench(const char *path) {
  tally c = {0, 0, 0};
  fcd_options o = {count_trip, &c, true};
  fcd_stats st;
  struct timespec a, b;
  clock_gettime(CLOCK_MONOTONIC, &a);
  bool ok = fcd_read(path, &o, &st);
  clock_gettime(CLOCK_MONOTONIC, &b);
  double s = (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
  /* per CPU second too: on a shared machine the wall clock says little */
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  double cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
               (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
  printf("bench-fcd: %.1f MB, %zu trips, %zu samples, in flight <= %zu, held <= %zu samples, "
         "max RSS %ld MB\n", (double)st.bytes / 1e6, c.trips, c.samples, st.in_flight_max,
         st.held_max, max_rss_kb() / 1024);
  printf("bench-fcd: %.2f s wall: %.0f MB/s, %.3g samples/s, %.3g trips/s\n", s,
         (double)st.bytes / 1e6 / s, (double)st.samples / s, (double)c.trips / s);
  printf("bench-fcd: %.2f s CPU: %.0f MB/s, %.3g samples/s, %.3g trips/s per CPU second\n", cpu,
         (double)st.bytes / 1e6 / cpu, (double)st.samples / cpu, (double)c.trips / cpu);
  return ok ? 0 : 1;
}

/* expat with handlers that do nothing, in the reader's chunks */
static void XMLCALL no_start(void *ud, const XML_Char *n, const XML_Char **a) {
  (void)ud, (void)n, (void)a;
}
static void XMLCALL no_end(void *ud, const XML_Char *n) { (void)ud, (void)n; }

static int expat_only(const char *path) {
  FILE *fp = fopen(path, "rb");
  XML_Parser p = XML_ParserCreate(NULL);
  unsigned long long bytes = 0;
  struct rusage ru;
  bool ok = fp && p;
  if (!ok)
    return 1;
  XML_SetElementHandler(p, no_start, no_end);
  for (bool eof = false; ok && !eof;) {
    void *buf = XML_GetBuffer(p, 1 << 18);
    size_t n = fread(buf, 1, 1 << 18, fp);
    eof = n < (1 << 18);
    bytes += n;
    ok = XML_ParseBuffer(p, (int)n, eof) == XML_STATUS_OK;
  }
  getrusage(RUSAGE_SELF, &ru);
  double cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
               (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
  printf("bench-fcd: expat alone (empty handlers): %.1f MB in %.2f s CPU, %.0f MB/s per CPU "
         "second\n", (double)bytes / 1e6, cpu, (double)bytes / 1e6 / cpu);
  XML_ParserFree(p);
  fclose(fp);
  return ok ? 0 : 1;
}

/* SUMO 1.15's Energy model (src/utils/emissions/HelpersEnergy.cpp, restated
 * in examples/sumo/README.md): power at the wheels from the Euler step,
 * divided by eta_prop when positive, times eta_recup when negative.  SUMO
 * books nothing in a vehicle's first step (its insertion). */
typedef struct {
  double mass, inertia, area, cd, crr, aux, eta_prop, eta_recup;
} sumo_ev;

static bool sumo_trip(void *ctx, fcd_trip *t) {
  const sumo_ev *p = ctx;
  const double g = 9.80665, rho = 1.2041;
  double used = 0, regen = 0, km = 0;
  for (size_t i = 1; i < t->n; i++) {
    double dt = t->time_s[i] - t->time_s[i - 1], v = t->speed_kmh[i] / 3.6;
    double a = t->accel_ms2 ? t->accel_ms2[i] : (v - t->speed_kmh[i - 1] / 3.6) / dt;
    double v0 = v - a * dt, grade = t->grade_pct ? t->grade_pct[i] / 100 : 0;
    double sin_slope = grade / sqrt(1 + grade * grade);
    double power = p->mass * g * sin_slope * v + 0.5 * (p->mass + p->inertia) * (v * v - v0 * v0) / dt +
                   0.5 * rho * p->area * p->cd * v * v * v + p->crr * g * p->mass * v + p->aux;
    double wh = (power > 0 ? power / p->eta_prop : power * p->eta_recup) * dt / 3600;
    if (wh > 0)
      used += wh;
    else
      regen -= wh;
    km += v * dt / 1000;
  }
  printf("%s %zu %.3f %.4f %.4f\n", t->id, t->n, km, used, regen);
  fcd_trip_free(t);
  return true;
}

static int sumo_energy(const char *params, const char *path) {
  sumo_ev p = {NAN_D, NAN_D, NAN_D, NAN_D, NAN_D, NAN_D, NAN_D, NAN_D};
  double radial = 0, unused = 0; /* cornering loss: not restated here */
  struct { const char *key; double *v; } keys[] = {
      {"vehicleMass", &p.mass}, {"internalMomentOfInertia", &p.inertia},
      {"frontSurfaceArea", &p.area}, {"airDragCoefficient", &p.cd},
      {"rollDragCoefficient", &p.crr}, {"constantPowerIntake", &p.aux},
      {"propulsionEfficiency", &p.eta_prop}, {"recuperationEfficiency", &p.eta_recup},
      {"radialDragCoefficient", &radial}, {"maximumBatteryCapacity", &unused},
      {"actualBatteryCapacity", &unused}};
  char *list = xstrdup(params), *save = NULL;
  for (char *kv = strtok_r(list, ",", &save); kv; kv = strtok_r(NULL, ",", &save)) {
    char *eq = strchr(kv, '=');
    size_t k = 0;
    if (eq)
      *eq = '\0';
    while (k < sizeof keys / sizeof *keys && strcmp(keys[k].key, kv) != 0)
      k++;
    if (!eq || k == sizeof keys / sizeof *keys || !parse_double(eq + 1, keys[k].v)) {
      fprintf(stderr, "fcd_test: bad parameter '%s'\n", kv);
      return 2;
    }
  }
  free(list);
  if (radial != 0) {
    fprintf(stderr, "fcd_test: radialDragCoefficient must be 0 (the cornering loss is not "
                    "restated here)\n");
    return 2;
  }
  for (size_t k = 0; k < sizeof keys / sizeof *keys; k++)
    if (isnan(*keys[k].v)) {
      fprintf(stderr, "fcd_test: parameter '%s' missing\n", keys[k].key);
      return 2;
    }
  fcd_options o = {sumo_trip, &p, false};
  printf("# id samples km used_wh regenerated_wh\n");
  return fcd_read(path, &o, NULL) ? 0 : 1;
}

int main(int argc, char **argv) {
  if (argc == 4 && strcmp(argv[1], "--sumo-energy") == 0)
    return sumo_energy(argv[2], argv[3]);
  if (argc == 3 && strcmp(argv[1], "--dump") == 0)
    return dump(argv[2]);
  if (argc == 3 && strcmp(argv[1], "--bench") == 0)
    return bench(argv[2]);
  if (argc == 3 && strcmp(argv[1], "--expat") == 0)
    return expat_only(argv[2]);
  if ((argc == 5 || argc == 6) && strcmp(argv[1], "--gen") == 0) {
    gen(stdout, atol(argv[2]), atol(argv[3]), atol(argv[4]), argc == 6 ? atol(argv[5]) : 0);
    return fflush(stdout) == 0 && !ferror(stdout) ? 0 : 1;
  }
  if (argc != 1) {
    fprintf(stderr, "usage: fcd_test [--dump FILE | --bench FILE | --expat FILE | --gen N SECONDS "
                    "LIFE [MAX]]\n");
    return 2;
  }
  diag_quiet_set(true);
  test_generated();
  test_flat_memory();
  test_stop_and_steal();
  if (failures)
    fprintf(stderr, "%d assertion(s) failed\n", failures);
  else
    printf("all fcd checks passed\n");
  return failures != 0;
}
