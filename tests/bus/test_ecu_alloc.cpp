// The ECU loop allocates nothing (issue: CAN, port/): a loopback bus, the ECU
// core and loop serve 16 slots of paper-grid cases; every poll of the loop runs
// with the allocation counter armed. The simulator side (which may allocate)
// runs outside the armed window.
#include <catch2/catch.hpp>

#include <vector>

#include "counting_alloc.hpp"
#include "fsmh_port/ecu_core.hpp"
#include "fsmh_port/ecu_loop.hpp"
#include "fsmh_port/loopback_bus.hpp"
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
