#!/bin/sh
# gap_not_identifiable (issue 15 #13): gap's text report printed "+- nan"
# and "power_w=inf" on ordinary logs.  A parameter the data do not pin
# down is reported as "not identifiable", a figure with nothing to compare
# as "-" or in words, and no "nan" or "inf" reaches the text: on a clean
# log (the regeneration cap is never reached), on a log without soc_pct,
# and on a shared winter trip where ../shared is present.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
d=build/tests/gap_not_identifiable
rm -rf $d && mkdir -p $d
gap_base_trip $d/base.csv || { echo "skip: no base trip"; exit 77; }
head -n 4501 $d/base.csv > $d/short.csv
$GAP_EVSIM synth --vehicle $GAP_VEH --effect none --noise-a 2 --noise-v 0.3 --seed 9 $d/short.csv \
  -o $d/clean.csv || { echo "FAIL: synth"; exit 1; }
# the same log without its soc_pct column (the last one)
sed 's/,[^,]*$//' $d/clean.csv > $d/nosoc.csv
fail=0
check() { # NAME GAP-ARGS...
  name=$1; shift
  $GAP_EVSIM gap "$@" > $d/$name.txt 2> $d/$name.err || { echo "FAIL $name: gap failed"; cat $d/$name.err; fail=1; return; }
  bad=$(grep -Eiw 'nan|[-+]?inf' $d/$name.txt)
  if [ -n "$bad" ]; then echo "FAIL $name: nan or inf in the report:"; echo "$bad"; fail=1
  else echo "ok   $name: no nan or inf ($(grep -c 'not identifiable' $d/$name.txt) parameters not identifiable)"; fi
}
check clean --vehicle $GAP_VEH $d/clean.csv
grep -Eq 'regen_power_cap .* power_w( not identifiable|=[^ ]* \(not identifiable\))' $d/clean.txt ||
  { echo "FAIL: the never-reached cap is not said to be not identifiable"; fail=1; }
check nosoc --vehicle $GAP_VEH $d/nosoc.csv
grep -q 'no measured soc' $d/nosoc.txt || { echo "FAIL: the missing SOC is not said"; fail=1; }
S=../shared/data/tum-bmw-i3
if [ -r $S/TripB03.csv ]; then
  check b03 --vehicle models/bmw_i3.ini --format tum-i3 --map aux_w= $S/TripB03.csv
else
  echo "note: no ../shared, the shared winter trip is not checked"
fi
exit $fail
