#!/bin/sh
# EV model unit tests: every equation of the paper's section 3 against
# hand-computed Table 2 values, energy books, closed forms, map, fuzz.
# Built by `make check` (TEST_BINS); run from the repository root.
[ -x build/ev_test ] || make -s build/ev_test || exit 1
exec build/ev_test
