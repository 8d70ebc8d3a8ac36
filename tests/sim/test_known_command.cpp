// fsmh tests — the fast path's own computation of the FSM's braking commands
// (sim_host/include/fsmh_sim/known_command.hpp) against fsm::step, bit for bit, over long random
// closed-loop input streams (issue 15: a sweep-oriented step must return the same ax, ay, phase and
// fault bits). Two FSM states are fed the same stream: one only by fsm::step, the other by
// fsm_braking_command wherever it answers and by fsm::step elsewhere. At every tick the commands'
// ax, ay, phase, faults and the two metrics the sweep reads (why.pfs.value, why.cfs.value) must
// have the same bits, and the states the same bytes; where both were stepped, the whole commands.
#include <catch2/catch.hpp>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"
#include "fsmh_sim/known_command.hpp"
#include "fsmh_test_inputs.hpp"
#include "fsmh_test_thin.hpp"

namespace known_command_test {  // named: test_sim is a unity build

using fsmh::Command;
using fsmh::Perception;
using fsmh::real_t;
using fsmh_sim::fsm_braking_command;

fsmh::Setup prepared(const fsmh::Params& p) {
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(p, s).status == fsmh::Status::ok);
    return s;
}

bool same_bits(real_t a, real_t b) { return std::memcmp(&a, &b, sizeof(real_t)) == 0; }

struct Tally {
    std::size_t ticks = 0;
    std::size_t known = 0;          // answered by fsm_braking_command
    std::size_t known_braking = 0;  // ... with phase braking
    std::size_t known_nominal = 0;  // ... safe past tau: nominal, a_x = 0
    std::size_t known_ramp = 0;     // ... braking below the demand (the ramp limited it)
    std::size_t known_cfs = 0;      // ... with CFS > 0 (eq. 3's CFS branch)
    std::size_t refused_extra_object = 0;  // a second valid object: left to the controller
    std::size_t mismatches = 0;
};

/// One stream of `ticks` ticks; every 13th tick (of a cycle of 97) gets a second valid object in
/// slot 3, so that the one-object rule is exercised (the function must refuse those ticks).
Tally run_stream(const fsmh::Setup& setup, std::uint64_t seed, std::size_t ticks,
                 const fsmh_test::InputStream::Config& cfg) {
    fsmh_test::InputStream stream(seed, cfg);
    fsmh::fsm::State reference{};
    fsmh::fsm::State fast{};
    fsmh::fsm::reset(reference);
    fsmh::fsm::reset(fast);
    // One Command for the whole stream, as the sweep keeps one: the fields the function writes are
    // spoiled before each call (so that one it failed to write shows), the others stay zero.
    Command known{};
    Tally t;
    for (std::size_t k = 0; k < ticks; ++k) {
        Perception in = stream.next();
        const bool extra_object = ((k % 97U) % 13U == 5U) && (in.objects[0].valid == 1U);
        if (extra_object) {
            in.objects[3] = in.objects[0];
            in.objects[3].rel_x_m = in.objects[0].rel_x_m + fsmh::R(7.5);
        }
        const Command expected = fsmh::fsm::step(setup, in, reference);
        known.ax_mps2 = std::numeric_limits<real_t>::quiet_NaN();
        known.phase = fsmh::Phase::fault;
        known.why.pfs.value = std::numeric_limits<real_t>::quiet_NaN();
        known.why.cfs.value = std::numeric_limits<real_t>::quiet_NaN();
        const fsmh::fsm::State before = fast;
        bool ok = true;
        if (fsm_braking_command(setup, in, fast, known)) {
            ++t.known;
            ok = !extra_object && same_bits(known.ax_mps2, expected.ax_mps2) &&
                 same_bits(known.ay_mps2, expected.ay_mps2) && (known.phase == expected.phase) &&
                 (known.faults == expected.faults) && same_bits(known.why.pfs.value, expected.why.pfs.value) &&
                 same_bits(known.why.cfs.value, expected.why.cfs.value) &&
                 same_bits(known.why.lat_remaining_m, expected.why.lat_remaining_m) &&
                 (known.why.rule.large_ttc == expected.why.rule.large_ttc);
            if (known.phase == fsmh::Phase::braking) {
                ++t.known_braking;
                if (expected.why.brake_demand_mps2 > -known.ax_mps2) {
                    ++t.known_ramp;
                }
                if (known.why.cfs.value > fsmh::R(0.0)) {
                    ++t.known_cfs;
                }
            } else {
                ++t.known_nominal;
            }
        } else {
            // Refused: nothing may have changed, and the controller answers.
            ok = (std::memcmp(&before, &fast, sizeof fast) == 0);
            const Command stepped = fsmh::fsm::step(setup, in, fast);
            ok = ok && (std::memcmp(&stepped, &expected, sizeof stepped) == 0);
            if (extra_object) {
                ++t.refused_extra_object;
            }
        }
        ok = ok && (std::memcmp(&reference, &fast, sizeof fast) == 0);
        if (!ok) {
            ++t.mismatches;
            if (t.mismatches <= 3U) {
                UNSCOPED_INFO("seed " << seed << " tick " << k << ": ax " << static_cast<double>(known.ax_mps2)
                                      << " vs " << static_cast<double>(expected.ax_mps2) << ", phase "
                                      << static_cast<int>(known.phase) << " vs " << static_cast<int>(expected.phase));
            }
        }
        stream.feedback(expected);
        ++t.ticks;
    }
    return t;
}

}  // namespace known_command_test

