# cycles.awk: instructions and modelled cycles per evaluation, from the
# exact instruction stream QEMU executed (`make firmware`, build.sh).
#
#   awk -f cycles.awk -v cpu=m0|m4 -v skip=main DISASSEMBLY TRACE
#
# DISASSEMBLY is `arm-none-eabi-objdump -d --no-show-raw-insn` of the image
# run; TRACE is qemu-system-arm -singlestep -d exec,nochain output, one
# `Trace ...: ... [cs_base/pc/...]` line per instruction executed.  run.c
# (built with FW_MARK) calls fw_mark before and after each evaluation; the
# instructions executed between the two calls, except those of `skip` (the
# caller, setting up the call) and fw_mark itself, are the evaluation's.
#
# The cycle figure is a model, not a measurement (QEMU times nothing): each
# instruction executed is priced by the Cortex-M0 (ARM DDI 0432C, table 3-1)
# or Cortex-M4 with FPU (ARM DDI 0439B, tables 3-1 and 7-1) instruction
# timings: zero wait states, no bus contention, a taken branch or a write to
# the PC costing a pipeline refill of 2 (M0: the TRM's fixed figures, its
# single-cycle multiplier), a divide 12 (its worst), loads and stores 2 each
# (no pipelining of neighbouring ones).  Whether a branch was taken is read
# from the trace: the next instruction is not the one after it.
# Prints `evals N`, `insns PER-EVAL`, `cycles PER-EVAL`, `unknown OPS`.
FNR == NR && /^[0-9a-f]+ <[^>]+>:$/ {
  fn = $2
  gsub(/[<>:]/, "", fn)
  if (fn == "fw_mark")
    mark = hex($1)
  next
}
FNR == NR && /^ +[0-9a-f]+:\t/ {
  addr = $1
  sub(/:$/, "", addr)
  a = hex(addr)
  line = $0
  sub(/^ +[0-9a-f]+:\t/, "", line)
  split(line, w, /[ \t]+/)
  if (w[1] ~ /^\./)
    next
  op[a] = w[1]
  args[a] = substr(line, length(w[1]) + 2)
  func_of[a] = fn
  if (prev != "")
    size[prev] = a - prev
  prev = a
  next
}
# the trace: [cs_base/pc/flags/cflags]
/^Trace / {
  t = $0
  sub(/^[^[]*\[[0-9a-f]+\//, "", t)
  sub(/\/.*/, "", t)
  pc = hex(t)
  if (have_last)
    account(last_pc, pc)
  last_pc = pc
  have_last = 1
  if (pc == mark) {
    inside = !inside
    if (inside)
      evals++
  }
}
END {
  if (!evals) {
    print "evals 0"
    exit 1
  }
  printf "evals %d\ninsns %.1f\ncycles %.1f\nunknown %s\n", evals, insns / evals, cycles / evals,
         unknown == "" ? "-" : unknown
}
function hex(s,   i, v) {
  v = 0
  s = tolower(s)
  for (i = 1; i <= length(s); i++)
    v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
  return v
}
function nregs(s,   r, n, i, k, l, c, ab) {
  sub(/^[^{]*\{/, "", s)
  sub(/\}.*/, "", s)
  n = split(s, r, ",")
  c = 0
  for (i = 1; i <= n; i++) {
    gsub(/ /, "", r[i])
    if (r[i] ~ /-/) {
      split(r[i], ab, "-")
      k = substr(ab[1], 2) + 0
      l = substr(ab[2], 2) + 0
      c += l - k + 1
    } else {
      c++
    }
  }
  return c
}
# the cycles of the instruction at a, the next one executed being at next
function account(a, next_pc,   o, g, taken, c, P) {
  if (!inside || !(a in op))
    return
  if (func_of[a] == skip || func_of[a] == "fw_mark")
    return
  o = op[a]
  g = args[a]
  taken = next_pc != a + size[a]
  P = 2
  sub(/\.(n|w)$/, "", o)
  # inside an IT block: the instruction with its condition (costs the same,
  # executed or not)
  if (o !~ /^b/ && o ~ /(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)$/ && length(o) > 3)
    o = substr(o, 1, length(o) - 2)
  if (o ~ /^(push|stmdb|stmia|stm|ldmia|ldm|pop|ldmdb)$/)
    c = 1 + nregs(g) + (g ~ /pc/ && o !~ /^(push|stm)/ ? (cpu == "m0" ? 3 : P) : 0)
  else if (o ~ /^(vpush|vpop|vldmia|vstmia|vldm|vstm|vldmdb|vstmdb)$/)
    c = 1 + nregs(g) * (g ~ /d[0-9]/ ? 2 : 1)
  else if (o ~ /^v(ldr|str)/)
    c = 2
  else if (o ~ /^v(div|sqrt)/)
    c = 14
  else if (o ~ /^v(mla|mls|nmla|nmls|fma|fms|fnma|fnms)/)
    c = 3
  else if (o ~ /^v/)
    c = 1
  else if (o ~ /^(ldr|str)/)
    c = cpu == "m0" ? 2 : (o ~ /d$/ ? 3 : 2)
  else if (o ~ /^(sdiv|udiv)/)
    c = 12
  else if (o ~ /^(mla|mls)$/)
    c = 2
  else if (o == "bl" || o == "blx")
    c = cpu == "m0" ? 4 : 1 + P
  else if (o == "bx")
    c = cpu == "m0" ? 3 : 1 + P
  else if (o ~ /^(cbz|cbnz)$/)
    c = taken ? 1 + P : 1
  else if (o ~ /^(tbb|tbh)$/)
    c = 2 + P
  else if (o ~ /^b(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al)?$/)
    c = taken ? (cpu == "m0" ? 3 : 1 + P) : 1
  else if (o ~ /^it[te]*$/)
    c = 1
  else if (o ~ /^(adds?|adcs?|subs?|sbcs?|rsbs?|muls?|mul|cmp|cmn|ands?|eors?|orrs?|orns?|bics?|mvns?|movs?|mov|movw|movt|tst|teq|lsls?|lsrs?|asrs?|rors?|rrx|sxt[bh]|uxt[bh]|rev|rev16|revsh|adr|nop|clz|ubfx|sbfx|bfi|bfc|umull|smull|umlal|smlal|uxtab|sxtab|mrs|msr|negs?|rbit|usat|ssat|sel|uadd8|qadd)$/)
    c = 1 + (g ~ /^pc,/ ? (cpu == "m0" ? 2 : P) : 0)
  else {
    c = 1
    if (!(o in seen_unknown)) {
      seen_unknown[o] = 1
      unknown = unknown (unknown == "" ? "" : ",") o
    }
  }
  insns++
  cycles += c
}
