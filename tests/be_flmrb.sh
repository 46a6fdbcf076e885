#!/bin/sh
# FLmRB compiled by both C back ends agrees with the reference evaluator:
# 10^5 random inputs plus every breakpoint, the range corners, NaN and inf
# (tests/unit/be_agree.c), in double (|d| <= 1e-12), in float (the bound
# below), and with --centroid sampled:100 against fz_eval's sampled mode.
# The generated C also builds with the strict flags under clang, takes the
# fast path, and is byte-identical when compiled twice.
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

be_build $D/sampled $M --centroid sampled:100
$D/sampled/agree $M --random 20000 --tol 1e-12 --centroid sampled:100

if command -v clang >/dev/null 2>&1; then
  for f in $D/double/t.c $D/double/u.c $D/float/t.c $D/float/u.c runtime/fz_table.c; do
    clang $STRICT -Iruntime -fsyntax-only $f
  done
  echo "clang: strict flags clean"
fi

# determinism: the same input and flags give the same bytes
mkdir -p $D/run1 $D/run2
for k in table unrolled; do
  for r in run1 run2; do
    $FCLC compile $M -o $D/$r/x.c --emit $k --real float
  done
  cmp $D/run1/x.c $D/run2/x.c
  cmp $D/run1/x.h $D/run2/x.h
done
echo "deterministic"
be_done
