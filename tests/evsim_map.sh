#!/bin/sh
# Input layouts give the same simulation as the canonical log they encode:
#  - --format tum-i3 on a small log written the TUM way (';', latin-1 degree
#    signs, "Velocity [km/h]]]", current negative when discharging, heating
#    and A/C in kW, a battery temperature, a trailing row with blank SoC);
#  - a generic --map with a sign flip, a scale and a sum of columns.
# The per-sample outputs must be byte-identical to the canonical run's.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim V=tests/evsim/car.ini O=build/tests/evsim_map
mkdir -p $O
fail=0
# canonical: 0.1 s steps, a speed ramp up and down, measured channels
awk 'BEGIN {
  print "time_s,speed_kmh,elevation_m,current_a,voltage_v,soc_pct,ambient_c,aux_w"
  for (i = 0; i <= 600; i++) {
    t = i / 10; v = 50 * sin(3.14159265 * t / 60); v = v < 0 ? 0 : v
    printf "%.1f,%.2f,%.0f,%.2f,%.1f,%s,21.5,%.0f\n", t, v, 500 + t / 20, 40 * sin(t / 7),
      380 - 0.01 * i, i == 600 ? "" : sprintf("%.1f", 80 - i / 300), 600 + 400 + 10 * (i % 3)
  }
}' > $O/canon.csv
# the same log as the TUM logs write it
awk -F, 'NR == 1 {
  printf "Time [s];Velocity [km/h]]];Elevation [m];Battery Current [A];Battery Voltage [V];"
  printf "SoC [%%];Regenerative Braking Signal ;Ambient Temperature [\260C];"
  printf "Heating Power CAN [kW];AirCon Power [kW];Motor Torque [Nm];Battery Temperature [\260C]\n"; next }
{ printf "%s;%s;%s;%.2f;%s;%s;0;%s;%.3f;0.4;0;20\n", $1, $2, $3, -$4, $5, $6, $7, ($8 - 400) / 1000 }' \
  $O/canon.csv > $O/tum.csv
# a generic layout: current in mA with the other sign, aux as two columns
awk -F, 'NR == 1 { print "t,v (km/h),alt,I_mA,U,charge,T_amb,P1 [W],P2 [W]"; next }
{ printf "%s,%s,%s,%.0f,%s,%s,%s,%s,400\n", $1, $2, $3, -1000 * $4, $5, $6, $7, $8 - 400 }' \
  $O/canon.csv > $O/generic.csv
map='time_s=t,speed_kmh=v (km/h),elevation_m=alt,current_a=-I_mA*0.001,voltage_v=U,soc_pct=charge,ambient_c=T_amb,aux_w=P1 [W]+P2 [W]'

$E run --vehicle $V $O/canon.csv -o $O/canon.out > $O/canon.txt || fail=1
$E run --vehicle $V --format tum-i3 $O/tum.csv -o $O/tum.out > $O/tum.txt || fail=1
$E run --vehicle $V --map "$map" $O/generic.csv -o $O/generic.out > $O/generic.txt || fail=1
cmp $O/canon.out $O/tum.out && echo "ok   --format tum-i3 = canonical" || { echo "FAIL tum-i3"; fail=1; }
cmp $O/canon.out $O/generic.out && echo "ok   --map = canonical" || { echo "FAIL --map"; fail=1; }
# the summaries agree too, apart from the file name
for f in tum generic; do
  sed 1d $O/$f.txt > $O/$f.body; sed 1d $O/canon.txt > $O/canon.body
  cmp -s $O/canon.body $O/$f.body && echo "ok   $f summary = canonical" ||
    { diff $O/canon.body $O/$f.body; echo "FAIL $f summary"; fail=1; }
done
# the blank SoC field is left out of the metrics, not read as 0
grep -q "SOC MSE.*(600 samples)" $O/canon.txt && echo "ok   blank soc_pct skipped" ||
  { grep SOC $O/canon.txt; echo "FAIL blank soc_pct"; fail=1; }
exit $fail
