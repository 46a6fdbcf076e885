#!/bin/sh
# gap_report: `evsim gap --report DIR` writes one self-contained page: four
# plots inlined as SVG (with drawn data in them), the effect table naming
# the injected effect as selected, and no reference to any other file.
cd "$(dirname "$0")/.." || exit 2
. tests/gap/lib.sh
need_cmd gnuplot
d=build/tests/gap_report
rm -rf $d
mkdir -p $d
gap_base_trip $d/base.csv || { echo "FAIL: no base trip"; exit 1; }
$GAP_EVSIM synth --vehicle $GAP_VEH --effect aux_load=1500 --noise-a 2 --seed 3 $d/base.csv -o $d/log.csv || exit 1
$GAP_EVSIM gap --vehicle $GAP_VEH $d/log.csv --quiet --report $d/report || exit 1
p=$d/report/index.html
fail=0
[ -s $p ] || { echo "FAIL: no $p"; exit 1; }
n1=$(grep -o '<svg' $p | wc -l); n2=$(grep -o '</svg>' $p | wc -l)
echo "index.html: $(wc -c < $p) bytes, $n1 inline svg"
[ "$n1" -eq 4 ] && [ "$n2" -eq 4 ] || { echo "FAIL: expected 4 inline SVG plots"; fail=1; }
grep -q '<?xml' $p && { echo "FAIL: an XML prolog was left inside the page"; fail=1; }
grep -Eq '(src|href)="[^#"]' $p && { echo "FAIL: the page refers to another file"; fail=1; }
grep -q 'aux_load (selected)' $p || { echo "FAIL: aux_load not shown as selected"; fail=1; }
for f in residual share current soc; do
  # a drawn data line is a long path; an empty plot has only axes
  np=$(grep -c '<path' $d/report/$f.svg)
  [ "$np" -gt 5 ] || { echo "FAIL: $f.svg looks empty ($np paths)"; fail=1; }
done
exit $fail
