#!/bin/sh
# batch_parallel: `evsim batch` and the README's GNU parallel recipe give
# byte-identical JSON lines for the same manifest: -j 1, -j 2 and parallel -k
# over logs with per-trip options, a failing log (its error line), and
# vehicles of an fcd file (FILE#ID).  parallel's exit status counts the
# failed jobs; --results gives the same lines in order; a parallel run
# killed (SIGKILL) at a random point and continued with --joblog --resume
# (each job writing its line to its own file, whole) gives the same bytes
# as one that was not; --pipe chunks through evsim
# batch - give them too; a failed job rerun by --resume-failed (through
# --sshlogin :) completes the same lines.  Skips where GNU parallel is absent.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/evsim build/fcd_test
need_cmd parallel
d=build/tests/batch_parallel
rm -rf $d && mkdir -p $d
E=build/evsim
V=models/leaf2011.ini
fail=0
build/fcd_test --gen 6 120 60 > $d/fcd.xml
{
  for i in $(seq 1 12); do
    case $((i % 4)) in
    0) echo "examples/trips/demo.csv --regen fuzzy --soc0 $((40 + i))" ;;
    1) echo "examples/trips/demo.csv --soc0 $((30 + 2 * i))" ;;
    2) echo "'$d/fcd.xml#veh$((i % 6))' --format sumo-fcd --regen fuzzy" ;;
    3) echo "tests/evsim/t_good.csv --regen none --max-gap 4" ;;
    esac
  done
  echo "tests/evsim/t_nan.csv"
  echo "examples/trips/demo.csv --accel-window 3"
} > $d/manifest.txt
$E batch --vehicle $V $d/manifest.txt > $d/j1.jsonl 2>$d/j1.err
rc=$?
[ $rc -eq 1 ] || { echo "FAIL: batch with a failing trip exited $rc, not 1"; fail=1; }
[ "$(wc -l < $d/j1.jsonl)" -eq 14 ] || { echo "FAIL: $(wc -l < $d/j1.jsonl) lines for 14 trips"; fail=1; }
[ "$(grep -c '"error"' $d/j1.jsonl)" -eq 1 ] || { echo "FAIL: not one error line"; fail=1; }
grep -q '^{"trip": "tests/evsim/t_nan.csv", "error": "tests/evsim/t_nan.csv:3:3: error: ' $d/j1.jsonl ||
  { echo "FAIL: the failed trip's line"; grep t_nan $d/j1.jsonl; fail=1; }
$E batch -j 2 --vehicle $V -o $d/j2.jsonl $d/manifest.txt 2>/dev/null
cmp $d/j1.jsonl $d/j2.jsonl || { echo "FAIL: -j 2 differs from -j 1"; fail=1; }
# the manifest from stdin
$E batch -j 2 --vehicle $V - < $d/manifest.txt > $d/stdin.jsonl 2>/dev/null
cmp $d/j1.jsonl $d/stdin.jsonl || { echo "FAIL: the manifest from stdin differs"; fail=1; }

# the recipe: one job per manifest line, its options unquoted into the command
parallel -k -j2 --joblog $d/par.log "$E run --vehicle $V --json-lines {=uq=}" \
  :::: $d/manifest.txt > $d/par.jsonl 2>/dev/null
rc=$?
[ $rc -eq 1 ] || { echo "FAIL: parallel exited $rc, not 1 (one failed job)"; fail=1; }
cmp $d/j1.jsonl $d/par.jsonl || { echo "FAIL: GNU parallel's lines differ from batch's"; fail=1; }
awk 'NR > 1 && $7 != 0 { n++ } END { exit n != 1 }' $d/par.log ||
  { echo "FAIL: the joblog does not record one failed job"; fail=1; }
# many short trips: a chunk of manifest lines per job, evsim batch reading
# it from stdin (-): the same lines; the chunk with the failing log exits 1
parallel --pipe -N 4 -k -j2 "$E batch --vehicle $V -" < $d/manifest.txt > $d/pipe.jsonl 2>/dev/null
rc=$?
[ $rc -eq 1 ] || { echo "FAIL: parallel --pipe exited $rc, not 1 (one failed chunk)"; fail=1; }
cmp $d/j1.jsonl $d/pipe.jsonl || { echo "FAIL: parallel --pipe's lines differ from batch's"; fail=1; }
# exact order with retries: --results, then the files in job order
parallel -j2 --results "$d/res/{#}" "$E run --vehicle $V --json-lines {=uq=}" \
  :::: $d/manifest.txt > /dev/null 2>&1
for i in $(seq 1 14); do cat $d/res/$i; done > $d/res.jsonl
cmp $d/j1.jsonl $d/res.jsonl || { echo "FAIL: --results in job order differs"; fail=1; }

