#!/usr/bin/python3
"""Generate the fsmh CAN codec (C++17, heap-free) from can_dbc/fsmh.dbc.

usage: gen_codec.py --dbc fsmh.dbc --header OUT/fsmh_can/fsmh_codec.hpp --source OUT/fsmh_codec.cpp
       gen_codec.py --dbc fsmh.dbc --check        (parse and validate only)

Standard library only. The DBC is the single source of truth of the wire; this
script reads the subset of the DBC format that fsmh.dbc uses (BU_, BO_, SG_,
CM_, BA_DEF_, BA_DEF_DEF_, BA_, VAL_) and refuses anything it does not
understand or that breaks the fsmh wire rules (README.md):

  * classical CAN: 11-bit ids, DLC 8, Intel byte order (@1) for every signal;
  * E2E on every message: <Msg>_CRC at 0|8 unsigned, <Msg>_Counter at 8|4
    unsigned, payload signals at bit 12 or above, no overlaps, all inside 64 bits;
  * GenMsgCycleTime > 0 and GenMsgSendType Cyclic/CyclicAndSpontaneous on every
    message, a CM_ comment on every message and signal;
  * FsmhSlots 16 (bench-multiplexed: base id multiple of 0x20) or 1; no two
    messages' id ranges overlap;
  * [min|max] of every signal is a whole number of raw steps inside its bit
    field; scaled signals' raw values are at most 2^24 in magnitude (exact in
    float), integer signals at most 32 bits;
  * simple multiplexing: at most one multiplexor (`M`) per message, an unsigned
    integer signal (factor 1, offset 0) of at most 8 bits; `mN` signals exist
    only while the multiplexor is N (N inside its [min|max]); plain signals of
    a multiplexed message exist under every multiplexor value; two signals
    may share bits only when both are `mN` with different N. Extended
    multiplexing (`mNM`, SG_MUL_VAL_) is refused.

Exit status 0 on success; 1 with one line "gen_codec: <file>:<line>: <why>" on
a DBC problem; 2 on a usage error.
"""

import argparse
import os
import re
import sys
from fractions import Fraction

MAX_SCALED_RAW = 1 << 24
SEND_TYPES = ("Cyclic", "CyclicAndSpontaneous")


class DbcError(Exception):
    def __init__(self, line, why):
        super().__init__(why)
        self.line = line
        self.why = why


class Signal:
    def __init__(self, line, name, start, length, intel, signed, factor_s, offset_s, min_s, max_s, unit, receivers):
        self.line = line
        self.name = name
        self.start = start
        self.length = length
        self.intel = intel
        self.signed = signed
        self.factor_s = factor_s
        self.offset_s = offset_s
        self.min_s = min_s
        self.max_s = max_s
        self.unit = unit
        self.receivers = receivers
        self.comment = None
        self.values = []  # (int, name)
        self.factor = parse_decimal(line, factor_s, "factor")
        self.offset = parse_decimal(line, offset_s, "offset")
        self.min = parse_decimal(line, min_s, "minimum")
        self.max = parse_decimal(line, max_s, "maximum")
        self.kind = None
        self.raw_min = None
        self.raw_max = None
        self.divisor = 0
        self.mux_role = None  # None: plain; "M": the multiplexor; an int N: present only when mux == N


class Message:
    def __init__(self, line, frame_id, name, dlc, sender):
        self.line = line
        self.id = frame_id
        self.name = name
        self.dlc = dlc
        self.sender = sender
        self.signals = []
        self.comment = None
        self.attrs = {}
        self.struct = None
        self.index = None


