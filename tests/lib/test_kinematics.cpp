// Unit tests of the jerk-limited lateral kinematics (lib/include/fsmh/kinematics.hpp).
//
// (a) hand-computed values for both closed-form branches of each function
//     (docs/models.md "Jerk-limited kinematics"; the arithmetic is in the comments);
// (b) agreement with a fine-step (dt = 1e-5 s) numerical integration of the same
//     bang-bang jerk profile, written independently here (it never calls the
//     closed forms: phase switches are decided from the simulated state);
// (c) the documented domain behaviour (negative D or v count as 0; A <= 0,
//     J <= 0 or a non-finite argument give +inf).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "fsmh/kinematics.hpp"

using fsmh::R;
using fsmh::real_t;

namespace {

#if defined(FSMH_SCALAR_FLOAT)
constexpr double kRel = 1e-5;
constexpr double kAbs = 1e-6;
#else
constexpr double kRel = 1e-12;
constexpr double kAbs = 1e-13;
#endif

double D(real_t v) { return static_cast<double>(v); }
Approx near(double expected) { return Approx(expected).epsilon(kRel).margin(kAbs); }

bool is_pos_inf(real_t v) { return std::isinf(v) && (v > R(0.0)); }

constexpr real_t kNaN = std::numeric_limits<real_t>::quiet_NaN();
constexpr real_t kPInf = std::numeric_limits<real_t>::infinity();

}  // namespace

// ======================================================= hand values ==

TEST_CASE("kinematics/lane_change_time_s: trapezoidal branch (reaches A), hand values", "[kinematics]") {
    // D = 3.5, A = 3, J = 10: tau_j = 0.3, 2A^3/J^2 = 54/100 = 0.54 <= 3.5
    //   T = 0.3 + sqrt(0.09 + 4*3.5/3) = 0.3 + sqrt(0.09 + 14/3) = 0.3 + 2.1809784 = 2.4809784
    CHECK(D(fsmh::lane_change_time_s(R(3.5), R(3.0), R(10.0))) == near(0.3 + std::sqrt(0.09 + 14.0 / 3.0)));
    // D = 3.5, A = 5, J = 10: tau_j = 0.5, 2*125/100 = 2.5 <= 3.5
    //   T = 0.5 + sqrt(0.25 + 14/5) = 0.5 + sqrt(3.05) = 0.5 + 1.7464249 = 2.2464249
    CHECK(D(fsmh::lane_change_time_s(R(3.5), R(5.0), R(10.0))) == near(0.5 + std::sqrt(3.05)));
    // D = 1.62, A = 3, J = 10: 1.62 >= 0.54; T = 0.3 + sqrt(0.09 + 6.48/3) = 0.3 + sqrt(2.25) = 1.8
    CHECK(D(fsmh::lane_change_time_s(R(1.62), R(3.0), R(10.0))) == near(1.8));
    // D = 5, A = 2, J = 4: tau_j = 0.5, 2*8/16 = 1 <= 5; T = 0.5 + sqrt(0.25 + 10) = 0.5 + 3.2015621 = 3.7015621
    CHECK(D(fsmh::lane_change_time_s(R(5.0), R(2.0), R(4.0))) == near(0.5 + std::sqrt(10.25)));
}

TEST_CASE("kinematics/lane_change_time_s: triangular branch (never reaches A), hand values", "[kinematics]") {
    // D = 0.3125 < 0.54 (A 3, J 10): T = cbrt(32*0.3125/10) = cbrt(1) = 1
    CHECK(D(fsmh::lane_change_time_s(R(0.3125), R(3.0), R(10.0))) == near(1.0));
    // D = 0.16: cbrt(32*0.16/10) = cbrt(0.512) = 0.8
    CHECK(D(fsmh::lane_change_time_s(R(0.16), R(3.0), R(10.0))) == near(0.8));
    // D = 0.5: cbrt(1.6) = 1.1696071
    CHECK(D(fsmh::lane_change_time_s(R(0.5), R(3.0), R(10.0))) == near(std::cbrt(1.6)));
    // D = 3.5, A = 5, J = 5: 2*125/25 = 10 > 3.5 -> cbrt(32*3.5/5) = cbrt(22.4) = 2.8184617
    CHECK(D(fsmh::lane_change_time_s(R(3.5), R(5.0), R(5.0))) == near(std::cbrt(22.4)));
}

