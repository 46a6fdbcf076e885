#!/bin/sh
# flmrb_response: the shape of beta(a, jerk, inclination) that `fclc eval`
# computes from models/flmrb.fcl, against numbers this test works out itself
# (tests/flmrb_lib.awk reads the file; nothing here comes from fclc):
#  1. at each of the 770 rule centres (every input at a peak of its term)
#     exactly one rule fires at degree 1, so beta is the centroid of that
#     rule's R term alone, in closed form; this covers Table 1's rules;
#  2. on a grid, a step up in jerk (a, inclination fixed) or in inclination
#     (a, jerk fixed) never lowers beta by 0.02 or more: the header promises
#     monotone rules and allows the MIN/MAX ripple below that bound;
#  3. beta stays within [13/240, 227/240], the bounds the header states;
#  4. at 60 scattered points, beta agrees to 1e-6 with a Mamdani MIN/MIN/MAX
#     evaluation done here by midpoint sampling of the aggregate (N = 20000),
#     and at most 8 rules fire at each;
#  5. out-of-range inputs act as the range ends, and NaN gives DEFAULT 0.
# A missing build/fclc or an `fclc eval` that fails is a failure.
cd "$(dirname "$0")/.." || exit 2
fcl=models/flmrb.fcl
fclc=${FCLC:-build/fclc}
tmp=${TMPDIR:-/tmp}/flmrb_response.$$
trap 'rm -f "$tmp".*' EXIT INT TERM
. tests/lib.sh
need_built $fclc
fail=0

# Runs fclc eval on FLD file $1, leaving "inputs... beta" rows in $1.out.
run_eval() {
  if ! $fclc eval $fcl "$1" >"$1.out" 2>"$1.err"; then
    echo "FAIL: fclc eval $fcl $1 failed:"; head -n 5 "$1.err"; return 1
  fi
  awk 'NR == 1 { for (c = 1; c <= NF; c++) col[$c] = c
                 if (!("beta" in col) || !("a" in col) || !("jerk" in col) || !("inclination" in col)) {
                     print "FAIL: eval header lacks a, jerk, inclination or beta: " $0 > "/dev/stderr"; exit 1 }
                 next }
       /^#/ { next }
       { print $col["a"], $col["jerk"], $col["inclination"], $col["beta"] }' \
      "$1.out" >"$1.rows" || return 1
}

# --- 1. rule centres -----------------------------------------------------
awk -f tests/flmrb_lib.awk -f /dev/stdin $fcl >"$tmp.c" <<'EOF'
END {
    print "a jerk inclination"
    for (r = 1; r <= nr; r++)     # the peak of a term is its second point
        printf "%.9g %.9g %.9g\n", PX["a", RI[r], 2], PX["jerk", RJ[r], 2], PX["inclination", RK[r], 2]
}
EOF
if run_eval "$tmp.c"; then
  awk -f tests/flmrb_lib.awk -f /dev/stdin $fcl "$tmp.c.rows" <<'EOF' || fail=1
FILENAME != FCL {
    r = FNR; want = centroid("beta", RX[r])
    if (abs($4 - want) > 1e-9 && nbad++ < 10) {
        printf "FAIL: rule %d centre (%s, %s, %s): beta %s, R%d alone has centroid %.12g\n", \
            RN[r], $1, $2, $3, $4, RX[r], want
        bad = 1
    }
    seen++
}
END {
    if (seen != 770) { print "FAIL: " seen " rows back for 770 rule centres"; bad = 1 }
    exit bad
}
EOF
else fail=1; fi

# --- 2 and 3. monotone in jerk and inclination; bounds --------------------
awk 'BEGIN {
    print "a jerk inclination"
    for (ia = 0; ia <= 15; ia++)
        for (ik = 0; ik <= 32; ik++)
            for (ij = 0; ij <= 56; ij++)
                printf "%.9g %.9g %.9g\n", -0.7 + 0.05 * ia, -3.5 + 0.125 * ij, -20 + 1.25 * ik
}' >"$tmp.g"
if run_eval "$tmp.g"; then
  awk -v lo="$(awk 'BEGIN { printf "%.17g", 13 / 240 }')" \
      -v hi="$(awk 'BEGIN { printf "%.17g", 227 / 240 }')" '
  { A[NR] = $1; J[NR] = $2; I[NR] = $3; b[NR] = $4 + 0
    if (b[NR] < lo - 1e-9 || b[NR] > hi + 1e-9) {
        printf "FAIL: beta %s at (%s, %s, %s) outside [13/240, 227/240]\n", $4, $1, $2, $3; bad = 1 }
    if (b[NR] < min || NR == 1) min = b[NR]
    if (b[NR] > max || NR == 1) max = b[NR] }
  END {
    if (NR != 16 * 33 * 57) { print "FAIL: " NR " grid rows back"; exit 1 }
    # rows run jerk fastest (57 per line), then inclination (33 lines per a);
    # the header allows MIN/MAX ripple: a step up may lower beta by < 0.02
    for (n = 1; n <= NR; n++) {
        if ((n - 1) % 57 != 56) {
            d = b[n] - b[n + 1]; if (d > dj) { dj = d; wj = A[n] " " J[n] " " I[n] }
            if (d >= 0.02 && nj++ < 5) {
                printf "FAIL: beta falls with jerk at a=%s incl=%s: %s -> %s as jerk %s -> %s\n", \
                    A[n], I[n], b[n], b[n + 1], J[n], J[n + 1]; bad = 1 }
        }
        if (int((n - 1) / 57) % 33 != 32) {
            d = b[n] - b[n + 57]; if (d > di) { di = d; wi = A[n] " " J[n] " " I[n] }
            if (d >= 0.02 && ni++ < 5) {
                printf "FAIL: beta falls with inclination at a=%s jerk=%s: %s -> %s as incl %s -> %s\n", \
                    A[n], J[n], b[n], b[n + 57], I[n], I[n + 57]; bad = 1 }
        }
    }
    printf "largest drop of beta for a step up in jerk: %.6f (at a jerk incl = %s)\n", dj, wj
    printf "largest drop of beta for a step up in inclination: %.6f (at %s)\n", di, wi
    printf "grid of %d points: beta in [%.6f, %.6f]\n", NR, min, max
    exit bad
  }' "$tmp.g.rows" || fail=1
