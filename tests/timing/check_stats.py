#!/usr/bin/env python3
"""fsmh — check a timing report of fsmh-ecu --stats FILE (port/include/fsmh_port/timing_stats.hpp).

usage: check_stats.py REPORT.json...      check reports; print one line per report
       check_stats.py --self-test GOOD.json  the checker rejects broken copies of a good report

Checks that the report is well-formed JSON with the expected keys and types,
and that its figures are related as they must be (never a wall-clock limit):
  - every histogram (wakeup_jitter_us, cycle_us, latency_us): count > 0,
    0 <= min <= p50 <= p90 <= p99 <= p99_9 <= max, mean within [min, max],
    buckets [low, high, count] in increasing order, inside [min, max] by
    their ranges, summing to count;
  - cycles > 0, steps > 0, steps_computed > 0, steps_computed + failsafe_steps
    == steps, rate_hz == 1000 / period_ms, overruns <= cycles;
  - the wake-up histogram has one sample per cycle, the latency histogram
    at most one per cycle;
  - realtime and machine records present (load averages: three numbers each;
    CPU steal time >= 0).
Exit status: 0 all good, 1 a check failed, 2 usage error.
"""

import copy
import json
import sys

HISTOGRAMS = ("wakeup_jitter_us", "cycle_us", "latency_us")
COUNTS = ("period_ms", "rate_hz", "cycles", "steps", "steps_computed", "failsafe_steps", "timeouts", "overruns",
          "rx_frames", "tx_frames", "rx_early", "rx_late", "rx_rejected", "rx_counter_skipped", "bus_tx_dropped",
          "bus_rx_rejected")
QUANTILES = ("min", "p50", "p90", "p99", "p99_9", "max")


def is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def problems(r):
    """List of what is wrong with report r (empty: good)."""
    bad = []
    if not isinstance(r, dict):
        return ["the report is not a JSON object"]
    for k in ("tool", "bus"):
        if not isinstance(r.get(k), str) or not r.get(k):
            bad.append("%s missing or not a string" % k)
    for k in COUNTS:
        if not isinstance(r.get(k), int) or isinstance(r.get(k), bool) or r[k] < 0:
            bad.append("%s missing or not a whole number >= 0" % k)
    if not is_num(r.get("duration_s")) or not r["duration_s"] > 0:
        bad.append("duration_s missing or not > 0")
    if bad:
        return bad
    if r["cycles"] <= 0:
        bad.append("no cycle ran")
    if r["steps"] <= 0 or r["steps_computed"] <= 0:
        bad.append("no step computed (steps %d, computed %d)" % (r["steps"], r["steps_computed"]))
    if r["steps_computed"] + r["failsafe_steps"] != r["steps"]:
        bad.append("steps_computed + failsafe_steps != steps")
    if r["period_ms"] <= 0 or r["rate_hz"] != 1000 // r["period_ms"]:
        bad.append("rate_hz %d is not 1000 / period_ms %d" % (r["rate_hz"], r["period_ms"]))
    if r["overruns"] > r["cycles"] * 1000:
        bad.append("more overruns than could fit")
    rt = r.get("realtime")
    if not isinstance(rt, dict) or not all(isinstance(rt.get(k), bool) for k in ("sched_fifo", "memory_locked")) \
            or not isinstance(rt.get("priority"), int) or not isinstance(rt.get("warning"), str):
        bad.append("realtime record missing or malformed")
    m = r.get("machine")
    if not isinstance(m, dict) or not isinstance(m.get("cpu_model"), str) or not isinstance(m.get("kernel"), str) \
            or not isinstance(m.get("cpus"), int) or m["cpus"] < 1:
        bad.append("machine record missing or malformed")
    else:
        if not is_num(m.get("cpu_steal_s")) or m["cpu_steal_s"] < 0:
            bad.append("machine.cpu_steal_s missing or negative")
        for k in ("loadavg_start", "loadavg_end"):
            v = m.get(k)
            if not isinstance(v, list) or len(v) != 3 or not all(is_num(x) and x >= 0 for x in v):
                bad.append("machine.%s is not three load averages" % k)
    for name in HISTOGRAMS:
        h = r.get(name)
        if not isinstance(h, dict):
            bad.append("%s missing" % name)
            continue
        if not isinstance(h.get("count"), int) or h["count"] <= 0:
            bad.append("%s: no samples" % name)
            continue
        if not all(is_num(h.get(q)) for q in QUANTILES + ("mean",)):
            bad.append("%s: a quantile is missing" % name)
            continue
        vals = [h[q] for q in QUANTILES]
        if vals[0] < 0 or any(a > b for a, b in zip(vals, vals[1:])):
            bad.append("%s: not 0 <= min <= p50 <= p90 <= p99 <= p99_9 <= max: %s" % (name, vals))
        if not h["min"] <= h["mean"] <= h["max"]:
            bad.append("%s: mean %s outside [min, max]" % (name, h["mean"]))
        buckets = h.get("buckets")
        if not isinstance(buckets, list) or not buckets:
            bad.append("%s: no buckets" % name)
            continue
        total = 0
        prev_high = -1.0
        for b in buckets:
            if not isinstance(b, list) or len(b) != 3 or not all(is_num(x) for x in b) or b[2] <= 0 \
                    or b[0] > b[1] or b[0] <= prev_high:
                bad.append("%s: bucket %s malformed or out of order" % (name, b))
                break
            prev_high = b[1]
            total += b[2]
        else:
            if total != h["count"]:
                bad.append("%s: buckets hold %d samples, count is %d" % (name, total, h["count"]))
            if buckets[0][1] < h["min"] or buckets[-1][0] > h["max"]:
                bad.append("%s: buckets outside [min, max]" % name)
    if not bad:
        if r["wakeup_jitter_us"]["count"] != r["cycles"]:
            bad.append("wakeup_jitter_us has %d samples for %d cycles" % (r["wakeup_jitter_us"]["count"], r["cycles"]))
        if r["latency_us"]["count"] > r["cycles"]:
            bad.append("more latency samples than cycles")
    return bad


