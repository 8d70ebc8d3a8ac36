// fsmh-sim — the fast path through a reaction's wait (CaseRunner::run_reaction_wait): the ticks
// after a fuzzy model's trigger that command a_x = a_y = 0 whatever the metrics say are run without
// the controller, and the case's outcome must be the tick-by-tick one bit for bit, whether the wait's
// last (stepped) tick bounds the metrics of the ticks run or they are stepped afterwards. The sweep
// itself is compared byte for byte with the exhaustive path by test_fast_path.cpp.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh_sim/grids.hpp"
#include "fsmh_sim/scenario.hpp"
#include "fsmh_test_thin.hpp"

namespace {

using fsmh_sim::CaseRunner;
using fsmh_sim::CaseSpec;

struct WaitRun {
    fsmh_sim::CaseResult fast;
    fsmh_sim::CaseResult exhaustive;
    CaseRunner::WaitStats stats;
    bool rerun = false;
};

fsmh::Setup setup_for(const fsmh_sim::SimConfig& config) {
    fsmh::Setup setup{};
    REQUIRE(fsmh::prepare(fsmh_sim::params_for(config), setup).status == fsmh::Status::ok);
    return setup;
}

/// The sweep's fast loop for one case (sweep.cpp, without the settle proof), and the exhaustive run.
WaitRun run_with_waits(const CaseSpec& spec, fsmh::Model model, std::int32_t rate_hz = 10,
                       double sensor_range_m = 500.0) {
    fsmh_sim::SimConfig config;
    config.model = model;
    config.rate_hz = rate_hz;
    config.sensor_range_m = sensor_range_m;
    const fsmh::Setup setup = setup_for(config);
    fsmh::AnyState state{};
    fsmh::reset(state, model);
    CaseRunner runner(spec, config, nullptr);
    (void)runner.skip_quiet_prefix();
    WaitRun out;
    while (!runner.done() && !out.rerun) {
        const fsmh::Command command = fsmh::step(setup, runner.perception(), state);
        runner.apply(command);
        out.rerun = (runner.run_reaction_wait(setup, state, command) == CaseRunner::TauRun::rerun);
    }
    out.stats = runner.wait_stats();
    out.fast = runner.finish();
    out.exhaustive = fsmh_sim::run_case_ideal(spec, config);
    return out;
}

void require_same_outcome(const WaitRun& run) {
    // Bit for bit, as the written outputs compare them.
    const auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    const fsmh_sim::CaseResult& f = run.fast;
    const fsmh_sim::CaseResult& x = run.exhaustive;
    CHECK_FALSE(run.rerun);
    CHECK(f.crash == x.crash);
    CHECK(f.crash_step == x.crash_step);
    CHECK(f.react_step == x.react_step);
    CHECK(f.steered == x.steered);
    CHECK(f.switch_step == x.switch_step);
    CHECK(same(f.max_pfs, x.max_pfs));
    CHECK(same(f.max_cfs, x.max_cfs));
    CHECK(same(f.min_ttc, x.min_ttc));
    CHECK(same(f.min_brake_ax, x.min_brake_ax));
    CHECK(same(f.impact_speed_ego, x.impact_speed_ego));
    CHECK(f.ay_sign_changes_max == x.ay_sign_changes_max);
    CHECK(f.lat_drift == x.lat_drift);
    CHECK(f.faults_seen == x.faults_seen);
    CHECK(f.end_step == x.end_step);
}

CaseSpec cut_in(double ego_kmh, double cutin_kmh, double long_dist_m, double lat_vel_mps) {
    CaseSpec spec;
    spec.ego_kmh = ego_kmh;
    spec.cutin_kmh = cutin_kmh;
    spec.long_dist_m = long_dist_m;
    spec.lat_vel_mps = lat_vel_mps;
    return spec;
}

/// Paper grid case 264: ego 70 km/h, a 20 km/h cut-in at 53.87 m, lateral speed 0.616 m/s.
CaseSpec case_264() { return cut_in(70.0, 20.0, 53.8687443432887, 0.6159760365727667); }

}  // namespace

