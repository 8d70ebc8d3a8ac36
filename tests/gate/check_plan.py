#!/usr/bin/env python3
"""fsmh — checks of the guideline enforcement plan itself (misra_notes/).

usage:
  check_plan.py config     --src S [--clang-tidy BIN]
      every check disabled in misra_notes/clang-tidy.yaml has a one-line
      justification ("# -<check>: <reason>") and every justification names a
      disabled check; every disabled check name exists in clang-tidy; the
      configuration loads and enables checks; every cppcheck suppression line
      has a comment above it; every inline suppression (cppcheck-suppress,
      NOLINT) in lib/ and can_dbc/ carries a reason and is listed in
      misra_notes/deviations.md
  check_plan.py banned     --src S [--build B] [--extra FILE --expect "Rule x.y.z"...]
      constructs the ECU-side code (lib/, can_dbc/, the generated codec) never
      uses - the library functions, keywords and preprocessor forms of the
      MISRA rules listed in BANNED - and only the allowed system headers
  check_plan.py render     --src S
      rewrite the guideline table of misra_notes/README.md from guidelines.csv
  check_plan.py guidelines --src S [--build B] [--clang-tidy BIN] [--cppcheck BIN]
      misra_notes/guidelines.csv lists every MISRA C++:2023 guideline once
      (175 rules, 4 directives, with category and title) with an enforcement
      method; every clang-tidy check it names is enabled by the configuration;
      every cppcheck id it names exists; every compiler flag it names is used
      by the ECU-side build or the gate; every test it names is registered
      with ctest in build B; every deviation it names is recorded.
Exit status 0 when all hold, 1 otherwise, 2 on a usage or tool error.
"""

import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

import argparse
import csv
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.realpath(__file__))

EXPECTED_RULES = 175
EXPECTED_DIRS = 4
CATEGORIES = {"Mandatory", "Required", "Advisory"}
METHODS = {"compiler", "clang-tidy", "cppcheck", "test", "review", "n/a", "deviation"}


def run(argv):
    p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return p.returncode, p.stdout


def parse_tidy_config(path):
    text = open(path, encoding="utf-8").read()
    justified = {}
    for m in re.finditer(r"^# -(\S+?):\s*(.*)$", text, re.M):
        justified[m.group(1)] = m.group(2).strip()
    m = re.search(r"^Checks:\s*>-?\s*\n((?:[ \t]+\S.*\n)+)", text, re.M)
    if not m:
        raise SystemExit("check_plan: no 'Checks: >-' block in " + path)
    items = [x.strip() for x in m.group(1).replace("\n", " ").split(",") if x.strip()]
    disabled = [x[1:] for x in items if x.startswith("-") and x != "-*"]
    enabled = [x for x in items if not x.startswith("-")]
    return enabled, disabled, justified


def tidy_enabled_checks(tidy, config):
    rc, out = run([tidy, "--config-file=" + config, "--list-checks"])
    if rc != 0:
        raise SystemExit("check_plan: %s --list-checks failed:\n%s" % (tidy, out))
    return {line.strip() for line in out.splitlines() if re.fullmatch(r"\s+[a-z][\w.-]+", line)}


def tidy_all_checks(tidy):
    rc, out = run([tidy, "--checks=*", "--list-checks"])
    if rc != 0:
        raise SystemExit("check_plan: %s --list-checks failed" % tidy)
    return {line.strip() for line in out.splitlines() if re.fullmatch(r"\s+[a-z][\w.-]+", line)}


def ecu_files(src):
    for root in ("lib", "can_dbc"):
        base = os.path.join(src, root)
        for dirpath, _dirs, files in os.walk(base):
            for name in sorted(files):
                if name.endswith((".cpp", ".hpp", ".h", ".py", ".cc")):
                    yield os.path.join(dirpath, name)


