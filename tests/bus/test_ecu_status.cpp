// FSMH_EcuStatus: the heartbeat rule (lockstep and real time), WireFaults and
// EcuState per status interval, every counter's meaning and saturation
// (can_dbc/fsmh.dbc comments of message 768; README.md "Bench users: talking to
// fsmh-ecu from scratch"). Expected values are derived by hand from the frames
// fed in each test.
#include <catch2/catch.hpp>

#include <vector>

#include "ecu_test_support.hpp"

using fsmh_port_test::Ecu;
using fsmh_port_test::Sender;
using fsmh_port_test::cruising;
using fsmh_port_test::kFault;
using fsmh_can::Frame;

namespace {

using Status = fsmh_can::msg::EcuStatus;

bool is_status(const Frame& f) { return f.id == Status::kBaseId; }

Status decode_status(const Frame& f) {
    Status st{};
    std::uint8_t counter = 0U;
    std::uint8_t slot = 0U;
    REQUIRE(fsmh_can::decode(f, st, counter, slot) == fsmh_can::DecodeStatus::ok);
    return st;
}

std::vector<Status> statuses(const std::vector<Frame>& frames) {
    std::vector<Status> out;
    for (const Frame& f : frames) {
        if (is_status(f)) {
            out.push_back(decode_status(f));
        }
    }
    return out;
}

/// Feed one sync-only tick (data already fresh or deliberately absent) and one full tick helper.
std::vector<Frame> full_tick(Ecu& ecu, Sender& tx, std::uint32_t tick, bool start = false) {
    return ecu.run(tx.tick(cruising(), tick, start, fsmh::Model::fsm_h));
}

Frame raw_frame(std::uint32_t id, std::uint8_t dlc = 8U) {
    Frame f{};
    f.id = id;
    f.dlc = dlc;
    return f;
}

/// A correctly protected frame of a SIM->ECU message of `slot` with a bad CRC.
Frame bad_crc_target_pos(std::uint8_t slot, std::uint8_t counter) {
    Frame f{};
    (void)fsmh_can::encode(fsmh_can::msg::ObjectPos{}, counter, slot, f);
    f.data[0] = static_cast<std::uint8_t>(f.data[0] ^ 0x5AU);
    return f;
}

}  // namespace

TEST_CASE("EcuStatus heartbeat, lockstep 10 Hz: one per tick after the Command, with or without slot 0", "[ecu][status]") {
    SECTION("slot 0 alone: Command then EcuStatus, every tick") {
        Ecu ecu;
        Sender tx;
        REQUIRE(ecu.core.status_every_ticks() == 1);  // round(100 ms / 100 ms)
        for (std::uint32_t t = 0; t < 5U; ++t) {
            const auto out = full_tick(ecu, tx, t, t == 0U);
            REQUIRE(out.size() >= 2U);
            CHECK(is_status(out.back()));
            CHECK(out[out.size() - 2U].id == fsmh_can::msg::Command::kBaseId);
            std::uint8_t counter = 99U;
            std::uint8_t slot = 0U;
            Status st{};
            REQUIRE(fsmh_can::decode(out.back(), st, counter, slot) == fsmh_can::DecodeStatus::ok);
            CHECK(counter == t);  // the status frame's own alive counter
        }
        CHECK(ecu.core.counters().status_frames == 5U);
    }
    SECTION("slots 3 and 7 (no slot 0): one status per tick, after the first Command of the tick") {
        Ecu ecu(fsmh_port::EcuMode::lockstep, 8U);
        Sender a;
        Sender b;
        a.slot = 3U;
        b.slot = 7U;
        std::size_t n_status = 0U;
        for (std::uint32_t t = 0; t < 6U; ++t) {
            // Tick 4 sends slot 7 before slot 3: still one ECU tick.
            const bool swap = (t == 4U);
            const auto first = full_tick(ecu, swap ? b : a, t, t == 0U);
            const auto second = full_tick(ecu, swap ? a : b, t, t == 0U);
            REQUIRE(!first.empty());
            CHECK(is_status(first.back()));
            CHECK(first[first.size() - 2U].id == fsmh_can::msg::Command::kBaseId + (swap ? 7U : 3U));
            CHECK(statuses(second).empty());
            n_status += statuses(first).size() + statuses(second).size();
        }
        CHECK(n_status == 6U);
    }
    SECTION("slots at different paces: the tick follows the fastest") {
        Ecu ecu(fsmh_port::EcuMode::lockstep, 4U);
        Sender one;
        Sender two;
        one.slot = 1U;
        two.slot = 2U;
        // Syncs 1, 2 | 1 | 1, 2 | 1: ECU ticks 0, 1, 2, 3 begin with slot 1's syncs.
        std::size_t n = 0U;
        n += statuses(full_tick(ecu, one, 0, true)).size();
        n += statuses(full_tick(ecu, two, 0, true)).size();
        n += statuses(full_tick(ecu, one, 1)).size();
        n += statuses(full_tick(ecu, one, 2)).size();
        n += statuses(full_tick(ecu, two, 1)).size();
        n += statuses(full_tick(ecu, one, 3)).size();
        CHECK(n == 4U);
    }
}

