#!/bin/sh
# evsim_fastsim: evsim against FASTSim on the standard cycles, one car.
# tests/fastsim/leaf2016_cycles.csv holds FASTSim's own figures for its
# "2016 Leaf 24 kWh" (made with FASTSim's Python SimDrive at NREL/fastsim
# bd9111bb; how: README, standard drive cycles and FASTSim).  evsim runs the
# same cycles (../shared/data/drive-cycles/fastsim, --format fastsim) with
# that car (models/leaf2016_fastsim.ini) and FASTSim's regeneration ceiling
# (models/leaf2016_fastsim_regen.fcl).  Per cycle, the relative difference
# of each energy must stay within its bound: the wheels' energy, which both
# compute from the same forces, to 1e-4 where FASTSim met the trace; the
# regeneration at the wheels (evsim's linear cut-off ramp against FASTSim's
# logistic curve) and the battery's terminals (evsim's bilinear map against
# FASTSim's stepped lookup of the same curve) to bounds a little above what
# was measured.  Where FASTSim missed the trace (its 80 kW motor falls
# behind on US06 and NREL13; evsim follows it) the bounds are wider.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
C=../shared/data/drive-cycles/fastsim
need_shared $C/udds.csv $C/hwfet.csv $C/us06.csv $C/wltc_3b.csv $C/NREL13.csv \
  $C/TSDC_tripno_42648_cycle.csv
E=build/evsim
need_built $E
R=tests/fastsim/leaf2016_cycles.csv
d=build/tests/evsim_fastsim
rm -rf $d; mkdir -p $d
: > $d/evsim.csv
for c in $(sed '/^#/d' $R | sed '1d; s/,.*//'); do
  $E run --vehicle models/leaf2016_fastsim.ini --format fastsim \
    --fis models/leaf2016_fastsim_regen.fcl --json-lines $C/$c.csv > $d/$c.json 2> $d/$c.err ||
    { cat $d/$c.err; echo "FAIL: evsim run $c"; exit 1; }
  # distance, traction, regenerative braking, mechanical brake, supplied, recovered
  for k in distance_km traction_kwh regenerative_braking_kwh mechanical_brake_kwh \
           battery_supplied_kwh battery_recovered_kwh; do
    sed -n "s/.*\"$k\": *\([^,}]*\).*/\1/p" $d/$c.json
  done | paste -sd, | sed "s/^/$c,/" >> $d/evsim.csv
done
[ "$(wc -l < $d/evsim.csv)" -eq 6 ] || { cat $d/evsim.csv; echo "FAIL: not 6 cycles"; exit 1; }
sed '/^#/d' $R | sed 1d | sort > $d/ref.csv
sort $d/evsim.csv | join -t, $d/ref.csv - | awk -F, '
  function rel(x, y) { return (x - y) / (y < 0 ? -y : y) }
  function check(what, x, y, bound,   r) {
    r = rel(x, y); if (r < 0) r = -r
    printf "%s %-24s %-22s evsim %.6f FASTSim %.6f  %+.2g %% (bound %.2g %%)\n",
      r <= bound ? "ok  " : "FAIL", $1, what, x, y, 100 * rel(x, y), 100 * bound
    if (r > bound) bad = 1
  }
  {
    met = $13 == 0 && $14 == 0
    # FASTSim: 2 km 3 wheel_pos 4 wheel_neg 5 regen_wheel 6 fric 9 ess_pos 10 ess_neg
    # evsim: 15 km 16 traction 17 regen 18 mech 19 supplied 20 recovered
    check("distance", $15, $2, met ? 1e-6 : 5e-3)
    check("wheels, driving", $16, $3, met ? 1e-4 : 1e-2)
    check("wheels, braking", $17 + $18, -$4, met ? 1e-4 : 1e-2)
    check("regenerated at wheels", $17, $5, met ? 4e-3 : 8e-3)
    check("battery supplied", $19, $9, met ? 4e-3 : 8e-3)
    check("battery recovered", $20, -$10, met ? 1e-2 : 2e-2)
    check("battery net", $19 - $20, $9 + $10, met ? 1e-2 : 2e-2)
    n++
  }
  END { if (n != 6) { print "FAIL: " n " cycles joined"; bad = 1 } exit bad }'
