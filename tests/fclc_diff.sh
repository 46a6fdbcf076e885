#!/bin/sh
# fclc_diff: `fclc diff` reports and exit statuses.
#  - golden: each tests/fclc/diff/X.fcl against base.fcl prints exactly X.out
#    (the report, then "exit N"); UPDATE=1 rewrites the .out files;
#  - the proof of "unchanged exactly" checked: sampling every piece of the
#    partition (--sample-all) finds the same max |delta|, at the same point,
#    and the same share above the tolerance, for every pair here and for the
#    FLmRB against a retuned copy;
#  - --structure and --behaviour restrict the status; errors exit 2.
cd "$(dirname "$0")/.." || exit 2
fclc=${FCLC:-build/fclc}
T=build/tests/fclc_diff
rm -rf $T && mkdir -p $T
D=tests/fclc/diff
fail=0 n=0

# max and share lines, without what only the certified run can say
numbers() { grep -E 'max \|delta\||\|delta\| >|rises|falls|changes within' "$1" | sed -e 's/ (unchanged exactly everywhere)//' -e 's/; unchanged exactly on .*//'; }

proof() { # A B: --sample-all agrees with the default run
  "$fclc" diff --behaviour "$1" "$2" >$T/cert 2>&1
  "$fclc" diff --behaviour --sample-all "$1" "$2" >$T/all 2>&1
  numbers $T/cert >$T/cert.n
  numbers $T/all >$T/all.n
  if [ ! -s $T/cert.n ] && grep -q 'not compared' $T/cert; then return 0; fi
  if [ ! -s $T/cert.n ] || ! cmp -s $T/cert.n $T/all.n; then
    echo "FAIL $2: --sample-all disagrees with the certified run:"; diff $T/cert.n $T/all.n; fail=$((fail + 1))
  fi
}

for f in $D/*.fcl; do
  [ "$f" = $D/base.fcl ] && continue
  n=$((n + 1))
  golden=${f%.fcl}.out
  "$fclc" diff $D/base.fcl "$f" >$T/got 2>$T/err
  echo "exit $?" >>$T/got
  if [ "${UPDATE:-0}" = 1 ]; then cp $T/got "$golden"; continue; fi
  if ! cmp -s "$golden" $T/got; then
    echo "FAIL $f:"; diff "$golden" $T/got | head -20; cat $T/err; fail=$((fail + 1))
  fi
  proof $D/base.fcl "$f"
done
[ "${UPDATE:-0}" = 1 ] && { echo "rewrote $n goldens"; exit 0; }

expect() { # STATUS DESCRIPTION COMMAND...
  want=$1 what=$2; shift 2
  "$@" >$T/out 2>$T/err
  got=$?
  if [ $got -ne $want ]; then
    echo "FAIL $what: exit $got, expected $want"; cat $T/err | head -5; fail=$((fail + 1))
  fi
}
expect 0 "structure of an equal model" "$fclc" diff --structure $D/base.fcl $D/same.fcl
expect 1 "structure of a moved term" "$fclc" diff --structure $D/base.fcl $D/moved.fcl
expect 0 "behaviour of an equal model" "$fclc" diff --behaviour $D/base.fcl $D/same.fcl
expect 1 "behaviour of a changed weight" "$fclc" diff --behaviour $D/base.fcl $D/weight.fcl
expect 1 "a tolerance below the change" "$fclc" diff --behaviour --tol 0.06 $D/base.fcl $D/weight.fcl
expect 0 "a tolerance above the change" "$fclc" diff --behaviour --tol 0.07 $D/base.fcl $D/weight.fcl
expect 2 "a missing file" "$fclc" diff $D/base.fcl $T/nonexistent.fcl
expect 2 "an unknown option" "$fclc" diff --frobnicate $D/base.fcl $D/same.fcl
expect 2 "one model" "$fclc" diff $D/base.fcl
expect 2 "both restrictions" "$fclc" diff --behaviour --structure $D/base.fcl $D/same.fcl
expect 2 "a bad --tol" "$fclc" diff --tol -1 $D/base.fcl $D/same.fcl
expect 2 "a bad --subdiv" "$fclc" diff --subdiv 0 $D/base.fcl $D/same.fcl
expect 0 "--help" "$fclc" diff --help
sed 's/TERM mid := (2, 0) (5, 1) (8, 0);/TERM mid := (2, 0) (5, 1) (8 0);/' $D/base.fcl >$T/broken.fcl
expect 2 "a malformed model" "$fclc" diff $D/base.fcl $T/broken.fcl
grep -q "^$T/broken.fcl:17:[0-9]*: error:" $T/err || { echo "FAIL: no file:line:col error for a malformed model"; cat $T/err; fail=$((fail + 1)); }

# the FLmRB: against itself everything is proven unchanged without one
# evaluation; against a retuned copy the proof holds
expect 0 "FLmRB against itself" "$fclc" diff models/flmrb.fcl models/flmrb.fcl
grep -q 'unchanged exactly on 100%' $T/out && grep -q '^  0 points evaluated' $T/out ||
  { echo "FAIL: FLmRB against itself is not proven unchanged:"; cat $T/out; fail=$((fail + 1)); }
sed -e '/RULE 540 :/s/R1;/R3;/' -e '/RULE 386 :/s/R4;/R6;/' \
    -e 's/TERM A7 := (-0.15, 0) (-0.1, 1) (-0.06, 0);/TERM A7 := (-0.15, 0) (-0.11, 1) (-0.06, 0);/' \
    -e 's/TERM A6 := (-0.2, 0) (-0.15, 1) (-0.1, 0);/TERM A6 := (-0.2, 0) (-0.15, 1) (-0.11, 0);/' \
    -e 's/TERM A8 := (-0.1, 0) (-0.06, 1) (-0.03, 0);/TERM A8 := (-0.11, 0) (-0.06, 1) (-0.03, 0);/' \
    models/flmrb.fcl >$T/retuned.fcl
expect 1 "FLmRB against a retuned copy" "$fclc" diff models/flmrb.fcl $T/retuned.fcl
for want in '~ term a.A7: (-0.15, 0) (-0.1, 1) (-0.06, 0) -> (-0.15, 0) (-0.11, 1) (-0.06, 0)' \
            '~ rule 540: THEN beta IS R1 -> THEN beta IS R3' '~ rule 386: THEN beta IS R4 -> THEN beta IS R6'; do
  grep -qF "$want" $T/out || { echo "FAIL: the retuned FLmRB's report lacks '$want'"; cat $T/out; fail=$((fail + 1)); }
done
[ "$(grep -c '^[~+-] ' $T/out)" -eq 5 ] || { echo "FAIL: expected 5 structural changes:"; cat $T/out; fail=$((fail + 1)); }
proof models/flmrb.fcl $T/retuned.fcl

[ $fail -eq 0 ] && echo "$n diff goldens match; proofs and statuses checked"
[ $fail -eq 0 ]
