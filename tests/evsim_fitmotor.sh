#!/bin/sh
# evsim_fitmotor: injection and recovery.  A log is synthesised from a known
# motor + inverter loss model (P_el = T w + L, w = v G / r of
# tests/evsim/car.ini, plus a 600 W accessory channel, 1 A of current noise
# rounded to 0.01 A); `evsim fit-motor` must recover the coefficients:
# linquad within 3 % (k_c, k_e, c) and 5 % (k_i), the power law's exponent
# within 0.03; its map must load in evsim and predict the held-out log's
# drive energy within 1 % (the loss model) and, on a log that only drives,
# within 1 % as the map (one map serves both ways, so on a log that also
# regenerates it cannot be as close); with the generating side's map too
# (--regen-map, efficiency_map_regen) the log that regenerates is within
# 1 % as well.  Then bad input: nothing written, exit 1.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim O=build/tests/evsim_fitmotor V=tests/evsim/car.ini
mkdir -p $O
rm -f $O/*.csv
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL: $*"; fail=1; }
# gen OUT SEED IRON KC KI KE A C [trac]
gen() {
  awk -v seed="$2" -v iron="$3" -v kc="$4" -v ki="$5" -v ke="$6" -v a="$7" -v c="$8" -v trac="$9" 'BEGIN {
    print "time_s,speed_kmh,grade_pct,current_a,voltage_v,motor_torque_nm,aux_w"
    s = seed; rg = 7.937 / 0.309
    for (i = 0; i <= 24000; i++) {
      t = i / 10
      v = 65 + 55 * sin(t / 97 + seed) * sin(t / 31)
      if (v < 0) v = -v
      T = 110 * sin(t / 9 + seed) + 45 * sin(t / 2.3)
      if (trac && T < 0) T = -T
      w = v / 3.6 * rg
      L = kc * T * T + (iron == "power" ? ki * w ^ a : ki * w + ke * w * w) + c
      s = (1103515245 * s + 12345) % 2147483648
      cur = (T * w + L + 600) / 370 + (s / 2147483648 - 0.5) * 2
      printf "%.1f,%.4f,0,%.2f,370,%.3f,600\n", t, v, cur, T
    } }' > "$1"
}
gen $O/fit.csv 1 linquad 0.2 1.5 0.002 1 400
gen $O/val.csv 2 linquad 0.2 1.5 0.002 1 400
gen $O/trac.csv 4 linquad 0.2 1.5 0.002 1 400 trac
$E fit-motor --vehicle $V $O/fit.csv -o $O/map.csv --validate $O/val.csv $O/trac.csv > $O/fit.txt 2> $O/fit.err ||
  { bad "fit-motor failed"; cat $O/fit.err; }
cat $O/fit.txt
sed -n 's/^losses *L = \([^ ]*\) T^2 + \([^ ]*\) w + \([^ ]*\) w^2 + \([^ ]*\) .*/\1 \2 \3 \4/p' $O/fit.txt |
  awk '{ e1 = $1 / 0.2 - 1; e2 = $2 / 1.5 - 1; e3 = $3 / 0.002 - 1; e4 = $4 / 400 - 1
         printf "recovered k_c %.4f (%+.2f %%), k_i %.4f (%+.2f %%), k_e %.6f (%+.2f %%), c %.1f (%+.2f %%)\n",
           $1, 100 * e1, $2, 100 * e2, $3, 100 * e3, $4, 100 * e4
         a1 = e1 < 0 ? -e1 : e1; a2 = e2 < 0 ? -e2 : e2; a3 = e3 < 0 ? -e3 : e3; a4 = e4 < 0 ? -e4 : e4
         exit !(a1 < 0.03 && a2 < 0.05 && a3 < 0.03 && a4 < 0.03) }' > $O/rec.txt
rc=$?
[ $rc -eq 0 ] && [ -s $O/rec.txt ] && ok "linquad: $(cat $O/rec.txt)" || { bad "linquad not recovered: $(cat $O/rec.txt)"; }
# the held-out log's drive energy, by the loss model and by the map as evsim applies it
pct() { # TRIP COLUMN: |the error| in % from the validation table
  sed -n '/^validation/,$p' $O/fit.txt | awk -v t="$1" -v c="$2" '$1 == t { x = $c; sub(/%/, "", x); print x < 0 ? -x : x }'
}
m=$(pct val.csv 4) p=$(pct trac.csv 5)
awk -v m="$m" -v p="$p" 'BEGIN { exit !(m != "" && p != "" && m < 1 && p < 1) }' &&
  ok "held-out energy: loss model $m %, map on a driving-only log $p %, map on val.csv $(pct val.csv 5) %" ||
  bad "held-out energy: model $m %, map $p %"
