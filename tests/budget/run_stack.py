#!/usr/bin/env python3
"""fsmh — stack budget of the ECU-side code.

Every ECU-side unit (lib/ and can_dbc/, the generated codec included:
misra_notes/tools/ecu_units.py) is compiled with the build's own flags plus
-fstack-usage -fcallgraph-info=su,da -Wvla -Werror=vla. The per-function
frames (.su/.ci) and the call graph (.ci) of all units are merged, and for
every entry point the deepest call chain is computed: the sum of the static
frames along the chain. A call to a C-library leaf (the libm functions,
memcpy/memset) counts a fixed, documented allowance; any other call that
leaves the ECU-side code, an indirect call, recursion (a cycle in the graph),
a dynamic frame (alloca) or a VLA (rejected by the compiler) fails the check.

usage: run_stack.py --build B --src S --out DIR --budget FILE [--cxx CXX]
                    [--extra FILE --roots REGEX --expect CATEGORY...]
Budget file: "step <bytes>" (deepest step() chain: fsm, fsm_lc, fsm_h, cc_driver, rss, reg157, AnyState),
"any <bytes>" (deepest chain of any ECU-side function), "external_allowance <bytes>".
Self-test mode (--expect): exit 0 only if the check FAILS reporting every
CATEGORY (recursion, dynamic, vla, budget, external, indirect).
Exit status: 0 within budget, 1 over budget or a violation, 2 tool or usage error.
"""

import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

import argparse
import glob
import json
import os
import re
import sys

HERE = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "misra_notes", "tools"))
import ecu_units  # noqa: E402

STACK_FLAGS = ["-fstack-usage", "-fcallgraph-info=su,da", "-Wvla", "-Werror=vla"]
DROP = [r"-fsanitize.*", r"-fno-sanitize.*", r"--coverage", r"-fprofile.*"]
# C-library leaves the ECU-side code may call (libm, and what a compiler emits for copies).
PLATFORM_LEAVES = re.compile(r"^(sqrtf?|cbrtf?|roundf?|ceilf?|floorf?|fabsf?|truncf?|lroundf?|llroundf?|"
                             r"fmaxf?|fminf?|hypotf?|memcpy|memset|memmove|memcmp)$")
STEP_ROOTS = re.compile(r"^fsmh::Command fsmh::((fsm|fsm_lc|fsm_h|cc_driver|rss|reg157)::)?step\(")
STEP_ROOT_NAMES = ["fsm", "fsm_lc", "fsm_h", "cc_driver", "rss", "reg157", "AnyState"]
NODE = re.compile(r'node: \{ title: "(?P<title>[^"]+)" label: "(?P<label>[^"]*)"(?P<rest>[^}]*)\}')
EDGE = re.compile(r'edge: \{ sourcename: "(?P<s>[^"]+)" targetname: "(?P<t>[^"]+)"')


