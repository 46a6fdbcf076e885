#!/bin/sh
# --emit fcl round trip: FLmRB and every corpus model the front end accepts,
# written as canonical IEC FCL, re-parse without error to the same model
# (build/be_same compares the flat models field by field and the outputs of
# fz_eval on random inputs and every parameter value), and writing the
# result again gives the same text: the canonical form is a fixed point.
. tests/be_lib.inc
be_need_fclc
need_built build/be_same
be_workdir fcl
n=0 fails=0
be_models flmrb >$D/models.txt
while read -r f b; do
  n=$((n + 1))
  opt=
  [ "$b" = - ] || opt="--block $b"
  if ! $FCLC compile "$f" $opt --emit fcl -o $D/m$n.fcl 2>$D/m$n.err; then
    echo "FAIL: $f $opt: --emit fcl failed"
    cat $D/m$n.err
    fails=$((fails + 1))
    continue
  fi
  if ! out=$(build/be_same "$f" $D/m$n.fcl $opt 2>&1); then
    echo "FAIL: $f $opt: $out" | head -5
    fails=$((fails + 1))
    continue
  fi
  $FCLC compile $D/m$n.fcl --emit fcl -o $D/m$n.again.fcl 2>/dev/null
  if [ "$(sed 1d $D/m$n.fcl | cksum)" != "$(sed 1d $D/m$n.again.fcl | cksum)" ]; then
    echo "FAIL: $f $opt: the canonical form is not a fixed point"
    fails=$((fails + 1))
    continue
  fi
  echo "ok: $f $opt"
done <$D/models.txt
echo "$n models round-tripped through --emit fcl, $fails failures"
[ $fails -eq 0 ] && [ $n -gt 0 ] || exit 1
be_done
