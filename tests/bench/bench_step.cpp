// fsmh — time per step() of each controller, in up to three situations
// (docs/design.md "Determinism and timing": cost per step is measured and reported,
// never asserted). Not a ctest test: run scripts/bench.sh.
//
// Situations, each a window of a closed-loop scenario recorded once at start-up
// (ego follows the commands, 0.1 s ticks); the benchmark cycles through the
// window's inputs and restores the state snapshot taken at its first tick when
// it wraps, so every measured step runs in the intended phase:
//   nominal   lead 150 m ahead in the ego lane at the ego's speed: metrics
//             evaluated, all safe (phase nominal)
//   braking   slower lead 40 m ahead in the ego lane, both adjacent lanes
//             blocked: perceiving then braking (FSM, FSM-H); perceiving then
//             lane_check (FSM-LC, which never brakes)
//   evasive   cut-in from the left 15 m ahead, 10 m/s slower, right lane free
//             (left blocked): the evasive phase
//             of FSM-LC and FSM-H (steering and its completion); FSM has no
//             evasive phase and is measured over its perceiving/braking answer
//             to the same cut-in
// cc_driver, rss and reg157 (the regulation's reference models) are measured in
// the nominal and the perceiving/braking situations (they never steer; CC and
// Reg157 perceive the slower lead once its TTC is below their thresholds).
// One benchmark iteration is one step(); the listener below prints the median
// of the per-iteration samples, which is ns/step.
// The Catch2 runner (main) is bench_main.cpp: compiled only when bench_step is built.
#define CATCH_CONFIG_ENABLE_BENCHMARKING
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fsmh/controllers.hpp"
#include "fsmh/params.hpp"
#include "fsmh_test_inputs.hpp"

namespace {

using fsmh::Command;
using fsmh::Perception;
using fsmh::Phase;

/// DoNotOptimize-style sink: the compiler must assume the value is read.
template <typename T>
inline void do_not_optimize(const T& value) noexcept {
    asm volatile("" : : "r,m"(value) : "memory");
}

struct Scenario {
    double ego_speed;
    double lead_speed;
    double rel_x;
    double rel_y;
    double lead_lat_speed;  ///< towards the ego lane; the lead stops at y = 0
    bool left_free;
    bool right_free;
};

constexpr Scenario kNominal{25.0, 25.0, 150.0, 0.0, 0.0, true, true};
constexpr Scenario kBraking{25.0, 15.0, 40.0, 0.0, 0.0, false, false};
constexpr Scenario kEvasive{25.0, 15.0, 15.0, 2.5, -1.5, false, true};

enum class Situation : std::uint8_t { nominal, braking, evasive };

const char* situation_name(Situation s) {
    switch (s) {
        case Situation::nominal: return "nominal";
        case Situation::braking: return "perceiving/braking";
        case Situation::evasive: return "evasive";
        default: break;
    }
    return "?";
}

bool in_situation(Situation s, fsmh_test::Driver d, Phase p) {
    const bool is_fsm = fsmh_test::brakes_only(d);  // no evasive phase: FSM and the reference models
    switch (s) {
        case Situation::nominal:
            return p == Phase::nominal;
        case Situation::braking:
            return (p == Phase::perceiving) || (p == Phase::braking) || (p == Phase::lane_check);
        case Situation::evasive:
            return is_fsm ? ((p == Phase::perceiving) || (p == Phase::braking)) : (p == Phase::evasive);
        default: break;
    }
    return false;
}

const Scenario& scenario_of(Situation s) {
    switch (s) {
        case Situation::nominal: return kNominal;
        case Situation::braking: return kBraking;
        default: break;
    }
    return kEvasive;
}

/// A recorded window: the inputs, and the controller instance as it was before its first tick.
struct Window {
    fsmh_test::Instance start;
    std::vector<Perception> inputs;
    std::array<std::uint32_t, 6> phases{};
    explicit Window(fsmh_test::Driver d) : start(d) {}
};

/// Closed-loop recording; the window is the first contiguous run of ticks in the situation's phases.
Window record_window(const fsmh::Setup& setup, fsmh_test::Driver d, Situation s) {
    const Scenario& sc = scenario_of(s);
    const double dt = static_cast<double>(setup.params.dt_s);
    double ego_x = 0.0, ego_v = sc.ego_speed, ego_a = 0.0, ego_y = 0.0, ego_vy = 0.0;
    double tgt_x = sc.rel_x, tgt_y = sc.rel_y, tgt_vy = sc.lead_lat_speed;
    fsmh_test::Instance inst(d);
    Window w(d);
    bool inside = false;
    const std::uint32_t max_ticks = 600U;
    const std::size_t max_window = 200U;
    for (std::uint32_t t = 0; t < max_ticks; ++t) {
        Perception in = fsmh_test::cut_in_perception(ego_v, sc.lead_speed, tgt_x - ego_x, tgt_y - ego_y, tgt_vy);
        in.ego_accel_mps2 = fsmh_test::r(ego_a);
        in.ego_lat_pos_m = fsmh_test::r(ego_y);
        in.ego_lat_speed_mps = fsmh_test::r(ego_vy);
        in.left_lane_free = sc.left_free ? 1U : 0U;
        in.right_lane_free = sc.right_free ? 1U : 0U;
        const fsmh_test::Instance before = inst;
        const Command c = inst.step(setup, in);
        const bool match = in_situation(s, d, c.phase);
        if (match && !inside && w.inputs.empty()) {
            inside = true;
            w.start = before;
        }
        if (inside) {
            if (!match || (w.inputs.size() >= max_window)) {
                break;
            }
            w.inputs.push_back(in);
            ++w.phases[static_cast<std::size_t>(c.phase)];
        }
        // World: the ego follows the command, the lead keeps its speed and stops at its new lane centre.
        ego_a = static_cast<double>(c.ax_mps2);
        ego_v = std::max(0.0, ego_v + ego_a * dt);
        ego_vy += static_cast<double>(c.ay_mps2) * dt;
        ego_x += ego_v * dt;
        ego_y += ego_vy * dt;
        tgt_x += sc.lead_speed * dt;
        const double y_next = tgt_y + tgt_vy * dt;
        if ((tgt_y > 0.0) != (y_next > 0.0)) {
            tgt_y = 0.0;
            tgt_vy = 0.0;
        } else {
            tgt_y = y_next;
        }
    }
    return w;
}

/// Cycles a window: one call is one step().
template <typename State, Command (*Step)(const fsmh::Setup&, const Perception&, State&)>
class Cycler {
public:
    Cycler(const fsmh::Setup& setup, const std::vector<Perception>& inputs, const State& start)
        : setup_(setup), inputs_(inputs), start_(start), state_(start) {}

