#!/usr/bin/env bash
# fsmh — build the release preset's bench_step and run it: time per step() of
# each controller (fsm, fsm_lc, fsm_h, and the AnyState dispatcher) in a
# nominal, a perceiving/braking and an evasive situation, and of cc_driver,
# rss and reg157 (typed and through AnyState) in the nominal and the
# perceiving/braking one. Reported, never asserted (docs/design.md
# "Determinism and timing").
#
# Then the sweep table (issue 15): `fsmh-sim sweep --grid paper --models M`
# for fsm, fsm-lc and fsm-h on one and on two threads, and the three models
# together, each run FSMH_BENCH_REPEAT times on each (one and two threads in
# turns, so that both medians come from the same minutes); per model the median wall time
# of the whole command (start-up, sweep, writing cases.csv and summary.json)
# divided by the paper grid's cases as summary.json counts them, on one thread
# also the median CPU time (user + system, every thread of the command: the
# one-thread sweep formats cases.csv on its own thread beside the sweep's) per
# case, the ns per
# step from bench_step's medians for that controller, and the ratio of the
# public reference's ~1.2 ms per case to the one-thread figure; then the peak
# RSS of the three-model sweep on two threads (getrusage of the child).
#
# With FSMH_BENCH_BASELINE=PATH (an fsmh-sim built from another commit), a last table times that
# program and this build alternately, FSMH_BENCH_REPEAT runs each, on the same sweeps (each model on
# one thread, the three together on one and on two threads; which of the two runs first alternates),
# and prints both medians and their ratio: on a machine whose speed drifts from minute to minute (a
# shared VM), the ratio to a fixed old build is the figure that carries over to another machine, e.g.
# to a figure measured there with that old build (README "Results: the paper sweep").
#
# usage: scripts/bench.sh [Catch2 options for bench_step...]
#   e.g. scripts/bench.sh --benchmark-samples 200
# Environment: FSMH_BENCH_PRESET (default: release) selects the CMake preset;
# FSMH_BENCH_REPEAT (default: 3) the runs per sweep row (the median is kept);
# FSMH_BENCH_BASELINE (default: none) the old fsmh-sim to compare with.
#
# The full Catch2 output goes to <build dir>/bench_step.log; the table printed
# after it holds the median over the samples of ns per step. The sweeps write
# into a temporary directory, removed at the end.
set -euo pipefail

# The baseline's path is taken from the caller's directory (resolved before the cd below).
baseline=${FSMH_BENCH_BASELINE:-}
if [[ -n "$baseline" ]]; then
    if [[ ! -f "$baseline" || ! -x "$baseline" ]]; then
        echo "bench.sh: FSMH_BENCH_BASELINE '$baseline' is not an executable fsmh-sim" >&2
        exit 2
    fi
    baseline=$(realpath -e -- "$baseline")
fi
cd "$(dirname "$0")/.."
preset=${FSMH_BENCH_PRESET:-release}
repeat=${FSMH_BENCH_REPEAT:-3}
build_dir=build/$preset
py=/usr/bin/python3
if ! [[ "$repeat" =~ ^[1-9][0-9]*$ ]]; then
    echo "bench.sh: FSMH_BENCH_REPEAT must be a whole number >= 1, not '$repeat'" >&2
    exit 2
fi

cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" --target bench_step fsmh-sim -- -j"$(nproc 2>/dev/null || echo 2)" >/dev/null

bin=$build_dir/tests/bench/bench_step
sim=$build_dir/sim_host/fsmh-sim
log=$build_dir/bench_step.log
for b in "$bin" "$sim"; do
    if [[ ! -x "$b" ]]; then
        echo "bench.sh: $b was not built" >&2
        exit 1
    fi
done

echo "bench.sh: running $bin (log: $log)"
if ! "$bin" "$@" >"$log" 2>&1; then
    cat "$log" >&2
    echo "bench.sh: bench_step failed" >&2
    exit 1
fi

