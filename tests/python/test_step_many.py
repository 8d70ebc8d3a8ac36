"""ControllerArray.step_many over numpy arrays equals a Python loop of Controller.step, field by
field, tick after tick, for every model; the layouts are lib's; both input forms agree."""

import math

import numpy as np
import pytest

import fsmh

N = 40


def command_fields(dtype, prefix=()):
    """Every leaf field of the command dtype as a path tuple (reserved bytes skipped)."""
    out = []
    for name in dtype.names:
        sub = dtype.fields[name][0]
        if name.startswith("reserved"):
            continue
        if sub.names:
            out += command_fields(sub, prefix + (name,))
        else:
            out.append(prefix + (name,))
    return out


def scalar_of(cmd, path):
    v = cmd
    for p in path:
        v = getattr(v, p)
    return int(v) if not isinstance(v, float) else v


def random_scene(rng, n):
    """n perceptions (as a dict of arrays and the objects (n, 8, 7)), mostly valid, a few faulty."""
    objects = np.zeros((n, 8, 7))
    count = rng.integers(0, 4, n)
    for i in range(n):
        for s in rng.choice(8, count[i], replace=False):
            objects[i, s] = [rng.uniform(-20, 80), rng.uniform(-5, 5), rng.uniform(0, 40), rng.uniform(-2, 2),
                             rng.uniform(3.5, 12), rng.uniform(1.6, 2.6), 1]
    d = {"ego_speed_mps": rng.uniform(0, 40, n), "ego_accel_mps2": rng.uniform(-6, 2, n),
         "ego_lat_pos_m": rng.uniform(-1.5, 1.5, n), "ego_lat_speed_mps": rng.uniform(-1, 1, n),
         "left_lane_free": rng.integers(0, 2, n), "right_lane_free": (rng.uniform(size=n) < 0.8).astype(int),
         "objects": objects}
    d["ego_speed_mps"][rng.uniform(size=n) < 0.03] = math.nan  # a few faulty perceptions
    return d


def perception_objects(d, i):
    p = fsmh.Perception(ego_speed_mps=d["ego_speed_mps"][i], ego_accel_mps2=d["ego_accel_mps2"][i],
                        ego_lat_pos_m=d["ego_lat_pos_m"][i], ego_lat_speed_mps=d["ego_lat_speed_mps"][i],
                        left_lane_free=int(d["left_lane_free"][i]), right_lane_free=int(d["right_lane_free"][i]))
    for s in range(8):
        o = d["objects"][i, s]
        p.objects[s].rel_x_m, p.objects[s].rel_y_m, p.objects[s].speed_mps = o[0], o[1], o[2]
        p.objects[s].lat_speed_mps, p.objects[s].length_m, p.objects[s].width_m = o[3], o[4], o[5]
        p.objects[s].valid = int(o[6])
    return p


@pytest.mark.parametrize("model", fsmh.MODELS)
def test_step_many_equals_looping_step(model):
    rng = np.random.default_rng(157)
    bank = fsmh.ControllerArray(model, N)
    singles = [fsmh.Controller(model) for _ in range(N)]
    fields = command_fields(fsmh.command_dtype)
    assert len(fields) >= 40
    phases = set()
    d = random_scene(rng, N)
    for tick in range(60):
        if tick % 20 == 0 and tick:
            d = random_scene(rng, N)
        out = bank.step_many(d)
        for i in range(N):
            cmd = singles[i].step(perception_objects(d, i))
            phases.add(int(cmd.phase))
            for path in fields:
                got = out[i]
                for p in path:
                    got = got[p]
                got = got.item()
                want = scalar_of(cmd, path)
                same = (got == want) or (isinstance(want, float) and math.isnan(want) and math.isnan(got))
                assert same, "%s tick %d instance %d %s: step_many %r, step %r" % (model, tick, i, ".".join(path),
                                                                                   got, want)
        d["objects"][:, :, 0] -= 1.0  # the scene closes in
        if tick == 40:
            # resetting some instances on both sides
            which = np.arange(0, N, 3)
            bank.reset(which)
            for i in which:
                singles[i].reset()
    assert int(fsmh.Phase.fault) in phases and int(fsmh.Phase.nominal) in phases and len(phases) >= 3