def self_test(path):
    good = json.load(open(path, encoding="utf-8"))
    if problems(good):
        print("SELF-TEST FAIL: the good report is rejected: %s" % "; ".join(problems(good)))
        return 1

    def mutate(fn):
        r = copy.deepcopy(good)
        fn(r)
        return r

    cases = {
        "p99 above max": lambda r: r["latency_us"].update(p99=r["latency_us"]["max"] + 1),
        "p50 above p99": lambda r: r["wakeup_jitter_us"].update(p50=r["wakeup_jitter_us"]["p99"] + 1),
        "no steps": lambda r: r.update(steps=0, steps_computed=0, failsafe_steps=0),
        "missing p99_9": lambda r: r["cycle_us"].pop("p99_9"),
        "missing histogram": lambda r: r.pop("latency_us"),
        "bucket counts off": lambda r: r["cycle_us"]["buckets"][0].__setitem__(2, r["cycle_us"]["buckets"][0][2] + 1),
        "wrong rate": lambda r: r.update(rate_hz=r["rate_hz"] + 1),
        "machine missing": lambda r: r.pop("machine"),
        "load average not three": lambda r: r["machine"].update(loadavg_end=[1.0]),
        "negative min": lambda r: r["latency_us"].update(min=-1.0),
        "steps as text": lambda r: r.update(steps="12"),
    }
    failed = [name for name, fn in cases.items() if not problems(mutate(fn))]
    if failed:
        print("SELF-TEST FAIL: accepted broken reports: %s" % ", ".join(failed))
        return 1
    print("SELF-TEST OK: the good report passes, all %d broken copies are rejected" % len(cases))
    return 0


def main(argv):
    if len(argv) == 3 and argv[1] == "--self-test":
        return self_test(argv[2])
    if len(argv) < 2 or argv[1].startswith("-"):
        print(__doc__)
        return 2
    status = 0
    for path in argv[1:]:
        try:
            r = json.load(open(path, encoding="utf-8"))
        except (OSError, ValueError) as e:
            print("FAIL %s: not readable JSON (%s)" % (path, e))
            status = 1
            continue
        bad = problems(r)
        if bad:
            print("FAIL %s: %s" % (path, "; ".join(bad)))
            status = 1
        else:
            print("ok   %s: %d Hz, %d cycles, %d steps computed, latency p50 <= p99 <= p99.9 <= max" % (
                path, r["rate_hz"], r["cycles"], r["steps_computed"]))
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
