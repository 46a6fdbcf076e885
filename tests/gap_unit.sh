#!/bin/sh
# gap_unit: evsim gap's statistics (optimisers, Hessian, lag, autocorrelation
# time, block bootstrap, change points) on data with known answers, and the
# effect kernel: equal to ev_step at neutral effects, each effect acting as
# defined.  Built by `make check` (TEST_BINS); run from the repository root.
. tests/lib.sh
need_built build/gap_test
exec build/gap_test
