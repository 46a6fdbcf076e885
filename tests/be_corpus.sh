#!/bin/sh
# Every model of the shared FCL corpus that the front end accepts (each
# FUNCTION_BLOCK of files with several), compiled by both C back ends, agrees
# with the reference evaluator (tests/unit/be_agree.c, |d| <= 1e-12 of the
# output's scale), and the generated C builds with the strict flags (gcc;
# clang too for the fast-path models and a few general-path ones).  Models
# on the fast path get 10^5 random inputs besides every breakpoint, corner,
# NaN and inf; models on the general path (whose C calls fz_eval itself, so
# only the wrapper is under test, and whose smooth shapes make the reference
# slow) get 100 random ones and each breakpoint once.  Fast-path models are
# also compiled in float and q16 (both back ends, gcc and clang, strict
# flags), and the q16 code agrees with the reference within 1e-4 of the
# output's scale, or fclc refuses it with a message saying why (DEFAULT nan,
# an output the unrolled q16 code has no closed form for).  Two models at a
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
  q16=
  if [ $path = fast ]; then
    # float and q16: the strict flags; q16 agrees or is refused with a reason
    for k in table unrolled; do
      for real in float q16; do
        x=$dir/$real-$k
        if ! $FCLC compile -q "$f" $opt --emit $k --real $real -o $x.c 2>$x.err; then
          if [ $real = q16 ] && grep -q 'cannot be honoured: ' $x.err; then
            q16="$q16 q16 $k refused ($(sed -n 's/.*cannot be honoured: \(.\{1,60\}\).*/\1/p' $x.err | head -1))"
            continue
          fi
          echo "FAIL --emit $k --real $real: $f $opt"
          sed 's/^/  /' $x.err | head -5
          exit 1
        fi
        if ! $CC $STRICT -Iruntime -c $x.c -o $x.o 2>$x.cc || ! be_clang $x.c 2>>$x.cc; then
          echo "FAIL strict flags, --emit $k --real $real: $f $opt"
          head -10 $x.cc | sed 's/^/  /'
          exit 1
        fi
      done
    done
    if [ -f $dir/q16-table.c ]; then
      # unrolled q16 refused: the table code stands in for it in the harness
      # (in subshells: be_build sets dir)
      (be_build $dir/q16 "$f" $opt --real q16) >$dir/q16.log 2>&1 ||
        { [ ! -f $dir/q16-unrolled.c ] &&
          (BE_UNROLLED_AS_TABLE=1 be_build $dir/q16 "$f" $opt --real q16) >$dir/q16.log 2>&1; } ||
        { echo "FAIL q16 build: $f $opt"; head -5 $dir/q16.log; exit 1; }
      if ! qo=$($dir/q16/agree "$f" $opt --random 100000 --tol 1e-4 2>&1); then
        echo "FAIL (q16) $f $opt"
        echo "$qo" | sed 's/^/  /' | tail -n 12
        exit 1
      fi
      q16="$q16 q16: $(echo "$qo" | tail -n 1 | sed 's/.*vectors, //')"
    fi
  fi
  if out=$($dir/agree "$f" $opt $nr 2>&1); then
    echo "ok ($path) $(echo "$out" | tail -n 1)$q16"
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
