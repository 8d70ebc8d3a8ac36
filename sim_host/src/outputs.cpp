// fsmh-sim — sweep outputs: the statistics per model, summary.json and the printed report (see
// outputs.hpp). cases.csv and the atomic file writes are in outputs_csv.cpp.
#include "fsmh_sim/outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "run_parallel.hpp"

namespace fsmh_sim {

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

void add_stats(ModelStats& s, ScenarioKind scenario, const std::vector<CaseSpec>& cases,
               const CaseResults& results, std::size_t first, std::size_t end) {
    // The cases come in runs of one speed (every grid's outer loop): look a speed up once per run
    // (the same key as the map's: neither is less than the other).
    double run_speed = 0.0;
    int* run_cases = nullptr;
    int* run_crashes = nullptr;
    for (std::size_t c = first; c < end; ++c) {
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
}

void sort_stats(ModelStats& s) {
    s.impact_rel_sorted = s.impact_rel;
    std::sort(s.impact_rel_sorted.begin(), s.impact_rel_sorted.end());
    s.switch_ttc_sorted = s.switch_ttc;
    std::sort(s.switch_ttc_sorted.begin(), s.switch_ttc_sorted.end());
}

ModelStats stats_for(ScenarioKind scenario, const std::vector<CaseSpec>& cases, const CaseResults& results) {
    ModelStats s;
    add_stats(s, scenario, cases, results, 0U, cases.size());
    sort_stats(s);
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


std::vector<ModelStats> sweep_stats(const SweepRequest& request, const SweepResult& result, std::int32_t threads) {
    std::vector<ModelStats> stats(result.results.size());
    run_parallel(stats.size(), threads, [&](std::size_t m) {
        stats[m] = stats_for(request.base.scenario, request.cases, result.results[m]);
    });
    return stats;
}

StatsStream::StatsStream(const SweepRequest& request)
    : scenario_(request.base.scenario),
      cases_(request.cases),
      stats_(request.models.size()),
      rows_in_(request.models.size(), 0U) {}

void StatsStream::rows_done(const SweepResult& partial, std::size_t jobs_done) {
    // Job j is model j / n's case j % n (run_sweep): model m's final rows are those below
    // jobs_done - m * n. A model's lists are sorted once its last row is in.
    const std::size_t n_cases = cases_.size();
    for (std::size_t m = 0; m < stats_.size(); ++m) {
        const std::size_t first_job = m * n_cases;
        const std::size_t final_rows = (jobs_done > first_job) ? std::min(n_cases, jobs_done - first_job) : 0U;
        if (final_rows > rows_in_[m]) {
            add_stats(stats_[m], scenario_, cases_, partial.results[m], rows_in_[m], final_rows);
            rows_in_[m] = final_rows;
            if (final_rows == n_cases) {
                sort_stats(stats_[m]);
            }
        }
    }
}

bool StatsStream::complete(const SweepResult& result) const {
    if (result.results.size() != stats_.size()) {
        return false;
    }
    for (std::size_t m = 0; m < stats_.size(); ++m) {
        if ((rows_in_[m] != cases_.size()) || (result.results[m].size() != rows_in_[m])) {
            return false;
        }
    }
    return true;
}

std::vector<ModelStats> StatsStream::take(const SweepRequest& request, const SweepResult& result) {
    if (!complete(result) || !request.cases.shares_with(cases_) || (request.base.scenario != scenario_)) {
        return sweep_stats(request, result, request.threads);
    }
    std::vector<ModelStats> out = std::move(stats_);
    // What is left is no longer complete: a second take() computes the statistics again.
    stats_.assign(out.size(), ModelStats{});
    rows_in_.assign(out.size(), 0U);
    return out;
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

}  // namespace fsmh_sim
