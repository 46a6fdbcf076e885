# flmrb_lib.awk: reads models/flmrb.fcl for the flmrb_* tests, independently
# of fclc, and evaluates its terms.  Load it before a test's own program:
#     awk -f tests/flmrb_lib.awk -f test-program.awk models/flmrb.fcl ...
# It only reads the file named FCL (default: the first file), and fills
#   nt[v]               number of terms of variable v (in file order)
#   NP[v,t], PX[v,t,q], PY[v,t,q]   point list of term t of v
#   LO[v], HI[v]        its RANGE
#   nr, X[i,j,k]        rule count, consequent index of rule (Ai, Jj, Ik)
#   RN[n], RI/RJ/RK/RX[n]  rule n as written (nr counts rule lines in order)
#   MAP[i,j,k]          the consequent map printed in the header comment
# and defines mu(v, t, x) and centroid(v, t) (of term t alone, over RANGE).

function abs(x) { return x < 0 ? -x : x }

# IEC 61131-7 point list: linear between points, flat outside them; at a
# vertical step the larger value.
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

# Centroid of term t of v on its own, in closed form: over each linear piece
# from (x0,y0) to (x1,y1), area (y0+y1)/2 dx and moment
# dx/6 (x0 (2 y0 + y1) + x1 (y0 + 2 y1)); flat pieces out to the RANGE ends.
function centroid(v, t,   q, n, xs, ys, m, A, M, x0, y0, x1, y1, dx) {
    n = NP[v, t]; m = 0
    xs[++m] = LO[v]; ys[m] = mu(v, t, LO[v])
    for (q = 1; q <= n; q++)
        if (PX[v, t, q] > LO[v] && PX[v, t, q] < HI[v]) { xs[++m] = PX[v, t, q]; ys[m] = PY[v, t, q] }
    xs[++m] = HI[v]; ys[m] = mu(v, t, HI[v])
    A = M = 0
    for (q = 1; q < m; q++) {
        x0 = xs[q]; y0 = ys[q]; x1 = xs[q + 1]; y1 = ys[q + 1]; dx = x1 - x0
        A += (y0 + y1) / 2 * dx
        M += dx / 6 * (x0 * (2 * y0 + y1) + x1 * (y0 + 2 * y1))
    }
    return M / A
}

FNR == 1 && FCL == "" { FCL = FILENAME }

FILENAME == FCL && /^(FUZZIFY|DEFUZZIFY) / { lib_var = $2; nt[lib_var] = 0 }
FILENAME == FCL && /^[ \t]*TERM / && lib_var != "" {
    lib_l = $0; sub(/^[^=]*:=/, "", lib_l); gsub(/[(),;]/, " ", lib_l)
    lib_t = ++nt[lib_var]; lib_m = split(lib_l, lib_f, " ")
    NP[lib_var, lib_t] = int(lib_m / 2)
    for (lib_q = 1; 2 * lib_q <= lib_m; lib_q++) {
        PX[lib_var, lib_t, lib_q] = lib_f[2 * lib_q - 1] + 0
        PY[lib_var, lib_t, lib_q] = lib_f[2 * lib_q] + 0
    }
    NC[lib_var, lib_t] = lib_m          # coordinates read, for parity checks
}
FILENAME == FCL && /^[ \t]*RANGE :=/ && lib_var != "" {
    lib_l = $0; gsub(/[^-0-9. ]/, " ", lib_l); sub(/\.\./, " ", lib_l)
    lib_m = split(lib_l, lib_f, " "); LO[lib_var] = lib_f[1] + 0; HI[lib_var] = lib_f[lib_m] + 0
}
FILENAME == FCL && /^END_(FUZZIFY|DEFUZZIFY)/ { lib_var = "" }
FILENAME == FCL && /^[ \t]*RULE [0-9]+ :/ {
    nr++
    RFORM[nr] = ($0 ~ /RULE [0-9]+ : IF a IS A[0-9]+ AND jerk IS J[0-9]+ AND inclination IS I[0-9]+ THEN beta IS R[0-9]+;$/)
    lib_l = $0; gsub(/[^0-9]+/, " ", lib_l); split(lib_l, lib_f, " ")
    RN[nr] = lib_f[1] + 0; RI[nr] = lib_f[2] + 0; RJ[nr] = lib_f[3] + 0
    RK[nr] = lib_f[4] + 0; RX[nr] = lib_f[5] + 0
    if (RFORM[nr]) {
        if ((RI[nr], RJ[nr], RK[nr]) in X) RDUP[nr] = 1
        X[RI[nr], RJ[nr], RK[nr]] = RX[nr]
    }
}
# the map in the header comment: "I3 (-4 %)  J1 ..." then rows "A2  4 5 ..."
FILENAME == FCL && /^     I[0-9]+ \(/ { lib_mk = substr($1, 2) + 0 }
FILENAME == FCL && /^       A[0-9]+ / && lib_mk {
    lib_mi = substr($1, 2) + 0
    for (lib_q = 2; lib_q <= NF; lib_q++) MAP[lib_mi, lib_q - 1, lib_mk] = $lib_q + 0
}
FILENAME == FCL && /^\*\)/ { lib_mk = 0 }