    Command step() noexcept {
        if (i_ == inputs_.size()) {
            i_ = 0U;
            state_ = start_;
        }
        return Step(setup_, inputs_[i_++], state_);
    }

private:
    const fsmh::Setup& setup_;
    const std::vector<Perception>& inputs_;
    State start_;
    State state_;
    std::size_t i_ = 0U;
};

Command any_step(const fsmh::Setup& s, const Perception& in, fsmh::AnyState& st) noexcept { return fsmh::step(s, in, st); }

struct Prepared {
    fsmh::Setup setup{};
    std::vector<Window> windows;  // index: driver * 3 + situation

    Prepared() {
        if (fsmh::prepare(fsmh::Params{}, setup).status != fsmh::Status::ok) {
            std::fprintf(stderr, "bench_step: default Params do not validate\n");
            std::exit(2);
        }
        for (const fsmh_test::Driver d : fsmh_test::kAllDrivers) {
            for (const Situation s : {Situation::nominal, Situation::braking, Situation::evasive}) {
                windows.push_back(record_window(setup, d, s));
                if (windows.back().inputs.empty()) {
                    std::fprintf(stderr, "bench_step: no %s window for %s\n", situation_name(s),
                                 fsmh_test::driver_name(d));
                    std::exit(2);
                }
            }
        }
    }

    const Window& window(fsmh_test::Driver d, Situation s) const {
        return windows[static_cast<std::size_t>(d) * 3U + static_cast<std::size_t>(s)];
    }
};

const Prepared& prepared() {
    static const Prepared p;
    return p;
}

void describe_windows() {
    const Prepared& p = prepared();
    std::printf("bench_step: windows (ticks per phase: nominal perceiving braking lane_check evasive fault)\n");
    for (const fsmh_test::Driver d : fsmh_test::kAllDrivers) {
        for (const Situation s : {Situation::nominal, Situation::braking, Situation::evasive}) {
            const Window& w = p.window(d, s);
            std::printf("  %-17s %-19s %3zu ticks: %u %u %u %u %u %u\n", fsmh_test::driver_name(d), situation_name(s),
                        w.inputs.size(), w.phases[0], w.phases[1], w.phases[2], w.phases[3], w.phases[4],
                        w.phases[5]);
        }
    }
    std::fflush(stdout);
}

/// Prints the median of the per-iteration samples (ns per step) after each benchmark.
struct MedianListener : Catch::TestEventListenerBase {
    using TestEventListenerBase::TestEventListenerBase;

