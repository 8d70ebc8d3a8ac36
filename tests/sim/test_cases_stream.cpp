// fsmh-sim — cases.csv in pieces (outputs.hpp stream_cases_csv) and written while the sweep runs
// (CasesCsvStream, sweep.hpp RowsObserver): the same bytes as cases_csv() on any number of threads
// and whatever the progress reports, rows handed on only once final, and no file left behind by a
// stream that is not finished.
#include <catch2/catch.hpp>

#include <stdlib.h>  // mkdtemp
#include <unistd.h>  // rmdir

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "fsmh_sim/grids.hpp"
#include "fsmh_sim/outputs.hpp"
#include "fsmh_sim/sweep.hpp"

namespace {

/// A fresh directory under /tmp, removed (with the files named in `files`) at the end of the scope.
struct TempDir {
    std::string path;
    std::vector<std::string> files;
    TempDir() {
        char name[] = "/tmp/fsmh_cases_stream_XXXXXX";
        const char* made = ::mkdtemp(name);
        REQUIRE(made != nullptr);
        path = made;
    }
    ~TempDir() {
        for (const std::string& f : files) {
            std::remove((path + "/" + f).c_str());
        }
        (void)::rmdir(path.c_str());
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
};

bool exists(const std::string& path) { return std::ifstream(path).good(); }

std::string read_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

/// How many entries a directory holds (., .. excluded): only what the stream wrote.
std::size_t entries(const std::string& dir) {
    std::size_t n = 0U;
    const std::string cmd = "ls -A '" + dir + "' | wc -l";
    if (FILE* p = ::popen(cmd.c_str(), "r")) {
        if (std::fscanf(p, "%zu", &n) != 1) {
            n = 1000U;
        }
        (void)::pclose(p);
    }
    return n;
}

/// 10,800 paper-grid cases (every 7th: three blocks of 4,096 rows), two models, default results with a
/// few set apart: no sweep has to run.
void synthetic(fsmh_sim::SweepRequest& request, fsmh_sim::SweepResult& result) {
    const std::vector<fsmh_sim::CaseSpec> paper = fsmh_sim::grid_paper(157);
    for (std::size_t k = 0; k < paper.size(); k += 7U) {
        request.cases.push_back(paper[k]);
    }
    request.models = {fsmh::Model::fsm, fsmh::Model::fsm_h};
    result.results.assign(2U, fsmh_sim::CaseResults(request.cases.size()));
    for (std::size_t c = 0; c < request.cases.size(); c += 101U) {
        result.results[c % 2U][c].crash = true;
        result.results[c % 2U][c].crash_step = static_cast<std::int32_t>(c % 300U);
        result.results[c % 2U][c].min_ttc = 0.001 * static_cast<double>(c);
    }
}

/// synthetic()'s result with the rows of jobs jobs_done.. scrambled: what a running sweep hands its
/// observer, whose rows past the count are not final yet (reading one shows in what it writes).
fsmh_sim::SweepResult scrambled_from(const fsmh_sim::SweepResult& result, std::size_t jobs_done) {
    fsmh_sim::SweepResult partial = result;
    const std::size_t n_cases = result.results[0].size();
    for (std::size_t j = jobs_done; j < result.results.size() * n_cases; ++j) {
        fsmh_sim::CaseResult& r = partial.results[j / n_cases][j % n_cases];
        r.crash = true;
        r.crash_step = 999;
        r.impact_speed_rel = -1.0;
        r.switch_step = 1;
        r.switch_ttc = 99.0;
    }
    return partial;
}

}  // namespace

TEST_CASE("cases.csv handed on in pieces: the same bytes on any number of threads, a piece per model and block",
          "[sim]") {
    // The formatting only reads the results (synthetic(): no sweep has to run, which cost 21 s in the
    // debug preset).
    fsmh_sim::SweepRequest request;
    fsmh_sim::SweepResult result;
    synthetic(request, result);
    std::string one;
    std::size_t pieces_one = 0U;
    fsmh_sim::stream_cases_csv(request, result, 1, [&](const std::string& piece) {
        one += piece;
        ++pieces_one;
    });
    CHECK(pieces_one == 1U + 2U * 3U);  // the header, then 2 models x 3 blocks
    CHECK(one == fsmh_sim::cases_csv(request, result));
    std::size_t lines = 0U;
    for (const char c : one) {
        lines += (c == '\n') ? 1U : 0U;
    }
    CHECK(lines == 1U + 2U * request.cases.size());
    for (const std::int32_t threads : {2, 3, 8}) {
        std::string text;
        fsmh_sim::stream_cases_csv(request, result, threads, [&](const std::string& piece) { text += piece; });
        INFO(threads << " threads");
        CHECK(text == one);
    }
}

TEST_CASE("cases.csv stream: the bytes of cases_csv() whatever the progress reports", "[sim]") {
    fsmh_sim::SweepRequest request;
    fsmh_sim::SweepResult result;
    synthetic(request, result);
    REQUIRE(request.cases.size() == 10800U);
    const std::string want = fsmh_sim::cases_csv(request, result);
    // Reports inside a piece, on its boundaries, past the first model, beyond the total; none at all.
    const std::vector<std::vector<std::size_t>> schedules = {
        {0U, 1U, 4095U, 4096U, 5000U, 10800U, 12000U, 21600U}, {21600U}, {}, {8192U, 8191U + 10800U}};
    for (std::size_t k = 0; k < schedules.size(); ++k) {
        TempDir dir;
        dir.files = {"cases.csv"};
        const std::string path = dir.path + "/cases.csv";
        fsmh_sim::CasesCsvStream stream(path, request);
        std::string error;
        REQUIRE(stream.open(error));
        for (const std::size_t jobs_done : schedules[k]) {
            // What a running sweep hands on: the rows from jobs_done on are not final yet (here
            // scrambled, so that reading one of them would show in the file).
            stream.rows_done(scrambled_from(result, jobs_done), jobs_done);
        }
        CHECK_FALSE(exists(path));  // only the temporary file until finish()
        REQUIRE(stream.finish(result, error));
        INFO("schedule " << k);
        CHECK(read_file(path) == want);
        CHECK(entries(dir.path) == 1U);  // no temporary file left
    }
}

TEST_CASE("cases.csv stream: a stream not finished leaves nothing; one that cannot open says why", "[sim]") {
    fsmh_sim::SweepRequest request;
    fsmh_sim::SweepResult result;
    synthetic(request, result);
    TempDir dir;
    {
        fsmh_sim::CasesCsvStream stream(dir.path + "/cases.csv", request);
        std::string error;
        REQUIRE(stream.open(error));
        stream.rows_done(result, 9000U);  // two pieces written to the temporary file
        // An unnamed file (O_TMPFILE) shows no entry; the named fallback shows one.
        CHECK(entries(dir.path) <= 1U);
        CHECK_FALSE(exists(dir.path + "/cases.csv"));
    }  // a failed run: destroyed before finish()
    CHECK(entries(dir.path) == 0U);
    fsmh_sim::CasesCsvStream nowhere(dir.path + "/no/such/dir/cases.csv", request);
    std::string error;
    CHECK_FALSE(nowhere.open(error));
    CHECK(error.find("cannot write") != std::string::npos);
    CHECK_FALSE(nowhere.finish(result, error));
}

namespace {

/// Records every report and, at each, the rows it declares final (crash, crash step, end step).
class Recorder final : public fsmh_sim::RowsObserver {
public:
    struct Seen {
        std::size_t job;
        bool crash;
        std::int32_t crash_step;
        std::int32_t end_step;
    };
    std::vector<std::size_t> reports;
    std::vector<Seen> seen;
    std::size_t n_cases = 0U;
    void rows_done(const fsmh_sim::SweepResult& partial, std::size_t jobs_done) override {
        const std::size_t from = reports.empty() ? 0U : reports.back();
        reports.push_back(jobs_done);
        for (std::size_t j = from; j < jobs_done; ++j) {
            const fsmh_sim::CaseResult& r = partial.results[j / n_cases][j % n_cases];
            seen.push_back({j, r.crash, r.crash_step, r.end_step});
        }
    }
};

}  // namespace

TEST_CASE("run_sweep with a rows observer: the same results, counts that only grow, rows final when reported",
          "[sim]") {
    fsmh_sim::SweepRequest base;
    const std::vector<fsmh_sim::CaseSpec> paper = fsmh_sim::grid_paper(157);
    for (std::size_t k = 0; k < paper.size(); k += 50U) {
        base.cases.push_back(paper[k]);
    }
    base.models = {fsmh::Model::fsm, fsmh::Model::fsm_lc, fsmh::Model::fsm_h};
    base.fast = true;
    const std::size_t total = base.cases.size() * base.models.size();
    const fsmh_sim::SweepResult plain = fsmh_sim::run_sweep(base);
    const std::string want = fsmh_sim::cases_csv(base, plain);
    for (const std::int32_t threads : {1, 2, 3}) {
        fsmh_sim::SweepRequest request = base;
        request.threads = threads;
        Recorder rec;
        rec.n_cases = request.cases.size();
        const fsmh_sim::SweepResult observed = fsmh_sim::run_sweep(request, &rec);
        INFO(threads << " threads, " << rec.reports.size() << " reports");
        CHECK(fsmh_sim::cases_csv(request, observed) == want);
        REQUIRE_FALSE(rec.reports.empty());
        CHECK(rec.reports.back() == total);
        bool growing = true;
        for (std::size_t k = 1; k < rec.reports.size(); ++k) {
            growing = growing && (rec.reports[k] > rec.reports[k - 1U]);
        }
        CHECK(growing);
        REQUIRE(rec.seen.size() == total);
        std::size_t changed = 0U;
        for (const Recorder::Seen& s : rec.seen) {
            const fsmh_sim::CaseResult& r = observed.results[s.job / rec.n_cases][s.job % rec.n_cases];
            changed += ((r.crash != s.crash) || (r.crash_step != s.crash_step) || (r.end_step != s.end_step)) ? 1U : 0U;
        }
        CHECK(changed == 0U);
    }
    // The tick-by-tick path (through a transport) does not report: cases.csv is written after it.
    fsmh_sim::SweepRequest exhaustive = base;
    exhaustive.fast = false;
    exhaustive.cases = std::vector<fsmh_sim::CaseSpec>(base.cases.begin(), base.cases.begin() + 20);
    Recorder none;
    none.n_cases = exhaustive.cases.size();
    (void)fsmh_sim::run_sweep(exhaustive, &none);
    CHECK(none.reports.empty());
}

TEST_CASE("statistics made as the rows come in (StatsStream): sweep_stats()'s, whatever the reports", "[sim]") {
    fsmh_sim::SweepRequest request;
    fsmh_sim::SweepResult result;
    synthetic(request, result);
    // Values whose sums depend on their order (the means of summary.json), in both models' columns.
    for (std::size_t c = 0; c < request.cases.size(); c += 3U) {
        for (fsmh_sim::CaseResults& column : result.results) {
            fsmh_sim::CaseResult& r = column[c];
            r.crash = ((c / 3U) % 4U) == 0U;
            r.impact_speed_rel = 0.1 + 1e-7 * static_cast<double>((c * 7919U) % 10007U);
            r.switch_step = static_cast<std::int32_t>(c % 50U);
            r.switch_ttc = 1.0 / (1.0 + static_cast<double>(c % 977U));
            r.steered = (c % 2U) == 0U;
            r.react_step = 3;
        }
    }
    fsmh_sim::SweepMeta meta;
    meta.grid = "paper";
    const std::string want = fsmh_sim::summary_json(request, result, meta);
    const std::string want_report = fsmh_sim::report_text(request, result, meta);
    // Inside a block, on a model's boundary, repeated, beyond the total; none (the fallback) and a
    // stream that stops short of the end (the fallback too).
    const std::vector<std::vector<std::size_t>> schedules = {
        {0U, 1U, 4095U, 4096U, 5000U, 10800U, 10800U, 12000U, 21600U, 30000U}, {21600U}, {}, {8191U, 10801U}};
    for (std::size_t k = 0; k < schedules.size(); ++k) {
        fsmh_sim::StatsStream stream(request);
        for (const std::size_t jobs_done : schedules[k]) {
            // Rows not final yet are scrambled, as in a sweep.
            stream.rows_done(scrambled_from(result, jobs_done), jobs_done);
        }
        INFO("schedule " << k);
        CHECK(stream.complete(result) == ((k < 2U)));
        const std::vector<fsmh_sim::ModelStats> stats = stream.take(request, result);
        CHECK(fsmh_sim::summary_json(request, result, meta, stats) == want);
        CHECK(fsmh_sim::report_text(request, result, meta, stats) == want_report);
        // Taken once: a second take() computes them again.
        CHECK_FALSE(stream.complete(result));
        CHECK(fsmh_sim::summary_json(request, result, meta, stream.take(request, result)) == want);
    }
}
