#!/usr/bin/env bash
# End-to-end checks of studies (issue 11): sensitivity, the sensor, shards and merge, MPI.
# Usage: studies_test.sh MODE FSMH_SIM FSMH_SIM_MPI|-|not-built WORK_DIR
# Reduced grids (every 40th to 100th paper case) keep each mode to seconds on 2 shared cores.
set -u
mode=$1; sim=$2; mpi=$3; work=$4
py=/usr/bin/python3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
# FSMH_TEST_THIN (whole number >= 1, default 1): the debug (ASan + UBSan) test preset sets it so that the
# heaviest modes run every FSMH_TEST_THIN-th of their cases there (README.md "Tests per preset").
thin=${FSMH_TEST_THIN:-1}
[[ "$thin" =~ ^[1-9][0-9]*$ ]] || thin=1
[ "$thin" -eq 1 ] || echo "FSMH_TEST_THIN=$thin: the sensitivity study and the killed shard run every ${thin}th of their cases"

# A command must fail with the given exit code, print exactly one line on stderr starting with
# "fsmh-sim: " (and, if given, containing TEXT), and nothing on stdout.
expect_error() {
  local code=$1 text=$2; shift 2
  "$@" >"$work/out.txt" 2>"$work/err.txt"; local rc=$?
  [ "$rc" -eq "$code" ] || fail "'$*' exited $rc, expected $code: $(cat "$work/err.txt")"
  [ "$(wc -l <"$work/err.txt")" -eq 1 ] || fail "'$*' printed $(wc -l <"$work/err.txt") stderr lines: $(cat "$work/err.txt")"
  grep -q '^fsmh-sim: ' "$work/err.txt" || fail "'$*' error line lacks the prefix: $(cat "$work/err.txt")"
  [ -z "$text" ] || grep -qF -- "$text" "$work/err.txt" || fail "'$*' said '$(cat "$work/err.txt")', not '$text'"
  [ ! -s "$work/out.txt" ] || fail "'$*' printed on stdout"
}

same_files() {  # same_files DIR_A DIR_B FILE...: byte for byte
  local a=$1 b=$2; shift 2
  for f in "$@"; do cmp "$a/$f" "$b/$f" || fail "$f differs between $a and $b"; done
}

need_mpi() {
  if [ "$mpi" = "not-built" ] || [ ! -x "$mpi" ]; then
    echo "SKIP: fsmh-sim-mpi is not built: CMake found no MPI (scripts/setup.sh installs libopenmpi-dev openmpi-bin)"
    exit 77
  fi
  if ! command -v mpirun >/dev/null 2>&1; then
    echo "SKIP: no mpirun on PATH (scripts/setup.sh installs openmpi-bin)"
    exit 77
  fi
}
# One machine, more ranks than cores, as root in the containers CI uses; -q: no help banners.
# Leak detection is off in the ranks (the debug preset's ASan): Open MPI leaves its own allocations at
# MPI_Finalize, most in components it has already unloaded ("<unknown module>"), which no suppression
# can name. Every other sanitizer check stays on in the ranks, and the same code runs leak-checked in
# the single-process tests above (fsmh-sim links everything fsmh-sim-mpi does but mpi/process_mpi.cpp).
mpirun_n() {
  local n=$1; shift
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
    mpirun -q --oversubscribe --allow-run-as-root -x ASAN_OPTIONS -np "$n" "$@"
}

case "$mode" in
sensitivity)
  # Two parameters over every 50th paper case, per-setting cases on request.
  every=$((50 * thin)); n=$(((75600 + every - 1) / every))   # 1512 cases unthinned
  args=(sensitivity --vary tau=0.75,1.5 --vary tau_check_lane=0:1:0.5 --grid paper --every $every --setting-cases --quiet)
  "$sim" "${args[@]}" --out "$work/a" --threads 2 >"$work/a.txt" || fail "sensitivity failed"
  cmp "$work/a.txt" "$work/a/report.txt" || fail "stdout is not report.txt"
  [ -d "$work/a/settings/005" ] && [ ! -e "$work/a/settings/006" ] || fail "expected settings 000..005"
  ls -A "$work/a" | grep -q '^\.settings' && fail "a staging directory was left behind"
  # The setting with the parameter set's own values (tau 0.75, tau_check_lane 0.5: setting 1) is the plain sweep.
  "$sim" sweep --grid paper --every $every --out "$work/plain" --threads 2 --quiet >/dev/null 2>&1 || fail "sweep failed"
  cmp "$work/plain/cases.csv" "$work/a/settings/001/cases.csv" || fail "setting 1 (the defaults) differs from the sweep"
  # Fast path against every tick of every case, and 1 against 2 threads: the same bytes.
  "$sim" "${args[@]}" --out "$work/b" --threads 1 --exhaustive >/dev/null 2>&1 || fail "exhaustive failed"
  for k in 000 001 002 003 004 005; do
    same_files "$work/a" "$work/b" "settings/$k/cases.csv" "settings/$k/summary.json"
  done
  same_files "$work/a" "$work/b" sensitivity.csv report.txt
  # Every number of sensitivity.csv, recomputed from each setting's cases.csv by definitions written
  # out here (README "Sensitivity"), not by the code under test.
  "$py" - "$work/a" "$n" <<'PY' || exit 1
