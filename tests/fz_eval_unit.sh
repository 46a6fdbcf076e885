#!/bin/sh
# Unit tests of the exact evaluator against hand-computed centroids
# (tests/unit/fz_eval_test.c, built by make as build/fz_eval_test).
exec build/fz_eval_test
