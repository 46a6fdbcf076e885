#!/bin/sh
# `fclc eval` reading and writing FLD: columns in any order, output columns
# ignored, comments, tabs, nan; DEFAULT, NaN inputs and NC carried across
# rows; and every kind of bad input reported as file:line:col with nothing
# written to stdout and exit status 1.
#
# Model tests/eval/two_outputs.fcl: y IS mid (triangle 0 5 10 on [-2, 10],
# DEFAULT -1) fired by a; z IS up (ramp 0..10, DEFAULT NC) fired by b.
# By hand: mid clipped at any level is symmetric, COG 5; up fully fired is
# the triangle (0,0)(10,1), COG 20/3; a row where b does not fire keeps z.
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
T=build/tests/eval_fld.d
rm -rf $T; mkdir -p $T
M=tests/eval/two_outputs.fcl
fail=0

printf '# a comment\nb\ta y\n1 1 99\n\n0 0.5 3\nnan 1 0\n1 nan 0\n' >$T/in.fld
cat >$T/want <<'EOW'
a b y z
1 1 5 6.66666667
0.5 0 5 6.66666667
1 nan -1 6.66666667
nan 1 -1 6.66666667
EOW
build/fclc eval $M $T/in.fld >$T/got 2>$T/err || { echo "FAIL: eval exit $?"; cat $T/err; fail=1; }
cmp -s $T/want $T/got || { echo "FAIL: output"; diff $T/want $T/got; fail=1; }
# the same from stdin
build/fclc eval $M <$T/in.fld >$T/got2 2>/dev/null && cmp -s $T/want $T/got2 ||
  { echo "FAIL: stdin"; fail=1; }

# bad input: the first line of each diagnostic, exit 1, empty stdout
. tests/eval/fld_bad.inc
bad unknown 'a b c\n1 1 1\n' "$T/unknown.fld:1:5: error: unknown column 'c': not a variable of 'T'"
bad missing 'a\n1\n' "$T/missing.fld:1:1: error: missing column for input 'b'"
bad notnum 'a b\n1 1\n1 x1\n' "$T/notnum.fld:3:3: error: column 'b' is not a number: 'x1'"
bad toomany 'a b\n1 2 3\n' "$T/toomany.fld:2:5: error: expected 2 fields as in the header, found 3"
bad toofew 'a b\n\n1\n' "$T/toofew.fld:3:2: error: expected 2 fields as in the header, found 1"
bad noheader '0 1\n' "$T/noheader.fld:1:1: error: expected a header line naming the columns, found the number '0'"
bad duplicate 'a a b\n' "$T/duplicate.fld:1:3: error: duplicate column for input 'a'"
bad empty '' "$T/empty.fld:1:1: error: no header line"
# every error is reported, not just the first
printf 'a b\n1 x\ny 1\n1 2 3\n' >$T/many.fld
n=$(build/fclc eval $M $T/many.fld 2>&1 >/dev/null | grep -c 'error:')
[ "$n" -eq 3 ] || { echo "FAIL many: $n errors reported, expected 3"; fail=1; }

# --block picks a FUNCTION_BLOCK (triangles centred on 2 and 8); a file
# with two needs it
B=tests/eval/two_blocks.fcl
for b in "first 2" "second 8"; do
  set -- $b
  got=$(printf 'x\n1\n' | build/fclc eval $B --block $1 2>/dev/null | tail -1)
  [ "$got" = "1 $2" ] || { echo "FAIL --block $1: '$got'"; fail=1; }
done
printf 'x\n1\n' | build/fclc eval $B >$T/b.out 2>$T/b.err && { echo "FAIL: no --block accepted"; fail=1; }
grep -q "choose one with --block" $T/b.err || { echo "FAIL: no --block message"; fail=1; }

# bad options
for opt in "--centroid sampled:0" "--centroid fast" "--min-degree 2" "--digits 0" "--bogus"; do
  if build/fclc eval $M $T/in.fld $opt >$T/o.out 2>/dev/null || [ -s $T/o.out ]; then
    echo "FAIL: option '$opt' accepted"; fail=1
  fi
done
build/fclc eval $M $T/nonexistent.fld >/dev/null 2>&1 && { echo "FAIL: missing file accepted"; fail=1; }

# sampled mode, by hand with 4 midpoints: y on [-2, 10] at -.5 2.5 5.5 8.5
# has degrees 0 .5 .9 .3: 8.75 / 1.7 = 5.14705882; z on [0, 10] at 1.25
# 3.75 6.25 8.75 has degrees x/10: sum x^2 / sum x = 131.25 / 20 = 6.5625
printf 'a b\n1 1\n' | build/fclc eval $M --centroid sampled:4 >$T/s.out
[ "$(tail -1 $T/s.out)" = "1 1 5.14705882 6.5625" ] || { echo "FAIL sampled: $(tail -1 $T/s.out)"; fail=1; }
exit $fail
