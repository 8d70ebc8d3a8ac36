#!/usr/bin/env python3
"""fsmh — (re)generate the committed seed corpus of the fuzz targets (tests/fuzz/corpus/).

usage: make_seeds.py [DIR]   (default: the corpus folder beside this script)

corpus/step     fuzz_step and fuzz_wire: byte 0 controller (0..5 the six models'
                typed step(), 6 + tag the AnyState dispatcher), byte 1 parameter
                set, then raw Perception ticks, for both scalar builds (88-byte
                ticks for double, 48-byte for float; each build also mutates
                the other's)
corpus/prepare  fuzz_prepare: parameter edits (field 0..33 real, 34..41 enum/flag as
                fuzz_prepare.cpp numbers them, IEEE double) and a perception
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


def escape(fmt, ticks=40):
    """A target 30 m ahead in the ego lane at 10 m/s; after the 13 delay ticks the ego
    escapes left at 5 m/s^2 for 6 ticks, then brakes laterally at 3.5 m/s^2 to rest
    (integrated v <- v + a dt, y <- y + v dt): the completion is exercised."""
    out = b""
    y, vy = 0.0, 0.0
    for t in range(ticks):
        out += perception(fmt, 30.0, 0.0, y, vy, 34.3, -y, 10.0, 0.0)
        if t >= 13:
            a = 5.0 if t < 19 else (-min(3.5, vy / 0.1) if vy > 0.0 else 0.0)
            vy += a * 0.1
            y += vy * 0.1
    return out


def slow_lead(fmt, ticks=24):
    return b"".join(perception(fmt, 25.0, 0.0, 0.0, 0.0, 40.0 - 1.0 * t, 0.0, 15.0, 0.0, left=0, right=0)
                    for t in range(ticks))


def car_following(fmt, ticks=24):
    """A lead 50 m ahead at the ego's speed, then braking at 4 m/s^2 (no cut-in rule applies)."""
    out = b""
    gap, lead = 50.0, 25.0
    for _ in range(ticks):
        out += perception(fmt, 25.0, 0.0, 0.0, 0.0, gap, 0.0, lead, 0.0)
        lead = max(0.0, lead - 0.4)
        gap += (lead - 25.0) * 0.1
    return out


# Selectors of fuzz_step.cpp: the typed step() of each model, then the dispatcher with a tag.
MODELS = ["fsm", "fsm_lc", "fsm_h", "cc_driver", "rss", "reg157"]
TYPED = len(MODELS)
# Field numbers of fuzz_prepare.cpp's edits.
REAL_FIELDS = ["dt_s", "tau_s", "tau_check_lane_s", "d_margin_m", "pfs_gap_margin_m", "b_comf_mps2", "b_max_mps2",
               "b_lead_max_mps2", "fsm_demand_b_max_mps2", "decel_rise_limit_mps3", "decel_cap_mps2",
               "a_y_comf_mps2", "a_y_evasive_mps2", "lat_jerk_mps3", "lane_width_m", "lat_clearance_m",
               "lat_stop_speed_mps", "ego_length_m", "ego_width_m", "gate_time_margin_s", "failsafe_decel_mps2",
               "cc_reaction_time_s", "cc_release_decel_mps2", "cc_critical_ttc_s", "rss_response_time_s",
               "rss_accel_max_mps2", "rss_brake_min_mps2", "rss_lead_brake_max_mps2", "rss_lat_accel_max_mps2",
               "rss_lat_margin_m", "reg157_reaction_time_s", "reg157_decel_mps2", "reg157_lat_safe_dist_m",
               "reg157_ttc_margin_s"]
ENUM_FIELDS = ["tau_counting", "lane_check_counting", "fsm_h_brake_rise_limited", "lat_gate_relative",
               "escape_side_if_centred", "risk_rule", "lat_completion_latched", "lat_jerk_limited"]
FIELD = {name: i for i, name in enumerate(REAL_FIELDS + ENUM_FIELDS)}


def raw(byte):
    """The double whose low byte is `byte` (enum and flag edits store that byte raw)."""
    return struct.unpack("<d", bytes([byte, 0, 0, 0, 0, 0, 0, 0]))[0]


