// Unit tests of the regulation's other reference models (lib/include/fsmh/reference_models.hpp):
// the pure checks cc_driver_check, rss_check, reg157_check, the RSS distances, and the
// cc_driver / rss / reg157 controllers tick by tick.
//
// Every expected value is derived by hand from docs/models.md "The regulation's other
// reference models" (the public reference's formulas); the arithmetic is in the comment beside
// it. Where a boundary must hold exactly (a TTC equal to its threshold, a gap equal to a safe
// distance) the test uses dyadic lengths, widths and parameters (4.5 m, 2.0 m, b = 8 m/s^2,
// mu = 0.25 m, ...) so that every subtraction and division is exact in double and in float.
//
// Default parameters (params.hpp): ego 4.3 x 1.9 m; CC: reaction 0.75 s, release 0.4 m/s^2,
// critical TTC 2 s; RSS: rho 0.75 s, a_acc 3, b_min 6, b_lead 6, a_lat 1 m/s^2, mu 0.3 m;
// Reg157: 0.35 s, 6 m/s^2, lateral 0.5 m, TTC margin 0.1 s; ramp 12.65 m/s^3 (1.265 m/s^2 per
// 0.1 s tick), cap 0.774 g = 7.59294 m/s^2.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "../support/fsmh_test_inputs.hpp"
#include "fsmh/controllers.hpp"
#include "fsmh/reference_models.hpp"

using fsmh::Branch;
using fsmh::Command;
using fsmh::Params;
using fsmh::Perception;
using fsmh::Phase;
using fsmh::R;
using fsmh::real_t;
using fsmh::RuleCheck;
using fsmh::RuleQuantity;

namespace {

#if defined(FSMH_SCALAR_FLOAT)
constexpr double kRel = 1e-5;
constexpr double kAbs = 1e-5;
#else
constexpr double kRel = 1e-12;
constexpr double kAbs = 1e-12;
#endif

double D(real_t v) { return static_cast<double>(v); }
Approx near(double expected) { return Approx(expected).epsilon(kRel).margin(kAbs); }
/// Bit-exact expectations (dyadic arithmetic; the fail-safe and hold commands).
Approx exactly(double expected) { return Approx(expected).epsilon(0.0).margin(0.0); }

constexpr double kInfD = std::numeric_limits<double>::infinity();
constexpr double kNaND = std::numeric_limits<double>::quiet_NaN();
constexpr double kCap = 0.774 * 9.81;  // 7.59294 m/s^2

const char* branch_name(Branch b) {
    switch (b) {
        case Branch::not_evaluated: return "not_evaluated";
        case Branch::no_target: return "no_target";
        case Branch::gate_ahead: return "gate_ahead";
        case Branch::gate_lateral: return "gate_lateral";
        case Branch::safe: return "safe";
        case Branch::unsafe: return "unsafe";
        default: break;
    }
    return "other";
}

const char* quantity_name(RuleQuantity q) {
    switch (q) {
        case RuleQuantity::none: return "none";
        case RuleQuantity::gap_m: return "gap_m";
        case RuleQuantity::lat_gap_m: return "lat_gap_m";
        case RuleQuantity::ttc_s: return "ttc_s";
        default: break;
    }
    return "?";
}

/// value and threshold: finite values within kRel/kAbs, inf as inf, NaN as NaN.
void check_number(real_t got, double expected) {
    const double g = D(got);
    if (std::isnan(expected)) {
        CHECK(std::isnan(g));
    } else if (std::isinf(expected)) {
        CHECK(std::isinf(g));
        CHECK(g == exactly(expected));
    } else {
        CHECK(g == near(expected));
    }
}

void check_rule(const RuleCheck& c, Branch branch, RuleQuantity quantity, double value, double threshold,
                std::uint8_t large_ttc = 0U) {
    INFO("branch " << branch_name(c.branch) << " quantity " << quantity_name(c.quantity) << " value " << D(c.value)
                   << " threshold " << D(c.threshold) << " large_ttc " << static_cast<int>(c.large_ttc));
    CHECK(std::string(branch_name(c.branch)) == branch_name(branch));
    CHECK(std::string(quantity_name(c.quantity)) == quantity_name(quantity));
    check_number(c.value, value);
    check_number(c.threshold, threshold);
    CHECK(static_cast<int>(c.large_ttc) == static_cast<int>(large_ttc));
    CHECK(c.reserved0 == 0U);
    CHECK(c.reserved1 == 0U);
}

/// Ego and target as in the reference's cut-in: target 4.3 x 1.9 m, both lanes free.
Perception scene(double ego_mps, double target_mps, double rel_x, double rel_y, double target_lat_mps = 0.0) {
    return fsmh_test::cut_in_perception(ego_mps, target_mps, rel_x, rel_y, target_lat_mps);
}

/// Dyadic geometry: ego and target 4.5 x 2.0 m, so the bumper gap is rel_x - 4.5 and the
/// lateral gap |rel_y| - 2 exactly (half lengths 2.25, half widths 1).
Params dyadic_params() {
    Params p{};
    p.ego_length_m = R(4.5);
    p.ego_width_m = R(2.0);
    return p;
}

Perception dyadic_scene(double ego_mps, double target_mps, double rel_x, double rel_y, double target_lat_mps = 0.0) {
    Perception in = scene(ego_mps, target_mps, rel_x, rel_y, target_lat_mps);
    in.objects[0].length_m = R(4.5);
    in.objects[0].width_m = R(2.0);
    return in;
}

Perception without_target(Perception in) {
    in.objects[0].valid = 0U;
    return in;
}

}  // namespace

// =========================================================== CC driver ==

