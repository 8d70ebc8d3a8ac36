// fsmh-sim — the pieces cases.csv is made of (outputs_csv.cpp), shared by the whole-file writers
// there and the stream that writes the file while its sweep runs (cases_stream.cpp). Private to
// sim_host/src.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "fsmh_sim/outputs.hpp"
#include "fsmh_sim/scenario.hpp"

namespace fsmh_sim {
namespace csv_pieces {

/// Cases per block of cases.csv: a block's own columns are formatted once for all models, and a
/// piece of the file is one model's rows for one block, in file order piece m * blocks + b.
constexpr std::size_t kBlockCases = 4096U;

/// A block of consecutive cases: their own columns, formatted once for all models.
struct CaseBlock {
    std::size_t first = 0U;
    std::size_t end = 0U;
    std::string cells;                  ///< ",ego_kmh,..." of every case of the block, one after the other
    std::vector<std::size_t> cell_end;  ///< where case first + j's cells end in `cells`
};

/// The header line of cases.csv.
std::string cases_csv_header(const SweepRequest& request, const ScenarioRules& rules);
/// How many blocks the request's cases make.
std::size_t block_count(const SweepRequest& request);
/// Block b's cases and their own columns.
void format_case_block(const SweepRequest& request, const ScenarioRules& rules, std::size_t b, CaseBlock& block);
/// Model m's rows for the cases of `block`, in place of what `out` held.
void format_piece(std::string& out, const SweepRequest& request, const SweepResult& result,
                  const ScenarioRules& rules, std::size_t m, const CaseBlock& block);

}  // namespace csv_pieces
}  // namespace fsmh_sim
