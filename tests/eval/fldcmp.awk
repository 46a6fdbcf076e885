# fldcmp.awk: compares two FLD files column by column, by name.
#   awk -f fldcmp.awk -v cols="out1 lo1 hi1 out2 lo2 hi2 ..." OURS REF
# For each named output column prints "name maxerr row" where maxerr is
# max |ours - ref| / (hi - lo) over the rows (NaN equals NaN; NaN against a
# number is an infinite error) and row the data row (1-based) where it is.
# Rows are matched in order; the row counts must agree.
BEGIN {
  n = split(cols, c, " ")
  for (i = 1; i + 2 <= n; i += 3) { k++; name[k] = c[i]; span[k] = c[i + 2] - c[i + 1] }
}
function isnan(s) { return tolower(s) ~ /^[-+]?nan/ }
FNR == 1 {
  file++
  for (j = 1; j <= NF; j++) col[file, $j] = j
  next
}
file == 1 { rows1++; for (j = 1; j <= NF; j++) a[rows1, j] = $j; next }
file == 2 {
  rows2++
  for (i = 1; i <= k; i++) {
    ja = col[1, name[i]]; jb = col[2, name[i]]
    if (!ja || !jb) { missing[i] = 1; continue }
    x = a[rows2, ja]; y = $jb
    if (isnan(x) && isnan(y)) e = 0
    else if (isnan(x) || isnan(y)) e = "inf"
    else { e = x - y; if (e < 0) e = -e; e /= span[i] }
    if (e == "inf" || (worst[i] != "inf" && e + 0 > worst[i] + 0)) { worst[i] = e; at[i] = rows2 }
  }
}
END {
  if (rows1 != rows2) { printf "rows %d != %d\n", rows1, rows2; exit 1 }
  for (i = 1; i <= k; i++) {
    if (missing[i]) { printf "%s missing\n", name[i]; continue }
    printf "%s %s %d\n", name[i], (worst[i] == "" ? 0 : worst[i]), at[i]
  }
}
