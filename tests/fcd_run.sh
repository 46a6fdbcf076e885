#!/bin/sh
# fcd_run: evsim's commands on SUMO fcd-output (--format sumo-fcd).
#  - run --json-lines streams a generated file: one line per trip, as many
#    as the reader delivers, each byte for byte the line of the same trip
#    read alone as FILE#ID@K (the single-trip path every command takes);
#  - SUMO's acceleration is what the model gets: zeroing the attribute
#    changes the traction energy, dropping it (derived from speed instead)
#    changes it by under 2 % on smooth driving;
#  - a truncated and a malformed file: exit 1, `file:line: error:` with the
#    byte offset, a line for every trip completed before the error, error
#    lines for the trips in flight and the file;
#  - the table of run's text, its fleet summary with --compare-regen, and
#    evsim summary of the JSON lines agree on the fleet's totals;
#  - --map, a whole file given to -o or to batch, FILE#ID of an absent
#    vehicle: errors.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/evsim build/fcd_test
d=build/tests/fcd_run
rm -rf $d && mkdir -p $d
E=build/evsim
V="--vehicle models/leaf2011.ini"
fail=0
build/fcd_test --gen 8 400 90 > $d/gen.xml
build/fcd_test --dump $d/gen.xml > $d/dump.txt 2>/dev/null
ntrips=$(grep -c '^trip ' $d/dump.txt)
$E run $V --regen fuzzy --format sumo-fcd $d/gen.xml --json-lines > $d/all.jsonl 2>$d/all.err ||
  { echo "FAIL: run --json-lines on a good file"; cat $d/all.err; fail=1; }
[ "$(wc -l < $d/all.jsonl)" -eq "$ntrips" ] ||
  { echo "FAIL: $(wc -l < $d/all.jsonl) lines for $ntrips trips"; fail=1; }
# each line against the same vehicle's trip read alone
sed 's/.*"vehicle_id": "\([^"]*\)".*/\1/' $d/all.jsonl | sort | uniq -c |
while read -r n id; do
  k=1
  while [ $k -le "$n" ]; do
    $E run $V --regen fuzzy --format sumo-fcd "$d/gen.xml#$id@$k" --json-lines 2>/dev/null
    k=$((k + 1))
  done
done > $d/one.jsonl
sort $d/all.jsonl > $d/a.sorted
sort $d/one.jsonl > $d/o.sorted
cmp -s $d/a.sorted $d/o.sorted || { echo "FAIL: streamed lines differ from FILE#ID@K's"; fail=1; }
echo "$ntrips trips streamed, each the same line as read alone"

