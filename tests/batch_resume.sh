#!/bin/sh
# batch_resume: `evsim batch --resume` after a kill continues where the
# batch stopped without losing or duplicating a line.  A batch of 120 trips
# (10 Hz, -j 2) is killed with SIGKILL at random points, three times, and
# resumed; the output must equal an uninterrupted run byte for byte.  Then:
# an output cut in the middle of a line (a kill during a write) is resumed
# to the same bytes, the partial line dropped with a note; an output of
# another manifest is refused and left as it was; an output that is not
# JSON lines is refused.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/evsim
d=build/tests/batch_resume
rm -rf $d && mkdir -p $d
E=build/evsim
V=models/leaf2011.ini
fail=0
sh examples/trips/gen_demo.sh 10 1 > $d/t10.csv
for i in $(seq 1 120); do
  r=full; [ $((i % 3)) -eq 0 ] && r=fuzzy
  echo "$d/t10.csv --soc0 $((25 + i % 70)) --regen $r"
done > $d/m.txt
$E batch -j 2 --vehicle $V -o $d/full.jsonl $d/m.txt || { echo "FAIL: the uninterrupted batch"; exit 1; }
[ "$(wc -l < $d/full.jsonl)" -eq 120 ] || { echo "FAIL: $(wc -l < $d/full.jsonl) lines, not 120"; exit 1; }
t0=$(date +%s.%N)
$E batch -j 2 --vehicle $V -o $d/time.jsonl $d/m.txt
secs=$(echo "$t0 $(date +%s.%N)" | awk '{ print $2 - $1 }')
for k in 1 2 3; do
  rm -f $d/k.jsonl
  delay=$(awk -v s="$$$k" -v t="$secs" 'BEGIN { srand(s); printf "%.3f", t * (0.1 + 0.8 * rand()) }')
  $E batch -j 2 --vehicle $V -o $d/k.jsonl $d/m.txt &
  pid=$!
  sleep "$delay"
  kill -KILL $pid 2>/dev/null
  wait $pid 2>/dev/null
  got=$(wc -l < $d/k.jsonl)
  $E batch -j 2 --resume --vehicle $V -o $d/k.jsonl $d/m.txt 2>$d/resume.err
  rc=$?
  if [ $rc -ne 0 ] || ! cmp -s $d/full.jsonl $d/k.jsonl; then
    echo "FAIL: killed after $delay s ($got lines), resumed (exit $rc): differs"; fail=1
  else
    echo "killed after $delay s of $secs with $got of 120 lines, resumed: identical"
  fi
done
# a partial last line: a kill during a write
head -c $(( $(head -n 57 $d/full.jsonl | wc -c) + 300 )) $d/full.jsonl > $d/cut.jsonl
$E batch --resume --vehicle $V -o $d/cut.jsonl $d/m.txt 2>$d/cut.err
cmp -s $d/full.jsonl $d/cut.jsonl || { echo "FAIL: resumed after a partial line differs"; fail=1; }
grep -q 'cut.jsonl:58: note: a partial last line (300 bytes' $d/cut.err ||
  { echo "FAIL: no note on the partial line"; cat $d/cut.err; fail=1; }
# another manifest's output: refused, untouched
head -n 30 $d/full.jsonl > $d/other.jsonl
cp $d/other.jsonl $d/other.before
sed 's/--soc0 [0-9]*/--soc0 50/; 7s|t10.csv|t10x.csv|' $d/m.txt > $d/m2.txt
$E batch --resume --vehicle $V -o $d/other.jsonl $d/m2.txt 2>$d/other.err
rc=$?
[ $rc -eq 1 ] || { echo "FAIL: resuming another manifest's output exited $rc"; fail=1; }
grep -q "other.jsonl:7: error: is the result of '$d/t10.csv', but manifest entry 7" $d/other.err ||
  { echo "FAIL: no message naming line 7"; cat $d/other.err; fail=1; }
cmp -s $d/other.jsonl $d/other.before || { echo "FAIL: the refused output was changed"; fail=1; }
# not JSON lines
printf 'time_s,speed_kmh\n0,0\n' > $d/csv.jsonl
$E batch --resume --vehicle $V -o $d/csv.jsonl $d/m.txt 2>$d/csv.err
[ $? -eq 1 ] && grep -q "csv.jsonl:1:[0-9]*: error: not a trip's JSON line" $d/csv.err ||
  { echo "FAIL: a CSV as the output to resume"; cat $d/csv.err; fail=1; }
[ "$(cat $d/csv.jsonl)" = "$(printf 'time_s,speed_kmh\n0,0')" ] || { echo "FAIL: the CSV was changed"; fail=1; }
# --resume needs -o
$E batch --resume --vehicle $V $d/m.txt 2>/dev/null
[ $? -eq 2 ] || { echo "FAIL: --resume without -o is not a usage error"; fail=1; }
[ $fail -eq 0 ] && echo "kills, a partial line and wrong outputs handled"
exit $fail
