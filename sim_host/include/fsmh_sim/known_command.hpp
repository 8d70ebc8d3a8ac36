// fsmh-sim — controller commands the sweep's fast path computes itself, from the library's own
// metric functions, where the controller's logic for the tick is a few lines
// (docs/reference-simulation.md "The fast path": "FSM's braking", "FSM-LC's and FSM-H's steering",
// "FSM-H's lane check and reaction stage").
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

/// The object-list part of the fast path's input check: both lane flags 0 or 1 (the library's check)
/// and every slot but slot 0 empty. fsm_braking_command() is only_slot_zero() and then
/// fsm_braking_command_slot_zero(); a run of braking ticks (CaseRunner::run_fsm_braking) checks
/// only_slot_zero() once, since of the object list the runner's perception of a case without
/// traffic writes only slot 0 and the lane flags (1).
bool only_slot_zero(const fsmh::Perception& in) noexcept;

/// fsm_braking_command() for a perception that only_slot_zero() accepted: the rest of its check
/// (slot 0 valid, every input in range) and its command.
bool fsm_braking_command_slot_zero(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm::State& state,
                                   fsmh::Command& out) noexcept;

/// FSM-LC's command for perception `in` while its manoeuvre is under way (stage reacting, state.steering
/// moving or completing) with the step lateral command and the latched completion (lat_jerk_limited 0,
/// lat_completion_latched 1), computed as fsm_lc::step computes it but without the rest of its
/// explanation: one object and every input in range (as fsm_braking_command); the escape view of the
/// latched side; the completion metric (cfs_lc_completion_metric), which is the CFS-LC once latched or
/// negative and then latches the completion, a_y = -min(v^2 / (2 D_rem + v dt), a_y_evasive, v/dt)
/// (controllers.cpp completion_decel); otherwise the positive CFS-LC (cfs_lc_positive_metric, or its
/// Setup-times form at lateral rest) and eq. 6, a_y = CFS-LC (a_ev - a_comf) + a_comf, or PFS-LC
/// a_comf while something is left to clear; PFS-LC by pfs_lc_metric; the metrics 0 where the JRC gate
/// is closed. Refused (false, nothing changed) where the tick could end the manoeuvre (the
/// escape-direction speed at most lat_stop_speed_mps on the completion's side), and on any other
/// doubt. On true, `state` is advanced as fsm_lc::step advances it (steering, reacted, the stage
/// count) and `out` holds ax_mps2 (0), ay_mps2, phase (evasive), why.pfs_lc.value, why.cfs_lc.value
/// and .branch and why.lat_remaining_m; its other fields are left as they were (zero in the sweep's
/// Command, as in the controller's for the fields apply() reads). Tested against fsm_lc::step bit for
/// bit over long random input streams (tests/sim/test_known_command.cpp).
bool fsm_lc_evasive_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_lc::State& state,
                            fsmh::Command& out) noexcept;

/// FSM-H's command while its manoeuvre is under way: as fsm_lc_evasive_command without PFS-LC, which
/// FSM-H does not evaluate (so a zero CFS-LC commands a_y = 0), with why.pfs.value from pfs_metric
/// (gated: 0) and eq. 7's braking off while steering (the state's deceleration 0, no FSM-like
/// braking), as fsm_h::step.
bool fsm_h_evasive_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_h::State& state,
                           fsmh::Command& out) noexcept;

/// FSM-H's command in its lane check (stage 2, stage_ticks below lane_check_ticks: the tick at which
/// it turns into the reaction stage is refused) or in its reaction stage with no
/// manoeuvre under way and no FSM-like braking (step lateral command), computed as fsm_h::step
/// computes it: one object and every input in range, the escape side's lane free (the one object is
/// the lateral threat, which does not block its own escape side), PFS (pfs_metric) and the positive
/// CFS-LC of the latched side (cfs_lc_positive_metric, the Setup-times form at lateral rest), both 0
/// behind a closed gate. The lane check brakes with eq. 7's a_x = -PFS b_comf; the reaction stage
/// starts the manoeuvre where eq. 6's demand on a positive CFS-LC is positive and something is left
/// to clear (phase evasive, braking removed), else brakes with eq. 7 while PFS > 0 (phase braking),
/// else commands nothing; eq. 7 at once, or through the JRC ramp with fsm_h_brake_rise_limited. On
/// true, `state` is advanced as fsm_h::step advances it and `out` holds ax_mps2, ay_mps2, phase,
/// why.pfs.value, why.cfs_lc.value and .branch and why.lat_remaining_m (other fields as they were).
bool fsm_h_braking_command(const fsmh::Setup& setup, const fsmh::Perception& in, fsmh::fsm_h::State& state,
                           fsmh::Command& out) noexcept;

}  // namespace fsmh_sim
