"""Figure 5: crash rate per pair of grid parameters, one heatmap per model.

Cut-in: (ego speed, cut-in speed), the paper's preventability map. Cut-out: (velocity, front distance),
pooling the lateral speeds. Car-following: (lead's deceleration, velocity), one case per cell on the
reference's grid.
"""

import math

from .common import models_run, pct
from .plotting import category_axis, hide_unused, panel_grid, save
from .scenarios import COLOR, LABEL

FILE = "fig5_preventability_map.png"
TITLE = {"cut-in": "Preventability map.", "cut-out": "Crash-rate map over velocity and front distance.",
         "car-following": "Crash-rate map over the lead's deceleration and velocity.",
         "cut-in-occupied": "Preventability map over every occupancy setting."}
# Distinct values kept as they are before the axis is binned; the cut-in keeps the paper figure's 20.
MAX_UNIQUE = {"cut-in": 20, "cut-out": 40, "car-following": 60, "cut-in-occupied": 20}
SUPTITLE = {"cut-in": "Preventability map: crash rate (%) per (ego speed, cut-in speed) pair; "
                      "grey '–': no cases in the cell",
            "cut-out": "Crash-rate map of the cut-out: crash rate (%) of the ego per (velocity, front distance) "
                       "pair; grey: no cases in the cell",
            "car-following": "Crash-rate map of the car-following: crash rate (%) per (lead's deceleration, "
                             "velocity) pair; grey: no cases in the cell",
            "cut-in-occupied": "Preventability map of the occupied cut-in: crash rate (%) per (ego speed, cut-in "
                               "speed) pair, every occupancy setting pooled; grey '–': no cases in the cell"}


# How the worst cell is named (rows, then columns).
WHERE = {"cut-in": "ego %g / cut-in %g km/h", "cut-out": "velocity %g km/h / front distance %g m",
         "car-following": "deceleration %.2f g / velocity %g km/h", "cut-in-occupied": "ego %g / cut-in %g km/h"}


def caption(scenario, run, mlist):
    if scenario.name == "cut-in":
        return ("Crash rate (%% of the cell's cases) per (ego speed, cut-in speed) pair, one panel per "
                "model, one colour scale; each cell pools the grid's initial gaps and lateral speeds for "
                "that pair; grey cells have no cases (the paper grid has only cut-in speeds below the "
                "ego speed). Sweep: %s; models %s." % (run, mlist))
    if scenario.name == "cut-in-occupied":
        return ("Crash rate (%% of the cell's cases, a crash with any vehicle) per (ego speed, cut-in speed) pair "
                "in %s, one panel per model, one colour scale; each cell pools the initial gaps, lateral speeds "
                "and every occupancy setting of the adjacent lanes (the occupancy figure splits them); grey cells "
                "have no cases. Sweep: %s; models %s." % (scenario.title, run, mlist))
    if scenario.name == "cut-out":
        return ("Crash rate of the ego (%% of the cell's cases, a crash with either vehicle) per (velocity, front "
                "distance) pair in %s, one panel per model, one colour scale; each cell pools the cut-out "
                "vehicle's lateral speeds (15 on the jrc grid); the front distance is the initial distance "
                "from the cut-out vehicle to the stopped car; white cells had no crash, grey cells have no cases. Sweep: %s; "
                "models %s." %
                (scenario.title, run, mlist))
    return ("Crash rate (%% of the cell's cases) per (lead's deceleration in g, velocity) pair in %s, one panel "
            "per model, one colour scale; on the jrc grid every cell is a single case, so a cell is 0 (white) or "
            "100 %%; grey cells have no cases (for example with --every). Sweep: %s; models %s." %
            (scenario.title, run, mlist))


def cell_text(val):
    if val == 0:
        return "0"
    if val < 0.05:
        return "<0.1"
    if val < 99.95:
        return "%.1f" % val
    return "100"


def tick_step(n, most=16):
    return max(1, int(math.ceil(n / float(most))))


