#!/usr/bin/python3
"""fsmh-report: PNG figures and a markdown report from an fsmh-sim sweep directory.

usage: fsmh-report DIR [--sim FSMH_SIM] [--trace MODEL=CSV ...]

Reads DIR/cases.csv and DIR/summary.json (written by `fsmh-sim sweep --out DIR`), runs
`fsmh-sim case ... --trace` for the paper's illustrative hard cut-in (130 vs 50 km/h, 50 m, 1 m/s)
for FSM, FSM-LC and FSM-H with the sweep's parameter set, dt, lateral actuation and lateral
completion (or takes the traces given with --trace), and writes DIR/report/: report.md and the
figures it embeds.

Everything is built in DIR/.report.tmp.PID and renamed to DIR/report only when complete; an old
DIR/report is renamed away first and deleted after. Any bad input gives one line on stderr
("fsmh-report: ...") and exit status 1 (2 for a bad command line); no DIR/report is written then.

Host tool: Debian's python3-matplotlib, python3-numpy and python3-scipy through /usr/bin/python3.
"""

import argparse
import csv
import json
import logging
import math
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import warnings

PROG = "fsmh-report"

MODELS = ["fsm", "fsm-lc", "fsm-h"]
LABEL = {"fsm": "FSM", "fsm-lc": "FSM-LC", "fsm-h": "FSM-H"}
COLOR = {"fsm": "#505050", "fsm-lc": "#1f77b4", "fsm-h": "#e6550d"}
CUTIN_COLOR = "#b2182b"

CASES_COLUMNS = ["model", "ego_kmh", "cutin_kmh", "long_dist", "lat_vel", "crash", "crash_type", "crash_step",
                 "impact_speed_ego", "impact_speed_rel", "react_step", "max_pfs", "max_cfs", "min_ttc", "steered",
                 "pfs_only", "switch_step", "switch_ttc", "cfs_lc_steered", "case_id"]
NUMERIC_COLUMNS = ["ego_kmh", "cutin_kmh", "long_dist", "lat_vel", "impact_speed_rel", "react_step", "switch_ttc"]
BOOL_COLUMNS = ["crash", "steered", "pfs_only", "cfs_lc_steered"]

TRACE_COLUMNS = ["time_s", "time_from_cutin_s", "ego_x_m", "ego_y_m", "ego_vx_mps", "ego_vy_mps", "ego_ax_mps2",
                 "ego_ay_mps2", "cut_x_m", "cut_y_m", "cut_vx_mps", "cut_vy_mps", "cmd_ax_mps2", "cmd_ay_mps2",
                 "phase", "pfs", "cfs", "pfs_lc", "cfs_lc", "overlap"]

# The illustrative hard cut-in of the paper (docs/models.md, "What the paper reports").
ILLUSTRATIVE = {"ego": 130.0, "cutin": 50.0, "dist": 50.0, "lat": 1.0}
# Vehicle footprint and lane width (docs/reference-simulation.md; Params::lane_width_m).
VEH_LENGTH_M = 4.3
VEH_WIDTH_M = 1.9
LANE_WIDTH_M = 3.5
# Cases per ego speed in the paper's grid (1,200 per cut-in speed below the ego speed; docs/models.md
# "crashes of 7200..14400 cases"), used to compare rates when the sweep is not the full paper grid.
PAPER_CASES_BY_EGO = {70: 7200, 80: 8400, 90: 9600, 100: 10800, 110: 12000, 120: 13200, 130: 14400}

PHASES = ["nominal", "perceiving", "braking", "lane_check", "evasive", "fault"]
PHASE_COLOR = {"nominal": "#f0f0f0", "perceiving": "#fdd84a", "braking": "#e34a33", "lane_check": "#9e9ac8",
               "evasive": "#31a354", "fault": "#000000"}

DPI = 110

FIG_FILES = {
    "timeseries": "fig1_illustrative_timeseries.png",
    "trajectories": "fig1b_illustrative_trajectories.png",
    "density": "fig2_collision_density.png",
    "impact": "fig3_impact_speed.png",
    "switch": "fig4_switch_ttc.png",
    "preventability": "fig5_preventability_map.png",
    "table": "fig6_crash_table.png",
}


class ReportError(Exception):
    """A problem with the inputs or the environment: reported as one line, exit status 1."""


