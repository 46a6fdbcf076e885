#!/bin/sh
# run_strict: tests/run.sh cannot be fooled into a pass.  In strict mode
# (CI=true) a test that exits 77 on its own fails, one that skips through
# need_cmd is a skip; need_built on a missing file and need_shared on a
# project file fail in either mode; without strict mode a bare 77 is a skip
# that says it would fail in CI.  Runs tests/run.sh on throwaway tests.
cd "$(dirname "$0")/.." || exit 2
d=build/tests/run_strict.d
rm -rf $d && mkdir -p $d || exit 1
fail=0
t() { printf '#!/bin/sh\n%s\n' "$2" >$d/rs_$1.sh; }
t bare77 'exit 77'
t needcmd '. tests/lib.sh; need_cmd no-such-program-rs; exit 1'
t needbuilt '. tests/lib.sh; need_built build/no-such-file-rs; exit 0'
t needproject '. tests/lib.sh; need_shared models/flmrb.fcl; exit 0'
t pass 'exit 0'
# expect STRICT TEST RUNNER-EXIT STATUS
expect() {
  out=$(CI=$1 sh tests/run.sh -j2 $d/rs_$2.sh 2>&1)
  rc=$?
  if [ $rc -ne $3 ] || ! printf '%s\n' "$out" | grep -q "^$4 rs_$2 "; then
    echo "FAIL: CI=$1 run.sh rs_$2: exit $rc, wanted $3 and a $4 line:"
    printf '%s\n' "$out" | sed 's/^/    /'
    fail=1
  else
    echo "ok   CI=$1 rs_$2: $4"
  fi
}
expect true bare77 1 FAIL
expect false bare77 0 SKIP
expect true needcmd 0 SKIP
expect true needbuilt 1 FAIL
expect false needbuilt 1 FAIL
expect true needproject 1 FAIL
expect true pass 0 PASS
CI=false sh tests/run.sh $d/rs_bare77.sh | grep -q 'fails in strict mode' ||
  { echo "FAIL: a bare 77 outside strict mode does not say it fails in CI"; fail=1; }
exit $fail
