"""Figure (occupied cut-in only): crashes against the occupancy of the escape lane, per ego speed, and the
report.md tables of the same counts.

The occupied cut-in (docs/reference-simulation.md "The occupied cut-in") runs the same cut-ins on a free
road, with a vehicle in the escape lane (the right lane) and with both adjacent lanes occupied, the
occupants at dx (m, ahead of the ego when the cut-in starts) and dv (km/h, faster than the ego's initial
speed). FSM-H steers only into a free side and otherwise keeps braking like the FSM; FSM-LC then has
nothing to do (docs/models.md "Escape feasibility"). crash_with says whom the ego hit: the cut-in or an
occupant (right_lane, left_lane).
"""

from .common import pct
from .plotting import panel_grid, save
from .scenarios import COLOR, LABEL, MODELS, OCCUPANCY_GROUPS

FILE = "fig10_occupancy.png"
TITLE = "Crashes against the occupancy of the escape lane, per ego speed."


def caption(run, mlist):
    return ("The occupied cut-in: crash rate (%% of the cases of that ego speed and occupancy) per model, the bar's "
            "solid part the crashes into the cut-in, its hatched part the crashes into a vehicle in an adjacent lane. "
            "Occupancy: free road; the escape lane (the right lane; the cut-in comes from the left) occupied at dx; "
            "both adjacent lanes occupied at dx; dx is the occupant's centre minus the ego's, along the road, when "
            "the cut-in starts to move sideways (negative: behind the ego), pooled over the occupants' speeds dv "
            "(the tables of report.md give each dv). The same cut-ins in every setting. First panel: every ego "
            "speed; then one panel per ego speed. Sweep: %s; models %s." % (run, mlist))


def fmt_signed(v):
    return "%+g" % v if v else "0"


def setting_text(key):
    """'free', 'escape lane dx -8 m dv +10 km/h', ... (fsmh-sim's report.txt labels)."""
    lanes, dx, dv = key
    if lanes == 0:
        return "free"
    return "%s dx %s m dv %s km/h" % (OCCUPANCY_GROUPS[lanes], fmt_signed(dx), fmt_signed(dv))


def keys_of(d):
    """(occupied_lanes, dx, dv) per case, (0, 0, 0) on a free road (dx and dv do not matter there)."""
    import numpy as np
    lanes = d["occupied_lanes"].astype(int)
    free = lanes == 0
    return lanes, np.where(free, 0.0, d["occupant_dx"]), np.where(free, 0.0, d["occupant_dv"])


def tally(data, models, by=("lanes", "dx", "dv")):
    """Counts per model and key: {model: {key: [cases, crashes, into the cut-in, right lane, left lane]}}.

    by names the key's parts, in order, from "ego" (ego km/h), "lanes", "dx" and "dv"; a free road's dx and
    dv are 0.
    """
    out = {}
    for m in models:
        d = data[m]
        lanes, dx, dv = keys_of(d)
        parts = {"ego": d["ego_kmh"], "lanes": lanes, "dx": dx, "dv": dv}
        counts = {}
        for i in range(len(lanes)):
            key = tuple(float(parts[p][i]) if p != "lanes" else int(parts[p][i]) for p in by)
            c = counts.setdefault(key, [0, 0, 0, 0, 0])
            c[0] += 1
            if d["crash"][i]:
                c[1] += 1
                w = d["crash_with"][i]
                c[2 if w == "cut_in" else 3 if w == "right_lane" else 4] += 1
        out[m] = counts
    return out


def categories(data, models):
    """The figure's x categories: (lanes, dx), free first, then the escape lane by dx, then both lanes by dx."""
    t = tally(data, models, by=("lanes", "dx"))
    return sorted({k for m in models for k in t[m]})


