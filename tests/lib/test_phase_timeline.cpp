// Phase timelines with exact tick counts (issue: FSM-H timeline at 10 Hz and
// 100 Hz, FSM reaction as in docs/reference-simulation.md's worked example).
//
// Expected tick counts come from docs/models.md "Delays in ticks": tau = 0.75 s
// is 8 ticks at 10 Hz and 75 at 100 Hz; tau_check_lane = 0.5 s is 5 / 50 with
// exact counting and 6 at 10 Hz with the JRC float counting.
#include <catch2/catch.hpp>

#include <vector>

#include "fsmh/controllers.hpp"

using fsmh::Command;
using fsmh::Perception;
using fsmh::Phase;
using fsmh::R;
using fsmh::real_t;

namespace {

#if defined(FSMH_SCALAR_FLOAT)
constexpr double kTol = 1e-5;
#else
constexpr double kTol = 1e-12;
#endif

/// Ego at 30 m/s, a target at 10 m/s straight ahead in the ego lane with a 30 m
/// bumper gap (centre distance 30 + 4.3), nothing moving laterally.
///   PFS: d' = 30 - 2 = 28; U = 30*0.75 + 900/12 - 100/14 = 90.36 > 28      -> PFS = 1
///   CFS: a_f = 0, u1 = 30 > 10; U = 20*0.75 + 400/12 = 48.33 > 30         -> CFS = 1
///   CFS-LC: du = 20, D_rem = 2.2 from rest; t_reach(2.2, 0, 5, 10) = 1.1769 s,
///   U = 20*0.75 + 20*1.1769 = 38.54 > 30                                  -> CFS-LC = 1
Perception critical_perception() {
    Perception in{};
    in.ego_speed_mps = R(30.0);
    in.ego_accel_mps2 = R(0.0);
    in.target_present = 1U;
    in.target_rel_x_m = R(34.3);
    in.target_rel_y_m = R(0.0);
    in.target_speed_mps = R(10.0);
    in.target_length_m = R(4.3);
    in.target_width_m = R(1.9);
    in.left_lane_free = 1U;
    in.right_lane_free = 1U;
    return in;
}

/// Same target speed as the ego (du = 0, so CFS-LC = 0) and a 10 m gap:
///   PFS: d' = 8; U = 20*0.75 + 400/12 - 400/14 = 19.76 > 8 -> PFS = 1.
Perception braking_only_perception() {
    Perception in = critical_perception();
    in.ego_speed_mps = R(20.0);
    in.target_speed_mps = R(20.0);
    in.target_rel_x_m = R(14.3);
    return in;
}

fsmh::Setup prepared(real_t dt_s, fsmh::DelayCounting lane_counting = fsmh::DelayCounting::exact) {
    fsmh::Params p{};
    p.dt_s = dt_s;
    p.lane_check_counting = lane_counting;
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(p, s).status == fsmh::Status::ok);
    return s;
}

struct Run {
    std::vector<Command> cmds;
};

template <typename State, typename StepFn>
Run run(const fsmh::Setup& s, const Perception& in, int ticks, StepFn step_fn) {
    State st{};
    Run r;
    for (int k = 0; k < ticks; ++k) {
        r.cmds.push_back(step_fn(s, in, st));
    }
    return r;
}

/// Count the leading run of ticks from `from` whose phase is `phase`.
int run_length(const Run& r, int from, Phase phase) {
    int n = 0;
    for (std::size_t k = static_cast<std::size_t>(from); k < r.cmds.size() && r.cmds[k].phase == phase; ++k) {
        ++n;
    }
    return n;
}

