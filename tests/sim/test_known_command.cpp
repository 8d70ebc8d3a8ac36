// fsmh tests — the fast path's own computation of controller commands
// (sim_host/include/fsmh_sim/known_command.hpp: the FSM's braking, FSM-LC's and FSM-H's steering,
// FSM-H's lane check and reaction stage) against the models' step(), bit for bit, over long random
// closed-loop input streams (issue 15: a sweep-oriented step must return the same ax, ay, phase and
// fault bits), and on hand-set states. Two states of a model are fed the same stream: one only by
// its step(), the other by the fast path's function wherever it answers and by step() elsewhere. At
// every tick the Command fields the sweep reads (same_read_fields) must have the same bits and the
// states the same bytes; where both were stepped, the whole commands.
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
    std::size_t known = 0;          // answered by the fast path's function
    std::size_t known_braking = 0;  // ... with phase braking (FSM)
    std::size_t known_nominal = 0;  // ... safe past tau: nominal, a_x = 0 (FSM)
    std::size_t known_ramp = 0;     // ... braking below the demand (the ramp limited it) (FSM)
    std::size_t known_cfs = 0;      // ... with CFS > 0 (eq. 3's CFS branch) (FSM)
    std::size_t known_evasive = 0;  // ... an FSM-LC completion tick
    std::size_t known_pfs_lc = 0;   // ... with PFS-LC > 0 (FSM-LC)
    std::size_t known_lane_check = 0;  // ... FSM-H checking the lane
    std::size_t refused_extra_object = 0;  // a second valid object: left to the controller
    std::size_t mismatches = 0;
};

/// The fields of a Command that CaseRunner::apply() and the scenarios read, bit for bit.
bool same_read_fields(const Command& a, const Command& b) {
    return same_bits(a.ax_mps2, b.ax_mps2) && same_bits(a.ay_mps2, b.ay_mps2) && (a.phase == b.phase) &&
           (a.faults == b.faults) && same_bits(a.why.pfs.value, b.why.pfs.value) &&
           same_bits(a.why.cfs.value, b.why.cfs.value) && same_bits(a.why.pfs_lc.value, b.why.pfs_lc.value) &&
           same_bits(a.why.cfs_lc.value, b.why.cfs_lc.value) && (a.why.cfs_lc.branch == b.why.cfs_lc.branch) &&
           same_bits(a.why.lat_remaining_m, b.why.lat_remaining_m) && (a.why.rule.large_ttc == b.why.rule.large_ttc);
}

/// Spoils the fields a fast-path function writes, so that one it failed to write shows.
void spoil(Command& c) {
    const real_t nan = std::numeric_limits<real_t>::quiet_NaN();
    c.ax_mps2 = nan;
    c.ay_mps2 = nan;
    c.phase = fsmh::Phase::fault;
    c.why.pfs.value = nan;
    c.why.cfs.value = nan;
    c.why.pfs_lc.value = nan;
    c.why.cfs_lc.value = nan;
    c.why.cfs_lc.branch = fsmh::Branch::no_target;
    c.why.lat_remaining_m = nan;
}

