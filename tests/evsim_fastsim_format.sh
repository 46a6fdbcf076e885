#!/bin/sh
# evsim_fastsim_format: --format fastsim reads FASTSim's drive-cycle CSVs
# (both of its headers, with and without a grade) and books each step as
# FASTSim does: row i holds the step to row i + 1 with the mean of the two
# speeds, the difference quotient as its acceleration and the end's grade.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
E=build/evsim
need_built $E
V=models/leaf2016_fastsim.ini
d=build/tests/evsim_fastsim_format
rm -rf $d; mkdir -p $d
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL: $*"; fail=1; }

printf '\357\273\277cycSecs,cycMps,cycGrade,cycRoadType\n0,0,0,0\n1,2,0.01,0\n2,4,0.02,0\n3,4,0,0\n4,0,0,0\n' > $d/old.csv
printf 'time_s,mps,grade\n0,0,0\n1,2,0.01\n2,4,0.02\n3,4,0\n4,0,0\n' > $d/new.csv
printf 'cycSecs,cycMps\n0,0\n1,2\n2,4\n3,4\n4,0\n' > $d/flat.csv
printf 'cycSecs,cycMps,cycGrade\n0,0,0\n1,2,0\n2,4,0\n3,4,0\n4,0,0\n' > $d/zero.csv
printf 'cycSecs,speed,cycGrade\n0,0,0\n1,2,0\n' > $d/nospeed.csv

# the steps: speed (km/h), acceleration (m/s^2), grade (%) of each row
cols() { cut -d, -f1,3,4,6 "$1" | sed 1d; }
for f in old new flat zero; do
  $E run --vehicle $V --format fastsim $d/$f.csv -o $d/$f.out > $d/$f.txt 2> $d/$f.err ||
    { cat $d/$f.err; bad "evsim run --format fastsim $f.csv"; }
done
want='0.000,3.6000,2.00000,1.0000
1.000,10.8000,2.00000,2.0000
2.000,14.4000,0.00000,0.0000
3.000,7.2000,-4.00000,0.0000
4.000,0.0000,-4.00000,0.0000'
if [ "$(cols $d/old.out)" = "$want" ]; then
  ok "cycSecs, cycMps, cycGrade (and a byte-order mark): the step means, difference quotients, end grades"
else
  cols $d/old.out; bad "the steps of old.csv are not FASTSim's"
fi
if [ -s $d/new.out ] && cmp -s $d/old.out $d/new.out; then
  ok "time_s, mps, grade: the same rows"
else
  bad "new.csv's rows differ from old.csv's"
fi
if grep -q "no 'cycGrade' column: flat, as in FASTSim" $d/flat.err && [ -s $d/flat.out ] &&
   cmp -s $d/flat.out $d/zero.out; then
  ok "a cycle without a grade is flat, and says so"
else
  cat $d/flat.err; bad "a cycle without a grade"
fi
# distance: the sum of the step means, the trapezoid of the speeds (10 m)
if grep -q '0.010 km' $d/old.txt; then ok "distance 10 m (the trapezoid)"; else bad "distance"; fi
if $E run --vehicle $V --format fastsim $d/nospeed.csv > /dev/null 2> $d/nospeed.err; then
  bad "a cycle without cycMps was accepted"
elif grep -q "nospeed.csv:1:1: error: --format fastsim: no column 'cycMps' for 'speed_kmh'" $d/nospeed.err; then
  ok "a cycle without cycMps: $(head -1 $d/nospeed.err)"
else
  cat $d/nospeed.err; bad "the message for a cycle without cycMps"
fi
# a value out of range through the format's scaling names the column and the factor
printf 'cycSecs,cycMps,cycGrade\n0,0,0\n1,-1,0\n2,1,2\n' > $d/range.csv
$E run --vehicle $V --format fastsim $d/range.csv > /dev/null 2> $d/range.err
if grep -q "range.csv:3:3: error: speed_kmh out of range \[0, 500\] km/h: -3.6 (column 'cycMps' x 3.6)" $d/range.err &&
   grep -q "range.csv:4:5: error: grade_pct out of range \[-100, 100\] %: 200 (column 'cycGrade' x 100)" $d/range.err; then
  ok "out of range after the scaling: $(head -1 $d/range.err)"
else
  cat $d/range.err; bad "the out-of-range messages through the scaling"
fi
# the shipped motor map is its generator's output
if sh models/gen_leaf2016_fastsim_motor.sh | cmp -s - models/leaf2016_fastsim_motor.csv; then
  ok "models/leaf2016_fastsim_motor.csv is models/gen_leaf2016_fastsim_motor.sh's output"
else
  bad "models/leaf2016_fastsim_motor.csv differs from its generator's output"
fi
exit $fail
