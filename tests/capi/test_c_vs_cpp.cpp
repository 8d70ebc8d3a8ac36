// The C ABI against the C++ API it adapts: for every model, the same perceptions stepped through
// fsmh_controller_step (libfsmh_c.a, its own copy of lib/) and through fsmh::step give the same
// command, field by field, tick after tick; the parameter structs carry every field both ways.
// (This file includes fsmh_c.h as C++: the header's static asserts run in C++ too.)
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh_c.h"

namespace {

using fsmh::real_t;

double pick(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

/// Mostly valid perceptions around the ego (targets ahead, beside and behind, cutting in), with
/// an occasional fault (NaN, out of range, a bad flag) so that the fail-safe path is compared too.
fsmh_perception random_perception(std::mt19937_64& rng) {
    fsmh_perception c{};
    c.ego_speed_mps = pick(rng, 0.0, 40.0);
    c.ego_accel_mps2 = pick(rng, -6.0, 2.0);
    c.ego_lat_pos_m = pick(rng, -1.5, 1.5);
    c.ego_lat_speed_mps = pick(rng, -1.0, 1.0);
    const int n = std::uniform_int_distribution<int>(0, 4)(rng);
    for (int k = 0; k < n; ++k) {
        fsmh_object& o = c.objects[std::uniform_int_distribution<int>(0, FSMH_MAX_OBJECTS - 1)(rng)];
        o.valid = 1;
        o.rel_x_m = pick(rng, -30.0, 80.0);
        o.rel_y_m = pick(rng, -5.0, 5.0);
        o.speed_mps = pick(rng, 0.0, 40.0);
        o.lat_speed_mps = pick(rng, -2.0, 2.0);
        o.length_m = pick(rng, 3.5, 12.0);
        o.width_m = pick(rng, 1.6, 2.6);
    }
    c.left_lane_free = std::uniform_int_distribution<int>(0, 3)(rng) != 0 ? 1 : 0;
    c.right_lane_free = std::uniform_int_distribution<int>(0, 3)(rng) != 0 ? 1 : 0;
    switch (std::uniform_int_distribution<int>(0, 40)(rng)) {
        case 0:
            c.ego_speed_mps = std::nan("");
            break;
        case 1:
            c.objects[0].valid = 1;
            c.objects[0].width_m = 7.0;
            break;
        case 2:
            c.right_lane_free = 3;
            break;
        default:
            break;
    }
    return c;
}

/// The C++ perception a C one stands for: each real rounded to the library's scalar, as the
/// adapter converts it (fsmh_c.h: "every real a double whatever scalar the library computes in").
/// Derived afresh from the C perception every tick, so that both sides see the same input even
/// when the scene moves in double (in the float32 build a float kept and moved on its own would
/// round differently from the double it stands for).
fsmh::Perception cpp_of(const fsmh_perception& c) {
    fsmh::Perception q{};
    q.ego_speed_mps = static_cast<real_t>(c.ego_speed_mps);
    q.ego_accel_mps2 = static_cast<real_t>(c.ego_accel_mps2);
    q.ego_lat_pos_m = static_cast<real_t>(c.ego_lat_pos_m);
    q.ego_lat_speed_mps = static_cast<real_t>(c.ego_lat_speed_mps);
    for (std::size_t k = 0; k < fsmh::kMaxObjects; ++k) {
        q.objects[k].rel_x_m = static_cast<real_t>(c.objects[k].rel_x_m);
        q.objects[k].rel_y_m = static_cast<real_t>(c.objects[k].rel_y_m);
        q.objects[k].speed_mps = static_cast<real_t>(c.objects[k].speed_mps);
        q.objects[k].lat_speed_mps = static_cast<real_t>(c.objects[k].lat_speed_mps);
        q.objects[k].length_m = static_cast<real_t>(c.objects[k].length_m);
        q.objects[k].width_m = static_cast<real_t>(c.objects[k].width_m);
        q.objects[k].valid = c.objects[k].valid;
    }
    q.left_lane_free = c.left_lane_free;
    q.right_lane_free = c.right_lane_free;
    return q;
}

/// Same value (NaN equals NaN: the explanation of a faulted tick may hold NaN distances).
bool same(double c_value, real_t cpp_value) {
    const double v = static_cast<double>(cpp_value);
    return (std::isnan(c_value) && std::isnan(v)) || (!(c_value < v) && !(c_value > v));
}

bool same_metric(const fsmh_metric& a, const fsmh::Metric& b) {
    return same(a.value, b.value) && same(a.dist_m, b.dist_m) && same(a.safe_dist_m, b.safe_dist_m) &&
           same(a.unsafe_dist_m, b.unsafe_dist_m) && a.branch == static_cast<std::uint8_t>(b.branch);
}

bool same_command(const fsmh_command& a, const fsmh::Command& b) {
    const fsmh_explanation& w = a.why;
    const fsmh::Explanation& v = b.why;
    return same(a.ax_mps2, b.ax_mps2) && same(a.ay_mps2, b.ay_mps2) && a.faults == b.faults &&
           a.phase == static_cast<std::uint8_t>(b.phase) && same_metric(w.pfs, v.pfs) && same_metric(w.cfs, v.cfs) &&
           same_metric(w.pfs_lc, v.pfs_lc) && same_metric(w.cfs_lc, v.cfs_lc) && same(w.rule.value, v.rule.value) &&
           same(w.rule.threshold, v.rule.threshold) && w.rule.quantity == static_cast<std::uint8_t>(v.rule.quantity) &&
           w.rule.branch == static_cast<std::uint8_t>(v.rule.branch) && w.rule.large_ttc == v.rule.large_ttc &&
           same(w.lat_remaining_m, v.lat_remaining_m) && same(w.lat_stop_comf_m, v.lat_stop_comf_m) &&
           same(w.lat_stop_evasive_m, v.lat_stop_evasive_m) && same(w.brake_demand_mps2, v.brake_demand_mps2) &&
           w.ticks_left == v.ticks_left && w.escape_sign == v.escape_sign && w.escape_blocked == v.escape_blocked &&
           w.overlap == v.overlap && w.reacted == v.reacted && w.pfs_object == v.pfs_object &&
           w.cfs_object == v.cfs_object && w.lat_object == v.lat_object && w.rule_object == v.rule_object &&
           w.blocking_object == v.blocking_object && w.brake_committed == v.brake_committed && a.reserved0 == 0U && a.reserved1 == 0U;
}

struct Block {
    explicit Block() : bytes(fsmh_controller_size() + fsmh_controller_align()) {}
    void* aligned() {
        auto address = reinterpret_cast<std::uintptr_t>(bytes.data());
        const std::uintptr_t a = fsmh_controller_align();
        return bytes.data() + ((a - address % a) % a);
    }
    std::vector<unsigned char> bytes;
};

}  // namespace

TEST_CASE("every model steps exactly as the C++ API, tick after tick", "[capi]") {
    fsmh_params set{};
    REQUIRE(fsmh_params_paper(&set) == FSMH_OK);
    std::mt19937_64 rng(157U);
    int compared = 0;
    int faulted = 0;
    int reacted = 0;
    for (std::uint8_t m = 0; m < FSMH_MODEL_COUNT; ++m) {
        const auto model = static_cast<fsmh::Model>(m);
        fsmh_params p{};
        REQUIRE(fsmh_params_for_model(&set, m, &p) == FSMH_OK);
        Block block;
        fsmh_controller* handle = nullptr;
        REQUIRE(fsmh_controller_init(block.aligned(), fsmh_controller_size(), m, &p, &handle, nullptr) == FSMH_OK);
        fsmh::Setup setup{};
        REQUIRE(fsmh::prepare(fsmh::params_for_model(fsmh::params_paper(), model), setup).status == fsmh::Status::ok);
        fsmh::AnyState state{};
        fsmh::reset(state, model);
        // Episodes of a slowly varying scene (so that delays elapse and reactions happen),
        // each ending with a reset of both.
        for (int episode = 0; episode < 40; ++episode) {
            fsmh_perception scene = random_perception(rng);
            for (int tick = 0; tick < 60; ++tick) {
                fsmh_perception now = scene;
                if (tick % 17 == 16) {
                    now = random_perception(rng);  // a jump, sometimes a fault
                }
                fsmh_command a{};
                REQUIRE(fsmh_controller_step(handle, &now, &a) == FSMH_OK);
                const fsmh::Command b = fsmh::step(setup, cpp_of(now), state);
                if (!same_command(a, b)) {
                    FAIL("model " << fsmh::model_name(model) << " episode " << episode << " tick " << tick
                                  << ": C a_x " << a.ax_mps2 << " phase " << int(a.phase) << ", C++ a_x " << b.ax_mps2
                                  << " phase " << int(b.phase));
                }
                ++compared;
                faulted += (b.phase == fsmh::Phase::fault) ? 1 : 0;
                reacted += (b.phase != fsmh::Phase::fault && b.phase != fsmh::Phase::nominal) ? 1 : 0;
                // the scene closes in: the ego gains on every object by 1 m per tick
                for (fsmh_object& o : scene.objects) {
                    o.rel_x_m -= 1.0;
                }
            }
            REQUIRE(fsmh_controller_reset(handle) == FSMH_OK);
            fsmh::reset(state, model);
        }
    }
    CHECK(compared == 6 * 40 * 60);
    // The comparison covered the fail-safe and the reactions, not only nominal ticks.
    CHECK(faulted > 50);
    CHECK(reacted > 1000);
}

TEST_CASE("every parameter field round-trips between the C and the C++ structs", "[capi]") {
    // Each of the 36 real fields gets a distinct valid value; the controller built from the C
    // struct must report exactly those values back, and its Setup equals the C++ one prepared
    // from the same values (so no field is dropped, swapped or mis-mapped).
    fsmh_params c{};
    REQUIRE(fsmh_params_jrc(&c) == FSMH_OK);
    fsmh::Params cpp = fsmh::params_jrc();
    // Nudge every real field by a distinct small amount inside its range.
    double* reals = &c.dt_s;
    constexpr std::size_t kReals = 36U;
    static_assert(offsetof(fsmh_params, reg157_ttc_margin_s) == (kReals - 1U) * sizeof(double), "36 reals");
    for (std::size_t k = 0; k < kReals; ++k) {
        reals[k] *= 1.0 + 0.001 * static_cast<double>(k + 1U);  // the struct's 36 leading doubles, by layout
    }
    c.escape_side_if_centred = -1;
    c.lat_gate_relative = 1;
    c.fsm_h_brake_rise_limited = 1;
    c.risk_rule = FSMH_RISK_IMMEDIATE;
    c.lane_check_counting = FSMH_COUNTING_JRC_FLOAT;
    const char* bad = nullptr;
    REQUIRE(fsmh_params_check(&c, &bad) == FSMH_OK);
    Block block;
    fsmh_controller* handle = nullptr;
    REQUIRE(fsmh_controller_init(block.aligned(), fsmh_controller_size(), FSMH_MODEL_FSM_H, &c, &handle, &bad) ==
            FSMH_OK);
    fsmh_params back{};
    REQUIRE(fsmh_controller_params(handle, &back) == FSMH_OK);
    CHECK(std::memcmp(&back, &c, sizeof c) == 0);
    // The C++ side: the same values by name.
    cpp.dt_s = static_cast<real_t>(c.dt_s);
    cpp.tau_s = static_cast<real_t>(c.tau_s);
    cpp.tau_check_lane_s = static_cast<real_t>(c.tau_check_lane_s);
    cpp.d_margin_m = static_cast<real_t>(c.d_margin_m);
    cpp.pfs_gap_margin_m = static_cast<real_t>(c.pfs_gap_margin_m);
    cpp.b_comf_mps2 = static_cast<real_t>(c.b_comf_mps2);
    cpp.b_max_mps2 = static_cast<real_t>(c.b_max_mps2);
    cpp.b_lead_max_mps2 = static_cast<real_t>(c.b_lead_max_mps2);
    cpp.fsm_demand_b_max_mps2 = static_cast<real_t>(c.fsm_demand_b_max_mps2);
    cpp.decel_rise_limit_mps3 = static_cast<real_t>(c.decel_rise_limit_mps3);
    cpp.decel_cap_mps2 = static_cast<real_t>(c.decel_cap_mps2);
    cpp.a_y_comf_mps2 = static_cast<real_t>(c.a_y_comf_mps2);
    cpp.a_y_evasive_mps2 = static_cast<real_t>(c.a_y_evasive_mps2);
    cpp.lat_jerk_mps3 = static_cast<real_t>(c.lat_jerk_mps3);
    cpp.lane_width_m = static_cast<real_t>(c.lane_width_m);
    cpp.lat_clearance_m = static_cast<real_t>(c.lat_clearance_m);
    cpp.lat_stop_speed_mps = static_cast<real_t>(c.lat_stop_speed_mps);
    cpp.ego_length_m = static_cast<real_t>(c.ego_length_m);
    cpp.ego_width_m = static_cast<real_t>(c.ego_width_m);
    cpp.gate_time_margin_s = static_cast<real_t>(c.gate_time_margin_s);
    cpp.failsafe_decel_mps2 = static_cast<real_t>(c.failsafe_decel_mps2);
    cpp.corridor_margin_lat_m = static_cast<real_t>(c.corridor_margin_lat_m);
    cpp.corridor_margin_lon_m = static_cast<real_t>(c.corridor_margin_lon_m);
    cpp.cc_reaction_time_s = static_cast<real_t>(c.cc_reaction_time_s);
    cpp.cc_release_decel_mps2 = static_cast<real_t>(c.cc_release_decel_mps2);
    cpp.cc_critical_ttc_s = static_cast<real_t>(c.cc_critical_ttc_s);
    cpp.rss_response_time_s = static_cast<real_t>(c.rss_response_time_s);
    cpp.rss_accel_max_mps2 = static_cast<real_t>(c.rss_accel_max_mps2);
    cpp.rss_brake_min_mps2 = static_cast<real_t>(c.rss_brake_min_mps2);
    cpp.rss_lead_brake_max_mps2 = static_cast<real_t>(c.rss_lead_brake_max_mps2);
    cpp.rss_lat_accel_max_mps2 = static_cast<real_t>(c.rss_lat_accel_max_mps2);
    cpp.rss_lat_margin_m = static_cast<real_t>(c.rss_lat_margin_m);
    cpp.reg157_reaction_time_s = static_cast<real_t>(c.reg157_reaction_time_s);
    cpp.reg157_decel_mps2 = static_cast<real_t>(c.reg157_decel_mps2);
    cpp.reg157_lat_safe_dist_m = static_cast<real_t>(c.reg157_lat_safe_dist_m);
    cpp.reg157_ttc_margin_s = static_cast<real_t>(c.reg157_ttc_margin_s);
    cpp.escape_side_if_centred = -1;
    cpp.lat_gate_relative = 1U;
    cpp.fsm_h_brake_rise_limited = 1U;
    cpp.risk_rule = fsmh::RiskRule::immediate;
    cpp.lane_check_counting = fsmh::DelayCounting::jrc_float;
    fsmh::Setup setup{};
    REQUIRE(fsmh::prepare(cpp, setup).status == fsmh::Status::ok);
    // Equal Setups step equally: run FSM-H through a closing scene on both and compare.
    fsmh::fsm_h::State state{};
    fsmh::fsm_h::reset(state);
    std::mt19937_64 rng(7U);
    for (int episode = 0; episode < 30; ++episode) {
        fsmh_perception scene = random_perception(rng);
        for (int tick = 0; tick < 50; ++tick) {
            fsmh_command a{};
            REQUIRE(fsmh_controller_step(handle, &scene, &a) == FSMH_OK);
            const fsmh::Command b = fsmh::fsm_h::step(setup, cpp_of(scene), state);
            REQUIRE(same_command(a, b));
            for (fsmh_object& o : scene.objects) {
                o.rel_x_m -= 0.8;
            }
        }
        REQUIRE(fsmh_controller_reset(handle) == FSMH_OK);
        fsmh::fsm_h::reset(state);
    }
}
