#!/bin/sh
# fz_eval's work grows gently with the number of smooth terms fired (found
# while fuzzing the evaluator by hand): 300 Gaussian output terms, all
# fired, took 32 s per evaluation (COG, ACCU MAX), because the envelope's
# kinks were sought by evaluating both terms of every pair at every scan
# point, and libm's exp took its slow path deep in the tails.  Now each
# term is evaluated once per scan point and the tails skip exp: 1.8 s, the
# same numbers.  A timeout of 15 s per method, and the outputs by value.
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
T=build/tests/eval_many_smooth_terms.d
rm -rf $T; mkdir -p $T
awk 'BEGIN { n = 300
  print "FUNCTION_BLOCK g"; print "VAR_INPUT x : REAL; END_VAR"; print "VAR_OUTPUT y : REAL; END_VAR"
  print "FUZZIFY x RANGE := (0 .. 1); TERM any := (0, 1) (1, 1); END_FUZZIFY"
  print "DEFUZZIFY y RANGE := (0 .. 100);"
  for (i = 0; i < n; i++) printf "TERM g%d := GAUSS %g %g;\n", i, i * 100 / n, 0.2 + (i % 7) * 0.1
  print "METHOD : COG; ACCU : MAX; DEFAULT := 0; END_DEFUZZIFY"
  print "RULEBLOCK r"
  for (i = 0; i < n; i++) printf "RULE %d : IF x IS any THEN y IS g%d WITH %g;\n", i + 1, i, 0.3 + (i % 5) * 0.1
  print "END_RULEBLOCK END_FUNCTION_BLOCK" }' >$T/g.fcl
printf 'x\n0.5\n' >$T/in.fld
fail=0
for mw in "COG 50.0848132" "COA 50.0275083" "MM 1.33333"; do
  set -- $mw
  sed "s/METHOD : COG/METHOD : $1/" $T/g.fcl >$T/$1.fcl
  got=$(timeout 15 build/fclc eval $T/$1.fcl $T/in.fld 2>/dev/null | tail -1)
  if [ "$got" = "0.5 $2" ]; then echo "ok   300 Gaussians, $1: $2"
  else echo "FAIL 300 Gaussians, $1: got '$got' (empty: timed out), want '0.5 $2'"; fail=1; fi
done
exit $fail
