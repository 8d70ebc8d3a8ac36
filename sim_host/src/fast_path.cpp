// fsmh-sim — the fast path's proofs (docs/reference-simulation.md "The fast path"): which ticks of a
// cut-in cannot change any output, so that the sweep need not step them. Every argument is
// conservative: when in doubt, step.
#include <algorithm>
#include <cmath>

#include "fsmh/types.hpp"
#include "fsmh_sim/scenario.hpp"

#include "fast_path_common.hpp"

namespace fsmh_sim {

using fast_path::is_zero;
using fast_path::pfs_safe_distance_m;

bool CaseRunner::inert() const {
    if (!has_last_ || done_ || config_.scenario != ScenarioKind::cut_in || target_ != 0 || !last_nominal_zero_ ||
        !ego_size_matches()) {
        return false;
    }
    const std::size_t i = i_;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    // Laterally still: no commanded a_y, and at most the residue of a manoeuvre's rounding in
    // v_y (a few 1e-17 m/s after a completion): 1e-9 m/s moves the ego by less than 1e-7 m over
    // any case, far inside every margin below (1 cm), and no metric, gate or fault reads it then.
    constexpr double kStill_mps = 1e-9;
    if (std::fabs(e.vy[i]) > kStill_mps || !is_zero(w_.ego_ay[i])) {
        return false;
    }
    const double length = (e.length_m + o.length_m) / 2.0;
    const double ahead_gap = (e.x[i] - o.x[i]) - length;   // > 0: ego fully ahead
    const double behind_gap = (o.x[i] - e.x[i]) - length;  // > 0: ego fully behind
    const double v = e.vx[i];
    const double u = o.vx[i];
    // (a) Ahead and not slower: the gate's "ego ahead" early-out holds for ever,
    // so every metric is 0 and every model nominal.
    // Both gaps need a margin over the rounding of the positions: at equal speeds a gap of a
    // few ulps stays one only on the precomputed profile; the loop's own running sum of the
    // positions can close it and make the footprints overlap (a crash at gap 0 found by a
    // sensitivity study with b_lead_max = 3 m/s^2, where PFS is 0 even at gap 0).
    constexpr double kGapEps_m = 1e-6;
    if (ahead_gap > kGapEps_m && v >= u) {
        return true;
    }
    // (c) Beside each other for good: both laterally still (the car's lane change is over), the
    // lateral gap positive by 1 cm. The threat gate then stays closed (gate_lateral: a gap with no
    // lateral approach) whatever the longitudinal distance, so every metric is 0 and every fuzzy
    // model nominal; no footprint can overlap, and each sample's TTC is at least its lateral part,
    // min(g_y / 0.001, 4) = 4 (docs/reference-simulation.md "Outputs per case").
    const fsmh::Model fuzzy = config_.model;
    const bool fuzzy_model = (fuzzy == fsmh::Model::fsm || fuzzy == fsmh::Model::fsm_lc || fuzzy == fsmh::Model::fsm_h);
    // With the ego's v_y residue the gate's closing speed is that residue (< 1e-9 m/s), and the
    // gate stays closed only if the pass time gross/du is finite: equal speeds give an infinite
    // one and an open gate, so the residue is accepted only with |du| > 1 cm/s (the pass time is
    // then below 1e6 s, the lateral gap over the closing speed above 1e7 s). Nominal commands
    // keep both speeds constant.
    const bool ego_lat_zero = is_zero(e.vy[i]) || (std::fabs(e.vx[i] - o.vx[i]) > 0.01);
    if (fuzzy_model && ego_lat_zero && i > w_.n_preroll && is_zero(o.vy[i])) {
        const double lat_gap_m = (std::fabs(o.y[i] - e.y[i]) - e.width_m / 2.0) - o.width_m / 2.0;
        if (lat_gap_m > 0.01) {
            return true;
        }
    }
    // (b) Behind, not faster: the gap never shrinks, CFS/CFS-LC are 0 (du <= 0), and PFS/PFS-LC
    // stay 0 if the gap exceeds their safe distance now (both speeds stay constant while the
    // commands are nominal, so the safe distance does), with a margin of 2 cm that covers the
    // wire's quantisation of what the controller sees. Only the fuzzy models are covered.
    const fsmh::Model model = config_.model;
    if (!(behind_gap > kGapEps_m && v <= u) ||
        (model != fsmh::Model::fsm && model != fsmh::Model::fsm_lc && model != fsmh::Model::fsm_h)) {
        return false;
    }
    constexpr double kMargin_m = 0.02;
    const fsmh::Params& p = setup_.params;
    const double tau = static_cast<double>(p.tau_s);
    const double lead_stop_m = u * u / (2.0 * static_cast<double>(p.b_lead_max_mps2));
    if (model == fsmh::Model::fsm_lc) {
        const double s_lc = std::max(
            v * (tau + static_cast<double>(setup_.t_lc_comf_s)) - lead_stop_m + static_cast<double>(p.d_margin_m),
            0.5 * v);
        return behind_gap > s_lc + kMargin_m;
    }
    const double s_pfs = pfs_safe_distance_m(p, v, u);
    return behind_gap - static_cast<double>(p.pfs_gap_margin_m) > s_pfs + kMargin_m;
}

void CaseRunner::fast_forward() {
    fsmh::Command nominal{};
    nominal.phase = fsmh::Phase::nominal;
    while (!done_) {
        apply(nominal);
    }
}

bool CaseRunner::ego_size_matches() const {
    const fsmh::Params& p = setup_.params;
    return (std::fabs(static_cast<double>(p.ego_length_m) - w_.ego.length_m) <= 1e-6) &&
           (std::fabs(static_cast<double>(p.ego_width_m) - w_.ego.width_m) <= 1e-6);
}

bool CaseRunner::prefix_inputs_in_range(std::size_t k) const {
    // make_perception()'s values at sample k, against check_perception()'s ranges with a relative
    // margin of 1e-6 (a float32 rounding is below 6e-8).
    using Ranges = fsmh::InputRanges;
    const auto inside = fast_path::inside_range;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    if (k > 0U) {
        // Within the prefix only these can grow: the car's lateral speed (its pre-roll ramp) and its
        // lateral offset; the ego keeps its speed and lane, the car its speed and size, and the
        // car ahead comes closer (du > 0, gap > 0), so the rest was checked at k = 0.
        return inside(o.y[k] - e.y[k], Ranges::rel_y_abs_max_m) &&
               inside(o.vy[k], Ranges::lat_speed_abs_max_mps) &&
               inside((e.vx[k] - e.vx[k - 1U]) * rate_, Ranges::ego_accel_abs_max_mps2);
    }
    const std::size_t prev = w_.n_samples - 1U;
    const bool ego_ok = (e.vx[k] >= 0.0) && inside(e.vx[k], Ranges::ego_speed_max_mps) &&
                        inside((e.vx[k] - e.vx[prev]) * rate_, Ranges::ego_accel_abs_max_mps2) &&
                        inside(e.y[k], Ranges::ego_lat_pos_abs_max_m) &&
                        inside(e.vy[k], Ranges::lat_speed_abs_max_mps);
    // The car's values are checked whether it is perceived yet or not (it may come into the
    // sensor's range later in the prefix).
    const bool car_ok = inside(o.x[k] - e.x[k], Ranges::rel_x_abs_max_m) &&
                        inside(o.y[k] - e.y[k], Ranges::rel_y_abs_max_m) && (o.vx[k] >= 0.0) &&
                        inside(o.vx[k], Ranges::target_speed_max_mps) &&
                        inside(o.vy[k], Ranges::lat_speed_abs_max_mps) && (o.length_m > 1e-3) &&
                        inside(o.length_m, Ranges::length_max_m) && (o.width_m > 1e-3) &&
                        inside(o.width_m, Ranges::width_max_m);
    return ego_ok && car_ok;
}

bool CaseRunner::outcome_settled() const {
    if (!has_last_ || done_ || config_.scenario != ScenarioKind::cut_in || target_ != 0 || trace_ != nullptr ||
        !ego_size_matches()) {
        return false;
    }
    const fsmh::Model model = config_.model;
    if (model != fsmh::Model::fsm && model != fsmh::Model::fsm_lc && model != fsmh::Model::fsm_h) {
        return false;
    }
    const double min_ttc = r_.min_ttc;
    if (std::isnan(min_ttc)) {
        return false;
    }
    const std::size_t i = i_;  // the next index to run: every sample before it is final and counted
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const double length = (e.length_m + o.length_m) / 2.0;  // centre distance at which the bumpers touch
    // (A) Inert: every future command is nominal, the ego keeps its speed, and the remaining
    // samples' TTC is 10 (ego fully ahead) or 4 (behind and not faster; docs "Outputs per case").
    if (inert()) {
        const bool ahead = (e.x[i] - o.x[i]) - length > 0.0;
        const bool beside = (std::fabs(o.y[i] - e.y[i]) - e.width_m / 2.0) - o.width_m / 2.0 > 0.01;
        return min_ttc <= ((ahead && !beside) ? 10.0 : 4.0);
    }
    // (C) An evasive manoeuvre completing beside the car, away from it.
    if ((model != fsmh::Model::fsm) && completion_settles()) {
        return true;
    }
    // (B) A braking model that has reacted: its commanded a_x is never positive (FSM: -decel with
    // decel >= 0; FSM-H: -PFS b_comf or 0), so the ego's speed never rises again and du <= du_now.
    // The ego must also be laterally still: a lateral manoeuvre under way could still end in an
    // input fault (lateral position or speed out of the range table), and faults are an output.
    if (model == fsmh::Model::fsm_lc || r_.react_step < 0 || !is_zero(e.vy[i]) || !is_zero(w_.ego_ay[i])) {
        return false;
    }
    const fsmh::Params& p = setup_.params;
    constexpr double kEps_m = 1e-6;  // far above the rounding of any position over a case
    const double v = e.vx[i];
    const double u = o.vx[i];
    const double du = v - u;
    const double gap = (o.x[i] - e.x[i]) - length;  // bumper gap, ego behind
    const double horizon_s = static_cast<double>(w_.n_samples - i) / rate_;
    // No future gap is smaller: the ego at most keeps today's closing speed to the end, or, in
    // the braking tail (braking_tail_bound), its braking holds the gap above a level of its own.
    if ((du > 0.0) && braking_tail_share_settles()) {
        return true;  // the braking tail's second argument settles every output at once
    }
    const TailBound tail = braking_tail_bound();
    const double gap_min = std::max(gap - std::max(du, 0.0) * horizon_s - kEps_m, tail.gap_low_m);
    if (!(gap_min > kEps_m)) {
        return false;  // a crash stays possible
    }
    // TTC: the longitudinal part alone is at least min(gap_min / du_now, 4): exactly the cap 4
    // when du <= 0 or gap_min / du_now >= 4 (min(., 4) of a larger value), else a bound that gets
    // a relative margin for its rounding.
    const double ratio = (du > 0.0) ? gap_min / du : 4.0;
    const bool capped = !(ratio < 4.0);
    if ((capped ? !(min_ttc <= 4.0) : !(min_ttc <= ratio * (1.0 - 1e-12))) && !tail_ttc_holds(tail, min_ttc)) {
        return false;
    }
    // PFS: S grows with the ego speed and S - U >= d_margin, so PFS <= (S(v_now) - d'_min)/d_margin.
    const double tau = static_cast<double>(p.tau_s);
    const double s_now = pfs_safe_distance_m(p, v, u);
    const double d_min = gap_min - static_cast<double>(p.pfs_gap_margin_m);
    if (tail.valid) {
        if (!(tail.pfs_max <= r_.max_pfs)) {
            return false;  // the tail's own bound on every future PFS
        }
    } else if (r_.max_pfs < 1.0 && s_now >= d_min) {
        const double d_margin = static_cast<double>(p.d_margin_m);
        if (!(d_margin > 0.0) || !((s_now - d_min) / d_margin < r_.max_pfs * (1.0 - 1e-9))) {
            return false;
        }
    }
    // min_brake_ax: with no future PFS above max_pfs (and CFS 0, below), no future demand exceeds
    // max_pfs b_comf, computed as the controller computes it (eq. 3 with CFS = 0, eq. 7; rounding
    // is monotone), and the ramp and cap only lower it. The deceleration applied so far must
    // have reached it already (the ramp or the delay may have held it back).
    // In the braking tail the tail's own bound may be the lower one (its slack covers the rounding).
    const fsmh::real_t peak_demand_mps2 = static_cast<fsmh::real_t>(r_.max_pfs) * p.b_comf_mps2;
    const bool demand_reached =
        (static_cast<double>(peak_demand_mps2) <= -r_.min_brake_ax) ||
        (tail.valid && (tail.pfs_max * static_cast<double>(p.b_comf_mps2) * (1.0 + 1e-6) <= -r_.min_brake_ax));
    if (!demand_reached) {
        return false;
    }
    if (du > 0.0) {
        double closing_bound_m = 0.0;
        if (model == fsmh::Model::fsm) {
            // CFS: with a_e <= 0, S <= du tau + du^2/(2 b_comf); the crisp branch's du^2/|2a| with
            // du < tau |a| is below tau^2 |a|/2, |a| at most the deceleration cap or b_comf.
            const double a_max = std::max(static_cast<double>(p.decel_cap_mps2), static_cast<double>(p.b_comf_mps2));
            closing_bound_m = std::max(du * tau + du * du / (2.0 * static_cast<double>(p.b_comf_mps2)),
                                       tau * tau * a_max / 2.0);
            if (r_.max_cfs >= 1.0 && !(-r_.min_brake_ax >= static_cast<double>(p.decel_cap_mps2))) {
                return false;  // CFS may still demand up to the cap, more than applied so far
            }
            if (r_.max_cfs >= 1.0) {
                closing_bound_m = 0.0;  // CFS cannot exceed 1: its maximum is already final
            }
        } else {
            // FSM-H: CFS-LC > 0 (which alone could start steering) needs gap < du (tau + t_reach),
            // t_reach at most the time to cover the whole clearance from rest with a_y_comf.
            const double t_reach = static_cast<double>(setup_.t_reach_rest_comf_s);
            closing_bound_m = du * (tau + t_reach);
        }
        if (!(gap_min > closing_bound_m + kEps_m)) {
            return false;
        }
    }
    return true;
}

namespace {
/// fuzzy_metric (metrics.hpp) in double: the value of a distance against a safe and an unsafe one.
double fuzzy_value(double dist_m, double safe_m, double unsafe_m) {
    if (!(safe_m > unsafe_m)) {
        return (dist_m < safe_m) ? 1.0 : 0.0;
    }
    if (dist_m > safe_m) {
        return 0.0;
    }
    if (dist_m < unsafe_m) {
        return 1.0;
    }
    return (dist_m - safe_m) / (unsafe_m - safe_m);
}
}  // namespace

bool CaseRunner::completion_settles() const {
    // FSM-LC or FSM-H in the latched completion of a manoeuvre (docs/models.md "Completion"), the
    // step command on unlimited actuation. Every tick until |v_y| is back to lat_stop_speed commands
    // a_y = -completion_decel() in the escape direction, b = min(v^2/(2 D_rem + v dt), a_y_evasive,
    // v/dt), so v_y keeps its sign and falls; the completion lasts at most about
    // max((2 D_rem + v dt)/v, v/a_y_evasive) (taken twice, plus 5 ticks). Then the steering ends,
    // a_y is 0 and |v_y| stays at most lat_stop_speed. The ego is beside the car (lateral gap > 1 cm)
    // and moves away from it, the car is laterally still for good: the lateral gap never shrinks,
    // no footprint can overlap, and every TTC sample has its lateral part min(g_y / 0.001, 4) = 4.
    // The threat gate counts the ego's speed away from the car as approach [decision, docs/models.md
    // "Threat gating"], so during the completion it may stay open: PFS-LC (FSM-LC) and PFS (FSM-H)
    // are then at most their value at the smallest gap the completion can leave, gap - du T
    // (speeds are constant: FSM-LC never brakes, FSM-H not while it steers). After the completion
    // the closing speed is at most lat_stop_speed and the gate stays closed if the lateral gap over
    // it exceeds the pass time gross/du (+ the gate's margin), which only falls from now on (and is
    // negative for a slower ego); |du| > 1 cm/s keeps it finite. Every metric is then 0; CFS-LC,
    // latched on its completion branch while steering, is negative (max_cfs, cfs_lc_steered stay).
    // The completion's a_y keeps one sign (no new sign change), after it |v_y| <= lat_stop_speed
    // (no drift), and the lateral position stays inside the input ranges.
    const fsmh::Model model = config_.model;
    const fsmh::Params& p = setup_.params;
    // With a float scalar the controller ends the completion on v_y <= lat_stop_speed in float while
    // the runner's drift check compares in double: a v_y within a float ulp above it would end the
    // steering and still count as drift, so the argument is the double build's only.
    constexpr bool double_scalar = sizeof(fsmh::real_t) == sizeof(double);
    if (!double_scalar || !last_completion_ || (model != fsmh::Model::fsm_lc && model != fsmh::Model::fsm_h) ||
        (p.lat_completion_latched == 0U) || (p.lat_jerk_limited != 0U) ||
        (config_.lat_actuation != LatActuation::unlimited) || !(r_.min_ttc <= 4.0)) {
        return false;
    }
    const std::size_t i = i_;
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    if ((i <= w_.n_preroll) || !is_zero(o.vy[i])) {
        return false;
    }
    const double dy = e.y[i] - o.y[i];  // the ego's side of the car
    const double vy = e.vy[i];
    const double lat_gap_m = (std::fabs(dy) - e.width_m / 2.0) - o.width_m / 2.0;
    const bool moving_away = ((dy > 0.0) && (vy > 0.0)) || ((dy < 0.0) && (vy < 0.0));
    const double du = e.vx[i] - o.vx[i];
    // The last a_y opposes v_y: the manoeuvre is stopping, not escaping.
    if (!moving_away || !(lat_gap_m > 0.01) || !(std::fabs(du) > 0.01) || !(w_.ego_ay[i] * vy < 0.0)) {
        return false;
    }
    const double v = std::fabs(vy);
    const double dt = 1.0 / rate_;
    const double a_ev = static_cast<double>(p.a_y_evasive_mps2);
    const double stop_speed = static_cast<double>(p.lat_stop_speed_mps);
    if (!(a_ev > 0.0) || !(stop_speed > 0.0) || !(last_lat_remaining_m_ >= 0.0)) {
        return false;
    }
    // Input ranges: the completion stops within max(D_rem + v dt, v^2/(2 a_y_evasive) + v dt), then
    // moves at most lat_stop_speed per second.
    const double horizon_s = static_cast<double>(w_.n_samples - i) / rate_;
    const double travel_m = std::max(last_lat_remaining_m_ + v * dt, v * v / (2.0 * a_ev) + v * dt) +
                            stop_speed * horizon_s + 0.01;
    if (!(std::fabs(e.y[i]) + travel_m < static_cast<double>(fsmh::InputRanges::ego_lat_pos_abs_max_m)) ||
        !(std::fabs(dy) + travel_m < static_cast<double>(fsmh::InputRanges::rel_y_abs_max_m)) ||
        !(v < static_cast<double>(fsmh::InputRanges::lat_speed_abs_max_mps))) {
        return false;
    }
    // After the completion the gate stays closed.
    const double gross_m = (std::fabs(o.x[i] - e.x[i]) + e.length_m / 2.0) + o.length_m / 2.0;
    const double pass_s = gross_m / du;
    const double pass_high_s = pass_s + std::fabs(pass_s) * 1e-4 + static_cast<double>(p.gate_time_margin_s) + 1e-3;
    if (!((lat_gap_m * (1.0 - 1e-4)) / stop_speed > pass_high_s)) {
        return false;
    }
    // During it: every PFS-LC / PFS at most its value at the smallest gap.
    const double completion_s =
        2.0 * std::max((2.0 * last_lat_remaining_m_ + v * dt) / v, v / a_ev) + 5.0 * dt;
    const double gap_m = (o.x[i] - e.x[i]) - (e.length_m + o.length_m) / 2.0;
    const double gap_min_m = gap_m - std::max(du, 0.0) * completion_s;
    const double u_e = e.vx[i];
    const double u_l = o.vx[i];
    const double tau = static_cast<double>(p.tau_s);
    const double lead_stop_m = u_l * u_l / (2.0 * static_cast<double>(p.b_lead_max_mps2));
    double pfs_bound = 1.0;
    if (model == fsmh::Model::fsm_lc) {
        const double floor_m = 0.5 * u_e;
        const double d_margin = static_cast<double>(p.d_margin_m);
        const double safe =
            std::max(u_e * (tau + static_cast<double>(setup_.t_lc_comf_s)) - lead_stop_m + d_margin, floor_m);
        const double unsafe = std::max(u_e * (tau + static_cast<double>(setup_.t_lc_evasive_s)) - lead_stop_m, floor_m);
        pfs_bound = fuzzy_value(gap_min_m, safe, unsafe);
    } else {
        const double safe = pfs_safe_distance_m(p, u_e, u_l);
        const double unsafe = fast_path::pfs_unsafe_distance_m(p, u_e, u_l);
        pfs_bound = fuzzy_value(gap_min_m - static_cast<double>(p.pfs_gap_margin_m), safe, unsafe);
    }
    return (r_.max_pfs >= 1.0) || (pfs_bound + 1e-3 <= r_.max_pfs);
}

std::size_t CaseRunner::skip_quiet_prefix() {
    const fsmh::Model model = config_.model;
    if (done_ || has_last_ || i_ != 0U || config_.scenario != ScenarioKind::cut_in || trace_ != nullptr ||
        (model != fsmh::Model::fsm && model != fsmh::Model::fsm_lc && model != fsmh::Model::fsm_h) ||
        !ego_size_matches()) {
        return 0U;
    }
    const fsmh::Params& p = setup_.params;
    Track& e = w_.ego;
    const Track& o = w_.others[0];
    const double u_e = e.vx[0];
    const double u_c = o.vx[0];
    const double du = u_e - u_c;
    if (!(du > 0.0)) {
        return 0U;  // not closing: the general loop (and inert()) handle it
    }
    const double tau = static_cast<double>(p.tau_s);
    const double lead_stop_m = u_c * u_c / (2.0 * static_cast<double>(p.b_lead_max_mps2));
    // The largest safe distance a triggering metric can have at these speeds (gap form).
    double threshold_m = 0.0;
    if (model == fsmh::Model::fsm || model == fsmh::Model::fsm_h) {
        // PFS on d' = gap - margin: S = u_e tau + u_e^2/(2 b_comf) - u_c^2/(2 b_lead) + d_margin.
        threshold_m = pfs_safe_distance_m(p, u_e, u_c) + static_cast<double>(p.pfs_gap_margin_m);
    }
    if (model == fsmh::Model::fsm) {
        // CFS at a_e = 0: u1 = u_e > u_c, S = du tau + du^2/(2 b_comf).
        threshold_m = std::max(threshold_m, du * tau + du * du / (2.0 * static_cast<double>(p.b_comf_mps2)));
    } else {
        // CFS-LC positive branch of a laterally still ego: S = du (tau + t_reach(D_rem, 0, a_y_comf))
        // with D_rem at most the clearance; FSM-LC's PFS-LC: max(u_e (tau + T_LC) - u_c^2/(2 b_lead)
        // + d_margin, u_e/2) on the plain gap.
        const double t_reach = static_cast<double>(setup_.t_reach_rest_comf_s);
        threshold_m = std::max(threshold_m, du * (tau + t_reach));
        if (model == fsmh::Model::fsm_lc) {
            const double s_lc = std::max(u_e * (tau + static_cast<double>(setup_.t_lc_comf_s)) - lead_stop_m +
                                             static_cast<double>(p.d_margin_m),
                                         0.5 * u_e);
            threshold_m = std::max(threshold_m, s_lc);
        }
    }
    if (!std::isfinite(threshold_m)) {
        return 0U;
    }
    // Conservative margin: metres of rounding are impossible, a centimetre is plenty.
    constexpr double kMargin_m = 0.01;
    const double length = (e.length_m + o.length_m) / 2.0;
    std::size_t k = 0U;
    // Index k is skipped only if its own gap clears the threshold; the gap shrinks by about du/rate
    // per index, so the loop stops at the first index that does not (checked exactly, per index).
    while (k + 1U < w_.n_loop) {
        w_.ensure(k + 2U);
        const double gap = (o.x[k] - e.x[k]) - length;
        // Quiet at k: too far for any triggering metric, or (ego still behind the cut-in car's
        // rear) the JRC threat gate is closed, so every metric is 0 whatever the distance.
        const bool quiet = (gap > threshold_m + kMargin_m) || ((gap > kMargin_m) && threat_gate_closed(k));
        if (!quiet || !prefix_inputs_in_range(k)) {
            break;
        }
        // The nominal step of the loop (profile speed followed: u_e; no lateral motion).
        e.vx[k + 1] = std::max(std::min(e.vx[k + 1], u_e + 1.0 / rate_), u_e - 1.0 / rate_);
        e.x[k + 1] = e.x[k] + e.vx[k + 1] / rate_;
        ++k;
    }
    if (k == 0U) {
        return 0U;
    }
    // TTC of the skipped samples: h/du decreases along the approach, so their longitudinal TTC is
    // at least that of the last one (capped at 4: exactly 4 for all of them when the last one's
    // h/du is not below 4), and the TTC is at least its longitudinal part (no NaN: du > 0).
    const double h_last = (o.x[k - 1] - e.x[k - 1]) - length;
    skipped_ttc_bound_ = h_last / du;
    skipped_ttc_capped_ = !(skipped_ttc_bound_ < 4.0);
    skipped_ = k;
    ttc_next_ = k;
    i_ = k;
    calls_ = static_cast<std::int32_t>(k);
    r_.first_control_step = 0;  // the first call would have been at index 0
    run_to_next_call();
    return k;
}

bool CaseRunner::threat_gate_closed(std::size_t k) const {
    // fsmh::threat_gate (docs/models.md "Threat gating") for the cut-in car at sample k of the
    // nominal prefix, from the world's values in double, with margins that cover the rounding
    // of the perception to real_t (float32 included): closed only when it is closed by far.
    const Track& e = w_.ego;
    const Track& o = w_.others[0];
    const fsmh::Params& p = setup_.params;
    if (!is_zero(e.vy[k])) {
        return false;  // the nominal prefix has a laterally still ego; anything else steps
    }
    const fast_path::GateTerms g = fast_path::gate_terms(p, e, o, k);
    if (!(g.lat_gap_m > 1e-3)) {
        return false;
    }
    // Laterally still ego: the closing speed is the car's lateral speed towards the ego.
    if (g.closing_mps < 0.0 || is_zero(g.closing_mps)) {
        return true;  // not approaching laterally: gate_lateral (the sign survives rounding)
    }
    if (!(g.du > 1e-3)) {
        return false;  // equal or opening speeds: the gate's pass time is infinite or negative
    }
    return g.lat_gap_m / g.closing_mps > g.pass_s(p, o) * (1.0 + 1e-4) + 1e-3;
}

void CaseRunner::settle() {
    settled_ = true;
    done_ = true;
    r_.end_step = static_cast<std::int32_t>(w_.n_loop) - 1;
}

}  // namespace fsmh_sim
