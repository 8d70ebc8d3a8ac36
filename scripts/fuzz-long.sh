#!/usr/bin/env bash
# fsmh — a long libFuzzer campaign: every fuzz target of tests/fuzz for EXECS
# executions each (libFuzzer -runs=EXECS), ASan + UBSan, clang 14, built exactly
# as the ctest fuzz tests build them (tests/fuzz/build_fuzz.py).
#
# usage: scripts/fuzz-long.sh [EXECS]        (default 10000000 = 10^7 per target)
#   Run it niced on a shared machine:  nice -n 19 scripts/fuzz-long.sh
# Environment:
#   FSMH_FUZZ_PRESET  CMake preset whose build the targets are made from (default release;
#                     float32 fuzzes the float scalar)
#   FSMH_FUZZ_JOBS    targets fuzzed at a time (default 1)
#   FSMH_FUZZ_MERGE   1 (default): merge new coverage into the committed corpus; 0: do not
#
# Each target starts from the committed corpus (tests/fuzz/corpus/<kind>) and
# its working corpus build/<preset>/fuzz-long/results/<target>/corpus, which is
# kept between runs (a second run resumes with what the first found). After
# the runs, each working corpus without a finding is minimised into the
# committed corpus with libFuzzer's -merge=1: only entries that add coverage
# are copied, nothing committed is removed. The fuzz_planted self-test target
# (it crashes on purpose) is not part of the campaign.
#
# Prints per target: executions, time, coverage (edges) and features, the
# corpus libFuzzer ends with (seeds and new entries, as it counts them), the
# working corpus's files, the committed corpus's files before -> after the
# merge, and the findings (crash-/leak-/timeout-/oom- files, left in the
# target's results folder). Exit status: 0 no finding, 1 a finding, 2 usage.
set -euo pipefail

cd "$(dirname "$0")/.."
execs=${1:-10000000}
if ! [[ "$execs" =~ ^[1-9][0-9]*$ ]]; then
    echo "fuzz-long.sh: EXECS must be a positive integer, not '$execs'" >&2
    exit 2
fi
preset=${FSMH_FUZZ_PRESET:-release}
jobs=${FSMH_FUZZ_JOBS:-1}
build_dir=build/$preset
out=$build_dir/fuzz-long
corpus=tests/fuzz/corpus

clangxx=$(command -v clang++-14 || command -v clang++ || true)
if [[ -z "$clangxx" ]]; then
    echo "fuzz-long.sh: no clang++-14 (install clang-14 libclang-rt-14-dev: scripts/setup.sh)" >&2
    exit 2
fi

# The targets are compiled from the build's compile_commands.json and the
# codec the build generates, so the preset is configured and built first.
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j2 >/dev/null
python3 tests/fuzz/build_fuzz.py --build "$build_dir" --src . --out "$out/bin" --cxx "$clangxx" --jobs 2

du_before=$(du -sk "$corpus" | cut -f1)
merge=()
if [[ "${FSMH_FUZZ_MERGE:-1}" == 1 ]]; then merge=(--merge); fi
status=0
python3 tests/fuzz/run_fuzz.py --bin "$out/bin" --corpus "$corpus" --out "$out/results" \
    --targets '(?!fuzz_planted$).*' --runs "$execs" --parallel "$jobs" --keep-corpus "${merge[@]}" || status=$?
du_after=$(du -sk "$corpus" | cut -f1)

python3 - "$out/bin/targets.txt" "$out/results" <<'EOF'
import json, os, sys
listing, results = sys.argv[1], sys.argv[2]
rows = []
for line in open(listing, encoding="utf-8"):
    name = line.split()[0]
    path = os.path.join(results, name + ".json")
    if name != "fuzz_planted" and os.path.isfile(path):
        rows.append(json.load(open(path, encoding="utf-8")))
fmt = "%-26s %12s %8s %6s %8s %7s %8s %15s  %s"
print()
print(fmt % ("target", "executions", "seconds", "edges", "features", "corpus", "working", "committed", "findings"))
for r in rows:
    committed = ("%d -> %d" % (r["seeds_before"], r["seeds_after"])) if "seeds_after" in r else "not merged"
    print(fmt % (r["target"], "{:,}".format(r["executions"] or 0), "%.0f" % r["seconds"], r["coverage"],
                 r["features"], r["corpus"], r["working_corpus"], committed, ", ".join(r["findings"]) or "none"))
print(fmt % ("all %d" % len(rows), "{:,}".format(sum(r["executions"] or 0 for r in rows)),
             "%.0f" % sum(r["seconds"] for r in rows), "", "", "", "", "", "%d" % sum(len(r["findings"]) for r in rows)))
EOF
echo "fuzz-long.sh: committed corpus $corpus: ${du_before} KiB -> ${du_after} KiB on disk ($(find "$corpus" -type f | wc -l) files)"
exit $status
