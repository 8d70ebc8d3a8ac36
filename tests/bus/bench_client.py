#!/usr/bin/python3
"""The scenarios of a HIL/SIL bench client of fsmh-ecu (its wire side:
bench_wire.py), written against can_dbc/fsmh.dbc and the README's "Bench users"
section alone: python-can over SocketCAN (vcan0),
canmatrix for every signal's layout and value tables, its own CRC-8 SAE J1850
and alive counters. The project's codec is never used.

usage: bench_client.py --dbc DBC --ecu FSMH_ECU --work DIR
                       --trace10-fsmh T.csv --trace10-fsm T.csv --trace100-fsmh T.csv
                       --trace10-cc T.csv --trace10-reg157-cut-out T.csv

The traces are `fsmh-sim case ... --transport codec --trace` (commands quantised
exactly as the wire carries them). Each scenario starts its own fsmh-ecu:

  clean-fsmh, clean-fsm  lockstep, slot 0: every tick's Command and explanations
                         equal the trace; one EcuStatus per tick, right after
                         the Command (heartbeat 100 ms = 1 tick at 10 Hz)
  clean-cc-driver        the same for the CC driver in a cut-in that the
                         simulator ends on its large-TTC rule (ExplainRule)
  clean-reg157-cut-out   Reg157 in the cut-out against fsmh-ecu --scenario
                         cut-out (the immediate risk rule of that scenario)
  slots-3-7              lockstep, slots 3 and 7 side by side (no slot 0): both
                         equal their traces, one EcuStatus per tick
  rate-100               lockstep at 100 Hz (--rate 100), slot 5: EcuStatus at
                         ticks 0, 10, 20, ... only
  bad-frames             lockstep: wrong DLC, bad CRC, repeated and skipped
                         counters, a missing ObjectPos, a wrong ObjIndex,
                         ObjectCount 9, unknown ids, ECU->SIM ids,
                         a fault on an idle slot, saturation: the Commands'
                         fault bits tick by tick and every EcuStatus field
                         after the known sequence (hand-derived)
  realtime-10, -40       --period-ms 10 / 40: EcuStatus about every 100 ms of
                         the ECU's clock (counted over seconds, generous
                         tolerance), Commands once per cycle
  realtime-faults        --period-ms 10: two silences -> two timeout events
                         (RxTimeouts 2), fail-safe with 0x100 and recovery, a bad
                         CRC counted once
Exit 0 when every check holds, 1 otherwise (every failure printed).
"""

import argparse
import os
import sys
import time

sys.dont_write_bytecode = True  # no __pycache__ beside the sources

from bench_wire import (FAILURES, RUNNING, Dbc, Ecu, Receiver, SlotSender, TooManyFailures,  # noqa: E402
                        check, crc8_j1850, expected_answer, load_trace, open_bus, perception, send,
                        summary_count, value_of)


# ------------------------------------------------------------- lockstep -----

