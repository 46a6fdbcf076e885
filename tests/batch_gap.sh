#!/bin/sh
# batch_gap: evsim gap over a fleet.  Four synthetic logs (evsim synth: an
# accessory load of 400 W and of 700 W, 200 kg of extra mass, nothing) and
# one that fails: `gap --per-trip`, `batch --command gap -j 2` and GNU
# parallel running `gap --json-lines` give the same bytes, one line per
# trip (the failed one an error line, exit 1); gap's own options pass
# through batch; `evsim summary` counts the effects selected (aux_load in
# 2 of 5 lines, mass in 1, nothing for the clean log) and gives their
# parameters' distribution (aux_load's power between the two injected).
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
need_built build/evsim
d=build/tests/batch_gap
rm -rf $d && mkdir -p $d
E=build/evsim
V=models/leaf2011.ini
fail=0
gap_base_trip $d/base.csv || { echo "FAIL: no base trip"; exit 1; }
for s in aux_load=400 aux_load=700 mass=200 none; do
  $E synth --vehicle $V --effect $s --noise-a 2 --noise-v 0.3 --seed 3 $d/base.csv \
    -o $d/$(echo $s | tr = _).csv || { echo "FAIL: synth $s"; exit 1; }
done
printf '%s\n' $d/aux_load_400.csv $d/aux_load_700.csv tests/evsim/t_nan.csv $d/mass_200.csv \
  $d/none.csv > $d/m.txt
$E gap --vehicle $V --per-trip $(cat $d/m.txt) > $d/per.jsonl 2>$d/per.err
rc=$?
[ $rc -eq 1 ] || { echo "FAIL: gap --per-trip with a failing log exited $rc"; fail=1; }
[ "$(wc -l < $d/per.jsonl)" -eq 5 ] || { echo "FAIL: $(wc -l < $d/per.jsonl) lines for 5 trips"; fail=1; }
sed -n 3p $d/per.jsonl | grep -q '^{"trip": "tests/evsim/t_nan.csv", "error": "tests/evsim/t_nan.csv:3:3: error: ' ||
  { echo "FAIL: the failed trip's line"; fail=1; }
$E batch --command gap -j 2 --vehicle $V $d/m.txt > $d/batch.jsonl 2>/dev/null
[ $? -eq 1 ] || { echo "FAIL: batch --command gap exit status"; fail=1; }
cmp $d/per.jsonl $d/batch.jsonl || { echo "FAIL: batch --command gap differs from gap --per-trip"; fail=1; }
if command -v parallel >/dev/null; then
  parallel -k -j2 "$E gap --vehicle $V --json-lines {=uq=}" :::: $d/m.txt > $d/par.jsonl 2>/dev/null
  [ $? -eq 1 ] || { echo "FAIL: parallel's exit status is not 1 failed job"; fail=1; }
  cmp $d/per.jsonl $d/par.jsonl || { echo "FAIL: GNU parallel's gap lines differ"; fail=1; }
else
  echo "(GNU parallel is not installed: its half of the comparison is left out)"
fi
# gap's options through batch
$E gap --vehicle $V --effects aux_load,mass --per-trip $d/aux_load_400.csv $d/none.csv > $d/eff1.jsonl
printf '%s\n' $d/aux_load_400.csv $d/none.csv | $E batch --command gap --effects aux_load,mass \
  --vehicle $V - > $d/eff2.jsonl
cmp $d/eff1.jsonl $d/eff2.jsonl || { echo "FAIL: --effects through batch"; fail=1; }
$E batch --command gap --bogus 1 --vehicle $V $d/m.txt > /dev/null 2>&1
[ $? -eq 2 ] || { echo "FAIL: a bad gap option is not a usage error"; fail=1; }
# the fleet summary
$E summary $d/per.jsonl > $d/sum.txt || { echo "FAIL: evsim summary"; fail=1; }
cat $d/sum.txt
awk '/^  aux_load / { a = $2; lo = $6; hi = $10 } /^  mass / { m = $2; kg = $8 }
     /^failed / { f = $2 } /none.csv .*selected:$/ { clean = 1 }
  END { if (a != 2 || m != 1 || f != 1 || !clean) { print "FAIL: selections", a, m, f, clean; exit 1 }
        if (!(lo > 340 && lo < 480 && hi > 600 && hi < 800)) { print "FAIL: aux_load power range", lo, hi; exit 1 }
        if (!(kg > 160 && kg < 240)) { print "FAIL: mass", kg; exit 1 } }' $d/sum.txt || fail=1
$E summary --json $d/per.jsonl > $d/sum.json || fail=1
grep -q '"name": "aux_load", "selected": 2' $d/sum.json || { echo "FAIL: summary --json"; fail=1; }
exit $fail