TEST_CASE("EcuStatus heartbeat, lockstep 100 Hz: every 10th ECU tick (100 ms of simulated time)", "[ecu][status]") {
    Ecu ecu(fsmh_port::EcuMode::lockstep, 16U, 0.01);
    REQUIRE(ecu.core.status_every_ticks() == 10);
    Sender tx;
    tx.slot = 5U;
    std::vector<std::uint32_t> at;
    for (std::uint32_t t = 0; t < 25U; ++t) {
        if (!statuses(full_tick(ecu, tx, t, t == 0U)).empty()) {
            at.push_back(t);
        }
    }
    CHECK(at == std::vector<std::uint32_t>{0U, 10U, 20U});
    // 30 Hz: round(100 / 33.3) = 3 ticks; 40 Hz: 100 / 25 = 4; 12 Hz: round(100 / 83.3) = round(1.2) = 1;
    // 5 Hz: at least every tick. (No exact .5 ties: those depend on the scalar's rounding of dt.)
    CHECK(Ecu(fsmh_port::EcuMode::lockstep, 1U, 1.0 / 30.0).core.status_every_ticks() == 3);
    CHECK(Ecu(fsmh_port::EcuMode::lockstep, 1U, 1.0 / 40.0).core.status_every_ticks() == 4);
    CHECK(Ecu(fsmh_port::EcuMode::lockstep, 1U, 1.0 / 12.0).core.status_every_ticks() == 1);
    CHECK(Ecu(fsmh_port::EcuMode::lockstep, 1U, 0.2).core.status_every_ticks() == 1);
}

TEST_CASE("EcuStatus heartbeat, real time: every 100 ms of the loop clock, whatever the period", "[ecu][status]") {
    const std::int64_t ms = 1000000;
    SECTION("10 ms period: cycles 0, 10, ..., 990 ms give statuses at 0, 100, ..., 900 ms") {
        Ecu ecu(fsmh_port::EcuMode::realtime, 1U, 0.01);
        std::vector<std::int64_t> at;
        for (std::int64_t k = 0; k < 100; ++k) {
            const auto out = ecu.cycle(k * 10 * ms);
            if (!statuses(out).empty()) {
                at.push_back(k * 10);
                CHECK(statuses(out).size() == 1U);
            }
        }
        CHECK(at == std::vector<std::int64_t>{0, 100, 200, 300, 400, 500, 600, 700, 800, 900});
    }
    SECTION("30 ms period: the first cycle at or after each 100 ms mark") {
        Ecu ecu(fsmh_port::EcuMode::realtime, 1U, 0.03);
        std::vector<std::int64_t> at;
        for (std::int64_t k = 0; k < 34; ++k) {  // cycles 0 .. 990 ms
            if (!statuses(ecu.cycle(k * 30 * ms)).empty()) {
                at.push_back(k * 30);
            }
        }
        CHECK(at == std::vector<std::int64_t>{0, 120, 210, 300, 420, 510, 600, 720, 810, 900});
    }
    SECTION("a stalled loop: missed marks are skipped, not sent in a burst") {
        Ecu ecu(fsmh_port::EcuMode::realtime, 1U, 0.01);
        std::vector<std::int64_t> at;
        for (std::int64_t t : {0, 10, 450, 460, 470, 500, 510, 600}) {
            if (!statuses(ecu.cycle(t * ms)).empty()) {
                at.push_back(t);
            }
        }
        // Due 100 -> sent at 450 (late), next due 500 (200, 300, 400 skipped), then 600.
        CHECK(at == std::vector<std::int64_t>{0, 450, 500, 600});
    }
    SECTION("statuses before any data say init, in real-time mode") {
        Ecu ecu(fsmh_port::EcuMode::realtime, 1U, 0.01);
        const auto st = statuses(ecu.cycle(0));
        REQUIRE(st.size() == 1U);
        CHECK(st[0].EcuState == Status::kEcuState_init);
        CHECK(st[0].Mode == Status::kMode_realtime);
        CHECK(st[0].WireFaults == 0U);
    }
}

