#!/bin/sh
# Huge magnitudes (issue 15, items 2 and 9), through `fclc eval`:
#  - hang_gauss_1e160.fcl (RANGE +-1e160, Gaussians at +-5e159) never
#    finished; now it must within 10 s, antisymmetric in x (to 1e-4 of the
#    range: the left-point samples are not symmetric);
#  - huge_range_1e308.fcl (triangles on +-1e308): exact COG gave -inf, nan,
#    inf, the sampled modes the DEFAULT 0; now every mode gives the model on
#    +-1 times 1e308 (the triangles' centroids: -5e307 at x = 0, 5e307 at 1);
#  - linear_1e308.fcl (Linear 1e308 1e308 on RANGE +-1e308): inf at x = 1;
#    now the RANGE's end, and 1.5e308 at 0.5 (a Sugeno value may lie beyond
#    RANGE, as in fuzzylite).
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
T=build/tests/eval_huge_ranges.d
rm -rf $T; mkdir -p $T
fail=0
printf 'x\n0\n0.25\n0.5\n0.75\n1\n' >$T/in.fld
check() { # name, what, got, want
  if [ "$3" = "$4" ]; then echo "ok   $1: $2"
  else echo "FAIL $1: $2: got '$3', want '$4'"; fail=1; fi
}
for mode in exact sampled:100 sampled:1000:left sampled:101:edges; do
  got=$(timeout 10 build/fclc eval tests/eval/hang_gauss_1e160.fcl $T/in.fld --centroid $mode 2>$T/err |
        awk 'NR > 1 { y[NR - 1] = $2 } END {
          ok = 1; for (i = 1; i <= 5; i++) if (!(y[i] >= -1e160 && y[i] <= 1e160)) ok = 0
          if (y[1] >= -4.9e159 || y[5] <= 4.9e159 || y[1] + y[5] > 1e156 || y[1] + y[5] < -1e156) ok = 0
          if (y[2] + y[4] > 1e156 || y[2] + y[4] < -1e156) ok = 0
          print (NR == 6 && ok) ? "finite, in range, antisymmetric" : "bad: " y[1] " " y[2] " " y[3] " " y[4] " " y[5] }')
  check hang_gauss_1e160 "$mode" "$got" "finite, in range, antisymmetric"
  got=$(build/fclc eval tests/eval/huge_range_1e308.fcl $T/in.fld --centroid $mode 2>/dev/null |
        awk 'NR == 2 || NR == 6 { printf "%s%s", (NR > 2 ? " " : ""), $2 }')
  check huge_range_1e308 "$mode at x = 0 and 1" "$got" "-5e+307 5e+307"
done
got=$(build/fclc eval tests/eval/linear_1e308.fcl $T/in.fld 2>/dev/null | awk 'NR > 1 { printf "%s%s", (NR > 2 ? " " : ""), $2 }')
check linear_1e308 "x = 0 .. 1" "$got" "0 1.25e+308 1.5e+308 1.75e+308 1e+308"
exit $fail
