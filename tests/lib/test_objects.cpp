// Traffic around the ego (issue 10): which object each metric evaluates, the
// escape corridor, and what the models do when a side is not free. Expected
// values are derived by hand in the comments (docs/models.md "Traffic: objects
// and target selection", "Escape feasibility").
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "fsmh/controllers.hpp"
#include "fsmh/kinematics.hpp"

using fsmh::Command;
using fsmh::Object;
using fsmh::Perception;
using fsmh::Phase;
using fsmh::R;
using fsmh::real_t;

namespace {

#if defined(FSMH_SCALAR_FLOAT)
constexpr double kTol = 1e-4;
#else
constexpr double kTol = 1e-9;
#endif

Object car(double rel_x, double rel_y, double speed, double lat_speed = 0.0) {
    Object o{};
    o.valid = 1U;
    o.rel_x_m = R(rel_x);
    o.rel_y_m = R(rel_y);
    o.speed_mps = R(speed);
    o.lat_speed_mps = R(lat_speed);
    o.length_m = R(4.3);
    o.width_m = R(1.9);
    return o;
}

Perception ego_at(double speed) {
    Perception in{};
    in.ego_speed_mps = R(speed);
    in.left_lane_free = 1U;
    in.right_lane_free = 1U;
    return in;
}

fsmh::Setup setup_default() {
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(fsmh::Params{}, s).status == fsmh::Status::ok);
    return s;
}

}  // namespace

TEST_CASE("objects: FSM's deciding object is the one with the largest eq. 3 demand", "[objects]") {
    // Ego 30 m/s. Slot 2: 34.3 m ahead (gap 30) at 10 m/s: PFS = 1 (d' = 28 < U = 90.36) and
    // CFS = 1 (gap 30 < U = 20*0.75 + 400/12 = 48.33): demand 1*(6-4) + 4 = 6.
    // Slot 0: 84.3 m ahead (gap 80) at 10 m/s: PFS = 1 (d' = 78 < 90.36), CFS = 0 (80 > S = 15 + 50
    // = 65): demand 1*4 = 4. Slot 2 decides although it is not the first valid slot.
    const fsmh::Setup s = setup_default();
    Perception in = ego_at(30.0);
    in.objects[0] = car(84.3, 0.0, 10.0);
    in.objects[2] = car(34.3, 0.0, 10.0);
    fsmh::fsm::State st{};
    fsmh::fsm::reset(st);
    const Command c = fsmh::fsm::step(s, in, st);
    CHECK(c.faults == 0U);
    CHECK(c.phase == Phase::perceiving);
    CHECK(c.why.pfs_object == 2U);
    CHECK(c.why.cfs_object == 2U);
    CHECK(static_cast<double>(c.why.pfs.dist_m) == Approx(28.0).margin(kTol));
    CHECK(static_cast<double>(c.why.cfs.value) == Approx(1.0).margin(kTol));
}

TEST_CASE("objects: ties go to the smaller gap, then to the lower slot", "[objects]") {
    const fsmh::Setup s = setup_default();
    // Equal demand (PFS = 1, CFS = 0 at gaps 70 and 80: both d' < 90.36, both gaps > 65): the smaller gap.
    {
        Perception in = ego_at(30.0);
        in.objects[1] = car(84.3, 0.0, 10.0);
        in.objects[4] = car(74.3, 0.0, 10.0);
        fsmh::fsm::State st{};
        fsmh::fsm::reset(st);
        CHECK(fsmh::fsm::step(s, in, st).why.pfs_object == 4U);
    }
    // Two identical objects: the lower slot.
    {
        Perception in = ego_at(30.0);
        in.objects[3] = car(34.3, 0.0, 10.0);
        in.objects[6] = car(34.3, 0.0, 10.0);
        fsmh::fsm::State st{};
        fsmh::fsm::reset(st);
        CHECK(fsmh::fsm::step(s, in, st).why.pfs_object == 3U);
    }
}

TEST_CASE("objects: a gated object does not decide over a threatening one", "[objects]") {
    // Slot 0: alongside in the left lane, moving away (lateral gap 3.5 - 1.9 > 0, closing < 0:
    // gate_lateral, PFS = 0). Slot 1: in the ego lane, gap 30: PFS = 1. Slot 1 decides.
    const fsmh::Setup s = setup_default();
    Perception in = ego_at(30.0);
    in.objects[0] = car(5.0, 3.5, 30.0, 0.5);
    in.objects[1] = car(34.3, 0.0, 10.0);
    fsmh::fsm::State st{};
    fsmh::fsm::reset(st);
    const Command c = fsmh::fsm::step(s, in, st);
    CHECK(c.why.pfs_object == 1U);
    CHECK(c.why.pfs.branch == fsmh::Branch::unsafe);
}

