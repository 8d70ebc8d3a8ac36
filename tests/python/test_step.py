"""The step API from Python: parameters, prepare, controllers, perceptions, commands. Expected
values come from lib/include/fsmh/params.hpp's table, docs/models.md and hand calculation."""

import math
import os

import pytest

import fsmh


def test_version_is_the_project_version():
    assert fsmh.__version__ == os.environ["FSMH_PROJECT_VERSION"]
    assert fsmh.SCALAR_BITS in (32, 64)
    assert fsmh.MODELS == ("fsm", "fsm-lc", "fsm-h", "cc-driver", "rss", "reg157")


def close(a, b):
    """Exact in the double build; within float rounding in the float32 build."""
    return a == b if fsmh.SCALAR_BITS == 64 else math.isclose(a, b, rel_tol=1e-6)


def test_named_sets_and_defaults():
    jrc, paper, plain = fsmh.params("jrc"), fsmh.params("paper"), fsmh.Params()
    # params.hpp's table
    assert close(plain.dt_s, 0.1) and close(plain.tau_s, 0.75) and close(plain.tau_check_lane_s, 0.5)
    assert plain.b_comf_mps2 == 4.0 and plain.b_max_mps2 == 6.0 and plain.b_lead_max_mps2 == 7.0
    assert plain.a_y_comf_mps2 == 3.0 and plain.a_y_evasive_mps2 == 5.0 and close(plain.lat_clearance_m, 2.2)
    assert plain.tau_counting == fsmh.DelayCounting.exact and plain.escape_side_if_centred == 1
    assert close(plain.decel_cap_mps2, 0.774 * 9.81) and close(plain.decel_rise_limit_mps3, 12.65)
    # jrc: the reference's float counting of tau; paper: b_max = 0.774 g in FSM's demand
    assert jrc.tau_counting == fsmh.DelayCounting.jrc_float and jrc.fsm_demand_b_max_mps2 == 6.0
    assert paper.tau_counting == fsmh.DelayCounting.jrc_float and close(paper.fsm_demand_b_max_mps2, 0.774 * 9.81)
    assert fsmh.params() == paper and jrc != paper
    # the per-model counting of the simulator
    assert fsmh.params("paper", model="fsm-h").tau_counting == fsmh.DelayCounting.exact
    assert fsmh.params("paper", model="fsm").tau_counting == fsmh.DelayCounting.jrc_float
    assert len(fsmh.Params.fields) == 44 and fsmh.Params.fields[0] == "dt_s"
    # the lateral command (docs/models.md "Jerk-limited lateral command"): jerk-limited in jrc, steps in paper
    assert jrc.lat_jerk_limited == 1 and paper.lat_jerk_limited == 0
    assert set(paper.to_dict()) == set(fsmh.Params.fields)


def test_fields_by_keyword_and_copies():
    p = fsmh.Params(b_comf_mps2=3.5, escape_side_if_centred=-1)
    assert p.b_comf_mps2 == 3.5 and p.escape_side_if_centred == -1
    q = fsmh.params("paper", b_comf_mps2=3.0)
    assert q.b_comf_mps2 == 3.0
    r = q.copy()
    r.b_comf_mps2 = 2.0
    assert q.b_comf_mps2 == 3.0
    with pytest.raises(TypeError, match="b_comf"):
        fsmh.Params(b_comf=3.0)
    with pytest.raises(TypeError, match="nonsense"):
        fsmh.params("paper", nonsense=1)
    with pytest.raises(ValueError, match="unknown parameter set 'papers'"):
        fsmh.params("papers")


