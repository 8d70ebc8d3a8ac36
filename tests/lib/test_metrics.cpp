// Unit tests of the fuzzy safety metrics (lib/include/fsmh/metrics.hpp)
// against HAND-COMPUTED values from docs/models.md / docs/reference-simulation.md.
//
// Every expected value below was derived by hand from the spec formulas (the
// arithmetic is written in the comment beside it); none was copied from the
// library's output. Where a value is irrational it is written as the closed
// form of the hand calculation (e.g. 0.3 + sqrt(0.09 + 14/3)) evaluated in
// double by the test itself, never by calling the function under test.
//
// Default parameters (params.hpp): tau 0.75, b_comf 4, b_max 6, b_lead 7,
// d_margin 2, pfs_gap_margin 2, a_y_comf 3, a_y_evasive 5, J_y 10,
// ego 4.3 x 1.9 m, gate_time_margin 0.1.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "fsmh/kinematics.hpp"
#include "fsmh/metrics.hpp"
#include "fsmh/params.hpp"
#include "fsmh/types.hpp"

using fsmh::Branch;
using fsmh::Metric;
using fsmh::Params;
using fsmh::R;
using fsmh::real_t;

namespace {

// Tolerances depend on the scalar: double results agree with the hand values
// to ~1e-15 relative; float32 keeps ~7 significant digits.
#if defined(FSMH_SCALAR_FLOAT)
constexpr double kRel = 1e-5;
constexpr double kAbs = 1e-5;
#else
constexpr double kRel = 1e-12;
constexpr double kAbs = 1e-12;
#endif

double D(real_t v) { return static_cast<double>(v); }

Approx near(double expected) { return Approx(expected).epsilon(kRel).margin(kAbs); }

const char* branch_name(Branch b) {
    switch (b) {
        case Branch::not_evaluated: return "not_evaluated";
        case Branch::no_target: return "no_target";
        case Branch::gate_ahead: return "gate_ahead";
        case Branch::gate_lateral: return "gate_lateral";
        case Branch::not_closing: return "not_closing";
        case Branch::safe: return "safe";
        case Branch::ramp: return "ramp";
        case Branch::unsafe: return "unsafe";
        case Branch::crisp: return "crisp";
        case Branch::completion: return "completion";
        default: break;
    }
    return "?";
}

void check_metric(const Metric& m, double value, double dist, double safe, double unsafe, Branch branch) {
    INFO("value " << D(m.value) << " dist " << D(m.dist_m) << " S " << D(m.safe_dist_m) << " U "
                  << D(m.unsafe_dist_m) << " branch " << branch_name(m.branch));
    CHECK(branch_name(m.branch) == std::string(branch_name(branch)));
    CHECK(D(m.value) == near(value));
    CHECK(D(m.dist_m) == near(dist));
    CHECK(D(m.safe_dist_m) == near(safe));
    CHECK(D(m.unsafe_dist_m) == near(unsafe));
}

// Value, dist and branch only (the not_closing branch has no S/U in the spec).
void check_metric_no_band(const Metric& m, double value, double dist, Branch branch) {
    INFO("value " << D(m.value) << " dist " << D(m.dist_m) << " branch " << branch_name(m.branch));
    CHECK(branch_name(m.branch) == std::string(branch_name(branch)));
    CHECK(D(m.value) == near(value));
    CHECK(D(m.dist_m) == near(dist));
}

}  // namespace

// =============================================================== fuzzy ==

TEST_CASE("metrics/fuzzy_metric: safe, ramp, unsafe and the boundaries", "[metrics][fuzzy]") {
    // S = 5, U = 2 (U < S: a real band).
    // d = 10 > S -> 0, safe
    check_metric(fsmh::fuzzy_metric(R(10.0), R(5.0), R(2.0)), 0.0, 10.0, 5.0, 2.0, Branch::safe);
    // d = 1 < U -> 1, unsafe
    check_metric(fsmh::fuzzy_metric(R(1.0), R(5.0), R(2.0)), 1.0, 1.0, 5.0, 2.0, Branch::unsafe);
    // d = 3: (3 - 5)/(2 - 5) = -2/-3 = 2/3
    check_metric(fsmh::fuzzy_metric(R(3.0), R(5.0), R(2.0)), 2.0 / 3.0, 3.0, 5.0, 2.0, Branch::ramp);
    // d = 4.25: (4.25 - 5)/(2 - 5) = -0.75/-3 = 0.25
    check_metric(fsmh::fuzzy_metric(R(4.25), R(5.0), R(2.0)), 0.25, 4.25, 5.0, 2.0, Branch::ramp);
    // d = S = 5 exactly: not > S, so the ramp: (5 - 5)/(2 - 5) = 0
    check_metric(fsmh::fuzzy_metric(R(5.0), R(5.0), R(2.0)), 0.0, 5.0, 5.0, 2.0, Branch::ramp);
    // d = U = 2 exactly: not < U, so the ramp: (2 - 5)/(2 - 5) = 1
    check_metric(fsmh::fuzzy_metric(R(2.0), R(5.0), R(2.0)), 1.0, 2.0, 5.0, 2.0, Branch::ramp);
    // negative distances (overlap) work the same: S = -1, U = -3, d = -2: (-2 + 1)/(-3 + 1) = 0.5
    check_metric(fsmh::fuzzy_metric(R(-2.0), R(-1.0), R(-3.0)), 0.5, -2.0, -1.0, -3.0, Branch::ramp);
}

TEST_CASE("metrics/fuzzy_metric: empty band is crisp at S", "[metrics][fuzzy]") {
    // S == U == 4: crisp, 1 if d < S else 0
    check_metric(fsmh::fuzzy_metric(R(3.0), R(4.0), R(4.0)), 1.0, 3.0, 4.0, 4.0, Branch::crisp);  // 3 < 4
    check_metric(fsmh::fuzzy_metric(R(4.0), R(4.0), R(4.0)), 0.0, 4.0, 4.0, 4.0, Branch::crisp);  // 4 !< 4
    check_metric(fsmh::fuzzy_metric(R(5.0), R(4.0), R(4.0)), 0.0, 5.0, 4.0, 4.0, Branch::crisp);  // 5 !< 4
    // S = 3 < U = 6 (inverted band): still crisp at S
    check_metric(fsmh::fuzzy_metric(R(2.0), R(3.0), R(6.0)), 1.0, 2.0, 3.0, 6.0, Branch::crisp);  // 2 < 3
    check_metric(fsmh::fuzzy_metric(R(3.0), R(3.0), R(6.0)), 0.0, 3.0, 3.0, 6.0, Branch::crisp);  // 3 !< 3
    check_metric(fsmh::fuzzy_metric(R(4.0), R(3.0), R(6.0)), 0.0, 4.0, 3.0, 6.0, Branch::crisp);  // 4 !< 3 (between U and S)
}

