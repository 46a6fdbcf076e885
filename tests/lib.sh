# tests/lib.sh: sourced by the tests (not a test itself).  Run from the root.
#
# A test skips (exit 77) only when something from outside the project is
# absent, and only through need_shared or need_cmd: they leave a mark that
# tests/run.sh checks, and in strict mode (CI=true) a test that exits 77
# without it fails.  A missing or failing project program is a failure.
#
#   need_shared PATH...  data beside the project (PATH under ../shared)
#   need_cmd CMD...      an outside program on PATH (fuzzylite, gnuplot, the
#                        ARM toolchain, qemu-system-arm, sumo)
#   need_built FILE...   what `make check` builds: exit 1 when absent

# skip_ WHY: the one place a test skips from
skip_() {
  echo "skip: $*"
  [ -n "${TEST_SKIP_MARK:-}" ] && printf '%s\n' "$*" >"$TEST_SKIP_MARK"
  exit 77
}

need_shared() {
  for p in "$@"; do
    case $p in
    ../shared | ../shared/*) ;;
    *) echo "FAIL: need_shared $p: only inputs under ../shared may skip a test"; exit 1 ;;
    esac
    [ -e "$p" ] || skip_ "$p is absent (../shared is not part of the project)"
  done
}

need_cmd() {
  for c in "$@"; do
    command -v "$c" >/dev/null 2>&1 || skip_ "$c is not installed"
  done
}

need_built() {
  for f in "$@"; do
    [ -e "$f" ] || { echo "FAIL: $f is missing (make check builds it)"; exit 1; }
  done
}
