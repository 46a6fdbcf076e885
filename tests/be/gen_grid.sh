#!/bin/sh
# tests/be/gen_grid.sh NIN NTERMS: writes (stdout) an FCL model whose rules
# are the complete grid over NIN inputs of NTERMS triangular terms each
# (NTERMS^NIN rules; 5 10 gives 100,000), with consequents from a fixed
# pseudo-random sequence, for timing `fclc compile` on a large rule base.
nin=${1:-5} nt=${2:-10}
awk -v nin="$nin" -v nt="$nt" 'BEGIN {
  print "FUNCTION_BLOCK grid"
  print "VAR_INPUT"; for (i = 1; i <= nin; i++) printf "  x%d : REAL;\n", i; print "END_VAR"
  print "VAR_OUTPUT\n  y : REAL;\nEND_VAR"
  for (i = 1; i <= nin; i++) {
    printf "FUZZIFY x%d\n  RANGE := (0 .. %d);\n", i, nt - 1
    terms()
    print "END_FUZZIFY"
  }
  printf "DEFUZZIFY y\n  RANGE := (0 .. %d);\n", nt - 1
  terms()
  print "  METHOD : COG;\n  DEFAULT := 0;\nEND_DEFUZZIFY"
  print "RULEBLOCK rules\n  AND : MIN;\n  ACT : MIN;\n  ACCU : MAX;"
  total = nt ^ nin; seed = 12345
  for (r = 0; r < total; r++) {
    s = "  RULE " (r + 1) " : IF "; c = r
    for (i = nin; i >= 1; i--) { d[i] = c % nt; c = int(c / nt) }
    for (i = 1; i <= nin; i++) s = s (i > 1 ? " AND " : "") "x" i " IS t" d[i]
    seed = (seed * 1103515245 + 12345) % 2147483648
    print s " THEN y IS t" int(seed / 65536) % nt ";"
  }
  print "END_RULEBLOCK\nEND_FUNCTION_BLOCK"
}
# a strong partition of [0, nt-1]: shoulders at the ends, triangles between
function terms(  t) {
  printf "  TERM t0 := (0, 1) (1, 0);\n"
  for (t = 1; t < nt - 1; t++) printf "  TERM t%d := (%d, 0) (%d, 1) (%d, 0);\n", t, t - 1, t, t + 1
  printf "  TERM t%d := (%d, 0) (%d, 1);\n", nt - 1, nt - 2, nt - 1
}'
