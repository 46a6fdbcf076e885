#!/bin/sh
# evsim_ini_long_lines (issue 15 #15): inih cut vehicle-file lines at 198
# characters, so the documented maximum of 32 soc_points could not be
# written.  A file with 32 SOC bins (the 10 of tests/evsim/car.ini, each
# split, with the same resistances) and a 5000-character comment must
# load and simulate exactly as the 10-bin file does; a CR-only vehicle
# file loads too.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim D=tests/evsim O=build/tests/evsim_ini_long_lines
rm -rf $O && mkdir -p $O
fail=0
# 32 edges: the 10 of car.ini, the 10 midpoints, 12 quarter points;
# each bin takes the resistance of the 10-bin bin it lies in
awk 'function bin(x,   k) { for (k = 1; k <= 10; k++) if (x <= E[k] + 1e-12) return k; return 10 }
  /^soc_points/ { for (k = 3; k <= NF; k++) E[k - 2] = $k }
  /^r_discharge_ohm/ { for (k = 3; k <= NF; k++) RD[k - 2] = $k }
  /^r_charge_ohm/ { for (k = 3; k <= NF; k++) RC[k - 2] = $k }
  END {
    n = 0
    for (k = 1; k <= 10; k++) { P[++n] = k / 10; P[++n] = k / 10 - 0.05 }
    for (k = 0; k < 12; k++) P[++n] = 0.025 + 0.05 * k
    for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (P[j] < P[i]) { t = P[i]; P[i] = P[j]; P[j] = t }
    printf "soc_points      ="; for (i = 1; i <= n; i++) printf " %.4f", P[i]; printf "\n"
    printf "r_discharge_ohm ="; for (i = 1; i <= n; i++) printf " %s", RD[bin(P[i])]; printf "\n"
    printf "r_charge_ohm    ="; for (i = 1; i <= n; i++) printf " %s", RC[bin(P[i])]; printf "\n"
  }' $D/car.ini > $O/lists.txt
awk -v lists="$O/lists.txt" 'BEGIN { c = "; "; for (i = 0; i < 5000; i++) c = c "x"; print c }
  /^(soc_points|r_discharge_ohm|r_charge_ohm)/ { if (!done) { while ((getline l < lists) > 0) print l; done = 1 }; next }
  { print }' $D/car.ini > $O/car32.ini
n=$(sed -n 's/^soc_points *=//p' $O/car32.ini | wc -w)
len=$(awk '{ if (length($0) > m) m = length($0) } END { print m }' $O/car32.ini)
echo "car32.ini: $n soc_points, longest line $len characters"
[ "$n" -eq 32 ] && [ "$len" -gt 5000 ] || { echo "FAIL: the fixture is not what it should be"; fail=1; }
T=examples/trips/demo.csv
$E run --vehicle $D/car.ini $T -o $O/ten.csv > /dev/null || { echo "FAIL: car.ini"; fail=1; }
$E run --vehicle $O/car32.ini $T -o $O/thirtytwo.csv > /dev/null 2> $O/err.txt ||
  { echo "FAIL: a vehicle file with 32 soc_points and a long line"; cat $O/err.txt; fail=1; }
cmp -s $O/ten.csv $O/thirtytwo.csv && echo "ok   32 SOC bins load and simulate exactly as the 10 they split" ||
  { echo "FAIL: 32-bin run differs from the 10-bin one"; fail=1; }
# 33 is one too many: an error at its line
sed 's/^\(soc_points *=.*\) 1.0000$/\1 1.0000 1.0001/' $O/car32.ini > $O/car33.ini
$E run --vehicle $O/car33.ini $T > /dev/null 2> $O/err33.txt
grep -q "error: 'soc_points' has more than 32 items" $O/err33.txt && echo "ok   $(cat $O/err33.txt)" ||
  { echo "FAIL: 33 soc_points:"; cat $O/err33.txt; fail=1; }
# CR-only line ends
tr '\n' '\r' < $D/car.ini > $O/car_cr.ini
$E run --vehicle $O/car_cr.ini $T -o $O/cr.csv > /dev/null 2> $O/errcr.txt && cmp -s $O/ten.csv $O/cr.csv &&
  echo "ok   a CR-only vehicle file" || { echo "FAIL: CR-only vehicle file"; cat $O/errcr.txt; fail=1; }
exit $fail