def draw(plt, summary, data, path, caption):
    import numpy as np
    models = [m for m in MODELS if m in data]
    cats = categories(data, models)
    t = tally(data, models, by=("ego", "lanes", "dx"))
    speeds = sorted({k[0] for m in models for k in t[m]})
    panels = [None] + speeds  # None: every ego speed
    nrows, ncols = panel_grid(len(panels), most_per_row=2)
    fig, axes = plt.subplots(nrows, ncols, figsize=(7.6 * ncols, 3.5 * nrows + 0.9), sharey=True, squeeze=False)
    flat = axes.ravel()
    for ax in flat[len(panels):]:
        ax.set_visible(False)
    x = np.arange(len(cats))
    w = 0.8 / max(1, len(models))
    top = 1.0
    for ax, speed in zip(flat, panels):
        for i, m in enumerate(models):
            cases, hit_cut, hit_occ = [], [], []
            for cat in cats:
                keys = [k for k in t[m] if k[1:] == cat and (speed is None or k[0] == speed)]
                cases.append(sum(t[m][k][0] for k in keys))
                hit_cut.append(sum(t[m][k][2] for k in keys))
                hit_occ.append(sum(t[m][k][3] + t[m][k][4] for k in keys))
            n = np.array(cases, float)
            with np.errstate(invalid="ignore", divide="ignore"):
                r_cut = np.where(n > 0, 100.0 * np.array(hit_cut) / n, np.nan)
                r_occ = np.where(n > 0, 100.0 * np.array(hit_occ) / n, np.nan)
            pos = x - 0.4 + (i + 0.5) * w
            ax.bar(pos, r_cut, w, color=COLOR[m], edgecolor="white", lw=0.3)
            ax.bar(pos, r_occ, w, bottom=r_cut, color=COLOR[m], alpha=0.45, edgecolor="black", lw=0.3, hatch="///")
            if np.any(np.isfinite(r_cut)):
                top = max(top, float(np.nanmax(r_cut + r_occ)))
        # Group separators and labels: free | escape lane | both lanes.
        for j in range(1, len(cats)):
            if cats[j][0] != cats[j - 1][0]:
                ax.axvline(j - 0.5, color="#444444", lw=0.8)
        for lanes in sorted({c[0] for c in cats}):
            idx = [j for j, c in enumerate(cats) if c[0] == lanes]
            ax.text(0.5 * (idx[0] + idx[-1]), 1.0, OCCUPANCY_GROUPS[lanes], transform=ax.get_xaxis_transform(),
                    ha="center", va="bottom", fontsize=8, color="#333333")
        ax.set_xticks(x)
        ax.set_xticklabels(["free" if c[0] == 0 else fmt_signed(c[1]) for c in cats], fontsize=8)
        ax.set_xlim(-0.6, len(cats) - 0.4)
        ax.grid(True, axis="y", alpha=0.3)
        ncase = sum(t[models[0]][k][0] for k in t[models[0]] if speed is None or k[0] == speed)
        ax.set_title(("every ego speed" if speed is None else "ego %g km/h" % speed) + " (%d cases per model)" % ncase,
                     fontsize=9.5, pad=14)
    for r in range(nrows):
        axes[r, 0].set_ylabel("crash rate (%)")
    for ax in flat[:len(panels)]:
        ax.set_xlabel("occupant dx (m; negative: behind the ego)", fontsize=8)
    flat[0].set_ylim(0, top * 1.12)
    from matplotlib.patches import Patch
    handles = [Patch(facecolor=COLOR[m], label=LABEL[m]) for m in models]
    handles.append(Patch(facecolor="white", edgecolor="black", label="solid: crash into the cut-in"))
    handles.append(Patch(facecolor="#bbbbbb", edgecolor="black", hatch="///",
                         label="hatched: crash into a vehicle in an adjacent lane"))
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=8.5, framealpha=0.92,
               bbox_to_anchor=(0.5, 1.0))
    fig.suptitle("The occupied cut-in: crashes against the occupancy of the escape lane, per ego speed", fontsize=11.5,
                 y=1.0 + 0.45 / fig.get_figheight())
    fig.tight_layout(rect=(0, 0, 1, 1.0 - 0.45 / fig.get_figheight()))
    save(fig, plt, path, caption)


