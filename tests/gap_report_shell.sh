#!/bin/sh
# gap_report_shell (issue 15 #3): `evsim gap --report DIR` ran gnuplot
# through system("cd 'DIR' && gnuplot ..."), so a quote in DIR injected
# shell commands or broke the report half-way.  Now gnuplot is exec'd with
# DIR as its working directory: any name works, nothing is run, and a
# failed report leaves DIR as it was (no half-written directory, no JSON).
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
command -v gnuplot > /dev/null || { echo "skip: gnuplot is not installed"; exit 77; }
E=$PWD/$GAP_EVSIM V=$PWD/$GAP_VEH
d=build/tests/gap_report_shell
rm -rf $d && mkdir -p $d
gap_base_trip $d/base.csv || { echo "skip: no base trip"; exit 77; }
head -n 3001 $d/base.csv > $d/short.csv
$E synth --vehicle $V --effect aux_load=1500 --noise-a 2 --seed 3 $d/short.csv -o "$d/it's a log.csv" || exit 1
fail=0
cd $d || exit 2
# a name with a quote and a space, and a trip name with a quote (in a plot label)
$E gap --vehicle $V "it's a log.csv" --quiet --report "O'Brien report" 2> err.txt ||
  { echo "FAIL: --report \"O'Brien report\""; cat err.txt; fail=1; }
if [ -s "O'Brien report/index.html" ] && [ "$(grep -o '<svg' "O'Brien report/index.html" | wc -l)" -eq 2 ]; then
  echo "ok   --report \"O'Brien report\": index.html with 2 plots (shares, the trip)"
else
  echo "FAIL: no complete report in \"O'Brien report\""; fail=1
fi
grep -q "it's a log.csv" "O'Brien report/trip-001.svg" && echo "ok   the trip name with a quote is in the trip plot's title" ||
  { echo "FAIL: the trip name is not in trip-001.svg"; fail=1; }
# the issue's injection: the name is a name, and nothing runs
name="rep'; touch INJECTED; echo '"
$E gap --vehicle $V "it's a log.csv" --quiet --report "$name" 2> err.txt ||
  { echo "FAIL: --report with shell syntax in the name"; cat err.txt; fail=1; }
[ -e INJECTED ] && { echo "FAIL: a shell command in --report ran"; fail=1; }
[ -s "$name/index.html" ] && echo "ok   --report \"$name\": a directory of that name, nothing run" ||
  { echo "FAIL: no report under the literal name"; fail=1; }
# gnuplot failing: nothing new, the old report untouched, no JSON
mkdir -p bin
printf '#!/bin/sh\necho "broken gnuplot" >&2\nexit 1\n' > bin/gnuplot
chmod +x bin/gnuplot
cp "O'Brien report/index.html" old.html
PATH=$PWD/bin:$PATH $E gap --vehicle $V "it's a log.csv" --quiet --report new --json new.json 2> err.txt
rc=$?
PATH=$PWD/bin:$PATH $E gap --vehicle $V "it's a log.csv" --quiet --report "O'Brien report" 2>> err.txt
rc2=$?
if [ $rc -eq 1 ] && [ $rc2 -eq 1 ] && [ ! -e new ] && [ ! -e new.json ] && cmp -s old.html "O'Brien report/index.html" &&
   [ -z "$(ls -d ./*.tmp.* 2>/dev/null)" ] && grep -q "gnuplot failed" err.txt && grep -q "broken gnuplot" err.txt; then
  echo "ok   a failing gnuplot: exit 1, no new directory, no JSON, the old report untouched, no staging left"
else
  echo "FAIL: a failing gnuplot (exit $rc, $rc2):"; cat err.txt; ls; fail=1
fi
exit $fail
