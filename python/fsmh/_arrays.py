"""fsmh — N independent controllers stepped at once over numpy arrays (ControllerArray).

Layout. fsmh.perception_dtype and fsmh.command_dtype are numpy structured dtypes whose names,
offsets and item sizes are lib's Perception and Command (lib/include/fsmh/types.hpp), read from the
extension, so an array of them is handed to C++ without a copy:

    perception_dtype: ego_speed_mps, ego_accel_mps2, ego_lat_pos_m, ego_lat_speed_mps,
                      objects (8,) of object_dtype, left_lane_free, right_lane_free, reserved
    object_dtype:     rel_x_m, rel_y_m, speed_mps, lat_speed_mps, length_m, width_m, valid, reserved
    command_dtype:    ax_mps2, ay_mps2, why (pfs, cfs, pfs_lc, cfs_lc: value, dist_m, safe_dist_m,
                      unsafe_dist_m, branch; rule: value, threshold, quantity, branch, large_ttc;
                      lat_remaining_m, lat_stop_comf_m, lat_stop_evasive_m, brake_demand_mps2,
                      ticks_left, escape_sign, escape_blocked, overlap, reacted, pfs_object,
                      cfs_object, lat_object, rule_object, blocking_object), faults, phase

Reals are float64 (float32 in the float32 build: fsmh.SCALAR_BITS). Enumerations are their
integer values (fsmh.Phase(int(out["phase"][k])) names one).

step_many() takes either
  - an array of perception_dtype, shape (N,) (fsmh.perception_array(N) makes a zeroed one with
    both lanes free), or
  - a dict of arrays (each of shape (N,), or a scalar broadcast to N):
      ego_speed_mps, ego_accel_mps2, ego_lat_pos_m, ego_lat_speed_mps   required
      left_lane_free, right_lane_free                                   optional, default 1
    and the objects either as
      objects: shape (N, 8, 7), the last axis (rel_x_m, rel_y_m, speed_mps, lat_speed_mps,
               length_m, width_m, valid), valid 0 or 1
    or, for the common case of one object, the first object only:
      object_rel_x_m, object_rel_y_m, object_speed_mps, object_lat_speed_mps,
      object_length_m, object_width_m                                   required
      object_valid                                                      optional, default 1
    (slots 1..7 then empty). An unknown key, a missing one or a wrong shape is a ValueError
    before any controller steps; the values themselves are data: NaN or out-of-range values give
    the library's fail-safe command for that instance (phase fault, a fault bit), as step() does.
and returns an array of command_dtype, shape (N,) (or fills `out`).
"""

import numpy as np

from . import _core

_FORMATS = {}


def _dtype(name, layouts):
    if name in _FORMATS:
        return _FORMATS[name]
    spec = layouts[name]
    names, formats, offsets = [], [], []
    for field, fmt, offset, count in spec["fields"]:
        base = _dtype(fmt, layouts) if fmt in layouts else np.dtype(fmt)
        names.append(field)
        formats.append(base if count == 1 else (base, (count,)))
        offsets.append(offset)
    dt = np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": spec["itemsize"]},
                  align=True)
    if dt.itemsize != spec["itemsize"]:
        raise ImportError("fsmh: the numpy layout of %s (%d bytes) is not lib's (%d)" % (name, dt.itemsize,
                                                                                        spec["itemsize"]))
    _FORMATS[name] = dt
    return dt


_LAYOUTS = _core._layouts()
#: lib's Object, Perception and Command as numpy structured dtypes.
object_dtype = _dtype("object", _LAYOUTS)
perception_dtype = _dtype("perception", _LAYOUTS)
command_dtype = _dtype("command", _LAYOUTS)
# The extension checks the arrays it is given against these.
_core._perception_dtype = perception_dtype
_core._command_dtype = command_dtype

_OBJECT_FIELDS = ("rel_x_m", "rel_y_m", "speed_mps", "lat_speed_mps", "length_m", "width_m", "valid")
_EGO_FIELDS = ("ego_speed_mps", "ego_accel_mps2", "ego_lat_pos_m", "ego_lat_speed_mps")
_FLAG_FIELDS = ("left_lane_free", "right_lane_free")
_FIRST_OBJECT = tuple("object_" + f for f in _OBJECT_FIELDS)


def perception_array(n):
    """n perceptions of perception_dtype, zeroed: ego at rest, every object slot empty, both
    adjacent lanes free (1)."""
    a = np.zeros(int(n), dtype=perception_dtype)
    a["left_lane_free"] = 1
    a["right_lane_free"] = 1
    return a


def _column(values, n, key):
    a = np.asarray(values)
    if a.dtype.kind not in "biuf":
        raise ValueError("step_many: '%s' must be numeric, not %s" % (key, a.dtype))
    if a.ndim == 0:
        return np.full(n, a, dtype=np.float64)
    if a.shape != (n,):
        raise ValueError("step_many: '%s' has shape %s, not (%d,)" % (key, a.shape, n))
    return a


