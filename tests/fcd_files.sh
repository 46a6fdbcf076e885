#!/bin/sh
# fcd_files: the SUMO fcd-output reader (evsim/fcd.c) on small hand-written
# files, tests/fcd/NAME.xml, each beside NAME.out (every trip delivered, with
# its samples, and the read's summary) and NAME.err (the diagnostics).  A
# file whose .err has an error must fail (exit 1), any other must pass.
# `sh tests/fcd_files.sh --update` rewrites the goldens (review the diff).
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/fcd_test
update=false
[ "${1:-}" = --update ] && update=true
tmp=build/tests/fcd_files
mkdir -p "$tmp"
fail=0 n=0
for x in tests/fcd/*.xml; do
  name=${x%.xml}
  n=$((n + 1))
  build/fcd_test --dump "$x" >"$tmp/out" 2>"$tmp/err"
  rc=$?
  if $update; then
    cp "$tmp/out" "$name.out"
    cp "$tmp/err" "$name.err"
    continue
  fi
  want=0
  grep -q ': error: ' "$name.err" && want=1
  if [ $rc -ne $want ]; then
    echo "FAIL $x: exit $rc, expected $want"
    fail=1
  fi
  for s in out err; do
    if ! diff -u "$name.$s" "$tmp/$s"; then
      echo "FAIL $x: $s differs from $name.$s"
      fail=1
    fi
  done
done
$update && { echo "rewrote the goldens of $n files"; exit 0; }
[ $fail -eq 0 ] && echo "$n fcd files as expected"
exit $fail
