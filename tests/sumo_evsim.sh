#!/bin/sh
# sumo_evsim: SUMO to evsim end to end.  A tiny scenario (3 x 3 hilly grid,
# 20 LEAFs, 300 s; examples/sumo/build.sh) is simulated by SUMO; evsim runs
# on its fcd-output (--format sumo-fcd) and must
#  - give one JSON line per vehicle of SUMO's battery-output, no error;
#  - with SUMO's own assumptions (examples/sumo/vehicles.sh v0_sumo.ini: no
#    torque limit, one efficiency 0.747 each way, lossless battery, SUMO's
#    constants) book each vehicle's energy as SUMO's battery device does:
#    used and regenerated within 3 % + 3 Wh (what is left is SUMO adding
#    its constant power before the efficiency, evsim after it);
#  - with models/leaf2011.ini recover less than that (the 127 N m braking
#    limit), and with the FLmRB less again, but more than none (zero).
# Skips (77) where SUMO is absent.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/evsim
need_cmd sumo netconvert duarouter
[ -f "${SUMO_HOME:-/usr/share/sumo}/tools/randomTrips.py" ] ||
  skip_ "randomTrips.py is absent (SUMO's tools: sh .ci/deps --sumo)"
d=build/tests/sumo_evsim
rm -rf $d
sh examples/sumo/build.sh $d 3 20 300 || exit 1
sh examples/sumo/vehicles.sh $d
E=build/evsim
fail=0
awk '/<vehicle / {
  match($0, /id="[^"]*"/); id = substr($0, RSTART + 4, RLENGTH - 5)
  match($0, /totalEnergyConsumed="[^"]*"/); c[id] = substr($0, RSTART + 21, RLENGTH - 22)
  match($0, /totalEnergyRegenerated="[^"]*"/); r[id] = substr($0, RSTART + 24, RLENGTH - 25)
} END { for (i in c) print i, c[i], r[i] }' $d/battery.xml | sort > $d/sumo.txt
$E run --vehicle $d/v0_sumo.ini --format sumo-fcd $d/fcd.xml --json-lines > $d/v0.jsonl 2>$d/v0.err ||
  { echo "FAIL: evsim on SUMO's fcd-output"; cat $d/v0.err; fail=1; }
$E run --vehicle models/leaf2011.ini --compare-regen --format sumo-fcd $d/fcd.xml --json-lines \
  > $d/leaf.jsonl 2>/dev/null || { echo "FAIL: evsim with the LEAF"; fail=1; }
grep -q '"error"' $d/v0.jsonl $d/leaf.jsonl && { echo "FAIL: an error line"; fail=1; }
val='function val(s, k,   i, r) { i = index(s, "\"" k "\": "); if (!i) return "nan"
       r = substr(s, i + length(k) + 4); sub(/[,}].*/, "", r); gsub(/"/, "", r); return r }'
awk "$val"' { print val($0, "vehicle_id"), 1000 * val($0, "battery_supplied_kwh"), 1000 * val($0, "battery_recovered_kwh") }' \
  $d/v0.jsonl | sort > $d/v0.txt
[ "$(wc -l < $d/v0.txt)" -eq "$(wc -l < $d/sumo.txt)" ] ||
  { echo "FAIL: $(wc -l < $d/v0.txt) evsim lines for $(wc -l < $d/sumo.txt) SUMO vehicles"; fail=1; }
join $d/sumo.txt $d/v0.txt | awk '
  function off(a, b) { d = a - b; if (d < 0) d = -d; return d > 3 + 0.03 * b }
  { n++; U += $2; R += $3; S += $4; G += $5
    if (off($4, $2)) { printf "FAIL vehicle %s: %.1f Wh used, SUMO %.1f\n", $1, $4, $2; f = 1 }
    if (off($5, $3)) { printf "FAIL vehicle %s: %.1f Wh regenerated, SUMO %.1f\n", $1, $5, $3; f = 1 } }
  END { if (n < 15) { print "FAIL: only " n " vehicles matched"; f = 1 }
        printf "%d vehicles; SUMO used %.1f, regenerated %.1f Wh; evsim with SUMO'"'"'s assumptions %.1f, %.1f Wh (%+.2f %%, %+.2f %%)\n",
               n, U, R, S, G, 100 * (S - U) / U, 100 * (G - R) / R
        exit f }' || fail=1
sumkwh() { $E summary "$1" | sed -n "s/^  $2 ([^)]*) *[0-9.]* *\([0-9.]*\).*/\1/p"; }
awk -v s0="$(awk "$val"' { r += val($0, "battery_recovered_kwh") } END { print r }' $d/v0.jsonl)" \
    -v fz="$(sumkwh $d/leaf.jsonl fuzzy)" -v fu="$(sumkwh $d/leaf.jsonl full)" -v no="$(sumkwh $d/leaf.jsonl none)" 'BEGIN {
  printf "recovered kWh: SUMO'"'"'s assumptions %.4f, LEAF full %.4f, FLmRB %.4f, none %.4f\n", s0, fu, fz, no
  if (!(s0 > fu && fu > fz && fz > no && no == 0)) { print "FAIL: not as SUMO > full > FLmRB > none = 0"; exit 1 } }' || fail=1
exit $fail