TEST_CASE("kinematics/lane_change_time_s: the two branches meet at D = 2A^3/J^2", "[kinematics]") {
    // A 5, J 10: D = 2.5 -> trapezoid 0.5 + sqrt(0.25 + 2) = 0.5 + 1.5 = 2; triangle cbrt(32*2.5/10) = cbrt(8) = 2
    CHECK(D(fsmh::lane_change_time_s(R(2.5), R(5.0), R(10.0))) == near(2.0));
    // A 2, J 4: D = 2*8/16 = 1 -> 0.5 + sqrt(0.25 + 2) = 2; cbrt(32/4) = 2
    CHECK(D(fsmh::lane_change_time_s(R(1.0), R(2.0), R(4.0))) == near(2.0));
    // continuity just either side of the boundary (dT/dD ~ 0.27 s/m there)
    const double below = D(fsmh::lane_change_time_s(R(2.5 - 1e-4), R(5.0), R(10.0)));
    const double above = D(fsmh::lane_change_time_s(R(2.5 + 1e-4), R(5.0), R(10.0)));
    CHECK(below < 2.0);
    CHECK(above > 2.0);
    CHECK(above - below < 1e-4);
    // 5% above the boundary the trapezoid (not the triangle) applies; the two differ by ~2.4e-4 s:
    // A 2, J 4, D 1.05 >= 1: 0.5 + sqrt(0.25 + 4*1.05/2) = 0.5 + sqrt(2.35) = 2.0329709
    //   (the triangle would give cbrt(32*1.05/4) = cbrt(8.4) = 2.0327333)
    CHECK(D(fsmh::lane_change_time_s(R(1.05), R(2.0), R(4.0))) == near(0.5 + std::sqrt(2.35)));
    // 5% below it the triangle applies: D 0.95 < 1: cbrt(32*0.95/4) = cbrt(7.6) = 1.9660951
    //   (the trapezoid would give 0.5 + sqrt(0.25 + 1.9) = 1.9662878)
    CHECK(D(fsmh::lane_change_time_s(R(0.95), R(2.0), R(4.0))) == near(std::cbrt(7.6)));
}

TEST_CASE("kinematics/time_to_cover_s: past the jerk ramp (constant-A branch), hand values", "[kinematics]") {
    // D 2.2, v0 0, A 3, J 10: tau_j 0.3, d1 = 0 + 3*0.09/6 = 0.045, v1 = 0.45;
    //   t = 0.3 + (-0.45 + sqrt(0.2025 + 6*(2.2 - 0.045)))/3 = 0.3 + (-0.45 + sqrt(13.1325))/3 = 1.3579597
    CHECK(D(fsmh::time_to_cover_s(R(2.2), R(0.0), R(3.0), R(10.0))) ==
          near(0.3 + (-0.45 + std::sqrt(13.1325)) / 3.0));
    // D 7/3, v0 0.5, A 2, J 4: tau_j 0.5, d1 = 0.25 + 2*0.25/6 = 1/3, v1 = 0.5 + 0.5 = 1;
    //   t = 0.5 + (-1 + sqrt(1 + 4*(7/3 - 1/3)))/2 = 0.5 + (-1 + 3)/2 = 1.5
    CHECK(D(fsmh::time_to_cover_s(R(7.0 / 3.0), R(0.5), R(2.0), R(4.0))) == near(1.5));
    // D 2.2, v0 1, A 5, J 10: d1 = 0.5 + 5*0.25/6 = 0.7083333, v1 = 2.25;
    //   t = 0.5 + (-2.25 + sqrt(5.0625 + 10*(2.2 - 0.7083333)))/5 = 0.5 + (-2.25 + sqrt(19.9791667))/5 = 0.9439612
    CHECK(D(fsmh::time_to_cover_s(R(2.2), R(1.0), R(5.0), R(10.0))) ==
          near(0.5 + (-2.25 + std::sqrt(5.0625 + 10.0 * (2.2 - 0.5 - 1.25 / 6.0))) / 5.0));
}

