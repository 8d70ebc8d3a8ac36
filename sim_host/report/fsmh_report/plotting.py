"""Drawing helpers shared by the figures: matplotlib set-up, captions, empty panels, KDEs, grids."""

import math
import os
import textwrap

from .scenarios import DPI


def pyplot():
    """matplotlib's pyplot on the Agg backend with the report's fonts (imported only when drawing)."""
    os.environ["MPLBACKEND"] = "Agg"
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.titlesize": 10, "figure.dpi": DPI})
    return plt


def save(fig, plt, path, caption, fontsize=8.5):
    """Puts the caption just under the drawn content and saves, cropped as bbox_inches='tight' crops.

    One layout pass and one rendering: the layout is drawn without pixels, and the saved box is the
    content's tight box joined with the caption's, padded by 0.15 in. That is the box savefig's
    bbox_inches="tight" would compute in a layout pass of its own (a figure's tight box is the union
    of its artists' boxes, scaled to inches), so it is given to savefig instead.
    """
    from matplotlib.transforms import Bbox
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    bb = fig.get_tightbbox(renderer)  # inches
    w, h = fig.get_figwidth(), fig.get_figheight()
    chars = max(40, int(bb.width * 72.0 / (fontsize * 0.52)))
    text = fig.text(bb.x0 / w, bb.y0 / h - 0.12 / h, textwrap.fill(caption, chars), ha="left", va="top",
                    fontsize=fontsize, transform=fig.transFigure)
    caption_bb = text.get_tightbbox(renderer).transformed(fig.dpi_scale_trans.inverted())
    fig.savefig(path, dpi=DPI, bbox_inches=Bbox.union([bb, caption_bb]).padded(0.15))
    plt.close(fig)


def no_data(ax, text):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=10, color="#444444",
            bbox=dict(boxstyle="round", fc="#fff8dc", ec="#c8b560"))


def panel_grid(n, most_per_row=3):
    """(rows, columns) for n per-model panels: one row of up to three (the paper's models), else rows of three."""
    if n <= most_per_row:
        return 1, n
    return int(math.ceil(n / float(most_per_row))), most_per_row


def hide_unused(axes, n):
    """Switches off the panels past the n-th of a rows x columns grid."""
    flat = axes.ravel()
    for ax in flat[n:]:
        ax.set_visible(False)
    return flat[:n]


def reflected_kde(points, lo, hi, grid_x, grid_y):
    """Gaussian KDE of 2-D points on a grid, corrected at the domain's edges by reflection.

    Returns the density (integrating to about 1 over the domain) or raises ValueError when the points
    do not span two dimensions (too few, or all on a line).
    """
    import numpy as np
    from scipy.stats import gaussian_kde
    if points.shape[1] < 3:
        raise ValueError("fewer than 3 points")
    try:
        kde = gaussian_kde(points)
    except (np.linalg.LinAlgError, ValueError) as e:
        raise ValueError(str(e))
    if not np.all(np.isfinite(kde.covariance)):
        raise ValueError("degenerate covariance")
    sd = np.sqrt(np.diag(kde.covariance))
    X, Y = np.meshgrid(grid_x, grid_y)
    P = np.vstack([X.ravel(), Y.ravel()])
    z = kde(P)
    # Reflect about each edge (and the corners) where the kernel reaches past it.
    reach = 4.0 * sd
    for ax_x in (None, "lo", "hi"):
        for ax_y in (None, "lo", "hi"):
            if ax_x is None and ax_y is None:
                continue
            Q = P.copy()
            mask = np.ones(P.shape[1], dtype=bool)
            for dim, which in ((0, ax_x), (1, ax_y)):
                if which == "lo":
                    Q[dim] = 2 * lo[dim] - P[dim]
                    mask &= P[dim] - lo[dim] < reach[dim]
                elif which == "hi":
                    Q[dim] = 2 * hi[dim] - P[dim]
                    mask &= hi[dim] - P[dim] < reach[dim]
            if np.any(mask):
                z[mask] += kde(Q[:, mask])
    return z.reshape(X.shape), kde


def kde_1d(x, grid, lower=None):
    import numpy as np
    from scipy.stats import gaussian_kde
    if x.size < 3 or np.ptp(x) < 1e-12:
        return None
    try:
        k = gaussian_kde(x)
    except (np.linalg.LinAlgError, ValueError):
        return None
    y = k(grid)
    if lower is not None:
        y = y + k(2 * lower - grid)
        y[grid < lower] = 0.0
    return y


def category_axis(values, max_unique=20, nbins=10):
    """Category centres and an index for each value: the distinct values, or equal-width bins if too many."""
    import numpy as np
    u = np.unique(values)
    if u.size <= max_unique:
        return u, np.searchsorted(u, values), False
    edges = np.linspace(float(np.min(values)), float(np.max(values)), nbins + 1)
    idx = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, nbins - 1)
    return 0.5 * (edges[:-1] + edges[1:]), idx, True


def rate_by_speed(values, crash):
    """Distinct speeds, cases per speed and crashes per speed of one model's cases."""
    import numpy as np
    speeds, idx = np.unique(values, return_inverse=True)
    cases = np.bincount(idx, minlength=speeds.size)
    crashes = np.bincount(idx, weights=crash.astype(float), minlength=speeds.size)
    return speeds, cases, crashes
