#!/usr/bin/python3
"""DBC consistency: fsmh.dbc, parsed here independently of gen_codec.py (and
again by canmatrix), against the generated codec's metadata table.

usage: check_dbc.py DBC SELFTEST WORKDIR LIB_INCLUDE_DIR

Checks
  * every signal's start bit, length, sign, byte order, factor, offset, min,
    max and unit, and every message's id, DLC, sender, cycle time, send type
    and slot count: DBC (own regex parse) == canmatrix == generated metadata
    (`SELFTEST metadata`), in DBC order;
  * every message has GenMsgCycleTime > 0 and GenMsgSendType Cyclic or
    CyclicAndSpontaneous, a CM_ comment; every signal has a CM_ comment;
  * the enum signals have VAL_ tables; Phase, Branch and Model tables equal the
    library's enums (fsmh/types.hpp, fsmh/controllers.hpp);
  * the wire rules: BU_ SIM FSMH_ECU; 11-bit ids; DLC 8; Intel; <Msg>_CRC 0|8,
    <Msg>_Counter 8|4, payload from bit 12, no overlap, inside 64 bits;
    multiplexed bases multiples of 0x20 with 16 slots, FSMH_EcuStatus 1 slot;
    the [min|max] of each scaled signal is the full raw range of its bits;
  * the network comment documents the E2E profile.
Exit 0 when all hold, 1 otherwise (every failure is printed).
"""

import json
import logging
import os
import re
import subprocess
import sys
from fractions import Fraction

logging.disable(logging.CRITICAL)
import canmatrix.formats  # noqa: E402

ENUM_SIGNALS = {
    "FSMH_Sync": ["Model"],
    "FSMH_Command": ["Phase"],
    "FSMH_ExplainPfs": ["Branch"],
    "FSMH_ExplainCfs": ["Branch"],
    "FSMH_ExplainPfsLc": ["Branch"],
    "FSMH_ExplainCfsLc": ["Branch"],
    "FSMH_ExplainLat": ["EscapeSign"],
    "FSMH_ExplainRule": ["Quantity", "Branch", "LargeTtc", "RuleObject"],
    "FSMH_EcuStatus": ["EcuState", "Mode"],
}
EXPECTED_MESSAGES = {
    # name: (id, sender, cycle ms, on change, slots)
    "FSMH_Sync": (0x100, "SIM", 100, False, 16),
    "FSMH_EgoLong": (0x120, "SIM", 1000, True, 16),
    "FSMH_EgoLat": (0x140, "SIM", 1000, True, 16),
    "FSMH_ObjectPos": (0x160, "SIM", 100, False, 16),
    "FSMH_ObjectMotion": (0x180, "SIM", 1000, True, 16),
    "FSMH_ObjectSize": (0x1A0, "SIM", 1000, True, 16),
    "FSMH_Command": (0x200, "FSMH_ECU", 100, False, 16),
    "FSMH_ExplainPfs": (0x220, "FSMH_ECU", 1000, True, 16),
    "FSMH_ExplainCfs": (0x240, "FSMH_ECU", 1000, True, 16),
    "FSMH_ExplainPfsLc": (0x260, "FSMH_ECU", 1000, True, 16),
    "FSMH_ExplainCfsLc": (0x280, "FSMH_ECU", 1000, True, 16),
    "FSMH_ExplainLat": (0x2A0, "FSMH_ECU", 1000, True, 16),
    "FSMH_ExplainRule": (0x2C0, "FSMH_ECU", 1000, True, 16),
    "FSMH_EcuStatus": (0x300, "FSMH_ECU", 100, False, 1),
}

failures = []


def fail(msg):
    failures.append(msg)


