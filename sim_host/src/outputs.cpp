// fsmh-sim — sweep outputs (see outputs.hpp).
#include "fsmh_sim/outputs.hpp"

#include <unistd.h>

#include <algorithm>
#include <mutex>
#include <functional>
#include <condition_variable>
#include <atomic>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace fsmh_sim {

namespace {

// cases.csv's cells are written through a raw cursor into a stack buffer and appended a row part at
// a time: a sweep writes several hundred thousand rows of 15-20 small cells, and a string append per
// cell (with its capacity check and copy call) cost more than formatting the numbers.

/// Longest text put_double() writes: "-2.2250738585072014e-308" is 24 characters.
constexpr std::size_t kDoubleChars = 24U;
/// Longest text put_int() writes (a long long: "-9223372036854775808").
constexpr std::size_t kIntChars = 20U;

void put(char*& p, const char* text, std::size_t n) {
    std::memcpy(p, text, n);
    p += n;
}
template <std::size_t N>
void put(char*& p, const char (&literal)[N]) {
    put(p, literal, N - 1U);
}
void put(char*& p, char c) { *p++ = c; }
void put_int(char*& p, long long v) { p = std::to_chars(p, p + kIntChars, v).ptr; }  // as std::to_string
/// Python's spelling of a boolean, as the reference's files have it (put_bool, csv_bool).
constexpr char kTrueText[] = "True";
constexpr char kFalseText[] = "False";
void put_bool(char*& p, bool v) {
    if (v) {
        put(p, kTrueText);
    } else {
        put(p, kFalseText);
    }
}

/// Shortest decimal that reads back to v (Python's repr for finite values), "nan", "inf", "-inf".
void put_double(char*& p, double v) {
    if (std::isnan(v)) {
        put(p, "nan");
    } else if (std::isinf(v)) {
        if (v > 0.0) {
            put(p, "inf");
        } else {
            put(p, "-inf");
        }
    } else if ((v >= 0.0) && (v < 10000.0) && !std::signbit(v) &&
               !(static_cast<double>(static_cast<std::int32_t>(v)) < v)) {  // truncation: == v when whole
        // A whole number in [0, 10^4) (most of cases.csv's PFS, CFS and TTC cells are 0 or 1): the
        // shortest form std::to_chars picks is its plain digits ("70"; from 10^5 on, "1e+05" is as
        // short as "100000" or shorter, and -0 keeps its sign), written as the integer it is.
        p = std::to_chars(p, p + kIntChars, static_cast<std::int32_t>(v)).ptr;
    } else {
        // The shortest form: whole values print without a point ("12345", "1e+05"), as the
        // published lists have them.
        p = std::to_chars(p, p + kDoubleChars, v).ptr;
    }
}

}  // namespace

void append_double(std::string& out, double v) {
    char buf[kDoubleChars];
    char* p = buf;
    put_double(p, v);
    out.append(buf, static_cast<std::size_t>(p - buf));
}

std::string format_double(double v) {
    std::string out;
    append_double(out, v);
    return out;
}

const char* model_label(fsmh::Model m) {
    switch (m) {
        case fsmh::Model::fsm:
            return "FSM";
        case fsmh::Model::fsm_lc:
            return "FSM-LC";
        case fsmh::Model::fsm_h:
            return "FSM-H";
        case fsmh::Model::cc_driver:
            return "CC driver";
        case fsmh::Model::rss:
            return "RSS";
        case fsmh::Model::reg157:
            return "Reg157";
    }
    return "?";
}

double quantile(std::vector<double> values, double q) {
    std::sort(values.begin(), values.end());
    return quantile_sorted(values, q);
}

double quantile_sorted(const std::vector<double>& sorted, double q) {
    if (sorted.empty()) {
        return std::nan("");
    }
    const double pos = q * static_cast<double>(sorted.size() - 1U);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1U, sorted.size() - 1U);
    const double frac = pos - static_cast<double>(lo);
    return sorted[lo] + (sorted[hi] - sorted[lo]) * frac;
}

