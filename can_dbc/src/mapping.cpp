// fsmh — library types <-> CAN message structs (see fsmh_can/mapping.hpp).
#include "fsmh_can/mapping.hpp"

namespace fsmh_can {
namespace {

constexpr std::uint8_t kPhaseMax = static_cast<std::uint8_t>(fsmh::Phase::fault);
constexpr std::uint8_t kBranchMax = static_cast<std::uint8_t>(fsmh::Branch::completion);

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
    out.branch = (in.Branch <= kBranchMax) ? static_cast<fsmh::Branch>(in.Branch) : fsmh::Branch::not_evaluated;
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

void perception_to_messages(const fsmh::Perception& in, msg::EgoLong& ego_long, msg::EgoLat& ego_lat,
                            msg::TargetPos& target_pos, msg::TargetMotion& target_motion) noexcept {
    ego_long.EgoSpeed = in.ego_speed_mps;
    ego_long.EgoAccel = in.ego_accel_mps2;
    ego_lat.EgoLatPos = in.ego_lat_pos_m;
    ego_lat.EgoLatSpeed = in.ego_lat_speed_mps;
    ego_lat.LeftLaneFree = in.left_lane_free;
    ego_lat.RightLaneFree = in.right_lane_free;
    target_pos.TargetRelX = in.objects[0].rel_x_m;
    target_pos.TargetRelY = in.objects[0].rel_y_m;
    target_pos.TargetPresent = in.objects[0].valid;
    target_motion.TargetSpeed = in.objects[0].speed_mps;
    target_motion.TargetLatSpeed = in.objects[0].lat_speed_mps;
    target_motion.TargetLength = in.objects[0].length_m;
    target_motion.TargetWidth = in.objects[0].width_m;
}

fsmh::Perception perception_from_messages(const msg::EgoLong& ego_long, const msg::EgoLat& ego_lat,
                                          const msg::TargetPos& target_pos,
                                          const msg::TargetMotion& target_motion) noexcept {
    fsmh::Perception out{};
    out.ego_speed_mps = ego_long.EgoSpeed;
    out.ego_accel_mps2 = ego_long.EgoAccel;
    out.ego_lat_pos_m = ego_lat.EgoLatPos;
    out.ego_lat_speed_mps = ego_lat.EgoLatSpeed;
    out.objects[0].rel_x_m = target_pos.TargetRelX;
    out.objects[0].rel_y_m = target_pos.TargetRelY;
    out.objects[0].speed_mps = target_motion.TargetSpeed;
    out.objects[0].lat_speed_mps = target_motion.TargetLatSpeed;
    out.objects[0].length_m = target_motion.TargetLength;
    out.objects[0].width_m = target_motion.TargetWidth;
    out.objects[0].valid = target_pos.TargetPresent;
    out.left_lane_free = ego_lat.LeftLaneFree;
    out.right_lane_free = ego_lat.RightLaneFree;
    return out;
}

void command_to_messages(const fsmh::Command& in, std::uint32_t tick, msg::Command& command,
                         msg::ExplainPfs& pfs, msg::ExplainCfs& cfs, msg::ExplainPfsLc& pfs_lc,
                         msg::ExplainCfsLc& cfs_lc, msg::ExplainLat& lat) noexcept {
    command.Ax = in.ax_mps2;
    command.Ay = in.ay_mps2;
    command.Phase = static_cast<std::uint8_t>(in.phase);
    command.Faults = static_cast<std::uint16_t>(in.faults & wire_fault::kOnWire);
    command.TickEcho = static_cast<std::uint8_t>(tick & 0x1FU);
    metric_to_message(in.why.pfs, pfs);
    metric_to_message(in.why.cfs, cfs);
    metric_to_message(in.why.pfs_lc, pfs_lc);
    metric_to_message(in.why.cfs_lc, cfs_lc);
    lat.LatRemaining = in.why.lat_remaining_m;
    lat.BrakeDemand = in.why.brake_demand_mps2;
    lat.TicksLeft = (in.why.ticks_left > 0) ? static_cast<std::uint32_t>(in.why.ticks_left) : 0U;
    lat.EscapeSign = in.why.escape_sign;
    lat.EscapeBlocked = in.why.escape_blocked;
    lat.Reacted = in.why.reacted;
}

fsmh::Command command_from_messages(const msg::Command& command, const msg::ExplainPfs& pfs,
                                    const msg::ExplainCfs& cfs, const msg::ExplainPfsLc& pfs_lc,
                                    const msg::ExplainCfsLc& cfs_lc, const msg::ExplainLat& lat) noexcept {
    fsmh::Command out{};
    out.ax_mps2 = command.Ax;
    out.ay_mps2 = command.Ay;
    out.why.pfs = metric_from_message(pfs);
    out.why.cfs = metric_from_message(cfs);
    out.why.pfs_lc = metric_from_message(pfs_lc);
    out.why.cfs_lc = metric_from_message(cfs_lc);
    out.why.lat_remaining_m = lat.LatRemaining;
    out.why.lat_stop_comf_m = fsmh::R(0.0);
    out.why.lat_stop_evasive_m = fsmh::R(0.0);
    out.why.brake_demand_mps2 = lat.BrakeDemand;
    // TicksLeft is 17 bits: always representable as int32.
    out.why.ticks_left = static_cast<std::int32_t>(lat.TicksLeft & 0x7FFFFFFFU);
    out.why.escape_sign = lat.EscapeSign;
    out.why.escape_blocked = lat.EscapeBlocked;
    out.why.overlap = 0U;
    out.why.reacted = lat.Reacted;
    out.faults = command.Faults;
    out.phase = (command.Phase <= kPhaseMax) ? static_cast<fsmh::Phase>(command.Phase) : fsmh::Phase::fault;
    return out;
}

fsmh::Perception quantize(const fsmh::Perception& in, EncodeStatus& status) noexcept {
    msg::EgoLong ego_long{};
    msg::EgoLat ego_lat{};
    msg::TargetPos target_pos{};
    msg::TargetMotion target_motion{};
    perception_to_messages(in, ego_long, ego_lat, target_pos, target_motion);
    msg::EgoLong ego_long_rx{};
    msg::EgoLat ego_lat_rx{};
    msg::TargetPos target_pos_rx{};
    msg::TargetMotion target_motion_rx{};
    status = round_trip(ego_long, ego_long_rx);
    status = worst(status, round_trip(ego_lat, ego_lat_rx));
    status = worst(status, round_trip(target_pos, target_pos_rx));
    status = worst(status, round_trip(target_motion, target_motion_rx));
    return perception_from_messages(ego_long_rx, ego_lat_rx, target_pos_rx, target_motion_rx);
}

fsmh::Perception quantize(const fsmh::Perception& in) noexcept {
    EncodeStatus status = EncodeStatus::ok;
    return quantize(in, status);
}

fsmh::Command quantize(const fsmh::Command& in, std::uint32_t tick, EncodeStatus& status) noexcept {
    msg::Command command{};
    msg::ExplainPfs pfs{};
    msg::ExplainCfs cfs{};
    msg::ExplainPfsLc pfs_lc{};
    msg::ExplainCfsLc cfs_lc{};
    msg::ExplainLat lat{};
    command_to_messages(in, tick, command, pfs, cfs, pfs_lc, cfs_lc, lat);
    msg::Command command_rx{};
    msg::ExplainPfs pfs_rx{};
    msg::ExplainCfs cfs_rx{};
    msg::ExplainPfsLc pfs_lc_rx{};
    msg::ExplainCfsLc cfs_lc_rx{};
    msg::ExplainLat lat_rx{};
    status = round_trip(command, command_rx);
    status = worst(status, round_trip(pfs, pfs_rx));
    status = worst(status, round_trip(cfs, cfs_rx));
    status = worst(status, round_trip(pfs_lc, pfs_lc_rx));
    status = worst(status, round_trip(cfs_lc, cfs_lc_rx));
    status = worst(status, round_trip(lat, lat_rx));
    return command_from_messages(command_rx, pfs_rx, cfs_rx, pfs_lc_rx, cfs_lc_rx, lat_rx);
}

fsmh::Command quantize(const fsmh::Command& in, std::uint32_t tick) noexcept {
    EncodeStatus status = EncodeStatus::ok;
    return quantize(in, tick, status);
}

}  // namespace fsmh_can
