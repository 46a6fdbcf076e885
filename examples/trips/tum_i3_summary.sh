#!/bin/sh
# Simulated vs measured battery energy (eq 20) and current RMSE for the TUM
# BMW i3 summer trips A01-A24 (../shared/data/tum-bmw-i3), each run with its
# logged accessory power, under --regen full and --regen fuzzy: one line per
# trip, then the median and the worst over the 24.  Used by `make bench-evsim`.
#   sh examples/trips/tum_i3_summary.sh [DATA_DIR]
cd "$(dirname "$0")/../.." || exit 2
D=${1:-../shared/data/tum-bmw-i3}
[ -d "$D" ] || { echo "tum_i3_summary: no $D"; exit 77; }
O=build/bench; mkdir -p $O
for r in full fuzzy; do
  build/evsim run --vehicle models/bmw_i3.ini --format tum-i3 --regen $r --json \
    "$D"/TripA*.csv > $O/tum_$r.json 2> $O/tum_$r.err || { cat $O/tum_$r.err; exit 1; }
done
build/evsim lint --format tum-i3 --vehicle models/bmw_i3.ini "$D"/TripA*.csv > $O/tum_lint.txt 2> /dev/null
for r in full fuzzy; do
  sed -n 's/^ *"\(trip\|measured_total_kwh\|battery_total_kwh\|current_rmse_a\|measured_recovered_kwh\|battery_recovered_kwh\)": "*\([^",]*\)"*,*$/\1 \2/p' \
    $O/tum_$r.json
done | awk -v flagged="$(sed -n 's/.*\/\(Trip[^:]*\.csv\): flagged:.*/\1/p' $O/tum_lint.txt | tr '\n' ' ')" '
  $1 == "trip" { n++; k = (n - 1) % 24; r = n <= 24 ? "full" : "fuzzy"; name[k] = $2; sub(/.*\//, "", name[k]) }
  $1 == "measured_total_kwh" { em[k] = $2 }
  $1 == "battery_total_kwh" { es[r, k] = $2 }
  $1 == "current_rmse_a" { ir[r, k] = $2 }
  $1 == "measured_recovered_kwh" { rm[k] = $2 }
  $1 == "battery_recovered_kwh" { rs[r, k] = $2 }
  function sort(a, m,   i, j, t) { for (i = 1; i < m; i++) for (j = i; j > 0 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t } }
  function med(a, m) { sort(a, m); return m % 2 ? a[(m-1)/2] : (a[m/2-1] + a[m/2]) / 2 }
  END {
    printf "%-12s %9s | %9s %7s %8s %9s | %9s %7s %8s %9s\n", "trip", "E meas", "E full", "err %", "I RMSE", "Erec", "E fuzzy", "err %", "I RMSE", "Erec"
    printf "%-12s %9s | %9s %7s %8s %9s | %9s %7s %8s %9s\n", "", "[kWh]", "[kWh]", "", "[A]", "[kWh]", "[kWh]", "", "[A]", "[kWh]"
    for (k = 0; k < 24; k++) {
      ef = 100 * (es["full", k] - em[k]) / em[k]; ez = 100 * (es["fuzzy", k] - em[k]) / em[k]
      printf "%-12s %9.3f | %9.3f %+7.1f %8.2f %9.3f | %9.3f %+7.1f %8.2f %9.3f   (measured Erec %.3f)\n", name[k], em[k], es["full", k], ef, ir["full", k], rs["full", k], es["fuzzy", k], ez, ir["fuzzy", k], rs["fuzzy", k], rm[k]
      af[k] = ef < 0 ? -ef : ef; az[k] = ez < 0 ? -ez : ez; jf[k] = ir["full", k]; jz[k] = ir["fuzzy", k]
    }
    m = 0
    for (k = 0; k < 24; k++)
      if (index(" " flagged, " " name[k] " ") == 0) {
        bf[m] = af[k]; bz[m] = az[k]; cf[m] = jf[k]; cz[m] = jz[k]; m++
      }
    printf "all 24 trips:\n"
    printf "  median |energy error| full %.1f %%, fuzzy %.1f %%; ", med(af, 24), med(az, 24)
    printf "worst full %.1f %%, fuzzy %.1f %%\n", af[23], az[23]
    printf "  median current RMSE full %.2f A, fuzzy %.2f A; ", med(jf, 24), med(jz, 24)
    printf "worst full %.2f A, fuzzy %.2f A\n", jf[23], jz[23]
    printf "%d trips evsim lint does not flag (flagged: %s):\n", m, flagged
    printf "  median |energy error| full %.1f %%, fuzzy %.1f %%; ", med(bf, m), med(bz, m)
    printf "worst full %.1f %%, fuzzy %.1f %%\n", bf[m-1], bz[m-1]
    printf "  median current RMSE full %.2f A, fuzzy %.2f A; ", med(cf, m), med(cz, m)
    printf "worst full %.2f A, fuzzy %.2f A\n", cf[m-1], cz[m-1]
  }'
