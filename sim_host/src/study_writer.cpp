// fsmh-sim — the files of a study (see study.hpp StudyWriter): a sweep's cases.csv, summary.json and
// report.txt; a sensitivity study's sensitivity.csv, summary.json, report.txt and, on request, each
// setting's cases.csv and summary.json.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <utility>

#include "fsmh_sim/study.hpp"

namespace fsmh_sim {

namespace {

std::string number_or_blank(double v) { return std::isfinite(v) ? format_double(v) : std::string(); }
std::string number_or_null(double v) { return std::isfinite(v) ? format_double(v) : std::string("null"); }

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (const char ch : s) {
        if (ch == '"' || ch == '\\') {
            out.push_back('\\');
        }
        out.push_back(ch);
    }
    return out + "\"";
}

/// The directory name of setting s: zero-padded to the width of the last setting's number (at least 3).
std::string setting_dir_name(std::size_t s, std::size_t settings) {
    const std::size_t width = std::max<std::size_t>(3U, std::to_string(settings > 0U ? settings - 1U : 0U).size());
    std::string name = std::to_string(s);
    return std::string(width - std::min(width, name.size()), '0') + name;
}

bool make_one_dir(const std::string& path, std::string& error) {
    if (::mkdir(path.c_str(), 0755) != 0) {
        error = "cannot create directory '" + path + "': " + std::strerror(errno);
        return false;
    }
    return true;
}

/// The sensitivity figures of one model in one setting (sensitivity.csv's columns).
struct SettingFigures {
    int cases = 0;
    int crashes = 0;
    double crash_rate = 0.0;
    int steered = 0;
    int braking_only = 0;
    double median_impact = 0.0;
    double median_switch_ttc = 0.0;
};

SettingFigures figures_of(const ModelStats& st) {
    SettingFigures f;
    f.cases = st.cases;
    f.crashes = st.crashes;
    f.crash_rate = (st.cases > 0) ? static_cast<double>(st.crashes) / static_cast<double>(st.cases) : std::nan("");
    f.steered = st.steered;
    f.braking_only = st.pfs_only;
    f.median_impact = quantile_sorted(st.impact_rel_sorted, 0.5);
    f.median_switch_ttc = quantile_sorted(st.switch_ttc_sorted, 0.5);
    return f;
}

/// The report table's column of an axis: its name or 12 characters, whichever is wider.
int column_width(const VaryAxis& axis) { return static_cast<int>(std::max<std::size_t>(12U, axis.name.size())); }

std::string run_description(const Study& study) {
    const SweepRequest& r = study.request;
    std::ostringstream o;
    o << "scenario " << scenario_name(r.base.scenario) << ", grid " << study.meta.grid;
    if (study.meta.has_seed) {
        o << " (seed " << study.meta.seed << ")";
    }
    if (study.meta.every > 1) {
        o << ", every " << study.meta.every << "th case";
    }
    o << ", " << r.cases.size() << " cases, param set " << param_set_name(r.base.param_set) << ", dt "
      << format_double(1.0 / static_cast<double>(r.base.rate_hz)) << " s, lateral actuation "
      << ((r.base.lat_actuation == LatActuation::limited) ? "limited" : "unlimited") << ", lateral completion "
      << lat_completion_name(r.base);
    return o.str();
}

}  // namespace

StudyWriter::StudyWriter(const Study& study, std::string out_dir) : study_(study), out_dir_(std::move(out_dir)) {}

StudyWriter::~StudyWriter() {
    if (!staging_.empty()) {
        std::error_code ignored;
        std::filesystem::remove_all(staging_, ignored);
    }
}

RowsObserver* StudyWriter::rows_observer(const SweepRequest& request) {
    // Only where run_sweep() reports (the fast path over the whole job list): elsewhere finish()
    // writes the file whole, formatted on the sweep's threads.
    if ((study_.kind != StudyKind::sweep) || !request.fast || (request.partition.count > 1U)) {
        return nullptr;
    }
    cases_stream_ = std::make_unique<CasesCsvStream>(out_dir_ + "/cases.csv", request);
    std::string ignored;  // finish() falls back to writing the file whole, which says what is wrong
    if (!cases_stream_->open(ignored)) {
        cases_stream_.reset();
    }
    stats_stream_ = std::make_unique<StatsStream>(request);
    return this;
}

void StudyWriter::rows_done(const SweepResult& partial, std::size_t jobs_done) {
    if (cases_stream_) {
        cases_stream_->rows_done(partial, jobs_done);
    }
    stats_stream_->rows_done(partial, jobs_done);
}

