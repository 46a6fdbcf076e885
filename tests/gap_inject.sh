#!/bin/sh
# gap_inject: injection and recovery.  For every effect, `evsim synth`
# injects it at a realistic size (plus 2 A current and 0.3 V voltage noise;
# aux_temperature twice: steady, and with a cabin warm-up)
# into a 30 min synthetic trip; `evsim gap`, not told which, must rank it
# first (or its collinear group first), select it, recover its parameter
# within 5 % (of the change from neutral, for scales and the capacity),
# and shrink the held-out error (current RMSE; SOC RMSE for capacity).
# Then two effects at once, and a clean log that must select nothing.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
d=build/tests/gap_inject
mkdir -p $d
gap_base_trip $d/base.csv || { echo "FAIL: no base trip"; exit 1; }
fail=0
# name=value[:value2]  JSON key  neutral  [2: the key is value2's]
# (recovery is judged on value - neutral)
while read -r spec key neutral which; do
  name=${spec%%=*}
  val=${spec#*=}
  if [ "$which" = 2 ]; then val=${val#*:}; else val=${val%%:*}; fi
  $GAP_EVSIM synth --vehicle $GAP_VEH --effect "$spec" --noise-a 2 --noise-v 0.3 \
    --seed 7 $d/base.csv -o $d/$name.csv || { echo "FAIL $name: synth"; fail=1; continue; }
  $GAP_EVSIM gap --vehicle $GAP_VEH $d/$name.csv --json $d/$name.json --quiet ||
    { echo "FAIL $name: gap"; fail=1; continue; }
  top=$(gap_first_effect $d/$name.json)
  topline=$(gap_effect_line $d/$name.json "$top")
  line=$(gap_effect_line $d/$name.json $name)
  # first, or its collinear group first
  if [ "$top" != "$name" ] && ! printf '%s\n' "$topline" | grep -q "\"group\": \[.*\"$name\""; then
    echo "FAIL $name: ranked first is $top"; fail=1
  fi
  if [ "$(gap_field "$topline" selected)" != true ]; then
    echo "FAIL $name: top effect $top not selected"; fail=1
  fi
  got=$(gap_param "$line" "$key")
  b=$(gap_field "$line" heldout_rmse_before); a=$(gap_field "$line" heldout_rmse_after)
  if [ "$name" = capacity ]; then
    b=$(gap_field "$line" heldout_soc_rmse_pp_before); a=$(gap_field "$line" heldout_soc_rmse_pp_after)
  fi
  verdict=$(awk -v g="$got" -v v="$val" -v z="$neutral" -v b="$b" -v a="$a" 'BEGIN {
    err = (g - v) / (v - z); if (err < 0) err = -err
    r = (err <= 0.05) ? "ok" : "param"
    if (!(a < b)) r = r "+noshrink"
    printf "%s %.1f", r, 100 * err }')
  echo "$name: injected $val, top $top, fitted $key=$got (error ${verdict#* } %), held-out $b -> $a"
  case $verdict in ok\ *) ;; *) echo "FAIL $name: $verdict"; fail=1 ;; esac
done <<'LIST'
aux_load=1500 power_w 0
aux_temperature=100 w_per_degc 0
aux_temperature=40:250 warmup_w_per_degc 0 2
regen_cutoff_speed=12:5 speed_kmh 0
regen_power_cap=20000 power_w 1e9
mass=250 extra_kg 0
rolling_resistance=1.3 scale 1
drag=1.25 scale 1
grade_offset=1.0 offset_pct 0
time_lag=1.5 lag_s 0
battery_resistance=1.5 scale 1
capacity=55 capacity_ah 65
motor_efficiency=0.95 scale 1
LIST

# two effects together: both must be selected and recovered
$GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=1200,mass=300 --noise-a 2 --noise-v 0.3 \
  --seed 8 $d/base.csv -o $d/two.csv && $GAP_EVSIM gap --vehicle $GAP_VEH $d/two.csv --json $d/two.json --quiet || fail=1
sel=$(gap_selected $d/two.json | tr '\n' ' ')
p1=$(gap_param "$(gap_effect_line $d/two.json aux_load)" power_w)
p2=$(gap_param "$(gap_effect_line $d/two.json mass)" extra_kg)
echo "two effects (aux_load=1200, mass=300): selected: $sel; aux_load $p1 W, mass $p2 kg"
case " $sel " in *" aux_load "*) ;; *) echo "FAIL two: aux_load not selected"; fail=1 ;; esac
case " $sel " in *" mass "*) ;; *) echo "FAIL two: mass not selected"; fail=1 ;; esac
awk -v a="$p1" -v m="$p2" 'BEGIN { exit !(a > 960 && a < 1440 && m > 240 && m < 360) }' ||
  { echo "FAIL two: parameters off"; fail=1; }

