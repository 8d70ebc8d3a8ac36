// fsmh — the fuzzy safety metrics as pure functions. Each returns the value
// together with the distances it compared (safe S, unsafe U, actual d) and the
// branch that decided, so that a user can see why a situation was judged so.
//
// Formulas: docs/models.md (FSM eq. 1-2, FSM-LC eq. 4-5) and docs/reference-simulation.md
// (the public reference's exact arrangement of PFS and CFS, which fsmh follows
// bit for bit: same operation order, squares as x*x).
#pragma once

#include "fsmh/params.hpp"
#include "fsmh/types.hpp"

namespace fsmh {

/// Fuzzy mapping [paper]: 0 if d > S; 1 if d < U; else (d - S)/(U - S).
/// If S <= U the band is empty and the value is crisp: 1 if d < S else 0 [decision].
Metric fuzzy_metric(real_t dist_m, real_t safe_m, real_t unsafe_m) noexcept;

/// PFS, proactive (eq. 1) in the JRC arrangement: d' = gap - pfs_gap_margin,
/// S = u_e tau + u_e^2/(2 b_comf) - u_L^2/(2 b_lead_max) + d_margin,
/// U = u_e tau + u_e^2/(2 b_max) - u_L^2/(2 b_lead_max).
Metric pfs_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t gap_m) noexcept;

/// CFS, reactive (eq. 2) as JRC computes it. 0 if u_e <= u_L. With
/// a_f = max(a_e, -b_comf), u1 = u_e + tau a_f: if u1 < u_L crisp (1 if
/// d < du^2/|2 a_e|); else S = (u_e + a_f tau/2 - u_L) tau + (u1 - u_L)^2/(2 b_comf),
/// U the same with b_max.
Metric cfs_metric(const Params& p, real_t ego_speed_mps, real_t lead_speed_mps, real_t ego_accel_mps2,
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
PairGeometry pair_geometry(const Params& p, const Perception& in, const Object& object) noexcept;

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
Branch threat_gate(const Params& p, const PairGeometry& g, real_t ego_speed_mps, real_t lead_speed_mps) noexcept;

}  // namespace fsmh
