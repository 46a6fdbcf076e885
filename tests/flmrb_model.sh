#!/bin/sh
# flmrb_model: models/flmrb.fcl (the model; edited by hand) is what
# models/gen_flmrb.sh (the record of its pattern) prints, and it has
# the properties its header promises, checked on the text alone (no fclc):
#  - the seven rules of Table 1 of Maia et al. (2015) read exactly as published;
#  - 770 rules numbered 1..770 in order, premises following the paper's
#    numbering (i = (n-1)/77+1, j = ((n-1)/7)%11+1, k = (n-1)%7+1);
#  - each input is a strong partition: sampled memberships sum to 1 with at
#    most two terms non-zero, shoulders are trapezoids at the range ends;
#  - the consequents are monotone in jerk and inclination, use every output
#    term, change smoothly, and agree with the map printed in the header.
# Exit 0 pass, 1 fail.
cd "$(dirname "$0")/.." || exit 2
fcl=${FLMRB_FCL:-models/flmrb.fcl}
tmp=${TMPDIR:-/tmp}/flmrb_model.$$
trap 'rm -f "$tmp" "$tmp.awk"' EXIT INT TERM
fail=0
bad() { echo "FAIL: $*"; fail=1; }

# 1. The committed file is the generator's output, byte for byte.
if ! sh models/gen_flmrb.sh >"$tmp"; then
  bad "models/gen_flmrb.sh failed"
elif ! cmp -s "$tmp" "$fcl"; then
  bad "$fcl differs from the output of models/gen_flmrb.sh: a change to the committed reconstruction goes into the generator's tables (or an exception there), so that its documented pattern stays true; then sh models/gen_flmrb.sh > $fcl:"
  diff "$fcl" "$tmp" | head -n 20
fi

# 2. Table 1, exactly one line each.
while IFS= read -r want; do
  n=$(sed 's/^[[:space:]]*//' "$fcl" | grep -Fxc "$want")
  [ "$n" -eq 1 ] || bad "Table 1 rule not found exactly once ($n): $want"
done <<'EOF'
RULE 1 : IF a IS A1 AND jerk IS J1 AND inclination IS I1 THEN beta IS R3;
RULE 2 : IF a IS A1 AND jerk IS J1 AND inclination IS I2 THEN beta IS R3;
RULE 386 : IF a IS A6 AND jerk IS J1 AND inclination IS I1 THEN beta IS R4;
RULE 539 : IF a IS A7 AND jerk IS J11 AND inclination IS I7 THEN beta IS R10;
RULE 540 : IF a IS A8 AND jerk IS J1 AND inclination IS I1 THEN beta IS R1;
RULE 541 : IF a IS A8 AND jerk IS J1 AND inclination IS I2 THEN beta IS R5;
RULE 770 : IF a IS A10 AND jerk IS J11 AND inclination IS I7 THEN beta IS R10;
EOF

# 3. Operators and DEFAULT the header documents.
for want in 'AND : MIN;' 'ACT : MIN;' 'ACCU : MAX;' 'METHOD : COG;' \
            'DEFAULT := 0;' 'RANGE := (-0.7 .. 0.05);' 'RANGE := (-3.5 .. 3.5);' \
            'RANGE := (-20 .. 20);' 'RANGE := (0 .. 1);' 'FUNCTION_BLOCK flmrb'; do
  sed 's/^[[:space:]]*//' "$fcl" | grep -Fxq "$want" || bad "missing line: $want"
done

