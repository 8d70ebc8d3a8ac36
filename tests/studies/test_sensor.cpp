// Unit tests of the imperfect sensor (sim_host/include/fsmh_sim/sensor.hpp): latency, Gaussian noise,
// dropouts, determinism from the case key, common random numbers, the clamping to the Perception's
// ranges, and the --sensor syntax. Expected values come from the sensor's definition (the header) and
// from the normal distribution and the dropout process worked out by hand, never from a run.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh_sim/sensor.hpp"

using fsmh_sim::CaseSpec;
using fsmh_sim::Sensor;
using fsmh_sim::SensorSpec;

namespace {

/// The reference scenarios' perception: one target 50 m ahead at 20 m/s, the ego at 25 m/s.
fsmh::Perception truth_at(int t) {
    fsmh::Perception p{};
    p.ego_speed_mps = fsmh::R(25.0);
    p.ego_accel_mps2 = fsmh::R(0.0);
    p.ego_lat_pos_m = fsmh::R(0.0);
    p.ego_lat_speed_mps = fsmh::R(0.0);
    p.objects[0].valid = 1U;
    p.objects[0].rel_x_m = static_cast<fsmh::real_t>(50.0 + 0.0 * t);
    p.objects[0].rel_y_m = fsmh::R(1.5);
    p.objects[0].speed_mps = fsmh::R(20.0);
    p.objects[0].lat_speed_mps = fsmh::R(-0.5);
    p.objects[0].length_m = fsmh::R(4.3);
    p.objects[0].width_m = fsmh::R(1.9);
    p.left_lane_free = 1U;
    p.right_lane_free = 1U;
    return p;
}

SensorSpec spec_of(const std::string& text) {
    SensorSpec s;
    std::string error;
    INFO(text);
    REQUIRE(fsmh_sim::parse_sensor(text, s, error));
    return s;
}

double D(fsmh::real_t v) { return static_cast<double>(v); }

struct Moments {
    double mean = 0.0;
    double sd = 0.0;
    double within_one_sd = 0.0;  ///< fraction of |x - 0| <= sigma
};

Moments moments(const std::vector<double>& deviations, double sigma) {
    Moments m;
    for (const double d : deviations) {
        m.mean += d;
        m.within_one_sd += (std::fabs(d) <= sigma) ? 1.0 : 0.0;
    }
    const auto n = static_cast<double>(deviations.size());
    m.mean /= n;
    for (const double d : deviations) {
        m.sd += (d - m.mean) * (d - m.mean);
    }
    m.sd = std::sqrt(m.sd / (n - 1.0));
    m.within_one_sd /= n;
    return m;
}

}  // namespace

TEST_CASE("sensor: the ideal sensor hands the truth through unchanged", "[sensor]") {
    const SensorSpec ideal;
    CHECK_FALSE(ideal.active());
    Sensor s;
    s.start(ideal, 12345U);
    for (int t = 0; t < 50; ++t) {
        fsmh::Perception truth = truth_at(t);
        truth.objects[0].rel_x_m = static_cast<fsmh::real_t>(100.0 - t);
        const fsmh::Perception& seen = s.see(truth);
        CHECK(std::memcmp(&seen, &truth, sizeof(truth)) == 0);
    }
}

TEST_CASE("sensor: latency k shows the measurement of k calls before (the first one until then)", "[sensor]") {
    for (const int k : {1, 3, 50}) {
        for (const int delay_ego : {1, 0}) {
            INFO("latency " << k << " delay_ego " << delay_ego);
            SensorSpec spec = spec_of("latency=" + std::to_string(k) + ",delay_ego=" + std::to_string(delay_ego));
            CHECK(spec.active());
            Sensor s;
            s.start(spec, 7U);
            for (int t = 0; t < 200; ++t) {
                fsmh::Perception truth = truth_at(t);
                truth.objects[0].rel_x_m = static_cast<fsmh::real_t>(1000.0 - t);  // call t's own value
                truth.ego_speed_mps = static_cast<fsmh::real_t>(0.25 * t);
                truth.ego_lat_pos_m = static_cast<fsmh::real_t>(0.01 * t);
                const fsmh::Perception& seen = s.see(truth);
                const int old = std::max(t - k, 0);
                CHECK(D(seen.objects[0].rel_x_m) == Approx(1000.0 - old).margin(0.0));
                const int ego_t = (delay_ego != 0) ? old : t;
                CHECK(D(seen.ego_speed_mps) == Approx(static_cast<double>(static_cast<fsmh::real_t>(0.25 * ego_t))).margin(0.0));
                CHECK(D(seen.ego_lat_pos_m) == Approx(static_cast<double>(static_cast<fsmh::real_t>(0.01 * ego_t))).margin(0.0));
            }
        }
    }
}

