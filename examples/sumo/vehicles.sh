#!/bin/sh
# vehicles.sh DIR: writes the vehicle files of make sumo-demo's ladder into
# DIR, each one change on the way from SUMO 1.15's battery-device
# assumptions (README.md beside this file) to models/leaf2011.ini:
#   v0_sumo.ini     SUMO's assumptions: no torque limits, one motor efficiency
#                   0.90 (0.83 x 0.90 = SUMO's 0.747 both ways), a lossless
#                   battery (R 1e-5 ohm, charge efficiency 1), air 1.2041 kg/m^3,
#                   g 9.80665
#   v1_torque.ini   + the LEAF's torque limits (280 / -127 N m)
#   v2_motor.ini    + its motor efficiency map
#   v3_battery.ini  + its battery (R+, R- per SOC bin, charge efficiency 0.97)
# (models/leaf2011.ini itself adds air density 1.25 and g 9.8.)
set -eu
dir=${1:?usage: vehicles.sh DIR}
cd "$(dirname "$0")/../.."
map=$(pwd)/models/leaf2011_motor.csv
base='s/^air_density_kg_m3 = .*/air_density_kg_m3 = 1.2041/; s/^gravity_m_s2 = .*/gravity_m_s2 = 9.80665/'
torque='s/^min_torque_nm = .*/min_torque_nm = -100000/; s/^max_torque_nm = .*/max_torque_nm = 100000/'
motor="s|^efficiency_map = .*|efficiency = 0.90|"
battery='s/^charge_efficiency = .*/charge_efficiency = 1/; s/^soc_points .*/soc_points = 1.0/; s/^r_discharge_ohm .*/r_discharge_ohm = 0.00001/; s/^r_charge_ohm .*/r_charge_ohm = 0.00001/'
mapabs="s|^efficiency_map = .*|efficiency_map = $map|"
sed -e "$base" -e "$torque" -e "$motor" -e "$battery" models/leaf2011.ini > "$dir/v0_sumo.ini"
sed -e "$base" -e "$motor" -e "$battery" models/leaf2011.ini > "$dir/v1_torque.ini"
sed -e "$base" -e "$mapabs" -e "$battery" models/leaf2011.ini > "$dir/v2_motor.ini"
sed -e "$base" -e "$mapabs" models/leaf2011.ini > "$dir/v3_battery.ini"
