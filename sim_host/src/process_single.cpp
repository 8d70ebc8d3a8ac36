// fsmh-sim — the single-process group: rank 0 of 1 (fsmh-sim-mpi links mpi/process_mpi.cpp instead).
#include "cli_study.hpp"

namespace fsmh_sim {
namespace cli {

namespace {

class SingleProcess final : public ProcessGroup {
public:
    int rank() const override { return 0; }
    int size() const override { return 1; }
    std::string name() const override { return "single process"; }
    bool gather(const std::string& mine, std::vector<std::string>& all, std::string& /*error*/) override {
        all.assign(1U, mine);
        return true;
    }
};

}  // namespace

ProcessGroup& start_process_group(int& /*argc*/, char**& /*argv*/) {
    static SingleProcess group;
    return group;
}

void end_process_group() {}

}  // namespace cli
}  // namespace fsmh_sim
