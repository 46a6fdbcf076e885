#!/bin/sh
# An empty FUNCTION_BLOCK (issue 15, item 14): `fclc compile` used to exit 0
# with C that does not compile (empty initialisers, zero-size arrays).  Now
# every back end refuses it with a message and writes nothing; `check` warns
# (tests/fclc/diag/empty_fblock.fcl).  A block with variables but no outputs
# still compiles, to C that builds.
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
T=build/tests/fclc_empty_fblock.d
rm -rf $T; mkdir -p $T
M=tests/fclc/diag/empty_fblock.fcl
fail=0
for e in table unrolled fcl fuzzylite fis; do
  build/fclc compile $M --block nothing --emit $e -o $T/out.$e.c >$T/$e.out 2>$T/$e.err
  rc=$?
  if [ $rc -ne 1 ] || ! grep -q "error: FUNCTION_BLOCK 'nothing' in '$M' is empty: there is nothing to compile" $T/$e.err ||
     [ -n "$(ls $T | grep "^out\.")" ]; then
    echo "FAIL --emit $e: exit $rc, files: $(ls $T | grep "^out\." | tr '\n' ' ')"; cat $T/$e.err; fail=1
  else echo "ok   --emit $e refuses the empty block"; fi
done
cc=${CC:-cc}
if build/fclc compile $M --block inputs_only -o $T/inputs.c 2>$T/in.err &&
   $cc -std=c99 -Wall -Wpedantic -Werror -Iruntime -c $T/inputs.c -o $T/inputs.o; then
  echo "ok   a block without outputs compiles to C that builds"
else echo "FAIL inputs_only"; cat $T/in.err; fail=1; fi
exit $fail
