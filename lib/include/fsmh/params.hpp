// fsmh — model parameters, their valid ranges, and the prepared (validated,
// tick-converted) form that the controllers step with.
//
// Sources (docs/models.md marks): [paper] Table I of Donà, Mattas, Ciuffo;
// [JRC] the public JRC-FSM reference; [decision] fsmh's documented choice.
//
// Valid ranges (checked by validate(); every bound is unit-tested in
// tests/lib/test_params.cpp). "(" / ")" exclusive, "[" / "]" inclusive.
//
// | field                    | default  | range         | unit   | mark       |
// |--------------------------|----------|---------------|--------|------------|
// | dt_s                     | 0.1      | [1e-4, 1]     | s      | JRC 10 Hz  |
// | tau_s                    | 0.75     | [0, 10]       | s      | paper      |
// | tau_check_lane_s         | 0.5      | [0, 10]       | s      | paper      |
// | tau_counting             | exact    | enum          | -      | decision   |
// | lane_check_counting      | exact    | enum          | -      | decision   |
// | d_margin_m               | 2.0      | [0, 50]       | m      | paper      |
// | pfs_gap_margin_m         | 2.0      | [0, 50]       | m      | JRC        |
// | b_comf_mps2              | 4.0      | (0, 20), < b_max, < fsm_demand_b_max | m/s^2 | paper |
// | b_max_mps2               | 6.0      | (0, 20]       | m/s^2  | paper      |
// | b_lead_max_mps2          | 7.0      | (0, 20]       | m/s^2  | paper      |
// | fsm_demand_b_max_mps2    | 6.0      | (0, 20]       | m/s^2  | decision   |
// | decel_rise_limit_mps3    | 12.65    | (0, 1000]     | m/s^3  | JRC        |
// | decel_cap_mps2           | 7.59294  | (0, 20]       | m/s^2  | JRC 0.774g |
// | fsm_h_brake_rise_limited | 0 (off)  | 0 or 1        | -      | decision   |
// | a_y_comf_mps2            | 3.0      | (0, 20), < a_y_evasive | m/s^2 | paper |
// | a_y_evasive_mps2         | 5.0      | (0, 20]       | m/s^2  | paper      |
// | lat_jerk_mps3            | 10.0     | (0, 1000]     | m/s^3  | decision   |
// | lane_width_m             | 3.5      | (0, 10]       | m      | decision   |
// | lat_clearance_m          | 2.2      | (0, 10]       | m      | decision   |
// | lat_stop_speed_mps       | 0.001    | (0, 1]        | m/s    | decision   |
// | ego_length_m             | 4.3      | (0, 30]       | m      | JRC        |
// | ego_width_m              | 1.9      | (0, 5]        | m      | JRC        |
// | gate_time_margin_s       | 0.1      | [0, 10]       | s      | JRC        |
// | lat_gate_relative        | 0        | 0 or 1        | -      | decision   |
// | lat_completion_latched   | 1 (on)   | 0 or 1        | -      | decision   |
// | lat_jerk_limited         | 1 (on)   | 0 or 1 (1: needs lat_completion_latched = 1) | - | decision |
// | failsafe_decel_mps2      | 4.0      | [0, 20]       | m/s^2  | decision   |
// | escape_side_if_centred   | +1 left  | -1 or +1      | -      | decision   |
// | corridor_margin_lat_m    | 0.3      | [0, 10]       | m      | decision   |
// | corridor_margin_lon_m    | 2.0      | [0, 50]       | m      | decision   |
// | risk_rule                | cut_in   | enum          | -      | JRC        |
// | cc_reaction_time_s       | 0.75     | [0, 10]       | s      | R157 A3    |
// | cc_release_decel_mps2    | 0.4      | [0, 20]       | m/s^2  | JRC        |
// | cc_critical_ttc_s        | 2.0      | (0, 100]      | s      | JRC        |
// | rss_response_time_s      | 0.75     | [0, 10]       | s      | JRC        |
// | rss_accel_max_mps2       | 3.0      | [0, 20]       | m/s^2  | JRC        |
// | rss_brake_min_mps2       | 6.0      | (0, 20]       | m/s^2  | JRC        |
// | rss_lead_brake_max_mps2  | 6.0      | (0, 20]       | m/s^2  | JRC        |
// | rss_lat_accel_max_mps2   | 1.0      | (0, 20]       | m/s^2  | JRC        |
// | rss_lat_margin_m         | 0.3      | [0, 10]       | m      | JRC (mu)   |
// | reg157_reaction_time_s   | 0.35     | [0, 10]       | s      | R157 5.2.5 |
// | reg157_decel_mps2        | 6.0      | (0, 20]       | m/s^2  | R157 5.2.5 |
// | reg157_lat_safe_dist_m   | 0.5      | [0, 10]       | m      | JRC        |
// | reg157_ttc_margin_s      | 0.1      | [0, 10]       | s      | JRC        |
//
// The last block parameterises the regulation's other reference models
// (cc_driver, rss, reg157; docs/models.md "The regulation's other reference models").
// They brake with the same rise limit and cap as the FSM (decel_rise_limit_mps3,
// decel_cap_mps2: the reference uses 12.65 m/s^3 and 0.774 g for all three of
// FSM, CC driver and RSS) and count their delays with tau_counting.
//
// Cross-field rules: b_comf < b_max; b_comf < fsm_demand_b_max;
// a_y_comf < a_y_evasive; lat_jerk_limited = 1 only with lat_completion_latched = 1;
// every delay converts to at most kMaxDelayTicks.
#pragma once

