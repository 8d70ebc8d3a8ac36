// Unit tests of the jerk-limited lateral profiles (lib/include/fsmh/kinematics.hpp:
// lateral_stop_distance_from_accel_m, lateral_profile_at, lateral_ramp_profile,
// lateral_stop_profile; docs/models.md "Jerk-limited kinematics" and "Jerk-limited
// lateral command").
//
// (a) hand values of every branch (the arithmetic is in the comments, each stop also
//     walked segment by segment);
// (b) agreement with a fine-step (1e-5 s) integration written here: the stop profile
//     ends with speed and acceleration 0 together after exactly the distance asked for,
//     with |jerk| <= J and |a| <= max(A, |a0|);
// (c) the documented domain behaviour.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "fsmh/kinematics.hpp"

using fsmh::LateralProfile;
using fsmh::ProfilePoint;
using fsmh::R;
using fsmh::real_t;

namespace {

#if defined(FSMH_SCALAR_FLOAT)
constexpr double kRel = 1e-5;
constexpr double kAbs = 2e-6;
/// The 1e-5 s integration of a whole stop: float32 rounds each duration by up to 6e-8 relative,
/// and a plateau held for up to ~13 s turns that into some 1e-6 m/s at the end.
constexpr double kEndSpeed = 1e-5;
constexpr double kEndDist = 1e-4;
#else
constexpr double kRel = 1e-12;
constexpr double kAbs = 1e-12;
constexpr double kEndSpeed = 1e-6;
constexpr double kEndDist = 1e-5;
#endif

double D(real_t v) { return static_cast<double>(v); }
Approx near(double expected) { return Approx(expected).epsilon(kRel).margin(kAbs); }

/// The plateau of a stop profile: the acceleration its first segment ends at, negated.
double plateau_of(const LateralProfile& p) {
    return -(D(p.accel0_mps2) + D(p.segments[0].jerk_mps3) * D(p.segments[0].duration_s));
}

/// Exactly 0 (either sign), as the profile's documented final value is, not a rounding of it.
bool exactly_zero(real_t x) { return std::fpclassify(x) == FP_ZERO; }

double end_of(const LateralProfile& p) {
    return D(p.segments[0].duration_s) + D(p.segments[1].duration_s) + D(p.segments[2].duration_s);
}

}  // namespace

// ======================================================= hand values ==

TEST_CASE("kinematics/lateral_stop_distance_from_accel_m: a = 0 is lateral_stop_distance_m", "[kinematics][profile]") {
    for (const double v : {0.0, 0.3, 0.9, 2.5, 3.0}) {
        for (const double a_max : {3.0, 5.0}) {
            // The same function is called: the same bits (Approx with no tolerance compares exactly).
            CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(v), R(0.0), R(a_max), R(10.0))) ==
                  Approx(D(fsmh::lateral_stop_distance_m(R(v), R(a_max), R(10.0)))).epsilon(0.0).margin(0.0));
        }
    }
}

