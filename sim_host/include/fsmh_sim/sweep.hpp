// fsmh-sim — case grids, parallel sweeps, and their outputs (cases.csv,
// summary.json, the Table II style report).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fsmh_sim/scenario.hpp"

namespace fsmh_sim {

/// jrc-high (docs/reference-simulation.md "Grids"): D = 1..119 step 2, ego 70/90/110/130,
/// cut-in range(10, ego, 30), w = 0.1*k for k = 0..17. 14,040 cases.
std::vector<CaseSpec> grid_jrc_high();

/// paper: ego 70..130 step 10, cut-in 10..ego-10 step 10, 1200 cases per pair
/// with D ~ U[5, 120] and w ~ U[0.25, 2.5] from mt19937_64(seed). 75,600 cases.
std::vector<CaseSpec> grid_paper(std::uint64_t seed);

constexpr std::uint64_t kDefaultPaperSeed = 157U;

/// Read a case list: a CSV with a header naming at least ego_kmh, cutin_kmh,
/// long_dist, lat_vel (any order, extra columns ignored); numbers parsed with
/// strtod exactly as written. On error returns false and sets `error` to one line.
bool read_case_file(const std::string& path, std::vector<CaseSpec>& cases, std::string& error);

/// Shortest decimal that reads back to the same double (like Python's repr).
std::string format_double(double v);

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

/// Description of the run for the outputs (grid name, seed if any, ...).
struct SweepMeta {
    std::string grid;             ///< "paper", "jrc-high" or "file:<path>"
    bool has_seed = false;
    std::uint64_t seed = 0;
    std::int32_t every = 1;       ///< subsampling (1 = all cases)
    std::string transport = "ideal";
};

/// cases.csv text: one row per model and case (column list in the README).
std::string cases_csv(const SweepRequest& request, const SweepResult& result);
/// summary.json text: counts per model and ego speed, the paper's figures.
std::string summary_json(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta);
/// The printed report: crash table by ego speed with the paper's numbers and
/// the ratios beside it, then the paper's other figures.
std::string report_text(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta);

/// Write `text` to `path` through a temporary file in the same directory and
/// rename(2), so an interrupted run leaves no half-written file.
bool write_file_atomic(const std::string& path, const std::string& text, std::string& error);

/// Summary statistics used by the report (linear-interpolated quantiles, numpy's default).
double quantile(std::vector<double> values, double q);

}  // namespace fsmh_sim
