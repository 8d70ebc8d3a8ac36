#!/usr/bin/env python3
"""fsmh — the static-analysis gate: clang-tidy (misra_notes/clang-tidy.yaml) and
cppcheck's general checks over every ECU-side translation unit and header
(lib/ and can_dbc/, including the generated codec; misra_notes/tools/ecu_units.py).

usage: run_gate.py --build B --src S --out DIR [--clang-tidy BIN] [--cppcheck BIN]
                   [--config FILE] [--suppressions FILE] [--jobs N]
                   [--extra FILE]... [--only-extra] [--expect REGEX]...

Writes DIR/findings.txt (one finding a line) and DIR/summary.json (counts by
tool and check, the units analysed, the tool versions), prints them, and exits
0 when there is no finding, 1 when there is one or more, 2 on a tool or usage
error (never a pass).

Self-test mode (--expect, repeatable; used with --extra FIXTURE --only-extra):
exit 0 only if the gate FAILS and, for every REGEX, some finding in an --extra
file has a check id matching it; this proves on deliberately violating
snippets that the gate can fail.
"""

import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

import argparse
import concurrent.futures
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "misra_notes", "tools"))
import ecu_units  # noqa: E402

# Compiler warnings that the gate asks for on top of the build's own
# (reported as clang-diagnostic-<name>), so that the gate does not depend on
# which warning flags a target happens to carry.
EXTRA_WARNINGS = [
    "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wsign-conversion", "-Wshadow", "-Wfloat-equal",
    "-Wdouble-promotion", "-Wold-style-cast", "-Wcast-qual", "-Wvla", "-Wimplicit-fallthrough", "-Wundef",
    "-Wnull-dereference", "-Wunreachable-code", "-Wcomma", "-Wextra-semi", "-Wnon-virtual-dtor",
    "-Woverloaded-virtual", "-Wmissing-prototypes", "-Wzero-as-null-pointer-constant", "-Wdeprecated",
    "-Wimplicit-int-conversion", "-Wshorten-64-to-32", "-Wfloat-conversion", "-Wno-unknown-warning-option",
]

TIDY_LINE = re.compile(r"^(?P<file>/[^:]+):(?P<line>\d+):(?P<col>\d+): (?P<sev>warning|error): (?P<msg>.*?)"
                       r"(?: \[(?P<check>[^\]]+)\])?$")
CPPCHECK_LINE = re.compile(r"^(?P<file>[^:]+):(?P<line>\d+):(?P<col>\d+): (?P<sev>\w+): (?P<msg>.*) "
                           r"\[(?P<check>[^\]]+)\]$")


def tool_version(argv):
    try:
        out = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True).stdout
    except OSError:
        return "unavailable"
    for line in out.splitlines():
        if re.search(r"version|Cppcheck", line, re.I):
            return line.strip()
    return out.strip().splitlines()[0] if out.strip() else "unknown"


