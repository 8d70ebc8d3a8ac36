// fsmh-sim — a study beyond one process: a group of processes (MPI ranks) gathering each setting's
// results at rank 0, and shard files (--shard K/N) that `fsmh-sim merge` puts together
// (docs/reference-simulation.md "Studies"; README "Beyond one machine").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fsmh_sim/study.hpp"

namespace fsmh_sim {

/// The processes running one study side by side. fsmh-sim links the single-process group;
/// fsmh-sim-mpi links the MPI one (sim_host/mpi/).
class ProcessGroup {
public:
    virtual ~ProcessGroup() = default;
    virtual int rank() const = 0;
    virtual int size() const = 0;
    /// "single process" or "MPI (Open MPI 4.1.4)" etc.
    virtual std::string name() const = 0;
    /// Collective: every process passes its bytes; rank 0 receives every rank's, in rank order.
    virtual bool gather(const std::string& mine, std::vector<std::string>& all, std::string& error) = 0;
};

/// Rank r of N runs partition r of N of every setting; rank 0 gathers the others' results.
class GroupExchange final : public ResultExchange {
public:
    explicit GroupExchange(ProcessGroup& group) : group_(group) {}
    Partition partition() const override;
    bool exchange(std::size_t setting, const SweepRequest& request, SweepResult& result, std::string& error) override;

private:
    ProcessGroup& group_;
};

/// "K/N" with 1 <= K <= N <= 100000 into the 0-based partition K-1 of N.
bool parse_shard(const std::string& text, Partition& partition, std::string& error);
/// "shard-K-of-N.bin" (K 1-based) for partition K-1 of N.
std::string shard_file_name(Partition partition);

/// What a shard file says about itself.
struct ShardHeader {
    std::string command;            ///< "sweep" or "sensitivity"
    std::vector<std::string> args;  ///< the command's arguments but --out, --shard, --threads, --quiet: merge re-parses them
    Partition partition{};
    std::uint64_t fingerprint = 0U; ///< study_fingerprint() of the study that ran
    std::uint64_t settings = 0U;
};

/// Keeps this shard's results of every setting and writes them into one file at the end:
///   "FSMHSHRD", u32 version 1, u32 K-1, u32 N, u64 fingerprint, the command, the arguments, u64
///   settings, per setting u64 length + encode_results(), u64 FNV-1a of everything before, "FSMHEND\0"
/// (integers little-endian; strings as u64 length + bytes), through write_file_atomic(): a shard that
/// is killed leaves no file, a damaged file fails the checksum.
class ShardExchange final : public ResultExchange {
public:
    explicit ShardExchange(Partition partition) : partition_(partition) {}
    Partition partition() const override { return partition_; }
    bool exchange(std::size_t setting, const SweepRequest& request, SweepResult& result, std::string& error) override;
    bool write(const std::string& path, const ShardHeader& header, std::string& error) const;

private:
    Partition partition_;
    std::vector<std::string> blocks_;
};

/// A shard file, checked whole (end marker, checksum, structure) when opened; blocks read one by one.
class ShardReader {
public:
    bool open(const std::string& path, std::string& error);
    const ShardHeader& header() const { return header_; }
    const std::string& path() const { return path_; }
    bool block(std::size_t setting, std::string& bytes, std::string& error) const;

private:
    std::string path_;
    ShardHeader header_;
    std::vector<std::uint64_t> offsets_;  ///< where each setting's results start
    std::vector<std::uint64_t> lengths_;
};

/// The shard files of one study found in `dirs`: every shard-K-of-N.bin (temporary files ignored),
/// opened and checked: one N, every K from 1 to N exactly once, one command, arguments and fingerprint.
/// False with one line: a missing shard ("shard 2 of 3 is missing ..."), a damaged or foreign file.
bool open_shards(const std::vector<std::string>& dirs, std::vector<ShardReader>& shards, std::string& error);

/// Feed the shards' results of every setting of `study` (rebuilt from their arguments, its fingerprint
/// equal to theirs) to `writer`, setting by setting.
bool merge_shards(const Study& study, const std::vector<ShardReader>& shards, StudyWriter& writer,
                  std::string& error);

}  // namespace fsmh_sim
