// The ECU core's assembly of the object list (FSMH_ObjectPos/Motion/Size, multiplexed by
// ObjIndex; FSMH_Sync.ObjectCount) and its fail-safe for missing, stale and bad object frames,
// with hand-built frames (can_dbc/README.md "The object list", ecu_core.hpp).
#include <catch2/catch.hpp>

#include "ecu_test_support.hpp"
#include "fsmh_can/e2e.hpp"

namespace {

using fsmh_can::Frame;
using fsmh_port_test::cruising;
using fsmh_port_test::Ecu;
using fsmh_port_test::kFault;
using fsmh_port_test::Sender;
namespace wf = fsmh_can::wire_fault;

/// Object 0 in the left lane far ahead, object 1 slow and close in the ego lane, object 2 behind
/// on the right: only object 1 makes FSM-H react (brake).
fsmh::Perception three_objects() {
    fsmh::Perception p = cruising();  // ego 30 m/s, object 0 at 80 m, 3.5 m left, 25 m/s
    fsmh::Object& o1 = p.objects[1];
    o1.valid = 1U;
    o1.rel_x_m = fsmh::R(25.0);
    o1.rel_y_m = fsmh::R(0.0);
    o1.speed_mps = fsmh::R(10.0);
    o1.length_m = fsmh::R(4.3);
    o1.width_m = fsmh::R(1.9);
    fsmh::Object& o2 = p.objects[2];
    o2.valid = 1U;
    o2.rel_x_m = fsmh::R(-30.0);
    o2.rel_y_m = fsmh::R(-3.5);
    o2.speed_mps = fsmh::R(30.0);
    o2.length_m = fsmh::R(4.3);
    o2.width_m = fsmh::R(1.9);
    return p;
}

// Frame positions in a Sender tick of three objects: EgoLong, EgoLat, then (Pos, Motion, Size) per object, Sync.
constexpr std::size_t pos_at(std::size_t k) { return 2U + 3U * k; }
constexpr std::size_t motion_at(std::size_t k) { return 3U + 3U * k; }
constexpr std::size_t size_at(std::size_t k) { return 4U + 3U * k; }

void restamp(Frame& f) { f.data[0] = fsmh_can::e2e_crc(f.id, &f.data[1]); }

}  // namespace

TEST_CASE("ECU objects: three objects are assembled per tick and the step sees all of them", "[ecu][objects]") {
    Ecu ecu;
    Sender tx;
    const fsmh::Perception p = three_objects();
    const auto frames = tx.tick(p, 0, true, fsmh::Model::fsm_h);
    REQUIRE(frames.size() == 12U);  // 2 ego + 3 x 3 object frames + sync
    fsmh_can::msg::Command cmd{};
    REQUIRE(ecu.feed(frames, cmd));
    // The library on what a receiver sees (quantize), from a fresh state, sent back through the wire.
    fsmh::Setup setup{};
    REQUIRE(fsmh::prepare(fsmh::params_for_model(fsmh::params_paper(), fsmh::Model::fsm_h), setup).status ==
            fsmh::Status::ok);
    fsmh::AnyState st{};
    fsmh::reset(st, fsmh::Model::fsm_h);
    const fsmh::Command want = fsmh_can::quantize(fsmh::step(setup, fsmh_can::quantize(p), st), 0U);
    CHECK(cmd.Faults == 0U);
    CHECK(static_cast<double>(cmd.Ax) == Approx(static_cast<double>(want.ax_mps2)).margin(0));
    CHECK(cmd.Phase == static_cast<std::uint8_t>(want.phase));
    // Object 1 (25 m ahead, 20 m/s slower) is a risk: FSM-H has left nominal. Object 0 alone is not.
    CHECK(cmd.Phase != fsmh_can::msg::Command::kPhase_nominal);
    Ecu alone;
    Sender tx1;
    REQUIRE(alone.feed(tx1.tick(cruising(), 0, true, fsmh::Model::fsm_h), cmd));
    CHECK(cmd.Phase == fsmh_can::msg::Command::kPhase_nominal);
}

TEST_CASE("ECU objects: ObjectCount 0 needs no object frame", "[ecu][objects]") {
    Ecu ecu;
    Sender tx;
    fsmh::Perception p = cruising();
    p.objects[0].valid = 0U;
    const auto frames = tx.tick(p, 0, true, fsmh::Model::fsm_h);
    REQUIRE(frames.size() == 3U);  // EgoLong, EgoLat, sync with ObjectCount 0
    fsmh_can::msg::Command cmd{};
    REQUIRE(ecu.feed(frames, cmd));
    CHECK(cmd.Faults == 0U);
    CHECK(cmd.Phase == fsmh_can::msg::Command::kPhase_nominal);
}

