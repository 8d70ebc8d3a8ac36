"""Bad input raises one clear exception before any work starts, and leaves nothing half done:
the caller's data unchanged, no partial result, no controller stepped or reset."""

import math

import numpy as np
import pytest

import fsmh


def cases(n=20):
    return fsmh.paper_grid()[:n].copy()


@pytest.mark.parametrize("mutate,exc,message", [
    (lambda c: c.pop("lat_vel"), ValueError, r"no column 'lat_vel' \(cut-in needs ego_kmh, cutin_kmh, long_dist, lat_vel"),
    (lambda c: c.__setitem__("ego_kmh", np.where(np.arange(20) == 7, np.nan, c["ego_kmh"])), ValueError,
     r"column 'ego_kmh' row 7 is nan: every case value must be a finite number"),
    (lambda c: c.__setitem__("long_dist", np.full(20, np.inf)), ValueError, r"column 'long_dist' row 0 is inf"),
    (lambda c: c.__setitem__("ego_kmh", np.full(20, -5.0)), ValueError, r"row 0: values out of range"),
    (lambda c: c.__setitem__("lat_vel", np.array(["a"] * 20)), ValueError, r"column 'lat_vel' must be numeric"),
    (lambda c: c.__setitem__("cutin_kmh", c["cutin_kmh"][:5]), ValueError, r"'cutin_kmh' has 5 rows, not 20"),
    (lambda c: c.__setitem__("ego_kmh", c["ego_kmh"].reshape(4, 5)), ValueError, r"'ego_kmh' must be one-dimensional"),
])
def test_bad_case_columns(mutate, exc, message):
    c = {k: np.array(v) for k, v in zip(cases().dtype.names, [cases()[n] for n in cases().dtype.names])}
    mutate(c)
    before = {k: np.array(v, copy=True) for k, v in c.items()}
    with pytest.raises(exc, match="^sweep: (the cases have |column )?" + message):
        fsmh.sweep(c)
    assert set(before) == set(c)
    for k in c:  # the caller's data is untouched
        np.testing.assert_array_equal(before[k], c[k])


@pytest.mark.parametrize("kwargs,exc,message", [
    (dict(models=("fsm", "fsm-x")), ValueError, r"sweep: unknown model 'fsm-x' \(one of fsm, fsm-lc, fsm-h, cc-driver"),
    (dict(models=("fsm", "fsm")), ValueError, r"sweep: models names 'fsm' twice"),
    (dict(models=()), ValueError, r"sweep: models is empty"),
    (dict(models=(1, 2)), TypeError, r"sweep: models must be names"),
    (dict(param_set="papers"), ValueError, r"sweep: param_set must be 'paper' or 'jrc'"),
    (dict(dt=0.03), ValueError, r"sweep: dt must be 1/N seconds"),
    (dict(dt="0.1"), TypeError, r"sweep: dt must be a number"),
    (dict(threads=-1), ValueError, r"sweep: threads must be 0"),
    (dict(threads=1.5), TypeError, r"sweep: threads must be a whole number"),
    (dict(scenario="cut_in"), ValueError, r"sweep: unknown scenario 'cut_in'"),
    (dict(lat_actuation="some"), ValueError, r"sweep: lat_actuation must be"),
    (dict(lat_completion="never"), ValueError, r"sweep: lat_completion must be"),
    (dict(scenario="cut-out"), ValueError, r"sweep: the cases have no column 'velocity', 'front_distance'"),
])
def test_bad_options(kwargs, exc, message):
    c = cases()
    before = c.copy()
    with pytest.raises(exc, match=message):
        fsmh.sweep(c, **kwargs)
    assert c.tobytes() == before.tobytes()


def test_not_a_table():
    with pytest.raises(TypeError, match="sweep: cases must be a numpy structured array, a dict of arrays or a pandas"):
        fsmh.sweep([[70, 10, 20, 1]])
    with pytest.raises(TypeError, match="sweep: cases must be"):
        fsmh.sweep(np.zeros((3, 4)))


def test_case_errors():
    with pytest.raises(TypeError, match="missing the case value"):
        fsmh.case(ego_kmh=100, cutin_kmh=60, long_dist=40)
    with pytest.raises(TypeError, match="unexpected case value.*'ego'"):
        fsmh.case(ego=100, cutin_kmh=60, long_dist=40, lat_vel=1)
    with pytest.raises(ValueError, match="case: column 'lat_vel' row 0 is nan"):
        fsmh.case(ego_kmh=100, cutin_kmh=60, long_dist=40, lat_vel=math.nan)
    with pytest.raises(ValueError, match="case: unknown model"):
        fsmh.case(model="fsmh", ego_kmh=100, cutin_kmh=60, long_dist=40, lat_vel=1)
    with pytest.raises(ValueError, match="grid: --grid for --scenario cut-in must be"):
        fsmh.grid("nope")


def test_step_many_bad_input_steps_nothing():
    n = 4
    bank = fsmh.ControllerArray("fsm", n)
    good = {"ego_speed_mps": np.full(n, 30.0), "ego_accel_mps2": 0.0, "ego_lat_pos_m": 0.0, "ego_lat_speed_mps": 0.0,
            "object_rel_x_m": 10.0, "object_rel_y_m": 0.0, "object_speed_mps": 10.0, "object_lat_speed_mps": 0.0,
            "object_length_m": 4.3, "object_width_m": 1.9}
    first = bank.step_many(good)
    assert np.all(first["why"]["ticks_left"] == 8)  # the first of the 8 ticks of tau
    bad_inputs = [
        (dict(good, ego_speed=1.0), ValueError, "unknown key"),
        ({k: v for k, v in good.items() if k != "ego_accel_mps2"}, ValueError, "missing key.*ego_accel_mps2"),
        (dict(good, ego_speed_mps=np.zeros(3)), ValueError, r"shape \(3,\), not \(4,\)"),
        (dict(good, object_valid=0.5), ValueError, "must hold 0 or 1"),
        (dict(good, objects=np.zeros((n, 8, 7))), ValueError, "either 'objects' or the object_"),
        (np.zeros(n), TypeError, "dtype fsmh.perception_dtype"),
        (fsmh.perception_array(n + 1), ValueError, r"shape \(5,\), not \(4,\)"),
        ([1, 2, 3, 4], TypeError, "perception must be"),
    ]
    for bad, exc, message in bad_inputs:
        with pytest.raises(exc, match=message):
            bank.step_many(bad)
    with pytest.raises(TypeError, match="must have dtype fsmh.command_dtype"):
        bank.step_many(good, out=np.zeros(n))
    with pytest.raises(IndexError, match="index 4 out of range"):
        bank.reset([0, 4])  # index 0 must not have been reset either
    # none of the failed calls stepped or reset anything: this is the second tick of tau
    assert np.all(bank.step_many(good)["why"]["ticks_left"] == 7)
    with pytest.raises(ValueError, match="ControllerArray: parameter b_comf_mps2"):
        fsmh.ControllerArray("fsm", 3, fsmh.params("paper", b_comf_mps2=9.0))
    with pytest.raises(ValueError, match="n must be >= 0"):
        fsmh.ControllerArray("fsm", -1)
