// fsmh-sim — grids, sweeps and their outputs.
#include "fsmh_sim/sweep.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

namespace fsmh_sim {

// ------------------------------------------------------------------ grids --

std::vector<CaseSpec> grid_jrc_high() {
    std::vector<CaseSpec> cases;
    for (int ego = 70; ego <= 130; ego += 20) {
        for (int cut = 10; cut < ego; cut += 30) {  // range(10, ego, 30)
            for (int d = 1; d <= 119; d += 2) {
                for (int k = 0; k <= 17; ++k) {
                    cases.push_back({static_cast<double>(ego), static_cast<double>(cut), static_cast<double>(d),
                                     0.1 * static_cast<double>(k)});
                }
            }
        }
    }
    return cases;
}

namespace {
/// U[lo, hi) from the top 53 bits: portable, unlike std::uniform_real_distribution.
double uniform(std::mt19937_64& rng, double lo, double hi) {
    const double unit = static_cast<double>(rng() >> 11U) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * unit;
}
}  // namespace

std::vector<CaseSpec> grid_paper(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<CaseSpec> cases;
    cases.reserve(75600);
    for (int ego = 70; ego <= 130; ego += 10) {
        for (int cut = 10; cut <= ego - 10; cut += 10) {
            for (int k = 0; k < 1200; ++k) {
                const double d = uniform(rng, 5.0, 120.0);
                const double w = uniform(rng, 0.25, 2.5);
                cases.push_back({static_cast<double>(ego), static_cast<double>(cut), d, w});
            }
        }
    }
    return cases;
}

namespace {
std::vector<std::string> split(const std::string& line, char sep) {
    std::vector<std::string> out;
    std::string field;
    for (char ch : line) {
        if (ch == sep) {
            out.push_back(field);
            field.clear();
        } else if (ch != '\r') {
            field.push_back(ch);
        }
    }
    out.push_back(field);
    return out;
}

bool parse_number(const std::string& text, double& out) {
    if (text.empty()) {
        return false;
    }
    char* end = nullptr;
    out = std::strtod(text.c_str(), &end);
    return (end != nullptr) && (*end == '\0') && std::isfinite(out);
}
}  // namespace

bool read_case_file(const std::string& path, std::vector<CaseSpec>& cases, std::string& error) {
    std::ifstream f(path);
    if (!f) {
        error = "cannot read case file '" + path + "'";
        return false;
    }
    std::string line;
    if (!std::getline(f, line)) {
        error = "case file '" + path + "' is empty";
        return false;
    }
    const std::vector<std::string> header = split(line, ',');
    const char* wanted[4] = {"ego_kmh", "cutin_kmh", "long_dist", "lat_vel"};
    std::size_t col[4] = {0, 0, 0, 0};
    for (int w = 0; w < 4; ++w) {
        const auto it = std::find(header.begin(), header.end(), wanted[w]);
        if (it == header.end()) {
            error = "case file '" + path + "' has no column '" + wanted[w] + "'";
            return false;
        }
        col[w] = static_cast<std::size_t>(it - header.begin());
    }
    const std::size_t needed = *std::max_element(col, col + 4) + 1U;
    std::size_t line_no = 1;
    while (std::getline(f, line)) {
        ++line_no;
        if (line.empty() || line == "\r") {
            continue;
        }
        const std::vector<std::string> fields = split(line, ',');
        double v[4];
        bool ok = fields.size() >= needed;
        for (int w = 0; ok && w < 4; ++w) {
            ok = parse_number(fields[col[w]], v[w]);
        }
        if (!ok) {
            error = "case file '" + path + "' line " + std::to_string(line_no) + ": expected numbers in " +
                    "ego_kmh, cutin_kmh, long_dist, lat_vel";
            return false;
        }
        if (!(v[0] > 0.0) || !(v[1] >= 0.0) || !(v[2] >= 0.0) || !(v[3] >= 0.0) || v[0] > 360.0 || v[1] > 360.0) {
            error = "case file '" + path + "' line " + std::to_string(line_no) +
                    ": values out of range (ego_kmh in (0, 360], cutin_kmh in [0, 360], long_dist >= 0, lat_vel >= 0)";
            return false;
        }
        cases.push_back({v[0], v[1], v[2], v[3]});
    }
    if (cases.empty()) {
        error = "case file '" + path + "' holds no cases";
        return false;
    }
    return true;
}

std::string format_double(double v) {
    if (std::isnan(v)) {
        return "nan";
    }
    if (std::isinf(v)) {
        return (v > 0.0) ? "inf" : "-inf";
    }
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof(buf), v);
    std::string s(buf, res.ptr);
    // Integral values print as "70"; keep them so (the published lists do too).
    return s;
}