namespace {

// The paper's figures (docs/models.md "What the paper reports").
const int kPaperEgo[7] = {70, 80, 90, 100, 110, 120, 130};
const int kPaperCrashes[3][7] = {{347, 506, 713, 979, 1314, 1722, 2217},
                                 {213, 287, 367, 456, 553, 656, 884},
                                 {258, 344, 436, 538, 650, 771, 899}};
const int kPaperTotals[3] = {7798, 3416, 3896};
constexpr int kPaperBrakingOnlyFsmH = 43831;
constexpr int kPaperSteeredFsmH = 13766;
constexpr int kPaperSteeredFsmLc = 20628;
constexpr double kPaperMedianImpactFsmH = 16.1;
constexpr double kPaperMedianImpactFsmLc = 18.1;
constexpr double kPaperSwitchTtc[4] = {3.08, 3.14, 2.50, 3.72};  // median, mean, Q1, Q3

/// Row of the paper's tables for a model, or -1 (the paper reports FSM, FSM-LC and FSM-H only).
int paper_index(fsmh::Model m) { return (static_cast<int>(m) < 3) ? static_cast<int>(m) : -1; }

/// The speed a scenario's tables are keyed by: the ego speed (cut-in), the common velocity (others).
double speed_of(ScenarioKind scenario, const CaseSpec& c) {
    return is_cut_in_family(scenario) ? c.ego_kmh : c.velocity_kmh;
}

}  // namespace

ModelStats stats_for(ScenarioKind scenario, const std::vector<CaseSpec>& cases,
                      const CaseResults& results) {
    ModelStats s;
    // The cases come in runs of one speed (every grid's outer loop): look a speed up once per run
    // (the same key as the map's: neither is less than the other).
    double run_speed = 0.0;
    int* run_cases = nullptr;
    int* run_crashes = nullptr;
    for (std::size_t c = 0; c < cases.size(); ++c) {
        const CaseResult& r = results[c];
        const double speed = speed_of(scenario, cases[c]);
        if ((run_cases == nullptr) || (speed < run_speed) || (run_speed < speed)) {
            run_speed = speed;
            run_cases = &s.cases_by_ego[speed];
            run_crashes = &s.crashes_by_ego[speed];
        }
        ++s.cases;
        ++*run_cases;
        *run_crashes += r.crash ? 1 : 0;
        s.crashes += r.crash ? 1 : 0;
        s.steered += r.steered ? 1 : 0;
        s.cfs_lc_steered += r.cfs_lc_steered ? 1 : 0;
        s.pfs_only += r.pfs_only ? 1 : 0;
        s.reacted += (r.react_step >= 0) ? 1 : 0;
        s.faulted += (r.faults_seen != 0U) ? 1 : 0;
        s.ay_reversing += (r.ay_sign_changes_max > 1) ? 1 : 0;
        s.lat_drift += r.lat_drift ? 1 : 0;
        if (r.crash) {
            s.impact_rel.push_back(r.impact_speed_rel);
        }
        if (r.switch_step >= 0 && std::isfinite(r.switch_ttc)) {
            s.switch_ttc.push_back(r.switch_ttc);
        }
    }
    s.impact_rel_sorted = s.impact_rel;
    std::sort(s.impact_rel_sorted.begin(), s.impact_rel_sorted.end());
    s.switch_ttc_sorted = s.switch_ttc;
    std::sort(s.switch_ttc_sorted.begin(), s.switch_ttc_sorted.end());
    return s;
}

namespace {

/// map[key] without inserting: 0 for a key it does not hold.
int count_at(const std::map<double, int>& map, double key) {
    const auto it = map.find(key);
    return (it == map.end()) ? 0 : it->second;
}

double mean_of(const std::vector<double>& v) {
    if (v.empty()) {
        return std::nan("");
    }
    double sum = 0.0;
    for (double x : v) {
        sum += x;
    }
    return sum / static_cast<double>(v.size());
}

std::string fmt(double v, int decimals) {
    if (!std::isfinite(v)) {
        return "-";
    }
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
    return buf;
}

std::string json_number(double v) { return std::isfinite(v) ? format_double(v) : "null"; }

bool is_paper_grid(const SweepRequest& request, const SweepMeta& meta) {
    return request.base.scenario == ScenarioKind::cut_in && meta.grid == "paper" && meta.every == 1;
}

}  // namespace

