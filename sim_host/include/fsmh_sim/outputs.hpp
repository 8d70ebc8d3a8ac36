// fsmh-sim — what a sweep writes: cases.csv, summary.json and the printed
// report (the crash table by speed, with the paper's numbers for the cut-in
// paper grid), and the atomic file writer every output goes through.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fsmh_sim/sweep.hpp"

namespace fsmh_sim {

/// Description of the run for the outputs (grid name, seed if any, ...).
struct SweepMeta {
    std::string grid;             ///< "paper", "jrc-high", "jrc-low", "jrc" or "file:<path>"
    bool has_seed = false;
    std::uint64_t seed = 0;
    std::int32_t every = 1;       ///< subsampling (1 = all cases)
    std::string transport = "ideal";
};

/// Shortest decimal that reads back to the same double (like Python's repr).
std::string format_double(double v);

/// cases.csv text: one row per model and case (column lists in the README):
/// model, the scenario's case columns, the outcome columns, the scenario's
/// extra columns (cut-out, car-following), case_id.
std::string cases_csv(const SweepRequest& request, const SweepResult& result);
/// summary.json text: counts per model and speed, and for the cut-in the paper's figures.
std::string summary_json(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta);
/// The printed report: crash table by speed (for the cut-in with the paper's
/// numbers and the ratios beside it), then the paper's other figures.
std::string report_text(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta);

/// cut-in-occupied: the crash tables by occupancy setting and by ego speed per occupancy group
/// (free, escape lane, both lanes), and which vehicle was hit (outputs_occupied.cpp).
std::string occupancy_report(const SweepRequest& request, const SweepResult& result);
/// cut-in-occupied: the summary.json member "occupancy" (a JSON array, no trailing newline).
std::string occupancy_json(const SweepRequest& request, const SweepResult& result);
/// "free", "escape lane" or "both lanes" with "dx -8 m, dv +10 km/h" for a case's setting.
std::string occupancy_label(const CaseSpec& spec);

/// Write `text` to `path` through a temporary file in the same directory and
/// rename(2), so an interrupted run leaves no half-written file.
bool write_file_atomic(const std::string& path, const std::string& text, std::string& error);

/// Summary statistics used by the report (linear-interpolated quantiles, numpy's default).
double quantile(std::vector<double> values, double q);

/// "FSM", "FSM-LC", "FSM-H", "CC driver", "RSS", "Reg157".
const char* model_label(fsmh::Model model);

}  // namespace fsmh_sim
