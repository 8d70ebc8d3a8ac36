// fsmh-sim — what a sweep writes: cases.csv, summary.json and the printed
// report (the crash table by speed, with the paper's numbers for the cut-in
// paper grid), and the atomic file writer every output goes through.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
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
/// format_double(v) appended to `out` without a temporary string (the cells of cases.csv).
void append_double(std::string& out, double v);

/// What the tables of one model's results count (cases.csv's columns; README "fsmh-sim").
struct ModelStats {
    std::map<double, int> cases_by_ego;    ///< by the scenario's speed (ego speed; others: velocity)
    std::map<double, int> crashes_by_ego;
    int cases = 0;
    int crashes = 0;
    int steered = 0;
    int cfs_lc_steered = 0;
    int pfs_only = 0;
    int reacted = 0;
    int faulted = 0;
    int ay_reversing = 0;  ///< cases whose a_y changes sign more than once within a manoeuvre
    int lat_drift = 0;     ///< cases whose ego moves sideways with no manoeuvre under way (CaseResult::lat_drift)
    std::vector<double> impact_rel;  ///< impact_speed_rel of the crashes
    std::vector<double> switch_ttc;  ///< finite switch_ttc of the cases that steered
    std::vector<double> impact_rel_sorted;  ///< impact_rel in ascending order (for the quantiles)
    std::vector<double> switch_ttc_sorted;  ///< switch_ttc in ascending order
};
ModelStats stats_for(ScenarioKind scenario, const std::vector<CaseSpec>& cases, const CaseResults& results);
/// stats_for() a run of rows at a time: add_stats() over consecutive ranges [first, end) from 0 to
/// the column's end, then sort_stats(), gives what stats_for() gives (the lists are made in case order).
void add_stats(ModelStats& stats, ScenarioKind scenario, const std::vector<CaseSpec>& cases,
               const CaseResults& results, std::size_t first, std::size_t end);
void sort_stats(ModelStats& stats);
/// stats_for() of every model of a sweep, in request order, the models on up to `threads` threads
/// (summary.json and the report share them: each pass over a model's rows sorts two quantile lists).
std::vector<ModelStats> sweep_stats(const SweepRequest& request, const SweepResult& result, std::int32_t threads);

/// sweep_stats() made while the sweep runs, from the rows its observer is handed (run_sweep): each
/// model's as its rows become final, so that little is left to do once the last row is in.
class StatsStream final : public RowsObserver {
public:
    explicit StatsStream(const SweepRequest& request);
    void rows_done(const SweepResult& partial, std::size_t jobs_done) override;
    /// Every row of `result` was handed in: the statistics are sweep_stats(request, result)'s.
    bool complete(const SweepResult& result) const;
    /// sweep_stats(request, result, request.threads), from the rows handed in when they are all of
    /// `result`'s (the request is the one the stream was made for, or its copy or move); once: the
    /// stream is empty after it (a second take() computes them).
    std::vector<ModelStats> take(const SweepRequest& request, const SweepResult& result);

private:
    ScenarioKind scenario_;
    CaseList cases_;  ///< shared with the request's (CaseList), not copied
    std::vector<ModelStats> stats_;
    std::vector<std::size_t> rows_in_;  ///< rows of model m added so far
};

/// The lines a sensor or parameter overrides add to summary.json ("  \"sensor\": {...},\n",
/// "  \"overrides\": {...},\n") and to the printed report; "" for the ideal sensor and no overrides,
/// so a plain sweep's files are unchanged (study.cpp).
std::string study_json_lines(const SweepRequest& request);
std::string study_report_lines(const SweepRequest& request);

/// cases.csv text: one row per model and case (column lists in the README):
/// model, the scenario's case columns, the outcome columns, the scenario's
/// extra columns (cut-out, car-following), case_id.
std::string cases_csv(const SweepRequest& request, const SweepResult& result);
/// cases.csv handed to `sink` in pieces whose concatenation is cases_csv(): the header, then blocks
/// of rows formatted on up to `threads` threads while the sink takes the earlier ones (a paper sweep
/// writes 226,800 rows; one thread formatting them after the parallel sweep was what kept two threads
/// from being twice as fast as one). Only a few pieces are held at a time.
void stream_cases_csv(const SweepRequest& request, const SweepResult& result, std::int32_t threads,
                      const std::function<void(const std::string&)>& sink);
/// summary.json text: counts per model and speed, and for the cut-in the paper's figures.
std::string summary_json(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta);
/// The same from the models' statistics the caller already has (sweep_stats(request, result, ...)).
std::string summary_json(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta,
                         const std::vector<ModelStats>& stats);
/// The printed report: crash table by speed (for the cut-in with the paper's
/// numbers and the ratios beside it), then the paper's other figures.
std::string report_text(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta);
/// The same from the models' statistics the caller already has (sweep_stats(request, result, ...)).
std::string report_text(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta,
                        const std::vector<ModelStats>& stats);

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
/// The same for cases.csv, formatted on up to `threads` threads as it is written (stream_cases_csv()).
bool write_cases_csv_atomic(const std::string& path, const SweepRequest& request, const SweepResult& result,
                            std::int32_t threads, std::string& error);

/// cases.csv written while its sweep runs: handed to run_sweep() as its RowsObserver, it writes each
/// piece of the file (one model's rows for a block of cases, in file order) as soon as every job in
/// it is done, into an unnamed file in `path`'s directory (O_TMPFILE; a named `path`.tmp.PID where
/// the file system has none); finish() writes the rest, names the file `path`.tmp.PID and renames it
/// to `path`. The bytes are cases_csv()'s. On a sweep of one thread the formatting then runs beside
/// the sweep, on the calling thread, instead of after it. Destroyed unfinished (a failed run), it
/// leaves no file; a killed run leaves none either where the file system has unnamed files (ext4,
/// xfs, btrfs, tmpfs), and its named temporary file elsewhere (cases_stream.cpp).
class CasesCsvStream final : public RowsObserver {
public:
    CasesCsvStream(std::string path, SweepRequest request);
    ~CasesCsvStream() override;
    CasesCsvStream(const CasesCsvStream&) = delete;
    CasesCsvStream& operator=(const CasesCsvStream&) = delete;
    /// Creates the temporary file and writes the header; false (and `error`) when it cannot.
    bool open(std::string& error);
    void rows_done(const SweepResult& partial, std::size_t jobs_done) override;
    /// The pieces not written yet, from the finished `result`; then the rename.
    bool finish(const SweepResult& result, std::string& error);

private:
    struct State;
    std::unique_ptr<State> state_;
};

/// Summary statistics used by the report (linear-interpolated quantiles, numpy's default).
double quantile(std::vector<double> values, double q);
/// The same of values already in ascending order (no copy, no sort).
double quantile_sorted(const std::vector<double>& sorted, double q);

/// "FSM", "FSM-LC", "FSM-H", "CC driver", "RSS", "Reg157".
const char* model_label(fsmh::Model model);

}  // namespace fsmh_sim
