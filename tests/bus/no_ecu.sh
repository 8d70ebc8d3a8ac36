#!/usr/bin/env bash
# The SocketCAN transport's failures on a real vcan0: with no fsmh-ecu on the bus the sweep gives up
# after the 2 s answer timeout, and on an interface that does not exist it stops at once; each time
# the last line on stderr says why, the exit status is 1 and no result file is left (as every failed
# run: tests/sim/cli_test.sh).
# Usage: no_ecu.sh FSMH_SIM FSMH_ECU WITH_VCAN WORK_DIR FSMH_REPLAY (the ECU and replay are unused)
set -u
sim=$1; with_vcan=$3; work=$4
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
cat >"$work/run.sh" <<RUN
#!/bin/sh
"$sim" sweep --grid paper --every 20000 --models fsm --transport socketcan --bus vcan0 --out "$work/none" \
  --quiet >/dev/null 2>"$work/none.err"
echo \$? >"$work/none.rc"
"$sim" sweep --grid paper --every 20000 --models fsm --transport socketcan --bus vcan9 --out "$work/nodev" \
  --quiet >/dev/null 2>"$work/nodev.err"
echo \$? >"$work/nodev.rc"
RUN
chmod +x "$work/run.sh"
"$with_vcan" "$work/run.sh" >"$work/uml.out" 2>&1
rc=$?
[ "$rc" -eq 77 ] && { cat "$work/uml.out"; exit 77; }
[ "$rc" -eq 0 ] || { cat "$work/uml.out"; fail "with-vcan (rc $rc)"; }
check() {  # check NAME EXPECTED_LAST_LINE
  [ "$(cat "$work/$1.rc")" = 1 ] || fail "$1: exit $(cat "$work/$1.rc"), expected 1: $(cat "$work/$1.err")"
  [ "$(tail -n 1 "$work/$1.err")" = "$2" ] || fail "$1: last stderr line '$(tail -n 1 "$work/$1.err")', expected '$2'"
  [ -z "$(ls -A "$work/$1" 2>/dev/null)" ] || fail "$1: left files behind: $(ls -A "$work/$1")"
  echo "ok $1: $2"
}
check none "fsmh-sim: no answer from fsmh-ecu on vcan0 within 2 s (is it running with --lockstep?)"
check nodev "fsmh-sim: SocketCAN vcan9: no such interface (No such device)"
