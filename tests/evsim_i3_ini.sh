#!/bin/sh
# evsim_i3_model: the shipped models/bmw_i3.ini still meets its measured
# figures on shared trips (skips without ../shared).
#  1. Its header lists as left out exactly the trips `evsim lint` flags
#     today, each with lint's reason, and as calibration trips the others.
#  2. On four summer and four winter trips it was calibrated on, with the
#     logged heating and A/C fed in, the battery energy error of each trip is
#     within the worst and the median of the eight within the median that
#     the calibration loop reached on trips it had NOT seen (trip-wise
#     cross-validation, `sh examples/trips/tum_i3_cv.sh`, README: evsim on
#     real data): a model that fits its own trips worse than the
#     cross-validation predicted unseen ones has lost its calibration.
#  3. tum_i3_cv.sh on five trips (fewer than its four folds hold per
#     season) predicts each once and says which fold it skipped.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
D=../shared/data/tum-bmw-i3
need_shared $D/TripA01.csv $D/TripB28.csv
E=build/evsim
need_built $E
V=models/bmw_i3.ini
O=build/tests/evsim_i3_ini
mkdir -p $O
fail=0
# the cross-validated figures (tum_i3_cv.sh), per season: median, worst |%|
SUMMER_MEDIAN=6.1 SUMMER_WORST=13.0   # measured 6.04, 12.98 (A15)
WINTER_MEDIAN=4.3 WINTER_WORST=21.2   # measured 4.25, 21.13 (B13)

# 1. the header against lint
$E lint --format tum-i3 --vehicle models/bmw_i3_spec.ini $D/Trip*.csv > $O/lint.txt 2> $O/lint.err
[ -s $O/lint.txt ] || { cat $O/lint.err; echo "FAIL: lint printed nothing"; exit 1; }
sed -n 's|.*/Trip\([AB][0-9]*\)\.csv: flagged: \(.*\)|\1 (\2)|p' $O/lint.txt > $O/flagged.txt
sed -n '/^; left out, with lint/,/^; Measured/{s/^;   \([AB][0-9]* (.*)\)$/\1/p}' $V > $O/header_out.txt
sed -n 's|.*/Trip\([AB][0-9]*\)\.csv: clean.*|\1|p' $O/lint.txt | tr '\n' ' ' | sed 's/ $//' > $O/clean.txt
sed -n '/^; CLEAN TRIPS/{n;s/^;   //p}' $V > $O/header_clean.txt
if cmp -s $O/flagged.txt $O/header_out.txt && [ -s $O/flagged.txt ]; then
  echo "ok   $V leaves out the $(wc -l < $O/flagged.txt) trips lint flags, with the reason"
else
  diff -u $O/header_out.txt $O/flagged.txt; echo "FAIL: the header's left-out trips are not lint's"; fail=1
fi
if [ "$(cat $O/clean.txt)" = "$(cat $O/header_clean.txt)" ]; then
  echo "ok   $V was calibrated on the $(wc -w < $O/clean.txt) trips lint does not flag"
else
  echo "header: $(cat $O/header_clean.txt)"; echo "lint:   $(cat $O/clean.txt)"
  echo "FAIL: the header's calibration trips are not the clean ones"; fail=1
fi

# 2. the energy error on eight of them
trips="A02 A11 A19 A22 B05 B16 B23 B27"
for t in $trips; do
  grep -qw "$t" $O/clean.txt || { echo "FAIL: Trip$t is not clean any more"; fail=1; }
done
# shellcheck disable=SC2046
$E run --vehicle $V --format tum-i3 --json $(for t in $trips; do echo $D/Trip$t.csv; done) \
  > $O/run.json 2> $O/run.err || { cat $O/run.err; echo "FAIL: evsim run"; exit 1; }
sed -n 's|.*"trip": ".*/Trip\([AB][0-9]*\)\.csv".*|\1|p; s|.*"energy_error_pct": \([^,]*\),*|\1|p' \
  $O/run.json | paste - - > $O/err.txt
[ "$(wc -l < $O/err.txt)" -eq 8 ] || { cat $O/err.txt; echo "FAIL: not 8 trips' energy errors"; exit 1; }
awk -v sm=$SUMMER_MEDIAN -v sw=$SUMMER_WORST -v wm=$WINTER_MEDIAN -v ww=$WINTER_WORST '
  function sort(a, m,   i, j, t) { for (i = 2; i <= m; i++) for (j = i; j > 1 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t } }
  { s = substr($1, 1, 1); x = $2 < 0 ? -$2 : $2; v[s, ++n[s]] = x
    w = s == "A" ? sw : ww
    printf "%s Trip%s energy error %+.2f %% (|e| <= %.1f: %s)\n", x <= w ? "ok  " : "FAIL", $1, $2, w, x <= w ? "yes" : "NO"
    if (x > w) bad = 1 }
  END { for (s = "A"; s != ""; s = (s == "A" ? "B" : "")) {
      m = n[s]; for (i = 1; i <= m; i++) a[i] = v[s, i]; sort(a, m)
      med = m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2; lim = s == "A" ? sm : wm
      printf "%s %s: median |energy error| %.2f %% of %d trips (<= %.1f: %s)\n", med <= lim ? "ok  " : "FAIL",
        s == "A" ? "summer" : "winter", med, m, lim, med <= lim ? "yes" : "NO"
      if (med > lim) bad = 1 }
    exit bad }' $O/err.txt || fail=1

# 3. the cross-validation on a directory of fewer trips than folds (other
# i3 logs than the shared ones): every trip predicted once, the empty fold
# skipped with a message, no silent failure
rm -rf $O/small; mkdir -p $O/small
for t in A01 A02 A04 B03 B05; do ln -s "$(cd $D && pwd)/Trip$t.csv" $O/small/; done
if CV_OUT=$O/small-cv sh examples/trips/tum_i3_cv.sh $O/small > $O/small.out 2> $O/small.err; then
  got=$(sed -n 's/^   //p' $O/small.out | tr ' ' '\n' | grep -c '^[AB][0-9]')
  if [ "$got" -eq 5 ] && grep -q 'fold 3: no trip to predict' $O/small.err; then
    echo "ok   tum_i3_cv.sh on 5 trips: each predicted once, the empty fold skipped"
  else
    cat $O/small.out $O/small.err; echo "FAIL: tum_i3_cv.sh on 5 trips predicted $got"; fail=1
  fi
else
  cat $O/small.out $O/small.err; echo "FAIL: tum_i3_cv.sh on 5 trips failed"; fail=1
fi
exit $fail