namespace {

std::string csv_bool(bool v) { return v ? kTrueText : kFalseText; }

/// Longest text outcome_cells() writes: 6 doubles (impact speeds, max PFS and CFS, min TTC, switch
/// TTC), 4 int32 of at most 11 characters (crash type and step, react and switch step) and 34
/// characters of commas and booleans: 222. The buffer leaves room to spare.
constexpr std::size_t kOutcomeChars = 7U * kDoubleChars + 4U * 11U + 64U;
static_assert(kOutcomeChars >= 6U * kDoubleChars + 4U * 11U + 34U, "outcome_cells' longest row part");

/// The outcome columns every scenario shares, from crash to cfs_lc_steered (README "fsmh-sim").
void outcome_cells(std::string& out, const CaseResult& r, bool lateral) {
    char buf[kOutcomeChars];
    char* p = buf;
    put(p, ',');
    put_bool(p, r.crash);
    put(p, ',');
    put_int(p, r.crash_type);
    put(p, ',');
    put_int(p, r.crash_step);
    put(p, ',');
    if (r.crash) {
        put_double(p, r.impact_speed_ego);
        put(p, ',');
        put_double(p, r.impact_speed_rel);
    } else {
        put(p, ',');
    }
    put(p, ',');
    put_int(p, r.react_step);
    put(p, ',');
    put_double(p, r.max_pfs);
    put(p, ',');
    put_double(p, r.max_cfs);
    put(p, ',');
    if (r.has_min_ttc) {
        put_double(p, r.min_ttc);
    }
    put(p, ',');
    if (lateral) {
        put_bool(p, r.steered);
        put(p, ',');
        put_bool(p, r.pfs_only);
        put(p, ',');
        if (r.switch_step >= 0) {
            put_int(p, r.switch_step);
            put(p, ',');
            if (std::isfinite(r.switch_ttc)) {
                put_double(p, r.switch_ttc);
            }
        } else {
            put(p, ',');
        }
        put(p, ',');
        put_bool(p, r.cfs_lc_steered);
    } else {
        put(p, ",,,,");
    }
    assert(p <= buf + kOutcomeChars);
    out.append(buf, static_cast<std::size_t>(p - buf));
}

bool is_lateral(fsmh::Model m) { return (m == fsmh::Model::fsm_lc) || (m == fsmh::Model::fsm_h); }

}  // namespace

namespace {

/// Runs work(k) for k in [0, n) on up to `threads` threads (the calling one included); each k runs once.
template <typename Work>
void run_parallel(std::size_t n, std::int32_t threads, const Work& work) {
    const std::size_t n_threads = std::min<std::size_t>(n, static_cast<std::size_t>(std::max<std::int32_t>(threads, 1)));
    std::atomic<std::size_t> next{0};
    auto worker = [&]() {
        for (std::size_t k = next.fetch_add(1); k < n; k = next.fetch_add(1)) {
            work(k);
        }
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < n_threads; ++t) {
        pool.emplace_back(worker);
    }
    worker();
    for (std::thread& t : pool) {
        t.join();
    }
}

/// The header line of cases.csv.
std::string cases_csv_header(const SweepRequest& request, const ScenarioRules& rules) {
    const ScenarioKind scenario = request.base.scenario;
    std::string out = "model";
    for (const CaseColumn& c : rules.columns()) {
        out += ',';
        out += c.name;
    }
    out +=
        ",crash,crash_type,crash_step,impact_speed_ego,impact_speed_rel,react_step,max_pfs,max_cfs,min_ttc,steered,"
        "pfs_only,switch_step,switch_ttc,cfs_lc_steered";
    if (scenario == ScenarioKind::cut_out) {
        out += ",crash_with,crash_front,crash_front_step,initial_distance,first_control_step,end_step,jrc_pfs,jrc_cfs";
    } else if (scenario == ScenarioKind::car_following) {
        out += ",crash_with,initial_distance,speed_difference,end_step";
    } else if (scenario == ScenarioKind::cut_in_occupied) {
        out += ",crash_with";
    } else {
        // the cut-in's columns are the original ones: its only other vehicle is the cut-in
    }
    out += ",case_id\n";
    return out;
}

/// A block of consecutive cases: their own columns, formatted once for all models.
struct CaseBlock {
    std::size_t first = 0U;
    std::size_t end = 0U;
    std::string cells;               ///< ",ego_kmh,..." of every case of the block, one after the other
    std::vector<std::size_t> cell_end;  ///< where case first + j's cells end in `cells`
};

/// One row of cases.csv: model m, case c (whose own columns are `cells`).
void append_case_row(std::string& out, const SweepRequest& request, const SweepResult& result,
                     const ScenarioRules& rules, std::size_t m, std::size_t c, const char* cells,
                     std::size_t cells_size) {
    const ScenarioKind scenario = request.base.scenario;
    const CaseResult& r = result.results[m][c];
    out += fsmh::model_name(request.models[m]);
    out.append(cells, cells_size);
    outcome_cells(out, r, is_lateral(request.models[m]));
    if (scenario != ScenarioKind::cut_in) {
        const std::string crash_with = (r.crash_with >= 0) ? rules.vehicle_name(r.crash_with) : "";
        if (scenario == ScenarioKind::cut_out) {
            out += ',' + crash_with + ',' + csv_bool(r.other_crash) + ',' + std::to_string(r.other_crash_step) + ',' +
                   format_double(r.initial_distance_m) + ',' + std::to_string(r.first_control_step) + ',' +
                   std::to_string(r.end_step) + ',' + format_double(r.jrc_pfs) + ',' + format_double(r.jrc_cfs);
        } else if (scenario == ScenarioKind::car_following) {
            out += ',' + crash_with + ',' + format_double(r.initial_distance_m) + ',' +
                   format_double(r.speed_difference) + ',' + std::to_string(r.end_step);
        } else {
            out += ',' + crash_with;  // cut-in-occupied
        }
    }
    char tail[kIntChars + 2U];
    char* p = tail;
    put(p, ',');
    put_int(p, static_cast<long long>(c));
    put(p, '\n');
    out.append(tail, static_cast<std::size_t>(p - tail));
}

}  // namespace

