// Determinism of the six controllers (FSM, FSM-LC, FSM-H; cc_driver, rss, reg157) and the
// AnyState dispatcher for each (docs/design.md "step API": same inputs, same bits; "no statics,
// no globals").
//
// Command is padding-free (static_assert in types.hpp) and value-initialised
// by every step(), so its bytes are its value: streams are compared with memcmp.
#include <catch2/catch.hpp>

#include <array>
#include <cstring>
#include <string>
#include <vector>

#include "../support/fsmh_test_inputs.hpp"
#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"

namespace {

using fsmh::Command;
using fsmh::Perception;
using fsmh_test::Driver;
using fsmh_test::Instance;

constexpr std::size_t kTicks = 10000U;

struct NamedParams {
    const char* name;
    fsmh::Params params;
};

std::vector<NamedParams> parameter_sets() {
    std::vector<NamedParams> sets;
    sets.push_back({"default", fsmh::Params{}});
    sets.push_back({"jrc", fsmh::params_jrc()});
    sets.push_back({"paper", fsmh::params_paper()});
    fsmh::Params ramped{};
    ramped.fsm_h_brake_rise_limited = 1U;
    sets.push_back({"fsm_h ramped", ramped});
    fsmh::Params ecu{};
    ecu.dt_s = fsmh::R(0.01);
    ecu.escape_side_if_centred = -1;
    sets.push_back({"dt 0.01, right", ecu});
    fsmh::Params immediate = fsmh::params_jrc();
    immediate.risk_rule = fsmh::RiskRule::immediate;  // cc_driver/reg157: the reference's plain checks
    sets.push_back({"jrc, immediate risk", immediate});
    return sets;
}

fsmh::Setup prepared(const fsmh::Params& p) {
    fsmh::Setup s{};
    const fsmh::ValidationResult v = fsmh::prepare(p, s);
    REQUIRE(v.status == fsmh::Status::ok);
    REQUIRE(s.valid == 1U);
    return s;
}

/// The input stream of one run, recorded closed loop behind a driver instance
/// (so the ego reacts as it would in a simulation), plus the driver's commands.
struct Recording {
    std::vector<Perception> inputs;
    std::vector<Command> commands;
};

Recording record(const fsmh::Setup& s, Driver d, std::uint64_t seed, std::size_t ticks) {
    Recording rec;
    rec.inputs.reserve(ticks);
    rec.commands.reserve(ticks);
    fsmh_test::InputStream stream(seed);
    Instance driver(d);
    for (std::size_t i = 0; i < ticks; ++i) {
        const Perception in = stream.next();
        const Command c = driver.step(s, in);
        stream.feedback(c);
        rec.inputs.push_back(in);
        rec.commands.push_back(c);
    }
    return rec;
}

std::vector<Command> run(const fsmh::Setup& s, Driver d, const std::vector<Perception>& inputs) {
    std::vector<Command> out;
    out.reserve(inputs.size());
    Instance inst(d);
    for (const Perception& in : inputs) {
        out.push_back(inst.step(s, in));
    }
    return out;
}

/// Index of the first command whose bytes differ, or -1.
long first_difference(const std::vector<Command>& a, const std::vector<Command>& b) {
    if (a.size() != b.size()) {
        return 0;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::memcmp(&a[i], &b[i], sizeof(Command)) != 0) {
            return static_cast<long>(i);
        }
    }
    return -1;
}

std::array<std::size_t, 6> phase_histogram(const std::vector<Command>& cmds) {
    std::array<std::size_t, 6> h{};
    for (const Command& c : cmds) {
        const auto p = static_cast<std::size_t>(c.phase);
        if (p < h.size()) {
            ++h[p];
        }
    }
    return h;
}

std::size_t count(const std::array<std::size_t, 6>& h, fsmh::Phase p) { return h[static_cast<std::size_t>(p)]; }

}  // namespace

