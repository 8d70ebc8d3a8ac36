// fsmh-sim — controller commands computed by the fast path (see known_command.hpp).
#include "fsmh_sim/known_command.hpp"

#include "fsmh/metrics.hpp"
#include "fsmh/params.hpp"

namespace fsmh_sim {

namespace {

using fsmh::real_t;
using fsmh::R;
using Ranges = fsmh::InputRanges;

bool within(real_t v, real_t lo, real_t hi) { return (v >= lo) && (v <= hi); }

/// The library's input check (lib/src/step_common.hpp check_perception, with the range table of
/// types.hpp) passes, and the perception holds exactly one object, in slot 0. NaN fails every
/// comparison, so a non-finite value is never accepted.
bool one_object_in_range(const fsmh::Perception& in) {
    if ((in.left_lane_free > 1U) || (in.right_lane_free > 1U) || (in.objects[0].valid != 1U)) {
        return false;
    }
    for (std::size_t k = 1U; k < fsmh::kMaxObjects; ++k) {
        if (in.objects[k].valid != 0U) {
            return false;
        }
    }
    const fsmh::Object& o = in.objects[0];
    return within(in.ego_speed_mps, R(0.0), Ranges::ego_speed_max_mps) &&
           within(in.ego_accel_mps2, -Ranges::ego_accel_abs_max_mps2, Ranges::ego_accel_abs_max_mps2) &&
           within(in.ego_lat_pos_m, -Ranges::ego_lat_pos_abs_max_m, Ranges::ego_lat_pos_abs_max_m) &&
           within(in.ego_lat_speed_mps, -Ranges::lat_speed_abs_max_mps, Ranges::lat_speed_abs_max_mps) &&
           within(o.rel_x_m, -Ranges::rel_x_abs_max_m, Ranges::rel_x_abs_max_m) &&
           within(o.rel_y_m, -Ranges::rel_y_abs_max_m, Ranges::rel_y_abs_max_m) &&
           within(o.speed_mps, R(0.0), Ranges::target_speed_max_mps) &&
           within(o.lat_speed_mps, -Ranges::lat_speed_abs_max_mps, Ranges::lat_speed_abs_max_mps) &&
           (o.length_m > R(0.0)) && !(o.length_m > Ranges::length_max_m) && (o.width_m > R(0.0)) &&
           !(o.width_m > Ranges::width_max_m);
}

}  // namespace

bool fsm_braking_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm::State& state,
                         fsmh::Command& out) noexcept {
    if ((setup.valid == 0U) || (state.unsafe_ticks < setup.tau_ticks) || !one_object_in_range(in)) {
        return false;
    }
    const fsmh::Params& p = setup.params;
    const fsmh::Object& o = in.objects[0];
    // controllers.cpp longitudinal_metrics with one object: PFS and CFS from their formulas where the
    // JRC gate is open (ramp), else 0.
    const fsmh::PairGeometry g = fsmh::pair_geometry(p, in, o);
    real_t pfs = R(0.0);
    real_t cfs = R(0.0);
    if (fsmh::threat_gate(p, g, in.ego_speed_mps, o.speed_mps) == fsmh::Branch::ramp) {
        pfs = fsmh::pfs_metric(p, in.ego_speed_mps, o.speed_mps, g.gap_m).value;
        cfs = fsmh::cfs_metric(p, in.ego_speed_mps, o.speed_mps, in.ego_accel_mps2, g.gap_m).value;
    }
    out.why.pfs.value = pfs;
    out.why.cfs.value = cfs;
    // fsm::step past tau (JRC: unsafe if PFS + CFS != 0): an unsafe tick brakes with eq. 3's demand
    // b = CFS (b_max - b_comf) + b_comf if CFS != 0, else PFS b_comf (controllers.cpp fsm_demand),
    // through the JRC ramp min(prev + rise, cap, demand) (step_common.hpp ramped_decel); a safe one
    // commands nothing and keeps the deceleration.
    if ((pfs > R(0.0)) || (cfs > R(0.0))) {
        const real_t demand = (cfs > R(0.0)) ? (cfs * (p.fsm_demand_b_max_mps2 - p.b_comf_mps2) + p.b_comf_mps2)
                                             : (pfs * p.b_comf_mps2);
        state.reacted = 1U;
        state.decel_mps2 =
            fsmh::min_r(fsmh::min_r(state.decel_mps2 + setup.decel_rise_per_tick_mps2, p.decel_cap_mps2), demand);
        out.ax_mps2 = -state.decel_mps2;
        out.phase = fsmh::Phase::braking;
    } else {
        out.ax_mps2 = R(0.0);
        out.phase = fsmh::Phase::nominal;
    }
    return true;
}