else fail=1; fi

# --- 4. independent evaluation at scattered points -----------------------
# fixed pseudo-random points (an LCG), so that a failure can be replayed
awk 'BEGIN {
    print "a jerk inclination"; s = 12345
    for (n = 0; n < 60; n++) {
        s = (s * 1103515245 + 12345) % 2147483648; x = s / 2147483648
        s = (s * 1103515245 + 12345) % 2147483648; y = s / 2147483648
        s = (s * 1103515245 + 12345) % 2147483648; z = s / 2147483648
        printf "%.9g %.9g %.9g\n", -0.7 + 0.75 * x, -3.5 + 7 * y, -20 + 40 * z
    }
}' >"$tmp.r"
if run_eval "$tmp.r"; then
  awk -f tests/flmrb_lib.awk -f /dev/stdin $fcl "$tmp.r.rows" <<'EOF' || fail=1
function minf(p, q) { return p < q ? p : q }
FILENAME != FCL {
    # firing degrees, MIN of the three memberships; strongest per R term (MAX)
    split("", h); fired = 0
    for (r = 1; r <= nr; r++) {
        w = minf(mu("a", RI[r], $1), minf(mu("jerk", RJ[r], $2), mu("inclination", RK[r], $3)))
        if (w > 0) { fired++; if (w > h[RX[r]]) h[RX[r]] = w }
    }
    if (fired > 8 && nbad++ < 10) { printf "FAIL: %d rules fire at (%s, %s, %s)\n", fired, $1, $2, $3; bad = 1 }
    N = 20000; dx = (HI["beta"] - LO["beta"]) / N; A = M = 0
    for (q = 0; q < N; q++) {
        x = LO["beta"] + (q + 0.5) * dx; m = 0
        for (t in h) { v = minf(h[t], mu("beta", t, x)); if (v > m) m = v }
        A += m; M += m * x
    }
    want = M / A
    if (abs($4 - want) > 1e-6 && nbad++ < 10) {
        printf "FAIL: (%s, %s, %s): fclc says beta %s, sampling gives %.9f\n", $1, $2, $3, $4, want
        bad = 1
    }
    seen++
}
END {
    if (seen != 60) { print "FAIL: " seen " rows back for 60 points"; bad = 1 }
    exit bad
}
EOF
else fail=1; fi

# --- 5. what the header says about DEFAULT: out-of-range inputs act as the
#        range ends (some rule fires), and a NaN input gives DEFAULT 0
printf 'a jerk inclination\n-1 -5 -30\n-0.7 -3.5 -20\n0.2 9 25\n0.05 3.5 20\n-0.3 -9 0\n-0.3 -3.5 0\nnan 0 0\n0 nan 0\n' >"$tmp.d"
if run_eval "$tmp.d"; then
  awk '{ b[NR] = $4 }
  END {
    if (NR != 8) { print "FAIL: " NR " rows back for 8 DEFAULT probes"; exit 1 }
    for (n = 1; n <= 5; n += 2)
        if (b[n] != b[n + 1]) { printf "FAIL: out-of-range probe %d gives %s, its clamped twin %s\n", n, b[n], b[n + 1]; bad = 1 }
    for (n = 7; n <= 8; n++)
        if (b[n] != 0) { printf "FAIL: a NaN input gives beta %s, not the DEFAULT 0\n", b[n]; bad = 1 }
    exit bad
  }' "$tmp.d.rows" || fail=1
else fail=1; fi

[ $fail -eq 0 ] && echo "flmrb_response: rule centres, monotonicity, bounds, sampled agreement, DEFAULT: ok"
exit $fail
