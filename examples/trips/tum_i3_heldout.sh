#!/bin/sh
# The held-out table of models/bmw_i3.fcl (README: evsim tune): on the BMW i3
# summer trips that its tuning neither trained on nor stopped on (A13-A24 by
# default; bmw_i3.fcl's header names the trips it used), the paper's Table 3
# braking current MSE (samples whose measured current is negative, I < 0) and
# the battery energy error (eq 20) of three runs: --regen full,
# --fis models/flmrb.fcl and --fis MODEL (default models/bmw_i3.fcl).  One
# line per trip, then the median and mean over the trips, how many trips
# MODEL wins against each of the other two, and the median shortfall of the
# energy recovered to the battery (eq 19, simulated vs measured).
#   sh examples/trips/tum_i3_heldout.sh [--vehicle V.ini] [--fis MODEL.fcl] [TRIP.csv...]
cd "$(dirname "$0")/../.." || exit 2
D=../shared/data/tum-bmw-i3 V=models/bmw_i3.ini M=models/bmw_i3.fcl
while [ $# -gt 0 ]; do
  case $1 in
    --vehicle) V=$2; shift 2 ;;
    --fis) M=$2; shift 2 ;;
    -h|--help) sed -n '2,10s/^# \{0,1\}//p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
if [ $# -eq 0 ]; then
  [ -d "$D" ] || { echo "tum_i3_heldout: no $D"; exit 77; }
  set -- "$D"/TripA1[3-9].csv "$D"/TripA2[0-4].csv
fi
O=build/bench/heldout; mkdir -p $O
run() { # name args...
  n=$1; shift
  build/evsim run --vehicle "$V" --format tum-i3 --json "$@" > $O/$n.json 2> $O/$n.err ||
    { cat $O/$n.err; exit 1; }
  sed -n 's/^ *"\(trip\|current_mse_neg_a2\|energy_error_pct\|measured_recovered_kwh\|simulated_recovered_kwh\)": "*\([^",]*\)"*,*$/\1 \2/p' \
    $O/$n.json | sed "s/^/$n /"
}
{ run full --regen full "$@"; run flmrb --fis models/flmrb.fcl "$@"; run model --fis "$M" "$@"; } |
awk -v model="$M" -v vehicle="$V" '
  $2 == "trip" { k[$1]++; t = $3; sub(/.*\//, "", t); sub(/\.csv$/, "", t); name[k[$1]] = t }
  $2 == "current_mse_neg_a2" { mse[$1, k[$1]] = $3 }
  $2 == "energy_error_pct" { err[$1, k[$1]] = $3 }
  $2 == "measured_recovered_kwh" { mrec[$1, k[$1]] = $3 }
  $2 == "simulated_recovered_kwh" { srec[$1, k[$1]] = $3 }
  function sort(a, m,   i, j, t) { for (i = 2; i <= m; i++) for (j = i; j > 1 && a[j-1] > a[j]; j--) { t = a[j]; a[j] = a[j-1]; a[j-1] = t } }
  function med(a, m) { sort(a, m); return m % 2 ? a[(m+1)/2] : (a[m/2] + a[m/2+1]) / 2 }
  function abs(x) { return x < 0 ? -x : x }
  END {
    n = k["model"]
    printf "vehicle %s; MODEL = %s\n", vehicle, model
    printf "%-8s | %-26s | %-26s\n", "", "   Table 3 MSE, I < 0 [A^2]", "   battery energy error [%]"
    printf "%-8s | %8s %8s %8s | %8s %8s %8s\n", "trip", "full", "flmrb", "MODEL", "full", "flmrb", "MODEL"
    for (i = 1; i <= n; i++) {
      printf "%-8s | %8.1f %8.1f %8.1f | %+8.1f %+8.1f %+8.1f\n", name[i], mse["full", i], mse["flmrb", i],
        mse["model", i], err["full", i], err["flmrb", i], err["model", i]
      split("full flmrb model", rs, " ")
      for (j = 1; j <= 3; j++) {
        r = rs[j]; m[r, i] = mse[r, i]; e[r, i] = abs(err[r, i]); sm[r] += mse[r, i]; se[r] += e[r, i]
        q[r, i] = 100 * (mrec[r, i] - srec[r, i]) / mrec[r, i]
      }
      if (mse["model", i] < mse["full", i]) wf++
      if (mse["model", i] < mse["flmrb", i]) wz++
      if (abs(err["model", i]) <= abs(err["full", i])) ef++
    }
    for (j = 1; j <= 3; j++) {
      r = rs[j]
      for (i = 1; i <= n; i++) { x[i] = m[r, i]; y[i] = e[r, i]; w[i] = q[r, i] }
      mm[r] = med(x, n); me[r] = med(y, n); mq[r] = med(w, n)
    }
    printf "%-8s | %8.1f %8.1f %8.1f | %8.1f %8.1f %8.1f   (energy: of |error|)\n", "median", mm["full"], mm["flmrb"], mm["model"], me["full"], me["flmrb"], me["model"]
    printf "%-8s | %8.1f %8.1f %8.1f | %8.1f %8.1f %8.1f\n", "mean", sm["full"] / n, sm["flmrb"] / n, sm["model"] / n, se["full"] / n, se["flmrb"] / n, se["model"] / n
    printf "energy recovered to the battery (eq 19), median shortfall against the log: full %.1f %%, flmrb %.1f %%, MODEL %.1f %%\n", mq["full"], mq["flmrb"], mq["model"]
    printf "MODEL has the lower MSE on %d of %d trips against flmrb, %d of %d against full; an |energy error| no larger than full on %d of %d\n", wz, n, wf, n, ef, n
  }'
