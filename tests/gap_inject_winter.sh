#!/bin/sh
# gap_inject_winter: injection and recovery of the winter effects.  The
# base trip of tests/gap/lib.sh (30 min, ambient 2 -> 12 degC) gets a
# battery temperature warming from 5 to 22 degC (time constant 900 s);
# `evsim synth` injects each effect with 2 A / 0.3 V noise and `evsim gap`,
# not told which, must rank it first, select it, recover its parameter
# within 5 % and shrink the held-out current error:
#   drivetrain_warmup       10 N/K below 20 degC, decaying with 600 s
#   tyre_warmup             0.02 /K below 20 degC, decaying over 10 km
#   resistance_temperature  B = 3000 K (R x 2.1 at 5 degC against 25)
#   regen_cold_cap          2500 W/K below 15 degC from a 30 kW cap (a
#                           vehicle with [regen] cold_cap_max_w: 5 kW at 5 degC)
# Then the drivetrain's warm-up with the cabin's (both decay from the
# start: one is a road load, the other an accessory load), the three of
# them with --fit-voltage (the battery's resistance shows in the voltage),
# and a clean log that must select nothing.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
need_built "$GAP_EVSIM"
d=build/tests/gap_inject_winter
mkdir -p $d
gap_base_trip $d/base0.csv || { echo "FAIL: no base trip"; exit 1; }
awk -F, -v OFS=, 'NR == 1 { print $0, "battery_c"; next }
  { printf "%s,%.3f\n", $0, 22 - 17 * exp(-$1 / 900) }' $d/base0.csv > $d/base.csv
