// fsmh-sim — the fast sweep path against the tick-by-tick reference path, byte for byte
// (issue 15: "the outputs stay byte-identical to today's tick-by-tick simulation").
//
// The fast path (SweepRequest::fast: direct stepping, the quiet prefix skipped, a case ended once
// CaseRunner::outcome_settled() proves the rest cannot change it) must write exactly the cases.csv,
// summary.json and report.txt of the exhaustive path (every tick of every case through the ideal
// transport), which is the one the parity tests hold against the public reference. Here: a reduced
// paper grid and a reduced jrc-high grid under both parameter sets and both lateral actuations, and
// seeded random cases with the edge values the proofs must survive (no lateral motion, tiny and huge
// gaps, equal speeds, a standing cut-in car), at 10 Hz and 100 Hz. The full grids are compared by
// `sim: fast path equals --exhaustive on the full grids` (label slow, cli_test.sh).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh_sim/grids.hpp"
#include "fsmh_sim/overrides.hpp"
#include "fsmh_sim/scenario.hpp"
#include "fsmh_sim/sweep.hpp"
#include "fsmh_test_thin.hpp"

namespace {

using fsmh_sim::CaseSpec;
using fsmh_sim::SweepMeta;
using fsmh_sim::SweepRequest;
using fsmh_sim::SweepResult;

std::vector<CaseSpec> every_kth(const std::vector<CaseSpec>& all, std::size_t k, std::size_t offset) {
    std::vector<CaseSpec> out;
    for (std::size_t i = offset; i < all.size(); i += k) {
        out.push_back(all[i]);
    }
    return out;
}

struct Outputs {
    std::string cases;
    std::string summary;
    std::string report;
};

Outputs run(SweepRequest request, bool fast) {
    request.fast = fast;
    const SweepResult result = fsmh_sim::run_sweep(request);
    REQUIRE(result.error.empty());
    SweepMeta meta;
    meta.grid = "test";
    return Outputs{fsmh_sim::cases_csv(request, result), fsmh_sim::summary_json(request, result, meta),
                   fsmh_sim::report_text(request, result, meta)};
}

/// The first line where two outputs differ, for a readable failure.
std::string first_difference(const std::string& a, const std::string& b) {
    std::size_t line = 1;
    std::size_t start = 0;
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
        if (a[i] != b[i]) {
            const std::size_t end_a = a.find('\n', i);
            const std::size_t end_b = b.find('\n', i);
            return "line " + std::to_string(line) + ":\n  fast:       " + a.substr(start, end_a - start) +
                   "\n  exhaustive: " + b.substr(start, end_b - start);
        }
        if (a[i] == '\n') {
            ++line;
            start = i + 1;
        }
    }
    return (a.size() == b.size()) ? std::string("none") : std::string("one output is a prefix of the other");
}

void require_identical(const SweepRequest& request, const std::string& what) {
    const Outputs fast = run(request, true);
    const Outputs exhaustive = run(request, false);
    INFO(what << ", " << request.cases.size() << " cases");
    INFO("cases.csv: " << first_difference(fast.cases, exhaustive.cases));
    CHECK(fast.cases == exhaustive.cases);
    INFO("summary.json: " << first_difference(fast.summary, exhaustive.summary));
    CHECK(fast.summary == exhaustive.summary);
    CHECK(fast.report == exhaustive.report);
}

SweepRequest request_for(std::vector<CaseSpec> cases, fsmh_sim::ParamSet set, fsmh_sim::LatActuation actuation,
                         std::int32_t rate_hz) {
    SweepRequest r;
    r.cases = std::move(cases);
    r.models = {fsmh::Model::fsm, fsmh::Model::fsm_lc, fsmh::Model::fsm_h};
    r.base.param_set = set;
    r.base.lat_actuation = actuation;
    r.base.rate_hz = rate_hz;
    r.threads = 2;
    return r;
}

