#!/bin/sh
# evsim_lint_tum: `evsim lint` on shared TUM i3 trips: TripA01's CAN heating
# channel has 7 pulses the battery does not show and Heating Power LIN [W]
# is chosen (so the trip is clean, the pulses resolved by the reader); TripA06's heating claims more than the battery gave; TripB02
# has its logger fill and its 27.8 m elevation jump at standstill; TripB03
# is clean.  Skips without ../shared.
cd "$(dirname "$0")/.." || exit 2
D=../shared/data/tum-bmw-i3
. tests/lib.sh
need_shared $D/TripA01.csv
need_built build/evsim
E=build/evsim O=build/tests/evsim_lint_tum
mkdir -p $O
fail=0
$E lint --format tum-i3 --vehicle models/bmw_i3.ini --strict $D/TripA01.csv $D/TripA06.csv \
  $D/TripB02.csv $D/TripB03.csv > $O/out.txt 2> $O/err.txt; rc=$?
cat $O/out.txt
[ $rc -eq 1 ] || { echo "FAIL: --strict on flagged trips exited $rc"; fail=1; }
expect() { grep -q "$1" $O/"$2" && echo "ok   $3" || { echo "FAIL: $3"; fail=1; }; }
expect "TripA01.csv: accessory: 'Heating Power LIN \[W\]+AirCon Power \[kW\]\*1000' (the battery confirms it); 'Heating Power CAN \[kW\]\*1000+AirCon Power \[kW\]\*1000' has 7 pulses (70 samples" \
  out.txt "A01: LIN chosen over CAN's 7 pulses"
expect "TripA01.csv: clean; resolved by the reader: aux-pulses (1)$" out.txt "A01 clean: its CAN channel's pulses are not used"
expect "TripA06.csv:2: error: the accessory power .* is 112 % of the battery energy" err.txt "A06: heating over the battery energy"
expect "TripB02.csv:395: error: the current is an exact straight line from 39.3 s to 199.1 s" err.txt "B02: logger fill"
expect "TripB02.csv:1993: error: the elevation moves 27.8 m" err.txt "B02: elevation jump at standstill"
expect "TripB03.csv: clean" out.txt "B03 clean"
exit $fail
