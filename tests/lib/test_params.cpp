// Unit tests of parameter validation and preparation (lib/include/fsmh/params.hpp).
//
// The range table below is transcribed from the table in params.hpp (the
// documented contract), not from params.cpp. Every bound of every field is
// probed just inside and just outside (std::nextafter, so "just" means one
// representable step of real_t); NaN and +-inf are rejected; the returned
// `field` must name exactly the probed field.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "fsmh/controllers.hpp"
#include "fsmh/kinematics.hpp"
#include "fsmh/params.hpp"

using fsmh::DelayCounting;
using fsmh::Params;
using fsmh::R;
using fsmh::real_t;
using fsmh::Status;
using fsmh::ValidationResult;

namespace {

#if defined(FSMH_SCALAR_FLOAT)
constexpr double kRel = 1e-6;
#else
constexpr double kRel = 1e-13;
#endif

double D(real_t v) { return static_cast<double>(v); }
Approx near(double expected) { return Approx(expected).epsilon(kRel).margin(1e-12); }

const char* status_name(Status s) {
    switch (s) {
        case Status::ok: return "ok";
        case Status::out_of_range: return "out_of_range";
        case Status::inconsistent: return "inconsistent";
        case Status::too_many_ticks: return "too_many_ticks";
        default: break;
    }
    return "?";
}

void check_result(const ValidationResult& r, Status status, const char* field) {
    INFO("got status " << status_name(r.status) << " field '" << (r.field != nullptr ? r.field : "(null)") << "'");
    CHECK(std::string(status_name(r.status)) == status_name(status));
    REQUIRE(r.field != nullptr);
    CHECK(std::string(r.field) == std::string(field));
    CHECK(std::strcmp(r.field, field) == 0);
}

void check_ok(const Params& p) { check_result(fsmh::validate(p), Status::ok, ""); }

real_t up(real_t v) { return std::nextafter(v, std::numeric_limits<real_t>::infinity()); }
real_t down(real_t v) { return std::nextafter(v, -std::numeric_limits<real_t>::infinity()); }

// One row of the params.hpp table.
struct Bound {
    const char* name;
    real_t Params::*field;
    double lo;
    double hi;
    bool lo_inclusive;
    bool hi_inclusive;
};

// | field | range | (params.hpp)
const Bound kBounds[] = {
    {"dt_s", &Params::dt_s, 1e-4, 1.0, true, true},                                      // [1e-4, 1]
    {"tau_s", &Params::tau_s, 0.0, 10.0, true, true},                                    // [0, 10]
    {"tau_check_lane_s", &Params::tau_check_lane_s, 0.0, 10.0, true, true},              // [0, 10]
    {"d_margin_m", &Params::d_margin_m, 0.0, 50.0, true, true},                          // [0, 50]
    {"pfs_gap_margin_m", &Params::pfs_gap_margin_m, 0.0, 50.0, true, true},              // [0, 50]
    {"b_comf_mps2", &Params::b_comf_mps2, 0.0, 20.0, false, false},                      // (0, 20)
    {"b_max_mps2", &Params::b_max_mps2, 0.0, 20.0, false, true},                         // (0, 20]
    {"b_lead_max_mps2", &Params::b_lead_max_mps2, 0.0, 20.0, false, true},               // (0, 20]
    {"fsm_demand_b_max_mps2", &Params::fsm_demand_b_max_mps2, 0.0, 20.0, false, true},   // (0, 20]
    {"decel_rise_limit_mps3", &Params::decel_rise_limit_mps3, 0.0, 1000.0, false, true}, // (0, 1000]
    {"decel_cap_mps2", &Params::decel_cap_mps2, 0.0, 20.0, false, true},                 // (0, 20]
    {"a_y_comf_mps2", &Params::a_y_comf_mps2, 0.0, 20.0, false, false},                  // (0, 20)
    {"a_y_evasive_mps2", &Params::a_y_evasive_mps2, 0.0, 20.0, false, true},             // (0, 20]
    {"lat_jerk_mps3", &Params::lat_jerk_mps3, 0.0, 1000.0, false, true},                 // (0, 1000]
    {"lane_width_m", &Params::lane_width_m, 0.0, 10.0, false, true},                     // (0, 10]
    {"lat_clearance_m", &Params::lat_clearance_m, 0.0, 10.0, false, true},               // (0, 10]
    {"lat_stop_speed_mps", &Params::lat_stop_speed_mps, 0.0, 1.0, false, true},          // (0, 1]
    {"ego_length_m", &Params::ego_length_m, 0.0, 30.0, false, true},                     // (0, 30]
    {"ego_width_m", &Params::ego_width_m, 0.0, 5.0, false, true},                        // (0, 5]
    {"gate_time_margin_s", &Params::gate_time_margin_s, 0.0, 10.0, true, true},          // [0, 10]
    {"failsafe_decel_mps2", &Params::failsafe_decel_mps2, 0.0, 20.0, true, true},        // [0, 20]
    // the regulation's other reference models
    {"cc_reaction_time_s", &Params::cc_reaction_time_s, 0.0, 10.0, true, true},          // [0, 10]
    {"cc_release_decel_mps2", &Params::cc_release_decel_mps2, 0.0, 20.0, true, true},    // [0, 20]
    {"cc_critical_ttc_s", &Params::cc_critical_ttc_s, 0.0, 100.0, false, true},          // (0, 100]
    {"rss_response_time_s", &Params::rss_response_time_s, 0.0, 10.0, true, true},        // [0, 10]
    {"rss_accel_max_mps2", &Params::rss_accel_max_mps2, 0.0, 20.0, true, true},          // [0, 20]
    {"rss_brake_min_mps2", &Params::rss_brake_min_mps2, 0.0, 20.0, false, true},         // (0, 20]
    {"rss_lead_brake_max_mps2", &Params::rss_lead_brake_max_mps2, 0.0, 20.0, false, true},  // (0, 20]
    {"rss_lat_accel_max_mps2", &Params::rss_lat_accel_max_mps2, 0.0, 20.0, false, true}, // (0, 20]
    {"rss_lat_margin_m", &Params::rss_lat_margin_m, 0.0, 10.0, true, true},              // [0, 10]
    {"reg157_reaction_time_s", &Params::reg157_reaction_time_s, 0.0, 10.0, true, true},  // [0, 10]
    {"reg157_decel_mps2", &Params::reg157_decel_mps2, 0.0, 20.0, false, true},           // (0, 20]
    {"reg157_lat_safe_dist_m", &Params::reg157_lat_safe_dist_m, 0.0, 10.0, true, true},  // [0, 10]
    {"reg157_ttc_margin_s", &Params::reg157_ttc_margin_s, 0.0, 10.0, true, true},        // [0, 10]
};

// Defaults with the partners of a cross-field rule moved out of the way, so that a
// field can travel over its whole documented range without tripping another rule.
Params base_for(const std::string& name) {
    Params p{};
    if (name == "b_comf_mps2") {
        p.b_max_mps2 = R(20.0);             // b_comf < b_max must hold up to b_comf -> 20
        p.fsm_demand_b_max_mps2 = R(20.0);  // b_comf < fsm_demand_b_max likewise
    } else if (name == "a_y_comf_mps2") {
        p.a_y_evasive_mps2 = R(20.0);
    } else if ((name == "b_max_mps2") || (name == "fsm_demand_b_max_mps2")) {
        p.b_comf_mps2 = std::numeric_limits<real_t>::denorm_min();  // smallest b_comf the range allows
    } else if (name == "a_y_evasive_mps2") {
        p.a_y_comf_mps2 = std::numeric_limits<real_t>::denorm_min();
    } else {
        // no partner
    }
    return p;
}

}  // namespace

