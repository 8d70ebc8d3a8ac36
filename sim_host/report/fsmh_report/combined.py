"""The combined report over several sweeps (one per scenario, say): OUT/report.md with the crash table
across every model and scenario, a figure of it, each sweep's report in OUT/<scenario>-<grid>/ and its
key figures embedded."""

import os

from . import sweep_report
from .common import fmt_num, model_list_text, pct, sweep_description
from .markdown import md_figure
from .plotting import pyplot, save
from .scenarios import COLOR, LABEL, LINESTYLE, MODELS

# The first line of a combined report.md: how fsmh-report knows it may replace an existing OUT.
COMBINED_MARK = "# fsmh combined report"
FILE = "fig_combined_crash_rates.png"
REPORT_MD = "report.md"
TITLE = "Crash rate per model and scenario."
# The figures of a sweep's report that the combined report shows, per scenario, in this order.
KEY_FIGURES = {"cut-in": ["by_speed", "preventability"], "cut-out": ["by_speed", "cut_out"],
               "car-following": ["by_speed", "preventability"], "cut-in-occupied": ["by_speed", "occupancy"]}


def slugs(sweeps):
    """A subdirectory name per sweep: scenario-grid, numbered when two sweeps share it."""
    out, seen = [], {}
    for sw in sweeps:
        base = "%s-%s" % (sw.scenario.name, "".join(c if c.isalnum() or c in "-_." else "_"
                                                    for c in sw.summary["grid"]))
        seen[base] = seen.get(base, 0) + 1
        out.append(base if seen[base] == 1 else "%s-%d" % (base, seen[base]))
    return out


def sub_report(name):
    """Where a sweep's own report.md is, relative to OUT."""
    return "%s/%s" % (name, REPORT_MD)


def row_label(sw):
    return "%s / %s" % (sw.scenario.name, sw.summary["grid"])


def table_rows(sweeps):
    """(label, sweep, {model: (crashes, cases)}) per sweep, from summary.json (checked against cases.csv)."""
    rows = []
    for sw in sweeps:
        rows.append((row_label(sw), sw, {m: (sw.summary["models"][m]["crashes"], sw.summary["models"][m]["cases"])
                                         for m in sw.models}))
    return rows


def md_table(sweeps, models, names):
    head = ["scenario / grid", "param set", "dt (s)", "cases"] + [LABEL[m] for m in models]
    L = ["| " + " | ".join(head) + " |", "|---|---|---:|---:|" + "---:|" * len(models)]
    for (label, sw, vals), name in zip(table_rows(sweeps), names):
        cells = ["[%s](%s)" % (label, sub_report(name)), sw.summary["param_set"], fmt_num(sw.summary["dt_s"]),
                 str(sw.summary["cases"])]
        for m in models:
            if m in vals:
                k, n = vals[m]
                cells.append("%d (%s)" % (k, pct(k, n)))
            else:
                cells.append("—")
        L.append("| " + " | ".join(cells) + " |")
    return "\n".join(L)


def caption(sweeps, models):
    return ("Crash rate (%% of the sweep's cases) per model, one group of bars per sweep, the number above each bar "
            "its crash count: %s. Bars in the models' colours, the regulation's reference models (CC driver, RSS, "
            "Reg157) hatched; a model missing from a sweep has no bar. Models %s." %
            ("; ".join("%s (%s)" % (row_label(sw), sweep_description(sw.summary, short=True)) for sw in sweeps),
             model_list_text(models)))


