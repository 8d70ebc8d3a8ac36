#!/usr/bin/env python3
"""fsmh — the freestanding float32 build of the ECU-side code, and its link.

1. Every ECU-side unit (lib/ and can_dbc/, the generated codec included:
   misra_notes/tools/ecu_units.py) is compiled with the build's flags plus
   -ffreestanding -fno-exceptions -fno-rtti -fno-threadsafe-statics and the
   float32 scalar (-DFSMH_SCALAR_FLOAT=1), into the static library
   libfsmh_freestanding.a.
2. tiny_main.cpp (its own _start, memcpy/memset/memmove/memcmp) is linked
   against it with -nostdlib: no libstdc++, no C library, no start files; only
   libm (the math functions) and libgcc (arithmetic helpers, no unwinder). Any
   reference to malloc, free, operator new/delete or exception support would
   be an undefined reference, so the link itself is the proof.
3. The program's symbols and dynamic dependencies are checked (no forbidden
   symbol, no libstdc++ or libc in DT_NEEDED) and it is run: exit status 0
   means prepare() and step() gave the specified commands.

usage: run_freestanding.py --build B --src S --out DIR [--cxx CXX] [--ar AR] [--nm NM] [--readelf R]
                           [--fixture FILE [--fixture-exceptions] --expect-undefined REGEX...]
Self-test mode (--fixture): FILE is compiled and linked into the program too;
exit 0 only if the link FAILS with an undefined reference matching every
REGEX (the link really rejects those symbols).
Exit status: 0 pass, 1 fail, 2 tool or usage error.
"""

import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "misra_notes", "tools"))
import ecu_units  # noqa: E402

FREESTANDING_FLAGS = ["-ffreestanding", "-fno-exceptions", "-fno-rtti", "-fno-threadsafe-statics",
                      "-DFSMH_SCALAR_FLOAT=1"]
DROP = [r"-fsanitize.*", r"-fno-sanitize.*", r"--coverage", r"-fprofile.*"]
FORBIDDEN = re.compile(r"^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|valloc|strdup|"
                       r"_Znw\w*|_Zna\w*|_Zdl\w*|_Zda\w*|__cxa_\w+|__gxx_personality\w*|_Unwind_\w+|"
                       r"_ZTI\w*|_ZTS\w*|_ZTV\w*|_ZSt9terminatev|_ZSt\d+__throw_\w+)(@.*)?$")


