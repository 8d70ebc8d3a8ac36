#!/usr/bin/env python3
"""fsmh — run libFuzzer targets for a bounded time each and fail on any finding.

usage: run_fuzz.py --bin DIR --corpus DIR --out DIR --targets REGEX [--seconds S | --runs N]
                   [--parallel P] [--keep-corpus] [--merge] [--expect-finding]
Runs every target of DIR/targets.txt (written by build_fuzz.py) whose name
matches REGEX, P at a time, each for S seconds (-max_total_time) or for N
executions (--runs: -runs=N), with a fresh working corpus in front of the
committed seeds (the seeds are only read).
--keep-corpus keeps OUT/<target>/corpus from the previous run and adds to it
(scripts/fuzz-long.sh: a long campaign resumes where it stopped).
--merge, after the runs, minimises the working corpus of each target without
a finding into the committed seeds with libFuzzer's -merge=1, one
target at a time (targets share seed folders): an entry is added only if it
covers what the seeds do not, nothing is removed (the reproducers stay).
A crash, sanitizer report, leak, timeout (10 s per input) or out-of-memory
(2 GiB) is a finding: the run fails and the reproducer is left in OUT/<target>/ as crash-*/leak-*/timeout-*/oom-*. Executions per target
are written to OUT/<target>.json and printed.
--expect-finding inverts the result (self-test with fuzz_planted): pass only
if every selected target reports a finding.
Exit status: 0 no finding, 1 a finding (or none in self-test), 2 usage error.
"""

import argparse
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import time


LIMITS = ["-timeout=10", "-rss_limit_mb=2048", "-max_len=4096"]


