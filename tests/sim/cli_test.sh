#!/usr/bin/env bash
# End-to-end checks of the fsmh-sim command line. Usage: cli_test.sh MODE FSMH_SIM SHARED_DIR WORK_DIR
set -u
mode=$1; sim=$2; data=$3; work=$4
py=/usr/bin/python3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

# Expect a command to fail with a given exit code, print exactly one line on
# stderr starting with "fsmh-sim: ", and print nothing on stdout.
expect_error() {
  local code=$1; shift
  "$@" >"$work/out.txt" 2>"$work/err.txt"; local rc=$?
  [ "$rc" -eq "$code" ] || fail "'$*' exited $rc, expected $code"
  [ "$(wc -l <"$work/err.txt")" -eq 1 ] || fail "'$*' printed $(wc -l <"$work/err.txt") stderr lines: $(cat "$work/err.txt")"
  grep -q '^fsmh-sim: ' "$work/err.txt" || fail "'$*' error line lacks the prefix: $(cat "$work/err.txt")"
  [ ! -s "$work/out.txt" ] || fail "'$*' printed on stdout"
}

case "$mode" in
reduced-sweep)
  # Every 50th paper case, all three models: internal consistency of the outputs.
  "$sim" sweep --grid paper --every 50 --out "$work/s" --threads 2 --quiet >"$work/report.txt" || fail "sweep failed"
  grep -q 'Crashes by ego speed' "$work/report.txt" || fail "no crash table printed"
  grep -q 'TTC at the brake-to-steer switch' "$work/report.txt" || fail "no switch TTC printed"
  "$py" - "$work/s" <<'PY' || exit 1
import csv, json, sys, collections
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/cases.csv")))
s = json.load(open(d + "/summary.json"))
n = s["cases"]
assert n == 1512, n                      # ceil(75600 / 50)
assert s["grid"] == "paper" and s["seed"] == 157 and s["every"] == 50
assert s["lat_completion"] == "latched"
models = ["fsm", "fsm-lc", "fsm-h"]
assert list(s["models"]) == models
ids = collections.defaultdict(set)
for r in rows:
    ids[r["model"]].add(int(r["case_id"]))
for m in models:
    assert ids[m] == set(range(n)), m     # every case exactly once per model
    mr = [r for r in rows if r["model"] == m]
    assert len(mr) == n
    st = s["models"][m]
    crashes = sum(r["crash"] == "True" for r in mr)
    assert st["crashes"] == crashes, (m, st["crashes"], crashes)
    assert sum(e["cases"] for e in st["by_ego_kmh"]) == n
    assert sum(e["crashes"] for e in st["by_ego_kmh"]) == crashes
    for e in st["by_ego_kmh"]:
        assert e["crashes"] == sum(r["crash"] == "True" and float(r["ego_kmh"]) == e["ego_kmh"] for r in mr)
    for r in mr:
        crash = r["crash"] == "True"
        assert (r["impact_speed_rel"] != "") == crash and (int(r["crash_step"]) >= 0) == crash
        assert (r["crash_type"] != "0") == crash
    if m == "fsm":
        assert all(r["steered"] == "" and r["switch_step"] == "" for r in mr)
        assert st["ay_sign_changes_over_1"] == 0    # FSM never steers
    else:
        steered = sum(r["steered"] == "True" for r in mr)
        assert st["steered"] == steered
        assert st["pfs_only"] == sum(r["pfs_only"] == "True" for r in mr)
        # pfs_only: reacted, never steered, no crash
        for r in mr:
            if r["pfs_only"] == "True":
                assert r["steered"] == "False" and r["crash"] == "False" and int(r["react_step"]) >= 0
            assert (r["switch_step"] != "") == (r["steered"] == "True")
        assert st["switch_ttc"]["count"] <= steered
        assert 0 <= st["ay_sign_changes_over_1"] <= steered   # only a case that steers can reverse a_y
        assert st["ay_sign_changes_over_1"] == 0, st           # latched completion: at most one reversal
