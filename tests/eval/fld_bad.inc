# fld_bad.inc: sourced by tests/eval_fld.sh and eval_fld_edges.sh (after M,
# the model, and T, the scratch directory, are set).
# bad NAME FORMAT EXPECTED: printf FORMAT into T/NAME.fld and run fclc eval
# on it: exit 1, nothing on stdout, and EXPECTED as the first error line;
# a failure sets fail=1.
bad() {
  printf "$2" >$T/$1.fld
  build/fclc eval $M $T/$1.fld >$T/$1.out 2>$T/$1.err
  rc=$?
  first=$(grep -m1 'error:' $T/$1.err)
  if [ $rc -ne 1 ] || [ -s $T/$1.out ] || [ "$first" != "$3" ]; then
    echo "FAIL $1: exit $rc, stdout $(wc -c <$T/$1.out) bytes, got: $first"
    echo "   expected: $3"; fail=1
  else echo "ok   $1: $first"; fi
}
