#!/bin/sh
# fclc_plot: `fclc plot` draws what it says, through gnuplot, atomically.
#  - SVGs parse (xmllint) and have the expected series, by their legend
#    text: one surface 'beta'; 10 terms A1..A10; with --diff both models
#    and their difference;
#  - the data behind a curve are the exact evaluator's values at every
#    breakpoint of the axis variable, besides the even samples;
#  - PNG output is a PNG; .gp writes the script without running gnuplot;
#  - errors (unknown variables, out-of-range --fix, a gnuplot that fails
#    or cannot be found) exit 1 and leave no file, and an existing output
#    file is untouched.
# Skips when gnuplot or xmllint (libxml2-utils) is not installed.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_cmd gnuplot xmllint # Debian: gnuplot-nox, libxml2-utils (.ci/deps)
fclc=${FCLC:-build/fclc}
T=build/tests/fclc_plot
rm -rf $T && mkdir -p $T
M=models/flmrb.fcl
fail=0
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }

series() { # SVG: the legend text of every plot, one per line
  k=$(xmllint --xpath "count(//*[local-name()='g'][starts-with(@id,'gnuplot_plot_')])" "$1")
  i=1
  while [ "$i" -le "$k" ]; do
    xmllint --xpath "string(//*[local-name()='g'][@id='gnuplot_plot_$i']//*[local-name()='text'])" "$1"; echo
    i=$((i + 1))
  done | sed '/^$/d' # some xmllint versions end the string with a newline, some do not
}

check_svg() { # SVG EXPECTED-SERIES (one per line) [TITLE-SUBSTRING]
  if ! xmllint --noout "$1" 2>$T/xml.err; then bad "$1 does not parse:"; head -3 $T/xml.err; return; fi
  series "$1" >$T/series
  printf '%s\n' "$2" >$T/want
  cmp -s $T/want $T/series || { bad "$1 has the series"; cat $T/series; echo "expected"; cat $T/want; }
  if [ -n "${3:-}" ]; then
    n=$(xmllint --xpath "count(//*[local-name()='text'][contains(., '$3')])" "$1")
    [ "$n" -ge 1 ] || bad "$1 has no text '$3'"
  fi
}

# a retuned copy for --diff
sed -e '/RULE 540 :/s/R1;/R3;/' -e 's/TERM A7 := (-0.15, 0) (-0.1, 1) (-0.06, 0);/TERM A7 := (-0.15, 0) (-0.11, 1) (-0.06, 0);/' \
    $M >$T/retuned.fcl

"$fclc" plot $M --x a --y jerk -o $T/surface.svg 2>$T/err || bad "surface: $(cat $T/err)"
check_svg $T/surface.svg beta "inclination = 0"
grep -q "note: 'inclination' is held at 0" $T/err || bad "no note on the held input: $(cat $T/err)"
"$fclc" plot $M --x a --y jerk --heatmap --fix inclination=8 -o $T/map.svg 2>$T/err || bad "heat map: $(cat $T/err)"
check_svg $T/map.svg beta "inclination = 8"
"$fclc" plot $M --x jerk --fix a=-0.2,inclination=4 -o $T/curve.svg 2>$T/err || bad "curve: $(cat $T/err)"
check_svg $T/curve.svg beta "a = -0.2, inclination = 4"
[ -s $T/err ] && bad "notes although every other input is fixed: $(cat $T/err)"
"$fclc" plot $M --terms a -o $T/terms.svg || bad "terms"
check_svg $T/terms.svg "$(printf 'A%d\n' 1 2 3 4 5 6 7 8 9 10)" "the terms of a"
"$fclc" plot $M --terms a --diff $T/retuned.fcl -o $T/terms2.svg || bad "terms --diff"
check_svg $T/terms2.svg "$(printf 'A%d\n' 1 2 3 4 5 6 7 8 9 10; printf 'A%d (second)\n' 1 2 3 4 5 6 7 8 9 10)"
"$fclc" plot $M --x a --diff $T/retuned.fcl -o $T/curve2.svg 2>/dev/null || bad "curve --diff"
check_svg $T/curve2.svg "$(printf 'beta (first)\nbeta (second)\nbeta difference')"
"$fclc" plot $M --x a --y inclination --diff $T/retuned.fcl -o $T/surface2.svg 2>/dev/null || bad "surface --diff"
check_svg $T/surface2.svg "beta (second - first)"

