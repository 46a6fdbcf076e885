#!/bin/sh
# How low any beta could bring the Table 3 braking current MSE (I < 0) of the
# BMW i3 logs below --regen full, with a vehicle file (README: evsim tune).
# Each trip runs under --regen full and --regen none (evsim run -o: a row per
# log row) beside the log's own current.  On the samples whose measured
# current is negative, grouped in 10 km/h speed bins (and with --fine, in
# bins of speed x acceleration x grade x jerk), the beta in [0, 1] that best
# fits the bin, by least squares on I(beta) = I_none + beta (I_full - I_none)
# (the current is close to linear in beta), and the MSE it would give: a
# model that sets beta from those inputs does no better than this in the bin.
# With --validate, the trips after it are held out: each bin's beta from
# the trips before it (a bin of fewer than 50 training samples keeps 1) is
# scored on them, which is what a model that learned those bins would do.
#   sh examples/trips/tum_i3_beta_bound.sh [--vehicle V.ini] [--fine] [TRIP.csv...]
#       [--validate TRIP.csv...]
# Default trips: bmw_i3.fcl's training trips (A01 A02 A04 A07 A08 A09), and
# with --validate and no trips after it its held-out ones (A13-A24).
cd "$(dirname "$0")/../.." || exit 2
D=../shared/data/tum-bmw-i3 V=models/bmw_i3.ini fine=0
while [ $# -gt 0 ]; do
  case $1 in
    --vehicle) V=$2; shift 2 ;;
    --fine) fine=1; shift ;;
    -h|--help) sed -n '2,18s/^# \{0,1\}//p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
train='' held='' into=train
for t in "$@"; do
  case $t in
    --validate) into=held ;;
    *) if [ $into = train ]; then train="$train $t"; else held="$held $t"; fi ;;
  esac
done
validate=0; [ $into = held ] && validate=1
if [ -z "$train" ] || { [ $validate = 1 ] && [ -z "$held" ]; }; then
  [ -d "$D" ] || { echo "tum_i3_beta_bound: no $D"; exit 77; }
fi
[ -n "$train" ] || train="$D/TripA01.csv $D/TripA02.csv $D/TripA04.csv $D/TripA07.csv $D/TripA08.csv $D/TripA09.csv"
[ $validate = 0 ] || [ -n "$held" ] || for i in 13 14 15 16 17 18 19 20 21 22 23 24; do held="$held $D/TripA$i.csv"; done
O=build/bench/beta_bound; mkdir -p $O
for t in $train --validate $held; do
  [ "$t" = --validate ] && { tag=1; continue; }
  for r in full none; do
    build/evsim run --vehicle "$V" --format tum-i3 --regen $r "$t" -o $O/$r.csv > /dev/null 2> $O/err ||
      { cat $O/err; exit 1; }
  done
  # the log's current, sign flipped to the paper's (+ discharge); latin-1, ';'
  awk -F';' 'NR == 1 { for (k = 1; k <= NF; k++) if ($k == "Battery Current [A]") c = k; next }
             { print ($c == "" ? "nan" : -$c) }' "$t" > $O/meas
  [ "$(wc -l < $O/meas)" -eq "$(($(wc -l < $O/full.csv) - 1))" ] || { echo "$t: row counts differ"; exit 1; }
  tail -n +2 $O/none.csv > $O/none.body
  tail -n +2 $O/full.csv | paste -d, - $O/none.body $O/meas | sed "s/\$/,${tag:-0}/"
done | awk -F, -v fine=$fine -v validate=$validate '
  # full: $3 speed, $4 accel, $5 jerk, $6 grade, $13 current; none: $28; log: $31
  $31 != "nan" && $31 < 0 {
    v = int($3 / 10) * 10; if (v > 100) v = 100
    k = sprintf("%3d km/h", v)
    if (fine) {
      a = $4 / 9.81; if (a < -0.3) a = -0.3
      g = $6; if (g > 6) g = 6; if (g < -6) g = -6
      j = $5; if (j > 2) j = 2; if (j < -2) j = -2
      k = k sprintf(" a %d g %d j %d", int((a + 1) / 0.05), int((g + 9) / 3), int((j + 3)))
    }
    m = $31; f = $13; z = $28
    if ($32 == 1) {
      hn[k]++; hsf[k] += (f - m) ^ 2; hsxx[k] += (f - z) ^ 2; hsz[k] += (z - m) ^ 2
      hsmz[k] += (z - m) * (f - z); next
    }
    n[k]++; sf[k] += (f - m) ^ 2; sxy[k] += (m - z) * (f - z); sxx[k] += (f - z) ^ 2
    sz[k] += (z - m) ^ 2; smz[k] += (z - m) * (f - z)
  }
  END {
    for (k in n) {
      b = sxx[k] > 0 ? sxy[k] / sxx[k] : 1; if (b > 1) b = 1; if (b < 0) b = 0
      bk[k] = n[k] >= 50 ? b : 1
      best = sz[k] + 2 * b * smz[k] + b * b * sxx[k]
      N += n[k]; F += sf[k]; B += best
      if (!fine) line[k] = sprintf("%s %7d %10.1f %6.3f %10.1f", k, n[k], sf[k] / n[k], b, best / n[k])
      if (b < 0.9995) { nb++; nbn += n[k] }
    }
    if (!fine) {
      printf "%8s %7s %10s %6s %10s\n", "speed", "samples", "MSE full", "beta*", "MSE beta*"
      for (v = 0; v <= 100; v += 10) { k = sprintf("%3d km/h", v); if (k in line) print line[k] }
    }
    printf "all %d samples with I < 0: MSE full %.2f A^2, best beta per bin %.2f A^2 (%d bins of %d samples want beta < 1)\n", N, F / N, B / N, nb, nbn
    if (validate) {
      for (k in hn) {
        b = k in bk ? bk[k] : 1
        HN += hn[k]; HF += hsf[k]; HB += hsz[k] + 2 * b * hsmz[k] + b * b * hsxx[k]
        if (b < 0.9995) { hnb++; hnbn += hn[k] }
      }
      printf "held out, %d samples with I < 0: MSE full %.2f A^2, with the training bins'"'"' beta %.2f A^2 (%.2f %%; %d samples in bins with beta < 1)\n", HN, HF / HN, HB / HN, (HB / HF - 1) * 100, hnbn
    }
  }'
