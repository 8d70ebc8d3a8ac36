#!/usr/bin/env python3
"""fsmh — the ECU-side translation units of a build, for the assurance checks.

Every assurance check (the static-analysis gate, the freestanding link, the
stack budget, the fuzz targets) works on the same set of translation units:
the ones of lib/ and can_dbc/ (including the codec that the can_dbc generator
writes into the build tree). They are read from the build's
compile_commands.json, so can_dbc is picked up automatically as soon as it is
part of the build; can_dbc/ sources that exist in the tree but are not (yet)
in the build are added with lib/'s flags plus can_dbc's include folders, so
that no can_dbc source escapes the checks.

usage:
  ecu_units.py list    --build B --src S
  ecu_units.py db      --build B --src S --out DIR [--headers] [--extra FILE]... [--only-extra]
  ecu_units.py compile --build B --src S --out DIR [--cxx CXX] [--drop REGEX]... [--add FLAG]...
                       [--extra FILE]... [--only-extra] [--jobs N]

  list     print one line per unit: "<scope> <file>" (scope lib, can_dbc, can_dbc-gen)
  db       write DIR/compile_commands.json with the units (and, with --headers,
           one stub unit per ECU-side header, so that every header is analysed
           even if no .cpp includes it); --extra adds a unit compiled with
           lib/'s flags (the gate's self-test fixtures)
  compile  compile every unit with the build's flags, the compiler replaced by
           --cxx, flags matching a --drop regex removed and --add flags
           appended; objects go to DIR, their paths are printed one a line
Exit status: 0 ok, 1 a compilation failed, 2 usage or input error.
"""

import argparse
import concurrent.futures
import json
import os
import re
import shlex
import subprocess
import sys

HEADER_EXT = (".hpp", ".h", ".hh", ".hxx")
SOURCE_EXT = (".cpp", ".cc", ".cxx")


def fail(msg, code=2):
    print("ecu_units: " + msg, file=sys.stderr)
    sys.exit(code)


def real(p):
    return os.path.realpath(p)


def under(path, root):
    root = real(root).rstrip("/") + "/"
    return real(path).startswith(root)


class Unit:
    def __init__(self, file, directory, args, scope, in_build=True):
        self.file = real(file)
        self.directory = directory
        self.args = args  # full argv, compiler first, including -c FILE and -o OBJ when from the build
        self.scope = scope
        self.in_build = in_build


def entry_args(entry):
    if "arguments" in entry:
        return list(entry["arguments"])
    return shlex.split(entry["command"])


def scope_of(path, src, build):
    if under(path, os.path.join(build, "can_dbc")):
        return "can_dbc-gen"
    if under(path, os.path.join(src, "can_dbc")):
        return "can_dbc"
    if under(path, os.path.join(src, "lib")):
        return "lib"
    return None


def load_units(build, src):
    db_path = os.path.join(build, "compile_commands.json")
    if not os.path.isfile(db_path):
        fail("no compile_commands.json in " + build)
    with open(db_path, encoding="utf-8") as f:
        entries = json.load(f)
    units = []
    seen = set()
    for e in entries:
        path = e["file"]
        if not os.path.isabs(path):
            path = os.path.join(e["directory"], path)
        sc = scope_of(path, src, build)
        if sc is None or real(path) in seen:
            continue
        seen.add(real(path))
        units.append(Unit(path, e["directory"], entry_args(e), sc))
    if not any(u.scope == "lib" for u in units):
        fail("no lib/ unit in " + db_path + " (is this an fsmh build?)")
    # can_dbc sources present in the tree but not in the build.
    can_src = os.path.join(src, "can_dbc")
    if os.path.isdir(can_src):
        for dirpath, _dirs, files in os.walk(can_src):
            for name in sorted(files):
                p = os.path.join(dirpath, name)
                if name.endswith(SOURCE_EXT) and real(p) not in seen:
                    seen.add(real(p))
                    units.append(Unit(p, build, can_fallback_args(units, src, p), "can_dbc", in_build=False))
    units.sort(key=lambda u: (u.scope, u.file))
    return units


