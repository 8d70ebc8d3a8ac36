"""A sensitivity study's report: which figures its axes allow, and report.md with the table.

One varied quantity: the lines figure; two: the heatmap. A study that varies the sensor's latency
also gets the latency figure, one that varies a noise sigma the noise figure. report.md lists what
was run, every setting's crashes per model (sensitivity.csv), and the figures left out and why.
"""

import os

from . import fig_perception_latency, fig_perception_noise, fig_sensitivity_heatmap, fig_sensitivity_lines
from .common import pct, sweep_description
from .markdown import md_figure, md_skipped
from .plotting import pyplot
from .scenarios import LABEL

STUDY_MARK = "# Sensitivity study"


def study_description(study):
    s = study.summary
    axes = "; ".join("%s = %s" % (a.label(), ", ".join("%g" % v for v in a.values)) for a in study.axes)
    return "%s; varied: %s; %d settings" % (sweep_description(s), axes, study.settings)


def table(study):
    head = ["setting"] + [a.label() for a in study.axes]
    for m in study.models:
        head += ["%s crashes" % LABEL[m], "rate"]
    out = ["| " + " | ".join(head) + " |", "|" + "|".join(["---:"] * len(head)) + "|"]
    for s in range(study.settings):
        r0 = study.rows[(s, study.models[0])]
        cells = [str(s)] + ["%g" % v for v in r0["values"]]
        for m in study.models:
            r = study.rows[(s, m)]
            cells += ["%d" % r["crashes"], pct(r["crashes"], r["cases"])]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def build(study, staging):
    """Draws the figures the study allows into staging and writes staging/report.md; returns the files."""
    run = study_description(study)
    plt = pyplot()
    figures, skipped = [], []
    n = len(study.axes)
    if n == 1:
        figures.append(fig_sensitivity_lines)
    elif n == 2:
        figures.append(fig_sensitivity_heatmap)
    else:
        skipped.append(("lines and heatmap", "the study varies %d quantities; the figures draw one or two "
                        "(the table below has every setting)" % n))
    if study.axis_index("latency") is not None:
        figures.append(fig_perception_latency)
    else:
        skipped.append(("crashes against latency", "the study does not vary the sensor's latency"))
    if fig_perception_noise.noise_axes(study):
        figures.append(fig_perception_noise)
    else:
        skipped.append(("crashes against noise", "the study varies no noise sigma"))
    L = [STUDY_MARK + "\n", "- Study: %s." % run,
         "- Models: %s; %d cases per setting; %d case-runs in all." % (
             ", ".join(LABEL[m] for m in study.models), study.rows[(0, study.models[0])]["cases"],
             study.settings * len(study.models) * int(study.rows[(0, study.models[0])]["cases"])),
         "- Base sensor (summary.json): %s." % fig_perception_latency.sensor_base(study), ""]
    for number, mod in enumerate(figures, start=1):
        cap = mod.caption(study, run)
        mod.draw(plt, study, os.path.join(staging, mod.FILE), cap)
        L.append(md_figure(number, mod.FILE, mod.TITLE, cap))
    L += ["## Every setting\n", table(study), ""]
    L += md_skipped(skipped)
    with open(os.path.join(staging, "report.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(L) + "\n")
    return [m.FILE for m in figures]
