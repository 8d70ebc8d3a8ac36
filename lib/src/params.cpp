// fsmh — parameter sets, validation and preparation (see params.hpp for the table).
#include "fsmh/params.hpp"

#include <array>
#include <cstddef>

#include "fsmh/kinematics.hpp"

namespace fsmh {

Params params_jrc() noexcept {
    Params p{};
    // docs/reference-simulation.md "FSM reaction": the reaction counter is a float decreased by dt.
    p.tau_counting = DelayCounting::jrc_float;
    return p;
}

Params params_paper() noexcept {
    Params p = params_jrc();
    // docs/reference-simulation.md "the `paper` preset": b_max = 0.774 g in the reaction demand only.
    p.fsm_demand_b_max_mps2 = R(0.774 * 9.81);
    // docs/models.md "Jerk-limited lateral command": the paper's crash table is reproduced with eq. 6's
    // a_y commanded at once (the jerk-limited command roughly doubles FSM-LC's and FSM-H's crashes).
    p.lat_jerk_limited = 0U;
    return p;
}

namespace {

// One row per real-valued field, in declaration order: the first failing row
// is the one validate() names. Bounds mirror the table in params.hpp.
// constexpr: a read-only table, not state (no mutable statics anywhere in lib/).
constexpr std::array<ParamField, kParamFieldCount> kParamFields{{
    {"dt_s", &Params::dt_s, R(1e-4), R(1.0), true, true},
    {"tau_s", &Params::tau_s, R(0.0), R(10.0), true, true},
    {"tau_check_lane_s", &Params::tau_check_lane_s, R(0.0), R(10.0), true, true},
    {"d_margin_m", &Params::d_margin_m, R(0.0), R(50.0), true, true},
    {"pfs_gap_margin_m", &Params::pfs_gap_margin_m, R(0.0), R(50.0), true, true},
    {"b_comf_mps2", &Params::b_comf_mps2, R(0.0), R(20.0), false, false},
    {"b_max_mps2", &Params::b_max_mps2, R(0.0), R(20.0), false, true},
    {"b_lead_max_mps2", &Params::b_lead_max_mps2, R(0.0), R(20.0), false, true},
    {"fsm_demand_b_max_mps2", &Params::fsm_demand_b_max_mps2, R(0.0), R(20.0), false, true},
    {"decel_rise_limit_mps3", &Params::decel_rise_limit_mps3, R(0.0), R(1000.0), false, true},
    {"decel_cap_mps2", &Params::decel_cap_mps2, R(0.0), R(20.0), false, true},
    {"a_y_comf_mps2", &Params::a_y_comf_mps2, R(0.0), R(20.0), false, false},
    {"a_y_evasive_mps2", &Params::a_y_evasive_mps2, R(0.0), R(20.0), false, true},
    {"lat_jerk_mps3", &Params::lat_jerk_mps3, R(0.0), R(1000.0), false, true},
    {"lane_width_m", &Params::lane_width_m, R(0.0), R(10.0), false, true},
    {"lat_clearance_m", &Params::lat_clearance_m, R(0.0), R(10.0), false, true},
    {"lat_stop_speed_mps", &Params::lat_stop_speed_mps, R(0.0), R(1.0), false, true},
    {"ego_length_m", &Params::ego_length_m, R(0.0), R(30.0), false, true},
    {"ego_width_m", &Params::ego_width_m, R(0.0), R(5.0), false, true},
    {"gate_time_margin_s", &Params::gate_time_margin_s, R(0.0), R(10.0), true, true},
    {"failsafe_decel_mps2", &Params::failsafe_decel_mps2, R(0.0), R(20.0), true, true},
    {"corridor_margin_lat_m", &Params::corridor_margin_lat_m, R(0.0), R(10.0), true, true},
    {"corridor_margin_lon_m", &Params::corridor_margin_lon_m, R(0.0), R(50.0), true, true},
    {"cc_reaction_time_s", &Params::cc_reaction_time_s, R(0.0), R(10.0), true, true},
    {"cc_release_decel_mps2", &Params::cc_release_decel_mps2, R(0.0), R(20.0), true, true},
    {"cc_critical_ttc_s", &Params::cc_critical_ttc_s, R(0.0), R(100.0), false, true},
    {"rss_response_time_s", &Params::rss_response_time_s, R(0.0), R(10.0), true, true},
    {"rss_accel_max_mps2", &Params::rss_accel_max_mps2, R(0.0), R(20.0), true, true},
    {"rss_brake_min_mps2", &Params::rss_brake_min_mps2, R(0.0), R(20.0), false, true},
    {"rss_lead_brake_max_mps2", &Params::rss_lead_brake_max_mps2, R(0.0), R(20.0), false, true},
    {"rss_lat_accel_max_mps2", &Params::rss_lat_accel_max_mps2, R(0.0), R(20.0), false, true},
    {"rss_lat_margin_m", &Params::rss_lat_margin_m, R(0.0), R(10.0), true, true},
    {"reg157_reaction_time_s", &Params::reg157_reaction_time_s, R(0.0), R(10.0), true, true},
    {"reg157_decel_mps2", &Params::reg157_decel_mps2, R(0.0), R(20.0), false, true},
    {"reg157_lat_safe_dist_m", &Params::reg157_lat_safe_dist_m, R(0.0), R(10.0), true, true},
    {"reg157_ttc_margin_s", &Params::reg157_ttc_margin_s, R(0.0), R(10.0), true, true},
}};
// A row left out would be zero-initialised (a null member pointer): the last row must be a real one.
static_assert(kParamFields[kParamFieldCount - 1U].member != nullptr, "kParamFieldCount does not match the rows");

bool counting_ok(DelayCounting c) noexcept {
    return (c == DelayCounting::exact) || (c == DelayCounting::jrc_float);
}

}  // namespace

const std::array<ParamField, kParamFieldCount>& param_fields() noexcept { return kParamFields; }

bool in_range(real_t value, const ParamField& field) noexcept {
    if (!is_finite(value)) {
        return false;
    }
    const bool lo_ok = field.lo_inclusive ? (value >= field.lo) : (value > field.lo);
    const bool hi_ok = field.hi_inclusive ? (value <= field.hi) : (value < field.hi);
    return lo_ok && hi_ok;
}

ValidationResult validate(const Params& p) noexcept {
    // The first failing row, in declaration order, is the one validate() names.
    for (const ParamField& field : kParamFields) {
        // cppcheck-suppress useStlAlgorithm ; std::find_if's iterator type clashes with clang-tidy's auto checks (misra_notes D-05)
        if (!in_range(p.*(field.member), field)) {
            return {Status::out_of_range, field.name};
        }
    }
    if (!counting_ok(p.tau_counting)) {
        return {Status::out_of_range, "tau_counting"};
    }
    if (!counting_ok(p.lane_check_counting)) {
        return {Status::out_of_range, "lane_check_counting"};
    }
    if (p.lat_gate_relative > 1U) {
        return {Status::out_of_range, "lat_gate_relative"};
    }
    if (p.fsm_h_brake_rise_limited > 1U) {
        return {Status::out_of_range, "fsm_h_brake_rise_limited"};
    }
    if (p.lat_completion_latched > 1U) {
        return {Status::out_of_range, "lat_completion_latched"};
    }
    if (p.lat_jerk_limited > 1U) {
        return {Status::out_of_range, "lat_jerk_limited"};
    }
    if ((p.escape_side_if_centred != 1) && (p.escape_side_if_centred != -1)) {
        return {Status::out_of_range, "escape_side_if_centred"};
    }
    if ((p.risk_rule != RiskRule::cut_in) && (p.risk_rule != RiskRule::immediate)) {
        return {Status::out_of_range, "risk_rule"};
    }
    if (!(p.b_comf_mps2 < p.b_max_mps2)) {
        return {Status::inconsistent, "b_comf_mps2"};
    }
    if (!(p.b_comf_mps2 < p.fsm_demand_b_max_mps2)) {
        return {Status::inconsistent, "fsm_demand_b_max_mps2"};
    }
    if (!(p.a_y_comf_mps2 < p.a_y_evasive_mps2)) {
        return {Status::inconsistent, "a_y_comf_mps2"};
    }
    if ((p.lat_jerk_limited != 0U) && (p.lat_completion_latched == 0U)) {
        // The jerk-limited command plans the latched completion's stop; the re-evaluated eq. 6
        // is the step command of fsmh before issue 13 (docs/models.md "Completion").
        return {Status::inconsistent, "lat_jerk_limited"};
    }
    if (delay_to_ticks(p.tau_s, p.dt_s, p.tau_counting) < 0) {
        return {Status::too_many_ticks, "tau_s"};
    }
    if (delay_to_ticks(p.tau_check_lane_s, p.dt_s, p.lane_check_counting) < 0) {
        return {Status::too_many_ticks, "tau_check_lane_s"};
    }
    if (delay_to_ticks(p.cc_reaction_time_s, p.dt_s, p.tau_counting) < 0) {
        return {Status::too_many_ticks, "cc_reaction_time_s"};
    }
    if (delay_to_ticks(p.rss_response_time_s, p.dt_s, p.tau_counting) < 0) {
        return {Status::too_many_ticks, "rss_response_time_s"};
    }
    if (delay_to_ticks(p.reg157_reaction_time_s, p.dt_s, p.tau_counting) < 0) {
        return {Status::too_many_ticks, "reg157_reaction_time_s"};
    }
    return {Status::ok, ""};
}

std::int32_t delay_to_ticks(real_t delay_s, real_t dt_s, DelayCounting counting) noexcept {
    if (!is_finite(delay_s) || !is_finite(dt_s) || (delay_s < R(0.0)) || !(dt_s > R(0.0))) {
        return -1;
    }
    if (counting == DelayCounting::jrc_float) {
        // JRC: a counter starting at the delay, decreased by dt on each counted
        // tick while it is still positive (0.5 - 5*0.1 = 2.8e-17 > 0: 6 ticks).
        real_t counter = delay_s;
        std::int32_t ticks = 0;
        while (counter > R(0.0)) {
            if (ticks >= kMaxDelayTicks) {
                return -1;
            }
            counter -= dt_s;
            ++ticks;
        }
        return ticks;
    }
    // Exact: ceil(delay/dt), but a quotient within a relative 1e-6 of an
    // integer is that integer (0.75/0.1 = 7.4999.. -> 8; 0.5/0.1 = 5.0000..01 -> 5).
    // Computed in double whatever real_t is: it runs once, at preparation.
    const double quotient = static_cast<double>(delay_s) / static_cast<double>(dt_s);
    if (quotient > static_cast<double>(kMaxDelayTicks)) {
        return -1;
    }
    const double nearest = std::round(quotient);
    const double tolerance = 1e-6 * ((nearest > 1.0) ? nearest : 1.0);
    const double ticks = (std::fabs(quotient - nearest) <= tolerance) ? nearest : std::ceil(quotient);
    return static_cast<std::int32_t>(ticks);
}

ValidationResult prepare(const Params& params, Setup& out) noexcept {
    out = Setup{};
    out.params = params;
    const ValidationResult v = validate(params);
    if (v.status != Status::ok) {
        return v;
    }
    out.tau_ticks = delay_to_ticks(params.tau_s, params.dt_s, params.tau_counting);
    out.lane_check_ticks = delay_to_ticks(params.tau_check_lane_s, params.dt_s, params.lane_check_counting);
    out.decel_rise_per_tick_mps2 = params.decel_rise_limit_mps3 * params.dt_s;
    out.t_lc_comf_s = lane_change_time_s(params.lane_width_m, params.a_y_comf_mps2, params.lat_jerk_mps3);
    out.t_lc_evasive_s = lane_change_time_s(params.lane_width_m, params.a_y_evasive_mps2, params.lat_jerk_mps3);
    out.t_reach_rest_comf_s =
        time_to_cover_s(params.lat_clearance_m, R(0.0), params.a_y_comf_mps2, params.lat_jerk_mps3);
    out.t_reach_rest_evasive_s =
        time_to_cover_s(params.lat_clearance_m, R(0.0), params.a_y_evasive_mps2, params.lat_jerk_mps3);
    out.cc_delay_ticks = delay_to_ticks(params.cc_reaction_time_s, params.dt_s, params.tau_counting);
    out.rss_delay_ticks = delay_to_ticks(params.rss_response_time_s, params.dt_s, params.tau_counting);
    out.reg157_delay_ticks = delay_to_ticks(params.reg157_reaction_time_s, params.dt_s, params.tau_counting);
    out.valid = 1U;
    return v;
}

}  // namespace fsmh
