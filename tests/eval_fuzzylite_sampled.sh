#!/bin/sh
# `fclc eval --centroid sampled:100` reproduces Debian's fuzzylite 6.0 (its
# FCL import defuzzifies with 100 midpoint samples) on the corpus's Mamdani
# COG examples, on the inputs of the hires references, to 1e-9 of each
# output's range.  fuzzylite's answers are made here by the fuzzylite binary
# (skip where it is not installed).  Examples fclc does not load are listed
# in tests/eval/hires.known and skipped here with the same reason.
. tests/eval/lib.sh
need_cmd fuzzylite
known=tests/eval/hires.known
fail=0 n=0
for fcl in $(cd $S/fuzzylite/examples/mamdani && find . -name '*.fcl' | sed 's|^\./||' | sort); do
  src=$S/fuzzylite/examples/mamdani/$fcl
  # COG examples only: every METHOD is COG
  if grep -i 'METHOD' "$src" | grep -qiv 'COG'; then echo "not COG: $fcl"; continue; fi
  base=$T/$(echo "$fcl" | tr / _)
  cut -d' ' -f1-"$(ninputs "$src")" $S/fuzzylite-hires/examples/mamdani/${fcl%.fcl}.fld >"$base.in"
  err=$(vs_fuzzylite "$src" "$base.in" "$base" --centroid sampled:100 2>"$base.figs")
  case $? in
  2) echo "FAIL $fcl: fuzzylite failed"; fail=1; continue ;;
  3) if [ -n "$(known "$fcl" noload $known)" ]; then echo "known $fcl: does not load"; continue; fi
     echo "FAIL $fcl: fclc eval failed:"; head -3 "$base.err"; fail=1; continue ;;
  esac
  n=$((n + 1))
  echo "$fcl: max error $err of the range: $(cat "$base.figs")"
  le "$err" 1e-9 || { echo "FAIL $fcl: $err > 1e-9"; fail=1; }
done
[ $n -gt 0 ] || { echo "no examples ran"; exit 1; }
exit $fail
