// fsmh — the parts of a controller step that every model shares: the input
// check against the range table of types.hpp, the fail-safe command, and the
// JRC deceleration ramp. Internal to lib/ (not installed, not a public header).
#pragma once

#include "fsmh/controllers.hpp"

namespace fsmh::detail {

inline bool within(real_t v, real_t lo, real_t hi) noexcept { return (v >= lo) && (v <= hi); }

/// Fault bits for a perception (types.hpp table). NaN fails every comparison,
/// so finiteness is checked first and reported separately.
inline std::uint16_t check_perception(const Perception& in) noexcept {
    std::uint16_t faults = 0U;
    const bool ego_finite = is_finite(in.ego_speed_mps) && is_finite(in.ego_accel_mps2) &&
                            is_finite(in.ego_lat_pos_m) && is_finite(in.ego_lat_speed_mps);
    if (!ego_finite) {
        faults |= fault::kEgoNonFinite;
    } else if (!within(in.ego_speed_mps, R(0.0), InputRanges::ego_speed_max_mps) ||
               !within(in.ego_accel_mps2, -InputRanges::ego_accel_abs_max_mps2, InputRanges::ego_accel_abs_max_mps2) ||
               !within(in.ego_lat_pos_m, -InputRanges::ego_lat_pos_abs_max_m, InputRanges::ego_lat_pos_abs_max_m) ||
               !within(in.ego_lat_speed_mps, -InputRanges::lat_speed_abs_max_mps, InputRanges::lat_speed_abs_max_mps)) {
        faults |= fault::kEgoRange;
    } else {
        // ego fine
    }
    if ((in.target_present > 1U) || (in.left_lane_free > 1U) || (in.right_lane_free > 1U)) {
        faults |= fault::kFlags;
    }
    if (in.target_present == 1U) {
        const bool target_finite = is_finite(in.target_rel_x_m) && is_finite(in.target_rel_y_m) &&
                                   is_finite(in.target_speed_mps) && is_finite(in.target_lat_speed_mps) &&
                                   is_finite(in.target_length_m) && is_finite(in.target_width_m);
        if (!target_finite) {
            faults |= fault::kTargetNonFinite;
        } else if (!within(in.target_rel_x_m, -InputRanges::rel_x_abs_max_m, InputRanges::rel_x_abs_max_m) ||
                   !within(in.target_rel_y_m, -InputRanges::rel_y_abs_max_m, InputRanges::rel_y_abs_max_m) ||
                   !within(in.target_speed_mps, R(0.0), InputRanges::target_speed_max_mps) ||
                   !within(in.target_lat_speed_mps, -InputRanges::lat_speed_abs_max_mps,
                           InputRanges::lat_speed_abs_max_mps) ||
                   !(in.target_length_m > R(0.0)) || (in.target_length_m > InputRanges::length_max_m) ||
                   !(in.target_width_m > R(0.0)) || (in.target_width_m > InputRanges::width_max_m)) {
            faults |= fault::kTargetRange;
        } else {
            // target fine
        }
    }
    return faults;
}

inline Metric unused_metric(Branch branch) noexcept {
    Metric m{};
    m.branch = branch;
    return m;
}

/// The documented fail-safe (controllers.hpp): a_x = -failsafe_decel, a_y = 0, phase fault,
/// written into a zero-initialised Command.
inline void set_failsafe(const Setup& setup, std::uint16_t faults, Command& c) noexcept {
    const real_t decel = (setup.valid != 0U) ? setup.params.failsafe_decel_mps2 : kFallbackFailsafeDecel;
    c.ax_mps2 = -decel;
    c.ay_mps2 = R(0.0);
    c.phase = Phase::fault;
    c.faults = faults;
}

inline Command failsafe_command(const Setup& setup, std::uint16_t faults) noexcept {
    Command c{};
    set_failsafe(setup, faults, c);
    return c;
}

/// Fault bits for this tick, Setup first (an invalid Setup makes inputs moot).
inline std::uint16_t tick_faults(const Setup& setup, const Perception& in) noexcept {
    if (setup.valid == 0U) {
        return fault::kParams;
    }
    return check_perception(in);
}

inline std::int32_t saturating_increment(std::int32_t v) noexcept { return (v < kMaxDelayTicks) ? (v + 1) : v; }

/// JRC ramp: min(prev + rise, cap, demand).
inline real_t ramped_decel(const Setup& s, real_t previous, real_t demand) noexcept {
    return min_r(min_r(previous + s.decel_rise_per_tick_mps2, s.params.decel_cap_mps2), demand);
}

}  // namespace fsmh::detail