TEST_CASE("cc_driver_check: no target, ego ahead, the lateral gate", "[refmodels][cc_driver]") {
    const Params p{};
    // No target: nothing to perceive.
    check_rule(fsmh::cc_driver_check(p, without_target(scene(20.0, 10.0, 14.3, 0.0))), Branch::no_target,
               RuleQuantity::none, 0.0, 0.0);
    // Ego ahead (the target's centre 10 m behind), even in the ego lane: safe.
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 10.0, -10.0, 0.0)), Branch::gate_ahead, RuleQuantity::none, 0.0,
               0.0);
    // Ego ahead while the footprints overlap (rel_x = -1: gap (1 - 2.15) - 2.15 = -3.3): still the ego-ahead rule.
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 10.0, -1.0, 0.0)), Branch::gate_ahead, RuleQuantity::none, 0.0,
               0.0);
    // Lateral gap (3 - 0.95) - 0.95 = 1.1 > 0: the cut-in has not reached the ego's path, whatever the TTC
    // (here gap 10, du 10: TTC 1 s).
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 10.0, 14.3, 3.0)), Branch::gate_lateral, RuleQuantity::lat_gap_m,
               1.1, 0.0);
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 10.0, 14.3, -3.0)), Branch::gate_lateral,
               RuleQuantity::lat_gap_m, 1.1, 0.0);  // right side: |dy|
    // Lateral gap one step above 0: (nextafter(1.9) - 0.95) - 0.95 = ulp(1.9) > 0 -> still gated.
    {
        Perception in = scene(20.0, 10.0, 14.3, 0.0);
        in.objects[0].rel_y_m = std::nextafter(R(1.9), R(10.0));
        const RuleCheck c = fsmh::cc_driver_check(p, in);
        CHECK(c.branch == Branch::gate_lateral);
        CHECK(c.quantity == RuleQuantity::lat_gap_m);
        CHECK(D(c.value) > 0.0);
    }
    // Lateral gap exactly 0 (rel_y 1.9 = 2 x 0.95 in binary too): not > 0, so the TTC decides:
    // gap (14.3 - 2.15) - 2.15 = 10, du = 10: |10/10| = 1 <= 2 -> unsafe.
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 10.0, 14.3, 1.9)), Branch::unsafe, RuleQuantity::ttc_s, 1.0, 2.0);
    // rel_x = 0 is not "ahead" (the reference's test is x_e > x_c): gap (0 - 2.15) - 2.15 = -4.3,
    // |-4.3 / 10| = 0.43 -> unsafe.
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 10.0, 0.0, 0.0)), Branch::unsafe, RuleQuantity::ttc_s, 0.43, 2.0);
}

TEST_CASE("cc_driver_check: TTC above, equal to and below the critical TTC", "[refmodels][cc_driver]") {
    const Params p = dyadic_params();
    // du = 20 - 10 = 10; gap = rel_x - 4.5.
    // gap 20.5: 2.05 > 2 -> safe, the large-TTC early end of the reference.
    check_rule(fsmh::cc_driver_check(p, dyadic_scene(20.0, 10.0, 25.0, 0.0)), Branch::safe, RuleQuantity::ttc_s, 2.05,
               2.0, 1U);
    // gap 20: exactly 2, not above -> unsafe.
    check_rule(fsmh::cc_driver_check(p, dyadic_scene(20.0, 10.0, 24.5, 0.0)), Branch::unsafe, RuleQuantity::ttc_s,
               2.0, 2.0);
    // gap 19.5: 1.95 -> unsafe.
    check_rule(fsmh::cc_driver_check(p, dyadic_scene(20.0, 10.0, 24.0, 0.0)), Branch::unsafe, RuleQuantity::ttc_s,
               1.95, 2.0);
    // The target faster (du = 10 - 20 = -10): the reference takes |gap/du|.
    // gap 15: 1.5 -> unsafe; gap 25: 2.5 -> safe (large TTC).
    check_rule(fsmh::cc_driver_check(p, dyadic_scene(10.0, 20.0, 19.5, 0.0)), Branch::unsafe, RuleQuantity::ttc_s,
               1.5, 2.0);
    check_rule(fsmh::cc_driver_check(p, dyadic_scene(10.0, 20.0, 29.5, 0.0)), Branch::safe, RuleQuantity::ttc_s, 2.5,
               2.0, 1U);
    // The critical TTC is the parameter: 1 s makes gap 15 / du 10 = 1.5 s large.
    Params q = p;
    q.cc_critical_ttc_s = R(1.0);
    check_rule(fsmh::cc_driver_check(q, dyadic_scene(20.0, 10.0, 19.5, 0.0)), Branch::safe, RuleQuantity::ttc_s, 1.5,
               1.0, 1U);
}

TEST_CASE("cc_driver_check: du = 0 gives inf (safe, large TTC) or, with gap 0, NaN (unsafe)", "[refmodels][cc_driver]") {
    const Params p = dyadic_params();
    // gap 10, du 0: numpy's 10/0 = inf > 2 -> safe with large_ttc.
    check_rule(fsmh::cc_driver_check(p, dyadic_scene(20.0, 20.0, 14.5, 0.0)), Branch::safe, RuleQuantity::ttc_s, kInfD,
               2.0, 1U);
    // gap 0.5 - 4.5 = -4 (footprints overlapping), du 0: -4/0 = -inf, |-inf| = inf -> safe.
    check_rule(fsmh::cc_driver_check(p, dyadic_scene(20.0, 20.0, 0.5, 0.0)), Branch::safe, RuleQuantity::ttc_s, kInfD,
               2.0, 1U);
    // gap 4.5 - 4.5 = 0 exactly, du 0: 0/0 = NaN, and NaN > 2 is false -> unsafe (NaN in the explanation).
    check_rule(fsmh::cc_driver_check(p, dyadic_scene(20.0, 20.0, 4.5, 0.0)), Branch::unsafe, RuleQuantity::ttc_s, kNaND,
               2.0);
}

TEST_CASE("cc_driver_check: the immediate risk rule", "[refmodels][cc_driver]") {
    Params p{};
    p.risk_rule = fsmh::RiskRule::immediate;
    // Every reported target is a risk, whatever the gaps (the reference's plain CC check):
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 10.0, 200.0, 0.0)), Branch::unsafe, RuleQuantity::none, 0.0, 0.0);
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 10.0, 14.3, 10.0)), Branch::unsafe, RuleQuantity::none, 0.0, 0.0);
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 10.0, -10.0, 0.0)), Branch::unsafe, RuleQuantity::none, 0.0, 0.0);
    check_rule(fsmh::cc_driver_check(p, scene(20.0, 20.0, 150.0, 0.0)), Branch::unsafe, RuleQuantity::none, 0.0, 0.0);
    // ... but no target is still no risk.
    check_rule(fsmh::cc_driver_check(p, without_target(scene(20.0, 10.0, 14.3, 0.0))), Branch::no_target,
               RuleQuantity::none, 0.0, 0.0);
}

// ================================================================= RSS ==

