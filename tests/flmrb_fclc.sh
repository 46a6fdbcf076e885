#!/bin/sh
# flmrb_fclc: fclc accepts models/flmrb.fcl cleanly, and says so truthfully.
#  - `fclc check` exits 0 and prints no warning or error;
#  - `fclc info` reports 770 rules and full coverage of the input space;
#  - and, so that these checks can fail: a copy with the 8 rules of one cell
#    deleted draws a coverage warning from `check` and no "full coverage"
#    from `info`.
# Fails when build/fclc is missing (make check builds it).
cd "$(dirname "$0")/.." || exit 2
fcl=models/flmrb.fcl
fclc=${FCLC:-build/fclc}
tmp=${TMPDIR:-/tmp}/flmrb_fclc.$$
trap 'rm -f "$tmp".*' EXIT INT TERM
. tests/lib.sh
need_built $fclc
fail=0
bad() { echo "FAIL: $*"; fail=1; }

$fclc check $fcl >"$tmp.out" 2>&1; rc=$?
[ $rc -eq 0 ] || bad "fclc check $fcl exited $rc"
if grep -Eq 'warning|error' "$tmp.out"; then
  bad "fclc check $fcl printed diagnostics:"; head -n 20 "$tmp.out"
fi

$fclc info $fcl >"$tmp.info" 2>&1; rc=$?
[ $rc -eq 0 ] || bad "fclc info $fcl exited $rc"
grep -Eiq '(^|[^0-9])770 rules|rules[^0-9]*770([^0-9]|$)' "$tmp.info" ||
  bad "fclc info does not report 770 rules"
grep -Ei 'coverage' "$tmp.info" | grep -Eiq 'full|complete' ||
  bad "fclc info does not report full coverage"
[ $fail -eq 0 ] || { sed 's/^/    info: /' "$tmp.info" | head -n 40; }

# The same model without the 8 rules of one cell, {A3,A4} x {J5,J6} x {I3,I4},
# leaves that box of the input space (a in [-0.35,-0.27], jerk in
# [-0.9,-0.4], inclination in [-4,0]) with no rule firing: both commands must
# say so.  (Deleting a single rule leaves a hole only at its centre point, a
# set of measure zero that the cell analysis does not count.)
grep -Ev 'IF a IS A[34] AND jerk IS J[56] AND inclination IS I[34] ' $fcl >"$tmp.fcl"
$fclc check "$tmp.fcl" >"$tmp.out" 2>&1
grep 'warning' "$tmp.out" | grep -q 'no rule' ||
  bad "fclc check does not warn about the region a model without 8 rules leaves uncovered"
$fclc info "$tmp.fcl" >"$tmp.info" 2>&1
grep -Ei 'coverage' "$tmp.info" | grep -Eiq 'full|complete' &&
  bad "fclc info reports full coverage for a model with 8 rules deleted"
grep -Eiq '(^|[^0-9])762 rules|rules[^0-9]*762([^0-9]|$)' "$tmp.info" ||
  bad "fclc info does not report 762 rules for the model with 8 rules deleted"

[ $fail -eq 0 ] && echo "flmrb_fclc: check clean, info 770 rules and full coverage: ok"
exit $fail
