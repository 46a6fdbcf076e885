#!/bin/sh
# The dialect reaches generated code: models read with --dialect jfuzzylogic
# or fuzzylite, compiled by both C back ends with that dialect, agree with
# `fclc eval` under the same dialect (tests/unit/be_agree.c: the reference
# evaluator on the same model, |d| <= 1e-12 of the output's scale), exactly
# and at the peer's sampling (jFuzzyLogic sampled:1000:left with its x +=
# step arithmetic, fuzzylite sampled:100 with its 1e-6 firing threshold;
# the corpus files at the peer's sampling only).
# Models: every tests/eval/dialect file, and the corpus files that only read
# as their peer means them (chained rules, formulas, repeated term names,
# hedges carried on, jFuzzyLogic's drift and COGF).  A few hundred random
# inputs each, besides every breakpoint, corner, NaN and inf.
. tests/be_lib.inc
be_need_fclc
be_workdir dialect
C=../shared/fcl-corpus
{
  for f in tests/eval/dialect/jfl_*.fcl; do echo "$f jfuzzylogic"; done
  for f in tests/eval/dialect/fl_*.fcl; do echo "$f fuzzylite"; done
  if [ -d $C ]; then
    for f in jfuzzylogic/tests/junit_functions.fcl jfuzzylogic/tests/junit_shashankrao.fcl \
             jfuzzylogic/fcl/QoS/TSQoSFewRules.fcl jfuzzylogic/fcl/tipper.fcl; do
      echo "$C/$f jfuzzylogic sampled"
    done
    for f in mamdani/Laundry.fcl mamdani/SimpleDimmerChained.fcl mamdani/SimpleDimmerInverse.fcl \
             takagi-sugeno/approximation.fcl takagi-sugeno/matlab/juggler.fcl \
             takagi-sugeno/octave/sugeno_tip_calculator.fcl tsukamoto/tsukamoto.fcl; do
      echo "$C/fuzzylite/examples/$f fuzzylite sampled"
    done
  fi
} >$D/models.txt
n=0 fails=0 fast=0
while read -r f d only; do
  case $d in jfuzzylogic) samp=sampled:1000:left ;; *) samp=sampled:100 ;; esac
  modes="exact $samp"
  [ "$only" = sampled ] && modes=$samp
  for c in $modes; do
    n=$((n + 1))
    dir=$D/m$n
    co=
    [ $c = exact ] || co="--centroid $c"
    if ! be_build $dir "$f" --dialect $d $co >$dir.log 2>&1; then
      echo "FAIL build: $f --dialect $d $co"; grep -v 'warning:\|note:' $dir.log | head -10; fails=$((fails + 1)); continue
    fi
    path=$(be_path $dir/t.c)
    [ $path = fast ] && fast=$((fast + 1))
    if out=$($dir/agree "$f" --dialect $d $co --random 300 --reps 1 2>&1); then
      echo "ok ($path) $f --dialect $d $co: $(echo "$out" | tail -n 1)"
    else
      echo "FAIL ($path) $f --dialect $d $co"; echo "$out" | tail -n 8 | sed 's/^/  /'; fails=$((fails + 1))
    fi
  done
done <$D/models.txt
echo "$n builds under a dialect, $fast on the fast path, $fails failures"
[ $fails -eq 0 ] && [ $n -gt 0 ] || exit 1
be_done