# fuzzy regeneration (the FLmRB's beta): a regeneration cap on top of it
$GAP_EVSIM synth --vehicle $GAP_VEH --regen fuzzy --effect regen_power_cap=15000 --noise-a 2 \
  --noise-v 0.3 --seed 10 $d/base.csv -o $d/fuzzy.csv &&
  $GAP_EVSIM gap --vehicle $GAP_VEH --regen fuzzy $d/fuzzy.csv --json $d/fuzzy.json --quiet || fail=1
l=$(gap_effect_line $d/fuzzy.json regen_power_cap)
echo "fuzzy regen: top $(gap_first_effect $d/fuzzy.json), cap $(gap_param "$l" power_w) W (injected 15000)"
[ "$(gap_first_effect $d/fuzzy.json)" = regen_power_cap ] &&
  awk -v p="$(gap_param "$l" power_w)" 'BEGIN { exit !(p > 12000 && p < 18000) }' ||
  { echo "FAIL fuzzy: regen_power_cap not recovered"; fail=1; }

# several trips: trained on two, scored on a third (held out: trips)
for s in 11 12 13; do
  $GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=900 --noise-a 2 --noise-v 0.3 \
    --seed $s $d/base.csv -o $d/trip$s.csv || fail=1
done
$GAP_EVSIM gap --vehicle $GAP_VEH $d/trip13.csv --train $d/trip11.csv $d/trip12.csv \
  --json $d/train.json --quiet || fail=1
l=$(gap_effect_line $d/train.json aux_load)
echo "--train: held out $(sed -n 's/.*"heldout": "\([a-z]*\)".*/\1/p' $d/train.json), top $(gap_first_effect $d/train.json)," \
     "aux_load $(gap_param "$l" power_w) W, selected $(gap_field "$l" selected)"
[ "$(gap_first_effect $d/train.json)" = aux_load ] && [ "$(gap_field "$l" selected)" = true ] &&
  grep -q '"heldout": "trips"' $d/train.json &&
  awk -v p="$(gap_param "$l" power_w)" 'BEGIN { exit !(p > 720 && p < 1080) }' ||
  { echo "FAIL --train: aux_load not recovered"; fail=1; }

# the baseline is `evsim run`'s model: the same current error
mse=$($GAP_EVSIM run --vehicle $GAP_VEH $d/aux_load.csv | sed -n 's/.*current MSE, all *\[A^2\] *\([0-9.eE+-]*\).*/\1/p')
rmse=$(sed -n 's/.*"rmse_current_a": \([0-9.eE+-]*\).*/\1/p' $d/aux_load.json | head -n 1)
echo "baseline: gap rmse $rmse A, evsim run mse $mse A^2"
awk -v m="$mse" -v r="$rmse" 'BEGIN { d = sqrt(m) - r; exit !(m > 0 && d < 1e-3 * r && -d < 1e-3 * r) }' ||
  { echo "FAIL: gap's baseline differs from evsim run"; fail=1; }

# a clean log selects nothing
$GAP_EVSIM synth --vehicle $GAP_VEH --effect none --noise-a 2 --noise-v 0.3 --seed 9 \
  $d/base.csv -o $d/clean.csv && $GAP_EVSIM gap --vehicle $GAP_VEH $d/clean.csv --json $d/clean.json --quiet || fail=1
sel=$(gap_selected $d/clean.json | tr '\n' ' ')
echo "clean log: selected: [${sel}]"
[ -z "$sel" ] || { echo "FAIL clean: selected $sel"; fail=1; }
v=$(gap_verdict $d/clean.json)
echo "clean log: accessory verdict: $v"
case $v in "no accessory load beyond the vehicle's"*) ;; *) echo "FAIL clean: the verdict is not 'none'"; fail=1 ;; esac
# the base trip cut to 150 s, with 600 W added and 80 A of noise: the load
# is there, too few data resolve it (the estimate is within two standard
# errors of zero), and gap must not say there is none (it did)
awk -F, 'NR == 1 || $1 <= 150' $d/base.csv > $d/short.csv
$GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=600 --noise-a 80 --noise-v 0.3 --seed 9 \
  $d/short.csv -o $d/short_acc.csv && $GAP_EVSIM gap --vehicle $GAP_VEH $d/short_acc.csv --json $d/short.json --quiet || fail=1
v=$(gap_verdict $d/short.json)
echo "150 s, 600 W, 80 A noise: accessory verdict: $v ($(gap_accessory $d/short.json energy_kwh) +- $(gap_accessory $d/short.json sd_kwh) kWh)"
case $v in "no accessory load"*) echo "FAIL short: a load that is there called none"; fail=1 ;; esac
exit $fail
