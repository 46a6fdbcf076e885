#!/bin/sh
# evsim compare A B (issue 12): two models (--fis twice) or two vehicles
# (--vehicle twice) on the demo trip, in the layout of Tables 3-6 with a
# third column B - A:
#  1. each column is what `evsim run` gives that model or vehicle (Table 5's
#     traction, braking, regenerated and mechanical energy and Table 6's
#     battery energies, to the printed digits), and B - A is the difference
#     of the two runs, rounded as printed;
#  2. a model against itself: every B - A is zero;
#  3. two vehicles (the LEAF and a copy 400 kg heavier): the traction energy
#     of each is its own run's, and the heavier one's is larger;
#  4. usage errors (exit 2): a third --fis or --vehicle; --regen in the
#     default fuzzy-vs-full mode.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
E=build/evsim V=models/leaf2011.ini T=examples/trips/demo.csv M=models/flmrb.fcl
O=build/tests/evsim_compare_ab
need_built $E
rm -rf $O && mkdir -p $O
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }

# B: the FLmRB with the two rules that govern most of the demo's braking
# raised two terms (README: Retuning the FLmRB for a heavier car, step 8)
sed -e '/RULE 730 :/s/R6;/R8;/' -e '/RULE 731 :/s/R6;/R8;/' $M > $O/b.fcl
cmp -s $M $O/b.fcl && bad "the edit of rules 730 and 731 did nothing"
# a heavier vehicle, its map beside it
cp models/leaf2011_motor.csv $O/ &&
  sed 's/^mass_kg = 1761 .*/mass_kg = 2161/' $V > $O/heavy.ini
grep -q '^mass_kg = 2161$' $O/heavy.ini || bad "heavy.ini"

# the three numbers of a compare row: A B B-A
row() { # file label-regex
  awk -v re="$2" '$0 ~ re { print $(NF - 2), $(NF - 1), $NF; exit }' "$1"
}
# Table 6 rows are "simulated  A  -  B  -  B-A" under their heading
row6() { # file heading
  awk -v h="$2" 'index($0, h) { f = 1; next } f && $1 == "simulated" { print $2, $4, $6; exit }' "$1"
}
json() { # file key
  sed -n "s/^ *\"$2\": \([^,]*\),*\$/\1/p" "$1"
}
# same(x, y, digits): x printed with d decimals equals y rounded to d
same() {
  awk -v x="$1" -v y="$2" -v d="$3" 'BEGIN { exit !(x != "" && sprintf("%.*f", d, x) == sprintf("%.*f", d, y)) }'
}
# the delta printed (d decimals) is run's B - run's A, rounded
delta_ok() { # runA runB delta digits
  awk -v a="$1" -v b="$2" -v c="$3" -v d="$4" 'BEGIN { e = b - a - c; if (e < 0) e = -e; exit !(c != "" && e <= 0.51 * 10 ^ -d) }'
}