/// One stream of `ticks` ticks through two states of a controller: `reference` stepped by `step`
/// only, `fast` by `known` where it answers (its Command kept for the whole stream, as the sweep
/// keeps one, with the fields the model's function writes spoiled before each call: `spoiled`
/// says which) and by `step` elsewhere. Every 13th tick (of a cycle of 97) gets a second valid
/// object in slot 3, so that the one-object rule is exercised (those ticks must be refused).
template <typename State, typename Step, typename Known>
Tally run_stream(const fsmh::Setup& setup, std::uint64_t seed, std::size_t ticks,
                 const fsmh_test::InputStream::Config& cfg, Step step, Known known_command, void (*spoiled)(Command&)) {
    fsmh_test::InputStream stream(seed, cfg);
    State reference{};
    State fast{};
    Command known{};
    Tally t;
    for (std::size_t k = 0; k < ticks; ++k) {
        Perception in = stream.next();
        const bool extra_object = ((k % 97U) % 13U == 5U) && (in.objects[0].valid == 1U);
        if (extra_object) {
            in.objects[3] = in.objects[0];
            in.objects[3].rel_x_m = in.objects[0].rel_x_m + fsmh::R(7.5);
        }
        const Command expected = step(setup, in, reference);
        spoiled(known);
        const State before = fast;
        bool ok = true;
        if (known_command(setup, in, fast, known)) {
            ++t.known;
            ok = !extra_object && same_read_fields(known, expected);
            if (known.phase == fsmh::Phase::braking) {
                ++t.known_braking;
                t.known_ramp += (expected.why.brake_demand_mps2 > -known.ax_mps2) ? 1U : 0U;
                t.known_cfs += (known.why.cfs.value > fsmh::R(0.0)) ? 1U : 0U;
            } else if (known.phase == fsmh::Phase::evasive) {
                ++t.known_evasive;
                t.known_pfs_lc += (known.why.pfs_lc.value > fsmh::R(0.0)) ? 1U : 0U;
            } else if (known.phase == fsmh::Phase::lane_check) {
                ++t.known_lane_check;
            } else {
                ++t.known_nominal;
            }
        } else {
            // Refused: nothing may have changed, and the controller answers.
            ok = (std::memcmp(&before, &fast, sizeof fast) == 0);
            const Command stepped = step(setup, in, fast);
            ok = ok && (std::memcmp(&stepped, &expected, sizeof stepped) == 0);
            t.refused_extra_object += extra_object ? 1U : 0U;
        }
        ok = ok && (std::memcmp(&reference, &fast, sizeof fast) == 0);
        if (!ok) {
            ++t.mismatches;
            if (t.mismatches <= 3U) {
                UNSCOPED_INFO("seed " << seed << " tick " << k << ": a_x " << static_cast<double>(known.ax_mps2)
                                      << " vs " << static_cast<double>(expected.ax_mps2) << ", a_y "
                                      << static_cast<double>(known.ay_mps2) << " vs "
                                      << static_cast<double>(expected.ay_mps2) << ", phase "
                                      << static_cast<int>(known.phase) << " vs " << static_cast<int>(expected.phase));
            }
        }
        stream.feedback(expected);
        ++t.ticks;
    }
    return t;
}

void spoil_fsm(Command& c) {
    spoil(c);
    // fsm_braking_command writes a_x, the phase and PFS/CFS only: the rest must stay the zeros the
    // FSM's own command has.
    c.ay_mps2 = fsmh::R(0.0);
    c.why.pfs_lc.value = fsmh::R(0.0);
    c.why.cfs_lc.value = fsmh::R(0.0);
    c.why.cfs_lc.branch = fsmh::Branch::not_evaluated;
    c.why.lat_remaining_m = fsmh::R(0.0);
}

void spoil_fsm_lc(Command& c) {
    spoil(c);
    // fsm_lc_evasive_command leaves PFS and CFS (FSM-LC's are not evaluated: zeros).
    c.why.pfs.value = fsmh::R(0.0);
    c.why.cfs.value = fsmh::R(0.0);
}

void spoil_fsm_h(Command& c) {
    spoil(c);
    // fsm_h_evasive_command leaves PFS-LC and CFS (FSM-H evaluates neither: zeros).
    c.why.pfs_lc.value = fsmh::R(0.0);
    c.why.cfs.value = fsmh::R(0.0);
}

Tally run_fsm_stream(const fsmh::Setup& setup, std::uint64_t seed, std::size_t ticks,
                     const fsmh_test::InputStream::Config& cfg) {
    return run_stream<fsmh::fsm::State>(setup, seed, ticks, cfg, fsmh::fsm::step, fsm_braking_command, spoil_fsm);
}

Tally run_fsm_lc_stream(const fsmh::Setup& setup, std::uint64_t seed, std::size_t ticks,
                        const fsmh_test::InputStream::Config& cfg) {
    return run_stream<fsmh::fsm_lc::State>(setup, seed, ticks, cfg, fsmh::fsm_lc::step,
                                           fsmh_sim::fsm_lc_evasive_command, spoil_fsm_lc);
}

