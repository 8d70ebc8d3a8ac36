#!/usr/bin/env bash
# Install the Debian packages that fsmh's build, tests and main job need.
# Safe to run twice: it installs only what is missing.
set -euo pipefail

packages=(
  g++ make cmake ninja-build binutils   # build (the presets use Ninja; nm and readelf from binutils are used by tests)
  catch2                    # unit tests (Catch2 v2.13)
  python3                   # CSV/JSON checks in the end-to-end tests (/usr/bin/python3)
  python3-canmatrix         # independent DBC decoding in tests/can (Debian canmatrix 0.9.5)
  python3-can               # the bench-client test over SocketCAN (tests/bench, python-can 4.1)
  clang-tidy-14 cppcheck    # the static-analysis gate (tests/gate, misra_notes/)
  clang-14 libclang-rt-14-dev  # libFuzzer + ASan/UBSan fuzz targets (tests/fuzz); clang++-14 for the clang preset (tests/sim compiler identity)
  valgrind                  # callgrind instruction budgets, valgrind/callgrind.h (tests/budget)
  python3-matplotlib python3-numpy python3-scipy   # fsmh-report: figures and report.md of a sweep
  pybind11-dev python3-pybind11 python3-dev python3-pytest   # the Python module fsmh (python/, ctest -L python)
  python3-pandas            # optional for the module (DataFrame in and out); installed so CI tests that path
  user-mode-linux kmod iproute2 can-utils   # a real vcan0 without kernel CAN (scripts/with-vcan, docs/vcan.md)
  libopenmpi-dev openmpi-bin   # fsmh-sim-mpi: sweeps and sensitivity studies across ranks (tests/studies, label mpi)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} Debian packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
