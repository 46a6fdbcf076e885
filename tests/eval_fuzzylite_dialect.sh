#!/bin/sh
# `fclc eval --dialect fuzzylite --centroid sampled:100` reproduces Debian's
# fuzzylite 6.0 (whose FCL import defuzzifies with 100 midpoint samples) on
# every example of the shared corpus's fuzzylite/ (Mamdani, Takagi-Sugeno,
# hybrid, Tsukamoto; chained rules, formulas and repeated term names
# included) on the inputs of the example's own .fld, and on each
# tests/eval/dialect/fl_*.fcl with its .fld: to 1e-12 of each output's
# range.  fuzzylite's answers are made here by the fuzzylite binary, printed
# with 17 decimals; skip where it is not installed.  Each fl_*.fcl also
# reads differently the IEC way (exact), so the switch is what agrees.
cd "$(dirname "$0")/.." || exit 2
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
command -v fuzzylite >/dev/null 2>&1 || { echo "skip: the fuzzylite binary is not installed"; exit 77; }
T=build/tests/eval_fuzzylite_dialect.d
rm -rf $T; mkdir -p $T
tol=${FL_TOL:-1e-12}
S=../shared/fcl-corpus/fuzzylite/examples
fail=0 n=0 worst=0 worst_at=
# ranges MODEL REF: "name lo hi" per output (the reference's spread where
# fclc reads no range or an empty one)
ranges() {
  build/fclc info "$1" --dialect fuzzylite 2>/dev/null |
    awk '/^outputs:/ { on = 1; next } /^[a-z]/ { on = 0 }
         on && /^  [^ ]/ { n = $1; sub(/:$/, "", n); s = $0
           if (s ~ /: \[/) { sub(/^[^[]*\[/, "", s); sub(/\].*/, "", s); split(s, a, ", "); print n, a[1], a[2] }
           else print n, "ref", "ref" }' >$T/ranges
  awk 'NR == FNR { lo[$1] = $2; hi[$1] = $3; next }
       FNR == 1 { for (i = 1; i <= NF; i++) if ($i in lo) col[i] = $i; next }
       { for (i in col) if ($i !~ /[Nn]a[Nn]/) { v = $i + 0
           if (!(i in mn) || v < mn[i]) mn[i] = v; if (!(i in mx) || v > mx[i]) mx[i] = v } }
       END { for (i in col) { n = col[i]; a = lo[n]; b = hi[n]
               if (a == "ref" || !(b - a > 0)) { a = mn[i]; b = mx[i] }
               if (!(b - a > 0)) b = a + 1
               printf "%s %s %s ", n, a, b } }' $T/ranges "$2"
}
# one NAME MODEL INPUTS.fld: fuzzylite and fclc on the same inputs
one() {
  name=$1 model=$2 in=$3
  n=$((n + 1))
  if ! fuzzylite -i "$model" -if fcl -o $T/fl.fld -of fld -d "$in" -decimals 17 >$T/fl.log 2>&1; then
    echo "FAIL $name: fuzzylite failed:"; head -3 $T/fl.log; fail=1; return
  fi
  if ! build/fclc eval "$model" "$in" --dialect fuzzylite --centroid sampled:100 --digits 17 >$T/out.fld 2>$T/err; then
    echo "FAIL $name: fclc eval failed:"; grep error $T/err | head -3; fail=1; return
  fi
  res=$(awk -f tests/eval/fldcmp.awk -v cols="$(ranges "$model" $T/fl.fld)" $T/out.fld $T/fl.fld)
  err=$(echo "$res" | awk '$2 == "inf" || $2 == "missing" { bad = 1 } $2 + 0 > m + 0 { m = $2 + 0 } END { print bad ? "inf" : m + 0 }')
  echo "$name: max error $err: $(echo "$res" | tr '\n' ';')"
  if [ "$err" = inf ] || awk -v e="$err" -v t="$tol" 'BEGIN { exit !(e > t) }'; then
    echo "FAIL $name: $err > $tol"; fail=1
  elif awk -v e="$err" -v w="$worst" 'BEGIN { exit !(e > w) }'; then
    worst=$err worst_at=$name
  fi
}
if [ -d $S ]; then
  for f in $(cd $S && find . -name '*.fcl' | sed 's|^\./||' | sort); do
    src=$S/$f
    k=$(awk 'toupper($1) == "VAR_INPUT" { on = 1; next } toupper($1) == "END_VAR" { on = 0 }
             on && NF { k++ } END { print k + 0 }' "$src")
    cut -d' ' -f1-"$k" "$S/${f%.fcl}.fld" >$T/in.fld
    one "$f" "$src" $T/in.fld
  done
else
  echo "note: ../shared is absent: the corpus examples are skipped"
fi
for f in tests/eval/dialect/fl_*.fcl; do
  one "$f" "$f" "${f%.fcl}.fld"
  # the IEC reading (exact) must differ somewhere
  build/fclc eval "$f" "${f%.fcl}.fld" --digits 17 >$T/iec.fld 2>/dev/null
  e=$(awk -f tests/eval/fldcmp.awk -v cols="$(ranges "$f" $T/fl.fld)" $T/iec.fld $T/fl.fld |
      awk '$2 == "inf" { m = "inf" } m != "inf" && $2 + 0 > m + 0 { m = $2 + 0 } END { print m + 0 == m ? m + 0 : m }')
  echo "$f read as IEC: error $e against fuzzylite"
  awk -v e="$e" 'BEGIN { exit !(e == "inf" || e > 1e-9) }' || { echo "FAIL $f: the IEC reading agrees with fuzzylite"; fail=1; }
done
echo "$n models compared with the fuzzylite binary, largest error $worst ($worst_at), tolerance $tol"
exit $fail
