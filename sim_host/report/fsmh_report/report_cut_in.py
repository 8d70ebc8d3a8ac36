"""report.md of a cut-in sweep: the paper's comparison (when its ego speeds are in the sweep), the
illustrative case, every model by ego speed and the minimum TTC."""

from .common import f2, models_run, pct
from .illustrative import case_command
from .markdown import (md_crash_table, md_impact_table, md_notes, md_outcomes, md_run_lines, md_skipped,
                       md_speed_table, md_switch_table, models_title)
from .paper import paper_applies, paper_full_grid
from .scenarios import FSM_FAMILY, LABEL, PAPER_CASES_BY_EGO


def md_against_paper(s, stats):
    """A few data-driven sentences: where this sweep agrees with the paper and where it does not."""
    paper = s.get("paper") if paper_applies(s) else None
    models = models_run(s)
    if not paper:
        return []
    pt = dict(zip(paper["columns"], paper["totals"]))
    full = paper_full_grid(s)
    tot = {m: s["models"][m]["crashes"] for m in models}
    out = ["## Against the paper, in short\n"]
    if not full:
        out.append("- Not the full paper grid: crash counts compare as rates only, ratios between models directly.")
    for m in models:
        if full and pt.get(m):
            out.append("- %s crashes: %d, the paper %d (ratio %.2f)." % (LABEL[m], tot[m], pt[m], tot[m] / pt[m]))
    for a, b in (("fsm-h", "fsm"), ("fsm-h", "fsm-lc")):
        if a in tot and b in tot and tot[b] and pt.get(b):
            r, rp = tot[a] / tot[b], pt[a] / pt[b]
            if (r - 1.0) * (rp - 1.0) > 0:
                out.append("- %s / %s crash ratio %.3f, the paper %.3f: both %s 1." % (
                    LABEL[a], LABEL[b], r, rp, "below" if r < 1 else "above"))
            else:
                out.append("- %s / %s crash ratio %.3f, the paper %.3f: here %s crashes %s than %s, in the paper "
                           "%s." % (LABEL[a], LABEL[b], r, rp, LABEL[a], "less" if r < 1 else "more", LABEL[b],
                                    "less" if rp < 1 else "more"))
    pm = paper.get("median_impact_speed", {})
    for m in ("fsm-h", "fsm-lc"):
        q = stats["impact"].get(m)
        if q is not None and m in pm:
            out.append("- %s median impact speed %.2f m/s, the paper %.1f m/s (%+.2f m/s)." % (
                LABEL[m], q["median"], pm[m], q["median"] - pm[m]))
    if "fsm-h" in stats["impact"] and "fsm-lc" in stats["impact"] and stats["impact"]["fsm-h"] and \
            stats["impact"]["fsm-lc"]:
        d = stats["impact"]["fsm-h"]["median"] - stats["impact"]["fsm-lc"]["median"]
        out.append("- FSM-H's median impact speed is %.2f m/s %s FSM-LC's (the paper: %.1f m/s lower)." % (
            abs(d), "below" if d < 0 else "above", pm.get("fsm-lc", float("nan")) - pm.get("fsm-h", float("nan"))))
    q = stats["switch"].get("fsm-h")
    pst = paper.get("switch_ttc", {})
    if q is not None and "median" in pst:
        out.append("- TTC at FSM-H's brake-to-steer switch: median %.2f s, the paper %.2f s (ratio %.2f)." % (
            q["median"], pst["median"], q["median"] / pst["median"]))
    out.append("- The README's \"Known limits\" and docs/models.md discuss the known differences (FSM-H against "
               "FSM-LC, the switch TTC, the illustrative case).\n")
    return out