// ========================================================== defaults ==

TEST_CASE("params/defaults are the table's and validate ok", "[params]") {
    const Params p{};
    check_ok(p);
    CHECK(D(p.dt_s) == near(0.1));
    CHECK(D(p.tau_s) == near(0.75));
    CHECK(D(p.tau_check_lane_s) == near(0.5));
    CHECK(p.tau_counting == DelayCounting::exact);
    CHECK(p.lane_check_counting == DelayCounting::exact);
    CHECK(D(p.d_margin_m) == near(2.0));
    CHECK(D(p.pfs_gap_margin_m) == near(2.0));
    CHECK(D(p.b_comf_mps2) == near(4.0));
    CHECK(D(p.b_max_mps2) == near(6.0));
    CHECK(D(p.b_lead_max_mps2) == near(7.0));
    CHECK(D(p.fsm_demand_b_max_mps2) == near(6.0));
    CHECK(D(p.decel_rise_limit_mps3) == near(12.65));
    CHECK(D(p.decel_cap_mps2) == near(7.59294));  // 0.774 * 9.81
    CHECK(p.fsm_h_brake_rise_limited == 0U);
    CHECK(D(p.a_y_comf_mps2) == near(3.0));
    CHECK(D(p.a_y_evasive_mps2) == near(5.0));
    CHECK(D(p.lat_jerk_mps3) == near(10.0));
    CHECK(D(p.lane_width_m) == near(3.5));
    CHECK(D(p.lat_clearance_m) == near(2.2));
    CHECK(D(p.lat_stop_speed_mps) == near(0.001));
    CHECK(p.lat_completion_latched == 1U);
    CHECK(p.lat_jerk_limited == 1U);
    CHECK(D(p.ego_length_m) == near(4.3));
    CHECK(D(p.ego_width_m) == near(1.9));
    CHECK(D(p.gate_time_margin_s) == near(0.1));
    CHECK(p.lat_gate_relative == 0U);
    CHECK(D(p.failsafe_decel_mps2) == near(4.0));
    CHECK(p.escape_side_if_centred == 1);
    // the regulation's other reference models
    CHECK(p.risk_rule == fsmh::RiskRule::cut_in);
    CHECK(D(p.cc_reaction_time_s) == near(0.75));
    CHECK(D(p.cc_release_decel_mps2) == near(0.4));
    CHECK(D(p.cc_critical_ttc_s) == near(2.0));
    CHECK(D(p.rss_response_time_s) == near(0.75));
    CHECK(D(p.rss_accel_max_mps2) == near(3.0));
    CHECK(D(p.rss_brake_min_mps2) == near(6.0));
    CHECK(D(p.rss_lead_brake_max_mps2) == near(6.0));
    CHECK(D(p.rss_lat_accel_max_mps2) == near(1.0));
    CHECK(D(p.rss_lat_margin_m) == near(0.3));
    CHECK(D(p.reg157_reaction_time_s) == near(0.35));
    CHECK(D(p.reg157_decel_mps2) == near(6.0));
    CHECK(D(p.reg157_lat_safe_dist_m) == near(0.5));
    CHECK(D(p.reg157_ttc_margin_s) == near(0.1));
}