#include <array>
#include <cstddef>

#include "fsmh/scalar.hpp"

namespace fsmh {

/// When the CC driver and Reg157 perceive a risk (docs/models.md "The regulation's other reference models").
enum class RiskRule : std::uint8_t {
    cut_in = 0,     ///< the reference's cut-in checks (lateral gap, then TTC), used in its cut-in scenarios
    immediate = 1,  ///< every reported target is a risk: the reference's plain checks (cut-out, car-following)
};

/// How a delay in seconds becomes whole ticks (docs/models.md "Delays in ticks").
enum class DelayCounting : std::uint8_t {
    exact = 0,      ///< ceil(delay/dt), robust to representation error (0.5 s @10 Hz = 5)
    jrc_float = 1,  ///< JRC: count while a float counter, decreased by dt, stays > 0 (0.5 s @10 Hz = 6)
};

struct Params {
    real_t dt_s = R(0.1);
    real_t tau_s = R(0.75);
    real_t tau_check_lane_s = R(0.5);
    DelayCounting tau_counting = DelayCounting::exact;
    DelayCounting lane_check_counting = DelayCounting::exact;

    real_t d_margin_m = R(2.0);        ///< PFS safe-side margin [paper]
    real_t pfs_gap_margin_m = R(2.0);  ///< subtracted from the gap in FSM/FSM-H PFS [JRC margin_dist]

    real_t b_comf_mps2 = R(4.0);
    real_t b_max_mps2 = R(6.0);             ///< PFS/CFS unsafe-side deceleration
    real_t b_lead_max_mps2 = R(7.0);
    real_t fsm_demand_b_max_mps2 = R(6.0);  ///< b_max inside FSM's eq. 3 demand (`paper` set: 0.774 g)

    real_t decel_rise_limit_mps3 = R(12.65);        ///< [JRC] FSM deceleration rise limit
    real_t decel_cap_mps2 = R(0.774 * 9.81);      ///< [JRC] 0.774 g
    std::uint8_t fsm_h_brake_rise_limited = 0U;     ///< 1: apply the JRC ramp/cap to FSM-H braking too

