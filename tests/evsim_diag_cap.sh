#!/bin/sh
# evsim_diag_cap (issue 15 #7, evsim's part): warnings and notes were
# uncapped, each written in pieces to unbuffered stderr.  A log with 300
# logger fills (a note each) must print the first 200 notes, each one whole
# line in GNU format, and then one line saying how many more there were.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim O=build/tests/evsim_diag_cap
rm -rf $O && mkdir -p $O
fail=0
# 300 x (40 s of noisy current, then 31 s of an exact straight line), 1 Hz
awk 'BEGIN { print "time_s,speed_kmh,grade_pct,current_a,voltage_v"
  s = 1; t = 0
  for (k = 0; k < 300; k++) {
    for (i = 0; i < 40; i++) { s = (1103515245 * s + 12345) % 2147483648
      printf "%d,30,0,%.2f,360\n", t++, 20 + 4 * (s / 2147483648 - 0.5) }
    for (i = 0; i < 31; i++) printf "%d,30,0,%.2f,360\n", t++, 10 + 0.5 * i
  } }' > $O/fills.csv
start=$(date +%s)
$E run --vehicle tests/evsim/car.ini $O/fills.csv > /dev/null 2> $O/err.txt || { echo "FAIL: run"; fail=1; }
secs=$(( $(date +%s) - start ))
notes=$(grep -c "^$O/fills.csv:[0-9]*: note: the current is an exact straight line" $O/err.txt)
other=$(grep -vc "^$O/fills.csv:[0-9]*: note: the current is an exact straight line" $O/err.txt)
last=$(tail -n 1 $O/err.txt)
echo "$notes notes, $other other lines, ${secs}s; last: $last"
[ "$notes" -eq 200 ] && [ "$other" -eq 1 ] &&
  [ "$last" = "evsim: note: 100 more warnings and notes not shown (the first 200 are)" ] ||
  { echo "FAIL: expected 200 notes and one line counting the other 100"; fail=1; }
[ $secs -lt 20 ] || { echo "FAIL: took ${secs}s"; fail=1; }
exit $fail
