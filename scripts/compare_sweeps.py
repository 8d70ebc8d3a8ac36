#!/usr/bin/env python3
"""fsmh — what the float32 scalar changes: compare two `fsmh-sim sweep` outputs case by case.

usage: compare_sweeps.py DOUBLE_DIR FLOAT_DIR [--markdown]

Both folders hold cases.csv and summary.json of the same grid (e.g.
`fsmh-sim sweep --grid paper --out DIR --threads 2` from a release and a
float32 build). Prints, per model: crash totals in both and their difference,
the cases whose outcome (crash or not, crash type, first reaction tick,
steering, switch tick) differs, and the largest differences of the continuous
results (impact speeds, max PFS/CFS, min TTC, switch TTC).
"""
import csv
import json
import os
import sys


def load(d):
    rows = {}
    with open(os.path.join(d, "cases.csv"), encoding="utf-8") as f:
        for r in csv.DictReader(f):
            rows[(r["model"], r["case_id"])] = r
    summary = json.load(open(os.path.join(d, "summary.json"), encoding="utf-8"))
    return rows, summary


def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 2:
        print(__doc__)
        return 2
    md = "--markdown" in sys.argv
    a_rows, a_sum = load(args[0])
    b_rows, b_sum = load(args[1])
    models = list(a_sum["models"].keys())
    discrete = ["crash", "crash_type", "crash_step", "react_step", "steered", "pfs_only", "switch_step",
                "cfs_lc_steered"]
    cont = ["impact_speed_rel", "impact_speed_ego", "max_pfs", "max_cfs", "min_ttc", "switch_ttc"]
    lines = []
    if md:
        lines.append("| model | crashes double | crashes float32 | difference | cases with a different outcome "
                     "| first reaction tick differs | max abs difference: impact speed (m/s), max PFS, max CFS, "
                     "min TTC (s) |")
        lines.append("|---|---|---|---|---|---|---|")
    for m in models:
        ca, cb = a_sum["models"][m]["crashes"], b_sum["models"][m]["crashes"]
        keys = [k for k in a_rows if k[0] == m]
        diff_outcome = 0
        diff_react = 0
        maxd = {c: 0.0 for c in cont}
        missing = 0
        for k in keys:
            ra, rb = a_rows[k], b_rows.get(k)
            if rb is None:
                missing += 1
                continue
            if any(ra[c] != rb[c] for c in discrete if c != "react_step"):
                diff_outcome += 1
            if ra["react_step"] != rb["react_step"]:
                diff_react += 1
            for c in cont:
                x, y = num(ra.get(c)), num(rb.get(c))
                if x is not None and y is not None:
                    maxd[c] = max(maxd[c], abs(x - y))
        by_a = {e["ego_kmh"]: e["crashes"] for e in a_sum["models"][m]["by_ego_kmh"]}
        by_b = {e["ego_kmh"]: e["crashes"] for e in b_sum["models"][m]["by_ego_kmh"]}
        per_speed = ", ".join("%d km/h %+d" % (s, by_b[s] - by_a[s]) for s in sorted(by_a) if by_b.get(s) != by_a[s])
        if md:
            lines.append("| %s | %d | %d | %+d%s | %d of %d | %d | %.3g, %.3g, %.3g, %.3g |" % (
                m, ca, cb, cb - ca, (" (" + per_speed + ")") if per_speed else "", diff_outcome, len(keys),
                diff_react, maxd["impact_speed_rel"], maxd["max_pfs"], maxd["max_cfs"], maxd["min_ttc"]))
        else:
            lines.append("%-7s crashes %d (double) vs %d (float32): %+d%s; %d of %d cases differ in outcome, "
                         "%d in the first reaction tick%s" % (
                             m, ca, cb, cb - ca, (" [" + per_speed + "]") if per_speed else "", diff_outcome,
                             len(keys), diff_react, "; %d cases missing" % missing if missing else ""))
            lines.append("        max |difference|: " + ", ".join("%s %.3g" % (c, v) for c, v in maxd.items()))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