TEST_CASE("kinematics/time_to_cover_s: within the jerk ramp (cubic branch), hand values", "[kinematics]") {
    // J 6, A 3 (tau_j 0.5, d1 = v0*0.5 + 3*0.25/6 = 0.5 v0 + 0.125): J t^3/6 + v0 t = t^3 + v0 t = D
    // v0 0, D 0.008 <= 0.125: t^3 = 0.008 -> t = 0.2
    CHECK(D(fsmh::time_to_cover_s(R(0.008), R(0.0), R(3.0), R(6.0))) == near(0.2));
    // v0 1, D 0.208 <= 0.625: t^3 + t = 0.208 -> t = 0.2 (0.008 + 0.2)
    CHECK(D(fsmh::time_to_cover_s(R(0.208), R(1.0), R(3.0), R(6.0))) == near(0.2));
    // v0 0, D 0.01, A 3, J 10 (d1 0.045): t = cbrt(6*0.01/10) = cbrt(0.006) = 0.1817121
    CHECK(D(fsmh::time_to_cover_s(R(0.01), R(0.0), R(3.0), R(10.0))) == near(std::cbrt(0.006)));
    // branch boundary D = d1: v0 0 -> D 0.125, t = tau_j = 0.5 (t^3 = 0.125); v0 1 -> D 0.625, t^3 + t = 0.625 -> 0.5
    CHECK(D(fsmh::time_to_cover_s(R(0.125), R(0.0), R(3.0), R(6.0))) == near(0.5));
    CHECK(D(fsmh::time_to_cover_s(R(0.625), R(1.0), R(3.0), R(6.0))) == near(0.5));
    // speed-dominated (large linear term, small D): v0 3, D 0.001, A 5, J 50 (d1 = 0.3 + 5*0.01/6 = 0.3083):
    // 50 t^3/6 + 3t = 0.001 -> t = t0 - (J/6) t0^3/v0 + O(t0^5) with t0 = D/v0 = 3.3333333e-4:
    // t = 3.3333333e-4 - 8.3333*3.7037e-11/3 = 3.3333323e-4; the next term, 3 (J/6)^2 t0^5/v0^2 = 9.5e-17,
    // is below 1e-12 relative, so this two-term series is exact to the tolerance
    {
        const double t0 = 0.001 / 3.0;
        const double t = t0 - (50.0 / 6.0) * t0 * t0 * t0 / 3.0;
        CHECK(D(fsmh::time_to_cover_s(R(0.001), R(3.0), R(5.0), R(50.0))) == near(t));
    }
}

