"""Figure 9 (cut-out only): which vehicle the ego hit, and the cut-out vehicle's own crashes.

In the cut-out the vehicle ahead of the ego changes lanes and uncovers a stopped car; it may itself
hit that car (crash_front), and the ego may then hit the cut-out vehicle (frozen where it stopped) or
the stopped car (crash_with; docs/reference-simulation.md "The cut-out").
"""

from .common import models_run
from .plotting import panel_grid, rate_by_speed, save
from .scenarios import COLOR, LABEL

FILE = "fig9_cut_out_vehicles.png"
TITLE = "The cut-out: which vehicle the ego hit, and the cut-out vehicle's own crashes."
HIT_CUT_OUT = "#d6604d"
HIT_STOPPED = "#4393c3"
FRONT = "#222222"


def caption(run, mlist):
    return ("The UN R157 cut-out, per model. Top: counts over the sweep of the ego's crashes into the cut-out "
            "vehicle and into the stopped car (crash_with), and of the cut-out vehicle's own crashes into the "
            "stopped car (crash_front). Below, one panel per model, by velocity: the ego's crash rate split by the "
            "vehicle hit (stacked bars, %% of that velocity's cases) and the rate at which the cut-out vehicle hit "
            "the stopped car (black line). The cut-out vehicle's crash does not depend on the ego's model, except "
            "that a run ends when the ego stands still, so a model that stops early records fewer of them. "
            "Sweep: %s; models %s." % (run, mlist))


def counts(d):
    """(ego hit the cut-out vehicle, ego hit the stopped car, cut-out vehicle hit the stopped car)."""
    import numpy as np
    return (int(np.sum(d["crash_with"] == "cut_out")), int(np.sum(d["crash_with"] == "stopped")),
            int(np.sum(d["crash_front"])))


def draw(plt, summary, data, path, caption):
    import numpy as np
    models = models_run(summary)
    nrows, ncols = panel_grid(len(models))
    fig = plt.figure(figsize=(5.4 * ncols + 0.8, 4.0 + 3.7 * nrows))
    gs = fig.add_gridspec(nrows + 1, ncols, height_ratios=[1.0] + [1.0] * nrows, hspace=0.55, wspace=0.12,
                          top=1.0 - 0.8 / fig.get_figheight())
    top = fig.add_subplot(gs[0, :])
    x = np.arange(len(models))
    w = 0.26
    totals = [counts(data[m]) for m in models]
    for k, (name, color, hatch) in enumerate((("ego hit the cut-out vehicle", HIT_CUT_OUT, None),
                                              ("ego hit the stopped car", HIT_STOPPED, None),
                                              ("cut-out vehicle hit the stopped car", "white", "///"))):
        vals = [t[k] for t in totals]
        bars = top.bar(x + (k - 1) * w, vals, w, color=color, edgecolor=FRONT if hatch else "white", hatch=hatch,
                       lw=0.8, label=name)
        for b, v in zip(bars, vals):
            top.text(b.get_x() + b.get_width() / 2, b.get_height(), "%d" % v, ha="center", va="bottom", fontsize=7.5)
    top.set_xticks(x)
    top.set_xticklabels(["%s\n(%d cases)" % (LABEL[m], len(data[m]["crash"])) for m in models])
    for lab, m in zip(top.get_xticklabels(), models):
        lab.set_color(COLOR[m])
        lab.set_fontweight("bold")
    top.set_ylabel("cases")
    top.set_ylim(0, max([max(t) for t in totals] + [1]) * 1.35)
    top.legend(loc="upper left", fontsize=8.5, ncol=3, framealpha=0.92)
    top.grid(True, axis="y", alpha=0.3)
    top.set_title("Over the whole sweep", fontsize=10)

    speeds_all = np.unique(np.concatenate([data[m]["velocity"] for m in models]))
    ymax = 0.0
    panels = []
    for c, m in enumerate(models):
        ax = fig.add_subplot(gs[1 + c // ncols, c % ncols], sharey=panels[0] if panels else None)
        panels.append(ax)
        d = data[m]
        v, n, _ = rate_by_speed(d["velocity"], d["crash"])
        _, _, hit_c = rate_by_speed(d["velocity"], d["crash_with"] == "cut_out")
        _, _, hit_s = rate_by_speed(d["velocity"], d["crash_with"] == "stopped")
        _, _, front = rate_by_speed(d["velocity"], d["crash_front"])
        pos = np.searchsorted(speeds_all, v)
        rc, rs, rf = 100.0 * hit_c / n, 100.0 * hit_s / n, 100.0 * front / n
        ax.bar(pos, rc, 0.75, color=HIT_CUT_OUT, label="ego hit the cut-out vehicle")
        ax.bar(pos, rs, 0.75, bottom=rc, color=HIT_STOPPED, label="ego hit the stopped car")
        ax.plot(pos, rf, color=FRONT, marker=".", lw=1.4, label="cut-out vehicle hit the stopped car")
        ymax = max(ymax, float(np.max(rc + rs)), float(np.max(rf)))
        step = max(1, int(np.ceil(len(speeds_all) / 7.0)))
        ax.set_xticks(range(0, len(speeds_all), step))
        ax.set_xticklabels(["%g" % s for s in speeds_all[::step]], fontsize=8)
        ax.set_xlim(-0.6, len(speeds_all) - 0.4)
        ax.set_xlabel("velocity (km/h)")
        if c % ncols == 0:
            ax.set_ylabel("% of that velocity's cases")
        else:
            ax.tick_params(labelleft=False)
        hc, hs, _ = counts(d)
        ax.set_title("%s: hit cut-out vehicle %d, stopped car %d" % (LABEL[m], hc, hs), fontsize=9.5,
                     color=COLOR[m], fontweight="bold")
        ax.grid(True, axis="y", alpha=0.3)
        if c == 0:
            ax.legend(loc="upper left", fontsize=7.5, framealpha=0.92)
    panels[0].set_ylim(0, max(ymax * 1.1, 1.0))
    fig.suptitle("The cut-out: which vehicle the ego hit, and how often the cut-out vehicle hit the stopped car",
                 fontsize=11.5, y=0.995)
    save(fig, plt, path, caption)
