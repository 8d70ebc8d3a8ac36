"""fsmh — the FSM / FSM-LC / FSM-H fuzzy safety models (Donà, Mattas, Ciuffo, JRC) from Python.

The controllers are fsmh's C++ library (lib/: deterministic, allocation-free) and the simulator
is fsmh-sim's (sim_host/), compiled into the extension fsmh._core; this package gives them
Python's shapes: numpy arrays in and out, a pandas DataFrame when pandas is installed.

Step API (one controller at a time; README "Python"):
    p = fsmh.params("paper")                      # Params: every field of lib/include/fsmh/params.hpp
    c = fsmh.Controller("fsm-h", fsmh.params("paper", model="fsm-h"))
    cmd = c.step(fsmh.Perception(ego_speed_mps=30.0, objects=[fsmh.Object(rel_x_m=40.0, speed_mps=20.0)]))
    cmd.ax_mps2, cmd.ay_mps2, cmd.phase, cmd.faults, cmd.why.pfs.value, ...

Many controllers at once (numpy; fsmh.perception_dtype and fsmh.command_dtype are lib's structs):
    bank = fsmh.ControllerArray("fsm-h", n=10000)
    out = bank.step_many({"ego_speed_mps": v, ..., "object_rel_x_m": x, ...})  # or a perception array

The simulator:
    res = fsmh.sweep(fsmh.paper_grid(seed=157), models=("fsm", "fsm-lc", "fsm-h"), threads=0)
    res["crash"], res["ego_kmh"], ...              # exactly the columns and values of cases.csv
    trace = fsmh.case(ego_kmh=100, cutin_kmh=60, long_dist=40, lat_vel=1, model="fsm-h")
"""

import sys as _sys

# The extension is built for one interpreter (CMake's FSMH_PYTHON_EXECUTABLE, Debian's
# /usr/bin/python3) and needs its numpy; another python3 on PATH (pyenv, a venv) gets one clear
# line instead of a traceback from inside the package.
try:
    import numpy as _numpy  # noqa: F401
    from . import _core
except ImportError as _error:
    raise ImportError("fsmh: cannot load the module with %s (%s); it is built for Debian's /usr/bin/python3 with "
                      "python3-numpy (bash scripts/setup.sh; README \"Python\")" % (_sys.executable, _error)) from None
from ._arrays import ControllerArray, command_dtype, object_dtype, perception_array, perception_dtype
from ._core import (
    FAULT_EGO_NON_FINITE,
    FAULT_EGO_RANGE,
    FAULT_FLAGS,
    FAULT_PARAMS,
    FAULT_TARGET_NON_FINITE,
    FAULT_TARGET_RANGE,
    MAX_OBJECTS,
    MODELS,
    NO_OBJECT,
    Branch,
    Command,
    Controller,
    DelayCounting,
    Explanation,
    Metric,
    Object,
    Params,
    Perception,
    Phase,
    RiskRule,
    RuleCheck,
    RuleQuantity,
    Setup,
    params_for_model,
    prepare,
)
from ._sim import SCENARIOS, case, case_columns, grid, paper_grid, sweep

__version__ = _core.__version__
#: The scalar the controllers compute in: 64 (double) or 32 (the float32 build).
SCALAR_BITS = _core.SCALAR_BITS


def params(name="paper", model=None, **fields):
    """A named parameter set, 'paper' (default) or 'jrc' (README "Models, parameter sets and
    decisions"). model: apply the delay counting that model runs with in the simulator
    (fsmh.params_for_model). Keywords override fields: params("paper", b_comf_mps2=3.5).
    Nothing is validated here; fsmh.prepare() and the controllers validate."""
    p = _core._params_by_name(name)
    if model is not None:
        p = params_for_model(p, model)
    for key, value in fields.items():
        if key not in Params.fields:
            raise TypeError("params() got an unexpected keyword argument '%s'" % key)
        setattr(p, key, value)
    return p


__all__ = [
    "__version__", "SCALAR_BITS", "MODELS", "SCENARIOS", "MAX_OBJECTS", "NO_OBJECT",
    "FAULT_PARAMS", "FAULT_EGO_NON_FINITE", "FAULT_EGO_RANGE", "FAULT_TARGET_NON_FINITE", "FAULT_TARGET_RANGE",
    "FAULT_FLAGS", "Params", "Setup", "params", "params_for_model", "prepare", "Object", "Perception", "Command",
    "Explanation", "Metric", "RuleCheck", "Phase", "Branch", "RuleQuantity", "DelayCounting", "RiskRule",
    "Controller", "ControllerArray", "perception_dtype", "object_dtype", "command_dtype", "perception_array",
    "sweep", "grid", "paper_grid", "case", "case_columns",
]