check_cols() { # compare-output jsonA jsonB what
  cf=$1 na=$2 nb=$3 what=$4 bad0=$fail
  for spec in "Traction energy:traction_kwh:2" "Braking energy:braking_kwh_total:2" \
              "Recovered by regen:regenerative_braking_kwh:2" "Mechanical brake:mechanical_brake_kwh:2"; do
    label=${spec%%:*} rest=${spec#*:}; key=${rest%%:*} d=${rest#*:}
    set -- $(row $cf "$label"); a=${1:-} b=${2:-} c=${3:-}
    if [ "$key" = braking_kwh_total ]; then # Table 5's braking: regenerated + mechanical
      ja=$(awk -v x="$(json $O/$na.json mechanical_brake_kwh)" -v y="$(json $O/$na.json regenerative_braking_kwh)" 'BEGIN { print x + y }')
      jb=$(awk -v x="$(json $O/$nb.json mechanical_brake_kwh)" -v y="$(json $O/$nb.json regenerative_braking_kwh)" 'BEGIN { print x + y }')
    else
      ja=$(json $O/$na.json $key) jb=$(json $O/$nb.json $key)
    fi
    same "$a" "$ja" $d && same "$b" "$jb" $d && delta_ok "$ja" "$jb" "$c" $d ||
      bad "$what: '$label' reads A '$a' B '$b' B-A '$c'; run gives $ja and $jb"
  done
  for spec in "Energy recovered (eq 19):battery_recovered_kwh" "Total energy (eq 20):battery_total_kwh"; do
    label=${spec%%:*} key=${spec#*:}
    set -- $(row6 $cf "$label"); a=${1:-} b=${2:-} c=${3:-}
    ja=$(json $O/$na.json $key) jb=$(json $O/$nb.json $key)
    same "$a" "$ja" 2 && same "$b" "$jb" 2 && delta_ok "$ja" "$jb" "$c" 3 ||
      bad "$what: '$label' reads A '$a' B '$b' B-A '$c'"
  done
  [ $fail -eq $bad0 ]
}
run_json() { # name args...
  n=$1; shift
  $E run --json "$@" $T > $O/$n.json 2> $O/$n.err || bad "evsim run $*"
}

# 1. two models
run_json a --vehicle $V --fis $M
run_json b --vehicle $V --fis $O/b.fcl
$E compare --vehicle $V --fis $M --fis $O/b.fcl $T > $O/ab.txt 2> $O/ab.err || bad "compare --fis A --fis B"
grep -q '^  Recovered by regen' $O/ab.txt && check_cols $O/ab.txt a b "two models" &&
  ok "--fis A --fis B: each column is run's, B - A their difference (regenerated $(row $O/ab.txt 'Recovered by regen'))"
set -- $(row $O/ab.txt "Recovered by regen")
awk -v c="${3:-}" 'BEGIN { exit !(c + 0 > 0.02) }' && ok "and the edit shows: regenerated +${3#+} kWh" ||
  bad "raising rules 730-731 should regenerate more on the demo: B - A '${3:-}'"

# 2. a model against itself
$E compare --vehicle $V --fis $M --fis $M $T > $O/aa.txt 2>&1 || bad "compare --fis A --fis A"
nz=$(awk '/B - A/ { t = 1; next } t && /^  / && $NF ~ /^[-+][0-9.]+$/ && $NF + 0 != 0 { n++ } END { print n + 0 }' $O/aa.txt)
nd=$(awk '$NF ~ /^[-+]0(\.0+)?$/ { n++ } END { print n + 0 }' $O/aa.txt)
[ "$nz" -eq 0 ] && [ "$nd" -ge 10 ] && ok "a model against itself: $nd deltas, all zero" ||
  bad "a model against itself: $nz nonzero deltas of $nd"

# 3. two vehicles
run_json leaf --vehicle $V --fis $O/b.fcl
run_json heavy --vehicle $O/heavy.ini --fis $O/b.fcl
$E compare --vehicle $V --vehicle $O/heavy.ini --fis $O/b.fcl $T > $O/vv.txt 2> $O/vv.err ||
  bad "compare --vehicle A --vehicle B"
check_cols $O/vv.txt leaf heavy "two vehicles" && {
  set -- $(row $O/vv.txt "Traction energy")
  awk -v c="${3:-}" 'BEGIN { exit !(c + 0 > 0.1) }' && ok "--vehicle A --vehicle B: each column is run's; 400 kg more: traction $1 -> $2 kWh" ||
    bad "the heavier car's traction energy: B - A '${3:-}'"
}

# 4. usage errors
for args in "--fis $M --fis $M --fis $M" "--vehicle $V --vehicle $V" "--regen none"; do
  $E compare --vehicle $V $args $T > $O/u.out 2> $O/u.err
  rc=$?
  [ $rc -eq 2 ] && grep -q 'error:' $O/u.err && ok "compare $args: usage error ($(sed 's/.*error: //' $O/u.err | head -1 | cut -c1-60)...)" ||
    bad "compare $args: exit $rc"
done
exit $fail
