#!/bin/sh
# Runs every tests/*.sh (or those named on the command line) and prints one
# line per test and a closing "N passed, N failed, N skipped" line.
# A test exits 0 to pass, 77 to skip (printing why), anything else to fail.
cd "$(dirname "$0")/.." || exit 2
pass=0 fail=0 skip=0 failed=
[ $# -gt 0 ] || set -- tests/*.sh
for t in "$@"; do
  [ "$t" = tests/run.sh ] && continue
  name=$(basename "$t" .sh)
  log=build/tests/$name.log
  mkdir -p build/tests
  start=$(date +%s)
  sh "$t" >"$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  case $rc in
    0)  pass=$((pass + 1)); echo "PASS $name (${secs}s)" ;;
    77) skip=$((skip + 1)); echo "SKIP $name: $(tail -n 1 "$log")" ;;
    *)  fail=$((fail + 1)); failed="$failed $name"; echo "FAIL $name (exit $rc)"
        sed 's/^/    /' "$log" | tail -n 40 ;;
  esac
done
echo "$pass passed, $fail failed, $skip skipped"
[ $fail -eq 0 ]
