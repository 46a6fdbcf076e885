#!/bin/sh
# evsim_battery_full (issue 15 #6): the simulated SOC went above 100 %
# (10 min down an 8 % hill from full: 110 % with the LEAF), and a negative
# measured accessory power charged the battery.  A full battery takes no
# charge: regeneration is limited to what the accessories use, the rest of
# the braking goes to the friction brakes, and the run reports it.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim V=models/leaf2011.ini O=build/tests/evsim_battery_full
rm -rf $O && mkdir -p $O
fail=0
# 10 min at 50 km/h down 8 %, then 10 min up 3 %
awk 'BEGIN { print "time_s,speed_kmh,grade_pct"
  for (t = 0; t <= 1200; t++) printf "%d,50,%d\n", t, t < 600 ? -8 : 3 }' > $O/hill.csv
val() { sed -n "s/^  \"$2\": \([^,]*\),*$/\1/p" $O/$1.json; }
for s in 100 95 50; do
  $E run --vehicle $V --soc0 $s $O/hill.csv --json > $O/s$s.json || { echo "FAIL: run --soc0 $s"; fail=1; }
  $E run --vehicle $V --soc0 $s $O/hill.csv -o $O/s$s.csv > $O/s$s.txt || fail=1
done
# the largest SOC any sample reaches (per-sample soc_pct, column 15)
maxsoc() { awk -F, 'NR > 1 && $15 > m { m = $15 } END { printf "%.9f", m }' $O/$1.csv; }
for s in 100 95; do
  m=$(maxsoc s$s) n=$(val s$s battery_full_samples) k=$(val s$s battery_full_kwh)
  if awk -v m="$m" -v n="$n" -v k="$k" 'BEGIN { exit !(m <= 100 + 1e-9 && n > 0 && k > 0) }'; then
    echo "ok   --soc0 $s: SOC at most $m %, battery full on $n samples, $k kWh to the friction brakes"
  else
    echo "FAIL --soc0 $s: max SOC $m %, full samples '$n', kWh '$k'"; fail=1
  fi
done
grep -q "^full     battery full on" $O/s100.txt || { echo "FAIL: the text summary does not say so"; fail=1; }
# From 50 % nothing is limited; the braking demand (eq 16 + 17) is the same
# whichever way it is split, and from full only the accessories' share is
# regenerated: eq 17 - eq 16's extra = the full-battery energy.
b50=$(awk -v a="$(val s50 mechanical_brake_kwh)" -v b="$(val s50 regenerative_braking_kwh)" 'BEGIN { print a + b }')
b100=$(awk -v a="$(val s100 mechanical_brake_kwh)" -v b="$(val s100 regenerative_braking_kwh)" 'BEGIN { print a + b }')
awk -v a="$b50" -v b="$b100" -v n="$(val s50 battery_full_samples)" -v r="$(val s100 regenerative_braking_kwh)" \
    -v f="$(val s100 battery_full_kwh)" -v m="$(val s100 mechanical_brake_kwh)" 'BEGIN {
  d = a - b; if (d < 0) d = -d
  exit !(n == 0 && d < 1e-9 * a && r > 0 && r < 0.05 * a && (f - m) * (f - m) < 1e-18 + 1e-12 * m * m) }' &&
  echo "ok   braking demand $b50 kWh either way; from full, regeneration only for the accessories" ||
  { echo "FAIL: braking books: $b50 vs $b100"; fail=1; }
# from 95 % the SOC reaches 100 % and stays there until the climb
awk -F, 'NR > 1 && $1 >= 400 && $1 <= 600 && ($15 < 99.999999 || $15 > 100 + 1e-9) { bad = 1 }
         NR > 1 && $1 >= 900 && $15 >= 100 { bad = 1 } END { exit bad }' $O/s95.csv &&
  echo "ok   --soc0 95: full by 400 s, held at 100 % down the hill, falling on the climb" ||
  { echo "FAIL: --soc0 95 SOC trace"; fail=1; }
# negative measured accessory power is an error, with the range
awk 'BEGIN { print "time_s,speed_kmh,grade_pct,aux_w"
  for (t = 0; t <= 20; t++) printf "%d,30,0,%s\n", t, t == 7 ? "-1e6" : "300" }' > $O/aux.csv
$E run --vehicle $V $O/aux.csv > /dev/null 2> $O/aux.err
rc=$?
if [ $rc -eq 1 ] && grep -q "^$O/aux.csv:9:8: error: column 'aux_w' out of range \[0, 200000\] W: -1e+06" $O/aux.err; then
  echo "ok   $(cat $O/aux.err)"
else
  echo "FAIL: aux_w -1e6: exit $rc"; cat $O/aux.err; fail=1
fi
exit $fail