TEST_CASE("objects: no valid object is no target; empty slots are ignored, a bad valid byte is a fault",
          "[objects][faults]") {
    const fsmh::Setup s = setup_default();
    Perception in = ego_at(30.0);
    in.objects[5].rel_x_m = std::numeric_limits<real_t>::quiet_NaN();  // an empty slot's garbage
    fsmh::fsm::State st{};
    fsmh::fsm::reset(st);
    Command c = fsmh::fsm::step(s, in, st);
    CHECK(c.faults == 0U);
    CHECK(c.phase == Phase::nominal);
    CHECK(c.why.pfs.branch == fsmh::Branch::no_target);
    CHECK(c.why.pfs_object == fsmh::kNoObject);
    in.objects[5].valid = 2U;
    c = fsmh::fsm::step(s, in, st);
    CHECK(c.faults == fsmh::fault::kFlags);
    CHECK(c.phase == Phase::fault);
    in.objects[5].valid = 1U;  // now the NaN counts
    c = fsmh::fsm::step(s, in, st);
    CHECK(c.faults == fsmh::fault::kTargetNonFinite);
}

TEST_CASE("corridor: the strip the ego enters, over the manoeuvre's time", "[objects][corridor]") {
    // Ego at y = 0, v_y = 0, 30 m/s; right side (-1): D_rem = 2.2 m, T = time_to_cover(2.2, 0, 3, 10):
    // tau_j = 0.3 s, ramp 3*0.09/6 = 0.045 m reaching 0.45 m/s, then
    // T = 0.3 + (-0.45 + sqrt(0.2025 + 6*(2.2 - 0.045)))/3 = 1.35796 s.
    // Strip: [-2.2 - 0.95 - 0.3, 0 - 0.95] = [-3.45, -0.95]; longitudinal reach 2.15 + 2.15 + 2 = 6.3 m.
    const fsmh::Params p{};
    const Perception in = ego_at(30.0);
    const double horizon = static_cast<double>(fsmh::time_to_cover_s(R(2.2), R(0.0), R(3.0), R(10.0)));
    CHECK(horizon == Approx(0.3 + (-0.45 + std::sqrt(0.2025 + 6.0 * 2.155)) / 3.0).margin(1e-5));
    // Alongside in the right lane at the same speed: lateral [-4.45, -2.55] meets the strip, x = 0.
    CHECK(fsmh::object_in_escape_corridor(p, in, car(0.0, -3.5, 30.0), -1));
    // The same car does not block the left side.
    CHECK_FALSE(fsmh::object_in_escape_corridor(p, in, car(0.0, -3.5, 30.0), 1));
    // 20 m ahead at the same speed: x stays at 20 > 6.3.
    CHECK_FALSE(fsmh::object_in_escape_corridor(p, in, car(20.0, -3.5, 30.0), -1));
    // 20 m behind, 20 m/s faster: x goes from -20 to -20 + 20 T = 7.16 and passes the ego.
    CHECK(fsmh::object_in_escape_corridor(p, in, car(-20.0, -3.5, 50.0), -1));
    // 30 m behind, 10 m/s faster: x ends at -30 + 10 T = -16.4 < -6.3.
    CHECK_FALSE(fsmh::object_in_escape_corridor(p, in, car(-30.0, -3.5, 40.0), -1));
    // Two lanes over (y = -7: [-7.95, -6.05]) is outside the strip.
    CHECK_FALSE(fsmh::object_in_escape_corridor(p, in, car(0.0, -7.0, 30.0), -1));
    // ... unless it moves in: at 3 m/s towards the ego its edge reaches -6.05 + 3 T = -1.98 > -3.45.
    CHECK(fsmh::object_in_escape_corridor(p, in, car(0.0, -7.0, 30.0, 3.0), -1));
    // The threat itself, towards its own side: the ego's body at the target, [2.2 - 1.25, 2.2 + 1.25],
    // meets a threat at y = 1 ([0.05, 1.95]) but not one at y = -3.5.
    CHECK(fsmh::threat_at_escape_target(p, in, car(30.0, 1.0, 10.0), 1));
    CHECK_FALSE(fsmh::threat_at_escape_target(p, in, car(30.0, -3.5, 10.0), 1));
    // At the clearance target already: nothing left to sweep, nothing blocks.
    Perception there = in;
    there.ego_lat_pos_m = R(-2.2);
    CHECK_FALSE(fsmh::object_in_escape_corridor(p, there, car(0.0, -3.5, 30.0), -1));
}