def lockstep_run(dbc, bus, senders, traces, ticks, status_at, tamper=None, compare=True, quiet_ticks=()):
    """Drive `ticks` lockstep ticks. senders/traces: lists in send order. Each tick:
    per slot the data frames then the sync; then wait for every slot's Command
    (TickEcho = tick mod 32) and, on heartbeat ticks, the EcuStatus right after
    the first slot's Command. Returns {tick: (commands by slot, statuses)}."""
    rx = Receiver(dbc, bus)
    result = {}
    for t in range(ticks):
        for snd, trace in zip(senders, traces):
            frames = snd.data_frames(trace[t], t, t == 0)
            frames.append(snd.sync(t, t == 0))
            if tamper is not None:
                frames = tamper(t, snd, frames)
            for _, (can_id, data) in frames:
                send(bus, can_id, data)
        want_status = status_at(t)
        expected_slots = [s.slot for s in senders if t not in quiet_ticks]
        cmds, statuses, order = {}, [], []
        deadline = time.monotonic() + 10.0
        while (len(cmds) < len(expected_slots) or len(statuses) < (1 if want_status else 0)) and \
                time.monotonic() < deadline:
            if len(cmds) == len(expected_slots):
                # The status frame leaves the ECU in the same batch as the Commands: do not wait long.
                deadline = min(deadline, time.monotonic() + 1.0)
            got = rx.get(max(0.0, deadline - time.monotonic()))
            if got is None or got[0] == "bad":
                continue
            name, slot, raws, _ = got
            order.append((name, slot))
            if name == "Command":
                check(raws["TickEcho"] == t % 32, "tick %d slot %d: TickEcho %d" % (t, slot, raws["TickEcho"]))
                cmds[slot] = raws
            elif name == "EcuStatus":
                statuses.append(raws)
        check(len(cmds) == len(expected_slots), "tick %d: Commands of slots %s, expected %s" %
              (t, sorted(cmds), expected_slots))
        if not want_status:
            check(not statuses, "tick %d: EcuStatus not expected at this tick" % t)
        else:
            check(len(statuses) == 1, "tick %d: %d EcuStatus frames, expected 1" % (t, len(statuses)))
            # Order: the status follows the Command of the first slot that synced in this tick.
            first_cmd = ("Command", senders[0].slot)
            if first_cmd in order and ("EcuStatus", 0) in order:
                check(order.index(("EcuStatus", 0)) == order.index(first_cmd) + 1,
                      "tick %d: EcuStatus does not follow slot %d's Command: %s" % (t, senders[0].slot, order))
        if compare:
            for snd, trace in zip(senders, traces):
                exp = expected_answer(dbc, trace[t])
                got_cmd = cmds.get(snd.slot)
                if got_cmd is None:
                    continue
                for k, v in exp["Command"].items():
                    check(got_cmd[k] == v, "tick %d slot %d: Command.%s %s, trace %s" % (t, snd.slot, k, got_cmd[k], v))
                for msg in ("ExplainPfs", "ExplainCfs", "ExplainPfsLc", "ExplainCfsLc", "ExplainLat", "ExplainRule"):
                    latest = rx.latest.get((msg, snd.slot))
                    if not check(latest is not None, "tick %d slot %d: no %s yet" % (t, snd.slot, msg)):
                        continue
                    for k, v in exp[msg].items():
                        check(latest[k] == v, "tick %d slot %d: %s.%s %s, trace %s" % (t, snd.slot, msg, k,
                                                                                        latest[k], v))
        result[t] = (cmds, statuses)
    # Nothing else arrives afterwards (no extra status frame).
    extra = []
    while True:
        got = rx.get(0.5)
        if got is None:
            break
        extra.append(got[:2])
    check(not extra, "frames after the last tick: %s" % extra[:5])
    return result


def scenario_clean(args, dbc, bus, trace, model, name, ecu_args=()):
    # The ticks at which the simulator called the controller (cut-out: from its first control call).
    trace = [r for r in trace if r.get("called", "1") == "1"]
    print("%s: lockstep%s, slot 0, %s, %d ticks" % (name, "".join(" " + a for a in ecu_args), model, len(trace)),
          flush=True)
    ecu = Ecu(args.ecu, ["--lockstep"] + list(ecu_args), os.path.join(args.work, name + ".ecu.log"))
    snd = SlotSender(dbc, 0, model, 10)
    res = lockstep_run(dbc, bus, [snd], [trace], len(trace), lambda t: True)
    rc, log = ecu.stop()
    check(rc == 0, "%s: fsmh-ecu exit %d" % (name, rc))
    n_status = sum(len(s) for _, s in res.values())
    check(n_status == len(trace), "%s: %d EcuStatus for %d ticks" % (name, n_status, len(trace)))
    last = res[len(trace) - 1][1][0]
    check(last["EcuState"] == value_of(dbc, "EcuStatus", "EcuState", "running"), "%s: EcuState %d" %
          (name, last["EcuState"]))
    for k in ("WireFaults", "RxCrcErrors", "RxCounterErrors", "RxDlcErrors", "RxTimeouts", "Overruns",
              "RxUnknownIds", "RxWrongDirection"):
        check(last[k] == 0, "%s: clean run, %s = %d" % (name, k, last[k]))
    if model == "cc_driver":
        # The simulator ends this cut-in case on the CC driver's large-TTC rule: the bench sees it in
        # FSMH_ExplainRule.LargeTtc at the last tick (compared with the trace above, which ends there).
        check(trace[-1]["large_ttc"] == "1", "%s: the trace does not end on the large-TTC rule" % name)
    phases = sorted({res[t][0][0]["Phase"] for t in res})
    print("  %d ticks equal to the trace (Command, 6 explanations), %d EcuStatus (one per tick, after the "
          "Command), phases %s; %s" % (len(trace), n_status, phases, log.strip().splitlines()[-1]), flush=True)


