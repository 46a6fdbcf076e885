# out_lib.inc: shell functions for tests/out_*.sh (sourced; not a test
# itself): the commands of both programs that write a file, each as a
# function `w_NAME OUT [ARGS...]` whose extra arguments go first
# (redirections are the caller's), and the small inputs they need, in $D.
. tests/lib.sh
FCLC=build/fclc EVSIM=build/evsim V=models/leaf2011.ini
need_built $FCLC $EVSIM
D=build/tests/${0##*/}
D=${D%.sh}.d
rm -rf "$D" && mkdir -p "$D" || exit 1
# a logged trip (current, voltage, SOC) for fit-battery and gap
$EVSIM synth --vehicle $V --effect none examples/trips/demo.csv -o $D/log.csv ||
  { echo "FAIL: cannot make the test log"; exit 1; }

WRITERS="compile run synth fit gap_json"
w_compile() { o=$1; shift; $FCLC compile "$@" models/flmrb.fcl --emit fcl -o "$o"; }
w_compile_c() { o=$1; shift; $FCLC compile "$@" models/flmrb.fcl -o "$o"; }
w_run() { o=$1; shift; $EVSIM run "$@" --vehicle $V examples/trips/demo.csv -o "$o"; }
w_synth() { o=$1; shift; $EVSIM synth "$@" --vehicle $V --effect none examples/trips/demo.csv -o "$o"; }
w_fit() { o=$1; shift; $EVSIM fit-battery "$@" $D/log.csv -o "$o"; }
w_gap_json() { o=$1; shift; $EVSIM gap "$@" --vehicle $V $D/log.csv --json "$o"; }
w_gap_report() { o=$1; shift; $EVSIM gap "$@" --vehicle $V $D/log.csv --report "$o"; }

fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }
# no_temps DIR: no temporary (NAME.tmpXXXXXX) left in DIR
no_temps() { ! ls -a "$1" | grep -q '\.tmp'; }
