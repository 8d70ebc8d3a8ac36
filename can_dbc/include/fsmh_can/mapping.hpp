// fsmh — mapping between the library's types (fsmh::Perception,
// fsmh::Command) and the generated CAN message structs (fsmh_can::msg::*).
//
// What travels (everything else is set to 0 by the *_from_messages side):
//
//   Perception -> EgoLong   ego_speed_mps, ego_accel_mps2
//              -> EgoLat    ego_lat_pos_m, ego_lat_speed_mps, left_lane_free, right_lane_free
//              -> TargetPos objects[0].rel_x_m, rel_y_m, valid (one object on the wire)
//              -> TargetMotion objects[0].speed_mps, lat_speed_mps, length_m, width_m
//              (reserved0/reserved1 do not travel: 0)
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

#include <cstdint>

#include "fsmh/types.hpp"
#include "fsmh_can/codec_types.hpp"
#include "fsmh_can/fsmh_codec.hpp"

namespace fsmh_can {

void perception_to_messages(const fsmh::Perception& in, msg::EgoLong& ego_long, msg::EgoLat& ego_lat,
                            msg::TargetPos& target_pos, msg::TargetMotion& target_motion) noexcept;

fsmh::Perception perception_from_messages(const msg::EgoLong& ego_long, const msg::EgoLat& ego_lat,
                                          const msg::TargetPos& target_pos,
                                          const msg::TargetMotion& target_motion) noexcept;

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

/// What a receiver of the four perception frames sees.
fsmh::Perception quantize(const fsmh::Perception& in) noexcept;
/// As above; `status` is the worst encode status of the four frames.
fsmh::Perception quantize(const fsmh::Perception& in, EncodeStatus& status) noexcept;

/// What a receiver of the seven command frames sees.
fsmh::Command quantize(const fsmh::Command& in, std::uint32_t tick) noexcept;
/// As above; `status` is the worst encode status of the seven frames.
fsmh::Command quantize(const fsmh::Command& in, std::uint32_t tick, EncodeStatus& status) noexcept;

}  // namespace fsmh_can
