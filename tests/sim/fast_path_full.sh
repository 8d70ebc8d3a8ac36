#!/usr/bin/env bash
# fsmh — the fast sweep path against --exhaustive on the full paper and jrc-high grids, both
# parameter sets, both lateral actuations, dt 0.1 s: cases.csv, summary.json and report.txt byte
# for byte (issue 15; the reduced form runs in every preset: tests/sim/test_fast_path.cpp).
# usage: fast_path_full.sh FSMH_SIM WORKDIR
set -euo pipefail
sim=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
status=0
for grid in paper jrc-high; do
  for set in paper jrc; do
    for act in unlimited limited; do
      tag="$grid-$set-$act"
      args=(sweep --grid "$grid" --param-set "$set" --lat-actuation "$act" --threads 2 --quiet)
      "$sim" "${args[@]}" --out "$work/$tag-fast" >/dev/null
      "$sim" "${args[@]}" --exhaustive --out "$work/$tag-exh" >/dev/null
      line="$tag:"
      for f in cases.csv summary.json report.txt; do
        if cmp -s "$work/$tag-fast/$f" "$work/$tag-exh/$f"; then
          line="$line $f identical"
        else
          line="$line $f DIFFERS"
          status=1
        fi
      done
      echo "$line"
      rm -rf "$work/$tag-fast" "$work/$tag-exh"
    done
  done
done
exit $status
