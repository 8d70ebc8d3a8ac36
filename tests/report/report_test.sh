#!/usr/bin/env bash
# End-to-end checks of fsmh-report.
# Usage: report_test.sh MODE FSMH_SIM REPORT_SCRIPT INSTALLED_REPORT WORK_DIR
#   figures   a small paper sweep: every figure is a valid PNG of plausible size, report.md embeds each;
#             a second run (the build-tree copy, finding fsmh-sim beside itself) replaces the report
#   errors    each missing or malformed input: exit != 0, one stderr line, no DIR/report, no temp dir
#   no-crash  a sweep in which no model crashes still gives every figure, with a note
#   scenarios small cut-out and car-following sweeps of all six models: each scenario's figures (valid PNG,
#             embedded), the figures it has no data for absent and named in report.md, the crash tables equal
#             to cases.csv's counts, every caption naming scenario, grid, parameter set, dt and case count
#   combined  scripts/scenario-sweeps.sh --every 40 (every scenario, all six models, and the occupied cut-in with
#             FSM, FSM-LC and FSM-H): the combined table equals
#             every cases.csv's counts, every sweep's report and figures present (the low-speed cut-in's without
#             Table II), OUT replaced on a second run, the inputs untouched
#   occupied  the occupied cut-in: a hand-written sweep (fixtures/occupied) whose occupancy tables must hold the rows
#             counted by hand (fixtures/occupied/expected_rows.md), its bad variants refused; then a real reduced
#             sweep (--every 50: the 31 settings, one cut-in per speed pair each) whose tables equal cases.csv's
#             counts, with the occupancy figure and the cut-in figures that apply, the others named as left out
#   scenario-errors  a wrong scenario key, a scenario's missing columns, mixed scenarios in one directory,
#             bad --combined uses: exit != 0, one stderr line, no report
set -u
mode=$1; sim=$2; script=$3; installed=$4; work=$5
py=/usr/bin/python3
here=$(cd "$(dirname "$0")" && pwd)
check="$py $here/check_report.py"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

figures=(fig1_illustrative_timeseries.png fig1b_illustrative_trajectories.png fig2_collision_density.png
         fig3_impact_speed.png fig4_switch_ttc.png fig5_preventability_map.png fig6_crash_table.png
         fig7_crashes_by_speed.png fig8_min_ttc.png)
# The figures of each scenario with all six models (README "Report"), and those it has no data for.
cut_out_figs=(fig3_impact_speed.png fig4_switch_ttc.png fig5_preventability_map.png fig7_crashes_by_speed.png
              fig9_cut_out_vehicles.png)
cut_out_absent=(fig1_illustrative_timeseries.png fig1b_illustrative_trajectories.png fig2_collision_density.png
                fig6_crash_table.png fig8_min_ttc.png)
car_following_figs=(fig3_impact_speed.png fig4_switch_ttc.png fig5_preventability_map.png fig7_crashes_by_speed.png)
car_following_absent=("${cut_out_absent[@]}" fig9_cut_out_vehicles.png)
low_cut_in_figs=(fig1_illustrative_timeseries.png fig1b_illustrative_trajectories.png fig2_collision_density.png
                 fig3_impact_speed.png fig4_switch_ttc.png fig5_preventability_map.png fig7_crashes_by_speed.png
                 fig8_min_ttc.png)
low_cut_in_absent=(fig6_crash_table.png fig9_cut_out_vehicles.png)
occupied_figs=(fig2_collision_density.png fig3_impact_speed.png fig4_switch_ttc.png fig5_preventability_map.png
               fig7_crashes_by_speed.png fig8_min_ttc.png fig10_occupancy.png)
occupied_absent=(fig1_illustrative_timeseries.png fig1b_illustrative_trajectories.png fig6_crash_table.png
                 fig9_cut_out_vehicles.png)

# No staging or old-report directory may be left in a sweep directory.
no_leftovers() {
  local d=$1
  local left
  left=$(find "$d" -maxdepth 1 -name '.report.*' 2>/dev/null)
  [ -z "$left" ] || fail "left behind in $d: $left"
}

