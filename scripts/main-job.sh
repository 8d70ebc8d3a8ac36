#!/usr/bin/env bash
# Set up a fresh machine and run fsmh's main job: the UN R157 paper sweep of
# FSM, FSM-LC and FSM-H (75,600 cases, seed 157), printing the crash table next
# to the paper's. Outputs go to out/paper/ (cases.csv, summary.json, report.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc 2>/dev/null || echo 2)" --target fsmh-sim
./build/release/sim_host/fsmh-sim sweep --grid paper --models fsm,fsm-lc,fsm-h --out out/paper --threads 2
