#!/bin/sh
# gap_screen_nparam (issue 15 #5): gap's screen looked at two-parameter
# effects through a pointer to ONE double, so aux_temperature read its
# warm-up parameter from the stack (AddressSanitizer: stack-buffer-overflow
# in fit_fn).  The case that showed it: a log with an injected rolling
# resistance, where aux_temperature is screened after a selection.  Under
# `make check SAN=1` the overflow aborts gap; in any build the run must
# select the injected effect (or its collinear partner) and report
# aux_temperature with both of its parameters.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
d=build/tests/gap_screen_nparam
rm -rf $d && mkdir -p $d
gap_base_trip $d/base.csv || { echo "skip: no base trip"; exit 77; }
$GAP_EVSIM synth --vehicle $GAP_VEH --effect rolling_resistance=1.3 --noise-a 2 --noise-v 0.3 \
  --seed 7 $d/base.csv -o $d/log.csv || { echo "FAIL: synth"; exit 1; }
$GAP_EVSIM gap --vehicle $GAP_VEH $d/log.csv --json $d/gap.json --quiet 2> $d/err.txt
rc=$?
if [ $rc -ne 0 ]; then echo "FAIL: gap exit $rc"; head -n 20 $d/err.txt; exit 1; fi
fail=0
sel=$(gap_selected $d/gap.json | tr '\n' ' ')
case " $sel " in *" rolling_resistance "*|*" grade_offset "*) echo "ok   selected: $sel" ;;
  *) echo "FAIL: selected [$sel]"; fail=1 ;; esac
l=$(gap_effect_line $d/gap.json aux_temperature)
w=$(gap_param "$l" w_per_degc) u=$(gap_param "$l" warmup_w_per_degc)
if [ -n "$w" ] && [ -n "$u" ] && [ "$w" != null ] && [ "$u" != null ]; then
  echo "ok   aux_temperature: w_per_degc $w, warmup_w_per_degc $u"
else
  echo "FAIL: aux_temperature params '$w' '$u'"; fail=1
fi
if nm $GAP_EVSIM 2>/dev/null | grep -q __asan_init; then
  echo "ok   (instrumented build: no stack overflow reported)"
fi
exit $fail
