#!/usr/bin/python3
"""Decode the codec's frames with an independent DBC library (canmatrix).

usage: check_canmatrix.py DBC SELFTEST WORKDIR

Runs `SELFTEST frames WORKDIR/selftest.log WORKDIR/selftest.json`, loads the
DBC with canmatrix (Debian python3-canmatrix), and for every line of the
candump log checks:
  * the line format "(sec.usec) vcan0 ID#DATA" (6 decimals, 3 hex digits of id,
    upper-case hex data);
  * canmatrix knows the id and the frame is the message the JSON says;
  * every payload signal decoded by canmatrix equals the physical value the
    codec was given: within half a resolution step (plus the scalar's
    representation error) for scaled signals, exactly for integers/enums;
  * the counter signal equals the counter used, the CRC signal equals a CRC-8
    SAE J1850 computed here over Data ID + bytes 1..7;
  * canmatrix turning its decoded values back into raw values and packing
    them reproduces the bytes exactly.
Every message of the DBC must appear. Exit 0 on success, 1 on a mismatch.
"""

import json
import logging
import os
import re
import subprocess
import sys

logging.disable(logging.CRITICAL)  # canmatrix logs "ldf is not supported" etc.
import canmatrix  # noqa: E402
import canmatrix.formats  # noqa: E402

LINE_RE = re.compile(r"^\((\d+)\.(\d{6})\) (vcan0) ([0-9A-F]{3})#((?:[0-9A-F]{2}){0,8})$")


def crc8_j1850(data):
    crc = 0xFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    dbc, selftest, workdir = argv
    os.makedirs(workdir, exist_ok=True)
    log_path = os.path.join(workdir, "selftest.log")
    json_path = os.path.join(workdir, "selftest.json")
    subprocess.run([selftest, "frames", log_path, json_path], check=True)
    assert crc8_j1850(b"123456789") == 0x4B

    db = canmatrix.formats.loadp_flat(dbc)
    with open(json_path, encoding="utf-8") as f:
        expected = json.load(f)
    float_build = expected["scalar"] == "float"
    eps = 2.0 ** -23 if float_build else 2.0 ** -52
    with open(log_path, encoding="utf-8") as f:
        lines = f.read().splitlines()

    failures = []
    seen = set()
    if len(lines) != len(expected["frames"]):
        failures.append("log has %d lines, JSON %d frames" % (len(lines), len(expected["frames"])))
    last_time = None
    for lineno, (line, exp) in enumerate(zip(lines, expected["frames"]), start=1):
        m = LINE_RE.match(line)
        if not m:
            failures.append("line %d: not candump format: %r" % (lineno, line))
            continue
        t = int(m.group(1)) * 1000000 + int(m.group(2))
        if last_time is not None and t <= last_time:
            failures.append("line %d: time does not increase" % lineno)
        last_time = t
        frame_id = int(m.group(4), 16)
        data = bytes.fromhex(m.group(5))
        if frame_id != exp["id"] or lineno != exp["line"]:
            failures.append("line %d: id 0x%03X, JSON says 0x%03X" % (lineno, frame_id, exp["id"]))
            continue
        frame = db.frame_by_id(canmatrix.ArbitrationId(frame_id))
        if frame is None:
            failures.append("line %d: canmatrix does not know id 0x%03X" % (lineno, frame_id))
            continue
        if frame.name != exp["message"]:
            failures.append("line %d: canmatrix says %s, JSON %s" % (lineno, frame.name, exp["message"]))
            continue
        if len(data) != frame.size:
            failures.append("line %d: %d data bytes, DBC says %d" % (lineno, len(data), frame.size))
            continue
        seen.add(frame.name)
        decoded = frame.decode(bytearray(data))
        where = "line %d %s" % (lineno, frame.name)
        crc_name, ctr_name = frame.name + "_CRC", frame.name + "_Counter"
        want_crc = crc8_j1850(bytes([frame_id & 0xFF, (frame_id >> 8) & 0xFF]) + data[1:8])
        if decoded[crc_name].raw_value != want_crc:
            failures.append("%s: CRC signal %d, computed %d" % (where, decoded[crc_name].raw_value, want_crc))
        if decoded[ctr_name].raw_value != exp["counter"]:
            failures.append("%s: counter %d, expected %d" % (where, decoded[ctr_name].raw_value, exp["counter"]))
        payload_names = [s.name for s in frame.signals if s.name not in (crc_name, ctr_name)]
        if sorted(payload_names) != sorted(exp["signals"].keys()):
            failures.append("%s: signals %s vs JSON %s" % (where, payload_names, list(exp["signals"].keys())))
            continue
        for sig in frame.signals:
            if sig.name in (crc_name, ctr_name):
                continue
            got = decoded[sig.name]
            want = exp["signals"][sig.name]
            factor = float(sig.factor)
            if factor != 1.0 or float(sig.offset) != 0.0:
                phys = float(got.phys_value)
                tol = 0.5 * factor * (1.0 + 1e-9) + 4.0 * eps * abs(want)
                if abs(phys - want) > tol:
                    failures.append("%s.%s: canmatrix %.10g, encoded %.10g (tol %.3g)" %
                                    (where, sig.name, phys, want, tol))
            else:
                if got.raw_value != want:
                    failures.append("%s.%s: canmatrix %d, encoded %d" % (where, sig.name, got.raw_value, want))
                if sig.values and want in sig.values and got.named_value != sig.values[want]:
                    failures.append("%s.%s: value name %s" % (where, sig.name, got.named_value))
        # canmatrix converts its decoded physical values back to raw and packs
        # them into the same bytes (canmatrix 0.9.5: Frame.encode takes raw values).
        raws = {}
        for name, d in decoded.items():
            raw = frame.signal_by_name(name).phys2raw(d.phys_value)
            if raw != d.raw_value:
                failures.append("%s.%s: canmatrix phys2raw %s != raw %s" % (where, name, raw, d.raw_value))
            raws[name] = raw
        again = frame.encode(raws)
        if bytes(again) != data:
            failures.append("%s: canmatrix re-encodes %s, log has %s" % (where, bytes(again).hex(), data.hex()))

    missing = sorted(set(f.name for f in db.frames) - seen)
    if missing:
        failures.append("messages never checked: %s" % ", ".join(missing))
    for msg in failures[:50]:
        print("check_canmatrix: " + msg, file=sys.stderr)
    if failures:
        print("check_canmatrix: %d failure(s)" % len(failures), file=sys.stderr)
        return 1
    print("check_canmatrix: %d frames of %d messages decoded by canmatrix match the codec (%s build)" %
          (len(lines), len(seen), expected["scalar"]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
