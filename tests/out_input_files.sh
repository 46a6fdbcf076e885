#!/bin/sh
# out_input_files: an output that is one of the command's own inputs (by its
# name, by a symbolic link to it, or a hard link) is refused before anything
# is written: exit 1, "it is an input of this command", the input unchanged
# and no temporary left.  For every command that writes a file: fclc compile
# and simplify; evsim run (the log and the vehicle), synth, fit-battery, gap
# --json and batch -o (its manifest, its vehicle).
cd "$(dirname "$0")/.." || exit 2
. tests/out_lib.inc
d=$D/in
mkdir -p $d
cp models/flmrb.fcl $d/m.fcl
cp examples/trips/demo.csv $d/trip.csv
cp $D/log.csv $d/log.csv
cp models/leaf2011.ini models/leaf2011_motor.csv $d/
ln -s trip.csv $d/trip_link.csv
ln $d/log.csv $d/log_hard.csv
echo "$d/trip.csv" > $d/manifest.txt
sums() { cat $d/m.fcl $d/trip.csv $d/log.csv $d/leaf2011.ini $d/manifest.txt | cksum; }
before=$(sums)
refused() { # name command...
  name=$1; shift
  "$@" >/dev/null 2>$d/err
  rc=$?
  if [ $rc -eq 1 ] && grep -q "it is an input of this command" $d/err && [ "$(sums)" = "$before" ] &&
     no_temps $d; then ok "$name"
  else bad "$name: exit $rc, inputs $([ "$(sums)" = "$before" ] && echo kept || echo CHANGED)"
    cat $d/err; fi
}
refused "fclc compile -o the model" $FCLC compile $d/m.fcl --emit fcl -o $d/m.fcl
refused "fclc simplify -o the model" $FCLC simplify $d/m.fcl -o $d/m.fcl
refused "evsim run -o the log" $EVSIM run --vehicle $d/leaf2011.ini $d/trip.csv -o $d/trip.csv
refused "evsim run -o a link to the log" $EVSIM run --vehicle $d/leaf2011.ini $d/trip.csv \
  -o $d/trip_link.csv
refused "evsim run -o the vehicle" $EVSIM run --vehicle $d/leaf2011.ini $d/trip.csv \
  -o $d/leaf2011.ini
refused "evsim synth -o the log" $EVSIM synth --vehicle $d/leaf2011.ini --effect none $d/trip.csv \
  -o $d/trip.csv
refused "evsim fit-battery -o a hard link to the log" $EVSIM fit-battery $d/log.csv \
  -o $d/log_hard.csv
refused "evsim gap --json the log" $EVSIM gap --vehicle $d/leaf2011.ini $d/log.csv --json $d/log.csv
refused "evsim batch -o the manifest" $EVSIM batch --vehicle $d/leaf2011.ini -o $d/manifest.txt \
  $d/manifest.txt
refused "evsim batch -o the vehicle" $EVSIM batch --vehicle $d/leaf2011.ini -o $d/leaf2011.ini \
  $d/manifest.txt
# and a file that only shares the name's directory is written as before
$EVSIM run --vehicle $d/leaf2011.ini $d/trip.csv -o $d/out.csv >/dev/null 2>$d/err &&
  [ -s $d/out.csv ] && ok "an output that is not an input is written" ||
  { bad "an ordinary output"; cat $d/err; }
exit $fail