void check_fsm_h_timeline(real_t dt_s, int tau_ticks, int lane_ticks) {
    const fsmh::Setup s = prepared(dt_s);
    REQUIRE(s.tau_ticks == tau_ticks);
    REQUIRE(s.lane_check_ticks == lane_ticks);
    const int total = tau_ticks + lane_ticks + 20;
    const Run r = run<fsmh::fsm_h::State>(s, critical_perception(), total, fsmh::fsm_h::step);

    // Perceiving for exactly tau ticks, starting on the trigger tick; no reaction yet.
    CHECK(run_length(r, 0, Phase::perceiving) == tau_ticks);
    for (int k = 0; k < tau_ticks; ++k) {
        const auto& c = r.cmds[static_cast<std::size_t>(k)];
        CHECK(c.ax_mps2 == Approx(0.0).margin(kTol));
        CHECK(c.ay_mps2 == Approx(0.0).margin(kTol));
        CHECK(c.why.ticks_left == tau_ticks - k);
    }
    // Braking during the lane check for exactly tau_check_lane ticks: a_x = -PFS*b_comf = -4.
    CHECK(run_length(r, tau_ticks, Phase::lane_check) == lane_ticks);
    for (int k = tau_ticks; k < tau_ticks + lane_ticks; ++k) {
        const auto& c = r.cmds[static_cast<std::size_t>(k)];
        CHECK(c.why.pfs.value == Approx(1.0).margin(kTol));
        CHECK(c.ax_mps2 == Approx(-4.0).margin(kTol));
        CHECK(c.ay_mps2 == Approx(0.0).margin(kTol));
        CHECK(c.why.ticks_left == tau_ticks + lane_ticks - k);
    }
    // Then evasive, braking removed at once: a_x = 0; CFS-LC = 1 gives
    // a_y = 1*(5 - 3) + 3 = 5 m/s^2 towards the escape side (left: target centred,
    // escape_side_if_centred = +1).
    const int first_evasive = tau_ticks + lane_ticks;
    CHECK(run_length(r, first_evasive, Phase::evasive) == total - first_evasive);
    const auto& e = r.cmds[static_cast<std::size_t>(first_evasive)];
    CHECK(e.why.cfs_lc.value == Approx(1.0).margin(kTol));
    CHECK(e.ax_mps2 == Approx(0.0).margin(kTol));
    CHECK(e.ay_mps2 == Approx(5.0).margin(kTol));
    CHECK(e.why.escape_sign == 1);
}

}  // namespace

TEST_CASE("FSM-H timeline at 10 Hz: 8 perceiving, 5 braking in lane check, then evasive", "[timeline][fsm_h]") {
    check_fsm_h_timeline(R(0.1), 8, 5);
}

TEST_CASE("FSM-H timeline at 100 Hz: 75 perceiving, 50 braking in lane check, then evasive", "[timeline][fsm_h]") {
    check_fsm_h_timeline(R(0.01), 75, 50);
}

TEST_CASE("FSM-H lane check with JRC float counting at 10 Hz lasts 6 ticks", "[timeline][fsm_h]") {
    const fsmh::Setup s = prepared(R(0.1), fsmh::DelayCounting::jrc_float);
    const Run r = run<fsmh::fsm_h::State>(s, critical_perception(), 30, fsmh::fsm_h::step);
    CHECK(run_length(r, 0, Phase::perceiving) == 8);
    CHECK(run_length(r, 8, Phase::lane_check) == 6);
    CHECK(r.cmds[14].phase == Phase::evasive);
}

TEST_CASE("FSM-H keeps braking when CFS-LC stays 0", "[timeline][fsm_h]") {
    const fsmh::Setup s = prepared(R(0.1));
    const Run r = run<fsmh::fsm_h::State>(s, braking_only_perception(), 40, fsmh::fsm_h::step);
    CHECK(run_length(r, 0, Phase::perceiving) == 8);
    CHECK(run_length(r, 8, Phase::lane_check) == 5);
    CHECK(run_length(r, 13, Phase::braking) == 40 - 13);
    for (std::size_t k = 8; k < r.cmds.size(); ++k) {
        CHECK(r.cmds[k].why.cfs_lc.value == Approx(0.0).margin(kTol));
        CHECK(r.cmds[k].ax_mps2 == Approx(-4.0).margin(kTol));
        CHECK(r.cmds[k].ay_mps2 == Approx(0.0).margin(kTol));
    }
}

