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
# simulator (README: the --fis contract).  And START reads the SOC (the
# signal soc, %): the logs charge far less above 80 % SOC (at most 51-107 A
# a trip, A01 66 A and A08 102 A among the training trips, against up to
# 145 A below 75 %: the BMS's taper), so
# the 770 rules hold while the SOC is normal (below 80 %, gone at 90 %) and
# ten rules, one per acceleration term, take over when it is high, each
# starting at R10 (beta 1) for the tune to lower where the logs say so.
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
awk '
  /^\tinclination : REAL;/ { print; print "\tsoc : REAL;           (* state of charge [%] *)"; next }
  /^FUZZIFY inclination/ { inc = 1 }
  inc && /^END_FUZZIFY/ {
    print; print ""; print "FUZZIFY soc"
    print "\tTERM normal := (0, 1) (80, 1) (90, 0);   (* the SOC input: examples/trips/tum_i3_tune.sh *)"
    print "\tTERM high := (80, 0) (90, 1) (100, 1);"; print "\tRANGE := (0 .. 100);"; print "END_FUZZIFY"
    inc = 0; next
  }
  /^\tRULE [0-9]+ : IF a IS A[0-9]+ AND jerk IS J[0-9]+ AND inclination IS I[0-9]+ THEN / {
    sub(/ THEN /, " AND soc IS normal THEN "); n++
  }
  /^END_RULEBLOCK/ { for (k = 1; k <= 10; k++) printf "\tRULE %d : IF soc IS high AND a IS A%d THEN beta IS R10;\n", 770 + k, k }
  { print }
  END { if (n != 770) { print "tum_i3_tune: " n " rules read, not 770" > "/dev/stderr"; exit 1 } }
' build/tune/flmrb_open.fcl > build/tune/flmrb_soc.fcl || exit 1
build/evsim tune --vehicle models/bmw_i3.ini --format tum-i3 --fis build/tune/flmrb_soc.fcl --terms \
  --name bmw_i3 $D/TripA01.csv $D/TripA02.csv $D/TripA04.csv $D/TripA07.csv $D/TripA08.csv \
  $D/TripA09.csv --validate $D/TripA10.csv $D/TripA11.csv $D/TripA12.csv -o "$out" || exit 1
sh examples/trips/tum_i3_heldout.sh --fis "$out"