TEST_CASE("kinematics/lateral_stop_distance_m: hand values of both branches", "[kinematics]") {
    // v 2.5, A 3, J 10: 2.5 >= 9/10 -> 6.25/6 + 2.5*3/20 = 1.0416667 + 0.375 = 1.4166667 = 17/12
    CHECK(D(fsmh::lateral_stop_distance_m(R(2.5), R(3.0), R(10.0))) == near(17.0 / 12.0));
    // v 3, A 3, J 10: 9/6 + 9/20 = 1.5 + 0.45 = 1.95
    CHECK(D(fsmh::lateral_stop_distance_m(R(3.0), R(3.0), R(10.0))) == near(1.95));
    // v 1, A 5, J 10: 1 < 25/10 -> 1*sqrt(1/10) = 0.3162278
    CHECK(D(fsmh::lateral_stop_distance_m(R(1.0), R(5.0), R(10.0))) == near(std::sqrt(0.1)));
    // v 0.4, A 5, J 10: 0.4*sqrt(0.04) = 0.4*0.2 = 0.08
    CHECK(D(fsmh::lateral_stop_distance_m(R(0.4), R(5.0), R(10.0))) == near(0.08));
    // boundaries v = A^2/J, both forms agree:
    // v 2.5, A 5, J 10: 6.25/10 + 12.5/20 = 1.25 = 2.5*sqrt(0.25)
    CHECK(D(fsmh::lateral_stop_distance_m(R(2.5), R(5.0), R(10.0))) == near(1.25));
    // v 0.9, A 3, J 10: 0.81/6 + 2.7/20 = 0.135 + 0.135 = 0.27 = 0.9*sqrt(0.09)
    CHECK(D(fsmh::lateral_stop_distance_m(R(0.9), R(3.0), R(10.0))) == near(0.27));
}

// ================================================== domain behaviour ==

TEST_CASE("kinematics: negative or zero D and v count as 0", "[kinematics][domain]") {
    CHECK(D(fsmh::lane_change_time_s(R(0.0), R(3.0), R(10.0))) == Approx(0.0).margin(0.0));
    CHECK(D(fsmh::lane_change_time_s(R(-1.0), R(3.0), R(10.0))) == Approx(0.0).margin(0.0));
    CHECK(D(fsmh::time_to_cover_s(R(0.0), R(1.0), R(3.0), R(10.0))) == Approx(0.0).margin(0.0));
    CHECK(D(fsmh::time_to_cover_s(R(-2.0), R(1.0), R(3.0), R(10.0))) == Approx(0.0).margin(0.0));
    CHECK(D(fsmh::lateral_stop_distance_m(R(0.0), R(3.0), R(10.0))) == Approx(0.0).margin(0.0));
    CHECK(D(fsmh::lateral_stop_distance_m(R(-1.5), R(3.0), R(10.0))) == Approx(0.0).margin(0.0));
    // negative starting speed counts as 0: same as the v0 = 0 hand value 1.3579597
    CHECK(D(fsmh::time_to_cover_s(R(2.2), R(-1.0), R(3.0), R(10.0))) ==
          near(0.3 + (-0.45 + std::sqrt(13.1325)) / 3.0));
    CHECK(D(fsmh::time_to_cover_s(R(0.008), R(-5.0), R(3.0), R(6.0))) == near(0.2));
}

TEST_CASE("kinematics: A <= 0, J <= 0 or a non-finite argument give +inf", "[kinematics][domain]") {
    const real_t bad_limits[] = {R(0.0), R(-3.0), kNaN, kPInf, -kPInf};
    for (const real_t bad : bad_limits) {
        INFO("bad limit " << D(bad));
        CHECK(is_pos_inf(fsmh::lane_change_time_s(R(3.5), bad, R(10.0))));
        CHECK(is_pos_inf(fsmh::lane_change_time_s(R(3.5), R(3.0), bad)));
        CHECK(is_pos_inf(fsmh::time_to_cover_s(R(2.2), R(0.0), bad, R(10.0))));
        CHECK(is_pos_inf(fsmh::time_to_cover_s(R(2.2), R(0.0), R(3.0), bad)));
        CHECK(is_pos_inf(fsmh::lateral_stop_distance_m(R(1.0), bad, R(10.0))));
        CHECK(is_pos_inf(fsmh::lateral_stop_distance_m(R(1.0), R(3.0), bad)));
    }
    // even with D or v = 0 the bad limits win
    CHECK(is_pos_inf(fsmh::lane_change_time_s(R(0.0), R(0.0), R(10.0))));
    CHECK(is_pos_inf(fsmh::lateral_stop_distance_m(R(0.0), R(3.0), R(-1.0))));
    const real_t bad_values[] = {kNaN, kPInf, -kPInf};
    for (const real_t bad : bad_values) {
        INFO("bad value " << D(bad));
        CHECK(is_pos_inf(fsmh::lane_change_time_s(bad, R(3.0), R(10.0))));
        CHECK(is_pos_inf(fsmh::time_to_cover_s(bad, R(0.0), R(3.0), R(10.0))));
        CHECK(is_pos_inf(fsmh::time_to_cover_s(R(2.2), bad, R(3.0), R(10.0))));
        CHECK(is_pos_inf(fsmh::lateral_stop_distance_m(bad, R(3.0), R(10.0))));
    }
}

