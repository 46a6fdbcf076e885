#!/bin/sh
# evsim_fastsim_i3: on the shared i3 trips, what the reference a user could
# pick instead predicts, beside evsim's calibrated car.  FASTSim's own i3
# (vehicle 15 made a BEV; tests/fastsim/i3_trips.csv, made by hand with
# FASTSim, README: the calibration loop) with the logged heating and A/C fed
# in: its battery energy per trip against the energy the log measured (V x I,
# as evsim sums it).  Checks, on the trips models/bmw_i3.ini was calibrated
# on, per season: FASTSim's median |error| is the README's (to 0.1 pp, so
# the README stays true as the reader changes), and evsim's calibrated model
# is better than FASTSim's (its median lower, each season).
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
D=../shared/data/tum-bmw-i3
need_shared $D/TripA01.csv $D/TripB27.csv
E=build/evsim
need_built $E
R=tests/fastsim/i3_trips.csv
O=build/tests/evsim_fastsim_i3
rm -rf $O; mkdir -p $O
FASTSIM_SUMMER=12.3 FASTSIM_WINTER=7.7   # README: FASTSim's medians, logged heating and A/C fed in
clean=$(sed -n '/^; CLEAN TRIPS/{n;s/^;   //p}' models/bmw_i3.ini)
[ -n "$clean" ] || { echo "FAIL: no clean trips in models/bmw_i3.ini's header"; exit 1; }
# shellcheck disable=SC2046
$E run --vehicle models/bmw_i3.ini --format tum-i3 --json-lines $(for t in $clean; do echo $D/Trip$t.csv; done) \
  > $O/run.jsonl 2> $O/run.err || { cat $O/run.err; echo "FAIL: evsim run"; exit 1; }
sed -n 's|.*"trip": *"[^"]*/Trip\([AB][0-9]*\)\.csv".*"measured_total_kwh": *\([^,]*\),.*"energy_error_pct": *\([^,]*\),.*|\1 \2 \3|p' \
  $O/run.jsonl > $O/evsim.txt
[ "$(wc -l < $O/evsim.txt)" -eq "$(echo $clean | wc -w)" ] ||
  { cat $O/evsim.txt; echo "FAIL: not every clean trip's energies"; exit 1; }
sed '/^#/d' $R | sed 1d | tr ',' ' ' | sed 's/^Trip//' > $O/fastsim.txt
awk -v ws=$FASTSIM_SUMMER -v ww=$FASTSIM_WINTER '
  function med(a, m,   i, j, t) {
    for (i = 2; i <= m; i++) for (j = i; j > 1 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t }
    return m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2 }
  function worst(a, m,   i, w) { for (i = 1; i <= m; i++) if (a[i] > w) w = a[i]; return w }
  FNR == NR { fs[$1] = $5; fc[$1] = $4; next }
  { if (!($1 in fs)) { print "FAIL: FASTSim has no Trip" $1; bad = 1; next }
    s = substr($1, 1, 1); e = 100 * ($2 - fs[$1]) / $2; c = 100 * ($2 - fc[$1]) / $2
    f[s, ++n[s]] = e < 0 ? -e : e; g[s, n[s]] = c < 0 ? -c : c; v[s, n[s]] = $3 < 0 ? -$3 : $3 }
  END {
    for (k = 0; k < 2; k++) {
      s = k ? "B" : "A"; m = n[s]
      for (i = 1; i <= m; i++) { a[i] = f[s, i]; b[i] = v[s, i]; h[i] = g[s, i] }
      name = k ? "winter" : "summer"
      printf "     %s, %d trips, median / worst |energy error|: FASTSim %.1f / %.1f %%, with its constant aux %.1f / %.1f %%; evsim %.2f / %.2f %%\n",
        name, m, med(a, m), worst(a, m), med(h, m), worst(h, m), med(b, m), worst(b, m)
      mf = med(a, m); me = med(b, m); want = k ? ww : ws
      if ((mf - want) ^ 2 <= 0.05 ^ 2) printf "ok   %s: FASTSim median |energy error| %.2f %% of %d trips (README %.1f)\n", name, mf, m, want
      else { printf "FAIL: %s: FASTSim median %.2f %%, the README says %.1f\n", name, mf, want; bad = 1 }
      if (me < mf) printf "ok   %s: evsim with models/bmw_i3.ini %.2f %% < FASTSim %.2f %%\n", name, me, mf
      else { printf "FAIL: %s: evsim %.2f %% is not below FASTSim %.2f %%\n", name, me, mf; bad = 1 }
    }
    exit bad }' $O/fastsim.txt $O/evsim.txt