# the map is one evsim reads
sed "s|^efficiency = .*|efficiency_map = map.csv|" $V > $O/car_map.ini
$E run --vehicle $O/car_map.ini $O/val.csv > $O/run.txt 2> $O/run.err && ok "the map loads (evsim run)" ||
  { bad "evsim run with the map"; cat $O/run.err; }
grep -q "^# L = " $O/map.csv && grep -q "^torque_nm.rpm,0," $O/map.csv && ok "map header and grid" || bad "map header"
# the generating side: with efficiency_map_regen too, braking uses the
# --regen-map, and the held-out log that drives and regenerates is
# predicted as closely as the one that only drives (one map: 5 % off)
$E fit-motor --vehicle $V $O/fit.csv -o $O/map.csv --regen-map $O/rmap.csv > /dev/null 2> $O/rfit.err ||
  { bad "fit-motor --regen-map failed"; cat $O/rfit.err; }
sed "s|^efficiency = .*|efficiency_map = map.csv\nefficiency_map_regen = rmap.csv|" $V > $O/car_maps.ini
$E fit-motor --vehicle $O/car_maps.ini $O/fit.csv -o $O/map2.csv --validate $O/val.csv > $O/fit2.txt 2> $O/fit2.err ||
  { bad "fit-motor with both maps in the vehicle"; cat $O/fit2.err; }
one=$(pct val.csv 5)
two=$(sed -n '/^validation/,$p' $O/fit2.txt | awk '$1 == "val.csv" { x = $6; sub(/%/, "", x); print x < 0 ? -x : x }')
awk -v a="$one" -v b="$two" 'BEGIN { exit !(a != "" && b != "" && b < 1 && b < a / 4) }' &&
  ok "generating-side map: the log that regenerates within $two % (one map both ways: $one %)" ||
  bad "generating-side map: $two % (one map $one %)"

gen $O/pfit.csv 3 power 0.15 0.3 0 1.6 250
$E fit-motor --vehicle $V --iron power $O/pfit.csv -o $O/pmap.csv > $O/pfit.txt 2> $O/pfit.err ||
  { bad "fit-motor --iron power failed"; cat $O/pfit.err; }
sed -n 's/^losses *L = \([^ ]*\) T^2 + \([^ ]*\) w^\([^ ]*\) + \([^ ]*\) .*/\1 \2 \3 \4/p' $O/pfit.txt |
  awk '{ d = $3 - 1.6; if (d < 0) d = -d; e = $1 / 0.15 - 1; if (e < 0) e = -e
         printf "k_c %.4f, k_i %.4g, a %.4f, c %.1f\n", $1, $2, $3, $4; exit !(d < 0.03 && e < 0.03) }' > $O/prec.txt &&
  ok "power: $(cat $O/prec.txt)" || bad "power law not recovered: $(cat $O/prec.txt)"

# bad input: a log without torque, a missing file; nothing is written
awk -F, -v OFS=, '{ NF = 5; print }' $O/fit.csv > $O/notorque.csv
$E fit-motor --vehicle $V $O/notorque.csv -o $O/bad.csv > /dev/null 2> $O/bad.err; rc=$?
[ $rc -eq 1 ] && [ ! -e $O/bad.csv ] && grep -q "notorque.csv:1: warning: left out of the fit: it has no motor_torque_nm" $O/bad.err &&
  grep -q "error: fit-motor: none of the 1 fit trips has the columns motor_torque_nm" $O/bad.err &&
  ok "no torque column: error, exit 1, nothing written" || { bad "no torque column (exit $rc)"; cat $O/bad.err; }
# beside a log with the columns, one without is left out (a warning) and
# the fit is the one without it
$E fit-motor --vehicle $V $O/fit.csv -o $O/one.csv > $O/one.txt 2>&1
$E fit-motor --vehicle $V $O/notorque.csv $O/fit.csv -o $O/two.csv > $O/two.txt 2> $O/two.err; rc=$?
[ $rc -eq 0 ] && grep -q "left out   1 trips" $O/two.txt && grep -q "notorque.csv *0  (no usable samples)" $O/two.txt &&
  [ "$(grep '^losses' $O/one.txt)" = "$(grep '^losses' $O/two.txt)" ] &&
  ok "a log without torque among others: left out, the same fit" || { bad "log without torque among others (exit $rc)"; cat $O/two.txt $O/two.err; }
$E fit-motor --vehicle $V $O/nothere.csv -o $O/bad.csv > /dev/null 2>&1; rc=$?
[ $rc -eq 1 ] && [ ! -e $O/bad.csv ] && ok "missing log: exit 1" || bad "missing log (exit $rc)"
$E fit-motor --vehicle $V $O/fit.csv > /dev/null 2>&1; [ $? -eq 2 ] && ok "no -o: exit 2" || bad "no -o exit"
$E fit-motor --help | grep -q -- "--iron linquad|power" && ok "--help" || bad "--help"
exit $fail