TEST_CASE("EcuStatus WireFaults and EcuState cover the interval since the previous status frame", "[ecu][status]") {
    Ecu ecu(fsmh_port::EcuMode::lockstep, 2U);
    Sender tx;  // slot 0 runs; slot 1 never steps
    auto st = statuses(full_tick(ecu, tx, 0, true));
    REQUIRE(st.size() == 1U);
    CHECK(st[0].EcuState == Status::kEcuState_running);
    CHECK(st[0].Mode == Status::kMode_lockstep);
    CHECK(st[0].WireFaults == 0U);

    // One bad-CRC frame on idle slot 1: reported in the next status frame only.
    (void)ecu.run({bad_crc_target_pos(1U, 0U)});
    fsmh_can::msg::Command cmd{};
    auto out = full_tick(ecu, tx, 1);
    st = statuses(out);
    REQUIRE(st.size() == 1U);
    CHECK(st[0].WireFaults == 0x02U);
    CHECK(st[0].EcuState == Status::kEcuState_running);  // slot 0's Command was clean
    CHECK(st[0].RxCrcErrors == 1U);
    std::uint8_t c8 = 0U;
    std::uint8_t s8 = 0U;
    REQUIRE(fsmh_can::decode(out[out.size() - 2U], cmd, c8, s8) == fsmh_can::DecodeStatus::ok);
    CHECK(cmd.Faults == 0U);
    st = statuses(full_tick(ecu, tx, 2));
    REQUIRE(st.size() == 1U);
    CHECK(st[0].WireFaults == 0U);                 // cleared when the previous status was sent
    CHECK(st[0].RxCrcErrors == 1U);                // the count stays
    CHECK(st[0].EcuState == Status::kEcuState_running);

    // A bad CRC on slot 0: its Command is the fail-safe (0x200): status failsafe + 0x02;
    // next tick the gap in EgoLong's counter (1 lost frame): fail-safe again with 0x04;
    // then clean: running, 0. (EgoLong: on change, so its loss is no timeout; a lost ObjectPos
    // would also make the tick incomplete, 0x01.)
    auto frames = tx.tick(cruising(), 3, false, fsmh::Model::fsm_h);
    frames[0].data[0] = static_cast<std::uint8_t>(frames[0].data[0] ^ 0x01U);
    st = statuses(ecu.run(frames));
    REQUIRE(st.size() == 1U);
    CHECK(st[0].EcuState == Status::kEcuState_failsafe);
    CHECK(st[0].WireFaults == 0x02U);
    CHECK(st[0].RxCrcErrors == 2U);
    CHECK(st[0].RxCounterErrors == 0U);
    st = statuses(full_tick(ecu, tx, 4));
    REQUIRE(st.size() == 1U);
    CHECK(st[0].EcuState == Status::kEcuState_failsafe);
    CHECK(st[0].WireFaults == 0x04U);
    CHECK(st[0].RxCounterErrors == 1U);
    st = statuses(full_tick(ecu, tx, 5));
    REQUIRE(st.size() == 1U);
    CHECK(st[0].EcuState == Status::kEcuState_running);
    CHECK(st[0].WireFaults == 0U);

    // Object 0's ObjectPos missing: every sync naming it without its position is an incomplete
    // tick, so every status while it is missing has 0x01 (one timeout event for the outage).
    for (std::uint32_t t = 6; t < 11U; ++t) {
        st = statuses(ecu.run(tx.tick(cruising(), t, false, fsmh::Model::fsm_h, false)));
        REQUIRE(st.size() == 1U);
        CHECK(st[0].WireFaults == 0x01U);
        CHECK(st[0].EcuState == Status::kEcuState_failsafe);
        CHECK(st[0].RxTimeouts == 1U);
    }
    st = statuses(full_tick(ecu, tx, 11));
    REQUIRE(st.size() == 1U);
    CHECK(st[0].WireFaults == 0U);
    CHECK(st[0].EcuState == Status::kEcuState_running);
    CHECK(st[0].RxTimeouts == 1U);
}

