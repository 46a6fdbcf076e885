#!/bin/sh
# evsim_help (issue 9): every command answers --help with its usage and
# every option explained, on stdout, exit 0 (run, compare and fit-battery
# said "unknown option" and exited 2); evsim --help and --version exit 0.
# An option is explained when a line of the help starts with it ("  --x");
# the options named in the usage lines must all be.  gap's help explains
# --force, --bic-min, --fit-voltage, --no-torque and --quiet and lists the
# twelve effects.  A misspelt option gets "did you mean" the one meant.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim O=build/tests/evsim_help
rm -rf $O && mkdir -p $O
fail=0
for c in run compare fit-battery gap synth; do
  $E $c --help > $O/$c.txt 2> $O/$c.err
  rc=$?
  if [ $rc -ne 0 ] || [ -s $O/$c.err ] || ! head -n 1 $O/$c.txt | grep -q "^usage: evsim $c "; then
    echo "FAIL $c --help: exit $rc"; cat $O/$c.err; fail=1; continue
  fi
  # the options of the usage lines (up to the first line that is not one)
  opts=$(awk 'NR == 1 || /^          / { print; next } { exit }' $O/$c.txt |
         grep -o -- '[[ ]-[-a-z0-9]*' | cut -c2- | sort -u)
  missing=
  for o in $opts; do
    grep -q -- "^  $o\b" $O/$c.txt || missing="$missing $o"
  done
  n=$(echo $opts | wc -w)
  if [ -n "$missing" ]; then echo "FAIL $c --help: not explained:$missing"; fail=1
  else echo "ok   $c --help: exit 0, $n options in the usage, each explained"; fi
done
for o in --force --bic-min --fit-voltage --no-torque --quiet; do
  grep -q -- "^  $o " $O/gap.txt || { echo "FAIL: gap --help does not explain $o"; fail=1; }
done
for e in aux_load aux_temperature regen_cutoff_speed regen_power_cap mass rolling_resistance \
         drag grade_offset time_lag battery_resistance capacity motor_efficiency; do
  grep -qw "$e" $O/gap.txt || { echo "FAIL: gap --help does not list $e"; fail=1; }
done
$E --help > $O/main.txt && grep -q "^usage: evsim COMMAND" $O/main.txt || { echo "FAIL: evsim --help"; fail=1; }
v=$($E --version) && echo "$v" | grep -Eq '^evsim [0-9]+\.[0-9]+' && echo "ok   --version: $v" ||
  { echo "FAIL: --version: '$v'"; fail=1; }
# a usage error still exits 2, with the hint
$E run --vehicle x.ini --bogus t.csv > /dev/null 2> $O/bad.err
rc=$?
[ $rc -eq 2 ] && grep -q "evsim run --help tells more" $O/bad.err && echo "ok   a bad option: exit 2, $(cat $O/bad.err)" ||
  { echo "FAIL: bad option: exit $rc"; cat $O/bad.err; fail=1; }
# a misspelt option names the one meant, for every command; a known
# option without its value says so
for t in "run --vehicel --vehicle" "compare --sco0 --soc0" "batch --resum --resume" \
         "summary --jsn --json" "fit-battery --validat --validate" "tune --lamda --lambda" \
         "gap --efects --effects" "synth --sed --seed" "lint --stric --strict" \
         "fit-motor --irn --iron"; do
  set -- $t
  $E $1 $2 > /dev/null 2> $O/typo.err
  rc=$?
  [ $rc -eq 2 ] && grep -q "unknown option '$2'; did you mean '$3'?" $O/typo.err ||
    { echo "FAIL: $1 $2: exit $rc"; cat $O/typo.err; fail=1; }
done
[ $fail -eq 0 ] && echo "ok   a misspelt option names the one meant (10 commands)"
$E run --zzz > /dev/null 2> $O/far.err
grep -q "unknown option '--zzz' (evsim run" $O/far.err || { echo "FAIL: --zzz"; cat $O/far.err; fail=1; }
$E run --vehicle > /dev/null 2> $O/val.err
grep -q "^evsim: error: --vehicle needs a value" $O/val.err && echo "ok   $(cat $O/val.err)" ||
  { echo "FAIL: --vehicle without its value"; cat $O/val.err; fail=1; }
exit $fail
