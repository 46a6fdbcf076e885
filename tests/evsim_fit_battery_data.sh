#!/bin/sh
# evsim_fit_battery_data (issue 15 #10): fit-battery on data that cannot
# determine the battery model wrote negative and zero resistances (with
# --capacity) or printed "capacity nan Ah".  Each kind of missing data is
# now an error that says what is missing, and nothing is written; a log
# that does determine it still fits.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim O=build/tests/evsim_fit_battery_data
rm -rf $O && mkdir -p $O
fail=0
# LOG FILE: 2000 s at 1 Hz; I(t), V(t), SOC(t) as awk expressions of t
mk() {
  awk -v ie="$2" -v se="$3" 'function f(e, t) {
      if (e == "c20") return 20; if (e == "sin") return 40 * sin(t / 30) + 10
      if (e == "pos") return 30 + 20 * sin(t / 30); if (e == "s80") return 80
      return 80 - t / 100 }
    BEGIN { print "time_s,speed_kmh,grade_pct,current_a,voltage_v,soc_pct"
      for (t = 0; t <= 2000; t++) { i = f(ie, t); s = f(se, t)
        printf "%d,30,0,%.3f,%.3f,%.3f\n", t, i, 360 - 0.08 * i - (80 - s) * 0.5, s } }' > $O/$1.csv
}
mk const c20 fall      # the issue's case: a constant current
mk nocharge pos fall   # never charges: R- is free
mk flatsoc sin s80     # SOC constant: K1..K4 collinear with K0
expect() { # NAME MESSAGE-REGEX ARGS...
  name=$1 pat=$2; shift 2
  $E fit-battery $O/$name.csv -o $O/$name.ini "$@" > $O/$name.out 2> $O/$name.err
  rc=$?
  if [ $rc -eq 1 ] && grep -q "error: fit-battery: $pat" $O/$name.err && [ ! -e $O/$name.ini ] &&
     ! grep -q nan $O/$name.out; then
    echo "ok   $name $*: $(grep error: $O/$name.err)"
  else
    echo "FAIL $name $*: exit $rc, $(ls $O/$name.ini 2>/dev/null)"; cat $O/$name.err $O/$name.out; fail=1
  fi
}
expect const "the current never varies (20 A on every sample)" --capacity 65
expect const "the current never varies"
expect nocharge "only 0 samples charge (I < 0): R- needs"
expect flatsoc "the SOC never varies by 1 pp"
# a log that determines the model: the simulator's own, with a little noise
# (noise-free, its cruises and stops are exactly straight lines of current,
# which the reader takes for logger fills, as it must: no real sensor
# draws one)
$E synth --vehicle models/leaf2011.ini --effect none --noise-a 0.05 --noise-v 0.01 \
  examples/trips/demo.csv -o $O/good.csv || fail=1
$E fit-battery $O/good.csv -o $O/good.ini > $O/good.out 2> $O/good.err || { echo "FAIL: good log"; cat $O/good.err; fail=1; }
rmse=$(sed -n 's/.*stage 2 (per bin) \([0-9.]*\) V on the fit data/\1/p' $O/good.out)
cap=$(sed -n 's/^capacity   \([0-9.]*\) Ah.*/\1/p' $O/good.out)
awk -v r="$rmse" -v c="$cap" 'BEGIN { exit !(r != "" && r < 0.5 && c > 64 && c < 66) }' &&
  $E run --vehicle models/leaf2011.ini examples/trips/demo.csv > /dev/null &&
  echo "ok   the simulator's own log: voltage RMSE $rmse V, capacity $cap Ah (65)" ||
  { echo "FAIL: good fit: rmse '$rmse', capacity '$cap'"; fail=1; }
exit $fail
