#!/bin/sh
# run.sh [-j N] [--strict] [TEST.sh...]: runs every tests/*.sh (or those
# named), N at a time, each with its output in build/tests/NAME.log.  Prints
# a line per test as it ends, then the logs of the failures and a closing
# "N passed, N failed, N skipped" line; exits 1 when any test failed.
#
# A test exits 0 to pass, 77 to skip, anything else to fail; one that runs
# longer than TEST_TIMEOUT seconds (default 900) fails.  A skip counts only
# when the test made it through tests/lib.sh (need_shared, need_cmd: an
# outside input is absent).  --strict (the default when CI=true) fails any
# other exit 77, so that a test cannot turn a regression into a skip.
# The slowest tests (by their last run) start first, which keeps -j short.
cd "$(dirname "$0")/.." || exit 2
out=build/tests

# --one TEST: run one test, record its result (used through xargs below)
if [ "${1:-}" = --one ]; then
  t=$2
  name=$(basename "$t" .sh)
  log=$out/$name.log mark=$out/$name.skip
  rm -f "$mark" "$out/$name.result"
  start=$(date +%s)
  TEST_SKIP_MARK=$mark timeout "${TEST_TIMEOUT:-900}" sh "$t" >"$log" 2>&1 </dev/null
  rc=$?
  secs=$(($(date +%s) - start))
  echo $secs >"$out/$name.secs"
  why=
  case $rc in
  0) st=PASS ;;
  77)
    if [ -f "$mark" ]; then
      st=SKIP why=": $(cat "$mark")"
    elif [ -n "$TEST_STRICT" ]; then
      st=FAIL why=": exit 77 not made by need_shared or need_cmd (tests/lib.sh), strict mode"
    else
      st=SKIP why=": $(tail -n 1 "$log") [exit 77 not made by tests/lib.sh: fails in strict mode]"
    fi ;;
  124) st=FAIL why=": timed out after ${TEST_TIMEOUT:-900} s" ;;
  *) st=FAIL why=": exit $rc" ;;
  esac
  echo "$st" >"$out/$name.result"
  echo "$st $name (${secs}s)$why"
  exit 0
fi

jobs=1
strict=
[ "${CI:-}" = true ] && strict=1
while [ $# -gt 0 ]; do
  case $1 in
  -j) jobs=$2; shift 2 ;;
  -j*) jobs=${1#-j}; shift ;;
  --strict) strict=1; shift ;;
  -*) echo "usage: tests/run.sh [-j N] [--strict] [TEST.sh...]" >&2; exit 2 ;;
  *) break ;;
  esac
done
[ $# -gt 0 ] || set -- tests/*.sh
export TEST_STRICT=$strict
mkdir -p $out
start=$(date +%s)
for t in "$@"; do
  case $t in tests/run.sh | tests/lib.sh) continue ;; esac
  [ -f "$t" ] || { echo "run.sh: no test $t" >&2; exit 2; }
  name=$(basename "$t" .sh)
  rm -f "$out/$name.result"
  echo "$(cat "$out/$name.secs" 2>/dev/null || echo 99999) $t"
done | sort -k1,1nr | cut -d' ' -f2- | xargs -P "$jobs" -n 1 sh tests/run.sh --one

pass=0 fail=0 skip=0 failed=
for t in "$@"; do
  case $t in tests/run.sh | tests/lib.sh) continue ;; esac
  name=$(basename "$t" .sh)
  st=$(cat "$out/$name.result" 2>/dev/null || echo FAIL)
  case $st in
  PASS) pass=$((pass + 1)) ;;
  SKIP) skip=$((skip + 1)) ;;
  *) fail=$((fail + 1)); failed="$failed $name" ;;
  esac
done
for name in $failed; do
  echo "---- $name: the end of $out/$name.log"
  tail -n 40 "$out/$name.log" | sed 's/^/    /'
done
echo "$pass passed, $fail failed, $skip skipped in $(($(date +%s) - start)) s${strict:+ (strict)}${failed:+; failed:$failed}"
[ $fail -eq 0 ]