# SUMO's acceleration is used
field() { sed "s/.*\"$2\": \([^,}]*\).*/\1/" "$1" | awk '{ s += $1 } END { printf "%.6f\n", s }'; }
sed 's/acceleration="[-0-9.]*"/acceleration="0.00"/' $d/gen.xml > $d/a0.xml
sed 's/ acceleration="[-0-9.]*"//' $d/gen.xml > $d/anone.xml
$E run $V --format sumo-fcd $d/gen.xml --json-lines > $d/g.jsonl 2>/dev/null
$E run $V --format sumo-fcd $d/a0.xml --json-lines > $d/a0.jsonl 2>/dev/null
$E run $V --format sumo-fcd $d/anone.xml --json-lines > $d/anone.jsonl 2>$d/anone.err
grep -q "acceleration to be derived from speed" $d/anone.err || { echo "FAIL: no note on the missing acceleration"; fail=1; }
tg=$(field $d/g.jsonl traction_kwh) t0=$(field $d/a0.jsonl traction_kwh) tn=$(field $d/anone.jsonl traction_kwh)
awk -v g="$tg" -v z="$t0" -v n="$tn" 'BEGIN {
  printf "traction: SUMO acceleration %.4f kWh, zeroed %.4f, derived from speed %.4f\n", g, z, n
  if ((g - z) / g < 0.05 || (g - z) / g > -0.05 && g == z) { print "FAIL: zeroing the acceleration changed little"; exit 1 }
  d = (n - g) / g; if (d < 0) d = -d
  if (d > 0.02) { print "FAIL: the derived acceleration is not close to SUMO'"'"'s"; exit 1 } }' || fail=1

# bad files: completed trips reported, in-flight ones and the file as error lines
for f in truncated_step malformed; do
  $E run $V --format sumo-fcd tests/fcd/$f.xml --json-lines > $d/$f.jsonl 2>$d/$f.err
  rc=$?
  [ $rc -eq 1 ] || { echo "FAIL $f: exit $rc, not 1"; fail=1; }
  grep -q "^tests/fcd/$f.xml:[0-9]*:[0-9]*: error: .*byte [0-9]*" $d/$f.err ||
    { echo "FAIL $f: no file:line:col: error: with the byte offset"; cat $d/$f.err; fail=1; }
  nerr=$(grep -c '"error"' $d/$f.jsonl)
  [ "$(tail -n 1 $d/$f.jsonl | grep -c '^{"trip": "tests/fcd/'$f'.xml", "error": ')" -eq 1 ] ||
    { echo "FAIL $f: the file's error line is not last"; fail=1; }
  echo "$f: exit 1, $(($(wc -l < $d/$f.jsonl) - nerr)) trips reported, $nerr error lines"
done
# the truncated file's completed trip must be there: cut a good file after
# the first trip ends and before the end
awk '/<\/timestep>/ { n++ } { print } n == 150 { exit }' $d/gen.xml > $d/cut.xml
build/fcd_test --dump $d/cut.xml 2>/dev/null | grep "^trip .* end left" | wc -l > $d/cut.n
$E run $V --format sumo-fcd $d/cut.xml --json-lines > $d/cut.jsonl 2>/dev/null
[ $? -eq 1 ] || { echo "FAIL: a cut file exited 0"; fail=1; }
ok=$(grep -c '"trip_end": "left"' $d/cut.jsonl)
[ "$ok" -eq "$(cat $d/cut.n)" ] && [ "$ok" -gt 3 ] ||
  { echo "FAIL: $ok trips reported of the $(cat $d/cut.n) completed before the cut"; fail=1; }
grep '"trip_end": "left"' $d/cut.jsonl | sed 's|fcd_run/cut.xml|fcd_run/gen.xml|' | sort > $d/cut.sorted
sort $d/g.jsonl > $d/g.sorted
[ -z "$(comm -23 $d/cut.sorted $d/g.sorted)" ] ||
  { echo "FAIL: a trip completed before the cut differs from the full file's"; fail=1; }
echo "cut file: the $ok trips completed before the cut reported as in the full file"

# the text table, its fleet summary, and evsim summary of the lines
$E run $V --format sumo-fcd --compare-regen $d/gen.xml > $d/table.txt 2>/dev/null ||
  { echo "FAIL: run's table"; fail=1; }
[ "$(grep -c '^veh[0-9]' $d/table.txt)" -eq "$ntrips" ] || { echo "FAIL: table rows"; fail=1; }
$E run $V --format sumo-fcd --compare-regen $d/gen.xml --json-lines > $d/cr.jsonl 2>/dev/null
$E summary $d/cr.jsonl > $d/sum.txt || { echo "FAIL: evsim summary"; fail=1; }
grep '^fleet\|^energy\|^  fuzzy\|^  full\|^  none' $d/table.txt > $d/t.sum
grep '^fleet\|^energy\|^  fuzzy\|^  full\|^  none' $d/sum.txt > $d/s.sum
diff $d/t.sum $d/s.sum || { echo "FAIL: run's fleet summary and evsim summary differ"; fail=1; }
grep -q "^fleet    $ntrips trips (0 failed)" $d/sum.txt || { echo "FAIL: summary trips"; cat $d/sum.txt; fail=1; }
awk '/^  fuzzy/ { f = $4 } /^  full/ { u = $5 } /^  none/ { n = $4 }
  END { if (!(n == 0 && f > 0 && u > f)) { print "FAIL: recovered none " n ", fuzzy " f ", full " u; exit 1 } }' \
  $d/sum.txt || fail=1

# errors
$E run $V --format sumo-fcd --map speed_kmh=x $d/gen.xml 2>/dev/null; [ $? -eq 2 ] || { echo "FAIL: --map accepted"; fail=1; }
$E run $V --format sumo-fcd -o $d/x.csv $d/gen.xml 2>/dev/null; [ $? -eq 2 ] || { echo "FAIL: -o with a whole file"; fail=1; }
$E run $V --format sumo-fcd "$d/gen.xml#nope" 2>$d/nope.err; [ $? -eq 1 ] &&
  grep -q "error: no vehicle 'nope' in the file" $d/nope.err || { echo "FAIL: an absent vehicle"; fail=1; }
$E run $V --format sumo-fcd "$d/gen.xml" --json 2>/dev/null; [ $? -eq 2 ] || { echo "FAIL: --json with a whole file"; fail=1; }
echo "$d/gen.xml --format sumo-fcd" > $d/m.txt
$E batch $V $d/m.txt > $d/b.jsonl 2>$d/b.err; [ $? -eq 1 ] && grep -q "is a whole fcd file" $d/b.jsonl ||
  { echo "FAIL: batch with a whole fcd file"; fail=1; }
# a single-trip command on a vehicle: gap needs current, says so
$E gap $V --format sumo-fcd "$d/gen.xml#veh3" --quiet 2>$d/gap.err; [ $? -eq 1 ] &&
  grep -q "gap needs a measured 'current_a' channel" $d/gap.err || { echo "FAIL: gap on a SUMO vehicle"; cat $d/gap.err; fail=1; }
[ $fail -eq 0 ] && echo "sumo-fcd through run, summary, batch and gap as expected"
exit $fail
