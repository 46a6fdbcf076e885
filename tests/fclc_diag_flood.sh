#!/bin/sh
# A flood of diagnostics stays cheap and short (issue 15, item 7): each used
# to rescan the file for its source line and go out a byte per write, and
# warnings were not capped, so `fclc check` on 10^5 duplicate rules took 95 s
# and 20 FLD lines of 1 MB with a bad field over 60 s.  Now lines are
# indexed once, stderr is written in blocks, and after 10 warnings of one
# kind a note counts the rest: 3 s and 0.5 s here, under timeouts of 60 s
# and 20 s.
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
T=build/tests/fclc_diag_flood.d
rm -rf $T; mkdir -p $T
fail=0

# 2*10^5 copies of one rule: 10 warnings shown (rules 2..11, each with its
# note), then one note at the last shown for the 199989 others (rule 0
# differs, rule 1 repeats nothing)
awk 'BEGIN {
  print "FUNCTION_BLOCK dup"
  print "VAR_INPUT x : REAL; END_VAR"
  print "VAR_OUTPUT y : REAL; END_VAR"
  print "FUZZIFY x RANGE := (0 .. 1); TERM lo := (0, 1) (1, 0); TERM hi := (0, 0) (1, 1); END_FUZZIFY"
  print "DEFUZZIFY y RANGE := (0 .. 1); TERM a := (0, 1) (1, 0); METHOD : COG; ACCU : MAX; DEFAULT := 0; END_DEFUZZIFY"
  print "RULEBLOCK r"
  print "RULE 0 : IF x IS hi THEN y IS a;"
  for (i = 1; i <= 200000; i++) printf "RULE %d : IF x IS lo THEN y IS a;\n", i
  print "END_RULEBLOCK"
  print "END_FUNCTION_BLOCK"
}' >$T/dup.fcl
timeout 60 build/fclc check $T/dup.fcl 2>$T/dup.err
rc=$?
shown=$(grep -c 'warning: duplicate rule' $T/dup.err)
if [ $rc -ne 0 ] || [ "$shown" -ne 10 ] ||
   ! grep -q "^$T/dup.fcl:18:1: note: 199989 more warnings like this one not shown$" $T/dup.err; then
  echo "FAIL duplicate rules: exit $rc (124: timed out), $shown shown:"; tail -3 $T/dup.err; fail=1
else echo "ok   2*10^5 duplicate rules: 10 shown, the rest counted ($(wc -c <$T/dup.err) bytes)"; fi

# the cap is per kind: 12 unused terms and 12 duplicate rules give 10 + 10
awk 'BEGIN {
  print "FUNCTION_BLOCK two"
  print "VAR_INPUT x : REAL; END_VAR"
  print "VAR_OUTPUT y : REAL; END_VAR"
  print "FUZZIFY x RANGE := (0 .. 1); TERM lo := (0, 1) (1, 0);"
  for (i = 1; i <= 12; i++) printf "TERM u%d := (0, 0) (1, 1);\n", i
  print "END_FUZZIFY"
  print "DEFUZZIFY y RANGE := (0 .. 1); TERM a := (0, 1) (1, 0); METHOD : COG; ACCU : MAX; DEFAULT := 0; END_DEFUZZIFY"
  print "RULEBLOCK r"
  for (i = 0; i <= 12; i++) printf "RULE %d : IF x IS lo THEN y IS a;\n", i
  print "END_RULEBLOCK END_FUNCTION_BLOCK"
}' >$T/kinds.fcl
build/fclc check $T/kinds.fcl 2>$T/kinds.err
u=$(grep -c 'warning: term' $T/kinds.err) d=$(grep -c 'warning: duplicate rule' $T/kinds.err)
n=$(grep -c 'note: 2 more warnings like this one not shown' $T/kinds.err)
[ "$u $d $n" = "10 10 2" ] && echo "ok   the cap is per kind" ||
  { echo "FAIL per kind: $u unused, $d duplicates, $n count notes"; fail=1; }
# -q shows errors only: no warnings, no count
build/fclc check -q $T/kinds.fcl 2>$T/q.err
[ -s $T/q.err ] && { echo "FAIL -q printed:"; head -3 $T/q.err; fail=1; }

# 20 FLD lines of 1 MB, each with a bad field at its end: errors capped at
# 20, each line shown as a window around the field
awk 'BEGIN { s = "0.5 "; while (length(s) < 1048576) s = s s; print "x"; for (r = 0; r < 20; r++) print s "zz" }' \
  >$T/wide.fld
M=tests/eval/two_blocks.fcl
timeout 20 build/fclc eval $M --block first $T/wide.fld >$T/wide.out 2>$T/wide.err
rc=$?
bytes=$(wc -c <$T/wide.err)
if [ $rc -ne 1 ] || [ -s $T/wide.out ] || [ "$bytes" -gt 12000 ] ||
   [ "$(grep -c 'error: expected 1 fields as in the header, found 262145' $T/wide.err)" -ne 20 ]; then
  echo "FAIL wide FLD lines: exit $rc (124: timed out), $bytes bytes:"; head -c 400 $T/wide.err; fail=1
else echo "ok   20 FLD lines of 1 MB: 20 errors in $bytes bytes"; fi
exit $fail
