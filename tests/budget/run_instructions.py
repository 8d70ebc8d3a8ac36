#!/usr/bin/env python3
"""fsmh — instruction budget per step(), measured with valgrind's callgrind.

Runs instr_harness under `valgrind --tool=callgrind --collect-atstart=no`:
every step() of the harness is one callgrind dump labelled "<model> <phase>
<scenario>" (tests/budget/instr_harness.cpp). Instruction counts (Ir) are
exact and repeatable for a given binary. Per controller and phase the maximum
over the measured steps is compared with the committed budget.

usage: run_instructions.py --harness EXE --budget FILE --scalar double|float --out DIR [--valgrind BIN]
Budget file lines: "<scalar> <model> <phase> <max instructions per step>".
Every (model, phase) pair of the budget for this scalar must be measured (a
phase the harness no longer reaches is a failure, not a pass), and none may
exceed its budget.
Writes DIR/instructions.json and prints the table (maximum per step).
Exit status: 0 within budget, 1 over budget or a phase not reached, 2 tool error.
"""

import argparse
import glob
import json
import os
import re
import subprocess
import sys

MODELS = ["fsm", "fsm_lc", "fsm_h", "cc_driver", "rss", "reg157"]
PHASES = ["nominal", "perceiving", "braking", "lane_check", "evasive", "fault"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--harness", required=True)
    ap.add_argument("--budget", required=True)
    ap.add_argument("--scalar", required=True, choices=["double", "float"])
    ap.add_argument("--out", required=True)
    ap.add_argument("--valgrind", default="valgrind")
    ap.add_argument("--expect-over-budget", action="store_true",
                    help="self-test: succeed only if some cell exceeds the budget")
    a = ap.parse_args()
    out = os.path.realpath(a.out)
    os.makedirs(out, exist_ok=True)
    for f in glob.glob(os.path.join(out, "cg.out*")):
        os.remove(f)
    argv = [a.valgrind, "--tool=callgrind", "--collect-atstart=no", "--dump-instr=no", "--compress-strings=no",
            "--callgrind-out-file=" + os.path.join(out, "cg.out"), os.path.realpath(a.harness)]
    p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        print("run_instructions: valgrind failed (%d):\n%s" % (p.returncode, p.stdout))
        return 2
    cells = {}  # (model, phase) -> list of Ir
    for f in glob.glob(os.path.join(out, "cg.out.*")):
        text = open(f, encoding="utf-8", errors="replace").read()
        m = re.search(r"^desc: Trigger: Client Request: (\S+) (\S+) (\S+)$", text, re.M)
        s = re.search(r"^(?:summary|totals): (\d+)", text, re.M)
        if not m or not s:
            continue
        cells.setdefault((m.group(1), m.group(2)), []).append(int(s.group(1)))
    if not cells:
        print("run_instructions: no dump found (was the harness built with valgrind/callgrind.h?)")
        return 2
    budget = {}
    for line in open(a.budget, encoding="utf-8"):
        line = line.split("#", 1)[0].split()
        if len(line) == 4 and line[0] == a.scalar:
            budget[(line[1], line[2])] = int(line[3])
    if not budget:
        print("run_instructions: no budget lines for scalar %s in %s" % (a.scalar, a.budget))
        return 2
    problems = []
    for key, limit in sorted(budget.items()):
        if key not in cells:
            problems.append("%s %s: phase not reached by the harness (budget %d)" % (key[0], key[1], limit))
        elif max(cells[key]) > limit:
            problems.append("%s %s: %d instructions per step exceeds the budget of %d" % (
                key[0], key[1], max(cells[key]), limit))
    for key in sorted(cells):
        if key not in budget:
            problems.append("%s %s: measured (max %d) but has no budget line" % (key[0], key[1], max(cells[key])))

    maxima = {k: max(v) for k, v in cells.items()}
    minima = {k: min(v) for k, v in cells.items()}
    worst = max(maxima.items(), key=lambda kv: kv[1])
    best = min(minima.items(), key=lambda kv: kv[1])
    nonfault_max = {k: v for k, v in maxima.items() if k[1] != "fault"}
    nonfault_min = {k: v for k, v in minima.items() if k[1] != "fault"}
    worst_nf = max(nonfault_max.items(), key=lambda kv: kv[1])
    best_nf = min(nonfault_min.items(), key=lambda kv: kv[1])
    width = 12
    print("instructions per step (callgrind Ir, maximum over the measured steps; scalar %s; budget in brackets)"
          % a.scalar)
    print("%-8s" % "" + "".join("%*s" % (width + 9, ph) for ph in PHASES))
    for m in MODELS:
        row = "%-8s" % m
        for ph in PHASES:
            k = (m, ph)
            if k in maxima:
                row += "%*s" % (width + 9, "%d [%s]" % (maxima[k], budget.get(k, "-")))
            else:
                row += "%*s" % (width + 9, "n/a")
        print(row)
    print("worst/best: %d (%s %s) / %d (%s %s) = %.2f; without fault ticks: %d / %d = %.2f" % (
        worst[1], worst[0][0], worst[0][1], best[1], best[0][0], best[0][1], worst[1] / best[1],
        worst_nf[1], best_nf[1], worst_nf[1] / best_nf[1]))
    result = {
        "scalar": a.scalar,
        "max": {"%s %s" % k: v for k, v in sorted(maxima.items())},
        "min": {"%s %s" % k: v for k, v in sorted(minima.items())},
        "steps": {"%s %s" % k: len(v) for k, v in sorted(cells.items())},
        "budget": {"%s %s" % k: v for k, v in sorted(budget.items())},
        "worst": [worst[0][0], worst[0][1], worst[1]], "best": [best[0][0], best[0][1], best[1]],
        "ratio": worst[1] / best[1],
        "worst_nonfault": [worst_nf[0][0], worst_nf[0][1], worst_nf[1]],
        "best_nonfault": [best_nf[0][0], best_nf[0][1], best_nf[1]],
        "ratio_nonfault": worst_nf[1] / best_nf[1],
        "problems": problems,
    }
    with open(os.path.join(out, "instructions.json"), "w", encoding="utf-8") as f:
        json.dump(result, f, indent=1)
    for pr in problems:
        print("VIOLATION " + pr)
    if a.expect_over_budget:
        if any("exceeds" in pr for pr in problems):
            print("SELF-TEST OK: the budget check fails when a step exceeds its budget")
            return 0
        print("SELF-TEST FAIL: no cell exceeded the (deliberately tight) budget")
        return 1
    if problems:
        return 1
    print("OK: every controller and phase within its instruction budget")
    return 0


if __name__ == "__main__":
    sys.exit(main())