sed -n '/^bench_step: windows/,/^~~~/p' "$log" | sed '$d'
echo
printf '%-20s %-20s %14s\n' "controller" "situation" "median ns/step"
printf '%-20s %-20s %14s\n' "--------------------" "--------------------" "--------------"
grep -o '^median: .*' "$log" | sed -E 's/^median: (.*) \/ (.*): ([0-9.]+) ns\/step.*$/\1|\2|\3/' |
    while IFS='|' read -r controller situation median; do
        printf '%-20s %-20s %14s\n' "$controller" "$situation" "$median"
    done
count=$(grep -c '^median: ' "$log" || true)
if [[ "$count" -eq 0 ]]; then
    echo "bench.sh: no benchmark results in $log" >&2
    exit 1
fi

# ---- the sweep table ------------------------------------------------------
# median: the median of the numbers on stdin, one per line (the mean of the middle two for an even count).
median() {
    sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}
work=$(mktemp -d "${TMPDIR:-/tmp}/fsmh-bench.XXXXXX")
trap 'rm -rf "$work"' EXIT

# run_sweep OUT THREADS MODELS [SIM]: one sweep of the paper grid by SIM (default: this build's);
# prints "wall_s max_rss_kib cases cpu_s". Wall time, peak RSS and CPU time (user + system, every thread
# of the command) of the child come from Python's clock and getrusage (no extra package).
run_sweep() {
    local out=$1 threads=$2 models=$3 program=${4:-$sim}
    rm -rf "$out"
    "$py" - "$out" "$program" sweep --grid paper --models "$models" --threads "$threads" --quiet --out "$out" <<'PY'
import json, resource, subprocess, sys, time
out, cmd = sys.argv[1], sys.argv[2:]
t0 = time.perf_counter()
done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
wall = time.perf_counter() - t0
if done.returncode != 0:
    sys.exit("bench.sh: %s failed (%d): %s" % (" ".join(cmd), done.returncode, done.stderr.strip()))
cases = json.load(open(out + "/summary.json"))["cases"]
use = resource.getrusage(resource.RUSAGE_CHILDREN)
print("%.6f %d %d %.6f" % (wall, use.ru_maxrss, cases, use.ru_utime + use.ru_stime))
PY
}

# paired_sweeps MODELS: FSMH_BENCH_REPEAT rounds of one run on 1 thread then one on 2 threads, so that
# both medians (and their ratio) come from the same minutes of a machine whose speed drifts; prints
# "median_wall_1T_s median_wall_2T_s max_rss_2T_kib cases median_cpu_1T_s".
paired_sweeps() {
    local models=$1 k t rounds=$work/rounds
    : >"$rounds"
    for ((k = 0; k < repeat; ++k)); do
        for t in 1 2; do
            printf '%s ' "$t" >>"$rounds"
            run_sweep "$work/s" "$t" "$models" >>"$rounds" || return 1
        done
    done
    local median='{w[NR] = $2; if ($3 > rss) rss = $3; c = $4}
        END {m = (NR % 2) ? w[(NR + 1) / 2] : (w[NR / 2] + w[NR / 2 + 1]) / 2; printf "%.6f %d %d\n", m, rss, c}'
    read -r wall1 _ cases < <(grep '^1 ' "$rounds" | sort -n -k2 | awk "$median")
    read -r wall2 rss2 _ < <(grep '^2 ' "$rounds" | sort -n -k2 | awk "$median")
    # The median CPU time of the one-thread runs (its own sort: field 5).
    read -r cpu1 < <(grep '^1 ' "$rounds" | awk '{print $5}' | median)
    echo "$wall1 $wall2 $rss2 $cases $cpu1"
}

# ns per step of one controller from bench_step's medians, "nominal/braking/evasive".
step_ns() {
    local controller=$1
    grep -o "^median: $controller / [^:]*: [0-9.]*" "$log" | sed -E 's/^.*: ([0-9.]+)$/\1/' | paste -sd/ -
}