TEST_CASE("rss_longitudinal_safe_distance_m: hand-computed values", "[refmodels][rss]") {
    const Params p{};
    // d = v rho + a rho^2/2 + (v + rho a)^2/(2 b_min) - v_o^2/(2 b_o), rho 0.75, a 3, b 6, 6.
    // 20 vs 10: 20*0.75 + 3*0.5625/2 + 22.25^2/12 - 100/12 = 15 + 0.84375 + 41.2552083 - 8.3333333 = 48.765625
    CHECK(D(fsmh::rss_longitudinal_safe_distance_m(p, R(20.0), R(10.0))) == near(48.765625));
    // 30 vs 20: 22.5 + 0.84375 + 32.25^2/12 - 400/12 = 23.34375 + (1040.0625 - 400)/12 = 23.34375 + 53.3385417
    CHECK(D(fsmh::rss_longitudinal_safe_distance_m(p, R(30.0), R(20.0))) == near(23.34375 + 640.0625 / 12.0));
    // both at rest: 0 + 0.84375 + 2.25^2/12 = 0.84375 + 0.421875 = 1.265625
    CHECK(D(fsmh::rss_longitudinal_safe_distance_m(p, R(0.0), R(0.0))) == near(1.265625));
    // a faster other vehicle makes it negative: 10 vs 30: 7.5 + 0.84375 + 12.25^2/12 - 900/12
    //   = 8.34375 + 12.5052083 - 75 = -54.1510417
    CHECK(D(fsmh::rss_longitudinal_safe_distance_m(p, R(10.0), R(30.0))) == near(8.34375 + (150.0625 - 900.0) / 12.0));
    // rho = 0: 400/12 - 100/12 = 25
    Params q = p;
    q.rss_response_time_s = R(0.0);
    CHECK(D(fsmh::rss_longitudinal_safe_distance_m(q, R(20.0), R(10.0))) == near(25.0));
    // no acceleration during rho: 15 + 0 + 400/12 - 100/12 = 40
    Params r = p;
    r.rss_accel_max_mps2 = R(0.0);
    CHECK(D(fsmh::rss_longitudinal_safe_distance_m(r, R(20.0), R(10.0))) == near(40.0));
    // b_min 8, b_o 4: 15 + 0.84375 + 495.0625/16 - 100/8 = 15.84375 + 30.94140625 - 12.5 = 34.28515625
    Params s = p;
    s.rss_brake_min_mps2 = R(8.0);
    s.rss_lead_brake_max_mps2 = R(4.0);
    CHECK(D(fsmh::rss_longitudinal_safe_distance_m(s, R(20.0), R(10.0))) == near(34.28515625));
}

TEST_CASE("rss_lateral_safe_distance_m: hand-computed values", "[refmodels][rss]") {
    const Params p{};
    // d = mu + |(2 s + a rho) rho/2| + (s + a rho)^2/(2 a), mu 0.3, rho 0.75, a 1.
    // s = 0: 0.3 + 0.75*0.75/2 + 0.75^2/2 = 0.3 + 0.28125 + 0.28125 = 0.8625
    CHECK(D(fsmh::rss_lateral_safe_distance_m(p, R(0.0))) == near(0.8625));
    // s = 1: 0.3 + 2.75*0.375 + 1.75^2/2 = 0.3 + 1.03125 + 1.53125 = 2.8625
    CHECK(D(fsmh::rss_lateral_safe_distance_m(p, R(1.0))) == near(2.8625));
    // the magnitude of the lateral speed counts: s = -1 as s = 1
    CHECK(D(fsmh::rss_lateral_safe_distance_m(p, R(-1.0))) == near(2.8625));
    // s = 0.5: 0.3 + 1.75*0.375 + 1.25^2/2 = 0.3 + 0.65625 + 0.78125 = 1.7375
    CHECK(D(fsmh::rss_lateral_safe_distance_m(p, R(0.5))) == near(1.7375));
    // rho = 0, s = 1: 0.3 + 0 + 1/2 = 0.8
    Params q = p;
    q.rss_response_time_s = R(0.0);
    CHECK(D(fsmh::rss_lateral_safe_distance_m(q, R(1.0))) == near(0.8));
    // mu = 0, a = 2, s = 0: 0 + 1.5*0.375 + 1.5^2/4 = 0.5625 + 0.5625 = 1.125
    Params r = p;
    r.rss_lat_margin_m = R(0.0);
    r.rss_lat_accel_max_mps2 = R(2.0);
    CHECK(D(fsmh::rss_lateral_safe_distance_m(r, R(0.0))) == near(1.125));
}

TEST_CASE("rss_check: ego ahead, longitudinally safe, laterally clear, unsafe", "[refmodels][rss]") {
    const Params p{};
    check_rule(fsmh::rss_check(p, without_target(scene(20.0, 10.0, 34.3, 0.0))), Branch::no_target, RuleQuantity::none,
               0.0, 0.0);
    check_rule(fsmh::rss_check(p, scene(20.0, 10.0, -10.0, 0.0)), Branch::gate_ahead, RuleQuantity::none, 0.0, 0.0);
    // 20 vs 10, gap (60 - 2.15) - 2.15 = 55.7 >= d_long 48.765625 -> safe on the longitudinal distance.
    check_rule(fsmh::rss_check(p, scene(20.0, 10.0, 60.0, 0.0)), Branch::safe, RuleQuantity::gap_m, 55.7, 48.765625);
    // gap 30 < 48.765625 and lateral gap (0 - 0.95) - 0.95 = -1.9 < d_lat 0.8625 -> unsafe.
    check_rule(fsmh::rss_check(p, scene(20.0, 10.0, 34.3, 0.0)), Branch::unsafe, RuleQuantity::lat_gap_m, -1.9, 0.8625);
    // gap 30 but lateral gap (3 - 0.95) - 0.95 = 1.1 >= 0.8625 -> laterally clear.
    check_rule(fsmh::rss_check(p, scene(20.0, 10.0, 34.3, 3.0)), Branch::gate_lateral, RuleQuantity::lat_gap_m, 1.1,
               0.8625);
    // the same target moving towards the ego at 1 m/s: d_lat 2.8625 > 1.1 -> unsafe.
    check_rule(fsmh::rss_check(p, scene(20.0, 10.0, 34.3, 3.0, -1.0)), Branch::unsafe, RuleQuantity::lat_gap_m, 1.1,
               2.8625);
    // A much faster other vehicle: 10 vs 30, d_long = -54.1510417 < any gap -> safe even at gap 5.
    check_rule(fsmh::rss_check(p, scene(10.0, 30.0, 9.3, 0.0)), Branch::safe, RuleQuantity::gap_m, 5.0,
               8.34375 + (150.0625 - 900.0) / 12.0);
    // RSS has no risk rule: immediate changes nothing.
    Params q = p;
    q.risk_rule = fsmh::RiskRule::immediate;
    check_rule(fsmh::rss_check(q, scene(20.0, 10.0, 60.0, 0.0)), Branch::safe, RuleQuantity::gap_m, 55.7, 48.765625);
    check_rule(fsmh::rss_check(q, scene(20.0, 10.0, -10.0, 0.0)), Branch::gate_ahead, RuleQuantity::none, 0.0, 0.0);
}

