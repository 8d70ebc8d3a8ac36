// fsmh-sim — parallel sweeps over case lists, and their outputs (cases.csv,
// summary.json, the Table II style report: outputs.hpp).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fsmh_sim/case_list.hpp"
#include "fsmh_sim/grids.hpp"
#include "fsmh_sim/scenario.hpp"
#include "fsmh_sim/sensor.hpp"

namespace fsmh_sim {

/// Makes a fresh transport for one worker thread (each worker owns its own;
/// the configuration's model field is irrelevant: models vary per slot).
using TransportFactory = std::function<std::unique_ptr<Transport>(const SimConfig&)>;
TransportFactory ideal_transport_factory();

/// Which of a sweep's jobs a process runs (shards, MPI ranks): job j = m * cases + c (model index m in
/// request order, case c) when j % count == index. The results of the other jobs stay default-made;
/// a merge or a gather fills them (study.hpp). The whole sweep: index 0 of 1.
struct Partition {
    std::uint32_t index = 0U;
    std::uint32_t count = 1U;
};
/// How many of `total` jobs a partition runs.
std::size_t partition_jobs(std::size_t total, Partition partition);

struct SweepRequest {
    CaseList cases;  ///< shared by the copies of a request (case_list.hpp)
    std::vector<fsmh::Model> models;
    SimConfig base;               ///< model field ignored; one run per model
    std::int32_t threads = 1;
    bool progress = false;        ///< progress line on stderr for long runs
    TransportFactory transport = ideal_transport_factory();
    /// In-process, no transport: each worker steps the models directly and ends a case as soon as
    /// CaseRunner::outcome_settled() proves that the rest cannot change its outputs. The results
    /// are byte-identical to the tick-by-tick run through the ideal transport (tested on full
    /// grids); `transport` is then unused. False: the exhaustive, tick-by-tick reference path.
    bool fast = false;
    /// Between CaseRunner::perception() and the controller, one Sensor per case (sensor.hpp). An
    /// active sensor turns off every early end that assumes the controller sees the truth: the fast
    /// path's quiet prefix and settled-outcome proofs, and fast_forward. Such a sweep runs every case
    /// tick by tick to its end (on the fast path's direct stepping or through the transport).
    SensorSpec sensor{};
    Partition partition{};
};

struct SweepResult {
    /// results[m][c]: model index m (in request order), case c.
    std::vector<CaseResults> results;
    double wall_s = 0.0;
    std::string error;  ///< non-empty: a transport failed and the results are incomplete
};

/// Told how far a sweep is, on the thread that called run_sweep(): every job below `jobs_done` (job
/// j = m * cases + c, Partition) has its final row in `partial`; rows at and above it may still be
/// being written and must not be read. Called only as the count grows, last with the total.
class RowsObserver {
public:
    virtual ~RowsObserver() = default;
    virtual void rows_done(const SweepResult& partial, std::size_t jobs_done) = 0;
};

/// With `rows`, a fast-path sweep of the whole job list (one partition) runs `threads` workers beside
/// the calling thread, which makes the result rows while they run (a worker stores a row once it is
/// made), then hands `rows` the finished rows as they come (StudyWriter: cases.csv written while the
/// sweep runs, CasesCsvStream, and the statistics made, StatsStream); other sweeps ignore it. The
/// results do not depend on it.
SweepResult run_sweep(const SweepRequest& request, RowsObserver* rows = nullptr);

}  // namespace fsmh_sim

#include "fsmh_sim/outputs.hpp"
