#!/bin/sh
# The signals a FIS reads by name (evsim/fis.c, the README's --fis contract)
# and the kernel's sample-by-sample path for the ones that depend on the
# simulated state (ev_trip_run):
#  - a FIS with every signal as an input that changes nothing gives, to the
#    bit, what the same FIS on the acceleration alone gives, though it runs
#    on the in-order path (it reads soc and battery_power);
#  - speed, power (at the wheels), soc and battery_power each reach the FIS
#    as the per-sample CSV says they are: beta follows the documented
#    response of a one-input FIS row by row (soc exactly, with the blend of
#    its two rules worked out in closed form);
#  - several FIS on a trip a log's start SOC sets apart (--soc0).
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
E=build/evsim V=models/leaf2011.ini T=examples/trips/demo.csv D=tests/evsim
O=build/tests/evsim_fis_signals
need_built $E
mkdir -p $O
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }

# 1. the state path gives the batch path's numbers
$E run --vehicle $V --fis $D/beta_a_only.fcl $T -o $O/a.csv > $O/a.txt &&
  $E run --vehicle $V --fis $D/beta_all_flat.fcl $T -o $O/flat.csv > $O/flat.txt ||
  bad "run with beta_a_only / beta_all_flat"
n=$(awk -F, 'NR > 1 && $7 != "" && $7 > 0.2 && $7 < 0.8 { n++ } END { print n + 0 }' $O/a.csv)
if cmp -s $O/a.csv $O/flat.csv && [ "$n" -gt 10 ]; then
  ok "every signal as an input (in-order path) = a alone (batch path), $n blended samples"
else
  bad "the in-order path differs from the batch path"
fi
if [ -d ../shared/data/tum-bmw-i3 ]; then
  A10=../shared/data/tum-bmw-i3/TripA10.csv
  $E run --vehicle models/bmw_i3.ini --format tum-i3 --fis $D/beta_a_only.fcl $A10 -o $O/ta.csv > /dev/null &&
    $E run --vehicle models/bmw_i3.ini --format tum-i3 --fis $D/beta_all_flat.fcl $A10 -o $O/tf.csv > /dev/null &&
    cmp -s $O/ta.csv $O/tf.csv && ok "the same on TripA10 (10 Hz, $(wc -l < $O/ta.csv) rows)" ||
    bad "in-order path differs on TripA10"
fi

# 2. each signal as the CSV has it.  beta of a braking row ($7) from the
# row's speed ($3), wheel power (tau_g $8 x omega / eta_t; the LEAF: G
# 7.937, r 0.309 m, eta_t 0.83), SOC ($15) or the row before's V x I.
check() { # name fis awk-program-on-rows
  $E run --vehicle $V --fis $D/$2 $T -o $O/$1.csv $4 > /dev/null || { bad "$1: run failed"; return; }
  r=$(awk -F, "NR > 1 && \$7 != \"\" { $3 } { pv = \$13 * \$14 / 1000 }
        END { printf \"%d %d %d\", nlo + 0, nhi + 0, nbad + 0 }" $O/$1.csv)
  set -- $1 $r
  if [ "$4" -eq 0 ] && [ "$2" -gt 5 ] && [ "$3" -gt 5 ]; then ok "$1: beta follows it ($2 low, $3 high rows)"
  else bad "$1: $4 rows disagree ($2 low, $3 high)"; fi
}
check speed beta_speed.fcl '
  if ($3 < 20) { nlo++; if ($7 > 0.10001) nbad++ } else if ($3 > 50) { nhi++; if ($7 < 0.89999) nbad++ }'
check power beta_power.fcl '
  p = $8 * ($3 / 3.6 * 7.937 / 0.309) / 0.83 / 1000
  if (p < -30.01) { nlo++; if ($7 > 0.10001) nbad++ } else if (p > -9.99) { nhi++; if ($7 < 0.89999) nbad++ }'
check battery_power beta_battery_power.fcl '
  if (pv < -5.01) { nlo++; if ($7 > 0.10001) nbad++ } else if (pv > 0.1) { nhi++; if ($7 < 0.89999) nbad++ }'
# soc: the two rules blend between 40 and 80 %: degrees l = (80 - s) / 40 on
# the high term (0.9) and h = (s - 40) / 40 on the low one (0.1); a clipped
# triangle of base 0.2 has area 0.1 d (2 - d) about its centre
check soc beta_soc.fcl '
  s = $15; l = (80 - s) / 40; h = (s - 40) / 40
  if (l > 1) l = 1; if (l < 0) l = 0; if (h > 1) h = 1; if (h < 0) h = 0
  al = l * (2 - l); ah = h * (2 - h); want = (0.9 * al + 0.1 * ah) / (al + ah)
  if (l > h) nlo++; else nhi++
  d = $7 - want; if (d < -2e-5 || d > 2e-5) nbad++' '--soc0 60.3'
for s0 in 30 95; do
  $E run --vehicle $V --fis $D/beta_soc.fcl --soc0 $s0 $T --json > $O/soc$s0.json || bad "--soc0 $s0"
done
b30=$(sed -n 's/^  "beta_mean": \(.*\),$/\1/p' $O/soc30.json)
b95=$(sed -n 's/^  "beta_mean": \(.*\),$/\1/p' $O/soc95.json)
awk -v a="$b30" -v b="$b95" 'BEGIN { exit !(a > 0.899 && b < 0.2) }' &&
  ok "soc: mean beta $b30 from 30 %, $b95 from 95 %" || bad "soc: mean beta $b30 / $b95"
exit $fail
