#!/usr/bin/python3
"""Checks of fsmh-report's outputs, computed independently of fsmh-report (standard library only).

usage: check_report.py figures REPORT_DIR FIG.png ...     every figure a plausible PNG and embedded in report.md,
                                                          every image report.md embeds present
       check_report.py absent REPORT_DIR FIG.png ...      none of these figures written or embedded
       check_report.py speed-table REPORT_MD SWEEP_DIR    the crash table by speed equals cases.csv's counts
       check_report.py cut-out-table REPORT_MD SWEEP_DIR  the cut-out's "which vehicle" table equals cases.csv's
       check_report.py occupancy-table REPORT_MD SWEEP_DIR  the occupied cut-in's tables per occupancy setting and
                                                          of whom the ego hit equal cases.csv's counts
       check_report.py combined OUT SWEEP_DIR ...         the combined table equals every cases.csv's counts
Prints what it checked; exits 1 with a line "FAIL: ..." on the first mismatch.
"""

import csv
import os
import re
import sys
from collections import defaultdict

LABEL = {"fsm": "FSM", "fsm-lc": "FSM-LC", "fsm-h": "FSM-H", "cc-driver": "CC driver", "rss": "RSS",
         "reg157": "Reg157"}


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def check_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR" or data[-8:-4] != b"IEND":
        fail("%s is not a complete PNG (signature, IHDR, IEND)" % path)
    if not 10_000 < len(data) < 5_000_000:
        fail("%s has %d bytes, outside 10 kB .. 5 MB" % (path, len(data)))


def embedded(md_text):
    return re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md_text)


def cmd_figures(report_dir, figs):
    md = open(os.path.join(report_dir, "report.md"), encoding="utf-8").read()
    images = embedded(md)
    for f in figs:
        p = os.path.join(report_dir, f)
        if not os.path.isfile(p):
            fail("no %s" % p)
        check_png(p)
        if f not in images:
            fail("%s/report.md does not embed %s" % (report_dir, f))
    for img in images:
        if not os.path.isfile(os.path.join(report_dir, img)):
            fail("%s/report.md embeds %s, which does not exist" % (report_dir, img))
    pngs = sorted(f for f in os.listdir(report_dir) if f.endswith(".png"))
    for f in pngs:
        if f not in images:
            fail("%s/%s is written but not embedded" % (report_dir, f))
    print("ok: %s: %d figures, each a PNG of 10 kB .. 5 MB and embedded" % (report_dir, len(figs)))


def cmd_absent(report_dir, figs):
    md = open(os.path.join(report_dir, "report.md"), encoding="utf-8").read()
    for f in figs:
        if os.path.exists(os.path.join(report_dir, f)) or f in md:
            fail("%s has %s, which this sweep has no data for" % (report_dir, f))
    if "## Not in this report" not in md:
        fail("%s/report.md does not say which figures it leaves out" % report_dir)
    print("ok: %s: %s not written, and report.md says what it leaves out" % (report_dir, ", ".join(figs)))


