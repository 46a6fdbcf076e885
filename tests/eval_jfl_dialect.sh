#!/bin/sh
# `fclc eval --dialect jfuzzylogic --centroid sampled:1000:left` reproduces
# jFuzzyLogic: every file of the shared corpus that jFuzzyLogic evaluates,
# and every tests/eval/dialect/jfl_*.fcl, against the outputs and input
# memberships jFuzzyLogic itself printed (tests/eval/jfl-ref, SOURCE there),
# to 1e-12 of each output's range (memberships: absolute).  Corpus entries
# skip without ../shared; the project's own files run regardless.
cd "$(dirname "$0")/.." || exit 2
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
R=tests/eval/jfl-ref
T=build/tests/eval_jfl_dialect.d
rm -rf $T; mkdir -p $T
tol=${JFL_TOL:-1e-12}
fail=0 n=0 skipped=0 worst=0 worst_at=
# ranges MODEL BLOCKOPT REF: "name lo hi" per output: the range fclc reads,
# or where it has none (Takagi-Sugeno values) the spread of the reference
ranges() {
  build/fclc info "$1" $2 --dialect jfuzzylogic 2>/dev/null |
    awk '/^outputs:/ { on = 1; next } /^[a-z]/ { on = 0 }
         on && /^  [^ ]/ { n = $1; sub(/:$/, "", n); s = $0
           if (s ~ /: \[/) { sub(/^[^[]*\[/, "", s); sub(/\].*/, "", s); split(s, a, ", "); print n, a[1], a[2] }
           else print n, "ref", "ref" }' >$T/ranges
  awk 'NR == FNR { lo[$1] = $2; hi[$1] = $3; next }
       FNR == 1 { for (i = 1; i <= NF; i++) if ($i in lo) col[i] = $i; next }
       { for (i in col) if ($i !~ /[Nn]a[Nn]/) { v = $i + 0
           if (!(i in mn) || v < mn[i]) mn[i] = v; if (!(i in mx) || v > mx[i]) mx[i] = v } }
       END { for (i in col) { n = col[i]; a = lo[n]; b = hi[n]
               if (a == "ref") { a = mn[i]; b = mx[i] }
               if (!(b - a > 0)) b = a + 1
               printf "%s %s %s ", n, a, b } }' $T/ranges "$3"
}
while read -r kind name model block; do
  case $kind in '#'* | '') continue ;; esac
  case $model in
  corpus/*) model=../shared/fcl-corpus/jfuzzylogic/${model#corpus/}
    [ -f "$model" ] || { skipped=$((skipped + 1)); continue; } ;;
  esac
  bo=
  [ "$block" = - ] || bo="--block $block"
  ref=$R/$name.fld
  [ $kind = mu ] && ref=$R/$name.mu.fld
  n=$((n + 1))
  # the input columns only (fclc eval ignores output columns, not VAR.TERM)
  awk 'NR == 1 { for (i = 1; i <= NF; i++) if ($i !~ /\./) k = i } { s = $1; for (i = 2; i <= k; i++) s = s " " $i; print s }' \
    "$ref" >$T/in.fld
  if [ $kind = mu ]; then
    if ! build/fclc eval "$model" $T/in.fld $bo --dialect jfuzzylogic --memberships --digits 17 >$T/out.fld 2>$T/err; then
      echo "FAIL $name (memberships): fclc eval failed:"; grep error $T/err | head -3; fail=1; continue
    fi
    cols=$(head -1 "$ref" | tr ' ' '\n' | grep '\.' | awk '{ printf "%s 0 1 ", $0 }')
  else
    if ! build/fclc eval "$model" $T/in.fld $bo --dialect jfuzzylogic --centroid sampled:1000:left \
         --digits 17 >$T/out.fld 2>$T/err; then
      echo "FAIL $name: fclc eval failed:"; grep error $T/err | head -3; fail=1; continue
    fi
    cols=$(ranges "$model" "$bo" "$ref")
  fi
  res=$(awk -f tests/eval/fldcmp.awk -v cols="$cols" $T/out.fld "$ref")
  err=$(echo "$res" | awk '$2 == "inf" || $2 == "missing" { bad = 1 } $2 + 0 > m + 0 { m = $2 + 0 } END { print bad ? "inf" : m + 0 }')
  echo "$kind $name: max error $err: $(echo "$res" | tr '\n' ';')"
  if [ "$err" = inf ] || awk -v e="$err" -v t="$tol" 'BEGIN { exit !(e > t) }'; then
    echo "FAIL $name: $err > $tol"; fail=1
  elif awk -v e="$err" -v w="$worst" 'BEGIN { exit !(e > w) }'; then
    worst=$err worst_at="$kind $name"
  fi
done <$R/INDEX
# each difference is one: read the IEC way, these files leave jFuzzyLogic
for d in accu_default andor default drift grouping jump; do
  ref=$R/dialect_jfl_$d.fld model=tests/eval/dialect/jfl_$d.fcl
  awk 'NR == 1 { k = NF - 1 } { s = $1; for (i = 2; i <= k; i++) s = s " " $i; print s }' $ref >$T/in.fld
  build/fclc eval $model $T/in.fld --centroid sampled:1000:left --digits 17 >$T/out.fld 2>/dev/null
  e=$(awk -f tests/eval/fldcmp.awk -v cols="$(ranges $model "" $ref)" $T/out.fld $ref | awk '{ print $2 }')
  echo "jfl_$d.fcl read as IEC: error $e against jFuzzyLogic"
  awk -v e="$e" 'BEGIN { exit !(e == "inf" || e > 1e-3) }' || { echo "FAIL jfl_$d.fcl: the IEC reading agrees with jFuzzyLogic"; fail=1; }
done
echo "$n references compared ($skipped skipped without ../shared), largest error $worst ($worst_at), tolerance $tol"
[ $n -gt 0 ] || exit 1
exit $fail
