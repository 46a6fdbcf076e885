# stack.awk: the worst stack depth of a function in a linked Cortex-M image,
# summed over its call graph (`make firmware`, examples/firmware/build.sh).
#
#   awk -f stack.awk -v entry=FUNC FILE.su... DISASSEMBLY
#
# FILE.su are gcc's -fstack-usage reports (`file:line:col:name <TAB> bytes
# <TAB> static`); DISASSEMBLY is `arm-none-eabi-objdump -d
# --no-show-raw-insn` of the image, the last file.  A function's frame is its
# -fstack-usage figure, or, for code compiled without it (libgcc's soft
# float, newlib's memset), the bytes its push, vpush and sub sp
# instructions reserve.  Calls are bl and blx to a symbol, and a branch to
# the start of another function (a tail call, counted as a call: an
# overestimate);
# a function with no return instruction (bx, pop or ldm of pc) or
# unconditional branch runs off its end into the next one, and so calls it.  The depth is
# the largest sum of frames along a path from entry; recursion, or a call
# through a register (which this cannot follow), is reported and makes the
# result unknown.  Prints `stack BYTES` and `path f1 > f2 > ...`.
FILENAME ~ /\.su$/ {
  n = split($1, a, ":")
  su[a[n]] = $2 + 0
  if ($3 !~ /static/)
    dynamic[a[n]] = 1
  next
}
# a function label: 00000098 <flmrb_f_eval>:
/^[0-9a-f]+ <[^>]+>:$/ {
  name = $2
  gsub(/[<>:]/, "", name)
  cur = name
  order[++nf] = cur
  push[cur] = 0
  next
}
cur != "" && /^ +[0-9a-f]+:\t/ {
  line = $0
  sub(/^ +[0-9a-f]+:\t/, "", line)
  split(line, w, /[ \t]+/)
  op = w[1]
  # a way out: bx, pop or ldm of the pc, an unconditional branch
  if (op ~ /^bx/ || op ~ /^(pop|ldm)/ && line ~ /pc/ || op ~ /^b(\.n|\.w)?$/)
    leaves[cur] = 1
  if (op == "push" || op ~ /^stmdb/ && line ~ /sp!/ || op == "vpush") {
    regs = line
    sub(/^[^{]*\{/, "", regs)
    sub(/\}.*/, "", regs)
    nr = 0
    nreg = split(regs, r, ",")
    for (i = 1; i <= nreg; i++) {
      gsub(/ /, "", r[i])
      if (r[i] ~ /-/) { # a range, d8-d15 or s16-s31
        split(r[i], ab, "-")
        k = substr(ab[1], 2) + 0
        l = substr(ab[2], 2) + 0
        nr += (l - k + 1) * (substr(ab[1], 1, 1) == "d" ? 2 : 1)
      } else {
        nr += substr(r[i], 1, 1) == "d" ? 2 : 1
      }
    }
    push[cur] += 4 * nr
  } else if (op ~ /^sub(\.w|w)?$/ && line ~ /sp, (sp, )?#[0-9]+/) {
    v = line
    sub(/.*#/, "", v)
    push[cur] += v + 0
  } else if (op ~ /^str(\.w)?$/ && line ~ /\[sp, #-[0-9]+\]!/) {
    v = line
    sub(/.*#-/, "", v)
    push[cur] += v + 0
  }
  if (op ~ /^b[a-z]*(\.n|\.w)?$/ && op !~ /^(bic|bfi|bfc|bkpt|bx)/ && line ~ /<[^>+]+>/) {
    t = line
    sub(/.*</, "", t)
    sub(/>.*/, "", t)
    if (t != cur)
      calls[cur] = calls[cur] " " t
  } else if (op ~ /^blx?$/) {
    indirect[cur] = 1
  }
  next
}
END {
  # a function with no way out runs off its end into the next one
  for (i = 1; i < nf; i++)
    if (!(order[i] in leaves))
      calls[order[i]] = calls[order[i]] " " order[i + 1]
  depth = worst(entry)
  if (bad != "") {
    print "stack unknown"
    print "why " bad
  } else {
    print "stack " depth
    print "path " path[entry]
  }
}
function frame(f,   base) {
  if (f in su)
    return su[f]
  base = f
  sub(/\.[0-9]+$/, "", base) # gcc's .constprop.0 is .constprop in the .su
  if (base in su)
    return su[base]
  return push[f] + 0
}
function worst(f,   n, c, i, d, best, bp) {
  if (f in memo)
    return memo[f]
  if (f in onpath) {
    bad = bad " recursion through " f
    return 0
  }
  if (f in indirect || f in dynamic)
    bad = bad " " f (f in indirect ? " calls through a register" : " has a dynamic frame")
  onpath[f] = 1
  best = 0
  bp = ""
  n = split(calls[f], c, " ")
  for (i = 1; i <= n; i++) {
    d = worst(c[i])
    if (d > best || bp == "") {
      best = d
      bp = path[c[i]]
    }
  }
  delete onpath[f]
  memo[f] = frame(f) + best
  path[f] = f (bp != "" ? " > " bp : "")
  return memo[f]
}
