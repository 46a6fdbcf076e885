#!/bin/sh
# evsim tune on synthetic logs made from a known FIS (evsim synth --fis,
# 1 A of current noise): the demo route at 10 Hz to tune on, at 4 Hz held
# out.  tests/evsim/tune/start.fcl is truth.fcl with every consequent B3.
#  1. From start.fcl tune recovers truth.fcl's consequents (at least 12 of
#     15; the others are rules the route hardly fires) and the held-out
#     error falls from over 100 A^2 to the noise (1 A^2); the output passes
#     fclc check, compiles, and evsim runs it; fclc diff against START
#     names exactly the rules its header lists; rules that fire on fewer
#     than --min-samples training samples (run --rule-stats counts them)
#     keep their text.
#  2. Early stopping: held out on a log made with START itself, no move
#     helps the held-out trips, so none is kept (after --patience moves)
#     and the model below the header is START's text byte for byte.
#  3. --terms: truth_terms.fcl has B4 and B5 at 0.76 and 0.97; from
#     truth.fcl (0.7 and 0.9) tune moves them within 0.03 of there.
#  4. Refusals: ACCU other than MAX, no --fis; nothing written, an
#     existing output kept.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
E=build/evsim F=build/fclc V=models/leaf2011.ini D=tests/evsim/tune O=build/tests/evsim_tune
need_built $E $F
rm -rf $O && mkdir -p $O
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }

sh examples/trips/gen_demo.sh 10 1 > $O/d10.csv && sh examples/trips/gen_demo.sh 4 1 > $O/d4.csv ||
  { echo "FAIL: gen_demo.sh"; exit 1; }
synth() { # fis seed route out
  $E synth --vehicle $V --fis $1 --effect none --noise-a 1 --seed $2 $3 -o $4 > /dev/null 2>&1 ||
    bad "synth $1 $3"
}
synth $D/truth.fcl 10 $O/d10.csv $O/t10.csv
synth $D/truth.fcl 4 $O/d4.csv $O/t4.csv
synth $D/start.fcl 7 $O/d4.csv $O/s4.csv
synth $D/truth_terms.fcl 10 $O/d10.csv $O/tt10.csv
synth $D/truth_terms.fcl 4 $O/d4.csv $O/tt4.csv
# held-out objective MSE before and after, from the stdout line
mses() { sed -n 's/^  held out current MSE on the objective.s samples \([0-9.]*\) -> \([0-9.]*\) A^2.*/\1 \2/p' "$1"; }
conseq() { sed -n 's/^[[:space:]]*RULE \([0-9]*\) :.* THEN beta IS \(B[0-9]\);.*/\1 \2/p' "$1"; }

# 1. recovery
$E tune --vehicle $V --fis $D/start.fcl $O/t10.csv --validate $O/t4.csv -o $O/out.fcl \
  > $O/out.txt 2> $O/out.err || { bad "tune (recovery) failed"; cat $O/out.err; }
set -- $(mses $O/out.txt)
awk -v a="$1" -v b="$2" 'BEGIN { exit !(a > 100 && b < 1.3) }' &&
  ok "held-out error $1 -> $2 A^2 (noise 1 A^2)" || bad "held-out error '$1' -> '$2'"
same=$(conseq $D/truth.fcl | while read -r n t; do conseq $O/out.fcl | grep -qx "$n $t" && echo $n; done | wc -l)
[ "$same" -ge 12 ] && ok "$same of 15 consequents are truth.fcl's" || bad "only $same of 15 consequents recovered"
$F check $O/out.fcl 2> $O/check.err && ! grep -q "error:" $O/check.err &&
  ok "fclc check: no error" || { bad "fclc check on the tuned model"; cat $O/check.err; }
$F compile -q $O/out.fcl -o $O/out.c && cc -std=c99 -c -I runtime $O/out.c -o $O/out.o &&
  ok "fclc compile and cc" || bad "the tuned model does not compile"
$E run --vehicle $V --fis $O/out.fcl $O/t4.csv > /dev/null 2>&1 && ok "evsim run --fis on it" ||
  bad "evsim run --fis on the tuned model"
listed=$(sed -n '/Rules changed/,/Every other/p' $O/out.fcl | grep -o '[0-9][0-9]* B[0-9]->B[0-9]' |
         cut -d' ' -f1 | sort -n | tr '\n' ' ')
diffed=$($F diff --structure $D/start.fcl $O/out.fcl | sed -n 's/^~ rule \([0-9]*\):.*/\1/p' |
         sort -n | tr '\n' ' ')
