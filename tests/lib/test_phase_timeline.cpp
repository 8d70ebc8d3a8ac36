// Phase timelines with exact tick counts (issue: FSM-H timeline at 10 Hz and
// 100 Hz, FSM reaction as in docs/reference-simulation.md's worked example).
//
// Expected tick counts come from docs/models.md "Delays in ticks": tau = 0.75 s
// is 8 ticks at 10 Hz and 75 at 100 Hz; tau_check_lane = 0.5 s is 5 / 50 with
// exact counting and 6 at 10 Hz with the JRC float counting.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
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
constexpr double kTolLat = 1e-4;  ///< lateral closed loops: float rounding accumulates over the ticks
#else
constexpr double kTol = 1e-12;
constexpr double kTolLat = 1e-9;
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
    in.objects[0].valid = 1U;
    in.objects[0].rel_x_m = R(34.3);
    in.objects[0].rel_y_m = R(0.0);
    in.objects[0].speed_mps = R(10.0);
    in.objects[0].length_m = R(4.3);
    in.objects[0].width_m = R(1.9);
    in.left_lane_free = 1U;
    in.right_lane_free = 1U;
    return in;
}

/// Same target speed as the ego (du = 0, so CFS-LC = 0) and a 10 m gap:
///   PFS: d' = 8; U = 20*0.75 + 400/12 - 400/14 = 19.76 > 8 -> PFS = 1.
Perception braking_only_perception() {
    Perception in = critical_perception();
    in.ego_speed_mps = R(20.0);
    in.objects[0].speed_mps = R(20.0);
    in.objects[0].rel_x_m = R(14.3);
    return in;
}

/// The step lateral command (lat_jerk_limited = 0): a_y is eq. 6's / eq. 8's value as it is, which
/// these timelines check; the jerk-limited command (the default) has its own section at the end.
fsmh::Setup prepared(real_t dt_s, fsmh::DelayCounting lane_counting = fsmh::DelayCounting::exact) {
    fsmh::Params p{};
    p.dt_s = dt_s;
    p.lane_check_counting = lane_counting;
    p.lat_jerk_limited = 0U;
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
    in.objects[0].rel_x_m = static_cast<real_t>((S + U) / 2.0 + 2.0 + 4.3);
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
    safe.objects[0].rel_x_m = R(-50.0);  // target behind: JRC early-out, safe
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
    in.objects[0].rel_y_m = R(1.0);  // target to the left, overlapping laterally: escape right
    Command c{};
    for (int k = 0; k < 13; ++k) {
        c = fsmh::fsm_h::step(s, in, st);
    }
    in.objects[0].rel_y_m = R(-0.1);  // the cut-in overshoots: the side must not flip
    c = fsmh::fsm_h::step(s, in, st);
    CHECK(c.phase == Phase::evasive);
    CHECK(c.why.escape_sign == -1);
    CHECK(c.ay_mps2 == Approx(-5.0).margin(kTol));
}

TEST_CASE("FSM-H takes the other side when only it is free", "[timeline][fsm_h][traffic]") {
    // docs/models.md "Escape feasibility": a centred target's escape side is left; with the left
    // lane not free and the right lane free, the manoeuvre goes right. CFS-LC = 1 (gap 30 m, du 20:
    // S = 20*0.75 + 20*t_reach > 30) gives eq. 8's a_y = 1*(5-3) + 3 = 5 m/s^2 to the right.
    const fsmh::Setup s = prepared(R(0.1));
    Perception in = critical_perception();
    in.left_lane_free = 0U;
    const Run r = run<fsmh::fsm_h::State>(s, in, 20, fsmh::fsm_h::step);
    CHECK(r.cmds[12].phase == Phase::lane_check);
    CHECK(r.cmds[12].why.escape_sign == 1);  // latched left at the trigger
    CHECK(r.cmds[12].why.escape_blocked == 1U);
    CHECK(r.cmds[13].phase == Phase::evasive);
    CHECK(r.cmds[13].why.escape_sign == -1);
    CHECK(r.cmds[13].why.escape_blocked == 0U);
    CHECK(r.cmds[13].ax_mps2 == Approx(0.0).margin(kTol));
    CHECK(r.cmds[13].ay_mps2 == Approx(-5.0).margin(kTol));
}

