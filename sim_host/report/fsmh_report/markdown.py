"""Markdown pieces shared by the per-sweep reports and the combined report."""

from .common import f2, pct, sweep_description
from .paper import crash_table, paper_column, paper_full_grid
from .scenarios import DPI, LABEL, LATERAL_MODELS, PAPER_CASES_BY_EGO


def md_figure(number, name, title, caption):
    return "![Figure %s. %s](%s)\n\n*Figure %s. %s* %s\n" % (number, title, name, number, title, caption)


def md_run_lines(s, models):
    """The first bullets of "What was run": sweep, models, rate, definitions."""
    L = ["- Sweep: %s." % sweep_description(s),
         "- Models: %s; %d case-model runs." % (", ".join(LABEL[m] for m in models), s["cases"] * len(models))]
    if "rate_hz" in s:
        L.append("- Controller and simulation rate: %s Hz." % s["rate_hz"])
    defs = s.get("definitions")
    if isinstance(defs, dict):
        L.append("- Definitions (from summary.json): " + "; ".join("%s = %s" % (k, v) for k, v in defs.items()) + ".")
    return L


def md_crash_table(summary, with_paper=True):
    """Crashes by ego speed with the paper's Table II (cut-in); the paper columns only for the paper's models."""
    models, rows = crash_table(summary)
    full = paper_full_grid(summary)
    has_paper = with_paper and "paper" in summary
    in_paper = {m: has_paper and paper_column(summary, m) is not None for m in models}
    out = []
    if full or not has_paper:
        head = ["ego km/h", "cases"]
        for m in models:
            head += ["%s fsmh" % LABEL[m]] + (["paper", "ratio"] if in_paper[m] else [])
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "|".join(["---:"] * len(head)) + "|")
        for ego, cases, vals in rows:
            cells = ["%g" % ego, str(cases)]
            for m in models:
                k, p = vals.get(m, (0, None))
                cells.append(str(k))
                if in_paper[m]:
                    cells += ["—" if p is None else str(p), "—" if not p else "%.2f" % (k / p)]
            out.append("| " + " | ".join(cells) + " |")
        cells = ["**total**", "**%d**" % summary["cases"]]
        for m in models:
            k = summary["models"][m]["crashes"]
            cells.append("**%d**" % k)
            if in_paper[m]:
                col = paper_column(summary, m)
                p = summary["paper"]["totals"][col] if col is not None else None
                cells += ["**%s**" % ("—" if p is None else p), "**%s**" % ("—" if not p else "%.2f" % (k / p))]
        out.append("| " + " | ".join(cells) + " |")
    else:
        head = ["ego km/h", "cases"]
        for m in models:
            head += ["%s fsmh" % LABEL[m], "rate"] + (["paper rate", "ratio"] if in_paper[m] else [])
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "|".join(["---:"] * len(head)) + "|")
        tot_paper_cases = sum(PAPER_CASES_BY_EGO.values())
        for ego, cases, vals in rows:
            cells = ["%g" % ego, str(cases)]
            pc = PAPER_CASES_BY_EGO.get(ego)
            for m in models:
                k, p = vals.get(m, (0, None))
                r = k / cases if cases else None
                pr = p / pc if (p is not None and pc) else None
                cells += [str(k), pct(k, cases)]
                if in_paper[m]:
                    cells += ["—" if pr is None else "%.1f %%" % (100 * pr),
                              "—" if not pr or r is None else "%.2f" % (r / pr)]
            out.append("| " + " | ".join(cells) + " |")
        cells = ["**total**", "**%d**" % summary["cases"]]
        for m in models:
            k = summary["models"][m]["crashes"]
            col = paper_column(summary, m)
            p = summary["paper"]["totals"][col] if col is not None else None
            r = k / summary["cases"]
            pr = p / tot_paper_cases if p is not None else None
            cells += ["**%d**" % k, "**%s**" % pct(k, summary["cases"])]
            if in_paper[m]:
                cells += ["**%s**" % ("—" if pr is None else "%.1f %%" % (100 * pr)),
                          "**%s**" % ("—" if not pr else "%.2f" % (r / pr))]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def md_speed_table(summary, speed_name):
    """Crashes and crash rate by speed per model, without the paper (every scenario)."""
    models, rows = crash_table(summary)
    head = [speed_name, "cases"]
    for m in models:
        head += [LABEL[m], "rate"]
    out = ["| " + " | ".join(head) + " |", "|" + "|".join(["---:"] * len(head)) + "|"]
    for v, cases, vals in rows:
        cells = ["%g" % v, str(cases)]
        for m in models:
            if m in vals:
                k = vals[m][0]
                cells += [str(k), pct(k, cases)]
            else:
                cells += ["—", "—"]
        out.append("| " + " | ".join(cells) + " |")
    cells = ["**total**", "**%d**" % summary["cases"]]
    for m in models:
        st = summary["models"][m]
        cells += ["**%d**" % st["crashes"], "**%s**" % pct(st["crashes"], st["cases"])]
    out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def md_outcomes(s, models):
    """Per model: crashes, reactions, steering, braking only, never reacted (and faults when any)."""
    with_faults = any(s["models"][m].get("faulted", 0) for m in models)
    L = ["| model | cases | crashes | reacted | steered | steered on CFS-LC (evasive) | braking only, no crash "
         "(pfs_only) | never reacted |" + (" faulted |" if with_faults else ""),
         "|---|---:|---:|---:|---:|---:|---:|---:|" + ("---:|" if with_faults else "")]
    for m in models:
        st = s["models"][m]
        n = st["cases"]

        def cell(k):
            return "%d (%s)" % (k, pct(k, n))
        lateral = m in LATERAL_MODELS
        L.append("| %s | %d | %s | %s | %s | %s | %s | %s |" % (
            LABEL[m], n, cell(st["crashes"]), cell(st["reacted"]), cell(st["steered"]) if lateral else "—",
            cell(st["cfs_lc_steered"]) if lateral else "—", cell(st["pfs_only"]) if lateral else "—",
            cell(n - st["reacted"])) + (" %s |" % cell(st.get("faulted", 0)) if with_faults else ""))
    L.append("")
    if with_faults:
        L.append("`faulted`: cases in which the controller reported a fault bit at least once and so commanded "
                 "its fail-safe (summary.json `faulted`; README \"Fail-safe\").\n")
    return L


