#!/bin/sh
# Real data (../shared/data/tum-bmw-i3, BMW i3 logs; skipped without it):
#  1. fit-battery on the summer trips A01-A12, validated on A13-A24: the
#     held-out voltage RMSE must stay below 2.5 V.  Why 2.5 V: on A13-A24 the
#     fitted E_oc alone (R = 0) gives 3.9 V, a constant voltage 6.2 V, the
#     resistances with the wrong sign 6.5 V; the per-bin fit gives 1.56 V.
#     And models/bmw_i3_spec.ini (where the calibration loop starts) must
#     hold exactly this fit, and models/bmw_i3.ini its keys that the loop's
#     gap did not change (those are commented 'gap:').
#  2. `evsim run --format tum-i3` on every shared trip (43) in one process,
#     under full and fuzzy regeneration, without an error.
cd "$(dirname "$0")/.." || exit 2
D=../shared/data/tum-bmw-i3
. tests/lib.sh
need_shared $D
E=build/evsim O=build/tests/evsim_tum
mkdir -p $O
fail=0
fit="$D/TripA01.csv $D/TripA02.csv $D/TripA03.csv $D/TripA04.csv $D/TripA05.csv $D/TripA06.csv
     $D/TripA07.csv $D/TripA08.csv $D/TripA09.csv $D/TripA10.csv $D/TripA11.csv $D/TripA12.csv"
val=
for i in 13 14 15 16 17 18 19 20 21 22 23 24; do val="$val $D/TripA$i.csv"; done
start=$(date +%s.%N)
$E fit-battery --format tum-i3 $fit -o $O/battery.ini --validate $val > $O/fit.txt ||
  { cat $O/fit.txt; echo "FAIL: fit-battery"; exit 1; }
cat $O/fit.txt
rmse=$(sed -n 's/^voltage RMSE  \([0-9.]*\) V on 12 validation trips.*/\1/p' $O/fit.txt)
awk -v r="$rmse" 'BEGIN { exit !(r != "" && r > 0 && r < 2.5) }' &&
  echo "ok   held-out voltage RMSE $rmse V < 2.5 V" || { echo "FAIL held-out RMSE '$rmse'"; fail=1; }
# the committed spec carries this fit (same keys, same printed values)
keys='^\(k[0-4]\|capacity_ah\|soc_points\|r_discharge_ohm\|r_charge_ohm\) *='
grep "$keys" $O/battery.ini | sed 's/ *;.*//; s/  */ /g' > $O/fit.keys
sed -n '/^\[battery\]/,/^\[/p' models/bmw_i3_spec.ini | grep "$keys" | sed 's/ *;.*//; s/  */ /g' > $O/model.keys
# and the calibrated file the spec's battery keys, but for those gap changed
sed -n '/^\[battery\]/,/^\[/p' models/bmw_i3.ini | grep "$keys" | grep -v '; gap:' |
  sed 's/ *;.*//; s/  */ /g' > $O/calibrated.keys
ngap=$(sed -n '/^\[battery\]/,/^\[/p' models/bmw_i3.ini | grep "$keys" | grep -c '; gap:')
if [ $(($(wc -l < $O/calibrated.keys) + ngap)) -eq 9 ] && grep -qxFf $O/calibrated.keys $O/model.keys &&
   [ "$(grep -cxFf $O/model.keys $O/calibrated.keys)" -eq "$(wc -l < $O/calibrated.keys)" ]; then
  echo "ok   models/bmw_i3.ini [battery]: the spec's keys, $ngap changed by gap (commented)"
else
  diff -u $O/model.keys $O/calibrated.keys; echo "FAIL: models/bmw_i3.ini [battery] is not the spec's but for gap's keys"; fail=1
fi
# numerically, to 1e-6 relative (another LAPACK/BLAS may round the last digits differently)
if paste -d' ' $O/model.keys $O/fit.keys | awk '
     { n = NF / 2; if (NF % 2 || $1 != $(n + 1)) bad = 1
       for (i = 3; i <= n; i++) { a = $i; b = $(n + i); d = a - b; d = d < 0 ? -d : d
         m = a < 0 ? -a : a; if (d > 1e-6 * m + 1e-5) { print "  " $1 ": " a " vs " b; bad = 1 } } }
     END { exit bad || NR != 9 }'; then
  echo "ok   models/bmw_i3_spec.ini [battery] is this fit"
else
  diff -u $O/model.keys $O/fit.keys; echo "FAIL: models/bmw_i3_spec.ini [battery] differs from the fit"; fail=1
fi

# the two strategies in parallel (CI has 2 cores)
t0=$(date +%s.%N)
for r in full fuzzy; do
  ( $E run --vehicle models/bmw_i3.ini --format tum-i3 --regen $r --json $D/Trip*.csv \
      > $O/all_$r.json 2> $O/all_$r.err; echo $? > $O/all_$r.rc
    awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }' > $O/all_$r.secs ) &
done
wait
for r in full fuzzy; do
  rc=$(cat $O/all_$r.rc)
  n=$(grep -c '"trip":' $O/all_$r.json)
  if [ "$rc" -eq 0 ] && [ "$n" -eq "$(ls $D/Trip*.csv | wc -l)" ] && ! grep -q error: $O/all_$r.err; then
    echo "ok   run --regen $r on $n trips in $(cat $O/all_$r.secs) s"
  else
    cat $O/all_$r.err; echo "FAIL run --regen $r: exit $rc, $n summaries"; fail=1
  fi
done
echo "total $(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
exit $fail
