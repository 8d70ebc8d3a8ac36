// fsmh-sim — command line: `sweep`, `sensitivity`, `merge` (cli_study.cpp) and `case` (see --help of each).
//
// Errors: one line on stderr starting "fsmh-sim: ", exit 2 for bad arguments,
// 1 for failures while running; output files are written atomically.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_options.hpp"
#include "cli_study.hpp"
#include "fsmh_sim/scenario.hpp"
#include "fsmh_sim/sensor.hpp"
#include "fsmh_sim/trace.hpp"

namespace {

using fsmh_sim::CaseSpec;
using fsmh_sim::SimConfig;
using namespace fsmh_sim::cli;

const char* kTopHelp =
    "fsmh-sim: UN R157 scenarios for the FSM, FSM-LC and FSM-H safety reference models and the regulation's\n"
    "CC driver, RSS and Reg157 references\n"
    "\n"
    "usage: fsmh-sim <command> [options]\n"
    "\n"
    "commands:\n"
    "  sweep        run a grid or a case list for several models; write cases.csv and summary.json\n"
    "  sensitivity  a sweep for every combination of varied parameters or sensor settings; sensitivity.csv\n"
    "  merge        put the shard files of a sweep or sensitivity run with --shard K/N together\n"
    "  case         run one case, print its outcome and phase timeline, optionally write a trace CSV\n"
    "\n"
    "Run `fsmh-sim <command> --help` for the options of each command. fsmh-sim-mpi (built when CMake finds\n"
    "MPI) runs sweep and sensitivity across MPI ranks: mpirun -np N fsmh-sim-mpi sweep ... (README).\n";

const char* kCaseHelp =
    "usage: fsmh-sim case [--scenario S] <case values> --model NAME [options]\n"
    "\n"
    "  --scenario S         cut-in (default), cut-out, car-following or cut-in-occupied\n"
    "  case values, cut-in:        --ego KMH --cutin KMH --dist M --lat MPS (cut-in lateral speed, 0: none)\n"
    "               cut-in-occupied: the cut-in's and --occupied-lanes N (0 none, 1 the escape lane,\n"
    "                              2 both adjacent lanes) --occupant-dx M --occupant-dv KMH\n"
    "               cut-out:       --velocity KMH --front-distance M --lateral-velocity MPS (< 0)\n"
    "               car-following: --max-deceleration G --velocity KMH\n"
    "               cut-out and car-following, optional: --initial-distance M (default: the model's own)\n"
    "  --model NAME         fsm, fsm-lc, fsm-h, cc-driver, rss or reg157\n"
    "  --trace FILE         write a per-tick CSV with every signal (with --sensor: the perception columns are\n"
    "                       what the controller saw, the world columns the truth)\n"
    "  --sensor SPEC        the imperfect sensor of sweep --sensor; the noise is seeded from the case's values,\n"
    "                       so the case gets the same noise here as in any sweep\n"
    "  --dt S, --param-set NAME, --lat-actuation M, --lat-completion C, --lat-command L, --transport T, --bus IFACE,\n"
    "  --log FILE           as for sweep\n";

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
    std::string sensor_arg;
    t.value("--sensor", [&sensor_arg](const std::string& v) {
        sensor_arg = v;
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
    fsmh_sim::SensorSpec sensor;
    {
        std::string err;
        if (!sensor_arg.empty() && !fsmh_sim::parse_sensor(sensor_arg, sensor, err)) {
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
        r = sensor.active() ? fsmh_sim::run_case_sensed(spec, config, sensor, *transport, &rows)
                            : fsmh_sim::run_case(spec, config, *transport, &rows);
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
    const bool cut_in = fsmh_sim::is_cut_in_family(config.scenario);
    if (config.scenario == fsmh_sim::ScenarioKind::cut_in) {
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
    if (sensor.active()) {
        std::printf("sensor: %s\n", fsmh_sim::sensor_text(sensor).c_str());
    }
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

int run_command(int argc, char** argv, fsmh_sim::ProcessGroup& group) {
    if (argc < 2) {
        return usage_error("no command given: sweep, sensitivity, merge or case");
    }
    const std::string cmd = argv[1];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
        std::cout << kTopHelp;
        return 0;
    }
    if (cmd == "sweep") {
        return cmd_study(fsmh_sim::StudyKind::sweep, argc, argv, group);
    }
    if (cmd == "sensitivity") {
        return cmd_study(fsmh_sim::StudyKind::sensitivity, argc, argv, group);
    }
    if (group.size() > 1 && (cmd == "merge" || cmd == "case")) {
        return usage_error(cmd + " runs in one process: use fsmh-sim, not " + std::to_string(group.size()) +
                           " MPI ranks");
    }
    if (cmd == "merge") {
        return cmd_merge(argc, argv);
    }
    if (cmd == "case") {
        return cmd_case(argc, argv);
    }
    return usage_error("unknown command '" + cmd + "'");
}

}  // namespace

int main(int argc, char** argv) {
    fsmh_sim::ProcessGroup& group = start_process_group(argc, argv);
    const int rc = run_command(argc, argv, group);
    end_process_group();
    return rc;
}
