#!/bin/sh
# --real float on the general path (issue 11).  A model outside the fast
# path compiled with --real float is fz_model_f data for runtime/fz_eval_f.c,
# the general evaluator in float (float libm, no double), and agrees with the
# double evaluator, the exact reference, within TOL = 1e-4 of the output's
# scale (tests/unit/be_agree.c: |a - b| <= TOL * max(1, |min|, |max|,
# |reference|); with --float-data the reference sees the inputs and the
# model's numbers rounded to float, as the float code holds them, so the
# figure is the float arithmetic's: a term edge at -0.001 is the same float
# in both, where a double edge would switch a rule on at an input the float
# one does not).
# 1. The generated code: this repository's general-path models compiled with
#    --real float (both back ends, strict flags) call fz_eval_f and agree.
# 2. The evaluator on every model of the shared corpus (when ../shared is
#    there), each FUNCTION_BLOCK, fast path or not: be_agree built with
#    BE_EVAL_F calls fz_eval_f on the model in float directly, one binary for
#    all (no compile per model).  300 random inputs plus every breakpoint,
#    corner, NaN and inf each.
# A model whose numbers lie beyond the floats is refused with a message,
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
# 1. generated code
for fb in tests/be/gauss.fcl:- tests/eval/dialect/jfl_andor.fcl:- tests/eval/dialect/jfl_functions.fcl:- \
    tests/eval/dialect/fl_function.fcl:-; do
  f=${fb%:*} b=${fb#*:} n=$((n + 1))
  opt=
  [ "$b" = - ] || opt="--block $b"
  # shellcheck disable=SC2086 # opt is meant to split
  if ! be_build $D/m$n "$f" $opt --real float >$D/m$n.log 2>&1; then
    echo "FAIL build: $f $opt"; grep -v 'warning:\|note:' $D/m$n.log | head -5; fail=1; continue
  fi
  [ "$(be_path $D/m$n/t.c)" = general ] || { echo "FAIL: $f $opt is not on the general path"; fail=1; }
  grep -q 'fz_eval_f(' $D/m$n/t.c || { echo "FAIL: $f $opt: the float general path does not call fz_eval_f"; fail=1; }
  # shellcheck disable=SC2086
  if out=$($D/m$n/agree "$f" $opt --random 1000 --tol $TOL --float-data 2>&1); then
    echo "ok (generated) $(echo "$out" | tail -n 1)"
  else
    echo "FAIL $f $opt"; echo "$out" | tail -n 8 | sed 's/^/  /'; fail=1
  fi
done
# 2. the evaluator on the corpus, one binary
$CC -std=c11 -O2 -DBE_REAL=float -DBE_EVAL_F -Iruntime -Ifclc -Itests/unit \
  ${TEST_LDFLAGS:-} -o $D/agree_f tests/unit/be_agree.c build/libfclc.a -lm || exit 1
be_models >$D/models.txt
while read -r f b; do
  opt=
  [ "$b" = - ] || opt="--block $b"
  tol=$TOL tag=ok
  for k in $KNOWN; do
    case "$f" in *"/fcl-corpus/${k%:*}") tol=${k#*:} tag="known (float, held to $tol)" ;; esac
  done
  # shellcheck disable=SC2086
  if out=$($D/agree_f "$f" $opt --random 300 --reps 1 --tol $tol --float-data 2>&1); then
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
echo "the float general path agrees with fz_eval within $TOL of the output scale"
be_done
