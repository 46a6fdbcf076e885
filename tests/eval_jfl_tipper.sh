#!/bin/sh
# jFuzzyLogic's tipper (jfuzzylogic/tests/tipper.fcl) against its expected
# table tipper.txt (no header: service food tip): the exact evaluator agrees
# to 1e-3 (jFuzzyLogic samples 1000 left points), and sampled:1000:left,
# jFuzzyLogic's own rule, reproduces it to 1e-9.
. tests/eval/lib.sh
J=$S/jfuzzylogic/tests
{ echo "service food tip"; cat $J/tipper.txt; } >$T/tipper.fld
fail=0
for mode in "exact 1e-3" "sampled:1000:left 1e-9"; do
  set -- $mode
  build/fclc eval $J/tipper.fcl $T/tipper.fld --centroid $1 --digits 17 >$T/out.fld || exit 1
  rows=$(awk 'NR > 1' $T/out.fld | wc -l)
  [ "$rows" -eq "$(wc -l <$J/tipper.txt)" ] || { echo "FAIL $1: $rows rows"; fail=1; continue; }
  err=$(awk -f tests/eval/fldcmp.awk -v cols="tip 0 1" $T/out.fld $T/tipper.fld | max_err)
  echo "tipper $1: max |tip - jFuzzyLogic| = $err (tolerance $2)"
  le "$err" "$2" || { echo "FAIL $1: $err > $2"; fail=1; }
done
exit $fail
