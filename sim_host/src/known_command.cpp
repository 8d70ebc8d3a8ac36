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

}  // namespace

bool only_slot_zero(const fsmh::Perception& in) noexcept {
    if ((in.left_lane_free > 1U) || (in.right_lane_free > 1U)) {
        return false;
    }
    for (std::size_t k = 1U; k < fsmh::kMaxObjects; ++k) {
        if (in.objects[k].valid != 0U) {
            return false;
        }
    }
    return true;
}

namespace {

/// The values of the one object and of the ego pass the library's input check (lib/src/step_common.hpp
/// check_perception, with the range table of types.hpp) and slot 0 holds an object. NaN fails every
/// comparison, so a non-finite value is never accepted.
bool slot_zero_in_range(const fsmh::Perception& in) {
    const fsmh::Object& o = in.objects[0];
    return (o.valid == 1U) && within(in.ego_speed_mps, R(0.0), Ranges::ego_speed_max_mps) &&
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

/// The library's input check passes and the perception holds exactly one object, in slot 0.
bool one_object_in_range(const fsmh::Perception& in) { return only_slot_zero(in) && slot_zero_in_range(in); }

// controllers.cpp's values of the lateral models' stage and manoeuvre (fsm_lc::State, fsm_h::State).
constexpr std::uint8_t kStageLaneCheck = 2U;   // FSM-H brakes while it checks the lane
constexpr std::uint8_t kStageReacting = 3U;    // the stage after the delays, never left
constexpr std::uint8_t kSteerMoving = 1U;      // a manoeuvre under way
constexpr std::uint8_t kSteerCompleting = 2U;  // its latched completion

/// end_lateral_tick's count of the ticks in a stage (step_common.hpp saturating_increment).
std::int32_t counted(std::int32_t ticks) { return (ticks < fsmh::kMaxDelayTicks) ? (ticks + 1) : ticks; }

/// The JRC deceleration ramp min(prev + rise, cap, demand) (step_common.hpp ramped_decel).
real_t ramped(const fsmh::Setup& s, real_t previous_mps2, real_t demand_mps2) {
    return fsmh::min_r(fsmh::min_r(previous_mps2 + s.decel_rise_per_tick_mps2, s.params.decel_cap_mps2),
                       demand_mps2);
}

/// Eq. 6's lateral demand on a positive CFS-LC (controllers.cpp lateral_demand_escape).
real_t eq6_demand(const fsmh::Params& p, real_t cfs_lc) {
    return cfs_lc * (p.a_y_evasive_mps2 - p.a_y_comf_mps2) + p.a_y_comf_mps2;
}

/// The one object's geometry and JRC gate (pair_geometry, threat_gate): its metrics come from their
/// formulas only where the gate is open (longitudinal_metrics, lateral_candidate).
struct Threat {
    fsmh::PairGeometry g;
    fsmh::Branch gate;
    bool open() const { return gate == fsmh::Branch::ramp; }
};

Threat threat_of(const fsmh::Params& p, const fsmh::Perception& in) {
    Threat t{};
    t.g = fsmh::pair_geometry(p, in, in.objects[0]);
    t.gate = fsmh::threat_gate(p, t.g, in.ego_speed_mps, in.objects[0].speed_mps);
    return t;
}

/// PFS of the one object (longitudinal_metrics): 0 behind a closed gate.
real_t gated_pfs(const fsmh::Params& p, const fsmh::Perception& in, const Threat& t) {
    return t.open() ? fsmh::pfs_metric(p, in.ego_speed_mps, in.objects[0].speed_mps, t.g.gap_m).value : R(0.0);
}

/// controllers.cpp view_for_side for a latched side: the escape direction's sign, the ego's speed in
/// it and the distance left to the clearance.
struct EscapeView {
    real_t sign;
    real_t speed_mps;
    real_t remaining_m;
};

EscapeView escape_view(const fsmh::Params& p, const fsmh::Perception& in, std::int8_t side) {
    EscapeView v{};
    v.sign = (side > 0) ? R(1.0) : R(-1.0);
    const real_t y_escape = in.ego_lat_pos_m * v.sign;
    v.speed_mps = in.ego_lat_speed_mps * v.sign;
    v.remaining_m = fsmh::max_r(R(0.0), p.lat_clearance_m - y_escape);
    return v;
}

/// lateral_candidate's positive CFS-LC of the one object for a view: from its formula where the gate
/// is open (at lateral rest with the whole clearance ahead, from the Setup's times), else the gate's
/// zero (unused_metric(gate)).
fsmh::Metric positive_cfs_lc(const fsmh::Setup& setup, const fsmh::Perception& in, const Threat& t,
                             const EscapeView& v) {
    const fsmh::Params& p = setup.params;
    fsmh::Metric m{};
    m.branch = t.gate;
    if (t.open()) {
        const real_t u = in.objects[0].speed_mps;
        const bool rest = (v.speed_mps <= R(0.0)) && !(v.remaining_m < p.lat_clearance_m) &&
                          !(v.remaining_m > p.lat_clearance_m);
        m = rest ? fsmh::cfs_lc_positive_metric_with_times(p, in.ego_speed_mps, u, t.g.gap_m, v.remaining_m,
                                                           setup.t_reach_rest_comf_s, setup.t_reach_rest_evasive_s)
                 : fsmh::cfs_lc_positive_metric(p, in.ego_speed_mps, u, t.g.gap_m, v.remaining_m, v.speed_mps);
    }
    return m;
}

}  // namespace

bool fsm_braking_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm::State& state,
                         fsmh::Command& out) noexcept {
    return only_slot_zero(in) && fsm_braking_command_slot_zero(setup, in, state, out);
}

