// fsmh-sim — the number formatting of the outputs (format_double, append_double: also used by
// outputs.cpp and outputs_occupied.cpp), cases.csv (its cells, rows and streaming) and the atomic
// file writes (see outputs.hpp).
#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <mutex>
#include <thread>

#include "fsmh_sim/outputs.hpp"
#include "fsmh_sim/scenario.hpp"
#include "cases_csv_pieces.hpp"
#include "run_parallel.hpp"

namespace fsmh_sim {

namespace {

// cases.csv's cells are written through a raw cursor into a stack buffer and appended a row part at
// a time: a sweep writes several hundred thousand rows of 15-20 small cells, and a string append per
// cell (with its capacity check and copy call) cost more than formatting the numbers.

/// Longest text put_double() writes: "-2.2250738585072014e-308" is 24 characters.
constexpr std::size_t kDoubleChars = 24U;
/// Longest text put_int() writes (a long long: "-9223372036854775808").
constexpr std::size_t kIntChars = 20U;

void put(char*& p, const char* text, std::size_t n) {
    std::memcpy(p, text, n);
    p += n;
}
template <std::size_t N>
void put(char*& p, const char (&literal)[N]) {
    put(p, literal, N - 1U);
}
void put(char*& p, char c) { *p++ = c; }
void put_int(char*& p, long long v) { p = std::to_chars(p, p + kIntChars, v).ptr; }  // as std::to_string
/// Python's spelling of a boolean, as the reference's files have it (put_bool, csv_bool).
constexpr char kTrueText[] = "True";
constexpr char kFalseText[] = "False";
void put_bool(char*& p, bool v) {
    if (v) {
        put(p, kTrueText);
    } else {
        put(p, kFalseText);
    }
}

/// Shortest decimal that reads back to v (Python's repr for finite values), "nan", "inf", "-inf".
void put_double(char*& p, double v) {
    if (std::isnan(v)) {
        put(p, "nan");
    } else if (std::isinf(v)) {
        if (v > 0.0) {
            put(p, "inf");
        } else {
            put(p, "-inf");
        }
    } else if ((v >= 0.0) && (v < 10000.0) && !std::signbit(v) &&
               !(static_cast<double>(static_cast<std::int32_t>(v)) < v)) {  // truncation: == v when whole
        // A whole number in [0, 10^4) (most of cases.csv's PFS, CFS and TTC cells are 0 or 1): the
        // shortest form std::to_chars picks is its plain digits ("70"; from 10^5 on, "1e+05" is as
        // short as "100000" or shorter, and -0 keeps its sign), written as the integer it is.
        p = std::to_chars(p, p + kIntChars, static_cast<std::int32_t>(v)).ptr;
    } else {
        // The shortest form: whole values print without a point ("12345", "1e+05"), as the
        // published lists have them.
        p = std::to_chars(p, p + kDoubleChars, v).ptr;
    }
}

}  // namespace

void append_double(std::string& out, double v) {
    char buf[kDoubleChars];
    char* p = buf;
    put_double(p, v);
    out.append(buf, static_cast<std::size_t>(p - buf));
}

std::string format_double(double v) {
    std::string out;
    append_double(out, v);
    return out;
}

namespace {

std::string csv_bool(bool v) { return v ? kTrueText : kFalseText; }

/// Longest text outcome_cells() writes: 6 doubles (impact speeds, max PFS and CFS, min TTC, switch
/// TTC), 4 int32 of at most 11 characters (crash type and step, react and switch step) and 34
/// characters of commas and booleans: 222. The buffer leaves room to spare.
constexpr std::size_t kOutcomeChars = 7U * kDoubleChars + 4U * 11U + 64U;
static_assert(kOutcomeChars >= 6U * kDoubleChars + 4U * 11U + 34U, "outcome_cells' longest row part");

/// The outcome columns every scenario shares, from crash to cfs_lc_steered (README "fsmh-sim").
void outcome_cells(std::string& out, const CaseResult& r, bool lateral) {
    char buf[kOutcomeChars];
    char* p = buf;
    put(p, ',');
    put_bool(p, r.crash);
    put(p, ',');
    put_int(p, r.crash_type);
    put(p, ',');
    put_int(p, r.crash_step);
    put(p, ',');
    if (r.crash) {
        put_double(p, r.impact_speed_ego);
        put(p, ',');
        put_double(p, r.impact_speed_rel);
    } else {
        put(p, ',');
    }
    put(p, ',');
    put_int(p, r.react_step);
    put(p, ',');
    put_double(p, r.max_pfs);
    put(p, ',');
    put_double(p, r.max_cfs);
    put(p, ',');
    if (r.has_min_ttc) {
        put_double(p, r.min_ttc);
    }
    put(p, ',');
    if (lateral) {
        put_bool(p, r.steered);
        put(p, ',');
        put_bool(p, r.pfs_only);
        put(p, ',');
        if (r.switch_step >= 0) {
            put_int(p, r.switch_step);
            put(p, ',');
            if (std::isfinite(r.switch_ttc)) {
                put_double(p, r.switch_ttc);
            }
        } else {
            put(p, ',');
        }
        put(p, ',');
        put_bool(p, r.cfs_lc_steered);
    } else {
        put(p, ",,,,");
    }
    assert(p <= buf + kOutcomeChars);
    out.append(buf, static_cast<std::size_t>(p - buf));
}

bool is_lateral(fsmh::Model m) { return (m == fsmh::Model::fsm_lc) || (m == fsmh::Model::fsm_h); }

}  // namespace

namespace {

/// One row of cases.csv: model m, case c (whose own columns are `cells`).
void append_case_row(std::string& out, const SweepRequest& request, const SweepResult& result,
                     const ScenarioRules& rules, std::size_t m, std::size_t c, const char* cells,
                     std::size_t cells_size) {
    const ScenarioKind scenario = request.base.scenario;
    const CaseResult& r = result.results[m][c];
    out += fsmh::model_name(request.models[m]);
    out.append(cells, cells_size);
    outcome_cells(out, r, is_lateral(request.models[m]));
    if (scenario != ScenarioKind::cut_in) {
        const std::string crash_with = (r.crash_with >= 0) ? rules.vehicle_name(r.crash_with) : "";
        if (scenario == ScenarioKind::cut_out) {
            out += ',' + crash_with + ',' + csv_bool(r.other_crash) + ',' + std::to_string(r.other_crash_step) + ',' +
                   format_double(r.initial_distance_m) + ',' + std::to_string(r.first_control_step) + ',' +
                   std::to_string(r.end_step) + ',' + format_double(r.jrc_pfs) + ',' + format_double(r.jrc_cfs);
        } else if (scenario == ScenarioKind::car_following) {
            out += ',' + crash_with + ',' + format_double(r.initial_distance_m) + ',' +
                   format_double(r.speed_difference) + ',' + std::to_string(r.end_step);
        } else {
            out += ',' + crash_with;  // cut-in-occupied
        }
    }
    char tail[kIntChars + 2U];
    char* p = tail;
    put(p, ',');
    put_int(p, static_cast<long long>(c));
    put(p, '\n');
    out.append(tail, static_cast<std::size_t>(p - tail));
}

}  // namespace

namespace csv_pieces {

/// The header line of cases.csv.
std::string cases_csv_header(const SweepRequest& request, const ScenarioRules& rules) {
    const ScenarioKind scenario = request.base.scenario;
    std::string out = "model";
    for (const CaseColumn& c : rules.columns()) {
        out += ',';
        out += c.name;
    }
    out +=
        ",crash,crash_type,crash_step,impact_speed_ego,impact_speed_rel,react_step,max_pfs,max_cfs,min_ttc,steered,"
        "pfs_only,switch_step,switch_ttc,cfs_lc_steered";
    if (scenario == ScenarioKind::cut_out) {
        out += ",crash_with,crash_front,crash_front_step,initial_distance,first_control_step,end_step,jrc_pfs,jrc_cfs";
    } else if (scenario == ScenarioKind::car_following) {
        out += ",crash_with,initial_distance,speed_difference,end_step";
    } else if (scenario == ScenarioKind::cut_in_occupied) {
        out += ",crash_with";
    } else {
        // the cut-in's columns are the original ones: its only other vehicle is the cut-in
    }
    out += ",case_id\n";
    return out;
}

std::size_t block_count(const SweepRequest& request) {
    return (request.cases.size() + kBlockCases - 1U) / kBlockCases;
}

/// Block b's cases and their own columns.
void format_case_block(const SweepRequest& request, const ScenarioRules& rules, std::size_t b, CaseBlock& block) {
    block.first = b * kBlockCases;
    block.end = std::min(request.cases.size(), block.first + kBlockCases);
    block.cell_end.resize(block.end - block.first);
    block.cells.clear();
    block.cells.reserve((block.end - block.first) * rules.columns().size() * 20U);  // ~18 characters a cell
    for (std::size_t c = block.first; c < block.end; ++c) {
        for (const CaseColumn& col : rules.columns()) {
            block.cells += ',';
            append_double(block.cells, request.cases[c].*(col.field));
        }
        block.cell_end[c - block.first] = block.cells.size();
    }
}

/// Model m's rows for the cases of `block`, in place of what `out` held.
void format_piece(std::string& out, const SweepRequest& request, const SweepResult& result,
                  const ScenarioRules& rules, std::size_t m, const CaseBlock& block) {
    out.clear();
    out.reserve((block.end - block.first) * 160U);
    for (std::size_t c = block.first; c < block.end; ++c) {
        const std::size_t j = c - block.first;
        const std::size_t begin = (j == 0U) ? 0U : block.cell_end[j - 1U];
        append_case_row(out, request, result, rules, m, c, block.cells.data() + begin, block.cell_end[j] - begin);
    }
}

}  // namespace csv_pieces

void stream_cases_csv(const SweepRequest& request, const SweepResult& result, std::int32_t threads,
                      const std::function<void(const std::string&)>& sink) {
    using namespace csv_pieces;
    const ScenarioRules& rules = scenario_rules(request.base.scenario);
    const std::size_t n_models = request.models.size();
    const std::size_t n_blocks = block_count(request);
    std::vector<CaseBlock> blocks(n_blocks);
    run_parallel(n_blocks, threads, [&](std::size_t b) { format_case_block(request, rules, b, blocks[b]); });
    sink(cases_csv_header(request, rules));
    // The pieces go to the sink in file order while the threads format the next ones, in a window
    // of a few reused buffers: the text of the whole file (34 MB for the paper grid's three models)
    // is never held at once, and its buffers' pages are touched once, not once per piece.
    const std::size_t n_pieces = n_models * n_blocks;
    const std::size_t n_threads = std::min<std::size_t>(std::max<std::size_t>(n_pieces, 1U),
                                                        static_cast<std::size_t>(std::max<std::int32_t>(threads, 1)));
    const std::size_t window = 2U * n_threads;
    std::vector<std::string> buffers(window);
    std::vector<std::uint8_t> ready(window, 0U);
    std::mutex mutex;
    std::condition_variable changed;
    std::size_t next = 0U;     // the next piece to format
    std::size_t written = 0U;  // pieces handed to the sink
    auto format = [&](std::size_t k) {
        format_piece(buffers[k % window], request, result, rules, k / n_blocks, blocks[k % n_blocks]);
    };
    auto formatter = [&]() {
        std::unique_lock<std::mutex> lock(mutex);
        for (;;) {
            changed.wait(lock, [&]() { return next >= n_pieces || next < written + window; });
            if (next >= n_pieces) {
                return;
            }
            const std::size_t k = next++;
            lock.unlock();
            format(k);
            lock.lock();
            ready[k % window] = 1U;
            changed.notify_all();
        }
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < n_threads; ++t) {
        pool.emplace_back(formatter);
    }
    for (std::size_t k = 0; k < n_pieces; ++k) {
        {
            std::unique_lock<std::mutex> lock(mutex);
            changed.wait(lock, [&]() { return ready[k % window] != 0U; });
        }
        sink(buffers[k % window]);  // no formatter touches this buffer until `written` passes it
        std::lock_guard<std::mutex> lock(mutex);
        ready[k % window] = 0U;
        written = k + 1U;
        changed.notify_all();
    }
    for (std::thread& t : pool) {
        t.join();
    }
}

std::string cases_csv(const SweepRequest& request, const SweepResult& result) {
    std::string out;
    stream_cases_csv(request, result, 1, [&out](const std::string& piece) { out += piece; });
    return out;
}

namespace {

/// write_file_atomic() of what `write` puts into the stream.
bool write_stream_atomic(const std::string& path, const std::function<void(std::ostream&)>& write, std::string& error) {
    const std::string tmp = path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) {
            error = "cannot write '" + tmp + "'";
            return false;
        }
        write(f);
        f.flush();
        if (!f) {
            error = "write to '" + tmp + "' failed";
            std::remove(tmp.c_str());
            return false;
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        error = "cannot rename '" + tmp + "' to '" + path + "'";
        std::remove(tmp.c_str());
        return false;
    }
    return true;
}

}  // namespace

bool write_file_atomic(const std::string& path, const std::string& text, std::string& error) {
    return write_stream_atomic(
        path, [&text](std::ostream& f) { f.write(text.data(), static_cast<std::streamsize>(text.size())); }, error);
}

bool write_cases_csv_atomic(const std::string& path, const SweepRequest& request, const SweepResult& result,
                            std::int32_t threads, std::string& error) {
    return write_stream_atomic(
        path,
        [&](std::ostream& f) {
            stream_cases_csv(request, result, threads, [&f](const std::string& piece) {
                f.write(piece.data(), static_cast<std::streamsize>(piece.size()));
            });
        },
        error);
}

}  // namespace fsmh_sim