TEST_CASE("params/params_jrc and params_paper", "[params]") {
    const Params jrc = fsmh::params_jrc();
    check_ok(jrc);
    CHECK(jrc.tau_counting == DelayCounting::jrc_float);    // JRC reaction counter
    CHECK(jrc.lane_check_counting == DelayCounting::exact); // spec: the lane check counts exactly
    CHECK(D(jrc.b_max_mps2) == near(6.0));
    CHECK(D(jrc.fsm_demand_b_max_mps2) == near(6.0));
    CHECK(D(jrc.b_comf_mps2) == near(4.0));
    CHECK(D(jrc.b_lead_max_mps2) == near(7.0));
    CHECK(D(jrc.tau_s) == near(0.75));
    CHECK(D(jrc.tau_check_lane_s) == near(0.5));
    CHECK(D(jrc.decel_rise_limit_mps3) == near(12.65));
    CHECK(D(jrc.decel_cap_mps2) == near(0.774 * 9.81));

    const Params paper = fsmh::params_paper();
    check_ok(paper);
    CHECK(paper.tau_counting == DelayCounting::jrc_float);
    CHECK(paper.lane_check_counting == DelayCounting::exact);
    CHECK(D(paper.fsm_demand_b_max_mps2) == near(0.774 * 9.81));  // 7.59294 m/s^2
    CHECK(D(paper.fsm_demand_b_max_mps2) == near(7.59294));
    CHECK(D(paper.b_max_mps2) == near(6.0));  // the PFS/CFS thresholds keep 6
    CHECK(D(paper.b_comf_mps2) == near(4.0));
    CHECK(D(paper.decel_cap_mps2) == near(0.774 * 9.81));
    // Both sets use the latched lateral completion (docs/models.md "Completion"); `jrc` commands it
    // jerk-limited (the library's default), `paper` as steps (docs/models.md "Jerk-limited lateral command").
    CHECK(jrc.lat_completion_latched == 1U);
    CHECK(paper.lat_completion_latched == 1U);
    CHECK(Params{}.lat_jerk_limited == 1U);
    CHECK(jrc.lat_jerk_limited == 1U);
    CHECK(paper.lat_jerk_limited == 0U);
}

// ====================================================== range table ==

TEST_CASE("params/validate: every bound of every field, just inside and just outside", "[params][ranges]") {
    for (const Bound& b : kBounds) {
        const std::string name = b.name;
        const real_t lo = R(b.lo);
        const real_t hi = R(b.hi);
        const real_t lo_in = b.lo_inclusive ? lo : up(lo);
        const real_t lo_out = b.lo_inclusive ? down(lo) : lo;
        const real_t hi_in = b.hi_inclusive ? hi : down(hi);
        const real_t hi_out = b.hi_inclusive ? up(hi) : hi;
        {
            INFO(name << " just outside the lower bound: " << D(lo_out));
            Params p = base_for(name);
            p.*(b.field) = lo_out;
            check_result(fsmh::validate(p), Status::out_of_range, b.name);
        }
        {
            INFO(name << " just outside the upper bound: " << D(hi_out));
            Params p = base_for(name);
            p.*(b.field) = hi_out;
            check_result(fsmh::validate(p), Status::out_of_range, b.name);
        }
        {
            INFO(name << " just inside the upper bound: " << D(hi_in));
            Params p = base_for(name);
            p.*(b.field) = hi_in;
            check_ok(p);
        }
        {
            INFO(name << " just inside the lower bound: " << D(lo_in));
            Params p = base_for(name);
            p.*(b.field) = lo_in;
            const ValidationResult r = fsmh::validate(p);
            if ((name == "b_max_mps2") || (name == "a_y_evasive_mps2")) {
                // In range, but b_comf (a_y_comf) must be > 0 AND < this smallest positive value:
                // impossible, so the cross-field rule fires; the range check itself passed.
                check_result(r, Status::inconsistent, (name == "b_max_mps2") ? "b_comf_mps2" : "a_y_comf_mps2");
            } else if (name == "fsm_demand_b_max_mps2") {
                // base has b_comf = denorm_min < b_max = 6, so the b_comf < fsm_demand rule fires
                check_result(r, Status::inconsistent, "fsm_demand_b_max_mps2");
            } else {
                check_result(r, Status::ok, "");
            }
        }
    }
}

TEST_CASE("params/validate: small positive values of the partnered fields are accepted", "[params][ranges]") {
    // The just-inside probes above cannot be ok for b_max, fsm_demand_b_max and a_y_evasive
    // (their partner must be strictly smaller and > 0); show that a small valid pair is.
    Params p{};
    p.b_comf_mps2 = R(5e-4);
    p.b_max_mps2 = R(1e-3);
    p.fsm_demand_b_max_mps2 = R(1e-3);
    check_ok(p);
    Params q{};
    q.a_y_comf_mps2 = R(5e-4);
    q.a_y_evasive_mps2 = R(1e-3);
    check_ok(q);
}

TEST_CASE("params/validate: NaN and infinities are rejected in every field", "[params][ranges]") {
    const real_t bad[] = {std::numeric_limits<real_t>::quiet_NaN(), std::numeric_limits<real_t>::infinity(),
                          -std::numeric_limits<real_t>::infinity()};
    for (const Bound& b : kBounds) {
        for (const real_t v : bad) {
            INFO(b.name << " = " << D(v));
            Params p = base_for(b.name);
            p.*(b.field) = v;
            check_result(fsmh::validate(p), Status::out_of_range, b.name);
        }
    }
}

