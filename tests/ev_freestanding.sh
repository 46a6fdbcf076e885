#!/bin/sh
# The EV model stays firmware-ready: runtime/ev.c and the trip kernel
# runtime/ev_trip.c compile with
# -ffreestanding (host cc, and arm-none-eabi-gcc for a Cortex-M4 when it is
# installed), calls nothing but libm and the compiler's own helpers (no
# malloc, no stdio), and has no writable static data (no hidden state:
# .data and .bss are empty).
set -u
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
allowed='^(atan|sin|cos|sincos|sqrt|log|exp|fabs|fmin|fmax|memset|memcpy|__aeabi_[a-z0-9]+|ev_[a-z_]+)$'
fail=0

check() {  # check NAME CC NM SIZE FLAGS...
  name=$1 cc=$2 nm=$3 size=$4; shift 4
  for src in runtime/ev.c runtime/ev_trip.c; do
    obj=$tmp/$name.$(basename $src .c).o
    if ! "$cc" -std=c11 -Wall -Wextra -Wpedantic -Wdouble-promotion -Werror \
         -ffreestanding -O2 -Iruntime "$@" -c $src -o "$obj"; then
      echo "$name: $src does not compile freestanding"; fail=1; return
    fi
    bad=$("$nm" -u "$obj" | awk '{print $NF}' | grep -Ev "$allowed")
    if [ -n "$bad" ]; then
      echo "$name: $src calls outside libm and itself:" $bad; fail=1; return
    fi
    # Writable sections only: .data.rel.ro holds the const pointer tables of a
    # PIC host build and is read-only after relocation.
    rw=$("$size" -A "$obj" | awk '$1 ~ /^\.(data|bss)/ && $1 !~ /^\.data\.rel\.ro/ {n += $2} END {print n + 0}')
    if [ "$rw" != 0 ]; then
      echo "$name: $src has $rw bytes of writable static data"; fail=1; return
    fi
  done
  echo "$name: ok"
}

check host "${CC:-cc}" nm size
if command -v arm-none-eabi-gcc >/dev/null 2>&1; then
  check cortex-m4 arm-none-eabi-gcc arm-none-eabi-nm arm-none-eabi-size \
        -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
else
  echo "cortex-m4: skipped (no arm-none-eabi-gcc)"
fi
exit $fail
