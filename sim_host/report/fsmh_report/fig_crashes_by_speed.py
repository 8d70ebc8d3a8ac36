"""Figure 7: crashes by speed per model, every scenario.

The comparison the public reference and the JRC papers make of FSM with the regulation's models (CC
human driver, RSS, Reg157), here with FSM-LC and FSM-H beside them: crash rate against the ego speed
(cut-in) or the common velocity (cut-out, car-following) as lines, and the counts as grouped bars.
"""

from .common import pct
from .paper import crash_table
from .plotting import save
from .scenarios import COLOR, LABEL, LATERAL_MODELS, LINESTYLE, MARKER

FILE = "fig7_crashes_by_speed.png"
TITLE = "Crashes by speed, every model."


def caption(scenario, models, run, mlist):
    fam = [m for m in models if m in ("fsm", "fsm-lc", "fsm-h")]
    ref = [m for m in models if m not in fam]
    styles = []
    if fam:
        styles.append("%s solid%s" % (", ".join(LABEL[m] for m in fam), " (FSM-H thickest)" if "fsm-h" in fam else ""))
    if ref:
        styles.append("the regulation's reference models %s dashed" % ", ".join(LABEL[m] for m in ref))
    return ("Crashes of the ego by %s in %s, per model: crash rate (top, %% of that speed's cases) and crash "
            "count (bottom, grouped bars, one per model in the legend's order, the reference models hatched); %s. The x tick labels give each "
            "speed's cases per model. Counts from summary.json (checked against cases.csv). Sweep: %s; models %s." %
            (scenario.speed_label.replace(" (km/h)", ""), scenario.title, "; ".join(styles), run, mlist))


def draw(plt, summary, path, caption, scenario):
    import numpy as np
    models, rows = crash_table(summary)
    x = np.arange(len(rows))
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(max(9.0, 0.75 * len(rows) + 4.0), 8.6), sharex=True,
                                  gridspec_kw={"height_ratios": [1.35, 1.0], "hspace": 0.08})
    w = 0.8 / max(1, len(models))
    rmax, kmax = 0.0, 0.0
    for i, m in enumerate(models):
        k = np.array([vals[m][0] if m in vals else np.nan for _, _, vals in rows], float)
        n = np.array([cases if (cases and m in vals) else np.nan for _, cases, vals in rows], float)
        with np.errstate(invalid="ignore", divide="ignore"):
            rate = 100.0 * k / n
        st = summary["models"][m]
        thick = 2.8 if m == "fsm-h" else (2.0 if m in LATERAL_MODELS or m == "fsm" else 1.6)
        ax.plot(x, rate, color=COLOR[m], ls=LINESTYLE[m], marker=MARKER[m], lw=thick, ms=6 if m == "fsm-h" else 5,
                label="%s: %d crashes of %d cases (%s)" % (LABEL[m], st["crashes"], st["cases"],
                                                           pct(st["crashes"], st["cases"])), zorder=4 if m == "fsm-h" else 3)
        ax2.bar(x - 0.4 + (i + 0.5) * w, k, w, color=COLOR[m], edgecolor="white", lw=0.3,
                hatch="//" if LINESTYLE[m] != "-" else None, label=LABEL[m])
        if np.any(np.isfinite(rate)):
            rmax = max(rmax, float(np.nanmax(rate)))
        if np.any(np.isfinite(k)):
            kmax = max(kmax, float(np.nanmax(k)))
    ax.set_ylim(0, max(rmax * 1.15, 1.0))
    ax2.set_ylim(0, max(kmax * 1.12, 1.0))
    ax.set_ylabel("crash rate (% of that speed's cases)")
    ax2.set_ylabel("crashes")
    ax2.set_xticks(x)
    ax2.set_xticklabels(["%g\n(%s)" % (v, "—" if c is None else "%d" % c) for v, c, _ in rows], fontsize=8)
    ax2.set_xlabel("%s; in brackets: cases per model" % scenario.speed_label)
    # One legend, beside the plot (the bars use the same colours, the references hatched).
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5, framealpha=0.92)
    for a in (ax, ax2):
        a.grid(True, axis="y", alpha=0.3)
    ax.set_title("Crashes by %s per model, %s" % (scenario.speed_label.replace(" (km/h)", ""), scenario.title),
                 fontsize=11)
    save(fig, plt, path, caption)
