// The ECU core's documented reactions to bad frames (port/include/fsmh_port/ecu_core.hpp):
// wrong DLC, bad CRC, repeated and skipped counters, silence beyond the
// timeout, unknown ids, frames arriving early and late; and the equality of its
// answer with the library's step on the decoded perception.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "fsmh_can/fsmh_codec.hpp"
#include "fsmh_can/mapping.hpp"
#include "fsmh_port/ecu_core.hpp"

#include "ecu_test_support.hpp"

using fsmh_can::Frame;
using fsmh_port_test::cruising;
using fsmh_port_test::Ecu;
using fsmh_port_test::kFault;
using fsmh_port_test::Sender;

TEST_CASE("ECU core: a valid tick answers with the library's command for the decoded perception", "[ecu]") {
    Ecu ecu;
    Sender tx;
    fsmh_can::msg::Command cmd{};
    const fsmh::Perception p = cruising();
    REQUIRE(ecu.feed(tx.tick(p, 0, true, fsmh::Model::fsm_h), cmd));
    // Expected: the library stepped on what the wire delivers.
    fsmh::Setup setup{};
    fsmh::Params params = fsmh::params_for_model(fsmh::params_paper(), fsmh::Model::fsm_h);
    REQUIRE(fsmh::prepare(params, setup).status == fsmh::Status::ok);
    fsmh::AnyState st{};
    fsmh::reset(st, fsmh::Model::fsm_h);
    const fsmh::Command want = fsmh_can::quantize(fsmh::step(setup, fsmh_can::quantize(p), st), 0U);
    CHECK(cmd.Phase == static_cast<std::uint8_t>(want.phase));
    CHECK(cmd.Faults == 0U);
    CHECK(cmd.TickEcho == 0U);
    CHECK(ecu.core.counters().steps == 1U);
    CHECK(ecu.core.counters().failsafe_steps == 0U);
}

TEST_CASE("ECU core: wrong DLC, bad CRC and repeated counters are rejected, counted, and fail-safe follows", "[ecu]") {
    Ecu ecu;
    Sender tx;
    fsmh_can::msg::Command cmd{};
    const fsmh::Perception p = cruising();
    REQUIRE(ecu.feed(tx.tick(p, 0, true, fsmh::Model::fsm_h), cmd));
    REQUIRE(cmd.Phase != kFault);

    SECTION("wrong DLC") {
        auto frames = tx.tick(p, 1, false, fsmh::Model::fsm_h);
        frames[2].dlc = 7U;  // ObjectPos of object 0
        REQUIRE(ecu.feed(frames, cmd));
        CHECK(ecu.core.counters().rx_dlc_errors == 1U);
        CHECK(cmd.Phase == kFault);
        CHECK((cmd.Faults & fsmh_can::wire_fault::kDlc) != 0U);
    }
    SECTION("bad CRC") {
        auto frames = tx.tick(p, 1, false, fsmh::Model::fsm_h);
        frames[0].data[0] = static_cast<std::uint8_t>(frames[0].data[0] ^ 0x01U);
        REQUIRE(ecu.feed(frames, cmd));
        CHECK(ecu.core.counters().rx_crc_errors == 1U);
        CHECK(cmd.Phase == kFault);
        CHECK((cmd.Faults & fsmh_can::wire_fault::kCrc) != 0U);
        CHECK(cmd.Ax == Approx(-4.0).margin(1e-3));  // the documented fail-safe deceleration
        CHECK(cmd.Ay == Approx(0.0).margin(1e-3));
    }
    SECTION("repeated counter: the frame is rejected") {
        auto frames = tx.tick(p, 1, false, fsmh::Model::fsm_h);
        std::vector<Frame> again = {frames[2], frames[2], frames.back()};  // ObjectPos 0 twice, then the sync
        REQUIRE(ecu.feed(again, cmd));
        CHECK(ecu.core.counters().rx_counter_repeated == 1U);
        CHECK(cmd.Phase == kFault);
        CHECK((cmd.Faults & fsmh_can::wire_fault::kCounter) != 0U);
    }
    SECTION("skipped counter: accepted and counted, this step fail-safe") {
        (void)tx.tick(p, 1, false, fsmh::Model::fsm_h);  // lost on the way
        REQUIRE(ecu.feed(tx.tick(p, 2, false, fsmh::Model::fsm_h), cmd));
        // Each of the 6 messages (EgoLong, EgoLat, ObjectPos/Motion/Size of object 0, sync) jumps by 2:
        // 6 skips, 1 lost frame each.
        CHECK(ecu.core.counters().rx_counter_skipped == 6U);
        CHECK(ecu.core.counters().rx_counter_lost == 6U);
        CHECK(cmd.Phase == kFault);
        CHECK(ecu.core.counters().sync_out_of_sequence == 1U);  // tick 2 after tick 0
    }
    // A rejected frame leaves a gap in its counter, so the next tick reports the
    // skipped counter once (fail-safe); the tick after that is clean again.
    REQUIRE(ecu.feed(tx.tick(p, 3, false, fsmh::Model::fsm_h), cmd));
    REQUIRE(ecu.feed(tx.tick(p, 4, false, fsmh::Model::fsm_h), cmd));
    CHECK(cmd.Phase != kFault);
    CHECK(cmd.Faults == 0U);
}

