// fsmh-sim — the command line's shared pieces (see cli_options.hpp).
#include "cli_options.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>

namespace fsmh_sim {
namespace cli {

int usage_error(const std::string& msg) {
    std::cerr << "fsmh-sim: " << msg << " (see fsmh-sim --help)\n";
    return kExitUsage;
}

int failure(const std::string& msg) {
    std::cerr << "fsmh-sim: " << msg << "\n";
    return kExitFailure;
}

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

const char* const kModelNames = "fsm, fsm-lc, fsm-h, cc-driver, rss, reg157";

std::string OptionTable::parse(const std::vector<std::string>& args, const std::string& command) const {
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "--help" || a == "-h") {
            return "help";
        }
        const Option* o = find(a);
        if (o == nullptr) {
            if (a.rfind("--", 0) != 0 && positional_) {
                const std::string err = positional_(a);
                if (!err.empty()) {
                    return err;
                }
                continue;
            }
            return (a.rfind("--", 0) == 0) ? "unknown option '" + a + "' for " + command
                                           : "unexpected argument '" + a + "'";
        }
        std::string v;
        if (o->takes_value) {
            if (i + 1 >= args.size()) {
                return a + " needs a value";
            }
            v = args[++i];
        }
        const std::string err = o->handler(v);
        if (!err.empty()) {
            return err;
        }
    }
    return "";
}

const OptionTable::Option* OptionTable::find(const std::string& name) const {
    for (const Option& o : options_) {
        if (o.name == name) {
            return &o;
        }
    }
    return nullptr;
}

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
    t.value("--lat-command", [&o](const std::string& v) {
        o.lat_command = v;
        return std::string();
    });
    t.value("--lat-completion", [&o](const std::string& v) {
        o.lat_completion = v;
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
    if (!parse_scenario(o.scenario, config.scenario)) {
        return "--scenario must be cut-in, cut-out, car-following or cut-in-occupied, not '" + o.scenario + "'";
    }
    const double rate = 1.0 / o.dt_s;
    const double rounded = std::round(rate);
    if (!(o.dt_s > 0.0) || rounded < 1.0 || rounded > 1000.0 || std::fabs(rate - rounded) > 1e-9 * rounded) {
        return "--dt must be 1/N seconds for a whole rate N in 1..1000 (e.g. 0.1 or 0.01)";
    }
    config.rate_hz = static_cast<std::int32_t>(rounded);
    if (o.param_set == "paper") {
        config.param_set = ParamSet::paper;
    } else if (o.param_set == "jrc") {
        config.param_set = ParamSet::jrc;
    } else {
        return "--param-set must be paper or jrc, not '" + o.param_set + "'";
    }
    if (o.lat_actuation.empty()) {
        config.lat_actuation = (config.param_set == ParamSet::paper) ? LatActuation::unlimited
                                                                                : LatActuation::limited;
    } else if (o.lat_actuation == "limited") {
        config.lat_actuation = LatActuation::limited;
    } else if (o.lat_actuation == "unlimited") {
        config.lat_actuation = LatActuation::unlimited;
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
        config.lat_command = LatCommand::set_default;
    } else if (o.lat_command == "jerk-limited") {
        config.lat_command = LatCommand::jerk_limited;
    } else if (o.lat_command == "step") {
        config.lat_command = LatCommand::step;
    } else {
        return "--lat-command must be jerk-limited or step, not '" + o.lat_command + "'";
    }
    if (config.lat_command == LatCommand::jerk_limited && config.lat_completion_latched == 0U) {
        return "--lat-command jerk-limited needs --lat-completion latched (the re-evaluated completion commands steps)";
    }
    return "";
}

/// The transport factory of the common options, or an error message.
std::string transport_from(const CommonOptions& o, TransportFactory& factory, std::string& name,
                           std::size_t& slots) {
    TransportKind kind{};
    if (!parse_transport(o.transport, kind)) {
        return "--transport must be ideal, codec, loopback or socketcan, not '" + o.transport + "'";
    }
    if (kind == TransportKind::socketcan && o.bus.empty()) {
        return "--transport socketcan needs --bus IFACE (an fsmh-ecu --lockstep must run on it)";
    }
    if (kind == TransportKind::socketcan && o.lat_completion != "latched") {
        // The external fsmh-ecu runs its parameter set's defaults; nothing on the wire configures it.
        return "--lat-completion " + o.lat_completion + " is not available over socketcan (fsmh-ecu runs latched)";
    }
    if (kind == TransportKind::socketcan && !o.lat_command.empty()) {
        return "--lat-command is not available over socketcan (fsmh-ecu runs its param set's lateral command)";
    }
    if (kind == TransportKind::socketcan && o.param_set == "paper" && o.lat_actuation == "limited") {
        // In process the limited actuation selects the jerk-limited command; fsmh-ecu runs paper's steps.
        return "--lat-actuation limited with --param-set paper is not available over socketcan (fsmh-ecu runs the "
               "paper set's step lateral command)";
    }
    if (kind != TransportKind::socketcan && !o.bus.empty()) {
        return "--bus is only for --transport socketcan";
    }
    const bool wire = (kind == TransportKind::loopback || kind == TransportKind::socketcan);
    if (!o.log_path.empty() && !wire) {
        return "--log needs a bus transport (loopback or socketcan)";
    }
    slots = (o.slots > 0) ? static_cast<std::size_t>(o.slots) : (wire ? 16U : 1U);
    name = transport_name(kind);
    factory = make_transport_factory(kind, slots, o.bus, o.log_path);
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

}  // namespace cli
}  // namespace fsmh_sim
