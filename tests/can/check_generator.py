#!/usr/bin/python3
"""gen_codec.py refuses DBC files that break the fsmh wire rules.

usage: check_generator.py GEN_CODEC DBC WORKDIR

The real DBC must pass `--check` and generate the same text twice; each
mutated copy below must fail with exit status 1 and the expected reason.
"""

import os
import re
import subprocess
import sys

MUTATIONS = [
    # (title, regex, replacement, expected message part)
    ("missing signal comment", r'^CM_ SG_ 288 EgoAccel "[^"]*";\n', "", "EgoAccel: no CM_ comment"),
    ("missing message comment", r'^CM_ BO_ 320 "[^"]*";\n', "", "FSMH_EgoLat: no CM_ comment"),
    ("DLC 7", r"^BO_ 256 FSMH_Sync: 8 SIM", "BO_ 256 FSMH_Sync: 7 SIM", "DLC must be 8"),
    ("overlapping signals", r"EgoAccel : 30\|18@1-", "EgoAccel : 29|18@1-", "overlaps"),
    ("Motorola byte order", r"EgoAccel : 30\|18@1-", "EgoAccel : 30|18@0-", "Intel"),
    ("no cycle time", r'^BA_ "GenMsgCycleTime" BO_ 352 100;\n', "", "GenMsgCycleTime must be"),
    ("bad send type", r'^BA_ "GenMsgSendType" BO_ 352 0;', 'BA_ "GenMsgSendType" BO_ 352 5;', "out of the ENUM"),
    ("base not a multiple of 0x20", r"(?<= )288(?=[ :;])", "304", "multiple of 0x20"),
    ("CRC not at bit 0", r"FSMH_ObjectPos_CRC : 0\|8@1\+ \(1,0\) \[0\|255\]", "FSMH_ObjectPos_CRC : 4|4@1+ (1,0) [0|15]",
     "needs FSMH_ObjectPos_CRC at 0|8"),
    ("counter too short", r"FSMH_Command_Counter : 8\|4@1\+ \(1,0\) \[0\|15\]",
     "FSMH_Command_Counter : 8|3@1+ (1,0) [0|7]", "needs FSMH_Command_Counter at 8|4"),
    ("payload below bit 12", r"EcuState : 12\|3@1\+", "EcuState : 11|3@1+", "overlaps"),
    ("range not whole raw steps", r"\[0\|131\.0715\] \"m/s\" FSMH_ECU\n SG_ EgoAccel",
     "[0|131.07155] \"m/s\" FSMH_ECU\n SG_ EgoAccel", "whole number of raw steps"),
    ("range outside the bits", r"\[0\|6\.3\] \"m\"", "[0|6.4] \"m\"", "outside the 6-bit raw range"),
    ("id beyond 11 bits", r"(?<= )768(?=[ :;])", "2048", "11-bit"),
    ("ids overlap another message's slots", r"(?<= )768(?=[ :;])", "677", "ids overlap those of FSMH_ExplainLat"),
    ("duplicate id", r"^BO_ 576 FSMH_ExplainCfs:", "BO_ 544 FSMH_ExplainCfs:", "duplicate message id"),
    ("unknown node", r"^BO_ 768 FSMH_EcuStatus: 8 FSMH_ECU", "BO_ 768 FSMH_EcuStatus: 8 GATEWAY", "not a node"),
    ("a 32-bit multiplexor", r" SG_ Tick : ", " SG_ Tick M : ", "multiplexor must be an unsigned integer"),
    ("two multiplexors", r" SG_ ObjRelX : 15\|25@1- ", " SG_ ObjRelX M : 15|25@1- ", "more than one multiplexor"),
    ("mN without a multiplexor", r" SG_ EgoAccel : ", " SG_ EgoAccel m1 : ", "without a multiplexor"),
    ("mN outside the multiplexor range", r" SG_ ObjLength : ", " SG_ ObjLength m8 : ", "outside the multiplexor"),
    ("extended multiplexing", r" SG_ ObjWidth : ", " SG_ ObjWidth m1M : ", "extended multiplexing"),
    ("plain signals overlapping in a multiplexed message", r"ObjWidth : 24\|6@1\+", "ObjWidth : 23|6@1+", "overlaps"),
    ("mN overlapping a plain signal", r" SG_ ObjWidth : 24\|6@1\+", " SG_ ObjWidth m2 : 23|6@1+", "overlaps"),
]


def run(gen, dbc, *extra):
    return subprocess.run([sys.executable, gen, "--dbc", dbc] + list(extra), capture_output=True, text=True)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    gen, dbc, workdir = argv
    os.makedirs(workdir, exist_ok=True)
    failures = []
    r = run(gen, dbc, "--check")
    if r.returncode != 0:
        failures.append("the real DBC fails: %s" % r.stderr.strip())
    outs = []
    for n in (1, 2):
        h = os.path.join(workdir, "gen%d" % n, "fsmh_codec.hpp")
        c = os.path.join(workdir, "gen%d" % n, "fsmh_codec.cpp")
        r = run(gen, dbc, "--header", h, "--source", c)
        if r.returncode != 0:
            failures.append("generation %d failed: %s" % (n, r.stderr.strip()))
            continue
        with open(h, encoding="utf-8") as fh, open(c, encoding="utf-8") as fc:
            outs.append(fh.read() + fc.read())
    if len(outs) == 2 and outs[0] != outs[1]:
        failures.append("generation is not deterministic")
    with open(dbc, encoding="utf-8") as f:
        text = f.read()
    for title, pattern, repl, expect in MUTATIONS:
        mutated, n = re.subn(pattern, repl, text, flags=re.M)
        if n < 1:
            failures.append("%s: pattern not found in the DBC (test out of date)" % title)
            continue
        path = os.path.join(workdir, "mutated.dbc")
        with open(path, "w", encoding="utf-8") as f:
            f.write(mutated)
        r = run(gen, path, "--check")
        line = r.stderr.strip()
        if r.returncode != 1 or expect not in line or "\n" in line or not line.startswith("gen_codec: "):
            failures.append("%s: exit %d, stderr %r (expected one line with %r)" % (title, r.returncode, line, expect))
    r = run(gen, os.path.join(workdir, "no-such.dbc"), "--check")
    if r.returncode != 1 or "no-such.dbc" not in r.stderr:
        failures.append("a missing DBC: exit %d, %r" % (r.returncode, r.stderr))
    for f in failures:
        print("check_generator: " + f, file=sys.stderr)
    if failures:
        return 1
    print("check_generator: real DBC accepted, %d broken variants rejected" % len(MUTATIONS))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
