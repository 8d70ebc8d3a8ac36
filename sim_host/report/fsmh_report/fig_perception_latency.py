"""Perception: crashes against the sensor's latency, per model.

Drawn when a study varies `latency`: crash rate against the latency in ticks (and milliseconds at the
study's dt), one colour per model; when a second axis is varied (delay_ego, a sigma, ...), one line
style per value of it. Every other varied quantity is held at its first value.
"""

from .plotting import save
from .scenarios import COLOR, LABEL, MARKER

FILE = "perception_latency.png"
TITLE = "Crashes against the sensor's latency, per model."
STYLES = ["-", "--", ":", "-."]


def other_axis(study):
    """The one other axis drawn as line styles (the first non-latency axis with at most four values)."""
    for k, a in enumerate(study.axes):
        if a.name != "latency" and len(a.values) <= len(STYLES):
            return k
    return None


def caption(study, run):
    li = study.axis_index("latency")
    oi = other_axis(study)
    held = [a for k, a in enumerate(study.axes) if k not in (li, oi)]
    dt_ms = 1000.0 * study.summary.get("dt_s", 0.1)
    return ("Crash rate against the latency of the sensor (ticks of %g ms: the perception the controller sees is "
            "that many control calls old), one colour per model%s%s; the base sensor: %s. From sensitivity.csv. "
            "Study: %s." % (dt_ms,
                            ("; line style: %s" % study.axes[oi].label()) if oi is not None else "",
                            ("; held at their first value: %s" % ", ".join(a.name for a in held)) if held else "",
                            sensor_base(study), run))


def sensor_base(study):
    s = study.summary.get("sensor", {})
    parts = ["%s %g" % (k, v) for k, v in s.items() if isinstance(v, (int, float)) and v and k != "dropout_ticks"
             and k != "delay_ego"]
    return ", ".join(parts) if parts else "ideal"


def line(study, model, li, fixed):
    """Latency values and (rate, crashes) with the other axes at `fixed` (index -> value)."""
    xs, rates, counts = [], [], []
    for lat in study.axes[li].values:
        values = [fixed.get(k, a.values[0]) for k, a in enumerate(study.axes)]
        values[li] = lat
        s = study.setting_at(values)
        if s is None:
            continue
        r = study.rows[(s, model)]
        xs.append(lat)
        rates.append(100.0 * r["crash_rate"])
        counts.append(int(r["crashes"]))
    return xs, rates, counts


def draw(plt, study, path, caption_text):
    li = study.axis_index("latency")
    oi = other_axis(study)
    others = study.axes[oi].values if oi is not None else [None]
    fig, ax = plt.subplots(figsize=(8.6, 5.2))
    for m in study.models:
        for n, v in enumerate(others):
            fixed = {} if oi is None else {oi: v}
            xs, rates, counts = line(study, m, li, fixed)
            label = LABEL[m] + ("" if oi is None else ", %s = %g" % (study.axes[oi].name, v))
            ax.plot(xs, rates, color=COLOR[m], ls=STYLES[n], marker=MARKER[m], lw=2.4 if m == "fsm-h" else 1.7,
                    label=label)
            dy = -12 if m == "fsm-lc" else 5  # as in fig_sensitivity_lines: FSM-LC's counts below its line
            for x, r, k in zip(xs, rates, counts):
                ax.annotate("%d" % k, (x, r), textcoords="offset points", xytext=(0, dy), ha="center", fontsize=6.5,
                            color=COLOR[m])
    dt_ms = 1000.0 * study.summary.get("dt_s", 0.1)
    ticks = study.axes[li].values
    ax.set_xticks(ticks)
    ax.set_xticklabels(["%g\n(%g ms)" % (t, t * dt_ms) for t in ticks], fontsize=8)
    ax.set_xlabel("sensor latency (control ticks)")
    ax.set_ylabel("crash rate (% of cases); numbers: crashes")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_title("Crashes against the sensor's latency (%d cases per setting)" %
                 study.rows[(0, study.models[0])]["cases"])
    save(fig, plt, path, caption_text)
