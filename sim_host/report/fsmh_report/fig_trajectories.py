"""Figure 1b: the illustrative hard cut-in in the plane, vehicles to scale."""

from .illustrative import outcome_text
from .plotting import save
from .scenarios import COLOR, CUTIN_COLOR, LABEL, LANE_WIDTH_M, MODELS, VEH_LENGTH_M, VEH_WIDTH_M

FILE = "fig1b_illustrative_trajectories.png"
TITLE = "The illustrative case in the plane."


def caption(case_txt, case_src, run):
    return ("Illustrative hard cut-in (%s): %s. Ego (model colour) and cut-in (red) drawn as 4.3 m x "
            "1.9 m rectangles at the labelled instants, centre paths as lines (up to the collision for "
            "a crash; the hatched rectangle and the star mark it); lane lines 3.5 m apart. The y axis "
            "is stretched 3x relative to x; both axes are in metres. Sweep for context: %s." %
            (case_txt, case_src, run))


def draw_vehicle(ax, x, y, color, alpha, lw=1.2, hatch=None, z=3):
    from matplotlib.patches import Rectangle
    r = Rectangle((x - VEH_LENGTH_M / 2, y - VEH_WIDTH_M / 2), VEH_LENGTH_M, VEH_WIDTH_M, facecolor=color,
                  alpha=alpha, edgecolor="k", lw=lw, hatch=hatch, zorder=z)
    ax.add_patch(r)


def draw(plt, traces, events, path, caption, y_exag=3.0):
    import numpy as np
    models = [m for m in MODELS if m in traces]
    instants = {}
    x_lo, x_hi = float("inf"), -float("inf")
    y_lo, y_hi = -LANE_WIDTH_M * 1.5 - 0.6, LANE_WIDTH_M * 1.5 + 0.6
    for m in models:
        t, ev = traces[m], events[m]
        cand = [("cut-in starts", ev["cutin"]), ("reaction", ev["react"]), ("switch", ev["switch"])]
        if ev["collision"] is not None:
            cand.append(("collision", ev["collision"]))
        else:
            cand.append(("side by side", ev["side_gap_i"] if ev["side_gap_i"] is not None else ev["alongside"]))
        picked = []
        for name, i in cand:
            if i is None:
                continue
            if picked and abs(t["time_s"][i] - t["time_s"][picked[-1][1]]) < 0.25:
                continue
            picked.append((name, i))
        instants[m] = picked
        lo_i = picked[0][1]
        hi_i = max(i for _, i in picked)
        x_lo = min(x_lo, float(t["ego_x_m"][lo_i]) - 12)
        x_hi = max(x_hi, float(max(t["ego_x_m"][hi_i], t["cut_x_m"][hi_i])) + 14)
        y_lo = min(y_lo, float(np.min(t["ego_y_m"][lo_i:hi_i + 1])) - 1.5)
        y_hi = max(y_hi, float(np.max(t["cut_y_m"][lo_i:hi_i + 1])) + 1.5)

    width_in = 15.0
    panel_h = (y_hi - y_lo) * y_exag / (x_hi - x_lo) * width_in * 0.86 + 0.55
    fig, axes = plt.subplots(len(models), 1, figsize=(width_in, panel_h * len(models) + 1.0), sharex=True,
                             squeeze=False)
    for r, m in enumerate(models):
        ax = axes[r, 0]
        t, ev = traces[m], events[m]
        # Lanes: ego lane centred at y = 0, the cut-in's lane on the left (+y), a free lane on the right.
        for yb in (-1.5 * LANE_WIDTH_M, 1.5 * LANE_WIDTH_M):
            ax.axhline(yb, color="#444444", lw=1.4)
        for yb in (-0.5 * LANE_WIDTH_M, 0.5 * LANE_WIDTH_M):
            ax.axhline(yb, color="#888888", lw=1.0, ls=(0, (6, 6)))
        ax.axhspan(-1.5 * LANE_WIDTH_M, 1.5 * LANE_WIDTH_M, color="#f7f7f7", zorder=0)
        end = ev["collision"] if ev["collision"] is not None else ev["n"] - 1
        ax.plot(t["ego_x_m"][:end + 1], t["ego_y_m"][:end + 1], color=COLOR[m], lw=1.6, label="ego centre")
        ax.plot(t["cut_x_m"][:end + 1], t["cut_y_m"][:end + 1], color=CUTIN_COLOR, lw=1.2, ls="--",
                label="cut-in centre")
        pk = instants[m]
        for k, (name, i) in enumerate(pk):
            alpha = 0.30 + 0.55 * (k + 1) / len(pk)
            ex, ey, cx, cy = t["ego_x_m"][i], t["ego_y_m"][i], t["cut_x_m"][i], t["cut_y_m"][i]
            draw_vehicle(ax, ex, ey, COLOR[m], alpha)
            draw_vehicle(ax, cx, cy, CUTIN_COLOR, alpha * 0.8, hatch="///" if name == "collision" else None)
            label = "%s\nt = %.1f s" % (name, t["time_s"][i])
            if name == "side by side" and ev["side_gap"] is not None:
                label += "\nlateral gap %.2f m" % ev["side_gap"]
            ax.annotate(label, xy=(ex, ey - VEH_WIDTH_M / 2), xytext=(0, -3), textcoords="offset points",
                        ha="center", va="top", fontsize=7, color=COLOR[m])
            ax.annotate("t = %.1f s" % t["time_s"][i], xy=(cx, cy + VEH_WIDTH_M / 2), xytext=(0, 2),
                        textcoords="offset points", ha="center", va="bottom", fontsize=7, color=CUTIN_COLOR)
            if name == "collision":
                ax.plot([ex + VEH_LENGTH_M / 2], [ey], marker="*", ms=16, color="#d00000", mec="k", zorder=6)
        ax.set_aspect(y_exag)
        ax.set_ylim(y_lo, y_hi)
        # Scale bar: 10 m along x, 2 m along y, drawn in data units.
        sx, sy = x_lo + 3.0, y_lo + 0.8
        ax.plot([sx, sx + 10.0], [sy, sy], color="k", lw=2, solid_capstyle="butt")
        ax.plot([sx, sx], [sy, sy + 2.0], color="k", lw=2, solid_capstyle="butt")
        ax.text(sx + 5.0, sy + 0.15, "10 m", ha="center", va="bottom", fontsize=7)
        ax.text(sx + 0.6, sy + 1.0, "2 m", ha="left", va="center", fontsize=7)
        ax.set_ylabel("y (m)")
        ax.set_title("%s: %s" % (LABEL[m], outcome_text(m, ev, t)), fontsize=9.5, color=COLOR[m],
                     fontweight="bold", loc="left")
        ax.legend(loc="upper right", fontsize=7.5, ncol=2, framealpha=0.9)
        ax.grid(True, alpha=0.25)
    axes[-1, 0].set_xlim(x_lo, x_hi)
    axes[-1, 0].set_xlabel("x (m, ego centre at the cut-in start = 0)")
    fig.suptitle("Illustrative hard cut-in: trajectories, vehicles to scale (4.3 m × 1.9 m); "
                 "vertical scale exaggerated %g× (1 m of y is drawn %g× as long as 1 m of x)" % (y_exag, y_exag),
                 fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save(fig, plt, path, caption)