TEST_CASE("rss_check: a gap equal to d_long and a lateral gap equal to d_lat are not below: safe",
          "[refmodels][rss]") {
    // Dyadic: b_min = b_o = 8, mu = 0.25, 4.5 x 2.0 m vehicles.
    // d_long(20, 10) = 15 + 0.84375 + 22.25^2/16 - 100/16 = 15.84375 + 30.94140625 - 6.25 = 40.53515625
    // d_lat(0) = 0.25 + 0.28125 + 0.28125 = 0.8125
    Params p = dyadic_params();
    p.rss_brake_min_mps2 = R(8.0);
    p.rss_lead_brake_max_mps2 = R(8.0);
    p.rss_lat_margin_m = R(0.25);
    CHECK(D(fsmh::rss_longitudinal_safe_distance_m(p, R(20.0), R(10.0))) == exactly(40.53515625));
    CHECK(D(fsmh::rss_lateral_safe_distance_m(p, R(0.0))) == exactly(0.8125));
    // gap 45.03515625 - 4.5 = 40.53515625 = d_long: not below -> safe.
    check_rule(fsmh::rss_check(p, dyadic_scene(20.0, 10.0, 45.03515625, 0.0)), Branch::safe, RuleQuantity::gap_m,
               40.53515625, 40.53515625);
    // gap 40.5 < d_long; lateral gap 2.8125 - 2 = 0.8125 = d_lat: not below -> laterally clear.
    check_rule(fsmh::rss_check(p, dyadic_scene(20.0, 10.0, 45.0, 2.8125)), Branch::gate_lateral,
               RuleQuantity::lat_gap_m, 0.8125, 0.8125);
    // lateral gap 0.75 < 0.8125 -> unsafe.
    check_rule(fsmh::rss_check(p, dyadic_scene(20.0, 10.0, 45.0, 2.75)), Branch::unsafe, RuleQuantity::lat_gap_m, 0.75,
               0.8125);
}

TEST_CASE("rss_check: an undefined d_long (inf - inf) is no proof of safety: the lateral test decides",
          "[refmodels][rss]") {
    // b_min = b_o = the smallest positive value (valid: the range is (0, 20]): 22.25^2/(2 b) and
    // 10^2/(2 b) both overflow to inf, and d_long = inf - inf = NaN. A gap is not "not below" an
    // undefined distance: 20 vs 10 m/s with a 5.7 m gap in the ego lane must stay unsafe.
    Params p{};
    p.rss_brake_min_mps2 = std::numeric_limits<real_t>::denorm_min();
    p.rss_lead_brake_max_mps2 = std::numeric_limits<real_t>::denorm_min();
    REQUIRE(fsmh::validate(p).status == fsmh::Status::ok);
    CHECK(std::isnan(D(fsmh::rss_longitudinal_safe_distance_m(p, R(20.0), R(10.0)))));
    // gap (10 - 2.15) - 2.15 = 5.7, lateral gap -1.9 < d_lat 0.8625 -> unsafe.
    check_rule(fsmh::rss_check(p, scene(20.0, 10.0, 10.0, 0.0)), Branch::unsafe, RuleQuantity::lat_gap_m, -1.9,
               0.8625);
    // laterally clear (lateral gap 1.1 >= 0.8625): gate_lateral, as for any gap below d_long.
    check_rule(fsmh::rss_check(p, scene(20.0, 10.0, 10.0, 3.0)), Branch::gate_lateral, RuleQuantity::lat_gap_m, 1.1,
               0.8625);
    // Only the ego's limit tiny: d_long = +inf, every gap is below it (unsafe in the lane); only the
    // other's: d_long = -inf, every gap is safe.
    Params q{};
    q.rss_brake_min_mps2 = std::numeric_limits<real_t>::denorm_min();
    check_rule(fsmh::rss_check(q, scene(20.0, 10.0, 10.0, 0.0)), Branch::unsafe, RuleQuantity::lat_gap_m, -1.9,
               0.8625);
    Params r{};
    r.rss_lead_brake_max_mps2 = std::numeric_limits<real_t>::denorm_min();
    check_rule(fsmh::rss_check(r, scene(20.0, 10.0, 10.0, 0.0)), Branch::safe, RuleQuantity::gap_m, 5.7, -kInfD);
}

// ============================================================== Reg157 ==

TEST_CASE("reg157_check: no target, ego ahead, the 0.5 m lateral gate", "[refmodels][reg157]") {
    const Params p{};
    check_rule(fsmh::reg157_check(p, without_target(scene(30.0, 18.0, 16.3, 0.0))), Branch::no_target,
               RuleQuantity::none, 0.0, 0.0);
    check_rule(fsmh::reg157_check(p, scene(30.0, 18.0, -10.0, 0.0)), Branch::gate_ahead, RuleQuantity::none, 0.0, 0.0);
    // lateral gap (2.5 - 0.95) - 0.95 = 0.6 > 0.5 -> not yet a cut-in.
    check_rule(fsmh::reg157_check(p, scene(30.0, 18.0, 16.3, 2.5)), Branch::gate_lateral, RuleQuantity::lat_gap_m, 0.6,
               0.5);
    // Dyadic widths: lateral gap 2.5 - 2 = 0.5 exactly, not above 0.5 -> the TTC decides:
    // du = 12, threshold 12/12 + 0.35 + 0.1 = 1.45; gap 16.5 - 4.5 = 12: |12/12| = 1 -> unsafe.
    const Params d = dyadic_params();
    check_rule(fsmh::reg157_check(d, dyadic_scene(30.0, 18.0, 16.5, 2.5)), Branch::unsafe, RuleQuantity::ttc_s, 1.0,
               1.45);
    // A positive lateral gap below 0.5 (0.25) is already a cut-in for Reg157 (CC would still wait).
    check_rule(fsmh::reg157_check(d, dyadic_scene(30.0, 18.0, 16.5, 2.25)), Branch::unsafe, RuleQuantity::ttc_s, 1.0,
               1.45);
    check_rule(fsmh::cc_driver_check(d, dyadic_scene(30.0, 18.0, 16.5, 2.25)), Branch::gate_lateral,
               RuleQuantity::lat_gap_m, 0.25, 0.0);
}

