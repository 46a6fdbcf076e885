#!/bin/sh
# fclc_info: golden `fclc info --rules` output.  Each tests/fclc/info/X.fcl
# must print exactly X.out (the canonical model: shapes and parameter order,
# estimated and clipped ranges, operators and their De Morgan partners,
# methods, defaults, rules, coverage).  UPDATE=1 rewrites the .out files.
cd "$(dirname "$0")/.." || exit 2
mkdir -p build/tests
fclc=${FCLC:-build/fclc}
fail=0 n=0
for f in tests/fclc/info/*.fcl; do
  n=$((n + 1))
  golden=${f%.fcl}.out
  if ! "$fclc" info --rules "$f" >build/tests/fclc_info.got 2>build/tests/fclc_info.err; then
    echo "FAIL $f: fclc info failed"; cat build/tests/fclc_info.err; fail=$((fail + 1)); continue
  fi
  if [ "${UPDATE:-0}" = 1 ]; then cp build/tests/fclc_info.got "$golden"; continue; fi
  if ! cmp -s "$golden" build/tests/fclc_info.got; then
    echo "FAIL $f:"; diff "$golden" build/tests/fclc_info.got | head -20; fail=$((fail + 1))
  fi
done
[ "${UPDATE:-0}" = 1 ] && { echo "rewrote $n goldens"; exit $fail; }
echo "$((n - fail)) of $n info goldens match"
[ $fail -eq 0 ]
