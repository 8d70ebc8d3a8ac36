// fsmh — the FSM, FSM-LC and FSM-H controllers (shape and fail-safe in controllers.hpp).
#include "fsmh/controllers.hpp"

#include "fsmh/kinematics.hpp"
#include "lateral_command.hpp"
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

/// How the longitudinal metrics choose, among several objects, the one that decides.
enum class LongitudinalPick : std::uint8_t {
    fsm_demand = 0,  ///< the largest eq. 3 demand (FSM)
    pfs = 1,         ///< the largest PFS, i.e. eq. 7's demand (FSM-H)
};

/// Eq. 3: b = CFS (b_max - b_comf) + b_comf if CFS != 0, else PFS b_comf.
real_t fsm_demand(const Params& p, real_t pfs, real_t cfs) noexcept {
    return (cfs > R(0.0)) ? (cfs * (p.fsm_demand_b_max_mps2 - p.b_comf_mps2) + p.b_comf_mps2) : (pfs * p.b_comf_mps2);
}

/// PFS (and optionally CFS) with the JRC gate, for every valid object; why.pfs and
/// why.cfs are those of the deciding object (docs/models.md "Traffic: objects and
/// target selection"): the largest braking demand, then the smaller bumper gap,
/// then the lower index. One object: exactly the single-target metrics.
void longitudinal_metrics(const Params& p, const Perception& in, bool with_cfs, LongitudinalPick pick,
                          Explanation& why) noexcept {
    const detail::ObjectSpan span = detail::valid_span(in);
    const Branch unused_cfs = with_cfs ? Branch::no_target : Branch::not_evaluated;
    // The deciding object's metrics are kept here and written to why once (a sweep steps this
    // every tick: each Metric copy into the explanation is five scalars).
    Metric best_pfs = unused_metric(Branch::no_target);
    Metric best_cfs = unused_metric(unused_cfs);
    std::uint8_t best_object = kNoObject;
    std::uint8_t overlap = why.overlap;
    real_t best_score = R(0.0);
    real_t best_gap = kInf;
    for (std::size_t k = span.first; k < span.end; ++k) {
        const Object& o = in.objects[k];
        if (o.valid == 0U) {
            continue;
        }
        const PairGeometry g = pair_geometry(p, in, o);
        overlap = static_cast<std::uint8_t>(overlap | g.overlap);
        const Branch gate = threat_gate(p, g, in.ego_speed_mps, o.speed_mps);
        Metric pfs{};
        Metric cfs{};
        if (gate != Branch::ramp) {
            pfs = unused_metric(gate);
            pfs.dist_m = g.gap_m;
            cfs = unused_metric(with_cfs ? gate : Branch::not_evaluated);
            cfs.dist_m = g.gap_m;
        } else {
            pfs = pfs_metric(p, in.ego_speed_mps, o.speed_mps, g.gap_m);
            cfs = with_cfs ? cfs_metric(p, in.ego_speed_mps, o.speed_mps, in.ego_accel_mps2, g.gap_m)
                           : unused_metric(Branch::not_evaluated);
        }
        const real_t score = (pick == LongitudinalPick::fsm_demand) ? fsm_demand(p, pfs.value, cfs.value) : pfs.value;
        const bool first = (best_object == kNoObject);
        if (first || (score > best_score) || (!(score < best_score) && (g.gap_m < best_gap))) {
            best_score = score;
            best_gap = g.gap_m;
            best_pfs = pfs;
            best_cfs = cfs;
            best_object = static_cast<std::uint8_t>(k);
        }
    }
    why.overlap = overlap;
    why.pfs = best_pfs;
    why.cfs = best_cfs;
    why.pfs_object = best_object;
    why.cfs_object = with_cfs ? best_object : kNoObject;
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
    real_t to_target_m;        ///< dy_clear - y_escape: D_rem without the clip at 0 (negative past the target)
    bool blocked;              ///< the escape side is not free (lane flag or an object in the corridor)
};

/// +1 or -1: the escape direction of a side.
real_t side_sign(std::int8_t side) noexcept { return (side > 0) ? R(1.0) : R(-1.0); }