def md_impact_table(models, stats, paper_medians):
    """Impact speed quantiles per model; the paper's medians in a column unless paper_medians is None."""
    with_paper = paper_medians is not None
    L = ["| model | crashes | median (m/s) |%s Q1 | Q3 | mean |" % (" paper median |" if with_paper else ""),
         "|---|---:|---:|%s---:|---:|---:|" % ("---:|" if with_paper else "")]
    for m in models:
        q = stats["impact"].get(m)
        paper = (" %s |" % f2(paper_medians.get(m), 1)) if with_paper else ""
        if q is None:
            L.append("| %s | 0 | — |%s — | — | — |" % (LABEL[m], paper))
        else:
            L.append("| %s | %d | %.2f |%s %.2f | %.2f | %.2f |" % (LABEL[m], q["n"], q["median"], paper, q["q1"],
                                                                   q["q3"], q["mean"]))
    L.append("")
    return L


def md_switch_table(stats, paper_switch):
    L = ["| | switches | median (s) | mean | Q1 | Q3 | min | max |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
    q = stats["switch"].get("fsm-h")
    if q is not None:
        L.append("| FSM-H, fsmh | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |" % (
            q["n"], q["median"], q["mean"], q["q1"], q["q3"], q["min"], q["max"]))
    else:
        L.append("| FSM-H, fsmh | 0 | — | — | — | — | — | — |")
    if paper_switch:
        L.append("| FSM-H, paper | — | %s | %s | %s | %s | — | — |" % (
            f2(paper_switch.get("median")), f2(paper_switch.get("mean")), f2(paper_switch.get("q1")),
            f2(paper_switch.get("q3"))))
    q = stats["switch"].get("fsm-lc")
    if q is not None:
        L.append("| FSM-LC steering start (for reference) | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |" % (
            q["n"], q["median"], q["mean"], q["q1"], q["q3"], q["min"], q["max"]))
    L.append("")
    return L


def md_skipped(skipped):
    """The figures this sweep has no data for, and why."""
    if not skipped:
        return []
    L = ["## Not in this report\n"]
    for what, why in skipped:
        L.append("- %s: %s" % (what, why))
    L.append("")
    return L


def md_notes(notes, with_traces=True):
    L = ["## Notes\n"]
    if notes:
        for n in notes:
            L.append("- " + n)
    else:
        L.append("- Every model crashed at least once and every figure has data.")
    L.append("- Figures are PNG at %d dpi, drawn with matplotlib (Agg) from cases.csv%s; quantiles by linear "
             "interpolation, as fsmh-sim computes them." %
             (DPI, ", summary.json and the traces above" if with_traces else " and summary.json"))
    L.append("")
    return L


def models_title(models):
    return ", ".join(LABEL[m] for m in models[:-1]) + (" and " if len(models) > 1 else "") + LABEL[models[-1]]