def parse_dbc(text):
    """Own minimal parse: regexes over the whole text (not gen_codec.py's
    statement reader)."""
    db = {"nodes": None, "messages": [], "cm_bo": {}, "cm_sg": {}, "ba_bo": {}, "val": {}, "net_cm": ""}
    m = re.search(r"^BU_:([^\n]*)$", text, re.M)
    db["nodes"] = m.group(1).split() if m else []
    bo_re = re.compile(r"^BO_ (\d+) (\w+): (\d+) (\w+)\n((?:[ \t]+SG_ [^\n]*\n)*)", re.M)
    sg_re = re.compile(r'^\s+SG_ (\w+) (?:(M|m\d+) )?: (\d+)\|(\d+)@([01])([+-]) \(([^,]+),([^)]+)\) \[([^|]+)\|([^\]]+)\] '
                       r'"([^"]*)" (.+)$')
    for bo in bo_re.finditer(text):
        msg = {"id": int(bo.group(1)), "name": bo.group(2), "dlc": int(bo.group(3)), "sender": bo.group(4),
               "signals": []}
        for line in bo.group(5).splitlines():
            s = sg_re.match(line)
            if not s:
                fail("cannot parse signal line %r" % line)
                continue
            g = [s.group(1)] + [s.group(k) for k in range(3, 13)]
            mux = s.group(2)
            msg["signals"].append({
                "name": g[0], "start": int(g[1]), "length": int(g[2]),
                "intel": g[3] == "1", "signed": g[4] == "-", "factor": g[5],
                "offset": g[6], "min": g[7], "max": g[8], "unit": g[9],
                "receivers": g[10].split(","),
                # -2: the multiplexor (M), -1: in every frame, N: only when the multiplexor is N (mN)
                "mux": -2 if mux == "M" else (int(mux[1:]) if mux else -1),
            })
        db["messages"].append(msg)
    for c in re.finditer(r'^CM_ BO_ (\d+) "([^"]*)";', text, re.M):
        db["cm_bo"][int(c.group(1))] = c.group(2)
    for c in re.finditer(r'^CM_ SG_ (\d+) (\w+) "([^"]*)";', text, re.M):
        db["cm_sg"][(int(c.group(1)), c.group(2))] = c.group(3)
    net = re.search(r'^CM_ "([^"]*)";', text, re.M)
    db["net_cm"] = net.group(1) if net else ""
    enum_defs = {}
    for d in re.finditer(r'^BA_DEF_ BO_ "(\w+)" ENUM ([^;]*);', text, re.M):
        enum_defs[d.group(1)] = re.findall(r'"([^"]*)"', d.group(2))
    for a in re.finditer(r'^BA_ "(\w+)" BO_ (\d+) ([^;]+);', text, re.M):
        value = a.group(3).strip()
        if a.group(1) in enum_defs and value.isdigit():
            value = enum_defs[a.group(1)][int(value)]
        db["ba_bo"][(int(a.group(2)), a.group(1))] = value.strip('"')
    for v in re.finditer(r'^VAL_ (\d+) (\w+) ((?:-?\d+ "[^"]*" )+);', text, re.M):
        db["val"][(int(v.group(1)), v.group(2))] = [(int(k), n) for k, n in re.findall(r'(-?\d+) "([^"]*)"',
                                                                                        v.group(3))]
    return db


def lib_enum(path, name):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    m = re.search(r"enum class %s : std::uint8_t \{(.*?)\};" % name, text, re.S)
    if not m:
        fail("cannot find enum class %s in %s" % (name, path))
        return []
    body = re.sub(r"//[^\n]*", "", m.group(1))
    return [(int(v), n) for n, v in re.findall(r"(\w+)\s*=\s*(\d+)", body)]


