// Unit tests of studies (sim_host/include/fsmh_sim/study.hpp, overrides.hpp, distribute.hpp): --vary
// values, the settings' order, prepare()'s one-line verdicts, overrides reaching every path, the fast
// path against the tick-by-tick one under overrides and with a sensor, and the results' byte form
// across partitions (what shards and MPI ranks exchange).
#include <catch2/catch.hpp>

#include <stdlib.h>  // mkdtemp

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fsmh_sim/distribute.hpp"
#include "fsmh_sim/overrides.hpp"
#include "fsmh_sim/study.hpp"
#include "fsmh_test_thin.hpp"

using fsmh_sim::Study;
using fsmh_sim::SweepRequest;
using fsmh_sim::SweepResult;
using fsmh_sim::VaryAxis;

namespace {

VaryAxis axis(const std::string& text) {
    VaryAxis a;
    std::string error;
    INFO(text << ": " << error);
    REQUIRE(fsmh_sim::parse_vary(text, a, error));
    return a;
}

std::string vary_error(const std::string& text) {
    VaryAxis a;
    std::string error;
    CHECK_FALSE(fsmh_sim::parse_vary(text, a, error));
    return error;
}

/// Every k-th case of the paper grid, the three fuzzy models, paper set (the sweep's defaults).
SweepRequest reduced(std::size_t every) {
    SweepRequest req;
    const auto all = fsmh_sim::grid_paper(fsmh_sim::kDefaultPaperSeed);
    for (std::size_t k = 0; k < all.size(); k += every) {
        req.cases.push_back(all[k]);
    }
    req.models = {fsmh::Model::fsm, fsmh::Model::fsm_lc, fsmh::Model::fsm_h};
    req.threads = 2;
    return req;
}

std::string bytes_of(const SweepRequest& req, const SweepResult& result) {
    return fsmh_sim::encode_results(req, result, fsmh_sim::Partition{});
}

int crashes(const SweepResult& r, std::size_t m) {
    int n = 0;
    for (const auto& c : r.results[m]) {
        n += c.crash ? 1 : 0;
    }
    return n;
}

}  // namespace

TEST_CASE("study: --vary values: FROM:TO:STEP inclusive and rounded, lists, names with or without the unit",
          "[study]") {
    const VaryAxis tau = axis("tau=0.5:1.5:0.25");
    CHECK(tau.name == "tau_s");
    CHECK_FALSE(tau.sensor);
    CHECK(tau.values == std::vector<double>{0.5, 0.75, 1.0, 1.25, 1.5});
    const VaryAxis lane = axis("tau_check_lane_s=0:1:0.1");
    REQUIRE(lane.values.size() == 11U);
    // 0 + 3 * 0.1 is 0.30000000000000004 in double; the axis holds the 0.3 a person typed.
    const double typed_03 = 0.3;
    const double typed_1 = 1.0;
    CHECK(std::memcmp(&lane.values[3], &typed_03, sizeof(double)) == 0);
    CHECK(std::memcmp(&lane.values[10], &typed_1, sizeof(double)) == 0);
    CHECK(axis("b_comf=2,3.5,4").values == std::vector<double>{2.0, 3.5, 4.0});
    CHECK(axis("b_comf_mps2=3").values == std::vector<double>{3.0});
    const VaryAxis latency = axis("latency=0:4:1");
    CHECK(latency.sensor);
    CHECK(latency.values.size() == 5U);
    CHECK(fsmh_sim::axis_unit(tau) == "s");
    CHECK(fsmh_sim::axis_unit(axis("b_comf=3")) == "m/s^2");
    CHECK(fsmh_sim::axis_unit(axis("lat_jerk=3")) == "m/s^3");
    CHECK(fsmh_sim::axis_unit(axis("lat_clearance=2")) == "m");
    CHECK(fsmh_sim::axis_unit(latency) == "ticks");

    CHECK(vary_error("tau") == "--vary needs NAME=FROM:TO:STEP or NAME=V1,V2,..., not 'tau'");
    CHECK(vary_error("dt=0.1").find("dt_s is the simulation's step, not a controller parameter: use --dt") !=
          std::string::npos);
    CHECK(vary_error("speed=1").find("'speed' is no real-valued parameter of fsmh::Params") != std::string::npos);
    CHECK(vary_error("tau=0:1") == "--vary tau: '0:1' is not FROM:TO:STEP (three numbers)");
    CHECK(vary_error("tau=1:0:0.1") == "--vary tau: FROM:TO:STEP needs STEP > 0 and TO >= FROM, not '1:0:0.1'");
    CHECK(vary_error("tau=0:1:0") == "--vary tau: FROM:TO:STEP needs STEP > 0 and TO >= FROM, not '0:1:0'");
    CHECK(vary_error("tau=0:1:1e-6") == "--vary tau: '0:1:1e-6' gives more than 10000 values");
    CHECK(vary_error("tau=1,x") == "--vary tau: 'x' is not a number");
    CHECK(vary_error("tau=1,1") == "--vary tau lists 1 twice");
}

