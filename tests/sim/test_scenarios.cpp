// Scenario-level checks of the simulator: the illustrative hard cut-in, thread
// independence of sweeps, grids.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "fsmh_sim/scenario.hpp"
#include "fsmh_sim/sweep.hpp"

using fsmh::Phase;

namespace {
fsmh_sim::CaseResult illustrative(fsmh::Model model, std::vector<fsmh_sim::TraceRow>* trace = nullptr) {
    fsmh_sim::SimConfig config;
    config.model = model;
    config.param_set = fsmh_sim::ParamSet::paper;
    config.lat_actuation = fsmh_sim::LatActuation::unlimited;
    // docs/models.md: 130 vs 50 km/h, 50 m, 1 m/s.
    return fsmh_sim::run_case_ideal({130.0, 50.0, 50.0, 1.0}, config, trace);
}
}  // namespace

TEST_CASE("illustrative case: FSM collides (paper set: index 42, grazing 2.1 m/s)", "[scenario][illustrative]") {
    // docs/reference-simulation.md: the `paper` set crashes at loop index 42 (3.5 s after the
    // cut-in start, which is index 7: ceil(1/0.15) = 7 pre-roll samples).
    const auto r = illustrative(fsmh::Model::fsm);
    CHECK(r.n_preroll == 7);
    CHECK(r.crash);
    CHECK(r.crash_step == 42);
    CHECK(r.impact_speed_rel == Approx(2.1).margin(0.05));
}

TEST_CASE("illustrative case: FSM-LC avoids by steering and never brakes", "[scenario][illustrative]") {
    std::vector<fsmh_sim::TraceRow> trace;
    const auto r = illustrative(fsmh::Model::fsm_lc, &trace);
    CHECK_FALSE(r.crash);
    CHECK(r.steered);
    for (const auto& row : trace) {
        CHECK(row.command.ax_mps2 == Approx(0.0).margin(1e-12));
    }
}

TEST_CASE("illustrative case: FSM-H avoids; brakes at -4 first, steering later removes braking",
          "[scenario][illustrative]") {
    std::vector<fsmh_sim::TraceRow> trace;
    const auto r = illustrative(fsmh::Model::fsm_h, &trace);
    CHECK_FALSE(r.crash);
    REQUIRE(r.steered);
    REQUIRE(r.switch_step > r.react_step);
    // The first reaction is braking at -PFS*b_comf = -4 m/s^2 (PFS = 1) without steering.
    int first_brake = -1;
    for (const auto& row : trace) {
        if (row.command.ax_mps2 < fsmh::R(0.0)) {
            first_brake = row.index;
            break;
        }
    }
    REQUIRE(first_brake >= 0);
    REQUIRE(first_brake < r.switch_step);
    const auto& b = trace[static_cast<std::size_t>(first_brake)].command;
    CHECK(b.ax_mps2 == Approx(-4.0).margin(1e-6));
    CHECK(b.ay_mps2 == Approx(0.0).margin(1e-12));
    // Braking right up to the switch, then removed at the switch tick itself.
    const auto& before = trace[static_cast<std::size_t>(r.switch_step - 1)].command;
    const auto& at = trace[static_cast<std::size_t>(r.switch_step)].command;
    CHECK(before.ax_mps2 == Approx(-4.0).margin(1e-6));
    CHECK(at.phase == Phase::evasive);
    CHECK(at.ax_mps2 == Approx(0.0).margin(1e-12));
    CHECK(std::fabs(static_cast<double>(at.ay_mps2)) > 2.9);
    CHECK(at.why.cfs_lc.value > fsmh::R(0.0));
    // The ego escapes away from the cut-in, which comes from the left: to the right.
    CHECK(at.ay_mps2 < fsmh::R(0.0));
}

