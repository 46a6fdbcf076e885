#!/bin/sh
# A C program and a C++ program each link FLmRB's table (double), unrolled
# (double), table float, table q16 and unrolled q16 code, and a general-path
# model (tests/be/gauss.fcl) in double (fz_eval.c, -lm) and in float
# (--real float: fz_eval_f.c, -lm), in one build,
# knowing only what `fclc compile` prints: the function to call and its
# header (the "call:" line), and the words to add to the compile line
# ("compile and link with:"), each word used once; for C++ the .c files
# compiled by the C compiler, as the "from C++" line says, and linked with g++.  The
# programs are written from those lines (inputs set by position, the first
# output read by position), built with -Wall -Wextra -Werror, and must agree:
# every FLmRB variant within its precision's bound of the double table code
# at 200 inputs over the ranges, the general-path model with fclc eval
# (double within 1e-8, float within 1e-4 of its output's range, 10).
. tests/be_lib.inc
be_need_fclc
be_workdir link
fail() { echo "FAIL: $*"; exit 1; }
M=models/flmrb.fcl

# variant: --emit, --real, output file
for v in table:double:t unrolled:double:u table:float:tf table:q16:tq unrolled:q16:uq; do
  IFS=: read -r k real out <<EOT
$v
EOT
  $FCLC compile $M -o $D/$out.c --emit $k --real $real 2>$D/$out.log ||
    fail "fclc compile --emit $k --real $real: $(cat $D/$out.log)"
done
$FCLC compile tests/be/gauss.fcl -o $D/g.c 2>$D/g.log || fail "gauss.fcl: $(cat $D/g.log)"
grep -q "general path" $D/g.log || fail "gauss.fcl did not take the general path"
$FCLC compile tests/be/gauss.fcl -o $D/gf.c --real float 2>$D/gf.log || fail "gauss.fcl --real float: $(cat $D/gf.log)"
grep -q "fz_eval_f.c" $D/gf.log || fail "gauss.fcl --real float does not link fz_eval_f.c: $(cat $D/gf.log)"

# what the summaries say: the calls, and the words (each once)
cat $D/t.log $D/u.log $D/tf.log $D/tq.log $D/uq.log $D/g.log $D/gf.log >$D/all.log
words() { # words PREFIX: the words after PREFIX on the lines that start with it, once each
  sed -n "s/^fclc: $1 //p" $D/all.log | tr ' ' '\n' | awk '
    $0 == "" { next }
    $0 == "-I" || $0 == "-x" { flag = $0; next }
    flag != "" { w = flag " " $0; flag = "" } flag == "" && w == "" { w = $0 }
    { if (!(w in seen)) { seen[w] = 1; printf "%s ", w } w = "" }'
}
cwords=$(words 'compile and link with:')
[ -n "$cwords" ] || fail "no 'compile and link with:' line"
# C++: the same words, the .c files compiled by the C compiler as the
# "from C++" line says, their objects linked with g++
grep -q '^fclc: from C++: compile the .c files with a C compiler' $D/all.log || fail "no 'from C++' line"