import csv, json, math, os, sys
d = sys.argv[1]
n = int(sys.argv[2])   # ceil(75600 / every)
rows = list(csv.DictReader(open(d + "/sensitivity.csv")))
s = json.load(open(d + "/summary.json"))
assert s["study"] == "sensitivity" and s["settings"] == 6 and s["cases"] == n, s
assert [a["name"] for a in s["varied"]] == ["tau_s", "tau_check_lane_s"]
assert [a["values"] for a in s["varied"]] == [[0.75, 1.5], [0, 0.5, 1]]
assert len(rows) == 6 * 3
def median(v):  # linear interpolation at q = 0.5 (numpy's default quantile)
    v = sorted(v)
    if not v: return None
    pos = 0.5 * (len(v) - 1); lo = int(math.floor(pos)); hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)
def same(text, value):  # exactly the same double (the CSV holds the shortest form that reads back to it)
    if value is None: return text == ""
    return float(text) == value
order = [(t, l) for t in (0.75, 1.5) for l in (0, 0.5, 1)]   # the first --vary slowest
for r in rows:
    k = int(r["setting"])
    assert (float(r["tau_s"]), float(r["tau_check_lane_s"])) == order[k], (k, r)
    sub = os.path.join(d, "settings", "%03d" % k)
    cases = [c for c in csv.DictReader(open(sub + "/cases.csv")) if c["model"] == r["model"]]
    ss = json.load(open(sub + "/summary.json"))
    assert ss["overrides"] == {"tau_s": order[k][0], "tau_check_lane_s": order[k][1]}, ss["overrides"]
    crashes = sum(c["crash"] == "True" for c in cases)
    assert int(r["cases"]) == len(cases) == n
    assert int(r["crashes"]) == crashes, (r, crashes)
    assert same(r["crash_rate"], crashes / len(cases)), r
    assert int(r["steered"]) == sum(c["steered"] == "True" for c in cases)
    # braking only: reacted, never steered, no crash (FSM's cases.csv leaves steered blank: never)
    braking = sum(int(c["react_step"]) >= 0 and c["crash"] == "False" and c["steered"] != "True" for c in cases)
    assert int(r["braking_only"]) == braking, (r, braking)
    impact = median([float(c["impact_speed_rel"]) for c in cases if c["crash"] == "True"])
    assert same(r["median_impact_speed_rel"], impact), (r, impact)
    ttc = median([float(c["switch_ttc"]) for c in cases if c["switch_step"] != "" and c["switch_ttc"] != ""
                  and math.isfinite(float(c["switch_ttc"]))])
    assert same(r["median_switch_ttc"], ttc), (r, ttc)
    # summary.json's results say the same
    js = s["results"][k]["models"][r["model"]]
    assert js["crashes"] == crashes and js["braking_only"] == braking and js["steered"] == int(r["steered"])
    assert s["results"][k]["path"] == "fast"
fsm = [int(r["crashes"]) for r in rows if r["model"] == "fsm"]
lane = {(float(r["tau_s"]), float(r["tau_check_lane_s"])): int(r["crashes"]) for r in rows if r["model"] == "fsm-h"}
assert len(set(fsm[:3])) == 1 and len(set(fsm[3:])) == 1, fsm   # FSM has no lane check
assert fsm[0] < fsm[3], fsm                                        # a longer tau: more FSM crashes
assert lane[(0.75, 0)] < lane[(0.75, 0.5)] < lane[(0.75, 1)], lane   # a longer lane check: more FSM-H crashes
print("sensitivity.csv recomputed from 6 settings' cases.csv: all 18 rows agree;",
      "FSM-H crashes at tau 0.75 vs tau_check_lane 0/0.5/1:", [lane[(0.75, l)] for l in (0, 0.5, 1)])