def parse_decimal(line, text, what):
    if not re.fullmatch(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?", text.strip()):
        raise DbcError(line, "%s %r is not a decimal number" % (what, text))
    return Fraction(text.strip())


def statements(text):
    """Yield (line number, statement text). Statements starting with the
    keywords below run to the first ';' outside a string; all others are one
    line."""
    multi = ("CM_", "BA_DEF_", "BA_DEF_DEF_", "BA_", "VAL_", "VAL_TABLE_", "BA_DEF_REL_", "BA_REL_",
             "BA_DEF_DEF_REL_", "SIG_VALTYPE_", "SIG_GROUP_", "BO_TX_BU_", "EV_", "ENVVAR_DATA_",
             "SGTYPE_", "SIG_TYPE_REF_", "CAT_DEF_", "CAT_", "FILTER", "SG_MUL_VAL_")
    lines = text.split("\n")
    i = 0
    in_ns = False
    while i < len(lines):
        raw = lines[i]
        stripped = raw.strip()
        lineno = i + 1
        if not stripped:
            i += 1
            continue
        if in_ns and raw[:1].isspace():
            i += 1  # an entry of the NS_ (new symbols) list
            continue
        in_ns = stripped.startswith("NS_ ") or stripped.startswith("NS_:")
        keyword = stripped.split()[0].rstrip(":")
        if keyword in multi:
            buf = [raw]
            while True:
                joined = "\n".join(buf)
                if statement_complete(joined):
                    break
                i += 1
                if i >= len(lines):
                    raise DbcError(lineno, "unterminated %s statement" % keyword)
                buf.append(lines[i])
            yield lineno, "\n".join(buf).strip()
        else:
            yield lineno, stripped
        i += 1


def statement_complete(text):
    in_string = False
    for ch in text:
        if ch == '"':
            in_string = not in_string
        elif ch == ";" and not in_string:
            return True
    return False


SG_RE = re.compile(
    r'SG_\s+(?P<name>\w+)\s*(?P<mux>\S*)\s*:\s*(?P<start>\d+)\|(?P<len>\d+)@(?P<order>[01])(?P<sign>[+-])\s*'
    r'\(\s*(?P<factor>[^,\s]+)\s*,\s*(?P<offset>[^)\s]+)\s*\)\s*'
    r'\[\s*(?P<min>[^|\s]+)\s*\|\s*(?P<max>[^\]\s]+)\s*\]\s*"(?P<unit>[^"]*)"\s*(?P<rx>.*)$')
BO_RE = re.compile(r"BO_\s+(?P<id>\d+)\s+(?P<name>\w+)\s*:\s*(?P<dlc>\d+)\s+(?P<tx>\w+)$")
CM_BO_RE = re.compile(r'CM_\s+BO_\s+(\d+)\s+"([^"]*)"\s*;$', re.S)
CM_SG_RE = re.compile(r'CM_\s+SG_\s+(\d+)\s+(\w+)\s+"([^"]*)"\s*;$', re.S)
CM_BU_RE = re.compile(r'CM_\s+BU_\s+(\w+)\s+"([^"]*)"\s*;$', re.S)
CM_NET_RE = re.compile(r'CM_\s+"([^"]*)"\s*;$', re.S)
BA_DEF_RE = re.compile(r'BA_DEF_\s+(?:(BO_|SG_|BU_|EV_)\s+)?"(\w+)"\s+(INT|HEX|FLOAT|STRING|ENUM)\s*(.*?)\s*;$', re.S)
BA_DEF_DEF_RE = re.compile(r'BA_DEF_DEF_\s+"(\w+)"\s+(.*?)\s*;$', re.S)
BA_BO_RE = re.compile(r'BA_\s+"(\w+)"\s+BO_\s+(\d+)\s+(.*?)\s*;$', re.S)
BA_NET_RE = re.compile(r'BA_\s+"(\w+)"\s+("[^"]*"|\S+)\s*;$', re.S)
VAL_RE = re.compile(r'VAL_\s+(\d+)\s+(\w+)\s+(.*?)\s*;$', re.S)
VAL_PAIR_RE = re.compile(r'(-?\d+)\s+"([^"]*)"')


def parse(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    nodes = None
    messages = []
    by_id = {}
    attr_defs = {}
    attr_defaults = {}
    current = None
    for lineno, st in statements(text):
        head = st.split()[0]
        if head in ("VERSION", "NS_", "BS_:", "BS_"):
            current = None
            continue
        if head == "BU_:" or st.startswith("BU_:"):
            nodes = st[len("BU_:"):].split()
            current = None
            continue
        if head == "BO_":
            m = BO_RE.fullmatch(st)
            if not m:
                raise DbcError(lineno, "cannot parse message line: %s" % st)
            msg = Message(lineno, int(m.group("id")), m.group("name"), int(m.group("dlc")), m.group("tx"))
            if msg.id in by_id:
                raise DbcError(lineno, "duplicate message id %d" % msg.id)
            by_id[msg.id] = msg
            messages.append(msg)
            current = msg
            continue
        if head == "SG_":
            if current is None:
                raise DbcError(lineno, "signal outside a message")
            m = SG_RE.fullmatch(st)
            if not m:
                raise DbcError(lineno, "cannot parse signal line: %s" % st)
            mux = m.group("mux")
            if mux and not re.fullmatch(r"M|m\d+", mux):
                raise DbcError(lineno, "extended multiplexing (%s) is not supported (%s)" % (mux, m.group("name")))
            sig = Signal(lineno, m.group("name"), int(m.group("start")), int(m.group("len")),
                         m.group("order") == "1", m.group("sign") == "-", m.group("factor"), m.group("offset"),
                         m.group("min"), m.group("max"), m.group("unit"),
                         [r for r in re.split(r"[\s,]+", m.group("rx")) if r])
            if mux:
                sig.mux_role = "M" if mux == "M" else int(mux[1:])
            if any(s.name == sig.name for s in current.signals):
                raise DbcError(lineno, "duplicate signal %s in %s" % (sig.name, current.name))
            current.signals.append(sig)
            continue
        current = None
        if head == "CM_":
            m = CM_SG_RE.fullmatch(st)
            if m:
                msg = by_id.get(int(m.group(1)))
                sig = find_signal(msg, m.group(2))
                if sig is None:
                    raise DbcError(lineno, "comment for unknown signal %s %s" % (m.group(1), m.group(2)))
                sig.comment = clean_comment(m.group(3))
                continue
            m = CM_BO_RE.fullmatch(st)
            if m:
                msg = by_id.get(int(m.group(1)))
                if msg is None:
                    raise DbcError(lineno, "comment for unknown message %s" % m.group(1))
                msg.comment = clean_comment(m.group(2))
                continue
            if CM_BU_RE.fullmatch(st) or CM_NET_RE.fullmatch(st):
                continue
            raise DbcError(lineno, "cannot parse comment: %s" % st[:60])
        if head == "BA_DEF_":
            m = BA_DEF_RE.fullmatch(st)
            if not m:
                raise DbcError(lineno, "cannot parse attribute definition: %s" % st)
            values = None
            if m.group(3) == "ENUM":
                values = re.findall(r'"([^"]*)"', m.group(4))
            attr_defs[m.group(2)] = (m.group(1) or "", m.group(3), values)
            continue
        if head == "BA_DEF_DEF_":
            m = BA_DEF_DEF_RE.fullmatch(st)
            if not m:
                raise DbcError(lineno, "cannot parse attribute default: %s" % st)
            attr_defaults[m.group(1)] = m.group(2).strip('"')
            continue
        if head == "BA_":
            m = BA_BO_RE.fullmatch(st)
            if m:
                msg = by_id.get(int(m.group(2)))
                if msg is None:
                    raise DbcError(lineno, "attribute for unknown message %s" % m.group(2))
                name = m.group(1)
                if name not in attr_defs:
                    raise DbcError(lineno, "attribute %s is not defined (BA_DEF_)" % name)
                msg.attrs[name] = (lineno, m.group(3).strip('"'))
                continue
            if BA_NET_RE.fullmatch(st):
                continue
            raise DbcError(lineno, "cannot parse attribute: %s" % st)
        if head == "VAL_":
            m = VAL_RE.fullmatch(st)
            if not m:
                raise DbcError(lineno, "cannot parse value table: %s" % st)
            msg = by_id.get(int(m.group(1)))
            sig = find_signal(msg, m.group(2))
            if sig is None:
                raise DbcError(lineno, "value table for unknown signal %s %s" % (m.group(1), m.group(2)))
            pairs = VAL_PAIR_RE.findall(m.group(3))
            if not pairs:
                raise DbcError(lineno, "empty value table for %s" % sig.name)
            sig.values = [(int(v), n) for v, n in pairs]
            continue
        raise DbcError(lineno, "%s is not supported by this generator: %s" % (head, st[:60]))
    if nodes is None:
        raise DbcError(1, "no BU_ line")
    return nodes, messages, attr_defs, attr_defaults


def clean_comment(text):
    return " ".join(text.split())


def find_signal(msg, name):
    if msg is None:
        return None
    for s in msg.signals:
        if s.name == name:
            return s
    return None


def attr(msg, name, attr_defs, attr_defaults):
    if name not in attr_defs:
        raise DbcError(msg.line, "attribute %s is not defined (BA_DEF_)" % name)
    _, typ, enum_values = attr_defs[name]
    if name in msg.attrs:
        lineno, value = msg.attrs[name]
    elif name in attr_defaults:
        lineno, value = msg.line, attr_defaults[name]
    else:
        raise DbcError(msg.line, "message %s has no %s" % (msg.name, name))
    if typ == "ENUM":
        if re.fullmatch(r"\d+", value):
            idx = int(value)
            if idx >= len(enum_values):
                raise DbcError(lineno, "%s index %d out of the ENUM" % (name, idx))
            return enum_values[idx]
        if value not in enum_values:
            raise DbcError(lineno, "%s value %s is not in the ENUM" % (name, value))
        return value
    if typ in ("INT", "HEX"):
        if not re.fullmatch(r"-?\d+", value):
            raise DbcError(lineno, "%s must be an integer, got %s" % (name, value))
        return int(value)
    return value


def validate(nodes, messages, attr_defs, attr_defaults):
    if sorted(nodes) != sorted(["SIM", "FSMH_ECU"]):
        raise DbcError(1, "BU_ must list exactly SIM and FSMH_ECU, got %s" % " ".join(nodes))
    if not messages:
        raise DbcError(1, "no messages")
    ranges = []
    structs = set()
    for index, msg in enumerate(messages):
        msg.index = index
        if msg.id > 0x7FF:
            raise DbcError(msg.line, "%s: id 0x%X is not an 11-bit id" % (msg.name, msg.id))
        if msg.dlc != 8:
            raise DbcError(msg.line, "%s: DLC must be 8" % msg.name)
        if msg.sender not in nodes:
            raise DbcError(msg.line, "%s: sender %s is not a node" % (msg.name, msg.sender))
        if not msg.comment:
            raise DbcError(msg.line, "%s: no CM_ comment" % msg.name)
        msg.cycle_ms = attr(msg, "GenMsgCycleTime", attr_defs, attr_defaults)
        if not (0 < msg.cycle_ms <= 65535):
            raise DbcError(msg.line, "%s: GenMsgCycleTime must be 1..65535 ms" % msg.name)
        send_type = attr(msg, "GenMsgSendType", attr_defs, attr_defaults)
        if send_type not in SEND_TYPES:
            raise DbcError(msg.line, "%s: GenMsgSendType %s is not one of %s" % (msg.name, send_type, SEND_TYPES))
        msg.on_change = send_type == "CyclicAndSpontaneous"
        msg.slots = attr(msg, "FsmhSlots", attr_defs, attr_defaults)
        if msg.slots not in (1, 16):
            raise DbcError(msg.line, "%s: FsmhSlots must be 1 or 16" % msg.name)
        if msg.slots == 16 and msg.id % 0x20 != 0:
            raise DbcError(msg.line, "%s: a multiplexed base id must be a multiple of 0x20" % msg.name)
        if msg.id + msg.slots - 1 > 0x7FF:
            raise DbcError(msg.line, "%s: slot ids leave the 11-bit range" % msg.name)
        for other_name, lo, hi in ranges:
            if msg.id <= hi and lo <= msg.id + msg.slots - 1:
                raise DbcError(msg.line, "%s: ids overlap those of %s" % (msg.name, other_name))
        ranges.append((msg.name, msg.id, msg.id + msg.slots - 1))
        msg.struct = msg.name[len("FSMH_"):] if msg.name.startswith("FSMH_") else msg.name
        if msg.struct in structs or msg.struct == "unknown":
            raise DbcError(msg.line, "%s: struct name %s clashes" % (msg.name, msg.struct))
        structs.add(msg.struct)
        used = [[] for _ in range(64)]
        for sig in msg.signals:
            validate_signal(msg, sig, nodes)
            for b in range(sig.start, sig.start + sig.length):
                for other in used[b]:
                    # mN signals of different pages may share bits: only one of them is on the wire.
                    if not (isinstance(sig.mux_role, int) and isinstance(other.mux_role, int) and
                            sig.mux_role != other.mux_role):
                        raise DbcError(sig.line, "%s.%s overlaps %s at bit %d" % (msg.name, sig.name, other.name, b))
                used[b].append(sig)
        validate_mux(msg)
        crc = find_signal(msg, msg.name + "_CRC")
        ctr = find_signal(msg, msg.name + "_Counter")
        if crc is None or (crc.start, crc.length, crc.signed) != (0, 8, False):
            raise DbcError(msg.line, "%s: needs %s_CRC at 0|8 unsigned" % (msg.name, msg.name))
        if ctr is None or (ctr.start, ctr.length, ctr.signed) != (8, 4, False):
            raise DbcError(msg.line, "%s: needs %s_Counter at 8|4 unsigned" % (msg.name, msg.name))
        if (crc.min, crc.max, ctr.min, ctr.max) != (0, 255, 0, 15):
            raise DbcError(msg.line, "%s: CRC range must be [0|255], counter [0|15]" % msg.name)
        crc.kind = "crc"
        ctr.kind = "counter"
        for sig in msg.signals:
            if sig.kind in ("crc", "counter"):
                continue
            if sig.start < 12:
                raise DbcError(sig.line, "%s.%s: payload signals start at bit 12" % (msg.name, sig.name))
            if sig.name in ("kKind", "kName") or sig.name.startswith("k"):
                raise DbcError(sig.line, "%s.%s: signal names must not start with a lower-case k" %
                               (msg.name, sig.name))


def validate_mux(msg):
    muxers = [s for s in msg.signals if s.mux_role == "M"]
    msg.mux = None
    if len(muxers) > 1:
        raise DbcError(muxers[1].line, "%s: more than one multiplexor (M)" % msg.name)
    if muxers:
        mux = muxers[0]
        if mux.kind in ("crc", "counter") or mux.name in (msg.name + "_CRC", msg.name + "_Counter"):
            raise DbcError(mux.line, "%s.%s: the E2E signals cannot be the multiplexor" % (msg.name, mux.name))
        if mux.kind == "scaled" or mux.signed or mux.length > 8:
            raise DbcError(mux.line, "%s.%s: the multiplexor must be an unsigned integer of at most 8 bits" %
                           (msg.name, mux.name))
        msg.mux = mux
    for sig in msg.signals:
        if isinstance(sig.mux_role, int):
            if msg.mux is None:
                raise DbcError(sig.line, "%s.%s: m%d without a multiplexor (M) in the message" %
                               (msg.name, sig.name, sig.mux_role))
            if not (msg.mux.raw_min <= sig.mux_role <= msg.mux.raw_max):
                raise DbcError(sig.line, "%s.%s: m%d outside the multiplexor's [min|max]" %
                               (msg.name, sig.name, sig.mux_role))


def validate_signal(msg, sig, nodes):
    where = "%s.%s" % (msg.name, sig.name)
    if not sig.intel:
        raise DbcError(sig.line, "%s: only Intel byte order (@1) is supported" % where)
    if sig.length < 1 or sig.start + sig.length > 64:
        raise DbcError(sig.line, "%s: does not fit in 64 bits" % where)
    if sig.signed and sig.length < 2:
        raise DbcError(sig.line, "%s: a signed signal needs at least 2 bits" % where)
    if not sig.comment:
        raise DbcError(sig.line, "%s: no CM_ comment" % where)
    for r in sig.receivers:
        if r not in nodes and r != "Vector__XXX":
            raise DbcError(sig.line, "%s: receiver %s is not a node" % (where, r))
    if sig.factor <= 0:
        raise DbcError(sig.line, "%s: factor must be positive" % where)
    raw_min = (sig.min - sig.offset) / sig.factor
    raw_max = (sig.max - sig.offset) / sig.factor
    if raw_min.denominator != 1 or raw_max.denominator != 1:
        raise DbcError(sig.line, "%s: [min|max] is not a whole number of raw steps" % where)
    if sig.signed:
        lo, hi = -(1 << (sig.length - 1)), (1 << (sig.length - 1)) - 1
    else:
        lo, hi = 0, (1 << sig.length) - 1
    if not (lo <= raw_min <= raw_max <= hi):
        raise DbcError(sig.line, "%s: [min|max] outside the %d-bit raw range" % (where, sig.length))
    sig.raw_min = int(raw_min)
    sig.raw_max = int(raw_max)
    scaled = sig.factor != 1 or sig.offset != 0
    if scaled:
        if max(abs(sig.raw_min), abs(sig.raw_max)) > MAX_SCALED_RAW:
            raise DbcError(sig.line, "%s: a scaled raw value above 2^24 is not exact in float" % where)
        recip = 1 / sig.factor
        sig.divisor = int(recip) if recip.denominator == 1 else 0
        sig.kind = "scaled"
        if sig.values:
            raise DbcError(sig.line, "%s: a scaled signal cannot have a value table" % where)
    else:
        if sig.length > 32:
            raise DbcError(sig.line, "%s: integer signals are at most 32 bits" % where)
        sig.kind = "enumeration" if sig.values else "integer"
    seen = set()
    for v, n in sig.values:
        if not (sig.raw_min <= v <= sig.raw_max):
            raise DbcError(sig.line, "%s: value %d (%s) outside [min|max]" % (where, v, n))
        ident = identifier(n)
        if ident in seen:
            raise DbcError(sig.line, "%s: value name %s repeats" % (where, n))
        seen.add(ident)


def identifier(text):
    ident = re.sub(r"\W", "_", text)
    if not ident or ident[0].isdigit():
        ident = "v_" + ident
    return ident


# ----------------------------------------------------------------------------- emission


def cpp_type(sig):
    if sig.kind == "scaled":
        return "fsmh::real_t"
    bits = 8
    for b in (8, 16, 32):
        if sig.signed and -(1 << (b - 1)) <= sig.raw_min and sig.raw_max < (1 << (b - 1)):
            bits = b
            break
        if not sig.signed and sig.raw_min >= 0 and sig.raw_max < (1 << b):
            bits = b
            break
    else:
        bits = 64
    return ("std::int%d_t" if sig.signed else "std::uint%d_t") % bits


def double_literal(text):
    """A DBC decimal as a C++ double literal, digits as written."""
    t = text.strip().lstrip("+")
    if not re.search(r"[.eE]", t):
        t += ".0"
    elif t.endswith("."):
        t += "0"
    return t


def real_literal(value):
    """Fraction -> fsmh::R(...) literal (exactly as decimal as possible)."""
    if value.denominator == 1:
        return "fsmh::R(%d.0)" % value.numerator
    return "fsmh::R(%r)" % float(value)


def int_literal(v):
    if v == -(1 << 63):
        return "(-9223372036854775807LL - 1LL)"
    return "%dLL" % v if v < 0 else "%dLL" % v


def c_string(text):
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def fmt_range(sig):
    def f(x):
        return str(x.numerator) if x.denominator == 1 else format_decimal(x)
    return "[%s, %s]" % (f(sig.min), f(sig.max))


def format_decimal(x):
    # exact decimal of a Fraction whose denominator divides a power of ten
    s = "%.12f" % float(x)
    return s.rstrip("0").rstrip(".")


def mux_literal(sig):
    if sig.mux_role == "M":
        return "kMuxSelector"
    if isinstance(sig.mux_role, int):
        return "%d" % sig.mux_role
    return "kMuxAlways"


def payload(msg):
    return [s for s in msg.signals if s.kind not in ("crc", "counter")]


def emit_header(dbc_name, messages):
    out = []
    w = out.append
    w("// GENERATED by can_dbc/gen_codec.py from can_dbc/%s -- do not edit." % dbc_name)
    w("//")
    w("// fsmh CAN codec: one struct of physical values per DBC message (namespace")
    w("// fsmh_can::msg), encode()/decode() overloads, identify(), payload_equal(),")
    w("// and the read-only metadata tables kMessages / kSignals.")
    w("//")
    w("// encode(m, counter, slot, out): raw = round half away from zero")
    w("//   ((phys - offset) / factor), saturated to the raw range of the DBC [min|max];")
    w("//   NaN is sent as raw 0. Fills id = base + slot, DLC 8, the counter (low 4")
    w("//   bits of `counter`) and the CRC. Status ok / saturated / invalid (frame")
    w("//   written) or bad_slot (slot >= kSlots, `out` untouched).")
    w("// decode(in, m, counter, slot): checks id in base..base+kSlots-1, DLC 8, CRC,")
    w("//   and the multiplexor inside its [min|max] (multiplexed messages);")
    w("//   status ok / wrong_id / wrong_dlc / bad_crc / bad_mux; outputs written only for ok.")
    w("//   phys = raw / N + offset when 1/factor is an integer N (so the value is the")
    w("//   real_t nearest the decimal raw * factor), else raw * factor + offset.")
    w("//   The counter is NOT checked here: use check_counter() (fsmh_can/e2e.hpp).")
    w("//")
    w("// ECU-side code: no allocation, no exceptions, no RTTI, no OS, no mutable state.")
    w("#pragma once")
    w("")
    w("#include <array>")
    w("#include <cstdint>")
    w("")
    w('#include "fsmh/scalar.hpp"')
    w('#include "fsmh_can/codec_types.hpp"')
    w('#include "fsmh_can/frame.hpp"')
    w("")
    w("namespace fsmh_can {")
    w("")
    w("/// Which message a CAN id belongs to (identify()).")
    w("enum class MessageKind : std::uint8_t {")
    w("    unknown = 0,")
    for msg in messages:
        w("    %s = %d,  ///< %s 0x%03X" % (msg.struct, msg.index + 1, msg.name, msg.id))
    w("};")
    w("")
    w("constexpr std::uint8_t kMessageCount = %dU;" % len(messages))
    w("constexpr std::uint8_t kSignalCount = %dU;" % sum(len(m.signals) for m in messages))
    w("")
    w("namespace msg {")
    for msg in messages:
        w("")
        direction = "SIM -> FSMH_ECU" if msg.sender == "SIM" else "FSMH_ECU -> SIM"
        send = "CyclicAndSpontaneous" if msg.on_change else "Cyclic"
        w("/// %s, id 0x%03X%s, %s, %s %d ms." % (
            msg.name, msg.id, (" + slot (0..%d)" % (msg.slots - 1)) if msg.slots > 1 else " (not multiplexed)",
            direction, send, msg.cycle_ms))
        w("/// %s" % msg.comment)
        w("/// Plain aggregate (trivial): zero-initialise with `msg::%s m{};`." % msg.struct)
        w("struct %s {" % msg.struct)
        w("    static constexpr MessageKind kKind = MessageKind::%s;" % msg.struct)
        w("    static constexpr std::uint8_t kIndex = %dU;  ///< into kMessages" % msg.index)
        w("    static constexpr const char* kName = %s;" % c_string(msg.name))
        w("    static constexpr std::uint32_t kBaseId = 0x%03XU;" % msg.id)
        w("    static constexpr std::uint8_t kDlc = %dU;" % msg.dlc)
        w("    static constexpr std::uint8_t kSlots = %dU;" % msg.slots)
        w("    static constexpr std::uint16_t kCycleMs = %dU;" % msg.cycle_ms)
        w("    static constexpr bool kOnChange = %s;  ///< true: CyclicAndSpontaneous (also sent on a payload change)" %
          ("true" if msg.on_change else "false"))
        w("    static constexpr bool kFromSim = %s;" % ("true" if msg.sender == "SIM" else "false"))
        for sig in payload(msg):
            for v, n in sig.values:
                w("    static constexpr %s k%s_%s = %s;" % (cpp_type(sig), sig.name, identifier(n),
                                                         ("%d" % v) if sig.signed else ("%dU" % v)))
        w("")
        for sig in payload(msg):
            typ = cpp_type(sig)
            unit = (" [%s]" % sig.unit) if sig.unit else ""
            if sig.kind == "scaled":
                detail = "%s%s, resolution %s" % (fmt_range(sig), unit, sig.factor_s)
            else:
                detail = "%s%s" % (fmt_range(sig), unit)
            if sig.mux_role == "M":
                detail += ", the multiplexor (decode: bad_mux outside the range)"
            elif isinstance(sig.mux_role, int):
                detail += ", only when %s == %d (else not sent; 0 after decoding)" % (msg.mux.name, sig.mux_role)
            w("    %s %s;  ///< %s: %s" % (typ, sig.name, detail, sig.comment))
        w("};")
    w("")
    w("}  // namespace msg")
    w("")
    for msg in messages:
        w("EncodeStatus encode(const msg::%s& m, std::uint8_t counter, std::uint8_t slot, Frame& out) noexcept;" %
          msg.struct)
        w("DecodeStatus decode(const Frame& in, msg::%s& m, std::uint8_t& counter, std::uint8_t& slot) noexcept;" %
          msg.struct)
    w("")
    w("/// The message an id belongs to; `slot` is set (id - base) only when it is not unknown.")
    w("MessageKind identify(std::uint32_t id, std::uint8_t& slot) noexcept;")
    w("")
    w("/// true when data bytes 1..7 are equal except the counter nibble (bits 8..11);")
    w("/// byte 0 (CRC), id and DLC are not compared. For on-change transmission.")
    w("bool payload_equal(const Frame& a, const Frame& b) noexcept;")
    w("")
    w("/// DBC message name of a kind (static string; \"unknown\" for unknown).")
    w("const char* message_name(MessageKind kind) noexcept;")
    w("")
    w("/// Read-only metadata: kMessages[kind - 1], signals in DBC order, CRC and")
    w("/// counter signals included (kind crc / counter).")
    w("inline constexpr std::array<MessageInfo, kMessageCount> kMessages{{")
    first = 0
    for msg in messages:
        w("    {%s, 0x%03XU, %dU, %dU, %dU, %dU, %dU, %dU, %dU, %s}," % (
            c_string(msg.name), msg.id, msg.dlc, msg.slots, msg.cycle_ms, 1 if msg.on_change else 0,
            1 if msg.sender == "SIM" else 0, first, len(msg.signals), c_string(msg.comment)))
        first += len(msg.signals)
    w("}};")
    w("")
    w("inline constexpr std::array<SignalInfo, kSignalCount> kSignals{{")
    for msg in messages:
        for sig in msg.signals:
            w("    {%dU, %s, %dU, %dU, %dU, SignalKind::%s, %s, %s, %s, %s, %s, %s, %s, %s, %s, %s}," % (
                msg.index, c_string(sig.name), sig.start, sig.length, 1 if sig.signed else 0, sig.kind,
                double_literal(sig.factor_s), double_literal(sig.offset_s), double_literal(sig.min_s),
                double_literal(sig.max_s), int_literal(sig.raw_min), int_literal(sig.raw_max),
                int_literal(sig.divisor), c_string(sig.unit), c_string(sig.comment), mux_literal(sig)))
    w("}};")
    w("")
    w("constexpr const MessageInfo& message_info(MessageKind kind) noexcept {")
    w("    return kMessages[(kind == MessageKind::unknown) ? 0U : (static_cast<std::uint8_t>(kind) - 1U)];")
    w("}")
    w("")
    w("}  // namespace fsmh_can")
    w("")
    return "\n".join(out)


def emit_source(dbc_name, messages):
    out = []
    w = out.append
    w("// GENERATED by can_dbc/gen_codec.py from can_dbc/%s -- do not edit." % dbc_name)
    w('#include "fsmh_can/fsmh_codec.hpp"')
    w("")
    w('#include "codec_support.hpp"')
    w("")
    w("namespace fsmh_can {")
    for msg in messages:
        s = msg.struct
        w("")
        w("// %s 0x%03X" % (msg.name, msg.id))
        w("EncodeStatus encode(const msg::%s& m, std::uint8_t counter, std::uint8_t slot, Frame& out) noexcept {" % s)
        w("    if (slot >= msg::%s::kSlots) {" % s)
        w("        return EncodeStatus::bad_slot;")
        w("    }")
        w("    detail::Packer p{0U, 0U, 0U};")
        if msg.mux is not None and any(isinstance(x.mux_role, int) for x in msg.signals):
            # The page the frame carries: the multiplexor as it goes on the wire (clamped like any signal).
            w("    const std::int64_t page = detail::clamp_page(static_cast<std::int64_t>(m.%s), %s, %s);" % (
                msg.mux.name, int_literal(msg.mux.raw_min), int_literal(msg.mux.raw_max)))
        for sig in payload(msg):
            lo, hi = int_literal(sig.raw_min), int_literal(sig.raw_max)
            indent = "    "
            if isinstance(sig.mux_role, int):
                w("    if (page == %dLL) {" % sig.mux_role)
                indent = "        "
            if sig.kind == "scaled":
                value = "m.%s" % sig.name
                if sig.offset != 0:
                    value = "(m.%s - %s)" % (sig.name, real_literal(sig.offset))
                if sig.divisor:
                    w("%sdetail::put_scaled_mul(p, %s, fsmh::R(%d.0), %s, %s, %dU, %dU);" % (
                        indent, value, sig.divisor, lo, hi, sig.start, sig.length))
                else:
                    w("%sdetail::put_scaled_div(p, %s, %s, %s, %s, %dU, %dU);" % (
                        indent, value, real_literal(sig.factor), lo, hi, sig.start, sig.length))
            else:
                w("%sdetail::put_int(p, static_cast<std::int64_t>(m.%s), %s, %s, %dU, %dU);" % (
                    indent, sig.name, lo, hi, sig.start, sig.length))
            if isinstance(sig.mux_role, int):
                w("    }")
        w("    return detail::finish(p, msg::%s::kBaseId + slot, counter, out);" % s)
        w("}")
        w("")
        w("DecodeStatus decode(const Frame& in, msg::%s& m, std::uint8_t& counter, std::uint8_t& slot) noexcept {" % s)
        w("    const DecodeStatus status = detail::check_frame(in, msg::%s::kBaseId, msg::%s::kSlots);" % (s, s))
        w("    if (status != DecodeStatus::ok) {")
        w("        return status;")
        w("    }")
        w("    const std::uint64_t bits = detail::load_bits(in);")
        if msg.mux is not None:
            paged = any(isinstance(x.mux_role, int) for x in msg.signals)
            below = msg.mux.raw_min > 0
            above = msg.mux.raw_max < (1 << msg.mux.length) - 1
            if paged or below or above:
                w("    const std::uint64_t page = detail::get_unsigned(bits, %dU, %dU);" % (msg.mux.start, msg.mux.length))
            tests = []
            if below:
                tests.append("(page < %dULL)" % msg.mux.raw_min)
            if above:
                tests.append("(page > %dULL)" % msg.mux.raw_max)
            if tests:
                w("    if (%s) {" % " || ".join(tests))
                w("        return DecodeStatus::bad_mux;")
                w("    }")
        for sig in payload(msg):
            get = "detail::get_signed" if sig.signed else "detail::get_unsigned"
            if sig.kind == "scaled":
                raw = "%s(bits, %dU, %dU)" % (get, sig.start, sig.length)
                if not sig.signed:
                    raw = "static_cast<std::int64_t>(%s)" % raw
                if sig.divisor:
                    expr = "detail::raw_div(%s, fsmh::R(%d.0))" % (raw, sig.divisor)
                else:
                    expr = "detail::raw_mul(%s, %s)" % (raw, real_literal(sig.factor))
                if sig.offset != 0:
                    expr = "%s + %s" % (expr, real_literal(sig.offset))
                zero = "fsmh::R(0.0)"
            else:
                expr = "static_cast<%s>(%s(bits, %dU, %dU))" % (cpp_type(sig), get, sig.start, sig.length)
                zero = "static_cast<%s>(0)" % cpp_type(sig)
            if isinstance(sig.mux_role, int):
                # Not on the wire under another page: a defined 0.
                w("    m.%s = (page == %dULL) ? %s : %s;" % (sig.name, sig.mux_role, expr, zero))
            else:
                w("    m.%s = %s;" % (sig.name, expr))
        w("    counter = detail::counter_of(in);")
        w("    slot = static_cast<std::uint8_t>(in.id - msg::%s::kBaseId);" % s)
        w("    return DecodeStatus::ok;")
        w("}")
    w("")
    # A table and one loop rather than one branch per message: the function's complexity stays
    # the same whatever the number of messages (the gate's cognitive-complexity limit).
    ordered = sorted(messages, key=lambda m: m.id)
    w("namespace {")
    w("")
    w("/// The id range base..base+slots-1 of each message (identify()).")
    w("struct IdRange {")
    w("    std::uint32_t base;")
    w("    std::uint32_t slots;")
    w("    MessageKind kind;")
    w("};")
    w("")
    w("constexpr std::array<IdRange, %dU> kIdRanges{{" % len(ordered))
    for msg in ordered:
        w("    {msg::%s::kBaseId, msg::%s::kSlots, MessageKind::%s}," % (msg.struct, msg.struct, msg.struct))
    w("}};")
    w("")
    w("}  // namespace")
    w("")
    w("MessageKind identify(std::uint32_t id, std::uint8_t& slot) noexcept {")
    w("    // The ranges do not overlap (the generator checks it): at most one matches.")
    w("    MessageKind kind = MessageKind::unknown;")
    w("    for (const IdRange& r : kIdRanges) {")
    w("        if ((id >= r.base) && (id < (r.base + r.slots))) {")
    w("            slot = static_cast<std::uint8_t>(id - r.base);")
    w("            kind = r.kind;")
    w("        }")
    w("    }")
    w("    return kind;")
    w("}")
    w("")
    w("bool payload_equal(const Frame& a, const Frame& b) noexcept {")
    w("    if ((a.data[1] & 0xF0U) != (b.data[1] & 0xF0U)) {")
    w("        return false;")
    w("    }")
    w("    for (std::uint32_t i = 2U; i < 8U; ++i) {")
    w("        if (a.data[i] != b.data[i]) {")
    w("            return false;")
    w("        }")
    w("    }")
    w("    return true;")
    w("}")
    w("")
    w("const char* message_name(MessageKind kind) noexcept {")
    w("    switch (kind) {")
    w('        case MessageKind::unknown: return "unknown";')
    for msg in messages:
        w("        case MessageKind::%s: return %s;" % (msg.struct, c_string(msg.name)))
    w("    }")
    w('    return "unknown";')
    w("}")
    w("")
    w("const char* encode_status_name(EncodeStatus status) noexcept {")
    w("    switch (status) {")
    for n in ("ok", "saturated", "invalid", "bad_slot"):
        w('        case EncodeStatus::%s: return "%s";' % (n, n))
    w("    }")
    w('    return "unknown";')
    w("}")
    w("")
    w("const char* decode_status_name(DecodeStatus status) noexcept {")
    w("    switch (status) {")
    for n in ("ok", "wrong_id", "wrong_dlc", "bad_crc", "bad_mux"):
        w('        case DecodeStatus::%s: return "%s";' % (n, n))
    w("    }")
    w('    return "unknown";')
    w("}")
    w("")
    w("}  // namespace fsmh_can")
    w("")
    return "\n".join(out)


def write_if_changed(path, text):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    try:
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                return
    except OSError:
        pass
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv):
    ap = argparse.ArgumentParser(description="Generate the fsmh CAN codec from a DBC file.")
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--header")
    ap.add_argument("--source")
    ap.add_argument("--check", action="store_true", help="parse and validate only")
    args = ap.parse_args(argv)
    if not args.check and (not args.header or not args.source):
        ap.error("--header and --source are required unless --check")
    try:
        nodes, messages, attr_defs, attr_defaults = parse(args.dbc)
        validate(nodes, messages, attr_defs, attr_defaults)
    except DbcError as e:
        print("gen_codec: %s:%d: %s" % (args.dbc, e.line, e.why), file=sys.stderr)
        return 1
    except OSError as e:
        print("gen_codec: %s: %s" % (args.dbc, e.strerror), file=sys.stderr)
        return 1
    if args.check:
        return 0
    name = os.path.basename(args.dbc)
    try:
        write_if_changed(args.header, emit_header(name, messages))
        write_if_changed(args.source, emit_source(name, messages))
    except OSError as e:
        print("gen_codec: cannot write output: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
