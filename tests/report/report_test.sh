#!/usr/bin/env bash
# End-to-end checks of fsmh-report.
# Usage: report_test.sh MODE FSMH_SIM REPORT_SCRIPT INSTALLED_REPORT WORK_DIR
#   figures   a small paper sweep: every figure is a valid PNG of plausible size, report.md embeds each;
#             a second run (the build-tree copy, finding fsmh-sim beside itself) replaces the report
#   errors    each missing or malformed input: exit != 0, one stderr line, no DIR/report, no temp dir
#   no-crash  a sweep in which no model crashes still gives every figure, with a note
set -u
mode=$1; sim=$2; script=$3; installed=$4; work=$5
py=/usr/bin/python3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

figures=(fig1_illustrative_timeseries.png fig1b_illustrative_trajectories.png fig2_collision_density.png
         fig3_impact_speed.png fig4_switch_ttc.png fig5_preventability_map.png fig6_crash_table.png)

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
*) fail "unknown mode $mode" ;;
esac