TEST_CASE("a reaction's wait runs without the controller: 6 ticks of the FSM and FSM-H, 11 of FSM-LC at 10 Hz",
          "[fast][sim]") {
    // By hand, paper parameters at dt 0.1 s: tau 0.75 s is 8 ticks (0.75/0.1 = 7.5, counted up; the
    // JRC counter 0.75 - 7 x 0.1 = 0.05 is still positive after 7), the lane check 0.5 s is 5. After
    // the trigger tick 7 ticks of tau remain; FSM-LC waits through the 5 of the lane check as well
    // (12). The last of them is stepped: 6, 6 and 11 ticks run. In case 264 the car is 0.55 m from
    // the ego's lane when the models trigger and reaches it long before the ego could pass it, so
    // the threat gate stays open: the last tick bounds the others, nothing is stepped again (but the
    // FSM's with a float scalar).
    const CaseSpec spec = case_264();
    struct Expect {
        fsmh::Model model;
        std::int32_t ticks;
    };
    for (const Expect& e : {Expect{fsmh::Model::fsm, 6}, Expect{fsmh::Model::fsm_lc, 11}, Expect{fsmh::Model::fsm_h, 6}}) {
        INFO(fsmh::model_name(e.model));
        const WaitRun run = run_with_waits(spec, e.model);
        CHECK(run.stats.waits == 1);
        CHECK(run.stats.ticks_run == e.ticks);
        // With a float scalar the FSM's waits are always stepped afterwards (fast_path_tau.cpp).
        const bool float_fsm = (sizeof(fsmh::real_t) != sizeof(double)) && (e.model == fsmh::Model::fsm);
        CHECK(run.stats.replays == (float_fsm ? 1 : 0));
        require_same_outcome(run);
    }
}

TEST_CASE("FSM-H's lane check runs without the controller while PFS is 1 and CFS-LC stays at max_cfs", "[fast][sim]") {
    // Case 264 from its tick-by-tick trace (fsmh-sim case --trace): FSM-H triggers at index 3, tau
    // runs to index 10, the lane check brakes from index 11 with a_x = -PFS b_comf: PFS is 1 (unsafe
    // branch) at 11 and 12, 0.992 (ramp) at 13; CFS-LC is 0 (safe) throughout and max_cfs 0. So the
    // lane check's first 2 ticks are run without the controller (a_x = -4 exactly), then it steps.
    // The double build's margins only: with a float scalar none is run.
    const WaitRun run = run_with_waits(case_264(), fsmh::Model::fsm_h);
    CHECK(run.stats.waits == 1);
    CHECK(run.stats.lane_ticks_run == ((sizeof(fsmh::real_t) == sizeof(double)) ? 2 : 0));
    CHECK(run.exhaustive.min_brake_ax == Approx(-4.0));
    require_same_outcome(run);
}

TEST_CASE("FSM-H's lane check stops running without the controller where the car leaves the sensor's range",
          "[fast][sim]") {
    // Ego 100 km/h, a 110 km/h cut-in 6 m ahead at 2 m/s: from the tick-by-tick trace, FSM-H triggers at
    // index 22 and brakes through its lane check (indices 30-34) with PFS 1 while the faster car pulls
    // away, rel_x 14.74, 15.06, 15.42, 15.82, 16.26 m. With the sensor's range at 15.2 m the car is not
    // reported from index 32 on: the controller then sees no object (PFS 0, a_x = -0). Only indices 30
    // and 31 may be run without it, and the outcome must be the tick-by-tick one.
    const CaseSpec spec = cut_in(100.0, 110.0, 6.0, 2.0);
    const WaitRun run = run_with_waits(spec, fsmh::Model::fsm_h, 10, 15.2);
    CHECK(run.stats.lane_ticks_run == ((sizeof(fsmh::real_t) == sizeof(double)) ? 2 : 0));
    require_same_outcome(run);
}