[ -n "$listed" ] && [ "$listed" = "$diffed" ] && ok "the header lists what fclc diff finds: $listed" ||
  bad "header lists '$listed', fclc diff finds '$diffed'"
$E run --vehicle $V --fis $D/start.fcl $O/t10.csv --rule-stats $O/stats.csv > /dev/null 2>&1 ||
  bad "run --rule-stats"
$E tune --vehicle $V --fis $D/start.fcl $O/t10.csv --validate $O/t4.csv --min-samples 200 \
  -o $O/rare.fcl > /dev/null 2>&1 || bad "tune --min-samples 200 failed"
rare=$(awk -F, 'NR > 1 && $4 < 200 { print $1 }' $O/stats.csv)
kept=yes
for r in $rare; do
  a=$(grep "RULE $r :" $D/start.fcl)
  grep -qxF "$a" $O/rare.fcl || kept=no
done
moved=$(grep -c "tuned: was" $O/rare.fcl)
[ -n "$rare" ] && [ $kept = yes ] && [ "$moved" -gt 0 ] &&
  ok "rules firing on fewer than 200 samples (--min-samples 200) keep their text:" $rare ||
  bad "rare rules ($rare) changed, or nothing moved ($moved)"

# 2. early stopping on held-out trips that say START is right
$E tune --vehicle $V --fis $D/start.fcl $O/t10.csv --validate $O/s4.csv --patience 3 \
  -o $O/stop.fcl > $O/stop.txt 2> /dev/null || bad "tune (early stopping) failed"
grep -q "0 of 3 moves kept (no better held-out error in --patience steps)" $O/stop.txt &&
  ok "held out on START's own log: $(sed -n 1p $O/stop.txt | sed 's/.*: //')" ||
  { bad "early stopping: $(sed -n 1p $O/stop.txt)"; }
sed -n '/^FUNCTION_BLOCK/,$p' $D/start.fcl > $O/start.body
sed -n '/^FUNCTION_BLOCK/,$p' $O/stop.fcl > $O/stop.body
cmp -s $O/start.body $O/stop.body && ok "and the model is START's text below the header" ||
  bad "early-stopped model differs from START"

# 3. output term centres
$E tune --vehicle $V --fis $D/truth.fcl $O/tt10.csv --validate $O/tt4.csv --terms -o $O/terms.fcl \
  > $O/terms.txt 2> /dev/null || bad "tune --terms failed"
b4=$(sed -n 's/^[[:space:]]*TERM B4 := ([^)]*) (\([0-9.]*\), 1).*/\1/p' $O/terms.fcl)
b5=$(sed -n 's/^[[:space:]]*TERM B5 := ([^)]*) (\([0-9.]*\), 1).*/\1/p' $O/terms.fcl)
awk -v a="$b4" -v b="$b5" 'BEGIN { d = a - 0.76; e = b - 0.97; exit !(d * d < 9e-4 && e * e < 9e-4) }' &&
  ok "--terms: B4 at $b4 (truth 0.76), B5 at $b5 (0.97)" || bad "--terms: B4 '$b4', B5 '$b5'"
# a strong partition still: term t is (c[t-1], 0) (c[t], 1) (c[t+1], 0), the ends shoulders
sed -n 's/^[[:space:]]*TERM B[0-9] := //p' $O/terms.fcl | tr -d '(),;' | awk '
  { n++; for (k = 1; k <= NF; k++) v[n, k] = $k; nf[n] = NF }
  END {
    for (t = 1; t <= n; t++) c[t] = v[t, 3]
    for (t = 2; t < n; t++) if (v[t, 1] != c[t - 1] || v[t, 5] != c[t + 1]) bad = 1
    if (v[1, 5] != c[2] || v[n, 1] != c[n - 1]) bad = 1
    exit bad }' && ok "--terms keeps a strong partition" ||
  bad "--terms: the output terms are no longer a strong partition"

# 4. refusals
echo keep > $O/kept.fcl
$E tune --vehicle $V --fis $D/accu_sum.fcl $O/t10.csv --validate $O/t4.csv -o $O/kept.fcl \
  > /dev/null 2> $O/accu.err
rc=$?
[ $rc -eq 1 ] && grep -q "error: tune needs ACCU : MAX" $O/accu.err && [ "$(cat $O/kept.fcl)" = keep ] &&
  ok "ACCU BSUM refused, the output kept" || bad "ACCU BSUM: exit $rc"
$E tune --vehicle $V $O/t10.csv -o $O/none.fcl > /dev/null 2>&1
rc=$?
[ $rc -eq 2 ] && [ ! -e $O/none.fcl ] && ok "no --fis: usage error" || bad "no --fis: exit $rc"
exit $fail
