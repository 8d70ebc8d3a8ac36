// fsmh-sim — studies: settings, their validation and fingerprint, the results' byte form, and the run
// over a partition (see study.hpp; the files a study writes are study_writer.cpp's).
#include "fsmh_sim/study.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "fnv.hpp"
#include "fsmh_sim/large_pages.hpp"
#include "fsmh_sim/overrides.hpp"

namespace fsmh_sim {

namespace {

constexpr std::size_t kMaxAxisValues = 10000U;

bool parse_number(const std::string& text, double& out) {
    if (text.empty()) {
        return false;
    }
    char* end = nullptr;
    out = std::strtod(text.c_str(), &end);
    return end != nullptr && *end == '\0' && std::isfinite(out);
}

/// FROM + k STEP, rounded to 12 significant digits (what a person means by 0.3).
double round12(double v) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.12g", v);
    return std::strtod(buf, nullptr);
}

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (;;) {
        const std::size_t at = text.find(sep, start);
        parts.push_back(text.substr(start, (at == std::string::npos) ? std::string::npos : at - start));
        if (at == std::string::npos) {
            return parts;
        }
        start = at + 1;
    }
}

/// The study fingerprint's hash, with doubles by their bit pattern.
class Fnv : public Fnv64 {
public:
    void number(double v) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &v, sizeof(bits));
        integer(bits);
    }
};

// ---- the byte form of a CaseResult: every field, in this order, little-endian ----

class Encoder {
public:
    explicit Encoder(std::string& out) : out_(out) {}
    void operator()(bool v) { out_.push_back(v ? '\1' : '\0'); }
    void operator()(std::int32_t v) { put(static_cast<std::uint32_t>(v), 4U); }
    void operator()(std::uint16_t v) { put(v, 2U); }
    void operator()(double v) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &v, sizeof(bits));
        put(bits, 8U);
    }

private:
    void put(std::uint64_t v, unsigned n) {
        for (unsigned b = 0; b < n; ++b) {
            out_.push_back(static_cast<char>((v >> (8U * b)) & 0xFFU));
        }
    }
    std::string& out_;
};

class Decoder {
public:
    Decoder(const std::string& in, std::size_t at) : in_(in), at_(at) {}
    void operator()(bool& v) { v = get(1U) != 0U; }
    void operator()(std::int32_t& v) { v = static_cast<std::int32_t>(static_cast<std::uint32_t>(get(4U))); }
    void operator()(std::uint16_t& v) { v = static_cast<std::uint16_t>(get(2U)); }
    void operator()(double& v) {
        const std::uint64_t bits = get(8U);
        std::memcpy(&v, &bits, sizeof(v));
    }
    std::size_t at() const { return at_; }

private:
    std::uint64_t get(unsigned n) {
        std::uint64_t v = 0;
        for (unsigned b = 0; b < n; ++b) {
            v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in_[at_ + b])) << (8U * b);
        }
        at_ += n;
        return v;
    }
    const std::string& in_;
    std::size_t at_;
};

// Every field of CaseResult. A field added to CaseResult must be added here, or shards and MPI ranks
// would lose it: the size check below fails the build until it is.
static_assert(sizeof(CaseResult) == 160U, "CaseResult changed: add its new fields to visit_fields() (study.cpp)");
template <class R, class F>
void visit_fields(R& r, F& f) {
    f(r.ok);
    f(r.crash);
    f(r.crash_type);
    f(r.crash_step);
    f(r.crash_with);
    f(r.impact_speed_ego);
    f(r.impact_speed_rel);
    f(r.react_step);
    f(r.max_pfs);
    f(r.max_cfs);
    f(r.min_ttc);
    f(r.has_min_ttc);
    f(r.steered);
    f(r.cfs_lc_steered);
    f(r.pfs_only);
    f(r.switch_step);
    f(r.switch_ttc);
    f(r.min_brake_ax);
    f(r.ay_sign_changes_max);
    f(r.lat_drift);
    f(r.n_preroll);
    f(r.n_samples);
    f(r.faults_seen);
    f(r.first_control_step);
    f(r.end_step);
    f(r.large_ttc_step);
    f(r.initial_distance_m);
    f(r.other_crash);
    f(r.other_crash_step);
    f(r.jrc_pfs);
    f(r.jrc_cfs);
    f(r.speed_difference);
}

