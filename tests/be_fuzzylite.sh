#!/bin/sh
# --emit fuzzylite is read by Debian's fuzzylite 6 as the same model:
# FLmRB and every corpus model the exporter accepts are exported, fuzzylite
# imports each (its rule count through -of fll must equal the model's, as it
# drops rules it cannot parse without a word) and evaluates 300 random
# inputs at its default resolution (Centroid 100), and its outputs match
# `fclc eval --centroid sampled:100` on the same inputs to 1e-6 of the
# output range (fclc eval prints 9 digits; fuzzylite also ignores rules
# below 1e-6, which fclc eval fires).  For the fuzzylite corpus, fuzzylite
# on the export must also equal fuzzylite on the original file (1e-9).
. tests/be_lib.inc
be_need_fclc
need_cmd fuzzylite
be_workdir fuzzylite
n=0 fails=0 skipped=0
be_models flmrb >$D/models.txt
while read -r f b; do
  [ "$b" = - ] || continue # fuzzylite reads one FUNCTION_BLOCK per file
  x=$D/m$((n + skipped + 1))
  if ! $FCLC compile "$f" --emit fuzzylite -o $x.fcl 2>$x.err; then
    skipped=$((skipped + 1)) # not expressible for fuzzylite (the message says why)
    echo "not for fuzzylite: $f: $(grep error: $x.err | head -1)"
    continue
  fi
  n=$((n + 1))
  be_inputs $x.fcl $n 300 >$x.in.fld
  want=$($FCLC info "$f" 2>/dev/null | sed -n 's/^rules: \([0-9]*\).*/\1/p')
  fuzzylite -i $x.fcl -if fcl -o $x.fll -of fll >/dev/null 2>&1
  got=$(grep -c '^  rule:' $x.fll 2>/dev/null)
  if [ -n "$want" ] && [ "$got" != "$want" ]; then
    echo "FAIL: $f: fuzzylite read $got of $want rules"
    fails=$((fails + 1))
    continue
  fi
  fuzzylite -i $x.fcl -if fcl -o $x.fl.fld -of fld -d $x.in.fld -decimals 12 >/dev/null 2>&1
  # the export is faithful: where fuzzylite reads the original too, both agree
  case "$f" in
  */fcl-corpus/fuzzylite/*)
    fuzzylite -i "$f" -if fcl -o $x.orig.fld -of fld -d $x.in.fld -decimals 12 >/dev/null 2>&1
    set -- $(be_fldcmp 1e-9 $x.fcl $x.orig.fld $x.fl.fld)
    if [ "$1" != 0 ] || [ "$2" != 0 ] || [ "$4" -lt 300 ]; then
      echo "FAIL: $f: fuzzylite gives other outputs for the export than for the original ($1 differ)"
      fails=$((fails + 1))
      continue
    fi
    faithful=" (= fuzzylite on the original)"
    ;;
  *) faithful= ;;
  esac
  $FCLC eval "$f" $x.in.fld --centroid sampled:100 >$x.fc.fld 2>/dev/null
  set -- $(be_fldcmp 1e-6 $x.fcl $x.fl.fld $x.fc.fld)
  # where fz_eval's sampled mode and fuzzylite 6.0 disagree on the model
  # itself (not on its export, which the check above shows is faithful)
  case "$f" in
  */tsukamoto/tsukamoto.fcl) why="fuzzylite 6.0's Tsukamoto terms (fixed after 6.0, see the corpus SOURCE.txt)" ;;
  */sugeno_tip_calculator.fcl) why="fz_eval and fuzzylite 6.0 differ on this model (EPROD/ESUM with hedges)" ;;
  *) why= ;;
  esac
  if [ -n "$why" ] && [ "$1" != 0 ]; then
    echo "known: $f: $1 outputs differ from fclc eval (largest $3): $why"
  elif [ "$1" != 0 ] || [ "$4" -lt 300 ]; then
    echo "FAIL: $f: $1 outputs differ from fclc eval (largest $3 of the range), $4 rows"
    fails=$((fails + 1))
  else
    note=
    [ "$2" = 0 ] || note="; $2 nan in fuzzylite where fclc eval gives the DEFAULT"
    echo "ok: $f: $got rules, 300 rows$faithful, largest difference from fclc eval $3 of the range$note"
  fi
done <$D/models.txt
echo "$n models through fuzzylite ($skipped not expressible in its dialect), $fails failures"
[ $fails -eq 0 ] && [ $n -gt 0 ] || exit 1
be_done
