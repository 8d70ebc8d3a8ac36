#!/usr/bin/env bash
# fsmh — host timing run of the real-time ECU loop: fsmh-ecu --period-ms N (the
# same EcuLoop::cycle + EcuCore as on SocketCAN) over the AF_UNIX datagram bus
# (no kernel CAN, no User-Mode Linux: the host's own scheduler and timers),
# with fsmh-stimulus playing the simulator's side: a recorded FSM-H cut-in case
# (100 km/h, cut-in 60 km/h at 40 m, 1 m/s lateral; fsmh-sim case --log),
# one tick per period, half a period before the ECU's deadline. Both try
# SCHED_FIFO (ECU 50, stimulus 40) and mlockall; the reports say what was granted.
#
# usage: scripts/timing.sh [SECONDS]     (default 600 = 10 minutes per rate)
# Runs 100 Hz (10 ms) and 1 kHz (1 ms) one after the other and prints the table.
# Environment:
#   FSMH_TIMING_BUILD  a built build folder to use as it is (the ctest smoke passes
#                      its own); default: the release preset, configured and built here
#   FSMH_TIMING_OUT    folder of the reports (default <build>/timing)
#   FSMH_TIMING_RATES  rates in Hz, default "100 1000" (each must divide 1000)
#
# Per rate: <out>/timing_<rate>hz.json (fsmh-ecu --stats: histograms of wake-up
# jitter, cycle time and frame-in to frame-out latency, counters, machine and
# load average at start and end), ecu_/stimulus_<rate>hz.err (their summary
# lines). Each report is checked by tests/timing/check_stats.py. Figures are
# printed, never compared with a limit. Exit status: 0 ok, 1 a run or a check
# failed, 2 usage.
set -euo pipefail

cd "$(dirname "$0")/.."
secs=${1:-600}
if ! [[ "$secs" =~ ^[1-9][0-9]*$ ]]; then
    echo "timing.sh: SECONDS must be a positive whole number, not '$secs'" >&2
    exit 2
fi
rates=${FSMH_TIMING_RATES:-100 1000}
if [[ -n "${FSMH_TIMING_BUILD:-}" ]]; then
    build=$FSMH_TIMING_BUILD
else
    cmake --preset release >/dev/null
    cmake --build --preset release -j2 --target fsmh-ecu fsmh-stimulus fsmh-sim >/dev/null
    build=build/release
fi
out=${FSMH_TIMING_OUT:-$build/timing}
ecu=$build/port/fsmh-ecu
stim=$build/port/fsmh-stimulus
sim=$build/sim_host/fsmh-sim
for exe in "$ecu" "$stim" "$sim"; do
    if [[ ! -x "$exe" ]]; then
        echo "timing.sh: $exe is not built" >&2
        exit 1
    fi
done
mkdir -p "$out"

status=0
reports=()
ecu_pid=""
stim_pid=""
# Interrupted: stop the two processes this script started (by their pids).
trap 'for p in $ecu_pid $stim_pid; do kill "$p" 2>/dev/null || true; done; exit 130' INT TERM
for rate in $rates; do
    if ! [[ "$rate" =~ ^[1-9][0-9]*$ ]] || (( 1000 % rate != 0 )); then
        echo "timing.sh: rate '$rate' Hz does not divide 1000" >&2
        exit 2
    fi
    period=$((1000 / rate))
    dt=$(python3 -c "print(1 / $rate)")
    log=$out/case_${rate}hz.log
    report=$out/timing_${rate}hz.json
    rm -f "$report"
    "$sim" case --ego 100 --cutin 60 --dist 40 --lat 1 --model fsm-h --dt "$dt" --transport loopback \
        --log "$log" >/dev/null
    # A bus name of this run only (abstract AF_UNIX names are host-wide).
    name=fsmh-timing-$$-$rate
    echo "timing.sh: $rate Hz for $secs s (load average before: $(cut -d' ' -f1-3 /proc/loadavg))"
    "$ecu" --bus "unix:$name" --period-ms "$period" --duration-s "$secs" --stats "$report" --quiet \
        2>"$out/ecu_${rate}hz.err" &
    ecu_pid=$!
    # The stimulus waits (up to 10 s) for the ECU's first frame, and stops a
    # second after the ECU's last.
    "$stim" --bus "unix:$name" --period-ms "$period" "$log" 2>"$out/stimulus_${rate}hz.err" &
    stim_pid=$!
    ecu_rc=0
    wait "$ecu_pid" || ecu_rc=$?
    stim_rc=0
    wait "$stim_pid" || stim_rc=$?
    ecu_pid=""
    stim_pid=""
    cat "$out/ecu_${rate}hz.err" "$out/stimulus_${rate}hz.err"
    if [[ $ecu_rc -ne 0 || $stim_rc -ne 0 ]]; then
        echo "timing.sh: $rate Hz: fsmh-ecu exit $ecu_rc, fsmh-stimulus exit $stim_rc" >&2
        status=1
        continue
    fi
    if ! python3 tests/timing/check_stats.py "$report"; then
        status=1
        continue
    fi
    reports+=("$report")
done

if [[ ${#reports[@]} -gt 0 ]]; then
    python3 - "${reports[@]}" <<'EOF'
import json, sys
rows = [json.load(open(p, encoding="utf-8")) for p in sys.argv[1:]]
m = rows[0]["machine"]
print()
print("machine: %s, %d CPUs, %s" % (m["cpu_model"], m["cpus"], m["kernel"]))
def q(h):
    return "%.1f / %.1f / %.1f / %.1f" % (h["p50"], h["p99"], h["p99_9"], h["max"])
fmt = "%-7s %7s %9s %9s %9s  %-34s %-34s %9s  %-22s %-30s %s"
print(fmt % ("rate", "seconds", "cycles", "computed", "overruns", "wake-up jitter us p50/p99/p99.9/max",
             "frame in->out us p50/p99/p99.9/max", "cycle p99", "scheduling", "load avg start -> end", "steal s"))
for r in rows:
    rt = r["realtime"]
    sched = ("SCHED_FIFO %d" % rt["priority"]) if rt["sched_fifo"] else "SCHED_OTHER"
    sched += ", mlocked" if rt["memory_locked"] else ", not locked"
    la = r["machine"]["loadavg_start"], r["machine"]["loadavg_end"]
    print(fmt % ("%d Hz" % r["rate_hz"], "%.0f" % r["duration_s"], r["cycles"], r["steps_computed"], r["overruns"],
                 q(r["wakeup_jitter_us"]), q(r["latency_us"]), "%.1f" % r["cycle_us"]["p99"], sched,
                 "%.2f %.2f %.2f -> %.2f %.2f %.2f" % (tuple(la[0]) + tuple(la[1])),
                 "%.2f" % r["machine"]["cpu_steal_s"]))
EOF
fi
exit $status
