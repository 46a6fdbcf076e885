# lib.sh: shared by the tests/eval_*.sh conformance tests (sourced).
# Sets S (the FCL corpus), needs build/fclc, and skips (77) without ../shared.
. tests/lib.sh
S=../shared/fcl-corpus
need_shared $S
need_built build/fclc
T=build/tests/${0##*/}.d
T=${T%.sh.d}.d
rm -rf "$T"; mkdir -p "$T"

# output_ranges FILE.fcl: "name lo hi" for every DEFUZZIFY with a RANGE
output_ranges() {
  awk '
    toupper($1) == "DEFUZZIFY" { v = $2; next }
    v != "" && toupper($1) == "RANGE" {
      s = $0; sub(/.*\(/, "", s); sub(/\).*/, "", s); gsub(/\.\./, " ", s)
      split(s, r, " "); print v, r[1], r[2]; v = ""
    }
    toupper($1) == "END_DEFUZZIFY" { v = "" }' "$1" | tr '\n' ' '
}

# max_err "name e row ..." lines -> the largest e
max_err() { awk '$2 == "inf" { inf = 1 } $2 + 0 > m + 0 { m = $2 + 0 } END { print inf ? "inf" : m + 0 }'; }

# le A B: A <= B as numbers (A may be inf)
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a != "inf" && a + 0 <= b + 0) }'; }

# ninputs FILE.fcl: how many VAR_INPUT declarations
ninputs() {
  awk 'toupper($1) == "VAR_INPUT" { on = 1; next } toupper($1) == "END_VAR" { on = 0 }
       on && NF { n++ } END { print n + 0 }' "$1"
}

# vs_fuzzylite SRC.fcl INPUTS.fld BASE [fclc eval options...]: runs the
# fuzzylite binary and fclc on the same inputs; prints the largest error of
# the range over the outputs (and the per-output figures on stderr).
# Returns 2 when fuzzylite fails, 3 when fclc fails (its errors in BASE.err).
vs_fuzzylite() {
  src=$1 in=$2 base=$3; shift 3
  fuzzylite -i "$src" -if fcl -o "$base.fl.fld" -of fld -d "$in" -decimals 12 >/dev/null 2>&1 || return 2
  build/fclc eval "$src" "$in" --digits 17 "$@" >"$base.out" 2>"$base.err" || return 3
  awk -f tests/eval/fldcmp.awk -v cols="$(output_ranges "$src")" "$base.out" "$base.fl.fld" >"$base.cmp"
  tr '\n' ';' <"$base.cmp" >&2
  max_err <"$base.cmp"
}

# known NAME WHAT LIST: the reason LIST gives NAME for WHAT (empty if none)
known() { awk -v f="$1" -v w="$2" '$1 == f && $2 == w { $1 = $2 = ""; sub(/^ +/, ""); print; exit }' "$3"; }
