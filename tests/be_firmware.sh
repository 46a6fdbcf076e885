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