def cmd_config(a):
    errors = []
    config = os.path.join(a.src, "misra_notes", "clang-tidy.yaml")
    enabled, disabled, justified = parse_tidy_config(config)
    for d in disabled:
        if d not in justified:
            errors.append("clang-tidy check disabled without a justification line: -" + d)
        elif len(justified[d]) < 10:
            errors.append("justification of -%s is too short: %r" % (d, justified[d]))
    for j in justified:
        if j not in disabled:
            errors.append("justification for a check that is not disabled: -" + j)
    all_checks = tidy_all_checks(a.clang_tidy)
    for d in disabled:
        if "*" in d:
            continue
        if d not in all_checks:
            errors.append("disabled check does not exist in %s: %s" % (a.clang_tidy, d))
    on = tidy_enabled_checks(a.clang_tidy, config)
    for d in disabled:
        pat = re.compile("^" + re.escape(d).replace(r"\*", ".*") + "$")
        bad = sorted(c for c in on if pat.match(c))
        if bad:
            errors.append("disabled check still enabled: " + ", ".join(bad))
    print("clang-tidy configuration: %d check(s) enabled, %d disabled, each justified" % (len(on), len(disabled)))

    supp = os.path.join(a.src, "misra_notes", "cppcheck-suppressions.txt")
    prev_comment = False
    n_supp = 0
    for i, line in enumerate(open(supp, encoding="utf-8"), 1):
        s = line.strip()
        if not s:
            prev_comment = False
            continue
        if s.startswith("#"):
            if s == "#":
                errors.append("%s:%d: a line holding only '#' (cppcheck 2.10 rejects it)" % (supp, i))
            prev_comment = True
            continue
        n_supp += 1
        if not prev_comment:
            errors.append("%s:%d: suppression without a justification comment above it: %s" % (supp, i, s))
    print("cppcheck suppressions file: %d suppression(s), each justified" % n_supp)

    deviations = open(os.path.join(a.src, "misra_notes", "deviations.md"), encoding="utf-8").read()
    n_inline = 0
    for path in ecu_files(a.src):
        for i, line in enumerate(open(path, encoding="utf-8", errors="replace"), 1):
            rel = os.path.relpath(path, a.src)
            m = re.search(r"cppcheck-suppress\s+(\w+)(.*)$", line)
            if m:
                n_inline += 1
                reason = m.group(2).strip()
                if not reason.startswith(";") or len(reason.lstrip("; ").strip()) < 10:
                    errors.append("%s:%d: inline cppcheck suppression without ' ; <reason>'" % (rel, i))
                if not re.search(re.escape(os.path.basename(path)) + r".*" + re.escape(m.group(1)), deviations) and \
                        not re.search(re.escape(m.group(1)) + r".*" + re.escape(os.path.basename(path)), deviations):
                    errors.append("%s:%d: inline suppression of %s is not listed in misra_notes/deviations.md"
                                  % (rel, i, m.group(1)))
            m = re.search(r"NOLINT(NEXTLINE|BEGIN|END)?(\(([^)]*)\))?(.*)$", line)
            if m:
                n_inline += 1
                if not m.group(3):
                    errors.append("%s:%d: NOLINT without a check list" % (rel, i))
                if len(m.group(4).strip(" :-/")) < 10 and m.group(1) != "END":
                    errors.append("%s:%d: NOLINT without a reason after it" % (rel, i))
                for chk in (m.group(3) or "").split(","):
                    chk = chk.strip()
                    if chk and chk not in deviations:
                        errors.append("%s:%d: NOLINT(%s) is not listed in misra_notes/deviations.md" % (rel, i, chk))
    print("inline suppressions in lib/ and can_dbc/: %d, each with a reason and a deviation record" % n_inline)
    for e in errors:
        print("ERROR " + e)
    return 1 if errors else 0


PLAN_BEGIN = "<!-- guideline table: generated from guidelines.csv by check_plan.py render; do not edit -->"
PLAN_END = "<!-- end of guideline table -->"