TEST_CASE("params/validate: the table covers every real-valued field", "[params][ranges]") {
    // 34 real fields in Params (count them in params.hpp: 21 for the fuzzy models, 13 for
    // cc_driver, rss and reg157); each has a row above.
    CHECK(sizeof(kBounds) / sizeof(kBounds[0]) == 34U);
}

// ======================================================= enum / flag ==

TEST_CASE("params/validate: enum and flag fields", "[params][flags]") {
    {
        Params p{};
        p.tau_counting = static_cast<DelayCounting>(2);
        check_result(fsmh::validate(p), Status::out_of_range, "tau_counting");
        p.tau_counting = static_cast<DelayCounting>(255);
        check_result(fsmh::validate(p), Status::out_of_range, "tau_counting");
        p.tau_counting = DelayCounting::jrc_float;
        check_ok(p);
    }
    {
        Params p{};
        p.lane_check_counting = static_cast<DelayCounting>(2);
        check_result(fsmh::validate(p), Status::out_of_range, "lane_check_counting");
        p.lane_check_counting = DelayCounting::jrc_float;
        check_ok(p);
    }
    {
        Params p{};
        p.lat_gate_relative = 2U;
        check_result(fsmh::validate(p), Status::out_of_range, "lat_gate_relative");
        p.lat_gate_relative = 255U;
        check_result(fsmh::validate(p), Status::out_of_range, "lat_gate_relative");
        p.lat_gate_relative = 1U;
        check_ok(p);
    }
    {
        Params p{};
        p.lat_jerk_limited = 0U;  // the re-evaluated completion needs the step command (below)
        p.lat_completion_latched = 2U;
        check_result(fsmh::validate(p), Status::out_of_range, "lat_completion_latched");
        p.lat_completion_latched = 255U;
        check_result(fsmh::validate(p), Status::out_of_range, "lat_completion_latched");
        p.lat_completion_latched = 0U;
        check_ok(p);
        p.lat_completion_latched = 1U;
        check_ok(p);
    }
    {
        // lat_jerk_limited: 0 or 1; 1 only with the latched completion (cross-field rule).
        Params p{};
        p.lat_jerk_limited = 2U;
        check_result(fsmh::validate(p), Status::out_of_range, "lat_jerk_limited");
        p.lat_jerk_limited = 255U;
        check_result(fsmh::validate(p), Status::out_of_range, "lat_jerk_limited");
        p.lat_jerk_limited = 1U;
        check_ok(p);
        p.lat_jerk_limited = 0U;
        check_ok(p);
        p.lat_completion_latched = 0U;
        check_ok(p);  // steps, re-evaluated: fsmh before issue 13
        p.lat_jerk_limited = 1U;
        check_result(fsmh::validate(p), Status::inconsistent, "lat_jerk_limited");
        p.lat_completion_latched = 1U;
        check_ok(p);
        // The range check comes first: an out-of-range lat_completion_latched is named as such.
        p.lat_completion_latched = 2U;
        check_result(fsmh::validate(p), Status::out_of_range, "lat_completion_latched");
    }
    {
        Params p{};
        p.fsm_h_brake_rise_limited = 2U;
        check_result(fsmh::validate(p), Status::out_of_range, "fsm_h_brake_rise_limited");
        p.fsm_h_brake_rise_limited = 255U;
        check_result(fsmh::validate(p), Status::out_of_range, "fsm_h_brake_rise_limited");
        p.fsm_h_brake_rise_limited = 1U;
        check_ok(p);
        p.fsm_h_brake_rise_limited = 0U;
        check_ok(p);
    }
    {
        Params p{};
        p.escape_side_if_centred = 0;
        check_result(fsmh::validate(p), Status::out_of_range, "escape_side_if_centred");
        p.escape_side_if_centred = 2;
        check_result(fsmh::validate(p), Status::out_of_range, "escape_side_if_centred");
        p.escape_side_if_centred = -2;
        check_result(fsmh::validate(p), Status::out_of_range, "escape_side_if_centred");
        p.escape_side_if_centred = -1;
        check_ok(p);
        p.escape_side_if_centred = 1;
        check_ok(p);
    }
    {
        Params p{};
        p.risk_rule = static_cast<fsmh::RiskRule>(2);
        check_result(fsmh::validate(p), Status::out_of_range, "risk_rule");
        p.risk_rule = static_cast<fsmh::RiskRule>(255);
        check_result(fsmh::validate(p), Status::out_of_range, "risk_rule");
        p.risk_rule = fsmh::RiskRule::immediate;
        check_ok(p);
        p.risk_rule = fsmh::RiskRule::cut_in;
        check_ok(p);
        CHECK(static_cast<int>(fsmh::RiskRule::cut_in) == 0);     // params.hpp: the enum's values
        CHECK(static_cast<int>(fsmh::RiskRule::immediate) == 1);
    }
}

// ======================================================= cross-field ==

TEST_CASE("params/validate: b_comf < b_max", "[params][cross]") {
    Params p{};
    p.b_comf_mps2 = R(6.0);  // == b_max 6 (and == fsm_demand 6): the b_max rule is reported first
    check_result(fsmh::validate(p), Status::inconsistent, "b_comf_mps2");
    p.b_comf_mps2 = R(7.0);  // > b_max
    check_result(fsmh::validate(p), Status::inconsistent, "b_comf_mps2");
    p.b_comf_mps2 = R(4.0);
    p.b_max_mps2 = R(4.0);  // equal
    p.fsm_demand_b_max_mps2 = R(8.0);
    check_result(fsmh::validate(p), Status::inconsistent, "b_comf_mps2");
    p.b_max_mps2 = up(R(4.0));  // one step above: strict rule satisfied
    check_ok(p);
}

