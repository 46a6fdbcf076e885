#!/bin/sh
# evsim_lint: each check of `evsim lint` on a small synthetic log that
# triggers it and on one that does not; --strict turns findings into
# errors (exit 1); --help, bad usage and unreadable logs.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim O=build/tests/evsim_lint
mkdir -p $O
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL: $*"; fail=1; }

# mk OUT KIND VARIANT: 600 s at 10 Hz, a speed wave with stops, a noisy
# current that follows the power (LCG noise, rounded to 0.01 A), 370 V, SOC
# counted with 60 Ah; VARIANT 1 plants the fault of KIND, 0 leaves it out.
mk() {
  awk -v kind="$2" -v fault="$3" 'BEGIN {
    hdr = "time_s,speed_kmh,elevation_m,current_a,voltage_v,soc_pct,aux_w"
    if (kind == "dist") hdr = hdr ",distance_m"
    print hdr
    s = 4711; soc = 80; d = 0; h = 500
    for (i = 0; i <= 6000; i++) {
      t = i / 10
      # stops from 100 to 160 s and from 400 to 460 s
      v = (t >= 100 && t < 160) || (t >= 400 && t < 460) ? 0 : 40 + 20 * sin(t / 15)
      s = (1103515245 * s + 12345) % 2147483648
      aux = 800
      p = (v > 0 ? 8000 + 6000 * sin(t / 7) : 0) + aux
      if (kind == "aux" && fault && t >= 110 && t < 150) aux = 4000
      # 1 s pulses of 5 kW in aux_w; with fault 0 the battery sees them too
      pulse = kind == "pulse" && (i % 600) >= 300 && (i % 600) < 310
      if (pulse) { aux += 5000; if (!fault) p += 5000 }
      c = p / 370 + (s / 2147483648 - 0.5) * 2
      if (kind == "fill" && t >= 150) {       # a fill that is most of the log
        if (fault) c = 20 + 10 * (t - 150) / 450
      }
      if (kind == "fill" && !fault && t >= 300 && t < 320) c = 5 + (t - 300) / 10  # 20 s: real
      if (kind == "elev" && t >= 120 && t < 160) h = fault ? 520 : 500.5
      if (kind == "soc" && fault && t >= 300) off = 2; else off = 0
      # on a charger through the second stop: 60 A into the pack
      if (kind == "charge" && fault && v == 0 && t >= 400) c = -60 + (s / 2147483648 - 0.5) * 2
      printf "%.1f,%.3f,%.2f,%.2f,370,%.2f,%.1f", t, v, h, c, soc - off, aux
      if (kind == "dist") printf ",%.2f", fault ? 0.9 * d : d
      printf "\n"
      d += v / 3.6 * 0.1
      soc -= c * 0.1 / 3600 / 60 * 100
    } }' > "$1"
}

for k in aux elev fill soc dist pulse charge; do
  mk $O/$k-0.csv $k 0
  mk $O/$k-1.csv $k 1
done
check() { # KIND CHECK-NAME [options]
  k=$1 c=$2; shift 2
  $E lint "$@" $O/$k-1.csv > $O/$k-1.out 2> $O/$k-1.err
  if grep -q "^$O/$k-1.csv: flagged:.*$c" $O/$k-1.out && grep -q "warning: .*\[$c\]" $O/$k-1.err
  then ok "$c flagged: $(sed -n "s/.*warning: \(.*\) \[$c\]/\1/p" $O/$k-1.err | head -1)"
  else bad "$c not flagged on $k-1.csv"; cat $O/$k-1.out $O/$k-1.err; fi
  $E lint "$@" $O/$k-0.csv > $O/$k-0.out 2> $O/$k-0.err
  if grep -q "^$O/$k-0.csv: clean" $O/$k-0.out; then ok "$k-0.csv clean"
  else bad "$k-0.csv flagged"; cat $O/$k-0.out $O/$k-0.err; fi
}
check aux aux-over-battery
check elev elevation-jump
check fill logger-fill
check soc soc-vs-current
check dist speed-vs-distance --distance distance_m
check pulse aux-pulses --no-aux-repair
check charge charging
grep -q "standing still from 400.0 s to 459.9 s (60 s), the battery takes 60.0 A (median; [01][.][0-9]* Ah" \
  $O/charge-1.err && ! grep -q "aux-over-battery" $O/charge-1.out &&
  ok "charging: the stop and its charge named, not an accessory fault" ||
  { bad "charging finding"; cat $O/charge-1.out $O/charge-1.err; }