/// Where the fast path's proof, tried at every index after the quiet prefix, first says "settled",
/// and the outcomes of that early end and of the exhaustive run (which must be bit for bit equal).
struct FirstSettled {
    std::int32_t index = -1;
    fsmh_sim::CaseResult fast;
    fsmh_sim::CaseResult exhaustive;
};

FirstSettled first_settled(const CaseSpec& spec, fsmh::Model model) {
    fsmh_sim::SimConfig config;
    config.model = model;
    fsmh::Setup setup{};
    REQUIRE(fsmh::prepare(fsmh_sim::params_for(config), setup).status == fsmh::Status::ok);
    fsmh::AnyState state{};
    fsmh::reset(state, config.model);
    fsmh_sim::CaseRunner runner(spec, config, nullptr);
    (void)runner.skip_quiet_prefix();
    FirstSettled out;
    while (!runner.done() && out.index < 0) {
        runner.apply(fsmh::step(setup, runner.perception(), state));
        if (runner.outcome_settled()) {
            out.index = runner.index();
        }
    }
    runner.settle();
    out.fast = runner.finish();
    out.exhaustive = fsmh_sim::run_case_ideal(spec, config);
    // Bit for bit, as the written outputs compare them.
    const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    CHECK(out.fast.crash == out.exhaustive.crash);
    CHECK(out.fast.react_step == out.exhaustive.react_step);
    CHECK(out.fast.steered == out.exhaustive.steered);
    CHECK(same(out.fast.max_pfs, out.exhaustive.max_pfs));
    CHECK(same(out.fast.max_cfs, out.exhaustive.max_cfs));
    CHECK(same(out.fast.min_ttc, out.exhaustive.min_ttc));
    CHECK(same(out.fast.min_brake_ax, out.exhaustive.min_brake_ax));
    CHECK(out.fast.ay_sign_changes_max == out.exhaustive.ay_sign_changes_max);
    CHECK(out.fast.lat_drift == out.exhaustive.lat_drift);
    CHECK(out.fast.faults_seen == out.exhaustive.faults_seen);
    return out;
}

const char* set_name(fsmh_sim::ParamSet s) { return (s == fsmh_sim::ParamSet::paper) ? "paper" : "jrc"; }
const char* act_name(fsmh_sim::LatActuation a) {
    return (a == fsmh_sim::LatActuation::limited) ? "limited" : "unlimited";
}

}  // namespace

TEST_CASE("fast path equals the tick-by-tick path: reduced paper and jrc-high grids, both sets, both actuations",
          "[fast][sim]") {
    // Every 151st paper case (501: all seven ego speeds and every cut-in speed) and every 97th
    // jrc-high case (145), offset so that neither starts at the grids' first corner.
    const std::vector<CaseSpec> paper = every_kth(fsmh_sim::grid_paper(157), 151, 17);
    const std::vector<CaseSpec> high = every_kth(fsmh_sim::grid_jrc_high(), 97, 5);
    for (const fsmh_sim::ParamSet set : {fsmh_sim::ParamSet::paper, fsmh_sim::ParamSet::jrc}) {
        for (const fsmh_sim::LatActuation act : {fsmh_sim::LatActuation::unlimited, fsmh_sim::LatActuation::limited}) {
            const std::string tag = std::string(set_name(set)) + ", " + act_name(act);
            require_identical(request_for(paper, set, act, 10), "paper grid, " + tag);
            require_identical(request_for(high, set, act, 10), "jrc-high grid, " + tag);
        }
    }
}

