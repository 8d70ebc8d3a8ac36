// fsmh-sim — the fast path through the reaction time (docs/reference-simulation.md "The fast path",
// the reaction time): the ticks between a fuzzy model's trigger and the last tick of its wait are
// run without the controller, and what the controller would have said in them is shown to be what
// the runner assumed, or computed after all. Conservative: when in doubt, the controller is stepped.
#include <algorithm>
#include <cmath>
#include <limits>

#include "fsmh/controllers.hpp"
#include "fsmh_sim/scenario.hpp"

#include "fast_path_common.hpp"

namespace fsmh_sim {

using fast_path::is_zero;

namespace {

/// The lateral models' delay stages (controllers.hpp: fsm_lc::State, fsm_h::State).
constexpr std::uint8_t kStageTau = 1U;
constexpr std::uint8_t kStageLaneCheck = 2U;

/// The branches of a metric whose value came from its formula: the threat gate was open (or the
/// metric has none and was evaluated). A gated, absent or unevaluated metric is 0 for another
/// reason than its distance.
bool formula_branch(fsmh::Branch b) {
    return (b == fsmh::Branch::safe) || (b == fsmh::Branch::ramp) || (b == fsmh::Branch::unsafe) ||
           (b == fsmh::Branch::crisp) || (b == fsmh::Branch::not_closing);
}

/// A waiting tick's command as the fuzzy models give it (controllers.cpp): a_x = a_y = +0, no fault;
/// the FSM while it counts unsafe ticks, FSM-LC and FSM-H in their tau stage (FSM-H does not brake
/// before the lane check), FSM-LC in its lane check too. Of its explanation CaseRunner::apply reads
/// the metrics, left at 0 here (max_pfs and max_cfs are completed by run_reaction_wait), CFS-LC's
/// value and branch (evasive ticks only), why.rule.large_ttc (the cut-in's end rule; 0 for every
/// fuzzy model) and why.lat_remaining_m, kept for completion_settles() after an evasive tick: 0 here,
/// overwritten by the wait's stepped last tick, and unread if the case ends within the wait.
fsmh::Command waiting_command(fsmh::Phase phase) {
    fsmh::Command c{};
    c.phase = phase;
    return c;
}

/// The same value, bit for bit (NaN never; the sign of a zero counts).
bool same_bits(fsmh::real_t a, fsmh::real_t b) {
    return !std::isnan(a) && !(a < b) && !(a > b) && (std::signbit(a) == std::signbit(b));
}

/// The same number (a NaN never is).
bool same_value(double a, double b) { return !std::isnan(a) && !(a < b) && !(a > b); }

using fast_path::inside_range;
using Ranges = fsmh::InputRanges;

/// The inputs that change while the ego waits or brakes in its lane: the car's offsets and lateral
/// speed, inside their ranges (the others are the last stepped tick's, or checked by the caller).
bool car_inputs_in_range(const Track& e, const Track& o, std::size_t k) {
    return inside_range(o.x[k] - e.x[k], Ranges::rel_x_abs_max_m) &&
           inside_range(o.y[k] - e.y[k], Ranges::rel_y_abs_max_m) &&
           inside_range(o.vy[k], Ranges::lat_speed_abs_max_mps);
}

}  // namespace

bool CaseRunner::threat_gate_open(std::size_t k) const {
    // fsmh::threat_gate (docs/models.md "Threat gating") for the cut-in car at sample k of a
    // laterally still ego, from the world's values in double, with margins that cover the rounding
    // of the perception to double: open only when it is open by far. (With a float scalar the speed
    // difference's rounding can exceed them at a small du: run_reaction_wait steps those ticks after.)
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const fsmh::Params& p = setup_.params;
    const fast_path::GateTerms g = fast_path::gate_terms(p, e, o, k);
    if (!(g.dx > 1e-3) || !is_zero(e.vy[k])) {
        return false;  // the car not ahead of the ego's centre by far (gate_ahead), or a moving ego
    }
    if (g.lat_gap_m < -1e-3) {
        return true;  // overlapping laterally: the gate has no lateral early-out
    }
    if (!(g.lat_gap_m > 1e-3) || !(g.closing_mps > 1e-6) || !(g.du > 1e-3)) {
        return false;
    }
    return g.lat_gap_m / g.closing_mps < g.pass_s(p, o) * (1.0 - 1e-4) - 1e-3;
}

CaseRunner::TauRun CaseRunner::run_reaction_wait(const fsmh::Setup& setup, fsmh::AnyState& state,
                                                 const fsmh::Command& last) {
    // Right after the trigger tick, with no manoeuvre under way, the ticks of the wait that follow
    // command a_x = a_y = 0 whatever the metrics say:
    // - FSM-LC, FSM-H: the rest of the tau stage (ticks starting with stage_ticks < tau_ticks; the
    //   stage counts ticks), and for FSM-LC, which waits through it, the lane check (lane_check).
    // - FSM: the rest of tau (JRC counting: unsafe ticks only), each tick shown unsafe below.
    // The last of them is stepped, so that its metrics, computed by the controller, bound those of
    // the others. (Checked after every tick: the trigger test comes first.)
    const fsmh::Model model = state.model;
    std::int32_t tau_left = setup.tau_ticks - 1;
    std::int32_t waiting = tau_left;
    if (model == fsmh::Model::fsm) {
        if ((state.fsm.unsafe_ticks != 1) || (last.phase != fsmh::Phase::perceiving)) {
            return TauRun::none;
        }
    } else if (model == fsmh::Model::fsm_lc) {
        if ((state.fsm_lc.stage != kStageTau) || (state.fsm_lc.stage_ticks != 1) || (state.fsm_lc.steering != 0U)) {
            return TauRun::none;
        }
        waiting += setup.lane_check_ticks;
    } else if (model == fsmh::Model::fsm_h) {
        if ((state.fsm_h.stage != kStageTau) || (state.fsm_h.stage_ticks != 1) || (state.fsm_h.steering != 0U)) {
            return TauRun::none;
        }
    } else {
        return TauRun::none;
    }
    if (done_ || trace_ != nullptr || traffic_ || target_ != 0 || config_.scenario != ScenarioKind::cut_in ||
        (config_.model != model) || (pfs_metric_ == nullptr) || (cfs_metric_ == nullptr) || !ego_size_matches()) {
        return TauRun::none;
    }
    if (waiting < 2) {
        return TauRun::none;
    }
    const auto to_run = static_cast<std::size_t>(waiting - 1);
    const auto phase_of = [tau_left](std::size_t j) {  // the j-th tick after the trigger, from 0
        return (static_cast<std::int32_t>(j) < tau_left) ? fsmh::Phase::perceiving : fsmh::Phase::lane_check;
    };
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const std::size_t first = i_;
    // The ego laterally still: a_y = 0 keeps it in its lane (y and v_y exactly as they are), and
    // a_x = 0 its speed (v + 0/rate); the car's speed must stay the same too (checked per tick), so
    // that every metric's safe and unsafe distances are the same at every tick of the run.
    if ((first == 0U) || !is_zero(e.vy[first]) || !is_zero(w_.ego_ay[first])) {
        return TauRun::none;
    }
    const double v0 = e.vx[first];
    const double u0 = o.vx[first];
    // FSM: the trigger's metric that made it unsafe, from its formula (a gated metric is 0). At a
    // later tick with the gate open, a gap not larger and the same speeds, that formula's value is
    // not smaller, so the tick is unsafe too. CFS reads the ego's acceleration, the same (0) only if
    // the trigger's was 0 too.
    const std::size_t trigger = first - 1U;
    const double rel_x_trigger_m = o.x[trigger] - e.x[trigger];
    if (model == fsmh::Model::fsm) {
        const bool trigger_accel_zero = (trigger > 0U) && same_value(e.vx[trigger], e.vx[trigger - 1U]);
        const bool unsafe_stays = ((last.why.pfs.value > fsmh::R(0.0)) ||
                                   ((last.why.cfs.value > fsmh::R(0.0)) && trigger_accel_zero)) &&
                                  same_value(e.vx[trigger], v0) && same_value(o.vx[trigger], u0);
        if (!unsafe_stays) {
            return TauRun::none;
        }
    }
    const fsmh::AnyState before = state;
    fsmh::Command wait_command = waiting_command(fsmh::Phase::perceiving);
    double rel_x_min_m = std::numeric_limits<double>::infinity();
    std::size_t ran = 0;
    while ((ran < to_run) && !done_) {
        const std::size_t k = i_;
        // The inputs that change within the run, inside their ranges (types.hpp InputRanges) by a
        // margin over float32 rounding: none of these ticks may be one that faults (the others are
        // the trigger's, which did not).
        if (!car_inputs_in_range(e, o, k) || !same_value(e.vx[k], v0) || !same_value(o.vx[k], u0)) {
            break;
        }
        const double rel_x_m = o.x[k] - e.x[k];
        if ((model == fsmh::Model::fsm) && !(threat_gate_open(k) && (rel_x_m <= rel_x_trigger_m))) {
            break;  // not shown unsafe: the controller decides this tick
        }
        rel_x_min_m = std::min(rel_x_min_m, rel_x_m);
        wait_command.phase = phase_of(ran);
        apply_no_steer(wait_command);
        ++ran;
    }
    if (ran == 0U) {
        return TauRun::none;
    }
    ++wait_stats_.waits;
    wait_stats_.ticks_run += static_cast<std::int32_t>(ran);
    // The controller's counts after those ticks (fsm::step; advance_stage, end_lateral_tick: the
    // lane check starts at 0 on the tick after tau's last).
    if (model == fsmh::Model::fsm) {
        state.fsm.unsafe_ticks += static_cast<std::int32_t>(ran);
    } else {
        std::uint8_t& stage = (model == fsmh::Model::fsm_lc) ? state.fsm_lc.stage : state.fsm_h.stage;
        std::int32_t& stage_ticks =
            (model == fsmh::Model::fsm_lc) ? state.fsm_lc.stage_ticks : state.fsm_h.stage_ticks;
        if (static_cast<std::int32_t>(ran) <= tau_left) {
            stage_ticks += static_cast<std::int32_t>(ran);
        } else {
            stage = kStageLaneCheck;
            stage_ticks = static_cast<std::int32_t>(ran) - tau_left;
        }
    }
    // The metrics of the ticks run: each is 0 (gated, absent) or its formula's value at that tick's
    // gap, with the same speeds, lateral position and escape side as at the next stepped tick. The
    // formulas do not increase with the gap (fuzzy_metric of a distance against fixed safe and unsafe
    // distances; monotone rounding), so when that tick's metrics come from their formulas too and
    // its gap is not larger, none of the ticks run has a larger metric than it.
    bool bounded = !done_;
    if (bounded) {
        const std::size_t k = i_;
        const double rel_x_m = o.x[k] - e.x[k];
        const fsmh::Command next = fsmh::step(setup, in_, state);
        bounded = (next.faults == 0U) && (next.phase == phase_of(ran)) &&
                  formula_branch((next.why.*pfs_metric_).branch) && formula_branch((next.why.*cfs_metric_).branch) &&
                  same_value(e.vx[k], v0) && same_value(o.vx[k], u0) && is_zero(e.vy[k]) && (rel_x_m >= 0.0) &&
                  (rel_x_min_m >= rel_x_m);
        apply(next);
    }
    // With a float scalar the FSM's unsafe argument above is not taken on trust: threat_gate_open()'s
    // margins cover the rounding of the perception but not that of a small du in float (one ulp of
    // the speeds is 1e-4 of a du of a few cm/s, and the pass time gross/du moves with it), so a tick
    // run could have been a safe one. Its ticks are stepped afterwards, which shows it.
    constexpr bool double_scalar = sizeof(fsmh::real_t) == sizeof(double);
    if (!double_scalar && (model == fsmh::Model::fsm)) {
        bounded = false;
    }
    if (bounded) {
        run_lane_check_braking(setup, state);
        return TauRun::ran;
    }
    // Otherwise the ticks run are stepped now, on a copy of the controller's state as it was, for
    // their metrics; their commands must be the ones applied, else the case is run again tick by tick.
    ++wait_stats_.replays;
    constexpr fsmh::real_t kZero = fsmh::R(0.0);
    fsmh::AnyState replay = before;
    fsmh::Perception in{};
    for (std::size_t k = first; k < first + ran; ++k) {
        fill_perception(k, static_cast<std::size_t>(target_), in);
        const fsmh::Command c = fsmh::step(setup, in, replay);
        if ((c.faults != 0U) || (c.phase != phase_of(k - first)) || !same_bits(c.ax_mps2, kZero) ||
            !same_bits(c.ay_mps2, kZero)) {
            return TauRun::rerun;
        }
        r_.max_pfs = std::max(r_.max_pfs, static_cast<double>((c.why.*pfs_metric_).value));
        r_.max_cfs = std::max(r_.max_cfs, static_cast<double>((c.why.*cfs_metric_).value));
    }
    run_lane_check_braking(setup, state);
    return TauRun::ran;
}

bool CaseRunner::lane_check_tick_known(const fsmh::Setup& setup, std::size_t k) const {
    // At lane-check tick k of FSM-H, from the world's values in double with margins (double scalar):
    // no input fault, PFS exactly 1 and CFS-LC not above max_cfs (see run_lane_check_braking).
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const fsmh::Params& p = setup.params;
    const double dx = o.x[k] - e.x[k];
    const bool in_range = (k > 0U) && car_inputs_in_range(e, o, k) &&
                          inside_range((e.vx[k] - e.vx[k - 1U]) * rate_, Ranges::ego_accel_abs_max_mps2);
    // The car reported (fill_perception's sensor range, the same expression: beyond it the controller
    // sees no object, PFS 0 and a_x = -0), the ego at its lane's centre and laterally still (D_rem is the
    // whole clearance, at lateral rest), the gate open.
    const bool reported = std::fabs(dx) <= config_.sensor_range_m;
    if (!in_range || !reported || !is_zero(e.y[k]) || !is_zero(e.vy[k]) || !is_zero(w_.ego_ay[k]) ||
        !threat_gate_open(k)) {
        return false;
    }
    const double v = e.vx[k];
    const double u = o.vx[k];
    const double gap_m = (dx - static_cast<double>(p.ego_length_m) / 2.0) - o.length_m / 2.0;  // dx > 0 (gate open)
    const double tau = static_cast<double>(p.tau_s);
    // PFS (metrics.hpp pfs_metric): 1 on the unsafe branch (d' < U) and on the empty band's crisp one
    // (d' < S): d' below both by a margin far above the rounding of either computation.
    const double safe_m = fast_path::pfs_safe_distance_m(p, v, u);
    const double unsafe_m = fast_path::pfs_unsafe_distance_m(p, v, u);
    const double d_m = gap_m - static_cast<double>(p.pfs_gap_margin_m);
    const double tol_m = 1e-6 * (1.0 + std::fabs(d_m) + std::fabs(safe_m) + std::fabs(unsafe_m));
    if (!(d_m < unsafe_m - tol_m) || !(d_m < safe_m - tol_m)) {
        return false;
    }
    if (r_.max_cfs >= 1.0) {
        return true;  // CFS-LC never exceeds 1
    }
    // CFS-LC (cfs_lc_positive_metric_with_times, the Setup's times to cover the clearance from rest):
    // 0 when not closing, else fuzzy on the gap against S = du (tau + t_comf), U = du (tau + t_ev).
    const double du = v - u;
    if (du < -1e-9) {
        return true;  // not closing: 0
    }
    if (!(du > 1e-9) || !(static_cast<double>(p.lat_clearance_m) > 0.0)) {
        return false;
    }
    const double s_m = du * tau + du * static_cast<double>(setup.t_reach_rest_comf_s);
    const double u_m = du * tau + du * static_cast<double>(setup.t_reach_rest_evasive_s);
    const double tol_lc_m = 1e-6 * (1.0 + std::fabs(gap_m) + std::fabs(s_m) + std::fabs(u_m));
    double cfs_lc_max = 1.0;
    if (gap_m > s_m + tol_lc_m) {
        cfs_lc_max = 0.0;  // beyond the safe distance (or the empty band's crisp 0)
    } else if ((s_m - u_m > tol_lc_m) && (gap_m > u_m + tol_lc_m)) {
        cfs_lc_max = std::min(1.0, (s_m - gap_m + tol_lc_m) / (s_m - u_m - tol_lc_m)) + 1e-9;  // on the ramp
    }
    return cfs_lc_max <= r_.max_cfs;
}

void CaseRunner::run_lane_check_braking(const fsmh::Setup& setup, fsmh::AnyState& state) {
    // FSM-H's lane check right after its tau stage (paper Fig. 3: it brakes while it checks the lane):
    // every lane-check tick commands a_y = 0 and eq. 7's a_x = -PFS b_comf at once (no ramp unless
    // fsm_h_brake_rise_limited), phase lane_check. Where PFS is provably 1 the command is a_x = -b_comf
    // exactly, its max_pfs 1, and where CFS-LC provably does not exceed max_cfs no maximum moves either:
    // such ticks are applied without the controller, whose state then holds the lane check's count, the
    // deceleration b_comf and the reaction. The margins are the double build's (as completion_settles).
    constexpr bool double_scalar = sizeof(fsmh::real_t) == sizeof(double);
    const fsmh::Params& p = setup.params;
    fsmh::fsm_h::State& st = state.fsm_h;
    if (!double_scalar || done_ || (state.model != fsmh::Model::fsm_h) || (p.fsm_h_brake_rise_limited != 0U) ||
        (st.stage != kStageTau) || (st.stage_ticks < setup.tau_ticks) || (st.steering != 0U) ||
        (setup.lane_check_ticks < 1)) {
        return;
    }
    fsmh::Command braking = waiting_command(fsmh::Phase::lane_check);
    braking.ax_mps2 = -(fsmh::R(1.0) * p.b_comf_mps2);  // fsm_h::step: demand = PFS b_comf, a_x = -demand
    braking.why.pfs.value = fsmh::R(1.0);
    std::int32_t ran = 0;
    while ((ran < setup.lane_check_ticks) && !done_ && lane_check_tick_known(setup, i_)) {
        apply_no_steer(braking);
        ++ran;
    }
    if (ran == 0) {
        return;
    }
    st.stage = kStageLaneCheck;
    st.stage_ticks = ran;
    st.decel_mps2 = fsmh::R(1.0) * p.b_comf_mps2;
    st.reacted = 1U;
    wait_stats_.lane_ticks_run += ran;
}

}  // namespace fsmh_sim
