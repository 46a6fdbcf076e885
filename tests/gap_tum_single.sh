#!/bin/sh
# gap_tum_single: the single-trip accessory answer on the shared BMW i3
# winter logs (skips without ../shared).  Each of the 19 winter trips is
# analysed ALONE, read without its heating and A/C columns (--format
# tum-i3 --map aux_w=); gap's accessory statement must come within 15 %
# of the withheld heating + A/C energy on at least 80 % of the trips, and
# on every trip the battery energy error after the selected effects must
# be no worse in magnitude than before; where the estimate is out of 15 %,
# the verdict must not be a confident one ("separated from the road load",
# "no accessory load").  Nothing here is tuned per trip,
# and gap never sees the withheld channel.  Prints the README's table
# (markdown) with the totals; `sh tests/gap_tum_single.sh` reproduces it.
# GAP_EXTRA passes more gap options (GAP_EXTRA='--fold-seed 2': another
# deal of the blocks to the folds).
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
S=../shared/data/tum-bmw-i3
need_shared $S/TripB02.csv
d=build/tests/gap_tum_single
rm -rf $d && mkdir -p $d
V=models/bmw_i3.ini
fail=0
echo "| trip | min | withheld kWh | gap's estimate kWh | +- sd | ratio | verdict | power balance | energy error before -> after | selected |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for f in $S/TripB*.csv; do
  b=$(basename $f .csv)
  $GAP_EVSIM gap --vehicle $V --format tum-i3 --map aux_w= $f --json $d/$b.json --quiet ${GAP_EXTRA:-} 2> $d/$b.err ||
    { echo "FAIL $b: gap failed"; sed 's/^/    /' $d/$b.err; fail=1; continue; }
  w=$(gap_withheld $f $d/$b.err)
  est=$(gap_accessory $d/$b.json energy_kwh)
  sd=$(gap_accessory $d/$b.json sd_kwh) fsd=$(gap_accessory $d/$b.json fold_sd_kwh)
  bal=$(gap_accessory $d/$b.json balance_kwh)
  min=$(gap_accessory $d/$b.json measured_s)
  e0=$(sed -n 's/^ *"baseline": {[^}]*"energy_error_pct": \([^,}]*\).*/\1/p' $d/$b.json | head -n 1)
  e1=$(sed -n 's/^ *"final": {[^}]*"energy_error_pct": \([^,}]*\).*/\1/p' $d/$b.json | head -n 1)
  sel=$(gap_selected $d/$b.json | tr '\n' ' ' | sed 's/ $//')
  awk -v b=$b -v w="$w" -v e="$est" -v sd="$sd" -v fsd="$fsd" -v bal="$bal" -v m="$min" -v e0="$e0" \
      -v e1="$e1" -v sel="${sel:-none}" -v verdict="$(gap_verdict $d/$b.json)" 'BEGIN {
    s = sd > fsd ? sd : fsd; r = e / w; ok = r >= 0.85 && r <= 1.15
    worse = (e1 < 0 ? -e1 : e1) > (e0 < 0 ? -e0 : e0) + 0.005
    printf "| %s | %.1f | %.3f | %.3f | %.3f | %.2f%s | %s | %.3f | %+.1f -> %+.1f %%%s | %s |\n",
      b, m / 60, w, e, s, r, ok ? "" : " (out)", verdict, bal, e0, e1, worse ? " (WORSE)" : "", sel
    # a confident verdict (separated, or none) on an estimate out of 15 %
    conf = verdict ~ /^(separated|no accessory load)/ && !ok
    print b, ok, worse, conf > "/dev/stderr" }' 2>> $d/verdicts
done
n=$(wc -l < $d/verdicts)
ok=$(awk '$2 == 1' $d/verdicts | wc -l)
worse=$(awk '$3 == 1' $d/verdicts | wc -l)
wrong=$(awk '$4 == 1 { printf "%s ", $1 }' $d/verdicts)
echo
echo "single winter trips, heating withheld: the accessory estimate within 15 % on $ok of $n;" \
     "energy error worse after the selected effects on $worse"
nb=$(ls $S/TripB*.csv | wc -l)
[ "$n" -eq "$nb" ] || { echo "FAIL: $n of the $nb winter trips analysed"; fail=1; }
[ $((ok * 5)) -ge $((n * 4)) ] || { echo "FAIL: within 15 % on fewer than 80 % of the trips"; fail=1; }
[ "$worse" -eq 0 ] || { echo "FAIL: the energy error got worse on $worse trip(s)"; fail=1; }
# where the estimate is off, gap must have said it cannot be sure
[ -z "$wrong" ] || { echo "FAIL: a confident verdict on an estimate out of 15 %: $wrong"; fail=1; }
exit $fail