TEST_CASE("fast path equals the tick-by-tick path: seeded random cases with edge values, 10 Hz and 100 Hz",
          "[fast][sim]") {
    // The proofs' corners: no lateral motion (w = 0: the cut-in never comes), equal speeds (du = 0),
    // a standing cut-in car, a car a few km/h slower (the braking tail), gaps from 0 to far beyond any safe distance, the slowest and fastest
    // lateral speeds; the rest uniform over the paper grid's ranges and beyond.
    std::mt19937_64 rng(15U);
    std::uniform_real_distribution<double> ego(10.0, 160.0);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double gaps[] = {0.0, 0.01, 0.5, 2.0, 5.0, 150.0, 400.0, 899.0};
    const double lats[] = {0.0, 0.01, 0.1, 3.0, 10.0};
    std::vector<CaseSpec> cases;
    for (int k = 0; k < 1500; ++k) {
        CaseSpec c;
        c.ego_kmh = ego(rng);
        const double pick = unit(rng);
        if (pick < 0.15) {
            c.cutin_kmh = c.ego_kmh;  // equal speeds
        } else if (pick < 0.2) {
            c.cutin_kmh = 0.0;  // a standing car cutting in
        } else if (pick < 0.35) {
            // a little slower: the braking tail, where the ego closes in at a few km/h for long
            c.cutin_kmh = std::max(0.0, c.ego_kmh - 0.1 - 8.0 * unit(rng));
        } else {
            c.cutin_kmh = c.ego_kmh * (0.2 + 1.0 * unit(rng));  // slower and faster
        }
        c.long_dist_m = (unit(rng) < 0.25) ? gaps[k % 8] : 1.0 + 120.0 * unit(rng);
        c.lat_vel_mps = (unit(rng) < 0.25) ? lats[k % 5] : 0.2 + 2.8 * unit(rng);
        cases.push_back(c);
    }
    for (const fsmh_sim::ParamSet set : {fsmh_sim::ParamSet::paper, fsmh_sim::ParamSet::jrc}) {
        for (const fsmh_sim::LatActuation act : {fsmh_sim::LatActuation::unlimited, fsmh_sim::LatActuation::limited}) {
            require_identical(request_for(cases, set, act, 10),
                              std::string("random cases, 10 Hz, ") + set_name(set) + ", " + act_name(act));
        }
    }
    // 100 Hz: ten times the ticks, so a fifth of the cases.
    const std::vector<CaseSpec> fewer = every_kth(cases, 5, 2);
    require_identical(request_for(fewer, fsmh_sim::ParamSet::paper, fsmh_sim::LatActuation::unlimited, 100),
                      "random cases, 100 Hz, paper, unlimited");
    require_identical(request_for(fewer, fsmh_sim::ParamSet::jrc, fsmh_sim::LatActuation::limited, 100),
                      "random cases, 100 Hz, jrc, limited");
}

TEST_CASE("fast path equality can fail: a changed case changes the bytes the check compares", "[fast][sim]") {
    // The comparison itself must see a difference: the same request with one case moved closer
    // (a crash instead of none) writes a different cases.csv.
    std::vector<CaseSpec> cases = every_kth(fsmh_sim::grid_paper(157), 2000, 3);
    const SweepRequest a = request_for(cases, fsmh_sim::ParamSet::paper, fsmh_sim::LatActuation::unlimited, 10);
    cases[0].long_dist_m = 0.0;
    cases[0].lat_vel_mps = 3.0;
    const SweepRequest b = request_for(cases, fsmh_sim::ParamSet::paper, fsmh_sim::LatActuation::unlimited, 10);
    CHECK(run(a, true).cases != run(b, false).cases);
}

TEST_CASE("fast path equals the tick-by-tick path under parameter overrides that empty the PFS band at gap 0",
          "[fast][sim]") {
    // b_lead_max = 3 m/s^2 < b_comf: at equal speeds S = v tau + v^2/(2 b_comf) - v^2/(2 b_lead) + d_margin
    // is negative, so PFS is 0 even at gap 0. A cut-in merging at gap 0 then has a bumper gap of a few
    // ulps, which the loop's own running sum of positions can close (a crash that an inert() without a
    // margin over rounding missed). The cases: such merges, plus random ones, for a few bands.
    std::vector<CaseSpec> cases;
    for (const double kmh : {30.0, 84.39583234981251, 99.46264036822394, 130.0}) {
        for (const double lat : {0.3, 0.8512960524928899, 1.0421007830856994, 2.5}) {
            CaseSpec c;
            c.ego_kmh = kmh;
            c.cutin_kmh = kmh;
            c.long_dist_m = 0.0;
            c.lat_vel_mps = lat;
            cases.push_back(c);
        }
    }
    const std::vector<CaseSpec> grid = every_kth(fsmh_sim::grid_paper(157), 97, 5);
    cases.insert(cases.end(), grid.begin(), grid.end());
    std::uint8_t b_lead = 0U;
    std::uint8_t d_margin = 0U;
    std::string error;
    REQUIRE(fsmh_sim::find_param_field("b_lead_max_mps2", b_lead, error));
    REQUIRE(fsmh_sim::find_param_field("d_margin_m", d_margin, error));
    for (const double lead : {1.0, 3.0, 5.0}) {
        for (const double margin : {0.0, 2.0}) {
            SweepRequest r = request_for(cases, fsmh_sim::ParamSet::paper, fsmh_sim::LatActuation::unlimited, 10);
            REQUIRE(r.base.overrides.set(b_lead, lead));
            REQUIRE(r.base.overrides.set(d_margin, margin));
            require_identical(r, "overrides b_lead_max " + std::to_string(lead) + ", d_margin " + std::to_string(margin));
        }
    }
}

