#!/bin/sh
# cli_help: every command of both programs answers --help.  The commands are
# read from each program's own usage (`fclc --help`, `evsim --help`), so a
# new command is covered without touching this test.  For each:
#  1. `P COMMAND --help` exits 0 and prints its usage on stdout, starting
#     "usage: P COMMAND", with nothing on stderr;
#  2. every option of the synopsis (the usage line and its indented
#     continuation lines) is explained on a line of its own below it
#     ("  --opt ..." or "  -x, --opt ...").
# And `P --version` exits 0 and prints "P N.N".
# PENDING lists what other work in progress still has to bring (evsim's
# help and version, fclc compile's option list); an entry that starts to
# pass fails the test, so that the list cannot go stale.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
need_built build/fclc build/evsim
PENDING="
"
d=build/tests/cli_help.d
rm -rf $d && mkdir -p $d || exit 1
fail=0 n=0
pending() { printf '%s\n' "$PENDING" | grep -qx "$1"; }
# result KEY OK WHAT: records one check, honouring PENDING
result() {
  if [ "$2" = yes ] && pending "$1"; then
    echo "FAIL $1: passes now; remove it from PENDING in tests/cli_help.sh"; fail=1
  elif [ "$2" = yes ]; then echo "ok   $1"
  elif pending "$1"; then echo "pending $1: $3"
  else echo "FAIL $1: $3"; fail=1; fi
}

for p in fclc evsim; do
  build/$p --help >$d/$p.usage 2>$d/$p.err || { echo "FAIL: $p --help exits $?"; fail=1; }
  # commands: "  fclc NAME ..." (fclc), "  NAME   what it does" (evsim)
  cmds=$( (sed -n "s/^\(usage:\)\{0,1\} *$p \([a-z][a-z-]*\).*/\2/p" $d/$p.usage
           sed -n 's/^  \([a-z][a-z-]*\)  .*/\1/p' $d/$p.usage) | sort -u)
  [ -n "$cmds" ] || { echo "FAIL: no commands found in $p --help"; fail=1; }
  for c in $cmds; do
    n=$((n + 1))
    build/$p $c --help >$d/$p-$c.out 2>$d/$p-$c.err
    rc=$?
    if [ $rc -eq 0 ] && head -n 1 $d/$p-$c.out | grep -q "^usage: $p $c" && [ ! -s $d/$p-$c.err ]; then
      result "usage:$p $c" yes
    else
      result "usage:$p $c" no "exit $rc, stdout '$(head -n 1 $d/$p-$c.out)', stderr '$(head -n 1 $d/$p-$c.err)'"
      pending "explained:$p $c" && { echo "pending explained:$p $c"; continue; }
    fi
    # the synopsis: line 1 and the indented lines right after it
    awk 'NR == 1 || (on && /^[ \t]/) { print; on = 1; next } { exit }' $d/$p-$c.out >$d/$p-$c.syn
    opts=$(tr ' ' '\n' <$d/$p-$c.syn | sed -n 's/^\[*\(-[-a-zA-Z][-a-zA-Z0-9]*\).*/\1/p' | sort -u)
    missing=
    for o in $opts; do
      grep -Eq -- "^[[:space:]]+(-[a-zA-Z], )?$o([ ,=]|$)" $d/$p-$c.out || missing="$missing $o"
    done
    if [ -z "$missing" ]; then result "explained:$p $c" yes
    else result "explained:$p $c" no "options in the synopsis but not explained:$missing"; fi
  done
  n=$((n + 1))
  v=$(build/$p --version 2>/dev/null)
  rc=$?
  if [ $rc -eq 0 ] && printf '%s\n' "$v" | grep -Eq "^$p [0-9]+\.[0-9]+"; then result "version:$p" yes
  else result "version:$p" no "exit $rc, '$v'"; fi
done
echo "$n commands and versions checked"
exit $fail