TEST_CASE("ECU core: silence beyond the timeout commands the fail-safe until data arrives again", "[ecu]") {
    Ecu ecu;
    Sender tx;
    fsmh_can::msg::Command cmd{};
    const fsmh::Perception p = cruising();
    REQUIRE(ecu.feed(tx.tick(p, 0, true, fsmh::Model::fsm_h), cmd));
    // Lockstep: the sync names object 0 (ObjectCount 1), so its ObjectPos must arrive before each
    // sync; the ego messages and the object's motion and size are on change (stale after
    // 3 x 1000 ms = 30 syncs). Syncs without data:
    std::uint32_t tick = 1;
    int faulted_at = -1;
    for (int k = 1; k <= 5; ++k, ++tick) {
        REQUIRE(ecu.feed(tx.tick(p, tick, false, fsmh::Model::fsm_h, false), cmd));
        if (cmd.Phase == kFault && faulted_at < 0) {
            faulted_at = k;
            CHECK((cmd.Faults & fsmh_can::wire_fault::kTimeout) != 0U);
        }
    }
    CHECK(faulted_at == 1);  // the first sync without object 0's position: the tick is incomplete
    // One event: ObjectPos of object 0 went missing once (one outage); the on-change
    // messages (stale after 30 syncs) did not. Five fail-safe steps (k = 1..5).
    CHECK(ecu.core.counters().timeouts == 1U);
    CHECK(ecu.core.counters().failsafe_steps == 5U);
    REQUIRE(ecu.feed(tx.tick(p, tick, false, fsmh::Model::fsm_h), cmd));
    CHECK(cmd.Phase != kFault);
}

TEST_CASE("ECU core: a sync before any data is a timeout; unknown and foreign ids are counted and ignored",
          "[ecu]") {
    Ecu ecu;
    Sender tx;
    fsmh_can::msg::Command cmd{};
    REQUIRE(ecu.feed(tx.tick(cruising(), 0, true, fsmh::Model::fsm, false), cmd));
    CHECK(cmd.Phase == kFault);
    CHECK((cmd.Faults & fsmh_can::wire_fault::kTimeout) != 0U);
    // EgoLong, EgoLat, and object 0's ObjectPos, ObjectMotion, ObjectSize: never received.
    CHECK(ecu.core.counters().timeouts == 5U);
    Frame junk{};
    junk.id = 0x1F5U;
    junk.dlc = 8U;
    Frame echo{};
    (void)fsmh_can::encode(fsmh_can::msg::Command{}, 0U, 0U, echo);  // an ECU->SIM id on the input
    const std::size_t n1 = ecu.core.on_frame(junk, 0, ecu.out, fsmh_port::kMaxTxPerCall);
    const std::size_t n2 = ecu.core.on_frame(echo, 0, ecu.out, fsmh_port::kMaxTxPerCall);
    CHECK(n1 == 0U);
    CHECK(n2 == 0U);
    CHECK(ecu.core.counters().rx_unknown_id == 1U);
    CHECK(ecu.core.counters().rx_wrong_direction == 1U);
    REQUIRE(ecu.feed(tx.tick(cruising(), 1, false, fsmh::Model::fsm), cmd));
    CHECK(cmd.Phase != kFault);
}

