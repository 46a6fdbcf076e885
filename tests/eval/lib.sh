# lib.sh: shared by the tests/eval_*.sh conformance tests (sourced).
# Sets S (the FCL corpus), needs build/fclc, and skips (77) without ../shared.
S=../shared/fcl-corpus
if [ ! -d ../shared ]; then echo "skip: ../shared (the FCL corpus) is absent"; exit 77; fi
[ -x build/fclc ] || { echo "build/fclc is missing (run make)"; exit 1; }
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
