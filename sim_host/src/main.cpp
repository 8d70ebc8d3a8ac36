// fsmh-sim — command line: `sweep` and `case` (see --help of each).
//
// Errors: one line on stderr starting "fsmh-sim: ", exit 2 for bad arguments,
// 1 for failures while running; output files are written atomically.
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "fsmh_sim/bus_transport.hpp"
#include "fsmh_sim/scenario.hpp"
#include "fsmh_sim/sweep.hpp"
#include "fsmh_sim/trace.hpp"

namespace {

using fsmh_sim::CaseSpec;
using fsmh_sim::SimConfig;

constexpr int kExitUsage = 2;
constexpr int kExitFailure = 1;

int usage_error(const std::string& msg) {
    std::cerr << "fsmh-sim: " << msg << " (see fsmh-sim --help)\n";
    return kExitUsage;
}

int failure(const std::string& msg) {
    std::cerr << "fsmh-sim: " << msg << "\n";
    return kExitFailure;
}

const char* kTopHelp =
    "fsmh-sim: UN R157 scenarios for the FSM, FSM-LC and FSM-H safety reference models and the regulation's\n"
    "CC driver, RSS and Reg157 references\n"
    "\n"
    "usage: fsmh-sim <command> [options]\n"
    "\n"
    "commands:\n"
    "  sweep   run a grid or a case list for several models; write cases.csv and summary.json\n"
    "  case    run one case, print its outcome and phase timeline, optionally write a trace CSV\n"
    "\n"
    "Run `fsmh-sim <command> --help` for the options of each command.\n";

const char* kSweepHelp =
    "usage: fsmh-sim sweep [--scenario S] (--grid NAME | --cases FILE) --out DIR [options]\n"
    "\n"
    "  --scenario S         cut-in (default), cut-out or car-following\n"
    "  --grid NAME          cut-in: paper (75,600 seeded cases), jrc-high (14,040) or jrc-low (15,930);\n"
    "                       cut-out: jrc (5,850); car-following: jrc (1,121)\n"
    "  --cases FILE         CSV with the scenario's case columns (extra columns ignored): cut-in\n"
    "                       ego_kmh,cutin_kmh,long_dist,lat_vel; cut-out velocity,front_distance,lateral_velocities;\n"
    "                       car-following max_deceleration,velocity\n"
    "  --models LIST        comma-separated: fsm,fsm-lc,fsm-h,cc-driver,rss,reg157, or all\n"
    "                       (default: fsm,fsm-lc,fsm-h)\n"
    "  --out DIR            output directory (created if missing): cases.csv, summary.json, report.txt\n"
    "  --threads N          worker threads (default 1); results do not depend on N\n"
    "  --dt S               step size in seconds, 1/S must be a whole rate (default 0.1; 0.01 supported)\n"
    "  --seed N             seed of the paper grid generator (default 157); printed and stored\n"
    "  --every K            run every K-th case only (reduced sweeps; default 1)\n"
    "  --param-set NAME     paper (default) or jrc\n"
    "  --lat-actuation M    unlimited (default with paper) or limited (J_y rate limit; default with jrc)\n"
    "  --lat-completion C   latched (default: one completion to the clearance target) or reevaluated\n"
    "                       (eq. 6 every tick, fsmh before issue 13: the a_y chatter; not over socketcan)\n"
    "  --lat-command L      jerk-limited (default with jrc and with limited actuation: a_y changes by at\n"
    "                       most J_y dt per tick, the completion is a jerk-limited stop) or step (default\n"
    "                       with paper on unlimited actuation and with --lat-completion reevaluated: eq. 6\n"
    "                       at once; drifts on limited actuation); not over socketcan (fsmh-ecu runs its\n"
    "                       param set's)\n"
    "  --transport T        ideal (default), codec, loopback or socketcan (see README: data path)\n"
    "  --bus IFACE          SocketCAN interface for --transport socketcan (fsmh-ecu --lockstep runs there)\n"
    "  --slots N            cases run side by side on the bus, 1..16 (default 16 for bus transports)\n"
    "  --log FILE           write every frame of the run as a can-utils candump log (bus transports)\n"
    "  --fast-forward       stop exchanging with the reference once a case is inert (same results, faster)\n"
    "  --also-codec         also run the codec transport and print crashes per model, ideal vs codec\n"
    "  --exhaustive         ideal transport: simulate every tick of every case (the reference path; the\n"
    "                       default ends a case once its outcome is proven settled; same bytes, faster)\n"
    "  --quiet              no progress line on stderr\n";

const char* kCaseHelp =
    "usage: fsmh-sim case [--scenario S] <case values> --model NAME [options]\n"
    "\n"
    "  --scenario S         cut-in (default), cut-out or car-following\n"
    "  case values, cut-in:        --ego KMH --cutin KMH --dist M --lat MPS (cut-in lateral speed, 0: none)\n"
    "               cut-out:       --velocity KMH --front-distance M --lateral-velocity MPS (< 0)\n"
    "               car-following: --max-deceleration G --velocity KMH\n"
    "               cut-out and car-following, optional: --initial-distance M (default: the model's own)\n"
    "  --model NAME         fsm, fsm-lc, fsm-h, cc-driver, rss or reg157\n"
    "  --trace FILE         write a per-tick CSV with every signal\n"
    "  --dt S, --param-set NAME, --lat-actuation M, --lat-completion C, --lat-command L, --transport T,\n"
    "  --bus IFACE, --log FILE  as for sweep\n";

bool parse_double(const std::string& text, double& out) {
    if (text.empty()) {
        return false;
    }
    char* end = nullptr;
    errno = 0;
    out = std::strtod(text.c_str(), &end);
    return errno == 0 && end != nullptr && *end == '\0' && std::isfinite(out);
}

bool parse_int(const std::string& text, long long& out) {
    if (text.empty()) {
        return false;
    }
    char* end = nullptr;
    errno = 0;
    out = std::strtoll(text.c_str(), &end, 10);
    return errno == 0 && end != nullptr && *end == '\0';
}

bool parse_model(const std::string& name, fsmh::Model& m) {
    for (std::uint8_t k = 0; k < fsmh::kModelCount; ++k) {
        if (name == fsmh::model_name(static_cast<fsmh::Model>(k))) {
            m = static_cast<fsmh::Model>(k);
            return true;
        }
    }
    return false;
}

const char* kModelNames = "fsm, fsm-lc, fsm-h, cc-driver, rss, reg157";

/// The options of a command: a table of names, each with a handler that takes
/// the value (or "" for a flag) and returns "" or the error message. One loop
/// parses every command (no near-copy option loops).
class OptionTable {
public:
    using Handler = std::function<std::string(const std::string&)>;
    void value(const std::string& name, Handler h) { options_.push_back({name, true, std::move(h)}); }
    void flag(const std::string& name, std::function<void()> h) {
        options_.push_back({name, false, [h](const std::string&) {
                                h();
                                return std::string();
                            }});
    }
    /// "" when every argument was taken; "help" when --help was given; else the error.
    std::string parse(int argc, char** argv, int first, const std::string& command) const {
        for (int i = first; i < argc; ++i) {
            const std::string a = argv[i];
            if (a == "--help" || a == "-h") {
                return "help";
            }
            const Option* o = find(a);
            if (o == nullptr) {
                return (a.rfind("--", 0) == 0) ? "unknown option '" + a + "' for " + command
                                               : "unexpected argument '" + a + "'";
            }
            std::string v;
            if (o->takes_value) {
                if (i + 1 >= argc) {
                    return a + " needs a value";
                }
                v = argv[++i];
            }
            const std::string err = o->handler(v);
            if (!err.empty()) {
                return err;
            }
        }
        return "";
    }

private:
    struct Option {
        std::string name;
        bool takes_value;
        Handler handler;
    };
    const Option* find(const std::string& name) const {
        for (const Option& o : options_) {
            if (o.name == name) {
                return &o;
            }
        }
        return nullptr;
    }
    std::vector<Option> options_;
};

/// Options shared by sweep and case.
struct CommonOptions {
    std::string scenario = "cut-in";
    double dt_s = 0.1;
    std::string param_set = "paper";
    std::string lat_actuation;  // empty: the param set's default
    std::string lat_completion = "latched";
    std::string lat_command;    // empty: the param set's default
    std::string transport = "ideal";
    std::string bus;            // socketcan interface
    long long slots = 0;        // 0: default per transport
    std::string log_path;       // candump log of the run's frames (loopback, socketcan)
};

void add_common(OptionTable& t, CommonOptions& o) {
    t.value("--scenario", [&o](const std::string& v) {
        o.scenario = v;
        return std::string();
    });
    t.value("--dt", [&o](const std::string& v) {
        return parse_double(v, o.dt_s) ? std::string() : "--dt needs a number, not '" + v + "'";
    });
    t.value("--param-set", [&o](const std::string& v) {
        o.param_set = v;
        return std::string();
    });
    t.value("--lat-actuation", [&o](const std::string& v) {
        o.lat_actuation = v;
        return std::string();
    });
    t.value("--lat-completion", [&o](const std::string& v) {
        o.lat_completion = v;
        return std::string();
    });
    t.value("--lat-command", [&o](const std::string& v) {
        o.lat_command = v;
        return std::string();
    });
    t.value("--transport", [&o](const std::string& v) {
        o.transport = v;
        return std::string();
    });
    t.value("--bus", [&o](const std::string& v) {
        o.bus = v;
        return std::string();
    });
    t.value("--slots", [&o](const std::string& v) {
        return (parse_int(v, o.slots) && o.slots >= 1 && o.slots <= 16)
                   ? std::string()
                   : "--slots needs a whole number in 1..16, not '" + v + "'";
    });
    t.value("--log", [&o](const std::string& v) {
        o.log_path = v;
        return std::string();
    });
}

std::string apply_common(const CommonOptions& o, SimConfig& config) {
    if (!fsmh_sim::parse_scenario(o.scenario, config.scenario)) {
        return "--scenario must be cut-in, cut-out or car-following, not '" + o.scenario + "'";
    }
    const double rate = 1.0 / o.dt_s;
    const double rounded = std::round(rate);
    if (!(o.dt_s > 0.0) || rounded < 1.0 || rounded > 1000.0 || std::fabs(rate - rounded) > 1e-9 * rounded) {
        return "--dt must be 1/N seconds for a whole rate N in 1..1000 (e.g. 0.1 or 0.01)";
    }
    config.rate_hz = static_cast<std::int32_t>(rounded);
    if (o.param_set == "paper") {
        config.param_set = fsmh_sim::ParamSet::paper;
    } else if (o.param_set == "jrc") {
        config.param_set = fsmh_sim::ParamSet::jrc;
    } else {
        return "--param-set must be paper or jrc, not '" + o.param_set + "'";
    }
    if (o.lat_actuation.empty()) {
        config.lat_actuation = (config.param_set == fsmh_sim::ParamSet::paper) ? fsmh_sim::LatActuation::unlimited
                                                                                : fsmh_sim::LatActuation::limited;
    } else if (o.lat_actuation == "limited") {
        config.lat_actuation = fsmh_sim::LatActuation::limited;
    } else if (o.lat_actuation == "unlimited") {
        config.lat_actuation = fsmh_sim::LatActuation::unlimited;
    } else {
        return "--lat-actuation must be limited or unlimited, not '" + o.lat_actuation + "'";
    }
    if (o.lat_completion == "latched") {
        config.lat_completion_latched = 1U;
    } else if (o.lat_completion == "reevaluated") {
        config.lat_completion_latched = 0U;
    } else {
        return "--lat-completion must be latched or reevaluated, not '" + o.lat_completion + "'";
    }
    if (o.lat_command.empty()) {
        config.lat_command = fsmh_sim::LatCommand::set_default;
    } else if (o.lat_command == "jerk-limited") {
        config.lat_command = fsmh_sim::LatCommand::jerk_limited;
    } else if (o.lat_command == "step") {
        config.lat_command = fsmh_sim::LatCommand::step;
    } else {
        return "--lat-command must be jerk-limited or step, not '" + o.lat_command + "'";
    }
    if (config.lat_command == fsmh_sim::LatCommand::jerk_limited && config.lat_completion_latched == 0U) {
        return "--lat-command jerk-limited needs --lat-completion latched (the re-evaluated completion commands steps)";
    }
    return "";
}

/// The transport factory of the common options, or an error message.
std::string transport_from(const CommonOptions& o, fsmh_sim::TransportFactory& factory, std::string& name,
                           std::size_t& slots) {
    fsmh_sim::TransportKind kind{};
    if (!fsmh_sim::parse_transport(o.transport, kind)) {
        return "--transport must be ideal, codec, loopback or socketcan, not '" + o.transport + "'";
    }
    if (kind == fsmh_sim::TransportKind::socketcan && o.bus.empty()) {
        return "--transport socketcan needs --bus IFACE (an fsmh-ecu --lockstep must run on it)";
    }
    if (kind == fsmh_sim::TransportKind::socketcan && o.lat_completion != "latched") {
        // The external fsmh-ecu runs its parameter set's defaults; nothing on the wire configures it.
        return "--lat-completion " + o.lat_completion + " is not available over socketcan (fsmh-ecu runs latched)";
    }
    if (kind == fsmh_sim::TransportKind::socketcan && !o.lat_command.empty()) {
        return "--lat-command is not available over socketcan (fsmh-ecu runs its param set's lateral command)";
    }
    if (kind == fsmh_sim::TransportKind::socketcan && o.param_set == "paper" && o.lat_actuation == "limited") {
        // In process the limited actuation selects the jerk-limited command; fsmh-ecu runs paper's steps.
        return "--lat-actuation limited with --param-set paper is not available over socketcan (fsmh-ecu runs the "
               "paper set's step lateral command)";
    }
    if (kind != fsmh_sim::TransportKind::socketcan && !o.bus.empty()) {
        return "--bus is only for --transport socketcan";
    }
    const bool wire = (kind == fsmh_sim::TransportKind::loopback || kind == fsmh_sim::TransportKind::socketcan);
    if (!o.log_path.empty() && !wire) {
        return "--log needs a bus transport (loopback or socketcan)";
    }
    slots = (o.slots > 0) ? static_cast<std::size_t>(o.slots) : (wire ? 16U : 1U);
    name = fsmh_sim::transport_name(kind);
    factory = fsmh_sim::make_transport_factory(kind, slots, o.bus, o.log_path);
    return "";
}

bool make_dir(const std::string& dir, std::string& err) {
    std::string partial;
    for (std::size_t k = 0; k <= dir.size(); ++k) {
        if (k == dir.size() || dir[k] == '/') {
            if (!partial.empty() && ::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
                err = "cannot create directory '" + partial + "': " + std::strerror(errno);
                return false;
            }
        }
        if (k < dir.size()) {
            partial.push_back(dir[k]);
        }
    }
    struct stat st {};
    if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
        err = "'" + dir + "' is not a directory";
        return false;
    }
    return true;
}

