"""Figure 8 (cut-in only): the minimum TTC of each case, per model.

min_ttc is the reference's two-dimensional TTC, capped at 4 s (docs/reference-simulation.md, "Outputs
per case"); the reference computes no TTC in the cut-out or the car-following, so fsmh-sim leaves the
column empty there and this figure is for the cut-in only.
"""

from .common import models_run
from .plotting import no_data, save
from .scenarios import COLOR, LABEL, LINESTYLE

FILE = "fig8_min_ttc.png"
TITLE = "Minimum TTC per case."
TTC_CAP_S = 4.0  # the reference's cap on both TTC components


def caption(run, mlist):
    return ("Minimum TTC of each case of the UN R157 cut-in (the reference's two-dimensional TTC: the larger of "
            "the longitudinal and the lateral TTC, each capped at 4 s, minimised over the run): empirical "
            "cumulative distribution over all cases per model (left; a crash has min TTC 0, and a case never "
            "closer than 4 s stays at 4) and box plots (right: median, Q1–Q3, whiskers 5–95 %%, the mean as a "
            "diamond). Higher is safer. Sweep: %s; models %s." % (run, mlist))


def draw(plt, summary, data, path, caption):
    import numpy as np
    models = models_run(summary)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13.5, 5.6), gridspec_kw={"width_ratios": [1.6, 1.0], "wspace": 0.18})
    boxes, names, colors = [], [], []
    for m in models:
        v = data[m]["min_ttc"]
        v = np.sort(v[np.isfinite(v)])
        if v.size == 0:
            continue
        ax.step(np.concatenate([[0.0], v, [TTC_CAP_S + 0.2]]),
                np.concatenate([[0.0], np.arange(1, v.size + 1) / v.size, [1.0]]), where="post", color=COLOR[m],
                ls=LINESTYLE[m], lw=2.6 if m == "fsm-h" else 1.8,
                label="%s: median %.2f s, %.1f %% below 1 s, %.1f %% at the cap" % (
                    LABEL[m], float(np.median(v)), 100.0 * float(np.mean(v < 1.0)),
                    100.0 * float(np.mean(v >= TTC_CAP_S))))
        boxes.append(v)
        names.append(LABEL[m])
        colors.append(COLOR[m])
    if not boxes:
        no_data(ax, "no min TTC in cases.csv")
        no_data(ax2, "no min TTC in cases.csv")
    else:
        bp = ax2.boxplot(boxes, whis=(5, 95), showfliers=False, showmeans=True, patch_artist=True,
                         meanprops={"marker": "D", "markerfacecolor": "white", "markeredgecolor": "k", "ms": 5},
                         medianprops={"color": "k", "lw": 1.6})
        for patch, c in zip(bp["boxes"], colors):
            patch.set_facecolor(c)
            patch.set_alpha(0.55)
        ax2.set_xticks(range(1, len(names) + 1))
        ax2.set_xticklabels(names, rotation=20)
    ax.set_xlim(0, TTC_CAP_S + 0.2)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("minimum TTC over the case (s; 4 s cap)")
    ax.set_ylabel("cumulative fraction of cases")
    ax.legend(loc="lower right", fontsize=8.5, framealpha=0.92)  # below the curves' plateau before the cap
    ax2.set_ylim(-0.1, TTC_CAP_S + 0.2)
    ax2.set_ylabel("minimum TTC (s)")
    for a in (ax, ax2):
        a.grid(True, alpha=0.3)
    fig.suptitle("Minimum TTC per case in the cut-in: the lower the curve at small TTC, the fewer close calls",
                 fontsize=11)
    save(fig, plt, path, caption)
