#!/usr/bin/env bash
# Set up a fresh machine and run every test: the release, float32 and debug
# (ASan + UBSan) presets, each built from scratch and tested with ctest; before
# the release ctest, the clang preset builds fsmh-sim with clang++ 14 for the
# g++/clang++ byte-identity test.
# This is the README's test command; .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
status=0
for preset in release float32 debug; do
  echo "=== preset $preset: configure and build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  if [ "$preset" = release ]; then
    # fsmh-sim built by clang++ for the release ctest's compiler identity test (label compiler).
    echo "=== preset clang: configure and build fsmh-sim"
    cmake --preset clang >/dev/null
    cmake --build --preset clang -j "$jobs"
  fi
  # ctest slots: one more than the cores in release and float32, where tests that mostly wait (the vcan
  # tests in release: UML round trips and timeouts; the timing smoke's real-time runs and the MPI and
  # other process-spawning script tests in both) would otherwise hold a core's slot (measured: release
  # 350 -> 304 s, float32 111 -> 97 s; `vcan: equivalence` still runs alone, RUN_SERIAL). The debug
  # preset keeps its cores' count: under ASan its tests are nearly all CPU-bound, and one slot more
  # measured slower there (120 s, 130 s).
  slots=$jobs
  if [ "$preset" != debug ]; then
    slots=$((jobs + 1))
  fi
  echo "=== preset $preset: ctest -j $slots"
  if ! ctest --preset "$preset" -j "$slots"; then
    status=1
  fi
done
exit $status