void stream_cases_csv(const SweepRequest& request, const SweepResult& result, std::int32_t threads,
                      const std::function<void(const std::string&)>& sink) {
    const ScenarioRules& rules = scenario_rules(request.base.scenario);
    const std::size_t n_cases = request.cases.size();
    const std::size_t n_models = request.models.size();
    // Blocks of 4096 cases: each case's own columns are formatted once per block (shared by the
    // models' rows), then every (model, block) piece of rows on the threads.
    constexpr std::size_t kBlockCases = 4096U;
    const std::size_t n_blocks = (n_cases + kBlockCases - 1U) / kBlockCases;
    std::vector<CaseBlock> blocks(n_blocks);
    run_parallel(n_blocks, threads, [&](std::size_t b) {
        CaseBlock& block = blocks[b];
        block.first = b * kBlockCases;
        block.end = std::min(n_cases, block.first + kBlockCases);
        block.cell_end.resize(block.end - block.first);
        block.cells.reserve((block.end - block.first) * rules.columns().size() * 20U);  // ~18 characters a cell
        for (std::size_t c = block.first; c < block.end; ++c) {
            for (const CaseColumn& col : rules.columns()) {
                block.cells += ',';
                append_double(block.cells, request.cases[c].*(col.field));
            }
            block.cell_end[c - block.first] = block.cells.size();
        }
    });
    sink(cases_csv_header(request, rules));
    // The pieces go to the sink in file order while the threads format the next ones, in a window
    // of a few reused buffers: the text of the whole file (34 MB for the paper grid's three models)
    // is never held at once, and its buffers' pages are touched once, not once per piece.
    const std::size_t n_pieces = n_models * n_blocks;
    const std::size_t n_threads = std::min<std::size_t>(std::max<std::size_t>(n_pieces, 1U),
                                                        static_cast<std::size_t>(std::max<std::int32_t>(threads, 1)));
    const std::size_t window = 2U * n_threads;
    std::vector<std::string> buffers(window);
    std::vector<std::uint8_t> ready(window, 0U);
    std::mutex mutex;
    std::condition_variable changed;
    std::size_t next = 0U;     // the next piece to format
    std::size_t written = 0U;  // pieces handed to the sink
    auto format = [&](std::size_t k) {
        const std::size_t m = k / n_blocks;
        const CaseBlock& block = blocks[k % n_blocks];
        std::string& out = buffers[k % window];
        out.clear();
        out.reserve((block.end - block.first) * 160U);
        for (std::size_t c = block.first; c < block.end; ++c) {
            const std::size_t j = c - block.first;
            const std::size_t begin = (j == 0U) ? 0U : block.cell_end[j - 1U];
            append_case_row(out, request, result, rules, m, c, block.cells.data() + begin, block.cell_end[j] - begin);
        }
    };
    auto formatter = [&]() {
        std::unique_lock<std::mutex> lock(mutex);
        for (;;) {
            changed.wait(lock, [&]() { return next >= n_pieces || next < written + window; });
            if (next >= n_pieces) {
                return;
            }
            const std::size_t k = next++;
            lock.unlock();
            format(k);
            lock.lock();
            ready[k % window] = 1U;
            changed.notify_all();
        }
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < n_threads; ++t) {
        pool.emplace_back(formatter);
    }
    for (std::size_t k = 0; k < n_pieces; ++k) {
        {
            std::unique_lock<std::mutex> lock(mutex);
            changed.wait(lock, [&]() { return ready[k % window] != 0U; });
        }
        sink(buffers[k % window]);  // no formatter touches this buffer until `written` passes it
        std::lock_guard<std::mutex> lock(mutex);
        ready[k % window] = 0U;
        written = k + 1U;
        changed.notify_all();
    }
    for (std::thread& t : pool) {
        t.join();
    }
}

