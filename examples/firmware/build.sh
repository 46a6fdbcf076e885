#!/bin/sh
# examples/firmware/build.sh: `make firmware`.  Compiles models/flmrb.fcl with
# both C back ends in float, double and q16 for Cortex-M4F (-mfpu=fpv4-sp-d16
# -mfloat-abi=hard: float in hardware, double in software) and Cortex-M0 (no
# FPU: float and double in software, q16 in integers) with arm-none-eabi-gcc
# -Os, and prints for each variant:
#   flash, RAM  the image linked from the eval function alone (--gc-sections
#               keeps it and all it reaches: tables, engine, libgcc's
#               soft-float routines, memset), by arm-none-eabi-size
#   stack       the deepest path of the call graph from the eval function,
#               frames from -fstack-usage (libgcc's and newlib's, compiled
#               without it, from their push/sub sp instructions): stack.awk
#   cycles      per evaluation, a model: the exact instruction stream QEMU ran
#               for 32 evaluations, priced by the Cortex-M0/M4 TRM timings
#               (cycles.awk says what it assumes); and the instruction count
#   QEMU        run.c's 2009 (q16: 2008) vectors under qemu-system-arm
#               (mps2-an386 for the M4F, microbit for the M0), every output
#               compared bit for bit with the same generated C on the host
# q16 images must hold no floating-point routine (nm: no __aeabi_f*, __aeabi_d*,
# no *sf*/*df* helper).  Then cppcheck's MISRA C:2012 addon (when installed)
# over the engine and the generated files: every rule it reports must be on
# the deviation list of examples/firmware/README.md.
# `--check` (tests/be_firmware.sh): no cycles, no MISRA, one line per variant.
cd "$(dirname "$0")/../.." || exit 2
FCLC=build/fclc
D=build/firmware
F=examples/firmware
check=0
[ "$1" = --check ] && check=1
command -v arm-none-eabi-gcc >/dev/null 2>&1 || { echo "arm-none-eabi-gcc is not installed"; exit 77; }
[ -x $FCLC ] || { echo "no $FCLC: run make first"; exit 2; }
mkdir -p $D
STRICT="-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wfloat-equal -Wcast-qual -Wvla -Wundef -Wdouble-promotion -Werror"
# no fused multiply-add anywhere, so target and host round alike
COMMON="-Os $STRICT -ffunction-sections -fdata-sections -ffp-contract=off -Iruntime -I$F"
# the engine's small configuration: no speed-only closed forms, no envelope
# walk for more than two overlapping terms (FLmRB has two)
SMALL="-DFZT_SMALL -DFZT_MAX_SEG=2"
M4F="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard"
M0="-mcpu=cortex-m0 -mthumb -mfloat-abi=soft"
qemu=
command -v qemu-system-arm >/dev/null 2>&1 && qemu=qemu-system-arm

# variant: name, flags, qemu machine, cycle model
targets="m4f:M4F:mps2-an386:m4 m0:M0:microbit:m0"
fail=0
[ $check = 1 ] || {
  echo "FLmRB (770 rules) on Cortex-M, arm-none-eabi-gcc 12 -Os: what the eval function takes"
  echo
  echo "| target | --real | back end | flash | RAM | stack | cycles/eval (model) | instructions/eval | QEMU vs host |"
  echo "|---|---|---|---:|---:|---:|---:|---:|---|"
}
for tg in $targets; do
  IFS=: read -r name flags machine model <<EOT
