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
    "fsmh-sim: UN R157 cut-in scenarios for the FSM, FSM-LC and FSM-H safety reference models\n"
    "\n"
    "usage: fsmh-sim <command> [options]\n"
    "\n"
    "commands:\n"
    "  sweep   run a grid or a case list for several models; write cases.csv and summary.json\n"
    "  case    run one case, print its outcome and phase timeline, optionally write a trace CSV\n"
    "\n"
    "Run `fsmh-sim <command> --help` for the options of each command.\n";

const char* kSweepHelp =
    "usage: fsmh-sim sweep (--grid paper|jrc-high | --cases FILE) --out DIR [options]\n"
    "\n"
    "  --grid NAME          paper (75,600 seeded cases) or jrc-high (14,040 cases)\n"
    "  --cases FILE         CSV with columns ego_kmh,cutin_kmh,long_dist,lat_vel (extra columns ignored)\n"
    "  --models LIST        comma-separated: fsm,fsm-lc,fsm-h (default: all three)\n"
    "  --out DIR            output directory (created if missing): cases.csv, summary.json, report.txt\n"
    "  --threads N          worker threads (default 1); results do not depend on N\n"
    "  --dt S               step size in seconds, 1/S must be a whole rate (default 0.1; 0.01 supported)\n"
    "  --seed N             seed of the paper grid generator (default 157); printed and stored\n"
    "  --every K            run every K-th case only (reduced sweeps; default 1)\n"
    "  --param-set NAME     paper (default) or jrc\n"
    "  --lat-actuation M    unlimited (default with paper) or limited (J_y rate limit; default with jrc)\n"
    "  --lat-completion C   latched (default: one completion to the clearance target) or reevaluated\n"
    "                       (eq. 6 every tick, fsmh before issue 13: the a_y chatter; not over socketcan)\n"
    "  --transport T        ideal (default), codec, loopback or socketcan (see README: data path)\n"
    "  --bus IFACE          SocketCAN interface for --transport socketcan (fsmh-ecu --lockstep runs there)\n"
    "  --slots N            cases run side by side on the bus, 1..16 (default 16 for bus transports)\n"
    "  --log FILE           write every frame of the run as a can-utils candump log (bus transports)\n"
    "  --fast-forward       stop exchanging with the reference once a case is inert (same results, faster)\n"
    "  --also-codec         also run the codec transport and print crashes per model, ideal vs codec\n"
    "  --quiet              no progress line on stderr\n";

const char* kCaseHelp =
    "usage: fsmh-sim case --ego KMH --cutin KMH --dist M --lat MPS --model NAME [options]\n"
    "\n"
    "  --ego KMH            ego speed, km/h\n"
    "  --cutin KMH          cut-in vehicle speed, km/h\n"
    "  --dist M             initial bumper gap, m\n"
    "  --lat MPS            cut-in lateral speed, m/s (0: no cut-in)\n"
    "  --model NAME         fsm, fsm-lc or fsm-h\n"
    "  --trace FILE         write a per-tick CSV with every signal\n"
    "  --dt S, --param-set NAME, --lat-actuation M, --lat-completion C, --transport T, --bus IFACE,\n"
    "  --log FILE           as for sweep\n";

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
    if (name == "fsm") {
        m = fsmh::Model::fsm;
    } else if (name == "fsm-lc") {
        m = fsmh::Model::fsm_lc;
    } else if (name == "fsm-h") {
        m = fsmh::Model::fsm_h;
    } else {
        return false;
    }
    return true;
}

/// Options shared by sweep and case. Returns "" or an error message.
struct CommonOptions {
    double dt_s = 0.1;
    std::string param_set = "paper";
    std::string lat_actuation;  // empty: the param set's default
    std::string lat_completion = "latched";
    std::string transport = "ideal";
    std::string bus;            // socketcan interface
    long long slots = 0;        // 0: default per transport
    std::string log_path;       // candump log of the run's frames (loopback, socketcan)
};