PY
  # Without --setting-cases: no settings directory; the same sensitivity.csv.
  "$sim" sensitivity --vary tau=0.75,1.5 --vary tau_check_lane=0:1:0.5 --grid paper --every $every --quiet \
    --out "$work/c" --threads 2 >/dev/null 2>&1 || fail "sensitivity (no setting cases) failed"
  [ ! -e "$work/c/settings" ] || fail "settings/ written without --setting-cases"
  cmp "$work/a/sensitivity.csv" "$work/c/sensitivity.csv" || fail "sensitivity.csv depends on --setting-cases"
  ;;
shards)
  # A sweep: one process against three shards and merge.
  "$sim" sweep --grid paper --every 40 --out "$work/one" --threads 2 --quiet >"$work/one.txt" 2>/dev/null || fail "sweep"
  for k in 1 2 3; do
    "$sim" sweep --grid paper --every 40 --out "$work/sh" --threads 1 --quiet --shard $k/3 >"$work/shard$k.txt" \
      2>"$work/shard$k.err" || fail "shard $k/3: $(cat "$work/shard$k.err")"
    [ ! -s "$work/shard$k.txt" ] || fail "a shard printed on stdout"
    [ -s "$work/sh/shard-$k-of-3.bin" ] || fail "no shard-$k-of-3.bin"
  done
  [ ! -e "$work/sh/cases.csv" ] || fail "a shard wrote cases.csv"
  cp -r "$work/sh" "$work/sh_copy"
  "$sim" merge "$work/sh" >"$work/merged.txt" 2>/dev/null || fail "merge failed"
  same_files "$work/one" "$work/sh" cases.csv summary.json report.txt
  cmp "$work/one.txt" "$work/merged.txt" || fail "merge printed another report"
  # A sensitivity study with a sensor axis and per-setting cases, its two shards in two directories.
  sargs=(sensitivity --vary latency=0,2 --vary sigma_x=0,0.3 --sensor dropout=0.02 --grid paper --every $((100 * thin))
         --setting-cases --quiet)
  "$sim" "${sargs[@]}" --out "$work/s1" --threads 2 >/dev/null 2>&1 || fail "sensitivity"
  "$sim" "${sargs[@]}" --out "$work/d1" --shard 1/2 2>/dev/null || fail "shard 1/2"
  "$sim" "${sargs[@]}" --out "$work/d2" --shard 2/2 --threads 2 2>/dev/null || fail "shard 2/2"
  "$sim" merge "$work/d1" "$work/d2" --out "$work/s2" >/dev/null 2>&1 || fail "merge of two directories failed"
  diff -r "$work/s1" "$work/s2" || fail "merged sensitivity study differs"
  # A missing shard: one line, exit 1, and nothing written.
  mkdir "$work/miss"; cp "$work/sh_copy/shard-1-of-3.bin" "$work/sh_copy/shard-3-of-3.bin" "$work/miss/"
  expect_error 1 "shard 2 of 3 is missing: no shard-2-of-3.bin" "$sim" merge "$work/miss"
  [ "$(ls "$work/miss" | wc -l)" -eq 2 ] || fail "a failed merge wrote files: $(ls "$work/miss")"
  # A damaged shard: cut short, or one byte changed.
  mkdir "$work/cut"; cp "$work/sh_copy/"*.bin "$work/cut/"
  head -c 1000 "$work/sh_copy/shard-3-of-3.bin" >"$work/cut/shard-3-of-3.bin"
  expect_error 1 "shard-3-of-3.bin is incomplete or damaged (no end marker)" "$sim" merge "$work/cut"
  mkdir "$work/flip"; cp "$work/sh_copy/"*.bin "$work/flip/"
  "$py" -c "
