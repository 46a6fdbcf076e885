# be_lib.inc: shell functions for tests/be_*.sh (sourced; not a test itself).
#
# be_build DIR MODEL [fclc compile options]: compiles MODEL with both C back
# ends (prefixes be_t, be_u) into DIR, builds the generated code with the
# strict flags the generated code promises (gcc or $CC), and links
# DIR/agree, the agreement harness of tests/unit/be_agree.c.
FCLC=${FCLC:-build/fclc}
BE=build/tests/be
CC=${CC:-cc}
STRICT="-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Werror"

be_need_fclc() {
  [ -x "$FCLC" ] || { echo "no $FCLC: run make first"; exit 77; }
  [ -f build/libfclc.a ] || { echo "no build/libfclc.a: run make check"; exit 77; }
}

be_engine() { # the table engine and the harness, once per real type
  mkdir -p $BE
  for real in double float; do
    o=$BE/agree_$real.o
    [ -f $o ] && [ $o -nt tests/unit/be_agree.c ] && continue
    $CC -std=c11 -O2 -DBE_REAL=$real -Iruntime -Ifclc -Itests/unit -c tests/unit/be_agree.c \
      -o $o || return 1
  done
  [ -f $BE/fz_table.o ] && [ $BE/fz_table.o -nt runtime/fz_table.c ] && return 0
  $CC $STRICT -O2 -Iruntime -c runtime/fz_table.c -o $BE/fz_table.o
}

be_build() {
  dir=$1 model=$2
  shift 2
  mkdir -p "$dir" || return 1
  be_engine || return 1
  real=double
  case " $* " in *" --real float "*) real=float ;; esac
  $FCLC compile "$model" -o "$dir/t.c" --emit table --prefix be_t "$@" || return 1
  $FCLC compile "$model" -o "$dir/u.c" --emit unrolled --prefix be_u "$@" || return 1
  $CC $STRICT -O2 -Iruntime -c "$dir/t.c" -o "$dir/t.o" || return 1
  $CC $STRICT -O2 -Iruntime -c "$dir/u.c" -o "$dir/u.o" || return 1
  $CC -std=c11 -O2 -DBE_REAL=$real -Iruntime -I"$dir" -Itests/unit -c tests/unit/be_glue.c \
    -o "$dir/glue.o" || return 1
  $CC -o "$dir/agree" $BE/agree_$real.o "$dir/glue.o" "$dir/t.o" "$dir/u.o" $BE/fz_table.o \
    build/libfclc.a -lm
}

# be_path FILE: which path the generated C took ("fast" or "general")
be_path() {
  if sed -n 2p "$1" | grep -q '^/\* Fast path'; then echo fast; else echo general; fi
}
