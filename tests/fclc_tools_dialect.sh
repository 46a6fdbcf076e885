#!/bin/sh
# fclc diff, simplify and plot read a model under --dialect as check, info,
# eval and compile do (issue 10).  For every tests/eval/dialect model (each
# written for the peer its name says, fl_ fuzzylite, jfl_ jFuzzyLogic):
# the model against itself is unchanged (exit 0); `fclc simplify --dialect D`
# writes a model that `fclc diff --dialect D --behaviour --tol 1e-12` finds
# equal, its banner names the dialect to read it with; and `fclc plot
# --dialect D --terms` draws an SVG.  The step terms of jfl_jump and
# fl_discrete_step (a peer reads a vertical step at its first point) and the
# zero-width TRIAN of jfl_drift (read at its larger value) are the cases a
# point list printed for IEC FCL would change.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
fclc=build/fclc
need_built $fclc
T=build/tests/fclc_tools_dialect.d
rm -rf $T; mkdir -p $T
fail=0 n=0
for f in tests/eval/dialect/*.fcl; do
  b=$(basename "$f" .fcl)
  case $b in fl_*) d=fuzzylite ;; jfl_*) d=jfuzzylogic ;; *) continue ;; esac
  n=$((n + 1))
  $fclc diff --dialect $d "$f" "$f" >$T/$b.self 2>&1 ||
    { echo "FAIL $b: diff --dialect $d of the model against itself: exit $?"; fail=1; }
  if ! $fclc simplify --dialect $d -q "$f" -o $T/$b.s.fcl 2>$T/$b.err; then
    echo "FAIL $b: simplify --dialect $d"; cat $T/$b.err; fail=1; continue
  fi
  grep -q "fclc diff --dialect $d " $T/$b.s.fcl ||
    { echo "FAIL $b: the simplified file does not say to read it with --dialect $d"; fail=1; }
  $fclc diff --dialect $d --behaviour --tol 1e-12 "$f" $T/$b.s.fcl >$T/$b.diff 2>&1 ||
    { echo "FAIL $b: the simplified model differs under --dialect $d:"; cat $T/$b.diff; fail=1; }
done
[ $n -ge 10 ] || { echo "FAIL: only $n dialect models found"; fail=1; }
if command -v gnuplot >/dev/null 2>&1; then
  $fclc plot --dialect jfuzzylogic tests/eval/dialect/jfl_jump.fcl --terms x -o $T/jump.svg 2>$T/plot.err &&
    grep -q '<svg' $T/jump.svg ||
    { echo "FAIL: plot --dialect jfuzzylogic --terms"; cat $T/plot.err; fail=1; }
else
  echo "note: no gnuplot, plot --dialect not run"
fi
$fclc plot --dialect nosuch tests/eval/dialect/jfl_jump.fcl --terms x -o $T/x.svg 2>$T/bad.err &&
  { echo "FAIL: plot accepted --dialect nosuch"; fail=1; }
grep -q "unknown dialect 'nosuch'" $T/bad.err || { echo "FAIL: no message for --dialect nosuch"; cat $T/bad.err; fail=1; }
[ -e $T/x.svg ] && { echo "FAIL: a file written after a bad --dialect"; fail=1; }
echo "$n dialect models through diff and simplify"
exit $fail
