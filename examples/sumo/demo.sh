#!/bin/sh
# `make sumo-demo`: the scenario of build.sh at its default size (a 5 x 5
# hilly grid, 1 km square, 300 LEAFs departing over 10 minutes, 30 minutes
# simulated), SUMO's battery energy per vehicle from its battery-output, and
# the same fcd-output read by evsim's fcd reader.  evsim's own energy per
# vehicle joins this table once its commands read fcd files (issue 14).
# Prints a message and exits 77 where SUMO is absent.
set -eu
cd "$(dirname "$0")/../.."
dir=build/sumo/demo
rc=0
sh examples/sumo/build.sh "$dir" 5 300 1800 42 || rc=$?
[ $rc -eq 0 ] || exit $rc
# per vehicle: the last battery-output record holds its totals
awk '/<vehicle / {
  match($0, /id="[^"]*"/); id = substr($0, RSTART + 4, RLENGTH - 5)
  match($0, /totalEnergyConsumed="[^"]*"/); c[id] = substr($0, RSTART + 21, RLENGTH - 22)
  match($0, /totalEnergyRegenerated="[^"]*"/); r[id] = substr($0, RSTART + 24, RLENGTH - 25)
  n[id]++
} END { for (i in c) print i, n[i], c[i], r[i] }' "$dir/battery.xml" | sort -n > "$dir/sumo_battery.txt"
# distance per vehicle from tripinfo (routeLength, m)
awk '/<tripinfo / {
  match($0, /id="[^"]*"/); id = substr($0, RSTART + 4, RLENGTH - 5)
  match($0, /routeLength="[^"]*"/); print id, substr($0, RSTART + 13, RLENGTH - 14)
}' "$dir/tripinfo.xml" | sort -n > "$dir/route_length.txt"
join "$dir/sumo_battery.txt" "$dir/route_length.txt" | sort -n | awk -v out="$dir/sumo_energy.txt" '
  BEGIN { h = sprintf("%-8s %8s %8s %11s %11s %9s %8s", "vehicle", "steps", "km", "used Wh",
                      "regen Wh", "net Wh", "Wh/km"); print h; print h > out }
  { km = $5 / 1000; net = $3 - $4
    line = sprintf("%-8s %8d %8.3f %11.1f %11.1f %9.1f %8.1f", $1, $2, km, $3, $4, net, km > 0 ? net / km : 0)
    print line > out; if (NR <= 12) print line
    n++; K += km; U += $3; R += $4 }
  END { printf "...      (all %d vehicles in %s)\n", n, out
        printf "%-8s %8s %8.1f %11.1f %11.1f %9.1f %8.1f\n", "fleet", "", K, U, R, U - R, (U - R) / K
        printf "SUMO battery device: %d vehicles, %.1f km, %.2f kWh used, %.2f kWh regenerated (%.0f %%)\n",
               n, K, U / 1000, R / 1000, 100 * R / U }'
sed -n 's/^ *\(Duration\|UPS\|Real time factor\|Inserted\): */\1 /p' "$dir/sumo.log" | tr '\n' ' ' |
  awk -v wall="$(cat "$dir/sumo.time")" '{ printf "SUMO 1.15: simulation loop %s, %s updates/s, real-time factor %s; the sumo process (with its outputs) %.2f s wall\n", $2, $8, $6, wall }'
ls -l "$dir/fcd.xml" | awk '{ printf "fcd-output: %.1f MB; read by evsim'"'"'s fcd reader: ", $5 / 1e6 }'
build/fcd_test --dump "$dir/fcd.xml" 2>/dev/null | tail -1
