#!/usr/bin/env python3
"""fsmh — what the C ABI's libraries export and need (c_api/, ctest -L capi).

usage: check_exports.py --nm NM --readelf READELF --header fsmh_c.h [--header MORE.h]...
                        [--shared LIB.so] [--static LIB.a] [--program EXE]...
                        [--sanitized] [--expect CATEGORY]...

Checks, with nm and readelf:
  extra-export    a library defines a global symbol that fsmh_c.h does not declare
                  (`nm -D --defined-only` for the shared library, `nm -g --defined-only` for the static)
  missing-export  a function fsmh_c.h declares (FSMH_C_API ... fsmh_xxx(...)) is not defined
  cxx-runtime     an undefined reference to the C++ runtime: mangled names (_Z...), __cxa_*,
                  __gxx_personality*, _Unwind_* (operator new/delete, exceptions, RTTI, guards);
                  glibc's __cxa_finalize (crtbeginS.o's weak reference in every shared object) excepted
  heap            an undefined reference to malloc, calloc, realloc, free, aligned_alloc, ...
  needs-libstdcxx libstdc++ in a DT_NEEDED entry of the shared library or of a --program
  soname          the shared library's SONAME is not libfsmh_c.so.<FSMH_C_ABI_VERSION of the header>
  comdat          the static library holds COMDAT section groups (`readelf -g`): a program that also
                  links lib/'s own code (libfsmh.a, the same inline functions) keeps its own copy of
                  each group and discards the library's, whose localized references then point into
                  discarded sections and the link fails (c_api/CMakeLists.txt removes the groups)
--sanitized: the objects are built with -fsanitize=address,undefined; the instrumentation's own
references (__asan_*, __ubsan_*, __sanitizer_*, __lsan_*) are ignored.

Exit 0 when nothing is found, 1 when something is, 2 on a usage or tool error. Self-test mode
(--expect, repeatable): exit 0 only if the check fails AND reports every CATEGORY given.
"""

import sys

sys.dont_write_bytecode = True

import argparse
import os
import re
import subprocess

CXX_RUNTIME = re.compile(r"^(_Z\w+|__cxa_\w+|__gxx_personality\w*|_Unwind_\w+)$")
# glibc's, not the C++ runtime's: the weak reference every shared object gets from crtbeginS.o.
NOT_CXX = {"__cxa_finalize"}
HEAP = re.compile(r"^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|valloc|strdup)$")
SANITIZER = re.compile(r"^(__asan_\w+|__ubsan_\w+|__sanitizer_\w+|__lsan_\w+)$")


def run(argv):
    p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        print("check_exports: %s failed: %s" % (" ".join(argv), p.stderr.strip()))
        sys.exit(2)
    return p.stdout


def declared_functions(header):
    text = open(header, encoding="utf-8").read()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return set(re.findall(r"\bFSMH_C_API\b[^;{]*?\b(fsmh_\w+)\s*\(", text, flags=re.S))


def abi_version(header):
    m = re.search(r"^\s*#\s*define\s+FSMH_C_ABI_VERSION\s+(\d+)", open(header, encoding="utf-8").read(), re.M)
    return m.group(1) if m else None


def symbols(nm, args, path):
    """(name, type letter) pairs of `nm -P <args> path` (archive member headers skipped)."""
    out = []
    for line in run([nm, "-P"] + args + [path]).splitlines():
        parts = line.split()
        if len(parts) >= 2 and not parts[0].endswith(":"):
            name, kind = parts[0], parts[1]
            out.append((name.split("@")[0], kind))
    return out


