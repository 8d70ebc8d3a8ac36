// fsmh — jerk-limited lateral kinematics (formulas in kinematics.hpp).
#include "fsmh/kinematics.hpp"

namespace fsmh {

namespace {

bool limits_usable(real_t accel_max, real_t jerk_max) noexcept {
    return is_finite(accel_max) && is_finite(jerk_max) && (accel_max > R(0.0)) && (jerk_max > R(0.0));
}

// Positive root of t^3 + p t - 2h = 0 with p >= 0, h > 0 (a single real root).
// Cardano with the second cube root taken as -p/(3A) instead of a second cbrt,
// which avoids the cancellation of cbrt(h + s) + cbrt(h - s) when p is large.
real_t depressed_cubic_root(real_t p, real_t h) noexcept {
    const real_t s = std::sqrt(h * h + (p * p * p) / R(27.0));
    const real_t a = std::cbrt(h + s);
    return a - p / (R(3.0) * a);
}

}  // namespace

real_t lane_change_time_s(real_t displacement_m, real_t accel_max_mps2, real_t jerk_max_mps3) noexcept {
    if (!limits_usable(accel_max_mps2, jerk_max_mps3) || !is_finite(displacement_m)) {
        return kInf;
    }
    if (!(displacement_m > R(0.0))) {
        return R(0.0);
    }
    const real_t a = accel_max_mps2;
    const real_t j = jerk_max_mps3;
    const real_t tau_j = a / j;
    // D >= 2A^3/J^2: the acceleration pulse reaches A (trapezoid); below it the
    // profile is four jerk segments of T/4 each, covering J T^3 / 32.
    if (displacement_m >= R(2.0) * a * a * a / (j * j)) {
        return tau_j + std::sqrt(tau_j * tau_j + R(4.0) * displacement_m / a);
    }
    return std::cbrt(R(32.0) * displacement_m / j);
}

real_t time_to_cover_s(real_t displacement_m, real_t speed0_mps, real_t accel_max_mps2,
                       real_t jerk_max_mps3) noexcept {
    if (!limits_usable(accel_max_mps2, jerk_max_mps3) || !is_finite(displacement_m) || !is_finite(speed0_mps)) {
        return kInf;
    }
    if (!(displacement_m > R(0.0))) {
        return R(0.0);
    }
    const real_t v0 = max_r(speed0_mps, R(0.0));
    const real_t a = accel_max_mps2;
    const real_t j = jerk_max_mps3;
    const real_t tau_j = a / j;
    // Ramp phase: a(t) = J t, x(t) = v0 t + J t^3 / 6.
    const real_t ramp_dist_m = v0 * tau_j + a * tau_j * tau_j / R(6.0);
    if (displacement_m > ramp_dist_m) {
        const real_t v1 = v0 + a * tau_j / R(2.0);
        return tau_j + (-v1 + std::sqrt(v1 * v1 + R(2.0) * a * (displacement_m - ramp_dist_m))) / a;
    }
    // Covered within the ramp: J t^3/6 + v0 t - D = 0, i.e. t^3 + (6 v0/J) t - 6 D/J = 0.
    const real_t t = depressed_cubic_root(R(6.0) * v0 / j, R(3.0) * displacement_m / j);
    return clamp_r(t, R(0.0), tau_j);
}

real_t lateral_stop_distance_m(real_t speed_mps, real_t accel_max_mps2, real_t jerk_max_mps3) noexcept {
    if (!limits_usable(accel_max_mps2, jerk_max_mps3) || !is_finite(speed_mps)) {
        return kInf;
    }
    if (!(speed_mps > R(0.0))) {
        return R(0.0);
    }
    const real_t v = speed_mps;
    const real_t a = accel_max_mps2;
    const real_t j = jerk_max_mps3;
    // v >= A^2/J: the deceleration reaches A (ramp up, hold, ramp down);
    // below it a triangle of peak sqrt(vJ) that covers v sqrt(v/J).
    if (v >= a * a / j) {
        return v * v / (R(2.0) * a) + v * a / (R(2.0) * j);
    }
    return v * std::sqrt(v / j);
}

namespace {

/// The stop of lateral_stop_profile() before its plateau is chosen (docs/models.md "Jerk-limited
/// lateral command"): V, the speed once a is ramped to 0 at J, and X0, the distance that ramp
/// covers (negative for a < 0: the ramp then lies in the past, on the profile's extension).
struct StopBasis {
    real_t speed_m;      ///< v, with a negative v counted as 0
    real_t virtual_mps;  ///< V = v + a^2/(2J)
    real_t ramp_m;       ///< X0 = v a/J + a^3/(3J^2)
    bool ramp_out_only;  ///< a <= 0 and v <= a^2/(2J): ramping a to 0 alone takes v to 0
};

StopBasis stop_basis(real_t speed_mps, real_t accel_mps2, real_t jerk_max_mps3) noexcept {
    StopBasis b{};
    const real_t a = accel_mps2;
    const real_t j = jerk_max_mps3;
    b.speed_m = max_r(speed_mps, R(0.0));
    const real_t ramp_speed = a * a / (R(2.0) * j);
    b.ramp_out_only = !(a > R(0.0)) && !(b.speed_m > ramp_speed);
    b.virtual_mps = b.speed_m + ramp_speed;
    b.ramp_m = b.speed_m * a / j + a * a * a / (R(3.0) * j * j);
    return b;
}

/// The distance of the stop from a basis with the plateau p (0 < p <= sqrt(J V)).
real_t stop_distance_with_plateau(const StopBasis& b, real_t plateau_mps2, real_t jerk_max_mps3) noexcept {
    const real_t v = b.virtual_mps;
    return b.ramp_m + (v * v / (R(2.0) * plateau_mps2) + v * plateau_mps2 / (R(2.0) * jerk_max_mps3));
}

LateralProfile zero_profile() noexcept { return LateralProfile{}; }

}  // namespace

real_t lateral_stop_distance_from_accel_m(real_t speed_mps, real_t accel_mps2, real_t accel_max_mps2,
                                          real_t jerk_max_mps3) noexcept {
    if (!limits_usable(accel_max_mps2, jerk_max_mps3) || !is_finite(speed_mps) || !is_finite(accel_mps2)) {
        return kInf;
    }
    if (!(accel_mps2 > R(0.0)) && !(accel_mps2 < R(0.0))) {
        return lateral_stop_distance_m(speed_mps, accel_max_mps2, jerk_max_mps3);  // the same stop, a = 0
    }
    const real_t j = jerk_max_mps3;
    const StopBasis b = stop_basis(speed_mps, accel_mps2, j);
    if (b.ramp_out_only) {
        // a(t) = a + J t from a < 0: v + a t + J t^2/2 reaches 0 at t0 = (-a - sqrt(a^2 - 2 J v))/J.
        const real_t m = -accel_mps2;
        const real_t t0 = (m - std::sqrt(max_r(m * m - R(2.0) * j * b.speed_m, R(0.0)))) / j;
        return b.speed_m * t0 + accel_mps2 * t0 * t0 / R(2.0) + j * t0 * t0 * t0 / R(6.0);
    }
    if (!(b.virtual_mps > R(0.0))) {
        return max_r(b.ramp_m, R(0.0));  // a > 0 so small that a^2/(2J) is 0, at rest
    }
    const real_t plateau = max_r(min_r(accel_max_mps2, std::sqrt(j * b.virtual_mps)), -accel_mps2);
    return stop_distance_with_plateau(b, plateau, j);
}

ProfilePoint lateral_profile_at(const LateralProfile& profile, real_t time_s) noexcept {
    ProfilePoint pt{};
    pt.accel_mps2 = profile.accel0_mps2;
    real_t left = max_r(time_s, R(0.0));
    bool past_end = true;
    for (const JerkSegment& seg : profile.segments) {
        if (!(seg.duration_s > R(0.0))) {
            continue;  // an unused segment
        }
        if (left < seg.duration_s) {
            past_end = false;  // t falls in this segment (or before it: t = 0)
        }
        const real_t d = min_r(seg.duration_s, left);
        const real_t a = pt.accel_mps2;
        pt.distance_m += d * (pt.speed_gain_mps + d * (a / R(2.0) + seg.jerk_mps3 * d / R(6.0)));
        pt.speed_gain_mps += d * (a + seg.jerk_mps3 * d / R(2.0));
        pt.accel_mps2 = a + seg.jerk_mps3 * d;
        left -= d;
        if (!past_end) {
            break;
        }
    }
    if (past_end) {
        // After the segments the profile holds its exact final value (0 for a stop, not a rounding of it).
        pt.accel_mps2 = profile.final_accel_mps2;
        pt.distance_m += pt.speed_gain_mps * left + pt.accel_mps2 * left * left / R(2.0);
        pt.speed_gain_mps += pt.accel_mps2 * left;
    }
    return pt;
}

LateralProfile lateral_ramp_profile(real_t accel_mps2, real_t target_mps2, real_t jerk_max_mps3) noexcept {
    if (!is_finite(accel_mps2) || !is_finite(target_mps2) || !is_finite(jerk_max_mps3) ||
        !(jerk_max_mps3 > R(0.0))) {
        return zero_profile();
    }
    LateralProfile prof{};
    prof.accel0_mps2 = accel_mps2;
    prof.segments[0].duration_s = abs_r(target_mps2 - accel_mps2) / jerk_max_mps3;
    prof.segments[0].jerk_mps3 = (target_mps2 < accel_mps2) ? -jerk_max_mps3 : jerk_max_mps3;
    prof.final_accel_mps2 = target_mps2;
    return prof;
}

LateralProfile lateral_stop_profile(real_t speed_mps, real_t accel_mps2, real_t distance_m, real_t accel_max_mps2,
                                    real_t jerk_max_mps3) noexcept {
    if (!limits_usable(accel_max_mps2, jerk_max_mps3) || !is_finite(speed_mps) || !is_finite(accel_mps2) ||
        !is_finite(distance_m)) {
        return zero_profile();
    }
    const real_t j = jerk_max_mps3;
    const real_t a = accel_mps2;
    const StopBasis b = stop_basis(speed_mps, a, j);
    LateralProfile prof{};
    prof.accel0_mps2 = a;
    prof.final_accel_mps2 = R(0.0);
    if (b.ramp_out_only) {
        prof.segments[0].duration_s = -a / j;
        prof.segments[0].jerk_mps3 = j;
        return prof;
    }
    // The plateau p: X0 + V^2/(2p) + V p/(2J) = D, i.e. V p^2 - 2 R J p + V^2 J = 0 with R = D - X0;
    // the smaller root, in the form without cancellation. Below the triangle's distance (p at
    // its largest, sqrt(J V): no plateau) no p fits: the largest.
    const real_t v = b.virtual_mps;
    if (!(v > R(0.0))) {
        // Only a > 0 so small that a^2/(2J) is 0 at rest: ramp it to 0.
        prof.segments[0].duration_s = a / j;
        prof.segments[0].jerk_mps3 = -j;
        return prof;
    }
    const real_t p_top = std::sqrt(j * v);
    const real_t rest = distance_m - b.ramp_m;
    real_t plateau = p_top;
    if (rest > v * std::sqrt(v / j)) {
        const real_t rj = rest * j;
        plateau = (v * v * j) / (rj + std::sqrt(max_r(rj * rj - v * v * v * j, R(0.0))));
    }
    plateau = max_r(min_r(plateau, accel_max_mps2), -a);
    prof.segments[0].duration_s = (a + plateau) / j;
    prof.segments[0].jerk_mps3 = -j;
    prof.segments[1].duration_s = max_r((v - plateau * plateau / j) / plateau, R(0.0));
    prof.segments[1].jerk_mps3 = R(0.0);
    prof.segments[2].duration_s = plateau / j;
    prof.segments[2].jerk_mps3 = j;
    return prof;
}

}  // namespace fsmh