def write(d, name, data):
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "corpus")
    step = os.path.join(root, "step")
    for fmt, sc in (("d", "double"), ("f", "float")):
        selectors = [(i, m) for i, m in enumerate(MODELS)] + [(TYPED + i, "any_" + m) for i, m in enumerate(MODELS)]
        selectors.append((TYPED + len(MODELS), "any_badtag"))  # the first tag past the enum
        for model, label in selectors:
            write(step, "%s_%s_cutin" % (sc, label), bytes([model, 0]) + cut_in(fmt))
        write(step, "%s_fsm_h_slowlead_jrc" % sc, bytes([2, 1]) + slow_lead(fmt))
        write(step, "%s_fsm_h_escape" % sc, bytes([2, 0]) + escape(fmt))
        # bit 7: the re-evaluated (not latched) lateral completion
        write(step, "%s_fsm_lc_escape_reevaluated" % sc, bytes([1, 128]) + escape(fmt))
        # bit 0: jrc, whose lateral command is jerk-limited (paper's: steps), at 10 and 100 Hz
        write(step, "%s_fsm_h_escape_jrc" % sc, bytes([2, 1]) + escape(fmt))
        write(step, "%s_fsm_lc_escape_jrc" % sc, bytes([1, 1]) + escape(fmt))
        write(step, "%s_fsm_lc_cutin_jrc_100hz" % sc, bytes([1, 3]) + cut_in(fmt, 40))
        for model in ("cc_driver", "rss", "reg157"):
            write(step, "%s_%s_slowlead_jrc" % (sc, model), bytes([MODELS.index(model), 1]) + slow_lead(fmt))
            # bit 6: the immediate risk rule (the reference's plain checks, car-following)
            write(step, "%s_%s_carfollow_immediate" % (sc, model), bytes([MODELS.index(model), 1 | 64])
                  + car_following(fmt))
        write(step, "%s_any_reg157_cutin_100hz" % sc, bytes([TYPED + 5, 2]) + cut_in(fmt, 40))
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
        write(step, "%s_cc_driver_nonfinite" % sc, bytes([3, 0]) + cut_in(fmt, 4)
              + perception(fmt, 25.0, 0.0, NAN, 0.0, 15.0, 1.0, 15.0, -1.0)
              + perception(fmt, 25.0, 0.0, 0.0, 0.0, 15.0, 1.0, 15.0, 0.0, length=-INF) + cut_in(fmt, 4))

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
    write(prep, "enums_garbage", edits((FIELD["tau_counting"], raw(7)), (FIELD["lane_check_counting"], raw(2)),
                                       (FIELD["fsm_h_brake_rise_limited"], raw(3)),
                                       (FIELD["lat_gate_relative"], raw(9)), (FIELD["escape_side_if_centred"], raw(0)),
                                       (FIELD["risk_rule"], raw(2))) + tail)
    write(prep, "jrc_float_counting", edits((FIELD["tau_counting"], raw(1))) + tail)
    # the lateral command (params_paper(): steps, latched): jerk-limited; re-evaluated with it (inconsistent)
    write(prep, "lat_jerk_limited", edits((FIELD["lat_jerk_limited"], raw(1))) + tail)
    write(prep, "lat_jerk_limited_reevaluated", edits((FIELD["lat_jerk_limited"], raw(1)),
                                                      (FIELD["lat_completion_latched"], raw(0))) + tail)
    write(prep, "lat_flags_garbage", edits((FIELD["lat_jerk_limited"], raw(2)),
                                           (FIELD["lat_completion_latched"], raw(5))) + tail)
    # the regulation's other reference models
    write(prep, "risk_rule_immediate", edits((FIELD["risk_rule"], raw(1))) + tail)
    write(prep, "refmodels_delays_max", edits((FIELD["cc_reaction_time_s"], 10.0), (FIELD["rss_response_time_s"], 10.0),
                                              (FIELD["reg157_reaction_time_s"], 10.0)) + tail)
    write(prep, "refmodels_delays_zero", edits((FIELD["cc_reaction_time_s"], 0.0), (FIELD["rss_response_time_s"], 0.0),
                                               (FIELD["reg157_reaction_time_s"], 0.0)) + tail)
    write(prep, "refmodels_too_many_ticks", edits((0, 1e-4), (FIELD["reg157_reaction_time_s"], 10.0)) + tail)
    write(prep, "rss_brakes_tiny", edits((FIELD["rss_brake_min_mps2"], 1e-300),
                                         (FIELD["rss_lead_brake_max_mps2"], 1e-300)) + tail)
    # both RSS braking limits at the smallest double: d_long = inf - inf (a lib/ finding, fixed)
    write(prep, "rss_brakes_denorm", edits((FIELD["rss_brake_min_mps2"], 5e-324),
                                           (FIELD["rss_lead_brake_max_mps2"], 5e-324)) + tail)
    write(prep, "rss_lat_accel_tiny", edits((FIELD["rss_lat_accel_max_mps2"], 5e-324)) + tail)
    write(prep, "cc_critical_ttc_zero", edits((FIELD["cc_critical_ttc_s"], 0.0)) + tail)
    write(prep, "cc_release_above_cap", edits((FIELD["cc_release_decel_mps2"], 20.0), (10, 1.0)) + tail)
    write(prep, "reg157_decel_nan", edits((FIELD["reg157_decel_mps2"], NAN)) + tail)
    write(prep, "reg157_margins_max", edits((FIELD["reg157_lat_safe_dist_m"], 10.0),
                                            (FIELD["reg157_ttc_margin_s"], 10.0)) + tail)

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