# DIR/report holds report.md and every figure, each a PNG (signature) of 10 kB .. 5 MB, each embedded.
check_report() {
  local r=$1/report
  [ -f "$r/report.md" ] || fail "no $r/report.md"
  for f in "${figures[@]}"; do
    [ -f "$r/$f" ] || fail "no $r/$f"
    "$py" - "$r/$f" <<'PY' || fail "$r/$f is not a plausible PNG"
import sys
p = sys.argv[1]
data = open(p, "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "PNG signature"
assert data[12:16] == b"IHDR", "IHDR chunk"
assert 10_000 < len(data) < 5_000_000, "size %d" % len(data)
assert data[-8:-4] == b"IEND", "IEND chunk"
PY
    grep -qF "]($f)" "$r/report.md" || fail "report.md does not embed $f"
  done
  [ ! -e "$r/.traces" ] || fail "temporary traces left in the report"
  no_leftovers "$1"
}

# Expect a failure: exit != 0, exactly one stderr line "fsmh-report: ...", and no report or temp dir.
expect_error() {
  local dir=$1; shift
  "$@" >"$work/out.txt" 2>"$work/err.txt"; local rc=$?
  [ "$rc" -ne 0 ] || fail "'$*' succeeded"
  [ "$(wc -l <"$work/err.txt")" -eq 1 ] || fail "'$*' printed $(wc -l <"$work/err.txt") stderr lines: $(cat "$work/err.txt")"
  grep -q '^fsmh-report: ' "$work/err.txt" || fail "'$*' error line lacks the prefix: $(cat "$work/err.txt")"
  if [ -n "$dir" ]; then
    [ ! -e "$dir/report" ] || fail "'$*' left $dir/report"
    no_leftovers "$dir"
  fi
  echo "ok (exit $rc): $(cat "$work/err.txt")"
}

# Like expect_error, and the message must contain a phrase (the error names what is wrong).
expect_error_saying() {
  local phrase=$1; shift
  expect_error "$@"
  grep -qF -- "$phrase" "$work/err.txt" || fail "the error does not say '$phrase': $(cat "$work/err.txt")"
}

# A small sweep of all six models with the jrc parameter set: sweep_all SCENARIO GRID EVERY DIR
sweep_all() {
  "$sim" sweep --scenario "$1" --grid "$2" --every "$3" --models all --param-set jrc --threads 2 --out "$4" \
    --quiet >/dev/null 2>"$work/sweep_err.txt" || fail "sweep $1 $2 failed: $(cat "$work/sweep_err.txt")"
}

# Captions name scenario, grid, parameter set, dt and case count: check_captions REPORT_MD "SCENARIO_WORDS" GRID CASES
check_captions() {
  local md=$1 scen=$2 grid=$3 cases=$4
  local n
  n=$(grep -c '^\*Figure ' "$md")
  [ "$n" -ge 1 ] || fail "$md has no figure captions"
  [ "$(grep '^\*Figure ' "$md" | grep -F -- "$scen" | grep -F -- "grid $grid" | grep -F -- "$cases cases" |
       grep -F -- "param set jrc" | grep -cF -- "dt 0.1 s")" -eq "$n" ] ||
    fail "$md: not every caption names $scen, grid $grid, $cases cases, param set jrc and dt 0.1 s"
}

case "$mode" in
figures)
  "$sim" sweep --grid paper --every 40 --out "$work/s" --threads 2 --quiet >/dev/null || fail "sweep failed"
  "$py" "$script" "$work/s" --sim "$sim" >"$work/out.txt" 2>"$work/err.txt" || fail "report failed: $(cat "$work/err.txt")"
  [ ! -s "$work/err.txt" ] || fail "report printed on stderr: $(cat "$work/err.txt")"
  check_report "$work/s"
  for h in "## What was run" "## Crashes by ego speed" "## Outcomes: braking only, steering" "## Impact speed" \
           "## TTC at FSM-H's brake-to-steer switch" "## The illustrative hard cut-in" "grid paper, seed 157"; do
    grep -qF "$h" "$work/s/report/report.md" || fail "report.md lacks '$h'"
  done
  echo "first report: $(ls "$work/s/report" | tr '\n' ' ')"
  # Again through the build-tree copy, which finds fsmh-sim beside itself: the old report is replaced.
  [ -f "$installed" ] || fail "no $installed (sim_host/CMakeLists.txt copies the script there)"
  cmp -s "$installed" "$script" || fail "$installed differs from $script"
  diff -rq "$(dirname "$script")/fsmh_report" "$(dirname "$installed")/fsmh_report" >/dev/null ||
    fail "the build tree's fsmh_report package differs from sim_host/report/fsmh_report"
  echo stale >"$work/s/report/stale.txt"
  "$py" "$installed" "$work/s" --quiet >"$work/out.txt" 2>"$work/err.txt" || fail "second report failed: $(cat "$work/err.txt")"
  [ ! -s "$work/err.txt" ] && [ ! -s "$work/out.txt" ] || fail "--quiet run printed something"
  [ ! -e "$work/s/report/stale.txt" ] || fail "the old report was not replaced"
  check_report "$work/s"
  echo "figures: every PNG valid and embedded, report replaced on the second run"
  ;;