// ================================================================= PFS ==

TEST_CASE("metrics/pfs_metric: 30 vs 20 m/s, default parameters", "[metrics][pfs]") {
    const Params p{};
    // S = 30*0.75 + 900/8 - 400/14 + 2 = 22.5 + 112.5 - 28.5714286 + 2 = 108.4285714 = 759/7
    // U = 30*0.75 + 900/12 - 400/14     = 22.5 + 75 - 28.5714286     = 68.9285714  = 965/14
    const double S = 759.0 / 7.0;
    const double U = 965.0 / 14.0;
    // gap 200 -> d' = 200 - 2 = 198 > S -> 0, safe
    check_metric(fsmh::pfs_metric(p, R(30.0), R(20.0), R(200.0)), 0.0, 198.0, S, U, Branch::safe);
    // gap 50 -> d' = 48 < U -> 1, unsafe
    check_metric(fsmh::pfs_metric(p, R(30.0), R(20.0), R(50.0)), 1.0, 48.0, S, U, Branch::unsafe);
    // gap 90 -> d' = 88: (88 - 759/7)/(965/14 - 759/7) = (-143/7)/(-553/14) = 286/553 = 0.5171790
    check_metric(fsmh::pfs_metric(p, R(30.0), R(20.0), R(90.0)), 286.0 / 553.0, 88.0, S, U, Branch::ramp);
}

TEST_CASE("metrics/pfs_metric: exact band 12 vs 14 m/s, values at S and U fall in the ramp", "[metrics][pfs]") {
    const Params p{};
    // S = 12*0.75 + 144/8 - 196/14 + 2 = 9 + 18 - 14 + 2 = 15
    // U = 12*0.75 + 144/12 - 196/14    = 9 + 12 - 14     = 7   (all exact in float too)
    // gap 17 -> d' = 15 = S: ramp, (15 - 15)/(7 - 15) = 0
    check_metric(fsmh::pfs_metric(p, R(12.0), R(14.0), R(17.0)), 0.0, 15.0, 15.0, 7.0, Branch::ramp);
    // gap 9 -> d' = 7 = U: ramp, (7 - 15)/(7 - 15) = 1
    check_metric(fsmh::pfs_metric(p, R(12.0), R(14.0), R(9.0)), 1.0, 7.0, 15.0, 7.0, Branch::ramp);
    // gap 13 -> d' = 11: (11 - 15)/(7 - 15) = 0.5
    check_metric(fsmh::pfs_metric(p, R(12.0), R(14.0), R(13.0)), 0.5, 11.0, 15.0, 7.0, Branch::ramp);
    // gap 17.5 -> d' = 15.5 > 15: safe
    check_metric(fsmh::pfs_metric(p, R(12.0), R(14.0), R(17.5)), 0.0, 15.5, 15.0, 7.0, Branch::safe);
    // gap 8.5 -> d' = 6.5 < 7: unsafe
    check_metric(fsmh::pfs_metric(p, R(12.0), R(14.0), R(8.5)), 1.0, 6.5, 15.0, 7.0, Branch::unsafe);
}

TEST_CASE("metrics/pfs_metric: empty band (d_margin 0, ego at rest) is crisp", "[metrics][pfs]") {
    Params p{};
    p.d_margin_m = R(0.0);
    // u_e = 0, u_L = 14: S = 0 + 0 - 196/14 + 0 = -14; U = 0 + 0 - 196/14 = -14 -> S == U: crisp
    // gap -20 -> d' = -22 < -14 -> 1
    check_metric(fsmh::pfs_metric(p, R(0.0), R(14.0), R(-20.0)), 1.0, -22.0, -14.0, -14.0, Branch::crisp);
    // gap 2 -> d' = 0, not < -14 -> 0
    check_metric(fsmh::pfs_metric(p, R(0.0), R(14.0), R(2.0)), 0.0, 0.0, -14.0, -14.0, Branch::crisp);
    // gap -12 -> d' = -14 = S, not < S -> 0
    check_metric(fsmh::pfs_metric(p, R(0.0), R(14.0), R(-12.0)), 0.0, -14.0, -14.0, -14.0, Branch::crisp);
}

TEST_CASE("metrics/pfs_metric: every parameter enters where the formula says", "[metrics][pfs]") {
    Params p{};
    p.tau_s = R(1.0);
    p.b_comf_mps2 = R(5.0);
    p.b_max_mps2 = R(10.0);
    p.b_lead_max_mps2 = R(8.0);
    p.d_margin_m = R(1.0);
    p.pfs_gap_margin_m = R(0.5);
    // u_e = 20, u_L = 16: S = 20*1 + 400/10 - 256/16 + 1 = 20 + 40 - 16 + 1 = 45
    //                     U = 20*1 + 400/20 - 256/16     = 20 + 20 - 16     = 24
    // gap 35 -> d' = 35 - 0.5 = 34.5: (34.5 - 45)/(24 - 45) = -10.5/-21 = 0.5
    check_metric(fsmh::pfs_metric(p, R(20.0), R(16.0), R(35.0)), 0.5, 34.5, 45.0, 24.0, Branch::ramp);
    // gap 46 -> d' = 45.5 > 45: safe; gap 24 -> d' = 23.5 < 24: unsafe
    check_metric(fsmh::pfs_metric(p, R(20.0), R(16.0), R(46.0)), 0.0, 45.5, 45.0, 24.0, Branch::safe);
    check_metric(fsmh::pfs_metric(p, R(20.0), R(16.0), R(24.0)), 1.0, 23.5, 45.0, 24.0, Branch::unsafe);
}

// ================================================================= CFS ==

TEST_CASE("metrics/cfs_metric: not closing when u_e <= u_L", "[metrics][cfs]") {
    const Params p{};
    // u_e = u_L = 30: 0, not_closing, on the gap as given
    check_metric_no_band(fsmh::cfs_metric(p, R(30.0), R(30.0), R(0.0), R(10.0)), 0.0, 10.0, Branch::not_closing);
    // u_e = 10 < u_L = 20 (even braking hard): not_closing
    check_metric_no_band(fsmh::cfs_metric(p, R(10.0), R(20.0), R(-3.0), R(5.0)), 0.0, 5.0, Branch::not_closing);
    // u_e < u_L with a tiny gap (would be unsafe if closing): still 0
    check_metric_no_band(fsmh::cfs_metric(p, R(19.0), R(20.0), R(2.0), R(0.1)), 0.0, 0.1, Branch::not_closing);
}

