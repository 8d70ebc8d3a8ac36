// The occupied cut-in (docs/reference-simulation.md "The occupied cut-in"): the world is
// the reference's cut-in exactly plus constant-speed vehicles in the adjacent lanes; the
// free setting is the cut-in case for case; a blocked escape lane stops FSM-LC and FSM-H
// from steering; a collision with any vehicle counts and names it.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "fsmh_sim/grids.hpp"
#include "fsmh_sim/scenario.hpp"
#include "fsmh_test_thin.hpp"

namespace {

/// Exact equality of two doubles (bit for bit; -Wfloat-equal forbids ==).
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

fsmh_sim::SimConfig occupied_config(fsmh::Model model) {
    fsmh_sim::SimConfig config;
    config.scenario = fsmh_sim::ScenarioKind::cut_in_occupied;
    config.model = model;
    config.param_set = fsmh_sim::ParamSet::paper;
    config.lat_actuation = fsmh_sim::LatActuation::unlimited;
    return config;
}

fsmh_sim::CaseSpec occupied_case(double ego, double cutin, double dist, double lat, double lanes, double dx,
                                 double dv) {
    fsmh_sim::CaseSpec c;
    c.ego_kmh = ego;
    c.cutin_kmh = cutin;
    c.long_dist_m = dist;
    c.lat_vel_mps = lat;
    c.occupied_lanes = lanes;
    c.occupant_dx_m = dx;
    c.occupant_dv_kmh = dv;
    return c;
}

void check_same(const fsmh_sim::CaseResult& a, const fsmh_sim::CaseResult& b) {
    CHECK(a.crash == b.crash);
    CHECK(a.crash_step == b.crash_step);
    CHECK(a.crash_with == b.crash_with);
    CHECK(a.crash_type == b.crash_type);
    CHECK(a.react_step == b.react_step);
    CHECK(a.switch_step == b.switch_step);
    CHECK(a.steered == b.steered);
    // bit for bit: the same world and the same perception in slot 0
    CHECK(std::memcmp(&a.max_pfs, &b.max_pfs, sizeof(double)) == 0);
    CHECK(std::memcmp(&a.max_cfs, &b.max_cfs, sizeof(double)) == 0);
    CHECK(std::memcmp(&a.min_ttc, &b.min_ttc, sizeof(double)) == 0);
    CHECK(std::memcmp(&a.impact_speed_rel, &b.impact_speed_rel, sizeof(double)) == 0);
    CHECK(std::memcmp(&a.min_brake_ax, &b.min_brake_ax, sizeof(double)) == 0);
}

}  // namespace

TEST_CASE("occupied cut-in: the free road is the cut-in, case for case, for every model", "[occupied]") {
    // Every 97th case of the paper grid (780 cut-ins), all six models, and both lateral actuations;
    // every 97 x FSMH_TEST_THIN-th in the debug preset (fsmh_test_thin.hpp).
    const std::vector<fsmh_sim::CaseSpec> paper = fsmh_sim::grid_paper(fsmh_sim::kDefaultPaperSeed);
    const std::size_t stride = 97U * fsmh_test::thinning();
    for (auto actuation : {fsmh_sim::LatActuation::unlimited, fsmh_sim::LatActuation::limited}) {
        for (std::uint8_t m = 0; m < fsmh::kModelCount; ++m) {
            const auto model = static_cast<fsmh::Model>(m);
            fsmh_sim::SimConfig cut_in = occupied_config(model);
            cut_in.scenario = fsmh_sim::ScenarioKind::cut_in;
            cut_in.lat_actuation = actuation;
            fsmh_sim::SimConfig occupied = occupied_config(model);
            occupied.lat_actuation = actuation;
            for (std::size_t k = 0; k < paper.size(); k += stride) {
                const fsmh_sim::CaseSpec free_road = paper[k];  // occupied_lanes 0
                INFO("model " << fsmh::model_name(model) << " case " << k);
                check_same(fsmh_sim::run_case_ideal(free_road, cut_in), fsmh_sim::run_case_ideal(free_road, occupied));
            }
        }
    }
}