errors)
  "$sim" sweep --grid paper --every 200 --out "$work/good" --threads 2 --quiet >/dev/null || fail "sweep failed"
  mk() { rm -rf "$work/$1"; mkdir -p "$work/$1"; cp "$work/good/cases.csv" "$work/good/summary.json" "$work/$1/"; }
  expect_error "" "$py" "$script"
  expect_error "" "$py" "$script" "$work/good" --bogus
  expect_error "" "$py" "$script" "$work/nowhere" --sim "$sim"
  : >"$work/afile"
  expect_error "" "$py" "$script" "$work/afile" --sim "$sim"
  mk no_cases; rm "$work/no_cases/cases.csv"
  expect_error "$work/no_cases" "$py" "$script" "$work/no_cases" --sim "$sim"
  mk no_summary; rm "$work/no_summary/summary.json"
  expect_error "$work/no_summary" "$py" "$script" "$work/no_summary" --sim "$sim"
  mk bad_json; head -c 200 "$work/good/summary.json" >"$work/bad_json/summary.json"
  expect_error "$work/bad_json" "$py" "$script" "$work/bad_json" --sim "$sim"
  mk json_array; echo '[1, 2, 3]' >"$work/json_array/summary.json"
  expect_error "$work/json_array" "$py" "$script" "$work/json_array" --sim "$sim"
  mk json_no_models
  "$py" -c 'import json,sys; s=json.load(open(sys.argv[1])); del s["models"]; json.dump(s, open(sys.argv[1], "w"))' \
    "$work/json_no_models/summary.json"
  expect_error "$work/json_no_models" "$py" "$script" "$work/json_no_models" --sim "$sim"
  mk missing_col; cut -d, -f1-17,19- "$work/good/cases.csv" >"$work/missing_col/cases.csv"   # drops switch_ttc
  expect_error "$work/missing_col" "$py" "$script" "$work/missing_col" --sim "$sim"
  mk header_only; head -n 1 "$work/good/cases.csv" >"$work/header_only/cases.csv"
  expect_error "$work/header_only" "$py" "$script" "$work/header_only" --sim "$sim"
  mk empty_csv; : >"$work/empty_csv/cases.csv"
  expect_error "$work/empty_csv" "$py" "$script" "$work/empty_csv" --sim "$sim"
  mk not_number; sed '5s/^\([^,]*\),\([^,]*\),/\1,fast,/' "$work/good/cases.csv" >"$work/not_number/cases.csv"
  expect_error "$work/not_number" "$py" "$script" "$work/not_number" --sim "$sim"
  mk short_row; sed '7s/,[^,]*$//' "$work/good/cases.csv" >"$work/short_row/cases.csv"
  expect_error "$work/short_row" "$py" "$script" "$work/short_row" --sim "$sim"
  mk bad_bool; sed '9s/,True,\|,False,/,maybe,/' "$work/good/cases.csv" >"$work/bad_bool/cases.csv"
  expect_error "$work/bad_bool" "$py" "$script" "$work/bad_bool" --sim "$sim"
  mk stale_mix; sed '3d' "$work/good/cases.csv" >"$work/stale_mix/cases.csv"            # one row fewer than summary says
  expect_error "$work/stale_mix" "$py" "$script" "$work/stale_mix" --sim "$sim"
  mk bad_sim
  expect_error "$work/bad_sim" "$py" "$script" "$work/bad_sim" --sim /bin/false           # fails after staging began
  expect_error "$work/bad_sim" "$py" "$script" "$work/bad_sim" --sim "$work/nowhere/fsmh-sim"
  mk bad_trace; printf 'time_s,phase\n0,nominal\n' >"$work/bad_trace/t.csv"
  expect_error "$work/bad_trace" "$py" "$script" "$work/bad_trace" --trace "fsm=$work/bad_trace/t.csv"
  expect_error "$work/bad_trace" "$py" "$script" "$work/bad_trace" --trace "lqr=$work/bad_trace/t.csv"
  # A failed run leaves an existing report as it was.
  mk keep
  "$py" "$script" "$work/keep" --sim "$sim" --quiet 2>"$work/err.txt" || fail "report failed: $(cat "$work/err.txt")"
  cp "$work/keep/report/report.md" "$work/keep_report.md"
  "$py" "$script" "$work/keep" --sim /bin/false >/dev/null 2>"$work/err.txt" && fail "--sim /bin/false succeeded"
  [ "$(wc -l <"$work/err.txt")" -eq 1 ] || fail "failed run printed $(wc -l <"$work/err.txt") stderr lines"
  cmp -s "$work/keep/report/report.md" "$work/keep_report.md" || fail "a failed run changed the existing report"
  no_leftovers "$work/keep"
  echo "errors: every bad input gave one line, a non-zero exit and no report"
  ;;
