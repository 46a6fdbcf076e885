#!/bin/sh
# evsim_cr_endings (issue 15 #1): a trip log with CR-only line endings
# ("CSV (Macintosh)") crashed run, compare, gap and fit-battery.  The same
# log with LF, CR LF and CR endings must give byte-identical outputs, and an
# error in it must name the right line whatever the endings.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim V=tests/evsim/car.ini O=build/tests/evsim_cr_endings
rm -rf $O && mkdir -p $O
fail=0
# 3 minutes at 1 Hz with measured current, voltage and SOC
awk 'BEGIN { print "time_s,speed_kmh,grade_pct,current_a,voltage_v,soc_pct"
  for (t = 0; t <= 180; t++) { v = 40 * sin(3.14159 * (t % 60) / 60)
    printf "%d,%.2f,0,%.2f,%.2f,%.3f\n", t, v, 20 * sin(t / 9) + 5, 360 - 0.1 * sin(t / 9), 80 - t / 200 } }' > $O/lf.csv
sed 's/$/\r/' $O/lf.csv > $O/crlf.csv
tr '\n' '\r' < $O/lf.csv > $O/cr.csv
for f in lf crlf cr; do
  $E run --vehicle $V $O/$f.csv -o $O/$f.out > $O/$f.txt 2> $O/$f.err
  rc=$?
  [ $rc -eq 0 ] || { echo "FAIL run on $f endings: exit $rc"; cat $O/$f.err; fail=1; }
  $E compare --vehicle $V $O/$f.csv > $O/$f.cmp 2>> $O/$f.err || { echo "FAIL compare on $f"; fail=1; }
  $E gap --vehicle $V $O/$f.csv --json $O/$f.json --quiet 2>> $O/$f.err || { echo "FAIL gap on $f"; fail=1; }
  $E fit-battery $O/$f.csv -o $O/$f.ini --capacity 65 > $O/$f.fit 2>> $O/$f.err
  rc=$?
  # the log is too small for a good fit: an error is fine, a crash is not
  [ $rc -le 2 ] || { echo "FAIL fit-battery on $f: exit $rc"; fail=1; }
  sed "s|$O/$f.csv|LOG|g" $O/$f.txt > $O/$f.body
  sed "s|$O/$f.csv|LOG|g" $O/$f.json > $O/$f.gap
done
for f in crlf cr; do
  for x in out body gap; do
    if [ -e $O/lf.$x ] && cmp -s $O/lf.$x $O/$f.$x; then :; else
      echo "FAIL: $f endings give another $x than LF"; fail=1
    fi
  done
done
[ $fail -eq 0 ] && echo "ok   LF, CR LF and CR logs give identical run, compare and gap outputs"
# line numbers: a bad field on line 5, with each kind of ending
for f in lf crlf cr; do
  awk 'NR == 5 { sub(/,0,/, ",x,") } { print }' $O/lf.csv > $O/bad_lf.csv
  case $f in
    lf) cp $O/bad_lf.csv $O/bad.csv ;;
    crlf) sed 's/$/\r/' $O/bad_lf.csv > $O/bad.csv ;;
    cr) tr '\n' '\r' < $O/bad_lf.csv > $O/bad.csv ;;
  esac
  $E run --vehicle $V $O/bad.csv > /dev/null 2> $O/bad.err
  rc=$?
  if [ $rc -eq 1 ] && grep -q "^$O/bad.csv:5:8: error: column 'grade_pct' is not a number: 'x'" $O/bad.err; then
    echo "ok   $f: $(cat $O/bad.err)"
  else
    echo "FAIL $f: exit $rc, expected line 5, column 8:"; cat $O/bad.err; fail=1
  fi
done
# the reproducer of the issue
printf 'time_s,speed_kmh,grade_pct\r0,0,0\r1,1,0\r2,2,0\r' > $O/repro.csv
$E run --vehicle $V $O/repro.csv > $O/repro.txt 2>&1
rc=$?
grep -q "3 samples" $O/repro.txt && [ $rc -eq 0 ] && echo "ok   the issue's reproducer runs (3 samples)" ||
  { echo "FAIL reproducer: exit $rc"; cat $O/repro.txt; fail=1; }
exit $fail
