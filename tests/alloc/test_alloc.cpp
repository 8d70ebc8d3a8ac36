// fsmh — the controllers allocate nothing (docs/design.md: "allocates nothing after
// start-up"; lib/: "no heap"). Every allocation function is counted by
// counting_alloc.cpp; the counters are armed only around the measured loops,
// which contain no Catch macros (Catch may allocate): results go into a
// checksum and a phase histogram that are asserted afterwards.
#include <catch2/catch.hpp>

#include <array>
#include <cstdlib>
#include <new>

#include "counting_alloc.hpp"
#include "fsmh/controllers.hpp"
#include "fsmh/kinematics.hpp"
#include "fsmh/metrics.hpp"
#include "fsmh/params.hpp"
#include "fsmh_test_inputs.hpp"

namespace {

using fsmh_test::Driver;

constexpr std::uint32_t kSteps = 100000U;

struct LoopResult {
    fsmh_alloc::Counts counts;
    std::uint64_t checksum;
    std::array<std::uint32_t, 6> phases;
};

/// reset + kSteps closed-loop steps with the counters armed. Nothing in here
/// may allocate: the input stream and the instance are plain data.
LoopResult measured_loop(const fsmh::Setup& setup, Driver d, std::uint64_t seed) {
    fsmh_test::InputStream stream(seed);  // constructed before arming: plain data anyway
    fsmh_test::Instance inst(d);
    LoopResult r{};
    r.checksum = 0xCBF29CE484222325ULL;
    fsmh_alloc::clear();
    {
        const fsmh_alloc::ArmedScope armed;
        inst.reset();
        for (std::uint32_t i = 0; i < kSteps; ++i) {
            const fsmh::Perception in = stream.next();
            const fsmh::Command c = inst.step(setup, in);
            stream.feedback(c);
            r.checksum = fsmh_test::fnv1a(c, r.checksum);
            const auto p = static_cast<std::size_t>(c.phase);
            if (p < r.phases.size()) {
                ++r.phases[p];
            }
        }
    }
    r.counts = fsmh_alloc::counts();
    return r;
}

std::uint32_t phase_count(const LoopResult& r, fsmh::Phase p) { return r.phases[static_cast<std::size_t>(p)]; }

void require_no_allocation(const fsmh_alloc::Counts& c) {
    CHECK(c.news == 0U);
    CHECK(c.deletes == 0U);
    CHECK(c.mallocs == 0U);
    CHECK(c.frees == 0U);
}

struct alignas(64) OverAligned {
    unsigned char bytes[64];
};

}  // namespace

TEST_CASE("the counters see deliberate allocations", "[alloc]") {
    SECTION("new int and delete") {
        fsmh_alloc::clear();
        {
            const fsmh_alloc::ArmedScope armed;
            int* volatile p = new int(42);  // volatile: the allocation cannot be elided
            delete p;
        }
        const fsmh_alloc::Counts c = fsmh_alloc::counts();
        CHECK(c.news == 1U);
        CHECK(c.deletes == 1U);
    }
    SECTION("new[], nothrow new and over-aligned new") {
        fsmh_alloc::clear();
        {
            const fsmh_alloc::ArmedScope armed;
            int* volatile a = new int[16];
            delete[] a;
            int* volatile n = new (std::nothrow) int(7);
            delete n;
            OverAligned* volatile o = new OverAligned();
            delete o;
        }
        const fsmh_alloc::Counts c = fsmh_alloc::counts();
        CHECK(c.news == 3U);
        CHECK(c.deletes == 3U);
    }
    SECTION("malloc, calloc, realloc and free") {
        fsmh_alloc::clear();
        {
            const fsmh_alloc::ArmedScope armed;
            void* volatile m = std::malloc(32U);
            void* volatile z = std::calloc(4U, 8U);
            void* volatile g = std::realloc(m, 64U);
            std::free(g);
            std::free(z);
        }
        const fsmh_alloc::Counts c = fsmh_alloc::counts();
        CHECK(c.mallocs == 3U);
        CHECK(c.frees == 2U);
    }
    SECTION("nothing is counted while disarmed") {
        fsmh_alloc::clear();
        REQUIRE_FALSE(fsmh_alloc::armed());
        int* volatile p = new int(1);
        delete p;
        void* volatile m = std::malloc(8U);
        std::free(m);
        CHECK(fsmh_alloc::counts().total() == 0U);
    }
}