TEST_CASE("FSM-H with no side free brakes like the FSM, escalating with CFS up to b_max", "[timeline][fsm_h][traffic]") {
    // Both adjacent lanes not free. Gap 30 m, ego 30 m/s, target 10 m/s, a_e = 0 (open loop):
    //   PFS: d' = 28 < U = 22.5 + 900/12 - 100/14 = 90.36 -> 1; lane check brakes at -PFS b_comf = -4.
    //   CFS: a_f = 0, u1 = 30 > 10, U = 20*0.75 + 400/12 = 48.33 > 30 -> 1.
    //   eq. 3: b = 1*(6 - 4) + 4 = 6, the JRC ramp from the lane check's 4 m/s^2: min(4 + 1.265, 7.59, 6)
    //   = 5.265, then min(6.53, 7.59, 6) = 6, and 6 from then on.
    const fsmh::Setup s = prepared(R(0.1));
    Perception in = critical_perception();
    in.left_lane_free = 0U;
    in.right_lane_free = 0U;
    const Run r = run<fsmh::fsm_h::State>(s, in, 20, fsmh::fsm_h::step);
    CHECK(run_length(r, 0, Phase::perceiving) == 8);
    CHECK(run_length(r, 8, Phase::lane_check) == 5);
    CHECK(r.cmds[12].ax_mps2 == Approx(-4.0).margin(kTol));
    CHECK(r.cmds[13].phase == Phase::braking);
    CHECK(r.cmds[13].why.escape_blocked == 1U);
    CHECK(r.cmds[13].why.cfs.value == Approx(1.0).margin(kTol));
    CHECK(r.cmds[13].why.cfs_object == 0U);
    CHECK(r.cmds[13].why.brake_demand_mps2 == Approx(6.0).margin(kTol));
    CHECK(r.cmds[13].ax_mps2 == Approx(-5.265).margin(kTol));
    CHECK(r.cmds[14].ax_mps2 == Approx(-6.0).margin(kTol));
    for (std::size_t k = 13; k < 20; ++k) {
        CHECK(r.cmds[k].ay_mps2 == Approx(0.0).margin(kTol));
        CHECK(r.cmds[k].phase == Phase::braking);
    }
    CHECK(r.cmds[19].ax_mps2 == Approx(-6.0).margin(kTol));
}

TEST_CASE("FSM-LC with no side free waits: no lateral command, no braking", "[timeline][fsm_lc][traffic]") {
    const fsmh::Setup s = prepared(R(0.1));
    Perception in = critical_perception();
    in.left_lane_free = 0U;
    in.right_lane_free = 0U;
    const Run r = run<fsmh::fsm_lc::State>(s, in, 20, fsmh::fsm_lc::step);
    for (std::size_t k = 13; k < 20; ++k) {
        CHECK(r.cmds[k].phase == Phase::nominal);
        CHECK(r.cmds[k].ay_mps2 == Approx(0.0).margin(kTol));
        CHECK(r.cmds[k].ax_mps2 == Approx(0.0).margin(kTol));
        CHECK(r.cmds[k].why.escape_blocked == 1U);
    }
}

