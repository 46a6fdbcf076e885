#!/bin/sh
# fclc_bugs: the four bugs of issue 10, each on the file named for it.
#  1 tests/fclc/bugs/cog_tiny_degree.fcl: exact COG and COA with a rule
#    firing at degrees from 1 down to the smallest subnormal equal the
#    closed form of the clipped term (to 1e-12 of the range); the issue's
#    Gaussian tail, exp(-40.5), gives 10 to 1e-9
#  2 tests/eval/dialect/jfl_cogf_accu.fcl: COGF accumulates by ACCU (MAX):
#    3.0 at x = 0.3 under --dialect jfuzzylogic (and the IEC reading)
#  3 tests/fclc/bugs/fuzzylite_input_singleton.fcl: --emit fuzzylite calls
#    the singleton it cannot write an input term
#  4 tests/eval/dialect/jfl_drift.fcl: sampled:1000:left under --dialect
#    jfuzzylogic steps x += step as jFuzzyLogic (-0.5 at e = -0.5, where the
#    exact grid gives -0.4987)
cd "$(dirname "$0")/.." || exit 2
fclc=${FCLC:-build/fclc}
[ -x "$fclc" ] || { echo "no $fclc: run make first"; exit 1; }
T=build/tests/fclc_bugs.d
rm -rf $T; mkdir -p $T
fail=0
no() { echo "FAIL $*"; fail=1; }

# 1: y = COG, z = COA of min(w, 1 - x/20) on [0, 20]; c = 20 (1 - w)
printf 'x\n1\n0.5\n0.25\n1e-3\n1e-9\n1e-14\n1e-100\n1e-300\n2.2250738585072014e-308\n1e-310\n1e-315\n1e-320\n4.9406564584124654e-324\n' >$T/deg.fld
$fclc eval tests/fclc/bugs/cog_tiny_degree.fcl $T/deg.fld --block degree --digits 17 >$T/deg.out || no "bug 1: eval failed"
awk 'NR > 1 { w = $1 + 0; c = 20 * (1 - w)
       cog = (c * c / 2 + 10 * w * (c + 20 * w / 3)) / (20 - 10 * w)
       coa = w <= 2 / 3 ? 10 - 5 * w : 20 - sqrt(200)   # the flat part holds half, or w = 1
       if (w != 1 && w > 2 / 3) next
       dy = $2 - cog; if (dy < 0) dy = -dy; dz = $3 - coa; if (dz < 0) dz = -dz
       printf "degree %s: COG %s (closed form %.17g), COA %s (%.17g)\n", $1, $2, cog, $3, coa
       if (!(dy <= 20e-12 && dz <= 20e-12)) { print "FAIL bug 1 at degree " $1; bad = 1 } }
     END { exit bad }' $T/deg.out || fail=1
printf 'g\n9\n' | $fclc eval tests/fclc/bugs/cog_tiny_degree.fcl --block gauss --digits 17 >$T/gauss.out
y=$(awk 'NR == 2 { print $2 }' $T/gauss.out)
echo "degree exp(-40.5): COG $y"
awk -v y="$y" 'BEGIN { d = y - 10; exit !(d <= 1e-9 && d >= -1e-9) }' || no "bug 1: the Gaussian tail gives $y, not 10"

# 2
for d in jfuzzylogic iec; do
  for c in exact sampled:1000:left; do
    y=$(printf 'x\n0.3\n' | $fclc eval tests/eval/dialect/jfl_cogf_accu.fcl --dialect $d --centroid $c --digits 17 2>/dev/null |
        awk 'NR == 2 { print $2 }')
    echo "COGF at x = 0.3, --dialect $d --centroid $c: $y"
    awk -v y="$y" 'BEGIN { d = y - 3; exit !(d <= 1e-12 && d >= -1e-12) }' || no "bug 2: $y, not 3.0 ($d, $c)"
  done
done

# 3
if $fclc compile tests/fclc/bugs/fuzzylite_input_singleton.fcl --emit fuzzylite -o $T/s.fcl 2>$T/s.err; then
  no "bug 3: --emit fuzzylite wrote an input singleton"
fi
cat $T/s.err
grep -q "no singleton term for input term 'five'" $T/s.err || no "bug 3: the message does not say input term"
grep -q "Mamdani" $T/s.err && no "bug 3: the message still says Mamdani"

# 4
for d in jfuzzylogic iec; do
  printf 'e\n-0.5\n' | $fclc eval tests/eval/dialect/jfl_drift.fcl --dialect $d --centroid sampled:1000:left --digits 17 \
    >$T/drift.$d 2>/dev/null
done
jfl=$(awk 'NR == 2 { print $2 }' $T/drift.jfuzzylogic) iec=$(awk 'NR == 2 { print $2 }' $T/drift.iec)
echo "TRIAN 0 0 0 at e = -0.5, sampled:1000:left: --dialect jfuzzylogic $jfl, iec (exact grid) $iec"
awk -v y="$jfl" 'BEGIN { d = y + 0.5; exit !(d <= 1e-12 && d >= -1e-12) }' || no "bug 4: $jfl, not jFuzzyLogic's -0.5"
awk -v y="$iec" 'BEGIN { d = y + 0.5; exit !(d > 1e-4 || d < -1e-4) }' || no "bug 4: the grid does not differ"
exit $fail
