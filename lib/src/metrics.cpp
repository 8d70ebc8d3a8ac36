// fsmh — fuzzy safety metrics (formulas and sources in metrics.hpp).
//
// Operation order follows docs/reference-simulation.md literally where the public reference
// defines the metric (PFS, CFS), so that results agree bit for bit.
#include "fsmh/metrics.hpp"

#include "fsmh/kinematics.hpp"

namespace fsmh {

namespace {

Metric make_metric(real_t value, real_t dist, real_t safe, real_t unsafe, Branch branch) noexcept {
    Metric m{};
    m.value = value;
    m.dist_m = dist;
    m.safe_dist_m = safe;
    m.unsafe_dist_m = unsafe;
    m.branch = branch;
    return m;
}

Metric zero_metric(Branch branch, real_t dist) noexcept {
    return make_metric(R(0.0), dist, R(0.0), R(0.0), branch);
}

}  // namespace

Metric fuzzy_metric(real_t dist_m, real_t safe_m, real_t unsafe_m) noexcept {
    if (!(safe_m > unsafe_m)) {
        // Empty band [decision]: crisp at the safe distance.
        return make_metric((dist_m < safe_m) ? R(1.0) : R(0.0), dist_m, safe_m, unsafe_m, Branch::crisp);
    }
    if (dist_m > safe_m) {
        return make_metric(R(0.0), dist_m, safe_m, unsafe_m, Branch::safe);
    }
    if (dist_m < unsafe_m) {
        return make_metric(R(1.0), dist_m, safe_m, unsafe_m, Branch::unsafe);
    }
    // A distance that overflowed to infinity (an extreme but valid parameter set,
    // found by fuzzing) makes the ramp inf/inf: take its limit, 1.
    const real_t ramp = (dist_m - safe_m) / (unsafe_m - safe_m);
    return make_metric(std::isnan(ramp) ? R(1.0) : ramp, dist_m, safe_m, unsafe_m, Branch::ramp);
}

Metric pfs_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m) noexcept {
    const real_t u_e = ego_speed_mps;
    const real_t u_l = lead_speed_mps;
    const real_t tau = p.tau_s;
    const real_t lead_stop_m = u_l * u_l / (R(2.0) * p.b_lead_max_mps2);
    // JRC: d_safe = u_e*tau + u_e^2/8 - u_c^2/14 + 2 on d' = d - 2 (eq. 1 with the
    // reference's margins: 4 m on the safe side, 2 m on the unsafe side).
    const real_t safe = u_e * tau + u_e * u_e / (R(2.0) * p.b_comf_mps2) - lead_stop_m + p.d_margin_m;
    const real_t unsafe = u_e * tau + u_e * u_e / (R(2.0) * p.b_max_mps2) - lead_stop_m;
    return fuzzy_metric(gap_m - p.pfs_gap_margin_m, safe, unsafe);
}

Metric cfs_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t ego_accel_mps2,
                  real_t gap_m) noexcept {
    const real_t u_e = ego_speed_mps;
    const real_t u_l = lead_speed_mps;
    const real_t tau = p.tau_s;
    if (u_e <= u_l) {
        return zero_metric(Branch::not_closing, gap_m);
    }
    const real_t a_f = max_r(ego_accel_mps2, -p.b_comf_mps2);
    const real_t u1 = u_e + tau * a_f;
    if (u1 < u_l) {
        // The ego, decelerating, would fall below the lead's speed within tau:
        // crisp on the stopping-to-match distance du^2/|2a| (raw a, JRC).
        // Here a_f < 0 strictly, so |2a| > 0.
        const real_t du = u_e - u_l;
        const real_t match_m = du * du / abs_r(R(2.0) * ego_accel_mps2);
        return make_metric((gap_m < match_m) ? R(1.0) : R(0.0), gap_m, match_m, match_m, Branch::crisp);
    }
    const real_t closing_m = (u_e + a_f * tau / R(2.0) - u_l) * tau;
    const real_t du1 = u_e + a_f * tau - u_l;
    const real_t safe = closing_m + du1 * du1 / (R(2.0) * p.b_comf_mps2);
    const real_t unsafe = closing_m + du1 * du1 / (R(2.0) * p.b_max_mps2);
    return fuzzy_metric(gap_m, safe, unsafe);
}

