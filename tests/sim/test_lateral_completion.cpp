// The lateral manoeuvre of FSM-LC and FSM-H in the closed loop (issue 13 part 2):
// one escape, then one completion that brings v_y to 0 at the clearance target, so
// the commanded a_y changes sign at most once per manoeuvre (docs/models.md
// "Completion"; Params::lat_completion_latched). A manoeuvre is counted as the
// simulator's summary counts it: a run of evasive ticks, a new one starting where the
// ego's lateral speed is back to 0 (|v_y| <= lat_stop_speed_mps) or changes sign.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "fsmh_sim/scenario.hpp"
#include "fsmh_sim/sweep.hpp"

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
    const auto all = fsmh_sim::grid_paper(2024U);
    std::vector<fsmh_sim::CaseSpec> cases;
    for (std::size_t k = 0; k < all.size(); k += 25) {
        cases.push_back(all[k]);
    }
    REQUIRE(cases.size() == 3024U);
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
        CHECK(steered > 500);
        CHECK(bound_broken == 0);
        CHECK(counter_disagrees == 0);
        CHECK(unfinished == 0);
        CHECK(min_end >= clear - 1e-4 - kPosTol);
        CHECK(max_end <= clear + overshoot_max + kPosTol);
    }
}