$tg
EOT
  eval cpu=\$$flags
  for real in float double q16; do
    case $real in double) tag=d ctype=double q= ;; float) tag=f ctype=float q= ;; q16) tag=q16 ctype=int32_t q=-DFW_Q16 ;; esac
    for k in table unrolled; do
      o=$D/$name-$real-$k
      rm -rf $o
      mkdir -p $o
      $FCLC compile -q models/flmrb.fcl -o $o/flmrb.c --emit $k --real $real --prefix flmrb || exit 1
      srcs="$o/flmrb.c"
      [ $k = table ] && srcs="$srcs runtime/fz_table_$tag.c"
      objs=
      for s in $srcs; do
        b=$o/$(basename $s .c).o
        arm-none-eabi-gcc $cpu $COMMON $SMALL -fstack-usage -c $s -o $b || exit 1
        objs="$objs $b"
      done
      entry=flmrb_${tag}_eval
      # the model alone: everything the eval function reaches
      arm-none-eabi-gcc $cpu -nostdlib -nostartfiles -Wl,--gc-sections -Wl,-e,$entry \
        -T $F/link.ld -o $o/model.elf $objs -lc_nano -lgcc || exit 1
      set -- $(arm-none-eabi-size $o/model.elf | awk 'NR == 2 { print $1, $2 + $3 }')
      text=$1 ram=$2
      arm-none-eabi-objdump -d --no-show-raw-insn $o/model.elf >$o/model.dis
      awk -f $F/stack.awk -v entry=$entry $o/*.su $o/model.dis >$o/stack.txt
      stack=$(awk '$1 == "stack" { print $2 }' $o/stack.txt)
      [ "$stack" = unknown ] && stack=
      [ -n "$stack" ] || { echo "FAIL: $o: $(cat $o/stack.txt)"; fail=1; }
      if [ $real = q16 ]; then
        # not a single floating-point routine in a q16 image
        flt=$(arm-none-eabi-nm $o/model.elf | awk '$3 ~ /^__aeabi_[fd]|[sd]f[23]$|^__(fix|float)/ { print $3 }' | tr '\n' ' ')
        if [ -n "$flt" ]; then
          echo "FAIL: the q16 image $o/model.elf holds floating point: $flt"
          fail=1
        fi
      fi
      # the vector runner, under QEMU, against the host
      def="-DFW_REAL=$ctype $q -DFW_STEM=flmrb_$tag -DFW_HEADER=\"flmrb.h\""
      arm-none-eabi-gcc $cpu $COMMON $def -I$o -c $F/run.c -o $o/run.o || exit 1
      # the vector table mixes a stack address with handlers: not ISO C
      arm-none-eabi-gcc $cpu $COMMON -Wno-pedantic -c $F/startup.c -o $o/startup.o || exit 1
      arm-none-eabi-gcc $cpu -nostartfiles --specs=nano.specs -Wl,--gc-sections -T $F/link.ld \
        -o $o/run.elf $o/startup.o $o/run.o $objs -lc_nano -lgcc || exit 1
      ${CC:-cc} -O2 -ffp-contract=off -std=c99 $SMALL -Iruntime -I$F -I$o $def \
        -o $o/host $F/run.c $F/host.c $srcs -lm || exit 1
      $o/host >$o/host.txt || exit 1
      result="not run (no qemu-system-arm)"
      if [ -n "$qemu" ]; then
        # QEMU writes the semihosting console to stderr; keep our lines only
        timeout 120 $qemu -M $machine -nographic -semihosting -kernel $o/run.elf \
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
        echo "$name $real $k: flash $text B, stack ${stack:-unknown} B, $result"
        continue
      fi
      cyc="-" ins="-"
      if [ -n "$qemu" ]; then
        # 32 evaluations, each between two calls of fw_mark, one instruction
        # per translation block so that the log has every one
        arm-none-eabi-gcc $cpu $COMMON $def -DFW_N=32 -DFW_MARK -I$o -c $F/run.c -o $o/cyc.o || exit 1
        arm-none-eabi-gcc $cpu -nostartfiles --specs=nano.specs -Wl,--gc-sections -T $F/link.ld \
          -o $o/cyc.elf $o/startup.o $o/cyc.o $objs -lc_nano -lgcc || exit 1
        arm-none-eabi-objdump -d --no-show-raw-insn $o/cyc.elf >$o/cyc.dis
        timeout 300 $qemu -M $machine -nographic -semihosting -kernel $o/cyc.elf -monitor none \
          -serial none -singlestep -d exec,nochain -D $o/trace.log >/dev/null 2>&1
        awk -f $F/cycles.awk -v cpu=$model -v skip=main $o/cyc.dis $o/trace.log >$o/cycles.txt
        rm -f $o/trace.log
        cyc=$(awk '$1 == "cycles" { printf "%.0f", $2 }' $o/cycles.txt)
        ins=$(awk '$1 == "insns" { printf "%.0f", $2 }' $o/cycles.txt)
      fi
      echo "| $name ($flags) | $real | $k | $text B | $ram B | $stack B | $cyc | $ins | $result |"
    done
  done
done
# the general path: a model outside the fast path (tests/be/gauss.fcl, one
# Gaussian term) as data for runtime/fz_eval.c (double) or fz_eval_f.c
# (--real float), with newlib's libm.  Flash and RAM as above; stack: the
# wrapper's frame (-fstack-usage: it holds the workspace) plus the
# evaluator's worst chain over its call graph (-fcallgraph-info=su and
# tests/eval/stack.awk, as tests/fz_eval_strict.sh measures it; libm's
# frames not counted), and, where stack.awk above can follow every call
# (not on M0, whose libm calls through registers), the whole chain with
# newlib's frames.  Not run under QEMU (newlib's libm and the host's round differently, so there
# is no bit-identical reference) and so no cycles.
for tg in $targets; do
  IFS=: read -r name flags machine model <<EOT
$tg
EOT
  eval cpu=\$$flags
  for real in double float; do
    case $real in double) tag=d ev=fz_eval ;; float) tag=f ev=fz_eval_f ;; esac
    o=$D/$name-$real-general
    rm -rf $o
    mkdir -p $o
    $FCLC compile -q tests/be/gauss.fcl -o $o/gauss.c --real $real --prefix gauss 2>/dev/null || exit 1
    objs=
    for s in $o/gauss.c runtime/$ev.c; do
      b=$o/$(basename $s .c).o
      (cd $o && arm-none-eabi-gcc $cpu $COMMON -I../../../runtime -fstack-usage -fcallgraph-info=su \
        -c ../../../$s -o $(basename $b)) || exit 1
      objs="$objs $b"
    done
    entry=gauss_${tag}_eval
    arm-none-eabi-gcc $cpu -nostdlib -nostartfiles -Wl,--gc-sections -Wl,-e,$entry \
      -T $F/link.ld -o $o/model.elf $objs -lm -lc_nano -lgcc || exit 1
    set -- $(arm-none-eabi-size $o/model.elf | awk 'NR == 2 { print $1, $2 + $3 }')
    text=$1 ram=$2
    arm-none-eabi-objdump -d --no-show-raw-insn $o/model.elf >$o/model.dis
    awk -f $F/stack.awk -v entry=$entry $o/*.su $o/model.dis >$o/stack.txt
    whole=$(awk '$1 == "stack" && $2 != "unknown" { print $2 }' $o/stack.txt)
    wrap=$(awk -F'\t' -v e=$entry '$1 ~ ":" e "$" { print $2 }' $o/gauss.su)
    if ! cg=$(awk -f tests/eval/stack.awk $o/$ev.ci); then
      echo "FAIL: $o: recursion in $ev.c: $cg"; fail=1
    fi
    cg=$(echo "$cg" | awk '/^worst/ { print $2 }')
    stack=
    [ -n "$wrap" ] && [ -n "$cg" ] && stack=$((wrap + cg))
    [ -n "$stack" ] || { echo "FAIL: $o: no stack figure (wrapper '$wrap', $ev '$cg')"; fail=1; }
    [ -n "$whole" ] && stack="$stack (with libm $whole)"
    ev_text=$(arm-none-eabi-size -A $o/$ev.o | awk '$1 ~ /^\.text/ { t += $2 } END { print t }')
    if [ $real = float ] && arm-none-eabi-nm $o/model.elf | grep -q ' __aeabi_d'; then
      echo "FAIL: the float general path $o/model.elf holds soft-double routines"
      fail=1
    fi
    if [ $check = 1 ]; then
      echo "$name $real general: flash $text B ($ev.o $ev_text B), stack ${stack:-unknown} B"
      continue
    fi
    echo "| $name ($flags) | $real | general: gauss.fcl, $ev.c ($ev_text B) | $text B | $ram B | ${stack:-unknown} B | - | - | not run (libm) |"
  done
done
[ $check = 1 ] && exit $fail

echo
echo "stack: the deepest call path (examples/firmware/stack.awk); cycles: a model of"
echo "zero-wait-state cores (examples/firmware/cycles.awk), not a measurement."
echo "general: tests/be/gauss.fcl (one Gaussian term) on the general evaluator, with"
echo "newlib's libm; the evaluator's own code in parentheses (its .text, -Os)."

# MISRA C:2012 (cppcheck's addon): the engine and the generated FLmRB
if ! command -v cppcheck >/dev/null 2>&1 || ! command -v python3 >/dev/null 2>&1; then
  echo
  echo "MISRA: cppcheck (with python3 for its misra addon) is not installed: skipped"
  exit $fail
fi
m=$D/misra
mkdir -p $m
for real in float q16; do
  for k in table unrolled; do
    $FCLC compile -q models/flmrb.fcl -o $m/$real-$k.c --emit $k --real $real --prefix fw_${real}_$k || exit 1
  done
done
cppcheck -q --addon=misra --std=c99 --platform=arm32-wchar_t4 -Iruntime -DFZT_MAX_SEG=2 \
  --template='{file}:{line}: {id}' runtime/fz_table_d.c runtime/fz_table_f.c runtime/fz_table_q16.c \
  $m/float-table.c $m/float-unrolled.c $m/q16-table.c $m/q16-unrolled.c 2>$m/findings.txt >/dev/null
# the rules the deviation list names: rows `| 12.1 | ...`
sed -n 's/^| *\([0-9][0-9]*\.[0-9][0-9]*\) *|.*/\1/p' $F/README.md | sort -u >$m/deviations.txt
echo
echo "MISRA C:2012, cppcheck $(cppcheck --version | sed 's/Cppcheck //') misra addon: runtime/fz_table_{d,f,q16}.c, FLmRB float and q16, table and unrolled"
echo
echo "| rule | findings | on the deviation list |"
echo "|---|---:|---|"
sed -n 's/.*misra-c2012-\([0-9.]*\).*/\1/p' $m/findings.txt | sort -t. -k1,1n -k2,2n | uniq -c |
  while read -r n rule; do
    if grep -qx "$rule" $m/deviations.txt; then
      echo "| $rule | $n | yes |"
    else
      echo "| $rule | $n | NO |"
    fi
  done | tee $m/table.txt
if grep -q '| NO |' $m/table.txt; then
  echo "FAIL: MISRA rules broken that examples/firmware/README.md does not list"
  fail=1
fi
echo "$(grep -c misra-c2012 $m/findings.txt) findings"
exit $fail