TEST_CASE("params/validate: b_comf < fsm_demand_b_max", "[params][cross]") {
    Params p{};
    p.b_comf_mps2 = R(5.0);
    p.b_max_mps2 = R(7.0);
    p.fsm_demand_b_max_mps2 = R(5.0);  // equal
    check_result(fsmh::validate(p), Status::inconsistent, "fsm_demand_b_max_mps2");
    p.fsm_demand_b_max_mps2 = R(4.5);  // below
    check_result(fsmh::validate(p), Status::inconsistent, "fsm_demand_b_max_mps2");
    p.fsm_demand_b_max_mps2 = up(R(5.0));
    check_ok(p);
}

TEST_CASE("params/validate: a_y_comf < a_y_evasive", "[params][cross]") {
    Params p{};
    p.a_y_comf_mps2 = R(5.0);  // == a_y_evasive
    check_result(fsmh::validate(p), Status::inconsistent, "a_y_comf_mps2");
    p.a_y_comf_mps2 = R(6.0);
    check_result(fsmh::validate(p), Status::inconsistent, "a_y_comf_mps2");
    p.a_y_comf_mps2 = down(R(5.0));
    check_ok(p);
}

// ======================================================= tick counts ==

TEST_CASE("params/delay_to_ticks: exact and JRC counting", "[params][ticks]") {
    // exact: ceil(delay/dt), robust to representation error
    CHECK(fsmh::delay_to_ticks(R(0.75), R(0.1), DelayCounting::exact) == 8);   // 7.5 -> 8
    CHECK(fsmh::delay_to_ticks(R(0.5), R(0.1), DelayCounting::exact) == 5);    // 5.000..01 -> 5
    CHECK(fsmh::delay_to_ticks(R(0.75), R(0.01), DelayCounting::exact) == 75); // 75
    CHECK(fsmh::delay_to_ticks(R(0.5), R(0.01), DelayCounting::exact) == 50);  // 50
    CHECK(fsmh::delay_to_ticks(R(0.0), R(0.1), DelayCounting::exact) == 0);
    // representation error above an integer: 0.07/0.01 and 0.56/0.01 are 7.000000000000001 and
    // 56.00000000000001 in double (a plain ceil would say 8 and 57); exactly 7 and 56 ticks
    CHECK(fsmh::delay_to_ticks(R(0.07), R(0.01), DelayCounting::exact) == 7);
    CHECK(fsmh::delay_to_ticks(R(0.56), R(0.01), DelayCounting::exact) == 56);
    CHECK(fsmh::delay_to_ticks(R(0.05), R(0.1), DelayCounting::exact) == 1);   // 0.5 -> 1
    CHECK(fsmh::delay_to_ticks(R(1.0), R(1.0), DelayCounting::exact) == 1);
    // JRC: count while a counter, decreased by dt, stays > 0
    // 0.75: 0.75 - 7*0.1 = 0.05 > 0 -> an 8th tick -> -0.05: 8
    CHECK(fsmh::delay_to_ticks(R(0.75), R(0.1), DelayCounting::jrc_float) == 8);
    // 0.5: 0.5 - 5*0.1 = 2.8e-17 > 0 in double (1.5e-8 in float: 0.1f > 0.1 but the running
    // differences round up) -> a 6th tick: 6
    CHECK(fsmh::delay_to_ticks(R(0.5), R(0.1), DelayCounting::jrc_float) == 6);
    CHECK(fsmh::delay_to_ticks(R(0.0), R(0.1), DelayCounting::jrc_float) == 0);  // 0 is not > 0
    // unusable inputs
    CHECK(fsmh::delay_to_ticks(R(-0.1), R(0.1), DelayCounting::exact) == -1);
    CHECK(fsmh::delay_to_ticks(R(0.5), R(0.0), DelayCounting::exact) == -1);
    CHECK(fsmh::delay_to_ticks(R(0.5), R(-0.1), DelayCounting::jrc_float) == -1);
    CHECK(fsmh::delay_to_ticks(std::numeric_limits<real_t>::quiet_NaN(), R(0.1), DelayCounting::exact) == -1);
    CHECK(fsmh::delay_to_ticks(R(0.5), std::numeric_limits<real_t>::infinity(), DelayCounting::exact) == -1);
    // more than kMaxDelayTicks (100000): 20 s / 1e-4 s = 200000
    CHECK(fsmh::delay_to_ticks(R(20.0), R(1e-4), DelayCounting::exact) == -1);
    CHECK(fsmh::delay_to_ticks(R(20.0), R(1e-4), DelayCounting::jrc_float) == -1);
    // exactly representable: 10 s / 2^-13 s = 81920 (both countings exact in binary)
    CHECK(fsmh::delay_to_ticks(R(10.0), R(1.0 / 8192.0), DelayCounting::exact) == 81920);
    CHECK(fsmh::delay_to_ticks(R(10.0), R(1.0 / 8192.0), DelayCounting::jrc_float) == 81920);
}

