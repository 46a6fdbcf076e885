#!/bin/sh
# fclc compile on the command line: bad options and bad models exit 1 with
# a message and write nothing (an existing OUT.c is left as it was, no
# temporary file is left behind), among them a --prefix that is no C
# identifier (9bad), holds '__' or is a keyword, an OUT without .c, and
# --real q16 where it cannot be honoured; a model outside the fast path
# (tests/be/gauss.fcl) warns naming the term that forces the general path,
# and --require-fast makes that an error; --help explains every option; C
# keywords and names that collide once mangled become predictable distinct
# identifiers (tests/be/names.fcl: int -> int_, int_ -> int__2, block static
# -> static_, so its symbols are static_d_eval ...) that compile under the
# strict flags; a path holding a comment terminator cannot break out of the
# banner comment, and the banner names the model by its base name, so the
# same model compiled from two places gives the same bytes; and the NC and
# nan DEFAULTs of that model agree with the reference through both back
# ends (the harness starts each output from a sentinel and feeds NaN inputs
# and inputs where no rule fires).
. tests/be_lib.inc
be_need_fclc
be_workdir cli
fail() { echo "FAIL: $*"; exit 1; }

# bad command lines: exit 1, a message, no output
for args in "" "tests/be/names.fcl" "tests/be/names.fcl -o $D/x.c --emit nope" \
    "tests/be/names.fcl -o $D/x.c --real long" "tests/be/names.fcl -o $D/x.c --centroid sampled:0" \
    "tests/be/names.fcl -o $D/x.c --centroid sampled:10:odd" "tests/be/names.fcl -o - --emit table" \
    "tests/be/names.fcl -o $D/x.c --min-degree 2" "tests/be/names.fcl -o $D/x.c --bogus" \
    "tests/be/names.fcl -o $D/x.c --prefix=" "tests/be/names.fcl -o $D/x.c --prefix 9bad" \
    "tests/be/names.fcl -o $D/x.c --prefix a__b" "tests/be/names.fcl -o $D/x.c --prefix int" \
    "tests/be/names.fcl -o $D/x.c --prefix _x" "tests/be/names.fcl -o $D/x.c --prefix a-b" \
    "tests/be/names.fcl -o $D/x" "tests/be/names.fcl -o $D/x.h" "tests/be/names.fcl -o $D/x.c --real q16" \
    "tests/be/names.fcl -o $D/x.fcl --emit fcl --real float" \
    "models/flmrb.fcl -o $D/x.c --real q16 --centroid sampled:100"; do
  $FCLC compile $args >$D/out.txt 2>$D/err.txt
  rc=$?
  [ $rc -eq 1 ] || fail "fclc compile $args: exit $rc, not 1"
  grep -q 'error' $D/err.txt || fail "fclc compile $args: no error message"
  [ ! -e $D/x.c ] && [ ! -e $D/x.h ] || fail "fclc compile $args wrote a file"
done
$FCLC compile --help >$D/help.txt || fail "--help: exit $?"
grep -q 'usage: fclc compile' $D/help.txt || fail "--help: no usage line"
for o in -o --emit --real --prefix --require-fast --centroid --min-degree --block --quiet --help \
    table unrolled fcl fuzzylite fis double float q16 FCLC_RUNTIME_DIR; do
  grep -q -- "$o" $D/help.txt || fail "--help does not explain $o"
done
# the messages say what is wrong
$FCLC compile tests/be/names.fcl -o $D/x.c --prefix 9bad 2>&1 | grep -q "'9bad' is not a C identifier" ||
  fail "--prefix 9bad: no message saying why"
$FCLC compile tests/be/names.fcl -o $D/x 2>&1 | grep -q "does not end in .c" || fail "-o x: no message"
$FCLC compile tests/be/names.fcl -o $D/x.c --real q16 2>&1 | grep -q "DEFAULT nan" ||
  fail "--real q16 of a nan DEFAULT: the message does not name it"

# no silent fallback: a Gaussian term takes the general path with a warning
# naming it; --require-fast and --real q16 make that an error and write
# nothing; --real float is honoured there: runtime/fz_eval_f.c, in float
$FCLC compile tests/be/gauss.fcl -o $D/g.c 2>$D/err.txt || fail "gauss.fcl: $(cat $D/err.txt)"
grep -q "warning: the fast path does not apply: input term 'mid' of 'x' is Gaussian" $D/err.txt ||
  fail "gauss.fcl: no warning naming the Gaussian term: $(cat $D/err.txt)"
for opt in --require-fast "--real q16" "--require-fast --emit unrolled"; do
  rm -f $D/g.c $D/g.h
  # shellcheck disable=SC2086
  $FCLC compile tests/be/gauss.fcl -o $D/g.c $opt 2>$D/err.txt && fail "gauss.fcl $opt compiled"
  grep -q "error: .*input term 'mid' of 'x' is Gaussian" $D/err.txt ||
    fail "gauss.fcl $opt: the error does not name the term: $(cat $D/err.txt)"
  [ ! -e $D/g.c ] && [ ! -e $D/g.h ] || fail "gauss.fcl $opt wrote a file"
done
$FCLC compile tests/be/gauss.fcl -o $D/g.c --real float 2>$D/err.txt || fail "gauss.fcl --real float"
grep -q "general path instead (the model as data for runtime/fz_eval_f.c, in float" $D/err.txt ||
  fail "gauss.fcl --real float: the warning does not say runtime/fz_eval_f.c, in float: $(cat $D/err.txt)"
grep -q "fz_eval_f(&" $D/g.c && ! grep -q "double" $D/g.c ||
  fail "gauss.fcl --real float: the general path is not fz_eval_f over float data"