TEST_CASE("FSM-H: a car alongside in the escape lane and the cut-in in the other: it brakes like the FSM",
          "[objects][fsm_h][traffic]") {
    // The cut-in (slot 0) comes from the left (rel_y = +1, overlapping laterally): escape right, where
    // slot 1 runs alongside (blocked, blocking object 1). Towards the cut-in's own side the ego would
    // end beside it (its [0.05, 1.95] against the ego's [2.2 - 0.95 - 0.3, 2.2 + 0.95 + 0.3] = [0.95, 3.45]
    // at the clearance target): no side is free, so after the delays FSM-H
    // brakes with eq. 3 (PFS = CFS = 1 at gap 30: b = 6, ramped on from the lane check's 4).
    const fsmh::Setup s = setup_default();
    Perception in = ego_at(30.0);
    in.objects[0] = car(34.3, 1.0, 10.0);
    in.objects[1] = car(0.0, -3.5, 30.0);
    fsmh::fsm_h::State st{};
    fsmh::fsm_h::reset(st);
    Command c{};
    for (int k = 0; k < 14; ++k) {
        c = fsmh::fsm_h::step(s, in, st);
    }
    CHECK(c.phase == Phase::braking);
    CHECK(c.why.escape_sign == -1);
    CHECK(c.why.escape_blocked == 1U);
    CHECK(c.why.blocking_object == 1U);
    CHECK(c.why.lat_object == 0U);
    CHECK(static_cast<double>(c.ay_mps2) == Approx(0.0).margin(kTol));
    CHECK(static_cast<double>(c.ax_mps2) == Approx(-5.265).margin(kTol));
    // Without the car alongside the same cut-in is escaped to the right: CFS-LC = 1, eq. 8's a_y = -5,
    // which the (default) jerk-limited command approaches at J_y: its first tick's mean is
    // -J_y dt/2 = -0.5 (docs/models.md "Jerk-limited lateral command").
    in.objects[1].valid = 0U;
    fsmh::fsm_h::reset(st);
    for (int k = 0; k < 14; ++k) {
        c = fsmh::fsm_h::step(s, in, st);
    }
    CHECK(c.phase == Phase::evasive);
    CHECK(static_cast<double>(c.why.cfs_lc.value) == Approx(1.0).margin(kTol));
    CHECK(static_cast<double>(c.ay_mps2) == Approx(-0.5).margin(kTol));
}

TEST_CASE("reference models: unsafe if any object is; the explanation names it", "[objects][refmodels]") {
    // RSS with two objects: slot 0 far ahead (safe), slot 3 at gap 10 in the lane at 10 m/s behind a
    // 20 m/s ego: d_long = 20*0.75 + 3*0.5625/2 + 22.25^2/12 - 100/12 = 15 + 0.84375 + 41.255 - 8.333
    // = 48.77 > 10, lateral gap -1.9 < d_lat: unsafe.
    const fsmh::Setup s = setup_default();
    Perception in = ego_at(20.0);
    in.objects[0] = car(300.0, 0.0, 20.0);
    in.objects[3] = car(14.3, 0.0, 10.0);
    const fsmh::RuleCheck check = fsmh::rss_check(s.params, in);
    CHECK(check.branch == fsmh::Branch::unsafe);
    fsmh::rss::State st{};
    fsmh::rss::reset(st);
    const Command c = fsmh::rss::step(s, in, st);
    CHECK(c.phase == Phase::perceiving);
    CHECK(c.why.rule_object == 3U);
    in.objects[3].valid = 0U;
    CHECK(fsmh::rss_check(s.params, in).branch == fsmh::Branch::safe);
}

