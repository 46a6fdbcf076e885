#!/bin/sh
# fclc_fuzz_regress: the inputs `make fuzz` once crashed the front end with,
# one file each in tests/fclc/fuzz-regress/, named for the bug.  fclc check
# must end normally on each: exit 0 or 1, no signal, no sanitizer report.
cd "$(dirname "$0")/.." || exit 2
mkdir -p build/tests
. tests/lib.sh
fclc=${FCLC:-build/fclc}
need_built "$fclc"
n=0 fail=0
for f in tests/fclc/fuzz-regress/*; do
  [ -f "$f" ] || continue
  case $f in *.md) continue ;; esac
  n=$((n + 1))
  "$fclc" check "$f" >/dev/null 2>build/tests/fclc_fuzz_regress.err
  rc=$?
  if [ $rc -gt 1 ] || grep -q 'Sanitizer\|runtime error' build/tests/fclc_fuzz_regress.err; then
    echo "FAIL $f: exit $rc"; tail -5 build/tests/fclc_fuzz_regress.err; fail=$((fail + 1))
  fi
done
if [ $n -eq 0 ]; then
  echo "FAIL: tests/fclc/fuzz-regress/ holds no input: this test checks nothing"
  exit 1
fi
echo "$n regression inputs, $fail failures"
[ $fail -eq 0 ]
