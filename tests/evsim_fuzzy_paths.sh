#!/bin/sh
# --regen fuzzy has two sources of beta: the FLmRB compiled into evsim by
# `fclc compile` (the default) and models/flmrb.fcl read at run time by
# `--fis` (fclc's loader + runtime/fz_eval.c).  They must give byte-identical
# per-sample outputs: on the demo trip, and on a real 10 Hz TUM trip when
# ../shared is there.  Also: any FIS with three inputs works through --fis,
# and one without them is rejected.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim V=models/leaf2011.ini O=build/tests/evsim_fuzzy
mkdir -p $O
fail=0
same() { # name vehicle trip [trip options]
  name=$1 veh=$2 trip=$3; shift 3
  $E run --vehicle $veh --regen fuzzy "$@" $trip -o $O/$name.compiled > $O/$name.c.txt &&
  $E run --vehicle $veh --fis models/flmrb.fcl "$@" $trip -o $O/$name.runtime > $O/$name.r.txt ||
    { echo "FAIL $name: run failed"; fail=1; return; }
  grep -q "compiled by fclc" $O/$name.c.txt || { echo "FAIL $name: default is not the compiled FLmRB"; fail=1; }
  grep -q "run-time evaluator" $O/$name.r.txt || { echo "FAIL $name: --fis is not the run-time path"; fail=1; }
  n=$(awk -F, 'NR > 1 && $7 != "" { n++ } END { print n + 0 }' $O/$name.compiled)
  if cmp -s $O/$name.compiled $O/$name.runtime && [ "$n" -gt 0 ]; then
    echo "ok   $name: compiled and run-time FLmRB identical ($n braking samples)"
  else
    echo "FAIL $name: compiled and run-time FLmRB differ"; fail=1
  fi
}
same demo $V examples/trips/demo.csv
D=../shared/data/tum-bmw-i3
if [ -d $D ]; then
  same tum_A10 models/bmw_i3.ini $D/TripA10.csv --format tum-i3
else
  echo "note: no $D, real-trip comparison skipped"
fi
# another FIS (inputs not named a/jerk/inclination: taken in order)
$E run --vehicle $V --fis tests/evsim/beta_two_rules.fcl examples/trips/demo.csv --json \
  > $O/two.json 2> $O/two.err || { echo "FAIL: --fis beta_two_rules.fcl"; fail=1; }
grep -q "note: inputs not named a, jerk, inclination" $O/two.err || { echo "FAIL: no note"; fail=1; }
grep -q '"beta_mean": 0\.[0-9]' $O/two.json && echo "ok   --fis with another FIS" ||
  { echo "FAIL: --fis beta_two_rules.fcl gave no beta"; fail=1; }
$E run --vehicle $V --fis tests/evsim/beta_two_inputs.fcl examples/trips/demo.csv > /dev/null 2> $O/bad.err
rc=$?
if [ $rc -eq 1 ] && grep -q "error: --regen fuzzy needs a FIS with 3 inputs" $O/bad.err; then
  echo "ok   a 2-input FIS is rejected"
else
  echo "FAIL: 2-input FIS: exit $rc"; cat $O/bad.err; fail=1
fi
exit $fail