// ------------------------------------------------ the lateral completion --
//
// A closed loop with the simulator's lateral integration (v <- v + a_y dt, then
// y <- y + v dt): ego at 30 m/s, a target at 10 m/s centred in the ego lane (world
// y = 0) with a fixed bumper gap, nothing else moving. dt = 0.1 s, tau 8 ticks, lane
// check 5: the first evasive tick is 13. Escape to the left (centred target).
//
// Gap 20 m keeps CFS-LC's positive branch at 1 during the escape (du = 20; the unsafe
// side U = 20*0.75 + 20*t_ev(D_rem, v) stays above 20: at the last escape tick, v = 2.5,
// D_rem = 1.45, t_ev = 0.498 s, U = 24.95), so the escape is a_y = +5 for 6 ticks:
// v = 0.5 .. 3.0, y = 0.05, 0.15, 0.30, 0.50, 0.75, 1.05.
// Tick 18 (v 2.5, D_rem 1.45): comfortable stop 2.5^2/6 + 2.5*3/20 = 1.4167 < 1.45, no completion.
// Tick 19 (v 3.0, D_rem 1.15): stop_comf = 9/6 + 9/20 = 1.95, stop_ev = 9/10 + 15/20 = 1.65 > 1.15:
// completion branch at -1: the completion starts.
namespace {

Perception escape_world(double gap_m, double ego_y_m, double ego_vy_mps) {
    Perception in = critical_perception();
    in.objects[0].rel_x_m = static_cast<real_t>(gap_m + 4.3);
    in.ego_lat_pos_m = static_cast<real_t>(ego_y_m);
    in.ego_lat_speed_mps = static_cast<real_t>(ego_vy_mps);
    in.objects[0].rel_y_m = static_cast<real_t>(-ego_y_m);
    return in;
}

fsmh::Setup prepared_completion(std::uint8_t latched) {
    fsmh::Params p{};
    p.lat_completion_latched = latched;
    p.lat_jerk_limited = 0U;  // the step command's completion (issue 13); the jerk-limited one is below
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(p, s).status == fsmh::Status::ok);
    return s;
}

/// Steps `ticks` ticks of the closed loop from rest; y, v carry the plant's state on.
template <typename State, typename StepFn>
std::vector<Command> run_escape_world(const fsmh::Setup& s, State& st, int ticks, double gap_m, double& y,
                                      double& v, StepFn step_fn) {
    std::vector<Command> cmds;
    for (int k = 0; k < ticks; ++k) {
        const Command c = step_fn(s, escape_world(gap_m, y, v), st);
        cmds.push_back(c);
        v += static_cast<double>(c.ay_mps2) * 0.1;
        y += v * 0.1;
    }
    return cmds;
}

/// Latched completion, hand-derived: from tick 19 the constant b = v^2/(2 D_rem + v dt)
/// = 9/(2.3 + 0.3) = 45/13 = 3.4615 m/s^2 for 8 ticks (v_k = 3 - k*4.5/13, down to
/// 3/13); the ego then is 15/13 m further, at y = 1.05 + 1.153846 = 2.203846, 3.8 mm past
/// dy_clear (<= b dt^2/8, the most a constant b can overshoot); tick 27 has D_rem = 0 and
/// stops with b = v/dt = 30/13 = 2.3077; tick 28 has v_y = 0: the manoeuvre is over,
/// a_y = 0, and the target, laterally clear with nothing closing, is gated: nominal.
template <typename State, typename StepFn>
void check_latched_completion(StepFn step_fn) {
    const fsmh::Setup s = prepared_completion(1U);
    State st{};
    double y = 0.0;
    double v = 0.0;
    const std::vector<Command> c = run_escape_world(s, st, 36, 20.0, y, v, step_fn);
    for (int k = 0; k < 13; ++k) {
        CHECK(c[static_cast<std::size_t>(k)].ay_mps2 == Approx(0.0).margin(kTol));
    }
    for (int k = 13; k < 19; ++k) {
        const Command& e = c[static_cast<std::size_t>(k)];
        CHECK(e.phase == Phase::evasive);
        CHECK(e.why.cfs_lc.value == Approx(1.0).margin(kTol));
        CHECK(e.ay_mps2 == Approx(5.0).margin(kTolLat));
    }
    CHECK(c[19].why.cfs_lc.branch == fsmh::Branch::completion);
    CHECK(c[19].why.cfs_lc.value == Approx(-1.0).margin(kTol));
    for (int k = 19; k < 27; ++k) {
        const Command& e = c[static_cast<std::size_t>(k)];
        CHECK(e.phase == Phase::evasive);
        CHECK(e.why.cfs_lc.branch == fsmh::Branch::completion);
        CHECK(e.ay_mps2 == Approx(-45.0 / 13.0).margin(kTolLat));
    }
    CHECK(c[27].phase == Phase::evasive);
    CHECK(c[27].why.lat_remaining_m == Approx(0.0).margin(kTol));
    CHECK(c[27].ay_mps2 == Approx(-30.0 / 13.0).margin(kTolLat));
    for (std::size_t k = 28; k < c.size(); ++k) {
        CHECK(c[k].phase == Phase::nominal);
        CHECK(c[k].ay_mps2 == Approx(0.0).margin(kTol));
    }
    CHECK(y == Approx(2.2 + 0.05 / 13.0).margin(kTolLat));  // 2.203846: at dy_clear, 3.8 mm past it
    CHECK(v == Approx(0.0).margin(kTolLat));
    // One reversal of a_y in the whole manoeuvre.
    int changes = 0;
    int last = 0;
    for (const Command& e : c) {
        const int sign = (e.ay_mps2 > R(0.0)) ? 1 : ((e.ay_mps2 < R(0.0)) ? -1 : 0);
        changes += ((sign != 0) && (last != 0) && (sign != last)) ? 1 : 0;
        last = (sign != 0) ? sign : last;
    }
    CHECK(changes == 1);
}

}  // namespace

