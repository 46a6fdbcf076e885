#!/bin/sh
# fcd_unit: the SUMO fcd-output reader on generated files: read back exactly,
# memory flat as the file grows, a file cut at 150 offsets loses no complete
# trip, a callback can stop the read and keep a trip's arrays
# (tests/unit/fcd_test.c).
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/fcd_test
exec build/fcd_test
