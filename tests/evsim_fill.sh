#!/bin/sh
# evsim_fill: logger fills.  A stretch of 30 s or more over which a noisy
# log's current is an exact straight line (interpolated or held by the
# logger) must be reported with its time span and left out of the
# comparison; a shorter one, and a noise-free (simulated) log whose current
# is constant for minutes, must not be flagged.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim O=build/tests/evsim_fill
mkdir -p $O
fail=0
# 300 s at 10 Hz: a speed wave, a noisy current (LCG noise of +-1 A,
# rounded to 0.01 A) and, from FROM to TO s, a straight line in every
# channel; NOISE=0 gives a noise-free log standing still with a constant
# current.
mklog() { # FROM TO NOISE OUT
  awk -v from="$1" -v to="$2" -v noise="$3" 'BEGIN {
    print "time_s,speed_kmh,grade_pct,current_a,voltage_v"
    s = 12345
    for (i = 0; i <= 3000; i++) {
      t = i / 10
      v = noise ? 40 + 30 * sin(t / 20) : 0
      s = (1103515245 * s + 12345) % 2147483648
      c = (noise ? 30 + 20 * sin(t / 20) : 5) + noise * (s / 2147483648 - 0.5) * 2
      if (t >= from && t <= to) {
        f = (t - from) / (to - from)
        v = 20 + 15 * f; c = 10 + 60 * f
      }
      printf "%.1f,%.2f,0,%.2f,%.2f\n", t, v, c, 370 - c / 10
    } }' > "$4"
}
mklog 100 150 1 $O/fill.csv
mklog 100 120 1 $O/short.csv
mklog 1000 1000 0 $O/quiet.csv
V=models/leaf2011.ini
$E compare --vehicle $V $O/fill.csv > $O/fill.txt 2> $O/fill.err ||
  { echo "FAIL: compare on the log with a fill"; cat $O/fill.err; fail=1; }
if grep -q "^$O/fill.csv:[0-9]*: note: the current is an exact straight line from 100.0 s to 150.0 s" $O/fill.err
then echo "ok   50 s fill reported: $(sed -n 's/.*note: //p' $O/fill.err)"
else echo "FAIL: the 50 s fill was not reported"; cat $O/fill.err; fail=1; fi
# the note's line is the first row of the fill (header + 1000 rows before it)
grep -q "^$O/fill.csv:1002: note" $O/fill.err || { echo "FAIL: the note names the wrong line"; fail=1; }
for f in short quiet; do
  $E compare --vehicle $V $O/$f.csv > $O/$f.txt 2> $O/$f.err ||
    { echo "FAIL: compare on $f.csv"; cat $O/$f.err; fail=1; }
  if grep -q "straight line" $O/$f.err; then echo "FAIL: $f.csv flagged"; cat $O/$f.err; fail=1
  else echo "ok   $f.csv not flagged"; fi
done
# the fill's samples are not compared: the current MSE (Table 3) of the log with the
# fill equals that of the same log with those rows' current left empty
awk -F, -v OFS=, 'NR > 1 && $1 >= 100 && $1 <= 150 { $4 = ""; $5 = "" } { print }' $O/fill.csv > $O/blank.csv
$E compare --vehicle $V $O/blank.csv > $O/blank.txt 2> $O/blank.err || { echo "FAIL: compare on blank.csv"; fail=1; }
a=$(grep "^  (all)" $O/fill.txt); b=$(grep "^  (all)" $O/blank.txt)
if [ -n "$a" ] && [ "$a" = "$b" ]; then echo "ok   fill left out of the comparison: $a"
else echo "FAIL: fill compared: '$a' vs '$b'"; fail=1; fi
exit $fail