/// "fsm,rss" or "all" into models; "" or the error.
std::string parse_models(const std::string& list, std::vector<fsmh::Model>& models) {
    if (list == "all") {
        for (std::uint8_t k = 0; k < fsmh::kModelCount; ++k) {
            models.push_back(static_cast<fsmh::Model>(k));
        }
        return "";
    }
    std::string item;
    for (std::size_t k = 0; k <= list.size(); ++k) {
        if (k == list.size() || list[k] == ',') {
            fsmh::Model m{};
            if (!parse_model(item, m)) {
                return "--models takes " + std::string(kModelNames) + " or all; not '" + item + "'";
            }
            for (fsmh::Model seen : models) {
                if (seen == m) {
                    return "--models names '" + item + "' twice";
                }
            }
            models.push_back(m);
            item.clear();
        } else {
            item.push_back(list[k]);
        }
    }
    return "";
}

int cmd_sweep(int argc, char** argv) {
    std::string grid;
    std::string cases_file;
    std::string models_arg = "fsm,fsm-lc,fsm-h";
    std::string out_dir;
    long long threads = 1;
    long long seed = static_cast<long long>(fsmh_sim::kDefaultPaperSeed);
    long long every = 1;
    bool quiet = false;
    bool fast_forward = false;
    bool also_codec = false;
    bool exhaustive = false;
    CommonOptions common;
    OptionTable t;
    add_common(t, common);
    auto text = [](std::string& target) {
        return [&target](const std::string& v) {
            target = v;
            return std::string();
        };
    };
    t.value("--grid", text(grid));
    t.value("--cases", text(cases_file));
    t.value("--models", text(models_arg));
    t.value("--out", text(out_dir));
    t.value("--threads", [&threads](const std::string& v) {
        return (parse_int(v, threads) && threads >= 1 && threads <= 256)
                   ? std::string()
                   : "--threads needs a whole number in 1..256, not '" + v + "'";
    });
    t.value("--seed", [&seed](const std::string& v) {
        return (parse_int(v, seed) && seed >= 0) ? std::string()
                                                 : "--seed needs a non-negative whole number, not '" + v + "'";
    });
    t.value("--every", [&every](const std::string& v) {
        return (parse_int(v, every) && every >= 1) ? std::string()
                                                   : "--every needs a whole number >= 1, not '" + v + "'";
    });
    t.flag("--quiet", [&quiet]() { quiet = true; });
    t.flag("--fast-forward", [&fast_forward]() { fast_forward = true; });
    t.flag("--also-codec", [&also_codec]() { also_codec = true; });
    t.flag("--exhaustive", [&exhaustive]() { exhaustive = true; });
    {
        const std::string err = t.parse(argc, argv, 2, "sweep");
        if (err == "help") {
            std::cout << kSweepHelp;
            return 0;
        }
        if (!err.empty()) {
            return usage_error(err);
        }
    }
    if (grid.empty() == cases_file.empty()) {
        return usage_error("sweep needs exactly one of --grid NAME and --cases FILE");
    }
    if (out_dir.empty()) {
        return usage_error("sweep needs --out DIR");
    }
    fsmh_sim::SweepRequest req;
    fsmh_sim::SweepMeta meta;
    {
        const std::string err = apply_common(common, req.base);
        if (!err.empty()) {
            return usage_error(err);
        }
    }
    {
        const std::string err = parse_models(models_arg, req.models);
        if (!err.empty()) {
            return usage_error(err);
        }
    }
    std::vector<CaseSpec> cases;
    if (!grid.empty()) {
        std::string err;
        if (!fsmh_sim::grid_by_name(req.base.scenario, grid, static_cast<std::uint64_t>(seed), cases, meta.has_seed,
                                    err)) {
            return usage_error(err);
        }
        meta.seed = static_cast<std::uint64_t>(seed);
        meta.grid = grid;
    } else {
        std::string err;
        if (!fsmh_sim::read_case_file(cases_file, req.base.scenario, cases, err)) {
            return failure(err);
        }
        meta.grid = "file:" + cases_file;
    }
    meta.every = static_cast<std::int32_t>(every);
    for (std::size_t k = 0; k < cases.size(); k += static_cast<std::size_t>(every)) {
        req.cases.push_back(cases[k]);
    }
    {
        std::size_t slots = 1;
        const std::string err = transport_from(common, req.transport, meta.transport, slots);
        if (!err.empty()) {
            return usage_error(err);
        }
        if (meta.transport != "ideal" && meta.transport != "codec" && threads != 1) {
            return usage_error("--transport " + meta.transport + " runs one ECU: use --threads 1");
        }
    }
    req.threads = static_cast<std::int32_t>(threads);
    req.progress = !quiet;
    req.base.fast_forward = fast_forward;
    // In-process runs take the fast path unless --exhaustive asks for the tick-by-tick reference.
    req.fast = (meta.transport == "ideal") && !exhaustive;
    {
        std::string err;
        if (!make_dir(out_dir, err)) {
            return failure(err);
        }
    }
    if (meta.has_seed) {
        std::cerr << "fsmh-sim: paper grid seed " << meta.seed << "\n";
    }
    const fsmh_sim::SweepResult result = fsmh_sim::run_sweep(req);
    if (!result.error.empty()) {
        return failure(result.error);
    }
    const std::string report = fsmh_sim::report_text(req, result, meta);
    std::string err;
    if (!fsmh_sim::write_file_atomic(out_dir + "/cases.csv", fsmh_sim::cases_csv(req, result), err) ||
        !fsmh_sim::write_file_atomic(out_dir + "/summary.json", fsmh_sim::summary_json(req, result, meta), err) ||
        !fsmh_sim::write_file_atomic(out_dir + "/report.txt", report, err)) {
        return failure(err);
    }
    std::cout << report;
    if (also_codec) {
        fsmh_sim::SweepRequest codec_req = req;
        codec_req.transport = fsmh_sim::make_transport_factory(fsmh_sim::TransportKind::codec, 1U, "", "");
        codec_req.progress = false;
        const fsmh_sim::SweepResult codec = fsmh_sim::run_sweep(codec_req);
        if (!codec.error.empty()) {
            return failure(codec.error);
        }
        std::string table = "\nWire resolution: crashes per model, transport " + meta.transport +
                            " vs codec (cases whose crash outcome differs)\n";
        for (std::size_t m = 0; m < req.models.size(); ++m) {
            int a = 0;
            int b = 0;
            int differ = 0;
            for (std::size_t c = 0; c < req.cases.size(); ++c) {
                a += result.results[m][c].crash ? 1 : 0;
                b += codec.results[m][c].crash ? 1 : 0;
                differ += (result.results[m][c].crash != codec.results[m][c].crash) ? 1 : 0;
            }
            char line[160];
            std::snprintf(line, sizeof(line), "  %-9s %6d | codec %6d  (%d cases differ)\n",
                          fsmh::model_name(req.models[m]), a, b, differ);
            table += line;
        }
        std::cout << table;
        if (!fsmh_sim::write_file_atomic(out_dir + "/codec_cases.csv", fsmh_sim::cases_csv(codec_req, codec), err)) {
            return failure(err);
        }
    }
    const double runs = static_cast<double>(req.cases.size() * req.models.size());
    std::fprintf(stderr, "fsmh-sim: %zu cases x %zu models in %.2f s wall on %lld thread(s): %.1f us per case-model\n",
                 req.cases.size(), req.models.size(), result.wall_s, threads,
                 runs > 0.0 ? 1e6 * result.wall_s * static_cast<double>(threads) / runs : 0.0);
    return 0;
}

