"""Loading and validating a sweep directory (cases.csv, summary.json) and fsmh-sim case traces.

Every problem raises ReportError with a one-line message that names the file (and line) at fault.
"""

import csv
import json
import math
import os

from .common import name_list, scenario_of
from .errors import ReportError
from .scenarios import CUT_IN_FAMILY, MODELS, OCCUPANCY_GROUPS, OCCUPANTS, PHASES, SCENARIO_NAMES, SCENARIOS, TRACE_COLUMNS

BOOL_COLUMNS = ["crash", "steered", "pfs_only", "cfs_lc_steered"]
OUTCOME_NUMERIC = ["impact_speed_rel", "react_step", "switch_ttc", "min_ttc"]


class Sweep:
    """One validated sweep directory: summary.json, cases.csv by model, and its scenario."""

    def __init__(self, directory, summary, data):
        self.dir = directory
        self.summary = summary
        self.data = data
        self.scenario = SCENARIOS[scenario_of(summary)]
        self.models = [m for m in MODELS if m in summary["models"]]


def load_sweep(sweep_dir):
    if not os.path.exists(sweep_dir):
        raise ReportError("no sweep directory %s" % sweep_dir)
    if not os.path.isdir(sweep_dir):
        raise ReportError("%s is not a directory" % sweep_dir)
    summary = load_summary(sweep_dir)
    return Sweep(sweep_dir, summary, load_cases(sweep_dir, summary))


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

    if "scenario" in s:
        sc = need(s, "scenario", str, "")
        if sc not in SCENARIOS:
            raise ReportError("%s: unknown scenario '%s' (fsmh-sim writes %s)" % (path, sc, ", ".join(SCENARIO_NAMES)))
    scenario = SCENARIOS[scenario_of(s)]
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
        others = [k for k in ("by_ego_kmh", "by_velocity_kmh") if k != scenario.by_key and k in st]
        if scenario.by_key not in st and others:
            raise ReportError("%s: 'scenario' is %s but models.%s has '%s' (the other scenarios' key): not one "
                              "sweep's summary" % (path, scenario.name, m, others[0]))
        by = need(st, scenario.by_key, list, "models.%s." % m)
        for e in by:
            if not isinstance(e, dict) or not all(isinstance(e.get(k), (int, float)) for k in
                                                  (scenario.by_speed_key, "cases", "crashes")):
                raise ReportError("%s: models.%s.%s has a malformed entry" % (path, m, scenario.by_key))
    if scenario.name == "cut-in-occupied":
        check_occupancy_summary(path, s)
    if "paper" in s:
        p = s["paper"]
        ok = (isinstance(p, dict) and isinstance(p.get("crashes_by_ego_kmh"), dict)
              and isinstance(p.get("columns"), list) and isinstance(p.get("totals"), list)
              and len(p["totals"]) == len(p["columns"])
              and all(isinstance(v, list) and len(v) == len(p["columns"]) for v in p["crashes_by_ego_kmh"].values()))
        if not ok:
            raise ReportError("%s: 'paper' is malformed" % path)
    return s


def check_occupancy_summary(path, s):
    """summary.json 'occupancy' of an occupied cut-in: one entry per setting, crashes per model of the sweep."""
    occ = s.get("occupancy")
    if not isinstance(occ, list) or not occ:
        raise ReportError("%s lacks 'occupancy' (an occupied cut-in's crashes per occupancy setting)" % path)
    for e in occ:
        ok = (isinstance(e, dict) and all(isinstance(e.get(k), (int, float)) and not isinstance(e.get(k), bool)
                                          for k in ("occupied_lanes", "occupant_dx", "occupant_dv", "cases"))
              and e["occupied_lanes"] in OCCUPANCY_GROUPS
              and all(isinstance(e.get(k), dict) and set(e[k]) == set(s["models"])
                      and all(isinstance(v, int) and not isinstance(v, bool) for v in e[k].values())
                      for k in ("crashes", "crashes_with_occupant")))
        if not ok:
            raise ReportError("%s: 'occupancy' has a malformed entry" % path)