Tally run_fsm_h_stream(const fsmh::Setup& setup, std::uint64_t seed, std::size_t ticks,
                       const fsmh_test::InputStream::Config& cfg) {
    // As the sweep calls them: the manoeuvre's command, else the lane check's or the reaction's.
    const auto known = [](const fsmh::Setup& s, const Perception& in, fsmh::fsm_h::State& st, Command& out) {
        return fsmh_sim::fsm_h_evasive_command(s, in, st, out) || fsmh_sim::fsm_h_braking_command(s, in, st, out);
    };
    return run_stream<fsmh::fsm_h::State>(setup, seed, ticks, cfg, fsmh::fsm_h::step, known, spoil_fsm_h);
}

/// A parameter set of a stream test, by name.
struct Set {
    std::string name;
    fsmh::Params params;
};

/// Ticks per stream: 60,000 (fewer where FSMH_TEST_THIN thins the sanitizer build's loops).
std::size_t stream_ticks() { return 60000U / fsmh_test::thinning(); }

fsmh_test::InputStream::Config stream_config(std::uint32_t fault_permille) {
    fsmh_test::InputStream::Config c;
    c.fault_permille = fault_permille;
    return c;
}

/// One tick from state `st` through a fast-path function and through the controller's step(): the
/// function must answer, with the fields apply() reads and the state bit for bit the step's. `st`
/// is left as the function advanced it; the function's command is returned.
template <typename State, typename Known, typename Step>
Command check_against_step(const fsmh::Setup& setup, const Perception& in, State& st, Known known, Step step) {
    State reference = st;
    Command out{};
    REQUIRE(known(setup, in, st, out));
    const Command expected = step(setup, in, reference);
    CHECK(same_read_fields(out, expected));
    CHECK(std::memcmp(&st, &reference, sizeof st) == 0);
    return out;
}

}  // namespace known_command_test

using namespace known_command_test;

