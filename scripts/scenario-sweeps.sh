#!/usr/bin/env bash
# Every UN R157 scenario family of the public JRC reference, all six models, the `jrc` parameter set,
# then fsmh's occupied cut-in (FSM, FSM-LC and FSM-H, the `paper` set: the lateral models need its
# unlimited lateral actuation, README "Known limits"), and one combined report:
#   OUT/cut-in-jrc-high, OUT/cut-in-jrc-low, OUT/cut-out-jrc, OUT/car-following-jrc   (fsmh-sim sweeps)
#   OUT/cut-in-occupied-occupied                                                      (fsmh-sim sweep)
#   OUT/report/report.md   the crash table across models and scenarios, each sweep's report beside it
# usage: scripts/scenario-sweeps.sh OUT [--every K] [--build DIR] [--threads N]
#   --every K    every K-th case of each grid only (a quick look; default: the full grids)
#   --build DIR  the CMake build directory with sim_host/fsmh-sim (default build/release, built if missing)
set -euo pipefail
usage() { echo "usage: scripts/scenario-sweeps.sh OUT [--every K] [--build DIR] [--threads N]" >&2; exit 2; }
[ $# -ge 1 ] || usage
out=$1; shift
every=1; build=""; threads=2
while [ $# -gt 0 ]; do
  case "$1" in
    --every) [ $# -ge 2 ] || usage; every=$2; shift 2 ;;
    --build) [ $# -ge 2 ] || usage; build=$2; shift 2 ;;
    --threads) [ $# -ge 2 ] || usage; threads=$2; shift 2 ;;
    *) usage ;;
  esac
done
root=$(cd "$(dirname "$0")/.." && pwd)
if [ -z "$build" ]; then
  build=$root/build/release
  if [ ! -x "$build/sim_host/fsmh-sim" ]; then
    (cd "$root" && cmake --preset release >/dev/null && cmake --build --preset release -j 2 --target fsmh-sim)
  fi
fi
sim=$build/sim_host/fsmh-sim
report=$build/sim_host/fsmh-report
[ -x "$sim" ] || { echo "scenario-sweeps.sh: no $sim" >&2; exit 1; }
[ -f "$report" ] || { echo "scenario-sweeps.sh: no $report" >&2; exit 1; }
mkdir -p "$out"
dirs=()
for spec in "cut-in jrc-high" "cut-in jrc-low" "cut-out jrc" "car-following jrc"; do
  set -- $spec
  d=$out/$1-$2
  "$sim" sweep --scenario "$1" --grid "$2" --models all --param-set jrc --every "$every" --threads "$threads" \
    --out "$d" --quiet >"$d.txt"
  echo "scenario-sweeps.sh: $1 $2: $d (crash table in $d.txt)"
  dirs+=("$d")
done
d=$out/cut-in-occupied-occupied
"$sim" sweep --scenario cut-in-occupied --grid occupied --models fsm,fsm-lc,fsm-h --param-set paper --every "$every" \
  --threads "$threads" --out "$d" --quiet >"$d.txt"
echo "scenario-sweeps.sh: cut-in-occupied occupied: $d (crash tables in $d.txt)"
dirs+=("$d")
/usr/bin/python3 "$report" "${dirs[@]}" --combined "$out/report" --sim "$sim"
