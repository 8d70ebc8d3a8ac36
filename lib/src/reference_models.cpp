// fsmh — cc_driver, rss and reg157 (behaviour and sources in reference_models.hpp).
//
// The checks follow the public JRC reference's operation order (docs/models.md
// "The regulation's other reference models"), squares as x*x, so that the results agree
// with its cut-in, cut-out and car-following runs.
#include "fsmh/reference_models.hpp"

#include "fsmh/metrics.hpp"
#include "step_common.hpp"

namespace fsmh {

namespace {

RuleCheck make_check(RuleQuantity quantity, real_t value, real_t threshold, Branch branch) noexcept {
    RuleCheck c{};
    c.quantity = quantity;
    c.value = value;
    c.threshold = threshold;
    c.branch = branch;
    return c;
}

RuleCheck no_target_check() noexcept { return make_check(RuleQuantity::none, R(0.0), R(0.0), Branch::no_target); }

/// |gap / du| as the reference computes it (numpy: a zero du gives inf, or NaN for a zero gap).
real_t abs_gap_over_du(real_t gap_m, real_t du_mps) noexcept {
    if (!(du_mps > R(0.0)) && !(du_mps < R(0.0))) {
        return (gap_m > R(0.0)) || (gap_m < R(0.0)) ? kInf : std::numeric_limits<real_t>::quiet_NaN();
    }
    return abs_r(gap_m / du_mps);
}

bool is_unsafe(const RuleCheck& c) noexcept { return c.branch == Branch::unsafe; }

/// The braking reaction shared by the three models: the delay counts unsafe
/// ticks only (the reference's reaction-time counters); fills phase, ax and the
/// explanation's delay fields. Returns true when the delay is over (react now).
bool count_delay(std::int32_t delay_ticks, std::int32_t& unsafe_ticks, Command& c) noexcept {
    if (unsafe_ticks < delay_ticks) {
        c.why.ticks_left = delay_ticks - unsafe_ticks;
        unsafe_ticks = detail::saturating_increment(unsafe_ticks);
        c.phase = Phase::perceiving;
        return false;
    }
    c.phase = Phase::braking;
    return true;
}

Command base_command_of(const RuleCheck& check, std::uint8_t object, std::uint8_t overlap) noexcept {
    Command c{};
    c.why.pfs = detail::unused_metric(Branch::not_evaluated);
    c.why.cfs = detail::unused_metric(Branch::not_evaluated);
    c.why.pfs_lc = detail::unused_metric(Branch::not_evaluated);
    c.why.cfs_lc = detail::unused_metric(Branch::not_evaluated);
    c.why.rule = check;
    c.why.rule_object = object;
    c.why.pfs_object = kNoObject;
    c.why.cfs_object = kNoObject;
    c.why.lat_object = kNoObject;
    c.why.blocking_object = kNoObject;
    c.why.overlap = overlap;
    c.ax_mps2 = R(0.0);
    c.ay_mps2 = R(0.0);
    c.phase = Phase::nominal;
    return c;
}

}  // namespace

// ----------------------------------------------------------------- checks --

real_t rss_longitudinal_safe_distance_m(const Params& p, real_t ego_speed_mps, real_t other_speed_mps) noexcept {
    const real_t rho = p.rss_response_time_s;
    const real_t a_acc = p.rss_accel_max_mps2;
    const real_t v_after = ego_speed_mps + rho * a_acc;
    // Reference order: ((v rho + a rho^2/2) + v1^2/(2 b_min)) - v_o^2/(2 b_max,o).
    return ((ego_speed_mps * rho + a_acc * (rho * rho) / R(2.0)) + v_after * v_after / (R(2.0) * p.rss_brake_min_mps2)) -
           other_speed_mps * other_speed_mps / (R(2.0) * p.rss_lead_brake_max_mps2);
}

real_t rss_lateral_safe_distance_m(const Params& p, real_t other_lat_speed_mps) noexcept {
    const real_t rho = p.rss_response_time_s;
    const real_t a_lat = p.rss_lat_accel_max_mps2;
    const real_t v = abs_r(other_lat_speed_mps);
    const real_t v_after = v + a_lat * rho;
    return (p.rss_lat_margin_m + abs_r((R(2.0) * v + a_lat * rho) * rho / R(2.0))) + v_after * v_after / (R(2.0) * a_lat);
}

namespace {

// The checks with the pair geometry computed once by the caller (target present).
RuleCheck cc_driver_check_at(const Params& p, const Perception& in, const Object& o, const PairGeometry& g) noexcept {
    if (p.risk_rule == RiskRule::immediate) {
        return make_check(RuleQuantity::none, R(0.0), R(0.0), Branch::unsafe);
    }
    if (o.rel_x_m < R(0.0)) {
        return make_check(RuleQuantity::none, R(0.0), R(0.0), Branch::gate_ahead);
    }
    if (g.lat_gap_m > R(0.0)) {
        // Not yet in the ego's path: no risk perceived (the lateral wandering has not reached the ego).
        return make_check(RuleQuantity::lat_gap_m, g.lat_gap_m, R(0.0), Branch::gate_lateral);
    }
    const real_t ttc = abs_gap_over_du(g.gap_m, in.ego_speed_mps - o.speed_mps);
    if (ttc > p.cc_critical_ttc_s) {
        RuleCheck c = make_check(RuleQuantity::ttc_s, ttc, p.cc_critical_ttc_s, Branch::safe);
        c.large_ttc = 1U;
        return c;
    }
    return make_check(RuleQuantity::ttc_s, ttc, p.cc_critical_ttc_s, Branch::unsafe);
}

RuleCheck rss_check_at(const Params& p, const Perception& in, const Object& o, const PairGeometry& g) noexcept {
    if (o.rel_x_m < R(0.0)) {
        return make_check(RuleQuantity::none, R(0.0), R(0.0), Branch::gate_ahead);
    }
    const real_t d_long = rss_longitudinal_safe_distance_m(p, in.ego_speed_mps, o.speed_mps);
    // Safe when the gap is not below d_long. A d_long that is not a number (both braking limits
    // so small that both terms overflow: inf - inf, found by testing the range's corner) proves
    // nothing: then the lateral test decides, as for a gap below it.
    if (g.gap_m >= d_long) {
        return make_check(RuleQuantity::gap_m, g.gap_m, d_long, Branch::safe);
    }
    const real_t d_lat = rss_lateral_safe_distance_m(p, o.lat_speed_mps);
    if (g.lat_gap_m < d_lat) {
        return make_check(RuleQuantity::lat_gap_m, g.lat_gap_m, d_lat, Branch::unsafe);
    }
    return make_check(RuleQuantity::lat_gap_m, g.lat_gap_m, d_lat, Branch::gate_lateral);
}

RuleCheck reg157_check_at(const Params& p, const Perception& in, const Object& o, const PairGeometry& g) noexcept {
    if (p.risk_rule == RiskRule::immediate) {
        return make_check(RuleQuantity::none, R(0.0), R(0.0), Branch::unsafe);
    }
    if (o.rel_x_m < R(0.0)) {
        return make_check(RuleQuantity::none, R(0.0), R(0.0), Branch::gate_ahead);
    }
    if (g.lat_gap_m > p.reg157_lat_safe_dist_m) {
        return make_check(RuleQuantity::lat_gap_m, g.lat_gap_m, p.reg157_lat_safe_dist_m, Branch::gate_lateral);
    }
    const real_t du = in.ego_speed_mps - o.speed_mps;
    const real_t ttc = abs_gap_over_du(g.gap_m, du);
    // Reference: the time to stop the closing at reg157_decel, plus the reaction time and a 0.1 s margin.
    const real_t threshold = (du / (R(2.0) * p.reg157_decel_mps2) + p.reg157_reaction_time_s) + p.reg157_ttc_margin_s;
    return make_check(RuleQuantity::ttc_s, ttc, threshold, (ttc > threshold) ? Branch::safe : Branch::unsafe);
}

enum class RefModel : std::uint8_t { cc_driver, rss, reg157 };

/// The check of a model over every valid object (docs/models.md "Traffic: objects and target
/// selection"): unsafe if any object's check is unsafe. The deciding object: an unsafe one,
/// else one whose check ends on the CC driver's large TTC, else any evaluated one; among
/// equals the smaller bumper gap, then the lower index. One object: exactly its check.
/// (A switch, not a function pointer: the stack budget admits no indirect calls.)
struct RulePick {
    RuleCheck check;
    std::uint8_t object;
    std::uint8_t overlap;
};

RulePick checked(RefModel model, const Params& p, const Perception& in) noexcept {
    RulePick pick{};
    pick.check = no_target_check();
    pick.object = kNoObject;
    std::int32_t best_rank = -1;
    real_t best_gap = kInf;
    const detail::ObjectSpan span = detail::valid_span(in);
    for (std::size_t k = span.first; k < span.end; ++k) {
        const Object& o = in.objects[k];
        if (o.valid == 0U) {
            continue;
        }
        const PairGeometry g = pair_geometry(p, in, o);
        pick.overlap = static_cast<std::uint8_t>(pick.overlap | g.overlap);
        RuleCheck c{};
        switch (model) {
            case RefModel::cc_driver:
                c = cc_driver_check_at(p, in, o, g);
                break;
            case RefModel::rss:
                c = rss_check_at(p, in, o, g);
                break;
            default:
                c = reg157_check_at(p, in, o, g);
                break;
        }
        const std::int32_t rank = is_unsafe(c) ? 2 : ((c.large_ttc != 0U) ? 1 : 0);
        if ((rank > best_rank) || ((rank == best_rank) && (g.gap_m < best_gap))) {
            best_rank = rank;
            best_gap = g.gap_m;
            pick.check = c;
            pick.object = static_cast<std::uint8_t>(k);
        }
    }
    return pick;
}

Command base_command(const RulePick& pick) noexcept { return base_command_of(pick.check, pick.object, pick.overlap); }

}  // namespace

RuleCheck cc_driver_check(const Params& p, const Perception& in) noexcept {
    return checked(RefModel::cc_driver, p, in).check;
}

RuleCheck rss_check(const Params& p, const Perception& in) noexcept { return checked(RefModel::rss, p, in).check; }

RuleCheck reg157_check(const Params& p, const Perception& in) noexcept {
    return checked(RefModel::reg157, p, in).check;
}

// -------------------------------------------------------------- cc_driver --

namespace cc_driver {

void reset(State& state) noexcept { state = State{}; }

Command step(const Setup& setup, const Perception& in, State& state) noexcept {
    const std::uint16_t faults = detail::tick_faults(setup, in);
    if (faults != 0U) {
        return detail::failsafe_command(setup, faults);
    }
    const Params& p = setup.params;
    const RulePick pick = checked(RefModel::cc_driver, p, in);
    const RuleCheck& check = pick.check;
    Command c = base_command(pick);
    c.why.brake_demand_mps2 = p.decel_cap_mps2;
    if (is_unsafe(check)) {
        state.reacted = 1U;
        if (count_delay(setup.cc_delay_ticks, state.unsafe_ticks, c)) {
            // Annex 3: after the reaction time the deceleration rises at the jerk limit to 0.774 g,
            // starting from the release deceleration held during the reaction time.
            state.decel_mps2 = detail::ramped_decel(setup, state.decel_mps2, p.decel_cap_mps2);
        } else {
            state.decel_mps2 = p.cc_release_decel_mps2;
        }
        c.ax_mps2 = -state.decel_mps2;
    }
    c.why.reacted = state.reacted;
    return c;
}

}  // namespace cc_driver

// -------------------------------------------------------------------- rss --

namespace rss {

void reset(State& state) noexcept { state = State{}; }

Command step(const Setup& setup, const Perception& in, State& state) noexcept {
    const std::uint16_t faults = detail::tick_faults(setup, in);
    if (faults != 0U) {
        return detail::failsafe_command(setup, faults);
    }
    const Params& p = setup.params;
    const RulePick pick = checked(RefModel::rss, p, in);
    const RuleCheck& check = pick.check;
    Command c = base_command(pick);
    c.why.brake_demand_mps2 = p.decel_cap_mps2;
    if (is_unsafe(check)) {
        state.reacted = 1U;
        if (count_delay(setup.rss_delay_ticks, state.unsafe_ticks, c)) {
            // The proper response: brake, rising at the jerk limit, up to the cap.
            state.decel_mps2 = detail::ramped_decel(setup, state.decel_mps2, p.decel_cap_mps2);
            c.ax_mps2 = -state.decel_mps2;
        }
    }
    c.why.reacted = state.reacted;
    return c;
}

}  // namespace rss

// ----------------------------------------------------------------- reg157 --

namespace reg157 {

void reset(State& state) noexcept { state = State{}; }

Command step(const Setup& setup, const Perception& in, State& state) noexcept {
    const std::uint16_t faults = detail::tick_faults(setup, in);
    if (faults != 0U) {
        return detail::failsafe_command(setup, faults);
    }
    const Params& p = setup.params;
    const RulePick pick = checked(RefModel::reg157, p, in);
    const RuleCheck& check = pick.check;
    Command c = base_command(pick);
    c.why.brake_demand_mps2 = p.reg157_decel_mps2;
    if (is_unsafe(check)) {
        state.reacted = 1U;
        if (count_delay(setup.reg157_delay_ticks, state.unsafe_ticks, c)) {
            c.ax_mps2 = -p.reg157_decel_mps2;  // 5.2.5.2: full deceleration after the reaction time, no ramp
        }
    }
    c.why.reacted = state.reacted;
    return c;
}

}  // namespace reg157

}  // namespace fsmh