class UsageError(Exception):
    """A bad command line: reported as one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message + " (see --help)")


# --------------------------------------------------------------------------------------------
# Inputs


def load_summary(sweep_dir):
    path = os.path.join(sweep_dir, "summary.json")
    if not os.path.isfile(path):
        raise ReportError("no summary.json in %s (write it with: fsmh-sim sweep --out %s)" % (sweep_dir, sweep_dir))
    try:
        with open(path, encoding="utf-8") as f:
            s = json.load(f)
    except json.JSONDecodeError as e:
        raise ReportError("%s is not valid JSON (line %d column %d: %s)" % (path, e.lineno, e.colno, e.msg))
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError("cannot read %s: %s" % (path, e))
    if not isinstance(s, dict):
        raise ReportError("%s is not a JSON object" % path)

    def need(obj, key, kinds, where):
        if key not in obj:
            raise ReportError("%s lacks %s'%s'" % (path, where, key))
        v = obj[key]
        if not isinstance(v, kinds) or isinstance(v, bool):
            raise ReportError("%s: %s'%s' has the wrong type (%s)" % (path, where, key, type(v).__name__))
        return v

    need(s, "grid", str, "")
    cases = need(s, "cases", int, "")
    if cases <= 0:
        raise ReportError("%s: 'cases' is %d" % (path, cases))
    dt = need(s, "dt_s", (int, float), "")
    if not (dt > 0 and math.isfinite(dt)):
        raise ReportError("%s: 'dt_s' is %r" % (path, dt))
    need(s, "param_set", str, "")
    models = need(s, "models", dict, "")
    if not models:
        raise ReportError("%s: 'models' is empty" % path)
    for m, st in models.items():
        if m not in MODELS:
            raise ReportError("%s: unknown model '%s' in 'models'" % (path, m))
        if not isinstance(st, dict):
            raise ReportError("%s: models.%s is not an object" % (path, m))
        for key in ("cases", "crashes", "reacted", "steered", "cfs_lc_steered", "pfs_only"):
            need(st, key, int, "models.%s." % m)
        byego = need(st, "by_ego_kmh", list, "models.%s." % m)
        for e in byego:
            if not isinstance(e, dict) or not all(isinstance(e.get(k), (int, float)) for k in
                                                  ("ego_kmh", "cases", "crashes")):
                raise ReportError("%s: models.%s.by_ego_kmh has a malformed entry" % (path, m))
    if "paper" in s:
        p = s["paper"]
        ok = (isinstance(p, dict) and isinstance(p.get("crashes_by_ego_kmh"), dict)
              and isinstance(p.get("columns"), list) and isinstance(p.get("totals"), list)
              and len(p["totals"]) == len(p["columns"])
              and all(isinstance(v, list) and len(v) == len(p["columns"]) for v in p["crashes_by_ego_kmh"].values()))
        if not ok:
            raise ReportError("%s: 'paper' is malformed" % path)
    return s


def load_cases(sweep_dir, summary):
    import numpy as np
    path = os.path.join(sweep_dir, "cases.csv")
    if not os.path.isfile(path):
        raise ReportError("no cases.csv in %s (write it with: fsmh-sim sweep --out %s)" % (sweep_dir, sweep_dir))
    cols = {}
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise ReportError("%s is empty" % path)
            missing = [c for c in CASES_COLUMNS if c not in header]
            if missing:
                raise ReportError("%s lacks column%s %s" % (path, "s" if len(missing) > 1 else "", name_list(missing)))
            want = ["model"] + NUMERIC_COLUMNS + BOOL_COLUMNS
            index = {c: header.index(c) for c in want}
            for c in want:
                cols[c] = []
            nfields = len(header)
            for row in reader:
                if len(row) != nfields:
                    raise ReportError("%s line %d has %d fields, the header %d" %
                                      (path, reader.line_num, len(row), nfields))
                for c in want:
                    cols[c].append(row[index[c]])
    except csv.Error as e:
        raise ReportError("%s is not valid CSV: %s" % (path, e))
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError("cannot read %s: %s" % (path, e))
    n = len(cols["model"])
    if n == 0:
        raise ReportError("%s has no cases" % path)

    def line_of(i):
        return i + 2  # header is line 1 (cases.csv has no quoted newlines)

    for i, m in enumerate(cols["model"]):
        if m not in MODELS:
            raise ReportError("%s line %d: unknown model '%s'" % (path, line_of(i), m))
    arrays = {"model": np.array(cols["model"])}
    for c in NUMERIC_COLUMNS:
        raw = cols[c]
        try:
            a = np.array([v if v != "" else "nan" for v in raw]).astype(float)
        except ValueError:
            for i, v in enumerate(raw):
                try:
                    float(v if v != "" else "nan")
                except ValueError:
                    raise ReportError("%s line %d: %s is not a number: '%s'" % (path, line_of(i), c, v))
            raise ReportError("%s: column %s is not numeric" % (path, c))
        if c in ("ego_kmh", "cutin_kmh", "long_dist", "lat_vel") and not np.all(np.isfinite(a)):
            i = int(np.flatnonzero(~np.isfinite(a))[0])
            raise ReportError("%s line %d: %s is blank or not finite" % (path, line_of(i), c))
        arrays[c] = a
    for c in BOOL_COLUMNS:
        a = np.full(n, np.nan)
        raw = cols[c]
        for i, v in enumerate(raw):
            if v == "True":
                a[i] = 1.0
            elif v == "False":
                a[i] = 0.0
            elif v != "" or c == "crash":
                raise ReportError("%s line %d: %s must be True or False%s, not '%s'" %
                                  (path, line_of(i), c, "" if c == "crash" else " or blank", v))
        arrays[c] = a

    data = {}
    for m in MODELS:
        sel = arrays["model"] == m
        if not np.any(sel):
            continue
        d = {c: arrays[c][sel] for c in NUMERIC_COLUMNS + BOOL_COLUMNS}
        d["crash"] = d["crash"] == 1.0
        d["rel_kmh"] = d["ego_kmh"] - d["cutin_kmh"]
        data[m] = d

    # cases.csv and summary.json must describe the same sweep (a stale mix is an error).
    smodels = summary["models"]
    if set(data) != set(smodels):
        raise ReportError("cases.csv has models %s, summary.json %s: not the same sweep" %
                          (",".join(m for m in MODELS if m in data), ",".join(m for m in MODELS if m in smodels)))
    for m in data:
        nrows = len(data[m]["crash"])
        ncrash = int(np.sum(data[m]["crash"]))
        if nrows != smodels[m]["cases"] or ncrash != smodels[m]["crashes"]:
            raise ReportError("cases.csv and summary.json disagree for %s (%d cases, %d crashes vs %d, %d): "
                              "not the same sweep" % (m, nrows, ncrash, smodels[m]["cases"], smodels[m]["crashes"]))
    return data


def load_trace(path, model):
    import numpy as np
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise ReportError("trace %s is empty" % path)
            missing = [c for c in TRACE_COLUMNS if c not in header]
            if missing:
                raise ReportError("trace %s lacks column%s %s (is it an fsmh-sim case --trace file?)" %
                                  (path, "s" if len(missing) > 1 else "", name_list(missing)))
            idx = {c: header.index(c) for c in TRACE_COLUMNS}
            raw = {c: [] for c in TRACE_COLUMNS}
            for row in reader:
                if len(row) != len(header):
                    raise ReportError("trace %s line %d has %d fields, the header %d" %
                                      (path, reader.line_num, len(row), len(header)))
                for c in TRACE_COLUMNS:
                    raw[c].append(row[idx[c]])
    except csv.Error as e:
        raise ReportError("trace %s is not valid CSV: %s" % (path, e))
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError("cannot read trace %s: %s" % (path, e))
    if len(raw["time_s"]) < 2:
        raise ReportError("trace %s has fewer than 2 ticks" % path)
    t = {"model": model, "path": path, "phase": np.array(raw["phase"])}
    for c in TRACE_COLUMNS:
        if c == "phase":
            continue
        try:
            t[c] = np.array(raw[c]).astype(float)
        except ValueError:
            raise ReportError("trace %s: column %s is not numeric" % (path, c))
    bad = sorted(set(t["phase"]) - set(PHASES))
    if bad:
        raise ReportError("trace %s: unknown phase '%s'" % (path, bad[0]))
    return t


def find_sim(explicit):
    if explicit:
        if not (os.path.isfile(explicit) and os.access(explicit, os.X_OK)):
            raise ReportError("--sim %s is not an executable file" % explicit)
        return explicit
    here = os.path.join(os.path.dirname(os.path.realpath(__file__)), "fsmh-sim")
    if os.path.isfile(here) and os.access(here, os.X_OK):
        return here
    found = shutil.which("fsmh-sim")
    if found:
        return found
    raise ReportError("no fsmh-sim next to this script nor on PATH to run the illustrative case "
                      "(give --sim PATH or --trace MODEL=CSV)")


def name_list(names, most=4):
    if len(names) <= most:
        return ", ".join(names)
    return "%s, ... (%d in all)" % (", ".join(names[:most]), len(names))


def fmt_num(x):
    return ("%.10g" % x)


def case_command(sim, model, trace_path, summary):
    cmd = [sim, "case", "--ego", fmt_num(ILLUSTRATIVE["ego"]), "--cutin", fmt_num(ILLUSTRATIVE["cutin"]),
           "--dist", fmt_num(ILLUSTRATIVE["dist"]), "--lat", fmt_num(ILLUSTRATIVE["lat"]), "--model", model,
           "--trace", trace_path, "--dt", repr(float(summary["dt_s"])), "--param-set", summary["param_set"]]
    if isinstance(summary.get("lat_actuation"), str):
        cmd += ["--lat-actuation", summary["lat_actuation"]]
    if isinstance(summary.get("lat_completion"), str):
        cmd += ["--lat-completion", summary["lat_completion"]]
    return cmd


def run_case(sim, model, trace_path, summary):
    cmd = case_command(sim, model, trace_path, summary)
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True,
                           timeout=300)
    except OSError as e:
        raise ReportError("cannot run %s: %s" % (sim, e.strerror or e))
    except subprocess.TimeoutExpired:
        raise ReportError("%s case --model %s did not finish in 300 s" % (sim, model))
    if p.returncode != 0:
        lines = [ln.strip() for ln in p.stderr.splitlines() if ln.strip()]
        why = lines[-1] if lines else "no message"
        raise ReportError("fsmh-sim case --model %s failed (exit %d): %s" % (model, p.returncode, why))
    if not os.path.isfile(trace_path):
        raise ReportError("fsmh-sim case --model %s wrote no trace" % model)
    return cmd


# --------------------------------------------------------------------------------------------
# Small helpers


def sweep_description(s, short=False):
    parts = ["grid %s" % s["grid"]]
    if "seed" in s:
        parts.append("seed %s" % s["seed"])
    every = s.get("every", 1)
    if isinstance(every, int) and every > 1:
        parts.append("every %d%s case" % (every, ordinal_suffix(every)))
    parts.append("%d cases" % s["cases"])
    parts.append("param set %s" % s["param_set"])
    parts.append("dt %s s" % fmt_num(s["dt_s"]))
    if not short:
        if "lat_actuation" in s:
            parts.append("lateral actuation %s" % s["lat_actuation"])
        if "lat_completion" in s:
            parts.append("lateral completion %s" % s["lat_completion"])
        if "transport" in s:
            parts.append("transport %s" % s["transport"])
    return ", ".join(parts)


def ordinal_suffix(n):
    if 10 <= n % 100 <= 20:
        return "th"
    return {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")


def models_run(s):
    return [m for m in MODELS if m in s["models"]]


def paper_full_grid(s):
    """True if the sweep is the paper's full grid, so its raw counts compare with the paper's."""
    if s.get("grid") != "paper" or s.get("every", 1) != 1:
        return False
    for m in s["models"].values():
        for e in m["by_ego_kmh"]:
            if PAPER_CASES_BY_EGO.get(int(e["ego_kmh"])) != e["cases"]:
                return False
    return True


def paper_column(s, model):
    p = s.get("paper")
    if not p or model not in p["columns"]:
        return None
    return p["columns"].index(model)


def paper_crashes(s, model, ego):
    col = paper_column(s, model)
    if col is None:
        return None
    key = str(int(ego)) if float(ego).is_integer() else str(ego)
    row = s["paper"]["crashes_by_ego_kmh"].get(key)
    return None if row is None else row[col]


def quantiles(x):
    import numpy as np
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return None
    q1, med, q3 = np.percentile(x, [25, 50, 75])  # linear interpolation, as fsmh-sim
    return {"n": int(x.size), "median": float(med), "mean": float(np.mean(x)), "q1": float(q1), "q3": float(q3),
            "min": float(np.min(x)), "max": float(np.max(x))}


def f2(x, nd=2):
    return "—" if x is None else ("%.*f" % (nd, x))


def pct(a, b, nd=1):
    return "—" if not b else "%.*f %%" % (nd, 100.0 * a / b)


def save(fig, plt, path, caption, fontsize=8.5):
    """Puts the caption just under the drawn content and saves (bbox_inches='tight' keeps it)."""
    fig.canvas.draw()
    bb = fig.get_tightbbox(fig.canvas.get_renderer())  # inches
    w, h = fig.get_figwidth(), fig.get_figheight()
    chars = max(40, int(bb.width * 72.0 / (fontsize * 0.52)))
    fig.text(bb.x0 / w, bb.y0 / h - 0.12 / h, textwrap.fill(caption, chars), ha="left", va="top",
             fontsize=fontsize, transform=fig.transFigure)
    fig.savefig(path, dpi=DPI, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)


def no_data(ax, text):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=10, color="#444444",
            bbox=dict(boxstyle="round", fc="#fff8dc", ec="#c8b560"))


# --------------------------------------------------------------------------------------------
# The illustrative case


def trace_events(t):
    import numpy as np
    ph = t["phase"]
    n = len(ph)

    def first(mask):
        i = np.flatnonzero(mask)
        return int(i[0]) if i.size else None

    ev = {}
    ev["cutin"] = first(t["time_from_cutin_s"] >= -1e-9)
    ev["trigger"] = first(ph != "nominal")
    ev["react"] = first(np.isin(ph, ["braking", "lane_check", "evasive"]))
    ev["switch"] = first(ph == "evasive")
    ev["collision"] = first(t["overlap"] > 0.5)
    active = np.flatnonzero(ph != "nominal")
    ev["last_active"] = int(active[-1]) if active.size else None
    dx = t["cut_x_m"] - t["ego_x_m"]
    du = t["ego_vx_mps"] - t["cut_vx_mps"]
    if ev["switch"] is not None:
        i = ev["switch"]
        gap = dx[i] - VEH_LENGTH_M
        ev["switch_ttc"] = gap / du[i] if du[i] > 0 else float("inf")
        ev["switch_gap"] = gap
    if ev["collision"] is not None:
        i = ev["collision"]
        ev["impact_du"] = float(du[i])
        ev["impact_ego"] = float(t["ego_vx_mps"][i])
    # Closest approach: the tick where the two centres are nearest along x (the ego passes or meets it).
    start = ev["react"] if ev["react"] is not None else 0
    j = start + int(np.argmin(np.abs(dx[start:])))
    ev["alongside"] = j
    side = np.abs(dx) < VEH_LENGTH_M  # footprints overlap along x: side by side
    side[:start] = False
    if np.any(side):
        gaps = np.abs(t["cut_y_m"] - t["ego_y_m"]) - VEH_WIDTH_M
        k = int(np.flatnonzero(side)[np.argmin(gaps[side])])
        ev["side_gap"] = float(gaps[k])
        ev["side_gap_i"] = k
    else:
        ev["side_gap"] = None
        ev["side_gap_i"] = None
    ev["min_ax"] = float(np.min(t["ego_ax_mps2"]))
    ev["max_abs_ay"] = float(np.max(np.abs(t["ego_ay_mps2"])))
    ev["n"] = n
    return ev


def infer_case(t, ev):
    i = ev["cutin"] if ev["cutin"] is not None else 0
    return {"ego": t["ego_vx_mps"][0] * 3.6, "cutin": t["cut_vx_mps"][0] * 3.6,
            "dist": t["cut_x_m"][i] - t["ego_x_m"][i] - VEH_LENGTH_M,
            "lat": max(-float(t["cut_vy_mps"][i + 1]) if i + 1 < len(t["cut_vy_mps"]) else 0.0, 0.0)}


def outcome_text(model, ev, t):
    ts = t["time_s"]
    if ev["collision"] is not None:
        s = "collision at t = %.2f s, Δu = %.2f m/s" % (ts[ev["collision"]], ev["impact_du"])
    else:
        s = "no collision"
    if ev["switch"] is not None:
        what = "brake→steer" if model == "fsm-h" else "steering"
        s += "; %s at %.2f s (TTC %.2f s)" % (what, ts[ev["switch"]], ev["switch_ttc"])
    return s


def metric_pair(model):
    if model == "fsm":
        return [("pfs", "PFS"), ("cfs", "CFS")]
    if model == "fsm-lc":
        return [("pfs_lc", "PFS-LC"), ("cfs_lc", "CFS-LC")]
    return [("pfs", "PFS"), ("cfs_lc", "CFS-LC")]


def fig_timeseries(plt, traces, events, path, caption):
    import numpy as np
    from matplotlib.patches import Patch
    models = [m for m in MODELS if m in traces]
    ncol = len(models)
    t_end = 0.0
    for m in models:
        t, ev = traces[m], events[m]
        last = max([i for i in (ev["last_active"], ev["collision"]) if i is not None] or [0])
        t_end = max(t_end, t["time_s"][min(last, ev["n"] - 1)] + 1.0)
    t_end = min(max(t_end, 3.0), max(traces[m]["time_s"][-1] for m in models))

    fig, axes = plt.subplots(4, ncol, figsize=(5.4 * ncol, 9.6), sharex=True, squeeze=False,
                             gridspec_kw={"height_ratios": [2.2, 2.2, 2.2, 0.55], "hspace": 0.12, "wspace": 0.08})
    ax_lim = [0.0, 0.0]
    ay_lim = [0.0, 0.0]
    for m in models:
        t = traces[m]
        for k, lim in (("ax", ax_lim), ("ay", ay_lim)):
            v = np.concatenate([t["ego_%s_mps2" % k], t["cmd_%s_mps2" % k]])
            lim[0] = min(lim[0], float(np.min(v)))
            lim[1] = max(lim[1], float(np.max(v)))

    for c, m in enumerate(models):
        t, ev = traces[m], events[m]
        ts = t["time_s"]
        col = COLOR[m]
        a0, a1, a2, a3 = axes[:, c]
        for ax, k, lim, name in ((a0, "ax", ax_lim, "a_x"), (a1, "ay", ay_lim, "a_y")):
            applied = t["ego_%s_mps2" % k]
            cmd = t["cmd_%s_mps2" % k]
            ax.step(ts, applied, where="post", color=col, lw=1.8, label="%s applied" % name)
            if np.max(np.abs(applied - cmd)) > 1e-9:
                ax.step(ts, cmd, where="post", color="k", lw=1.0, ls="--", label="%s commanded" % name)
            ax.axhline(0, color="#999999", lw=0.6)
            pad = 0.08 * (lim[1] - lim[0] + 1e-9)
            ax.set_ylim(lim[0] - pad - 0.3, lim[1] + pad + 0.3)
        a0.set_title("%s: %s" % (LABEL[m], outcome_text(m, ev, t)), fontsize=9.5, color=col, fontweight="bold",
                     pad=26)
        for (key, name), style in zip(metric_pair(m), ("-", "--")):
            a2.step(ts, t[key], where="post", lw=1.6, ls=style, label=name,
                    color=col if style == "-" else "#333333")
        a2.axhline(0, color="#999999", lw=0.6)
        a2.set_ylim(-1.12, 1.12)
        a2.legend(loc="lower left", fontsize=8, ncol=2, framealpha=0.9)
        if m != "fsm":
            a2.text(0.99, 0.03, "CFS-LC < 0: lateral completion", transform=a2.transAxes, ha="right",
                    va="bottom", fontsize=7, color="#555555")
        # Phase strip.
        ph = t["phase"]
        dt = ts[1] - ts[0]
        start = 0
        for i in range(1, len(ph) + 1):
            if i == len(ph) or ph[i] != ph[start]:
                a3.broken_barh([(ts[start], (ts[i - 1] - ts[start]) + dt)], (0, 1),
                               facecolors=PHASE_COLOR[ph[start]], edgecolor="none")
                start = i
        a3.set_ylim(0, 1)
        a3.set_yticks([])
        a3.set_xlabel("time from simulation start (s)")
        # Event markers on every row.
        marks = []
        if ev["cutin"] is not None:
            marks.append((ts[ev["cutin"]], "cut-in starts", "#777777", ":"))
        if ev["trigger"] is not None:
            marks.append((ts[ev["trigger"]], "risk perceived", "#b8860b", ":"))
        if ev["switch"] is not None:
            marks.append((ts[ev["switch"]], "brake→steer switch" if m == "fsm-h" else "steering starts",
                          "#2ca25f", "--"))
        if ev["collision"] is not None:
            marks.append((ts[ev["collision"]], "COLLISION", "#d00000", "-"))
        for x, name, mc, ls in marks:
            for ax in (a0, a1, a2, a3):
                ax.axvline(x, color=mc, ls=ls, lw=1.3 if name == "COLLISION" else 1.0)
            a0.annotate(name, xy=(x, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -3),
                        textcoords="offset points", rotation=90, ha="left", va="top", fontsize=7.5, color=mc,
                        fontweight="bold" if name == "COLLISION" else "normal")
        if ev["collision"] is not None:
            i = ev["collision"]
            a0.plot([ts[i]], [t["ego_ax_mps2"][i]], marker="X", ms=10, color="#d00000", zorder=5)
            for ax in (a0, a1, a2):
                ax.axvspan(ts[i], t_end, color="#000000", alpha=0.06, lw=0)
            a1.text(0.5 * (ts[i] + t_end), 0.97, "after the first overlap\n(the simulation runs on)",
                    transform=a1.get_xaxis_transform(), ha="center", va="top", fontsize=7, color="#555555")
        for ax in (a0, a1, a2):
            ax.grid(True, alpha=0.3)
        a0.legend(loc="lower right", fontsize=8)
        a1.legend(loc="lower right", fontsize=8)
        if c == 0:
            a0.set_ylabel("a_x (m/s²)")
            a1.set_ylabel("a_y (m/s²)\n(+ = left)")
            a2.set_ylabel("fuzzy metric (–)")
            a3.set_ylabel("phase", rotation=0, ha="right", va="center")
        else:
            for ax in (a0, a1, a2):
                ax.tick_params(labelleft=False)
        a0.set_xlim(0, t_end)
        if ev["cutin"] is not None:
            tc = ts[ev["cutin"]]
            sec = a0.secondary_xaxis("top", functions=(lambda x, tc=tc: x - tc, lambda x, tc=tc: x + tc))
            sec.set_xlabel("time from cut-in start (s)", fontsize=8)
            sec.tick_params(labelsize=8)
    # Share the y ranges across columns.
    for r in range(3):
        lo = min(axes[r, c].get_ylim()[0] for c in range(ncol))
        hi = max(axes[r, c].get_ylim()[1] for c in range(ncol))
        for c in range(ncol):
            axes[r, c].set_ylim(lo, hi)
    handles = [Patch(facecolor=PHASE_COLOR[p], edgecolor="#888888", label=p) for p in PHASES
               if any(p in traces[m]["phase"] for m in models)]
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=8.5,
               bbox_to_anchor=(0.5, 0.035), frameon=False)
    fig.subplots_adjust(bottom=0.09, top=0.88)
    fig.suptitle("Illustrative hard cut-in: command, metrics and phase per model", fontsize=12, y=0.99)
    save(fig, plt, path, caption)


def draw_vehicle(ax, x, y, color, alpha, lw=1.2, hatch=None, z=3):
    from matplotlib.patches import Rectangle
    r = Rectangle((x - VEH_LENGTH_M / 2, y - VEH_WIDTH_M / 2), VEH_LENGTH_M, VEH_WIDTH_M, facecolor=color,
                  alpha=alpha, edgecolor="k", lw=lw, hatch=hatch, zorder=z)
    ax.add_patch(r)


def fig_trajectories(plt, traces, events, path, caption, y_exag=3.0):
    import numpy as np
    models = [m for m in MODELS if m in traces]
    instants = {}
    x_lo, x_hi = float("inf"), -float("inf")
    y_lo, y_hi = -LANE_WIDTH_M * 1.5 - 0.6, LANE_WIDTH_M * 1.5 + 0.6
    for m in models:
        t, ev = traces[m], events[m]
        cand = [("cut-in starts", ev["cutin"]), ("reaction", ev["react"]), ("switch", ev["switch"])]
        if ev["collision"] is not None:
            cand.append(("collision", ev["collision"]))
        else:
            cand.append(("side by side", ev["side_gap_i"] if ev["side_gap_i"] is not None else ev["alongside"]))
        picked = []
        for name, i in cand:
            if i is None:
                continue
            if picked and abs(t["time_s"][i] - t["time_s"][picked[-1][1]]) < 0.25:
                continue
            picked.append((name, i))
        instants[m] = picked
        lo_i = picked[0][1]
        hi_i = max(i for _, i in picked)
        x_lo = min(x_lo, float(t["ego_x_m"][lo_i]) - 12)
        x_hi = max(x_hi, float(max(t["ego_x_m"][hi_i], t["cut_x_m"][hi_i])) + 14)
        y_lo = min(y_lo, float(np.min(t["ego_y_m"][lo_i:hi_i + 1])) - 1.5)
        y_hi = max(y_hi, float(np.max(t["cut_y_m"][lo_i:hi_i + 1])) + 1.5)

    width_in = 15.0
    panel_h = (y_hi - y_lo) * y_exag / (x_hi - x_lo) * width_in * 0.86 + 0.55
    fig, axes = plt.subplots(len(models), 1, figsize=(width_in, panel_h * len(models) + 1.0), sharex=True,
                             squeeze=False)
    for r, m in enumerate(models):
        ax = axes[r, 0]
        t, ev = traces[m], events[m]
        # Lanes: ego lane centred at y = 0, the cut-in's lane on the left (+y), a free lane on the right.
        for yb in (-1.5 * LANE_WIDTH_M, 1.5 * LANE_WIDTH_M):
            ax.axhline(yb, color="#444444", lw=1.4)
        for yb in (-0.5 * LANE_WIDTH_M, 0.5 * LANE_WIDTH_M):
            ax.axhline(yb, color="#888888", lw=1.0, ls=(0, (6, 6)))
        ax.axhspan(-1.5 * LANE_WIDTH_M, 1.5 * LANE_WIDTH_M, color="#f7f7f7", zorder=0)
        end = ev["collision"] if ev["collision"] is not None else ev["n"] - 1
        ax.plot(t["ego_x_m"][:end + 1], t["ego_y_m"][:end + 1], color=COLOR[m], lw=1.6, label="ego centre")
        ax.plot(t["cut_x_m"][:end + 1], t["cut_y_m"][:end + 1], color=CUTIN_COLOR, lw=1.2, ls="--",
                label="cut-in centre")
        pk = instants[m]
        for k, (name, i) in enumerate(pk):
            alpha = 0.30 + 0.55 * (k + 1) / len(pk)
            ex, ey, cx, cy = t["ego_x_m"][i], t["ego_y_m"][i], t["cut_x_m"][i], t["cut_y_m"][i]
            draw_vehicle(ax, ex, ey, COLOR[m], alpha)
            draw_vehicle(ax, cx, cy, CUTIN_COLOR, alpha * 0.8, hatch="///" if name == "collision" else None)
            label = "%s\nt = %.1f s" % (name, t["time_s"][i])
            if name == "side by side" and ev["side_gap"] is not None:
                label += "\nlateral gap %.2f m" % ev["side_gap"]
            ax.annotate(label, xy=(ex, ey - VEH_WIDTH_M / 2), xytext=(0, -3), textcoords="offset points",
                        ha="center", va="top", fontsize=7, color=COLOR[m])
            ax.annotate("t = %.1f s" % t["time_s"][i], xy=(cx, cy + VEH_WIDTH_M / 2), xytext=(0, 2),
                        textcoords="offset points", ha="center", va="bottom", fontsize=7, color=CUTIN_COLOR)
            if name == "collision":
                ax.plot([ex + VEH_LENGTH_M / 2], [ey], marker="*", ms=16, color="#d00000", mec="k", zorder=6)
        ax.set_aspect(y_exag)
        ax.set_ylim(y_lo, y_hi)
        # Scale bar: 10 m along x, 2 m along y, drawn in data units.
        sx, sy = x_lo + 3.0, y_lo + 0.8
        ax.plot([sx, sx + 10.0], [sy, sy], color="k", lw=2, solid_capstyle="butt")
        ax.plot([sx, sx], [sy, sy + 2.0], color="k", lw=2, solid_capstyle="butt")
        ax.text(sx + 5.0, sy + 0.15, "10 m", ha="center", va="bottom", fontsize=7)
        ax.text(sx + 0.6, sy + 1.0, "2 m", ha="left", va="center", fontsize=7)
        ax.set_ylabel("y (m)")
        ax.set_title("%s: %s" % (LABEL[m], outcome_text(m, ev, t)), fontsize=9.5, color=COLOR[m],
                     fontweight="bold", loc="left")
        ax.legend(loc="upper right", fontsize=7.5, ncol=2, framealpha=0.9)
        ax.grid(True, alpha=0.25)
    axes[-1, 0].set_xlim(x_lo, x_hi)
    axes[-1, 0].set_xlabel("x (m, ego centre at the cut-in start = 0)")
    fig.suptitle("Illustrative hard cut-in: trajectories, vehicles to scale (4.3 m × 1.9 m); "
                 "vertical scale exaggerated %g× (1 m of y is drawn %g× as long as 1 m of x)" % (y_exag, y_exag),
                 fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save(fig, plt, path, caption)


# --------------------------------------------------------------------------------------------
# Sweep figures


def reflected_kde(points, lo, hi, grid_x, grid_y):
    """Gaussian KDE of 2-D points on a grid, corrected at the domain's edges by reflection.

    Returns the density (integrating to about 1 over the domain) or raises ValueError when the points
    do not span two dimensions (too few, or all on a line).
    """
    import numpy as np
    from scipy.stats import gaussian_kde
    if points.shape[1] < 3:
        raise ValueError("fewer than 3 points")
    try:
        kde = gaussian_kde(points)
    except (np.linalg.LinAlgError, ValueError) as e:
        raise ValueError(str(e))
    if not np.all(np.isfinite(kde.covariance)):
        raise ValueError("degenerate covariance")
    sd = np.sqrt(np.diag(kde.covariance))
    X, Y = np.meshgrid(grid_x, grid_y)
    P = np.vstack([X.ravel(), Y.ravel()])
    z = kde(P)
    # Reflect about each edge (and the corners) where the kernel reaches past it.
    reach = 4.0 * sd
    for ax_x in (None, "lo", "hi"):
        for ax_y in (None, "lo", "hi"):
            if ax_x is None and ax_y is None:
                continue
            Q = P.copy()
            mask = np.ones(P.shape[1], dtype=bool)
            for dim, which in ((0, ax_x), (1, ax_y)):
                if which == "lo":
                    Q[dim] = 2 * lo[dim] - P[dim]
                    mask &= P[dim] - lo[dim] < reach[dim]
                elif which == "hi":
                    Q[dim] = 2 * hi[dim] - P[dim]
                    mask &= hi[dim] - P[dim] < reach[dim]
            if np.any(mask):
                z[mask] += kde(Q[:, mask])
    return z.reshape(X.shape), kde


def fig_density(plt, summary, data, path, caption, notes):
    import numpy as np
    models = models_run(summary)
    all_d = np.concatenate([data[m]["long_dist"] for m in models])
    all_r = np.concatenate([data[m]["rel_kmh"] for m in models])
    lo = (float(np.min(all_d)), float(np.min(all_r)))
    hi = (float(np.max(all_d)), float(np.max(all_r)))
    if hi[0] - lo[0] < 1e-9:
        hi = (lo[0] + 1.0, hi[1])
    if hi[1] - lo[1] < 1e-9:
        hi = (hi[0], lo[1] + 1.0)
    gx = np.linspace(lo[0], hi[0], 170)
    gy = np.linspace(lo[1], hi[1], 130)
    dens = {}
    for m in models:
        d = data[m]
        c = d["crash"]
        n = int(np.sum(c))
        if n == 0:
            dens[m] = (None, "no crashes in this sweep: nothing to estimate")
            continue
        try:
            z, _ = reflected_kde(np.vstack([d["long_dist"][c], d["rel_kmh"][c]]), lo, hi, gx, gy)
            dens[m] = (z * n, None)  # crashes per (m · km/h)
        except ValueError:
            dens[m] = (None, "%d crash%s: too few (or all on one line) for a 2-D KDE" % (n, "" if n == 1 else "es"))
            notes.append("%s: %d crash%s, too few for a collision density; the crashes are shown as points." %
                         (LABEL[m], n, "" if n == 1 else "es"))
    vmax = max([float(np.max(z)) for z, _ in dens.values() if z is not None] or [1.0])
    fig, axes = plt.subplots(1, len(models), figsize=(5.3 * len(models) + 1.2, 5.0), sharey=True, squeeze=False)
    import matplotlib
    dcmap = matplotlib.colormaps["magma_r"].copy()
    dcmap.set_bad("white")
    im = None
    for c, m in enumerate(models):
        ax = axes[0, c]
        d = data[m]
        cr = d["crash"]
        z, why = dens[m]
        if z is not None:
            # Filled contours from 0.5 % of the common maximum up (below: white, "no crashes here").
            im = ax.contourf(gx, gy, z, levels=np.linspace(0.005 * vmax, vmax * 1.0001, 25), cmap=dcmap,
                             vmin=0, vmax=vmax)
            levels = vmax * np.array([0.1, 0.25, 0.5, 0.75])
            ax.contour(gx, gy, z, levels=levels, colors="white", linewidths=0.6, alpha=0.8)
        else:
            no_data(ax, why)
        ax.scatter(d["long_dist"][cr], d["rel_kmh"][cr], s=2.5, c="#00a651", alpha=0.15 if np.sum(cr) > 500 else 0.6,
                   linewidths=0, rasterized=True, zorder=3)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1] - 2, hi[1] + 2)
        ax.set_title("%s: %d crashes of %d cases (%s)" % (LABEL[m], int(np.sum(cr)), len(cr), pct(np.sum(cr), len(cr))),
                     fontsize=10, color=COLOR[m], fontweight="bold")
        ax.set_xlabel("initial bumper gap (m)")
        if c == 0:
            ax.set_ylabel("relative speed u_ego − u_cut-in (km/h)")
    if im is not None:
        from matplotlib.ticker import MaxNLocator
        ticks = [v for v in MaxNLocator(nbins=6).tick_values(0, vmax) if 0 <= v <= vmax]
        cb = fig.colorbar(im, ax=axes[0, :].tolist(), fraction=0.025, pad=0.01, ticks=ticks)
        cb.set_label("crash density (crashes per m per km/h)")
    fig.suptitle("Where the crashes are: kernel density of crashing cases over initial gap and relative speed "
                 "(one colour scale for all panels; green dots: the crashes)", fontsize=11)
    save(fig, plt, path, caption)


def kde_1d(x, grid, lower=None):
    import numpy as np
    from scipy.stats import gaussian_kde
    if x.size < 3 or np.ptp(x) < 1e-12:
        return None
    try:
        k = gaussian_kde(x)
    except (np.linalg.LinAlgError, ValueError):
        return None
    y = k(grid)
    if lower is not None:
        y = y + k(2 * lower - grid)
        y[grid < lower] = 0.0
    return y


def fig_impact(plt, summary, data, path, caption, notes):
    import numpy as np
    order = [m for m in ("fsm-h", "fsm-lc", "fsm") if m in data]
    vals = {m: data[m]["impact_speed_rel"][data[m]["crash"]] for m in order}
    vals = {m: v[np.isfinite(v)] for m, v in vals.items()}
    allv = np.concatenate([v for v in vals.values()] + [np.array([0.0, 20.0])])
    x0, x1 = min(0.0, float(np.min(allv)) - 0.5), float(np.max(allv)) + 1.5
    grid = np.linspace(x0, x1, 600)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(11, 8.2), sharex=True, gridspec_kw={"height_ratios": [1.3, 1.0],
                                                                                       "hspace": 0.08})
    paper_med = (summary.get("paper") or {}).get("median_impact_speed", {})
    ymax = 0.0
    for m in order:
        v = vals[m]
        ref = m == "fsm"
        if v.size == 0:
            ax.plot([], [], color=COLOR[m], label="%s: no crashes in this sweep" % LABEL[m])
            continue
        med = float(np.median(v))
        y = kde_1d(v, grid)
        lab = "%s (n = %d%s): median %.2f m/s" % (LABEL[m], v.size, ", for reference" if ref else "", med)
        if m in paper_med:
            lab += ", paper %.1f m/s (dotted)" % paper_med[m]
        if y is not None:
            ax.plot(grid, y, color=COLOR[m], lw=1.4 if ref else 2.2, ls="--" if ref else "-", label=lab)
            ymax = max(ymax, float(np.max(y)))
        else:
            ax.plot([], [], color=COLOR[m], label=lab + " (too few for a KDE)")
        xs = np.sort(v)
        ax2.step(np.concatenate([[x0], xs, [x1]]), np.concatenate([[0.0], np.arange(1, xs.size + 1) / xs.size, [1.0]]),
                 where="post", color=COLOR[m], lw=1.3 if ref else 2.0, ls="--" if ref else "-")
        for a in (ax, ax2):
            a.axvline(med, color=COLOR[m], lw=1.0 if ref else 1.6, ls="--" if ref else "-", alpha=0.9)
            if m in paper_med:
                a.axvline(paper_med[m], color=COLOR[m], lw=1.6, ls=":")
        ax2.plot([med], [0.5], marker="o", color=COLOR[m], ms=6, zorder=5)
    if ymax == 0.0:
        no_data(ax, "no crashes in this sweep: no impact speeds")
        ymax = 1.0
    ax.set_ylim(0, ymax * 1.35)
    ax2.axhline(0.5, color="#888888", lw=0.8)
    ax2.set_ylim(0, 1.02)
    ax.set_xlim(x0, x1)
    ax2.set_xlabel("impact speed: relative speed Δu = u_ego − u_cut-in at the first overlap (m/s)")
    ax.set_ylabel("density (1/(m/s)), Gaussian KDE")
    ax2.set_ylabel("cumulative fraction of crashes")
    ax.legend(loc="upper left", fontsize=8.5)
    for a in (ax, ax2):
        a.grid(True, alpha=0.3)
    ax.set_title("Impact speed of the crashing cases: density (top) and cumulative distribution (bottom; "
                 "medians where it crosses 0.5)", fontsize=10.5)
    save(fig, plt, path, caption)


def fig_switch(plt, summary, data, path, caption, notes):
    import numpy as np
    fig, ax = plt.subplots(figsize=(11, 5.6))
    pst = (summary.get("paper") or {}).get("switch_ttc", {})
    q = None
    hi_ref = max([pst.get(k, 0.0) for k in ("median", "q3")] + [0.0])
    ytop = 1.0
    if "fsm-h" not in data:
        no_data(ax, "FSM-H is not in this sweep")
        notes.append("FSM-H is not in this sweep: no switch TTC.")
        x0, x1 = 0.0, max(5.0, hi_ref + 0.5)
    else:
        v = data["fsm-h"]["switch_ttc"]
        v = v[np.isfinite(v)]
        q = quantiles(v)
        if q is None:
            no_data(ax, "FSM-H never switched from braking to steering in this sweep")
            notes.append("FSM-H never switched from braking to steering in this sweep: the switch-TTC figure is "
                         "empty.")
            x0, x1 = 0.0, max(5.0, hi_ref + 0.5)
        else:
            x0 = min(0.0, q["min"] - 0.1)
            x1 = max(q["max"], hi_ref) + 0.4
            bins = np.arange(math.floor(x0 * 20) / 20.0, x1 + 0.05, 0.05)
            h, _, _ = ax.hist(v, bins=bins, density=True, histtype="stepfilled", color=COLOR["fsm-h"], alpha=0.35,
                              edgecolor=COLOR["fsm-h"], lw=0.8, label="FSM-H, %d switches (0.05 s bins)" % q["n"])
            ytop = float(np.max(h))
            ax.axvline(q["median"], color=COLOR["fsm-h"], lw=2.2, label="fsmh median %.2f s (mean %.2f)" %
                       (q["median"], q["mean"]))
    yb = ytop * 1.12
    if q is not None:
        ax.plot([q["q1"], q["q3"]], [yb, yb], color=COLOR["fsm-h"], lw=7, solid_capstyle="butt", alpha=0.8,
                label="fsmh Q1–Q3 %.2f–%.2f s" % (q["q1"], q["q3"]))
        ax.plot([q["median"]], [yb], marker="|", ms=16, mew=2.5, color="k")
    if "median" in pst:
        ax.axvline(pst["median"], color="k", lw=2.0, ls="--", label="paper median %.2f s (mean %s)" %
                   (pst["median"], f2(pst.get("mean"))))
    if "q1" in pst and "q3" in pst:
        ax.plot([pst["q1"], pst["q3"]], [yb, yb], color="#555555", lw=7, solid_capstyle="butt", alpha=0.6,
                label="paper Q1–Q3 %.2f–%.2f s" % (pst["q1"], pst["q3"]))
        if "median" in pst:
            ax.plot([pst["median"]], [yb], marker="|", ms=16, mew=2.5, color="k")
    ax.set_ylim(0, ytop * 1.25)
    ax.set_xlim(x0, x1)
    ax.set_xlabel("TTC at FSM-H's brake-to-steer switch: bumper gap / Δu at the first evasive tick (s)")
    ax.set_ylabel("density (1/s)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=9, bbox_to_anchor=(0.0, 0.86))
    ax.set_title("When FSM-H hands over from braking to steering (bars at the top: Q1–Q3, tick: median)",
                 fontsize=11)
    save(fig, plt, path, caption)
    return q


def category_axis(values, max_unique=20, nbins=10):
    """Category centres and an index for each value: the distinct values, or equal-width bins if too many."""
    import numpy as np
    u = np.unique(values)
    if u.size <= max_unique:
        return u, np.searchsorted(u, values), False
    edges = np.linspace(float(np.min(values)), float(np.max(values)), nbins + 1)
    idx = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, nbins - 1)
    return 0.5 * (edges[:-1] + edges[1:]), idx, True


def fig_preventability(plt, summary, data, path, caption):
    import numpy as np
    models = models_run(summary)
    ego_all = np.concatenate([data[m]["ego_kmh"] for m in models])
    cut_all = np.concatenate([data[m]["cutin_kmh"] for m in models])
    egos, _, ego_binned = category_axis(ego_all)
    cuts, _, cut_binned = category_axis(cut_all)
    rates = {}
    counts = {}
    for m in models:
        d = data[m]
        _, ie, _ = category_axis(d["ego_kmh"]) if not ego_binned else (None, None, None)
        if ego_binned:
            ie = np.clip(np.searchsorted(np.linspace(float(np.min(ego_all)), float(np.max(ego_all)), len(egos) + 1),
                                         d["ego_kmh"], side="right") - 1, 0, len(egos) - 1)
        else:
            ie = np.searchsorted(egos, d["ego_kmh"])
        if cut_binned:
            ic = np.clip(np.searchsorted(np.linspace(float(np.min(cut_all)), float(np.max(cut_all)), len(cuts) + 1),
                                         d["cutin_kmh"], side="right") - 1, 0, len(cuts) - 1)
        else:
            ic = np.searchsorted(cuts, d["cutin_kmh"])
        n = np.zeros((len(egos), len(cuts)))
        k = np.zeros((len(egos), len(cuts)))
        np.add.at(n, (ie, ic), 1)
        np.add.at(k, (ie, ic), d["crash"].astype(float))
        with np.errstate(invalid="ignore", divide="ignore"):
            rates[m] = np.where(n > 0, 100.0 * k / np.maximum(n, 1), np.nan)
        counts[m] = n
    vmax = max([float(np.nanmax(r)) if np.any(np.isfinite(r)) else 0.0 for r in rates.values()] + [1.0])
    ncell = len(cuts)
    fig, axes = plt.subplots(1, len(models), figsize=(max(0.5 * ncell, 4.2) * len(models) + 1.6,
                                                      0.5 * len(egos) + 2.2), squeeze=False)
    import matplotlib
    cmap = matplotlib.colormaps["YlOrRd"].copy()
    cmap.set_bad("#d9d9d9")
    im = None
    for c, m in enumerate(models):
        ax = axes[0, c]
        r = np.ma.masked_invalid(rates[m])
        im = ax.imshow(r, origin="lower", cmap=cmap, vmin=0, vmax=vmax, aspect="auto")
        for i in range(len(egos)):
            for j in range(len(cuts)):
                if counts[m][i, j] == 0:
                    ax.text(j, i, "–", ha="center", va="center", fontsize=7, color="#777777")
                    continue
                val = rates[m][i, j]
                if val == 0:
                    txt = "0"
                elif val < 0.05:
                    txt = "<0.1"
                elif val < 99.95:
                    txt = "%.1f" % val
                else:
                    txt = "100"
                ax.text(j, i, txt, ha="center", va="center", fontsize=7.5,
                        color="white" if val > 0.6 * vmax else "black")
        ax.set_xticks(range(len(cuts)))
        ax.set_xticklabels(["%g" % round(v, 1) for v in cuts], fontsize=8)
        ax.set_yticks(range(len(egos)))
        ax.set_yticklabels(["%g" % round(v, 1) for v in egos], fontsize=8)
        ax.set_xlabel("cut-in speed (km/h)%s" % (" (bin centres)" if cut_binned else ""))
        if c == 0:
            ax.set_ylabel("ego speed (km/h)%s" % (" (bin centres)" if ego_binned else ""))
        nc = int(np.sum(data[m]["crash"]))
        ax.set_title("%s: %d crashes / %d cases (%s)" % (LABEL[m], nc, len(data[m]["crash"]),
                                                           pct(nc, len(data[m]["crash"]))),
                     fontsize=10, color=COLOR[m], fontweight="bold")
    cb = fig.colorbar(im, ax=axes[0, :].tolist(), fraction=0.02, pad=0.01)
    cb.set_label("crash rate (% of the cell's cases)")
    fig.suptitle("Preventability map: crash rate (%) per (ego speed, cut-in speed) pair; "
                 "grey '–': no cases in the cell", fontsize=11)
    save(fig, plt, path, caption)
    return rates, counts, egos, cuts


def crash_table(summary):
    """Rows of (ego, cases, {model: (fsmh, paper_or_None)}) and the totals, from summary.json."""
    models = models_run(summary)
    egos = sorted({int(e["ego_kmh"]) if float(e["ego_kmh"]).is_integer() else e["ego_kmh"]
                   for m in models for e in summary["models"][m]["by_ego_kmh"]})
    rows = []
    for ego in egos:
        cases = None
        vals = {}
        for m in models:
            e = [x for x in summary["models"][m]["by_ego_kmh"] if x["ego_kmh"] == ego]
            if e:
                cases = e[0]["cases"]
                vals[m] = (e[0]["crashes"], paper_crashes(summary, m, ego))
        rows.append((ego, cases, vals))
    return models, rows


def fig_crash_table(plt, summary, path, caption):
    import numpy as np
    models, rows = crash_table(summary)
    full = paper_full_grid(summary)
    fig, axes = plt.subplots(1, len(models), figsize=(5.2 * len(models), 5.0), sharey=True, squeeze=False)
    x = np.arange(len(rows))
    w = 0.38
    ymax = 0.0
    for c, m in enumerate(models):
        ax = axes[0, c]
        ours, paper = [], []
        for ego, cases, vals in rows:
            k, p = vals.get(m, (0, None))
            if full:
                ours.append(k)
                paper.append(np.nan if p is None else p)
            else:
                ours.append(100.0 * k / cases if cases else np.nan)
                pc = PAPER_CASES_BY_EGO.get(ego)
                paper.append(np.nan if (p is None or not pc) else 100.0 * p / pc)
        ours, paper = np.array(ours, float), np.array(paper, float)
        ax.bar(x - w / 2, ours, w, color=COLOR[m], label="fsmh")
        ax.bar(x + w / 2, paper, w, facecolor="white", edgecolor=COLOR[m], hatch="///", lw=1.2, label="paper")
        for i in range(len(rows)):
            if np.isfinite(paper[i]) and paper[i] > 0:
                top = max(ours[i], paper[i])
                ax.text(x[i], top, "%.2f" % (ours[i] / paper[i]), ha="center", va="bottom", fontsize=7.5,
                        color="#333333")
        ymax = max(ymax, float(np.nanmax(np.concatenate([ours, paper, [0.0]]))))
        ax.set_xticks(x)
        ax.set_xticklabels(["%g" % r[0] for r in rows])
        ax.set_xlabel("ego speed (km/h)")
        st = summary["models"][m]
        col = paper_column(summary, m)
        ptot = summary["paper"]["totals"][col] if col is not None else None
        if full:
            ttl = "%s: %d crashes | paper %s" % (LABEL[m], st["crashes"], "—" if ptot is None else str(ptot))
            if ptot:
                ttl += " (ratio %.2f)" % (st["crashes"] / ptot)
        else:
            ttl = "%s: %s of %d cases | paper %s" % (LABEL[m], pct(st["crashes"], st["cases"]), st["cases"],
                                                    "—" if ptot is None else pct(ptot, 75600))
        ax.set_title(ttl, fontsize=10, color=COLOR[m], fontweight="bold")
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(loc="upper left", fontsize=9)
        if c == 0:
            ax.set_ylabel("crashes (of that ego speed's cases)" if full else "crash rate (% of that ego speed's cases)")
    axes[0, 0].set_ylim(0, ymax * 1.12 + 1e-9)
    fig.suptitle("Crashes by ego speed, fsmh next to the paper's Table II%s; numbers above the bars: fsmh / paper" %
                 ("" if full else " (as rates: this sweep is not the full paper grid)"), fontsize=11)
    save(fig, plt, path, caption)


# --------------------------------------------------------------------------------------------
# report.md


def md_crash_table(summary):
    models, rows = crash_table(summary)
    full = paper_full_grid(summary)
    has_paper = "paper" in summary
    out = []
    if full or not has_paper:
        head = ["ego km/h", "cases"]
        for m in models:
            head += ["%s fsmh" % LABEL[m]] + (["paper", "ratio"] if has_paper else [])
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "|".join(["---:"] * len(head)) + "|")
        for ego, cases, vals in rows:
            cells = ["%g" % ego, str(cases)]
            for m in models:
                k, p = vals.get(m, (0, None))
                cells.append(str(k))
                if has_paper:
                    cells += ["—" if p is None else str(p), "—" if not p else "%.2f" % (k / p)]
            out.append("| " + " | ".join(cells) + " |")
        cells = ["**total**", "**%d**" % summary["cases"]]
        for m in models:
            k = summary["models"][m]["crashes"]
            cells.append("**%d**" % k)
            if has_paper:
                col = paper_column(summary, m)
                p = summary["paper"]["totals"][col] if col is not None else None
                cells += ["**%s**" % ("—" if p is None else p), "**%s**" % ("—" if not p else "%.2f" % (k / p))]
        out.append("| " + " | ".join(cells) + " |")
    else:
        head = ["ego km/h", "cases"]
        for m in models:
            head += ["%s fsmh" % LABEL[m], "rate", "paper rate", "ratio"]
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "|".join(["---:"] * len(head)) + "|")
        tot_paper_cases = sum(PAPER_CASES_BY_EGO.values())
        for ego, cases, vals in rows:
            cells = ["%g" % ego, str(cases)]
            pc = PAPER_CASES_BY_EGO.get(ego)
            for m in models:
                k, p = vals.get(m, (0, None))
                r = k / cases if cases else None
                pr = p / pc if (p is not None and pc) else None
                cells += [str(k), pct(k, cases), "—" if pr is None else "%.1f %%" % (100 * pr),
                          "—" if not pr or r is None else "%.2f" % (r / pr)]
            out.append("| " + " | ".join(cells) + " |")
        cells = ["**total**", "**%d**" % summary["cases"]]
        for m in models:
            k = summary["models"][m]["crashes"]
            col = paper_column(summary, m)
            p = summary["paper"]["totals"][col] if col is not None else None
            r = k / summary["cases"]
            pr = p / tot_paper_cases if p is not None else None
            cells += ["**%d**" % k, "**%s**" % pct(k, summary["cases"]),
                      "**%s**" % ("—" if pr is None else "%.1f %%" % (100 * pr)),
                      "**%s**" % ("—" if not pr else "%.2f" % (r / pr))]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def md_figure(number, name, title, caption):
    return "![Figure %s. %s](%s)\n\n*Figure %s. %s* %s\n" % (number, title, name, number, title, caption)


def md_against_paper(s, stats):
    """A few data-driven sentences: where this sweep agrees with the paper and where it does not."""
    paper = s.get("paper")
    models = models_run(s)
    if not paper:
        return []
    pt = dict(zip(paper["columns"], paper["totals"]))
    full = paper_full_grid(s)
    tot = {m: s["models"][m]["crashes"] for m in models}
    out = ["## Against the paper, in short\n"]
    if not full:
        out.append("- Not the full paper grid: crash counts compare as rates only, ratios between models directly.")
    for m in models:
        if full and pt.get(m):
            out.append("- %s crashes: %d, the paper %d (ratio %.2f)." % (LABEL[m], tot[m], pt[m], tot[m] / pt[m]))
    for a, b in (("fsm-h", "fsm"), ("fsm-h", "fsm-lc")):
        if a in tot and b in tot and tot[b] and pt.get(b):
            r, rp = tot[a] / tot[b], pt[a] / pt[b]
            if (r - 1.0) * (rp - 1.0) > 0:
                out.append("- %s / %s crash ratio %.3f, the paper %.3f: both %s 1." % (
                    LABEL[a], LABEL[b], r, rp, "below" if r < 1 else "above"))
            else:
                out.append("- %s / %s crash ratio %.3f, the paper %.3f: here %s crashes %s than %s, in the paper "
                           "%s." % (LABEL[a], LABEL[b], r, rp, LABEL[a], "less" if r < 1 else "more", LABEL[b],
                                    "less" if rp < 1 else "more"))
    pm = paper.get("median_impact_speed", {})
    for m in ("fsm-h", "fsm-lc"):
        q = stats["impact"].get(m)
        if q is not None and m in pm:
            out.append("- %s median impact speed %.2f m/s, the paper %.1f m/s (%+.2f m/s)." % (
                LABEL[m], q["median"], pm[m], q["median"] - pm[m]))
    if "fsm-h" in stats["impact"] and "fsm-lc" in stats["impact"] and stats["impact"]["fsm-h"] and \
            stats["impact"]["fsm-lc"]:
        d = stats["impact"]["fsm-h"]["median"] - stats["impact"]["fsm-lc"]["median"]
        out.append("- FSM-H's median impact speed is %.2f m/s %s FSM-LC's (the paper: %.1f m/s lower)." % (
            abs(d), "below" if d < 0 else "above", pm.get("fsm-lc", float("nan")) - pm.get("fsm-h", float("nan"))))
    q = stats["switch"].get("fsm-h")
    pst = paper.get("switch_ttc", {})
    if q is not None and "median" in pst:
        out.append("- TTC at FSM-H's brake-to-steer switch: median %.2f s, the paper %.2f s (ratio %.2f)." % (
            q["median"], pst["median"], q["median"] / pst["median"]))
    out.append("- The README's \"Known limits\" and docs/models.md discuss the known differences (FSM-H against "
               "FSM-LC, the switch TTC, the illustrative case).\n")
    return out


def write_markdown(path, summary, data, traces, events, case_info, sim_cmds, captions, stats, notes):
    s = summary
    models = models_run(s)
    full = paper_full_grid(s)
    paper = s.get("paper") or {}
    L = []
    L.append("# fsmh sweep report: FSM, FSM-LC and FSM-H in the UN R157 cut-in\n")
    L.append("## What was run\n")
    L.append("- Sweep: %s." % sweep_description(s))
    L.append("- Models: %s; %d case-model runs." % (", ".join(LABEL[m] for m in models), s["cases"] * len(models)))
    if "rate_hz" in s:
        L.append("- Controller and simulation rate: %s Hz." % s["rate_hz"])
    defs = s.get("definitions")
    if isinstance(defs, dict):
        L.append("- Definitions (from summary.json): " + "; ".join("%s = %s" % (k, v) for k, v in defs.items()) + ".")
    if sim_cmds:
        shown = case_command("fsmh-sim", "MODEL", "TRACE.csv", s)
        L.append("- Illustrative case: `%s` for MODEL = fsm, fsm-lc, fsm-h (the sweep's parameter set, dt, "
                 "lateral actuation and lateral completion), run with %s." % (" ".join(shown), sim_cmds[0][0]))
    else:
        L.append("- Illustrative case: traces given with --trace: %s." %
                 ", ".join("%s = `%s`" % (LABEL[m], traces[m]["path"]) for m in MODELS if m in traces))
    L.append("- Paper: Donà, Mattas, Ciuffo, \"Combining Evasive and Braking Reactions for Safety Reference Models "
             "in Automated Vehicles\" (JRC); its numbers as stored in summary.json. Compare ratios and shapes "
             "rather than raw counts (docs/models.md); the README's \"Known limits\" names where fsmh differs.")
    if paper and s["grid"] != "paper":
        L.append("- The paper's numbers belong to its own 75,600-case grid, not to this `%s` grid: the comparison "
                 "below is for orientation only." % s["grid"])
    if not full and paper:
        L.append("- This sweep is not the full 75,600-case paper grid, so the comparison with the paper uses crash "
                 "rates (crashes per case of the same ego speed, the paper's grid having %s cases per ego speed "
                 "70..130 km/h)." % "/".join(str(v) for v in PAPER_CASES_BY_EGO.values()))
    L.append("")

    L.append("## Crashes by ego speed (the paper's Table II)\n")
    L.append(md_crash_table(s))
    L.append("")
    if paper and all(m in models for m in MODELS):
        tot = {m: s["models"][m]["crashes"] for m in MODELS}
        pt = dict(zip(paper["columns"], paper["totals"]))

        def ratio(a, b):
            return "—" if not b else "%.3f" % (a / b)
        L.append("| ratio of crash totals | fsmh | paper |")
        L.append("|---|---:|---:|")
        for a, b in (("fsm-h", "fsm"), ("fsm-h", "fsm-lc"), ("fsm-lc", "fsm")):
            L.append("| %s / %s | %s | %s |" % (LABEL[a], LABEL[b], ratio(tot[a], tot[b]),
                                                ratio(pt.get(a, 0), pt.get(b, 0))))
        L.append("")
    L.append(md_figure(6, FIG_FILES["table"], "Crashes by ego speed, fsmh next to the paper.", captions["table"]))

    L.append("## Outcomes: braking only, steering\n")
    L.append("| model | cases | crashes | reacted | steered | steered on CFS-LC (evasive) | braking only, no crash "
             "(pfs_only) | never reacted |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|")
    for m in models:
        st = s["models"][m]
        n = st["cases"]

        def cell(k):
            return "%d (%s)" % (k, pct(k, n))
        lateral = m != "fsm"
        L.append("| %s | %d | %s | %s | %s | %s | %s | %s |" % (
            LABEL[m], n, cell(st["crashes"]), cell(st["reacted"]), cell(st["steered"]) if lateral else "—",
            cell(st["cfs_lc_steered"]) if lateral else "—", cell(st["pfs_only"]) if lateral else "—",
            cell(n - st["reacted"])))
    L.append("")
    if paper:
        pcases = 75600
        rows = []
        if "fsm-h" in models and "fsm_h_braking_only" in paper:
            st = s["models"]["fsm-h"]
            rows.append(("FSM-H resolved by braking alone", st["pfs_only"], st["cases"], paper["fsm_h_braking_only"]))
        if "fsm-h" in models and "fsm_h_steered" in paper:
            st = s["models"]["fsm-h"]
            rows.append(("FSM-H steered", st["steered"], st["cases"], paper["fsm_h_steered"]))
        if "fsm-lc" in models and "fsm_lc_steered" in paper:
            st = s["models"]["fsm-lc"]
            rows.append(("FSM-LC steered (any lateral command)", st["steered"], st["cases"], paper["fsm_lc_steered"]))
            rows.append(("FSM-LC steered on CFS-LC (evasive)", st["cfs_lc_steered"], st["cases"],
                         paper["fsm_lc_steered"]))
        if rows:
            L.append("| compared with the paper | fsmh | paper (75,600 cases) | ratio of rates |")
            L.append("|---|---:|---:|---:|")
            for name, k, n, p in rows:
                L.append("| %s | %d (%s) | %d (%s) | %s |" % (name, k, pct(k, n), p, pct(p, pcases),
                                                             "—" if not p else "%.2f" % ((k / n) / (p / pcases))))
            L.append("")
            L.append("FSM-LC's `steered` counts every lateral command, including PFS-LC's pre-emptive lane change; "
                     "its CFS-LC-triggered (evasive) steering is the closer match to the paper's count.\n")

    L.append("## Impact speed\n")
    L.append("| model | crashes | median (m/s) | paper median | Q1 | Q3 | mean |")
    L.append("|---|---:|---:|---:|---:|---:|---:|")
    pm = paper.get("median_impact_speed", {})
    for m in models:
        q = stats["impact"].get(m)
        if q is None:
            L.append("| %s | 0 | — | %s | — | — | — |" % (LABEL[m], f2(pm.get(m), 1)))
        else:
            L.append("| %s | %d | %.2f | %s | %.2f | %.2f | %.2f |" % (LABEL[m], q["n"], q["median"],
                                                                      f2(pm.get(m), 1), q["q1"], q["q3"], q["mean"]))
    L.append("")
    L.append(md_figure(3, FIG_FILES["impact"], "Impact speed distribution.", captions["impact"]))

    L.append("## TTC at FSM-H's brake-to-steer switch\n")
    pst = paper.get("switch_ttc", {})
    L.append("| | switches | median (s) | mean | Q1 | Q3 | min | max |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|")
    q = stats["switch"].get("fsm-h")
    if q is not None:
        L.append("| FSM-H, fsmh | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |" % (
            q["n"], q["median"], q["mean"], q["q1"], q["q3"], q["min"], q["max"]))
    else:
        L.append("| FSM-H, fsmh | 0 | — | — | — | — | — | — |")
    if pst:
        L.append("| FSM-H, paper | — | %s | %s | %s | %s | — | — |" % (
            f2(pst.get("median")), f2(pst.get("mean")), f2(pst.get("q1")), f2(pst.get("q3"))))
    q = stats["switch"].get("fsm-lc")
    if q is not None:
        L.append("| FSM-LC steering start (for reference) | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |" % (
            q["n"], q["median"], q["mean"], q["q1"], q["q3"], q["min"], q["max"]))
    L.append("")
    L.append(md_figure(4, FIG_FILES["switch"], "TTC at the brake-to-steer switch.", captions["switch"]))

    L.append("## The illustrative hard cut-in\n")
    ci = case_info
    L.append("Ego %.0f km/h, cut-in %.0f km/h, initial bumper gap %.0f m, cut-in lateral speed %.2f m/s. The paper: "
             "FSM collides; FSM-LC avoids (3 then 5 m/s²); FSM-H avoids, braking at -4 m/s² first, then CFS-LC "
             "fires and braking is reset in favour of steering.\n" % (ci["ego"], ci["cutin"], ci["dist"], ci["lat"]))
    L.append("| model | outcome | reaction (t, s) | switch / steering (t, s) | TTC there (s) | min a_x (m/s²) | "
             "max abs a_y (m/s²) | min lateral gap side by side (m) |")
    L.append("|---|---|---:|---:|---:|---:|---:|---:|")
    for m in MODELS:
        if m not in traces:
            continue
        t, ev = traces[m], events[m]
        ts = t["time_s"]
        outcome = ("collision at %.2f s, Δu %.2f m/s" % (ts[ev["collision"]], ev["impact_du"])
                   if ev["collision"] is not None else "no collision")
        L.append("| %s | %s | %s | %s | %s | %.2f | %.2f | %s |" % (
            LABEL[m], outcome, f2(ts[ev["react"]] if ev["react"] is not None else None),
            f2(ts[ev["switch"]] if ev["switch"] is not None else None), f2(ev.get("switch_ttc")),
            ev["min_ax"], ev["max_abs_ay"],
            "—" if ev["collision"] is not None or ev["side_gap"] is None else "%.2f" % ev["side_gap"]))
    L.append("")
    L.append(md_figure(1, FIG_FILES["timeseries"], "The illustrative case over time.", captions["timeseries"]))
    L.append(md_figure("1b", FIG_FILES["trajectories"], "The illustrative case in the plane.",
                       captions["trajectories"]))

    L.append("## Where the crashes are\n")
    L.append(md_figure(2, FIG_FILES["density"], "Collision density over initial gap and relative speed.",
                       captions["density"]))
    L.append(md_figure(5, FIG_FILES["preventability"], "Preventability map.", captions["preventability"]))
    pv = stats.get("preventability")
    if pv:
        L.append(pv + "\n")

    L.extend(md_against_paper(s, stats))
    L.append("## Notes\n")
    if notes:
        for n in notes:
            L.append("- " + n)
    else:
        L.append("- Every model crashed at least once and every figure has data.")
    L.append("- Figures are PNG at %d dpi, drawn with matplotlib (Agg) from cases.csv, summary.json and the traces "
             "above; quantiles by linear interpolation, as fsmh-sim computes them." % DPI)
    L.append("")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(L))


# --------------------------------------------------------------------------------------------


def build(args, staging, summary, data):

    # Traces of the illustrative case: given, or made here with fsmh-sim.
    traces, sim_cmds = {}, []
    if args.trace:
        for spec in args.trace:
            if "=" not in spec:
                raise UsageError("--trace takes MODEL=CSV, not '%s'" % spec)
            m, p = spec.split("=", 1)
            if m not in MODELS:
                raise UsageError("--trace model must be fsm, fsm-lc or fsm-h, not '%s'" % m)
            if not os.path.isfile(p):
                raise ReportError("trace %s does not exist" % p)
            traces[m] = load_trace(p, m)
    else:
        sim = find_sim(args.sim)
        tdir = os.path.join(staging, ".traces")
        os.mkdir(tdir)
        for m in MODELS:
            p = os.path.join(tdir, "illustrative_%s.csv" % m)
            sim_cmds.append(run_case(sim, m, p, summary))
            traces[m] = load_trace(p, m)
    events = {m: trace_events(traces[m]) for m in traces}
    first = next(m for m in MODELS if m in traces)
    case_info = infer_case(traces[first], events[first])

    os.environ["MPLBACKEND"] = "Agg"
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    plt.rcParams.update({"font.size": 9, "axes.titlesize": 10, "figure.dpi": DPI})

    run = sweep_description(summary)
    mlist = ", ".join(LABEL[m] for m in models_run(summary))
    case_txt = ("ego %.0f km/h, cut-in %.0f km/h, gap %.0f m, lateral %.2f m/s" %
                (case_info["ego"], case_info["cutin"], case_info["dist"], case_info["lat"]))
    case_src = ("fsmh-sim case for FSM, FSM-LC and FSM-H with param set %s, dt %s s%s%s (the sweep's settings)" %
                (summary["param_set"], fmt_num(summary["dt_s"]),
                 ", lateral actuation %s" % summary["lat_actuation"] if "lat_actuation" in summary else "",
                 ", lateral completion %s" % summary["lat_completion"] if "lat_completion" in summary else "")
                if sim_cmds else "traces given with --trace")
    captions = {
        "timeseries": "Illustrative hard cut-in (%s): %s. Columns: models; rows: longitudinal and lateral "
                      "acceleration (applied; commanded dashed where it differs), the model's two fuzzy metrics "
                      "(FSM: PFS, CFS; FSM-LC: PFS-LC, CFS-LC; FSM-H: PFS, CFS-LC) and the phase. Vertical lines: "
                      "cut-in start, risk perceived, steering start / brake-to-steer switch, collision (first "
                      "overlap). Sweep for context: %s." % (case_txt, case_src, run),
        "trajectories": "Illustrative hard cut-in (%s): %s. Ego (model colour) and cut-in (red) drawn as 4.3 m x "
                        "1.9 m rectangles at the labelled instants, centre paths as lines (up to the collision for "
                        "a crash; the hatched rectangle and the star mark it); lane lines 3.5 m apart. The y axis "
                        "is stretched 3x relative to x; both axes are in metres. Sweep for context: %s." %
                        (case_txt, case_src, run),
        "density": "Gaussian kernel density (scipy.stats.gaussian_kde, Scott's bandwidth, reflected at the grid's "
                   "edges) of the crashing cases over initial bumper gap (m) and relative speed u_ego − u_cut-in "
                   "(km/h), scaled by the number of crashes (crashes per m per km/h; one colour scale), one panel "
                   "per model; green dots: the crashing cases; white contours at 10/25/50/75 %% of the maximum. "
                   "The grid's cases are not uniform over this plane (relative speeds come in 10 km/h steps and "
                   "high ego speeds have more cases). Sweep: %s; models %s." % (run, mlist),
        "impact": "Impact speed (relative speed Δu at the first overlap, m/s) of the crashing cases: Gaussian "
                  "KDE (top) and empirical cumulative distribution (bottom) per model, FSM-H and FSM-LC solid, FSM "
                  "dashed for reference; vertical lines: medians, dotted: the paper's medians (FSM-H 16.1, FSM-LC "
                  "18.1 m/s). FSM-LC never brakes, so its impact speeds are the initial relative speeds, which "
                  "come in 10 km/h (2.78 m/s) steps: the steps of its cumulative curve. Sweep: %s; models %s." %
                  (run, mlist),
        "switch": "TTC (bumper gap / Δu, s) at FSM-H's first evasive tick, i.e. at its brake-to-steer switch, over "
                  "every FSM-H case that steered: histogram (0.05 s bins), fsmh median (solid) and the paper's "
                  "median 3.08 s (dashed); bars at the top: Q1–Q3 of fsmh and of the paper (2.50–3.72 s). A "
                  "negative TTC means the bumper gap is already negative (the cut-in is partly alongside) when "
                  "steering starts. Sweep: %s." % run,
        "preventability": "Crash rate (%% of the cell's cases) per (ego speed, cut-in speed) pair, one panel per "
                          "model, one colour scale; each cell pools the grid's initial gaps and lateral speeds for "
                          "that pair; grey cells have no cases (the paper grid has only cut-in speeds below the "
                          "ego speed). Sweep: %s; models %s." % (run, mlist),
        "table": "Crashes by ego speed (bars: fsmh, solid; the paper's Table II, hatched; %s) with fsmh / paper "
                 "above each pair. Sweep: %s; models %s." %
                 ("counts" if paper_full_grid(summary) else
                  "as rates per case since this sweep is not the full paper grid", run, mlist),
    }
    notes = []
    stats = {"impact": {}, "switch": {}}
    for m in models_run(summary):
        d = data[m]
        stats["impact"][m] = quantiles(d["impact_speed_rel"][d["crash"]])
        if m != "fsm":
            stats["switch"][m] = quantiles(d["switch_ttc"])
    if "paper" not in summary:
        notes.append("summary.json has no 'paper' block: no comparison with the paper.")

    fig_timeseries(plt, traces, events, os.path.join(staging, FIG_FILES["timeseries"]), captions["timeseries"])
    fig_trajectories(plt, traces, events, os.path.join(staging, FIG_FILES["trajectories"]), captions["trajectories"])
    fig_density(plt, summary, data, os.path.join(staging, FIG_FILES["density"]), captions["density"], notes)
    fig_impact(plt, summary, data, os.path.join(staging, FIG_FILES["impact"]), captions["impact"], notes)
    fig_switch(plt, summary, data, os.path.join(staging, FIG_FILES["switch"]), captions["switch"], notes)
    rates, counts, egos, cuts = fig_preventability(plt, summary, data, os.path.join(staging,
                                                   FIG_FILES["preventability"]), captions["preventability"])
    fig_crash_table(plt, summary, os.path.join(staging, FIG_FILES["table"]), captions["table"])

    # A sentence on the preventability map: the worst cell per model.
    parts = []
    for m in models_run(summary):
        r = rates[m]
        if np.any(np.isfinite(r)) and np.nanmax(r) > 0:
            i, j = np.unravel_index(np.nanargmax(r), r.shape)
            zero = int(np.sum((counts[m] > 0) & (r == 0)))
            parts.append("%s worst cell ego %g / cut-in %g km/h at %.1f %% (%d of %d cells crash-free)" %
                         (LABEL[m], egos[i], cuts[j], r[i, j], zero, int(np.sum(counts[m] > 0))))
        else:
            parts.append("%s: no crash in any cell" % LABEL[m])
    stats["preventability"] = "Highest crash rates: " + "; ".join(parts) + "."

    for m in models_run(summary):
        if summary["models"][m]["crashes"] == 0:
            notes.append("%s has no crashes in this sweep: its collision-density panel (Figure 2) is empty, it has "
                         "no impact speeds (Figure 3) and its preventability map (Figure 5) is all 0." % LABEL[m])
    notes = list(dict.fromkeys(notes))
    write_markdown(os.path.join(staging, "report.md"), summary, data, traces, events, case_info, sim_cmds, captions,
                   stats, notes)
    shutil.rmtree(os.path.join(staging, ".traces"), ignore_errors=True)


def publish(staging, final, sweep_dir):
    old = os.path.join(sweep_dir, ".report.old.%d" % os.getpid())
    moved = False
    if os.path.lexists(final):
        os.rename(final, old)
        moved = True
    try:
        os.rename(staging, final)
    except OSError:
        if moved:
            os.rename(old, final)
        raise
    if moved:
        if os.path.isdir(old) and not os.path.islink(old):
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.remove(old)


def main(argv):
    warnings.simplefilter("ignore")
    logging.getLogger("matplotlib").setLevel(logging.ERROR)
    ap = Parser(prog=PROG, description="Figures and report.md from an fsmh-sim sweep directory (writes DIR/report/).")
    ap.add_argument("dir", metavar="DIR", help="sweep directory with cases.csv and summary.json")
    ap.add_argument("--sim", metavar="FSMH_SIM", help="fsmh-sim to run the illustrative case with "
                    "(default: the one next to this script, else fsmh-sim on PATH)")
    ap.add_argument("--trace", metavar="MODEL=CSV", action="append",
                    help="use this `fsmh-sim case --trace` CSV for MODEL instead of running fsmh-sim (repeatable)")
    ap.add_argument("--quiet", action="store_true", help="print nothing on success")
    staging = None
    try:
        args = ap.parse_args(argv)
        sweep_dir = args.dir.rstrip("/") or "/"
        args.dir = sweep_dir
        if not os.path.exists(sweep_dir):
            raise ReportError("no sweep directory %s" % sweep_dir)
        if not os.path.isdir(sweep_dir):
            raise ReportError("%s is not a directory" % sweep_dir)
        # Validate the inputs before creating anything.
        summary = load_summary(sweep_dir)
        data = load_cases(sweep_dir, summary)
        staging = os.path.join(sweep_dir, ".report.tmp.%d" % os.getpid())
        if os.path.lexists(staging):
            shutil.rmtree(staging)
        try:
            os.mkdir(staging)
        except OSError as e:
            staging = None
            raise ReportError("cannot create the report in %s: %s" % (sweep_dir, e.strerror or e))
        build(args, staging, summary, data)
        final = os.path.join(sweep_dir, "report")
        publish(staging, final, sweep_dir)
        staging = None
        if not args.quiet:
            print("%s: wrote %s (report.md and %d figures)" % (PROG, final, len(FIG_FILES)))
        return 0
    except UsageError as e:
        sys.stderr.write("%s: %s\n" % (PROG, e))
        return 2
    except ReportError as e:
        sys.stderr.write("%s: %s\n" % (PROG, e))
        return 1
    except OSError as e:
        sys.stderr.write("%s: %s%s\n" % (PROG, e.strerror or e, (": " + e.filename) if e.filename else ""))
        return 1
    except KeyboardInterrupt:
        sys.stderr.write("%s: interrupted\n" % PROG)
        return 130
    except SystemExit as e:
        if e.code not in (0, None):
            sys.stderr.write("%s: terminated\n" % PROG)
        return e.code if isinstance(e.code, int) else 1
    except Exception as e:  # a bug: still one line, and no partial report
        sys.stderr.write("%s: internal error: %s: %s\n" % (PROG, type(e).__name__, str(e).replace("\n", " ")))
        return 1
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)


def _on_term(signum, frame):
    raise SystemExit(128 + signum)


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, _on_term)
    sys.exit(main(sys.argv[1:]))