def scenario_slots_3_7(args, dbc, bus, trace_fsmh, trace_fsm):
    print("slots-3-7: lockstep, slot 3 fsm and slot 7 fsm_h side by side, no slot 0", flush=True)
    ecu = Ecu(args.ecu, ["--lockstep"], os.path.join(args.work, "slots37.ecu.log"))
    ticks = min(len(trace_fsmh), len(trace_fsm))
    a = SlotSender(dbc, 3, "fsm", 10)
    b = SlotSender(dbc, 7, "fsm_h", 10)
    res = lockstep_run(dbc, bus, [a, b], [trace_fsm, trace_fsmh], ticks, lambda t: True)
    rc, _ = ecu.stop()
    check(rc == 0, "slots-3-7: fsmh-ecu exit %d" % rc)
    n_status = sum(len(s) for _, s in res.values())
    check(n_status == ticks, "slots-3-7: %d EcuStatus for %d ticks" % (n_status, ticks))
    print("  %d ticks, both slots equal to their traces, %d EcuStatus (one per tick)" % (ticks, n_status), flush=True)


def scenario_rate_100(args, dbc, bus, trace100):
    ticks = 300
    print("rate-100: lockstep --rate 100 (dt 10 ms), slot 5, %d ticks: EcuStatus every 10th tick" % ticks, flush=True)
    ecu = Ecu(args.ecu, ["--lockstep", "--rate", "100"], os.path.join(args.work, "rate100.ecu.log"))
    snd = SlotSender(dbc, 5, "fsm_h", 100)
    res = lockstep_run(dbc, bus, [snd], [trace100], ticks, lambda t: t % 10 == 0)
    rc, _ = ecu.stop()
    check(rc == 0, "rate-100: fsmh-ecu exit %d" % rc)
    at = [t for t in res if res[t][1]]
    check(at == list(range(0, ticks, 10)), "rate-100: EcuStatus at ticks %s" % at[:12])
    print("  %d ticks equal to the 100 Hz trace; EcuStatus at %d ticks: %s ... %s" % (ticks, len(at), at[:3], at[-2:]),
          flush=True)


