"""The paper's illustrative hard cut-in: running `fsmh-sim case --trace` and reading what happened."""

import os
import shutil
import subprocess

from .common import fmt_num
from .errors import ReportError, UsageError
from .inputs import load_trace
from .scenarios import FSM_FAMILY, ILLUSTRATIVE, VEH_LENGTH_M, VEH_WIDTH_M


def find_sim(explicit):
    if explicit:
        if not (os.path.isfile(explicit) and os.access(explicit, os.X_OK)):
            raise ReportError("--sim %s is not an executable file" % explicit)
        return explicit
    # The fsmh-report entry script sits next to fsmh-sim in the build tree, this package beside it.
    here = os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))), "fsmh-sim")
    if os.path.isfile(here) and os.access(here, os.X_OK):
        return here
    found = shutil.which("fsmh-sim")
    if found:
        return found
    raise ReportError("no fsmh-sim next to this script nor on PATH to run the illustrative case "
                      "(give --sim PATH or --trace MODEL=CSV)")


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


def parse_trace_specs(specs):
    """--trace MODEL=CSV options as {model: path}, checked (a bad spec is a usage error)."""
    out = {}
    for spec in specs or []:
        if "=" not in spec:
            raise UsageError("--trace takes MODEL=CSV, not '%s'" % spec)
        m, p = spec.split("=", 1)
        if m not in FSM_FAMILY:
            raise UsageError("--trace model must be fsm, fsm-lc or fsm-h, not '%s'" % m)
        out[m] = p
    return out


def get_traces(trace_specs, sim_path, staging, summary):
    """The illustrative case's traces: given with --trace, or run here with fsmh-sim into staging/.traces.

    Returns (traces, the fsmh-sim commands run).
    """
    traces, sim_cmds = {}, []
    if trace_specs:
        for m, p in parse_trace_specs(trace_specs).items():
            if not os.path.isfile(p):
                raise ReportError("trace %s does not exist" % p)
            traces[m] = load_trace(p, m)
    else:
        sim = find_sim(sim_path)
        tdir = os.path.join(staging, ".traces")
        os.mkdir(tdir)
        for m in FSM_FAMILY:
            p = os.path.join(tdir, "illustrative_%s.csv" % m)
            sim_cmds.append(run_case(sim, m, p, summary))
            traces[m] = load_trace(p, m)
    return traces, sim_cmds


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


def case_text(case_info):
    return ("ego %.0f km/h, cut-in %.0f km/h, gap %.0f m, lateral %.2f m/s" %
            (case_info["ego"], case_info["cutin"], case_info["dist"], case_info["lat"]))


def case_source(summary, sim_cmds):
    if not sim_cmds:
        return "traces given with --trace"
    return ("fsmh-sim case for FSM, FSM-LC and FSM-H with param set %s, dt %s s%s%s (the sweep's settings)" %
            (summary["param_set"], fmt_num(summary["dt_s"]),
             ", lateral actuation %s" % summary["lat_actuation"] if "lat_actuation" in summary else "",
             ", lateral completion %s" % summary["lat_completion"] if "lat_completion" in summary else ""))
