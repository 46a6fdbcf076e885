#!/bin/sh
# tum_i3_calibrate.sh [DATA_DIR]: makes models/bmw_i3.ini (and the motor maps
# it names, models/bmw_i3_motor.csv and models/bmw_i3_motor_regen.csv) from
# models/bmw_i3_spec.ini with evsim's loop (tum_i3_lib.sh) on every shared
# TUM i3 trip that `evsim lint` does not flag, summer and winter:
#   1. evsim lint: the trips it flags are left out, listed with the reason;
#   2. evsim fit-motor on the clean summer trips (both sides of the map);
#   3. evsim gap --write-vehicle on them, the road load forced ($TUM_GAP),
#      any other effect selected by gap's held-out BIC.
# The files are made in build/calibrate and copied into models/ only when
# every step has succeeded.  tum_i3_cv.sh measures what this loop predicts
# on trips it did not see.
#   sh examples/trips/tum_i3_calibrate.sh [DATA_DIR]      (about 10 s)
cd "$(dirname "$0")/../.." || exit 2
D=${1:-../shared/data/tum-bmw-i3}
[ -d "$D" ] || { echo "tum_i3_calibrate: no $D"; exit 77; }
E=build/evsim O=build/calibrate
. examples/trips/tum_i3_lib.sh
rm -rf $O; mkdir -p $O
$E lint $TUM_READ --vehicle models/bmw_i3_spec.ini "$D"/Trip*.csv > $O/lint.txt 2> $O/lint.err
clean=$(tum_i3_clean $O/lint.txt 2> $O/excluded.txt)
cat $O/excluded.txt
# shellcheck disable=SC2086
tum_i3_calibrate $O bmw_i3 models/bmw_i3_spec.ini $clean || exit 1
{
  echo "; models/bmw_i3.ini: made by \`sh examples/trips/tum_i3_calibrate.sh\` (do not edit by"
  echo "; hand; edit models/bmw_i3_spec.ini or the loop and run it again).  The loop:"
  echo ";   build/evsim lint $TUM_READ --vehicle models/bmw_i3_spec.ini $D/Trip*.csv"
  echo ";   build/evsim fit-motor --vehicle models/bmw_i3_spec.ini $TUM_READ CLEAN SUMMER TRIPS \\"
  echo ";       -o bmw_i3_motor.csv --regen-map bmw_i3_motor_regen.csv"
  echo ";   (bmw_i3_spec.ini naming the two maps: bmw_i3_start.ini)"
  echo ";   build/evsim gap --vehicle bmw_i3_start.ini $TUM_READ $TUM_GAP CLEAN TRIPS \\"
  echo ";       --write-vehicle bmw_i3.ini"
  echo "; CLEAN TRIPS: the $(echo $clean | wc -w) shared trips lint does not flag:"
  echo ";   $(echo $clean)"
  echo "; left out, with lint's reason:"
  sed 's/^excluded: /;   /' $O/excluded.txt
  echo "; Measured on trips the calibration did not see: sh examples/trips/tum_i3_cv.sh"
  echo "; (README, evsim on real data)."
  echo ";"
  cat $O/bmw_i3.ini
} > $O/bmw_i3.out.ini
# shellcheck disable=SC2046,SC2086
$E run --vehicle $O/bmw_i3.out.ini $TUM_READ $(tum_i3_files $clean) > /dev/null 2>&1 ||
  { echo "tum_i3_calibrate: the written vehicle does not run"; exit 1; }
sed -n '/^; gap.s final figures/,/^; (measured/p' $O/bmw_i3.ini
cp $O/bmw_i3_motor.csv models/bmw_i3_motor.csv
cp $O/bmw_i3_motor_regen.csv models/bmw_i3_motor_regen.csv
cp $O/bmw_i3.out.ini models/bmw_i3.ini
echo "wrote models/bmw_i3.ini, models/bmw_i3_motor.csv, models/bmw_i3_motor_regen.csv"
