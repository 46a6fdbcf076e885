#!/bin/sh
# sumo_scenario: SUMO end to end.  examples/sumo/build.sh runs a tiny
# scenario (a 3 x 3 hilly grid, 20 LEAFs, 300 s); the fcd reader must read
# SUMO's fcd-output completely (one trip per vehicle, as many samples as
# SUMO's battery-output has for it), and the energy of SUMO's battery model
# restated from the reader's speed, acceleration and grade
# (fcd_test --sumo-energy, the model of examples/sumo/README.md) must equal
# each vehicle's totals in the battery-output within the rounding of
# --precision 4: 0.05 Wh + 0.1 %.  Skips (77) where SUMO is absent.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/fcd_test
need_cmd sumo netconvert duarouter
need_cmd_file() { [ -f "$1" ] || skip_ "$1 is absent (SUMO's tools: sh .ci/deps --sumo)"; }
need_cmd_file "${SUMO_HOME:-/usr/share/sumo}/tools/randomTrips.py"
dir=build/tests/sumo_scenario
rm -rf "$dir"
sh examples/sumo/build.sh "$dir" 3 20 300
rc=$?
[ $rc -eq 0 ] || exit $rc
build/fcd_test --dump "$dir/fcd.xml" > "$dir/dump.txt" || { tail -5 "$dir/dump.txt"; exit 1; }
params=$(sed -n 's/.*key="\([a-zA-Z]*\)" value="\([0-9.]*\)".*/\1=\2/p' examples/sumo/leaf.add.xml |
         tr '\n' , | sed 's/,$//')
build/fcd_test --sumo-energy "$params" "$dir/fcd.xml" > "$dir/ours.txt" || exit 1
# per vehicle: battery-output records and its final totals
awk '/<vehicle / {
  match($0, /id="[^"]*"/); id = substr($0, RSTART + 4, RLENGTH - 5)
  match($0, /totalEnergyConsumed="[^"]*"/); c[id] = substr($0, RSTART + 21, RLENGTH - 22)
  match($0, /totalEnergyRegenerated="[^"]*"/); r[id] = substr($0, RSTART + 24, RLENGTH - 25)
  n[id]++
} END { for (i in c) print i, n[i], c[i], r[i] }' "$dir/battery.xml" | sort > "$dir/sumo.txt"
grep -v '^#' "$dir/ours.txt" | sort > "$dir/ours.sorted"
join "$dir/ours.sorted" "$dir/sumo.txt" | awk -v nsumo="$(wc -l < "$dir/sumo.txt")" '
  function bad(what, x, y) { printf "vehicle %s: %s %s here, %s in SUMO\n", $1, what, x, y; fail = 1 }
  { k++
    if ($2 != $6) bad("samples", $2, $6)
    tol = 0.05 + 0.001 * $7
    if ($4 - $7 > tol || $7 - $4 > tol) bad("Wh consumed", $4, $7)
    tol = 0.05 + 0.001 * $8
    if ($5 - $8 > tol || $8 - $5 > tol) bad("Wh regenerated", $5, $8)
    d = $4 - $7; if (d < 0) d = -d; if (d > worst) worst = d
    used += $7; regen += $8; km += $3 }
  END {
    if (k != nsumo || k < 15) { printf "%d vehicles matched of %d in the battery-output\n", k, nsumo; fail = 1 }
    printf "%d vehicles, %.2f km, SUMO: %.1f Wh consumed, %.1f Wh regenerated; restated from the fcd reader: worst %.4f Wh off\n", k, km, used, regen, worst
    exit fail }' || exit 1
trips=$(grep -c "^trip " "$dir/dump.txt")
ids=$(grep "^trip " "$dir/dump.txt" | awk '{print $2}' | sort -u | wc -l)
[ "$trips" -eq "$ids" ] || { echo "$trips trips for $ids vehicles: some vehicle was split"; exit 1; }
tail -1 "$dir/dump.txt"
