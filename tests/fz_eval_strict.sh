#!/bin/sh
# runtime/fz_eval.c is firmware-grade (issue 11): it compiles clean under
# the strict flags with gcc and clang, and it has no recursion and a small
# worst-case stack, computed over its call graph from gcc's
# -fcallgraph-info=su by tests/eval/stack.awk (every chain from every
# function, libm and compiler helpers not counted).  Before, quad recursed
# to depth 50 (~9.6 KB on Cortex-M0).  The bound asserted is 2560 bytes,
# on the host (gcc -O2) and, when arm-none-eabi-gcc is installed, on
# Cortex-M0 and M4F (-Os).  The worst chain ends in a FUNCTION term's
# value stack (FZ_FUNCTION_STACK doubles).  The same for the float build,
# runtime/fz_eval_f.c (fz_eval.c with `real` float), which moreover has no
# double in it: it compiles with -Wdouble-promotion, and its Cortex-M4F
# object calls no soft-double helper (__aeabi_d*) and no double libm
# function (exp, ...: only the float ones, expf, ...).
cd "$(dirname "$0")/.." || exit 2
T=build/tests/fz_eval_strict.d
rm -rf $T; mkdir -p $T
STRICT="-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Wfloat-equal
        -Wcast-qual -Wvla -Wundef -Wdouble-promotion -Werror"
BOUND=2560
fail=0 skip=
for cc in gcc clang; do
  if ! command -v $cc >/dev/null 2>&1; then skip="$skip $cc"; continue; fi
  for src in fz_eval fz_eval_f; do
    if $cc $STRICT -Iruntime -c runtime/$src.c -o $T/$cc-$src.o 2>$T/$cc.err; then
      echo "ok   $cc: $src.c compiles clean with the strict flags"
    else echo "FAIL $cc: $src.c: strict flags"; head -20 $T/$cc.err; fail=1; fi
  done
done
stack() { # name, source, compiler and flags...
  name=$1 src=$2; shift 2
  (cd $T && "$@" -std=c99 -fcallgraph-info=su -I../../../runtime -c ../../../runtime/$src.c -o $name.o) ||
    { echo "FAIL $name: does not compile"; fail=1; return; }
  if ! out=$(awk -f tests/eval/stack.awk $T/$name.ci); then
    echo "FAIL $name: recursion: $out"; fail=1; return
  fi
  bytes=$(echo "$out" | awk '/^worst/ { print $2 }')
  echo "$name: worst stack $bytes bytes: $(echo "$out" | sed -n 's/^worst [0-9]* //p')"
  [ "$bytes" -le $BOUND ] || { echo "FAIL $name: $bytes > $BOUND bytes"; fail=1; }
}
M0="arm-none-eabi-gcc -mcpu=cortex-m0 -mthumb -Os"
M4F="arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os"
stack host-O2 fz_eval gcc -O2
stack host-O2-float fz_eval_f gcc -O2
if command -v arm-none-eabi-gcc >/dev/null 2>&1; then
  # shellcheck disable=SC2086 # the flags are meant to split
  stack cortex-m0-Os fz_eval $M0
  # shellcheck disable=SC2086
  stack cortex-m4f-Os fz_eval $M4F
  # shellcheck disable=SC2086
  stack cortex-m0-Os-float fz_eval_f $M0
  # shellcheck disable=SC2086
  stack cortex-m4f-Os-float fz_eval_f $M4F
  # no double in the float object: no soft-double helper, no double libm
  und=$(arm-none-eabi-nm -u $T/cortex-m4f-Os-float.o | awk '{ print $NF }')
  bad=$(echo "$und" | grep -E '^__aeabi_d|^(exp|log|log10|pow|sqrt|fabs|frexp|ldexp|fmax|sin|cos|tan|floor|ceil|round|fmod|atan2?|asin|acos|sinh|cosh|tanh)$')
  if [ -n "$bad" ]; then echo "FAIL cortex-m4f float: double in the object: $bad"; fail=1
  elif ! echo "$und" | grep -qx expf; then echo "FAIL cortex-m4f float: no expf: the check sees nothing"; fail=1
  else echo "ok   cortex-m4f float: no __aeabi_d* and no double libm; calls $(echo "$und" | grep -c 'f$') float libm functions"
  fi
else
  echo "note: no arm-none-eabi-gcc, Cortex-M stack not measured"
fi
[ $fail -eq 0 ] || exit 1
[ -z "$skip" ] || { echo "skip: not installed:$skip"; exit 77; }
exit 0