def scenario_bad_frames(args, dbc, bus, trace):
    """The known sequence of faults on slot 0 (slots 0..3 served) and what each tick must show."""
    print("bad-frames: lockstep --slots 4, slot 0 running fsm_h; faults at known ticks", flush=True)
    ecu = Ecu(args.ecu, ["--lockstep", "--slots", "4"], os.path.join(args.work, "bad.ecu.log"))
    snd = SlotSender(dbc, 0, "fsm_h", 10)
    idle = SlotSender(dbc, 1, "fsm_h", 10)
    pos = lambda frames: [k for k, (m, _) in enumerate(frames) if m == "ObjectPos"][0]  # noqa: E731
    mux = dbc.mux("ObjectPos")
    obj0 = lambda t: dict(perception(trace[t])["objects"][0]["ObjectPos"], **{mux: 0})  # noqa: E731
    # An id of no message of the DBC (after the last SIM -> ECU range).
    unknown_id = next(i for i in range(0x100, 0x800) if dbc.identify(i)[0] is None)

    def corrupt(frame, how):
        m, (can_id, data) = frame
        d = bytearray(data)
        if how == "dlc":
            d = d[:7]
        else:
            d[0] ^= 0x01
        return (m, (can_id, bytes(d)))

    # Object 0 is the only object of these ticks (ObjectCount 1). can_dbc/README.md "The object
    # list": in lockstep a sync naming an object whose ObjectPos did not arrive since the previous
    # sync is a timeout at once (0x100), one event per outage, and the message's counter check
    # restarts (the next ObjectPos counts no lost frame).
    def tamper(t, s, frames):
        if t == 10:                    # wrong DLC (7) on ObjectPos: rejected, so object 0 is missing
            frames[pos(frames)] = corrupt(frames[pos(frames)], "dlc")
        elif t == 20:                  # bad CRC on ObjectPos: the same
            frames[pos(frames)] = corrupt(frames[pos(frames)], "crc")
        elif t == 30:                  # ObjectPos twice (repeated counter): the copy is rejected
            frames.insert(pos(frames) + 1, frames[pos(frames)])
        elif t == 40:                  # ObjectPos counter jumps by 4: 3 frames lost
            k = pos(frames)
            s.counter["ObjectPos"] = (s.counter["ObjectPos"] + 3) & 0x0F
            c = (s.counter["ObjectPos"] - 1) & 0x0F
            frames[k] = ("ObjectPos", dbc.encode("ObjectPos", 0, c, obj0(t)))
        elif 50 <= t <= 55:            # ObjectPos lost 6 times (its counter advances): missing at 50..55
            del frames[pos(frames)]
        elif t == 60:                  # unknown ids and ECU->SIM ids (no fault)
            foreign = [(unknown_id, bytes(8)), (0x7FF, bytes(8)), (0x104, bytes(8)),  # 0x104: Sync of slot 4 > --slots
                       dbc.encode("Command", 0, 0, {}), dbc.encode("EcuStatus", 0, 0, {})]
            frames = [("x", f) for f in foreign] + frames
        elif t == 65:                  # object 0's ObjectPos sent with ObjIndex 1: ignored, object 0 missing
            k = pos(frames)
            c = (s.counter["ObjectPos"] - 1) & 0x0F  # the counter it was given: no counter error
            frames[k] = ("ObjectPos", dbc.encode("ObjectPos", 0, c, dict(obj0(t), **{mux: 1})))
        elif t == 70:                  # bad CRC on idle slot 1 (never steps)
            f = idle.frame("ObjectPos", obj0(t))
            frames = [corrupt(("ObjectPos", f), "crc")] + frames
        elif t == 75:                  # Sync with ObjectCount 9 (above its [0|8]): no such objects, timeout
            s.counter["Sync"] = (s.counter["Sync"] - 1) & 0x0F  # the replaced sync's counter, not one more
            frames[-1] = s.sync(t, False, raw_override={"ObjectCount": 9})
        elif t == 80:                  # 70 bad-CRC frames on slot 2: RxCrcErrors saturates at 63
            bad = [corrupt(("ObjectPos", dbc.encode("ObjectPos", 2, k & 15, {})), "crc") for k in range(70)]
            frames = bad + frames
        return frames

    ticks = 90
    res = lockstep_run(dbc, bus, [snd], [trace], ticks, lambda t: True, tamper=tamper, compare=False)
    rc, log = ecu.stop()
    check(rc == 0, "bad-frames: fsmh-ecu exit %d" % rc)
    fault_phase = value_of(dbc, "Command", "Phase", "fault")
    # 10/20: the rejected frame (DLC 0x800, CRC 0x200) plus object 0 missing (0x100); 11/21: no counter
    # error (the timeout restarted the check). 30/40: counter only (object 0 arrived). 50..55: missing
    # each tick (one event). 65: wrong ObjIndex, 75: ObjectCount 9: timeouts.
    expected_faults = {10: 0x900, 20: 0x300, 30: 0x400, 40: 0x400,
                       50: 0x100, 51: 0x100, 52: 0x100, 53: 0x100, 54: 0x100, 55: 0x100, 65: 0x100, 75: 0x100}
    st = lambda t: res[t][1][0]  # noqa: E731
    for t in range(ticks):
        cmd = res[t][0].get(0)
        if cmd is None:
            continue
        want = expected_faults.get(t, 0)
        check(cmd["Faults"] == want, "bad-frames tick %d: Faults 0x%X, expected 0x%X" % (t, cmd["Faults"], want))
        if want:
            check(cmd["Phase"] == fault_phase and cmd["Ax"] == -4000 and cmd["Ay"] == 0,
                  "bad-frames tick %d: not the fail-safe (-4 m/s^2, 0, fault): %s" % (t, cmd))
        # EcuState and WireFaults describe the interval since the previous status (one tick here).
        want_state = "failsafe" if want else "running"
        wf = want >> 8  # WireFaults bit 0 timeout, 1 CRC, 2 counter, 3 DLC = Faults bits 8..11
        if t == 70:
            wf = 0x02  # slot 1's CRC error: shown once, slot 0's Command clean
        if t == 80:
            wf = 0x02
        check(st(t)["EcuState"] == value_of(dbc, "EcuStatus", "EcuState", want_state),
              "bad-frames tick %d: EcuState %d, expected %s" % (t, st(t)["EcuState"], want_state))
        check(st(t)["WireFaults"] == wf, "bad-frames tick %d: WireFaults 0x%X, expected 0x%X" %
              (t, st(t)["WireFaults"], wf))
    # Counters after each step of the sequence (totals since start).
    steps = [
        (9, dict(RxDlcErrors=0, RxCrcErrors=0, RxCounterErrors=0, RxTimeouts=0)),
        (10, dict(RxDlcErrors=1, RxCounterErrors=0, RxTimeouts=1)),
        (11, dict(RxDlcErrors=1, RxCounterErrors=0, RxTimeouts=1)),  # the gap counts nothing after the timeout
        (21, dict(RxCrcErrors=1, RxCounterErrors=0, RxTimeouts=2)),
        (30, dict(RxCounterErrors=1)),                    # the repeated copy
        (40, dict(RxCounterErrors=4)),                    # 3 lost
        (49, dict(RxTimeouts=2)),
        (50, dict(RxTimeouts=3)),
        (56, dict(RxTimeouts=3, RxCounterErrors=4)),      # one event for the outage, no counter error after it
        (60, dict(RxUnknownIds=3, RxWrongDirection=2)),
        (65, dict(RxTimeouts=4, RxCounterErrors=4)),
        (70, dict(RxCrcErrors=2)),
        (75, dict(RxTimeouts=5, RxCounterErrors=4)),
        (80, dict(RxCrcErrors=63)),                       # 72 frames, saturated
    ]
    for t, fields in steps:
        for k, v in fields.items():
            check(st(t)[k] == v, "bad-frames after tick %d: %s = %d, expected %d" % (t, k, st(t)[k], v))
    final = st(ticks - 1)
    want_final = dict(EcuState=value_of(dbc, "EcuStatus", "EcuState", "running"),
                      Mode=value_of(dbc, "EcuStatus", "Mode", "lockstep"), WireFaults=0, RxCrcErrors=63,
                      RxCounterErrors=4, RxDlcErrors=1, RxTimeouts=5, Overruns=0, RxUnknownIds=3, RxWrongDirection=2)
    for k, v in want_final.items():
        check(final[k] == v, "bad-frames final %s = %d, expected %d" % (k, final[k], v))
    # The exit summary carries the unsaturated totals.
    for label, v in (("crc", 72), ("dlc", 1), ("unknown id", 3), ("wrong direction", 2), ("timeouts", 5)):
        check(summary_count(log, label) == v, "bad-frames exit summary: %s %s, expected %d" %
              (label, summary_count(log, label), v))
    print("  fault bits tick by tick as expected; final EcuStatus %s" %
          ", ".join("%s %d" % (k, final[k]) for k in want_final), flush=True)


