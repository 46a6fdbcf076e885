#!/bin/sh
# jFuzzyLogic's membership tables (jfuzzylogic/tests/junit_<shape>.txt:
# header "inVar poor good excellent", input and degrees times 100, rounded)
# against `fclc eval --memberships` on the matching .fcl: checks how the
# front end maps jFuzzyLogic's shape parameters (TRIAN, TRAPE, GAUSS, GBELL,
# SIGM, DSIGM, COSINE, point lists, singletons) onto the model's shapes.
# A degree passes when 100 * mu rounds to the table's integer (to 1e-9).
. tests/eval/lib.sh
J=$S/jfuzzylogic/tests
fail=0
for shape in triang trape gauss gbell sigmoid dsigm cosine piecewise_linear singletons; do
  tab=$J/junit_$shape.txt
  awk 'NR == 1 { print "inVar"; next } NF { printf "%.17g\n", $1 / 100 }' $tab >$T/$shape.in
  if ! build/fclc eval $J/junit_$shape.fcl $T/$shape.in --memberships --digits 17 \
       >$T/$shape.out 2>$T/$shape.err; then
    echo "FAIL $shape: fclc eval failed:"; head -3 $T/$shape.err; fail=1; continue
  fi
  bad=$(awk -v shape=$shape '
    NR == FNR { if (FNR == 1) for (j = 1; j <= NF; j++) h[j] = $j; else for (j = 2; j <= NF; j++) t[FNR, h[j]] = $j; next }
    FNR == 1 { for (j = 1; j <= NF; j++) c[j] = $j; next }
    { for (j = 2; j <= NF; j++) {
        if (c[j] !~ /^inVar\./) continue # the outputs, before the memberships
        name = c[j]; sub(/^inVar\./, "", name)
        if (!((FNR, name) in t)) { print shape ": no column " name; exit }
        d = 100 * $j - t[FNR, name]; if (d < 0) d = -d
        n++
        if (d > 0.5 + 1e-9) { bad++; if (bad <= 5) printf "%s row %d %s: 100 mu = %.6f, table %s\n", shape, FNR - 1, name, 100 * $j, t[FNR, name] }
      } }
    END { if (bad) print shape ": " bad " of " n " degrees differ" }' $tab $T/$shape.out)
  if [ -n "$bad" ]; then echo "FAIL"; echo "$bad"; fail=1
  else echo "$shape: $(($(wc -l <$T/$shape.in) - 1)) rows agree"; fi
done
exit $fail
