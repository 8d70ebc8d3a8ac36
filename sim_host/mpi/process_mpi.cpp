// fsmh-sim-mpi — the MPI process group: every rank runs fsmh-sim's command line on its partition of each
// setting (rank r of N: the jobs j with j % N == r) with its own threads, and rank 0 gathers the other
// ranks' results and writes the files, byte for byte those of `fsmh-sim` in one process. Ranks other
// than 0 print nothing (their stdout and stderr go to /dev/null): one rank speaks for the run.
#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdio>

#include "../src/cli_study.hpp"

namespace fsmh_sim {
namespace cli {

namespace {

constexpr int kTagLength = 1;
constexpr int kTagBytes = 2;
constexpr std::size_t kChunk = 1U << 30U;  ///< bytes per message: MPI counts are int

class MpiGroup final : public ProcessGroup {
public:
    void start(int& argc, char**& argv) {
        MPI_Init(&argc, &argv);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
        if (rank_ != 0) {
            (void)std::freopen("/dev/null", "w", stdout);
            (void)std::freopen("/dev/null", "w", stderr);
        }
    }
    int rank() const override { return rank_; }
    int size() const override { return size_; }
    std::string name() const override {
        char version[MPI_MAX_LIBRARY_VERSION_STRING] = {};
        int length = 0;
        MPI_Get_library_version(version, &length);
        const std::string text(version, static_cast<std::size_t>(std::max(length, 0)));
        return "MPI (" + text.substr(0, text.find(',')) + ")";
    }
    // Point to point rather than MPI_Gatherv: no 2 GiB limit on the sum, one length and the bytes per rank.
    bool gather(const std::string& mine, std::vector<std::string>& all, std::string& error) override {
        if (rank_ != 0) {
            const std::uint64_t length = mine.size();
            MPI_Send(&length, 1, MPI_UINT64_T, 0, kTagLength, MPI_COMM_WORLD);
            for (std::size_t at = 0; at < mine.size(); at += kChunk) {
                const int n = static_cast<int>(std::min(kChunk, mine.size() - at));
                MPI_Send(mine.data() + at, n, MPI_BYTE, 0, kTagBytes, MPI_COMM_WORLD);
            }
            return true;
        }
        all.assign(static_cast<std::size_t>(size_), std::string());
        all[0] = mine;
        for (int r = 1; r < size_; ++r) {
            std::uint64_t length = 0;
            MPI_Recv(&length, 1, MPI_UINT64_T, r, kTagLength, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            if (length > (std::uint64_t{1} << 40U)) {
                error = "rank " + std::to_string(r) + " announced " + std::to_string(length) + " bytes of results";
                return false;
            }
            std::string& bytes = all[static_cast<std::size_t>(r)];
            bytes.assign(static_cast<std::size_t>(length), '\0');
            for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
                const int n = static_cast<int>(std::min(kChunk, bytes.size() - at));
                MPI_Recv(&bytes[at], n, MPI_BYTE, r, kTagBytes, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            }
        }
        return true;
    }

private:
    int rank_ = 0;
    int size_ = 1;
};

MpiGroup& group_instance() {
    static MpiGroup group;
    return group;
}

}  // namespace

ProcessGroup& start_process_group(int& argc, char**& argv) {
    group_instance().start(argc, argv);
    return group_instance();
}

void end_process_group() { MPI_Finalize(); }

}  // namespace cli
}  // namespace fsmh_sim
