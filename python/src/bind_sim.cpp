// fsmh Python module — the simulator: sweeps over case columns, the named grids, one case's trace.
//
// Column names and order come from the simulator's own writers: the header line of
// fsmh_sim::cases_csv() (cases.csv) and of fsmh_sim::trace_csv() (trace.csv), so the arrays have
// exactly the files' columns; each column's values are the CaseResult / TraceRow fields those
// writers print (a blank cell is NaN here). A column the writers gain and this file does not
// know is an error at the first sweep, not a silent omission.
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "bindings.hpp"
#include "fsmh_sim/grids.hpp"
#include "fsmh_sim/outputs.hpp"
#include "fsmh_sim/scenario.hpp"
#include "fsmh_sim/sweep.hpp"
#include "fsmh_sim/trace.hpp"

namespace fsmh_py {

namespace {

using fsmh_sim::CaseResult;
using fsmh_sim::CaseSpec;
using fsmh_sim::ScenarioKind;

std::vector<std::string> header_of(const std::string& csv) {
    std::vector<std::string> names;
    std::string cell;
    for (const char ch : csv) {
        if (ch == ',' || ch == '\n') {
            names.push_back(cell);
            cell.clear();
            if (ch == '\n') {
                break;
            }
        } else {
            cell.push_back(ch);
        }
    }
    return names;
}

/// The simulator's scenario names in its order ("cut-in", "cut-out", "car-following", ...): taken
/// from sim_host, so that a scenario added there is known here without an edit.
std::vector<std::string> scenario_names() {
    std::vector<std::string> names;
    for (std::uint8_t k = 0; k < fsmh_sim::kScenarioCount; ++k) {
        names.emplace_back(fsmh_sim::scenario_name(static_cast<ScenarioKind>(k)));
    }
    return names;
}

ScenarioKind scenario_or_raise(const std::string& name, const char* who) {
    ScenarioKind kind{};
    if (!fsmh_sim::parse_scenario(name, kind)) {
        std::string known;
        for (const std::string& n : scenario_names()) {
            known += (known.empty() ? "" : ", ") + n;
        }
        throw py::value_error(std::string(who) + ": unknown scenario '" + name + "' (" + known + ")");
    }
    return kind;
}

/// The simulation options shared by sweep() and case(), checked as fsmh-sim checks its options.
fsmh_sim::SimConfig config_or_raise(const std::string& scenario, const std::string& param_set, double dt_s,
                                    const py::object& lat_actuation, const std::string& lat_completion,
                                    const char* who) {
    fsmh_sim::SimConfig config;
    config.scenario = scenario_or_raise(scenario, who);
    const std::string w(who);
    const double rate = 1.0 / dt_s;
    const double rounded = std::round(rate);
    if (!(dt_s > 0.0) || !std::isfinite(rate) || rounded < 1.0 || rounded > 1000.0 ||
        std::fabs(rate - rounded) > 1e-9 * rounded) {
        throw py::value_error(w + ": dt must be 1/N seconds for a whole rate N in 1..1000 (e.g. 0.1 or 0.01), not " +
                              fsmh_sim::format_double(dt_s));
    }
    config.rate_hz = static_cast<std::int32_t>(rounded);
    if (param_set == "paper") {
        config.param_set = fsmh_sim::ParamSet::paper;
    } else if (param_set == "jrc") {
        config.param_set = fsmh_sim::ParamSet::jrc;
    } else {
        throw py::value_error(w + ": param_set must be 'paper' or 'jrc', not '" + param_set + "'");
    }
    if (lat_actuation.is_none()) {
        config.lat_actuation = (config.param_set == fsmh_sim::ParamSet::paper) ? fsmh_sim::LatActuation::unlimited
                                                                                : fsmh_sim::LatActuation::limited;
    } else {
        const std::string a = py::str(lat_actuation);
        if (a == "limited") {
            config.lat_actuation = fsmh_sim::LatActuation::limited;
        } else if (a == "unlimited") {
            config.lat_actuation = fsmh_sim::LatActuation::unlimited;
        } else {
            throw py::value_error(w + ": lat_actuation must be 'limited', 'unlimited' or None, not '" + a + "'");
        }
    }
    if (lat_completion == "latched") {
        config.lat_completion_latched = 1U;
    } else if (lat_completion == "reevaluated") {
        config.lat_completion_latched = 0U;
    } else {
        throw py::value_error(w + ": lat_completion must be 'latched' or 'reevaluated', not '" + lat_completion + "'");
    }
    return config;
}

/// The scenario's cases from columns of float64 arrays (the Python layer converts them): every
/// required column present and all of one length, every value a finite number, every case one
/// the scenario can run. Raises before anything runs.
std::vector<CaseSpec> cases_or_raise(ScenarioKind scenario, const py::dict& columns, const char* who) {
    const fsmh_sim::ScenarioRules& rules = fsmh_sim::scenario_rules(scenario);
    const std::string w(who);
    std::string names;
    for (const fsmh_sim::CaseColumn& c : rules.columns()) {
        names += (names.empty() ? "" : ", ") + std::string(c.name);
    }
    py::ssize_t n = -1;
    std::vector<CaseSpec> cases;
    auto read = [&](const fsmh_sim::CaseColumn& c, bool optional) {
        if (!columns.contains(c.name)) {
            if (optional) {
                return;
            }
            throw py::value_error(w + ": the cases have no column '" + c.name + "' (" +
                                  fsmh_sim::scenario_name(scenario) + " needs " + names + ")");
        }
        const auto a = columns[c.name].cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
        if (a.ndim() != 1) {
            throw py::value_error(w + ": column '" + c.name + "' must be one-dimensional");
        }
        if (n < 0) {
            n = a.shape(0);
            cases.assign(static_cast<std::size_t>(n), CaseSpec{});
        } else if (a.shape(0) != n) {
            throw py::value_error(w + ": column '" + c.name + "' has " + std::to_string(a.shape(0)) + " rows, not " +
                                  std::to_string(n) + " like the others");
        }
        const double* v = a.data();
        for (py::ssize_t k = 0; k < n; ++k) {
            // An optional column's NaN means "not given" (the scenario derives it), as a blank cell does.
            if (!std::isfinite(v[k]) && !(optional && std::isnan(v[k]))) {
                throw py::value_error(w + ": column '" + c.name + "' row " + std::to_string(k) + " is " +
                                      fsmh_sim::format_double(v[k]) + ": every case value must be a finite number");
            }
            cases[static_cast<std::size_t>(k)].*(c.field) = v[k];
        }
    };
    for (const fsmh_sim::CaseColumn& c : rules.columns()) {
        read(c, false);
    }
    for (const fsmh_sim::CaseColumn& c : rules.optional_columns()) {
        read(c, true);
    }
    for (std::size_t k = 0; k < cases.size(); ++k) {
        const std::string bad = rules.check_case(cases[k]);
        if (!bad.empty()) {
            throw py::value_error(w + ": row " + std::to_string(k) + ": " + bad);
        }
    }
    return cases;
}

std::vector<fsmh::Model> models_or_raise(const std::vector<std::string>& names, const char* who) {
    if (names.empty()) {
        throw py::value_error(std::string(who) + ": models is empty");
    }
    std::vector<fsmh::Model> models;
    for (const std::string& name : names) {
        const fsmh::Model m = parse_model(name, who);
        for (fsmh::Model seen : models) {
            if (seen == m) {
                throw py::value_error(std::string(who) + ": models names '" + name + "' twice");
            }
        }
        models.push_back(m);
    }
    return models;
}

// ---- column arrays ---------------------------------------------------------------------------

/// A numpy unicode array of the strings (dtype '<U<longest>').
py::array str_column(const std::vector<std::string>& values) {
    std::size_t width = 1U;
    for (const std::string& s : values) {
        width = std::max(width, s.size());
    }
    py::array out(py::dtype("<U" + std::to_string(width)),
                  std::vector<py::ssize_t>{static_cast<py::ssize_t>(values.size())});
    auto* p = static_cast<std::uint32_t*>(out.mutable_data());
    std::memset(p, 0, values.size() * width * sizeof(std::uint32_t));
    for (std::size_t k = 0; k < values.size(); ++k) {
        for (std::size_t j = 0; j < values[k].size(); ++j) {
            p[k * width + j] = static_cast<unsigned char>(values[k][j]);  // names are ASCII
        }
    }
    return out;
}

template <typename T>
py::array_t<T> filled(std::size_t n, const std::function<T(std::size_t)>& value) {
    py::array_t<T> out(static_cast<py::ssize_t>(n));
    T* p = out.mutable_data();
    for (std::size_t k = 0; k < n; ++k) {
        p[k] = value(k);
    }
    return out;
}

constexpr double kBlank = std::numeric_limits<double>::quiet_NaN();

bool is_lateral(fsmh::Model m) { return m == fsmh::Model::fsm_lc || m == fsmh::Model::fsm_h; }

/// The sweep's results as cases.csv's columns: row r is model r / n_cases, case r % n_cases.
py::dict result_columns(const fsmh_sim::SweepRequest& req, const fsmh_sim::SweepResult& res) {
    const fsmh_sim::ScenarioRules& rules = fsmh_sim::scenario_rules(req.base.scenario);
    const std::size_t nc = req.cases.size();
    const std::size_t rows = nc * req.models.size();
    fsmh_sim::SweepRequest empty;
    empty.base = req.base;
    const std::vector<std::string> header = header_of(fsmh_sim::cases_csv(empty, fsmh_sim::SweepResult{}));
    auto r_of = [&](std::size_t r) -> const CaseResult& { return res.results[r / nc][r % nc]; };
    auto model_of = [&](std::size_t r) { return req.models[r / nc]; };
    auto spec_of = [&](std::size_t r) -> const CaseSpec& { return req.cases[r % nc]; };
    using F = std::function<double(std::size_t)>;
    using I = std::function<std::int64_t(std::size_t)>;
    using B = std::function<bool(std::size_t)>;
    py::dict out;
    for (const std::string& name : header) {
        const fsmh_sim::CaseColumn* case_column = nullptr;
        for (const fsmh_sim::CaseColumn& c : rules.columns()) {
            case_column = (name == c.name) ? &c : case_column;
        }
        py::object col;
        if (case_column != nullptr) {
            col = filled<double>(rows, F([&](std::size_t r) { return spec_of(r).*(case_column->field); }));
        } else if (name == "model") {
            std::vector<std::string> v(rows);
            for (std::size_t r = 0; r < rows; ++r) {
                v[r] = fsmh::model_name(model_of(r));
            }
            col = str_column(v);
        } else if (name == "crash_with") {
            std::vector<std::string> v(rows);
            for (std::size_t r = 0; r < rows; ++r) {
                v[r] = (r_of(r).crash_with >= 0) ? rules.vehicle_name(r_of(r).crash_with) : "";
            }
            col = str_column(v);
        } else if (name == "crash") {
            col = filled<bool>(rows, B([&](std::size_t r) { return r_of(r).crash; }));
        } else if (name == "crash_front") {
            col = filled<bool>(rows, B([&](std::size_t r) { return r_of(r).other_crash; }));
        } else if (name == "crash_type") {
            col = filled<std::int64_t>(rows, I([&](std::size_t r) { return r_of(r).crash_type; }));
        } else if (name == "crash_step") {
            col = filled<std::int64_t>(rows, I([&](std::size_t r) { return r_of(r).crash_step; }));
        } else if (name == "react_step") {
            col = filled<std::int64_t>(rows, I([&](std::size_t r) { return r_of(r).react_step; }));
        } else if (name == "crash_front_step") {
            col = filled<std::int64_t>(rows, I([&](std::size_t r) { return r_of(r).other_crash_step; }));
        } else if (name == "first_control_step") {
            col = filled<std::int64_t>(rows, I([&](std::size_t r) { return r_of(r).first_control_step; }));
        } else if (name == "end_step") {
            col = filled<std::int64_t>(rows, I([&](std::size_t r) { return r_of(r).end_step; }));
        } else if (name == "case_id") {
            col = filled<std::int64_t>(rows, I([&](std::size_t r) { return static_cast<std::int64_t>(r % nc); }));
        } else if (name == "impact_speed_ego") {
            col = filled<double>(rows, F([&](std::size_t r) { return r_of(r).crash ? r_of(r).impact_speed_ego : kBlank; }));
        } else if (name == "impact_speed_rel") {
            col = filled<double>(rows, F([&](std::size_t r) { return r_of(r).crash ? r_of(r).impact_speed_rel : kBlank; }));
        } else if (name == "max_pfs") {
            col = filled<double>(rows, F([&](std::size_t r) { return r_of(r).max_pfs; }));
        } else if (name == "max_cfs") {
            col = filled<double>(rows, F([&](std::size_t r) { return r_of(r).max_cfs; }));
        } else if (name == "min_ttc") {
            col = filled<double>(rows, F([&](std::size_t r) { return r_of(r).has_min_ttc ? r_of(r).min_ttc : kBlank; }));
        } else if (name == "steered" || name == "pfs_only" || name == "cfs_lc_steered") {
            // blank for the models without a lateral reaction; 1.0 / 0.0 for True / False
            bool CaseResult::*flag = (name == "steered")    ? &CaseResult::steered
                                     : (name == "pfs_only") ? &CaseResult::pfs_only
                                                            : &CaseResult::cfs_lc_steered;
            col = filled<double>(rows, F([&, flag](std::size_t r) {
                                     return is_lateral(model_of(r)) ? (r_of(r).*flag ? 1.0 : 0.0) : kBlank;
                                 }));
        } else if (name == "switch_step") {
            col = filled<double>(rows, F([&](std::size_t r) {
                                     const CaseResult& x = r_of(r);
                                     return (is_lateral(model_of(r)) && x.switch_step >= 0)
                                                ? static_cast<double>(x.switch_step)
                                                : kBlank;
                                 }));
        } else if (name == "switch_ttc") {
            col = filled<double>(rows, F([&](std::size_t r) {
                                     const CaseResult& x = r_of(r);
                                     return (is_lateral(model_of(r)) && x.switch_step >= 0 && std::isfinite(x.switch_ttc))
                                                ? x.switch_ttc
                                                : kBlank;
                                 }));
        } else if (name == "initial_distance") {
            col = filled<double>(rows, F([&](std::size_t r) { return r_of(r).initial_distance_m; }));
        } else if (name == "jrc_pfs") {
            col = filled<double>(rows, F([&](std::size_t r) { return r_of(r).jrc_pfs; }));
        } else if (name == "jrc_cfs") {
            col = filled<double>(rows, F([&](std::size_t r) { return r_of(r).jrc_cfs; }));
        } else if (name == "speed_difference") {
            col = filled<double>(rows, F([&](std::size_t r) { return r_of(r).speed_difference; }));
        } else {
            throw std::logic_error("fsmh._core: cases.csv has a column '" + name +
                                   "' that python/src/bind_sim.cpp does not know");
        }
        out[py::str(name)] = col;
    }
    return out;
}

py::dict sweep_columns(const std::string& scenario, const py::dict& columns, const std::vector<std::string>& models,
                       const std::string& param_set, double dt_s, std::int64_t threads, const py::object& lat_actuation,
                       const std::string& lat_completion, bool exhaustive) {
    fsmh_sim::SweepRequest req;
    req.base = config_or_raise(scenario, param_set, dt_s, lat_actuation, lat_completion, "sweep");
    req.models = models_or_raise(models, "sweep");
    if (threads < 0 || threads > 256) {
        throw py::value_error("sweep: threads must be 0 (one per core) or 1..256, not " + std::to_string(threads));
    }
    req.cases = cases_or_raise(req.base.scenario, columns, "sweep");
    const unsigned cores = std::thread::hardware_concurrency();
    req.threads = (threads == 0) ? static_cast<std::int32_t>(cores == 0U ? 1U : cores) : static_cast<std::int32_t>(threads);
    req.progress = false;
    // As fsmh-sim sweep with the ideal transport: the fast path unless exhaustive (same bytes).
    req.fast = !exhaustive;
    fsmh_sim::SweepResult result;
    {
        const py::gil_scoped_release release;
        result = fsmh_sim::run_sweep(req);
    }
    if (!result.error.empty()) {
        throw std::runtime_error("sweep: " + result.error);
    }
    py::dict out = result_columns(req, result);
    return out;
}

py::dict grid_columns(const std::string& scenario, const std::string& name, std::uint64_t seed) {
    const ScenarioKind kind = scenario_or_raise(scenario, "grid");
    std::vector<CaseSpec> cases;
    bool seeded = false;
    std::string error;
    if (!fsmh_sim::grid_by_name(kind, name, seed, cases, seeded, error)) {
        throw py::value_error("grid: " + error);
    }
    py::dict out;
    for (const fsmh_sim::CaseColumn& c : fsmh_sim::scenario_rules(kind).columns()) {
        out[c.name] = filled<double>(cases.size(), std::function<double(std::size_t)>(
                                                       [&](std::size_t k) { return cases[k].*(c.field); }));
    }
    return out;
}

// ---- one case's trace -------------------------------------------------------------------------

/// Each trace.csv column from the row it is printed from (sim_host/src/trace.cpp).
py::dict trace_columns(const std::vector<fsmh_sim::TraceRow>& rows) {
    const std::vector<std::string> header = header_of(fsmh_sim::trace_csv({}));
    using Row = fsmh_sim::TraceRow;
    const std::size_t n = rows.size();
    auto real = [&](const std::function<double(const Row&)>& f) {
        return filled<double>(n, std::function<double(std::size_t)>([&](std::size_t k) { return f(rows[k]); }));
    };
    auto whole = [&](const std::function<std::int64_t(const Row&)>& f) {
        return filled<std::int64_t>(n, std::function<std::int64_t(std::size_t)>([&](std::size_t k) { return f(rows[k]); }));
    };
    auto text = [&](const std::function<std::string(const Row&)>& f) {
        std::vector<std::string> v(n);
        for (std::size_t k = 0; k < n; ++k) {
            v[k] = f(rows[k]);
        }
        return str_column(v);
    };
    auto d = [](fsmh::real_t v) { return static_cast<double>(v); };
    struct MetricCols {
        const char* prefix;
        fsmh::Metric fsmh::Explanation::*metric;
    };
    const MetricCols metrics[] = {{"pfs", &fsmh::Explanation::pfs},
                                  {"cfs", &fsmh::Explanation::cfs},
                                  {"pfs_lc", &fsmh::Explanation::pfs_lc},
                                  {"cfs_lc", &fsmh::Explanation::cfs_lc}};
    py::dict out;
    for (const std::string& name : header) {
        py::object col;
        const MetricCols* mc = nullptr;
        std::string suffix;
        for (const MetricCols& c : metrics) {
            const std::string p(c.prefix);
            if (name == p || (name.rfind(p + "_", 0) == 0 &&
                              (name == p + "_dist_m" || name == p + "_safe_m" || name == p + "_unsafe_m" ||
                               name == p + "_branch"))) {
                mc = &c;
                suffix = name.substr(p.size());
            }
        }
        if (mc != nullptr) {
            auto metric = [mc](const Row& r) -> const fsmh::Metric& { return r.command.why.*(mc->metric); };
            if (suffix.empty()) {
                col = real([&](const Row& r) { return d(metric(r).value); });
            } else if (suffix == "_dist_m") {
                col = real([&](const Row& r) { return d(metric(r).dist_m); });
            } else if (suffix == "_safe_m") {
                col = real([&](const Row& r) { return d(metric(r).safe_dist_m); });
            } else if (suffix == "_unsafe_m") {
                col = real([&](const Row& r) { return d(metric(r).unsafe_dist_m); });
            } else {
                col = text([&](const Row& r) { return std::string(fsmh_sim::branch_name(metric(r).branch)); });
            }
        } else if (name == "index") {
            col = whole([](const Row& r) { return r.index; });
        } else if (name == "time_s") {
            col = real([](const Row& r) { return r.time_s; });
        } else if (name == "time_from_cutin_s") {
            col = real([](const Row& r) { return r.time_from_cutin_s; });
        } else if (name == "ego_x_m") {
            col = real([](const Row& r) { return r.ego_x_m; });
        } else if (name == "ego_y_m") {
            col = real([](const Row& r) { return r.ego_y_m; });
        } else if (name == "ego_vx_mps") {
            col = real([](const Row& r) { return r.ego_vx_mps; });
        } else if (name == "ego_vy_mps") {
            col = real([](const Row& r) { return r.ego_vy_mps; });
        } else if (name == "ego_ax_mps2") {
            col = real([](const Row& r) { return r.ego_ax_mps2; });
        } else if (name == "ego_ay_mps2") {
            col = real([](const Row& r) { return r.ego_ay_mps2; });
        } else if (name == "cut_x_m") {
            col = real([](const Row& r) { return r.cut_x_m; });
        } else if (name == "cut_y_m") {
            col = real([](const Row& r) { return r.cut_y_m; });
        } else if (name == "cut_vx_mps") {
            col = real([](const Row& r) { return r.cut_vx_mps; });
        } else if (name == "cut_vy_mps") {
            col = real([](const Row& r) { return r.cut_vy_mps; });
        } else if (name == "target_present") {
            col = whole([](const Row& r) { return r.perception.objects[0].valid; });
        } else if (name == "rel_x_m") {
            col = real([&](const Row& r) { return d(r.perception.objects[0].rel_x_m); });
        } else if (name == "rel_y_m") {
            col = real([&](const Row& r) { return d(r.perception.objects[0].rel_y_m); });
        } else if (name == "ego_accel_seen_mps2") {
            col = real([&](const Row& r) { return d(r.perception.ego_accel_mps2); });
        } else if (name == "target_length_m") {
            col = real([&](const Row& r) { return d(r.perception.objects[0].length_m); });
        } else if (name == "target_width_m") {
            col = real([&](const Row& r) { return d(r.perception.objects[0].width_m); });
        } else if (name == "left_lane_free") {
            col = whole([](const Row& r) { return r.perception.left_lane_free; });
        } else if (name == "right_lane_free") {
            col = whole([](const Row& r) { return r.perception.right_lane_free; });
        } else if (name == "cmd_ax_mps2") {
            col = real([&](const Row& r) { return d(r.command.ax_mps2); });
        } else if (name == "cmd_ay_mps2") {
            col = real([&](const Row& r) { return d(r.command.ay_mps2); });
        } else if (name == "phase") {
            col = text([](const Row& r) { return std::string(fsmh::phase_name(r.command.phase)); });
        } else if (name == "faults") {
            col = whole([](const Row& r) { return r.command.faults; });
        } else if (name == "lat_remaining_m") {
            col = real([&](const Row& r) { return d(r.command.why.lat_remaining_m); });
        } else if (name == "lat_stop_comf_m") {
            col = real([&](const Row& r) { return d(r.command.why.lat_stop_comf_m); });
        } else if (name == "lat_stop_evasive_m") {
            col = real([&](const Row& r) { return d(r.command.why.lat_stop_evasive_m); });
        } else if (name == "brake_demand_mps2") {
            col = real([&](const Row& r) { return d(r.command.why.brake_demand_mps2); });
        } else if (name == "ticks_left") {
            col = whole([](const Row& r) { return r.command.why.ticks_left; });
        } else if (name == "escape_sign") {
            col = whole([](const Row& r) { return r.command.why.escape_sign; });
        } else if (name == "escape_blocked") {
            col = whole([](const Row& r) { return r.command.why.escape_blocked; });
        } else if (name == "reacted") {
            col = whole([](const Row& r) { return r.command.why.reacted; });
        } else if (name == "overlap") {
            col = whole([](const Row& r) { return r.overlap ? 1 : 0; });
        } else if (name == "rule_value") {
            col = real([&](const Row& r) { return d(r.command.why.rule.value); });
        } else if (name == "rule_threshold") {
            col = real([&](const Row& r) { return d(r.command.why.rule.threshold); });
        } else if (name == "rule_quantity") {
            col = text([](const Row& r) { return std::string(fsmh_sim::rule_quantity_name(r.command.why.rule.quantity)); });
        } else if (name == "rule_branch") {
            col = text([](const Row& r) { return std::string(fsmh_sim::branch_name(r.command.why.rule.branch)); });
        } else if (name == "large_ttc") {
            col = whole([](const Row& r) { return r.command.why.rule.large_ttc; });
        } else if (name == "called") {
            col = whole([](const Row& r) { return r.called ? 1 : 0; });
        } else if (name == "target") {
            col = whole([](const Row& r) { return r.target; });
        } else if (name == "pfs_object" || name == "cfs_object" || name == "lat_object" || name == "rule_object" ||
                   name == "blocking_object") {
            // The explanation's deciding objects (trace.csv: -1 for none).
            std::uint8_t fsmh::Explanation::*slot = (name == "pfs_object")   ? &fsmh::Explanation::pfs_object
                                                    : (name == "cfs_object") ? &fsmh::Explanation::cfs_object
                                                    : (name == "lat_object") ? &fsmh::Explanation::lat_object
                                                    : (name == "rule_object") ? &fsmh::Explanation::rule_object
                                                                              : &fsmh::Explanation::blocking_object;
            col = whole([slot](const Row& r) {
                const std::uint8_t v = r.command.why.*slot;
                return (v == fsmh::kNoObject) ? std::int64_t{-1} : static_cast<std::int64_t>(v);
            });
        } else if (name == "brake_committed") {
            col = whole([](const Row& r) { return r.command.why.brake_committed; });
        } else if (name == "n_objects") {
            col = whole([](const Row& r) {
                std::int64_t count = 0;
                for (const fsmh::Object& o : r.perception.objects) {
                    count += (o.valid != 0U) ? 1 : 0;
                }
                return count;
            });
        } else if (name.rfind("obj", 0) == 0 && name.size() > 5 && (name[3] == '1' || name[3] == '2') && name[4] == '_') {
            // obj1_/obj2_: the neighbours in object slots 1 and 2 (NaN where the slot is empty,
            // as trace.csv's blank cells read).
            const std::size_t k = static_cast<std::size_t>(name[3] - '0');
            const std::string field = name.substr(5);
            fsmh::real_t fsmh::Object::*member = (field == "rel_x_m")   ? &fsmh::Object::rel_x_m
                                                 : (field == "rel_y_m") ? &fsmh::Object::rel_y_m
                                                 : (field == "speed_mps") ? &fsmh::Object::speed_mps
                                                                          : nullptr;
            if (member == nullptr) {
                throw std::logic_error("fsmh._core: trace.csv has a column '" + name +
                                       "' that python/src/bind_sim.cpp does not know");
            }
            col = real([k, member](const Row& r) {
                const fsmh::Object& o = r.perception.objects[k];
                return (o.valid != 0U) ? static_cast<double>(o.*member) : std::numeric_limits<double>::quiet_NaN();
            });
        } else {
            throw std::logic_error("fsmh._core: trace.csv has a column '" + name +
                                   "' that python/src/bind_sim.cpp does not know");
        }
        out[py::str(name)] = col;
    }
    return out;
}

py::tuple case_trace(const std::string& scenario, const py::dict& values, const std::string& model,
                     const std::string& param_set, double dt_s, const py::object& lat_actuation,
                     const std::string& lat_completion) {
    fsmh_sim::SimConfig config = config_or_raise(scenario, param_set, dt_s, lat_actuation, lat_completion, "case");
    config.model = parse_model(model, "case");
    // One case is a one-row case list: the same checks as a sweep's.
    py::dict columns;
    for (const auto& kv : values) {
        columns[kv.first] = py::array_t<double>(1, std::vector<double>{kv.second.cast<double>()}.data());
    }
    const std::vector<CaseSpec> spec = cases_or_raise(config.scenario, columns, "case");
    std::vector<fsmh_sim::TraceRow> rows;
    fsmh_sim::SweepRequest req;  // the outcome as the one row of a sweep (cases.csv's columns)
    req.base = config;
    req.models = {config.model};
    req.cases = spec;
    fsmh_sim::SweepResult result;
    result.results.assign(1U, fsmh_sim::CaseResults(1U));
    {
        const py::gil_scoped_release release;
        result.results[0][0] = fsmh_sim::run_case_ideal(spec.front(), config, &rows);
    }
    return py::make_tuple(trace_columns(rows), result_columns(req, result));
}

}  // namespace

void bind_sim(py::module_& m) {
    m.def("_sweep", &sweep_columns, py::arg("scenario"), py::arg("columns"), py::arg("models"), py::arg("param_set"),
          py::arg("dt"), py::arg("threads"), py::arg("lat_actuation"), py::arg("lat_completion"),
          py::arg("exhaustive"));
    m.def("_grid", &grid_columns, py::arg("scenario"), py::arg("name"), py::arg("seed"));
    m.def("_case", &case_trace, py::arg("scenario"), py::arg("values"), py::arg("model"), py::arg("param_set"),
          py::arg("dt"), py::arg("lat_actuation"), py::arg("lat_completion"));
    m.def("_scenarios", [] {
        py::list names;
        for (const std::string& n : scenario_names()) {
            names.append(py::str(n));
        }
        return py::tuple(names);
    });
    m.def("_case_columns", [](const std::string& scenario) {
        const fsmh_sim::ScenarioRules& rules = fsmh_sim::scenario_rules(scenario_or_raise(scenario, "case_columns"));
        py::list required;
        py::list optional;
        for (const fsmh_sim::CaseColumn& c : rules.columns()) {
            required.append(py::str(c.name));
        }
        for (const fsmh_sim::CaseColumn& c : rules.optional_columns()) {
            optional.append(py::str(c.name));
        }
        return py::make_tuple(required, optional);
    });
}

}  // namespace fsmh_py