TEST_CASE("100,000 steps of each controller allocate nothing", "[alloc]") {
    struct Case {
        const char* name;
        fsmh::Params params;
    };
    fsmh::Params ramped{};
    ramped.fsm_h_brake_rise_limited = 1U;
    fsmh::Params immediate = fsmh::params_jrc();
    immediate.risk_rule = fsmh::RiskRule::immediate;
    const std::array<Case, 4> cases{{{"default", fsmh::Params{}},
                                     {"jrc", fsmh::params_jrc()},
                                     {"fsm_h ramped", ramped},
                                     {"jrc, immediate risk", immediate}}};
    for (const Case& cs : cases) {
        fsmh::Setup setup{};
        REQUIRE(fsmh::prepare(cs.params, setup).status == fsmh::Status::ok);
        for (const Driver d : fsmh_test::kAllDrivers) {
            INFO("params " << cs.name << ", controller " << fsmh_test::driver_name(d));
            const LoopResult r = measured_loop(setup, d, 0x5EEDULL + static_cast<std::uint64_t>(d));
            require_no_allocation(r.counts);
            CHECK(r.checksum != 0xCBF29CE484222325ULL);
            // The loop must have run the fault paths and the reactions, not just idled.
            CHECK(phase_count(r, fsmh::Phase::fault) > 0U);
            CHECK(phase_count(r, fsmh::Phase::nominal) > 0U);
            CHECK(phase_count(r, fsmh::Phase::perceiving) > 0U);
            if (fsmh_test::brakes_only(d)) {
                CHECK(phase_count(r, fsmh::Phase::braking) > 0U);
            } else {
                CHECK(phase_count(r, fsmh::Phase::lane_check) > 0U);
                CHECK(phase_count(r, fsmh::Phase::evasive) > 0U);
            }
        }
    }
}

TEST_CASE("an invalid Setup's fail-safe path allocates nothing", "[alloc]") {
    fsmh::Params bad{};
    bad.dt_s = fsmh::R(0.0);
    fsmh::Setup setup{};
    REQUIRE(fsmh::prepare(bad, setup).status != fsmh::Status::ok);
    for (const Driver d : fsmh_test::kAllDrivers) {
        INFO("controller " << fsmh_test::driver_name(d));
        const LoopResult r = measured_loop(setup, d, 77U);
        require_no_allocation(r.counts);
        CHECK(phase_count(r, fsmh::Phase::fault) == kSteps);
    }
}