def in_scope(path, roots):
    p = os.path.realpath(path)
    return any(p == r or p.startswith(r.rstrip("/") + "/") for r in roots)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--clang-tidy", default="clang-tidy-14")
    ap.add_argument("--cppcheck", default="cppcheck")
    ap.add_argument("--config")
    ap.add_argument("--suppressions")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--extra", action="append", default=[])
    ap.add_argument("--only-extra", action="store_true")
    ap.add_argument("--expect", action="append", default=[])
    a = ap.parse_args()

    src = os.path.realpath(a.src)
    build = os.path.realpath(a.build)
    out = os.path.realpath(a.out)
    config = a.config or os.path.join(src, "misra_notes", "clang-tidy.yaml")
    supp = a.suppressions or os.path.join(src, "misra_notes", "cppcheck-suppressions.txt")
    for f in (config, supp):
        if not os.path.isfile(f):
            print("run_gate: missing " + f, file=sys.stderr)
            return 2
    os.makedirs(out, exist_ok=True)
    dbdir = os.path.join(out, "db")

    units = ecu_units.load_units(build, src)
    import contextlib
    import io
    with contextlib.redirect_stdout(io.StringIO()):
        ecu_units.make_db(units, src, build, dbdir, True, a.extra, a.only_extra)
    with open(os.path.join(dbdir, "compile_commands.json"), encoding="utf-8") as f:
        entries = json.load(f)
    with open(os.path.join(dbdir, "units.txt"), encoding="utf-8") as f:
        unit_rows = [line.rstrip("\n") for line in f if line.strip()]
    if not entries:
        print("run_gate: nothing to analyse", file=sys.stderr)
        return 2

    roots = [os.path.join(src, "lib"), os.path.join(src, "can_dbc"), os.path.join(build, "can_dbc")]
    roots = [os.path.realpath(r) for r in roots] + [os.path.realpath(x) for x in a.extra]
    header_filter = "^(" + "|".join(re.escape(r) for r in roots) + ")"

    # ---- clang-tidy, one process per unit
    def tidy(entry):
        argv = [a.clang_tidy, "--quiet", "--config-file=" + config, "-p", dbdir,
                "--header-filter=" + header_filter]
        argv += ["--extra-arg=" + w for w in EXTRA_WARNINGS]
        argv.append(entry["file"])
        p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        return entry["file"], p.returncode, p.stdout, p.stderr

    findings = []
    seen = set()
    tool_errors = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        for file, rc, stdout, stderr in ex.map(tidy, entries):
            got = 0
            lines = stdout.splitlines()
            for i, line in enumerate(lines):
                m = TIDY_LINE.match(line)
                if not m:
                    continue
                check = m.group("check")
                if not check:
                    # A multi-line message (e.g. the padding check's field order): the
                    # check name ends the message's last line, before the next diagnostic.
                    for nxt in lines[i + 1:]:
                        if TIDY_LINE.match(nxt):
                            break
                        tail = re.search(r" \[([A-Za-z0-9._,-]+)\]$", nxt)
                        if tail:
                            check = tail.group(1)
                            break
                if not check:
                    check = "clang-diagnostic-error" if m.group("sev") == "error" else "unknown"
                if not in_scope(m.group("file"), roots):
                    continue
                key = ("clang-tidy", os.path.realpath(m.group("file")), m.group("line"), m.group("col"), check)
                got += 1
                if key in seen:
                    continue
                seen.add(key)
                findings.append({"tool": "clang-tidy", "check": check, "file": os.path.realpath(m.group("file")),
                                 "line": int(m.group("line")), "message": m.group("msg")})
            if rc != 0 and got == 0:
                tool_errors.append("clang-tidy exited %d on %s without a finding:\n%s%s" % (rc, file, stdout, stderr))

    # ---- every ECU-side header compiles on its own (self-contained; 19.2.x precautions work)
    stub_dir = os.path.join(out, "self_contained")
    os.makedirs(stub_dir, exist_ok=True)
    headers = ecu_units.header_files(src, build) if not a.only_extra else []

    def self_contained(h):
        flags, cxx = ecu_units.flags_for_header(units, src, build, h)
        stub = os.path.join(stub_dir, os.path.relpath(h, "/").replace("/", "_") + ".cpp")
        with open(stub, "w", encoding="utf-8") as f:
            f.write('#include "%s"\n#include "%s"\n' % (h, h))  # twice: the include precaution must work
        p = subprocess.run([cxx] + flags + ["-fsyntax-only", stub], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, cwd=stub_dir)
        return h, p.returncode, p.stdout

    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        for h, rc, text in ex.map(self_contained, headers):
            if rc != 0:
                findings.append({"tool": "compiler", "check": "header-self-contained", "file": h, "line": 1,
                                 "message": "does not compile on its own (included twice): "
                                            + " ".join(text.split())[:300]})
                seen.add(("compiler", h))

    # ---- cppcheck over the same units
    cpp_argv = [a.cppcheck, "--project=" + os.path.join(dbdir, "compile_commands.json"),
                "--enable=warning,style,performance,portability", "--std=c++17", "--inline-suppr",
                "--suppressions-list=" + supp, "--quiet", "-j", str(max(1, a.jobs)),
                "--template={file}:{line}:{column}: {severity}: {message} [{id}]",
                "--cppcheck-build-dir=" + os.path.join(out, "cppcheck-build")]
    os.makedirs(os.path.join(out, "cppcheck-build"), exist_ok=True)
    p = subprocess.run(cpp_argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for line in p.stdout.splitlines():
        m = CPPCHECK_LINE.match(line)
        if not m:
            if line.strip() and not line.startswith(("Checking", "nofile")):
                tool_errors.append("cppcheck: unparsed output: " + line)
            continue
        path = m.group("file")
        if not os.path.isabs(path):
            path = os.path.join(dbdir, path)
        if not in_scope(path, roots):
            continue
        key = ("cppcheck", os.path.realpath(path), m.group("line"), m.group("check"))
        if key in seen:
            continue
        seen.add(key)
        findings.append({"tool": "cppcheck", "check": m.group("check"), "file": os.path.realpath(path),
                         "line": int(m.group("line")), "message": m.group("msg")})
    if p.returncode != 0:
        tool_errors.append("cppcheck exited %d:\n%s" % (p.returncode, p.stdout))

    findings.sort(key=lambda f: (f["file"], f["line"], f["tool"], f["check"]))
    by_tool = {"clang-tidy": {}, "cppcheck": {}, "compiler": {}}
    for f in findings:
        by_tool[f["tool"]][f["check"]] = by_tool[f["tool"]].get(f["check"], 0) + 1

    def rel(path):
        for base, label in ((build, "<build>"), (src, "")):
            if path.startswith(base + "/"):
                return (label + "/" if label else "") + os.path.relpath(path, base)
        return path

    with open(os.path.join(out, "findings.txt"), "w", encoding="utf-8") as f:
        for x in findings:
            f.write("%s:%d: [%s %s] %s\n" % (rel(x["file"]), x["line"], x["tool"], x["check"], x["message"]))
    summary = {
        "total": len(findings),
        "clang_tidy": {"findings": sum(by_tool["clang-tidy"].values()), "by_check": by_tool["clang-tidy"],
                       "version": tool_version([a.clang_tidy, "--version"]), "config": rel(config)},
        "cppcheck": {"findings": sum(by_tool["cppcheck"].values()), "by_check": by_tool["cppcheck"],
                     "version": tool_version([a.cppcheck, "--version"]),
                     "enable": "warning,style,performance,portability", "suppressions": rel(supp)},
        "headers_self_contained": {"checked": len(headers), "failed": sum(by_tool["compiler"].values())},
        "units": [r.split(" ", 1)[0] + " " + rel(r.split(" ", 1)[1]) for r in unit_rows],
        "tool_errors": len(tool_errors),
    }
    with open(os.path.join(out, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=1, sort_keys=True)

    print("gate: %d unit(s) analysed (%d .cpp, %d header on its own, %d extra); %d header(s) through the units" % (
        len(entries), sum(1 for r in unit_rows if not r.startswith(("header", "extra"))),
        sum(1 for r in unit_rows if r.startswith("header ")), sum(1 for r in unit_rows if r.startswith("extra")),
        sum(1 for r in unit_rows if r.startswith("header(included)"))))
    for r in unit_rows:
        print("  " + r.split(" ", 1)[0] + " " + rel(r.split(" ", 1)[1]))
    for x in findings:
        print("FINDING %s:%d: [%s %s] %s" % (rel(x["file"]), x["line"], x["tool"], x["check"], x["message"]))
    for e in tool_errors:
        print("TOOL ERROR " + e)
    print("gate: %d header(s) compiled on their own, %d not self-contained" % (
        len(headers), summary["headers_self_contained"]["failed"]))
    print("gate: clang-tidy %d finding(s), cppcheck %d finding(s), total %d; results in %s" % (
        summary["clang_tidy"]["findings"], summary["cppcheck"]["findings"], len(findings), out))

    if tool_errors and not findings:
        return 2
    rc = 1 if findings else 0
    if not a.expect:
        return rc
    # ---- self-test: the gate must have failed on the extra files, for the expected checks
    extra_files = {os.path.realpath(x) for x in a.extra}
    if rc != 1:
        print("SELF-TEST FAIL: the gate passed, but it should have failed (expected: %s)" % ", ".join(a.expect))
        return 1
    missing = [e for e in a.expect
               if not any(f["file"] in extra_files and re.search(e, f["check"]) for f in findings)]
    if missing:
        print("SELF-TEST FAIL: no finding in the fixture matched: " + ", ".join(missing))
        return 1
    print("SELF-TEST OK: the gate failed as expected (" + ", ".join(a.expect) + ")")
    return 0


if __name__ == "__main__":
    sys.exit(main())
