#!/bin/sh
# fclc_fuzz_regress: the inputs `make fuzz` once failed on, one file each in
# tests/fclc/fuzz-regress/, named for the bug.  fclc check must end normally
# on each (exit 0 or 1, no signal, no sanitizer report), and each goes
# through all three fuzz targets without libFuzzer (build/fclc_fuzz_replay:
# parse, fz_eval's output contract, every back end with the FCL printers
# read back).  A file listed in fuzz-regress/known.txt ("FILE | message")
# is a finding in code this test cannot fix yet: the replay must fail on it
# with that message, and a note says when it no longer does.
cd "$(dirname "$0")/.." || exit 2
mkdir -p build/tests
. tests/lib.sh
fclc=${FCLC:-build/fclc}
replay=build/fclc_fuzz_replay
need_built "$fclc" "$replay"
known=tests/fclc/fuzz-regress/known.txt
err=build/tests/fclc_fuzz_regress.err
n=0 fail=0 nknown=0
for f in tests/fclc/fuzz-regress/*; do
  [ -f "$f" ] || continue
  case $f in *.md | */known.txt) continue ;; esac
  n=$((n + 1))
  "$fclc" check "$f" >/dev/null 2>$err
  rc=$?
  if [ $rc -gt 1 ] || grep -q 'Sanitizer\|runtime error' $err; then
    echo "FAIL $f: fclc check exit $rc"; tail -5 $err; fail=$((fail + 1))
  fi
  want=$(grep -F "$(basename "$f") | " $known 2>/dev/null | sed 's/^[^|]*| //')
  "$replay" "$f" >/dev/null 2>$err
  rc=$?
  if [ -n "$want" ]; then
    nknown=$((nknown + 1))
    if [ $rc -eq 0 ]; then echo "note: $f is listed in known.txt but passes now: remove it from the list"
    elif ! grep -qF "$want" $err; then
      echo "FAIL $f: a known finding, but not the one listed:"; grep -m3 'fclc_fuzz\|ERROR\|runtime error' $err; fail=$((fail + 1))
    fi
  elif [ $rc -ne 0 ] || grep -q 'Sanitizer\|runtime error' $err; then
    echo "FAIL $f: replay exit $rc"; grep -m5 'fclc_fuzz\|ERROR\|runtime error\|#[0-9]' $err; fail=$((fail + 1))
  fi
done
if [ $n -eq 0 ]; then
  echo "FAIL: tests/fclc/fuzz-regress/ holds no input: this test checks nothing"
  exit 1
fi
echo "$n regression inputs ($nknown known findings outside fclc's front end and evaluator), $fail failures"
[ $fail -eq 0 ]
