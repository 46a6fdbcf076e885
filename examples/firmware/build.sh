#!/bin/sh
# examples/firmware/build.sh: `make firmware`.  Compiles models/flmrb.fcl
# with both C back ends for Cortex-M4F (float, -mfpu=fpv4-sp-d16
# -mfloat-abi=hard) and Cortex-M0 (no FPU; float and double in software)
# with arm-none-eabi-gcc -Os, and prints the flash and RAM each takes: the
# image linked from flmrb_eval alone (--gc-sections keeps the eval function
# and all it reaches: tables, engine, libgcc's soft-float routines, memset),
# measured with arm-none-eabi-size.  Then runs run.c on 2009 input vectors
# under qemu-system-arm (mps2-an386 for the M4F, microbit for the M0) and
# compares every output bit for bit with the same generated C built for the
# host.  `--check` (tests/be_firmware.sh) skips the size table.
cd "$(dirname "$0")/../.." || exit 2
FCLC=build/fclc
D=build/firmware
F=examples/firmware
check=0
[ "$1" = --check ] && check=1
command -v arm-none-eabi-gcc >/dev/null 2>&1 || { echo "arm-none-eabi-gcc is not installed"; exit 77; }
[ -x $FCLC ] || { echo "no $FCLC: run make first"; exit 2; }
mkdir -p $D
STRICT="-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Werror"
# no fused multiply-add anywhere, so target and host round alike
COMMON="-Os $STRICT -ffunction-sections -fdata-sections -ffp-contract=off -Iruntime -I$F"
M4F="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard"
M0="-mcpu=cortex-m0 -mthumb -mfloat-abi=soft"

# variant: name, flags, --real, qemu machine (- for none)
variants="m4f:M4F:float:mps2-an386 m0:M0:float:microbit m0d:M0:double:microbit"
fail=0
[ $check = 1 ] || {
  echo "FLmRB (770 rules) on Cortex-M, arm-none-eabi-gcc -Os: flash and RAM of flmrb_eval and all it uses"
  echo
  echo "| target | --real | back end | flash (text+rodata) | RAM (data+bss) | QEMU vs host |"
  echo "|---|---|---|---:|---:|---|"
}
for v in $variants; do
  IFS=: read -r name flags real machine <<EOT
$v
EOT
  eval cpu=\$$flags
  for k in table unrolled; do
    o=$D/$name-$k
    mkdir -p $o
    $FCLC compile models/flmrb.fcl -o $o/flmrb.c --emit $k --real $real --prefix flmrb || exit 1
    srcs="$o/flmrb.c"
    [ $k = table ] && srcs="$srcs runtime/fz_table.c"
    # table: the engine without its speed-only closed forms (FZT_SMALL) and
    # without the walk for more than two overlapping terms (FLmRB has two)
    objs=
    for s in $srcs; do
      b=$o/$(basename $s .c).o
      arm-none-eabi-gcc $cpu $COMMON -DFZT_SMALL -DFZT_MAX_SEG=2 -c $s -o $b || exit 1
      objs="$objs $b"
    done
    # the model alone: everything flmrb_eval reaches
    arm-none-eabi-gcc $cpu -nostdlib -nostartfiles -Wl,--gc-sections -Wl,-e,flmrb_eval \
      -T $F/link.ld -o $o/model.elf $objs -lc_nano -lgcc || exit 1
    set -- $(arm-none-eabi-size $o/model.elf | awk 'NR == 2 { print $1, $2 + $3 }')
    text=$1 ram=$2
    # the vector runner, under QEMU, against the host
    arm-none-eabi-gcc $cpu $COMMON -DFW_REAL=$real -DFW_HEADER="\"flmrb.h\"" -I$o -c $F/run.c \
      -o $o/run.o || exit 1
    # the vector table mixes a stack address with handlers: not ISO C
    arm-none-eabi-gcc $cpu $COMMON -Wno-pedantic -c $F/startup.c -o $o/startup.o || exit 1
    arm-none-eabi-gcc $cpu -nostartfiles --specs=nano.specs -Wl,--gc-sections -T $F/link.ld \
      -o $o/run.elf $o/startup.o $o/run.o $objs -lc_nano -lgcc || exit 1
    ${CC:-cc} -O2 -ffp-contract=off -std=c99 -DFZT_SMALL -DFZT_MAX_SEG=2 -Iruntime -I$F -I$o -DFW_REAL=$real \
      -DFW_HEADER="\"flmrb.h\"" -o $o/host $F/run.c $F/host.c $srcs -lm || exit 1
    $o/host >$o/host.txt || exit 1
    result="not run (no qemu-system-arm)"
    if command -v qemu-system-arm >/dev/null 2>&1; then
      # QEMU writes the semihosting console to stderr; keep our lines only
      timeout 60 qemu-system-arm -M $machine -nographic -semihosting -kernel $o/run.elf \
        -monitor none -serial none >$o/qemu.log 2>&1
      rc=$?
      grep -E '^([0-9a-f]{4} [0-9a-f]+|end)$' $o/qemu.log >$o/qemu.txt
      if [ $rc = 0 ] && cmp -s $o/host.txt $o/qemu.txt; then
        result="bit-identical ($(grep -c . $o/qemu.txt) lines)"
      else
        result="DIFFERS (exit $rc, $(cmp $o/host.txt $o/qemu.txt 2>&1 | head -1))"
        fail=1
      fi
    fi
    if [ $check = 1 ]; then
      echo "$name $real $k: $result"
    else
      echo "| $name ($flags) | $real | $k | $text B | $ram B | $result |"
    fi
  done
done
exit $fail
