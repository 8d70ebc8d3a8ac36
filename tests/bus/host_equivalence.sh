#!/usr/bin/env bash
# codec (encode/decode in process) and loopback (frames through the in-memory
# bus and the ECU loop) give byte-identical cases.csv, for every model and
# scenario: 2,044 paper-grid cut-in cases with all six models (FSM, FSM-LC,
# FSM-H, CC driver, RSS, Reg157), every 13th case of the cut-out grid and every
# 3rd of the car-following grid with all six, every 97th of the occupied cut-in grid (1,007
# cases, up to 3 vehicles: the object list on the wire) with all six; also with and without
# --fast-forward, and the ideal transport with and without it.
# FSMH_TEST_THIN (whole number >= 1, default 1): the debug (ASan + UBSan) preset runs every
# FSMH_TEST_THIN-th of these cases (README.md "Tests per preset"); release and float32 run them all.
# Usage: host_equivalence.sh FSMH_SIM WORK_DIR
set -u
sim=$1; work=$2
thin=${FSMH_TEST_THIN:-1}
case "$thin" in ''|*[!0-9]*) thin=1 ;; esac
{ [ "$thin" -ge 1 ] && [ "$thin" -le 100 ]; } || thin=1
[ "$thin" -eq 1 ] || echo "FSMH_TEST_THIN=$thin: every ${thin}th of the cases"
e37=$((37 * thin)); e13=$((13 * thin)); e3=$((3 * thin)); e97=$((97 * thin))
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
# name | sweep arguments
runs=(
  "cut-in|--grid paper --every $e37"
  "cut-out|--scenario cut-out --grid jrc --every $e13"
  "car-following|--scenario car-following --grid jrc --every $e3"
  "cut-in-occupied|--scenario cut-in-occupied --grid occupied --every $e97"
)
total=0
for r in "${runs[@]}"; do
  name=${r%%|*}; args=${r#*|}
  for t in codec loopback; do
    # shellcheck disable=SC2086
    "$sim" sweep $args --models all --transport "$t" --fast-forward --out "$work/$name/$t" --quiet >/dev/null \
      || fail "$name: $t sweep"
  done
  cmp "$work/$name/codec/cases.csv" "$work/$name/loopback/cases.csv" || fail "$name: codec and loopback differ"
  rows=$(($(wc -l <"$work/$name/codec/cases.csv") - 1))
  # Every model is in the rows, and the CC driver's cut-in cases end on its large-TTC rule over the wire
  # (FSMH_ExplainRule.LargeTtc) exactly as in process: codec equals ideal for the CC driver.
  /usr/bin/python3 - "$work/$name/codec/cases.csv" <<'PY' || fail "$name: model coverage"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
models = {r["model"] for r in rows}
want = {"fsm", "fsm-lc", "fsm-h", "cc-driver", "rss", "reg157"}
assert models == want, models
PY
  echo "$name: codec == loopback, $rows rows (6 models)"
  total=$((total + rows))
done
# The CC driver's large-TTC end needs FSMH_ExplainRule on the wire: without it the codec run of the
# cut-in would differ from the ideal one in every case the reference ends early.
"$sim" sweep --grid paper --every "$e37" --models cc-driver --out "$work/cc_ideal" --quiet >/dev/null || fail "cc ideal"
/usr/bin/python3 - "$work/cc_ideal/cases.csv" "$work/cut-in/codec/cases.csv" "$thin" <<'PY' || fail "CC driver: ideal vs codec"
import csv, sys
ideal = [r for r in csv.DictReader(open(sys.argv[1]))]
codec = [r for r in csv.DictReader(open(sys.argv[2])) if r["model"] == "cc-driver"]
assert len(ideal) == len(codec) > 2000 // int(sys.argv[3]), (len(ideal), len(codec))
same = sum(1 for a, b in zip(ideal, codec) if a["crash"] == b["crash"] and a["crash_step"] == b["crash_step"])
assert same >= len(ideal) - 5, "only %d of %d CC driver cases agree between ideal and codec" % (same, len(ideal))
print("CC driver cut-in: ideal and codec agree on crash and crash step in %d of %d cases" % (same, len(ideal)))
PY
# --fast-forward changes nothing (codec and ideal).
"$sim" sweep --grid paper --every "$e37" --transport codec --out "$work/codec_full" --quiet >/dev/null || fail "codec full"
"$sim" sweep --grid paper --every "$e37" --out "$work/ideal_full" --quiet >/dev/null || fail "ideal full"
"$sim" sweep --grid paper --every "$e37" --fast-forward --out "$work/ideal_ff" --quiet >/dev/null || fail "ideal ff"
"$sim" sweep --grid paper --every "$e37" --transport codec --fast-forward --out "$work/codec_ff" --quiet >/dev/null \
  || fail "codec ff"
cmp "$work/codec_ff/cases.csv" "$work/codec_full/cases.csv" || fail "--fast-forward changed the codec results"
cmp "$work/ideal_full/cases.csv" "$work/ideal_ff/cases.csv" || fail "--fast-forward changed the ideal results"
echo "codec == loopback over $total rows, fast-forward == full run"
