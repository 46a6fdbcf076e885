#!/bin/sh
# out_all_or_nothing (issue 15 #11): all outputs of one command land together
# or not at all, and files land only after standard output was written:
#   compile_dir_c      fclc compile -o D.c with D.c a directory: exit 1, no D.h
#   compile_dir_h      ... with D.h a directory: exit 1, no D.c
#   compile_stdout_full  fclc compile --emit fcl -o - >/dev/full: exit 1
#   run_stdout_full    evsim run -o f.csv >/dev/full: exit 1, no f.csv, and an
#                      existing f.csv is left as it was
#   fit_stdout_full    evsim fit-battery -o b.ini >/dev/full: the same
#   gap_stdout_full    evsim gap --json j --report r >/dev/full: neither lands
#   gap_json_bad       gap --json onto a directory: the report does not land
#   gap_report_bad     gap --report onto a file: the JSON does not land
# and no temporary is left behind.
cd "$(dirname "$0")/.." || exit 2
. tests/out_lib.inc
[ -w /dev/full ] || { echo "FAIL: /dev/full is not writable here"; exit 1; }
d=$D/w
mkdir -p $d

mkdir $d/D.c
w_compile_c $d/D.c 2>$d/err
rc=$?
if [ $rc -eq 1 ] && [ ! -e $d/D.h ] && grep -q "is a directory" $d/err; then ok "compile_dir_c"
else bad "compile_dir_c: exit $rc, D.h: $(ls $d)"; cat $d/err; fi
mkdir $d/E.h
w_compile_c $d/E.c 2>$d/err
rc=$?
if [ $rc -eq 1 ] && [ ! -e $d/E.c ] && grep -q "is a directory" $d/err; then ok "compile_dir_h"
else bad "compile_dir_h: exit $rc"; cat $d/err; fi
w_compile - >/dev/full 2>$d/err
rc=$?
if [ $rc -eq 1 ] && grep -q "standard output" $d/err; then ok "compile_stdout_full"
else bad "compile_stdout_full: exit $rc"; cat $d/err; fi

for w in run fit; do
  w_$w $d/$w.out >/dev/full 2>$d/err
  rc=$?
  if [ $rc -eq 1 ] && [ ! -e $d/$w.out ] && grep -q "standard output" $d/err; then ok "${w}_stdout_full"
  else bad "${w}_stdout_full: exit $rc, file left: $([ -e $d/$w.out ] && echo yes || echo no)"; cat $d/err; fi
  echo keep >$d/$w.keep
  w_$w $d/$w.keep >/dev/full 2>/dev/null
  [ "$(cat $d/$w.keep)" = keep ] && ok "${w}_stdout_full existing file kept" ||
    bad "${w}_stdout_full replaced an existing file"
done

# gap --report needs gnuplot; what ran above is not turned into a skip
[ $fail -eq 0 ] || exit 1
need_cmd gnuplot
w_gap_json $d/g.json --report $d/rep >/dev/full 2>$d/err
rc=$?
if [ $rc -eq 1 ] && [ ! -e $d/g.json ] && [ ! -e $d/rep ]; then ok "gap_stdout_full"
else bad "gap_stdout_full: exit $rc: $(ls $d)"; cat $d/err; fi
mkdir $d/jdir
w_gap_json $d/jdir --report $d/rep2 --quiet 2>$d/err
rc=$?
if [ $rc -eq 1 ] && [ ! -e $d/rep2 ] && [ -z "$(ls $d/jdir)" ]; then ok "gap_json_bad"
else bad "gap_json_bad: exit $rc: $(ls $d)"; cat $d/err; fi
echo file >$d/rfile
w_gap_json $d/g2.json --report $d/rfile --quiet 2>$d/err
rc=$?
if [ $rc -eq 1 ] && [ ! -e $d/g2.json ] && [ "$(cat $d/rfile)" = file ]; then ok "gap_report_bad"
else bad "gap_report_bad: exit $rc: $(ls $d)"; cat $d/err; fi
# and the good case lands both
if w_gap_json $d/g3.json --report $d/rep3 --quiet 2>$d/err && [ -s $d/g3.json ] &&
   [ -s $d/rep3/index.html ]; then ok "gap both land"
else bad "gap both land"; cat $d/err; fi
no_temps $d || bad "temporaries left: $(ls -a $d | grep '\.tmp' | tr '\n' ' ')"
exit $fail
