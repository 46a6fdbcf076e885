/* fcd.h: SUMO's fcd-output (floating car data) XML, streamed into trips.
 *
 * SUMO writes `--fcd-output F.xml` as
 *
 *   <fcd-export>
 *     <timestep time="12.00">
 *       <vehicle id="veh0" x=".." y=".." z=".." angle=".." type="ev" speed="13.41"
 *                pos=".." lane=".." slope="1.20" acceleration="-0.84"/> ...
 *     </timestep> ...
 *   </fcd-export>
 *
 * (z only on a network with elevation, acceleration with
 * --fcd-output.acceleration, time as hh:mm:ss with --human-readable-time).
 * fcd_read parses it with expat in fixed-size chunks, never the whole file,
 * and hands each vehicle's trip to a callback as soon as the trip is over:
 * when the vehicle is absent from a timestep (it arrived, was teleported or
 * left the output's filter: a vehicle that comes back starts a new trip) or
 * when the file ends.  Memory is the vehicles in flight times their samples
 * so far, never the file.
 *
 * Which optional attributes a file has is decided by its first vehicle and
 * said in one note per file; every later vehicle must have them too.  The
 * road comes from 'slope' (the lane slope SUMO's own battery device uses)
 * where present, else from the elevation 'z', else it is flat.
 *
 * Errors are `file:line: error:` (evsim's diagnostics): XML that is not
 * well formed or is truncated (with expat's column and byte offset), a
 * missing or non-numeric attribute, a negative speed, time that does not
 * increase, a vehicle twice in one timestep.  Trips completed before the
 * first error have been delivered; the trips in flight at it are delivered
 * with end FCD_END_ERROR, holding the samples before it; after it nothing
 * more is delivered, and the rest of a well-formed file is still checked so
 * that further errors are listed, up to DIAG_MAX_ERRORS.
 */
#ifndef EVSIM_FCD_H
#define EVSIM_FCD_H

#include <stdbool.h>
#include <stddef.h>

/* How a trip ended.  X(enum, name) */
#define FCD_ENDS(X)                                                         \
  X(LEFT, "left")   /* absent from a later timestep                      */ \
  X(END, "end")     /* still present at the end of a complete file       */ \
  X(ERROR, "error") /* in flight at the file's first error: the samples  \
                       before it                                         */

typedef enum {
#define X(e, name) FCD_END_##e,
  FCD_ENDS(X)
#undef X
  FCD_END_COUNT
} fcd_end;
extern const char *const fcd_end_name[FCD_END_COUNT];

/* Where the road grade comes from, per file.  X(enum, name) */
#define FCD_ROADS(X)                                                        \
  X(SLOPE, "slope")         /* grade_pct = 100 tan(slope in degrees)     */ \
  X(ELEVATION, "elevation") /* no slope: elevation_m from z; the caller  \
                               derives the grade (grade_pct is NULL)     */ \
  X(FLAT, "flat")           /* neither: grade_pct is all zeros           */

typedef enum {
#define X(e, name) FCD_ROAD_##e,
  FCD_ROADS(X)
#undef X
  FCD_ROAD_COUNT
} fcd_road;
extern const char *const fcd_road_name[FCD_ROAD_COUNT];

/* One vehicle's trip, in evsim's canonical units.  The callback owns it:
 * it frees it with fcd_trip_free, and may keep it or take its arrays
 * (setting the pointers to NULL) first.  Arrays are exactly n long. */
typedef struct fcd_trip_s {
  char *id;              /* the vehicle's id                              */
  char *type;            /* its vType ("" when the file has no type)      */
  size_t n;              /* samples, >= 1                                 */
  double *time_s;        /* strictly increasing                           */
  double *speed_kmh;     /* SUMO's speed (m/s) times 3.6                  */
  double *accel_ms2;     /* SUMO's acceleration; NULL when absent         */
  double *grade_pct;     /* NULL when the road is FCD_ROAD_ELEVATION      */
  double *elevation_m;   /* z; NULL when absent                           */
  long *line;            /* the line of each sample's <vehicle> element   */
  fcd_end end;
} fcd_trip;

/* Called once per trip, in the order the trips end (trips that end at the
 * same timestep in the order they began).  Returning false stops the read:
 * fcd_read then frees the trips in flight without delivering them. */
typedef bool (*fcd_trip_fn)(void *ctx, fcd_trip *t);

typedef struct {
  fcd_trip_fn on_trip;   /* NULL: trips are read, checked and dropped     */
  void *ctx;
  bool progress;         /* a progress line on stderr when it is a tty    */
} fcd_options;

/* What a read saw (filled in also when it fails). */
typedef struct {
  unsigned long long bytes;  /* read from the file                        */
  long lines;                /* lines parsed                              */
  size_t timesteps, samples; /* <timestep> and <vehicle> elements         */
  size_t trips;              /* delivered                                 */
  size_t in_flight_max;      /* most vehicles in flight at once           */
  size_t held_max;           /* most samples held in memory at once       */
  bool has_accel, has_slope, has_z, has_type;
  fcd_road road;
  double time_first, time_last; /* first and last timestep (NaN: none)    */
} fcd_stats;

/* Reads PATH ("-": standard input).  True when the whole file was read
 * without an error and the callback never stopped it.  st may be NULL. */
bool fcd_read(const char *path, const fcd_options *opt, fcd_stats *st);
void fcd_trip_free(fcd_trip *t);

#endif
