#!/bin/sh
# evsim's line reader (LF, CR LF, CR, block edges, NUL bytes) against a
# reference splitter, and JSON numbers that round-trip
# (tests/unit/evsim_util_test.c).  Built by `make check` (TEST_BINS).
cd "$(dirname "$0")/.." || exit 2
[ -x build/evsim_util_test ] || make -s build/evsim_util_test || exit 1
exec build/evsim_util_test
