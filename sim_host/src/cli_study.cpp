// fsmh-sim — the study commands: `sweep`, `sensitivity` and `merge` (see their --help). A sweep or a
// sensitivity study runs in this process, as one shard of several (--shard K/N), or as one rank of
// fsmh-sim-mpi; the writer (this process, rank 0, or merge) writes the same bytes in every case.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <utility>

#include "cli_options.hpp"
#include "cli_study.hpp"
#include "fsmh_sim/distribute.hpp"

namespace fsmh_sim {
namespace cli {

namespace {

const char* kSweepHelp =
    "usage: fsmh-sim sweep [--scenario S] (--grid NAME | --cases FILE) --out DIR [options]\n"
    "\n"
    "  --scenario S         cut-in (default), cut-out, car-following or cut-in-occupied\n"
    "  --grid NAME          cut-in: paper (75,600 seeded cases), jrc-high (14,040) or jrc-low (15,930);\n"
    "                       cut-out: jrc (5,850); car-following: jrc (1,121);\n"
    "                       cut-in-occupied: occupied (97,650 seeded: 3,150 paper cut-ins x 31 occupancies)\n"
    "  --cases FILE         CSV with the scenario's case columns (extra columns ignored): cut-in\n"
    "                       ego_kmh,cutin_kmh,long_dist,lat_vel; cut-out velocity,front_distance,lateral_velocities;\n"
    "                       car-following max_deceleration,velocity; cut-in-occupied the cut-in's and\n"
    "                       occupied_lanes,occupant_dx,occupant_dv\n"
    "  --models LIST        comma-separated: fsm,fsm-lc,fsm-h,cc-driver,rss,reg157, or all\n"
    "                       (default: fsm,fsm-lc,fsm-h)\n"
    "  --out DIR            output directory (created if missing): cases.csv, summary.json, report.txt\n"
    "  --threads N          sweep threads (default 1; cases.csv is written beside them); results\n"
    "                       do not depend on N\n"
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
    "  --sensor SPEC        an imperfect sensor between the world and the controller, per case, seeded from\n"
    "                       the case's values: KEY=VALUE,... with latency (ticks, 0..50), sigma_x, sigma_y (m),\n"
    "                       sigma_v, sigma_vy, sigma_ego (m/s), dropout (probability per tick), dropout_ticks\n"
    "                       (default 3), delay_ego (1, default: the latency delays the ego's own states too; 0:\n"
    "                       only the object list), seed (default 0); e.g. latency=2,sigma_x=0.2,sigma_v=0.1,dropout=0.05.\n"
    "                       Every case then runs tick by tick (the fast path's early ends assume true perception)\n"
    "  --shard K/N          run only the K-th of N shares of the jobs and write DIR/shard-K-of-N.bin; once all\n"
    "                       N are there, `fsmh-sim merge DIR` writes the outputs of the whole sweep\n"
    "  --transport T        ideal (default), codec, loopback or socketcan (see README: data path)\n"
    "  --bus IFACE          SocketCAN interface for --transport socketcan (fsmh-ecu --lockstep runs there)\n"
    "  --slots N            cases run side by side on the bus, 1..16 (default 16 for bus transports)\n"
    "  --log FILE           write every frame of the run as a can-utils candump log (bus transports)\n"
    "  --fast-forward       stop exchanging with the reference once a case is inert (same results, faster)\n"
    "  --also-codec         also run the codec transport and print crashes per model, ideal vs codec\n"
    "  --exhaustive         ideal transport: simulate every tick of every case (the reference path; the\n"
    "                       default ends a case once its outcome is proven settled; same bytes, faster)\n"
    "  --quiet              no progress line on stderr\n";

const char* kSensitivityHelp =
    "usage: fsmh-sim sensitivity --vary NAME=FROM:TO:STEP [--vary ...] (--grid NAME | --cases FILE) --out DIR\n"
    "                            [options]\n"
    "\n"
    "A full-factorial study: every combination of the --vary values is one setting, run as a sweep with\n"
    "those values on top of the parameter set; every setting is checked with prepare() before anything runs.\n"
    "\n"
    "  --vary NAME=SPEC     NAME: a real-valued fsmh::Params field, with or without its unit suffix (tau,\n"
    "                       tau_check_lane_s, b_comf, b_max, a_y_comf, a_y_evasive, lat_jerk, lat_clearance,\n"
    "                       d_margin, pfs_gap_margin, ...; the table in lib/include/fsmh/params.hpp), or a\n"
    "                       sensor key (latency, sigma_x, sigma_y, sigma_v, sigma_vy, sigma_ego, dropout,\n"
    "                       dropout_ticks, delay_ego, seed). SPEC: FROM:TO:STEP (TO included), or V1,V2,..., or V.\n"
    "                       Repeatable (up to 8); the first --vary varies slowest\n"
    "  --out DIR            sensitivity.csv (one row per setting and model), summary.json, report.txt\n"
    "  --setting-cases      also DIR/settings/NNN/cases.csv and summary.json for every setting\n"
    "  --sensor SPEC        the base sensor (as for sweep); sensor keys given to --vary replace its values\n"
    "  --shard K/N          as for sweep: DIR/shard-K-of-N.bin, then `fsmh-sim merge DIR`\n"
    "  --grid, --cases, --models, --threads, --seed, --every, --scenario, --dt, --param-set,\n"
    "  --lat-actuation, --lat-completion, --lat-command, --exhaustive, --quiet   as for sweep (in process: transport ideal)\n";

const char* kMergeHelp =
    "usage: fsmh-sim merge DIR [DIR ...] [--out OUT] [--quiet]\n"
    "\n"
    "Reads the shard files shard-K-of-N.bin of one sweep or sensitivity study (run with --shard K/N) from\n"
    "every DIR, checks that all N are there, complete and of the same study, and writes the study's outputs\n"
    "to OUT (default: the one DIR), byte for byte those of the run in one process. The shards' arguments\n"
    "are re-read: a --cases FILE must be readable from here as it was from the shards. The shard files stay.\n";

bool is_in_process(const std::string& transport) { return transport == "ideal" || transport == "codec"; }

}  // namespace

const char* sweep_help() { return kSweepHelp; }
const char* sensitivity_help() { return kSensitivityHelp; }
const char* merge_help() { return kMergeHelp; }

int parse_study_command(StudyKind kind, const std::vector<std::string>& args, StudyCommand& cmd, std::string& error) {
    const bool sensitivity = kind == StudyKind::sensitivity;
    const std::string name = study_kind_name(kind);
    std::string grid;
    std::string cases_file;
    std::string models_arg = "fsm,fsm-lc,fsm-h";
    std::string sensor_arg;
    std::string shard_arg;
    std::vector<std::string> vary_args;
    long long seed = static_cast<long long>(kDefaultPaperSeed);
    long long every = 1;
    bool fast_forward = false;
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
    t.value("--out", text(cmd.out_dir));
    t.value("--threads", [&cmd](const std::string& v) {
        return (parse_int(v, cmd.threads) && cmd.threads >= 1 && cmd.threads <= 256)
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
    t.value("--sensor", text(sensor_arg));
    t.value("--shard", text(shard_arg));
    t.flag("--quiet", [&cmd]() { cmd.quiet = true; });
    t.flag("--exhaustive", [&exhaustive]() { exhaustive = true; });
    if (sensitivity) {
        t.value("--vary", [&vary_args](const std::string& v) {
            vary_args.push_back(v);
            return std::string();
        });
        t.flag("--setting-cases", [&cmd]() { cmd.study.setting_cases = true; });
    } else {
        t.flag("--fast-forward", [&fast_forward]() { fast_forward = true; });
        t.flag("--also-codec", [&cmd]() { cmd.also_codec = true; });
    }
    error = t.parse(args, name);
    if (error == "help") {
        return kParseHelp;
    }
    if (!error.empty()) {
        return kExitUsage;
    }
    // What decides the outputs, for a merge to re-parse: everything but where this process writes and
    // how it runs (--out, --shard, --threads, --quiet), which the shards of one study may differ in.
    cmd.stored_args.clear();
    for (std::size_t k = 0; k < args.size(); ++k) {
        if (args[k] == "--shard" || args[k] == "--out" || args[k] == "--threads") {
            ++k;
        } else if (args[k] != "--quiet") {
            cmd.stored_args.push_back(args[k]);
        } else {
            // --quiet: how this process prints
        }
    }
    Study& study = cmd.study;
    study.kind = kind;
    SweepRequest& req = study.request;
    SweepMeta& meta = study.meta;
    if (sensitivity && vary_args.empty()) {
        error = "sensitivity needs at least one --vary NAME=FROM:TO:STEP";
        return kExitUsage;
    }
    if (grid.empty() == cases_file.empty()) {
        error = name + " needs exactly one of --grid NAME and --cases FILE";
        return kExitUsage;
    }
    if (cmd.out_dir.empty()) {
        error = name + " needs --out DIR";
        return kExitUsage;
    }
    error = apply_common(common, req.base);
    if (!error.empty()) {
        return kExitUsage;
    }
    error = parse_models(models_arg, req.models);
    if (!error.empty()) {
        return kExitUsage;
    }
    for (const std::string& v : vary_args) {
        VaryAxis axis;
        if (!parse_vary(v, axis, error)) {
            return kExitUsage;
        }
        study.axes.push_back(axis);
    }
    if (!sensor_arg.empty() && !parse_sensor(sensor_arg, req.sensor, error)) {
        return kExitUsage;
    }
    cmd.has_shard = !shard_arg.empty();
    if (cmd.has_shard && !parse_shard(shard_arg, cmd.shard, error)) {
        return kExitUsage;
    }
    std::vector<CaseSpec> cases;
    if (!grid.empty()) {
        if (!grid_by_name(req.base.scenario, grid, static_cast<std::uint64_t>(seed), cases, meta.has_seed, error)) {
            return kExitUsage;
        }
        meta.seed = static_cast<std::uint64_t>(seed);
        meta.grid = grid;
    } else {
        if (!read_case_file(cases_file, req.base.scenario, cases, error)) {
            return kExitFailure;
        }
        meta.grid = "file:" + cases_file;
    }
    meta.every = static_cast<std::int32_t>(every);
    if (every == 1) {
        req.cases = std::move(cases);
    } else {
        req.cases.reserve((cases.size() + static_cast<std::size_t>(every) - 1U) / static_cast<std::size_t>(every));
        for (std::size_t k = 0; k < cases.size(); k += static_cast<std::size_t>(every)) {
            req.cases.push_back(cases[k]);
        }
    }
    {
        std::size_t slots = 1;
        error = transport_from(common, req.transport, meta.transport, slots);
        if (!error.empty()) {
            return kExitUsage;
        }
        if (sensitivity && meta.transport != "ideal") {
            error = "sensitivity runs in process: --transport ideal only, not " + meta.transport;
            return kExitUsage;
        }
        if (!is_in_process(meta.transport) && cmd.threads != 1) {
            error = "--transport " + meta.transport + " runs one ECU: use --threads 1";
            return kExitUsage;
        }
        if (cmd.has_shard && !is_in_process(meta.transport)) {
            error = "--shard runs in process: --transport ideal or codec, not " + meta.transport;
            return kExitUsage;
        }
    }
    if (cmd.has_shard && cmd.also_codec) {
        error = "--also-codec is for a sweep in one process, not for --shard";
        return kExitUsage;
    }
    req.threads = static_cast<std::int32_t>(cmd.threads);
    req.progress = !cmd.quiet && !sensitivity;
    req.base.fast_forward = fast_forward;
    // In-process runs take the fast path unless --exhaustive asks for the tick-by-tick reference.
    req.fast = (meta.transport == "ideal") && !exhaustive;
    return 0;
}

int run_study_command(StudyCommand& cmd, ProcessGroup& group) {
    const Study& study = cmd.study;
    const bool rank0 = group.rank() == 0;
    {
        const std::string bad = check_study(study);
        if (!bad.empty()) {
            return rank0 ? usage_error(bad) : kExitUsage;
        }
    }
    if (group.size() > 1) {
        std::string bad;
        if (cmd.has_shard) {
            bad = "--shard is for runs without MPI: fsmh-sim-mpi splits the work across its " +
                  std::to_string(group.size()) + " ranks";
        } else if (cmd.also_codec) {
            bad = "--also-codec is for a sweep in one process, not across MPI ranks";
        } else if (!is_in_process(study.meta.transport)) {
            bad = "across MPI ranks a sweep runs in process: --transport ideal or codec, not " + study.meta.transport;
        } else {
            // fine
        }
        if (!bad.empty()) {
            return rank0 ? usage_error(bad) : kExitUsage;
        }
    }
    if (rank0) {
        std::string err;
        if (!make_dir(cmd.out_dir, err)) {
            return failure(err);
        }
        if (study.meta.has_seed) {
            std::cerr << "fsmh-sim: grid " << study.meta.grid << ", seed " << study.meta.seed << "\n";
        }
    }
    LocalExchange local;
    GroupExchange grouped(group);
    ShardExchange sharded(cmd.shard);
    ResultExchange& exchange = cmd.has_shard ? static_cast<ResultExchange&>(sharded)
                               : (group.size() > 1) ? static_cast<ResultExchange&>(grouped)
                                                    : static_cast<ResultExchange&>(local);
    const bool writes = rank0 && !cmd.has_shard;
    StudyWriter writer(study, cmd.out_dir);
    const std::size_t settings = setting_count(study);
    const bool show_settings = rank0 && !cmd.quiet && study.kind == StudyKind::sensitivity;
    const auto t_start = std::chrono::steady_clock::now();
    auto progress = [&](std::size_t s) {
        if (show_settings) {
            const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
            std::fprintf(stderr, "\r[fsmh-sim] setting %zu/%zu, %.1f s", s + 1U, settings, elapsed);
            if (s + 1U == settings) {
                std::fprintf(stderr, "\n");
            }
        }
    };
    StudyRun run;
    std::string err;
    if (!run_study(study, exchange, writes ? &writer : nullptr, progress, run, err)) {
        return rank0 ? failure(err) : kExitFailure;
    }
    const std::size_t per_setting = study.request.cases.size() * study.request.models.size();
    if (cmd.has_shard) {
        ShardHeader header;
        header.command = study_kind_name(study.kind);
        header.args = cmd.stored_args;
        header.partition = cmd.shard;
        header.fingerprint = study_fingerprint(study);
        header.settings = settings;
        const std::string path = cmd.out_dir + "/" + shard_file_name(cmd.shard);
        if (!sharded.write(path, header, err)) {
            return failure(err);
        }
        std::fprintf(stderr, "fsmh-sim: shard %u/%u: %zu of %zu case-runs in %.2f s wall on %lld thread(s); wrote %s"
                     " (when all %u are there: fsmh-sim merge %s)\n",
                     cmd.shard.index + 1U, cmd.shard.count, run.case_runs, per_setting * settings, run.wall_s,
                     cmd.threads, path.c_str(), cmd.shard.count, cmd.out_dir.c_str());
        return 0;
    }
    if (!writes) {
        return 0;
    }
    if (!writer.finish(err)) {
        return failure(err);
    }
    std::cout << writer.report();
    if (cmd.also_codec) {
        const int rc = print_codec_comparison(writer.sweep_request(), writer.sweep_result(), study.meta, cmd.out_dir);
        if (rc != 0) {
            return rc;
        }
    }
    const double runs = static_cast<double>(per_setting * settings);
    const double workers = static_cast<double>(cmd.threads) * static_cast<double>(group.size());
    const std::string ranks = (group.size() > 1) ? " x " + std::to_string(group.size()) + " MPI ranks" : "";
    if (study.kind == StudyKind::sweep) {
        std::fprintf(stderr,
                     "fsmh-sim: %zu cases x %zu models in %.2f s wall on %lld thread(s)%s: %.1f us per case-model\n",
                     study.request.cases.size(), study.request.models.size(), run.wall_s, cmd.threads, ranks.c_str(),
                     runs > 0.0 ? 1e6 * run.wall_s * workers / runs : 0.0);
    } else {
        std::fprintf(stderr,
                     "fsmh-sim: %zu settings x %zu cases x %zu models in %.2f s wall on %lld thread(s)%s: %.1f us per "
                     "case-model\n",
                     settings, study.request.cases.size(), study.request.models.size(), run.wall_s, cmd.threads,
                     ranks.c_str(), runs > 0.0 ? 1e6 * run.wall_s * workers / runs : 0.0);
    }
    return 0;
}

int print_codec_comparison(const SweepRequest& req, const SweepResult& result, const SweepMeta& meta,
                           const std::string& out_dir) {
    SweepRequest codec_req = req;
    codec_req.transport = make_transport_factory(TransportKind::codec, 1U, "", "");
    codec_req.progress = false;
    codec_req.fast = false;
    const SweepResult codec = run_sweep(codec_req);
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
        std::snprintf(line, sizeof(line), "  %-9s %6d | codec %6d  (%d cases differ)\n", fsmh::model_name(req.models[m]),
                      a, b, differ);
        table += line;
    }
    std::cout << table;
    std::string err;
    if (!write_file_atomic(out_dir + "/codec_cases.csv", cases_csv(codec_req, codec), err)) {
        return failure(err);
    }
    return 0;
}

int cmd_study(StudyKind kind, int argc, char** argv, ProcessGroup& group) {
    StudyCommand cmd;
    std::string error;
    const int rc = parse_study_command(kind, std::vector<std::string>(argv + 2, argv + argc), cmd, error);
    if (rc == kParseHelp) {
        if (group.rank() == 0) {
            std::cout << ((kind == StudyKind::sensitivity) ? kSensitivityHelp : kSweepHelp);
        }
        return 0;
    }
    if (rc != 0) {
        if (group.rank() != 0) {
            return rc;
        }
        return (rc == kExitUsage) ? usage_error(error) : failure(error);
    }
    return run_study_command(cmd, group);
}

int cmd_merge(int argc, char** argv) {
    std::vector<std::string> dirs;
    std::string out_dir;
    bool quiet = false;
    OptionTable t;
    t.positional([&dirs](const std::string& v) {
        dirs.push_back(v);
        return std::string();
    });
    t.value("--out", [&out_dir](const std::string& v) {
        out_dir = v;
        return std::string();
    });
    t.flag("--quiet", [&quiet]() { quiet = true; });
    {
        const std::string err = t.parse(argc, argv, 2, "merge");
        if (err == "help") {
            std::cout << kMergeHelp;
            return 0;
        }
        if (!err.empty()) {
            return usage_error(err);
        }
    }
    if (dirs.empty() && out_dir.empty()) {
        return usage_error("merge needs the shards' directory: fsmh-sim merge DIR [DIR ...] [--out OUT]");
    }
    if (dirs.empty()) {
        dirs.push_back(out_dir);
    }
    if (out_dir.empty()) {
        if (dirs.size() > 1U) {
            return usage_error("merge of several directories needs --out OUT");
        }
        out_dir = dirs.front();
    }
    std::vector<ShardReader> shards;
    std::string err;
    if (!open_shards(dirs, shards, err)) {
        return failure("merge: " + err);
    }
    const ShardHeader& header = shards.front().header();
    StudyKind kind = StudyKind::sweep;
    if (header.command == "sensitivity") {
        kind = StudyKind::sensitivity;
    } else if (header.command != "sweep") {
        return failure("merge: " + shards.front().path() + " names the unknown command '" + header.command + "'");
    }
    StudyCommand cmd;
    std::vector<std::string> args = header.args;
    args.push_back("--out");
    args.push_back(out_dir);
    if (parse_study_command(kind, args, cmd, err) != 0) {
        return failure("merge: cannot rebuild the study from " + shards.front().path() + ": " + err);
    }
    {
        const std::string bad = check_study(cmd.study);
        if (!bad.empty()) {
            return failure("merge: the shards' study is invalid here: " + bad);
        }
    }
    if (!make_dir(out_dir, err)) {
        return failure(err);
    }
    StudyWriter writer(cmd.study, out_dir);
    if (!merge_shards(cmd.study, shards, writer, err)) {
        return failure("merge: " + err);
    }
    if (!writer.finish(err)) {
        return failure(err);
    }
    std::cout << writer.report();
    if (!quiet) {
        std::fprintf(stderr, "fsmh-sim: merged %zu shards of a %s into %s\n", shards.size(), header.command.c_str(),
                     out_dir.c_str());
    }
    return 0;
}

}  // namespace cli
}  // namespace fsmh_sim