TEST_CASE("reg157_check: TTC against du/(2 b) + reaction + margin", "[refmodels][reg157]") {
    const Params p{};
    // 30 vs 18, gap (28.3 - 2.15) - 2.15 = 24: |24/12| = 2 > 1.45 -> safe.
    check_rule(fsmh::reg157_check(p, scene(30.0, 18.0, 28.3, 0.0)), Branch::safe, RuleQuantity::ttc_s, 2.0, 1.45);
    // 20 vs 10, gap 10: 1 s; threshold 10/12 + 0.45 = 1.2833333 -> unsafe.
    check_rule(fsmh::reg157_check(p, scene(20.0, 10.0, 14.3, 0.0)), Branch::unsafe, RuleQuantity::ttc_s, 1.0,
               10.0 / 12.0 + 0.45);
    // The target faster: du = 10 - 22 = -12, threshold -1 + 0.45 = -0.55; gap (5.3 - 4.3) = 1:
    // |1/-12| = 0.0833 > -0.55 -> safe (faster by more than 12 x 0.45 = 5.4 m/s: never a risk).
    check_rule(fsmh::reg157_check(p, scene(10.0, 22.0, 5.3, 0.0)), Branch::safe, RuleQuantity::ttc_s, 1.0 / 12.0,
               -0.55);
    // Only 1 m/s faster: threshold -1/12 + 0.45 = 0.3666667; gap (4.5 - 2.15) - 2.15 = 0.2:
    // |0.2/-1| = 0.2 -> unsafe.
    check_rule(fsmh::reg157_check(p, scene(10.0, 11.0, 4.5, 0.0)), Branch::unsafe, RuleQuantity::ttc_s, 0.2,
               -1.0 / 12.0 + 0.45);
    // du = 0, gap 10: inf > 0.45 -> safe (Reg157 has no large-TTC flag).
    check_rule(fsmh::reg157_check(p, scene(20.0, 20.0, 14.3, 0.0)), Branch::safe, RuleQuantity::ttc_s, kInfD, 0.45);
    // du = 0, gap 0 (dyadic): NaN is not > 0.45 -> unsafe.
    const Params d = dyadic_params();
    check_rule(fsmh::reg157_check(d, dyadic_scene(20.0, 20.0, 4.5, 0.0)), Branch::unsafe, RuleQuantity::ttc_s, kNaND,
               0.45);
}

TEST_CASE("reg157_check: a TTC equal to the threshold is not above it: unsafe", "[refmodels][reg157]") {
    // Dyadic: reaction 0.25 s, margin 0.25 s, so du = 12 gives (12/12 + 0.25) + 0.25 = 1.5 exactly.
    Params p = dyadic_params();
    p.reg157_reaction_time_s = R(0.25);
    p.reg157_ttc_margin_s = R(0.25);
    // gap 22.5 - 4.5 = 18: 18/12 = 1.5 = threshold -> unsafe.
    check_rule(fsmh::reg157_check(p, dyadic_scene(30.0, 18.0, 22.5, 0.0)), Branch::unsafe, RuleQuantity::ttc_s, 1.5,
               1.5);
    // gap 18.5: 1.5416667 -> safe; gap 17.5: 1.4583333 -> unsafe.
    check_rule(fsmh::reg157_check(p, dyadic_scene(30.0, 18.0, 23.0, 0.0)), Branch::safe, RuleQuantity::ttc_s,
               18.5 / 12.0, 1.5);
    check_rule(fsmh::reg157_check(p, dyadic_scene(30.0, 18.0, 22.0, 0.0)), Branch::unsafe, RuleQuantity::ttc_s,
               17.5 / 12.0, 1.5);
    // The deceleration is the parameter: b = 3 -> threshold 12/6 + 0.5 = 2.5 -> gap 18 (1.5 s) unsafe,
    // gap 31.5 (rel_x 36, 2.625 s) safe.
    p.reg157_decel_mps2 = R(3.0);
    check_rule(fsmh::reg157_check(p, dyadic_scene(30.0, 18.0, 36.0, 0.0)), Branch::safe, RuleQuantity::ttc_s, 2.625,
               2.5);
}

TEST_CASE("reg157_check: the immediate risk rule", "[refmodels][reg157]") {
    Params p{};
    p.risk_rule = fsmh::RiskRule::immediate;
    check_rule(fsmh::reg157_check(p, scene(30.0, 18.0, 200.0, 0.0)), Branch::unsafe, RuleQuantity::none, 0.0, 0.0);
    check_rule(fsmh::reg157_check(p, scene(30.0, 18.0, 16.3, 10.0)), Branch::unsafe, RuleQuantity::none, 0.0, 0.0);
    check_rule(fsmh::reg157_check(p, scene(30.0, 18.0, -10.0, 0.0)), Branch::unsafe, RuleQuantity::none, 0.0, 0.0);
    check_rule(fsmh::reg157_check(p, without_target(scene(30.0, 18.0, 16.3, 0.0))), Branch::no_target,
               RuleQuantity::none, 0.0, 0.0);
}

// ============================================================ timelines ==

namespace {

#if defined(FSMH_SCALAR_FLOAT)
constexpr double kAxTol = 2e-5;  // a few float ulps of 7.6, accumulated over the ramp
#else
constexpr double kAxTol = 1e-12;
#endif

enum class Ref { cc_driver, rss, reg157 };

const char* ref_name(Ref m) {
    switch (m) {
        case Ref::cc_driver: return "cc_driver";
        case Ref::rss: return "rss";
        default: break;
    }
    return "reg157";
}

/// One of the three controllers, stepped through its own namespace.
struct RefRunner {
    explicit RefRunner(Ref m) : model(m) { reset(); }
    void reset() {
        fsmh::cc_driver::reset(cc);
        fsmh::rss::reset(rss);
        fsmh::reg157::reset(reg);
    }
    Command step(const fsmh::Setup& s, const Perception& in) {
        switch (model) {
            case Ref::cc_driver: return fsmh::cc_driver::step(s, in, cc);
            case Ref::rss: return fsmh::rss::step(s, in, rss);
            default: break;
        }
        return fsmh::reg157::step(s, in, reg);
    }
    std::int32_t unsafe_ticks() const {
        switch (model) {
            case Ref::cc_driver: return cc.unsafe_ticks;
            case Ref::rss: return rss.unsafe_ticks;
            default: break;
        }
        return reg.unsafe_ticks;
    }
    Ref model;
    fsmh::cc_driver::State cc{};
    fsmh::rss::State rss{};
    fsmh::reg157::State reg{};
};

fsmh::Setup prepared(const Params& p) {
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(p, s).status == fsmh::Status::ok);
    return s;
}