def test_first_object_keys_and_structured_input_agree():
    rng = np.random.default_rng(3)
    n = 200
    d = {"ego_speed_mps": rng.uniform(5, 40, n), "ego_accel_mps2": 0.0, "ego_lat_pos_m": 0.0,
         "ego_lat_speed_mps": 0.0, "object_rel_x_m": rng.uniform(6, 60, n), "object_rel_y_m": rng.uniform(-4, 0, n),
         "object_speed_mps": rng.uniform(0, 30, n), "object_lat_speed_mps": rng.uniform(0, 1.5, n),
         "object_length_m": 4.3, "object_width_m": 1.9}
    full = dict(d)
    objects = np.zeros((n, 8, 7))
    objects[:, 0] = np.stack([d["object_rel_x_m"], d["object_rel_y_m"], d["object_speed_mps"],
                              d["object_lat_speed_mps"], np.full(n, 4.3), np.full(n, 1.9), np.ones(n)], axis=1)
    for k in list(full):
        if k.startswith("object_"):
            del full[k]
    full["objects"] = objects
    arr = fsmh.perception_array(n)
    arr["ego_speed_mps"] = d["ego_speed_mps"]
    arr["objects"]["rel_x_m"][:, 0] = d["object_rel_x_m"]
    arr["objects"]["rel_y_m"][:, 0] = d["object_rel_y_m"]
    arr["objects"]["speed_mps"][:, 0] = d["object_speed_mps"]
    arr["objects"]["lat_speed_mps"][:, 0] = d["object_lat_speed_mps"]
    arr["objects"]["length_m"][:, 0] = 4.3
    arr["objects"]["width_m"][:, 0] = 1.9
    arr["objects"]["valid"][:, 0] = 1
    banks = [fsmh.ControllerArray("fsm-h", n) for _ in range(3)]
    for _ in range(30):
        a, b, c = banks[0].step_many(d), banks[1].step_many(full), banks[2].step_many(arr)
        assert a.tobytes() == b.tobytes() == c.tobytes()
    assert (a["phase"] != int(fsmh.Phase.nominal)).sum() > 20


def test_layouts_are_libs():
    assert fsmh.perception_dtype.itemsize == 4 * fsmh.SCALAR_BITS // 8 + 8 * fsmh.object_dtype.itemsize + 8
    assert fsmh.object_dtype.itemsize == 7 * fsmh.SCALAR_BITS // 8
    assert fsmh.perception_dtype.fields["objects"][0].shape == (8,)
    assert fsmh.perception_dtype.fields["objects"][1] == 4 * fsmh.SCALAR_BITS // 8
    assert fsmh.command_dtype.fields["ax_mps2"][1] == 0
    if fsmh.SCALAR_BITS == 64:  # the C ABI's documented sizes are the double build's
        assert (fsmh.perception_dtype.itemsize, fsmh.command_dtype.itemsize) == (488, 256)
        assert fsmh.command_dtype.fields["faults"][1] == 248 and fsmh.command_dtype.fields["phase"][1] == 250


def test_out_array_is_filled_in_place():
    bank = fsmh.ControllerArray("fsm", 5)
    out = np.zeros(5, dtype=fsmh.command_dtype)
    p = fsmh.perception_array(5)
    p["ego_speed_mps"] = 10.0
    r = bank.step_many(p, out=out)
    assert r is out and np.all(out["phase"] == int(fsmh.Phase.nominal))
    # a strided view is copied to a contiguous one first
    big = fsmh.perception_array(10)
    big["ego_speed_mps"] = np.nan
    assert np.all(bank.step_many(big[::2])["phase"] == int(fsmh.Phase.fault))
    assert len(bank) == 5 and bank.model == "fsm"
    assert len(fsmh.ControllerArray("rss", 0).step_many(fsmh.perception_array(0))) == 0
