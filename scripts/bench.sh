#!/usr/bin/env bash
# fsmh — build the release preset's bench_step and run it: time per step() of
# each controller (fsm, fsm_lc, fsm_h, and the AnyState dispatcher) in a
# nominal, a perceiving/braking and an evasive situation, and of cc_driver,
# rss and reg157 (typed and through AnyState) in the nominal and the
# perceiving/braking one. Reported, never asserted (docs/design.md
# "Determinism and timing").
#
# usage: scripts/bench.sh [Catch2 options for bench_step...]
#   e.g. scripts/bench.sh --benchmark-samples 200
# Environment: FSMH_BENCH_PRESET (default: release) selects the CMake preset.
#
# The full Catch2 output goes to <build dir>/bench_step.log; the table printed
# at the end holds the median over the samples of ns per step.
set -euo pipefail

cd "$(dirname "$0")/.."
preset=${FSMH_BENCH_PRESET:-release}
build_dir=build/$preset

cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" --target bench_step -- -j"$(nproc 2>/dev/null || echo 2)" >/dev/null

bin=$build_dir/tests/bench/bench_step
log=$build_dir/bench_step.log
if [[ ! -x "$bin" ]]; then
    echo "bench.sh: $bin was not built" >&2
    exit 1
fi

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