// ============================================ numerical integration ==

namespace {

constexpr double kDt = 1e-5;

// Point-mass state under piecewise-constant jerk, integrated exactly over each step.
struct Sim {
    double t = 0.0;
    double x = 0.0;
    double v = 0.0;
    double a = 0.0;
};

void advance(Sim& s, double jerk, double h) {
    s.x += s.v * h + s.a * h * h / 2.0 + jerk * h * h * h / 6.0;
    s.v += s.a * h + jerk * h * h / 2.0;
    s.a += jerk * h;
    s.t += h;
}

// Apply a constant jerk for `duration` in steps of kDt (the last one partial).
void advance_for(Sim& s, double jerk, double duration) {
    double left = duration;
    while (left > kDt) {
        advance(s, jerk, kDt);
        left -= kDt;
    }
    if (left > 0.0) {
        advance(s, jerk, left);
    }
}

// Advance by h under `jerk`, unless the event f(state) >= 0 happens within the step: then stop
// exactly at the event (bisection on the sub-step, to ~1e-17 s) and return true. This keeps the
// switch instants of the simulated profile from being quantised to the step.
template <typename F>
bool step_until(Sim& s, double jerk, double h, F f) {
    Sim c = s;
    advance(c, jerk, h);
    if (f(c) < 0.0) {
        s = c;
        return false;
    }
    double lo = 0.0;
    double hi = h;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        Sim m = s;
        advance(m, jerk, mid);
        if (f(m) >= 0.0) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    advance(s, jerk, hi);
    return true;
}

struct LaneChangeResult {
    double time;
    double x_end;
    double v_end;
    bool reached_a;
};

// Rest-to-rest move over d: jerk +J up to A (hold), then -J back to 0, reaching the
// midpoint d/2; then the mirror image (-J, hold -A, +J). The ramp-down starts when, ramping
// down from the current state, the end position would be d/2 (predicted from the simulated
// state: x + v t + a t^2/2 - J t^3/6 with t = a/J).
LaneChangeResult simulate_lane_change(double d, double a_max, double j) {
    Sim s;
    bool hold = false;
    double t_up = 0.0;
    double t_hold = 0.0;
    const double half = d / 2.0;
    const auto past_midpoint = [half, j](const Sim& q) {
        const double td = q.a / j;
        return (q.x + q.v * td + q.a * td * td / 2.0 - j * td * td * td / 6.0) - half;
    };
    for (;;) {
        const double t0 = s.t;
        if (!hold) {
            const bool to_a = s.a + j * kDt >= a_max;
            const double h = to_a ? (a_max - s.a) / j : kDt;  // land exactly on A
            const bool event = step_until(s, j, h, past_midpoint);
            t_up += s.t - t0;
            if (event) {
                break;
            }
            if (to_a) {
                s.a = a_max;
                hold = true;
            }
        } else {
            const bool event = step_until(s, 0.0, kDt, past_midpoint);
            t_hold += s.t - t0;
            if (event) {
                break;
            }
        }
    }
    const double a_peak = s.a;
    advance_for(s, -j, a_peak / j);  // ramp down to a = 0: end of the acceleration half
    // mirror: a(T - t) = -a(t)
    advance_for(s, -j, a_peak / j);
    advance_for(s, 0.0, t_hold);
    advance_for(s, j, t_up);
    return {s.t, s.x, s.v, hold};
}

struct CoverResult {
    double time;
    bool reached_a;
};

// From speed v0 at zero acceleration: jerk +J until a = A, then hold A; stop when x reaches d.
CoverResult simulate_cover(double d, double v0, double a_max, double j) {
    Sim s;
    s.v = v0;
    bool hold = false;
    const auto reached_d = [d](const Sim& q) { return q.x - d; };
    for (;;) {
        if (!hold) {
            const bool to_a = s.a + j * kDt >= a_max;
            const double h = to_a ? (a_max - s.a) / j : kDt;
            if (step_until(s, j, h, reached_d)) {
                return {s.t, false};
            }
            if (to_a) {
                s.a = a_max;
                hold = true;
            }
        } else if (step_until(s, 0.0, kDt, reached_d)) {
            return {s.t, true};
        }
    }
}

struct StopResult {
    double dist;
    double v_end;
    bool reached_a;
};

// From speed v at zero acceleration: jerk -J down to -A (hold), then +J back to a = 0. The
// release starts when releasing now would end exactly at v = 0 (v - a^2/(2J) = 0).
StopResult simulate_stop(double v, double a_max, double j) {
    Sim s;
    s.v = v;
    bool hold = false;
    const auto release_now = [j](const Sim& q) { return -(q.v - q.a * q.a / (2.0 * j)); };
    for (;;) {
        if (!hold) {
            const bool to_a = s.a - j * kDt <= -a_max;
            const double h = to_a ? (s.a + a_max) / j : kDt;
            if (step_until(s, -j, h, release_now)) {
                break;
            }
            if (to_a) {
                s.a = -a_max;
                hold = true;
            }
        } else if (step_until(s, 0.0, kDt, release_now)) {
            break;
        }
    }
    advance_for(s, j, -s.a / j);
    return {s.x, s.v, hold};
}

const double kAccels[] = {3.0, 5.0};
const double kJerks[] = {5.0, 10.0, 50.0};

// Numerical tolerances. Steps are integrated exactly for piecewise-constant jerk and the
// switch instants are located within the step, so the simulation is accurate far below these.
constexpr double kTimeTol = 1e-3;      // s (required: time error below 1e-3 s)
// The simulation is exact to ~1e-10 s, so the closed forms must in fact agree to the
// precision of the scalar: a wrong branch choice near a boundary costs ~1e-4 s.
#if defined(FSMH_SCALAR_FLOAT)
constexpr double kTimeTolStrict = 2e-5;  // s; float T carries ~1e-7 relative error
#else
constexpr double kTimeTolStrict = 1e-8;  // s
#endif
constexpr double kDistTol = 1e-4;      // m
#if defined(FSMH_SCALAR_FLOAT)
constexpr double kDistTolStrict = 2e-6;  // m
#else
constexpr double kDistTolStrict = 1e-9;  // m
#endif
constexpr double kSpeedEndTol = 1e-4;  // m/s

// near a branch boundary the simulated "reached A" flag is decided by round-off
bool near_boundary(double value, double boundary) { return std::fabs(value - boundary) <= 1e-3 * boundary; }

}  // namespace

