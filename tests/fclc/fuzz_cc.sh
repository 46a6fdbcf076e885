#!/bin/sh
# tests/fclc/fuzz_cc.sh CORPUS: the C compiler as the oracle of make fuzz's
# emit target (make fuzz-cc).  A compiler run per input would slow the
# in-process search a hundredfold, so it runs here, over the corpus that
# the search grew: every input that is a model with one FUNCTION_BLOCK goes
# through fclc compile with the table and unrolled back ends, double and
# float, and the C must compile (cc -std=c99 -pedantic-errors
# -fsyntax-only, with the C errors that are only warnings by default made
# errors).  Failing inputs are copied to build/fuzz/cc-fail-*.
cd "$(dirname "$0")/../.." || exit 2
dir=${1:-build/fuzz/corpus-emit}
[ -d "$dir" ] || { echo "no corpus '$dir': run make fuzz first"; exit 2; }
T=build/fuzz/cc.d
rm -rf $T; mkdir -p $T
CFLAGS_CC="-std=c99 -pedantic-errors -fsyntax-only -Werror=implicit-function-declaration
           -Werror=incompatible-pointer-types -Werror=int-conversion -Werror=return-type -Iruntime"
n=0 models=0 bad=0
for f in "$dir"/*; do
  n=$((n + 1))
  build/fclc check -q "$f" >/dev/null 2>&1 || continue
  models=$((models + 1))
  for e in table unrolled; do
    for real in double float; do
      build/fclc compile "$f" --emit $e --real $real -o $T/x.c >/dev/null 2>&1 || continue
      if ! ${CC:-cc} $CFLAGS_CC $T/x.c 2>$T/err; then
        bad=$((bad + 1))
        cp "$f" build/fuzz/cc-fail-$(basename "$f")
        echo "FAIL $f (--emit $e --real $real): $(grep -m1 'error' $T/err)"
      fi
    done
  done
done
echo "$n corpus inputs, $models models, $bad C files that do not compile"
[ $bad -eq 0 ]