TEST_CASE("sweep results do not depend on the number of threads", "[sweep][threads]") {
    fsmh_sim::SweepRequest req;
    const auto all = fsmh_sim::grid_paper(fsmh_sim::kDefaultPaperSeed);
    for (std::size_t k = 0; k < all.size(); k += 97) {
        req.cases.push_back(all[k]);
    }
    req.models = {fsmh::Model::fsm, fsmh::Model::fsm_lc, fsmh::Model::fsm_h};
    req.threads = 1;
    const auto one = fsmh_sim::run_sweep(req);
    req.threads = 2;
    const auto two = fsmh_sim::run_sweep(req);
    req.threads = 5;
    const auto five = fsmh_sim::run_sweep(req);
    const std::string csv1 = fsmh_sim::cases_csv(req, one);
    CHECK(csv1 == fsmh_sim::cases_csv(req, two));
    CHECK(csv1 == fsmh_sim::cases_csv(req, five));
    CHECK(csv1.size() > 1000U);
}

TEST_CASE("grids have the documented sizes and ranges", "[grid]") {
    const auto paper = fsmh_sim::grid_paper(fsmh_sim::kDefaultPaperSeed);
    CHECK(paper.size() == 75600U);
    int per_ego[7] = {0, 0, 0, 0, 0, 0, 0};
    for (const auto& c : paper) {
        CHECK(c.long_dist_m >= 5.0);
        CHECK(c.long_dist_m < 120.0);
        CHECK(c.lat_vel_mps >= 0.25);
        CHECK(c.lat_vel_mps < 2.5);
        CHECK(c.cutin_kmh <= c.ego_kmh - 10.0);
        per_ego[static_cast<int>(c.ego_kmh / 10.0) - 7]++;
    }
    // 1200 cases per (ego, cut-in) pair: ego 70 has 6 cut-in speeds (7200) ... 130 has 12 (14400).
    for (int k = 0; k < 7; ++k) {
        CHECK(per_ego[k] == 1200 * (6 + k));
    }
    // Seeded: same seed, same cases; another seed, other cases.
    CHECK(fsmh_sim::grid_paper(fsmh_sim::kDefaultPaperSeed)[123].long_dist_m == Approx(paper[123].long_dist_m).epsilon(0));
    CHECK(std::fabs(fsmh_sim::grid_paper(1)[123].long_dist_m - paper[123].long_dist_m) > 0.0);
    // jrc-high: 60 distances x 13 (ego, cut-in) pairs x 18 lateral speeds.
    const auto high = fsmh_sim::grid_jrc_high();
    CHECK(high.size() == 60U * 13U * 18U);
}

TEST_CASE("python_floor_div matches Python's float // ", "[scenario]") {
    CHECK(fsmh_sim::python_floor_div(35.0, 0.1) == Approx(349.0).epsilon(0));  // not 350
    CHECK(fsmh_sim::python_floor_div(35.0, 0.9) == Approx(38.0).epsilon(0));
    CHECK(fsmh_sim::python_floor_div(35.0, 0.5) == Approx(70.0).epsilon(0));
    CHECK(fsmh_sim::python_floor_div(35.0, 1.7000000000000002) == Approx(20.0).epsilon(0));
}

TEST_CASE("100 Hz runs the same scenario with its own tick counts", "[scenario][rate]") {
    fsmh_sim::SimConfig config;
    config.model = fsmh::Model::fsm_h;
    config.rate_hz = 100;
    std::vector<fsmh_sim::TraceRow> trace;
    const auto r = fsmh_sim::run_case_ideal({130.0, 50.0, 50.0, 1.0}, config, &trace);
    // 35 s horizon: 3500 main samples + 1 + pre-roll (ramp 1.5 m/s^2: ceil(1/0.015) = 67).
    CHECK(r.n_preroll == 67);
    CHECK(r.n_samples == 3500 + 1 + 67);
    REQUIRE(r.react_step >= 0);
    // tau = 75 ticks perceiving, then 50 ticks of lane check.
    int perceiving = 0;
    int lane_check = 0;
    for (const auto& row : trace) {
        perceiving += (row.command.phase == Phase::perceiving) ? 1 : 0;
        lane_check += (row.command.phase == Phase::lane_check) ? 1 : 0;
    }
    CHECK(perceiving == 75);
    CHECK(lane_check == 50);
    CHECK_FALSE(r.crash);
}