TEST_CASE("kinematics/lateral_stop_distance_from_accel_m: hand values of every branch", "[kinematics][profile]") {
    // J = 10. v = 0.8, a = +4, A = 3: V = 0.8 + 16/20 = 1.6, X0 = 0.8*4/10 + 64/300 = 0.32 + 0.21333 = 0.53333;
    // p = max(min(3, sqrt(16) = 4), -4) = 3; V^2/(2p) + V p/(2J) = 2.56/6 + 4.8/20 = 0.42667 + 0.24; total 1.2.
    CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(0.8), R(4.0), R(3.0), R(10.0))) == near(1.2));
    // v = 1.25, a = +5, A = 3: V = 2.5, X0 = 0.625 + 125/300 = 1.04167; p = 3: 6.25/6 + 7.5/20 = 1.41667; 2.45833.
    CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(1.25), R(5.0), R(3.0), R(10.0))) == near(59.0 / 24.0));
    // v = 1.2, a = -2, A = 3: V = 1.2 + 0.2 = 1.4, X0 = -0.24 - 8/300 = -0.26667; p = 3 (sqrt(14) > 3):
    // 1.96/6 + 4.2/20 = 0.32667 + 0.21 = 0.53667; total 0.27. Walked: ramp -2 -> -3 in 0.1 s covers
    // 0.12 - 0.01 - 0.00167 = 0.10833 (v 0.95); plateau (V - 9/10)/3 = 1/6 s covers 0.95/6 - 3/72 = 0.11667
    // (v 0.45); ramp-out 0.3 s covers 0.135 - 0.135 + 0.045 = 0.045. 0.10833 + 0.11667 + 0.045 = 0.27.
    CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(1.2), R(-2.0), R(3.0), R(10.0))) == near(0.27));
    // A deceleration beyond A is held, not eased: v = 1.2, a = -4, A = 3: V = 1.2 + 0.8 = 2, p = 4;
    // X0 = -0.48 - 64/300 = -0.69333; 4/8 + 8/20 = 0.9; total 0.20667. Walked: hold -4 for
    // (v - 16/20)/4 = 0.1 s (0.12 - 0.02 = 0.1, v 0.8), ramp-out 0.4 s: 0.32 - 0.32 + 0.10667. Sum 0.20667.
    CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(1.2), R(-4.0), R(3.0), R(10.0))) == near(0.62 / 3.0));
    // A small V: the triangle p = sqrt(J V) < A. v = 0.05, a = +1, A = 3: V = 0.1, p = 1; X0 = 0.005 + 1/300;
    // 0.01/2 + 0.1/20 = 0.01; total 0.0183333.
    CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(0.05), R(1.0), R(3.0), R(10.0))) == near(0.055 / 3.0));
    // The ramp-out alone takes v to 0: v = 0.1, a = -2 (a^2/(2J) = 0.2 > 0.1): t0 = (2 - sqrt(4 - 2))/10
    // = 0.0585786; distance 0.1 t0 - t0^2 + (10/6) t0^3 = 0.0027614.
    const double t0 = (2.0 - std::sqrt(2.0)) / 10.0;
    CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(0.1), R(-2.0), R(3.0), R(10.0))) ==
          near(0.1 * t0 - t0 * t0 + 10.0 * t0 * t0 * t0 / 6.0));
    // At rest decelerating, or moving backwards without acceleration: 0. A negative v counts as 0:
    // v = -1, a = +4, A = 3 is v = 0: V = 0.8, X0 = 64/300, p = min(3, sqrt(8)) = 2.8284:
    // 0.64/(2 sqrt(8)) + 0.8 sqrt(8)/20 = 0.11314 + 0.11314; total 0.21333 + 0.22627 = 0.43961.
    CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(0.0), R(-1.0), R(3.0), R(10.0))) == near(0.0));
    CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(-1.0), R(0.0), R(3.0), R(10.0))) == near(0.0));
    CHECK(D(fsmh::lateral_stop_distance_from_accel_m(R(-1.0), R(4.0), R(3.0), R(10.0))) ==
          near(64.0 / 300.0 + 0.8 * std::sqrt(0.08)));
}