no-crash)
  # Easy cases only (low relative speed, long gaps): no model crashes.
  printf 'ego_kmh,cutin_kmh,long_dist,lat_vel\n70,60,100,0.5\n80,70,110,0.3\n90,80,120,0.5\n100,90,115,1.0\n130,120,90,0.8\n' \
    >"$work/easy.csv"
  "$sim" sweep --cases "$work/easy.csv" --out "$work/s" --quiet >/dev/null || fail "sweep failed"
  "$py" -c 'import json,sys; s=json.load(open(sys.argv[1])); assert all(m["crashes"] == 0 for m in s["models"].values()), s' \
    "$work/s/summary.json" || fail "the easy sweep crashed"
  "$py" "$script" "$work/s" --sim "$sim" >"$work/out.txt" 2>"$work/err.txt" || fail "report failed: $(cat "$work/err.txt")"
  [ ! -s "$work/err.txt" ] || fail "report printed on stderr: $(cat "$work/err.txt")"
  check_report "$work/s"
  for m in FSM FSM-LC FSM-H; do
    grep -qF -- "- $m has no crashes in this sweep" "$work/s/report/report.md" || fail "no no-crash note for $m"
  done
  echo "no-crash: every figure written, with the notes"
  ;;
scenarios)
  sweep_all cut-out jrc 10 "$work/co"
  sweep_all car-following jrc 3 "$work/cf"
  # The cut-out and the car-following need no fsmh-sim (no illustrative case): none is given here.
  for d in co cf; do
    "$py" "$script" "$work/$d" >"$work/out.txt" 2>"$work/err.txt" || fail "report $d failed: $(cat "$work/err.txt")"
    [ ! -s "$work/err.txt" ] || fail "report $d printed on stderr: $(cat "$work/err.txt")"
    no_leftovers "$work/$d"
  done
  $check figures "$work/co/report" "${cut_out_figs[@]}" || exit 1
  $check absent "$work/co/report" "${cut_out_absent[@]}" || exit 1
  $check figures "$work/cf/report" "${car_following_figs[@]}" || exit 1
  $check absent "$work/cf/report" "${car_following_absent[@]}" || exit 1
  for d in co cf; do
    $check speed-table "$work/$d/report/report.md" "$work/$d" || exit 1
  done
  $check cut-out-table "$work/co/report/report.md" "$work/co" || exit 1
  co_cases=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["cases"])' "$work/co/summary.json")
  cf_cases=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["cases"])' "$work/cf/summary.json")
  check_captions "$work/co/report/report.md" "scenario cut-out" jrc "$co_cases"
  check_captions "$work/cf/report/report.md" "scenario car-following" jrc "$cf_cases"
  for h in "# fsmh sweep report: FSM, FSM-LC, FSM-H, CC driver, RSS and Reg157 in the UN R157 cut-out" \
           "## Which vehicle the ego hit" "- The minimum TTC: the reference computes no TTC in the cut-out" \
           "- The illustrative case" "never steer"; do
    grep -qF -- "$h" "$work/co/report/report.md" || fail "cut-out report.md lacks '$h'"
  done
  for h in "in the UN R157 car-following" "## Crashes over the lead's deceleration and velocity" \
           "- The minimum TTC: the reference computes no TTC in the car-following"; do
    grep -qF -- "$h" "$work/cf/report/report.md" || fail "car-following report.md lacks '$h'"
  done
  echo "scenarios: each scenario's figures written and embedded, the others named as left out, tables = cases.csv"
  ;;
