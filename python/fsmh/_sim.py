"""fsmh — the simulator of fsmh-sim from Python: sweeps, grids, one case's trace.

sweep() returns exactly the columns of `fsmh-sim sweep`'s cases.csv, in its order, with its
values (README "fsmh-sim"; docs/reference-simulation.md "Outputs per case"), one row per model and
case, model-major as in the file. Types:
  str      model, crash_with (cut-out, car-following; "" where the file's cell is blank)
  bool     crash, crash_front (cut-out)
  int64    crash_type, crash_step, react_step, case_id, and the cut-out/car-following step columns
  float64  every other column. A cell that cases.csv leaves blank is NaN: impact speeds without a
           crash, min_ttc outside the cut-in, and for the models without a lateral reaction
           (fsm, cc-driver, rss, reg157) steered, pfs_only, switch_step, switch_ttc and
           cfs_lc_steered. steered, pfs_only and cfs_lc_steered hold 1.0 / 0.0 for True / False;
           switch_step holds whole numbers (NaN: no switch).
"""

import numbers
import sys

import numpy as np

from . import _core

#: The simulator's scenario families (docs/reference-simulation.md), in fsmh-sim's order, read
#: from the extension: ("cut-in", "cut-out", "car-following", ...).
SCENARIOS = tuple(_core._scenarios())


def _pandas():
    try:
        import pandas
    except ImportError:
        return None
    return pandas


def _is_frame(obj):
    """A pandas DataFrame? (Without importing pandas: if it is not imported, obj is none.)"""
    pd = sys.modules.get("pandas")
    return pd is not None and isinstance(obj, pd.DataFrame)


def case_columns(scenario="cut-in"):
    """(required, optional) case column names of a scenario: cut-in ego_kmh, cutin_kmh,
    long_dist, lat_vel; cut-out velocity, front_distance, lateral_velocities (+ initial_distance);
    car-following max_deceleration, velocity (+ initial_distance)."""
    required, optional = _core._case_columns(scenario)
    return tuple(required), tuple(optional)


def _names_of(cases):
    """The column names of a table-like object, or None."""
    if isinstance(cases, np.ndarray):
        return list(cases.dtype.names) if cases.dtype.names else None
    if isinstance(cases, dict):
        return list(cases.keys())
    if _is_frame(cases):
        return [str(c) for c in cases.columns]
    return None


def _case_arrays(cases, scenario, who):
    """The scenario's case columns as float64 arrays; nothing else of `cases` is read."""
    names = _names_of(cases)
    if names is None:
        raise TypeError("%s: cases must be a numpy structured array, a dict of arrays or a pandas DataFrame, "
                        "not %s" % (who, type(cases).__name__))
    required, optional = case_columns(scenario)
    missing = [c for c in required if c not in names]
    if missing:
        raise ValueError("%s: the cases have no column %s (%s needs %s; they have %s)"
                         % (who, ", ".join(repr(c) for c in missing), scenario, ", ".join(required),
                            ", ".join(names) or "none"))
    columns = {}
    for c in required + optional:
        if c not in names:
            continue
        values = np.asarray(cases[c])
        if values.dtype.kind not in "biuf":
            raise ValueError("%s: column '%s' must be numeric, not %s" % (who, c, values.dtype))
        columns[c] = np.ascontiguousarray(values, dtype=np.float64)
    return columns


def _check_models(models, who):
    if isinstance(models, str):
        models = [m.strip() for m in models.split(",")]
    try:
        models = list(models)
    except TypeError:
        raise TypeError("%s: models must be a sequence of model names" % who) from None
    for m in models:
        if not isinstance(m, str):
            raise TypeError("%s: models must be names (str), not %r" % (who, m))
    return models


def _as_frame(columns):
    pd = _pandas()
    if pd is None:
        raise ImportError("sweep(frame=True) needs pandas (Debian: python3-pandas)")
    return pd.DataFrame(columns)


