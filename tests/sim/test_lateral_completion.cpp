// The lateral manoeuvre of FSM-LC and FSM-H in the closed loop (issue 13 part 2):
// one escape, then one completion that brings v_y to 0 at the clearance target, so
// the commanded a_y changes sign at most once per manoeuvre (docs/models.md
// "Completion"; Params::lat_completion_latched), on the ideal and on the rate-limited
// (J_y) lateral actuation, where the jerk-limited command keeps the ego from drifting
// after the manoeuvre (docs/models.md "Jerk-limited lateral command"). A manoeuvre is counted as the
// simulator's summary counts it: a run of evasive ticks, a new one starting where the
// ego's lateral speed is back to 0 (|v_y| <= lat_stop_speed_mps) or changes sign.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "fsmh_sim/scenario.hpp"
#include "fsmh_sim/sweep.hpp"
#include "fsmh_test_thin.hpp"

using fsmh::Phase;

namespace {

#if defined(FSMH_SCALAR_FLOAT)
constexpr double kPosTol = 1e-5;
#else
constexpr double kPosTol = 1e-9;
#endif

fsmh_sim::SimConfig config_for(fsmh::Model model, std::uint8_t latched) {
    fsmh_sim::SimConfig config;
    config.model = model;
    config.param_set = fsmh_sim::ParamSet::paper;
    config.lat_actuation = fsmh_sim::LatActuation::unlimited;
    config.lat_completion_latched = latched;
    return config;
}

/// The rate-limited (J_y) lateral actuation with a parameter set's default lateral command, which
/// the limited actuation makes the jerk-limited one (docs/models.md "Jerk-limited lateral command").
fsmh_sim::SimConfig limited_config_for(fsmh::Model model, fsmh_sim::ParamSet set) {
    fsmh_sim::SimConfig config;
    config.model = model;
    config.param_set = set;
    config.lat_actuation = fsmh_sim::LatActuation::limited;
    return config;
}

/// What the jerk-limited command must give on a rate-limited vehicle, read from a trace by the test:
/// the command's a_y changes by at most J_y dt per tick (so the actuated a_y is the command), and
/// after the last manoeuvre the ego stays where it ended (no drift).
struct JerkReading {
    double max_change_mps2 = 0.0;    ///< largest |a_y(k) - a_y(k-1)| of the command
    double max_lag_mps2 = 0.0;       ///< largest |actuated a_y - commanded a_y|
    double final_abs_vy_mps = 0.0;   ///< |v_y| at the end of the run
    double drift_m = 0.0;            ///< |y at the end of the run - y where the last manoeuvre ended|
};

JerkReading jerk_reading_of(const std::vector<fsmh_sim::TraceRow>& trace, double stop_speed_mps) {
    JerkReading j;
    double y_at_rest = trace.empty() ? 0.0 : trace.front().ego_y_m;
    for (std::size_t i = 0; i < trace.size(); ++i) {
        const double ay = static_cast<double>(trace[i].command.ay_mps2);
        if (i > 0) {
            j.max_change_mps2 =
                std::max(j.max_change_mps2, std::fabs(ay - static_cast<double>(trace[i - 1].command.ay_mps2)));
        }
        j.max_lag_mps2 = std::max(j.max_lag_mps2, std::fabs(trace[i].ego_ay_mps2 - ay));
        if (trace[i].command.phase == Phase::evasive || std::fabs(trace[i].ego_vy_mps) > stop_speed_mps) {
            y_at_rest = trace[i].ego_y_m;  // under way: the rest position is not reached yet
        }
    }
    if (!trace.empty()) {
        j.final_abs_vy_mps = std::fabs(trace.back().ego_vy_mps);
        j.drift_m = std::fabs(trace.back().ego_y_m - y_at_rest);
    }
    return j;
}

int sign_of(fsmh::real_t v) { return (v > fsmh::R(0.0)) ? 1 : ((v < fsmh::R(0.0)) ? -1 : 0); }

struct Manoeuvres {
    int count = 0;                ///< manoeuvres (runs of evasive ticks, split at lateral rest)
    int max_sign_changes = 0;     ///< most sign changes of the commanded a_y in one of them
    int ended = 0;                ///< manoeuvres whose evasive run ended with v_y back to 0
    double min_end_abs_y = 1e9;   ///< |y| of the ego where they ended
    double max_end_abs_y = -1e9;
};

/// The test's own reading of a trace (not the simulator's counter).
Manoeuvres manoeuvres_of(const std::vector<fsmh_sim::TraceRow>& trace, double stop_speed_mps) {
    Manoeuvres m;
    int last_sign = 0;
    int changes = 0;
    bool in_manoeuvre = false;
    for (std::size_t i = 0; i < trace.size(); ++i) {
        const fsmh_sim::TraceRow& row = trace[i];
        const bool evasive = row.command.phase == Phase::evasive;
        const bool rest = std::fabs(row.ego_vy_mps) <= stop_speed_mps ||
                          (i > 0 && row.ego_vy_mps * trace[i - 1].ego_vy_mps < 0.0);
        if (in_manoeuvre && (!evasive || rest)) {
            if (rest) {
                ++m.ended;
                m.min_end_abs_y = std::min(m.min_end_abs_y, std::fabs(row.ego_y_m));
                m.max_end_abs_y = std::max(m.max_end_abs_y, std::fabs(row.ego_y_m));
            }
            in_manoeuvre = false;
        }
        if (!evasive) {
            continue;
        }
        if (!in_manoeuvre) {
            in_manoeuvre = true;
            ++m.count;
            last_sign = 0;
            changes = 0;
        }
        const int sign = sign_of(row.command.ay_mps2);
        if (sign != 0 && last_sign != 0 && sign != last_sign) {
            ++changes;
            m.max_sign_changes = std::max(m.max_sign_changes, changes);
        }
        last_sign = (sign != 0) ? sign : last_sign;
    }
    return m;
}

std::vector<int> ay_signs_from(const std::vector<fsmh_sim::TraceRow>& trace, int from) {
    std::vector<int> out;
    for (const auto& row : trace) {
        if (row.index >= from) {
            out.push_back(sign_of(row.command.ay_mps2));
        }
    }
    return out;
}

}  // namespace