def render_plan(src):
    rows = list(csv.DictReader(open(os.path.join(src, "misra_notes", "guidelines.csv"), encoding="utf-8")))
    out = [PLAN_BEGIN, "", "| guideline | category | title | enforced by | how |", "|---|---|---|---|---|"]
    for r in rows:
        how = []
        if r["compiler"]:
            how.append("flags: " + ", ".join("`%s`" % f for f in r["compiler"].split()))
        if r["clang_tidy"]:
            how.append("clang-tidy: " + ", ".join("`%s`" % c for c in r["clang_tidy"].split()))
        if r["cppcheck"]:
            how.append("cppcheck: " + ", ".join("`%s`" % c for c in r["cppcheck"].split()))
        if r["test"]:
            how.append("tests: " + "; ".join("`%s...`" % t.strip() for t in r["test"].split("|")))
        if r["note"]:
            how.append(r["note"])
        title = r["title"].replace("|", "\\|")
        out.append("| %s | %s | %s | %s | %s |" % (r["guideline"], r["category"], title,
                                                  r["method"].replace("+", ", "),
                                                  "; ".join(how).replace("|", "\\|")))
    out += ["", PLAN_END]
    return "\n".join(out)


def cmd_guidelines(a):
    errors = []
    path = os.path.join(a.src, "misra_notes", "guidelines.csv")
    rows = list(csv.DictReader(open(path, encoding="utf-8")))
    config = os.path.join(a.src, "misra_notes", "clang-tidy.yaml")
    on = tidy_enabled_checks(a.clang_tidy, config)
    rc, errlist = run([a.cppcheck, "--errorlist"])
    cpp_ids = set(re.findall(r'<error id="([^"]+)"', errlist))
    # cppcheck ids that --errorlist does not print but the checker emits
    cpp_ids |= {"unusedFunction", "missingInclude", "missingIncludeSystem"}
    flags = set()
    if a.build and os.path.isfile(os.path.join(a.build, "compile_commands.json")):
        for e in json.load(open(os.path.join(a.build, "compile_commands.json"), encoding="utf-8")):
            cmd = e.get("command") or " ".join(e.get("arguments", []))
            if "/lib/" in e["file"] or "can_dbc" in e["file"]:
                flags |= set(cmd.split())
    sys.path.insert(0, HERE)
    import run_gate  # noqa: E402
    flags |= set(run_gate.EXTRA_WARNINGS)
    # the freestanding and stack checks add their own flags
    flags |= {"-ffreestanding", "-fno-exceptions", "-fno-rtti", "-fno-threadsafe-statics", "-fstack-usage",
              "-Wvla", "-nostdlib", "-fcallgraph-info=su", "-std=c++17", "-Werror", "-fsanitize=address,undefined",
              "-fsanitize=fuzzer", "-ffp-contract=off", "-fno-fast-math"}
    tests = None
    if a.build:
        rc, out = run(["ctest", "--test-dir", a.build, "-N"])
        if rc == 0:
            tests = [m.group(1) for m in re.finditer(r"Test\s+#\d+: (.*)$", out, re.M)]
    deviations = open(os.path.join(a.src, "misra_notes", "deviations.md"), encoding="utf-8").read()
    seen = set()
    n_rule = n_dir = 0
    by_method = {}
    for r in rows:
        gid = r["guideline"].strip()
        if not re.fullmatch(r"(Rule|Dir) \d+\.\d+\.\d+", gid):
            errors.append("bad guideline id: %r" % gid)
            continue
        if gid in seen:
            errors.append("listed twice: " + gid)
        seen.add(gid)
        if gid.startswith("Rule"):
            n_rule += 1
        else:
            n_dir += 1
        if r["category"] not in CATEGORIES:
            errors.append("%s: bad category %r" % (gid, r["category"]))
        if len(r["title"].strip()) < 8:
            errors.append("%s: no title" % gid)
        methods = [m.strip() for m in r["method"].split("+") if m.strip()]
        if not methods or any(m not in METHODS for m in methods):
            errors.append("%s: bad method %r (allowed: %s)" % (gid, r["method"], ", ".join(sorted(METHODS))))
        for m in methods:
            by_method[m] = by_method.get(m, 0) + 1
        for c in r["clang_tidy"].split():
            if c.startswith("clang-diagnostic-"):
                if "-W" + c[len("clang-diagnostic-"):] not in flags and c != "clang-diagnostic-error":
                    errors.append("%s: %s needs -W%s in the gate's or the build's flags"
                                  % (gid, c, c[len("clang-diagnostic-"):]))
                continue
            if c not in on:
                errors.append("%s: clang-tidy check %s is not enabled by misra_notes/clang-tidy.yaml" % (gid, c))
        if "clang-tidy" in methods and not r["clang_tidy"].split():
            errors.append("%s: method clang-tidy without a check" % gid)
        for c in r["cppcheck"].split():
            if c not in cpp_ids:
                errors.append("%s: cppcheck id %s does not exist in cppcheck --errorlist" % (gid, c))
        if "cppcheck" in methods and not r["cppcheck"].split():
            errors.append("%s: method cppcheck without an id" % gid)
        for f in r["compiler"].split():
            if f not in flags:
                errors.append("%s: compiler flag %s is not used by the ECU-side build or the gate" % (gid, f))
        if "compiler" in methods and not r["compiler"].split():
            errors.append("%s: method compiler without a flag" % gid)
        for t in [t.strip() for t in r["test"].split("|") if t.strip()]:
            norm = re.sub(r"\s+", "", t)
            if tests is not None and not any(re.sub(r"\s+", "", name).startswith(norm) for name in tests):
                errors.append("%s: no ctest test named %r... in %s" % (gid, t, a.build))
        if "test" in methods and not r["test"].strip():
            errors.append("%s: method test without a test" % gid)
        if ("n/a" in methods or "review" in methods) and len(r["note"].strip()) < 10:
            errors.append("%s: %s needs a note saying why/how" % (gid, r["method"]))
        for d in re.findall(r"D-\d\d", r["note"]):
            if d not in deviations:
                errors.append("%s: deviation %s is not recorded in misra_notes/deviations.md" % (gid, d))
        if "deviation" in methods and not re.search(r"D-\d\d", r["note"]):
            errors.append("%s: method deviation without a deviation id in the note" % gid)
    readme = open(os.path.join(a.src, "misra_notes", "README.md"), encoding="utf-8").read()
    i, k = readme.find(PLAN_BEGIN), readme.find(PLAN_END)
    if i < 0 or k < 0 or readme[i:k + len(PLAN_END)] != render_plan(a.src):
        errors.append("misra_notes/README.md's guideline table differs from guidelines.csv: "
                      "regenerate it with 'check_plan.py render --src .'")
    if n_rule != EXPECTED_RULES or n_dir != EXPECTED_DIRS:
        errors.append("expected %d rules and %d directives, found %d and %d"
                      % (EXPECTED_RULES, EXPECTED_DIRS, n_rule, n_dir))
    print("guidelines.csv: %d rules, %d directives; methods: %s" % (
        n_rule, n_dir, ", ".join("%s %d" % (k, v) for k, v in sorted(by_method.items()))))
    if tests is None:
        print("note: no build given (or ctest -N failed): test names not checked")
    for e in errors:
        print("ERROR " + e)
    return 1 if errors else 0