TEST_CASE("FSM-H latched completion: +5 x6, -45/13 x8, -30/13, then 0 at the clearance target",
          "[timeline][fsm_h][completion]") {
    check_latched_completion<fsmh::fsm_h::State>(fsmh::fsm_h::step);
}

TEST_CASE("FSM-LC latched completion: +5 x6, -45/13 x8, -30/13, then 0 at the clearance target",
          "[timeline][fsm_lc][completion]") {
    check_latched_completion<fsmh::fsm_lc::State>(fsmh::fsm_lc::step);
}

TEST_CASE("FSM-H re-evaluated completion (lat_completion_latched = 0): eq. 6 each tick, the escape re-fires",
          "[timeline][fsm_h][completion]") {
    // Same world. Tick 19 completion at -1: a_y = -5. Ticks 20-22 (v 2.5, 2.0, 1.5;
    // D_rem 0.9, 0.7, 0.55) stay below the evasive stopping distance (1.25, 0.9, 0.581):
    // -5 each. Tick 23: v = 1.0, y = 1.75, D_rem = 0.45 > stop_comf(1.0) = 1/6 + 0.15 =
    // 0.3167: completion 0, so the positive branch is back: t_ev(0.45, 1.0) = 0.367 s,
    // U = 15 + 7.35 = 22.35 > 20: CFS-LC = 1, a_y = +5 again. Tick 24: v = 1.5, D_rem = 0.30
    // < 0.581: completion -1, a_y = -5. Three sign changes by tick 24.
    const fsmh::Setup s = prepared_completion(0U);
    fsmh::fsm_h::State st{};
    double y = 0.0;
    double v = 0.0;
    const std::vector<Command> c = run_escape_world(s, st, 25, 20.0, y, v, fsmh::fsm_h::step);
    const double expected[] = {5, 5, 5, 5, 5, 5, -5, -5, -5, -5, 5, -5};
    for (std::size_t k = 0; k < 12; ++k) {
        CHECK(c[13 + k].phase == Phase::evasive);
        CHECK(c[13 + k].ay_mps2 == Approx(expected[k]).margin(kTolLat));
    }
    CHECK(c[23].why.cfs_lc.branch == fsmh::Branch::unsafe);
    CHECK(c[23].why.cfs_lc.value == Approx(1.0).margin(kTol));
}