TEST_CASE("EcuStatus counters: one meaning each, hand-counted", "[ecu][status]") {
    Ecu ecu(fsmh_port::EcuMode::lockstep, 4U);
    Sender tx;
    (void)full_tick(ecu, tx, 0, true);
    std::uint32_t tick = 1U;
    auto status_after = [&](std::vector<Frame> extra) {
        auto frames = std::move(extra);
        const auto next = tx.tick(cruising(), tick++, false, fsmh::Model::fsm_h);
        frames.insert(frames.end(), next.begin(), next.end());
        const auto st = statuses(ecu.run(frames));
        REQUIRE(st.size() == 1U);
        return st[0];
    };

    SECTION("RxCounterErrors: repeated frames count 1 each, a jump of d counts d - 1 lost frames") {
        // TargetPos sent twice (same counter): the copy is rejected, 1.
        auto frames = tx.tick(cruising(), tick++, false, fsmh::Model::fsm_h);
        frames.insert(frames.begin() + 3, frames[2]);
        auto st = statuses(ecu.run(frames));
        REQUIRE(st.size() == 1U);
        CHECK(st[0].RxCounterErrors == 1U);
        // EgoLong's counter jumps by 4 (3 frames lost): 1 + 3 = 4.
        tx.counters[0] = static_cast<std::uint8_t>((tx.counters[0] + 3U) & 15U);
        CHECK(status_after({}).RxCounterErrors == 4U);
        CHECK(ecu.core.counters().rx_counter_repeated == 1U);
        CHECK(ecu.core.counters().rx_counter_skipped == 1U);
        CHECK(ecu.core.counters().rx_counter_lost == 3U);
        // Saturation: 10 jumps of 8 (7 lost each) = 70 more frames: 63.
        for (int k = 0; k < 10; ++k) {
            tx.counters[1] = static_cast<std::uint8_t>((tx.counters[1] + 7U) & 15U);
            (void)status_after({});
        }
        CHECK(ecu.core.counters().rx_counter_lost == 73U);
        CHECK(status_after({}).RxCounterErrors == 63U);
    }
    SECTION("RxCrcErrors and RxDlcErrors count rejected frames, saturating at 63") {
        CHECK(status_after({bad_crc_target_pos(2U, 0U), bad_crc_target_pos(3U, 0U)}).RxCrcErrors == 2U);
        std::vector<Frame> bad;
        for (int k = 0; k < 70; ++k) {
            bad.push_back(bad_crc_target_pos(1U, static_cast<std::uint8_t>(k & 15)));
            Frame short_frame{};
            (void)fsmh_can::encode(fsmh_can::msg::EgoLong{}, 0U, 3U, short_frame);
            short_frame.dlc = static_cast<std::uint8_t>(k % 8);  // 0..7: never 8
            bad.push_back(short_frame);
        }
        const Status st = status_after(bad);
        CHECK(ecu.core.counters().rx_crc_errors == 72U);
        CHECK(ecu.core.counters().rx_dlc_errors == 70U);
        CHECK(st.RxCrcErrors == 63U);
        CHECK(st.RxDlcErrors == 63U);
        CHECK(st.RxCounterErrors == 0U);  // slots 1 and 3 never accepted a frame: no gap to count
    }
    SECTION("RxUnknownIds: ids not in the DBC and slots not served; RxWrongDirection: ECU->SIM ids") {
        Frame cmd_frame{};
        (void)fsmh_can::encode(fsmh_can::msg::Command{}, 0U, 0U, cmd_frame);
        Frame lat_frame{};
        (void)fsmh_can::encode(fsmh_can::msg::ExplainLat{}, 0U, 9U, lat_frame);  // slot 9 > slots: still wrong direction
        const std::vector<Frame> foreign = {
            raw_frame(0x1C0U),      // after ObjectSize's slots, before Command's: unknown
            raw_frame(0x7FFU),      // unknown
            raw_frame(0x050U, 3U),  // unknown (DLC irrelevant)
            raw_frame(0x104U),      // Sync of slot 4: the ECU serves 4 slots (0..3): unknown
            cmd_frame,              // Command 0x200: wrong direction
            lat_frame,              // ExplainLat 0x2A9: wrong direction
            raw_frame(0x300U),      // EcuStatus: wrong direction
        };
        const Status st = status_after(foreign);
        CHECK(st.RxUnknownIds == 4U);
        CHECK(st.RxWrongDirection == 3U);
        CHECK(st.WireFaults == 0U);  // neither is a wire fault of a served slot
        CHECK(st.EcuState == Status::kEcuState_running);
        std::vector<Frame> many;
        for (int k = 0; k < 70; ++k) {
            many.push_back(raw_frame(0x7F0U));
            many.push_back(raw_frame(0x20FU));  // Command of slot 15
        }
        const Status sat = status_after(many);
        CHECK(ecu.core.counters().rx_unknown_id == 74U);
        CHECK(ecu.core.counters().rx_wrong_direction == 73U);
        CHECK(sat.RxUnknownIds == 63U);
        CHECK(sat.RxWrongDirection == 63U);
    }
    SECTION("RxTimeouts: one event per message and outage, not per fail-safe step; saturates at 63") {
        // Outage 1: object 0's ObjectPos missing for 6 syncs (6 incomplete ticks: 6 fail-safe steps, 1 event).
        // Its frames are "lost" (the sender's counter advances): after a timeout the next frame is
        // a first frame, so no counter error.
        auto without_target_pos = [&](std::uint32_t t) {
            auto frames = tx.tick(cruising(), t, false, fsmh::Model::fsm_h);
            frames.erase(frames.begin() + 2);
            return frames;
        };
        const std::uint32_t before = ecu.core.counters().failsafe_steps;
        for (int k = 0; k < 6; ++k) {
            (void)ecu.run(without_target_pos(tick++));
        }
        CHECK(ecu.core.counters().failsafe_steps - before == 6U);
        Status st = status_after({});
        CHECK(st.RxTimeouts == 1U);
        CHECK(st.RxCounterErrors == 0U);
        CHECK(st.WireFaults == 0U);  // the resumed tick is clean
        // Outage 2 (4 syncs): 2 events.
        for (int k = 0; k < 4; ++k) {
            (void)ecu.run(without_target_pos(tick++));
        }
        st = status_after({});
        CHECK(st.RxTimeouts == 2U);
        // 62 more outages: 64 events, shown as 63.
        for (int outage = 0; outage < 62; ++outage) {
            for (int k = 0; k < 4; ++k) {
                (void)ecu.run(without_target_pos(tick++));
            }
            (void)status_after({});
        }
        CHECK(ecu.core.counters().timeouts == 64U);
        CHECK(status_after({}).RxTimeouts == 63U);
    }
    SECTION("Overruns: counted by the loop, saturating at 255 (8 bits)") {
        for (int k = 0; k < 300; ++k) {
            ecu.core.note_overrun();
        }
        CHECK(status_after({}).Overruns == 255U);
    }
}

