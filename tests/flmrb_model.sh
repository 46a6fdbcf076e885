#!/bin/sh
# flmrb_model: models/flmrb.fcl is what models/gen_flmrb.sh prints, and it has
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
fcl=models/flmrb.fcl
tmp=${TMPDIR:-/tmp}/flmrb_model.$$
trap 'rm -f "$tmp"' EXIT INT TERM
fail=0
bad() { echo "FAIL: $*"; fail=1; }

# 1. The committed file is the generator's output, byte for byte.
if ! sh models/gen_flmrb.sh >"$tmp"; then
  bad "models/gen_flmrb.sh failed"
elif ! cmp -s "$tmp" "$fcl"; then
  bad "$fcl differs from the output of models/gen_flmrb.sh (regenerate it):"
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

# 4. Rules, partitions and the consequent map, in one pass over the file.
awk '
function err(m) { print "FAIL: " m; bad = 1 }
function abs(x) { return x < 0 ? -x : x }
# membership of point-list term t of variable v at x (IEC: flat outside)
function mu(v, t, x,   q, n, x0, y0, x1, y1) {
    n = NP[v, t]
    if (x <= PX[v, t, 1]) return PY[v, t, 1]
    if (x >= PX[v, t, n]) return PY[v, t, n]
    for (q = 1; q < n; q++) {
        x0 = PX[v, t, q]; y0 = PY[v, t, q]; x1 = PX[v, t, q + 1]; y1 = PY[v, t, q + 1]
        if (x >= x0 && x <= x1)
            return x1 == x0 ? (y0 > y1 ? y0 : y1) : y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }
}
/^(FUZZIFY|DEFUZZIFY) / { var = $2; nt[var] = 0 }
/^[ \t]*TERM / && var != "" {
    line = $0; sub(/^[^=]*:=/, "", line); gsub(/[();]/, " ", line); gsub(/,/, " ", line)
    nt[var]++; t = nt[var]; m = split(line, f, " ")
    if (m % 2) err(var " term " t ": odd number of coordinates")
    NP[var, t] = m / 2
    for (q = 1; q <= m / 2; q++) { PX[var, t, q] = f[2 * q - 1] + 0; PY[var, t, q] = f[2 * q] + 0 }
}
/^[ \t]*RANGE :=/ && var != "" {
    line = $0; gsub(/[^-0-9. ]/, " ", line); sub(/\.\./, " ", line)
    m = split(line, f, " "); LO[var] = f[1] + 0; HI[var] = f[m] + 0
}
/^END_(FUZZIFY|DEFUZZIFY)/ { var = "" }
/^[ \t]*RULE [0-9]+ :/ {
    nr++
    if (!match($0, /RULE [0-9]+ : IF a IS A[0-9]+ AND jerk IS J[0-9]+ AND inclination IS I[0-9]+ THEN beta IS R[0-9]+;$/)) {
        err("rule line not in the expected form: " $0); next
    }
    line = $0; gsub(/[^0-9]+/, " ", line); split(line, f, " ")
    n = f[1] + 0; i = f[2] + 0; j = f[3] + 0; k = f[4] + 0; x = f[5] + 0
    if (n != nr) err("rule " n " is the " nr "th rule: numbers must run 1..770 in order")
    if (i != int((n - 1) / 77) + 1 || j != int((n - 1) / 7) % 11 + 1 || k != (n - 1) % 7 + 1)
        err("rule " n " has premise A" i " J" j " I" k ", the numbering says A" \
            (int((n - 1) / 77) + 1) " J" (int((n - 1) / 7) % 11 + 1) " I" ((n - 1) % 7 + 1))
    if ((i, j, k) in X) err("rule " n " repeats premise A" i " J" j " I" k)
    if (x < 1 || x > 10) err("rule " n " concludes R" x)
    X[i, j, k] = x; used[x] = 1
}
# the map in the header: "I3 (-4 %)" then rows "A2  4 5 ..."
/^     I[0-9]+ \(/ { mk = substr($1, 2) + 0 }
/^       A[0-9]+ / && mk {
    mi = substr($1, 2) + 0
    for (j = 2; j <= NF; j++) MAP[mi, j - 1, mk] = $j + 0
}
/^\*\)/ { mk = 0 }
END {
    if (nr != 770) err(nr " rules, expected 770")
    # strong partitions
    split("a:10 jerk:11 inclination:7 beta:10", want, " ")
    for (w in want) {
        split(want[w], p, ":"); v = p[1]
        if (nt[v] != p[2] + 0) { err(v ": " nt[v] " terms, expected " p[2]); continue }
        if (!(v in LO)) { err(v ": no RANGE"); continue }
        n = nt[v]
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
    # consequent properties
    for (x = 1; x <= 10; x++) if (!(x in used)) err("output term R" x " is never used")
    for (i = 1; i <= 10; i++) for (j = 1; j <= 11; j++) for (k = 1; k <= 7; k++) {
        if (MAP[i, j, k] != X[i, j, k])
            err("header map says R" MAP[i, j, k] " at A" i " J" j " I" k ", the rule says R" X[i, j, k])
        if (j < 11 && X[i, j + 1, k] < X[i, j, k]) err("beta falls with jerk at A" i " J" j " I" k)
        if (k < 7 && X[i, j, k + 1] < X[i, j, k]) err("beta falls with inclination at A" i " J" j " I" k)
        # steps of one term in one input, except to or from rule 540 (A8 J1 I1)
        e540 = (i == 8 && j == 1 && k == 1)
        if (i < 10 && !e540 && !(i + 1 == 8 && j == 1 && k == 1) && abs(X[i + 1, j, k] - X[i, j, k]) > 2)
            err("jump of more than 2 terms from A" i " to A" (i + 1) " at J" j " I" k)
        if (j < 11 && !e540 && abs(X[i, j + 1, k] - X[i, j, k]) > 2)
            err("jump of more than 2 terms from J" j " to J" (j + 1) " at A" i " I" k)
        if (k < 7 && !e540 && abs(X[i, j, k + 1] - X[i, j, k]) > 2)
            err("jump of more than 2 terms from I" k " to I" (k + 1) " at A" i " J" j)
    }
    exit bad
}' "$fcl" || fail=1

[ $fail -eq 0 ] && echo "flmrb_model: generator, Table 1, numbering, partitions, pattern: ok"
exit $fail
