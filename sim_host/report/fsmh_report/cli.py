"""The fsmh-report command line, the error contract and the atomic publish.

usage: fsmh-report DIR [--sim FSMH_SIM] [--trace MODEL=CSV ...] [--quiet]
       fsmh-report DIR [DIR ...] --combined OUT [--sim FSMH_SIM] [--quiet]

One DIR: reads DIR/cases.csv and DIR/summary.json (written by `fsmh-sim sweep --out DIR`) and writes
DIR/report/: report.md and the figures it embeds. With --combined: reads every DIR (one per scenario,
say) and writes OUT/: report.md with the crash table across all models and scenarios, a combined
figure, and each sweep's own report in OUT/<scenario>-<grid>/; the sweep directories are not written.

Everything is built in a temporary directory beside the destination (DIR/.report.tmp.PID, or
.OUT.tmp.PID beside OUT) and renamed into place only when complete; an old report is renamed away
first and deleted after. Any bad input gives one line on stderr ("fsmh-report: ...") and exit status 1
(2 for a bad command line); no report is written then.
"""

import argparse
import logging
import os
import shutil
import signal
import sys
import warnings

from .errors import PROG, ReportError, UsageError
from .illustrative import parse_trace_specs
from .inputs import load_sweep


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message + " (see --help)")


def parser():
    ap = Parser(prog=PROG, description="Figures and report.md from fsmh-sim sweep directories: one DIR writes "
                "DIR/report/; several DIRs with --combined OUT write OUT/ (the crash table across models and "
                "scenarios, and each sweep's report).")
    ap.add_argument("dirs", metavar="DIR", nargs="+", help="sweep directory with cases.csv and summary.json")
    ap.add_argument("--combined", metavar="OUT", help="write one combined report of every DIR to OUT/ "
                    "(created or replaced; needed for more than one DIR)")
    ap.add_argument("--sim", metavar="FSMH_SIM", help="fsmh-sim to run the cut-in's illustrative case with "
                    "(default: the one next to this script, else fsmh-sim on PATH)")
    ap.add_argument("--trace", metavar="MODEL=CSV", action="append",
                    help="use this `fsmh-sim case --trace` CSV for MODEL instead of running fsmh-sim (repeatable; "
                         "one cut-in DIR only)")
    ap.add_argument("--quiet", action="store_true", help="print nothing on success")
    return ap


def publish(staging, final, parent, tag):
    """Renames staging to final; an existing final is moved to parent/.TAG.old.PID first, deleted after."""
    old = os.path.join(parent, ".%s.old.%d" % (tag, os.getpid()))
    moved = False
    if os.path.lexists(final):
        os.rename(final, old)
        moved = True
    try:
        os.rename(staging, final)
    except OSError:
        if moved:
            os.rename(old, final)
        raise
    if moved:
        if os.path.isdir(old) and not os.path.islink(old):
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.remove(old)


def make_staging(parent, tag):
    staging = os.path.join(parent, ".%s.tmp.%d" % (tag, os.getpid()))
    if os.path.lexists(staging):
        shutil.rmtree(staging)
    try:
        os.mkdir(staging)
    except OSError as e:
        raise ReportError("cannot create the report in %s: %s" % (parent, e.strerror or e))
    return staging


def check_combined_out(out, dirs):
    """OUT may be new or a previous combined report; never a sweep, an input's ancestor or another directory."""
    from .combined import COMBINED_MARK
    real = os.path.realpath(out)
    for d in dirs:
        rd = os.path.realpath(d)
        if rd == real or rd.startswith(real.rstrip("/") + "/"):
            raise ReportError("--combined %s would replace the sweep directory %s: choose another OUT" % (out, d))
    if os.path.lexists(out):
        mark = os.path.join(out, "report.md")
        ok = False
        if os.path.isdir(out) and not os.path.islink(out) and os.path.isfile(mark):
            try:
                with open(mark, encoding="utf-8") as f:
                    ok = f.readline().startswith(COMBINED_MARK)
            except (OSError, UnicodeDecodeError):
                ok = False
        if not ok:
            raise ReportError("--combined %s exists and is not an earlier combined report: remove it or choose "
                              "another OUT" % out)


