#!/bin/sh
# evsim_lint_unit: lint.c's fill finder (independent of the fill's share) and
# the accessory channel choice, on arrays with known answers.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/lint_test
exec build/lint_test