# 4. Rules, partitions and the consequent map (the file is read by
#    tests/flmrb_lib.awk; this program judges what it read).
cat >"$tmp.awk" <<'EOF'
function err(m) { print "FAIL: " m; bad = 1 }
function premise(n) {
    return "A" (int((n - 1) / 77) + 1) " J" (int((n - 1) / 7) % 11 + 1) " I" ((n - 1) % 7 + 1)
}
END {
    if (nr != 770) err(nr " rules, expected 770")
    for (r = 1; r <= nr; r++) {
        n = RN[r]; i = RI[r]; j = RJ[r]; k = RK[r]; x = RX[r]
        if (!RFORM[r]) { err("rule line " r " is not of the form IF a IS Ai AND jerk IS Jj AND inclination IS Ik THEN beta IS Rx;"); continue }
        if (n != r) err("rule " n " is rule line " r ": numbers must run 1..770 in order")
        if ("A" i " J" j " I" k != premise(n))
            err("rule " n " has premise A" i " J" j " I" k ", the numbering says " premise(n))
        if (RDUP[r]) err("rule " n " repeats premise A" i " J" j " I" k)
        if (x < 1 || x > 10) err("rule " n " concludes R" x)
        used[x] = 1
    }
    # strong partitions with trapezoid shoulders at the range ends
    split("a:10 jerk:11 inclination:7 beta:10", want, " ")
    for (w in want) {
        split(want[w], p, ":"); v = p[1]
        if (nt[v] != p[2] + 0) { err(v ": " nt[v] " terms, expected " p[2]); continue }
        if (!(v in LO)) { err(v ": no RANGE"); continue }
        n = nt[v]
        for (t = 1; t <= n; t++) if (NC[v, t] % 2) err(v " term " t ": odd number of coordinates")
        if (NP[v, 1] != 3 || PX[v, 1, 1] != LO[v] || PY[v, 1, 1] != 1 || PY[v, 1, 2] != 1)
            err(v ": first term is not a trapezoid shoulder at " LO[v])
        if (NP[v, n] != 3 || PX[v, n, 3] != HI[v] || PY[v, n, 3] != 1 || PY[v, n, 2] != 1)
            err(v ": last term is not a trapezoid shoulder at " HI[v])
        for (t = 2; t < n; t++)
            if (NP[v, t] != 3 || PY[v, t, 1] != 0 || PY[v, t, 2] != 1 || PY[v, t, 3] != 0)
                err(v ": term " t " is not a triangle")
        for (s = 0; s <= 2000; s++) {
            x = LO[v] + (HI[v] - LO[v]) * s / 2000
            sum = 0; nz = 0
            for (t = 1; t <= n; t++) { m = mu(v, t, x); sum += m; if (m > 0) nz++ }
            if (abs(sum - 1) > 1e-9 || nz > 2) {
                err(v " at " x ": memberships sum to " sum " over " nz " terms"); break
            }
        }
    }
    # the consequent pattern's promised properties
    for (x = 1; x <= 10; x++) if (!(x in used)) err("output term R" x " is never used")
    for (i = 1; i <= 10; i++) for (j = 1; j <= 11; j++) for (k = 1; k <= 7; k++) {
        if (MAP[i, j, k] != X[i, j, k])
            err("header map says R" MAP[i, j, k] " at A" i " J" j " I" k ", the rule says R" X[i, j, k])
        if (j < 11 && X[i, j + 1, k] < X[i, j, k]) err("beta falls with jerk at A" i " J" j " I" k)
        if (k < 7 && X[i, j, k + 1] < X[i, j, k]) err("beta falls with inclination at A" i " J" j " I" k)
        # one-term steps in one input, except to or from rule 540 (A8 J1 I1)
        if (i == 8 && j == 1 && k == 1) continue
        if (i < 10 && !(i == 7 && j == 1 && k == 1) && abs(X[i + 1, j, k] - X[i, j, k]) > 2)
            err("jump of more than 2 terms from A" i " to A" (i + 1) " at J" j " I" k)
        if (j < 11 && abs(X[i, j + 1, k] - X[i, j, k]) > 2)
            err("jump of more than 2 terms from J" j " to J" (j + 1) " at A" i " I" k)
        if (k < 7 && abs(X[i, j, k + 1] - X[i, j, k]) > 2)
            err("jump of more than 2 terms from I" k " to I" (k + 1) " at A" i " J" j)
    }
    exit bad
}
EOF
awk -f tests/flmrb_lib.awk -f "$tmp.awk" "$fcl" || fail=1

[ $fail -eq 0 ] && echo "flmrb_model: generator, Table 1, numbering, partitions, pattern: ok"
exit $fail
