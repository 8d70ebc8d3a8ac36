// fsmh-sim — what the fast path's proofs share (fast_path.cpp, fast_path_tail.cpp). Internal.
#pragma once

#include <cmath>

#include "fsmh/params.hpp"

namespace fsmh_sim::fast_path {

inline bool is_zero(double v) { return std::fpclassify(v) == FP_ZERO; }

/// PFS's safe distance S (metrics.cpp pfs_metric: eq. 1 with the JRC margins), in double, for an
/// ego at v behind a lead at u: the fast path's bounds on PFS are all taken on it.
inline double pfs_safe_distance_m(const fsmh::Params& p, double v, double u) {
    const double lead_stop_m = u * u / (2.0 * static_cast<double>(p.b_lead_max_mps2));
    return v * static_cast<double>(p.tau_s) + v * v / (2.0 * static_cast<double>(p.b_comf_mps2)) - lead_stop_m +
           static_cast<double>(p.d_margin_m);
}

}  // namespace fsmh_sim::fast_path
