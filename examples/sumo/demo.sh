#!/bin/sh
# `make sumo-demo`: the scenario of build.sh at its default size (a 5 x 5
# hilly grid, 1 km square, 300 LEAFs departing over 10 minutes, 30 minutes
# simulated), SUMO's battery energy per vehicle from its battery-output,
# and evsim's for the same vehicles from the fcd-output, side by side; then
# the fleet under a ladder of vehicle files from SUMO's assumptions to
# models/leaf2011.ini, which says where the difference comes from
# (README.md beside this file).  Prints a message and exits 77 where SUMO
# is absent.
set -eu
cd "$(dirname "$0")/../.."
dir=build/sumo/demo
E=build/evsim
rc=0
sh examples/sumo/build.sh "$dir" 5 300 1800 42 || rc=$?
[ $rc -eq 0 ] || exit $rc
# per vehicle: the last battery-output record holds its totals
awk '/<vehicle / {
  match($0, /id="[^"]*"/); id = substr($0, RSTART + 4, RLENGTH - 5)
  match($0, /totalEnergyConsumed="[^"]*"/); c[id] = substr($0, RSTART + 21, RLENGTH - 22)
  match($0, /totalEnergyRegenerated="[^"]*"/); r[id] = substr($0, RSTART + 24, RLENGTH - 25)
  n[id]++
} END { for (i in c) print i, n[i], c[i], r[i] }' "$dir/battery.xml" | sort > "$dir/sumo_battery.txt"

# the vehicle files of the ladder, from SUMO's assumptions to leaf2011.ini
sh examples/sumo/vehicles.sh "$dir"
fcd="--format sumo-fcd $dir/fcd.xml"
for v in v0_sumo v1_torque v2_motor v3_battery; do
  $E run --vehicle "$dir/$v.ini" $fcd --json-lines > "$dir/$v.jsonl" 2>/dev/null
done
t0=$(date +%s.%N)
$E run --vehicle models/leaf2011.ini --compare-regen $fcd --json-lines > "$dir/evsim.jsonl" 2>"$dir/evsim.err"
t1=$(date +%s.%N)

# one line per vehicle: id km, then supplied recovered total of each file
val='function val(s, k,   i, r) { i = index(s, "\"" k "\": "); if (!i) return "nan"
       r = substr(s, i + length(k) + 4); sub(/[,}].*/, "", r); gsub(/"/, "", r); return r }'
for f in v0_sumo evsim; do
  awk "$val"' { b = $0; if (i = index(b, "\"by_regen\"")) b = substr(b, i)
    fz = substr(b, index(b, "\"fuzzy\""))
    print val($0, "vehicle_id"), val($0, "distance_km"), val($0, "battery_supplied_kwh") * 1000,
          val($0, "battery_recovered_kwh") * 1000, val($0, "battery_total_kwh") * 1000,
          val(fz, "battery_recovered_kwh") * 1000, val(fz, "battery_total_kwh") * 1000 }' \
    "$dir/$f.jsonl" | sort > "$dir/$f.txt"
done
join "$dir/sumo_battery.txt" "$dir/v0_sumo.txt" | join - "$dir/evsim.txt" | sort -n |
  awk -v out="$dir/side_by_side.txt" '
  BEGIN {
    h1 = sprintf("%-7s %7s | %-26s | %-9s | %-26s | %-17s", "", "", "SUMO battery device [Wh]",
                 "as SUMO", "evsim, --regen full [Wh]", "evsim, FLmRB [Wh]")
    h2 = sprintf("%-7s %7s | %8s %8s %8s | %9s | %8s %8s %8s | %8s %8s", "vehicle", "km", "used",
                 "regen", "net", "net", "supplied", "recov.", "net", "recov.", "net")
    print h1; print h2; print h1 > out; print h2 > out }
  { # id steps used regen | km sup rec tot fzrec fztot (as SUMO) | km sup rec tot fzrec fztot
    line = sprintf("%-7s %7.3f | %8.1f %8.1f %8.1f | %9.1f | %8.1f %8.1f %8.1f | %8.1f %8.1f",
                   $1, $11, $3, $4, $3 - $4, $8, $12, $13, $14, $15, $16)
    print line > out; if (NR <= 12) print line
    n++; K += $11; U += $3; R += $4; S0 += $8; A += $12; B += $13; C += $14; F += $15; G += $16
    d = ($14 - ($3 - $4)); if ($3 - $4 > 50) { rel = d / ($3 - $4); sr += rel; nr++ } }
  END {
    printf "...     (all %d vehicles in %s)\n", n, out
    printf "%-7s %7.1f | %8.0f %8.0f %8.0f | %9.0f | %8.0f %8.0f %8.0f | %8.0f %8.0f\n",
           "fleet", K, U, R, U - R, S0, A, B, C, F, G
    printf "evsim --regen full uses %+.1f %% of SUMO'"'"'s net energy over the fleet (mean %+.1f %% per vehicle above 50 Wh), the FLmRB %+.1f %%\n",
           100 * (C - (U - R)) / (U - R), 100 * sr / nr, 100 * (G - (U - R)) / (U - R) }'
