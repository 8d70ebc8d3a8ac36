// The ECU loop allocates nothing (issue: CAN, port/): a loopback bus, the ECU
// core and loop serve 16 slots of paper-grid cases; every poll of the loop runs
// with the allocation counter armed. The simulator side (which may allocate)
// runs outside the armed window. The same for the real-time loop over the
// AF_UNIX datagram bus with the timing statistics (the host timing run).
#include <catch2/catch.hpp>

#include <memory>
#include <string>
#include <vector>

#include "counting_alloc.hpp"
#include "fsmh_port/ecu_core.hpp"
#include "fsmh_port/ecu_loop.hpp"
#include "fsmh_port/clock.hpp"
#include "fsmh_port/loopback_bus.hpp"
#include "fsmh_port/timing_stats.hpp"
#include "fsmh_port/unix_dgram_bus.hpp"
#include "fsmh_sim/bus_transport.hpp"
#include "fsmh_sim/sweep.hpp"

TEST_CASE("the counter sees a deliberate allocation", "[ecu][alloc]") {
    fsmh_alloc::clear();
    fsmh_alloc::arm();
    int* volatile p = new int(7);
    delete p;
    fsmh_alloc::disarm();
    CHECK(fsmh_alloc::counts().total() >= 2U);
}

TEST_CASE("the ECU loop allocates nothing over 16 slots of lockstep cases", "[ecu][alloc]") {
    const auto cases = fsmh_sim::grid_paper(fsmh_sim::kDefaultPaperSeed);
    static fsmh_port::LoopbackLink<4096> link;
    static fsmh_port::EcuCore core;
    fsmh_port::EcuConfig cfg;
    cfg.params = fsmh::params_paper();
    cfg.slots = 16U;
    const char* bad = "";
    REQUIRE(core.init(cfg, bad));
    static fsmh_port::EcuLoop loop(link.b(), core);
    fsmh_sim::SimWire wire(16, 10);
    std::vector<fsmh_can::Frame> frames;
    frames.reserve(256);
    std::uint64_t armed_polls = 0;
    std::uint64_t answers = 0;
    fsmh_alloc::clear();
    for (int batch = 0; batch < 4; ++batch) {
        std::vector<std::unique_ptr<fsmh_sim::CaseRunner>> runners;
        std::vector<std::uint8_t> active(16, 1U);
        std::vector<std::int32_t> ticks(16, 0);
        std::vector<fsmh::Perception> in(16);
        for (std::size_t k = 0; k < 16; ++k) {
            fsmh_sim::SimConfig c;
            c.model = static_cast<fsmh::Model>(k % 3U);
            runners.push_back(std::make_unique<fsmh_sim::CaseRunner>(cases[static_cast<std::size_t>(batch) * 997U + k * 31U], c, nullptr));
            wire.begin_case(k, c.model);
        }
        bool any = true;
        while (any) {
            any = false;
            for (std::size_t k = 0; k < 16; ++k) {
                active[k] = runners[k]->done() ? 0U : 1U;
                if (active[k] != 0U) {
                    in[k] = runners[k]->perception();
                    ticks[k] = runners[k]->tick();
                    any = true;
                }
            }
            if (!any) {
                break;
            }
            frames.clear();
            wire.build(16, active.data(), ticks.data(), in.data(), frames);
            std::size_t sent = 0;
            REQUIRE(link.a().send_batch(frames.data(), frames.size(), sent) == fsmh_port::BusStatus::ok);
            bool failed = false;
            fsmh_alloc::arm();
            (void)loop.poll(0, failed);  // the measured part: the ECU side
            fsmh_alloc::disarm();
            ++armed_polls;
            REQUIRE_FALSE(failed);
            fsmh_port::TimedFrame tf{};
            std::string err;
            while (link.a().try_receive(tf) == fsmh_port::BusStatus::ok) {
                REQUIRE(wire.on_frame(tf.frame, err));
            }
            REQUIRE(wire.complete(16, active.data()));
            for (std::size_t k = 0; k < 16; ++k) {
                if (active[k] != 0U) {
                    runners[k]->apply(wire.command(k));
                    ++answers;
                }
            }
        }
    }
    INFO("polls " << armed_polls << ", answers " << answers);
    CHECK(armed_polls > 1000U);
    CHECK(fsmh_alloc::counts().total() == 0U);
    CHECK(core.counters().failsafe_steps == 0U);
}