TEST_CASE("FSM-H brakes with -PFS*b_comf in the ramp of PFS", "[timeline][fsm_h]") {
    // u_e = u_L = 20: S = 15 + 50 - 400/14 + 2, U = 15 + 400/12 - 400/14.
    // Choose d' halfway: d' = (S + U)/2 -> PFS = 0.5 -> a_x = -2 after tau.
    const double lead = 400.0 / 14.0;
    const double S = 15.0 + 50.0 - lead + 2.0;
    const double U = 15.0 + 400.0 / 12.0 - lead;
    Perception in = braking_only_perception();
    in.target_rel_x_m = static_cast<real_t>((S + U) / 2.0 + 2.0 + 4.3);
    const fsmh::Setup s = prepared(R(0.1));
    const Run r = run<fsmh::fsm_h::State>(s, in, 20, fsmh::fsm_h::step);
    CHECK(r.cmds[8].why.pfs.value == Approx(0.5).margin(1e-4));
    CHECK(r.cmds[8].ax_mps2 == Approx(-2.0).margin(4e-4));
    CHECK(r.cmds[15].phase == Phase::braking);
    CHECK(r.cmds[15].ax_mps2 == Approx(-2.0).margin(4e-4));
}

TEST_CASE("FSM reaction: 8 hold ticks, then 1.265, 2.53, 3.795, 5.06, then capped by the demand",
          "[timeline][fsm]") {
    // docs/reference-simulation.md "FSM reaction" with CFS = 1: demand = 1*(6 - 4) + 4 = 6;
    // decel = min(prev + 12.65*0.1, 0.774*9.81, 6).
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(fsmh::params_jrc(), s).status == fsmh::Status::ok);
    REQUIRE(s.tau_ticks == 8);
    const Run r = run<fsmh::fsm::State>(s, critical_perception(), 16, fsmh::fsm::step);
    for (std::size_t k = 0; k < 8; ++k) {
        CHECK(r.cmds[k].phase == Phase::perceiving);
        CHECK(r.cmds[k].ax_mps2 == Approx(0.0).margin(kTol));
    }
    const double expected[] = {-1.265, -2.53, -3.795, -5.06, -6.0, -6.0, -6.0, -6.0};
    for (std::size_t k = 0; k < 8; ++k) {
        const auto& c = r.cmds[8 + k];
        CHECK(c.phase == Phase::braking);
        CHECK(c.why.cfs.value == Approx(1.0).margin(kTol));
        CHECK(c.why.brake_demand_mps2 == Approx(6.0).margin(kTol));
        CHECK(c.ax_mps2 == Approx(expected[k]).margin(1e-5));
        CHECK(c.ay_mps2 == Approx(0.0).margin(kTol));
    }
}

TEST_CASE("FSM reaction with PFS alone: demand PFS*b_comf = 4 caps the ramp", "[timeline][fsm]") {
    // braking_only_perception: du = 0 so CFS = 0; PFS = 1 -> demand 4.
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(fsmh::params_jrc(), s).status == fsmh::Status::ok);
    const Run r = run<fsmh::fsm::State>(s, braking_only_perception(), 14, fsmh::fsm::step);
    const double expected[] = {-1.265, -2.53, -3.795, -4.0, -4.0, -4.0};
    for (std::size_t k = 0; k < 6; ++k) {
        CHECK(r.cmds[8 + k].ax_mps2 == Approx(expected[k]).margin(1e-5));
    }
}

