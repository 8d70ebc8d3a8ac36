#!/usr/bin/env bash
# Replay (issue: CAN): a run recorded as a candump log is replayed into a fresh
# fsmh-ecu twice, once with can-utils canplayer and once with fsmh-replay; the
# reaction frames (ids 0x200..0x3FF) must be byte-identical to the recorded ones.
# Usage: replay.sh FSMH_SIM FSMH_ECU WITH_VCAN WORK_DIR FSMH_REPLAY
set -u
sim=$1; ecu=$2; with_vcan=$3; work=$4; replay=$5
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
command -v canplayer >/dev/null && command -v candump >/dev/null || { echo "SKIP: can-utils not installed"; exit 77; }

# 1. Record: three cases (a crash, a steering case, a near miss) x three models, loopback transport.
printf 'ego_kmh,cutin_kmh,long_dist,lat_vel\n130,50,50,1\n100,60,20,1.2\n80,30,60,0.6\n' >"$work/cases.csv"
"$sim" sweep --cases "$work/cases.csv" --transport loopback --log "$work/recorded.log" --out "$work/rec" --quiet \
  >/dev/null || fail "recording run"
# SIM -> ECU frames (0x100..0x1FF) to replay; ECU -> SIM frames (0x200..0x3FF) to compare with.
/usr/bin/python3 - "$work" <<'PY' || fail "splitting the log"
import sys
w = sys.argv[1]
with open(w + "/recorded.log") as f, open(w + "/to_ecu.log", "w") as a, open(w + "/expected.txt", "w") as b:
    for line in f:
        frame = line.split()[2]
        can_id = int(frame.split("#")[0], 16)
        if 0x100 <= can_id < 0x200:
            a.write(line)
        elif 0x200 <= can_id < 0x400:
            b.write(frame + "\n")
PY
n_in=$(wc -l <"$work/to_ecu.log"); n_out=$(wc -l <"$work/expected.txt")
[ "$n_in" -gt 1000 ] && [ "$n_out" -gt 1000 ] || fail "recorded log too small ($n_in in, $n_out out)"

# 2. Replay twice into a fresh ECU inside one vcan session, capturing the ECU's frames with candump.
cat >"$work/run.sh" <<RUN
#!/bin/sh
for player in canplayer fsmh-replay; do
  "$ecu" --bus vcan0 --lockstep --idle-exit-s 3 2>"$work/ecu_\$player.log" &
  e=\$!
  candump -r 8388608 -L vcan0,200:600 >"$work/captured_\$player.log" &
  c=\$!
  sleep 1
  if [ \$player = canplayer ]; then
    canplayer -I "$work/to_ecu.log" -t -g 1 vcan0=vcan0 || exit 11
  else
    "$replay" --bus vcan0 "$work/to_ecu.log" --gap-us 500 || exit 12
  fi
  wait \$e
  sleep 0.5
  kill \$c; wait \$c 2>/dev/null
done
exit 0
RUN
chmod +x "$work/run.sh"
"$with_vcan" "$work/run.sh" >"$work/uml.out" 2>&1
rc=$?
[ "$rc" -eq 77 ] && { cat "$work/uml.out"; exit 77; }
[ "$rc" -eq 0 ] || { cat "$work/uml.out"; fail "replay session (rc $rc)"; }
for player in canplayer fsmh-replay; do
  awk '{print $3}' "$work/captured_$player.log" >"$work/got_$player.txt"
  if ! cmp -s "$work/expected.txt" "$work/got_$player.txt"; then
    diff "$work/expected.txt" "$work/got_$player.txt" | head -5
    cat "$work/ecu_$player.log"
    fail "reaction frames replayed with $player differ from the recording"
  fi
  echo "replay with $player: $(wc -l <"$work/got_$player.txt") reaction frames byte-identical to the recording ($n_in frames replayed); $(tail -n 1 "$work/ecu_$player.log")"
done