TEST_CASE("the real-time ECU loop over the AF_UNIX datagram bus, with timing statistics, allocates nothing",
          "[ecu][alloc][timing]") {
    // As fsmh-ecu --bus unix:NAME --period-ms 10 --stats FILE runs it: EcuLoop::cycle,
    // then RealtimeStats::record_cycle, every cycle armed. The simulator side sends
    // 16 slots of an approaching cut-in target (open loop: the ECU's answers are
    // read and counted, outside the armed window).
    static fsmh_port::UnixDgramBus sim_bus;
    static fsmh_port::UnixDgramBus ecu_bus;
    std::string err;
    REQUIRE(fsmh_port::UnixDgramBus::open_pair(sim_bus, ecu_bus, err));
    static fsmh_port::EcuCore core;
    fsmh_port::EcuConfig cfg;
    cfg.params = fsmh::params_paper();
    cfg.params.dt_s = static_cast<fsmh::real_t>(0.01);
    cfg.slots = 16U;
    cfg.mode = fsmh_port::EcuMode::realtime;
    const char* bad = "";
    REQUIRE(core.init(cfg, bad));
    static fsmh_port::EcuLoop loop(ecu_bus, core);
    auto latency = std::make_unique<fsmh_port::LatencyLog>();
    latency->count = 0U;
    auto stats = std::make_unique<fsmh_port::RealtimeStats>();
    stats->start("", 0);

    fsmh_sim::SimWire wire(16, 100);
    for (std::size_t k = 0; k < 16; ++k) {
        wire.begin_case(k, static_cast<fsmh::Model>(k % 3U));
    }
    std::vector<fsmh_can::Frame> frames;
    frames.reserve(256);
    std::vector<std::uint8_t> active(16, 1U);
    std::vector<std::int32_t> ticks(16, 0);
    std::vector<fsmh::Perception> in(16);
    std::uint64_t commands = 0;
    const std::int64_t period_ns = 10000000;
    fsmh_alloc::clear();
    for (std::int32_t tick = 0; tick < 600; ++tick) {
        for (std::size_t k = 0; k < 16; ++k) {
            const double t = 0.01 * tick;
            fsmh::Perception p{};
            p.ego_speed_mps = static_cast<fsmh::real_t>(27.8);
            p.objects[0].rel_x_m = static_cast<fsmh::real_t>(20.0 + 2.0 * static_cast<double>(k) - 11.1 * t);
            p.objects[0].rel_y_m = static_cast<fsmh::real_t>((3.5 - t > 0.0) ? 3.5 - t : 0.0);
            p.objects[0].speed_mps = static_cast<fsmh::real_t>(16.7);
            p.objects[0].lat_speed_mps = static_cast<fsmh::real_t>((3.5 - t > 0.0) ? -1.0 : 0.0);
            p.objects[0].length_m = static_cast<fsmh::real_t>(4.5);
            p.objects[0].width_m = static_cast<fsmh::real_t>(1.8);
            p.objects[0].valid = 1U;
            p.left_lane_free = 1U;
            p.right_lane_free = 1U;
            in[k] = p;
            ticks[k] = tick;
        }
        frames.clear();
        wire.build(16, active.data(), ticks.data(), in.data(), frames);
        std::size_t sent = 0;
        REQUIRE(sim_bus.send_batch(frames.data(), frames.size(), sent) == fsmh_port::BusStatus::ok);
        bool failed = false;
        const std::int64_t deadline = period_ns * (tick + 1);
        fsmh_alloc::arm();
        const std::int64_t woke = fsmh_port::monotonic_ns();
        loop.cycle(woke, latency.get(), failed);  // the measured part: the ECU side
        stats->record_cycle(deadline, woke, fsmh_port::monotonic_ns(), *latency);
        fsmh_alloc::disarm();
        REQUIRE_FALSE(failed);
        fsmh_port::TimedFrame tf{};
        while (sim_bus.try_receive(tf) == fsmh_port::BusStatus::ok) {
            std::uint8_t slot = 0U;
            if (fsmh_can::identify(tf.frame.id, slot) == fsmh_can::MessageKind::Command) {
                ++commands;
            }
        }
    }
    INFO("commands " << commands << ", steps " << core.counters().steps);
    CHECK(fsmh_alloc::counts().total() == 0U);
    CHECK(commands == 16U * 600U);
    CHECK(stats->cycles() == 600U);
    CHECK(stats->latency().count() == 600U);  // every cycle used a fresh TargetPos
    // SimWire sends the case-start sync after the tick's data; a real-time core
    // takes data received before a case start as stale until it is sent again
    // (the on-change messages: 1 s = 100 ticks per slot), so about 100 of each
    // slot's 600 steps are fail-safe steps; the rest ran the controllers, armed.
    CHECK(core.counters().steps - core.counters().failsafe_steps >= 16U * 400U);
}