/// Escape away from an object's side (docs/models.md [decision]); latched at the trigger.
std::int8_t side_away_from(const Params& p, const Object& o) noexcept {
    if (o.rel_y_m > R(0.0)) {
        return -1;
    }
    if (o.rel_y_m < R(0.0)) {
        return 1;
    }
    return p.escape_side_if_centred;
}

LateralView view_for_side(const Params& p, const Perception& in, std::int8_t side) noexcept {
    LateralView v{};
    v.escape_sign = side;
    const real_t sign = (side > 0) ? R(1.0) : R(-1.0);
    const real_t y_escape = in.ego_lat_pos_m * sign;
    v.speed_escape_mps = in.ego_lat_speed_mps * sign;
    v.to_target_m = p.lat_clearance_m - y_escape;
    v.remaining_m = max_r(R(0.0), v.to_target_m);
    return v;
}

/// Whether a side is free for an escape (docs/models.md "Escape feasibility"): its lane flag,
/// and no valid object in its escape corridor; the lateral threat is not an obstacle of the
/// side away from it, and blocks the other side (`threat_counts`) if the ego would end up
/// beside it. `blocking` gets the first object found, or kNoObject.
bool side_free(const Params& p, const Perception& in, std::int8_t side, std::uint8_t threat, bool threat_counts,
               std::uint8_t& blocking) noexcept {
    blocking = kNoObject;
    const std::uint8_t lane_free = (side > 0) ? in.left_lane_free : in.right_lane_free;
    if (lane_free == 0U) {
        return false;
    }
    const detail::ObjectSpan span = detail::valid_span(in);
    for (std::size_t k = span.first; k < span.end; ++k) {
        const Object& o = in.objects[k];
        bool blocks = false;
        if (o.valid == 0U) {
            blocks = false;
        } else if (static_cast<std::uint8_t>(k) == threat) {
            blocks = threat_counts && threat_at_escape_target(p, in, o, side);
        } else {
            blocks = object_in_escape_corridor(p, in, o, side);
        }
        if (blocks) {
            blocking = static_cast<std::uint8_t>(k);
            return false;
        }
    }
    return true;
}

/// The lateral metrics of the whole perception for a latched side (0: none latched yet):
/// every valid object is evaluated (with the JRC gate) for its escape side (the latched
/// one, else away from it), and the threat is the object with the largest CFS-LC, then
/// PFS-LC, then past the threat gate before gated, then the smaller bumper gap, then the lower index. One object: exactly the
/// single-target metrics.
struct LateralPick {
    Metric pfs_lc;
    Metric cfs_lc;
    LateralView view;
    std::uint8_t object;
    std::uint8_t overlap;
};

/// One object's lateral metrics (the JRC gate first: a gated object's metrics are 0 with the
/// gate's branch).
struct LateralCandidate {
    Metric pfs_lc;
    Metric cfs_lc;
    real_t gap_m;
    bool threatening;
};

LateralCandidate lateral_candidate(const Setup& s, const Perception& in, const Object& o, const PairGeometry& g,
                                   const LateralView& view, bool with_pfs_lc, bool cfs_lc_unread) noexcept {
    const Params& p = s.params;
    LateralCandidate c{};
    c.gap_m = g.gap_m;
    const Branch gate = threat_gate(p, g, in.ego_speed_mps, o.speed_mps);
    c.threatening = (gate == Branch::ramp);
    c.pfs_lc = unused_metric(Branch::not_evaluated);
    if (!c.threatening) {
        c.cfs_lc = unused_metric(gate);
        c.cfs_lc.dist_m = g.gap_m;
        if (with_pfs_lc) {
            c.pfs_lc = unused_metric(gate);
            c.pfs_lc.dist_m = g.gap_m;
        }
    } else {
        // t_reach reads the escape speed as max(v_y, 0): at lateral rest (v_y <= 0) with the whole
        // clearance ahead it is the Setup's, computed by the same function from the same values.
        const bool rest = (view.speed_escape_mps <= R(0.0)) && !(view.remaining_m < p.lat_clearance_m) &&
                          !(view.remaining_m > p.lat_clearance_m);
        if (cfs_lc_unread) {
            // Nothing reads it (pick_lateral): left at its reset value, 0.
        } else if (rest) {
            c.cfs_lc = cfs_lc_positive_metric_with_times(p, in.ego_speed_mps, o.speed_mps, g.gap_m, view.remaining_m,
                                                         s.t_reach_rest_comf_s, s.t_reach_rest_evasive_s);
        } else {
            c.cfs_lc = cfs_lc_positive_metric(p, in.ego_speed_mps, o.speed_mps, g.gap_m, view.remaining_m,
                                              view.speed_escape_mps);
        }
        if (with_pfs_lc) {
            c.pfs_lc = pfs_lc_metric(s, in.ego_speed_mps, o.speed_mps, g.gap_m);
        }
    }
    return c;
}

