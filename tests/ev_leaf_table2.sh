#!/bin/sh
# models/leaf2011.ini holds Table 2 of Maia et al. (2015) exactly: every
# value is read back from the paper's own text (../shared/paper) by its
# label and compared with the INI (percentages as fractions), the three
# lists of Table 2b included.  Skips when ../shared is absent.
cd "$(dirname "$0")/.." || exit 2
paper=../shared/paper/000_afd1c0d0ac9afe19.txt
ini=${EV_INI:-models/leaf2011.ini}
. tests/lib.sh
need_shared "$paper"
# Table 2's text as one line: U+2212 minus as '-', "1, 761" as 1761, ohm sign.
table=$(sed -n '/^ *Table 2: (a)/,/^5\.3\. /p' "$paper" |
        sed 's/\xe2\x88\x92/-/g; s/\([0-9]\), \([0-9][0-9][0-9]\)/\1\2/g; s/\[\xce\xa9\]/[ohm]/g' |
        tr '\n' ' ')
[ -n "$table" ] || { echo "FAIL: Table 2 not found in $paper"; exit 1; }

LC_ALL=C awk -v table="$table" '
  # label in the paper | INI key | scale from the INI value to the printed one
  BEGIN {
    n = split("Maximum tractive torque |max_torque_nm|1;Maximum braking torque |min_torque_nm|1;" \
      "K0 Eoc parameter |k0|1;K1 Eoc parameter |k1|1;K2 Eoc parameter |k2|1;" \
      "K3 Eoc parameter |k3|1;K4 Eoc parameter |k4|1;Battery efficiency |charge_efficiency|100;" \
      "Battery capacity |capacity_ah|1;Gear ratio |gear_ratio|1;" \
      "Rolling resistance coefficient |rolling_resistance|1;Vehicle mass |mass_kg|1;" \
      "Curb weight |curb_mass_kg|1;Frontal area |frontal_area_m2|1;" \
      "Drag coefficient |drag_coefficient|1;Wheel radius |wheel_radius_m|1;" \
      "Accessories power |accessory_power_w|1;Transmission efficiency |transmission_efficiency|100;" \
      "Air density |air_density_kg_m3|1;Gravity acceleration |gravity_m_s2|1", rows, ";")
  }
  /^[ \t]*[;#]/ || !/=/ { next }
  { line = $0; sub(/[ \t]+;.*/, "", line)
    key = line; sub(/[ \t]*=.*/, "", key); gsub(/[ \t]/, "", key)
    val = line; sub(/^[^=]*=[ \t]*/, "", val); sub(/[ \t]+$/, "", val)
    ini[key] = val }
  # The numbers that follow label (the first occurrence after from).
  function after(label, from, count,   i, s, out, k) {
    i = index(substr(table, from), label)
    if (!i) return ""
    s = substr(table, from + i - 1 + length(label)); out = ""
    for (k = 0; k < count; k++) {
      sub(/^ +/, "", s)
      if (!match(s, /^-?[0-9]+(\.[0-9]+)?/)) break
      out = out (k ? " " : "") substr(s, 1, RLENGTH); s = substr(s, RLENGTH + 1)
    }
    last = from + i - 1
    return out
  }
  function same_list(key, want,   a, b, na, nb, k) {
    na = split(ini[key], a, /[ \t]+/); nb = split(want, b, " ")
    if (na != nb) return 0
    for (k = 1; k <= na; k++) if (a[k] + 0 != b[k] + 0) return 0
    return 1
  }
  END {
    fail = 0
    for (r = 1; r <= n; r++) {
      split(rows[r], f, "|")
      want = after(f[1], 1, 1)
      if (want == "") { print "FAIL: label not in Table 2: " f[1]; fail = 1; continue }
      if (!(f[2] in ini)) { print "FAIL: " f[2] " missing from the INI"; fail = 1; continue }
      got = ini[f[2]] * f[3]
      if (got - want > 1e-9 * (want < 0 ? -want : want) || want - got > 1e-9 * (want < 0 ? -want : want)) {
        print "FAIL: " f[2] " = " ini[f[2]] " but Table 2 prints " f[1] want; fail = 1
      } else checked++
    }
    soc = after("S OC ", 1, 10)
    rp = after("in[ohm] ", 1, 10)
    rm = after("[ohm] ", last + 8, 10)
    if (!same_list("soc_points", soc)) { print "FAIL: soc_points " ini["soc_points"] " vs Table 2b " soc; fail = 1 }
    if (!same_list("r_discharge_ohm", rp)) { print "FAIL: r_discharge_ohm " ini["r_discharge_ohm"] " vs Table 2b R+ " rp; fail = 1 }
    if (!same_list("r_charge_ohm", rm)) { print "FAIL: r_charge_ohm " ini["r_charge_ohm"] " vs Table 2b R- " rm; fail = 1 }
    if (!fail) print "ok: " checked " scalars and 3 lists of Table 2 match " FILENAME
    exit fail
  }' "$ini"