import sys; p = sys.argv[1]; b = bytearray(open(p, 'rb').read()); b[len(b) // 2] ^= 0x01; open(p, 'wb').write(bytes(b))
" "$work/flip/shard-2-of-3.bin"
  expect_error 1 "shard-2-of-3.bin is incomplete or damaged (checksum mismatch)" "$sim" merge "$work/flip"
  # A shard of another study (every 41st case) among them.
  "$sim" sweep --grid paper --every 41 --out "$work/other" --quiet --shard 2/3 2>/dev/null || fail "other shard"
  mkdir "$work/mixed"; cp "$work/sh_copy/shard-1-of-3.bin" "$work/sh_copy/shard-3-of-3.bin" "$work/other/shard-2-of-3.bin" "$work/mixed/"
  expect_error 1 "belongs to another study" "$sim" merge "$work/mixed"
  ls "$work/cut" "$work/flip" "$work/mixed" | grep -q -E 'cases.csv|summary.json' && fail "a failed merge left outputs"
  # A killed shard leaves no file (and no temporary one); merge names it.
  # The shard to kill must still be running when the signal comes: the whole paper grid under a
  # sensor (no fast path) is seconds of work per shard, and a kill that finds it already gone
  # fails the test instead of passing it vacuously.
  # Thinned (debug preset) it is still seconds under the sanitizers.
  kargs=(sensitivity --vary latency=0:3:1 --sensor sigma_x=0.1 --grid paper --every "$thin" --quiet --out "$work/kill")
  "$sim" "${kargs[@]}" --shard 1/20 2>/dev/null || fail "shard 1/20"
  "$sim" "${kargs[@]}" --shard 2/20 >/dev/null 2>&1 & pid=$!
  sleep 0.2; kill -9 "$pid" 2>/dev/null || fail "the shard to kill had already finished (make its work larger)"
  wait "$pid" 2>/dev/null
  [ ! -e "$work/kill/shard-2-of-20.bin" ] || fail "the killed shard left its file"
  [ -z "$(ls -A "$work/kill" | grep -v '^shard-1-of-20.bin$')" ] || fail "the killed shard left: $(ls -A "$work/kill")"
  expect_error 1 "shard 2 of 20 is missing" "$sim" merge "$work/kill"
  echo "shards: sweep 3 shards and sensitivity 2 shards merged byte-identical; missing, damaged, foreign, killed shards refused"
  ;;
sensor)
  sensor=latency=2,sigma_x=0.2,sigma_v=0.1,dropout=0.05
  "$sim" sweep --grid paper --every 100 --out "$work/s1" --sensor $sensor --threads 2 --quiet >/dev/null 2>&1 || fail "s1"
  "$sim" sweep --grid paper --every 100 --out "$work/s2" --sensor $sensor --threads 1 --quiet >/dev/null 2>&1 || fail "s2"
  same_files "$work/s1" "$work/s2" cases.csv summary.json report.txt
  grep -q '^sensor: latency 2 ticks, sigma_x 0.2 m, sigma_y 0 m, sigma_v 0.1 m/s' "$work/s1/report.txt" || fail "report lacks the sensor"
  # Every other case of the every-100th list: each case keeps its noise whatever its place in the list.
  "$sim" sweep --grid paper --every 200 --out "$work/s3" --sensor $sensor --threads 2 --quiet >/dev/null 2>&1 || fail "s3"
  # The ideal sensor is no sensor: the files are those of a plain sweep.
  "$sim" sweep --grid paper --every 100 --out "$work/ideal" --sensor sigma_x=0,latency=0 --quiet >/dev/null 2>&1 || fail "ideal"
  "$sim" sweep --grid paper --every 100 --out "$work/plain" --quiet >/dev/null 2>&1 || fail "plain"
  same_files "$work/ideal" "$work/plain" cases.csv summary.json report.txt
  "$sim" sweep --grid paper --every 100 --out "$work/seed1" --sensor $sensor,seed=1 --quiet >/dev/null 2>&1 || fail "seed1"
  cmp -s "$work/s1/cases.csv" "$work/seed1/cases.csv" && fail "another seed gave the same noise"
  "$py" - "$work" "$sim" "$sensor" <<'PY' || exit 1
import csv, json, subprocess, sys
work, sim, sensor = sys.argv[1:4]
def rows(d):
    return list(csv.DictReader(open(d + "/cases.csv")))
s1 = rows(work + "/s1"); s3 = rows(work + "/s3"); plain = rows(work + "/plain")
key = ("ego_kmh", "cutin_kmh", "long_dist", "lat_vel")
strip = lambda r: {k: v for k, v in r.items() if k != "case_id"}
by_case = {(r["model"],) + tuple(r[k] for k in key): strip(r) for r in s1}
for r in s3:
    assert by_case[(r["model"],) + tuple(r[k] for k in key)] == strip(r), r
summary = json.load(open(work + "/s1/summary.json"))
assert summary["sensor"] == {"latency_ticks": 2, "sigma_x_m": 0.2, "sigma_y_m": 0, "sigma_v_mps": 0.1,
                             "sigma_vy_mps": 0, "sigma_ego_mps": 0, "dropout_prob": 0.05, "dropout_ticks": 3,
                             "delay_ego": 1, "seed": 0}, summary["sensor"]
