#!/bin/sh
# runtime/fz_eval.c is firmware-grade (issue 11): it compiles clean under
# the strict flags with gcc and clang, and it has no recursion and a small
# worst-case stack, computed over its call graph from gcc's
# -fcallgraph-info=su by tests/eval/stack.awk (every chain from every
# function, libm and compiler helpers not counted).  Before, quad recursed
# to depth 50 (~9.6 KB on Cortex-M0).  The bound asserted is 2560 bytes,
# on the host (gcc -O2) and, when arm-none-eabi-gcc is installed, on
# Cortex-M0 and M4F (-Os).  The worst chain ends in a FUNCTION term's
# value stack (FZ_FUNCTION_STACK doubles).
cd "$(dirname "$0")/.." || exit 2
T=build/tests/fz_eval_strict.d
rm -rf $T; mkdir -p $T
STRICT="-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Wfloat-equal
        -Wcast-qual -Wvla -Wundef -Wdouble-promotion -Werror"
BOUND=2560
fail=0 skip=
for cc in gcc clang; do
  if ! command -v $cc >/dev/null 2>&1; then skip="$skip $cc"; continue; fi
  if $cc $STRICT -Iruntime -c runtime/fz_eval.c -o $T/$cc.o 2>$T/$cc.err; then
    echo "ok   $cc: fz_eval.c compiles clean with the strict flags"
  else echo "FAIL $cc: strict flags"; head -20 $T/$cc.err; fail=1; fi
done
stack() { # name, compiler and flags...
  name=$1; shift
  (cd $T && "$@" -std=c99 -fcallgraph-info=su -I../../../runtime -c ../../../runtime/fz_eval.c -o $name.o) ||
    { echo "FAIL $name: does not compile"; fail=1; return; }
  if ! out=$(awk -f tests/eval/stack.awk $T/$name.ci); then
    echo "FAIL $name: recursion: $out"; fail=1; return
  fi
  bytes=$(echo "$out" | awk '/^worst/ { print $2 }')
  echo "$name: worst stack $bytes bytes: $(echo "$out" | sed -n 's/^worst [0-9]* //p')"
  [ "$bytes" -le $BOUND ] || { echo "FAIL $name: $bytes > $BOUND bytes"; fail=1; }
}
stack host-O2 gcc -O2
if command -v arm-none-eabi-gcc >/dev/null 2>&1; then
  stack cortex-m0-Os arm-none-eabi-gcc -mcpu=cortex-m0 -mthumb -Os
  stack cortex-m4f-Os arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os
else
  echo "note: no arm-none-eabi-gcc, Cortex-M stack not measured"
fi
[ $fail -eq 0 ] || exit 1
[ -z "$skip" ] || { echo "skip: not installed:$skip"; exit 77; }
exit 0
