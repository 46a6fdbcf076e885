#!/bin/sh
# FLmRB compiled by both C back ends agrees with the reference evaluator:
# 10^5 random inputs plus every breakpoint, the range corners, NaN and inf
# (tests/unit/be_agree.c), in double (|d| <= 1e-12), in float (the bound
# below), in q16 fixed point (within 1e-4 of the exact beta at the input the
# Q16.16 value stands for: every breakpoint as Q16.16 holds it, and 10^5
# random points), and with --centroid sampled:100 against fz_eval's sampled
# mode.  The generated C (every precision, both back ends) and every file of
# the table engine also build with the strict flags under clang, FLmRB takes
# the fast path, and the output is byte-identical when compiled twice.
. tests/be_lib.inc
be_need_fclc
M=models/flmrb.fcl
be_workdir flmrb
set -e

be_build $D/double $M
[ "$(be_path $D/double/t.c)" = fast ] || { echo "table took the general path"; exit 1; }
[ "$(be_path $D/double/u.c)" = fast ] || { echo "unrolled took the general path"; exit 1; }
$D/double/agree $M --random 100000 --tol 1e-12

# float: both back ends compute in float; 2e-6 of the output range is about
# 17 ulp of float at 1 (see the README for how the bound was measured)
be_build $D/float $M --real float
$D/float/agree $M --random 100000 --tol 2e-6

# q16: integers only; beta's range is [0, 1], so 1e-4 is absolute
be_build $D/q16 $M --real q16
$D/q16/agree $M --random 100000 --tol 1e-4

be_build $D/sampled $M --centroid sampled:100
$D/sampled/agree $M --random 20000 --tol 1e-12 --centroid sampled:100

if command -v clang >/dev/null 2>&1; then
  for f in $D/double/t.c $D/double/u.c $D/float/t.c $D/float/u.c $D/q16/t.c $D/q16/u.c \
      runtime/fz_table_d.c runtime/fz_table_f.c runtime/fz_table_q16.c; do
    clang $STRICT -Iruntime -fsyntax-only $f
  done
  echo "clang: strict flags clean"
fi

# determinism: the same input and flags give the same bytes
mkdir -p $D/run1 $D/run2
for k in table unrolled; do
  for real in float q16; do
    for r in run1 run2; do
      $FCLC compile -q $M -o $D/$r/x.c --emit $k --real $real
    done
    cmp $D/run1/x.c $D/run2/x.c
    cmp $D/run1/x.h $D/run2/x.h
  done
done
echo "deterministic"
be_done
