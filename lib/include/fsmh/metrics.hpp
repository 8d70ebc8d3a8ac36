// fsmh — the fuzzy safety metrics as pure functions. Each returns the value
// together with the distances it compared (safe S, unsafe U, actual d) and the
// branch that decided, so that a user can see why a situation was judged so.
//
// Formulas: docs/models.md (FSM eq. 1-2, FSM-LC eq. 4-5) and docs/reference-simulation.md
// (the public reference's exact arrangement of PFS and CFS, which fsmh follows
// bit for bit: same operation order, squares as x*x).
#pragma once

#include "fsmh/params.hpp"
#include "fsmh/scalar.hpp"
#include "fsmh/types.hpp"

namespace fsmh {

/// Fuzzy mapping [paper]: 0 if d > S; 1 if d < U; else (d - S)/(U - S).
/// If S <= U the band is empty and the value is crisp: 1 if d < S else 0 [decision].
inline Metric fuzzy_metric(real_t dist_m, real_t safe_m, real_t unsafe_m) noexcept;

/// PFS, proactive (eq. 1) in the JRC arrangement: d' = gap - pfs_gap_margin,
/// S = u_e tau + u_e^2/(2 b_comf) - u_L^2/(2 b_lead_max) + d_margin,
/// U = u_e tau + u_e^2/(2 b_max) - u_L^2/(2 b_lead_max).
inline Metric pfs_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m) noexcept;

/// CFS, reactive (eq. 2) as JRC computes it. 0 if u_e <= u_L. With
/// a_f = max(a_e, -b_comf), u1 = u_e + tau a_f: if u1 < u_L crisp (1 if
/// d < du^2/|2 a_e|); else S = (u_e + a_f tau/2 - u_L) tau + (u1 - u_L)^2/(2 b_comf),
/// U the same with b_max.
inline Metric cfs_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t ego_accel_mps2,
                         real_t gap_m) noexcept;

/// PFS-LC (eq. 4): S = max(u_e (tau + T_LC(a_y_comf)) - u_L^2/(2 b_lead_max) + d_margin, u_e/2),
/// U = max(u_e (tau + T_LC(a_y_evasive)) - u_L^2/(2 b_lead_max), u_e/2), on the plain gap.
Metric pfs_lc_metric(const Setup& s, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m) noexcept;

/// CFS-LC positive branch (eq. 5): 0 if du <= 0 or D_rem <= 0; else
/// S = du tau + du t_reach(D_rem, v_y, a_y_comf), U the same with a_y_evasive.
/// v_y is the ego's lateral speed in the escape direction (negative counts as 0).
Metric cfs_lc_positive_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m,
                              real_t lat_remaining_m, real_t lat_speed_escape_mps) noexcept;
/// The same with its two times to cover already known (t_comf_s = t_reach(D_rem, v_y, a_y_comf),
/// t_ev_s = t_reach(D_rem, v_y, a_y_evasive)): the controllers pass the Setup's for an ego at lateral
/// rest with the whole clearance ahead, where t_reach depends on the parameters only.
Metric cfs_lc_positive_metric_with_times(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m,
                                         real_t lat_remaining_m, real_t t_comf_s, real_t t_ev_s) noexcept;

/// CFS-LC negative branch (completing the manoeuvre): for v_y > 0,
/// -fuzzy(D_rem, d_stop(a_y_comf), d_stop(a_y_evasive)), i.e.
/// -clip((d_stop_comf - D_rem)/(d_stop_comf - d_stop_evasive), 0, 1); 0 when v_y <= 0.
/// d_stop is the jerk-limited stopping distance from v_y and the lateral acceleration a_y (both
/// in the escape direction; lateral_stop_distance_from_accel_m), which is
/// lateral_stop_distance_m(v_y) for a_y = 0 (the step command passes 0).
Metric cfs_lc_completion_metric(const Params& p, real_t lat_remaining_m, real_t lat_speed_escape_mps,
                                real_t lat_accel_escape_mps2) noexcept;

/// Geometry of the ego/target pair as the metrics and the JRC gates use it.
struct PairGeometry {
    real_t gap_m;            ///< longitudinal bumper gap (|dx| - L_e/2) - L_t/2
    real_t gross_length_m;   ///< (|dx| + L_e/2) + L_t/2, the length to pass the target
    real_t lat_gap_m;        ///< (|dy| - W_e/2) - W_t/2, negative when laterally overlapping
    real_t lat_closing_mps;  ///< lateral approach speed for the gate (Params::lat_gate_relative)
    std::uint8_t target_behind;  ///< 1: the ego's centre is ahead of the target's (dx < 0)
    std::uint8_t overlap;        ///< 1: gap < 0 and lat_gap < 0
};

/// The geometry of the ego (its speeds and lateral motion from the perception) and one object.
inline PairGeometry pair_geometry(const Params& p, const Perception& in, const Object& object) noexcept;

