// fsmh-sim — the command line's shared pieces: the option table every command parses with, the
// options of sweep, sensitivity and case (scenario, dt, parameter set, transport ...), and the
// one-line error convention (docs/design.md "Command lines: one line, non-zero exit": exit 2 usage, 1 failure).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "fsmh_sim/bus_transport.hpp"
#include "fsmh_sim/study.hpp"

namespace fsmh_sim {
namespace cli {

constexpr int kExitUsage = 2;
constexpr int kExitFailure = 1;

/// "fsmh-sim: MSG (see fsmh-sim --help)" on stderr; returns kExitUsage.
int usage_error(const std::string& msg);
/// "fsmh-sim: MSG" on stderr; returns kExitFailure.
int failure(const std::string& msg);

bool parse_double(const std::string& text, double& out);
bool parse_int(const std::string& text, long long& out);
bool parse_model(const std::string& name, fsmh::Model& m);
extern const char* const kModelNames;
/// "fsm,rss" or "all" into models; "" or the error.
std::string parse_models(const std::string& list, std::vector<fsmh::Model>& models);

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
    /// Arguments that are not options (merge's directories); without a handler they are an error.
    void positional(Handler h) { positional_ = std::move(h); }
    /// "" when every argument was taken; "help" when --help was given; else the error.
    std::string parse(const std::vector<std::string>& args, const std::string& command) const;
    std::string parse(int argc, char** argv, int first, const std::string& command) const {
        return parse(std::vector<std::string>(argv + first, argv + argc), command);
    }

private:
    struct Option {
        std::string name;
        bool takes_value;
        Handler handler;
    };
    const Option* find(const std::string& name) const;
    std::vector<Option> options_;
    Handler positional_;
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

void add_common(OptionTable& t, CommonOptions& o);
/// "" or the error: the common options into a configuration.
std::string apply_common(const CommonOptions& o, SimConfig& config);
/// The transport factory of the common options, or an error message.
std::string transport_from(const CommonOptions& o, TransportFactory& factory, std::string& name, std::size_t& slots);
/// mkdir -p; false with one line.
bool make_dir(const std::string& dir, std::string& err);

}  // namespace cli
}  // namespace fsmh_sim