std::size_t record_size() {
    std::string one;
    Encoder e(one);
    CaseResult r;
    visit_fields(r, e);
    return one.size();
}

}  // namespace

bool parse_vary(const std::string& text, VaryAxis& axis, std::string& error) {
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 >= text.size()) {
        error = "--vary needs NAME=FROM:TO:STEP or NAME=V1,V2,..., not '" + text + "'";
        return false;
    }
    const std::string name = text.substr(0, eq);
    const std::string spec = text.substr(eq + 1);
    axis = VaryAxis{};
    if (is_sensor_key(name)) {
        axis.sensor = true;
        axis.name = name;
    } else {
        std::string err;
        if (!find_param_field(name, axis.field, err)) {
            error = "--vary " + err;
            return false;
        }
        axis.name = fsmh::param_fields()[axis.field].name;
    }
    if (spec.find(':') != std::string::npos) {
        const std::vector<std::string> parts = split(spec, ':');
        double from = 0.0;
        double to = 0.0;
        double step = 0.0;
        if (parts.size() != 3U || !parse_number(parts[0], from) || !parse_number(parts[1], to) ||
            !parse_number(parts[2], step)) {
            error = "--vary " + name + ": '" + spec + "' is not FROM:TO:STEP (three numbers)";
            return false;
        }
        if (!(step > 0.0) || to < from) {
            error = "--vary " + name + ": FROM:TO:STEP needs STEP > 0 and TO >= FROM, not '" + spec + "'";
            return false;
        }
        // A relative 1e-9 of the span: 0:1:0.1 has 11 values although 1/0.1 is 9.999999999999998.
        const double span = (to - from) / step;
        if (!(span < static_cast<double>(kMaxAxisValues))) {
            error = "--vary " + name + ": '" + spec + "' gives more than " + std::to_string(kMaxAxisValues) + " values";
            return false;
        }
        const auto last = static_cast<std::size_t>(std::floor(span * (1.0 + 1e-9) + 1e-9));
        for (std::size_t k = 0; k <= last; ++k) {
            axis.values.push_back(round12(from + static_cast<double>(k) * step));
        }
    } else {
        for (const std::string& item : split(spec, ',')) {
            double v = 0.0;
            if (!parse_number(item, v)) {
                error = "--vary " + name + ": '" + item + "' is not a number";
                return false;
            }
            for (const double seen : axis.values) {
                if (std::memcmp(&seen, &v, sizeof(double)) == 0) {
                    error = "--vary " + name + " lists " + item + " twice";
                    return false;
                }
            }
            axis.values.push_back(v);
        }
        if (axis.values.size() > kMaxAxisValues) {
            error = "--vary " + name + " lists more than " + std::to_string(kMaxAxisValues) + " values";
            return false;
        }
    }
    return true;
}

std::string axis_unit(const VaryAxis& axis) {
    if (axis.sensor) {
        return sensor_unit(axis.name);
    }
    const std::string& n = axis.name;
    auto ends = [&n](const char* suffix) {
        const std::size_t k = std::strlen(suffix);
        return n.size() > k && n.compare(n.size() - k, k, suffix) == 0;
    };
    if (ends("_mps3")) {
        return "m/s^3";
    }
    if (ends("_mps2")) {
        return "m/s^2";
    }
    if (ends("_mps")) {
        return "m/s";
    }
    if (ends("_s")) {
        return "s";
    }
    return ends("_m") ? "m" : "1";
}

const char* study_kind_name(StudyKind kind) { return (kind == StudyKind::sensitivity) ? "sensitivity" : "sweep"; }

std::size_t setting_count(const Study& study) {
    std::size_t n = 1U;
    for (const VaryAxis& a : study.axes) {
        if (a.values.empty()) {
            return 0U;
        }
        if (n > kMaxSettings) {
            return n;  // beyond the limit (check_study says so); stop before the product can overflow
        }
        n *= a.values.size();
    }
    return n;
}

