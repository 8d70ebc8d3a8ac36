"""Figure 6 (cut-in with the paper's ego speeds): crashes by ego speed next to the paper's Table II."""

from .common import models_run, pct
from .paper import crash_table, paper_column, paper_full_grid
from .plotting import save
from .scenarios import COLOR, LABEL, PAPER_CASES_BY_EGO

FILE = "fig6_crash_table.png"
TITLE = "Crashes by ego speed, fsmh next to the paper."


def paper_models(summary):
    """The sweep's models the paper reports (FSM, FSM-LC, FSM-H)."""
    return [m for m in models_run(summary) if paper_column(summary, m) is not None]


def caption(summary, run, mlist):
    return ("Crashes by ego speed (bars: fsmh, solid; the paper's Table II, hatched; %s) with fsmh / paper "
            "above each pair. Sweep: %s; models %s." %
            ("counts" if paper_full_grid(summary) else
             "as rates per case since this sweep is not the full paper grid", run, mlist))


def draw(plt, summary, path, caption):
    import numpy as np
    models, rows = crash_table(summary, paper_models(summary))
    full = paper_full_grid(summary)
    fig, axes = plt.subplots(1, len(models), figsize=(5.2 * len(models), 5.0), sharey=True, squeeze=False)
    x = np.arange(len(rows))
    w = 0.38
    ymax = 0.0
    for c, m in enumerate(models):
        ax = axes[0, c]
        ours, paper = [], []
        for ego, cases, vals in rows:
            k, p = vals.get(m, (0, None))
            if full:
                ours.append(k)
                paper.append(np.nan if p is None else p)
            else:
                ours.append(100.0 * k / cases if cases else np.nan)
                pc = PAPER_CASES_BY_EGO.get(ego)
                paper.append(np.nan if (p is None or not pc) else 100.0 * p / pc)
        ours, paper = np.array(ours, float), np.array(paper, float)
        ax.bar(x - w / 2, ours, w, color=COLOR[m], label="fsmh")
        ax.bar(x + w / 2, paper, w, facecolor="white", edgecolor=COLOR[m], hatch="///", lw=1.2, label="paper")
        for i in range(len(rows)):
            if np.isfinite(paper[i]) and paper[i] > 0:
                top = max(ours[i], paper[i])
                ax.text(x[i], top, "%.2f" % (ours[i] / paper[i]), ha="center", va="bottom", fontsize=7.5,
                        color="#333333")
        ymax = max(ymax, float(np.nanmax(np.concatenate([ours, paper, [0.0]]))))
        ax.set_xticks(x)
        ax.set_xticklabels(["%g" % r[0] for r in rows])
        ax.set_xlabel("ego speed (km/h)")
        st = summary["models"][m]
        col = paper_column(summary, m)
        ptot = summary["paper"]["totals"][col] if col is not None else None
        if full:
            ttl = "%s: %d crashes | paper %s" % (LABEL[m], st["crashes"], "—" if ptot is None else str(ptot))
            if ptot:
                ttl += " (ratio %.2f)" % (st["crashes"] / ptot)
        else:
            ttl = "%s: %s of %d cases | paper %s" % (LABEL[m], pct(st["crashes"], st["cases"]), st["cases"],
                                                    "—" if ptot is None else pct(ptot, 75600))
        ax.set_title(ttl, fontsize=10, color=COLOR[m], fontweight="bold")
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(loc="upper left", fontsize=9)
        if c == 0:
            ax.set_ylabel("crashes (of that ego speed's cases)" if full else "crash rate (% of that ego speed's cases)")
    axes[0, 0].set_ylim(0, ymax * 1.12 + 1e-9)
    fig.suptitle("Crashes by ego speed, fsmh next to the paper's Table II%s; numbers above the bars: fsmh / paper" %
                 ("" if full else " (as rates: this sweep is not the full paper grid)"), fontsize=11)
    save(fig, plt, path, caption)