TEST_CASE("the fast path's FSM braking command equals fsm::step bit for bit over long random streams",
          "[known]") {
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

    const std::size_t ticks = stream_ticks();
    const fsmh_test::InputStream::Config clean = stream_config(0U);
    const fsmh_test::InputStream::Config faulty = stream_config(150U);
    for (const Set& set : sets) {
        const fsmh::Setup setup = prepared(set.params);
        for (std::uint64_t seed = 1U; seed <= 3U; ++seed) {
            const bool with_faults = (seed == 3U);
            const Tally t = run_fsm_stream(setup, seed * 7919U, ticks, with_faults ? faulty : clean);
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
        // The two halves (run_fsm_braking checks the first once per run): the lane flag and the
        // second object are only_slot_zero()'s refusals, every other input the second half's.
        const bool object_list_bad = (k == 5U) || (k == 6U);
        CHECK(fsmh_sim::only_slot_zero(bad[k]) == !object_list_bad);
        if (!object_list_bad) {
            CHECK_FALSE(fsmh_sim::fsm_braking_command_slot_zero(setup, bad[k], state, out));
            CHECK(std::memcmp(&state, &past_tau, sizeof state) == 0);
        }
    }
    CHECK(fsmh_sim::only_slot_zero(in));
    fsmh::Setup invalid = setup;
    invalid.valid = 0U;
    state = past_tau;
    CHECK_FALSE(fsm_braking_command(invalid, in, state, out));
}

TEST_CASE("the fast path's FSM-LC and FSM-H completion commands equal their step() bit for bit over long random "
          "streams",
          "[known]") {
    std::vector<Set> sets;
    for (const bool paper : {true, false}) {
        // params_for_model changes the delay counting only, which neither function reads.
        fsmh::Params p = fsmh::params_for_model(paper ? fsmh::params_paper() : fsmh::params_jrc(), fsmh::Model::fsm_lc);
        p.lat_completion_latched = 1U;  // the step command's latched completion (the sweep's default)
        p.lat_jerk_limited = 0U;
        sets.push_back({paper ? "paper, step command" : "jrc, step command", p});
    }
    fsmh::Params slow_stop = sets[0].params;
    slow_stop.lat_stop_speed_mps = fsmh::R(0.3);  // the completion ends early: more ticks at its end
    sets.push_back({"paper, step command, lat_stop_speed 0.3 m/s", slow_stop});
    fsmh::Params ramped = sets[1].params;
    ramped.fsm_h_brake_rise_limited = 1U;  // FSM-H's eq. 7 through the JRC ramp
    sets.push_back({"jrc, step command, FSM-H braking ramped", ramped});

    const std::size_t ticks = stream_ticks();
    const fsmh_test::InputStream::Config clean = stream_config(0U);
    const fsmh_test::InputStream::Config faulty = stream_config(150U);
    for (const fsmh::Model model : {fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
        const bool lc = (model == fsmh::Model::fsm_lc);
        const auto run = lc ? run_fsm_lc_stream : run_fsm_h_stream;
        for (const Set& set : sets) {
            const fsmh::Setup setup = prepared(set.params);
            for (std::uint64_t seed = 1U; seed <= 3U; ++seed) {
                const Tally t = run(setup, seed * 6007U, ticks, (seed == 3U) ? faulty : clean);
                INFO(fsmh::model_name(model) << ", " << set.name << ", seed " << seed << ": " << t.known << " of "
                                             << t.ticks << " ticks known (" << t.known_evasive << " evasive, "
                                             << t.known_braking << " braking, " << t.known_lane_check
                                             << " lane check, " << t.known_nominal << " nominal; " << t.known_pfs_lc
                                             << " with PFS-LC > 0), " << t.refused_extra_object
                                             << " refused for a second object");
                CHECK(t.mismatches == 0U);
                CHECK(t.known * 100U >= t.ticks);  // exercised: a few per cent of a closed-loop stream
                CHECK(t.known_evasive > 0U);
                CHECK((t.known_pfs_lc > 0U) == lc);  // FSM-H evaluates no PFS-LC
                CHECK(t.refused_extra_object > 0U);
                if (lc) {
                    CHECK(t.known_evasive == t.known);
                } else {
                    // FSM-H's lane check and reaction stage too: braking, and ticks with nothing to do.
                    CHECK(t.known_braking > 0U);
                    CHECK(t.known_lane_check > 0U);
                    CHECK(t.known_nominal > 0U);
                }
            }
        }
        // The jerk-limited command (its own completion profile) is always left to the controller.
        fsmh::Params jerk = sets[0].params;
        jerk.lat_jerk_limited = 1U;
        const Tally t = run(prepared(jerk), 11U, ticks, clean);
        CHECK(t.mismatches == 0U);
        CHECK(t.known == 0U);
        // Without the latched completion the manoeuvre is the controller's; FSM-H's lane check and
        // reaction stage are still computed (their "something left to clear" needs no latch then).
        fsmh::Params unlatched = sets[0].params;
        unlatched.lat_completion_latched = 0U;
        for (std::uint64_t seed = 21U; seed <= 22U; ++seed) {
            const Tally u = run(prepared(unlatched), seed, ticks, clean);
            INFO(fsmh::model_name(model) << ", completion not latched, seed " << seed << ": " << u.known << " known");
            CHECK(u.mismatches == 0U);
            CHECK(u.known_evasive == (lc ? 0U : u.known_evasive));
            CHECK((u.known_braking > 0U) == !lc);
        }
    }
}

TEST_CASE("the fast path's completion commands by hand: mid-completion from a given state", "[known]") {
    // FSM-LC and FSM-H completing a manoeuvre to the left (escape sign +1): the ego 1.0 m left of its
    // lane centre, moving left at 0.8 m/s, 30 m behind a slower car in the ego's lane. The completion's
    // deceleration (docs/models.md "Completion"): b = v^2 / (2 D_rem + v dt), D_rem = clearance - y,
    // at most a_y_evasive and v/dt; a_y = -b (towards the right).
    fsmh::Params p = fsmh::params_paper();
    p.lat_completion_latched = 1U;
    p.lat_jerk_limited = 0U;
    const fsmh::Setup setup = prepared(p);
    Perception in = fsmh_test::cut_in_perception(25.0, 20.0, 30.0 + 4.3, -1.0, 0.0);
    in.ego_lat_pos_m = fsmh::R(1.0);
    in.ego_lat_speed_mps = fsmh::R(0.8);
    const real_t remaining = p.lat_clearance_m - fsmh::R(1.0);
    REQUIRE(remaining > fsmh::R(0.0));
    const real_t b = (fsmh::R(0.8) * fsmh::R(0.8)) / ((fsmh::R(2.0) * remaining) + (fsmh::R(0.8) * p.dt_s));
    const real_t expected_ay = -fsmh::min_r(fsmh::min_r(b, p.a_y_evasive_mps2), fsmh::R(0.8) / p.dt_s);
    {
        fsmh::fsm_lc::State st{};
        st.stage = 3U;     // reacting
        st.steering = 2U;  // completing
        st.escape_sign = 1;
        st.stage_ticks = 12;
        const Command out = check_against_step(setup, in, st, fsmh_sim::fsm_lc_evasive_command, fsmh::fsm_lc::step);
        CHECK(same_bits(out.ay_mps2, expected_ay));
        CHECK(out.phase == fsmh::Phase::evasive);
        CHECK(st.stage_ticks == 13);
    }
    {
        // FSM-H, with a deceleration and FSM-like braking left in its state: steering clears both.
        fsmh::fsm_h::State st{};
        st.stage = 3U;
        st.steering = 2U;
        st.escape_sign = 1;
        st.decel_mps2 = fsmh::R(3.0);
        st.fsm_like = 1U;
        const Command out = check_against_step(setup, in, st, fsmh_sim::fsm_h_evasive_command, fsmh::fsm_h::step);
        CHECK(same_bits(st.decel_mps2, fsmh::R(0.0)));
        CHECK(st.fsm_like == 0U);
        CHECK(same_bits(out.ay_mps2, expected_ay));
        CHECK(same_bits(out.ax_mps2, fsmh::R(0.0)));
    }
    // At or below the end of the completion (lat_stop_speed_mps) the controller decides.
    in.ego_lat_speed_mps = p.lat_stop_speed_mps;
    fsmh::fsm_lc::State st{};
    st.stage = 3U;
    st.steering = 2U;
    st.escape_sign = 1;
    Command out{};
    CHECK_FALSE(fsmh_sim::fsm_lc_evasive_command(setup, in, st, out));
}

TEST_CASE("the fast path's FSM-LC steering command by hand: under way, and at the clearance at rest", "[known]") {
    fsmh::Params p = fsmh::params_paper();
    p.lat_completion_latched = 1U;
    p.lat_jerk_limited = 0U;
    const fsmh::Setup setup = prepared(p);
    // Under way to the left (escape sign +1), laterally still, 6 m behind a car cutting in from the left.
    fsmh::fsm_lc::State moving{};
    moving.stage = 3U;     // reacting
    moving.steering = 1U;  // moving
    moving.escape_sign = 1;
    const auto compare = [&](const Perception& in, const char* what) {
        INFO(what);
        fsmh::fsm_lc::State st = moving;
        return check_against_step(setup, in, st, fsmh_sim::fsm_lc_evasive_command, fsmh::fsm_lc::step);
    };
    Perception close = fsmh_test::cut_in_perception(25.0, 15.0, 6.0 + 4.3, 2.0, -1.0);
    const Command c1 = compare(close, "under way, a close cut-in");
    // Eq. 6 on the reported CFS-LC (positive here: the car is close and closing).
    REQUIRE(c1.why.cfs_lc.value > fsmh::R(0.0));
    CHECK(same_bits(c1.ay_mps2, c1.why.cfs_lc.value * (p.a_y_evasive_mps2 - p.a_y_comf_mps2) + p.a_y_comf_mps2));
    CHECK(c1.phase == fsmh::Phase::evasive);
    // Beyond the clearance at lateral rest, a slower car 12 m ahead in the lane reached: nothing left to
    // clear, no completion (not moving), so a_y = 0 although PFS-LC is positive.
    Perception beyond = fsmh_test::cut_in_perception(25.0, 20.0, 12.0 + 4.3, 0.0, 0.0);
    beyond.ego_lat_pos_m = p.lat_clearance_m + fsmh::R(0.1);
    const Command c2 = compare(beyond, "at rest beyond the clearance");
    CHECK(c2.why.pfs_lc.value > fsmh::R(0.0));
    CHECK(same_bits(c2.why.lat_remaining_m, fsmh::R(0.0)));
    CHECK(same_bits(c2.ay_mps2, fsmh::R(0.0)));
}

TEST_CASE("the fast path's FSM-H lane-check command by hand: eq. 7 while it checks the lane", "[known]") {
    fsmh::Params p = fsmh::params_paper();
    p.lat_completion_latched = 1U;
    p.lat_jerk_limited = 0U;
    const fsmh::Setup setup = prepared(p);
    REQUIRE(setup.lane_check_ticks > 1);
    fsmh::fsm_h::State checking{};
    checking.stage = 2U;  // lane check
    checking.stage_ticks = 1;
    checking.escape_sign = -1;
    checking.reacted = 1U;
    checking.decel_mps2 = p.b_comf_mps2;
    const auto compare = [&](const Perception& in, const char* what) {
        INFO(what);
        fsmh::fsm_h::State st = checking;
        const Command out = check_against_step(setup, in, st, fsmh_sim::fsm_h_braking_command, fsmh::fsm_h::step);
        CHECK(out.phase == fsmh::Phase::lane_check);
        CHECK(st.stage_ticks == 2);
        return out;
    };
    // A slower car 8 m ahead in the lane: PFS 1 (its unsafe distance at 25 m/s is tens of metres), so
    // eq. 7 asks for b_comf.
    const Command close = compare(fsmh_test::cut_in_perception(25.0, 20.0, 8.0 + 4.3, 0.0, 0.0), "close");
    CHECK(same_bits(close.why.pfs.value, fsmh::R(1.0)));
    CHECK(same_bits(close.ax_mps2, -p.b_comf_mps2));
    // The car gone far ahead and faster: PFS 0, the lane check still "brakes" with demand 0: a_x = -0.
    const Command far = compare(fsmh_test::cut_in_perception(25.0, 30.0, 300.0, 0.0, 0.0), "far");
    CHECK(same_bits(far.why.pfs.value, fsmh::R(0.0)));
    CHECK(same_bits(far.ax_mps2, -fsmh::R(0.0)));
    // The tick at which it turns into the reaction stage (stage_ticks at lane_check_ticks): the controller decides.
    fsmh::fsm_h::State last = checking;
    last.stage_ticks = setup.lane_check_ticks;
    Command out{};
    CHECK_FALSE(fsmh_sim::fsm_h_braking_command(setup, fsmh_test::cut_in_perception(25.0, 20.0, 12.3, 0.0, 0.0), last,
                                                out));
}

TEST_CASE("the fast path's FSM-H reaction command by hand: a manoeuvre starts wherever eq. 6 asks for one "
          "unless the latched completion says nothing is left to clear",
          "[known]") {
    // The ego 0.05 mm short of the clearance, laterally still, a slower car 2 m ahead in its lane:
    // CFS-LC is positive, so eq. 6's demand is. With the latched completion a remaining distance
    // below lat_stop_speed dt (0.1 mm) counts as nothing left to clear: it brakes; without, it steers.
    for (const bool latched : {true, false}) {
        INFO((latched ? "latched" : "not latched"));
        fsmh::Params p = fsmh::params_paper();
        p.lat_completion_latched = latched ? 1U : 0U;
        p.lat_jerk_limited = 0U;
        const fsmh::Setup setup = prepared(p);
        Perception in = fsmh_test::cut_in_perception(20.0, 15.0, 2.0 + 4.3, 0.0, 0.0);
        in.ego_lat_pos_m = p.lat_clearance_m - fsmh::R(5e-5);
        fsmh::fsm_h::State st{};
        st.stage = 3U;  // reacting, no manoeuvre under way
        st.escape_sign = 1;
        const Command out = check_against_step(setup, in, st, fsmh_sim::fsm_h_braking_command, fsmh::fsm_h::step);
        REQUIRE(out.why.cfs_lc.value > fsmh::R(0.0));
        CHECK(out.phase == (latched ? fsmh::Phase::braking : fsmh::Phase::evasive));
    }
}
