"""The paper's numbers as summary.json stores them (cut-in only) and the crash table by speed."""

from .common import models_run
from .scenarios import PAPER_CASES_BY_EGO, SCENARIOS
from .common import scenario_of


def paper_applies(s):
    """True if summary.json has the paper's numbers and this sweep has at least one of its ego speeds.

    The paper reports 70..130 km/h only: a low-speed cut-in (jrc-low, 20..60 km/h) has nothing to
    compare with.
    """
    p = s.get("paper")
    if not p or scenario_of(s) != "cut-in":
        return False
    keys = set(p["crashes_by_ego_kmh"])
    for st in s["models"].values():
        for e in st["by_ego_kmh"]:
            if speed_key(e["ego_kmh"]) in keys:
                return True
    return False


def speed_key(v):
    return str(int(v)) if float(v).is_integer() else str(v)


def paper_full_grid(s):
    """True if the sweep is the paper's full grid, so its raw counts compare with the paper's."""
    if s.get("grid") != "paper" or s.get("every", 1) != 1 or scenario_of(s) != "cut-in":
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
    row = s["paper"]["crashes_by_ego_kmh"].get(speed_key(ego))
    return None if row is None else row[col]


def crash_table(summary, models=None):
    """Rows of (speed, cases, {model: (fsmh, paper_or_None)}) from summary.json's by-speed counts.

    The speed is the ego speed (cut-in) or the common velocity (cut-out, car-following).
    """
    sc = SCENARIOS[scenario_of(summary)]
    models = models_run(summary) if models is None else models
    by = {m: summary["models"][m][sc.by_key] for m in models}
    speeds = sorted({int(e[sc.by_speed_key]) if float(e[sc.by_speed_key]).is_integer() else e[sc.by_speed_key]
                     for m in models for e in by[m]})
    rows = []
    for v in speeds:
        cases = None
        vals = {}
        for m in models:
            e = [x for x in by[m] if x[sc.by_speed_key] == v]
            if e:
                cases = e[0]["cases"]
                vals[m] = (e[0]["crashes"], paper_crashes(summary, m, v) if sc.name == "cut-in" else None)
        rows.append((v, cases, vals))
    return models, rows