def md_setting_table(data, models):
    """Crashes per occupancy setting (every ego speed): cases, then per model the crashes and how many hit an
    occupant."""
    t = tally(data, models)
    keys = sorted({k for m in models for k in t[m]})
    head = ["occupancy", "dx (m)", "dv (km/h)", "cases"]
    for m in models:
        head += ["%s crashes" % LABEL[m], "%s into an occupant" % LABEL[m]]
    L = ["| " + " | ".join(head) + " |", "|---|---:|---:|---:|" + "---:|---:|" * len(models)]
    for k in keys:
        n = t[models[0]][k][0]
        cells = [OCCUPANCY_GROUPS[k[0]], "—" if k[0] == 0 else fmt_signed(k[1]), "—" if k[0] == 0 else fmt_signed(k[2]),
                 str(n)]
        for m in models:
            c = t[m].get(k, [0, 0, 0, 0, 0])
            cells += ["%d (%s)" % (c[1], pct(c[1], c[0])), str(c[3] + c[4])]
        L.append("| " + " | ".join(cells) + " |")
    return "\n".join(L)


def md_group_table(data, models, by_dv=False):
    """Crashes per occupancy group (free, escape lane, both lanes) and ego speed, or, with by_dv, per occupied
    group and the occupants' dv; totals per group."""
    inner = "dv" if by_dv else "ego"
    t = tally(data, models, by=("lanes", inner))
    keys = sorted({k for m in models for k in t[m] if not (by_dv and k[0] == 0)})
    head = ["occupancy", "occupants' dv (km/h)" if by_dv else "ego km/h", "cases"] + \
        ["%s crashes" % LABEL[m] for m in models] + \
        (["%s into an occupant" % LABEL[m] for m in models] if by_dv else [])
    L = ["| " + " | ".join(head) + " |", "|---|---:|---:|" + "---:|" * (len(head) - 3)]
    for lanes in sorted({k[0] for k in keys}):
        rows = [k for k in keys if k[0] == lanes]
        for k in rows + [None]:
            sel = rows if k is None else [k]
            n = sum(t[models[0]][r][0] for r in sel)
            cells = [OCCUPANCY_GROUPS[lanes] if k is not None else "**%s, total**" % OCCUPANCY_GROUPS[lanes],
                     ("%s" % (fmt_signed(k[1]) if by_dv else "%g" % k[1])) if k is not None else "—", str(n)]
            for m in models:
                crashes = sum(t[m].get(r, [0, 0])[1] for r in sel)
                cells.append("%d (%s)" % (crashes, pct(crashes, n)))
            if by_dv:
                for m in models:
                    cells.append(str(sum(t[m].get(r, [0, 0, 0, 0, 0])[3] + t[m].get(r, [0, 0, 0, 0, 0])[4]
                                         for r in sel)))
            L.append("| " + " | ".join(cells) + " |")
    return "\n".join(L)


def md_hit_table(data, models):
    """Whom the ego hit, per model and occupancy group."""
    t = tally(data, models, by=("lanes",))
    L = ["| model | occupancy | cases | crashes | into the cut-in | into the right-lane vehicle (escape lane) | "
         "into the left-lane vehicle |", "|---|---|---:|---:|---:|---:|---:|"]
    for m in models:
        for (lanes,), c in sorted(t[m].items()):
            L.append("| %s | %s | %d | %d (%s) | %d | %d | %d |" % (LABEL[m], OCCUPANCY_GROUPS[lanes], c[0], c[1],
                                                                  pct(c[1], c[0]), c[2], c[3], c[4]))
    return "\n".join(L)


def summary_lines(data, models):
    """A few sentences computed from the counts: free against blocked, and who hit an occupant."""
    t = tally(data, models, by=("lanes",))
    out = []
    for m in models:
        parts = []
        for lanes in sorted(t[m]):
            c = t[m][lanes]
            parts.append("%s %s" % (OCCUPANCY_GROUPS[lanes[0]], pct(c[1], c[0])))
        occ = sum(c[3] + c[4] for c in t[m].values())
        out.append("- %s: crash rate %s; %d crash%s into an occupant." % (LABEL[m], ", ".join(parts), occ,
                                                                         "" if occ == 1 else "es"))
    return out

