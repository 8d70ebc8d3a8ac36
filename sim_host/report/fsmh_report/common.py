"""Small text and number helpers shared by the figures and the markdown."""

from .scenarios import LABEL, MODELS


def name_list(names, most=4):
    if len(names) <= most:
        return ", ".join(names)
    return "%s, ... (%d in all)" % (", ".join(names[:most]), len(names))


def fmt_num(x):
    return ("%.10g" % x)


def f2(x, nd=2):
    return "—" if x is None else ("%.*f" % (nd, x))


def pct(a, b, nd=1):
    return "—" if not b else "%.*f %%" % (nd, 100.0 * a / b)


def ordinal_suffix(n):
    if 10 <= n % 100 <= 20:
        return "th"
    return {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")


def scenario_of(s):
    """The sweep's scenario name (summary.json 'scenario'; a sweep from before it existed is a cut-in)."""
    return s.get("scenario", "cut-in")


def sweep_description(s, short=False):
    """What a caption says about the sweep: scenario (outside the cut-in), grid, seed, every, cases, set, dt."""
    parts = []
    if scenario_of(s) != "cut-in":
        parts.append("scenario %s" % scenario_of(s))
    parts.append("grid %s" % s["grid"])
    if "seed" in s:
        parts.append("seed %s" % s["seed"])
    every = s.get("every", 1)
    if isinstance(every, int) and every > 1:
        parts.append("every %d%s case" % (every, ordinal_suffix(every)))
    parts.append("%d cases" % s["cases"])
    parts.append("param set %s" % s["param_set"])
    parts.append("dt %s s" % fmt_num(s["dt_s"]))
    if not short:
        if "lat_actuation" in s:
            parts.append("lateral actuation %s" % s["lat_actuation"])
        if "lat_completion" in s:
            parts.append("lateral completion %s" % s["lat_completion"])
        if "transport" in s:
            parts.append("transport %s" % s["transport"])
    return ", ".join(parts)


def models_run(s):
    return [m for m in MODELS if m in s["models"]]


def model_list_text(models):
    return ", ".join(LABEL[m] for m in models)


def quantiles(x):
    import numpy as np
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return None
    q1, med, q3 = np.percentile(x, [25, 50, 75])  # linear interpolation, as fsmh-sim
    return {"n": int(x.size), "median": float(med), "mean": float(np.mean(x)), "q1": float(q1), "q3": float(q3),
            "min": float(np.min(x)), "max": float(np.max(x))}


def speed_text(v):
    return "%g" % v
