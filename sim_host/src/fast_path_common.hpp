// fsmh-sim — what the fast path's proofs share (fast_path.cpp, fast_path_tail.cpp). Internal.
#pragma once

#include <cmath>

#include "fsmh/params.hpp"
#include "fsmh/types.hpp"
#include "fsmh_sim/world.hpp"

namespace fsmh_sim::fast_path {

inline bool is_zero(double v) { return std::fpclassify(v) == FP_ZERO; }

/// PFS's safe distance S (metrics.hpp pfs_metric: eq. 1 with the JRC margins), in double, for an
/// ego at v behind a lead at u: the fast path's bounds on PFS are all taken on it.
inline double pfs_safe_distance_m(const fsmh::Params& p, double v, double u) {
    const double lead_stop_m = u * u / (2.0 * static_cast<double>(p.b_lead_max_mps2));
    return v * static_cast<double>(p.tau_s) + v * v / (2.0 * static_cast<double>(p.b_comf_mps2)) - lead_stop_m +
           static_cast<double>(p.d_margin_m);
}

/// PFS's unsafe distance U (pfs_metric, with b_max), in double, as pfs_safe_distance_m.
inline double pfs_unsafe_distance_m(const fsmh::Params& p, double v, double u) {
    const double lead_stop_m = u * u / (2.0 * static_cast<double>(p.b_lead_max_mps2));
    return v * static_cast<double>(p.tau_s) + v * v / (2.0 * static_cast<double>(p.b_max_mps2)) - lead_stop_m;
}

/// |value| inside an input range's limit (types.hpp InputRanges) by a relative margin of 1e-6, far over
/// a float32 rounding (below 6e-8): a value the proofs accept cannot fault in the controller.
inline bool inside_range(double value, fsmh::real_t limit) {
    return std::fabs(value) <= static_cast<double>(limit) * (1.0 - 1e-6);
}

/// The JRC threat gate's quantities (metrics.hpp pair_geometry, threat_gate) for the cut-in car at
/// sample k of a laterally still ego, in double from the world's values; the callers put their own
/// margins on them (threat_gate_closed, threat_gate_open).
struct GateTerms {
    double dx;           ///< car minus ego, along the lane
    double lat_gap_m;    ///< (|dy| - W_e/2) - W_c/2
    double closing_mps;  ///< the car's lateral speed towards the ego
    double du;           ///< ego speed minus the car's
    /// The pass time gross/du plus the gate's margin (meaningful for du > 0).
    double pass_s(const fsmh::Params& p, const Track& car) const {
        const double gross_m = (std::fabs(dx) + static_cast<double>(p.ego_length_m) / 2.0) + car.length_m / 2.0;
        return gross_m / du + static_cast<double>(p.gate_time_margin_s);
    }
};

inline GateTerms gate_terms(const fsmh::Params& p, const Track& e, const Track& o, std::size_t k) {
    GateTerms g{};
    g.dx = o.x[k] - e.x[k];
    const double dy = o.y[k] - e.y[k];
    g.lat_gap_m = (std::fabs(dy) - static_cast<double>(p.ego_width_m) / 2.0) - o.width_m / 2.0;
    g.closing_mps = (dy < 0.0) ? o.vy[k] : -o.vy[k];
    g.du = e.vx[k] - o.vx[k];
    return g;
}

}  // namespace fsmh_sim::fast_path
