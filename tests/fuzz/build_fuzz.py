#!/usr/bin/env python3
"""fsmh — build the libFuzzer targets (clang 14, ASan + UBSan).

The ECU-side units of the build (lib/ and can_dbc/, the generated codec
included: misra_notes/tools/ecu_units.py) are recompiled with clang++ and
-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all, then
linked with each target:
  fuzz_step      step() of every controller with arbitrary perception bytes
  fuzz_prepare   prepare() with arbitrary parameter values, then step()
  fuzz_planted   the runner's self-test (crashes on "FSMH...")
and, when the build has can_dbc:
  fuzz_wire          step() behind the codec (quantize) with arbitrary perception bytes
  fuzz_decode_<Msg>  one target per decode() overload of the generated codec
                     header, found by parsing the header (so a message added
                     to fsmh.dbc gets its target without an edit here)

usage: build_fuzz.py --build B --src S --out DIR [--cxx clang++-14] [--jobs N]
Writes DIR/<target> executables and DIR/targets.txt ("<target> <corpus>" lines).
Exit status: 0 built, 1 a compilation or link failed, 2 usage or tool error.
"""

import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

import argparse
import concurrent.futures
import contextlib
import glob
import io
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "misra_notes", "tools"))
import ecu_units  # noqa: E402

SAN = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g", "-O1"]
DROP = [r"-fsanitize.*", r"-fno-sanitize.*", r"-O[0-3s]", r"-Werror", r"-g", r"-Wnull-dereference"]
DECODE = re.compile(r"DecodeStatus\s+decode\s*\(\s*const\s+Frame\s*&\s*\w+\s*,\s*msg::(\w+)\s*&\s*\w+\s*,"
                    r"\s*std::uint8_t\s*&\s*\w+\s*,\s*std::uint8_t\s*&\s*\w+\s*\)\s*noexcept\s*;")


def run(argv, cwd=None):
    p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=cwd)
    return p.returncode, p.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--cxx", default="clang++-14")
    ap.add_argument("--ar", default="ar")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    src, build, out = (os.path.realpath(p) for p in (a.src, a.build, a.out))
    os.makedirs(out, exist_ok=True)
    objdir = os.path.join(out, "obj")

    units = ecu_units.load_units(build, src)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = ecu_units.compile_units(units, objdir, a.cxx, DROP,
                                     ["-fsanitize=fuzzer-no-link"] + SAN + ["-Wno-unknown-warning-option"],
                                     [], False, a.jobs)
    if rc != 0:
        print("build_fuzz: the ECU-side code does not compile with %s and the sanitizers" % a.cxx)
        return 1
    objs = [x for x in buf.getvalue().splitlines() if x.strip()]
    archive = os.path.join(out, "libfsmh_ecu_fuzz.a")
    if os.path.exists(archive):
        os.remove(archive)
    rc, text = run([a.ar, "rcs", archive] + objs)
    if rc != 0:
        print("ar failed:\n" + text)
        return 2

    # Include folders and defines of the ECU-side code (lib's, plus can_dbc's when built).
    def defs_and_includes(unit):
        flags = ecu_units.strip_io(unit.args)
        return [f for f in flags if f.startswith(("-I", "-D", "-isystem", "-std="))]

    flags = defs_and_includes(ecu_units.lib_unit(units))
    can = ecu_units.can_unit(units)
    has_can = can is not None
    if has_can:
        flags += [f for f in defs_and_includes(can) if f not in flags]

    gen_dir = os.path.join(out, "generated")
    os.makedirs(gen_dir, exist_ok=True)
    targets = [("fuzz_step", os.path.join(HERE, "fuzz_step.cpp"), "step"),
               ("fuzz_prepare", os.path.join(HERE, "fuzz_prepare.cpp"), "prepare"),
               ("fuzz_planted", os.path.join(HERE, "fuzz_planted.cpp"), "planted")]
    messages = []
    if has_can:
        targets.append(("fuzz_wire", os.path.join(HERE, "fuzz_wire.cpp"), "step"))
        headers = glob.glob(os.path.join(build, "can_dbc", "**", "fsmh_codec.hpp"), recursive=True)
        if not headers:
            print("build_fuzz: can_dbc is built but no generated fsmh_codec.hpp was found under %s/can_dbc" % build)
            return 1
        text = open(headers[0], encoding="utf-8").read()
        messages = DECODE.findall(text)
        if not messages:
            print("build_fuzz: no decode() overload found in " + headers[0])
            return 1
        template = open(os.path.join(HERE, "decode_target.cpp.in"), encoding="utf-8").read()
        for m in messages:
            path = os.path.join(gen_dir, "fuzz_decode_%s.cpp" % m)
            body = template.replace("@MSG@", m)
            if not os.path.exists(path) or open(path, encoding="utf-8").read() != body:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(body)
            targets.append(("fuzz_decode_" + m, path, "decode"))

    def build_one(t):
        name, source, _corpus = t
        obj = os.path.join(out, name + ".o")
        rc1, t1 = run([a.cxx, "-std=c++17", "-fsanitize=fuzzer"] + SAN + flags + ["-I" + HERE, "-c", source,
                                                                                   "-o", obj])
        if rc1 != 0:
            return name, rc1, t1
        rc2, t2 = run([a.cxx, "-fsanitize=fuzzer"] + SAN + [obj, archive, "-lm", "-o", os.path.join(out, name)])
        return name, rc2, t1 + t2

    status = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        for name, rc, text in ex.map(build_one, targets):
            if rc != 0:
                status = 1
                print("build_fuzz: %s failed:\n%s" % (name, text))
    with open(os.path.join(out, "targets.txt"), "w", encoding="utf-8") as f:
        for name, _src, corpus in targets:
            f.write("%s %s\n" % (name, corpus))
    print("build_fuzz: %d ECU-side unit(s) instrumented; %d target(s): %s" % (
        len(units), len(targets), ", ".join(t[0] for t in targets)))
    if has_can:
        print("build_fuzz: %d decode() overload(s) in the codec header: %s" % (len(messages), ", ".join(messages)))
    else:
        print("build_fuzz: can_dbc is not in this build: no decode targets")
    return status


if __name__ == "__main__":
    sys.exit(main())
