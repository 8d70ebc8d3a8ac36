#!/usr/bin/env bash
# Real-time mode (issue: CAN): fsmh-ecu steps at 100 Hz on an absolute-deadline
# clock for 10 s while 100 Hz perception frames arrive over vcan0; it reports
# overruns and the frame-in to frame-out latency (median, p99, max). Printed,
# not asserted (inside User-Mode Linux the figures describe UML's timers).
# Usage: realtime.sh FSMH_SIM FSMH_ECU WITH_VCAN WORK_DIR FSMH_REPLAY
set -u
sim=$1; ecu=$2; with_vcan=$3; work=$4; replay=$5
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
"$sim" case --ego 100 --cutin 60 --dist 40 --lat 1 --model fsm-h --dt 0.01 --transport loopback --log "$work/rt.log" \
  >/dev/null || fail "recording"
/usr/bin/python3 - "$work" <<'PY' || fail "filtering"
import sys
w = sys.argv[1]
lines = [l for l in open(w + "/rt.log") if 0x120 <= int(l.split()[2].split("#")[0], 16) < 0x200]
open(w + "/rt_in.log", "w").writelines(lines)
PY
cat >"$work/run.sh" <<RUN
#!/bin/sh
"$ecu" --bus vcan0 --period-ms 10 --duration-s 10 2>"$work/ecu.log" &
e=\$!
sleep 1
timeout 10 "$replay" --bus vcan0 "$work/rt_in.log" --realtime
wait \$e
echo "ecu rc \$?" >>"$work/ecu.log"
RUN
chmod +x "$work/run.sh"
"$with_vcan" "$work/run.sh" >"$work/uml.out" 2>&1
rc=$?
[ "$rc" -eq 77 ] && { cat "$work/uml.out"; exit 77; }
cat "$work/uml.out" "$work/ecu.log"
grep -q "ecu rc 0" "$work/ecu.log" || fail "the real-time ECU failed"
grep -q "latency median" "$work/ecu.log" || fail "no latency figures"
where="natively"; [ -e /sys/class/net/vcan0 ] || where="inside User-Mode Linux"
echo "real time: measured $where (see the fsmh-ecu lines above)"