TEST_CASE("metrics/cfs_metric: exact band 26 vs 20 m/s, a_e = 0", "[metrics][cfs]") {
    const Params p{};
    // a_f = max(0, -4) = 0; u1 = 26 >= 20 (fuzzy path)
    // S = (26 + 0 - 20)*0.75 + 6^2/8  = 4.5 + 4.5 = 9
    // U = (26 + 0 - 20)*0.75 + 6^2/12 = 4.5 + 3   = 7.5
    check_metric(fsmh::cfs_metric(p, R(26.0), R(20.0), R(0.0), R(9.5)), 0.0, 9.5, 9.0, 7.5, Branch::safe);      // 9.5 > 9
    check_metric(fsmh::cfs_metric(p, R(26.0), R(20.0), R(0.0), R(7.0)), 1.0, 7.0, 9.0, 7.5, Branch::unsafe);    // 7 < 7.5
    check_metric(fsmh::cfs_metric(p, R(26.0), R(20.0), R(0.0), R(8.25)), 0.5, 8.25, 9.0, 7.5, Branch::ramp);    // -0.75/-1.5
    check_metric(fsmh::cfs_metric(p, R(26.0), R(20.0), R(0.0), R(9.0)), 0.0, 9.0, 9.0, 7.5, Branch::ramp);      // d = S
    check_metric(fsmh::cfs_metric(p, R(26.0), R(20.0), R(0.0), R(7.5)), 1.0, 7.5, 9.0, 7.5, Branch::ramp);      // d = U
}

TEST_CASE("metrics/cfs_metric: ego acceleration enters via a_f = max(a_e, -b_comf)", "[metrics][cfs]") {
    const Params p{};
    {
        // a_e = -2: a_f = -2, u1 = 30 - 1.5 = 28.5 >= 20
        // S = (30 - 2*0.75/2 - 20)*0.75 + 8.5^2/8 = 9.25*0.75 + 72.25/8 = 6.9375 + 9.03125 = 15.96875 = 511/32
        // U = 6.9375 + 72.25/12 = 6.9375 + 6.0208333 = 12.9583333 = 311/24
        // gap 14: (14 - 511/32)/(311/24 - 511/32) = (-63/32)/(-289/96) = 189/289 = 0.6539792
        check_metric(fsmh::cfs_metric(p, R(30.0), R(20.0), R(-2.0), R(14.0)), 189.0 / 289.0, 14.0, 511.0 / 32.0,
                     311.0 / 24.0, Branch::ramp);
    }
    {
        // a_e = +1: a_f = 1, u1 = 30.75
        // S = (30 + 0.375 - 20)*0.75 + 10.75^2/8 = 7.78125 + 115.5625/8 = 7.78125 + 14.4453125 = 22.2265625
        // U = 7.78125 + 115.5625/12 = 7.78125 + 9.6302083 = 17.4114583 = 3343/192
        check_metric(fsmh::cfs_metric(p, R(30.0), R(20.0), R(1.0), R(30.0)), 0.0, 30.0, 22.2265625, 3343.0 / 192.0,
                     Branch::safe);
    }
    {
        // a_e = -10 < -b_comf: a_f = -4, u1 = 30 - 3 = 27 >= 20 (fuzzy path)
        // S = (30 - 4*0.75/2 - 20)*0.75 + 7^2/8 = 8.5*0.75 + 6.125 = 6.375 + 6.125 = 12.5
        // U = 6.375 + 49/12 = 6.375 + 4.0833333 = 10.4583333 = 251/24
        // gap 11: (11 - 12.5)/(251/24 - 12.5) = -1.5/(-49/24) = 36/49 = 0.7346939
        check_metric(fsmh::cfs_metric(p, R(30.0), R(20.0), R(-10.0), R(11.0)), 36.0 / 49.0, 11.0, 12.5, 251.0 / 24.0,
                     Branch::ramp);
        // gap 10 < U: unsafe
        check_metric(fsmh::cfs_metric(p, R(30.0), R(20.0), R(-10.0), R(10.0)), 1.0, 10.0, 12.5, 251.0 / 24.0,
                     Branch::unsafe);
    }
}

TEST_CASE("metrics/cfs_metric: u1 < u_L gives the crisp du^2/|2 a_e| rule (raw a_e)", "[metrics][cfs]") {
    const Params p{};
    // u_e = 22, u_L = 20, a_e = -4: a_f = -4, u1 = 22 - 3 = 19 < 20 -> crisp on 2^2/|2*(-4)| = 4/8 = 0.5
    check_metric(fsmh::cfs_metric(p, R(22.0), R(20.0), R(-4.0), R(0.4)), 1.0, 0.4, 0.5, 0.5, Branch::crisp);  // 0.4 < 0.5
    check_metric(fsmh::cfs_metric(p, R(22.0), R(20.0), R(-4.0), R(0.5)), 0.0, 0.5, 0.5, 0.5, Branch::crisp);  // 0.5 !< 0.5
    check_metric(fsmh::cfs_metric(p, R(22.0), R(20.0), R(-4.0), R(0.6)), 0.0, 0.6, 0.5, 0.5, Branch::crisp);
    // a_e = -8: a_f = -4 (u1 = 19 < 20) but the distance uses the RAW a: 4/|2*(-8)| = 4/16 = 0.25
    check_metric(fsmh::cfs_metric(p, R(22.0), R(20.0), R(-8.0), R(0.3)), 0.0, 0.3, 0.25, 0.25, Branch::crisp);  // 0.3 !< 0.25
    check_metric(fsmh::cfs_metric(p, R(22.0), R(20.0), R(-8.0), R(0.2)), 1.0, 0.2, 0.25, 0.25, Branch::crisp);  // 0.2 < 0.25
}

TEST_CASE("metrics/cfs_metric: u1 == u_L is the fuzzy path with an empty band", "[metrics][cfs]") {
    const Params p{};
    // u_e = 23, u_L = 20, a_e = -8: a_f = -4, u1 = 23 - 0.75*4 = 20, NOT < 20 -> fuzzy path:
    // S = (23 - 4*0.75/2 - 20)*0.75 + 0^2/8 = 1.5*0.75 = 1.125; U = 1.125 + 0^2/12 = 1.125 -> empty band, crisp.
    // (The u1 < u_L rule would have used 3^2/|2*(-8)| = 0.5625 and given 0 for gap 1.)
    check_metric(fsmh::cfs_metric(p, R(23.0), R(20.0), R(-8.0), R(1.0)), 1.0, 1.0, 1.125, 1.125, Branch::crisp);  // 1 < 1.125
    check_metric(fsmh::cfs_metric(p, R(23.0), R(20.0), R(-8.0), R(2.0)), 0.0, 2.0, 1.125, 1.125, Branch::crisp);
    check_metric(fsmh::cfs_metric(p, R(23.0), R(20.0), R(-8.0), R(1.125)), 0.0, 1.125, 1.125, 1.125, Branch::crisp);
}

