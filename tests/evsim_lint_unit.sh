#!/bin/sh
# evsim_lint_unit: lint.c's fill finder (independent of the fill's share) and
# the accessory channel choice, on arrays with known answers.
[ -x build/lint_test ] || make -s build/lint_test || exit 1
exec build/lint_test