def occupancy_key(lanes, dx, dv):
    """An occupancy setting as summary.json and the report key it: (lanes, dx m, dv km/h); (0, 0, 0) when free."""
    lanes = int(lanes)
    return (0, 0.0, 0.0) if lanes == 0 else (lanes, float(dx), float(dv))


def check_occupancy_cases(path, summary, data):
    """summary.json's crashes per occupancy setting must be cases.csv's (else they are not the same sweep)."""
    import numpy as np
    for m, d in data.items():
        bad = ~np.isin(d["occupied_lanes"], list(OCCUPANCY_GROUPS))
        if np.any(bad):
            raise ReportError("%s: %s has occupied_lanes %g (0, 1 or 2 expected)" %
                              (path, m, d["occupied_lanes"][np.flatnonzero(bad)[0]]))
    for e in summary["occupancy"]:
        key = occupancy_key(e["occupied_lanes"], e["occupant_dx"], e["occupant_dv"])
        for m, d in data.items():
            sel = setting_mask(d, key)
            n, k = int(np.sum(sel)), int(np.sum(d["crash"][sel]))
            w = int(np.sum(np.isin(d["crash_with"][sel], OCCUPANTS)))
            if (n, k, w) != (e["cases"], e["crashes"][m], e["crashes_with_occupant"][m]):
                raise ReportError("cases.csv and summary.json disagree for %s at occupancy %s (cases, crashes, with an "
                                  "occupant: %d, %d, %d vs %d, %d, %d): not the same sweep" %
                                  (m, key, n, k, w, e["cases"], e["crashes"][m], e["crashes_with_occupant"][m]))
    listed = {occupancy_key(e["occupied_lanes"], e["occupant_dx"], e["occupant_dv"]) for e in summary["occupancy"]}
    for m, d in data.items():
        settings = np.unique(np.stack([d["occupied_lanes"], d["occupant_dx"], d["occupant_dv"]], axis=1), axis=0)
        for lanes, dx, dv in settings:
            if occupancy_key(lanes, dx, dv) not in listed:
                raise ReportError("%s has occupancy %s, which summary.json's 'occupancy' lacks: not the same sweep" %
                                  (path, occupancy_key(lanes, dx, dv)))


def setting_mask(d, key):
    """The cases of one model's data at an occupancy setting (a free road: dx and dv do not matter)."""
    lanes, dx, dv = key
    if lanes == 0:
        return d["occupied_lanes"] == 0
    return (d["occupied_lanes"] == lanes) & (d["occupant_dx"] == dx) & (d["occupant_dv"] == dv)


def header_scenarios(header):
    """The scenarios whose grid columns are all in a cases.csv header, the most specific only.

    The occupied cut-in's columns include the cut-in's: a header with all of them is an occupied cut-in's,
    not both scenarios'.
    """
    found = [n for n in SCENARIO_NAMES if all(c in header for c in SCENARIOS[n].grid_columns)]
    return [n for n in found if not any(o != n and set(SCENARIOS[n].grid_columns) < set(SCENARIOS[o].grid_columns)
                                        for o in found)]


def read_csv_columns(path, name, required, want, check_header=None, check_row=None, hint=""):
    """The wanted columns of a CSV file as lists of strings, after checking its header and every row's width.

    name is how messages call the file ("PATH" or "trace PATH"); check_header(header) and check_row(row,
    line) may raise ReportError for what only the caller knows.
    """
    cols = {c: [] for c in want}
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise ReportError("%s is empty" % name)
            if check_header:
                check_header(header)
            missing = [c for c in required if c not in header]
            if missing:
                raise ReportError("%s lacks column%s %s%s" % (name, "s" if len(missing) > 1 else "",
                                                              name_list(missing), hint))
            index = {c: header.index(c) for c in want}
            nfields = len(header)
            for row in reader:
                if check_row:
                    check_row(row, reader.line_num)
                if len(row) != nfields:
                    raise ReportError("%s line %d has %d fields, the header %d" %
                                      (name, reader.line_num, len(row), nfields))
                for c in want:
                    cols[c].append(row[index[c]])
    except csv.Error as e:
        raise ReportError("%s is not valid CSV: %s" % (name, e))
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError("cannot read %s: %s" % (name, e))
    return cols


