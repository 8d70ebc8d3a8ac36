// fsmh-sim — controller commands the sweep's fast path computes itself, from the library's own
// metric functions, where the controller's logic for the tick is a few lines
// (docs/reference-simulation.md "The fast path", "FSM's braking", "FSM-LC's completion").
#pragma once

#include "fsmh/controllers.hpp"

namespace fsmh_sim {

/// The FSM's command for perception `in` once its reaction time has elapsed (state.unsafe_ticks at
/// least setup.tau_ticks: every unsafe tick brakes), computed as fsm::step computes it but without
/// its explanation: one object (slot 0 valid, every other slot empty), every input inside its range
/// (types.hpp InputRanges, the same comparisons as the library's check), the JRC gate, PFS and CFS
/// by the library's pair_geometry, threat_gate, pfs_metric and cfs_metric, then eq. 3's demand and
/// the JRC deceleration ramp. On true, `state` is advanced as fsm::step advances it and `out` holds
/// the command's ax_mps2, phase, why.pfs.value and why.cfs.value (faults 0, ay 0); its other fields
/// are left as they were (the sweep passes a zero-initialised Command, which they are in the
/// controller's command too: those apply() reads). False when any condition fails: nothing is
/// changed, and the caller steps the controller. A test compares it with fsm::step bit for bit over
/// long random input streams (tests/sim/test_known_command.cpp).
bool fsm_braking_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm::State& state,
                         fsmh::Command& out) noexcept;

/// FSM-LC's command for perception `in` in the middle of a latched completion (stage reacting,
/// state.steering completing, the step lateral command: lat_completion_latched 1, lat_jerk_limited
/// 0), computed as fsm_lc::step computes it but without the rest of its explanation: one object and
/// every input in range (as fsm_braking_command), the ego's escape-direction speed above
/// lat_stop_speed_mps (so that neither begin_lateral_tick nor update_steering ends the completion
/// this tick), the escape view of the latched side, a_y = -b in the escape direction with the
/// completion's b = min(v^2 / (2 D_rem + v dt), a_y_evasive, v/dt) (controllers.cpp
/// completion_decel), PFS-LC by pair_geometry, threat_gate and pfs_lc_metric (gated: 0), CFS-LC by
/// cfs_lc_completion_metric. On true, `state` is advanced as fsm_lc::step advances it (reacted, the
/// stage count) and `out` holds ax_mps2 (0), ay_mps2, phase (evasive), why.pfs_lc.value,
/// why.cfs_lc.value and .branch (completion) and why.lat_remaining_m; its other fields are left as
/// they were (zero in the sweep's Command, as in the controller's for the fields apply() reads).
/// False when any condition fails: nothing is changed. Tested against fsm_lc::step bit for bit over
/// long random input streams (tests/sim/test_known_command.cpp).
bool fsm_lc_completion_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_lc::State& state,
                               fsmh::Command& out) noexcept;

/// FSM-H's command in the middle of a latched completion: as fsm_lc_completion_command (without
/// PFS-LC, which FSM-H does not evaluate), with why.pfs.value from pfs_metric (gated: 0) and eq. 7's
/// braking off while steering (the state's deceleration 0, no FSM-like braking), as fsm_h::step.
bool fsm_h_completion_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_h::State& state,
                              fsmh::Command& out) noexcept;

}  // namespace fsmh_sim
