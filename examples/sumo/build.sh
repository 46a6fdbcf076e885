#!/bin/sh
# build.sh DIR [N] [VEHICLES] [END_S] [SEED]: a hilly N x N street grid with
# random trips of LEAFs, made with SUMO's own tools, then one SUMO run.
#
#   N         junctions per side, 250 m apart (default 5: a 1 km square)
#   VEHICLES  departures, one every 2 s (default 300)
#   END_S     simulated seconds (default 1800)
#   SEED      for randomTrips.py and SUMO (default 42)
#
# The nodes' heights are a hill, z = H sin(pi i / (N-1)) sin(pi j / (N-1))
# metres with H = 7.5 (N-1), so streets climb and fall by up to 6 % (SUMO
# writes each vehicle's lane slope in its fcd-output).  netconvert builds the network
# from the plain node and edge files written here (interior junctions have
# traffic lights); randomTrips.py picks trips, mostly from the fringe, and
# duarouter routes them; sumo writes into DIR:
#   fcd.xml       --fcd-output with --fcd-output.acceleration
#   battery.xml   --battery-output (per vehicle and step)
#   tripinfo.xml  per vehicle, with its battery totals (unfinished ones too)
#   sumo.log      SUMO's own report, with its run time
#   sumo.time     the sumo process's wall time in seconds, outputs included
# Exit 77 when SUMO is absent.  Nothing here is committed: it is all rebuilt.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
dir=${1:?usage: build.sh DIR [N] [VEHICLES] [END_S] [SEED]}
n=${2:-5} veh=${3:-300} end=${4:-1800} seed=${5:-42}
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
for t in sumo netconvert duarouter; do
  command -v $t >/dev/null || { echo "SUMO is absent ($t not found): sh .ci/deps --sumo installs it"; exit 77; }
done
rt=$SUMO_HOME/tools/randomTrips.py
[ -f "$rt" ] || { echo "SUMO's tools are absent ($rt): sh .ci/deps --sumo installs them"; exit 77; }
mkdir -p "$dir"
cd "$dir"

awk -v n="$n" 'BEGIN {
  pi = atan2(0, -1)
  print "<nodes>"
  for (i = 0; i < n; i++)
    for (j = 0; j < n; j++) {
      z = 7.5 * (n - 1) * sin(pi * i / (n - 1)) * sin(pi * j / (n - 1))
      type = (i > 0 && i < n - 1 && j > 0 && j < n - 1) ? "traffic_light" : "priority"
      printf "    <node id=\"n%d_%d\" x=\"%d\" y=\"%d\" z=\"%.2f\" type=\"%s\"/>\n", i, j, 250 * i, 250 * j, z, type
    }
  print "</nodes>"
}' > hills.nod.xml
awk -v n="$n" 'function edge(a, b, c, d) {
  printf "    <edge id=\"n%d_%d-n%d_%d\" from=\"n%d_%d\" to=\"n%d_%d\" numLanes=\"1\" speed=\"13.89\"/>\n", a, b, c, d, a, b, c, d
}
BEGIN {
  print "<edges>"
  for (i = 0; i < n; i++)
    for (j = 0; j < n; j++) {
      if (i + 1 < n) { edge(i, j, i + 1, j); edge(i + 1, j, i, j) }
      if (j + 1 < n) { edge(i, j, i, j + 1); edge(i, j + 1, i, j) }
    }
  print "</edges>"
}' > hills.edg.xml

netconvert --node-files hills.nod.xml --edge-files hills.edg.xml -o hills.net.xml \
  --no-turnarounds.except-deadend true --seed "$seed" > netconvert.log 2>&1
period=2
python3 "$rt" -n hills.net.xml -o trips.xml -r routes.xml -b 0 -e $((veh * period)) \
  -p $period --seed "$seed" --fringe-factor 10 --min-distance 500 \
  --trip-attributes 'type="leaf" departSpeed="0"' --additional-file "$here/leaf.add.xml" \
  > randomtrips.log 2>&1
# --time-to-teleport -1: a vehicle never vanishes mid-route, so each one is
# one trip in the fcd-output; --precision 4 for speed, acceleration, slope.
# duarouter copied the vType into routes.xml.
t0=$(date +%s.%N)
sumo -n hills.net.xml -r routes.xml --seed "$seed" --end "$end" \
  --time-to-teleport -1 --precision 4 --battery-output.precision 4 \
  --fcd-output fcd.xml --fcd-output.acceleration --battery-output battery.xml \
  --tripinfo-output tripinfo.xml --tripinfo-output.write-unfinished \
  --duration-log.statistics --no-step-log > sumo.log 2>&1 || { cat sumo.log; exit 1; }
t1=$(date +%s.%N)
echo "$t0 $t1" | awk '{ printf "%.3f\n", $2 - $1 }' > sumo.time
