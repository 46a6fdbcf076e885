#!/bin/sh
# The generated FLmRB runs on Cortex-M4F (float in hardware, double in
# software) and Cortex-M0 (float and double in software), in float, double
# and q16, for both C back ends, under qemu-system-arm, and gives outputs
# bit-identical to the same C built for the host on 2009 input vectors (q16
# 2008: no NaN); every image's worst stack is known (no recursion, no call
# through a register), and the q16 images hold no floating-point routine
# (examples/firmware/build.sh --check; `make firmware` prints the sizes,
# stack, cycles and MISRA table).  Skips without the ARM toolchain or QEMU.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_cmd arm-none-eabi-gcc qemu-system-arm
need_built build/fclc
out=$(sh examples/firmware/build.sh --check 2>&1)
rc=$?
echo "$out"
[ $rc -eq 0 ] || exit 1
# all twelve runs, each bit-identical, each with a stack figure
[ "$(echo "$out" | grep -c 'bit-identical')" -eq 12 ] || exit 1
! echo "$out" | grep -q 'stack unknown' || { echo "FAIL: a stack depth is unknown"; exit 1; }
# the general path (tests/be/gauss.fcl on fz_eval.c and fz_eval_f.c), M0
# and M4F: a flash and a stack figure each (and no soft double in the float
# image: build.sh fails otherwise)
[ "$(echo "$out" | grep -c '^m[04]f* \(double\|float\) general: flash [0-9]* B (fz_eval_*f*.o [0-9]* B), stack [0-9]')" -eq 4 ] ||
  { echo "FAIL: not four general-path lines with flash and stack"; exit 1; }