def read_cases(sweep_dir):
    with open(os.path.join(sweep_dir, "cases.csv"), newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def counts(rows, key=None):
    """{model: [cases, crashes]} or, with key, {(model, key value): [cases, crashes]}."""
    out = defaultdict(lambda: [0, 0])
    for r in rows:
        k = r["model"] if key is None else (r["model"], float(r[key]))
        out[k][0] += 1
        out[k][1] += r["crash"] == "True"
    return out


def rate(k, n):
    return "%.1f %%" % (100.0 * k / n)


def table_after(md, heading):
    """The rows (lists of cells) of the first markdown table after a heading."""
    i = md.index(heading)
    rows = []
    for line in md[i:].splitlines()[1:]:
        if line.startswith("|"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
        elif rows:
            break
    return rows


def cmd_speed_table(report_md, sweep_dir):
    rows = read_cases(sweep_dir)
    key = "ego_kmh" if "ego_kmh" in rows[0] else "velocity"
    by = counts(rows, key)
    md = open(report_md, encoding="utf-8").read()
    heading = "## Crashes by ego speed" if key == "ego_kmh" else "## Crashes by velocity"
    table = table_after(md, heading)
    head = table[0]
    # A model's column is headed by its name (or "NAME fsmh" beside the paper's numbers), a rate may follow.
    col = {m: head.index(h) for m in LABEL for h in (LABEL[m], LABEL[m] + " fsmh") if h in head}
    checked = 0
    for cells in table[2:]:
        if cells[0].startswith("**"):
            continue
        v = float(cells[0])
        for m, j in col.items():
            n, k = by[(m, v)]
            with_rate = j + 1 < len(head) and head[j + 1] == "rate"
            if cells[1] != str(n) or cells[j] != str(k) or (with_rate and cells[j + 1] != rate(k, n)):
                fail("%s: %s at %g: table says %s cases, %s crashes (%s); cases.csv %d, %d (%s)" %
                     (report_md, m, v, cells[1], cells[j], cells[j + 1], n, k, rate(k, n)))
            checked += 1
    if set(col) != {r["model"] for r in rows}:
        fail("%s: the table has models %s, cases.csv %s" % (report_md, sorted(col), sorted({r["model"] for r in rows})))
    if checked == 0:
        fail("%s: no rows checked in the table after '%s'" % (report_md, heading))
    print("ok: %s: %d (speed, model) cells equal cases.csv's counts" % (report_md, checked))


def cmd_cut_out_table(report_md, sweep_dir):
    rows = read_cases(sweep_dir)
    md = open(report_md, encoding="utf-8").read()
    table = table_after(md, "## Which vehicle the ego hit")
    checked = 0
    for cells in table[2:]:
        m = next(k for k, v in LABEL.items() if v == cells[0])
        mine = [r for r in rows if r["model"] == m]
        want = [str(len(mine)), sum(r["crash"] == "True" for r in mine),
                sum(r["crash_with"] == "cut_out" for r in mine), sum(r["crash_with"] == "stopped" for r in mine),
                sum(r["crash_front"] == "True" for r in mine)]
        got = [cells[1], int(cells[2].split()[0]), int(cells[3]), int(cells[4]), int(cells[5].split()[0])]
        if got != want:
            fail("%s: %s: table %s, cases.csv %s (cases, crashes, into the cut-out vehicle, into the stopped car, "
                 "cut-out vehicle's crashes)" % (report_md, m, got, want))
        if want[2] + want[3] != want[1]:
            fail("%s: %s: crash_with does not account for every crash" % (sweep_dir, m))
        checked += 1
    print("ok: %s: the cut-out table of %d models equals cases.csv's counts" % (report_md, checked))


GROUPS = {0: "free", 1: "escape lane", 2: "both lanes"}


def signed(v):
    return "0" if v == 0 else "%+g" % v


def cmd_occupancy_table(report_md, sweep_dir):
    rows = read_cases(sweep_dir)
    md = open(report_md, encoding="utf-8").read()
    models = [m for m in LABEL if any(r["model"] == m for r in rows)]
    # Per model and setting (lanes, dx, dv; a free road's dx and dv do not matter): cases, crashes, into an
    # occupant; per model and lanes: cases, crashes, into the cut-in, the right-lane and the left-lane vehicle.
    by_setting = defaultdict(lambda: [0, 0, 0])
    by_group = defaultdict(lambda: [0, 0, 0, 0, 0])
    for r in rows:
        lanes = int(float(r["occupied_lanes"]))
        key = (lanes, 0.0, 0.0) if lanes == 0 else (lanes, float(r["occupant_dx"]), float(r["occupant_dv"]))
        crash = r["crash"] == "True"
        s = by_setting[(r["model"],) + key]
        g = by_group[(r["model"], lanes)]
        s[0] += 1
        g[0] += 1
        if crash:
            s[1] += 1
            g[1] += 1
            s[2] += r["crash_with"] in ("right_lane", "left_lane")
            g[{"cut_in": 2, "right_lane": 3, "left_lane": 4}[r["crash_with"]]] += 1
    table = table_after(md, "### Crashes per occupancy setting")
    checked = 0
    settings = sorted({k[1:] for k in by_setting})
    if len(table) - 2 != len(settings):
        fail("%s: %d occupancy settings in the table, %d in cases.csv" % (report_md, len(table) - 2, len(settings)))
    for cells, key in zip(table[2:], settings):
        lanes, dx, dv = key
        want = [GROUPS[lanes], "—" if lanes == 0 else signed(dx), "—" if lanes == 0 else signed(dv),
                str(by_setting[(models[0],) + key][0])]
        for m in models:
            n, k, occ = by_setting[(m,) + key]
            want += ["%d (%s)" % (k, rate(k, n)), str(occ)]
        if cells != want:
            fail("%s: occupancy row %s: table %s, cases.csv %s" % (report_md, key, cells, want))
        checked += 1
    table = table_after(md, "### Whom the ego hit")
    want_rows = []
    for m in models:
        for lanes in sorted(l for (mm, l) in by_group if mm == m):
            n, k, cut, right, left = by_group[(m, lanes)]
            if cut + right + left != k:
                fail("%s: %s: crash_with does not account for every crash" % (sweep_dir, m))
            want_rows.append([LABEL[m], GROUPS[lanes], str(n), "%d (%s)" % (k, rate(k, n)), str(cut), str(right),
                              str(left)])
    if table[2:] != want_rows:
        fail("%s: the table of whom the ego hit is %s, cases.csv gives %s" % (report_md, table[2:], want_rows))
    print("ok: %s: %d occupancy settings and %d (model, occupancy) rows of whom the ego hit equal cases.csv's "
          "counts" % (report_md, checked, len(want_rows)))


def cmd_combined(out, sweep_dirs):
    md = open(os.path.join(out, "report.md"), encoding="utf-8").read()
    table = table_after(md, "## Crashes per model and scenario")
    head = table[0]
    body = table[2:]
    if len(body) != len(sweep_dirs):
        fail("the combined table has %d rows for %d sweeps" % (len(body), len(sweep_dirs)))
    checked = 0
    for cells, d in zip(body, sweep_dirs):
        rows = read_cases(d)
        by = counts(rows)
        link = re.match(r"\[([^\]]+)\]\(([^)]+)\)", cells[0])
        if not link or not os.path.isfile(os.path.join(out, link.group(2))):
            fail("combined row '%s' does not link to an existing sweep report" % cells[0])
        scenario = ("cut-in-occupied" if "occupied_lanes" in rows[0] else "cut-in" if "ego_kmh" in rows[0] else
                    "cut-out" if "front_distance" in rows[0] else "car-following")
        if not link.group(1).startswith(scenario + " / "):
            fail("combined row '%s' is not the %s sweep %s" % (cells[0], scenario, d))
        for m, label in LABEL.items():
            j = head.index(label) if label in head else None
            if m not in by:
                if j is not None and cells[j] != "—":
                    fail("%s: %s not in %s but the table says %s" % (out, m, d, cells[j]))
                continue
            n, k = by[m]
            want = "%d (%s)" % (k, rate(k, n))
            if j is None or cells[j] != want:
                fail("%s: %s in %s: table says %s, cases.csv %s" % (out, m, d, None if j is None else cells[j],
                                                                   want))
            if cells[3] != str(n):
                fail("%s: %s has %d cases per model, the table %s" % (out, d, n, cells[3]))
            checked += 1
    print("ok: %s: %d (sweep, model) cells of the combined table equal the cases.csv counts" % (out, checked))


def main(argv):
    if len(argv) < 2:
        fail(__doc__)
    cmd, args = argv[0], argv[1:]
    if cmd == "figures":
        cmd_figures(args[0], args[1:])
    elif cmd == "absent":
        cmd_absent(args[0], args[1:])
    elif cmd == "speed-table":
        cmd_speed_table(args[0], args[1])
    elif cmd == "cut-out-table":
        cmd_cut_out_table(args[0], args[1])
    elif cmd == "occupancy-table":
        cmd_occupancy_table(args[0], args[1])
    elif cmd == "combined":
        cmd_combined(args[0], args[1:])
    else:
        fail("unknown check %s" % cmd)


if __name__ == "__main__":
    main(sys.argv[1:])
