#!/bin/sh
# cli_hints: a misspelt command, option or vehicle key of either program
# names the one meant ("did you mean"), and a word near nothing does not
# get a guess.  (evsim's options per command: tests/evsim_help.sh.)
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/fclc build/evsim
F=build/fclc E=build/evsim M=models/flmrb.fcl
d=build/tests/cli_hints
rm -rf $d && mkdir -p $d
fail=0
hint() { # want command...
  want=$1; shift
  "$@" > /dev/null 2> $d/err
  rc=$?
  if [ $rc -ne 0 ] && grep -qF -- "$want" $d/err; then echo "ok   $*: $want"
  else echo "FAIL $*: exit $rc, no \"$want\""; cat $d/err; fail=1; fi
}
hint "unknown command 'compil'; did you mean 'compile'?" $F compil $M
hint "unknown command 'smplify'; did you mean 'simplify'?" $F smplify $M
hint "unknown option '--emti'; did you mean '--emit'?" $F compile $M --emti table -o $d/x.c
hint "unknown option '--behavour' for diff; did you mean '--behaviour'?" $F diff --behavour $M $M
hint "unknown option '--blok' for simplify; did you mean '--block'?" $F simplify --blok x $M -o $d/s.fcl
hint "unknown option '--dialetc' for check; did you mean '--dialect'?" $F check --dialetc iec $M
hint "unknown option '--digts' for eval; did you mean '--digits'?" $F eval $M --digts 3
hint "unknown command 'gpa'; did you mean 'gap'?" $E gpa
hint "unknown command 'fit-batery'; did you mean 'fit-battery'?" $E fit-batery
sed 's/^drag_coefficient/drag_coeficient/' models/leaf2011.ini > $d/typo.ini
cp models/leaf2011_motor.csv $d/
hint "unknown key 'drag_coeficient' in [vehicle]; did you mean 'drag_coefficient'?" \
  $E run --vehicle $d/typo.ini examples/trips/demo.csv
hint "--effects: unknown effect 'aux_lod'; did you mean 'aux_load'?" \
  $E gap --vehicle models/leaf2011.ini --effects aux_lod examples/trips/demo.csv
hint "--effect: unknown effect 'mas'; did you mean 'mass'?" \
  $E synth --vehicle models/leaf2011.ini --effect mas=3 examples/trips/demo.csv -o $d/s.csv
hint "unknown --format 'fastsm' (canonical, tum-i3, sumo-fcd or fastsim); did you mean 'fastsim'?" \
  $E run --vehicle models/leaf2011.ini --format fastsm examples/trips/demo.csv
# far from everything: no guess
$F zzzz $M > /dev/null 2> $d/far.err
grep -q "did you mean" $d/far.err && { echo "FAIL: fclc zzzz got a guess"; cat $d/far.err; fail=1; }
$E run --qqqq > /dev/null 2> $d/far.err
grep -q "did you mean" $d/far.err && { echo "FAIL: evsim run --qqqq got a guess"; cat $d/far.err; fail=1; }
[ $fail -eq 0 ] && echo "ok   no guess for a word near nothing"
exit $fail
