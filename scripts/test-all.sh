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
  echo "=== preset $preset: ctest"
  if ! ctest --preset "$preset" -j "$jobs"; then
    status=1
  fi
done
exit $status
