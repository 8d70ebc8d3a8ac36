"""One sweep's report: which figures the scenario and the model mix allow, their captions, report.md.

The cut-in keeps the paper's figures (the illustrative case, collision density, impact speed, switch
TTC, preventability map, Table II) and adds the comparison of every model by ego speed and the minimum
TTC; the cut-out, the car-following and the occupied cut-in get the figures their data allow (the
occupied cut-in the cut-in's over every occupancy, and its crashes per occupancy of the escape lane),
and report.md says which figures are left out and why.
"""

import os
import shutil

from . import (fig_crash_table, fig_crashes_by_speed, fig_cut_out, fig_density, fig_impact, fig_min_ttc,
               fig_occupancy, fig_preventability, fig_switch, fig_timeseries, fig_trajectories)
from .common import model_list_text, quantiles, sweep_description
from .illustrative import case_source, case_text, get_traces, infer_case, trace_events
from .paper import paper_applies
from .plotting import pyplot
from .scenarios import CUT_IN_FAMILY, FSM_FAMILY, LABEL, LATERAL_MODELS

# Figure numbers of the cut-in report (the paper sweep's report keeps its numbering; 7 and 8 are new).
CUT_IN_NUMBERS = {"timeseries": 1, "trajectories": "1b", "density": 2, "impact": 3, "switch": 4, "preventability": 5,
                  "table": 6, "by_speed": 7, "min_ttc": 8, "cut_out": 9}


class Figures:
    """The figures of one report: file, title, caption and number, in the order they were drawn."""

    def __init__(self, numbered):
        self.items = {}
        self.numbered = numbered  # fixed numbers (cut-in), else numbered in the order report.md shows them
        self.next_number = 1

    def add(self, key, module, caption, title=None):
        self.items[key] = {"file": module.FILE, "title": title or module.TITLE, "caption": caption}

    def has(self, key):
        return key in self.items

    def embed(self, key):
        from .markdown import md_figure
        f = self.items[key]
        if "number" not in f:
            if self.numbered:
                f["number"] = self.numbered[key]
            else:
                f["number"] = self.next_number
                self.next_number += 1
        return md_figure(f["number"], f["file"], f["title"], f["caption"])

    def files(self):
        return [f["file"] for f in self.items.values()]


class Built:
    """What build() made: the figures, the notes and the figures left out (with the reason)."""

    def __init__(self, sweep, figures, notes, skipped, stats):
        self.sweep = sweep
        self.figures = figures
        self.notes = notes
        self.skipped = skipped
        self.stats = stats


def ego_speed_range(s):
    speeds = sorted({e["ego_kmh"] for st in s["models"].values() for e in st["by_ego_kmh"]})
    return "%g–%g km/h" % (speeds[0], speeds[-1]) if speeds else "none"


