// fsmh-sim — collision and TTC of two axis-aligned vehicle footprints, exactly
// as the JRC reference computes them (docs/reference-simulation.md "The closed loop" step 4
// and "Outputs per case").
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

// Inline: the fast path runs them at every index.

namespace fsmh_sim {

namespace geometry_detail {
inline bool is_zero(double v) { return std::fpclassify(v) == FP_ZERO; }
constexpr double kTtcCap_s = 4.0;
}  // namespace geometry_detail

/// Footprints overlap: (|dy| - w_a/2) - w_b/2 < 0 and (|dx| - l_a/2) - l_b/2 < 0.
/// Touching (a gap of exactly 0) is not an overlap.
inline bool footprints_overlap(double dx_m, double dy_m, double length_a_m, double width_a_m, double length_b_m,
                               double width_b_m) {
    const bool lateral = (std::fabs(dy_m) - width_a_m / 2.0) - width_b_m / 2.0 < 0.0;
    const bool longitudinal = (std::fabs(dx_m) - length_a_m / 2.0) - length_b_m / 2.0 < 0.0;
    return lateral && longitudinal;
}

/// One sample of the JRC time-to-collision: h = (x_c - x_e) - (l_e + l_c)/2,
/// ttc_lon = min(h/du, 4), then 4 where du < 0, 10 where h < -(l_e + l_c),
/// 0 where -(l_e + l_c) < h <= 0; ttc_lat = min(g_y/s, 4) with s the cut-in's
/// lateral speed towards the ego (exact 0 replaced by 0.001), 0 where g_y < 0.
/// Returns max(ttc_lon, ttc_lat), NaN when either is NaN (ignored by the minimum).
inline double ttc_sample(double cut_x_m, double ego_x_m, double cut_y_m, double ego_y_m, double ego_speed_mps,
                         double cut_speed_mps, double cut_lat_speed_mps, double length_m, double width_m) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const double h = (cut_x_m - ego_x_m) - (length_m + length_m) / 2.0;
    const double du = ego_speed_mps - cut_speed_mps;
    double q;
    if (!geometry_detail::is_zero(du)) {
        q = h / du;
    } else {
        q = (h > 0.0) ? inf : ((h < 0.0) ? -inf : nan);  // numpy's division by zero
    }
    double ttc_lon = std::isnan(q) ? nan : std::min(q, geometry_detail::kTtcCap_s);
    if (du < 0.0) {
        ttc_lon = geometry_detail::kTtcCap_s;
    }
    if (h < -2.0 * length_m) {
        ttc_lon = 10.0;
    }
    if ((h > -2.0 * length_m) && (h <= 0.0)) {
        ttc_lon = 0.0;
    }
    const double half_w = width_m / 2.0;
    const double g_y = (std::fabs(cut_y_m - ego_y_m) - half_w) - half_w;
    double s = -cut_lat_speed_mps;
    if (geometry_detail::is_zero(s)) {
        s = 0.001;
    }
    double ttc_lat = std::min(g_y / s, geometry_detail::kTtcCap_s);
    if (g_y < 0.0) {
        ttc_lat = 0.0;
    }
    if (std::isnan(ttc_lon) || std::isnan(ttc_lat)) {
        return nan;  // np.maximum propagates NaN
    }
    return std::max(ttc_lon, ttc_lat);
}

}  // namespace fsmh_sim
