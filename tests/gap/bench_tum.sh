#!/bin/sh
# tests/gap/bench_tum.sh: `make bench-gap-tum`.  Times `evsim gap` (all
# twelve effects, 5-fold cross-validation by trip) against `evsim run` on
# the same real logs: the shared BMW i3 trips, 10 Hz, the 19 winter trips
# first and then summer trips in order until the logs hold at least 10 h.
# Each command runs three times; the best wall time and the best CPU time
# (user + system) of each are printed with their ratio.  The targets (issue
# 13): gap under 10 s, and at most 10 times run.  Skips without ../shared.
# Not part of `make check`.
cd "$(dirname "$0")/../.." || exit 2
. tests/lib.sh
S=../shared/data/tum-bmw-i3
need_shared $S/TripB02.csv
E=build/evsim V=models/bmw_i3.ini
d=build/bench/gap_tum
mkdir -p $d
trips= secs=0
for f in $S/TripB*.csv $S/TripA*.csv; do
  # the log's duration: its last Time [s] minus its first (column 1)
  s=$(awk -F';' 'NR == 2 { t0 = $1 } NR > 1 && $1 != "" { t1 = $1 } END { printf "%.1f", t1 - t0 }' "$f")
  trips="$trips $f"
  secs=$(awk -v a=$secs -v b=$s 'BEGIN { print a + b }')
  awk -v a=$secs 'BEGIN { exit !(a >= 36000) }' && break
done
n=$(echo $trips | wc -w)
echo "bench-gap-tum: $n shared i3 trips, $(awk -v a=$secs 'BEGIN { printf "%.2f", a / 3600 }') h at 10 Hz"
# best() NAME CMD...: runs CMD three times, prints NAME's best wall and CPU seconds
best() {
  name=$1; shift
  bw= bc=
  for r in 1 2 3; do
    if [ -x /usr/bin/time ]; then
      /usr/bin/time -f '%e %U %S' -o $d/time.txt "$@" > /dev/null 2> $d/$name.err ||
        { echo "bench-gap-tum: $name failed:"; tail -n 5 $d/$name.err; exit 1; }
      w=$(awk '{ print $1 }' $d/time.txt) c=$(awk '{ print $2 + $3 }' $d/time.txt)
    else
      t0=$(date +%s.%N)
      "$@" > /dev/null 2> $d/$name.err || { echo "bench-gap-tum: $name failed"; exit 1; }
      w=$(awk -v a=$t0 -v b=$(date +%s.%N) 'BEGIN { print b - a }') c=$w
    fi
    bw=$(awk -v a="$bw" -v b=$w 'BEGIN { print (a == "" || b < a) ? b : a }')
    bc=$(awk -v a="$bc" -v b=$c 'BEGIN { print (a == "" || b < a) ? b : a }')
  done
  echo "$bw $bc" > $d/$name.best
  printf 'bench-gap-tum: evsim %-4s best of 3: %6.2f s wall, %6.2f s CPU\n' $name $bw $bc
}
best run $E run --vehicle $V --format tum-i3 $trips
best gap $E gap --vehicle $V --format tum-i3 $trips --quiet --json $d/gap.json
read rw rc < $d/run.best
read gw gc < $d/gap.best
awk -v rw=$rw -v rc=$rc -v gw=$gw -v gc=$gc 'BEGIN {
  printf "bench-gap-tum: gap / run: %.1fx wall, %.1fx CPU (target <= 10x); gap %.2f s wall (target < 10 s)\n",
    gw / rw, gc / rc, gw }'