# killed at a random point, then --resume: 40 trips at 10 Hz, killed at 10
# to 90 % of an uninterrupted parallel run's time (timed here: the load of
# the machine sets it), so that the kill lands in the middle
sh examples/trips/gen_demo.sh 10 1 > $d/t10.csv
for i in $(seq 1 40); do echo "$d/t10.csv --soc0 $((30 + i))"; done > $d/m40.txt
$E batch --vehicle $V $d/m40.txt > $d/m40.jsonl || { echo "FAIL: batch of 40"; fail=1; }
t0=$(date +%s.%N)
parallel -k -j2 "$E run --vehicle $V --json-lines {=uq=}" :::: $d/m40.txt > $d/p40.jsonl 2>/dev/null
secs=$(echo "$t0 $(date +%s.%N)" | awk '{ print $2 - $1 }')
cmp -s $d/m40.jsonl $d/p40.jsonl || { echo "FAIL: parallel's 40 lines differ from batch's"; fail=1; }
# Each job writes its own line to its own file, whole (a temporary renamed
# into place) before it exits, and GNU parallel logs a job only after it
# exits: a kill that lands between the two makes --resume run that job
# again, which rewrites the same file with the same line.  (With the lines
# appended to one file, -k > out, the resumed output differed about once in
# 30 runs; with parallel's own --results files the test failed too, once
# in 12 runs under load.)
for k in 1 2; do
  rm -rf $d/kill $d/kill.log && mkdir -p $d/kill
  delay=$(awk -v s="$$$k" -v t="$secs" 'BEGIN { srand(s); printf "%.2f", t * (0.1 + 0.8 * rand()) }')
  job="$E run --vehicle $V --json-lines {=uq=} > $d/kill/{#}.\$\$ && mv $d/kill/{#}.\$\$ $d/kill/{#}"
  parallel -j2 --joblog $d/kill.log "$job" :::: $d/m40.txt > /dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -KILL $pid 2>/dev/null
  wait $pid 2>/dev/null
  sleep 0.5   # the killed parallel's last jobs end on their own
  got=$(($(tail -n +2 $d/kill.log 2>/dev/null | wc -l)))
  parallel -j2 --joblog $d/kill.log --resume "$job" :::: $d/m40.txt > /dev/null 2>&1
  for i in $(seq 1 40); do cat $d/kill/$i; done > $d/kill.jsonl
  if cmp -s $d/m40.jsonl $d/kill.jsonl; then
    echo "parallel killed after ${delay} s with $got of 40 jobs logged, resumed: identical"
  else
    echo "FAIL: parallel killed after ${delay} s ($got jobs logged) and resumed differs"; fail=1
  fi
done
# --resume-failed: a trip that failed (its log not there yet) is run again,
# and only it; with --results in job order the lines are batch's.  Through
# --sshlogin ':' (GNU parallel's name for this machine: there is no ssh
# host here), so that the recipe's option is the one tested.
mkdir -p $d/rf
printf '%s\n' examples/trips/demo.csv $d/rf/late.csv tests/evsim/t_good.csv > $d/rf.txt
rf() {
  parallel -S : -j2 --joblog $d/rf.log "$@" --results "$d/rf/out/{#}" \
    "$E run --vehicle $V --json-lines {=uq=}" :::: $d/rf.txt > /dev/null 2>&1
}
rf
rc=$?
[ $rc -eq 1 ] || { echo "FAIL: --sshlogin : with one missing log exited $rc, not 1"; fail=1; }
cp tests/evsim/t_good.csv $d/rf/late.csv
t1=$(ls -l --time-style=+%s.%N $d/rf/out/1 | awk '{ print $6 }')
sleep 0.05
rf --resume-failed || { echo "FAIL: --resume-failed exited $?"; fail=1; }
t2=$(ls -l --time-style=+%s.%N $d/rf/out/1 | awk '{ print $6 }')
[ "$t1" = "$t2" ] || { echo "FAIL: --resume-failed ran a job that had succeeded"; fail=1; }
cat $d/rf/out/1 $d/rf/out/2 $d/rf/out/3 > $d/rf.jsonl
$E batch --vehicle $V $d/rf.txt > $d/rf_batch.jsonl || { echo "FAIL: batch of rf.txt"; fail=1; }
cmp $d/rf.jsonl $d/rf_batch.jsonl || { echo "FAIL: --resume-failed's lines differ from batch's"; fail=1; }
[ $fail -eq 0 ] && echo "batch -j 1, -j 2, stdin, GNU parallel -k, --results, a resumed parallel and --resume-failed: the same lines"
exit $fail
