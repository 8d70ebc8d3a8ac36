// fsmh-sim — controller commands the sweep's fast path computes itself, from the library's own
// metric functions, where the controller's logic for the tick is a few lines
// (docs/reference-simulation.md "The fast path", "FSM's braking").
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

}  // namespace fsmh_sim
