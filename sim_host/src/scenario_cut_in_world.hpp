// fsmh-sim — internal: the cut-in's world (ego and cut-in vehicle), shared by the
// cut-in and the occupied cut-in scenarios. Host only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "fsmh_sim/case.hpp"
#include "fsmh_sim/world.hpp"

namespace fsmh_sim {

/// The reference's cut-in (docs/reference-simulation.md "Initial state", "The cut-in's
/// trajectory"): the ego and the cut-in vehicle (others[0]) with the pre-roll; n_others = 1.
void build_cut_in_world(const CaseSpec& spec, const SimConfig& config, World& w);

/// The cut-in's end of a run (after index i): the CC driver's large-TTC rule stops the
/// reference's loop right after that call. False ends the run.
bool cut_in_after_tick(std::size_t i, std::int32_t target, const fsmh::Command& cmd, CaseResult& r);

/// The cut-in's case check (shared by both cut-in scenarios): "" or one line.
std::string check_cut_in_case(const CaseSpec& spec);

}  // namespace fsmh_sim