# the program: one eval per call line, in the order compiled; the type of
# each from its "wrote" line
sed -n 's/^fclc: call: void \([A-Za-z0-9_]*\)_eval(.*); from \(.*\)$/\1 \2/p' $D/all.log >$D/calls.txt
sed -n 's/^fclc: wrote .*, --emit [a-z]*, \([a-z0-9]*\).*/\1/p' $D/all.log >$D/types.txt
[ "$(wc -l <$D/calls.txt)" -eq 7 ] && [ "$(wc -l <$D/types.txt)" -eq 7 ] || fail "expected 7 call and wrote lines"
paste -d ' ' $D/calls.txt $D/types.txt | awk -v gen="$1" '
  BEGIN { print "#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>" }
  { name[NR] = $1; hdr[NR] = $2; type[NR] = $3 == "q16" ? "int32_t" : $3; n = NR
    printf "#include \"%s\"\n", $2 }
  END {
    print "static double run(int k, const double *x, int nin)\n{\n  double y = 0;\n  switch (k) {"
    for (i = 1; i <= n; i++) {
      printf "  case %d: {\n    %s_inputs in;\n    %s_outputs out;\n    %s v[8], w;\n", i - 1, name[i], name[i], type[i]
      printf "    int j;\n    memset(&out, 0, sizeof out);\n    for (j = 0; j < nin; j++)\n"
      if (type[i] == "int32_t")
        printf "      v[j] = (int32_t)floor(x[j] * 65536.0 + 0.5);\n"
      else
        printf "      v[j] = (%s)x[j];\n", type[i]
      printf "    memcpy(&in, v, sizeof in);\n    %s_eval(&in, &out);\n    memcpy(&w, &out, sizeof w);\n", name[i]
      printf "    y = %s;\n    break;\n  }\n", type[i] == "int32_t" ? "w / 65536.0" : "(double)w"
    }
    print "  }\n  return y;\n}\n"
    printf "int main(int argc, char **argv)\n{\n  double x[3];\n  int i, k;\n  (void)argc;\n"
    printf "  if (argv[1]) { /* the general-path model at one point: double, float */\n"
    printf "    x[0] = atof(argv[1]);\n    printf(\"%%.9g %%.9g\\n\", run(%d, x, 1), run(%d, x, 1));\n    return 0;\n  }\n", n - 2, n - 1
    printf "  srand(7);\n  for (i = 0; i < 200; i++) {\n"
    printf "    x[0] = -0.7 + 0.75 * rand() / (double)RAND_MAX;\n"
    printf "    x[1] = -3.5 + 7.0 * rand() / (double)RAND_MAX;\n"
    printf "    x[2] = -20.0 + 40.0 * rand() / (double)RAND_MAX;\n"
    printf "    for (k = 1; k < %d; k++) {\n", n - 2
    printf "      double ref = run(0, x, 3), d = fabs(run(k, x, 3) - ref), tol = k == 1 ? 1e-12 : k == 2 ? 2e-6 : 1e-4;\n"
    printf "      if (!(d <= tol)) {\n        printf(\"variant %%d differs by %%g at %%g %%g %%g\\n\", k, d, x[0], x[1], x[2]);\n"
    printf "        return 1;\n      }\n    }\n  }\n  printf(\"agree\\n\");\n  return 0;\n}\n"
  }' >$D/app.c
cp $D/app.c $D/app.cpp

# shellcheck disable=SC2086 # the words are meant to split
$CC -std=c99 -Wall -Wextra -Werror -o $D/app_c $D/app.c $cwords ||
  fail "the C program does not build from: $cwords"
out=$($D/app_c) || fail "C program: $out"
echo "C:   $CC app.c $cwords: $out"
if command -v g++ >/dev/null 2>&1; then
  inc= objs= libs= n=0
  for w in $cwords; do
    case $w in
    -I) next=inc ;;
    *.c) n=$((n + 1))
         # shellcheck disable=SC2086
         $CC -c $inc "$w" -o $D/obj$n.o || fail "cc -c $inc $w"
         objs="$objs $D/obj$n.o" ;;
    -*) libs="$libs $w" ;;
    *) [ "$next" = inc ] && inc="$inc -I $w"; next= ;;
    esac
  done
  # shellcheck disable=SC2086
  g++ -std=c++11 -Wall -Wextra -Werror -I $D -o $D/app_cxx $D/app.cpp $objs $libs ||
    fail "the C++ program does not build from the objects of: $cwords"
  out=$($D/app_cxx) || fail "C++ program: $out"
  echo "C++: cc -c $inc (each .c), g++ app.cpp OBJECTS$libs: $out"
else
  echo "(no g++: the C++ half skipped)"
fi
# the general-path model against fclc eval
printf 'x\n0.3\n' >$D/g.fld
want=$($FCLC eval tests/be/gauss.fcl $D/g.fld | awk 'NR == 2 { print $2 }')
got=$($D/app_c 0.3)
echo "$got" | awk -v a="$want" '{ d = a - $1; f = a - $2
  exit !(d < 1e-8 && d > -1e-8 && f < 1e-3 && f > -1e-3) }' ||
  fail "the general-path model gives (double, float) $got, fclc eval $want"
echo "general path at x = 0.3: fclc eval $want, double and float: $got"
be_done
echo "ok"