TEST_CASE("study: settings are the full factorial, the last --vary fastest", "[study]") {
    Study s;
    s.kind = fsmh_sim::StudyKind::sensitivity;
    s.request = reduced(1000);
    s.axes = {axis("tau=0.5,1"), axis("tau_check_lane=0,0.5,1")};
    REQUIRE(fsmh_sim::setting_count(s) == 6U);
    CHECK(fsmh_sim::setting_values(s, 0) == std::vector<double>{0.5, 0.0});
    CHECK(fsmh_sim::setting_values(s, 1) == std::vector<double>{0.5, 0.5});
    CHECK(fsmh_sim::setting_values(s, 3) == std::vector<double>{1.0, 0.0});
    CHECK(fsmh_sim::setting_values(s, 5) == std::vector<double>{1.0, 1.0});
    const SweepRequest r4 = fsmh_sim::setting_request(s, 4);
    const fsmh::Params p = fsmh_sim::params_for(r4.base, fsmh::Model::fsm_h);
    CHECK(static_cast<double>(p.tau_s) == Approx(1.0).margin(0.0));
    CHECK(static_cast<double>(p.tau_check_lane_s) == Approx(0.5).margin(0.0));
    // The rest of the parameter set is the base's.
    CHECK(static_cast<double>(p.b_comf_mps2) == Approx(4.0).margin(0.0));
    CHECK(static_cast<double>(p.dt_s) == Approx(0.1).margin(1e-7));
    CHECK(fsmh_sim::check_study(s).empty());
}

TEST_CASE("study: every setting's request shares the study's case list; a change to one copies it first",
          "[study]") {
    // case_list.hpp: a setting's request is a copy of the study's, and copying a 7.3 MB case list
    // per setting (the sweep is the one-setting study) was measurable; the copies share one vector.
    Study s;
    s.kind = fsmh_sim::StudyKind::sensitivity;
    s.request = reduced(1000);
    s.axes = {axis("tau=0.5,1")};
    const std::vector<fsmh_sim::CaseSpec> before = s.request.cases.vector();
    REQUIRE(before.size() == 76U);  // 75,600 / 1000, rounded up
    SweepRequest r0 = fsmh_sim::setting_request(s, 0);
    const SweepRequest r1 = fsmh_sim::setting_request(s, 1);
    CHECK(r0.cases.shares_with(s.request.cases));
    CHECK(r1.cases.shares_with(s.request.cases));
    CHECK(&r0.cases[0] == &s.request.cases[0]);
    // Copy on write: appending to one request's list leaves the study's and the other setting's alone.
    fsmh_sim::CaseSpec extra = before[0];
    extra.ego_kmh = 12.5;
    r0.cases.push_back(extra);
    CHECK_FALSE(r0.cases.shares_with(s.request.cases));
    CHECK(r0.cases.size() == before.size() + 1U);
    CHECK(r0.cases[before.size()].ego_kmh == Approx(12.5).margin(0.0));
    CHECK(s.request.cases.size() == before.size());
    CHECK(r1.cases.size() == before.size());
    CHECK(r1.cases.shares_with(s.request.cases));
    for (std::size_t k = 0; k < before.size(); ++k) {
        CHECK(s.request.cases[k].ego_kmh == Approx(before[k].ego_kmh).margin(0.0));
        CHECK(r0.cases[k].lat_vel_mps == Approx(before[k].lat_vel_mps).margin(0.0));
    }
    // An empty list reads as an empty vector.
    const fsmh_sim::CaseList none;
    CHECK(none.empty());
    CHECK(none.size() == 0U);
    CHECK(none.begin() == none.end());
}