TEST_CASE("sensor: Gaussian noise has mean 0 and the given sigma, on its own quantity only", "[sensor]") {
    struct Probe {
        const char* key;
        double sigma;
        double fsmh::Perception::*ego;           // or
        fsmh::real_t fsmh::Object::*object;
    };
    // n = 40,000 draws: the sample mean's standard error is sigma/200, the sample sd's about
    // sigma/283; the tolerances below are 5 of them. P(|z| <= 1) = 0.682689 (erf(1/sqrt 2)), its
    // standard error sqrt(0.68 * 0.32 / n) = 0.0023.
    const Probe probes[] = {
        {"sigma_x", 0.5, nullptr, &fsmh::Object::rel_x_m},
        {"sigma_y", 0.2, nullptr, &fsmh::Object::rel_y_m},
        {"sigma_v", 0.3, nullptr, &fsmh::Object::speed_mps},
        {"sigma_vy", 0.1, nullptr, &fsmh::Object::lat_speed_mps},
        {"sigma_ego", 0.4, nullptr, nullptr},
    };
    const int n = 40000;
    for (const Probe& p : probes) {
        INFO(p.key);
        Sensor s;
        s.start(spec_of(std::string(p.key) + "=" + std::to_string(p.sigma)), 99U);
        std::vector<double> dev;
        const fsmh::Perception truth = truth_at(0);
        for (int t = 0; t < n; ++t) {
            const fsmh::Perception& seen = s.see(truth);
            if (p.object != nullptr) {
                dev.push_back(D(seen.objects[0].*(p.object)) - D(truth.objects[0].*(p.object)));
                CHECK(D(seen.ego_speed_mps) == Approx(25.0).margin(0.0));
            } else {
                dev.push_back(D(seen.ego_speed_mps) - D(truth.ego_speed_mps));
                CHECK(D(seen.objects[0].rel_x_m) == Approx(50.0).margin(0.0));
            }
            // Quantities without a sigma stay exact.
            for (auto m : {&fsmh::Object::rel_x_m, &fsmh::Object::rel_y_m, &fsmh::Object::speed_mps,
                           &fsmh::Object::lat_speed_mps}) {
                if (m != p.object) {
                    REQUIRE(D(seen.objects[0].*m) == Approx(D(truth.objects[0].*m)).margin(0.0));
                }
            }
            REQUIRE(seen.objects[0].valid == 1U);
        }
        const Moments m = moments(dev, p.sigma);
#if defined(FSMH_SCALAR_FLOAT)
        const double quantum = 1e-5;  // float's resolution of 50 m: the sd still holds to its 5 SE
#else
        const double quantum = 0.0;
#endif
        CHECK(std::fabs(m.mean) < 5.0 * p.sigma / 200.0 + quantum);
        CHECK(std::fabs(m.sd - p.sigma) < 5.0 * p.sigma / 283.0 + quantum);
        CHECK(std::fabs(m.within_one_sd - 0.682689) < 5.0 * 0.0023);
    }
}