// ============================================================== PFS-LC ==

namespace {
// A Setup with hand-picked lane-change times so that S and U are exact:
// tau + T_comf = 0.75 + 2.25 = 3, tau + T_ev = 0.75 + 1.25 = 2.
fsmh::Setup manual_setup() {
    fsmh::Setup s{};
    s.params = Params{};
    s.t_lc_comf_s = R(2.25);
    s.t_lc_evasive_s = R(1.25);
    s.valid = 1U;
    return s;
}
}  // namespace

TEST_CASE("metrics/pfs_lc_metric: exact band 20 vs 14 m/s", "[metrics][pfs_lc]") {
    const fsmh::Setup s = manual_setup();
    // S = max(20*3 - 196/14 + 2, 20/2) = max(60 - 14 + 2, 10) = 48
    // U = max(20*2 - 196/14, 10)       = max(40 - 14, 10)     = 26
    // no gap margin on PFS-LC: the plain gap is compared
    check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(14.0), R(60.0)), 0.0, 60.0, 48.0, 26.0, Branch::safe);
    check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(14.0), R(20.0)), 1.0, 20.0, 48.0, 26.0, Branch::unsafe);
    check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(14.0), R(37.0)), 0.5, 37.0, 48.0, 26.0, Branch::ramp);  // -11/-22
    check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(14.0), R(48.0)), 0.0, 48.0, 48.0, 26.0, Branch::ramp);  // d = S
    check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(14.0), R(26.0)), 1.0, 26.0, 48.0, 26.0, Branch::ramp);  // d = U
}

TEST_CASE("metrics/pfs_lc_metric: the 0.5*u_e floor", "[metrics][pfs_lc]") {
    const fsmh::Setup s = manual_setup();
    {
        // u_L = 28: lead stop 784/14 = 56. S = max(60 - 56 + 2, 10) = max(6, 10) = 10;
        // U = max(40 - 56, 10) = max(-16, 10) = 10 -> both floored: empty band, crisp at 10
        check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(28.0), R(9.0)), 1.0, 9.0, 10.0, 10.0, Branch::crisp);
        check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(28.0), R(10.0)), 0.0, 10.0, 10.0, 10.0, Branch::crisp);
        check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(28.0), R(11.0)), 0.0, 11.0, 10.0, 10.0, Branch::crisp);
    }
    {
        // u_L = 21: lead stop 441/14 = 31.5. S = max(60 - 31.5 + 2, 10) = 30.5; U = max(40 - 31.5, 10) = max(8.5, 10) = 10
        // gap 20.25: (20.25 - 30.5)/(10 - 30.5) = -10.25/-20.5 = 0.5
        check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(21.0), R(20.25)), 0.5, 20.25, 30.5, 10.0, Branch::ramp);
        check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(21.0), R(9.5)), 1.0, 9.5, 30.5, 10.0, Branch::unsafe);
        check_metric(fsmh::pfs_lc_metric(s, R(20.0), R(21.0), R(31.0)), 0.0, 31.0, 30.5, 10.0, Branch::safe);
    }
}

TEST_CASE("metrics/pfs_lc_metric: prepared default Setup uses T_LC(3) and T_LC(5)", "[metrics][pfs_lc]") {
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(Params{}, s).status == fsmh::Status::ok);
    // T_LC(3) over 3.5 m, J 10: tau_j = 0.3, 2*27/100 = 0.54 <= 3.5 -> 0.3 + sqrt(0.09 + 4*3.5/3) = 2.4809784
    // T_LC(5): tau_j = 0.5, 2*125/100 = 2.5 <= 3.5 -> 0.5 + sqrt(0.25 + 4*3.5/5) = 0.5 + sqrt(3.05) = 2.2464249
    const double t_c = 0.3 + std::sqrt(0.09 + 14.0 / 3.0);
    const double t_e = 0.5 + std::sqrt(3.05);
    // u_e = 30, u_L = 20: S = max(30*(0.75 + 2.4809784) - 400/14 + 2, 15) = 96.929351 - 28.571429 + 2 = 70.357923
    //                     U = max(30*(0.75 + 2.2464249) - 400/14, 15)     = 89.892748 - 28.571429     = 61.321319
    const double S = 30.0 * (0.75 + t_c) - 400.0 / 14.0 + 2.0;
    const double U = 30.0 * (0.75 + t_e) - 400.0 / 14.0;
    // gap 65: (65 - 70.357923)/(61.321319 - 70.357923) = 0.5929133
    check_metric(fsmh::pfs_lc_metric(s, R(30.0), R(20.0), R(65.0)), (65.0 - S) / (U - S), 65.0, S, U, Branch::ramp);
    check_metric(fsmh::pfs_lc_metric(s, R(30.0), R(20.0), R(80.0)), 0.0, 80.0, S, U, Branch::safe);
    check_metric(fsmh::pfs_lc_metric(s, R(30.0), R(20.0), R(40.0)), 1.0, 40.0, S, U, Branch::unsafe);
    // ego at rest, u_L = 14: S = max(0 - 14 + 2, 0) = 0, U = max(-14, 0) = 0 -> crisp at 0
    check_metric(fsmh::pfs_lc_metric(s, R(0.0), R(14.0), R(0.0)), 0.0, 0.0, 0.0, 0.0, Branch::crisp);   // 0 !< 0
    check_metric(fsmh::pfs_lc_metric(s, R(0.0), R(14.0), R(-1.0)), 1.0, -1.0, 0.0, 0.0, Branch::crisp); // -1 < 0
}

// ===================================================== CFS-LC positive ==

namespace {
// Hand form of t_reach (docs/models.md): ramp for tau_j covering d1 = v0 tau_j + A tau_j^2/6,
// reaching v1 = v0 + A tau_j/2, then constant A: t = tau_j + (-v1 + sqrt(v1^2 + 2A(D - d1)))/A.
// Used only for D > d1 (asserted by the callers' hand numbers).
double t_reach_hand(double d, double v0, double a, double j) {
    const double tau_j = a / j;
    const double d1 = v0 * tau_j + a * tau_j * tau_j / 6.0;
    const double v1 = v0 + a * tau_j / 2.0;
    return tau_j + (-v1 + std::sqrt(v1 * v1 + 2.0 * a * (d - d1))) / a;
}
}  // namespace