# FSM-LC never steers less than FSM-H needs to? No model claim; only: the lateral models crash less than FSM here.
assert s["models"]["fsm-h"]["crashes"] < s["models"]["fsm"]["crashes"]
print("reduced sweep consistent:", {m: s["models"][m]["crashes"] for m in models})
PY
  ;;
threads)
  # Same sweep with 1 and 2 threads, and run twice: byte-identical files.
  "$sim" sweep --grid paper --every 25 --out "$work/t1" --threads 1 --quiet >/dev/null || fail "sweep (1 thread) failed"
  "$sim" sweep --grid paper --every 25 --out "$work/t2" --threads 2 --quiet >/dev/null || fail "sweep (2 threads) failed"
  "$sim" sweep --grid paper --every 25 --out "$work/t3" --threads 2 --quiet >/dev/null || fail "sweep (again) failed"
  for f in cases.csv summary.json report.txt; do
    cmp "$work/t1/$f" "$work/t2/$f" || fail "$f differs between 1 and 2 threads"
    cmp "$work/t2/$f" "$work/t3/$f" || fail "$f differs run to run"
  done
  echo "1 and 2 threads, and two runs: byte-identical ($(wc -l <"$work/t1/cases.csv") lines)"
  ;;
case-file)
  # A published case list runs as is: the JRC reference sample (extra columns ignored).
  "$sim" sweep --cases "$data/jrc_reference_sample.csv" --models fsm --param-set jrc --out "$work/c" --quiet \
    >/dev/null || fail "sweep --cases failed"
  "$py" - "$work/c" "$data/jrc_reference_sample.csv" <<'PY' || exit 1
import csv, sys
ours = list(csv.DictReader(open(sys.argv[1] + "/cases.csv")))
ref = list(csv.DictReader(open(sys.argv[2])))
assert len(ours) == len(ref) == 1100
for o, r in zip(ours, ref):
    for k in ("ego_kmh", "cutin_kmh", "long_dist", "lat_vel"):
        assert float(o[k]) == float(r[k]), (k, o[k], r[k])   # read exactly as written
    if r["model"] == "FSM":
        for k in ("crash", "crash_type", "crash_step", "react_step"):
            assert o[k] == r[k], (k, o[k], r[k], r)
print("case file: 1100 rows read as written; FSM rows agree with the reference")
PY
  ;;
trace)
  "$sim" case --ego 130 --cutin 50 --dist 50 --lat 1 --model fsm-h --trace "$work/trace.csv" >"$work/case.txt" \
    || fail "case failed"
  grep -q 'outcome: no collision' "$work/case.txt" || fail "FSM-H should avoid the illustrative case"
  grep -q 'evasive' "$work/case.txt" || fail "no evasive phase in the timeline"
  grep -q 't_from_cutin_s' "$work/case.txt" || fail "timeline lacks cut-in relative time"
  "$py" - "$work/trace.csv" <<'PY' || exit 1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 350 + 7, len(rows)        # loop indices 0 .. 349 + n with n = 7
need = ["ego_x_m", "ego_y_m", "ego_vx_mps", "ego_vy_mps", "ego_ax_mps2", "ego_ay_mps2", "cut_x_m", "cut_y_m",
        "pfs", "pfs_safe_m", "pfs_unsafe_m", "cfs_lc", "cfs_lc_safe_m", "cfs_lc_unsafe_m", "phase", "faults"]
for k in need:
    assert k in rows[0], k
assert {r["phase"] for r in rows} >= {"nominal", "perceiving", "lane_check", "evasive"}
# Every perception field is in the trace; the simulator's target is 4.3 m x 1.9 m, both lanes free.
for r in rows:
    # what the controller saw: 4.3 and 1.9 in its scalar (float32 prints 4.300000190734863)
    assert abs(float(r["target_length_m"]) - 4.3) < 1e-6 and abs(float(r["target_width_m"]) - 1.9) < 1e-6, r
    assert (r["left_lane_free"], r["right_lane_free"]) == ("1", "1"), r