# the reader leaves the charger's measurements out (0.37 kWh into the pack,
# against 1.19 kWh the log's battery gives in all): run's measured energy
# is within 2 % of the same log without the charger, and it says so
for k in 0 1; do
  $E run --vehicle tests/evsim/car.ini --json $O/charge-$k.csv > $O/charge-$k.json 2> $O/charge-$k.run.err
done
m0=$(sed -n 's/.*"measured_total_kwh": \([^,]*\),.*/\1/p' $O/charge-0.json)
m1=$(sed -n 's/.*"measured_total_kwh": \([^,]*\),.*/\1/p' $O/charge-1.json)
grep -q "note: standing still from 400.0 s to 459.9 s the battery takes 60.0 A .*on a charger; its measured channels are not used" \
  $O/charge-1.run.err && awk -v a="$m0" -v b="$m1" 'BEGIN { exit !(a > 1 && b > 0.98 * a && b < 1.02 * a) }' &&
  ok "run leaves the charger out: measured $m1 kWh against $m0 without it" ||
  { bad "run on the charging log: measured $m1 kWh against $m0"; cat $O/charge-1.run.err; }
# run's JSON record names the checks that flag the log, and the fleet
# summary counts them
grep -q '"lint": \["charging"\]' $O/charge-1.json && grep -q '"lint": \[\]' $O/charge-0.json &&
  ok "run's JSON: \"lint\": [\"charging\"] on the charging log, [] on the other" ||
  bad "run's JSON lint field"
$E run --vehicle tests/evsim/car.ini --json-lines $O/charge-1.csv $O/charge-0.csv $O/elev-1.csv \
  2> /dev/null | $E summary - > $O/summary.txt
grep -q "^lint     2 of 3 trips flagged: charging 1, elevation-jump 1$" $O/summary.txt &&
  ok "summary: $(grep '^lint' $O/summary.txt)" || { bad "summary's lint line"; cat $O/summary.txt; }
# and the logged SOC after it is lowered by the 1.6 pp the charger gave
# (the log's SOC is counted from its current): it ends within 0.2 pp of the
# log without the charger
s0=$(sed -n 's/.*"soc_measured_final_pct": \([^,]*\),.*/\1/p' $O/charge-0.json)
s1=$(sed -n 's/.*"soc_measured_final_pct": \([^,]*\),.*/\1/p' $O/charge-1.json)
grep -q "the logged SOC after it is lowered by the 1.[0-9] pp it gained" $O/charge-1.run.err &&
  awk -v a="$s0" -v b="$s1" 'BEGIN { d = a - b; exit !(a > 50 && d < 0.2 && d > -0.2) }' &&
  ok "the SOC after the charger: $s1 % at the end against $s0 % without it" ||
  { bad "SOC after the charger: $s1 against $s0"; cat $O/charge-1.run.err; }
# by default the reader replaces the pulses the battery does not show: the
# finding is a note, and the trip is clean
$E lint $O/pulse-1.csv > $O/pulse-r.out 2> $O/pulse-r.err
grep -q "^$O/pulse-1.csv: clean; resolved by the reader: aux-pulses (1)$" $O/pulse-r.out &&
  grep -q "note: .*; replaced \[aux-pulses\]" $O/pulse-r.err && ok "repaired pulses: a note, the trip clean" ||
  { bad "repaired pulses"; cat $O/pulse-r.out $O/pulse-r.err; }

# the fill that is most of the log: trip.c's own check (run) misses it today,
# lint's is independent of the fill's share
grep -q "straight line from 150.0 s to 600.0 s" $O/fill-1.err || bad "fill span not named"

# the pulse log: aux_w is kept with its 10 unconfirmed pulses replaced;
# an alternative channel without them is chosen when given
grep -q "^$O/pulse-1.csv: accessory: 'aux_w'.* has 10 pulses" $O/pulse-1.out ||
  { bad "pulse count"; cat $O/pulse-1.out; }