// Unsafe for each model, constant (open loop), hand-checked:
//   CC / Reg157: 20 vs 10 m/s, gap (14.3 - 2.15) - 2.15 = 10, lateral gap -1.9: TTC 1 s <= 2 (CC),
//                <= 10/12 + 0.35 + 0.1 = 1.2833 (Reg157)
//   RSS:         20 vs 10, gap 30 < d_long 48.765625, lateral gap -1.9 < d_lat 0.8625
Perception unsafe_for(Ref m) { return (m == Ref::rss) ? scene(20.0, 10.0, 34.3, 0.0) : scene(20.0, 10.0, 14.3, 0.0); }
// Safe for each: the ego 10 m ahead of the target's centre.
Perception safe_scene() { return scene(20.0, 10.0, -10.0, 0.0); }

const char* phase_str(Phase p) { return fsmh::phase_name(p); }

/// The explanation's fixed parts for these models: no fuzzy metric, no lateral part.
void check_common(const Command& c) {
    CHECK(c.faults == 0U);
    CHECK(D(c.ay_mps2) == exactly(0.0));
    CHECK(c.why.pfs.branch == Branch::not_evaluated);
    CHECK(c.why.cfs.branch == Branch::not_evaluated);
    CHECK(c.why.pfs_lc.branch == Branch::not_evaluated);
    CHECK(c.why.cfs_lc.branch == Branch::not_evaluated);
    CHECK(c.why.escape_sign == 0);
    CHECK(c.why.escape_blocked == 0U);
}

/// Steps one perception and checks each tick's phase, a_x and delay fields: `delay` perceiving
/// ticks with a_x = delay_ax and ticks_left = delay - k, then braking with the listed a_x, then
/// `hold` more ticks at the last of them (the cap, or Reg157's constant deceleration).
void check_timeline(Ref m, const fsmh::Setup& s, const Perception& in, int delay, double delay_ax,
                    const std::vector<double>& braking_ax, double demand, int hold = 0) {
    RefRunner r(m);
    const int ticks = delay + static_cast<int>(braking_ax.size()) + hold;
    for (int k = 0; k < ticks; ++k) {
        const Command c = r.step(s, in);
        INFO(ref_name(m) << " tick " << k << ": phase " << phase_str(c.phase) << " ax " << D(c.ax_mps2)
                         << " ticks_left " << c.why.ticks_left);
        check_common(c);
        CHECK(c.why.rule.branch == Branch::unsafe);
        CHECK(c.why.reacted == 1U);
        CHECK(D(c.why.brake_demand_mps2) == near(demand));
        if (k < delay) {
            CHECK(c.phase == Phase::perceiving);
            CHECK(c.why.ticks_left == delay - k);
            CHECK(D(c.ax_mps2) == Approx(delay_ax).margin(kAxTol));
        } else {
            const auto b = static_cast<std::size_t>(k - delay);
            const double expected = braking_ax[(b < braking_ax.size()) ? b : braking_ax.size() - 1U];
            CHECK(c.phase == Phase::braking);
            CHECK(c.why.ticks_left == 0);
            CHECK(D(c.ax_mps2) == Approx(expected).margin(kAxTol));
        }
    }
}

}  // namespace

TEST_CASE("CC driver at 10 Hz (jrc): 8 ticks at -0.4, then 1.665, 2.93, ... up to 0.774 g", "[refmodels][timeline]") {
    const fsmh::Setup s = prepared(fsmh::params_jrc());
    // JRC counting: 0.75 - 7*0.1 = 0.05 > 0 -> an 8th delayed tick.
    REQUIRE(s.cc_delay_ticks == 8);
    // After the delay the deceleration rises by 12.65*0.1 = 1.265 per tick from the release 0.4:
    // 1.665, 2.93, 4.195, 5.46, 6.725, then 7.99 > cap -> 7.59294.
    check_timeline(Ref::cc_driver, s, unsafe_for(Ref::cc_driver), 8, -0.4,
                   {-1.665, -2.93, -4.195, -5.46, -6.725, -kCap}, kCap, 5);
    // The explanation of a perceiving tick: TTC 1 s against 2 s.
    RefRunner r(Ref::cc_driver);
    const Command c = r.step(s, unsafe_for(Ref::cc_driver));
    check_rule(c.why.rule, Branch::unsafe, RuleQuantity::ttc_s, 1.0, 2.0);
    CHECK(c.why.overlap == 0U);
}

TEST_CASE("RSS at 10 Hz (jrc): 8 ticks at 0, then 1.265, 2.53, ... up to 0.774 g", "[refmodels][timeline]") {
    const fsmh::Setup s = prepared(fsmh::params_jrc());
    REQUIRE(s.rss_delay_ticks == 8);
    // From 0 by 1.265: 1.265, 2.53, 3.795, 5.06, 6.325, 7.59, then 8.855 > cap -> 7.59294.
    check_timeline(Ref::rss, s, unsafe_for(Ref::rss), 8, 0.0, {-1.265, -2.53, -3.795, -5.06, -6.325, -7.59, -kCap},
                   kCap, 5);
    RefRunner r(Ref::rss);
    check_rule(r.step(s, unsafe_for(Ref::rss)).why.rule, Branch::unsafe, RuleQuantity::lat_gap_m, -1.9, 0.8625);
}

TEST_CASE("Reg157 at 10 Hz (jrc): 4 ticks at 0, then -6 at once", "[refmodels][timeline]") {
    const fsmh::Setup s = prepared(fsmh::params_jrc());
    // JRC counting: 0.35 - 3*0.1 = 0.05 > 0 -> a 4th delayed tick (the exact count ceil(3.5) is 4 too).
    REQUIRE(s.reg157_delay_ticks == 4);
    check_timeline(Ref::reg157, s, unsafe_for(Ref::reg157), 4, 0.0, {-6.0}, 6.0, 10);
    RefRunner r(Ref::reg157);
    check_rule(r.step(s, unsafe_for(Ref::reg157)).why.rule, Branch::unsafe, RuleQuantity::ttc_s, 1.0,
               10.0 / 12.0 + 0.45);
}

