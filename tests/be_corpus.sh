#!/bin/sh
# Every model of the shared FCL corpus that the front end accepts (each
# FUNCTION_BLOCK of files with several), compiled by both C back ends, agrees
# with the reference evaluator (tests/unit/be_agree.c, |d| <= 1e-12 of the
# output's scale), and the generated C builds with the strict flags (gcc;
# clang too for the fast-path models and a few general-path ones).  Models
# on the fast path get 10^5 random inputs besides every breakpoint, corner,
# NaN and inf; models on the general path (whose C calls fz_eval itself, so
# only the wrapper is under test, and whose smooth shapes make the reference
# slow) get 100 random ones and each breakpoint once.  Two models at a
# time; one line per model.
. tests/be_lib.inc

if [ "$1" = --one ]; then # one model: --one N FILE BLOCK
  n=$2 f=$3 b=$4 dir=$BE_CORPUS/m$2
  opt=
  [ "$b" = - ] || opt="--block $b"
  if ! be_build $dir "$f" $opt >$dir.log 2>&1; then
    echo "FAIL build: $f $opt"
    grep -v 'warning:\|note:' $dir.log | head -20 | sed 's/^/  /'
    exit 1
  fi
  path=$(be_path $dir/t.c)
  # clang as well: every fast-path file, and the general path's (one shape
  # for every model) on the first few models
  if [ $path = fast ] || [ $n -le 3 ]; then
    if ! be_clang $dir/t.c $dir/u.c >$dir.clang 2>&1; then
      echo "FAIL clang: $f $opt"
      head -20 $dir.clang | sed 's/^/  /'
      exit 1
    fi
  fi
  nr="--random 100 --reps 1"
  [ $path = fast ] && nr="--random 100000"
  if out=$($dir/agree "$f" $opt $nr 2>&1); then
    echo "ok ($path) $(echo "$out" | tail -n 1)"
  else
    echo "FAIL ($path) $f $opt"
    echo "$out" | sed 's/^/  /' | tail -n 12
    exit 1
  fi
  exit 0
fi

be_need_fclc
C=../shared/fcl-corpus
need_shared $C
be_workdir corpus
export BE_CORPUS=$D
be_engine || exit 1
list=$D/models.txt
be_models | awk '{ print NR, $0 }' >$list
n=$(wc -l <$list)
xargs -P 2 -L 1 sh tests/be_corpus.sh --one <$list >$D/results.txt
cat $D/results.txt
fails=$(grep -c '^FAIL' $D/results.txt)
fast=$(grep -c '^ok (fast)' $D/results.txt)
echo "$n corpus models, $fast on the fast path, $fails failures"
[ "$fails" -eq 0 ] && [ "$(grep -c '^ok' $D/results.txt)" -eq $n ] || exit 1
be_done