    void benchmarkEnded(Catch::BenchmarkStats<> const& stats) override {
        std::vector<double> samples;
        samples.reserve(stats.samples.size());
        for (const auto& d : stats.samples) {
            samples.push_back(d.count());  // ns per iteration
        }
        if (samples.empty()) {
            return;
        }
        std::sort(samples.begin(), samples.end());
        const std::size_t n = samples.size();
        const double median = ((n % 2U) == 1U) ? samples[n / 2U] : 0.5 * (samples[n / 2U - 1U] + samples[n / 2U]);
        std::printf("\nmedian: %s: %.2f ns/step (%zu samples x %d iterations, mean %.2f ns)\n",
                    stats.info.name.c_str(), median, n, stats.info.iterations, stats.mean.point.count());
        std::fflush(stdout);
    }
};

}  // namespace

CATCH_REGISTER_LISTENER(MedianListener)

TEST_CASE("step() cost per controller and situation", "[bench]") {
    const Prepared& p = prepared();
    using fsmh_test::Driver;
    for (const Situation s : {Situation::nominal, Situation::braking, Situation::evasive}) {
        const std::string suffix = std::string(" / ") + situation_name(s);
        {
            const Window& w = p.window(Driver::fsm, s);
            Cycler<fsmh::fsm::State, &fsmh::fsm::step> c(p.setup, w.inputs, w.start.fsm);
            BENCHMARK("fsm" + suffix) { do_not_optimize(c.step()); };
        }
        {
            const Window& w = p.window(Driver::fsm_lc, s);
            Cycler<fsmh::fsm_lc::State, &fsmh::fsm_lc::step> c(p.setup, w.inputs, w.start.fsm_lc);
            BENCHMARK("fsm_lc" + suffix) { do_not_optimize(c.step()); };
        }
        {
            const Window& w = p.window(Driver::fsm_h, s);
            Cycler<fsmh::fsm_h::State, &fsmh::fsm_h::step> c(p.setup, w.inputs, w.start.fsm_h);
            BENCHMARK("fsm_h" + suffix) { do_not_optimize(c.step()); };
        }
        for (const Driver d : {Driver::any_fsm, Driver::any_fsm_lc, Driver::any_fsm_h}) {
            const Window& w = p.window(d, s);
            Cycler<fsmh::AnyState, &any_step> c(p.setup, w.inputs, w.start.any);
            BENCHMARK(std::string(fsmh_test::driver_name(d)) + suffix) { do_not_optimize(c.step()); };
        }
        if (s == Situation::evasive) {
            continue;  // the reference models have no evasive phase
        }
        {
            const Window& w = p.window(Driver::cc_driver, s);
            Cycler<fsmh::cc_driver::State, &fsmh::cc_driver::step> c(p.setup, w.inputs, w.start.cc_driver);
            BENCHMARK("cc_driver" + suffix) { do_not_optimize(c.step()); };
        }
        {
            const Window& w = p.window(Driver::rss, s);
            Cycler<fsmh::rss::State, &fsmh::rss::step> c(p.setup, w.inputs, w.start.rss);
            BENCHMARK("rss" + suffix) { do_not_optimize(c.step()); };
        }
        {
            const Window& w = p.window(Driver::reg157, s);
            Cycler<fsmh::reg157::State, &fsmh::reg157::step> c(p.setup, w.inputs, w.start.reg157);
            BENCHMARK("reg157" + suffix) { do_not_optimize(c.step()); };
        }
        for (const Driver d : {Driver::any_cc_driver, Driver::any_rss, Driver::any_reg157}) {
            const Window& w = p.window(d, s);
            Cycler<fsmh::AnyState, &any_step> c(p.setup, w.inputs, w.start.any);
            BENCHMARK(std::string(fsmh_test::driver_name(d)) + suffix) { do_not_optimize(c.step()); };
        }
    }
}

/// Prints the recorded windows (bench_main.cpp calls it before the run).
void fsmh_bench_describe_windows() { describe_windows(); }
