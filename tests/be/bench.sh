#!/bin/sh
# tests/be/bench.sh: `make bench-backends` (part of `make bench`, not of
# `make check`).  On the same 10^5 random FLmRB inputs (uniform over the
# input ranges, fixed seed): evaluations per second and ns per evaluation of
# the table code, the unrolled code, the reference evaluator and Debian's
# fuzzylite (`fuzzylite benchmark` on the --emit fuzzylite export, as .fll),
# their ratios, the largest |error| of each against the exact output,
# instructions per evaluation under callgrind (see below) and their ratios
# to fuzzylite's, and the
# time fclc takes to compile FLmRB and a generated 100,000-rule grid.
# Prints a markdown table.
cd "$(dirname "$0")/../.." || exit 2
FCLC=build/fclc
D=build/bench/be
M=models/flmrb.fcl
N=100000
CC=${CC:-cc}
mkdir -p $D
[ -x $FCLC ] && [ -f build/libfclc.a ] || { echo "run make first"; exit 2; }

awk -v n=$N 'BEGIN { srand(20150601); print "a jerk inclination"
  for (i = 0; i < n; i++)
    printf "%.9g %.9g %.9g\n", -0.7 + 0.75 * rand(), -3.5 + 7 * rand(), -20 + 40 * rand() }' >$D/in.fld
head -n 1001 $D/in.fld >$D/in1k.fld
head -n 11001 $D/in.fld >$D/in11k.fld

$FCLC compile -q $M -o $D/bt.c --emit table --prefix bt || exit 1
$FCLC compile -q $M -o $D/bu.c --emit unrolled --prefix bu || exit 1
$CC -std=c11 -O2 -g -Iruntime -Ifclc -I$D -o $D/bench tests/be/bench.c $D/bt.c $D/bu.c \
  runtime/fz_table_d.c build/libfclc.a -lm || exit 1

fl=
if command -v fuzzylite >/dev/null 2>&1; then
  $FCLC compile $M -o $D/flmrb_fl.fcl --emit fuzzylite || exit 1
  fuzzylite -i $D/flmrb_fl.fcl -if fcl -o $D/flmrb.fll -of fll -decimals 12 >/dev/null || exit 1
  fuzzylite -i $D/flmrb.fll -if fll -o $D/fl_out.fld -of fld -d $D/in.fld -decimals 12 >/dev/null || exit 1
  fl="--fuzzylite $D/fl_out.fld"
  # sum(t) is the 3rd-to-last column of its result line, in nanoseconds
  fuzzylite benchmark $D/flmrb.fll $D/in.fld 1 >$D/fl_bench.txt 2>&1
  fl_ns=$(awk 'NR == 2 { print $(NF - 2) / '$N' }' $D/fl_bench.txt)
fi
$D/bench $M $D/in.fld $fl >$D/result.txt || exit 1
val() { awk -v k="$1" '$1 == k { print $2 }' $D/result.txt; }

# instructions per evaluation: of the generated code and fz_eval, the
# inclusive cost of the eval function under callgrind over its calls; of
# fuzzylite (whose library has no symbols to pick out), (Ir(11000 evals) -
# Ir(1000 evals)) / 10000, which counts its evaluation loop too
ir() { # ir NAME COMMAND...: total instructions of a run
  out=$D/cg.$1.out
  shift
  valgrind --tool=callgrind --callgrind-out-file=$out "$@" >/dev/null 2>&1 || { echo "?"; return; }
  awk '/^totals:|^summary:/ { print $2; exit }' $out
}
per_call() { # per_call KIND FUNCTION N: instructions per call of FUNCTION, inclusive, over N calls
  valgrind --tool=callgrind --callgrind-out-file=$D/cg.$1.out $D/bench $M $D/in.fld --only $1 $3 \
    >/dev/null 2>&1 || { echo "?"; return; }
  callgrind_annotate --inclusive=yes --show-percs=no $D/cg.$1.out 2>/dev/null |
    awk -v f="$2" -v n="$3" '{ c = $1; gsub(",", "", c) } $0 ~ ":" f " " { printf "%.0f", c / n; exit }'
}
if command -v valgrind >/dev/null 2>&1; then
  ir_t=$(per_call table bt_d_eval 10000) ir_u=$(per_call unrolled bu_d_eval 10000)
  ir_r=$(per_call ref fz_eval 1000)
  if [ -n "$fl" ]; then
    a=$(ir fl.1k fuzzylite -i $D/flmrb.fll -if fll -o $D/cg.fl1k.fld -of fld -d $D/in1k.fld)
    b=$(ir fl.11k fuzzylite -i $D/flmrb.fll -if fll -o $D/cg.fl11k.fld -of fld -d $D/in11k.fld)
    ir_f=$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.0f", (b - a) / 10000 }')
  fi
