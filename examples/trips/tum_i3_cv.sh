#!/bin/sh
# tum_i3_cv.sh [DATA_DIR]: trip-wise cross-validation of the calibration loop
# (tum_i3_lib.sh) on the shared TUM i3 logs.  The trips `evsim lint` does not
# flag are split into K folds (K=4; alternate trips of each season, so every
# fold holds summer and winter trips); for each fold the loop calibrates
# models/bmw_i3_spec.ini on the other folds' trips, and `evsim run` predicts
# the fold's own, with the logged heating and A/C fed in.  Every clean trip is
# predicted once, by a model that never saw it.  Prints the battery energy
# error per trip and, per season, the median and worst |error|.
#   sh examples/trips/tum_i3_cv.sh [DATA_DIR]      (about N minutes)
cd "$(dirname "$0")/../.." || exit 2
D=${1:-../shared/data/tum-bmw-i3}
[ -d "$D" ] || { echo "tum_i3_cv: no $D"; exit 77; }
E=build/evsim O=${CV_OUT:-build/cv} K=${CV_FOLDS:-4}
. examples/trips/tum_i3_lib.sh
mkdir -p $O
$E lint $TUM_READ --vehicle models/bmw_i3_spec.ini "$D"/Trip*.csv > $O/lint.txt 2> $O/lint.err
clean=$(tum_i3_clean $O/lint.txt 2> $O/excluded.txt)
cat $O/excluded.txt
: > $O/pred.txt
for k in $(seq 0 $((K - 1))); do
  train= test=
  for s in A B; do
    i=0
    for t in $(echo "$clean" | grep "^$s"); do
      if [ $((i % K)) -eq $k ]; then test="$test $t"; else train="$train $t"; fi
      i=$((i + 1))
    done
  done
  echo "fold $k: predicting$test" >&2
  # shellcheck disable=SC2086
  tum_i3_calibrate $O fold$k models/bmw_i3_spec.ini $train || exit 1
  # shellcheck disable=SC2046,SC2086
  $E run --vehicle $O/fold$k.ini $TUM_READ --json $(tum_i3_files $test) > $O/fold$k.run.json 2> /dev/null ||
    exit 1
  sed -n 's|.*"trip": ".*/Trip\([AB][0-9]*\)\.csv".*|\1|p; s|.*"energy_error_pct": \([^,]*\),*|\1|p' \
    $O/fold$k.run.json | paste - - >> $O/pred.txt
done
sort $O/pred.txt | awk '
  function sort(a, m,   i, j, t) { for (i = 2; i <= m; i++) for (j = i; j > 1 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t } }
  { s = substr($1, 1, 1); n[s]++; x = $2 < 0 ? -$2 : $2; v[s, n[s]] = x; l[s] = l[s] sprintf(" %s %+.1f", $1, $2) }
  END { for (s = "A"; s != ""; s = (s == "A" ? "B" : "")) {
      m = n[s]; for (i = 1; i <= m; i++) a[i] = v[s, i]; sort(a, m)
      med = m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2
      printf "%s (%s, %d trips): median |energy error| %.2f %%, worst %.2f %%\n  %s\n",
        s == "A" ? "summer" : "winter", s, m, med, a[m], l[s] } }'
