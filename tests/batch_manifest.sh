#!/bin/sh
# batch_manifest: a manifest line that cannot become a trip (an option that
# is not a trip option, an unclosed quote, a bad option value) gets a
# `manifest:line:col: error:` pointing at the word at fault, an error JSON
# line in its place, and exit status 1; the good lines around it still run.
# A manifest with a byte-order mark and CR LF line ends reads as any other.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/evsim
d=build/tests/batch_manifest
rm -rf $d && mkdir -p $d
E=build/evsim
V=models/leaf2011.ini
fail=0
{
  echo "examples/trips/demo.csv --regen none"
  echo "  examples/trips/demo.csv   --soc0 60 --nope"
  echo "examples/trips/demo.csv --soc0 'sixty"
  echo "# a comment"
  echo "examples/trips/demo.csv --soc0 70"
} > $d/m.txt
$E batch --vehicle $V $d/m.txt > $d/out.jsonl 2> $d/err
rc=$?
[ $rc -eq 1 ] || { echo "FAIL: exit $rc, not 1"; fail=1; }
[ "$(wc -l < $d/out.jsonl)" -eq 4 ] || { echo "FAIL: $(wc -l < $d/out.jsonl) lines for 4 entries"; fail=1; }
[ "$(grep -c '"error"' $d/out.jsonl)" -eq 2 ] || { echo "FAIL: not two error lines"; fail=1; }
# line 2: '--nope' starts at column 39 (the leading blanks counted)
grep -q "^$d/m.txt:2:39: error: '--nope' is not a trip option" $d/err ||
  { echo "FAIL: the unknown option's line:col"; cat $d/err; fail=1; }
sed -n 2p $d/out.jsonl | grep -q "\"error\": \"$d/m.txt:2:39: error: '--nope'" ||
  { echo "FAIL: the unknown option's error line"; sed -n 2p $d/out.jsonl; fail=1; }
# line 3: the unclosed quote's word starts at column 32
grep -q "^$d/m.txt:3:32: error: unclosed quote" $d/err ||
  { echo "FAIL: the unclosed quote's line:col"; cat $d/err; fail=1; }
sed -n 4p $d/out.jsonl | grep -q '"trip": "examples/trips/demo.csv".*"soc_initial_pct": 70,' ||
  { echo "FAIL: the entry after the bad ones"; sed -n 4p $d/out.jsonl; fail=1; }
[ $fail -eq 0 ] && echo "ok   manifest errors name line and column; the good entries still run"
# a manifest written on Windows: a byte-order mark and CR LF line ends
printf '\357\273\277examples/trips/demo.csv --soc0 55\r\nexamples/trips/demo.csv\r\n' > $d/win.txt
$E batch --vehicle $V $d/win.txt > $d/win.jsonl 2> $d/win.err &&
  [ "$(grep -c '"trip": "examples/trips/demo.csv", "vehicle"' $d/win.jsonl)" -eq 2 ] &&
  grep -q '"soc_initial_pct": 55,' $d/win.jsonl &&
  echo "ok   a manifest with a byte-order mark and CR LF" ||
  { echo "FAIL: the BOM / CR LF manifest"; cat $d/win.err; cut -c1-120 $d/win.jsonl; fail=1; }
# a trip named - from a file manifest is standard input; with the manifest on
# standard input it is an error line that says why
printf -- '-\nexamples/trips/demo.csv\n' > $d/dash.txt
$E batch --vehicle $V $d/dash.txt < examples/trips/demo.csv > $d/dash.jsonl 2> $d/dash.err &&
  [ "$(grep -c '"distance_km": 18.6' $d/dash.jsonl)" -eq 2 ] && grep -q '"trip": "<stdin>"' $d/dash.jsonl &&
  echo "ok   a trip named - is standard input" ||
  { echo "FAIL: a trip named - in a manifest"; cat $d/dash.err; cut -c1-120 $d/dash.jsonl; fail=1; }
if printf -- '-\n' | $E batch --vehicle $V - > $d/dash2.jsonl 2> $d/dash2.err; then
  echo "FAIL: a trip named - in a manifest read from standard input ran"; fail=1
elif grep -q "is read already, as the manifest" $d/dash2.jsonl; then
  echo "ok   - in a manifest on standard input: $(sed 's/.*"error": "//; s/"}$//' $d/dash2.jsonl)"
else
  cat $d/dash2.err $d/dash2.jsonl; echo "FAIL: the error for - in a manifest on standard input"; fail=1
fi
exit $fail