/// Escape feasibility [decision, docs/models.md "Escape feasibility"]: whether object `o`
/// occupies, or will occupy within the manoeuvre's time, the escape corridor of `side`
/// (+1 left, -1 right). The corridor is the lateral strip the ego's body enters on its way
/// from its lateral position to the clearance target (side * lat_clearance_m from its lane
/// centre), widened by corridor_margin_lat_m on its far edge; the manoeuvre's time T is
/// time_to_cover_s(D_rem, v_y, a_y_comf, J_y) from the current lateral speed (the jerk-limited
/// kinematics, with the comfortable limit: the longer exposure). Over [0, T] the object moves at
/// its own lateral speed and, relative to the ego, at -(u_e - u_o) longitudinally; it blocks if
/// its lateral extent meets the strip and its longitudinal extent comes within
/// corridor_margin_lon_m of the ego's. Nothing left to clear (D_rem = 0): false.
bool object_in_escape_corridor(const Params& p, const Perception& in, const Object& o, std::int8_t side) noexcept;

/// An escape towards the threat's own side [decision, docs/models.md "Escape feasibility"]: it is
/// blocked when the threat's lateral extent over the manoeuvre's time meets the ego's body at the
/// clearance target, widened by corridor_margin_lat_m on both edges (the ego would end up beside
/// or in front of it, not clear of it).
bool threat_at_escape_target(const Params& p, const Perception& in, const Object& threat, std::int8_t side) noexcept;

/// JRC threat gate (docs/reference-simulation.md "FSM check", steps 1-2), generalised to a
/// laterally moving ego through the approach speed of pair_geometry() [decision]:
/// gate_ahead if the target is behind; gate_lateral if lat_gap > 0 and either
/// nothing closes or the gap closes later than the ego passes
/// (lat_gap/closing > gross_length/du + gate_time_margin); else `ramp`
/// meaning "evaluate the metrics".
inline Branch threat_gate(const Params& p, const PairGeometry& g, real_t ego_speed_mps,
                          real_t lead_speed_mps) noexcept;

// ---------------------------------------------------------------- inline definitions --
// fuzzy_metric, pfs_metric, cfs_metric, pair_geometry and threat_gate, which every step evaluates for
// every object, are defined here so that their callers can inline them: a call returned the whole
// Metric through memory where most callers read its value only. Same expressions in the same order
// as when they were defined in metrics.cpp: the same bits (the contraction and fast-math options that
// determinism needs travel with the target, lib/CMakeLists.txt).

namespace detail {

inline Metric make_metric(real_t value, real_t dist, real_t safe, real_t unsafe, Branch branch) noexcept {
    Metric m{};
    m.value = value;
    m.dist_m = dist;
    m.safe_dist_m = safe;
    m.unsafe_dist_m = unsafe;
    m.branch = branch;
    return m;
}

inline Metric zero_metric(Branch branch, real_t dist) noexcept {
    return make_metric(R(0.0), dist, R(0.0), R(0.0), branch);
}

}  // namespace detail

inline Metric fuzzy_metric(real_t dist_m, real_t safe_m, real_t unsafe_m) noexcept {
    if (!(safe_m > unsafe_m)) {
        // Empty band [decision]: crisp at the safe distance.
        return detail::make_metric((dist_m < safe_m) ? R(1.0) : R(0.0), dist_m, safe_m, unsafe_m, Branch::crisp);
    }
    if (dist_m > safe_m) {
        return detail::make_metric(R(0.0), dist_m, safe_m, unsafe_m, Branch::safe);
    }
    if (dist_m < unsafe_m) {
        return detail::make_metric(R(1.0), dist_m, safe_m, unsafe_m, Branch::unsafe);
    }
    // A distance that overflowed to infinity (an extreme but valid parameter set,
    // found by fuzzing) makes the ramp inf/inf: take its limit, 1.
    const real_t ramp = (dist_m - safe_m) / (unsafe_m - safe_m);
    return detail::make_metric(std::isnan(ramp) ? R(1.0) : ramp, dist_m, safe_m, unsafe_m, Branch::ramp);
}

inline Metric pfs_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m) noexcept {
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

inline Metric cfs_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t ego_accel_mps2,
                         real_t gap_m) noexcept {
    const real_t u_e = ego_speed_mps;
    const real_t u_l = lead_speed_mps;
    const real_t tau = p.tau_s;
    if (u_e <= u_l) {
        return detail::zero_metric(Branch::not_closing, gap_m);
    }
    const real_t a_f = max_r(ego_accel_mps2, -p.b_comf_mps2);
    const real_t u1 = u_e + tau * a_f;
    if (u1 < u_l) {
        // The ego, decelerating, would fall below the lead's speed within tau:
        // crisp on the stopping-to-match distance du^2/|2a| (raw a, JRC).
        // Here a_f < 0 strictly, so |2a| > 0.
        const real_t du = u_e - u_l;
        const real_t match_m = du * du / abs_r(R(2.0) * ego_accel_mps2);
        return detail::make_metric((gap_m < match_m) ? R(1.0) : R(0.0), gap_m, match_m, match_m, Branch::crisp);
    }
    const real_t closing_m = (u_e + a_f * tau / R(2.0) - u_l) * tau;
    const real_t du1 = u_e + a_f * tau - u_l;
    const real_t safe = closing_m + du1 * du1 / (R(2.0) * p.b_comf_mps2);
    const real_t unsafe = closing_m + du1 * du1 / (R(2.0) * p.b_max_mps2);
    return fuzzy_metric(gap_m, safe, unsafe);
}

inline PairGeometry pair_geometry(const Params& p, const Perception& in, const Object& object) noexcept {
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

inline Branch threat_gate(const Params& p, const PairGeometry& g, real_t ego_speed_mps,
                          real_t lead_speed_mps) noexcept {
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