TEST_CASE("kinematics/lateral_profile_at: a stop walked by hand", "[kinematics][profile]") {
    // From v = 1.2, a = -2 over D = 0.3633333 with A = 5, J = 10: V = 1.4, X0 = -0.2666667, D - X0 = 0.63;
    // V p^2 - 2 (0.63)(10) p + V^2 J = 1.4 p^2 - 12.6 p + 19.6 = 0 -> p = 2 (the smaller root; 7 the other).
    // So: no first ramp (a is at -p), hold -2 for (1.4 - 0.4)/2 = 0.5 s, ramp-out 0.2 s.
    const LateralProfile stop = fsmh::lateral_stop_profile(R(1.2), R(-2.0), R(1.09 / 3.0), R(5.0), R(10.0));
    CHECK(plateau_of(stop) == near(2.0));
    CHECK(D(stop.segments[0].duration_s) == near(0.0));
    CHECK(D(stop.segments[1].duration_s) == near(0.5));
    CHECK(D(stop.segments[1].jerk_mps3) == near(0.0));
    CHECK(D(stop.segments[2].duration_s) == near(0.2));
    CHECK(D(stop.segments[2].jerk_mps3) == near(10.0));
    CHECK(D(stop.final_accel_mps2) == near(0.0));
    // t = 0.3, on the plateau: a -2, speed gained -0.6, distance (from speed 0) -0.09.
    ProfilePoint pt = fsmh::lateral_profile_at(stop, R(0.3));
    CHECK(D(pt.accel_mps2) == near(-2.0));
    CHECK(D(pt.speed_gain_mps) == near(-0.6));
    CHECK(D(pt.distance_m) == near(-0.09));
    // t = 0.6, 0.1 s into the ramp-out: a -1; gain -1.0 - 0.2 + 0.05 = -1.15;
    // distance -0.25 - 1.0*0.1 - 2*0.01/2 + 10*0.001/6 = -0.25 - 0.1 - 0.01 + 0.0016667 = -0.3583333.
    pt = fsmh::lateral_profile_at(stop, R(0.6));
    CHECK(D(pt.accel_mps2) == near(-1.0));
    CHECK(D(pt.speed_gain_mps) == near(-1.15));
    CHECK(D(pt.distance_m) == near(-0.3583333333333333));
    // At its end (0.7 s; a 0 up to the rounding of 0.7 - 0.5) and after it (a exactly 0): the speed 1.2
    // is gone and 1.2*0.7 + distance = D.
    pt = fsmh::lateral_profile_at(stop, R(0.7));
    CHECK(D(pt.accel_mps2) == near(0.0));
    CHECK(D(pt.speed_gain_mps) == near(-1.2));
    CHECK(1.2 * 0.7 + D(pt.distance_m) == near(1.09 / 3.0));
    CHECK(exactly_zero(fsmh::lateral_profile_at(stop, R(0.75)).accel_mps2));
    pt = fsmh::lateral_profile_at(stop, R(1.0));
    CHECK(exactly_zero(pt.accel_mps2));
    CHECK(D(pt.speed_gain_mps) == near(-1.2));
    CHECK(D(pt.distance_m) == near(1.09 / 3.0 - 0.84 - 0.36));
    // Before the start: the start.
    pt = fsmh::lateral_profile_at(stop, R(-1.0));
    CHECK(D(pt.accel_mps2) == near(-2.0));
    CHECK(D(pt.speed_gain_mps) == near(0.0));
    CHECK(D(pt.distance_m) == near(0.0));
}

TEST_CASE("kinematics/lateral_ramp_profile: towards the target at J, then the target held", "[kinematics][profile]") {
    // 0 -> 5 at J = 10: 0.5 s. Means over 0.1 s ticks: 0.5, 1.5, ...; at 0.55 s: a 5, gain 1.25 + 0.25.
    const LateralProfile up = fsmh::lateral_ramp_profile(R(0.0), R(5.0), R(10.0));
    CHECK(D(up.segments[0].duration_s) == near(0.5));
    CHECK(D(up.segments[0].jerk_mps3) == near(10.0));
    CHECK(D(fsmh::lateral_profile_at(up, R(0.1)).speed_gain_mps) == near(0.05));
    CHECK(D(fsmh::lateral_profile_at(up, R(0.1)).accel_mps2) == near(1.0));
    CHECK(D(fsmh::lateral_profile_at(up, R(0.55)).accel_mps2) == near(5.0));
    CHECK(D(fsmh::lateral_profile_at(up, R(0.55)).speed_gain_mps) == near(1.5));
    // Down: 4 -> 1 at J: 0.3 s, jerk -10; at 0.1 s: a 3, gain 0.35, distance 0.02 - 0.0016667.
    const LateralProfile down = fsmh::lateral_ramp_profile(R(4.0), R(1.0), R(10.0));
    CHECK(D(down.segments[0].jerk_mps3) == near(-10.0));
    const ProfilePoint pt = fsmh::lateral_profile_at(down, R(0.1));
    CHECK(D(pt.accel_mps2) == near(3.0));
    CHECK(D(pt.speed_gain_mps) == near(0.35));
    CHECK(D(pt.distance_m) == near(0.02 - 0.01 / 6.0));
    // Already there: held.
    const LateralProfile hold = fsmh::lateral_ramp_profile(R(3.0), R(3.0), R(10.0));
    CHECK(D(fsmh::lateral_profile_at(hold, R(0.1)).speed_gain_mps) == near(0.3));
}

