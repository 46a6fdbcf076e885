#!/bin/sh
# gap_errors: bad input to `evsim gap` and `evsim synth` gets a clear
# message and a non-zero exit, and no output file is left behind.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
d=build/tests/gap_errors
rm -rf $d
mkdir -p $d
fail=0
# expect MESSAGE-REGEX COMMAND...: exit status non-zero and stderr matching
expect() {
  pat=$1; shift
  "$@" > $d/out 2> $d/err
  rc=$?
  if [ $rc -eq 0 ] || ! grep -q -- "$pat" $d/err; then
    echo "FAIL (exit $rc): $*"; sed 's/^/    /' $d/err; fail=1
  else
    echo "ok: $(head -n 1 $d/err)"
  fi
}
# three minutes of stop and go at 1 Hz, no measured channels
awk 'BEGIN { print "time_s,speed_kmh,grade_pct"
  for (t = 0; t <= 180; t++) { v = 40 * sin(3.14159 * (t % 60) / 60); printf "%d,%.2f,0\n", t, v } }' > $d/nocur.csv
head -n 12 $d/nocur.csv > $d/short_in.csv
$GAP_EVSIM synth --vehicle $GAP_VEH --effect none $d/nocur.csv -o $d/ok.csv || { echo "FAIL: synth on a good trip"; fail=1; }
$GAP_EVSIM synth --vehicle $GAP_VEH --effect none $d/short_in.csv -o $d/short.csv || fail=1
awk -F, -v OFS=, 'NR == 5 { $2 = "nan" } { print }' $d/ok.csv > $d/nan.csv
expect "unknown effect 'warp'" $GAP_EVSIM synth --vehicle $GAP_VEH --effect warp=1 $d/nocur.csv -o $d/x.csv
expect "needs a finite number" $GAP_EVSIM synth --vehicle $GAP_VEH --effect drag=fast $d/nocur.csv -o $d/x.csv
expect "capacity must be positive" $GAP_EVSIM synth --vehicle $GAP_VEH --effect capacity=0 $d/nocur.csv -o $d/x.csv
expect "effect 'aux_load' is given twice" $GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=100,drag=1.1,aux_load=200 $d/nocur.csv -o $d/x.csv
expect "effect 'drag' is named twice" $GAP_EVSIM gap --vehicle $GAP_VEH --effects drag,mass,drag $d/ok.csv --json $d/x.json
expect "needs an 'ambient_c' channel" $GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_temperature=50 $d/nocur.csv -o $d/x.csv
expect "synth needs --vehicle, --effect" $GAP_EVSIM synth --vehicle $GAP_VEH $d/nocur.csv -o $d/x.csv
expect "non-negative number" $GAP_EVSIM synth --vehicle $GAP_VEH --effect none --noise-a -1 $d/nocur.csv -o $d/x.csv
expect "needs a measured 'current_a'" $GAP_EVSIM gap --vehicle $GAP_VEH $d/nocur.csv --json $d/x.json
expect "nan.csv:5" $GAP_EVSIM gap --vehicle $GAP_VEH $d/nan.csv --json $d/x.json
expect "unknown --regen" $GAP_EVSIM gap --vehicle $GAP_VEH --regen half $d/ok.csv
expect "unknown effect 'bogus'" $GAP_EVSIM gap --vehicle $GAP_VEH --effects drag,bogus $d/ok.csv --json $d/x.json
expect "no-such.csv" $GAP_EVSIM gap --vehicle $GAP_VEH $d/no-such.csv --json $d/x.json
expect "every trip is a --train trip" $GAP_EVSIM gap --vehicle $GAP_VEH --train $d/ok.csv
expect "evsim: error: --vehicle V.ini is required" $GAP_EVSIM gap $d/ok.csv
expect "too little data to hold any out" $GAP_EVSIM gap --vehicle $GAP_VEH $d/short.csv --json $d/x.json
expect "cannot create directory" $GAP_EVSIM gap --vehicle $GAP_VEH $d/ok.csv --quiet --report /proc/no/such/dir --json $d/x.json
[ ! -e $d/x.json ] && [ ! -e $d/x.csv ] || { echo "FAIL: an output file was written on error"; fail=1; }
exit $fail