TEST_CASE("fast path equals the tick-by-tick path with the ego's size parameters set apart from the vehicle's, "
          "and with lateral speeds whose pre-roll starts the car outside the input range",
          "[fast][sim]") {
    // The proofs compute the controller's gaps and gates from the simulated vehicles' sizes; the
    // controller takes the ego's from ego_length_m / ego_width_m. Set apart (both stay in their
    // documented ranges), a width of 0.5 m made the braking tail's gate argument wrong (a cut-in at
    // 16 m/s overshoots to |dy| = 1.3 m: overlapping for the vehicles, a gap with no lateral approach
    // for the controller, whose PFS then drops to 0; the exhaustive run crashes at step 146) and a
    // width of 3.5 m the completion's and inert()'s (found in review). And a lateral speed of 17 m/s
    // (allowed up to 20) gives a 114-sample pre-roll that starts the car 100.1 m to the side, outside
    // rel_y's range: the controller faults at tick 0, which the quiet prefix skipped.
    std::vector<CaseSpec> cases;
    const double specials[][4] = {{30.0, 10.0, 10.0, 16.0}, {60.0, 55.0, 41.0, 1.5}, {30.0, 0.0, 5.0, 17.0},
                                  {50.0, 20.0, 30.0, 18.5}, {120.0, 60.0, 60.0, 19.9}, {70.0, 10.0, 78.6, 1.9}};
    for (const auto& c : specials) {
        CaseSpec spec;
        spec.ego_kmh = c[0];
        spec.cutin_kmh = c[1];
        spec.long_dist_m = c[2];
        spec.lat_vel_mps = c[3];
        cases.push_back(spec);
    }
    // Every 211th paper case besides (every 211 x FSMH_TEST_THIN-th in the debug preset).
    const std::vector<CaseSpec> grid = every_kth(fsmh_sim::grid_paper(157), 211U * fsmh_test::thinning(), 7);
    cases.insert(cases.end(), grid.begin(), grid.end());
    std::uint8_t length = 0U;
    std::uint8_t width = 0U;
    std::string error;
    REQUIRE(fsmh_sim::find_param_field("ego_length_m", length, error));
    REQUIRE(fsmh_sim::find_param_field("ego_width_m", width, error));
    // The vehicles' own sizes first (4.3 m x 1.9 m: every proof applies), then sizes set apart.
    const double sizes[][2] = {{4.3, 1.9}, {4.3, 0.5}, {4.3, 3.5}, {3.0, 1.9}, {6.0, 1.9}};
    for (const auto& size : sizes) {
        SweepRequest r = request_for(cases, fsmh_sim::ParamSet::paper, fsmh_sim::LatActuation::unlimited, 10);
        REQUIRE(r.base.overrides.set(length, size[0]));
        REQUIRE(r.base.overrides.set(width, size[1]));
        require_identical(r, "ego_length_m " + std::to_string(size[0]) + ", ego_width_m " + std::to_string(size[1]));
    }
}

