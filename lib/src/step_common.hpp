// fsmh — the parts of a controller step that every model shares: the input
// check against the range table of types.hpp, the fail-safe command, and the
// JRC deceleration ramp. Internal to lib/ (not installed, not a public header).
#pragma once

#include "fsmh/controllers.hpp"

namespace fsmh::detail {

inline bool within(real_t v, real_t lo, real_t hi) noexcept { return (v >= lo) && (v <= hi); }

/// Fault bits of one valid object (types.hpp table). A value inside its range is finite (NaN and
/// inf fail every range comparison), so the common case is one chain of comparisons and only a
/// value outside its range asks whether it is a non-finite one (reported as such) or a range fault.
inline std::uint16_t check_object(const Object& o) noexcept {
    const bool object_in_range = within(o.rel_x_m, -InputRanges::rel_x_abs_max_m, InputRanges::rel_x_abs_max_m) &&
                          within(o.rel_y_m, -InputRanges::rel_y_abs_max_m, InputRanges::rel_y_abs_max_m) &&
                          within(o.speed_mps, R(0.0), InputRanges::target_speed_max_mps) &&
                          within(o.lat_speed_mps, -InputRanges::lat_speed_abs_max_mps,
                                 InputRanges::lat_speed_abs_max_mps) &&
                          (o.length_m > R(0.0)) && !(o.length_m > InputRanges::length_max_m) &&
                          (o.width_m > R(0.0)) && !(o.width_m > InputRanges::width_max_m);
    if (object_in_range) {
        return 0U;
    }
    const bool finite = is_finite(o.rel_x_m) && is_finite(o.rel_y_m) && is_finite(o.speed_mps) &&
                        is_finite(o.lat_speed_mps) && is_finite(o.length_m) && is_finite(o.width_m);
    return finite ? fault::kTargetRange : fault::kTargetNonFinite;
}

/// Fault bits for a perception (types.hpp table). NaN fails every comparison, so a non-finite
/// value is reported separately from one out of its range (checked only when a range fails).
/// Empty object slots are not checked (their fields are ignored); their valid byte is.
inline std::uint16_t check_perception(const Perception& in) noexcept {
    std::uint16_t faults = 0U;
    const bool ego_in_range =
        within(in.ego_speed_mps, R(0.0), InputRanges::ego_speed_max_mps) &&
        within(in.ego_accel_mps2, -InputRanges::ego_accel_abs_max_mps2, InputRanges::ego_accel_abs_max_mps2) &&
        within(in.ego_lat_pos_m, -InputRanges::ego_lat_pos_abs_max_m, InputRanges::ego_lat_pos_abs_max_m) &&
        within(in.ego_lat_speed_mps, -InputRanges::lat_speed_abs_max_mps, InputRanges::lat_speed_abs_max_mps);
    if (!ego_in_range) {
        const bool ego_finite = is_finite(in.ego_speed_mps) && is_finite(in.ego_accel_mps2) &&
                                is_finite(in.ego_lat_pos_m) && is_finite(in.ego_lat_speed_mps);
        faults |= ego_finite ? fault::kEgoRange : fault::kEgoNonFinite;
    }
    if ((in.left_lane_free > 1U) || (in.right_lane_free > 1U)) {
        faults |= fault::kFlags;
    }
    for (const Object& o : in.objects) {
        if (o.valid > 1U) {
            faults |= fault::kFlags;
        } else if (o.valid == 1U) {
            faults |= check_object(o);
        } else {
            // empty slot
        }
    }
    return faults;
}

/// The slots from the first to the last valid object, [first, end): every loop over the
/// objects runs over these only (one object in slot 0: one iteration).
struct ObjectSpan {
    std::size_t first;
    std::size_t end;
};

inline ObjectSpan valid_span(const Perception& in) noexcept {
    ObjectSpan span{kMaxObjects, 0U};
    for (std::size_t k = 0U; k < kMaxObjects; ++k) {
        if (in.objects[k].valid != 0U) {
            span.first = (span.first < k) ? span.first : k;
            span.end = k + 1U;
        }
    }
    if (span.end == 0U) {
        span.first = 0U;
    }
    return span;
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