bool StudyWriter::add(std::size_t s, SweepRequest request, SweepResult result, std::string& error) {
    if (study_.kind == StudyKind::sweep) {
        // Taken over, not copied, when the caller hands them on (run_study): a paper-grid sweep's
        // cases and results are megabytes, and fresh pages are expensive.
        sweep_request_ = std::move(request);
        sweep_result_ = std::move(result);
        return true;
    }
    const std::size_t settings = setting_count(study_);
    const std::vector<double> values = setting_values(study_, s);
    std::string values_csv;
    std::string values_json;
    std::string values_text;
    for (std::size_t k = 0; k < values.size(); ++k) {
        values_csv += "," + format_double(values[k]);
        values_json += (k ? ", " : "") + json_string(study_.axes[k].name) + ": " + format_double(values[k]);
        char cell[64];
        std::snprintf(cell, sizeof(cell), " %-*s", column_width(study_.axes[k]), format_double(values[k]).c_str());
        values_text += cell;
    }
    std::string models_json;
    char line[256];
    std::snprintf(line, sizeof(line), "%7zu", s);
    std::string row = line + values_text;
    // The models' statistics once, for this setting's figures and (setting_cases) its summary.json.
    const std::vector<ModelStats> stats = sweep_stats(request, result, request.threads);
    for (std::size_t m = 0; m < request.models.size(); ++m) {
        const char* model = fsmh::model_name(request.models[m]);
        const SettingFigures f = figures_of(stats[m]);
        csv_ += std::to_string(s) + values_csv + "," + model + "," + std::to_string(f.cases) + "," +
                std::to_string(f.crashes) + "," + number_or_blank(f.crash_rate) + "," + std::to_string(f.steered) + "," +
                std::to_string(f.braking_only) + "," + number_or_blank(f.median_impact) + "," +
                number_or_blank(f.median_switch_ttc) + "\n";
        models_json += std::string(m ? ", " : "") + "\"" + model + "\": {\"cases\": " + std::to_string(f.cases) +
                       ", \"crashes\": " + std::to_string(f.crashes) +
                       ", \"crash_rate\": " + number_or_null(f.crash_rate) +
                       ", \"steered\": " + std::to_string(f.steered) +
                       ", \"braking_only\": " + std::to_string(f.braking_only) +
                       ", \"median_impact_speed_rel\": " + number_or_null(f.median_impact) +
                       ", \"median_switch_ttc\": " + number_or_null(f.median_switch_ttc) + "}";
        std::snprintf(line, sizeof(line), " | %7d %6.2f %%", f.crashes, 100.0 * f.crash_rate);
        row += line;
    }
    table_rows_.push_back(row);
    json_settings_ += std::string(s ? ",\n" : "") + "    {\"setting\": " + std::to_string(s) + ", \"values\": {" +
                      values_json + "}, \"path\": \"" + (request.fast ? "fast" : "tick by tick") +
                      "\", \"models\": {" + models_json + "}}";
    if (study_.setting_cases) {
        if (staging_.empty()) {
            const std::string staging = out_dir_ + "/.settings.tmp." + std::to_string(static_cast<long>(::getpid()));
            std::error_code ignored;
            std::filesystem::remove_all(staging, ignored);
            if (!make_one_dir(staging, error)) {
                return false;
            }
            staging_ = staging;
        }
        const std::string dir = staging_ + "/" + setting_dir_name(s, settings);
        if (!make_one_dir(dir, error) ||
            !write_cases_csv_atomic(dir + "/cases.csv", request, result, request.threads, error) ||
            !write_file_atomic(dir + "/summary.json", summary_json(request, result, study_.meta, stats), error)) {
            return false;
        }
    }
    return true;
}