# Constructs the ECU-side code never uses, each with the MISRA C++:2023 guideline(s)
# it enforces (misra_notes/guidelines.csv cites them as "gate: banned constructs").
# Matched on the code with comments, string and character literals blanked out.
BANNED = [
    ("Rule 21.2.1", r"\b(atof|atoi|atol|atoll)\s*\("),
    ("Rule 21.2.2", r"\b(strcpy|strncpy|strcat|strncat|strlen|strcmp|strncmp|strchr|strrchr|strstr|strtok|strtol|"
                    r"strtoul|strtoll|strtoull|strtod|strtof|strerror|strcoll|strxfrm|strspn|strcspn|strpbrk)\s*\("),
    ("Rule 21.2.3", r"\bsystem\s*\("),
    ("Rule 21.2.4", r"\boffsetof\b"),
    ("Rule 21.6.1", r"\b(malloc|calloc|realloc|free|aligned_alloc)\s*\(|\bnew\b|\bdelete\b(?!\s*;)"),
    ("Rule 21.10.1", r"\bva_(list|start|arg|end|copy)\b|<cstdarg>|<stdarg\.h>"),
    ("Rule 21.10.2", r"\b(setjmp|longjmp)\b|<csetjmp>|<setjmp\.h>"),
    ("Rule 21.10.3", r"<csignal>|<signal\.h>|\bsignal\s*\(|\braise\s*\("),
    ("Rule 22.4.1", r"\berrno\b"),
    ("Rule 23.11.1", r"\b(unique_ptr|shared_ptr|make_unique|make_shared)\b"),
    ("Rule 24.5.1", r"<cctype>|<cwctype>|<ctype\.h>|\b(isalpha|isdigit|isspace|isupper|islower|isalnum|isprint|"
                    r"ispunct|isxdigit|iscntrl|isgraph|toupper|tolower)\s*\("),
    ("Rule 24.5.2", r"\b(memcpy|memmove|memcmp)\s*\("),
    ("Rule 25.5.1", r"\bsetlocale\b|locale::global"),
    ("Rule 26.3.1", r"\bvector\s*<\s*bool\b"),
    ("Rule 30.0.1", r"<cstdio>|<stdio\.h>|\b(printf|fprintf|sprintf|snprintf|scanf|sscanf|fopen|fclose|fread|fwrite|"
                    r"puts|putchar|getchar|fgets|fputs)\s*\("),
    ("Rule 18.1.1", r"\b(throw|try|catch)\b"),
    ("Rule 18.5.2", r"\b(abort|exit|_Exit|quick_exit|terminate)\s*\("),
    ("Rule 9.6.1", r"\bgoto\b"),
    ("Rule 12.3.1", r"\bunion\b"),
    ("Rule 10.4.1", r"\basm\b|__asm"),
    ("Rule 10.1.2", r"\bvolatile\b"),
    ("Rule 8.2.5", r"\breinterpret_cast\b"),
    ("Rule 8.2.3", r"\bconst_cast\b"),
    ("Rule 8.2.9", r"\btypeid\b|\bdynamic_cast\b"),
    ("Rule 7.11.1", r"\bNULL\b"),
    ("Rule 6.9.2", r"\b(short|long|signed|unsigned|int)\b"),
    ("Rule 5.13.3", r"(?<![\w.+-])0[0-7]+\b"),
    ("Rule 5.13.5", r"\b\d+[uU]?(l|ll)\b"),
    ("Rule 13.1.1", r"\bvirtual\b"),
    ("Rule 16.5.1", r"\boperator\s*(&&|\|\||&(?!&))"),
    ("Rule 19.0.2", r"^\s*#\s*define\s+\w+\("),
    ("Rule 19.0.4", r"^\s*#\s*undef\b"),
    ("Rule 19.3.1", r"^\s*#\s*define\b.*(#)"),
    ("Rule 6.7.1", r"^\s{4,}static\s+(?!constexpr\b|_assert\b)"),
    ("Rule 10.2.1", r"\benum\s+(class\s+|struct\s+)?\w+\s*\{"),
    ("Rule 10.2.2", r"\benum\s+(?!class\b|struct\b)\w+"),
    ("Rule 19.6.1", r"^\s*#\s*pragma\s+(?!once\b)|\b_Pragma\b"),
]
# System headers the ECU-side code may include (docs/design.md: freestanding headers only).
ALLOWED_SYSTEM_HEADERS = {"cmath", "cstdint", "cstddef", "limits", "array", "type_traits", "cfloat", "climits"}


