#!/usr/bin/env bash
# fsmh — the g++ and the clang++ release builds of fsmh-sim write the same bytes (issue 15): at dt 0.1 s
# a reduced paper grid (every 7th case: 10,800) and the full jrc-high grid (14,040), at dt 0.01 s both
# thinned ten times further; all three models, both parameter sets, both lateral actuations; plus the
# reduced paper grid through --exhaustive (the tick-by-tick reference path). cases.csv, summary.json and the printed report (report.txt) are compared
# with cmp; none of them holds a time, a version or a compiler name, so nothing is masked.
#
# usage: compiler_identity.sh GCC_FSMH_SIM CLANG_FSMH_SIM WORKDIR
# The clang build comes from the `clang` preset (cmake --preset clang && cmake --build --preset clang);
# without it the test exits 77 (ctest: skipped). scripts/test-all.sh builds it before the release ctest.
set -euo pipefail
gcc_sim=$1
clang_sim=$2
work=$3

if [[ ! -x "$clang_sim" ]]; then
  echo "compiler identity: no clang++ build of fsmh-sim at $clang_sim (cmake --preset clang && cmake --build --preset clang): skipped"
  exit 77
fi
# The comparison means something only if the two binaries come from the two compilers: read the
# compilers' own marks in the ELF .comment section (GCC writes "GCC: (Debian ...) 12.x", clang
# "Debian clang version 14.x"; a clang-built binary also carries the GCC mark of the C runtime's
# objects, so the g++ binary must not carry a clang mark).
comment() { readelf -p .comment "$1" 2>/dev/null || true; }
if ! comment "$clang_sim" | grep -q 'clang version'; then
  echo "compiler identity: $clang_sim was not built by clang (no 'clang version' in its .comment section)"
  exit 1
fi
if ! comment "$gcc_sim" | grep -q 'GCC: ' || comment "$gcc_sim" | grep -q 'clang version'; then
  echo "compiler identity: $gcc_sim was not built by g++ (.comment: $(comment "$gcc_sim" | tr -s ' \n' ' '))"
  exit 1
fi

rm -rf "$work"
mkdir -p "$work"
status=0
runs=0
# One comparison: the same fsmh-sim arguments to both builds, then cmp of every output file.
compare() {
  local tag=$1
  shift
  local args=(sweep "$@" --threads 2 --quiet)
  "$gcc_sim" "${args[@]}" --out "$work/$tag-gcc" >"$work/$tag-gcc.report.txt"
  "$clang_sim" "${args[@]}" --out "$work/$tag-clang" >"$work/$tag-clang.report.txt"
  mv "$work/$tag-gcc.report.txt" "$work/$tag-gcc/report.txt"
  mv "$work/$tag-clang.report.txt" "$work/$tag-clang/report.txt"
  local line="$tag ($(($(wc -l <"$work/$tag-gcc/cases.csv") - 1)) rows):"
  local f
  for f in cases.csv summary.json report.txt; do
    if [[ ! -s "$work/$tag-gcc/$f" ]]; then
      line="$line $f EMPTY"
      status=1
    elif cmp -s "$work/$tag-gcc/$f" "$work/$tag-clang/$f"; then
      line="$line $f identical"
    else
      line="$line $f DIFFERS ($(cmp "$work/$tag-gcc/$f" "$work/$tag-clang/$f" 2>&1 | head -1))"
      status=1
    fi
  done
  echo "$line"
  runs=$((runs + 1))
  if [[ $status -eq 0 ]]; then
    rm -rf "$work/$tag-gcc" "$work/$tag-clang"
  fi
}

# At 100 Hz a case runs ten times the ticks (and the fast path skips less): those grids are thinned
# ten times further to keep the test well under a minute (paper every 70th: 1,080 cases, jrc-high
# every 10th: 1,404).
for dt in 0.1 0.01; do
  if [[ $dt == 0.1 ]]; then paper_every=7 high_every=1; else paper_every=70 high_every=10; fi
  for set in paper jrc; do
    for act in unlimited limited; do
      common=(--param-set "$set" --lat-actuation "$act" --dt "$dt")
      compare "paper-every$paper_every-$set-$act-dt$dt" --grid paper --every "$paper_every" "${common[@]}"
      compare "jrc-high-every$high_every-$set-$act-dt$dt" --grid jrc-high --every "$high_every" "${common[@]}"
    done
  done
done
compare "paper-every7-paper-unlimited-dt0.1-exhaustive" --grid paper --every 7 --exhaustive

if [[ $status -eq 0 ]]; then
  echo "compiler identity: g++ and clang++ builds byte-identical in all $runs comparisons"
else
  echo "compiler identity: the builds differ (outputs kept in $work)"
fi
exit $status