print("trace ok:", len(rows), "ticks")
PY
  "$sim" case --ego 130 --cutin 50 --dist 50 --lat 1 --model fsm >"$work/fsm.txt" || fail "case fsm failed"
  grep -q 'outcome: COLLISION at tick 42' "$work/fsm.txt" || fail "FSM should collide at tick 42"
  # The lateral completion is selectable and printed (issue 13: latched by default).
  grep -q 'lateral completion latched' "$work/case.txt" || fail "case header lacks the lateral completion"
  "$sim" case --ego 130 --cutin 50 --dist 50 --lat 1 --model fsm-h --lat-completion reevaluated \
    --trace "$work/trace_re.csv" >"$work/case_re.txt" || fail "case --lat-completion reevaluated failed"
  grep -q 'lateral completion reevaluated' "$work/case_re.txt" || fail "reevaluated not printed"
  "$py" - "$work/trace.csv" "$work/trace_re.csv" <<'PY' || exit 1
import csv, sys
def reversals(path):
    signs = [(float(r["cmd_ay_mps2"]) > 0) - (float(r["cmd_ay_mps2"]) < 0) for r in csv.DictReader(open(path))]
    nz = [s for s in signs if s != 0]
    return sum(1 for a, b in zip(nz, nz[1:]) if a != b)
assert reversals(sys.argv[1]) == 1, reversals(sys.argv[1])   # latched: one escape, one completion
assert reversals(sys.argv[2]) == 3, reversals(sys.argv[2])   # issue 13's chatter
print("a_y reversals: latched 1, reevaluated 3")
PY
  # The rate-limited actuation runs the jerk-limited command (docs/models.md "Jerk-limited lateral command"):
  # the case header names it, the command changes by at most J_y dt = 1 m/s^2 per tick, the actuated a_y is
  # the command, and the ego ends at rest (|v_y| <= 1e-3) at |y| = 2.2 m.
  "$sim" case --ego 130 --cutin 50 --dist 50 --lat 1 --model fsm-h --lat-actuation limited \
    --trace "$work/trace_jl.csv" >"$work/case_jl.txt" || fail "case --lat-actuation limited failed"
  grep -q 'lateral command jerk-limited' "$work/case_jl.txt" || fail "the jerk-limited command not printed"
  "$py" - "$work/trace_jl.csv" <<'PY' || exit 1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ay = [float(r["cmd_ay_mps2"]) for r in rows]
assert max(abs(b - a) for a, b in zip(ay, ay[1:])) <= 1.0 + 1e-6
assert max(abs(float(r["ego_ay_mps2"]) - float(r["cmd_ay_mps2"])) for r in rows) <= 1e-9
assert abs(float(rows[-1]["ego_vy_mps"])) <= 1e-3, rows[-1]["ego_vy_mps"]
assert abs(abs(float(rows[-1]["ego_y_m"])) - 2.2) <= 2e-3, rows[-1]["ego_y_m"]
print("limited actuation: jerk-limited command followed, at rest at |y| = 2.2 m")
PY
  ;;