bool StudyWriter::finish(std::string& error) {
    if (study_.kind == StudyKind::sweep) {
        // The models' statistics once, for the report and summary.json.
        const std::vector<ModelStats> stats = stats_stream_ ? stats_stream_->take(sweep_request_, sweep_result_)
                                                            : sweep_stats(sweep_request_, sweep_result_,
                                                                          sweep_request_.threads);
        report_ = report_text(sweep_request_, sweep_result_, study_.meta, stats);
        const bool cases_written = cases_stream_ ? cases_stream_->finish(sweep_result_, error)
                                                 : write_cases_csv_atomic(out_dir_ + "/cases.csv", sweep_request_,
                                                                          sweep_result_, sweep_request_.threads, error);
        return cases_written &&
               write_file_atomic(out_dir_ + "/summary.json",
                                 summary_json(sweep_request_, sweep_result_, study_.meta, stats), error) &&
               write_file_atomic(out_dir_ + "/report.txt", report_, error);
    }
    const Study& st = study_;
    const SweepRequest& r = st.request;
    const std::size_t settings = setting_count(st);
    // sensitivity.csv
    std::string csv = "setting";
    for (const VaryAxis& a : st.axes) {
        csv += "," + a.name;
    }
    csv += ",model,cases,crashes,crash_rate,steered,braking_only,median_impact_speed_rel,median_switch_ttc\n" + csv_;
    // report.txt: the table of crashes per setting
    std::ostringstream o;
    o << "fsmh-sim sensitivity: " << run_description(st) << "\n";
    o << "sensor: " << (r.sensor.active() ? sensor_text(r.sensor) : std::string("ideal")) << "\n";
    for (const VaryAxis& a : st.axes) {
        o << "varied: " << a.name << " (" << axis_unit(a) << "), " << a.values.size() << " values from "
          << format_double(a.values.front()) << " to " << format_double(a.values.back()) << "\n";
    }
    o << settings << " settings x " << r.models.size() << " models x " << r.cases.size()
      << " cases = " << settings * r.models.size() * r.cases.size() << " case-runs\n";
    o << "\nCrashes per setting (count and rate per model)\nsetting";
    char cell[64];
    for (const VaryAxis& a : st.axes) {
        std::snprintf(cell, sizeof(cell), " %-*s", column_width(a), a.name.c_str());
        o << cell;
    }
    for (const fsmh::Model m : r.models) {
        std::snprintf(cell, sizeof(cell), " | %-16s", model_label(m));  // the rows' " | %7d %6.2f %%"
        o << cell;
    }
    o << "\n";
    for (const std::string& row : table_rows_) {
        o << row << "\n";
    }
    report_ = o.str();
    // summary.json
    std::ostringstream j;
    j << "{\n";
    j << "  \"study\": \"sensitivity\",\n";
    j << "  \"scenario\": \"" << scenario_name(r.base.scenario) << "\",\n";
    j << "  \"grid\": " << json_string(st.meta.grid) << ",\n";
    if (st.meta.has_seed) {
        j << "  \"seed\": " << st.meta.seed << ",\n";
    }
    j << "  \"every\": " << st.meta.every << ",\n";
    j << "  \"cases\": " << r.cases.size() << ",\n";
    j << "  \"param_set\": \"" << param_set_name(r.base.param_set) << "\",\n";
    j << "  \"dt_s\": " << format_double(1.0 / static_cast<double>(r.base.rate_hz)) << ",\n";
    j << "  \"rate_hz\": " << r.base.rate_hz << ",\n";
    j << "  \"lat_actuation\": \"" << ((r.base.lat_actuation == LatActuation::limited) ? "limited" : "unlimited")
      << "\",\n";
    j << "  \"lat_completion\": \"" << lat_completion_name(r.base) << "\",\n";
    j << "  \"transport\": \"" << st.meta.transport << "\",\n";
    j << "  \"sensor\": " << sensor_json(r.sensor) << ",\n";
    j << "  \"varied\": [";
    for (std::size_t k = 0; k < st.axes.size(); ++k) {
        const VaryAxis& a = st.axes[k];
        j << (k ? ", " : "") << "{\"name\": " << json_string(a.name) << ", \"kind\": \""
          << (a.sensor ? "sensor" : "parameter") << "\", \"unit\": " << json_string(axis_unit(a)) << ", \"values\": [";
        for (std::size_t v = 0; v < a.values.size(); ++v) {
            j << (v ? ", " : "") << format_double(a.values[v]);
        }
        j << "]}";
    }
    j << "],\n";
    j << "  \"models\": [";
    for (std::size_t m = 0; m < r.models.size(); ++m) {
        j << (m ? ", " : "") << "\"" << fsmh::model_name(r.models[m]) << "\"";
    }
    j << "],\n";
    j << "  \"settings\": " << settings << ",\n";
    j << "  \"setting_cases\": " << (st.setting_cases ? "true" : "false") << ",\n";
    j << "  \"definitions\": {\"crash_rate\": \"crashes / cases\", \"steered\": \"cases with an evasive tick\", "
         "\"braking_only\": \"reacted, never steered, no crash\", "
         "\"median_impact_speed_rel\": \"median relative speed at the first overlap of the crashes\", "
         "\"median_switch_ttc\": \"median bumper gap / du at the first evasive tick\", "
         "\"quantiles\": \"linear interpolation\", \"path\": \"fast: the sweep's fast path with its early ends; "
         "tick by tick: every tick of every case (a sensor is active)\"},\n";
    j << "  \"results\": [\n" << json_settings_ << "\n  ]\n";
    j << "}\n";
    // The settings' directory first (renamed into place whole), summary.json last.
    if (!staging_.empty()) {
        const std::string final_dir = out_dir_ + "/settings";
        const std::string old_dir = out_dir_ + "/.settings.old." + std::to_string(static_cast<long>(::getpid()));
        std::error_code ec;
        const bool had_old = std::filesystem::exists(final_dir, ec);
        if (had_old && std::rename(final_dir.c_str(), old_dir.c_str()) != 0) {
            error = "cannot move the old '" + final_dir + "' away: " + std::strerror(errno);
            return false;
        }
        if (std::rename(staging_.c_str(), final_dir.c_str()) != 0) {
            error = "cannot rename '" + staging_ + "' to '" + final_dir + "': " + std::strerror(errno);
            return false;
        }
        staging_.clear();
        if (had_old) {
            std::filesystem::remove_all(old_dir, ec);
        }
    }
    return write_file_atomic(out_dir_ + "/sensitivity.csv", csv, error) &&
           write_file_atomic(out_dir_ + "/report.txt", report_, error) &&
           write_file_atomic(out_dir_ + "/summary.json", j.str(), error);
}

}  // namespace fsmh_sim
