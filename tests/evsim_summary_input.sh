#!/bin/sh
# evsim_summary_input: what `evsim summary` reads.  The pretty JSON of `run
# --json` (one object, or an array of several trips) gives the same summary
# as the same trips' JSON lines; a JSON line cut short is an error at its
# line and the lines after it still count; a run record without a figure
# the summary adds up is an error (not a NaN or a wrapped count); a pretty
# value that never ends is an error at the line it begins.  Exit 1 on each.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/evsim
d=build/tests/evsim_summary_input
rm -rf $d && mkdir -p $d
E=build/evsim
V=models/leaf2011.ini
T=examples/trips/demo.csv
fail=0
$E run --vehicle $V --json-lines $T $T --regen none $T > $d/lines.jsonl 2>/dev/null
$E run --vehicle $V --json $T $T > $d/two.json
$E run --vehicle $V --json $T > $d/one.json
head -1 $d/two.json | grep -qx '\[' || { echo "FAIL: run --json of two trips is not an array"; fail=1; }
$E run --vehicle $V --json-lines $T $T $T > $d/three.jsonl
$E summary $d/three.jsonl > $d/want.txt || { echo "FAIL: summary of JSON lines"; fail=1; }
$E summary $d/two.json $d/one.json > $d/got.txt || { echo "FAIL: summary of run --json"; fail=1; }
cmp -s $d/want.txt $d/got.txt && echo "ok   run --json (an object, an array) sums as its JSON lines" ||
  { echo "FAIL: run --json and --json-lines differ"; diff $d/want.txt $d/got.txt; fail=1; }
# a line cut short in the middle of a file
{ head -c 200 $d/three.jsonl; echo; sed -n 2,3p $d/three.jsonl; } > $d/cut.jsonl
$E summary $d/cut.jsonl > $d/cut.txt 2> $d/cut.err
rc=$?
[ $rc -eq 1 ] && grep -q "^$d/cut.jsonl:1: error: not a JSON object: " $d/cut.err &&
  grep -q "^fleet    2 trips" $d/cut.txt && echo "ok   a cut line: an error at its line, the 2 after it counted" ||
  { echo "FAIL: a cut line (exit $rc)"; cat $d/cut.err $d/cut.txt; fail=1; }
# a record without a figure
sed -n 1p $d/three.jsonl | sed 's/"samples": [0-9]*, //' > $d/nosamples.jsonl
sed -n 1p $d/three.jsonl | sed 's/"distance_km": [0-9.]*/"distance_km": -1/' > $d/negative.jsonl
$E summary $d/nosamples.jsonl $d/negative.jsonl > $d/bad.txt 2> $d/bad.err
rc=$?
[ $rc -eq 1 ] &&
  grep -q "^$d/nosamples.jsonl:1: error: a run record without a number >= 0 for 'samples'$" $d/bad.err &&
  grep -q "^$d/negative.jsonl:1: error: a run record without a number >= 0 for 'distance_km'$" $d/bad.err &&
  echo "ok   records without samples, with a negative distance: errors" ||
  { echo "FAIL: bad records (exit $rc)"; cat $d/bad.err $d/bad.txt; fail=1; }
# a pretty value that does not end, after a good line
{ sed -n 1p $d/three.jsonl; head -n 20 $d/one.json; } > $d/open.json
$E summary $d/open.json > /dev/null 2> $d/open.err
rc=$?
[ $rc -eq 1 ] && grep -q "^$d/open.json:2:1: error: the JSON value begun here does not end" $d/open.err &&
  echo "ok   an unended value: an error at the line it begins" ||
  { echo "FAIL: an unended value (exit $rc)"; cat $d/open.err; fail=1; }
exit $fail