namespace {
// The JRC counting rule as docs/models.md states it, re-implemented here as the oracle for the
// one corner where the answer depends on accumulated rounding (10 s in 1e-4 s steps).
std::int64_t jrc_count_oracle(real_t delay, real_t dt) {
    real_t counter = delay;
    std::int64_t n = 0;
    while ((counter > R(0.0)) && (n < 1000000)) {
        counter -= dt;
        ++n;
    }
    return n;
}
}  // namespace

TEST_CASE("params/validate: too_many_ticks at the corner dt = 1e-4 s, delay = 10 s", "[params][ticks]") {
    int n_too_many = 0;
    {
        // exact counting. double: double(1e-4) = 1.00000000000000005e-4 > 1e-4, so 10/dt = 99999.999999999995
        // (rounds to 100000.0) -> 100000 ticks = kMaxDelayTicks, allowed.
        // float: float(1e-4) = 9.99999975e-5 < 1e-4, so 10/dt = 100000.0025 -> 100001 > kMax: too_many_ticks.
        Params p{};
        p.dt_s = R(1e-4);
        p.tau_s = R(10.0);
        const ValidationResult r = fsmh::validate(p);
#if defined(FSMH_SCALAR_FLOAT)
        check_result(r, Status::too_many_ticks, "tau_s");
#else
        check_result(r, Status::ok, "");
        fsmh::Setup s{};
        REQUIRE(fsmh::prepare(p, s).status == Status::ok);
        CHECK(s.tau_ticks == fsmh::kMaxDelayTicks);
        CHECK(s.tau_ticks == 100000);
        CHECK(s.lane_check_ticks == 5000);  // 0.5/1e-4
#endif
        n_too_many += (r.status == Status::too_many_ticks) ? 1 : 0;
    }
    {
        // JRC counting of tau: the spec's counter loop decides.
        Params p{};
        p.dt_s = R(1e-4);
        p.tau_s = R(10.0);
        p.tau_counting = DelayCounting::jrc_float;
        const std::int64_t n = jrc_count_oracle(p.tau_s, p.dt_s);
        INFO("JRC count of 10 s at 1e-4 s: " << n);
#if !defined(FSMH_SCALAR_FLOAT)
        // in double the accumulated error is ~1e-11 s: the count is 100000 or 100001
        CHECK(n >= 100000);
        CHECK(n <= 100001);
#else
        // in float each subtraction from ~10 rounds by up to 4.8e-7 (0.5% of dt): only roughly 1e5
        CHECK(n > 99000);
        CHECK(n < 101000);
#endif
        const ValidationResult r = fsmh::validate(p);
        if (n > fsmh::kMaxDelayTicks) {
            check_result(r, Status::too_many_ticks, "tau_s");
        } else {
            check_result(r, Status::ok, "");
        }
        n_too_many += (r.status == Status::too_many_ticks) ? 1 : 0;
    }
    {
        // the lane-check delay, JRC counting, tau fine: named tau_check_lane_s
        Params p{};
        p.dt_s = R(1e-4);
        p.tau_check_lane_s = R(10.0);
        p.lane_check_counting = DelayCounting::jrc_float;
        const std::int64_t n = jrc_count_oracle(p.tau_check_lane_s, p.dt_s);
        const ValidationResult r = fsmh::validate(p);
        if (n > fsmh::kMaxDelayTicks) {
            check_result(r, Status::too_many_ticks, "tau_check_lane_s");
        } else {
            check_result(r, Status::ok, "");
        }
    }
#if defined(FSMH_SCALAR_FLOAT)
    {
        // float: exact counting of the lane check over 10 s -> 100001 ticks, named tau_check_lane_s
        Params p{};
        p.dt_s = R(1e-4);
        p.tau_check_lane_s = R(10.0);
        check_result(fsmh::validate(p), Status::too_many_ticks, "tau_check_lane_s");
    }
#endif
    // too_many_ticks must really be reachable (and reached) in this build
    CHECK(n_too_many >= 1);
}

TEST_CASE("params/validate: too_many_ticks for each reference model's delay", "[params][ticks]") {
    // cc_driver, rss and reg157 count their delays with tau_counting (params.hpp), and validate()
    // names the delay that does not fit. Corner: 10 s at dt = 1e-4 s.
    struct Delay {
        const char* name;
        real_t Params::*field;
        std::int32_t fsmh::Setup::*ticks;
    };
    const Delay delays[] = {
        {"cc_reaction_time_s", &Params::cc_reaction_time_s, &fsmh::Setup::cc_delay_ticks},
        {"rss_response_time_s", &Params::rss_response_time_s, &fsmh::Setup::rss_delay_ticks},
        {"reg157_reaction_time_s", &Params::reg157_reaction_time_s, &fsmh::Setup::reg157_delay_ticks},
    };
    int n_too_many = 0;
    for (const Delay& d : delays) {
        INFO(d.name);
        {
            // Exact counting: double 10/1.00000000000000005e-4 -> 100000 = kMaxDelayTicks, allowed;
            // float 10/9.99999975e-5 = 100000.0025 -> 100001: too_many_ticks.
            Params p{};
            p.dt_s = R(1e-4);
            p.*(d.field) = R(10.0);
#if defined(FSMH_SCALAR_FLOAT)
            check_result(fsmh::validate(p), Status::too_many_ticks, d.name);
            ++n_too_many;
#else
            check_result(fsmh::validate(p), Status::ok, "");
            fsmh::Setup s{};
            REQUIRE(fsmh::prepare(p, s).status == Status::ok);
            CHECK(s.*(d.ticks) == 100000);
            // lane_check_counting is not theirs: JRC counting of the lane check changes nothing here
            p.lane_check_counting = DelayCounting::jrc_float;
            check_result(fsmh::validate(p), Status::ok, "");
#endif
        }
        {
            // JRC counting (tau_counting): the counter loop decides; in double it runs 100001 times
            // (10 - 100000 x 1e-4 is still > 0 by accumulated rounding), so too_many_ticks.
            Params p{};
            p.dt_s = R(1e-4);
            p.tau_counting = DelayCounting::jrc_float;
            p.*(d.field) = R(10.0);
            const std::int64_t n = jrc_count_oracle(p.*(d.field), p.dt_s);
            INFO("JRC count of 10 s at 1e-4 s: " << n);
            if (n > fsmh::kMaxDelayTicks) {
                check_result(fsmh::validate(p), Status::too_many_ticks, d.name);
                ++n_too_many;
            } else {
                check_result(fsmh::validate(p), Status::ok, "");
            }
            // and prepare() gives an invalid Setup for it
            fsmh::Setup s{};
            CHECK((fsmh::prepare(p, s).status == Status::ok) == (n <= fsmh::kMaxDelayTicks));
            CHECK((s.valid == 1U) == (n <= fsmh::kMaxDelayTicks));
        }
    }
    // reachable in both builds: exact counting in float, the JRC counting in double
    CHECK(n_too_many >= 3);
}

