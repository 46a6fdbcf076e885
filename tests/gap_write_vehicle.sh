#!/bin/sh
# gap_write_vehicle: `evsim gap --write-vehicle OUT.ini` writes the vehicle
# with the selected effects as its keys, and `evsim run --vehicle OUT.ini`
# on the same trips reproduces gap's final figures: per trip, the current
# RMSE, the energy error and the SOC end error to 1e-9 (relative).  Two
# synthetic trips (the base trip of tests/gap/lib.sh with a battery
# temperature; one with a logged aux_w, one without, so that aux_load
# lands in accessory_base_w and accessory_power_w alike) with six effects
# injected, time_lag among them; gap's own selection, then three sets of
# --effects and --force that turn every effect into its keys.  OUT.ini is in another
# directory than the vehicle, so its motor map's path is rewritten.  A
# fitted value that leaves a key's range is an error: nothing is written,
# the --json of the same run neither.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
need_built "$GAP_EVSIM"
d=build/tests/gap_write_vehicle
rm -rf $d && mkdir -p $d/out
gap_base_trip $d/base0.csv || { echo "FAIL: no base trip"; exit 1; }
awk -F, -v OFS=, 'NR == 1 { print $0, "battery_c"; next }
  { printf "%s,%.3f\n", $0, 22 - 17 * exp(-$1 / 900) }' $d/base0.csv > $d/base.csv
awk -F, -v OFS=, 'NR == 1 { print $0, "aux_w"; next } { print $0, 300 + 200 * sin($1 / 100) }' \
  $d/base.csv > $d/base_aux.csv
fx=aux_load=600,drivetrain_warmup=10,mass=150,time_lag=1.2,regen_cutoff_speed=12:5,resistance_temperature=2500
$GAP_EVSIM synth --vehicle $GAP_VEH --effect $fx --noise-a 2 --noise-v 0.3 --seed 31 $d/base.csv -o $d/t1.csv &&
  $GAP_EVSIM synth --vehicle $GAP_VEH --effect $fx --noise-a 2 --noise-v 0.3 --seed 32 $d/base_aux.csv \
    -o $d/t2.csv || { echo "FAIL: synth"; exit 1; }
fail=0
# check NAME [gap options]: gap --write-vehicle, then run on the written vehicle
check() {
  name=$1; shift
  $GAP_EVSIM gap --vehicle ${VEH:-$GAP_VEH} $d/t1.csv $d/t2.csv "$@" --json $d/$name.json \
    --write-vehicle $d/out/$name.ini --quiet 2> $d/$name.err ||
    { echo "FAIL $name: gap"; cat $d/$name.err; fail=1; return; }
  $GAP_EVSIM run --vehicle $d/out/$name.ini --json $d/t1.csv $d/t2.csv > $d/$name.run.json 2> $d/$name.run.err ||
    { echo "FAIL $name: run on the written vehicle"; cat $d/$name.run.err; fail=1; return; }
  sel=$(gap_selected $d/$name.json | tr '\n' ' ')
  keys=$(grep -c '; gap: ' $d/out/$name.ini)
  # gap's per-trip final figures and run's, in trip order
  g=$(grep -o '"final": {[^}]*}' $d/$name.json | tail -n 2 |
      sed 's/.*"rmse_current_a": \([^,]*\), "energy_error_pct": \([^,]*\), "soc_end_error_pp": \([^}]*\)}/\1 \2 \3/')
  r=$(awk '/"current_rmse_a"/ { gsub(/[",]/, ""); c = $2 } /"energy_error_pct"/ { gsub(/[",]/, ""); e = $2 }
           /"soc_end_error_pp"/ { gsub(/[",]/, ""); s = $2 } /^  }/ { print c, e, s }' $d/$name.run.json)
  if printf '%s\n%s\n' "$g" "$r" | awk '
      NR <= 2 { g[NR] = $0; next }
      { split(g[NR - 2], a); for (k = 1; k <= 3; k++) { d = a[k] - $k; if (d < 0) d = -d
          t = a[k] < 0 ? -a[k] : a[k]; if (!(d <= 1e-9 * t + 1e-12)) bad = 1 } n++ }
      END { exit !(n == 2 && !bad) }'; then
    echo "ok   $name: selected $sel-> $keys keys; run reproduces gap's final per trip: $(echo $r | tr '\n' ' ')"
  else
    echo "FAIL $name: gap's final (rmse, energy %, soc pp) per trip:"; echo "$g"; echo "  run's:"; echo "$r"; fail=1
  fi
  for e in $sel; do
    grep -q "^;   $e " $d/out/$name.ini || { echo "FAIL $name: $e not in the header"; fail=1; }
  done
}
check auto
a=aux_load,regen_cutoff_speed,mass,drivetrain_warmup,resistance_temperature,capacity
b=aux_temperature,regen_power_cap,rolling_resistance,drag,grade_offset,battery_resistance
check force_a --effects $a --force $a
check force_b --effects $b --force $b
check force_c --effects motor_efficiency,tyre_warmup --force motor_efficiency,tyre_warmup
# the cold pack's regeneration cap needs a vehicle with one to lower
sed 's|^efficiency_map *= *\([^/][^ ]*\)|efficiency_map = '"$PWD"'/models/\1|' $GAP_VEH > $d/cold.ini
printf '\n[regen]\ncold_cap_max_w = 30000\ncold_c = 15\n' >> $d/cold.ini
VEH=$d/cold.ini check force_d --effects regen_cold_cap --force regen_cold_cap
grep -q "^cold_w_per_k = .*; gap: regen_cold_cap w_per_k" $d/out/force_d.ini ||
  { echo "FAIL force_d: no cold_w_per_k key"; fail=1; }
# the header: the command, the trips, the final figures
grep -q "^;   evsim gap --vehicle $GAP_VEH $d/t1.csv $d/t2.csv --json" $d/out/auto.ini &&
  grep -q "^;   $d/t2.csv$" $d/out/auto.ini && grep -q "^; gives too (the same trip options): current rmse" $d/out/auto.ini ||
  { echo "FAIL: the header does not name the command, the trips and the figures"; fail=1; }
grep -q "^aux_load\|accessory_base_w = .*; gap: aux_load" $d/out/force_a.ini &&
  grep -q "^accessory_power_w = .*; gap: aux_load" $d/out/force_a.ini ||
  { echo "FAIL: aux_load not in both base loads (a trip with aux_w, one without)"; fail=1; }
grep -q "^efficiency_map = \.\./\.\./\.\./\.\./models/leaf2011_motor.csv" $d/out/auto.ini ||
  { echo "FAIL: the map's path is not rewritten for $d/out"; fail=1; }
# out of range: an accessory load that takes the base loads below zero
$GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=-900 --noise-a 2 --seed 5 $d/base.csv -o $d/neg.csv || fail=1
$GAP_EVSIM gap --vehicle $GAP_VEH $d/neg.csv --force aux_load --json $d/neg.json \
  --write-vehicle $d/out/neg.ini --quiet 2> $d/neg.err
rc=$?
if [ $rc -eq 1 ] && [ ! -e $d/out/neg.ini ] && [ ! -e $d/neg.json ] &&
   grep -q "error: 'accessory_power_w' must be between 0 and 100000 W" $d/neg.err; then
  echo "ok   out of range: exit 1, nothing written: $(grep error: $d/neg.err | head -n 1)"
else
  echo "FAIL: out of range: exit $rc"; cat $d/neg.err; ls $d/out; fail=1
fi
exit $fail
