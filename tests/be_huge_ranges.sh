#!/bin/sh
# fclc compile of models whose ranges reach 1e160 and 1e308 (the magnitudes
# of issue 15 item 9): the fast path's tables hold differences and the
# centroid's sums of cubes, which overflow there (make fuzz-cc found table
# and unrolled C printing NAN from such tables), so the compiler says the
# fast path does not apply and writes the general path, whose evaluator
# scales first.  The C compiles under the strict flags.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/fclc
T=build/tests/be_huge_ranges.d
rm -rf $T; mkdir -p $T
STRICT="-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wfloat-equal -Wcast-qual -Wvla -Wundef -Wdouble-promotion -Werror"
fail=0
for m in tests/eval/huge_range_1e308.fcl tests/eval/hang_gauss_1e160.fcl; do
  b=$(basename $m .fcl)
  for k in table unrolled; do
    if ! build/fclc compile --emit $k $m -o $T/${b}_$k.c 2>$T/${b}_$k.err; then
      echo "FAIL $b --emit $k: fclc compile"; cat $T/${b}_$k.err; fail=1; continue
    fi
    if grep -q 'points' $m && ! grep -q 'fast path does not apply' $T/${b}_$k.err; then
      echo "FAIL $b --emit $k: no warning that the fast path does not apply"; fail=1
    fi
    cc $STRICT -I $T -I runtime -c $T/${b}_$k.c -o $T/${b}_$k.o 2>$T/${b}_$k.cc ||
      { echo "FAIL $b --emit $k: the C does not compile"; head -5 $T/${b}_$k.cc; fail=1; continue; }
    echo "ok   $b --emit $k: compiles clean"
  done
done
# a point list out at 1e200 falls back too, naming the term
cat > $T/far.fcl <<'FCL'
FUNCTION_BLOCK far
VAR_INPUT x : REAL; END_VAR
VAR_OUTPUT y : REAL; END_VAR
FUZZIFY x
  RANGE := (0 .. 1);
  TERM lo := (0, 1) (1, 0);
  TERM hi := (0, 0) (1, 1);
END_FUZZIFY
DEFUZZIFY y
  RANGE := (-1e200 .. 1e200);
  TERM neg := (-1e200, 0) (-5e199, 1) (0, 0);
  TERM pos := (0, 0) (5e199, 1) (1e200, 0);
  METHOD : COG;
  DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK r
  AND : MIN;
  RULE 1 : IF x IS lo THEN y IS neg;
  RULE 2 : IF x IS hi THEN y IS pos;
END_RULEBLOCK
END_FUNCTION_BLOCK
FCL
build/fclc compile --emit table $T/far.fcl -o $T/far.c 2>$T/far.err || { echo "FAIL far: fclc compile"; fail=1; }
grep -q "fast path does not apply: the range of 'y' reaches" $T/far.err &&
  echo "ok   far: the general path, naming the range" ||
  { echo "FAIL far: no fast-path note naming the range"; cat $T/far.err; fail=1; }
cc $STRICT -I $T -I runtime -c $T/far.c -o $T/far.o || { echo "FAIL far: the C does not compile"; fail=1; }
exit $fail