TEST_CASE("occupied cut-in: the occupants' tracks and what the ego perceives", "[occupied]") {
    // ego 100 km/h; occupants 8 m ahead (centre to centre) when the cut-in starts, 10 km/h slower.
    const fsmh_sim::CaseSpec spec = occupied_case(100.0, 60.0, 30.0, 1.0, 2.0, 8.0, -10.0);
    std::vector<fsmh_sim::TraceRow> trace;
    const fsmh_sim::CaseResult r = fsmh_sim::run_case_ideal(spec, occupied_config(fsmh::Model::fsm), &trace);
    fsmh_sim::CaseRunner runner(spec, occupied_config(fsmh::Model::fsm), nullptr);
    const fsmh_sim::World& w = runner.world();
    REQUIRE(w.n_others == 3U);
    const std::size_t n_pre = w.n_preroll;
    REQUIRE(n_pre == 7U);  // ceil(1.0 / 0.15)
    const double speed = 90.0 / 3.6;
    for (std::size_t k : {std::size_t{1}, std::size_t{2}}) {
        const fsmh_sim::Track& o = w.others[k];
        CHECK(o.x[n_pre] == Approx(8.0).margin(1e-9));  // the ego is at x = 0 there
        CHECK(o.x[n_pre + 10] == Approx(8.0 + speed).margin(1e-9));  // 1 s later at 10 Hz
        CHECK(o.x[0] == Approx(8.0 - 7.0 * speed / 10.0).margin(1e-9));
        CHECK(o.vx[n_pre + 50] == Approx(speed).margin(1e-12));
        CHECK(o.y[n_pre + 50] == Approx((k == 1U) ? -3.5 : 3.5).margin(1e-12));
        CHECK(same(o.length_m, 4.3));
        CHECK(same(o.width_m, 1.9));
    }
    // Slot 0 is the cut-in (as in the cut-in), slots 1 and 2 the right- and left-lane vehicles.
    REQUIRE(trace.size() > n_pre);
    const fsmh::Perception& in = trace[n_pre].perception;
    CHECK(in.objects[0].valid == 1U);
    CHECK(static_cast<double>(in.objects[0].rel_x_m) == Approx(34.3).margin(1e-6));
    CHECK(static_cast<double>(in.objects[0].rel_y_m) == Approx(3.5).margin(1e-6));
    CHECK(in.objects[1].valid == 1U);
    CHECK(static_cast<double>(in.objects[1].rel_x_m) == Approx(8.0).margin(1e-6));
    CHECK(static_cast<double>(in.objects[1].rel_y_m) == Approx(-3.5).margin(1e-6));
    CHECK(static_cast<double>(in.objects[1].speed_mps) == Approx(speed).margin(1e-6));
    CHECK(in.objects[2].valid == 1U);
    CHECK(static_cast<double>(in.objects[2].rel_y_m) == Approx(3.5).margin(1e-6));
    CHECK(in.objects[3].valid == 0U);
    (void)r;
}

