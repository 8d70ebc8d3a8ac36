#!/usr/bin/python3
"""The wire side of the bench client (tests/bus/bench_client.py): E2E (own
CRC-8 SAE J1850, alive counters), the DBC through canmatrix (layout, raw
ranges, value tables, slots), the per-slot sender (on change + refresh), the
receiver (CRC and counter checks of the ECU's frames), python-can on vcan0,
and the separately started fsmh-ecu process. Written from can_dbc/fsmh.dbc and
README.md "Bench users: talking to fsmh-ecu from scratch"; nothing of the
project's codec.
"""

import csv
import logging
import math
import os
import re
import signal
import subprocess
import time

logging.disable(logging.CRITICAL)
import can  # noqa: E402  (Debian python3-can)
import canmatrix.formats  # noqa: E402  (Debian python3-canmatrix)

IFACE = "vcan0"
FAILURES = []
MAX_FAILURES = 40
RUNNING = []  # fsmh-ecu processes this client started


class TooManyFailures(Exception):
    pass


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("  FAIL: " + what, flush=True)
        if len(FAILURES) >= MAX_FAILURES:
            raise TooManyFailures()
    return cond


# ----------------------------------------------------------------- E2E ------

def crc8_j1850(data, crc=0xFF):
    """CRC-8 SAE J1850: poly 0x1D, init 0xFF, final XOR 0xFF, not reflected (bit by bit)."""
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frame_crc(can_id, data):
    """Over the Data ID (CAN id, low byte first) and data bytes 1..7."""
    return crc8_j1850(bytes([can_id & 0xFF, (can_id >> 8) & 0xFF]) + bytes(data[1:8]))


def round_half_away(x):
    a = abs(x)
    r = math.floor(a)
    if a - r >= 0.5:
        r += 1
    return int(r) if x >= 0 else -int(r)


# ----------------------------------------------------------------- DBC ------

class Dbc:
    """Messages of the DBC by short name (without FSMH_), with slots and raw ranges."""

    def __init__(self, path):
        self.db = canmatrix.formats.loadp_flat(path)
        self.msgs = {}
        for f in self.db.frames:
            short = f.name[len("FSMH_"):]
            self.msgs[short] = {
                "frame": f,
                "base": f.arbitration_id.id,
                "slots": int(f.attribute("FsmhSlots", self.db)),
                "cycle_ms": int(f.attribute("GenMsgCycleTime", self.db)),
                "sender": f.transmitters[0],
                "crc": f.name + "_CRC",
                "counter": f.name + "_Counter",
            }

    def sig(self, msg, name):
        return self.msgs[msg]["frame"].signal_by_name(name)

    def raw(self, msg, name, phys):
        """Physical -> raw as the DBC says: round half away from zero of phys / factor, saturated."""
        s = self.sig(msg, name)
        lo = int(s.min / s.factor)
        hi = int(s.max / s.factor)
        if isinstance(phys, float) and math.isnan(phys):
            return 0  # NaN cannot travel: sent as raw 0
        if isinstance(phys, float) and math.isinf(phys):
            return hi if phys > 0 else lo
        if s.factor == 1:
            r = int(phys)
        else:
            n = 1 / s.factor
            assert n == int(n), (msg, name)
            r = round_half_away(float(phys) * int(n))
        return max(lo, min(hi, r))

    def mux(self, msg):
        """The multiplexor (`M`) signal's name of a multiplexed message, else None."""
        for s in self.msgs[msg]["frame"].signals:
            if s.is_multiplexer:
                return s.name
        return None

    def encode(self, msg, slot, counter, phys, raw_override=None):
        """raw_override: {signal: raw} written as given (a value outside [min|max] on purpose)."""
        m = self.msgs[msg]
        raws = {m["crc"]: 0, m["counter"]: counter & 0x0F}
        raws.update(raw_override or {})
        for s in m["frame"].signals:
            if s.name not in raws:
                raws[s.name] = self.raw(msg, s.name, phys.get(s.name, 0))
        can_id = m["base"] + slot
        data = bytearray(m["frame"].encode(raws))
        data[0] = frame_crc(can_id, data)
        return can_id, bytes(data)

    def identify(self, can_id):
        for short, m in self.msgs.items():
            if m["base"] <= can_id < m["base"] + m["slots"]:
                return short, can_id - m["base"]
        return None, None

    def decode(self, can_id, data):
        """(msg, slot, counter, {signal: raw}) or raises ValueError on a bad frame."""
        msg, slot = self.identify(can_id)
        if msg is None:
            raise ValueError("unknown id 0x%03X" % can_id)
        m = self.msgs[msg]
        if len(data) != m["frame"].size:
            raise ValueError("%s: DLC %d" % (msg, len(data)))
        if data[0] != frame_crc(can_id, data):
            raise ValueError("%s slot %d: bad CRC" % (msg, slot))
        d = m["frame"].decode(bytearray(data))
        raws = {k: int(v.raw_value) for k, v in d.items()}
        return msg, slot, raws[m["counter"]], raws


