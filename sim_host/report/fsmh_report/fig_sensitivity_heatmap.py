"""Sensitivity, two varied quantities: a heatmap of crashes per model.

One panel per model: the first --vary axis down, the second across, each cell coloured by the crash
rate and labelled with the crash count; one colour scale for every panel so the models compare.
"""

from .plotting import hide_unused, panel_grid, save
from .scenarios import LABEL

FILE = "sensitivity_heatmap.png"
TITLE = "Crashes over two varied quantities, per model."


def caption(study, run):
    a, b = study.axes[0], study.axes[1]
    return ("Crash count in every cell (colour: crash rate, one scale for all panels) over %s (rows) and %s "
            "(columns), one panel per model, from sensitivity.csv. Study: %s." % (a.label(), b.label(), run))


def grid(study, model):
    """rows x columns of crash counts and rates; the settings enumerate the last axis fastest."""
    import numpy as np
    na, nb = len(study.axes[0].values), len(study.axes[1].values)
    k = np.zeros((na, nb))
    r = np.zeros((na, nb))
    for s in range(study.settings):
        row = study.rows[(s, model)]
        i = study.axes[0].values.index(row["values"][0])
        j = study.axes[1].values.index(row["values"][1])
        k[i, j] = row["crashes"]
        r[i, j] = 100.0 * row["crash_rate"]
    return k, r


def draw(plt, study, path, caption_text):
    a, b = study.axes[0], study.axes[1]
    nr, nc = panel_grid(len(study.models))
    fig, axes = plt.subplots(nr, nc, figsize=(4.4 * nc + 1.2, 3.8 * nr + 0.6), squeeze=False)
    panels = hide_unused(axes, len(study.models))
    grids = {m: grid(study, m) for m in study.models}
    vmax = max(max(float(r.max()) for _, r in grids.values()), 1e-9)
    im = None
    for ax, m in zip(panels, study.models):
        k, r = grids[m]
        im = ax.imshow(r, origin="lower", aspect="auto", cmap="viridis", vmin=0.0, vmax=vmax)
        for i in range(k.shape[0]):
            for j in range(k.shape[1]):
                ax.text(j, i, "%d" % k[i, j], ha="center", va="center", fontsize=7,
                        color="white" if r[i, j] < 0.6 * vmax else "black")
        ax.set_xticks(range(len(b.values)))
        ax.set_xticklabels(["%g" % v for v in b.values], fontsize=7, rotation=45 if len(b.values) > 8 else 0)
        ax.set_yticks(range(len(a.values)))
        ax.set_yticklabels(["%g" % v for v in a.values], fontsize=7)
        ax.set_xlabel(b.label())
        ax.set_ylabel(a.label())
        ax.set_title(LABEL[m])
    cb = fig.colorbar(im, ax=list(panels), shrink=0.85)
    cb.set_label("crash rate (% of cases)")
    save(fig, plt, path, caption_text)
