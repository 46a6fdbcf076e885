#!/bin/sh
# tests/fleet/bench.sh: `make bench-fleet`, the scale figures of fleets
# (README: Fleets), per stage, per core (CPU seconds: the machine is shared),
# with max RSS from /usr/bin/time -v.
#  (a) one fcd file of FLEET_VEHICLES (10,000) vehicles x 1 h at 1 Hz, 2,500
#      in flight at once (fcd_test --gen: SUMO's line layout, written by a
#      program, not SUMO): expat alone, evsim's fcd reader alone, and evsim
#      run --json-lines (reading, the step conversion, jerk, the chunked
#      kernel with the compiled FLmRB, a JSON line per vehicle) with
#      --profile's split; then a quarter of the file with the same vehicles
#      in flight, to show the memory does not grow with the file;
#  (b) FLEET_TRIPS (1,000) trip CSVs at 10 Hz (the demo route, each with its
#      own speed scale) through evsim batch -j 2 and through GNU parallel
#      -j 2 (evsim run --json-lines per trip, and --pipe: evsim batch per 100
#      manifest lines): the same bytes, and their times.
# FLEET_PARTS=a or b runs one part (default: both).
# The 5 GB fcd file is removed at the end (it is regenerated in a minute).
set -eu
cd "$(dirname "$0")/../.."
E=build/evsim
V=models/leaf2011.ini
B=build/bench
N=${FLEET_VEHICLES:-10000}
NT=${FLEET_TRIPS:-1000}
INFLIGHT=${FLEET_IN_FLIGHT:-2500}
PARTS=${FLEET_PARTS:-ab}
mkdir -p $B
# CPU seconds, max RSS (MB) and wall seconds of a command, from /usr/bin/time -v
timed() {
  out=$1; shift
  /usr/bin/time -v "$@" 2> $B/time.txt > "$out" || { tail -5 $B/time.txt; return 1; }
  awk -F': ' '/User time/ { u = $2 } /System time/ { s = $2 } /Maximum resident/ { m = $2 }
    /Elapsed/ { n = split($2, p, ":"); w = 0; for (i = 1; i <= n; i++) w = w * 60 + p[i] }
    END { printf "%.2f %.1f %.2f\n", u + s, m / 1024, w }' $B/time.txt
}
fig() { # what cpu rss wall trips samples hz
  awk -v what="$1" -v cpu="$2" -v rss="$3" -v wall="$4" -v trips="$5" -v n="$6" -v hz="$7" 'BEGIN {
    vh = n / hz / 3600
    printf "bench-fleet: %-44s %7.2f s CPU %7.2f s wall  %9.0f trips/s  %8.0f vehicle-h/s  %6.3g samples/s per core  max RSS %6.1f MB\n",
           what, cpu, wall, trips / cpu, vh / cpu, n / cpu, rss }'
}

# ---- (a) SUMO vehicles from one fcd file
case $PARTS in *a*)
T=$(( (N - 1) * 3600 / INFLIGHT + 3600 ))
f=$B/fcd_fleet.xml
echo "bench-fleet: (a) generating $N vehicles x 1 h at 1 Hz, $INFLIGHT in flight ($T s)"
build/fcd_test --gen $INFLIGHT $T 3600 $N > $f
samples=$((N * 3600))
mb=$(ls -l $f | awk '{ printf "%.0f", $5 / 1e6 }')
echo "bench-fleet: $f: $mb MB, $N trips, $samples samples"
set -- $(timed /dev/null build/fcd_test --expat $f)
fig "expat alone, empty handlers ($mb MB)" $1 $2 $3 $N $samples 1
set -- $(timed $B/reader.txt build/fcd_test --bench $f)
fig "evsim's fcd reader (trips, no simulation)" $1 $2 $3 $N $samples 1
for r in full fuzzy; do
  set -- $(timed $B/fleet_$r.jsonl $E run --vehicle $V --regen $r --format sumo-fcd $f --json-lines --profile)
  fig "evsim run --json-lines, --regen $r" $1 $2 $3 $N $samples 1
  grep '^evsim: profile' $B/time.txt | sed 's/^evsim: profile: [^:]*: /bench-fleet:   split: /'
