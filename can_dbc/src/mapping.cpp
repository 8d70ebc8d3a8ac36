// fsmh — library types <-> CAN message structs (see fsmh_can/mapping.hpp).
#include "fsmh_can/mapping.hpp"

namespace fsmh_can {
namespace {

constexpr std::uint8_t kPhaseMax = static_cast<std::uint8_t>(fsmh::Phase::fault);
constexpr std::uint8_t kBranchMax = static_cast<std::uint8_t>(fsmh::Branch::completion);
constexpr std::uint8_t kQuantityMax = static_cast<std::uint8_t>(fsmh::RuleQuantity::ttc_s);

fsmh::Branch branch_from_wire(std::uint8_t raw) noexcept {
    return (raw <= kBranchMax) ? static_cast<fsmh::Branch>(raw) : fsmh::Branch::not_evaluated;
}

/// An object index of the explanation on the wire: 0..kMaxObjects-1 as itself, anything else
/// (kNoObject) as the "none" value of the 4-bit signal.
std::uint8_t object_to_wire(std::uint8_t index) noexcept {
    return (index < fsmh::kMaxObjects) ? index : msg::ExplainRule::kRuleObject_none;
}

static_assert(fsmh::kMaxObjects <= msg::ExplainRule::kRuleObject_none, "an object index must not read as none");

std::uint8_t object_from_wire(std::uint8_t raw) noexcept {
    return (raw < fsmh::kMaxObjects) ? raw : fsmh::kNoObject;
}

template <class Explain>
void metric_to_message(const fsmh::Metric& in, Explain& out) noexcept {
    out.Value = in.value;
    out.SafeDist = in.safe_dist_m;
    out.UnsafeDist = in.unsafe_dist_m;
    out.Branch = static_cast<std::uint8_t>(in.branch);
}

template <class Explain>
fsmh::Metric metric_from_message(const Explain& in) noexcept {
    fsmh::Metric out{};
    out.value = in.Value;
    out.dist_m = fsmh::R(0.0);
    out.safe_dist_m = in.SafeDist;
    out.unsafe_dist_m = in.UnsafeDist;
    out.branch = branch_from_wire(in.Branch);
    return out;
}

template <class Msg>
EncodeStatus round_trip(const Msg& in, Msg& out) noexcept {
    Frame frame{};
    const EncodeStatus status = encode(in, 0U, 0U, frame);
    std::uint8_t counter = 0U;
    std::uint8_t slot = 0U;
    // A frame this codec just encoded always decodes (id, DLC and CRC are its own).
    static_cast<void>(decode(frame, out, counter, slot));
    return status;
}

}  // namespace

std::uint8_t object_count(const fsmh::Perception& in) noexcept {
    std::uint8_t count = 0U;
    for (std::size_t k = 0U; k < fsmh::kMaxObjects; ++k) {
        if (in.objects[k].valid != 0U) {
            count = static_cast<std::uint8_t>(k + 1U);
        }
    }
    return count;
}

void perception_to_messages(const fsmh::Perception& in, PerceptionMessages& out) noexcept {
    out.ego_long.EgoSpeed = in.ego_speed_mps;
    out.ego_long.EgoAccel = in.ego_accel_mps2;
    out.ego_lat.EgoLatPos = in.ego_lat_pos_m;
    out.ego_lat.EgoLatSpeed = in.ego_lat_speed_mps;
    out.ego_lat.LeftLaneFree = in.left_lane_free;
    out.ego_lat.RightLaneFree = in.right_lane_free;
    out.object_count = object_count(in);
    for (std::size_t k = 0U; k < fsmh::kMaxObjects; ++k) {
        const fsmh::Object& o = in.objects[k];
        const auto index = static_cast<std::uint8_t>(k);
        out.pos[k].ObjIndex = index;
        out.pos[k].ObjRelX = o.rel_x_m;
        out.pos[k].ObjRelY = o.rel_y_m;
        out.pos[k].ObjValid = o.valid;
        out.motion[k].ObjIndex = index;
        out.motion[k].ObjSpeed = o.speed_mps;
        out.motion[k].ObjLatSpeed = o.lat_speed_mps;
        out.size[k].ObjIndex = index;
        out.size[k].ObjLength = o.length_m;
        out.size[k].ObjWidth = o.width_m;
    }
}

fsmh::Perception perception_from_messages(const PerceptionMessages& in) noexcept {
    fsmh::Perception out{};
    out.ego_speed_mps = in.ego_long.EgoSpeed;
    out.ego_accel_mps2 = in.ego_long.EgoAccel;
    out.ego_lat_pos_m = in.ego_lat.EgoLatPos;
    out.ego_lat_speed_mps = in.ego_lat.EgoLatSpeed;
    const std::size_t count = (in.object_count < fsmh::kMaxObjects) ? in.object_count : fsmh::kMaxObjects;
    for (std::size_t k = 0U; k < count; ++k) {
        fsmh::Object& o = out.objects[k];
        o.rel_x_m = in.pos[k].ObjRelX;
        o.rel_y_m = in.pos[k].ObjRelY;
        o.speed_mps = in.motion[k].ObjSpeed;
        o.lat_speed_mps = in.motion[k].ObjLatSpeed;
        o.length_m = in.size[k].ObjLength;
        o.width_m = in.size[k].ObjWidth;
        o.valid = in.pos[k].ObjValid;
    }
    out.left_lane_free = in.ego_lat.LeftLaneFree;
    out.right_lane_free = in.ego_lat.RightLaneFree;
    return out;
}

void command_to_messages(const fsmh::Command& in, std::uint32_t tick, CommandMessages& out) noexcept {
    out.command.Ax = in.ax_mps2;
    out.command.Ay = in.ay_mps2;
    out.command.Phase = static_cast<std::uint8_t>(in.phase);
    out.command.Faults = static_cast<std::uint16_t>(in.faults & wire_fault::kOnWire);
    out.command.TickEcho = static_cast<std::uint8_t>(tick & 0x1FU);
    metric_to_message(in.why.pfs, out.pfs);
    metric_to_message(in.why.cfs, out.cfs);
    metric_to_message(in.why.pfs_lc, out.pfs_lc);
    metric_to_message(in.why.cfs_lc, out.cfs_lc);
    out.lat.LatRemaining = in.why.lat_remaining_m;
    out.lat.BrakeDemand = in.why.brake_demand_mps2;
    out.lat.TicksLeft = (in.why.ticks_left > 0) ? static_cast<std::uint32_t>(in.why.ticks_left) : 0U;
    out.lat.EscapeSign = in.why.escape_sign;
    out.lat.EscapeBlocked = in.why.escape_blocked;
    out.lat.Reacted = in.why.reacted;
    out.rule.Value = in.why.rule.value;
    out.rule.Threshold = in.why.rule.threshold;
    out.rule.Quantity = static_cast<std::uint8_t>(in.why.rule.quantity);
    out.rule.Branch = static_cast<std::uint8_t>(in.why.rule.branch);
    out.rule.LargeTtc = in.why.rule.large_ttc;
    out.rule.RuleObject = object_to_wire(in.why.rule_object);
}

fsmh::Command command_from_messages(const CommandMessages& in) noexcept {
    fsmh::Command out{};
    out.ax_mps2 = in.command.Ax;
    out.ay_mps2 = in.command.Ay;
    out.why.pfs = metric_from_message(in.pfs);
    out.why.cfs = metric_from_message(in.cfs);
    out.why.pfs_lc = metric_from_message(in.pfs_lc);
    out.why.cfs_lc = metric_from_message(in.cfs_lc);
    out.why.lat_remaining_m = in.lat.LatRemaining;
    out.why.lat_stop_comf_m = fsmh::R(0.0);
    out.why.lat_stop_evasive_m = fsmh::R(0.0);
    out.why.brake_demand_mps2 = in.lat.BrakeDemand;
    // TicksLeft is 17 bits: always representable as int32.
    out.why.ticks_left = static_cast<std::int32_t>(in.lat.TicksLeft & 0x7FFFFFFFU);
    out.why.escape_sign = in.lat.EscapeSign;
    out.why.escape_blocked = in.lat.EscapeBlocked;
    out.why.overlap = 0U;
    out.why.reacted = in.lat.Reacted;
    out.why.rule.value = in.rule.Value;
    out.why.rule.threshold = in.rule.Threshold;
    out.why.rule.quantity = (in.rule.Quantity <= kQuantityMax) ? static_cast<fsmh::RuleQuantity>(in.rule.Quantity)
                                                               : fsmh::RuleQuantity::none;
    out.why.rule.branch = branch_from_wire(in.rule.Branch);
    out.why.rule.large_ttc = in.rule.LargeTtc;
    out.why.rule_object = object_from_wire(in.rule.RuleObject);
    out.why.pfs_object = fsmh::kNoObject;
    out.why.cfs_object = fsmh::kNoObject;
    out.why.lat_object = fsmh::kNoObject;
    out.why.blocking_object = fsmh::kNoObject;
    out.faults = in.command.Faults;
    out.phase = (in.command.Phase <= kPhaseMax) ? static_cast<fsmh::Phase>(in.command.Phase) : fsmh::Phase::fault;
    return out;
}

fsmh::Perception quantize(const fsmh::Perception& in, EncodeStatus& status) noexcept {
    PerceptionMessages tx{};
    perception_to_messages(in, tx);
    PerceptionMessages rx{};
    rx.object_count = tx.object_count;
    status = round_trip(tx.ego_long, rx.ego_long);
    status = worst(status, round_trip(tx.ego_lat, rx.ego_lat));
    for (std::size_t k = 0U; k < tx.object_count; ++k) {
        status = worst(status, round_trip(tx.pos[k], rx.pos[k]));
        status = worst(status, round_trip(tx.motion[k], rx.motion[k]));
        status = worst(status, round_trip(tx.size[k], rx.size[k]));
    }
    return perception_from_messages(rx);
}

fsmh::Perception quantize(const fsmh::Perception& in) noexcept {
    EncodeStatus status = EncodeStatus::ok;
    return quantize(in, status);
}

fsmh::Command quantize(const fsmh::Command& in, std::uint32_t tick, EncodeStatus& status) noexcept {
    CommandMessages tx{};
    command_to_messages(in, tick, tx);
    CommandMessages rx{};
    status = round_trip(tx.command, rx.command);
    status = worst(status, round_trip(tx.pfs, rx.pfs));
    status = worst(status, round_trip(tx.cfs, rx.cfs));
    status = worst(status, round_trip(tx.pfs_lc, rx.pfs_lc));
    status = worst(status, round_trip(tx.cfs_lc, rx.cfs_lc));
    status = worst(status, round_trip(tx.lat, rx.lat));
    status = worst(status, round_trip(tx.rule, rx.rule));
    return command_from_messages(rx);
}

fsmh::Command quantize(const fsmh::Command& in, std::uint32_t tick) noexcept {
    EncodeStatus status = EncodeStatus::ok;
    return quantize(in, tick, status);
}

}  // namespace fsmh_can