TEST_CASE("kinematics/lateral_stop_profile: the plateau solved, capped, held", "[kinematics][profile]") {
    // From a = 0 the distance of the comfortable stop gives back p = A: v = 2.5, D = 17/12 -> p = 3.
    CHECK(plateau_of(fsmh::lateral_stop_profile(R(2.5), R(0.0), R(17.0 / 12.0), R(5.0), R(10.0))) == near(3.0));
    // From a = +4 the plateau 3 of the stop of distance 1.2 (the hand value above), first ramp (4 + 3)/10.
    const LateralProfile s = fsmh::lateral_stop_profile(R(0.8), R(4.0), R(1.2), R(5.0), R(10.0));
    CHECK(plateau_of(s) == near(3.0));
    CHECK(D(s.segments[0].duration_s) == near(0.7));
    CHECK(D(s.segments[1].duration_s) == near((1.6 - 0.9) / 3.0));
    CHECK(end_of(s) == near(0.7 + 0.7 / 3.0 + 0.3));
    // Too short for any plateau up to A = 5: A. v = 2.5, a = 0, D = 1.0 < d_stop(2.5, 5) = 1.25.
    CHECK(plateau_of(fsmh::lateral_stop_profile(R(2.5), R(0.0), R(1.0), R(5.0), R(10.0))) == near(5.0));
    // Below the triangle's distance V sqrt(V/J) (no plateau fits): sqrt(J V) if below A: v = 0.4, D = 0.01
    // (triangle 0.4*0.2 = 0.08): p = 2, no hold.
    const LateralProfile tri = fsmh::lateral_stop_profile(R(0.4), R(0.0), R(0.01), R(5.0), R(10.0));
    CHECK(plateau_of(tri) == near(2.0));
    CHECK(D(tri.segments[1].duration_s) == near(0.0));
    // A deceleration beyond the one needed is held: v = 1.2, a = -4, D = 5 (p would be small): p = 4,
    // hold (1.2 - 0.8)/4 = 0.1 s, ramp-out 0.4 s; it stops after 0.62/3 m, short of D.
    const LateralProfile held = fsmh::lateral_stop_profile(R(1.2), R(-4.0), R(5.0), R(5.0), R(10.0));
    CHECK(plateau_of(held) == near(4.0));
    CHECK(D(held.segments[1].duration_s) == near(0.1));
    CHECK(1.2 * end_of(held) + D(fsmh::lateral_profile_at(held, R(1.0)).distance_m) -
              D(fsmh::lateral_profile_at(held, R(1.0)).speed_gain_mps) * (1.0 - end_of(held)) ==
          near(0.62 / 3.0));
    // The ramp-out alone when it already takes v to 0: v = 0.1, a = -2: one segment, +J for 0.2 s.
    const LateralProfile out = fsmh::lateral_stop_profile(R(0.1), R(-2.0), R(1.0), R(5.0), R(10.0));
    CHECK(D(out.segments[0].duration_s) == near(0.2));
    CHECK(D(out.segments[0].jerk_mps3) == near(10.0));
    CHECK(D(out.segments[1].duration_s) == near(0.0));
    CHECK(D(out.segments[2].duration_s) == near(0.0));
}