TEST_CASE("metrics/cfs_lc_positive_metric: not closing", "[metrics][cfs_lc]") {
    const Params p{};
    // du = 0
    check_metric_no_band(fsmh::cfs_lc_positive_metric(p, R(20.0), R(20.0), R(5.0), R(2.2), R(0.0)), 0.0, 5.0,
                         Branch::not_closing);
    // du = -5
    check_metric_no_band(fsmh::cfs_lc_positive_metric(p, R(15.0), R(20.0), R(5.0), R(2.2), R(0.0)), 0.0, 5.0,
                         Branch::not_closing);
    // du = 10 but nothing left to clear (D_rem = 0)
    check_metric_no_band(fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), R(5.0), R(0.0), R(1.0)), 0.0, 5.0,
                         Branch::not_closing);
    // D_rem negative counts as nothing left
    check_metric_no_band(fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), R(5.0), R(-0.5), R(1.0)), 0.0, 5.0,
                         Branch::not_closing);
}

TEST_CASE("metrics/cfs_lc_positive_metric: from lateral rest, D_rem = 2.2 m", "[metrics][cfs_lc]") {
    const Params p{};
    // comfort: tau_j = 3/10 = 0.3, d1 = 0 + 3*0.09/6 = 0.045, v1 = 0 + 3*0.3/2 = 0.45
    //   t_c = 0.3 + (-0.45 + sqrt(0.2025 + 6*(2.2 - 0.045)))/3 = 0.3 + (-0.45 + sqrt(13.1325))/3 = 1.3579597
    // evasive: tau_j = 0.5, d1 = 5*0.25/6 = 0.2083333, v1 = 1.25
    //   t_e = 0.5 + (-1.25 + sqrt(1.5625 + 10*(2.2 - 0.2083333)))/5 = 0.5 + (-1.25 + sqrt(21.4791667))/5 = 1.1769124
    const double t_c = 0.3 + (-0.45 + std::sqrt(13.1325)) / 3.0;
    const double t_e = 0.5 + (-1.25 + std::sqrt(1.5625 + 10.0 * (2.2 - 5.0 * 0.25 / 6.0))) / 5.0;
    // du = 10: S = 10*0.75 + 10*1.3579597 = 21.079597; U = 7.5 + 10*1.1769124 = 19.269124
    const double S = 7.5 + 10.0 * t_c;
    const double U = 7.5 + 10.0 * t_e;
    check_metric(fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), R(30.0), R(2.2), R(0.0)), 0.0, 30.0, S, U,
                 Branch::safe);
    check_metric(fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), R(10.0), R(2.2), R(0.0)), 1.0, 10.0, S, U,
                 Branch::unsafe);
    // gap 20: (20 - 21.079597)/(19.269124 - 21.079597) = 0.5963068
    check_metric(fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), R(20.0), R(2.2), R(0.0)), (20.0 - S) / (U - S), 20.0,
                 S, U, Branch::ramp);
}

TEST_CASE("metrics/cfs_lc_positive_metric: the Setup's times from lateral rest give the same bits", "[metrics][cfs_lc]") {
    // The controllers take t_reach from the Setup for an ego at lateral rest with the whole
    // clearance ahead: the times are the hand values above, and the metric is bit for bit the one
    // computed from scratch for v_y = 0, -0 and any negative v_y (read as 0), on any speeds and gaps.
    const Params p{};
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(p, s).status == fsmh::Status::ok);
    CHECK(static_cast<double>(s.t_reach_rest_comf_s) == Approx(0.3 + (-0.45 + std::sqrt(13.1325)) / 3.0).epsilon(1e-6));
    CHECK(static_cast<double>(s.t_reach_rest_evasive_s) ==
          Approx(0.5 + (-1.25 + std::sqrt(1.5625 + 10.0 * (2.2 - 5.0 * 0.25 / 6.0))) / 5.0).epsilon(1e-6));
    const auto same = [](const Metric& a, const Metric& b) {
        return std::memcmp(&a.value, &b.value, sizeof a.value) == 0 &&
               std::memcmp(&a.safe_dist_m, &b.safe_dist_m, sizeof a.safe_dist_m) == 0 &&
               std::memcmp(&a.unsafe_dist_m, &b.unsafe_dist_m, sizeof a.unsafe_dist_m) == 0 &&
               std::memcmp(&a.dist_m, &b.dist_m, sizeof a.dist_m) == 0 && a.branch == b.branch;
    };
    std::uint32_t state = 12345U;
    const auto next = [&state](double lo, double hi) {
        state = state * 1664525U + 1013904223U;
        return lo + (hi - lo) * static_cast<double>(state >> 8U) / 16777216.0;
    };
    int checked = 0;
    for (int k = 0; k < 2000; ++k) {
        const fsmh::real_t ego = R(next(0.0, 60.0));
        const fsmh::real_t lead = R(next(0.0, 60.0));
        const fsmh::real_t gap = R(next(-5.0, 150.0));
        for (const fsmh::real_t vy : {R(0.0), R(-0.0), R(-next(0.0, 3.0))}) {
            const Metric direct = fsmh::cfs_lc_positive_metric(p, ego, lead, gap, p.lat_clearance_m, vy);
            const Metric cached = fsmh::cfs_lc_positive_metric_with_times(p, ego, lead, gap, p.lat_clearance_m,
                                                                          s.t_reach_rest_comf_s, s.t_reach_rest_evasive_s);
            CHECK(same(direct, cached));
            ++checked;
        }
    }
    CHECK(checked == 6000);
}