TEST_CASE("EcuStatus RxTimeouts in real time: one event per outage, not one per 10 ms cycle", "[ecu][status]") {
    Ecu ecu(fsmh_port::EcuMode::realtime, 1U, 0.01);
    Sender tx;
    const std::int64_t ms = 1000000;
    auto data = [&](std::int64_t t_ms) {
        auto f = tx.tick(cruising(), 0, false, fsmh::Model::fsm_h);
        f.pop_back();  // no sync in real time
        (void)ecu.run(f, t_ms * ms);
    };
    std::vector<Status> st;
    std::uint32_t failsafe_cycles = 0U;
    // 0..190 ms data every 10 ms; 200..690 ms nothing; 700..990 ms data again; 1000..1490 nothing.
    for (std::int64_t t = 0; t < 1500; t += 10) {
        const bool sending = (t < 200) || ((t >= 700) && (t < 1000));
        if (sending) {
            data(t);
        }
        const auto out = ecu.cycle(t * ms);
        for (const Frame& f : out) {
            fsmh_can::msg::Command c{};
            std::uint8_t c8 = 0U;
            std::uint8_t s8 = 0U;
            if (fsmh_can::decode(f, c, c8, s8) == fsmh_can::DecodeStatus::ok && c.Phase == kFault) {
                ++failsafe_cycles;
            }
        }
        const auto s = statuses(out);
        st.insert(st.end(), s.begin(), s.end());
    }
    // No sync: the objects are those whose ObjectPos arrived (object 0). Its ObjectPos last received at 190 ms: stale when now - 190 > 300, i.e. from 500 ms to 690 ms (20
    // cycles), and from 1300 ms (last at 990) to 1490 ms (20 cycles): 40 fail-safe cycles, 2 events.
    CHECK(failsafe_cycles == 40U);
    CHECK(ecu.core.counters().timeouts == 2U);
    REQUIRE(st.size() == 15U);  // 0, 100, ..., 1400 ms
    CHECK(st[4].WireFaults == 0U);     // 400 ms: not yet stale
    CHECK(st[5].WireFaults == 0x01U);  // 500 ms
    CHECK(st[5].RxTimeouts == 1U);
    CHECK(st[6].RxTimeouts == 1U);     // still the same outage
    CHECK(st[7].WireFaults == 0x01U);  // 700 ms: fresh again, but 610..690 were stale steps
    CHECK(st[7].EcuState == Status::kEcuState_failsafe);
    CHECK(st[8].WireFaults == 0U);     // 710..800: clean
    CHECK(st[8].EcuState == Status::kEcuState_running);
    CHECK(st[13].RxTimeouts == 2U);
    CHECK(st[14].RxTimeouts == 2U);
}