TEST_CASE("ECU core, real time: early and late frames are counted; a period without data is stale", "[ecu]") {
    Ecu ecu(fsmh_port::EcuMode::realtime);
    Sender tx;
    const std::int64_t ms = 1000000;
    auto data_only = [&](std::uint32_t t) {
        auto f = tx.tick(cruising(), t, false, fsmh::Model::fsm_h);
        f.pop_back();  // no sync in real time
        return f;
    };
    fsmh_can::msg::Command cmd{};
    (void)ecu.feed(data_only(0), cmd, 0);
    // The ECU's period is dt = 0.1 s: early below 50 ms, late above 150 ms.
    (void)ecu.feed(data_only(1), cmd, 20 * ms);   // TargetPos 20 ms after the previous: early
    (void)ecu.feed(data_only(2), cmd, 200 * ms);  // 180 ms later: late
    CHECK(ecu.core.counters().rx_early >= 1U);
    CHECK(ecu.core.counters().rx_late >= 1U);
    // A cycle right after fresh data steps normally; a cycle 400 ms after the last TargetPos is stale.
    std::size_t n = ecu.core.on_cycle(210 * ms, ecu.out, fsmh_port::kMaxTxPerCall);
    REQUIRE(n >= 2U);
    std::uint8_t counter = 0U;
    std::uint8_t slot = 0U;
    bool found = false;
    for (std::size_t k = 0; k < n; ++k) {
        found = found || fsmh_can::decode(ecu.out[k], cmd, counter, slot) == fsmh_can::DecodeStatus::ok;
    }
    REQUIRE(found);
    CHECK(cmd.Phase != kFault);
    n = ecu.core.on_cycle(600 * ms, ecu.out, fsmh_port::kMaxTxPerCall);
    found = false;
    for (std::size_t k = 0; k < n; ++k) {
        found = found || fsmh_can::decode(ecu.out[k], cmd, counter, slot) == fsmh_can::DecodeStatus::ok;
    }
    REQUIRE(found);
    CHECK(cmd.Phase == kFault);
    CHECK((cmd.Faults & fsmh_can::wire_fault::kTimeout) != 0U);
}

TEST_CASE("ECU core, real time: a case start keeps the receive times (no stale fault on the first step)",
          "[ecu]") {
    // Timing campaign finding: CaseStart rebased every message's receive time to 0,
    // which on the real-time clock made the first step of every case stale.
    Ecu ecu(fsmh_port::EcuMode::realtime);
    Sender tx;
    const std::int64_t ms = 1000000;
    const std::int64_t t0 = 5000 * ms;  // a CLOCK_MONOTONIC reading well past 0
    fsmh_can::msg::Command cmd{};
    (void)ecu.feed(tx.tick(cruising(), 0, true, fsmh::Model::fsm_h), cmd, t0);  // data, then the case-start sync
    const auto first = ecu.cycle(t0 + 10 * ms);
    bool found = false;
    for (const Frame& f : first) {
        std::uint8_t counter = 0U;
        std::uint8_t slot = 0U;
        found = found || fsmh_can::decode(f, cmd, counter, slot) == fsmh_can::DecodeStatus::ok;
    }
    REQUIRE(found);
    CHECK(cmd.Phase != kFault);
    CHECK((cmd.Faults & fsmh_can::wire_fault::kTimeout) == 0U);
    CHECK(ecu.core.counters().timeouts == 0U);
    CHECK(ecu.core.counters().failsafe_steps == 0U);
    // The ages still count on that clock: 400 ms later TargetPos (3 x 100 ms) is stale.
    const auto late = ecu.cycle(t0 + 410 * ms);
    found = false;
    for (const Frame& f : late) {
        std::uint8_t counter = 0U;
        std::uint8_t slot = 0U;
        found = found || fsmh_can::decode(f, cmd, counter, slot) == fsmh_can::DecodeStatus::ok;
    }
    REQUIRE(found);
    CHECK(cmd.Phase == kFault);
    CHECK((cmd.Faults & fsmh_can::wire_fault::kTimeout) != 0U);
}