TEST_CASE("Latched completion: a positive CFS-LC does not restart the escape; the deceleration aims at dy_clear",
          "[timeline][fsm_h][completion]") {
    // Escape until the completion has started (tick 19), then show the controller the
    // state where the re-evaluated rule re-fired (tick 23 above): v = 1.0, D_rem = 0.45,
    // the gap down to 5.9 m (CFS-LC's positive branch 1: S = 15 + 20*0.368 = 22.4 > 5.9).
    for (const std::uint8_t latched : {std::uint8_t{1U}, std::uint8_t{0U}}) {
        const fsmh::Setup s = prepared_completion(latched);
        fsmh::fsm_h::State st{};
        double y = 0.0;
        double v = 0.0;
        const std::vector<Command> c = run_escape_world(s, st, 20, 20.0, y, v, fsmh::fsm_h::step);
        REQUIRE(c[19].why.cfs_lc.branch == fsmh::Branch::completion);
        SECTION(latched != 0U ? "latched" : "re-evaluated") {
            const Command e = fsmh::fsm_h::step(s, escape_world(5.9, 1.75, 1.0), st);
            CHECK(e.phase == Phase::evasive);
            if (latched != 0U) {
                // b = 1/(0.9 + 0.1) = 1.0: completion, reported as such (the stop is comfortable: value 0).
                CHECK(e.why.cfs_lc.branch == fsmh::Branch::completion);
                CHECK(e.why.cfs_lc.value == Approx(0.0).margin(kTol));
                CHECK(e.ay_mps2 == Approx(-1.0).margin(kTolLat));
            } else {
                CHECK(e.why.cfs_lc.value == Approx(1.0).margin(kTol));
                CHECK(e.ay_mps2 == Approx(5.0).margin(kTolLat));
            }
        }
    }
}

TEST_CASE("Latched completion past the target: at most a_y_evasive, at most v/dt", "[timeline][fsm_lc][completion]") {
    const fsmh::Setup s = prepared_completion(1U);
    fsmh::fsm_lc::State st{};
    double y = 0.0;
    double v = 0.0;
    (void)run_escape_world(s, st, 20, 20.0, y, v, fsmh::fsm_lc::step);  // completing from tick 19
    // v = 3.0 at y = 2.3 (D_rem = 0): b = min(9/0.3 = 30, a_y_evasive = 5) = 5.
    Command e = fsmh::fsm_lc::step(s, escape_world(20.0, 2.3, 3.0), st);
    CHECK(e.why.lat_remaining_m == Approx(0.0).margin(kTol));
    CHECK(e.ay_mps2 == Approx(-5.0).margin(kTolLat));
    // v = 0.2 at y = 2.3: b = min(0.04/0.02 = 2, 5, v/dt = 2) = 2: v_y reaches 0, not beyond.
    e = fsmh::fsm_lc::step(s, escape_world(20.0, 2.3, 0.2), st);
    CHECK(e.ay_mps2 == Approx(-2.0).margin(kTolLat));
    // v = 0.001 = lat_stop_speed_mps: the manoeuvre is over, no command, nominal.
    e = fsmh::fsm_lc::step(s, escape_world(20.0, 2.3, 0.001), st);
    CHECK(e.phase == Phase::nominal);
    CHECK(e.ay_mps2 == Approx(0.0).margin(kTol));
}