def test_prepare_converts_delays_and_names_the_bad_field():
    s = fsmh.prepare(fsmh.params("paper", model="fsm"))
    assert s.tau_ticks == 8  # 0.75 s in JRC float counting at 10 Hz: 0.75 - 8 * 0.1 <= 0
    assert s.lane_check_ticks == 5  # 0.5 s exact
    assert close(s.decel_rise_per_tick_mps2, 12.65 * 0.1)  # decel_rise_limit * dt
    for field, value, rule in [("b_comf_mps2", 7.0, "cross-field"), ("dt_s", 0.0, "valid range"),
                               ("escape_side_if_centred", 0, "valid range"), ("tau_s", math.nan, "valid range")]:
        p = fsmh.params("paper")
        setattr(p, field, value)
        with pytest.raises(ValueError, match="prepare: parameter %s .*%s" % (field, rule)):
            fsmh.prepare(p)
    # 10 s at the smallest step, 1e-4 s: in double exactly the 100,000 ticks allowed; in float
    # float(1e-4) < 1e-4 makes it 100,000.0025 -> too many (the corner of tests/lib/test_params.cpp)
    corner = fsmh.params("paper", dt_s=1e-4, tau_s=10.0, tau_counting=fsmh.DelayCounting.exact)
    if fsmh.SCALAR_BITS == 64:
        assert fsmh.prepare(corner).tau_ticks == 100000
    else:
        with pytest.raises(ValueError, match="prepare: parameter tau_s converts to more than 100000 ticks"):
            fsmh.prepare(corner)


def closing_target():
    """A car 5.7 m ahead (bumper gap 10 - (4.3 + 4.3) / 2) in the ego lane, 20 m/s slower."""
    return fsmh.Perception(ego_speed_mps=30.0, objects=[fsmh.Object(rel_x_m=10.0, speed_mps=10.0)])


def test_fsm_braking_ramp_by_hand():
    # 8 unsafe ticks of tau, then the deceleration rises by 12.65 m/s^3 * 0.1 s per tick towards
    # eq. 3's demand CFS (b_max - b_comf) + b_comf = 0.774 g (CFS = 1, paper's b_max), capped there.
    c = fsmh.Controller("fsm")
    p = closing_target()
    for k in range(1, 9):
        cmd = c.step(p)
        assert cmd.phase == fsmh.Phase.perceiving and cmd.ax_mps2 == 0.0 and cmd.why.ticks_left == 9 - k
        assert cmd.why.cfs.value == 1.0 and cmd.why.cfs.branch == fsmh.Branch.unsafe and cmd.why.cfs_object == 0
        assert cmd.why.pfs.branch == fsmh.Branch.unsafe
    cap = 0.774 * 9.81
    for k in range(1, 9):
        cmd = c.step(p)
        assert cmd.phase == fsmh.Phase.braking and cmd.why.reacted == 1
        assert math.isclose(cmd.ax_mps2, -min(k * 1.265, cap), rel_tol=1e-6 if fsmh.SCALAR_BITS == 32 else 1e-12)
    c.reset()
    assert c.step(p).phase == fsmh.Phase.perceiving


def test_fsm_lc_timing_by_the_documented_stages():
    # docs/models.md FSM-LC "Timing": tau_ticks perceiving from the trigger, then lane_check_ticks
    # lane_check, a_y = 0 through both; then the escape away from the target's side (left: +).
    c = fsmh.Controller("fsm-lc")
    assert (c.setup.tau_ticks, c.setup.lane_check_ticks) == (8, 5)
    p = fsmh.Perception(ego_speed_mps=30.0,
                        objects=[fsmh.Object(rel_x_m=20.0, rel_y_m=-2.5, speed_mps=25.0, lat_speed_mps=1.0)])
    phases = []
    for _ in range(20):
        cmd = c.step(p)
        phases.append(cmd.phase)
        if cmd.phase != fsmh.Phase.evasive:
            assert cmd.ay_mps2 == 0.0
        else:
            assert 0.0 < cmd.ay_mps2 <= 5.0 and cmd.why.escape_sign == 1
        assert cmd.ax_mps2 == 0.0  # FSM-LC never brakes
    assert phases == [fsmh.Phase.perceiving] * 8 + [fsmh.Phase.lane_check] * 5 + [fsmh.Phase.evasive] * 7