bool fsm_braking_command_slot_zero(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm::State& state,
                                   fsmh::Command& out) noexcept {
    if ((setup.valid == 0U) || (state.unsafe_ticks < setup.tau_ticks) || !slot_zero_in_range(in)) {
        return false;
    }
    const fsmh::Params& p = setup.params;
    // controllers.cpp longitudinal_metrics with one object: PFS and CFS from their formulas where the
    // JRC gate is open (ramp), else 0.
    // (pair_geometry and threat_gate called directly: through threat_of() this, the hottest of the
    // four functions, cost 13 instructions a call more in copies.)
    const fsmh::Object& o = in.objects[0];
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
        state.decel_mps2 = ramped(setup, state.decel_mps2, demand);
        out.ax_mps2 = -state.decel_mps2;
        out.phase = fsmh::Phase::braking;
    } else {
        out.ax_mps2 = R(0.0);
        out.phase = fsmh::Phase::nominal;
    }
    return true;
}

namespace {

/// Which longitudinal-side metric a lateral model reports: FSM-LC its PFS-LC, FSM-H its PFS.
enum class LateralModel : std::uint8_t { fsm_lc, fsm_h };

/// The part of a steering tick that FSM-LC and FSM-H share (controllers.cpp begin_lateral_tick,
/// lateral_tick_view, steer_escape, end_lateral_tick), for a state in stage reacting with a
/// manoeuvre under way (moving towards the clearance, or completing it) under the latched completion
/// and the step command: false when the tick is not one this computes (see
/// fsm_lc_evasive_command); nothing is written then.
template <typename LateralState>
bool steering_tick(const fsmh::Setup& setup, const fsmh::Perception& in, LateralState& state, LateralModel model,
                   fsmh::Command& out) {
    const fsmh::Params& p = setup.params;
    const bool completing = (state.steering == kSteerCompleting);
    if ((setup.valid == 0U) || (p.lat_completion_latched == 0U) || (p.lat_jerk_limited != 0U) ||
        (state.stage != kStageReacting) || (!completing && (state.steering != kSteerMoving)) ||
        (state.escape_sign == 0) || !one_object_in_range(in)) {
        return false;
    }
    const EscapeView v = escape_view(p, in, state.escape_sign);
    // lateral_metrics: under way, the completion metric (from the jerk-limited command's acceleration:
    // 0 with the step command) is the CFS-LC reported once latched or once negative; update_steering
    // then latches it, and ends it once v is at most lat_stop_speed_mps (begin_lateral_tick too): a
    // tick that could end the manoeuvre is left to the controller.
    const fsmh::Metric completion =
        fsmh::cfs_lc_completion_metric(p, v.remaining_m, v.speed_mps, state.lat_accel_mps2 * v.sign);
    const bool to_completion = completing || (completion.value < R(0.0));
    if (to_completion && !(v.speed_mps > p.lat_stop_speed_mps)) {
        return false;
    }
    // pick_lateral with one object: PFS-LC (FSM-LC) and the positive CFS-LC where the gate is open,
    // else 0; the positive CFS-LC is not computed during a latched completion.
    const Threat t = threat_of(p, in);
    real_t a = R(0.0);
    fsmh::Metric cfs_lc = completion;
    if (to_completion) {
        // steer_escape -> lateral_demand_escape, latched: a = -completion_decel = -min(b, a_y_evasive,
        // v/dt), b = v^2 / (2 D_rem + v dt).
        const real_t b = (v.speed_mps * v.speed_mps) / ((R(2.0) * v.remaining_m) + (v.speed_mps * p.dt_s));
        a = -fsmh::min_r(fsmh::min_r(b, p.a_y_evasive_mps2), v.speed_mps / p.dt_s);
        cfs_lc.branch = fsmh::Branch::completion;
        state.steering = kSteerCompleting;
    } else {
        cfs_lc = positive_cfs_lc(setup, in, t, v);
        if (cfs_lc.value < R(0.0)) {
            return false;  // not a value the positive branch gives: left to the controller
        }
    }
    const real_t pfs_lc =
        ((model == LateralModel::fsm_lc) && t.open())
            ? fsmh::pfs_lc_metric(setup, in.ego_speed_mps, in.objects[0].speed_mps, t.g.gap_m).value
            : R(0.0);
    if (!to_completion) {
        // lateral_demand_escape, not latched: eq. 6 on a positive CFS-LC, else PFS-LC a_comf (0 for
        // FSM-H, which has none) while there is something to clear.
        if (cfs_lc.value > R(0.0)) {
            a = eq6_demand(p, cfs_lc.value);
        } else if (v.remaining_m > R(0.0)) {
            a = pfs_lc * p.a_y_comf_mps2;
        } else {
            // nothing left to clear: no lateral demand
        }
    }
    if (model == LateralModel::fsm_lc) {
        out.why.pfs_lc.value = pfs_lc;
    } else {
        out.why.pfs.value = gated_pfs(p, in, t);
    }
    out.why.cfs_lc.value = cfs_lc.value;
    out.why.cfs_lc.branch = cfs_lc.branch;
    out.ax_mps2 = R(0.0);
    out.ay_mps2 = a * v.sign;
    out.phase = fsmh::Phase::evasive;
    out.why.lat_remaining_m = v.remaining_m;
    state.reacted = 1U;
    state.stage_ticks = counted(state.stage_ticks);
    return true;
}

}  // namespace