TEST_CASE("preparing parameters and the pure functions allocate nothing", "[alloc]") {
    std::uint64_t sink = 0U;
    fsmh::Setup setup{};
    fsmh_alloc::clear();
    {
        const fsmh_alloc::ArmedScope armed;
        const std::array<fsmh::Params, 3> sets{{fsmh::Params{}, fsmh::params_jrc(), fsmh::params_paper()}};
        for (const fsmh::Params& p : sets) {
            const fsmh::ValidationResult v = fsmh::validate(p);
            sink += static_cast<std::uint64_t>(v.status) + static_cast<std::uint64_t>(v.field[0] != '\0');
            sink += static_cast<std::uint64_t>(fsmh::prepare(p, setup).status);
        }
        fsmh::Params bad{};
        bad.a_y_comf_mps2 = bad.a_y_evasive_mps2;  // cross-field rule broken
        sink += static_cast<std::uint64_t>(fsmh::validate(bad).status);
        sink += static_cast<std::uint64_t>(fsmh::delay_to_ticks(fsmh::R(0.5), fsmh::R(0.1), fsmh::DelayCounting::jrc_float));
        fsmh_test::XorShift64 rng(3U);
        for (int i = 0; i < 10000; ++i) {
            const fsmh::real_t a = fsmh_test::r(rng.uniform(-5.0, 60.0));
            const fsmh::real_t b = fsmh_test::r(rng.uniform(-5.0, 60.0));
            const fsmh::real_t g = fsmh_test::r(rng.uniform(-10.0, 120.0));
            const fsmh::Metric m1 = fsmh::pfs_metric(setup.params, a, b, g);
            const fsmh::Metric m2 = fsmh::cfs_metric(setup.params, a, b, fsmh::R(-2.0), g);
            const fsmh::Metric m3 = fsmh::pfs_lc_metric(setup, a, b, g);
            const fsmh::Metric m4 = fsmh::cfs_lc_positive_metric(setup.params, a, b, g, fsmh::R(1.5), fsmh::R(0.5));
            const fsmh::Metric m5 = fsmh::cfs_lc_completion_metric(setup.params, fsmh::R(0.4), fsmh::R(1.0), fsmh::R(2.0));
            const fsmh::Perception in = fsmh_test::cut_in_perception(static_cast<double>(a), static_cast<double>(b),
                                                                     static_cast<double>(g), 1.0, -0.5);
            const fsmh::RuleCheck k1 = fsmh::cc_driver_check(setup.params, in);
            const fsmh::RuleCheck k2 = fsmh::rss_check(setup.params, in);
            const fsmh::RuleCheck k3 = fsmh::reg157_check(setup.params, in);
            const fsmh::real_t d = fsmh::rss_longitudinal_safe_distance_m(setup.params, a, b) +
                                   fsmh::rss_lateral_safe_distance_m(setup.params, b);
            sink = fsmh_test::fnv1a(k1, sink);
            sink = fsmh_test::fnv1a(k2, sink);
            sink = fsmh_test::fnv1a(k3, sink);
            sink = fsmh_test::fnv1a(d, sink);
            const fsmh::real_t t = fsmh::lane_change_time_s(fsmh::R(3.5), fsmh::R(3.0), fsmh::R(10.0)) +
                                   fsmh::time_to_cover_s(a, b, fsmh::R(5.0), fsmh::R(10.0)) +
                                   fsmh::lateral_stop_distance_m(b, fsmh::R(3.0), fsmh::R(10.0)) +
                                   fsmh::lateral_stop_distance_from_accel_m(b, fsmh::R(2.0), fsmh::R(3.0), fsmh::R(10.0));
            const fsmh::LateralProfile stop = fsmh::lateral_stop_profile(b, fsmh::R(2.0), g, fsmh::R(5.0), fsmh::R(10.0));
            const fsmh::LateralProfile ramp = fsmh::lateral_ramp_profile(fsmh::R(1.0), a, fsmh::R(10.0));
            sink = fsmh_test::fnv1a(fsmh::lateral_profile_at(stop, fsmh::R(0.1)), sink);
            sink = fsmh_test::fnv1a(fsmh::lateral_profile_at(ramp, fsmh::R(0.1)), sink);
            sink = fsmh_test::fnv1a(m1, sink);
            sink = fsmh_test::fnv1a(m2, sink);
            sink = fsmh_test::fnv1a(m3, sink);
            sink = fsmh_test::fnv1a(m4, sink);
            sink = fsmh_test::fnv1a(m5, sink);
            sink = fsmh_test::fnv1a(t, sink);
        }
        sink += static_cast<std::uint64_t>(fsmh::model_name(fsmh::Model::fsm_h)[0]);
        sink += static_cast<std::uint64_t>(fsmh::model_name(fsmh::Model::reg157)[0]);
        sink += static_cast<std::uint64_t>(fsmh::params_for_model(fsmh::params_jrc(), fsmh::Model::cc_driver).tau_counting);
        sink += static_cast<std::uint64_t>(fsmh::phase_name(fsmh::Phase::evasive)[0]);
    }
    require_no_allocation(fsmh_alloc::counts());
    CHECK(sink != 0U);
    CHECK(setup.valid == 1U);
}
