#!/bin/sh
# fclc_simplify: `fclc simplify` gives an equivalent, smaller rule base.
#  - golden: each tests/fclc/simplify/X.fcl simplifies to exactly X.out (the
#    FCL, then its notes on stderr); UPDATE=1 rewrites the .out files;
#  - every result reads back without error, `fclc diff` finds no change
#    beyond 1e-12, and simplifying it again merges nothing more;
#  - the FLmRB: at most half its 770 rules (the issue's target), proven
#    equal by fclc diff, and it compiles to C;
#  - bad input writes nothing.
cd "$(dirname "$0")/.." || exit 2
fclc=${FCLC:-build/fclc}
T=build/tests/fclc_simplify
rm -rf $T && mkdir -p $T
fail=0 n=0

rules_of() { "$fclc" info "$1" 2>/dev/null | sed -n 's/^rules: //p'; }

equivalent() { # ORIGINAL SIMPLIFIED
  if ! "$fclc" check -q "$2" 2>$T/check.err; then
    echo "FAIL $1: the simplified model does not read back:"; head -5 $T/check.err; fail=$((fail + 1)); return
  fi
  if ! "$fclc" diff --behaviour --tol 1e-12 "$1" "$2" >$T/diff.out 2>&1; then
    echo "FAIL $1: fclc diff finds a change beyond 1e-12:"; cat $T/diff.out; fail=$((fail + 1)); return
  fi
  "$fclc" simplify -q "$2" -o $T/again.fcl 2>/dev/null
  if [ "$(rules_of "$2")" != "$(rules_of $T/again.fcl)" ]; then
    echo "FAIL $1: simplifying the result again changes the rule count ($(rules_of "$2") -> $(rules_of $T/again.fcl))"
    fail=$((fail + 1))
  fi
}

for f in tests/fclc/simplify/*.fcl; do
  n=$((n + 1))
  golden=${f%.fcl}.out
  if ! "$fclc" simplify "$f" -o $T/got.fcl 2>$T/got.err; then
    echo "FAIL $f: fclc simplify failed:"; cat $T/got.err; fail=$((fail + 1)); continue
  fi
  { cat $T/got.fcl; echo "--- stderr"; cat $T/got.err; } >$T/got
  if [ "${UPDATE:-0}" = 1 ]; then cp $T/got "$golden"; continue; fi
  if ! cmp -s "$golden" $T/got; then
    echo "FAIL $f:"; diff "$golden" $T/got | head -20; fail=$((fail + 1))
  fi
  equivalent "$f" $T/got.fcl
done
[ "${UPDATE:-0}" = 1 ] && { echo "rewrote $n goldens"; exit 0; }

# the FLmRB
if ! "$fclc" simplify models/flmrb.fcl -o $T/flmrb.fcl 2>$T/flmrb.err; then
  echo "FAIL: fclc simplify models/flmrb.fcl failed:"; cat $T/flmrb.err; fail=$((fail + 1))
else
  before=$(rules_of models/flmrb.fcl) after=$(rules_of $T/flmrb.fcl)
  echo "FLmRB: $before rules -> $after"
  [ "$before" = 770 ] && [ "$after" -le 385 ] || { echo "FAIL: FLmRB $before -> $after rules (want <= 385)"; fail=$((fail + 1)); }
  grep -q "^fclc: models/flmrb.fcl: 770 rules -> $after$" $T/flmrb.err || { echo "FAIL: no summary on stderr"; cat $T/flmrb.err; fail=$((fail + 1)); }
  equivalent models/flmrb.fcl $T/flmrb.fcl
  grep 'max |delta|' $T/diff.out
  "$fclc" compile $T/flmrb.fcl -o $T/flmrb_simple.c 2>$T/compile.err || { echo "FAIL: the simplified FLmRB does not compile:"; cat $T/compile.err; fail=$((fail + 1)); }
fi

# errors: nothing written, exit 1
printf 'FUNCTION_BLOCK x\nVAR_INPUT a : REAL; END_VAR\nFUZZIFY a\n  TERM t := (0, 0) (1 1);\nEND_FUZZIFY\nEND_FUNCTION_BLOCK\n' >$T/broken.fcl
for args in "$T/broken.fcl -o $T/none.fcl" "tests/fclc/simplify/mixed.fcl" "tests/fclc/simplify/mixed.fcl -o $T/nodir/none.fcl" \
            "--frobnicate tests/fclc/simplify/mixed.fcl -o $T/none.fcl"; do
  # shellcheck disable=SC2086
  if "$fclc" simplify $args >/dev/null 2>$T/err; then echo "FAIL: simplify $args succeeded"; fail=$((fail + 1)); fi
  [ -e $T/none.fcl ] && { echo "FAIL: simplify $args left a file"; fail=$((fail + 1)); rm -f $T/none.fcl; }
done
"$fclc" simplify $T/broken.fcl -o $T/none.fcl 2>$T/err
grep -q "^$T/broken.fcl:4:[0-9]*: error:" $T/err || { echo "FAIL: no file:line:col error:"; cat $T/err; fail=$((fail + 1)); }
ls $T | grep -q 'tmp' && { echo "FAIL: a temporary file was left: $(ls $T)"; fail=$((fail + 1)); }
"$fclc" simplify --help >/dev/null || { echo "FAIL: --help"; fail=$((fail + 1)); }

[ $fail -eq 0 ] && echo "$n simplify goldens match; every result proven equal"
[ $fail -eq 0 ]
