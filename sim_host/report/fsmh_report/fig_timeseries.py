"""Figure 1: the illustrative hard cut-in over time (a_x, a_y, the model's two metrics, the phase)."""

from .illustrative import metric_pair, outcome_text
from .plotting import save
from .scenarios import COLOR, LABEL, MODELS, PHASE_COLOR, PHASES

FILE = "fig1_illustrative_timeseries.png"
TITLE = "The illustrative case over time."


def caption(case_txt, case_src, run):
    return ("Illustrative hard cut-in (%s): %s. Columns: models; rows: longitudinal and lateral "
            "acceleration (applied; commanded dashed where it differs), the model's two fuzzy metrics "
            "(FSM: PFS, CFS; FSM-LC: PFS-LC, CFS-LC; FSM-H: PFS, CFS-LC) and the phase. Vertical lines: "
            "cut-in start, risk perceived, steering start / brake-to-steer switch, collision (first "
            "overlap). Sweep for context: %s." % (case_txt, case_src, run))


def draw(plt, traces, events, path, caption):
    import numpy as np
    from matplotlib.patches import Patch
    models = [m for m in MODELS if m in traces]
    ncol = len(models)
    t_end = 0.0
    for m in models:
        t, ev = traces[m], events[m]
        last = max([i for i in (ev["last_active"], ev["collision"]) if i is not None] or [0])
        t_end = max(t_end, t["time_s"][min(last, ev["n"] - 1)] + 1.0)
    t_end = min(max(t_end, 3.0), max(traces[m]["time_s"][-1] for m in models))

    fig, axes = plt.subplots(4, ncol, figsize=(5.4 * ncol, 9.6), sharex=True, squeeze=False,
                             gridspec_kw={"height_ratios": [2.2, 2.2, 2.2, 0.55], "hspace": 0.12, "wspace": 0.08})
    ax_lim = [0.0, 0.0]
    ay_lim = [0.0, 0.0]
    for m in models:
        t = traces[m]
        for k, lim in (("ax", ax_lim), ("ay", ay_lim)):
            v = np.concatenate([t["ego_%s_mps2" % k], t["cmd_%s_mps2" % k]])
            lim[0] = min(lim[0], float(np.min(v)))
            lim[1] = max(lim[1], float(np.max(v)))

    for c, m in enumerate(models):
        t, ev = traces[m], events[m]
        ts = t["time_s"]
        col = COLOR[m]
        a0, a1, a2, a3 = axes[:, c]
        for ax, k, lim, name in ((a0, "ax", ax_lim, "a_x"), (a1, "ay", ay_lim, "a_y")):
            applied = t["ego_%s_mps2" % k]
            cmd = t["cmd_%s_mps2" % k]
            ax.step(ts, applied, where="post", color=col, lw=1.8, label="%s applied" % name)
            if np.max(np.abs(applied - cmd)) > 1e-9:
                ax.step(ts, cmd, where="post", color="k", lw=1.0, ls="--", label="%s commanded" % name)
            ax.axhline(0, color="#999999", lw=0.6)
            pad = 0.08 * (lim[1] - lim[0] + 1e-9)
            ax.set_ylim(lim[0] - pad - 0.3, lim[1] + pad + 0.3)
        a0.set_title("%s: %s" % (LABEL[m], outcome_text(m, ev, t)), fontsize=9.5, color=col, fontweight="bold",
                     pad=26)
        for (key, name), style in zip(metric_pair(m), ("-", "--")):
            a2.step(ts, t[key], where="post", lw=1.6, ls=style, label=name,
                    color=col if style == "-" else "#333333")
        a2.axhline(0, color="#999999", lw=0.6)
        a2.set_ylim(-1.12, 1.12)
        a2.legend(loc="lower left", fontsize=8, ncol=2, framealpha=0.9)
        if m != "fsm":
            a2.text(0.99, 0.03, "CFS-LC < 0: lateral completion", transform=a2.transAxes, ha="right",
                    va="bottom", fontsize=7, color="#555555")
        # Phase strip.
        ph = t["phase"]
        dt = ts[1] - ts[0]
        start = 0
        for i in range(1, len(ph) + 1):
            if i == len(ph) or ph[i] != ph[start]:
                a3.broken_barh([(ts[start], (ts[i - 1] - ts[start]) + dt)], (0, 1),
                               facecolors=PHASE_COLOR[ph[start]], edgecolor="none")
                start = i
        a3.set_ylim(0, 1)
        a3.set_yticks([])
        a3.set_xlabel("time from simulation start (s)")
        # Event markers on every row.
        marks = []
        if ev["cutin"] is not None:
            marks.append((ts[ev["cutin"]], "cut-in starts", "#777777", ":"))
        if ev["trigger"] is not None:
            marks.append((ts[ev["trigger"]], "risk perceived", "#b8860b", ":"))
        if ev["switch"] is not None:
            marks.append((ts[ev["switch"]], "brake→steer switch" if m == "fsm-h" else "steering starts",
                          "#2ca25f", "--"))
        if ev["collision"] is not None:
            marks.append((ts[ev["collision"]], "COLLISION", "#d00000", "-"))
        for x, name, mc, ls in marks:
            for ax in (a0, a1, a2, a3):
                ax.axvline(x, color=mc, ls=ls, lw=1.3 if name == "COLLISION" else 1.0)
            a0.annotate(name, xy=(x, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -3),
                        textcoords="offset points", rotation=90, ha="left", va="top", fontsize=7.5, color=mc,
                        fontweight="bold" if name == "COLLISION" else "normal")
        if ev["collision"] is not None:
            i = ev["collision"]
            a0.plot([ts[i]], [t["ego_ax_mps2"][i]], marker="X", ms=10, color="#d00000", zorder=5)
            for ax in (a0, a1, a2):
                ax.axvspan(ts[i], t_end, color="#000000", alpha=0.06, lw=0)
            a1.text(0.5 * (ts[i] + t_end), 0.97, "after the first overlap\n(the simulation runs on)",
                    transform=a1.get_xaxis_transform(), ha="center", va="top", fontsize=7, color="#555555")
        for ax in (a0, a1, a2):
            ax.grid(True, alpha=0.3)
        a0.legend(loc="lower right", fontsize=8)
        a1.legend(loc="lower right", fontsize=8)
        if c == 0:
            a0.set_ylabel("a_x (m/s²)")
            a1.set_ylabel("a_y (m/s²)\n(+ = left)")
            a2.set_ylabel("fuzzy metric (–)")
            a3.set_ylabel("phase", rotation=0, ha="right", va="center")
        else:
            for ax in (a0, a1, a2):
                ax.tick_params(labelleft=False)
        a0.set_xlim(0, t_end)
        if ev["cutin"] is not None:
            tc = ts[ev["cutin"]]
            sec = a0.secondary_xaxis("top", functions=(lambda x, tc=tc: x - tc, lambda x, tc=tc: x + tc))
            sec.set_xlabel("time from cut-in start (s)", fontsize=8)
            sec.tick_params(labelsize=8)
    # Share the y ranges across columns.
    for r in range(3):
        lo = min(axes[r, c].get_ylim()[0] for c in range(ncol))
        hi = max(axes[r, c].get_ylim()[1] for c in range(ncol))
        for c in range(ncol):
            axes[r, c].set_ylim(lo, hi)
    handles = [Patch(facecolor=PHASE_COLOR[p], edgecolor="#888888", label=p) for p in PHASES
               if any(p in traces[m]["phase"] for m in models)]
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=8.5,
               bbox_to_anchor=(0.5, 0.035), frameon=False)
    fig.subplots_adjust(bottom=0.09, top=0.88)
    fig.suptitle("Illustrative hard cut-in: command, metrics and phase per model", fontsize=12, y=0.99)
    save(fig, plt, path, caption)