# PNG, and the script alone
"$fclc" plot $M --terms beta -o $T/terms.png || bad "png"
[ "$(od -An -c -N4 $T/terms.png | tr -d ' ')" = "211PNG" ] || bad "terms.png is not a PNG"
"$fclc" plot $M --x a --points 3 --fix jerk=0.4,inclination=-8 -o $T/curve.gp || bad "gp"
# the data: 3 even samples and the 10 breakpoints inside the range of a
awk '/^\$data << EOD$/ { on = 1; next } /^EOD$/ { on = 0 } on' $T/curve.gp >$T/data
[ "$(wc -l <$T/data)" -eq 13 ] || bad "curve.gp has $(wc -l <$T/data) data rows, expected 13"
{ echo "a jerk inclination"; awk '{ print $1, 0.4, -8 }' $T/data; } >$T/in.fld
"$fclc" eval $M $T/in.fld | awk 'NR > 1 { print $1, $4 }' >$T/eval
cmp -s $T/data $T/eval || { bad "the plotted data are not fclc eval's values:"; paste $T/data $T/eval | head; }
gnuplot $T/curve.gp >$T/from_gp.svg 2>/dev/null && check_svg $T/from_gp.svg beta || bad "gnuplot cannot run curve.gp"

# errors: exit 1, no file, an existing file untouched
echo old >$T/keep.svg
expect_fail() { # DESCRIPTION ARGS...
  what=$1; shift
  if "$@" >/dev/null 2>$T/err; then bad "$what: succeeded"; fi
  [ "$(cat $T/keep.svg)" = old ] || bad "$what: the existing output was overwritten"
  ls $T | grep -q 'keep.svg.tmp' && bad "$what: a temporary file was left"
  [ -s $T/err ] || bad "$what: no message"
}
expect_fail "an unknown input" "$fclc" plot $M --x speed -o $T/keep.svg
expect_fail "an unknown --terms variable" "$fclc" plot $M --terms speed -o $T/keep.svg
expect_fail "--fix out of range" "$fclc" plot $M --x a --fix jerk=9 -o $T/keep.svg
expect_fail "--fix of an axis" "$fclc" plot $M --x a --fix a=0 -o $T/keep.svg
expect_fail "--fix not a number" "$fclc" plot $M --x a --fix jerk=fast -o $T/keep.svg
expect_fail "--heatmap without --y" "$fclc" plot $M --x a --heatmap -o $T/keep.svg
expect_fail "an unknown extension" "$fclc" plot $M --x a -o $T/keep.pdf
expect_fail "no model" "$fclc" plot $T/nonexistent.fcl --x a -o $T/keep.svg
expect_fail "a gnuplot that fails" env FCLC_GNUPLOT=false "$fclc" plot $M --x a -o $T/keep.svg
expect_fail "no gnuplot" env FCLC_GNUPLOT=$T/no-such-gnuplot "$fclc" plot $M --x a -o $T/keep.svg
grep -q "cannot run" $T/err || bad "no gnuplot: the message does not say so: $(cat $T/err)"
printf '#!/bin/sh\necho "line 1: undefined variable: x" >&2\nexit 1\n' >$T/fake-gnuplot && chmod +x $T/fake-gnuplot
expect_fail "a gnuplot error" env FCLC_GNUPLOT=$T/fake-gnuplot "$fclc" plot $M --x a -o $T/keep.svg
grep -q "undefined variable" $T/err || bad "gnuplot's own message is not shown: $(cat $T/err)"
"$fclc" plot --help >/dev/null || bad "--help"

[ $fail -eq 0 ] && echo "plots parse and have their series; errors leave nothing"
[ $fail -eq 0 ]
