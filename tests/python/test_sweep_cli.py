"""fsmh.sweep() and fsmh.case() against fsmh-sim on the same cases: cases.csv and trace.csv cell
for cell (the module and the command line are two front ends of one simulator; this proves the
module adds nothing and drops nothing: every column, every row, every value)."""

import os

import numpy as np
import pytest

import fsmh
from conftest import assert_columns_equal_csv, read_csv, run_sim, structured

ALL_MODELS = ("fsm", "fsm-lc", "fsm-h", "cc-driver", "rss", "reg157")


def cli_sweep(sim, tmp_path, *args):
    out = tmp_path / "out"
    run_sim(sim, "sweep", "--out", out, "--quiet", "--threads", 2, *args)
    return str(out / "cases.csv")


def test_reduced_paper_grid_every_model(fsmh_sim, tmp_path):
    # every 151st case of the paper grid (501 cases), all six models
    path = cli_sweep(fsmh_sim, tmp_path, "--grid", "paper", "--seed", 157, "--every", 151, "--models", "all")
    cases = fsmh.paper_grid(seed=157)[::151]
    got = fsmh.sweep(cases, models=ALL_MODELS, threads=2)
    rows = assert_columns_equal_csv(got, path, "paper grid / 151")
    assert rows == 6 * 501
    # the sample is not trivial: crashes, steering and blanks all occur
    assert got["crash"].sum() > 100
    assert np.nansum(got["steered"]) > 100
    assert np.isnan(got["impact_speed_ego"]).sum() > 100


def test_paper_grid_seed_is_the_clis(fsmh_sim, tmp_path):
    # another seed: the grid is drawn by the same generator on both sides
    path = cli_sweep(fsmh_sim, tmp_path, "--grid", "paper", "--seed", 2024, "--every", 397, "--models", "fsm-h")
    got = fsmh.sweep(fsmh.paper_grid(seed=2024)[::397], models=["fsm-h"], threads=1)
    assert_columns_equal_csv(got, path, "paper grid seed 2024")


def test_jrc_param_set_and_jrc_high_grid(fsmh_sim, tmp_path):
    path = cli_sweep(fsmh_sim, tmp_path, "--grid", "jrc-high", "--every", 53, "--param-set", "jrc",
                     "--models", "fsm,fsm-lc,rss")
    got = fsmh.sweep(fsmh.grid("jrc-high")[::53], models="fsm,fsm-lc,rss", param_set="jrc", threads=2)
    assert_columns_equal_csv(got, path, "jrc-high / 53, jrc")


def test_options_dt_lateral_completion_and_actuation(fsmh_sim, tmp_path):
    path = cli_sweep(fsmh_sim, tmp_path, "--grid", "paper", "--every", 1009, "--dt", "0.01",
                     "--lat-completion", "reevaluated", "--lat-actuation", "limited", "--models", "fsm-lc,fsm-h")
    got = fsmh.sweep(fsmh.paper_grid()[::1009], models=("fsm-lc", "fsm-h"), dt=0.01, lat_completion="reevaluated",
                     lat_actuation="limited", threads=2)
    assert_columns_equal_csv(got, path, "paper / 1009 at 100 Hz, reevaluated, limited")


def test_exhaustive_path_gives_the_same_columns(fsmh_sim, tmp_path):
    path = cli_sweep(fsmh_sim, tmp_path, "--grid", "paper", "--every", 499, "--exhaustive")
    got = fsmh.sweep(fsmh.paper_grid()[::499], exhaustive=True, threads=2)
    assert_columns_equal_csv(got, path, "paper / 499 exhaustive")


@pytest.mark.parametrize("scenario,every,models", [("cut-out", 23, "fsm,cc-driver,rss,fsm-h"),
                                                    ("car-following", 7, "fsm,cc-driver,rss,reg157")])
def test_other_scenarios(fsmh_sim, tmp_path, scenario, every, models):
    path = cli_sweep(fsmh_sim, tmp_path, "--scenario", scenario, "--grid", "jrc", "--every", every,
                     "--param-set", "jrc", "--models", models)
    got = fsmh.sweep(fsmh.grid("jrc", scenario=scenario)[::every], scenario=scenario, models=models,
                     param_set="jrc", threads=2)
    assert_columns_equal_csv(got, path, scenario)
    assert "crash_with" in got and got["crash_with"].dtype.kind == "U"


def test_case_file_with_extra_columns_as_a_dict(fsmh_sim, tmp_path):
    # a case list given as a CSV to the CLI and as a dict of arrays (plus an ignored column) here
    cases = fsmh.paper_grid(seed=9)[::2011]
    with open(tmp_path / "cases.csv", "w", encoding="utf-8") as f:
        f.write("note,lat_vel,long_dist,cutin_kmh,ego_kmh\n")
        for c in cases:
            f.write("x,%r,%r,%r,%r\n" % (c["lat_vel"], c["long_dist"], c["cutin_kmh"], c["ego_kmh"]))
    path = cli_sweep(fsmh_sim, tmp_path, "--cases", tmp_path / "cases.csv")
    columns = {k: cases[k] for k in cases.dtype.names}
    columns["note"] = np.arange(len(cases))
    got = fsmh.sweep(columns, threads=1)
    assert_columns_equal_csv(got, path, "case file")