# ------------------------------------------------------------ real time -----

def realtime_run(dbc, bus, trace, period_ms, seconds, silences=(), extra=None):
    """Send slot-0 perception at the ECU's period for `seconds` (none inside the
    `silences` (start, end) windows, relative to the start); collect everything."""
    rx = Receiver(dbc, bus)
    snd = SlotSender(dbc, 0, "fsm_h", 1.0)
    got = []
    sent_target = []
    start = time.monotonic()
    next_send = start
    k = 0
    while True:
        now = time.monotonic()
        if now - start >= seconds:
            break
        if now >= next_send:
            rel = now - start
            if not any(a <= rel < b for a, b in silences):
                frames = snd.data_frames(trace[min(k, len(trace) - 1)], rel, k == 0)
                if extra is not None:
                    frames = extra(rel, frames)
                for m, (can_id, data) in frames:
                    send(bus, can_id, data)
                    if m == "ObjectPos":
                        sent_target.append(time.monotonic() - start)
                k += 1
            next_send += period_ms / 1000.0
            if next_send < time.monotonic():
                next_send = time.monotonic()
        r = rx.get(max(0.0, min(next_send, start + seconds) - time.monotonic()))
        if r is not None and r[0] != "bad":
            got.append((r[0], r[1], r[2], time.monotonic() - start))
    return got, sent_target


def count_window(got, name, a, b):
    return sum(1 for g in got if g[0] == name and a <= g[3] < b)


