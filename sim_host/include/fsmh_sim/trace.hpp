// fsmh-sim — per-tick trace CSV (every signal of a case) and the phase timeline.
#pragma once

#include <string>
#include <vector>

#include "fsmh_sim/scenario.hpp"

namespace fsmh_sim {

/// Header + one row per tick: world truth, perception, command, every metric
/// with its distances and branch, phase, fault bits.
std::string trace_csv(const std::vector<TraceRow>& rows);

/// Human-readable phase timeline: one line per phase change, with times both
/// from simulation start and from the cut-in start.
std::string phase_timeline(const std::vector<TraceRow>& rows);

const char* branch_name(fsmh::Branch branch);
const char* rule_quantity_name(fsmh::RuleQuantity quantity);

}  // namespace fsmh_sim