TEST_CASE("metrics/cfs_lc_positive_metric: lateral speed already built up; negative v_y counts as 0",
          "[metrics][cfs_lc]") {
    const Params p{};
    // v_y = 1, D_rem = 2.2, du = 25 - 20 = 5
    // comfort: d1 = 1*0.3 + 0.045 = 0.345, v1 = 1 + 0.45 = 1.45:
    //   t_c = 0.3 + (-1.45 + sqrt(2.1025 + 6*(2.2 - 0.345)))/3 = 0.3 + (-1.45 + sqrt(13.2325))/3 = 1.0292168
    // evasive: d1 = 1*0.5 + 0.2083333 = 0.7083333, v1 = 1 + 1.25 = 2.25:
    //   t_e = 0.5 + (-2.25 + sqrt(5.0625 + 10*(2.2 - 0.7083333)))/5 = 0.5 + (-2.25 + sqrt(19.9791667))/5 = 0.9439612
    const double t_c = 0.3 + (-1.45 + std::sqrt(13.2325)) / 3.0;
    const double t_e = 0.5 + (-2.25 + std::sqrt(5.0625 + 10.0 * (2.2 - 0.5 - 5.0 * 0.25 / 6.0))) / 5.0;
    CHECK(t_reach_hand(2.2, 1.0, 3.0, 10.0) == Approx(t_c).epsilon(1e-12));  // same hand formula, two spellings
    CHECK(t_reach_hand(2.2, 1.0, 5.0, 10.0) == Approx(t_e).epsilon(1e-12));
    // S = 5*0.75 + 5*1.0292168 = 8.8960839; U = 3.75 + 5*0.9439612 = 8.4698061
    const double S = 3.75 + 5.0 * t_c;
    const double U = 3.75 + 5.0 * t_e;
    // gap 8.7: (8.7 - 8.8960839)/(8.4698061 - 8.8960839) = 0.4599909
    check_metric(fsmh::cfs_lc_positive_metric(p, R(25.0), R(20.0), R(8.7), R(2.2), R(1.0)), (8.7 - S) / (U - S), 8.7, S,
                 U, Branch::ramp);
    // v_y = -1 (moving towards the target side) counts as v0 = 0:
    // S = 3.75 + 5*t_reach(2.2, 0, 3) = 3.75 + 5*1.3579597 = 10.539799; U = 3.75 + 5*1.1769124 = 9.634562
    const double S0 = 3.75 + 5.0 * t_reach_hand(2.2, 0.0, 3.0, 10.0);
    const double U0 = 3.75 + 5.0 * t_reach_hand(2.2, 0.0, 5.0, 10.0);
    check_metric(fsmh::cfs_lc_positive_metric(p, R(25.0), R(20.0), R(9.0), R(2.2), R(-1.0)), 1.0, 9.0, S0, U0,
                 Branch::unsafe);  // 9 < 9.634562
    check_metric(fsmh::cfs_lc_positive_metric(p, R(25.0), R(20.0), R(11.0), R(2.2), R(-1.0)), 0.0, 11.0, S0, U0,
                 Branch::safe);  // 11 > 10.539799
}

TEST_CASE("metrics/cfs_lc_positive_metric: within the jerk ramp both limits give the same time: crisp",
          "[metrics][cfs_lc]") {
    Params p{};
    p.lat_jerk_mps3 = R(6.0);
    // J = 6, v0 = 0, D_rem = 0.008: comfort tau_j = 0.5, d1 = 3*0.25/6 = 0.125 >= 0.008; evasive
    // tau_j = 5/6, d1 = 5*(25/36)/6 = 0.5787 >= 0.008 -> both on the ramp: J t^3/6 = D -> t^3 = 0.008, t = 0.2
    // (independent of A). S = U = 10*0.75 + 10*0.2 = 9.5 -> empty band, crisp.
    check_metric(fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), R(9.0), R(0.008), R(0.0)), 1.0, 9.0, 9.5, 9.5,
                 Branch::crisp);  // 9 < 9.5
    check_metric(fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), R(10.0), R(0.008), R(0.0)), 0.0, 10.0, 9.5, 9.5,
                 Branch::crisp);  // 10 !< 9.5
}

TEST_CASE("metrics/cfs_lc_positive_metric: gap exactly at S and at U falls in the ramp", "[metrics][cfs_lc]") {
    const Params p{};
    // S and U of the D_rem = 2.2, v_y = 0, du = 10 case (hand values 21.079597 and 19.269124,
    // checked above). Feed the library's own S and U back as the gap: equality is the ramp.
    const Metric ref = fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), R(20.0), R(2.2), R(0.0));
    const double S = 7.5 + 10.0 * (0.3 + (-0.45 + std::sqrt(13.1325)) / 3.0);
    const double U = 7.5 + 10.0 * (0.5 + (-1.25 + std::sqrt(21.479166666666668)) / 5.0);
    REQUIRE(D(ref.safe_dist_m) == near(S));
    REQUIRE(D(ref.unsafe_dist_m) == near(U));
    const Metric at_s = fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), ref.safe_dist_m, R(2.2), R(0.0));
    CHECK(at_s.branch == Branch::ramp);
    CHECK(D(at_s.value) == Approx(0.0).margin(0.0));  // (S - S)/(U - S) = 0 exactly
    const Metric at_u = fsmh::cfs_lc_positive_metric(p, R(30.0), R(20.0), ref.unsafe_dist_m, R(2.2), R(0.0));
    CHECK(at_u.branch == Branch::ramp);
    CHECK(D(at_u.value) == Approx(1.0).margin(0.0));  // (U - S)/(U - S) = 1 exactly
}

// =================================================== CFS-LC completion ==

TEST_CASE("metrics/cfs_lc_completion_metric: not moving in the escape direction", "[metrics][cfs_lc]") {
    const Params p{};
    check_metric_no_band(fsmh::cfs_lc_completion_metric(p, R(1.0), R(0.0), R(0.0)), 0.0, 1.0, Branch::not_closing);
    check_metric_no_band(fsmh::cfs_lc_completion_metric(p, R(1.0), R(-1.0), R(0.0)), 0.0, 1.0, Branch::not_closing);
    check_metric_no_band(fsmh::cfs_lc_completion_metric(p, R(0.0), R(-0.5), R(0.0)), 0.0, 0.0, Branch::not_closing);
}

TEST_CASE("metrics/cfs_lc_completion_metric: v_y = 2.5 m/s (both stopping distances trapezoidal)",
          "[metrics][cfs_lc]") {
    const Params p{};
    // S = d_stop(3): 2.5 >= 9/10 -> 6.25/6 + 2.5*3/20 = 1.0416667 + 0.375 = 1.4166667 = 17/12
    // U = d_stop(5): 2.5 >= 25/10 (the boundary) -> 6.25/10 + 2.5*5/20 = 0.625 + 0.625 = 1.25
    //     (triangular form agrees: 2.5*sqrt(2.5/10) = 1.25)
    const double S = 17.0 / 12.0;
    const double U = 1.25;
    // D_rem = 2 > S: fuzzy 0 -> value -0, not negative: stays `safe`
    check_metric(fsmh::cfs_lc_completion_metric(p, R(2.0), R(2.5), R(0.0)), 0.0, 2.0, S, U, Branch::safe);
    // D_rem = 1 < U: -1, completion
    check_metric(fsmh::cfs_lc_completion_metric(p, R(1.0), R(2.5), R(0.0)), -1.0, 1.0, S, U, Branch::completion);
    // D_rem = 4/3: -(4/3 - 17/12)/(5/4 - 17/12) = -(-1/12)/(-2/12) = -0.5
    check_metric(fsmh::cfs_lc_completion_metric(p, R(4.0 / 3.0), R(2.5), R(0.0)), -0.5, 4.0 / 3.0, S, U, Branch::completion);
    // D_rem = U = 1.25 exactly: ramp value (U - S)/(U - S) = 1 -> -1, completion
    check_metric(fsmh::cfs_lc_completion_metric(p, R(1.25), R(2.5), R(0.0)), -1.0, 1.25, S, U, Branch::completion);
    // D_rem = 0 (already cleared, still moving): -1
    check_metric(fsmh::cfs_lc_completion_metric(p, R(0.0), R(2.5), R(0.0)), -1.0, 0.0, S, U, Branch::completion);
}

