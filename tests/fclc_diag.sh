#!/bin/sh
# fclc_diag: golden diagnostics.  Each tests/fclc/diag/X.fcl is checked with
# `fclc check`; its stderr must equal X.err byte for byte, and the exit status
# must be 1 when X.err holds an error, 0 otherwise.  X.args, when present,
# holds options for fclc check (a dialect).  With UPDATE=1 the .err
# files are rewritten instead (review the change with git diff).
cd "$(dirname "$0")/.." || exit 2
mkdir -p build/tests
fclc=${FCLC:-build/fclc}
[ -x "$fclc" ] || { echo "no $fclc: run make first"; exit 2; }
fail=0 n=0
for f in tests/fclc/diag/*.fcl; do
  n=$((n + 1))
  golden=${f%.fcl}.err
  args=
  [ -f "${f%.fcl}.args" ] && args=$(cat "${f%.fcl}.args") # e.g. --dialect jfuzzylogic
  got=$("$fclc" check $args "$f" 2>&1 >/dev/null; echo "exit $?")
  if [ "${UPDATE:-0}" = 1 ]; then
    printf '%s\n' "$got" | sed '$d' >"$golden"
    continue
  fi
  want_rc=0
  grep -q ': error: ' "$golden" 2>/dev/null && want_rc=1
  want=$(cat "$golden" 2>/dev/null; echo "exit $want_rc")
  if [ "$got" != "$want" ]; then
    echo "FAIL $f"
    printf '%s\n' "$want" >build/tests/fclc_diag.want
    printf '%s\n' "$got" >build/tests/fclc_diag.got
    diff build/tests/fclc_diag.want build/tests/fclc_diag.got | head -20
    fail=$((fail + 1))
  fi
done
[ "${UPDATE:-0}" = 1 ] && { echo "rewrote $n goldens"; exit 0; }
echo "$((n - fail)) of $n diagnostic goldens match"
[ $fail -eq 0 ]
