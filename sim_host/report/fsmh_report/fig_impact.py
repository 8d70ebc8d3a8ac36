"""Figure 3: impact speed of the crashing cases, density and cumulative distribution per model."""

from .common import model_list_text
from .plotting import kde_1d, no_data, save
from .scenarios import COLOR, FSM_FAMILY, LABEL, LATERAL_MODELS, MODELS

FILE = "fig3_impact_speed.png"
TITLE = "Impact speed distribution."
# Drawing order: the lateral models on top of the braking-only references.
ORDER = ["fsm-h", "fsm-lc", "fsm", "cc-driver", "rss", "reg157"]
# Whose speed Δu subtracts from the ego's: in the cut-out the ego may hit either of two vehicles.
DU_OTHER = {"cut-in": "cut-in", "cut-out": "other", "car-following": "lead", "cut-in-occupied": "other"}


def caption(scenario, models, with_paper, run, mlist):
    if scenario.name == "cut-in" and all(m in FSM_FAMILY for m in models) and with_paper:
        return ("Impact speed (relative speed Δu at the first overlap, m/s) of the crashing cases: Gaussian "
                "KDE (top) and empirical cumulative distribution (bottom) per model, FSM-H and FSM-LC solid, FSM "
                "dashed for reference; vertical lines: medians, dotted: the paper's medians (FSM-H 16.1, FSM-LC "
                "18.1 m/s). FSM-LC never brakes, so its impact speeds are the initial relative speeds, which "
                "come in 10 km/h (2.78 m/s) steps: the steps of its cumulative curve. Sweep: %s; models %s." %
                (run, mlist))
    solid = [m for m in MODELS if m in models and m in LATERAL_MODELS]
    dashed = [m for m in MODELS if m in models and m not in LATERAL_MODELS]
    style = []
    if solid:
        style.append("%s solid" % model_list_text(solid))
    if dashed:
        style.append("%s dashed%s" % (model_list_text(dashed), " for reference" if solid else ""))
    text = ("Impact speed (relative speed Δu = u_ego − u_%s at the first overlap, m/s) of the crashing cases of %s: "
            "Gaussian KDE (top) and empirical cumulative distribution (bottom) per model, %s; vertical lines: "
            "medians" % (DU_OTHER[scenario.name], scenario.title, ", ".join(style)))
    if with_paper:
        text += ", dotted: the paper's medians (FSM-H 16.1, FSM-LC 18.1 m/s; its own 75,600-case grid)"
    text += "."
    if scenario.name == "cut-out":
        text += (" The vehicle hit is the cut-out vehicle (frozen where it hit the stopped car) or the stopped car: "
                 "both stand still, so Δu is the ego's own speed.")
    if scenario.name == "cut-in-occupied":
        text += (" The vehicle hit is the cut-in or a vehicle in an adjacent lane (cases.csv crash_with); every "
                 "occupancy setting is pooled.")
    if "fsm-lc" in models:
        text += " FSM-LC never brakes, so its impact speeds are initial relative speeds."
    return text + " Sweep: %s; models %s." % (run, mlist)


def draw(plt, summary, data, path, caption, notes, other="cut-in", with_paper=True):
    import numpy as np
    order = [m for m in ORDER if m in data]
    vals = {m: data[m]["impact_speed_rel"][data[m]["crash"]] for m in order}
    vals = {m: v[np.isfinite(v)] for m, v in vals.items()}
    allv = np.concatenate([v for v in vals.values()] + [np.array([0.0, 20.0])])
    x0, x1 = min(0.0, float(np.min(allv)) - 0.5), float(np.max(allv)) + 1.5
    grid = np.linspace(x0, x1, 600)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(11, 8.2), sharex=True, gridspec_kw={"height_ratios": [1.3, 1.0],
                                                                                       "hspace": 0.08})
    paper_med = (summary.get("paper") or {}).get("median_impact_speed", {}) if with_paper else {}
    ymax = 0.0
    for m in order:
        v = vals[m]
        ref = m not in LATERAL_MODELS
        if v.size == 0:
            ax.plot([], [], color=COLOR[m], label="%s: no crashes in this sweep" % LABEL[m])
            continue
        med = float(np.median(v))
        y = kde_1d(v, grid)
        lab = "%s (n = %d%s): median %.2f m/s" % (LABEL[m], v.size, ", for reference" if ref else "", med)
        if m in paper_med:
            lab += ", paper %.1f m/s (dotted)" % paper_med[m]
        if y is not None:
            ax.plot(grid, y, color=COLOR[m], lw=1.4 if ref else 2.2, ls="--" if ref else "-", label=lab)
            ymax = max(ymax, float(np.max(y)))
        else:
            ax.plot([], [], color=COLOR[m], label=lab + " (too few for a KDE)")
        xs = np.sort(v)
        ax2.step(np.concatenate([[x0], xs, [x1]]), np.concatenate([[0.0], np.arange(1, xs.size + 1) / xs.size, [1.0]]),
                 where="post", color=COLOR[m], lw=1.3 if ref else 2.0, ls="--" if ref else "-")
        for a in (ax, ax2):
            a.axvline(med, color=COLOR[m], lw=1.0 if ref else 1.6, ls="--" if ref else "-", alpha=0.9)
            if m in paper_med:
                a.axvline(paper_med[m], color=COLOR[m], lw=1.6, ls=":")
        ax2.plot([med], [0.5], marker="o", color=COLOR[m], ms=6, zorder=5)
    if ymax == 0.0:
        no_data(ax, "no crashes in this sweep: no impact speeds")
        ymax = 1.0
    ax.set_ylim(0, ymax * 1.35)
    ax2.axhline(0.5, color="#888888", lw=0.8)
    ax2.set_ylim(0, 1.02)
    ax.set_xlim(x0, x1)
    ax2.set_xlabel("impact speed: relative speed Δu = u_ego − u_%s at the first overlap (m/s)" % other)
    ax.set_ylabel("density (1/(m/s)), Gaussian KDE")
    ax2.set_ylabel("cumulative fraction of crashes")
    ax.legend(loc="upper left", fontsize=8.5)
    for a in (ax, ax2):
        a.grid(True, alpha=0.3)
    ax.set_title("Impact speed of the crashing cases: density (top) and cumulative distribution (bottom; "
                 "medians where it crosses 0.5)", fontsize=10.5)
    save(fig, plt, path, caption)
