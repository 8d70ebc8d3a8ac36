#!/usr/bin/env bash
# Set up a fresh machine and run fsmh's main job:
#  1. the UN R157 paper sweep of FSM, FSM-LC and FSM-H (75,600 cases, seed 157), printing the crash
#     table next to the paper's and the ideal-vs-codec crash counts (out/paper/);
#  2. its report: figures and report.md (out/paper/report/);
#  3. the over-bus equivalence run: 2,044 paper-grid cases x 3 models through codec, loopback and
#     socketcan (fsmh-ecu as its own process on vcan0; User-Mode Linux when the kernel has no CAN),
#     cases.csv and 20 full traces byte-identical (out/equivalence/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc 2>/dev/null || echo 2)" --target fsmh-sim fsmh-ecu fsmh-replay
b=build/release
$b/sim_host/fsmh-sim sweep --grid paper --models fsm,fsm-lc,fsm-h --out out/paper --threads 2 --also-codec
/usr/bin/python3 $b/sim_host/fsmh-report out/paper --sim $b/sim_host/fsmh-sim
echo "report: out/paper/report/report.md"
bash tests/bus/equivalence.sh $b/sim_host/fsmh-sim $b/port/fsmh-ecu scripts/with-vcan "$PWD/out/equivalence" \
  $b/port/fsmh-replay