def test_nothing_around_is_nominal():
    for model in fsmh.MODELS:
        cmd = fsmh.Controller(model).step(fsmh.Perception(ego_speed_mps=20.0))
        assert cmd.phase == fsmh.Phase.nominal and cmd.ax_mps2 == 0.0 and cmd.ay_mps2 == 0.0 and cmd.faults == 0


def test_bad_perception_gives_the_fail_safe_not_an_exception():
    c = fsmh.Controller("fsm-h")
    for change, bit in [(dict(ego_speed_mps=math.nan), fsmh.FAULT_EGO_NON_FINITE),
                        (dict(ego_speed_mps=100.5), fsmh.FAULT_EGO_RANGE),
                        (dict(left_lane_free=2), fsmh.FAULT_FLAGS)]:
        p = closing_target()
        for k, v in change.items():
            setattr(p, k, v)
        cmd = c.step(p)
        assert cmd.phase == fsmh.Phase.fault and cmd.ax_mps2 == -4.0 and cmd.ay_mps2 == 0.0 and cmd.faults == bit
    p = closing_target()
    p.objects[0].width_m = 0.0
    assert c.step(p).faults == fsmh.FAULT_TARGET_RANGE
    p.objects[0].width_m = math.inf
    assert c.step(p).faults == fsmh.FAULT_TARGET_NON_FINITE


def test_objects_are_views_and_slots():
    p = fsmh.Perception(ego_speed_mps=10.0, objects=[fsmh.Object(rel_x_m=30.0)])
    assert p.left_lane_free == 1 and p.right_lane_free == 1
    assert len(p.objects) == 8 and p.objects[0].valid == 1 and p.objects[1].valid == 0
    assert p.objects[0].length_m == pytest.approx(4.3) and p.objects[0].width_m == pytest.approx(1.9)
    p.objects[3].rel_x_m = 12.5
    p.objects[3].valid = 1
    assert p.objects[3].rel_x_m == 12.5 and p.objects[3].valid == 1
    p.objects = [fsmh.Object(rel_x_m=1.0)] * 2
    assert p.objects[1].rel_x_m == 1.0 and p.objects[3].valid == 0
    with pytest.raises(ValueError, match="at most 8 objects"):
        p.objects = [fsmh.Object()] * 9
    with pytest.raises(TypeError, match="rel_z_m"):
        fsmh.Object(rel_z_m=1.0)


def test_controller_errors():
    with pytest.raises(ValueError, match="unknown model 'fsm-x'"):
        fsmh.Controller("fsm-x")
    with pytest.raises(ValueError, match="parameter a_y_comf_mps2"):
        fsmh.Controller("fsm-lc", fsmh.params("paper", a_y_comf_mps2=6.0))
    c = fsmh.Controller("rss", fsmh.params("jrc", model="rss"))
    assert c.model == "rss" and c.setup.rss_delay_ticks == 8


def test_instances_are_independent():
    a, b = fsmh.Controller("fsm"), fsmh.Controller("fsm")
    p = closing_target()
    for _ in range(10):
        a.step(p)
    assert a.step(p).phase == fsmh.Phase.braking
    assert b.step(p).phase == fsmh.Phase.perceiving


def test_another_interpreter_gets_one_clear_line():
    # an interpreter without numpy (a pyenv or venv python3 on PATH): one ImportError naming the
    # interpreter and the one the module is built for, not a traceback from inside the package
    import subprocess
    import sys
    code = "import sys; sys.modules['numpy'] = None\ntry:\n import fsmh\nexcept ImportError as e:\n print(e)"
    r = subprocess.run([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert r.returncode == 0, r.stdout
    assert r.stdout.startswith("fsmh: cannot load the module with %s (" % sys.executable), r.stdout
    assert "built for Debian's /usr/bin/python3 with python3-numpy" in r.stdout