def main(argv):
    warnings.simplefilter("ignore")
    logging.getLogger("matplotlib").setLevel(logging.ERROR)
    staging = None
    try:
        args = parser().parse_args(argv)
        dirs = [d.rstrip("/") or "/" for d in args.dirs]
        if len(dirs) > 1 and not args.combined:
            raise UsageError("several sweep directories need --combined OUT")
        if args.combined and args.trace:
            raise UsageError("--trace is for one cut-in DIR, not for --combined")
        if len(set(os.path.realpath(d) for d in dirs)) != len(dirs):
            raise UsageError("a sweep directory is given twice")
        parse_trace_specs(args.trace)
        from .study_inputs import is_study_dir
        if any(is_study_dir(d) for d in dirs):
            return study_main(dirs, args)
        # Validate every input before creating anything.
        sweeps = [load_sweep(d) for d in dirs]
        if args.trace and sweeps[0].scenario.name != "cut-in":
            raise UsageError("--trace gives the cut-in's illustrative case; %s is a %s sweep" %
                             (dirs[0], sweeps[0].scenario.name))
        from . import sweep_report
        if args.combined:
            from . import combined
            out = args.combined.rstrip("/") or "/"
            check_combined_out(out, dirs)
            parent = os.path.dirname(os.path.abspath(out))
            tag = os.path.basename(os.path.abspath(out))
            os.makedirs(parent, exist_ok=True)
            staging = make_staging(parent, tag)
            nfig = combined.build(sweeps, staging, args.sim)
            publish(staging, out, parent, tag)
            staging = None
            if not args.quiet:
                print("%s: wrote %s (report.md, %d sweeps, %d figures)" % (PROG, out, len(sweeps), nfig))
            return 0
        sweep_dir = dirs[0]
        staging = make_staging(sweep_dir, "report")
        built = sweep_report.build(sweeps[0], staging, args.trace, args.sim)
        final = os.path.join(sweep_dir, "report")
        publish(staging, final, sweep_dir, "report")
        staging = None
        if not args.quiet:
            print("%s: wrote %s (report.md and %d figures)" % (PROG, final, len(built.figures.files())))
        return 0
    except UsageError as e:
        sys.stderr.write("%s: %s\n" % (PROG, e))
        return 2
    except ReportError as e:
        sys.stderr.write("%s: %s\n" % (PROG, e))
        return 1
    except OSError as e:
        sys.stderr.write("%s: %s%s\n" % (PROG, e.strerror or e, (": " + e.filename) if e.filename else ""))
        return 1
    except KeyboardInterrupt:
        sys.stderr.write("%s: interrupted\n" % PROG)
        return 130
    except SystemExit as e:
        if e.code not in (0, None):
            sys.stderr.write("%s: terminated\n" % PROG)
        return e.code if isinstance(e.code, int) else 1
    except Exception as e:  # a bug: still one line, and no partial report
        sys.stderr.write("%s: internal error: %s: %s\n" % (PROG, type(e).__name__, str(e).replace("\n", " ")))
        return 1
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)


def study_main(dirs, args):
    """A sensitivity study directory (fsmh-sim sensitivity --out DIR): DIR/report/ with its figures."""
    from . import study_report
    from .study_inputs import load_study
    if len(dirs) > 1 or args.combined or args.trace:
        raise UsageError("a sensitivity study is reported alone: fsmh-report STUDY_DIR (no --combined, no --trace)")
    study = load_study(dirs[0])
    staging = make_staging(dirs[0], "report")
    try:
        files = study_report.build(study, staging)
        publish(staging, os.path.join(dirs[0], "report"), dirs[0], "report")
        staging = None
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
    if not args.quiet:
        print("%s: wrote %s (report.md and %d figures)" % (PROG, os.path.join(dirs[0], "report"), len(files)))
    return 0


def _on_term(signum, frame):
    raise SystemExit(128 + signum)


def run():
    signal.signal(signal.SIGTERM, _on_term)
    sys.exit(main(sys.argv[1:]))
