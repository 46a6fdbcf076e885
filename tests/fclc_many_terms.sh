#!/bin/sh
# `fclc check` stays near-linear in the number of terms (issue 15, item 8).
# Coverage evaluated every term in every cell and sema looked terms up by a
# scan: 2*10^4 terms of which 10 are used took 29 s, 5*10^4 terms named by
# 5*10^4 shuffled rules 48 s.  Now 0.4 s and 2.6 s; the timeouts (10 s, 20 s)
# sit between.  The coverage result itself must not change: exact, 19990 dead
# cells of 20001 (x in [11, 20001], where no rule tests a term).
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
T=build/tests/fclc_many_terms.d
rm -rf $T; mkdir -p $T
fail=0
gen() { # N terms, R rules, shuffled or not
  awk -v n="$1" -v r="$2" -v shuffle="$3" 'BEGIN {
    srand(1)
    print "FUNCTION_BLOCK many"
    print "VAR_INPUT x : REAL; END_VAR"
    print "VAR_OUTPUT y : REAL; END_VAR"
    print "FUZZIFY x"
    printf "  RANGE := (0 .. %d);\n", n + 1
    for (i = 1; i <= n; i++) printf "  TERM t%d := (%d, 0) (%d, 1) (%d, 0);\n", i, i - 1, i, i + 1
    print "END_FUZZIFY"
    print "DEFUZZIFY y RANGE := (0 .. 1); TERM a := (0, 0) (0.5, 1) (1, 0);"
    print "  METHOD : COG; ACCU : MAX; DEFAULT := 0; END_DEFUZZIFY"
    print "RULEBLOCK r"
    for (i = 1; i <= r; i++) p[i] = i
    if (shuffle) for (i = r; i > 1; i--) { j = int(rand() * i) + 1; t = p[i]; p[i] = p[j]; p[j] = t }
    for (i = 1; i <= r; i++) printf "  RULE %d : IF x IS t%d THEN y IS a;\n", i, p[i]
    print "END_RULEBLOCK"
    print "END_FUNCTION_BLOCK"
  }'
}
gen 20000 10 0 >$T/few.fcl
timeout 10 build/fclc check $T/few.fcl 2>$T/few.err
rc=$?
if [ $rc -ne 0 ] ||
   ! grep -q "warning: no rule of rule block 'r' fires for x in \[11, 20001\] (exact: 19990 of 20001 cells)" $T/few.err; then
  echo "FAIL 2*10^4 terms, 10 rules: exit $rc (124: timed out)"; grep -v '^ ' $T/few.err | tail -3; fail=1
else echo "ok   2*10^4 terms, 10 rules: exact coverage, 19990 dead cells"; fi
gen 50000 50000 1 >$T/all.fcl
timeout 20 build/fclc check $T/all.fcl 2>$T/all.err
rc=$?
if [ $rc -ne 0 ] || [ -s $T/all.err ]; then
  echo "FAIL 5*10^4 terms, shuffled rules: exit $rc (124: timed out)"; head -3 $T/all.err; fail=1
else echo "ok   5*10^4 terms named by 5*10^4 shuffled rules"; fi
exit $fail