TEST_CASE("sensor: dropouts: the expected share of missing calls, in runs of dropout_ticks", "[sensor]") {
    // A call outside a dropout starts one with probability p, lasting L calls (itself included): a
    // renewal process with on-runs of mean (1 - p)/p calls and off-runs of L, so the missing share is
    // L / (L + (1 - p)/p) = p L / (1 - p + p L). p = 0.05, L = 3: 0.15 / 1.1 = 0.136364; p = 0.2, L = 1: 0.2.
    struct Case {
        double p;
        int ticks;
        double share;
    };
    for (const Case c : {Case{0.05, 3, 0.15 / 1.1}, Case{0.2, 1, 0.2}, Case{0.01, 10, 0.1 / 1.09}}) {
        INFO("p " << c.p << " L " << c.ticks);
        Sensor s;
        s.start(spec_of("dropout=" + std::to_string(c.p) + ",dropout_ticks=" + std::to_string(c.ticks)), 5U);
        const int n = 200000;
        int missing = 0;
        int run = 0;
        bool runs_ok = true;
        for (int t = 0; t < n; ++t) {
            const fsmh::Perception& seen = s.see(truth_at(t));
            if (seen.objects[0].valid == 0U) {
                ++missing;
                ++run;
                // Absent: its other fields are ignored by the library; the sensor leaves them as measured.
            } else {
                runs_ok = runs_ok && (run % c.ticks == 0);  // back-to-back dropouts join into multiples of L
                run = 0;
            }
        }
        CHECK(runs_ok);
        CHECK(std::fabs(static_cast<double>(missing) / n - c.share) < 0.01);
    }
    // An absent truth stays absent, and a dropout never invents an object.
    Sensor s;
    s.start(spec_of("dropout=0.5,sigma_x=1"), 5U);
    fsmh::Perception none = truth_at(0);
    none.objects[0].valid = 0U;
    for (int t = 0; t < 100; ++t) {
        CHECK(s.see(none).objects[0].valid == 0U);
    }
}

TEST_CASE("sensor: the same case key and seed give the same noise, another key or seed other noise", "[sensor]") {
    const SensorSpec spec = spec_of("latency=2,sigma_x=0.2,sigma_v=0.1,dropout=0.05");
    auto run = [&](const SensorSpec& sp, std::uint64_t key) {
        Sensor s;
        s.start(sp, key);
        std::vector<double> out;
        for (int t = 0; t < 400; ++t) {
            const fsmh::Perception& seen = s.see(truth_at(t));
            out.push_back(seen.objects[0].valid ? D(seen.objects[0].rel_x_m) : -1.0);
            out.push_back(D(seen.objects[0].speed_mps));
        }
        return out;
    };
    const std::vector<double> a = run(spec, 42U);
    CHECK(a == run(spec, 42U));
    CHECK(a != run(spec, 43U));
    SensorSpec other_seed = spec;
    other_seed.seed = 1U;
    CHECK(a != run(other_seed, 42U));
    // A sensor restarted for the same case repeats it (a worker reuses its sensors from case to case).
    Sensor s;
    s.start(spec, 42U);
    for (int t = 0; t < 77; ++t) {
        (void)s.see(truth_at(t));
    }
    s.start(spec, 42U);
    CHECK(D(s.see(truth_at(0)).objects[0].rel_x_m) == Approx(a[0]).margin(0.0));
}

TEST_CASE("sensor: common random numbers: a quantity's noise does not depend on the other sigmas", "[sensor]") {
    Sensor only_x;
    Sensor x_and_more;
    only_x.start(spec_of("sigma_x=0.3"), 11U);
    x_and_more.start(spec_of("sigma_x=0.3,sigma_v=1,sigma_ego=0.5,sigma_y=0.1"), 11U);
    for (int t = 0; t < 300; ++t) {
        const fsmh::Perception a = only_x.see(truth_at(t));
        const fsmh::Perception b = x_and_more.see(truth_at(t));
        REQUIRE(D(a.objects[0].rel_x_m) == Approx(D(b.objects[0].rel_x_m)).margin(0.0));
    }
}

TEST_CASE("sensor: noisy values stay in the Perception's ranges, so noise alone makes no fault", "[sensor]") {
    Sensor s;
    s.start(spec_of("sigma_v=5,sigma_ego=5,sigma_x=5,sigma_vy=5"), 3U);
    fsmh::Setup setup{};
    REQUIRE(fsmh::prepare(fsmh::params_paper(), setup).status == fsmh::Status::ok);
    fsmh::fsm_h::State state{};
    fsmh::fsm_h::reset(state);
    int negative = 0;
    for (int t = 0; t < 5000; ++t) {
        fsmh::Perception truth = truth_at(t);
        truth.ego_speed_mps = fsmh::R(0.5);  // near 0: half the raw draws would be negative
        truth.objects[0].speed_mps = fsmh::R(0.5);
        truth.objects[0].rel_x_m = fsmh::R(998.0);  // near the 1000 m edge
        truth.objects[0].lat_speed_mps = fsmh::R(19.0);  // near the 20 m/s edge
        const fsmh::Perception& seen = s.see(truth);
        negative += (D(seen.ego_speed_mps) <= 0.0) ? 1 : 0;
        REQUIRE(D(seen.ego_speed_mps) >= 0.0);
        REQUIRE(D(seen.objects[0].speed_mps) >= 0.0);
        REQUIRE(D(seen.objects[0].rel_x_m) <= 1000.0);
        REQUIRE(D(seen.objects[0].lat_speed_mps) <= 20.0);
        const fsmh::Command cmd = fsmh::fsm_h::step(setup, seen, state);
        REQUIRE(cmd.faults == 0U);
    }
    CHECK(negative > 1000);  // the clamp was exercised (P(z < -0.1) = 0.46 of 5000)
}