TEST_CASE("input stream is itself deterministic and varied", "[determinism]") {
    fsmh_test::InputStream a(7U);
    fsmh_test::InputStream b(7U);
    fsmh_test::InputStream c(8U);
    std::size_t differs_from_other_seed = 0U;
    std::size_t non_finite = 0U;
    std::size_t no_target = 0U;
    for (std::size_t i = 0; i < kTicks; ++i) {
        const Perception pa = a.next();
        const Perception pb = b.next();
        const Perception pc = c.next();
        REQUIRE(std::memcmp(&pa, &pb, sizeof(Perception)) == 0);
        if (std::memcmp(&pa, &pc, sizeof(Perception)) != 0) {
            ++differs_from_other_seed;
        }
        if (!std::isfinite(pa.ego_speed_mps) || !std::isfinite(pa.objects[0].rel_x_m) ||
            !std::isfinite(pa.objects[0].speed_mps)) {
            ++non_finite;
        }
        if (pa.objects[0].valid == 0U) {
            ++no_target;
        }
    }
    CHECK(differs_from_other_seed > kTicks / 2U);
    CHECK(non_finite > 0U);
    CHECK(no_target > 0U);
    CHECK(a.episodes() > 50U);
}

TEST_CASE("two instances fed the same 10,000-tick stream give bit-identical commands", "[determinism]") {
    for (const NamedParams& np : parameter_sets()) {
        const fsmh::Setup setup = prepared(np.params);
        for (const Driver d : fsmh_test::kAllDrivers) {
            for (const std::uint64_t seed : {1ULL, 0xC0FFEEULL}) {
                INFO("params " << np.name << ", controller " << fsmh_test::driver_name(d) << ", seed " << seed);
                const Recording rec = record(setup, d, seed, kTicks);
                const std::vector<Command> a = run(setup, d, rec.inputs);
                const std::vector<Command> b = run(setup, d, rec.inputs);
                REQUIRE(a.size() == kTicks);
                CHECK(first_difference(a, b) == -1);
                // The closed-loop driver saw the same inputs: it must have answered the same too.
                CHECK(first_difference(a, rec.commands) == -1);

                // The stream must have exercised the interesting paths, or the comparison proves little.
                const std::array<std::size_t, 6> h = phase_histogram(a);
                CHECK(count(h, fsmh::Phase::fault) > 0U);
                CHECK(count(h, fsmh::Phase::nominal) > 0U);
                CHECK(count(h, fsmh::Phase::perceiving) > 0U);
                if (fsmh_test::brakes_only(d)) {
                    CHECK(count(h, fsmh::Phase::braking) > 0U);
                    CHECK(count(h, fsmh::Phase::lane_check) == 0U);
                    CHECK(count(h, fsmh::Phase::evasive) == 0U);
                } else {
                    CHECK(count(h, fsmh::Phase::lane_check) > 0U);
                    CHECK(count(h, fsmh::Phase::evasive) > 0U);
                }
                if (fsmh_test::driver_model(d) == fsmh::Model::fsm_h) {
                    CHECK(count(h, fsmh::Phase::braking) > 0U);
                }
            }
        }
    }
}

TEST_CASE("a typed controller and the AnyState dispatcher give the same bits", "[determinism]") {
    const std::array<std::array<Driver, 2>, 6> pairs{{{{Driver::fsm, Driver::any_fsm}},
                                                      {{Driver::fsm_lc, Driver::any_fsm_lc}},
                                                      {{Driver::fsm_h, Driver::any_fsm_h}},
                                                      {{Driver::cc_driver, Driver::any_cc_driver}},
                                                      {{Driver::rss, Driver::any_rss}},
                                                      {{Driver::reg157, Driver::any_reg157}}}};
    for (const NamedParams& np : parameter_sets()) {
        const fsmh::Setup setup = prepared(np.params);
        for (const auto& pair : pairs) {
            INFO("params " << np.name << ", controller " << fsmh_test::driver_name(pair[0]));
            const Recording rec = record(setup, pair[0], 99U, kTicks);
            CHECK(first_difference(run(setup, pair[0], rec.inputs), run(setup, pair[1], rec.inputs)) == -1);
        }
    }
}

