# shellcheck shell=sh
# examples/trips/tum_i3_lib.sh: the calibration loop on TUM i3 logs, shared by
# tum_i3_calibrate.sh (which writes models/bmw_i3.ini) and tum_i3_cv.sh (which
# cross-validates it trip by trip).  Sourced; needs E (evsim), D (the logs).
#
#   tum_i3_clean LINT.txt          the trips `evsim lint` does not flag, and
#                                  (stderr) those it flags or cannot read,
#                                  with the reason
#   tum_i3_calibrate DIR NAME START.ini TRIPS...
#       1. fit-motor on the logged torque, current and voltage of the
#          summer (A) trips among TRIPS (all of TRIPS when none is; or the
#          trips $TUM_MOTOR names), read with $TUM_MOTOR_READ (default
#          $TUM_READ): DIR/NAME_motor.csv and DIR/NAME_motor_regen.csv (both
#          sides).  Summer only: the motor map is the warm drive; what the
#          cold adds is gap's to find (drivetrain_warmup, tyre_warmup);
#       2. START.ini with those maps named (efficiency -> efficiency_map,
#          efficiency_map_regen): DIR/NAME_start.ini;
#       3. gap on the trips, $TUM_GAP (default below) and --write-vehicle:
#          DIR/NAME.ini.  $TUM_READ: trip options of every step; $TUM_SIM:
#          those of the simulation only (gap and run: --regen fuzzy).
# The trips are names (A01, B03, ...) of $D/TripXXX.csv.
TUM_READ=${TUM_READ:---format tum-i3}
# The road load is forced (the spec's Cd and tyre class are not this car's
# on these roads); mass and capacity are not candidates: both are measured
# (the curb weight published, the capacity by coulomb counting against the
# logged SoC), and left free gap traded 57 kg of mass against rolling
# resistance, to 1243 kg, below the car with its driver (1270 kg).
TUM_EFFECTS=aux_load,aux_temperature,regen_cutoff_speed,regen_power_cap,rolling_resistance,drag
TUM_EFFECTS=$TUM_EFFECTS,grade_offset,time_lag,battery_resistance,motor_efficiency
TUM_EFFECTS=$TUM_EFFECTS,drivetrain_warmup,tyre_warmup,resistance_temperature,regen_cold_cap
TUM_GAP=${TUM_GAP:---force drag,rolling_resistance --effects $TUM_EFFECTS}
TUM_SIM=${TUM_SIM:-}
tum_i3_files() { for t in "$@"; do printf '%s/Trip%s.csv\n' "$D" "$t"; done; }
tum_i3_clean() {
  sed -n 's|.*/Trip\([AB][0-9]*\)\.csv: clean.*|\1|p' "$1"
  sed -n 's|.*/Trip\([AB][0-9]*\)\.csv: flagged: \(.*\)|excluded: \1 (\2)|p
          s|.*/Trip\([AB][0-9]*\)\.csv: unreadable: \(.*\)|excluded: \1 (unreadable: \2)|p' "$1" >&2
}
tum_i3_calibrate() {
  dir=$1 name=$2 start=$3; shift 3
  motor=${TUM_MOTOR:-$(printf '%s\n' "$@" | grep '^A')}
  [ -n "$motor" ] || motor="$*"
  # shellcheck disable=SC2046,SC2086
  $E fit-motor --vehicle "$start" ${TUM_MOTOR_READ:-$TUM_READ} $(tum_i3_files $motor) -o "$dir/${name}_motor.csv" \
    --regen-map "$dir/${name}_motor_regen.csv" > "$dir/$name.motor.txt" 2> "$dir/$name.motor.err" ||
    { cat "$dir/$name.motor.err" >&2; return 1; }
  sed "s|^efficiency = .*|efficiency_map = ${name}_motor.csv   ; fitted by evsim fit-motor\\
efficiency_map_regen = ${name}_motor_regen.csv   ; its generating side (--regen-map)|" \
    "$start" > "$dir/${name}_start.ini"
  # shellcheck disable=SC2046,SC2086
  $E gap --vehicle "$dir/${name}_start.ini" $TUM_READ $TUM_SIM $TUM_GAP $(tum_i3_files "$@") --quiet \
    --json "$dir/$name.json" --write-vehicle "$dir/$name.ini" 2> "$dir/$name.gap.err" ||
    { cat "$dir/$name.gap.err" >&2; return 1; }
}