# --------------------------------------------------------------- traces -----

def load_trace(path):
    rows = list(csv.DictReader(open(path, encoding="utf-8")))
    assert rows, path
    return rows


OBJECT_MSGS = ("ObjectPos", "ObjectMotion", "ObjectSize")


def perception(row):
    """One trace row as wire content: the ego messages' physical values, the sync's ObjectCount
    and the object list [{ObjectPos: .., ObjectMotion: .., ObjectSize: ..}] of the objects
    0..count-1 (README "The object list": count = the last valid object's index + 1).
    The trace carries every field of object 0 only, so a row with another object is refused."""
    f = lambda k: float(row[k])  # noqa: E731
    valid = int(row["target_present"])
    assert int(row["n_objects"]) == valid, "trace row %s: objects beyond slot 0, the bench replays object 0 only" % \
        row["index"]
    objects = [{"ObjectPos": {"ObjRelX": f("rel_x_m"), "ObjRelY": f("rel_y_m"), "ObjValid": 1},
                "ObjectMotion": {"ObjSpeed": f("cut_vx_mps"), "ObjLatSpeed": f("cut_vy_mps")},
                "ObjectSize": {"ObjLength": f("target_length_m"), "ObjWidth": f("target_width_m")}}] if valid else []
    return {
        "EgoLong": {"EgoSpeed": f("ego_vx_mps"), "EgoAccel": f("ego_accel_seen_mps2")},
        "EgoLat": {"EgoLatPos": f("ego_y_m"), "EgoLatSpeed": f("ego_vy_mps"),
                   "LeftLaneFree": int(row["left_lane_free"]), "RightLaneFree": int(row["right_lane_free"])},
        "ObjectCount": len(objects),
        "objects": objects,
    }


METRICS = [("ExplainPfs", "pfs"), ("ExplainCfs", "cfs"), ("ExplainPfsLc", "pfs_lc"), ("ExplainCfsLc", "cfs_lc")]


def expected_answer(dbc, row):
    """Raw values the ECU must send for this trace row (the trace is codec-quantised)."""
    exp = {"Command": {"Ax": dbc.raw("Command", "Ax", float(row["cmd_ax_mps2"])),
                       "Ay": dbc.raw("Command", "Ay", float(row["cmd_ay_mps2"])),
                       "Phase": value_of(dbc, "Command", "Phase", row["phase"]),
                       "Faults": int(row["faults"]) & 0x0FFF}}
    for msg, col in METRICS:
        exp[msg] = {"Value": dbc.raw(msg, "Value", float(row[col])),
                    "SafeDist": dbc.raw(msg, "SafeDist", float(row[col + "_safe_m"])),
                    "UnsafeDist": dbc.raw(msg, "UnsafeDist", float(row[col + "_unsafe_m"])),
                    "Branch": value_of(dbc, msg, "Branch", row[col + "_branch"])}
    exp["ExplainLat"] = {"LatRemaining": dbc.raw("ExplainLat", "LatRemaining", float(row["lat_remaining_m"])),
                         "BrakeDemand": dbc.raw("ExplainLat", "BrakeDemand", float(row["brake_demand_mps2"])),
                         "TicksLeft": max(0, int(row["ticks_left"])),
                         "EscapeSign": int(row["escape_sign"]),
                         "EscapeBlocked": int(row["escape_blocked"]),
                         "Reacted": int(row["reacted"])}
    exp["ExplainRule"] = {"Value": dbc.raw("ExplainRule", "Value", float(row["rule_value"])),
                          "Threshold": dbc.raw("ExplainRule", "Threshold", float(row["rule_threshold"])),
                          "Quantity": value_of(dbc, "ExplainRule", "Quantity", row["rule_quantity"]),
                          "Branch": value_of(dbc, "ExplainRule", "Branch", row["rule_branch"]),
                          "LargeTtc": int(row["large_ttc"])}
    return exp


def value_of(dbc, msg, sig, name):
    for raw, n in dbc.sig(msg, sig).values.items():
        if n == name:
            return int(raw)
    raise KeyError("%s.%s has no value %s" % (msg, sig, name))


# --------------------------------------------------------------- sender -----

