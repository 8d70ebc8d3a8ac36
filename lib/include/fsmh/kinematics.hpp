// fsmh — jerk-limited lateral kinematics (docs/models.md "Jerk-limited
// kinematics"; Soudbakhsh & Eskandarian 2011, re-derived). Every profile has
// |acceleration| <= A and |jerk| <= J, and tau_j = A/J is the time a full
// acceleration ramp takes. Pure functions: no state, total on their domain.
//
// Domain: D >= 0, v >= 0, A > 0, J > 0, all finite. Outside it (negative or
// non-finite arguments) each function returns a documented value instead of
// undefined behaviour: negative D or v count as 0; A <= 0 or J <= 0 or a
// non-finite argument gives +inf for times and distances.
#pragma once

#include "fsmh/scalar.hpp"

namespace fsmh {

/// Rest-to-rest time of a lateral displacement D (a full lane change):
/// T = tau_j + sqrt(tau_j^2 + 4D/A) if D >= 2A^3/J^2 (trapezoidal
/// acceleration that reaches A), else (32 D / J)^(1/3) (triangular, never
/// reaching A).
real_t lane_change_time_s(real_t displacement_m, real_t accel_max_mps2, real_t jerk_max_mps3) noexcept;

/// Time to cover D starting at lateral speed v0 with zero acceleration, when
/// acceleration ramps up at J to A and then stays at A (no stop required):
/// ramp phase covers d1 = v0 tau_j + A tau_j^2 / 6 and ends at v1 = v0 + A tau_j / 2;
/// if D > d1: t = tau_j + (-v1 + sqrt(v1^2 + 2A(D - d1)))/A;
/// else t is the root of J t^3/6 + v0 t - D = 0 on [0, tau_j].
real_t time_to_cover_s(real_t displacement_m, real_t speed0_mps, real_t accel_max_mps2,
                       real_t jerk_max_mps3) noexcept;

/// Distance to bring a lateral speed v to rest from zero acceleration:
/// v^2/(2A) + vA/(2J) if v >= A^2/J (deceleration reaches A), else v sqrt(v/J).
real_t lateral_stop_distance_m(real_t speed_mps, real_t accel_max_mps2, real_t jerk_max_mps3) noexcept;

}  // namespace fsmh
