#!/bin/sh
# --regen fuzzy has two sources of beta: the FLmRB compiled into evsim by
# `fclc compile` (the default) and models/flmrb.fcl read at run time by
# `--fis` (fclc's loader + runtime/fz_eval.c).  They must give byte-identical
# per-sample outputs: on the demo trip, and on a real 10 Hz TUM trip when
# ../shared is there.  Also: a FIS whose inputs use the signals' aliases
# works through --fis, and one with an input that is no signal is rejected.
# (Other signals and the state path: tests/evsim_fis_signals.sh.)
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
# another FIS (inputs named by aliases of the signals: accel, slope)
$E run --vehicle $V --fis tests/evsim/beta_two_rules.fcl examples/trips/demo.csv --json \
  > $O/two.json 2> $O/two.err || { echo "FAIL: --fis beta_two_rules.fcl"; fail=1; }
grep -q '"beta_mean": 0\.[0-9]' $O/two.json && echo "ok   --fis with another FIS (aliases)" ||
  { echo "FAIL: --fis beta_two_rules.fcl gave no beta"; fail=1; }
# an input that is no signal is an error naming it, and nothing runs
$E run --vehicle $V --fis tests/evsim/beta_unknown_input.fcl examples/trips/demo.csv > $O/bad.out 2> $O/bad.err
rc=$?
if [ $rc -eq 1 ] && [ ! -s $O/bad.out ] &&
   grep -q "error: input 'decel' of FUNCTION_BLOCK 'two_rules' is not a signal evsim provides" $O/bad.err &&
   grep -q "error: input 'j' of FUNCTION_BLOCK 'two_rules' is not a signal" $O/bad.err; then
  echo "ok   inputs that are no signal are rejected, each named"
else
  echo "FAIL: unknown inputs: exit $rc"; cat $O/bad.err; fail=1
fi
exit $fail
