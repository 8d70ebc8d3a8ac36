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

}  // namespace fsmh