TEST_CASE("study: every setting is checked with prepare(), one line names the field and its value", "[study]") {
    Study s;
    s.kind = fsmh_sim::StudyKind::sensitivity;
    s.request = reduced(1000);
    s.axes = {axis("tau=1,12")};
    CHECK(fsmh_sim::check_study(s) == "setting 1 (tau_s=12): tau_s = 12 is out of its range [0, 10] (fsm)");
    s.axes = {axis("b_comf=3,7")};
    CHECK(fsmh_sim::check_study(s) == "setting 1 (b_comf_mps2=7): b_comf_mps2 = 7 breaks b_comf_mps2 < b_max_mps2 (fsm)");
    s.axes = {axis("a_y_evasive=2")};
    CHECK(fsmh_sim::check_study(s) ==
          "setting 0 (a_y_evasive_mps2=2): a_y_comf_mps2 = 3 breaks a_y_comf_mps2 < a_y_evasive_mps2 (fsm)");
    s.axes = {axis("lat_jerk=0")};
    CHECK(fsmh_sim::check_study(s) == "setting 0 (lat_jerk_mps3=0): lat_jerk_mps3 = 0 is out of its range (0, 1000] (fsm)");
    s.axes = {axis("latency=0,60")};
    CHECK(fsmh_sim::check_study(s) == "setting 1 (latency=60): sensor latency = 60 is not a whole number in [0, 50] ticks");
    s.axes = {axis("tau=1"), axis("tau_s=2")};
    CHECK(fsmh_sim::check_study(s) == "--vary names tau_s twice");
    s.axes = {axis("tau=0:10:0.01"), axis("tau_check_lane=0:10:0.01")};  // 1001 x 1001
    CHECK(fsmh_sim::check_study(s) == "the study has more than 100000 settings: vary fewer values");
}

TEST_CASE("study: overrides reach the fast path and the tick-by-tick path alike", "[study]") {
    // The fast path's early ends and quiet prefix are proofs over the parameters: with other parameters
    // they must still leave every output as the tick-by-tick run gives it. Every 100th paper case (756;
    // every 100 x FSMH_TEST_THIN-th in the debug preset, fsmh_test_thin.hpp), extremes of the study's
    // ranges and a smaller b_comf, compared byte for byte.
    Study s;
    s.kind = fsmh_sim::StudyKind::sensitivity;
    s.request = reduced(100U * fsmh_test::thinning());
    s.request.fast = true;
    s.axes = {axis("tau=0.5,1.5"), axis("tau_check_lane=0,1"), axis("b_comf=2,4")};
    REQUIRE(fsmh_sim::check_study(s).empty());
    std::vector<int> fsm_h_crashes;
    for (std::size_t k = 0; k < fsmh_sim::setting_count(s); ++k) {
        INFO("setting " << k);
        SweepRequest fast = fsmh_sim::setting_request(s, k);
        REQUIRE(fast.fast);
        SweepRequest slow = fast;
        slow.fast = false;  // the ideal transport, every tick
        const SweepResult a = fsmh_sim::run_sweep(fast);
        const SweepResult b = fsmh_sim::run_sweep(slow);
        CHECK(bytes_of(fast, a) == bytes_of(slow, b));
        fsm_h_crashes.push_back(crashes(a, 2));
    }
    // The overrides change outcomes (else this test would compare the same run eight times):
    // a longer lane check and a longer tau never help FSM-H here.
    CHECK(fsm_h_crashes[0] < fsm_h_crashes[2 * 1 + 0]);  // tau_check_lane 0 -> 1 at tau 0.5, b_comf 2
    CHECK(fsm_h_crashes[0] < fsm_h_crashes[4 + 0]);      // tau 0.5 -> 1.5
}

TEST_CASE("study: a sweep with a sensor is the same on the fast path's stepping, tick by tick and on threads",
          "[study][sensor]") {
    SweepRequest req = reduced(150);
    std::string error;
    REQUIRE(fsmh_sim::parse_sensor("latency=2,sigma_x=0.2,sigma_v=0.1,dropout=0.05", req.sensor, error));
    req.fast = true;
    const SweepResult direct = fsmh_sim::run_sweep(req);
    SweepRequest through = req;
    through.fast = false;
    through.threads = 1;
    const SweepResult transported = fsmh_sim::run_sweep(through);
    CHECK(bytes_of(req, direct) == bytes_of(through, transported));
    // And the sensor changed something: the ideal sensor's crashes differ.
    SweepRequest ideal = req;
    ideal.sensor = fsmh_sim::SensorSpec{};
    const SweepResult truth = fsmh_sim::run_sweep(ideal);
    CHECK(bytes_of(req, direct) != bytes_of(ideal, truth));
}

