// fsmh-sim — real-valued Params fields by name, and the overrides a sensitivity setting puts on top of
// the parameter set (SimConfig::overrides; docs/reference-simulation.md "Studies").
#pragma once

#include <cstdint>
#include <string>

#include "fsmh/params.hpp"
#include "fsmh_sim/case.hpp"

namespace fsmh_sim {

/// The index into fsmh::param_fields() of a field named `name`: its full name (`tau_check_lane_s`) or
/// the name without its unit suffix (`tau_check_lane`; _s, _m, _mps, _mps2, _mps3). False, with one
/// line in `error`, for an unknown name and for dt_s (the simulation's step: `--dt`).
bool find_param_field(const std::string& name, std::uint8_t& field, std::string& error);

/// Writes every override into `params` (after the set, dt, completion and risk rule).
void apply_overrides(const ParamOverrides& overrides, fsmh::Params& params);

/// "tau_s=1, b_comf_mps2=3.5" (shortest round-trip numbers), "" for none.
std::string describe_overrides(const ParamOverrides& overrides);

/// "" when prepare() accepts every model's parameters of `config` (overrides included), else one
/// line naming the field prepare() rejects and its value, e.g.
/// "tau_s = 12 is out of its range [0, 10] (fsm)".
std::string check_params(const SimConfig& config, const fsmh::Model* models, std::size_t model_count);

}  // namespace fsmh_sim