TEST_CASE("ECU core: sync out of sequence is a lockstep count only", "[ecu]") {
    const std::int64_t ms = 1000000;
    SECTION("real time: the tick advances per cycle; syncs after cycles are not out of sequence") {
        // Timing campaign finding: each cycle advances the slot's tick, so the next
        // sync (Tick + 1) looked like a jump of 2 and was counted every tick.
        Ecu ecu(fsmh_port::EcuMode::realtime);
        Sender tx;
        fsmh_can::msg::Command cmd{};
        for (std::uint32_t t = 0U; t < 10U; ++t) {
            const std::int64_t now = static_cast<std::int64_t>(1000U + 100U * t) * ms;
            (void)ecu.feed(tx.tick(cruising(), t, t == 0U, fsmh::Model::fsm_h), cmd, now);
            (void)ecu.cycle(now + 5 * ms);
        }
        (void)ecu.feed(tx.tick(cruising(), 40U, false, fsmh::Model::fsm_h), cmd, 2100 * ms);  // a jump, too
        CHECK(ecu.core.counters().sync_out_of_sequence == 0U);
        CHECK(ecu.core.counters().steps == 10U);
    }
    SECTION("lockstep: a jump of the sync tick is counted once per jump") {
        Ecu ecu;
        Sender tx;
        fsmh_can::msg::Command cmd{};
        REQUIRE(ecu.feed(tx.tick(cruising(), 0, true, fsmh::Model::fsm_h), cmd));
        REQUIRE(ecu.feed(tx.tick(cruising(), 1, false, fsmh::Model::fsm_h), cmd));
        CHECK(ecu.core.counters().sync_out_of_sequence == 0U);
        REQUIRE(ecu.feed(tx.tick(cruising(), 5, false, fsmh::Model::fsm_h), cmd));
        REQUIRE(ecu.feed(tx.tick(cruising(), 6, false, fsmh::Model::fsm_h), cmd));
        CHECK(ecu.core.counters().sync_out_of_sequence == 1U);
    }
}

TEST_CASE("ECU core: garbage never crashes it, and it keeps answering", "[ecu]") {
    Ecu ecu;
    Sender tx;
    std::uint64_t x = 0x9E3779B97F4A7C15ULL;
    for (int k = 0; k < 200000; ++k) {
        x ^= x << 13U;
        x ^= x >> 7U;
        x ^= x << 17U;
        Frame f{};
        f.id = 0x100U + static_cast<std::uint32_t>(x % 0x200U);
        f.dlc = static_cast<std::uint8_t>((x >> 20U) % 10U);
        for (std::size_t b = 0; b < 8U; ++b) {
            f.data[b] = static_cast<std::uint8_t>(x >> (8U * b));
        }
        (void)ecu.core.on_frame(f, 0, ecu.out, fsmh_port::kMaxTxPerCall);
    }
    fsmh_can::msg::Command cmd{};
    // After garbage, a clean case start is answered (counters resynchronise on their own after one fault).
    (void)ecu.feed(tx.tick(cruising(), 0, true, fsmh::Model::fsm_h), cmd);
    REQUIRE(ecu.feed(tx.tick(cruising(), 1, false, fsmh::Model::fsm_h), cmd));
    CHECK(ecu.core.counters().rx_frames >= 200000U);
}