def strip_io(args):
    """argv without the compiler, -o OBJ, -c FILE and the source file itself."""
    out = []
    skip = False
    for i, a in enumerate(args):
        if i == 0:
            continue
        if skip:
            skip = False
            continue
        if a in ("-o", "-c", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if a.endswith(SOURCE_EXT) and not a.startswith("-"):
            continue
        if a in ("-MD", "-MMD"):
            continue
        out.append(a)
    return out


def lib_unit(units):
    for u in units:
        if u.scope == "lib" and u.in_build:
            return u
    fail("no lib/ unit in the build")


def can_unit(units):
    for u in units:
        if u.scope in ("can_dbc", "can_dbc-gen") and u.in_build:
            return u
    return None


def can_fallback_args(units, src, file):
    base = lib_unit(units)
    flags = strip_io(base.args)
    extra = []
    for d in ("include", "src"):
        p = os.path.join(src, "can_dbc", d)
        if os.path.isdir(p):
            extra.append("-I" + p)
    return [base.args[0]] + flags + extra + ["-c", file]


def header_files(src, build):
    roots = [os.path.join(src, "lib", "include"), os.path.join(src, "can_dbc"), os.path.join(build, "can_dbc")]
    out = []
    for r in roots:
        if not os.path.isdir(r):
            continue
        for dirpath, dirs, files in os.walk(r):
            dirs[:] = [d for d in dirs if d != "CMakeFiles"]
            for name in sorted(files):
                if name.endswith(HEADER_EXT):
                    out.append(real(os.path.join(dirpath, name)))
    return sorted(set(out))


def flags_for_header(units, src, build, header):
    sc = scope_of(header, src, build)
    if sc == "lib":
        return strip_io(lib_unit(units).args), lib_unit(units).args[0]
    cu = can_unit(units)
    if cu is not None:
        return strip_io(cu.args), cu.args[0]
    # can_dbc not in the build: lib's flags plus can_dbc's include folders
    fb = can_fallback_args(units, src, header)
    return strip_io(fb), fb[0]


def included_headers(units):
    """Real paths of the non-system headers the units include (compiler -MM)."""
    out = set()
    for u in units:
        argv = [u.args[0]] + strip_io(u.args) + ["-MM", "-MG", u.file]
        try:
            p = subprocess.run(argv, cwd=u.directory, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        except OSError:
            continue
        if p.returncode != 0:
            continue
        for tok in p.stdout.replace("\\\n", " ").split():
            if tok.endswith(HEADER_EXT):
                path = tok if os.path.isabs(tok) else os.path.join(u.directory, tok)
                out.add(real(path))
    return out


def make_db(units, src, build, out, with_headers, extras, only_extra):
    os.makedirs(out, exist_ok=True)
    stub_dir = os.path.join(out, "header_units")
    os.makedirs(stub_dir, exist_ok=True)
    entries = []
    rows = []
    if not only_extra:
        for u in units:
            args = [u.args[0]] + strip_io(u.args) + ["-c", u.file]
            entries.append({"directory": u.directory, "arguments": args, "file": u.file})
            rows.append((u.scope + ("" if u.in_build else "(not-in-build)"), u.file))
        if with_headers:
            # Headers that some unit includes are analysed through it (the gate's
            # header filter covers lib/ and can_dbc/); the others get a unit of their own.
            included = included_headers(units)
            for h in header_files(src, build):
                if h in included:
                    rows.append(("header(included)", h))
                    continue
                flags, cxx = flags_for_header(units, src, build, h)
                rel = os.path.relpath(h, "/").replace("/", "_")
                stub = os.path.join(stub_dir, "hdr_" + rel + ".cpp")
                with open(stub, "w", encoding="utf-8") as f:
                    f.write('// generated by ecu_units.py: analyse %s on its own\n#include "%s"\n' % (h, h))
                entries.append({"directory": out, "arguments": [cxx] + flags + ["-c", stub], "file": stub})
                rows.append(("header", h))
    base = lib_unit(units)
    for x in extras:
        x = real(x)
        entries.append({"directory": out, "arguments": [base.args[0]] + strip_io(base.args) + ["-c", x],
                        "file": x})
        rows.append(("extra", x))
    with open(os.path.join(out, "compile_commands.json"), "w", encoding="utf-8") as f:
        json.dump(entries, f, indent=1)
    with open(os.path.join(out, "units.txt"), "w", encoding="utf-8") as f:
        for sc, p in rows:
            f.write("%s %s\n" % (sc, p))
    for sc, p in rows:
        print("%s %s" % (sc, p))


def compile_units(units, out, cxx, drops, adds, extras, only_extra, jobs):
    os.makedirs(out, exist_ok=True)
    todo = [] if only_extra else list(units)
    base = lib_unit(units)
    for x in extras:
        todo.append(Unit(x, out, [base.args[0]] + strip_io(base.args) + ["-c", real(x)], "extra"))
    pats = [re.compile(d) for d in drops]
    jobs_list = []
    names = set()
    for u in todo:
        flags = [a for a in strip_io(u.args) if not any(p.fullmatch(a) for p in pats)]
        stem = os.path.splitext(os.path.basename(u.file))[0]
        name = u.scope.replace("-", "_") + "_" + stem
        while name in names:
            name += "_"
        names.add(name)
        obj = os.path.join(out, name + ".o")
        argv = [cxx or u.args[0]] + flags + adds + ["-c", u.file, "-o", obj]
        jobs_list.append((u, argv, obj))

    def run(job):
        u, argv, obj = job
        p = subprocess.run(argv, cwd=u.directory, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        return job, p.returncode, p.stdout

    status = 0
    objs = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        for (u, argv, obj), rc, text in ex.map(run, jobs_list):
            if rc != 0:
                status = 1
                sys.stderr.write("ecu_units: compilation failed: %s\n  %s\n%s\n" % (u.file, " ".join(argv), text))
            else:
                if text.strip():
                    sys.stderr.write(text)
                objs.append(obj)
    for o in objs:
        print(o)
    return status


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["list", "db", "compile"])
    ap.add_argument("--build", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--out")
    ap.add_argument("--headers", action="store_true")
    ap.add_argument("--extra", action="append", default=[])
    ap.add_argument("--only-extra", action="store_true")
    ap.add_argument("--cxx")
    ap.add_argument("--drop", action="append", default=[])
    ap.add_argument("--add", action="append", default=[])
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    build = real(a.build)
    src = real(a.src)
    units = load_units(build, src)
    if a.mode == "list":
        for u in units:
            print("%s %s%s" % (u.scope, u.file, "" if u.in_build else " (not in the build)"))
        return 0
    if not a.out:
        fail("--out is required for " + a.mode)
    if a.mode == "db":
        make_db(units, src, build, real(a.out), a.headers, a.extra, a.only_extra)
        return 0
    return compile_units(units, real(a.out), a.cxx, a.drop, a.add, a.extra, a.only_extra, a.jobs)


if __name__ == "__main__":
    sys.exit(main())
