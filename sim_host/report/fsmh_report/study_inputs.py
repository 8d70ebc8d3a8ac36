"""Loading and validating a sensitivity study directory (`fsmh-sim sensitivity --out DIR`).

DIR/summary.json ("study": "sensitivity": the varied axes with their values, the models, the base
sensor) and DIR/sensitivity.csv (one row per setting and model). Every problem raises ReportError with
one line naming the file at fault; the CSV's counts are checked against summary.json's results.
"""

import csv
import json
import math
import os

from .errors import ReportError
from .scenarios import MODELS

CSV_FIXED = ["setting"]
CSV_TAIL = ["model", "cases", "crashes", "crash_rate", "steered", "braking_only", "median_impact_speed_rel",
            "median_switch_ttc"]
# The sensor keys that are noise standard deviations (sensor.hpp), for the perception figures.
NOISE_KEYS = ["sigma_x", "sigma_y", "sigma_v", "sigma_vy", "sigma_ego"]


class Axis:
    def __init__(self, name, kind, unit, values):
        self.name = name      # canonical: "tau_check_lane_s" or a sensor key ("latency")
        self.kind = kind      # "parameter" or "sensor"
        self.unit = unit
        self.values = values

    def label(self):
        return "%s (%s)" % (self.name, self.unit) if self.unit and self.unit != "1" else self.name


class Study:
    """One validated study: axes, models, and rows[(setting, model)] -> dict of numbers."""

    def __init__(self, directory, summary, axes, models, rows):
        self.dir = directory
        self.summary = summary
        self.axes = axes
        self.models = models
        self.rows = rows
        self.settings = summary["settings"]

    def values_of(self, setting):
        return tuple(self.rows[(setting, self.models[0])]["values"])

    def setting_at(self, values):
        """The setting whose axis values are `values` (a tuple, one per axis), or None."""
        for s in range(self.settings):
            if self.values_of(s) == tuple(values):
                return s
        return None

    def axis_index(self, name):
        for k, a in enumerate(self.axes):
            if a.name == name:
                return k
        return None


def is_study_dir(d):
    """True when d holds a sensitivity study (its summary.json says so)."""
    path = os.path.join(d, "summary.json")
    if not os.path.isfile(path) or not os.path.isfile(os.path.join(d, "sensitivity.csv")):
        return False
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f).get("study") == "sensitivity"
    except (OSError, ValueError, AttributeError):
        return False


def _number(text, path, line, column, allow_blank):
    if text == "" and allow_blank:
        return None
    try:
        v = float(text)
    except ValueError:
        raise ReportError("%s line %d: %s is not a number ('%s')" % (path, line, column, text))
    if not math.isfinite(v):
        raise ReportError("%s line %d: %s is not finite ('%s')" % (path, line, column, text))
    return v


def load_study(d):
    spath = os.path.join(d, "summary.json")
    cpath = os.path.join(d, "sensitivity.csv")
    try:
        with open(spath, encoding="utf-8") as f:
            s = json.load(f)
    except ValueError as e:
        raise ReportError("%s is not valid JSON (%s)" % (spath, e))
    except OSError as e:
        raise ReportError("cannot read %s: %s" % (spath, e.strerror or e))
    try:
        axes = [Axis(a["name"], a["kind"], a["unit"], [float(v) for v in a["values"]]) for a in s["varied"]]
        models = [m for m in s["models"]]
        settings = int(s["settings"])
        results = s["results"]
    except (KeyError, TypeError, ValueError) as e:
        raise ReportError("%s lacks the study's fields (varied, models, settings, results): %s" % (spath, e))
    if not axes or settings <= 0 or len(results) != settings:
        raise ReportError("%s: %d settings but %d results" % (spath, settings, len(results)))
    unknown = [m for m in models if m not in MODELS]
    if unknown:
        raise ReportError("%s names unknown models: %s" % (spath, ", ".join(unknown)))
    expected = 1
    for a in axes:
        expected *= len(a.values)
    if expected != settings:
        raise ReportError("%s: the axes give %d settings, not %d" % (spath, expected, settings))
    head = CSV_FIXED + [a.name for a in axes] + CSV_TAIL
    rows = {}
    try:
        with open(cpath, encoding="utf-8", newline="") as f:
            reader = csv.reader(f)
            first = next(reader, None)
            if first != head:
                raise ReportError("%s: header %s, expected %s" % (cpath, ",".join(first or []), ",".join(head)))
            for line, r in enumerate(reader, start=2):
                if len(r) != len(head):
                    raise ReportError("%s line %d: %d fields, expected %d" % (cpath, line, len(r), len(head)))
                rec = dict(zip(head, r))
                setting = int(_number(rec["setting"], cpath, line, "setting", False))
                model = rec["model"]
                if model not in models or not (0 <= setting < settings) or (setting, model) in rows:
                    raise ReportError("%s line %d: unexpected setting %d / model %s" % (cpath, line, setting, model))
                out = {"values": [_number(rec[a.name], cpath, line, a.name, False) for a in axes]}
                for k in CSV_TAIL[1:]:
                    out[k] = _number(rec[k], cpath, line, k, k.startswith("median"))
                js = results[setting]["models"][model]
                if int(out["crashes"]) != js["crashes"] or int(out["cases"]) != js["cases"]:
                    raise ReportError("%s line %d: crashes/cases differ from summary.json's setting %d" %
                                      (cpath, line, setting))
                rows[(setting, model)] = out
    except OSError as e:
        raise ReportError("cannot read %s: %s" % (cpath, e.strerror or e))
    if len(rows) != settings * len(models):
        raise ReportError("%s has %d rows, expected %d (settings x models)" % (cpath, len(rows), settings * len(models)))
    ordered = [m for m in MODELS if m in models]
    return Study(d, s, axes, ordered, rows)
