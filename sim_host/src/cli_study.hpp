// fsmh-sim — the study commands (sweep, sensitivity, merge) and the process group an executable runs
// in (fsmh-sim: one process, process_single.cpp; fsmh-sim-mpi: MPI ranks, mpi/process_mpi.cpp).
#pragma once

#include <string>
#include <vector>

#include "fsmh_sim/distribute.hpp"

namespace fsmh_sim {
namespace cli {

/// parse_study_command()'s answer to --help.
constexpr int kParseHelp = -1;

/// A parsed `sweep` or `sensitivity` command line.
struct StudyCommand {
    Study study;
    std::string out_dir;
    long long threads = 1;
    bool quiet = false;
    bool also_codec = false;
    bool has_shard = false;
    Partition shard{};
    /// The arguments without --out, --shard, --threads and --quiet: what a shard file keeps for merge.
    std::vector<std::string> stored_args;
};

/// The arguments after the command name into `cmd`: 0, kParseHelp, or kExitUsage / kExitFailure with
/// the one-line `error` (not printed).
int parse_study_command(StudyKind kind, const std::vector<std::string>& args, StudyCommand& cmd, std::string& error);
/// Check, run (this process's partition) and write; prints on rank 0 only. The exit status.
int run_study_command(StudyCommand& cmd, ProcessGroup& group);
/// `fsmh-sim sweep|sensitivity ARGS`: parse, then run_study_command().
int cmd_study(StudyKind kind, int argc, char** argv, ProcessGroup& group);
/// `fsmh-sim merge DIR... [--out OUT]`.
int cmd_merge(int argc, char** argv);
/// --also-codec: the sweep again through the codec transport, the crash table ideal vs codec, codec_cases.csv.
int print_codec_comparison(const SweepRequest& req, const SweepResult& result, const SweepMeta& meta,
                           const std::string& out_dir);

const char* sweep_help();
const char* sensitivity_help();
const char* merge_help();

/// The process group of this executable: started before the command runs, ended after it.
ProcessGroup& start_process_group(int& argc, char**& argv);
void end_process_group();

}  // namespace cli
}  // namespace fsmh_sim
