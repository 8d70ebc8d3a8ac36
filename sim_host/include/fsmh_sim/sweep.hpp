// fsmh-sim — parallel sweeps over case lists, and their outputs (cases.csv,
// summary.json, the Table II style report: outputs.hpp).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fsmh_sim/grids.hpp"
#include "fsmh_sim/scenario.hpp"

namespace fsmh_sim {

/// Makes a fresh transport for one worker thread (each worker owns its own;
/// the configuration's model field is irrelevant: models vary per slot).
using TransportFactory = std::function<std::unique_ptr<Transport>(const SimConfig&)>;
TransportFactory ideal_transport_factory();

struct SweepRequest {
    std::vector<CaseSpec> cases;
    std::vector<fsmh::Model> models;
    SimConfig base;               ///< model field ignored; one run per model
    std::int32_t threads = 1;
    bool progress = false;        ///< progress line on stderr for long runs
    TransportFactory transport = ideal_transport_factory();
};

struct SweepResult {
    /// results[m][c]: model index m (in request order), case c.
    std::vector<std::vector<CaseResult>> results;
    double wall_s = 0.0;
    std::string error;  ///< non-empty: a transport failed and the results are incomplete
};

SweepResult run_sweep(const SweepRequest& request);

}  // namespace fsmh_sim

#include "fsmh_sim/outputs.hpp"