TEST_CASE("kinematics/lane_change_time_s matches a 1e-5 s integration of the jerk-limited profile",
          "[kinematics][integration]") {
    const double kDisplacements[] = {0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0};
    int n_trapezoid = 0;
    int n_triangle = 0;
    double max_err = 0.0;
    for (const double a : kAccels) {
        for (const double j : kJerks) {
            for (const double d : kDisplacements) {
                const double boundary = 2.0 * a * a * a / (j * j);  // spec: trapezoid iff D >= 2A^3/J^2
                const bool trapezoid = d >= boundary;
                (trapezoid ? n_trapezoid : n_triangle) += 1;
                const LaneChangeResult sim = simulate_lane_change(d, a, j);
                const double t_lib = D(fsmh::lane_change_time_s(R(d), R(a), R(j)));
                INFO("D " << d << " A " << a << " J " << j << " sim T " << sim.time << " lib T " << t_lib);
                CHECK(std::fabs(sim.time - t_lib) < kTimeTol);
                CHECK(std::fabs(sim.time - t_lib) < kTimeTolStrict);
                CHECK(std::fabs(sim.x_end - d) < kDistTol);    // the simulated move really covers D
                CHECK(std::fabs(sim.v_end) < kSpeedEndTol);    // and ends at rest
                if (!near_boundary(d, boundary)) {
                    CHECK(sim.reached_a == trapezoid);         // the branch the formula picks is the real one
                }
                max_err = std::fmax(max_err, std::fabs(sim.time - t_lib));
            }
        }
    }
    INFO("max |T_sim - T_lib| = " << max_err);
    CHECK(n_trapezoid > 0);
    CHECK(n_triangle > 0);
    CHECK(n_trapezoid >= 10);
    CHECK(n_triangle >= 10);
}