TEST_CASE("interleaved instances behave as if run separately (no hidden shared state)", "[determinism]") {
    const fsmh::Setup setup_default = prepared(fsmh::Params{});
    const fsmh::Setup setup_jrc = prepared(fsmh::params_jrc());

    SECTION("A then B, tick by tick, same controller, different streams and setups") {
        for (const Driver d : fsmh_test::kAllDrivers) {
            INFO("controller " << fsmh_test::driver_name(d));
            const Recording ra = record(setup_default, d, 11U, kTicks);
            const Recording rb = record(setup_jrc, d, 22U, kTicks);
            const std::vector<Command> alone_a = run(setup_default, d, ra.inputs);
            const std::vector<Command> alone_b = run(setup_jrc, d, rb.inputs);

            Instance a(d);
            Instance b(d);
            std::vector<Command> inter_a;
            std::vector<Command> inter_b;
            inter_a.reserve(kTicks);
            inter_b.reserve(kTicks);
            for (std::size_t i = 0; i < kTicks; ++i) {
                inter_a.push_back(a.step(setup_default, ra.inputs[i]));
                inter_b.push_back(b.step(setup_jrc, rb.inputs[i]));
            }
            CHECK(first_difference(alone_a, inter_a) == -1);
            CHECK(first_difference(alone_b, inter_b) == -1);
        }
    }

    SECTION("A then B on the same stream, B one tick behind, resets of a third instance in between") {
        for (const Driver d : fsmh_test::kAllDrivers) {
            INFO("controller " << fsmh_test::driver_name(d));
            const Recording rec = record(setup_default, d, 33U, kTicks);
            const std::vector<Command> alone = run(setup_default, d, rec.inputs);

            Instance a(d);
            Instance b(d);
            Instance noise(d);
            fsmh_test::InputStream noise_inputs(44U);
            std::vector<Command> out_a;
            std::vector<Command> out_b;
            out_a.reserve(kTicks);
            out_b.reserve(kTicks);
            for (std::size_t i = 0; i < kTicks; ++i) {
                out_a.push_back(a.step(setup_default, rec.inputs[i]));
                (void)noise.step(setup_jrc, noise_inputs.next());
                if ((i % 97U) == 0U) {
                    noise.reset();
                }
                if (i > 0U) {
                    out_b.push_back(b.step(setup_default, rec.inputs[i - 1U]));
                }
            }
            out_b.push_back(b.step(setup_default, rec.inputs[kTicks - 1U]));
            CHECK(first_difference(alone, out_a) == -1);
            CHECK(first_difference(alone, out_b) == -1);
        }
    }

    SECTION("all twelve controller kinds round-robin") {
        std::vector<Recording> recs;
        std::vector<std::vector<Command>> alone;
        std::uint64_t seed = 100U;
        for (const Driver d : fsmh_test::kAllDrivers) {
            recs.push_back(record(setup_default, d, seed, kTicks));
            alone.push_back(run(setup_default, d, recs.back().inputs));
            ++seed;
        }
        std::vector<Instance> insts;
        for (const Driver d : fsmh_test::kAllDrivers) {
            insts.emplace_back(d);
        }
        std::vector<std::vector<Command>> inter(insts.size());
        for (std::size_t i = 0; i < kTicks; ++i) {
            for (std::size_t k = 0; k < insts.size(); ++k) {
                inter[k].push_back(insts[k].step(setup_default, recs[k].inputs[i]));
            }
        }
        for (std::size_t k = 0; k < insts.size(); ++k) {
            INFO("controller " << fsmh_test::driver_name(insts[k].driver));
            CHECK(first_difference(alone[k], inter[k]) == -1);
        }
    }
}

TEST_CASE("an invalid Setup gives the same fail-safe bits on every instance", "[determinism]") {
    fsmh::Params bad{};
    bad.b_comf_mps2 = fsmh::R(-1.0);
    fsmh::Setup setup{};
    REQUIRE(fsmh::prepare(bad, setup).status != fsmh::Status::ok);
    REQUIRE(setup.valid == 0U);
    for (const Driver d : fsmh_test::kAllDrivers) {
        INFO("controller " << fsmh_test::driver_name(d));
        fsmh_test::InputStream stream(5U);
        std::vector<Perception> inputs;
        for (std::size_t i = 0; i < 1000U; ++i) {
            inputs.push_back(stream.next());
        }
        const std::vector<Command> a = run(setup, d, inputs);
        const std::vector<Command> b = run(setup, d, inputs);
        CHECK(first_difference(a, b) == -1);
        const std::array<std::size_t, 6> h = phase_histogram(a);
        CHECK(count(h, fsmh::Phase::fault) == inputs.size());
    }
}
