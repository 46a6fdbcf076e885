#!/bin/sh
# The weighted defuzzifiers (fuzzylite's WeightedAverage / WeightedSum,
# written COGS / WAVG / WSUM) against Debian's fuzzylite 6.0 binary on the
# corpus's Takagi-Sugeno and hybrid examples, on the inputs of their .fld
# files, to 1e-9 of each output's range (they involve no integral, so the
# centroid mode only matters for the Mamdani outputs of the hybrids, which
# run with fuzzylite's sampled:100).  Tsukamoto: fuzzylite 6.0 inverted
# Sigmoid, SShape/ZShape and Concave wrongly (fixed in 2024), so
# tsukamoto.fcl is checked against the fixed version's tsukamoto.fld
# instead.  Misses with a reason are in tests/eval/sugeno.known.
. tests/eval/lib.sh
need_cmd fuzzylite
known=tests/eval/sugeno.known
E=$S/fuzzylite/examples
fail=0 n=0
for fcl in $(cd $E && find takagi-sugeno hybrid -name '*.fcl' | sort); do
  src=$E/$fcl base=$T/$(echo "$fcl" | tr / _)
  cut -d' ' -f1-"$(ninputs "$src")" $E/${fcl%.fcl}.fld >"$base.in"
  err=$(vs_fuzzylite "$src" "$base.in" "$base" --centroid sampled:100 2>"$base.figs")
  rc=$?
  why=$(known "$fcl" miss $known)
  if [ $rc -eq 3 ] && [ -n "$(known "$fcl" noload $known)" ]; then
    echo "known $fcl: does not load: $(known "$fcl" noload $known)"; continue
  fi
  [ $rc -eq 0 ] || { echo "FAIL $fcl: $([ $rc -eq 2 ] && echo fuzzylite || echo fclc) failed"; head -3 "$base.err"; fail=1; continue; }
  n=$((n + 1))
  echo "$fcl: max error $err of the range: $(cat "$base.figs")"
  if le "$err" 1e-9; then [ -z "$why" ] || echo "note: $fcl is listed as a miss but agrees"
  elif [ -n "$why" ]; then echo "known miss $fcl: $why"
  else echo "FAIL $fcl: $err > 1e-9"; fail=1; fi
done
# Tsukamoto against the fixed fuzzylite's output (rows where a degree is 1
# give inf there and the range's end here: compared on the others)
src=$E/tsukamoto/tsukamoto.fcl
cut -d' ' -f1 $E/tsukamoto/tsukamoto.fld >$T/tsu.in
build/fclc eval "$src" $T/tsu.in --digits 17 >$T/tsu.out || exit 1
awk 'NR == FNR { if (FNR > 1 && $0 !~ /inf/) ok[FNR] = 1; next } FNR == 1 || ok[FNR]' \
  $E/tsukamoto/tsukamoto.fld $E/tsukamoto/tsukamoto.fld >$T/tsu.ref
awk 'NR == FNR { if (FNR > 1 && $0 !~ /inf/) ok[FNR] = 1; next } FNR == 1 || ok[FNR]' \
  $E/tsukamoto/tsukamoto.fld $T/tsu.out >$T/tsu.mine
res=$(awk -f tests/eval/fldcmp.awk -v cols="$(output_ranges "$src")" $T/tsu.mine $T/tsu.ref)
err=$(echo "$res" | max_err)
echo "tsukamoto.fcl vs the fixed fuzzylite ($(($(wc -l <$T/tsu.ref) - 1)) rows without inf): max error $err: $(echo "$res" | tr '\n' ';')"
le "$err" 1e-8 || { echo "FAIL tsukamoto: $err > 1e-8 (the reference has 9 decimals)"; fail=1; }
[ $n -gt 0 ] || { echo "no examples ran"; exit 1; }
exit $fail
