#!/usr/bin/env bash
# Set up a fresh machine and run every test: the release, float32 and debug
# (ASan + UBSan) presets, each built from scratch and tested with ctest.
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
  echo "=== preset $preset: ctest"
  if ! ctest --preset "$preset" -j "$jobs"; then
    status=1
  fi
done
exit $status