def run(argv, **kw):
    return subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--cxx", default="g++")
    ap.add_argument("--ar", default="ar")
    ap.add_argument("--nm", default="nm")
    ap.add_argument("--readelf", default="readelf")
    ap.add_argument("--archive", help="self-test: link against this already built archive instead of rebuilding")
    ap.add_argument("--fixture")
    ap.add_argument("--fixture-exceptions", action="store_true")
    ap.add_argument("--expect-undefined", action="append", default=[])
    a = ap.parse_args()
    src, build, out = (os.path.realpath(p) for p in (a.src, a.build, a.out))
    os.makedirs(out, exist_ok=True)
    objdir = os.path.join(out, "obj")

    units = ecu_units.load_units(build, src)
    print("freestanding: %d ECU-side unit(s): %s" % (len(units), ", ".join(
        os.path.relpath(u.file, build if u.scope == "can_dbc-gen" else src) for u in units)))
    archive = os.path.join(out, "libfsmh_freestanding.a")
    objs = []
    if a.archive:
        archive = os.path.realpath(a.archive)
        if not os.path.isfile(archive):
            print("no archive " + archive + " (the main freestanding test builds it)")
            return 2
    else:
        import contextlib
        import io
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            rc = ecu_units.compile_units(units, objdir, a.cxx, DROP, FREESTANDING_FLAGS, [], False, 2)
        if rc != 0:
            print("FAIL: the ECU-side code does not compile freestanding (see above)")
            return 1
        objs = [line for line in buf.getvalue().splitlines() if line.strip()]
        if os.path.exists(archive):
            os.remove(archive)
        p = run([a.ar, "rcs", archive] + objs)
        if p.returncode != 0:
            print("ar failed:\n" + p.stdout)
            return 2

    lib = ecu_units.lib_unit(units)
    base_flags = [f for f in ecu_units.strip_io(lib.args) if not any(re.fullmatch(d, f) for d in DROP)]
    main_obj = os.path.join(out, "tiny_main.o")
    p = run([a.cxx] + base_flags + FREESTANDING_FLAGS + ["-c", os.path.join(HERE, "tiny_main.cpp"), "-o", main_obj])
    if p.returncode != 0:
        print("FAIL: tiny_main.cpp does not compile:\n" + p.stdout)
        return 1
    link_objs = [main_obj]
    if a.fixture:
        fx_flags = [f for f in base_flags if f not in ("-fno-exceptions",)] + ["-ffreestanding", "-DFSMH_SCALAR_FLOAT=1"]
        if a.fixture_exceptions:
            fx_flags = [f for f in fx_flags if f not in ("-fno-rtti",)] + ["-fexceptions"]
        else:
            fx_flags += ["-fno-exceptions"]
        fx_obj = os.path.join(out, "fixture.o")
        p = run([a.cxx] + fx_flags + ["-c", os.path.realpath(a.fixture), "-o", fx_obj])
        if p.returncode != 0:
            print("fixture does not compile:\n" + p.stdout)
            return 2
        link_objs.append(fx_obj)
        # Keep the fixture's function: the program refers to nothing in it otherwise.
    exe = os.path.join(out, "tiny_freestanding")
    link = [a.cxx, "-nostdlib", "-o", exe] + link_objs + [archive, "-lm", "-lgcc", "-Wl,-z,defs",
                                                           "-Wl,--no-copy-dt-needed-entries"]
    print("link: " + " ".join(os.path.relpath(x, out) if x.startswith(out) else x for x in link))
    p = run(link)
    if a.fixture:
        if p.returncode == 0:
            print("SELF-TEST FAIL: the link succeeded with %s; it must fail" % a.fixture)
            return 1
        # "undefined reference to `sym'", or, when the symbol is in a library that is
        # not on the link line (libc behind libm): "undefined reference to symbol 'sym@@VER'".
        undefined = re.findall(r"undefined reference to [`']([^']+)'", p.stdout)
        undefined += [s.split("@")[0] for s in re.findall(r"undefined reference to symbol '([^']+)'", p.stdout)]
        print("link failed as required; undefined: " + ", ".join(sorted(set(undefined))))
        missing = [e for e in a.expect_undefined if not any(re.search(e, u) for u in undefined)]
        if missing:
            print("SELF-TEST FAIL: no undefined reference matched: " + ", ".join(missing) + "\n" + p.stdout)
            return 1
        print("SELF-TEST OK: the freestanding link rejects " + ", ".join(a.expect_undefined))
        return 0
    if p.returncode != 0:
        print("FAIL: the freestanding link failed:\n" + p.stdout)
        return 1

    errors = []
    # Symbols of the program, defined and undefined.
    p = run([a.nm, "-A", "-P", exe])
    names = [line.split()[1] for line in p.stdout.splitlines() if len(line.split()) >= 3]
    forbidden = sorted({n for n in names if FORBIDDEN.match(n)})
    if forbidden:
        errors.append("forbidden symbols in the program: " + ", ".join(forbidden))
    p = run([a.nm, "-u", exe])
    undefined = sorted({line.split()[-1] for line in p.stdout.splitlines() if line.strip()})
    p = run([a.readelf, "-d", exe])
    needed = re.findall(r"\(NEEDED\).*\[([^\]]+)\]", p.stdout)
    for n in needed:
        if re.match(r"lib(stdc\+\+|c\+\+|c)\.so", n) or "supc++" in n or "gcc_s" in n:
            errors.append("the program needs " + n)
    # What the archive itself needs from the platform.
    p = run([a.nm, "-u", "-A", archive])
    arch_undef = sorted({line.split()[-1] for line in p.stdout.splitlines() if line.strip()})
    p = run([a.nm, "--defined-only", "-A", archive])
    arch_def = {line.split()[-1] for line in p.stdout.splitlines() if line.strip()}
    platform = sorted(s for s in arch_undef if s not in arch_def)
    status = run([exe]).returncode
    if status != 0:
        errors.append("the freestanding program exited with status %d (prepare/step checks failed)" % status)
    result = {"units": [os.path.relpath(u.file, src) if u.file.startswith(src + "/") else u.file for u in units],
              "flags": FREESTANDING_FLAGS, "archive_undefined": platform, "program_undefined": undefined,
              "needed": needed, "exit_status": status, "errors": errors}
    with open(os.path.join(out, "result.json"), "w", encoding="utf-8") as f:
        json.dump(result, f, indent=1)
    print("archive %s: %d object(s); needs from the platform: %s" % (
        os.path.basename(archive), len(objs), ", ".join(platform) or "nothing"))
    print("flags: " + " ".join(FREESTANDING_FLAGS))
    print("program: DT_NEEDED %s; undefined at run time: %s" % (", ".join(needed) or "none", ", ".join(undefined)))
    print("program ran: exit status %d" % status)
    for e in errors:
        print("ERROR " + e)
    if errors:
        return 1
    print("OK: freestanding float32 archive links with -nostdlib (no libstdc++, no malloc/free, no operator "
          "new/delete, no exception support) and runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