awk -F, -v OFS=, 'NR == 1 { print $0 ",aux_clean"; next } { a = $7; if (a > 3000) a -= 5000; print $0, a }' \
  $O/pulse-1.csv > $O/pulse-alt.csv
$E lint --aux-alt aux_clean $O/pulse-alt.csv > $O/pulse-alt.out 2>&1
grep -q "accessory: 'aux_clean' (the battery confirms it); 'aux_w' has 10 pulses" $O/pulse-alt.out &&
  ok "the alternative the battery confirms is chosen" || { bad "alternative not chosen"; cat $O/pulse-alt.out; }

# the line of a finding is the first sample of the stretch (the stop: header + 1000 rows)
grep -q "^$O/aux-1.csv:1002: warning: standing still from 100.0 s" $O/aux-1.err ||
  { bad "aux finding's line"; cat $O/aux-1.err; }

# capacity against the vehicle's: the SOC of a 60 Ah count against 65 Ah is clean
# (8 % off), against a 50 Ah vehicle it is flagged
sed 's/^capacity_ah = 65/capacity_ah = 50/' tests/evsim/car.ini > $O/v50.ini
$E lint --vehicle tests/evsim/car.ini $O/soc-0.csv > $O/cap65.out 2>&1
$E lint --vehicle $O/v50.ini $O/soc-0.csv > $O/cap50.out 2>&1
grep -q "clean" $O/cap65.out && grep -q "capacity of 6[0-9.]* Ah, the vehicle's is 50.0 Ah" $O/cap50.out &&
  ok "capacity checked against the vehicle" || { bad "capacity check"; cat $O/cap65.out $O/cap50.out; }

# --strict: errors and exit 1; without it exit 0; several logs, all reported
$E lint $O/aux-1.csv $O/elev-0.csv > /dev/null 2>&1; rc=$?
[ $rc -eq 0 ] && ok "flagged without --strict exits 0" || bad "exit $rc without --strict"
$E lint --strict $O/aux-1.csv $O/elev-0.csv > $O/strict.out 2> $O/strict.err; rc=$?
if [ $rc -eq 1 ] && grep -q "error: .*\[aux-over-battery\]" $O/strict.err && grep -q "elev-0.csv: clean" $O/strict.out
then ok "--strict: error and exit 1, every log reported"; else bad "--strict (exit $rc)"; cat $O/strict.out $O/strict.err; fi
$E lint --strict $O/elev-0.csv > /dev/null 2>&1 && ok "--strict on a clean log exits 0" || bad "--strict clean log"

# usage and errors
$E lint --help > $O/help.txt && grep -q -- "--strict" $O/help.txt && grep -q -- "--aux-alt" $O/help.txt &&
  grep -q "Exit status" $O/help.txt && ok "--help" || bad "--help"
$E lint > /dev/null 2>&1; [ $? -eq 2 ] && ok "no trips: exit 2" || bad "no trips exit"
$E lint --bogus x.csv > /dev/null 2>&1; [ $? -eq 2 ] && ok "unknown option: exit 2" || bad "unknown option exit"
$E lint $O/missing.csv > /dev/null 2> $O/missing.err; rc=$?
[ $rc -eq 1 ] && grep -q "missing.csv: error: cannot open" $O/missing.err && ok "unreadable log: exit 1" ||
  bad "unreadable log (exit $rc)"
# a log that cannot be read still gets its line on stdout, with the reason
awk -F, -v OFS=, 'NR > 1 && $1 >= 300 { $1 += 60 } { print }' $O/elev-0.csv > $O/gap60.csv
$E lint $O/gap60.csv $O/elev-0.csv > $O/gap60.out 2> $O/gap60.err; rc=$?
[ $rc -eq 1 ] && grep -q "^$O/gap60.csv: unreadable: gap of 60.1 s in time_s" $O/gap60.out &&
  grep -q "^$O/gap60.csv:3002:1: error: gap of 60.1 s" $O/gap60.err && grep -q "^$O/elev-0.csv: clean" $O/gap60.out &&
  ok "unreadable log: its line on stdout with the error, the others linted" ||
  { bad "unreadable line (exit $rc)"; cat $O/gap60.out $O/gap60.err; }