namespace {

/// The part of a steering tick that FSM-LC and FSM-H share (controllers.cpp begin_lateral_tick,
/// lateral_tick_view, steer_escape, end_lateral_tick), for a state in stage reacting with a
/// manoeuvre under way (moving towards the clearance, or completing it) under the latched completion
/// and the step command: false when the tick is not one this computes (see
/// fsm_lc_evasive_command). PFS-LC is FSM-LC's only (`with_pfs_lc`).
template <typename LateralState>
bool steering_tick(const fsmh::Setup& setup, const fsmh::Perception& in, LateralState& state, bool with_pfs_lc,
                   fsmh::Command& out) {
    constexpr std::uint8_t kStageReacting = 3U;    // controllers.cpp: the stage after the delays
    constexpr std::uint8_t kSteerMoving = 1U;      // controllers.cpp: the manoeuvre under way
    constexpr std::uint8_t kSteerCompleting = 2U;  // controllers.cpp: its latched completion
    const fsmh::Params& p = setup.params;
    const bool completing = (state.steering == kSteerCompleting);
    if ((setup.valid == 0U) || (p.lat_completion_latched == 0U) || (p.lat_jerk_limited != 0U) ||
        (state.stage != kStageReacting) || (!completing && (state.steering != kSteerMoving)) ||
        (state.escape_sign == 0) || !one_object_in_range(in)) {
        return false;
    }
    // controllers.cpp view_for_side for the latched side.
    const real_t sign = (state.escape_sign > 0) ? R(1.0) : R(-1.0);
    const real_t y_escape = in.ego_lat_pos_m * sign;
    const real_t speed_escape = in.ego_lat_speed_mps * sign;
    const real_t remaining = fsmh::max_r(R(0.0), p.lat_clearance_m - y_escape);
    // lateral_metrics: under way, the completion metric (from the jerk-limited command's acceleration:
    // 0 with the step command) is the CFS-LC reported once latched or once negative; update_steering
    // then latches it, and ends it once v is at most lat_stop_speed_mps (begin_lateral_tick too): a
    // tick that could end the manoeuvre is left to the controller.
    const fsmh::Metric completion =
        fsmh::cfs_lc_completion_metric(p, remaining, speed_escape, state.lat_accel_mps2 * sign);
    const bool to_completion = completing || (completion.value < R(0.0));
    if (to_completion && !(speed_escape > p.lat_stop_speed_mps)) {
        return false;
    }
    // pick_lateral with one object: PFS-LC (FSM-LC) and the positive CFS-LC from their formulas where
    // the gate is open (lateral_candidate; at lateral rest with the whole clearance ahead the Setup's
    // times), else 0; the positive CFS-LC is not computed during a latched completion.
    const fsmh::Object& o = in.objects[0];
    const fsmh::PairGeometry g = fsmh::pair_geometry(p, in, o);
    const fsmh::Branch gate = fsmh::threat_gate(p, g, in.ego_speed_mps, o.speed_mps);
    const bool threatening = (gate == fsmh::Branch::ramp);
    real_t pfs_lc = R(0.0);
    if (with_pfs_lc && threatening) {
        pfs_lc = fsmh::pfs_lc_metric(setup, in.ego_speed_mps, o.speed_mps, g.gap_m).value;
    }
    real_t a = R(0.0);
    if (to_completion) {
        // steer_escape -> lateral_demand_escape, latched: a = -completion_decel = -min(b, a_y_evasive,
        // v/dt), b = v^2 / (2 D_rem + v dt).
        const real_t b = (speed_escape * speed_escape) / ((R(2.0) * remaining) + (speed_escape * p.dt_s));
        a = -fsmh::min_r(fsmh::min_r(b, p.a_y_evasive_mps2), speed_escape / p.dt_s);
        out.why.cfs_lc.value = completion.value;
        out.why.cfs_lc.branch = fsmh::Branch::completion;
        state.steering = kSteerCompleting;
    } else {
        fsmh::Metric positive{};  // gated: the metric's zero (lateral_candidate's unused_metric)
        positive.branch = gate;
        if (threatening) {
            const bool rest = (speed_escape <= R(0.0)) && !(remaining < p.lat_clearance_m) &&
                              !(remaining > p.lat_clearance_m);
            positive = rest ? fsmh::cfs_lc_positive_metric_with_times(p, in.ego_speed_mps, o.speed_mps, g.gap_m,
                                                                      remaining, setup.t_reach_rest_comf_s,
                                                                      setup.t_reach_rest_evasive_s)
                            : fsmh::cfs_lc_positive_metric(p, in.ego_speed_mps, o.speed_mps, g.gap_m, remaining,
                                                           speed_escape);
        }
        // lateral_demand_escape, not latched: eq. 6 on a positive CFS-LC (a negative one is the
        // completion's, above), else PFS-LC a_comf while there is something to clear.
        const real_t cfs_lc = positive.value;
        if (cfs_lc > R(0.0)) {
            a = cfs_lc * (p.a_y_evasive_mps2 - p.a_y_comf_mps2) + p.a_y_comf_mps2;
        } else if (cfs_lc < R(0.0)) {
            return false;  // not a value the positive branch gives: left to the controller
        } else if (remaining > R(0.0)) {
            a = pfs_lc * p.a_y_comf_mps2;
        } else {
            // nothing left to clear: no lateral demand
        }
        out.why.cfs_lc.value = positive.value;
        out.why.cfs_lc.branch = positive.branch;
    }
    if (with_pfs_lc) {
        out.why.pfs_lc.value = pfs_lc;
    }
    out.ax_mps2 = R(0.0);
    out.ay_mps2 = a * sign;
    out.phase = fsmh::Phase::evasive;
    out.why.lat_remaining_m = remaining;
    state.reacted = 1U;
    state.stage_ticks = (state.stage_ticks < fsmh::kMaxDelayTicks) ? (state.stage_ticks + 1) : state.stage_ticks;
    return true;
}

}  // namespace