def sweep(cases, models=("fsm", "fsm-lc", "fsm-h"), param_set="paper", dt=0.1, threads=0, scenario="cut-in",
          lat_actuation=None, lat_completion="latched", exhaustive=False, frame=None):
    """Run every model on every case, as `fsmh-sim sweep` does with the ideal transport.

    cases: a numpy structured array, a dict of arrays or a pandas DataFrame with the scenario's
      case columns (fsmh.case_columns(scenario); extra columns are ignored).
    models: names from fsmh.MODELS, or one comma-separated string. param_set: 'paper' or 'jrc'.
    dt: the step, 1/N s. threads: worker threads, 0 = one per core (results do not depend on it).
    lat_actuation: 'limited', 'unlimited' or None (the set's default: unlimited with paper).
    lat_completion: 'latched' or 'reevaluated'. exhaustive: simulate every tick (the reference
      path of --exhaustive; same results, slower).
    frame: True returns a pandas DataFrame, False a dict of numpy arrays; None (default): a
      DataFrame when `cases` is one, else the dict.

    Returns the columns of cases.csv (see help(fsmh._sim) for the types). Every argument and
    every case is checked before anything runs: a bad one raises ValueError or TypeError with
    one message and nothing is computed. The GIL is released while the simulation runs.
    """
    if not isinstance(exhaustive, (bool, np.bool_)):
        raise TypeError("sweep: exhaustive must be True or False")
    if not isinstance(threads, numbers.Integral) or isinstance(threads, bool):
        raise TypeError("sweep: threads must be a whole number")
    if not isinstance(dt, numbers.Real) or isinstance(dt, bool):
        raise TypeError("sweep: dt must be a number of seconds")
    for name, value in (("param_set", param_set), ("scenario", scenario), ("lat_completion", lat_completion)):
        if not isinstance(value, str):
            raise TypeError("sweep: %s must be a str, not %s" % (name, type(value).__name__))
    if lat_actuation is not None and not isinstance(lat_actuation, str):
        raise TypeError("sweep: lat_actuation must be a str or None")
    if scenario not in SCENARIOS:
        raise ValueError("sweep: unknown scenario '%s' (%s)" % (scenario, ", ".join(SCENARIOS)))
    model_names = _check_models(models, "sweep")
    columns = _case_arrays(cases, scenario, "sweep")
    want_frame = _is_frame(cases) if frame is None else bool(frame)
    if want_frame and _pandas() is None:
        raise ImportError("sweep(frame=True) needs pandas (Debian: python3-pandas)")
    result = _core._sweep(scenario, columns, model_names, param_set, float(dt), int(threads), lat_actuation,
                          lat_completion, bool(exhaustive))
    return _as_frame(result) if want_frame else result


def grid(name, scenario="cut-in", seed=157):
    """A named case grid as a numpy structured array of the scenario's case columns: cut-in
    'paper' (75,600 cases, seeded: seed), 'jrc-high', 'jrc-low'; cut-out and car-following 'jrc'."""
    if not isinstance(seed, numbers.Integral) or isinstance(seed, bool) or seed < 0:
        raise ValueError("grid: seed must be a non-negative whole number, not %r" % (seed,))
    columns = _core._grid(scenario, name, int(seed))
    n = len(next(iter(columns.values()))) if columns else 0
    out = np.zeros(n, dtype=[(c, np.float64) for c in columns])
    for c, values in columns.items():
        out[c] = values
    return out


def paper_grid(seed=157):
    """The paper's cut-in grid (docs/reference-simulation.md "Grids"): ego 70..130 km/h, cut-in
    10..ego-10 km/h, 1,200 cases per pair with D ~ U[5, 120] m and w ~ U[0.25, 2.5] m/s drawn from
    mt19937_64(seed): 75,600 cases (ego_kmh, cutin_kmh, long_dist, lat_vel)."""
    return grid("paper", "cut-in", seed)


def case(model="fsm-h", scenario="cut-in", param_set="paper", dt=0.1, lat_actuation=None, lat_completion="latched",
         outcome=False, frame=None, **values):
    """One case with its per-tick trace, as `fsmh-sim case ... --trace` writes it.

    values: the scenario's case columns by name (cut-in: ego_kmh, cutin_kmh, long_dist, lat_vel).
    Returns the trace as a dict of numpy arrays with exactly the columns of trace.csv (README
    "fsmh-sim"; strings for the phase and branch names); with outcome=True, (trace, outcome) where
    outcome holds the case's cases.csv row (each column an array of length 1). frame: as in
    sweep() (True: DataFrames).
    """
    required, optional = case_columns(scenario)
    unknown = sorted(set(values) - set(required) - set(optional))
    if unknown:
        raise TypeError("case() got unexpected case value(s) %s (%s takes %s)"
                        % (", ".join(map(repr, unknown)), scenario, ", ".join(required + optional)))
    missing = [c for c in required if c not in values]
    if missing:
        raise TypeError("case() is missing the case value(s) %s" % ", ".join(map(repr, missing)))
    for k, v in values.items():
        if not isinstance(v, numbers.Real) or isinstance(v, bool):
            raise TypeError("case: %s must be a number, not %r" % (k, v))
    if not isinstance(model, str):
        raise TypeError("case: model must be a name (str)")
    trace, row = _core._case(scenario, {k: float(v) for k, v in values.items()}, model, param_set, float(dt),
                             lat_actuation, lat_completion)
    if frame:
        trace, row = _as_frame(trace), _as_frame(row)
    return (trace, row) if outcome else trace