TEST_CASE("metrics/cfs_lc_completion_metric: v_y = 2 m/s (evasive stop triangular)", "[metrics][cfs_lc]") {
    const Params p{};
    // S = d_stop(3): 2 >= 0.9 -> 4/6 + 2*3/20 = 0.6666667 + 0.3 = 0.9666667 = 29/30
    // U = d_stop(5): 2 < 2.5 -> 2*sqrt(2/10) = 0.8944272
    const double S = 29.0 / 30.0;
    const double U = 2.0 * std::sqrt(0.2);
    // D_rem = 0.93: -(0.93 - 0.9666667)/(0.8944272 - 0.9666667) = -0.5075711
    check_metric(fsmh::cfs_lc_completion_metric(p, R(0.93), R(2.0), R(0.0)), -(0.93 - S) / (U - S), 0.93, S, U,
                 Branch::completion);
    check_metric(fsmh::cfs_lc_completion_metric(p, R(0.5), R(2.0), R(0.0)), -1.0, 0.5, S, U, Branch::completion);
    check_metric(fsmh::cfs_lc_completion_metric(p, R(1.5), R(2.0), R(0.0)), 0.0, 1.5, S, U, Branch::safe);
}

TEST_CASE("metrics/cfs_lc_completion_metric: slow v_y, both stops triangular and equal: crisp", "[metrics][cfs_lc]") {
    const Params p{};
    // v_y = 0.5 < 0.9 and < 2.5: both d_stop = 0.5*sqrt(0.5/10) = 0.1118034 (independent of A) -> crisp
    const double S = 0.5 * std::sqrt(0.05);
    // D_rem 0.1 < 0.1118034 -> crisp 1 -> value -1, reported as completion
    check_metric(fsmh::cfs_lc_completion_metric(p, R(0.1), R(0.5), R(0.0)), -1.0, 0.1, S, S, Branch::completion);
    // D_rem 0.2 -> crisp 0 -> value -0, stays `crisp`
    check_metric(fsmh::cfs_lc_completion_metric(p, R(0.2), R(0.5), R(0.0)), 0.0, 0.2, S, S, Branch::crisp);
}

// ======================================================= pair geometry ==

namespace {
fsmh::Perception base_perception() {
    fsmh::Perception in{};
    in.ego_speed_mps = R(30.0);
    in.objects[0].valid = 1U;
    in.objects[0].rel_x_m = R(30.0);
    in.objects[0].rel_y_m = R(3.5);
    in.objects[0].speed_mps = R(20.0);
    in.objects[0].lat_speed_mps = R(-1.0);
    in.objects[0].length_m = R(4.3);
    in.objects[0].width_m = R(1.9);
    in.left_lane_free = 1U;
    in.right_lane_free = 1U;
    return in;
}
}  // namespace

TEST_CASE("metrics/pair_geometry: cut-in from the left, closing", "[metrics][geometry]") {
    const Params p{};
    const fsmh::Perception in = base_perception();
    const fsmh::PairGeometry g = fsmh::pair_geometry(p, in, in.objects[0]);
    CHECK(D(g.gap_m) == near(25.7));           // (30 - 2.15) - 2.15
    CHECK(D(g.gross_length_m) == near(34.3));  // (30 + 2.15) + 2.15
    CHECK(D(g.lat_gap_m) == near(1.6));        // (3.5 - 0.95) - 0.95
    CHECK(D(g.lat_closing_mps) == near(1.0));  // dy > 0, target moving -1 (towards ego), ego 0: 1
    CHECK(g.target_behind == 0U);
    CHECK(g.overlap == 0U);
}

TEST_CASE("metrics/pair_geometry: lateral approach speed, spec wording (default) and physical rate",
          "[metrics][geometry]") {
    // docs/models.md "Threat gating": the relative lateral approach speed is "target towards the ego
    // plus ego away from it" (default, lat_gate_relative = 0); lat_gate_relative = 1 is the physical
    // closing rate -d|dy|/dt (params.hpp). With a laterally still ego both are JRC's s.
    Params p{};
    fsmh::Perception in = base_perception();
    in.objects[0].rel_x_m = R(-10.0);
    in.objects[0].rel_y_m = R(-3.5);        // target on the right
    in.objects[0].lat_speed_mps = R(0.5);   // target moving left: towards the ego at 0.5
    in.ego_lat_speed_mps = R(-0.2);     // ego moving right: towards the target, i.e. "away" = -0.2
    fsmh::PairGeometry g = fsmh::pair_geometry(p, in, in.objects[0]);
    CHECK(D(g.gap_m) == near(5.7));            // (|-10| - 2.15) - 2.15
    CHECK(D(g.gross_length_m) == near(14.3));  // 10 + 4.3
    CHECK(D(g.lat_gap_m) == near(1.6));        // (3.5 - 0.95) - 0.95
    CHECK(D(g.lat_closing_mps) == near(0.3));  // spec wording: 0.5 + (-0.2) = 0.3
    CHECK(g.target_behind == 1U);              // dx < 0
    CHECK(g.overlap == 0U);
    p.lat_gate_relative = 1U;
    CHECK(D(fsmh::pair_geometry(p, in, in.objects[0]).lat_closing_mps) == near(0.7));  // physical: 0.5 - (-0.2) = 0.7
    // ego moving left (away from the target on its right) at 0.8:
    in.ego_lat_speed_mps = R(0.8);
    p.lat_gate_relative = 0U;
    CHECK(D(fsmh::pair_geometry(p, in, in.objects[0]).lat_closing_mps) == near(1.3));   // spec wording: 0.5 + 0.8
    p.lat_gate_relative = 1U;
    CHECK(D(fsmh::pair_geometry(p, in, in.objects[0]).lat_closing_mps) == near(-0.3));  // physical: 0.5 - 0.8 (opening)
    // laterally still ego: both give the target's approach speed (JRC s = -(target lateral speed) on the left)
    in.ego_lat_speed_mps = R(0.0);
    in.objects[0].rel_y_m = R(3.5);
    in.objects[0].lat_speed_mps = R(-0.6);
    p.lat_gate_relative = 0U;
    CHECK(D(fsmh::pair_geometry(p, in, in.objects[0]).lat_closing_mps) == near(0.6));
    p.lat_gate_relative = 1U;
    CHECK(D(fsmh::pair_geometry(p, in, in.objects[0]).lat_closing_mps) == near(0.6));
}