fail=0
# within(GOT, WANT, PCT): |GOT - WANT| <= PCT % of WANT
within() { awk -v g="$1" -v w="$2" -v p="$3" 'BEGIN { e = (g - w) / w; if (e < 0) e = -e; exit !(e <= p / 100) }'; }
while read -r spec key; do
  name=${spec%%=*} val=${spec#*=}
  $GAP_EVSIM synth --vehicle $GAP_VEH --effect "$spec" --noise-a 2 --noise-v 0.3 --seed 7 \
    $d/base.csv -o $d/$name.csv || { echo "FAIL $name: synth"; fail=1; continue; }
  $GAP_EVSIM gap --vehicle $GAP_VEH $d/$name.csv --json $d/$name.json --quiet ||
    { echo "FAIL $name: gap"; fail=1; continue; }
  top=$(gap_first_effect $d/$name.json)
  line=$(gap_effect_line $d/$name.json $name)
  got=$(gap_param "$line" "$key")
  b=$(gap_field "$line" heldout_rmse_before) a=$(gap_field "$line" heldout_rmse_after)
  echo "$name: injected $val, top $top, selected $(gap_field "$line" selected), fitted $key=$got, held-out $b -> $a"
  [ "$top" = "$name" ] || { echo "FAIL $name: ranked first is $top"; fail=1; }
  [ "$(gap_field "$line" selected)" = true ] || { echo "FAIL $name: not selected"; fail=1; }
  within "$got" "$val" 5 || { echo "FAIL $name: $got is not within 5 % of $val"; fail=1; }
  awk -v b="$b" -v a="$a" 'BEGIN { exit !(a < b) }' || { echo "FAIL $name: no shrink"; fail=1; }
done <<'LIST'
drivetrain_warmup=10 n_per_k
tyre_warmup=0.02 per_k
resistance_temperature=3000 b_k
LIST

# effects (NAME KEY VALUE ...) must all be selected and recovered within 5 %
recovered() { # JSON NAME KEY VALUE ...
  j=$1; shift
  while [ $# -gt 0 ]; do
    l=$(gap_effect_line $j $1); g=$(gap_param "$l" $2)
    echo "  $1: $2=$g (injected $3), selected $(gap_field "$l" selected)"
    [ "$(gap_field "$l" selected)" = true ] && within "$g" "$3" 5 || { echo "FAIL $j: $1"; fail=1; }
    shift 3
  done
}
$GAP_EVSIM synth --vehicle $GAP_VEH --effect drivetrain_warmup=10,aux_temperature=40:250 \
  --noise-a 2 --noise-v 0.3 --seed 8 $d/base.csv -o $d/two.csv &&
  $GAP_EVSIM gap --vehicle $GAP_VEH $d/two.csv --json $d/two.json --quiet || fail=1
echo "drivetrain and cabin warm-up together: selected $(gap_selected $d/two.json | tr '\n' ' ')"
recovered $d/two.json drivetrain_warmup n_per_k 10 aux_temperature warmup_w_per_degc 250 \
  aux_temperature w_per_degc 40
$GAP_EVSIM synth --vehicle $GAP_VEH \
  --effect drivetrain_warmup=10,aux_temperature=40:250,resistance_temperature=3000 \
  --noise-a 2 --noise-v 0.3 --seed 8 $d/base.csv -o $d/three.csv &&
  $GAP_EVSIM gap --vehicle $GAP_VEH --fit-voltage $d/three.csv --json $d/three.json --quiet || fail=1
echo "the three with --fit-voltage: selected $(gap_selected $d/three.json | tr '\n' ' ')"
recovered $d/three.json drivetrain_warmup n_per_k 10 aux_temperature warmup_w_per_degc 250 \
  resistance_temperature b_k 3000

# the cold pack's regeneration cap: on a vehicle that has one to lower
sed 's|^efficiency_map *= *\([^/][^ ]*\)|efficiency_map = '"$PWD"'/models/\1|' $GAP_VEH > $d/cold.ini
printf '\n[regen]\ncold_cap_max_w = 30000\ncold_c = 15\n' >> $d/cold.ini
if $GAP_EVSIM synth --vehicle $d/cold.ini --effect regen_cold_cap=2500 --noise-a 2 --noise-v 0.3 \
     --seed 7 $d/base.csv -o $d/cold.csv &&
   $GAP_EVSIM gap --vehicle $d/cold.ini $d/cold.csv --json $d/cold.json --quiet; then
  top=$(gap_first_effect $d/cold.json)
  line=$(gap_effect_line $d/cold.json regen_cold_cap)
  got=$(gap_param "$line" w_per_k)
  b=$(gap_field "$line" heldout_rmse_before) a=$(gap_field "$line" heldout_rmse_after)
  echo "regen_cold_cap: injected 2500, top $top, selected $(gap_field "$line" selected), fitted w_per_k=$got, held-out $b -> $a"
  [ "$top" = regen_cold_cap ] || { echo "FAIL regen_cold_cap: ranked first is $top"; fail=1; }
  [ "$(gap_field "$line" selected)" = true ] || { echo "FAIL regen_cold_cap: not selected"; fail=1; }
  within "$got" 2500 5 || { echo "FAIL regen_cold_cap: $got is not within 5 % of 2500"; fail=1; }
  awk -v b="$b" -v a="$a" 'BEGIN { exit !(a < b) }' || { echo "FAIL regen_cold_cap: no shrink"; fail=1; }
  $GAP_EVSIM synth --vehicle $d/cold.ini --effect none --noise-a 2 --noise-v 0.3 --seed 9 \
    $d/base.csv -o $d/cold0.csv && $GAP_EVSIM gap --vehicle $d/cold.ini $d/cold0.csv --json $d/cold0.json --quiet || fail=1
  sel=$(gap_selected $d/cold0.json | tr '\n' ' ')
  echo "clean log, vehicle with a cold cap: selected: [${sel}]"
  [ -z "$sel" ] || { echo "FAIL clean (cold cap vehicle): selected $sel"; fail=1; }
else
  echo "FAIL regen_cold_cap: synth or gap"; fail=1
fi

$GAP_EVSIM synth --vehicle $GAP_VEH --effect none --noise-a 2 --noise-v 0.3 --seed 9 \
  $d/base.csv -o $d/clean.csv && $GAP_EVSIM gap --vehicle $GAP_VEH $d/clean.csv --json $d/clean.json --quiet || fail=1
sel=$(gap_selected $d/clean.json | tr '\n' ' ')
echo "clean log: selected: [${sel}]"
[ -z "$sel" ] || { echo "FAIL clean: selected $sel"; fail=1; }
exit $fail