TEST_CASE("the braking tail settles from its share bound: FSM at 70 km/h behind a 20 km/h cut-in", "[fast][sim]") {
    // Paper grid case 264 (every 5th case of the full grid, job 264 of the FSM): ego 70 km/h, cut-in
    // 20 km/h at 53.87 m, lateral speed 0.616 m/s. From its exhaustive trace, by hand (b_comf 4,
    // b_max 6, tau 0.75, d_margin 2, margin 2, b_lead 7, u = 5.556 m/s): the outputs stop changing
    // at index 16 (min TTC 3.1597; PFS has been 1 and the deceleration 4 since index 14). The
    // second argument of the braking tail holds from index 22 on (v = 15.517, du = 9.96): there
    // X/W = 0.923 sets the share P = 0.923 (need(P)/b_comf = 9.96/(0.75 + 0.173 v)/4 = 0.73 is
    // below it), the worst PFS rise per tick b_comf (dt du/W(u) + 2e) = 1.22 m/s^2 is within the
    // ramp's 1.265, the TTC margin of the share bound at its minimum over v in [u, 15.52] is
    // 0.73 m > 0, CFS's closing distance stays below it, and the car (y = 2.45 m, 0.55 m apart
    // laterally, closing at 0.616 m/s) reaches the lane long before the ego could pass it (the
    // gate stays open). At index 21 (du = 10.34) that rise is 1.267 > 1.265. The first argument
    // alone settles this case at index 48. So the proof, tried at every index, must say
    // "settled" first at an index in [17, 22], and the outputs must equal the exhaustive run's.
    CaseSpec spec;
    spec.ego_kmh = 70.0;
    spec.cutin_kmh = 20.0;
    spec.long_dist_m = 53.8687443432887;
    spec.lat_vel_mps = 0.6159760365727667;
    const FirstSettled run = first_settled(spec, fsmh::Model::fsm);
    CHECK(run.index >= 17);
    CHECK(run.index <= 22);
    CHECK(run.exhaustive.min_ttc == Approx(3.1597).epsilon(1e-4));
}

TEST_CASE("an evasive completion beside the car settles: FSM-LC at 70 km/h past a 10 km/h cut-in", "[fast][sim]") {
    // Paper grid case 5 (the second FSM-LC row of every 5th case): ego 70 km/h, cut-in 10 km/h at
    // 78.63 m, lateral speed 1.905 m/s. From its exhaustive trace, by hand: FSM-LC escapes to the left
    // from index 35 (a_y -3 in the escape direction, here negative y), its latched completion
    // (a_y +2.3225) runs from index 43 to 53 and stops the ego at y = -2.202 m at index 54; the
    // cut-in is laterally still at y = -0.119 m from index 32. The lateral gap (|dy| - 1.9 m)
    // first exceeds 1 cm at index 49 (y = -2.032: 0.013 m), where the pass time gross/du =
    // (22.93 + 4.3)/16.67 = 1.6 s is far below 0.013 m over lat_stop_speed 1 mm/s = 13 s and PFS-LC
    // is already 1 (max_pfs 1 since index 26). The completion argument settles it there; before it,
    // the ego had to be laterally still (index 54, inert (c)). So "settled" first at an index in
    // [45, 50] (the double build; float: after 50), and the outputs equal the exhaustive run's.
    CaseSpec spec;
    spec.ego_kmh = 70.0;
    spec.cutin_kmh = 10.0;
    spec.long_dist_m = 78.62547459643926;
    spec.lat_vel_mps = 1.905142801729091;
    const FirstSettled run = first_settled(spec, fsmh::Model::fsm_lc);
    CHECK(run.index >= 45);
    if (sizeof(fsmh::real_t) == sizeof(double)) {
        CHECK(run.index <= 50);
    } else {
        // With a float scalar the argument does not apply (the controller's end of the completion and
        // the runner's drift check compare v_y in different precisions): the ego must be still first.
        CHECK(run.index >= 51);
    }
    CHECK(run.exhaustive.steered);
    CHECK(run.exhaustive.max_pfs == Approx(1.0));
}