combined)
  root=$(cd "$here/../.." && pwd)
  bdir=$(cd "$(dirname "$sim")/.." && pwd)
  bash "$root/scripts/scenario-sweeps.sh" "$work/out" --every 40 --build "$bdir" >"$work/out.txt" \
    2>"$work/err.txt" || fail "scenario-sweeps.sh failed: $(tail -n 3 "$work/err.txt")"
  sweeps=("$work/out/cut-in-jrc-high" "$work/out/cut-in-jrc-low" "$work/out/cut-out-jrc" "$work/out/car-following-jrc"
          "$work/out/cut-in-occupied-occupied")
  $check combined "$work/out/report" "${sweeps[@]}" || exit 1
  $check figures "$work/out/report" fig_combined_crash_rates.png cut-in-jrc-high/fig7_crashes_by_speed.png \
    cut-in-jrc-high/fig5_preventability_map.png cut-in-jrc-low/fig7_crashes_by_speed.png \
    cut-out-jrc/fig7_crashes_by_speed.png cut-out-jrc/fig9_cut_out_vehicles.png \
    car-following-jrc/fig7_crashes_by_speed.png car-following-jrc/fig5_preventability_map.png \
    cut-in-occupied-occupied/fig7_crashes_by_speed.png cut-in-occupied-occupied/fig10_occupancy.png || exit 1
  $check figures "$work/out/report/cut-in-jrc-high" "${figures[@]}" || exit 1
  $check figures "$work/out/report/cut-in-occupied-occupied" "${occupied_figs[@]}" || exit 1
  $check occupancy-table "$work/out/report/cut-in-occupied-occupied/report.md" "$work/out/cut-in-occupied-occupied" ||
    exit 1
  $check figures "$work/out/report/cut-in-jrc-low" "${low_cut_in_figs[@]}" || exit 1
  $check absent "$work/out/report/cut-in-jrc-low" "${low_cut_in_absent[@]}" || exit 1
  for h in "- The crash table next to the paper's Table II: the paper's Table II has ego speeds 70–130 km/h" \
           "## Crashes by ego speed" "## Minimum TTC"; do
    grep -qF -- "$h" "$work/out/report/cut-in-jrc-low/report.md" || fail "low cut-in report.md lacks '$h'"
  done
  for d in "${sweeps[@]}"; do
    $check speed-table "$work/out/report/$(basename "$d")/report.md" "$d" || exit 1
  done
  $check cut-out-table "$work/out/report/cut-out-jrc/report.md" "$work/out/cut-out-jrc" || exit 1
  $check figures "$work/out/report/cut-out-jrc" "${cut_out_figs[@]}" || exit 1
  $check figures "$work/out/report/car-following-jrc" "${car_following_figs[@]}" || exit 1
  for d in "${sweeps[@]}"; do
    [ ! -e "$d/report" ] || fail "the combined report wrote into the sweep directory $d"
  done
  no_leftovers "$work/out"
  # A second run replaces the combined report: over two of the sweeps (the five took 19 s of drawing
  # above; replacing is the same whatever the sweeps), so the other three sweeps' folders must be gone.
  echo stale >"$work/out/report/stale.txt"
  again=("$work/out/cut-in-jrc-low" "$work/out/car-following-jrc")
  "$py" "$installed" "${again[@]}" --combined "$work/out/report" --quiet >"$work/out.txt" 2>"$work/err.txt" ||
    fail "second combined report failed: $(cat "$work/err.txt")"
  [ ! -s "$work/err.txt" ] && [ ! -s "$work/out.txt" ] || fail "--quiet run printed something"
  [ ! -e "$work/out/report/stale.txt" ] || fail "the old combined report was not replaced"
  for gone in cut-in-jrc-high cut-out-jrc cut-in-occupied-occupied; do
    [ ! -e "$work/out/report/$gone" ] || fail "the replaced combined report still holds $gone"
  done
  $check combined "$work/out/report" "${again[@]}" || exit 1
  no_leftovers "$work/out"
  echo "combined: the table equals every cases.csv, every figure present, the report replaced on the second run"
  ;;
