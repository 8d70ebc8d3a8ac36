"""Perception: crashes against the sensor's noise, per model.

Drawn when a study varies a noise standard deviation (sigma_x, sigma_y, sigma_v, sigma_vy, sigma_ego):
one panel per varied sigma, crash rate against it, one line per model, every other varied quantity
held at its first value (0 for a sigma study starting from the ideal sensor: each panel is the effect
of that noise alone).
"""

from .plotting import save
from .scenarios import COLOR, LABEL, LINESTYLE, MARKER
from .study_inputs import NOISE_KEYS

FILE = "perception_noise.png"
TITLE = "Crashes against the sensor's noise, per model."

WHAT = {"sigma_x": "longitudinal position", "sigma_y": "lateral position", "sigma_v": "speed of the object",
        "sigma_vy": "lateral speed of the object", "sigma_ego": "ego speed"}


def noise_axes(study):
    return [k for k, a in enumerate(study.axes) if a.name in NOISE_KEYS]


def caption(study, run):
    names = [study.axes[k].name for k in noise_axes(study)]
    return ("Crash rate against the standard deviation of the Gaussian noise on %s, one panel per noise, one line "
            "per model, every other varied quantity at its first value (%s). The noise is drawn per case from the "
            "case's own values and the seed, the same for every model (common random numbers). From "
            "sensitivity.csv. Study: %s." % (", ".join("%s (%s)" % (n, WHAT[n]) for n in names),
                                             ", ".join("%s = %g" % (a.name, a.values[0]) for a in study.axes), run))


def draw(plt, study, path, caption_text):
    idx = noise_axes(study)
    fig, axes = plt.subplots(1, len(idx), figsize=(5.0 * len(idx) + 2.0, 4.8), squeeze=False, sharey=True)
    for ax, k in zip(axes[0], idx):
        a = study.axes[k]
        for m in study.models:
            xs, rates = [], []
            for v in a.values:
                values = [b.values[0] for b in study.axes]
                values[k] = v
                s = study.setting_at(values)
                if s is not None:
                    xs.append(v)
                    rates.append(100.0 * study.rows[(s, m)]["crash_rate"])
            ax.plot(xs, rates, color=COLOR[m], ls=LINESTYLE[m], marker=MARKER[m], lw=2.4 if m == "fsm-h" else 1.7,
                    label=LABEL[m])
        ax.set_xlabel("%s: %s noise (%s)" % (a.name, WHAT[a.name], a.unit))
        ax.grid(True, alpha=0.3)
        ax.set_ylim(bottom=0)
    axes[0][0].set_ylabel("crash rate (% of cases)")
    axes[0][-1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5)
    fig.suptitle("Crashes against the sensor's noise (%d cases per setting)" % study.rows[(0, study.models[0])]["cases"],
                 fontsize=10)
    save(fig, plt, path, caption_text)