std::string cases_csv(const SweepRequest& request, const SweepResult& result) {
    std::string out;
    stream_cases_csv(request, result, 1, [&out](const std::string& piece) { out += piece; });
    return out;
}

std::vector<ModelStats> sweep_stats(const SweepRequest& request, const SweepResult& result, std::int32_t threads) {
    std::vector<ModelStats> stats(result.results.size());
    run_parallel(stats.size(), threads, [&](std::size_t m) {
        stats[m] = stats_for(request.base.scenario, request.cases, result.results[m]);
    });
    return stats;
}

std::string summary_json(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta) {
    return summary_json(request, result, meta, sweep_stats(request, result, 1));
}

std::string summary_json(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta,
                         const std::vector<ModelStats>& stats) {
    std::ostringstream j;
    const bool cut_in = request.base.scenario == ScenarioKind::cut_in;
    const bool occupied = request.base.scenario == ScenarioKind::cut_in_occupied;
    const char* speed_key = is_cut_in_family(request.base.scenario) ? "ego_kmh" : "velocity_kmh";
    j << "{\n";
    j << "  \"scenario\": \"" << scenario_name(request.base.scenario) << "\",\n";
    j << "  \"grid\": \"" << meta.grid << "\",\n";
    if (meta.has_seed) {
        j << "  \"seed\": " << meta.seed << ",\n";
    }
    j << "  \"every\": " << meta.every << ",\n";
    j << "  \"cases\": " << request.cases.size() << ",\n";
    j << "  \"param_set\": \"" << param_set_name(request.base.param_set) << "\",\n";
    j << "  \"dt_s\": " << format_double(1.0 / static_cast<double>(request.base.rate_hz)) << ",\n";
    j << "  \"rate_hz\": " << request.base.rate_hz << ",\n";
    j << "  \"lat_actuation\": \""
      << ((request.base.lat_actuation == LatActuation::limited) ? "limited" : "unlimited") << "\",\n";
    j << "  \"lat_completion\": \"" << lat_completion_name(request.base) << "\",\n";
    j << "  \"lat_command\": \"" << lat_command_name(request.base) << "\",\n";
    j << "  \"transport\": \"" << meta.transport << "\",\n";
    j << study_json_lines(request);
    j << "  \"definitions\": {\"impact_speed\": \"relative speed du at the first overlap\", "
         "\"switch_ttc\": \"bumper gap / du at the first evasive tick\", "
         "\"pfs_only\": \"reacted, never steered, no crash\", "
         "\"ay_sign_changes_over_1\": \"cases whose commanded a_y changes sign more than once within one lateral "
         "manoeuvre (evasive ticks between instants of zero lateral speed)\", "
         "\"lat_drift\": \"cases whose ego, after its first evasive tick, moves sideways (|v_y| above the stop "
         "speed) on a tick that is not evasive\", "
         "\"quantiles\": \"linear interpolation\"},\n";
    j << "  \"models\": {\n";
    for (std::size_t m = 0; m < request.models.size(); ++m) {
        const fsmh::Model model = request.models[m];
        const ModelStats& s = stats[m];
        j << "    \"" << fsmh::model_name(model) << "\": {\n";
        j << "      \"cases\": " << s.cases << ",\n";
        j << "      \"crashes\": " << s.crashes << ",\n";
        j << "      \"reacted\": " << s.reacted << ",\n";
        j << "      \"steered\": " << s.steered << ",\n";
        j << "      \"cfs_lc_steered\": " << s.cfs_lc_steered << ",\n";
        j << "      \"pfs_only\": " << s.pfs_only << ",\n";
        j << "      \"faulted\": " << s.faulted << ",\n";
        j << "      \"ay_sign_changes_over_1\": " << s.ay_reversing << ",\n";
        j << "      \"lat_drift\": " << s.lat_drift << ",\n";
        j << "      \"by_" << speed_key << "\": [";
        bool first = true;
        for (const auto& kv : s.cases_by_ego) {
            j << (first ? "" : ", ") << "{\"" << speed_key << "\": " << format_double(kv.first) << ", \"cases\": " << kv.second
              << ", \"crashes\": " << s.crashes_by_ego.at(kv.first) << "}";
            first = false;
        }
        j << "],\n";
        j << "      \"median_impact_speed_rel\": " << json_number(quantile_sorted(s.impact_rel_sorted, 0.5)) << ",\n";
        j << "      \"switch_ttc\": {\"count\": " << s.switch_ttc.size()
          << ", \"median\": " << json_number(quantile_sorted(s.switch_ttc_sorted, 0.5))
          << ", \"mean\": " << json_number(mean_of(s.switch_ttc))
          << ", \"q1\": " << json_number(quantile_sorted(s.switch_ttc_sorted, 0.25))
          << ", \"q3\": " << json_number(quantile_sorted(s.switch_ttc_sorted, 0.75)) << "}\n";
        j << "    }" << ((m + 1U < request.models.size()) ? "," : "") << "\n";
    }
    j << ((cut_in || occupied) ? "  },\n" : "  }\n");
    if (occupied) {
        j << "  \"occupancy\": " << occupancy_json(request, result) << "\n";
    }
    if (cut_in) {
        j << "  \"paper\": {\"crashes_by_ego_kmh\": {";
        for (int k = 0; k < 7; ++k) {
            j << (k ? ", " : "") << "\"" << kPaperEgo[k] << "\": [" << kPaperCrashes[0][k] << ", " << kPaperCrashes[1][k]
              << ", " << kPaperCrashes[2][k] << "]";
    }
        j << "}, \"columns\": [\"fsm\", \"fsm-lc\", \"fsm-h\"], \"totals\": [" << kPaperTotals[0] << ", "
          << kPaperTotals[1] << ", " << kPaperTotals[2] << "], \"fsm_h_braking_only\": " << kPaperBrakingOnlyFsmH
          << ", \"fsm_h_steered\": " << kPaperSteeredFsmH << ", \"fsm_lc_steered\": " << kPaperSteeredFsmLc
          << ", \"median_impact_speed\": {\"fsm-h\": " << kPaperMedianImpactFsmH << ", \"fsm-lc\": "
          << kPaperMedianImpactFsmLc << "}, \"switch_ttc\": {\"median\": " << kPaperSwitchTtc[0]
          << ", \"mean\": " << kPaperSwitchTtc[1] << ", \"q1\": " << kPaperSwitchTtc[2] << ", \"q3\": "
          << kPaperSwitchTtc[3] << "}}\n";
    }
    j << "}\n";
    return j.str();
}

