#!/bin/sh
# The smoothing differentiator and grade-from-elevation of evsim/signal.c
# on analytic profiles (tolerances stated in tests/unit/evsim_signal_test.c).
cd "$(dirname "$0")/.." || exit 2
exec build/evsim_signal_test
