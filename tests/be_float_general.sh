#!/bin/sh
# --real float on the general path (issue 11): a model outside the fast
# path compiled with --real float runs on runtime/fz_eval_f.c, the general
# evaluator in float (fz_model_f data, float libm), and agrees with the
# double evaluator, the exact reference, within TOL = 1e-4 of the output's
# scale (tests/unit/be_agree.c: |a - b| <= TOL * max(1, |min|, |max|,
# |reference|); the
# reference sees the inputs and, with --float-data, the model's numbers
# rounded to float as the float code holds them, so the figure is the float
# arithmetic's: a term edge at -0.001 is the same float in both, where a
# double edge would switch a rule on at an input the float one does not).
# Models:
# this repository's general-path test models and every general-path model
# of the shared corpus (when ../shared is there), each FUNCTION_BLOCK, 300
# random inputs plus every breakpoint, corner, NaN and inf (be_agree).  A
# model whose numbers lie beyond the floats is refused with a message,
# never written with inf in it.
# Known and stated (README), where float's 24 bits are not enough for the
# model's arithmetic, not a defect of the code (KNOWN: corpus file, the
# bound it is held to; the worst difference is printed):
# - fuzzylite's tsukamoto.fcl: Tsukamoto outputs over sigmoid terms invert
#   log(1/w - 1), ill-conditioned as w nears 0 or 1, and fuzzylite's 1e-6
#   test for w = 1 flips at float's resolution: 0.66 of the scale.
# - jFuzzyLogic's trust/MamdaniFewRules.fcl and SingletonFewRules.fcl: at
#   inputs where every rule fires below 1e-5, one through `AC IS NOT low`
#   with low's degree 1 - 6e-7: 1 - mu in float keeps one digit of it, and
#   the centroid of such weights moves by 7e-4 and 2.2e-3 of the scale.
# Every other model: within 1e-5 of the scale (worst 7.7e-6; this test).
. tests/be_lib.inc
be_need_fclc
be_workdir float_general
TOL=1e-4
KNOWN="fuzzylite/examples/tsukamoto/tsukamoto.fcl:1 jfuzzylogic/fcl/trust/MamdaniFewRules.fcl:1e-2
       jfuzzylogic/fcl/trust/SingletonFewRules.fcl:1e-2"
fail=0 n=0
{
  echo "tests/be/gauss.fcl -"
  echo "tests/eval/two_blocks.fcl first"
  echo "tests/eval/two_blocks.fcl second"
  for f in tests/eval/dialect/jfl_*.fcl; do echo "$f -"; done
  be_models
} >$D/models.txt
while read -r f b; do
  n=$((n + 1))
  opt=
  [ "$b" = - ] || opt="--block $b"
  # shellcheck disable=SC2086 # opt is meant to split
  $FCLC compile -q "$f" $opt -o $D/probe.c 2>/dev/null || continue
  [ "$(be_path $D/probe.c)" = general ] || continue
  # shellcheck disable=SC2086
  if ! be_build $D/m$n "$f" $opt --real float >$D/m$n.log 2>&1; then
    if grep -q 'cannot be honoured: .*beyond the floats' $D/m$n.log; then
      echo "refused (beyond the floats): $f $opt"; continue
    fi
    echo "FAIL build: $f $opt"; grep -v 'warning:\|note:' $D/m$n.log | head -5; fail=1; continue
  fi
  grep -q 'fz_eval_f(' $D/m$n/t.c || { echo "FAIL: $f $opt: the float general path does not call fz_eval_f"; fail=1; }
  # shellcheck disable=SC2086
  tol=$TOL tag=ok
  for k in $KNOWN; do
    case "$f" in *"/fcl-corpus/${k%:*}") tol=${k#*:} tag="known (float, held to $tol)" ;; esac
  done
  if out=$($D/m$n/agree "$f" $opt --random 300 --reps 1 --tol $tol --float-data 2>&1); then
    echo "$tag $(echo "$out" | tail -n 1)"
  else
    echo "FAIL $f $opt"; echo "$out" | tail -n 8 | sed 's/^/  /'; fail=1
  fi
done <$D/models.txt
# beyond the floats: an error naming it, no output file
rm -f $D/big.c $D/big.h
if $FCLC compile tests/eval/hang_gauss_1e160.fcl -o $D/big.c --real float 2>$D/big.err ||
   ! grep -q "error: --real float cannot be honoured: the range or DEFAULT of 'y'" $D/big.err ||
   [ -f $D/big.c ]; then
  echo "FAIL: a range of 1e160 under --real float: $(cat $D/big.err)"; fail=1
fi
[ $fail -eq 0 ] || exit 1
echo "float general path agrees with fz_eval within $TOL of the output scale"
be_done