TEST_CASE("kinematics/lateral profiles: outside the domain", "[kinematics][profile]") {
    const real_t nan = std::numeric_limits<real_t>::quiet_NaN();
    const real_t inf = std::numeric_limits<real_t>::infinity();
    CHECK(std::isinf(fsmh::lateral_stop_distance_from_accel_m(R(1.0), R(1.0), R(0.0), R(10.0))));
    CHECK(std::isinf(fsmh::lateral_stop_distance_from_accel_m(R(1.0), R(1.0), R(3.0), R(-1.0))));
    CHECK(std::isinf(fsmh::lateral_stop_distance_from_accel_m(R(1.0), nan, R(3.0), R(10.0))));
    CHECK(std::isinf(fsmh::lateral_stop_distance_from_accel_m(inf, R(1.0), R(3.0), R(10.0))));
    for (const LateralProfile& p :
         {fsmh::lateral_stop_profile(R(1.0), R(1.0), R(1.0), R(0.0), R(10.0)),
          fsmh::lateral_stop_profile(R(1.0), R(1.0), R(1.0), R(3.0), R(0.0)),
          fsmh::lateral_stop_profile(nan, R(1.0), R(1.0), R(3.0), R(10.0)),
          fsmh::lateral_stop_profile(R(1.0), R(1.0), inf, R(3.0), R(10.0)),
          fsmh::lateral_ramp_profile(R(1.0), nan, R(10.0)), fsmh::lateral_ramp_profile(R(1.0), R(2.0), R(0.0))}) {
        // The zero profile: 0 throughout.
        const ProfilePoint pt = fsmh::lateral_profile_at(p, R(0.5));
        CHECK(exactly_zero(pt.accel_mps2));
        CHECK(exactly_zero(pt.speed_gain_mps));
        CHECK(exactly_zero(pt.distance_m));
    }
}

// ================================================== numerical check ==

TEST_CASE("kinematics/lateral_stop_profile: a 1e-5 s integration ends at rest after D, within the limits",
          "[kinematics][profile][integration]") {
    // The profile's jerk integrated by explicit small steps (not by lateral_profile_at): where it ends
    // the speed must be 0 and the distance D whenever some plateau in [max(0, -a), A] fits, the
    // acceleration must stay within max(A, |a|) and never rise above a.
    constexpr double kJ = 10.0;
    constexpr double kA = 5.0;
    int fitted = 0;
    for (const double v : {0.3, 1.0, 2.0, 3.0}) {
        for (const double a : {-3.0, -1.0, 0.0, 2.0, 5.0}) {
            for (const double d : {0.2, 0.8, 1.5, 2.5, 4.0}) {
                const LateralProfile p = fsmh::lateral_stop_profile(R(v), R(a), R(d), R(kA), R(kJ));
                const double h = 1e-5;
                double acc = a;
                double speed = v;
                double x = 0.0;
                double a_min = a;
                for (const auto& seg : p.segments) {
                    CHECK(std::fabs(D(seg.jerk_mps3)) <= kJ * (1.0 + 1e-12));
                    // Whole steps of at most h that end exactly at the segment's end (a remainder
                    // dropped would leave the acceleration off for the rest of the profile).
                    const long n = static_cast<long>(std::ceil(D(seg.duration_s) / h));
                    const double step = (n > 0) ? D(seg.duration_s) / static_cast<double>(n) : 0.0;
                    for (long k = 0; k < n; ++k) {
                        x += speed * step + acc * step * step / 2.0 + D(seg.jerk_mps3) * step * step * step / 6.0;
                        speed += acc * step + D(seg.jerk_mps3) * step * step / 2.0;
                        acc += D(seg.jerk_mps3) * step;
                        a_min = std::fmin(a_min, acc);
                    }
                }
                INFO("v " << v << " a " << a << " D " << d << ": end v " << speed << " a " << acc << " x " << x);
                CHECK(std::fabs(acc) < kEndSpeed);
                CHECK(a_min >= -std::fmax(kA, -a) - kEndSpeed);
                const double v_left = v - ((a < 0.0) ? a * a / (2.0 * kJ) : 0.0);
                if (v_left > 0.0) {
                    CHECK(std::fabs(speed) < kEndSpeed);
                    // It reaches D exactly unless D is too short (the largest plateau overruns it) or too
                    // long for a deceleration already beyond the one D needs (held: it stops short).
                    const double shortest = D(fsmh::lateral_stop_distance_from_accel_m(R(v), R(a), R(kA), R(kJ)));
                    const double p_now = plateau_of(p);
                    if (d >= shortest && p_now > -a + 1e-9) {
                        CHECK(std::fabs(x - d) < kEndDist);
                        ++fitted;
                    } else {
                        CHECK(x >= std::fmin(d, shortest) - kEndDist);
                    }
                }
            }
        }
    }
    CHECK(fitted >= 40);
}