assert summary["path"] == "tick by tick"
changed = sum(a["crash"] != b["crash"] for a, b in zip(s1, plain))
assert changed > 0, "the sensor changed no outcome"
# Some cases alone, in a case file and through `fsmh-sim case`: the same noise, the same outcome.
picked = [r for r in s1 if r["crash"] == "True"][:3] + [r for r in s1 if r["crash"] == "False"][:2]
picked += [r for r in s1 if r["model"] == "fsm-h" and r["steered"] == "True"][:2]
with open(work + "/alone.csv", "w") as f:
    f.write(",".join(key) + "\n")
    for r in picked:
        f.write(",".join(r[k] for k in key) + "\n")
subprocess.run([sim, "sweep", "--cases", work + "/alone.csv", "--out", work + "/alone", "--sensor", sensor,
                "--quiet"], check=True, capture_output=True)
alone = rows(work + "/alone")
for r in picked:
    mine = [a for a in alone if a["model"] == r["model"] and tuple(a[k] for k in key) == tuple(r[k] for k in key)]
    assert len(mine) >= 1 and strip(mine[0]) == strip(r), (r, mine)
for r in picked:
    out = subprocess.run([sim, "case", "--ego", r["ego_kmh"], "--cutin", r["cutin_kmh"], "--dist", r["long_dist"],
                          "--lat", r["lat_vel"], "--model", r["model"], "--sensor", sensor,
                          "--trace", work + "/trace.csv"], check=True, capture_output=True, text=True).stdout
    assert "sensor: latency 2 ticks" in out, out
    if r["crash"] == "True":
        assert "outcome: COLLISION at tick %s " % r["crash_step"] in out, (r, out)
    else:
        assert "outcome: no collision" in out, (r, out)
    assert "react_step %s," % r["react_step"] in out, (r, out)
# The trace shows what the controller saw: noisy and delayed positions, and dropouts (target_present 0).
trace = list(csv.DictReader(open(work + "/trace.csv")))
called = [t for t in trace if t["called"] == "1"]
seen = [t for t in called if t["target_present"] == "1"]
missing = len(called) - len(seen)
off = [abs(float(t["rel_x_m"]) - (float(t["cut_x_m"]) - float(t["ego_x_m"]))) for t in seen]
assert missing > 0 and max(off) > 0.05, (missing, max(off))
print("sensor: thread- and position-independent noise; %d of %d outcomes changed by the sensor; %d cases re-run "
      "alone agree; trace: %d of %d calls without the target" % (changed, len(s1), len(picked), missing, len(called)))
PY
  ;;