# --format tum-i3 on a log without two of its columns (the i3 logs' column
# sets vary): the motor torque is only compared with, so its absence is a
# note; the A/C is part of the accessory load the simulation reads, so a
# log without it is flagged (missing-column), unless --map says otherwise
awk -F, 'NR == 1 { print "Time [s];Velocity [km/h];Elevation [m];Battery Current [A];Battery Voltage [V];" \
    "SoC [%];Ambient Temperature [\260C];Battery Temperature [\260C];Heating Power CAN [kW]"; next }
  { printf "%s;%s;%s;%.2f;%s;%s;20;25;%.3f\n", $1, $2, $3, -$4, $5, $6, $7 / 1000 }' $O/elev-0.csv > $O/tum.csv
$E lint --format tum-i3 $O/tum.csv > $O/tum.out 2> $O/tum.err; rc=$?
[ $rc -eq 0 ] && grep -q "^$O/tum.csv: flagged: missing-column (1)" $O/tum.out &&
  grep -q "tum.csv:1: note: the log has no 'Motor Torque \[Nm\]': motor_torque_nm is absent" $O/tum.err &&
  grep -q "warning: the log has no 'AirCon Power \[kW\]', which its format reads into aux_w" $O/tum.err &&
  ! grep -q "Motor Torque.*missing-column" $O/tum.err &&
  ok "tum-i3 without the torque (a note) and the A/C (missing-column)" ||
  { bad "tum-i3 missing columns (exit $rc)"; cat $O/tum.out $O/tum.err; }
$E lint --format tum-i3 --map aux_w= $O/tum.csv > $O/tum2.out 2> $O/tum2.err
grep -q "^$O/tum.csv: clean" $O/tum2.out && ! grep -q "AirCon" $O/tum2.err &&
  ok "tum-i3 with --map aux_w=: the A/C not needed, clean" || { bad "tum-i3 --map aux_w="; cat $O/tum2.out $O/tum2.err; }
$E run --vehicle tests/evsim/car.ini --format tum-i3 --json $O/tum.csv > $O/tum.json 2> /dev/null &&
  grep -q '"battery_supplied_kwh"' $O/tum.json && ok "tum-i3 without the torque and the A/C: run simulates it" ||
  bad "run on the tum-i3 log without two columns"
# without the CAN heating but with the LIN one and the A/C, the accessory
# load is whole: that channel stands in, and the log is clean
awk -F';' -v OFS=';' 'NR == 1 { $9 = "Heating Power LIN [W]"; print $0, "AirCon Power [kW]"; next }
  { $9 = $9 * 1000; print $0, "0.2" }' $O/tum.csv > $O/tum-lin.csv
$E lint --format tum-i3 $O/tum-lin.csv > $O/tum-lin.out 2> $O/tum-lin.err
$E run --vehicle tests/evsim/car.ini --format tum-i3 $O/tum-lin.csv > /dev/null 2>> $O/tum-lin.err
grep -q "^$O/tum-lin.csv: clean" $O/tum-lin.out &&
  grep -q "no 'Heating Power CAN \[kW\]': aux_w is another heating channel with the A/C, whole" $O/tum-lin.err &&
  grep -q "accessory: 'Heating Power LIN \[W\]+AirCon Power \[kW\]\*1000'" $O/tum-lin.err &&
  ok "tum-i3 without the CAN heating: LIN + A/C stands in, clean" ||
  { bad "tum-i3 without the CAN heating"; cat $O/tum-lin.out $O/tum-lin.err; }
sed 's/;Velocity \[km\/h\]/;Speed/' $O/tum.csv > $O/tum-nov.csv
$E lint --format tum-i3 $O/tum-nov.csv > $O/tum-nov.out 2> $O/tum-nov.err; rc=$?
[ $rc -eq 1 ] && grep -q "no column 'Velocity \[km/h\]' for 'speed_kmh'" $O/tum-nov.err &&
  ok "tum-i3 without the speed: an error still" || { bad "tum-i3 without the speed (exit $rc)"; cat $O/tum-nov.err; }

$E lint --distance no_such_column $O/dist-0.csv > /dev/null 2> $O/nocol.err; rc=$?
[ $rc -eq 1 ] && grep -q "no column 'no_such_column'" $O/nocol.err && ok "missing --distance column: exit 1" ||
  { bad "missing --distance column (exit $rc)"; cat $O/nocol.err; }
exit $fail