def build(sweep, staging, trace_specs=None, sim_path=None):
    """Draws every figure the sweep allows into staging and writes staging/report.md."""
    s, data, sc, models = sweep.summary, sweep.data, sweep.scenario, sweep.models
    cut_in = sc.name == "cut-in"
    occupied = sc.name == "cut-in-occupied"
    cut_in_world = sc.name in CUT_IN_FAMILY  # the cut-in's grid columns and min TTC
    run = sweep_description(s)
    mlist = model_list_text(models)
    with_paper = paper_applies(s)
    notes, skipped = [], []
    figs = Figures(CUT_IN_NUMBERS if cut_in else None)
    stats = {"impact": {}, "switch": {}}
    for m in models:
        d = data[m]
        stats["impact"][m] = quantiles(d["impact_speed_rel"][d["crash"]])
        if m in LATERAL_MODELS:
            stats["switch"][m] = quantiles(d["switch_ttc"])

    def path(module):
        return os.path.join(staging, module.FILE)

    traces, events, case_info, sim_cmds = {}, {}, None, []
    if cut_in:
        # The paper's illustrative case, for the paper's three models whatever the sweep ran.
        traces, sim_cmds = get_traces(trace_specs, sim_path, staging, s)
        events = {m: trace_events(traces[m]) for m in traces}
        first = next(m for m in FSM_FAMILY if m in traces)
        case_info = infer_case(traces[first], events[first])
        if "paper" not in s:
            notes.append("summary.json has no 'paper' block: no comparison with the paper.")
        elif not with_paper:
            notes.append("The paper reports ego speeds 70–130 km/h, this sweep %s: no comparison with the paper." %
                         ego_speed_range(s))
    plt = pyplot()

    if cut_in:
        ctext, csrc = case_text(case_info), case_source(s, sim_cmds)
        figs.add("timeseries", fig_timeseries, fig_timeseries.caption(ctext, csrc, run))
        fig_timeseries.draw(plt, traces, events, path(fig_timeseries), figs.items["timeseries"]["caption"])
        figs.add("trajectories", fig_trajectories, fig_trajectories.caption(ctext, csrc, run))
        fig_trajectories.draw(plt, traces, events, path(fig_trajectories), figs.items["trajectories"]["caption"])
        figs.add("density", fig_density, fig_density.caption(run, mlist))
        fig_density.draw(plt, s, data, path(fig_density), figs.items["density"]["caption"], notes)
    elif occupied:
        skipped.append(("The illustrative case (Figures 1 and 1b of a cut-in report)",
                        "the paper's illustrative case is the cut-in on a free road (130 vs 50 km/h, 50 m, 1 m/s): "
                        "the cut-in report has it."))
        figs.add("density", fig_density, fig_density.caption(run, mlist) + " Every occupancy setting pooled.")
        fig_density.draw(plt, s, data, path(fig_density), figs.items["density"]["caption"], notes)
    else:
        skipped.append(("The illustrative case (Figures 1 and 1b of a cut-in report)",
                        "the paper's illustrative case is a cut-in (130 vs 50 km/h, 50 m, 1 m/s)."))
        skipped.append(("The collision density over initial gap and relative speed",
                        "it is drawn over the cut-in's grid; here the ego and the %s start at the same speed."
                        % sc.other_vehicle))

    figs.add("impact", fig_impact, fig_impact.caption(sc, models, with_paper, run, mlist))
    fig_impact.draw(plt, s, data, path(fig_impact), figs.items["impact"]["caption"], notes,
                    other=fig_impact.DU_OTHER[sc.name], with_paper=with_paper)

    if "fsm-h" in models:
        figs.add("switch", fig_switch, fig_switch.caption(sc, with_paper, run))
        stats["switch"]["fsm-h"] = fig_switch.draw(plt, s, data, path(fig_switch), figs.items["switch"]["caption"],
                                                   notes, with_paper=with_paper)
    else:
        skipped.append(("The TTC at FSM-H's brake-to-steer switch", "FSM-H is not in this sweep."))
    never = [LABEL[m] for m in models if m not in LATERAL_MODELS]
    if never:
        skipped.append(("Switch TTC of %s" % ", ".join(never),
                        "%s never steer%s; only FSM-LC and FSM-H have a lateral decision." %
                        ("it" if len(never) == 1 else "they", "s" if len(never) == 1 else "")))

    figs.add("preventability", fig_preventability, fig_preventability.caption(sc, run, mlist),
             title=fig_preventability.TITLE[sc.name])
    rates, counts, rows, cols = fig_preventability.draw(plt, s, data, path(fig_preventability),
                                                        figs.items["preventability"]["caption"], sc)
    stats["preventability"] = fig_preventability.worst_cells(sc, models, rates, counts, rows, cols)

    pmodels = fig_crash_table.paper_models(s)
    if cut_in and with_paper and pmodels:
        figs.add("table", fig_crash_table, fig_crash_table.caption(s, run, model_list_text(pmodels)))
        fig_crash_table.draw(plt, s, path(fig_crash_table), figs.items["table"]["caption"])
    elif cut_in:
        skipped.append(("The crash table next to the paper's Table II",
                        "summary.json has no 'paper' block." if "paper" not in s else
                        "none of the paper's models (FSM, FSM-LC, FSM-H) is in this sweep." if not pmodels else
                        "the paper's Table II has ego speeds 70–130 km/h, this sweep %s." % ego_speed_range(s)))
    elif occupied:
        skipped.append(("A comparison with the paper", "the paper has no occupied escape lane; it reports the cut-in "
                        "on a free road only."))
    else:
        skipped.append(("A comparison with the paper", "the paper reports the cut-in only."))

    figs.add("by_speed", fig_crashes_by_speed, fig_crashes_by_speed.caption(sc, models, run, mlist))
    fig_crashes_by_speed.draw(plt, s, path(fig_crashes_by_speed), figs.items["by_speed"]["caption"], sc)

    if cut_in_world:
        figs.add("min_ttc", fig_min_ttc, fig_min_ttc.caption(run, mlist) +
                 (" Every occupancy setting pooled; the TTC is the one with the cut-in vehicle." if occupied else ""))
        fig_min_ttc.draw(plt, s, data, path(fig_min_ttc), figs.items["min_ttc"]["caption"])
    else:
        skipped.append(("The minimum TTC", "the reference computes no TTC in the %s, so cases.csv's min_ttc is "
                        "empty (docs/reference-simulation.md)." % sc.name))
    if sc.name == "cut-out":
        figs.add("cut_out", fig_cut_out, fig_cut_out.caption(run, mlist))
        fig_cut_out.draw(plt, s, data, path(fig_cut_out), figs.items["cut_out"]["caption"])
    if occupied:
        figs.add("occupancy", fig_occupancy, fig_occupancy.caption(run, mlist))
        fig_occupancy.draw(plt, s, data, path(fig_occupancy), figs.items["occupancy"]["caption"])

    for m in models:
        if s["models"][m]["crashes"] == 0:
            if cut_in:
                notes.append("%s has no crashes in this sweep: its collision-density panel (Figure 2) is empty, it "
                             "has no impact speeds (Figure 3) and its preventability map (Figure 5) is all 0." %
                             LABEL[m])
            else:
                notes.append("%s has no crashes in this sweep: it has no impact speeds and its crash-rate map is "
                             "all 0." % LABEL[m])
    notes = list(dict.fromkeys(notes))
    built = Built(sweep, figs, notes, skipped, stats)
    md = os.path.join(staging, "report.md")
    if cut_in:
        from .report_cut_in import write
        write(md, built, traces, events, case_info, sim_cmds)
    elif occupied:
        from .report_occupied import write
        write(md, built)
    else:
        from .report_scenario import write
        write(md, built)
    shutil.rmtree(os.path.join(staging, ".traces"), ignore_errors=True)
    return built