def draw(plt, summary, data, path, caption, scenario):
    import numpy as np
    models = models_run(summary)
    (rcol, rlabel), (ccol, clabel) = scenario.map_rows, scenario.map_cols
    most = MAX_UNIQUE[scenario.name]
    ego_all = np.concatenate([data[m][rcol] for m in models])
    cut_all = np.concatenate([data[m][ccol] for m in models])
    egos, _, ego_binned = category_axis(ego_all, max_unique=most)
    cuts, _, cut_binned = category_axis(cut_all, max_unique=most)
    rates = {}
    counts = {}
    for m in models:
        d = data[m]
        if ego_binned:
            ie = np.clip(np.searchsorted(np.linspace(float(np.min(ego_all)), float(np.max(ego_all)), len(egos) + 1),
                                         d[rcol], side="right") - 1, 0, len(egos) - 1)
        else:
            ie = np.searchsorted(egos, d[rcol])
        if cut_binned:
            ic = np.clip(np.searchsorted(np.linspace(float(np.min(cut_all)), float(np.max(cut_all)), len(cuts) + 1),
                                         d[ccol], side="right") - 1, 0, len(cuts) - 1)
        else:
            ic = np.searchsorted(cuts, d[ccol])
        n = np.zeros((len(egos), len(cuts)))
        k = np.zeros((len(egos), len(cuts)))
        np.add.at(n, (ie, ic), 1)
        np.add.at(k, (ie, ic), d["crash"].astype(float))
        with np.errstate(invalid="ignore", divide="ignore"):
            rates[m] = np.where(n > 0, 100.0 * k / np.maximum(n, 1), np.nan)
        counts[m] = n
    vmax = max([float(np.nanmax(r)) if np.any(np.isfinite(r)) else 0.0 for r in rates.values()] + [1.0])
    ncell = len(cuts)
    # Numbers in the cells while they fit (the cut-in's grids); larger grids are drawn as plain colour.
    with_text = ncell <= 20 and len(egos) <= 20
    cell_w = 0.5 if with_text else max(0.12, 6.0 / ncell)
    cell_h = 0.5 if with_text else max(0.15, 4.0 / len(egos))
    nrows, ncols = panel_grid(len(models))
    fig, axes = plt.subplots(nrows, ncols, figsize=(max(cell_w * ncell, 4.2) * ncols + 1.6,
                                                    (cell_h * len(egos) + 2.2) * nrows), squeeze=False)
    panels = hide_unused(axes, len(models))
    import matplotlib
    cmap = matplotlib.colormaps["YlOrRd"].copy()
    cmap.set_bad("#d9d9d9")
    # Without numbers in the cells, crash-free cells are white (below vmin) so that 0 stands out from "few".
    vmin = 0
    if not with_text:
        cmap.set_under("white")
        vmin = 1e-9
    im = None
    xstep, ystep = (1, 1) if with_text else (tick_step(ncell), tick_step(len(egos)))
    nd = 1 if scenario.name in ("cut-in", "cut-in-occupied") else 2  # tick labels: decelerations need two decimals
    for c, m in enumerate(models):
        ax = panels[c]
        r = np.ma.masked_invalid(rates[m])
        im = ax.imshow(r, origin="lower", cmap=cmap, vmin=vmin, vmax=vmax, aspect="auto")
        if with_text:
            for i in range(len(egos)):
                for j in range(len(cuts)):
                    if counts[m][i, j] == 0:
                        ax.text(j, i, "–", ha="center", va="center", fontsize=7, color="#777777")
                        continue
                    val = rates[m][i, j]
                    ax.text(j, i, cell_text(val), ha="center", va="center", fontsize=7.5,
                            color="white" if val > 0.6 * vmax else "black")
        ax.set_xticks(range(0, len(cuts), xstep))
        ax.set_xticklabels(["%g" % round(v, nd) for v in cuts[::xstep]], fontsize=8)
        ax.set_yticks(range(0, len(egos), ystep))
        ax.set_yticklabels(["%g" % round(v, nd) for v in egos[::ystep]], fontsize=8)
        ax.set_xlabel("%s%s" % (clabel, " (bin centres)" if cut_binned else ""))
        if c % ncols == 0:
            ax.set_ylabel("%s%s" % (rlabel, " (bin centres)" if ego_binned else ""))
        nc = int(np.sum(data[m]["crash"]))
        ax.set_title("%s: %d crashes / %d cases (%s)" % (LABEL[m], nc, len(data[m]["crash"]),
                                                           pct(nc, len(data[m]["crash"]))),
                     fontsize=10, color=COLOR[m], fontweight="bold")
    cb = fig.colorbar(im, ax=panels.tolist(), fraction=0.02, pad=0.01)
    cb.set_label("crash rate (% of the cell's cases)")
    if nrows > 1:
        fig.subplots_adjust(top=1.0 - 0.75 / fig.get_figheight())
    fig.suptitle(SUPTITLE[scenario.name] + ("" if with_text else "; white: no crash"), fontsize=11)
    save(fig, plt, path, caption)
    return rates, counts, egos, cuts


def worst_cells(scenario, models, rates, counts, egos, cuts):
    """One sentence: the worst cell per model and how many cells are crash-free."""
    import numpy as np
    parts = []
    for m in models:
        r = rates[m]
        if np.any(np.isfinite(r)) and np.nanmax(r) > 0:
            i, j = np.unravel_index(np.nanargmax(r), r.shape)
            zero = int(np.sum((counts[m] > 0) & (r == 0)))
            where = WHERE[scenario.name] % (egos[i], cuts[j])
            parts.append("%s worst cell %s at %.1f %% (%d of %d cells crash-free)" %
                         (LABEL[m], where, r[i, j], zero, int(np.sum(counts[m] > 0))))
        else:
            parts.append("%s: no crash in any cell" % LABEL[m])
    return "Highest crash rates: " + "; ".join(parts) + "."