def test_case_file_of_the_cut_out_with_initial_distance(fsmh_sim, tmp_path, data_dir):
    # the optional column: the reference's own initial gap, read by both sides
    header, rows = read_csv(os.path.join(data_dir, "jrc_cut_out_sample.csv"))
    idx = {h: k for k, h in enumerate(header)}
    rows = [r for r in rows if r[idx["model"]] == "FSM"][:40]
    with open(tmp_path / "cases.csv", "w", encoding="utf-8") as f:
        f.write("velocity,front_distance,lateral_velocities,initial_distance\n")
        for r in rows:
            f.write(",".join(r[idx[k]] for k in ("velocity", "front_distance", "lateral_velocities",
                                                   "initial_distance")) + "\n")
    path = cli_sweep(fsmh_sim, tmp_path, "--scenario", "cut-out", "--cases", tmp_path / "cases.csv",
                     "--param-set", "jrc", "--models", "fsm")
    cases = structured({k: [float(r[idx[k]]) for r in rows]
                        for k in ("velocity", "front_distance", "lateral_velocities", "initial_distance")})
    got = fsmh.sweep(cases, scenario="cut-out", models=["fsm"], param_set="jrc")
    assert_columns_equal_csv(got, path, "cut-out case file")


def test_threads_do_not_change_results():
    cases = fsmh.paper_grid()[::211]
    one = fsmh.sweep(cases, threads=1)
    many = fsmh.sweep(cases, threads=3)
    assert list(one) == list(many)
    for k in one:
        np.testing.assert_array_equal(one[k], many[k])


@pytest.mark.parametrize("model,values,args", [
    ("fsm-h", dict(ego_kmh=100, cutin_kmh=60, long_dist=40, lat_vel=1), []),
    ("fsm", dict(ego_kmh=130, cutin_kmh=30, long_dist=70, lat_vel=0.8), ["--param-set", "jrc"]),
])
def test_case_trace_equals_the_cli_trace(fsmh_sim, tmp_path, model, values, args):
    trace = tmp_path / "trace.csv"
    run_sim(fsmh_sim, "case", "--ego", values["ego_kmh"], "--cutin", values["cutin_kmh"], "--dist",
            values["long_dist"], "--lat", values["lat_vel"], "--model", model, "--trace", trace, *args)
    param_set = "jrc" if "jrc" in args else "paper"
    got, outcome = fsmh.case(model=model, param_set=param_set, outcome=True, **values)
    n = assert_columns_equal_csv(got, str(trace), "trace of %s" % model)
    assert n > 50
    # the outcome row is that case's cases.csv row
    path = tmp_path / "one.csv"
    with open(path, "w", encoding="utf-8") as f:
        f.write("ego_kmh,cutin_kmh,long_dist,lat_vel\n%(ego_kmh)r,%(cutin_kmh)r,%(long_dist)r,%(lat_vel)r\n" % values)
    cases_csv = cli_sweep(fsmh_sim, tmp_path, "--cases", path, "--models", model, *args)
    assert_columns_equal_csv(outcome, cases_csv, "outcome of %s" % model)


def test_case_of_the_car_following(fsmh_sim, tmp_path):
    trace = tmp_path / "trace.csv"
    run_sim(fsmh_sim, "case", "--scenario", "car-following", "--max-deceleration", 0.6, "--velocity", 90, "--model", "rss",
            "--trace", trace, "--param-set", "jrc")
    got = fsmh.case(scenario="car-following", model="rss", param_set="jrc", max_deceleration=0.6, velocity=90)
    assert_columns_equal_csv(got, str(trace), "car-following trace")


def test_scenarios_are_the_simulators():
    # read from sim_host (a scenario added there is known here): the reference's three first,
    # each with its case columns (docs/reference-simulation.md)
    assert fsmh.SCENARIOS[:3] == ("cut-in", "cut-out", "car-following")
    assert fsmh.case_columns("cut-in") == (("ego_kmh", "cutin_kmh", "long_dist", "lat_vel"), ())
    assert fsmh.case_columns("car-following") == (("max_deceleration", "velocity"), ("initial_distance",))
    for scenario in fsmh.SCENARIOS:
        required, _ = fsmh.case_columns(scenario)
        assert required, scenario
    with pytest.raises(ValueError, match=r"unknown scenario 'cutin' \(cut-in, cut-out, car-following"):
        fsmh.case_columns("cutin")