TEST_CASE("cut-in world: tracks written on demand, in any chunks, hold the profile's values", "[scenario][world]") {
    // docs/reference-simulation.md "The cut-in's trajectory", by hand: 100 vs 60 km/h, 30 m, 1 m/s at
    // 10 Hz: pre-roll ceil(1.0 / 0.15) = 7 samples; the car moves laterally for 35.0 // 1.0 + 1 = 36
    // main samples of -1 m/s (0.1 m each), from y = 3.5 to 3.5 - 3.6 = -0.1, and stays there.
    const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; };
    fsmh_sim::SimConfig config;
    config.scenario = fsmh_sim::ScenarioKind::cut_in;
    const fsmh_sim::CaseSpec spec{100.0, 60.0, 30.0, 1.0};
    const fsmh_sim::ScenarioRules& rules = fsmh_sim::scenario_rules(fsmh_sim::ScenarioKind::cut_in);
    fsmh_sim::CaseResult unused;
    fsmh_sim::World at_once;
    rules.build(spec, config, at_once, unused);
    const std::size_t n = at_once.n_samples;
    REQUIRE(at_once.n_preroll == 7U);
    REQUIRE(n == 7U + 1U + 350U);
    // The last sample is written by the build, before any other.
    const double last_y_before = at_once.others[0].y[n - 1U];
    const double last_ego_vx_before = at_once.ego.vx[n - 1U];
    at_once.ensure(n);
    fsmh_sim::World in_chunks;
    rules.build(spec, config, in_chunks, unused);
    for (std::size_t end : {std::size_t{1}, std::size_t{5}, std::size_t{9}, std::size_t{40}, std::size_t{41},
                            std::size_t{200}, n}) {
        in_chunks.ensure(end);
        CHECK(in_chunks.filled >= std::min(end, n - 1U));
    }
    const std::size_t n_pre = 7U;
    const double u_e = 100.0 / 3.6;
    const double u_c = 60.0 / 3.6;
    for (std::size_t k = 0; k < n; ++k) {
        INFO("sample " << k);
        const fsmh_sim::Track& c = at_once.others[0];
        const fsmh_sim::Track& e = at_once.ego;
        // Bit for bit the same whatever the chunks (the running sum resumes where it stopped).
        CHECK(same(c.y[k], in_chunks.others[0].y[k]));
        CHECK(same(c.x[k], in_chunks.others[0].x[k]));
        CHECK(same(c.vy[k], in_chunks.others[0].vy[k]));
        CHECK(same(e.x[k], in_chunks.ego.x[k]));
        // The profile by hand.
        const double t_s = (static_cast<double>(k) - static_cast<double>(n_pre)) / 10.0;
        CHECK(c.x[k] == Approx(34.3 + u_c * t_s).margin(1e-9));
        CHECK(e.x[k] == Approx(u_e * t_s).margin(1e-9));
        CHECK(same(c.vx[k], u_c));
        CHECK(same(e.vx[k], u_e));
        CHECK(same(e.vy[k], 0.0));
        CHECK(same(e.y[k], 0.0));
        CHECK(same(at_once.ego_ay[k], 0.0));
        if (k < n_pre) {
            CHECK(c.vy[k] == Approx(-0.15 * static_cast<double>(k)).margin(1e-12));
        } else if (k <= n_pre + 36U) {
            CHECK(same(c.vy[k], -1.0));
            CHECK(c.y[k] == Approx(3.5 - 0.1 * static_cast<double>(k - n_pre)).margin(1e-9));
        } else {
            CHECK(same(c.vy[k], 0.0));
            CHECK(c.y[k] == Approx(-0.1).margin(1e-9));
        }
    }
    CHECK(same(last_y_before, at_once.others[0].y[n - 1U]));
    CHECK(same(last_ego_vx_before, u_e));
}
