#!/bin/sh
# gap_progress: `evsim gap --progress` says on stderr what it is doing --
# the trip being read, the effect being cross-validated -- with the time
# spent and an estimate of the time left, and writes none of it to
# stdout; without --progress, and stderr not a terminal, it is silent.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
d=build/tests/gap_progress
rm -rf $d && mkdir -p $d
gap_base_trip $d/base.csv || { echo "skip: no base trip"; exit 77; }
for s in 1 2; do
  $GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=900 --noise-a 2 --seed $s $d/base.csv \
    -o $d/trip$s.csv || { echo "FAIL: synth"; exit 1; }
done
fail=0
$GAP_EVSIM gap --vehicle $GAP_VEH $d/trip1.csv $d/trip2.csv --progress > $d/out.txt 2> $d/err.txt ||
  { echo "FAIL: gap --progress"; cat $d/err.txt; exit 1; }
for pat in "^gap: reading $d/trip1.csv (1 of 2) " "^gap: reading $d/trip2.csv (2 of 2) " \
           "^gap: round 1: cross-validating aux_load ([0-9]* of [0-9]*) ([0-9.]* s, about [0-9]* s left)$" \
           "^gap: the energy of each effect"; do
  grep -q "$pat" $d/err.txt && echo "ok   stderr has: $pat" ||
    { echo "FAIL: no line matching '$pat' on stderr:"; sed 's/^/    /' $d/err.txt; fail=1; }
done
grep -q '^gap: reading' $d/out.txt && { echo "FAIL: progress on stdout"; fail=1; }
grep -q '^which' $d/out.txt || { echo "FAIL: no report on stdout"; fail=1; }
$GAP_EVSIM gap --vehicle $GAP_VEH $d/trip1.csv --quiet 2> $d/quiet.txt < /dev/null
grep -q '^gap: ' $d/quiet.txt && { echo "FAIL: progress without --progress, stderr not a terminal"; fail=1; }
[ $fail -eq 0 ] && echo "ok   $(grep -c '^gap: ' $d/err.txt) progress lines; none without --progress"
exit $fail
