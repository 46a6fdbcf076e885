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
for pat in "^gap: reading $d/trip1.csv (1 of 2) " \
           "^gap: reading $d/trip2.csv (2 of 2) ([0-9.]* s, about [0-9]* s left to read)$" \
           "^gap: round 1: cross-validating aux_load ([0-9]* of [0-9]*) ([0-9.]* s, about [0-9]* s left)$" \
           "^gap: the energy of each effect"; do
  grep -q "$pat" $d/err.txt && echo "ok   stderr has: $pat" ||
    { echo "FAIL: no line matching '$pat' on stderr:"; sed 's/^/    /' $d/err.txt; fail=1; }
done
grep -q '^gap: reading' $d/out.txt && { echo "FAIL: progress on stdout"; fail=1; }
grep -q '^which' $d/out.txt || { echo "FAIL: no report on stdout"; fail=1; }
$GAP_EVSIM gap --vehicle $GAP_VEH $d/trip1.csv --quiet 2> $d/quiet.txt < /dev/null
grep -q '^gap: ' $d/quiet.txt && { echo "FAIL: progress without --progress, stderr not a terminal"; fail=1; }
# stderr a terminal (script(1) gives the command a pty): progress without
# --progress, each line rewritten in place, and a note that comes while a
# line is open clears it first, so that it starts a line of its own
if command -v script > /dev/null; then
  script -qec "$GAP_EVSIM gap --vehicle $GAP_VEH $d/trip1.csv --quiet --max-gap 0.1" /dev/null \
    < /dev/null > $d/tty.txt 2>&1
  # (--max-gap 0.1 fails on the first trip's 0.2 s steps: an error while a line is open)
  grep -q "$(printf '\r\033\[Kgap: reading')" $d/tty.txt &&
    echo "ok   on a terminal: progress without --progress, rewritten in place" ||
    { echo "FAIL: no progress on a terminal:"; od -c $d/tty.txt | head; fail=1; }
  grep -q "$(printf '\r\033\[K')$d/trip1.csv:[0-9]*:[0-9]*: error: " $d/tty.txt &&
    echo "ok   on a terminal: the error clears the progress line first" ||
    { echo "FAIL: the error does not start a line of its own:"; od -c $d/tty.txt | head; fail=1; }
else
  echo "note: script(1) is not installed: the terminal case is not checked"
fi
[ $fail -eq 0 ] && echo "ok   $(grep -c '^gap: ' $d/err.txt) progress lines; none without --progress"
exit $fail