namespace {

/// The report of the scenarios without the paper's figures (cut-out, car-following):
/// crashes by speed per model, impact speeds.
std::string scenario_report(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta,
                            const std::vector<ModelStats>& stats) {
    std::ostringstream o;
    const ScenarioKind scenario = request.base.scenario;
    o << "fsmh-sim sweep: scenario " << scenario_name(scenario) << ", grid " << meta.grid;
    if (meta.has_seed) {
        o << " (seed " << meta.seed << ")";
    }
    if (meta.every > 1) {
        o << ", every " << meta.every << "th case";
    }
    o << ", " << request.cases.size() << " cases, param set " << param_set_name(request.base.param_set) << ", dt "
      << format_double(1.0 / static_cast<double>(request.base.rate_hz)) << " s, lateral actuation "
      << ((request.base.lat_actuation == LatActuation::limited) ? "limited" : "unlimited")
      << ", lateral completion " << lat_completion_name(request.base) << ", lateral command "
      << lat_command_name(request.base) << ", transport " << meta.transport << "\n";
    o << study_report_lines(request);
    if (scenario == ScenarioKind::cut_in_occupied) {
        o << "\nCrashes by ego speed (km/h; every occupancy setting)\n";
    } else {
        o << "\nCrashes by velocity (ego and " << ((scenario == ScenarioKind::cut_out) ? "cut-out vehicle" : "lead")
          << ", km/h)\n";
    }
    char line[512];
    std::snprintf(line, sizeof(line), "%-8s %6s", "km/h", "cases");
    o << line;
    for (fsmh::Model model : request.models) {
        std::snprintf(line, sizeof(line), " | %9s", model_label(model));
        o << line;
    }
    o << "\n";
    const std::map<double, int> cases_by_speed = stats.empty() ? std::map<double, int>{} : stats[0].cases_by_ego;
    for (const auto& kv : cases_by_speed) {
        std::snprintf(line, sizeof(line), "%-8s %6d", format_double(kv.first).c_str(), kv.second);
        o << line;
        for (std::size_t m = 0; m < request.models.size(); ++m) {
            std::snprintf(line, sizeof(line), " | %9d", count_at(stats[m].crashes_by_ego, kv.first));
            o << line;
        }
        o << "\n";
    }
    std::snprintf(line, sizeof(line), "%-8s %6zu", "total", request.cases.size());
    o << line;
    for (std::size_t m = 0; m < request.models.size(); ++m) {
        std::snprintf(line, sizeof(line), " | %9d", stats[m].crashes);
        o << line;
    }
    o << "\n\nMedian impact speed (relative, m/s)\n";
    for (std::size_t m = 0; m < request.models.size(); ++m) {
        o << "  " << model_label(request.models[m]) << ": " << fmt(quantile_sorted(stats[m].impact_rel_sorted, 0.5), 2) << "\n";
    }
    if (scenario == ScenarioKind::cut_in_occupied) {
        o << occupancy_report(request, result);
    }
    return o.str();
}

}  // namespace