TEST_CASE("params/prepare: derived constants", "[params][prepare]") {
    {
        fsmh::Setup s{};
        const ValidationResult r = fsmh::prepare(Params{}, s);
        check_result(r, Status::ok, "");
        CHECK(s.valid == 1U);
        CHECK(s.tau_ticks == 8);         // ceil(0.75/0.1) = ceil(7.5) = 8
        CHECK(s.lane_check_ticks == 5);  // 0.5/0.1 = 5 exactly (representation error ignored)
        CHECK(D(s.decel_rise_per_tick_mps2) == near(1.265));  // 12.65 * 0.1
        // T_LC(3): tau_j 0.3, 0.54 <= 3.5: 0.3 + sqrt(0.09 + 14/3) = 2.4809784
        CHECK(D(s.t_lc_comf_s) == near(0.3 + std::sqrt(0.09 + 14.0 / 3.0)));
        // T_LC(5): tau_j 0.5, 2.5 <= 3.5: 0.5 + sqrt(0.25 + 2.8) = 2.2464249
        CHECK(D(s.t_lc_evasive_s) == near(0.5 + std::sqrt(3.05)));
        CHECK(D(s.params.tau_s) == near(0.75));
        // exact counting: ceil(0.75/0.1) = 8, ceil(3.4999999999999996) = 4
        CHECK(s.cc_delay_ticks == 8);
        CHECK(s.rss_delay_ticks == 8);
        CHECK(s.reg157_delay_ticks == 4);
    }
    {
        fsmh::Setup s{};
        check_result(fsmh::prepare(fsmh::params_jrc(), s), Status::ok, "");
        CHECK(s.tau_ticks == 8);         // JRC counting: 0.75 - 7*0.1 = 0.05 > 0 -> 8
        CHECK(s.lane_check_ticks == 5);  // lane check counts exactly in `jrc` too
        CHECK(s.cc_delay_ticks == 8);    // JRC counting, as tau
        CHECK(s.rss_delay_ticks == 8);
        CHECK(s.reg157_delay_ticks == 4);  // 0.35 - 3*0.1 = 0.05 > 0 -> 4; 0.35 - 4*0.1 < 0
    }
    {
        Params p{};
        p.lane_check_counting = DelayCounting::jrc_float;
        fsmh::Setup s{};
        check_result(fsmh::prepare(p, s), Status::ok, "");
        CHECK(s.tau_ticks == 8);
        CHECK(s.lane_check_ticks == 6);  // JRC: 0.5 - 5*0.1 = 2.8e-17 > 0 -> 6
    }
    {
        Params p{};
        p.dt_s = R(0.01);
        fsmh::Setup s{};
        check_result(fsmh::prepare(p, s), Status::ok, "");
        CHECK(s.tau_ticks == 75);         // 0.75/0.01
        CHECK(s.lane_check_ticks == 50);  // 0.5/0.01
        CHECK(D(s.decel_rise_per_tick_mps2) == near(0.1265));  // 12.65 * 0.01
        CHECK(s.cc_delay_ticks == 75);      // 0.75/0.01
        CHECK(s.rss_delay_ticks == 75);
        CHECK(s.reg157_delay_ticks == 35);  // 0.35/0.01 = 35
    }
    {
        // lane width 1.62: comfort 1.62 >= 0.54 -> 0.3 + sqrt(0.09 + 6.48/3) = 0.3 + 1.5 = 1.8;
        // evasive 1.62 < 2.5 -> cbrt(32*1.62/10) = cbrt(5.184) = 1.7306973
        Params p{};
        p.lane_width_m = R(1.62);
        p.decel_rise_limit_mps3 = R(20.0);
        p.dt_s = R(0.05);
        fsmh::Setup s{};
        check_result(fsmh::prepare(p, s), Status::ok, "");
        CHECK(D(s.t_lc_comf_s) == near(1.8));
        CHECK(D(s.t_lc_evasive_s) == near(std::cbrt(5.184)));
        CHECK(D(s.decel_rise_per_tick_mps2) == near(1.0));  // 20 * 0.05
        CHECK(s.tau_ticks == 15);                           // 0.75/0.05 = 15
        CHECK(s.lane_check_ticks == 10);                    // 0.5/0.05 = 10
        CHECK(s.cc_delay_ticks == 15);
        CHECK(s.rss_delay_ticks == 15);
        CHECK(s.reg157_delay_ticks == 7);                   // 0.35/0.05 = 6.999999999999999 -> 7
    }
    {
        // tau = 0 and tau_check_lane = 0: no delay ticks
        Params p{};
        p.tau_s = R(0.0);
        p.tau_check_lane_s = R(0.0);
        fsmh::Setup s{};
        check_result(fsmh::prepare(p, s), Status::ok, "");
        CHECK(s.tau_ticks == 0);
        CHECK(s.lane_check_ticks == 0);
    }
    {
        // the three reference models' delays are their own fields: 0, 0.3 and 1.0 s
        Params p{};
        p.cc_reaction_time_s = R(0.0);
        p.rss_response_time_s = R(0.3);   // 0.3/0.1 = 2.9999999999999996 -> 3
        p.reg157_reaction_time_s = R(1.0);
        fsmh::Setup s{};
        check_result(fsmh::prepare(p, s), Status::ok, "");
        CHECK(s.tau_ticks == 8);
        CHECK(s.cc_delay_ticks == 0);
        CHECK(s.rss_delay_ticks == 3);
        CHECK(s.reg157_delay_ticks == 10);
    }
}