bool fsm_lc_evasive_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_lc::State& state,
                            fsmh::Command& out) noexcept {
    fsmh::fsm_lc::State next = state;
    if (!steering_tick(setup, in, next, true, out)) {
        return false;
    }
    state = next;
    return true;
}

bool fsm_h_evasive_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_h::State& state,
                           fsmh::Command& out) noexcept {
    // fsm_h::step: PFS by longitudinal_metrics (one object: its formula where the gate is open, else
    // 0), eq. 7's braking not applied while steering (fsm_h_reacting: decel 0, no FSM-like braking).
    // The lateral part works on a copy of the state: a refusal changes nothing.
    const fsmh::Object& o = in.objects[0];
    const fsmh::Params& p = setup.params;
    fsmh::fsm_h::State next = state;
    if (!steering_tick(setup, in, next, false, out)) {
        return false;
    }
    const fsmh::PairGeometry g = fsmh::pair_geometry(p, in, o);
    real_t pfs = R(0.0);
    if (fsmh::threat_gate(p, g, in.ego_speed_mps, o.speed_mps) == fsmh::Branch::ramp) {
        pfs = fsmh::pfs_metric(p, in.ego_speed_mps, o.speed_mps, g.gap_m).value;
    }
    out.why.pfs.value = pfs;
    next.decel_mps2 = R(0.0);
    next.fsm_like = 0U;
    state = next;
    return true;
}

