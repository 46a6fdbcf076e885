# tests/gap/lib.sh: shared by the gap_* tests and the gap bench (sourced).
# gap_base_trip OUT.csv: a 30 min synthetic trip at 5 Hz for injection and
# recovery: the WLTC class 3b speed profile from ../shared when present
# (else the project's demo trip), rolling hills of +-3 % every 2 km and an
# ambient temperature ramp from 2 to 12 degC, so that grade, speed and
# temperature effects can be told apart.
. tests/lib.sh
GAP_EVSIM=${GAP_EVSIM:-build/evsim}
GAP_VEH=models/leaf2011.ini
gap_base_trip() {
  cyc=../shared/data/drive-cycles/fastsim/wltc_3b.csv
  if [ -r "$cyc" ]; then
    src="$cyc"; cols='t=$1; v=$2*3.6'
  elif [ -r examples/trips/demo.csv ]; then
    src=examples/trips/demo.csv; cols='t=$1; v=$2'
  else
    echo "no drive cycle: neither $cyc nor examples/trips/demo.csv"; return 1
  fi
  awk -F, -v OFS=, "
    NR == 1 { next }
    { $cols; T[n] = t; V[n] = v; n++ }
    END {
      print \"time_s,speed_kmh,grade_pct,ambient_c\"
      d = 0; j = 0; tend = T[n - 1]
      for (k = 0; T[0] + k * 0.2 <= tend + 1e-9; k++) {
        tt = T[0] + k * 0.2
        while (j + 1 < n - 1 && T[j + 1] <= tt) j++
        f = (tt - T[j]) / (T[j + 1] - T[j]); if (f > 1) f = 1
        vv = V[j] + f * (V[j + 1] - V[j]); if (vv < 0) vv = 0
        g = 3 * sin(6.283185307 * d / 2000)
        amb = 2 + 10 * (tt - T[0]) / (tend - T[0])
        printf \"%.1f,%.4f,%.4f,%.3f\\n\", tt - T[0], vv, g, amb
        d += vv / 3.6 * 0.2
      }
    }" "$src" > "$1"
}

# JSON helpers.  `evsim gap --json` writes one effect per line, so a line
# of the "effects" array is found by its name and fields are cut from it.
gap_effect_line() {   # JSON NAME
  grep "^    {\"name\": \"$2\", \"params\"" "$1"
}
gap_first_effect() {  # JSON -> name of the top-ranked effect
  grep '^    {"name": "[a-z_]*", "params"' "$1" | head -n 1 | sed 's/^    {"name": "\([a-z_]*\)".*/\1/'
}
gap_field() {         # LINE KEY -> the number (or true/false/null) after "KEY":
  printf '%s\n' "$1" | sed -n "s/.*\"$2\": \(true\|false\|null\|[-+0-9.eE][-+0-9.eE]*\).*/\1/p" | head -n 1
}
gap_selected() {      # JSON -> names of the selected effects, one a line
  grep '"selected": true' "$1" | sed 's/^    {"name": "\([a-z_]*\)".*/\1/'
}
gap_param() {         # LINE KEY -> the fitted parameter KEY of an effect line
  printf '%s\n' "$1" | sed -n 's/.*"params": {\([^}]*\)}.*/\1/p' |
    sed -n "s/.*\"$2\": \(null\|[-+0-9.eE][-+0-9.eE]*\).*/\1/p"
}
gap_accessory() {     # JSON KEY -> a number of the accessory statement
  sed -n "s/.*\"accessory\": {\(.*\)/\1/p" "$1" | sed -n "s/.*\"$2\": \(true\|false\|null\|[-+0-9.eE][-+0-9.eE]*\).*/\1/p" | head -n 1
}
gap_withheld() {      # TRIP.csv GAP-STDERR -> heating + A/C energy of a tum-i3 log, kWh
  # (Heating Power CAN and AirCon Power, the channels --format tum-i3 sums
  # into aux_w), over the samples gap analyses: the logger fills it notes
  # on its stderr are left out
  fills=$(sed -n "s|^$1:[0-9]*: note: the current is an exact straight line from \([0-9.]*\) s to \([0-9.]*\) s.*|\1 \2|p" "$2" | tr '\n' ' ')
  iconv -f latin1 -t utf8 "$1" | awk -F';' -v fills="$fills" 'NR == 1 {
      nf = split(fills, fl, " ")
      for (i = 1; i <= NF; i++) {
        if ($i ~ /^Heating Power CAN/) h = i; if ($i ~ /^AirCon Power/) a = i; if ($i ~ /^Time/) c = i }
      next }
    { t = $c; out = 0
      for (k = 1; k < nf; k += 2) if (pt >= fl[k] - 1e-6 && pt <= fl[k + 1] + 1e-6) out = 1
      if (NR > 2 && !out) e += (ph + pa) * 1000 * (t - pt); ph = $h; pa = $a; pt = t }
    END { printf "%.6f\n", e / 3.6e6 }'
}
gap_verdict() {       # JSON -> the accessory statement's verdict
  sed -n 's/.*"accessory": {.*"verdict": "\([^"]*\)".*/\1/p' "$1"
}