std::string apply_common(const CommonOptions& o, SimConfig& config) {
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

/// Consume a common option at argv[i]; returns 1 if consumed (i advanced), 0 if not, -1 on error.
int take_common(int argc, char** argv, int& i, CommonOptions& o, std::string& err) {
    const std::string a = argv[i];
    if (a != "--dt" && a != "--param-set" && a != "--lat-actuation" && a != "--lat-completion" &&
        a != "--transport" && a != "--bus" && a != "--slots" && a != "--log") {
        return 0;
    }
    if (i + 1 >= argc) {
        err = a + " needs a value";
        return -1;
    }
    const std::string v = argv[++i];
    if (a == "--dt") {
        if (!parse_double(v, o.dt_s)) {
            err = "--dt needs a number, not '" + v + "'";
            return -1;
        }
    } else if (a == "--param-set") {
        o.param_set = v;
    } else if (a == "--transport") {
        o.transport = v;
    } else if (a == "--bus") {
        o.bus = v;
    } else if (a == "--slots") {
        if (!parse_int(v, o.slots) || o.slots < 1 || o.slots > 16) {
            err = "--slots needs a whole number in 1..16, not '" + v + "'";
            return -1;
        }
    } else if (a == "--log") {
        o.log_path = v;
    } else if (a == "--lat-completion") {
        o.lat_completion = v;
    } else {
        o.lat_actuation = v;
    }
    return 1;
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
    CommonOptions common;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        std::string err;
        const int c = take_common(argc, argv, i, common, err);
        if (c < 0) {
            return usage_error(err);
        }
        if (c > 0) {
            continue;
        }
        if (a == "--help" || a == "-h") {
            std::cout << kSweepHelp;
            return 0;
        }
        if (a == "--quiet") {
            quiet = true;
            continue;
        }
        if (a == "--fast-forward") {
            fast_forward = true;
            continue;
        }
        if (a == "--also-codec") {
            also_codec = true;
            continue;
        }
        if (i + 1 >= argc) {
            return usage_error(a.rfind("--", 0) == 0 ? a + " needs a value" : "unexpected argument '" + a + "'");
        }
        const std::string v = argv[++i];
        if (a == "--grid") {
            grid = v;
        } else if (a == "--cases") {
            cases_file = v;
        } else if (a == "--models") {
            models_arg = v;
        } else if (a == "--out") {
            out_dir = v;
        } else if (a == "--threads") {
            if (!parse_int(v, threads) || threads < 1 || threads > 256) {
                return usage_error("--threads needs a whole number in 1..256, not '" + v + "'");
            }
        } else if (a == "--seed") {
            if (!parse_int(v, seed) || seed < 0) {
                return usage_error("--seed needs a non-negative whole number, not '" + v + "'");
            }
        } else if (a == "--every") {
            if (!parse_int(v, every) || every < 1) {
                return usage_error("--every needs a whole number >= 1, not '" + v + "'");
            }
        } else {
            return usage_error("unknown option '" + a + "' for sweep");
        }
    }
    if (grid.empty() == cases_file.empty()) {
        return usage_error("sweep needs exactly one of --grid paper|jrc-high and --cases FILE");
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
    // Models.
    {
        std::string item;
        for (std::size_t k = 0; k <= models_arg.size(); ++k) {
            if (k == models_arg.size() || models_arg[k] == ',') {
                fsmh::Model m{};
                if (!parse_model(item, m)) {
                    return usage_error("--models takes fsm, fsm-lc, fsm-h; not '" + item + "'");
                }
                for (fsmh::Model seen : req.models) {
                    if (seen == m) {
                        return usage_error("--models names '" + item + "' twice");
                    }
                }
                req.models.push_back(m);
                item.clear();
            } else {
                item.push_back(models_arg[k]);
            }
        }
    }
    std::vector<CaseSpec> cases;
    if (!grid.empty()) {
        if (grid == "paper") {
            cases = fsmh_sim::grid_paper(static_cast<std::uint64_t>(seed));
            meta.has_seed = true;
            meta.seed = static_cast<std::uint64_t>(seed);
        } else if (grid == "jrc-high") {
            cases = fsmh_sim::grid_jrc_high();
        } else {
            return usage_error("--grid must be paper or jrc-high, not '" + grid + "'");
        }
        meta.grid = grid;
    } else {
        std::string err;
        if (!fsmh_sim::read_case_file(cases_file, cases, err)) {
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
            std::snprintf(line, sizeof(line), "  %-7s %6d | codec %6d  (%d cases differ)\n",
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

int cmd_case(int argc, char** argv) {
    CaseSpec spec;
    bool have[4] = {false, false, false, false};
    std::string model_name;
    std::string trace_path;
    CommonOptions common;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        std::string err;
        const int c = take_common(argc, argv, i, common, err);
        if (c < 0) {
            return usage_error(err);
        }
        if (c > 0) {
            continue;
        }
        if (a == "--help" || a == "-h") {
            std::cout << kCaseHelp;
            return 0;
        }
        if (i + 1 >= argc) {
            return usage_error(a.rfind("--", 0) == 0 ? a + " needs a value" : "unexpected argument '" + a + "'");
        }
        const std::string v = argv[++i];
        double* target = nullptr;
        int slot = -1;
        if (a == "--ego") {
            target = &spec.ego_kmh;
            slot = 0;
        } else if (a == "--cutin") {
            target = &spec.cutin_kmh;
            slot = 1;
        } else if (a == "--dist") {
            target = &spec.long_dist_m;
            slot = 2;
        } else if (a == "--lat") {
            target = &spec.lat_vel_mps;
            slot = 3;
        } else if (a == "--model") {
            model_name = v;
        } else if (a == "--trace") {
            trace_path = v;
        } else {
            return usage_error("unknown option '" + a + "' for case");
        }
        if (target != nullptr) {
            if (!parse_double(v, *target)) {
                return usage_error(a + " needs a number, not '" + v + "'");
            }
            have[slot] = true;
        }
    }
    if (!have[0] || !have[1] || !have[2] || !have[3] || model_name.empty()) {
        return usage_error("case needs --ego, --cutin, --dist, --lat and --model");
    }
    if (!(spec.ego_kmh > 0.0) || spec.ego_kmh > 360.0 || spec.cutin_kmh < 0.0 || spec.cutin_kmh > 360.0 ||
        spec.long_dist_m < 0.0 || spec.lat_vel_mps < 0.0) {
        return usage_error("case values out of range: --ego in (0, 360], --cutin in [0, 360], --dist >= 0, --lat >= 0");
    }
    SimConfig config;
    if (!parse_model(model_name, config.model)) {
        return usage_error("--model must be fsm, fsm-lc or fsm-h, not '" + model_name + "'");
    }
    {
        const std::string err = apply_common(common, config);
        if (!err.empty()) {
            return usage_error(err);
        }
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
    std::printf("case: ego %s km/h, cut-in %s km/h, gap %s m, lateral %s m/s; model %s, param set %s, dt %s s, "
                "lateral actuation %s, lateral completion %s, transport %s\n",
                fsmh_sim::format_double(spec.ego_kmh).c_str(), fsmh_sim::format_double(spec.cutin_kmh).c_str(),
                fsmh_sim::format_double(spec.long_dist_m).c_str(), fsmh_sim::format_double(spec.lat_vel_mps).c_str(),
                fsmh::model_name(config.model), fsmh_sim::param_set_name(config.param_set),
                fsmh_sim::format_double(1.0 / rate).c_str(),
                config.lat_actuation == fsmh_sim::LatActuation::limited ? "limited" : "unlimited",
                fsmh_sim::lat_completion_name(config), transport_name.c_str());
    std::printf("cut-in starts at tick %d (t = %.2f s)\n", r.n_preroll, r.n_preroll / rate);
    if (r.crash) {
        std::printf("outcome: COLLISION at tick %d (t = %.2f s, %.2f s after the cut-in start), type %d, "
                    "ego %.3f m/s, relative %.3f m/s\n",
                    r.crash_step, r.crash_step / rate, (r.crash_step - r.n_preroll) / rate, r.crash_type,
                    r.impact_speed_ego, r.impact_speed_rel);
    } else {
        std::printf("outcome: no collision\n");
    }
    std::printf("react_step %d, max_pfs %.6g, max_cfs %.6g, min_ttc %.6g s, min a_x %.3f m/s^2\n", r.react_step,
                r.max_pfs, r.max_cfs, r.min_ttc, r.min_brake_ax);
    if (config.model != fsmh::Model::fsm) {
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
