#!/bin/sh
# gap_report: `evsim gap --report DIR` writes one self-contained page:
# the regime shares and, for each trip, one figure over the whole trip
# (measured vs simulated current and SOC before and after the selected
# effects, over time; the residual over the trip's distance, before and
# after, shaded by regime), all inlined as SVG; a table per trip; the
# effect table with uncertainties naming the injected effect as selected;
# and no reference to any other file.  Every SVG parses as XML, the page
# as HTML, and each trip's plotted data span the whole trip.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
need_cmd gnuplot
d=build/tests/gap_report
rm -rf $d
mkdir -p $d
gap_base_trip $d/base.csv || { echo "FAIL: no base trip"; exit 1; }
# two trips: the second is the first 20 minutes of another noise draw
$GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=1500 --noise-a 2 --seed 3 $d/base.csv -o $d/log.csv || exit 1
$GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=1500 --noise-a 2 --seed 4 $d/base.csv -o $d/full2.csv || exit 1
awk -F, 'NR == 1 || $1 <= 1200' $d/full2.csv > $d/log2.csv
$GAP_EVSIM gap --vehicle $GAP_VEH $d/log.csv $d/log2.csv --quiet --report $d/report || exit 1
p=$d/report/index.html
fail=0
[ -s $p ] || { echo "FAIL: no $p"; exit 1; }
n1=$(grep -o '<svg' $p | wc -l); n2=$(grep -o '</svg>' $p | wc -l)
echo "index.html: $(wc -c < $p) bytes, $n1 inline svg"
[ "$n1" -eq 3 ] && [ "$n2" -eq 3 ] || { echo "FAIL: expected 3 inline SVG plots (shares, 2 trips)"; fail=1; }
grep -q '<?xml' $p && { echo "FAIL: an XML prolog was left inside the page"; fail=1; }
grep -Eq '(src|href)="[^#"]' $p && { echo "FAIL: the page refers to another file"; fail=1; }
grep -q 'aux_load (selected)</td><td>power_w = [0-9.]* &plusmn; [0-9.]' $p ||
  { echo "FAIL: aux_load not shown as selected with its uncertainty"; fail=1; }
for r in standstill traction braking_regen braking_low_speed coasting; do
  grep -q "<tr><td>$r</td><td>[0-9.]* %</td>" $p || { echo "FAIL: no share of regime $r"; fail=1; }
done
for t in log log2; do
  grep -q "<tr><td><a href=\"#trip-00[12]\">[12]</a> $d/$t.csv</td>" $p ||
    { echo "FAIL: no row for $t.csv in the per-trip table"; fail=1; }
done
# the page parses as HTML (the HTML 4 parser knows no SVG tags: those are
# the only complaints allowed); each SVG parses as XML
if command -v xmllint > /dev/null; then
  xmllint --html --noout $p 2> $d/html.err
  grep 'parser error' $d/html.err | grep -v 'Tag [a-z]* invalid' > $d/html.bad
  [ -s $d/html.bad ] && { echo "FAIL: index.html does not parse:"; head -n 5 $d/html.bad; fail=1; }
  for f in $d/report/*.svg; do
    xmllint --noout $f 2> $d/svg.err || { echo "FAIL: $f does not parse:"; head -n 3 $d/svg.err; fail=1; }
  done
else
  echo "note: xmllint is not installed: the parse checks are skipped"
fi
np=$(grep -c '<path' $d/report/share.svg)
[ "$np" -gt 5 ] || { echo "FAIL: share.svg looks empty ($np paths)"; fail=1; }
k=0
for t in log log2; do
  k=$((k + 1)) f=$d/report/trip-00$k
  for s in measured 'simulated, baseline' 'simulated, with selected effects'; do
    n=$(grep -c "<title>$s</title>" $f.svg)
    [ "$n" -eq 2 ] || { echo "FAIL: trip-00$k.svg: '$s' drawn $n times, not in the current and SOC panels"; fail=1; }
  done
  for s in 'residual, baseline' 'residual, with selected effects' traction; do
    grep -q "<title>$s</title>" $f.svg || { echo "FAIL: trip-00$k.svg has no '$s'"; fail=1; }
  done
  # the data span the whole trip: time bins from its start to its end,
  # distance bins over its whole length, every series finite somewhere
  T=$(awk -F, 'NR == 2 { t0 = $1 } NR > 1 { t1 = $1 } END { print (t1 - t0) / 60 }' $d/$t.csv)
  awk -v T=$T -v name=trip-00$k '
    /^\$T << EOD/ { b = "T"; next } /^\$R << EOD/ { b = "R"; next } /^EOD/ { b = ""; next }
    b == "T" { nt++; if (nt == 1) t0 = $1; t1 = $1; for (c = 2; c <= 7; c++) if ($c != "NaN") ok[c] = 1 }
    b == "R" && NF == 4 { nr++; if (nr == 1) d0 = $1; d1 = $1 }
    END {
      bad = nt < 500 || t0 > 0.01 * T || t1 < 0.99 * T || nr < 100 || d0 > 0.5 * (d1 / nr) * 2
      for (c = 2; c <= 7; c++) bad = bad || !ok[c]
      printf "%s: %d time bins over %.2f .. %.2f of %.2f min, %d distance bins to %.2f km%s\n",
        name, nt, t0, t1, T, nr, d1, bad ? "  FAIL" : ""
      exit bad }' $f.gp || fail=1
done
exit $fail
