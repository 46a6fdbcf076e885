#!/bin/sh
# eval_memberships_outputs: `fclc eval --memberships` keeps the outputs
# (issue 12: it used to print the memberships instead of them).  The header
# is the inputs, the outputs, then every input term as var.term; the outputs
# are those of a plain eval, and on the FLmRB (strong partitions) each
# input's memberships sum to 1.
cd "$(dirname "$0")/.." || exit 2
fclc=${FCLC:-build/fclc}
T=build/tests/eval_memberships_outputs
rm -rf $T && mkdir -p $T
printf 'a jerk inclination\n-0.08 0.2 3\n-0.7 -3.5 -20\n0.05 3.5 20\n-0.3 1 -5\n' >$T/in.fld
"$fclc" eval models/flmrb.fcl $T/in.fld >$T/plain || exit 1
"$fclc" eval models/flmrb.fcl $T/in.fld --memberships >$T/mu || exit 1
fail=0
head -1 $T/mu | awk '{ if ($1 != "a" || $2 != "jerk" || $3 != "inclination" || $4 != "beta" || $5 != "a.A1" ||
                         $NF != "inclination.I7" || NF != 4 + 10 + 11 + 7) exit 1 }' ||
  { echo "FAIL: header: $(head -1 $T/mu)"; fail=1; }
cut -d' ' -f1-4 $T/mu | cmp -s - $T/plain || { echo "FAIL: the outputs differ from a plain eval:"; paste $T/mu $T/plain; fail=1; }
awk 'NR > 1 { a = j = i = 0
              for (k = 5; k <= 14; k++) a += $k; for (k = 15; k <= 25; k++) j += $k; for (k = 26; k <= 32; k++) i += $k
              if (a != 1 || j != 1 || i != 1) { print "FAIL: row " NR - 1 ": sums " a, j, i; bad = 1 } }
     END { exit bad }' $T/mu || fail=1
[ $fail -eq 0 ] && echo "outputs kept beside $(($(head -1 $T/mu | wc -w) - 4)) membership columns"
exit $fail
