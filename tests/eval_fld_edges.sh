#!/bin/sh
# FLD files as other tools write them (issue 15): a UTF-8 byte order mark,
# CR-only and CRLF line ends, numerals longer than any buffer, numbers that
# underflow (read as the nearest double) or overflow (an error that says
# so), and bad fields of a megabyte (the message quotes 40 bytes of it, the
# line is shown as a window around it).
# Model tests/eval/two_outputs.fcl: a and b on [0, 1]; `a b` = `1 1` gives
# `y z` = `5 6.66666667`.
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
T=build/tests/eval_fld_edges.d
rm -rf $T; mkdir -p $T
M=tests/eval/two_outputs.fcl
fail=0

good() { # name, input (printf format), expected last line of the output
  printf "$2" >$T/$1.fld
  if ! build/fclc eval $M $T/$1.fld >$T/$1.out 2>$T/$1.err; then
    echo "FAIL $1: exit $?"; head -3 $T/$1.err; fail=1
  elif [ "$(tail -1 $T/$1.out)" != "$3" ] || [ -s $T/$1.err ]; then
    echo "FAIL $1: got '$(tail -1 $T/$1.out)', expected '$3'"; head -3 $T/$1.err; fail=1
  else echo "ok   $1"; fi
}
good bom '\357\273\277a b\n1 1\n' '1 1 5 6.66666667'
good cr_only 'a b\r0 0\r1 1\r' '1 1 5 6.66666667'
good crlf 'a b\r\n0 0\r\n1 1\r\n' '1 1 5 6.66666667'
good mixed_ends 'a b\r\n0 0\r1 1\n' '1 1 5 6.66666667'
# a 300-digit numeral for 1 (strtod reads it whole; it used to be "not a number")
one=$(awk 'BEGIN { s = "0."; for (i = 0; i < 300; i++) s = s "9"; print s }')
good long_numeral "a b\n$one 1\n" '1 1 5 6.66666667'
# underflow: 1e-400 reads as 0 (no rule on a fires: y takes its DEFAULT -1)
good underflow 'a b\n1e-400 1\n' '0 1 -1 6.66666667'

. tests/eval/fld_bad.inc
bad overflow 'a b\n1e999 1\n' \
  "$T/overflow.fld:2:1: error: column 'a': number out of range (beyond +-1.8e308): '1e999'"
# line numbers count every kind of line end
bad cr_only_line 'a b\r0 0\r1 x\r' "$T/cr_only_line.fld:3:3: error: column 'b' is not a number: 'x'"
bad bom_unknown '\357\273\277a c\n1 1\n' "$T/bom_unknown.fld:1:6: error: unknown column 'c': not a variable of 'T'"

# a bad field of 1 MB: quoted in 40 bytes, its line shown as a window of it
awk 'BEGIN { s = "x"; while (length(s) < 1048576) s = s s; print "a b"; print "1 " s }' >$T/huge.fld
build/fclc eval $M $T/huge.fld >$T/huge.out 2>$T/huge.err
rc=$?
want="$T/huge.fld:2:3: error: column 'b' is not a number: 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx...'"
if [ $rc -ne 1 ] || [ "$(head -1 $T/huge.err)" != "$want" ] || [ "$(wc -c <$T/huge.err)" -gt 1000 ]; then
  echo "FAIL huge_field: exit $rc, $(wc -c <$T/huge.err) bytes of diagnostics:"; head -c 300 $T/huge.err; fail=1
else echo "ok   huge_field ($(wc -c <$T/huge.err) bytes of diagnostics)"; fi
exit $fail
