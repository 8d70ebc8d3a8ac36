#!/usr/bin/env bash
# Bad frames on a real vcan0 (issue: CAN): wrong DLC, bad CRC, unknown ids and
# random garbage are counted and rejected, silence beyond the timeout makes the
# real-time ECU command its fail-safe and say so in its status frame, and the
# ECU never crashes or stalls: afterwards it still answers a clean lockstep case.
# (Each reaction is also unit-tested frame by frame in test_ecu_core.cpp.)
# Usage: bad_frames.sh FSMH_SIM FSMH_ECU WITH_VCAN WORK_DIR FSMH_REPLAY
set -u
sim=$1; ecu=$2; with_vcan=$3; work=$4; replay=$5
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
command -v cansend >/dev/null && command -v cangen >/dev/null || { echo "SKIP: can-utils not installed"; exit 77; }
# 100 Hz perception frames of one case, for the real-time part (timestamps 10 ms apart).
"$sim" case --ego 100 --cutin 60 --dist 40 --lat 1 --model fsm-h --dt 0.01 --transport loopback --log "$work/rt.log" \
  >/dev/null || fail "recording"
/usr/bin/python3 - "$work" <<'PY' || fail "filtering"
import sys
w = sys.argv[1]
lines = [l for l in open(w + "/rt.log") if 0x120 <= int(l.split()[2].split("#")[0], 16) < 0x200]
open(w + "/rt_in.log", "w").writelines(lines[: 4 * 100])   # about 1 s of data, then silence
PY
cat >"$work/run.sh" <<RUN
#!/bin/sh
# Lockstep ECU under abuse.
"$ecu" --bus vcan0 --lockstep --slots 1 --idle-exit-s 2 2>"$work/ecu_lockstep.log" &
e=\$!
sleep 1
cansend vcan0 160#0011                      # wrong DLC (2)
cansend vcan0 160#00112233445566FF          # bad CRC
cansend vcan0 1F5#0102030405060708          # unknown id in the ECU's range
cangen vcan0 -g 0 -n 3000 -I r -L r -D r    # random ids, lengths, data
"$sim" case --ego 130 --cutin 50 --dist 50 --lat 1 --model fsm-h --transport socketcan --bus vcan0 >"$work/case.txt" 2>&1
echo "case rc \$?" >>"$work/case.txt"
wait \$e
echo "ecu rc \$?" >>"$work/case.txt"
# Real-time ECU: 1.5 s of data, then silence.
"$ecu" --bus vcan0 --period-ms 10 --duration-s 8 2>"$work/ecu_rt.log" &
r=\$!
candump -r 8388608 -L vcan0,200:700,300:7FF >"$work/rt_out.log" &
c=\$!
sleep 1
"$replay" --bus vcan0 "$work/rt_in.log" --realtime
wait \$r
echo "rt rc \$?" >>"$work/case.txt"
kill \$c; wait \$c 2>/dev/null
exit 0
RUN
chmod +x "$work/run.sh"
"$with_vcan" "$work/run.sh" >"$work/uml.out" 2>&1
rc=$?
[ "$rc" -eq 77 ] && { cat "$work/uml.out"; exit 77; }
[ "$rc" -eq 0 ] || { cat "$work/uml.out"; fail "session (rc $rc)"; }
cat "$work/case.txt" "$work/ecu_lockstep.log" "$work/ecu_rt.log"
grep -q "case rc 0" "$work/case.txt" || fail "the ECU stopped answering after the bad frames"
grep -q "ecu rc 0" "$work/case.txt" || fail "the lockstep ECU did not exit cleanly"
grep -q "rt rc 0" "$work/case.txt" || fail "the real-time ECU did not exit cleanly"
/usr/bin/python3 - "$work" <<'PY' || exit 1
import re, sys
w = sys.argv[1]
lock = open(w + "/ecu_lockstep.log").read()
num = lambda name, text: int(re.search(name + r" (\d+)", text).group(1))
assert num("crc", lock) >= 1, "bad CRC not counted"
assert num("dlc", lock) >= 1, "wrong DLC not counted"
assert num("unknown id", lock) >= 1, "unknown id not counted"
rt = open(w + "/ecu_rt.log").read()
assert num("timeouts", rt) >= 1, "silence not detected"
# Command frames after the silence: phase fault (5) with the timeout bit; status: EcuState failsafe (2).
last_cmd = last_status = None
for line in open(w + "/rt_out.log"):
    can_id, data = line.split()[2].split("#")
    raw = int.from_bytes(bytes.fromhex(data), "little")
    if int(can_id, 16) == 0x200:
        last_cmd = ((raw >> 44) & 7, (raw >> 47) & 0xFFF)
    elif int(can_id, 16) == 0x300:
        last_status = (raw >> 12) & 7
assert last_cmd is not None and last_cmd[0] == 5 and (last_cmd[1] & 0x100), last_cmd
assert last_status == 2, last_status
print("bad frames: counted and rejected; silence -> fail-safe (phase fault, timeout bit, status failsafe); ECU kept answering")
PY
