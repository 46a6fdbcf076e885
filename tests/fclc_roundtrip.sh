#!/bin/sh
# fclc_roundtrip: one model written in several dialects reads the same.
# tests/fclc/roundtrip/NAME.DIALECT.fcl files with one NAME must each pass
# fclc check without a diagnostic and give identical `fclc info --rules`
# (the canonical model: shapes, parameter order, operators, rules).  When
# `fclc compile --emit fcl` works, its output must read back the same too.
cd "$(dirname "$0")/.." || exit 2
fclc=${FCLC:-build/fclc}
out=build/tests/fclc_roundtrip
mkdir -p $out
fail=0 groups=0 emitted=0
for first in tests/fclc/roundtrip/*.fcl; do
  name=$(basename "$first"); name=${name%%.*}
  [ -f $out/$name.done ] && continue
  : >$out/$name.done
  groups=$((groups + 1))
  ref=
  for f in tests/fclc/roundtrip/$name.*.fcl; do
    if ! "$fclc" check "$f" 2>$out/check.err || [ -s $out/check.err ]; then
      echo "FAIL: $f is not clean:"; cat $out/check.err; fail=$((fail + 1))
    fi
    "$fclc" info --rules "$f" >$out/$(basename "$f").info || fail=$((fail + 1))
    if [ -z "$ref" ]; then ref=$out/$(basename "$f").info; continue; fi
    if ! cmp -s "$ref" $out/$(basename "$f").info; then
      echo "FAIL: $f reads differently from $(basename "$ref" .info):"
      diff "$ref" $out/$(basename "$f").info | head -20
      fail=$((fail + 1))
    fi
  done
  # through the FCL back end, when there is one
  if "$fclc" compile "$first" --emit fcl -o $out/$name.emitted.fcl >/dev/null 2>&1; then
    emitted=$((emitted + 1))
    "$fclc" info --rules $out/$name.emitted.fcl >$out/$name.emitted.info 2>&1
    if ! cmp -s "$ref" $out/$name.emitted.info; then
      echo "FAIL: --emit fcl of $first reads differently:"; diff "$ref" $out/$name.emitted.info | head -20
      fail=$((fail + 1))
    fi
  fi
done
rm -f $out/*.done
echo "$groups models compared across dialects, $emitted also through --emit fcl, $fail failures"

# Every FUNCTION_BLOCK of the accepted corpus through --emit fcl and back.
corpus=../shared/fcl-corpus
if [ ! -d $corpus ]; then
  echo "corpus part skipped: $corpus is absent"
elif [ $emitted -eq 0 ]; then
  echo "corpus part skipped: fclc compile --emit fcl failed on the dialect files"
else
  nb=0 cfail=0
  for f in $(sed -n 's/^accept //p' tests/fclc/corpus.txt); do
    for b in $("$fclc" info "$corpus/$f" 2>/dev/null | sed -n 's/^FUNCTION_BLOCK //p'); do
      nb=$((nb + 1))
      "$fclc" info --rules --block "$b" "$corpus/$f" >$out/corpus.a 2>/dev/null
      if "$fclc" compile "$corpus/$f" --block "$b" --emit fcl -o $out/corpus.fcl >/dev/null 2>$out/corpus.err &&
         "$fclc" info --rules $out/corpus.fcl >$out/corpus.b 2>>$out/corpus.err &&
         cmp -s $out/corpus.a $out/corpus.b; then
        :
      else
        echo "FAIL: $f block $b does not read back the same through --emit fcl:"
        head -3 $out/corpus.err; diff $out/corpus.a $out/corpus.b 2>/dev/null | head -6
        cfail=$((cfail + 1))
      fi
    done
  done
  echo "$nb corpus FUNCTION_BLOCKs through --emit fcl and back, $cfail failures"
  fail=$((fail + cfail))
fi
[ $groups -gt 0 ] && [ $fail -eq 0 ]
