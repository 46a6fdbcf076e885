#!/bin/sh
# lib_symbols: build/libfclc.a links like any library.
#  - every global symbol it defines starts with an approved prefix (fclc_ or
#    fz_), so it cannot clash with a program's own names;
#  - every function libfclc.h and fileio.h declare is defined in it;
#  - a client that includes libfclc.h alone and defines names the front end
#    uses internally (diag_error with evsim's signature, arena_new,
#    list_push, sema_file, cmd_check) links with it and loads and
#    evaluates models/flmrb.fcl.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_cmd nm
need_built build/libfclc.a
CC=${CC:-cc}
d=build/tests/lib_symbols.d
rm -rf $d && mkdir -p $d || exit 1
fail=0
nm -g --defined-only build/libfclc.a | awk 'NF >= 3 { print $3 }' | sort -u >$d/defined
bad=$(grep -Ev '^(fclc_|fz_)' $d/defined)
if [ -n "$bad" ]; then
  echo "FAIL: global symbols without an approved prefix (fclc_, fz_):"
  echo "$bad" | sed 's/^/    /'
  fail=1
else
  echo "ok   $(wc -l <$d/defined) global symbols, all fclc_ or fz_"
fi
for f in $(sed -n 's/^[a-zA-Z].*[ *]\(fclc_[a-z_]*\)(.*/\1/p' fclc/libfclc.h fclc/fileio.h); do
  grep -qx "$f" $d/defined || { echo "FAIL: $f is declared in the public headers but not defined"; fail=1; }
done
cat >$d/client.c <<'C'
#include <stdio.h>
#include <stdlib.h>
#include "libfclc.h"
#include "fz_eval.h"
/* names the front end uses inside: the library must not export them */
void diag_error(const char *file, long line, const char *fmt, ...);
void diag_error(const char *file, long line, const char *fmt, ...) { (void)file, (void)line, (void)fmt; abort(); }
void *arena_new(void);
void *arena_new(void) { abort(); }
void list_push(void);
void list_push(void) { abort(); }
int sema_file(void);
int sema_file(void) { abort(); }
int cmd_check(int argc, char **argv);
int cmd_check(int argc, char **argv) { (void)argc, (void)argv; abort(); }
int main(int argc, char **argv) {
  fclc_options o = {0};
  o.show = FCLC_SHOW_ERRORS;
  fclc_configure(&o);
  const fz_model *m = fclc_load(argc > 1 ? argv[1] : "models/flmrb.fcl", NULL);
  if (!m || m->ninputs != 3 || m->nrules != 770 || fclc_errors() != 0) return 1;
  size_t n = fz_workspace_size(m);
  void *ws = malloc(n);
  double in[3] = {-0.3, 0.5, 2}, out[1] = {0};
  fz_options opt = {0};
  if (fz_eval(m, &opt, in, out, ws, n) != 0) return 1;
  printf("%s %s %.6f\n", fclc_version(), m->name, out[0]);
  free(ws);
  fclc_release();
  return out[0] > 0 && out[0] < 1 ? 0 : 1;
}
C
if $CC -std=c11 -Wall -Wextra -Werror -Ifclc -Iruntime $d/client.c build/libfclc.a ${TEST_LDFLAGS:-} \
     -lm -o $d/client 2>$d/err && $d/client >$d/out 2>>$d/err; then
  echo "ok   a client with its own diag_error, arena_new, ... links and evaluates: $(cat $d/out)"
else
  echo "FAIL: the client program does not build or run:"; sed 's/^/    /' $d/err; fail=1
fi
exit $fail