def _flag(values, n, key):
    a = _column(values, n, key)
    if not np.all((a == 0) | (a == 1)):
        raise ValueError("step_many: '%s' must hold 0 or 1 (a perception array can carry any byte)" % key)
    return a.astype(np.uint8)


def _from_dict(d, n):
    keys = set(d)
    allowed = set(_EGO_FIELDS) | set(_FLAG_FIELDS) | {"objects"} | set(_FIRST_OBJECT)
    unknown = sorted(keys - allowed)
    if unknown:
        raise ValueError("step_many: unknown key(s) %s (see help(fsmh.ControllerArray.step_many))"
                         % ", ".join(map(repr, unknown)))
    missing = [k for k in _EGO_FIELDS if k not in keys]
    if "objects" in keys and keys & set(_FIRST_OBJECT):
        raise ValueError("step_many: give either 'objects' or the object_* keys, not both")
    if "objects" not in keys:
        missing += [k for k in _FIRST_OBJECT if k != "object_valid" and k not in keys]
    if missing:
        raise ValueError("step_many: missing key(s) %s" % ", ".join(map(repr, missing)))
    out = perception_array(n)
    for k in _EGO_FIELDS:
        out[k] = _column(d[k], n, k)
    for k in _FLAG_FIELDS:
        if k in d:
            out[k] = _flag(d[k], n, k)
    objects = out["objects"]
    if "objects" in keys:
        o = np.asarray(d["objects"])
        if o.dtype.kind not in "biuf" or o.shape != (n, _core.MAX_OBJECTS, len(_OBJECT_FIELDS)):
            raise ValueError("step_many: 'objects' must be a numeric array of shape (%d, %d, %d), not %s %s"
                             % (n, _core.MAX_OBJECTS, len(_OBJECT_FIELDS), o.dtype, o.shape))
        valid = o[:, :, 6]
        if not np.all((valid == 0) | (valid == 1)):
            raise ValueError("step_many: objects[..., 6] (valid) must hold 0 or 1")
        for j, f in enumerate(_OBJECT_FIELDS[:6]):
            objects[f] = o[:, :, j]
        objects["valid"] = valid.astype(np.uint8)
    else:
        for f, key in zip(_OBJECT_FIELDS[:6], _FIRST_OBJECT[:6]):
            objects[f][:, 0] = _column(d[key], n, key)
        objects["valid"][:, 0] = _flag(d["object_valid"], n, "object_valid") if "object_valid" in d else 1
    return out


class ControllerArray:
    """n independent controllers of one model sharing one parameter set, stepped together by
    step_many() (one C++ loop, the GIL released; no Python work per instance). params: as for
    fsmh.Controller (default fsmh.params('paper', model=model)); invalid ones raise ValueError."""

    def __init__(self, model, n, params=None):
        self._impl = _core._ControllerArray(model, int(n), params)

    def __len__(self):
        return len(self._impl)

    @property
    def model(self):
        return self._impl.model

    @property
    def setup(self):
        return self._impl.setup

    def reset(self, which=None):
        """Back to the initial state: all instances (which=None), the instances at the given
        indices, or where a boolean mask of length n is True. Bad indices raise before any reset."""
        if which is None:
            self._impl._reset_all()
            return
        w = np.asarray(which)
        if w.dtype == bool:
            if w.shape != (len(self),):
                raise ValueError("ControllerArray.reset: a mask must have shape (%d,), not %s" % (len(self), w.shape))
            w = np.flatnonzero(w)
        elif w.dtype.kind not in "iu":
            raise TypeError("ControllerArray.reset: give None, indices or a boolean mask, not %s" % w.dtype)
        self._impl._reset_indices(np.ascontiguousarray(w.ravel(), dtype=np.int64))

    def step_many(self, perception, out=None):
        """One tick of every instance: instance k steps with perception[k]. perception: an array
        of fsmh.perception_dtype of shape (n,), or a dict of arrays (see the module's help:
        help(fsmh._arrays)). Returns the commands as an array of fsmh.command_dtype of shape (n,),
        written into `out` if given (same dtype and shape, C-contiguous)."""
        n = len(self)
        if isinstance(perception, dict):
            p = _from_dict(perception, n)
        elif isinstance(perception, np.ndarray):
            if perception.dtype != perception_dtype:
                raise TypeError("step_many: a perception array must have dtype fsmh.perception_dtype, not %s"
                                % (perception.dtype,))
            if perception.shape != (n,):
                raise ValueError("step_many: the perception array has shape %s, not (%d,)" % (perception.shape, n))
            p = np.ascontiguousarray(perception)
        else:
            raise TypeError("step_many: perception must be an array of fsmh.perception_dtype or a dict of arrays, "
                            "not %s" % type(perception).__name__)
        if out is None:
            out = np.empty(n, dtype=command_dtype)
        elif not isinstance(out, np.ndarray):
            raise TypeError("step_many: out must be an array of fsmh.command_dtype")
        self._impl._step_many(p, out)
        return out