TEST_CASE("Latched completion: a manoeuvre starts only when D_rem > lat_stop_speed_mps * dt = 1e-4 m",
          "[timeline][fsm_h][fsm_lc][completion]") {
    // Ego at rest laterally at y = 2.2 - delta, a target 10 m ahead (gap 10 < du*tau = 15:
    // CFS-LC's positive branch 1 for any small D_rem) centred in the ego lane and
    // moving towards the ego at 1 m/s (lateral gap 0.3 - delta, 0.3 s to close < pass
    // time 18.6/20 + 0.1 = 1.03 s: not gated). After the 13 delay ticks:
    //   delta = 1.1e-4 > 1e-4: a manoeuvre starts (a_y = +5);
    //   delta = 0.9e-4: the target counts as reached: FSM-H brakes (PFS = 1: -4), FSM-LC waits;
    //   re-evaluated completion: the 1e-4 rule does not apply, the escape starts.
    auto perception = [](double delta) {
        Perception in = critical_perception();
        in.objects[0].rel_x_m = R(14.3);
        in.ego_lat_pos_m = static_cast<real_t>(2.2 - delta);
        in.objects[0].rel_y_m = static_cast<real_t>(-(2.2 - delta));
        in.objects[0].lat_speed_mps = R(1.0);
        return in;
    };
    struct Expect {
        double delta;
        std::uint8_t latched;
        bool steers;
    };
    for (const Expect x : {Expect{1.1e-4, 1U, true}, Expect{0.9e-4, 1U, false}, Expect{0.9e-4, 0U, true}}) {
        const fsmh::Setup s = prepared_completion(x.latched);
        const Run h = run<fsmh::fsm_h::State>(s, perception(x.delta), 14, fsmh::fsm_h::step);
        const Run lc = run<fsmh::fsm_lc::State>(s, perception(x.delta), 14, fsmh::fsm_lc::step);
        CHECK(h.cmds[13].why.cfs_lc.value == Approx(1.0).margin(kTol));
        if (x.steers) {
            CHECK(h.cmds[13].phase == Phase::evasive);
            CHECK(h.cmds[13].ay_mps2 == Approx(5.0).margin(kTolLat));
            CHECK(lc.cmds[13].phase == Phase::evasive);
            CHECK(lc.cmds[13].ay_mps2 == Approx(5.0).margin(kTolLat));
        } else {
            CHECK(h.cmds[13].phase == Phase::braking);
            CHECK(h.cmds[13].ax_mps2 == Approx(-4.0).margin(kTol));
            CHECK(h.cmds[13].ay_mps2 == Approx(0.0).margin(kTol));
            CHECK(lc.cmds[13].phase == Phase::nominal);
            CHECK(lc.cmds[13].ay_mps2 == Approx(0.0).margin(kTol));
        }
    }
}

// ============================================== jerk-limited lateral command ==
//
// Params::lat_jerk_limited = 1 (docs/models.md "Jerk-limited lateral command"): each tick's a_y
// is the mean over the tick of a lateral acceleration profile with |jerk| <= J_y = 10 m/s^3, so it
// changes by at most J_y dt = 1 m/s^2 per tick, and the completion is the jerk-limited stop that
// ends with v_y and a_y 0 together at dy_clear under the tick-by-tick integration
// (v <- v + a_y dt, then y <- y + v dt).
namespace {

fsmh::Setup prepared_jerk_limited() {
    fsmh::Params p{};
    REQUIRE(p.lat_jerk_limited == 1U);  // the library's default
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(p, s).status == fsmh::Status::ok);
    return s;
}

int reversals(const std::vector<Command>& c) {
    int changes = 0;
    int last = 0;
    for (const Command& e : c) {
        const int sign = (e.ay_mps2 > R(0.0)) ? 1 : ((e.ay_mps2 < R(0.0)) ? -1 : 0);
        changes += ((sign != 0) && (last != 0) && (sign != last)) ? 1 : 0;
        last = (sign != 0) ? sign : last;
    }
    return changes;
}

double largest_change(const std::vector<Command>& c) {
    double most = 0.0;
    for (std::size_t k = 1; k < c.size(); ++k) {
        most = std::max(most, std::fabs(static_cast<double>(c[k].ay_mps2) - static_cast<double>(c[k - 1].ay_mps2)));
    }
    return most;
}

