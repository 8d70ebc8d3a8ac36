// fsmh — the jerk-limited lateral command (see lateral_command.hpp; docs/models.md
// "Jerk-limited lateral command").
#include "lateral_command.hpp"

#include <cstdint>

#include "fsmh/kinematics.hpp"

namespace fsmh::detail {

namespace {

/// False-position steps on the tick for the instant the completion starts: bounded, independent
/// of the input (two steps bring the stop's plateau to within about 1 % of a_y_comf; the stop is
/// re-planned from the next tick on, so what is left only changes the plateau, not the landing).
constexpr std::int32_t kSwitchSteps = 2;

/// The escape profile at time t of the tick, and how far the comfortable stop from there would
/// fall short of the aim (>= 0: it still reaches the target, < 0: it overruns it).
struct EscapeAt {
    ProfilePoint point;
    real_t margin_m;
};

EscapeAt escape_at(const Params& p, const LateralProfile& ramp, real_t speed_mps, real_t aim_m, real_t t_s) noexcept {
    EscapeAt e{};
    if (t_s > R(0.0)) {
        e.point = lateral_profile_at(ramp, t_s);
    } else {
        e.point.accel_mps2 = ramp.accel0_mps2;  // the start: nothing gained or covered yet
    }
    const real_t covered = speed_mps * t_s + e.point.distance_m;
    e.margin_m = (aim_m - covered) - lateral_stop_distance_from_accel_m(speed_mps + e.point.speed_gain_mps,
                                                                         e.point.accel_mps2, p.a_y_comf_mps2,
                                                                         p.lat_jerk_mps3);
    return e;
}

}  // namespace

real_t discrete_aim_m(real_t remaining_m, real_t speed_mps, real_t accel_mps2, real_t dt_s) noexcept {
    return remaining_m + speed_mps * dt_s / R(2.0) + accel_mps2 * dt_s * dt_s / R(12.0);
}

JerkLimitedTick escape_tick(const Params& p, real_t speed_mps, real_t remaining_m, real_t accel_mps2,
                            real_t demand_mps2) noexcept {
    const real_t dt = p.dt_s;
    const LateralProfile ramp = lateral_ramp_profile(accel_mps2, demand_mps2, p.lat_jerk_mps3);
    const real_t aim = discrete_aim_m(remaining_m, speed_mps, accel_mps2, dt);
    const EscapeAt end = escape_at(p, ramp, speed_mps, aim, dt);
    JerkLimitedTick t{};
    if (!(end.margin_m < R(0.0))) {
        t.mean_mps2 = end.point.speed_gain_mps / dt;
        t.accel_end_mps2 = end.point.accel_mps2;
        t.completing = false;
        return t;
    }
    // The comfortable stop from the end of the tick overruns the target: the completion starts in
    // this tick, at the instant where the margin crosses 0 (at once if it is not positive now).
    const EscapeAt start = escape_at(p, ramp, speed_mps, aim, R(0.0));
    real_t switch_s = R(0.0);
    if (start.margin_m > R(0.0)) {
        real_t lo_s = R(0.0);
        real_t lo_m = start.margin_m;
        real_t hi_s = dt;
        real_t hi_m = end.margin_m;
        switch_s = lo_s + (hi_s - lo_s) * lo_m / (lo_m - hi_m);
        for (std::int32_t k = 0; k < kSwitchSteps; ++k) {
            const real_t m = escape_at(p, ramp, speed_mps, aim, switch_s).margin_m;
            if (m < R(0.0)) {
                hi_s = switch_s;
                hi_m = m;
            } else {
                lo_s = switch_s;
                lo_m = m;
            }
            switch_s = lo_s + (hi_s - lo_s) * lo_m / (lo_m - hi_m);
        }
    }
    const ProfilePoint at_switch = lateral_profile_at(ramp, switch_s);
    const real_t covered = speed_mps * switch_s + at_switch.distance_m;
    const LateralProfile stop = lateral_stop_profile(speed_mps + at_switch.speed_gain_mps, at_switch.accel_mps2,
                                                     aim - covered, p.a_y_evasive_mps2, p.lat_jerk_mps3);
    const ProfilePoint after = lateral_profile_at(stop, dt - switch_s);
    t.mean_mps2 = (at_switch.speed_gain_mps + after.speed_gain_mps) / dt;
    t.accel_end_mps2 = after.accel_mps2;
    t.completing = true;
    return t;
}

JerkLimitedTick stop_tick(const Params& p, real_t speed_mps, real_t remaining_m, real_t accel_mps2) noexcept {
    const real_t dt = p.dt_s;
    const real_t aim = discrete_aim_m(remaining_m, speed_mps, accel_mps2, dt);
    const LateralProfile stop =
        lateral_stop_profile(speed_mps, accel_mps2, aim, p.a_y_evasive_mps2, p.lat_jerk_mps3);
    const ProfilePoint after = lateral_profile_at(stop, dt);
    JerkLimitedTick t{};
    t.mean_mps2 = after.speed_gain_mps / dt;
    t.accel_end_mps2 = after.accel_mps2;
    t.completing = true;
    return t;
}

}  // namespace fsmh::detail
