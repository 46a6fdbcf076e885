#!/bin/sh
# The demo trip under --regen full, fuzzy and none: the energies of eq 15-20
# must be consistent with each other and across strategies, and `compare`
# must print the same numbers as the runs it is made of.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim V=models/leaf2011.ini T=examples/trips/demo.csv O=build/tests/evsim_demo
mkdir -p $O
fail=0
for r in full fuzzy none; do
  $E run --vehicle $V --regen $r $T --json > $O/$r.json || { echo "FAIL: run --regen $r"; exit 1; }
done
val() { sed -n "s/^  \"$2\": \([^,]*\),*$/\1/p" $O/$1.json; }
# every number of the three summaries as awk variables f_KEY, z_KEY, n_KEY
vars=$(for r in full fuzzy none; do
  p=$(echo $r | cut -c1); [ $r = fuzzy ] && p=z
  sed -n "s/^  \"\([a-z_0-9]*\)\": \(-*[0-9][0-9.e+-]*\),*$/-v ${p}_\1=\2/p" $O/$r.json
done)
# assert "description" awk-expression
assert() {
  if awk $vars "BEGIN { exit !($2) }"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi
}
assert "regen energy: none = 0 < fuzzy <= full" \
  "n_regenerative_braking_kwh == 0 && z_regenerative_braking_kwh > 0 && z_regenerative_braking_kwh <= f_regenerative_braking_kwh"
assert "battery recovered: none = 0 < fuzzy <= full" \
  "n_battery_recovered_kwh == 0 && z_battery_recovered_kwh > 0 && z_battery_recovered_kwh <= f_battery_recovered_kwh"
assert "mechanical brake: full <= fuzzy <= none" \
  "f_mechanical_brake_kwh <= z_mechanical_brake_kwh && z_mechanical_brake_kwh <= n_mechanical_brake_kwh"
assert "traction energy does not depend on the strategy" \
  "f_traction_kwh == z_traction_kwh && z_traction_kwh == n_traction_kwh && f_traction_kwh > 0"
d="(x - y < 1e-6 * y && y - x < 1e-6 * y)"
assert "braking demand (mechanical + regenerative) is the same under all three" \
  "(x = f_mechanical_brake_kwh + f_regenerative_braking_kwh) > 0 && (y = z_mechanical_brake_kwh + z_regenerative_braking_kwh) && $d && (y = n_mechanical_brake_kwh) && $d"
assert "eq 20 = eq 18 - eq 19 under each" \
  "(x = f_battery_total_kwh) && (y = f_battery_supplied_kwh - f_battery_recovered_kwh) && $d && (x = z_battery_total_kwh) && (y = z_battery_supplied_kwh - z_battery_recovered_kwh) && $d && (x = n_battery_total_kwh) && (y = n_battery_supplied_kwh) && $d"
assert "final SOC: none < fuzzy < full" \
  "n_soc_final_pct < z_soc_final_pct && z_soc_final_pct < f_soc_final_pct"
assert "distance 15-25 km, as the demo's generator says" "f_distance_km > 15 && f_distance_km < 25"

# compare prints the runs' numbers (Table 5, 2 decimals)
$E compare --vehicle $V $T > $O/compare.txt || { echo "FAIL: compare"; exit 1; }
for tb in "Table 3" "Table 4" "Table 5" "Table 6"; do
  grep -q "^$tb" $O/compare.txt || { echo "FAIL: compare has no $tb"; fail=1; }
done
want=$(awk -v z="$(val fuzzy regenerative_braking_kwh)" -v f="$(val full regenerative_braking_kwh)" \
  'BEGIN { printf "%.2f %.2f", z, f }')
got=$(sed -n 's/^  Recovered by regen. \[kWh\] *\([0-9.]*\) *\([0-9.]*\)$/\1 \2/p' $O/compare.txt)
[ "$want" = "$got" ] && echo "ok   compare Table 5 = the runs ($got)" ||
  { echo "FAIL compare Table 5 regen '$got', runs give '$want'"; fail=1; }

# the per-sample CSV: the documented header and one row per log row
$E run --vehicle $V --regen fuzzy $T -o $O/samples.csv > /dev/null || fail=1
hdr="time_s,distance_m,speed_kmh,accel_ms2,jerk_ms3,grade_pct,beta,torque_gearbox_nm,torque_motor_nm,torque_mech_nm,motor_efficiency,power_w,current_a,voltage_v,soc_pct,accessory_w"
[ "$(head -1 $O/samples.csv)" = "$hdr" ] || { echo "FAIL: -o header"; fail=1; }
[ $(($(wc -l < $O/samples.csv) - 1)) -eq $(($(wc -l < $T) - 1)) ] || { echo "FAIL: -o rows"; fail=1; }
awk -F, 'NR > 1 && $7 != "" && ($7 < 0 || $7 > 1) { bad = 1 } END { exit bad }' $O/samples.csv ||
  { echo "FAIL: beta outside [0, 1]"; fail=1; }
# a trip from standard input: the same figures as from the file; read once
$E run --vehicle $V --json $T | sed "s|$T|<stdin>|" > $O/file.json
$E run --vehicle $V --json - < $T > $O/stdin.json || fail=1
if [ -s $O/stdin.json ] && cmp -s $O/file.json $O/stdin.json; then
  echo "ok   a trip from standard input (-) gives the file's figures"
else
  diff $O/file.json $O/stdin.json | head -5; echo "FAIL: run - differs from run FILE"; fail=1
fi
if $E run --vehicle $V - - < $T > /dev/null 2> $O/twice.err; then
  echo "FAIL: - given twice was accepted"; fail=1
elif grep -q "standard input ('-') is read already, as an earlier trip" $O/twice.err; then
  echo "ok   - twice: $(grep -m1 'is read already' $O/twice.err)"
else
  cat $O/twice.err; echo "FAIL: the message for - given twice"; fail=1
fi
# the accessory power charged: the vehicle's constant on a log without aux_w
acc=$(sed -n 's/^accessory_power_w *= *\([0-9.]*\).*/\1/p' $V)
if awk -F, -v a="$acc" 'NR > 1 && $16 != a ".000" { bad = 1 } END { exit bad || NR < 2 }' $O/samples.csv; then
  echo "ok   -o accessory_w is the vehicle's $acc W on every row"
else
  echo "FAIL: -o accessory_w is not the vehicle's $acc W"; fail=1
fi
exit $fail
