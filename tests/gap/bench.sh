#!/bin/sh
# tests/gap/bench.sh: `make bench-gap`.  Times `evsim gap` with all twelve effects
# on ten 1-hour trips at 10 Hz (the WLTC class 3b profile twice, hills and
# an ambient ramp, an injected 800 W accessory load and 2 A / 0.3 V noise,
# a different noise seed per trip).  Not part of `make check`.
cd "$(dirname "$0")/../.." || exit 2
. tests/gap/lib.sh
d=build/bench/gap
mkdir -p $d
gap_base_trip $d/half.csv || exit 77
# two cycles back to back, resampled to 10 Hz
awk -F, -v OFS=, 'NR == 1 { print; next }
  { t[n] = $1; v[n] = $2; g[n] = $3; a[n] = $4; n++ }
  END { T = t[n - 1] + 0.2
    for (c = 0; c < 2; c++)
      for (k = 0; k < n - 1; k++) for (h = 0; h < 2; h++) {
        f = h * 0.5
        printf "%.1f,%.4f,%.4f,%.3f\n", c * T + t[k] + f * 0.2, v[k] + f * (v[k + 1] - v[k]),
          g[k] + f * (g[k + 1] - g[k]), a[k] + f * (a[k + 1] - a[k]) } }' $d/half.csv > $d/hour.csv
trips=
for s in 1 2 3 4 5 6 7 8 9 10; do
  $GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=800 --noise-a 2 --noise-v 0.3 \
    --seed $s $d/hour.csv -o $d/trip$s.csv || exit 1
  trips="$trips $d/trip$s.csv"
done
echo "ten 1-hour trips at 10 Hz: $(($(cat $d/trip*.csv | wc -l) - 10)) samples"
start=$(date +%s.%N)
$GAP_EVSIM gap --vehicle $GAP_VEH $trips --json $d/bench.json > $d/bench.txt || exit 1
end=$(date +%s.%N)
tail -n 1 $d/bench.txt
awk -v a=$start -v b=$end 'BEGIN { printf "bench-gap: evsim gap, 10 x 1 h at 10 Hz, 12 effects: %.2f s (target < 10 s)\n", b - a }'
