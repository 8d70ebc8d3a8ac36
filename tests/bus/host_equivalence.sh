#!/usr/bin/env bash
# codec (encode/decode in process) and loopback (frames through the in-memory
# bus and the ECU loop) give byte-identical cases.csv over 2,044 paper-grid
# cases and three models; also with and without --fast-forward, and the ideal
# transport with and without it. Usage: host_equivalence.sh FSMH_SIM WORK_DIR
set -u
sim=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
for t in codec loopback; do
  "$sim" sweep --grid paper --every 37 --transport "$t" --fast-forward --out "$work/$t" --quiet >/dev/null \
    || fail "$t sweep"
done
"$sim" sweep --grid paper --every 37 --transport codec --out "$work/codec_full" --quiet >/dev/null || fail "codec full"
"$sim" sweep --grid paper --every 37 --out "$work/ideal_full" --quiet >/dev/null || fail "ideal full"
"$sim" sweep --grid paper --every 37 --fast-forward --out "$work/ideal_ff" --quiet >/dev/null || fail "ideal ff"
cmp "$work/codec/cases.csv" "$work/loopback/cases.csv" || fail "codec and loopback differ"
cmp "$work/codec/cases.csv" "$work/codec_full/cases.csv" || fail "--fast-forward changed the codec results"
cmp "$work/ideal_full/cases.csv" "$work/ideal_ff/cases.csv" || fail "--fast-forward changed the ideal results"
echo "codec == loopback, fast-forward == full run: $(($(wc -l <"$work/codec/cases.csv") - 1)) rows"
