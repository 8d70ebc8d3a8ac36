"""Figure 4: TTC at FSM-H's brake-to-steer switch (only FSM-H switches; the other models never do)."""

import math

from .common import f2, quantiles
from .plotting import no_data, save
from .scenarios import COLOR

FILE = "fig4_switch_ttc.png"
TITLE = "TTC at the brake-to-steer switch."


def caption(scenario, with_paper, run):
    if scenario.name == "cut-in" and with_paper:
        return ("TTC (bumper gap / Δu, s) at FSM-H's first evasive tick, i.e. at its brake-to-steer switch, over "
                "every FSM-H case that steered: histogram (0.05 s bins), fsmh median (solid) and the paper's "
                "median 3.08 s (dashed); bars at the top: Q1–Q3 of fsmh and of the paper (2.50–3.72 s). A "
                "negative TTC means the bumper gap is already negative (the cut-in is partly alongside) when "
                "steering starts. Sweep: %s." % run)
    return ("TTC (bumper gap / Δu, s) at FSM-H's first evasive tick, i.e. at its brake-to-steer switch, over "
            "every FSM-H case of %s that steered: histogram (0.05 s bins), median (solid line), Q1–Q3 (bar at "
            "the top). The gap is to the vehicle FSM-H reacts to (%s). The paper reports this TTC for its "
            "cut-in only. Sweep: %s." % (scenario.title, scenario.other_vehicle if scenario.name != "cut-out" else
                                         "the stopped car, or the cut-out vehicle once that has hit it", run))


def draw(plt, summary, data, path, caption, notes, with_paper=True):
    import numpy as np
    fig, ax = plt.subplots(figsize=(11, 5.6))
    pst = (summary.get("paper") or {}).get("switch_ttc", {}) if with_paper else {}
    q = None
    hi_ref = max([pst.get(k, 0.0) for k in ("median", "q3")] + [0.0])
    ytop = 1.0
    if "fsm-h" not in data:
        no_data(ax, "FSM-H is not in this sweep")
        notes.append("FSM-H is not in this sweep: no switch TTC.")
        x0, x1 = 0.0, max(5.0, hi_ref + 0.5)
    else:
        v = data["fsm-h"]["switch_ttc"]
        v = v[np.isfinite(v)]
        q = quantiles(v)
        if q is None:
            no_data(ax, "FSM-H never switched from braking to steering in this sweep")
            notes.append("FSM-H never switched from braking to steering in this sweep: the switch-TTC figure is "
                         "empty.")
            x0, x1 = 0.0, max(5.0, hi_ref + 0.5)
        else:
            x0 = min(0.0, q["min"] - 0.1)
            x1 = max(q["max"], hi_ref) + 0.4
            bins = np.arange(math.floor(x0 * 20) / 20.0, x1 + 0.05, 0.05)
            h, _, _ = ax.hist(v, bins=bins, density=True, histtype="stepfilled", color=COLOR["fsm-h"], alpha=0.35,
                              edgecolor=COLOR["fsm-h"], lw=0.8, label="FSM-H, %d switches (0.05 s bins)" % q["n"])
            ytop = float(np.max(h))
            ax.axvline(q["median"], color=COLOR["fsm-h"], lw=2.2, label="fsmh median %.2f s (mean %.2f)" %
                       (q["median"], q["mean"]))
    yb = ytop * 1.12
    if q is not None:
        ax.plot([q["q1"], q["q3"]], [yb, yb], color=COLOR["fsm-h"], lw=7, solid_capstyle="butt", alpha=0.8,
                label="fsmh Q1–Q3 %.2f–%.2f s" % (q["q1"], q["q3"]))
        ax.plot([q["median"]], [yb], marker="|", ms=16, mew=2.5, color="k")
    if "median" in pst:
        ax.axvline(pst["median"], color="k", lw=2.0, ls="--", label="paper median %.2f s (mean %s)" %
                   (pst["median"], f2(pst.get("mean"))))
    if "q1" in pst and "q3" in pst:
        ax.plot([pst["q1"], pst["q3"]], [yb, yb], color="#555555", lw=7, solid_capstyle="butt", alpha=0.6,
                label="paper Q1–Q3 %.2f–%.2f s" % (pst["q1"], pst["q3"]))
        if "median" in pst:
            ax.plot([pst["median"]], [yb], marker="|", ms=16, mew=2.5, color="k")
    ax.set_ylim(0, ytop * 1.25)
    ax.set_xlim(x0, x1)
    ax.set_xlabel("TTC at FSM-H's brake-to-steer switch: bumper gap / Δu at the first evasive tick (s)")
    ax.set_ylabel("density (1/s)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=9, bbox_to_anchor=(0.0, 0.86))
    ax.set_title("When FSM-H hands over from braking to steering (bars at the top: Q1–Q3, tick: median)",
                 fontsize=11)
    save(fig, plt, path, caption)
    return q