TEST_CASE("ECU objects: a missing, stale, mis-indexed or corrupt object frame commands the fail-safe",
          "[ecu][objects]") {
    Ecu ecu;
    Sender tx;
    const fsmh::Perception p = three_objects();
    fsmh_can::msg::Command cmd{};
    REQUIRE(ecu.feed(tx.tick(p, 0, true, fsmh::Model::fsm_h), cmd));
    REQUIRE(cmd.Phase != kFault);
    SECTION("object 1's ObjectPos missing this tick: timeout, one event") {
        auto frames = tx.tick(p, 1, false, fsmh::Model::fsm_h);
        frames.erase(frames.begin() + static_cast<std::ptrdiff_t>(pos_at(1)));
        REQUIRE(ecu.feed(frames, cmd));
        CHECK(cmd.Phase == kFault);
        // One alive counter per message and slot (whatever the index): object 2's ObjectPos,
        // the next of that message, shows the lost frame as a skip of 1 as well.
        CHECK(cmd.Faults == (wf::kTimeout | wf::kCounter));
        CHECK(ecu.core.counters().rx_counter_lost == 1U);
        CHECK(static_cast<double>(cmd.Ax) == Approx(-4.0).margin(1e-3));
        CHECK(ecu.core.counters().timeouts == 1U);
        // Complete again: the counter check of ObjectPos restarted at the timeout, no counter error.
        REQUIRE(ecu.feed(tx.tick(p, 2, false, fsmh::Model::fsm_h), cmd));
        CHECK(cmd.Faults == 0U);
        CHECK(cmd.Phase != kFault);
    }
    SECTION("object 2's motion older than 3 x 1000 ms (30 syncs at 10 Hz): timeout at the 31st sync") {
        int faulted_at = -1;
        for (std::uint32_t t = 1; t <= 32U; ++t) {
            auto frames = tx.tick(p, t, false, fsmh::Model::fsm_h);
            frames.erase(frames.begin() + static_cast<std::ptrdiff_t>(motion_at(2)));
            tx.counters[Sender::kMotion] = static_cast<std::uint8_t>((tx.counters[Sender::kMotion] + 15U) & 15U);  // never sent
            REQUIRE(ecu.feed(frames, cmd));
            if ((cmd.Phase == kFault) && (faulted_at < 0)) {
                faulted_at = static_cast<int>(t);
                CHECK(cmd.Faults == wf::kTimeout);
            }
        }
        CHECK(faulted_at == 31);  // received at sync 0; age 31 > 30
        CHECK(ecu.core.counters().timeouts == 1U);
    }
    SECTION("ObjectCount 9 (beyond the list): timeout") {
        auto frames = tx.tick(p, 1, false, fsmh::Model::fsm_h);
        Frame& sync = frames.back();
        sync.data[6] = static_cast<std::uint8_t>((sync.data[6] & 0xF0U) | 9U);  // ObjectCount 48|4 (encode clamps to 8)
        restamp(sync);
        REQUIRE(ecu.feed(frames, cmd));
        CHECK(cmd.Phase == kFault);
        CHECK(cmd.Faults == wf::kTimeout);
        CHECK(ecu.core.counters().timeouts == 1U);
    }
    SECTION("object 0's position sent with ObjIndex 1 (wrong multiplexor): object 0 missing, timeout") {
        auto frames = tx.tick(p, 1, false, fsmh::Model::fsm_h);
        Frame& f = frames[pos_at(0)];
        f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0x8FU) | (1U << 4U));  // ObjIndex 12|3 = 1
        restamp(f);
        REQUIRE(ecu.feed(frames, cmd));
        CHECK(cmd.Phase == kFault);
        CHECK(cmd.Faults == wf::kTimeout);
    }
    SECTION("a bad CRC on object 1's ObjectMotion: rejected, CRC fault") {
        auto frames = tx.tick(p, 1, false, fsmh::Model::fsm_h);
        frames[motion_at(1)].data[3] = static_cast<std::uint8_t>(frames[motion_at(1)].data[3] ^ 0x10U);
        REQUIRE(ecu.feed(frames, cmd));
        CHECK(cmd.Phase == kFault);
        // Its previous motion is still fresh (no timeout); the rejected frame leaves a gap that
        // object 2's ObjectMotion, the next of that message, counts as 1 lost frame.
        CHECK(cmd.Faults == (wf::kCrc | wf::kCounter));
        CHECK(ecu.core.counters().rx_crc_errors == 1U);
    }
    SECTION("object 2's ObjectSize repeated (same counter): rejected, counter fault") {
        auto frames = tx.tick(p, 1, false, fsmh::Model::fsm_h);
        frames.insert(frames.begin() + static_cast<std::ptrdiff_t>(size_at(2)), frames[size_at(2)]);
        REQUIRE(ecu.feed(frames, cmd));
        CHECK(cmd.Phase == kFault);
        CHECK(cmd.Faults == wf::kCounter);
        CHECK(ecu.core.counters().rx_counter_repeated == 1U);
    }
}
