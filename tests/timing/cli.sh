#!/usr/bin/env bash
# fsmh-ecu's timing options and fsmh-stimulus: bad input gets one clear line
# and a non-zero exit, and no statistics file is left behind.
# usage: cli.sh FSMH_ECU FSMH_STIMULUS WORK_DIR
set -u
ecu=$1; stim=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
failures=0
# expect CODE "TEXT" CMD...: exit status CODE and TEXT in stderr.
expect() {
    local code=$1 text=$2; shift 2
    "$@" >"$work/out" 2>"$work/err"
    local rc=$?
    if [[ $rc -ne $code ]] || ! grep -qF -- "$text" "$work/err"; then
        echo "FAIL: $* -> exit $rc (want $code), stderr: $(cat "$work/err") (want: $text)"
        failures=$((failures + 1))
    else
        echo "ok   $(basename "$1") ${*:2} -> $rc: $(head -1 "$work/err")"
    fi
}
name=cli-$$
expect 2 "fsmh-ecu: --bus unix:NAME runs in real time only (--period-ms N)" "$ecu" --bus "unix:$name"
expect 2 "fsmh-ecu: --stats FILE needs real time (--period-ms N)" "$ecu" --bus vcan0 --stats "$work/s.json"
expect 2 "fsmh-ecu: cannot write the statistics file '$work/no/s.json': no folder '$work/no'" \
    "$ecu" --bus "unix:$name" --period-ms 10 --stats "$work/no/s.json"
expect 2 "fsmh-ecu: --stats needs a file name" "$ecu" --bus "unix:$name" --period-ms 10 --stats "$work/"
expect 1 "fsmh-ecu: unix:bad/name: the name must be 1..48 characters" \
    "$ecu" --bus unix:bad/name --period-ms 10 --duration-s 1
# One ECU per name: a second one is refused while the first runs.
"$ecu" --bus "unix:$name" --period-ms 10 --duration-s 3 --quiet 2>"$work/first.err" &
first=$!
sleep 0.5
expect 1 "fsmh-ecu: unix:$name: the ecu end cannot be bound: it is already in use" \
    "$ecu" --bus "unix:$name" --period-ms 10 --duration-s 1
wait "$first" || { echo "FAIL: the first ECU failed: $(cat "$work/first.err")"; failures=$((failures + 1)); }

expect 2 "fsmh-stimulus: --bus unix:NAME is required" "$stim" --period-ms 10 "$work/none.log"
expect 2 "fsmh-stimulus: --period-ms N is required" "$stim" --bus "unix:$name" "$work/none.log"
expect 2 "fsmh-stimulus: --lead needs a fraction of a period" "$stim" --bus "unix:$name" --period-ms 10 --lead 1 x.log
expect 2 "fsmh-stimulus: a LOG of a case is required" "$stim" --bus "unix:$name" --period-ms 10
expect 1 "fsmh-stimulus: " "$stim" --bus "unix:$name" --period-ms 10 "$work/none.log"
printf '(0000000000.000000) vcan0 160#1840547EA0B51204\n' >"$work/nosync.log"
expect 1 "has no FSMH_Sync frame" "$stim" --bus "unix:$name" --period-ms 10 "$work/nosync.log"
printf '(0000000000.000000) vcan0 200#C200000000000000\n' >"$work/ecuonly.log"
expect 1 "has no SIM -> ECU frame" "$stim" --bus "unix:$name" --period-ms 10 "$work/ecuonly.log"
printf '(0000000000.000000) vcan0 160#1840547EA0B51204\n(0000000000.000000) vcan0 100#7300000000600000\n' \
    >"$work/tick.log"
expect 1 "fsmh-stimulus: no frame from the ECU within 0.2 s" \
    "$stim" --bus "unix:$name" --period-ms 10 --wait-s 0.2 "$work/tick.log"

if ls "$work"/*.json "$work"/no 2>/dev/null | grep -q .; then
    echo "FAIL: a statistics file was left: $(ls "$work")"
    failures=$((failures + 1))
fi
if [[ $failures -ne 0 ]]; then
    echo "FAIL: $failures check(s)"
    exit 1
fi
echo "OK: every bad input got its line and exit status"