done
[ "$(wc -l < $B/fleet_fuzzy.jsonl)" -eq "$N" ] || { echo "bench-fleet: expected $N lines"; exit 1; }
q=$((N / 4))
Tq=$(( (q - 1) * 3600 / INFLIGHT + 3600 ))
build/fcd_test --gen $INFLIGHT $Tq 3600 $q > $f
set -- $(timed /dev/null $E run --vehicle $V --regen fuzzy --format sumo-fcd $f --json-lines)
fig "the same, a quarter of the file ($q vehicles)" $1 $2 $3 $q $((q * 3600)) 1
rm -f $f
;; esac

# ---- (b) trip CSVs at 10 Hz through batch and GNU parallel
case $PARTS in *b*)d=$B/trips10hz
if [ "$(ls $d 2>/dev/null | wc -l)" -ne "$NT" ]; then
  echo "bench-fleet: (b) generating $NT trips at 10 Hz"
  rm -rf $d && mkdir -p $d
  sh examples/trips/gen_demo.sh 10 1 > $B/demo10.csv
  awk -F, -v OFS=, -v nt="$NT" -v d="$d" 'NR == 1 { h = $0; next } { row[++n] = $0 }
    END { for (k = 1; k <= nt; k++) {
            f = sprintf("%s/trip%04d.csv", d, k); s = 0.8 + 0.4 * (k - 1) / nt
            print h > f
            for (i = 1; i <= n; i++) { split(row[i], c, ","); printf "%s,%.2f,%s\n", c[1], c[2] * s, c[3] > f }
            close(f) } }' $B/demo10.csv
fi
ls $d/*.csv > $B/manifest10hz.txt
rows=$(($(wc -l < $d/trip0001.csv) - 1))
samples=$((NT * rows))
set -- $(timed $B/batch1.jsonl $E batch -j 1 --vehicle $V --regen fuzzy $B/manifest10hz.txt)
fig "(b) evsim batch -j 1, $NT trips of $rows samples" $1 $2 $3 $NT $samples 10
set -- $(timed $B/batch2.jsonl $E batch -j 2 --vehicle $V --regen fuzzy $B/manifest10hz.txt)
fig "    evsim batch -j 2" $1 $2 $3 $NT $samples 10
if command -v parallel >/dev/null; then
  set -- $(timed $B/par.jsonl parallel -k -j2 "$E run --vehicle $V --regen fuzzy --json-lines {}" :::: $B/manifest10hz.txt)
  fig "    GNU parallel -j 2 -k, evsim run per trip" $1 $2 $3 $NT $samples 10
  cmp -s $B/batch2.jsonl $B/par.jsonl && echo "bench-fleet:     batch and parallel: the same $NT lines, byte for byte" ||
    { echo "bench-fleet: batch and parallel differ"; exit 1; }
  set -- $(timed /dev/null parallel -j2 true :::: $B/manifest10hz.txt)
  fig "    GNU parallel -j 2 running true per line" $1 $2 $3 $NT $samples 10
  set -- $(timed $B/pipe.jsonl parallel --pipe -N 100 -k -j2 "$E batch --vehicle $V --regen fuzzy -" < $B/manifest10hz.txt)
  fig "    GNU parallel --pipe -N 100 -j 2, evsim batch -" $1 $2 $3 $NT $samples 10
  cmp -s $B/batch2.jsonl $B/pipe.jsonl || { echo "bench-fleet: batch and parallel --pipe differ"; exit 1; }
fi
cmp -s $B/batch1.jsonl $B/batch2.jsonl || { echo "bench-fleet: -j 1 and -j 2 differ"; exit 1; }
$E run --vehicle $V --regen fuzzy --json-lines --profile $d/trip0001.csv 2>&1 >/dev/null |
  sed 's/^evsim: profile: [^:]*: /bench-fleet:   one trip'"'"'s split: /'
;; esac