occupied)
  # 1. The hand-written sweep: no fsmh-sim needed (no illustrative case).
  fx=$here/fixtures/occupied
  mk() { rm -rf "$work/$1"; mkdir -p "$work/$1"; cp "$fx/cases.csv" "$fx/summary.json" "$work/$1/"; }
  mk hand
  "$py" "$script" "$work/hand" >"$work/out.txt" 2>"$work/err.txt" || fail "report of the fixture failed: $(cat "$work/err.txt")"
  [ ! -s "$work/err.txt" ] || fail "report printed on stderr: $(cat "$work/err.txt")"
  no_leftovers "$work/hand"
  md=$work/hand/report/report.md
  n=0
  while IFS= read -r line; do
    grep -qxF -- "$line" "$md" || fail "report.md of the fixture lacks the hand-counted line: $line"
    n=$((n + 1))
  done <"$fx/expected_rows.md"
  [ "$n" -ge 30 ] || fail "only $n expected lines read from $fx/expected_rows.md"
  echo "ok: the fixture's report.md has all $n hand-counted lines"
  $check occupancy-table "$md" "$work/hand" || exit 1
  $check speed-table "$md" "$work/hand" || exit 1
  $check figures "$work/hand/report" "${occupied_figs[@]}" || exit 1
  $check absent "$work/hand/report" "${occupied_absent[@]}" || exit 1
  for h in "# fsmh sweep report: FSM, FSM-LC and FSM-H in the UN R157 cut-in with the escape lane occupied" \
           "## Crashes by occupancy of the escape lane" "- The illustrative case" "- A comparison with the paper"; do
    grep -qF -- "$h" "$md" || fail "the fixture's report.md lacks '$h'"
  done
  # Bad variants of the fixture: each refused with one line naming the problem, no report.
  edit_json() {  # edit_json DIR PYTHON_STATEMENT_ON_s
    "$py" -c 'import json,sys; s=json.load(open(sys.argv[1])); exec(sys.argv[2]); json.dump(s, open(sys.argv[1], "w"))' \
      "$work/$1/summary.json" "$2"
  }
  mk no_occupancy; edit_json no_occupancy 'del s["occupancy"]'
  expect_error_saying "lacks 'occupancy'" "$work/no_occupancy" "$py" "$script" "$work/no_occupancy"
  mk occupancy_count; edit_json occupancy_count 's["occupancy"][3]["crashes"]["fsm-h"] = 1'
  expect_error_saying "disagree for fsm-h at occupancy (2, 0.0, 0.0)" "$work/occupancy_count" "$py" "$script" \
    "$work/occupancy_count"
  mk occupant_count; edit_json occupant_count 's["occupancy"][1]["crashes_with_occupant"]["fsm-lc"] = 0'
  expect_error_saying "disagree for fsm-lc at occupancy (1, -20.0, 10.0)" "$work/occupant_count" "$py" "$script" \
    "$work/occupant_count"
  mk setting_missing; edit_json setting_missing 'del s["occupancy"][2]'
  expect_error_saying "which summary.json's 'occupancy' lacks" "$work/setting_missing" "$py" "$script" \
    "$work/setting_missing"
  mk bad_vehicle; sed -i '0,/,right_lane,/s//,lorry,/' "$work/bad_vehicle/cases.csv"
  expect_error_saying "a crash with crash_with 'lorry'" "$work/bad_vehicle" "$py" "$script" "$work/bad_vehicle"
  mk three_lanes; sed -i '2s/^fsm,70,40,20,1,0,/fsm,70,40,20,1,3,/' "$work/three_lanes/cases.csv"
  expect_error_saying "occupied_lanes 3" "$work/three_lanes" "$py" "$script" "$work/three_lanes"
  mk cut_in_cases
  "$py" -c 'import csv,sys; r=list(csv.reader(open(sys.argv[1]))); drop=[r[0].index(c) for c in ("occupied_lanes","occupant_dx","occupant_dv","crash_with")]; csv.writer(open(sys.argv[1], "w", newline=""), lineterminator="\n").writerows([[v for i, v in enumerate(x) if i not in drop] for x in r])' \
    "$work/cut_in_cases/cases.csv"
  expect_error_saying "holds a cut-in sweep" "$work/cut_in_cases" "$py" "$script" "$work/cut_in_cases"
  mk as_cut_in; edit_json as_cut_in 's["scenario"] = "cut-in"'
  expect_error_saying "holds a cut-in-occupied sweep" "$work/as_cut_in" "$py" "$script" "$work/as_cut_in" --sim "$sim"
  # 2. A real reduced sweep: every 50th case is one cut-in per speed pair in each of the 31 settings.
  "$sim" sweep --scenario cut-in-occupied --grid occupied --every 50 --models fsm,fsm-lc,fsm-h --threads 2 \
    --out "$work/s" --quiet >/dev/null 2>"$work/sweep_err.txt" || fail "occupied sweep failed: $(cat "$work/sweep_err.txt")"
  "$py" "$script" "$work/s" --sim "$sim" >"$work/out.txt" 2>"$work/err.txt" || fail "report failed: $(cat "$work/err.txt")"
  [ ! -s "$work/err.txt" ] || fail "report printed on stderr: $(cat "$work/err.txt")"
  no_leftovers "$work/s"
  $check figures "$work/s/report" "${occupied_figs[@]}" || exit 1
  $check absent "$work/s/report" "${occupied_absent[@]}" || exit 1
  $check occupancy-table "$work/s/report/report.md" "$work/s" || exit 1
  $check speed-table "$work/s/report/report.md" "$work/s" || exit 1
  ncap=$(grep -c '^\*Figure ' "$work/s/report/report.md")
  [ "$ncap" -eq "${#occupied_figs[@]}" ] || fail "$ncap captions for ${#occupied_figs[@]} figures"
  [ "$(grep '^\*Figure ' "$work/s/report/report.md" | grep -F 'scenario cut-in-occupied' | grep -F 'grid occupied' |
       grep -cF '1953 cases')" -eq "$ncap" ] || fail "not every caption names scenario cut-in-occupied, grid occupied, 1953 cases"
  echo "occupied: the hand-counted tables, the bad inputs refused, the reduced sweep's tables = cases.csv"
  ;;
