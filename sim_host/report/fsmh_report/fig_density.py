"""Figure 2 (cut-in): kernel density of the crashing cases over initial gap and relative speed."""

from .common import models_run, pct
from .plotting import hide_unused, no_data, panel_grid, reflected_kde, save
from .scenarios import COLOR, LABEL

FILE = "fig2_collision_density.png"
TITLE = "Collision density over initial gap and relative speed."


def caption(run, mlist):
    return ("Gaussian kernel density (scipy.stats.gaussian_kde, Scott's bandwidth, reflected at the grid's "
            "edges) of the crashing cases over initial bumper gap (m) and relative speed u_ego − u_cut-in "
            "(km/h), scaled by the number of crashes (crashes per m per km/h; one colour scale), one panel "
            "per model; green dots: the crashing cases; white contours at 10/25/50/75 %% of the maximum. "
            "The grid's cases are not uniform over this plane (relative speeds come in 10 km/h steps and "
            "high ego speeds have more cases). Sweep: %s; models %s." % (run, mlist))


def draw(plt, summary, data, path, caption, notes):
    import numpy as np
    models = models_run(summary)
    all_d = np.concatenate([data[m]["long_dist"] for m in models])
    all_r = np.concatenate([data[m]["rel_kmh"] for m in models])
    lo = (float(np.min(all_d)), float(np.min(all_r)))
    hi = (float(np.max(all_d)), float(np.max(all_r)))
    if hi[0] - lo[0] < 1e-9:
        hi = (lo[0] + 1.0, hi[1])
    if hi[1] - lo[1] < 1e-9:
        hi = (hi[0], lo[1] + 1.0)
    gx = np.linspace(lo[0], hi[0], 170)
    gy = np.linspace(lo[1], hi[1], 130)
    dens = {}
    for m in models:
        d = data[m]
        c = d["crash"]
        n = int(np.sum(c))
        if n == 0:
            dens[m] = (None, "no crashes in this sweep: nothing to estimate")
            continue
        try:
            z, _ = reflected_kde(np.vstack([d["long_dist"][c], d["rel_kmh"][c]]), lo, hi, gx, gy)
            dens[m] = (z * n, None)  # crashes per (m · km/h)
        except ValueError:
            dens[m] = (None, "%d crash%s: too few (or all on one line) for a 2-D KDE" % (n, "" if n == 1 else "es"))
            notes.append("%s: %d crash%s, too few for a collision density; the crashes are shown as points." %
                         (LABEL[m], n, "" if n == 1 else "es"))
    vmax = max([float(np.max(z)) for z, _ in dens.values() if z is not None] or [1.0])
    nrows, ncols = panel_grid(len(models))
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.3 * ncols + 1.2, 5.0 * nrows), sharey=True, squeeze=False)
    panels = hide_unused(axes, len(models))
    import matplotlib
    dcmap = matplotlib.colormaps["magma_r"].copy()
    dcmap.set_bad("white")
    im = None
    for c, m in enumerate(models):
        ax = panels[c]
        d = data[m]
        cr = d["crash"]
        z, why = dens[m]
        if z is not None:
            # Filled contours from 0.5 % of the common maximum up (below: white, "no crashes here").
            im = ax.contourf(gx, gy, z, levels=np.linspace(0.005 * vmax, vmax * 1.0001, 25), cmap=dcmap,
                             vmin=0, vmax=vmax)
            levels = vmax * np.array([0.1, 0.25, 0.5, 0.75])
            ax.contour(gx, gy, z, levels=levels, colors="white", linewidths=0.6, alpha=0.8)
        else:
            no_data(ax, why)
        ax.scatter(d["long_dist"][cr], d["rel_kmh"][cr], s=2.5, c="#00a651", alpha=0.15 if np.sum(cr) > 500 else 0.6,
                   linewidths=0, rasterized=True, zorder=3)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1] - 2, hi[1] + 2)
        ax.set_title("%s: %d crashes of %d cases (%s)" % (LABEL[m], int(np.sum(cr)), len(cr), pct(np.sum(cr), len(cr))),
                     fontsize=10, color=COLOR[m], fontweight="bold")
        ax.set_xlabel("initial bumper gap (m)")
        if c % ncols == 0:
            ax.set_ylabel("relative speed u_ego − u_cut-in (km/h)")
    if im is not None:
        from matplotlib.ticker import MaxNLocator
        ticks = [v for v in MaxNLocator(nbins=6).tick_values(0, vmax) if 0 <= v <= vmax]
        cb = fig.colorbar(im, ax=panels.tolist(), fraction=0.025, pad=0.01, ticks=ticks)
        cb.set_label("crash density (crashes per m per km/h)")
    if nrows > 1:
        fig.subplots_adjust(top=1.0 - 0.75 / fig.get_figheight())
    fig.suptitle("Where the crashes are: kernel density of crashing cases over initial gap and relative speed "
                 "(one colour scale for all panels; green dots: the crashes)", fontsize=11)
    save(fig, plt, path, caption)