echo
echo "Sweeps: $sim sweep --grid paper --models M --threads T --quiet --out TMP"
echo "  median of $repeat runs, 1 and 2 threads in turns; wall time of the whole command; $(nproc 2>/dev/null || echo '?') CPUs," \
     "$(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //'), load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-7s %6s %12s %12s %12s %8s %22s %12s\n' "model" "cases" "us/case 1T" "cpu us 1T" "us/case 2T" "2T/1T" \
    "ns/step (nom/brk/eva)" "1.2 ms / 1T"
printf '%-7s %6s %12s %12s %12s %8s %22s %12s\n' "-------" "------" "------------" "------------" "------------" \
    "--------" "----------------------" "------------"
# The three fuzzy models together (fsmh-sim's own `--models all` would add the three rule models).
for model in fsm fsm-lc fsm-h fsm,fsm-lc,fsm-h; do
    read -r wall1 wall2 rss2 cases cpu1 < <(paired_sweeps "$model")
    case $model in
        *,*) runs=$((cases * 3)); label="all 3"; ns="-" ;;
        *) runs=$cases; label=$model; ns=$(step_ns "${model//-/_}") ;;
    esac
    awk -v l="$label" -v c="$runs" -v w1="$wall1" -v w2="$wall2" -v p1="$cpu1" -v ns="${ns:--}" 'BEGIN {
        u1 = 1e6 * w1 / c; u2 = 1e6 * w2 / c
        printf "%-7s %6d %12.2f %12.2f %12.2f %7.2fx %22s %11.0fx\n", l, c, u1, 1e6 * p1 / c, u2, w1 / w2, ns, 1200 / u1 }'
    if [[ $model == *,* ]]; then
        all_wall1=$wall1 all_wall2=$wall2 all_rss=$rss2
    fi
done
printf 'all 3: the %d case-runs (cases x 3 models) in %.2f s wall on 1 thread, %.2f s on 2 threads; peak RSS on 2 threads %d MiB (getrusage ru_maxrss, the largest of the %d runs)\n' \
    "$runs" "$all_wall1" "$all_wall2" "$((all_rss / 1024))" "$repeat"
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg) (the machine is shared: figures under load are upper bounds)"

# ---- against a baseline build (FSMH_BENCH_BASELINE) -------------------------
if [[ -n "$baseline" ]]; then
    echo
    echo "Against $baseline: the same sweeps, the baseline and this build in turns, median of $repeat runs each"
    printf '%-7s %3s %14s %14s %8s\n' "model" "T" "baseline ms" "this ms" "ratio"
    printf '%-7s %3s %14s %14s %8s\n' "-------" "---" "--------------" "--------------" "--------"
    for row in "fsm 1" "fsm-lc 1" "fsm-h 1" "fsm,fsm-lc,fsm-h 1" "fsm,fsm-lc,fsm-h 2"; do
        read -r models threads <<<"$row"
        pairs=$work/pairs
        : >"$pairs"
        for ((k = 0; k < repeat; ++k)); do
            # Which runs first alternates from round to round (no fixed order within a round).
            if ((k % 2 == 0)); then
                old_run=$(run_sweep "$work/b" "$threads" "$models" "$baseline")
                new_run=$(run_sweep "$work/s" "$threads" "$models")
            else
                new_run=$(run_sweep "$work/s" "$threads" "$models")
                old_run=$(run_sweep "$work/b" "$threads" "$models" "$baseline")
            fi
            echo "${old_run%% *} ${new_run%% *}" >>"$pairs"
        done
        label=$models
        [[ $models == *,* ]] && label="all 3"
        # Medians of each column (the runs of one round are neighbours in time, the medians taken apart).
        old_med=$(cut -d' ' -f1 "$pairs" | median)
        new_med=$(cut -d' ' -f2 "$pairs" | median)
        awk -v l="$label" -v t="$threads" -v a="$old_med" -v b="$new_med" \
            'BEGIN {printf "%-7s %3d %14.0f %14.0f %7.2fx\n", l, t, 1000 * a, 1000 * b, a / b}'
    done
    echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
fi