TEST_CASE("FSM `paper` set: demand uses b_max = 0.774 g, capped at 0.774 g", "[timeline][fsm]") {
    // demand = 1*(7.59294 - 4) + 4 = 7.59294 = cap; ramp 1.265 per tick reaches it on the 7th tick.
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(fsmh::params_paper(), s).status == fsmh::Status::ok);
    const Run r = run<fsmh::fsm::State>(s, critical_perception(), 20, fsmh::fsm::step);
    const double expected[] = {-1.265, -2.53, -3.795, -5.06, -6.325, -7.59, -7.59294, -7.59294};
    for (std::size_t k = 0; k < 8; ++k) {
        CHECK(r.cmds[8 + k].ax_mps2 == Approx(expected[k]).margin(1e-5));
    }
}

TEST_CASE("FSM counts tau on unsafe ticks only (JRC): a safe tick pauses the count", "[timeline][fsm]") {
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(fsmh::params_jrc(), s).status == fsmh::Status::ok);
    fsmh::fsm::State st{};
    fsmh::fsm::reset(st);
    Perception safe = critical_perception();
    safe.target_rel_x_m = R(-50.0);  // target behind: JRC early-out, safe
    const Perception unsafe = critical_perception();
    for (int k = 0; k < 4; ++k) {
        CHECK(fsmh::fsm::step(s, unsafe, st).phase == Phase::perceiving);
    }
    CHECK(fsmh::fsm::step(s, safe, st).phase == Phase::nominal);
    for (int k = 0; k < 4; ++k) {
        CHECK(fsmh::fsm::step(s, unsafe, st).phase == Phase::perceiving);
    }
    CHECK(fsmh::fsm::step(s, unsafe, st).phase == Phase::braking);
}

TEST_CASE("FSM-LC waits tau then the lane check with a_y = 0, then steers, never brakes", "[timeline][fsm_lc]") {
    const fsmh::Setup s = prepared(R(0.1));
    const Run r = run<fsmh::fsm_lc::State>(s, critical_perception(), 20, fsmh::fsm_lc::step);
    CHECK(run_length(r, 0, Phase::perceiving) == 8);
    CHECK(run_length(r, 8, Phase::lane_check) == 5);
    for (std::size_t k = 0; k < 13; ++k) {
        CHECK(r.cmds[k].ay_mps2 == Approx(0.0).margin(kTol));
    }
    CHECK(r.cmds[13].phase == Phase::evasive);
    CHECK(r.cmds[13].ay_mps2 == Approx(5.0).margin(kTol));
    for (const auto& c : r.cmds) {
        CHECK(c.ax_mps2 == Approx(0.0).margin(kTol));
    }
}

TEST_CASE("Escape side is away from the target's side and latched at the trigger", "[timeline][fsm_h]") {
    const fsmh::Setup s = prepared(R(0.1));
    fsmh::fsm_h::State st{};
    fsmh::fsm_h::reset(st);
    Perception in = critical_perception();
    in.target_rel_y_m = R(1.0);  // target to the left, overlapping laterally: escape right
    Command c{};
    for (int k = 0; k < 13; ++k) {
        c = fsmh::fsm_h::step(s, in, st);
    }
    in.target_rel_y_m = R(-0.1);  // the cut-in overshoots: the side must not flip
    c = fsmh::fsm_h::step(s, in, st);
    CHECK(c.phase == Phase::evasive);
    CHECK(c.why.escape_sign == -1);
    CHECK(c.ay_mps2 == Approx(-5.0).margin(kTol));
}

TEST_CASE("FSM-H does not steer into a lane that is not free: it keeps braking", "[timeline][fsm_h]") {
    const fsmh::Setup s = prepared(R(0.1));
    Perception in = critical_perception();
    in.left_lane_free = 0U;  // escape side for a centred target is left
    const Run r = run<fsmh::fsm_h::State>(s, in, 20, fsmh::fsm_h::step);
    CHECK(r.cmds[13].phase == Phase::braking);
    CHECK(r.cmds[13].why.escape_blocked == 1U);
    CHECK(r.cmds[13].ax_mps2 == Approx(-4.0).margin(kTol));
    CHECK(r.cmds[13].ay_mps2 == Approx(0.0).margin(kTol));
}