fi

# compile speed: best of 5 runs, for FLmRB and a 100,000-rule grid
sh tests/be/gen_grid.sh 5 10 >$D/grid100k.fcl
best() { # best FILE KIND: fastest of 5 compiles, in seconds
  awk -v f="$1" -v k="$2" -v fclc=$FCLC -v d=$D 'BEGIN {
    for (i = 0; i < 5; i++) {
      cmd = "t0=$(date +%s%N); " fclc " compile " f " --emit " k " -o " d "/speed.c 2>/dev/null; t1=$(date +%s%N); echo $((t1 - t0))"
      cmd | getline ns; close(cmd); if (i == 0 || ns < b) b = ns }
    printf "%.4f", b / 1e9 }'
}
c_ft=$(best $M table) c_fu=$(best $M unrolled)
c_gt=$(best $D/grid100k.fcl table) c_gu=$(best $D/grid100k.fcl unrolled)

t=$(val table_ns) u=$(val unrolled_ns) r=$(val ref_ns)
awk -v t="$t" -v u="$u" -v r="$r" -v f="${fl_ns:-}" -v et="$(val table_err)" -v eu="$(val unrolled_err)" \
    -v ef="$(val fuzzylite_err)" -v it="${ir_t:-?}" -v iu="${ir_u:-?}" -v ir="${ir_r:-?}" \
    -v iff="${ir_f:-?}" -v n=$N 'BEGIN {
  printf "FLmRB (770 rules), %d random inputs, one run (`make bench`):\n\n", n
  print "| evaluator | ns/eval | evals/s | vs fuzzylite | max abs error vs exact | instructions/eval | vs fuzzylite |"
  print "|---|---:|---:|---:|---:|---:|---:|"
  row("fclc --emit unrolled", u, eu, iu)
  row("fclc --emit table", t, et, it)
  row("fz_eval (reference)", r, "0", ir)
  if (f != "") row("fuzzylite 6.0 (Centroid 100)", f, ef, iff)
}
function row(name, ns, err, ins,   rt, ri) {
  rt = f != "" ? sprintf("%.0fx", f / ns) : "-"
  ri = (iff != "?" && ins != "?" && ins + 0 > 0) ? sprintf("%.0fx", iff / ins) : "-"
  printf "| %s | %.1f | %.3g | %s | %s | %s | %s |\n", name, ns, 1e9 / ns, rt, err, ins, ri }'
echo
awk -v a="$c_ft" -v b="$c_fu" -v c="$c_gt" -v d="$c_gu" 'BEGIN {
  print "| fclc compile | rules | table | unrolled | per rule (table) |"
  print "|---|---:|---:|---:|---:|"
  printf "| models/flmrb.fcl | 770 | %.1f ms | %.1f ms | %.1f us |\n", a * 1e3, b * 1e3, a * 1e6 / 770
  printf "| generated grid (5 inputs x 10 terms) | 100000 | %.0f ms | %.0f ms | %.2f us |\n", c * 1e3, d * 1e3, c * 1e6 / 100000 }'
