"""report.md of a cut-out or car-following sweep (the cut-in and the occupied cut-in have their own,
report_cut_in and report_occupied)."""

from .common import pct
from .markdown import (md_impact_table, md_notes, md_outcomes, md_run_lines, md_skipped, md_speed_table,
                       md_switch_table, models_title)
from .scenarios import LABEL, LATERAL_MODELS

WHAT = {
    "cut-out": "The ego follows a vehicle at the same speed; that vehicle changes lanes to the right and uncovers a "
               "car standing still in the ego's lane (docs/reference-simulation.md \"The cut-out\"). A crash is the "
               "ego's, into either vehicle; the cut-out vehicle may hit the stopped car first.",
    "car-following": "The ego follows a lead at the same speed and its own model's initial gap; the lead brakes at a "
                     "constant deceleration to a standstill (docs/reference-simulation.md \"Car-following\").",
}


def write(path, built):
    sw = built.sweep
    s, sc, models, figs, stats = sw.summary, sw.scenario, sw.models, built.figures, built.stats
    L = ["# fsmh sweep report: %s in %s\n" % (models_title(models), sc.title), "## What was run\n"]
    L.extend(md_run_lines(s, models))
    L.append("- Scenario: %s" % WHAT[sc.name])
    if any(m in LATERAL_MODELS for m in models):
        L.append("- FSM-LC and FSM-H may escape into the adjacent lane, which fsmh-sim reports free; the models "
                 "without a lateral decision (FSM, CC driver, RSS, Reg157) can only brake.")
    L.append("")

    L.append("## Crashes by velocity\n")
    L.append(md_speed_table(s, "velocity km/h"))
    L.append("")
    L.append(figs.embed("by_speed"))

    if sc.name == "cut-out":
        L.append("## Which vehicle the ego hit\n")
        L.append(cut_out_table(sw))
        L.append("")
        L.append(figs.embed("cut_out"))
    else:
        L.append("## Crashes over the lead's deceleration and velocity\n")
        L.append(figs.embed("preventability"))
        L.append(stats["preventability"] + "\n")
        L.append(speed_difference_table(sw))
        L.append("")

    L.append("## Outcomes: braking only, steering\n")
    L.extend(md_outcomes(s, models))

    L.append("## Impact speed\n")
    L.extend(md_impact_table(models, stats, None))
    L.append(figs.embed("impact"))

    if figs.has("switch"):
        L.append("## TTC at FSM-H's brake-to-steer switch\n")
        L.extend(md_switch_table(stats, {}))
        L.append(figs.embed("switch"))

    if sc.name == "cut-out":
        L.append("## Crashes over velocity and front distance\n")
        L.append(figs.embed("preventability"))
        L.append(stats["preventability"] + "\n")

    L.extend(md_skipped(built.skipped))
    L.extend(md_notes(built.notes, with_traces=False))
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(L))


def cut_out_table(sw):
    import numpy as np
    L = ["| model | cases | ego crashes | into the cut-out vehicle | into the stopped car | cut-out vehicle hit the "
         "stopped car |", "|---|---:|---:|---:|---:|---:|"]
    for m in sw.models:
        d = sw.data[m]
        n = len(d["crash"])
        front = d["crash_front"]
        L.append("| %s | %d | %d (%s) | %d | %d | %d (%s) |" % (
            LABEL[m], n, int(np.sum(d["crash"])), pct(int(np.sum(d["crash"])), n),
            int(np.sum(d["crash_with"] == "cut_out")), int(np.sum(d["crash_with"] == "stopped")),
            int(np.sum(front)), pct(int(np.sum(front)), n)))
    return "\n".join(L)


def speed_difference_table(sw):
    import numpy as np
    L = ["| model | crashes | median speed difference at the crash (m/s) | max |", "|---|---:|---:|---:|"]
    for m in sw.models:
        d = sw.data[m]
        v = d["speed_difference"][d["crash"]]
        v = v[np.isfinite(v)]
        if v.size == 0:
            L.append("| %s | 0 | — | — |" % LABEL[m])
        else:
            L.append("| %s | %d | %.2f | %.2f |" % (LABEL[m], v.size, float(np.median(v)), float(np.max(v))))
    return "\n".join(L)
