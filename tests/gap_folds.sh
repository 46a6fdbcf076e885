#!/bin/sh
# gap_folds: k-fold cross-validation whose selection does not hang on the
# deal.  Under two fold seeds (--fold-seed 1 and 2), which deal the units
# to the folds differently, gap must select the same effects: on single
# injection logs (their 60 s blocks are the units), on six injection trips
# (the trips are), and where ../shared is present on the 19 winter trips
# with the heating withheld.  That the deals differ is checked too (the
# trips' folds in the JSON), so the test cannot pass by a seed that does
# nothing.  Then --folds: the number of folds is honoured, and bad values
# are refused.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
d=build/tests/gap_folds
rm -rf $d && mkdir -p $d
gap_base_trip $d/base.csv || { echo "skip: no base trip"; exit 77; }
fail=0
sel() { gap_selected "$1" | tr '\n' ' '; }
folds() { sed -n 's/.*"trip": "[^"]*", "role": "[a-z]*", "fold": \([0-9]*\).*/\1/p' "$1" | tr '\n' ' '; }
same() { # NAME GAP-ARGS...: the selection under seeds 1 and 2
  name=$1; shift
  for s in 1 2; do
    $GAP_EVSIM gap "$@" --fold-seed $s --json $d/$name.$s.json --quiet 2> $d/$name.$s.err ||
      { echo "FAIL $name: gap --fold-seed $s"; sed 's/^/    /' $d/$name.$s.err; fail=1; return; }
  done
  a=$(sel $d/$name.1.json) b=$(sel $d/$name.2.json)
  if [ "$a" = "$b" ]; then echo "ok   $name: seeds 1 and 2 select [$a]"
  else echo "FAIL $name: seed 1 selects [$a], seed 2 [$b]"; fail=1; fi
}
i=0
for spec in aux_load=1500 mass=250 rolling_resistance=1.3 aux_load=1200,mass=300 battery_resistance=1.5 none; do
  i=$((i + 1))
  $GAP_EVSIM synth --vehicle $GAP_VEH --effect $spec --noise-a 2 --noise-v 0.3 --seed $((20 + i)) \
    $d/base.csv -o $d/log$i.csv || { echo "FAIL: synth $spec"; exit 1; }
  same "one-trip-$spec" --vehicle $GAP_VEH $d/log$i.csv
done
# six trips, an 800 W load in each: the trips are the units
trips=
for s in 1 2 3 4 5 6; do
  $GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=800 --noise-a 2 --noise-v 0.3 --seed $((40 + s)) \
    $d/base.csv -o $d/trip$s.csv || { echo "FAIL: synth"; exit 1; }
  trips="$trips $d/trip$s.csv"
done
same six-trips --vehicle $GAP_VEH $trips
f1=$(folds $d/six-trips.1.json) f2=$(folds $d/six-trips.2.json)
[ -n "$f1" ] && [ "$f1" != "$f2" ] && echo "ok   six-trips: the deals differ (folds $f1/ $f2)" ||
  { echo "FAIL six-trips: the two seeds dealt the same folds ($f1)"; fail=1; }
grep -q '"folds": 5,' $d/six-trips.1.json || { echo "FAIL: six trips are not dealt to 5 folds"; fail=1; }
$GAP_EVSIM gap --vehicle $GAP_VEH $trips --folds 3 --json $d/k3.json --quiet 2> /dev/null &&
  grep -q '"folds": 3,' $d/k3.json && [ "$(folds $d/k3.json | tr ' ' '\n' | sort -u | grep -c .)" -eq 3 ] &&
  echo "ok   --folds 3: three folds" || { echo "FAIL: --folds 3"; fail=1; }
for bad in 1 21 2.5 x; do
  $GAP_EVSIM gap --vehicle $GAP_VEH $d/log1.csv --folds $bad > /dev/null 2> $d/bad.err
  [ $? -eq 2 ] && grep -q -- "--folds needs a whole number from 2 to 20" $d/bad.err ||
    { echo "FAIL: --folds $bad accepted"; fail=1; }
done
$GAP_EVSIM gap --vehicle $GAP_VEH $d/log1.csv --fold-seed -1 > /dev/null 2> $d/bad.err
[ $? -eq 2 ] || { echo "FAIL: --fold-seed -1 accepted"; fail=1; }
S=../shared/data/tum-bmw-i3
if [ -r $S/TripB02.csv ]; then
  same winter --vehicle models/bmw_i3.ini --format tum-i3 --map aux_w= $S/TripB*.csv
  f1=$(folds $d/winter.1.json) f2=$(folds $d/winter.2.json)
  [ "$f1" != "$f2" ] || { echo "FAIL winter: the two seeds dealt the same folds"; fail=1; }
  e1=$(gap_accessory $d/winter.1.json energy_kwh) e2=$(gap_accessory $d/winter.2.json energy_kwh)
  echo "     winter: accessory estimate $e1 kWh (seed 1), $e2 kWh (seed 2)"
else
  echo "note: no ../shared, the winter trips are not checked"
fi
exit $fail