TEST_CASE("study: partitions: each job in exactly one, their bytes put back together give the whole", "[study]") {
    CHECK(fsmh_sim::partition_jobs(10, {0, 3}) == 4U);  // jobs 0, 3, 6, 9
    CHECK(fsmh_sim::partition_jobs(10, {1, 3}) == 3U);  // 1, 4, 7
    CHECK(fsmh_sim::partition_jobs(10, {2, 3}) == 3U);  // 2, 5, 8
    CHECK(fsmh_sim::partition_jobs(2, {4, 5}) == 0U);   // more shards than jobs
    CHECK(fsmh_sim::partition_jobs(10, {0, 1}) == 10U);

    SweepRequest req = reduced(500);  // 152 cases x 3 models
    const SweepResult whole = fsmh_sim::run_sweep(req);
    SweepResult rebuilt;
    rebuilt.results.assign(req.models.size(), fsmh_sim::CaseResults(req.cases.size()));
    for (std::uint32_t k = 0; k < 3U; ++k) {
        SweepRequest part = req;
        part.partition = {k, 3U};
        const SweepResult mine = fsmh_sim::run_sweep(part);
        const std::string bytes = fsmh_sim::encode_results(part, mine, part.partition);
        std::string error;
        REQUIRE(fsmh_sim::decode_results(bytes, req, part.partition, rebuilt, error));
        // Too short or too long is refused with a line that says how long it should be.
        CHECK_FALSE(fsmh_sim::decode_results(bytes.substr(1), req, part.partition, rebuilt, error));
        CHECK(error.find("expected") != std::string::npos);
    }
    CHECK(bytes_of(req, whole) == bytes_of(req, rebuilt));
}

namespace {

std::string file_text(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

}  // namespace

TEST_CASE("study: a sweep's files are the same when written while it runs and after it", "[study]") {
    // run_study hands the writer's observer to run_sweep (cases.csv streamed, the statistics made as
    // the rows come in, the rows made beside the workers); add() after a plain run_sweep() is the
    // path without it (merge and MPI's writer): the same cases.csv, summary.json and report.txt.
    Study study;
    study.request = reduced(40U * fsmh_test::thinning());
    study.request.fast = true;
    study.meta.grid = "paper";
    char name[] = "/tmp/fsmh_study_files_XXXXXX";
    REQUIRE(::mkdtemp(name) != nullptr);
    const std::string dir = name;
    std::filesystem::create_directories(dir + "/observed");
    std::filesystem::create_directories(dir + "/after");
    for (const std::int32_t threads : {1, 2}) {
        study.request.threads = threads;
        std::string error;
        fsmh_sim::StudyWriter observed(study, dir + "/observed");
        fsmh_sim::LocalExchange local;
        fsmh_sim::StudyRun run;
        REQUIRE(fsmh_sim::run_study(study, local, &observed, [](std::size_t) {}, run, error));
        REQUIRE(observed.finish(error));
        fsmh_sim::StudyWriter after(study, dir + "/after");
        REQUIRE(after.add(0U, study.request, fsmh_sim::run_sweep(study.request), error));
        REQUIRE(after.finish(error));
        for (const char* f : {"/cases.csv", "/summary.json", "/report.txt"}) {
            INFO(threads << " threads, " << f);
            const std::string a = file_text(dir + "/observed" + f);
            CHECK(a.size() > 100U);
            CHECK(a == file_text(dir + "/after" + f));
        }
    }
    std::filesystem::remove_all(dir);
}

TEST_CASE("study: --shard K/N", "[study]") {
    fsmh_sim::Partition p;
    std::string error;
    REQUIRE(fsmh_sim::parse_shard("2/3", p, error));
    CHECK(p.index == 1U);
    CHECK(p.count == 3U);
    CHECK(fsmh_sim::shard_file_name(p) == "shard-2-of-3.bin");
    for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "-1/3", "1/100001", "1/3/4"}) {
        INFO(bad);
        CHECK_FALSE(fsmh_sim::parse_shard(bad, p, error));
        CHECK(error == std::string("--shard needs K/N with 1 <= K <= N <= 100000 (e.g. 2/3), not '") + bad + "'");
    }
}