/// The ranking of lateral candidates: CFS-LC, then PFS-LC, then an object past the threat gate
/// before a gated one (a car keeping its lane beside the ego does not outrank a cut-in whose
/// metrics are still 0), then the smaller gap; a full tie keeps the earlier (lower) slot.
bool outranks(const LateralCandidate& c, const LateralCandidate& best) noexcept {
    if (c.cfs_lc.value > best.cfs_lc.value) {
        return true;
    }
    if (c.cfs_lc.value < best.cfs_lc.value) {
        return false;
    }
    if (c.pfs_lc.value > best.pfs_lc.value) {
        return true;
    }
    if (c.pfs_lc.value < best.pfs_lc.value) {
        return false;
    }
    if (c.threatening != best.threatening) {
        return c.threatening;
    }
    return c.gap_m < best.gap_m;
}

/// `steering` is the manoeuvre's state: during a latched completion the explanation's CFS-LC is the
/// completion metric (lateral_metrics), so with a single object, which needs no ranking, its positive
/// CFS-LC is not computed (it would be overwritten unread; the Command's bytes are the same).
LateralPick pick_lateral(const Setup& s, const Perception& in, std::int8_t latched_sign, bool with_pfs_lc,
                         std::uint8_t steering) noexcept {
    const Params& p = s.params;
    LateralPick pick{};
    pick.object = kNoObject;
    pick.pfs_lc = unused_metric(with_pfs_lc ? Branch::no_target : Branch::not_evaluated);
    pick.cfs_lc = unused_metric(Branch::no_target);
    pick.view = view_for_side(p, in, (latched_sign != 0) ? latched_sign : p.escape_side_if_centred);
    LateralCandidate best{};
    const detail::ObjectSpan span = detail::valid_span(in);
    const bool cfs_lc_unread = completion_latched(p, steering) && (span.end == span.first + 1U);
    for (std::size_t k = span.first; k < span.end; ++k) {
        const Object& o = in.objects[k];
        if (o.valid == 0U) {
            continue;
        }
        const LateralView view = view_for_side(p, in, (latched_sign != 0) ? latched_sign : side_away_from(p, o));
        const PairGeometry g = pair_geometry(p, in, o);
        pick.overlap = static_cast<std::uint8_t>(pick.overlap | g.overlap);
        const LateralCandidate c = lateral_candidate(s, in, o, g, view, with_pfs_lc, cfs_lc_unread);
        if ((pick.object == kNoObject) || outranks(c, best)) {
            best = c;
            pick.pfs_lc = c.pfs_lc;
            pick.cfs_lc = c.cfs_lc;
            pick.view = view;
            pick.object = static_cast<std::uint8_t>(k);
        }
    }
    return pick;
}