def sanitizer_env():
    env = dict(os.environ)
    env.setdefault("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=1:symbolize=1")
    env.setdefault("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
    return env


def folder_size(path):
    """(files, bytes) of a corpus folder."""
    names = [os.path.join(path, x) for x in os.listdir(path)]
    files = [x for x in names if os.path.isfile(x)]
    return len(files), sum(os.path.getsize(x) for x in files)


def run_target(name, binary, seeds, out, seconds, runs=None, keep=False):
    tdir = os.path.join(out, name)
    work = os.path.join(tdir, "corpus")
    if not keep and os.path.isdir(tdir):
        shutil.rmtree(tdir)
    os.makedirs(work, exist_ok=True)
    for x in os.listdir(tdir):  # findings of an earlier run are not this run's
        if re.match(r"(crash|leak|timeout|oom|slow-unit)-", x):
            os.remove(os.path.join(tdir, x))
    log = os.path.join(tdir, "fuzz.log")
    budget = "-runs=%d" % runs if runs is not None else "-max_total_time=%d" % seconds
    # -seed fixed for the short CI runs (a finding reproduces run to run); a
    # resumed campaign needs a different sequence each time, so libFuzzer picks it.
    seed = [] if keep else ["-seed=157"]
    argv = [binary, budget, "-print_final_stats=1"] + LIMITS + seed + ["-artifact_prefix=" + tdir + "/", work, seeds]
    env = sanitizer_env()
    t0 = time.time()
    with open(log, "w", encoding="utf-8", errors="replace") as f:
        p = subprocess.run(argv, stdout=f, stderr=subprocess.STDOUT, env=env)
    elapsed = time.time() - t0
    text = open(log, encoding="utf-8", errors="replace").read()
    execs = re.search(r"stat::number_of_executed_units:\s*(\d+)", text)
    cov = re.findall(r"#\d+\s+\w+\s+cov: (\d+) ft: (\d+) corp: (\d+)", text)
    artifacts = sorted(x for x in os.listdir(tdir) if re.match(r"(crash|leak|timeout|oom|slow-unit)-", x))
    res = {"target": name, "exit": p.returncode, "seconds": round(elapsed, 1),
           "executions": int(execs.group(1)) if execs else None,
           "coverage": int(cov[-1][0]) if cov else None, "features": int(cov[-1][1]) if cov else None,
           "corpus": int(cov[-1][2]) if cov else None, "seeds": len(os.listdir(seeds)),
           "working_corpus": folder_size(work)[0], "findings": artifacts, "log": log}
    with open(os.path.join(out, name + ".json"), "w", encoding="utf-8") as f:
        json.dump(res, f, indent=1)
    return res, text


def merge_target(res, binary, seeds, out):
    """Minimise OUT/<target>/corpus into the committed seeds (-merge=1)."""
    tdir = os.path.join(out, res["target"])
    before = folder_size(seeds)
    log = os.path.join(tdir, "merge.log")
    argv = [binary, "-merge=1"] + LIMITS + [seeds, os.path.join(tdir, "corpus")]
    with open(log, "w", encoding="utf-8", errors="replace") as f:
        p = subprocess.run(argv, stdout=f, stderr=subprocess.STDOUT, env=sanitizer_env())
    after = folder_size(seeds)
    res.update({"merge_exit": p.returncode, "seeds_before": before[0], "seeds_after": after[0],
                "seed_bytes_before": before[1], "seed_bytes_after": after[1]})
    with open(os.path.join(out, res["target"] + ".json"), "w", encoding="utf-8") as f:
        json.dump(res, f, indent=1)
    return p.returncode == 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--corpus", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--targets", required=True)
    ap.add_argument("--seconds", type=int, default=15)
    ap.add_argument("--runs", type=int, default=None)
    ap.add_argument("--keep-corpus", action="store_true")
    ap.add_argument("--merge", action="store_true")
    ap.add_argument("--parallel", type=int, default=2)
    ap.add_argument("--expect-finding", action="store_true")
    a = ap.parse_args()
    bindir, corpus, out = (os.path.realpath(p) for p in (a.bin, a.corpus, a.out))
    listing = os.path.join(bindir, "targets.txt")
    if not os.path.isfile(listing):
        print("run_fuzz: no %s (the build test did not run or failed)" % listing)
        return 2
    pat = re.compile(a.targets)
    todo = []
    for line in open(listing, encoding="utf-8"):
        parts = line.split()
        if len(parts) == 2 and pat.fullmatch(parts[0]):
            binary = os.path.join(bindir, parts[0])
            seeds = os.path.join(corpus, parts[1])
            if not os.path.isfile(binary) or not os.path.isdir(seeds):
                print("run_fuzz: missing %s or %s" % (binary, seeds))
                return 2
            todo.append((parts[0], binary, seeds))
    if not todo:
        print("run_fuzz: no target matches %s in %s" % (a.targets, listing))
        return 2
    os.makedirs(out, exist_ok=True)
    budget = "%d executions" % a.runs if a.runs is not None else "%d s" % a.seconds
    print("run_fuzz: %d target(s), %s each, %d at a time (ASan + UBSan)" % (len(todo), budget, a.parallel),
          flush=True)
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.parallel)) as ex:
        futs = [ex.submit(run_target, n, b, s, out, a.seconds, a.runs, a.keep_corpus) for n, b, s in todo]
        for fut in futs:
            res, text = fut.result()
            results.append(res)
            finding = res["exit"] != 0 or res["findings"]
            print("%-28s %s  executions %-9s cov %-5s corpus %-4s (%d seeds) %.1f s%s" % (
                res["target"], "FINDING" if finding else "ok     ", res["executions"], res["coverage"],
                res["corpus"], res["seeds"], res["seconds"],
                ("  -> " + ", ".join(res["findings"]) if res["findings"] else "")), flush=True)
            if finding and not a.expect_finding:
                tail = "\n".join(text.splitlines()[-40:])
                print("---- %s (last lines of %s)\n%s\n----" % (res["target"], res["log"], tail))
    bad = [r for r in results if r["exit"] != 0 or r["findings"]]
    if a.merge and not a.expect_finding:
        for (name, binary, seeds), res in zip(todo, results):
            if res in bad:
                print("%-28s not merged (a finding)" % name)
                continue
            if not merge_target(res, binary, seeds, out):
                print("run_fuzz: merging %s into %s failed (see %s/%s/merge.log)" % (name, seeds, out, name))
                return 1
            print("%-28s merged into %s: %d -> %d files, %d -> %d bytes" % (
                name, os.path.basename(seeds), res["seeds_before"], res["seeds_after"], res["seed_bytes_before"],
                res["seed_bytes_after"]), flush=True)
    if a.expect_finding:
        if len(bad) == len(results):
            print("SELF-TEST OK: the run fails on a finding (%s)" % ", ".join(r["target"] for r in bad))
            return 0
        print("SELF-TEST FAIL: a planted finding was not reported")
        return 1
    if bad:
        print("FAIL: %d target(s) with findings" % len(bad))
        return 1
    print("OK: no finding in %d target(s), %d executions in total" % (
        len(results), sum(r["executions"] or 0 for r in results)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