errors)
  e="$work/e"
  expect_error 2 "sensitivity needs at least one --vary NAME=FROM:TO:STEP" "$sim" sensitivity --grid paper --out "$e"
  expect_error 2 "setting 1 (tau_s=12): tau_s = 12 is out of its range [0, 10] (fsm)" \
    "$sim" sensitivity --vary tau=1,12 --grid paper --out "$e"
  expect_error 2 "setting 0 (b_comf_mps2=7): b_comf_mps2 = 7 breaks b_comf_mps2 < b_max_mps2 (fsm)" \
    "$sim" sensitivity --vary b_comf=7 --grid paper --out "$e"
  expect_error 2 "setting 2 (latency=60): sensor latency = 60 is not a whole number in [0, 50] ticks" \
    "$sim" sensitivity --vary latency=0,1,60 --grid paper --out "$e"
  expect_error 2 "'speed' is no real-valued parameter" "$sim" sensitivity --vary speed=1 --grid paper --out "$e"
  expect_error 2 "use --dt" "$sim" sensitivity --vary dt=0.1 --grid paper --out "$e"
  expect_error 2 "is not FROM:TO:STEP" "$sim" sensitivity --vary tau=0:1 --grid paper --out "$e"
  expect_error 2 "--vary names tau_s twice" "$sim" sensitivity --vary tau=1 --vary tau_s=2 --grid paper --out "$e"
  expect_error 2 "sensitivity runs in process" "$sim" sensitivity --vary tau=1 --transport codec --grid paper --out "$e"
  expect_error 2 "sensitivity needs exactly one of --grid NAME and --cases FILE" "$sim" sensitivity --vary tau=1 --out "$e"
  expect_error 2 "unknown option '--fast-forward' for sensitivity" "$sim" sensitivity --vary tau=1 --fast-forward --grid paper --out "$e"
  expect_error 2 "sensor latency = 99" "$sim" sweep --grid paper --sensor latency=99 --out "$e"
  expect_error 2 "unknown sensor setting 'noise'" "$sim" sweep --grid paper --sensor noise=1 --out "$e"
  expect_error 2 "--shard needs K/N" "$sim" sweep --grid paper --shard 4/3 --out "$e"
  expect_error 2 "--also-codec is for a sweep in one process" "$sim" sweep --grid paper --shard 1/2 --also-codec --out "$e"
  expect_error 2 "--shard runs in process" "$sim" sweep --grid paper --shard 1/2 --transport loopback --out "$e"
  expect_error 2 "--sensor sigma_x needs a number" "$sim" case --ego 100 --cutin 60 --dist 40 --lat 1 --model fsm --sensor sigma_x=x
  expect_error 2 "merge needs the shards' directory" "$sim" merge
  expect_error 2 "merge of several directories needs --out OUT" "$sim" merge "$work" "$work"
  mkdir -p "$work/empty"
  expect_error 1 "no shard files" "$sim" merge "$work/empty"
  expect_error 1 "cannot read the directory" "$sim" merge "$work/nowhere"
  [ -z "$(ls -A "$e" 2>/dev/null)" ] || fail "a failed run left files: $(ls -A "$e")"
  [ -z "$(ls -A "$work/empty")" ] || fail "a failed merge left files"
  "$sim" sensitivity --help | grep -q -- '--vary NAME=SPEC' || fail "sensitivity --help"
  "$sim" merge --help | grep -q 'shard-K-of-N.bin' || fail "merge --help"
  "$sim" --help | grep -q 'sensitivity' || fail "--help lacks sensitivity"
  "$sim" sweep --help | grep -q -- '--sensor SPEC' || fail "sweep --help lacks --sensor"
  echo "errors: every bad invocation gave one line and the right exit code"
  ;;
report)
  # fsmh-report on sensitivity study directories: which figures each study gets, the table of report.md
  # against sensitivity.csv, and bad inputs (one line, no report left).
  report="$(dirname "$sim")/fsmh-report"
  [ -x "$report" ] || fail "no fsmh-report next to $sim"
  "$sim" sensitivity --vary tau_check_lane=0:1:0.5 --models fsm,fsm-h --grid paper --every 100 --quiet \
    --out "$work/one" >/dev/null 2>&1 || fail "sensitivity (one axis)"
  "$sim" sensitivity --vary latency=0,2 --vary sigma_x=0,0.4 --grid paper --every 200 --quiet \
    --out "$work/two" >/dev/null 2>&1 || fail "sensitivity (two axes)"
  "$report" "$work/one" --quiet || fail "fsmh-report (one axis)"
  "$report" "$work/two" --quiet || fail "fsmh-report (two axes)"
  "$py" - "$work" <<'PY' || exit 1
import csv, os, struct, sys
work = sys.argv[1]
def png_size(p):  # the IHDR chunk: width and height after the 8-byte signature and the chunk header
    b = open(p, "rb").read(24)
    assert b[:8] == b"\x89PNG\r\n\x1a\n", p
    return struct.unpack(">II", b[16:24])
want = {"one": ["sensitivity_lines.png"],
        "two": ["sensitivity_heatmap.png", "perception_latency.png", "perception_noise.png"]}
for d, figs in want.items():
    rd = os.path.join(work, d, "report")
    got = sorted(f for f in os.listdir(rd) if f.endswith(".png"))
    assert got == sorted(figs), (d, got)
    for f in figs:
        w, h = png_size(os.path.join(rd, f))
        assert w > 500 and h > 300, (f, w, h)
    md = open(os.path.join(rd, "report.md")).read()
    for f in figs:
        assert "](%s)" % f in md, (d, f)
    # The table: every setting's crashes per model as in sensitivity.csv (read here with csv, not by the report).
    rows = list(csv.DictReader(open(os.path.join(work, d, "sensitivity.csv"))))
    models = list(dict.fromkeys(r["model"] for r in rows))
    axes = [k for k in rows[0] if k not in ("setting", "model", "cases", "crashes", "crash_rate", "steered",
                                            "braking_only", "median_impact_speed_rel", "median_switch_ttc")]
    lines = [l for l in md.splitlines() if l.startswith("| ") and l[2:3].isdigit()]
    assert len(lines) == len(rows) // len(models), (d, len(lines))
    for l in lines:
        cells = [c.strip() for c in l.strip("|").split("|")]
        s = cells[0]
        mine = {r["model"]: r for r in rows if r["setting"] == s}
        assert [float(c) for c in cells[1:1 + len(axes)]] == [float(mine[models[0]][a]) for a in axes], l
        counts = cells[1 + len(axes)::2]
        assert [int(c) for c in counts] == [int(mine[m]["crashes"]) for m in models], (l, mine)
