// fsmh-sim — controller commands computed by the fast path (see known_command.hpp).
#include "fsmh_sim/known_command.hpp"

#include "fsmh/metrics.hpp"

namespace fsmh_sim {

namespace {

using fsmh::real_t;
using fsmh::R;
using Ranges = fsmh::InputRanges;

bool within(real_t v, real_t lo, real_t hi) { return (v >= lo) && (v <= hi); }

/// The library's input check (lib/src/step_common.hpp check_perception, with the range table of
/// types.hpp) passes, and the perception holds exactly one object, in slot 0. NaN fails every
/// comparison, so a non-finite value is never accepted.
bool one_object_in_range(const fsmh::Perception& in) {
    if ((in.left_lane_free > 1U) || (in.right_lane_free > 1U) || (in.objects[0].valid != 1U)) {
        return false;
    }
    for (std::size_t k = 1U; k < fsmh::kMaxObjects; ++k) {
        if (in.objects[k].valid != 0U) {
            return false;
        }
    }
    const fsmh::Object& o = in.objects[0];
    return within(in.ego_speed_mps, R(0.0), Ranges::ego_speed_max_mps) &&
           within(in.ego_accel_mps2, -Ranges::ego_accel_abs_max_mps2, Ranges::ego_accel_abs_max_mps2) &&
           within(in.ego_lat_pos_m, -Ranges::ego_lat_pos_abs_max_m, Ranges::ego_lat_pos_abs_max_m) &&
           within(in.ego_lat_speed_mps, -Ranges::lat_speed_abs_max_mps, Ranges::lat_speed_abs_max_mps) &&
           within(o.rel_x_m, -Ranges::rel_x_abs_max_m, Ranges::rel_x_abs_max_m) &&
           within(o.rel_y_m, -Ranges::rel_y_abs_max_m, Ranges::rel_y_abs_max_m) &&
           within(o.speed_mps, R(0.0), Ranges::target_speed_max_mps) &&
           within(o.lat_speed_mps, -Ranges::lat_speed_abs_max_mps, Ranges::lat_speed_abs_max_mps) &&
           (o.length_m > R(0.0)) && !(o.length_m > Ranges::length_max_m) && (o.width_m > R(0.0)) &&
           !(o.width_m > Ranges::width_max_m);
}

}  // namespace

bool fsm_braking_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm::State& state,
                         fsmh::Command& out) noexcept {
    if ((setup.valid == 0U) || (state.unsafe_ticks < setup.tau_ticks) || !one_object_in_range(in)) {
        return false;
    }
    const fsmh::Params& p = setup.params;
    const fsmh::Object& o = in.objects[0];
    // controllers.cpp longitudinal_metrics with one object: PFS and CFS from their formulas where the
    // JRC gate is open (ramp), else 0.
    const fsmh::PairGeometry g = fsmh::pair_geometry(p, in, o);
    real_t pfs = R(0.0);
    real_t cfs = R(0.0);
    if (fsmh::threat_gate(p, g, in.ego_speed_mps, o.speed_mps) == fsmh::Branch::ramp) {
        pfs = fsmh::pfs_metric(p, in.ego_speed_mps, o.speed_mps, g.gap_m).value;
        cfs = fsmh::cfs_metric(p, in.ego_speed_mps, o.speed_mps, in.ego_accel_mps2, g.gap_m).value;
    }
    out.why.pfs.value = pfs;
    out.why.cfs.value = cfs;
    // fsm::step past tau (JRC: unsafe if PFS + CFS != 0): an unsafe tick brakes with eq. 3's demand
    // b = CFS (b_max - b_comf) + b_comf if CFS != 0, else PFS b_comf (controllers.cpp fsm_demand),
    // through the JRC ramp min(prev + rise, cap, demand) (step_common.hpp ramped_decel); a safe one
    // commands nothing and keeps the deceleration.
    if ((pfs > R(0.0)) || (cfs > R(0.0))) {
        const real_t demand = (cfs > R(0.0)) ? (cfs * (p.fsm_demand_b_max_mps2 - p.b_comf_mps2) + p.b_comf_mps2)
                                             : (pfs * p.b_comf_mps2);
        state.reacted = 1U;
        state.decel_mps2 =
            fsmh::min_r(fsmh::min_r(state.decel_mps2 + setup.decel_rise_per_tick_mps2, p.decel_cap_mps2), demand);
        out.ax_mps2 = -state.decel_mps2;
        out.phase = fsmh::Phase::braking;
    } else {
        out.ax_mps2 = R(0.0);
        out.phase = fsmh::Phase::nominal;
    }
    return true;
}

}  // namespace fsmh_sim