TransportFactory ideal_transport_factory() {
    return [](const SimConfig& config) -> std::unique_ptr<Transport> {
        return std::make_unique<IdealTransport>(config, 1U);
    };
}

// ------------------------------------------------------------------ sweep --

SweepResult run_sweep(const SweepRequest& request) {
    SweepResult out;
    const std::size_t n_cases = request.cases.size();
    const std::size_t n_models = request.models.size();
    out.results.assign(n_models, std::vector<CaseResult>(n_cases));
    const std::size_t total = n_cases * n_models;
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::atomic<bool> failed{false};
    std::mutex error_mutex;
    const auto t0 = std::chrono::steady_clock::now();

    // Each worker owns one transport and keeps its slots busy: a slot that
    // finishes its case takes the next (model, case) job. Results land at the
    // job's index, so the output does not depend on the number of threads or slots.
    auto worker = [&]() {
        std::unique_ptr<Transport> transport = request.transport(request.base);
        if (!transport) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (out.error.empty()) {
                out.error = "cannot create the transport";
            }
            failed.store(true);
            return;
        }
        const std::size_t n_slots = std::max<std::size_t>(1U, transport->slots());
        std::vector<std::unique_ptr<CaseRunner>> runners(n_slots);
        std::vector<std::size_t> job_of(n_slots, 0);
        std::vector<std::uint8_t> active(n_slots, 0U);
        std::vector<std::int32_t> ticks(n_slots, 0);
        std::vector<fsmh::Perception> in(n_slots);
        std::vector<fsmh::Command> cmds(n_slots);
        auto load = [&](std::size_t k) {
            const std::size_t job = next.fetch_add(1);
            if (job >= total || failed.load()) {
                runners[k].reset();
                active[k] = 0U;
                return;
            }
            SimConfig config = request.base;
            config.model = request.models[job / n_cases];
            job_of[k] = job;
            runners[k] = std::make_unique<CaseRunner>(request.cases[job % n_cases], config, nullptr);
            transport->begin_case(k, config.model);
            active[k] = 1U;
        };
        for (std::size_t k = 0; k < n_slots; ++k) {
            load(k);
        }
        for (;;) {
            bool any = false;
            for (std::size_t k = 0; k < n_slots; ++k) {
                if (active[k] != 0U) {
                    in[k] = runners[k]->perception();
                    ticks[k] = runners[k]->tick();
                    any = true;
                }
            }
            if (!any) {
                break;
            }
            if (!transport->exchange(n_slots, active.data(), ticks.data(), in.data(), cmds.data())) {
                std::lock_guard<std::mutex> lock(error_mutex);
                if (out.error.empty()) {
                    out.error = transport->error();
                }
                failed.store(true);
                break;
            }
            for (std::size_t k = 0; k < n_slots; ++k) {
                if (active[k] == 0U) {
                    continue;
                }
                runners[k]->apply(cmds[k]);
                if (request.base.fast_forward && runners[k]->inert()) {
                    runners[k]->fast_forward();
                }
                if (runners[k]->done()) {
                    const std::size_t job = job_of[k];
                    out.results[job / n_cases][job % n_cases] = runners[k]->finish();
                    done.fetch_add(1);
                    load(k);
                }
            }
        }
    };

    const std::int32_t n_threads = std::max<std::int32_t>(1, request.threads);
    std::vector<std::thread> pool;
    for (std::int32_t t = 1; t < n_threads; ++t) {
        pool.emplace_back(worker);
    }
    std::thread progress_thread;
    std::atomic<bool> finished{false};
    if (request.progress) {
        progress_thread = std::thread([&]() {
            bool printed = false;
            while (!finished.load()) {
                std::this_thread::sleep_for(std::chrono::milliseconds(200));
                const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                if (elapsed < 2.0 || finished.load()) {
                    continue;
                }
                const std::size_t d = done.load();
                std::fprintf(stderr, "\r[fsmh-sim] %zu/%zu runs (%.0f%%), %.1f s", d, total,
                             100.0 * static_cast<double>(d) / static_cast<double>(std::max<std::size_t>(total, 1)),
                             elapsed);
                printed = true;
            }
            if (printed) {
                std::fprintf(stderr, "\n");
            }
        });
    }
    worker();
    for (auto& t : pool) {
        t.join();
    }
    finished.store(true);
    if (progress_thread.joinable()) {
        progress_thread.join();
    }
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

// ---------------------------------------------------------------- outputs --

double quantile(std::vector<double> values, double q) {
    if (values.empty()) {
        return std::nan("");
    }
    std::sort(values.begin(), values.end());
    const double pos = q * static_cast<double>(values.size() - 1U);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1U, values.size() - 1U);
    const double frac = pos - static_cast<double>(lo);
    return values[lo] + (values[hi] - values[lo]) * frac;
}

