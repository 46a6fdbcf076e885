#!/bin/sh
# fastsim_cycles.sh [CYCLE_DIR]: the README's table of evsim against FASTSim
# on the standard cycles (README: standard drive cycles and FASTSim).  For
# each cycle of tests/fastsim/leaf2016_cycles.csv (FASTSim's own figures for
# its 2016 Leaf), evsim runs the same cycle with that car
# (models/leaf2016_fastsim.ini, --format fastsim) twice: with FASTSim's
# regeneration (models/leaf2016_fastsim_regen.fcl) and with the paper's
# FLmRB.  Prints the net energy at the battery terminals per km of each, and
# FASTSim's from its SOC (its round-trip losses included).
#   sh examples/trips/fastsim_cycles.sh [../shared/data/drive-cycles/fastsim]
cd "$(dirname "$0")/../.." || exit 2
C=${1:-../shared/data/drive-cycles/fastsim}
[ -d "$C" ] || { echo "fastsim_cycles: no $C"; exit 77; }
E=build/evsim R=tests/fastsim/leaf2016_cycles.csv V=models/leaf2016_fastsim.ini
[ -x $E ] || { echo "fastsim_cycles: build $E first (make)"; exit 1; }
net() { # the JSON line's supplied - recovered, and its distance
  sed -n 's/.*"distance_km": *\([^,]*\),.*"battery_supplied_kwh": *\([^,]*\), *"battery_recovered_kwh": *\([^,]*\),.*/\1 \2 \3/p'
}
echo "| cycle | km | FASTSim Wh/km | evsim, the same car | difference | evsim with the paper's FLmRB | FLmRB against FASTSim's regeneration | FASTSim Wh/km from its SOC |"
echo "|---|---|---|---|---|---|---|---|"
sed '/^#/d' $R | sed 1d | while IFS=, read -r c km wp wn rw fr mp mn ep en aux soc missed miss; do
  f=$($E run --vehicle $V --format fastsim --fis models/leaf2016_fastsim_regen.fcl --json-lines "$C/$c.csv" | net) ||
    exit 1
  z=$($E run --vehicle $V --format fastsim --regen fuzzy --json-lines "$C/$c.csv" | net) || exit 1
  [ -n "$f" ] && [ -n "$z" ] || { echo "fastsim_cycles: evsim run $c failed"; exit 1; }
  echo "$c $km $ep $en $soc $f $z"
done | awk '{
  fn = $3 + $4; fk = 1000 * fn / $2
  en = $7 - $8; ek = 1000 * en / $6
  zn = $10 - $11; zk = 1000 * zn / $9
  printf "| %s | %.2f | %.1f | %.1f | %+.2f %% | %.1f | %+.1f %% | %.1f |\n",
    $1, $2, fk, ek, 100 * (en - fn) / fn, zk, 100 * (zn - en) / en, 1000 * $5 / $2 }'
