# stack.awk: the worst stack of any call chain in gcc's -fcallgraph-info=su
# output (.ci, VCG): prints "worst BYTES CHAIN" and "external NAMES", or
# "cycle A -> B" and exits 1 when a function can reach itself (recursion).
/^node:/ {
  t = $0; sub(/.*title: "/, "", t); sub(/".*/, "", t)
  l = $0; sub(/.*label: "/, "", l); sub(/".*/, "", l)
  name[t] = l; sub(/\\n.*/, "", name[t])
  if (match(l, /[0-9]+ bytes/)) frame[t] = substr(l, RSTART, RLENGTH) + 0
  else ext[t] = 1
  next
}
/^edge:/ {
  s = $0; sub(/.*sourcename: "/, "", s); sub(/".*/, "", s)
  d = $0; sub(/.*targetname: "/, "", d); sub(/".*/, "", d)
  if (!((s, d) in seen)) { seen[s, d] = 1; nout[s]++; out[s, nout[s]] = d }
}
function walk(f,    i, d, w, best, bestc) {
  if (state[f] == 1) { print "cycle " name[f]; bad = 1; return 0 }
  if (state[f] == 2) return worst[f]
  state[f] = 1
  best = 0; bestc = ""
  for (i = 1; i <= nout[f]; i++) {
    d = out[f, i]
    if (d in ext) { used[name[d]] = 1; continue }
    w = walk(d)
    if (w > best) { best = w; bestc = chain[d] }
  }
  state[f] = 2
  worst[f] = frame[f] + best
  chain[f] = name[f] (bestc == "" ? "" : " -> " bestc)
  return worst[f]
}
END {
  top = 0
  for (f in frame) { w = walk(f); if (w > top) { top = w; topc = chain[f] } }
  if (bad) exit 1
  printf "worst %d %s\n", top, topc
  s = ""; for (u in used) s = s " " u
  print "external" s
}