def draw(plt, sweeps, models, path, cap):
    import numpy as np
    fig, ax = plt.subplots(figsize=(max(9.0, 0.42 * len(models) * len(sweeps) + 3.0), 5.6))
    x = np.arange(len(sweeps))
    w = 0.82 / max(1, len(models))
    top = 1.0
    for i, m in enumerate(models):
        rates, ks = [], []
        for sw in sweeps:
            st = sw.summary["models"].get(m)
            rates.append(100.0 * st["crashes"] / st["cases"] if st else np.nan)
            ks.append(st["crashes"] if st else None)
        pos = x - 0.41 + (i + 0.5) * w
        ax.bar(pos, rates, w, color=COLOR[m], edgecolor="white", lw=0.4, hatch="//" if LINESTYLE[m] != "-" else None,
               label=LABEL[m])
        for p, r, k in zip(pos, rates, ks):
            if k is not None:
                ax.text(p, r, "%d" % k, ha="center", va="bottom", fontsize=6.5, rotation=90)
                top = max(top, r)
    ax.set_xticks(x)
    ax.set_xticklabels(["%s\n%d cases, %s" % (row_label(sw), sw.summary["cases"], sw.summary["param_set"])
                        for sw in sweeps], fontsize=8.5)
    ax.set_ylim(0, top * 1.22)
    ax.set_ylabel("crash rate (% of the sweep's cases)")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(loc="upper right", fontsize=8.5, ncol=min(6, len(models)), framealpha=0.92)
    ax.set_title("Crashes per model and scenario (UN R157 scenario families of the public JRC reference)", fontsize=11)
    save(fig, plt, path, cap)


def build(sweeps, staging, sim_path):
    """Writes each sweep's report into staging/<slug>/, the combined figure and staging/report.md."""
    names = slugs(sweeps)
    built = []
    for sw, name in zip(sweeps, names):
        sub = os.path.join(staging, name)
        os.mkdir(sub)
        built.append(sweep_report.build(sw, sub, None, sim_path))
    models = [m for m in MODELS if any(m in sw.models for sw in sweeps)]
    plt = pyplot()
    cap = caption(sweeps, models)
    draw(plt, sweeps, models, os.path.join(staging, FILE), cap)

    L = ["%s: %d sweeps, %s\n" % (COMBINED_MARK, len(sweeps), model_list_text(models)), "## What was run\n"]
    for sw, name, b in zip(sweeps, names, built):
        L.append("- [%s](%s): `%s`: %s; models %s; %d figures." % (
            row_label(sw), sub_report(name), sw.dir, sweep_description(sw.summary), model_list_text(sw.models),
            len(b.figures.files())))
    sets = sorted({sw.summary["param_set"] for sw in sweeps})
    dts = sorted({sw.summary["dt_s"] for sw in sweeps})
    if len(sets) > 1 or len(dts) > 1:
        L.append("- The sweeps differ in parameter set (%s) or dt (%s s): compare rows with care." %
                 (", ".join(sets), ", ".join(fmt_num(d) for d in dts)))
    L.append("")
    L.append("## Crashes per model and scenario\n")
    L.append("Crashes of the ego (and the rate over the sweep's cases) per model; rows: scenario / grid, linking to "
             "that sweep's own report; \"—\": the model was not run in that sweep. Counts from each sweep's "
             "summary.json, checked against its cases.csv.\n")
    L.append(md_table(sweeps, models, names))
    L.append("")
    number = 1
    L.append(md_figure(number, FILE, TITLE, cap))
    L.append("## Per scenario\n")
    for sw, name, b in zip(sweeps, names, built):
        L.append("### %s\n" % row_label(sw))
        L.append("Sweep: %s. The full report: [%s](%s)%s.\n" % (
            sweep_description(sw.summary), sub_report(name), sub_report(name),
            "; left out there: " + "; ".join(w for w, _ in b.skipped) if b.skipped else ""))
        for key in KEY_FIGURES[sw.scenario.name]:
            if b.figures.has(key):
                f = b.figures.items[key]
                number += 1
                L.append(md_figure(number, "%s/%s" % (name, f["file"]), f["title"], f["caption"]))
    L.append("## Notes\n")
    for sw, name, b in zip(sweeps, names, built):
        for n in b.notes:
            L.append("- %s: %s" % (row_label(sw), n))
    L.append("- Each sweep's figures and tables are in its own report; this one shows the crashes by speed and the "
             "scenario's own figure of each.")
    L.append("")
    with open(os.path.join(staging, REPORT_MD), "w", encoding="utf-8") as f:
        f.write("\n".join(L))
    return 1 + sum(len(b.figures.files()) for b in built)