def main(argv):
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    dbc_path, selftest, workdir, lib_include = argv
    os.makedirs(workdir, exist_ok=True)
    meta_path = os.path.join(workdir, "metadata.json")
    subprocess.run([selftest, "metadata", meta_path], check=True)
    with open(meta_path, encoding="utf-8") as f:
        meta = json.load(f)
    with open(dbc_path, encoding="utf-8") as f:
        text = f.read()
    db = parse_dbc(text)
    cm = canmatrix.formats.loadp_flat(dbc_path)

    # --- nodes, messages present, order
    if db["nodes"] != ["SIM", "FSMH_ECU"]:
        fail("BU_ must be SIM FSMH_ECU, got %s" % db["nodes"])
    names = [m["name"] for m in db["messages"]]
    if names != list(EXPECTED_MESSAGES.keys()):
        fail("messages %s, expected %s" % (names, list(EXPECTED_MESSAGES.keys())))
    if [m["name"] for m in meta["messages"]] != names:
        fail("metadata messages %s differ from the DBC %s" % ([m["name"] for m in meta["messages"]], names))
    if len(cm.frames) != len(db["messages"]):
        fail("canmatrix sees %d frames, own parse %d" % (len(cm.frames), len(db["messages"])))

    for msg, mm in zip(db["messages"], meta["messages"]):
        name = msg["name"]
        mid = msg["id"]
        cycle = db["ba_bo"].get((mid, "GenMsgCycleTime"))
        send = db["ba_bo"].get((mid, "GenMsgSendType"))
        slots = db["ba_bo"].get((mid, "FsmhSlots"))
        if cycle is None or int(cycle) <= 0:
            fail("%s: no GenMsgCycleTime" % name)
            cycle = 0
        if send not in ("Cyclic", "CyclicAndSpontaneous"):
            fail("%s: GenMsgSendType %s" % (name, send))
        if slots is None:
            fail("%s: no FsmhSlots" % name)
            slots = 0
        if not db["cm_bo"].get(mid):
            fail("%s: no CM_ comment" % name)
        exp = EXPECTED_MESSAGES.get(name)
        if exp and (mid, msg["sender"], int(cycle), send == "CyclicAndSpontaneous", int(slots)) != exp:
            fail("%s: (id, sender, cycle, on-change, slots) = %s, the brief says %s" %
                 (name, (hex(mid), msg["sender"], cycle, send, slots), exp))
        if mid > 0x7FF:
            fail("%s: id not 11-bit" % name)
        if msg["dlc"] != 8:
            fail("%s: DLC %d" % (name, msg["dlc"]))
        if int(slots) == 16 and mid % 0x20:
            fail("%s: multiplexed base not a multiple of 0x20" % name)
        # metadata vs DBC
        own = (mid, msg["dlc"], int(slots), int(cycle), 1 if send == "CyclicAndSpontaneous" else 0,
               1 if msg["sender"] == "SIM" else 0, db["cm_bo"].get(mid))
        gen = (mm["base_id"], mm["dlc"], mm["slots"], mm["cycle_ms"], mm["on_change"], mm["from_sim"],
               mm["comment"])
        if own != gen:
            fail("%s: DBC %s != generated %s" % (name, own, gen))
        # canmatrix view
        cf = cm.frame_by_name(name)
        if cf is None:
            fail("canmatrix has no %s" % name)
            continue
        cm_view = (cf.arbitration_id.id, cf.size, cf.cycle_time, cf.attribute("GenMsgSendType", cm),
                   int(cf.attribute("FsmhSlots", cm)), cf.transmitters)
        own_view = (mid, msg["dlc"], int(cycle), send, int(slots), [msg["sender"]])
        if cm_view != own_view:
            fail("%s: canmatrix %s != own parse %s" % (name, cm_view, own_view))

        # --- signals
        if [s["name"] for s in msg["signals"]] != [s["name"] for s in mm["signals"]]:
            fail("%s: signal order DBC %s vs generated %s" % (name, [s["name"] for s in msg["signals"]],
                                                               [s["name"] for s in mm["signals"]]))
            continue
        used = {}
        for sig, ms in zip(msg["signals"], mm["signals"]):
            where = "%s.%s" % (name, sig["name"])
            if not db["cm_sg"].get((mid, sig["name"])):
                fail("%s: no CM_ comment" % where)
            if not sig["intel"]:
                fail("%s: not Intel byte order" % where)
            for b in range(sig["start"], sig["start"] + sig["length"]):
                if b > 63:
                    fail("%s: beyond bit 63" % where)
                elif b in used:
                    fail("%s: overlaps %s at bit %d" % (where, used[b], b))
                used[b] = sig["name"]
            factor, offset = Fraction(sig["factor"]), Fraction(sig["offset"])
            smin, smax = Fraction(sig["min"]), Fraction(sig["max"])
            raw_min, raw_max = (smin - offset) / factor, (smax - offset) / factor
            divisor = 1 / factor
            own_sig = (sig["start"], sig["length"], 1 if sig["signed"] else 0, float(factor), float(offset),
                       float(smin), float(smax), int(raw_min), int(raw_max),
                       int(divisor) if divisor.denominator == 1 and factor != 1 else 0, sig["unit"],
                       db["cm_sg"].get((mid, sig["name"])))
            gen_sig = (ms["start_bit"], ms["length"], ms["is_signed"], ms["factor"], ms["offset"], ms["min"],
                       ms["max"], ms["raw_min"], ms["raw_max"], ms["divisor"], ms["unit"], ms["comment"])
            if own_sig != gen_sig:
                fail("%s: DBC %s != generated %s" % (where, own_sig, gen_sig))
            cs = cf.signal_by_name(sig["name"])
            if cs is None:
                fail("%s: canmatrix does not know it" % where)
            else:
                cm_sig = (cs.start_bit, cs.size, 1 if cs.is_signed else 0, float(cs.factor), float(cs.offset),
                          float(cs.min), float(cs.max), cs.unit)
                if cm_sig != own_sig[:7] + (sig["unit"],):
                    fail("%s: canmatrix %s != own parse %s" % (where, cm_sig, own_sig[:7]))
                cm_mux = -2 if cs.is_multiplexer else (int(cs.multiplex) if cs.multiplex is not None else -1)
                if not (cm_mux == sig["mux"] == ms["mux"]):
                    fail("%s: multiplexing canmatrix %d, own parse %d, generated %d" % (where, cm_mux, sig["mux"],
                                                                                       ms["mux"]))
            # kinds and layout rules
            kind = ms["kind"]
            if sig["name"] == name + "_CRC":
                if (sig["start"], sig["length"], sig["signed"], kind) != (0, 8, False, "crc"):
                    fail("%s: CRC must be 0|8 unsigned" % where)
            elif sig["name"] == name + "_Counter":
                if (sig["start"], sig["length"], sig["signed"], kind) != (8, 4, False, "counter"):
                    fail("%s: counter must be 8|4 unsigned" % where)
            else:
                if sig["start"] < 12:
                    fail("%s: payload below bit 12" % where)
                scaled = factor != 1 or offset != 0
                if scaled != (kind == "scaled"):
                    fail("%s: kind %s" % (where, kind))
                if scaled:
                    lo = -(1 << (sig["length"] - 1)) if sig["signed"] else 0
                    hi = (1 << (sig["length"] - 1)) - 1 if sig["signed"] else (1 << sig["length"]) - 1
                    if (raw_min, raw_max) != (lo, hi):
                        fail("%s: [min|max] is not the full raw range [%s|%s]" %
                             (where, float(lo * factor + offset), float(hi * factor + offset)))
                has_val = (mid, sig["name"]) in db["val"]
                if (kind == "enumeration") != has_val:
                    fail("%s: kind %s but VAL_ %s" % (where, kind, "present" if has_val else "absent"))
                if sig["name"] in ENUM_SIGNALS.get(name, []) and not has_val:
                    fail("%s: enum signal without VAL_" % where)
        for crc_sig in (name + "_CRC", name + "_Counter"):
            if crc_sig not in [s["name"] for s in msg["signals"]]:
                fail("%s: no %s" % (name, crc_sig))

    # --- value tables equal to the library's enums
    types_hpp = os.path.join(lib_include, "fsmh", "types.hpp")
    controllers_hpp = os.path.join(lib_include, "fsmh", "controllers.hpp")
    phase = lib_enum(types_hpp, "Phase")
    branch = lib_enum(types_hpp, "Branch")
    model = lib_enum(controllers_hpp, "Model")
    quantity = lib_enum(types_hpp, "RuleQuantity")
    if db["val"].get((0x2C0, "Quantity")) != quantity:
        fail("VAL_ Quantity %s != fsmh::RuleQuantity %s" % (db["val"].get((0x2C0, "Quantity")), quantity))
    if db["val"].get((0x2C0, "RuleObject")) != [(15, "none")]:
        fail("VAL_ RuleObject %s, expected 15 none" % db["val"].get((0x2C0, "RuleObject")))
    if db["val"].get((0x200, "Phase")) != phase:
        fail("VAL_ Phase %s != fsmh::Phase %s" % (db["val"].get((0x200, "Phase")), phase))
    for mid in (0x220, 0x240, 0x260, 0x280, 0x2C0):
        if db["val"].get((mid, "Branch")) != branch:
            fail("VAL_ 0x%X Branch %s != fsmh::Branch %s" % (mid, db["val"].get((mid, "Branch")), branch))
    if db["val"].get((0x100, "Model")) != model:
        fail("VAL_ Model %s != fsmh::Model %s" % (db["val"].get((0x100, "Model")), model))
    if db["val"].get((0x2A0, "EscapeSign")) != [(-1, "right"), (0, "none"), (1, "left")]:
        fail("VAL_ EscapeSign %s" % db["val"].get((0x2A0, "EscapeSign")))
    if db["val"].get((0x300, "EcuState")) != [(0, "init"), (1, "running"), (2, "failsafe"), (3, "stopped")]:
        fail("VAL_ EcuState %s" % db["val"].get((0x300, "EcuState")))

    # --- E2E profile documented in the DBC
    for needle in ("J1850", "0x1D", "0xFF", "0x4B", "123456789", "low byte first", "bytes 1..7", "0..15",
                   "base id + k"):
        if needle not in db["net_cm"]:
            fail("network comment does not mention %r" % needle)

    for f in failures:
        print("check_dbc: " + f, file=sys.stderr)
    if failures:
        print("check_dbc: %d failure(s)" % len(failures), file=sys.stderr)
        return 1
    print("check_dbc: %d messages, %d signals: DBC == canmatrix == generated metadata (%s build)" %
          (len(db["messages"]), sum(len(m["signals"]) for m in db["messages"]), meta["scalar"]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