std::vector<double> setting_values(const Study& study, std::size_t s) {
    std::vector<double> values(study.axes.size(), 0.0);
    std::size_t rest = s;
    for (std::size_t k = study.axes.size(); k-- > 0U;) {
        const std::size_t n = study.axes[k].values.size();
        values[k] = study.axes[k].values[rest % n];
        rest /= n;
    }
    return values;
}

namespace {

/// The request of setting s; `error` names a sensor value out of its limits. The request is a copy
/// of the study's, whose case list it shares (case_list.hpp: no megabytes copied per setting).
bool build_setting(const Study& study, std::size_t s, SweepRequest& out, std::string& error) {
    out = study.request;
    const std::vector<double> values = setting_values(study, s);
    for (std::size_t k = 0; k < study.axes.size(); ++k) {
        const VaryAxis& a = study.axes[k];
        if (a.sensor) {
            if (!set_sensor_value(out.sensor, a.name, values[k], error)) {
                return false;
            }
        } else if (!out.base.overrides.set(a.field, values[k])) {
            error = "more than " + std::to_string(ParamOverrides::kCapacity) + " parameters varied";
            return false;
        }
    }
    out.fast = study.request.fast && !out.sensor.active();
    return true;
}

std::string setting_label(const Study& study, std::size_t s) {
    const std::vector<double> values = setting_values(study, s);
    std::string label;
    for (std::size_t k = 0; k < study.axes.size(); ++k) {
        label += (k ? ", " : "") + study.axes[k].name + "=" + format_double(values[k]);
    }
    return label;
}

}  // namespace

SweepRequest setting_request(const Study& study, std::size_t s) {
    SweepRequest out;
    std::string ignored;
    (void)build_setting(study, s, out, ignored);
    return out;
}

std::string check_study(const Study& study) {
    if (study.axes.size() > kMaxAxes) {
        return "a study varies at most " + std::to_string(kMaxAxes) + " quantities";
    }
    for (std::size_t a = 0; a < study.axes.size(); ++a) {
        for (std::size_t b = 0; b < a; ++b) {
            if (study.axes[a].name == study.axes[b].name) {
                return "--vary names " + study.axes[a].name + " twice";
            }
        }
    }
    std::size_t n = 1U;
    for (const VaryAxis& a : study.axes) {
        n *= a.values.size();
        if (n > kMaxSettings) {
            return "the study has more than " + std::to_string(kMaxSettings) + " settings: vary fewer values";
        }
    }
    const std::size_t settings = setting_count(study);
    for (std::size_t s = 0; s < settings; ++s) {
        SweepRequest req;
        std::string error;
        const std::string where = study.axes.empty()
                                      ? std::string()
                                      : "setting " + std::to_string(s) + " (" + setting_label(study, s) + "): ";
        if (!build_setting(study, s, req, error)) {
            return where + error;
        }
        const std::string bad = check_params(req.base, req.models.data(), req.models.size());
        if (!bad.empty()) {
            return where + bad;
        }
    }
    return "";
}

const char* study_path(const Study& study, std::size_t s) {
    SweepRequest req;
    std::string ignored;
    (void)build_setting(study, s, req, ignored);
    return req.fast ? "fast" : "tick by tick";
}

std::uint64_t study_fingerprint(const Study& study) {
    Fnv f;
    const SweepRequest& r = study.request;
    const SimConfig& c = r.base;
    f.text(study_kind_name(study.kind));
    f.integer(static_cast<std::uint64_t>(c.scenario));
    f.integer(static_cast<std::uint64_t>(c.param_set));
    f.integer(static_cast<std::uint64_t>(c.rate_hz));
    f.integer(static_cast<std::uint64_t>(c.lat_actuation));
    f.number(c.sensor_range_m);
    f.integer(c.lat_completion_latched);
    f.integer(c.fast_forward ? 1U : 0U);
    f.text(describe_overrides(c.overrides));
    f.integer(r.fast ? 1U : 0U);
    for (const fsmh::Model m : r.models) {
        f.integer(static_cast<std::uint64_t>(m));
    }
    f.text(sensor_json(r.sensor));
    for (const VaryAxis& a : study.axes) {
        f.text(a.name);
        for (const double v : a.values) {
            f.number(v);
        }
    }
    f.integer(study.setting_cases ? 1U : 0U);
    f.text(study.meta.grid);
    f.integer(study.meta.has_seed ? study.meta.seed : ~0ULL);
    f.integer(static_cast<std::uint64_t>(study.meta.every));
    f.text(study.meta.transport);
    f.integer(r.cases.size());
    for (const CaseSpec& cs : r.cases) {
        f.integer(case_key(c.scenario, cs));
    }
    return f.value();
}