Metric pfs_lc_metric(const Setup& s, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m) noexcept {
    const Params& p = s.params;
    const real_t u_e = ego_speed_mps;
    const real_t u_l = lead_speed_mps;
    const real_t lead_stop_m = u_l * u_l / (R(2.0) * p.b_lead_max_mps2);
    const real_t floor_m = R(0.5) * u_e;
    const real_t safe = max_r(u_e * (p.tau_s + s.t_lc_comf_s) - lead_stop_m + p.d_margin_m, floor_m);
    const real_t unsafe = max_r(u_e * (p.tau_s + s.t_lc_evasive_s) - lead_stop_m, floor_m);
    return fuzzy_metric(gap_m, safe, unsafe);
}

Metric cfs_lc_positive_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m,
                              real_t lat_remaining_m, real_t lat_speed_escape_mps) noexcept {
    const real_t du = ego_speed_mps - lead_speed_mps;
    if (!(du > R(0.0)) || !(lat_remaining_m > R(0.0))) {
        return zero_metric(Branch::not_closing, gap_m);
    }
    // The longitudinal distance closed while reacting (tau) and while moving
    // the remaining lateral distance with each lateral acceleration limit.
    const real_t t_comf = time_to_cover_s(lat_remaining_m, lat_speed_escape_mps, p.a_y_comf_mps2, p.lat_jerk_mps3);
    const real_t t_ev = time_to_cover_s(lat_remaining_m, lat_speed_escape_mps, p.a_y_evasive_mps2, p.lat_jerk_mps3);
    return cfs_lc_positive_metric_with_times(p, ego_speed_mps, lead_speed_mps, gap_m, lat_remaining_m, t_comf, t_ev);
}

Metric cfs_lc_positive_metric_with_times(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m,
                                         real_t lat_remaining_m, real_t t_comf_s, real_t t_ev_s) noexcept {
    const real_t du = ego_speed_mps - lead_speed_mps;
    if (!(du > R(0.0)) || !(lat_remaining_m > R(0.0))) {
        return zero_metric(Branch::not_closing, gap_m);
    }
    const real_t safe = du * p.tau_s + du * t_comf_s;
    const real_t unsafe = du * p.tau_s + du * t_ev_s;
    return fuzzy_metric(gap_m, safe, unsafe);
}

Metric cfs_lc_completion_metric(const Params& p, real_t lat_remaining_m, real_t lat_speed_escape_mps,
                                real_t lat_accel_escape_mps2) noexcept {
    if (!(lat_speed_escape_mps > R(0.0))) {
        return zero_metric(Branch::not_closing, lat_remaining_m);
    }
    const real_t stop_comf = lateral_stop_distance_from_accel_m(lat_speed_escape_mps, lat_accel_escape_mps2,
                                                                p.a_y_comf_mps2, p.lat_jerk_mps3);
    const real_t stop_ev = lateral_stop_distance_from_accel_m(lat_speed_escape_mps, lat_accel_escape_mps2,
                                                              p.a_y_evasive_mps2, p.lat_jerk_mps3);
    Metric m = fuzzy_metric(lat_remaining_m, stop_comf, stop_ev);
    m.value = -m.value;
    if (m.value < R(0.0)) {
        m.branch = Branch::completion;
    }
    return m;
}

PairGeometry pair_geometry(const Params& p, const Perception& in, const Object& object) noexcept {
    PairGeometry g{};
    const real_t half_len_e = p.ego_length_m / R(2.0);
    const real_t half_len_t = object.length_m / R(2.0);
    const real_t half_w_e = p.ego_width_m / R(2.0);
    const real_t half_w_t = object.width_m / R(2.0);
    const real_t abs_dx = abs_r(object.rel_x_m);
    const real_t abs_dy = abs_r(object.rel_y_m);
    // JRC: d = (|dx| - 2.15) - 2.15, gross length |dx| + 2.15 + 2.15, g_y = (|dy| - 0.95) - 0.95.
    g.gap_m = (abs_dx - half_len_e) - half_len_t;
    g.gross_length_m = (abs_dx + half_len_e) + half_len_t;
    g.lat_gap_m = (abs_dy - half_w_e) - half_w_t;
    // Lateral approach speed for the gate (docs/models.md "Threat gating" [decision]):
    // by default the target's speed towards the ego plus the ego's speed away
    // from it, so that an escape under way keeps the threat evaluated instead of
    // releasing the gate mid-manoeuvre; optionally the physical closing rate
    // -d|dy|/dt = -sign(dy) (v_target - v_ego). With a laterally still ego (FSM,
    // JRC) both are the JRC s = -(target lateral speed).
    const real_t ego_term = (p.lat_gate_relative != 0U) ? -in.ego_lat_speed_mps : in.ego_lat_speed_mps;
    const real_t lat_speed_sum = object.lat_speed_mps + ego_term;
    g.lat_closing_mps = (object.rel_y_m < R(0.0)) ? lat_speed_sum : -lat_speed_sum;
    g.target_behind = (object.rel_x_m < R(0.0)) ? 1U : 0U;
    g.overlap = ((g.gap_m < R(0.0)) && (g.lat_gap_m < R(0.0))) ? 1U : 0U;
    return g;
}

