// Test support of the ECU core tests (test_ecu_core.cpp, test_ecu_status.cpp): a
// minimal simulator side (one slot's frames with running alive counters), a
// cruising perception, and an EcuCore with its output buffer.
#pragma once

#include <catch2/catch.hpp>

#include <vector>

#include "fsmh_can/fsmh_codec.hpp"
#include "fsmh_can/mapping.hpp"
#include "fsmh_port/ecu_core.hpp"

namespace fsmh_port_test {

using fsmh_can::Frame;

/// The simulator side, minimal: encodes one slot's frames with running counters (one per
/// message and slot): EgoLong, EgoLat, then per object k < object_count(p) ObjectPos,
/// ObjectMotion, ObjectSize, and the sync (last) with ObjectCount.
struct Sender {
    enum : std::size_t { kEgoLong = 0, kEgoLat = 1, kPos = 2, kMotion = 3, kSync = 4, kSize = 5 };
    std::uint8_t counters[6] = {0, 0, 0, 0, 0, 0};
    std::uint8_t slot = 0U;
    std::vector<Frame> tick(const fsmh::Perception& p, std::uint32_t tick, bool case_start, fsmh::Model model,
                            bool with_data = true) {
        std::vector<Frame> out;
        fsmh_can::PerceptionMessages pm{};
        fsmh_can::perception_to_messages(p, pm);
        Frame f{};
        if (with_data) {
            (void)fsmh_can::encode(pm.ego_long, counters[kEgoLong]++ & 15U, slot, f);
            out.push_back(f);
            (void)fsmh_can::encode(pm.ego_lat, counters[kEgoLat]++ & 15U, slot, f);
            out.push_back(f);
            for (std::size_t k = 0U; k < pm.object_count; ++k) {
                (void)fsmh_can::encode(pm.pos[k], counters[kPos]++ & 15U, slot, f);
                out.push_back(f);
                (void)fsmh_can::encode(pm.motion[k], counters[kMotion]++ & 15U, slot, f);
                out.push_back(f);
                (void)fsmh_can::encode(pm.size[k], counters[kSize]++ & 15U, slot, f);
                out.push_back(f);
            }
        }
        fsmh_can::msg::Sync s{};
        s.Tick = tick;
        s.Model = static_cast<std::uint8_t>(model);
        s.CaseStart = case_start ? 1U : 0U;
        s.ObjectCount = pm.object_count;
        (void)fsmh_can::encode(s, counters[kSync]++ & 15U, slot, f);
        out.push_back(f);
        for (auto& c8 : counters) {
            c8 = static_cast<std::uint8_t>(c8 & 15U);
        }
        return out;
    }
};

inline fsmh::Perception cruising() {
    fsmh::Perception p{};
    p.ego_speed_mps = fsmh::R(30.0);
    p.objects[0].valid = 1U;
    p.objects[0].rel_x_m = fsmh::R(80.0);
    p.objects[0].rel_y_m = fsmh::R(3.5);
    p.objects[0].speed_mps = fsmh::R(25.0);
    p.objects[0].length_m = fsmh::R(4.3);
    p.objects[0].width_m = fsmh::R(1.9);
    p.left_lane_free = 1U;
    p.right_lane_free = 1U;
    return p;
}

struct Ecu {
    fsmh_port::EcuCore core;
    Frame out[fsmh_port::kMaxTxPerCall];
    explicit Ecu(fsmh_port::EcuMode mode = fsmh_port::EcuMode::lockstep, std::uint8_t slots = 1U,
                 double dt_s = 0.1) {
        fsmh_port::EcuConfig cfg;
        cfg.params = fsmh::params_paper();
        cfg.params.dt_s = fsmh::R(dt_s);
        cfg.slots = slots;
        cfg.mode = mode;
        const char* bad = "";
        REQUIRE(core.init(cfg, bad));
    }
    /// Feed frames; return every frame the ECU produced, in order.
    std::vector<Frame> run(const std::vector<Frame>& frames, std::int64_t now = 0) {
        std::vector<Frame> all;
        for (const Frame& f : frames) {
            const std::size_t n = core.on_frame(f, now, out, fsmh_port::kMaxTxPerCall);
            all.insert(all.end(), out, out + n);
        }
        return all;
    }
    /// Real time: one cycle; every frame produced.
    std::vector<Frame> cycle(std::int64_t now) {
        const std::size_t n = core.on_cycle(now, out, fsmh_port::kMaxTxPerCall);
        return std::vector<Frame>(out, out + n);
    }
    /// Feed frames; return the decoded command of the last command frame produced (if any).
    bool feed(const std::vector<Frame>& frames, fsmh_can::msg::Command& cmd, std::int64_t now = 0) {
        bool got = false;
        for (const Frame& f : frames) {
            const std::size_t n = core.on_frame(f, now, out, fsmh_port::kMaxTxPerCall);
            for (std::size_t k = 0; k < n; ++k) {
                std::uint8_t counter = 0U;
                std::uint8_t slot = 0U;
                if (fsmh_can::decode(out[k], cmd, counter, slot) == fsmh_can::DecodeStatus::ok) {
                    got = true;
                }
            }
        }
        return got;
    }
};

constexpr std::uint8_t kFault = fsmh_can::msg::Command::kPhase_fault;

}  // namespace fsmh_port_test