class SlotSender:
    """One slot of the bench: alive counters per message (one per object message, whatever the
    object index), on-change + refresh per message and object index."""

    def __init__(self, dbc, slot, model, refresh):
        self.dbc, self.slot, self.model = dbc, slot, model
        self.refresh = refresh  # lockstep: ticks; real time: seconds
        self.counter = {m: 0 for m in ("Sync", "EgoLong", "EgoLat") + OBJECT_MSGS}
        self.last = {}       # (msg, object index or None) -> raw payload last sent
        self.last_sent = {}  # (msg, object index or None) -> when
        self.object_count = 0  # of the latest data_frames: the next sync's ObjectCount

    def frame(self, msg, phys, counter=None, raw_override=None):
        c = self.counter[msg] if counter is None else counter
        self.counter[msg] = (self.counter[msg] + 1) & 0x0F
        return self.dbc.encode(msg, self.slot, c, phys, raw_override)

    def on_change(self, out, msg, key, phys, now, case_start):
        payload = {k: self.dbc.raw(msg, k, v) for k, v in phys.items()}
        due = key not in self.last_sent or now - self.last_sent[key] >= self.refresh
        if case_start or due or payload != self.last.get(key):
            out.append((msg, self.frame(msg, phys)))
            self.last[key] = payload
            self.last_sent[key] = now

    def data_frames(self, row, now, case_start):
        """The perception frames of one tick: the ego messages that changed or are due; per object
        k below the count its ObjectPos (every tick) and its ObjectMotion/ObjectSize when changed
        or due. The sync (sync()) follows them."""
        out = []
        p = perception(row)
        for msg in ("EgoLong", "EgoLat"):
            self.on_change(out, msg, (msg, None), p[msg], now, case_start)
        self.object_count = p["ObjectCount"]
        for k, obj in enumerate(p["objects"]):
            # The object's index travels in the multiplexor (named by the DBC: `M`).
            phys = {m: dict(obj[m], **{self.dbc.mux(m): k}) for m in OBJECT_MSGS}
            out.append(("ObjectPos", self.frame("ObjectPos", phys["ObjectPos"])))
            for msg in ("ObjectMotion", "ObjectSize"):
                self.on_change(out, msg, (msg, k), phys[msg], now, case_start)
        for key in [key for key in self.last if key[1] is not None and key[1] >= self.object_count]:
            # Off the wire: when the object comes back, its motion and size go at once.
            del self.last[key]
            del self.last_sent[key]
        return out

    def sync(self, tick, case_start, raw_override=None):
        return ("Sync", self.frame("Sync", {"Tick": tick, "Model": value_of(self.dbc, "Sync", "Model", self.model),
                                            "CaseStart": 1 if case_start else 0, "ObjectCount": self.object_count},
                                   raw_override=raw_override))


# ------------------------------------------------------------ receiving -----

class Receiver:
    """ECU -> SIM frames: own CRC check, alive counter per message and slot."""

    def __init__(self, dbc, bus):
        self.dbc, self.bus = dbc, bus
        self.counters = {}
        self.latest = {}
        self.errors = 0

    def get(self, timeout):
        msg = self.bus.recv(timeout)
        if msg is None:
            return None
        try:
            name, slot, counter, raws = self.dbc.decode(msg.arbitration_id, bytes(msg.data))
        except ValueError as e:
            self.errors += 1
            check(False, "ECU frame rejected by the bench: %s" % e)
            return ("bad", None, None, msg.timestamp)
        key = (name, slot)
        if key in self.counters:
            check(counter == (self.counters[key] + 1) & 0x0F,
                  "%s slot %d: alive counter %d after %d" % (name, slot, counter, self.counters[key]))
        self.counters[key] = counter
        self.latest[key] = raws
        return (name, slot, raws, msg.timestamp)


def open_bus():
    return can.Bus(interface="socketcan", channel=IFACE, receive_own_messages=False,
                   can_filters=[{"can_id": 0x200, "can_mask": 0x600, "extended": False}])


def send(bus, can_id, data):
    bus.send(can.Message(arbitration_id=can_id, data=data, is_extended_id=False))


class Ecu:
    """A separately started fsmh-ecu (this client's own child process)."""

    def __init__(self, exe, args, log_path):
        self.log_path = log_path
        self.log = open(log_path, "w")
        self.p = subprocess.Popen([exe, "--bus", IFACE] + args, stderr=self.log)
        RUNNING.append(self)
        deadline = time.monotonic() + 20.0
        # Ready once its CAN socket exists (frames sent before that are lost).
        while time.monotonic() < deadline:
            try:
                if any(os.readlink("/proc/%d/fd/%s" % (self.p.pid, fd)).startswith("socket:")
                       for fd in os.listdir("/proc/%d/fd" % self.p.pid)):
                    break
            except OSError:
                pass
            time.sleep(0.05)
        time.sleep(0.3)

    def stop(self):
        if self in RUNNING:
            RUNNING.remove(self)
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGINT)
        try:
            rc = self.p.wait(20)
        except subprocess.TimeoutExpired:
            self.p.kill()
            rc = self.p.wait()
        self.log.close()
        return rc, open(self.log_path).read()


def summary_count(text, label):
    m = re.search(label + r" (\d+)", text)
    return int(m.group(1)) if m else None