def strip_code(text):
    """Blank out comments, string and character literals (keeping line structure)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'" and not (c == "'" and i > 0 and text[i - 1].isalnum() and text[i + 1:i + 2].isdigit()):
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (min(j, n) - i - 1) + (c if j < n else ""))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def ecu_code_files(src, build):
    roots = [os.path.join(src, "lib"), os.path.join(src, "can_dbc")]
    if build:
        roots.append(os.path.join(build, "can_dbc"))
    for r in roots:
        for dirpath, dirs, files in os.walk(r):
            dirs[:] = [d for d in dirs if d != "CMakeFiles"]
            for name in sorted(files):
                if name.endswith((".cpp", ".hpp", ".h", ".cc")):
                    yield os.path.join(dirpath, name)


def cmd_banned(a):
    files = list(ecu_code_files(a.src, a.build)) + [os.path.realpath(x) for x in a.extra]
    hits = []
    for path in files:
        raw = open(path, encoding="utf-8", errors="replace").read()
        code = strip_code(raw)
        rel = os.path.relpath(path, a.src) if path.startswith(a.src + "/") else path
        for rule, pat in BANNED:
            for m in re.finditer(pat, code, re.M):
                line = code.count("\n", 0, m.start()) + 1
                hits.append((rule, rel, line, m.group(0).strip()))
        if path.endswith((".hpp", ".h")) and not re.search(r"^\s*#\s*pragma\s+once\b", raw, re.M):
            hits.append(("Rule 19.2.1", rel, 1, "header without #pragma once"))
        for m in re.finditer(r'^\s*#\s*include\s*[<"]([^>"]*)[>"]', raw, re.M):
            if re.search(r"['\\\\]|/\*|//", m.group(1)):
                hits.append(("Rule 19.2.3", rel, raw.count("\n", 0, m.start()) + 1, "header name " + m.group(1)))
        for m in re.finditer(r'^\s*#\s*include\s*<([^>]+)>', raw, re.M):
            if m.group(1) not in ALLOWED_SYSTEM_HEADERS:
                line = raw.count("\n", 0, m.start()) + 1
                hits.append(("docs/design.md headers", rel, line, "#include <%s> (not a freestanding header fsmh allows)"
                             % m.group(1)))
    print("banned constructs: %d file(s) of lib/ and can_dbc/ scanned for %d construct(s)" % (len(files), len(BANNED)))
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump({"files": len(files), "constructs": len(BANNED),
                       "rules": sorted({r for r, _p in BANNED} | {"Rule 19.2.1", "Rule 19.2.3"}),
                       "violations": [{"rule": h[0], "file": h[1], "line": h[2], "text": h[3]} for h in hits]},
                      f, indent=1)
    for h in hits:
        print("VIOLATION %s: %s:%d: %s" % h)
    if not a.expect:
        return 1 if hits else 0
    got = {h[0] for h in hits}
    missing = [e for e in a.expect if e not in got]
    if not hits or missing:
        print("SELF-TEST FAIL: expected %s, got %s" % (", ".join(a.expect), ", ".join(sorted(got)) or "a pass"))
        return 1
    print("SELF-TEST OK: the banned-construct check fails on " + ", ".join(a.expect))
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["config", "guidelines", "banned", "render"])
    ap.add_argument("--src", required=True)
    ap.add_argument("--build")
    ap.add_argument("--clang-tidy", default="clang-tidy-14")
    ap.add_argument("--cppcheck", default="cppcheck")
    ap.add_argument("--extra", action="append", default=[])
    ap.add_argument("--expect", action="append", default=[])
    ap.add_argument("--json", help="banned: also write the result to this JSON file")
    a = ap.parse_args()
    a.src = os.path.realpath(a.src)
    if a.build:
        a.build = os.path.realpath(a.build)
    if a.mode == "banned":
        return cmd_banned(a)
    if a.mode == "render":
        # Rewrite the table between the markers of misra_notes/README.md.
        path = os.path.join(a.src, "misra_notes", "README.md")
        readme = open(path, encoding="utf-8").read()
        i, k = readme.find(PLAN_BEGIN), readme.find(PLAN_END)
        if i < 0 or k < 0:
            print("check_plan: no table markers in " + path)
            return 2
        with open(path, "w", encoding="utf-8") as f:
            f.write(readme[:i] + render_plan(a.src) + readme[k + len(PLAN_END):])
        print("check_plan: guideline table of %s regenerated" % path)
        return 0
    return cmd_config(a) if a.mode == "config" else cmd_guidelines(a)


if __name__ == "__main__":
    sys.exit(main())