/// The explanation's lateral fields from a pick, with the completion branch while steering.
/// The negative (completion) branch takes precedence (docs/models.md FSM-LC); once a
/// latched completion is under way it is the CFS-LC reported, whatever its value. The
/// stopping distances start from the lateral acceleration `accel_escape_mps2` (the
/// jerk-limited command's, in the escape direction; 0 with the step command).
void lateral_metrics(const Params& p, const LateralPick& pick, std::uint8_t steering, real_t accel_escape_mps2,
                     std::uint8_t blocking, Explanation& why) noexcept {
    const LateralView& lat = pick.view;
    why.lat_remaining_m = lat.remaining_m;
    why.escape_sign = lat.escape_sign;
    why.escape_blocked = lat.blocked ? 1U : 0U;
    why.blocking_object = blocking;
    why.lat_object = pick.object;
    why.overlap = static_cast<std::uint8_t>(why.overlap | pick.overlap);
    why.pfs_lc = pick.pfs_lc;
    why.cfs_lc = pick.cfs_lc;
    if (steering != kSteerNone) {
        const Metric completion =
            cfs_lc_completion_metric(p, lat.remaining_m, lat.speed_escape_mps, accel_escape_mps2);
        if (lat.speed_escape_mps > R(0.0)) {
            // The completion metric's band is the two stopping distances (fuzzy_metric keeps them as given).
            why.lat_stop_comf_m = completion.safe_dist_m;
            why.lat_stop_evasive_m = completion.unsafe_dist_m;
        } else {
            why.lat_stop_comf_m = lateral_stop_distance_from_accel_m(lat.speed_escape_mps, accel_escape_mps2,
                                                                     p.a_y_comf_mps2, p.lat_jerk_mps3);
            why.lat_stop_evasive_m = lateral_stop_distance_from_accel_m(lat.speed_escape_mps, accel_escape_mps2,
                                                                        p.a_y_evasive_mps2, p.lat_jerk_mps3);
        }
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

/// The lateral part of a tick as FSM-LC and FSM-H see it: the pick, the escape side's
/// feasibility, and the completion's end.
struct LateralTick {
    LateralPick pick;
    std::uint8_t blocking;
};

/// The jerk-limited command's acceleration in the escape direction of `side`.
template <typename LateralState>
real_t accel_escape(const LateralState& state, std::int8_t side) noexcept {
    return state.lat_accel_mps2 * side_sign(side);
}

/// The lateral view of the state's latched side (or none), its feasibility, and the explanation's
/// lateral fields.
template <typename LateralState>
LateralTick lateral_tick_view(const Setup& s, const Perception& in, bool with_pfs_lc, const LateralState& state,
                              Command& c) noexcept {
    LateralTick t{};
    t.pick = pick_lateral(s, in, state.escape_sign, with_pfs_lc, state.steering);
    t.pick.view.blocked = !side_free(s.params, in, t.pick.view.escape_sign, t.pick.object, false, t.blocking);
    lateral_metrics(s.params, t.pick, state.steering, accel_escape(state, t.pick.view.escape_sign), t.blocking,
                    c.why);
    return t;
}

/// The part of a tick that FSM-LC and FSM-H share before their reactions: the
/// lateral view and metrics (why.pfs must already be filled: FSM-H's PFS, or
/// not evaluated for FSM-LC), the trigger (PFS for FSM-H or PFS-LC for FSM-LC
/// positive, or CFS-LC non-zero), the delay stages with the escape side latched
/// at the trigger, and the phase of the delay stages (nominal when idle or reacting).
template <typename LateralState>
LateralTick begin_lateral_tick(const Setup& s, const Perception& in, bool with_pfs_lc, LateralState& state,
                               Command& c) noexcept {
    if (completion_latched(s.params, state.steering)) {
        const LateralView latched = view_for_side(s.params, in, state.escape_sign);
        // The jerk-limited stop is over once its acceleration is back to 0 too (it reaches 0 with v_y).
        const bool accel_done = (s.params.lat_jerk_limited == 0U) || !nonzero(state.lat_accel_mps2);
        if ((latched.speed_escape_mps <= s.params.lat_stop_speed_mps) && accel_done) {
            state.steering = kSteerNone;  // the latched completion has brought v_y back to (almost) 0
            state.lat_accel_mps2 = R(0.0);
        }
    }
    const LateralTick t = lateral_tick_view(s, in, with_pfs_lc, state, c);
    const bool active =
        (c.why.pfs.value > R(0.0)) || (c.why.pfs_lc.value > R(0.0)) || nonzero(c.why.cfs_lc.value);
    const std::uint8_t stage_before = state.stage;
    advance_stage(s, active, state.stage, state.stage_ticks);
    if ((stage_before == kStageIdle) && (state.stage != kStageIdle)) {
        // Latch the side at the trigger: away from the lateral threat, or, when no lateral metric
        // is positive (FSM-H triggered by PFS alone), away from PFS's object, the one that triggered.
        const bool lateral_trigger = (c.why.pfs_lc.value > R(0.0)) || nonzero(c.why.cfs_lc.value);
        state.escape_sign = (!lateral_trigger && (c.why.pfs_object != kNoObject))
                                ? side_away_from(s.params, in.objects[c.why.pfs_object])
                                : t.pick.view.escape_sign;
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
    return t;
}

/// The lateral demand in the escape direction of a reacting tick, for a view that is free
/// or under way (0 when no manoeuvre may start).
real_t escape_demand(const Params& p, const Explanation& why, real_t pfs_lc_value, const LateralView& lat,
                     std::uint8_t steering) noexcept {
    const bool short_of_target =
        (p.lat_completion_latched == 0U) || (lat.remaining_m > (p.lat_stop_speed_mps * p.dt_s));
    if ((steering != kSteerNone) || (!lat.blocked && short_of_target)) {
        return lateral_demand_escape(p, why, pfs_lc_value, lat, steering);
    }
    return R(0.0);
}

/// The jerk-limited command of a tick (docs/models.md "Jerk-limited lateral command"), in the
/// escape direction: 0 with no manoeuvre under way; the escape's tick towards eq. 6's
/// (positive) demand, which may start the completion within the tick; or the completion's stop.
/// Keeps the profile's acceleration at the end of the tick in the state.
template <typename LateralState>
real_t jerk_limited_command(const Params& p, const LateralView& lat, LateralState& state, real_t demand) noexcept {
    if (state.steering == kSteerNone) {
        state.lat_accel_mps2 = R(0.0);
        return R(0.0);
    }
    const real_t accel = accel_escape(state, lat.escape_sign);
    const detail::JerkLimitedTick tick =
        (state.steering == kSteerCompleting)
            ? detail::stop_tick(p, lat.speed_escape_mps, lat.to_target_m, accel)
            : detail::escape_tick(p, lat.speed_escape_mps, lat.to_target_m, accel, max_r(demand, R(0.0)));
    if (tick.completing) {
        state.steering = kSteerCompleting;
    }
    state.lat_accel_mps2 = tick.accel_end_mps2 * side_sign(lat.escape_sign);
    return tick.mean_mps2;
}

/// The steering of a reacting tick, shared by FSM-LC and FSM-H: update the
/// steering sub-state, start a manoeuvre when the demand is positive and the
/// escape side is free, and return the lateral demand in the escape direction
/// (0 when no manoeuvre is under way). FSM-H passes with_pfs_lc = false, so only
/// CFS-LC starts its manoeuvres. With the latched completion a manoeuvre starts
/// only while the ego is short of the clearance target by more than one tick at
/// the stop speed (lat_stop_speed_mps dt): a completion that has brought the ego
/// to the target, up to rounding, is not followed by a new escape of a few ulps.
/// When the latched side is not free and the other side is, and a manoeuvre
/// would start there, the side changes to it [decision, docs/models.md "Escape
/// feasibility"]; the threat counts in the other side's corridor.
/// With the jerk-limited command (Params::lat_jerk_limited) the demand of a manoeuvre under
/// way becomes the tick's mean of its jerk-limited profile (jerk_limited_command()), and the
/// completion starts where that profile's stop must begin, not on CFS-LC's completion branch.
template <typename LateralState>
real_t steer_escape(const Setup& s, const Perception& in, bool with_pfs_lc, LateralState& state, LateralTick& t,
                    Command& c) noexcept {
    const Params& p = s.params;
    const bool jerk_limited = (p.lat_jerk_limited != 0U);
    if (!jerk_limited) {
        update_steering(p, c.why, t.pick.view, state.steering);
    }
    real_t a_escape = R(0.0);
    if (!jerk_limited || (state.steering != kSteerCompleting)) {
        a_escape = escape_demand(p, c.why, with_pfs_lc ? c.why.pfs_lc.value : R(0.0), t.pick.view, state.steering);
    }
    // The other side is tried only when the blocked side would start a manoeuvre if it were free.
    const std::uint8_t other_lane_free = (t.pick.view.escape_sign > 0) ? in.right_lane_free : in.left_lane_free;
    const bool wanted = (state.steering == kSteerNone) && t.pick.view.blocked && (other_lane_free != 0U) &&
                        (lateral_demand_escape(p, c.why, with_pfs_lc ? c.why.pfs_lc.value : R(0.0), t.pick.view,
                                               state.steering) > R(0.0));
    if (wanted) {
        const auto other = static_cast<std::int8_t>(-t.pick.view.escape_sign);
        LateralTick alt{};
        alt.pick = pick_lateral(s, in, other, with_pfs_lc, state.steering);
        alt.pick.view.blocked = !side_free(p, in, other, alt.pick.object, true, alt.blocking);
        if (!alt.pick.view.blocked) {
            Explanation why_alt = c.why;
            lateral_metrics(p, alt.pick, state.steering, accel_escape(state, other), alt.blocking, why_alt);
            const real_t a_alt = escape_demand(p, why_alt, with_pfs_lc ? why_alt.pfs_lc.value : R(0.0), alt.pick.view,
                                               state.steering);
            if (a_alt > R(0.0)) {
                state.escape_sign = other;
                t = alt;
                c.why = why_alt;
                a_escape = a_alt;
            }
        }
    }
    if ((state.steering == kSteerNone) && (a_escape > R(0.0))) {
        state.steering = kSteerMoving;
    }
    if ((state.steering == kSteerNone) && (p.lat_completion_latched != 0U)) {
        a_escape = R(0.0);  // no manoeuvre under way: no lateral command
    }
    if (jerk_limited) {
        a_escape = jerk_limited_command(p, t.pick.view, state, a_escape);
    }
    return a_escape;
}

/// Neither side is free for an escape (docs/models.md "Escape feasibility"): FSM-H then
/// brakes like the FSM.
bool no_side_free(const Params& p, const Perception& in, const LateralTick& t) noexcept {
    if (!t.pick.view.blocked) {
        return false;
    }
    std::uint8_t blocking = kNoObject;
    return !side_free(p, in, static_cast<std::int8_t>(-t.pick.view.escape_sign), t.pick.object, true, blocking);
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
    // One named result, returned once (as in FSM-LC and FSM-H): built in the caller's return
    // slot, where a second return statement would cost a Command copy per tick.
    Command c{};
    const std::uint16_t faults = tick_faults(setup, in);
    if (faults != 0U) {
        set_failsafe(setup, faults, c);
        return c;
    }
    const Params& p = setup.params;
    c.why.pfs_lc = unused_metric(Branch::not_evaluated);
    c.why.cfs_lc = unused_metric(Branch::not_evaluated);
    c.why.lat_object = kNoObject;
    c.why.rule_object = kNoObject;
    c.why.blocking_object = kNoObject;
    longitudinal_metrics(p, in, true, LongitudinalPick::fsm_demand, c.why);
    const real_t pfs = c.why.pfs.value;
    const real_t cfs = c.why.cfs.value;
    // JRC: unsafe if PFS + CFS != 0; the reaction time counts unsafe ticks only.
    const bool unsafe = (pfs > R(0.0)) || (cfs > R(0.0));
    if (unsafe) {
        state.reacted = 1U;
        if (state.unsafe_ticks < setup.tau_ticks) {
            c.why.ticks_left = setup.tau_ticks - state.unsafe_ticks;
            state.unsafe_ticks = saturating_increment(state.unsafe_ticks);
            c.phase = Phase::perceiving;
        } else {
            // Eq. 3: b = CFS (b_max - b_comf) + b_comf if CFS != 0, else PFS b_comf.
            const real_t demand = fsm_demand(p, pfs, cfs);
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
        c.why.pfs_object = kNoObject;
        c.why.cfs_object = kNoObject;
        c.why.rule_object = kNoObject;
        LateralTick t = begin_lateral_tick(setup, in, true, state, c);  // FSM-LC never brakes: a_x stays 0
        if (state.stage == kStageReacting) {
            // With no side free FSM-LC has nothing to do: it waits (docs/models.md "Escape feasibility").
            const real_t a_escape = steer_escape(setup, in, true, state, t, c);
            if (state.steering != kSteerNone) {
                c.phase = Phase::evasive;
                state.reacted = 1U;
            }
            c.ay_mps2 = a_escape * ((t.pick.view.escape_sign > 0) ? R(1.0) : R(-1.0));
        }
        end_lateral_tick(state, c);
    }
    return c;
}

}  // namespace fsm_lc

// =================================================================== FSM-H ==

namespace fsm_h {

namespace {

/// FSM-H's longitudinal command of a tick.
struct FsmHBraking {
    real_t demand;  ///< the deceleration asked for
    bool brake;     ///< brake this tick
    bool fsm_like;  ///< FSM's eq. 3 with the JRC ramp and cap (no side free)
};

/// A reacting tick (stage 3, paper Fig. 3): CFS-LC fired and a side is free: steer, braking
/// removed at once (PFS-LC does not steer FSM-H); no side free: brake like the FSM, escalating
/// with CFS up to b_max (eq. 3 with the JRC ramp and cap; docs/models.md "Escape feasibility");
/// else brake with eq. 7 while PFS > 0. Once braking like the FSM, a side that becomes free is
/// taken only while the escape is still feasible, CFS-LC < 1 [decision]: a manoeuvre begun
/// past its unsafe distance (and braking removed for it) would trade a braking that may still
/// avoid the collision for an escape that cannot.
FsmHBraking fsm_h_reacting(const Setup& setup, const Perception& in, State& state, LateralTick& t, Command& c,
                           FsmHBraking b) noexcept {
    const Params& p = setup.params;
    const bool committed = (state.fsm_like != 0U) && (state.steering == kSteerNone) &&
                           !(c.why.cfs_lc.value < R(1.0));
    const real_t a_escape = committed ? R(0.0) : steer_escape(setup, in, false, state, t, c);
    if (state.steering != kSteerNone) {
        c.phase = Phase::evasive;
        c.ay_mps2 = a_escape * ((t.pick.view.escape_sign > 0) ? R(1.0) : R(-1.0));
        state.decel_mps2 = R(0.0);
        state.fsm_like = 0U;
        return b;
    }
    const bool none_free = no_side_free(p, in, t);
    if (committed || none_free) {
        c.why.brake_committed = (committed && !none_free) ? 1U : 0U;
        if (c.why.pfs_object != kNoObject) {
            const Object& o = in.objects[c.why.pfs_object];
            const PairGeometry g = pair_geometry(p, in, o);
            if (threat_gate(p, g, in.ego_speed_mps, o.speed_mps) == Branch::ramp) {
                c.why.cfs = cfs_metric(p, in.ego_speed_mps, o.speed_mps, in.ego_accel_mps2, g.gap_m);
                c.why.cfs_object = c.why.pfs_object;
            }
        }
        b.demand = fsm_demand(p, c.why.pfs.value, c.why.cfs.value);
        c.why.brake_demand_mps2 = b.demand;
        if (b.demand > R(0.0)) {
            c.phase = Phase::braking;
            b.brake = true;
            b.fsm_like = true;
        }
        state.fsm_like = b.fsm_like ? 1U : 0U;
        return b;
    }
    state.fsm_like = 0U;
    if (c.why.pfs.value > R(0.0)) {
        c.phase = Phase::braking;
        b.brake = true;
    }
    // else: threat gone: nominal, no re-acceleration is commanded
    return b;
}

}  // namespace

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
        c.why.rule_object = kNoObject;
        longitudinal_metrics(p, in, false, LongitudinalPick::pfs, c.why);
        LateralTick t = begin_lateral_tick(setup, in, false, state, c);
        const real_t pfs = c.why.pfs.value;
        // Eq. 7: a_x = -PFS b_comf (optionally with the JRC ramp and cap).
        FsmHBraking b{};
        b.demand = pfs * p.b_comf_mps2;
        c.why.brake_demand_mps2 = b.demand;
        // Brake while checking the adjacent lane (Fig. 3).
        b.brake = (state.stage == kStageLaneCheck);
        if (state.stage == kStageReacting) {
            b = fsm_h_reacting(setup, in, state, t, c, b);
        }
        if (b.brake) {
            state.reacted = 1U;
            if (b.fsm_like || (p.fsm_h_brake_rise_limited != 0U)) {
                state.decel_mps2 = ramped_decel(setup, state.decel_mps2, b.demand);
            } else {
                state.decel_mps2 = b.demand;  // eq. 7 at once; kept so that an FSM-like escalation ramps on from it
            }
            c.ax_mps2 = -state.decel_mps2;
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
