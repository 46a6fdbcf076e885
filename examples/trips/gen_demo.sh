#!/bin/sh
# Writes examples/trips/demo.csv, the demo trip of `make demo`: a synthetic
# 18-minute, 18.6 km drive at 1 Hz in evsim's canonical columns (time_s,
# speed_kmh, elevation_m).  Deterministic (no random numbers), so the
# committed CSV is exactly what this prints:
#     sh examples/trips/gen_demo.sh > examples/trips/demo.csv
# `gen_demo.sh HZ LAPS` samples at HZ and drives the route LAPS times (the
# 100 km, 10 Hz benchmark trip of `make bench-evsim` is `gen_demo.sh 10 6`).
#
#   0-350 s    urban stop-and-go: five stops, 30-50 km/h, one harsh stop
#              (50 km/h to 0 in 6 s, about 0.37 g peak)
#   350-640 s  a hill at 60 km/h: 60 m up and down over 2 km (raised
#              cosine in distance, peak grade about 9.4 %), braking to
#              40 km/h on the way down
#   640-1170 s motorway: 120 km/h with a slow-down to 90, exit, stop
#   1170-1200 s standstill
# Speed changes follow half-cosine ramps (finite jerk); elevation is rounded
# to 0.1 m like a GPS log.
LC_ALL=C awk -v hz="${1:-1}" -v laps="${2:-1}" 'BEGIN {
  pi = 3.14159265358979
  # segments: duration [s], speed at its end [km/h]
  n = split("10 0  10 40  25 40  8 0  15 0  " \
            "12 50  30 50  10 30  15 30  8 0  12 0  " \
            "8 30  20 30  6 0  20 0  " \
            "12 50  40 50  6 0  15 0  " \
            "10 45  30 45  8 0  20 0  " \
            "14 60  120 60  10 40  40 40  10 60  96 60  " \
            "25 100  15 120  180 120  15 90  40 90  15 120  60 120  25 60  15 0  " \
            "30 0", s, " +")
  H = 60; L = 1000                        # hill: up L metres, down L metres
  print "time_s,speed_kmh,elevation_m"
  i = 0; v0 = 0; d = 0; lap_t = 0
  for (lap = 0; lap < laps; lap++) {
    hill_start = -1
    for (k = 1; k < n; k += 2) {
      T = s[k] * hz; v1 = s[k + 1]
      for (j = 0; j < T; j++) {
        v = v0 + (v1 - v0) * (1 - cos(pi * j / T)) / 2
        if (hill_start < 0 && i / hz - lap_t >= 360) hill_start = d
        e = 120
        if (hill_start >= 0 && d > hill_start && d < hill_start + 2 * L)
          e += H * (1 - cos(pi * (d - hill_start) / L)) / 2
        if (hz == 1) printf "%d,%.2f,%.1f\n", i, v, e
        else printf "%.1f,%.2f,%.1f\n", i / hz, v, e
        d += v / 3.6 / hz; i++
      }
      v0 = v1
    }
    lap_t = i / hz
  }
  if (hz == 1) printf "%d,%.2f,%.1f\n", i, v0, 120
  else printf "%.1f,%.2f,%.1f\n", i / hz, v0, 120
}'
