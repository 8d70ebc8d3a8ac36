#!/usr/bin/env python3
"""fsmh — (re)generate the committed seed corpus of the fuzz targets (tests/fuzz/corpus/).

usage: make_seeds.py [DIR]   (default: the corpus folder beside this script)

corpus/step     fuzz_step and fuzz_wire: byte 0 controller, byte 1 parameter set,
                then raw Perception ticks, for both scalar builds (88-byte
                ticks for double, 48-byte for float; each build also mutates
                the other's)
corpus/prepare  fuzz_prepare: parameter edits (field, IEEE double) and a perception
corpus/decode   every fuzz_decode_<Msg>: mode, id/slot, DLC, 8 data bytes
corpus/planted  fuzz_planted (the runner's self-test): an input that crashes it
The seeds are deterministic: running this twice writes the same bytes. Files named
regression_* are reproducers of past findings, kept by hand; files named by a 40-digit
SHA-1 were added by scripts/fuzz-long.sh (a long campaign's new coverage, minimised
with libFuzzer's -merge=1). This script leaves both alone.
"""
import os
import random
import struct
import sys

HERE = os.path.dirname(os.path.realpath(__file__))
NAN = float("nan")
INF = float("inf")


def perception(fmt, ego_speed, ego_accel, ego_y, ego_vy, rel_x, rel_y, tgt_speed, tgt_vy, length=4.3, width=1.9,
               present=1, left=1, right=1, reserved0=0, reserved1=0):
    return struct.pack("<10%s4BI" % fmt, ego_speed, ego_accel, ego_y, ego_vy, rel_x, rel_y, tgt_speed, tgt_vy,
                       length, width, present, left, right, reserved0, reserved1)


def cut_in(fmt, ticks=24, left=1, right=1):
    out = b""
    rel_x, rel_y, ego = 15.0, 2.5, 25.0
    for _ in range(ticks):
        out += perception(fmt, ego, 0.0, 0.0, 0.0, rel_x, rel_y, 15.0, -1.5 if rel_y > 0 else 0.0,
                          left=left, right=right)
        rel_x += (15.0 - ego) * 0.1
        rel_y = max(0.0, rel_y - 0.15)
        ego = max(0.0, ego - 0.4)
    return out


def slow_lead(fmt, ticks=24):
    return b"".join(perception(fmt, 25.0, 0.0, 0.0, 0.0, 40.0 - 1.0 * t, 0.0, 15.0, 0.0, left=0, right=0)
                    for t in range(ticks))


def write(d, name, data):
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "corpus")
    step = os.path.join(root, "step")
    for fmt, sc in (("d", "double"), ("f", "float")):
        for model, label in ((0, "fsm"), (1, "fsm_lc"), (2, "fsm_h"), (5, "any_fsm_h"), (9, "any_badtag")):
            write(step, "%s_%s_cutin" % (sc, label), bytes([model, 0]) + cut_in(fmt))
        write(step, "%s_fsm_h_slowlead_jrc" % sc, bytes([2, 1]) + slow_lead(fmt))
        write(step, "%s_fsm_lc_cutin_100hz" % sc, bytes([1, 2]) + cut_in(fmt, 40))
        write(step, "%s_fsm_h_cutin_blocked" % sc, bytes([2, 8]) + cut_in(fmt, left=0, right=0))
        write(step, "%s_nonfinite" % sc, bytes([2, 0]) + cut_in(fmt, 4)
              + perception(fmt, NAN, 0.0, 0.0, 0.0, 15.0, 1.0, 15.0, -1.0)
              + perception(fmt, 25.0, 0.0, 0.0, 0.0, INF, 1.0, 15.0, -1.0)
              + perception(fmt, 25.0, -INF, 0.0, 0.0, 15.0, 1.0, 15.0, -1.0) + cut_in(fmt, 4))
        write(step, "%s_ranges_flags" % sc, bytes([1, 0])
              + perception(fmt, -0.5, 0.0, 0.0, 0.0, 15.0, 1.0, 15.0, -1.0)
              + perception(fmt, 101.0, 0.0, 0.0, 0.0, 15.0, 1.0, 15.0, -1.0)
              + perception(fmt, 25.0, 0.0, 0.0, 0.0, 15.0, 1.0, 15.0, -1.0, width=0.0)
              + perception(fmt, 25.0, 0.0, 0.0, 0.0, 15.0, 1.0, 15.0, -1.0, left=7, present=2)
              + perception(fmt, 25.0, 0.0, 0.0, 0.0, NAN, NAN, NAN, NAN, present=0, reserved0=9, reserved1=77))
        write(step, "%s_unprepared" % sc, bytes([0, 32]) + cut_in(fmt, 3))

    prep = os.path.join(root, "prepare")

    def edits(*pairs):
        return bytes([len(pairs)]) + b"".join(bytes([f]) + struct.pack("<d", v) for f, v in pairs)

    tail = perception("d", 25.0, 0.0, 0.0, 0.0, 15.0, 1.0, 15.0, -1.0)
    tail_f = perception("f", 25.0, 0.0, 0.0, 0.0, 15.0, 1.0, 15.0, -1.0)
    write(prep, "paper_default", edits() + tail)
    write(prep, "paper_default_float", edits() + tail_f)
    write(prep, "dt_min_tau_max", edits((0, 1e-4), (1, 10.0)) + tail)
    write(prep, "dt_max", edits((0, 1.0)) + tail)
    write(prep, "b_comf_nan", edits((5, NAN)) + tail)
    write(prep, "b_comf_above_b_max", edits((5, 7.0), (6, 6.0)) + tail)
    write(prep, "a_y_inconsistent", edits((11, 5.0), (12, 3.0)) + tail)
    write(prep, "lat_jerk_inf", edits((13, INF)) + tail)
    write(prep, "failsafe_zero", edits((20, 0.0)) + tail)
    write(prep, "enums_garbage", edits((21, 7.0), (22, 2.0), (23, 3.0), (24, 9.0), (25, 0.0)) + tail)
    write(prep, "jrc_float_counting", edits((21, struct.unpack("<d", bytes([1, 0, 0, 0, 0, 0, 0, 0]))[0])) + tail)

    dec = os.path.join(root, "decode")
    rnd = random.Random(157)
    patterns = {"zeros": bytes(8), "ones": bytes([0xFF] * 8), "alt55": bytes([0x55] * 8), "altAA": bytes([0xAA] * 8),
                "ramp": bytes(range(8))}
    for i in range(6):
        patterns["random%d" % i] = bytes(rnd.randrange(256) for _ in range(8))
    for name, data in patterns.items():
        write(dec, "ok_crc_" + name, bytes([0x07, 0, 0, 8]) + data)
    write(dec, "slot3_crc_random", bytes([0x07, 3, 0, 8]) + patterns["random0"])
    write(dec, "raw_id_bad_crc", bytes([0x02, 0x20, 0x01, 8]) + patterns["random1"])
    write(dec, "dlc7", bytes([0x05, 0, 0, 7]) + patterns["random2"])
    write(dec, "dlc255", bytes([0x05, 0, 0, 255]) + patterns["random3"])

    write(os.path.join(root, "planted"), "crash", b"FSMH planted crash")
    return 0


if __name__ == "__main__":
    sys.exit(main())
