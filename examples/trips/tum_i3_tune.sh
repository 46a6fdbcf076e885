#!/bin/sh
# Remakes models/bmw_i3.fcl with the command in its header (README: evsim
# tune), then prints its held-out table (tum_i3_heldout.sh).  Run it again
# when models/bmw_i3.ini changes: the tuning is to that vehicle model.
# Trained on the summer trips A01 A02 A04 A07 A08 A09, stopped on A10 A11
# A12 (A03 A05 A06: accessory channels lint flags); A13-A24 held out.
# START is flmrb.fcl with its top output term opened above 1: the paper's
# R10 (0.85, 0) (0.95, 1) (1, 1) ends at the RANGE's top, so COG can never
# give more than its centroid, 0.946 alone and less beside R9, while the i3
# regenerates nearly all it can (tum_i3_beta_bound.sh: beta 1 is the
# least-squares answer in every speed bin).  As the triangle (0.85, 0)
# (0.95, 1) (1.05, 0) over RANGE 0 .. 1.05, --terms can move its centre to
# 1, where COG gives 1 exactly; a beta above 1 is held at 1 by the
# simulator (README: the --fis contract).
#   sh examples/trips/tum_i3_tune.sh [-o OUT.fcl]   (default models/bmw_i3.fcl; 1-2 min)
cd "$(dirname "$0")/../.." || exit 2
D=../shared/data/tum-bmw-i3 out=models/bmw_i3.fcl
case ${1:-} in
  -o) out=$2 ;;
  -h|--help) sed -n '2,7s/^# \{0,1\}//p' "$0"; exit 0 ;;
  "") ;;
  *) echo "usage: sh examples/trips/tum_i3_tune.sh [-o OUT.fcl]" >&2; exit 2 ;;
esac
[ -d "$D" ] || { echo "tum_i3_tune: no $D"; exit 77; }
mkdir -p build/tune
sed -e 's/TERM R10 := (0.85, 0) (0.95, 1) (1, 1);/TERM R10 := (0.85, 0) (0.95, 1) (1.05, 0);   (* opened above 1: examples\/trips\/tum_i3_tune.sh *)/' \
    -e '/^DEFUZZIFY beta/,/^END_DEFUZZIFY/s/RANGE := (0 \.\. 1);/RANGE := (0 .. 1.05);/' \
    models/flmrb.fcl > build/tune/flmrb_open.fcl
grep -q '1\.05);$' build/tune/flmrb_open.fcl || { echo "tum_i3_tune: models/flmrb.fcl's beta is not as expected" >&2; exit 1; }
build/evsim tune --vehicle models/bmw_i3.ini --format tum-i3 --fis build/tune/flmrb_open.fcl --terms \
  --name bmw_i3 $D/TripA01.csv $D/TripA02.csv $D/TripA04.csv $D/TripA07.csv $D/TripA08.csv \
  $D/TripA09.csv --validate $D/TripA10.csv $D/TripA11.csv $D/TripA12.csv -o "$out" || exit 1
sh examples/trips/tum_i3_heldout.sh --fis "$out"