one_md = open(os.path.join(work, "one", "report", "report.md")).read()
assert "crashes against latency: the study does not vary the sensor's latency" in one_md
print("report: figures per study as expected; report.md tables agree with sensitivity.csv")
PY
  # A sensitivity.csv whose counts do not match summary.json: one line, exit 1, the old report kept.
  cp -r "$work/one" "$work/bad"
  sed -i '2s/^\([^,]*,[^,]*,[^,]*,[^,]*,\)\([0-9]*\),/\1999999,/' "$work/bad/sensitivity.csv"
  "$report" "$work/bad" >"$work/out.txt" 2>"$work/err.txt"; rc=$?
  [ "$rc" -eq 1 ] && [ "$(wc -l <"$work/err.txt")" -eq 1 ] || fail "bad csv: rc $rc: $(cat "$work/err.txt")"
  grep -q '^fsmh-report: .*sensitivity.csv line 2: crashes/cases differ from summary.json' "$work/err.txt" \
    || fail "bad csv said: $(cat "$work/err.txt")"
  [ -z "$(ls -A "$work/bad" | grep '^\.report')" ] || fail "a staging directory was left"
  "$report" "$work/one" "$work/two" --combined "$work/comb" >/dev/null 2>"$work/err.txt"; rc=$?
  [ "$rc" -eq 2 ] && grep -q 'a sensitivity study is reported alone' "$work/err.txt" || fail "--combined: $(cat "$work/err.txt")"
  [ ! -e "$work/comb" ] || fail "--combined of studies wrote $work/comb"
  echo "report: lines, heatmap, latency and noise figures; bad input refused with one line"
  ;;
slow-shards)
  # The full paper grid (75,600 cases x 3 models): one process against 3 shards and merge; and the
  # paper's tau_check_lane question over it, its default setting (0.5 s) against the plain sweep.
  "$sim" sweep --grid paper --out "$work/one" --threads 2 --quiet >"$work/one.txt" 2>/dev/null || fail "sweep"
  for k in 1 2 3; do
    "$sim" sweep --grid paper --out "$work/sh" --threads 2 --quiet --shard $k/3 2>/dev/null || fail "shard $k/3"
  done
  "$sim" merge "$work/sh" >"$work/merged.txt" 2>/dev/null || fail "merge"
  same_files "$work/one" "$work/sh" cases.csv summary.json report.txt
  cmp "$work/one.txt" "$work/merged.txt" || fail "merge printed another report"
  "$sim" sensitivity --vary tau_check_lane=0:1:0.1 --grid paper --threads 2 --setting-cases --quiet \
    --out "$work/tcl" >/dev/null 2>&1 || fail "sensitivity"
  cmp "$work/one/cases.csv" "$work/tcl/settings/005/cases.csv" || fail "tau_check_lane 0.5 differs from the sweep"
  echo "slow-shards: full paper grid, 3 shards merged byte-identical; tau_check_lane 0.5 s is the plain sweep"
  ;;
slow-mpi)
  need_mpi
  # The full paper grid on 3 ranks, and a tick-by-tick sensor sweep (every 5th case) on 2 ranks x 2 threads.
  "$sim" sweep --grid paper --out "$work/one" --threads 2 --quiet >"$work/one.txt" 2>/dev/null || fail "sweep"
  mpirun_n 3 "$mpi" sweep --grid paper --out "$work/three" --quiet >"$work/three.txt" 2>"$work/three.err" \
    || fail "mpirun -np 3: $(cat "$work/three.err")"
  same_files "$work/one" "$work/three" cases.csv summary.json report.txt
  cmp "$work/one.txt" "$work/three.txt" || fail "rank 0 printed another report"
  sensor=latency=2,sigma_x=0.2,sigma_v=0.1,dropout=0.05
  "$sim" sweep --grid paper --every 5 --sensor $sensor --out "$work/s1" --threads 2 --quiet >/dev/null 2>&1 || fail "s1"
  mpirun_n 2 "$mpi" sweep --grid paper --every 5 --sensor $sensor --out "$work/s2" --threads 2 --quiet >/dev/null \
    2>&1 || fail "mpirun -np 2 sensor sweep"
  same_files "$work/s1" "$work/s2" cases.csv summary.json report.txt
  echo "slow-mpi: full paper grid on 3 ranks and a sensor sweep on 2 ranks x 2 threads byte-identical to one process"
  ;;