$FCLC compile --require-fast models/flmrb.fcl -o $D/f.c 2>/dev/null || fail "--require-fast refused FLmRB"

# a model with an error: exit 1, OUT.c untouched, no temporaries
printf 'FUNCTION_BLOCK bad\nVAR_INPUT x : REAL; END_VAR\nEND_FUNCTION_BLOCK\nFUNCTION_BLOCK\n' >$D/bad.fcl
printf 'FUNCTION_BLOCK b\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\nFUZZIFY x\n TERM a := (0, 1) (1, 0);\nEND_FUZZIFY\nDEFUZZIFY y\n TERM p := (0, 0) (1, 1);\n METHOD : COG;\nEND_DEFUZZIFY\nRULEBLOCK r\n RULE 1 : IF x IS nosuch THEN y IS p;\nEND_RULEBLOCK\nEND_FUNCTION_BLOCK\n' >$D/bad2.fcl
echo "keep me" >$D/keep.c
for m in $D/bad.fcl $D/bad2.fcl; do
  $FCLC compile $m -o $D/keep.c 2>$D/err.txt && fail "$m compiled"
  grep -q "error:" $D/err.txt || fail "$m: no error message"
done
[ "$(cat $D/keep.c)" = "keep me" ] || fail "a failed compile changed OUT.c"
[ ! -e $D/keep.h ] || fail "a failed compile wrote OUT.h"
ls $D | grep -q tmp && fail "a temporary file was left: $(ls $D)"

# an unwritable directory: a message, exit 1
if [ "$(id -u)" != 0 ]; then
  mkdir -p $D/ro && chmod a-w $D/ro
  $FCLC compile tests/be/names.fcl -o $D/ro/x.c 2>$D/err.txt && fail "wrote into a read-only directory"
  grep -q "cannot create" $D/err.txt || fail "no message for a read-only directory"
fi
# a full disk: the error from the write, and nothing left
if [ -w /dev/full ]; then
  $FCLC compile tests/be/names.fcl -o - --emit fcl >/dev/full 2>$D/err.txt && fail "writing to a full disk succeeded"
  grep -q "error writing" $D/err.txt || fail "no message for a full disk"
fi

# names: keywords and collisions, both back ends, strict flags
for k in table unrolled; do
  $FCLC compile tests/be/names.fcl -o $D/n_$k.c --emit $k 2>/dev/null || fail "names.fcl --emit $k"
  stem=static_d
  [ $k = unrolled ] && stem=static_unrolled_d
  grep -q 'double int_; ' $D/n_$k.h && grep -q 'double int__2; ' $D/n_$k.h &&
    grep -q 'double float_; ' $D/n_$k.h && grep -q "void ${stem}_eval(const ${stem}_inputs" $D/n_$k.h &&
    grep -q "#ifndef FCLC_$(echo $stem | tr a-z A-Z)_H" $D/n_$k.h ||
    fail "names.fcl --emit $k: unexpected identifiers in $D/n_$k.h"
  $CC $STRICT -Iruntime -c $D/n_$k.c -o $D/n_$k.o || fail "names.fcl --emit $k does not compile"
  be_clang $D/n_$k.c || fail "names.fcl --emit $k does not compile under clang"
done

# a comment terminator in the model's path
evil="$D/e*/x"
mkdir -p "$evil"
cp tests/be/names.fcl "$evil/m.fcl"
for k in table unrolled fcl fuzzylite; do
  $FCLC compile "$evil/m.fcl" -o "$D/evil_$k.c" --emit $k 2>/dev/null || fail "--emit $k of $evil/m.fcl"
  [ "$(sed -n 1p "$D/evil_$k.c" | grep -o '\*/' | wc -l)" -le 1 ] || fail "--emit $k: */ in the banner"
done
for k in table unrolled; do
  $CC $STRICT -Iruntime -c "$D/evil_$k.c" -o "$D/evil_$k.o" || fail "--emit $k: the banner broke the C"
done
$FCLC check "$D/evil_fcl.c" >/dev/null 2>&1 || fail "--emit fcl: the banner broke the FCL"
# the same model from two places: the same bytes (the banner names the base name)
mkdir -p $D/here $D/there
cp tests/be/names.fcl $D/there/names.fcl
fclc_abs=$(cd "$(dirname "$FCLC")" && pwd)/$(basename "$FCLC")
for k in table unrolled fcl fuzzylite fis; do
  $FCLC compile -q tests/be/names.fcl -o $D/here/n.c --emit $k 2>/dev/null &&
    (cd $D && "$fclc_abs" compile -q there/names.fcl -o there/n.c --emit $k 2>/dev/null) ||
    fail "--emit $k of names.fcl from two places"
  cmp -s $D/here/n.c $D/there/n.c || fail "--emit $k: other bytes for the same model in another place"
  grep -q 'from names.fcl' $D/here/n.c || [ $k = fis ] || fail "--emit $k: the banner does not name names.fcl"
done

# NC and nan DEFAULTs, NaN inputs, regions without rules: agreement
for real in double float; do
  tol=1e-12
  [ $real = float ] && tol=2e-6
  be_build $D/agree_$real tests/be/names.fcl --real $real 2>/dev/null || fail "building the harness"
  [ "$(be_path $D/agree_$real/t.c)" = fast ] || fail "names.fcl did not take the fast path"
  $D/agree_$real/agree tests/be/names.fcl --random 20000 --tol $tol 2>/dev/null || fail "names.fcl ($real) disagrees"
done
be_done
echo "ok"
