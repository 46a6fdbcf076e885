#!/bin/sh
# evsim_fuzz_regress (issue 15 #16): inputs that `make fuzz-evsim` found
# (or that sit at its edges) replayed through evsim itself: each must end
# with exit 0 or 1 and a message, never a crash.  tests/evsim/fuzz/trip/*
# are trip logs (--format tum-i3 when they start with 'T', as the fuzz
# target reads them), ini/* vehicle files, map/* --map specs on a fixed log.
cd "$(dirname "$0")/.." || exit 2
E=build/evsim D=tests/evsim/fuzz O=build/tests/evsim_fuzz_regress
rm -rf $O && mkdir -p $O
fail=0 n=0
verdict() { # NAME RC
  n=$((n + 1))
  if [ "$2" -gt 1 ]; then echo "FAIL $1: exit $2"; head -n 5 $O/err; fail=1; fi
}
for f in $D/trip/*; do
  [ -f "$f" ] || continue
  fmt=canonical; [ "$(head -c 1 "$f")" = T ] && fmt=tum-i3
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
echo "$n inputs replayed"
exit $fail