TEST_CASE("FSM-H: once braking like the FSM, a side that opens is taken only while the escape is feasible",
          "[objects][fsm_h][traffic]") {
    // As above: the car alongside blocks the right side and FSM-H brakes like the FSM. Then the
    // car is gone (the right side is free again). docs/models.md "Escape feasibility" [decision]:
    // with CFS-LC = 1 (the gap below its unsafe distance du (tau + t_ev)) FSM-H keeps braking
    // (brake_committed); with CFS-LC < 1 it steers as on a free road.
    const fsmh::Setup s = setup_default();
    const fsmh::Params& p = s.params;
    const double du = 20.0;
    // CFS-LC's distances for the whole clearance from lateral rest (the kinematics are tested in
    // test_kinematics.cpp): safe du (tau + t_comf), unsafe du (tau + t_ev).
    const double t_comf = static_cast<double>(fsmh::time_to_cover_s(p.lat_clearance_m, R(0.0), p.a_y_comf_mps2, p.lat_jerk_mps3));
    const double t_ev = static_cast<double>(fsmh::time_to_cover_s(p.lat_clearance_m, R(0.0), p.a_y_evasive_mps2, p.lat_jerk_mps3));
    const double unsafe_m = du * (0.75 + t_ev);
    const double safe_m = du * (0.75 + t_comf);
    REQUIRE(30.0 < unsafe_m);  // gap 30: CFS-LC = 1
    Perception in = ego_at(30.0);
    in.objects[0] = car(34.3, 1.0, 10.0);
    in.objects[1] = car(0.0, -3.5, 30.0);
    fsmh::fsm_h::State st{};
    fsmh::fsm_h::reset(st);
    Command c{};
    for (int k = 0; k < 14; ++k) {
        c = fsmh::fsm_h::step(s, in, st);
    }
    REQUIRE(c.phase == Phase::braking);
    REQUIRE(c.why.escape_blocked == 1U);
    CHECK(c.why.brake_committed == 0U);  // blocked, not committed
    // The car alongside leaves; the cut-in still at gap 30 (CFS-LC = 1): keep braking.
    in.objects[1].valid = 0U;
    fsmh::fsm_h::State committed_state = st;
    c = fsmh::fsm_h::step(s, in, committed_state);
    CHECK(c.phase == Phase::braking);
    CHECK(c.why.escape_blocked == 0U);
    CHECK(c.why.brake_committed == 1U);
    CHECK(static_cast<double>(c.why.cfs_lc.value) == Approx(1.0).margin(kTol));
    CHECK(static_cast<double>(c.ay_mps2) == Approx(0.0).margin(kTol));
    CHECK(static_cast<double>(c.ax_mps2) < -4.0);  // eq. 3's escalation, beyond b_comf
    // Had the lane opened with the cut-in between CFS-LC's distances (0 < CFS-LC < 1): steer right,
    // braking removed at once.
    in.objects[0].rel_x_m = R(4.3 + (safe_m + unsafe_m) / 2.0);
    fsmh::fsm_h::State feasible_state = st;
    c = fsmh::fsm_h::step(s, in, feasible_state);
    CHECK(static_cast<double>(c.why.cfs_lc.value) == Approx(0.5).margin(1e-3));
    CHECK(c.phase == Phase::evasive);
    CHECK(c.why.brake_committed == 0U);
    CHECK(static_cast<double>(c.ay_mps2) < 0.0);
    CHECK(static_cast<double>(c.ax_mps2) == Approx(0.0).margin(kTol));
}

TEST_CASE("lateral pick: a cut-in past the gate outranks a nearer car keeping its lane; the side is away from it",
          "[objects][fsm_h][traffic]") {
    // Ego 20 m/s. Slot 0: a cut-in 40 m ahead (rel_x 44.3), 3 m to the left, coming over at 1 m/s,
    // 5 m/s. Its lateral gap 3 - 1.9 = 1.1 m closes in 1.1 s, before it is passed (48.6 m / 15 m/s
    // = 3.2 s): past the gate. PFS: d' = 40 - 2 = 38 below S = 20*0.75 + 400/8 - 25/14 + 2 = 65.2:
    // positive, FSM-H triggers. CFS-LC: 0 (the gap exceeds du (tau + t_comf) = 15 (0.75 + t_comf),
    // t_comf < 1.7 s for 2.2 m at 3 m/s^2). Slot 1: a car 8 m ahead in the right lane at the ego's
    // speed: gated (not closing laterally) with a smaller gap (3.7 m). Both lateral metrics tie at 0;
    // the threat is the cut-in, and the escape side latched at the trigger is away from it: right.
    const fsmh::Setup s = setup_default();
    Perception in = ego_at(20.0);
    in.objects[0] = car(44.3, 3.0, 5.0, -1.0);
    in.objects[1] = car(8.0, -3.5, 20.0);
    fsmh::fsm_h::State st{};
    fsmh::fsm_h::reset(st);
    const Command first = fsmh::fsm_h::step(s, in, st);
    CHECK(static_cast<double>(first.why.pfs.value) > 0.0);
    CHECK(first.why.pfs_object == 0U);
    CHECK(static_cast<double>(first.why.cfs_lc.value) == Approx(0.0).margin(kTol));
    CHECK(first.why.lat_object == 0U);
    CHECK(first.phase == Phase::perceiving);
    const Command next = fsmh::fsm_h::step(s, in, st);
    CHECK(next.why.escape_sign == -1);
}