    real_t a_y_comf_mps2 = R(3.0);
    real_t a_y_evasive_mps2 = R(5.0);
    real_t lat_jerk_mps3 = R(10.0);     ///< J_y in the jerk-limited kinematics
    real_t lane_width_m = R(3.5);       ///< lateral displacement of a full lane change (PFS-LC)
    real_t lat_clearance_m = R(2.2);    ///< dy_clear = (w_ego + w_target)/2 + 0.3
    real_t lat_stop_speed_mps = R(0.001);  ///< |v_y| at or below this ends a lateral manoeuvre

    real_t ego_length_m = R(4.3);
    real_t ego_width_m = R(1.9);
    real_t gate_time_margin_s = R(0.1);  ///< [JRC] "+ 0.1" in the lateral pass-time early-out
    /// Lateral gate speed [decision]: 0 = target towards the ego plus ego away
    /// from it (docs/models.md wording, default); 1 = physical closing rate.
    std::uint8_t lat_gate_relative = 0U;
    /// Completion of a lateral manoeuvre [decision, docs/models.md "Completion"]:
    /// 1 = latched (default): once CFS-LC's completion branch has fired, the manoeuvre
    /// stops at the clearance target with the deceleration that reaches it, and no
    /// escape restarts until v_y is back to 0; 0 = eq. 6 re-evaluated every tick
    /// (fsmh before issue 13: the positive branch may re-fire and a_y chatter).
    std::uint8_t lat_completion_latched = 1U;
    /// Shape of the lateral command of FSM-LC and FSM-H [decision, docs/models.md "Jerk-limited
    /// lateral command"]: 1 = jerk-limited (default): a_y is the mean over each tick of an
    /// acceleration profile with |jerk| <= lat_jerk_mps3, so it changes by at most J_y dt per
    /// tick; the escape rises towards eq. 6's value at J_y and the latched completion is the
    /// jerk-limited stop that ends at the clearance target with v_y and a_y 0 together
    /// (needs lat_completion_latched = 1); 0 = steps: eq. 6's value and the completion's
    /// deceleration are commanded as they are (fsmh before this field; a vehicle whose lateral
    /// acceleration follows at a finite jerk then drifts after the manoeuvre).
    std::uint8_t lat_jerk_limited = 1U;

    real_t failsafe_decel_mps2 = R(4.0);  ///< fault command: a_x = -this, a_y = 0

    // --- Traffic: the escape corridor (docs/models.md "Escape feasibility") [decision].
    real_t corridor_margin_lat_m = R(0.3);  ///< lateral margin beyond the ego's body at the clearance target
    real_t corridor_margin_lon_m = R(2.0);  ///< longitudinal margin between the ego and an object in the corridor
    std::int8_t escape_side_if_centred = 1;  ///< +1 left, -1 right, when the target is laterally centred

