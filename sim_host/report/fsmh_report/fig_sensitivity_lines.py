"""Sensitivity, one varied quantity: crashes against it, one line per model.

The figure the issue asks for the paper's open questions (FSM-H's crashes against tau_check_lane from
0 to 1 s, against tau from 0.5 to 1.5 s): crash rate (top, with the counts at the points) and the median
relative impact speed of the crashes (bottom) at each value of the one --vary axis.
"""

from .plotting import no_data, save
from .scenarios import COLOR, LABEL, LINESTYLE, MARKER

FILE = "sensitivity_lines.png"
TITLE = "Crashes against the varied quantity, per model."


def caption(study, run):
    a = study.axes[0]
    return ("Crash rate (top, %% of the setting's cases; the numbers are the crash counts) and median relative "
            "impact speed of the crashes (bottom) against %s, one line per model, from sensitivity.csv. "
            "Study: %s." % (a.label(), run))


def series(study, model, key):
    """(x, y) of one model over the single axis, in the axis's order; None values dropped."""
    xs, ys = [], []
    for s in range(study.settings):
        r = study.rows[(s, model)]
        if r[key] is not None:
            xs.append(r["values"][0])
            ys.append(r[key])
    return xs, ys


def draw(plt, study, path, caption_text):
    a = study.axes[0]
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8.6, 7.4), sharex=True,
                                  gridspec_kw={"height_ratios": [1.4, 1.0], "hspace": 0.08})
    any_impact = False
    for m in study.models:
        xs, rate = series(study, m, "crash_rate")
        _, crashes = series(study, m, "crashes")
        thick = 2.6 if m == "fsm-h" else 1.8
        ax.plot(xs, [100.0 * v for v in rate], color=COLOR[m], ls=LINESTYLE[m], marker=MARKER[m], lw=thick,
                label=LABEL[m])
        # FSM-LC's counts below its line, the others above: where two models' lines meet, both stay legible.
        dy = -13 if m == "fsm-lc" else 6
        for x, r, k in zip(xs, rate, crashes):
            ax.annotate("%d" % k, (x, 100.0 * r), textcoords="offset points", xytext=(0, dy), ha="center",
                        fontsize=7, color=COLOR[m])
        xi, imp = series(study, m, "median_impact_speed_rel")
        if imp:
            any_impact = True
            ax2.plot(xi, imp, color=COLOR[m], ls=LINESTYLE[m], marker=MARKER[m], lw=thick, label=LABEL[m])
    ax.set_ylabel("crash rate (% of cases)")
    ax.set_ylim(bottom=0)
    ax.legend(loc="best", fontsize=8.5)
    ax.set_title("Crashes against %s (%d cases per setting)" % (a.label(), study.rows[(0, study.models[0])]["cases"]))
    if not any_impact:
        no_data(ax2, "no crash in any setting")
    ax2.set_ylabel("median impact speed (m/s)")
    ax2.set_xlabel(a.label())
    for x in (ax, ax2):
        x.grid(True, alpha=0.3)
    save(fig, plt, path, caption_text)