TEST_CASE("params/params_for_model: the set's counting for FSM and the reference models, exact for FSM-LC/FSM-H",
          "[params][prepare]") {
    // controllers.hpp: the set's tau_counting applies to the braking FSM and the regulation's
    // reference models (the reference's own counting); FSM-LC and FSM-H count exactly.
    const fsmh::Model keeps[] = {fsmh::Model::fsm, fsmh::Model::cc_driver, fsmh::Model::rss, fsmh::Model::reg157};
    const fsmh::Model exact[] = {fsmh::Model::fsm_lc, fsmh::Model::fsm_h};
    for (const Params& set : {fsmh::params_jrc(), fsmh::params_paper()}) {
        for (const fsmh::Model m : keeps) {
            INFO(fsmh::model_name(m));
            const Params p = fsmh::params_for_model(set, m);
            CHECK(p.tau_counting == DelayCounting::jrc_float);
            for (const Bound& b : kBounds) {  // nothing else changes either
                INFO(b.name);
                CHECK(D(p.*(b.field)) == Approx(D(set.*(b.field))).epsilon(0.0).margin(0.0));
            }
            CHECK(p.lane_check_counting == set.lane_check_counting);
            CHECK(p.risk_rule == set.risk_rule);
        }
        for (const fsmh::Model m : exact) {
            INFO(fsmh::model_name(m));
            const Params p = fsmh::params_for_model(set, m);
            CHECK(p.tau_counting == DelayCounting::exact);
            CHECK(p.lane_check_counting == set.lane_check_counting);
            CHECK(D(p.fsm_demand_b_max_mps2) == Approx(D(set.fsm_demand_b_max_mps2)).epsilon(0.0).margin(0.0));
        }
    }
    // An exact set stays exact for every model, and the reference models' fields pass through.
    Params exact_set{};
    exact_set.risk_rule = fsmh::RiskRule::immediate;
    exact_set.reg157_decel_mps2 = R(5.0);
    for (std::uint8_t m = 0U; m < fsmh::kModelCount; ++m) {
        const Params p = fsmh::params_for_model(exact_set, static_cast<fsmh::Model>(m));
        CHECK(p.tau_counting == DelayCounting::exact);
        CHECK(p.risk_rule == fsmh::RiskRule::immediate);
        CHECK(D(p.reg157_decel_mps2) == near(5.0));
    }
    // With `jrc`, the delays in ticks: FSM/CC/RSS 8 (JRC), Reg157 4; FSM-H's tau 8 (exact).
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(fsmh::params_for_model(fsmh::params_jrc(), fsmh::Model::reg157), s).status == Status::ok);
    CHECK(s.reg157_delay_ticks == 4);
    CHECK(std::string(fsmh::model_name(fsmh::Model::cc_driver)) == "cc-driver");
    CHECK(std::string(fsmh::model_name(fsmh::Model::rss)) == "rss");
    CHECK(std::string(fsmh::model_name(fsmh::Model::reg157)) == "reg157");
    CHECK(std::string(fsmh::model_name(static_cast<fsmh::Model>(6))) == "unknown");
    CHECK(fsmh::kModelCount == 6U);
}

TEST_CASE("params/prepare: invalid parameters give an invalid Setup", "[params][prepare]") {
    fsmh::Setup s{};
    REQUIRE(fsmh::prepare(Params{}, s).status == Status::ok);
    REQUIRE(s.valid == 1U);
    Params bad{};
    bad.lat_jerk_mps3 = R(0.0);
    const ValidationResult r = fsmh::prepare(bad, s);  // re-preparing the same Setup
    check_result(r, Status::out_of_range, "lat_jerk_mps3");
    CHECK(s.valid == 0U);
    Params bad2{};
    bad2.a_y_comf_mps2 = R(5.0);
    check_result(fsmh::prepare(bad2, s), Status::inconsistent, "a_y_comf_mps2");
    CHECK(s.valid == 0U);
    Params bad3{};
    bad3.escape_side_if_centred = 0;
    check_result(fsmh::prepare(bad3, s), Status::out_of_range, "escape_side_if_centred");
    CHECK(s.valid == 0U);
}
