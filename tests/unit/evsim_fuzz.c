/* evsim_fuzz.c: libFuzzer targets for evsim's readers (`make fuzz-evsim`).
 * One file, three targets, chosen at compile time:
 *   -DFUZZ_TRIP  the input is a trip log (read as --format tum-i3 when it
 *                starts with 'T', as the i3 logs' "Time [s]" does, as
 *                --format fastsim when it starts with 'c', as FASTSim's
 *                "cycSecs" does, else canonical): trip_read_fp (CSV,
 *                libcsv), then
 *                sig_derive (acceleration, jerk, grade), sim_prepare (gap's
 *                whole-trip preparation) and sim_run (run's, in pieces)
 *                with the test car on the runtime's kernel, so the
 *                whole path to the model sees it;
 *   -DFUZZ_INI   the input is a vehicle file: vehicle_load_text (inih);
 *   -DFUZZ_MAP   the input is a --map SPEC applied to a fixed log.
 * With -DFUZZ_REPLAY (and no libFuzzer) each is a program that runs the
 * files it is given through the target: make check builds them with the
 * project's compiler, and tests/evsim_fuzz_regress.sh replays the kept
 * inputs through them.
 * Every input must end in a verdict (true or false) with no crash, leak
 * or undefined behaviour, and a trip that is read must simulate to finite
 * numbers with the SOC never above 100 %.  Diagnostics are dropped (diag_set_output(NULL)). */
#include "evsim.h" /* first: it sets _POSIX_C_SOURCE (fmemopen) */

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* the targets run --regen full: no beta source (beta.c needs fclc's loader) */
bool beta_open(beta_source *b, const char *fis_path)
{
  (void)b, (void)fis_path;
  return false;
}
void beta_close(beta_source *b) { (void)b; }

#if defined(FUZZ_TRIP) || defined(FUZZ_MAP)
static void check_trip(trip *t)
{
  static sim_model m;
  static bool loaded;
  if (!loaded) {
    trip_setup s;
    trip_setup_init(&s);
    s.vehicle = "tests/evsim/car.ini";
    diag_set_output(stderr);
    if (!sim_model_open(&m, &s)) abort();
    diag_set_output(NULL);
    loaded = true;
  }
  sig_derive(t, &signal_defaults);
  sim_trip st;
  sim_prepare(&st, &m, t, NAN_D, SIM_BETA_POSSIBLE);
  sample *s = xmalloc((t->n ? t->n : 1) * sizeof *s);
  run_totals tot;
  sim_run(&m, t, NAN_D, s, &tot);
  for (size_t i = 0; i < t->n; i++)
    if (!isfinite(s[i].current_a) || !isfinite(s[i].soc_pct) || s[i].soc_pct > 100 + 1e-9) abort();
  if (!isfinite(tot.st.e_battery_j)) abort();
  free(s);
  sim_trip_free(&st);
}
#endif

#ifdef FUZZ_MAP
/* a log whose header has the awkward names real logs have */
static const char map_log[] =
    "Time [s];Velocity [km/h]]];Coolant +500 [l/h];a-b;x*y;Ambient [\xb0""C];I\n"
    "0;0;1;2;3;4;5\n1;10;1;2;3;4;-5\n2;20;1;2;3;4;6\n3;21;1;2;3;4;7\n";
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  diag_set_output(NULL);
  diag_quiet_set(true);
  char *text = malloc(size + 1);
  if (!text) return 0;
  memcpy(text, data, size);
  text[size] = 0;
#ifdef FUZZ_TRIP
  trip_options opt = {.format = size && data[0] == 'T'   ? FMT_TUM_I3
                                : size && data[0] == 'c' ? FMT_FASTSIM
                                                         : FMT_CANONICAL,
                      .max_gap_s = 5};
  FILE *fp = fmemopen(text, size ? size : 1, "rb");
  trip t;
  if (fp) {
    if (trip_read_fp(&t, "fuzz.csv", fp, &opt)) check_trip(&t);
    trip_free(&t);
    fclose(fp);
  }
#elif defined(FUZZ_INI)
  vehicle veh;
  vehicle_load_text(&veh, "tests/evsim/fuzz.ini", text, size);
  vehicle_free(&veh);
#elif defined(FUZZ_MAP)
  trip_options opt = {.format = FMT_CANONICAL, .map = text, .max_gap_s = 5};
  char log[sizeof map_log];
  memcpy(log, map_log, sizeof log);
  FILE *fp = fmemopen(log, sizeof log - 1, "rb");
  trip t;
  if (fp) {
    if (trip_read_fp(&t, "map.csv", fp, &opt)) check_trip(&t);
    trip_free(&t);
    fclose(fp);
  }
#else
#error "define FUZZ_TRIP, FUZZ_INI or FUZZ_MAP"
#endif
  free(text);
  return 0;
}

#ifdef FUZZ_REPLAY
int main(int argc, char **argv)
{
  for (int i = 1; i < argc; i++) {
    FILE *f = fopen(argv[i], "rb");
    if (!f) {
      fprintf(stderr, "evsim_fuzz: cannot open '%s'\n", argv[i]);
      return 2;
    }
    size_t cap = 1 << 16, n = 0;
    uint8_t *buf = xmalloc(cap);
    for (size_t got; (got = fread(buf + n, 1, cap - n, f)) > 0;) {
      n += got;
      if (n == cap) buf = xrealloc(buf, cap *= 2);
    }
    fclose(f);
    LLVMFuzzerTestOneInput(buf, n);
    free(buf);
  }
  return 0;
}
#endif