TEST_CASE("100 Hz with exact counting: 75 (CC, RSS) and 35 (Reg157) delayed ticks", "[refmodels][timeline]") {
    Params p{};  // exact counting
    p.dt_s = R(0.01);
    const fsmh::Setup s = prepared(p);
    // 0.75/0.01 = 75, 0.35/0.01 = 35 (representation error ignored); rise 12.65*0.01 = 0.1265 per tick.
    REQUIRE(s.cc_delay_ticks == 75);
    REQUIRE(s.rss_delay_ticks == 75);
    REQUIRE(s.reg157_delay_ticks == 35);
    CHECK(D(s.decel_rise_per_tick_mps2) == near(0.1265));
    check_timeline(Ref::cc_driver, s, unsafe_for(Ref::cc_driver), 75, -0.4, {-0.5265, -0.653, -0.7795}, kCap);
    check_timeline(Ref::rss, s, unsafe_for(Ref::rss), 75, 0.0, {-0.1265, -0.253, -0.3795}, kCap);
    check_timeline(Ref::reg157, s, unsafe_for(Ref::reg157), 35, 0.0, {-6.0}, 6.0, 10);
    // Exact counting at 10 Hz gives the same 8, 8 and 4 as the JRC counting.
    const fsmh::Setup s10 = prepared(Params{});
    CHECK(s10.cc_delay_ticks == 8);
    CHECK(s10.rss_delay_ticks == 8);
    CHECK(s10.reg157_delay_ticks == 4);
}

TEST_CASE("The delay counts unsafe ticks only: a safe tick neither counts nor resets", "[refmodels][timeline]") {
    const fsmh::Setup s = prepared(fsmh::params_jrc());
    struct Case {
        Ref model;
        int before;       // unsafe ticks before the safe ones
        int after;        // unsafe ticks after them, still in the delay
        double delay_ax;  // a_x on a delayed tick
        double first_ax;  // a_x on the first braking tick
    };
    // CC: 4 + 4 = 8 delayed ticks, then 0.4 + 1.265; RSS: then 1.265; Reg157: 2 + 2 = 4, then 6.
    const Case cases[] = {{Ref::cc_driver, 4, 4, -0.4, -1.665}, {Ref::rss, 4, 4, 0.0, -1.265},
                          {Ref::reg157, 2, 2, 0.0, -6.0}};
    for (const Case& cs : cases) {
        for (const int safe_ticks : {1, 30}) {
            INFO(ref_name(cs.model) << " with " << safe_ticks << " safe ticks inside the delay");
            const int delay = cs.before + cs.after;
            RefRunner r(cs.model);
            for (int k = 0; k < cs.before; ++k) {
                const Command c = r.step(s, unsafe_for(cs.model));
                CHECK(c.phase == Phase::perceiving);
                CHECK(c.why.ticks_left == delay - k);
            }
            for (int k = 0; k < safe_ticks; ++k) {
                const Command c = r.step(s, safe_scene());
                check_common(c);
                CHECK(c.phase == Phase::nominal);
                CHECK(D(c.ax_mps2) == exactly(0.0));       // the reference holds the speed
                CHECK(c.why.ticks_left == 0);
                CHECK(c.why.reacted == 1U);       // the risk was perceived before
                check_rule(c.why.rule, Branch::gate_ahead, RuleQuantity::none, 0.0, 0.0);
                CHECK(r.unsafe_ticks() == cs.before);  // not counted, not reset
            }
            for (int k = 0; k < cs.after; ++k) {
                const Command c = r.step(s, unsafe_for(cs.model));
                CHECK(c.phase == Phase::perceiving);
                CHECK(c.why.ticks_left == cs.after - k);
                CHECK(D(c.ax_mps2) == Approx(cs.delay_ax).margin(kAxTol));
            }
            const Command c = r.step(s, unsafe_for(cs.model));
            CHECK(c.phase == Phase::braking);
            CHECK(D(c.ax_mps2) == Approx(cs.first_ax).margin(kAxTol));
        }
    }
}

TEST_CASE("Safe ticks after the reaction: nominal and a_x = 0; the deceleration resumes where it was",
          "[refmodels][timeline]") {
    const fsmh::Setup s = prepared(fsmh::params_jrc());
    struct Case {
        Ref model;
        int unsafe_ticks;  // delay + braking ticks before the safe ones
        double last_ax;    // a_x of the last of them
        double resumed_ax; // a_x of the next unsafe tick (no new delay)
    };
    // CC: 8 + 3 braking ticks -> 4.195, then +1.265 = 5.46. RSS: 8 + 3 -> 3.795, then 5.06.
    // Reg157: 4 + 1 -> 6, then 6 again.
    const Case cases[] = {{Ref::cc_driver, 11, -4.195, -5.46}, {Ref::rss, 11, -3.795, -5.06},
                          {Ref::reg157, 5, -6.0, -6.0}};
    for (const Case& cs : cases) {
        INFO(ref_name(cs.model));
        RefRunner r(cs.model);
        Command c{};
        for (int k = 0; k < cs.unsafe_ticks; ++k) {
            c = r.step(s, unsafe_for(cs.model));
        }
        CHECK(c.phase == Phase::braking);
        CHECK(D(c.ax_mps2) == Approx(cs.last_ax).margin(kAxTol));
        for (int k = 0; k < 3; ++k) {
            c = r.step(s, safe_scene());
            check_common(c);
            CHECK(c.phase == Phase::nominal);
            CHECK(D(c.ax_mps2) == exactly(0.0));
            CHECK(c.why.ticks_left == 0);
            CHECK(c.why.reacted == 1U);
        }
        // no target is safe as well
        c = r.step(s, without_target(unsafe_for(cs.model)));
        CHECK(c.phase == Phase::nominal);
        CHECK(c.why.rule.branch == Branch::no_target);
        CHECK(c.why.reacted == 1U);
        c = r.step(s, unsafe_for(cs.model));
        CHECK(c.phase == Phase::braking);
        CHECK(c.why.ticks_left == 0);
        CHECK(D(c.ax_mps2) == Approx(cs.resumed_ax).margin(kAxTol));
    }
}

