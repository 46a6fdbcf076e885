# be_lib.inc: shell functions for tests/be_*.sh (sourced; not a test itself).
#
# be_build DIR MODEL [fclc compile options]: compiles MODEL with both C back
# ends (prefixes be_t, be_u) into DIR, builds the generated code with the
# strict flags the generated code promises (gcc or $CC), and links
# DIR/agree, the agreement harness of tests/unit/be_agree.c, for the --real
# given (double, float or q16).
# It links build/libfclc.a with TEST_LDFLAGS (make check passes its LDFLAGS:
# with SAN=1 the library is instrumented and needs the sanitizer runtimes).
. tests/lib.sh
FCLC=${FCLC:-build/fclc}
BE=build/tests/be
CC=${CC:-cc}
STRICT="-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wfloat-equal -Wcast-qual -Wvla -Wundef -Wdouble-promotion -Werror"

be_need_fclc() {
  need_built "$FCLC" build/libfclc.a
}

be_ctype() { # be_ctype REAL: the C type of --real REAL
  case $1 in q16) echo int32_t ;; *) echo $1 ;; esac
}
be_tag() { # be_tag REAL: the symbol tag of --real REAL
  case $1 in double) echo d ;; float) echo f ;; *) echo $1 ;; esac
}

be_engine() { # the table engines and the harness, once per real type
  mkdir -p $BE
  for real in double float q16; do
    o=$BE/agree_$real.o
    q=
    [ $real = q16 ] && q=-DBE_Q16
    if ! [ -f $o ] || ! [ $o -nt tests/unit/be_agree.c ] || ! [ $o -nt tests/unit/check.h ]; then
      # written beside and renamed: other make check runs may share build/
      $CC -std=c11 -O2 -DBE_REAL=$(be_ctype $real) $q -Iruntime -Ifclc -Itests/unit \
        -c tests/unit/be_agree.c -o $o.$$ && mv $o.$$ $o || return 1
    fi
    e=$BE/fz_table_$(be_tag $real).o s=runtime/fz_table_$(be_tag $real).c
    if ! [ -f $e ] || ! [ $e -nt $s ] || ! [ $e -nt runtime/fz_table_impl.h ]; then
      $CC $STRICT -O2 -Iruntime -c $s -o $e.$$ && mv $e.$$ $e || return 1
    fi
  done
}

be_build() {
  dir=$1 model=$2
  shift 2
  mkdir -p "$dir" || return 1
  be_engine || return 1
  real=double
  case " $* " in *" --real float "*) real=float ;; *" --real q16 "*) real=q16 ;; esac
  q=
  [ $real = q16 ] && q=-DBE_Q16
  $FCLC compile -q "$model" -o "$dir/t.c" --emit table --prefix be_t "$@" || return 1
  # BE_UNROLLED_AS_TABLE: a model the unrolled back end refuses (q16) is
  # checked through its table code alone
  u=unrolled
  [ -n "${BE_UNROLLED_AS_TABLE:-}" ] && u=table
  $FCLC compile -q "$model" -o "$dir/u.c" --emit $u --prefix be_u "$@" || return 1
  $CC $STRICT -O2 -Iruntime -c "$dir/t.c" -o "$dir/t.o" || return 1
  $CC $STRICT -O2 -Iruntime -c "$dir/u.c" -o "$dir/u.o" || return 1
  $CC -std=c11 -O2 -DBE_REAL=$(be_ctype $real) -DBE_TAG=$(be_tag $real) $q -Iruntime -I"$dir" \
    -Itests/unit -c tests/unit/be_glue.c -o "$dir/glue.o" || return 1
  $CC ${TEST_LDFLAGS:-} -o "$dir/agree" $BE/agree_$real.o "$dir/glue.o" "$dir/t.o" "$dir/u.o" \
    $BE/fz_table_$(be_tag $real).o build/libfclc.a -lm
}

# be_path FILE: which path the generated C took ("fast" or "general")
be_path() {
  if sed -n 2p "$1" | grep -q '^/\* Fast path'; then echo fast; else echo general; fi
}

