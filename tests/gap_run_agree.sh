#!/bin/sh
# gap_run_agree (issue 9): `evsim gap`'s baseline is `evsim run`'s model.
# They used to disagree on a log without soc_pct (run started it at 90 %
# SOC, gap at 100 %: current RMSE 1.40 against 1.83 A) because each had
# its own trip preparation and its own eq 1-12.  Now both prepare the trip
# in sim.c and simulate it with the runtime's kernel, and compare it with
# the log by one definition: the current RMSE, the measured and simulated
# battery energy and the SOC end error must be the same numbers, digit for
# digit (both print the shortest form that round-trips), on a log with
# soc_pct and on the same log without it, under full and fuzzy
# regeneration.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
d=build/tests/gap_run_agree
rm -rf $d && mkdir -p $d
gap_base_trip $d/base.csv || { echo "skip: no base trip"; exit 77; }
head -n 4501 $d/base.csv > $d/short.csv
$GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=800 --noise-a 2 --noise-v 0.3 --seed 5 \
  $d/short.csv -o $d/soc.csv || { echo "FAIL: synth"; exit 1; }
sed 's/,[^,]*$//' $d/soc.csv > $d/nosoc.csv   # soc_pct is the last column
fail=0
# the run's JSON: one key a line; gap's baseline: one line
runval() { sed -n "s/^  \"$2\": \([^,]*\),*$/\1/p" $1; }
gapval() { sed -n "s/.*\"baseline\": {[^}]*\"$2\": \([^,}]*\).*/\1/p" $1 | head -n 1; }
for log in soc nosoc; do
  for r in full fuzzy; do
    $GAP_EVSIM run --vehicle $GAP_VEH --regen $r $d/$log.csv --json > $d/$log.$r.run.json ||
      { echo "FAIL $log $r: run"; fail=1; continue; }
    $GAP_EVSIM gap --vehicle $GAP_VEH --regen $r --effects aux_load $d/$log.csv --quiet \
      --json $d/$log.$r.gap.json || { echo "FAIL $log $r: gap"; fail=1; continue; }
    line="$log $r:"
    for pair in current_rmse_a:rmse_current_a measured_total_kwh:energy_measured_kwh \
                simulated_total_kwh:energy_simulated_kwh energy_error_pct:energy_error_pct \
                soc_end_error_pp:soc_end_error_pp; do
      a=$(runval $d/$log.$r.run.json ${pair%%:*}) b=$(gapval $d/$log.$r.gap.json ${pair#*:})
      line="$line ${pair#*:} $a"
      if [ -z "$a" ] || [ "$a" != "$b" ]; then
        echo "FAIL $log $r: ${pair%%:*} is '$a' in run, ${pair#*:} '$b' in gap"; fail=1
      fi
    done
    echo "$line"
  done
done
# without soc_pct there is nothing to compare the SOC with: null in both
[ "$(runval $d/nosoc.full.run.json soc_end_error_pp)" = null ] ||
  { echo "FAIL: a SOC end error without a measured SOC"; fail=1; }
[ $fail -eq 0 ] && echo "ok   gap's baseline is evsim run's, with and without soc_pct, full and fuzzy"
exit $fail
