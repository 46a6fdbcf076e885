#!/bin/sh
# Writes models/leaf2016_fastsim_motor.csv: the motor + inverter efficiency
# of FASTSim's "2016 Leaf 24 kWh" (vehicle 19 of its FASTSim_py_veh_db.csv,
# NREL/fastsim bd9111bb) as the torque x rpm map evsim reads.  FASTSim gives
# the efficiency as a function of the output power's share of the motor's
# peak (mc_max_kw 80 kW) only, piecewise linear through these points
# (mc_pwr_out_perc, mc_eff_map), both for driving and for regeneration:
#   0 0.84  0.02 0.86  0.04 0.88  0.06 0.90  0.08 0.91  0.10 0.92
#   0.20 0.94  0.40 0.95  0.60 0.95  0.80 0.94  1.00 0.93
# so every cell is that curve at T * 2 pi rpm / 60 / 80 kW (held at 0.93
# above the peak).  The grid is dense where the curve is steep, at low
# power; evsim interpolates bilinearly between the cells.
#   sh models/gen_leaf2016_fastsim_motor.sh > models/leaf2016_fastsim_motor.csv
awk 'BEGIN {
  np = split("0 0.02 0.04 0.06 0.08 0.10 0.20 0.40 0.60 0.80 1.00", P, " ")
  split("0.84 0.86 0.88 0.90 0.91 0.92 0.94 0.95 0.95 0.94 0.93", E, " ")
  nt = split("0 2 4 6 8 10 12 15 18 21 25 30 35 40 45 50 60 70 80 90 100 120 140 160 180 200 220 254 300 400 600 1000", T, " ")
  nr = split("0 100 200 300 400 500 750 1000 1250 1500 1750 2000 2500 3000 3500 4000 4500 5000 5500 6000 6500 7000 7500 8000 8500 9000 9500 10000 10390 11000 12000 14000", R, " ")
  print "# FASTSim 2016 Leaf 24 kWh (vehicle 19, NREL/fastsim bd9111bb): motor + inverter"
  print "# efficiency as a function of output power / 80 kW only, written as a map by"
  print "# models/gen_leaf2016_fastsim_motor.sh (see there).  Rows: torque (N m, motor side);"
  print "# columns: rpm; values: efficiency as a fraction; both directions."
  printf "torque_nm\\rpm"
  for (j = 1; j <= nr; j++) printf ",%s", R[j]
  printf "\n"
  for (i = 1; i <= nt; i++) {
    printf "%s", T[i]
    for (j = 1; j <= nr; j++) {
      p = T[i] * R[j] * 2 * 3.14159265358979 / 60 / 80000
      if (p >= 1) e = E[np]
      else for (k = 1; k < np; k++) if (p < P[k + 1]) { e = E[k] + (E[k + 1] - E[k]) * (p - P[k]) / (P[k + 1] - P[k]); break }
      printf ",%.4f", e
    }
    printf "\n"
  }
}'
