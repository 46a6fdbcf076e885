#!/bin/sh
# fclc_corpus: every FCL file of ../shared/fcl-corpus is listed in
# tests/fclc/corpus.txt as accepted (fclc check exits 0) or rejected (exits 1
# with the listed error); a file the list does not know fails the test, so
# the list stays the record of what fclc reads.
cd "$(dirname "$0")/.." || exit 2
mkdir -p build/tests
corpus=../shared/fcl-corpus
. tests/lib.sh
need_shared "$corpus"
fclc=${FCLC:-build/fclc}
list=tests/fclc/corpus.txt
fail=0 acc=0 rej=0
while IFS= read -r line; do
  case $line in
  '#'* | '') continue ;;
  'accept '*)
    f=${line#accept }
    if "$fclc" check -q "$corpus/$f" 2>build/tests/fclc_corpus.err; then
      acc=$((acc + 1))
    else
      echo "FAIL: $f should be accepted:"; head -5 build/tests/fclc_corpus.err; fail=$((fail + 1))
    fi ;;
  'reject '*)
    rest=${line#reject }
    f=${rest%% | *}
    text=${rest#* | }; text=${text%% | *}
    "$fclc" check -q "$corpus/$f" 2>build/tests/fclc_corpus.err
    rc=$?
    if [ $rc -eq 1 ] && grep -qF "$text" build/tests/fclc_corpus.err; then
      rej=$((rej + 1))
    else
      echo "FAIL: $f should be rejected (exit 1) with \"$text\"; exit $rc:"; head -5 build/tests/fclc_corpus.err
      fail=$((fail + 1))
    fi ;;
  *) echo "bad line in $list: $line"; fail=$((fail + 1)) ;;
  esac
done <"$list"
# every corpus file is listed
(cd "$corpus" && find . -name '*.fcl' | sed 's|^\./||' | sort) >build/tests/fclc_corpus.all
sed -n 's/^accept //p; s/^reject \([^|]*\) | .*/\1/p' "$list" | sort >build/tests/fclc_corpus.listed
missing=$(comm -23 build/tests/fclc_corpus.all build/tests/fclc_corpus.listed)
if [ -n "$missing" ]; then
  echo "FAIL: not in $list:"; echo "$missing"; fail=$((fail + 1))
fi
echo "$acc accepted, $rej rejected as listed, $fail failures"
[ $fail -eq 0 ]
