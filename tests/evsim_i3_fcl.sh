#!/bin/sh
# models/bmw_i3.fcl, the FLmRB tuned by evsim tune on the shared i3 summer
# logs (its header has the command; README: evsim tune):
#  1. fclc check says nothing about it (exit 0, no diagnostic);
#  2. it compiles: both C back ends under -Wall -Wextra -Werror, and into
#     evsim itself with `make FLMRB=models/bmw_i3.fcl` (beside the usual
#     evsim: FIS_DIR and EVSIM_BIN), whose --regen fuzzy gives what --fis
#     models/bmw_i3.fcl gives at run time;
#  3. on a summer trip its tuning did not use (TripA14: not in the header's
#     training or held-out lists), its Table 3 braking current MSE (I < 0)
#     is lower than flmrb.fcl's;
#  4. on all twelve held-out summer trips (A13-A24,
#     examples/trips/tum_i3_heldout.sh), its median and mean Table 3 MSE
#     are lower than both flmrb.fcl's and --regen full's, and its median
#     |energy error| no larger than full's.  Skipped without ../shared,
#     after 1-2.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
E=build/evsim F=build/fclc M=models/bmw_i3.fcl O=build/tests/evsim_i3_fcl
need_built $E $F
rm -rf $O && mkdir -p $O
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }

# 1. fclc check
$F check $M > $O/check.out 2> $O/check.err
rc=$?
[ $rc -eq 0 ] && [ ! -s $O/check.err ] && ok "fclc check $M: exit 0, no diagnostic" ||
  { bad "fclc check $M: exit $rc"; cat $O/check.err; }
grep -q '^FUNCTION_BLOCK bmw_i3$' $M && grep -q 'Made with:' $M && grep -q 'evsim tune ' $M &&
  ok "FUNCTION_BLOCK bmw_i3, the tune command in its header" || bad "$M: block name or header"

# 2. compiles: the two C back ends, and into evsim
for k in table unrolled; do
  $F compile -q --emit $k $M -o $O/i3_$k.c &&
    cc -std=c99 -Wall -Wextra -Werror -I runtime -c $O/i3_$k.c -o $O/i3_$k.o ||
    bad "fclc compile --emit $k and cc"
done
[ -s $O/i3_table.o ] && [ -s $O/i3_unrolled.o ] && ok "fclc compile (table, unrolled) and cc -Werror"
make -s FLMRB=$M FIS_DIR=$O/fis EVSIM_BIN=$O/evsim $O/evsim > $O/make.out 2>&1 &&
  ok "make FLMRB=$M builds an evsim with it compiled in" ||
  { bad "make FLMRB=$M"; cat $O/make.out; }
[ $fail -eq 0 ] || exit 1

# 3. a held-out trip
D=../shared/data/tum-bmw-i3 T=TripA14
need_shared $D/$T.csv
if sed -n '1,/^\*)/p' $M | grep -q "$T\.csv"; then
  bad "$T is in $M's header: not held out"
  exit 1
fi
mse() { sed -n 's/^ *"current_mse_neg_a2": \([^,]*\),*$/\1/p' "$1"; }
run() { # out evsim args...
  o=$1 e=$2; shift 2
  $e run --vehicle models/bmw_i3.ini --format tum-i3 --json "$@" $D/$T.csv > $O/$o.json 2> $O/$o.err ||
    { bad "evsim run $* $T"; cat $O/$o.err; }
}
run i3 $E --fis $M
run flmrb $E --fis models/flmrb.fcl
run compiled $O/evsim --regen fuzzy
a=$(mse $O/i3.json) b=$(mse $O/flmrb.json) c=$(mse $O/compiled.json)
awk -v a="$a" -v b="$b" 'BEGIN { exit !(a != "" && b != "" && a + 0 < b + 0) }' &&
  ok "$T (held out): Table 3 MSE, I < 0: bmw_i3.fcl $a < flmrb.fcl $b A^2" ||
  bad "$T: bmw_i3.fcl '$a' is not below flmrb.fcl '$b' A^2"
awk -v a="$a" -v c="$c" 'BEGIN { d = a - c; exit !(c != "" && d * d <= 1e-18 * a * a) }' &&
  ok "compiled into evsim: $c A^2, as --fis" || bad "compiled into evsim '$c', --fis '$a'"
# 4. the held-out table: median and mean lines are "NAME | full flmrb MODEL | full flmrb MODEL"
sh examples/trips/tum_i3_heldout.sh > $O/heldout.txt 2>&1 || { bad "tum_i3_heldout.sh"; cat $O/heldout.txt; }
for row in median mean; do
  line=$(grep "^$row " $O/heldout.txt | tr -d '|')
  set -- $line
  awk -v f="$2" -v l="$3" -v m="$4" 'BEGIN { exit !(m + 0 < f + 0 && m + 0 < l + 0) }' &&
    ok "A13-A24 $row Table 3 MSE: bmw_i3.fcl $4 < full $2 and flmrb.fcl $3 A^2" ||
    bad "A13-A24 $row Table 3 MSE: bmw_i3.fcl '$4', full '$2', flmrb.fcl '$3' A^2"
  [ $row = median ] || continue
  awk -v f="$5" -v m="$7" 'BEGIN { exit !(m + 0 <= f + 0) }' &&
    ok "A13-A24 median |energy error|: bmw_i3.fcl $7 <= full $5 %" ||
    bad "A13-A24 median |energy error|: bmw_i3.fcl '$7' above full '$5' %"
done
exit $fail
