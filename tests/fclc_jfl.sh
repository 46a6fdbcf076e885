#!/bin/sh
# fclc_jfl: jFuzzyLogic's own membership tables (junit_<shape>.txt,
# on_line_variable_N.txt) reproduced through fclc_load and fz_membership,
# which checks how every jFuzzyLogic shape is read (tests/unit/fclc_jfl_test.c).
cd "$(dirname "$0")/.." || exit 2
dir=../shared/fcl-corpus/jfuzzylogic/tests
if [ ! -d "$dir" ]; then
  echo "skip: $dir is absent"
  exit 77
fi
exec build/fclc_jfl_test "$dir"