def read_cases_columns(path, scenario, want):
    """cases.csv's wanted columns; a header or a row of another scenario is "not the same sweep"."""
    def check_header(header):
        found = header_scenarios(header)
        if len(found) > 1:
            raise ReportError("%s has the grid columns of %s: one directory, one scenario" %
                              (path, " and ".join(found)))
        if found and found[0] != scenario.name:
            raise ReportError("%s holds a %s sweep (columns %s), summary.json a %s sweep: not the same sweep" %
                              (path, found[0], ", ".join(SCENARIOS[found[0]].grid_columns), scenario.name))

    def check_row(row, line):
        if row and row[0] == "model":
            raise ReportError("%s line %d is a second header: two sweeps' cases.csv joined into one" % (path, line))

    return read_csv_columns(path, path, scenario.required_columns(), want, check_header, check_row)


def load_cases(sweep_dir, summary):
    import numpy as np
    path = os.path.join(sweep_dir, "cases.csv")
    if not os.path.isfile(path):
        raise ReportError("no cases.csv in %s (write it with: fsmh-sim sweep --out %s)" % (sweep_dir, sweep_dir))
    sc = SCENARIOS[scenario_of(summary)]
    numeric = sc.grid_columns + OUTCOME_NUMERIC + sc.extra_numeric
    bools = BOOL_COLUMNS + sc.extra_bool
    strings = ["crash_with"] if sc.crash_with_values else []
    cols = read_cases_columns(path, sc, ["model"] + numeric + bools + strings)
    n = len(cols["model"])
    if n == 0:
        raise ReportError("%s has no cases" % path)

    def line_of(i):
        return i + 2  # header is line 1 (cases.csv has no quoted newlines)

    for i, m in enumerate(cols["model"]):
        if m not in MODELS:
            raise ReportError("%s line %d: unknown model '%s'" % (path, line_of(i), m))
    arrays = {"model": np.array(cols["model"])}
    for c in numeric:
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
        if c in sc.grid_columns and not np.all(np.isfinite(a)):
            i = int(np.flatnonzero(~np.isfinite(a))[0])
            raise ReportError("%s line %d: %s is blank or not finite" % (path, line_of(i), c))
        arrays[c] = a
    for c in bools:
        a = np.full(n, np.nan)
        raw = cols[c]
        required = c == "crash" or c in sc.extra_bool
        for i, v in enumerate(raw):
            if v == "True":
                a[i] = 1.0
            elif v == "False":
                a[i] = 0.0
            elif v != "" or required:
                raise ReportError("%s line %d: %s must be True or False%s, not '%s'" %
                                  (path, line_of(i), c, "" if required else " or blank", v))
        arrays[c] = a
    for c in strings:
        a = np.array(cols[c])
        for i, v in enumerate(cols[c]):
            crashed = arrays["crash"][i] == 1.0
            if crashed and v not in sc.crash_with_values:
                raise ReportError("%s line %d: a crash with crash_with '%s' (%s expected)" %
                                  (path, line_of(i), v, " or ".join(sc.crash_with_values)))
            if not crashed and v != "":
                raise ReportError("%s line %d: crash_with '%s' without a crash" % (path, line_of(i), v))
        arrays[c] = a

    data = {}
    for m in MODELS:
        sel = arrays["model"] == m
        if not np.any(sel):
            continue
        d = {c: arrays[c][sel] for c in numeric + bools + strings}
        d["crash"] = d["crash"] == 1.0
        for c in sc.extra_bool:
            d[c] = d[c] == 1.0
        if sc.name in CUT_IN_FAMILY:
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
    if sc.name == "cut-in-occupied":
        check_occupancy_cases(path, summary, data)
    return data


def load_trace(path, model):
    import numpy as np
    raw = read_csv_columns(path, "trace %s" % path, TRACE_COLUMNS, TRACE_COLUMNS,
                           hint=" (is it an fsmh-sim case --trace file?)")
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
