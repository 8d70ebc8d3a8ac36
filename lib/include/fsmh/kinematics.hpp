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

#include <array>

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

/// Distance to bring a lateral speed v to rest from the lateral acceleration a (both in the
/// direction of v; a < 0 decelerates), along the stop of lateral_stop_profile() with the
/// largest plateau p = max(min(A, sqrt(J V)), -a) (the shortest stop that does not first ease a
/// deceleration beyond A): with V = v + a^2/(2J) (the speed once a is ramped to 0 at J) and
/// X0 = v a/J + a^3/(3J^2), the distance is X0 + V^2/(2p) + V p/(2J). For a = 0 this is
/// lateral_stop_distance_m(v, A, J). If a < 0 and v <= a^2/(2J) the ramp-out of a alone takes
/// v to 0: the distance until v is 0 along it. A negative v counts as 0.
real_t lateral_stop_distance_from_accel_m(real_t speed_mps, real_t accel_mps2, real_t accel_max_mps2,
                                          real_t jerk_max_mps3) noexcept;

/// One segment of constant jerk of a lateral acceleration profile.
struct JerkSegment {
    real_t duration_s;
    real_t jerk_mps3;
};

/// A lateral acceleration profile with |jerk| <= J [docs/models.md "Jerk-limited lateral command"]:
/// from accel0, the segments in order, then final_accel held (the exact value the segments end
/// at: 0 for a stop, the target for a ramp; unused segments have duration 0).
struct LateralProfile {
    real_t accel0_mps2;
    std::array<JerkSegment, 3> segments;
    real_t final_accel_mps2;
};

/// A profile at time t from its start: the acceleration, and its first and second integrals
/// from 0 (the speed gained, and the distance covered from an initial speed of 0). t <= 0: the
/// start; t at or past the end of the segments: final_accel_mps2 exactly.
struct ProfilePoint {
    real_t accel_mps2;
    real_t speed_gain_mps;
    real_t distance_m;
};
ProfilePoint lateral_profile_at(const LateralProfile& profile, real_t time_s) noexcept;

/// The ramp from a to the target acceleration at |jerk| = J, then the target held.
LateralProfile lateral_ramp_profile(real_t accel_mps2, real_t target_mps2, real_t jerk_max_mps3) noexcept;

/// The jerk-limited stop from speed v and acceleration a that covers the distance D and ends with
/// speed and acceleration 0 together: a ramps at J to -p, holds -p, and ramps back to 0 at J,
/// with the plateau p solved in closed form from X0 + V^2/(2p) + V p/(2J) = D (the smaller root
/// of V p^2 - 2 (D - X0) J p + V^2 J = 0, V and X0 as in lateral_stop_distance_from_accel_m);
/// p is at most A (a D too short for any p <= min(A, sqrt(J V)) gets that largest p and is
/// overrun) and at least -a (a deceleration already beyond the one D needs is held, not eased:
/// the stop then falls short of D). If a < 0 and v <= a^2/(2J), the ramp of a to 0 alone. A
/// negative v counts as 0. J <= 0, A <= 0 or a non-finite argument give the zero profile (0
/// throughout), as does lateral_ramp_profile() for J <= 0 or a non-finite argument.
LateralProfile lateral_stop_profile(real_t speed_mps, real_t accel_mps2, real_t distance_m, real_t accel_max_mps2,
                                    real_t jerk_max_mps3) noexcept;

}  // namespace fsmh