bool fsm_h_braking_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_h::State& state,
                           fsmh::Command& out) noexcept {
    constexpr std::uint8_t kStageLaneCheck = 2U;  // controllers.cpp: FSM-H brakes while it checks the lane
    constexpr std::uint8_t kStageReacting = 3U;
    constexpr std::uint8_t kSteerMoving = 1U;
    const fsmh::Params& p = setup.params;
    const bool lane_check = (state.stage == kStageLaneCheck) && (state.stage_ticks < setup.lane_check_ticks);
    if ((setup.valid == 0U) || (p.lat_jerk_limited != 0U) || (state.steering != 0U) || (state.fsm_like != 0U) ||
        (state.escape_sign == 0) || (!lane_check && (state.stage != kStageReacting)) || !one_object_in_range(in)) {
        return false;
    }
    // The escape side's lane flag: with the one object the lateral threat itself, which side_free does
    // not count as an obstacle of that side, the side is free exactly when its lane is.
    const std::uint8_t lane_free = (state.escape_sign > 0) ? in.left_lane_free : in.right_lane_free;
    if (lane_free == 0U) {
        return false;  // blocked: no_side_free and the FSM-like braking decide
    }
    const real_t sign = (state.escape_sign > 0) ? R(1.0) : R(-1.0);
    const real_t y_escape = in.ego_lat_pos_m * sign;
    const real_t speed_escape = in.ego_lat_speed_mps * sign;
    const real_t remaining = fsmh::max_r(R(0.0), p.lat_clearance_m - y_escape);
    // longitudinal_metrics (PFS) and pick_lateral (the positive CFS-LC; FSM-H has no PFS-LC), both 0
    // behind a closed gate.
    const fsmh::Object& o = in.objects[0];
    const fsmh::PairGeometry g = fsmh::pair_geometry(p, in, o);
    const fsmh::Branch gate = fsmh::threat_gate(p, g, in.ego_speed_mps, o.speed_mps);
    real_t pfs = R(0.0);
    fsmh::Metric cfs_lc{};
    cfs_lc.branch = gate;
    if (gate == fsmh::Branch::ramp) {
        pfs = fsmh::pfs_metric(p, in.ego_speed_mps, o.speed_mps, g.gap_m).value;
        const bool rest = (speed_escape <= R(0.0)) && !(remaining < p.lat_clearance_m) &&
                          !(remaining > p.lat_clearance_m);
        cfs_lc = rest ? fsmh::cfs_lc_positive_metric_with_times(p, in.ego_speed_mps, o.speed_mps, g.gap_m, remaining,
                                                                setup.t_reach_rest_comf_s, setup.t_reach_rest_evasive_s)
                      : fsmh::cfs_lc_positive_metric(p, in.ego_speed_mps, o.speed_mps, g.gap_m, remaining,
                                                     speed_escape);
    }
    if (cfs_lc.value < R(0.0)) {
        return false;  // not a value the positive branch gives: left to the controller
    }
    fsmh::fsm_h::State next = state;
    out.ax_mps2 = R(0.0);
    out.ay_mps2 = R(0.0);
    out.phase = lane_check ? fsmh::Phase::lane_check : fsmh::Phase::nominal;
    bool brake = lane_check;  // fsm_h::step: it brakes while it checks the lane (Fig. 3)
    if (!lane_check) {
        // fsm_h_reacting, neither committed to FSM-like braking nor blocked: steer_escape's demand
        // (eq. 6; no PFS-LC term for FSM-H) starts the manoeuvre where there is something to clear
        // (escape_demand), braking removed; else eq. 7 while PFS > 0.
        const bool short_of_target =
            (p.lat_completion_latched == 0U) || (remaining > (p.lat_stop_speed_mps * p.dt_s));
        const real_t a = (cfs_lc.value > R(0.0)) ? (cfs_lc.value * (p.a_y_evasive_mps2 - p.a_y_comf_mps2) +
                                                    p.a_y_comf_mps2)
                                                 : R(0.0);
        if (short_of_target && (a > R(0.0))) {
            next.steering = kSteerMoving;
            out.phase = fsmh::Phase::evasive;
            out.ay_mps2 = a * sign;
            next.decel_mps2 = R(0.0);
            next.reacted = 1U;
        } else if (pfs > R(0.0)) {
            out.phase = fsmh::Phase::braking;
            brake = true;
        } else {
            // the threat gone: nominal, no re-acceleration
        }
    }
    if (brake) {
        // Eq. 7: a_x = -PFS b_comf, at once or through the JRC ramp (fsm_h_brake_rise_limited).
        const real_t demand = pfs * p.b_comf_mps2;
        next.reacted = 1U;
        next.decel_mps2 = (p.fsm_h_brake_rise_limited != 0U)
                              ? fsmh::min_r(fsmh::min_r(next.decel_mps2 + setup.decel_rise_per_tick_mps2,
                                                        p.decel_cap_mps2),
                                            demand)
                              : demand;
        out.ax_mps2 = -next.decel_mps2;
    }
    out.why.pfs.value = pfs;
    out.why.cfs_lc.value = cfs_lc.value;
    out.why.cfs_lc.branch = cfs_lc.branch;
    out.why.lat_remaining_m = remaining;
    next.stage_ticks = (next.stage_ticks < fsmh::kMaxDelayTicks) ? (next.stage_ticks + 1) : next.stage_ticks;
    state = next;
    return true;
}

}  // namespace fsmh_sim