scenario-errors)
  sweep_all cut-out jrc 40 "$work/co"
  sweep_all car-following jrc 15 "$work/cf"
  sweep_all cut-in jrc-low 300 "$work/ci"
  mk() { rm -rf "$work/$1"; mkdir -p "$work/$1"; cp "$work/$2/cases.csv" "$work/$2/summary.json" "$work/$1/"; }
  setkey() {  # setkey DIR KEY JSON_VALUE: rewrite one top-level key of summary.json
    "$py" -c 'import json,sys; s=json.load(open(sys.argv[1])); s[sys.argv[2]]=json.loads(sys.argv[3]); json.dump(s, open(sys.argv[1], "w"))' \
      "$work/$1/summary.json" "$2" "$3"
  }
  dropcol() {  # dropcol DIR COLUMN: remove one column of cases.csv
    "$py" -c 'import csv,sys; r=list(csv.reader(open(sys.argv[1]))); i=r[0].index(sys.argv[2]); csv.writer(open(sys.argv[1], "w", newline=""), lineterminator="\n").writerows([x[:i]+x[i+1:] for x in r])' \
      "$work/$1/cases.csv" "$2"
  }
  mk wrong_key co; setkey wrong_key scenario '"cut-sideways"'
  expect_error_saying "unknown scenario 'cut-sideways'" "$work/wrong_key" "$py" "$script" "$work/wrong_key"
  mk key_type co; setkey key_type scenario '3'
  expect_error_saying "'scenario' has the wrong type" "$work/key_type" "$py" "$script" "$work/key_type"
  mk co_as_cut_in co; setkey co_as_cut_in scenario '"cut-in"'
  expect_error_saying "has 'by_velocity_kmh'" "$work/co_as_cut_in" "$py" "$script" "$work/co_as_cut_in" --sim "$sim"
  mk ci_summary_co_cases ci; cp "$work/co/cases.csv" "$work/ci_summary_co_cases/"
  expect_error_saying "holds a cut-out sweep" "$work/ci_summary_co_cases" "$py" "$script" "$work/ci_summary_co_cases" \
    --sim "$sim"
  mk cf_summary_co_cases cf; cp "$work/co/cases.csv" "$work/cf_summary_co_cases/"
  expect_error_saying "not the same sweep" "$work/cf_summary_co_cases" "$py" "$script" "$work/cf_summary_co_cases"
  mk no_crash_front co; dropcol no_crash_front crash_front
  expect_error_saying "lacks column crash_front" "$work/no_crash_front" "$py" "$script" "$work/no_crash_front"
  mk no_decel cf; dropcol no_decel max_deceleration
  expect_error_saying "lacks column max_deceleration" "$work/no_decel" "$py" "$script" "$work/no_decel"
  mk no_speed_difference cf; dropcol no_speed_difference speed_difference
  expect_error_saying "lacks column speed_difference" "$work/no_speed_difference" "$py" "$script" \
    "$work/no_speed_difference"
  mk joined co; cat "$work/cf/cases.csv" >>"$work/joined/cases.csv"          # two scenarios in one cases.csv
  expect_error_saying "second header" "$work/joined" "$py" "$script" "$work/joined"
  mk both_grids co; sed -i '1s/^model,/model,ego_kmh,cutin_kmh,long_dist,lat_vel,/; 2,$s/^\([^,]*\),/\1,70,10,5,1,/' \
    "$work/both_grids/cases.csv"
  expect_error_saying "one directory, one scenario" "$work/both_grids" "$py" "$script" "$work/both_grids"
  mk by_ego co; sed -i 's/"by_velocity_kmh"/"by_ego_kmh"/' "$work/by_ego/summary.json"
  expect_error_saying "has 'by_ego_kmh'" "$work/by_ego" "$py" "$script" "$work/by_ego"
  mk no_by co
  "$py" -c 'import json,sys; s=json.load(open(sys.argv[1])); del s["models"]["rss"]["by_velocity_kmh"]; json.dump(s, open(sys.argv[1], "w"))' \
    "$work/no_by/summary.json"
  expect_error_saying "lacks models.rss.'by_velocity_kmh'" "$work/no_by" "$py" "$script" "$work/no_by"
  mk crash_without_vehicle co
  "$py" -c 'import csv,sys; r=list(csv.reader(open(sys.argv[1]))); h=r[0]; c=h.index("crash_with"); i=next(k for k,x in enumerate(r) if k and x[h.index("crash")]=="True"); r[i][c]=""; csv.writer(open(sys.argv[1], "w", newline=""), lineterminator="\n").writerows(r)' \
    "$work/crash_without_vehicle/cases.csv"
  expect_error_saying "a crash with crash_with ''" "$work/crash_without_vehicle" "$py" "$script" "$work/crash_without_vehicle"
  expect_error_saying "--trace gives the cut-in's illustrative case" "$work/co" "$py" "$script" "$work/co" \
    --trace "fsm=$work/co/cases.csv"
  # --combined: its own usage errors, an OUT it must not replace, and one bad input among good ones.
  expect_error_saying "need --combined OUT" "" "$py" "$script" "$work/co" "$work/cf"
  expect_error_saying "given twice" "" "$py" "$script" "$work/co" "$work/co" --combined "$work/c1"
  expect_error_saying "--trace is for one cut-in DIR" "" "$py" "$script" "$work/co" --combined "$work/c1" \
    --trace "fsm=$work/x.csv"
  mkdir -p "$work/not_a_report"; echo keep >"$work/not_a_report/notes.txt"
  expect_error_saying "is not an earlier combined report" "" "$py" "$script" "$work/co" "$work/cf" \
    --combined "$work/not_a_report"
  [ -f "$work/not_a_report/notes.txt" ] || fail "--combined replaced an unrelated directory"
  expect_error_saying "would replace the sweep directory" "" "$py" "$script" "$work/co" "$work/cf" --combined "$work"
  expect_error_saying "would replace the sweep directory" "" "$py" "$script" "$work/co" "$work/cf" --combined "$work/co"
  expect_error_saying "lacks column crash_front" "" "$py" "$script" "$work/co" "$work/no_crash_front" "$work/cf" \
    --combined "$work/c2"
  [ ! -e "$work/c1" ] && [ ! -e "$work/c2" ] || fail "a failed --combined run left its OUT"
  left=$(find "$work" -maxdepth 1 -name '.c[12].*')
  [ -z "$left" ] || fail "a failed --combined run left $left"
  echo "scenario-errors: every bad input gave one line, a non-zero exit and no report"
  ;;
*) fail "unknown mode $mode" ;;
esac