echo
echo "Where the difference comes from: the fleet under vehicle files from SUMO's assumptions"
echo "(examples/sumo/README.md) to models/leaf2011.ini, one change a row, --regen full:"
sumo_net=$(awk '{ u += $3; r += $4 } END { printf "%.4f", (u - r) / 1000 }' "$dir/sumo_battery.txt")
awk '{ u += $3; r += $4 } END { printf "  %-58s %9.2f %9.2f %9.2f\n", "SUMO 1.15 battery device (used, regenerated, net kWh)", u / 1000, r / 1000, (u - r) / 1000 }' "$dir/sumo_battery.txt"
row() {
  $E summary --json "$1" | awk -v what="$2" -v sn="$sumo_net" '
    /"battery_supplied_kwh"/ && !s { s = $2 + 0 } /"battery_recovered_kwh"/ && !r { r = $2 + 0 }
    /"battery_total_kwh"/ && !t { t = $2 + 0 }
    END { printf "  %-58s %9.2f %9.2f %9.2f  (net %+.1f %% vs SUMO)\n", what, s, r, t, 100 * (t - sn) / sn }'
}
row "$dir/v0_sumo.jsonl" "evsim with SUMO's assumptions (no limits, eta 0.9, no R)"
row "$dir/v1_torque.jsonl" "+ the LEAF's torque limits (280 / -127 N m)"
row "$dir/v2_motor.jsonl" "+ its motor efficiency map (0.85-0.95)"
row "$dir/v3_battery.jsonl" "+ its battery: R+, R- per SOC, charge efficiency 0.97 (*)"
row "$dir/evsim.jsonl" "+ air density 1.25, g 9.8: models/leaf2011.ini, full"
$E summary "$dir/evsim.jsonl" | sed -n 's/^  fuzzy (FLmRB) *\([0-9.]*\) *\([0-9.]*\) *\([0-9.]*\).*/\1 \2 \3/p' |
  awk -v sn="$sumo_net" '{ printf "  %-58s %9.2f %9.2f %9.2f  (net %+.1f %% vs SUMO)\n", "the same with the FLmRB (--regen fuzzy)", $1, $2, $3, 100 * ($3 - sn) / sn }'
echo "  (*) internal resistance and charge efficiency cost SOC, not energy at the terminals,"
echo "      where eq 18-20 and SUMO's device both book it"
echo
sed -n 's/^ *\(Duration\|UPS\|Real time factor\|Inserted\): */\1 /p' "$dir/sumo.log" | tr '\n' ' ' |
  awk -v wall="$(cat "$dir/sumo.time")" '{ printf "SUMO 1.15: simulation loop %s, %s updates/s, real-time factor %s; the sumo process (with its outputs) %.2f s wall\n", $2, $8, $6, wall }'
ls -l "$dir/fcd.xml" | awk -v s="$(echo "$t0 $t1" | awk '{ print $2 - $1 }')" -v n="$(wc -l < "$dir/evsim.jsonl")" \
  '{ printf "evsim: fcd-output %.1f MB, %d vehicles read and simulated three times (fuzzy, full, none) in %.2f s wall\n", $5 / 1e6, n, s }'
