#!/bin/sh
# The generated FLmRB runs on Cortex-M4F (float, hardware FPU) and Cortex-M0
# (float and double in software) under qemu-system-arm and gives outputs
# bit-identical to the same C built for the host, on 2009 input vectors,
# for both C back ends (examples/firmware/build.sh --check; `make firmware`
# prints the flash and RAM table).  Skips without the ARM toolchain or QEMU.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_cmd arm-none-eabi-gcc qemu-system-arm
need_built build/fclc
out=$(sh examples/firmware/build.sh --check 2>&1)
rc=$?
echo "$out"
[ $rc -eq 0 ] || exit 1
# all six runs, each bit-identical
[ "$(echo "$out" | grep -c 'bit-identical')" -eq 6 ]
