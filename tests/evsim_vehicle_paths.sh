#!/bin/sh
# Vehicle files (issue 12): a copied INI's efficiency map is found relative
# to the INI, not to the working directory; when it is not there the error
# says so; torque limits beyond the map's grid are a warning.
#  1. the LEAF's INI and map copied into another directory give, run from
#     yet another directory, the numbers of models/leaf2011.ini;
#  2. the INI copied without its map: exit 1, the error names the path it
#     tried and says it is relative to the INI, with a note on what to do;
#     nothing is written (-o);
#  3. max_torque_nm = 400 and min_torque_nm = -400 beyond the map's 280 N m:
#     a warning each, naming the key, the map and its largest torque; the
#     run succeeds;
#  4. every vehicle the project ships (models/*.ini) loads and runs the demo
#     trip without a warning.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
E=$PWD/build/evsim T=$PWD/examples/trips/demo.csv O=$PWD/build/tests/evsim_vehicle_paths
need_built $E
rm -rf $O && mkdir -p $O/car $O/bare $O/elsewhere
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }

# 1. relative to the INI
cp models/leaf2011.ini models/leaf2011_motor.csv $O/car/
$E run --vehicle models/leaf2011.ini --json $T 2> /dev/null | grep -v '"vehicle"' > $O/orig.json
(cd $O/elsewhere && $E run --vehicle ../car/leaf2011.ini --json $T 2> $O/copy.err) |
  grep -v '"vehicle"' > $O/copy.json
cmp -s $O/orig.json $O/copy.json && [ -s $O/copy.json ] &&
  ok "a copy beside its map, run from another directory: the same numbers" ||
  { bad "the copied INI"; cat $O/copy.err; }

# 2. the map missing
cp models/leaf2011.ini $O/bare/
(cd $O/elsewhere && $E run --vehicle ../bare/leaf2011.ini $T -o out.csv > /dev/null 2> $O/bare.err)
rc=$?
if [ $rc -eq 1 ] && [ ! -e $O/elsewhere/out.csv ] &&
   grep -q "^\.\./bare/leaf2011.ini:22:18: error: cannot open efficiency map '\.\./bare/leaf2011_motor.csv' (the path 'leaf2011_motor.csv' is relative to the vehicle file's directory)" $O/bare.err &&
   grep -q "^\.\./bare/leaf2011.ini:22:18: note: copy the map beside the vehicle file" $O/bare.err; then
  ok "without its map: exit 1, nothing written: $(head -1 $O/bare.err | cut -c1-90)..."
else
  bad "without its map: exit $rc"; cat $O/bare.err
fi

# 3. torque limits beyond the map
sed -e 's/^max_torque_nm = .*/max_torque_nm = 400/' -e 's/^min_torque_nm = .*/min_torque_nm = -400/' \
  models/leaf2011.ini > $O/car/strong.ini
grep -q '^max_torque_nm = 400$' $O/car/strong.ini && grep -q '^min_torque_nm = -400$' $O/car/strong.ini ||
  bad "strong.ini: the LEAF's INI has no max_torque_nm / min_torque_nm lines to edit"
$E run --vehicle $O/car/strong.ini $T > /dev/null 2> $O/strong.err
rc=$?
w1=$(grep -c "strong.ini:1[78]:17: warning: 'max_torque_nm' is 400 N m, beyond the largest torque of the efficiency map 'leaf2011_motor.csv' (280 N m)" $O/strong.err)
w2=$(grep -c "strong.ini:1[78]:17: warning: 'min_torque_nm' is -400 N m, beyond the largest torque of the efficiency map 'leaf2011_motor.csv' (280 N m)" $O/strong.err)
[ $rc -eq 0 ] && [ "$w1" -eq 1 ] && [ "$w2" -eq 1 ] && ok "torque limits beyond the map: a warning each, exit 0" ||
  { bad "torque limits beyond the map: exit $rc, warnings $w1 $w2"; cat $O/strong.err; }
# 4. every shipped vehicle
for v in models/*.ini; do
  if $E run --vehicle "$v" $T > /dev/null 2> $O/model.err && ! grep -q 'warning' $O/model.err; then
    ok "$v runs the demo trip, no warning"
  else
    bad "$v"; cat $O/model.err
  fi
done
exit $fail
