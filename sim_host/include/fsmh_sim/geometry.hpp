// fsmh-sim — collision and TTC of two axis-aligned vehicle footprints, exactly
// as the JRC reference computes them (docs/reference-simulation.md "The closed loop" step 4
// and "Outputs per case").
#pragma once

namespace fsmh_sim {

/// Footprints overlap: (|dy| - w_a/2) - w_b/2 < 0 and (|dx| - l_a/2) - l_b/2 < 0.
/// Touching (a gap of exactly 0) is not an overlap.
bool footprints_overlap(double dx_m, double dy_m, double length_a_m, double width_a_m, double length_b_m,
                        double width_b_m);

/// One sample of the JRC time-to-collision: h = (x_c - x_e) - (l_e + l_c)/2,
/// ttc_lon = min(h/du, 4), then 4 where du < 0, 10 where h < -(l_e + l_c),
/// 0 where -(l_e + l_c) < h <= 0; ttc_lat = min(g_y/s, 4) with s the cut-in's
/// lateral speed towards the ego (exact 0 replaced by 0.001), 0 where g_y < 0.
/// Returns max(ttc_lon, ttc_lat), NaN when either is NaN (ignored by the minimum).
double ttc_sample(double cut_x_m, double ego_x_m, double cut_y_m, double ego_y_m, double ego_speed_mps,
                  double cut_speed_mps, double cut_lat_speed_mps, double length_m, double width_m);

}  // namespace fsmh_sim
