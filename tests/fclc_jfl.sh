#!/bin/sh
# fclc_jfl: jFuzzyLogic's own membership tables (junit_<shape>.txt,
# on_line_variable_N.txt) reproduced through fclc_load and fz_membership,
# which checks how every jFuzzyLogic shape is read (tests/unit/fclc_jfl_test.c).
cd "$(dirname "$0")/.." || exit 2
dir=../shared/fcl-corpus/jfuzzylogic/tests
. tests/lib.sh
need_shared "$dir"
need_built build/fclc_jfl_test
exec build/fclc_jfl_test "$dir"
