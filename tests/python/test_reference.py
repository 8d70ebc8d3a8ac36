"""The public JRC-FSM reference's own results (tests/data, copies of its output; tests/data/README.md)
reproduced through fsmh.sweep(): every model and scenario of the samples, with the `jrc` set at
10 Hz. Expected values are the reference's: discrete columns exact, values within 1e-9 (the
tolerance of tests/sim/test_jrc_scenarios.cpp). In the float32 build a row may be a float edge
(same crash outcome, reaction within three ticks) and at most 1 % of a sample's rows (at least
one) may differ further, as in the C++ parity tests."""

import math
import os

import numpy as np
import pytest

import fsmh
from conftest import read_csv, structured

MODEL = {"FSM": "fsm", "CC_human_driver": "cc-driver", "RSS": "rss", "Reg157": "reg157"}
FLOAT32 = fsmh.SCALAR_BITS == 32
TOL = 2e-3 if FLOAT32 else 1e-9


def load(data_dir, name):
    header, rows = read_csv(os.path.join(data_dir, name))
    return [dict(zip(header, r)) for r in rows]


def compare(ref_rows, got, extra):
    """Rows that disagree (beyond the float32 allowance); also returns the float edges."""
    mismatches, edges = [], 0
    for i, ref in enumerate(ref_rows):
        checks = {
            "crash": bool(got["crash"][i]) == (ref["crash"] == "True"),
            "crash_type": int(got["crash_type"][i]) == int(ref["crash_type"]),
            "crash_step": int(got["crash_step"][i]) == int(ref["crash_step"]),
            "react_step": int(got["react_step"][i]) == int(ref["react_step"]),
            "max_pfs": abs(got["max_pfs"][i] - float(ref["max_pfs"])) <= TOL,
            "max_cfs": abs(got["max_cfs"][i] - float(ref["max_cfs"])) <= TOL,
        }
        for col in ("impact_speed_ego", "impact_speed_rel"):
            if ref[col] == "":
                checks[col] = math.isnan(got[col][i])
            else:
                checks[col] = abs(got[col][i] - float(ref[col])) <= TOL
        for ours, theirs in extra:
            if ref[theirs] == "":
                checks[ours] = bool(math.isnan(got[ours][i])) if got[ours].dtype.kind == "f" else got[ours][i] == ""
            elif got[ours].dtype.kind == "f":
                checks[ours] = abs(got[ours][i] - float(ref[theirs])) <= TOL
            elif got[ours].dtype.kind == "b":
                checks[ours] = bool(got[ours][i]) == (ref[theirs] == "True")
            elif got[ours].dtype.kind in "iu":
                checks[ours] = int(got[ours][i]) == int(ref[theirs])
            else:
                checks[ours] = str(got[ours][i]) == ref[theirs]
        bad = [k for k, ok in checks.items() if not ok]
        if not bad:
            continue
        if FLOAT32 and checks["crash"] and abs(int(got["react_step"][i]) - int(ref["react_step"])) <= 3:
            edges += 1
            continue
        mismatches.append("row %d (%s): %s" % (i, ref.get("case", ref.get("long_dist")), ", ".join(bad)))
    return mismatches, edges


def check_sample(ref_rows, got, extra=()):
    mismatches, edges = compare(ref_rows, got, extra)
    allowed = max(1, len(ref_rows) // 100) if FLOAT32 else 0
    assert len(mismatches) <= allowed, "%d of %d rows differ: %s" % (len(mismatches), len(ref_rows),
                                                                    "; ".join(mismatches[:5]))
    return edges


@pytest.mark.parametrize("model", ["FSM", "CC_human_driver", "RSS", "Reg157"])
def test_high_cut_in_sample(data_dir, model):
    rows = [r for r in load(data_dir, "jrc_reference_sample.csv") if r["model"] == model]
    assert len(rows) == (500 if model == "FSM" else 200)
    cases = structured({k: [float(r[k]) for r in rows] for k in ("ego_kmh", "cutin_kmh", "long_dist", "lat_vel")})
    got = fsmh.sweep(cases, models=[MODEL[model]], param_set="jrc", threads=2)
    check_sample(rows, got, extra=[("min_ttc", "min_ttc")])
    if model == "FSM":
        assert sum(r["crash"] == "True" for r in rows) == 250 and got["crash"].sum() >= 245


@pytest.mark.parametrize("model", ["FSM", "CC_human_driver", "RSS", "Reg157"])
def test_low_cut_in_sample(data_dir, model):
    rows = [r for r in load(data_dir, "jrc_cut_in_low_sample.csv") if r["model"] == model]
    assert len(rows) == 149
    cases = {"ego_kmh": np.array([float(r["ego_speed"]) for r in rows]),
             "cutin_kmh": np.array([float(r["cut_in_speed"]) for r in rows]),
             "long_dist": np.array([float(r["long_dist"]) for r in rows]),
             "lat_vel": np.array([float(r["lat_vel"]) for r in rows])}
    got = fsmh.sweep(cases, models=[MODEL[model]], param_set="jrc", threads=2)
    check_sample(rows, got, extra=[("min_ttc", "min_ttc")])


@pytest.mark.parametrize("model", ["FSM", "CC_human_driver", "RSS"])
def test_cut_out_sample(data_dir, model):
    rows = [r for r in load(data_dir, "jrc_cut_out_sample.csv") if r["model"] == model]
    assert len(rows) == 159
    cases = structured({k: [float(r[k]) for r in rows] for k in ("velocity", "front_distance", "lateral_velocities")})
    got = fsmh.sweep(cases, scenario="cut-out", models=[MODEL[model]], param_set="jrc", threads=2)
    check_sample(rows, got, extra=[("crash_with", "crash_with"), ("crash_front", "Crash_front"),
                                   ("crash_front_step", "crash_front_step"), ("initial_distance", "initial_distance"),
                                   ("first_control_step", "first_control_step"), ("end_step", "end_step"),
                                   ("jrc_pfs", "jrc_PFS"), ("jrc_cfs", "jrc_CFS"), ("min_ttc", "min_ttc")])


@pytest.mark.parametrize("model", ["FSM", "CC_human_driver", "RSS"])
def test_car_following_sample_with_the_references_gap(data_dir, model):
    # the sample's initial_distance given as the optional column: every row exact (the knife edge
    # of docs/reference-simulation.md is the reference's own power function, not in this path)
    rows = [r for r in load(data_dir, "jrc_car_following_sample.csv") if r["model"] == model]
    assert len(rows) == 161
    cases = structured({k: [float(r[k]) for r in rows] for k in ("max_deceleration", "velocity", "initial_distance")})
    got = fsmh.sweep(cases, scenario="car-following", models=[MODEL[model]], param_set="jrc", threads=2)
    check_sample(rows, got, extra=[("end_step", "end_step"), ("speed_difference", "speed_difference"),
                                   ("initial_distance", "initial_distance"), ("min_ttc", "min_ttc")])
