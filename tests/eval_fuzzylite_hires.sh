#!/bin/sh
# Conformance of the exact evaluator: every Mamdani example of the fuzzylite
# corpus, evaluated by `fclc eval`, against the near-exact references of
# fcl-corpus/fuzzylite-hires (fuzzylite 6 at resolution 100000) on the same
# inputs, to 1e-6 of each output's range.
#
# --min-degree 1e-6: fuzzylite fires no rule below 1e-6, and on the tipper
# and tank examples such a rule (a Gaussian tail of 5e-7) moves the exact
# centroid by 1.3e-6 of the range.  With the threshold, what is left is the
# references' own sampling error.  Examples that cannot meet 1e-6 for a
# reason we can state are listed, with their tolerance and the reason, in
# tests/eval/hires.known; any unlisted miss fails.  The figures go to the log.
. tests/eval/lib.sh
known=tests/eval/hires.known
fail=0 n=0
for fcl in $(cd $S/fuzzylite/examples/mamdani && find . -name '*.fcl' | sed 's|^\./||' | sort); do
  ref=$S/fuzzylite-hires/examples/mamdani/${fcl%.fcl}.fld
  [ -f "$ref" ] || { echo "FAIL $fcl: no reference $ref"; fail=1; continue; }
  n=$((n + 1))
  out=$T/$(echo "$fcl" | tr / _).fld
  if ! build/fclc eval $S/fuzzylite/examples/mamdani/$fcl "$ref" --digits 17 \
       --min-degree 1e-6 >"$out" 2>"$out.err"; then
    why=$(awk -v f="$fcl" '$1 == f && $2 == "noload" { $1 = $2 = ""; print; exit }' $known)
    if [ -n "$why" ]; then echo "known $fcl: does not load:$why"
    else echo "FAIL $fcl: fclc eval failed:"; head -3 "$out.err"; fail=1; fi
    continue
  fi
  tol=$(awk -v f="$fcl" '$1 == f && $2 != "noload" { print $2; exit }' $known)
  res=$(awk -f tests/eval/fldcmp.awk -v cols="$(output_ranges $S/fuzzylite/examples/mamdani/$fcl)" \
        "$out" "$ref")
  err=$(echo "$res" | max_err)
  echo "$fcl: max error $err of the range (tolerance ${tol:-1e-6}): $(echo "$res" | tr '\n' ';')"
  if ! le "$err" "${tol:-1e-6}"; then echo "FAIL $fcl: $err > ${tol:-1e-6}"; fail=1
  elif [ -n "$tol" ] && le "$err" 1e-6; then echo "note: $fcl is listed in $known but meets 1e-6"; fi
done
[ $n -gt 0 ] || { echo "no examples found"; exit 1; }
exit $fail