# be_fldcmp TOL MODEL.fcl A.fld B.fld: compares the output columns of two FLD
# files (same rows, same header) and prints "BAD KNOWN WORST ROWS": values
# further apart than TOL times the output's RANGE width (read from MODEL's
# DEFUZZIFY blocks), rows where A is nan and B the output's DEFAULT (KNOWN:
# fuzzylite returns nan when rules fire but no sample point falls inside
# their terms), the largest scaled difference and the number of rows.
be_fldcmp() {
  awk -v tol="$1" '
    FNR == 1 { file++ }
    file == 1 && /^DEFUZZIFY/ { v = $2 }
    file == 1 && /RANGE :=/ && v != "" { gsub(/[();]/, ""); w[v] = $5 - $3 }
    file == 1 && /DEFAULT :=/ && v != "" { gsub(/;/, ""); def[v] = $3 }
    file == 1 && /^END_DEFUZZIFY/ { v = "" }
    file == 2 && FNR == 1 { for (i = 1; i <= NF; i++) col[i] = $i; next }
    file == 2 { for (i = 1; i <= NF; i++) a[FNR, i] = $i; rows = FNR; next }
    file == 3 && FNR == 1 { next }
    file == 3 { for (i = 1; i <= NF; i++) if (col[i] in w) {
                  x = a[FNR, i]; y = $i
                  if (x == "nan" && y != "nan" && (col[i] in def) && y + 0 == def[col[i]] + 0) { known++; continue }
                  if ((x == "nan") != (y == "nan")) { bad++; continue }
                  if (x == "nan") continue
                  d = (x - y) / (w[col[i]] > 0 ? w[col[i]] : 1); if (d < 0) d = -d
                  if (d > worst) worst = d; if (d > tol) bad++ } }
    END { printf "%d %d %.3g %d\n", bad + 0, known + 0, worst + 0, rows - 1 }' "$2" "$3" "$4"
}

# be_models [flmrb]: the models to test, one "FILE BLOCK" line each (BLOCK is
# - for a file with one FUNCTION_BLOCK): models/flmrb.fcl when asked, then
# every corpus file the front end accepts, each block of a file with several.
be_models() {
  [ "$1" = flmrb ] && echo "models/flmrb.fcl -"
  [ -d ../shared/fcl-corpus ] || return 0
  # the corpus list is the same for every be_ test: made once per fclc build
  cache=$BE/corpus-models.txt
  if ! [ -f $cache ] || ! [ $cache -nt "$FCLC" ]; then
    mkdir -p $BE
    for f in $(find ../shared/fcl-corpus -name '*.fcl' | sort); do
      $FCLC check "$f" >/dev/null 2>&1 || continue
      blocks=$(sed -n 's/^[[:space:]]*FUNCTION_BLOCK[[:space:]]\{1,\}\([A-Za-z_][A-Za-z0-9_]*\).*/\1/p' "$f")
      [ "$(echo "$blocks" | wc -l)" -gt 1 ] || blocks=-
      for b in $blocks; do echo "$f $b"; done
    done >$cache.$$ && mv $cache.$$ $cache
  fi
  cat $cache
}

# be_inputs EXPORT.fcl SEED N: an FLD file of N rows uniform over the RANGE
# of each FUZZIFY block of a fuzzylite export (which always states them).
be_inputs() {
  awk -v seed="$2" -v n="$3" '
    /^FUZZIFY/ { v = $2 }
    /RANGE :=/ && v != "" { gsub(/[();]/, ""); lo[v] = $3; hi[v] = $5; names[++k] = v; v = "" }
    END { srand(seed); h = names[1]; for (i = 2; i <= k; i++) h = h " " names[i]; print h
          for (r = 0; r < n; r++) { s = ""
            for (i = 1; i <= k; i++) s = s (i > 1 ? " " : "") sprintf("%.9g", lo[names[i]] + (hi[names[i]] - lo[names[i]]) * rand())
            print s } }' "$1"
}

# be_clang FILE...: the strict flags under clang too, when it is installed
be_clang() {
  command -v clang >/dev/null 2>&1 || return 0
  clang $STRICT -Iruntime -fsyntax-only "$@"
}

# be_workdir NAME: a fresh directory for one run of a test ($BE/NAME.PID, so
# that make check runs sharing build/ do not collide); be_done removes it
# when the test passed (a failed run leaves it for a look).
be_workdir() {
  D=$BE/$1.$$
  rm -rf "$D"
  mkdir -p "$D"
}
be_done() {
  rm -rf "$D"
}
