#!/bin/sh
# gap_tum: withheld-effect checks on the shared BMW i3 logs (skips without
# ../shared).  Winter (B trips, 1-7.5 degC) read WITHOUT their heating and
# A/C columns: the top effect must be an accessory load, selected, and the
# accessory energy gap states (its accessory statement: the selected
# accessory effects' energy over the measured samples) must be within 15 %
# of the heating + A/C energy that was withheld.  Summer (the A trips lint does not flag) with
# the logged accessory power fed in: no accessory effect may be selected.
#
# The withheld energy is integrated here from the raw logs, over the
# samples gap analyses: the stretches it reports as logger fills (notes on
# stderr: TripB02 has 160 s of linear ramps in which the heating channel
# climbs to 40 kW) are left out of both.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
S=../shared/data/tum-bmw-i3
need_shared $S/TripB02.csv
d=build/tests/gap_tum
mkdir -p $d
V=models/bmw_i3.ini
fail=0
$GAP_EVSIM gap --vehicle $V --format tum-i3 --map aux_w= $S/TripB*.csv --json $d/winter.json \
  > $d/winter.txt 2> $d/winter.err || { echo "FAIL: gap on the winter trips"; cat $d/winter.err; exit 1; }
# heating + A/C energy of the logs outside the fills, kWh
withheld=$(for f in $S/TripB*.csv; do gap_withheld $f $d/winter.err; done | awk '{ s += $1 } END { printf "%.4f", s }')
nfill=$(grep -c "exact straight line" $d/winter.err)
top=$(gap_first_effect $d/winter.json)
line=$(gap_effect_line $d/winter.json "$top")
est=$(gap_accessory $d/winter.json energy_kwh)
echo "winter: top effect $top (selected: $(gap_field "$line" selected)), accessory energy" \
     "estimate $est kWh, withheld heating + A/C $withheld kWh ($nfill logger fills left out)"
echo "winter: selected: [$(gap_selected $d/winter.json | tr '\n' ' ')]"
echo "winter: accessory verdict: $(gap_verdict $d/winter.json)"
case $top in aux_load|aux_temperature) ;; *) echo "FAIL: top winter effect is $top"; fail=1 ;; esac
[ "$(gap_field "$line" selected)" = true ] || { echo "FAIL: $top not selected"; fail=1; }
[ "$nfill" -ge 1 ] || { echo "FAIL: the TripB02 fill was not reported"; fail=1; }
awk -v e="$est" -v w="$withheld" 'BEGIN { r = e / w
  printf "winter: estimate / withheld = %.3f (within 0.85 .. 1.15: %s)\n", r,
    (r >= 0.85 && r <= 1.15) ? "yes" : "NO"
  exit !(r >= 0.85 && r <= 1.15) }' || { echo "FAIL: the accessory estimate is not within 15 % of the withheld energy"; fail=1; }

# the summer trips whose channels evsim lint does not flag (A03 A05 A06 A08
# A13 log heating the battery does not deliver: they want a negative load)
$GAP_EVSIM lint --format tum-i3 --vehicle $V $S/TripA*.csv > $d/summer.lint 2> /dev/null
clean=$(sed -n 's|: clean.*||p' $d/summer.lint)
[ "$(echo "$clean" | wc -w)" -ge 15 ] || { echo "FAIL: lint left $(echo "$clean" | wc -w) clean summer trips"; exit 1; }
# shellcheck disable=SC2086
$GAP_EVSIM gap --vehicle $V --format tum-i3 $clean --json $d/summer.json \
  > $d/summer.txt 2> $d/summer.err || { echo "FAIL: gap on the summer trips"; cat $d/summer.err; exit 1; }
sel=$(gap_selected $d/summer.json | tr '\n' ' ')
for a in aux_load aux_temperature; do
  l=$(gap_effect_line $d/summer.json $a)
  echo "summer: $a $(printf '%s' "$l" | sed -n 's/.*"params": {\([^}]*\)}.*/\1/p'), energy $(gap_field "$l" energy_kwh) kWh, selected $(gap_field "$l" selected)"
done
echo "summer: selected: [$sel]"
case " $sel " in *" aux_load "*|*" aux_temperature "*) echo "FAIL: accessory effect selected on summer trips"; fail=1 ;; esac
exit $fail
