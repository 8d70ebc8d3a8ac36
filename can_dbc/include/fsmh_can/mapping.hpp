// fsmh — mapping between the library's types (fsmh::Perception,
// fsmh::Command) and the generated CAN message structs (fsmh_can::msg::*).
//
// What travels (everything else is set to 0 by the *_from_messages side):
//
//   Perception -> EgoLong   ego_speed_mps, ego_accel_mps2
//              -> EgoLat    ego_lat_pos_m, ego_lat_speed_mps, left_lane_free, right_lane_free
//              -> Sync.ObjectCount  object_count(): the last valid object's index + 1 (0: none)
//              -> ObjectPos[k]    objects[k].rel_x_m, rel_y_m, valid    (ObjIndex = k, k < count)
//              -> ObjectMotion[k] objects[k].speed_mps, lat_speed_mps   (ObjIndex = k, k < count)
//              -> ObjectSize[k]   objects[k].length_m, width_m          (ObjIndex = k, k < count)
//              Objects from the count on do not travel and read as empty (all 0, valid 0);
//              an empty slot below the count travels with ObjValid 0. Reserved fields: 0.
//
//   Command    -> Command   ax_mps2, ay_mps2, phase, faults & 0x0FFF, TickEcho = tick % 32
//              -> ExplainPfs/Cfs/PfsLc/CfsLc  why.<metric>.value, safe_dist_m, unsafe_dist_m, branch
//              -> ExplainLat why.lat_remaining_m, brake_demand_mps2, ticks_left (< 0 sent as 0),
//                            escape_sign, escape_blocked, reacted
//              -> ExplainRule why.rule.value, threshold, quantity, branch, large_ttc, why.rule_object
//                            (0..7; kNoObject and any other index as RuleObject 15 "none")
//              NOT on the wire (0 after decoding): why.<metric>.dist_m, why.lat_stop_comf_m,
//              why.lat_stop_evasive_m, why.overlap, faults bits 12..15, all reserved fields;
//              why.pfs_object, cfs_object, lat_object, blocking_object read kNoObject.
//
// Values outside a signal's range are clamped by encode() (status saturated);
// NaN is sent as 0 (status invalid). A received Phase above 5 (fault) reads as
// Phase::fault, a received Branch above 9 (completion) as Branch::not_evaluated.
//
// quantize() = to messages, encode, decode, back: exactly what a receiver of
// the frames sees (independent of the counter and slot used).
//
// ECU-side code: no allocation, no exceptions, no OS, no state.
#pragma once

#include <array>
#include <cstdint>

#include "fsmh/types.hpp"
#include "fsmh_can/codec_types.hpp"
#include "fsmh_can/fsmh_codec.hpp"

namespace fsmh_can {

/// The perception of one tick as message structs: the ego messages, the sync's object count and
/// one ObjectPos/ObjectMotion/ObjectSize per object index (only 0..object_count-1 travel).
struct PerceptionMessages {
    msg::EgoLong ego_long;
    msg::EgoLat ego_lat;
    std::uint8_t object_count;  ///< Sync.ObjectCount, 0..kMaxObjects
    std::array<msg::ObjectPos, fsmh::kMaxObjects> pos;
    std::array<msg::ObjectMotion, fsmh::kMaxObjects> motion;
    std::array<msg::ObjectSize, fsmh::kMaxObjects> size;
};

/// Objects that travel: the index of the last object with valid != 0, plus 1 (0 when none is valid).
std::uint8_t object_count(const fsmh::Perception& in) noexcept;

/// Fills every message; object k's ObjIndex is k. object_count = object_count(in).
void perception_to_messages(const fsmh::Perception& in, PerceptionMessages& out) noexcept;

/// Objects 0..min(object_count, kMaxObjects)-1 from their messages, the others empty.
fsmh::Perception perception_from_messages(const PerceptionMessages& in) noexcept;

/// The frames of one step's answer, as message structs (the ECU sends the
/// explanations on change, the Command always; see README "Bench users").
struct CommandMessages {
    msg::Command command;
    msg::ExplainPfs pfs;
    msg::ExplainCfs cfs;
    msg::ExplainPfsLc pfs_lc;
    msg::ExplainCfsLc cfs_lc;
    msg::ExplainLat lat;
    msg::ExplainRule rule;
};

/// `tick` is the sync tick this command answers (TickEcho = tick % 32).
void command_to_messages(const fsmh::Command& in, std::uint32_t tick, CommandMessages& out) noexcept;

fsmh::Command command_from_messages(const CommandMessages& in) noexcept;

/// What a receiver of the perception frames (ego, and the objects below the count) sees.
fsmh::Perception quantize(const fsmh::Perception& in) noexcept;
/// As above; `status` is the worst encode status of those frames.
fsmh::Perception quantize(const fsmh::Perception& in, EncodeStatus& status) noexcept;

/// What a receiver of the seven command frames sees.
fsmh::Command quantize(const fsmh::Command& in, std::uint32_t tick) noexcept;
/// As above; `status` is the worst encode status of the seven frames.
fsmh::Command quantize(const fsmh::Command& in, std::uint32_t tick, EncodeStatus& status) noexcept;

}  // namespace fsmh_can