TEST_CASE("metrics/pair_geometry: overlap needs both gaps negative; target dimensions used",
          "[metrics][geometry]") {
    Params p{};
    fsmh::Perception in = base_perception();
    in.objects[0].rel_x_m = R(3.0);
    in.objects[0].rel_y_m = R(1.0);         // target on the left
    in.objects[0].length_m = R(5.0);
    in.objects[0].width_m = R(2.0);
    in.objects[0].lat_speed_mps = R(0.0);
    in.ego_lat_speed_mps = R(0.5);      // ego moving left, towards the target: "away" = -0.5
    fsmh::PairGeometry g = fsmh::pair_geometry(p, in, in.objects[0]);
    CHECK(D(g.gap_m) == near(-1.65));          // (3 - 2.15) - 2.5
    CHECK(D(g.gross_length_m) == near(7.65));  // (3 + 2.15) + 2.5
    CHECK(D(g.lat_gap_m) == near(-0.95));      // (1 - 0.95) - 1
    CHECK(D(g.lat_closing_mps) == near(-0.5)); // spec wording: 0 (target) + (-0.5) (ego away)
    CHECK(g.target_behind == 0U);
    CHECK(g.overlap == 1U);
    p.lat_gate_relative = 1U;
    CHECK(D(fsmh::pair_geometry(p, in, in.objects[0]).lat_closing_mps) == near(0.5));  // physical: |dy| shrinks at 0.5
    // longitudinal overlap but laterally clear: no overlap
    in.objects[0].rel_y_m = R(3.0);  // lat gap (3 - 0.95) - 1 = 1.05
    g = fsmh::pair_geometry(p, in, in.objects[0]);
    CHECK(D(g.lat_gap_m) == near(1.05));
    CHECK(g.overlap == 0U);
}

// ========================================================= threat gate ==

namespace {
fsmh::PairGeometry geometry(real_t lat_gap, real_t closing, real_t gross, std::uint8_t behind) {
    fsmh::PairGeometry g{};
    g.gap_m = R(10.0);
    g.gross_length_m = gross;
    g.lat_gap_m = lat_gap;
    g.lat_closing_mps = closing;
    g.target_behind = behind;
    g.overlap = 0U;
    return g;
}
}  // namespace

TEST_CASE("metrics/threat_gate: gate_ahead when the target is behind", "[metrics][gate]") {
    const Params p{};
    // takes precedence over everything: laterally overlapping and closing fast
    CHECK(fsmh::threat_gate(p, geometry(R(-1.0), R(5.0), R(34.3), 1U), R(30.0), R(20.0)) == Branch::gate_ahead);
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(0.0), R(34.3), 1U), R(30.0), R(20.0)) == Branch::gate_ahead);
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(1.0), R(34.3), 1U), R(10.0), R(20.0)) == Branch::gate_ahead);
}

TEST_CASE("metrics/threat_gate: gate_lateral", "[metrics][gate]") {
    const Params p{};
    // lateral gap 1.6 > 0 and nothing closes (0 or opening)
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(0.0), R(34.3), 0U), R(30.0), R(20.0)) == Branch::gate_lateral);
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(-1.0), R(34.3), 0U), R(30.0), R(20.0)) == Branch::gate_lateral);
    // nothing closes and du = 0 (pass time infinite): still gate_lateral (JRC: safe if s <= 0)
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(0.0), R(34.3), 0U), R(20.0), R(20.0)) == Branch::gate_lateral);
    // closes in 1.6/0.1 = 16 s > 34.3/10 + 0.1 = 3.53 s: ego passes first
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(0.1), R(34.3), 0U), R(30.0), R(20.0)) == Branch::gate_lateral);
    // du = -10 < 0: pass time 34.3/-10 = -3.43 (JRC plain division); 1.6/0.01 = 160 > -3.33
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(0.01), R(34.3), 0U), R(20.0), R(30.0)) == Branch::gate_lateral);
}

TEST_CASE("metrics/threat_gate: evaluate (ramp) and the strict boundary", "[metrics][gate]") {
    Params p{};
    // closes in 1.6/1 = 1.6 s < 3.53 s: evaluate
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(1.0), R(34.3), 0U), R(30.0), R(20.0)) == Branch::ramp);
    // du = 1: pass time 34.3 + 0.1 = 34.4 s > 1.6 s: evaluate
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(1.0), R(34.3), 0U), R(21.0), R(20.0)) == Branch::ramp);
    // du = 0: pass time infinite; 16 > inf is false: evaluate
    CHECK(fsmh::threat_gate(p, geometry(R(1.6), R(0.1), R(34.3), 0U), R(20.0), R(20.0)) == Branch::ramp);
    // laterally overlapping (lat_gap <= 0): evaluate whatever closes
    CHECK(fsmh::threat_gate(p, geometry(R(-0.5), R(-3.0), R(34.3), 0U), R(30.0), R(20.0)) == Branch::ramp);
    CHECK(fsmh::threat_gate(p, geometry(R(0.0), R(0.0), R(34.3), 0U), R(30.0), R(20.0)) == Branch::ramp);
    // strict comparison, exact binary numbers: margin 0.5, gross 15, du 10 -> 1.5 + 0.5 = 2.0;
    // lat 2 / closing 1 = 2.0, not > 2.0: evaluate
    p.gate_time_margin_s = R(0.5);
    CHECK(fsmh::threat_gate(p, geometry(R(2.0), R(1.0), R(15.0), 0U), R(30.0), R(20.0)) == Branch::ramp);
    // closing 0.999: 2/0.999 = 2.002 > 2.0: gate_lateral
    CHECK(fsmh::threat_gate(p, geometry(R(2.0), R(0.999), R(15.0), 0U), R(30.0), R(20.0)) == Branch::gate_lateral);
    // closing 1.001: 1.998 < 2.0: evaluate
    CHECK(fsmh::threat_gate(p, geometry(R(2.0), R(1.001), R(15.0), 0U), R(30.0), R(20.0)) == Branch::ramp);
}