TEST_CASE("occupied cut-in: an occupant alongside blocks the escape lane tick by tick", "[occupied][blocked]") {
    // ego 100, cut-in 60 km/h, 20 m, 1 m/s. On a free road FSM-LC and FSM-H avoid it by steering
    // right. With a vehicle alongside in the right lane at the ego's speed (dx 0, dv 0), the
    // corridor to the clearance target (the ego's right edge to -2.2 - 0.95 - 0.3 m) holds that
    // vehicle (its left edge -3.5 + 0.95 = -2.55 m) for as long as it is within the ego's length
    // plus 2 m: no tick may steer right. The left side is the cut-in's, which blocks it (the ego
    // would end up beside it) while it is in the left lane.
    const fsmh_sim::CaseSpec free_road = occupied_case(100.0, 60.0, 20.0, 1.0, 0.0, 0.0, 0.0);
    const fsmh_sim::CaseSpec blocked = occupied_case(100.0, 60.0, 20.0, 1.0, 1.0, 0.0, 0.0);
    for (fsmh::Model model : {fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
        INFO("model " << fsmh::model_name(model));
        const fsmh_sim::CaseResult open = fsmh_sim::run_case_ideal(free_road, occupied_config(model));
        REQUIRE(open.steered);
        REQUIRE_FALSE(open.crash);
        std::vector<fsmh_sim::TraceRow> trace;
        const fsmh_sim::CaseResult r = fsmh_sim::run_case_ideal(blocked, occupied_config(model), &trace);
        int blocked_ticks = 0;
        for (const fsmh_sim::TraceRow& row : trace) {
            const double occupant_dx = static_cast<double>(row.perception.objects[1].rel_x_m);
            const bool alongside = std::fabs(occupant_dx) < 4.3 + 2.0;
            const bool before_crash = !r.crash || row.index < r.crash_step;
            if (alongside && before_crash && row.command.why.escape_sign < 0) {
                // the right side is the latched escape side and the occupant is in its corridor
                CHECK(row.command.phase != fsmh::Phase::evasive);
                CHECK(row.command.why.escape_blocked == 1U);
                CHECK(row.command.why.blocking_object == 1U);
                blocked_ticks += (row.command.phase != fsmh::Phase::nominal) ? 1 : 0;
            }
            CHECK(row.ego_y_m > -1e-9);  // never a step to the right
        }
        CHECK(blocked_ticks > 0);
        if (model == fsmh::Model::fsm_lc) {
            // FSM-LC never brakes: with no steering the gap closes at 40 km/h and the cut-in,
            // now in the lane, is hit (docs/models.md: FSM-LC waits when no side is free).
            CHECK(r.crash);
            CHECK(r.crash_with == 0);
            CHECK(same(r.min_brake_ax, 0.0));
        } else {
            // FSM-H brakes like the FSM instead (eq. 3, escalating beyond b_comf = 4 m/s^2); the
            // FSM alone avoids this case, and so does FSM-H.
            const fsmh_sim::CaseResult fsm = fsmh_sim::run_case_ideal(blocked, occupied_config(fsmh::Model::fsm));
            CHECK_FALSE(fsm.crash);
            CHECK_FALSE(r.crash);
            CHECK_FALSE(r.steered);
            CHECK(r.min_brake_ax < -4.0 - 1e-6);
        }
    }
}

TEST_CASE("occupied cut-in: FSM-H does not abandon FSM-like braking for an escape that cannot be made",
          "[occupied][blocked]") {
    // As above with both lanes occupied alongside at the ego's speed: FSM-H brakes like the FSM,
    // the occupants draw ahead, and the right lane opens behind them while the cut-in is close.
    // An escape begun there with CFS-LC = 1 (past its unsafe distance) would remove braking at
    // TTC ~0.5 s; FSM-H keeps braking (brake_committed) and avoids the cut-in.
    const fsmh_sim::CaseSpec both = occupied_case(100.0, 60.0, 20.0, 1.0, 2.0, 0.0, 0.0);
    std::vector<fsmh_sim::TraceRow> trace;
    const fsmh_sim::CaseResult r = fsmh_sim::run_case_ideal(both, occupied_config(fsmh::Model::fsm_h), &trace);
    CHECK_FALSE(r.crash);
    CHECK_FALSE(r.steered);
    int committed = 0;
    for (const fsmh_sim::TraceRow& row : trace) {
        if (row.command.why.brake_committed != 0U) {
            ++committed;
            CHECK(row.command.why.escape_blocked == 0U);  // a side is free again...
            CHECK(static_cast<double>(row.command.why.cfs_lc.value) >= 1.0);  // ...but too late to use
            CHECK(row.command.phase == fsmh::Phase::braking);
        }
    }
    CHECK(committed > 0);
}

TEST_CASE("occupied cut-in: a collision with an occupant counts and names it", "[occupied]") {
    // FSM-H escapes right: the occupant is 20 m behind (centre to centre) and closes at 10 km/h,
    // about 1.5 m during the manoeuvre's ~2 s, so it stays out of the corridor's reach (4.3 +
    // 2 m). The ego then holds its clearance target y = -2.2 m, which overlaps the right lane's
    // vehicles laterally (their left edge -3.5 + 0.95 = -2.55 m < the ego's right edge -2.2 -
    // 0.95 = -3.15 m... i.e. the bodies share [-3.15, -2.55]). The occupant drives on at
    // constant speed, closes the 15.7 m of bumper gap and hits the ego from behind.
    const fsmh_sim::CaseSpec spec = occupied_case(100.0, 60.0, 20.0, 1.0, 1.0, -20.0, 10.0);
    const fsmh_sim::CaseResult r = fsmh_sim::run_case_ideal(spec, occupied_config(fsmh::Model::fsm_h));
    REQUIRE(r.steered);
    REQUIRE(r.crash);
    CHECK(r.crash_with == 1);
    CHECK(std::string(fsmh_sim::scenario_rules(fsmh_sim::ScenarioKind::cut_in_occupied).vehicle_name(1)) ==
          "right_lane");
    CHECK(r.crash_type == 1);  // the ego is ahead of the vehicle it hit
    // FSM-H removed its braking when it steered, so the ego is not faster than at the start and
    // the occupant is at least 10 km/h faster.
    CHECK(r.impact_speed_rel < -10.0 / 3.6 + 1e-9);
}

TEST_CASE("occupied cut-in: case checks", "[occupied]") {
    const fsmh_sim::ScenarioRules& rules = fsmh_sim::scenario_rules(fsmh_sim::ScenarioKind::cut_in_occupied);
    CHECK(rules.check_case(occupied_case(100, 60, 20, 1, 0, 0, 0)).empty());
    CHECK(rules.check_case(occupied_case(100, 60, 20, 1, 2, -200, -100)).empty());
    CHECK_FALSE(rules.check_case(occupied_case(100, 60, 20, 1, 3, 0, 0)).empty());
    CHECK_FALSE(rules.check_case(occupied_case(100, 60, 20, 1, 0.5, 0, 0)).empty());
    CHECK_FALSE(rules.check_case(occupied_case(100, 60, 20, 1, -1, 0, 0)).empty());
    CHECK_FALSE(rules.check_case(occupied_case(100, 60, 20, 1, 1, 200.5, 0)).empty());
    CHECK_FALSE(rules.check_case(occupied_case(100, 60, 20, 1, 1, 0, -100.5)).empty());  // negative speed
    CHECK_FALSE(rules.check_case(occupied_case(100, 60, 20, 1, std::nan(""), 0, 0)).empty());
    CHECK_FALSE(rules.check_case(occupied_case(0, 60, 20, 1, 0, 0, 0)).empty());  // the cut-in's own check
}

TEST_CASE("occupied grid: the paper's first 50 cut-ins per speed pair under 31 settings", "[occupied][grid]") {
    const std::vector<fsmh_sim::CaseSpec> grid = fsmh_sim::grid_cut_in_occupied(fsmh_sim::kDefaultPaperSeed);
    REQUIRE(grid.size() == 63U * 50U * 31U);  // 63 speed pairs: ego 70..130 with 6, 7, ..., 12 cut-in speeds
    const std::vector<fsmh_sim::CaseSpec> paper = fsmh_sim::grid_paper(fsmh_sim::kDefaultPaperSeed);
    const std::vector<fsmh_sim::CaseSpec> settings = fsmh_sim::occupancy_settings();
    REQUIRE(settings.size() == 31U);
    CHECK(same(settings[0].occupied_lanes, 0.0));
    // Block s holds setting s over the same cut-ins: case j of the block is paper case
    // (j / 50) * 1200 + j % 50.
    for (std::size_t s = 0; s < settings.size(); ++s) {
        for (std::size_t j : {std::size_t{0}, std::size_t{49}, std::size_t{50}, std::size_t{3149}}) {
            const fsmh_sim::CaseSpec& c = grid[s * 3150U + j];
            const fsmh_sim::CaseSpec& p = paper[(j / 50U) * 1200U + j % 50U];
            CHECK(same(c.ego_kmh, p.ego_kmh));
            CHECK(same(c.cutin_kmh, p.cutin_kmh));
            CHECK(same(c.long_dist_m, p.long_dist_m));
            CHECK(same(c.lat_vel_mps, p.lat_vel_mps));
            CHECK(same(c.occupied_lanes, settings[s].occupied_lanes));
            CHECK(same(c.occupant_dx_m, settings[s].occupant_dx_m));
            CHECK(same(c.occupant_dv_kmh, settings[s].occupant_dv_kmh));
        }
    }
}
