#!/bin/sh
# gap_undo: the selection never leaves the battery energy error larger in
# magnitude than the baseline's.  `evsim synth --torque` logs the motor
# torque with 1500 W of accessory load and a road load R times the
# vehicle's: given the logged drive, gap recovers the 1500 W, but the
# model's own drive side is too heavy by (1 - R) of the rolling
# resistance, so the prediction with the accessory load overshoots.  Over
# R = 0.50 .. 0.70 (step 0.01) the overshoot goes from worse than the baseline by more
# than the per-effect held-out check allows (held back), through the band
# where only the final check catches it, to better than the baseline.  On
# every R: |final| <= |baseline| (+ 1e-4 points of rounding), and where a
# round was undone the JSON and the text say so consistently (a note, the
# effect "undone" and not selected, the accessory not in the model).  At
# least one R must need the undo, or the test would prove nothing.  Then
# two rounds (capacity and aux_load): undone from the last one.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
need_built "$GAP_EVSIM"
d=build/tests/gap_undo
rm -rf $d && mkdir -p $d
gap_base_trip $d/base.csv || { echo "FAIL: no base trip"; exit 1; }
fail=0 fired=0 kept=0
# check JSON TEXT NAME: the invariant and the consistency of an undo
check() {
  e0=$(sed -n 's/^ *"baseline": {[^}]*"energy_error_pct": \([^,}]*\).*/\1/p' "$1" | head -n 1)
  e1=$(sed -n 's/^ *"final": {[^}]*"energy_error_pct": \([^,}]*\).*/\1/p' "$1" | head -n 1)
  notes=$(sed -n 's/^ *"notes": \[\(.*\)\],$/\1/p' "$1")
  sel=$(gap_selected "$1" | tr '\n' ' ')
  echo "$3: energy error $e0 -> $e1 %, selected [${sel}], notes [${notes}]"
  awk -v a="$e0" -v b="$e1" 'BEGIN { if (a < 0) a = -a; if (b < 0) b = -b; exit !(b <= a + 1e-4) }' ||
    { echo "FAIL $3: the energy error grew"; fail=1; }
  for e in $(grep '"undone": true' "$1" | sed 's/^    {"name": "\([a-z_]*\)".*/\1/'); do
    [ -n "$notes" ] || { echo "FAIL $3: $e undone without a note"; fail=1; }
    [ "$(gap_field "$(gap_effect_line "$1" $e)" selected)" = false ] ||
      { echo "FAIL $3: $e undone but selected"; fail=1; }
    grep -q "^  $e .*\[undone with round" "$2" || { echo "FAIL $3: the text does not mark $e undone"; fail=1; }
  done
  if [ -n "$notes" ]; then
    grep -q '^note: round [0-9]* (.*) undone: with it the battery energy error grew' "$2" ||
      { echo "FAIL $3: no note in the text report"; fail=1; }
  fi
}
for R in $(seq -f %.2f 0.50 0.01 0.70); do
  $GAP_EVSIM synth --vehicle $GAP_VEH --torque --effect aux_load=1500,rolling_resistance=$R \
    --noise-a 2 --noise-v 0.3 --seed 7 $d/base.csv -o $d/r$R.csv || { echo "FAIL $R: synth"; fail=1; continue; }
  $GAP_EVSIM gap --vehicle $GAP_VEH --effects aux_load $d/r$R.csv --json $d/r$R.json > $d/r$R.txt ||
    { echo "FAIL $R: gap"; fail=1; continue; }
  check $d/r$R.json $d/r$R.txt "R=$R"
  l=$(gap_effect_line $d/r$R.json aux_load)
  if [ "$(gap_field "$l" undone)" = true ]; then
    fired=$((fired + 1))
    grep -q '"notes": \["round 1 (aux_load) undone' $d/r$R.json || { echo "FAIL $R: the note"; fail=1; }
    [ "$(gap_accessory $d/r$R.json in_model)" = false ] || { echo "FAIL $R: accessory in the model"; fail=1; }
    case $(gap_verdict $d/r$R.json) in
    "an accessory load is seen, but not added to the model") ;;
    *) echo "FAIL $R: verdict '$(gap_verdict $d/r$R.json)'"; fail=1 ;;
    esac
    # the final model is the baseline: what --write-vehicle would write
    [ "$e0" = "$e1" ] || { echo "FAIL $R: all undone, but final differs from baseline"; fail=1; }
  elif [ "$(gap_field "$l" selected)" = true ]; then
    kept=$((kept + 1))
  fi
done
echo "the undo fired on $fired of 21 road loads; aux_load kept on $kept"
[ $fired -ge 1 ] || { echo "FAIL: no case needed the undo"; fail=1; }
[ $kept -ge 1 ] || { echo "FAIL: the undo fired where the energy error shrank too"; fail=1; }

# two rounds, aux_load then capacity: the last round goes first; here the
# first must go too
$GAP_EVSIM synth --vehicle $GAP_VEH --torque --effect aux_load=400,capacity=50,rolling_resistance=0.88 \
  --noise-a 2 --noise-v 0.3 --seed 7 $d/base.csv -o $d/two.csv &&
  $GAP_EVSIM gap --vehicle $GAP_VEH --effects aux_load,capacity $d/two.csv --json $d/two.json > $d/two.txt ||
  { echo "FAIL two: synth or gap"; fail=1; }
check $d/two.json $d/two.txt "two rounds"
grep -q '"notes": \["round 2 (capacity) undone[^"]*", "round 1 (aux_load) undone' $d/two.json ||
  { echo "FAIL two: not undone from the last round"; fail=1; }
exit $fail