TEST_CASE("kinematics/time_to_cover_s matches a 1e-5 s integration of the jerk-limited profile",
          "[kinematics][integration]") {
    const double kDisplacements[] = {0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 3.5, 5.0};
    const double kSpeeds[] = {0.0, 0.5, 1.0, 2.0, 3.0};
    int n_const_a = 0;
    int n_ramp = 0;
    for (const double a : kAccels) {
        for (const double j : kJerks) {
            for (const double v0 : kSpeeds) {
                for (const double d : kDisplacements) {
                    const double tau_j = a / j;
                    const double d1 = v0 * tau_j + a * tau_j * tau_j / 6.0;  // spec: ramp covers d1
                    const bool past_ramp = d > d1;
                    (past_ramp ? n_const_a : n_ramp) += 1;
                    const CoverResult sim = simulate_cover(d, v0, a, j);
                    const double t_lib = D(fsmh::time_to_cover_s(R(d), R(v0), R(a), R(j)));
                    INFO("D " << d << " v0 " << v0 << " A " << a << " J " << j << " sim t " << sim.time << " lib t "
                              << t_lib);
                    CHECK(std::fabs(sim.time - t_lib) < kTimeTol);
                    CHECK(std::fabs(sim.time - t_lib) < kTimeTolStrict);
                    if (!near_boundary(d, d1)) {
                        CHECK(sim.reached_a == past_ramp);
                    }
                }
            }
        }
    }
    CHECK(n_const_a >= 10);
    CHECK(n_ramp >= 10);
}

TEST_CASE("kinematics/lateral_stop_distance_m matches a 1e-5 s integration of the jerk-limited profile",
          "[kinematics][integration]") {
    const double kSpeeds[] = {0.05, 0.1, 0.2, 0.5, 0.9, 1.0, 1.5, 2.0, 2.5, 3.0};
    int n_trapezoid = 0;
    int n_triangle = 0;
    for (const double a : kAccels) {
        for (const double j : kJerks) {
            for (const double v : kSpeeds) {
                const double boundary = a * a / j;  // spec: deceleration reaches A iff v >= A^2/J
                const bool trapezoid = v >= boundary;
                (trapezoid ? n_trapezoid : n_triangle) += 1;
                const StopResult sim = simulate_stop(v, a, j);
                const double d_lib = D(fsmh::lateral_stop_distance_m(R(v), R(a), R(j)));
                INFO("v " << v << " A " << a << " J " << j << " sim d " << sim.dist << " lib d " << d_lib);
                CHECK(std::fabs(sim.dist - d_lib) < kDistTol);
                CHECK(std::fabs(sim.dist - d_lib) < kDistTolStrict);
                CHECK(std::fabs(sim.v_end) < kSpeedEndTol);
                if (!near_boundary(v, boundary)) {
                    CHECK(sim.reached_a == trapezoid);
                }
            }
        }
    }
    CHECK(n_trapezoid >= 10);
    CHECK(n_triangle >= 10);
}