/// The one-line description of a case for `fsmh-sim case`.
std::string describe_case(const fsmh_sim::ScenarioRules& rules, const CaseSpec& spec) {
    std::string out;
    for (const fsmh_sim::CaseColumn& c : rules.columns()) {
        out += (out.empty() ? "" : ", ") + std::string(c.name) + " " + fsmh_sim::format_double(spec.*(c.field)) + " " +
               c.unit;
    }
    return out;
}

int cmd_case(int argc, char** argv) {
    CaseSpec spec;
    // The case values of every scenario are options; which ones a case needs depends on --scenario.
    struct ValueOption {
        const char* option;
        double CaseSpec::*field;
        bool given;
    };
    std::vector<ValueOption> values;
    for (std::uint8_t k = 0; k < fsmh_sim::kScenarioCount; ++k) {
        const fsmh_sim::ScenarioRules& r = fsmh_sim::scenario_rules(static_cast<fsmh_sim::ScenarioKind>(k));
        std::vector<fsmh_sim::CaseColumn> all = r.columns();
        all.insert(all.end(), r.optional_columns().begin(), r.optional_columns().end());
        for (const fsmh_sim::CaseColumn& c : all) {
            bool known = false;
            for (const ValueOption& v : values) {
                known = known || (std::string(v.option) == c.option);
            }
            if (!known) {
                values.push_back({c.option, c.field, false});
            }
        }
    }
    std::string model_name;
    std::string trace_path;
    CommonOptions common;
    OptionTable t;
    add_common(t, common);
    for (ValueOption& v : values) {
        t.value(v.option, [&spec, &v](const std::string& text) {
            if (!parse_double(text, spec.*(v.field))) {
                return std::string(v.option) + " needs a number, not '" + text + "'";
            }
            v.given = true;
            return std::string();
        });
    }
    t.value("--model", [&model_name](const std::string& v) {
        model_name = v;
        return std::string();
    });
    t.value("--trace", [&trace_path](const std::string& v) {
        trace_path = v;
        return std::string();
    });
    {
        const std::string err = t.parse(argc, argv, 2, "case");
        if (err == "help") {
            std::cout << kCaseHelp;
            return 0;
        }
        if (!err.empty()) {
            return usage_error(err);
        }
    }
    SimConfig config;
    {
        const std::string err = apply_common(common, config);
        if (!err.empty()) {
            return usage_error(err);
        }
    }
    const fsmh_sim::ScenarioRules& rules = fsmh_sim::scenario_rules(config.scenario);
    std::string needed;
    bool complete = !model_name.empty();
    for (const fsmh_sim::CaseColumn& c : rules.columns()) {
        needed += std::string(c.option) + ", ";
        for (const ValueOption& v : values) {
            if (std::string(v.option) == c.option) {
                complete = complete && v.given;
            }
        }
    }
    if (!complete) {
        return usage_error("case (" + std::string(fsmh_sim::scenario_name(config.scenario)) + ") needs " + needed +
                           "and --model");
    }
    {
        const std::string bad = rules.check_case(spec);
        if (!bad.empty()) {
            return usage_error("case " + bad);
        }
    }
    if (!parse_model(model_name, config.model)) {
        return usage_error("--model must be one of " + std::string(kModelNames) + ", not '" + model_name + "'");
    }
    fsmh_sim::TransportFactory factory;
    std::string transport_name;
    std::size_t slots = 1;
    {
        CommonOptions one = common;
        one.slots = 1;
        const std::string err = transport_from(one, factory, transport_name, slots);
        if (!err.empty()) {
            return usage_error(err);
        }
    }
    std::vector<fsmh_sim::TraceRow> rows;
    fsmh_sim::CaseResult r;
    {
        std::unique_ptr<fsmh_sim::Transport> transport = factory(config);
        if (!transport->error().empty()) {
            return failure(transport->error());
        }
        r = fsmh_sim::run_case(spec, config, *transport, &rows);
        if (!r.ok) {
            return failure(transport->error());
        }
    }
    if (!trace_path.empty()) {
        std::string err;
        if (!fsmh_sim::write_file_atomic(trace_path, fsmh_sim::trace_csv(rows), err)) {
            return failure(err);
        }
    }
    const double rate = static_cast<double>(config.rate_hz);
    const bool cut_in = config.scenario == fsmh_sim::ScenarioKind::cut_in;
    if (cut_in) {
        std::printf("case: ego %s km/h, cut-in %s km/h, gap %s m, lateral %s m/s; ",
                    fsmh_sim::format_double(spec.ego_kmh).c_str(), fsmh_sim::format_double(spec.cutin_kmh).c_str(),
                    fsmh_sim::format_double(spec.long_dist_m).c_str(), fsmh_sim::format_double(spec.lat_vel_mps).c_str());
    } else {
        std::printf("case: %s, %s; ", fsmh_sim::scenario_name(config.scenario), describe_case(rules, spec).c_str());
    }
    std::printf("model %s, param set %s, dt %s s, lateral actuation %s, lateral completion %s, lateral command %s, "
                "transport %s\n",
                fsmh::model_name(config.model), fsmh_sim::param_set_name(config.param_set),
                fsmh_sim::format_double(1.0 / rate).c_str(),
                config.lat_actuation == fsmh_sim::LatActuation::limited ? "limited" : "unlimited",
                fsmh_sim::lat_completion_name(config), fsmh_sim::lat_command_name(config), transport_name.c_str());
    if (cut_in) {
        std::printf("cut-in starts at tick %d (t = %.2f s)\n", r.n_preroll, r.n_preroll / rate);
    } else {
        std::printf("initial gap %.3f m; first control call at tick %d\n", r.initial_distance_m, r.first_control_step);
    }
    if (r.crash) {
        std::printf("outcome: COLLISION at tick %d (t = %.2f s, %.2f s after the cut-in start), type %d, "
                    "ego %.3f m/s, relative %.3f m/s, with %s\n",
                    r.crash_step, r.crash_step / rate, (r.crash_step - r.n_preroll) / rate, r.crash_type,
                    r.impact_speed_ego, r.impact_speed_rel, rules.vehicle_name(r.crash_with));
    } else {
        std::printf("outcome: no collision\n");
    }
    if (r.other_crash) {
        std::printf("the cut-out vehicle hits the stopped vehicle at tick %d\n", r.other_crash_step);
    }
    if (r.large_ttc_step >= 0) {
        std::printf("the CC driver's large-TTC rule ends the run at tick %d\n", r.large_ttc_step);
    }
    std::printf("react_step %d, max_pfs %.6g, max_cfs %.6g, min_ttc %s, min a_x %.3f m/s^2, end at tick %d\n",
                r.react_step, r.max_pfs, r.max_cfs,
                r.has_min_ttc ? (fsmh_sim::format_double(r.min_ttc) + " s").c_str() : "-", r.min_brake_ax, r.end_step);
    if (config.model == fsmh::Model::fsm_lc || config.model == fsmh::Model::fsm_h) {
        if (r.steered) {
            std::printf("steering from tick %d (t = %.2f s, %.2f s after the cut-in start), TTC there %.3f s\n",
                        r.switch_step, r.switch_step / rate, (r.switch_step - r.n_preroll) / rate, r.switch_ttc);
        } else {
            std::printf("no steering\n");
        }
    }
    std::printf("\nphase timeline:\n%s", fsmh_sim::phase_timeline(rows).c_str());
    if (!trace_path.empty()) {
        std::printf("trace: %s (%zu ticks)\n", trace_path.c_str(), rows.size());
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        return usage_error("no command given: sweep or case");
    }
    const std::string cmd = argv[1];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
        std::cout << kTopHelp;
        return 0;
    }
    if (cmd == "sweep") {
        return cmd_sweep(argc, argv);
    }
    if (cmd == "case") {
        return cmd_case(argc, argv);
    }
    return usage_error("unknown command '" + cmd + "'");
}