TEST_CASE("illustrative case: one escape and one completion, a_y changes sign exactly once (FSM-LC, FSM-H)",
          "[scenario][illustrative][completion]") {
    const double stop = static_cast<double>(fsmh::Params{}.lat_stop_speed_mps);
    for (const fsmh::Model model : {fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
        std::vector<fsmh_sim::TraceRow> trace;
        const auto r = fsmh_sim::run_case_ideal({130.0, 50.0, 50.0, 1.0}, config_for(model, 1U), &trace);
        CHECK_FALSE(r.crash);
        REQUIRE(r.switch_step == 18);
        const Manoeuvres m = manoeuvres_of(trace, stop);
        CHECK(m.count == 1);
        CHECK(m.max_sign_changes == 1);
        CHECK(r.ay_sign_changes_max == 1);
        // docs/models.md "Completion": escape at -5 (to the right) for 6 ticks (v_y to -3.0,
        // y to -1.05, D_rem 1.15 < stop_ev(3) = 1.65 at tick 24), then b = 9/(2*1.15 + 0.3) = 45/13
        // for 8 ticks and 30/13 on the last one; the ego stops at -2.2038 (2.2 + 0.05/13).
        for (const auto& row : trace) {
            if (row.index >= 18 && row.index < 24) {
                CHECK(static_cast<double>(row.command.ay_mps2) == Approx(-5.0).margin(kPosTol));
            } else if (row.index >= 24 && row.index < 32) {
                CHECK(static_cast<double>(row.command.ay_mps2) == Approx(45.0 / 13.0).margin(1e-4));
            } else if (row.index == 32) {
                CHECK(static_cast<double>(row.command.ay_mps2) == Approx(30.0 / 13.0).margin(1e-4));
            } else {
                CHECK(static_cast<double>(row.command.ay_mps2) == Approx(0.0).margin(1e-12));
            }
        }
        CHECK(trace.back().ego_y_m == Approx(-(2.2 + 0.05 / 13.0)).margin(1e-4));
        CHECK(trace.back().ego_vy_mps == Approx(0.0).margin(1e-9));
    }
}

TEST_CASE("illustrative case, re-evaluated completion: the chatter of issue 13 is still selectable",
          "[scenario][illustrative][completion]") {
    // Issue 13: FSM-H's a_y from tick 18 with the pre-issue rule: -5 x6, +5 x4, -5, +5 x2,
    // 0 (a lateral-gate tick), +5, then 0. FSM-LC does the same.
    const std::vector<int> expected = {-1, -1, -1, -1, -1, -1, 1, 1, 1, 1, -1, 1, 1, 0, 1, 0};
    for (const fsmh::Model model : {fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
        std::vector<fsmh_sim::TraceRow> trace;
        const auto r = fsmh_sim::run_case_ideal({130.0, 50.0, 50.0, 1.0}, config_for(model, 0U), &trace);
        const std::vector<int> signs = ay_signs_from(trace, 18);
        REQUIRE(signs.size() > expected.size());
        for (std::size_t k = 0; k < expected.size(); ++k) {
            CHECK(signs[k] == expected[k]);
        }
        for (std::size_t k = 0; k < 6; ++k) {
            CHECK(std::fabs(static_cast<double>(trace[18 + k].command.ay_mps2)) == Approx(5.0).margin(1e-4));
        }
        CHECK(r.ay_sign_changes_max == 3);
    }
}

TEST_CASE("randomised paper-range cases: a_y changes sign at most once per manoeuvre, which ends at dy_clear",
          "[scenario][completion][random]") {
    // 3024 cases of the paper's ranges from another seed than the sweep's (every 25th of
    // the 75,600 of seed 2024), FSM-LC and FSM-H, paper set, unlimited lateral actuation.
    // Bound on where a manoeuvre ends (docs/models.md "Completion"): a constant b from
    // v0 = (n + f) b dt covers v0^2/(2b) - v0 dt/2 = D_rem exactly after n + f ticks; in
    // whole ticks the ego passes dy_clear by b dt^2 f (1 - f)/2 <= a_y_evasive dt^2/8 =
    // 6.25 mm, and it is never short of it but for a start within 1e-4 m.
    const fsmh::Params p{};
    const double stop = static_cast<double>(p.lat_stop_speed_mps);
    const double clear = static_cast<double>(p.lat_clearance_m);
    const double overshoot_max = static_cast<double>(p.a_y_evasive_mps2) * 0.1 * 0.1 / 8.0;
    // The debug preset thins the cases (fsmh_test_thin.hpp): every 25 x FSMH_TEST_THIN-th.
    const std::size_t stride = 25U * fsmh_test::thinning();
    const int min_steered = 500 / static_cast<int>(fsmh_test::thinning());
    const auto all = fsmh_sim::grid_paper(2024U);
    REQUIRE(all.size() == 75600U);
    std::vector<fsmh_sim::CaseSpec> cases;
    for (std::size_t k = 0; k < all.size(); k += stride) {
        cases.push_back(all[k]);
    }
    REQUIRE(cases.size() == (75600U + stride - 1U) / stride);  // 3024 unthinned
    for (const fsmh::Model model : {fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
        const fsmh_sim::SimConfig config = config_for(model, 1U);
        int steered = 0;
        int bound_broken = 0;
        int counter_disagrees = 0;
        int unfinished = 0;
        double min_end = 1e9;
        double max_end = -1e9;
        for (const auto& spec : cases) {
            std::vector<fsmh_sim::TraceRow> trace;
            const auto r = fsmh_sim::run_case_ideal(spec, config, &trace);
            const Manoeuvres m = manoeuvres_of(trace, stop);
            steered += (m.count > 0) ? 1 : 0;
            bound_broken += (m.max_sign_changes > 1) ? 1 : 0;
            counter_disagrees += (m.max_sign_changes != r.ay_sign_changes_max) ? 1 : 0;
            unfinished += (m.count != m.ended) ? 1 : 0;
            if (m.ended > 0) {
                min_end = std::min(min_end, m.min_end_abs_y);
                max_end = std::max(max_end, m.max_end_abs_y);
            }
        }
        INFO(fsmh::model_name(model) << ": " << steered << " of " << cases.size() << " cases steer; |y| at the end "
                                     << min_end << " .. " << max_end);
        CHECK(steered > min_steered);
        CHECK(bound_broken == 0);
        CHECK(counter_disagrees == 0);
        CHECK(unfinished == 0);
        CHECK(min_end >= clear - 1e-4 - kPosTol);
        CHECK(max_end <= clear + overshoot_max + kPosTol);
    }
}

// ================================== the jerk-limited command on a rate-limited vehicle ==

TEST_CASE("illustrative case, rate-limited actuation: one escape, one completion to dy_clear, no drift (both sets)",
          "[scenario][illustrative][completion][jerk]") {
    // docs/models.md "Jerk-limited lateral command". The escape (to the right) ramps a_y from 0 at
    // J_y = 10 m/s^3: the tick means of a(t) = -J t are -J dt (k + 1/2) = -0.5, -1.5, -2.5, -3.5 for the
    // first four ticks (the comfortable stop from there, v_y <= 0.8 m/s, still falls short of the 2.2 m).
    // The vehicle's a_y may change by J_y dt = 1 m/s^2 per tick: it follows the command exactly.
    const double stop = static_cast<double>(fsmh::Params{}.lat_stop_speed_mps);
    for (const fsmh_sim::ParamSet set : {fsmh_sim::ParamSet::paper, fsmh_sim::ParamSet::jrc}) {
        for (const fsmh::Model model : {fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
            INFO(fsmh_sim::param_set_name(set) << " " << fsmh::model_name(model));
            const fsmh_sim::SimConfig config = limited_config_for(model, set);
            REQUIRE(std::string(fsmh_sim::lat_command_name(config)) == "jerk-limited");
            std::vector<fsmh_sim::TraceRow> trace;
            const auto r = fsmh_sim::run_case_ideal({130.0, 50.0, 50.0, 1.0}, config, &trace);
            CHECK_FALSE(r.crash);
            REQUIRE(r.switch_step == 18);
            for (int k = 0; k < 4; ++k) {
                CHECK(static_cast<double>(trace[static_cast<std::size_t>(18 + k)].command.ay_mps2) ==
                      Approx(-(k + 0.5)).margin(1e-4));
            }
            const Manoeuvres m = manoeuvres_of(trace, stop);
            CHECK(m.count == 1);
            CHECK(m.ended == 1);
            CHECK(m.max_sign_changes == 1);
            CHECK(r.ay_sign_changes_max == 1);
            // The stop ends with v_y and a_y 0 together at the clearance target (the aim of the
            // tick-by-tick integration; float32 rounds the means).
            CHECK(m.max_end_abs_y == Approx(2.2).margin(1e-3));
            const JerkReading j = jerk_reading_of(trace, stop);
            CHECK(j.max_change_mps2 <= 1.0 + 1e-6);
            CHECK(j.max_lag_mps2 == Approx(0.0).margin(1e-9));
            CHECK(j.final_abs_vy_mps <= stop);
            CHECK(j.drift_m <= 1e-3);
            CHECK(std::fabs(trace.back().ego_y_m) == Approx(2.2).margin(2e-3));
        }
    }
}

TEST_CASE("illustrative case, rate-limited actuation with the step command: the drift this command removes",
          "[scenario][illustrative][completion][jerk]") {
    // fsmh before the jerk-limited command (`--lat-command step`, kept for comparison): the vehicle
    // lags the -5 / +b steps by up to 5 ticks, so when the command returns to 0 at v_y = 0 its a_y is
    // still about +4 m/s^2 and ramps down at J_y: v_y gains 4 * 0.4 / 2 + ... = 1 m/s that nothing
    // removes (the ego is laterally at rest for the model only at v_y = 0), and the ego drifts back.
    for (const fsmh::Model model : {fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
        fsmh_sim::SimConfig config = limited_config_for(model, fsmh_sim::ParamSet::paper);
        config.lat_command = fsmh_sim::LatCommand::step;
        REQUIRE(std::string(fsmh_sim::lat_command_name(config)) == "step");
        std::vector<fsmh_sim::TraceRow> trace;
        (void)fsmh_sim::run_case_ideal({130.0, 50.0, 50.0, 1.0}, config, &trace);
        const JerkReading j = jerk_reading_of(trace, static_cast<double>(fsmh::Params{}.lat_stop_speed_mps));
        CHECK(j.max_lag_mps2 > 1.0);
        CHECK(j.final_abs_vy_mps > 0.5);
    }
}

TEST_CASE("randomised paper-range cases, rate-limited actuation: at most one sign change, ends at dy_clear, no drift",
          "[scenario][completion][random][jerk]") {
    // The 3024 cases of the test above, FSM-LC and FSM-H, both parameter sets on the rate-limited
    // actuation (the jerk-limited command). Bounds (docs/models.md "Jerk-limited lateral command"):
    // the command changes by at most J_y dt per tick, so the actuated a_y is the commanded one; every
    // manoeuvre ends with v_y back to 0; after it the ego stays put. Where a manoeuvre ends: the
    // completion starts where the comfortable stop (plateau a_y_comf < a_y_evasive) just reaches
    // dy_clear, so a plateau that fits always exists and the stop, aimed at the tick-by-tick
    // integration, lands on dy_clear; the manoeuvre is counted as ended at the first tick with
    // |v_y| <= lat_stop_speed_mps, at most 1e-3 m/s * dt = 1e-4 m before the stop's end. With the
    // scalar's rounding: every manoeuvre ends within 1 mm of dy_clear.
    const fsmh::Params p{};
    const double stop = static_cast<double>(p.lat_stop_speed_mps);
    const double clear = static_cast<double>(p.lat_clearance_m);
    const double jerk_step = static_cast<double>(p.lat_jerk_mps3) * 0.1;
    // The debug preset thins the cases (fsmh_test_thin.hpp): every 25 x FSMH_TEST_THIN-th.
    const std::size_t stride = 25U * fsmh_test::thinning();
    const int min_steered = 500 / static_cast<int>(fsmh_test::thinning());
    const auto all = fsmh_sim::grid_paper(2024U);
    REQUIRE(all.size() == 75600U);
    std::vector<fsmh_sim::CaseSpec> cases;
    for (std::size_t k = 0; k < all.size(); k += stride) {
        cases.push_back(all[k]);
    }
    REQUIRE(cases.size() == (75600U + stride - 1U) / stride);  // 3024 unthinned
    for (const fsmh_sim::ParamSet set : {fsmh_sim::ParamSet::paper, fsmh_sim::ParamSet::jrc}) {
        for (const fsmh::Model model : {fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
            const fsmh_sim::SimConfig config = limited_config_for(model, set);
            int steered = 0;
            int bound_broken = 0;
            int counter_disagrees = 0;
            int unfinished = 0;
            int jerk_broken = 0;
            int drifting = 0;
            int ended = 0;
            int within_1mm = 0;
            double min_end = 1e9;
            double max_end = -1e9;
            double max_drift = 0.0;
            for (const auto& spec : cases) {
                std::vector<fsmh_sim::TraceRow> trace;
                const auto r = fsmh_sim::run_case_ideal(spec, config, &trace);
                const Manoeuvres m = manoeuvres_of(trace, stop);
                const JerkReading j = jerk_reading_of(trace, stop);
                steered += (m.count > 0) ? 1 : 0;
                bound_broken += (m.max_sign_changes > 1) ? 1 : 0;
                counter_disagrees += (m.max_sign_changes != r.ay_sign_changes_max) ? 1 : 0;
                unfinished += (m.count != m.ended) ? 1 : 0;
                jerk_broken += (j.max_change_mps2 > jerk_step * (1.0 + 1e-6) || j.max_lag_mps2 > 1e-9) ? 1 : 0;
                // A crash ends the run where it happens; only runs that end at rest can be checked for drift.
                if (!r.crash) {
                    drifting += (j.final_abs_vy_mps > stop || j.drift_m > 1e-3) ? 1 : 0;
                    max_drift = std::max(max_drift, j.drift_m);
                }
                if (m.ended > 0) {
                    ++ended;
                    within_1mm += (std::fabs(m.max_end_abs_y - clear) <= 1e-3 &&
                                   std::fabs(m.min_end_abs_y - clear) <= 1e-3)
                                      ? 1
                                      : 0;
                    min_end = std::min(min_end, m.min_end_abs_y);
                    max_end = std::max(max_end, m.max_end_abs_y);
                }
            }
            INFO(fsmh_sim::param_set_name(set) << " " << fsmh::model_name(model) << ": " << steered << " of "
                                               << cases.size() << " cases steer; " << within_1mm << " of " << ended
                                               << " end within 1 mm; |y| at the end " << min_end << " .. " << max_end
                                               << "; largest drift " << max_drift);
            CHECK(steered > min_steered);
            CHECK(bound_broken == 0);
            CHECK(counter_disagrees == 0);
            CHECK(unfinished == 0);
            CHECK(jerk_broken == 0);
            CHECK(drifting == 0);
            CHECK(within_1mm == ended);
        }
    }
}
