"""The module's controllers against lib's own C++ step, bit for bit: one random stream of
perceptions (the object list, faults, resets) stepped by ControllerArray.step_many, by a loop of
Controller.step and by step_stream (tests/python/step_stream.cpp: fsmh::step in a plain C++
program, no pybind11) gives the same command in every field and every bit, for every model and
both named parameter sets. The expected side is the library itself, not the binding: this proves
the binding converts nothing (no rounding, no dropped field, no lost state between calls)."""

import os
import subprocess

import numpy as np
import pytest

import fsmh

N = 48        # instances stepped side by side
TICKS = 90    # ticks per stream
LOOPED = 6    # of which the first LOOPED are also stepped one by one through Controller.step


def leaves(dtype, prefix=()):
    """Every non-reserved leaf field of a structured dtype, as a path tuple."""
    out = []
    for name in dtype.names:
        sub = dtype.fields[name][0]
        if name.startswith("reserved"):
            continue
        out += leaves(sub, prefix + (name,)) if sub.names else [prefix + (name,)]
    return out


def at(record_or_array, path):
    v = record_or_array
    for p in path:
        v = v[p]
    return v


def random_stream(rng):
    """TICKS x N perceptions of fsmh.perception_dtype and TICKS x N reset flags. The scenes are
    traffic around the ego that closes in over the ticks (braking, lane checks and evasion all
    occur), with faults sprinkled in: NaN and out-of-range ego and object values, lane flags
    other than 0/1, a valid byte other than 0/1."""
    p = np.zeros((TICKS, N), dtype=fsmh.perception_dtype)
    for t in range(TICKS):
        if t % 30 == 0:  # a new scene every 30 ticks
            scene = fsmh.perception_array(N)
            scene["ego_speed_mps"] = rng.uniform(0, 40, N)
            scene["ego_accel_mps2"] = rng.uniform(-6, 2, N)
            scene["ego_lat_pos_m"] = rng.uniform(-1.5, 1.5, N)
            scene["ego_lat_speed_mps"] = rng.uniform(-1, 1, N)
            scene["left_lane_free"] = rng.integers(0, 2, N)
            scene["right_lane_free"] = rng.uniform(size=N) < 0.8
            obj = scene["objects"]
            for i in range(N):
                for s in rng.choice(fsmh.MAX_OBJECTS, rng.integers(0, 5), replace=False):
                    obj[i, s] = (rng.uniform(-20, 80), rng.uniform(-5, 5), rng.uniform(0, 40), rng.uniform(-2, 2),
                                 rng.uniform(3.5, 12), rng.uniform(1.6, 2.6), 1, 0)
        else:
            scene["objects"]["rel_x_m"] -= np.where(scene["objects"]["valid"] == 1, 0.8, 0.0)
        p[t] = scene
    # faults, each in about 1 % of the perceptions
    faulty = lambda: rng.uniform(size=(TICKS, N)) < 0.01  # noqa: E731
    p["ego_speed_mps"][faulty()] = np.nan
    p["ego_accel_mps2"][faulty()] = 1e6
    p["objects"]["rel_y_m"][:, :, 0][faulty()] = np.inf
    p["objects"]["speed_mps"][:, :, 1][faulty()] = -3.0
    p["left_lane_free"][faulty()] = 2
    p["objects"]["valid"][:, :, 2][faulty()] = 7
    resets = (rng.uniform(size=(TICKS, N)) < 0.02).astype(np.uint8)
    resets[0] = 0
    return p, resets