namespace {

const char* model_label(fsmh::Model m) {
    switch (m) {
        case fsmh::Model::fsm:
            return "FSM";
        case fsmh::Model::fsm_lc:
            return "FSM-LC";
        case fsmh::Model::fsm_h:
            return "FSM-H";
    }
    return "?";
}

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

int paper_index(fsmh::Model m) { return static_cast<int>(m); }

struct ModelStats {
    std::map<double, int> cases_by_ego;
    std::map<double, int> crashes_by_ego;
    int cases = 0;
    int crashes = 0;
    int steered = 0;
    int cfs_lc_steered = 0;
    int pfs_only = 0;
    int reacted = 0;
    int faulted = 0;
    int ay_reversing = 0;  ///< cases whose a_y changes sign more than once within a manoeuvre
    std::vector<double> impact_rel;
    std::vector<double> switch_ttc;
};

ModelStats stats_for(const std::vector<CaseSpec>& cases, const std::vector<CaseResult>& results) {
    ModelStats s;
    for (std::size_t c = 0; c < cases.size(); ++c) {
        const CaseResult& r = results[c];
        ++s.cases;
        ++s.cases_by_ego[cases[c].ego_kmh];
        s.crashes_by_ego[cases[c].ego_kmh] += r.crash ? 1 : 0;
        s.crashes += r.crash ? 1 : 0;
        s.steered += r.steered ? 1 : 0;
        s.cfs_lc_steered += r.cfs_lc_steered ? 1 : 0;
        s.pfs_only += r.pfs_only ? 1 : 0;
        s.reacted += (r.react_step >= 0) ? 1 : 0;
        s.faulted += (r.faults_seen != 0U) ? 1 : 0;
        s.ay_reversing += (r.ay_sign_changes_max > 1) ? 1 : 0;
        if (r.crash) {
            s.impact_rel.push_back(r.impact_speed_rel);
        }
        if (r.switch_step >= 0 && std::isfinite(r.switch_ttc)) {
            s.switch_ttc.push_back(r.switch_ttc);
        }
    }
    return s;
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

bool is_paper_grid(const SweepMeta& meta) { return meta.grid == "paper" && meta.every == 1; }

}  // namespace

std::string cases_csv(const SweepRequest& request, const SweepResult& result) {
    std::string out;
    out.reserve(request.cases.size() * request.models.size() * 160U);
    out +=
        "model,ego_kmh,cutin_kmh,long_dist,lat_vel,crash,crash_type,crash_step,impact_speed_ego,impact_speed_rel,"
        "react_step,max_pfs,max_cfs,min_ttc,steered,pfs_only,switch_step,switch_ttc,cfs_lc_steered,case_id\n";
    for (std::size_t m = 0; m < request.models.size(); ++m) {
        const bool lateral = request.models[m] != fsmh::Model::fsm;
        for (std::size_t c = 0; c < request.cases.size(); ++c) {
            const CaseSpec& s = request.cases[c];
            const CaseResult& r = result.results[m][c];
            out += fsmh::model_name(request.models[m]);
            out += ',' + format_double(s.ego_kmh) + ',' + format_double(s.cutin_kmh) + ',' +
                   format_double(s.long_dist_m) + ',' + format_double(s.lat_vel_mps);
            out += r.crash ? ",True," : ",False,";
            out += std::to_string(r.crash_type) + ',' + std::to_string(r.crash_step) + ',';
            if (r.crash) {
                out += format_double(r.impact_speed_ego) + ',' + format_double(r.impact_speed_rel);
            } else {
                out += ',';
            }
            out += ',' + std::to_string(r.react_step) + ',' + format_double(r.max_pfs) + ',' +
                   format_double(r.max_cfs) + ',' + format_double(r.min_ttc) + ',';
            if (lateral) {
                out += r.steered ? "True," : "False,";
                out += r.pfs_only ? "True," : "False,";
                if (r.switch_step >= 0) {
                    out += std::to_string(r.switch_step) + ',' +
                           (std::isfinite(r.switch_ttc) ? format_double(r.switch_ttc) : std::string());
                } else {
                    out += ',';
                }
                out += r.cfs_lc_steered ? ",True" : ",False";
            } else {
                out += ",,,,";
            }
            out += ',' + std::to_string(c) + '\n';
        }
    }
    return out;
}

std::string summary_json(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta) {
    std::ostringstream j;
    j << "{\n";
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
    j << "  \"transport\": \"" << meta.transport << "\",\n";
    j << "  \"definitions\": {\"impact_speed\": \"relative speed du at the first overlap\", "
         "\"switch_ttc\": \"bumper gap / du at the first evasive tick\", "
         "\"pfs_only\": \"reacted, never steered, no crash\", "
         "\"ay_sign_changes_over_1\": \"cases whose commanded a_y changes sign more than once within one lateral "
         "manoeuvre (evasive ticks between instants of zero lateral speed)\", "
         "\"quantiles\": \"linear interpolation\"},\n";
    j << "  \"models\": {\n";
    for (std::size_t m = 0; m < request.models.size(); ++m) {
        const fsmh::Model model = request.models[m];
        const ModelStats s = stats_for(request.cases, result.results[m]);
        j << "    \"" << fsmh::model_name(model) << "\": {\n";
        j << "      \"cases\": " << s.cases << ",\n";
        j << "      \"crashes\": " << s.crashes << ",\n";
        j << "      \"reacted\": " << s.reacted << ",\n";
        j << "      \"steered\": " << s.steered << ",\n";
        j << "      \"cfs_lc_steered\": " << s.cfs_lc_steered << ",\n";
        j << "      \"pfs_only\": " << s.pfs_only << ",\n";
        j << "      \"faulted\": " << s.faulted << ",\n";
        j << "      \"ay_sign_changes_over_1\": " << s.ay_reversing << ",\n";
        j << "      \"by_ego_kmh\": [";
        bool first = true;
        for (const auto& kv : s.cases_by_ego) {
            j << (first ? "" : ", ") << "{\"ego_kmh\": " << format_double(kv.first) << ", \"cases\": " << kv.second
              << ", \"crashes\": " << s.crashes_by_ego.at(kv.first) << "}";
            first = false;
        }
        j << "],\n";
        j << "      \"median_impact_speed_rel\": " << json_number(quantile(s.impact_rel, 0.5)) << ",\n";
        j << "      \"switch_ttc\": {\"count\": " << s.switch_ttc.size()
          << ", \"median\": " << json_number(quantile(s.switch_ttc, 0.5))
          << ", \"mean\": " << json_number(mean_of(s.switch_ttc))
          << ", \"q1\": " << json_number(quantile(s.switch_ttc, 0.25))
          << ", \"q3\": " << json_number(quantile(s.switch_ttc, 0.75)) << "}\n";
        j << "    }" << ((m + 1U < request.models.size()) ? "," : "") << "\n";
    }
    j << "  },\n";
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
    j << "}\n";
    return j.str();
}

std::string report_text(const SweepRequest& request, const SweepResult& result, const SweepMeta& meta) {
    std::ostringstream o;
    const bool paper = is_paper_grid(meta);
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
      << ", lateral completion " << lat_completion_name(request.base) << ", transport "
      << meta.transport << "\n";
    if (!paper) {
        o << "(paper columns are shown for reference only: they belong to the full 75,600-case paper grid)\n";
    }
    std::vector<ModelStats> stats;
    for (std::size_t m = 0; m < request.models.size(); ++m) {
        stats.push_back(stats_for(request.cases, result.results[m]));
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
            const int ours = stats[m].crashes_by_ego[kv.first];
            const int theirs = (paper_k >= 0) ? kPaperCrashes[paper_index(request.models[m])][paper_k] : -1;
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
        const int theirs = kPaperTotals[paper_index(request.models[m])];
        std::snprintf(line, sizeof(line), " | %-6s %6d %6d %6s", "", stats[m].crashes, theirs,
                      fmt(static_cast<double>(stats[m].crashes) / theirs, 2).c_str());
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
        o << "  " << model_label(model) << ": " << fmt(quantile(stats[m].impact_rel, 0.5), 2);
        if (model == fsmh::Model::fsm_h) {
            o << " | paper " << fmt(kPaperMedianImpactFsmH, 1);
        } else if (model == fsmh::Model::fsm_lc) {
            o << " | paper " << fmt(kPaperMedianImpactFsmLc, 1);
        }
        o << "\n";
    }
    if (s_h) {
        const auto& t = s_h->switch_ttc;
        o << "\nFSM-H TTC at the brake-to-steer switch (gap/du, s; " << t.size() << " switches)\n";
        o << "  median " << fmt(quantile(t, 0.5), 2) << " | paper " << fmt(kPaperSwitchTtc[0], 2) << "\n";
        o << "  mean   " << fmt(mean_of(t), 2) << " | paper " << fmt(kPaperSwitchTtc[1], 2) << "\n";
        o << "  Q1     " << fmt(quantile(t, 0.25), 2) << " | paper " << fmt(kPaperSwitchTtc[2], 2) << "\n";
        o << "  Q3     " << fmt(quantile(t, 0.75), 2) << " | paper " << fmt(kPaperSwitchTtc[3], 2) << "\n";
    }
    return o.str();
}

bool write_file_atomic(const std::string& path, const std::string& text, std::string& error) {
    const std::string tmp = path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) {
            error = "cannot write '" + tmp + "'";
            return false;
        }
        f.write(text.data(), static_cast<std::streamsize>(text.size()));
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

}  // namespace fsmh_sim
