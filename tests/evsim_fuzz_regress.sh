#!/bin/sh
# evsim_fuzz_regress (issue 15 #16): inputs that `make fuzz-evsim` found
# (or that sit at its edges) replayed through evsim itself: each must end
# with exit 0 or 1 and a message, never a crash.  tests/evsim/fuzz/trip/*
# are trip logs (--format tum-i3 when they start with 'T', fastsim when
# they start with 'c', as the fuzz target reads them), ini/* vehicle files,
# map/* --map specs on a fixed log.  Then the same inputs through the fuzz
# targets themselves, built without libFuzzer (build/evsim_fuzz_*): their
# own checks (a trip read simulates to finite numbers, the SOC never above
# 100 %) abort on a violation.
cd "$(dirname "$0")/.." || exit 2
. tests/lib.sh
E=build/evsim D=tests/evsim/fuzz O=build/tests/evsim_fuzz_regress
rm -rf $O && mkdir -p $O
fail=0 n=0
verdict() { # NAME RC
  n=$((n + 1))
  if [ "$2" -gt 1 ]; then echo "FAIL $1: exit $2"; head -n 5 $O/err; fail=1; fi
}
for f in $D/trip/*; do
  [ -f "$f" ] || continue
  case "$(head -c 1 "$f")" in T) fmt=tum-i3 ;; c) fmt=fastsim ;; *) fmt=canonical ;; esac
  $E run --vehicle tests/evsim/car.ini --format $fmt "$f" > /dev/null 2> $O/err; verdict "$f" $?
done
for f in $D/ini/*; do
  [ -f "$f" ] || continue
  $E run --vehicle "$f" tests/evsim/t_good.csv > /dev/null 2> $O/err; verdict "$f" $?
done
printf 'Time [s];Velocity [km/h]]];Coolant +500 [l/h];a-b;x*y;Ambient [\260C];I\n0;0;1;2;3;4;5\n1;10;1;2;3;4;-5\n2;20;1;2;3;4;6\n3;21;1;2;3;4;7\n' > $O/map.csv
for f in $D/map/* $D/map-seeds/*; do
  [ -f "$f" ] || continue
  $E run --vehicle tests/evsim/car.ini --map "$(cat "$f")" $O/map.csv > /dev/null 2> $O/err; verdict "$f" $?
done
echo "$n inputs replayed through evsim"
for t in trip ini map; do
  need_built build/evsim_fuzz_$t
  case $t in
  trip) files="$D/trip/*" ;;
  ini) files="$D/ini/* tests/evsim/*.ini models/*.ini" ;;
  map) files="$D/map/* $D/map-seeds/*" ;;
  esac
  set --
  for f in $files; do [ -f "$f" ] && set -- "$@" "$f"; done
  if build/evsim_fuzz_$t "$@" > /dev/null 2> $O/fuzz_$t.err; then
    echo "ok   $# inputs through the $t fuzz target"
  else
    head -n 5 $O/fuzz_$t.err; echo "FAIL: the $t fuzz target on its kept inputs"; fail=1
  fi
done
exit $fail