def needed(readelf, path):
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", run([readelf, "-d", path]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nm", required=True)
    ap.add_argument("--readelf", required=True)
    ap.add_argument("--header", action="append", required=True, help="fsmh_c.h first; more headers add declarations")
    ap.add_argument("--shared")
    ap.add_argument("--static")
    ap.add_argument("--program", action="append", default=[])
    ap.add_argument("--sanitized", action="store_true")
    ap.add_argument("--expect", action="append", default=[])
    a = ap.parse_args()
    for p in a.header + [a.shared, a.static] + a.program:
        if p and not os.path.isfile(p):
            print("check_exports: no such file: " + p)
            return 2
    if not (a.shared or a.static):
        print("check_exports: give --shared and/or --static")
        return 2

    declared = set()
    for h in a.header:
        declared |= declared_functions(h)
    if len(declared) < 5:
        print("check_exports: found only %d FSMH_C_API declarations in %s" % (len(declared), ", ".join(a.header)))
        return 2
    findings = []  # (category, text)

    libs = []
    if a.shared:
        libs.append(("shared", a.shared, ["-D", "--defined-only"], ["-D", "--undefined-only"]))
    if a.static:
        libs.append(("static", a.static, ["-g", "--defined-only"], ["--undefined-only"]))
    for label, path, def_args, undef_args in libs:
        defined = {n for n, k in symbols(a.nm, def_args, path) if k not in ("U", "w", "v")}
        for n in sorted(defined - declared):
            findings.append(("extra-export", "%s library defines %s, which fsmh_c.h does not declare" % (label, n)))
        for n in sorted(declared - defined):
            findings.append(("missing-export", "%s library does not define %s (declared in fsmh_c.h)" % (label, n)))
        undefined = {n for n, _k in symbols(a.nm, undef_args, path)}
        if a.sanitized:
            undefined = {n for n in undefined if not SANITIZER.match(n)}
        for n in sorted(undefined):
            if CXX_RUNTIME.match(n) and n not in NOT_CXX:
                findings.append(("cxx-runtime", "%s library references the C++ runtime: %s" % (label, n)))
            if HEAP.match(n):
                findings.append(("heap", "%s library references the heap: %s" % (label, n)))
        if label == "static":
            groups = re.findall(r"COMDAT group section \[\s*\d+\] `[^']*' \[([^\]]+)\]", run([a.readelf, "-g", "-W", path]))
            if groups:
                findings.append(("comdat", "static library has %d COMDAT group(s): %s" % (
                    len(groups), ", ".join(groups[:5]) + (", ..." if len(groups) > 5 else ""))))
        print("%s library %s: %d global definitions (%d declared in fsmh_c.h), %d undefined references"
              % (label, os.path.basename(path), len(defined), len(declared), len(undefined)))

    if a.shared:
        for lib in needed(a.readelf, a.shared):
            if lib.startswith("libstdc++"):
                findings.append(("needs-libstdcxx", "shared library needs " + lib))
        m = re.search(r"\(SONAME\)\s+Library soname: \[([^\]]+)\]", run([a.readelf, "-d", a.shared]))
        want = "libfsmh_c.so." + str(abi_version(a.header[0]))
        if not m or m.group(1) != want:
            findings.append(("soname", "SONAME %s, expected %s" % (m.group(1) if m else "(none)", want)))
        else:
            print("SONAME " + m.group(1))
    for prog in a.program:
        libs_needed = needed(a.readelf, prog)
        for lib in libs_needed:
            if lib.startswith("libstdc++"):
                findings.append(("needs-libstdcxx", "%s needs %s" % (os.path.basename(prog), lib)))
        print("%s needs: %s" % (os.path.basename(prog), ", ".join(libs_needed) or "(nothing)"))

    for cat, text in findings:
        print("FINDING %s: %s" % (cat, text))
    if not a.expect:
        if findings:
            return 1
        print("OK: exactly the %d functions of fsmh_c.h are exported; no C++ runtime, no heap, no COMDAT group"
              % len(declared))
        return 0
    got = {c for c, _t in findings}
    missing = [e for e in a.expect if e not in got]
    if not findings or missing:
        print("SELF-TEST FAIL: expected findings %s, got %s" % (", ".join(a.expect), ", ".join(sorted(got)) or "none"))
        return 1
    print("SELF-TEST OK: the check reports " + ", ".join(a.expect))
    return 0


if __name__ == "__main__":
    sys.exit(main())