std::string report_text(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta) {
    return report_text(request, result, meta, sweep_stats(request, result, 1));
}

std::string report_text(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta,
                        const std::vector<ModelStats>& stats) {
    if (request.base.scenario != ScenarioKind::cut_in) {
        return scenario_report(request, result, meta, stats);
    }
    std::ostringstream o;
    const bool paper = is_paper_grid(request, meta);
    o << "fsmh-sim sweep: grid " << meta.grid;
    if (meta.has_seed) {
        o << " (seed " << meta.seed << ")";
    }
    if (meta.every > 1) {
        o << ", every " << meta.every << "th case";
    }
    o << ", " << request.cases.size() << " cases, param set " << param_set_name(request.base.param_set) << ", dt "
      << format_double(1.0 / static_cast<double>(request.base.rate_hz)) << " s, lateral actuation "
      << ((request.base.lat_actuation == LatActuation::limited) ? "limited" : "unlimited")
      << ", lateral completion " << lat_completion_name(request.base) << ", lateral command "
      << lat_command_name(request.base) << ", transport " << meta.transport << "\n";
    o << study_report_lines(request);
    if (!paper) {
        o << "(paper columns are shown for reference only: they belong to the full 75,600-case paper grid)\n";
    }
    // Crash table by ego speed, in the shape of the paper's Table II.
    o << "\nCrashes by ego speed (fsmh | paper | fsmh/paper)\n";
    char line[512];
    std::snprintf(line, sizeof(line), "%-8s %7s", "ego km/h", "cases");
    o << line;
    for (fsmh::Model model : request.models) {
        std::snprintf(line, sizeof(line), " | %-6s %6s %6s %6s", model_label(model), "fsmh", "paper", "ratio");
        o << line;
    }
    o << "\n";
    std::map<double, int> cases_by_ego = stats.empty() ? std::map<double, int>{} : stats[0].cases_by_ego;
    for (const auto& kv : cases_by_ego) {
        std::snprintf(line, sizeof(line), "%-8s %7d", format_double(kv.first).c_str(), kv.second);
        o << line;
        int paper_k = -1;
        for (int k = 0; k < 7; ++k) {
            if (std::fabs(static_cast<double>(kPaperEgo[k]) - kv.first) < 1e-9) {
                paper_k = k;
            }
        }
        for (std::size_t m = 0; m < request.models.size(); ++m) {
            const int ours = count_at(stats[m].crashes_by_ego, kv.first);
            const int row = paper_index(request.models[m]);
            const int theirs = (paper_k >= 0 && row >= 0) ? kPaperCrashes[row][paper_k] : -1;
            std::snprintf(line, sizeof(line), " | %-6s %6d %6s %6s", "", ours,
                          (theirs >= 0) ? std::to_string(theirs).c_str() : "-",
                          (theirs > 0) ? fmt(static_cast<double>(ours) / theirs, 2).c_str() : "-");
            o << line;
        }
        o << "\n";
    }
    std::snprintf(line, sizeof(line), "%-8s %7zu", "total", request.cases.size());
    o << line;
    for (std::size_t m = 0; m < request.models.size(); ++m) {
        const int row = paper_index(request.models[m]);
        const int theirs = (row >= 0) ? kPaperTotals[row] : -1;
        std::snprintf(line, sizeof(line), " | %-6s %6d %6s %6s", "", stats[m].crashes,
                      (theirs >= 0) ? std::to_string(theirs).c_str() : "-",
                      (theirs > 0) ? fmt(static_cast<double>(stats[m].crashes) / theirs, 2).c_str() : "-");
        o << line;
    }
    o << "\n";

    auto find = [&](fsmh::Model model) -> const ModelStats* {
        for (std::size_t m = 0; m < request.models.size(); ++m) {
            if (request.models[m] == model) {
                return &stats[m];
            }
        }
        return nullptr;
    };
    const ModelStats* s_fsm = find(fsmh::Model::fsm);
    const ModelStats* s_lc = find(fsmh::Model::fsm_lc);
    const ModelStats* s_h = find(fsmh::Model::fsm_h);
    o << "\nRatios of crash totals (fsmh | paper)\n";
    if (s_fsm && s_h && s_fsm->crashes > 0) {
        o << "  FSM-H / FSM    " << fmt(static_cast<double>(s_h->crashes) / s_fsm->crashes, 3) << " | "
          << fmt(3896.0 / 7798.0, 3) << "\n";
    }
    if (s_lc && s_h && s_lc->crashes > 0) {
        o << "  FSM-H / FSM-LC " << fmt(static_cast<double>(s_h->crashes) / s_lc->crashes, 3) << " | "
          << fmt(3896.0 / 3416.0, 3) << "\n";
    }
    if (s_fsm && s_lc && s_fsm->crashes > 0) {
        o << "  FSM-LC / FSM   " << fmt(static_cast<double>(s_lc->crashes) / s_fsm->crashes, 3) << " | "
          << fmt(3416.0 / 7798.0, 3) << "\n";
    }
    const std::string pp = paper ? "" : " (full paper grid)";
    if (s_h) {
        o << "\nFSM-H cases resolved by braking alone: " << s_h->pfs_only << " | paper " << kPaperBrakingOnlyFsmH << pp
          << "\n";
        o << "FSM-H cases with steering:              " << s_h->steered << " | paper " << kPaperSteeredFsmH << pp << "\n";
    }
    if (s_lc) {
        o << "FSM-LC cases with steering:             " << s_lc->steered << " | paper " << kPaperSteeredFsmLc << pp
          << "\n";
        o << "  of which CFS-LC (evasive) steering:   " << s_lc->cfs_lc_steered << "\n";
    }
    o << "\nMedian impact speed (relative, m/s)\n";
    for (std::size_t m = 0; m < request.models.size(); ++m) {
        const fsmh::Model model = request.models[m];
        o << "  " << model_label(model) << ": " << fmt(quantile_sorted(stats[m].impact_rel_sorted, 0.5), 2);
        if (model == fsmh::Model::fsm_h) {
            o << " | paper " << fmt(kPaperMedianImpactFsmH, 1);
        } else if (model == fsmh::Model::fsm_lc) {
            o << " | paper " << fmt(kPaperMedianImpactFsmLc, 1);
        }
        o << "\n";
    }
    if (s_h) {
        const auto& t = s_h->switch_ttc;
        const auto& sorted = s_h->switch_ttc_sorted;
        o << "\nFSM-H TTC at the brake-to-steer switch (gap/du, s; " << t.size() << " switches)\n";
        o << "  median " << fmt(quantile_sorted(sorted, 0.5), 2) << " | paper " << fmt(kPaperSwitchTtc[0], 2) << "\n";
        o << "  mean   " << fmt(mean_of(t), 2) << " | paper " << fmt(kPaperSwitchTtc[1], 2) << "\n";
        o << "  Q1     " << fmt(quantile_sorted(sorted, 0.25), 2) << " | paper " << fmt(kPaperSwitchTtc[2], 2) << "\n";
        o << "  Q3     " << fmt(quantile_sorted(sorted, 0.75), 2) << " | paper " << fmt(kPaperSwitchTtc[3], 2) << "\n";
    }
    return o.str();
}

namespace {

/// write_file_atomic() of what `write` puts into the stream.
bool write_stream_atomic(const std::string& path, const std::function<void(std::ostream&)>& write, std::string& error) {
    const std::string tmp = path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) {
            error = "cannot write '" + tmp + "'";
            return false;
        }
        write(f);
        f.flush();
        if (!f) {
            error = "write to '" + tmp + "' failed";
            std::remove(tmp.c_str());
            return false;
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        error = "cannot rename '" + tmp + "' to '" + path + "'";
        std::remove(tmp.c_str());
        return false;
    }
    return true;
}

}  // namespace

bool write_file_atomic(const std::string& path, const std::string& text, std::string& error) {
    return write_stream_atomic(
        path, [&text](std::ostream& f) { f.write(text.data(), static_cast<std::streamsize>(text.size())); }, error);
}

bool write_cases_csv_atomic(const std::string& path, const SweepRequest& request, const SweepResult& result,
                            std::int32_t threads, std::string& error) {
    return write_stream_atomic(
        path,
        [&](std::ostream& f) {
            stream_cases_csv(request, result, threads, [&f](const std::string& piece) {
                f.write(piece.data(), static_cast<std::streamsize>(piece.size()));
            });
        },
        error);
}

}  // namespace fsmh_sim