def write(path, built, traces, events, case_info, sim_cmds):
    s = built.sweep.summary
    figs, stats, notes = built.figures, built.stats, built.notes
    models = models_run(s)
    full = paper_full_grid(s)
    with_paper = paper_applies(s)
    paper = s.get("paper") if with_paper else {}
    paper = paper or {}
    L = []
    if all(m in FSM_FAMILY for m in models):
        L.append("# fsmh sweep report: FSM, FSM-LC and FSM-H in the UN R157 cut-in\n")
    else:
        L.append("# fsmh sweep report: %s in the UN R157 cut-in\n" % models_title(models))
    L.append("## What was run\n")
    L.extend(md_run_lines(s, models))
    if sim_cmds:
        shown = case_command("fsmh-sim", "MODEL", "TRACE.csv", s)
        L.append("- Illustrative case: `%s` for MODEL = fsm, fsm-lc, fsm-h (the sweep's parameter set, dt, "
                 "lateral actuation and lateral completion), run with %s." % (" ".join(shown), sim_cmds[0][0]))
    else:
        L.append("- Illustrative case: traces given with --trace: %s." %
                 ", ".join("%s = `%s`" % (LABEL[m], traces[m]["path"]) for m in FSM_FAMILY if m in traces))
    L.append("- Paper: Donà, Mattas, Ciuffo, \"Combining Evasive and Braking Reactions for Safety Reference Models "
             "in Automated Vehicles\" (JRC); its numbers as stored in summary.json. Compare ratios and shapes "
             "rather than raw counts (docs/models.md); the README's \"Known limits\" names where fsmh differs.")
    if paper and s["grid"] != "paper":
        L.append("- The paper's numbers belong to its own 75,600-case grid, not to this `%s` grid: the comparison "
                 "below is for orientation only." % s["grid"])
    if not full and paper:
        L.append("- This sweep is not the full 75,600-case paper grid, so the comparison with the paper uses crash "
                 "rates (crashes per case of the same ego speed, the paper's grid having %s cases per ego speed "
                 "70..130 km/h)." % "/".join(str(v) for v in PAPER_CASES_BY_EGO.values()))
    if any(m not in FSM_FAMILY for m in models):
        L.append("- CC driver, RSS and Reg157 are the regulation's reference models as the public reference "
                 "(ec-jrc/JRC-FSM) implements them (docs/models.md); the paper reports none of them.")
    L.append("")

    if with_paper:
        L.append("## Crashes by ego speed (the paper's Table II)\n")
        L.append(md_crash_table(s))
    else:
        L.append("## Crashes by ego speed\n")
        L.append(md_speed_table(s, "ego km/h"))
    L.append("")
    if paper and all(m in models for m in FSM_FAMILY):
        tot = {m: s["models"][m]["crashes"] for m in FSM_FAMILY}
        pt = dict(zip(paper["columns"], paper["totals"]))

        def ratio(a, b):
            return "—" if not b else "%.3f" % (a / b)
        L.append("| ratio of crash totals | fsmh | paper |")
        L.append("|---|---:|---:|")
        for a, b in (("fsm-h", "fsm"), ("fsm-h", "fsm-lc"), ("fsm-lc", "fsm")):
            L.append("| %s / %s | %s | %s |" % (LABEL[a], LABEL[b], ratio(tot[a], tot[b]),
                                                ratio(pt.get(a, 0), pt.get(b, 0))))
        L.append("")
    if figs.has("table"):
        L.append(figs.embed("table"))
    L.append(figs.embed("by_speed"))

    L.append("## Outcomes: braking only, steering\n")
    L.extend(md_outcomes(s, models))
    if paper:
        pcases = 75600
        rows = []
        if "fsm-h" in models and "fsm_h_braking_only" in paper:
            st = s["models"]["fsm-h"]
            rows.append(("FSM-H resolved by braking alone", st["pfs_only"], st["cases"], paper["fsm_h_braking_only"]))
        if "fsm-h" in models and "fsm_h_steered" in paper:
            st = s["models"]["fsm-h"]
            rows.append(("FSM-H steered", st["steered"], st["cases"], paper["fsm_h_steered"]))
        if "fsm-lc" in models and "fsm_lc_steered" in paper:
            st = s["models"]["fsm-lc"]
            rows.append(("FSM-LC steered (any lateral command)", st["steered"], st["cases"], paper["fsm_lc_steered"]))
            rows.append(("FSM-LC steered on CFS-LC (evasive)", st["cfs_lc_steered"], st["cases"],
                         paper["fsm_lc_steered"]))
        if rows:
            L.append("| compared with the paper | fsmh | paper (75,600 cases) | ratio of rates |")
            L.append("|---|---:|---:|---:|")
            for name, k, n, p in rows:
                L.append("| %s | %d (%s) | %d (%s) | %s |" % (name, k, pct(k, n), p, pct(p, pcases),
                                                             "—" if not p else "%.2f" % ((k / n) / (p / pcases))))
            L.append("")
            L.append("FSM-LC's `steered` counts every lateral command, including PFS-LC's pre-emptive lane change; "
                     "its CFS-LC-triggered (evasive) steering is the closer match to the paper's count.\n")

    L.append("## Impact speed\n")
    L.extend(md_impact_table(models, stats, paper.get("median_impact_speed", {}) if with_paper else None))
    L.append(figs.embed("impact"))

    if figs.has("switch"):
        L.append("## TTC at FSM-H's brake-to-steer switch\n")
        L.extend(md_switch_table(stats, paper.get("switch_ttc", {})))
        L.append(figs.embed("switch"))

    L.append("## Minimum TTC\n")
    L.append(min_ttc_table(built))
    L.append("")
    L.append(figs.embed("min_ttc"))

    L.append("## The illustrative hard cut-in\n")
    ci = case_info
    L.append("Ego %.0f km/h, cut-in %.0f km/h, initial bumper gap %.0f m, cut-in lateral speed %.2f m/s. The paper: "
             "FSM collides; FSM-LC avoids (3 then 5 m/s²); FSM-H avoids, braking at -4 m/s² first, then CFS-LC "
             "fires and braking is reset in favour of steering.\n" % (ci["ego"], ci["cutin"], ci["dist"], ci["lat"]))
    L.append("| model | outcome | reaction (t, s) | switch / steering (t, s) | TTC there (s) | min a_x (m/s²) | "
             "max abs a_y (m/s²) | min lateral gap side by side (m) |")
    L.append("|---|---|---:|---:|---:|---:|---:|---:|")
    for m in FSM_FAMILY:
        if m not in traces:
            continue
        t, ev = traces[m], events[m]
        ts = t["time_s"]
        outcome = ("collision at %.2f s, Δu %.2f m/s" % (ts[ev["collision"]], ev["impact_du"])
                   if ev["collision"] is not None else "no collision")
        L.append("| %s | %s | %s | %s | %s | %.2f | %.2f | %s |" % (
            LABEL[m], outcome, f2(ts[ev["react"]] if ev["react"] is not None else None),
            f2(ts[ev["switch"]] if ev["switch"] is not None else None), f2(ev.get("switch_ttc")),
            ev["min_ax"], ev["max_abs_ay"],
            "—" if ev["collision"] is not None or ev["side_gap"] is None else "%.2f" % ev["side_gap"]))
    L.append("")
    L.append(figs.embed("timeseries"))
    L.append(figs.embed("trajectories"))

    L.append("## Where the crashes are\n")
    L.append(figs.embed("density"))
    L.append(figs.embed("preventability"))
    pv = stats.get("preventability")
    if pv:
        L.append(pv + "\n")

    L.extend(md_against_paper(s, stats))
    L.extend(md_skipped(built.skipped))
    L.extend(md_notes(notes))
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(L))


def min_ttc_table(built):
    import numpy as np
    L = ["| model | cases | median min TTC (s) | Q1 | Q3 | min TTC < 1 s | min TTC < 2 s |",
         "|---|---:|---:|---:|---:|---:|---:|"]
    for m in built.sweep.models:
        v = built.sweep.data[m]["min_ttc"]
        v = v[np.isfinite(v)]
        if v.size == 0:
            L.append("| %s | 0 | — | — | — | — | — |" % LABEL[m])
            continue
        q1, med, q3 = np.percentile(v, [25, 50, 75])
        L.append("| %s | %d | %.2f | %.2f | %.2f | %s | %s |" % (LABEL[m], v.size, med, q1, q3,
                                                                 pct(int(np.sum(v < 1.0)), v.size),
                                                                 pct(int(np.sum(v < 2.0)), v.size)))
    return "\n".join(L)
