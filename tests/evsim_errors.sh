#!/bin/sh
# Bad vehicle files (tests/evsim/v_*.ini) and broken trip logs
# (tests/evsim/t_*.csv) must fail with exit status 1, print exactly the
# diagnostics in the .err beside them, and leave no -o file behind.
# UPDATE=1 sh tests/evsim_errors.sh rewrites the .err files (review the diff).
cd "$(dirname "$0")/.." || exit 2
EVSIM=build/evsim
D=tests/evsim
fail=0
check() { # name expected-file command...
  name=$1 exp=$2; shift 2
  rm -f build/tests/evsim_err.out
  "$@" -o build/tests/evsim_err.out >/dev/null 2>build/tests/evsim_err.txt
  rc=$?
  if [ -n "$UPDATE" ]; then cp build/tests/evsim_err.txt "$exp"; fi
  if [ $rc -ne 1 ]; then echo "FAIL $name: exit status $rc, expected 1"; fail=1; fi
  if [ -e build/tests/evsim_err.out ]; then echo "FAIL $name: -o file written"; fail=1; fi
  if ! diff -u "$exp" build/tests/evsim_err.txt; then echo "FAIL $name: messages differ"; fail=1; fi
}
mkdir -p build/tests
n=0
for v in $D/v_*.ini; do
  check "$v" "${v%.ini}.err" $EVSIM run --vehicle "$v" $D/t_good.csv
  n=$((n + 1))
done
for t in $D/t_*.csv; do
  [ "$t" = $D/t_good.csv ] && continue
  check "$t" "${t%.csv}.err" $EVSIM run --vehicle $D/car.ini "$t"
  n=$((n + 1))
done
# a --map naming a column the log does not have
check "--map" $D/map_unknown_column.err $EVSIM run --vehicle $D/car.ini \
  --map 'speed_kmh=Velocity [km/h]' $D/t_good.csv
n=$((n + 1))
# a channel mapped twice in one --map (issue 15 #15)
check "--map twice" $D/map_duplicate_channel.err $EVSIM run --vehicle $D/car.ini \
  --map 'aux_w=grade_pct,aux_w=speed_kmh' $D/t_good.csv
n=$((n + 1))
# a directory where a log is wanted (it opens; reading it fails)
check "a directory" $D/dir_as_log.err $EVSIM run --vehicle $D/car.ini $D
n=$((n + 1))
# the good pair really is good (so the failures above are the defects)
$EVSIM run --vehicle $D/car.ini $D/t_good.csv >/dev/null || { echo "FAIL: good files rejected"; fail=1; }
# an existing -o file is not clobbered by a failing run
echo keep > build/tests/evsim_keep.csv
$EVSIM run --vehicle $D/car.ini $D/t_gap.csv -o build/tests/evsim_keep.csv 2>/dev/null
[ "$(cat build/tests/evsim_keep.csv)" = keep ] || { echo "FAIL: -o clobbered by a failed run"; fail=1; }
ls build/tests/evsim_keep.csv.tmp* >/dev/null 2>&1 && { echo "FAIL: temporary left behind"; fail=1; }
echo "$n error cases checked"
exit $fail
