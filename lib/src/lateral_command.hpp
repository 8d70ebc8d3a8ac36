// fsmh — the jerk-limited lateral command of FSM-LC and FSM-H (Params::lat_jerk_limited;
// docs/models.md "Jerk-limited lateral command"). Internal to lib/ (not installed, not a
// public header).
//
// Each tick's command is the mean over the tick of a lateral acceleration profile with
// |jerk| <= J_y (kinematics.hpp), started from the acceleration the previous tick's profile
// ended with (the controller's State keeps it). Means of one continuous profile with
// |jerk| <= J_y change by at most J_y dt from tick to tick, so a vehicle whose lateral
// acceleration follows the command at most at J_y follows it exactly; and the speed a tick's
// mean adds is exactly the profile's speed change, so the stop's v_y = 0 is reached exactly.
#pragma once

#include "fsmh/params.hpp"

namespace fsmh::detail {

/// One tick of the jerk-limited lateral command, in the escape direction.
struct JerkLimitedTick {
    real_t mean_mps2;       ///< the command: the profile's mean acceleration over the tick
    real_t accel_end_mps2;  ///< the profile's acceleration at the end of the tick (the next State)
    bool completing;        ///< the completion's stop has started (in this tick or before)
};

/// The distance the continuous profile from (v, a) must cover so that, commanded as tick means
/// and integrated tick by tick as v <- v + a_y dt, then y <- y + v dt, the ego ends D further:
/// D + v dt/2 + a dt^2/12 (the right sum of the speeds exceeds their integral by
/// (dt/2)(v_start - v_end) + (dt^2/12)(a_start - a_end), the profile ending at rest).
real_t discrete_aim_m(real_t remaining_m, real_t speed_mps, real_t accel_mps2, real_t dt_s) noexcept;

/// A tick of the escape: the acceleration ramps from `accel_mps2` towards eq. 6's `demand_mps2`
/// at J_y, unless the comfortable stop (plateau a_y_comf) from the end of the tick would overrun
/// the clearance target; then the completion starts within this tick, at the instant where the
/// comfortable stop just reaches it (found by false position on the tick, two steps), and the
/// rest of the tick follows the jerk-limited stop that ends there (lateral_stop_profile, plateau
/// at most a_y_evasive).
JerkLimitedTick escape_tick(const Params& p, real_t speed_mps, real_t remaining_m, real_t accel_mps2,
                            real_t demand_mps2) noexcept;

/// A tick of the completion: the jerk-limited stop from (v, a) that ends at the clearance target,
/// re-planned every tick (it stays the same while it is followed). Its v_y reaches 0 exactly when
/// its acceleration does; no mean is clipped to keep v_y from reversing (the step command's
/// -v/dt), which would break the jerk limit where the perception has left the plan.
JerkLimitedTick stop_tick(const Params& p, real_t speed_mps, real_t remaining_m, real_t accel_mps2) noexcept;

}  // namespace fsmh::detail
