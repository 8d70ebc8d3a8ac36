// fsmh-sim — studies: a sweep, or a full-factorial sensitivity study over real-valued Params fields
// and sensor settings, run in one process, in shards (--shard K/N, then `fsmh-sim merge`) or across
// MPI ranks, with the same bytes out (docs/reference-simulation.md "Studies").
//
// A study is a list of settings; each setting is one sweep (the base request with the setting's
// overrides and sensor values). Every process runs the same jobs of each setting's sweep for the same
// partition (sweep.hpp Partition: job j when j % N == K), and a ResultExchange brings the partitions'
// results together at the writer (the single process, MPI rank 0, or merge), which hands each
// complete setting to a StudyWriter. Results depend only on the job, never on which process or thread
// ran it, so the writer's files are byte for byte those of a single process.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fsmh_sim/outputs.hpp"
#include "fsmh_sim/sweep.hpp"

namespace fsmh_sim {

/// One varied quantity of a sensitivity study: a real-valued Params field or a sensor setting.
struct VaryAxis {
    std::string name;         ///< canonical: the Params field ("tau_check_lane_s") or the sensor key ("latency")
    bool sensor = false;      ///< a sensor setting (sensor.hpp), else a Params field
    std::uint8_t field = 0U;  ///< the fsmh::param_fields() index of a Params field
    std::vector<double> values;
};

/// NAME=FROM:TO:STEP (FROM, FROM + STEP, ... up to TO inclusive, each FROM + k STEP rounded to 12
/// significant digits so that 0:1:0.1 gives 0.3 rather than 0.30000000000000004; STEP > 0, at most
/// 10,000 values), NAME=V1,V2,... or NAME=V. NAME: a Params field by its name with or without the
/// unit suffix (tau, tau_s), or a sensor key. Values are checked later (check_study: prepare()).
bool parse_vary(const std::string& text, VaryAxis& axis, std::string& error);
/// The axis's unit: the field's from its suffix ("s", "m", "m/s", "m/s^2", "m/s^3") or the sensor key's.
std::string axis_unit(const VaryAxis& axis);

enum class StudyKind : std::uint8_t { sweep = 0, sensitivity = 1 };
const char* study_kind_name(StudyKind kind);  ///< "sweep", "sensitivity"

struct Study {
    StudyKind kind = StudyKind::sweep;
    SweepRequest request;         ///< the base: cases, models, configuration, sensor, threads, fast
    SweepMeta meta;
    std::vector<VaryAxis> axes;   ///< sensitivity: the varied quantities, the first varying slowest
    bool setting_cases = false;   ///< sensitivity: also settings/NNN/cases.csv and summary.json
};

constexpr std::size_t kMaxSettings = 100000U;
constexpr std::size_t kMaxAxes = ParamOverrides::kCapacity;

/// Settings of the study: the product of the axes' value counts (1 for a sweep).
std::size_t setting_count(const Study& study);
/// The values of setting s, one per axis (the last axis varies fastest).
std::vector<double> setting_values(const Study& study, std::size_t s);
/// The sweep of setting s: the base request with the setting's overrides and sensor values; the fast
/// path only when the request asks for it and the setting's sensor is ideal.
SweepRequest setting_request(const Study& study, std::size_t s);
/// "" when every setting is valid, else one line naming the first invalid setting, the field and its
/// value ("setting 3 (tau_s=12): tau_s = 12 is out of its range [0, 10] (fsm)"): prepare() for every
/// model of every setting, and the sensor's limits.
std::string check_study(const Study& study);
/// "fast" or "tick by tick" (the fast path's early ends are off for an active sensor).
const char* study_path(const Study& study, std::size_t s);
/// A 64-bit fingerprint of everything that decides the outputs (cases, models, configuration, sensor,
/// axes, grid description): shards of one study carry the same one (merge checks it).
std::uint64_t study_fingerprint(const Study& study);

/// The results of one partition's jobs of a sweep, in job order, as bytes (little-endian, exact
/// doubles), and back into `result` (which must have the request's shape). decode() checks the length.
std::string encode_results(const SweepRequest& request, const SweepResult& result, Partition partition);
bool decode_results(const std::string& bytes, const SweepRequest& request, Partition partition,
                    SweepResult& result, std::string& error);

/// Turns complete settings into the study's files (single process, MPI rank 0, merge).
///   sweep:       DIR/cases.csv, summary.json, report.txt (what `fsmh-sim sweep` always wrote)
///   sensitivity: DIR/sensitivity.csv, summary.json, report.txt, and with setting_cases
///                DIR/settings/NNN/{cases.csv,summary.json} (built in DIR/.settings.tmp.PID and renamed
///                into place at the end)
/// Every file goes through write_file_atomic(); summary.json is written last.
class StudyWriter final : private RowsObserver {
public:
    StudyWriter(const Study& study, std::string out_dir);
    ~StudyWriter();  ///< removes an unfinished settings staging directory
    StudyWriter(const StudyWriter&) = delete;
    StudyWriter& operator=(const StudyWriter&) = delete;
    /// For a sweep on the fast path in one process, handed to run_sweep(): cases.csv written while
    /// the sweep runs (CasesCsvStream; when its file cannot be made, finish() writes it whole and
    /// reports why it cannot, the sweep still running observed), and the models' statistics made as
    /// their rows come in (StatsStream). nullptr otherwise (a sensitivity study, the tick-by-tick
    /// path, a partition).
    RowsObserver* rows_observer(const SweepRequest& request);
    bool add(std::size_t s, SweepRequest request, SweepResult result, std::string& error);
    bool finish(std::string& error);
    /// What the command prints: the sweep's report.txt, or the sensitivity table.
    const std::string& report() const { return report_; }
    /// The sweep's request and results (for --also-codec); empty for a sensitivity study.
    const SweepRequest& sweep_request() const { return sweep_request_; }
    const SweepResult& sweep_result() const { return sweep_result_; }

private:
    const Study& study_;
    std::string out_dir_;
    std::string staging_;
    std::string csv_;
    std::string json_settings_;
    std::vector<std::string> table_rows_;
    std::string report_;
    SweepRequest sweep_request_;
    SweepResult sweep_result_;
    std::unique_ptr<CasesCsvStream> cases_stream_;  ///< the sweep's cases.csv, written as it runs
    std::unique_ptr<StatsStream> stats_stream_;     ///< the sweep's statistics, made as it runs
    void rows_done(const SweepResult& partial, std::size_t jobs_done) override;
};

/// How each setting's partitions come together (see the top of this file).
class ResultExchange {
public:
    virtual ~ResultExchange() = default;
    /// The jobs this process runs.
    virtual Partition partition() const = 0;
    /// Called once per setting, in order, after this process ran its partition into `result`: on the
    /// writer, fill in the other partitions' jobs; elsewhere, pass this partition's on.
    virtual bool exchange(std::size_t setting, const SweepRequest& request, SweepResult& result,
                          std::string& error) = 0;
};

/// One process runs everything.
class LocalExchange final : public ResultExchange {
public:
    Partition partition() const override { return {}; }
    bool exchange(std::size_t, const SweepRequest&, SweepResult&, std::string&) override { return true; }
};

/// What a study run did (for the timing line).
struct StudyRun {
    double wall_s = 0.0;
    std::size_t case_runs = 0;  ///< case-runs this process ran
};

/// Run every setting of the study on this process's partition with `exchange`; `writer` (null where
/// this process writes nothing) receives each complete setting. `progress(s)` after setting s.
bool run_study(const Study& study, ResultExchange& exchange, StudyWriter* writer,
               const std::function<void(std::size_t)>& progress, StudyRun& run, std::string& error);

}  // namespace fsmh_sim
