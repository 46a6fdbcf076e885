#!/bin/sh
# out_special_files (issue 15 #4): what -o does to what is already there, for
# every command that writes a file (fclc compile; evsim run, synth,
# fit-battery, gap --json; gap --report for directories), by case:
#   dev_null          -o /dev/null writes in place: exit 0, still the device
#   fifo              -o FIFO writes into the FIFO (a reader gets the output)
#                     and leaves it a FIFO
#   read_only         a file without write permission is refused (exit 1,
#                     "read-only", contents kept), even as root
#   symlink           a link is followed: its file gets the output, the
#                     link stays a link
#   dangling_symlink  a link to nothing is refused, and nothing is created
#   mode_kept         a replaced file keeps its permission bits
#   new_file_mode     a new file gets 0666 less the umask
# and no temporary is left behind in any case.
cd "$(dirname "$0")/.." || exit 2
. tests/out_lib.inc
umask 022
for w in $WRITERS; do
  d=$D/$w
  mkdir -p $d
  # dev_null
  if w_$w /dev/null >/dev/null 2>$d/err && [ -c /dev/null ]; then ok "$w dev_null"
  else bad "$w dev_null: exit $? or /dev/null replaced"; cat $d/err; fi
  # fifo
  mkfifo $d/fifo
  timeout 60 cat $d/fifo >$d/fifo.got &
  reader=$!
  w_$w $d/fifo >/dev/null 2>$d/err
  rc=$?
  wait $reader
  if [ $rc -eq 0 ] && [ -p $d/fifo ] && [ -s $d/fifo.got ]; then ok "$w fifo"
  else bad "$w fifo: exit $rc, fifo kept: $([ -p $d/fifo ] && echo yes || echo no), $(wc -c <$d/fifo.got) bytes read"; cat $d/err; fi
  # read_only
  echo keep >$d/ro && chmod 444 $d/ro
  w_$w $d/ro >/dev/null 2>$d/err
  rc=$?
  if [ $rc -eq 1 ] && [ "$(cat $d/ro)" = keep ] && grep -q "read-only" $d/err; then ok "$w read_only"
  else bad "$w read_only: exit $rc, contents '$(head -c 20 $d/ro)'"; cat $d/err; fi
  # symlink
  echo old >$d/real && ln -s real $d/link
  w_$w $d/link >/dev/null 2>$d/err
  rc=$?
  if [ $rc -eq 0 ] && [ -L $d/link ] && [ "$(readlink $d/link)" = real ] && [ -s $d/real ] &&
     [ "$(cat $d/real)" != old ]; then ok "$w symlink"
  else bad "$w symlink: exit $rc, link kept: $([ -L $d/link ] && echo yes || echo no)"; cat $d/err; fi
  # dangling_symlink
  ln -s nowhere $d/dangling
  w_$w $d/dangling >/dev/null 2>$d/err
  rc=$?
  if [ $rc -eq 1 ] && [ ! -e $d/nowhere ] && grep -q "symbolic link" $d/err; then ok "$w dangling_symlink"
  else bad "$w dangling_symlink: exit $rc"; cat $d/err; fi
  # mode_kept, new_file_mode
  echo old >$d/m640 && chmod 640 $d/m640
  w_$w $d/m640 >/dev/null 2>$d/err && w_$w $d/new >/dev/null 2>>$d/err
  rc=$?
  m1=$(stat -c %a $d/m640) m2=$(stat -c %a $d/new 2>/dev/null)
  if [ $rc -eq 0 ] && [ "$m1" = 640 ] && [ "$m2" = 644 ] && [ "$(cat $d/m640)" != old ]; then
    ok "$w mode_kept new_file_mode"
  else bad "$w mode_kept/new_file_mode: exit $rc, modes $m1 $m2 (want 640 644)"; cat $d/err; fi
  no_temps $d || bad "$w: temporaries left: $(ls -a $d | grep '\.tmp' | tr '\n' ' ')"
done

# gap --report DIR: the directory forms (a failure above is not turned into
# a skip when gnuplot is absent)
[ $fail -eq 0 ] || exit 1
need_cmd gnuplot
d=$D/report
mkdir -p $d/existing && echo mine >$d/existing/notes.txt
if w_gap_report $d/existing --quiet 2>$d/err && [ "$(cat $d/existing/notes.txt)" = mine ] &&
   [ -s $d/existing/index.html ]; then ok "gap_report into_existing_dir (other files kept)"
else bad "gap_report into_existing_dir"; cat $d/err; fi
ln -s existing $d/dirlink
if w_gap_report $d/dirlink --quiet 2>$d/err && [ -L $d/dirlink ]; then ok "gap_report symlink"
else bad "gap_report symlink"; cat $d/err; fi
echo file >$d/afile
w_gap_report $d/afile --quiet 2>$d/err
rc=$?
if [ $rc -eq 1 ] && [ "$(cat $d/afile)" = file ]; then ok "gap_report onto_a_file refused"
else bad "gap_report onto_a_file: exit $rc"; cat $d/err; fi
mkdir $d/rodir && chmod 555 $d/rodir
w_gap_report $d/rodir --quiet 2>$d/err
rc=$?
if [ $rc -eq 1 ] && [ -z "$(ls $d/rodir)" ] && grep -q "read-only" $d/err; then ok "gap_report read_only_dir"
else bad "gap_report read_only_dir: exit $rc"; cat $d/err; fi
no_temps $d || bad "gap_report: temporaries left: $(ls -a $d | grep '\.tmp' | tr '\n' ' ')"
exit $fail