bool object_in_escape_corridor(const Params& p, const Perception& in, const Object& o, std::int8_t side) noexcept {
    const real_t sign = (side > 0) ? R(1.0) : R(-1.0);
    const real_t y_ego = in.ego_lat_pos_m;
    const real_t remaining = max_r(R(0.0), p.lat_clearance_m - y_ego * sign);
    if (!(remaining > R(0.0))) {
        return false;  // at (or beyond) the clearance target: nothing left to sweep
    }
    const real_t horizon_s =
        time_to_cover_s(remaining, in.ego_lat_speed_mps * sign, p.a_y_comf_mps2, p.lat_jerk_mps3);
    const real_t half_w_e = p.ego_width_m / R(2.0);
    const real_t y_target = sign * p.lat_clearance_m;
    // The strip the ego's body enters: from its current edge on that side to its edge at the target.
    const real_t strip_lo = (sign > R(0.0)) ? (y_ego + half_w_e) : ((y_target - half_w_e) - p.corridor_margin_lat_m);
    const real_t strip_hi = (sign > R(0.0)) ? ((y_target + half_w_e) + p.corridor_margin_lat_m) : (y_ego - half_w_e);
    // The object's lateral extent over the manoeuvre (lane frame: y_ego + rel_y).
    const real_t y_o0 = y_ego + o.rel_y_m;
    const real_t y_o1 = y_o0 + o.lat_speed_mps * horizon_s;
    const real_t half_w_o = o.width_m / R(2.0);
    const bool lateral = ((min_r(y_o0, y_o1) - half_w_o) < strip_hi) && ((max_r(y_o0, y_o1) + half_w_o) > strip_lo);
    // Its longitudinal extent relative to the ego over the manoeuvre.
    const real_t x0 = o.rel_x_m;
    const real_t x1 = o.rel_x_m - (in.ego_speed_mps - o.speed_mps) * horizon_s;
    const real_t reach = (p.ego_length_m / R(2.0) + o.length_m / R(2.0)) + p.corridor_margin_lon_m;
    const bool longitudinal = (min_r(x0, x1) < reach) && (max_r(x0, x1) > -reach);
    return lateral && longitudinal;
}

bool threat_at_escape_target(const Params& p, const Perception& in, const Object& threat, std::int8_t side) noexcept {
    const real_t sign = (side > 0) ? R(1.0) : R(-1.0);
    const real_t y_ego = in.ego_lat_pos_m;
    const real_t remaining = max_r(R(0.0), p.lat_clearance_m - y_ego * sign);
    const real_t horizon_s =
        time_to_cover_s(remaining, in.ego_lat_speed_mps * sign, p.a_y_comf_mps2, p.lat_jerk_mps3);
    const real_t half_w_e = p.ego_width_m / R(2.0);
    const real_t y_target = sign * p.lat_clearance_m;
    const real_t band_lo = (y_target - half_w_e) - p.corridor_margin_lat_m;
    const real_t band_hi = (y_target + half_w_e) + p.corridor_margin_lat_m;
    const real_t y_o0 = y_ego + threat.rel_y_m;
    const real_t y_o1 = y_o0 + threat.lat_speed_mps * horizon_s;
    const real_t half_w_o = threat.width_m / R(2.0);
    return ((min_r(y_o0, y_o1) - half_w_o) < band_hi) && ((max_r(y_o0, y_o1) + half_w_o) > band_lo);
}

Branch threat_gate(const Params& p, const PairGeometry& g, real_t ego_speed_mps, real_t lead_speed_mps) noexcept {
    if (g.target_behind != 0U) {
        return Branch::gate_ahead;
    }
    if (g.lat_gap_m > R(0.0)) {
        const real_t closing = g.lat_closing_mps;
        if (closing <= R(0.0)) {
            return Branch::gate_lateral;
        }
        const real_t du = ego_speed_mps - lead_speed_mps;
        // JRC: plain division; du < 0 gives a negative pass time, du = 0 an infinite one.
        const real_t pass_time_s = ((du > R(0.0)) || (du < R(0.0))) ? (g.gross_length_m / du) : kInf;
        if (g.lat_gap_m / closing > pass_time_s + p.gate_time_margin_s) {
            return Branch::gate_lateral;
        }
    }
    return Branch::ramp;
}

}  // namespace fsmh