    // --- The regulation's other reference models, as the JRC reference implements them.
    RiskRule risk_rule = RiskRule::cut_in;      ///< CC driver and Reg157: when a risk is perceived
    real_t cc_reaction_time_s = R(0.75);        ///< CC driver: perception + reaction time [R157 Annex 3]
    real_t cc_release_decel_mps2 = R(0.4);      ///< CC driver: deceleration while reacting (pedal released)
    real_t cc_critical_ttc_s = R(2.0);          ///< CC driver: a TTC above this is no risk (and ends the JRC run)
    real_t rss_response_time_s = R(0.75);       ///< RSS rho
    real_t rss_accel_max_mps2 = R(3.0);         ///< RSS a_max,accel of the ego during rho
    real_t rss_brake_min_mps2 = R(6.0);         ///< RSS b_min,brake of the ego
    real_t rss_lead_brake_max_mps2 = R(6.0);    ///< RSS b_max,brake of the other vehicle
    real_t rss_lat_accel_max_mps2 = R(1.0);     ///< RSS lateral a_max of the other vehicle
    real_t rss_lat_margin_m = R(0.3);           ///< RSS lateral margin mu
    real_t reg157_reaction_time_s = R(0.35);    ///< Reg157 ALKS reaction time [R157 5.2.5.2]
    real_t reg157_decel_mps2 = R(6.0);          ///< Reg157 deceleration after the reaction time
    real_t reg157_lat_safe_dist_m = R(0.5);     ///< Reg157: a lateral gap above this is no cut-in yet
    real_t reg157_ttc_margin_s = R(0.1);        ///< Reg157: "+ 0.1" in the reference's TTC test
};

/// The public reference parameter set (`jrc`): JRC float counting for tau.
Params params_jrc() noexcept;
/// `paper`: `jrc` with b_max = 0.774 g in FSM's reaction (docs/reference-simulation.md) and the
/// step lateral command (lat_jerk_limited = 0; docs/models.md "Jerk-limited lateral command").
Params params_paper() noexcept;

enum class Status : std::uint8_t {
    ok = 0,
    out_of_range = 1,   ///< a field is non-finite or outside its documented range
    inconsistent = 2,   ///< a cross-field rule is broken
    too_many_ticks = 3, ///< a delay converts to more than kMaxDelayTicks
};

struct ValidationResult {
    Status status;
    const char* field;  ///< name of the first bad field, or "" when ok (static string)
};

constexpr std::int32_t kMaxDelayTicks = 100000;

/// One real-valued Params field and its documented range (the table at the top of this file):
/// `lo`/`hi` with "[" (inclusive) or "(" (exclusive) ends. validate() checks these rows in
/// declaration order, before the enum/flag fields and the cross-field rules, and names the first
/// failing one; a host tool may use the table to set any real-valued field by its name.
struct ParamField {
    const char* name;      ///< the member's name, e.g. "tau_check_lane_s"
    real_t Params::*member;
    real_t lo;
    real_t hi;
    bool lo_inclusive;
    bool hi_inclusive;
};
constexpr std::size_t kParamFieldCount = 36U;
/// Every real-valued field of Params, in declaration order: a constexpr, read-only table (no state).
const std::array<ParamField, kParamFieldCount>& param_fields() noexcept;
/// Whether `value` lies in the field's documented range (finite, within its bounds).
bool in_range(real_t value, const ParamField& field) noexcept;

ValidationResult validate(const Params& params) noexcept;

/// Whole ticks for a delay (docs/models.md "Delays in ticks"). Returns -1 if
/// the count would exceed kMaxDelayTicks or the inputs are not usable.
std::int32_t delay_to_ticks(real_t delay_s, real_t dt_s, DelayCounting counting) noexcept;

/// Parameters after validation, with every derived constant computed once.
/// A Setup whose `valid` is 0 makes every controller command its fail-safe.
struct Setup {
    Params params{};
    std::int32_t tau_ticks = 0;
    std::int32_t lane_check_ticks = 0;
    real_t decel_rise_per_tick_mps2 = R(0.0);  ///< decel_rise_limit * dt
    real_t t_lc_comf_s = R(0.0);     ///< T_LC(a_y_comf): full lane change, rest to rest
    real_t t_lc_evasive_s = R(0.0);  ///< T_LC(a_y_evasive)
    /// t_reach(lat_clearance, 0, a_y_comf) and (.., a_y_evasive): CFS-LC's times to cover the whole
    /// clearance from lateral rest (eq. 5), the common case of every tick before a manoeuvre.
    real_t t_reach_rest_comf_s = R(0.0);
    real_t t_reach_rest_evasive_s = R(0.0);
    std::int32_t cc_delay_ticks = 0;      ///< cc_reaction_time_s in ticks (tau_counting)
    std::int32_t rss_delay_ticks = 0;     ///< rss_response_time_s in ticks (tau_counting)
    std::int32_t reg157_delay_ticks = 0;  ///< reg157_reaction_time_s in ticks (tau_counting)
    std::uint8_t valid = 0U;
};

/// Validate and derive. On failure `out.valid` is 0 and the result names the field.
ValidationResult prepare(const Params& params, Setup& out) noexcept;

}  // namespace fsmh
