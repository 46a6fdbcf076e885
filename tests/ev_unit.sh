#!/bin/sh
# EV model unit tests: every equation of the paper's section 3 against
# hand-computed Table 2 values, energy books, closed forms, map, fuzz.
# Built by `make check` (TEST_BINS); run from the repository root.
. tests/lib.sh
need_built build/ev_test
exec build/ev_test
