#!/bin/sh
# --emit fis writes a MATLAB/Octave .fis that Debian's fuzzylite imports
# (-if fis) as the same model: for FLmRB and every corpus model the .fis
# printer accepts, fuzzylite's outputs on the .fis equal its outputs on the
# --emit fuzzylite export of the same model on 300 random inputs (to 1e-9 of
# the output range; where no rule fires the .fis, which has no DEFAULT,
# gives nan), and it reads every rule.  (Octave's fuzzy-logic-toolkit
# would be the other reader; it is not installed by the CI script.)
. tests/be_lib.inc
be_need_fclc
need_cmd fuzzylite
be_workdir fis
n=0 fails=0 k=0
be_models flmrb >$D/models.txt
while read -r f b; do
  [ "$b" = - ] || continue # one FUNCTION_BLOCK per .fis
  k=$((k + 1))
  x=$D/m$k
  $FCLC compile "$f" --emit fis -o $x.fis 2>/dev/null || continue
  $FCLC compile "$f" --emit fuzzylite -o $x.fcl 2>/dev/null || continue
  n=$((n + 1))
  be_inputs $x.fcl $k 300 >$x.in.fld
  want=$(sed -n 's/^NumRules=//p' $x.fis)
  fuzzylite -i $x.fis -if fis -o $x.fll -of fll >/dev/null 2>&1
  got=$(grep -c '^  rule:' $x.fll 2>/dev/null)
  fuzzylite -i $x.fis -if fis -o $x.fis.fld -of fld -d $x.in.fld -decimals 12 >/dev/null 2>&1
  fuzzylite -i $x.fcl -if fcl -o $x.fcl.fld -of fld -d $x.in.fld -decimals 12 >/dev/null 2>&1
  # a .fis has no DEFAULT: where no rule fires it gives nan, the FCL export
  # its DEFAULT (counted, not a failure)
  set -- $(be_fldcmp 1e-9 $x.fcl $x.fis.fld $x.fcl.fld)
  if [ "$got" != "$want" ] || [ "$1" != 0 ] || [ "$4" -lt 300 ]; then
    echo "FAIL: $f: fuzzylite read $got of $want rules; $1 outputs differ (largest $3), $4 rows"
    fails=$((fails + 1))
  else
    note=
    [ "$2" = 0 ] || note="; $2 rows fire no rule (nan from the .fis, the DEFAULT from the FCL)"
    echo "ok: $f: $got rules, 300 rows, largest difference $3 of the range$note"
  fi
done <$D/models.txt
echo "$n models through .fis, $fails failures"
[ $fails -eq 0 ] && [ $n -gt 0 ] || exit 1
be_done
