#!/bin/sh
# tum_i3_cv.sh [--withheld] [DATA_DIR]: trip-wise cross-validation of the
# calibration loop (tum_i3_lib.sh) on the shared TUM i3 logs.
#
# Default: the trips `evsim lint` does not flag are split into K folds (K=4;
# alternate trips of each season, so every fold holds summer and winter
# trips); for each fold the loop calibrates models/bmw_i3_spec.ini on the
# other folds' trips (motor map from their summer trips), and `evsim run`
# predicts the fold's own, with the logged heating and A/C fed in.
#
# --withheld: the winter trips only, heating and A/C WITHHELD everywhere
# (--map aux_w=): the motor map is fitted on the clean summer trips (with
# their accessory channel, which fit-motor must subtract); for each fold gap
# calibrates on the other folds' winter trips without the heating (so it has
# to find the accessory load itself) and --write-vehicle; `evsim run`
# predicts the fold's trips, still without the heating.
#
# Every clean trip is predicted once, by a model that never saw it.  Prints
# the battery energy error per trip and, per season, the median and worst
# |error|.  Files in build/cv (build/cv-withheld).
#   sh examples/trips/tum_i3_cv.sh [--withheld] [DATA_DIR]   (10-20 s)
cd "$(dirname "$0")/../.." || exit 2
withheld=
[ "$1" = --withheld ] && { withheld=1; shift; }
D=${1:-../shared/data/tum-bmw-i3}
[ -d "$D" ] || { echo "tum_i3_cv: no $D"; exit 77; }
E=build/evsim K=${CV_FOLDS:-4}
. examples/trips/tum_i3_lib.sh
O=${CV_OUT:-build/cv${withheld:+-withheld}}
mkdir -p $O
$E lint $TUM_READ --vehicle models/bmw_i3_spec.ini "$D"/Trip*.csv > $O/lint.txt 2> $O/lint.err
clean=$(tum_i3_clean $O/lint.txt 2> $O/excluded.txt)
cat $O/excluded.txt
seasons="A B"
if [ -n "$withheld" ]; then
  seasons=B
  TUM_MOTOR=$(echo "$clean" | grep '^A' | tr '\n' ' ')
  TUM_MOTOR_READ=$TUM_READ
  TUM_READ="$TUM_READ --map aux_w="
  echo "withheld: motor map from the clean summer trips$(echo " $TUM_MOTOR" | sed 's/ *$//'); heating and A/C withheld"
fi
: > $O/pred.txt
for k in $(seq 0 $((K - 1))); do
  train='' test=''
  for s in $seasons; do
    i=0
    for t in $(echo "$clean" | grep "^$s"); do
      if [ $((i % K)) -eq $k ]; then test="$test $t"; else train="$train $t"; fi
      i=$((i + 1))
    done
  done
  if [ -z "$test" ]; then
    echo "fold $k: no trip to predict (fewer clean trips of a season than $K folds): skipped" >&2
    continue
  fi
  echo "fold $k: predicting$test" >&2
  # shellcheck disable=SC2086
  tum_i3_calibrate $O fold$k models/bmw_i3_spec.ini $train || exit 1
  # shellcheck disable=SC2046,SC2086
  $E run --vehicle $O/fold$k.ini $TUM_READ $TUM_SIM --json $(tum_i3_files $test) > $O/fold$k.run.json \
    2> $O/fold$k.run.err || { cat $O/fold$k.run.err >&2; exit 1; }
  sed -n 's|.*"trip": ".*/Trip\([AB][0-9]*\)\.csv".*|\1|p; s|.*"energy_error_pct": \([^,]*\),*|\1|p' \
    $O/fold$k.run.json | paste - - >> $O/pred.txt
done
sort $O/pred.txt | awk '
  function sort(a, m,   i, j, t) { for (i = 2; i <= m; i++) for (j = i; j > 1 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t } }
  { s = substr($1, 1, 1); n[s]++; x = $2 < 0 ? -$2 : $2; v[s, n[s]] = x; l[s] = l[s] sprintf(" %s %+.1f", $1, $2) }
  END { for (s = "A"; s != ""; s = (s == "A" ? "B" : "")) {
      m = n[s]; if (!m) continue
      for (i = 1; i <= m; i++) a[i] = v[s, i]; sort(a, m)
      med = m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2
      printf "%s (%s, %d trips): median |energy error| %.2f %%, worst %.2f %%\n  %s\n",
        s == "A" ? "summer" : "winter", s, m, med, a[m], l[s] } }'