def cxx_commands(tmp_path, model, param_set, perceptions, resets):
    exe = os.environ["FSMH_STEP_STREAM"]
    files = [tmp_path / ("%s.%s" % (model, x)) for x in ("perception", "resets", "commands")]
    files[0].write_bytes(np.ascontiguousarray(perceptions).tobytes())
    files[1].write_bytes(np.ascontiguousarray(resets).tobytes())
    r = subprocess.run([exe, model, param_set, str(N), str(TICKS)] + [str(f) for f in files],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert r.returncode == 0, r.stdout
    raw = files[2].read_bytes()
    assert len(raw) == TICKS * N * fsmh.command_dtype.itemsize
    return np.frombuffer(raw, dtype=fsmh.command_dtype).reshape(TICKS, N)


def perception_of(record):
    """A fsmh.Perception holding exactly one record of perception_dtype."""
    p = fsmh.Perception()
    for name in ("ego_speed_mps", "ego_accel_mps2", "ego_lat_pos_m", "ego_lat_speed_mps",
                 "left_lane_free", "right_lane_free"):
        setattr(p, name, record[name].item())
    for s in range(fsmh.MAX_OBJECTS):
        o = record["objects"][s]
        for name in ("rel_x_m", "rel_y_m", "speed_mps", "lat_speed_mps", "length_m", "width_m", "valid"):
            setattr(p.objects[s], name, o[name].item())
    return p


def as_bits(column):
    """A field of N records as N unsigned integers of its size: its bits (NaN payloads, -0.0)."""
    return np.ascontiguousarray(column).view("u%d" % column.dtype.itemsize)


def bits(value, dtype):
    """The bytes a value has in a field of that dtype (a float's payload and sign included)."""
    return np.array(value, dtype=dtype).tobytes()


@pytest.mark.parametrize("param_set", ["paper", "jrc"])
@pytest.mark.parametrize("model", fsmh.MODELS)
def test_module_equals_lib_bit_for_bit(tmp_path, model, param_set):
    rng = np.random.default_rng(1570 + fsmh.MODELS.index(model) + (100 if param_set == "jrc" else 0))
    perceptions, resets = random_stream(rng)
    want = cxx_commands(tmp_path, model, param_set, perceptions, resets)
    params = fsmh.params(param_set, model=model)
    bank = fsmh.ControllerArray(model, N, params)
    singles = [fsmh.Controller(model, params) for _ in range(LOOPED)]
    fields = leaves(fsmh.command_dtype)
    phases, faults = set(), 0
    for t in range(TICKS):
        mask = resets[t].astype(bool)
        if mask.any():
            bank.reset(mask)
        got = bank.step_many(perceptions[t])
        for path in fields:  # step_many: every field of every instance, as bytes
            a, b = as_bits(at(got, path)), as_bits(at(want[t], path))
            assert np.array_equal(a, b), "%s/%s tick %d %s: step_many differs from fsmh::step at instances %s" % (
                model, param_set, t, ".".join(path), np.nonzero(a != b)[0][:5])
        for i in range(LOOPED):  # Controller.step: the same, one instance at a time
            if mask[i]:
                singles[i].reset()
            cmd = singles[i].step(perception_of(perceptions[t, i]))
            for path in fields:
                v = cmd
                for p in path:
                    v = getattr(v, p)
                v = int(v) if not isinstance(v, float) else v
                w = at(want[t, i], path)
                assert bits(v, w.dtype) == w.tobytes(), "%s/%s tick %d instance %d %s: step %r, fsmh::step %r" % (
                    model, param_set, t, i, ".".join(path), v, w.item())
        phases.update(int(x) for x in np.unique(want[t]["phase"]))
        faults += int((want[t]["faults"] != 0).sum())
    # the stream is not trivial: the fail-safe and at least one reaction phase occur
    assert int(fsmh.Phase.fault) in phases and len(phases) >= 3, phases
    assert faults >= 20
    assert resets.sum() >= 40


def test_step_stream_rejects_a_short_file(tmp_path):
    # the reference program itself can fail: a stream of the wrong length is an error, not zeros
    exe = os.environ["FSMH_STEP_STREAM"]
    (tmp_path / "p").write_bytes(b"\0" * (fsmh.perception_dtype.itemsize * N * TICKS - 1))
    (tmp_path / "r").write_bytes(b"\0" * (N * TICKS))
    r = subprocess.run([exe, "fsm", "paper", str(N), str(TICKS), str(tmp_path / "p"), str(tmp_path / "r"),
                        str(tmp_path / "c")], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert r.returncode == 2 and "cannot read" in r.stdout and not (tmp_path / "c").exists()