TEST_CASE("sensor: --sensor syntax and limits", "[sensor]") {
    const SensorSpec s = spec_of("latency=2,sigma_x=0.2,sigma_v=0.1,dropout=0.05");
    CHECK(s.latency_ticks == 2);
    CHECK(s.sigma_x_m == Approx(0.2).margin(0.0));
    CHECK(s.sigma_v_mps == Approx(0.1).margin(0.0));
    CHECK(s.dropout_prob == Approx(0.05).margin(0.0));
    CHECK(s.dropout_ticks == 3);  // the default
    CHECK(s.delay_ego == 1);
    CHECK(s.seed == 0U);
    CHECK(fsmh_sim::sensor_json(s) ==
          "{\"latency_ticks\": 2, \"sigma_x_m\": 0.2, \"sigma_y_m\": 0, \"sigma_v_mps\": 0.1, \"sigma_vy_mps\": 0, "
          "\"sigma_ego_mps\": 0, \"dropout_prob\": 0.05, \"dropout_ticks\": 3, \"delay_ego\": 1, \"seed\": 0}");
    struct Bad {
        const char* text;
        const char* message;
    };
    const Bad bad[] = {
        {"", "--sensor needs KEY=VALUE[,KEY=VALUE...], e.g. latency=2,sigma_x=0.2,sigma_v=0.1,dropout=0.05"},
        {"latency", "--sensor item 'latency' is not KEY=VALUE"},
        {"latency=2,", "--sensor item '' is not KEY=VALUE"},
        {"noise=1", "unknown sensor setting 'noise' (latency, sigma_x, sigma_y, sigma_v, sigma_vy, sigma_ego, dropout, "
                    "dropout_ticks, delay_ego, seed)"},
        {"latency=2,latency=3", "--sensor names 'latency' twice"},
        {"sigma_x=fast", "--sensor sigma_x needs a number, not 'fast'"},
        {"latency=2.5", "sensor latency = 2.5 is not a whole number in [0, 50] ticks"},
        {"latency=51", "sensor latency = 51 is not a whole number in [0, 50] ticks"},
        {"dropout=1.5", "sensor dropout = 1.5 is not a number in [0, 1]"},
        {"sigma_v=-0.1", "sensor sigma_v = -0.1 is not a number in [0, 100] m/s"},
        {"sigma_x=nan", "sensor sigma_x = nan is not a number in [0, 100] m"},
        {"dropout_ticks=0", "sensor dropout_ticks = 0 is not a whole number in [1, 1000] ticks"},
        {"delay_ego=2", "sensor delay_ego = 2 is not a whole number in [0, 1]"},
    };
    for (const Bad& b : bad) {
        INFO(b.text);
        SensorSpec out;
        std::string error;
        CHECK_FALSE(fsmh_sim::parse_sensor(b.text, out, error));
        CHECK(error == b.message);
    }
}

TEST_CASE("case_key: the case's values decide it, not its place in a list", "[sensor]") {
    CaseSpec a;
    a.ego_kmh = 100.0;
    a.cutin_kmh = 60.0;
    a.long_dist_m = 40.0;
    a.lat_vel_mps = 1.0;
    CaseSpec b = a;
    CHECK(fsmh_sim::case_key(fsmh_sim::ScenarioKind::cut_in, a) == fsmh_sim::case_key(fsmh_sim::ScenarioKind::cut_in, b));
    b.long_dist_m = std::nextafter(40.0, 41.0);  // one ulp
    CHECK(fsmh_sim::case_key(fsmh_sim::ScenarioKind::cut_in, a) != fsmh_sim::case_key(fsmh_sim::ScenarioKind::cut_in, b));
    CHECK(fsmh_sim::case_key(fsmh_sim::ScenarioKind::cut_in, a) != fsmh_sim::case_key(fsmh_sim::ScenarioKind::cut_out, a));
}
