#!/usr/bin/env bash
# The bench-client test (issue 14): a client written against can_dbc/fsmh.dbc
# and the README alone (python-can over SocketCAN, canmatrix, its own CRC-8 and
# alive counters; never the project's codec) drives separately started
# fsmh-ecu processes on a real vcan0 (scripts/with-vcan: native or User-Mode
# Linux) and checks commands tick by tick against the in-process trace, every
# bad-frame class, the EcuStatus heartbeat in lockstep (with and without slot
# 0, 10 and 100 Hz) and in real time, and every status counter after a known
# sequence of faults. See tests/bus/bench_client.py for the scenarios.
# Usage: bench_client.sh FSMH_SIM FSMH_ECU WITH_VCAN WORK_DIR DBC [SCENARIOS]
set -u
sim=$1; ecu=$2; with_vcan=$3; work=$4; dbc=$5; only=${6:-}
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
"$py" -c 'import can, canmatrix' 2>/dev/null \
  || { echo "SKIP: /usr/bin/python3 lacks python-can or canmatrix (bash scripts/setup.sh installs python3-can python3-canmatrix)"; exit 77; }
# The in-process traces the bench compares with (codec transport: exact wire quantisation).
for m in fsm-h fsm; do
  "$sim" case --ego 130 --cutin 50 --dist 50 --lat 1 --model "$m" --transport codec \
    --trace "$work/trace10_$m.csv" >/dev/null || fail "trace $m"
done
"$sim" case --ego 100 --cutin 60 --dist 40 --lat 1 --model fsm-h --dt 0.01 --transport codec \
  --trace "$work/trace100_fsm-h.csv" >/dev/null || fail "trace 100 Hz"
# The CC driver reacts at tick 23 and the simulator ends the case on its large-TTC rule at tick 45.
"$sim" case --ego 100 --cutin 60 --dist 40 --lat 1 --model cc-driver --transport codec \
  --trace "$work/trace10_cc-driver.csv" >/dev/null || fail "trace cc-driver"
"$sim" case --scenario cut-out --velocity 90 --front-distance 30 --lateral-velocity -1 --model reg157 \
  --transport codec --trace "$work/trace10_reg157_cut-out.csv" >/dev/null || fail "trace reg157 cut-out"
cat >"$work/run.sh" <<RUN
#!/bin/sh
exec "$py" "$here/bench_client.py" --dbc "$dbc" --ecu "$ecu" --work "$work" \
  --trace10-fsmh "$work/trace10_fsm-h.csv" --trace10-fsm "$work/trace10_fsm.csv" \
  --trace100-fsmh "$work/trace100_fsm-h.csv" --trace10-cc "$work/trace10_cc-driver.csv" \
  --trace10-reg157-cut-out "$work/trace10_reg157_cut-out.csv" --only "$only"
RUN
chmod +x "$work/run.sh"
"$with_vcan" "$work/run.sh" >"$work/bench.out" 2>&1
rc=$?
cat "$work/bench.out"
[ "$rc" -eq 77 ] && exit 77
[ "$rc" -eq 0 ] || fail "bench client (rc $rc)"
where="natively"; [ -e /sys/class/net/vcan0 ] || where="inside User-Mode Linux"
echo "bench client: all scenarios passed ($where)"