/// The escape world of the latched-completion tests (gap 20 m, CFS-LC's positive branch 1, eq. 6's
/// demand +5): the same trigger and delays (13 ticks of a_y = 0), then the escape ramps a_y from 0 at
/// J_y: the tick means of a(t) = J t are J dt (k + 1/2) = 0.5, 1.5, 2.5 (the comfortable stop from the
/// end of tick 15, v = 0.45 m/s, a = 3 m/s^2, is about 0.2 m: far short of the 2.2 m).
template <typename State, typename StepFn>
void check_jerk_limited_completion(StepFn step_fn) {
    const fsmh::Setup s = prepared_jerk_limited();
    State st{};
    double y = 0.0;
    double v = 0.0;
    const std::vector<Command> c = run_escape_world(s, st, 60, 20.0, y, v, step_fn);
    for (int k = 0; k < 13; ++k) {
        CHECK(c[static_cast<std::size_t>(k)].ay_mps2 == Approx(0.0).margin(kTol));
    }
    for (int k = 0; k < 3; ++k) {
        const Command& e = c[static_cast<std::size_t>(13 + k)];
        CHECK(e.phase == Phase::evasive);
        CHECK(e.why.cfs_lc.value == Approx(1.0).margin(kTol));
        CHECK(e.ay_mps2 == Approx(k + 0.5).margin(kTolLat));
    }
    CHECK(largest_change(c) <= 1.0 * (1.0 + 1e-6));
    CHECK(reversals(c) == 1);
    // It ends: v_y and a_y 0 together at dy_clear, then nominal with no command to the end.
    std::size_t last_evasive = 0;
    for (std::size_t k = 0; k < c.size(); ++k) {
        last_evasive = (c[k].phase == Phase::evasive) ? k : last_evasive;
    }
    REQUIRE(last_evasive > 16U);
    REQUIRE(last_evasive + 5U < c.size());
    for (std::size_t k = last_evasive + 1U; k < c.size(); ++k) {
        CHECK(c[k].phase == Phase::nominal);
        CHECK(c[k].ay_mps2 == Approx(0.0).margin(kTol));
    }
    CHECK(y == Approx(2.2).margin(kTolLat));
    CHECK(v == Approx(0.0).margin(kTolLat));
    CHECK(st.lat_accel_mps2 == Approx(0.0).margin(kTol));
}

}  // namespace

TEST_CASE("FSM-H jerk-limited command: a_y ramps at J_y, one reversal, v_y and a_y 0 together at dy_clear",
          "[timeline][fsm_h][completion][jerk]") {
    check_jerk_limited_completion<fsmh::fsm_h::State>(fsmh::fsm_h::step);
}

TEST_CASE("FSM-LC jerk-limited command: a_y ramps at J_y, one reversal, v_y and a_y 0 together at dy_clear",
          "[timeline][fsm_lc][completion][jerk]") {
    check_jerk_limited_completion<fsmh::fsm_lc::State>(fsmh::fsm_lc::step);
}

TEST_CASE("Jerk-limited command: a perception that leaves the plan moves the plan, not the jerk limit",
          "[timeline][fsm_lc][completion][jerk]") {
    // The same escape; during the completion the plant's lateral speed jumps by +0.5 m/s (a gust,
    // or a perception error). The stop is re-planned from what is perceived: the command still
    // changes by at most J_y dt per tick, never reverses its sign a second time, and the
    // manoeuvre still ends with v_y and a_y 0 (past dy_clear: the extra speed may need more room
    // than the plateau a_y_evasive leaves).
    const fsmh::Setup s = prepared_jerk_limited();
    fsmh::fsm_lc::State st{};
    double y = 0.0;
    double v = 0.0;
    std::vector<Command> c;
    bool jumped = false;
    for (int k = 0; k < 80; ++k) {
        const Command e = fsmh::fsm_lc::step(s, escape_world(20.0, y, v), st);
        if (!jumped && (e.ay_mps2 < R(0.0))) {
            v += 0.5;  // in the completion: the jump
            jumped = true;
        }
        c.push_back(e);
        v += static_cast<double>(e.ay_mps2) * 0.1;
        y += v * 0.1;
    }
    REQUIRE(jumped);
    CHECK(largest_change(c) <= 1.0 * (1.0 + 1e-6));
    CHECK(reversals(c) == 1);
    CHECK(c.back().phase == Phase::nominal);
    CHECK(v == Approx(0.0).margin(kTolLat));
    CHECK(y > 2.2);
    CHECK(st.lat_accel_mps2 == Approx(0.0).margin(kTol));
}
