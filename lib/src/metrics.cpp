// fsmh — fuzzy safety metrics (formulas and sources in metrics.hpp): the lateral ones and the
// escape checks; fuzzy_metric, pfs_metric, cfs_metric, pair_geometry and threat_gate are defined
// inline in metrics.hpp (which follows the public reference's operation order for PFS and CFS,
// docs/reference-simulation.md, so that results agree bit for bit).
#include "fsmh/metrics.hpp"

#include "fsmh/kinematics.hpp"

namespace fsmh {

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
        return detail::zero_metric(Branch::not_closing, gap_m);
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
        return detail::zero_metric(Branch::not_closing, gap_m);
    }
    const real_t safe = du * p.tau_s + du * t_comf_s;
    const real_t unsafe = du * p.tau_s + du * t_ev_s;
    return fuzzy_metric(gap_m, safe, unsafe);
}

Metric cfs_lc_completion_metric(const Params& p, real_t lat_remaining_m, real_t lat_speed_escape_mps,
                                real_t lat_accel_escape_mps2) noexcept {
    if (!(lat_speed_escape_mps > R(0.0))) {
        return detail::zero_metric(Branch::not_closing, lat_remaining_m);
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

}  // namespace fsmh
