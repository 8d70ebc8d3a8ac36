"""report.md of an occupied cut-in sweep (docs/reference-simulation.md "The occupied cut-in"): the crashes per
occupancy of the adjacent lanes and whom the ego hit, then the cut-in's tables over every occupancy."""

from . import fig_occupancy
from .markdown import (md_impact_table, md_notes, md_outcomes, md_run_lines, md_skipped, md_speed_table,
                       md_switch_table, models_title)
from .report_cut_in import min_ttc_table
from .scenarios import LATERAL_MODELS

WHAT = ("The UN R157 cut-in (the reference's world, bit for bit) with one or two more vehicles driving at constant "
        "speed in the adjacent lanes, open loop (docs/reference-simulation.md \"The occupied cut-in\"). The cut-in "
        "comes from the left lane, so the lateral models' escape lane is the right lane; \"escape lane\" puts a "
        "vehicle there, \"both lanes\" one in each adjacent lane, each at dx (m, its centre minus the ego's when the "
        "cut-in starts to move sideways; negative: behind the ego) and dv (km/h, its speed minus the ego's initial "
        "speed). Every occupancy setting runs the same cut-ins. A crash is the ego's with any vehicle; crash_with "
        "names the first one hit.")


def write(path, built):
    sw = built.sweep
    s, models, figs, stats = sw.summary, sw.models, built.figures, built.stats
    data = sw.data
    L = ["# fsmh sweep report: %s in %s\n" % (models_title(models), sw.scenario.title), "## What was run\n"]
    L.extend(md_run_lines(s, models))
    L.append("- Scenario: %s" % WHAT)
    if any(m in LATERAL_MODELS for m in models):
        L.append("- FSM-LC and FSM-H steer only into a side the object list shows free (docs/models.md \"Escape "
                 "feasibility\"): with no side free FSM-H keeps braking like the FSM and FSM-LC has nothing to do; "
                 "either takes the other side when only that one is free. FSM and the models without a lateral "
                 "decision only brake and stay in their lane.")
    L.append("")

    L.append("## Crashes by occupancy of the escape lane\n")
    L.extend(fig_occupancy.summary_lines(data, models))
    L.append("")
    L.append(figs.embed("occupancy"))
    L.append("### Whom the ego hit\n")
    L.append(fig_occupancy.md_hit_table(data, models))
    L.append("")
    L.append("### Crashes by occupancy and ego speed\n")
    L.append("Every position and speed of the occupants pooled; the rate is over the cases of that row.\n")
    L.append(fig_occupancy.md_group_table(data, models))
    L.append("")
    L.append("### Crashes by the occupants' speed\n")
    L.append("dv: the occupants' speed minus the ego's initial speed; every dx and ego speed pooled.\n")
    L.append(fig_occupancy.md_group_table(data, models, by_dv=True))
    L.append("")
    L.append("### Crashes per occupancy setting\n")
    L.append("Every ego speed pooled; \"into an occupant\": the crashes whose first vehicle hit was in an adjacent "
             "lane (crash_with right_lane or left_lane), counted within the crashes.\n")
    L.append(fig_occupancy.md_setting_table(data, models))
    L.append("")

    L.append("## Crashes by ego speed\n")
    L.append("Every occupancy setting pooled.\n")
    L.append(md_speed_table(s, "ego km/h"))
    L.append("")
    L.append(figs.embed("by_speed"))

    L.append("## Outcomes: braking only, steering\n")
    L.extend(md_outcomes(s, models))

    L.append("## Impact speed\n")
    L.extend(md_impact_table(models, stats, None))
    L.append(figs.embed("impact"))

    if figs.has("switch"):
        L.append("## TTC at FSM-H's brake-to-steer switch\n")
        L.extend(md_switch_table(stats, {}))
        L.append(figs.embed("switch"))

    L.append("## Minimum TTC\n")
    L.append("With the cut-in vehicle, as in the cut-in.\n")
    L.append(min_ttc_table(built))
    L.append("")
    L.append(figs.embed("min_ttc"))

    L.append("## Where the crashes are\n")
    L.append(figs.embed("density"))
    L.append(figs.embed("preventability"))
    pv = stats.get("preventability")
    if pv:
        L.append(pv + "\n")

    L.extend(md_skipped(built.skipped))
    L.extend(md_notes(built.notes, with_traces=False))
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(L))
