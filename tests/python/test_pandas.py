"""pandas (optional at run time; Debian python3-pandas, which scripts/setup.sh installs): a
DataFrame in gives a DataFrame out with the columns and values of the dict of arrays, and the
README's example (a crash table by ego speed) runs and counts what the arrays count."""

import numpy as np
import pandas as pd

import fsmh
from conftest import assert_columns_equal_csv, run_sim


def test_frame_in_frame_out_equals_the_arrays():
    grid = fsmh.paper_grid()[::307]
    df_cases = pd.DataFrame(grid)
    df_cases["comment"] = "ignored"
    df = fsmh.sweep(df_cases, threads=2)
    arrays = fsmh.sweep(grid, threads=2)
    assert isinstance(df, pd.DataFrame) and isinstance(arrays, dict)
    assert list(df.columns) == list(arrays)
    for k, v in arrays.items():
        assert df[k].dtype == v.dtype or (v.dtype.kind == "U" and df[k].dtype == object), k
        np.testing.assert_array_equal(df[k].to_numpy(), v)
    assert isinstance(fsmh.sweep(grid[:10], frame=True), pd.DataFrame)
    assert isinstance(fsmh.sweep(df_cases[:10], frame=False), dict)


def test_frame_equals_the_clis_cases_csv(fsmh_sim, tmp_path):
    run_sim(fsmh_sim, "sweep", "--grid", "paper", "--every", 401, "--out", tmp_path, "--quiet")
    df = fsmh.sweep(pd.DataFrame(fsmh.paper_grid()[::401]))
    assert_columns_equal_csv({k: df[k].to_numpy() for k in df.columns}, str(tmp_path / "cases.csv"), "DataFrame")


def test_readme_example_crash_table():
    # the README's five lines, on every 25th case (the README runs the full grid)
    df = fsmh.sweep(pd.DataFrame(fsmh.paper_grid(seed=157)[::25]), threads=2)
    table = df.pivot_table(index="ego_kmh", columns="model", values="crash", aggfunc="sum")
    table = table[["fsm", "fsm-lc", "fsm-h"]]
    assert list(table.index) == [70.0, 80.0, 90.0, 100.0, 110.0, 120.0, 130.0]
    arrays = {k: df[k].to_numpy() for k in ("model", "ego_kmh", "crash")}
    for model in ("fsm", "fsm-lc", "fsm-h"):
        for ego in table.index:
            want = np.sum(arrays["crash"][(arrays["model"] == model) & (arrays["ego_kmh"] == ego)])
            assert table.loc[ego, model] == want
    assert table["fsm"].sum() > table["fsm-h"].sum() > 0


def test_case_as_frames():
    trace, outcome = fsmh.case(ego_kmh=100, cutin_kmh=60, long_dist=40, lat_vel=1, model="fsm-h", outcome=True,
                               frame=True)
    assert isinstance(trace, pd.DataFrame) and isinstance(outcome, pd.DataFrame)
    assert len(outcome) == 1 and outcome["model"][0] == "fsm-h"
    assert trace["phase"].isin(["nominal", "perceiving", "braking", "lane_check", "evasive"]).all()