using namespace known_command_test;

TEST_CASE("the fast path's FSM braking command equals fsm::step bit for bit over long random streams",
          "[known]") {
    struct Set {
        std::string name;
        fsmh::Params params;
    };
    std::vector<Set> sets;
    sets.push_back({"paper", fsmh::params_paper()});
    sets.push_back({"jrc", fsmh::params_jrc()});
    fsmh::Params immediate = fsmh::params_paper();
    immediate.tau_s = fsmh::R(0.0);  // tau_ticks 0: every tick is past the reaction time
    sets.push_back({"paper, tau 0", immediate});
    // The jrc set's eq. 3 maximum (6 m/s^2) is below its cap; here the cap is below the paper set's
    // (0.774 g) and the ramp reaches it within one tick.
    fsmh::Params low_cap = fsmh::params_paper();
    low_cap.decel_cap_mps2 = fsmh::R(5.0);
    low_cap.decel_rise_limit_mps3 = fsmh::R(200.0);
    sets.push_back({"paper, cap 5 m/s^2, fast ramp", low_cap});

    const std::size_t ticks = 60000U / fsmh_test::thinning();
    fsmh_test::InputStream::Config clean;
    clean.fault_permille = 0U;
    fsmh_test::InputStream::Config faulty;
    faulty.fault_permille = 150U;
    for (const Set& set : sets) {
        const fsmh::Setup setup = prepared(set.params);
        for (std::uint64_t seed = 1U; seed <= 3U; ++seed) {
            const bool with_faults = (seed == 3U);
            const Tally t = run_stream(setup, seed * 7919U, ticks, with_faults ? faulty : clean);
            INFO(set.name << ", seed " << seed << ": " << t.known << " of " << t.ticks << " ticks known ("
                          << t.known_braking << " braking, " << t.known_ramp << " on the ramp, " << t.known_cfs
                          << " with CFS, " << t.known_nominal << " nominal), " << t.refused_extra_object
                          << " refused for a second object");
            CHECK(t.mismatches == 0U);
            // The function is exercised: it answers for a good share of the stream, in each branch, and
            // refuses every tick with a second object.
            CHECK(t.known * 10U >= t.ticks);
            CHECK(t.known_braking * 50U >= t.ticks);
            CHECK(t.known_nominal > 0U);
            CHECK(t.known_ramp > 0U);
            CHECK(t.known_cfs > 0U);
            CHECK(t.refused_extra_object > 0U);
        }
    }
}

TEST_CASE("the fast path's FSM braking command refuses what the controller must decide", "[known]") {
    const fsmh::Setup setup = prepared(fsmh::params_paper());
    // A slower car 12 m ahead in the ego's lane: PFS 1 at 25 m/s (hand check: the unsafe distance
    // 25 tau + 25^2 / (2 b_max) - 20^2 / (2 b_lead) is far above 12 m for the paper set).
    Perception in = fsmh_test::cut_in_perception(25.0, 20.0, 12.0 + 4.3, 0.0, 0.0);
    fsmh::fsm::State state{};
    fsmh::fsm::reset(state);
    Command out{};
    // Before the reaction time has elapsed: the controller counts the unsafe ticks.
    REQUIRE(setup.tau_ticks > 0);
    CHECK_FALSE(fsm_braking_command(setup, in, state, out));
    state.unsafe_ticks = setup.tau_ticks;
    state.reacted = 1U;
    const fsmh::fsm::State past_tau = state;
    fsmh::fsm::State reference = state;
    REQUIRE(fsm_braking_command(setup, in, state, out));
    const Command expected = fsmh::fsm::step(setup, in, reference);
    CHECK(out.phase == fsmh::Phase::braking);
    CHECK(same_bits(out.ax_mps2, expected.ax_mps2));
    CHECK(same_bits(out.ax_mps2, -setup.decel_rise_per_tick_mps2));  // the ramp's first step from 0
    CHECK(std::memcmp(&state, &reference, sizeof state) == 0);
    // Each input the library would reject, and a second object, an invalid Setup: refused, unchanged.
    std::vector<Perception> bad(12, in);
    bad[0].ego_speed_mps = fsmh::R(-0.5);
    bad[1].ego_accel_mps2 = std::numeric_limits<real_t>::quiet_NaN();
    bad[2].objects[0].rel_x_m = fsmh::R(2000.0);
    bad[3].objects[0].width_m = fsmh::R(0.0);
    bad[4].objects[0].valid = 2U;
    bad[5].left_lane_free = 7U;
    bad[6].objects[1] = in.objects[0];
    bad[7].objects[0].valid = 0U;  // no object: the controller's own no-target answer
    bad[8].objects[0].width_m = fsmh::R(5.5);  // above the 5 m range
    bad[9].objects[0].width_m = std::numeric_limits<real_t>::quiet_NaN();
    bad[10].objects[0].length_m = fsmh::R(0.0);
    bad[11].objects[0].length_m = fsmh::R(31.0);  // above the 30 m range
    for (std::size_t k = 0; k < bad.size(); ++k) {
        INFO("bad input " << k);
        state = past_tau;
        CHECK_FALSE(fsm_braking_command(setup, bad[k], state, out));
        CHECK(std::memcmp(&state, &past_tau, sizeof state) == 0);
    }
    fsmh::Setup invalid = setup;
    invalid.valid = 0U;
    state = past_tau;
    CHECK_FALSE(fsm_braking_command(invalid, in, state, out));
}