def scenario_realtime_rate(args, dbc, bus, trace100, period_ms):
    name = "realtime-%d" % period_ms
    print("%s: --period-ms %d, slot 0 data every %d ms for 4 s; EcuStatus counted over 3 s" %
          (name, period_ms, period_ms), flush=True)
    ecu = Ecu(args.ecu, ["--period-ms", str(period_ms)], os.path.join(args.work, name + ".ecu.log"))
    got, _ = realtime_run(dbc, bus, trace100, period_ms, 4.0)
    rc, log = ecu.stop()
    check(rc == 0, "%s: fsmh-ecu exit %d" % (name, rc))
    n_status = count_window(got, "EcuStatus", 0.5, 3.5)
    n_cmd = count_window(got, "Command", 0.5, 3.5)
    cycles_per_status = 100.0 / period_ms
    # 3 s of 100 ms heartbeats: 30; generous tolerance for a loaded machine / UML timers.
    check(21 <= n_status <= 36, "%s: %d EcuStatus in 3 s, expected about 30" % (name, n_status))
    # Commands come once per cycle: well above one per status frame.
    check(n_cmd >= 0.6 * cycles_per_status * n_status,
          "%s: %d Commands for %d EcuStatus (expected about %.1f per status)" %
          (name, n_cmd, n_status, cycles_per_status))
    modes = {g[2]["Mode"] for g in got if g[0] == "EcuStatus"}
    check(modes == {value_of(dbc, "EcuStatus", "Mode", "realtime")}, "%s: Mode %s" % (name, modes))
    print("  %d EcuStatus and %d Commands in 3 s (expected about 30 and %d); %s" %
          (n_status, n_cmd, 3000 // period_ms, log.strip().splitlines()[-1]), flush=True)


def scenario_realtime_faults(args, dbc, bus, trace100):
    print("realtime-faults: --period-ms 10; silences 1.0-1.7 s and 2.7-3.4 s; a bad CRC at 0.5 s", flush=True)
    ecu = Ecu(args.ecu, ["--period-ms", "10"], os.path.join(args.work, "rtfaults.ecu.log"))
    # Before any data: the heartbeat says init.
    rx = Receiver(dbc, bus)
    first = None
    deadline = time.monotonic() + 5.0
    while first is None and time.monotonic() < deadline:
        r = rx.get(1.0)
        if r is not None and r[0] == "EcuStatus":
            first = r[2]
    check(first is not None and first["EcuState"] == value_of(dbc, "EcuStatus", "EcuState", "init"),
          "realtime-faults: status before any data %s, expected EcuState init" % first)
    bad_sent = []

    def extra(rel, frames):
        if rel >= 0.5 and not bad_sent:
            bad_sent.append(rel)
            k = [k for k, (m, _) in enumerate(frames) if m == "ObjectPos"][0]
            m, (can_id, data) = frames[k]
            d = bytearray(data)
            d[0] ^= 0x01
            frames[k] = (m, (can_id, bytes(d)))
        return frames

    got, sent = realtime_run(dbc, bus, trace100, 10, 4.0, silences=((1.0, 1.7), (2.7, 3.4)), extra=extra)
    rc, log = ecu.stop()
    check(rc == 0, "realtime-faults: fsmh-ecu exit %d" % rc)
    # Timeout events expected from what this bench actually did: every gap between
    # two ObjectPos sends longer than 3 x 100 ms is one event (the silences; a bench
    # stall longer than that would be one more, and a gap below 280 ms cannot be one).
    gaps = [b - a for a, b in zip(sent, sent[1:])] + [4.0 - sent[-1]]
    sure = sum(1 for g in gaps if g > 0.32)
    maybe = sum(1 for g in gaps if g > 0.28)
    statuses = [g for g in got if g[0] == "EcuStatus"]
    cmds = [g for g in got if g[0] == "Command"]
    last = statuses[-1][2]
    # Before the first silence: a real-time slot steps from the first cycle after any of
    # its frames arrived, so a message of the first burst not yet there at that cycle is
    # one timeout event (never received): the baseline. Before a sync the object list is the
    # objects whose ObjectPos arrived (can_dbc/README.md "The object list"), so ObjectPos itself
    # cannot be never-received: at most EgoLong/EgoLat (the one of them that came first excepted)
    # plus object 0's ObjectMotion and ObjectSize, 4 events.
    before = [s for s in statuses if s[3] < 1.0]
    base = before[-1][2]["RxTimeouts"] if before else 0
    check(base <= 4, "realtime-faults: %d timeout events before the first silence" % base)
    check(sure >= 2, "realtime-faults: the bench's own silences not seen (%s)" % sorted(gaps)[-3:])
    check(sure <= last["RxTimeouts"] - base <= maybe,
          "realtime-faults: RxTimeouts %d - %d at start, expected %d (gaps > 0.3 s in what was sent)" %
          (last["RxTimeouts"], base, sure))
    check(last["RxCrcErrors"] == 1, "realtime-faults: RxCrcErrors %d, expected 1" % last["RxCrcErrors"])
    # Fail-safe with 0x100 inside each silence (from 0.3 s after its start), clean again soon after it.
    for a, b in ((1.0, 1.7), (2.7, 3.4)):
        inside = [c for c in cmds if a + 0.45 <= c[3] < b]
        after = [c for c in cmds if b + 0.15 <= c[3] < b + 0.5]
        check(inside and all(c[2]["Faults"] & 0x100 for c in inside),
              "realtime-faults: silence %.1f-%.1f s: %d Commands, not all with 0x100" % (a, b, len(inside)))
        check(after and not any(c[2]["Faults"] & 0x100 for c in after),
              "realtime-faults: no recovery after the silence ending at %.1f s" % b)
        st_inside = [s for s in statuses if a + 0.45 <= s[3] < b]
        check(st_inside and all(s[2]["WireFaults"] & 0x01 and
                                s[2]["EcuState"] == value_of(dbc, "EcuStatus", "EcuState", "failsafe")
                                for s in st_inside), "realtime-faults: status inside the silence %.1f s" % a)
    crc_cmds = [c for c in cmds if c[2]["Faults"] & 0x200]
    check(len(crc_cmds) == 1, "realtime-faults: %d Commands with 0x200, expected 1" % len(crc_cmds))
    print("  RxTimeouts %d (%d at start + bench gaps > 0.3 s: %d), RxCrcErrors %d, %d Commands, %d EcuStatus; %s" %
          (last["RxTimeouts"], base, sure, last["RxCrcErrors"], len(cmds), len(statuses),
           log.strip().splitlines()[-1]), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--ecu", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--trace10-fsmh", required=True)
    ap.add_argument("--trace10-fsm", required=True)
    ap.add_argument("--trace100-fsmh", required=True)
    ap.add_argument("--trace10-cc", required=True)
    ap.add_argument("--trace10-reg157-cut-out", required=True)
    ap.add_argument("--only", default="")
    a = ap.parse_args()
    assert crc8_j1850(b"123456789") == 0x4B
    dbc = Dbc(a.dbc)
    t10h, t10, t100 = load_trace(a.trace10_fsmh), load_trace(a.trace10_fsm), load_trace(a.trace100_fsmh)
    bus = open_bus()
    scenarios = [
        ("clean-fsmh", lambda: scenario_clean(a, dbc, bus, t10h, "fsm_h", "clean-fsmh")),
        ("clean-fsm", lambda: scenario_clean(a, dbc, bus, t10, "fsm", "clean-fsm")),
        ("clean-cc-driver", lambda: scenario_clean(a, dbc, bus, load_trace(a.trace10_cc), "cc_driver",
                                                   "clean-cc-driver")),
        ("clean-reg157-cut-out", lambda: scenario_clean(a, dbc, bus, load_trace(a.trace10_reg157_cut_out), "reg157",
                                                        "clean-reg157-cut-out", ("--scenario", "cut-out"))),
        ("slots-3-7", lambda: scenario_slots_3_7(a, dbc, bus, t10h, t10)),
        ("rate-100", lambda: scenario_rate_100(a, dbc, bus, t100)),
        ("bad-frames", lambda: scenario_bad_frames(a, dbc, bus, t10h)),
        ("realtime-10", lambda: scenario_realtime_rate(a, dbc, bus, t100, 10)),
        ("realtime-40", lambda: scenario_realtime_rate(a, dbc, bus, t100, 40)),
        ("realtime-faults", lambda: scenario_realtime_faults(a, dbc, bus, t100)),
    ]
    t0 = time.monotonic()
    for name, run in scenarios:
        if a.only and name not in a.only.split(","):
            continue
        before = len(FAILURES)
        try:
            run()
        except TooManyFailures:
            print("bench client: %d failures, stopping" % len(FAILURES), flush=True)
            break
        # Drain whatever is left between scenarios.
        while bus.recv(0.2) is not None:
            pass
        print("  -> %s: %s" % (name, "ok" if len(FAILURES) == before else "%d failures" % (len(FAILURES) - before)),
              flush=True)
    for ecu in list(RUNNING):
        ecu.stop()
    bus.shutdown()
    print("bench client: %d failures, %.0f s" % (len(FAILURES), time.monotonic() - t0))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