def read_budget(path):
    budget = {}
    for line in open(path, encoding="utf-8"):
        line = line.split("#", 1)[0].strip()
        if line:
            k, v = line.split()
            budget[k] = int(v)
    for k in ("step", "any", "external_allowance"):
        if k not in budget:
            raise SystemExit("run_stack: %s has no '%s' line" % (path, k))
    return budget


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--budget", required=True)
    ap.add_argument("--cxx")
    ap.add_argument("--extra", action="append", default=[])
    ap.add_argument("--roots")
    ap.add_argument("--expect", action="append", default=[])
    a = ap.parse_args()
    src, build, out = (os.path.realpath(p) for p in (a.src, a.build, a.out))
    budget = read_budget(a.budget)
    os.makedirs(out, exist_ok=True)
    for f in glob.glob(os.path.join(out, "*.ci")) + glob.glob(os.path.join(out, "*.su")):
        os.remove(f)
    problems = []  # (category, text)

    units = ecu_units.load_units(build, src)
    import contextlib
    import io
    buf = io.StringIO()
    err = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        rc = ecu_units.compile_units(units, out, a.cxx, DROP, STACK_FLAGS, a.extra, bool(a.extra), 2)
    if rc != 0:
        text = err.getvalue()
        cat = "vla" if "-Werror=vla" in text or "variable length array" in text else "compile"
        problems.append((cat, "compilation failed:\n" + text))

    nodes = {}   # title -> dict(sig, frame, kind, file)
    edges = {}   # title -> set(targets)
    labels = {}  # title -> first label line (declarations too)
    for ci in sorted(glob.glob(os.path.join(out, "*.ci"))):
        text = open(ci, encoding="utf-8", errors="replace").read()
        for m in NODE.finditer(text):
            title, label = m.group("title"), m.group("label")
            parts = label.split("\\n")
            labels.setdefault(title, parts[0])
            fm = re.search(r"(\d+) bytes \(([a-z,]+)\)", label)
            if fm:
                nodes[title] = {"sig": parts[0], "frame": int(fm.group(1)), "kind": fm.group(2),
                                "where": parts[1] if len(parts) > 1 else ""}
                dm = re.search(r"(\d+) dynamic objects", label)
                if (fm.group(2) != "static") or (dm and int(dm.group(1)) > 0):
                    problems.append(("dynamic", "%s: dynamic stack (%s bytes, %s; %s)" % (
                        parts[0], fm.group(1), fm.group(2), dm.group(0) if dm else "")))
        for m in EDGE.finditer(text):
            edges.setdefault(m.group("s"), set()).add(m.group("t"))
    # GCC labels a clone (f.part.0, f.isra.0, ...) by its suffix number only: name it from its symbol.
    clones = [t for t in nodes if re.match(r"^\d+\(", nodes[t]["sig"])]
    if clones:
        import subprocess
        p = subprocess.run(["c++filt"], input="\n".join(t.split(":")[-1] for t in clones), stdout=subprocess.PIPE,
                           text=True)
        for t, name in zip(clones, p.stdout.splitlines()):
            nodes[t]["sig"] = name
    if not nodes and not problems:
        print("run_stack: no call-graph data produced (GCC -fcallgraph-info needed)")
        return 2

    allowance = budget["external_allowance"]
    externals = set()
    memo = {}
    on_path = []

    def deepest(title):
        """(bytes, chain) of the deepest call chain starting at title."""
        if title in memo:
            return memo[title]
        if title not in nodes:
            name = labels.get(title, title)
            bare = title.split(":")[-1]
            if title == "__indirect_call" or "indirect" in title.lower():
                problems.append(("indirect", "indirect call (function pointer): bound unknown"))
                res = (0, [("<indirect call>", 0)])
            elif PLATFORM_LEAVES.match(bare):
                externals.add(bare)
                res = (allowance, [(bare + " [C library, allowance]", allowance)])
            else:
                problems.append(("external", "call to %s, which is not ECU-side code: its stack is unknown" % name))
                res = (0, [(name + " [unknown]", 0)])
            memo[title] = res
            return res
        if title in on_path:
            cycle = on_path[on_path.index(title):] + [title]
            problems.append(("recursion", "recursion: " + " -> ".join(nodes[t]["sig"] for t in cycle)))
            return (0, [])
        on_path.append(title)
        best = (0, [])
        for t in sorted(edges.get(title, ())):
            d = deepest(t)
            if d[0] > best[0]:
                best = d
        on_path.pop()
        res = (nodes[title]["frame"] + best[0], [(nodes[title]["sig"], nodes[title]["frame"])] + best[1])
        memo[title] = res
        return res

    results = {}
    for title in sorted(nodes):
        results[title] = deepest(title)

    roots_re = re.compile(a.roots) if a.roots else STEP_ROOTS
    step_rows = sorted(((t, results[t]) for t in results if roots_re.search(nodes[t]["sig"])),
                       key=lambda x: -x[1][0])
    if not step_rows and not problems:
        problems.append(("roots", "no entry point matched " + roots_re.pattern))
    if not a.roots and nodes:
        # Every controller's step() (and the AnyState dispatcher) must be in the graph: a root that
        # disappeared (renamed, inlined away) would silently leave its chain unbudgeted.
        found = {(m.group(2) or "AnyState") for m in (STEP_ROOTS.search(nodes[t]["sig"]) for t, _ in step_rows) if m}
        for name in STEP_ROOT_NAMES:
            if name not in found:
                problems.append(("roots", "no step() entry point for %s in the call graph" % name))
    any_title = max(results, key=lambda t: results[t][0]) if results else None

    def show(title, res):
        lines = ["  %5d bytes  %s" % (res[0], nodes[title]["sig"])]
        for sig, frame in res[1]:
            lines.append("           %5d  %s" % (frame, sig))
        return "\n".join(lines)

    print("stack: %d function(s) in %d unit(s); external C-library leaves: %s (allowance %d bytes each)" % (
        len(nodes), len(units), ", ".join(sorted(externals)) or "none", allowance))
    print("deepest step() call chains (budget %d bytes):" % budget["step"])
    for t, res in step_rows:
        print(show(t, res))
    if any_title:
        print("deepest chain of any ECU-side function (budget %d bytes):" % budget["any"])
        print(show(any_title, results[any_title]))
    step_max = step_rows[0][1][0] if step_rows else 0
    if step_max > budget["step"]:
        problems.append(("budget", "deepest step() chain %d bytes exceeds the budget of %d" % (step_max, budget["step"])))
    if any_title and results[any_title][0] > budget["any"]:
        problems.append(("budget", "deepest chain %d bytes (%s) exceeds the budget of %d" % (
            results[any_title][0], nodes[any_title]["sig"], budget["any"])))
    summary = {
        "step_max_bytes": step_max, "step_budget_bytes": budget["step"],
        "any_max_bytes": results[any_title][0] if any_title else 0, "any_budget_bytes": budget["any"],
        "any_max_function": nodes[any_title]["sig"] if any_title else "",
        "external_allowance_bytes": allowance, "externals": sorted(externals),
        "steps": {nodes[t]["sig"]: {"bytes": r[0], "chain": r[1]} for t, r in step_rows},
        "functions": len(nodes), "problems": [p[1] for p in problems],
    }
    with open(os.path.join(out, "stack.json"), "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=1)
    cats = {p[0] for p in problems}
    for p in problems:
        print("VIOLATION %s: %s" % p)
    rc = 1 if problems else 0
    if rc == 0:
        print("OK: deepest step() chain %d of %d bytes; deepest chain %d of %d bytes; no recursion, no VLA, "
              "no dynamic frame" % (step_max, budget["step"], summary["any_max_bytes"], budget["any"]))
    if not a.expect:
        return rc
    missing = [e for e in a.expect if e not in cats]
    if rc == 0 or missing:
        print("SELF-TEST FAIL: expected %s, got %s" % (", ".join(a.expect), ", ".join(sorted(cats)) or "a pass"))
        return 1
    print("SELF-TEST OK: the stack check failed as expected (%s)" % ", ".join(a.expect))
    return 0


if __name__ == "__main__":
    sys.exit(main())