errors)
  expect_error 2 "$sim"
  expect_error 2 "$sim" bogus
  expect_error 2 "$sim" sweep --grid paper
  expect_error 2 "$sim" sweep --out "$work/e"
  expect_error 2 "$sim" sweep --grid nowhere --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --cases x.csv --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --models fsm,lqr --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --threads 0 --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --dt 0.03 --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --param-set best --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --lat-completion sometimes --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --lat-completion reevaluated --transport socketcan --bus vcan0 --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --lat-command smooth --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --lat-command jerk-limited --lat-completion reevaluated --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --lat-command step --transport socketcan --bus vcan0 --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --lat-actuation limited --transport socketcan --bus vcan0 --out "$work/e"
  expect_error 2 "$sim" sweep --grid paper --out
  expect_error 2 "$sim" case --ego 130 --cutin 50 --dist 50 --model fsm
  expect_error 2 "$sim" case --ego fast --cutin 50 --dist 50 --lat 1 --model fsm
  expect_error 2 "$sim" case --ego 130 --cutin 50 --dist -5 --lat 1 --model fsm
  expect_error 2 "$sim" case --ego 130 --cutin 50 --dist 50 --lat 1 --model fsm-x
  expect_error 1 "$sim" sweep --cases "$work/missing.csv" --out "$work/e"
  printf 'ego_kmh,cutin_kmh,long_dist\n100,50,20\n' >"$work/bad1.csv"
  expect_error 1 "$sim" sweep --cases "$work/bad1.csv" --out "$work/e"
  printf 'ego_kmh,cutin_kmh,long_dist,lat_vel\n100,50,20,abc\n' >"$work/bad2.csv"
  expect_error 1 "$sim" sweep --cases "$work/bad2.csv" --out "$work/e"
  expect_error 1 "$sim" case --ego 130 --cutin 50 --dist 50 --lat 1 --model fsm --trace /nonexistent/dir/t.csv
  # No output file may be left behind by a failed run.
  [ ! -e "$work/e/cases.csv" ] && [ ! -e "$work/e/summary.json" ] || fail "a failed run left output files"
  [ -z "$(ls -A "$work/e" 2>/dev/null)" ] || fail "a failed run left files: $(ls -A "$work/e")"
  # A run killed while cases.csv is being written (it is written as the fast path's sweep runs:
  # CasesCsvStream) leaves no file either: the file has no name until it is complete (O_TMPFILE). The
  # three models at 100 Hz on one thread, killed once rows are in the file (its descriptor's size).
  mkdir -p "$work/k"; kdir=$(cd "$work/k" && pwd -P)
  "$sim" sweep --grid paper --dt 0.01 --threads 1 --quiet --out "$work/k" >/dev/null 2>&1 &
  pid=$!
  streaming=0
  for _ in $(seq 400); do
    kill -0 "$pid" 2>/dev/null || break
    for fd in /proc/"$pid"/fd/*; do
      case "$(readlink "$fd" 2>/dev/null)" in
        "$kdir/"*)
          size=$(stat -L -c %s "$fd" 2>/dev/null || echo 0)
          [ "$size" -gt 100000 ] && streaming=1 ;;
      esac
    done
    [ "$streaming" -eq 1 ] && break
    sleep 0.05
  done
  [ "$streaming" -eq 1 ] || { kill -KILL "$pid" 2>/dev/null; fail "no rows were being written to cases.csv during the sweep"; }
  kill -KILL "$pid"; wait "$pid" 2>/dev/null
  left=$(ls -A "$work/k" 2>/dev/null)
  case "$left" in
    "") ;;
    "cases.csv.tmp.$pid")
      # The named fallback is right only where the file system has no unnamed files.
      if "$py" -c 'import os, sys; os.close(os.open(sys.argv[1], os.O_TMPFILE | os.O_WRONLY))' "$work" 2>/dev/null; then
        fail "a killed run left $left although this file system has O_TMPFILE"
      fi
      echo "note: this file system has no O_TMPFILE: the stream's named temporary file stays" ;;
    *) fail "a killed run left files: $left" ;;
  esac
  "$sim" --help | grep -q 'sweep' || fail "--help"
  "$sim" sweep --help | grep -q -- '--cases FILE' || fail "sweep --help"
  "$sim" case --help | grep -q -- '--trace FILE' || fail "case --help"
  echo "errors: every bad invocation gave one line and the right exit code"
  ;;
occupied)
  # The occupied cut-in, every 100th case of its grid (977 cases: ~31 per occupancy setting).
  "$sim" sweep --scenario cut-in-occupied --grid occupied --every 100 --out "$work/o" --threads 2 --quiet \
    >"$work/report.txt" || fail "occupied sweep failed"
  grep -q 'Crashes by occupancy of the adjacent lanes' "$work/report.txt" || fail "no occupancy table printed"
  "$py" - "$work/o" <<'PY' || exit 1
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/cases.csv")))
s = json.load(open(d + "/summary.json"))
assert s["scenario"] == "cut-in-occupied" and s["grid"] == "occupied" and s["seed"] == 157, s["grid"]
n = s["cases"]
assert n == 977, n                          # ceil(97650 / 100)
head = list(rows[0].keys())
assert head[:8] == ["model", "ego_kmh", "cutin_kmh", "long_dist", "lat_vel", "occupied_lanes", "occupant_dx",
                    "occupant_dv"], head
assert head[-2:] == ["crash_with", "case_id"], head
occ = s["occupancy"]
assert len(occ) == 31, len(occ)             # every setting of the grid is present
assert sum(o["cases"] for o in occ) == n
for m in ["fsm", "fsm-lc", "fsm-h"]:
    mr = [r for r in rows if r["model"] == m]
    assert len(mr) == n
    for r in mr:
        crash = r["crash"] == "True"
        assert (r["crash_with"] != "") == crash
        assert r["crash_with"] in ("", "cut_in", "right_lane", "left_lane"), r["crash_with"]
        if r["occupied_lanes"] == "0":
            assert r["crash_with"] in ("", "cut_in")
        if r["occupied_lanes"] == "1":
            assert r["crash_with"] != "left_lane"
        if m == "fsm":                       # FSM never leaves its lane: only the cut-in can be hit
            assert r["crash_with"] in ("", "cut_in")
    total = sum(o["crashes"][m] for o in occ)
    assert total == sum(r["crash"] == "True" for r in mr) == s["models"][m]["crashes"], m
    with_occ = sum(o["crashes_with_occupant"][m] for o in occ)
    assert with_occ == sum(r["crash_with"] in ("right_lane", "left_lane") for r in mr), m
print("occupied: %d cases, 31 settings, crash_with consistent" % n)
PY
  expect_error 2 "$sim" sweep --scenario cut-in-occupied --grid paper --out "$work/e"
  # The object list is on the wire: the codec transport runs the occupied grid (its equivalence with
  # loopback and socketcan is tests/bus's); a small sample must run and write every row.
  "$sim" sweep --scenario cut-in-occupied --grid occupied --every 5000 --transport codec --out "$work/c" --quiet \
    >/dev/null || fail "the occupied grid over the codec transport failed"
  rows=$(($(wc -l <"$work/c/cases.csv") - 1))
  [ "$rows" -eq 60 ] || fail "codec occupied sweep wrote $rows rows, expected 60 (20 cases x 3 models)"
  expect_error 2 "$sim" case --scenario cut-in-occupied --ego 100 --cutin 60 --dist 20 --lat 1 --occupied-lanes 3 \
    --occupant-dx 0 --occupant-dv 0 --model fsm-h
  expect_error 2 "$sim" case --scenario cut-in-occupied --ego 100 --cutin 60 --dist 20 --lat 1 --model fsm-h
  "$sim" case --scenario cut-in-occupied --ego 100 --cutin 60 --dist 20 --lat 1 --occupied-lanes 1 --occupant-dx 0 \
    --occupant-dv 0 --model fsm-lc --trace "$work/t.csv" >"$work/case.txt" || fail "occupied case failed"
  grep -q 'COLLISION.*with cut_in' "$work/case.txt" || fail "FSM-LC with the escape lane blocked should hit the cut-in"
  head -1 "$work/t.csv" | grep -q 'blocking_object,brake_committed,n_objects,obj1_rel_x_m' || fail "trace lacks the object columns"
  ;;
full-sweep)
  # The full 75,600-case paper sweep, all three models (label slow; seconds here).
  "$sim" sweep --grid paper --out "$work/full" --threads 2 --quiet | tee "$work/report.txt" || fail "full sweep failed"
  [ "$(($(wc -l <"$work/full/cases.csv") - 1))" -eq $((75600 * 3)) ] || fail "cases.csv row count"
  ;;
*) fail "unknown mode $mode" ;;
esac
