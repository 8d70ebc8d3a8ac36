// fsmh — the FSM, FSM-LC and FSM-H controllers (shape and fail-safe in controllers.hpp).
#include "fsmh/controllers.hpp"

#include "fsmh/kinematics.hpp"
#include "step_common.hpp"

namespace fsmh {

namespace {

using detail::failsafe_command;
using detail::ramped_decel;
using detail::saturating_increment;
using detail::set_failsafe;
using detail::tick_faults;
using detail::unused_metric;

bool nonzero(real_t v) noexcept { return (v > R(0.0)) || (v < R(0.0)); }

// --------------------------------------------------- longitudinal metrics --

/// PFS (and optionally CFS) with the JRC gate. Fills why.pfs / why.cfs.
void longitudinal_metrics(const Params& p, const Perception& in, bool with_cfs, Explanation& why) noexcept {
    if (in.target_present == 0U) {
        why.pfs = unused_metric(Branch::no_target);
        why.cfs = unused_metric(with_cfs ? Branch::no_target : Branch::not_evaluated);
        return;
    }
    const PairGeometry g = pair_geometry(p, in);
    why.overlap = g.overlap;
    const Branch gate = threat_gate(p, g, in.ego_speed_mps, in.target_speed_mps);
    if (gate != Branch::ramp) {
        why.pfs = unused_metric(gate);
        why.pfs.dist_m = g.gap_m;
        why.cfs = unused_metric(with_cfs ? gate : Branch::not_evaluated);
        why.cfs.dist_m = g.gap_m;
        return;
    }
    why.pfs = pfs_metric(p, in.ego_speed_mps, in.target_speed_mps, g.gap_m);
    why.cfs = with_cfs ? cfs_metric(p, in.ego_speed_mps, in.target_speed_mps, in.ego_accel_mps2, g.gap_m)
                       : unused_metric(Branch::not_evaluated);
}

// -------------------------------------------------------- lateral metrics --

// Steering sub-states of a lateral manoeuvre, shared by FSM-LC and FSM-H:
// moving towards the clearance target, then completing (v_y back to 0).
constexpr std::uint8_t kSteerNone = 0U;
constexpr std::uint8_t kSteerMoving = 1U;
constexpr std::uint8_t kSteerCompleting = 2U;

/// The latched completion (Params::lat_completion_latched) is in force for this manoeuvre.
bool completion_latched(const Params& p, std::uint8_t steering) noexcept {
    return (p.lat_completion_latched != 0U) && (steering == kSteerCompleting);
}

struct LateralView {
    std::int8_t escape_sign;   ///< +1 left, -1 right
    real_t speed_escape_mps;   ///< ego lateral speed in the escape direction
    real_t remaining_m;        ///< D_rem
    bool blocked;              ///< the escape-side lane is not free
};

/// Escape away from the target's side (docs/models.md [decision]); latched at the trigger.
std::int8_t candidate_escape_sign(const Params& p, const Perception& in) noexcept {
    if (in.target_present == 1U) {
        if (in.target_rel_y_m > R(0.0)) {
            return -1;
        }
        if (in.target_rel_y_m < R(0.0)) {
            return 1;
        }
    }
    return p.escape_side_if_centred;
}

LateralView lateral_view(const Params& p, const Perception& in, std::int8_t latched_sign) noexcept {
    LateralView v{};
    v.escape_sign = (latched_sign != 0) ? latched_sign : candidate_escape_sign(p, in);
    const real_t sign = (v.escape_sign > 0) ? R(1.0) : R(-1.0);
    const real_t y_escape = in.ego_lat_pos_m * sign;
    v.speed_escape_mps = in.ego_lat_speed_mps * sign;
    v.remaining_m = max_r(R(0.0), p.lat_clearance_m - y_escape);
    const std::uint8_t lane_free = (v.escape_sign > 0) ? in.left_lane_free : in.right_lane_free;
    v.blocked = (lane_free == 0U);
    return v;
}

/// PFS-LC (optional), CFS-LC positive, and the completion branch while steering.
/// The negative (completion) branch takes precedence (docs/models.md FSM-LC); once a
/// latched completion is under way it is the CFS-LC reported, whatever its value.
void lateral_metrics(const Setup& s, const Perception& in, const LateralView& lat, std::uint8_t steering,
                     bool with_pfs_lc, Explanation& why) noexcept {
    const Params& p = s.params;
    why.lat_remaining_m = lat.remaining_m;
    why.escape_sign = lat.escape_sign;
    why.escape_blocked = lat.blocked ? 1U : 0U;
    why.pfs_lc = unused_metric(Branch::not_evaluated);
    why.cfs_lc = unused_metric(Branch::no_target);
    if (in.target_present == 1U) {
        const PairGeometry g = pair_geometry(p, in);
        why.overlap = g.overlap;
        const Branch gate = threat_gate(p, g, in.ego_speed_mps, in.target_speed_mps);
        if (gate != Branch::ramp) {
            why.cfs_lc = unused_metric(gate);
            why.cfs_lc.dist_m = g.gap_m;
            if (with_pfs_lc) {
                why.pfs_lc = unused_metric(gate);
                why.pfs_lc.dist_m = g.gap_m;
            }
        } else {
            why.cfs_lc = cfs_lc_positive_metric(p, in.ego_speed_mps, in.target_speed_mps, g.gap_m, lat.remaining_m,
                                                lat.speed_escape_mps);
            if (with_pfs_lc) {
                why.pfs_lc = pfs_lc_metric(s, in.ego_speed_mps, in.target_speed_mps, g.gap_m);
            }
        }
    } else if (with_pfs_lc) {
        why.pfs_lc = unused_metric(Branch::no_target);
    } else {
        // no target and no PFS-LC: nothing more to fill
    }
    if (steering != kSteerNone) {
        why.lat_stop_comf_m = lateral_stop_distance_m(lat.speed_escape_mps, p.a_y_comf_mps2, p.lat_jerk_mps3);
        why.lat_stop_evasive_m = lateral_stop_distance_m(lat.speed_escape_mps, p.a_y_evasive_mps2, p.lat_jerk_mps3);
        const Metric completion = cfs_lc_completion_metric(p, lat.remaining_m, lat.speed_escape_mps);
        if (completion_latched(p, steering)) {
            why.cfs_lc = completion;
            why.cfs_lc.branch = Branch::completion;
        } else if (completion.value < R(0.0)) {
            why.cfs_lc = completion;
        } else {
            // completion not (yet) needed: CFS-LC stays the positive branch
        }
    }
}

/// The latched completion's deceleration [decision, docs/models.md "Completion"]: the
/// constant b that brings the escape-direction speed v to 0 exactly at the clearance
/// target when applied tick by tick (v <- v - b dt, then y <- y + v dt: the ego covers
/// v^2/(2b) - v dt/2 before it stops), b = v^2 / (2 D_rem + v dt). Recomputed every tick,
/// it stays constant while the ego follows it. At most a_y_evasive, and never more than
/// v/dt, so that v_y is not reversed (b <= v/dt holds already but for rounding).
/// Called only while completing, where v > lat_stop_speed_mps > 0.
real_t completion_decel(const Params& p, const LateralView& lat) noexcept {
    const real_t v = lat.speed_escape_mps;
    const real_t b = (v * v) / ((R(2.0) * lat.remaining_m) + (v * p.dt_s));
    return min_r(min_r(b, p.a_y_evasive_mps2), v / p.dt_s);
}

/// Eq. 6 / eq. 8: a_y = CFS_LC (a_ev - a_comf) + sign(CFS_LC) a_comf if CFS_LC != 0,
/// else PFS_LC a_comf (FSM-H passes pfs_lc = 0). In the escape direction.
/// PFS-LC steering stops once nothing is left to clear [decision], and the
/// completion never reverses the lateral speed within one tick [decision]. A latched
/// completion commands completion_decel() instead, whatever CFS-LC says.
real_t lateral_demand_escape(const Params& p, const Explanation& why, real_t pfs_lc_value, const LateralView& lat,
                             std::uint8_t steering) noexcept {
    const real_t cfs_lc = why.cfs_lc.value;
    real_t a = R(0.0);
    if (completion_latched(p, steering)) {
        a = -completion_decel(p, lat);
    } else if (cfs_lc > R(0.0)) {
        a = cfs_lc * (p.a_y_evasive_mps2 - p.a_y_comf_mps2) + p.a_y_comf_mps2;
    } else if (cfs_lc < R(0.0)) {
        a = cfs_lc * (p.a_y_evasive_mps2 - p.a_y_comf_mps2) - p.a_y_comf_mps2;
        a = max_r(a, -lat.speed_escape_mps / p.dt_s);
    } else if (lat.remaining_m > R(0.0)) {
        a = pfs_lc_value * p.a_y_comf_mps2;
    } else {
        // nothing left to clear: no lateral demand (a stays 0)
    }
    return a;
}

// Reaction stages, shared by FSM-LC and FSM-H.
constexpr std::uint8_t kStageIdle = 0U;
constexpr std::uint8_t kStageTau = 1U;
constexpr std::uint8_t kStageLaneCheck = 2U;
constexpr std::uint8_t kStageReacting = 3U;

/// Advance the delay stages at the start of a tick (transitions happen at tick
/// boundaries: the trigger tick is the first tau tick).
void advance_stage(const Setup& s, bool active, std::uint8_t& stage, std::int32_t& stage_ticks) noexcept {
    if ((stage == kStageIdle) && active) {
        stage = kStageTau;
        stage_ticks = 0;
    }
    if ((stage == kStageTau) && (stage_ticks >= s.tau_ticks)) {
        stage = kStageLaneCheck;
        stage_ticks = 0;
    }
    if ((stage == kStageLaneCheck) && (stage_ticks >= s.lane_check_ticks)) {
        stage = kStageReacting;
        stage_ticks = 0;
    }
}

std::int32_t ticks_left_in_stage(const Setup& s, std::uint8_t stage, std::int32_t stage_ticks) noexcept {
    if (stage == kStageTau) {
        return s.tau_ticks - stage_ticks;
    }
    if (stage == kStageLaneCheck) {
        return s.lane_check_ticks - stage_ticks;
    }
    return 0;
}

/// Update the steering sub-state from this tick's CFS-LC: the completion branch starts
/// the completion, which ends once v_y is back to (almost) 0.
void update_steering(const Params& p, const Explanation& why, const LateralView& lat, std::uint8_t& steering) noexcept {
    if (why.cfs_lc.branch == Branch::completion) {
        steering = kSteerCompleting;
    }
    if ((steering == kSteerCompleting) && (lat.speed_escape_mps <= p.lat_stop_speed_mps)) {
        steering = kSteerNone;  // aligned again: v_y back to (almost) 0
    }
}

/// The part of a tick that FSM-LC and FSM-H share before their reactions: the
/// lateral view and metrics (why.pfs must already be filled: FSM-H's PFS, or
/// not evaluated for FSM-LC), the trigger (PFS for FSM-H or PFS-LC for FSM-LC
/// positive, or CFS-LC non-zero), the delay stages with the escape side latched
/// at the trigger, and the phase of the delay stages (nominal when idle or reacting).
template <typename LateralState>
LateralView begin_lateral_tick(const Setup& s, const Perception& in, bool with_pfs_lc, LateralState& state,
                               Command& c) noexcept {
    const LateralView lat = lateral_view(s.params, in, state.escape_sign);
    if (completion_latched(s.params, state.steering) && (lat.speed_escape_mps <= s.params.lat_stop_speed_mps)) {
        state.steering = kSteerNone;  // the latched completion has brought v_y back to (almost) 0
    }
    lateral_metrics(s, in, lat, state.steering, with_pfs_lc, c.why);
    const bool active =
        (c.why.pfs.value > R(0.0)) || (c.why.pfs_lc.value > R(0.0)) || nonzero(c.why.cfs_lc.value);
    const std::uint8_t stage_before = state.stage;
    advance_stage(s, active, state.stage, state.stage_ticks);
    if ((stage_before == kStageIdle) && (state.stage != kStageIdle)) {
        state.escape_sign = lat.escape_sign;  // latch the side at the trigger
    }
    c.why.ticks_left = ticks_left_in_stage(s, state.stage, state.stage_ticks);
    c.ax_mps2 = R(0.0);
    c.ay_mps2 = R(0.0);
    c.phase = Phase::nominal;
    if (state.stage == kStageTau) {
        c.phase = Phase::perceiving;
    } else if (state.stage == kStageLaneCheck) {
        c.phase = Phase::lane_check;
    } else {
        // idle or reacting: the caller decides
    }
    return lat;
}

/// The steering of a reacting tick, shared by FSM-LC and FSM-H: update the
/// steering sub-state, start a manoeuvre when the demand is positive and the
/// escape lane is free, and return the lateral demand in the escape direction
/// (0 when no manoeuvre is under way). FSM-H passes pfs_lc = 0, so only CFS-LC
/// starts its manoeuvres. With the latched completion a manoeuvre starts only
/// while the ego is short of the clearance target by more than one tick at the
/// stop speed (lat_stop_speed_mps dt): a completion that has brought the ego to
/// the target, up to rounding, is not followed by a new escape of a few ulps.
real_t steer_escape(const Params& p, const Explanation& why, real_t pfs_lc_value, const LateralView& lat,
                    std::uint8_t& steering) noexcept {
    update_steering(p, why, lat, steering);
    const bool short_of_target =
        (p.lat_completion_latched == 0U) || (lat.remaining_m > (p.lat_stop_speed_mps * p.dt_s));
    real_t a_escape = R(0.0);
    if ((steering != kSteerNone) || (!lat.blocked && short_of_target)) {
        a_escape = lateral_demand_escape(p, why, pfs_lc_value, lat, steering);
    }
    if ((steering == kSteerNone) && (a_escape > R(0.0))) {
        steering = kSteerMoving;
    }
    if ((steering == kSteerNone) && (p.lat_completion_latched != 0U)) {
        a_escape = R(0.0);  // no manoeuvre under way: no lateral command
    }
    return a_escape;
}

/// Close a tick of FSM-LC or FSM-H: count the tick in its stage.
template <typename LateralState>
void end_lateral_tick(LateralState& state, Command& c) noexcept {
    if (state.stage != kStageIdle) {
        state.stage_ticks = saturating_increment(state.stage_ticks);
    }
    c.why.reacted = state.reacted;
}

}  // namespace

// ===================================================================== FSM ==

namespace fsm {

void reset(State& state) noexcept { state = State{}; }

Command step(const Setup& setup, const Perception& in, State& state) noexcept {
    const std::uint16_t faults = tick_faults(setup, in);
    if (faults != 0U) {
        return failsafe_command(setup, faults);
    }
    const Params& p = setup.params;
    Command c{};
    c.why.pfs_lc = unused_metric(Branch::not_evaluated);
    c.why.cfs_lc = unused_metric(Branch::not_evaluated);
    longitudinal_metrics(p, in, true, c.why);
    const real_t pfs = c.why.pfs.value;
    const real_t cfs = c.why.cfs.value;
    // JRC: unsafe if PFS + CFS != 0; the reaction time counts unsafe ticks only.
    const bool unsafe = (pfs > R(0.0)) || (cfs > R(0.0));
    c.ax_mps2 = R(0.0);
    c.phase = Phase::nominal;
    if (unsafe) {
        state.reacted = 1U;
        if (state.unsafe_ticks < setup.tau_ticks) {
            c.why.ticks_left = setup.tau_ticks - state.unsafe_ticks;
            state.unsafe_ticks = saturating_increment(state.unsafe_ticks);
            c.phase = Phase::perceiving;
        } else {
            // Eq. 3: b = CFS (b_max - b_comf) + b_comf if CFS != 0, else PFS b_comf.
            const real_t demand = (cfs > R(0.0)) ? (cfs * (p.fsm_demand_b_max_mps2 - p.b_comf_mps2) + p.b_comf_mps2)
                                                 : (pfs * p.b_comf_mps2);
            c.why.brake_demand_mps2 = demand;
            state.decel_mps2 = ramped_decel(setup, state.decel_mps2, demand);
            c.ax_mps2 = -state.decel_mps2;
            c.phase = Phase::braking;
        }
    }
    c.why.reacted = state.reacted;
    return c;
}

}  // namespace fsm

// ================================================================== FSM-LC ==

namespace fsm_lc {

void reset(State& state) noexcept { state = State{}; }

Command step(const Setup& setup, const Perception& in, State& state) noexcept {
    // One named result, returned once: built in the caller's return slot (no 200-byte
    // Command copy in this frame, which the AnyState dispatcher would otherwise stack).
    Command c{};
    const std::uint16_t faults = tick_faults(setup, in);
    if (faults != 0U) {
        set_failsafe(setup, faults, c);
    } else {
        c.why.pfs = unused_metric(Branch::not_evaluated);
        c.why.cfs = unused_metric(Branch::not_evaluated);
        const LateralView lat = begin_lateral_tick(setup, in, true, state, c);  // FSM-LC never brakes: a_x stays 0
        if (state.stage == kStageReacting) {
            const real_t a_escape = steer_escape(setup.params, c.why, c.why.pfs_lc.value, lat, state.steering);
            if (state.steering != kSteerNone) {
                c.phase = Phase::evasive;
                state.reacted = 1U;
            }
            c.ay_mps2 = a_escape * ((lat.escape_sign > 0) ? R(1.0) : R(-1.0));
        }
        end_lateral_tick(state, c);
    }
    return c;
}

}  // namespace fsm_lc

// =================================================================== FSM-H ==

namespace fsm_h {

void reset(State& state) noexcept { state = State{}; }

Command step(const Setup& setup, const Perception& in, State& state) noexcept {
    // One named result, returned once: built in the caller's return slot (no 200-byte
    // Command copy in this frame, which the AnyState dispatcher would otherwise stack).
    Command c{};
    const std::uint16_t faults = tick_faults(setup, in);
    if (faults != 0U) {
        set_failsafe(setup, faults, c);
    } else {
        const Params& p = setup.params;
        longitudinal_metrics(p, in, false, c.why);
        const LateralView lat = begin_lateral_tick(setup, in, false, state, c);
        const real_t pfs = c.why.pfs.value;

        // Eq. 7: a_x = -PFS b_comf (optionally with the JRC ramp and cap).
        const real_t demand = pfs * p.b_comf_mps2;
        c.why.brake_demand_mps2 = demand;
        // Brake while checking the adjacent lane (Fig. 3).
        bool brake = (state.stage == kStageLaneCheck);
        if (state.stage == kStageReacting) {
            // CFS-LC fired: steer, braking removed at once (PFS-LC does not steer FSM-H).
            const real_t a_escape = steer_escape(p, c.why, R(0.0), lat, state.steering);
            if (state.steering != kSteerNone) {
                c.phase = Phase::evasive;
                c.ay_mps2 = a_escape * ((lat.escape_sign > 0) ? R(1.0) : R(-1.0));
                state.decel_mps2 = R(0.0);
            } else if (pfs > R(0.0)) {
                c.phase = Phase::braking;
                brake = true;
            } else {
                // threat gone: nominal, no re-acceleration is commanded
            }
        }
        if (brake) {
            state.reacted = 1U;
            if (p.fsm_h_brake_rise_limited != 0U) {
                state.decel_mps2 = ramped_decel(setup, state.decel_mps2, demand);
                c.ax_mps2 = -state.decel_mps2;
            } else {
                c.ax_mps2 = -demand;
            }
        }
        if (c.phase == Phase::evasive) {
            state.reacted = 1U;
        }
        end_lateral_tick(state, c);
    }
    return c;
}

}  // namespace fsm_h

// ============================================================ dispatching ==

void reset(AnyState& state, Model model) noexcept {
    state = AnyState{};
    state.model = model;
    fsm::reset(state.fsm);
    fsm_lc::reset(state.fsm_lc);
    fsm_h::reset(state.fsm_h);
    cc_driver::reset(state.cc_driver);
    rss::reset(state.rss);
    reg157::reset(state.reg157);
}

Command step(const Setup& setup, const Perception& in, AnyState& state) noexcept {
    switch (state.model) {
        case Model::fsm:
            return fsm::step(setup, in, state.fsm);
        case Model::fsm_lc:
            return fsm_lc::step(setup, in, state.fsm_lc);
        case Model::fsm_h:
            return fsm_h::step(setup, in, state.fsm_h);
        case Model::cc_driver:
            return cc_driver::step(setup, in, state.cc_driver);
        case Model::rss:
            return rss::step(setup, in, state.rss);
        case Model::reg157:
            return reg157::step(setup, in, state.reg157);
        default:
            break;
    }
    return failsafe_command(setup, fault::kParams);
}

Params params_for_model(const Params& set, Model model) noexcept {
    Params p = set;
    if ((model == Model::fsm_lc) || (model == Model::fsm_h)) {
        p.tau_counting = DelayCounting::exact;
    }
    return p;
}

const char* model_name(Model model) noexcept {
    switch (model) {
        case Model::fsm:
            return "fsm";
        case Model::fsm_lc:
            return "fsm-lc";
        case Model::fsm_h:
            return "fsm-h";
        case Model::cc_driver:
            return "cc-driver";
        case Model::rss:
            return "rss";
        case Model::reg157:
            return "reg157";
        default:
            break;
    }
    return "unknown";
}

const char* phase_name(Phase phase) noexcept {
    switch (phase) {
        case Phase::nominal:
            return "nominal";
        case Phase::perceiving:
            return "perceiving";
        case Phase::braking:
            return "braking";
        case Phase::lane_check:
            return "lane_check";
        case Phase::evasive:
            return "evasive";
        case Phase::fault:
            return "fault";
        default:
            break;
    }
    return "unknown";
}

}  // namespace fsmh