TEST_CASE("Before any risk: nominal, a_x = 0, not reacted, state untouched; reset restarts the delay",
          "[refmodels][timeline]") {
    const fsmh::Setup s = prepared(fsmh::params_jrc());
    for (const Ref m : {Ref::cc_driver, Ref::rss, Ref::reg157}) {
        INFO(ref_name(m));
        RefRunner r(m);
        for (const Perception& in : {safe_scene(), without_target(safe_scene()), scene(20.0, 20.0, 150.0, 0.0)}) {
            const Command c = r.step(s, in);
            check_common(c);
            CHECK(c.phase == Phase::nominal);
            CHECK(D(c.ax_mps2) == exactly(0.0));
            CHECK(c.why.reacted == 0U);
            CHECK(c.why.ticks_left == 0);
            CHECK(r.unsafe_ticks() == 0);
        }
        for (int k = 0; k < 12; ++k) {
            (void)r.step(s, unsafe_for(m));
        }
        r.reset();
        const Command c = r.step(s, unsafe_for(m));
        CHECK(c.phase == Phase::perceiving);
        CHECK(c.why.ticks_left == ((m == Ref::reg157) ? 4 : 8));
    }
    // A lead at the ego's speed 150 m ahead: CC's TTC is inf (large), RSS's gap 145.7 >= d_long.
    // d_long(20, 20) = 15 + 0.84375 + 495.0625/12 - 400/12 = 15.84375 + 7.921875 = 23.765625
    const Perception far = scene(20.0, 20.0, 150.0, 0.0);
    RefRunner cc(Ref::cc_driver);
    check_rule(cc.step(s, far).why.rule, Branch::safe, RuleQuantity::ttc_s, kInfD, 2.0, 1U);
    RefRunner rss(Ref::rss);
    check_rule(rss.step(s, far).why.rule, Branch::safe, RuleQuantity::gap_m, 145.7, 23.765625);
}

TEST_CASE("The immediate risk rule: CC and Reg157 react from the first tick, RSS is unchanged",
          "[refmodels][timeline]") {
    Params p = fsmh::params_jrc();
    p.risk_rule = fsmh::RiskRule::immediate;
    const fsmh::Setup s = prepared(p);
    // A lead 200 m ahead at the same speed (the car-following start): safe for the cut-in rules, a risk now.
    const Perception far = scene(25.0, 25.0, 200.0, 0.0);
    check_timeline(Ref::cc_driver, s, far, 8, -0.4, {-1.665, -2.93, -4.195, -5.46, -6.725, -kCap}, kCap, 3);
    check_timeline(Ref::reg157, s, far, 4, 0.0, {-6.0}, 6.0, 3);
    RefRunner r(Ref::rss);
    const Command c = r.step(s, far);
    CHECK(c.phase == Phase::nominal);
    CHECK(c.why.rule.branch == Branch::safe);
}

TEST_CASE("The models' parameters reach the command", "[refmodels][timeline]") {
    {
        // CC release 1.0: a_x -1 during the delay, then 1 + 1.265 = 2.265.
        Params p = fsmh::params_jrc();
        p.cc_release_decel_mps2 = R(1.0);
        check_timeline(Ref::cc_driver, prepared(p), unsafe_for(Ref::cc_driver), 8, -1.0, {-2.265, -3.53}, kCap);
    }
    {
        // RSS capped at 5: 1.265, 2.53, 3.795, then 5.06 > 5 -> 5; demand = the cap.
        Params p = fsmh::params_jrc();
        p.decel_cap_mps2 = R(5.0);
        check_timeline(Ref::rss, prepared(p), unsafe_for(Ref::rss), 8, 0.0, {-1.265, -2.53, -3.795, -5.0}, 5.0, 3);
    }
    {
        // RSS response time 0: no delayed tick, braking on the first unsafe tick. d_long(20, 10)
        // = 400/12 - 100/12 = 25 now, so a gap of (24.3 - 2.15) - 2.15 = 20 is unsafe.
        Params p = fsmh::params_jrc();
        p.rss_response_time_s = R(0.0);
        const fsmh::Setup s = prepared(p);
        CHECK(s.rss_delay_ticks == 0);
        check_timeline(Ref::rss, s, scene(20.0, 10.0, 24.3, 0.0), 0, 0.0, {-1.265, -2.53}, kCap);
        RefRunner r(Ref::rss);
        // d_lat with rho = 0 and a still target: mu + |0| + 0^2/2 = 0.3
        check_rule(r.step(s, scene(20.0, 10.0, 24.3, 0.0)).why.rule, Branch::unsafe, RuleQuantity::lat_gap_m, -1.9,
                   0.3);
    }
    {
        // Reg157 at 4 m/s^2 after 1.0 s, exact counting: 1.0/0.1 = 10 delayed ticks.
        Params p{};
        p.reg157_decel_mps2 = R(4.0);
        p.reg157_reaction_time_s = R(1.0);
        const fsmh::Setup s = prepared(p);
        CHECK(s.reg157_delay_ticks == 10);
        // threshold 10/8 + 1.0 + 0.1 = 2.35 > 1 s: still unsafe
        check_timeline(Ref::reg157, s, unsafe_for(Ref::reg157), 10, 0.0, {-4.0}, 4.0, 3);
    }
}

TEST_CASE("Overlapping footprints set the overlap flag; the checks run through them", "[refmodels][timeline]") {
    const fsmh::Setup s = prepared(fsmh::params_jrc());
    // rel_x 2: gap (2 - 2.15) - 2.15 = -2.3, lateral gap -1.9: overlap. CC: |-2.3/10| = 0.23 -> unsafe.
    const Perception in = scene(20.0, 10.0, 2.0, 0.0);
    for (const Ref m : {Ref::cc_driver, Ref::rss, Ref::reg157}) {
        INFO(ref_name(m));
        RefRunner r(m);
        const Command c = r.step(s, in);
        CHECK(c.why.overlap == 1U);
        CHECK(c.phase == Phase::perceiving);
    }
    RefRunner cc(Ref::cc_driver);
    check_rule(cc.step(s, in).why.rule, Branch::unsafe, RuleQuantity::ttc_s, 0.23, 2.0);
    // Laterally clear (rel_y 3): no overlap.
    RefRunner rss(Ref::rss);
    CHECK(rss.step(s, scene(20.0, 10.0, 2.0, 3.0)).why.overlap == 0U);
}