bool fsm_lc_evasive_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_lc::State& state,
                            fsmh::Command& out) noexcept {
    return steering_tick(setup, in, state, LateralModel::fsm_lc, out);
}

bool fsm_h_evasive_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_h::State& state,
                           fsmh::Command& out) noexcept {
    // fsm_h::step: PFS by longitudinal_metrics (steering_tick), eq. 7's braking not applied while
    // steering (fsm_h_reacting: decel 0, no FSM-like braking).
    if (!steering_tick(setup, in, state, LateralModel::fsm_h, out)) {
        return false;
    }
    state.decel_mps2 = R(0.0);
    state.fsm_like = 0U;
    return true;
}

bool fsm_h_braking_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_h::State& state,
                           fsmh::Command& out) noexcept {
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
    // longitudinal_metrics (PFS) and pick_lateral (the positive CFS-LC; FSM-H has no PFS-LC), both 0
    // behind a closed gate.
    const EscapeView v = escape_view(p, in, state.escape_sign);
    const Threat t = threat_of(p, in);
    const fsmh::Metric cfs_lc = positive_cfs_lc(setup, in, t, v);
    if (cfs_lc.value < R(0.0)) {
        return false;  // not a value the positive branch gives: left to the controller
    }
    const real_t pfs = gated_pfs(p, in, t);
    out.ax_mps2 = R(0.0);
    out.ay_mps2 = R(0.0);
    out.phase = lane_check ? fsmh::Phase::lane_check : fsmh::Phase::nominal;
    bool brake = lane_check;  // fsm_h::step: it brakes while it checks the lane (Fig. 3)
    if (!lane_check) {
        // fsm_h_reacting, neither committed to FSM-like braking nor blocked: steer_escape's demand
        // (eq. 6; no PFS-LC term for FSM-H) starts the manoeuvre where there is something to clear
        // (escape_demand), braking removed; else eq. 7 while PFS > 0.
        const bool short_of_target =
            (p.lat_completion_latched == 0U) || (v.remaining_m > (p.lat_stop_speed_mps * p.dt_s));
        const real_t a = (cfs_lc.value > R(0.0)) ? eq6_demand(p, cfs_lc.value) : R(0.0);
        if (short_of_target && (a > R(0.0))) {
            state.steering = kSteerMoving;
            out.phase = fsmh::Phase::evasive;
            out.ay_mps2 = a * v.sign;
            state.decel_mps2 = R(0.0);
            state.reacted = 1U;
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
        state.reacted = 1U;
        state.decel_mps2 = (p.fsm_h_brake_rise_limited != 0U) ? ramped(setup, state.decel_mps2, demand) : demand;
        out.ax_mps2 = -state.decel_mps2;
    }
    out.why.pfs.value = pfs;
    out.why.cfs_lc.value = cfs_lc.value;
    out.why.cfs_lc.branch = cfs_lc.branch;
    out.why.lat_remaining_m = v.remaining_m;
    state.stage_ticks = counted(state.stage_ticks);
    return true;
}

}  // namespace fsmh_sim