std::string encode_results(const SweepRequest& request, const SweepResult& result, Partition partition) {
    const std::size_t n_cases = request.cases.size();
    const std::size_t total = n_cases * request.models.size();
    const std::size_t jobs = partition_jobs(total, partition);
    std::string out;
    out.reserve(jobs * record_size());
    Encoder e(out);
    for (std::size_t k = 0; k < jobs; ++k) {
        const std::size_t job = partition.index + k * partition.count;
        CaseResult r = result.results[job / n_cases][job % n_cases];
        visit_fields(r, e);
    }
    return out;
}

bool decode_results(const std::string& bytes, const SweepRequest& request, Partition partition,
                    SweepResult& result, std::string& error) {
    const std::size_t n_cases = request.cases.size();
    const std::size_t total = n_cases * request.models.size();
    const std::size_t jobs = partition_jobs(total, partition);
    const std::size_t size = record_size();
    if (bytes.size() != jobs * size) {
        error = "holds " + std::to_string(bytes.size()) + " bytes of results for partition " +
                std::to_string(partition.index + 1U) + " of " + std::to_string(partition.count) + ", expected " +
                std::to_string(jobs * size) + " (" + std::to_string(jobs) + " case-runs)";
        return false;
    }
    if (result.results.size() != request.models.size()) {
        result.results.assign(request.models.size(), CaseResults(n_cases));
    }
    Decoder d(bytes, 0U);
    for (std::size_t k = 0; k < jobs; ++k) {
        const std::size_t job = partition.index + k * partition.count;
        visit_fields(result.results[job / n_cases][job % n_cases], d);
    }
    return true;
}

bool run_study(const Study& study, ResultExchange& exchange, StudyWriter* writer,
               const std::function<void(std::size_t)>& progress, StudyRun& run, std::string& error) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t settings = setting_count(study);
    run = StudyRun{};
    for (std::size_t s = 0; s < settings; ++s) {
        SweepRequest req = setting_request(study, s);
        req.partition = exchange.partition();
        // A sweep in one process writes cases.csv while it runs (StudyWriter::rows_observer says where).
        RowsObserver* const rows = (writer != nullptr) ? writer->rows_observer(req) : nullptr;
        SweepResult result = run_sweep(req, rows);
        if (!result.error.empty()) {
            error = result.error;
            return false;
        }
        run.case_runs += partition_jobs(req.cases.size() * req.models.size(), req.partition);
        if (!exchange.exchange(s, req, result, error)) {
            return false;
        }
        if (writer != nullptr && !writer->add(s, std::move(req), std::move(result), error)) {
            return false;
        }
        if (progress) {
            progress(s);
        }
    }
    run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return true;
}

std::string study_json_lines(const SweepRequest& request) {
    std::string out;
    if (!request.base.overrides.empty()) {
        std::string fields;
        const auto& table = fsmh::param_fields();
        for (std::size_t k = 0; k < request.base.overrides.count; ++k) {
            const ParamOverrides::Entry& e = request.base.overrides.entries[k];
            fields += (k ? ", \"" : "\"") + std::string(table[e.field].name) + "\": " + format_double(e.value);
        }
        out += "  \"overrides\": {" + fields + "},\n";
    }
    if (request.sensor.active()) {
        out += "  \"sensor\": " + sensor_json(request.sensor) + ",\n";
        out += "  \"path\": \"tick by tick\",\n";
    }
    return out;
}

std::string study_report_lines(const SweepRequest& request) {
    std::string out;
    if (!request.base.overrides.empty()) {
        out += "parameters set on top of the parameter set: " + describe_overrides(request.base.overrides) + "\n";
    }
    if (request.sensor.active()) {
        out += "sensor: " + sensor_text(request.sensor) +
               " (every case run tick by tick: the fast path's early ends assume true perception)\n";
    }
    return out;
}

}  // namespace fsmh_sim