TEST_CASE("a reaction's wait at 100 Hz runs tau's ticks but the trigger's and the last", "[fast][sim]") {
    // tau 0.75 s at dt 0.01 s: 75 ticks with exact counting (FSM-LC, FSM-H), the lane check 50; the
    // Setup's own counts are used for the FSM, whose paper set counts like the reference.
    const CaseSpec spec = case_264();
    for (const fsmh::Model model : {fsmh::Model::fsm, fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
        INFO(fsmh::model_name(model));
        fsmh_sim::SimConfig config;
        config.model = model;
        config.rate_hz = 100;
        const fsmh::Setup setup = setup_for(config);
        if (model != fsmh::Model::fsm) {
            CHECK(setup.tau_ticks == 75);
            CHECK(setup.lane_check_ticks == 50);
        }
        const std::int32_t expected =
            (setup.tau_ticks - 2) + ((model == fsmh::Model::fsm_lc) ? setup.lane_check_ticks : 0);
        const WaitRun run = run_with_waits(spec, model, 100);
        CHECK(run.stats.waits == 1);
        CHECK(run.stats.ticks_run == expected);
        require_same_outcome(run);
    }
}

TEST_CASE("a wait whose last tick does not bound the others is stepped afterwards, same outcome", "[fast][sim]") {
    // Paper grid case 25920: ego 100 km/h, a 10 km/h cut-in only 8.54 m ahead at 2.22 m/s laterally.
    // Every model triggers at index 14 (PFS 1) and the ego passes the car beside it within tau: at
    // index 21, the wait's last tick for the FSM and FSM-H, the car's centre is 2.16 m behind the
    // ego's (gate_ahead, every metric 0; FSM-LC's last tick, 26, likewise), so that tick bounds
    // nothing and every tick run is stepped afterwards on a copy of the controller's state. (The
    // replay does not raise max_pfs here: it is 1 from the trigger on. The seeded random cases of
    // test_fast_path.cpp fail when the replay's maxima are dropped.)
    const CaseSpec spec = cut_in(100.0, 10.0, 8.5433296055407304, 2.2213664539048059);
    for (const fsmh::Model model : {fsmh::Model::fsm, fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
        INFO(fsmh::model_name(model));
        const WaitRun run = run_with_waits(spec, model);
        CHECK(run.stats.waits == 1);
        CHECK(run.stats.replays == 1);
        require_same_outcome(run);
    }
}

TEST_CASE("a wait the controller disagrees with asks for the case to be run again tick by tick", "[fast][sim]") {
    // An FSM told that the tick just applied was its trigger (unsafe_ticks 1, a perceiving command
    // with PFS 0.5) while the car has changed into the ego's lane 250-300 m ahead: every metric is 0
    // there (PFS's safe distance at 100 km/h behind 60 km/h is about 100 m, CFS's about 24 m), so
    // the ticks run as perceiving would have been nominal. The wait's last tick shows it (nominal,
    // not perceiving), the replay finds the first tick nominal too, and the runner says rerun.
    const CaseSpec spec = cut_in(100.0, 60.0, 300.0, 2.0);
    fsmh_sim::SimConfig config;
    config.model = fsmh::Model::fsm;
    const fsmh::Setup setup = setup_for(config);
    fsmh::AnyState state{};
    fsmh::reset(state, config.model);
    CaseRunner runner(spec, config, nullptr);
    // Until the car is in the ego's lane and laterally still (the gate is then open by far).
    fsmh::Command command{};
    while (!runner.done() && (runner.index() < 300) &&
           !((std::fabs(runner.perception().objects[0].rel_y_m) < fsmh::R(0.5)) &&
             !(std::fabs(runner.perception().objects[0].lat_speed_mps) > fsmh::R(0.0)))) {
        command = fsmh::step(setup, runner.perception(), state);
        REQUIRE(command.phase == fsmh::Phase::nominal);
        runner.apply(command);
    }
    REQUIRE_FALSE(runner.done());
    command.phase = fsmh::Phase::perceiving;
    command.why.pfs.value = fsmh::R(0.5);
    state.fsm.unsafe_ticks = 1;
    state.fsm.reacted = 1U;
    const CaseRunner::TauRun result = runner.run_reaction_wait(setup, state, command);
    CHECK(result == CaseRunner::TauRun::rerun);
    CHECK(runner.wait_stats().ticks_run == 6);
    CHECK(runner.wait_stats().replays == 1);
}

TEST_CASE("reaction waits over a thinned paper grid: every outcome is the tick-by-tick one", "[fast][sim]") {
    // Every 97th paper case (every 776th under FSMH_TEST_THIN=8), the three fuzzy models: waits with
    // and without a replay, and cases that never trigger.
    const std::vector<CaseSpec> all = fsmh_sim::grid_paper(157);
    const std::size_t step = 97U * fsmh_test::thinning();
    std::int32_t waits = 0;
    for (std::size_t i = 0; i < all.size(); i += step) {
        for (const fsmh::Model model : {fsmh::Model::fsm, fsmh::Model::fsm_lc, fsmh::Model::fsm_h}) {
            INFO("case " << i << " " << fsmh::model_name(model));
            const WaitRun run = run_with_waits(all[i], model);
            waits += run.stats.waits;
            require_same_outcome(run);
        }
    }
    CHECK(waits > 0);
}
