#!/bin/sh
# The generated FLmRB runs on Cortex-M4F (float, hardware FPU) and Cortex-M0
# (float and double in software) under qemu-system-arm and gives outputs
# bit-identical to the same C built for the host, on 2009 input vectors,
# for both C back ends (examples/firmware/build.sh --check; `make firmware`
# prints the flash and RAM table).  Skips without the ARM toolchain or QEMU.
command -v arm-none-eabi-gcc >/dev/null 2>&1 || { echo "arm-none-eabi-gcc is not installed"; exit 77; }
command -v qemu-system-arm >/dev/null 2>&1 || { echo "qemu-system-arm is not installed"; exit 77; }
[ -x build/fclc ] || { echo "no build/fclc: run make first"; exit 77; }
out=$(sh examples/firmware/build.sh --check 2>&1)
rc=$?
echo "$out"
[ $rc -eq 0 ] || exit 1
# all six runs, each bit-identical
[ "$(echo "$out" | grep -c 'bit-identical')" -eq 6 ]