mpi-sweep)
  need_mpi
  "$sim" sweep --grid paper --every 40 --out "$work/one" --threads 2 --quiet >"$work/one.txt" 2>/dev/null || fail "sweep"
  mpirun_n 3 "$mpi" sweep --grid paper --every 40 --out "$work/three" --threads 1 --quiet >"$work/three.txt" \
    2>"$work/three.err" || fail "mpirun -np 3 failed: $(cat "$work/three.err")"
  same_files "$work/one" "$work/three" cases.csv summary.json report.txt
  cmp "$work/one.txt" "$work/three.txt" || fail "rank 0 printed another report"
  [ "$(grep -c 'fsmh-sim: ' "$work/three.err")" -eq 2 ] || fail "ranks other than 0 printed: $(cat "$work/three.err")"
  # With a sensor (tick by tick), two ranks of two threads.
  sensor=latency=1,sigma_x=0.2,sigma_vy=0.05,dropout=0.03
  "$sim" sweep --grid paper --every 100 --sensor $sensor --out "$work/s1" --quiet >/dev/null 2>&1 || fail "sensor sweep"
  mpirun_n 2 "$mpi" sweep --grid paper --every 100 --sensor $sensor --out "$work/s2" --threads 2 --quiet >/dev/null \
    2>&1 || fail "mpirun -np 2 sensor sweep failed"
  same_files "$work/s1" "$work/s2" cases.csv summary.json report.txt
  echo "mpi: sweeps on 3 ranks and on 2 ranks x 2 threads byte-identical to one process"
  ;;
mpi-sensitivity)
  need_mpi
  args=(sensitivity --vary tau_check_lane=0:1:0.5 --vary b_comf=3,4 --grid paper --every 60 --setting-cases --quiet)
  "$sim" "${args[@]}" --out "$work/one" --threads 2 >"$work/one.txt" 2>/dev/null || fail "sensitivity"
  mpirun_n 3 "$mpi" "${args[@]}" --out "$work/three" >"$work/three.txt" 2>"$work/three.err" \
    || fail "mpirun -np 3 failed: $(cat "$work/three.err")"
  diff -r "$work/one" "$work/three" || fail "the MPI sensitivity study differs"
  cmp "$work/one.txt" "$work/three.txt" || fail "rank 0 printed another table"
  echo "mpi: a 6-setting sensitivity study on 3 ranks is byte-identical to one process ($(ls "$work/three/settings" | wc -l) settings)"
  ;;
mpi-errors)
  need_mpi
  # Every rank finds the same bad setting before anything runs; rank 0 alone says so, in one line.
  mpirun_n 3 "$mpi" sensitivity --vary tau=1,12 --grid paper --out "$work/e" >"$work/out.txt" 2>"$work/err.txt"
  rc=$?
  [ "$rc" -eq 2 ] || fail "mpirun exited $rc, expected 2"
  [ "$(grep -c '^fsmh-sim: ' "$work/err.txt")" -eq 1 ] || fail "expected one line: $(cat "$work/err.txt")"
  grep -qF "setting 1 (tau_s=12): tau_s = 12 is out of its range [0, 10] (fsm)" "$work/err.txt" || fail "$(cat "$work/err.txt")"
  [ ! -e "$work/e" ] || fail "a failed MPI run created its output directory"
  mpirun_n 2 "$mpi" sweep --grid paper --shard 1/2 --out "$work/e" >/dev/null 2>"$work/err.txt"
  grep -q -- '--shard is for runs without MPI' "$work/err.txt" || fail "--shard under MPI: $(cat "$work/err.txt")"
  mpirun_n 2 "$mpi" case --ego 100 --cutin 60 --dist 40 --lat 1 --model fsm >/dev/null 2>"$work/err.txt"
  grep -q 'case runs in one process' "$work/err.txt" || fail "case under MPI: $(cat "$work/err.txt")"
  [ ! -e "$work/e" ] || fail "a failed MPI run left files"
  echo "mpi: a bad setting, --shard and case under MPI each gave one line from rank 0 and no files"
  ;;
*) fail "unknown mode $mode" ;;
esac
